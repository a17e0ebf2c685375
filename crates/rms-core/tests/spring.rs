//! The gearbox spring (25) and its inverse (Fig. 9): inverses of each other, continuous at Δ.

// Native only: proptest and approx are native dev-dependencies.
#![cfg(not(target_arch = "wasm32"))]

use proptest::prelude::*;
use rms_core::params::ServoParams;
use rms_core::spring::{inverse_spring, spring_energy, spring_torque};

proptest! {
    #[test]
    fn inverse_spring_inverts_the_spring(x in -50.0..50.0f64) {
        let s = ServoParams::default();
        let back = spring_torque(inverse_spring(x, &s), &s);
        prop_assert!((back - x).abs() <= 1e-12 * x.abs().max(1.0), "{x} -> {back}");
    }

    #[test]
    fn spring_inverts_the_inverse(d in -20.0..20.0f64) {
        let s = ServoParams::default();
        let back = inverse_spring(spring_torque(d, &s), &s);
        prop_assert!((back - d).abs() <= 1e-9 * d.abs().max(1.0), "{d} -> {back}");
    }

    #[test]
    fn spring_energy_is_the_integral_of_the_torque(d in -10.0..10.0f64) {
        let s = ServoParams::default();
        let h = 1e-6;
        let de = (spring_energy(d + h, &s) - spring_energy(d - h, &s)) / (2.0 * h);
        prop_assert!((de - spring_torque(d, &s)).abs() < 1e-6);
    }
}

#[test]
fn spring_and_inverse_are_continuous_at_the_backlash() {
    let s = ServoParams::default();
    for sign in [1.0, -1.0] {
        let below = spring_torque(sign * s.backlash * (1.0 - 1e-12), &s);
        let above = spring_torque(sign * s.backlash * (1.0 + 1e-12), &s);
        assert!((below - sign * s.t_delta).abs() < 1e-9 && (above - below).abs() < 1e-9);
        let inv_below = inverse_spring(sign * s.t_delta * (1.0 - 1e-12), &s);
        let inv_above = inverse_spring(sign * s.t_delta * (1.0 + 1e-12), &s);
        assert!((inv_below - sign * s.backlash).abs() < 1e-9 && (inv_above - inv_below).abs() < 1e-9);
    }
    // Stiffness beyond the band is K_G.
    let d = 3.0;
    let k = (spring_torque(d + 1e-3, &s) - spring_torque(d, &s)) / 1e-3;
    assert!((k - s.k_g).abs() < 1e-9);
}
