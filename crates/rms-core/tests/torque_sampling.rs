//! When a sample's motor torque is taken: at the sample instant `t_k`, from the state at
//! `t_k` and the voltage the controller computes then (held over the period), before the
//! plant's sub-steps. A run restored at `t_k` and not yet stepped shows exactly that
//! torque, so the sample stepped from `t_k` must carry the same bits. (Taken after the
//! sub-steps instead, an independent implementation found the no-limit runs' peak torques
//! 1.4–2.5× higher: docs/MODEL_NOTES.md,
//! "When the torque is sampled".)

#![cfg(not(target_arch = "wasm32"))]

mod common;

use rms_core::{Params, Simulation};

#[test]
fn a_samples_torque_is_the_one_at_its_start() {
    for name in ["fig13", "fig22", "fig31"] {
        let sc = common::scenario(name);
        let mut sim = Simulation::new(Params::default(), &sc).unwrap();
        let (mut compared, mut changed) = (0, 0);
        let mut previous = None;
        for _ in 0..400 {
            // A restored run not yet stepped has applied no event due now; compare where none is.
            let due = sim.state().pending.first().is_some_and(|e| e.at <= sim.time() + 1e-9);
            let at_start = *Simulation::from_snapshot(sim.snapshot()).unwrap().telemetry();
            let stepped = *sim.step_sample().unwrap();
            if !due {
                assert_eq!(stepped.t, at_start.t);
                assert_eq!(stepped.tau, at_start.tau, "{name} at t = {}: applied torque", stepped.t);
                assert_eq!(
                    stepped.tau_demand, at_start.tau_demand,
                    "{name} at t = {}: demanded torque",
                    stepped.t
                );
                compared += 1;
            }
            changed += usize::from(previous.is_some_and(|p| p != stepped.tau_demand));
            previous = Some(stepped.tau_demand);
        }
        assert!(
            compared > 390 && changed > 300,
            "{name}: {compared} compared, torque changed {changed} times"
        );
    }
}
