//! A histogram of a measure over Monte Carlo samples, drawn with plotters (as the CLI's
//! figures are, with the same DejaVu Sans), so that the Python package needs no plotting
//! library of its own.

use crate::no_panic;
use plotters::prelude::*;
use plotters::style::FontStyle;
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;

/// Registers DejaVu Sans as "sans-serif" once (plotters' `ab_glyph` text has no system
/// fonts).
fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

/// Counts of `values` in `bins` equal bins from `lo` to `hi` (the last bin closed).
fn counts(values: &[f64], lo: f64, hi: f64, bins: usize) -> Vec<usize> {
    let mut out = vec![0; bins];
    let width = (hi - lo) / bins as f64;
    for v in values {
        let i = if width > 0.0 { ((v - lo) / width).floor() as usize } else { 0 };
        out[i.min(bins - 1)] += 1;
    }
    out
}

/// The `q`-th percentile (0–100) of sorted `values`, linearly interpolated (NumPy's
/// default method).
fn percentile(sorted: &[f64], q: f64) -> f64 {
    let pos = q / 100.0 * (sorted.len() - 1) as f64;
    let (i, f) = (pos.floor() as usize, pos - pos.floor());
    if i + 1 < sorted.len() { sorted[i] + f * (sorted[i + 1] - sorted[i]) } else { sorted[i] }
}

/// Draws a histogram of the finite `values` into the PNG `path` (1000×640 pixels), with
/// `bins` bins, the 5th, 50th and 95th percentiles marked, `title` above and `x_label`
/// (the measure and its unit) below; non-finite values are left out and counted in the
/// caption. Raises `ValueError` when no value is finite, `OSError` when the file cannot be
/// written.
#[pyfunction]
#[pyo3(signature = (path, values, title, x_label, bins=30))]
pub fn histogram_png(path: &str, values: Vec<f64>, title: &str, x_label: &str, bins: usize) -> PyResult<()> {
    no_panic(|| {
        let mut finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
        if finite.is_empty() {
            return Err(PyValueError::new_err(format!("{x_label}: no finite value to draw")));
        }
        if !(1..=1000).contains(&bins) {
            return Err(PyValueError::new_err(format!("bins = {bins}: must be in [1, 1000]")));
        }
        finite.sort_by(f64::total_cmp);
        let (lo, hi) = (finite[0], finite[finite.len() - 1]);
        let (lo, hi) =
            if hi > lo { (lo, hi) } else { (lo - 0.5 * lo.abs().max(1e-12), hi + 0.5 * hi.abs().max(1e-12)) };
        let counts = counts(&finite, lo, hi, bins);
        let top = (counts.iter().copied().max().unwrap_or(1).max(1) as f64 * 1.1).ceil() as u32;
        let marks = [5.0, 50.0, 95.0].map(|q| (q, percentile(&finite, q)));
        let left_out = values.len() - finite.len();
        draw(path, title, x_label, lo, hi, top, &counts, &marks, finite.len(), left_out)
            .map_err(|e| PyOSError::new_err(format!("drawing {path} failed: {e}")))
    })
}

/// The drawing itself; plotters' errors as text.
#[allow(clippy::too_many_arguments)]
fn draw(
    path: &str,
    title: &str,
    x_label: &str,
    lo: f64,
    hi: f64,
    top: u32,
    counts: &[usize],
    marks: &[(f64, f64); 3],
    n: usize,
    left_out: usize,
) -> Result<(), String> {
    register_font();
    let err = |e: &dyn std::fmt::Debug| format!("{e:?}");
    let root = BitMapBackend::new(path, (1000, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let caption = if left_out > 0 {
        format!("{title} ({n} samples; {left_out} without a value left out)")
    } else {
        format!("{title} ({n} samples)")
    };
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 18))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(lo..hi, 0u32..top)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc("samples")
        .x_label_formatter(&|v| format!("{v:.3e}"))
        .y_labels((top as usize + 1).min(11))
        .disable_x_mesh()
        .light_line_style(WHITE)
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| err(&e))?;
    let width = (hi - lo) / counts.len() as f64;
    chart
        .draw_series(counts.iter().enumerate().map(|(i, &c)| {
            let x0 = lo + i as f64 * width;
            Rectangle::new([(x0, 0), (x0 + width, c as u32)], RGBColor(70, 110, 180).filled())
        }))
        .map_err(|e| err(&e))?;
    for (q, v) in marks {
        let color = RGBColor(220, 70, 40);
        chart
            .draw_series(std::iter::once(PathElement::new(vec![(*v, 0), (*v, top)], color.stroke_width(2))))
            .map_err(|e| err(&e))?
            .label(format!("p{q:.0} = {v:.4e}"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))
}
