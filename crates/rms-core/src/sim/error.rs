//! Why a run stops, and the errors of creating or driving one.

use crate::params::ParamError;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Why a run stopped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StopReason {
    /// Simulated time in s at which the bad value was found.
    pub t: f64,
    /// The quantity, e.g. `motor rate of joint 2`.
    pub quantity: String,
    /// Its value (may be NaN or infinite; in JSON then `"NaN"`, `"inf"` or `"-inf"`).
    #[serde(with = "non_finite")]
    pub value: f64,
    /// The bound it passed, if it was a runaway rather than a non-finite value.
    pub limit: Option<f64>,
}

impl fmt::Display for StopReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.limit {
            Some(limit) => write!(
                f,
                "simulation stopped at t = {:.4} s: {} = {:.6e} is beyond the runaway limit {:e}",
                self.t, self.quantity, self.value, limit
            ),
            None => write!(
                f,
                "simulation stopped at t = {:.4} s: {} is not finite ({})",
                self.t, self.quantity, self.value
            ),
        }
    }
}

impl std::error::Error for StopReason {}

/// Serde for an `f64` that may be non-finite: JSON has no NaN or infinity, so those are
/// written as the strings `"NaN"`, `"inf"`, `"-inf"`.
mod non_finite {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_f64(*v)
        } else if v.is_nan() {
            s.serialize_str("NaN")
        } else if *v > 0.0 {
            s.serialize_str("inf")
        } else {
            s.serialize_str("-inf")
        }
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Repr {
        Number(f64),
        Text(String),
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        match Repr::deserialize(d)? {
            Repr::Number(v) => Ok(v),
            Repr::Text(t) => match t.as_str() {
                "NaN" => Ok(f64::NAN),
                "inf" => Ok(f64::INFINITY),
                "-inf" => Ok(f64::NEG_INFINITY),
                other => Err(serde::de::Error::custom(format!(
                    "expected a number, \"NaN\", \"inf\" or \"-inf\", got \"{other}\""
                ))),
            },
        }
    }
}

/// Errors creating or driving a simulation.
#[derive(Debug, Clone, PartialEq)]
pub enum SimError {
    /// A bad parameter set.
    Params(ParamError),
    /// A bad scenario, command or setting.
    Input(String),
    /// The run has stopped.
    Stopped(StopReason),
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::Params(e) => e.fmt(f),
            SimError::Input(e) => f.write_str(e),
            SimError::Stopped(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for SimError {}

impl From<ParamError> for SimError {
    fn from(e: ParamError) -> Self {
        SimError::Params(e)
    }
}

impl From<StopReason> for SimError {
    fn from(e: StopReason) -> Self {
        SimError::Stopped(e)
    }
}
