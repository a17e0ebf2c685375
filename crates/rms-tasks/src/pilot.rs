//! The reference pilot: flies a task the way a careful operator would, for the reference
//! flight a trainee's flight is compared with.

use crate::flight::step_flight;
use crate::monitor::Monitor;
use crate::sheet::{Sheet, State};
use crate::spec::{Goal, Task};
use nalgebra::Vector3;
use rms_core::{Action, CommandMode, Event, OperatorCommand, Params, Simulation};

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
                            let j = rms_core::kinematics::jacobian(&Vector3::from(s.ql), &params.arm.lengths);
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
                let c = OperatorCommand { mode, rates, profile: rms_core::Profile::Ramp { time: 0.5 } };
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
