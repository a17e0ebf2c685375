//! `rmsim figures`: one figure per run of the report's cases, one per compared pair, and
//! the arm's initial configurations (Figs. 10 and 15), drawn with plotters as PNG and SVG.

use plotters::coord::Shift;
use plotters::prelude::*;
use rms_core::kinematics::joint_positions;
use rms_core::{Params, Scenario, Telemetry};
use std::path::Path;

/// One line of a panel.
struct Series {
    label: String,
    color: RGBColor,
    dashed: bool,
    points: Vec<(f64, f64)>,
}

/// One panel: a title and its lines.
struct Panel {
    title: String,
    series: Vec<Series>,
}

const ACTUAL: RGBColor = RGBColor(31, 119, 180);
const OTHER: RGBColor = RGBColor(230, 120, 20);
const COMMAND: RGBColor = RGBColor(20, 20, 20);
const LIMIT: RGBColor = RGBColor(200, 30, 30);
const COORDS: [&str; 3] = ["θ", "x", "y"];
const RATE_UNITS: [&str; 3] = ["rad/s", "m/s", "m/s"];
const POSE_UNITS: [&str; 3] = ["rad", "m", "m"];
/// Plot every `DECIMATE`-th sample (35 ms), enough for the slowest plotted dynamics.
const DECIMATE: usize = 4;

fn err(e: impl std::fmt::Debug) -> String {
    format!("drawing failed: {e:?}")
}

/// Registers the bundled font once, under the family name the figures use.
fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

fn line(
    samples: &[Telemetry],
    label: &str,
    color: RGBColor,
    dashed: bool,
    f: impl Fn(&Telemetry) -> f64,
) -> Series {
    Series {
        label: label.to_string(),
        color,
        dashed,
        points: samples.iter().step_by(DECIMATE).map(|s| (s.t, f(s))).collect(),
    }
}

/// The limit lines `±T` of joint `j`, if the torque limit was on.
fn limit_lines(samples: &[Telemetry], j: usize) -> Vec<Series> {
    if samples.iter().any(|s| s.tau_limit[j] == 0.0) {
        return Vec::new();
    }
    [1.0, -1.0]
        .into_iter()
        .enumerate()
        .map(|(i, sign)| {
            let label = if i == 0 { "limit" } else { "" };
            line(samples, label, LIMIT, true, move |s| sign * s.tau_limit[j])
        })
        .collect()
}

/// The four rows of panels for one run, or for two runs compared (`other` drawn in orange).
fn panels(run: &[Telemetry], other: Option<(&str, &[Telemetry])>, run_label: &str) -> Vec<Panel> {
    let mut out = Vec::new();
    for c in 0..3 {
        let mut series = Vec::new();
        if let Some((label, o)) = other {
            series.push(line(o, label, OTHER, false, move |s| s.pose_rate[c]));
        }
        series.push(line(run, run_label, ACTUAL, false, move |s| s.pose_rate[c]));
        series.push(line(run, "commanded", COMMAND, true, move |s| s.pose_rate_ref[c]));
        out.push(Panel { title: format!("{} rate ({})", COORDS[c], RATE_UNITS[c]), series });
    }
    for c in 0..3 {
        let mut series = Vec::new();
        if let Some((label, o)) = other {
            series.push(line(o, label, OTHER, false, move |s| s.pose[c] - s.pose_ref[c]));
        }
        series.push(line(run, run_label, ACTUAL, false, move |s| s.pose[c] - s.pose_ref[c]));
        out.push(Panel { title: format!("{} − commanded ({})", COORDS[c], POSE_UNITS[c]), series });
    }
    for j in 0..3 {
        let series = match other {
            Some((label, o)) => vec![
                line(o, &format!("link, {label}"), OTHER, false, move |s| s.qld[j]),
                line(run, &format!("link, {run_label}"), ACTUAL, false, move |s| s.qld[j]),
            ],
            None => vec![
                line(run, "motor / N", OTHER, false, move |s| s.qmd_over_n[j]),
                line(run, "link", ACTUAL, false, move |s| s.qld[j]),
            ],
        };
        out.push(Panel { title: format!("joint {} rates (rad/s)", j + 1), series });
    }
    for j in 0..3 {
        let mut series = Vec::new();
        if let Some((label, o)) = other {
            series.push(line(o, label, OTHER, false, move |s| s.tau[j]));
        }
        series.push(line(run, run_label, ACTUAL, false, move |s| s.tau[j]));
        series.extend(limit_lines(run, j));
        out.push(Panel { title: format!("motor torque {} (N m)", j + 1), series });
    }
    out
}

fn y_range(panel: &Panel) -> (f64, f64) {
    let (lo, hi) = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| (lo.min(y), hi.max(y)));
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.06).max(hi.abs().max(lo.abs()) * 1e-3).max(1e-12);
    (lo - pad, hi + pad)
}

fn draw_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    subtitle: &str,
    panels: &[Panel],
    duration: f64,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(err)?;
    let (head, body) = root.split_vertically(70);
    head.draw_text(title, &("sans-serif", 26).into_font().color(&BLACK), (20, 10)).map_err(err)?;
    head.draw_text(subtitle, &("sans-serif", 16).into_font().color(&RGBColor(80, 80, 80)), (20, 44))
        .map_err(err)?;
    for (area, panel) in body.split_evenly((4, 3)).iter().zip(panels) {
        let (lo, hi) = y_range(panel);
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(28)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..duration, lo..hi)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .label_style(("sans-serif", 12))
            .y_label_formatter(&|v| {
                if v.abs() < 1e-12 * (hi - lo).abs().max(f64::MIN_POSITIVE) * 1e6 {
                    "0".into()
                } else {
                    format!("{v:.2e}")
                }
            })
            .light_line_style(TRANSPARENT)
            .bold_line_style(RGBColor(225, 225, 225))
            .draw()
            .map_err(err)?;
        for s in &panel.series {
            let style = ShapeStyle::from(&s.color).stroke_width(if s.dashed { 1 } else { 2 });
            let drawn = if s.dashed {
                chart
                    .draw_series(DashedLineSeries::new(s.points.iter().copied(), 6, 4, style))
                    .map_err(err)?
            } else {
                chart.draw_series(LineSeries::new(s.points.iter().copied(), style)).map_err(err)?
            };
            if !s.label.is_empty() {
                let color = s.color;
                drawn
                    .label(&s.label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color));
            }
        }
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 12))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(err)?;
    }
    root.present().map_err(err)
}

const SIZE: (u32, u32) = (1350, 1100);

/// Figure of one run: `DIR/NAME.png` and `.svg`.
pub fn run_figure(dir: &Path, scenario: &Scenario, samples: &[Telemetry]) -> Result<(), String> {
    register_font();
    let panels = panels(samples, None, "actual");
    let subtitle = describe(scenario);
    let png = dir.join(format!("{}.png", scenario.name));
    let svg = dir.join(format!("{}.svg", scenario.name));
    draw_panels(
        &BitMapBackend::new(&png, SIZE).into_drawing_area(),
        &scenario.title,
        &subtitle,
        &panels,
        scenario.duration,
    )?;
    draw_panels(
        &SVGBackend::new(&svg, SIZE).into_drawing_area(),
        &scenario.title,
        &subtitle,
        &panels,
        scenario.duration,
    )
}

/// Figure comparing two runs on shared axes: `DIR/A_vs_B.png` and `.svg`.
pub fn pair_figure(
    dir: &Path,
    a: (&Scenario, &[Telemetry]),
    b: (&Scenario, &[Telemetry]),
) -> Result<(), String> {
    register_font();
    let label_a = controller_label(a.0);
    let label_b = controller_label(b.0);
    let panels = panels(b.1, Some((&label_a, a.1)), &label_b);
    let title = format!("{} against {}", b.0.title, label_a);
    let subtitle = format!("{} (orange) and {} (blue); {}", a.0.name, b.0.name, describe(b.0));
    let stem = format!("{}_vs_{}", a.0.name, b.0.name);
    let duration = a.0.duration.max(b.0.duration);
    draw_panels(
        &BitMapBackend::new(&dir.join(format!("{stem}.png")), SIZE).into_drawing_area(),
        &title,
        &subtitle,
        &panels,
        duration,
    )?;
    draw_panels(
        &SVGBackend::new(&dir.join(format!("{stem}.svg")), SIZE).into_drawing_area(),
        &title,
        &subtitle,
        &panels,
        duration,
    )
}

fn controller_label(s: &Scenario) -> String {
    match s.controller {
        rms_core::ControllerKind::Rms => "RMS".to_string(),
        rms_core::ControllerKind::Modified => {
            let gains = s.gains.gains();
            let name = gains.preset().map_or("custom gains", |g| g.label());
            let limit = if s.torque_limit { ", torque limit" } else { "" };
            format!("modified ({name}{limit})")
        }
        rms_core::ControllerKind::Off => "off".to_string(),
    }
}

fn describe(s: &Scenario) -> String {
    let profile = match s.command.profile {
        rms_core::Profile::Step => "step".to_string(),
        rms_core::Profile::Ramp { time } => format!("ramp over {time} s"),
        rms_core::Profile::Exponential { tau } => format!("exponential, τ = {tau} s"),
        rms_core::Profile::RampedAcceleration { time } => format!("ramped acceleration over {time} s"),
    };
    let hold = s.command.hold.map_or(String::new(), |h| format!(" for {h} s"));
    format!(
        "{}; {} {} rate {} {}{hold}; {}; {:?} model; torque limit {}",
        if s.payload { "loaded" } else { "unloaded" },
        profile,
        s.command.axis.label(),
        s.command.level,
        if matches!(s.command.axis, rms_core::Axis::X | rms_core::Axis::Y) { "m/s" } else { "rad/s" },
        controller_label(s),
        s.fidelity,
        if s.torque_limit { "on" } else { "off" }
    )
}

/// The arm at link angles `q`, loaded or not, to scale: `DIR/STEM.png` and `.svg`.
pub fn configuration_figure(
    dir: &Path,
    stem: &str,
    title: &str,
    q: [f64; 3],
    payload: bool,
) -> Result<(), String> {
    register_font();
    let params = Params::default();
    let size = (1000, 700);
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    draw_configuration(&BitMapBackend::new(&png, size).into_drawing_area(), title, q, payload, &params)?;
    draw_configuration(&SVGBackend::new(&svg, size).into_drawing_area(), title, q, payload, &params)
}

fn draw_configuration<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    q: [f64; 3],
    payload: bool,
    params: &Params,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(err)?;
    let l = params.arm.lengths;
    let joints = joint_positions(&nalgebra::Vector3::from(q), &l);
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 22))
        .margin(20)
        .margin_bottom(45)
        .x_label_area_size(35)
        .y_label_area_size(45)
        // Equal metres per pixel on both axes (about 38 px/m at 1000 × 700).
        .build_cartesian_2d(-3.0..21.0f64, -7.2..7.3f64)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(err)?;
    if payload {
        // The cylinder side-on: length along the end-effector's y axis (across link 3),
        // diameter along link 3, centred l_pl/2 beyond the end effector.
        let phi = q[0] + q[1] + q[2];
        let (c, s) = (phi.cos(), phi.sin());
        let d = params.payload.diameter;
        let half_len = params.payload.length / 2.0;
        let centre = (joints[2][0] + c * d / 2.0, joints[2][1] + s * d / 2.0);
        let corner = |a: f64, b: f64| (centre.0 + c * a - s * b, centre.1 + s * a + c * b);
        let outline = vec![
            corner(-d / 2.0, -half_len),
            corner(d / 2.0, -half_len),
            corner(d / 2.0, half_len),
            corner(-d / 2.0, half_len),
        ];
        chart
            .draw_series(std::iter::once(Polygon::new(outline, RGBColor(250, 200, 120).filled())))
            .map_err(err)?;
    }
    let mut points = vec![(0.0, 0.0)];
    points.extend(joints.iter().map(|p| (p[0], p[1])));
    chart
        .draw_series(LineSeries::new(points.iter().copied(), ShapeStyle::from(&ACTUAL).stroke_width(6)))
        .map_err(err)?;
    chart.draw_series(points.iter().map(|&p| Circle::new(p, 6, COMMAND.filled()))).map_err(err)?;
    let pose = rms_core::kinematics::forward(&nalgebra::Vector3::from(q), &l);
    let text = format!(
        "θℓ = [{:.4}, {:.4}, {:.4}] rad;  x = {:.3} m, y = {:.3} m, θ = {:.3} rad{}",
        q[0],
        q[1],
        q[2],
        pose[1],
        pose[2],
        pose[0],
        if payload { "; baseline payload" } else { "" }
    );
    root.draw_text(&text, &("sans-serif", 15).into_font().color(&BLACK), (80, 672)).map_err(err)?;
    root.present().map_err(err)
}
