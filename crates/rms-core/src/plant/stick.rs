//! Stiction's hold logic: when a motor or a link whose rate reaches zero is held at rest by
//! friction (the friction curve itself is [`crate::friction`]; which branch friction is on
//! is chosen with the plant's modes in `plant.rs`). Used between sub-steps by the unlocated
//! scheme and after each located event ([`super::step`]).

use super::{Guard, PlantContext, PlantState, Sign, Stage};
use crate::settings::LinkFriction;

impl PlantContext<'_> {
    /// Before an unlocated sub-step: a body that friction would stop within the step, and
    /// that can be held at rest, is stopped now. Without this a Runge–Kutta stage would see
    /// the rate cross zero, flip the friction and chatter instead of sticking (Fig. 7's
    /// band `ε`, sized to the rate friction removes in one sub-step). Returns whether a
    /// rate changed.
    pub(super) fn stick_before_step(&self, x: &mut PlantState, h: f64, stage: &Stage) -> bool {
        let p = self.params;
        let motor_reach = (h * self.motor_friction().breakaway / p.servo.jm).max(p.friction.motor_band);
        let link_breakaway = self.link_friction().breakaway;
        let motors = std::array::from_fn(|j| x.qmd[j] != 0.0 && x.qmd[j].abs() <= motor_reach);
        let sticking = self.settings.link_friction == LinkFriction::Sticking;
        let links = std::array::from_fn(|j| {
            let v = x.qld[j];
            sticking
                && v != 0.0
                && v.abs() <= (h * link_breakaway / stage.mass_diagonal[j]).max(p.friction.link_band)
        });
        let rates = x.qmd;
        // Held, and with a margin that stops the motor within the step.
        self.stop_where_held(x, motors, links, |j, margin| {
            rates[j].abs() <= (h * margin / p.servo.jm).max(p.friction.motor_band)
        })
    }

    /// After an unlocated sub-step: rates that crossed zero or sit inside the band are set
    /// to exactly zero where the body can be held at rest.
    pub(super) fn stick_after_step(&self, before: &PlantState, x: &mut PlantState) {
        let f = &self.params.friction;
        let stopped = |v0: f64, v1: f64, band: f64| v1 != 0.0 && (v0 * v1 <= 0.0 || v1.abs() < band);
        let motors = std::array::from_fn(|j| stopped(before.qmd[j], x.qmd[j], f.motor_band));
        let sticking = self.settings.link_friction == LinkFriction::Sticking;
        let links = std::array::from_fn(|j| sticking && stopped(before.qld[j], x.qld[j], f.link_band));
        self.stop_where_held(x, motors, links, |_, _| true);
    }

    /// Sets to exactly zero the rates of the candidate `motors` and `links` that friction
    /// can hold at rest, with all candidates at rest (for a motor, also where `motor_ok`
    /// accepts its joint and holding margin in N m). Returns whether a rate changed.
    pub(super) fn stop_where_held(
        &self,
        x: &mut PlantState,
        motors: [bool; 3],
        links: [bool; 3],
        motor_ok: impl Fn(usize, f64) -> bool,
    ) -> bool {
        if !motors.iter().chain(&links).any(|&c| c) {
            return false;
        }
        let mut trial = *x;
        for j in 0..3 {
            if motors[j] {
                trial.qmd[j] = 0.0;
            }
            if links[j] {
                trial.qld[j] = 0.0;
            }
        }
        let held = self.evaluate(&trial, None);
        let mut changed = false;
        for (j, joint) in held.modes.joints.iter().enumerate() {
            if motors[j] && joint.motor == Sign::Zero && motor_ok(j, held.guards[Guard::Motor as usize][j]) {
                x.qmd[j] = 0.0;
                changed = true;
            }
            if links[j] && joint.link == Sign::Zero {
                x.qld[j] = 0.0;
                changed = true;
            }
        }
        changed
    }
}
