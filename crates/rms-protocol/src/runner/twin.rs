//! The second run of a side-by-side comparison.

use super::pending::Pending;
use rms_core::{Action, ControlSettings, Simulation, Snapshot, StopReason};
use serde::{Deserialize, Serialize};

/// A controller and its gains: the second of a side-by-side comparison.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerChoice {
    /// The joint controller.
    pub controller: rms_core::ControllerKind,
    /// Its gains (used by the modified controller).
    pub gains: rms_core::Gains,
}

impl ControllerChoice {
    /// `settings` with this controller and these gains.
    pub fn applied_to(&self, settings: ControlSettings) -> ControlSettings {
        ControlSettings { controller: self.controller, gains: self.gains, ..settings }
    }

    /// `RMS` or `modified (K_pℓ 5, K_vℓ 4.5, k_p 4, k_v 0.1)`, or the gain set's name.
    pub fn label(&self) -> String {
        match self.controller {
            rms_core::ControllerKind::Rms => "RMS".into(),
            rms_core::ControllerKind::Off => "off".into(),
            rms_core::ControllerKind::Modified => {
                match rms_core::GainSet::ALL.iter().find(|s| s.gains() == self.gains) {
                    Some(set) => format!("modified, {}", set.label()),
                    None => format!(
                        "modified (K_pℓ {}, K_vℓ {}, k_p {}, k_v {})",
                        self.gains.kp_link, self.gains.kv_link, self.gains.kp_motor, self.gains.kv_motor
                    ),
                }
            }
        }
    }
}

/// The second run of a side-by-side comparison, as the status reports it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TwinStatus {
    /// Its controller and gains.
    pub with: ControllerChoice,
    /// Its settings in force.
    pub settings: ControlSettings,
    /// Set once it has stopped (the first run goes on).
    pub stopped: Option<StopReason>,
}

/// The second run of a side-by-side comparison: the same start and operator input, its
/// own controller and gains. It steps with the first, sample for sample; its samples are
/// kept in a buffer of their own that thins in the same pattern, so the batches line up.
#[derive(Debug)]
pub(crate) struct Twin {
    pub(crate) with: ControllerChoice,
    pub(crate) sim: Simulation,
    pub(crate) pending: Pending,
}

/// A twin as a checkpoint holds it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TwinCheckpoint {
    pub(crate) with: ControllerChoice,
    pub(crate) now: Snapshot,
}

impl Twin {
    /// The twin of a run at `state`: the same state under its own controller and gains
    /// (in any settings event still pending too).
    pub(crate) fn at(state: &Snapshot, with: ControllerChoice) -> Result<Self, String> {
        with.gains.validate().map_err(|e| e.to_string())?;
        let mut s = state.clone();
        s.state.settings = with.applied_to(s.state.settings);
        for e in &mut s.state.pending {
            if let Action::Settings { settings } = &mut e.action {
                *settings = with.applied_to(*settings);
            }
        }
        let sim = Simulation::from_snapshot(s).map_err(|e| e.to_string())?;
        let mut pending = Pending::default();
        pending.push(*sim.telemetry());
        Ok(Self { with, sim, pending })
    }

    pub(crate) fn status(&self) -> TwinStatus {
        TwinStatus { with: self.with, settings: *self.sim.settings(), stopped: self.sim.stopped().cloned() }
    }
}
