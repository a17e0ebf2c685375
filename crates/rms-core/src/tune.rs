//! Automatic tuning of the modified controller's four gains: Nelder–Mead (argmin) over
//! the logarithms of the gains minimizes [`crate::sweep::cost`] summed over chosen
//! scenarios (each relative to the starting gains' run), with its penalty for time at the
//! torque limit beyond a bound. Deterministic on every target: the same specification
//! gives the same path, natively (`rmsim tune`, scenarios on every core) and in the page's
//! worker.

use crate::scenario::GainChoice;
use crate::sweep::{STOPPED_COST, cost, measured};
use crate::{
    ControllerKind, Gains, Invalid, Measures, OutOfRange, ParamError, Params, Scenario, SimError, StopReason,
};
use argmin::core::{CostFunction, Error, Executor, State};
use argmin::solver::neldermead::NelderMead;
use serde::{Deserialize, Serialize};
use std::cell::RefCell;

/// Most Nelder–Mead iterations a tuning may ask for.
pub const MAX_ITERATIONS: u64 = 500;

/// What to tune on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// The parameters.
    pub params: Params,
    /// The scenarios (each with the modified controller).
    pub scenarios: Vec<Scenario>,
    /// The starting gains (all positive).
    pub start: Gains,
    /// Seconds at the torque limit allowed per scenario before the penalty, s.
    pub max_limit_time: f64,
    /// Nelder–Mead iterations at most, in `[1, 500]`.
    pub iterations: u64,
    /// Seed of the initial simplex's turn.
    pub seed: u64,
}

/// One evaluation of the tuner: the gains and their cost.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Step {
    /// The gains tried.
    pub gains: Gains,
    /// Their cost (dimensionless).
    pub cost: f64,
}

/// One scenario's measures with the starting and the best gains.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// The scenario.
    pub scenario: String,
    /// `(peak uncommanded deviation, final position error, seconds at the torque limit)`
    /// with the starting gains (rad or m, rad or m, s).
    pub start: (f64, f64, f64),
    /// The same with the best gains.
    pub best: (f64, f64, f64),
}

/// What the tuner found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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

/// Runs the scenarios with the gains: one result per scenario, in order. The CLI runs
/// them on every core; [`sequential`] one after another.
pub type Evaluate<'a> =
    &'a dyn Fn(&[Scenario], Gains) -> Vec<Result<(Measures, Option<StopReason>), SimError>>;

/// Runs the scenarios one after another under `params`.
pub fn sequential(
    params: &Params,
    scenarios: &[Scenario],
    gains: Gains,
) -> Vec<Result<(Measures, Option<StopReason>), SimError>> {
    scenarios
        .iter()
        .map(|sc| {
            let mut sc = sc.clone();
            sc.gains = GainChoice::Custom(gains);
            measured(params, &sc)
        })
        .collect()
}

/// The cost function over the logarithms of the four gains.
struct Problem<'a> {
    spec: &'a Spec,
    /// Per scenario: the starting gains' measures.
    reference: Vec<Measures>,
    evaluate: Evaluate<'a>,
    progress: Progress<'a>,
    path: RefCell<Vec<Step>>,
}

fn gains_of(p: &[f64]) -> Gains {
    use crate::math::exp;
    Gains { kp_link: exp(p[0]), kv_link: exp(p[1]), kp_motor: exp(p[2]), kv_motor: exp(p[3]) }
}

impl Problem<'_> {
    fn cost_of(&self, gains: Gains) -> Result<f64, SimError> {
        if gains.validate().is_err() {
            return Ok(STOPPED_COST * self.spec.scenarios.len() as f64);
        }
        // Summed in the scenarios' order, so the cost is the same bits however they ran.
        let runs = (self.evaluate)(&self.spec.scenarios, gains);
        let mut sum = 0.0;
        for (run, reference) in runs.into_iter().zip(&self.reference) {
            let (m, stopped) = run?;
            sum += cost(&m, stopped.is_some(), reference, self.spec.max_limit_time);
        }
        Ok(sum)
    }
}

impl CostFunction for Problem<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, p: &Self::Param) -> Result<Self::Output, Error> {
        let gains = gains_of(p);
        let cost = self.cost_of(gains)?;
        let step = Step { gains, cost };
        (self.progress)(&step);
        self.path.borrow_mut().push(step);
        Ok(cost)
    }
}

impl Spec {
    /// Checks the specification: scenarios of the modified controller, positive starting
    /// gains, a finite non-negative bound, iterations in range, valid parameters.
    pub fn validate(&self) -> Result<(), TuneError> {
        if self.scenarios.is_empty() {
            return Err(TuneError::NoScenario);
        }
        if let Some(sc) = self.scenarios.iter().find(|s| s.controller != ControllerKind::Modified) {
            return Err(TuneError::NotModified { scenario: sc.name.clone(), controller: sc.controller });
        }
        let g = self.start;
        if [g.kp_link, g.kv_link, g.kp_motor, g.kv_motor].iter().any(|g| g.is_nan() || *g <= 0.0) {
            return Err(TuneError::NotPositive);
        }
        g.validate().map_err(TuneError::Start)?;
        if !(self.max_limit_time.is_finite() && self.max_limit_time >= 0.0) {
            return Err(TuneError::LimitTime(self.max_limit_time));
        }
        if !(1..=MAX_ITERATIONS).contains(&self.iterations) {
            return Err(TuneError::Iterations(self.iterations));
        }
        self.params.validate()?;
        Ok(self.scenarios.iter().try_for_each(|s| s.validate())?)
    }
}

/// A tuning the core refuses, or one that could not go on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TuneError {
    /// No scenario to tune on.
    #[error("tune needs at least one scenario")]
    NoScenario,
    /// A scenario not of the modified controller.
    #[error(
        "{scenario}: tuning is of the modified controller's gains, and it uses the {controller:?} controller"
    )]
    NotModified {
        /// The scenario's name.
        scenario: String,
        /// Its controller.
        controller: ControllerKind,
    },
    /// A starting gain that is zero or negative.
    #[error("the starting gains must all be positive (the tuner works on their logarithms)")]
    NotPositive,
    /// A starting gain outside the gains' range.
    #[error(transparent)]
    Start(OutOfRange),
    /// A bound on the time at the torque limit that is negative or not finite, s.
    #[error("--max-limit-time {0} s: must be finite and >= 0")]
    LimitTime(f64),
    /// An iteration count outside `[1, MAX_ITERATIONS]`.
    #[error("{0} iterations: must be in [1, {MAX_ITERATIONS}]")]
    Iterations(u64),
    /// A bad parameter set.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// A bad scenario.
    #[error(transparent)]
    Scenario(#[from] Invalid),
    /// The starting gains make a scenario's run stop.
    #[error("{scenario}: the starting gains stop the run: {reason}")]
    StartStops {
        /// The scenario's name.
        scenario: String,
        /// Why its run stopped.
        reason: StopReason,
    },
    /// A run that could not be made.
    #[error(transparent)]
    Run(#[from] SimError),
    /// The optimizer's own failure (argmin's message).
    #[error("{0}")]
    Solver(String),
}

impl TuneError {
    /// An optimizer's error: the run's error where a run failed inside it.
    fn solver(e: Error) -> Self {
        match e.downcast::<SimError>() {
            Ok(run) => TuneError::Run(run),
            Err(other) => TuneError::Solver(other.to_string()),
        }
    }
}

/// Called with each evaluation of the optimizer as it is made: its initial simplex's 5,
/// then at most 4 per iteration (the start's own runs are not counted). The steps come in
/// the order of [`Tuned::path`], and are the same bits.
pub type Progress<'a> = &'a dyn Fn(&Step);

/// Tunes as `spec` asks, running the scenarios with `evaluate` and calling `progress` after
/// every evaluation of the optimizer.
pub fn tune_with(spec: &Spec, evaluate: Evaluate<'_>, progress: Progress<'_>) -> Result<Tuned, TuneError> {
    spec.validate()?;
    let start = spec.start;
    let mut reference = Vec::new();
    for (sc, run) in spec.scenarios.iter().zip(evaluate(&spec.scenarios, start)) {
        let (m, stopped) = run?;
        if let Some(reason) = stopped {
            return Err(TuneError::StartStops { scenario: sc.name.clone(), reason });
        }
        reference.push(m);
    }
    let x0: Vec<f64> = [start.kp_link, start.kv_link, start.kp_motor, start.kv_motor]
        .iter()
        .map(|g| crate::math::ln(*g))
        .collect();
    // The initial simplex: the start and one vertex per gain, half a unit of ln (×1.65)
    // away, its sign drawn from the seed.
    let mut rng = fastrand::Rng::with_seed(spec.seed);
    let mut simplex = vec![x0.clone()];
    for k in 0..4 {
        let mut v = x0.clone();
        v[k] += if rng.bool() { 0.5 } else { -0.5 };
        simplex.push(v);
    }
    let problem = Problem { spec, reference, evaluate, progress, path: RefCell::new(Vec::new()) };
    let start_cost = problem.cost_of(start)?;
    let solver = NelderMead::new(simplex).with_sd_tolerance(1e-3).map_err(TuneError::solver)?;
    let result = Executor::new(problem, solver)
        .configure(|state| state.max_iters(spec.iterations))
        .timer(false)
        .run()
        .map_err(TuneError::solver)?;
    let best = result.state().get_best_param().cloned().unwrap_or(x0);
    let best_cost = result.state().get_best_cost();
    let path = result.problem.problem.as_ref().map(|p| p.path.borrow().clone()).unwrap_or_default();
    let best_gains = gains_of(&best);
    let summary = |g: Gains| -> Result<Vec<(f64, f64, f64)>, SimError> {
        evaluate(&spec.scenarios, g)
            .into_iter()
            .map(|r| r.map(|(m, _)| (m.peak_uncommanded, m.final_position_error, m.time_at_torque_limit)))
            .collect()
    };
    let outcomes = spec
        .scenarios
        .iter()
        .zip(summary(start)?)
        .zip(summary(best_gains)?)
        .map(|((sc, start), best)| Outcome { scenario: sc.name.clone(), start, best })
        .collect();
    Ok(Tuned {
        scenarios: spec.scenarios.iter().map(|s| s.name.clone()).collect(),
        outcomes,
        start: Step { gains: start, cost: start_cost },
        best: Step { gains: best_gains, cost: best_cost },
        path,
    })
}

/// Tunes as `spec` asks, the scenarios run one after another.
pub fn tune(spec: &Spec) -> Result<Tuned, TuneError> {
    tune_reporting(spec, &|_| {})
}

/// As [`tune`], with each evaluation given to `progress` as it is made (before the
/// result's path holds it): the same evaluations, so the same bits.
pub fn tune_reporting(spec: &Spec, progress: Progress<'_>) -> Result<Tuned, TuneError> {
    tune_with(spec, &|scs, g| sequential(&spec.params, scs, g), progress)
}
