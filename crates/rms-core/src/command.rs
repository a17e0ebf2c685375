//! The operator's command: hand-controller rates and the profile that shapes a change
//! (sec. 4, "Command Trajectory Smoothing"; ramp (50)-(52)).
//!
//! Stage: (operator target, time) => (commanded rate `V_des` or joint rates, before limits).

use crate::invalid::Invalid;
use crate::math::exp;
use crate::range::{OutOfRange, Range};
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
    /// Checks the profile's time is in `[1e-3, 1e4]` s; the error's field is
    /// `profile.time` or `profile.tau`.
    pub fn validate(&self) -> Result<(), OutOfRange> {
        let (name, v) = match *self {
            Profile::Step => return Ok(()),
            Profile::Ramp { time } | Profile::RampedAcceleration { time } => ("profile.time", time),
            Profile::Exponential { tau } => ("profile.tau", tau),
        };
        Range::new(1e-3, 1e4, "s").check(name, v)
    }

    /// Fraction of the change done `elapsed` seconds after it began, in `[0, 1]`.
    fn progress(&self, elapsed: f64) -> f64 {
        match *self {
            Profile::Step => 1.0,
            Profile::Ramp { time } => crate::math::clamp(elapsed / time, 0.0, 1.0),
            Profile::Exponential { tau } => 1.0 - exp(-elapsed.max(0.0) / tau),
            Profile::RampedAcceleration { time } => {
                let u = crate::math::clamp(elapsed / time, 0.0, 1.0);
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
    /// Largest hand-controller rate in rad/s or m/s (far beyond any rate limit, which
    /// lowers a command to at most 10 rad/s or m/s).
    pub const MAX_RATE: f64 = 100.0;

    /// Checks every rate is in `[-MAX_RATE, MAX_RATE]` and the profile valid.
    pub fn validate(&self) -> Result<(), Invalid> {
        let unit = match self.mode {
            CommandMode::Cartesian => ["rad/s", "m/s", "m/s"],
            CommandMode::Joint => ["rad/s"; 3],
        };
        for (i, r) in self.rates.iter().enumerate() {
            Range::new(-Self::MAX_RATE, Self::MAX_RATE, unit[i])
                .check(format!("rates[{i}]"), *r)
                .map_err(Invalid::range("operator command"))?;
        }
        self.profile.validate().map_err(Invalid::range("operator command"))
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
