//! The passivity monitor of a nonlinear run: the energy that went into the plant through
//! its motors against the energy it stored.
//!
//! The report's passive pairs are "the motor torque and motor velocity". The plant (links,
//! motors, gear springs, frictions, gear efficiencies) stores the mechanical energy `E`
//! (link and motor kinetic energy, spring energy) and obeys
//! `dE/dt = Σ_j τ_j θ̇m,j − D` with a dissipation `D ≥ 0` (friction, gear losses). The mass
//! matrix couples the joints, so there is no storage per joint: the monitor keeps the total
//! margin `m(t) = Σ_j ∫ τ_j θ̇m,j dt − (E(t) − E(0)) = ∫ D dt` (telemetry
//! `passivity_margin`, with each joint's supplied energy `∫ τ_j θ̇m,j dt` in
//! `supplied_energy1..3`), which a passive plant never lets fall. The supplied energy is a
//! quadrature integrated with the state by the same Runge–Kutta stages
//! ([`crate::plant::PlantState::work`]); each sample's balance is taken under that sample's
//! parameters, so a payload released between samples does not enter it.
//!
//! The integrator makes the margin wander by its own error, and the tolerance is that
//! error as measured on the run itself: the run again at twice the sub-steps ([`finer`]),
//! where classical Runge–Kutta's error falls about sixteen-fold, so that the two margins'
//! difference is nearly the whole error of the run at its own sub-steps. [`tolerance`] is
//! [`SAFETY`] times the largest difference; [`shortfalls`] flags a stretch where the margin
//! lies more than that below its highest value so far: more energy came out than went in,
//! beyond what the integrator's error explains.
//!
//! This is the plant's passivity from motor torque to motor rate, the property the report's
//! design starts from. The report's own passivity argument (its (79)–(80)) is about the
//! error system of the modified controller: with the plant passive from `τ` to `θ̇m`, the
//! controller's feedback of the errors makes the closed loop's error energy a storage
//! function. The monitor checks the premise along every nonlinear run (stiction, backlash,
//! torque limits and all), not the closed loop's error energy.

use serde::{Deserialize, Serialize};

/// The tolerance's factor on the integrator's measured error ([`tolerance`]).
pub const SAFETY: f64 = 4.0;

/// The tolerance's floor in J, for a run that holds almost no energy: far below any energy
/// a motor moves in a sample, far above rounding.
pub const ABSOLUTE_TOLERANCE: f64 = 1e-9;

/// `params` under the fixed scheme with twice its sub-steps per sample in both models: the
/// run whose difference from the run under `params` measures the integrator's error (under
/// the default exponential scheme, whose error is about that of the 4 fixed sub-steps, its
/// difference from 8 of them; the sub-steps alone would change only the samples where a
/// mode switches).
pub fn finer(params: &crate::Params) -> crate::Params {
    let mut p = params.clone();
    p.numerics.scheme = crate::Scheme::Fixed;
    p.numerics.substeps *= 2;
    p.numerics.substeps_full *= 2;
    p
}

/// The integrator's error on the margin of a run, J: the largest difference of the margins
/// of the run (`coarse`) and the same run at twice the sub-steps (`fine`, [`finer`]) over
/// their common samples.
pub fn integrator_error(coarse: &[crate::Telemetry], fine: &[crate::Telemetry]) -> f64 {
    coarse.iter().zip(fine).map(|(a, b)| (a.passivity_margin - b.passivity_margin).abs()).fold(0.0, f64::max)
}

/// The tolerance of a run's monitor in J: [`SAFETY`] times the integrator's error
/// ([`integrator_error`] of `coarse` against `fine`), at least [`ABSOLUTE_TOLERANCE`].
pub fn tolerance(coarse: &[crate::Telemetry], fine: &[crate::Telemetry]) -> f64 {
    (SAFETY * integrator_error(coarse, fine)).max(ABSOLUTE_TOLERANCE)
}

/// A stretch of a run where more energy came out of the plant than went in, beyond the
/// tolerance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Shortfall {
    /// The first sample's time in the stretch, s.
    pub start: f64,
    /// The last sample's time in the stretch, s.
    pub end: f64,
    /// The largest fall of the margin below its highest value before it, J.
    pub depth: f64,
}

/// The stretches of a run, `(t, passivity_margin)` per sample (s, J), where the margin lies
/// more than `tolerance` J below its highest value so far.
pub fn shortfalls(samples: impl IntoIterator<Item = (f64, f64)>, tolerance: f64) -> Vec<Shortfall> {
    let mut out: Vec<Shortfall> = Vec::new();
    let mut peak = f64::NEG_INFINITY;
    let mut open = false;
    for (t, margin) in samples {
        peak = peak.max(margin);
        let fall = peak - margin;
        if fall > tolerance {
            match out.last_mut() {
                Some(s) if open => {
                    s.end = t;
                    s.depth = s.depth.max(fall);
                }
                _ => out.push(Shortfall { start: t, end: t, depth: fall }),
            }
            open = true;
        } else {
            open = false;
        }
    }
    out
}

/// The lowest the margin fell below its highest value so far over `samples`, J (zero for a
/// margin that never falls).
pub fn deepest_fall(samples: impl IntoIterator<Item = (f64, f64)>) -> f64 {
    let mut peak = f64::NEG_INFINITY;
    let mut deepest = 0.0_f64;
    for (_, margin) in samples {
        peak = peak.max(margin);
        deepest = deepest.max(peak - margin);
    }
    deepest
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rising_margin_has_no_shortfall() {
        let samples = (0..100).map(|k| (f64::from(k) * 0.01, f64::from(k).sqrt()));
        assert!(shortfalls(samples.clone(), 1e-9).is_empty());
        assert_eq!(deepest_fall(samples), 0.0);
    }

    #[test]
    fn a_fall_beyond_the_tolerance_is_one_stretch_per_fall() {
        // Rises to 1, falls to 0.5 over two samples, recovers, falls again by 0.25.
        let m = [0.0, 1.0, 0.75, 0.5, 1.0, 1.25, 1.0, 1.25, 1.5];
        let samples = m.iter().enumerate().map(|(k, &m)| (k as f64, m));
        let s = shortfalls(samples.clone(), 0.1);
        assert_eq!(
            s,
            vec![
                Shortfall { start: 2.0, end: 3.0, depth: 0.5 },
                Shortfall { start: 6.0, end: 6.0, depth: 0.25 }
            ]
        );
        assert!((deepest_fall(samples) - 0.5).abs() < 1e-15);
        // Within the tolerance, nothing.
        assert!(shortfalls(m.iter().enumerate().map(|(k, &m)| (k as f64, m)), 0.6).is_empty());
    }
}
