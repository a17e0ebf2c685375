//! The state that evolves, and a saved run.

use super::{Event, StopReason};
use crate::command::CommandShaper;
use crate::controller::LoopState;
use crate::fault::Faults;
use crate::governor::{Governor, GovernorState};
use crate::observer::ObserverState;
use crate::params::Params;
use crate::plant::PlantState;
use crate::settings::ControlSettings;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Everything that evolves: serializable, so that a run saved at time t and restored
/// continues with the same bits as an uninterrupted run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimState {
    /// Index of the next controller sample; the simulated time is `sample · T`.
    pub sample: u64,
    /// The plant's continuous state.
    pub plant: PlantState,
    /// The joint loop's sampled state.
    pub loop_state: LoopState,
    /// The integrated desired link angles `θℓ,des` in rad.
    pub q_des: Vector3<f64>,
    /// The settings in force.
    pub settings: ControlSettings,
    /// The hand-controller profile state.
    pub shaper: CommandShaper,
    /// Events not yet applied, in time order.
    pub pending: Vec<Event>,
    /// Set once the run has stopped.
    pub stopped: Option<StopReason>,
    /// The faults in force (none in a snapshot of before they existed).
    #[serde(default)]
    pub faults: Faults,
    /// When the latest command given through [`crate::Simulation::set_operator_command`] takes
    /// effect, s: a later one never takes effect before it.
    #[serde(default)]
    pub last_command: f64,
    /// The command governor's state (at scale 1 in a snapshot of before it existed).
    #[serde(default)]
    pub governor: GovernorState,
    /// The link-state observer's state where the link states are observed (absent where
    /// they are measured, and in a snapshot of before it existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub observer: Option<ObserverState>,
    /// The passivity monitor's margin in J ([`crate::passivity`]): the energy supplied
    /// through the motors less the rise in mechanical energy, summed over the samples run
    /// (each sample's balance is taken under the parameters and settings of that sample, so
    /// an event between samples, such as a payload released, does not enter it). Zero in a
    /// snapshot of before it existed (and left out of one where it is zero, as at every
    /// start). Not in [`SimState::bits`]: nothing reads it back.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub passivity_margin: f64,
    /// The adaptive scheme's step proposed for the next sample, in s (`numerics.scheme =
    /// "adaptive"`): zero before its first sample, under the fixed scheme, and in a snapshot
    /// of before it existed (left out of one where it is zero); in [`SimState::bits`] where
    /// it is not zero.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub plant_step: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl SimState {
    /// Every floating-point number of the state as its bit pattern, in a fixed order:
    /// two runs ended in the same bits exactly when these are equal.
    pub fn bits(&self) -> Vec<u64> {
        let p = &self.plant;
        let l = &self.loop_state;
        let vectors = [p.ql, p.qld, p.qm, p.qmd, self.q_des, l.z, l.trim, l.prev_qm, l.prev_qmd_des];
        let mut out: Vec<u64> = vectors.iter().flat_map(|v| v.iter().map(|x| x.to_bits())).collect();
        out.extend(p.filter.iter().flatten().map(|x| x.to_bits()));
        // The governor's command where it is on (off, it is the operator's and is left
        // out, so the digests of runs without it are what they were before it existed).
        if self.settings.governor == Governor::On {
            out.extend(self.governor.command.iter().map(|x| x.to_bits()));
            out.push(self.governor.saturated_for.to_bits());
        }
        // The observer's model where it runs (absent, the digests are what they were).
        if let Some(o) = &self.observer {
            let m = &o.model;
            for v in [m.ql, m.qld, m.qm, m.qmd] {
                out.extend(v.iter().map(|x| x.to_bits()));
            }
            out.extend(m.filter.iter().flatten().map(|x| x.to_bits()));
        }
        if self.plant_step != 0.0 {
            out.push(self.plant_step.to_bits());
        }
        out.push(self.sample);
        out
    }
}

/// A saved run: parameters and state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    /// The parameter set (read by [`Params::recorded`]: one naming no scheme was made under
    /// the fixed scheme).
    #[serde(deserialize_with = "Params::recorded")]
    pub params: Params,
    /// The state.
    pub state: SimState,
}
