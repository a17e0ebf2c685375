//! The gearbox: nonlinear backlash spring (21)/(25), its inverse (Fig. 9), gear efficiency.

use crate::math::sgn;
use crate::params::ServoParams;

/// Gear deflection `δ = θm − N θℓ` (24) in rad, motor side.
#[inline]
pub fn gear_deflection(theta_m: f64, theta_l: f64, n: f64) -> f64 {
    theta_m - n * theta_l
}

/// Spring torque `τ_G(δ)` (25) in N m, motor side: `T_Δ (δ/Δ)² sgn δ` inside the backlash
/// band `|δ| ≤ Δ`, `K_G δ + (T_Δ − K_G Δ) sgn δ` beyond it (continuous at `Δ`).
#[inline]
pub fn spring_torque(delta: f64, s: &ServoParams) -> f64 {
    spring_torque_in(delta, delta.abs() > s.backlash, s)
}

/// The spring torque (25) by the formula of one region, `beyond` the backlash band or
/// inside it, whatever `δ`: each formula is smooth, so that an integrator holding the
/// region through a step never meets the kink at `Δ` (it locates the crossing instead).
#[inline]
pub fn spring_torque_in(delta: f64, beyond: bool, s: &ServoParams) -> f64 {
    if !beyond {
        let r = delta / s.backlash;
        s.t_delta * r * r * sgn(delta)
    } else {
        s.k_g * delta + (s.t_delta - s.k_g * s.backlash) * sgn(delta)
    }
}

/// Inverse spring `k⁻¹(x)` of Fig. 9: the deflection in rad at which the spring carries
/// `x` N m, `(x − (T_Δ − K_G Δ) sgn x) / K_G` for `|x| ≥ T_Δ`, `Δ √(|x|/T_Δ) sgn x` below.
#[inline]
pub fn inverse_spring(x: f64, s: &ServoParams) -> f64 {
    if x.abs() >= s.t_delta {
        (x - (s.t_delta - s.k_g * s.backlash) * sgn(x)) / s.k_g
    } else {
        s.backlash * (x.abs() / s.t_delta).sqrt() * sgn(x)
    }
}

/// Potential energy stored in the spring at deflection `δ`, `∫₀^δ τ_G`, in J.
pub fn spring_energy(delta: f64, s: &ServoParams) -> f64 {
    let d = delta.abs();
    let inside = d.min(s.backlash);
    let e_in = s.t_delta * inside * inside * inside / (3.0 * s.backlash * s.backlash);
    if d <= s.backlash {
        e_in
    } else {
        let beyond = d - s.backlash;
        // ∫_Δ^d (K_G u + T_Δ − K_G Δ) du
        e_in + 0.5 * s.k_g * (d * d - s.backlash * s.backlash) + (s.t_delta - s.k_g * s.backlash) * beyond
    }
}

/// Gearbox forward drive (`θ̇m δ > 0`): the motor drives the load. Otherwise backdrive.
#[inline]
pub fn forward_drive(motor_rate: f64, delta: f64) -> bool {
    motor_rate * delta > 0.0
}

/// The spring torque as the motor feels it (23): divided by `η_F` in forward drive,
/// multiplied by `η_B` in backdrive; unchanged with unit efficiency (`efficiency = false`).
#[inline]
pub fn gear_torque_on_motor(tau_g: f64, forward: bool, s: &ServoParams, efficiency: bool) -> f64 {
    if !efficiency {
        tau_g
    } else if forward {
        tau_g / s.eta_f
    } else {
        tau_g * s.eta_b
    }
}
