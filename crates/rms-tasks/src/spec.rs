//! A training task as its file says it: the setup (a scenario with no command of its own:
//! the trainee flies), the goal with its tolerances, keep-out zones, faults scheduled by
//! the task, the time limit, and how the flight is scored.

use rms_core::fault::Scheduled;
use rms_core::range::{OutOfRange, Range};
use rms_core::zone::Zone;
use rms_core::{Action, Event, Params, Scenario, Simulation};
use rms_core::{Invalid, JsonError, SimError};
use serde::{Deserialize, Serialize};

/// What the trainee must do.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Goal {
    /// Drive the joints that have a target to it (rad), within `tolerance` rad, and hold
    /// them there for `hold` s.
    Joints {
        /// Target link angles in rad; `null` for a joint left free.
        target: [Option<f64>; 3],
        /// Tolerance in rad.
        tolerance: f64,
        /// Time to hold within it, s.
        hold: f64,
    },
    /// Bring the end effector (the payload's grapple when loaded) to a pose `[θ, x, y]`
    /// (rad, m, m) within `tolerance` per axis, and hold it still there for `hold` s
    /// (still: end-effector speed under 1 cm/s and θ̇ under 0.1°/s).
    Pose {
        /// Target pose `[θ, x, y]` in rad, m, m.
        target: [f64; 3],
        /// Tolerances `[θ, x, y]` in rad, m, m.
        tolerance: [f64; 3],
        /// Time to hold still within them, s.
        hold: f64,
    },
    /// Fly the end effector through the points `[x, y]` (m) in order, each within
    /// `radius` m.
    Waypoints {
        /// The points, m.
        points: Vec<[f64; 2]>,
        /// Radius of each, m.
        radius: f64,
    },
}

/// Points taken off the 100 a flight starts with, per unit of each measure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Weights {
    /// Per second beyond the par time.
    pub time: f64,
    /// Per unit of the path length over the straight line, beyond 1.
    pub path: f64,
    /// Per metre of the peak uncommanded deviation (actual from commanded end-effector
    /// position).
    pub uncommanded: f64,
    /// Per second at the torque limit.
    pub torque_limit: f64,
    /// Per second under rate-limit scaling.
    pub rate_limit: f64,
    /// Per hand-controller input beyond the par number.
    pub inputs: f64,
    /// Per tolerance of the final error (the largest over the goal's axes, in tolerances).
    pub final_error: f64,
}

/// How a flight is scored and graded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scoring {
    /// The time a good flight takes, s.
    pub par_time: f64,
    /// The inputs a good flight takes.
    pub par_inputs: u32,
    /// The weights.
    pub weights: Weights,
    /// Least scores for grades A, B, C and D, descending; below D (or not passed) is F.
    pub grades: [f64; 4],
}

/// A training task, as in `assets/tasks/NAME.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Task {
    /// Short name, the file's stem.
    pub name: String,
    /// Title.
    pub title: String,
    /// What to do, for the trainee.
    pub brief: String,
    /// A hint shown while flying.
    pub hint: String,
    /// The setup: controller, gains, payload, start configuration; its duration is the
    /// time limit, and its command must be zero (the trainee flies).
    pub setup: Scenario,
    /// The goal.
    pub goal: Goal,
    /// Keep-out zones (none by default).
    #[serde(default)]
    pub keep_out: Vec<Zone>,
    /// Faults the task schedules (none by default): at a time, when a condition is first
    /// met, or (neither) from the start.
    #[serde(default)]
    pub faults: Vec<Scheduled>,
    /// The reference pilot's route: end-effector points `[x, y]` (m) it flies through, in
    /// order, before the goal (around keep-out zones). A trainee may fly any route.
    #[serde(default)]
    pub route: Vec<[f64; 2]>,
    /// Scoring.
    pub scoring: Scoring,
}

/// A task the tasks crate refuses, or one whose start cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TaskError {
    /// Text that is not JSON of a task.
    #[error("invalid task: {0}")]
    Json(JsonError),
    /// The setup is not a valid scenario.
    #[error(transparent)]
    Setup(#[from] Invalid),
    /// A number outside its range.
    #[error("task {0}")]
    Range(OutOfRange),
    /// A setup that commands the arm: the trainee flies.
    #[error("task `setup.command.level` must be 0: the trainee flies")]
    Commanded,
    /// A joint goal with no target.
    #[error("task `goal.target`: at least one joint needs a target")]
    NoTarget,
    /// A waypoint goal with no point, or more than 100.
    #[error("task `goal.points`: 1 to 100 points")]
    Points,
    /// A fault the task schedules that is not valid.
    #[error("task faults[{index}]: {error}")]
    Fault {
        /// Its place in `faults`.
        index: usize,
        /// What is wrong with it.
        error: Invalid,
    },
    /// Grade thresholds not in `[0, 100]` and descending.
    #[error("task `scoring.grades`: four scores in [0, 100], descending (A, B, C, D)")]
    Grades,
    /// The task's start cannot be made under the parameters, or one of its faults cannot
    /// be scheduled (the runner's check of a task, from [`Task::start`]'s error).
    #[error(transparent)]
    Start(#[from] SimError),
}

impl Task {
    /// Parses and validates a task file.
    pub fn from_json(text: &str) -> Result<Self, TaskError> {
        let t: Task = rms_core::json::from_str(text).map_err(TaskError::Json)?;
        t.validate()?;
        Ok(t)
    }

    /// The time limit, s.
    pub fn time_limit(&self) -> f64 {
        self.setup.duration
    }

    /// Checks every number, as scenarios are checked.
    pub fn validate(&self) -> Result<(), TaskError> {
        self.setup.validate()?;
        let task = TaskError::Range;
        if self.setup.command.level != 0.0 {
            return Err(TaskError::Commanded);
        }
        let m = Range::new(-100.0, 100.0, "m");
        let rad = Range::new(-10.0, 10.0, "rad");
        let hold = Range::new(0.0, 1e3, "s");
        match &self.goal {
            Goal::Joints { target, tolerance, hold: h } => {
                if target.iter().all(Option::is_none) {
                    return Err(TaskError::NoTarget);
                }
                for (i, t) in target.iter().enumerate() {
                    if let Some(t) = t {
                        rad.check(format!("goal.target[{i}]"), *t).map_err(task)?;
                    }
                }
                Range::new(1e-5, 1.0, "rad").check("goal.tolerance", *tolerance).map_err(task)?;
                hold.check("goal.hold", *h).map_err(task)?;
            }
            Goal::Pose { target, tolerance, hold: h } => {
                rad.check("goal.target[0]", target[0]).map_err(task)?;
                m.check("goal.target[1]", target[1]).map_err(task)?;
                m.check("goal.target[2]", target[2]).map_err(task)?;
                Range::new(1e-5, 4.0, "rad").check("goal.tolerance[0]", tolerance[0]).map_err(task)?;
                for (i, t) in tolerance.iter().enumerate().skip(1) {
                    Range::new(1e-4, 10.0, "m").check(format!("goal.tolerance[{i}]"), *t).map_err(task)?;
                }
                hold.check("goal.hold", *h).map_err(task)?;
            }
            Goal::Waypoints { points, radius } => {
                if points.is_empty() || points.len() > 100 {
                    return Err(TaskError::Points);
                }
                for (i, p) in points.iter().enumerate() {
                    m.check(format!("goal.points[{i}][0]"), p[0]).map_err(task)?;
                    m.check(format!("goal.points[{i}][1]"), p[1]).map_err(task)?;
                }
                Range::new(1e-3, 10.0, "m").check("goal.radius", *radius).map_err(task)?;
            }
        }
        for (i, z) in self.keep_out.iter().enumerate() {
            z.validate(&format!("zone {i}")).map_err(task)?;
        }
        for (i, p) in self.route.iter().enumerate() {
            m.check(format!("route[{i}][0]"), p[0]).map_err(task)?;
            m.check(format!("route[{i}][1]"), p[1]).map_err(task)?;
        }
        for (i, f) in self.faults.iter().enumerate() {
            f.validate(self.time_limit()).map_err(|error| TaskError::Fault { index: i, error })?;
        }
        let s = &self.scoring;
        Range::new(0.1, 1e5, "s").check("scoring.par_time", s.par_time).map_err(task)?;
        let w = s.weights;
        for (name, v) in [
            ("time", w.time),
            ("path", w.path),
            ("uncommanded", w.uncommanded),
            ("torque_limit", w.torque_limit),
            ("rate_limit", w.rate_limit),
            ("inputs", w.inputs),
            ("final_error", w.final_error),
        ] {
            Range::new(0.0, 1e4, "").check(format!("scoring.weights.{name}"), v).map_err(task)?;
        }
        if !s.grades.windows(2).all(|g| g[0] >= g[1]) || s.grades.iter().any(|g| !(0.0..=100.0).contains(g)) {
            return Err(TaskError::Grades);
        }
        Ok(())
    }

    /// The simulation of the task's start, its timed faults scheduled.
    pub fn start(&self, params: &Params) -> Result<Simulation, SimError> {
        let mut sim = Simulation::new(params.clone(), &self.setup)?;
        for f in &self.faults {
            if let Some(at) = f.at.or(f.when.is_none().then_some(0.0)) {
                sim.schedule(Event { at, action: Action::Fault { fault: f.fault } })?;
            }
        }
        Ok(sim)
    }
}
