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
use crate::spring::{gear_deflection, gear_torque_on_motor, spring_energy, spring_torque};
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
        Self { ql, qld: Vector3::zeros(), qm: ql * n + deflection, qmd: Vector3::zeros(), filter: [[0.0; 4]; 3] }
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
    #[inline]
    fn servo(&self, x: &PlantState, j: usize, rate: f64, out: &mut ServoOutputs) -> (f64, [f64; 4]) {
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
        let limit = if !self.settings.torque_limit {
            f64::INFINITY
        } else if full && sgn(tau_demand) * rate <= s.torque_mode_speed {
            s.t_b
        } else {
            s.t_f
        };
        let tau = tau_demand.clamp(-limit, limit);
        let delta = gear_deflection(x.qm[j], x.ql[j], s.n);
        let tau_g = spring_torque(delta, s);
        out.tau_demand[j] = tau_demand;
        out.tau[j] = tau;
        out.tau_limit[j] = limit;
        out.tau_gear[j] = tau_g;
        out.torque_saturated[j] = tau != tau_demand;
        (tau - gear_torque_on_motor(tau_g, rate, delta, s, full), filter_rate)
    }

    /// The time derivative of the plant state, and the servo outputs at this instant.
    pub fn derivative(&self, x: &PlantState) -> (PlantState, ServoOutputs) {
        let s = &self.params.servo;
        let mut out = ServoOutputs::default();
        let mut dx = PlantState { ql: x.qld, qld: Vector3::zeros(), qm: x.qmd, qmd: Vector3::zeros(), filter: [[0.0; 4]; 3] };
        let motor_friction = self.motor_friction();
        for j in 0..3 {
            let rate = x.qmd[j];
            let (drive, filter_rate) = self.servo(x, j, rate, &mut out);
            dx.filter[j] = filter_rate;
            dx.qmd[j] = motor_acceleration(drive, rate, &motor_friction, s.jm);
        }
        let (m, h) = self.inertia.mass_and_coriolis(&x.ql, &x.qld);
        let drive = out.tau_gear * s.n - h;
        dx.qld = link_accelerations(&m, &drive, &x.qld, &self.link_friction()).0;
        (dx, out)
    }

    /// Advances `x` by one classical Runge–Kutta step of `h` seconds, then applies the stick
    /// logic. Returns the servo outputs at the start of the step.
    pub fn rk4_step(&self, x: &mut PlantState, h: f64) -> ServoOutputs {
        self.stick_before_step(x, h);
        let (k1, out) = self.derivative(x);
        let (k2, _) = self.derivative(&x.add_scaled(&k1, 0.5 * h));
        let (k3, _) = self.derivative(&x.add_scaled(&k2, 0.5 * h));
        let (k4, _) = self.derivative(&x.add_scaled(&k3, h));
        let before = *x;
        let mut next = *x;
        let w = h / 6.0;
        next = next.add_scaled(&k1, w);
        next = next.add_scaled(&k2, 2.0 * w);
        next = next.add_scaled(&k3, 2.0 * w);
        next = next.add_scaled(&k4, w);
        self.stick(&before, &mut next);
        *x = next;
        out
    }

    /// Before a sub-step: a body that friction would stop within the step, and that can be
    /// held at rest, is stopped now. Without this a Runge–Kutta stage would see the rate
    /// cross zero, flip the friction and chatter instead of sticking (Fig. 7's band `ε`,
    /// sized to the rate friction removes in one sub-step).
    fn stick_before_step(&self, x: &mut PlantState, h: f64) {
        let p = self.params;
        let motor_friction = self.motor_friction();
        let mut scratch = ServoOutputs::default();
        for j in 0..3 {
            let v = x.qmd[j];
            if v != 0.0 {
                let (drive, _) = self.servo(x, j, 0.0, &mut scratch);
                let margin = motor_friction.breakaway - drive.abs();
                if margin >= 0.0 && v.abs() <= (h * margin / p.servo.jm).max(p.friction.motor_band) {
                    x.qmd[j] = 0.0;
                }
            }
        }
        if x.qld.iter().all(|v| *v == 0.0) {
            return;
        }
        let friction = self.link_friction();
        let m = self.inertia.mass_matrix(&x.ql);
        let candidates: Vec<usize> = (0..3)
            .filter(|&j| {
                let v = x.qld[j];
                v != 0.0 && v.abs() <= (h * friction.breakaway / m[(j, j)]).max(p.friction.link_band)
            })
            .collect();
        self.hold_links(x, &candidates);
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
        let tau_gear = Vector3::from_fn(|j, _| spring_torque(gear_deflection(x.qm[j], x.ql[j], p.servo.n), &p.servo));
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
                let (drive, _) = self.servo(x, j, 0.0, &mut scratch);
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
    // The reduced matrix is symmetric positive definite; a failure means a non-finite state,
    // which the runaway check then reports.
    a.cholesky().map_or_else(|| Vector3::repeat(f64::NAN), |c| c.solve(&b))
}
