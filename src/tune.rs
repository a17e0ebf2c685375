//! `rmsim tune`: automatic tuning of the modified controller's four gains. Nelder–Mead
//! (argmin) over the logarithms of the gains minimizes a cost over chosen scenarios:
//! each scenario's peak uncommanded deviation and final position error, each relative to
//! the same measure with the starting gains, plus a penalty for time at the torque limit
//! beyond a bound. Deterministic: the same scenarios, start and seed give the same path.

use crate::sweep::measured;
use argmin::core::{CostFunction, Error, Executor, State};
use argmin::solver::neldermead::NelderMead;
use rayon::prelude::*;
use rms_core::scenario::GainChoice;
use rms_core::{ControllerKind, Gains, Params, Scenario};
use std::sync::Mutex;

pub(crate) use rms_core::sweep::LIMIT_PENALTY;
use rms_core::sweep::{STOPPED_COST, cost};

/// One evaluation of the tuner: the gains and their cost.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Step {
    /// The gains tried.
    pub gains: Gains,
    /// Their cost.
    pub cost: f64,
}

/// One scenario's measures with the starting and the best gains.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Outcome {
    /// The scenario.
    pub scenario: String,
    /// `(peak uncommanded deviation, final position error, seconds at the torque limit)`
    /// with the starting gains.
    pub start: (f64, f64, f64),
    /// The same with the best gains.
    pub best: (f64, f64, f64),
}

/// What the tuner found.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Tuned {
    /// The scenarios tuned on.
    pub scenarios: Vec<String>,
    /// Each scenario's measures, start against best.
    pub outcomes: Vec<Outcome>,
    /// The starting gains and their cost (2 per scenario by construction, plus the torque
    /// limit's penalty).
    pub start: Step,
    /// The best gains found.
    pub best: Step,
    /// Every evaluation in order.
    pub path: Vec<Step>,
}

/// The cost function over the logarithms of the four gains.
struct Problem {
    params: Params,
    scenarios: Vec<Scenario>,
    /// Per scenario: the starting gains' measures.
    reference: Vec<rms_core::Measures>,
    max_limit_time: f64,
    path: Mutex<Vec<Step>>,
    /// Evaluations, on the terminal (a bound: Nelder–Mead makes one to four per iteration).
    progress: indicatif::ProgressBar,
}

fn gains_of(p: &[f64]) -> Gains {
    Gains { kp_link: p[0].exp(), kv_link: p[1].exp(), kp_motor: p[2].exp(), kv_motor: p[3].exp() }
}

impl Problem {
    fn cost_of(&self, gains: Gains) -> Result<f64, String> {
        if gains.validate().is_err() {
            return Ok(STOPPED_COST * self.scenarios.len() as f64);
        }
        // The scenarios on every core; summed in their order, so the cost is the same bits
        // however many cores ran them.
        let terms: Vec<Result<f64, String>> = self
            .scenarios
            .par_iter()
            .zip(&self.reference)
            .map(|(sc, reference)| {
                let mut sc = sc.clone();
                sc.gains = GainChoice::Custom(gains);
                let (m, stopped) = measured(&self.params, &sc)?;
                Ok(cost(&m, stopped.is_some(), reference, self.max_limit_time))
            })
            .collect();
        terms.into_iter().try_fold(0.0, |sum, t| t.map(|t| sum + t))
    }
}

impl CostFunction for Problem {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, p: &Self::Param) -> Result<Self::Output, Error> {
        let gains = gains_of(p);
        let cost = self.cost_of(gains).map_err(Error::msg)?;
        if let Ok(mut path) = self.path.lock() {
            path.push(Step { gains, cost });
        }
        self.progress.inc(1);
        Ok(cost)
    }
}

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
    if scenarios.is_empty() {
        return Err("tune needs at least one scenario".into());
    }
    if let Some(sc) = scenarios.iter().find(|s| s.controller != ControllerKind::Modified) {
        return Err(format!(
            "{}: tuning is of the modified controller's gains, and it uses the {:?} controller",
            sc.name, sc.controller
        ));
    }
    let positive = [start.kp_link, start.kv_link, start.kp_motor, start.kv_motor];
    if positive.iter().any(|g| g.is_nan() || *g <= 0.0) {
        return Err("the starting gains must all be positive (the tuner works on their logarithms)".into());
    }
    if !(max_limit_time.is_finite() && max_limit_time >= 0.0) {
        return Err(format!("--max-limit-time {max_limit_time} s: must be finite and >= 0"));
    }
    let mut reference = Vec::new();
    for sc in &scenarios {
        let mut sc = sc.clone();
        sc.gains = GainChoice::Custom(start);
        let (m, stopped) = measured(params, &sc)?;
        if let Some(reason) = stopped {
            return Err(format!("{}: the starting gains stop the run: {reason}", sc.name));
        }
        reference.push(m);
    }
    let x0: Vec<f64> = positive.iter().map(|g| g.ln()).collect();
    // The initial simplex: the start and one vertex per gain, half a unit of ln (×1.65)
    // away, its sign drawn from the seed.
    let mut rng = fastrand::Rng::with_seed(seed);
    let mut simplex = vec![x0.clone()];
    for k in 0..4 {
        let mut v = x0.clone();
        v[k] += if rng.bool() { 0.5 } else { -0.5 };
        simplex.push(v);
    }
    let progress = crate::progress(5 + 4 * iterations, "evaluations at most");
    let problem = Problem {
        params: params.clone(),
        scenarios: scenarios.clone(),
        reference,
        max_limit_time,
        path: Mutex::new(Vec::new()),
        progress: progress.clone(),
    };
    let start_cost = problem.cost_of(start)?;
    let solver = NelderMead::new(simplex).with_sd_tolerance(1e-3).map_err(|e| e.to_string())?;
    let result = Executor::new(problem, solver)
        .configure(|state| state.max_iters(iterations))
        .run()
        .map_err(|e| e.to_string())?;
    progress.finish_and_clear();
    let best = result.state().get_best_param().cloned().unwrap_or(x0);
    let best_cost = result.state().get_best_cost();
    let path = result
        .problem
        .problem
        .as_ref()
        .and_then(|p| p.path.lock().ok().map(|v| v.clone()))
        .unwrap_or_default();
    let best_gains = gains_of(&best);
    let summary = |sc: &Scenario, g: Gains| -> Result<(f64, f64, f64), String> {
        let mut sc = sc.clone();
        sc.gains = GainChoice::Custom(g);
        let (m, _) = measured(params, &sc)?;
        Ok((m.peak_uncommanded, m.final_position_error, m.time_at_torque_limit))
    };
    let mut outcomes = Vec::new();
    for sc in &scenarios {
        outcomes.push(Outcome {
            scenario: sc.name.clone(),
            start: summary(sc, start)?,
            best: summary(sc, best_gains)?,
        });
    }
    Ok(Tuned {
        scenarios: scenarios.iter().map(|s| s.name.clone()).collect(),
        outcomes,
        start: Step { gains: start, cost: start_cost },
        best: Step { gains: best_gains, cost: best_cost },
        path,
    })
}
