//! Where a flight stands, and its score sheet.

use rms_core::Fault;
use serde::{Deserialize, Serialize};

/// Where a flight stands.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "state", rename_all = "snake_case")]
pub enum State {
    /// Under way.
    Flying,
    /// The goal was met.
    Passed,
    /// A keep-out zone was entered, or the run stopped: why.
    Failed {
        /// Why.
        reason: String,
    },
    /// The time limit passed first.
    TimedOut,
}

impl State {
    /// `flying`, `passed`, `failed` or `timed_out`.
    pub fn name(&self) -> &'static str {
        match self {
            State::Flying => "flying",
            State::Passed => "passed",
            State::Failed { .. } => "failed",
            State::TimedOut => "timed_out",
        }
    }
}

/// The score sheet of a flight.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sheet {
    /// The task's name.
    pub name: String,
    /// Where the flight stands.
    pub state: State,
    /// Time flown, s.
    pub elapsed_s: f64,
    /// End-effector path length, m.
    pub path_m: f64,
    /// The straight line from the start through the goal's points, m.
    pub straight_m: f64,
    /// Peak uncommanded deviation: actual from commanded end-effector position, m.
    pub peak_uncommanded_m: f64,
    /// Time at the torque limit (any joint), s.
    pub torque_limit_s: f64,
    /// Time under rate-limit scaling, s.
    pub rate_limit_s: f64,
    /// Time inside keep-out zones, s.
    pub keep_out_s: f64,
    /// Final error: the largest over the goal's axes, in tolerances (for waypoints, the
    /// distance to the next point in radii; 0 once all are passed).
    pub final_error: f64,
    /// Hand-controller inputs (commands that changed the rates).
    pub inputs: u32,
    /// Share of the inputs that moved two or more axes at once.
    pub multi_axis: f64,
    /// Smoothness: the mean change of the commanded rates per input, as a share of the
    /// rate limit (lower is smoother).
    pub roughness: f64,
    /// Waypoints passed.
    pub waypoints: usize,
    /// Score, 0 to 100.
    pub score: f64,
    /// Grade: `A` to `D`, or `F`.
    pub grade: String,
    /// Faults applied, with their times (s).
    pub faults: Vec<(f64, Fault)>,
}
