//! Scenarios: a run of the report (section 5) as data.
//!
//! A scenario names the payload, the initial configuration, the command (axis, level,
//! profile, timing), the controller and its gains, fidelity, torque limit and duration.

use crate::command::{CommandMode, OperatorCommand, Profile};
use crate::controller::gains::{GainSet, Gains};
use crate::invalid::Invalid;
use crate::range::{OutOfRange, Range};
use crate::settings::{
    ControlSettings, ControllerKind, Fidelity, Governor, LinkFriction, LinkStates, TachFilterKind,
};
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

/// Either a named gain set or custom gains: in JSON the name (`"gain1"`, `"gain2"`,
/// `"gain3"`) or an object of the four gains.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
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

/// By the JSON type: a string is a set's name, an object the four gains, so that a typo
/// inside custom gains names the field (an untagged enum would only say that no variant
/// matched).
impl<'de> Deserialize<'de> for GainChoice {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Choice;
        impl<'de> serde::de::Visitor<'de> for Choice {
            type Value = GainChoice;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(
                    "\"gain1\", \"gain2\", \"gain3\" or an object of kp_link, kv_link, kp_motor, kv_motor",
                )
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<GainChoice, E> {
                GainSet::deserialize(serde::de::value::StrDeserializer::<E>::new(v)).map(GainChoice::Named)
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<GainChoice, A::Error> {
                Gains::deserialize(serde::de::value::MapAccessDeserializer::new(map)).map(GainChoice::Custom)
            }
        }
        d.deserialize_any(Choice)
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
    /// How the links' friction acts (default sticking; `discontinuous` as the report has it).
    #[serde(default)]
    pub link_friction: LinkFriction,
    /// The command governor (default off, the report's runs).
    #[serde(default, skip_serializing_if = "Governor::is_off")]
    pub governor: Governor,
    /// The link states the modified controller reads (default measured, the report's runs;
    /// `observed`: the link-state observer's estimates, [`crate::observer`]).
    #[serde(default, skip_serializing_if = "LinkStates::is_measured")]
    pub link_states: LinkStates,
    /// The controller's model of the plant, as factors on the plant's values (absent: the
    /// parameters' `controller`, exact by default); present, it replaces those for the run
    /// (e.g. `"model": {"mass": 1.2}`, the other factors 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<crate::params::ControllerModel>,
    /// Duration in s.
    pub duration: f64,
}

impl Scenario {
    /// Parses and validates a scenario file.
    pub fn from_json(text: &str) -> Result<Self, Invalid> {
        let s: Scenario =
            crate::json::from_str(text).map_err(|error| Invalid::Json { what: "scenario", error })?;
        s.validate()?;
        Ok(s)
    }

    /// Longest run in s.
    pub const MAX_DURATION: f64 = 1e5;

    /// Checks the numbers of the scenario; the error names the field, its value, unit and
    /// allowed range.
    pub fn validate(&self) -> Result<(), Invalid> {
        self.check().map_err(Invalid::range("scenario"))
    }

    fn check(&self) -> Result<(), OutOfRange> {
        let angle = Range::new(-10.0, 10.0, "rad");
        for (i, a) in self.initial_angles.iter().enumerate() {
            angle.check(format!("initial_angles[{i}]"), *a)?;
        }
        let deflection = Range::new(-100.0, 100.0, "rad");
        for (i, d) in self.initial_gear_deflection.iter().enumerate() {
            deflection.check(format!("initial_gear_deflection[{i}]"), *d)?;
        }
        let unit = match self.command.axis {
            Axis::X | Axis::Y => "m/s",
            _ => "rad/s",
        };
        Range::new(-OperatorCommand::MAX_RATE, OperatorCommand::MAX_RATE, unit)
            .check("command.level", self.command.level)?;
        Range::new(0.0, Self::MAX_DURATION, "s").check("command.start", self.command.start)?;
        if let Some(h) = self.command.hold {
            Range::new(1e-3, Self::MAX_DURATION, "s").check("command.hold", h)?;
        }
        self.command
            .profile
            .validate()
            .map_err(|e| OutOfRange { field: format!("command.{}", e.field), ..e })?;
        self.gains.gains().validate()?;
        if let Some(m) = &self.model {
            m.check("model")?;
        }
        Range::new(1e-3, Self::MAX_DURATION, "s").check("duration", self.duration)?;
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
            link_friction: self.link_friction,
            governor: self.governor,
            link_states: self.link_states,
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

/// The report's scenarios, bundled: `(name, JSON text)` in figure order.
pub const BUNDLED: [(&str, &str); 30] = [
    ("fig11", include_str!("../../../assets/scenarios/fig11.json")),
    ("fig12", include_str!("../../../assets/scenarios/fig12.json")),
    ("fig13", include_str!("../../../assets/scenarios/fig13.json")),
    ("fig14", include_str!("../../../assets/scenarios/fig14.json")),
    ("fig16", include_str!("../../../assets/scenarios/fig16.json")),
    ("fig17", include_str!("../../../assets/scenarios/fig17.json")),
    ("fig18", include_str!("../../../assets/scenarios/fig18.json")),
    ("fig19", include_str!("../../../assets/scenarios/fig19.json")),
    ("fig20", include_str!("../../../assets/scenarios/fig20.json")),
    ("fig21", include_str!("../../../assets/scenarios/fig21.json")),
    ("fig22", include_str!("../../../assets/scenarios/fig22.json")),
    ("fig23", include_str!("../../../assets/scenarios/fig23.json")),
    ("fig24", include_str!("../../../assets/scenarios/fig24.json")),
    ("fig25", include_str!("../../../assets/scenarios/fig25.json")),
    ("fig26", include_str!("../../../assets/scenarios/fig26.json")),
    ("fig27", include_str!("../../../assets/scenarios/fig27.json")),
    ("fig28", include_str!("../../../assets/scenarios/fig28.json")),
    ("fig29", include_str!("../../../assets/scenarios/fig29.json")),
    ("fig30", include_str!("../../../assets/scenarios/fig30.json")),
    ("fig31", include_str!("../../../assets/scenarios/fig31.json")),
    ("fig32", include_str!("../../../assets/scenarios/fig32.json")),
    ("fig33", include_str!("../../../assets/scenarios/fig33.json")),
    ("fig34", include_str!("../../../assets/scenarios/fig34.json")),
    ("fig35", include_str!("../../../assets/scenarios/fig35.json")),
    ("fig36", include_str!("../../../assets/scenarios/fig36.json")),
    ("fig37", include_str!("../../../assets/scenarios/fig37.json")),
    ("fig38", include_str!("../../../assets/scenarios/fig38.json")),
    ("fig39", include_str!("../../../assets/scenarios/fig39.json")),
    ("fig40", include_str!("../../../assets/scenarios/fig40.json")),
    ("fig41", include_str!("../../../assets/scenarios/fig41.json")),
];

/// A bundled scenario's JSON text by name (`"fig13"`), or `None`.
pub fn bundled(name: &str) -> Option<&'static str> {
    BUNDLED.iter().find(|(n, _)| *n == name).map(|(_, text)| *text)
}
