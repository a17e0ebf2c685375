//! The existing RMS controller's command shaping (33)-(37), Fig. 8.

use crate::math::sgn;
use crate::params::Params;

/// Command shaping (33) on the motor rate command `θ̇m,des = N θ̇ℓ,des` (rad/s), returned as
/// the equivalent motor rate `Y_L / K_D` in rad/s: `θ̇m,des` up to `L`, beyond it
/// `(K_1 θ̇m,des − K_2 sgn θ̇m,des) / K_D`, with the table's `K_1, K_2, L` (Table 5; the
/// report notes they differ from (35)-(37)).
pub fn command_shaping(motor_rate_command: f64, params: &Params) -> f64 {
    let r = &params.rms;
    let w = motor_rate_command;
    if w.abs() <= r.l_shape { w } else { (r.k1 * w - r.k2 * sgn(w)) / params.servo.k_d }
}
