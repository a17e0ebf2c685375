//! `rmsim figures`: one figure per run of the report's cases, one per compared pair, and
//! the arm's initial configurations (Figs. 10 and 15), drawn with plotters as PNG and SVG.

use plotters::coord::Shift;
use plotters::prelude::*;
use rms_core::kinematics::joint_positions;
use rms_core::{Params, Scenario, Telemetry};
use std::ops::Range;
use std::path::Path;

/// One line of a panel.
struct Series {
    label: String,
    color: RGBColor,
    dashed: bool,
    /// Drawn 1 px wide (over a wider line it follows, so that both show where they meet).
    thin: bool,
    points: Vec<(f64, f64)>,
}

/// One panel: what it shows, the unit of its values, and its lines.
struct Panel {
    name: String,
    /// SI unit of the values (`rad`, `m`, `rad/s`, `m/s`, `N m`): small values are drawn in
    /// milli-units (`mrad`, `mm`, `mrad/s`, `mm/s`) so that the ticks read at a glance.
    unit: &'static str,
    /// Its time axis in s, where it shows only some seconds of the run (a step run's
    /// transient); `None`: the whole run.
    span: Option<Range<f64>>,
    series: Vec<Series>,
}

/// Where a panel was drawn, in pixels of the figure: its plot area and its legend strip,
/// each `[x0, x1, y0, y1]` (ends exclusive).
#[derive(Debug, Clone, Copy)]
// Read by the clipping test.
#[cfg_attr(not(test), allow(dead_code))]
struct PanelLayout {
    plot: [i32; 4],
    legend: [i32; 4],
}

const ACTUAL: RGBColor = RGBColor(31, 119, 180);
const OTHER: RGBColor = RGBColor(230, 120, 20);
const COMMAND: RGBColor = RGBColor(20, 20, 20);
const LIMIT: RGBColor = RGBColor(200, 30, 30);
const BAND: RGBColor = RGBColor(40, 150, 60);
const COORDS: [&str; 3] = ["θ", "x", "y"];
const RATE_UNITS: [&str; 3] = ["rad/s", "m/s", "m/s"];
const POSE_UNITS: [&str; 3] = ["rad", "m", "m"];
/// Plot every `DECIMATE`-th sample (35 ms), enough for the slowest plotted dynamics.
const DECIMATE: usize = 4;
/// A step run's figure repeats the end-effector rates over `TRANSIENT` s from its command's start, where
/// the step's transients are (they settle within about 10 s), drawn at every sample.
pub const TRANSIENT: f64 = 15.0;

fn err(e: impl std::fmt::Debug) -> String {
    format!("drawing failed: {e:?}")
}

/// Draws with `draw` on an RGB bitmap of `size` pixels in memory and writes it to `path` as
/// a PNG file; returns what `draw` returns.
pub(crate) fn png_file<T>(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<T, String>,
) -> Result<T, String> {
    let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
    let out = draw(&BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area())?;
    let failed = |e: &dyn std::fmt::Display| format!("writing {} failed: {e}", path.display());
    let file = std::fs::File::create(path).map_err(|e| failed(&e))?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), size.0, size.1);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(|e| failed(&e))?;
    writer.write_image_data(&pixels).map_err(|e| failed(&e))?;
    writer.finish().map_err(|e| failed(&e))?;
    Ok(out)
}

/// Registers the bundled font once, under the family name the figures use.
pub(crate) fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

/// A line of `f` over every [`DECIMATE`]-th sample.
fn line(
    samples: &[Telemetry],
    label: &str,
    color: RGBColor,
    dashed: bool,
    f: impl Fn(&Telemetry) -> f64,
) -> Series {
    line_every(samples, label, color, dashed, DECIMATE, f)
}

/// A line of `f` over every `decimate`-th sample.
fn line_every(
    samples: &[Telemetry],
    label: &str,
    color: RGBColor,
    dashed: bool,
    decimate: usize,
    f: impl Fn(&Telemetry) -> f64,
) -> Series {
    Series {
        label: label.to_string(),
        color,
        dashed,
        thin: dashed,
        points: samples.iter().step_by(decimate).map(|s| (s.t, f(s))).collect(),
    }
}

/// The limit lines `±T` of joint `j`, if the torque limit was on, labelled `label`.
fn limit_lines(samples: &[Telemetry], j: usize, label: &str) -> Vec<Series> {
    if samples.iter().any(|s| s.tau_limit[j] == 0.0) {
        return Vec::new();
    }
    [1.0, -1.0]
        .into_iter()
        .enumerate()
        .map(|(i, sign)| {
            let label = if i == 0 { label } else { "" };
            line(samples, label, LIMIT, true, move |s| sign * s.tau_limit[j])
        })
        .collect()
}

/// The backlash band `±Δ` over the run's time.
fn band_lines(samples: &[Telemetry], backlash: f64) -> Vec<Series> {
    [1.0, -1.0]
        .into_iter()
        .enumerate()
        .map(|(i, sign)| {
            let label = if i == 0 { "backlash ±Δ" } else { "" };
            line(samples, label, BAND, true, move |_| sign * backlash)
        })
        .collect()
}

/// The samples in the time span `span` (s), every one of them.
fn within<'a>(samples: &'a [Telemetry], span: &Range<f64>) -> &'a [Telemetry] {
    let from = samples.partition_point(|s| s.t < span.start);
    let to = samples.partition_point(|s| s.t <= span.end);
    &samples[from..to.max(from)]
}

/// The transient row's span for a scenario: [`TRANSIENT`] s from its command's start.
pub fn transient_span(s: &Scenario) -> Range<f64> {
    s.command.start..s.command.start + TRANSIENT
}

/// Whether a scenario's figure gets the transient row: a step command in a run that goes
/// on past [`TRANSIENT`] s after the command's start.
pub fn shows_transient(s: &Scenario) -> bool {
    matches!(s.command.profile, rms_core::Profile::Step) && s.duration > s.command.start + TRANSIENT
}

/// The rows of panels for one run, or for two runs compared (`other` drawn in orange):
/// end-effector rates, with `transient` (a span in s) those rates again over that span,
/// uncommanded deviations, joint rates, motor torques with their limits, gear deflections
/// with the backlash band.
fn panels(
    run: &[Telemetry],
    other: Option<(&str, &[Telemetry])>,
    run_label: &str,
    transient: Option<Range<f64>>,
) -> Vec<Panel> {
    let mut out = Vec::new();
    let rates = |run: &[Telemetry], other: Option<(&str, &[Telemetry])>, decimate: usize, c: usize| {
        let mut series = Vec::new();
        if let Some((label, o)) = other {
            series.push(line_every(o, label, OTHER, false, decimate, move |s| s.pose_rate[c]));
        }
        series.push(line_every(run, run_label, ACTUAL, false, decimate, move |s| s.pose_rate[c]));
        series.push(line_every(run, "commanded", COMMAND, true, decimate, move |s| s.pose_rate_ref[c]));
        series
    };
    for c in 0..3 {
        let series = rates(run, other, DECIMATE, c);
        out.push(Panel { name: format!("{} rate", COORDS[c]), unit: RATE_UNITS[c], span: None, series });
    }
    if let Some(span) = transient {
        for c in 0..3 {
            let series = rates(within(run, &span), other.map(|(l, o)| (l, within(o, &span))), 1, c);
            let name = if span.start == 0.0 {
                format!("{} rate, first {} s", COORDS[c], span.end)
            } else {
                format!("{} rate, {} to {} s", COORDS[c], span.start, span.end)
            };
            out.push(Panel { name, unit: RATE_UNITS[c], span: Some(span.clone()), series });
        }
    }
    for c in 0..3 {
        let mut series = Vec::new();
        if let Some((label, o)) = other {
            series.push(line(o, label, OTHER, false, move |s| s.pose[c] - s.pose_ref[c]));
        }
        series.push(line(run, run_label, ACTUAL, false, move |s| s.pose[c] - s.pose_ref[c]));
        out.push(Panel {
            name: format!("{} − commanded", COORDS[c]),
            unit: POSE_UNITS[c],
            span: None,
            series,
        });
    }
    for j in 0..3 {
        let series = match other {
            Some((label, o)) => vec![
                line(o, &format!("link, {label}"), OTHER, false, move |s| s.qld[j]),
                line(run, &format!("link, {run_label}"), ACTUAL, false, move |s| s.qld[j]),
            ],
            // The motor's thin line over the link's: where they coincide both show.
            None => vec![
                line(run, "link", ACTUAL, false, move |s| s.qld[j]),
                Series { thin: true, ..line(run, "motor / N", OTHER, false, move |s| s.qmd_over_n[j]) },
            ],
        };
        out.push(Panel { name: format!("joint {} rates", j + 1), unit: "rad/s", span: None, series });
    }
    for j in 0..3 {
        let mut series = Vec::new();
        if let Some((label, o)) = other {
            series.push(line(o, label, OTHER, false, move |s| s.tau[j]));
        }
        series.push(line(run, run_label, ACTUAL, false, move |s| s.tau[j]));
        let own = limit_lines(run, j, &format!("limit, {run_label}"));
        let theirs =
            other.map(|(label, o)| limit_lines(o, j, &format!("limit, {label}"))).unwrap_or_default();
        match (own.is_empty(), theirs.is_empty()) {
            // The same limit for both runs: drawn once.
            (false, false) if own[0].points == theirs[0].points => {
                series.extend(own.into_iter().enumerate().map(|(i, mut s)| {
                    s.label = if i == 0 { "limit".into() } else { String::new() };
                    s
                }))
            }
            _ if other.is_none() => series.extend(own.into_iter().enumerate().map(|(i, mut s)| {
                s.label = if i == 0 { "limit".into() } else { String::new() };
                s
            })),
            _ => {
                series.extend(own);
                series.extend(theirs);
            }
        }
        out.push(Panel { name: format!("motor torque {}", j + 1), unit: "N m", span: None, series });
    }
    let backlash = Params::default().servo.backlash;
    for j in 0..3 {
        let mut series = Vec::new();
        if let Some((label, o)) = other {
            series.push(line(o, label, OTHER, false, move |s| s.gear_deflection[j]));
        }
        series.push(line(run, run_label, ACTUAL, false, move |s| s.gear_deflection[j]));
        series.extend(band_lines(run, backlash));
        out.push(Panel {
            name: format!("gear deflection {} (motor side)", j + 1),
            unit: "rad",
            span: None,
            series,
        });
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

/// The scale and unit a panel's values are drawn in: milli-units where every value is
/// under 0.5 of the SI unit (and the unit has a milli form).
fn display_unit(panel: &Panel) -> (f64, String) {
    let largest = panel.series.iter().flat_map(|s| s.points.iter().map(|p| p.1.abs())).fold(0.0, f64::max);
    match panel.unit {
        "rad" | "m" | "rad/s" | "m/s" if largest < 0.5 => (1e3, format!("m{}", panel.unit)),
        unit => (1.0, unit.to_string()),
    }
}

/// Height in pixels of a panel's caption and legend strip, above its plot.
const PANEL_HEAD: u32 = 52;

fn draw_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    subtitles: &[String],
    panels: &[Panel],
    duration: f64,
    segmented: bool,
) -> Result<Vec<PanelLayout>, String> {
    root.fill(&WHITE).map_err(err)?;
    let (head, body) = root.split_vertically(44 + 22 * subtitles.len() as u32);
    head.draw_text(title, &("sans-serif", 26).into_font().color(&BLACK), (20, 10)).map_err(err)?;
    for (i, subtitle) in subtitles.iter().enumerate() {
        let y = 44 + 22 * i as i32;
        head.draw_text(subtitle, &("sans-serif", 16).into_font().color(&RGBColor(80, 80, 80)), (20, y))
            .map_err(err)?;
    }
    let rows = panels.len().div_ceil(3);
    let mut layouts = Vec::new();
    for (area, panel) in body.split_evenly((rows, 3)).iter().zip(panels) {
        let (scale, unit) = display_unit(panel);
        let (lo, hi) = y_range(panel);
        let (lo, hi) = (lo * scale, hi * scale);
        let (strip, plot_area) = area.split_vertically(PANEL_HEAD);
        let mut chart = ChartBuilder::on(&plot_area)
            .margin(8)
            .margin_top(2)
            // Room for half of the last time label ("40.0") beyond the plot's right edge.
            .margin_right(22)
            .x_label_area_size(28)
            .y_label_area_size(62)
            .build_cartesian_2d(panel.span.clone().unwrap_or(0.0..duration), lo..hi)
            .map_err(err)?;
        // Tick labels with as many decimals as the tick spacing needs, no exponents.
        let step = (hi - lo) / 8.0;
        let decimals = if step > 0.0 { (-step.log10().floor()).max(0.0) as usize } else { 0 };
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .label_style(("sans-serif", 12))
            .y_label_formatter(&|v| {
                let text = format!("{v:.decimals$}");
                if text.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
                    "0".into()
                } else {
                    text
                }
            })
            .light_line_style(TRANSPARENT)
            .bold_line_style(RGBColor(225, 225, 225))
            .draw()
            .map_err(err)?;
        let (xs, ys) = chart.plotting_area().get_pixel_range();
        for s in &panel.series {
            let style = ShapeStyle::from(&s.color).stroke_width(if s.thin { 1 } else { 2 });
            let points: Vec<(f64, f64)> = s.points.iter().map(|&(t, v)| (t, v * scale)).collect();
            if s.dashed {
                chart.draw_series(DashedLineSeries::new(points, 6, 4, style)).map_err(err)?;
            } else if segmented {
                // Segment by segment: the bitmap backend's thick polyline mitres its joins
                // without limit, overshooting sharp turns far beyond the data and the plot.
                chart
                    .draw_series(points.windows(2).map(|w| PathElement::new(vec![w[0], w[1]], style)))
                    .map_err(err)?;
            } else {
                // SVG renderers limit the mitre (a polyline is also far smaller).
                chart.draw_series(LineSeries::new(points, style)).map_err(err)?;
            }
        }
        // Caption and legend above the plot, never over the data.
        let (sx, sy) = strip.get_pixel_range();
        let caption = format!("{} ({unit})", panel.name);
        strip
            .draw_text(&caption, &("sans-serif", 15).into_font().color(&BLACK), (xs.start - sx.start, 2))
            .map_err(err)?;
        // One line of entries, a second where they would run past the panel (into the next).
        let left = xs.start - sx.start;
        let (mut x, mut legend_y) = (left, 22);
        for s in panel.series.iter().filter(|s| !s.label.is_empty()) {
            let style = ShapeStyle::from(&s.color).stroke_width(2);
            let font = ("sans-serif", 12).into_font().color(&BLACK);
            let width =
                strip.estimate_text_size(&s.label, &font).map_or(8 * s.label.len() as u32, |(w, _)| w) as i32;
            if x > left && x + 22 + width > sx.end - sx.start {
                (x, legend_y) = (left, legend_y + 15);
            }
            strip
                .draw(&PathElement::new(vec![(x, legend_y + 6), (x + 18, legend_y + 6)], style))
                .map_err(err)?;
            strip.draw_text(&s.label, &font, (x + 22, legend_y)).map_err(err)?;
            x += 22 + width + 14;
        }
        layouts.push(PanelLayout {
            plot: [xs.start, xs.end, ys.start, ys.end],
            legend: [sx.start, sx.end, sy.start, sy.end],
        });
    }
    root.present().map_err(err)?;
    Ok(layouts)
}

/// The size of a figure of five rows of panels, in pixels.
const SIZE: (u32, u32) = (1350, 1400);

/// The size of a figure of `panels` (three to a row): each row past five adds a fifth of
/// [`SIZE`]'s height but the title band's share.
fn size(panels: &[Panel]) -> (u32, u32) {
    let rows = panels.len().div_ceil(3) as u32;
    (SIZE.0, SIZE.1 + rows.saturating_sub(5) * 260)
}

/// Figure of one run: `DIR/NAME.png` and `.svg`.
pub fn run_figure(dir: &Path, scenario: &Scenario, samples: &[Telemetry]) -> Result<(), String> {
    register_font();
    let transient = shows_transient(scenario).then(|| transient_span(scenario));
    let panels = panels(samples, None, "actual", transient);
    let subtitle = [describe(scenario)];
    let png = dir.join(format!("{}.png", scenario.name));
    let svg = dir.join(format!("{}.svg", scenario.name));
    png_file(&png, size(&panels), |root| {
        draw_panels(root, &scenario.title, &subtitle, &panels, scenario.duration, true)
    })?;
    draw_panels(
        &SVGBackend::new(&svg, size(&panels)).into_drawing_area(),
        &scenario.title,
        &subtitle,
        &panels,
        scenario.duration,
        false,
    )
    .map(|_| ())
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
    // Both commands start together in the report's pairs; the later start frames the row.
    let transient = (shows_transient(a.0) && shows_transient(b.0))
        .then(|| transient_span(if a.0.command.start > b.0.command.start { a.0 } else { b.0 }));
    let panels = panels(b.1, Some((&label_a, a.1)), &label_b, transient);
    let title = if a.0.governor != b.0.governor && a.0.governor == rms_core::Governor::Off {
        format!("{} against {}, clamped", b.0.title, a.0.name)
    } else if a.0.link_states != b.0.link_states {
        format!("{} against measured ones", b.0.title)
    } else {
        format!("{} against {}", b.0.title, label_a)
    };
    let subtitle = [
        format!("{} (orange): {}", a.0.name, describe(a.0)),
        format!("{} (blue): {}", b.0.name, describe(b.0)),
    ];
    let stem = format!("{}_vs_{}", a.0.name, b.0.name);
    let duration = a.0.duration.max(b.0.duration);
    png_file(&dir.join(format!("{stem}.png")), size(&panels), |root| {
        draw_panels(root, &title, &subtitle, &panels, duration, true)
    })?;
    draw_panels(
        &SVGBackend::new(&dir.join(format!("{stem}.svg")), size(&panels)).into_drawing_area(),
        &title,
        &subtitle,
        &panels,
        duration,
        false,
    )
    .map(|_| ())
}

pub(crate) fn controller_label(s: &Scenario) -> String {
    match s.controller {
        rms_core::ControllerKind::Rms if s.governor == rms_core::Governor::On => "RMS (governor)".to_string(),
        rms_core::ControllerKind::Rms => "RMS".to_string(),
        rms_core::ControllerKind::Modified => {
            let gains = s.gains.gains();
            let name = gains.preset().map_or("custom gains", |g| g.label());
            let limit = if s.torque_limit { ", torque limit" } else { "" };
            let governor = if s.governor == rms_core::Governor::On { ", governor" } else { "" };
            let observed = if s.link_states == rms_core::LinkStates::Observed { ", observed" } else { "" };
            format!("modified ({name}{limit}{governor}{observed})")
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

/// The payload's corners in m at link angles `q`: the cylinder side-on, its length along the
/// end effector's y axis (across link 3), its diameter along link 3, centred at its radius
/// beyond the end effector.
fn payload_outline(q: [f64; 3], params: &Params) -> Vec<(f64, f64)> {
    let joints = joint_positions(&nalgebra::Vector3::from(q), &params.arm.lengths);
    let phi = q[0] + q[1] + q[2];
    let (c, s) = (phi.cos(), phi.sin());
    let d = params.payload.diameter;
    let half_len = params.payload.length / 2.0;
    let centre = (joints[2][0] + c * d / 2.0, joints[2][1] + s * d / 2.0);
    let corner = |a: f64, b: f64| (centre.0 + c * a - s * b, centre.1 + s * a + c * b);
    vec![
        corner(-d / 2.0, -half_len),
        corner(d / 2.0, -half_len),
        corner(d / 2.0, half_len),
        corner(-d / 2.0, half_len),
    ]
}

/// The axes' ranges in m of a configuration figure: every point with 1.5 m around it, widened
/// to 24 m by 14.5 m of plot at least and to equal metres per pixel on both axes (the plot of
/// 1000 × 700 px is about 1.655 times as wide as high).
fn configuration_ranges<'a>(points: impl Iterator<Item = &'a (f64, f64)>) -> (Range<f64>, Range<f64>) {
    const ASPECT: f64 = 24.0 / 14.5;
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in points {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    let pad = 1.5;
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let width = (x1 - x0 + 2.0 * pad).max(24.0).max((y1 - y0 + 2.0 * pad) * ASPECT);
    let height = width / ASPECT;
    (cx - width / 2.0..cx + width / 2.0, cy - height / 2.0..cy + height / 2.0)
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
    png_file(&png, size, |root| draw_configuration(root, title, q, payload, &params))?;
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
    let mut points = vec![(0.0, 0.0)];
    points.extend(joints.iter().map(|p| (p[0], p[1])));
    let outline = payload.then(|| payload_outline(q, params));
    let (xs, ys) = configuration_ranges(points.iter().chain(outline.iter().flatten()));
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 22))
        .margin(20)
        .margin_bottom(45)
        .x_label_area_size(35)
        .y_label_area_size(45)
        .build_cartesian_2d(xs, ys)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(err)?;
    if let Some(outline) = outline {
        chart
            .draw_series(std::iter::once(Polygon::new(outline, RGBColor(250, 200, 120).filled())))
            .map_err(err)?;
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A figure drawn in memory: its RGB pixels and where its panels are.
    fn rendered(panels: &[Panel], subtitles: &[String], duration: f64) -> (Vec<u8>, Vec<PanelLayout>) {
        register_font();
        let (w, h) = size(panels);
        let mut pixels = vec![0u8; (w * h * 3) as usize];
        let layouts = {
            let root = BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area();
            draw_panels(&root, "test", subtitles, panels, duration, true).unwrap()
        };
        (pixels, layouts)
    }

    fn run(text: &str) -> (Scenario, Vec<Telemetry>) {
        let sc = Scenario::from_json(text).unwrap();
        let samples = crate::simulate(Params::default(), &sc).unwrap();
        (sc, samples)
    }

    /// Pixels of the series' colours outside every plot area and legend strip (a stroke
    /// of 2 px may reach one pixel beyond the plot's edge).
    fn strays(pixels: &[u8], layouts: &[PanelLayout]) -> (usize, usize) {
        let inside = |r: &[i32; 4], x: i32, y: i32, slack: i32| {
            x >= r[0] - slack && x < r[1] + slack && y >= r[2] - slack && y < r[3] + slack
        };
        let (mut series, mut stray) = (0, 0);
        for (i, rgb) in pixels.chunks(3).enumerate() {
            let c = RGBColor(rgb[0], rgb[1], rgb[2]);
            if c != ACTUAL && c != OTHER {
                continue;
            }
            series += 1;
            let (x, y) = ((i as u32 % SIZE.0) as i32, (i as u32 / SIZE.0) as i32); // every figure is SIZE.0 wide
            if !layouts.iter().any(|l| inside(&l.plot, x, y, 1) || inside(&l.legend, x, y, 0)) {
                stray += 1;
            }
        }
        (series, stray)
    }

    #[test]
    fn series_lines_stay_inside_their_plot_areas() {
        // Runs with sharp spikes: the unloaded ẋ ramp into the singularity, and the
        // unloaded θ̇ ramps compared (once drawn far over their titles and neighbours).
        let (sc38, s38) = run(include_str!("../assets/scenarios/fig38.json"));
        let (_, s36) = run(include_str!("../assets/scenarios/fig36.json"));
        let (_, s37) = run(include_str!("../assets/scenarios/fig37.json"));
        let (_, s11) = run(include_str!("../assets/scenarios/fig11.json"));
        let (_, s13) = run(include_str!("../assets/scenarios/fig13.json"));
        for (name, panels, count) in [
            ("fig38", panels(&s38, None, "actual", None), 15),
            ("fig36_vs_fig37", panels(&s37, Some(("RMS", &s36)), "modified", None), 15),
            // A step pair with its transient row: six rows on a taller figure.
            ("fig11_vs_fig13", panels(&s13, Some(("RMS", &s11)), "modified", Some(0.0..TRANSIENT)), 18),
        ] {
            let (pixels, layouts) = rendered(&panels, &[describe(&sc38)], sc38.duration);
            assert_eq!(layouts.len(), count, "{name}");
            let (series, stray) = strays(&pixels, &layouts);
            assert!(series > 20_000, "{name}: only {series} series pixels drawn");
            assert_eq!(stray, 0, "{name}: {stray} series pixels outside the plot areas");
        }
    }

    #[test]
    fn a_step_runs_figure_shows_its_first_seconds_again_at_every_sample() {
        let (sc11, s11) = run(include_str!("../assets/scenarios/fig11.json"));
        let fig36: Scenario = Scenario::from_json(include_str!("../assets/scenarios/fig36.json")).unwrap();
        assert!(shows_transient(&sc11), "fig11 is a step run");
        assert!(!shows_transient(&fig36), "fig36 is a ramp run");
        let panels = panels(&s11, None, "actual", Some(transient_span(&sc11)));
        assert_eq!(panels.len(), 18);
        let samples_in = s11.iter().filter(|s| s.t <= TRANSIENT).count();
        assert!(samples_in > 1700, "{samples_in} samples in the first 15 s");
        for panel in &panels[3..6] {
            assert_eq!(panel.span, Some(0.0..TRANSIENT), "{}", panel.name);
            assert!(panel.name.ends_with("first 15 s"), "{}", panel.name);
            for series in &panel.series {
                assert_eq!(series.points.len(), samples_in, "{}: {}", panel.name, series.label);
                assert!(series.points.last().unwrap().0 <= TRANSIENT);
            }
        }
        // The whole-run panels keep the decimated whole run.
        assert_eq!(panels[0].span, None);
        assert_eq!(panels[0].series[0].points.len(), s11.len().div_ceil(DECIMATE));
        assert_eq!(size(&panels), (SIZE.0, SIZE.1 + 260));
    }

    #[test]
    fn nothing_is_cut_at_the_right_edge() {
        // The longest title of the report's pairs, and time labels to 40.0 s in the last
        // column: the image's last four pixel columns stay white (once "40.0" was cut to "40.(").
        let (sc, samples) = run(include_str!("../assets/scenarios/fig41.json"));
        let title = format!("{} against RMS", sc.title);
        register_font();
        let mut pixels = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut pixels, SIZE).into_drawing_area();
            draw_panels(
                &root,
                &title,
                &[describe(&sc)],
                &panels(&samples, None, "actual", None),
                sc.duration,
                true,
            )
            .unwrap();
        }
        let width = SIZE.0 as usize;
        let marked: Vec<(usize, usize)> = pixels
            .chunks(3)
            .enumerate()
            .map(|(i, rgb)| (i % width, i / width, rgb))
            .filter(|&(x, _, rgb)| x >= width - 4 && rgb.iter().any(|&c| c < 200))
            .map(|(x, y, _)| (x, y))
            .collect();
        assert!(
            marked.is_empty(),
            "{} dark pixels at the right edge, first {:?}",
            marked.len(),
            marked.first()
        );
        // The title ends inside the image too: dark pixels in its band, none at the edge.
        let band_dark = pixels[..44 * width * 3].chunks(3).filter(|rgb| rgb.iter().any(|&c| c < 100)).count();
        assert!(band_dark > 500, "the title band has {band_dark} dark pixels");
    }

    #[test]
    fn a_configuration_figure_holds_the_whole_payload() {
        // Configurations (53) and (57): the payload reaches x ≈ 21 m and y ≈ ±7 m (it was cut
        // at the top and the right of Fig. 15 once).
        for q in [[-0.6242, 1.3002, -0.626], [0.0, 0.05, 0.0]] {
            let corners = payload_outline(q, &Params::default());
            let (xs, ys) = configuration_ranges(corners.iter().chain(&[(0.0, 0.0)]));
            for (x, y) in corners {
                assert!(xs.contains(&x) && ys.contains(&y), "({x}, {y}) outside {xs:?} × {ys:?}");
            }
        }
        let (xs, ys) = configuration_ranges([(0.0, 0.0), (16.0, 0.5)].iter());
        let aspect = (xs.end - xs.start) / (ys.end - ys.start);
        assert!((aspect - 24.0 / 14.5).abs() < 1e-9, "{aspect}");
    }

    #[test]
    fn small_values_are_drawn_in_milli_units() {
        let panel = |v: f64, unit| Panel {
            name: "p".into(),
            unit,
            span: None,
            series: vec![Series {
                label: String::new(),
                color: ACTUAL,
                dashed: false,
                thin: false,
                points: vec![(0.0, v)],
            }],
        };
        assert_eq!(display_unit(&panel(0.0035, "rad/s")), (1e3, "mrad/s".to_string()));
        assert_eq!(display_unit(&panel(0.02, "m")), (1e3, "mm".to_string()));
        assert_eq!(display_unit(&panel(3.0, "rad")), (1.0, "rad".to_string()));
        assert_eq!(display_unit(&panel(0.2, "N m")), (1.0, "N m".to_string()));
    }
}
