//! Fuzzing on stable Rust: structure-aware mutations of the real input files (the report's
//! scenarios, parameter sets, every worker message), extreme numbers, type swaps, deleted
//! and unknown fields, and random bytes. Each case is bounded (a few hundred samples at
//! most); none may panic, hang or succeed with a non-finite output, and a rejected worker
//! message must change nothing.
//!
//! `FUZZ_CASES` sets the cases per target (default 200; CI runs the default). Every
//! crasher found is kept below as a regression test.

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use rms_core::{Params, Scenario, Simulation, Telemetry};
use rms_protocol::{Command, Reply, Runner, SCENARIOS, Speed, parse_reply, scenario, to_json};
use serde_json::Value;

/// Samples a fuzzed run is stepped at most.
const MAX_SAMPLES: u64 = 300;

fn cases() -> u32 {
    std::env::var("FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(200)
}

/// Numbers that break arithmetic: zeros, subnormals, the largest floats, huge integers.
const EXTREMES: [&str; 16] = [
    "0",
    "-0.0",
    "1e-300",
    "5e-324",
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "-1",
    "1e6",
    "1e-6",
    "3",
    "1e20",
    "18446744073709551615",
    "-9223372036854775808",
    "0.5",
    "-1e-7",
];

/// Values of other types.
const OTHERS: [&str; 9] = [
    "null",
    "true",
    "\"1.0\"",
    "\"gain9\"",
    "[]",
    "{}",
    "[1,2]",
    "{\"kind\":\"ramp\",\"time\":1e-300}",
    "\"\"",
];

/// One change to a JSON document; `at` picks the node (modulo the node count).
#[derive(Debug, Clone)]
enum Mutation {
    Extreme { at: u32, which: usize },
    Other { at: u32, which: usize },
    Delete { at: u32 },
    Unknown { at: u32 },
    Scale { at: u32, factor: f64 },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<u32>(), 0..EXTREMES.len()).prop_map(|(at, which)| Mutation::Extreme { at, which }),
        2 => (any::<u32>(), 0..OTHERS.len()).prop_map(|(at, which)| Mutation::Other { at, which }),
        1 => any::<u32>().prop_map(|at| Mutation::Delete { at }),
        1 => any::<u32>().prop_map(|at| Mutation::Unknown { at }),
        2 => (any::<u32>(), prop_oneof![Just(-1.0), Just(1e3), Just(1e-3), Just(1e9), Just(1e-9)])
            .prop_map(|(at, factor)| Mutation::Scale { at, factor }),
        // Inside the ranges, mostly: the accepted inputs that stress the arithmetic.
        6 => (any::<u32>(), prop_oneof![Just(0.1), Just(0.5), Just(0.9), Just(1.1), Just(2.0), Just(10.0), Just(50.0)])
            .prop_map(|(at, factor)| Mutation::Scale { at, factor }),
    ]
}

/// Random bytes: `(position, byte, 0 replace | 1 insert | 2 delete)`.
fn byte_edits() -> impl Strategy<Value = Vec<(u32, u8, u8)>> {
    prop_oneof![4 => Just(Vec::new()), 1 => prop::collection::vec((any::<u32>(), any::<u8>(), 0..3u8), 1..3)]
}

/// JSON pointers of every node below the root, depth first.
fn pointers(v: &Value, at: String, out: &mut Vec<String>) {
    match v {
        Value::Object(map) => {
            for (k, child) in map {
                let p = format!("{at}/{}", k.replace('~', "~0").replace('/', "~1"));
                out.push(p.clone());
                pointers(child, p, out);
            }
        }
        Value::Array(items) => {
            for (i, child) in items.iter().enumerate() {
                let p = format!("{at}/{i}");
                out.push(p.clone());
                pointers(child, p, out);
            }
        }
        _ => {}
    }
}

fn apply(doc: &mut Value, m: &Mutation) {
    let mut all = Vec::new();
    pointers(doc, String::new(), &mut all);
    let pick = |at: u32| all.get(at as usize % all.len().max(1)).cloned();
    let parse = |t: &str| serde_json::from_str::<Value>(t).unwrap_or(Value::Null);
    match *m {
        Mutation::Extreme { at, which } => {
            // Numbers only: the structure around them stays valid.
            let numbers: Vec<&String> =
                all.iter().filter(|p| doc.pointer(p).is_some_and(Value::is_number)).collect();
            if let Some(p) = numbers.get(at as usize % numbers.len().max(1))
                && let Some(slot) = doc.pointer_mut(p)
            {
                *slot = parse(EXTREMES[which]);
            }
        }
        Mutation::Other { at, which } => {
            if let Some(slot) = pick(at).and_then(|p| doc.pointer_mut(&p)) {
                *slot = parse(OTHERS[which]);
            }
        }
        Mutation::Delete { at } => {
            if let Some(p) = pick(at) {
                let (parent, key) = p.rsplit_once('/').unwrap_or(("", &p));
                match doc.pointer_mut(parent) {
                    Some(Value::Object(map)) => {
                        map.remove(key);
                    }
                    Some(Value::Array(items)) => {
                        if let Ok(i) = key.parse::<usize>()
                            && i < items.len()
                        {
                            items.remove(i);
                        }
                    }
                    _ => {}
                }
            }
        }
        Mutation::Unknown { at } => {
            let objects: Vec<&String> =
                all.iter().filter(|p| doc.pointer(p).is_some_and(Value::is_object)).collect();
            let target = objects.get(at as usize % objects.len().max(1)).map(|s| s.as_str()).unwrap_or("");
            if let Some(Value::Object(map)) = doc.pointer_mut(target) {
                map.insert("bogus_field".into(), Value::from(1));
            }
        }
        Mutation::Scale { at, factor } => {
            let numbers: Vec<&String> =
                all.iter().filter(|p| doc.pointer(p).is_some_and(Value::is_number)).collect();
            if let Some(p) = numbers.get(at as usize % numbers.len().max(1))
                && let Some(slot) = doc.pointer_mut(p)
                && let Some(x) = slot.as_f64()
                && let Some(n) = serde_json::Number::from_f64(x * factor)
            {
                *slot = Value::Number(n);
            }
        }
    }
}

fn mutated(text: &str, mutations: &[Mutation], bytes: &[(u32, u8, u8)]) -> String {
    let mut doc: Value = serde_json::from_str(text).unwrap();
    for m in mutations {
        apply(&mut doc, m);
    }
    let mut out = doc.to_string().into_bytes();
    for &(at, byte, op) in bytes {
        let i = at as usize % (out.len() + 1);
        match op {
            0 if i < out.len() => out[i] = byte,
            1 => out.insert(i, byte),
            2 if i < out.len() => {
                out.remove(i);
            }
            _ => {}
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// A sample that parsed and stepped must be finite in every number.
fn assert_finite(s: &Telemetry) -> Result<(), TestCaseError> {
    match s.first_non_finite() {
        None => Ok(()),
        Some((q, v)) => Err(TestCaseError::fail(format!("a successful sample has {q} = {v} at t = {}", s.t))),
    }
}

/// How the fuzzed cases ended: refused, ran the bounded samples, stopped with a reason.
#[derive(Debug, Default)]
struct Outcomes {
    refused: u32,
    ran: u32,
    stopped: u32,
}

/// Runs a parsed scenario and parameter set for a bounded number of samples.
fn run_bounded(params: Params, sc: &Scenario, tally: &mut Outcomes) -> Result<(), TestCaseError> {
    let Ok(mut sim) = Simulation::new(params, sc) else {
        tally.refused += 1;
        return Ok(());
    };
    tally.ran += 1;
    assert_finite(sim.telemetry())?;
    while sim.state().sample < MAX_SAMPLES {
        match sim.step_sample() {
            Ok(s) => {
                assert_finite(s)?;
                // The CSV row of a finite sample has only finite numbers.
                let row = rms_core::csv::row(s);
                prop_assert!(row.split(',').all(|v| v.parse::<f64>().is_ok_and(f64::is_finite)), "{row}");
            }
            Err(reason) => {
                prop_assert!(!reason.quantity.is_empty());
                tally.stopped += 1;
                break;
            }
        }
    }
    Ok(())
}

fn default_params_text() -> String {
    serde_json::to_string(&Params::default()).unwrap()
}

#[test]
fn fuzzed_scenarios_and_parameter_sets_never_panic_or_lie() {
    let params_text = default_params_text();
    let mut runner =
        TestRunner::new(Config { cases: cases(), failure_persistence: None, ..Config::default() });
    let strategy = (
        0..SCENARIOS.len(),
        prop::collection::vec(mutation(), 0..4),
        byte_edits(),
        prop::collection::vec(mutation(), 0..4),
        prop::bool::weighted(0.1),
    );
    let tally = std::cell::RefCell::new(Outcomes::default());
    runner
        .run(&strategy, |(k, sc_mutations, bytes, params_mutations, params_bytes)| {
            let sc_text = mutated(SCENARIOS[k].1, &sc_mutations, if params_bytes { &[] } else { &bytes });
            let p_text = mutated(&params_text, &params_mutations, if params_bytes { &bytes } else { &[] });
            let sc = Scenario::from_json(&sc_text);
            let params = Params::from_json(&p_text);
            if let Err(e) = &sc {
                prop_assert!(!e.to_string().is_empty() && e.to_string().len() < 2000, "{e}");
            }
            if let Err(e) = &params {
                prop_assert!(!e.to_string().is_empty() && e.to_string().len() < 2000, "{e}");
            }
            match (sc, params) {
                (Ok(sc), Ok(params)) => run_bounded(params, &sc, &mut tally.borrow_mut())?,
                _ => tally.borrow_mut().refused += 1,
            }
            Ok(())
        })
        .unwrap();
    let t = tally.into_inner();
    eprintln!("fuzzed scenarios and parameters: {t:?} (ran: of which stopped)");
    assert!(t.ran > 0 && t.refused > 0, "the mutations reach both outcomes: {t:?}");
}

/// One of each command the UI sends, as JSON text.
fn message_corpus() -> Vec<String> {
    let fig13 = scenario("fig13").unwrap();
    let mut r = Runner::new(Params::default(), fig13.clone()).unwrap();
    r.handle(Command::Step { samples: 20 });
    let replay = r.replay();
    let settings = *r.simulation().settings();
    let command = rms_core::OperatorCommand {
        mode: rms_core::CommandMode::Cartesian,
        rates: [0.0, 0.02, 0.0],
        profile: rms_core::Profile::Ramp { time: 1.0 },
    };
    [
        Command::Operator { command },
        Command::Settings { settings },
        Command::Scenario { scenario: Box::new(fig13) },
        Command::Params { params: Box::default() },
        Command::Speed { speed: Speed::Times { multiple: 2.0 } },
        Command::Step { samples: 30 },
        Command::Replay { replay: Box::new(replay) },
        Command::Run,
        Command::ExportCsv,
        Command::Checkpoint,
        Command::Compare {
            with: Some(rms_protocol::ControllerChoice {
                controller: rms_core::ControllerKind::Rms,
                gains: rms_core::GainSet::Gain1.gains(),
            }),
        },
        Command::Restore {
            checkpoint: Box::new(r.checkpoint()),
            log: vec![
                rms_protocol::Logged { sample: 20, command: Command::Operator { command } },
                rms_protocol::Logged { sample: 25, command: Command::Step { samples: 5 } },
            ],
            until: Some(40),
        },
    ]
    .iter()
    .map(to_json)
    .collect()
}

/// Checks a reply: it round-trips, and its telemetry is finite.
fn check_reply(reply: &Reply) -> Result<(), TestCaseError> {
    prop_assert!(parse_reply(&to_json(reply)).is_ok());
    if let Reply::Batch { samples, .. } = reply {
        for s in samples {
            assert_finite(s)?;
        }
    }
    Ok(())
}

#[test]
fn fuzzed_worker_messages_are_refused_without_change_or_served() {
    let corpus = message_corpus();
    let mut runner =
        TestRunner::new(Config { cases: cases(), failure_persistence: None, ..Config::default() });
    let strategy = (0..corpus.len(), prop::collection::vec(mutation(), 0..4), byte_edits());
    runner
        .run(&strategy, |(k, mutations, bytes)| {
            let mut r = Runner::new(Params::default(), scenario("fig13").unwrap()).unwrap();
            r.handle(Command::Step { samples: 10 });
            let before = r.simulation().snapshot();
            let text = mutated(&corpus[k], &mutations, &bytes);
            let replies = r.handle_text(&text);
            for reply in &replies {
                check_reply(reply)?;
            }
            if matches!(replies.as_slice(), [Reply::Error { .. }]) {
                prop_assert_eq!(
                    &r.simulation().snapshot(),
                    &before,
                    "a rejected message changed the run: {}",
                    text
                );
            }
            // Whatever was accepted, the runner goes on: a few bounded ticks as fast as it steps.
            r.handle(Command::Speed { speed: Speed::AsFastAsPossible });
            r.handle(Command::Run);
            let clock = std::cell::Cell::new(0.0);
            let tick = || {
                clock.set(clock.get() + 1e-3);
                clock.get()
            };
            for i in 0..3 {
                let start = r.simulation().state().sample;
                let reply = r.tick(f64::from(i), 0.02, &tick);
                check_reply(&reply)?;
                prop_assert!(
                    r.simulation().state().sample - start <= 64 * 21,
                    "a tick is bounded by its budget"
                );
            }
            Ok(())
        })
        .unwrap();
}

/// Inputs that once crashed, hung or produced non-finite numbers (issue 10's fuzzing): each
/// is now refused with the field named, or stops with the reason.
#[test]
fn known_crashers_are_refused_or_stop_with_the_reason() {
    let sc = |name: &str, edit: &dyn Fn(&mut Value)| {
        let mut v: Value =
            serde_json::from_str(SCENARIOS.iter().find(|(n, _)| *n == name).unwrap().1).unwrap();
        edit(&mut v);
        v.to_string()
    };
    let full = |v: &mut Value| v["fidelity"] = "full".into();
    let cases: Vec<(String, &str, &str)> = vec![
        (
            sc("fig11", &|v| {
                full(v);
                v["initial_gear_deflection"] = serde_json::json!([1e100, 0, 0]);
            }),
            "{}",
            "initial_gear_deflection[0]",
        ),
        (sc("fig11", &full), r#"{"payload":{"mass":1e50}}"#, "payload.mass"),
        (sc("fig29", &full), r#"{"servo":{"jm":1e-9}}"#, "servo.jm"),
        (sc("fig29", &full), r#"{"arm":{"inertias":[781.2183,781.2183,1e308]}}"#, "arm.inertias[2]"),
        (sc("fig11", &|_| {}), r#"{"numerics":{"sample_period":1e-300}}"#, "numerics.sample_period"),
        (sc("fig11", &|_| {}), r#"{"servo":{"backlash":1e-300}}"#, "servo.backlash"),
        (sc("fig11", &|_| {}), r#"{"servo":{"kt_over_rl":1.7976931348623157e308}}"#, "servo.kt_over_rl"),
        (
            sc("fig11", &|_| {}),
            r#"{"rate_limits":{"loaded":{"x_dot":5e-324,"y_dot":1,"v":1,"theta_dot":1,"joint":1}}}"#,
            "rate_limits.loaded.x_dot",
        ),
        (sc("fig11", &|_| {}), r#"{"servo":{"jm":5e-324}}"#, "servo.jm"),
        (sc("fig11", &|v| v["duration"] = 1e5.into()), r#"{"numerics":{"sample_period":1e-4}}"#, "duration"),
        (sc("fig11", &|v| v["gains"] = serde_json::json!({"kp_lnk": 1})), "{}", "kp_lnk"),
        (sc("fig11", &|v| v["initial_angles"][0] = "1.0".into()), "{}", "initial_angles[0]"),
    ];
    for (sc_text, p_text, needle) in cases {
        let message = match (Scenario::from_json(&sc_text), Params::from_json(p_text)) {
            (Err(e), _) => e.to_string(),
            (_, Err(e)) => e.to_string(),
            (Ok(sc), Ok(p)) => match Simulation::new(p, &sc) {
                Err(e) => e.to_string(),
                Ok(mut sim) => {
                    match sim.run_until(sc.duration.min(30.0), |s| assert!(s.first_non_finite().is_none())) {
                        Err(reason) => reason.to_string(),
                        Ok(()) => panic!("{needle}: expected a refusal or a stop"),
                    }
                }
            },
        };
        assert!(message.contains(needle), "{needle}: {message}");
    }
}

/// Worker messages that once got through: each is refused now and changes nothing.
#[test]
fn known_bad_messages_are_refused() {
    let corpus = message_corpus();
    let replay_at = |pointer: &str, value: Value| {
        let mut v: Value = serde_json::from_str(&corpus[6]).unwrap();
        *v.pointer_mut(pointer).unwrap() = value;
        v.to_string()
    };
    for (text, needle) in [
        // A filter state of 1e308 gave infinite telemetry, and JSON with null in it.
        (replay_at("/replay/start/state/plant/filter/2/1", 1e308.into()), "non-finite"),
        (replay_at("/replay/start/state/shaper/since", 1e308.into()), "shaper"),
    ] {
        let mut r = Runner::new(Params::default(), scenario("fig13").unwrap()).unwrap();
        let before = r.simulation().snapshot();
        let replies = r.handle_text(&text);
        let [Reply::Error { message }] = replies.as_slice() else { panic!("{needle}: {replies:?}") };
        assert!(message.contains(needle), "{needle}: {message}");
        assert_eq!(r.simulation().snapshot(), before);
    }
}
