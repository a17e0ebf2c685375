//! The runner behind the protocol: owns the simulation, applies commands, paces stepping
//! against the wall clock, batches telemetry, and exports the run. The web worker and the
//! native app's simulation thread both drive one, so both behave the same.

pub mod checkpoint;
mod pacing;
mod pending;
mod restore;
pub mod twin;

use crate::message::{Command, Reply, Status, Trigger};
use crate::replay::{Replay, ReplayError};
use crate::speed::Speed;
use checkpoint::Origin;
use pending::Pending;
use rms_core::{Action, Event, Params, Scenario, SimError, Simulation, Snapshot, Telemetry, csv};
use std::collections::VecDeque;
use twin::Twin;

/// Most samples in one batch; more are decimated evenly (the last always kept).
pub const MAX_BATCH: usize = 48;
/// Most samples one [`Command::Step`] may ask for (175 s of simulated time at the default
/// period; stepping them takes the worker a fraction of a second).
pub const MAX_STEP: u32 = 20_000;
/// Most samples a [`Command::Restore`] steps (from the checkpoint through the log to its
/// `until`): an hour of simulated time at the default period, a few seconds of work. A
/// UI checkpoints every second or so, far more often than this needs.
pub const MAX_RESTORE: u64 = 411_429;
/// Most faults armed at once ([`Command::FaultWhen`]).
pub const MAX_ARMED: usize = 32;
/// Most cells one [`Command::Sweep`] may ask for: a pool worker answers within a second
/// or so, so that progress shows and a cancel takes effect soon.
pub const MAX_SWEEP_CELLS: usize = 64;

fn too_many() -> String {
    format!("more than {MAX_RESTORE} samples to step in all")
}

/// The simulation and how it is being run.
pub struct Runner {
    params: Params,
    origin: Origin,
    sim: Simulation,
    start: Snapshot,
    running: bool,
    speed: Speed,
    /// `(wall, simulated)` times from which a paced run counts.
    anchor: Option<(f64, f64)>,
    /// `(wall, simulated time, samples)` at recent ticks.
    history: VecDeque<(f64, f64, u64)>,
    pending: Pending,
    /// The side-by-side second run, when comparing.
    twin: Option<Twin>,
    /// A task's monitor, when the run is a task's.
    monitor: Option<rms_tasks::Monitor>,
    /// Faults armed to come when their conditions are first met.
    armed: Vec<(Trigger, rms_core::Fault)>,
}

fn err(e: impl std::fmt::Display) -> Reply {
    Reply::Error { message: e.to_string() }
}

impl Runner {
    /// A runner at the start of `scenario`, paused at 1×.
    pub fn new(params: Params, scenario: Scenario) -> Result<Self, SimError> {
        let sim = Simulation::new(params.clone(), &scenario)?;
        let start = sim.snapshot();
        Ok(Self::at(params, Origin::Scenario(Box::new(scenario)), start, sim))
    }

    /// A runner of `origin` from `start`, at `sim`, paused at 1×, with no twin, task
    /// monitor or armed faults.
    fn at(params: Params, origin: Origin, start: Snapshot, sim: Simulation) -> Self {
        Self {
            params,
            origin,
            sim,
            start,
            running: false,
            speed: Speed::default(),
            anchor: None,
            history: VecDeque::new(),
            pending: Pending::default(),
            twin: None,
            monitor: None,
            armed: Vec::new(),
        }
    }

    /// The simulation (read only: the runner alone steps it).
    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }

    /// Whether the run is going (not paused, not stopped).
    pub fn running(&self) -> bool {
        self.running
    }

    /// The run restarted (from its start): pacing, buffers, and the twin from the start too.
    fn restart(&mut self) {
        self.anchor = None;
        self.history.clear();
        self.pending.clear();
        self.pending.push(*self.sim.telemetry());
        if let Some(t) = &self.twin {
            // The start passed the checks the run's did; only the twin's gains are its own,
            // and those were checked when the comparison began.
            self.twin = Twin::at(&self.start, t.with).ok();
        }
        self.monitor = match &self.origin {
            Origin::Task(t) => Some(rms_tasks::Monitor::new(t, &self.params)),
            _ => None,
        };
        self.armed.clear();
    }

    /// A new run from `sim`'s state, which starts it, from `origin`.
    fn begin(&mut self, sim: Simulation, origin: Origin) {
        self.start = sim.snapshot();
        self.sim = sim;
        self.origin = origin;
        self.restart();
    }

    /// Steps one sample, the twin with it; `false` once the run has stopped or its task
    /// has ended (passed, failed, timed out: the run pauses there).
    fn step_one(&mut self) -> bool {
        let stepped = rms_tasks::step_flight(&mut self.sim, self.monitor.as_mut(), &mut self.armed, true);
        let Ok(s) = stepped.sample else {
            return false;
        };
        self.pending.push(s);
        if let Some(t) = &mut self.twin {
            // A stopped twin stays where it stopped; its last sample keeps the batches
            // lined up. The faults that came to the run come to it too.
            let _ = t.sim.step_sample();
            t.pending.push(*t.sim.telemetry());
            for f in &stepped.fired {
                let _ = t.sim.inject(*f);
            }
        }
        if self.monitor.as_ref().is_some_and(|m| m.sheet().state != rms_tasks::State::Flying) {
            self.running = false;
            return false;
        }
        true
    }

    /// Parses and applies a command given as JSON text; a malformed one gets an error
    /// reply and changes nothing.
    pub fn handle_text(&mut self, text: &str) -> Vec<Reply> {
        self.handle_text_streaming(text, &|_| {})
    }

    /// As [`Runner::handle_text`], with the progress of a long command (each
    /// [`Reply::TuneStep`] of a tuning) given to `progress` while it runs.
    fn handle_text_streaming(&mut self, text: &str, progress: &dyn Fn(Reply)) -> Vec<Reply> {
        match crate::message::parse_command(text) {
            Ok(c) => self.handle_streaming(c, progress),
            Err(e) => vec![Reply::Error { message: e.to_string() }],
        }
    }

    /// As [`Runner::handle_text`], acknowledged: the replies end with
    /// [`Reply::Applied`], the sample at which the command came and whether it was
    /// accepted. Workers serve their UI with this, so that the UI can log what to apply
    /// again, and where, if the worker dies.
    pub fn serve_text(&mut self, text: &str) -> Vec<Reply> {
        self.serve_text_streaming(text, &|_| {})
    }

    /// As [`Runner::serve_text`], with the progress of a long command given to `progress`
    /// while it runs: a worker posts each as it comes, so that the page can show a
    /// tuning's evaluations and path before it ends.
    pub fn serve_text_streaming(&mut self, text: &str, progress: &dyn Fn(Reply)) -> Vec<Reply> {
        let sample = self.sim.state().sample;
        let mut replies = self.handle_text_streaming(text, progress);
        let accepted = !replies.iter().any(|r| matches!(r, Reply::Error { .. }));
        replies.push(Reply::Applied { sample, accepted });
        replies
    }

    /// Applies a command; a rejected one gets an error reply and changes nothing.
    pub fn handle(&mut self, command: Command) -> Vec<Reply> {
        self.handle_streaming(command, &|_| {})
    }

    /// As [`Runner::handle`], with a tuning's evaluations given to `progress` as they are
    /// made.
    fn handle_streaming(&mut self, command: Command, progress: &dyn Fn(Reply)) -> Vec<Reply> {
        match command {
            Command::Operator { command } => match self.sim.set_operator_command(command) {
                Ok(()) => {
                    if let Some(t) = &mut self.twin {
                        let _ = t.sim.set_operator_command(command);
                    }
                    Vec::new()
                }
                Err(e) => vec![err(e)],
            },
            Command::Settings { settings } => match self.sim.set_settings(settings) {
                Ok(()) => {
                    if let Some(t) = &mut self.twin {
                        let _ = t.sim.set_settings(t.with.applied_to(settings));
                    }
                    Vec::new()
                }
                Err(e) => vec![err(e)],
            },
            Command::Fault { fault, at } => {
                if fault.is_none() {
                    // Clear every fault: those in force, those still to come, those armed
                    // (the task's conditional ones too).
                    self.sim.cancel_pending_faults();
                    if let Some(t) = &mut self.twin {
                        t.sim.cancel_pending_faults();
                    }
                    self.armed.clear();
                    if let Some(m) = &mut self.monitor {
                        m.disarm();
                    }
                }
                let action = fault.map_or(Action::ClearFaults, |fault| Action::Fault { fault });
                let at = at.unwrap_or(self.sim.time());
                match self.sim.schedule(Event { at, action }) {
                    Ok(()) => {
                        if let Some(t) = &mut self.twin {
                            let _ = t.sim.schedule(Event { at, action });
                        }
                        Vec::new()
                    }
                    Err(e) => vec![err(e)],
                }
            }
            Command::FaultWhen { .. } if self.armed.len() >= MAX_ARMED => {
                vec![err(format!("at most {MAX_ARMED} faults can be armed at once"))]
            }
            Command::FaultWhen { when, fault } => match when.validate().and_then(|()| fault.validate()) {
                Ok(()) => {
                    self.armed.push((when, fault));
                    Vec::new()
                }
                Err(e) => vec![err(e)],
            },
            Command::Compare { with: None } => {
                self.twin = None;
                Vec::new()
            }
            Command::Compare { with: Some(with) } => {
                match (Twin::at(&self.start, with), Simulation::from_snapshot(self.start.clone())) {
                    (Ok(twin), Ok(sim)) => {
                        // The run restarts with the settings it had (the user's edits kept),
                        // set at its start as a logged change, B's controller on the rest.
                        let settings = *self.sim.settings();
                        self.twin = Some(twin);
                        self.sim = sim;
                        self.restart();
                        if settings != *self.sim.settings()
                            && self.sim.set_settings(settings).is_ok()
                            && let Some(t) = &mut self.twin
                        {
                            let _ = t.sim.set_settings(t.with.applied_to(settings));
                        }
                        Vec::new()
                    }
                    (Err(e), _) => vec![err(format!("compare: {e}"))],
                    (_, Err(e)) => vec![err(e)],
                }
            }
            Command::Task { task } => match task.validate().and_then(|()| Ok(task.start(&self.params)?)) {
                Ok(sim) => {
                    self.begin(sim, Origin::Task(task));
                    Vec::new()
                }
                Err(e) => vec![err(format!("task: {e}"))],
            },
            Command::Scenario { scenario } => match Simulation::new(self.params.clone(), &scenario) {
                Ok(sim) => {
                    self.begin(sim, Origin::Scenario(scenario));
                    Vec::new()
                }
                Err(e) => vec![err(e)],
            },
            Command::Params { params } => match self.restarted_with(&params) {
                Ok(sim) => {
                    self.params = *params;
                    self.start = sim.snapshot();
                    self.sim = sim;
                    self.restart();
                    Vec::new()
                }
                Err(e) => vec![err(e)],
            },
            Command::Run => {
                self.running = self.sim.stopped().is_none();
                self.anchor = None;
                Vec::new()
            }
            Command::Pause => {
                self.running = false;
                Vec::new()
            }
            Command::Step { samples } if !(1..=MAX_STEP).contains(&samples) => {
                vec![err(format!("step of {samples} samples is out of range: must be in [1, {MAX_STEP}]"))]
            }
            Command::Step { samples } => {
                self.running = false;
                for _ in 0..samples {
                    if !self.step_one() {
                        break;
                    }
                }
                Vec::new()
            }
            Command::Reset => match Simulation::from_snapshot(self.start.clone()) {
                Ok(sim) => {
                    self.sim = sim;
                    self.restart();
                    Vec::new()
                }
                Err(e) => vec![err(e)],
            },
            Command::Speed { speed } => match speed.validate() {
                Ok(()) => {
                    self.speed = speed;
                    self.anchor = None;
                    Vec::new()
                }
                Err(e) => vec![err(e)],
            },
            Command::ExportCsv => vec![match self.csv() {
                Ok(text) => Reply::Csv { text },
                Err(e) => err(e),
            }],
            Command::ExportReplay => vec![Reply::Replay { text: crate::message::to_json(&self.replay()) }],
            Command::Recording => vec![Reply::Recording { replay: Box::new(self.replay()) }],
            Command::Replay { replay } => match self.load_replay(&replay) {
                Ok(()) => Vec::new(),
                Err(e) => vec![err(e)],
            },
            Command::Sweep { grid, cells } => vec![match Self::sweep(&grid, &cells) {
                Ok(cells) => Reply::Cells { cells },
                Err(e) => err(e),
            }],
            Command::Tune { spec } => vec![match rms_core::tune::tune_reporting(&spec, &|step| {
                progress(Reply::TuneStep { step: step.clone() })
            }) {
                Ok(tuned) => Reply::Tuned { tuned: Box::new(tuned) },
                Err(e) => err(format!("tune: {e}")),
            }],
            Command::Checkpoint => vec![Reply::Checkpoint { checkpoint: Box::new(self.checkpoint()) }],
            Command::Restore { checkpoint, log, until } => match Self::restored(&checkpoint, &log, until) {
                Ok(runner) => {
                    *self = runner;
                    Vec::new()
                }
                Err(e) => vec![err(format!("cannot restore the run: {e}"))],
            },
        }
    }

    /// Runs the sweep cells asked for, after checking the grid and every index.
    fn sweep(
        grid: &rms_core::sweep::Grid,
        cells: &[u32],
    ) -> Result<Vec<(u32, rms_core::sweep::Cell)>, String> {
        grid.validate().map_err(|e| format!("sweep: {e}"))?;
        if cells.len() > MAX_SWEEP_CELLS {
            return Err(format!(
                "sweep: {} cells asked for, at most {MAX_SWEEP_CELLS} at a time",
                cells.len()
            ));
        }
        if let Some(k) = cells.iter().find(|&&k| k as usize >= grid.len()) {
            return Err(format!("sweep: cell {k} is not in the {}-cell grid", grid.len()));
        }
        cells.iter().map(|&k| grid.run(k as usize).map(|c| (k, c)).map_err(|e| e.to_string())).collect()
    }

    /// The recording of this run: the start, and every event applied or still due.
    pub fn replay(&self) -> Replay {
        let mut start = self.start.clone();
        start.state.pending.clear();
        let mut events = self.sim.applied_events().to_vec();
        events.extend(self.sim.state().pending.iter().copied());
        Replay {
            format: Replay::FORMAT.to_string(),
            scenario: self.origin.name().to_string(),
            start,
            events,
            end: self.sim.time(),
        }
    }

    /// The run's origin restarted under `params`.
    fn restarted_with(&self, params: &Params) -> Result<Simulation, String> {
        match &self.origin {
            Origin::Scenario(sc) => Simulation::new(params.clone(), sc).map_err(|e| e.to_string()),
            Origin::Task(t) => t.start(params).map_err(|e| e.to_string()),
            Origin::Replay(r) => {
                // The start state's motor angles are `N θℓ` plus the deflection and its
                // filter states belong to the tachometer filters: under another gear ratio
                // or other filters it would not be the state it was.
                let old = &r.start.params;
                if params.servo.n != old.servo.n || params.rms != old.rms || params.band_pass != old.band_pass
                {
                    return Err(
                        "this run is a replay: its start state holds for its own gear ratio `servo.n`, \
                         `rms` and `band_pass` parameters; load a scenario to change those"
                            .into(),
                    );
                }
                let start = Snapshot { params: params.clone(), state: r.start.state.clone() };
                Replay { start, ..(**r).clone() }.simulation().map_err(|e| e.to_string())
            }
        }
    }

    fn load_replay(&mut self, replay: &Replay) -> Result<(), String> {
        let sim = replay.simulation().map_err(|e| e.to_string())?;
        self.params = replay.start.params.clone();
        self.begin(sim, Origin::Replay(Box::new(replay.clone())));
        Ok(())
    }

    /// The run so far as CSV, regenerated at every sample by replaying it.
    pub fn csv(&self) -> Result<String, ReplayError> {
        let replay = self.replay();
        let mut sim = replay.simulation()?;
        let rows = usize::try_from(self.sim.state().sample).unwrap_or(usize::MAX).min(1 << 16);
        let mut text = String::with_capacity(64 + 600 * rows);
        text.push_str(csv::HEADER);
        text.push('\n');
        while sim.state().sample < self.sim.state().sample {
            match sim.step_sample() {
                Ok(s) => {
                    text.push_str(&csv::row(s));
                    text.push('\n');
                }
                Err(e) => return Err(ReplayError::Stopped(e)),
            }
        }
        Ok(text)
    }

    /// The status now.
    pub fn status(&self) -> Status {
        let (achieved, samples_per_second) = match (self.history.front(), self.history.back()) {
            (Some(a), Some(b)) if b.0 > a.0 => ((b.1 - a.1) / (b.0 - a.0), (b.2 - a.2) as f64 / (b.0 - a.0)),
            _ => (0.0, 0.0),
        };
        let settings = *self.sim.settings();
        Status {
            t: self.sim.time(),
            sample: self.sim.state().sample,
            running: self.running,
            speed: self.speed,
            achieved,
            samples_per_second,
            scenario: self.origin.name().to_string(),
            settings,
            command: self.sim.state().shaper.command,
            limits: self.params.rate_limits_for(settings.payload),
            stopped: self.sim.stopped().cloned(),
            faults: self.sim.faults().active.clone(),
            task: self.monitor.as_ref().map(|m| m.sheet().clone()),
            armed: self
                .armed
                .iter()
                .map(|(w, f)| rms_core::fault::Scheduled { at: None, when: Some(*w), fault: *f }.label())
                .collect(),
            twin: self.twin.as_ref().map(Twin::status),
        }
    }
}

/// Keeps at most `max` samples, evenly spaced, always the last.
pub fn decimate(samples: &[Telemetry], max: usize) -> Vec<Telemetry> {
    let n = samples.len();
    if n <= max || max == 0 {
        return samples.to_vec();
    }
    if max == 1 {
        return samples.last().copied().into_iter().collect();
    }
    (0..max).map(|i| samples[(n - 1) - (max - 1 - i) * (n - 1) / (max - 1)]).collect()
}
