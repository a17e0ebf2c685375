//! The report's section-5 measures of a run: uncommanded motion, transient, steady state,
//! and torque.

use crate::scenario::{Axis, Scenario};
use crate::sim::Telemetry;
use serde::{Deserialize, Serialize};

/// Deviation of one uncommanded coordinate from its commanded value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Deviation {
    /// The coordinate, `θ`, `x`, `y` or `joint N`.
    pub coordinate: String,
    /// Peak `|actual − commanded|` position deviation over the run (rad or m).
    pub peak: f64,
    /// `|actual − commanded|` at the end of the run (rad or m).
    pub last: f64,
    /// Peak `|rate − commanded rate|` over the run (rad/s or m/s).
    pub peak_rate: f64,
}

/// The section-5 measures of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measures {
    /// Scenario name.
    pub name: String,
    /// The commanded coordinate.
    pub axis: Axis,
    /// Uncommanded coordinates.
    pub uncommanded: Vec<Deviation>,
    /// Largest peak position deviation of the uncommanded coordinates (rad or m; mixed
    /// units only for Cartesian commands, where each is also given alone).
    pub peak_uncommanded: f64,
    /// Commanded rate level after the rate limits (rad/s or m/s): the largest commanded
    /// rate of the command phase.
    pub commanded_rate: f64,
    /// Overshoot of the commanded rate during the command phase, as a fraction of the level.
    pub overshoot: f64,
    /// Seconds from the command until its rate stays within 5 % of the level around the
    /// commanded rate, during the command phase; `None` if it never settles there.
    pub settling_time: Option<f64>,
    /// Rate error of the commanded coordinate at the end of the run (rad/s or m/s).
    pub final_rate_error: f64,
    /// Position error of the commanded coordinate at the end of the run (rad or m).
    pub final_position_error: f64,
    /// Peak demanded motor torque over all joints, N m.
    pub peak_torque_demand: f64,
    /// Peak applied motor torque over all joints, N m.
    pub peak_torque: f64,
    /// Seconds during which any joint's torque was at its limit.
    pub time_at_torque_limit: f64,
}

/// Band around the commanded rate for the settling time, as a fraction of the level.
pub const SETTLING_BAND: f64 = 0.05;

/// The coordinate values `(position, rate, commanded position, commanded rate)` of index
/// `c` in Cartesian or joint space.
fn coordinate(s: &Telemetry, joint: bool, c: usize) -> (f64, f64, f64, f64) {
    if joint {
        (s.ql[c], s.qld[c], s.ql_des[c], s.qld_des[c])
    } else {
        (s.pose[c], s.pose_rate[c], s.pose_ref[c], s.pose_rate_ref[c])
    }
}

const NAMES: [&str; 3] = ["θ", "x", "y"];

/// Measures a run of `scenario` from its telemetry (one sample per controller period).
pub fn measure(scenario: &Scenario, samples: &[Telemetry]) -> Measures {
    let (mode, index) = scenario.command.axis.mode_and_index();
    let joint = mode == crate::command::CommandMode::Joint;
    let name = |c: usize| if joint { format!("joint {}", c + 1) } else { NAMES[c].to_string() };
    let uncommanded: Vec<Deviation> = (0..3)
        .filter(|&c| c != index)
        .map(|c| {
            let mut d = Deviation { coordinate: name(c), peak: 0.0, last: 0.0, peak_rate: 0.0 };
            for s in samples {
                let (p, r, pr, rr) = coordinate(s, joint, c);
                d.peak = d.peak.max((p - pr).abs());
                d.peak_rate = d.peak_rate.max((r - rr).abs());
                d.last = (p - pr).abs();
            }
            d
        })
        .collect();
    let start = scenario.command.start;
    let end = scenario.command.hold.map_or(f64::INFINITY, |h| start + h);
    let phase: Vec<&Telemetry> = samples.iter().filter(|s| s.t >= start && s.t < end).collect();
    // The level: the largest commanded rate of the phase (the rate limits may lower it
    // later, near the edge of the workspace).
    let commanded_rate = phase
        .iter()
        .map(|s| coordinate(s, joint, index).3)
        .fold(0.0, |m: f64, r| if r.abs() > m.abs() { r } else { m });
    let level = commanded_rate.abs().max(f64::MIN_POSITIVE);
    let sign = if commanded_rate < 0.0 { -1.0 } else { 1.0 };
    let peak_rate =
        phase.iter().map(|s| sign * coordinate(s, joint, index).1).fold(f64::NEG_INFINITY, f64::max);
    let overshoot = if phase.is_empty() { 0.0 } else { ((peak_rate - level) / level).max(0.0) };
    let outside = |s: &&Telemetry| {
        let (_, r, _, rr) = coordinate(s, joint, index);
        (r - rr).abs() > SETTLING_BAND * level
    };
    let settling_time = match phase.iter().rposition(outside) {
        None => Some(0.0),
        Some(i) if i + 1 < phase.len() => Some(phase[i + 1].t - start),
        Some(_) => None,
    };
    let (final_rate_error, final_position_error) = samples.last().map_or((0.0, 0.0), |s| {
        let (p, r, pr, rr) = coordinate(s, joint, index);
        (r - rr, p - pr)
    });
    let period = if samples.len() > 1 { samples[1].t - samples[0].t } else { 0.0 };
    let max_abs =
        |f: fn(&Telemetry) -> [f64; 3]| samples.iter().flat_map(f).map(f64::abs).fold(0.0, f64::max);
    Measures {
        name: scenario.name.clone(),
        axis: scenario.command.axis,
        peak_uncommanded: uncommanded.iter().map(|d| d.peak).fold(0.0, f64::max),
        uncommanded,
        commanded_rate,
        overshoot,
        settling_time,
        final_rate_error,
        final_position_error,
        peak_torque_demand: max_abs(|s| s.tau_demand),
        peak_torque: max_abs(|s| s.tau),
        time_at_torque_limit: samples.iter().filter(|s| s.torque_saturated.iter().any(|&b| b)).count() as f64
            * period,
    }
}
