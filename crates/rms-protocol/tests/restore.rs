//! A run goes on in a new runner, from a checkpoint and the log of the commands applied
//! since (each at the sample its acknowledgement named), with the bits of the run that was
//! never interrupted: its state, its recording and its CSV. A bad restore changes nothing.

use rms_core::{CommandMode, ControlSettings, GainSet, OperatorCommand, Params, Profile};
use rms_protocol::{Checkpoint, Command, Logged, Reply, Runner, Speed, scenario, to_json};

fn runner() -> Runner {
    Runner::new(Params::default(), scenario("fig13").unwrap()).unwrap()
}

fn rates(rates: [f64; 3]) -> Command {
    Command::Operator {
        command: OperatorCommand {
            mode: CommandMode::Cartesian,
            rates,
            profile: Profile::Ramp { time: 1.0 },
        },
    }
}

/// What a UI keeps of the runner it talks to: the latest checkpoint, the accepted
/// commands since with their samples, and the sample of the latest batch after them.
#[derive(Default)]
struct Ui {
    checkpoint: Option<Checkpoint>,
    log: Vec<Logged>,
    until: Option<u64>,
}

impl Ui {
    fn send(&mut self, r: &mut Runner, c: &Command) {
        let replies = r.serve_text(&to_json(c));
        let Some(Reply::Applied { sample, accepted }) = replies.last() else { panic!("{replies:?}") };
        for reply in &replies {
            if let Reply::Checkpoint { checkpoint } = reply {
                self.checkpoint = Some((**checkpoint).clone());
                self.log.clear();
            }
        }
        if *accepted && c.changes_run() {
            self.log.push(Logged { sample: *sample, command: c.clone() });
            self.until = None;
        }
    }

    fn receive(&mut self, reply: &Reply) {
        if let Reply::Batch { status, .. } = reply {
            self.until = Some(status.sample);
        }
    }

    fn restore(&self) -> Command {
        Command::Restore {
            checkpoint: Box::new(self.checkpoint.clone().unwrap()),
            log: self.log.clone(),
            until: self.until,
        }
    }
}

/// Paced ticks at 1/60 s of fake wall time from `from`; the batches go to `ui`.
fn ticks(r: &mut Runner, ui: &mut Ui, from: f64, n: usize) {
    for i in 0..n {
        let batch = r.tick(from + i as f64 / 60.0, 1.0, &|| 0.0);
        ui.receive(&batch);
    }
}

/// Before the crash: commands, stepping and a paced stretch, a checkpoint in the middle.
fn before_crash(r: &mut Runner, ui: &mut Ui) {
    let gain1 = ControlSettings { gains: GainSet::Gain1.gains(), ..*r.simulation().settings() };
    for c in [Command::Step { samples: 100 }, rates([0.0, 0.02, 0.0]), Command::Step { samples: 57 }] {
        ui.send(r, &c);
    }
    ui.send(r, &Command::Checkpoint);
    for c in [
        Command::Step { samples: 31 },
        Command::Settings { settings: gain1 },
        Command::Speed { speed: Speed::Times { multiple: 2.0 } },
        rates([0.01, 0.0, -0.01]),
        Command::Run,
    ] {
        ui.send(r, &c);
    }
    ticks(r, ui, 10.0, 40);
    ui.send(r, &rates([0.0, 0.0, 0.0]));
    ticks(r, ui, 11.0, 25);
}

/// After the crash (or not): the same commands for both.
fn after_crash(r: &mut Runner, ui: &mut Ui) {
    for c in [Command::Pause, rates([0.0, -0.03, 0.0]), Command::Step { samples: 200 }] {
        ui.send(r, &c);
    }
}

#[test]
fn a_restored_run_has_the_bits_of_the_uninterrupted_one() {
    let (mut whole, mut ui_whole) = (runner(), Ui::default());
    before_crash(&mut whole, &mut ui_whole);
    let (mut dead, mut ui) = (runner(), Ui::default());
    before_crash(&mut dead, &mut ui);
    assert_eq!(dead.simulation().snapshot(), whole.simulation().snapshot());
    assert!(ui.log.len() >= 6 && ui.until.is_some(), "the log since the checkpoint: {:?}", ui.log);
    assert!(ui.until.unwrap() > ui.checkpoint.as_ref().unwrap().sample() + 188);
    drop(dead);

    let mut new = runner();
    let replies = new.serve_text(&to_json(&ui.restore()));
    assert!(matches!(replies.as_slice(), [Reply::Applied { accepted: true, .. }]), "{replies:?}");
    assert_eq!(new.simulation().state().sample, ui.until.unwrap());
    assert_eq!(new.simulation().state().bits(), whole.simulation().state().bits());
    assert_eq!(new.status().speed, Speed::Times { multiple: 2.0 });
    assert!(new.running());

    after_crash(&mut new, &mut ui);
    after_crash(&mut whole, &mut ui_whole);
    assert_eq!(new.simulation().snapshot(), whole.simulation().snapshot());
    assert_eq!(new.replay(), whole.replay(), "the recording is the whole run's");
    assert_eq!(new.csv().unwrap(), whole.csv().unwrap());
    // Reset goes back to the run's own start.
    new.handle(Command::Reset);
    whole.handle(Command::Reset);
    assert_eq!(new.simulation().snapshot(), whole.simulation().snapshot());
}

#[test]
fn a_restore_that_does_not_hold_is_refused_and_changes_nothing() {
    let mut r = runner();
    let mut ui = Ui::default();
    before_crash(&mut r, &mut ui);
    let good = ui.restore();
    let Command::Restore { checkpoint, log, until } = good.clone() else { unreachable!() };
    let tamper = |path: &str, value: serde_json::Value| {
        let mut v = serde_json::to_value(&good).unwrap();
        *v.pointer_mut(path).unwrap() = value;
        v.to_string()
    };
    let s0 = checkpoint.sample();
    let cases = [
        (tamper("/checkpoint/now/state/sample", "7".into()), "`checkpoint.now.state.sample`"),
        (tamper("/checkpoint/now/state/sample", 1_000_000_000_000u64.into()), "sample"),
        (tamper("/checkpoint/now/params/servo/n", 10.0.into()), "parameters"),
        (tamper("/checkpoint/applied/0/at", 1e9.into()), "applied event 0"),
        (tamper("/checkpoint/speed/multiple", (-1.0).into()), "speed"),
        (tamper("/log/0/sample", 0.into()), "log entry 0: sample 0 is before"),
        (tamper("/until", 0.into()), "until: sample 0 is before"),
        (tamper("/until", 1_000_000_000u64.into()), "more than"),
        (
            to_json(&Command::Restore {
                checkpoint: checkpoint.clone(),
                log: vec![Logged { sample: until.unwrap(), command: Command::Checkpoint }],
                until: None,
            }),
            "log entry 0: only commands",
        ),
        (
            to_json(&Command::Restore {
                checkpoint,
                log: (0..30)
                    .map(|i| Logged { sample: s0 + 20_000 * i, command: Command::Step { samples: 20_000 } })
                    .collect(),
                until: None,
            }),
            "more than",
        ),
    ];
    assert!(log.len() > 1);
    let mut fresh = runner();
    fresh.handle(Command::Step { samples: 3 });
    let before = fresh.simulation().snapshot();
    for (text, needle) in cases {
        let replies = fresh.serve_text(&text);
        let [Reply::Error { message }, Reply::Applied { accepted: false, .. }] = replies.as_slice() else {
            panic!("{needle}: {replies:?}")
        };
        assert!(message.contains(needle), "{needle}: {message}");
        assert_eq!(fresh.simulation().snapshot(), before, "{needle}");
    }
}
