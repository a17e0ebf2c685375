//! The parameter set: Tables 1–5 of the report, and the numerical choices of this model.
//!
//! Every value is data. [`Params::default`] holds the report's values; a JSON file may give
//! any subset of fields (the rest keep their defaults) and is validated on load by
//! [`Params::from_json`], whose errors name the field and the allowed range.

use crate::invalid::JsonError;
use crate::range::{OutOfRange, Range};
use serde::{Deserialize, Serialize};

/// Link geometry and mass properties (Table 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ArmParams {
    /// Link lengths `l_i` in m (default `[7.315289, 7.315289, 1.828822]`).
    pub lengths: [f64; 3],
    /// Link masses `m_i` in kg (default `[175.1825, 175.1825, 43.79562]`).
    pub masses: [f64; 3],
    /// Link inertias `I_i` about the centre of mass in kg m² (default `[781.2183, 781.2183, 12.2065]`,
    /// which is `m_i l_i² / 12`).
    pub inertias: [f64; 3],
    /// Distance of each link's centre of mass from its inboard joint, as a fraction of the
    /// link length (default `0.5`: `l_ci = l_i / 2`).
    pub com_fraction: f64,
}

impl Default for ArmParams {
    fn default() -> Self {
        Self {
            lengths: [7.315289, 7.315289, 1.828822],
            masses: [175.1825, 175.1825, 43.79562],
            inertias: [781.2183, 781.2183, 12.2065],
            com_fraction: 0.5,
        }
    }
}

/// The baseline payload (Table 2), a homogeneous cylinder held at its centre.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PayloadParams {
    /// Payload mass `m_pl` in kg (default `20875.9124`).
    pub mass: f64,
    /// Payload inertia `I_pl` about its centre in kg m² (default `351046.558`).
    pub inertia: f64,
    /// Cylinder length in m (default `13.71617`); used for drawing only.
    pub length: f64,
    /// Cylinder diameter `l_pl` in m (default `4.267252`). The payload's centre lies on the
    /// axis of link 3 at `l_cpl = l_3 + l_pl / 2` from joint 3.
    pub diameter: f64,
}

impl Default for PayloadParams {
    fn default() -> Self {
        Self { mass: 20875.9124, inertia: 351046.558, length: 13.71617, diameter: 4.267252 }
    }
}

/// The joint servo (Table 3); the three joints are identical.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ServoParams {
    /// Motor (gearbox input) inertia `J_m` in kg m² (default `3.6755e-4`).
    pub jm: f64,
    /// Motor constant over resistance `K_T/R_L` in N m/V (default `0.081345`).
    pub kt_over_rl: f64,
    /// Back EMF constant `K_B` in V s/rad (default `0.235`).
    pub kb: f64,
    /// Motor friction `T_mf` in N m (default `0.02819957`).
    pub t_mf: f64,
    /// Added brake friction `T_BR` in N m when the brake is on (default `0.4430586`).
    pub t_br: f64,
    /// Forward-drive torque limit `T_F` in N m (default `0.9057755`).
    pub t_f: f64,
    /// Backdrive torque limit `T_B` in N m (default `0.5139642`).
    pub t_b: f64,
    /// Motor speed in rad/s above which, moving in the direction of the torque, the
    /// forward-drive limit applies (default `0.17580`).
    pub torque_mode_speed: f64,
    /// Motor drive amplifier gain `K_A` in V/V (default `1.92`).
    pub ka: f64,
    /// Motor drive amplifier output limit `L_A` in V (default `20`).
    pub l_a: f64,
    /// Output (link-side) friction `T_of` in N m (default `54.9485`).
    pub t_of: f64,
    /// Gear ratio `N` (default `1841.95`).
    pub n: f64,
    /// Gearbox stiffness beyond the backlash `K_G` in N m/rad, motor side (default `0.47153`).
    pub k_g: f64,
    /// Backlash angle `Δ` in rad, motor side (default `1.6872`).
    pub backlash: f64,
    /// Spring torque at the backlash angle `T_Δ` in N m (default `0.23`).
    pub t_delta: f64,
    /// Forward-drive gear efficiency `η_F` (default `0.78`).
    pub eta_f: f64,
    /// Backdrive gear efficiency `η_B` (default `0.845`).
    pub eta_b: f64,
    /// D/A gain `K_DA` in V/count (default `0.1615`).
    pub k_da: f64,
    /// D/A input limit `L_D` in counts (default `63`).
    pub l_d: f64,
    /// Digital tachometer gain `K_D` in counts/(rad/s) (default `11.378`).
    pub k_d: f64,
}

impl Default for ServoParams {
    fn default() -> Self {
        Self {
            jm: 3.6755e-4,
            kt_over_rl: 0.081345,
            kb: 0.235,
            t_mf: 0.02819957,
            t_br: 0.4430586,
            t_f: 0.9057755,
            t_b: 0.5139642,
            torque_mode_speed: 0.17580,
            ka: 1.92,
            l_a: 20.0,
            t_of: 54.9485,
            n: 1841.95,
            k_g: 0.47153,
            backlash: 1.6872,
            t_delta: 0.23,
            eta_f: 0.78,
            eta_b: 0.845,
            k_da: 0.1615,
            l_d: 63.0,
            k_d: 11.378,
        }
    }
}

/// Friction shape (19) and the stick logic (Figs. 6–7).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FrictionParams {
    /// Breakaway (stiction) level over the sliding level, `T_B0 / T_C` (default `1`: the
    /// report gives no separate stiction level).
    pub stiction_ratio: f64,
    /// Transition rate `ν` of (19) in rad/s (default `0.01`); it matters only when
    /// `stiction_ratio ≠ 1`.
    pub nu_motor: f64,
    /// Transition rate `ν` of the link friction in rad/s (default `1e-5`).
    pub nu_link: f64,
    /// Velocity band `ε` in rad/s under which a motor that can be held is stuck (default
    /// `1e-4`); only without event location (`numerics.locate_events = false`).
    pub motor_band: f64,
    /// Velocity band `ε` in rad/s under which a link that can be held is stuck (default
    /// `1e-7`); only without event location.
    pub link_band: f64,
}

impl Default for FrictionParams {
    fn default() -> Self {
        Self { stiction_ratio: 1.0, nu_motor: 0.01, nu_link: 1e-5, motor_band: 1e-4, link_band: 1e-7 }
    }
}

/// The existing RMS controller (Table 5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RmsParams {
    /// Integral trim limit `L_T` in V (default `1.5`).
    pub l_t: f64,
    /// Integral trim gain `K_tr` in 1/s (default `0.05`).
    pub k_tr: f64,
    /// PD controller filter time constant `τ_f` in s (default `0.1`).
    pub tau_f: f64,
    /// Analog tachometer processing gain `K_I` in V/(rad/s) (default `0.12`).
    pub k_i: f64,
    /// Analog tachometer first-stage time constant `τ_1` in s (default `0.1`).
    pub tau_1: f64,
    /// Analog tachometer second-stage time constant `τ_2` in s (default `0.1`).
    pub tau_2: f64,
    /// Analog tachometer processing output limit `L_I` in V (default `13`).
    pub l_i: f64,
    /// Command shaping slope `K_1` in counts/(rad/s) (default `11.378`, Table 5).
    pub k1: f64,
    /// Command shaping offset `K_2` in counts (default `6.757`, Table 5).
    pub k2: f64,
    /// Command shaping breakpoint `L` in rad/s of motor speed (default `8.86`, Table 5).
    pub l_shape: f64,
}

impl Default for RmsParams {
    fn default() -> Self {
        Self {
            l_t: 1.5,
            k_tr: 0.05,
            tau_f: 0.1,
            k_i: 0.12,
            tau_1: 0.1,
            tau_2: 0.1,
            l_i: 13.0,
            k1: 11.378,
            k2: 6.757,
            l_shape: 8.86,
        }
    }
}

/// One column of Table 4.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RateLimitSet {
    /// `ẋ_max` in m/s.
    pub x_dot: f64,
    /// `ẏ_max` in m/s.
    pub y_dot: f64,
    /// `V_max`, the translational speed limit, in m/s.
    pub v: f64,
    /// `θ̇_max`, the end-effector rotation rate limit, in rad/s.
    pub theta_dot: f64,
    /// `θ̇ℓ_max`, the joint rate limit, in rad/s.
    pub joint: f64,
}

/// Rate limits (Table 4); the limits in force follow the payload.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RateLimits {
    /// Unloaded arm (default `0.36576, 0.36576, 0.36576 m/s, 0.04, 0.04 rad/s`).
    pub unloaded: RateLimitSet,
    /// Arm with the baseline payload (default `0.03048, 0.03048, 0.03048 m/s, 0.003, 0.003 rad/s`).
    pub loaded: RateLimitSet,
}

impl Default for RateLimits {
    fn default() -> Self {
        Self {
            unloaded: RateLimitSet {
                x_dot: 0.36576,
                y_dot: 0.36576,
                v: 0.36576,
                theta_dot: 0.04,
                joint: 0.04,
            },
            loaded: RateLimitSet {
                x_dot: 0.03048,
                y_dot: 0.03048,
                v: 0.03048,
                theta_dot: 0.003,
                joint: 0.003,
            },
        }
    }
}

/// The band-pass tachometer filter `H2 = k b(s)/a(s)` of section 4.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BandPassParams {
    /// High-frequency gain `k` (default `1e6`, the report's "10E5" as printed).
    pub gain: f64,
    /// Roots of the monic numerator `b(s)` in 1/s, negative (default `[-0.5, -70, -125]`).
    pub zeros: [f64; 3],
    /// Roots of the monic denominator `a(s)` in 1/s, negative (default `[-50, -100, -200, -300]`).
    pub poles: [f64; 4],
}

impl Default for BandPassParams {
    fn default() -> Self {
        Self { gain: 1e6, zeros: [-0.5, -70.0, -125.0], poles: [-50.0, -100.0, -200.0, -300.0] }
    }
}

/// Modified-controller model choices that the report leaves open.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ModifiedParams {
    /// Velocity band in rad/s of the link friction compensation `T_ℓ` (default `1e-4`):
    /// `T_of · sat(θ̇ℓ / band, 1)`.
    pub link_comp_band: f64,
    /// Velocity band in rad/s of the motor friction compensation `T_m` (default `0.1`).
    pub motor_comp_band: f64,
}

impl Default for ModifiedParams {
    fn default() -> Self {
        Self { link_comp_band: 1e-4, motor_comp_band: 0.1 }
    }
}

/// The controller's model of the plant, as factors on the plant's values (all `1`: the
/// controller knows the plant exactly, as in the report's runs). The modified controller's
/// feedforward (47), desired motor angle (49) and friction compensation use these; the
/// plant keeps the parameters as they are. The report's "Robustness Analysis" (sec. 6).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerModel {
    /// Factor on every mass and inertia of the arm and the payload in the controller's
    /// mass matrix (default `1`).
    pub mass: f64,
    /// Factor on the gear spring's law, `T_Δ` and `K_G` together, in the inverse spring
    /// (default `1`).
    pub spring: f64,
    /// Factor on the backlash half-width `Δ` in the inverse spring (default `1`).
    pub backlash: f64,
    /// Factor on the link friction `T_of` compensated (default `1`).
    pub link_friction: f64,
    /// Factor on the motor friction `T_mf` (and brake friction) compensated (default `1`).
    pub motor_friction: f64,
}

impl Default for ControllerModel {
    fn default() -> Self {
        Self { mass: 1.0, spring: 1.0, backlash: 1.0, link_friction: 1.0, motor_friction: 1.0 }
    }
}

/// The names of [`ControllerModel`]'s factors, in its order.
pub const MODEL_FACTORS: [&str; 5] = ["mass", "spring", "backlash", "link_friction", "motor_friction"];

/// Allowed range of a model factor.
pub const MODEL_FACTOR_RANGE: (f64, f64) = (0.05, 20.0);

impl ControllerModel {
    /// The factor named `name` (one of [`MODEL_FACTORS`]).
    pub fn factor(&self, name: &str) -> Option<f64> {
        Some(match name {
            "mass" => self.mass,
            "spring" => self.spring,
            "backlash" => self.backlash,
            "link_friction" => self.link_friction,
            "motor_friction" => self.motor_friction,
            _ => return None,
        })
    }

    /// Checks every factor against [`MODEL_FACTOR_RANGE`]; the error names the first one
    /// outside it as `{prefix}.{factor}` (`controller.mass`, a scenario's `model.mass`).
    pub fn check(&self, prefix: &str) -> Result<(), OutOfRange> {
        let (lo, hi) = MODEL_FACTOR_RANGE;
        for name in MODEL_FACTORS {
            Range::new(lo, hi, "")
                .check(format!("{prefix}.{name}"), self.factor(name).unwrap_or(f64::NAN))?;
        }
        Ok(())
    }

    /// Sets the factor named `name`; an unknown name changes nothing and returns `false`.
    pub fn set_factor(&mut self, name: &str, v: f64) -> bool {
        match name {
            "mass" => self.mass = v,
            "spring" => self.spring = v,
            "backlash" => self.backlash = v,
            "link_friction" => self.link_friction = v,
            "motor_friction" => self.motor_friction = v,
            _ => return false,
        }
        true
    }
}

/// Timing and the numerical choices of the integrator and guards.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NumericsParams {
    /// Controller sample period in s (default `0.00875`, the RMS digital loop).
    pub sample_period: f64,
    /// Plant sub-steps (classical Runge–Kutta) per controller sample, Simplified model
    /// (default `4`); the mode switches are located inside them.
    pub substeps: u32,
    /// Plant sub-steps per controller sample, Full model (default `4`).
    pub substeps_full: u32,
    /// Locate the mode switches (friction reversing or sticking, breakaway, gear drive
    /// and torque-limit modes, torque saturation, the backlash band's edge) inside each
    /// sub-step and split it there (default `true`). `false` takes the modes afresh at
    /// every Runge–Kutta stage and applies the stick logic with its bands `ε` between
    /// sub-steps: first order in the step at each switch, an independent check of the
    /// locator at a fine step (the fixed scheme only: the adaptive and exponential schemes
    /// always locate).
    pub locate_events: bool,
    /// How the plant is stepped within a sample (default `exponential`: exponential
    /// Runge–Kutta steps with the motors and their tachometer filters integrated exactly,
    /// [`crate::plant`]'s `exponential`, about twice as fast as `fixed` and within 1e-6 rad
    /// of 512 sub-steps on every report run); `fixed` takes `substeps` classical
    /// Runge–Kutta sub-steps (the scheme of every run recorded before the default changed,
    /// and of most golden digests); `adaptive` takes error-controlled Dormand–Prince steps
    /// ([`crate::plant`]'s `adaptive`), always with the mode switches located. Always
    /// written; a parameter file that leaves it out gets the default, but a recorded one (a
    /// [`crate::Snapshot`]'s: a replay's start, a saved run) that leaves it out was written
    /// when the fixed scheme was left out, and is read as fixed ([`Params::recorded`]).
    pub scheme: Scheme,
    /// The adaptive scheme's local error tolerance per step, in rad of link angle (link
    /// angles, motor angles over the gear ratio, rates times the sample period; default
    /// `1e-10`: at `1e-9` the errors of a saturated run's ~9000 steps add up to 7e-6 rad,
    /// Fig. 23). Left out of a parameter file where it is the default.
    #[serde(skip_serializing_if = "is_default_tolerance")]
    pub tolerance: f64,
    /// `|sin θ2|` under which the resolved-rate inverse is damped (default `0.01`);
    /// `det J = l1 l2 sin θ2`.
    pub singularity_threshold: f64,
    /// Largest damping of the damped least-squares inverse, dimensionless (default `0.05`).
    pub singularity_damping: f64,
    /// A motor rate beyond this many rad/s stops the run as runaway (default `5000`).
    pub max_motor_rate: f64,
    /// A link rate beyond this many rad/s stops the run as runaway (default `5`).
    pub max_link_rate: f64,
    /// A gear deflection beyond this many rad stops the run as runaway (default `1e4`).
    pub max_gear_deflection: f64,
}

/// The adaptive scheme's default local error tolerance, rad.
pub const DEFAULT_TOLERANCE: f64 = 1e-10;

fn is_default_tolerance(t: &f64) -> bool {
    *t == DEFAULT_TOLERANCE
}

/// How the plant is stepped within a controller sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Scheme {
    /// A fixed number of classical Runge–Kutta sub-steps (`numerics.substeps`).
    Fixed,
    /// Error-controlled Dormand–Prince 5(4) steps against `numerics.tolerance`.
    Adaptive,
    /// Exponential Runge–Kutta (Cox–Matthews) steps with each joint's motor and tachometer
    /// filter integrated exactly: one a sample (for the unloaded arm with each link's
    /// oscillation on its spring integrated with its motor; two where a motor is at its
    /// torque limit); a step within which a mode switches is taken again as fixed sub-steps.
    #[default]
    Exponential,
}

impl NumericsParams {
    /// Plant sub-steps per controller sample for `fidelity`.
    pub fn substeps_for(&self, fidelity: crate::settings::Fidelity) -> u32 {
        match fidelity {
            crate::settings::Fidelity::Full => self.substeps_full,
            crate::settings::Fidelity::Simplified => self.substeps,
        }
    }
}

impl Default for NumericsParams {
    fn default() -> Self {
        Self {
            sample_period: 0.00875,
            substeps: 4,
            substeps_full: 4,
            locate_events: true,
            scheme: Scheme::Exponential,
            tolerance: DEFAULT_TOLERANCE,
            singularity_threshold: 0.01,
            singularity_damping: 0.05,
            max_motor_rate: 5000.0,
            max_link_rate: 5.0,
            max_gear_deflection: 1e4,
        }
    }
}

/// The whole parameter set. Fixed during a run; controller choices that a user changes at
/// any time live in [`crate::ControlSettings`] instead.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Params {
    /// Links (Table 1).
    pub arm: ArmParams,
    /// Baseline payload (Table 2).
    pub payload: PayloadParams,
    /// Joint servo (Table 3).
    pub servo: ServoParams,
    /// Friction shape and stick logic.
    pub friction: FrictionParams,
    /// Existing RMS controller (Table 5).
    pub rms: RmsParams,
    /// Rate limits (Table 4).
    pub rate_limits: RateLimits,
    /// Band-pass filter `H2`.
    pub band_pass: BandPassParams,
    /// Modified-controller choices.
    pub modified: ModifiedParams,
    /// The command governor's bound and rise time (used when it is on).
    pub governor: crate::governor::GovernorParams,
    /// The link-state observer's gains (used when the link states are observed).
    pub observer: crate::observer::gains::ObserverParams,
    /// The controller's model of the plant, as factors (default exact).
    pub controller: ControllerModel,
    /// Timing and numerics.
    pub numerics: NumericsParams,
}

/// A parameter that is out of range, or a file that is not a parameter set.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// The text is not valid JSON for a parameter set (unknown field, wrong type, …); the
    /// error names the field's path.
    #[error("invalid parameter set: {0}")]
    Parse(JsonError),
    /// A group written as an array where it must be an object of named fields (serde
    /// would read its fields in order).
    #[error(
        "invalid parameter set: {} is an array: it must be an object of named fields",
        path.as_ref().map(|p| format!("`{p}`")).unwrap_or_else(|| "the whole set".into())
    )]
    Array {
        /// The group's path (`servo`), or none for the whole file.
        path: Option<String>,
    },
    /// A field's value is outside its allowed range.
    #[error("parameter {0}")]
    OutOfRange(OutOfRange),
}

/// Collects range checks; the first failure is the error.
struct Checker {
    error: Option<OutOfRange>,
}

impl Checker {
    fn check(&mut self, field: &str, value: f64, min: f64, max: f64, unit: &'static str) {
        if self.error.is_none() {
            self.error = Range::new(min, max, unit).check(field, value).err();
        }
    }
    fn each(&mut self, field: &str, values: &[f64], min: f64, max: f64, unit: &'static str) {
        for (i, v) in values.iter().enumerate() {
            if self.error.is_none() {
                self.error = Range::new(min, max, unit).check(format!("{field}[{i}]"), *v).err();
            }
        }
    }
}

impl RateLimitSet {
    fn validate(&self, c: &mut Checker, prefix: &str) {
        for (name, v) in [("x_dot", self.x_dot), ("y_dot", self.y_dot), ("v", self.v)] {
            c.check(&format!("{prefix}.{name}"), v, 1e-5, 10.0, "m/s");
        }
        for (name, v) in [("theta_dot", self.theta_dot), ("joint", self.joint)] {
            c.check(&format!("{prefix}.{name}"), v, 1e-6, 10.0, "rad/s");
        }
    }
}

/// Where `reference` has an object, `value` must not have an array: the path of the first
/// one that does.
fn objects_where_objects(
    value: &serde_json::Value,
    reference: &serde_json::Value,
    path: &str,
) -> Result<(), ParamError> {
    use serde_json::Value;
    match (value, reference) {
        (Value::Array(_), Value::Object(_)) => {
            Err(ParamError::Array { path: (!path.is_empty()).then(|| path.to_string()) })
        }
        (Value::Object(v), Value::Object(r)) => {
            for (key, inner) in v {
                if let Some(reference) = r.get(key) {
                    let path = if path.is_empty() { key.clone() } else { format!("{path}.{key}") };
                    objects_where_objects(inner, reference, &path)?;
                }
            }
            Ok(())
        }
        _ => Ok(()),
    }
}

impl Params {
    /// Parses a JSON parameter set (missing fields keep the report's values) and validates it.
    pub fn from_json(text: &str) -> Result<Self, ParamError> {
        let params: Params = crate::json::from_str(text).map_err(ParamError::Parse)?;
        // serde reads a struct from an array too (its fields in order, the rest defaults):
        // a file's groups must be objects, as they are written.
        let value: serde_json::Value = crate::json::from_str(text).map_err(ParamError::Parse)?;
        let reference = serde_json::to_value(Params::default())
            .map_err(|e| ParamError::Parse(JsonError { path: None, message: e.to_string() }))?;
        objects_where_objects(&value, &reference, "")?;
        params.validate()?;
        Ok(params)
    }

    /// Reads a recorded parameter set (a [`crate::Snapshot`]'s), for
    /// `#[serde(deserialize_with)]`: as serde reads any set, except that one naming no
    /// `numerics.scheme` gets the fixed scheme. Until the exponential scheme became the
    /// default, a set was written without its scheme where that was fixed; every replay,
    /// stored attempt, checkpoint and reference flight made then is flown again as it was
    /// made. (A parameter file written by hand that leaves the scheme out gets the default.)
    pub fn recorded<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Params, D::Error> {
        use serde::de::Error;
        let mut value = serde_json::Value::deserialize(d)?;
        if let Some(group) = value.as_object_mut() {
            let numerics = group.entry("numerics").or_insert_with(|| serde_json::json!({}));
            if let Some(numerics) = numerics.as_object_mut() {
                numerics.entry("scheme").or_insert_with(|| "fixed".into());
            }
        }
        serde_path_to_error::deserialize(value)
            .map_err(|e| D::Error::custom(format!("{}: {}", e.path(), e.inner())))
    }

    /// Checks every field against its allowed range; the error names the first bad field,
    /// its value, unit and range.
    ///
    /// The ranges are wide around the report's values (a factor of 100 to 10⁴ either way
    /// for most) and bounded everywhere, so that no accepted set makes the arithmetic
    /// meaningless; a set inside them may still make the arm diverge, which then stops the
    /// run with the reason.
    pub fn validate(&self) -> Result<(), ParamError> {
        let mut c = Checker { error: None };
        let a = &self.arm;
        c.each("arm.lengths", &a.lengths, 0.01, 100.0, "m");
        c.each("arm.masses", &a.masses, 0.01, 1e5, "kg");
        c.each("arm.inertias", &a.inertias, 0.0, 1e7, "kg m²");
        c.check("arm.com_fraction", a.com_fraction, 0.0, 1.0, "");
        let p = &self.payload;
        c.check("payload.mass", p.mass, 0.0, 1e6, "kg");
        c.check("payload.inertia", p.inertia, 0.0, 1e9, "kg m²");
        c.check("payload.length", p.length, 0.0, 100.0, "m");
        c.check("payload.diameter", p.diameter, 0.0, 50.0, "m");
        let s = &self.servo;
        c.check("servo.jm", s.jm, 1e-7, 1.0, "kg m²");
        c.check("servo.kt_over_rl", s.kt_over_rl, 1e-4, 10.0, "N m/V");
        c.check("servo.kb", s.kb, 0.0, 10.0, "V s/rad");
        c.check("servo.t_mf", s.t_mf, 0.0, 10.0, "N m");
        c.check("servo.t_br", s.t_br, 0.0, 10.0, "N m");
        c.check("servo.t_f", s.t_f, 1e-3, 100.0, "N m");
        c.check("servo.t_b", s.t_b, 1e-3, 100.0, "N m");
        c.check("servo.torque_mode_speed", s.torque_mode_speed, 0.0, 1e3, "rad/s");
        c.check("servo.ka", s.ka, 1e-3, 1e3, "V/V");
        c.check("servo.l_a", s.l_a, 1e-3, 1e3, "V");
        c.check("servo.t_of", s.t_of, 0.0, 1e5, "N m");
        c.check("servo.n", s.n, 1.0, 1e5, "");
        c.check("servo.k_g", s.k_g, 1e-4, 1e3, "N m/rad");
        c.check("servo.backlash", s.backlash, 1e-4, 10.0, "rad");
        c.check("servo.t_delta", s.t_delta, 1e-4, 10.0, "N m");
        c.check("servo.eta_f", s.eta_f, 0.1, 1.0, "");
        c.check("servo.eta_b", s.eta_b, 0.1, 1.0, "");
        c.check("servo.k_da", s.k_da, 1e-4, 10.0, "V/count");
        c.check("servo.l_d", s.l_d, 1.0, 1e4, "counts");
        c.check("servo.k_d", s.k_d, 1e-3, 1e3, "counts/(rad/s)");
        let f = &self.friction;
        c.check("friction.stiction_ratio", f.stiction_ratio, 1.0, 10.0, "");
        c.check("friction.nu_motor", f.nu_motor, 1e-6, 10.0, "rad/s");
        c.check("friction.nu_link", f.nu_link, 1e-8, 1.0, "rad/s");
        c.check("friction.motor_band", f.motor_band, 1e-8, 1.0, "rad/s");
        c.check("friction.link_band", f.link_band, 1e-10, 1e-2, "rad/s");
        let r = &self.rms;
        c.check("rms.l_t", r.l_t, 1e-3, 100.0, "V");
        c.check("rms.k_tr", r.k_tr, 0.0, 100.0, "1/s");
        c.check("rms.tau_f", r.tau_f, 1e-3, 10.0, "s");
        c.check("rms.k_i", r.k_i, 0.0, 100.0, "V/(rad/s)");
        c.check("rms.tau_1", r.tau_1, 1e-3, 10.0, "s");
        c.check("rms.tau_2", r.tau_2, 1e-3, 10.0, "s");
        c.check("rms.l_i", r.l_i, 1e-3, 1e3, "V");
        c.check("rms.k1", r.k1, 1e-3, 1e3, "counts/(rad/s)");
        c.check("rms.k2", r.k2, 0.0, 1e3, "counts");
        c.check("rms.l_shape", r.l_shape, 1e-3, 1e4, "rad/s");
        self.rate_limits.unloaded.validate(&mut c, "rate_limits.unloaded");
        self.rate_limits.loaded.validate(&mut c, "rate_limits.loaded");
        let b = &self.band_pass;
        c.check("band_pass.gain", b.gain, 0.0, 1e9, "");
        c.each("band_pass.zeros", &b.zeros, -1e4, -1e-3, "1/s");
        c.each("band_pass.poles", &b.poles, -1e4, -1e-3, "1/s");
        let m = &self.modified;
        c.check("modified.link_comp_band", m.link_comp_band, 1e-8, 1.0, "rad/s");
        c.check("modified.motor_comp_band", m.motor_comp_band, 1e-6, 100.0, "rad/s");
        let g = &self.governor;
        c.check("governor.demand_fraction", g.demand_fraction, 0.05, 1.0, "");
        c.check("governor.rise_time", g.rise_time, 1e-3, 1e3, "s");
        c.check("governor.horizon", g.horizon, 0.0, 1.0, "s");
        let o = &self.observer;
        c.check("observer.torque_gain", o.torque_gain, 0.01, 1.5, "");
        c.check("observer.rate_gain", o.rate_gain, 0.0, 1.0, "");
        if c.error.is_none() {
            c.error = self.controller.check("controller").err();
        }
        let n = &self.numerics;
        c.check("numerics.sample_period", n.sample_period, 1e-4, 0.1, "s");
        c.check("numerics.substeps", f64::from(n.substeps), 1.0, 1024.0, "");
        c.check("numerics.substeps_full", f64::from(n.substeps_full), 1.0, 1024.0, "");
        c.check("numerics.tolerance", n.tolerance, 1e-14, 1e-3, "rad");
        c.check("numerics.singularity_threshold", n.singularity_threshold, 1e-6, 0.5, "");
        c.check("numerics.singularity_damping", n.singularity_damping, 1e-6, 1.0, "");
        c.check("numerics.max_motor_rate", n.max_motor_rate, 1e-3, 1e6, "rad/s");
        c.check("numerics.max_link_rate", n.max_link_rate, 1e-3, 1e3, "rad/s");
        c.check("numerics.max_gear_deflection", n.max_gear_deflection, 1e-3, 1e6, "rad");
        match c.error {
            Some(e) => Err(ParamError::OutOfRange(e)),
            None => Ok(()),
        }
    }

    /// The parameters as the controller knows them: [`Params::controller`]'s factors
    /// applied to the masses and inertias, the spring, the backlash and the frictions, the
    /// factors reset to 1 (the identity where every factor is 1: the same bits).
    pub fn controller_view(&self) -> Params {
        let f = &self.controller;
        let mut p = self.clone();
        p.arm.masses = p.arm.masses.map(|m| m * f.mass);
        p.arm.inertias = p.arm.inertias.map(|i| i * f.mass);
        p.payload.mass *= f.mass;
        p.payload.inertia *= f.mass;
        p.servo.t_delta *= f.spring;
        p.servo.k_g *= f.spring;
        p.servo.backlash *= f.backlash;
        p.servo.t_of *= f.link_friction;
        p.servo.t_mf *= f.motor_friction;
        p.servo.t_br *= f.motor_friction;
        p.controller = ControllerModel::default();
        p
    }

    /// The rate limits in force for the payload state.
    pub fn rate_limits_for(&self, payload: bool) -> RateLimitSet {
        if payload { self.rate_limits.loaded } else { self.rate_limits.unloaded }
    }
}
