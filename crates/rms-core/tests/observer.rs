//! The link-state observer (issue 24 part 1, the report's "Observer for link variables"):
//! started wrong, its estimate converges within the ambiguity the motor measurements leave
//! on every loaded case; the modified controller on it keeps the report's finding over the
//! RMS controller; the RMS controller, which reads no link state, flies the same bits on
//! it; an observed run saves, restores and switches like any other.

#![cfg(not(target_arch = "wasm32"))]

mod common;

use nalgebra::Vector3;
use rms_core::observer::ambiguity;
use rms_core::sweep::measured;
use rms_core::{ControlSettings, LinkStates, Params, Scenario, Scheme, Simulation, Telemetry};

fn observed(mut sc: Scenario) -> Scenario {
    sc.link_states = LinkStates::Observed;
    sc
}

/// The largest link-angle estimate error of a sample over the three joints, rad.
fn angle_error(s: &Telemetry) -> f64 {
    (0..3).map(|j| (s.ql_est[j] - s.ql[j]).abs()).fold(0.0, f64::max)
}

/// The report's parameters under `scheme`.
fn under(scheme: Scheme) -> Params {
    let mut params = Params::default();
    params.numerics.scheme = scheme;
    params
}

/// A run of `sc` under `scheme` whose observer starts with its link angles off by `error`
/// (rad).
fn started_wrong(sc: &Scenario, error: Vector3<f64>, scheme: Scheme) -> Simulation {
    let mut snapshot = Simulation::new(under(scheme), sc).unwrap().snapshot();
    snapshot.state.observer.as_mut().expect("observed link states run an observer").model.ql += error;
    Simulation::from_snapshot(snapshot).unwrap()
}

/// Every loaded scenario, observed, with every link-angle estimate started 3× the
/// ambiguity bound off (signs alternating): within 5 s the error is within 2× the bound
/// (`Δ √(T_mf/T_Δ) / N` = 3.2e-4 rad) and stays there to the end of the run. On the
/// controller's exact model, stepped by the plant's own sub-steps (the fixed scheme), it
/// ends far inside the bound (at most 0.07 of it, Fig. 23); the check of a quarter of it
/// after 5 s catches an observer that drifts. Under the exponential scheme the observer's
/// prediction, exponential steps of the controller's model, still takes other steps than the
/// plant's where their modes or the split and joined forms differ, and the motor's transient
/// left over moves the estimate within the band the motors cannot see into: the check is
/// half the bound there (at most 0.16 of it, Fig. 22; 0.28 with a Runge–Kutta prediction).
#[test]
fn started_wrong_the_estimate_converges_within_the_ambiguity_on_every_loaded_case() {
    let bound = ambiguity(&Params::default());
    assert!((bound - 3.207e-4).abs() < 1e-6, "{bound}");
    let error = Vector3::new(3.0, -3.0, 3.0) * bound;
    let mut loaded = 0;
    for (sc, scheme, drift) in common::SCENARIO_TEXTS
        .iter()
        .map(|t| Scenario::from_json(t).unwrap())
        .filter(|s| s.payload)
        .map(observed)
        .flat_map(|sc| [(sc.clone(), Scheme::Fixed, 0.25), (sc, Scheme::Exponential, 0.5)])
    {
        loaded += 1;
        let mut sim = started_wrong(&sc, error, scheme);
        let mut first = None;
        let mut worst = 0.0f64;
        sim.run_until(sc.duration, |s| {
            first.get_or_insert(angle_error(s));
            if s.t >= 5.0 {
                worst = worst.max(angle_error(s));
            }
        })
        .unwrap_or_else(|e| panic!("{}: {e}", sc.name));
        let first = first.unwrap();
        assert!((first - 3.0 * bound).abs() < 1e-9, "{}: started {first:.3e} off", sc.name);
        println!("{} {scheme:?}: {:.2} of the bound after 5 s", sc.name, worst / bound);
        assert!(worst <= 2.0 * bound, "{}: {worst:.3e} rad after 5 s (bound {bound:.3e})", sc.name);
        assert!(worst <= drift * bound, "{} {scheme:?}: {worst:.3e} rad after 5 s", sc.name);
    }
    assert_eq!(loaded, 36, "the loaded scenarios, Figs. 11–29, under both schemes");
}

/// The modified controller on observed link states keeps the report's finding on Figs. 13
/// and 14: peak uncommanded motion under half the RMS controller's (Fig. 11); and it is
/// within 5 % of the same controller on measured link states (REPORT.md gives the ratios).
#[test]
fn the_modified_controller_on_observed_states_keeps_half_the_rms_uncommanded_motion() {
    let params = Params::default();
    let (rms, _) = measured(&params, &common::scenario("fig11")).unwrap();
    for name in ["fig13", "fig14"] {
        let sc = common::scenario(name);
        let (exact, _) = measured(&params, &sc).unwrap();
        let (ours, stopped) = measured(&params, &observed(sc)).unwrap();
        assert!(stopped.is_none(), "{name}");
        assert!(
            ours.peak_uncommanded < 0.5 * rms.peak_uncommanded,
            "{name}: {:.3e} m against fig11's {:.3e} m",
            ours.peak_uncommanded,
            rms.peak_uncommanded
        );
        let ratio = ours.peak_uncommanded / exact.peak_uncommanded;
        assert!((ratio - 1.0).abs() < 0.05, "{name}: observed over measured {ratio:.3}");
    }
}

/// The RMS controller reads no link state: on observed link states its arm flies the same
/// bits (only the estimate columns differ), and the estimates follow the links.
#[test]
fn the_rms_controller_flies_the_same_bits_on_observed_states() {
    let sc = common::scenario("fig11");
    let run = |sc: &Scenario| {
        let mut sim = Simulation::new(Params::default(), sc).unwrap();
        let mut out = Vec::new();
        sim.run_until(sc.duration, |s| out.push(*s)).unwrap();
        out
    };
    let (measured_run, observed_run) = (run(&sc), run(&observed(sc)));
    assert_eq!(measured_run.len(), observed_run.len());
    for (a, b) in measured_run.iter().zip(&observed_run) {
        assert_eq!((a.ql, a.qld, a.qm, a.qmd, a.tau), (b.ql, b.qld, b.qm, b.qmd, b.tau), "t = {}", a.t);
        assert_eq!((a.ql_est, a.qld_est), (a.ql, a.qld), "measured: the links themselves");
    }
    // Started on an unloaded spring (the scenarios start at rest with no deflection), the
    // estimate is exact at first and stays within the bound.
    let bound = ambiguity(&Params::default());
    assert!(observed_run.iter().all(|s| angle_error(s) <= bound));
    assert!(observed_run.iter().any(|s| angle_error(s) > 0.0), "an estimate, not a copy");
}

/// An observed run saved halfway and restored ends in the bits of the uninterrupted run;
/// the snapshot carries the observer's state, and one with a non-finite estimate is
/// refused by name.
#[test]
fn an_observed_run_saves_and_restores_with_the_same_bits() {
    let sc = observed(common::scenario("fig13"));
    let mut whole = Simulation::new(Params::default(), &sc).unwrap();
    whole.run_until(sc.duration, |_| {}).unwrap();
    let mut first = Simulation::new(Params::default(), &sc).unwrap();
    first.run_until(sc.duration / 2.0, |_| {}).unwrap();
    let text = serde_json::to_string(&first.snapshot()).unwrap();
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert!(value["state"]["observer"]["model"].is_object());
    let mut second = Simulation::from_snapshot(serde_json::from_str(&text).unwrap()).unwrap();
    second.run_until(sc.duration, |_| {}).unwrap();
    assert_eq!(whole.state().bits(), second.state().bits());
    let mut bad = first.snapshot();
    bad.state.observer.as_mut().unwrap().model.qld[1] = f64::NAN;
    let e = Simulation::from_snapshot(bad).unwrap_err().to_string();
    assert!(e.contains("observer state is not finite"), "{e}");
    // The observer follows a snapshot's settings (a what-if re-runs a snapshot with its
    // settings changed): dropped where they say measured, started at the links where they
    // say observed and it has none.
    let mut measured = first.snapshot();
    measured.state.settings.link_states = LinkStates::Measured;
    assert!(Simulation::from_snapshot(measured).unwrap().state().observer.is_none());
    let mut missing = first.snapshot();
    missing.state.observer = None;
    let restored = Simulation::from_snapshot(missing).unwrap();
    assert_eq!(restored.state().observer.unwrap().ql(), restored.state().plant.ql);
    // Measured runs carry none, so their snapshots read as before the observer existed.
    let plain = Simulation::new(Params::default(), &common::scenario("fig13")).unwrap();
    let value = serde_json::to_value(plain.snapshot()).unwrap();
    assert!(value["state"].get("observer").is_none());
}

/// Switched on mid-run, the observer starts where one running since the start would be
/// (at the link states; tests above: within 1e-5 rad on the exact model), so Fig. 13 (no
/// torque limit) switched on during the step's onset, its springs wound, runs to its end;
/// the estimate then follows the links within a quarter of the ambiguity (half under the
/// exponential scheme, see above). Switched off, the controller reads the links again and
/// the observer is dropped.
#[test]
fn switched_on_mid_run_the_observer_starts_at_the_links_and_follows_them() {
    let bound = ambiguity(&Params::default());
    for (name, at, scheme, drift) in [
        ("fig14", 3.0, Scheme::Fixed, 0.25),
        ("fig13", 0.1, Scheme::Fixed, 0.25),
        ("fig14", 3.0, Scheme::Exponential, 0.5),
        ("fig13", 0.1, Scheme::Exponential, 0.5),
    ] {
        let sc = common::scenario(name);
        let mut sim = Simulation::new(under(scheme), &sc).unwrap();
        sim.run_until(at, |_| {}).unwrap();
        let settings = ControlSettings { link_states: LinkStates::Observed, ..*sim.settings() };
        sim.set_settings(settings).unwrap();
        let switched = *sim.step_sample().unwrap();
        assert_eq!(angle_error(&switched), 0.0, "{name}");
        let mut worst = 0.0f64;
        sim.run_until(sc.duration, |s| worst = worst.max(angle_error(s)))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        println!("{name} {scheme:?}: {:.2} of the bound", worst / bound);
        assert!(worst > 0.0 && worst < drift * bound, "{name} {scheme:?}: {worst:.3e}");
        sim.set_settings(ControlSettings { link_states: LinkStates::Measured, ..settings }).unwrap();
        let back = *sim.step_sample().unwrap();
        assert_eq!(angle_error(&back), 0.0);
        assert!(sim.state().observer.is_none());
    }
}

/// The gains are parameters with ranges; one outside is refused by name.
#[test]
fn observer_gains_outside_their_ranges_are_refused() {
    for (field, value) in [("torque_gain", 0.0), ("torque_gain", 2.0), ("rate_gain", -0.1)] {
        let text = format!("{{\"observer\": {{\"{field}\": {value}}}}}");
        let e = Params::from_json(&text).unwrap_err().to_string();
        assert!(e.contains(&format!("observer.{field}")), "{e}");
    }
    let e = rms_core::inputs::link_states_named("estimated").unwrap_err().to_string();
    assert_eq!(e, "--link-states `estimated`: must be `measured` or `observed`");
}
