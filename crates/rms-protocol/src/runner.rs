//! The runner behind the protocol: owns the simulation, applies commands, paces stepping
//! against the wall clock, batches telemetry, and exports the run. The web worker and the
//! native app's simulation thread both drive one, so both behave the same.

use crate::message::{Command, Replay, Reply, Speed, Status};
use rms_core::{Params, Scenario, SimError, Simulation, Snapshot, Telemetry, csv};
use std::collections::VecDeque;

/// Most samples in one batch; more are decimated evenly (the last always kept).
pub const MAX_BATCH: usize = 48;
/// A paced run that falls this many wall seconds behind drops the backlog instead of
/// trying to catch up (so a slow machine runs slower, never freezes).
const MAX_LAG: f64 = 0.25;
/// Wall seconds over which the achieved speed is measured.
const SPEED_WINDOW: f64 = 1.0;

/// The simulation and how it is being run.
pub struct Runner {
    params: Params,
    scenario: Scenario,
    sim: Simulation,
    start: Snapshot,
    running: bool,
    speed: Speed,
    /// `(wall, simulated)` times from which a paced run counts.
    anchor: Option<(f64, f64)>,
    /// `(wall, simulated time, samples)` at recent ticks.
    history: VecDeque<(f64, f64, u64)>,
    pending: Vec<Telemetry>,
}

fn err(e: impl std::fmt::Display) -> Reply {
    Reply::Error { message: e.to_string() }
}

impl Runner {
    /// A runner at the start of `scenario`, paused at 1×.
    pub fn new(params: Params, scenario: Scenario) -> Result<Self, SimError> {
        let sim = Simulation::new(params.clone(), &scenario)?;
        let start = sim.snapshot();
        Ok(Self {
            params,
            scenario,
            sim,
            start,
            running: false,
            speed: Speed::default(),
            anchor: None,
            history: VecDeque::new(),
            pending: Vec::new(),
        })
    }

    /// The simulation (read only: the runner alone steps it).
    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }

    /// Whether the run is going (not paused, not stopped).
    pub fn running(&self) -> bool {
        self.running
    }

    fn restart(&mut self) {
        self.anchor = None;
        self.history.clear();
        self.pending.clear();
        self.pending.push(*self.sim.telemetry());
    }

    /// Parses and applies a command given as JSON text; a malformed one gets an error
    /// reply and changes nothing.
    pub fn handle_text(&mut self, text: &str) -> Vec<Reply> {
        match crate::message::parse_command(text) {
            Ok(c) => self.handle(c),
            Err(e) => vec![Reply::Error { message: e }],
        }
    }

    /// Applies a command; a rejected one gets an error reply and changes nothing.
    pub fn handle(&mut self, command: Command) -> Vec<Reply> {
        match command {
            Command::Operator { command } => {
                self.sim.set_operator_command(command).err().map(err).into_iter().collect()
            }
            Command::Settings { settings } => {
                self.sim.set_settings(settings).err().map(err).into_iter().collect()
            }
            Command::Scenario { scenario } => match Simulation::new(self.params.clone(), &scenario) {
                Ok(sim) => {
                    self.start = sim.snapshot();
                    self.sim = sim;
                    self.scenario = *scenario;
                    self.restart();
                    Vec::new()
                }
                Err(e) => vec![err(e)],
            },
            Command::Params { params } => match Simulation::new((*params).clone(), &self.scenario) {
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
            Command::Step { samples } => {
                self.running = false;
                for _ in 0..samples.min(1_000_000) {
                    match self.sim.step_sample() {
                        Ok(s) => self.pending.push(*s),
                        Err(_) => break,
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
            Command::Replay { replay } => match self.load_replay(&replay) {
                Ok(()) => Vec::new(),
                Err(e) => vec![err(e)],
            },
        }
    }

    /// The recording of this run: the start, and every event applied or still due.
    pub fn replay(&self) -> Replay {
        let mut start = self.start.clone();
        start.state.pending.clear();
        let mut events = self.sim.applied_events().to_vec();
        events.extend(self.sim.state().pending.iter().copied());
        Replay {
            format: Replay::FORMAT.to_string(),
            scenario: self.scenario.name.clone(),
            start,
            events,
            end: self.sim.time(),
        }
    }

    fn replayed(replay: &Replay) -> Result<Simulation, String> {
        if replay.format != Replay::FORMAT {
            return Err(format!("replay format `{}` is not `{}`", replay.format, Replay::FORMAT));
        }
        let mut sim = Simulation::from_snapshot(replay.start.clone()).map_err(|e| format!("replay: {e}"))?;
        for e in &replay.events {
            sim.schedule(*e).map_err(|e| format!("replay: {e}"))?;
        }
        Ok(sim)
    }

    fn load_replay(&mut self, replay: &Replay) -> Result<(), String> {
        let sim = Self::replayed(replay)?;
        self.params = replay.start.params.clone();
        self.start = sim.snapshot();
        self.scenario.name = replay.scenario.clone();
        self.sim = sim;
        self.restart();
        Ok(())
    }

    /// The run so far as CSV, regenerated at every sample by replaying it.
    pub fn csv(&self) -> Result<String, String> {
        let replay = self.replay();
        let mut sim = Self::replayed(&replay)?;
        let mut text = String::with_capacity(64 + 600 * self.sim.state().sample as usize);
        text.push_str(csv::HEADER);
        text.push('\n');
        while sim.state().sample < self.sim.state().sample {
            match sim.step_sample() {
                Ok(s) => {
                    text.push_str(&csv::row(s));
                    text.push('\n');
                }
                Err(e) => return Err(e.to_string()),
            }
        }
        Ok(text)
    }

    /// Steps as the speed asks for at wall time `now` (s), spending at most `budget`
    /// wall seconds measured by `clock`; returns the batch to send.
    pub fn tick(&mut self, now: f64, budget: f64, clock: &dyn Fn() -> f64) -> Reply {
        let began = clock();
        if self.running {
            let period = self.params.numerics.sample_period;
            let target = match self.speed {
                Speed::Times { multiple } => {
                    let (w0, s0) = *self.anchor.get_or_insert((now, self.sim.time()));
                    let target = s0 + (now - w0) * multiple;
                    if target - self.sim.time() > MAX_LAG * multiple.max(1.0) {
                        self.anchor = Some((now, self.sim.time()));
                        self.sim.time() + period
                    } else {
                        target
                    }
                }
                Speed::AsFastAsPossible => f64::INFINITY,
            };
            let mut stepped = 0u32;
            while self.sim.time() + 0.5 * period <= target {
                match self.sim.step_sample() {
                    Ok(s) => self.pending.push(*s),
                    Err(_) => {
                        self.running = false;
                        break;
                    }
                }
                stepped += 1;
                if stepped.is_multiple_of(32) && clock() - began > budget {
                    break;
                }
            }
        }
        self.history.push_back((now, self.sim.time(), self.sim.state().sample));
        while self.history.len() > 2 && now - self.history[1].0 >= SPEED_WINDOW {
            self.history.pop_front();
        }
        self.batch()
    }

    /// The samples since the last batch (decimated to [`MAX_BATCH`]) and the status.
    pub fn batch(&mut self) -> Reply {
        // The buffer keeps its capacity: a tick at full speed fills thousands of samples.
        let samples = decimate(&self.pending, MAX_BATCH);
        self.pending.clear();
        Reply::Batch { samples, status: Box::new(self.status()) }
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
            running: self.running,
            speed: self.speed,
            achieved,
            samples_per_second,
            scenario: self.scenario.name.clone(),
            settings,
            command: self.sim.state().shaper.command,
            limits: self.params.rate_limits_for(settings.payload),
            stopped: self.sim.stopped().cloned(),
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
