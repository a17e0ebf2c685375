//! The Analysis tab: the closed loop linearized at the run's operating point — its poles in
//! the z-plane, the Bode plot from each commanded rate to the arm's, each joint's margins,
//! the plant's motor ports against passivity — for the settings in force and for arm B's
//! when a run is compared; and the passivity monitor along the run.

use super::text;
use crate::analysis::{Analysis, Computed, Linearized};
use crate::history::{History, Quantity};
use crate::probes::Probes;
use eframe::egui;
use egui_plot::{Legend, Line, LineStyle, MarkerShape, Plot, PlotPoints, Points};

/// What the user asked of the tab.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AnalysisAction {
    /// Take the run's state now as the operating point.
    TakePoint,
    /// Take the springs on their engaged branch, or on their tangent.
    Engaged(bool),
}

/// The axes' colours θ̇, ẋ, ẏ (as the live plots draw them).
const AXES: [egui::Color32; 3] =
    [egui::Color32::GRAY, egui::Color32::from_rgb(90, 160, 240), egui::Color32::from_rgb(240, 150, 60)];

/// A's colour and B's.
const COLOURS: [egui::Color32; 2] =
    [egui::Color32::from_rgb(90, 160, 240), egui::Color32::from_rgb(240, 150, 60)];

/// What the passivity rows mean.
const PASSIVITY_HELP: &str = "Each motor port's 3 × 3 transfer matrix G to the motor rates against passivity: \
     ν = λ_min(G + Gᴴ)/(2 σ_max(G)) ≥ 0 where it is passive (one joint: cos arg G). Torque: the mechanical plant, \
     lossless at rest; in motion the frozen model's configuration terms (the mass matrix changing under the \
     springs' torque, Coriolis) make ν negative at low frequency, down to about −0.5 near 1e-3 Hz and falling off \
     as 1/ω². Voltage: with back-EMF and the tachometer loop. Sampled: the voltage held over a sample and the \
     rate read at the samples, where the hold's lag makes it fail towards the Nyquist frequency.";

/// A frequency in Hz, to three significant digits.
fn hz(f: f64) -> String {
    if f >= 100.0 {
        format!("{f:.0}")
    } else if f >= 10.0 {
        format!("{f:.1}")
    } else if f >= 1.0 {
        format!("{f:.2}")
    } else {
        format!("{f:.3}")
    }
}

/// What the Take button does, on hover.
const TAKE_HELP: &str =
    "Linearize the closed loop at the run's present state (an edited gain moves the poles at the same point)";

/// What the engaged checkbox does, on hover.
const ENGAGED_HELP: &str =
    "At rest every spring sits at δ = 0, where its δ² law has no stiffness: take K_G instead of the tangent";

/// The energy plot's title.
const ENERGY_TITLE: &str = "passivity monitor (J): energy supplied through each motor, and what the plant \
     dissipated (supplied less stored: it never falls for a passive plant)";

/// A model that was made: its place (0: A, 1: B), its name and its numbers.
type Made<'a> = (usize, &'a str, &'a Linearized);

/// The tab: returns what the user asked.
pub fn show(
    ui: &mut egui::Ui,
    a: &Analysis,
    history: &History,
    probes: &mut Probes,
) -> Option<AnalysisAction> {
    let action = header(ui, a, probes);
    let models: Vec<(&str, &Computed)> =
        [("A", a.current.as_ref()), ("B (compared), at A's state", a.compared.as_ref())]
            .into_iter()
            .filter_map(|(n, c)| c.map(|c| (n, c)))
            .collect();
    for (name, c) in &models {
        if let Err(why) = &c.result {
            ui.colored_label(
                egui::Color32::from_rgb(230, 160, 40),
                format!("{name}: no linear model: {why}"),
            );
        }
    }
    let ok: Vec<Made> = models
        .iter()
        .enumerate()
        .filter_map(|(i, (n, c))| c.result.as_ref().ok().map(|l| (i, *n, l)))
        .collect();
    egui::ScrollArea::vertical().id_salt("analysis").show(ui, |ui| {
        let spacing = ui.spacing().item_spacing.x;
        let width = ((ui.available_width() - spacing) / 2.0).floor().max(160.0);
        let height = (width * 0.6).clamp(120.0, 210.0);
        ui.horizontal(|ui| {
            ui.vertical(|ui| pole_plot(ui, &ok, width, height, probes));
            ui.vertical(|ui| bode_plot(ui, &ok, width, height, probes));
        });
        ui.horizontal_top(|ui| {
            ui.vertical(|ui| {
                ui.set_width(width);
                table(ui, &ok, probes);
            });
            let rest = ui.available_width();
            ui.vertical(|ui| energy_plot(ui, history, rest, height, probes));
        });
    });
    action
}

/// The operating point's line: its time, the Take button, the spring rule, the replay's
/// progress, and why the point could not be taken.
fn header(ui: &mut egui::Ui, a: &Analysis, probes: &mut Probes) -> Option<AnalysisAction> {
    let mut action = None;
    ui.horizontal_wrapped(|ui| {
        match a.point_time() {
            Some(t) => ui.label(format!("Operating point: the run's state at t = {t:.2} s, frozen there.")),
            None => ui.label("Operating point: not taken yet."),
        };
        let take =
            ui.add_enabled(!a.busy(), egui::Button::new("Take the run's state now")).on_hover_text(TAKE_HELP);
        probes.mark("analysis_take", &take);
        if take.clicked() {
            action = Some(AnalysisAction::TakePoint);
        }
        let mut engaged = a.engaged;
        let r = ui.checkbox(&mut engaged, "springs engaged (K_G)").on_hover_text(ENGAGED_HELP);
        probes.mark("analysis_engaged", &r);
        if r.changed() {
            action = Some(AnalysisAction::Engaged(engaged));
        }
        if a.busy() {
            ui.spinner();
            ui.small("replaying the run to its state…");
        }
    });
    if let Some(e) = &a.error {
        ui.colored_label(egui::Color32::RED, e);
    }
    action
}

/// The closed-loop poles in the z-plane with the unit circle: A's as crosses, B's as circles.
fn pole_plot(ui: &mut egui::Ui, ok: &[Made], width: f32, height: f32, probes: &mut Probes) {
    ui.set_width(width);
    text::small(ui, "closed-loop poles, z-plane (unit circle: the stability limit)");
    let shown = Plot::new("poles")
        .width(width)
        .height(height)
        .data_aspect(1.0)
        .legend(Legend::default())
        .allow_drag(false)
        .allow_scroll(false)
        .show(ui, |p| {
            let circle: Vec<[f64; 2]> = (0..=200)
                .map(|k| {
                    let w = std::f64::consts::TAU * f64::from(k) / 200.0;
                    [w.cos(), w.sin()]
                })
                .collect();
            p.line(Line::new("|z| = 1", PlotPoints::from(circle)).color(egui::Color32::GRAY));
            for (i, name, l) in ok {
                let pts: Vec<[f64; 2]> = l.poles.iter().map(|q| [q.re, q.im]).collect();
                let shape = if *i == 0 { MarkerShape::Cross } else { MarkerShape::Circle };
                p.points(Points::new(*name, pts).shape(shape).radius(4.0).color(COLOURS[*i]));
            }
        });
    let r = *shown.transform.frame();
    probes.insert("plot_poles".into(), [r.min.x, r.min.y, r.width(), r.height()]);
}

/// The gain from each axis' command to its rate against frequency (log): a colour per
/// axis, A solid, B dashed; the key on the title line.
fn bode_plot(ui: &mut egui::Ui, ok: &[Made], width: f32, height: f32, probes: &mut Probes) {
    ui.set_width(width);
    ui.horizontal_wrapped(|ui| {
        ui.spacing_mut().item_spacing.x = 3.0;
        text::small(ui, "commanded → arm rate: gain (dB) against frequency (Hz, log)");
        let axes = ok.first().map_or(["θ̇", "ẋ", "ẏ"], |(_, _, l)| l.bode_axes);
        for (axis, label) in axes.iter().enumerate() {
            ui.label(egui::RichText::new("■").small().color(AXES[axis]));
            text::small(ui, label);
        }
        if ok.len() > 1 {
            ui.small("· solid A, dashed B");
        }
    });
    let shown = Plot::new("bode")
        .width(width)
        .height(height)
        .allow_drag(false)
        .allow_scroll(false)
        .x_axis_formatter(|mark, _| format!("{:.3}", 10f64.powf(mark.value)))
        .x_grid_spacer(egui_plot::uniform_grid_spacer(|_| [1.0, 1.0, 1.0]))
        .y_grid_spacer(egui_plot::uniform_grid_spacer(|_| [10.0, 20.0, 40.0]))
        .show(ui, |p| {
            for (i, name, l) in ok {
                for (axis, label) in l.bode_axes.iter().enumerate() {
                    let pts: Vec<[f64; 2]> = l.bode.iter().map(|r| [r[0].log10(), r[1 + axis]]).collect();
                    let style = if *i == 0 { LineStyle::Solid } else { LineStyle::dashed_dense() };
                    let line = Line::new(format!("{label} {name}"), PlotPoints::from(pts));
                    p.line(line.color(AXES[axis]).style(style));
                }
            }
        });
    let r = *shown.transform.frame();
    probes.insert("plot_bode".into(), [r.min.x, r.min.y, r.width(), r.height()]);
}

/// Stability, the least damped pole, each joint's margins, the motor ports against
/// passivity, the springs' stiffness: a column per model.
fn table(ui: &mut egui::Ui, ok: &[Made], probes: &mut Probes) {
    let shown = egui::Grid::new("analysis_table").striped(true).show(ui, |ui| {
        ui.strong("");
        for (_, name, _) in ok {
            ui.strong(*name);
        }
        ui.end_row();
        ui.label("stable about the point");
        for (_, _, l) in ok {
            ui.label(if l.stable { "yes" } else { "no: a pole outside |z| = 1" });
        }
        ui.end_row();
        ui.label("least damped pole");
        for (_, _, l) in ok {
            let least = l.poles.iter().filter(|p| p.im > 0.0).min_by(|a, b| a.damping.total_cmp(&b.damping));
            let text = least
                .map_or("none oscillates".into(), |p| format!("{:.2} Hz, ζ {:.3}", p.frequency, p.damping));
            ui.label(text);
        }
        ui.end_row();
        for j in 0..3 {
            ui.label(format!("joint {} gain / phase margin", j + 1));
            for (_, _, l) in ok {
                let m = &l.margins[j];
                let gm = m.gain_margin_db.map_or("none".into(), |g| format!("{g:.1} dB"));
                let pm = m.phase_margin_deg.map_or("none".into(), |p| format!("{p:.1}°"));
                ui.label(format!("{gm} / {pm}"));
            }
            ui.end_row();
        }
        for (k, what) in
            ["passive: torque → θ̇m", "passive: voltage → θ̇m", "passive: sampled"].iter().enumerate()
        {
            ui.label(*what).on_hover_text(PASSIVITY_HELP);
            for (_, _, l) in ok {
                port_cell(ui, &l.passivity[k]);
            }
            ui.end_row();
        }
        ui.label("spring stiffness (N m/rad)");
        for (_, _, l) in ok {
            let k = l.stiffness;
            ui.label(format!("{:.3}, {:.3}, {:.3}", k[0], k[1], k[2]));
        }
        ui.end_row();
    });
    probes.mark("analysis_table", &shown.response);
}

/// One port's verdict: passive, or where it is not; the least index on hover.
fn port_cell(ui: &mut egui::Ui, c: &crate::analysis::PortCheck) {
    let bands: Vec<String> = c.active_hz.iter().map(|[a, b]| format!("{}–{}", hz(*a), hz(*b))).collect();
    let cell = match bands.len() {
        0 => "yes".to_string(),
        1 | 2 => format!("no: ν < 0 on {} Hz", bands.join(", ")),
        n => format!("no: ν < 0 on {n} bands, {}–{} Hz", hz(c.active_hz[0][0]), hz(c.active_hz[n - 1][1])),
    };
    let unstable = if c.unstable_modes > 0 {
        let s = if c.unstable_modes == 1 { "" } else { "s" };
        format!("; its frozen model has {} unstable mode{s}, so ν says less", c.unstable_modes)
    } else {
        String::new()
    };
    ui.label(cell).on_hover_text(format!("least ν {:.3} at {} Hz{unstable}", c.least, hz(c.at_hz)));
}

/// The passivity monitor along the run: each motor's supplied energy and the margin.
fn energy_plot(ui: &mut egui::Ui, history: &History, width: f32, height: f32, probes: &mut Probes) {
    ui.set_width(width);
    text::small(ui, ENERGY_TITLE);
    let joints = [egui::Color32::GRAY, COLOURS[0], COLOURS[1]];
    let shown = Plot::new("energy")
        .width(width)
        .height(height)
        .legend(Legend::default().position(egui_plot::Corner::LeftTop))
        .allow_drag(false)
        .allow_scroll(false)
        .show(ui, |p| {
            for (j, color) in joints.iter().enumerate() {
                let points = history.points(Quantity::SuppliedEnergy(j), f64::NEG_INFINITY);
                p.line(Line::new(format!("joint {}", j + 1), PlotPoints::Borrowed(points)).color(*color));
            }
            let margin = history.points(Quantity::PassivityMargin, f64::NEG_INFINITY);
            p.line(
                Line::new("dissipated", PlotPoints::Borrowed(margin))
                    .color(egui::Color32::DARK_GREEN)
                    .width(2.0),
            );
        });
    let r = *shown.transform.frame();
    probes.insert("plot_energy".into(), [r.min.x, r.min.y, r.width(), r.height()]);
}
