//! Kinematics: the report's (53)→(54) pose, and the Jacobian (28) against finite differences.

// Native only: proptest and approx are native dev-dependencies.
#![cfg(not(target_arch = "wasm32"))]

use approx::assert_abs_diff_eq;
use nalgebra::Vector3;
use proptest::prelude::*;
use rms_core::kinematics::{forward, jacobian, jacobian_rate, singularity_measure};
use rms_core::params::ArmParams;

#[test]
fn configuration_53_gives_pose_54() {
    let l = ArmParams::default().lengths;
    let p = forward(&Vector3::new(-0.6242, 1.3002, -0.6260), &l);
    // The report prints x = 13.469 m, y = 0.39 m, θ = 0.05 rad: rounded to its digits.
    assert_abs_diff_eq!(p[0], 0.05, epsilon = 1e-12);
    assert_abs_diff_eq!(p[1], 13.469, epsilon = 5e-4);
    assert_abs_diff_eq!(p[2], 0.39, epsilon = 5e-3);
}

#[test]
fn determinant_is_l1_l2_sin_theta2() {
    let l = ArmParams::default().lengths;
    let q = Vector3::new(0.3, -0.7, 1.1);
    let det = jacobian(&q, &l).determinant();
    assert_abs_diff_eq!(det, l[0] * l[1] * (-0.7f64).sin(), epsilon = 1e-9);
    assert_abs_diff_eq!(singularity_measure(&q), 0.7f64.sin(), epsilon = 1e-15);
}

proptest! {
    #[test]
    fn jacobian_matches_finite_differences(a in -3.0..3.0f64, b in -3.0..3.0f64, c in -3.0..3.0f64) {
        let l = ArmParams::default().lengths;
        let q = Vector3::new(a, b, c);
        let j = jacobian(&q, &l);
        let h = 1e-6;
        for k in 0..3 {
            let mut dq = Vector3::zeros();
            dq[k] = h;
            let col = (forward(&(q + dq), &l) - forward(&(q - dq), &l)) / (2.0 * h);
            for r in 0..3 {
                prop_assert!((col[r] - j[(r, k)]).abs() < 1e-6, "J[{r},{k}] = {} vs {}", j[(r, k)], col[r]);
            }
        }
    }

    #[test]
    fn jacobian_rate_matches_finite_differences(a in -3.0..3.0f64, b in -3.0..3.0f64, c in -3.0..3.0f64,
                                                 w1 in -1.0..1.0f64, w2 in -1.0..1.0f64, w3 in -1.0..1.0f64) {
        let l = ArmParams::default().lengths;
        let (q, qd) = (Vector3::new(a, b, c), Vector3::new(w1, w2, w3));
        let h = 1e-6;
        let fd = (jacobian(&(q + qd * h), &l) - jacobian(&(q - qd * h), &l)) / (2.0 * h);
        let jd = jacobian_rate(&q, &qd, &l);
        prop_assert!((fd - jd).abs().max() < 1e-6);
    }
}
