//! The digital joint controllers, sampled every 8.75 ms (sec. 3–4).
//!
//! Both controllers share the joint loop (38)-(40) in amplifier-output volts:
//! `u = u_m1 + u_m2 (+ u_ff)`, `u_m1 = −k_p (θm − θm,des) − k_v z`, `u_m2 = −H(s) θ̇m`.
//! This module computes the sampled part `u_m1 (+ u_ff)`, held over the sample; the analog
//! `u_m2` is continuous and integrated with the plant ([`crate::plant`]).
//!
//! Stage: (sensors θℓ, θ̇ℓ, θm, θ̇m; desired θℓ,des, θ̇ℓ,des, θ̈ℓ,des; loop state) =>
//! (held voltage, θm,des, θ̇m,des, flags; loop state).

pub mod gains;
mod modified;
mod rms;

pub use gains::{GainSet, Gains};
pub use modified::{FrictionCompensation, InverseSpringForm, modified_motor_reference};
pub use rms::command_shaping;
// The settings lived here; they are read by the plant and the parameters too.
pub use crate::settings::{ControlSettings, ControllerKind, Fidelity, LinkFriction};

use crate::dynamics::ArmInertia;
use crate::math::{exp, sat};
use crate::params::Params;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// What the controller reads each sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensors {
    /// Link angles `θℓ` in rad.
    pub ql: Vector3<f64>,
    /// Link rates `θ̇ℓ` in rad/s.
    pub qld: Vector3<f64>,
    /// Motor angles `θm` in rad.
    pub qm: Vector3<f64>,
    /// Motor rates `θ̇m` in rad/s.
    pub qmd: Vector3<f64>,
}

/// The desired link trajectory at the sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Desired {
    /// `θℓ,des` in rad.
    pub q: Vector3<f64>,
    /// `θ̇ℓ,des` in rad/s.
    pub qd: Vector3<f64>,
    /// `θ̈ℓ,des` in rad/s².
    pub qdd: Vector3<f64>,
}

/// The joint loop's sampled state: serializable, part of the simulation state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct LoopState {
    /// Low-passed motor rate error `z` in rad/s.
    pub z: Vector3<f64>,
    /// RMS integral trim: the integrated motor rate error in rad (Full model only).
    pub trim: Vector3<f64>,
    /// Motor angle at the previous sample in rad (for the trim integration).
    pub prev_qm: Vector3<f64>,
    /// Shaped motor rate command of the previous sample in rad/s.
    pub prev_qmd_des: Vector3<f64>,
}

impl LoopState {
    /// A loop at rest on motor angles `qm`.
    pub fn at_rest(qm: Vector3<f64>) -> Self {
        Self { prev_qm: qm, ..Self::default() }
    }
}

/// The sampled controller output, held until the next sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControlOutput {
    /// Held digital voltage `u_m1 + u_ff` per joint, amplifier-output volts.
    pub u_digital: Vector3<f64>,
    /// `θm,des` in rad.
    pub qm_des: Vector3<f64>,
    /// `θ̇m,des` in rad/s (after command shaping for the Full RMS controller).
    pub qmd_des: Vector3<f64>,
    /// The link torque wanted by the modified controller, `τℓ` in N m (zero for RMS).
    pub tau_link: Vector3<f64>,
    /// Integral trim at its limit `±L_T K_A`, per joint.
    pub trim_limited: [bool; 3],
    /// Digital output at the D/A limit `±L_D K_DA K_A`, per joint.
    pub da_limited: [bool; 3],
}

/// The existing RMS motor gains `(k_p, k_v)`: `k_v = K_D K_DA K_A` in V s/rad,
/// `k_p = K_tr k_v` in V/rad (the "existing RMS motor feedback gains" of Gain 1).
pub fn rms_gains(params: &Params) -> (f64, f64) {
    let s = &params.servo;
    let kv = s.k_d * s.k_da * s.ka;
    (params.rms.k_tr * kv, kv)
}

/// One controller sample. Updates the loop state and returns the held output.
pub fn sample(
    params: &Params,
    settings: &ControlSettings,
    inertia: &ArmInertia,
    sensors: &Sensors,
    desired: &Desired,
    state: &mut LoopState,
) -> ControlOutput {
    let s = &params.servo;
    let t = params.numerics.sample_period;
    let full = settings.full();
    let mut out = ControlOutput::default();
    if settings.controller == ControllerKind::Off {
        *state = LoopState::at_rest(sensors.qm);
        return out;
    }
    let (qm_des, qmd_des, kp, kv, u_ff) = match settings.controller {
        ControllerKind::Rms => {
            let (kp, kv) = rms_gains(params);
            let qmd_des = (desired.qd * s.n).map(|w| if full { command_shaping(w, params) } else { w });
            (desired.q * s.n, qmd_des, kp, kv, Vector3::zeros())
        }
        ControllerKind::Modified => {
            let r = modified_motor_reference(params, settings, inertia, sensors, desired);
            out.tau_link = r.tau_link;
            (r.qm_des, r.qmd_des, settings.gains.kp_motor, settings.gains.kv_motor, r.u_ff)
        }
        ControllerKind::Off => unreachable!("handled above"),
    };
    // The digital low-pass 1/(τ_f s + 1) of the motor rate error, pole matched at T.
    let a = exp(-t / params.rms.tau_f);
    let rate_error = sensors.qmd - qmd_des;
    state.z = state.z * a + rate_error * (1.0 - a);
    let trim_limit = params.rms.l_t * s.ka;
    let da_limit = s.l_d * s.k_da * s.ka;
    for j in 0..3 {
        let position_term = if full && settings.controller == ControllerKind::Rms {
            // Integral trim (30)-(31): integrate the rate error; stop at ±L_T K_A, resume
            // when the integrator input reverses.
            let increment = (sensors.qm[j] - state.prev_qm[j]) - t * state.prev_qmd_des[j];
            let next = state.trim[j] + increment;
            if (kp * next).abs() > trim_limit && increment * state.trim[j] >= 0.0 {
                state.trim[j] = crate::math::sgn(next) * trim_limit / kp.max(f64::MIN_POSITIVE);
                out.trim_limited[j] = true;
            } else {
                state.trim[j] = next;
            }
            kp * state.trim[j]
        } else {
            kp * (sensors.qm[j] - qm_des[j])
        };
        let mut u = -position_term - kv * state.z[j] + u_ff[j];
        if full && u.abs() > da_limit {
            u = sat(u, da_limit);
            out.da_limited[j] = true;
        }
        out.u_digital[j] = u;
    }
    state.prev_qm = sensors.qm;
    state.prev_qmd_des = qmd_des;
    out.qm_des = qm_des;
    out.qmd_des = qmd_des;
    out
}
