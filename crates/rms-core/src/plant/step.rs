//! Sub-steps of the plant: with the mode switches located inside them (the default), or
//! with the stick logic applied between them (`numerics.locate_events = false`).
//!
//! Located: every mode of [`Modes`] is held through the sub-step, so each Runge–Kutta stage
//! sees one smooth branch of the right-hand side. If a guard is negative at the end, the
//! earliest zero is found by regula falsi (Illinois) on that guard along the Runge–Kutta
//! solution from the sub-step's start, to [`EVENT_TOLERANCE`] of the sub-step (or for
//! [`EVENT_ITERATIONS`], whichever comes first: a guard that jumps is bisected; the
//! exponential scheme's fallback searches the sub-step's dense output instead and steps to
//! the zero found, [`PlantContext::locate_dense`]); the state
//! there is the start of the rest of the sub-step, in the modes the state is then in. A
//! motor or link whose rate went through zero is set to exactly zero at the event, where
//! it sticks if friction can hold it and reverses otherwise.

use super::{Guard, PlantContext, PlantState, Sign, Stage};

/// Most events located within one sub-step; the rest of a sub-step with more is
/// integrated in the modes of the last one, with the stick logic of the unlocated scheme
/// after it.
const MAX_EVENTS: usize = 8;
/// Regula falsi iterations per event, at most.
const EVENT_ITERATIONS: usize = 12;
/// The same for the adaptive scheme's steps, up to a whole sample long: a guard that does
/// not converge by regula falsi within 12 iterations is left up to `2⁻¹²` of the step
/// from its zero, and in the Full model's gear modes that was 1e-5 rad of link angle over
/// Fig. 14 whatever the tolerance (bisection ensures 40 reach `EVENT_TOLERANCE`).
const EVENT_ITERATIONS_ADAPTIVE: usize = 40;
/// An event is located to this fraction of the (remaining) sub-step.
const EVENT_TOLERANCE: f64 = 1e-7;

/// How [`PlantContext::locate_with`] makes its trial states within a sub-step.
#[derive(Clone, Copy)]
pub(super) enum Trials<'a> {
    /// Classical Runge–Kutta steps from the sub-step's start (the fixed scheme's).
    Rk4,
    /// Dormand–Prince steps ([`super::adaptive`]).
    Dopri,
    /// The sub-step's dense output (its stages `k2`, `k3`, `k4`): about a fifth of the
    /// evaluations of [`Trials::Rk4`] a trial ([`PlantContext::locate_dense`]).
    Dense(&'a [PlantState; 3]),
}

/// Whether the guard `(kind, joint)` went from non-negative in `start` to negative in `end`.
#[inline]
fn crossed(start: &Stage, end: &Stage, kind: usize, j: usize) -> bool {
    start.guards[kind][j] >= 0.0 && end.guards[kind][j] < 0.0
}

/// Whether any guard went from non-negative in `start` to negative in `end`.
#[inline]
pub(super) fn any_crossed(start: &Stage, end: &Stage) -> bool {
    (0..super::GUARD_KINDS).any(|k| (0..3).any(|j| crossed(start, end, k, j)))
}

/// The cubic Hermite interpolant on `[0, 1]` with values `g0`, `g1` and derivatives `d0`,
/// `d1` (per unit of the interval) at its ends, at `theta`.
#[inline]
fn hermite(g0: f64, g1: f64, d0: f64, d1: f64, theta: f64) -> f64 {
    let a = d0 + d1 + 2.0 * (g0 - g1);
    let b = 3.0 * (g1 - g0) - 2.0 * d0 - d1;
    ((a * theta + b) * theta + d0) * theta + g0
}

/// Where the interpolant of [`hermite`] falling at 0 (`d0 < 0`) and rising at 1 (`d1 > 0`)
/// has its minimum in `(0, 1)`.
fn hermite_minimum(g0: f64, g1: f64, d0: f64, d1: f64) -> Option<f64> {
    let a = d0 + d1 + 2.0 * (g0 - g1);
    let b = 3.0 * (g1 - g0) - 2.0 * d0 - d1;
    // p'(θ) = 3a θ² + 2b θ + d0: one root in (0, 1), where p' turns from negative to positive.
    let (qa, qb, qc) = (3.0 * a, 2.0 * b, d0);
    let theta = if qa.abs() < 1e-300 {
        -qc / qb
    } else {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc < 0.0 {
            return None;
        }
        let root = disc.sqrt();
        // The root with p'' = 2 qa θ + qb > 0.
        let q = -0.5 * (qb + qb.signum() * root);
        let (r1, r2) = (q / qa, if q != 0.0 { qc / q } else { f64::NAN });
        [r1, r2].into_iter().find(|&r| r > 0.0 && r < 1.0 && 2.0 * qa * r + qb > 0.0)?
    };
    (theta > 0.0 && theta < 1.0).then_some(theta)
}

impl PlantContext<'_> {
    /// One sub-step of `h` from `x`, whose right-hand side in its modes is `stage`, with the
    /// events located inside it. Leaves in `stage` the right-hand side at the new `x` in
    /// the modes the state is in there.
    pub(super) fn step_located(&self, x: &mut PlantState, stage: &mut Stage, h: f64) {
        self.step_located_by(x, stage, h, false);
    }

    /// [`PlantContext::step_located`], with the events located on the sub-step's dense
    /// output where `dense` (the exponential scheme's fallback: [`PlantContext::locate_dense`]).
    pub(super) fn step_located_by(&self, x: &mut PlantState, stage: &mut Stage, h: f64, dense: bool) {
        let mut left = h;
        for _ in 0..MAX_EVENTS {
            let (next, stages) = self.rk4_stages(x, &stage.rate, left, Some(&stage.modes));
            let end = self.evaluate(&next, Some(&stage.modes));
            let located = if dense {
                self.locate_dense(x, stage, &next, &end, left, &stages)
            } else {
                self.locate_with(x, stage, &next, &end, left, Trials::Rk4)
            };
            let Some((fraction, mut at, event)) = located else {
                *x = next;
                *stage = end;
                return;
            };
            // A rate whose guard went through zero stops exactly; it then sticks or
            // reverses in the modes taken from the state.
            for j in 0..3 {
                if stage.modes.joints[j].motor != Sign::Zero && event.guards[Guard::Motor as usize][j] < 0.0 {
                    at.qmd[j] = 0.0;
                }
                if stage.modes.joints[j].link != Sign::Zero && event.guards[Guard::Link as usize][j] < 0.0 {
                    at.qld[j] = 0.0;
                }
            }
            *x = at;
            *stage = self.evaluate(x, None);
            left *= 1.0 - fraction;
            if left <= 0.0 {
                return;
            }
        }
        let before = *x;
        let mut next = self.rk4(x, &stage.rate, left, Some(&stage.modes));
        self.stick_after_step(&before, &mut next);
        *x = next;
        *stage = self.evaluate(x, None);
    }

    /// The earliest guard zero within a sub-step of `h` from `x` (right-hand side `start`)
    /// that ended at `next` (right-hand side `end`, same modes): the fraction of the
    /// sub-step just past the zero, the state there and its right-hand side in the held
    /// modes. `None` when every guard stayed non-negative. The trial states are `trials`'.
    pub(super) fn locate_with(
        &self,
        x: &PlantState,
        start: &Stage,
        next: &PlantState,
        end: &Stage,
        h: f64,
        trials: Trials,
    ) -> Option<(f64, PlantState, Stage)> {
        // Long steps: as many iterations as the tolerance takes (bisection ensures it).
        let many = matches!(trials, Trials::Dopri);
        let advance = |f: f64| match trials {
            Trials::Dopri => self.dopri(x, &start.rate, f * h, &start.modes).0,
            Trials::Dense(stages) => x.dense_rk4(&start.rate, stages, h, f),
            Trials::Rk4 => self.rk4(x, &start.rate, f * h, Some(&start.modes)),
        };
        let any_crossed = |s: &Stage| any_crossed(start, s);
        let modes = start.modes;
        // Bracket [0, hi] with a crossing at hi.
        let (mut hi, mut hi_state, mut hi_stage) = (1.0, *next, *end);
        // A rate that slows through zero and back within the step has a guard that is
        // positive at both ends: look for a dip of its cubic (Hermite) interpolant.
        if let Some(dip) = self.rate_dip(start, end, h) {
            let trial = advance(dip);
            let trial_stage = self.evaluate(&trial, Some(&modes));
            if any_crossed(&trial_stage) {
                (hi, hi_state, hi_stage) = (dip, trial, trial_stage);
            }
        }
        if !any_crossed(&hi_stage) {
            return None;
        }
        // Each round moves the bracket's end to the left end of the last one: at most one
        // round per guard.
        for _ in 0..super::GUARD_KINDS * 3 {
            // The guard that crosses first by linear interpolation.
            let mut first: Option<(f64, usize, usize)> = None;
            for k in 0..super::GUARD_KINDS {
                for j in 0..3 {
                    if crossed(start, &hi_stage, k, j) {
                        let (g0, g1) = (start.guards[k][j], hi_stage.guards[k][j]);
                        let f = hi * g0 / (g0 - g1);
                        if first.is_none_or(|(best, _, _)| f < best) {
                            first = Some((f, k, j));
                        }
                    }
                }
            }
            let (estimate, k, j) = first?;
            // Regula falsi (Illinois) on [a, b]: the guard is >= 0 at a and < 0 at b.
            let (mut a, mut ga, mut a_state, mut a_stage) = (0.0, start.guards[k][j], *x, *start);
            let (mut b, mut gb, mut b_state, mut b_stage) = (hi, hi_stage.guards[k][j], hi_state, hi_stage);
            let mut f = estimate;
            let mut side = 0i8;
            for _ in 0..if many { EVENT_ITERATIONS_ADAPTIVE } else { EVENT_ITERATIONS } {
                if b - a <= EVENT_TOLERANCE {
                    break;
                }
                let trial = advance(f);
                let trial_stage = self.evaluate(&trial, Some(&modes));
                let gf = trial_stage.guards[k][j];
                if gf < 0.0 {
                    (b, gb, b_state, b_stage) = (f, gf, trial, trial_stage);
                    if side == 1 {
                        ga *= 0.5;
                    }
                    side = 1;
                } else {
                    (a, ga, a_state, a_stage) = (f, gf, trial, trial_stage);
                    if side == -1 {
                        gb *= 0.5;
                    }
                    side = -1;
                }
                f = a - ga * (b - a) / (gb - ga);
                if f <= a || f >= b {
                    f = 0.5 * (a + b);
                }
            }
            // Another guard already negative at a crossed earlier: locate that one in [0, a].
            if a > 0.0 && any_crossed(&a_stage) {
                (hi, hi_state, hi_stage) = (a, a_state, a_stage);
                continue;
            }
            return Some((b, b_state, b_stage));
        }
        Some((hi, hi_state, hi_stage))
    }

    /// As [`PlantContext::locate_with`] for a classical Runge–Kutta sub-step with stages
    /// `stages` (`k2`, `k3`, `k4`): the zero located on its dense output, then stepped to. Where
    /// the step has not crossed there (the extension is of third order, the step of fourth),
    /// or where the dense output finds no zero but a rate's interpolant dips below zero (the
    /// dense output may miss what the step meets), by trial steps.
    fn locate_dense(
        &self,
        x: &PlantState,
        start: &Stage,
        next: &PlantState,
        end: &Stage,
        h: f64,
        stages: &[PlantState; 3],
    ) -> Option<(f64, PlantState, Stage)> {
        match self.locate_with(x, start, next, end, h, Trials::Dense(stages)) {
            Some((b, ..)) => {
                let at = self.rk4(x, &start.rate, b * h, Some(&start.modes));
                let at_stage = self.evaluate(&at, Some(&start.modes));
                if any_crossed(start, &at_stage) {
                    return Some((b, at, at_stage));
                }
            }
            None if self.rate_dip(start, end, h).is_none() => return None,
            None => {}
        }
        self.locate_with(x, start, next, end, h, Trials::Rk4)
    }

    /// The earliest fraction of a step of `h` at which the cubic interpolant of a sliding
    /// body's rate guard (`±rate`, with its derivative `±acceleration` at both ends) dips
    /// below zero while the guard is non-negative at both ends.
    pub(super) fn rate_dip(&self, start: &Stage, end: &Stage, h: f64) -> Option<f64> {
        let mut earliest: Option<f64> = None;
        for j in 0..3 {
            let joint = &start.modes.joints[j];
            for (kind, sign, d0, d1) in [
                (Guard::Motor, joint.motor, start.rate.qmd[j], end.rate.qmd[j]),
                (Guard::Link, joint.link, start.rate.qld[j], end.rate.qld[j]),
            ] {
                let (g0, g1) = (start.guards[kind as usize][j], end.guards[kind as usize][j]);
                let (d0, d1) = (sign.value() * d0 * h, sign.value() * d1 * h);
                if sign == Sign::Zero || g0 < 0.0 || g1 < 0.0 || d0 >= 0.0 || d1 <= 0.0 {
                    continue;
                }
                if let Some(theta) = hermite_minimum(g0, g1, d0, d1)
                    && hermite(g0, g1, d0, d1, theta) < 0.0
                    && earliest.is_none_or(|e| theta < e)
                {
                    earliest = Some(theta);
                }
            }
        }
        earliest
    }

    /// One sub-step of `h` without event location: the modes are those of each
    /// Runge–Kutta stage's own state, and the stick logic runs before and after the step.
    /// Returns the servo outputs at the start.
    pub(super) fn step_unlocated(&self, x: &mut PlantState, h: f64) -> super::ServoOutputs {
        let mut stage = self.evaluate(x, None);
        if self.stick_before_step(x, h, &stage) {
            stage = self.evaluate(x, None);
        }
        let before = *x;
        let mut next = self.rk4(x, &stage.rate, h, None);
        self.stick_after_step(&before, &mut next);
        *x = next;
        stage.out
    }
}
