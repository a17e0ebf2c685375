//! The settings of a run that a user or an event changes while it runs: which controller,
//! its gains, the tachometer filter, the model's fidelity, link friction, the torque limit
//! and the payload. The controller, the plant and the parameters all read them.

use crate::controller::gains::Gains;
pub use crate::governor::Governor;
use crate::invalid::Invalid;
pub use crate::observer::gains::LinkStates;
use serde::{Deserialize, Serialize};

/// Which joint controller drives the motors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// The existing RMS controller: motor loop on `θm,des = N θℓ,des` (default).
    #[default]
    Rms,
    /// The passivity-based modified controller of section 4.
    Modified,
    /// No controller, amplifier disconnected: the motors carry no current, so neither
    /// drive torque nor back-EMF torque. For energy checks and coasting.
    Off,
}

/// How the links' output friction `T_of` acts (sec. 2.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum LinkFriction {
    /// Sliding friction on a moving link; a link at rest sticks until the torque on it
    /// exceeds the breakaway level (the stick logic of Figs. 6–7), its stops and breakaways
    /// located inside the sub-steps (default).
    #[default]
    Sticking,
    /// As the report has it: "the friction function without the logic is used for the
    /// links", the friction function (19) of the rate (`T_of sgn(θ̇ℓ)` at the default
    /// stiction ratio 1; zero at exactly zero rate), evaluated at every Runge–Kutta
    /// stage, with no stick logic and no event location. A discontinuous right-hand side:
    /// it chatters about zero rate ("only insignificant numerical oscillations can occur")
    /// and converges only to first order, so it is exempt from the 1e-6 rad bar.
    Discontinuous,
}

/// Model fidelity (sec. 2.3–2.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Fidelity {
    /// The FORTRAN truth model: all limits, forward/backdrive torque limit, gear efficiency,
    /// brake friction, the RMS controller's trim limit and command shaping.
    Full,
    /// The MATLAB model used for the report's comparisons: unit efficiency, one torque
    /// limit `T_F`, only the torque and velocity limits (default).
    #[default]
    Simplified,
}

/// Controller and plant choices a user may change at any time during a run.
///
/// In JSON (a worker message, a replay, a snapshot) every field is required but
/// `link_friction`, `governor` and `link_states`: a partial set is rejected, never completed with defaults behind the
/// sender's back.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlSettings {
    /// Joint controller (default RMS).
    pub controller: ControllerKind,
    /// Gains of the modified controller (default Gain 2).
    pub gains: Gains,
    /// High-frequency tachometer filter (default `H`).
    pub filter: TachFilterKind,
    /// Model fidelity (default Simplified).
    pub fidelity: Fidelity,
    /// Motor torque saturation on (default `true`).
    pub torque_limit: bool,
    /// Baseline payload held (default `true`); the rate limits follow it.
    pub payload: bool,
    /// Motor brake applied: motor friction `T_mf + T_BR` in the Full model (default `false`).
    pub brake: bool,
    /// Link friction compensation `T_ℓ` of the modified controller (default measured rate).
    pub friction_compensation: FrictionCompensation,
    /// Form of the inverse spring in (49) (default as printed).
    pub inverse_spring: InverseSpringForm,
    /// How the links' friction acts (default sticking). The one field that may be absent:
    /// replays recorded before it existed ran with sticking links.
    #[serde(default)]
    pub link_friction: LinkFriction,
    /// The command governor (default off). May be absent: replays recorded before it
    /// existed ran without it.
    #[serde(default)]
    pub governor: Governor,
    /// The link states the modified controller reads (default measured). May be absent:
    /// replays recorded before the observer existed read them measured.
    #[serde(default)]
    pub link_states: LinkStates,
}

impl Default for ControlSettings {
    fn default() -> Self {
        Self {
            controller: ControllerKind::Rms,
            gains: Gains::default(),
            filter: TachFilterKind::H,
            fidelity: Fidelity::Simplified,
            torque_limit: true,
            payload: true,
            brake: false,
            friction_compensation: FrictionCompensation::Measured,
            inverse_spring: InverseSpringForm::Printed,
            link_friction: LinkFriction::Sticking,
            governor: Governor::Off,
            link_states: LinkStates::Measured,
        }
    }
}

impl ControlSettings {
    /// Checks the user-editable numbers (the gains).
    pub fn validate(&self) -> Result<(), Invalid> {
        self.gains.validate().map_err(Invalid::range("setting"))
    }

    /// Whether the Full model's limits and effects are on.
    pub fn full(&self) -> bool {
        self.fidelity == Fidelity::Full
    }
}

/// Which high-frequency filter is in the loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum TachFilterKind {
    /// The RMS two-stage filter (40), `H = τI K_I s² / (τI s + 1)²`, realised as the two
    /// stages of Fig. 3, `τ1 K_I s/(τ1 s + 1)` then `s/(τ2 s + 1)`, with the limiter `L_I`
    /// between them in the Full model (default).
    #[default]
    H,
    /// The SPAR high-pass filter `H1 = K_I s / (τI s + 1)`.
    H1,
    /// The band-pass filter `H2 = k b(s) / a(s)` (as printed; the report shows no results).
    H2,
}

/// Which rate the link friction compensation `T_ℓ` of (49) is evaluated at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FrictionCompensation {
    /// The measured link rate `θ̇ℓ`, as the report (default).
    #[default]
    Measured,
    /// The desired link rate `θ̇ℓ,des`.
    Desired,
    /// No link friction compensation.
    Off,
}

/// Form of the inverse spring in the desired motor angle (49).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum InverseSpringForm {
    /// `θm,des = N θℓ,des + k⁻¹(τℓ)/N`, exactly as (49) is printed (default). It reproduces
    /// the report's ramp runs leaving torque saturation (MODEL.md sec. 9).
    #[default]
    Printed,
    /// `θm,des = N θℓ,des + k⁻¹(τℓ/N)`, the exact inverse that (41) suggests; it carries
    /// the backlash offset and bangs the motor across the band.
    Exact,
}
