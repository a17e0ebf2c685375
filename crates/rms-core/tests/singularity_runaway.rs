//! Near-singular Jacobians give no NaN and are reported; a diverging run stops with a reason.

mod common;
use common::scenario;
use rms_core::{ControllerKind, Gains, Params, Simulation};

#[test]
fn straight_arm_commanded_along_itself_stays_finite_and_is_reported() {
    // θ2 = 0: det J = l1 l2 sin θ2 = 0 exactly.
    for axis in [rms_core::Axis::X, rms_core::Axis::Y, rms_core::Axis::Theta] {
        let mut sc = scenario("fig32");
        sc.initial_angles = [0.2, 0.0, 0.0];
        sc.command.axis = axis;
        sc.duration = 12.0;
        let mut sim = Simulation::new(Params::default(), &sc).unwrap();
        let mut flagged = false;
        sim.run_until(sc.duration, |s| {
            flagged |= s.near_singular;
            assert!(s.qld_des.iter().all(|w| w.is_finite()));
            assert!(
                s.qld_des
                    .iter()
                    .all(|w| w.abs() <= Params::default().rate_limits.unloaded.joint * (1.0 + 1e-12))
            );
        })
        .unwrap();
        assert!(flagged, "{axis:?}: the singular configuration must be reported");
        assert!(sim.state().plant.is_finite());
    }
}

#[test]
fn unloaded_arm_driven_to_full_reach_is_limited_not_nan() {
    // Fig. 38's ramp in x runs the unloaded arm out to its reach within the 40 s run.
    let sc = scenario("fig38");
    let mut sim = Simulation::new(Params::default(), &sc).unwrap();
    let mut flagged = false;
    sim.run_until(sc.duration, |s| flagged |= s.near_singular).unwrap();
    assert!(flagged);
    let reach: f64 = Params::default().arm.lengths.iter().sum();
    let p = sim.telemetry().pose;
    assert!((p[1] * p[1] + p[2] * p[2]).sqrt() < reach);
}

#[test]
fn a_diverging_run_stops_with_the_quantity_and_time() {
    let mut sc = scenario("fig13");
    sc.controller = ControllerKind::Modified;
    // A motor rate gain of 1e4 V s/rad in a loop sampled at 8.75 ms is unstable.
    sc.gains = rms_core::scenario::GainChoice::Custom(Gains { kv_motor: 1e4, ..Gains::default() });
    sc.torque_limit = false;
    let mut sim = Simulation::new(Params::default(), &sc).unwrap();
    let err = sim.run_until(sc.duration, |_| {}).unwrap_err();
    assert!(err.t > 0.0 && err.t < sc.duration);
    let msg = err.to_string();
    assert!(msg.contains("joint") && msg.contains("t = "), "{msg}");
    // Once stopped, it stays stopped with the same reason.
    assert_eq!(sim.step_sample().unwrap_err(), err);
    assert_eq!(sim.stopped(), Some(&err));
}
