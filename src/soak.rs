//! `rmsim soak`: hours of simulated flying with random hand-controller input under each of
//! the report's controllers, at full speed, watching for divergence and for memory growth.
//!
//! The operator holds a random command for 1–30 s at a time: nothing (a third of the
//! time), or rates up to the rate limits on one, two or three Cartesian axes, stepped or
//! ramped. Far from the starting pose the command turns back towards it, so the arm stays
//! in its workspace for hours, as an operator's would.

use rms_core::kinematics::forward;
use rms_core::{
    CommandMode, ControllerKind, Fidelity, GainSet, OperatorCommand, Params, Profile, Scenario, Simulation,
};
use std::time::Instant;

/// The controllers flown: the RMS controller and the modified one with each gain set.
const SETUPS: [(&str, ControllerKind, GainSet); 4] = [
    ("RMS", ControllerKind::Rms, GainSet::Gain2),
    ("modified, Gain 1", ControllerKind::Modified, GainSet::Gain1),
    ("modified, Gain 2", ControllerKind::Modified, GainSet::Gain2),
    ("modified, Gain 3", ControllerKind::Modified, GainSet::Gain3),
];

/// Distances from the starting pose beyond which the command turns back (rad, m, m): the
/// end effector stays within about a metre of Fig. 11's pose, where `|sin θ2|` stays
/// above 0.8, away from the stretched and folded arm. (With 2 m the soak reached a fully
/// stretched arm, `x` 16.4 m of a 16.46 m reach, where the modified controller with
/// Gain 2 oscillated over metres, and diverged in the Simplified model.)
const HOME_RADIUS: [f64; 3] = [0.2, 1.0, 1.0];

/// Resident memory of this process in KiB (Linux), if it can be read.
fn resident_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn kib(v: Option<u64>) -> String {
    v.map_or("?".into(), |k| format!("{:.1} MiB", k as f64 / 1024.0))
}

/// The next random command: from `pose` (rad, m, m) relative to `home`.
fn random_command(
    rng: &mut fastrand::Rng,
    pose: [f64; 3],
    home: [f64; 3],
    limits: [f64; 3],
) -> OperatorCommand {
    let mut rates = [0.0; 3];
    if rng.f64() > 1.0 / 3.0 {
        let axes = rng.usize(1..=3);
        for _ in 0..axes {
            let i = rng.usize(0..3);
            let off = pose[i] - home[i];
            let magnitude = limits[i] * rng.f64();
            rates[i] = if off.abs() > HOME_RADIUS[i] {
                -off.signum() * magnitude
            } else if rng.bool() {
                magnitude
            } else {
                -magnitude
            };
        }
    }
    let profile = if rng.bool() { Profile::Step } else { Profile::Ramp { time: 0.5 + 4.0 * rng.f64() } };
    OperatorCommand { mode: CommandMode::Cartesian, rates, profile }
}

/// One soak run; prints its line and returns whether it ran to the end.
fn soak_one(
    params: &Params,
    hours: f64,
    seed: u64,
    fidelity: Fidelity,
    setup: &(&str, ControllerKind, GainSet),
) -> Result<bool, String> {
    let mut sc =
        Scenario::from_json(include_str!("../assets/scenarios/fig11.json")).map_err(|e| e.to_string())?;
    sc.name = "soak".into();
    sc.command.level = 0.0;
    sc.command.hold = None;
    sc.fidelity = fidelity;
    sc.controller = setup.1;
    sc.gains = rms_core::scenario::GainChoice::Named(setup.2);
    sc.duration = hours * 3600.0;
    let params = params.clone();
    let limits = params.rate_limits_for(true);
    let limits = [limits.theta_dot, limits.x_dot, limits.y_dot];
    let lengths = params.arm.lengths;
    let mut sim = Simulation::new(params, &sc).map_err(|e| e.to_string())?;
    let home = forward(&sim.state().plant.ql, &lengths);
    let home = [home[0], home[1], home[2]];
    let mut rng = fastrand::Rng::with_seed(seed);
    let began = Instant::now();
    let memory_start = resident_kib();
    let mut memory_hour = None;
    let mut next_change = 0.0;
    let mut peak_motor_rate: f64 = 0.0;
    // Largest distance from the starting pose in home radii, and the least |sin θ2|.
    let mut farthest: f64 = 0.0;
    let mut least_singularity: f64 = 1.0;
    // Largest distance of the end effector from its commanded position in m (the larger of
    // |Δx| and |Δy|), and when.
    let mut worst_tracking = (0.0, 0.0);
    let mut result = Ok(());
    while sim.time() < sc.duration {
        if sim.time() >= next_change {
            let p = sim.telemetry().pose;
            let command = random_command(&mut rng, p, home, limits);
            sim.set_operator_command(command).map_err(|e| e.to_string())?;
            next_change = sim.time() + 1.0 + 29.0 * rng.f64();
        }
        match sim.step_sample() {
            Ok(s) => peak_motor_rate = s.qmd.iter().fold(peak_motor_rate, |m, v| m.max(v.abs())),
            Err(reason) => {
                let s = sim.telemetry();
                out!(
                    "    at the stop: link angles {:.4?} rad, |sin θ2| {:.4}, pose {:.4?} (home {:.4?}), command {:?}",
                    s.ql,
                    s.singularity,
                    s.pose,
                    home,
                    sim.state().shaper.command
                );
                result = Err(reason);
                break;
            }
        }
        let s = sim.telemetry();
        let off = (0..3).map(|i| (s.pose[i] - home[i]).abs() / HOME_RADIUS[i]).fold(0.0, f64::max);
        farthest = farthest.max(off);
        let tracking = (1..3).map(|i| (s.pose[i] - s.pose_ref[i]).abs()).fold(0.0, f64::max);
        if tracking > worst_tracking.0 {
            worst_tracking = (tracking, s.t);
        }
        least_singularity = least_singularity.min(s.singularity);
        if memory_hour.is_none() && sim.time() >= 3600.0_f64.min(0.1 * sc.duration) {
            memory_hour = resident_kib();
        }
    }
    let seconds = began.elapsed().as_secs_f64();
    let memory_end = resident_kib();
    let lost = farthest > MAX_EXCURSION;
    let outcome = match &result {
        Ok(()) if lost => format!(
            "ran to the end but LOST THE ARM: it went {farthest:.1} home radii from the start pose, where the commands keep it within about 2"
        ),
        Ok(()) => "ran to the end".to_string(),
        Err(reason) => format!("DIVERGED: {reason}"),
    };
    out!(
        "  {:<10} {:<17} {:>6.2} h simulated in {seconds:>6.1} s ({:>5.0}× real time), {} operator commands, peak motor rate {peak_motor_rate:.1} rad/s, largest tracking error {:.3} m (t = {:.0} s), farthest {farthest:.1} home radii, least |sin θ2| {least_singularity:.2}; resident memory {} at start, {} after the first tenth, {} at the end; {outcome}",
        format!("{fidelity:?}"),
        setup.0,
        sim.time() / 3600.0,
        sim.time() / seconds,
        sim.applied_events().len(),
        worst_tracking.0,
        worst_tracking.1,
        kib(memory_start),
        kib(memory_hour),
        kib(memory_end),
    );
    if let (Some(a), Some(b)) = (memory_hour, memory_end)
        && b > a + MAX_GROWTH_KIB
    {
        return Err(format!("resident memory grew from {} to {} during the run", kib(Some(a)), kib(Some(b))));
    }
    Ok(result.is_ok() && !lost)
}

/// Distance from the start pose, in home radii, beyond which a run has lost the arm even
/// where no runaway limit stops it: the commands turn back at one radius, so an arm that
/// follows them stays within about two (the tracking error of a rate-commanded arm is
/// reported, but it drifts by design and is no criterion).
const MAX_EXCURSION: f64 = 5.0;

/// Growth of resident memory from the first tenth of a run to its end that fails the
/// soak, in KiB (the run itself keeps only its state and the operator-event log).
const MAX_GROWTH_KIB: u64 = 8 * 1024;

/// Soaks every controller in both models for `hours` simulated hours each.
pub fn soak(params: &Params, hours: f64, seed: u64, only: Option<&str>) -> Result<(), String> {
    let longest = Scenario::MAX_DURATION / 3600.0;
    if !(hours.is_finite() && (0.001..=longest).contains(&hours)) {
        return Err(format!(
            "--hours {hours} is out of range: must be in [0.001, {longest:.1}] (a scenario's longest run)"
        ));
    }
    out!(
        "soak: {hours} h simulated per run, random hand-controller input (seed {seed}), loaded arm from Fig. 11's pose"
    );
    let mut diverged = 0;
    for fidelity in [Fidelity::Simplified, Fidelity::Full] {
        for (k, setup) in SETUPS.iter().enumerate() {
            let name = format!("{fidelity:?} {}", setup.0).to_lowercase();
            if only.is_some_and(|o| !name.contains(&o.to_lowercase())) {
                continue;
            }
            if !soak_one(params, hours, seed.wrapping_add(k as u64), fidelity, setup)? {
                diverged += 1;
            }
        }
    }
    match diverged {
        0 => Ok(()),
        n => Err(format!("{n} soak run(s) diverged or lost the arm")),
    }
}
