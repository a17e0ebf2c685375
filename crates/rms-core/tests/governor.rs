//! The command governor (issue 24, the report's "Saturation Avoidance"): Fig. 23 leaves
//! the torque limit, every other torque-limited case is as good as clamping or better (one
//! traded case, stated), nothing changes without a torque limit, and a governed run saves,
//! restores and is read like any other.

#![cfg(not(target_arch = "wasm32"))]

mod common;

use rms_core::sweep::measured;
use rms_core::{Governor, Params, Scenario, Simulation, Telemetry};

fn governed(mut sc: Scenario) -> Scenario {
    sc.governor = Governor::On;
    sc
}

fn samples(sc: &Scenario) -> (Vec<Telemetry>, Simulation) {
    let mut sim = Simulation::new(Params::default(), sc).unwrap();
    let mut out = Vec::new();
    sim.run_until(sc.duration, |s| out.push(*s)).unwrap();
    (out, sim)
}

/// Fig. 23 (Gain 2, step ẏ, torque limit): clamped, 39.9 s of 40 at the limit and
/// 0.259 m of uncommanded x; governed, at most 2 s at the limit and no more uncommanded
/// motion than the RMS controller's (Fig. 21, 2.25e-2 m), and the full command flown.
#[test]
fn fig23_with_the_governor_leaves_the_torque_limit() {
    let fig23 = common::scenario("fig23");
    let (clamped, _) = measured(&Params::default(), &fig23).unwrap();
    let (ours, stopped) = measured(&Params::default(), &governed(fig23.clone())).unwrap();
    let (rms, _) = measured(&Params::default(), &common::scenario("fig21")).unwrap();
    assert!(stopped.is_none());
    assert!(clamped.time_at_torque_limit > 39.0, "{}", clamped.time_at_torque_limit);
    assert!(ours.time_at_torque_limit <= 2.0, "{} s at the torque limit", ours.time_at_torque_limit);
    assert!(
        ours.peak_uncommanded <= rms.peak_uncommanded,
        "peak uncommanded {:.3e} m against the RMS controller's {:.3e} m",
        ours.peak_uncommanded,
        rms.peak_uncommanded
    );
    // The command is slowed, not dropped: the full 0.03048 m/s is reached within the
    // 10 s hold, and the commanded y travels more than the clamped arm did.
    let (governed_run, _) = samples(&governed(fig23.clone()));
    let (clamped_run, _) = samples(&fig23);
    let full = governed_run.iter().filter(|s| s.t < 10.0).map(|s| s.pose_rate_ref[2]).fold(0.0, f64::max);
    assert!((full - 0.03048).abs() < 1e-6, "largest commanded ẏ {full}");
    let travel = |run: &[Telemetry], i: fn(&Telemetry) -> f64| i(run.last().unwrap()) - i(&run[0]);
    let commanded = travel(&governed_run, |s| s.pose_ref[2]);
    let flown = travel(&clamped_run, |s| s.pose[2]);
    assert!(commanded > 1.5 * flown, "governed commanded y {commanded:.3} m, clamped flew {flown:.3} m");
    // Its scale is in the telemetry: below 1 while it holds the command back.
    assert!(governed_run.iter().any(|s| s.governor_scale < 0.5));
    assert!(governed_run.iter().all(|s| (0.0..=1.0).contains(&s.governor_scale)));
    assert!(clamped_run.iter().all(|s| s.governor_scale == 1.0));
}

#[test]
fn every_torque_limited_case_is_as_good_as_clamping_or_better() {
    let p = Params::default();
    let mut seen = 0;
    for text in common::SCENARIO_TEXTS {
        let sc = Scenario::from_json(text).unwrap();
        if !sc.torque_limit {
            continue;
        }
        seen += 1;
        let (clamped, _) = measured(&p, &sc).unwrap();
        let (ours, stopped) = measured(&p, &governed(sc.clone())).unwrap();
        assert!(stopped.is_none(), "{}: {stopped:?}", sc.name);
        let ratio = ours.peak_uncommanded / clamped.peak_uncommanded;
        assert!(
            ratio <= 1.1,
            "{}: peak uncommanded {:.3e} governed against {:.3e} clamped ({ratio:.2}×)",
            sc.name,
            ours.peak_uncommanded,
            clamped.peak_uncommanded
        );
        assert!(
            ours.time_at_torque_limit <= clamped.time_at_torque_limit + 0.05,
            "{}: {:.2} s at the torque limit governed against {:.2} s clamped",
            sc.name,
            ours.time_at_torque_limit,
            clamped.time_at_torque_limit
        );
    }
    assert_eq!(seen, 26);
}

/// Fig. 30 (RMS controller, unloaded, step θ̇): its rate loop demands about twice the
/// limit on joint 3 for a sample or two at the step's onset and stop, which the motor
/// follows within them. Within the horizon that spike passes and the run is clamping's, bit
/// for bit; with no horizon (the one-step governor) the command is ramped over seconds and
/// the unloaded arm drifts more than a tenth further. Fig. 35's onset spike comes back 8
/// samples later and is governed from its first sample.
#[test]
fn a_passing_spike_is_let_through_and_a_recurring_one_is_not() {
    let fig30 = common::scenario("fig30");
    let rows = |run: &[Telemetry]| run.iter().map(rms_core::csv::row).collect::<Vec<_>>();
    let (clamped, _) = samples(&fig30);
    let (ours, _) = samples(&governed(fig30.clone()));
    assert!(clamped.iter().any(|s| s.torque_saturated.iter().any(|x| *x)), "fig30 saturates clamped");
    assert!(rows(&clamped) == rows(&ours), "fig30 governed differs from clamped");
    let mut one_step = Params::default();
    one_step.governor.horizon = 0.0;
    let (before, _) = measured(&one_step, &governed(fig30.clone())).unwrap();
    let (clamped_m, _) = measured(&Params::default(), &fig30).unwrap();
    assert!(
        before.peak_uncommanded > 1.1 * clamped_m.peak_uncommanded,
        "one-step governor {:.3e} m against clamped {:.3e} m",
        before.peak_uncommanded,
        clamped_m.peak_uncommanded
    );
    let fig35 = common::scenario("fig35");
    let (c35, _) = measured(&Params::default(), &fig35).unwrap();
    let (g35, _) = measured(&Params::default(), &governed(fig35)).unwrap();
    assert!(c35.time_at_torque_limit > 1.0 && g35.time_at_torque_limit < 0.05, "{c35:?} {g35:?}");
    assert!(g35.peak_uncommanded < 0.5 * c35.peak_uncommanded, "{c35:?} {g35:?}");
}

/// Without a torque limit the governor has nothing to avoid: every sample and the plant's
/// and controller's final state are the same bits with it on or off.
#[test]
fn without_a_torque_limit_the_governor_changes_no_bit() {
    for name in ["fig13", "fig22", "fig23", "fig40"] {
        let mut sc = common::scenario(name);
        sc.torque_limit = false;
        let (off, off_sim) = samples(&sc);
        let (on, on_sim) = samples(&governed(sc));
        let rows = |run: &[Telemetry]| run.iter().map(rms_core::csv::row).collect::<Vec<_>>();
        assert!(rows(&off) == rows(&on), "{name}: a sample differs");
        let (a, b) = (off_sim.state(), on_sim.state());
        assert_eq!((a.plant, a.loop_state, a.q_des), (b.plant, b.loop_state, b.q_des), "{name}");
    }
}

/// A governed run saved mid-way (as JSON) and restored continues with the same bits, and
/// the governor can be switched on during a run.
#[test]
fn a_governed_run_saves_restores_and_switches_on() {
    let sc = governed(common::scenario("fig23"));
    let (whole, whole_sim) = samples(&sc);
    let mut first = Simulation::new(Params::default(), &sc).unwrap();
    first.run_until(3.0, |_| {}).unwrap();
    let json = serde_json::to_string(&first.snapshot()).unwrap();
    let mut second = Simulation::from_snapshot(serde_json::from_str(&json).unwrap()).unwrap();
    let mut rest = Vec::new();
    second.run_until(sc.duration, |s| rest.push(*s)).unwrap();
    assert_eq!(rest.last(), whole.last());
    assert_eq!(second.state().bits(), whole_sim.state().bits());

    // Clamped for 1 s, then governed: it leaves the limit, later than when governed from
    // the start (the desired trajectory ran ahead of the arm during the clamped second and
    // that error is worked off at the limit; the governor only slows what is still to be
    // commanded), and long before the clamped run (39.9 s).
    let mut sim = Simulation::new(Params::default(), &common::scenario("fig23")).unwrap();
    sim.run_until(1.0, |_| {}).unwrap();
    let settings = rms_core::ControlSettings { governor: Governor::On, ..*sim.settings() };
    sim.set_settings(settings).unwrap();
    let mut saturated = 0;
    sim.run_until(40.0, |s| saturated += usize::from(s.torque_saturated.iter().any(|b| *b))).unwrap();
    let seconds = saturated as f64 * sim.params().numerics.sample_period;
    assert!(seconds < 10.0, "{seconds} s at the limit after switching on");
}

/// Bad settings are refused with the field named; the governor is absent from scenarios
/// and settings that predate it.
#[test]
fn the_governor_is_read_and_checked() {
    let text = include_str!("../../../assets/scenarios/fig23.json");
    let on = text.replace("\"duration\"", "\"governor\": \"on\",\n  \"duration\"");
    assert_eq!(Scenario::from_json(&on).unwrap().governor, Governor::On);
    assert_eq!(Scenario::from_json(text).unwrap().governor, Governor::Off);
    // A scenario without it writes none, so the bundled files read and write the same.
    assert!(!serde_json::to_string(&Scenario::from_json(text).unwrap()).unwrap().contains("governor"));
    let bad = text.replace("\"duration\"", "\"governor\": \"maybe\",\n  \"duration\"");
    let e = Scenario::from_json(&bad).unwrap_err().to_string();
    assert!(e.contains("governor") && e.contains("maybe"), "{e}");
    let e = rms_core::inputs::governor_named("maybe").unwrap_err().to_string();
    assert_eq!(e, "--governor `maybe`: must be `off` or `on`");
    let e = Params::from_json(r#"{"governor": {"demand_fraction": 2}}"#).unwrap_err().to_string();
    assert!(e.contains("governor.demand_fraction"), "{e}");
    let e = Params::from_json(r#"{"governor": {"rise_time": 0}}"#).unwrap_err().to_string();
    assert!(e.contains("governor.rise_time"), "{e}");
    // Settings recorded before the governor existed read as off.
    let mut settings = serde_json::to_value(rms_core::ControlSettings::default()).unwrap();
    settings.as_object_mut().unwrap().remove("governor");
    let read: rms_core::ControlSettings = serde_json::from_value(settings).unwrap();
    assert_eq!(read.governor, Governor::Off);
}
