//! A recorded run, and how a simulation starts from one.

use rms_core::{Event, OutOfRange, SimError, Simulation, Snapshot, StopReason};
use serde::{Deserialize, Serialize};

/// A recorded run: its starting state and every event applied, in order. Replaying it
/// gives the same bits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Replay {
    /// Format tag, `rms-replay-3`. Version 2 added fault events; version 3 `scenario`
    /// events, the scenario's own commands still to come, which a command of the operator
    /// drops (earlier versions have them as `operator` events). Files of versions 1 and 2
    /// read as they did.
    pub format: String,
    /// Scenario name the run started from.
    pub scenario: String,
    /// The state at the start (no pending events).
    pub start: Snapshot,
    /// The events: every one applied, with the time it took effect, then those still due
    /// at the end.
    pub events: Vec<Event>,
    /// Simulated time at the end of the recording in s.
    pub end: f64,
}

/// A replay that cannot be loaded, or whose run cannot be stepped again.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReplayError {
    /// A format tag this version does not read.
    #[error("replay format `{format}` is not `{}`", Replay::FORMAT)]
    Format {
        /// The tag given.
        format: String,
    },
    /// An end time beyond the longest run.
    #[error("replay {0}")]
    End(OutOfRange),
    /// A start state that cannot be restored.
    #[error("replay: {0}")]
    Start(SimError),
    /// An event that cannot be scheduled.
    #[error("replay event {index}: {error}")]
    Event {
        /// Its place in `events`.
        index: usize,
        /// Why.
        error: SimError,
    },
    /// The replayed run stopped before the run it replays.
    #[error(transparent)]
    Stopped(StopReason),
}

impl Replay {
    /// The format tag of this version.
    pub const FORMAT: &'static str = "rms-replay-3";
    /// The format tags read (this one and the earlier).
    pub const READS: [&'static str; 3] = ["rms-replay-1", "rms-replay-2", "rms-replay-3"];

    /// Checks the replay as the runner will before loading it: format, parameters, state,
    /// settings, commands and times. A UI calls it before it changes anything of its own.
    pub fn validate(&self) -> Result<(), ReplayError> {
        self.simulation().map(|_| ())
    }

    /// The simulation at the replay's start, its events scheduled: the replay gets the
    /// checks a scenario gets (parameters, state, settings, commands, times).
    pub fn simulation(&self) -> Result<Simulation, ReplayError> {
        if !Replay::READS.contains(&self.format.as_str()) {
            return Err(ReplayError::Format { format: self.format.clone() });
        }
        let longest = rms_core::sim::MAX_SAMPLES as f64 * self.start.params.numerics.sample_period;
        rms_core::Range::new(0.0, longest, "s").check("end", self.end).map_err(ReplayError::End)?;
        let mut sim = Simulation::from_snapshot(self.start.clone()).map_err(ReplayError::Start)?;
        for (index, e) in self.events.iter().enumerate() {
            sim.schedule(*e).map_err(|error| ReplayError::Event { index, error })?;
        }
        Ok(sim)
    }
}
