//! Saturation avoidance: a command governor on the operator's commanded rates (the
//! report's sec. 6, "Saturation Avoidance", and sec. 5: "it may be advisable to reduce the
//! commanded velocity when input saturation occurs").
//!
//! The governor is a scalar reference governor (Gilbert and Kolmanovsky's design, in
//! its one-step form): the commanded rates `v` that go on to the rate limits and resolved
//! rate follow the operator's `r` (after the hand controller's profile and its faults) as
//! `v ← v + κ (r − v)`, one `κ ∈ [0, 1]` per sample, so that `v` moves along the straight
//! line to the operator's command and keeps its direction. Where the operator's command
//! would not saturate the torque (its predicted demand within every limit), `κ = 1`: the
//! command passes unchanged. Otherwise `κ` is chosen *before* the torque saturates, from
//! the control law itself: the controller's output is
//! algebraic in the command, so for a candidate `κ` the sample's motor torque demand at the
//! present state is computed exactly as the plant sees it at the sample's start (the held
//! digital voltage, the analog tachometer path, back-EMF), and `κ` is the largest value
//! whose worst demand stays within [`GovernorParams::demand_fraction`] of each joint's
//! torque limit, and `v` moves no faster than a ramp of [`GovernorParams::rise_time`]
//! from rest to the larger of `r` and `v` (in rates divided by their limits). Where no `κ`
//! keeps the demand within the bound (the arm is still catching up), the one with the least
//! worst demand is taken. A slowed command is not owed back later: the operator closes the
//! loop, and a scenario's command is flown as an operator's. With no torque limit in force
//! `v = r`, bit for bit.
//!
//! Stage: (operator's rates `r`, governed rates `v`, candidate demand ratios) => (`v`).

use crate::invalid::Invalid;
use serde::{Deserialize, Serialize};

/// Whether the command governor scales the commanded rates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Governor {
    /// The command goes to the rate limits as the hand controller gives it, and a torque
    /// demand beyond the limit is clamped (the report's runs; default).
    #[default]
    Off,
    /// The commanded rates are scaled down ahead of torque saturation.
    On,
}

impl Governor {
    /// Whether it is off (for `skip_serializing_if`).
    pub fn is_off(&self) -> bool {
        *self == Governor::Off
    }
}

/// The governor's parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GovernorParams {
    /// Largest predicted motor torque demand allowed, as a fraction of each joint's torque
    /// limit in force (default `0.8`): the margin covers what the sample's prediction at its
    /// start cannot see (the analog filter and the arm moving within the sample).
    pub demand_fraction: f64,
    /// While the governor holds a command back, the governed command changes no faster
    /// than a ramp of this many seconds from rest to it (default `5`; the report's ramps,
    /// which leave saturation, take 10 s): a governor held at its bound alone chatters and
    /// excites the loaded arm's swing.
    pub rise_time: f64,
    /// How far ahead a saturation is looked at before the governor acts on it, in seconds
    /// (default `0.05`, about six samples): where the operator's command flown clamped is
    /// within every limit again at a sample within it, the saturation is a passing spike
    /// and the command passes unchanged. `0` acts on every sample's predicted saturation.
    pub horizon: f64,
}

impl Default for GovernorParams {
    fn default() -> Self {
        Self { demand_fraction: 0.8, rise_time: 5.0, horizon: 0.05 }
    }
}

/// The governor's state: serializable, part of the simulation state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct GovernorState {
    /// The governed commanded rates `v` of the last sample, `[θ̇, ẋ, ẏ]` (rad/s, m/s, m/s)
    /// or joint rates (rad/s) in the hand controller's mode; the operator's rates where
    /// the governor is off.
    pub command: [f64; 3],
    /// How long the operator's command has been let through although its predicted demand
    /// saturated (s), counted from the saturation's onset towards
    /// [`GovernorParams::horizon`]; the horizon once the governor acts, until the operator's
    /// command is admissible again (0, and left out of a snapshot, while it is).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub saturated_for: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl GovernorState {
    /// Checks every rate is within the hand controller's range.
    pub fn validate(&self) -> Result<(), Invalid> {
        let max = crate::command::OperatorCommand::MAX_RATE;
        for (i, r) in self.command.iter().enumerate() {
            crate::range::Range::new(-max, max, "")
                .check(format!("governor.command[{i}]"), *r)
                .map_err(Invalid::range("snapshot"))?;
        }
        // At most the largest horizon (1 s) and one sample period (at most 0.1 s).
        crate::range::Range::new(0.0, 1.1, "s")
            .check("governor.saturated_for", self.saturated_for)
            .map_err(Invalid::range("snapshot"))?;
        Ok(())
    }
}

/// How fast the horizon spent on saturated samples comes back while the operator's command
/// is admissible, as a fraction of the time passing: a spent horizon of 50 ms comes back in
/// 0.5 s, so spikes that recur (a lightly damped mode chattering at the limit) spend it
/// where spikes seconds apart (a step's onset and its stop) do not.
pub const RECOVERY: f64 = 0.1;

/// How far ahead a predicted saturation is flown to tell a passing spike from a lasting or
/// recurring demand, in horizons ([`GovernorParams::horizon`]).
pub const LOOKAHEAD: f64 = 3.0;

/// `|v|` with each rate divided by its limit (`θ̇`, `ẋ`, `ẏ` or the joint limit): the size
/// of a command in the units the rate limits make comparable.
pub fn size(v: &[f64; 3], limits: &[f64; 3]) -> f64 {
    v.iter().zip(limits).map(|(x, l)| (x / l) * (x / l)).sum::<f64>().sqrt()
}

/// The largest step `κ` the rise time allows from `v` towards `r` in one `sample_period`:
/// `min(1, (T / rise_time) · max(|r|, |v|) / |r − v|)` in [`size`]'s units.
pub fn step_cap(
    v: &[f64; 3],
    r: &[f64; 3],
    limits: &[f64; 3],
    sample_period: f64,
    params: &GovernorParams,
) -> f64 {
    let gap = size(&std::array::from_fn(|i| r[i] - v[i]), limits);
    if gap == 0.0 {
        return 1.0;
    }
    let reach = size(r, limits).max(size(v, limits));
    (sample_period / params.rise_time * reach / gap).min(1.0)
}

/// The governor's scale for telemetry: `1 − |r − v| / max(|r|, |v|)` in [`size`]'s
/// units, 1 when the command passes unchanged (or both are zero), `|v|/|r|` while a
/// command is held back along its direction, 0 at the start of a held-back step or stop.
pub fn scale_of(v: &[f64; 3], r: &[f64; 3], limits: &[f64; 3]) -> f64 {
    let reach = size(r, limits).max(size(v, limits));
    if reach == 0.0 {
        return 1.0;
    }
    let gap = size(&std::array::from_fn(|i| r[i] - v[i]), limits);
    (1.0 - gap / reach).clamp(0.0, 1.0)
}

/// Bisection steps for the largest admissible step (resolution `2⁻¹⁶ ≈ 1.5e-5` of the cap).
const BISECTIONS: u32 = 16;
/// Golden-section steps for the step of least demand (resolution `0.618²⁴ ≈ 1e-5`).
const GOLDEN_STEPS: u32 = 24;

/// The step for this sample: the largest `κ ∈ [lo, cap]` with `worst(κ) ≤ bound`,
/// preferring `κ ≥ 0` (towards the operator's command) to `κ < 0` (the governed command
/// shrunk towards rest, where even holding it would saturate); where none is admissible,
/// the `κ` of least `worst`. `lo ≤ 0 ≤ cap`.
///
/// `worst(κ)` is the largest `|demand| / limit` over the joints for the command at step
/// `κ`. It is the largest of affine functions' magnitudes (nearly: the inverse spring
/// bends it), so its admissible set is an interval; it is found by golden section and
/// bisection.
pub fn step(lo: f64, cap: f64, bound: f64, mut worst: impl FnMut(f64) -> f64) -> f64 {
    if worst(cap) <= bound {
        return cap;
    }
    // The least worst demand on [lo, cap] (0 where that is admissible already).
    let least = if worst(0.0) <= bound {
        0.0
    } else {
        let ratio = 0.5 * (5f64.sqrt() - 1.0);
        let (mut a, mut b) = (lo, cap);
        let mut c = b - ratio * (b - a);
        let mut d = a + ratio * (b - a);
        let (mut fc, mut fd) = (worst(c), worst(d));
        for _ in 0..GOLDEN_STEPS {
            if fc <= fd {
                b = d;
                d = c;
                fd = fc;
                c = b - ratio * (b - a);
                fc = worst(c);
            } else {
                a = c;
                c = d;
                fc = fd;
                d = a + ratio * (b - a);
                fd = worst(d);
            }
        }
        let m = 0.5 * (a + b);
        if worst(m) > bound {
            return m;
        }
        m
    };
    // Bisection between an admissible `lo` and the inadmissible `cap`.
    let (mut lo, mut hi) = (least, cap);
    for _ in 0..BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if worst(mid) <= bound {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::*;

    const BOUND: f64 = 0.8;

    #[test]
    fn an_admissible_command_passes_up_to_the_cap() {
        assert_eq!(step(0.0, 1.0, BOUND, |_| 0.1), 1.0);
        assert_eq!(step(0.0, 0.25, BOUND, |_| 0.1), 0.25);
    }

    #[test]
    fn the_largest_step_within_the_bound_is_found() {
        // Demand 0.2 held plus 1.2 per unit step: admissible up to κ = 0.5.
        let k = step(0.0, 1.0, BOUND, |x| (0.2 + 1.2 * x).abs());
        assert!((k - 0.5).abs() < 1e-4, "{k}");
        assert!(0.2 + 1.2 * k <= BOUND);
    }

    #[test]
    fn a_braking_arm_may_need_a_step_above_zero() {
        // Demand −1.5 held, rising with the step: admissible from (1.5 − 0.8)/1.2 ≈ 0.583
        // to (1.5 + 0.8)/1.2 > 1, so the cap, 1, is taken.
        assert_eq!(step(0.0, 1.0, BOUND, |x| (-1.5 + 1.2 * x).abs()), 1.0);
        // With the cap below the interval, the least demand is at the cap.
        let k = step(0.0, 0.1, BOUND, |x| (-1.5 + 1.2 * x).abs());
        assert!((k - 0.1).abs() < 1e-4, "{k}");
        // Two joints pulling apart: admissible only in [(1.5 − 0.8)/4.2, (1.5 + 0.8)/4.2].
        let worst = |x: f64| f64::max((-1.5 + 4.2 * x).abs(), (0.2 + x).abs());
        let k = step(0.0, 1.0, BOUND, worst);
        assert!((k - 2.3 / 4.2).abs() < 1e-4, "{k}");
        assert!(worst(k) <= BOUND + 1e-9);
    }

    #[test]
    fn where_holding_saturates_the_command_shrinks() {
        // Holding (κ = 0) demands 1.2; shrinking by 1/2 (κ = −0.5) would be 0.6: admissible
        // from κ = −1/3 down, and the largest admissible, −1/3, is taken.
        let k = step(-0.5, 0.2, BOUND, |x| (1.2 + 1.2 * x).abs());
        assert!((k + 1.0 / 3.0).abs() < 1e-4, "{k}");
    }

    #[test]
    fn where_nothing_is_admissible_the_least_demand_is_taken() {
        let k = step(0.0, 1.0, BOUND, |x| 1.0 + (x - 0.3).abs());
        assert!((k - 0.3).abs() < 1e-4, "{k}");
    }

    #[test]
    fn the_rise_time_caps_a_step_as_a_ramp_would() {
        let p = GovernorParams { demand_fraction: BOUND, rise_time: 2.0, horizon: 0.0 };
        let limits = [0.1, 0.5, 0.5];
        let (t, r) = (0.01, [0.0, 0.0, 0.5]);
        // From rest: one sample of a 2 s ramp, 1/200 of the way.
        assert!((step_cap(&[0.0; 3], &r, &limits, t, &p) - 0.005).abs() < 1e-15);
        // Halfway: the same absolute change, 1/100 of what is left.
        assert!((step_cap(&[0.0, 0.0, 0.25], &r, &limits, t, &p) - 0.01).abs() < 1e-15);
        // A stop from full rate takes as long; nothing left to do: no cap.
        assert!((step_cap(&r, &[0.0; 3], &limits, t, &p) - 0.005).abs() < 1e-15);
        assert_eq!(step_cap(&r, &r, &limits, t, &p), 1.0);
    }

    #[test]
    fn the_scale_reads_as_the_fraction_let_through() {
        let limits = [1.0; 3];
        assert_eq!(scale_of(&[0.0; 3], &[0.0; 3], &limits), 1.0);
        assert_eq!(scale_of(&[0.0, 0.0, 0.5], &[0.0, 0.0, 0.5], &limits), 1.0);
        assert!((scale_of(&[0.0, 0.0, 0.2], &[0.0, 0.0, 0.5], &limits) - 0.4).abs() < 1e-15);
        assert_eq!(scale_of(&[0.0, 0.0, 0.5], &[0.0; 3], &limits), 0.0);
    }
}
