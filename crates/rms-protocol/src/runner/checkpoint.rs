//! What a new runner needs to go on with a run another served.

use super::twin::TwinCheckpoint;
use crate::replay::Replay;
use crate::speed::Speed;
use rms_core::fault::Trigger;
use rms_core::{Event, Scenario, Snapshot};
use serde::{Deserialize, Serialize};

/// Where the run started from: what `Reset` and a new parameter set restart.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", content = "from", rename_all = "snake_case", deny_unknown_fields)]
pub(crate) enum Origin {
    /// A scenario, started afresh.
    Scenario(Box<Scenario>),
    /// A replay: its start state and its events.
    Replay(Box<Replay>),
    /// A training task.
    Task(Box<rms_tasks::Task>),
}

impl Origin {
    pub(crate) fn name(&self) -> &str {
        match self {
            Origin::Scenario(s) => &s.name,
            Origin::Replay(r) => &r.scenario,
            Origin::Task(t) => &t.name,
        }
    }
}

/// Everything a new runner needs to go on with a run another served: the run's origin
/// and start (for `Reset`, new parameters and exports), its state now with the events
/// applied so far, and how it was being run. Opaque to the UI, which only keeps the latest
/// one ([`crate::Command::Checkpoint`]) and hands it back ([`crate::Command::Restore`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    pub(crate) origin: Origin,
    pub(crate) start: Snapshot,
    pub(crate) now: Snapshot,
    pub(crate) applied: Vec<Event>,
    pub(crate) running: bool,
    pub(crate) speed: Speed,
    #[serde(default)]
    pub(crate) twin: Option<TwinCheckpoint>,
    #[serde(default)]
    pub(crate) monitor: Option<rms_tasks::Monitor>,
    #[serde(default)]
    pub(crate) armed: Vec<(Trigger, rms_core::Fault)>,
}

impl Checkpoint {
    /// The run's sample index at the checkpoint.
    pub fn sample(&self) -> u64 {
        self.now.state.sample
    }

    /// The run's simulated time at the checkpoint, s.
    pub fn time(&self) -> f64 {
        self.now.state.sample as f64 * self.now.params.numerics.sample_period
    }
}
