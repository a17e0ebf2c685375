//! The protocol: every message round-trips through serde_json; malformed messages get an
//! error reply and the runner keeps going; pacing, batching, replay and export behave.

use rms_core::{CommandMode, ControlSettings, GainSet, OperatorCommand, Params, Profile};
use rms_protocol::{Command, Replay, Reply, Runner, Speed, parse_command, parse_reply, scenario, to_json};

fn runner() -> Runner {
    Runner::new(Params::default(), scenario("fig13").unwrap()).unwrap()
}

fn push() -> OperatorCommand {
    OperatorCommand {
        mode: CommandMode::Cartesian,
        rates: [0.0, 0.02, 0.0],
        profile: Profile::Ramp { time: 1.0 },
    }
}

/// Runs `runner` for `seconds` of wall time in ticks of 1/60 s with a fake clock.
fn run_wall(r: &mut Runner, from: f64, seconds: f64) -> Vec<Reply> {
    let mut out = Vec::new();
    let mut t = from;
    while t < from + seconds {
        out.push(r.tick(t, 1.0, &|| 0.0));
        t += 1.0 / 60.0;
    }
    out
}

#[test]
fn every_command_round_trips() {
    let commands = vec![
        Command::Operator { command: push() },
        Command::Settings {
            settings: ControlSettings { gains: GainSet::Gain1.gains(), ..ControlSettings::default() },
        },
        Command::Scenario { scenario: Box::new(scenario("fig23").unwrap()) },
        Command::Params { params: Box::default() },
        Command::Run,
        Command::Pause,
        Command::Step { samples: 3 },
        Command::Reset,
        Command::Speed { speed: Speed::Times { multiple: 0.25 } },
        Command::Speed { speed: Speed::AsFastAsPossible },
        Command::ExportCsv,
        Command::ExportReplay,
        Command::Recording,
        Command::Replay { replay: Box::new(runner().replay()) },
        Command::Checkpoint,
        Command::Compare { with: None },
        Command::Compare {
            with: Some(rms_protocol::ControllerChoice {
                controller: rms_core::ControllerKind::Modified,
                gains: GainSet::Gain3.gains(),
            }),
        },
        Command::Restore {
            checkpoint: Box::new(runner().checkpoint()),
            log: vec![rms_protocol::Logged { sample: 4, command: Command::Run }],
            until: Some(9),
        },
    ];
    for c in commands {
        let text = to_json(&c);
        assert_eq!(parse_command(&text).unwrap(), c, "{text}");
    }
}

#[test]
fn every_reply_round_trips() {
    let mut r = runner();
    r.handle(Command::Step { samples: 5 });
    let batch = r.batch();
    let replies = vec![
        batch,
        Reply::Csv { text: "t\n0\n".into() },
        Reply::Replay { text: "{}".into() },
        Reply::Error { message: "no".into() },
        Reply::Recording { replay: Box::new(r.replay()) },
        Reply::Checkpoint { checkpoint: Box::new(r.checkpoint()) },
        Reply::Applied { sample: 5, accepted: true },
    ];
    for reply in replies {
        let text = to_json(&reply);
        assert_eq!(parse_reply(&text).unwrap(), reply);
    }
}

#[test]
fn stopped_status_round_trips_with_non_finite_values() {
    let mut sc = scenario("fig13").unwrap();
    sc.gains =
        rms_core::scenario::GainChoice::Custom(rms_core::Gains { kv_motor: 1e4, ..Default::default() });
    sc.torque_limit = false;
    let mut r = Runner::new(Params::default(), sc).unwrap();
    r.handle(Command::Run);
    let mut t = 0.0;
    while r.running() {
        r.tick(t, 1.0, &|| 0.0);
        t += 0.5;
    }
    let reply = r.batch();
    let Reply::Batch { status, .. } = &reply else { panic!() };
    assert!(status.stopped.is_some(), "the run must stop with its reason");
    assert_eq!(parse_reply(&to_json(&reply)).unwrap(), reply);
}

#[test]
fn malformed_commands_get_an_error_and_change_nothing() {
    let mut r = runner();
    r.handle(Command::Step { samples: 10 });
    let before = r.simulation().snapshot();
    for text in [
        "",
        "{",
        "null",
        r#"{"type":"warp"}"#,
        r#"{"type":"speed","speed":{"kind":"times","multiple":-1}}"#,
        r#"{"type":"settings","settings":{"gains":{"kp_link":1e99,"kv_link":1,"kp_motor":1,"kv_motor":1}}}"#,
        r#"{"type":"operator","command":{"rates":[1,2]}}"#,
        r#"{"type":"replay","replay":{"format":"other"}}"#,
    ] {
        let replies = r.handle_text(text);
        assert!(matches!(replies.as_slice(), [Reply::Error { .. }]), "{text}: {replies:?}");
    }
    assert_eq!(r.simulation().snapshot(), before);
    // And it keeps running.
    r.handle(Command::Step { samples: 1 });
    assert_eq!(r.simulation().state().sample, before.state.sample + 1);
}

#[test]
fn paced_run_follows_the_wall_clock_at_each_speed() {
    for multiple in [0.25, 1.0, 5.0] {
        let mut r = runner();
        r.handle(Command::Speed { speed: Speed::Times { multiple } });
        r.handle(Command::Run);
        run_wall(&mut r, 100.0, 2.0);
        let t = r.simulation().time();
        assert!((t - 2.0 * multiple).abs() < 0.05 * multiple + 0.02, "{multiple}×: {t} s simulated");
        let Reply::Batch { status, .. } = r.batch() else { panic!() };
        assert!(
            (status.achieved - multiple).abs() < 0.1 * multiple,
            "{multiple}×: achieved {}",
            status.achieved
        );
    }
}

#[test]
fn batches_are_decimated_and_end_with_the_latest_sample() {
    let mut r = runner();
    r.handle(Command::Speed { speed: Speed::Times { multiple: 10.0 } });
    r.handle(Command::Run);
    r.tick(0.0, 1.0, &|| 0.0);
    let Reply::Batch { samples, status, .. } = r.tick(0.2, 1.0, &|| 0.0) else { panic!() };
    assert!(samples.len() <= rms_protocol::MAX_BATCH);
    assert_eq!(samples.last().unwrap().t, status.t - Params::default().numerics.sample_period);
    assert!(samples.windows(2).all(|w| w[0].t < w[1].t));
}

#[test]
fn pause_step_and_reset() {
    let mut r = runner();
    r.handle(Command::Run);
    run_wall(&mut r, 0.0, 0.5);
    r.handle(Command::Pause);
    let t = r.simulation().time();
    run_wall(&mut r, 0.5, 0.5);
    assert_eq!(r.simulation().time(), t, "paused");
    r.handle(Command::Step { samples: 4 });
    assert_eq!(r.simulation().state().sample, (t / 0.00875).round() as u64 + 4);
    r.handle(Command::Reset);
    assert_eq!(r.simulation().time(), 0.0);
}

#[test]
fn replay_and_csv_reproduce_the_live_run() {
    let mut live = runner();
    live.handle(Command::Speed { speed: Speed::AsFastAsPossible });
    live.handle(Command::Run);
    // A fake clock that advances a millisecond per reading: the tick's budget ends it.
    let clock = std::cell::Cell::new(0.0);
    live.tick(0.0, 0.05, &|| {
        clock.set(clock.get() + 1e-3);
        clock.get()
    });
    assert!(
        live.simulation().state().sample >= 32 * 50,
        "as fast as possible steps until the budget is spent"
    );
    live.handle(Command::Pause);
    live.handle(Command::Step { samples: 100 });
    live.handle(Command::Operator { command: push() });
    live.handle(Command::Settings {
        settings: ControlSettings { payload: false, ..*live.simulation().settings() },
    });
    live.handle(Command::Step { samples: 300 });
    let replies = live.handle(Command::ExportReplay);
    let [Reply::Replay { text }] = replies.as_slice() else { panic!() };
    let replay: Replay = serde_json::from_str(text).unwrap();
    let mut again = runner();
    assert!(again.handle(Command::Replay { replay: Box::new(replay) }).is_empty());
    let n = live.simulation().state().sample - again.simulation().state().sample;
    again.handle(Command::Step { samples: n as u32 });
    assert_eq!(again.simulation().state().plant, live.simulation().state().plant);
    let replies = live.handle(Command::ExportCsv);
    let [Reply::Csv { text }] = replies.as_slice() else { panic!() };
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len() as u64, live.simulation().state().sample + 1);
    assert_eq!(lines.last().unwrap(), &rms_core::csv::row(live.simulation().telemetry()));
}

#[test]
fn status_shows_the_limits_that_follow_the_payload() {
    let mut r = runner();
    let Reply::Batch { status, .. } = r.batch() else { panic!() };
    assert_eq!(status.limits, Params::default().rate_limits.loaded);
    r.handle(Command::Settings {
        settings: ControlSettings { payload: false, ..*r.simulation().settings() },
    });
    r.handle(Command::Step { samples: 1 });
    let Reply::Batch { status, .. } = r.batch() else { panic!() };
    assert_eq!(status.limits, Params::default().rate_limits.unloaded);
}

#[test]
fn decimation_keeps_the_last_and_spreads_the_rest() {
    let samples: Vec<rms_core::Telemetry> =
        (0..100).map(|k| rms_core::Telemetry { t: k as f64, ..Default::default() }).collect();
    for max in [1, 2, 7, 48] {
        let kept = rms_protocol::decimate(&samples, max);
        assert_eq!(kept.len(), max);
        assert_eq!(kept.last().unwrap().t, 99.0);
        assert!(kept.windows(2).all(|w| w[0].t < w[1].t));
    }
    assert_eq!(rms_protocol::decimate(&samples, 200).len(), 100);
}

#[test]
fn partial_settings_and_oversized_steps_are_rejected() {
    let mut r = runner();
    r.handle(Command::Step { samples: 3 });
    let before = r.simulation().snapshot();
    for text in [
        r#"{"type":"settings","settings":{"payload":false}}"#,
        r#"{"type":"step","samples":0}"#,
        r#"{"type":"step","samples":1000000}"#,
        r#"{"type":"params","params":{"numerics":{"sample_period":1e-300}}}"#,
        r#"{"type":"params","params":{"servo":{"n":"1841"}}}"#,
    ] {
        let replies = r.handle_text(text);
        let [Reply::Error { message }] = replies.as_slice() else { panic!("{text}: {replies:?}") };
        assert!(
            ["missing field", "out of range", "servo.n"].iter().any(|n| message.contains(n)),
            "{text}: {message}"
        );
    }
    assert_eq!(r.simulation().snapshot(), before);
}

#[test]
fn a_batch_holds_few_samples_however_many_were_stepped() {
    let mut r = runner();
    r.handle(Command::Step { samples: rms_protocol::MAX_STEP });
    let Reply::Batch { samples, status, .. } = r.batch() else { panic!() };
    assert!(samples.len() <= rms_protocol::MAX_BATCH);
    let period = Params::default().numerics.sample_period;
    assert!((samples.last().unwrap().t - (status.t - period)).abs() < 1e-9);
    // Evenly spread: every gap the same but the last (to the latest sample), which is no
    // longer than the others; and most of the batch used.
    let gaps: Vec<u64> = samples.windows(2).map(|w| ((w[1].t - w[0].t) / period).round() as u64).collect();
    let (last, grid) = gaps.split_last().unwrap();
    assert!(grid.iter().all(|g| *g == grid[0]) && *last > 0 && *last <= grid[0], "{gaps:?}");
    assert!(samples.len() > rms_protocol::MAX_BATCH / 2, "{} samples", samples.len());
}

fn recorded() -> Replay {
    let mut live = runner();
    live.handle(Command::Step { samples: 50 });
    live.handle(Command::Operator { command: push() });
    live.handle(Command::Step { samples: 50 });
    let replies = live.handle(Command::ExportReplay);
    let [Reply::Replay { text }] = replies.as_slice() else { panic!() };
    serde_json::from_str(text).unwrap()
}

#[test]
fn new_parameters_restart_a_replay_not_the_scenario_before_it() {
    let replay = recorded();
    let mut r = Runner::new(Params::default(), scenario("fig11").unwrap()).unwrap();
    assert!(r.handle(Command::Replay { replay: Box::new(replay.clone()) }).is_empty());
    let mut params = Params::default();
    params.servo.t_of = 40.0;
    assert!(r.handle(Command::Params { params: Box::new(params.clone()) }).is_empty());
    let Reply::Batch { status, .. } = r.batch() else { panic!() };
    assert_eq!(status.scenario, "fig13");
    // The replay's start (fig13's initial state, not fig11's) under the new parameters,
    // with the replay's events still to come.
    assert_eq!(r.simulation().state().plant, replay.start.state.plant);
    assert_eq!(r.simulation().params(), &params);
    assert_eq!(r.simulation().state().pending.len(), replay.events.len());
    // A gear ratio that changes what the start state means is refused.
    params.servo.n = 1000.0;
    let replies = r.handle(Command::Params { params: Box::new(params) });
    assert!(
        matches!(replies.as_slice(), [Reply::Error { message }] if message.contains("servo.n")),
        "{replies:?}"
    );
}

#[test]
fn a_replay_gets_the_checks_a_scenario_gets() {
    let good = recorded();
    let mut bad_event = good.clone();
    bad_event.start.state.pending.push(rms_core::Event {
        at: 1.0,
        action: rms_core::Action::Operator { command: OperatorCommand { rates: [1e9, 0.0, 0.0], ..push() } },
    });
    let mut bad_state = good.clone();
    bad_state.start.state.plant.qmd[1] = 1e7;
    let mut bad_end = good.clone();
    bad_end.end = -1.0;
    let mut r = runner();
    let before = r.simulation().snapshot();
    for (replay, needle) in [(bad_event, "rates[0]"), (bad_state, "motor rate"), (bad_end, "end")] {
        let replies = r.handle(Command::Replay { replay: Box::new(replay) });
        let [Reply::Error { message }] = replies.as_slice() else { panic!("{replies:?}") };
        assert!(message.contains(needle), "{needle}: {message}");
    }
    assert_eq!(r.simulation().snapshot(), before);
}

#[test]
fn sweep_cells_are_the_grid_runs_and_bad_asks_are_refused() {
    use rms_core::sweep::{GainAxis, Grid};
    let grid = Grid::new(
        scenario("fig13").unwrap(),
        Params::default(),
        GainAxis::new("kp_link", 0.1, 50.0, 4, true).unwrap(),
        GainAxis::new("kv_motor", 0.1, 200.0, 3, true).unwrap(),
    )
    .unwrap();
    let mut r = runner();
    let before = r.simulation().snapshot();
    let text = to_json(&Command::Sweep { grid: Box::new(grid.clone()), cells: vec![11, 0] });
    let replies = r.serve_text(&text);
    let [Reply::Cells { cells }, Reply::Applied { accepted: true, .. }] = replies.as_slice() else {
        panic!("{replies:?}")
    };
    assert_eq!(cells.iter().map(|(k, _)| *k).collect::<Vec<_>>(), [11, 0]);
    assert_eq!(cells[0].1, grid.run(11).unwrap());
    assert_eq!(cells[1].1.x, 0.1);
    // Through JSON and back, a stopped cell included (the largest gains diverge).
    assert!(cells[0].1.stopped.is_some(), "kp_link 50, kv_motor 200 diverge: {:?}", cells[0].1.measures);
    assert_eq!(&parse_reply(&to_json(&replies[0])).unwrap(), &replies[0]);
    assert_eq!(r.simulation().snapshot(), before, "a sweep leaves the run alone");
    for (cells, needle) in [(vec![12], "cell 12 is not in the 12-cell grid"), (vec![0; 65], "at most 64")] {
        let replies = r.handle(Command::Sweep { grid: Box::new(grid.clone()), cells });
        let [Reply::Error { message }] = replies.as_slice() else { panic!("{replies:?}") };
        assert!(message.contains(needle), "{message}");
    }
    let mut rms = grid.clone();
    rms.scenario = scenario("fig11").unwrap();
    let replies = r.handle(Command::Sweep { grid: Box::new(rms), cells: vec![0] });
    assert!(
        matches!(replies.as_slice(), [Reply::Error { message }] if message.contains("controller")),
        "{replies:?}"
    );
}

#[test]
fn a_compared_run_steps_a_twin_with_the_other_controller_on_the_same_input() {
    use rms_protocol::ControllerChoice;
    let with = ControllerChoice { controller: rms_core::ControllerKind::Rms, gains: GainSet::Gain2.gains() };
    let mut r = runner();
    r.handle(Command::Step { samples: 50 });
    assert!(r.handle(Command::Compare { with: Some(with) }).is_empty());
    assert_eq!(r.simulation().state().sample, 0, "both restart from the run's start");
    r.handle(Command::Step { samples: 300 });
    r.handle(Command::Operator { command: push() });
    r.handle(Command::Step { samples: 400 });
    let Reply::Batch { samples, twin, status } = r.batch() else { panic!() };
    assert_eq!(samples.len(), twin.len());
    assert!(samples.iter().zip(&twin).all(|(a, b)| a.t == b.t), "the batches line up");
    let st = status.twin.expect("the twin's status");
    assert_eq!(st.settings.controller, rms_core::ControllerKind::Rms);
    assert_eq!(st.settings.payload, status.settings.payload);
    // The twin is the run of the scenario with the RMS controller and the same input.
    let mut sc = scenario("fig13").unwrap();
    sc.controller = rms_core::ControllerKind::Rms;
    let mut alone = rms_core::Simulation::new(Params::default(), &sc).unwrap();
    for _ in 0..300 {
        alone.step_sample().unwrap();
    }
    alone.set_operator_command(push()).unwrap();
    for _ in 0..400 {
        alone.step_sample().unwrap();
    }
    assert_eq!(twin.last().unwrap(), alone.telemetry());
    assert_ne!(samples.last().unwrap().ql, twin.last().unwrap().ql, "two controllers, two runs");
    // A checkpoint carries the twin; the restored run goes on with both.
    let checkpoint = r.checkpoint();
    let mut restored = runner();
    restored.handle(Command::Restore { checkpoint: Box::new(checkpoint), log: vec![], until: None });
    for x in [&mut r, &mut restored] {
        x.handle(Command::Step { samples: 100 });
    }
    let (Reply::Batch { twin: a, .. }, Reply::Batch { twin: b, .. }) = (r.batch(), restored.batch()) else {
        panic!()
    };
    assert_eq!(a.last(), b.last());
    // Bad gains are refused; `None` ends the comparison.
    let bad = ControllerChoice { gains: rms_core::Gains { kp_link: -1.0, ..GainSet::Gain2.gains() }, ..with };
    assert!(matches!(r.handle(Command::Compare { with: Some(bad) }).as_slice(), [Reply::Error { .. }]));
    r.handle(Command::Compare { with: None });
    let Reply::Batch { twin, status, .. } = r.batch() else { panic!() };
    assert!(twin.is_empty() && status.twin.is_none());
}

#[test]
fn a_fault_is_in_the_status_the_recording_and_its_replay() {
    let mut r = runner();
    r.handle(Command::Step { samples: 200 });
    assert!(
        r.handle(Command::Fault { fault: Some(rms_core::Fault::DriveLost { joint: 0 }), at: None })
            .is_empty()
    );
    r.handle(Command::Step { samples: 300 });
    assert_eq!(r.status().faults, [rms_core::Fault::DriveLost { joint: 0 }]);
    assert!(r.simulation().telemetry().tau[0] == 0.0);
    r.handle(Command::Fault { fault: None, at: None });
    r.handle(Command::Step { samples: 100 });
    assert!(r.status().faults.is_empty());
    let replay = r.replay();
    assert_eq!(replay.format, "rms-replay-3");
    assert!(replay.events.iter().any(|e| matches!(e.action, rms_core::Action::Fault { .. })));
    let csv = r.csv().unwrap();
    let mut again = runner();
    again.handle(Command::Replay { replay: Box::new(replay.clone()) });
    again.handle(Command::Step { samples: 600 });
    assert_eq!(again.csv().unwrap(), csv, "the replay reproduces the faulted run");
    // A version-1 file (no fault events) still reads.
    let old = Replay { format: "rms-replay-1".into(), events: vec![], ..replay };
    assert!(old.validate().is_ok());
    let bad = r.handle(Command::Fault { fault: Some(rms_core::Fault::Latency { seconds: 99.0 }), at: None });
    assert!(matches!(bad.as_slice(), [Reply::Error { message }] if message.contains("seconds")), "{bad:?}");
}

#[test]
fn a_task_is_scored_on_every_sample_as_rmsim_task_scores_its_flight_and_pauses_at_its_end() {
    let text = include_str!("../../../assets/tasks/fast.json");
    let task = rms_tasks::Task::from_json(text).unwrap();
    let mut r = runner();
    assert!(r.handle(Command::Task { task: Box::new(task.clone()) }).is_empty());
    assert_eq!(r.status().scenario, "fast");
    // Its status reads back before any sample too (no non-finite number in the sheet).
    let batch = r.batch();
    assert_eq!(parse_reply(&to_json(&batch)).unwrap(), batch);
    let checkpoint = Reply::Checkpoint { checkpoint: Box::new(r.checkpoint()) };
    assert_eq!(parse_reply(&to_json(&checkpoint)).unwrap(), checkpoint);
    r.handle(Command::Run);
    let go =
        OperatorCommand { mode: CommandMode::Cartesian, rates: [0.0, -0.3, 0.0], profile: Profile::Step };
    r.handle(Command::Operator { command: go });
    let mut wall = 0.0;
    // Fly at 1× on the fake clock; stop the stick at 9 s of simulated time.
    while r.status().t < 9.0 {
        wall += 1.0 / 60.0;
        r.tick(wall, 1.0, &|| 0.0);
    }
    r.handle(Command::Operator { command: OperatorCommand { rates: [0.0; 3], ..go } });
    while r.running() {
        wall += 1.0 / 60.0;
        r.tick(wall, 1.0, &|| 0.0);
        assert!(wall < 100.0);
    }
    let sheet = r.status().task.expect("the task's sheet");
    assert_ne!(sheet.state, rms_tasks::State::Flying, "the run paused at the task's end");
    // The same flight scored headlessly gives the same sheet.
    let events: Vec<rms_core::Event> = r
        .replay()
        .events
        .into_iter()
        .filter(|e| matches!(e.action, rms_core::Action::Operator { .. }))
        .collect();
    let params = Params::default();
    let again = rms_tasks::score_flight(&task, &params, task.start(&params).unwrap(), &events).unwrap();
    assert_eq!(again, sheet);
    // A checkpoint carries the monitor.
    let mut restored = runner();
    restored.handle(Command::Restore { checkpoint: Box::new(r.checkpoint()), log: vec![], until: None });
    assert_eq!(restored.status().task, Some(sheet));
}

#[test]
fn every_bundled_task_reads_and_its_reference_flight_passes() {
    for (name, _, _) in rms_protocol::TASKS {
        let t = rms_protocol::task(name).unwrap_or_else(|| panic!("{name} reads"));
        assert_eq!(t.name, name);
        let sheet = rms_protocol::reference(name).unwrap().sheet;
        assert_eq!(sheet.state, rms_tasks::State::Passed, "{name}");
    }
}

/// A flight recorded before the scheme was written (its set names none: the fixed scheme)
/// is flown again under the fixed scheme, whatever the parameters it is flown with: its
/// track is the fixed scheme's to the bit, not the default's; one that names its scheme is
/// flown under that.
#[test]
fn a_recorded_flight_is_flown_again_under_the_scheme_it_was_made_with() {
    use rms_core::Scheme;
    let (name, _, text) = rms_protocol::TASKS[1];
    let task = rms_protocol::task(name).unwrap();
    let mut old: serde_json::Value = serde_json::from_str(text).unwrap();
    old["start"]["params"]["numerics"].as_object_mut().unwrap().remove("scheme");
    let old: Replay = rms_core::json::from_str(&old.to_string()).unwrap();
    assert_eq!(old.start.params.numerics.scheme, Scheme::Fixed);
    let current: Replay = rms_core::json::from_str(text).unwrap();
    assert_eq!(current.start.params.numerics.scheme, Scheme::Exponential);
    let fly = |flight: &Replay, scheme: Scheme| {
        let mut params = Params::default();
        params.numerics.scheme = scheme;
        rms_protocol::trace_replay(&task, &params, flight).unwrap()
    };
    let (old_default, old_fixed) = (fly(&old, Scheme::Exponential), fly(&old, Scheme::Fixed));
    assert_eq!(old_default.track, old_fixed.track, "{name}: flown under its own scheme");
    assert_eq!(old_default.sheet.state, rms_tasks::State::Passed);
    let current_default = fly(&current, Scheme::Exponential);
    assert_ne!(current_default.track, old_default.track, "{name}: the schemes' tracks differ");
    assert_eq!(fly(&current, Scheme::Fixed).track, current_default.track);
}

#[test]
fn an_armed_fault_comes_when_its_condition_is_first_met() {
    let mut r = runner();
    let when = rms_protocol::Trigger::JointAbove { joint: 2, angle: -0.62 };
    assert!(
        r.handle(Command::FaultWhen { when, fault: rms_core::Fault::TachFailed { joint: 0 } }).is_empty()
    );
    assert_eq!(r.status().armed.len(), 1);
    let mut crossed = None;
    for _ in 0..3000 {
        r.handle(Command::Step { samples: 1 });
        let s = *r.simulation().telemetry();
        if crossed.is_none() && s.ql[2] > -0.62 {
            crossed = Some(s.t);
        }
        if !r.status().faults.is_empty() {
            break;
        }
    }
    let t = r.status().t;
    let crossed = crossed.expect("joint 3 passed -0.62 rad");
    assert!(t - crossed < 0.02, "armed at the crossing ({crossed} s), in force by {t} s");
    assert_eq!(r.status().faults, [rms_core::Fault::TachFailed { joint: 0 }]);
    assert!(r.status().armed.is_empty(), "it fires once");
    let bad = r.handle(Command::FaultWhen {
        when: rms_protocol::Trigger::JointBelow { joint: 5, angle: 0.0 },
        fault: rms_core::Fault::TachFailed { joint: 0 },
    });
    assert!(matches!(bad.as_slice(), [Reply::Error { .. }]));
}

#[test]
fn a_checkpoints_task_monitor_must_be_its_origins_and_clearing_faults_clears_armed_and_scheduled_ones() {
    let task = rms_tasks::Task::from_json(include_str!("../../../assets/tasks/drive_lost.json")).unwrap();
    let mut r = runner();
    r.handle(Command::Task { task: Box::new(task) });
    r.handle(Command::Step { samples: 10 });
    let mut v = serde_json::to_value(Command::Restore {
        checkpoint: Box::new(r.checkpoint()),
        log: vec![],
        until: None,
    })
    .unwrap();
    *v.pointer_mut("/checkpoint/monitor/task/name").unwrap() = "other".into();
    let replies = runner().handle_text(&v.to_string());
    assert!(
        matches!(replies.as_slice(), [Reply::Error { message }] if message.contains("monitor")),
        "{replies:?}"
    );
    // The task schedules a lost drive at 4 s; an armed fault waits too. Clearing takes both.
    let when = rms_protocol::Trigger::JointAbove { joint: 0, angle: 5.0 };
    r.handle(Command::FaultWhen { when, fault: rms_core::Fault::TachFailed { joint: 1 } });
    r.handle(Command::Fault { fault: None, at: None });
    assert!(r.status().armed.is_empty());
    r.handle(Command::Step { samples: 600 });
    assert!(r.status().t > 4.5 && r.status().faults.is_empty(), "{:?}", r.status().faults);
}

/// Flies `task` in a runner with the operator's `push` at 0.5 s and `instructor` commands
/// at their samples, until the task ends (it must within `samples`); the live sheet and
/// the recording flown again must agree.
fn live_and_replayed(name: &str, instructor: &[(u64, Command)], samples: u64) {
    let task = rms_protocol::task(name).unwrap();
    let mut r = runner();
    r.handle(Command::Task { task: Box::new(task.clone()) });
    for k in 0..samples {
        if k == 57 {
            r.handle(Command::Operator { command: push() });
        }
        for (_, c) in instructor.iter().filter(|(at, _)| *at == k) {
            assert!(r.handle(c.clone()).iter().all(|r| !matches!(r, Reply::Error { .. })), "{c:?}");
        }
        r.handle(Command::Step { samples: 1 });
        if r.status().task.as_ref().is_some_and(|s| s.state != rms_tasks::State::Flying) {
            break;
        }
    }
    let live = r.status().task.unwrap();
    assert_ne!(live.state, rms_tasks::State::Flying, "{name}: ended");
    let Some(Reply::Recording { replay }) = r.handle(Command::Recording).pop() else { panic!("a recording") };
    let again = rms_protocol::trace_replay(&task, &Params::default(), &replay).unwrap();
    assert_eq!(again.sheet, live, "{name}: the recording flown again scores as the live run");
}

#[test]
fn a_recording_scores_as_the_live_run_whatever_the_instructor_did_with_the_tasks_faults() {
    // Faults cleared before the task's own (a lost drive at 4 s) comes: it never comes.
    live_and_replayed("drive_lost", &[(100, Command::Fault { fault: None, at: None })], 20_000);
    // The instructor locks the elbow early, as the task would later; then clears it, and
    // the task's own condition no longer locks it.
    let lock = rms_core::Fault::JointLocked { joint: 1 };
    live_and_replayed(
        "joint_lock",
        &[
            (100, Command::Fault { fault: Some(lock), at: None }),
            (300, Command::Fault { fault: None, at: None }),
        ],
        20_000,
    );
    // Untouched, the task's faults come as the task schedules them.
    live_and_replayed("drive_lost", &[], 20_000);
}

/// A recording made before fig13's step ended holds the step's end as the scenario's own
/// command still to come: replayed, and flown on by an operator, it is dropped as it is in
/// the live run; left alone, it ends the step at 10 s.
#[test]
fn a_replays_scenario_commands_give_way_to_the_operator_as_the_live_runs_do() {
    let mut r = runner();
    r.handle(Command::Step { samples: 300 });
    let replay: Replay = rms_core::json::from_str(&rms_protocol::to_json(&r.replay())).unwrap();
    assert_eq!(replay.format, "rms-replay-3");
    let tail = replay.events.last().unwrap();
    assert!(matches!(tail.action, rms_core::Action::Scenario { .. }) && tail.at == 10.0, "{tail:?}");
    let fly = |take_over: bool| {
        let mut r = runner();
        r.handle(Command::Replay { replay: Box::new(replay.clone()) });
        r.handle(Command::Step { samples: 600 });
        if take_over {
            assert!(r.handle(Command::Operator { command: push() }).is_empty());
        }
        r.handle(Command::Step { samples: 1200 });
        assert!(r.status().t > 10.0);
        r.status().command
    };
    assert_eq!(fly(true), push(), "the operator's command holds past 10 s");
    assert_eq!(fly(false).rates, [0.0; 3], "the step ends at 10 s");
}

#[test]
fn comparing_keeps_the_runs_edited_gains_and_the_recording_has_them() {
    use rms_protocol::ControllerChoice;
    let mut r = runner();
    let mut settings = *r.simulation().settings();
    settings.gains.kp_link = 8.0;
    assert!(r.handle(Command::Settings { settings }).is_empty());
    r.handle(Command::Step { samples: 50 });
    let with = ControllerChoice { controller: rms_core::ControllerKind::Rms, gains: GainSet::Gain2.gains() };
    assert!(r.handle(Command::Compare { with: Some(with) }).is_empty());
    assert_eq!(r.simulation().state().sample, 0, "restarted");
    r.handle(Command::Step { samples: 200 });
    let Reply::Batch { status, .. } = r.batch() else { panic!() };
    assert_eq!(status.settings.gains.kp_link, 8.0, "A keeps K_pℓ = 8, not the scenario's");
    // The change is logged at the start: the run's recording replays it.
    let recording = match r.handle(Command::Recording).as_slice() {
        [Reply::Recording { replay }] => replay.clone(),
        other => panic!("{other:?}"),
    };
    assert!(
        recording.events.iter().any(|e| e.at == 0.0
            && matches!(e.action, rms_core::Action::Settings { settings } if settings.gains.kp_link == 8.0)),
        "{:?}",
        recording.events
    );
    assert_eq!(status.twin.expect("B").settings.controller, rms_core::ControllerKind::Rms);
}

#[test]
fn a_tuning_streams_each_evaluation_before_its_result() {
    let spec = rms_core::tune::Spec {
        params: Params::default(),
        scenarios: vec![scenario("fig13").unwrap()],
        start: rms_core::GainSet::Gain2.gains(),
        max_limit_time: 0.5,
        iterations: 2,
        seed: 1,
    };
    let mut r = runner();
    let streamed = std::cell::RefCell::new(Vec::new());
    let text = to_json(&Command::Tune { spec: Box::new(spec.clone()) });
    let replies = r.serve_text_streaming(&text, &|reply| streamed.borrow_mut().push(reply));
    let [Reply::Tuned { tuned }, Reply::Applied { accepted: true, .. }] = replies.as_slice() else {
        panic!("{replies:?}")
    };
    assert_eq!(**tuned, rms_core::tune::tune(&spec).unwrap(), "the same bits as the core's tuner");
    let steps: Vec<_> = streamed
        .into_inner()
        .into_iter()
        .map(|reply| match reply {
            Reply::TuneStep { step } => step,
            other => panic!("only steps stream: {other:?}"),
        })
        .collect();
    assert!(steps.len() >= 5, "the initial simplex at least: {}", steps.len());
    assert_eq!(steps, tuned.path, "every evaluation, in order, before the result");
    let one = Reply::TuneStep { step: steps[0].clone() };
    assert_eq!(parse_reply(&to_json(&one)).unwrap(), one, "a step goes through JSON and back");
}
