//! The passivity monitor ([`rms_core::passivity`]) along nonlinear runs: the energy supplied
//! through the motors against the mechanical energy stored.

mod common;
use common::{coasting, frictionless, scenario};
use rms_core::passivity::{deepest_fall, finer, integrator_error, shortfalls, tolerance};
use rms_core::{Fidelity, Params, Scenario, Simulation, Telemetry};

fn run(params: Params, scenario: &Scenario) -> Vec<Telemetry> {
    let mut sim = Simulation::new(params, scenario).unwrap();
    let mut out = Vec::new();
    sim.run_until(scenario.duration, |s| out.push(*s)).unwrap();
    out
}

fn margins(run: &[Telemetry]) -> impl Iterator<Item = (f64, f64)> + Clone + '_ {
    run.iter().map(|s| (s.t, s.passivity_margin))
}

/// Frictionless, uncontrolled, gearboxes wound beyond the backlash and let go: the arm is
/// lossless and nothing is supplied, so the margin is the integrator's energy error alone.
/// Classical Runge–Kutta damps an oscillation a little (the margin rises, by up to 3 % of
/// the energy over 40 s unloaded, where link 3 rings against its motor near 185 rad/s); its
/// falls, which the monitor flags, are the integrator's error too: within the tolerance
/// that the same run at twice the sub-steps measures.
/// (Under the fixed scheme, whose sub-steps the finer run halves; the exponential scheme's
/// drift is `energy_passivity.rs`'s.)
#[test]
fn a_lossless_arm_keeps_its_energy() {
    let mut lossless = frictionless();
    lossless.numerics.scheme = rms_core::Scheme::Fixed;
    for payload in [true, false] {
        let scenario = coasting(payload, [3.0, -2.5, 2.0], 40.0);
        let (r, fine) = (run(lossless.clone(), &scenario), run(finer(&lossless), &scenario));
        let e0 = r[0].energy;
        assert!(e0 > 1.0, "the test needs energy in the arm: {e0} J");
        assert!(
            r.iter().all(|s| s.supplied_energy == [0.0; 3]),
            "nothing is supplied with the controller off"
        );
        let wandered = r.iter().map(|s| s.passivity_margin.abs()).fold(0.0, f64::max);
        let (fall, error) = (deepest_fall(margins(&r)), integrator_error(&r, &fine));
        println!(
            "payload {payload}: E0 {e0:.4} J, |margin| up to {wandered:.3e} J, deepest fall {fall:.3e} J, \
             integrator's error {error:.3e} J"
        );
        assert!(wandered < 0.05 * e0, "payload {payload}: the margin wandered {wandered:e} J of {e0} J");
        assert!(
            shortfalls(margins(&r), tolerance(&r, &fine)).is_empty(),
            "payload {payload}: fell {fall:e} J"
        );
        // The finer run's own error is a sixteenth or so: it barely wanders.
        let finer_wandered = fine.iter().map(|s| s.passivity_margin.abs()).fold(0.0, f64::max);
        assert!(
            finer_wandered < wandered / 8.0,
            "payload {payload}: {finer_wandered:e} J at twice the sub-steps"
        );
    }
}

/// With the controller on but no friction (Simplified: no gear losses either) the plant is
/// lossless from motor torque to motor rate: what the motors supplied is what the arm
/// stored, so the supplied energy is the motor power integrated, to the integrator's error.
#[test]
fn without_friction_the_supplied_energy_is_the_stored_energy() {
    for name in ["fig13", "fig37"] {
        let r = run(frictionless(), &scenario(name));
        let moved =
            r.iter().map(|s| s.supplied_energy.iter().map(|w| w.abs()).sum::<f64>()).fold(0.0, f64::max);
        let worst = r.iter().map(|s| s.passivity_margin.abs()).fold(0.0, f64::max);
        let e = r.iter().map(|s| s.energy).fold(0.0, f64::max);
        println!(
            "{name}: supplied up to {moved:.4e} J, stored up to {e:.4e} J, |margin| up to {worst:.3e} J"
        );
        assert!(moved > 1e-3, "{name}: the motors supplied nothing");
        assert!(worst < 1e-3 * moved, "{name}: {worst:e} J unaccounted of {moved:e} J");
    }
}

/// Closed-loop runs under both controllers, loaded and unloaded, with the torque limit, in
/// the Full model and on observed link states: the plant never gives out more energy than it
/// took in beyond the integrator's error (no shortfall against the tolerance the run at twice
/// the sub-steps measures), and its frictions dissipate (the margin ends positive).
#[test]
fn closed_loop_runs_take_in_more_energy_than_they_give_out() {
    let mut cases: Vec<(String, Scenario)> =
        ["fig12", "fig13", "fig14", "fig22", "fig37"].iter().map(|n| (n.to_string(), scenario(n))).collect();
    let mut full = scenario("fig13");
    full.fidelity = Fidelity::Full;
    cases.push(("fig13 Full".into(), full));
    let mut observed = scenario("fig13");
    observed.link_states = rms_core::LinkStates::Observed;
    cases.push(("fig13 observed".into(), observed));
    for (name, s) in &cases {
        let r = run(Params::default(), s);
        let fine = run(finer(&Params::default()), s);
        let tol = tolerance(&r, &fine);
        let flagged = shortfalls(margins(&r), tol);
        let last = r.last().unwrap();
        println!(
            "{name}: margin {:.4e} J, supplied {:?} J, deepest fall {:.3e} J, tolerance {tol:.3e} J",
            last.passivity_margin,
            last.supplied_energy,
            deepest_fall(margins(&r))
        );
        assert!(flagged.is_empty(), "{name}: energy came out: {flagged:?}");
        assert!(last.passivity_margin > 0.0, "{name}: nothing dissipated");
    }
}

/// A payload released between samples changes the stored energy at once; no motor supplied
/// that, and the monitor leaves it out (each sample's balance is its own): across the
/// release the margin moves by one sample's dissipation, not by the energy the payload took.
#[test]
fn a_payload_released_mid_run_does_not_enter_the_balance() {
    let s = scenario("fig13");
    let mut sim = Simulation::new(Params::default(), &s).unwrap();
    let mut before = Vec::new();
    sim.run_until(5.0, |t| before.push(*t)).unwrap();
    let mut settings = *sim.settings();
    settings.payload = false;
    sim.set_settings(settings).unwrap();
    let mut after = Vec::new();
    sim.run_until(5.1, |t| after.push(*t)).unwrap();
    let (last, first) = (before.last().unwrap(), &after[0]);
    let released = (first.energy - last.energy).abs();
    let moved = first.passivity_margin - last.passivity_margin;
    // One sample's dissipation before the release, for scale.
    let usual = last.passivity_margin - before[before.len() - 2].passivity_margin;
    println!("released {released:.4e} J; the margin moved {moved:.4e} J (a sample before: {usual:.4e} J)");
    assert!(released > 1e-3, "the release changes the stored energy: {released:e} J");
    assert!(moved.abs() < 0.1 * released && moved.abs() < 10.0 * usual.abs().max(1e-9), "{moved:e} J");
}
