//! The modified (passivity-based) controller of section 4, (41)-(49).

use super::{ControlSettings, Desired, Sensors};
use crate::dynamics::ArmInertia;
use crate::params::Params;
use crate::spring::inverse_spring;
use nalgebra::Vector3;

pub use crate::settings::{FrictionCompensation, InverseSpringForm};

/// The modified controller's motor reference and feedforward.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorReference {
    /// Desired motor angle `θm,des` (49) in rad.
    pub qm_des: Vector3<f64>,
    /// Desired motor rate `θ̇m,des = N θ̇ℓ,des` (46) in rad/s.
    pub qmd_des: Vector3<f64>,
    /// Link torque wanted `τℓ = M(θℓ,des) a + T_ℓ` in N m.
    pub tau_link: Vector3<f64>,
    /// Feedforward (47) in amplifier-output volts.
    pub u_ff: Vector3<f64>,
}

/// `level · sat(v / band, 1)`: a friction compensation that does not chatter at rest.
fn banded(level: f64, v: f64, band: f64) -> f64 {
    level * crate::math::sat(v / band, 1.0)
}

/// Desired motor angle (49), rate (46) and feedforward (47) of the modified controller.
///
/// `a = θ̈ℓ,des − K_pℓ(θℓ − θℓ,des) − K_vℓ(θ̇ℓ − θ̇ℓ,des)` (48); `τℓ = M(θℓ,des) a + T_ℓ`;
/// `u_ff = [J_m N θ̈ℓ,des + τℓ/N + T_m(θ̇m)]/(K_T/R_L) + K_B N θ̇ℓ,des`, where `τℓ/N` is the
/// torque the spring must pass on (the spring term of (47), MODEL.md sec. 9).
pub fn modified_motor_reference(
    params: &Params,
    settings: &ControlSettings,
    inertia: &ArmInertia,
    sensors: &Sensors,
    desired: &Desired,
) -> MotorReference {
    let s = &params.servo;
    let g = &settings.gains;
    let accel = desired.qdd - (sensors.ql - desired.q) * g.kp_link - (sensors.qld - desired.qd) * g.kv_link;
    let comp_rate = match settings.friction_compensation {
        FrictionCompensation::Measured => Some(sensors.qld),
        FrictionCompensation::Desired => Some(desired.qd),
        FrictionCompensation::Off => None,
    };
    let link_comp = comp_rate
        .map_or_else(Vector3::zeros, |v| v.map(|w| banded(s.t_of, w, params.modified.link_comp_band)));
    let tau_link = inertia.mass_matrix(&desired.q) * accel + link_comp;
    let motor_friction = if settings.full() && settings.brake { s.t_mf + s.t_br } else { s.t_mf };
    let mut qm_des = Vector3::zeros();
    let mut u_ff = Vector3::zeros();
    for j in 0..3 {
        let wind = match settings.inverse_spring {
            InverseSpringForm::Printed => inverse_spring(tau_link[j], s) / s.n,
            InverseSpringForm::Exact => inverse_spring(tau_link[j] / s.n, s),
        };
        qm_des[j] = s.n * desired.q[j] + wind;
        let motor_comp = banded(motor_friction, sensors.qmd[j], params.modified.motor_comp_band);
        let torque = s.jm * s.n * desired.qdd[j] + tau_link[j] / s.n + motor_comp;
        u_ff[j] = torque / s.kt_over_rl + s.kb * s.n * desired.qd[j];
    }
    MotorReference { qm_des, qmd_des: desired.qd * s.n, tau_link, u_ff }
}
