//! What the trainee keeps in sight: the caution-and-warning strip (five lamps lit from
//! telemetry, each naming its threshold) and, while a task is flown, its brief: the goal
//! with its numbers, the time against the limit, on track or at risk, and the deductions
//! so far (no grade before the flight ends).

use crate::caution::Caution;
use crate::probes::Probes;
use crate::state::RunState;
use eframe::egui;
use rms_tasks::{Goal, State};

/// Amber, for a caution lit.
pub const AMBER: egui::Color32 = egui::Color32::from_rgb(240, 175, 40);
/// Red, for a warning lit.
pub const RED: egui::Color32 = egui::Color32::from_rgb(225, 60, 50);

/// The caution-and-warning strip: a lamp per caution, lit (amber, or red for a warning)
/// while the latest sample meets its threshold; hovering names the threshold.
pub fn caution_strip(ui: &mut egui::Ui, state: &RunState, probes: &mut Probes) {
    let strip = ui.horizontal(|ui| {
        ui.small("Caution & warning");
        for (caution, lit) in Caution::ALL.into_iter().zip(state.cautions.now) {
            let (fill, text) = match (lit, caution.is_warning()) {
                (true, true) => (RED, egui::Color32::WHITE),
                (true, false) => (AMBER, egui::Color32::BLACK),
                (false, _) => (egui::Color32::from_gray(38), egui::Color32::from_gray(120)),
            };
            let lamp = egui::Frame::new()
                .fill(fill)
                .corner_radius(3.0)
                .inner_margin(egui::Margin::symmetric(6, 1))
                .show(ui, |ui| {
                    ui.label(egui::RichText::new(caution.name().to_uppercase()).small().strong().color(text))
                })
                .response;
            let lamp = lamp.on_hover_text(format!("Lit while {}.", caution.threshold()));
            probes.mark(&format!("caution_{}", caution.name().replace([' ', '-'], "_")), &lamp);
        }
    });
    probes.mark("caution", &strip.response);
}

/// The goal of `task` in words, with its numbers.
fn goal(goal: &Goal) -> String {
    match goal {
        Goal::Pose { target, tolerance, hold } => format!(
            "Goal: x {:.3} m, y {:.3} m, θ {:.3} rad, within ±{:.0} cm and ±{:.1}°, held still {:.0} s",
            target[1],
            target[2],
            target[0],
            100.0 * tolerance[1].max(tolerance[2]),
            tolerance[0].to_degrees(),
            hold
        ),
        Goal::Waypoints { points, radius } => {
            let p: Vec<String> = points.iter().map(|p| format!("({:.2}, {:.2})", p[0], p[1])).collect();
            format!("Goal: waypoints {} m in order, each within {radius:.2} m", p.join(", "))
        }
        Goal::Joints { target, tolerance, hold } => {
            let j: Vec<String> = target
                .iter()
                .enumerate()
                .filter_map(|(k, t)| t.map(|t| format!("joint {} {t:.2} rad", k + 1)))
                .collect();
            format!("Goal: {} within ±{tolerance:.3} rad, held {hold:.0} s", j.join(", "))
        }
    }
}

/// The task's brief while it is flown: title, what to do, the goal's numbers, time, the
/// outlook and the points lost so far (by measure). The grade comes with the debrief.
pub fn task_brief(ui: &mut egui::Ui, state: &RunState, probes: &mut Probes) {
    let Some(task) = &state.task else { return };
    let sheet = state.sheet();
    let frame = egui::Frame::group(ui.style()).show(ui, |ui| {
        ui.set_width(ui.available_width());
        ui.strong(format!("Task: {}", task.title));
        ui.label(&task.brief);
        ui.colored_label(crate::arm_view::scene::GOAL, goal(&task.goal));
        let Some(s) = sheet else {
            ui.small("Waiting for the flight to start…");
            return;
        };
        ui.horizontal_wrapped(|ui| {
            ui.label(format!(
                "{:.1} of {:.0} s (par {:.0} s)",
                s.elapsed_s,
                task.time_limit(),
                task.scoring.par_time
            ));
            if s.state == State::Flying {
                let outlook = rms_tasks::grading::outlook(task, s);
                let color = if outlook == "on track" { crate::arm_view::scene::GOAL } else { AMBER };
                ui.colored_label(color, outlook);
                if let Goal::Waypoints { points, .. } = &task.goal {
                    ui.label(format!("waypoint {} of {}", (s.waypoints + 1).min(points.len()), points.len()));
                }
            } else {
                ui.strong(format!("{} — see the debrief", s.state.name().replace('_', " ")));
            }
        });
        // The final error counts once the flight ends: while flying it is the way to go.
        let lost: Vec<String> = rms_tasks::deductions(task, s)
            .iter()
            .filter(|d| d.points > 0.05 && d.measure != rms_tasks::grading::FINAL_ERROR)
            .map(|d| format!("{} −{:.1}", d.measure, d.points))
            .collect();
        let to_go = format!("{:.1} tolerances from the goal", s.final_error);
        ui.small(if lost.is_empty() {
            format!("No points lost so far; {to_go}.")
        } else {
            format!("Lost so far: {}; {to_go}.", lost.join(" · "))
        });
        ui.small(format!("Hint: {}", task.hint));
    });
    probes.mark("task_brief", &frame.response);
}
