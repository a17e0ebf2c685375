//! `rmsim tune`: the core's tuner ([`rms_core::tune`]) with the scenarios of each
//! evaluation on every core and a progress bar on a terminal.

use rayon::prelude::*;
use rms_core::scenario::GainChoice;
pub(crate) use rms_core::sweep::LIMIT_PENALTY;
use rms_core::sweep::measured;
use rms_core::tune::{Spec, Tuned};
use rms_core::{Gains, Params, Scenario};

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
    let tick = || progress.inc(1);
    let tuned = rms_core::tune::tune_with(&spec, &evaluate, &tick);
    progress.finish_and_clear();
    tuned
}
