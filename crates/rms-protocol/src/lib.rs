//! The protocol between the simulator's UI and the worker that steps the core: typed
//! messages as JSON over `postMessage` (or a channel natively), and the [`Runner`] that
//! serves them. The UI never steps the simulation; it sends [`Command`]s and draws the
//! [`Reply::Batch`]es it receives.

mod message;
mod registry;
mod replay;
mod runner;
mod speed;

pub use message::{
    Command, Logged, MessageError, Reply, Status, Trigger, parse_command, parse_reply, to_json,
};
pub use registry::{
    FlightError, SCENARIOS, TASKS, reference, reference_tracer, replay_tracer, scenario, task, trace_replay,
};
pub use replay::{Replay, ReplayError};
pub use runner::checkpoint::Checkpoint;
pub use runner::twin::{ControllerChoice, TwinStatus};
pub use runner::{MAX_ARMED, MAX_BATCH, MAX_RESTORE, MAX_STEP, MAX_SWEEP_CELLS, Runner, decimate};
pub use speed::{Speed, SpeedError};

/// The text that makes a worker panic on purpose, to test that the UI recovers: a test
/// hook (the page's `window.rmsCrashWorker("panic")`), not a command.
pub const PANIC_FOR_TEST: &str = "crash-test:panic";

/// The text that turns a worker into a pool worker: it stops stepping its own run and
/// only serves commands ([`Command::Sweep`] cells), so it costs nothing while idle.
pub const POOL_MODE: &str = "pool";
