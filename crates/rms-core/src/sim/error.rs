//! Why a run stops, and the errors of creating or driving one.

use super::MAX_SAMPLES;
use crate::invalid::Invalid;
use crate::params::ParamError;
use crate::range::{OutOfRange, short};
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
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A bad parameter set.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// A bad scenario, command, setting or fault.
    #[error(transparent)]
    Input(#[from] Invalid),
    /// A scenario longer than [`MAX_SAMPLES`] samples.
    #[error(
        "scenario `duration` = {} s at `numerics.sample_period` = {} s is {} samples: at most {MAX_SAMPLES:e}",
        short(*duration),
        short(*sample_period),
        short((duration / sample_period).ceil())
    )]
    TooLong {
        /// The scenario's duration, s.
        duration: f64,
        /// The sample period, s.
        sample_period: f64,
    },
    /// A saved run that cannot be restored.
    #[error("snapshot: {0}")]
    Snapshot(BadSnapshot),
    /// An event's time that is not finite.
    #[error("event time {0} is not finite")]
    EventTime(f64),
    /// A recorded event of a restored run that is not valid.
    #[error("applied event {index}: {problem}")]
    AppliedEvent {
        /// Its place in the record.
        index: usize,
        /// What is wrong with it.
        problem: BadEvent,
    },
    /// The run has stopped.
    #[error(transparent)]
    Stopped(#[from] StopReason),
    /// A run whose closed loop is not linearized (what is missing, in words).
    #[error("cannot linearize {0}")]
    Linearize(&'static str),
}

/// What is wrong with a saved run's state.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BadSnapshot {
    /// Its settings, hand-controller command or faults.
    #[error(transparent)]
    Input(#[from] Invalid),
    /// A sample index beyond the longest run.
    #[error("sample {0} is beyond the longest run ({MAX_SAMPLES:e} samples)")]
    Sample(u64),
    /// A plant state with a NaN or an infinity.
    #[error("plant state is not finite")]
    Plant,
    /// A controller state or desired angle with a NaN or an infinity.
    #[error("loop state or desired angles not finite")]
    Loop,
    /// A link-state observer's state with a NaN or an infinity.
    #[error("observer state is not finite")]
    Observer,
    /// The last command's time, beyond the longest latency ahead of the snapshot.
    #[error("{0} (a command's time, at most the longest latency ahead)")]
    LastCommand(OutOfRange),
    /// The command shaper's starting rates.
    #[error("{0}")]
    ShaperFrom(OutOfRange),
    /// The command shaper's time, after the snapshot's.
    #[error("{0} (the time of the last command, at most the snapshot's)")]
    ShaperSince(OutOfRange),
    /// A state beyond the runaway limits.
    #[error("state out of bounds: {0}")]
    Bounds(StopReason),
    /// A state whose telemetry is not finite.
    #[error("the state gives a non-finite {quantity} ({value})")]
    NonFinite {
        /// The quantity, e.g. `end-effector pose`.
        quantity: String,
        /// Its value.
        value: f64,
    },
    /// A pending event that cannot be scheduled.
    #[error("{0}")]
    Pending(Box<SimError>),
}

/// What is wrong with a recorded event.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BadEvent {
    /// Its time is not finite, before the one before it, or after the snapshot.
    #[error(
        "time {} s is not in [{}, {}] s (in order, not after the snapshot)",
        short(*at),
        short(*last),
        short(*now)
    )]
    Time {
        /// Its time, s.
        at: f64,
        /// The time of the event before it, s.
        last: f64,
        /// The snapshot's time, s.
        now: f64,
    },
    /// Its action is not valid.
    #[error(transparent)]
    Action(#[from] Invalid),
}
