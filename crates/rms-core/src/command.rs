//! The operator's command: hand-controller rates and the profile that shapes a change
//! (sec. 4, "Command Trajectory Smoothing"; ramp (50)-(52)).
//!
//! Stage: (operator target, time) => (commanded rate `V_des` or joint rates, before limits).

use crate::math::exp;
use serde::{Deserialize, Serialize};

/// Where the hand-controller rates are expressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum CommandMode {
    /// `[θ̇, ẋ, ẏ]` at the point of resolution (rad/s, m/s, m/s), resolved rate (default).
    #[default]
    Cartesian,
    /// Joint rates `θ̇ℓ,des` in rad/s (single-joint mode).
    Joint,
}

/// How the commanded rate moves to a new hand-controller target.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Profile {
    /// Jump to the target at once (default).
    #[default]
    Step,
    /// Move linearly to the target over `time` seconds (50)-(52).
    Ramp {
        /// Ramp time `T` in s.
        time: f64,
    },
    /// Approach the target exponentially with time constant `tau` seconds.
    Exponential {
        /// Time constant in s.
        tau: f64,
    },
    /// Ramped acceleration: the rate follows `(t/T)²` of the change, reaching it at `time`.
    RampedAcceleration {
        /// Time `T` in s to reach the target.
        time: f64,
    },
}

impl Profile {
    /// Checks the profile's time is finite and positive.
    pub fn validate(&self) -> Result<(), String> {
        let (name, v) = match *self {
            Profile::Step => return Ok(()),
            Profile::Ramp { time } => ("ramp time", time),
            Profile::Exponential { tau } => ("exponential time constant", tau),
            Profile::RampedAcceleration { time } => ("ramped-acceleration time", time),
        };
        if v.is_finite() && v > 0.0 && v <= 1e4 {
            Ok(())
        } else {
            Err(format!("{name} = {v} s is out of range: must be in (0, 10000] s"))
        }
    }

    /// Fraction of the change done `elapsed` seconds after it began, in `[0, 1]`.
    fn progress(&self, elapsed: f64) -> f64 {
        match *self {
            Profile::Step => 1.0,
            Profile::Ramp { time } => (elapsed / time).clamp(0.0, 1.0),
            Profile::Exponential { tau } => 1.0 - exp(-elapsed.max(0.0) / tau),
            Profile::RampedAcceleration { time } => {
                let u = (elapsed / time).clamp(0.0, 1.0);
                u * u
            }
        }
    }
}

/// One hand-controller setting: the rates the operator holds, in a mode, with a profile.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct OperatorCommand {
    /// Cartesian or joint rates.
    pub mode: CommandMode,
    /// Target rates: `[θ̇, ẋ, ẏ]` (rad/s, m/s, m/s) or joint rates (rad/s).
    pub rates: [f64; 3],
    /// How the commanded rate moves to the target.
    pub profile: Profile,
}

impl OperatorCommand {
    /// Checks every rate is finite and the profile valid.
    pub fn validate(&self) -> Result<(), String> {
        for (i, r) in self.rates.iter().enumerate() {
            if !r.is_finite() || r.abs() > 1e3 {
                return Err(format!(
                    "operator rate [{i}] = {r} is out of range: must be finite, |rate| <= 1000"
                ));
            }
        }
        self.profile.validate()
    }
}

/// The profile generator's state: serializable, part of the simulation state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct CommandShaper {
    /// Rates at the last change.
    pub from: [f64; 3],
    /// The operator's current command.
    pub command: OperatorCommand,
    /// Time of the last change in s.
    pub since: f64,
}

impl CommandShaper {
    /// The commanded rates at time `t` (s), before any limit.
    pub fn rates(&self, t: f64) -> [f64; 3] {
        let k = self.command.profile.progress(t - self.since);
        std::array::from_fn(|i| self.from[i] + (self.command.rates[i] - self.from[i]) * k)
    }

    /// Takes a new operator command at time `t`: the profile starts from the rates
    /// commanded now, so the commanded rate is continuous except for steps. A change of
    /// mode starts from zero.
    pub fn set(&mut self, command: OperatorCommand, t: f64) {
        self.from = if command.mode == self.command.mode { self.rates(t) } else { [0.0; 3] };
        self.command = command;
        self.since = t;
    }
}
