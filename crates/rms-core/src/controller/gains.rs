//! Gain sets (55), (56), (58) of the modified controller.

use crate::range::{OutOfRange, Range};
use serde::{Deserialize, Serialize};

/// The four gains of the modified controller. Motor-side angles, amplifier-output volts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gains {
    /// Link position gain `K_pℓ` in 1/s².
    pub kp_link: f64,
    /// Link rate gain `K_vℓ` in 1/s.
    pub kv_link: f64,
    /// Motor position gain `k_p` in V/rad.
    pub kp_motor: f64,
    /// Motor rate gain `k_v` in V s/rad.
    pub kv_motor: f64,
}

/// The report's named gain sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GainSet {
    /// Gain 1 (55): the existing RMS motor gains and low link gains, `1, 2, 0.1764, 3.53`.
    Gain1,
    /// Gain 2 (56): higher motor position gain, lower rate gain, higher link gains, `5, 4.5, 4, 0.1`.
    Gain2,
    /// Gain 3 (58): relatively low gains for configuration (57), `0.25, 1, 1, 0.1`.
    Gain3,
}

impl GainSet {
    /// All named sets, in the report's order.
    pub const ALL: [GainSet; 3] = [GainSet::Gain1, GainSet::Gain2, GainSet::Gain3];

    /// The gains of this set.
    pub fn gains(self) -> Gains {
        match self {
            GainSet::Gain1 => Gains { kp_link: 1.0, kv_link: 2.0, kp_motor: 0.1764, kv_motor: 3.53 },
            GainSet::Gain2 => Gains { kp_link: 5.0, kv_link: 4.5, kp_motor: 4.0, kv_motor: 0.1 },
            GainSet::Gain3 => Gains { kp_link: 0.25, kv_link: 1.0, kp_motor: 1.0, kv_motor: 0.1 },
        }
    }

    /// The report's name, e.g. `Gain 2`.
    pub fn label(self) -> &'static str {
        match self {
            GainSet::Gain1 => "Gain 1",
            GainSet::Gain2 => "Gain 2",
            GainSet::Gain3 => "Gain 3",
        }
    }
}

impl Default for Gains {
    fn default() -> Self {
        GainSet::Gain2.gains()
    }
}

impl Gains {
    /// Largest magnitude a gain may have (a typed gain beyond it is rejected).
    pub const MAX: f64 = 1e6;

    /// Checks that every gain is finite and in `[0, MAX]`; the error names the gain
    /// (`gains.kp_link`, …), its value and unit.
    pub fn validate(&self) -> Result<(), OutOfRange> {
        for (name, unit, v) in [
            ("kp_link", "1/s²", self.kp_link),
            ("kv_link", "1/s", self.kv_link),
            ("kp_motor", "V/rad", self.kp_motor),
            ("kv_motor", "V s/rad", self.kv_motor),
        ] {
            Range::new(0.0, Self::MAX, unit).check(format!("gains.{name}"), v)?;
        }
        Ok(())
    }

    /// The named set these gains equal, if any.
    pub fn preset(&self) -> Option<GainSet> {
        GainSet::ALL.into_iter().find(|g| g.gains() == *self)
    }
}
