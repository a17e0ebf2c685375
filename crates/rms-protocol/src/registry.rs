//! The bundled scenarios (the report's runs of section 5) and training tasks (with their
//! reference flights), by name, and recorded flights of a task flown again.

use crate::replay::{Replay, ReplayError};

/// The report's scenarios, bundled: `(name, JSON text)` in figure order (the core holds
/// them, for every front that has the core alone).
pub use rms_core::scenario::BUNDLED as SCENARIOS;

/// The training tasks, bundled: `(name, task JSON, reference flight JSON)`.
pub const TASKS: [(&str, &str, &str); 7] = [
    (
        "joints",
        include_str!("../../../assets/tasks/joints.json"),
        include_str!("../../../assets/tasks/joints.flight.json"),
    ),
    (
        "berth",
        include_str!("../../../assets/tasks/berth.json"),
        include_str!("../../../assets/tasks/berth.flight.json"),
    ),
    (
        "waypoints",
        include_str!("../../../assets/tasks/waypoints.json"),
        include_str!("../../../assets/tasks/waypoints.flight.json"),
    ),
    (
        "keep_out",
        include_str!("../../../assets/tasks/keep_out.json"),
        include_str!("../../../assets/tasks/keep_out.flight.json"),
    ),
    (
        "fast",
        include_str!("../../../assets/tasks/fast.json"),
        include_str!("../../../assets/tasks/fast.flight.json"),
    ),
    (
        "drive_lost",
        include_str!("../../../assets/tasks/drive_lost.json"),
        include_str!("../../../assets/tasks/drive_lost.flight.json"),
    ),
    (
        "joint_lock",
        include_str!("../../../assets/tasks/joint_lock.json"),
        include_str!("../../../assets/tasks/joint_lock.flight.json"),
    ),
];

/// A bundled task by name.
pub fn task(name: &str) -> Option<rms_tasks::Task> {
    TASKS.iter().find(|(n, _, _)| *n == name).and_then(|(_, text, _)| rms_tasks::Task::from_json(text).ok())
}

/// A bundled task's reference flight, flown again and scored: the sheet, track and events
/// the reference pilot's flight gets.
pub fn reference(name: &str) -> Option<rms_tasks::Traced> {
    reference_tracer(name)?.finish().ok()
}

/// [`reference`] a slice at a time (under the scheme the reference flight was recorded
/// with, as every recorded flight is flown: [`replay_tracer`]).
pub fn reference_tracer(name: &str) -> Option<rms_tasks::Tracer> {
    let task = task(name)?;
    let (_, _, flight) = TASKS.iter().find(|(n, _, _)| *n == name)?;
    let flight: Replay = rms_core::json::from_str(flight).ok()?;
    replay_tracer(&task, &rms_core::Params::default(), &flight).ok()
}

/// Flies a recorded flight of `task` again and scores it, as the page scored it live: the
/// flight must start where the task does under `params`, and its events are applied at
/// their times (its hand-controller commands in place of the task's own). It is flown under
/// the numerical scheme it was recorded with (`numerics.scheme`; one recorded before the
/// scheme was written, under the fixed scheme: [`rms_core::Params::recorded`]), whatever
/// `params`' scheme: the same flight, to the bit. A
/// recording that holds fault events (the page's: every fault as it came, the task's own
/// included, and every clearing) has them applied as recorded, and the task's faults are
/// not scheduled or triggered again; one with none (a reference flight: operator inputs
/// only) gets the task's faults as the task schedules them.
pub fn trace_replay(
    task: &rms_tasks::Task,
    params: &rms_core::Params,
    flight: &Replay,
) -> Result<rms_tasks::Traced, FlightError> {
    Ok(replay_tracer(task, params, flight)?.finish()?)
}

/// [`trace_replay`] a slice at a time (the page flies flights again on its UI thread).
pub fn replay_tracer(
    task: &rms_tasks::Task,
    params: &rms_core::Params,
    flight: &Replay,
) -> Result<rms_tasks::Tracer, FlightError> {
    use rms_core::Action;
    flight.validate()?;
    let mut params = params.clone();
    params.numerics.scheme = flight.start.params.numerics.scheme;
    let params = &params;
    let mut sim = task.start(params)?;
    let ours = sim.snapshot();
    let mut theirs = flight.start.state.clone();
    theirs.pending = ours.state.pending.clone();
    if flight.scenario != task.name || theirs != ours.state || flight.start.params != ours.params {
        return Err(FlightError::Elsewhere { flight: flight.scenario.clone(), task: task.name.clone() });
    }
    // The flight holds the task's own commands as they went (those the operator took over
    // from were dropped).
    sim.cancel_scenario_commands();
    let recorded =
        flight.events.iter().any(|e| matches!(e.action, Action::Fault { .. } | Action::ClearFaults));
    if recorded {
        sim.cancel_pending_faults();
    }
    Ok(rms_tasks::Tracer::new(task, params, sim, &flight.events, !recorded)?)
}

/// A recorded flight that cannot be flown again for a task.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FlightError {
    /// The recording cannot be loaded.
    #[error(transparent)]
    Replay(#[from] ReplayError),
    /// It starts elsewhere than the task.
    #[error(
        "the flight (of `{flight}`) does not start where task `{task}` does: fly it from the task's start"
    )]
    Elsewhere {
        /// The recording's scenario.
        flight: String,
        /// The task's name.
        task: String,
    },
    /// The task's start, or the flight's run, failed.
    #[error(transparent)]
    Run(#[from] rms_core::SimError),
}

/// A bundled scenario by name.
pub fn scenario(name: &str) -> Option<rms_core::Scenario> {
    SCENARIOS.iter().find(|(n, _)| *n == name).and_then(|(_, text)| rms_core::Scenario::from_json(text).ok())
}
