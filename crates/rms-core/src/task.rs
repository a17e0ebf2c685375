//! Operator-training tasks: a setup (a scenario with no command of its own: the trainee
//! flies), a goal with tolerances, keep-out zones, faults scheduled by the task, a time
//! limit and scoring. A [`Monitor`] watches a run sample by sample and keeps the score
//! sheet; the same monitor scores a flight headlessly (`rmsim task`) and, in the worker,
//! live. `docs/TRAINING.md` says how a score and a grade are computed.

use crate::fault::Trigger;
use crate::fault::{Fault, Scheduled};
use crate::kinematics::joint_positions;
use crate::math::hypot;
use crate::range::Range;
pub use crate::zone::Zone;
use crate::{
    Action, CommandMode, Event, OperatorCommand, Params, Scenario, SimError, Simulation, StopReason,
    Telemetry,
};
use nalgebra::Vector3;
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

impl Task {
    /// Parses and validates a task file.
    pub fn from_json(text: &str) -> Result<Self, String> {
        let t: Task = crate::json::from_str(text).map_err(|e| format!("invalid task: {e}"))?;
        t.validate()?;
        Ok(t)
    }

    /// The time limit, s.
    pub fn time_limit(&self) -> f64 {
        self.setup.duration
    }

    /// Checks every number, as scenarios are checked.
    pub fn validate(&self) -> Result<(), String> {
        self.setup.validate()?;
        let task = |e: crate::range::OutOfRange| format!("task {e}");
        if self.setup.command.level != 0.0 {
            return Err("task `setup.command.level` must be 0: the trainee flies".into());
        }
        let m = Range::new(-100.0, 100.0, "m");
        let rad = Range::new(-10.0, 10.0, "rad");
        let hold = Range::new(0.0, 1e3, "s");
        match &self.goal {
            Goal::Joints { target, tolerance, hold: h } => {
                if target.iter().all(Option::is_none) {
                    return Err("task `goal.target`: at least one joint needs a target".into());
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
                    return Err("task `goal.points`: 1 to 100 points".into());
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
            f.validate(self.time_limit()).map_err(|e| format!("task faults[{i}]: {e}"))?;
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
            return Err("task `scoring.grades`: four scores in [0, 100], descending (A, B, C, D)".into());
        }
        Ok(())
    }

    /// The simulation of the task's start, its timed faults scheduled.
    pub fn start(&self, params: &Params) -> Result<Simulation, String> {
        let mut sim = Simulation::new(params.clone(), &self.setup).map_err(|e| e.to_string())?;
        for f in &self.faults {
            if let Some(at) = f.at.or(f.when.is_none().then_some(0.0)) {
                sim.schedule(Event { at, action: Action::Fault { fault: f.fault } })
                    .map_err(|e| e.to_string())?;
            }
        }
        Ok(sim)
    }
}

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

/// Watches a flight sample by sample (serializable: a checkpoint of the run carries it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Monitor {
    task: Task,
    params: Params,
    sheet: Sheet,
    start: Option<[f64; 2]>,
    last: Option<[f64; 2]>,
    /// Since when the goal has held, s.
    holding_since: Option<f64>,
    /// Applied events seen so far.
    seen: usize,
    last_rates: [f64; 3],
    multi: u32,
    change: f64,
    /// Conditional faults not yet triggered.
    armed: Vec<bool>,
    /// Faults the monitor wants injected now (their conditions met).
    due: Vec<Fault>,
}

impl Monitor {
    /// A monitor of a flight of `task` under `params`.
    pub fn new(task: &Task, params: &Params) -> Self {
        Self {
            sheet: Sheet {
                name: task.name.clone(),
                state: State::Flying,
                elapsed_s: 0.0,
                path_m: 0.0,
                straight_m: 0.0,
                peak_uncommanded_m: 0.0,
                torque_limit_s: 0.0,
                rate_limit_s: 0.0,
                keep_out_s: 0.0,
                final_error: 0.0,
                inputs: 0,
                multi_axis: 0.0,
                roughness: 0.0,
                waypoints: 0,
                score: 0.0,
                grade: "F".into(),
                faults: Vec::new(),
            },
            armed: task.faults.iter().map(|f| f.when.is_some()).collect(),
            task: task.clone(),
            params: params.clone(),
            start: None,
            last: None,
            holding_since: None,
            seen: 0,
            last_rates: [0.0; 3],
            multi: 0,
            change: 0.0,
            due: Vec::new(),
        }
    }

    /// The task watched.
    pub fn task(&self) -> &Task {
        &self.task
    }

    /// Whether this monitor (restored from a checkpoint) watches `task` under `params`,
    /// consistently: a monitor that came as a message is checked before it is used.
    pub fn fits(&self, task: &Task, params: &Params) -> bool {
        self.task == *task && self.params == *params && self.armed.len() == task.faults.len()
    }

    /// The sheet so far (the score as if the flight ended now).
    pub fn sheet(&self) -> &Sheet {
        &self.sheet
    }

    /// The task's conditional faults will not come (the faults were cleared).
    pub fn disarm(&mut self) {
        self.armed.iter_mut().for_each(|a| *a = false);
        self.due.clear();
    }

    /// Faults whose conditions were met, to inject now (taken).
    pub fn take_due(&mut self) -> Vec<Fault> {
        std::mem::take(&mut self.due)
    }

    /// Points that must stay out of the keep-out zones: the end effector and, loaded, the
    /// payload's four corners (m); the first `n` of the array returned.
    fn checked_points(&self, s: &Telemetry) -> ([[f64; 2]; 5], usize) {
        let mut out = [[s.pose[1], s.pose[2]]; 5];
        if !self.task.setup.payload {
            return (out, 1);
        }
        let q = Vector3::from(s.ql);
        let ee = joint_positions(&q, &self.params.arm.lengths)[2];
        let phi = s.ql[0] + s.ql[1] + s.ql[2];
        let (sn, c) = crate::math::sin_cos(phi);
        let d = self.params.payload.diameter;
        let centre = [ee[0] + 0.5 * d * c, ee[1] + 0.5 * d * sn];
        let (a, b) = (0.5 * d, 0.5 * self.params.payload.length);
        for (corner, (i, k)) in out[1..].iter_mut().zip([(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)])
        {
            *corner = [centre[0] + i * a * c - k * b * sn, centre[1] + i * a * sn + k * b * c];
        }
        (out, 5)
    }

    /// Takes one sample and the run's applied events (its whole log; new ones are counted
    /// as inputs or faults).
    pub fn observe(&mut self, s: &Telemetry, applied: &[Event]) {
        let period = self.params.numerics.sample_period;
        for e in applied.iter().skip(self.seen) {
            match e.action {
                Action::Operator { command } => self.input(&command),
                Action::Fault { fault } => self.sheet.faults.push((e.at, fault)),
                _ => {}
            }
        }
        self.seen = applied.len();
        if self.sheet.state != State::Flying {
            return;
        }
        let p = [s.pose[1], s.pose[2]];
        let start = *self.start.get_or_insert(p);
        if let Some(last) = self.last {
            self.sheet.path_m += hypot(p[0] - last[0], p[1] - last[1]);
        }
        self.last = Some(p);
        self.sheet.elapsed_s = s.t;
        self.sheet.straight_m = self.straight(start);
        let dev = hypot(s.pose[1] - s.pose_ref[1], s.pose[2] - s.pose_ref[2]);
        self.sheet.peak_uncommanded_m = self.sheet.peak_uncommanded_m.max(dev);
        if s.torque_saturated.iter().any(|&b| b) {
            self.sheet.torque_limit_s += period;
        }
        if s.cartesian_scale > 1.0 || s.joint_scale > 1.0 {
            self.sheet.rate_limit_s += period;
        }
        for (k, f) in self.task.faults.iter().enumerate() {
            if self.armed[k] && f.when.is_some_and(|w| w.holds(s)) {
                self.armed[k] = false;
                self.due.push(f.fault);
            }
        }
        let (points, n) = self.checked_points(s);
        if let Some(i) = self.task.keep_out.iter().position(|z| points[..n].iter().any(|p| z.contains(*p))) {
            self.sheet.keep_out_s += period;
            self.sheet.state =
                State::Failed { reason: format!("entered keep-out zone {} at t = {:.2} s", i + 1, s.t) };
        } else {
            self.goal(s);
        }
        if self.sheet.state == State::Flying && s.t + 0.5 * period >= self.task.time_limit() {
            self.sheet.state = State::TimedOut;
        }
        self.score();
    }

    /// The run stopped (diverged): the flight failed.
    pub fn stopped(&mut self, reason: &str) {
        if self.sheet.state == State::Flying {
            self.sheet.state = State::Failed { reason: format!("the run stopped: {reason}") };
            self.score();
        }
    }

    fn input(&mut self, c: &OperatorCommand) {
        if c.rates == self.last_rates {
            return;
        }
        let limits = self.params.rate_limits_for(self.task.setup.payload);
        let limit = match c.mode {
            CommandMode::Cartesian => [limits.theta_dot, limits.x_dot, limits.y_dot],
            CommandMode::Joint => [limits.joint; 3],
        };
        let change =
            (0..3).map(|i| (c.rates[i] - self.last_rates[i]).abs() / limit[i].max(1e-12)).fold(0.0, f64::max);
        self.change += change;
        self.sheet.inputs += 1;
        if c.rates.iter().filter(|r| **r != 0.0).count() >= 2 {
            self.multi += 1;
        }
        self.sheet.multi_axis = f64::from(self.multi) / f64::from(self.sheet.inputs);
        self.sheet.roughness = self.change / f64::from(self.sheet.inputs);
        self.last_rates = c.rates;
    }

    fn straight(&self, start: [f64; 2]) -> f64 {
        match &self.task.goal {
            Goal::Pose { target, .. } => hypot(target[1] - start[0], target[2] - start[1]),
            Goal::Waypoints { points, .. } => {
                let mut d = 0.0;
                let mut at = start;
                for p in points {
                    d += hypot(p[0] - at[0], p[1] - at[1]);
                    at = *p;
                }
                d
            }
            // A joint move's end-effector line is not straight: the path itself is par.
            Goal::Joints { .. } => self.sheet.path_m,
        }
    }

    fn goal(&mut self, s: &Telemetry) {
        let (within, hold, error) = match &self.task.goal {
            Goal::Joints { target, tolerance, hold } => {
                let e = (0..3)
                    .filter_map(|j| target[j].map(|t| (s.ql[j] - t).abs() / tolerance))
                    .fold(0.0, f64::max);
                (e <= 1.0, *hold, e)
            }
            Goal::Pose { target, tolerance, hold } => {
                let e = (0..3).map(|i| (s.pose[i] - target[i]).abs() / tolerance[i]).fold(0.0, f64::max);
                let still = hypot(s.pose_rate[1], s.pose_rate[2]) < 0.01
                    && s.pose_rate[0].abs() < 0.1f64.to_radians();
                (e <= 1.0 && still, *hold, e)
            }
            Goal::Waypoints { points, radius } => {
                let n = self.sheet.waypoints;
                if let Some(p) = points.get(n) {
                    let d = hypot(s.pose[1] - p[0], s.pose[2] - p[1]) / radius;
                    if d <= 1.0 {
                        self.sheet.waypoints += 1;
                    }
                }
                let done = self.sheet.waypoints == points.len();
                let next = points
                    .get(self.sheet.waypoints)
                    .map_or(0.0, |p| hypot(s.pose[1] - p[0], s.pose[2] - p[1]) / radius);
                (done, 0.0, next)
            }
        };
        self.sheet.final_error = error;
        if within {
            let since = *self.holding_since.get_or_insert(s.t);
            if s.t - since >= hold {
                self.sheet.state = State::Passed;
            }
        } else {
            self.holding_since = None;
        }
    }

    fn score(&mut self) {
        let sc = &self.task.scoring;
        let w = sc.weights;
        let sh = &self.sheet;
        let ratio = if sh.straight_m > 1e-6 { sh.path_m / sh.straight_m } else { 1.0 };
        let penalty = w.time * (sh.elapsed_s - sc.par_time).max(0.0)
            + w.path * (ratio - 1.0).max(0.0)
            + w.uncommanded * sh.peak_uncommanded_m
            + w.torque_limit * sh.torque_limit_s
            + w.rate_limit * sh.rate_limit_s
            + w.inputs * f64::from(sh.inputs.saturating_sub(sc.par_inputs))
            + w.final_error * if sh.final_error.is_finite() { sh.final_error.min(100.0) } else { 100.0 };
        let score = (100.0 - penalty).clamp(0.0, 100.0);
        let grade = if !matches!(sh.state, State::Passed | State::Flying) {
            "F"
        } else {
            ["A", "B", "C", "D"].iter().zip(sc.grades).find(|(_, g)| score >= *g).map_or("F", |(l, _)| *l)
        };
        self.sheet.score = score;
        self.sheet.grade = grade.to_string();
    }
}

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
) -> Result<Sheet, String> {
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
) -> Result<Traced, String> {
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
    failed: Option<String>,
}

impl Tracer {
    /// `sim` at the flight's start with `events` scheduled; see [`trace_flight`].
    pub fn new(
        task: &Task,
        params: &Params,
        mut sim: Simulation,
        events: &[Event],
        triggers: bool,
    ) -> Result<Self, String> {
        for e in events {
            sim.schedule(*e).map_err(|e| e.to_string())?;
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
    pub fn advance(&mut self, samples: u64) -> Option<Result<Traced, String>> {
        self.fly(samples);
        self.ended().then(|| self.result(self.track.clone()))
    }

    /// Flies the rest of the flight.
    pub fn finish(mut self) -> Result<Traced, String> {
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
    fn result(&self, mut track: Vec<[f64; 3]>) -> Result<Traced, String> {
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
            self.failed.get_or_insert(e.to_string());
        }
    }
}

/// The first locked joint of `sim`'s faults.
fn locked(sim: &Simulation) -> Option<usize> {
    sim.faults().effect().locked.iter().position(|&l| l)
}

/// The two joints other than `k`, in order.
fn free_joints(k: usize) -> [usize; 2] {
    match k {
        0 => [1, 2],
        1 => [0, 2],
        _ => [0, 1],
    }
}

/// The reference pilot: flies a task by feedback on the end effector (or the joints), the
/// way a careful operator would, moving the stick in tenths of the rate limit at most four
/// times a second, axis by axis around a keep-out zone; with a joint locked it flies the
/// other two in single-joint mode. Returns the run's applied events
/// (the flight) and its sheet.
pub fn pilot(task: &Task, params: &Params) -> Result<(Vec<Event>, Sheet), String> {
    let mut sim = task.start(params)?;
    let mut monitor = Monitor::new(task, params);
    let limits = params.rate_limits_for(task.setup.payload);
    let period = params.numerics.sample_period;
    let every = (0.25 / period).round().max(1.0) as u64;
    let start = *sim.telemetry();
    let theta0 = start.pose[0];
    // The targets in order: the task's route, then the goal's pose.
    let mut targets: Vec<[f64; 3]> = task.route.iter().map(|p| [theta0, p[0], p[1]]).collect();
    if let Goal::Pose { target, .. } = &task.goal {
        targets.push(*target);
    }
    targets.reverse();
    let mut last = [f64::NAN; 3];
    // Loaded, the arm follows full-stick commands only at its torque limit: three quarters.
    let most = if task.setup.payload { 0.7 } else { 0.9 };
    let quantize = |v: f64, limit: f64| ((v / limit).clamp(-most, most) * 10.0).round() / 10.0 * limit;
    while monitor.sheet().state == State::Flying {
        let s = *sim.telemetry();
        if sim.state().sample.is_multiple_of(every) {
            let (mode, rates) = match &task.goal {
                Goal::Joints { target, tolerance, .. } => {
                    let r = std::array::from_fn(|j| match target[j] {
                        Some(t) if (t - s.ql[j]).abs() > 0.3 * tolerance => {
                            quantize(0.8 * (t - s.ql[j]), limits.joint)
                        }
                        _ => 0.0,
                    });
                    (CommandMode::Joint, r)
                }
                _ => {
                    let tol = match &task.goal {
                        Goal::Pose { tolerance, .. } if targets.len() == 1 => *tolerance,
                        Goal::Pose { tolerance, .. } => [tolerance[0], 0.1, 0.1],
                        Goal::Waypoints { radius, .. } => [0.01, 0.5 * radius, 0.5 * radius],
                        Goal::Joints { .. } => unreachable!(),
                    };
                    let t = if let Goal::Waypoints { points, .. } = &task.goal {
                        // The next point not yet passed.
                        let p = points[monitor.sheet().waypoints.min(points.len() - 1)];
                        [theta0, p[0], p[1]]
                    } else {
                        // Close to an intermediate target, go on to the next.
                        while targets.len() > 1 && {
                            let t = targets[targets.len() - 1];
                            (s.pose[1] - t[1]).abs() < tol[1] && (s.pose[2] - t[2]).abs() < tol[2]
                        } {
                            targets.pop();
                        }
                        targets.last().copied().unwrap_or(s.pose)
                    };
                    if let Some(k) = locked(&sim) {
                        // A joint locked: fly the other two alone, by the end effector's
                        // error through their columns of the Jacobian.
                        let e = [t[1] - s.pose[1], t[2] - s.pose[2]];
                        let mut r = [0.0; 3];
                        if e[0].abs() > 0.3 * tol[1] || e[1].abs() > 0.3 * tol[2] {
                            let [a, b] = free_joints(k);
                            let j = crate::kinematics::jacobian(&Vector3::from(s.ql), &params.arm.lengths);
                            let det = j[(1, a)] * j[(2, b)] - j[(1, b)] * j[(2, a)];
                            if det.abs() > 1e-6 {
                                let ra = (j[(2, b)] * e[0] - j[(1, b)] * e[1]) / det;
                                let rb = (j[(1, a)] * e[1] - j[(2, a)] * e[0]) / det;
                                r[a] = quantize(0.3 * ra, limits.joint);
                                r[b] = quantize(0.3 * rb, limits.joint);
                            }
                        }
                        (CommandMode::Joint, r)
                    } else {
                        let limit = [limits.theta_dot, limits.x_dot, limits.y_dot];
                        let gain = [1.0, 0.3, 0.3];
                        let r = std::array::from_fn(|i| {
                            let e = t[i] - s.pose[i];
                            if e.abs() > 0.3 * tol[i] { quantize(gain[i] * e, limit[i]) } else { 0.0 }
                        });
                        (CommandMode::Cartesian, r)
                    }
                }
            };
            if rates != last {
                let c = OperatorCommand { mode, rates, profile: crate::Profile::Ramp { time: 0.5 } };
                sim.set_operator_command(c).map_err(|e| e.to_string())?;
                last = rates;
            }
        }
        if let Some(e) = step_flight(&mut sim, Some(&mut monitor), &mut Vec::new(), true).error {
            return Err(e.to_string());
        }
    }
    let events = sim
        .applied_events()
        .iter()
        .copied()
        .filter(|e| matches!(e.action, Action::Operator { .. }))
        .collect();
    Ok((events, monitor.sheet().clone()))
}
