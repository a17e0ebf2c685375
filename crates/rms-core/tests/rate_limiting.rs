//! The rate limiting algorithm of section 2.2.2: Cartesian and joint limits, the same path
//! at a lower rate, and limits that follow the payload.

// Native only: proptest and approx are native dev-dependencies.
#![cfg(not(target_arch = "wasm32"))]

mod common;
use approx::assert_relative_eq;
use common::{CONFIG_53, scenario};
use nalgebra::Vector3;
use rms_core::kinematics::jacobian;
use rms_core::rate_limit::{cartesian_scale, resolve};
use rms_core::{CommandMode, ControlSettings, OperatorCommand, Params, Profile, Simulation};

fn setup() -> (Params, Vector3<f64>, [f64; 3]) {
    let p = Params::default();
    let l = p.arm.lengths;
    (p, Vector3::from(CONFIG_53), l)
}

#[test]
fn cartesian_limits_scale_the_whole_command() {
    let (p, q, l) = setup();
    // Joint limits out of the way, to see the Cartesian step alone.
    let lim = rms_core::params::RateLimitSet { joint: 10.0, ..p.rate_limits.unloaded };
    // ẋ at twice its limit, and a small θ̇: r = 2, both scaled, direction kept.
    let v = Vector3::new(0.001, 2.0 * lim.x_dot, 0.0);
    let r = resolve(CommandMode::Cartesian, &v, &q, &l, &lim, &p.numerics);
    assert_relative_eq!(r.cartesian_scale, 2.0, max_relative = 1e-12);
    assert_relative_eq!(r.joint_scale, 1.0);
    assert_relative_eq!(r.cartesian_rates, v / 2.0, epsilon = 1e-12);
    // With Table 4's joint limit the joint step scales further, along the same path.
    let lim = p.rate_limits.unloaded;
    let r = resolve(CommandMode::Cartesian, &v, &q, &l, &lim, &p.numerics);
    assert!(r.joint_scale > 1.0);
    assert_relative_eq!(r.cartesian_rates, v / (2.0 * r.joint_scale), epsilon = 1e-12);
}

#[test]
fn translational_speed_limit_applies_to_the_resultant() {
    let p = Params::default();
    let lim = p.rate_limits.unloaded;
    // Each component below its own limit, the resultant 1.2 V_max above it.
    let c = 1.2 * lim.v / 2f64.sqrt();
    assert!(c < lim.x_dot);
    assert_relative_eq!(cartesian_scale(&Vector3::new(0.0, c, c), &lim), 1.2, max_relative = 1e-12);
    assert_relative_eq!(cartesian_scale(&Vector3::new(3.0 * lim.theta_dot, 0.0, 0.0), &lim), 3.0);
    assert_eq!(cartesian_scale(&Vector3::new(0.5 * lim.theta_dot, 0.0, 0.0), &lim), 1.0);
}

#[test]
fn joint_limit_scales_the_resolved_rates() {
    let (p, q, l) = setup();
    let lim = p.rate_limits.loaded;
    // The loaded θ̇ step of the report: within θ̇max but the joint rates exceed θ̇ℓmax.
    let v = Vector3::new(lim.theta_dot, 0.0, 0.0);
    let r = resolve(CommandMode::Cartesian, &v, &q, &l, &lim, &p.numerics);
    assert_eq!(r.cartesian_scale, 1.0);
    assert!(r.joint_scale > 1.0, "the report: 'the actual commanded rate is slower'");
    let fastest = r.joint_rates.iter().fold(0.0f64, |m, w| m.max(w.abs()));
    assert_relative_eq!(fastest, lim.joint, max_relative = 1e-12);
    // Same path: the Cartesian rates stay parallel to the command.
    assert_relative_eq!(r.cartesian_rates, v / r.joint_scale, epsilon = 1e-12);
}

#[test]
fn joint_commands_are_limited_through_their_cartesian_image() {
    let (p, q, l) = setup();
    let lim = p.rate_limits.loaded;
    let cmd = Vector3::new(0.0, 0.0, 0.01);
    let r = resolve(CommandMode::Joint, &cmd, &q, &l, &lim, &p.numerics);
    let v = jacobian(&q, &l) * cmd;
    let expected_r = cartesian_scale(&v, &lim);
    assert_relative_eq!(r.cartesian_scale, expected_r, max_relative = 1e-12);
    let s = (cmd[2] / expected_r / lim.joint).max(1.0);
    assert_relative_eq!(r.joint_rates, cmd / expected_r / s, epsilon = 1e-15);
}

#[test]
fn limits_follow_the_payload() {
    let mut sc = scenario("fig32");
    sc.command.hold = None;
    let mut sim = Simulation::new(Params::default(), &sc).unwrap();
    sim.run_for(1.0, |_| {}).unwrap();
    let unloaded = sim.telemetry().pose_rate_ref[1];
    let limits = Params::default().rate_limits;
    // Unloaded, the joint limit binds before ẋmax does at (53).
    assert!(unloaded <= limits.unloaded.x_dot && unloaded > 2.0 * limits.loaded.x_dot, "{unloaded}");
    let settings = ControlSettings { payload: true, ..*sim.settings() };
    sim.set_settings(settings).unwrap();
    sim.run_for(0.1, |_| {}).unwrap();
    let loaded = sim.telemetry().pose_rate_ref[1];
    assert!(loaded <= limits.loaded.x_dot * (1.0 + 1e-9), "{loaded}");
    assert!(loaded < unloaded / 2.0);
    sim.set_operator_command(OperatorCommand {
        mode: CommandMode::Cartesian,
        rates: [0.0; 3],
        profile: Profile::Step,
    })
    .unwrap();
    sim.run_for(0.1, |_| {}).unwrap();
    assert_eq!(sim.telemetry().pose_rate_ref, [0.0; 3]);
}

/// fig13's own command is a θ̇ step from 0 to 10 s. An operator who takes over before its
/// end keeps the command given: the scenario's end of step, due later, is dropped. Under a
/// command latency the scenario's command runs until the operator's arrives.
#[test]
fn the_operator_takes_over_from_the_scenarios_command() {
    use rms_core::{Action, fault::Fault};
    let push =
        OperatorCommand { mode: CommandMode::Cartesian, rates: [0.0, 0.01, 0.0], profile: Profile::Step };
    let operator_times = |sim: &Simulation| -> Vec<(f64, [f64; 3])> {
        let applied = sim.applied_events().iter();
        let commands = applied.filter_map(|e| match e.action {
            Action::Operator { command } => Some((e.at, command.rates)),
            _ => None,
        });
        commands.collect()
    };
    // Within a sample period (8.75 ms) of `t`, and a little: events take effect at a sample.
    let near = |at: f64, t: f64| (at - t).abs() < 0.01;

    let mut sim = Simulation::new(Params::default(), &scenario("fig13")).unwrap();
    sim.run_for(5.0, |_| {}).unwrap();
    sim.set_operator_command(push).unwrap();
    sim.run_for(10.0, |_| {}).unwrap();
    assert_eq!(sim.state().shaper.command, push, "the operator's command holds past 10 s");
    assert!(sim.telemetry().pose_rate_ref[1] > 0.009, "ẋ reference {}", sim.telemetry().pose_rate_ref[1]);
    assert!(sim.state().pending.is_empty());
    // The scenario's step, logged as the command it was, then the operator's.
    let times = operator_times(&sim);
    assert_eq!(times.len(), 2, "{times:?}");
    assert_eq!((times[0], times[1].1), ((0.0, [0.003, 0.0, 0.0]), push.rates));
    assert!(near(times[1].0, 5.0), "{times:?}");

    // Given at 9 s under a 2 s latency, it arrives at 11 s: the step's end at 10 s comes first.
    let mut sim = Simulation::new(Params::default(), &scenario("fig13")).unwrap();
    sim.inject(Fault::Latency { seconds: 2.0 }).unwrap();
    sim.run_for(9.0, |_| {}).unwrap();
    sim.set_operator_command(push).unwrap();
    sim.run_for(6.0, |_| {}).unwrap();
    assert_eq!(sim.state().shaper.command, push);
    let times = operator_times(&sim);
    assert_eq!(times.len(), 3, "{times:?}");
    assert_eq!(times[1].1, [0.0; 3]);
    assert!(near(times[1].0, 10.0) && near(times[2].0, 11.0), "{times:?}");
}
