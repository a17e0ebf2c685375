//! Scenarios: a run of the report (section 5) as data.
//!
//! A scenario names the payload, the initial configuration, the command (axis, level,
//! profile, timing), the controller and its gains, fidelity, torque limit and duration.

use crate::command::{CommandMode, OperatorCommand, Profile};
use crate::controller::{ControlSettings, ControllerKind, Fidelity, GainSet, Gains};
use crate::filters::TachFilterKind;
use serde::{Deserialize, Serialize};

/// The commanded coordinate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    /// End-effector orientation rate `θ̇` (rad/s).
    Theta,
    /// End-effector `ẋ` (m/s).
    X,
    /// End-effector `ẏ` (m/s).
    Y,
    /// Joint 1 rate (rad/s), single-joint mode.
    Joint1,
    /// Joint 2 rate (rad/s), single-joint mode.
    Joint2,
    /// Joint 3 rate (rad/s), single-joint mode.
    Joint3,
}

impl Axis {
    /// The command mode and the index of the commanded rate.
    pub fn mode_and_index(self) -> (CommandMode, usize) {
        match self {
            Axis::Theta => (CommandMode::Cartesian, 0),
            Axis::X => (CommandMode::Cartesian, 1),
            Axis::Y => (CommandMode::Cartesian, 2),
            Axis::Joint1 => (CommandMode::Joint, 0),
            Axis::Joint2 => (CommandMode::Joint, 1),
            Axis::Joint3 => (CommandMode::Joint, 2),
        }
    }

    /// Short name as used in the report (`θ`, `x`, `y`, `joint 1`, …).
    pub fn label(self) -> &'static str {
        match self {
            Axis::Theta => "θ",
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Joint1 => "joint 1",
            Axis::Joint2 => "joint 2",
            Axis::Joint3 => "joint 3",
        }
    }
}

/// The scenario's command: one axis stepped or shaped to a level, optionally back to zero.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioCommand {
    /// The commanded coordinate.
    pub axis: Axis,
    /// Target level in rad/s or m/s.
    pub level: f64,
    /// Profile of the change (default step).
    #[serde(default)]
    pub profile: Profile,
    /// Time of the command in s (default `0`).
    #[serde(default)]
    pub start: f64,
    /// Seconds after `start` at which the command returns to zero, with the same profile
    /// (none: held to the end).
    #[serde(default)]
    pub hold: Option<f64>,
}

/// Either a named gain set or custom gains.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum GainChoice {
    /// One of the report's sets, `"gain1"`, `"gain2"` or `"gain3"`.
    Named(GainSet),
    /// Custom gains.
    Custom(Gains),
}

impl GainChoice {
    /// The gains chosen.
    pub fn gains(&self) -> Gains {
        match self {
            GainChoice::Named(g) => g.gains(),
            GainChoice::Custom(g) => *g,
        }
    }
}

impl Default for GainChoice {
    fn default() -> Self {
        GainChoice::Named(GainSet::Gain2)
    }
}

fn default_true() -> bool {
    true
}

/// A run: initial conditions, command and controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name, e.g. `fig13`.
    pub name: String,
    /// The report's caption, e.g. `Step θ Velocity with Modified Controller (Gain 2)`.
    pub title: String,
    /// Baseline payload held.
    pub payload: bool,
    /// Initial link angles `θℓ(0)` in rad, e.g. (53) `[-0.6242, 1.3002, -0.6260]`.
    pub initial_angles: [f64; 3],
    /// Initial gear deflections `θm(0) − N θℓ(0)` in rad, motor side (default zero).
    #[serde(default)]
    pub initial_gear_deflection: [f64; 3],
    /// The command.
    pub command: ScenarioCommand,
    /// Joint controller.
    pub controller: ControllerKind,
    /// Gains of the modified controller (default Gain 2; unused by the RMS controller).
    #[serde(default)]
    pub gains: GainChoice,
    /// Model fidelity.
    pub fidelity: Fidelity,
    /// Motor torque saturation on (default `true`).
    #[serde(default = "default_true")]
    pub torque_limit: bool,
    /// High-frequency filter (default `H`).
    #[serde(default)]
    pub filter: TachFilterKind,
    /// Duration in s.
    pub duration: f64,
}

impl Scenario {
    /// Parses and validates a scenario file.
    pub fn from_json(text: &str) -> Result<Self, String> {
        let s: Scenario = serde_json::from_str(text).map_err(|e| format!("invalid scenario: {e}"))?;
        s.validate()?;
        Ok(s)
    }

    /// Checks the numbers of the scenario; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        let finite = |name: &str, v: f64| {
            if v.is_finite() { Ok(()) } else { Err(format!("scenario `{name}` = {v} must be finite")) }
        };
        for (i, a) in self.initial_angles.iter().enumerate() {
            finite(&format!("initial_angles[{i}]"), *a)?;
            if a.abs() > 10.0 {
                return Err(format!(
                    "scenario `initial_angles[{i}]` = {a} rad is out of range: |angle| <= 10"
                ));
            }
        }
        for (i, d) in self.initial_gear_deflection.iter().enumerate() {
            finite(&format!("initial_gear_deflection[{i}]"), *d)?;
        }
        finite("command.level", self.command.level)?;
        if self.command.level.abs() > 1e3 {
            return Err(format!(
                "scenario `command.level` = {} is out of range: |level| <= 1000",
                self.command.level
            ));
        }
        if !(self.command.start.is_finite() && self.command.start >= 0.0) {
            return Err(format!("scenario `command.start` = {} s must be >= 0", self.command.start));
        }
        if let Some(h) = self.command.hold
            && !(h.is_finite() && h > 0.0)
        {
            return Err(format!("scenario `command.hold` = {h} s must be > 0"));
        }
        self.command.profile.validate().map_err(|e| format!("scenario `command.profile`: {e}"))?;
        self.gains.gains().validate().map_err(|e| format!("scenario `gains`: {e}"))?;
        if !(self.duration.is_finite() && self.duration > 0.0 && self.duration <= 1e5) {
            return Err(format!(
                "scenario `duration` = {} s is out of range: must be in (0, 100000]",
                self.duration
            ));
        }
        Ok(())
    }

    /// The controller settings this scenario asks for.
    pub fn settings(&self) -> ControlSettings {
        ControlSettings {
            controller: self.controller,
            gains: self.gains.gains(),
            filter: self.filter,
            fidelity: self.fidelity,
            torque_limit: self.torque_limit,
            payload: self.payload,
            ..ControlSettings::default()
        }
    }

    /// The operator commands of the scenario, each with its time in s.
    pub fn operator_commands(&self) -> Vec<(f64, OperatorCommand)> {
        let (mode, index) = self.command.axis.mode_and_index();
        let mut rates = [0.0; 3];
        rates[index] = self.command.level;
        let profile = self.command.profile;
        let mut out = vec![(self.command.start, OperatorCommand { mode, rates, profile })];
        if let Some(hold) = self.command.hold {
            out.push((self.command.start + hold, OperatorCommand { mode, rates: [0.0; 3], profile }));
        }
        out
    }
}
