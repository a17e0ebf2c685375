//! What a user chooses of the observer: whether the controller reads it, and its gains (no
//! dependence on the rest of the core, which reads them).

use serde::{Deserialize, Serialize};

/// Which link states the modified controller reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum LinkStates {
    /// The link angles and rates exactly, as the report's runs (default).
    #[default]
    Measured,
    /// The observer's estimates from the motor measurements.
    Observed,
}

impl LinkStates {
    /// Whether they are measured (for `skip_serializing_if`).
    pub fn is_measured(&self) -> bool {
        *self == LinkStates::Measured
    }
}

/// The observer's gains.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObserverParams {
    /// `α`: the share of a sample's spring torque innovation taken into the estimate
    /// (default `0.5`; 0.01–1.5).
    pub torque_gain: f64,
    /// `β`: the link rate correction per sample, as a share of the link-angle correction
    /// over the sample period (default `0.05`; 0–1).
    pub rate_gain: f64,
}

impl Default for ObserverParams {
    fn default() -> Self {
        Self { torque_gain: 0.5, rate_gain: 0.05 }
    }
}
