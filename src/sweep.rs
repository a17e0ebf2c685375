//! `rmsim sweep` and `rmsim robust`: a grid over two of the modified controller's four
//! gains or its model's factors, every cell a full run of the scenario measured by the
//! core's section-5 measures, on every core; as CSV and as a heat map with the report's
//! gain sets (or the exact model) marked.
//!
//! A cell is exactly the run `rmsim compare` makes of the scenario with those gains: the
//! same core, the same measures, the same digits.

use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use rayon::prelude::*;
use rms_core::{GainSet, Gains, Params, Scenario, SimError};
use std::path::Path;
use std::time::Instant;

use rms_core::sweep::{Cell, Grid, gain_of};
pub use rms_core::sweep::{GainAxis, MEASURE_COLUMNS, measure_fields, measure_value, measured};

/// The sweep's options.
pub struct Sweep<'a> {
    /// The scenario, with the modified controller.
    pub scenario: Scenario,
    /// The parameters.
    pub params: Params,
    /// The horizontal axis.
    pub x: GainAxis,
    /// The vertical axis.
    pub y: GainAxis,
    /// The measure the heat map shows.
    pub metric: String,
    /// CSV output.
    pub csv: &'a Path,
    /// Heat map output (PNG).
    pub png: Option<&'a Path>,
}

/// Runs the sweep on every core, writes the CSV (and the heat map), prints a summary;
/// returns the cells.
pub fn sweep(s: Sweep<'_>) -> Result<Vec<Cell>, String> {
    let grid =
        Grid::new(s.scenario.clone(), s.params.clone(), s.x.clone(), s.y.clone()).map_err(|e| e.flagged())?;
    if !MEASURE_COLUMNS.contains(&s.metric.as_str()) {
        return Err(format!("--metric `{}`: one of {}", s.metric, MEASURE_COLUMNS.join(", ")));
    }
    let base = grid.base_gains();
    let progress = crate::progress(grid.len() as u64, "runs");
    let began = Instant::now();
    let cells: Vec<Result<Cell, SimError>> = (0..grid.len())
        .into_par_iter()
        .map(|k| {
            let result = grid.run(k);
            progress.inc(1);
            result
        })
        .collect();
    progress.finish_and_clear();
    let seconds = began.elapsed().as_secs_f64();
    let cells: Vec<Cell> = cells.into_iter().collect::<Result<_, _>>().map_err(|e| e.to_string())?;
    let mut text = grid.csv_header();
    text.push('\n');
    for c in &cells {
        text.push_str(&c.csv_row());
        text.push('\n');
    }
    std::fs::write(s.csv, text).map_err(|e| format!("cannot write {}: {e}", s.csv.display()))?;
    if let Some(png) = s.png {
        heat_map(&s, &cells, base, png)?;
    }
    let stopped = cells.iter().filter(|c| c.stopped.is_some()).count();
    let simulated = simulated_seconds(&cells, s.scenario.duration);
    out!(
        "{} runs of {} ({:.0} s each) in {seconds:.1} s on {} threads ({:.0}× real time in all, stopped runs to their stop); {stopped} stopped; {}",
        cells.len(),
        s.scenario.name,
        s.scenario.duration,
        rayon::current_num_threads(),
        simulated / seconds,
        s.csv.display()
    );
    Ok(cells)
}

/// The time the cells simulated in s: `duration` each, a stopped run only up to its stop.
pub fn simulated_seconds(cells: &[Cell], duration: f64) -> f64 {
    cells.iter().map(|c| c.stopped.as_ref().map_or(duration, |r| r.t.min(duration))).sum()
}

/// The heat map: one cell per run coloured by the metric (log scale where it spans more
/// than a decade), stopped runs crossed out, runs at the torque limit dotted, and the
/// report's gain sets marked where their two swept gains fall.
fn heat_map(s: &Sweep<'_>, cells: &[Cell], base: Gains, path: &Path) -> Result<(), String> {
    crate::figures::register_font();
    let err = |e: &dyn std::fmt::Debug| format!("drawing {} failed: {e:?}", path.display());
    let values: Vec<Option<f64>> = cells
        .iter()
        .map(|c| if c.stopped.is_some() { None } else { measure_value(&c.measures, &s.metric) })
        .collect();
    let finite: Vec<f64> = values.iter().flatten().copied().filter(|v| v.is_finite()).collect();
    let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let log_scale = lo > 0.0 && hi / lo > 10.0;
    let scale = |v: f64| -> f64 {
        if finite.is_empty() || hi <= lo {
            0.5
        } else if log_scale {
            (v.ln() - lo.ln()) / (hi.ln() - lo.ln())
        } else {
            (v - lo) / (hi - lo)
        }
    };
    // Cell edges: midway between values, in the axis's spacing.
    let edges = |axis: &GainAxis| -> Vec<f64> {
        let v = &axis.values;
        let t = |x: f64| if axis.log { x.ln() } else { x };
        let u = |x: f64| if axis.log { x.exp() } else { x };
        if v.len() == 1 {
            return if axis.log { vec![v[0] / 1.5, v[0] * 1.5] } else { vec![v[0] - 0.5, v[0] + 0.5] };
        }
        let mut e = vec![u(t(v[0]) - (t(v[1]) - t(v[0])) / 2.0)];
        e.extend(v.windows(2).map(|w| u((t(w[0]) + t(w[1])) / 2.0)));
        let n = v.len();
        e.push(u(t(v[n - 1]) + (t(v[n - 1]) - t(v[n - 2])) / 2.0));
        e
    };
    let (ex, ey) = (edges(&s.x), edges(&s.y));
    crate::figures::png_file(path, (1000, 820), |root| {
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (main, bar) = root.split_horizontally(860);
        let mut others: Vec<String> = rms_core::sweep::GAIN_NAMES
            .iter()
            .filter(|g| **g != s.x.gain && **g != s.y.gain)
            .map(|g| format!("{g} = {}", gain_of(&base, g).unwrap_or(f64::NAN)))
            .collect();
        if s.x.is_factor() || s.y.is_factor() {
            others.push("other factors the scenario's or the parameters'".into());
        }
        let caption = if s.x.is_factor() && s.y.is_factor() {
            format!(
                "{}: {} over model {} and {} (gains {}, {}, {}, {}; other factors as the run's)",
                s.scenario.name,
                s.metric,
                s.x.gain,
                s.y.gain,
                base.kp_link,
                base.kv_link,
                base.kp_motor,
                base.kv_motor
            )
        } else {
            format!(
                "{}: {} over {} and {} ({})",
                s.scenario.name,
                s.metric,
                s.x.gain,
                s.y.gain,
                others.join(", ")
            )
        };
        let (x0, x1, y0, y1) = (ex[0], ex[ex.len() - 1], ey[0], ey[ey.len() - 1]);
        macro_rules! draw {
            ($chart:expr) => {{
                let mut chart = $chart;
                chart
                    .configure_mesh()
                    .x_desc(axis_label(&s.x))
                    .y_desc(axis_label(&s.y))
                    .disable_mesh()
                    .x_labels(if s.x.log { 16 } else { 10 })
                    .y_labels(if s.y.log { 16 } else { 10 })
                    .label_style(("sans-serif", 13))
                    .draw()
                    .map_err(|e| err(&e))?;
                let n = s.x.values.len();
                chart
                    .draw_series(cells.iter().enumerate().map(|(k, _)| {
                        let (i, j) = (k % n, k / n);
                        let color = match values[k] {
                            Some(v) if v.is_finite() => ViridisRGB::get_color(scale(v).clamp(0.0, 1.0)),
                            _ => RGBColor(60, 60, 60),
                        };
                        Rectangle::new([(ex[i], ey[j]), (ex[i + 1], ey[j + 1])], color.filled())
                    }))
                    .map_err(|e| err(&e))?;
                // Stopped runs crossed, runs that reached the torque limit dotted.
                for c in cells {
                    if c.stopped.is_some() {
                        chart
                            .draw_series(std::iter::once(Cross::new(
                                (c.x, c.y),
                                5,
                                RGBColor(230, 40, 40).stroke_width(2),
                            )))
                            .map_err(|e| err(&e))?;
                    } else if c.measures.time_at_torque_limit > 0.0 {
                        chart
                            .draw_series(std::iter::once(Circle::new((c.x, c.y), 2, WHITE.filled())))
                            .map_err(|e| err(&e))?;
                    }
                }
                // The report's gain sets where an axis is a gain (at factor 1 on a factor
                // axis); the exact model alone where both are factors.
                let marks: Vec<(String, Gains)> = if s.x.is_factor() && s.y.is_factor() {
                    vec![("exact model".to_string(), base)]
                } else {
                    GainSet::ALL.iter().map(|set| (set.label().to_string(), set.gains())).collect()
                };
                let at = |axis: &GainAxis, g: &Gains| {
                    if axis.is_factor() { 1.0 } else { gain_of(g, &axis.gain).unwrap_or(0.0) }
                };
                for (label, g) in marks {
                    let (gx, gy) = (at(&s.x, &g), at(&s.y, &g));
                    if gx < x0.min(x1) || gx > x0.max(x1) || gy < y0.min(y1) || gy > y0.max(y1) {
                        continue;
                    }
                    chart
                        .draw_series(std::iter::once(TriangleMarker::new(
                            (gx, gy),
                            8,
                            RGBColor(255, 90, 60).filled(),
                        )))
                        .map_err(|e| err(&e))?;
                    chart
                        .draw_series(std::iter::once(Text::new(
                            label,
                            (gx, gy),
                            ("sans-serif", 15).into_font().color(&WHITE),
                        )))
                        .map_err(|e| err(&e))?;
                }
            }};
        }
        let builder = |area| {
            let mut b = ChartBuilder::on(area);
            b.caption(&caption, ("sans-serif", if caption.chars().count() > 100 { 15 } else { 17 }))
                .margin(14)
                .margin_bottom(24)
                .x_label_area_size(42)
                .y_label_area_size(62);
            b
        };
        // Ticks at powers of 2 on a log axis of less than two decades (else of 10 only,
        // none below 1 on a factor's 0.25–4).
        let tick_base = |lo: f64, hi: f64| if (hi / lo).abs() < 100.0 { 2.0 } else { 10.0 };
        let (bx, by) = (tick_base(x0, x1), tick_base(y0, y1));
        match (s.x.log, s.y.log) {
            (false, false) => draw!(builder(&main).build_cartesian_2d(x0..x1, y0..y1).map_err(|e| err(&e))?),
            (true, false) => {
                draw!(
                    builder(&main)
                        .build_cartesian_2d((x0..x1).log_scale().base(bx), y0..y1)
                        .map_err(|e| err(&e))?
                )
            }
            (false, true) => {
                draw!(
                    builder(&main)
                        .build_cartesian_2d(x0..x1, (y0..y1).log_scale().base(by))
                        .map_err(|e| err(&e))?
                )
            }
            (true, true) => draw!(
                builder(&main)
                    .build_cartesian_2d((x0..x1).log_scale().base(bx), (y0..y1).log_scale().base(by))
                    .map_err(|e| err(&e))?
            ),
        }
        main.draw_text(
            if s.x.is_factor() && s.y.is_factor() {
                "grey: no value (× stopped: diverged, or never settles)   • reached the torque limit   ▲ the exact model (every factor 1)"
            } else if s.x.is_factor() || s.y.is_factor() {
                "grey: no value (× stopped, or never settles)   • reached the torque limit   ▲ the report's gain sets at the exact model (their other three gains are their own)"
            } else {
                "grey: no value (× stopped, or never settles)   • reached the torque limit   ▲ the report's gain sets, projected (their other two gains are their own)"
            },
            &("sans-serif", 12).into_font().color(&RGBColor(70, 70, 70)),
            (76, 800),
        )
        .map_err(|e| err(&e))?;
        // The colour scale.
        let mut chart = ChartBuilder::on(&bar)
            .margin_top(50)
            .margin_bottom(56)
            .margin_right(10)
            .y_label_area_size(70)
            .caption(if log_scale { "log scale" } else { "" }, ("sans-serif", 12))
            .build_cartesian_2d(0.0..1.0, 0.0..1.0)
            .map_err(|e| err(&e))?;
        let label = |f: f64| {
            let v = if log_scale { (lo.ln() + f * (hi.ln() - lo.ln())).exp() } else { lo + f * (hi - lo) };
            format!("{v:.3e}")
        };
        chart
            .configure_mesh()
            .disable_x_axis()
            .disable_mesh()
            .y_labels(6)
            .y_label_formatter(&|f| if finite.is_empty() { String::new() } else { label(*f) })
            .label_style(("sans-serif", 11))
            .draw()
            .map_err(|e| err(&e))?;
        chart
            .draw_series((0..100).map(|k| {
                let f = k as f64 / 100.0;
                Rectangle::new([(0.0, f), (1.0, f + 0.01)], ViridisRGB::get_color(f).filled())
            }))
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))
    })
}

/// An axis' title on the map: a gain's name, or a factor's with what it is.
fn axis_label(axis: &GainAxis) -> String {
    if axis.is_factor() {
        format!("{} (controller's model ÷ plant's)", axis.gain)
    } else {
        axis.gain.clone()
    }
}
