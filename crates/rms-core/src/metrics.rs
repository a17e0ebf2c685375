//! The report's section-5 measures of a run: uncommanded motion (peak and steady-state
//! position and rate deviation of the uncommanded coordinates), transient (overshoot and
//! settling time of the commanded rate), steady state (rate and position error of the
//! commanded coordinate), and torque; and the high-frequency content of the end-effector
//! orientation.
//!
//! Every measure is a magnitude (`≥ 0`): deviations and errors are absolute values. A run
//! that never settles has `settling_time: None` (and compares as infinitely slow). The
//! CLI (`rmsim compare`), the report's checks and the coming sweeps all use these names.

use crate::params::Params;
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
    /// `|rate − commanded rate|` at the end of the run (rad/s or m/s).
    pub last_rate: f64,
    /// Steady-state `|actual − commanded|`: its mean over the last [`STEADY_WINDOW`] of the
    /// command (rad or m); `None` for a run with no sample in that window (it stopped before).
    pub steady: Option<f64>,
    /// Steady-state `|rate − commanded rate|` over the same window (rad/s or m/s).
    pub steady_rate: Option<f64>,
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
    /// Largest final position deviation of the uncommanded coordinates (rad or m).
    pub final_uncommanded: f64,
    /// Largest peak rate deviation of the uncommanded coordinates (rad/s or m/s).
    pub peak_uncommanded_rate: f64,
    /// Largest final rate deviation of the uncommanded coordinates (rad/s or m/s).
    pub final_uncommanded_rate: f64,
    /// Largest steady-state position deviation of the uncommanded coordinates
    /// ([`Deviation::steady`], rad or m): the report's "steady-state" uncommanded motion,
    /// read while the command is still on.
    pub steady_uncommanded: Option<f64>,
    /// Largest steady-state rate deviation of the uncommanded coordinates
    /// ([`Deviation::steady_rate`], rad/s or m/s).
    pub steady_uncommanded_rate: Option<f64>,
    /// Commanded rate level after the rate limits (rad/s or m/s): the largest commanded
    /// rate of the command phase.
    pub commanded_rate: f64,
    /// Overshoot of the commanded rate during the command phase, as a fraction of the level.
    pub overshoot: f64,
    /// Seconds from the command until its rate stays within 5 % of the level around the
    /// commanded rate, during the command phase; `None` if it never settles there.
    pub settling_time: Option<f64>,
    /// `|rate − commanded rate|` of the commanded coordinate at the end of the run (rad/s
    /// or m/s).
    pub final_rate_error: f64,
    /// `|position − commanded position|` of the commanded coordinate at the end of the run
    /// (rad or m).
    pub final_position_error: f64,
    /// Steady-state rate error of the commanded coordinate: the mean `|rate − commanded
    /// rate|` over the last [`STEADY_WINDOW`] of the command (before a held command stops;
    /// the run's last second for a command held to the end), rad/s or m/s. The report's
    /// "steady state error" of a step: read at 40 s, after the command has stopped, both
    /// controllers' rate errors are zero. `None` for a run with no sample in the window.
    pub steady_rate_error: Option<f64>,
    /// Steady-state position error of the commanded coordinate, the mean `|position −
    /// commanded position|` over the same window (rad or m).
    pub steady_position_error: Option<f64>,
    /// Peak demanded motor torque over all joints, N m.
    pub peak_torque_demand: f64,
    /// Peak applied motor torque over all joints, N m.
    pub peak_torque: f64,
    /// Seconds during which any joint's torque was at its limit.
    pub time_at_torque_limit: f64,
    /// Seconds during which any joint's demanded torque exceeded the forward-drive limit
    /// `T_F` (whether or not the limit is on).
    pub time_demand_above_t_f: f64,
    /// High-frequency oscillation of the end-effector orientation rate: the RMS of `θ̇` above
    /// [`HF_CUTOFF`] in the run's worst [`HF_WINDOW`] (rad/s). The commands (steps, 10 s
    /// ramps) have no content there but the edge of a step, which the arm's `θ̇` does not
    /// follow (its error `θ̇ − θ̇_cmd` would count the edge as an oscillation).
    pub hf_theta_rate_rms: f64,
    /// The same of the orientation `θ` (rad): how much of the oscillation shows in θ.
    pub hf_theta_rms: f64,
    /// [`Measures::hf_theta_rate_rms`] over the commanded rate level `|commanded_rate|`
    /// (dimensionless where θ̇ is the commanded coordinate): the oscillation relative to
    /// the command, comparable between commands of different size.
    pub hf_theta_rate_relative: f64,
}

/// Cut-off of the high-frequency measures in Hz, fixed from the arm's physics before any run
/// was graded: above the unloaded arm's two lowest modes with the motors held (links 1 and 2
/// swinging on the gear springs: 1.2 and 3.7 Hz at configuration (53) with the engaged
/// stiffness `N² K_G`, 0.9 and 2.8 Hz at the backlash edge, [`ArmInertia::locked_motor_modes`];
/// the RMS controller's slow 0.5–0.7 Hz swing lies below them), and well below link 3's mode
/// (26–35 Hz). What passes is mostly faster than the arm's swing (the fourth-order filter
/// keeps about 30 % of the 3.7 Hz mode's amplitude, under 0.1 % of a 0.7 Hz swing), and its
/// angle the link inertia keeps small: at `f` a θ̇ amplitude `a` moves θ by `a/(2πf)`. The
/// loaded arm's modes are all under 0.6 Hz; the motor side's modes with the motors free
/// (4.4–6.8 Hz) straddle the cut-off.
///
/// [`ArmInertia::locked_motor_modes`]: crate::dynamics::ArmInertia::locked_motor_modes
pub const HF_CUTOFF: f64 = 5.0;

/// The window of the high-frequency measures, s: their value is the RMS in the run's worst
/// window, so that a burst of a few seconds is not averaged away over a 40 s run.
pub const HF_WINDOW: f64 = 1.0;

/// A fourth-order Butterworth high-pass filter at [`HF_CUTOFF`] (two biquad sections,
/// bilinear transform at the sample period, started at rest on its first input) and the
/// largest mean square of its output over [`HF_WINDOW`].
#[derive(Debug, Clone)]
struct BurstRms {
    sections: [Biquad; 2],
    /// The squared outputs of the last window, a ring; `next` the slot to overwrite.
    squares: Vec<f64>,
    next: usize,
    sum: f64,
    count: usize,
    peak_mean_square: f64,
}

/// One second-order high-pass section (direct form I).
#[derive(Debug, Clone, Copy)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
    x: [f64; 2],
    y: [f64; 2],
}

impl Biquad {
    /// A high-pass section of quality factor `q` at the cut-off `cutoff` Hz.
    fn high_pass(cutoff: f64, q: f64, period: f64) -> Self {
        let w = (std::f64::consts::PI * cutoff * period).tan();
        let k = 1.0 / (1.0 + w / q + w * w);
        Self {
            b: [k, -2.0 * k, k],
            a: [2.0 * (w * w - 1.0) * k, (1.0 - w / q + w * w) * k],
            x: [0.0; 2],
            y: [0.0; 2],
        }
    }

    fn push(&mut self, v: f64) -> f64 {
        let y = self.b[0] * v + self.b[1] * self.x[0] + self.b[2] * self.x[1]
            - self.a[0] * self.y[0]
            - self.a[1] * self.y[1];
        self.x = [v, self.x[0]];
        self.y = [y, self.y[0]];
        y
    }
}

impl BurstRms {
    fn new(period: f64) -> Self {
        // The quality factors of a fourth-order Butterworth: 1 / (2 cos(π/8)), 1 / (2 cos(3π/8)).
        let q = |k: f64| 1.0 / (2.0 * (k * std::f64::consts::PI / 8.0).cos());
        let window = ((HF_WINDOW / period).round() as usize).max(1);
        Self {
            sections: [
                Biquad::high_pass(HF_CUTOFF, q(1.0), period),
                Biquad::high_pass(HF_CUTOFF, q(3.0), period),
            ],
            squares: vec![0.0; window],
            next: 0,
            sum: 0.0,
            count: 0,
            peak_mean_square: 0.0,
        }
    }

    fn push(&mut self, v: f64) {
        if self.count == 0 {
            // At rest on the first input: a constant offset passes nothing.
            self.sections[0].x = [v; 2];
        }
        let first = self.sections[0].push(v);
        let y = self.sections[1].push(first);
        let window = self.squares.len();
        self.sum += y * y - self.squares[self.next];
        self.squares[self.next] = y * y;
        self.next = (self.next + 1) % window;
        self.count += 1;
        if self.count >= window {
            self.peak_mean_square = self.peak_mean_square.max(self.sum.max(0.0) / window as f64);
        }
    }

    /// The RMS in the worst window (in a run shorter than the window, over the whole run).
    fn rms(&self) -> f64 {
        match self.count {
            0 => 0.0,
            n if n < self.squares.len() => (self.sum.max(0.0) / n as f64).sqrt(),
            _ => self.peak_mean_square.sqrt(),
        }
    }
}

/// The window at the end of the command in which the steady-state errors are read, s.
pub const STEADY_WINDOW: f64 = 1.0;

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

/// Measures a run of `scenario` under `params` from its telemetry (one sample per
/// controller period). The same as feeding every sample to a [`Measurer`].
pub fn measure(scenario: &Scenario, params: &Params, samples: &[Telemetry]) -> Measures {
    let mut m = Measurer::new(scenario, params);
    samples.iter().for_each(|s| m.push(s));
    m.finish()
}

/// A sample of the command phase whose rate error may yet lie outside the settling band.
#[derive(Debug, Clone, Copy)]
struct Outside {
    /// `|rate − commanded rate|` of the commanded coordinate.
    error: f64,
    /// Time of the next sample of the phase in s (none yet).
    next: Option<f64>,
}

/// The section-5 measures of a run, sample by sample, without storing the run: a few
/// numbers per coordinate, and for the settling time the samples that may still be
/// outside the band, those whose errors decrease strictly towards the latest (in practice
/// the transient not yet settled; a run whose error shrinks at every sample for ever, as
/// with a zero command, keeps them all).
#[derive(Debug, Clone)]
pub struct Measurer {
    name: String,
    axis: Axis,
    joint: bool,
    index: usize,
    start: f64,
    end: f64,
    uncommanded: Vec<(usize, Deviation)>,
    commanded_rate: f64,
    /// Largest rate and largest negated rate of the commanded coordinate in the phase.
    peak_rate: [f64; 2],
    phase_samples: u64,
    /// Outside candidates, errors strictly decreasing from first to last: a later sample
    /// with a larger error hides every earlier one for the question "last sample outside".
    outside: Vec<Outside>,
    last: Option<Telemetry>,
    first_times: [Option<f64>; 2],
    peak_torque_demand: f64,
    peak_torque: f64,
    saturated_samples: u64,
    t_f: f64,
    demand_above_samples: u64,
    hf_rate: BurstRms,
    hf_angle: BurstRms,
    /// The steady-state window `[from, to)`, s, and the sums of the commanded coordinate's
    /// rate and position errors and the number of samples in it.
    steady: (f64, f64),
    steady_sums: [f64; 2],
    steady_samples: u64,
}

impl Measurer {
    /// A measurer for a run of `scenario` under `params`, before its first sample.
    pub fn new(scenario: &Scenario, params: &Params) -> Self {
        let (mode, index) = scenario.command.axis.mode_and_index();
        let joint = mode == crate::command::CommandMode::Joint;
        let name = |c: usize| if joint { format!("joint {}", c + 1) } else { NAMES[c].to_string() };
        let start = scenario.command.start;
        let end = scenario.command.hold.map_or(f64::INFINITY, |h| start + h);
        let steady_to = end.min(scenario.duration);
        Self {
            name: scenario.name.clone(),
            axis: scenario.command.axis,
            joint,
            index,
            start,
            end,
            uncommanded: (0..3)
                .filter(|&c| c != index)
                .map(|c| {
                    (
                        c,
                        Deviation {
                            coordinate: name(c),
                            peak: 0.0,
                            last: 0.0,
                            peak_rate: 0.0,
                            last_rate: 0.0,
                            steady: None,
                            steady_rate: None,
                        },
                    )
                })
                .collect(),
            commanded_rate: 0.0,
            peak_rate: [f64::NEG_INFINITY; 2],
            phase_samples: 0,
            outside: Vec::new(),
            last: None,
            first_times: [None; 2],
            peak_torque_demand: 0.0,
            peak_torque: 0.0,
            saturated_samples: 0,
            t_f: params.servo.t_f,
            demand_above_samples: 0,
            hf_rate: BurstRms::new(params.numerics.sample_period),
            hf_angle: BurstRms::new(params.numerics.sample_period),
            steady: ((steady_to - STEADY_WINDOW).max(start), steady_to),
            steady_sums: [0.0; 2],
            steady_samples: 0,
        }
    }

    /// Takes the next sample.
    pub fn push(&mut self, s: &Telemetry) {
        for (c, d) in &mut self.uncommanded {
            let (p, r, pr, rr) = coordinate(s, self.joint, *c);
            d.peak = d.peak.max((p - pr).abs());
            d.peak_rate = d.peak_rate.max((r - rr).abs());
            d.last = (p - pr).abs();
            d.last_rate = (r - rr).abs();
        }
        if s.t >= self.start && s.t < self.end {
            let (_, r, _, rr) = coordinate(s, self.joint, self.index);
            // The level: the largest commanded rate of the phase (the rate limits may lower
            // it later, near the edge of the workspace).
            if rr.abs() > self.commanded_rate.abs() {
                self.commanded_rate = rr;
            }
            self.peak_rate = [self.peak_rate[0].max(r), self.peak_rate[1].max(-r)];
            self.phase_samples += 1;
            if let Some(top) = self.outside.last_mut()
                && top.next.is_none()
            {
                top.next = Some(s.t);
            }
            // The level only grows, so an error inside the band now stays inside it.
            let band = self.band();
            let error = (r - rr).abs();
            while self.outside.last().is_some_and(|o| o.error <= error || o.error <= band) {
                self.outside.pop();
            }
            if error > band {
                self.outside.push(Outside { error, next: None });
            }
        }
        match self.first_times {
            [None, _] => self.first_times[0] = Some(s.t),
            [Some(_), None] => self.first_times[1] = Some(s.t),
            _ => {}
        }
        let max_abs = |m: f64, v: &[f64; 3]| v.iter().map(|x| x.abs()).fold(m, f64::max);
        self.peak_torque_demand = max_abs(self.peak_torque_demand, &s.tau_demand);
        self.peak_torque = max_abs(self.peak_torque, &s.tau);
        self.saturated_samples += u64::from(s.torque_saturated.iter().any(|&b| b));
        self.demand_above_samples += u64::from(s.tau_demand.iter().any(|t| t.abs() > self.t_f));
        // The arm's own θ̇ and θ, not their errors: above the cut-off they are the same but at
        // a step of the command, whose edge is no oscillation of the arm.
        self.hf_rate.push(s.pose_rate[0]);
        self.hf_angle.push(s.pose[0]);
        if s.t >= self.steady.0 && s.t < self.steady.1 {
            let (p, r, pr, rr) = coordinate(s, self.joint, self.index);
            self.steady_sums[0] += (r - rr).abs();
            self.steady_sums[1] += (p - pr).abs();
            self.steady_samples += 1;
            // Summed here, divided by the sample count in `finish`.
            for (c, d) in &mut self.uncommanded {
                let (p, r, pr, rr) = coordinate(s, self.joint, *c);
                d.steady = Some(d.steady.unwrap_or(0.0) + (p - pr).abs());
                d.steady_rate = Some(d.steady_rate.unwrap_or(0.0) + (r - rr).abs());
            }
        }
        self.last = Some(*s);
    }

    /// The settling band around the commanded rate for the level so far.
    fn band(&self) -> f64 {
        SETTLING_BAND * self.commanded_rate.abs().max(f64::MIN_POSITIVE)
    }

    /// The measures of the samples taken.
    pub fn finish(self) -> Measures {
        let level = self.commanded_rate.abs().max(f64::MIN_POSITIVE);
        let peak_rate = if self.commanded_rate < 0.0 { self.peak_rate[1] } else { self.peak_rate[0] };
        let overshoot = if self.phase_samples == 0 { 0.0 } else { ((peak_rate - level) / level).max(0.0) };
        let band = self.band();
        let settling_time = match self.outside.iter().rev().find(|o| o.error > band) {
            None => Some(0.0),
            Some(o) => o.next.map(|t| t - self.start),
        };
        let (final_rate_error, final_position_error) = self.last.map_or((0.0, 0.0), |s| {
            let (p, r, pr, rr) = coordinate(&s, self.joint, self.index);
            ((r - rr).abs(), (p - pr).abs())
        });
        let period = match self.first_times {
            [Some(a), Some(b)] => b - a,
            _ => 0.0,
        };
        let steady =
            |k: usize| (self.steady_samples > 0).then(|| self.steady_sums[k] / self.steady_samples as f64);
        let (steady_rate_error, steady_position_error) = (steady(0), steady(1));
        let n = self.steady_samples as f64;
        let uncommanded: Vec<Deviation> = self
            .uncommanded
            .into_iter()
            .map(|(_, d)| Deviation {
                steady: d.steady.map(|v| v / n),
                steady_rate: d.steady_rate.map(|v| v / n),
                ..d
            })
            .collect();
        // The largest of the coordinates' values; none when the window had no sample.
        let largest_steady = |f: fn(&Deviation) -> Option<f64>| {
            uncommanded.iter().map(f).try_fold(0.0, |m: f64, v| v.map(|v| m.max(v)))
        };
        let largest = |f: fn(&Deviation) -> f64| uncommanded.iter().map(f).fold(0.0, f64::max);
        Measures {
            name: self.name,
            axis: self.axis,
            peak_uncommanded: largest(|d| d.peak),
            final_uncommanded: largest(|d| d.last),
            peak_uncommanded_rate: largest(|d| d.peak_rate),
            final_uncommanded_rate: largest(|d| d.last_rate),
            steady_uncommanded: largest_steady(|d| d.steady),
            steady_uncommanded_rate: largest_steady(|d| d.steady_rate),
            uncommanded,
            commanded_rate: self.commanded_rate,
            overshoot,
            settling_time,
            final_rate_error,
            final_position_error,
            steady_rate_error,
            steady_position_error,
            peak_torque_demand: self.peak_torque_demand,
            peak_torque: self.peak_torque,
            time_at_torque_limit: self.saturated_samples as f64 * period,
            time_demand_above_t_f: self.demand_above_samples as f64 * period,
            hf_theta_rate_rms: self.hf_rate.rms(),
            hf_theta_rms: self.hf_angle.rms(),
            hf_theta_rate_relative: self.hf_rate.rms() / level,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The worst-window RMS above the cut-off of `signal(t)`, sampled at 8.75 ms for 40 s.
    fn burst_rms(signal: impl Fn(f64) -> f64) -> f64 {
        let period = 0.00875;
        let mut b = BurstRms::new(period);
        (0..4572).for_each(|k| b.push(signal(k as f64 * period)));
        b.rms()
    }

    #[test]
    fn the_burst_measure_sees_a_burst_and_not_a_slower_larger_swing() {
        use std::f64::consts::TAU;
        // A smooth ramp from rest, and the RMS controller's kind of swing: 0.7 Hz, three times
        // the burst's amplitude, also from rest.
        let swing = |t: f64| 1e-5 * t * t + 3e-3 * (1.0 - (TAU * 0.7 * t).cos());
        // A 15 Hz burst of 1e-3 for 2 s (the unloaded ramps' link-3 bursts), on top.
        let burst = |t: f64| if (20.0..22.0).contains(&t) { 1e-3 * (TAU * 15.0 * t).sin() } else { 0.0 };
        let with = burst_rms(|t| swing(t) + burst(t));
        let without = burst_rms(swing);
        let expected = 1e-3 / 2f64.sqrt();
        assert!((with - expected).abs() < 0.05 * expected, "burst {with:e} against {expected:e}");
        assert!(without < 0.02 * expected, "swing {without:e}");
        // Averaged over the whole run the burst would read 4.5 times smaller.
        assert!(with > 4.0 * expected * (2.0f64 / 40.0).sqrt());
        // A constant offset passes nothing.
        assert!(burst_rms(|_| 0.3) < 1e-12);
    }

    #[test]
    fn the_cut_off_lies_between_the_unloaded_arms_swing_and_link_3() {
        use crate::dynamics::ArmInertia;
        let p = Params::default();
        let q = nalgebra::Vector3::new(-0.6242, 1.3002, -0.626);
        let n2 = p.servo.n * p.servo.n;
        let engaged = n2 * p.servo.k_g;
        let edge = n2 * 2.0 * p.servo.t_delta / p.servo.backlash;
        let unloaded = ArmInertia::new(&p, false);
        for (k, documented) in [(engaged, [1.2, 3.7, 34.6]), (edge, [0.9, 2.8, 26.3])] {
            let modes = unloaded.locked_motor_modes(&q, k);
            for (m, d) in modes.iter().zip(documented) {
                assert!((m - d).abs() < 0.05, "{modes:?} against the documented {documented:?}");
            }
            assert!(modes[1] < HF_CUTOFF && HF_CUTOFF < modes[2], "{modes:?}");
        }
        let loaded = ArmInertia::new(&p, true).locked_motor_modes(&q, engaged);
        assert!(loaded[2] < 0.6, "{loaded:?}");
    }

    /// The settling time of rates `r` against a constant commanded rate 1, by the
    /// definition: after the last phase sample outside the band.
    fn naive(times: &[f64], rates: &[f64], start: f64) -> Option<f64> {
        let outside = |i: usize| (rates[i] - 1.0).abs() > SETTLING_BAND;
        match (0..rates.len()).rev().find(|&i| outside(i)) {
            None => Some(0.0),
            Some(i) if i + 1 < rates.len() => Some(times[i + 1] - start),
            Some(_) => None,
        }
    }

    fn streamed(times: &[f64], rates: &[f64]) -> Option<f64> {
        let sc = Scenario::from_json(include_str!("../../../assets/scenarios/fig13.json")).unwrap();
        let mut m = Measurer::new(&sc, &Params::default());
        for (t, r) in times.iter().zip(rates) {
            let mut s = Telemetry { t: *t, ..Telemetry::default() };
            s.pose_rate[0] = *r;
            s.pose_rate_ref[0] = 1.0;
            m.push(&s);
        }
        m.finish().settling_time
    }

    /// A 10 s θ̇ step (fig13) sampled every 10 ms for 40 s: the steady-state errors are the
    /// means over 9–10 s, before the command stops; the final ones are at the last sample.
    #[test]
    fn steady_state_is_read_in_the_last_second_of_the_command() {
        let sc = Scenario::from_json(include_str!("../../../assets/scenarios/fig13.json")).unwrap();
        let mut m = Measurer::new(&sc, &Params::default());
        for i in 0..4000 {
            let t = f64::from(i) * 0.01;
            let commanded = t < 10.0;
            let mut s = Telemetry { t, ..Telemetry::default() };
            // θ̇ lags its command by 2e-4 rad/s while it is on, x drifts 3e-3 m at 1e-4 m/s.
            s.pose_rate_ref[0] = if commanded { 0.003 } else { 0.0 };
            s.pose_rate[0] = if commanded { 0.0028 } else { 0.0 };
            s.pose_ref[0] = 0.003 * t.min(10.0);
            s.pose[0] = s.pose_ref[0] - if commanded { 0.001 } else { 0.0005 };
            s.pose[1] = if commanded { 3e-3 } else { 1e-3 };
            s.pose_rate[1] = if commanded { 1e-4 } else { 0.0 };
            m.push(&s);
        }
        let m = m.finish();
        let near = |v: Option<f64>, x: f64| v.is_some_and(|v| (v - x).abs() < 1e-12);
        assert!(near(m.steady_rate_error, 2e-4), "{:?}", m.steady_rate_error);
        assert!(near(m.steady_position_error, 0.001));
        assert_eq!(m.final_rate_error, 0.0);
        assert!((m.final_position_error - 0.0005).abs() < 1e-12);
        assert!(near(m.steady_uncommanded, 3e-3) && (m.final_uncommanded - 1e-3).abs() < 1e-12);
        assert!(near(m.steady_uncommanded_rate, 1e-4) && m.final_uncommanded_rate == 0.0);
        // A run that stopped before the window has no steady state (compared as the worst).
        let mut short = Measurer::new(&sc, &Params::default());
        short.push(&Telemetry::default());
        let short = short.finish();
        assert_eq!((short.steady_rate_error, short.steady_uncommanded), (None, None));
    }

    #[test]
    fn streamed_settling_time_is_the_definitions() {
        let times: Vec<f64> = (0..400).map(|i| f64::from(i) * 0.01).collect();
        let cases: Vec<Vec<f64>> = vec![
            // Decaying oscillation, settling inside the band.
            times.iter().map(|t| 1.0 + (-t).exp() * (20.0 * t).cos()).collect(),
            // Monotone approach from below.
            times.iter().map(|t| 1.0 - (-2.0 * t).exp()).collect(),
            // Never settles.
            times.iter().map(|t| 1.0 + 0.2 * (7.0 * t).sin()).collect(),
            // Always inside.
            vec![1.0; times.len()],
            // Outside only at the very end.
            times.iter().enumerate().map(|(i, _)| if i == 399 { 2.0 } else { 1.0 }).collect(),
            // Bursts outside, decreasing then increasing.
            times
                .iter()
                .enumerate()
                .map(|(i, _)| 1.0 + [0.3, 0.01, 0.2, 0.0, 0.06, 0.02][i % 6] * f64::from(i as u32 % 97 < 50))
                .collect(),
        ];
        for rates in &cases {
            assert_eq!(streamed(&times, rates), naive(&times, rates, 0.0));
        }
    }
}
