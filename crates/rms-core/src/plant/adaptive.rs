//! Error-controlled steps inside a controller sample (`numerics.scheme = "adaptive"`): the
//! Dormand–Prince 5(4) pair (Dormand and Prince 1980; Hairer, Nørsett and Wanner, *Solving
//! Ordinary Differential Equations I*, sec. II.5), first same as last, with its fourth-order
//! solution as the error estimate and the fifth-order one carried on (local
//! extrapolation).
//!
//! Each step holds the modes of its start, as the fixed scheme's sub-steps do, and a guard
//! that goes negative inside it is located by the same regula falsi ([`super::step`]) on
//! the pair's solution. The step's error is measured in link angles: the link angles and
//! the motor angles over the gear ratio `N` as they are, and the rates (link, motor over
//! `N`, the tachometer filter's over `N`) times the sample period, each against
//! `numerics.tolerance` in rad; the largest of these ratios is the error norm `ε`. A step
//! with `ε ≤ 1` is taken; the next step is `h · min(5, max(0.2, 0.9 ε^(-1/4)))` (the
//! exponent `1/4`, that of the embedded order, rather than `1/5`: a square root twice is
//! correctly rounded on every target, a power is not, so native and WebAssembly runs take
//! the same steps). A rejected step is retried at `h · max(0.2, 0.9 ε^(-1/4))`. The step
//! proposed after a sample's first step is carried to the next sample's start
//! ([`crate::SimState::plant_step`]): each sample starts with the transient of its new held
//! voltage, so the step that suited the last sample's start suits this one's better than
//! the long step proposed at its end (carrying that one was rejected about once a sample).
//!
//! The motor's electrical–mechanical pole (≈ 318 1/s) is inside the pair's stability
//! region for a whole 8.75 ms sample (`hλ ≈ −2.8` against ≈ −3.3), but the transient it
//! makes at each sample's start is not resolved by one step: at the default tolerance a
//! sample takes 1.6–3.5 steps (six right-hand sides each) against the fixed scheme's four
//! sub-steps (four each), which makes this scheme slower than the fixed one at the same
//! accuracy (docs/MODEL_NOTES.md, "Error-controlled steps").

use super::{Guard, Modes, PlantContext, PlantState, ServoOutputs, Sign};

/// Most steps (taken or rejected) in one sample before the rest of it is left to the fixed
/// scheme's sub-steps with located events (a chattering mode or a tolerance too fine).
const MAX_STEPS: u32 = 64;
/// Smallest step as a fraction of the sample: a step this short is taken whatever its
/// error.
const MIN_FRACTION: f64 = 1e-6;

/// A zero rate.
const ZERO: PlantState = PlantState {
    ql: nalgebra::Vector3::new(0.0, 0.0, 0.0),
    qld: nalgebra::Vector3::new(0.0, 0.0, 0.0),
    qm: nalgebra::Vector3::new(0.0, 0.0, 0.0),
    qmd: nalgebra::Vector3::new(0.0, 0.0, 0.0),
    filter: [[0.0; 4]; 3],
    work: nalgebra::Vector3::new(0.0, 0.0, 0.0),
};

/// `x + Σ (h cᵢ) kᵢ`, accumulated in place.
fn stage_state(x: &PlantState, h: f64, terms: &[(&PlantState, f64)]) -> PlantState {
    let mut y = *x;
    for (k, c) in terms {
        y.add_assign_scaled(k, h * c);
    }
    y
}

/// The Dormand–Prince coefficients: `a` by rows, the fifth-order weights `b` and the
/// weights of the difference from the fourth-order solution `e = b − b̂` (the last for the
/// first-same-as-last stage, the right-hand side at the new state).
const A2: [f64; 1] = [1.0 / 5.0];
const A3: [f64; 2] = [3.0 / 40.0, 9.0 / 40.0];
const A4: [f64; 3] = [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0];
const A5: [f64; 4] = [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0];
const A6: [f64; 5] = [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0];
const B: [f64; 6] = [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0];
const E: [f64; 7] =
    [71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0];

impl PlantContext<'_> {
    /// The fifth-order solution one step of `h` from `x` (first stage `k1`) in the modes
    /// `held`, and the part of its error estimate `h Σ eᵢ kᵢ` from the first six stages
    /// (the seventh is the right-hand side at the new state, [`Self::error_norm`]).
    pub(super) fn dopri(
        &self,
        x: &PlantState,
        k1: &PlantState,
        h: f64,
        held: &Modes,
    ) -> (PlantState, PlantState) {
        let held = Some(held);
        let rate = |terms: &[(&PlantState, f64)]| self.evaluate(&stage_state(x, h, terms), held).rate;
        let k2 = rate(&[(k1, A2[0])]);
        let k3 = rate(&[(k1, A3[0]), (&k2, A3[1])]);
        let k4 = rate(&[(k1, A4[0]), (&k2, A4[1]), (&k3, A4[2])]);
        let k5 = rate(&[(k1, A5[0]), (&k2, A5[1]), (&k3, A5[2]), (&k4, A5[3])]);
        let k6 = rate(&[(k1, A6[0]), (&k2, A6[1]), (&k3, A6[2]), (&k4, A6[3]), (&k5, A6[4])]);
        let next = stage_state(x, h, &[(k1, B[0]), (&k3, B[2]), (&k4, B[3]), (&k5, B[4]), (&k6, B[5])]);
        let mut error =
            stage_state(&ZERO, h, &[(k1, E[0]), (&k3, E[2]), (&k4, E[3]), (&k5, E[4]), (&k6, E[5])]);
        error.work = nalgebra::Vector3::zeros();
        (next, error)
    }

    /// The error norm `ε` of a step of `h` whose error estimate from its first six stages
    /// is `error` and whose new state's rate is `k7`.
    fn error_norm(&self, error: &PlantState, k7: &PlantState, h: f64) -> f64 {
        let mut e = *error;
        e.add_assign_scaled(k7, h * E[6]);
        let n = self.params.servo.n;
        let t = self.params.numerics.sample_period;
        let mut worst: f64 = 0.0;
        for j in 0..3 {
            let filter = e.filter[j].iter().fold(0.0f64, |m, f| m.max(f.abs()));
            for x in [e.ql[j], e.qm[j] / n, t * e.qld[j], t * e.qmd[j] / n, t * filter / n] {
                worst = worst.max(x.abs());
            }
        }
        worst / self.params.numerics.tolerance
    }

    /// Advances `x` by one controller sample of `period` seconds in error-controlled steps,
    /// starting with a step of `*step` (the whole sample where it is zero) and leaving in
    /// `*step` the step proposed for the next sample. Returns the servo outputs at the
    /// start of the sample and the steps taken (events split a step in two).
    pub fn integrate_adaptive(&self, x: &mut PlantState, period: f64, step: &mut f64) -> (ServoOutputs, u32) {
        let mut stage = self.evaluate(x, None);
        let out = stage.out;
        let mut left = period;
        let mut h = if *step > 0.0 { step.min(period) } else { period };
        let (mut taken, mut tries) = (0, 0);
        let mut first: Option<f64> = None;
        while left > 0.0 {
            if tries == MAX_STEPS {
                // The rest in the fixed scheme's number of sub-steps, events located as it
                // locates them.
                let n = self.params.numerics.substeps_for(self.settings.fidelity);
                for _ in 0..n {
                    self.step_located(x, &mut stage, left / f64::from(n));
                }
                taken += n;
                break;
            }
            tries += 1;
            let last = h >= left * (1.0 - 1e-9);
            let hs = if last { left } else { h };
            let (next, error) = self.dopri(x, &stage.rate, hs, &stage.modes);
            let end = self.evaluate(&next, Some(&stage.modes));
            let err = self.error_norm(&error, &end.rate, hs);
            let short = hs <= MIN_FRACTION * period;
            // A NaN error is a failed step: shrink it. A step already as short as allowed is
            // taken whatever its error; a non-finite state it leaves stops the run there
            // (the simulation's check after each sample), with the quantity named.
            if (err.is_nan() || err > 1.0) && !short {
                h = hs * if err.is_finite() { (0.9 / err.sqrt().sqrt()).max(0.2) } else { 0.2 };
                continue;
            }
            let grow = if err > 0.0 { (0.9 / err.sqrt().sqrt()).clamp(0.2, 5.0) } else { 5.0 };
            taken += 1;
            first.get_or_insert(hs * grow);
            match self.locate_with(x, &stage, &next, &end, hs, super::step::Trials::Dopri) {
                None => {
                    *x = next;
                    stage = end;
                    left = if last { 0.0 } else { left - hs };
                    h = hs * grow;
                }
                Some((fraction, mut at, event)) => {
                    for j in 0..3 {
                        if stage.modes.joints[j].motor != Sign::Zero
                            && event.guards[Guard::Motor as usize][j] < 0.0
                        {
                            at.qmd[j] = 0.0;
                        }
                        if stage.modes.joints[j].link != Sign::Zero
                            && event.guards[Guard::Link as usize][j] < 0.0
                        {
                            at.qld[j] = 0.0;
                        }
                    }
                    *x = at;
                    stage = self.evaluate(x, None);
                    left = if fraction >= 1.0 && last { 0.0 } else { left - fraction * hs };
                }
            }
        }
        *step = first.unwrap_or(h).min(period);
        (out, taken)
    }
}
