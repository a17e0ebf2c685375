//! The messages: commands in (UI → worker), replies out (worker → UI), as JSON text.

use crate::replay::Replay;
use crate::runner::checkpoint::Checkpoint;
use crate::runner::twin::{ControllerChoice, TwinStatus};
use crate::speed::Speed;
use rms_core::params::RateLimitSet;
use rms_core::sweep::{Cell, Grid};
use rms_core::{ControlSettings, JsonError, OperatorCommand, Params, Scenario, StopReason, Telemetry};
use serde::{Deserialize, Serialize};

/// A command to the worker.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Command {
    /// The hand controller moved.
    Operator {
        /// The new hand-controller command.
        command: OperatorCommand,
    },
    /// Controller, gains, filter, fidelity, torque limit or payload changed.
    Settings {
        /// The new settings, every field given: a partial set is rejected (nothing is
        /// filled in from defaults; send the status's settings with the change made).
        settings: ControlSettings,
    },
    /// Load a scenario: it sets everything and restarts from its initial state.
    Scenario {
        /// The scenario.
        scenario: Box<Scenario>,
    },
    /// Load a training task: its setup, its faults, and a monitor that scores the flight
    /// on every sample (the status's `task`); the run pauses when the task ends.
    Task {
        /// The task.
        task: Box<rms_tasks::Task>,
    },
    /// Replace the parameter set and restart the current scenario.
    Params {
        /// The parameter set.
        params: Box<Params>,
    },
    /// Run (paced at the speed).
    Run,
    /// Pause.
    Pause,
    /// Pause and step this many controller samples (at most [`crate::MAX_STEP`]; the
    /// next batch holds at most [`crate::MAX_BATCH`] of them, evenly spread, the last
    /// one included).
    Step {
        /// Number of 8.75 ms samples.
        samples: u32,
    },
    /// Restart the current scenario from its initial state.
    Reset,
    /// Change the speed.
    Speed {
        /// The new speed.
        speed: Speed,
    },
    /// Ask for the run as CSV (the columns of `rmsim run`), regenerated exactly by replay.
    ExportCsv,
    /// Ask for the run's replay file.
    ExportReplay,
    /// Ask for the run's recording (the replay, as data: for a what-if re-run, not a file).
    Recording,
    /// Load a replay file and run it from its start.
    Replay {
        /// The recording.
        replay: Box<Replay>,
    },
    /// Ask for a [`Checkpoint`] of the run: what a new worker needs to go on with it if
    /// this one dies.
    Checkpoint,
    /// Go on with a run another worker was serving: restore `checkpoint`, apply each
    /// logged command at the sample at which the other worker applied it, step to sample
    /// `until` (the latest the UI received, if it received any after the last command),
    /// and continue from there. The result has the bits of the uninterrupted run. Refused
    /// as a whole, changing nothing, if any part does not hold.
    Restore {
        /// The run at the last checkpoint.
        checkpoint: Box<Checkpoint>,
        /// The commands applied since, in order, each with its sample.
        log: Vec<Logged>,
        /// The sample to step to after the log.
        until: Option<u64>,
    },
    /// Run cells of a gain sweep (a pool worker's work; the run is not touched): each cell
    /// is the grid's scenario with its gains, run to its duration and measured.
    Sweep {
        /// The grid.
        grid: Box<Grid>,
        /// The cells to run, by index (at most [`crate::MAX_SWEEP_CELLS`]).
        cells: Vec<u32>,
    },
    /// Inject a fault or training condition from the next sample on (`None`: clear every
    /// fault); the twin of a comparison gets it too.
    Fault {
        /// The fault.
        fault: Option<rms_core::Fault>,
        /// When, s of simulated time (default: now; a time past comes at the next sample).
        #[serde(default)]
        at: Option<f64>,
    },
    /// Arm a fault to come when a condition is first met (checked on every sample).
    FaultWhen {
        /// The condition.
        when: Trigger,
        /// The fault.
        fault: rms_core::Fault,
    },
    /// Compare the run, side by side, with a second controller setting: both restart from
    /// the run's start and step in lockstep on the same operator input, the second with
    /// its own controller and gains (its other settings follow the run's). `None` ends the
    /// comparison (the run goes on).
    Compare {
        /// The second controller and its gains.
        with: Option<ControllerChoice>,
    },
    /// Tune the modified controller's gains (a pool worker's work; the run is not
    /// touched): [`rms_core::tune`], the scenarios one after another.
    Tune {
        /// What to tune on.
        spec: Box<rms_core::tune::Spec>,
    },
}

/// When an armed fault comes ([`Command::FaultWhen`]): the core's trigger.
pub use rms_core::fault::Trigger;

/// A command as a worker applied it: at which controller sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Logged {
    /// The run's sample index when the command was applied (the acknowledgement's).
    pub sample: u64,
    /// The command.
    pub command: Command,
}

impl Command {
    /// Whether the command changes the run (its state, settings, pacing or origin), so that
    /// a restored run must apply it again; exports, recordings and checkpoints do not.
    pub fn changes_run(&self) -> bool {
        !matches!(self, Command::ExportCsv | Command::ExportReplay | Command::Recording | Command::Checkpoint)
    }
}

/// The worker's status, sent with every batch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Status {
    /// Simulated time in s.
    pub t: f64,
    /// Index of the next controller sample (`t` over the sample period).
    #[serde(default)]
    pub sample: u64,
    /// Running (not paused).
    pub running: bool,
    /// The speed chosen.
    pub speed: Speed,
    /// The multiple of real time achieved over the last second of wall time.
    pub achieved: f64,
    /// Controller samples stepped per wall second, over the last second.
    pub samples_per_second: f64,
    /// Scenario the run started from.
    pub scenario: String,
    /// The settings in force.
    pub settings: ControlSettings,
    /// The hand-controller command in force.
    pub command: OperatorCommand,
    /// The rate limits in force (they follow the payload).
    pub limits: RateLimitSet,
    /// Set once the run has stopped, with the reason.
    pub stopped: Option<StopReason>,
    /// The faults in force.
    #[serde(default)]
    pub faults: Vec<rms_core::Fault>,
    /// Faults armed to come when their conditions are met, as `(condition, fault)` labels.
    #[serde(default)]
    pub armed: Vec<String>,
    /// A task's score sheet so far, when the run is a task's ([`Command::Task`]).
    #[serde(default)]
    pub task: Option<rms_tasks::Sheet>,
    /// The second run, when the run is compared side by side ([`Command::Compare`]).
    #[serde(default)]
    pub twin: Option<TwinStatus>,
}

/// A reply from the worker.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Reply {
    /// Telemetry since the last batch (every sample, or evenly decimated at high speed;
    /// the last sample stepped is always included), and the status.
    Batch {
        /// Samples in time order.
        samples: Vec<Telemetry>,
        /// The side-by-side second run's samples at the same times (empty when not
        /// comparing).
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        twin: Vec<Telemetry>,
        /// Status after the last sample.
        status: Box<Status>,
    },
    /// The run as CSV text.
    Csv {
        /// The CSV text.
        text: String,
    },
    /// The run's replay file as JSON text.
    Replay {
        /// The JSON text.
        text: String,
    },
    /// The run's recording, as asked for by [`Command::Recording`].
    Recording {
        /// The recording.
        replay: Box<Replay>,
    },
    /// A command was rejected; nothing changed.
    Error {
        /// What was wrong.
        message: String,
    },
    /// The run's checkpoint, as asked for by [`Command::Checkpoint`].
    Checkpoint {
        /// The checkpoint.
        checkpoint: Box<Checkpoint>,
    },
    /// The cells of a [`Command::Sweep`], in the order asked.
    Cells {
        /// `(index, result)` per cell.
        cells: Vec<(u32, Cell)>,
    },
    /// One evaluation of a [`Command::Tune`] under way, sent as it is made by a runner
    /// served with a progress sink ([`crate::Runner::serve_text_streaming`]); the steps
    /// come in the order of the final [`rms_core::tune::Tuned::path`].
    TuneStep {
        /// The gains tried and their cost.
        step: rms_core::tune::Step,
    },
    /// What a [`Command::Tune`] found.
    Tuned {
        /// The result, with the path of every evaluation.
        tuned: Box<rms_core::tune::Tuned>,
    },
    /// The last reply to every command served by [`crate::Runner::serve_text`]: the
    /// sample at which it was applied (before it took effect), and whether it was. A UI
    /// logs the accepted ones to restore the run exactly in a new worker.
    Applied {
        /// The run's sample index when the command came.
        sample: u64,
        /// Accepted (`false`: rejected, with an error reply before this one).
        accepted: bool,
    },
}

/// Parses a command, with an error a person can act on: it names the field's path
/// (`params.servo.n: invalid type: …`).
pub fn parse_command(text: &str) -> Result<Command, MessageError> {
    let value: serde_json::Value = rms_core::json::from_str(text).map_err(MessageError::Command)?;
    serde_json::from_value(value.clone()).map_err(|e| {
        MessageError::Command(locate(&value).unwrap_or(JsonError { path: None, message: e.to_string() }))
    })
}

/// A message that is not one of the protocol's.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MessageError {
    /// Not a command: where and why.
    #[error("malformed command: {0}")]
    Command(JsonError),
    /// Not a reply: where and why.
    #[error("malformed reply: {0}")]
    Reply(JsonError),
}

/// Where a command's payload fails to parse, with the path: the command's tag makes serde
/// read the payload through a buffer that loses the path, so the payload is parsed again
/// on its own.
fn locate(value: &serde_json::Value) -> Option<JsonError> {
    fn at<T: serde::de::DeserializeOwned>(key: &str, v: &serde_json::Value) -> Option<JsonError> {
        let text = v.get(key)?.to_string();
        let e = rms_core::json::from_str::<T>(&text).err()?;
        let path = match e.path {
            Some(inner) => format!("{key}.{inner}"),
            None => key.to_string(),
        };
        Some(JsonError { path: Some(path), ..e })
    }
    match value.get("type")?.as_str()? {
        "operator" => at::<OperatorCommand>("command", value),
        "settings" => at::<ControlSettings>("settings", value),
        "scenario" => at::<Scenario>("scenario", value),
        "params" => at::<Params>("params", value),
        "speed" => at::<Speed>("speed", value),
        "replay" => at::<Replay>("replay", value),
        "restore" => at::<Checkpoint>("checkpoint", value).or_else(|| at::<Vec<Logged>>("log", value)),
        "sweep" => at::<Grid>("grid", value),
        "tune" => at::<rms_core::tune::Spec>("spec", value),
        "fault" => at::<Option<rms_core::Fault>>("fault", value),
        "task" => at::<rms_tasks::Task>("task", value),
        "fault_when" => at::<Trigger>("when", value).or_else(|| at::<rms_core::Fault>("fault", value)),
        _ => None,
    }
}

/// Parses a reply.
pub fn parse_reply(text: &str) -> Result<Reply, MessageError> {
    rms_core::json::from_str(text).map_err(MessageError::Reply)
}

/// A message as JSON text.
pub fn to_json<T: Serialize>(message: &T) -> String {
    // Serialising these types cannot fail: no maps with non-string keys, no custom errors.
    serde_json::to_string(message).unwrap_or_else(|e| format!("{{\"type\":\"error\",\"message\":\"{e}\"}}"))
}
