//! Stiction/friction (19), Fig. 4, for the motors and the links.
//!
//! `f(v) = [(T_B0 − T_C) e^{−|v|/ν} + T_C] sgn v`; the printed exponent lacks its minus
//! sign (MODEL.md sec. 4). The stick logic that holds a body exactly at rest (Figs. 6–7)
//! lives in [`crate::plant`], since for the links it couples the three joints.

use crate::math::{exp, sgn};

/// One friction characteristic: sliding level `T_C`, breakaway level `T_B0 ≥ T_C`, and the
/// transition rate `ν`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Friction {
    /// Sliding (Coulomb) level `T_C` in N m.
    pub sliding: f64,
    /// Breakaway (stiction) level `T_B0` in N m; a body at rest stays there under less.
    pub breakaway: f64,
    /// Transition rate `ν` in rad/s.
    pub nu: f64,
}

impl Friction {
    /// The friction torque (19) in N m opposing motion at rate `v` rad/s (zero at `v = 0`).
    #[inline]
    pub fn torque(&self, v: f64) -> f64 {
        self.level(v.abs()) * sgn(v)
    }

    /// The friction level in N m at speed `speed = |v|` rad/s: from `T_B0` at rest down to `T_C`.
    #[inline]
    pub fn level(&self, speed: f64) -> f64 {
        let excess = self.breakaway - self.sliding;
        if excess > 0.0 { excess * exp(-speed / self.nu) + self.sliding } else { self.sliding }
    }

    /// Friction at the instant of breakaway, opposing a net driving torque `drive` N m.
    #[inline]
    pub fn breakaway_torque(&self, drive: f64) -> f64 {
        self.breakaway * sgn(drive)
    }
}
