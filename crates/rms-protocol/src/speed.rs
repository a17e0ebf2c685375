//! How fast simulated time runs against the wall clock.

use serde::{Deserialize, Serialize};

/// How fast simulated time runs against the wall clock.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Speed {
    /// A multiple of real time.
    Times {
        /// Simulated seconds per wall-clock second, in `(0, 1000]`.
        multiple: f64,
    },
    /// As fast as the machine steps, within each tick's time budget.
    AsFastAsPossible,
}

impl Speed {
    /// The choices the UI offers: 0.1×, 0.25×, 0.5×, 1×, 2×, 5×, 10×, as fast as possible.
    pub const CHOICES: [Speed; 8] = [
        Speed::Times { multiple: 0.1 },
        Speed::Times { multiple: 0.25 },
        Speed::Times { multiple: 0.5 },
        Speed::Times { multiple: 1.0 },
        Speed::Times { multiple: 2.0 },
        Speed::Times { multiple: 5.0 },
        Speed::Times { multiple: 10.0 },
        Speed::AsFastAsPossible,
    ];

    /// A short label, e.g. `0.25×` or `max`.
    pub fn label(&self) -> String {
        match self {
            Speed::Times { multiple } => format!("{multiple}×"),
            Speed::AsFastAsPossible => "max".to_string(),
        }
    }

    /// Checks the multiple is finite and in `(0, 1000]`.
    pub fn validate(&self) -> Result<(), SpeedError> {
        match *self {
            Speed::Times { multiple } if !(multiple.is_finite() && multiple > 0.0 && multiple <= 1000.0) => {
                Err(SpeedError { multiple })
            }
            _ => Ok(()),
        }
    }
}

/// A pace outside `(0, 1000]` times real time.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("speed {multiple}× is out of range: must be in (0, 1000]")]
pub struct SpeedError {
    /// The multiple given.
    pub multiple: f64,
}

impl Default for Speed {
    fn default() -> Self {
        Speed::Times { multiple: 1.0 }
    }
}
