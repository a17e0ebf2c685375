//! The Full (truth) model's limits: forward/backdrive torque limit, command shaping, the
//! RMS trim limit, and that the Full and Simplified models differ only through them.

mod common;
use common::scenario;
use rms_core::controller::command_shaping;
use rms_core::{Fidelity, Params, Simulation, Telemetry};

fn full_run(name: &str) -> Vec<Telemetry> {
    let mut sc = scenario(name);
    sc.fidelity = Fidelity::Full;
    let mut sim = Simulation::new(Params::default(), &sc).unwrap();
    let mut out = Vec::new();
    sim.run_until(sc.duration, |s| out.push(*s)).unwrap();
    out
}

#[test]
fn command_shaping_uses_table_5_above_the_breakpoint() {
    let p = Params::default();
    assert_eq!(command_shaping(5.0, &p), 5.0);
    assert_eq!(command_shaping(-8.86, &p), -8.86);
    let w = 74.0;
    let shaped = command_shaping(w, &p);
    assert!((shaped - (11.378 * w - 6.757) / 11.378).abs() < 1e-12);
    assert!((command_shaping(-w, &p) + shaped).abs() < 1e-12, "odd");
}

#[test]
fn torque_limit_follows_the_forward_backdrive_logic() {
    let p = Params::default().servo;
    let samples = full_run("fig14");
    let mut backdrive_limited = 0;
    for s in &samples {
        for j in 0..3 {
            let forward = s.tau_demand[j].signum() * s.qmd[j] > p.torque_mode_speed;
            let expected = if forward { p.t_f } else { p.t_b };
            assert_eq!(s.tau_limit[j], expected, "t = {} joint {j}", s.t);
            assert!(s.tau[j].abs() <= expected);
            backdrive_limited += usize::from(s.torque_saturated[j] && !forward);
        }
    }
    assert!(backdrive_limited > 0, "the case must exercise the backdrive limit T_B");
}

#[test]
fn unloaded_rms_step_drives_the_trim_to_its_limit() {
    // 0.04 rad/s of joint rate is 74 rad/s of motor speed: the back EMF alone needs
    // K_B · 74 = 17 V, far beyond what the trim may give (L_T K_A = 2.9 V).
    let samples = full_run("fig30");
    assert!(samples.iter().any(|s| s.trim_limited.iter().any(|&b| b)));
    let simplified = {
        let sc = scenario("fig30");
        let mut sim = Simulation::new(Params::default(), &sc).unwrap();
        let mut out = Vec::new();
        sim.run_until(sc.duration, |s| out.push(*s)).unwrap();
        out
    };
    assert!(
        simplified.iter().all(|s| !s.trim_limited.iter().any(|&b| b)),
        "the Simplified model has no trim limit"
    );
    assert_ne!(samples.last().unwrap().ql, simplified.last().unwrap().ql);
}
