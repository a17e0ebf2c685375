//! The monitor: watches a flight sample by sample, keeps its score sheet, and brings the
//! task's faults whose condition is met.

use crate::sheet::{Sheet, State};
use crate::spec::{Goal, Task};
use nalgebra::Vector3;
use rms_core::fault::Fault;
use rms_core::kinematics::joint_positions;
use rms_core::math::hypot;
use rms_core::{Action, CommandMode, Event, OperatorCommand, Params, Telemetry};
use serde::{Deserialize, Serialize};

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
        let (sn, c) = rms_core::math::sin_cos(phi);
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
        let score = crate::grading::score(&self.task, &self.sheet);
        self.sheet.grade = crate::grading::grade(&self.task, &self.sheet.state, score).to_string();
        self.sheet.score = score;
    }
}
