//! The plant: arm (26), joint servos (22)-(25), stiction, and the analog tachometer filter,
//! integrated over one controller sample with classical Runge–Kutta sub-steps.
//!
//! Stage: (plant state, held voltage, settings) => (plant state one sub-step later).
//!
//! Stiction (Figs. 6–7): a motor or link whose rate is exactly zero is held at rest while
//! the torque that holding needs stays within its breakaway level; it breaks away above.
//! After each sub-step, a rate that crossed zero or fell inside the band `ε` is set to
//! exactly zero if the body can be held there. For the links the holding torques couple
//! through the mass matrix, so the held set is found by solving the constrained system.

use crate::controller::{ControlSettings, ControllerKind};
use crate::dynamics::ArmInertia;
use crate::filters::TachFilter;
use crate::friction::Friction;
use crate::math::sgn;
use crate::params::Params;
use crate::spring::{forward_drive, gear_deflection, gear_torque_on_motor, spring_energy, spring_torque};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// The continuous state of the plant. Also used for its time derivative.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlantState {
    /// Link (relative joint) angles `θℓ` in rad.
    pub ql: Vector3<f64>,
    /// Link rates `θ̇ℓ` in rad/s.
    pub qld: Vector3<f64>,
    /// Motor angles `θm` in rad (motor side of the gearbox).
    pub qm: Vector3<f64>,
    /// Motor rates `θ̇m` in rad/s.
    pub qmd: Vector3<f64>,
    /// Analog tachometer filter states, per joint (units depend on the filter).
    pub filter: [[f64; 4]; 3],
}

impl PlantState {
    /// At rest at link angles `ql` (rad) with gear deflections `deflection` (rad, motor side).
    pub fn at_rest(ql: Vector3<f64>, deflection: Vector3<f64>, n: f64) -> Self {
        Self {
            ql,
            qld: Vector3::zeros(),
            qm: ql * n + deflection,
            qmd: Vector3::zeros(),
            filter: [[0.0; 4]; 3],
        }
    }

    /// `self + h · rate`.
    fn add_scaled(&self, rate: &PlantState, h: f64) -> PlantState {
        let mut filter = self.filter;
        for (f, r) in filter.iter_mut().zip(&rate.filter) {
            for (x, d) in f.iter_mut().zip(r) {
                *x += h * d;
            }
        }
        PlantState {
            ql: self.ql + rate.ql * h,
            qld: self.qld + rate.qld * h,
            qm: self.qm + rate.qm * h,
            qmd: self.qmd + rate.qmd * h,
            filter,
        }
    }

    /// Gear deflections `δ = θm − N θℓ` in rad.
    pub fn gear_deflection(&self, n: f64) -> Vector3<f64> {
        Vector3::from_fn(|j, _| gear_deflection(self.qm[j], self.ql[j], n))
    }

    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        self.ql.iter().chain(&self.qld).chain(&self.qm).chain(&self.qmd).all(|x| x.is_finite())
            && self.filter.iter().flatten().all(|x| x.is_finite())
    }
}

/// Per-sample plant context: everything the derivative needs besides the state.
#[derive(Debug, Clone, Copy)]
pub struct PlantContext<'a> {
    /// The parameter set.
    pub params: &'a Params,
    /// The settings in force.
    pub settings: &'a ControlSettings,
    /// Arm inertia for the payload state.
    pub inertia: &'a ArmInertia,
    /// The tachometer filter in use.
    pub filter: &'a TachFilter,
    /// Held digital voltage per joint, amplifier-output volts.
    pub u_digital: Vector3<f64>,
}

/// What the servo produces at one instant, for telemetry.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ServoOutputs {
    /// Motor torque demanded before the torque limit, `τm` (22) in N m.
    pub tau_demand: Vector3<f64>,
    /// Motor torque applied after the torque limit in N m.
    pub tau: Vector3<f64>,
    /// Torque limit in force per joint in N m (`T_F` or `T_B`; infinite when off).
    pub tau_limit: Vector3<f64>,
    /// Spring torque `τ_G` (25) in N m, motor side.
    pub tau_gear: Vector3<f64>,
    /// Torque saturated per joint.
    pub torque_saturated: [bool; 3],
    /// Amplifier output at `±L_A` per joint (Full model).
    pub amplifier_saturated: [bool; 3],
    /// Tachometer stage limiter `L_I` active per joint (Full model).
    pub tach_limited: [bool; 3],
    /// The forward/backdrive modes in use.
    pub modes: ServoModes,
    /// Gear switching function `θ̇m δ` per joint (forward drive where positive).
    pub drive_switch: [f64; 3],
    /// Torque-limit switching function `sgn(τm) θ̇m − 0.1758 rad/s` per joint (forward limit
    /// where positive).
    pub limit_switch: [f64; 3],
}

/// Most mode switches located within one sub-step.
const MAX_SWITCHES: usize = 4;
/// Regula falsi iterations to locate a switch, at most.
const SWITCH_ITERATIONS: usize = 6;
/// A switch is located to this fraction of the sub-step.
const SWITCH_TOLERANCE: f64 = 1e-7;

/// The Full model's forward/backdrive modes per joint, which switch the gear efficiency
/// (23) and the torque limit. Within a sub-step they are held, and a sub-step across a
/// switch is split at the switching instant, so that the integrator never steps over the
/// discontinuity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ServoModes {
    /// Gearbox in forward drive (`θ̇m δ > 0`), efficiency `1/η_F`; else `η_B`.
    pub forward_drive: [bool; 3],
    /// Forward-drive torque limit `T_F` in force; else `T_B`.
    pub forward_limit: [bool; 3],
}

impl<'a> PlantContext<'a> {
    fn motor_friction(&self) -> Friction {
        let p = self.params;
        let s = &p.servo;
        let sliding = if self.settings.full() && self.settings.brake { s.t_mf + s.t_br } else { s.t_mf };
        Friction { sliding, breakaway: sliding * p.friction.stiction_ratio, nu: p.friction.nu_motor }
    }

    fn link_friction(&self) -> Friction {
        let p = self.params;
        Friction {
            sliding: p.servo.t_of,
            breakaway: p.servo.t_of * p.friction.stiction_ratio,
            nu: p.friction.nu_link,
        }
    }

    /// The servo of joint `j` at motor rate `rate`: returns the motor's driving torque
    /// (applied motor torque minus the gear torque it feels) and the filter derivative.
    /// `modes` holds the forward/backdrive modes; `None` takes them from the state.
    #[inline]
    fn servo(
        &self,
        x: &PlantState,
        j: usize,
        rate: f64,
        modes: Option<&ServoModes>,
        out: &mut ServoOutputs,
    ) -> (f64, [f64; 4]) {
        let s = &self.params.servo;
        let full = self.settings.full();
        let (tau_demand, filter_rate) = if self.settings.controller == ControllerKind::Off {
            (0.0, [0.0; 4])
        } else {
            let limit_i = full.then_some(self.params.rms.l_i);
            let (y, dx, limited) = self.filter.evaluate(&x.filter[j], rate, limit_i);
            out.tach_limited[j] = limited;
            let mut u = self.u_digital[j] - y;
            if full && u.abs() > s.l_a {
                u = u.clamp(-s.l_a, s.l_a);
                out.amplifier_saturated[j] = true;
            }
            ((u - s.kb * rate) * s.kt_over_rl, dx)
        };
        let delta = gear_deflection(x.qm[j], x.ql[j], s.n);
        out.limit_switch[j] = sgn(tau_demand) * rate - s.torque_mode_speed;
        out.drive_switch[j] = rate * delta;
        let (forward_limit, forward) = match modes {
            Some(m) => (m.forward_limit[j], m.forward_drive[j]),
            None => (out.limit_switch[j] > 0.0, forward_drive(rate, delta)),
        };
        out.modes.forward_limit[j] = forward_limit;
        out.modes.forward_drive[j] = forward;
        let limit = if !self.settings.torque_limit {
            f64::INFINITY
        } else if full && !forward_limit {
            s.t_b
        } else {
            s.t_f
        };
        let tau = tau_demand.clamp(-limit, limit);
        let tau_g = spring_torque(delta, s);
        out.tau_demand[j] = tau_demand;
        out.tau[j] = tau;
        out.tau_limit[j] = limit;
        out.tau_gear[j] = tau_g;
        out.torque_saturated[j] = tau != tau_demand;
        let drive = if full && rate == 0.0 {
            // At rest, the gear with its efficiencies (23) holds any torque between what
            // it passes in backdrive and in forward drive; the motor feels only the excess.
            let (a, b) =
                (gear_torque_on_motor(tau_g, false, s, true), gear_torque_on_motor(tau_g, true, s, true));
            tau - tau.clamp(a.min(b), a.max(b))
        } else {
            tau - gear_torque_on_motor(tau_g, forward, s, full)
        };
        (drive, filter_rate)
    }

    /// The time derivative of the plant state, and the servo outputs at this instant.
    pub fn derivative(&self, x: &PlantState) -> (PlantState, ServoOutputs) {
        let (dx, out, _) = self.evaluate(x, None);
        (dx, out)
    }

    /// [`Self::derivative`] with the modes held (or from the state), and the diagonal of
    /// the mass matrix in kg m².
    fn evaluate(
        &self,
        x: &PlantState,
        modes: Option<&ServoModes>,
    ) -> (PlantState, ServoOutputs, Vector3<f64>) {
        let s = &self.params.servo;
        let mut out = ServoOutputs::default();
        let mut dx = PlantState {
            ql: x.qld,
            qld: Vector3::zeros(),
            qm: x.qmd,
            qmd: Vector3::zeros(),
            filter: [[0.0; 4]; 3],
        };
        let motor_friction = self.motor_friction();
        for j in 0..3 {
            let rate = x.qmd[j];
            let (drive, filter_rate) = self.servo(x, j, rate, modes, &mut out);
            dx.filter[j] = filter_rate;
            dx.qmd[j] = motor_acceleration(drive, rate, &motor_friction, s.jm);
        }
        let (m, h) = self.inertia.mass_and_coriolis(&x.ql, &x.qld);
        let drive = out.tau_gear * s.n - h;
        dx.qld = link_accelerations(&m, &drive, &x.qld, &self.link_friction()).0;
        (dx, out, m.diagonal())
    }

    /// One classical Runge–Kutta step of `h` from `x` with first stage `k1`, modes held.
    fn rk4(&self, x: &PlantState, k1: &PlantState, h: f64, modes: Option<&ServoModes>) -> PlantState {
        let (k2, _, _) = self.evaluate(&x.add_scaled(k1, 0.5 * h), modes);
        let (k3, _, _) = self.evaluate(&x.add_scaled(&k2, 0.5 * h), modes);
        let (k4, _, _) = self.evaluate(&x.add_scaled(&k3, h), modes);
        let w = h / 6.0;
        x.add_scaled(k1, w).add_scaled(&k2, 2.0 * w).add_scaled(&k3, 2.0 * w).add_scaled(&k4, w)
    }

    /// Advances `x` by one sub-step of `h` seconds, then applies the stick logic. Returns
    /// the servo outputs at the start of the step.
    pub fn rk4_step(&self, x: &mut PlantState, h: f64) -> ServoOutputs {
        let (mut k1, mut out, diagonal) = self.evaluate(x, None);
        if self.stick_before_step(x, h, &diagonal) {
            (k1, out) = self.derivative(x);
        }
        let before = *x;
        let mut next = if self.settings.full() {
            self.rk4_across_switches(x, &k1, &out, h)
        } else {
            self.rk4(x, &k1, h, None)
        };
        self.stick(&before, &mut next);
        *x = next;
        out
    }

    /// A Full-model sub-step with the forward/backdrive modes held; if a mode switches
    /// during it, the step is split at the switching instant (located by regula falsi on
    /// the switching function, to [`SWITCH_TOLERANCE`] of the step) and the rest taken in
    /// the new mode, up to [`MAX_SWITCHES`] switches per sub-step.
    fn rk4_across_switches(
        &self,
        x: &PlantState,
        k1: &PlantState,
        start: &ServoOutputs,
        h: f64,
    ) -> PlantState {
        let (mut x0, mut k0, mut s0, mut left) = (*x, *k1, *start, h);
        for _ in 0..MAX_SWITCHES {
            let modes = s0.modes;
            let next = self.rk4(&x0, &k0, left, Some(&modes));
            let (_, end, _) = self.evaluate(&next, None);
            if end.modes == modes {
                return next;
            }
            let Some((frac, after)) = self.switch_instant(&x0, &k0, &s0, &end, left) else {
                return next;
            };
            let mid = self.rk4(&x0, &k0, frac * left, Some(&modes));
            let (k_mid, mut out_mid, _) = self.evaluate(&mid, Some(&after));
            out_mid.modes = after;
            (x0, k0, s0, left) = (mid, k_mid, out_mid, (1.0 - frac) * left);
        }
        self.rk4(&x0, &k0, left, Some(&s0.modes))
    }

    /// The earliest mode switch within a step of `h` from `x` (first stage `k1`) whose
    /// switching functions go from `start` to `end`: the fraction of the step just past
    /// the switching instant, and the modes after it. `None` when no switching function
    /// crosses within the step.
    fn switch_instant(
        &self,
        x: &PlantState,
        k1: &PlantState,
        start: &ServoOutputs,
        end: &ServoOutputs,
        h: f64,
    ) -> Option<(f64, ServoModes)> {
        let modes = start.modes;
        // The switching function that crosses first, by linear interpolation.
        let mut first: Option<(f64, usize, bool)> = None;
        for j in 0..3 {
            for (drive, switched, g0, g1) in [
                (
                    true,
                    end.modes.forward_drive[j] != modes.forward_drive[j],
                    start.drive_switch[j],
                    end.drive_switch[j],
                ),
                (
                    false,
                    end.modes.forward_limit[j] != modes.forward_limit[j],
                    start.limit_switch[j],
                    end.limit_switch[j],
                ),
            ] {
                if switched && g0 != g1 {
                    let f = (g0 / (g0 - g1)).clamp(0.0, 1.0);
                    if first.is_none_or(|(best, _, _)| f < best) {
                        first = Some((f, j, drive));
                    }
                }
            }
        }
        let (estimate, j, drive) = first?;
        let g = |out: &ServoOutputs| if drive { out.drive_switch[j] } else { out.limit_switch[j] };
        // Regula falsi (Illinois) on [a, b] with g(a), g(b) of opposite signs or g(a) = 0.
        let (mut a, mut ga, mut b, mut gb) = (0.0, g(start), 1.0, g(end));
        let mut f = estimate;
        let mut side = 0i8;
        for _ in 0..SWITCH_ITERATIONS {
            if b - a <= SWITCH_TOLERANCE || f <= a || f >= b {
                break;
            }
            let mut out = ServoOutputs::default();
            let trial = self.rk4(x, k1, f * h, Some(&modes));
            self.servo(&trial, j, trial.qmd[j], Some(&modes), &mut out);
            let gf = g(&out);
            if gf == 0.0 || (gf > 0.0) != (ga > 0.0) {
                (b, gb) = (f, gf);
                if side == 1 {
                    ga *= 0.5;
                }
                side = 1;
            } else {
                (a, ga) = (f, gf);
                if side == -1 {
                    gb *= 0.5;
                }
                side = -1;
            }
            f = if ga != gb { a - ga * (b - a) / (gb - ga) } else { 0.5 * (a + b) };
        }
        if b <= 0.0 || b >= 1.0 {
            return None;
        }
        let mut after = modes;
        if drive {
            after.forward_drive[j] = !modes.forward_drive[j];
        } else {
            after.forward_limit[j] = !modes.forward_limit[j];
        }
        Some((b, after))
    }

    /// Before a sub-step: a body that friction would stop within the step, and that can be
    /// held at rest, is stopped now. Without this a Runge–Kutta stage would see the rate
    /// cross zero, flip the friction and chatter instead of sticking (Fig. 7's band `ε`,
    /// sized to the rate friction removes in one sub-step).
    /// `mass_diagonal` is that of the mass matrix at `x`. Returns whether a rate changed.
    fn stick_before_step(&self, x: &mut PlantState, h: f64, mass_diagonal: &Vector3<f64>) -> bool {
        let p = self.params;
        let motor_friction = self.motor_friction();
        let motor_reach = (h * motor_friction.breakaway / p.servo.jm).max(p.friction.motor_band);
        let mut changed = false;
        let mut scratch = ServoOutputs::default();
        for j in 0..3 {
            let v = x.qmd[j];
            if v != 0.0 && v.abs() <= motor_reach {
                let (drive, _) = self.servo(x, j, 0.0, None, &mut scratch);
                let margin = motor_friction.breakaway - drive.abs();
                if margin >= 0.0 && v.abs() <= (h * margin / p.servo.jm).max(p.friction.motor_band) {
                    x.qmd[j] = 0.0;
                    changed = true;
                }
            }
        }
        let friction = self.link_friction();
        let candidates: Vec<usize> = (0..3)
            .filter(|&j| {
                let v = x.qld[j];
                v != 0.0 && v.abs() <= (h * friction.breakaway / mass_diagonal[j]).max(p.friction.link_band)
            })
            .collect();
        let before = x.qld;
        self.hold_links(x, &candidates);
        changed || x.qld != before
    }

    /// Sets the rates of the candidate links to zero where the links can be held there.
    fn hold_links(&self, x: &mut PlantState, candidates: &[usize]) {
        if candidates.is_empty() {
            return;
        }
        let p = self.params;
        let mut trial = x.qld;
        for &j in candidates {
            trial[j] = 0.0;
        }
        let (m, h) = self.inertia.mass_and_coriolis(&x.ql, &trial);
        let tau_gear =
            Vector3::from_fn(|j, _| spring_torque(gear_deflection(x.qm[j], x.ql[j], p.servo.n), &p.servo));
        let drive = tau_gear * p.servo.n - h;
        let (_, held) = link_accelerations(&m, &drive, &trial, &self.link_friction());
        for &j in candidates {
            if held[j] {
                x.qld[j] = 0.0;
            }
        }
    }

    /// The stick logic after a sub-step: rates that crossed zero or sit inside the band are
    /// set to exactly zero where the body can be held at rest.
    fn stick(&self, before: &PlantState, x: &mut PlantState) {
        let p = self.params;
        let motor_friction = self.motor_friction();
        let mut scratch = ServoOutputs::default();
        for j in 0..3 {
            let (v0, v1) = (before.qmd[j], x.qmd[j]);
            if v1 != 0.0 && (v0 * v1 <= 0.0 || v1.abs() < p.friction.motor_band) {
                let (drive, _) = self.servo(x, j, 0.0, None, &mut scratch);
                if drive.abs() <= motor_friction.breakaway {
                    x.qmd[j] = 0.0;
                }
            }
        }
        let candidates: Vec<usize> = (0..3)
            .filter(|&j| {
                let (v0, v1) = (before.qld[j], x.qld[j]);
                v1 != 0.0 && (v0 * v1 <= 0.0 || v1.abs() < p.friction.link_band)
            })
            .collect();
        self.hold_links(x, &candidates);
    }

    /// Total mechanical energy in J: link and motor kinetic energy plus spring energy.
    pub fn mechanical_energy(&self, x: &PlantState) -> f64 {
        let s = &self.params.servo;
        let motors: f64 = x.qmd.iter().map(|w| 0.5 * s.jm * w * w).sum();
        let springs: f64 = x.gear_deflection(s.n).iter().map(|d| spring_energy(*d, s)).sum();
        self.inertia.kinetic_energy(&x.ql, &x.qld) + motors + springs
    }
}

/// Motor acceleration `θ̈m` in rad/s² from its driving torque `drive` (N m) at rate `rate`:
/// a motor at rest stays there while `|drive|` is within the breakaway level (23).
#[inline]
fn motor_acceleration(drive: f64, rate: f64, friction: &Friction, jm: f64) -> f64 {
    if rate == 0.0 {
        if drive.abs() <= friction.breakaway { 0.0 } else { (drive - friction.breakaway_torque(drive)) / jm }
    } else {
        (drive - friction.torque(rate)) / jm
    }
}

/// Link accelerations from `M θ̈ = drive − F`, with link friction `F`: sliding friction on
/// moving links, and on links at rest (rate exactly zero) whatever torque holds them, up to
/// the breakaway level. Returns the accelerations and which links are held.
fn link_accelerations(
    m: &Matrix3<f64>,
    drive: &Vector3<f64>,
    rates: &Vector3<f64>,
    friction: &Friction,
) -> (Vector3<f64>, [bool; 3]) {
    let mut held = [false; 3];
    let mut f = Vector3::zeros();
    for j in 0..3 {
        if rates[j] == 0.0 {
            held[j] = true;
        } else {
            f[j] = friction.torque(rates[j]);
        }
    }
    // Release held links one at a time, the most overloaded first, until the holding torques
    // of the rest are within the breakaway level. At most three rounds.
    for _ in 0..4 {
        let accel = solve_constrained(m, &(drive - f), &held);
        if !held.iter().any(|&h| h) {
            return (accel, held);
        }
        let hold = drive - f - m * accel;
        let mut worst: Option<(usize, f64)> = None;
        for j in (0..3).filter(|&j| held[j]) {
            let excess = hold[j].abs() - friction.breakaway;
            if excess > 0.0 && worst.is_none_or(|(_, e)| excess > e) {
                worst = Some((j, excess));
            }
        }
        match worst {
            None => return (accel, held),
            Some((j, _)) => {
                held[j] = false;
                f[j] = friction.breakaway_torque(hold[j]);
            }
        }
    }
    (solve_constrained(m, &(drive - f), &held), held)
}

/// Solves `M a = rhs` with `a_j = 0` for the held links.
#[inline]
fn solve_constrained(m: &Matrix3<f64>, rhs: &Vector3<f64>, held: &[bool; 3]) -> Vector3<f64> {
    let mut a = *m;
    let mut b = *rhs;
    for j in 0..3 {
        if held[j] {
            for k in 0..3 {
                a[(j, k)] = 0.0;
                a[(k, j)] = 0.0;
            }
            a[(j, j)] = 1.0;
            b[j] = 0.0;
        }
    }
    solve_spd3(&a, &b)
}

/// Solves `A x = b` for a symmetric positive definite 3×3 `A` by an unrolled Cholesky
/// factorisation. A matrix that is not positive definite (only with a non-finite state)
/// gives NaN, which the runaway check then reports.
#[inline]
fn solve_spd3(a: &Matrix3<f64>, b: &Vector3<f64>) -> Vector3<f64> {
    let l11 = a[(0, 0)].sqrt();
    let l21 = a[(1, 0)] / l11;
    let l31 = a[(2, 0)] / l11;
    let l22 = (a[(1, 1)] - l21 * l21).sqrt();
    let l32 = (a[(2, 1)] - l31 * l21) / l22;
    let l33 = (a[(2, 2)] - l31 * l31 - l32 * l32).sqrt();
    // L y = b, then Lᵀ x = y.
    let y1 = b[0] / l11;
    let y2 = (b[1] - l21 * y1) / l22;
    let y3 = (b[2] - l31 * y1 - l32 * y2) / l33;
    let x3 = y3 / l33;
    let x2 = (y2 - l32 * x3) / l22;
    let x1 = (y1 - l21 * x2 - l31 * x3) / l11;
    Vector3::new(x1, x2, x3)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unrolled_cholesky_solves_like_nalgebra() {
        let m = Matrix3::new(4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0);
        let b = Vector3::new(1.0, -2.0, 0.5);
        let x = solve_spd3(&m, &b);
        assert!((m * x - b).norm() < 1e-14);
        let held = [false, true, false];
        let a = solve_constrained(&m, &b, &held);
        assert_eq!(a[1], 0.0);
        // Rows 0 and 2 hold with a1 = 0.
        assert!((m[(0, 0)] * a[0] + m[(0, 2)] * a[2] - b[0]).abs() < 1e-14);
        assert!((m[(2, 0)] * a[0] + m[(2, 2)] * a[2] - b[2]).abs() < 1e-14);
    }
}
