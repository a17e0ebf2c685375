//! The plant: arm (26), joint servos (22)-(25), stiction, and the analog tachometer filter,
//! integrated over one controller sample by the scheme `numerics.scheme` names: exponential
//! Runge–Kutta steps ([`exponential`], the default), classical Runge–Kutta sub-steps (the
//! fixed scheme), or error-controlled Dormand–Prince steps ([`adaptive`]).
//!
//! Stage: (plant state, held voltage, settings) => (plant state one sample later).
//!
//! Stiction (Figs. 6–7): a motor or link whose rate is exactly zero is held at rest while
//! the torque that holding needs stays within its breakaway level; it breaks away above.
//! For the links the holding torques couple through the mass matrix, so the held set is
//! found by solving the constrained system.
//!
//! The plant is a hybrid system: friction changes sign or sticks, a gearbox switches
//! between forward drive and backdrive, a torque saturates, a spring leaves its backlash
//! band. Each of these is a [`Modes`] entry with a guard function that is positive while
//! the mode holds. A sub-step is integrated with every mode held (each branch of the
//! right-hand side is smooth), and where a guard goes negative the sub-step is split at
//! its zero, located by regula falsi ([`step`]). A rate whose guard went through zero is
//! set to exactly zero there and the body sticks or reverses. `numerics.locate_events =
//! false` keeps the older scheme instead: modes taken afresh at every Runge–Kutta stage
//! and the stick logic applied between sub-steps (first order in the step at each event).

use crate::dynamics::ArmInertia;
use crate::filters::TachFilter;
use crate::friction::Friction;
use crate::math::{sat, sgn};
use crate::params::Params;
use crate::settings::{ControlSettings, ControllerKind, LinkFriction};
use crate::spring::{forward_drive, gear_deflection, gear_torque_on_motor, spring_energy, spring_torque_in};
pub use exponential::PhiCache;
use links::{held_links, link_accelerations, solve_spd3};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

mod adaptive;
mod exponential;
mod links;
mod step;
mod stick;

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
    /// Energy supplied through each motor, `∫ τ θ̇m dt` in J (its rate is the motor power
    /// `τ θ̇m`): a quadrature integrated with the state, by the same Runge–Kutta stages and
    /// event location, for the passivity monitor ([`crate::passivity`]); nothing reads it
    /// back into the dynamics. Zero in a state of before it existed (and left out of one
    /// where it is zero, as at every start).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub work: Vector3<f64>,
}

fn is_zero(v: &Vector3<f64>) -> bool {
    v.iter().all(|x| *x == 0.0)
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
            work: Vector3::zeros(),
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
            work: self.work + rate.work * h,
        }
    }

    /// `self += h · rate`, in place.
    fn add_assign_scaled(&mut self, rate: &PlantState, h: f64) {
        for (f, r) in self.filter.iter_mut().zip(&rate.filter) {
            for (x, d) in f.iter_mut().zip(r) {
                *x += h * d;
            }
        }
        self.ql += rate.ql * h;
        self.qld += rate.qld * h;
        self.qm += rate.qm * h;
        self.qmd += rate.qmd * h;
        self.work += rate.work * h;
    }

    /// The classical Runge–Kutta step of `h` from `self` with stages `k1` and `ks` (`k2`, `k3`,
    /// `k4`) at the fraction `theta` of the step, by its continuous extension of third order
    /// (`b₁ = θ − 3θ²/2 + 2θ³/3`, `b₂ = b₃ = θ² − 2θ³/3`, `b₄ = −θ²/2 + 2θ³/3`: the step's
    /// weights at `θ = 1`), without a further evaluation of the right-hand side.
    fn dense_rk4(&self, k1: &PlantState, ks: &[PlantState; 3], h: f64, theta: f64) -> PlantState {
        let (t2, t3) = (theta * theta, theta * theta * theta);
        let middle = t2 - 2.0 * t3 / 3.0;
        let mut at = self.add_scaled(k1, h * (theta - 1.5 * t2 + 2.0 * t3 / 3.0));
        at.add_assign_scaled(&ks[0], h * middle);
        at.add_assign_scaled(&ks[1], h * middle);
        at.add_assign_scaled(&ks[2], h * (2.0 * t3 / 3.0 - 0.5 * t2));
        at
    }

    /// Gear deflections `δ = θm − N θℓ` in rad.
    pub fn gear_deflection(&self, n: f64) -> Vector3<f64> {
        Vector3::from_fn(|j, _| gear_deflection(self.qm[j], self.ql[j], n))
    }

    /// Whether every number of the angles, rates and filter states is finite (first by
    /// their sum, which a NaN or an infinity makes non-finite; one by one where it is not,
    /// as a sum of finite numbers may overflow).
    pub fn is_finite(&self) -> bool {
        let sum = |v: &Vector3<f64>| v[0] + v[1] + v[2];
        let filters: f64 = self.filter.iter().map(|f| f[0] + f[1] + f[2] + f[3]).sum();
        if (sum(&self.ql) + sum(&self.qld) + sum(&self.qm) + sum(&self.qmd) + filters).is_finite() {
            return true;
        }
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
    /// What the faults in force do to the drives and tachometers ([`crate::fault`]).
    pub faults: crate::fault::Effect,
    /// The Coriolis and centrifugal torques included (the plant); the link-state
    /// observer's model leaves them out ([`crate::observer`]).
    pub coriolis: bool,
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

/// A signed mode: a body sliding one way or the other or held at rest, or a torque at its
/// upper or lower limit or free.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Sign {
    /// At rest (held by stiction), or a torque within its limits.
    #[default]
    Zero,
    /// Moving at a positive rate, or at the upper limit.
    Plus,
    /// Moving at a negative rate, or at the lower limit.
    Minus,
}

impl Sign {
    /// The sign of `x` (zero for zero).
    #[inline]
    pub fn of(x: f64) -> Self {
        if x > 0.0 {
            Sign::Plus
        } else if x < 0.0 {
            Sign::Minus
        } else {
            Sign::Zero
        }
    }

    /// `+1`, `−1` or `0`.
    #[inline]
    pub fn value(self) -> f64 {
        match self {
            Sign::Zero => 0.0,
            Sign::Plus => 1.0,
            Sign::Minus => -1.0,
        }
    }
}

/// The modes of one joint's servo, gearbox and link, each a branch of the right-hand side.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct JointModes {
    /// Motor sliding up or down, or held by stiction (with the gear band of the Full model).
    pub motor: Sign,
    /// Link sliding up or down, or held by stiction.
    pub link: Sign,
    /// Gearbox in forward drive (`θ̇m δ > 0`), efficiency `1/η_F`; else `η_B` (Full model).
    pub forward_drive: bool,
    /// Forward-drive torque limit `T_F` in force; else `T_B` (Full model).
    pub forward_limit: bool,
    /// Motor torque at `+limit`, `−limit` or free.
    pub saturation: Sign,
    /// Gear deflection beyond the backlash band, `|δ| > Δ`.
    pub beyond_backlash: bool,
}

/// The modes of the three joints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Modes {
    /// Per joint.
    pub joints: [JointModes; 3],
}

/// The kinds of guard, one per [`JointModes`] entry that can switch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Guard {
    /// A sliding motor's rate times its direction, or a held motor's breakaway margin.
    Motor = 0,
    /// A sliding link's rate times its direction, or a held link's breakaway margin.
    Link = 1,
    /// `±θ̇m δ`, positive in the drive mode in force (Full model, sliding motor).
    Drive = 2,
    /// `±(sgn(τm) θ̇m − 0.1758 rad/s)`, positive in the limit mode in force (Full model).
    Limit = 3,
    /// `limit − |τm|` when free, `±τm − limit` when saturated.
    Saturation = 4,
    /// `Δ − |δ|` inside the backlash band, `|δ| − Δ` beyond it.
    Spring = 5,
}

/// Number of guard kinds.
const GUARD_KINDS: usize = 6;

/// Guard values by kind and joint: positive while the mode holds; a mode with no guard in
/// the settings (a Simplified model's gearbox, a torque limit switched off) has `+∞`.
pub type Guards = [[f64; 3]; GUARD_KINDS];

/// The right-hand side at one state: its derivative, the servo outputs, the modes it was
/// evaluated in and their guards.
#[derive(Debug, Clone, Copy)]
pub struct Stage {
    /// The time derivative of the state.
    pub rate: PlantState,
    /// The servo outputs.
    pub out: ServoOutputs,
    /// The modes in force.
    pub modes: Modes,
    /// The guards of those modes.
    pub guards: Guards,
    /// The diagonal of the mass matrix in kg m².
    pub mass_diagonal: Vector3<f64>,
}

/// The link accelerations and what friction does at one state.
struct LinkSolve {
    /// Accelerations in rad/s².
    accel: Vector3<f64>,
    /// Links held at rest.
    held: [bool; 3],
    /// The direction in which each link at rest that is not held breaks away.
    release: [Sign; 3],
    /// Torques holding the held links in N m.
    hold: Vector3<f64>,
}

impl<'a> PlantContext<'a> {
    pub(super) fn motor_friction(&self) -> Friction {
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

    /// The servo of joint `j`: the motor acceleration and the filter derivative. Writes
    /// the outputs, the joint's servo modes (`held`, or taken from the state where `None`)
    /// and their guards.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn servo(
        &self,
        x: &PlantState,
        j: usize,
        held: Option<&JointModes>,
        friction: &Friction,
        out: &mut ServoOutputs,
        modes: &mut JointModes,
        guards: &mut Guards,
    ) -> (f64, [f64; 4]) {
        let s = &self.params.servo;
        let full = self.settings.full();
        let rate = x.qmd[j];
        let (tau_demand, filter_rate) = if self.settings.controller == ControllerKind::Off {
            (0.0, [0.0; 4])
        } else {
            let limit_i = full.then_some(self.params.rms.l_i);
            // A failed tachometer feeds the rate loop zero.
            let tach = if self.faults.tach_failed[j] { 0.0 } else { rate };
            let (y, dx, limited) = self.filter.evaluate(&x.filter[j], tach, limit_i);
            out.tach_limited[j] = limited;
            let mut u = self.u_digital[j] - y;
            if full && u.abs() > s.l_a {
                u = sat(u, s.l_a);
                out.amplifier_saturated[j] = true;
            }
            ((u - s.kb * rate) * s.kt_over_rl, dx)
        };
        // A lost drive gives no torque.
        let tau_demand = if self.faults.drive_lost[j] { 0.0 } else { tau_demand };
        let delta = gear_deflection(x.qm[j], x.ql[j], s.n);
        let limit_switch = sgn(tau_demand) * rate - s.torque_mode_speed;
        let forward_limit = held.map_or(limit_switch > 0.0, |m| m.forward_limit);
        let limit = if !self.settings.torque_limit {
            f64::INFINITY
        } else if full && !forward_limit {
            s.t_b
        } else {
            s.t_f
        };
        // A reduced torque limit holds whether or not the run's limit is switched on.
        let fraction = self.faults.torque_fraction[j];
        let limit =
            if fraction < 1.0 { fraction * if limit.is_finite() { limit } else { s.t_f } } else { limit };
        let saturation = held.map_or(
            if tau_demand > limit {
                Sign::Plus
            } else if tau_demand < -limit {
                Sign::Minus
            } else {
                Sign::Zero
            },
            |m| m.saturation,
        );
        let tau = match saturation {
            Sign::Zero => tau_demand,
            Sign::Plus => limit,
            Sign::Minus => -limit,
        };
        let beyond = held.map_or(delta.abs() > s.backlash, |m| m.beyond_backlash);
        let tau_g = spring_torque_in(delta, beyond, s);
        out.tau_demand[j] = tau_demand;
        out.tau[j] = tau;
        out.tau_limit[j] = limit;
        out.tau_gear[j] = tau_g;
        out.torque_saturated[j] = tau != tau_demand;
        // The excess torque on a motor at rest: at rest the gear with its efficiencies (23)
        // holds any torque between what it passes in backdrive and in forward drive.
        let rest_drive = || {
            if full {
                let (a, b) =
                    (gear_torque_on_motor(tau_g, false, s, true), gear_torque_on_motor(tau_g, true, s, true));
                tau - crate::math::clamp(tau, a.min(b), a.max(b))
            } else {
                tau - tau_g
            }
        };
        let locked = self.faults.locked[j];
        let (motion, forward, rest) = match held {
            // A locked joint's motor is held whatever the torque on it.
            _ if locked => (Sign::Zero, false, None),
            Some(m) => (m.motor, m.forward_drive, None),
            None if rate != 0.0 => (Sign::of(rate), forward_drive(rate, delta), None),
            None => {
                let d = rest_drive();
                if d.abs() <= friction.breakaway {
                    (Sign::Zero, false, Some(d))
                } else {
                    // Breaking away: the gear mode is the one of the motion about to start.
                    let m = Sign::of(d);
                    (m, forward_drive(m.value(), delta), Some(d))
                }
            }
        };
        *modes = JointModes {
            motor: motion,
            link: modes.link,
            forward_drive: forward,
            forward_limit,
            saturation,
            beyond_backlash: beyond,
        };
        let accel = if locked {
            0.0
        } else if motion == Sign::Zero {
            let d = rest.unwrap_or_else(rest_drive);
            guards[Guard::Motor as usize][j] = friction.breakaway - d.abs();
            0.0
        } else {
            guards[Guard::Motor as usize][j] = motion.value() * rate;
            if full {
                guards[Guard::Drive as usize][j] = if forward { rate * delta } else { -rate * delta };
            }
            let drive = tau - gear_torque_on_motor(tau_g, forward, s, full);
            (drive - friction.level(rate.abs()) * motion.value()) / s.jm
        };
        if self.settings.torque_limit {
            if full {
                guards[Guard::Limit as usize][j] = if forward_limit { limit_switch } else { -limit_switch };
            }
            guards[Guard::Saturation as usize][j] = match saturation {
                Sign::Zero => limit - tau_demand.abs(),
                Sign::Plus => tau_demand - limit,
                Sign::Minus => -tau_demand - limit,
            };
        }
        guards[Guard::Spring as usize][j] =
            if beyond { delta.abs() - s.backlash } else { s.backlash - delta.abs() };
        (accel, filter_rate)
    }

    /// The time derivative of the plant state, and the servo outputs at this instant.
    pub fn derivative(&self, x: &PlantState) -> (PlantState, ServoOutputs) {
        let stage = self.evaluate(x, None);
        (stage.rate, stage.out)
    }

    /// The right-hand side at `x` with the modes `held`, or with the modes the state is in
    /// where `None`.
    pub fn evaluate(&self, x: &PlantState, held: Option<&Modes>) -> Stage {
        let s = &self.params.servo;
        let mut out = ServoOutputs::default();
        let mut modes = Modes::default();
        let mut guards = [[f64::INFINITY; 3]; GUARD_KINDS];
        let mut rate = PlantState {
            ql: x.qld,
            qld: Vector3::zeros(),
            qm: x.qmd,
            qmd: Vector3::zeros(),
            filter: [[0.0; 4]; 3],
            work: Vector3::zeros(),
        };
        let motor_friction = self.motor_friction();
        for j in 0..3 {
            let (accel, filter_rate) = self.servo(
                x,
                j,
                held.map(|m| &m.joints[j]),
                &motor_friction,
                &mut out,
                &mut modes.joints[j],
                &mut guards,
            );
            rate.filter[j] = filter_rate;
            rate.qmd[j] = accel;
            if self.faults.locked[j] {
                // Held whatever the state says its rate is (a snapshot taken elsewhere).
                rate.qm[j] = 0.0;
            }
            // The power into the motor's rotor: the torque on it at the rate it turns.
            rate.work[j] = out.tau[j] * rate.qm[j];
        }
        let (m, h) = if self.coriolis {
            self.inertia.mass_and_coriolis(&x.ql, &x.qld)
        } else {
            (self.inertia.mass_matrix(&x.ql), Vector3::zeros())
        };
        let drive = out.tau_gear * s.n - h;
        let friction = self.link_friction();
        if self.settings.link_friction == LinkFriction::Discontinuous {
            // No link modes and no link guards: the friction follows the stage's own rate.
            let f = Vector3::from_fn(|j, _| friction.torque(x.qld[j]));
            rate.qld = solve_spd3(&m, &(drive - f));
            return Stage { rate, out, modes, guards, mass_diagonal: m.diagonal() };
        }
        let links = match held {
            Some(held) => held_links(&m, &drive, &x.qld, &friction, held),
            None => link_accelerations(&m, &drive, &x.qld, &friction),
        };
        for (j, (joint, guard)) in modes.joints.iter_mut().zip(&mut guards[Guard::Link as usize]).enumerate()
        {
            if links.held[j] {
                joint.link = Sign::Zero;
                *guard = friction.breakaway - links.hold[j].abs();
            } else {
                joint.link = match held {
                    Some(held) => held.joints[j].link,
                    None if x.qld[j] != 0.0 => Sign::of(x.qld[j]),
                    None => links.release[j],
                };
                *guard = joint.link.value() * x.qld[j];
            }
        }
        rate.qld = links.accel;
        Stage { rate, out, modes, guards, mass_diagonal: m.diagonal() }
    }

    /// One classical Runge–Kutta step of `h` from `x` with first stage `k1`, with the
    /// modes `held` (or, where `None`, the modes of each stage's own state).
    fn rk4(&self, x: &PlantState, k1: &PlantState, h: f64, held: Option<&Modes>) -> PlantState {
        self.rk4_stages(x, k1, h, held).0
    }

    /// [`PlantContext::rk4`], with its stages `k2`, `k3`, `k4` (for its dense output,
    /// [`PlantState::dense_rk4`]).
    #[inline(always)]
    fn rk4_stages(
        &self,
        x: &PlantState,
        k1: &PlantState,
        h: f64,
        held: Option<&Modes>,
    ) -> (PlantState, [PlantState; 3]) {
        let k2 = self.evaluate(&x.add_scaled(k1, 0.5 * h), held).rate;
        let k3 = self.evaluate(&x.add_scaled(&k2, 0.5 * h), held).rate;
        let k4 = self.evaluate(&x.add_scaled(&k3, h), held).rate;
        let w = h / 6.0;
        // In place: the same operations in the same order as `x + w k1 + 2w k2 + 2w k3 + w k4`
        // taken left to right, so the same bits.
        let mut next = x.add_scaled(k1, w);
        next.add_assign_scaled(&k2, 2.0 * w);
        next.add_assign_scaled(&k3, 2.0 * w);
        next.add_assign_scaled(&k4, w);
        (next, [k2, k3, k4])
    }

    /// Advances `x` by one controller sample of `substeps` sub-steps of `h` seconds each.
    /// Returns the servo outputs at the start of the sample.
    pub fn integrate(&self, x: &mut PlantState, h: f64, substeps: u32) -> ServoOutputs {
        if self.params.numerics.locate_events {
            let mut stage = self.evaluate(x, None);
            let out = stage.out;
            for _ in 0..substeps {
                self.step_located(x, &mut stage, h);
            }
            out
        } else {
            let mut out = None;
            for _ in 0..substeps {
                let first = self.step_unlocated(x, h);
                out.get_or_insert(first);
            }
            out.unwrap_or_else(|| self.derivative(x).1)
        }
    }

    /// Total mechanical energy in J: link and motor kinetic energy plus spring energy.
    pub fn mechanical_energy(&self, x: &PlantState) -> f64 {
        let s = &self.params.servo;
        let motors: f64 = x.qmd.iter().map(|w| 0.5 * s.jm * w * w).sum();
        let springs: f64 = x.gear_deflection(s.n).iter().map(|d| spring_energy(*d, s)).sum();
        self.inertia.kinetic_energy(&x.ql, &x.qld) + motors + springs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sum's fast path of [`PlantState::is_finite`] misses no NaN or infinity and takes
    /// finite numbers whose sum overflows for finite.
    #[test]
    fn a_state_is_finite_exactly_when_each_number_is() {
        let fine = PlantState::at_rest(Vector3::new(0.1, 0.2, 0.3), Vector3::new(1e-3, 0.0, -1e-3), 1842.0);
        assert!(fine.is_finite());
        let mut filter = fine;
        filter.filter[2][3] = f64::NAN;
        assert!(!filter.is_finite());
        let mut opposite = fine;
        (opposite.qmd[0], opposite.qld[1]) = (f64::INFINITY, f64::NEG_INFINITY);
        assert!(!opposite.is_finite());
        let mut large = fine;
        (large.qm, large.filter[0]) = (Vector3::repeat(f64::MAX), [f64::MAX; 4]);
        assert!(large.is_finite());
        // The work supplied is not among the numbers checked.
        let mut work = fine;
        work.work[0] = f64::NAN;
        assert!(work.is_finite());
    }
}
