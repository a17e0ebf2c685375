//! The link-state observer (the report's sec. 6, "Observer for link variables"): link
//! angles and rates estimated from what the RMS measures, for the modified controller.
//!
//! The existing RMS reads only motor variables: the motor rate from the tachometer and the
//! motor angle derived from it (`Simulation`'s sensors, faults applied). The report would
//! "derive nonlinear observers (most likely only including nonlinearities such as mass matrix
//! and Coulomb frictions, while ignoring Coriolis and centrifugal terms) to estimate the link
//! variables based on the motor variable measurements". This one is a sampled
//! predictor–corrector on the controller's own model of the plant:
//!
//! - **Predict.** Over each 8.75 ms sample the observer integrates a copy of the plant with
//!   the controller's model ([`crate::Params::controller_view`]: its mass matrix, spring and
//!   backlash, Coulomb frictions with their stick logic), the Coriolis and centrifugal
//!   torques left out, no fault known, its own copy of the analog tachometer filter (the
//!   digital controller does not see the filter's state), driven by the voltage the
//!   controller held. It uses the plant's sub-steps, so link 3's fast unloaded mode is
//!   integrated as the plant's is.
//! - **Started** where an observer that had run before would be on the exact model: at the
//!   link states ([`ObserverState::at_links`]), with a scenario's run (at rest) or switched
//!   on mid-run. The motor side alone cannot start it well in a transient (see
//!   MODEL_NOTES); the tests start it wrong on purpose instead.
//! - **Correct.** At the next sample the measured motor rate is compared with the
//!   prediction. The spring torque links the two sides, so a motor rate that came out
//!   lower than predicted says the spring carried more torque than the estimate gave it:
//!   `Δτ = −(θ̇m − θ̇̂m)/b`, with `b` the motor rate one sample after a unit torque step on
//!   the model's motor, back-EMF and tachometer filter damping it ([`motor_response`]).
//!   The spring torque estimate moves by `α Δτ` (link side: the deflection through the
//!   inverse spring, `δ̂ = k⁻¹(τ_G(δ̂) + α Δτ)`, `θ̂ℓ = (θm − δ̂)/N`), and the link rate
//!   estimate by `β c / T` for a link-angle correction `c`: an α–β corrector in spring
//!   torque. The motor states of the copy are then set to the measured ones.
//!
//! What it cannot see, it does not pretend to: inside the backlash band the spring carries
//! almost no torque (`τ_G ∝ δ²`, its inverse steep near zero), so a torque known within
//! `±T_mf` (a motor held by stiction feels no difference) leaves the link angle known only
//! within about `±Δ √(T_mf/T_Δ) / N` ([`ambiguity`], 0.32 mrad at the report's values);
//! in steady motion the spring carries only link friction. The estimate is shown there as
//! it is.
//!
//! Stage: (observer's model state, held voltage; measured motor angle and rate) =>
//! (link angle and rate estimates).

use crate::filters::TachFilter;
use crate::params::Params;
use crate::plant::{PlantContext, PlantState};
use crate::settings::ControlSettings;
use crate::spring::{forward_drive, gear_torque_on_motor, inverse_spring, spring_torque};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

pub mod gains;
pub use gains::{LinkStates, ObserverParams};

/// The observer's state: its model of the plant at the present sample, corrected by the
/// measurements (its link angles and rates are the estimates).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObserverState {
    /// The observer's copy of the plant's state.
    pub model: PlantState,
}

impl ObserverState {
    /// An observer started where one that had run before would be on the controller's exact
    /// model (within a quarter of the ambiguity after 5 s in every loaded scenario,
    /// tests/observer.rs): at the plant's link states and tachometer filter state (its copy, driven by the same motor rates, tracks
    /// it), with the measured motor states `qm`, `qmd`.
    pub fn at_links(plant: &PlantState, qm: Vector3<f64>, qmd: Vector3<f64>) -> Self {
        Self { model: PlantState { qm, qmd, ..*plant } }
    }

    /// Link angle estimates `θ̂ℓ` in rad.
    pub fn ql(&self) -> Vector3<f64> {
        self.model.ql
    }

    /// Link rate estimates `θ̇̂ℓ` in rad/s.
    pub fn qld(&self) -> Vector3<f64> {
        self.model.qld
    }

    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        self.model.is_finite()
    }
}

/// The motor rate in rad/s one sample after a unit torque step (1 N m) on a motor of the
/// model at rest, damped by back-EMF and the analog tachometer filter (no limits): how much
/// a constant torque error shows in the next measured rate.
pub fn motor_response(params: &Params, filter: &TachFilter) -> f64 {
    let s = &params.servo;
    let rate = |x: &[f64; 5]| {
        let (y, dx, _) = filter.evaluate(&[x[1], x[2], x[3], x[4]], x[0], None);
        let accel = (1.0 - s.kt_over_rl * (s.kb * x[0] + y)) / s.jm;
        [accel, dx[0], dx[1], dx[2], dx[3]]
    };
    const STEPS: u32 = 256;
    let h = params.numerics.sample_period / f64::from(STEPS);
    let add = |x: &[f64; 5], k: &[f64; 5], a: f64| -> [f64; 5] { std::array::from_fn(|i| x[i] + a * k[i]) };
    let mut x = [0.0; 5];
    for _ in 0..STEPS {
        let k1 = rate(&x);
        let k2 = rate(&add(&x, &k1, 0.5 * h));
        let k3 = rate(&add(&x, &k2, 0.5 * h));
        let k4 = rate(&add(&x, &k3, h));
        x = std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }
    x[0]
}

/// The link-angle ambiguity in rad (link side) of a spring torque known within `±T_mf`
/// inside the backlash band: `Δ √(T_mf / T_Δ) / N`.
pub fn ambiguity(params: &Params) -> f64 {
    let s = &params.servo;
    s.backlash * (s.t_mf / s.t_delta).sqrt() / s.n
}

/// Advances the observer's model over one sample with the held voltage of `ctx` (the
/// controller's model, [`PlantContext::coriolis`] off) as the plant is stepped under
/// `scheme`: in `substeps` Runge–Kutta sub-steps (the fixed and adaptive schemes), or in
/// exponential steps with the motor's transient exact (`cache` the step functions of the
/// controller's model). (Under the exponential scheme, predicted by Runge–Kutta sub-steps,
/// the motor's transient came out of each sample 0.25 % off the plant's, which the
/// correction took for a torque on the motor: on the exact model Fig. 13's estimate drifted
/// to 0.28 of the ambiguity, and its arm dissipated 38 J against 23 J.)
pub fn predict(
    ctx: &PlantContext<'_>,
    state: &mut ObserverState,
    scheme: crate::Scheme,
    substeps: u32,
    cache: &mut crate::plant::PhiCache,
) {
    let period = ctx.params.numerics.sample_period;
    match scheme {
        crate::Scheme::Exponential => {
            ctx.integrate_exponential(&mut state.model, period, substeps, cache);
        }
        crate::Scheme::Fixed | crate::Scheme::Adaptive => {
            ctx.integrate(&mut state.model, period / f64::from(substeps), substeps);
        }
    }
}

/// Corrects the predicted `state` with the measured motor angles `qm` and rates `qmd`:
/// `params` the controller's model, `response` its [`motor_response`].
pub fn correct(
    params: &Params,
    settings: &ControlSettings,
    gains: &ObserverParams,
    response: f64,
    qm: &Vector3<f64>,
    qmd: &Vector3<f64>,
    state: &mut ObserverState,
) {
    let s = &params.servo;
    let period = params.numerics.sample_period;
    let full = settings.full();
    let x = &mut state.model;
    for j in 0..3 {
        // The torque the motor felt beyond the prediction, then as the spring carries it.
        let felt = -(qmd[j] - x.qmd[j]) / response;
        let delta = qm[j] - s.n * x.ql[j];
        let per_spring = gear_torque_on_motor(1.0, forward_drive(qmd[j], delta), s, full);
        let tau = spring_torque(delta, s) + gains.torque_gain * felt / per_spring;
        let ql = (qm[j] - inverse_spring(tau, s)) / s.n;
        let c = ql - x.ql[j];
        x.ql[j] = ql;
        x.qld[j] += gains.rate_gain * c / period;
    }
    x.qm = *qm;
    x.qmd = *qmd;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::TachFilterKind;

    /// A unit torque step on the model's motor: back-EMF alone (pole `a = K_T K_B/(R_L J_m)`)
    /// gives `(1 − e^{−aT})/(a J_m)` after one sample; the tachometer loop damps it further;
    /// undamped it would be `T/J_m`.
    #[test]
    fn the_motor_response_is_damped_by_back_emf_and_the_tachometer_loop() {
        let p = Params::default();
        let s = &p.servo;
        let t = p.numerics.sample_period;
        let a = s.kt_over_rl * s.kb / s.jm;
        let back_emf = (1.0 - crate::math::exp(-a * t)) / (a * s.jm);
        let h = motor_response(&p, &TachFilter::new(TachFilterKind::H, &p.rms, &p.band_pass));
        assert!(h > 0.0 && h < back_emf && back_emf < t / s.jm);
        // The report's values (MODEL_NOTES): 8.51 rad/s per N m with H, 19.1 back-EMF
        // alone, 23.8 undamped.
        assert!((h - 8.509).abs() < 1e-3, "{h}");
        let mut off = p.clone();
        off.rms.k_i = 0.0;
        let none = motor_response(&off, &TachFilter::new(TachFilterKind::H, &off.rms, &off.band_pass));
        assert!((none - back_emf).abs() < 1e-9 * back_emf, "{none} against {back_emf}");
    }
}
