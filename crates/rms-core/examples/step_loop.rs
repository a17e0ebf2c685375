//! Steps a scenario's samples in a loop and nothing else: the harness for counting
//! instructions (`valgrind --tool=callgrind`), which on a shared machine scatter far less
//! than the wall clock (`docs/PERFORMANCE.md` has the counts of record).
//!
//! ```sh
//! cargo build --release -p rms-core --example step_loop
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!     target/release/examples/step_loop assets/scenarios/fig33.json exponential simplified 2
//! ```
//!
//! Arguments: the scenario file, the scheme (`fixed`, `adaptive`, `exponential`), the model
//! (`simplified`, `full`; default the scenario's) and the number of runs (default 1). Prints
//! the samples stepped and the wall time per sample.

use rms_core::{Fidelity, Params, Scenario, Scheme, Simulation};
use std::time::Instant;

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: step_loop SCENARIO.json fixed|adaptive|exponential [simplified|full] [RUNS]";
    let path = args.first().ok_or(usage)?;
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {path}: {e}"))?;
    let mut scenario = Scenario::from_json(&text).map_err(|e| format!("{path}: {e}"))?;
    let mut params = Params::default();
    params.numerics.scheme = match args.get(1).map(String::as_str) {
        Some("fixed") => Scheme::Fixed,
        Some("adaptive") => Scheme::Adaptive,
        Some("exponential") => Scheme::Exponential,
        _ => return Err(usage.into()),
    };
    match args.get(2).map(String::as_str) {
        None => {}
        Some("simplified") => scenario.fidelity = Fidelity::Simplified,
        Some("full") => scenario.fidelity = Fidelity::Full,
        Some(other) => return Err(format!("model {other:?}: simplified or full; {usage}")),
    }
    let runs: u32 = match args.get(3) {
        None => 1,
        Some(n) => n.parse().map_err(|_| format!("runs {n:?}: a whole number; {usage}"))?,
    };
    let last = (scenario.duration / params.numerics.sample_period + 1e-6).floor() as u64;
    let start = Instant::now();
    let mut samples = 0u64;
    for _ in 0..runs {
        let mut sim = Simulation::new(params.clone(), &scenario).map_err(|e| e.to_string())?;
        while sim.state().sample <= last {
            sim.step_sample().map_err(|e| e.to_string())?;
            samples += 1;
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    println!("{samples} samples, {:.3} µs a sample", seconds / samples.max(1) as f64 * 1e6);
    Ok(())
}
