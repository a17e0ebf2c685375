//! Resolved rate (27)-(28) and the rate limiting algorithm of section 2.2.2.
//!
//! Stage: (commanded rates, `θℓ,des`, limits) => (`θ̇ℓ,des`, scale factors, singularity).

use crate::command::CommandMode;
use crate::kinematics::{jacobian, singularity_measure};
use crate::params::{NumericsParams, RateLimitSet};
use nalgebra::{Matrix3, Vector3};

/// The joint rate command and what limited it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResolvedRate {
    /// Joint rate command `θ̇ℓ,des` in rad/s, after all limits.
    pub joint_rates: Vector3<f64>,
    /// End-effector rates `[θ̇, ẋ, ẏ]` that the limited joint rates give, `J θ̇ℓ,des`.
    pub cartesian_rates: Vector3<f64>,
    /// Cartesian scale factor `r ≥ 1` (steps 3a-3f).
    pub cartesian_scale: f64,
    /// Joint scale factor `s ≥ 1` (step 5).
    pub joint_scale: f64,
    /// Singularity measure `|sin θ2|` at `θℓ,des`.
    pub singularity: f64,
    /// Whether the inverse was damped because the Jacobian is near singular.
    pub near_singular: bool,
}

/// Row weights that make `J` dimensionless: rotation rows in rad/s, translations divided by
/// a reach `L` (m), so that damping treats them alike.
fn weights(l: &[f64; 3]) -> Matrix3<f64> {
    let reach = l[0] + l[1] + l[2];
    Matrix3::from_diagonal(&Vector3::new(1.0, 1.0 / reach, 1.0 / reach))
}

/// `J⁻¹ v`, damped near the singularity `sin θ2 = 0` (damped least squares, the damping
/// rising from zero at the threshold to its largest at the singularity). Returns the rates
/// and whether damping was used.
pub fn inverse_rates(
    q: &Vector3<f64>,
    v: &Vector3<f64>,
    l: &[f64; 3],
    numerics: &NumericsParams,
) -> (Vector3<f64>, bool) {
    inverse_rates_of(&jacobian(q, l), q, v, l, numerics)
}

/// [`inverse_rates`] with the Jacobian `j` at `q` given.
fn inverse_rates_of(
    j: &Matrix3<f64>,
    q: &Vector3<f64>,
    v: &Vector3<f64>,
    l: &[f64; 3],
    numerics: &NumericsParams,
) -> (Vector3<f64>, bool) {
    let w = singularity_measure(q);
    if w >= numerics.singularity_threshold
        && let Some(inv) = j.try_inverse()
    {
        return (inv * v, false);
    }
    let wm = weights(l);
    let jw = wm * j;
    let ratio = (w / numerics.singularity_threshold).min(1.0);
    let lambda2 = numerics.singularity_damping.powi(2) * (1.0 - ratio * ratio).max(1e-6);
    let a = jw * jw.transpose() + Matrix3::identity() * lambda2;
    let rates = a.cholesky().map_or_else(Vector3::zeros, |c| jw.transpose() * c.solve(&(wm * v)));
    (rates, true)
}

/// The rate limiting algorithm: scale a Cartesian command (or the Cartesian image of a
/// joint command) by `r`, resolve it, then scale the joint rates by `s`, so that the same
/// path is followed at a lower rate.
pub fn resolve(
    mode: CommandMode,
    command: &Vector3<f64>,
    q_des: &Vector3<f64>,
    l: &[f64; 3],
    limits: &RateLimitSet,
    numerics: &NumericsParams,
) -> ResolvedRate {
    let j = jacobian(q_des, l);
    let v = match mode {
        CommandMode::Cartesian => *command,
        CommandMode::Joint => j * command,
    };
    let r = cartesian_scale(&v, limits);
    let (raw, near_singular) = match mode {
        CommandMode::Cartesian => inverse_rates_of(&j, q_des, &(v / r), l, numerics),
        // J⁻¹ (J θ̇ / r) = θ̇ / r, without inverting J.
        CommandMode::Joint => (command / r, false),
    };
    let s = raw.iter().fold(1.0f64, |s, w| s.max(w.abs() / limits.joint));
    let joint_rates = raw / s;
    ResolvedRate {
        joint_rates,
        cartesian_rates: j * joint_rates,
        cartesian_scale: r,
        joint_scale: s,
        singularity: singularity_measure(q_des),
        near_singular,
    }
}

/// `r = max(1, |ẋ|/ẋmax, |ẏ|/ẏmax, √(ẋ²+ẏ²)/Vmax, |θ̇|/θ̇max)` (steps 3a-3e).
pub fn cartesian_scale(v: &Vector3<f64>, limits: &RateLimitSet) -> f64 {
    let speed = (v[1] * v[1] + v[2] * v[2]).sqrt();
    [v[1].abs() / limits.x_dot, v[2].abs() / limits.y_dot, speed / limits.v, v[0].abs() / limits.theta_dot]
        .into_iter()
        .fold(1.0, f64::max)
}
