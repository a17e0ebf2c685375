//! The readouts above the plots: time, speed achieved, pose, the limits active, a stopped
//! run's reason, the latest rejected command, and the notices (a link that could not be
//! opened, a link's ignored parameters, a worker that was replaced), each dismissable.

use crate::state::RunState;
use eframe::egui;

/// A notice in the readouts that the user can dismiss.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Notice {
    /// The link the page was opened with could not be opened.
    LinkError,
    /// The link's parameters that were ignored.
    LinkNote,
    /// The simulation worker stopped and a new one took over.
    Recovered,
}

/// What the user asked for in the readouts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReadoutAction {
    /// Reset the stopped run.
    Reset,
    /// Hide a notice.
    Dismiss(Notice),
}

/// A notice in `color` with its "Dismiss" button.
fn notice(ui: &mut egui::Ui, color: egui::Color32, text: String, which: Notice) -> Option<ReadoutAction> {
    ui.horizontal_wrapped(|ui| {
        ui.colored_label(color, text);
        ui.small_button("Dismiss").clicked().then_some(ReadoutAction::Dismiss(which))
    })
    .inner
}

/// The readouts; returns what the user asked for, if anything.
pub fn show(ui: &mut egui::Ui, state: &RunState) -> Option<ReadoutAction> {
    let mut action = None;
    if let Some(e) = &state.link_error {
        let text = format!("This link could not be opened: {e}. Showing the default run instead.");
        action = action.or(notice(ui, egui::Color32::LIGHT_RED, text, Notice::LinkError));
    }
    if let Some(note) = &state.link_note {
        action = action.or(notice(ui, egui::Color32::ORANGE, note.clone(), Notice::LinkNote));
    }
    let Some(st) = &state.status else {
        ui.label("Waiting for the simulation…");
        return action;
    };
    ui.horizontal_wrapped(|ui| {
        ui.label(format!("t = {:.2} s", st.t));
        ui.separator();
        ui.label(format!("{:.2}× real time", st.achieved));
        ui.separator();
        if let Some(s) = &state.latest {
            ui.label(format!("θ = {:.4} rad  x = {:.3} m  y = {:.3} m", s.pose[0], s.pose[1], s.pose[2]));
            ui.separator();
            let mut active = Vec::new();
            if s.cartesian_scale > 1.0 || s.joint_scale > 1.0 {
                active.push(format!("rate scaling (r {:.2}, s {:.2})", s.cartesian_scale, s.joint_scale));
            }
            if s.torque_saturated.iter().any(|&b| b) {
                active.push("torque saturation".into());
            }
            if s.trim_limited.iter().any(|&b| b) {
                active.push("integrator trim limit".into());
            }
            if s.near_singular {
                active.push(format!("near singular (|sin θ2| = {:.3})", s.singularity));
            }
            let text = if active.is_empty() { "no limit active".to_string() } else { active.join(", ") };
            ui.colored_label(
                if active.is_empty() { ui.visuals().text_color() } else { egui::Color32::ORANGE },
                text,
            );
        }
    });
    if let Some(twin) = &st.twin {
        let a =
            rms_protocol::ControllerChoice { controller: st.settings.controller, gains: st.settings.gains };
        ui.horizontal_wrapped(|ui| {
            ui.label(format!(
                "Side by side: A (blue, solid) {} · B (orange arm, dotted lines) {}",
                a.label(),
                twin.with.label()
            ));
            if let Some(reason) = &twin.stopped {
                ui.colored_label(egui::Color32::RED, format!("B stopped: {reason}"));
            }
        });
    }
    if let Some(reason) = &st.stopped {
        ui.horizontal(|ui| {
            ui.colored_label(egui::Color32::RED, reason.to_string());
            if ui.button("Reset").clicked() {
                action = Some(ReadoutAction::Reset);
            }
        });
    }
    if let Some(e) = state.errors.last() {
        ui.colored_label(egui::Color32::LIGHT_RED, format!("Rejected: {e}"));
    }
    if let Some(r) = &state.recovered {
        let text = format!(
            "The simulation worker stopped ({}). A new one took over from the checkpoint at t = {:.2} s: {} logged command(s) applied again at their samples, {} re-sent; the run goes on with the same numbers.",
            r.reason, r.checkpoint_t, r.replayed, r.resent
        );
        action = action.or(notice(ui, egui::Color32::ORANGE, text, Notice::Recovered));
    }
    action
}

/// The what-if comparison: the change, its progress, then the measures before → after.
/// Returns whether the user closed it.
pub fn whatif(ui: &mut egui::Ui, w: &crate::whatif::WhatIf) -> bool {
    let mut close = false;
    ui.horizontal(|ui| {
        ui.strong("What-if");
        ui.label(format!(
            "{} (re-run from t = 0 to {:.1} s; before faint, after dashed in the plots)",
            w.describe(),
            w.end
        ));
        if !w.done {
            ui.add(egui::ProgressBar::new(w.progress() as f32).desired_width(120.0).show_percentage());
        }
        close = ui.small_button("Close").clicked();
    });
    if w.done {
        if w.hand_flown() {
            ui.small("A hand-flown run has no single commanded axis: measured against the commanded pose on all three axes.");
        }
        // Two tables side by side: the measures take half the height.
        let rows = w.rows();
        let half = rows.len().div_ceil(2);
        ui.horizontal_top(|ui| {
            for (k, part) in rows.chunks(half.max(1)).enumerate() {
                egui::Grid::new(("whatif", k)).num_columns(4).striped(true).show(ui, |ui| {
                    for h in ["measure", "before", "after", "change"] {
                        ui.strong(h);
                    }
                    ui.end_row();
                    for (name, unit, a, b) in part {
                        let (unit, scale) = engineering(unit);
                        ui.label(if unit.is_empty() { name.clone() } else { format!("{name} ({unit})") });
                        ui.label(number(scale * a));
                        ui.label(number(scale * b));
                        ui.label(change(scale * a, scale * b, unit));
                        ui.end_row();
                    }
                });
                ui.add_space(16.0);
            }
        });
        for (which, r) in [("before", &w.before), ("after", &w.after)] {
            if let Some(reason) = &r.stopped {
                ui.colored_label(egui::Color32::RED, format!("{which}: {reason}"));
            }
        }
    }
    close
}

/// The engineering unit a measure in `unit` (SI) is shown in, and the factor to it.
pub fn engineering(unit: &str) -> (&'static str, f64) {
    match unit {
        "m" => ("mm", 1e3),
        "rad" => ("mrad", 1e3),
        "m/s" => ("mm/s", 1e3),
        "rad/s" => ("mrad/s", 1e3),
        "s" => ("s", 1.0),
        "N m" => ("N m", 1.0),
        "" => ("%", 100.0),
        _ => ("", 1.0),
    }
}

/// A value with four significant digits, without an exponent between 0.001 and 99 999.
pub fn number(v: f64) -> String {
    if !v.is_finite() {
        return if v.is_nan() { "—".into() } else { "never".into() };
    }
    let a = v.abs();
    if a == 0.0 || (1e-3..1e5).contains(&a) {
        let decimals = if a == 0.0 { 0 } else { (3 - a.log10().floor() as i32).clamp(0, 6) as usize };
        format!("{v:.decimals$}")
    } else {
        format!("{v:.3e}")
    }
}

/// The change from `a` to `b`: in per cent of `a`, or as the difference in `unit` where
/// `a` is near zero (under a hundredth of `b`: a percentage of thousands would say nothing).
pub fn change(a: f64, b: f64, unit: &str) -> String {
    if !(a.is_finite() && b.is_finite()) {
        return "—".into();
    }
    if a == b {
        return "no change".into();
    }
    if a.abs() < 1e-2 * b.abs() || a == 0.0 {
        let d = b - a;
        let sign = if d > 0.0 { "+" } else { "" };
        return format!("{sign}{} {unit}", number(d)).trim_end().to_string();
    }
    format!("{:+.1} %", 100.0 * (b - a) / a.abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn measures_read_in_engineering_units_and_a_change_from_near_zero_is_a_difference() {
        assert_eq!(engineering("m"), ("mm", 1e3));
        assert_eq!(number(3.308), "3.308");
        assert_eq!(number(0.0123), "0.01230");
        assert_eq!(number(12345.0), "12345");
        assert_eq!(number(2.5e-5), "2.500e-5");
        assert_eq!(number(f64::INFINITY), "never");
        assert_eq!(change(2.0, 3.0, "mm"), "+50.0 %");
        // A micrometre before and a tenth of a millimetre after: not "+9900 %" but the difference.
        assert_eq!(change(1e-6, 0.2, "mm"), "+0.2000 mm");
        assert_eq!(change(0.0, -2.0, "s"), "-2.000 s");
        assert_eq!(change(0.001, 0.955, "mm"), "+0.9540 mm");
        assert_eq!(change(1.0, 1.0, "s"), "no change");
    }
}
