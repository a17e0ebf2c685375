//! `rmsim tune`: the core's tuner ([`rms_core::tune`]) with the scenarios of each
//! evaluation on every core and a progress bar on a terminal.

use crate::{load_params, load_scenario_with};
use rayon::prelude::*;
use rms_core::scenario::GainChoice;
pub(crate) use rms_core::sweep::LIMIT_PENALTY;
use rms_core::sweep::measured;
use rms_core::tune::{Spec, Tuned};
use rms_core::{Gains, Params, Scenario};
use std::path::{Path, PathBuf};

/// Tunes from `start` on `scenarios` (each with the modified controller), for at most
/// `iterations` Nelder–Mead iterations; `seed` turns the initial simplex.
pub fn tune(
    params: &Params,
    scenarios: Vec<Scenario>,
    start: Gains,
    max_limit_time: f64,
    iterations: u64,
    seed: u64,
) -> Result<Tuned, String> {
    let spec = Spec { params: params.clone(), scenarios, start, max_limit_time, iterations, seed };
    let progress = crate::progress(6 + 4 * iterations, "evaluations at most");
    // The scenarios on every core; the core sums their costs in order, so the result is
    // the same bits however many cores ran them.
    let evaluate = |scs: &[Scenario], gains: Gains| {
        scs.par_iter()
            .map(|sc| {
                let mut sc = sc.clone();
                sc.gains = GainChoice::Custom(gains);
                measured(params, &sc)
            })
            .collect::<Vec<_>>()
    };
    let tick = |_: &rms_core::tune::Step| progress.inc(1);
    let tuned = rms_core::tune::tune_with(&spec, &evaluate, &tick);
    progress.finish_and_clear();
    tuned.map_err(|e| e.to_string())
}

/// Runs the tuner and prints what it found against the starting gains: `budget` is the
/// seconds at the torque limit allowed per scenario, the iterations at most and the seed.
pub(crate) fn run_tune(
    scenarios: &[PathBuf],
    start: &str,
    (max_limit_time, iterations, seed): (f64, u64, u64),
    params: Option<&Path>,
    json: bool,
    overrides: &rms_core::inputs::Overrides<'_>,
) -> Result<(), String> {
    let params = load_params(params)?;
    let set: rms_core::GainSet = serde_json::from_value(serde_json::Value::String(start.to_string()))
        .map_err(|_| format!("--start `{start}`: one of gain1, gain2, gain3"))?;
    let scenarios =
        scenarios.iter().map(|p| load_scenario_with(p, overrides)).collect::<Result<Vec<_>, _>>()?;
    let tuned = tune(&params, scenarios, set.gains(), max_limit_time, iterations, seed)?;
    if json {
        out!("{}", serde_json::to_string_pretty(&tuned).map_err(|e| e.to_string())?);
    } else {
        let g = |x: &rms_core::Gains| {
            format!(
                "kp_link {:.4}, kv_link {:.4}, kp_motor {:.4}, kv_motor {:.4}",
                x.kp_link, x.kv_link, x.kp_motor, x.kv_motor
            )
        };
        out!("tuned on {} ({} runs of each scenario)", tuned.scenarios.join(", "), tuned.path.len());
        out!("  start {}: cost {:.4}", g(&tuned.start.gains), tuned.start.cost);
        out!("  best  {}: cost {:.4}", g(&tuned.best.gains), tuned.best.cost);
        for o in &tuned.outcomes {
            out!(
                "  {}: peak uncommanded {:.3e} → {:.3e}, final position error {:.3e} → {:.3e}, at the torque limit {:.2} s → {:.2} s",
                o.scenario,
                o.start.0,
                o.best.0,
                o.start.1,
                o.best.1,
                o.start.2,
                o.best.2
            );
        }
    }
    Ok(())
}
