//! The live plots: end-effector rates commanded against actual, link against motor rate
//! over N per joint, the uncommanded deviations, motor torques against their limits, gear
//! deflections against the run's backlash band.

use crate::history::History;
use crate::history::Quantity;
use crate::state::RunState;
use eframe::egui;
use egui_plot::{HLine, Legend, Line, LineStyle, Plot, PlotPoints, PlotUi, VLine};

/// The plot window choices in s (`None`: the whole history).
pub const WINDOWS: [(Option<f64>, &str); 4] =
    [(Some(10.0), "10 s"), (Some(30.0), "30 s"), (Some(60.0), "60 s"), (None, "all")];

/// The plots' own state: the window.
pub struct PlotsView {
    window: usize,
}

impl Default for PlotsView {
    fn default() -> Self {
        Self { window: 1 }
    }
}

impl PlotsView {
    /// Chooses the window: `Some(10.0)`, `Some(30.0)`, `Some(60.0)` s or `None` (all).
    pub fn set_window(&mut self, seconds: Option<f64>) {
        if let Some(i) = WINDOWS.iter().position(|(w, _)| *w == seconds) {
            self.window = i;
        }
    }

    /// The plots (the histories must be prepared: [`History::prepare`]), with a what-if's
    /// two re-runs `ghosts` (before, after) overlaid: before faint, after dashed; and a
    /// side-by-side comparison's second run (`state.twin_history`) dotted, named "(B)".
    pub fn show(&mut self, ui: &mut egui::Ui, state: &RunState, ghosts: Option<(&History, &History)>) {
        ui.horizontal(|ui| {
            ui.label("Window");
            for (i, (_, label)) in WINDOWS.iter().enumerate() {
                ui.selectable_value(&mut self.window, i, *label);
            }
        });
        let h = &state.history;
        let now = h.last_time().unwrap_or(0.0);
        let span = WINDOWS[self.window].0;
        let from = span.map_or(f64::NEG_INFINITY, |w| now - w);
        // A fixed-width window that fills from the left, then scrolls.
        let x0 = span.map_or(0.0, |w| (now - w).max(0.0));
        let x_end = span.map_or(now, |w| x0 + w);
        let twin = (!state.twin_history.is_empty()).then_some(&state.twin_history);
        let src = Sources { live: h, ghosts, twin, from };
        let blue = egui::Color32::from_rgb(90, 160, 240);
        let orange = egui::Color32::from_rgb(240, 150, 60);
        let gray = egui::Color32::GRAY;
        let plot_height = ((ui.available_height() - 20.0) / 3.0).max(80.0);
        let width = (ui.available_width() / 3.0 - 8.0).max(120.0);
        let tau_limit = state.latest.map_or(0.0, |s| s.tau_limit[0]);
        // A task's faults, marked in every plot at their times.
        let marks: Vec<f64> =
            state.sheet().map(|s| s.faults.iter().map(|(t, _)| *t).collect()).unwrap_or_default();
        let marks = &marks;
        let backlash = state.params.servo.backlash;
        egui::Grid::new("plots").num_columns(3).show(ui, |ui| {
            let names = ["θ̇ (rad/s)", "ẋ (m/s)", "ẏ (m/s)"];
            for (c, title) in names.iter().enumerate() {
                plot(ui, &format!("rate{c}"), title, x0, x_end, plot_height, width, marks, |p| {
                    src.add(p, "commanded", Quantity::RateRef(c), gray);
                    src.add(p, "actual", Quantity::Rate(c), blue);
                });
            }
            ui.end_row();
            for j in 0..3 {
                let title = format!("joint {} rates (rad/s)", j + 1);
                plot(ui, &format!("joint{j}"), &title, x0, x_end, plot_height, width, marks, |p| {
                    src.add(p, "motor / N", Quantity::MotorRateOverN(j), orange);
                    src.add(p, "link", Quantity::LinkRate(j), blue);
                });
            }
            ui.end_row();
            plot(ui, "dev", "actual − commanded (rad, m)", x0, x_end, plot_height, width, marks, |p| {
                for (c, (name, color)) in [("θ", gray), ("x", blue), ("y", orange)].into_iter().enumerate() {
                    src.add(p, name, Quantity::Deviation(c), color);
                }
            });
            plot(ui, "tau", "motor torques (N m)", x0, x_end, plot_height, width, marks, |p| {
                for (j, color) in [gray, blue, orange].into_iter().enumerate() {
                    src.add(p, &format!("joint {}", j + 1), Quantity::Torque(j), color);
                }
                if tau_limit > 0.0 {
                    p.hline(HLine::new("limit", tau_limit).color(egui::Color32::RED));
                    p.hline(HLine::new("limit", -tau_limit).color(egui::Color32::RED));
                }
            });
            plot(
                ui,
                "delta",
                "gear deflection, motor side (rad), band ±Δ",
                x0,
                x_end,
                plot_height,
                width,
                marks,
                |p| {
                    for (j, color) in [gray, blue, orange].into_iter().enumerate() {
                        src.add(p, &format!("joint {}", j + 1), Quantity::Deflection(j), color);
                    }
                    p.hline(HLine::new("±Δ", backlash).color(egui::Color32::DARK_GREEN));
                    p.hline(HLine::new("±Δ", -backlash).color(egui::Color32::DARK_GREEN));
                },
            );
            ui.end_row();
        });
    }
}

/// Where a plot's lines come from: the live history and a what-if's two re-runs.
#[derive(Clone, Copy)]
struct Sources<'a> {
    live: &'a History,
    ghosts: Option<(&'a History, &'a History)>,
    twin: Option<&'a History>,
    from: f64,
}

impl<'a> Sources<'a> {
    /// The live line of `q`, the what-if's before (faint) and after (dashed), and the
    /// compared second run's (dotted, "(B)").
    fn add(self, p: &mut PlotUi<'a>, name: &str, q: Quantity, color: egui::Color32) {
        p.line(
            Line::new(name.to_string(), PlotPoints::Borrowed(self.live.points(q, self.from))).color(color),
        );
        if let Some(twin) = self.twin {
            p.line(
                Line::new(format!("{name} (B)"), PlotPoints::Borrowed(twin.points(q, self.from)))
                    .color(color)
                    .width(2.0)
                    .style(LineStyle::dotted_dense()),
            );
        }
        if let Some((before, after)) = self.ghosts {
            p.line(
                Line::new(format!("{name}, before"), PlotPoints::Borrowed(before.points(q, self.from)))
                    .color(color.gamma_multiply(0.35)),
            );
            p.line(
                Line::new(format!("{name}, after"), PlotPoints::Borrowed(after.points(q, self.from)))
                    .color(color)
                    .style(LineStyle::dashed_loose()),
            );
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn plot<'a>(
    ui: &mut egui::Ui,
    id: &str,
    title: &str,
    x0: f64,
    x1: f64,
    height: f32,
    width: f32,
    marks: &'a [f64],
    build: impl FnOnce(&mut egui_plot::PlotUi<'a>) + 'a,
) {
    ui.vertical(|ui| {
        ui.small(title);
        Plot::new(id)
            .height(height - 14.0)
            .width(width)
            .legend(Legend::default())
            .allow_drag(false)
            .allow_zoom(false)
            .allow_scroll(false)
            .show(ui, move |p| {
                p.set_auto_bounds([false, true]);
                p.set_plot_bounds_x(x0..=x1.max(x0 + 1.0));
                for t in marks {
                    p.vline(VLine::new("fault", *t).color(egui::Color32::from_rgb(235, 70, 60)));
                }
                build(p);
            });
    });
}
