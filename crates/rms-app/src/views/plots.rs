//! The live plots: end-effector rates commanded against actual, link against motor rate
//! over N per joint, the uncommanded deviations, motor torques against their limits, gear
//! deflections against the run's backlash band.

use super::text;
use crate::history::History;
use crate::history::Quantity;
use crate::probes::Probes;
use crate::state::RunState;
use eframe::egui;
use egui_plot::{HLine, Line, LineStyle, Plot, PlotPoints, PlotUi, VLine};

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
    pub fn show(
        &mut self,
        ui: &mut egui::Ui,
        state: &RunState,
        ghosts: Option<(&History, &History)>,
        probes: &mut Probes,
    ) {
        let h = &state.history;
        let twin = (!state.twin_history.is_empty()).then_some(&state.twin_history);
        ui.horizontal_wrapped(|ui| {
            ui.label("Window");
            for (i, (_, label)) in WINDOWS.iter().enumerate() {
                ui.selectable_value(&mut self.window, i, *label);
            }
            // The line styles, once for every plot: the legends above each plot name the
            // colours only, so that no legend lies over the data.
            let mut styles = vec!["solid: this run"];
            if twin.is_some() {
                styles.push("dotted: B (compared)");
            }
            if ghosts.is_some() {
                styles.push("faint: what-if before · dashed: after");
            }
            ui.small(styles.join(" · "));
        });
        let now = h.last_time().unwrap_or(0.0);
        let span = WINDOWS[self.window].0;
        let from = span.map_or(f64::NEG_INFINITY, |w| now - w);
        // A fixed-width window that fills from the left, then scrolls.
        let x0 = span.map_or(0.0, |w| (now - w).max(0.0));
        let x_end = span.map_or(now, |w| x0 + w);
        let src = Sources { live: h, ghosts, twin, from };
        let blue = egui::Color32::from_rgb(90, 160, 240);
        let orange = egui::Color32::from_rgb(240, 150, 60);
        let gray = egui::Color32::GRAY;
        // Three rows that fit the panel: each a title line (two where the plots are narrow)
        // with the legend, and its plot.
        let spacing = ui.spacing().item_spacing;
        let width = ((ui.available_width() - 2.0 * spacing.x) / 3.0).floor().max(120.0);
        let title = if width < WIDE { 2.0 * TITLE_HEIGHT } else { TITLE_HEIGHT };
        let row = ((ui.available_height() - 8.0) / 3.0).floor();
        let size = egui::vec2(width, (row - title - 2.0 * spacing.y).max(50.0));
        let tau_limit = state.latest.map_or(0.0, |s| s.tau_limit[0]);
        // A task's faults, marked in every plot at their times.
        let marks: Vec<f64> =
            state.sheet().map(|s| s.faults.iter().map(|(t, _)| *t).collect()).unwrap_or_default();
        let frame = Frame { x: (x0, x_end), size, title, marks: &marks };
        let backlash = state.params.servo.backlash;
        let joints = [("j1", gray), ("j2", blue), ("j3", orange)];
        let grid = egui::Grid::new("plots").num_columns(3).spacing(spacing).show(ui, |ui| {
            let names = ["θ̇ (rad/s)", "ẋ (m/s)", "ẏ (m/s)"];
            for (c, title) in names.iter().enumerate() {
                let key = [("commanded", gray), ("actual", blue)];
                plot(ui, probes, &format!("rate{c}"), title, &key, frame, |p| {
                    src.add(p, "commanded", Quantity::RateRef(c), gray);
                    src.add(p, "actual", Quantity::Rate(c), blue);
                });
            }
            ui.end_row();
            for j in 0..3 {
                let title = format!("joint {} rates (rad/s)", j + 1);
                let key = [("motor / N", orange), ("link", blue)];
                plot(ui, probes, &format!("joint{j}"), &title, &key, frame, |p| {
                    src.add(p, "motor / N", Quantity::MotorRateOverN(j), orange);
                    src.add(p, "link", Quantity::LinkRate(j), blue);
                });
            }
            ui.end_row();
            let axes = [("θ", gray), ("x", blue), ("y", orange)];
            plot(ui, probes, "dev", "actual − commanded (rad, m)", &axes, frame, |p| {
                for (c, (name, color)) in axes.into_iter().enumerate() {
                    src.add(p, name, Quantity::Deviation(c), color);
                }
            });
            let red = egui::Color32::RED;
            let purple = egui::Color32::from_rgb(150, 80, 200);
            // With the governor on, its scale σ is drawn in the torque plot as σ × limit,
            // a line that falls from the limit while the command is held back.
            let governed = state
                .status
                .as_ref()
                .is_some_and(|s| s.settings.governor == rms_core::Governor::On && tau_limit > 0.0);
            let mut key = vec![joints[0], joints[1], joints[2], ("limit", red)];
            let title = if governed {
                key.push(("σ × limit", purple));
                "motor torque (N m); governor scale σ × limit"
            } else {
                "motor torque (N m)"
            };
            plot(ui, probes, "tau", title, &key, frame, |p| {
                for (j, (name, color)) in joints.into_iter().enumerate() {
                    src.add(p, name, Quantity::Torque(j), color);
                }
                if tau_limit > 0.0 {
                    p.hline(HLine::new("limit", tau_limit).color(red));
                    p.hline(HLine::new("limit", -tau_limit).color(red));
                }
                if governed {
                    let scaled: Vec<[f64; 2]> = h
                        .points(Quantity::GovernorScale, from)
                        .iter()
                        .map(|q| [q.x, q.y * tau_limit])
                        .collect();
                    p.line(
                        Line::new("σ × limit", PlotPoints::from(scaled))
                            .color(purple)
                            .style(LineStyle::dashed_dense()),
                    );
                }
            });
            let green = egui::Color32::DARK_GREEN;
            // On observed link states, the observer's error in place of the deflections,
            // with the ambiguity the motor measurements leave inside the backlash band.
            let observed = state
                .status
                .as_ref()
                .is_some_and(|s| s.settings.link_states == rms_core::LinkStates::Observed);
            if observed {
                let bound = rms_core::observer::ambiguity(&state.params);
                let key = [joints[0], joints[1], joints[2], ("±ambiguity", green)];
                let title = "link angle estimate − link angle (rad)";
                plot(ui, probes, "estimate", title, &key, frame, |p| {
                    for (j, (name, color)) in joints.into_iter().enumerate() {
                        src.add(p, name, Quantity::EstimateError(j), color);
                    }
                    p.hline(HLine::new("±ambiguity", bound).color(green));
                    p.hline(HLine::new("±ambiguity", -bound).color(green));
                });
            } else {
                let key = [joints[0], joints[1], joints[2], ("±Δ", green)];
                plot(ui, probes, "delta", "gear deflection, motor side (rad)", &key, frame, |p| {
                    for (j, (name, color)) in joints.into_iter().enumerate() {
                        src.add(p, name, Quantity::Deflection(j), color);
                    }
                    p.hline(HLine::new("±Δ", backlash).color(green));
                    p.hline(HLine::new("±Δ", -backlash).color(green));
                });
            }
            ui.end_row();
        });
        probes.mark("plots", &grid.response);
    }
}

/// Height of a line of a plot's title (its legend beside it), points.
const TITLE_HEIGHT: f32 = 16.0;
/// The least plot width whose title and legend fit one line, points.
const WIDE: f32 = 330.0;

/// What every plot shares: the time axis `x` (s), the plot's size, its title's height,
/// the faults' times.
#[derive(Clone, Copy)]
struct Frame<'a> {
    x: (f64, f64),
    size: egui::Vec2,
    title: f32,
    marks: &'a [f64],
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

/// A plot titled `title` with its legend `key` (name, colour) on the title line, outside
/// the data; its data area and its legend go into the probes as `plot_ID` and `legend_ID`.
fn plot<'a>(
    ui: &mut egui::Ui,
    probes: &mut Probes,
    id: &str,
    title: &str,
    key: &[(&str, egui::Color32)],
    frame: Frame<'a>,
    build: impl FnOnce(&mut egui_plot::PlotUi<'a>) + 'a,
) {
    ui.vertical(|ui| {
        ui.set_width(frame.size.x);
        ui.horizontal_wrapped(|ui| {
            ui.set_width(frame.size.x);
            ui.set_height(frame.title);
            ui.spacing_mut().item_spacing.y = 0.0;
            text::small(ui, title);
            let legend = ui.horizontal(|ui| {
                ui.spacing_mut().item_spacing.x = 2.0;
                for (name, color) in key {
                    ui.label(egui::RichText::new("■").small().color(*color));
                    ui.small(*name);
                }
            });
            probes.mark(&format!("legend_{id}"), &legend.response);
        });
        let (x0, x1) = frame.x;
        let marks = frame.marks;
        let shown = Plot::new(id)
            .height(frame.size.y)
            .width(frame.size.x)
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
        let data = *shown.transform.frame();
        probes.insert(format!("plot_{id}"), [data.min.x, data.min.y, data.width(), data.height()]);
    });
}
