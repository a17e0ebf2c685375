//! Determinism: the same input gives the same bits; a run saved at t, restored and
//! continued ends with the same bits as an uninterrupted run.

mod common;
use common::scenario;
use rms_core::{Params, Simulation, Snapshot, Telemetry};

fn run_to_end(mut sim: Simulation, t_end: f64) -> (Vec<Telemetry>, Simulation) {
    let mut out = Vec::new();
    sim.run_until(t_end, |s| out.push(*s)).unwrap();
    (out, sim)
}

#[test]
fn same_input_same_bits() {
    for name in ["fig14", "fig23", "fig31"] {
        let sc = scenario(name);
        let (a, sa) = run_to_end(Simulation::new(Params::default(), &sc).unwrap(), sc.duration);
        let (b, sb) = run_to_end(Simulation::new(Params::default(), &sc).unwrap(), sc.duration);
        assert_eq!(a, b, "{name}: telemetry differs");
        assert_eq!(sa.state(), sb.state(), "{name}: final state differs");
    }
}

#[test]
fn saved_and_restored_run_continues_bit_for_bit() {
    let sc = scenario("fig14");
    let (_, uninterrupted) = run_to_end(Simulation::new(Params::default(), &sc).unwrap(), sc.duration);

    let mut first = Simulation::new(Params::default(), &sc).unwrap();
    first.run_until(12.3, |_| {}).unwrap();
    // Through JSON text, as a saved file would be.
    let text = serde_json::to_string(&first.snapshot()).unwrap();
    drop(first);
    let snapshot: Snapshot = serde_json::from_str(&text).unwrap();
    let restored = Simulation::from_snapshot(snapshot).unwrap();
    let (_, resumed) = run_to_end(restored, sc.duration);
    assert_eq!(resumed.state(), uninterrupted.state());
    assert_eq!(resumed.telemetry(), uninterrupted.telemetry());
}

#[test]
fn replaying_the_applied_events_reproduces_the_run() {
    use rms_core::{CommandMode, OperatorCommand, Profile};
    let mut sc = scenario("fig13");
    sc.command.level = 0.0;
    let mut live = Simulation::new(Params::default(), &sc).unwrap();
    let start = live.snapshot();
    // An operator flying by hand: a few deflections and a gain change mid-run.
    for (i, rates) in [[0.002, 0.0, 0.0], [0.0, 0.01, -0.005], [0.0, 0.0, 0.0]].iter().enumerate() {
        live.set_operator_command(OperatorCommand {
            mode: CommandMode::Cartesian,
            rates: *rates,
            profile: if i == 1 { Profile::Ramp { time: 2.0 } } else { Profile::Step },
        })
        .unwrap();
        live.run_for(3.0 + i as f64, |_| {}).unwrap();
        if i == 0 {
            let mut s = *live.settings();
            s.gains = rms_core::GainSet::Gain1.gains();
            live.set_settings(s).unwrap();
        }
    }
    // The log holds every event applied, the scenario's own included.
    let mut start = start;
    start.state.pending.clear();
    let mut replay = Simulation::from_snapshot(start).unwrap();
    for e in live.applied_events() {
        replay.schedule(*e).unwrap();
    }
    replay.run_until(live.time() - 0.5 * Params::default().numerics.sample_period, |_| {}).unwrap();
    assert_eq!(replay.state().plant, live.state().plant);
    assert_eq!(replay.telemetry(), live.telemetry());
}

/// A governed flight by hand replays bit for bit from its applied events, although the
/// replay has every input scheduled from the start: the governor's look-ahead flies the
/// command as it stands, not the inputs to come. The operator steps ẏ on the loaded arm
/// (Fig. 23's case), eases off a few samples later, and steps x after a while.
#[test]
fn a_governed_flight_replays_bit_for_bit() {
    use rms_core::{CommandMode, OperatorCommand, Profile};
    let mut sc = scenario("fig23");
    sc.command.level = 0.0;
    sc.governor = rms_core::Governor::On;
    for first in [0.0175, 0.035, 0.0525] {
        for eased in [0.0, 0.005, 0.01, 0.02] {
            let mut live = Simulation::new(Params::default(), &sc).unwrap();
            let start = live.snapshot();
            let mut scales = Vec::new();
            for (rates, seconds) in [
                ([0.0, 0.0, 0.03], first),
                ([0.0, 0.0, eased], 2.0),
                ([0.0, 0.03, 0.0], 1.0),
                ([0.0; 3], 0.5),
            ] {
                let command = OperatorCommand { mode: CommandMode::Cartesian, rates, profile: Profile::Step };
                live.set_operator_command(command).unwrap();
                live.run_for(seconds, |s| scales.push(s.governor_scale)).unwrap();
            }
            assert!(scales.iter().any(|s| *s < 1.0), "the governor held a command back");
            let mut start = start.clone();
            start.state.pending.clear();
            let mut replay = Simulation::from_snapshot(start).unwrap();
            for e in live.applied_events() {
                replay.schedule(*e).unwrap();
            }
            replay.run_until(live.time() - 0.5 * Params::default().numerics.sample_period, |_| {}).unwrap();
            let (a, b) = (replay.state(), live.state());
            let what = format!("first {first} s, eased to {eased} m/s");
            assert_eq!(
                (a.plant, a.loop_state, a.governor, a.q_des),
                (b.plant, b.loop_state, b.governor, b.q_des),
                "{what}"
            );
            assert_eq!(replay.telemetry(), live.telemetry(), "{what}");
        }
    }
}

/// Runs `name` under `scheme` whole, and saved at 12.3 s (through JSON) and restored:
/// asserts that the restored run continues bit for bit; returns the saved text.
fn saved_and_restored(scheme: rms_core::Scheme, name: &str) -> String {
    let mut params = Params::default();
    params.numerics.scheme = scheme;
    let sc = scenario(name);
    let (a, uninterrupted) = run_to_end(Simulation::new(params.clone(), &sc).unwrap(), sc.duration);
    let mut first = Simulation::new(params, &sc).unwrap();
    first.run_until(12.3, |_| {}).unwrap();
    let text = serde_json::to_string(&first.snapshot()).unwrap();
    let restored = Simulation::from_snapshot(serde_json::from_str(&text).unwrap()).unwrap();
    let (b, resumed) = run_to_end(restored, sc.duration);
    assert_eq!(resumed.state(), uninterrupted.state(), "{name}");
    assert_eq!(&a[a.len() - b.len()..], &b[..], "{name}: telemetry after the restore differs");
    text
}

/// Under the adaptive scheme the step carried from one sample to the next is part of the
/// state: a run saved mid-way (through JSON) continues bit for bit, the step is in the
/// saved text, and a snapshot without it (a run saved under the fixed scheme, restored
/// under the adaptive one) starts from a whole-sample step.
#[test]
fn an_adaptive_run_saved_and_restored_continues_bit_for_bit() {
    for name in ["fig14", "fig23"] {
        let text = saved_and_restored(rms_core::Scheme::Adaptive, name);
        let saved: rms_core::Snapshot = serde_json::from_str(&text).unwrap();
        assert!(saved.state.plant_step > 0.0 && saved.state.plant_step <= 0.00875, "{name}");
        assert!(text.contains("\"plant_step\""), "{name}");
        // The fixed scheme's runs carry no step: their snapshots are what they were.
        let mut fixed = Simulation::new(Params::default(), &scenario(name)).unwrap();
        fixed.run_until(1.0, |_| {}).unwrap();
        assert_eq!(fixed.state().plant_step, 0.0);
        assert!(!serde_json::to_string(&fixed.snapshot()).unwrap().contains("plant_step"));
    }
}

/// Under the exponential scheme the step functions are a cache of a pure function of the
/// parameters: a run saved mid-way and restored, with the cache empty, continues bit for
/// bit (a torque-saturated run and an unloaded one, in joined steps).
#[test]
fn an_exponential_run_saved_and_restored_continues_bit_for_bit() {
    for name in ["fig23", "fig38"] {
        let text = saved_and_restored(rms_core::Scheme::Exponential, name);
        assert!(!text.contains("plant_step"), "{name}: the exponential scheme carries no step");
    }
}

/// A saved run names its scheme. One saved before the scheme was always named (a run under
/// the fixed scheme, which was left out then) restores under the fixed scheme, as it was
/// made, by serde and by the fronts' reader alike; a parameter file that leaves the scheme
/// out gets the default, exponential. A bad field of a saved set is named by its path.
#[test]
fn a_saved_run_without_its_scheme_restores_under_the_fixed_scheme() {
    use rms_core::{Scheme, Snapshot};
    let sim = Simulation::new(Params::default(), &common::scenario("fig13")).unwrap();
    let mut value = serde_json::to_value(sim.snapshot()).unwrap();
    assert_eq!(value["params"]["numerics"]["scheme"], "exponential", "written");
    value["params"]["numerics"].as_object_mut().unwrap().remove("scheme");
    let old: Snapshot = serde_json::from_value(value.clone()).unwrap();
    assert_eq!(old.params.numerics.scheme, Scheme::Fixed);
    let read: Snapshot = rms_core::json::from_str(&value.to_string()).unwrap();
    assert_eq!(read.params.numerics.scheme, Scheme::Fixed);
    assert_eq!(Simulation::from_snapshot(read).unwrap().params().numerics.scheme, Scheme::Fixed);
    value["params"].as_object_mut().unwrap().remove("numerics");
    let grouped: Snapshot = serde_json::from_value(value.clone()).unwrap();
    assert_eq!(grouped.params.numerics.scheme, Scheme::Fixed, "no numerics group at all");
    for file in ["{}", r#"{"numerics": {"substeps": 8}}"#] {
        assert_eq!(Params::from_json(file).unwrap().numerics.scheme, Scheme::Exponential, "{file}");
    }
    value["params"]["servo"]["jm"] = "heavy".into();
    let e = rms_core::json::from_str::<Snapshot>(&value.to_string()).unwrap_err().to_string();
    assert!(e.contains("servo.jm"), "{e}");
}
