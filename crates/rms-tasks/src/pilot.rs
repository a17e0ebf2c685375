//! The reference pilot: flies a task the way a careful operator would, for the reference
//! flight a trainee's flight is compared with.
//!
//! Every [`DECISION_PERIOD`] it looks at the arm and sets the stick: a proportional command
//! on the error to the next target, in tenths of the rate limit, no more than
//! [`MOST_LOADED`] (loaded) or [`MOST_UNLOADED`] of it; an axis within [`DEADBAND`] of
//! its tolerance gets none. The commands ramp in over [`RAMP`].

use crate::flight::step_flight;
use crate::monitor::Monitor;
use crate::sheet::{Sheet, State};
use crate::spec::{Goal, Task};
use nalgebra::Vector3;
use rms_core::params::RateLimitSet;
use rms_core::{
    Action, CommandMode, Event, OperatorCommand, Params, Profile, SimError, Simulation, Telemetry,
};

/// How often the pilot moves the stick, s (four times a second).
pub const DECISION_PERIOD: f64 = 0.25;
/// The largest share of the rate limit the pilot commands loaded: the loaded arm follows
/// full-stick commands only at its torque limit.
pub const MOST_LOADED: f64 = 0.7;
/// The largest share of the rate limit the pilot commands unloaded.
pub const MOST_UNLOADED: f64 = 0.9;
/// An axis whose error is within this share of its tolerance gets no command.
pub const DEADBAND: f64 = 0.3;
/// Gain on a joint's angle error in single-joint mode, 1/s.
pub const JOINT_GAIN: f64 = 0.8;
/// Gains on the end effector's `[θ, x, y]` errors in Cartesian mode, 1/s.
pub const CARTESIAN_GAIN: [f64; 3] = [1.0, 0.3, 0.3];
/// Gain on the end effector's error through the free joints' Jacobian columns when a joint
/// is locked, 1/s.
pub const LOCKED_GAIN: f64 = 0.3;
/// The hand controller's ramp for each command, s.
pub const RAMP: f64 = 0.5;
/// An intermediate target (a route point) counts as reached within this distance on x and
/// y, m.
pub const ROUTE_TOLERANCE: f64 = 0.1;
/// The orientation tolerance while following waypoints, rad.
pub const WAYPOINT_THETA_TOLERANCE: f64 = 0.01;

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

/// The pilot's stick: the command to fly and its bounds.
struct Stick {
    limits: RateLimitSet,
    most: f64,
}

impl Stick {
    /// `v` as a share of `limit`, within the pilot's most, in tenths.
    fn quantize(&self, v: f64, limit: f64) -> f64 {
        ((v / limit).clamp(-self.most, self.most) * 10.0).round() / 10.0 * limit
    }

    /// Single-joint rates toward the joint targets (`None`: that joint is free).
    fn joints(&self, s: &Telemetry, target: &[Option<f64>; 3], tolerance: f64) -> [f64; 3] {
        std::array::from_fn(|j| match target[j] {
            Some(t) if (t - s.ql[j]).abs() > DEADBAND * tolerance => {
                self.quantize(JOINT_GAIN * (t - s.ql[j]), self.limits.joint)
            }
            _ => 0.0,
        })
    }

    /// Single-joint rates of the two joints other than the locked `k` toward `t`'s x and y.
    fn around_lock(&self, s: &Telemetry, k: usize, t: [f64; 3], tol: [f64; 3], params: &Params) -> [f64; 3] {
        let e = [t[1] - s.pose[1], t[2] - s.pose[2]];
        let mut r = [0.0; 3];
        if e[0].abs() > DEADBAND * tol[1] || e[1].abs() > DEADBAND * tol[2] {
            let [a, b] = free_joints(k);
            let j = rms_core::kinematics::jacobian(&Vector3::from(s.ql), &params.arm.lengths);
            let det = j[(1, a)] * j[(2, b)] - j[(1, b)] * j[(2, a)];
            if det.abs() > 1e-6 {
                let ra = (j[(2, b)] * e[0] - j[(1, b)] * e[1]) / det;
                let rb = (j[(1, a)] * e[1] - j[(2, a)] * e[0]) / det;
                r[a] = self.quantize(LOCKED_GAIN * ra, self.limits.joint);
                r[b] = self.quantize(LOCKED_GAIN * rb, self.limits.joint);
            }
        }
        r
    }

    /// Cartesian rates toward `t`.
    fn cartesian(&self, s: &Telemetry, t: [f64; 3], tol: [f64; 3]) -> [f64; 3] {
        let limit = [self.limits.theta_dot, self.limits.x_dot, self.limits.y_dot];
        std::array::from_fn(|i| {
            let e = t[i] - s.pose[i];
            if e.abs() > DEADBAND * tol[i] { self.quantize(CARTESIAN_GAIN[i] * e, limit[i]) } else { 0.0 }
        })
    }
}

/// The reference pilot: flies a task by feedback on the end effector (or the joints), the
/// way a careful operator would, moving the stick in tenths of the rate limit at most four
/// times a second, axis by axis around a keep-out zone; with a joint locked it flies the
/// other two in single-joint mode. Returns the run's applied events
/// (the flight) and its sheet.
pub fn pilot(task: &Task, params: &Params) -> Result<(Vec<Event>, Sheet), SimError> {
    let mut sim = task.start(params)?;
    let mut monitor = Monitor::new(task, params);
    let stick = Stick {
        limits: params.rate_limits_for(task.setup.payload),
        most: if task.setup.payload { MOST_LOADED } else { MOST_UNLOADED },
    };
    let every = (DECISION_PERIOD / params.numerics.sample_period).round().max(1.0) as u64;
    let theta0 = sim.telemetry().pose[0];
    // The targets in order: the task's route, then the goal's pose; the next one last.
    let mut targets: Vec<[f64; 3]> = task.route.iter().map(|p| [theta0, p[0], p[1]]).collect();
    if let Goal::Pose { target, .. } = &task.goal {
        targets.push(*target);
    }
    targets.reverse();
    let mut last = [f64::NAN; 3];
    while monitor.sheet().state == State::Flying {
        let s = *sim.telemetry();
        if sim.state().sample.is_multiple_of(every) {
            let (mode, rates) = match &task.goal {
                Goal::Joints { target, tolerance, .. } => {
                    (CommandMode::Joint, stick.joints(&s, target, *tolerance))
                }
                Goal::Pose { tolerance, .. } => {
                    let tol = if targets.len() == 1 {
                        *tolerance
                    } else {
                        [tolerance[0], ROUTE_TOLERANCE, ROUTE_TOLERANCE]
                    };
                    // Close to an intermediate target, go on to the next.
                    while targets.len() > 1 && {
                        let t = targets[targets.len() - 1];
                        (s.pose[1] - t[1]).abs() < tol[1] && (s.pose[2] - t[2]).abs() < tol[2]
                    } {
                        targets.pop();
                    }
                    let t = targets.last().copied().unwrap_or(s.pose);
                    toward(&stick, &sim, &s, t, tol, params)
                }
                Goal::Waypoints { points, radius, .. } => {
                    let tol = [WAYPOINT_THETA_TOLERANCE, 0.5 * radius, 0.5 * radius];
                    // The next point not yet passed.
                    let p = points[monitor.sheet().waypoints.min(points.len() - 1)];
                    toward(&stick, &sim, &s, [theta0, p[0], p[1]], tol, params)
                }
            };
            if rates != last {
                let c = OperatorCommand { mode, rates, profile: Profile::Ramp { time: RAMP } };
                sim.set_operator_command(c)?;
                last = rates;
            }
        }
        if let Some(e) = step_flight(&mut sim, Some(&mut monitor), &mut Vec::new(), true).error {
            return Err(e);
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

/// The command toward end-effector pose `t` within `tol`: Cartesian, or single-joint around
/// a locked joint.
fn toward(
    stick: &Stick,
    sim: &Simulation,
    s: &Telemetry,
    t: [f64; 3],
    tol: [f64; 3],
    params: &Params,
) -> (CommandMode, [f64; 3]) {
    match locked(sim) {
        Some(k) => (CommandMode::Joint, stick.around_lock(s, k, t, tol, params)),
        None => (CommandMode::Cartesian, stick.cartesian(s, t, tol)),
    }
}
