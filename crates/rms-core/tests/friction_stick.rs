//! Stiction: a motor and a link at rest under torque below the friction level stay exactly
//! at rest, and break away above it.

mod common;
use common::coasting;
use rms_core::params::ServoParams;
use rms_core::{Params, Simulation};

/// The deflection inside the backlash band at which the spring carries `torque` N m.
fn deflection_for(torque: f64) -> f64 {
    rms_core::spring::inverse_spring(torque, &ServoParams::default())
}

fn coast(torque: f64) -> (Simulation, rms_core::Telemetry) {
    let d = deflection_for(torque);
    let scenario = coasting(true, [d, -d, d], 5.0);
    let mut sim = Simulation::new(Params::default(), &scenario).unwrap();
    let first = *sim.telemetry();
    sim.run_until(5.0, |_| {}).unwrap();
    (sim, first)
}

#[test]
fn motor_and_link_stay_at_rest_below_friction() {
    let s = ServoParams::default();
    // Spring torque 0.9 T_mf: below the motor friction, and N τ_G below the link friction.
    let (sim, first) = coast(0.9 * s.t_mf);
    let t = sim.telemetry();
    assert_eq!(t.qmd, [0.0; 3]);
    assert_eq!(t.qld, [0.0; 3]);
    assert_eq!(t.qm, first.qm, "motor angles must not move by a bit");
    assert_eq!(t.ql, first.ql, "link angles must not move by a bit");
    assert_eq!(t.motor_stuck, [true; 3]);
    assert_eq!(t.link_stuck, [true; 3]);
}

#[test]
fn motor_breaks_away_while_link_holds() {
    let s = ServoParams::default();
    // Between T_mf and T_of / N: the motor slips, the link is held.
    let torque = 0.5 * (s.t_mf + s.t_of / s.n);
    assert!(torque > s.t_mf && torque * s.n < s.t_of);
    let (sim, first) = coast(torque);
    let t = sim.telemetry();
    for j in 0..3 {
        assert!((t.qm[j] - first.qm[j]).abs() > 1e-3, "motor {j} should have moved");
    }
    assert_eq!(t.ql, first.ql, "links must stay exactly at rest");
}

#[test]
fn motor_and_link_break_away_above_friction() {
    let s = ServoParams::default();
    // Spring torque 2 T_of / N: above both levels.
    let (sim, first) = coast(2.0 * s.t_of / s.n);
    let t = sim.telemetry();
    for j in 0..3 {
        assert!((t.qm[j] - first.qm[j]).abs() > 1e-3, "motor {j} should have moved");
        assert!((t.ql[j] - first.ql[j]).abs() > 1e-9, "link {j} should have moved");
    }
}

#[test]
fn a_released_motor_comes_to_rest_without_chatter() {
    let s = ServoParams::default();
    let (sim, _) = coast(0.5 * (s.t_mf + s.t_of / s.n));
    // The motor slides until the spring relaxes under T_mf, then stays stuck (exactly zero).
    assert_eq!(sim.telemetry().qmd, [0.0; 3]);
    assert!(sim.telemetry().tau_gear.iter().all(|t| t.abs() <= s.t_mf));
}

/// The report's link friction (`LinkFriction::Discontinuous`): no stick logic, so a link
/// under a torque below its friction level is not held; it chatters about zero rate, the
/// rate bounded by what one sub-step of friction and drive can change (the report's
/// "insignificant numerical oscillations"), and barely moves.
#[test]
fn the_reports_discontinuous_link_friction_chatters_where_sticking_holds() {
    let s = ServoParams::default();
    let d = deflection_for(0.9 * s.t_mf);
    let mut scenario = coasting(true, [d, -d, d], 5.0);
    scenario.link_friction = rms_core::LinkFriction::Discontinuous;
    let mut sim = Simulation::new(Params::default(), &scenario).unwrap();
    let first = *sim.telemetry();
    let (mut moving, mut peak_rate) = (0, 0.0_f64);
    sim.run_until(5.0, |t| {
        moving += usize::from(t.qld.iter().any(|v| *v != 0.0));
        peak_rate = t.qld.iter().fold(peak_rate, |m, v| m.max(v.abs()));
    })
    .unwrap();
    let t = sim.telemetry();
    assert!(moving > 100, "the links are never held: {moving} samples moving");
    assert!(peak_rate > 0.0 && peak_rate < 1e-5, "chatter bounded: peak link rate {peak_rate:e} rad/s");
    let drift = t.ql.iter().zip(&first.ql).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(drift < 1e-5, "the links barely move: {drift:e} rad");
    // The motors keep their own stick logic.
    assert_eq!(t.qmd, [0.0; 3]);
}
