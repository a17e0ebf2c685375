//! The mass matrix (2), (4)-(12): symmetric positive definite over configurations, loaded or not.

// Native only: proptest and approx are native dev-dependencies.
#![cfg(not(target_arch = "wasm32"))]

use nalgebra::Vector3;
use proptest::prelude::*;
use rms_core::Params;
use rms_core::dynamics::ArmInertia;

proptest! {
    #[test]
    fn mass_matrix_is_symmetric_positive_definite(a in -6.3..6.3f64, b in -6.3..6.3f64, c in -6.3..6.3f64,
                                                   payload in any::<bool>()) {
        let inertia = ArmInertia::new(&Params::default(), payload);
        let m = inertia.mass_matrix(&Vector3::new(a, b, c));
        prop_assert_eq!(m, m.transpose());
        let eig = m.symmetric_eigenvalues();
        prop_assert!(eig.min() > 0.0, "eigenvalues {eig:?}");
        prop_assert!(m.cholesky().is_some());
    }
}

#[test]
fn payload_dominates_the_last_link() {
    let p = Params::default();
    let loaded = ArmInertia::new(&p, true);
    let unloaded = ArmInertia::new(&p, false);
    // Table 2's payload is two orders of magnitude above the arm (report, sec. 1.1).
    assert!(loaded.m33 > 100.0 * unloaded.m33);
    // l_cpl = l3 + l_pl / 2 from joint 3: m33 = I3 + I_pl + l_c3² m3 + l_cpl² m_pl.
    let l3 = p.arm.lengths[2];
    let l_cpl = l3 + p.payload.diameter / 2.0;
    let expected = p.arm.inertias[2]
        + p.payload.inertia
        + (l3 / 2.0).powi(2) * p.arm.masses[2]
        + l_cpl * l_cpl * p.payload.mass;
    assert!((loaded.m33 - expected).abs() < 1e-6 * expected);
}
