//! Flying a flight: one sample at a time ([`step_flight`], the loop the worker's runner,
//! the debrief and the pilot share), or a recorded flight flown again and scored, with the
//! end effector's track ([`trace_flight`], [`Tracer`]).

use crate::monitor::Monitor;
use crate::sheet::{Sheet, State};
use crate::spec::Task;
use rms_core::fault::{Fault, Trigger};
use rms_core::{Event, Params, SimError, Simulation, StopReason, Telemetry};

/// What one sample of a flight gave ([`step_flight`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Sampled {
    /// The sample, or why the run stopped.
    pub sample: Result<Telemetry, StopReason>,
    /// The faults that fell due at it (the task's conditional ones, then the armed ones
    /// whose trigger held), injected into the flight's simulation.
    pub fired: Vec<Fault>,
    /// The first of those that could not be injected.
    pub error: Option<SimError>,
}

/// One sample of a flight, the loop that the worker's runner, the debrief's tracer and the
/// reference pilot all run: steps `sim`; shows the sample (or the stop) to the task's
/// `monitor`, if any; fires the faults that fall due: the monitor's conditional ones (when
/// `task_faults`; a recording that holds them as they came passes `false`) and those of
/// `armed` whose trigger holds for the sample (taken off the list).
pub fn step_flight(
    sim: &mut Simulation,
    monitor: Option<&mut Monitor>,
    armed: &mut Vec<(Trigger, Fault)>,
    task_faults: bool,
) -> Sampled {
    let sample = sim.step_sample().copied();
    let mut fired = Vec::new();
    if let Some(m) = monitor {
        match &sample {
            Ok(s) => m.observe(s, sim.applied_events()),
            Err(reason) => m.stopped(&reason.to_string()),
        }
        let due = m.take_due();
        if task_faults {
            fired.extend(due);
        }
    }
    if let Ok(s) = &sample {
        armed.retain(|(when, fault)| {
            let fire = when.holds(s);
            if fire {
                fired.push(*fault);
            }
            !fire
        });
    }
    let mut error = None;
    for f in &fired {
        if let Err(e) = sim.inject(*f) {
            error.get_or_insert(e);
        }
    }
    Sampled { sample, fired, error }
}

/// Flies `sim` (a task's start, or a replay's) with `events` (operator commands and other
/// events at their times, as a recorded flight has them) until the task ends: passed,
/// failed, or timed out (after the last event the stick rests where it was left); returns
/// the sheet. Faults on a condition are injected as it is met.
pub fn score_flight(
    task: &Task,
    params: &Params,
    sim: Simulation,
    events: &[Event],
) -> Result<Sheet, SimError> {
    trace_flight(task, params, sim, events, true).map(|f| f.sheet)
}

/// A flight as [`score_flight`] flies it: its sheet, the end effector's track and the
/// flight's events.
#[derive(Debug, Clone, PartialEq)]
pub struct Traced {
    /// The sheet.
    pub sheet: Sheet,
    /// The end effector's track, `[t, x, y]` (s, m, m): the first sample, one about every
    /// [`Traced::EVERY`] s (a whole number of samples), and the last.
    pub track: Vec<[f64; 3]>,
    /// The events applied, at the times they took effect.
    pub events: Vec<Event>,
}

impl Traced {
    /// The track's spacing, s (rounded to whole samples).
    pub const EVERY: f64 = 0.1;
}

/// [`score_flight`], with the track and the events applied. With `triggers` false the
/// task's conditional faults are not injected as their conditions are met (a recording
/// that holds every fault as it came, see `rms_protocol::trace_replay`).
pub fn trace_flight(
    task: &Task,
    params: &Params,
    sim: Simulation,
    events: &[Event],
    triggers: bool,
) -> Result<Traced, SimError> {
    Tracer::new(task, params, sim, events, triggers)?.finish()
}

/// [`trace_flight`] a slice at a time, for a caller that must not wait for a whole flight
/// (the page's UI thread): the same sheet, track and events, to the bit.
#[derive(Debug, Clone)]
pub struct Tracer {
    sim: Simulation,
    monitor: Monitor,
    triggers: bool,
    /// The track's spacing in samples.
    every: u64,
    track: Vec<[f64; 3]>,
    /// The latest sample's point when it is not on the track yet.
    last: Option<[f64; 3]>,
    /// Set when an injection failed.
    failed: Option<SimError>,
}

impl Tracer {
    /// `sim` at the flight's start with `events` scheduled; see [`trace_flight`].
    pub fn new(
        task: &Task,
        params: &Params,
        mut sim: Simulation,
        events: &[Event],
        triggers: bool,
    ) -> Result<Self, SimError> {
        for e in events {
            sim.schedule(*e)?;
        }
        Ok(Self {
            sim,
            monitor: Monitor::new(task, params),
            triggers,
            every: (Traced::EVERY / params.numerics.sample_period).round().max(1.0) as u64,
            track: Vec::new(),
            last: None,
            failed: None,
        })
    }

    /// Flies at most `samples` more samples; the result once the flight has ended (and
    /// every call after).
    pub fn advance(&mut self, samples: u64) -> Option<Result<Traced, SimError>> {
        self.fly(samples);
        self.ended().then(|| self.result(self.track.clone()))
    }

    /// Flies the rest of the flight.
    pub fn finish(mut self) -> Result<Traced, SimError> {
        self.fly(u64::MAX);
        let track = std::mem::take(&mut self.track);
        self.result(track)
    }

    /// Whether the flight has ended (or could not go on).
    fn ended(&self) -> bool {
        self.failed.is_some() || self.monitor.sheet().state != State::Flying
    }

    /// Flies up to `samples` samples, fewer where the flight ends.
    fn fly(&mut self, samples: u64) {
        for _ in 0..samples {
            if self.ended() {
                break;
            }
            self.step();
        }
    }

    /// The ended flight: `track` is its track so far, the last point not yet on it.
    fn result(&self, mut track: Vec<[f64; 3]>) -> Result<Traced, SimError> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        track.extend(self.last);
        Ok(Traced { sheet: self.monitor.sheet().clone(), track, events: self.sim.applied_events().to_vec() })
    }

    fn step(&mut self) {
        let stepped = step_flight(&mut self.sim, Some(&mut self.monitor), &mut Vec::new(), self.triggers);
        if let Ok(s) = stepped.sample {
            let point = [s.t, s.pose[1], s.pose[2]];
            if self.track.is_empty() || self.sim.state().sample.is_multiple_of(self.every) {
                self.track.push(point);
                self.last = None;
            } else {
                self.last = Some(point);
            }
        }
        if let Some(e) = stepped.error {
            // The first failure, as the flight stops there.
            self.failed.get_or_insert(e);
        }
    }
}
