//! The sweep panel: two of the modified controller's gains, or of its model's factors
//! (the report's robustness analysis), with their ranges, a scenario and a metric; a heat
//! map that fills as the pool's cells come, with stopped runs crossed, runs at the torque
//! limit dotted, the report's gain sets (and a tuner's path) projected onto the two swept
//! axes; hovering shows a cell's numbers, clicking loads its gains and model.

use crate::probes::Probes;
use crate::sweep::{SweepJob, TuneJob, metrics};
use eframe::egui;
use rms_core::sweep::{AXIS_NAMES, GAIN_NAMES, GainAxis, Grid, gain_of};
use rms_core::{ControllerKind, GainSet, Gains};

/// An axis' symbol and unit: a gain's as the controller panel writes it (`kp_link`:
/// `K_pℓ`, 1/s²), a model factor's as what it scales in the controller's model (`mass`:
/// `model mass`, the controller's value ÷ the plant's).
pub fn gain_symbol(name: &str) -> (&'static str, &'static str) {
    const FACTOR: &str = "× the plant's";
    match name {
        "kp_link" => ("K_pℓ", "1/s²"),
        "kv_link" => ("K_vℓ", "1/s"),
        "kp_motor" => ("k_p", "V/rad"),
        "kv_motor" => ("k_v", "V s/rad"),
        "mass" => ("model mass", FACTOR),
        "spring" => ("model spring", FACTOR),
        "backlash" => ("model backlash", FACTOR),
        "link_friction" => ("model link friction", FACTOR),
        "motor_friction" => ("model motor friction", FACTOR),
        _ => ("?", ""),
    }
}

/// A metric's unit on a scenario commanding `axis`. A measure of the commanded coordinate
/// is in its unit (m for `ẋ`, `ẏ`; rad for `θ̇` and the joints); one of the uncommanded
/// coordinates in theirs: m on a `θ̇` command (x and y), rad on a joint's, both on an `ẋ` or
/// `ẏ` command (θ and the other of x, y).
fn metric_unit(metric: &str, axis: rms_core::Axis) -> &'static str {
    use rms_core::Axis::{Theta, X, Y};
    let Some(m) = rms_core::measures::MEASURES.iter().find(|m| m.name == metric) else { return "" };
    let uncommanded = m.per_coordinate.is_some();
    let (linear, angular, mixed) = match m.unit {
        "rad or m" => ("m", "rad", "rad or m"),
        "rad/s or m/s" => ("m/s", "rad/s", "rad/s or m/s"),
        "1" => return "",
        u => return u,
    };
    match (uncommanded, axis) {
        (false, X | Y) => linear,
        (false, _) => angular,
        (true, Theta) => linear,
        (true, X | Y) => mixed,
        (true, _) => angular,
    }
}

/// What the user asked of the sweep panel.
pub enum SweepAction {
    /// Start this grid with this metric.
    Start(Box<Grid>, String),
    /// Cancel the sweep under way.
    Cancel,
    /// Load the scenario with these gains and run it under these parameters (a cell's
    /// model factors set).
    Load(Box<rms_core::Scenario>, Box<rms_core::Params>),
    /// Tune the gains as this asks.
    Tune(Box<rms_core::tune::Spec>),
    /// Cancel the tuning under way.
    CancelTune,
    /// The inputs do not make a grid.
    Error(String),
}

/// One axis as the form holds it.
#[derive(Clone)]
struct AxisForm {
    gain: usize,
    lo: f64,
    hi: f64,
    n: usize,
    log: bool,
}

impl AxisForm {
    fn axis(&self) -> Result<GainAxis, String> {
        GainAxis::new(AXIS_NAMES[self.gain], self.lo, self.hi, self.n, self.log).map_err(|e| e.to_string())
    }

    fn show(&mut self, ui: &mut egui::Ui, label: &str, probes: &mut Probes) {
        ui.horizontal(|ui| {
            let symbol = |name: &str| {
                let (s, u) = gain_symbol(name);
                format!("{s} ({u})")
            };
            let before = self.gain;
            let combo = egui::ComboBox::from_label(format!("{label} axis"))
                .selected_text(symbol(AXIS_NAMES[self.gain]))
                .show_ui(ui, |ui| {
                    for (i, name) in AXIS_NAMES.iter().enumerate() {
                        if i == GAIN_NAMES.len() {
                            ui.separator();
                            ui.label("errors of the controller's model:");
                        }
                        ui.selectable_value(&mut self.gain, i, symbol(name));
                    }
                });
            probes.mark(&format!("sweep_{label}_axis"), &combo.response);
            let factor = rms_core::sweep::is_factor(AXIS_NAMES[self.gain]);
            if factor != rms_core::sweep::is_factor(AXIS_NAMES[before]) {
                // A gain's range means nothing for a factor (and back): a factor's map
                // starts from half to twice the plant's value, logarithmic.
                (self.lo, self.hi, self.log) = if factor { (0.5, 2.0, true) } else { (0.5, 8.0, false) };
            }
            let range = if factor {
                let (lo, hi) = rms_core::params::MODEL_FACTOR_RANGE;
                lo..=hi
            } else {
                0.0..=Gains::MAX
            };
            let speed = |v: f64| (v.abs() * 0.01).max(1e-3);
            let (slo, shi) = (speed(self.lo), speed(self.hi));
            let lo =
                ui.add(egui::DragValue::new(&mut self.lo).speed(slo).range(range.clone()).prefix("from "));
            let hi = ui.add(egui::DragValue::new(&mut self.hi).speed(shi).range(range).prefix("to "));
            let n =
                ui.add(egui::DragValue::new(&mut self.n).range(1..=rms_core::sweep::MAX_AXIS).prefix("n "));
            let log = ui.checkbox(&mut self.log, "log");
            for (name, r) in [("lo", lo), ("hi", hi), ("n", n), ("log", log)] {
                probes.mark(&format!("sweep_{label}_{name}"), &r);
            }
        });
    }
}

/// The panel's own state: the form.
pub struct SweepView {
    x: AxisForm,
    y: AxisForm,
    scenario: Option<String>,
    metric: usize,
    /// The tuner's start, bound (s at the torque limit) and iterations.
    tune_start: GainSet,
    tune_bound: f64,
    tune_iterations: u64,
    /// The swept and tuned runs read the link-state observer's estimates instead of the
    /// measured link states.
    observed: bool,
    /// The swept and tuned runs fly with the command governor on.
    governed: bool,
}

impl Default for SweepView {
    fn default() -> Self {
        Self {
            // kp_motor across, kp_link up: the plane of the report's Gains 1, 2 and 3.
            x: AxisForm { gain: 2, lo: 0.5, hi: 8.0, n: 16, log: false },
            y: AxisForm { gain: 0, lo: 0.5, hi: 10.0, n: 16, log: false },
            scenario: None,
            metric: 0,
            tune_start: GainSet::Gain2,
            tune_bound: 0.5,
            tune_iterations: 40,
            observed: false,
            governed: false,
        }
    }
}

/// The bundled scenarios of the modified controller (the ones a sweep can vary).
fn sweepable() -> Vec<&'static str> {
    rms_protocol::SCENARIOS
        .iter()
        .filter(|(_, text)| {
            rms_core::Scenario::from_json(text).is_ok_and(|s| s.controller == ControllerKind::Modified)
        })
        .map(|(n, _)| *n)
        .collect()
}

impl SweepView {
    /// Sets the axes (for tests and scripts): gain names, ranges, counts, spacing.
    pub fn set_axes(&mut self, x: (&str, f64, f64, usize, bool), y: (&str, f64, f64, usize, bool)) {
        for (form, (gain, lo, hi, n, log)) in [(&mut self.x, x), (&mut self.y, y)] {
            if let Some(g) = AXIS_NAMES.iter().position(|n| *n == gain) {
                *form = AxisForm { gain: g, lo, hi, n, log };
            }
        }
    }

    /// Sets whether the swept and tuned runs read observed link states and fly with the
    /// command governor (for tests and scripts).
    pub fn set_variant(&mut self, observed: bool, governed: bool) {
        (self.observed, self.governed) = (observed, governed);
    }

    /// The bundled scenario `name` as the sweep and the tuner run it: on observed link
    /// states and with the governor where the form says so.
    fn scenario_of(&self, name: &str) -> Option<rms_core::Scenario> {
        rms_protocol::scenario(name).map(|mut sc| {
            if self.observed {
                sc.link_states = rms_core::LinkStates::Observed;
            }
            if self.governed {
                sc.governor = rms_core::Governor::On;
            }
            sc
        })
    }

    /// Sets the tuner's iterations (for tests and scripts).
    pub fn set_tune_iterations(&mut self, iterations: u64) {
        self.tune_iterations = iterations;
    }

    /// The panel; `current` is the live run's scenario (the default), `tune` the latest
    /// tuning (its best path is drawn on the map), `now` the wall time in s.
    pub fn show(
        &mut self,
        ui: &mut egui::Ui,
        job: Option<&SweepJob>,
        tune: Option<&TuneJob>,
        current: &str,
        now: f64,
        probes: &mut Probes,
    ) -> Option<SweepAction> {
        let mut action = None;
        let choices = sweepable();
        let scenario =
            self.scenario.clone().filter(|s| choices.contains(&s.as_str())).unwrap_or_else(|| {
                if choices.contains(&current) { current.to_string() } else { "fig13".into() }
            });
        let all = metrics();
        ui.horizontal_wrapped(|ui| {
            egui::ComboBox::from_label("scenario swept").selected_text(&scenario).show_ui(ui, |ui| {
                for name in &choices {
                    if ui.selectable_label(*name == scenario, *name).clicked() {
                        self.scenario = Some(name.to_string());
                    }
                }
            });
            egui::ComboBox::from_label("metric").selected_text(all[self.metric]).show_ui(ui, |ui| {
                for (i, name) in all.iter().enumerate() {
                    ui.selectable_value(&mut self.metric, i, *name);
                }
            });
        });
        ui.horizontal_wrapped(|ui| {
            let r = ui.checkbox(&mut self.observed, "on observed link states");
            probes.mark("sweep_observed", &r);
            r.on_hover_text(
                "Each cell and the tuner's runs read the link-state observer's estimates from the motor measurements instead of the measured link angles and rates.",
            );
            let r = ui.checkbox(&mut self.governed, "with the command governor");
            probes.mark("sweep_governed", &r);
            r.on_hover_text("Each cell and the tuner's runs slow the commanded rates ahead of torque saturation.");
        });
        self.x.show(ui, "x", probes);
        self.y.show(ui, "y", probes);
        ui.horizontal(|ui| {
            let running = job.is_some_and(|j| !j.is_over());
            let run = ui.add_enabled(!running, egui::Button::new("Run sweep"));
            probes.mark("sweep_run", &run);
            if run.clicked() {
                action = Some(match self.grid(&scenario) {
                    Ok(grid) => SweepAction::Start(Box::new(grid), all[self.metric].to_string()),
                    Err(e) => SweepAction::Error(format!("sweep: {e}")),
                });
            }
            let cancel = ui.add_enabled(running, egui::Button::new("Cancel"));
            probes.mark("sweep_cancel", &cancel);
            if cancel.clicked() {
                action = Some(SweepAction::Cancel);
            }
            if let Some(j) = job {
                let done = j.done();
                let total = j.cells.len();
                ui.add(
                    egui::ProgressBar::new(done as f32 / total.max(1) as f32)
                        .desired_width(200.0)
                        .text(format!("{done}/{total}")),
                );
                let state = if j.cancelled {
                    "cancelled"
                } else if j.is_over() {
                    "done"
                } else {
                    "running"
                };
                ui.label(format!("{state}, {:.1} s on {} workers", j.seconds(now), j.pool));
            }
        });
        if let Some(e) = job.and_then(|j| j.errors.last()) {
            ui.colored_label(egui::Color32::LIGHT_RED, e);
        }
        if let Some(a) = self.tune_row(ui, &scenario, tune, now, probes) {
            action = Some(a);
        }
        let path = tune.map(|t| t.best_path());
        if let Some(j) = job {
            if let Some(a) = heat_map(ui, j, path.as_deref(), probes) {
                action = Some(a);
            }
        } else {
            ui.label(
                "Pick two gains, their ranges, a scenario and a metric, then run the sweep: each cell is a full run of the scenario with those gains (the other two as in the scenario), run by a pool of workers beside the live run.",
            );
        }
        action
    }

    /// The tuner's row: its settings, the button, and what it found.
    fn tune_row(
        &mut self,
        ui: &mut egui::Ui,
        scenario: &str,
        tune: Option<&TuneJob>,
        now: f64,
        probes: &mut Probes,
    ) -> Option<SweepAction> {
        let mut action = None;
        let running = tune.is_some_and(|t| !t.is_over());
        ui.horizontal_wrapped(|ui| {
            egui::ComboBox::from_label("tune from").selected_text(self.tune_start.label()).show_ui(
                ui,
                |ui| {
                    for set in GainSet::ALL {
                        ui.selectable_value(&mut self.tune_start, set, set.label());
                    }
                },
            );
            ui.label(format!("on {scenario}, at most"));
            ui.add(egui::DragValue::new(&mut self.tune_bound).speed(0.05).range(0.0..=100.0).suffix(" s"));
            ui.label("at the torque limit,");
            ui.add(
                egui::DragValue::new(&mut self.tune_iterations)
                    .range(1..=rms_core::tune::MAX_ITERATIONS)
                    .suffix(" iterations"),
            );
            let go = ui.add_enabled(!running, egui::Button::new("Tune"));
            probes.mark("tune_run", &go);
            if go.clicked() {
                action = Some(match self.scenario_of(scenario) {
                    Some(sc) => SweepAction::Tune(Box::new(rms_core::tune::Spec {
                        params: rms_core::Params::default(),
                        scenarios: vec![sc],
                        start: self.tune_start.gains(),
                        max_limit_time: self.tune_bound,
                        iterations: self.tune_iterations,
                        seed: 1,
                    })),
                    None => SweepAction::Error(format!("tune: no scenario `{scenario}`")),
                });
            }
            if running && ui.button("Cancel tuning").clicked() {
                action = Some(SweepAction::CancelTune);
            }
        });
        let Some(t) = tune else { return action };
        let g = |x: &Gains| {
            format!(
                "K_pℓ {:.3}, K_vℓ {:.3}, k_p {:.3}, k_v {:.3}",
                x.kp_link, x.kv_link, x.kp_motor, x.kv_motor
            )
        };
        let seconds = t.finished.unwrap_or(now) - t.started;
        match (&t.result, &t.error) {
            (Some(r), _) => {
                ui.horizontal_wrapped(|ui| {
                    ui.label(format!(
                        "Tuned on {} in {} evaluations ({seconds:.1} s): cost {:.3} → {:.3}, {} (the pink line on the map: the best so far)",
                        r.scenarios.join(", "),
                        r.path.len(),
                        r.start.cost,
                        r.best.cost,
                        g(&r.best.gains)
                    ));
                    let load = ui.button("Load the tuned gains");
                    probes.mark("tune_load", &load);
                    if load.clicked() && let Some(mut sc) = t.spec.scenarios.first().cloned() {
                        sc.gains = rms_core::scenario::GainChoice::Custom(r.best.gains);
                        action = Some(SweepAction::Load(Box::new(sc), Box::default()));
                    }
                });
            }
            (None, Some(e)) => {
                ui.colored_label(egui::Color32::LIGHT_RED, format!("tune: {e}"));
            }
            (None, None) => {
                let best = t.best_so_far().map_or_else(
                    || "none yet".to_string(),
                    |s| format!("cost {:.3} at {}", s.cost, g(&s.gains)),
                );
                ui.label(format!(
                    "Tuning… {seconds:.1} s, {} of at most {} evaluations; best so far: {best} (the pink line on the map; Nelder–Mead in a worker of its own)",
                    t.path().len(),
                    5 + 4 * t.spec.iterations,
                ));
            }
        }
        action
    }

    fn grid(&self, scenario: &str) -> Result<Grid, String> {
        let sc = self.scenario_of(scenario).ok_or_else(|| format!("no scenario `{scenario}`"))?;
        Grid::new(sc, rms_core::Params::default(), self.x.axis()?, self.y.axis()?).map_err(|e| e.to_string())
    }
}

/// Where value `v` falls on `axis`, as a fraction of the map's width (cell centres at
/// `(i + 0.5) / n`); `None` outside the swept range.
fn fraction(axis: &GainAxis, v: f64) -> Option<f32> {
    let n = axis.values.len();
    let (lo, hi) = (axis.values[0], axis.values[n - 1]);
    if n == 1 {
        return (v == lo).then_some(0.5);
    }
    let t = |x: f64| if axis.log { x.ln() } else { x };
    let f = (t(v) - t(lo)) / (t(hi) - t(lo));
    (0.0..=1.0).contains(&f).then(|| ((0.5 + f * (n - 1) as f64) / n as f64) as f32)
}

fn viridis(f: f64) -> egui::Color32 {
    let c = colorous::VIRIDIS.eval_continuous(f.clamp(0.0, 1.0));
    egui::Color32::from_rgb(c.r, c.g, c.b)
}

/// The heat map with its colour scale; returns a click's action.
fn heat_map(
    ui: &mut egui::Ui,
    job: &SweepJob,
    path: Option<&[Gains]>,
    probes: &mut Probes,
) -> Option<SweepAction> {
    let grid = &job.grid;
    let (nx, ny) = (grid.x.values.len(), grid.y.values.len());
    let values: Vec<Option<f64>> = (0..grid.len()).map(|k| job.value(k)).collect();
    let finite: Vec<f64> = values.iter().flatten().copied().filter(|v| v.is_finite()).collect();
    let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let log_scale = lo > 0.0 && hi / lo > 10.0;
    let scale = |v: f64| {
        if hi <= lo {
            0.5
        } else if log_scale {
            (v.ln() - lo.ln()) / (hi.ln() - lo.ln())
        } else {
            (v - lo) / (hi - lo)
        }
    };
    let unit = metric_unit(&job.metric, grid.scenario.command.axis);
    let unit_text = if unit.is_empty() { String::new() } else { format!(" ({unit})") };
    ui.label(format!(
        "{}{unit_text}{} on {}",
        job.metric,
        if log_scale { ", colours on a log scale" } else { "" },
        grid.scenario.name
    ));
    // The map, its axes and colour bar, leaving room below for the caption (three lines).
    let side = (ui.available_width() - 150.0).min(ui.available_height() - 50.0 - 54.0).max(120.0);
    let (outer, response) =
        ui.allocate_exact_size(egui::vec2(side + 150.0, side + 50.0), egui::Sense::click());
    let map = egui::Rect::from_min_size(outer.min + egui::vec2(60.0, 6.0), egui::vec2(side, side));
    probes.insert("sweep_map".into(), [map.min.x, map.min.y, map.width(), map.height()]);
    probes.insert("sweep_figure".into(), [outer.min.x, outer.min.y, outer.width(), outer.height()]);
    let painter = ui.painter_at(outer);
    let (cw, ch) = (map.width() / nx as f32, map.height() / ny as f32);
    let cell_rect = |i: usize, j: usize| {
        egui::Rect::from_min_size(
            egui::pos2(map.min.x + i as f32 * cw, map.max.y - (j + 1) as f32 * ch),
            egui::vec2(cw, ch),
        )
    };
    let text = ui.visuals().text_color();
    for (k, (cell, value)) in job.cells.iter().zip(&values).enumerate() {
        let (i, j) = (k % nx, k / nx);
        let r = cell_rect(i, j);
        let fill = match (cell, *value) {
            (None, _) => egui::Color32::from_gray(35),
            (Some(_), Some(v)) if v.is_finite() => viridis(scale(v)),
            _ => egui::Color32::from_gray(70),
        };
        painter.rect_filled(r, 0.0, fill);
        if let Some(c) = cell {
            if c.stopped.is_some() {
                let s = egui::Stroke::new(1.5, egui::Color32::from_rgb(230, 40, 40));
                let m = r.shrink(r.width().min(r.height()) * 0.2);
                painter.line_segment([m.left_top(), m.right_bottom()], s);
                painter.line_segment([m.right_top(), m.left_bottom()], s);
            } else if c.measures.time_at_torque_limit > 0.0 {
                painter.circle_filled(r.center(), (cw.min(ch) * 0.12).max(1.5), egui::Color32::WHITE);
            }
        }
    }
    // A gain set's place: its gain on a gain axis, the exact model (factor 1) on a factor's.
    let on = |axis: &GainAxis, g: &Gains| if axis.is_factor() { Some(1.0) } else { gain_of(g, &axis.gain) };
    let at = |g: &Gains| -> Option<egui::Pos2> {
        let fx = fraction(&grid.x, on(&grid.x, g)?)?;
        let fy = fraction(&grid.y, on(&grid.y, g)?)?;
        Some(egui::pos2(map.min.x + fx * map.width(), map.max.y - fy * map.height()))
    };
    if let Some(path) = path {
        let points: Vec<egui::Pos2> = path.iter().filter_map(at).collect();
        painter.add(egui::Shape::line(
            points.clone(),
            egui::Stroke::new(1.5, egui::Color32::from_rgb(255, 120, 200)),
        ));
        if let Some(last) = points.last() {
            painter.circle_stroke(*last, 5.0, egui::Stroke::new(2.0, egui::Color32::from_rgb(255, 120, 200)));
        }
    }
    let both_factors = grid.x.is_factor() && grid.y.is_factor();
    let marks: Vec<(&str, Gains)> = if both_factors {
        vec![("exact model", grid.base_gains())]
    } else {
        GainSet::ALL.iter().map(|set| (set.label(), set.gains())).collect()
    };
    for (name, gains) in marks {
        if let Some(p) = at(&gains) {
            let tri = vec![p + egui::vec2(0.0, -7.0), p + egui::vec2(6.0, 5.0), p + egui::vec2(-6.0, 5.0)];
            painter.add(egui::Shape::convex_polygon(
                tri,
                egui::Color32::from_rgb(255, 90, 60),
                egui::Stroke::NONE,
            ));
            painter.text(
                p + egui::vec2(8.0, 0.0),
                egui::Align2::LEFT_CENTER,
                name,
                egui::FontId::proportional(12.0),
                egui::Color32::WHITE,
            );
        }
    }
    // Axes: the swept values at the ends, the gain names.
    let small = egui::FontId::proportional(11.0);
    let (x0, x1) = (grid.x.values[0], grid.x.values[nx - 1]);
    let (y0, y1) = (grid.y.values[0], grid.y.values[ny - 1]);
    let label = |at: egui::Pos2, align: egui::Align2, t: String| {
        painter.text(at, align, t, small.clone(), text);
    };
    let log = |l: bool| if l { ", log" } else { "" };
    let axis_name = |g: &str| {
        let (s, u) = gain_symbol(g);
        format!("{s} ({u}")
    };
    let (below, left) = (egui::vec2(0.0, 4.0), egui::vec2(4.0, 0.0));
    label(map.left_bottom() + below, egui::Align2::LEFT_TOP, format!("{x0:.3}"));
    label(map.right_bottom() + below, egui::Align2::RIGHT_TOP, format!("{x1:.3}"));
    label(
        map.center_bottom() + egui::vec2(0.0, 18.0),
        egui::Align2::CENTER_TOP,
        format!("{}{})", axis_name(&grid.x.gain), log(grid.x.log)),
    );
    label(map.left_bottom() - left, egui::Align2::RIGHT_BOTTOM, format!("{y0:.3}"));
    label(map.left_top() - left, egui::Align2::RIGHT_TOP, format!("{y1:.3}"));
    // The y axis' name reads upwards beside the map (a long one would run off the panel).
    let name = painter.layout_no_wrap(
        format!("{}{})", axis_name(&grid.y.gain), log(grid.y.log)),
        small.clone(),
        text,
    );
    let at = egui::pos2(map.left() - 6.0 - name.size().y, map.center().y + name.size().x / 2.0);
    painter.add(egui::epaint::TextShape::new(at, name, text).with_angle(-std::f32::consts::FRAC_PI_2));
    // The colour scale.
    let bar =
        egui::Rect::from_min_size(map.right_top() + egui::vec2(14.0, 0.0), egui::vec2(14.0, map.height()));
    for s in 0..50 {
        let f = s as f64 / 50.0;
        let r = egui::Rect::from_min_max(
            egui::pos2(bar.min.x, bar.max.y - (s + 1) as f32 * bar.height() / 50.0),
            egui::pos2(bar.max.x, bar.max.y - s as f32 * bar.height() / 50.0),
        );
        painter.rect_filled(r, 0.0, viridis(f));
    }
    if !finite.is_empty() {
        label(bar.right_top() + left, egui::Align2::LEFT_TOP, format!("{hi:.3e}"));
        label(bar.right_bottom() + left, egui::Align2::LEFT_BOTTOM, format!("{lo:.3e}"));
    }
    if !unit.is_empty() {
        label(bar.right_center() + left, egui::Align2::LEFT_CENTER, unit.to_string());
    }
    // What the map holds fixed, and the key to its marks.
    let base = grid.base_gains();
    let others: Vec<String> = GAIN_NAMES
        .iter()
        .filter(|g| **g != grid.x.gain && **g != grid.y.gain)
        .map(|g| {
            let (s, u) = gain_symbol(g);
            format!("{s} = {} {u}", gain_of(&base, g).unwrap_or(f64::NAN))
        })
        .collect();
    let marked = if both_factors {
        "▲ the exact model (every factor 1)"
    } else if grid.x.is_factor() || grid.y.is_factor() {
        "▲ the report's gain sets at the exact model (their other three gains are their own)"
    } else {
        "▲ the report's gain sets, projected (their other two gains are their own)"
    };
    let model = if grid.x.is_factor() || grid.y.is_factor() {
        "; the other model factors the scenario's (1 unless it sets them)"
    } else {
        ""
    };
    let caption = ui.small(format!(
        "{} with {} (the scenario's){model}. Grey ×: stopped (diverged); •: reached the torque limit; {marked}; pink: the tuner's best so far.",
        grid.scenario.name,
        others.join(", ")
    ));
    probes.mark("sweep_caption", &caption);
    // Hover and click.
    let pointer = response.hover_pos().filter(|p| map.contains(*p))?;
    let i = (((pointer.x - map.min.x) / cw) as usize).min(nx - 1);
    let j = (((map.max.y - pointer.y) / ch) as usize).min(ny - 1);
    let k = j * nx + i;
    painter.rect_stroke(
        cell_rect(i, j),
        0.0,
        egui::Stroke::new(1.5, egui::Color32::WHITE),
        egui::StrokeKind::Inside,
    );
    let gains = grid.gains(k);
    let value = match (&job.cells[k], values[k]) {
        (None, _) => "not run yet".to_string(),
        (Some(c), _) if c.stopped.is_some() => {
            format!("stopped: {}", c.stopped.as_ref().map(|r| r.to_string()).unwrap_or_default())
        }
        (Some(_), Some(v)) => format!("{} = {v:.4e}{unit_text}", job.metric),
        (Some(_), None) => format!("{}: no value (never settles)", job.metric),
    };
    let limit = job.cells[k].as_ref().map_or(0.0, |c| c.measures.time_at_torque_limit);
    let (sx, ux) = gain_symbol(&grid.x.gain);
    let (sy, uy) = gain_symbol(&grid.y.gain);
    response.clone().on_hover_text(format!(
        "{sx} = {:.4} {ux}, {sy} = {:.4} {uy}\n{value}\ntime at the torque limit {limit:.2} s\n(K_pℓ {:.3} 1/s², K_vℓ {:.3} 1/s, k_p {:.3} V/rad, k_v {:.3} V s/rad)\nclick: {}",
        grid.x.values[i],
        grid.y.values[j],
        gains.kp_link,
        gains.kv_link,
        gains.kp_motor,
        gains.kv_motor,
        if grid.x.is_factor() || grid.y.is_factor() {
            "load these gains and this model error and run"
        } else {
            "load these gains and run"
        }
    ));
    response.clicked().then(|| SweepAction::Load(Box::new(grid.scenario(k)), Box::new(grid.params(k))))
}
