//! `rmsim bench`: steps per second and the multiple of real time, with the error against a
//! finely sub-stepped reference.

use crate::{load_params, load_scenario, simulate};
use rms_core::{Fidelity, Params, Scenario, Simulation, Telemetry};
use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One scenario in one model: its speed and its error against the fine-step reference.
struct BenchLine {
    name: String,
    fidelity: Fidelity,
    substeps: u32,
    samples: u64,
    seconds: f64,
    duration: f64,
    error: f64,
}

impl BenchLine {
    fn real_time(&self) -> f64 {
        self.duration / self.seconds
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

/// Times `scenario` in `fidelity` (best of `repeat`) and measures its link angles against
/// the same run at `reference` sub-steps per sample.
fn bench_one(
    params: &Params,
    scenario: &Scenario,
    fidelity: Fidelity,
    repeat: u32,
    reference: u32,
) -> Result<BenchLine, String> {
    let mut sc = scenario.clone();
    sc.fidelity = fidelity;
    let mut fine = params.clone();
    fine.numerics.substeps = reference;
    fine.numerics.substeps_full = reference;
    let (measured, fine) = std::thread::scope(|s| {
        let fine = s.spawn(|| simulate(fine, &sc));
        let measured = simulate(params.clone(), &sc);
        (measured, fine.join().unwrap_or_else(|_| Err("reference run panicked".into())))
    });
    let error = link_angle_error(&measured?, &fine?);
    let mut best = f64::INFINITY;
    let mut samples = 0;
    for _ in 0..repeat.max(1) {
        let mut sim = Simulation::new(params.clone(), &sc).map_err(|e| e.to_string())?;
        let start = Instant::now();
        sim.run_until(sc.duration, |_| {}).map_err(|e| e.to_string())?;
        best = best.min(start.elapsed().as_secs_f64());
        samples = sim.state().sample;
    }
    Ok(BenchLine {
        name: sc.name.clone(),
        fidelity,
        substeps: params.numerics.substeps_for(fidelity),
        samples,
        seconds: best,
        duration: sc.duration,
        error,
    })
}

fn print_bench_line(line: &BenchLine, reference: u32) {
    out!(
        "  {:<7} {:<10} {} sub-steps {:>9.0} samples/s {:>7.0}× real time; link angles within {:.1e} rad of {reference} sub-steps",
        line.name,
        format!("{:?}", line.fidelity),
        line.substeps,
        line.samples as f64 / line.seconds,
        line.real_time(),
        line.error
    );
}

pub(crate) fn bench(
    repeat: u32,
    all: bool,
    dir: &Path,
    reference: u32,
    params: Option<&Path>,
) -> Result<(), String> {
    let params = load_params(params)?;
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
    out!(
        "{} scenario(s), one core, release build, best of {repeat}; error: the largest link-angle difference over the run",
        scenarios.len()
    );
    for fidelity in [Fidelity::Simplified, Fidelity::Full] {
        let mut lines = Vec::new();
        for sc in &scenarios {
            let line = bench_one(&params, sc, fidelity, repeat, reference)
                .map_err(|e| format!("{}: {e}", sc.name))?;
            print_bench_line(&line, reference);
            lines.push(line);
        }
        if lines.len() > 1 {
            let slowest = lines.iter().min_by(|a, b| a.real_time().total_cmp(&b.real_time()));
            let worst = lines.iter().max_by(|a, b| a.error.total_cmp(&b.error));
            if let (Some(slowest), Some(worst)) = (slowest, worst) {
                out!(
                    "  {fidelity:?}: slowest {} at {:.0}× real time; largest error {} at {:.1e} rad",
                    slowest.name,
                    slowest.real_time(),
                    worst.name,
                    worst.error
                );
            }
        }
    }
    Ok(())
}
