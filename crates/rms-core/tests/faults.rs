//! Each fault's physical effect, against the same run without it: a locked joint's motor
//! stops and is held, its link swings on the gear's spring only; a lost drive gives no
//! torque and the joint stops following; a reduced torque limit caps the torque; a failed
//! tachometer takes the rate loop's damping; an encoder bias offsets where the joint
//! settles by the bias over the gear ratio; a larger backlash leaves a deflection inside
//! the band, on its soft spring; a heavier payload than the controller assumes slows the
//! response; a stuck or noisy hand-controller axis and a command latency change the
//! commanded rates as they say. Faults are part of the state: a snapshot carries them,
//! and clearing them restores the nominal drive.

#![cfg(not(target_arch = "wasm32"))]

mod common;

use rms_core::{
    Action, CommandMode, ControllerKind, Event, Fault, OperatorCommand, Params, Profile, Scenario,
    Simulation, Telemetry,
};

/// Runs `sc` to its duration with `faults` applied at their times; every sample.
fn run(sc: &Scenario, faults: &[(f64, Fault)]) -> Vec<Telemetry> {
    let mut sim = Simulation::new(Params::default(), sc).unwrap();
    for (at, fault) in faults {
        sim.schedule(Event { at: *at, action: Action::Fault { fault: *fault } }).unwrap();
    }
    let mut out = Vec::new();
    sim.run_until(sc.duration, |s| out.push(*s)).unwrap();
    out
}

fn after(samples: &[Telemetry], t: f64) -> impl Iterator<Item = &Telemetry> {
    samples.iter().filter(move |s| s.t >= t)
}

/// Fig. 11's loaded arm under the RMS controller, commanded nothing: it holds still.
fn holding(duration: f64) -> Scenario {
    let mut sc = common::scenario("fig11");
    sc.command.level = 0.0;
    sc.duration = duration;
    sc
}

#[test]
fn a_lost_drive_gives_no_torque_and_the_joint_stops_following() {
    let sc = common::scenario("fig13");
    let nominal = run(&sc, &[]);
    let faulted = run(&sc, &[(2.0, Fault::DriveLost { joint: 1 })]);
    assert!(after(&faulted, 2.0).all(|s| s.tau[1] == 0.0), "joint 2's motor gives no torque");
    assert!(after(&nominal, 2.0).any(|s| s.tau[1].abs() > 0.05), "it did without the fault");
    assert!(after(&faulted, 2.0).any(|s| s.tau[0] != 0.0), "the other drives go on");
    let lag = |r: &[Telemetry]| r.iter().map(|s| (s.ql[1] - s.ql_des[1]).abs()).fold(0.0, f64::max);
    assert!(
        lag(&faulted) > 3.0 * lag(&nominal),
        "joint 2 no longer follows: {} against {}",
        lag(&faulted),
        lag(&nominal)
    );
}

#[test]
fn a_reduced_torque_limit_caps_the_motor_torque() {
    let sc = common::scenario("fig13");
    let t_f = Params::default().servo.t_f;
    let nominal = run(&sc, &[]);
    let faulted = run(&sc, &[(0.0, Fault::TorqueLimit { joint: 0, fraction: 0.2 })]);
    let peak = |r: &[Telemetry]| r.iter().map(|s| s.tau[0].abs()).fold(0.0, f64::max);
    assert!(peak(&nominal) > 0.3 * t_f, "the fault bites: nominal peak {}", peak(&nominal));
    assert!(peak(&faulted) <= 0.2 * t_f * (1.0 + 1e-12), "capped at 20 % of T_F: {}", peak(&faulted));
    assert!(faulted.iter().any(|s| s.torque_saturated[0]));
}

#[test]
fn a_failed_tachometer_takes_the_rate_loops_damping() {
    // The loaded θ step under the RMS controller: its motor loop is damped by the tach.
    let sc = common::scenario("fig11");
    let nominal = run(&sc, &[]);
    let faulted = run(&sc, &[(0.0, Fault::TachFailed { joint: 0 })]);
    let swing = |r: &[Telemetry]| {
        let v: Vec<f64> = after(r, 1.0).map(|s| s.qmd[0]).collect();
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
    };
    let (a, b) = (swing(&nominal), swing(&faulted));
    assert!(b > 1.5 * a, "motor-rate swing with the tach failed {b} rad/s against {a} rad/s");
}

#[test]
fn an_encoder_bias_offsets_where_the_joint_settles_by_the_bias_over_the_gear_ratio() {
    let sc = holding(60.0);
    let n = Params::default().servo.n;
    // Beyond the backlash band (motor side), so that the link is pushed.
    let bias = 40.0;
    let nominal = run(&sc, &[]);
    let faulted = run(&sc, &[(0.0, Fault::EncoderBias { joint: 0, bias })]);
    let moved = faulted.last().unwrap().ql[0] - nominal.last().unwrap().ql[0];
    assert!(
        (moved + bias / n).abs() < 0.2 * bias / n,
        "link 1 moved {moved} rad, expected {} rad",
        -bias / n
    );
}

#[test]
fn a_larger_backlash_leaves_a_deflection_inside_the_band_with_its_soft_spring() {
    let backlash = Params::default().servo.backlash;
    let mut sc = common::coasting(true, [2.0 * backlash, 0.0, 0.0], 0.05);
    // The Full model's gearbox (the Simplified one has no backlash band).
    sc.fidelity = rms_core::Fidelity::Full;
    let nominal = run(&sc, &[]);
    let faulted = run(&sc, &[(0.0, Fault::Backlash { factor: 3.0 })]);
    // At 2Δ: beyond the nominal band, K_G Δ + T_Δ; inside a band of 3Δ, T_Δ (2/3)².
    let s = Params::default().servo;
    let worn = rms_core::params::ServoParams { backlash: 3.0 * backlash, ..s.clone() };
    let (stiff, soft) = (s.k_g * backlash + s.t_delta, s.t_delta * 4.0 / 9.0);
    assert!(
        (nominal[0].tau_gear[0] - stiff).abs() < 1e-9 * stiff,
        "{} against {stiff}",
        nominal[0].tau_gear[0]
    );
    assert!(
        (faulted[0].tau_gear[0] - soft).abs() < 1e-9 * stiff,
        "{} against {soft}",
        faulted[0].tau_gear[0]
    );
    let at = faulted[0].gear_deflection[0];
    assert!((faulted[0].tau_gear[0] - rms_core::spring::spring_torque(at, &worn)).abs() < 1e-12);
}

#[test]
fn a_heavier_payload_than_the_controller_assumes_slows_the_response() {
    let sc = common::scenario("fig13");
    let nominal = run(&sc, &[]);
    let faulted = run(&sc, &[(0.0, Fault::PayloadMass { factor: 3.0 })]);
    // The time the end effector first reaches 90 % of the commanded θ̇.
    let rise =
        |r: &[Telemetry]| r.iter().find(|s| s.pose_rate[0] >= 0.9 * 0.003).map_or(f64::INFINITY, |s| s.t);
    assert!(rise(&faulted) > rise(&nominal) + 0.1, "rise {} s against {} s", rise(&faulted), rise(&nominal));
}

#[test]
fn a_stuck_axis_holds_its_rate_and_a_noisy_one_wanders_within_its_amplitude() {
    let sc = common::scenario("fig13");
    // θ̇ is commanded to zero at 10 s; stuck at 0.002 rad/s from 12 s it stays there.
    let stuck = run(&sc, &[(12.0, Fault::AxisStuck { axis: 0, rate: 0.002 })]);
    assert!(after(&stuck, 12.1).all(|s| (s.pose_rate_ref[0] - 0.002).abs() < 1e-12));
    assert!(stuck.iter().any(|s| s.t > 11.0 && s.t < 12.0 && s.pose_rate_ref[0] == 0.0));
    let noisy = run(&sc, &[(12.0, Fault::AxisNoise { axis: 1, amplitude: 0.005 })]);
    let x: Vec<f64> = after(&noisy, 12.1).map(|s| s.pose_rate_ref[1]).collect();
    assert!(x.iter().all(|v| v.abs() <= 0.005 + 1e-12));
    let spread =
        x.iter().copied().fold(f64::NEG_INFINITY, f64::max) - x.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(spread > 0.008, "the noise spans its range: {spread}");
    assert_eq!(noisy, run(&sc, &[(12.0, Fault::AxisNoise { axis: 1, amplitude: 0.005 })]), "the same bits");
}

#[test]
fn under_a_latency_a_command_takes_effect_that_much_later() {
    let mut sc = holding(10.0);
    sc.controller = ControllerKind::Modified;
    let mut sim = Simulation::new(Params::default(), &sc).unwrap();
    sim.inject(Fault::Latency { seconds: 2.0 }).unwrap();
    sim.run_until(1.0, |_| {}).unwrap();
    let push =
        OperatorCommand { mode: CommandMode::Cartesian, rates: [0.0, 0.01, 0.0], profile: Profile::Step };
    sim.set_operator_command(push).unwrap();
    let mut first = None;
    sim.run_until(5.0, |s| {
        if first.is_none() && s.pose_rate_ref[1] != 0.0 {
            first = Some(s.t);
        }
    })
    .unwrap();
    let t = first.expect("the command took effect");
    assert!((t - 3.0).abs() < 0.02, "given at 1 s, it took effect at {t} s (the next sample on)");
}

#[test]
fn faults_are_part_of_the_state_and_clearing_them_restores_the_drive() {
    let sc = common::scenario("fig13");
    let mut whole = Simulation::new(Params::default(), &sc).unwrap();
    whole.inject(Fault::DriveLost { joint: 2 }).unwrap();
    whole.run_until(3.0, |_| {}).unwrap();
    let snapshot = whole.snapshot();
    assert_eq!(snapshot.state.faults.active, [Fault::DriveLost { joint: 2 }]);
    let text = serde_json::to_string(&snapshot).unwrap();
    let mut restored = Simulation::from_snapshot(serde_json::from_str(&text).unwrap()).unwrap();
    for sim in [&mut whole, &mut restored] {
        sim.run_until(5.0, |s| assert_eq!(s.tau[2], 0.0)).unwrap();
    }
    assert_eq!(whole.state().bits(), restored.state().bits());
    whole.schedule(Event { at: 5.0, action: Action::ClearFaults }).unwrap();
    let mut driven = false;
    whole.run_until(8.0, |s| driven |= s.tau[2] != 0.0).unwrap();
    assert!(driven && whole.faults().active.is_empty(), "joint 3 is driven again");
    // Bad faults are refused with the field and its range.
    let e = whole.inject(Fault::TorqueLimit { joint: 0, fraction: 2.0 }).unwrap_err().to_string();
    assert!(e.contains("fraction") && e.contains("[0, 1]"), "{e}");
    assert!(whole.inject(Fault::DriveLost { joint: 3 }).is_err());
}

#[test]
fn a_command_given_later_never_takes_effect_before_one_still_on_its_way() {
    let mut sc = holding(6.0);
    sc.controller = ControllerKind::Modified;
    let mut sim = Simulation::new(Params::default(), &sc).unwrap();
    sim.inject(Fault::Latency { seconds: 2.0 }).unwrap();
    sim.run_until(1.0, |_| {}).unwrap();
    let go =
        OperatorCommand { mode: CommandMode::Cartesian, rates: [0.0, 0.01, 0.0], profile: Profile::Step };
    sim.set_operator_command(go).unwrap();
    sim.schedule(Event { at: 1.5, action: Action::ClearFaults }).unwrap();
    sim.run_until(2.0, |_| {}).unwrap();
    let stop = OperatorCommand { rates: [0.0; 3], ..go };
    sim.set_operator_command(stop).unwrap();
    sim.run_until(5.0, |_| {}).unwrap();
    assert_eq!(sim.state().shaper.command, stop, "the stop, given last, is in force last");
}

#[test]
fn a_locked_joint_holds_its_angle_against_torques_the_modelled_brake_would_not() {
    // Fig. 13's arm unloaded, joint 2 commanded alone.
    let mut sc = common::scenario("fig13");
    sc.payload = false;
    sc.command.axis = rms_core::Axis::Joint2;
    sc.command.level = 0.02;
    sc.duration = 40.0;
    let nominal = run(&sc, &[]);
    let faulted = run(&sc, &[(2.0, Fault::JointLocked { joint: 1 })]);
    let at_lock = after(&faulted, 2.0).next().unwrap();
    let servo = Params::default().servo;
    for s in after(&faulted, 2.0) {
        assert_eq!(s.qmd[1], 0.0, "joint 2's motor stops at once and stays stopped, t = {}", s.t);
        assert_eq!(s.qm[1], at_lock.qm[1], "its motor is held where it stopped, t = {}", s.t);
    }
    // The link stays on the gear's spring: its momentum swings it by the spring's
    // compliance and backlash only (under half a second's travel at the rate it had), and
    // it comes to rest.
    let drift = after(&faulted, 2.0).map(|s| (s.ql[1] - at_lock.ql[1]).abs()).fold(0.0, f64::max);
    let moved = after(&nominal, 2.0).map(|s| (s.ql[1] - at_lock.ql[1]).abs()).fold(0.0, f64::max);
    assert!(drift < 0.5 * at_lock.qld[1].abs(), "joint 2 holds within {drift} rad");
    assert!(moved > 10.0 * drift, "without the lock it moved {moved} rad, with it {drift} rad");
    let late = after(&faulted, 35.0).map(|s| s.qld[1].abs()).fold(0.0, f64::max);
    assert!(late < 1e-4, "the link comes to rest: {late} rad/s");
    // The controller drives the locked joint harder than the modelled brake, T_mf + T_BR,
    // could hold: the lock is a brake strong enough, not the modelled one.
    let peak = after(&faulted, 2.0).map(|s| s.tau[1].abs()).fold(0.0, f64::max);
    assert!(peak > servo.t_mf + servo.t_br, "peak torque on the lock {peak} N m");
}

/// The row of the kinds table for each kind of fault: a new kind of fault does not compile
/// here until it has its row.
fn kind_row(f: &rms_core::Fault) -> usize {
    use rms_core::Fault::*;
    match f {
        DriveLost { .. } => 0,
        TorqueLimit { .. } => 1,
        TachFailed { .. } => 2,
        EncoderBias { .. } => 3,
        Backlash { .. } => 4,
        PayloadMass { .. } => 5,
        AxisStuck { .. } => 6,
        AxisNoise { .. } => 7,
        Latency { .. } => 8,
        LimitedView { .. } => 9,
        JointLocked { .. } => 10,
    }
}

#[test]
fn the_kinds_table_makes_every_kind_of_fault_once() {
    for (row, kind) in rms_core::fault::KINDS.iter().enumerate() {
        let fault = (kind.make)(1, 0.5);
        assert_eq!(kind_row(&fault), row, "{}", kind.label);
        assert!(fault.validate().is_ok(), "{}: {fault:?}", kind.label);
        // A kind with a joint or an axis makes its fault on the one given.
        assert_eq!(fault.slot().1, usize::from(!kind.index.is_empty()), "{}", kind.label);
    }
}
