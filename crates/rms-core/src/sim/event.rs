//! Events: what happens to a run at a given time (the operator's and the scenario's
//! hand-controller commands, settings, faults).

use crate::command::OperatorCommand;
use crate::fault::Fault;
use crate::settings::ControlSettings;
use serde::{Deserialize, Serialize};

/// Something that happens to a run at a given time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Action {
    /// The operator moves the hand controller.
    Operator {
        /// The new hand-controller command.
        command: OperatorCommand,
    },
    /// The scenario's own hand-controller command (its step and the step's end). It runs
    /// until the operator takes over: a command given through
    /// [`crate::Simulation::set_operator_command`] drops those due after it takes effect. Applied,
    /// it is logged as the [`Action::Operator`] it then is.
    Scenario {
        /// The scenario's hand-controller command.
        command: OperatorCommand,
    },
    /// The controller or plant settings change.
    Settings {
        /// The new settings.
        settings: ControlSettings,
    },
    /// A fault or training condition starts ([`crate::fault`]).
    Fault {
        /// The fault.
        fault: Fault,
    },
    /// Every fault is cleared.
    ClearFaults,
}

impl Action {
    /// Checks the action's numbers.
    pub fn validate(&self) -> Result<(), crate::Invalid> {
        match self {
            Action::Operator { command } | Action::Scenario { command } => command.validate(),
            Action::Settings { settings } => settings.validate(),
            Action::Fault { fault } => fault.validate(),
            Action::ClearFaults => Ok(()),
        }
    }
}

/// An action at a time: it takes effect at the first controller sample at or after `at`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Event {
    /// Time in s.
    pub at: f64,
    /// What happens.
    pub action: Action,
}
