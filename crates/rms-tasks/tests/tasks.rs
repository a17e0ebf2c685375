//! The training tasks of `assets/tasks/`: each validates, and the reference pilot flies
//! each to a pass; a flight is scored the same from its recorded events as live; bad task
//! files are refused with the field's path.

#![cfg(not(target_arch = "wasm32"))]

use rms_core::Params;
use rms_tasks::{Goal, State, Task, TaskError, Tracer, pilot, score_flight, trace_flight};

const NAMES: [&str; 7] = ["joints", "berth", "waypoints", "keep_out", "fast", "drive_lost", "joint_lock"];

fn task(name: &str) -> Task {
    let path = format!("{}/../../assets/tasks/{name}.json", env!("CARGO_MANIFEST_DIR"));
    Task::from_json(&std::fs::read_to_string(&path).unwrap()).unwrap_or_else(|e| panic!("{path}: {e}"))
}

#[test]
fn the_reference_pilot_passes_every_task_and_the_recorded_flight_scores_the_same() {
    let params = Params::default();
    for name in NAMES {
        let t = task(name);
        let (events, sheet) = pilot(&t, &params).unwrap();
        println!(
            "{name}: {} in {:.1} s, score {:.1} {}, path {:.2} m of {:.2} m, {} inputs, peak uncommanded {:.4} m",
            sheet.state.name(),
            sheet.elapsed_s,
            sheet.score,
            sheet.grade,
            sheet.path_m,
            sheet.straight_m,
            sheet.inputs,
            sheet.peak_uncommanded_m
        );
        assert_eq!(sheet.state, State::Passed, "{name}: {sheet:?}");
        assert!(sheet.score > 0.0 && sheet.grade != "F", "{name}: {sheet:?}");
        let again = score_flight(&t, &params, t.start(&params).unwrap(), &events).unwrap();
        assert_eq!(again, sheet, "{name}: scored from its events as it was flown");
        // The debrief's deductions are what the score is made of, to the bit.
        let lost: f64 = rms_tasks::deductions(&t, &sheet).iter().map(|d| d.points).sum();
        assert_eq!((100.0 - lost).clamp(0.0, 100.0).to_bits(), sheet.score.to_bits(), "{name}");
        // The reference flight is at itself in every category.
        for m in rms_tasks::categories(&sheet, &sheet) {
            assert_eq!(m.mark, rms_tasks::Mark::Check, "{name}: {m:?}");
        }
    }
}

/// The page flies flights again a slice per frame: any slicing gives the whole flight's
/// sheet, track and events, to the bit (a fault and its trigger included).
#[test]
fn a_flight_flown_again_in_slices_is_the_flight_flown_at_once() {
    let params = Params::default();
    for name in ["fast", "joint_lock"] {
        let t = task(name);
        let (events, _) = pilot(&t, &params).unwrap();
        let whole = trace_flight(&t, &params, t.start(&params).unwrap(), &events, true).unwrap();
        for slice in [1, 37, 1000] {
            let mut tracer = Tracer::new(&t, &params, t.start(&params).unwrap(), &events, true).unwrap();
            let mut calls = 0;
            let sliced = loop {
                calls += 1;
                if let Some(traced) = tracer.advance(slice) {
                    break traced.unwrap();
                }
            };
            assert_eq!(sliced, whole, "{name} in slices of {slice}");
            assert!(calls as f64 >= whole.sheet.elapsed_s / params.numerics.sample_period / slice as f64);
            assert_eq!(tracer.advance(slice), Some(Ok(whole.clone())), "and every call after");
        }
    }
}

#[test]
fn keep_out_flown_straight_fails_and_a_timed_out_flight_says_so() {
    let params = Params::default();
    let t = task("keep_out");
    let Goal::Pose { target, .. } = t.goal else { panic!() };
    // Straight at the target, both axes at once.
    let sim = t.start(&params).unwrap();
    let s = *sim.telemetry();
    let limits = params.rate_limits_for(true);
    let (dx, dy) = (target[1] - s.pose[1], target[2] - s.pose[2]);
    let k = limits.x_dot * 0.9 / dx.abs().max(dy.abs());
    let go = rms_core::OperatorCommand {
        mode: rms_core::CommandMode::Cartesian,
        rates: [0.0, k * dx, k * dy],
        profile: rms_core::Profile::Step,
    };
    let events = [rms_core::Event { at: 0.0, action: rms_core::Action::Operator { command: go } }];
    let sheet = score_flight(&t, &params, sim, &events).unwrap();
    assert!(
        matches!(&sheet.state, State::Failed { reason } if reason.contains("keep-out zone 1")),
        "{sheet:?}"
    );
    assert_eq!(sheet.grade, "F");
    // Nothing flown: the time runs out.
    let idle = score_flight(&t, &params, t.start(&params).unwrap(), &[]).unwrap();
    assert_eq!(idle.state, State::TimedOut);
    assert!((idle.elapsed_s - t.time_limit()).abs() < 0.01);
}

#[test]
fn the_drive_lost_task_loses_the_drive_at_its_time() {
    let params = Params::default();
    let t = task("drive_lost");
    let (_, sheet) = pilot(&t, &params).unwrap();
    assert_eq!(sheet.faults.len(), 1);
    assert!((sheet.faults[0].0 - 4.0).abs() < 0.01, "{:?}", sheet.faults);
}

#[test]
fn the_joint_lock_task_locks_the_elbow_half_way_up_and_it_stays_locked() {
    let params = Params::default();
    let t = task("joint_lock");
    let (events, sheet) = pilot(&t, &params).unwrap();
    assert_eq!(sheet.faults.len(), 1, "{:?}", sheet.faults);
    assert_eq!(sheet.faults[0].1, rms_core::Fault::JointLocked { joint: 1 });
    // The flight again, sample by sample: the lock comes when the end effector first
    // passes half way up (y 1.95 m of 0.39 to 3.5 m), and the elbow stays there within the
    // gear's swing.
    let mut sim = t.start(&params).unwrap();
    for e in &events {
        sim.schedule(*e).unwrap();
    }
    let mut monitor = rms_tasks::Monitor::new(&t, &params);
    let mut locked_at: Option<(f64, f64)> = None;
    while monitor.sheet().state == State::Flying {
        let s = *sim.step_sample().unwrap();
        monitor.observe(&s, sim.applied_events());
        match locked_at {
            Some((q, _)) => assert!((s.ql[1] - q).abs() < 0.01, "the elbow holds: {} against {q}", s.ql[1]),
            None => assert!(sim.faults().active.is_empty()),
        }
        for f in monitor.take_due() {
            assert!(locked_at.is_none(), "once");
            sim.inject(f).unwrap();
            locked_at = Some((s.ql[1], s.pose[2]));
        }
    }
    assert_eq!(monitor.sheet(), &sheet);
    let (q, y) = locked_at.expect("the elbow locked");
    assert!((1.95..1.96).contains(&y), "locked at y = {y} m, elbow {q} rad");
    assert!(q > 1.35 && q < 1.6, "half way round too: {q} rad of 1.300 to 1.676");
}

#[test]
fn bad_task_files_are_refused_with_the_field() {
    let good =
        std::fs::read_to_string(format!("{}/../../assets/tasks/berth.json", env!("CARGO_MANIFEST_DIR")))
            .unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&good).unwrap();
    v["goal"]["tolerance"][1] = (-1.0).into();
    let e = Task::from_json(&v.to_string()).unwrap_err();
    assert!(matches!(&e, TaskError::Range(r) if r.field == "goal.tolerance[1]"), "{e:?}");
    assert!(e.to_string().contains("goal.tolerance[1]"), "{e}");
    let mut v: serde_json::Value = serde_json::from_str(&good).unwrap();
    v["setup"]["command"]["level"] = 0.01.into();
    let e = Task::from_json(&v.to_string()).unwrap_err();
    assert_eq!(e, TaskError::Commanded);
    assert!(e.to_string().contains("the trainee flies"));
    let mut v: serde_json::Value = serde_json::from_str(&good).unwrap();
    v["scoring"]["weights"]["time"] = "1".into();
    let e = Task::from_json(&v.to_string()).unwrap_err().to_string();
    assert!(e.contains("scoring.weights.time"), "{e}");
    // A scheduled fault has a time or a condition, not both, and a condition's numbers
    // are checked.
    let mut v: serde_json::Value = serde_json::from_str(&good).unwrap();
    v["faults"] = serde_json::json!([{
        "at": 1.0,
        "when": {"kind": "joint_above", "joint": 1, "angle": 1.0},
        "fault": {"kind": "joint_locked", "joint": 1}
    }]);
    let e = Task::from_json(&v.to_string()).unwrap_err();
    assert_eq!(e, TaskError::Fault { index: 0, error: rms_core::Invalid::AtAndWhen });
    let e = e.to_string();
    assert!(e.contains("faults[0]") && e.contains("not both"), "{e}");
    v["faults"][0].as_object_mut().unwrap().remove("at");
    v["faults"][0]["when"]["joint"] = 3.into();
    let e = Task::from_json(&v.to_string()).unwrap_err().to_string();
    assert!(e.contains("faults[0]") && e.contains("`joint` = 3"), "{e}");
}
