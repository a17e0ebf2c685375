//! The sampled closed loop linearized (issue 25 part 1): the model against central
//! differences of the nonlinear one-sample map, and against the difference of two
//! nonlinear runs with and without a small step in the commanded rate; the rules for the
//! nonsmooth parts reported with the model.

#![cfg(not(target_arch = "wasm32"))]

mod common;

use nalgebra::{DMatrix, DVector};
use rms_core::linear::{LinearModel, Rules, SpringBranch};
use rms_core::{CommandMode, OperatorCommand, Params, Profile, Scenario, Simulation};

/// Fig. 13 (loaded, Gain 2, no torque limit) commanding θ̇ = 0.002 rad/s, below the rate
/// limiter's scale (at the scenario's 0.003 rad/s the joint rate limit scales it, and the
/// nonlinear map's sensitivity to the command is clamped there).
fn fig13_slow() -> Scenario {
    let mut sc = common::scenario("fig13");
    sc.command.level = 0.002;
    sc
}

/// `sc`'s run at `t` under the fixed scheme, whose sampled map the model's is to the bit.
fn at(sc: &Scenario, t: f64) -> Simulation {
    at_under(sc, t, rms_core::Scheme::Fixed)
}

/// `sc`'s run at `t` under `scheme`.
fn at_under(sc: &Scenario, t: f64, scheme: rms_core::Scheme) -> Simulation {
    let mut params = Params::default();
    params.numerics.scheme = scheme;
    let mut sim = Simulation::new(params, sc).unwrap();
    sim.run_until(t, |_| {}).unwrap();
    sim
}

/// One nonlinear sample from `sim` with its state replaced by `x`: the state after it.
fn one_sample(sim: &Simulation, x: &DVector<f64>) -> DVector<f64> {
    let mut s = sim.clone();
    s.set_linear_state(x).unwrap();
    s.step_sample().unwrap();
    s.linear_state().1
}

/// The operator's command set to `rates` now, in Cartesian mode.
fn command(sim: &mut Simulation, rates: [f64; 3]) {
    sim.set_operator_command(OperatorCommand { mode: CommandMode::Cartesian, rates, profile: Profile::Step })
        .unwrap();
}

/// Central differences of the nonlinear one-sample map: `(∂x⁺/∂x, ∂x⁺/∂r)`.
fn differenced(sim: &Simulation) -> (DMatrix<f64>, DMatrix<f64>) {
    let (names, x0) = sim.linear_state();
    let n = x0.len();
    let mut a = DMatrix::zeros(n, n);
    for i in 0..n {
        let h = if names[i].starts_with("ql") || names[i].starts_with("q_des") { 1e-7 } else { 1e-4 };
        let (mut up, mut down) = (x0.clone(), x0.clone());
        up[i] += h;
        down[i] -= h;
        a.set_column(i, &((one_sample(sim, &up) - one_sample(sim, &down)) / (2.0 * h)));
    }
    let r0 = sim.linearize(Rules::default()).unwrap().operating_point.command;
    let mut b = DMatrix::zeros(n, 3);
    for k in 0..3 {
        let h = 1e-6;
        let stepped = |d: f64| {
            let mut s = sim.clone();
            let mut r = r0;
            r[k] += d;
            command(&mut s, r);
            s.step_sample().unwrap();
            s.linear_state().1
        };
        b.set_column(k, &((stepped(h) - stepped(-h)) / (2.0 * h)));
    }
    (a, b)
}

/// The largest relative column error `|model − differenced| / |model|` over the columns.
fn worst_column(model: &DMatrix<f64>, fd: &DMatrix<f64>) -> (usize, f64) {
    (0..model.ncols())
        .map(|i| (i, (fd.column(i) - model.column(i)).norm() / model.column(i).norm().max(1e-12)))
        .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a })
}

/// In steady motion on the engaged springs (every `|δ| > Δ`, stiffness `K_G` along the
/// whole sample), no motor held, no torque at its limit and the rate limiter at scale 1, the
/// model is the derivative of the nonlinear one-sample map: every column of `A` and `B`
/// within 1e-3 of the central differences (relative; the differences' own error is about
/// 3e-4 on the desired angles' columns). Under the exponential scheme the model is the exact
/// sampled map's (64 Runge–Kutta sub-steps), which the scheme's map is within 2e-3 of
/// (measured 1.25e-3, the wrist motor's rate; the fixed scheme's 4 sub-steps were 6.5e-3 off
/// it).
#[test]
fn in_steady_motion_the_model_is_the_derivative_of_the_one_sample_map() {
    let sc = fig13_slow();
    for (t, scheme, bar) in [
        (0.5, rms_core::Scheme::Fixed, 1e-3),
        (1.0, rms_core::Scheme::Fixed, 1e-3),
        (0.5, rms_core::Scheme::Exponential, 2e-3),
        (1.0, rms_core::Scheme::Exponential, 2e-3),
    ] {
        let sim = at_under(&sc, t, scheme);
        let model = sim.linearize(Rules::default()).unwrap();
        let op = &model.operating_point;
        let k_g = Params::default().servo.k_g;
        assert!(op.stiffness.iter().all(|k| *k == k_g), "engaged at {t}: {op:?}");
        assert!(!op.motor_stuck.iter().any(|s| *s) && !op.torque_saturated.iter().any(|s| *s), "{op:?}");
        assert_eq!(op.rate_scale, 1.0);
        let (a, b) = differenced(&sim);
        let (names, _) = sim.linear_state();
        let (i, e) = worst_column(&model.a, &a);
        assert!(e < bar, "t = {t}, {scheme:?}: column {} of A off by {e:.2e}", names[i]);
        let (k, e) = worst_column(&model.b, &b);
        assert!(e < bar, "t = {t}, {scheme:?}: column {k} of B off by {e:.2e}");
        assert_eq!(model.states, names);
    }
}

/// Inside the backlash band the spring's tangent stiffness `2 T_Δ |δ| / Δ²` changes along
/// the sample as the motor turns (about 2 % at Fig. 13's 5 s: δ moves by 0.017 rad of
/// 0.57): the model, linearized at the sample's start, is within 3 % of the map's
/// derivative, and its least stable pole is the map's within 1 %. That pole is real and
/// outside the unit circle: inside its 0.1 rad/s band the modified controller's motor
/// friction compensation `T_mf sat(θ̇m/band)` feeds back more than back-EMF and the
/// tachometer damp, and only the Coulomb friction's jump, which no linearization holds,
/// bounds the motion.
#[test]
fn inside_the_band_the_model_is_the_map_at_the_samples_start() {
    let sim = at(&common::scenario("fig13"), 5.0);
    let model = sim.linearize(Rules::default()).unwrap();
    let (a, _) = differenced(&sim);
    let (i, e) = worst_column(&model.a, &a);
    assert!(e < 3e-2, "column {i} off by {e:.2e}");
    let largest = |m: &DMatrix<f64>| m.complex_eigenvalues().iter().map(|z| z.norm()).fold(0.0, f64::max);
    let (ours, map) = (largest(&model.a), largest(&a));
    assert!((ours - map).abs() < 1e-2 * map, "{ours} against {map}");
    let pole = model.poles().into_iter().max_by(|a, b| a.magnitude.total_cmp(&b.magnitude)).unwrap();
    assert!(pole.im == 0.0 && pole.magnitude > 1.5, "{pole:?}");
}

/// The linear response to a small step in the commanded θ̇ (2e-8 rad/s, 1e-5 of the
/// command) over 16 samples (0.14 s) is the difference of two nonlinear runs with and
/// without it, within 5 % of its peak in every output. The model is frozen at its
/// operating point while the run goes on moving: here its motor rates' response departs
/// from the runs' after about 0.15 s (the error grows with the time, not with the step: it
/// is the same share at 2e-6 rad/s).
#[test]
fn a_small_command_step_answers_as_the_model_says() {
    let sim = at(&fig13_slow(), 1.0);
    let model = sim.linearize(Rules::default()).unwrap();
    let r0 = model.operating_point.command;
    let dr = 2e-8;
    let samples = 16;
    let outputs = |s: &mut Simulation| {
        let mut out = Vec::new();
        for _ in 0..samples {
            let t = *s.step_sample().unwrap();
            out.push(DVector::from_iterator(9, t.pose_rate.iter().chain(&t.qld).chain(&t.qmd).copied()));
        }
        out
    };
    let (mut base, mut stepped) = (sim.clone(), sim.clone());
    command(&mut base, r0);
    command(&mut stepped, [r0[0] + dr, r0[1], r0[2]]);
    let (y0, y1) = (outputs(&mut base), outputs(&mut stepped));
    let linear = response(&model, dr, samples);
    // Each output's error against its group's largest response: the end effector's in
    // rad/s (x and y at the arm's reach, m/s), the link rates', the motor rates'. The
    // uncommanded ẋ and ẏ are differences of large joint responses, so a share of the
    // joints' error is a larger share of theirs.
    let peak = |o: usize| linear.iter().map(|y| y[o].abs()).fold(0.0, f64::max);
    let reach: f64 = Params::default().arm.lengths.iter().sum();
    for o in 0..9 {
        let group = match o {
            0..=2 => peak(0) * if o == 0 { 1.0 } else { reach },
            3..=5 => (3..6).map(peak).fold(0.0, f64::max),
            _ => (6..9).map(peak).fold(0.0, f64::max),
        };
        let worst = (0..samples).map(|k| ((y1[k][o] - y0[k][o]) - linear[k][o]).abs()).fold(0.0, f64::max);
        assert!(peak(o) > 0.0, "{}: no response", model.outputs[o]);
        assert!(worst <= 0.05 * group, "{}: off by {worst:.3e} of a {group:.3e} response", model.outputs[o]);
    }
}

/// The outputs of the model's deviation from rest for a step `dr` in the first input,
/// read at each sample's start after the step is applied (as telemetry reads them).
fn response(model: &LinearModel, dr: f64, samples: usize) -> Vec<DVector<f64>> {
    let mut x = DVector::zeros(model.a.nrows());
    let u = DVector::from_vec(vec![dr, 0.0, 0.0]);
    (0..samples)
        .map(|_| {
            let y = &model.c * &x;
            x = &model.a * &x + &model.b * &u;
            y
        })
        .collect()
}

/// The rules, as the model reports them: at rest (every start) the spring's tangent is
/// zero and the held motors and links are on their slip branch; the engaged branch gives
/// `K_G`; observed link states and the governor are refused by name; a state vector of the
/// wrong length is refused.
#[test]
fn the_rules_for_the_nonsmooth_parts_are_reported() {
    let sim = Simulation::new(Params::default(), &common::scenario("fig13")).unwrap();
    let tangent = sim.linearize(Rules::default()).unwrap();
    let op = &tangent.operating_point;
    assert_eq!(op.stiffness, [0.0; 3]);
    assert_eq!(op.spring, SpringBranch::Tangent);
    assert_eq!(op.motor_stuck, [true; 3]);
    let engaged = sim.linearize(Rules { spring: SpringBranch::Engaged }).unwrap();
    assert_eq!(engaged.operating_point.stiffness, [Params::default().servo.k_g; 3]);
    assert_ne!(tangent.a, engaged.a);
    assert_eq!(tangent.states.len(), tangent.a.nrows());
    assert_eq!(tangent.b.shape(), (tangent.states.len(), 3));
    assert_eq!(tangent.c.shape(), (9, tangent.states.len()));
    let mut observed = common::scenario("fig13");
    observed.link_states = rms_core::LinkStates::Observed;
    let e = Simulation::new(Params::default(), &observed).unwrap().linearize(Rules::default()).unwrap_err();
    assert!(e.to_string().contains("observed link states"), "{e}");
    let mut governed = common::scenario("fig23");
    governed.governor = rms_core::Governor::On;
    let e = Simulation::new(Params::default(), &governed).unwrap().linearize(Rules::default()).unwrap_err();
    assert!(e.to_string().contains("governor"), "{e}");
    let mut s = sim.clone();
    assert!(s.set_linear_state(&DVector::zeros(3)).is_err());
}

/// A joint's gain margin is where the loop, its gain scaled, loses stability: the RMS
/// controller at rest on the loaded arm (engaged springs), joint by joint, stable at 0.97
/// of the margin's gain and not at 1.03 of it (where the margin is finite).
#[test]
fn the_gain_margin_is_where_the_scaled_loop_loses_stability() {
    let sim = Simulation::new(Params::default(), &common::scenario("fig11")).unwrap();
    let model = sim.linearize(Rules { spring: SpringBranch::Engaged }).unwrap();
    assert!(model.stable());
    let mut checked = 0;
    for j in 0..3 {
        let m = model.margins(j);
        let Some(gm) = m.gain_margin_db else { continue };
        let scaled = |g: f64| {
            let mut s = model.clone();
            let gamma = model.voltage_input.column(j);
            let k = model.voltage_gain.row(j);
            s.a = &model.a + gamma * k * (g - 1.0);
            s.stable()
        };
        let g = 10f64.powf(gm / 20.0);
        assert!(scaled(0.97 * g), "joint {}: unstable below its margin {gm:.2} dB", j + 1);
        assert!(!scaled(1.03 * g), "joint {}: stable above its margin {gm:.2} dB", j + 1);
        checked += 1;
    }
    assert!(checked > 0);
}
