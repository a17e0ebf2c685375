//! `rmsim bench`: steps per second and the multiple of real time, with the error against a
//! finely sub-stepped reference.

use crate::{load_params, load_scenario, simulate};
use rms_core::sweep::{Cell, GainAxis, Grid};
use rms_core::{Fidelity, Params, Scenario, Scheme, Simulation, Telemetry};
use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One scenario in one model: the measured scheme's speed, steps and error against the
/// fine-step reference, beside the fixed scheme's measured in the same process.
struct BenchLine {
    name: String,
    scheme: Scheme,
    fidelity: Fidelity,
    substeps: u32,
    samples: u64,
    seconds: f64,
    fixed_seconds: f64,
    duration: f64,
    error: f64,
    fixed_error: f64,
    steps_mean: f64,
    steps_max: u32,
}

impl BenchLine {
    fn real_time(&self) -> f64 {
        self.duration / self.seconds
    }

    fn fixed_real_time(&self) -> f64 {
        self.duration / self.fixed_seconds
    }

    fn speedup(&self) -> f64 {
        self.fixed_seconds / self.seconds
    }
}

/// The largest difference in link angles between two runs of the same scenario, in rad
/// (infinite where one run is shorter, that is, stopped early).
fn link_angle_error(a: &[Telemetry], b: &[Telemetry]) -> f64 {
    if a.len() != b.len() {
        return f64::INFINITY;
    }
    a.iter().zip(b).flat_map(|(x, y)| x.ql.iter().zip(&y.ql).map(|(p, q)| (p - q).abs())).fold(0.0, f64::max)
}

/// One timing of `scenario` under `params` (s), the samples run, and the plant steps per
/// sample (mean, max).
fn timed(params: &Params, sc: &Scenario) -> Result<(f64, u64, f64, u32), String> {
    let last = (sc.duration / params.numerics.sample_period + 1e-6).floor() as u64;
    let mut sim = Simulation::new(params.clone(), sc).map_err(|e| e.to_string())?;
    let (mut total, mut most) = (0u64, 0u32);
    let start = Instant::now();
    while sim.state().sample <= last {
        sim.step_sample().map_err(|e| e.to_string())?;
        let steps = sim.plant_steps();
        total += u64::from(steps);
        most = most.max(steps);
    }
    let seconds = start.elapsed().as_secs_f64();
    let samples = sim.state().sample;
    Ok((seconds, samples, total as f64 / samples.max(1) as f64, most))
}

/// Times `scenario` in `fidelity` (best of `repeat`) under `scheme` and the fixed one,
/// alternating, and measures the link angles of both against the same run at
/// `reference` fixed sub-steps per sample.
fn bench_one(
    params: &Params,
    scenario: &Scenario,
    fidelity: Fidelity,
    repeat: u32,
    reference: u32,
    scheme: Scheme,
) -> Result<BenchLine, String> {
    let mut sc = scenario.clone();
    sc.fidelity = fidelity;
    let mut fixed = params.clone();
    fixed.numerics.scheme = Scheme::Fixed;
    let mut scheme_params = params.clone();
    scheme_params.numerics.scheme = scheme;
    let mut fine = fixed.clone();
    fine.numerics.substeps = reference;
    fine.numerics.substeps_full = reference;
    let (measured, fixed_run, fine) = std::thread::scope(|s| {
        let fine = s.spawn(|| simulate(fine, &sc));
        let measured = simulate(scheme_params.clone(), &sc);
        let fixed_run = simulate(fixed.clone(), &sc);
        (measured, fixed_run, fine.join().unwrap_or_else(|_| Err("reference run panicked".into())))
    });
    let fine = fine?;
    let error = link_angle_error(&measured?, &fine);
    let fixed_error = link_angle_error(&fixed_run?, &fine);
    // Alternating, so that a slower moment of the machine falls on both.
    let (mut seconds, mut fixed_seconds) = (f64::INFINITY, f64::INFINITY);
    let (mut samples, mut steps_mean, mut steps_max) = (0, 0.0, 0);
    for _ in 0..repeat.max(1) {
        let (s, n, mean, max) = timed(&scheme_params, &sc)?;
        (seconds, samples, steps_mean, steps_max) = (seconds.min(s), n, mean, max);
        fixed_seconds = fixed_seconds.min(timed(&fixed, &sc)?.0);
    }
    Ok(BenchLine {
        name: sc.name.clone(),
        scheme,
        fidelity,
        substeps: params.numerics.substeps_for(fidelity),
        samples,
        seconds,
        fixed_seconds,
        duration: sc.duration,
        error,
        fixed_error,
        steps_mean,
        steps_max,
    })
}

fn print_bench_line(line: &BenchLine, reference: u32, json: bool) {
    if json {
        let v = serde_json::json!({
            "name": line.name,
            "model": format!("{:?}", line.fidelity).to_lowercase(),
            "speed_x": line.real_time(),
            "fixed_speed_x": line.fixed_real_time(),
            "speedup": line.speedup(),
            "error_rad": line.error,
            "fixed_error_rad": line.fixed_error,
            "steps_per_sample_mean": line.steps_mean,
            "steps_per_sample_max": line.steps_max,
            "samples_per_s": line.samples as f64 / line.seconds,
        });
        out!("{v}");
        return;
    }
    out!(
        "  {:<7} {:<10} {} {:>5.0}× real time ({:>6.0} samples/s, {:.2} steps/sample, max {:>2}), within {:.1e} rad; \
         fixed {} sub-steps {:>5.0}×, within {:.1e} rad; speed-up {:.2}× (errors against {reference} sub-steps)",
        line.name,
        format!("{:?}", line.fidelity),
        format!("{:?}", line.scheme).to_lowercase(),
        line.real_time(),
        line.samples as f64 / line.seconds,
        line.steps_mean,
        line.steps_max,
        line.error,
        line.substeps,
        line.fixed_real_time(),
        line.fixed_error,
        line.speedup()
    );
}

pub(crate) fn bench(
    repeat: u32,
    all: bool,
    dir: &Path,
    reference: u32,
    params: Option<&Path>,
    json: bool,
    scheme: &str,
) -> Result<(), String> {
    let params = load_params(params)?;
    let scheme = match serde_json::from_value(serde_json::Value::String(scheme.into())) {
        Ok(s) if s != Scheme::Fixed => s,
        _ => {
            return Err(format!(
                "unknown scheme {scheme:?} to time against the fixed one: exponential or adaptive"
            ));
        }
    };
    let scenarios = if all {
        let mut paths: Vec<PathBuf> = fs::read_dir(dir)
            .map_err(|e| format!("cannot read {}: {e}", dir.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .collect();
        paths.sort();
        paths.iter().map(|p| load_scenario(p)).collect::<Result<Vec<_>, _>>()?
    } else {
        vec![Scenario::from_json(include_str!("../assets/scenarios/fig11.json")).map_err(|e| e.to_string())?]
    };
    if !json {
        out!(
            "{} scenario(s), one core, release build, best of {repeat}, the {} scheme{} and the fixed one in turn; \
             error: the largest link-angle difference over the run",
            scenarios.len(),
            format!("{scheme:?}").to_lowercase(),
            if scheme == Scheme::Adaptive {
                format!(" (tolerance {:.0e} rad)", params.numerics.tolerance)
            } else {
                String::new()
            }
        );
    }
    for fidelity in [Fidelity::Simplified, Fidelity::Full] {
        let mut lines = Vec::new();
        for sc in &scenarios {
            let line = bench_one(&params, sc, fidelity, repeat, reference, scheme)
                .map_err(|e| format!("{}: {e}", sc.name))?;
            print_bench_line(&line, reference, json);
            lines.push(line);
        }
        if lines.len() > 1 && !json {
            let slowest = lines.iter().min_by(|a, b| a.real_time().total_cmp(&b.real_time()));
            let worst = lines.iter().max_by(|a, b| a.error.total_cmp(&b.error));
            let least = lines.iter().min_by(|a, b| a.speedup().total_cmp(&b.speedup()));
            if let (Some(slowest), Some(worst), Some(least)) = (slowest, worst, least) {
                out!(
                    "  {fidelity:?}: slowest {} at {:.0}× real time; largest error {} at {:.1e} rad; least speed-up {} at {:.2}×",
                    slowest.name,
                    slowest.real_time(),
                    worst.name,
                    worst.error,
                    least.name,
                    least.speedup()
                );
            }
        }
    }
    Ok(())
}

/// The cells of `grid` on a pool of `threads` threads, and the wall time they took (s).
fn sweep_on(grid: &Grid, threads: usize) -> Result<(Vec<Cell>, f64), String> {
    use rayon::prelude::*;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| e.to_string())?;
    let start = Instant::now();
    let cells =
        pool.install(|| (0..grid.len()).into_par_iter().map(|k| grid.run(k)).collect::<Result<Vec<_>, _>>());
    let seconds = start.elapsed().as_secs_f64();
    Ok((cells.map_err(|e| e.to_string())?, seconds))
}

/// `rmsim bench --sweep`: the page's sweep, `cells × cells` runs of Fig. 13 over the plane of
/// the report's gain sets (`kp_motor` 0.5–8 across, `kp_link` 0.5–10 up, as the page's
/// Sweep tab starts), on one thread and then on two, in the same process, after one untimed
/// run (so that neither pays for the first): the rate of each (runs per second and the
/// multiple of real time) and the second's over the first's. The two sweeps' cells must
/// agree to the last digit.
pub(crate) fn bench_sweep(cells: usize, params: Option<&Path>, json: bool) -> Result<(), String> {
    let params = load_params(params)?;
    let scenario =
        Scenario::from_json(include_str!("../assets/scenarios/fig13.json")).map_err(|e| e.to_string())?;
    let axis = |gain: &str, hi: f64| GainAxis::new(gain, 0.5, hi, cells, false).map_err(|e| e.to_string());
    let grid = Grid::new(scenario, params, axis("kp_motor", 8.0)?, axis("kp_link", 10.0)?)
        .map_err(|e| e.to_string())?;
    grid.run(0).map_err(|e| e.to_string())?;
    let (one, one_seconds) = sweep_on(&grid, 1)?;
    let (two, two_seconds) = sweep_on(&grid, 2)?;
    let rows = |c: &[Cell]| c.iter().map(Cell::csv_row).collect::<Vec<_>>();
    if rows(&one) != rows(&two) {
        return Err("the sweep on two threads differs from the sweep on one".into());
    }
    let simulated = crate::sweep::simulated_seconds(&one, grid.scenario.duration);
    let scaling = one_seconds / two_seconds;
    let runs = grid.len() as f64;
    let scheme = format!("{:?}", grid.params.numerics.scheme).to_lowercase();
    if json {
        let v = serde_json::json!({
            "sweep": grid.scenario.name,
            "scheme": scheme,
            "cells_per_axis": cells,
            "runs": grid.len(),
            "one_thread_s": one_seconds,
            "two_threads_s": two_seconds,
            "one_thread_speed_x": simulated / one_seconds,
            "two_threads_speed_x": simulated / two_seconds,
            "one_thread_runs_per_s": runs / one_seconds,
            "two_threads_runs_per_s": runs / two_seconds,
            "scaling": scaling,
        });
        out!("{v}");
        return Ok(());
    }
    out!(
        "sweep of {cells} × {cells} cells of {} ({} runs of {:.0} s), the {scheme} scheme: one thread {one_seconds:.2} s \
         ({:.0}× real time, {:.1} runs/s), two threads {two_seconds:.2} s ({:.0}× real time, {:.1} runs/s); \
         two threads {scaling:.2}× one; the same cells to the last digit",
        grid.scenario.name,
        grid.len(),
        grid.scenario.duration,
        simulated / one_seconds,
        runs / one_seconds,
        simulated / two_seconds,
        runs / two_seconds,
    );
    Ok(())
}
