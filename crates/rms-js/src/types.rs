//! TypeScript types that wasm-bindgen cannot derive, written into the package's `.d.ts`:
//! `Column` and `Telemetry`, generated at compile time from the core's CSV header (one
//! list of columns, the core's), and the JSON forms of the core's operator command.

use wasm_bindgen::prelude::wasm_bindgen;

/// The declarations of `Column` and `Telemetry`, built from the CSV header.
#[allow(dead_code, reason = "read by the typescript_custom_section below, invisible to dead-code analysis")]
mod column_type {
    use rms_core::csv::HEADER;

    /// Before the header's names.
    const COLUMN_OPEN: &str = "/** A column of `rmsim run`'s CSV (`rms_core::csv::HEADER`), in its order. */\n\
    export type Column = \"";

    /// After them.
    const COLUMN_CLOSE: &str = "\";\n\n\
    /**\n \
    * Telemetry of the samples stepped in one call: one `Float64Array` per CSV column, a value\n \
    * per sample, the very numbers of `rmsim run`'s CSV (SI units, angles in radians; flags\n \
    * such as `torque_sat1` or `near_singular` are 0 or 1).\n \
    */\n\
    export type Telemetry = Record<Column, Float64Array>;\n";

    /// Between two names: each comma of the header.
    const COLUMN_SEPARATOR: &str = "\" | \"";

    /// The length of `Column`'s declaration.
    const fn column_type_len() -> usize {
        let mut commas = 0;
        let bytes = HEADER.as_bytes();
        let mut i = 0;
        while i < bytes.len() {
            if bytes[i] == b',' {
                commas += 1;
            }
            i += 1;
        }
        COLUMN_OPEN.len() + HEADER.len() + commas * (COLUMN_SEPARATOR.len() - 1) + COLUMN_CLOSE.len()
    }

    /// Copies `from` into `out` at `at`; the index after it.
    const fn put(out: &mut [u8], at: usize, from: &[u8]) -> usize {
        let mut i = 0;
        while i < from.len() {
            out[at + i] = from[i];
            i += 1;
        }
        at + from.len()
    }

    /// `Column`'s and `Telemetry`'s declarations, as bytes.
    const COLUMN_TYPE_BYTES: [u8; column_type_len()] = {
        let mut out = [0u8; column_type_len()];
        let mut at = put(&mut out, 0, COLUMN_OPEN.as_bytes());
        let header = HEADER.as_bytes();
        let mut i = 0;
        while i < header.len() {
            at = if header[i] == b',' {
                put(&mut out, at, COLUMN_SEPARATOR.as_bytes())
            } else {
                put(&mut out, at, &[header[i]])
            };
            i += 1;
        }
        put(&mut out, at, COLUMN_CLOSE.as_bytes());
        out
    };

    /// `Column`'s and `Telemetry`'s declarations.
    pub const TEXT: &str = match std::str::from_utf8(&COLUMN_TYPE_BYTES) {
        Ok(text) => text,
        Err(_) => panic!("the CSV header is not UTF-8"),
    };
}

#[wasm_bindgen(typescript_custom_section)]
const COLUMN_TYPE: &str = column_type::TEXT;

#[wasm_bindgen(typescript_custom_section)]
const OPERATOR_COMMAND_TYPE: &str = r#"
/** Where the hand-controller rates are expressed: `[θ̇, ẋ, ẏ]` at the point of resolution, or joint rates. */
export type CommandMode = "cartesian" | "joint";

/**
 * How the commanded rate moves to a new hand-controller target: at once (`step`), linearly
 * over `time` s (`ramp`, (50)-(52) of the report), exponentially with time constant `tau` s,
 * or with ramped acceleration reaching the target at `time` s. Times are in [1e-3, 1e4] s.
 */
export type Profile =
  | { kind: "step" }
  | { kind: "ramp"; time: number }
  | { kind: "exponential"; tau: number }
  | { kind: "ramped_acceleration"; time: number };

/**
 * One hand-controller setting, the core's `OperatorCommand` in its JSON form; a field left
 * out keeps its default (`mode` "cartesian", `rates` zero, `profile` a step).
 */
export interface OperatorCommand {
  /** Cartesian (default) or joint rates. */
  mode?: CommandMode;
  /** Target rates: `[θ̇, ẋ, ẏ]` (rad/s, m/s, m/s) or joint rates (rad/s), each within ±100. */
  rates?: [number, number, number];
  /** How the commanded rate moves to the target (default a step). */
  profile?: Profile;
}
"#;

#[wasm_bindgen(typescript_custom_section)]
const MODEL_TYPES: &str = r#"
/** The joint controller: the existing RMS controller, the report's modified controller, or none (amplifier off). */
export type Controller = "rms" | "modified" | "off";
/** Model fidelity: the MATLAB model of the report's comparisons, or the FORTRAN truth model. */
export type Fidelity = "simplified" | "full";
/** The high-frequency tachometer filter: H (40), the SPAR high-pass H1, or the band-pass H2. */
export type Filter = "h" | "h1" | "h2";
/** How the links' friction acts: sticking at rest (default), or the report's discontinuous function. */
export type LinkFriction = "sticking" | "discontinuous";
/** The controller's model of the plant: factors on the plant's values, the controller's over the plant's (1: exact; 0.05–20). */
export interface ControllerModel {
  /** Every link and payload mass and inertia in the controller's mass matrix. */
  mass: number;
  /** The gear spring's law (T_Δ and K_G) in its inverse spring. */
  spring: number;
  /** The backlash half-width Δ there. */
  backlash: number;
  /** The link friction compensated. */
  link_friction: number;
  /** The motor (and brake) friction compensated. */
  motor_friction: number;
}

/** The command governor: off (the report's runs, clamped torque), or on (the commanded rates scaled down ahead of torque saturation). */
export type Governor = "off" | "on";
/** The link states the modified controller reads: measured (the report's runs), or observed (the link-state observer's estimates from the motor measurements). */
export type LinkStates = "measured" | "observed";
/** The commanded coordinate of a scenario: an end-effector rate or one joint's rate. */
export type Axis = "theta" | "x" | "y" | "joint1" | "joint2" | "joint3";
/** The report's named gain sets (55), (56), (58). */
export type GainSetName = "gain1" | "gain2" | "gain3";

/** The modified controller's four gains (motor-side angles, amplifier-output volts). */
export interface Gains {
  /** Link position gain K_pℓ, 1/s². */
  kp_link: number;
  /** Link rate gain K_vℓ, 1/s. */
  kv_link: number;
  /** Motor position gain k_p, V/rad. */
  kp_motor: number;
  /** Motor rate gain k_v, V s/rad. */
  kv_motor: number;
}

/** A scenario's command: a rate on one axis from `start` s, back to zero `hold` s later. */
export interface ScenarioCommand {
  axis: Axis;
  /** Target rate, rad/s or m/s. */
  level: number;
  /** How the rate moves to the target (default a step). */
  profile?: Profile;
  /** Time of the command, s (default 0). */
  start?: number;
  /** Seconds after `start` at which the command returns to zero (absent or null: held to the end). */
  hold?: number | null;
}

/** A scenario, as in `assets/scenarios/*.json` and `scenario(name)`. */
export interface Scenario {
  /** Short name, e.g. `fig13`. */
  name: string;
  /** The report's caption. */
  title: string;
  /** The baseline payload held. */
  payload: boolean;
  /** Initial link angles θℓ(0), rad. */
  initial_angles: [number, number, number];
  /** Initial gear deflections θm(0) − N θℓ(0), rad, motor side (default zero). */
  initial_gear_deflection?: [number, number, number];
  command: ScenarioCommand;
  controller: Controller;
  /** The modified controller's gains: a named set (default Gain 2) or the four gains. */
  gains?: GainSetName | Gains;
  fidelity: Fidelity;
  /** Motor torque saturation on (default true). */
  torque_limit?: boolean;
  /** Default "h". */
  filter?: Filter;
  /** Default "sticking". */
  link_friction?: LinkFriction;
  /** Default "off". */
  governor?: Governor;
  /** Default "measured". */
  link_states?: LinkStates;
  /** The controller's model of the plant as factors (absent: the parameters' `controller`); present, it replaces those (missing factors 1). */
  model?: Partial<ControllerModel>;
  /** Duration, s. */
  duration: number;
}

/**
 * The controller and plant choices in force, changeable between samples (`settings`,
 * `setSettings`): every field is required but `link_friction`, `governor` and `link_states` (a partial
 * set is refused).
 */
export interface Settings {
  controller: Controller;
  gains: Gains;
  filter: Filter;
  fidelity: Fidelity;
  torque_limit: boolean;
  /** The baseline payload held; the rate limits follow it. */
  payload: boolean;
  /** Motor brake applied (Full model). */
  brake: boolean;
  /** The rate the link friction compensation T_ℓ is evaluated at. */
  friction_compensation: "measured" | "desired" | "off";
  /** The form of the inverse spring in (49). */
  inverse_spring: "printed" | "exact";
  link_friction?: LinkFriction;
  /** The command governor (absent: off). */
  governor?: Governor;
  /** The link states the modified controller reads (absent: measured). */
  link_states?: LinkStates;
}

/** Why a run stopped: a non-finite value, or one beyond its runaway limit. */
export interface StopReason {
  /** Simulated time, s. */
  t: number;
  /** The quantity, e.g. `motor rate of joint 2`. */
  quantity: string;
  /** Its value (NaN or ±Infinity for a non-finite one). */
  value: number;
  /** The runaway limit passed, or null for a non-finite value. */
  limit: number | null;
}

/** One set of rate limits (Table 4): m/s for `x_dot`, `y_dot`, `v`; rad/s for `theta_dot`, `joint`. */
export interface RateLimitSet {
  x_dot: number;
  y_dot: number;
  v: number;
  theta_dot: number;
  joint: number;
}

/**
 * The model's parameters (Tables 1–5, friction, filters, numerics), SI units, angles in
 * radians, motor-side gear quantities: the fields of `rmsim run --params` and of the Rust
 * core's `Params` (see its documentation for each field's meaning and default).
 */
export interface Params {
  /** Links (Table 1): m, kg, kg m², and the centre of mass as a fraction of each length. */
  arm: { lengths: [number, number, number]; masses: [number, number, number]; inertias: [number, number, number]; com_fraction: number };
  /** The baseline payload (Table 2): kg, kg m², m, m. */
  payload: { mass: number; inertia: number; length: number; diameter: number };
  /** The joint servo (Table 3). */
  servo: {
    jm: number; kt_over_rl: number; kb: number; t_mf: number; t_br: number; t_f: number; t_b: number;
    torque_mode_speed: number; ka: number; l_a: number; t_of: number; n: number; k_g: number;
    backlash: number; t_delta: number; eta_f: number; eta_b: number; k_da: number; l_d: number; k_d: number;
  };
  /** Friction's shape and stick logic. */
  friction: { stiction_ratio: number; nu_motor: number; nu_link: number; motor_band: number; link_band: number };
  /** The existing RMS controller (Table 5). */
  rms: { l_t: number; k_tr: number; tau_f: number; k_i: number; tau_1: number; tau_2: number; l_i: number; k1: number; k2: number; l_shape: number };
  /** Rate limits (Table 4), unloaded and with the payload. */
  rate_limits: { unloaded: RateLimitSet; loaded: RateLimitSet };
  /** The band-pass filter H2: gain, zeros and poles in 1/s. */
  band_pass: { gain: number; zeros: [number, number, number]; poles: [number, number, number, number] };
  /** The modified controller's friction-compensation bands, rad/s. */
  modified: { link_comp_band: number; motor_comp_band: number };
  /** The command governor: the largest predicted torque demand as a fraction of the limit, and its ramp time in s. */
  governor: { demand_fraction: number; rise_time: number; horizon: number };
  /** The link-state observer's gains: the share of a sample's spring-torque innovation taken (α), and the link-rate correction (β). */
  observer: { torque_gain: number; rate_gain: number };
  /** The controller's model of the plant, as factors on the plant's values (all 1: exact, the report's runs): masses and inertias, the spring law (T_Δ and K_G), backlash Δ, link friction, motor friction. */
  controller: ControllerModel;
  /**
   * Timing and numerics: the sample period in s, sub-steps, event location, singularity
   * handling, runaway limits; the scheme stepping the plant within a sample (absent:
   * `exponential`; every set the core writes names it, and a saved run's snapshot that names
   * none was made under `fixed`, the sub-steps, and is read so) and the adaptive scheme's
   * local error tolerance in rad (absent: `1e-10`).
   */
  numerics: {
    sample_period: number; substeps: number; substeps_full: number; locate_events: boolean;
    scheme?: Scheme; tolerance?: number;
    singularity_threshold: number; singularity_damping: number; max_motor_rate: number;
    max_link_rate: number; max_gear_deflection: number;
  };
}

/**
 * How the plant is stepped within a sample: `exponential` exponential Runge–Kutta steps
 * with the motors integrated exactly (the default), `fixed` classical Runge–Kutta sub-steps
 * (runs saved before the default changed), `adaptive` error-controlled Dormand–Prince steps.
 */
export type Scheme = "fixed" | "adaptive" | "exponential";

/** Any subset of a type's fields, at every level (arrays whole). */
export type DeepPartial<T> = T extends readonly unknown[] ? T : T extends object ? { [K in keyof T]?: DeepPartial<T[K]> } : T;

/**
 * A parameter set as `new Simulation` takes it: any subset of `Params`' fields, the rest the
 * report's values; but a set of rate limits is given whole (its loaded and unloaded
 * defaults differ, so a partial set has nothing to complete it from).
 */
export type ParamsInput = Omit<DeepPartial<Params>, "rate_limits"> & {
  rate_limits?: { unloaded?: RateLimitSet; loaded?: RateLimitSet };
};
"#;
