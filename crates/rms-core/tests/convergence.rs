//! Every report run converges at the default numerics: its link angles stay within 1e-6 rad
//! over the whole run of the same run at 512 plant sub-steps per sample, and its energies
//! within 1e-3 of their largest, in the Simplified model (as the scenarios are written) and
//! in the Full model, under the fixed scheme, the adaptive one at its default tolerance and
//! the exponential one. And the event locator is checked against the scheme without it: at
//! 512 sub-steps the stick logic applied between sub-steps, with the modes taken afresh at
//! each Runge–Kutta stage, converges to the same runs.

mod common;
use common::scenario;
use rms_core::{Fidelity, Params, Scenario, Scheme, Simulation};
use std::sync::Mutex;

/// The bar for link angles, rad.
const TOLERANCE: f64 = 1e-6;

/// The bar for the energies (the work supplied through each motor and the passivity margin),
/// as a fraction of the largest of them over the run (at least 1 J): the fixed scheme's
/// four sub-steps integrate the power `τ θ̇m`, whose every sample starts with the motor's
/// transient, to at most 6.0e-4 (Fig. 13 Simplified, 0.042 J of 70 J); the exponential
/// scheme, by the motor's energy balance, to at most 5.1e-4 (Fig. 22 Simplified; Fig. 13 at
/// 1.6e-4, 3.0e-2 with Runge–Kutta's quadrature of `τ θ̇m` in its steps).
const ENERGY_TOLERANCE: f64 = 1e-3;

fn link_angles(params: Params, scenario: &Scenario) -> Vec<[f64; 3]> {
    run(params, scenario).0
}

/// A run's link angles and its energies (the work supplied through each motor and the
/// passivity margin, J) at every sample.
fn run(params: Params, scenario: &Scenario) -> (Vec<[f64; 3]>, Vec<[f64; 4]>) {
    run_from(Simulation::new(params, scenario).unwrap(), scenario)
}

/// [`run`] of `sim`, made from `scenario` (with what was scheduled on it).
fn run_from(mut sim: Simulation, scenario: &Scenario) -> (Vec<[f64; 3]>, Vec<[f64; 4]>) {
    let (mut angles, mut energies) = (Vec::new(), Vec::new());
    sim.run_until(scenario.duration, |s| {
        angles.push(s.ql);
        let [a, b, c] = s.supplied_energy;
        energies.push([a, b, c, s.passivity_margin]);
    })
    .unwrap();
    (angles, energies)
}

fn fine(substeps: u32, locate_events: bool) -> Params {
    let mut p = common::fixed();
    p.numerics.substeps = substeps;
    p.numerics.substeps_full = substeps;
    p.numerics.locate_events = locate_events;
    p
}

/// The largest difference of two runs' numbers over all samples (link angles in rad,
/// energies in J).
fn difference<const N: usize>(a: &[[f64; N]], b: &[[f64; N]]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).abs())).fold(0.0, f64::max)
}

/// Every scenario of `assets/scenarios/`, by name.
fn all_scenarios() -> Vec<String> {
    let dir = format!("{}/../../assets/scenarios", env!("CARGO_MANIFEST_DIR"));
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().to_str()?.strip_suffix(".json").map(str::to_owned))
        .collect();
    names.sort();
    assert_eq!(names.len(), 30, "the report's 30 runs");
    names
}

/// Runs `check` on each of `jobs` on two threads (the machine's cores); returns the
/// failures' messages.
fn on_two_threads<T: Sync>(jobs: &[T], check: impl Fn(&T) -> Option<String> + Sync) -> Vec<String> {
    let next = Mutex::new(0usize);
    let failures = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| {
                loop {
                    let i = {
                        let mut n = next.lock().unwrap();
                        *n += 1;
                        *n - 1
                    };
                    let Some(job) = jobs.get(i) else { break };
                    if let Some(f) = check(job) {
                        failures.lock().unwrap().push(f);
                    }
                }
            });
        }
    });
    failures.into_inner().unwrap()
}

/// The default parameters under the adaptive scheme, at its default tolerance.
fn adaptive() -> Params {
    let mut p = Params::default();
    p.numerics.scheme = Scheme::Adaptive;
    p
}

/// Runs each of `names` in `fidelity` under each of `schemes` (named) and at `reference`;
/// asserts that the link angles of each run stay within [`TOLERANCE`] of the reference's,
/// and its energies within [`ENERGY_TOLERANCE`].
fn within_tolerance(
    names: &[String],
    fidelity: Fidelity,
    schemes: &[(&str, Params)],
    reference: &Params,
    what: &str,
) {
    let failures = on_two_threads(names, |name| {
        let mut sc = scenario(name);
        sc.fidelity = fidelity;
        let (fine, fine_energies) = run(reference.clone(), &sc);
        let scale = fine_energies.iter().flatten().fold(1.0, |m: f64, e| m.max(e.abs()));
        let mut failed = Vec::new();
        for (scheme, params) in schemes {
            let (angles, energies) = run(params.clone(), &sc);
            let error = difference(&angles, &fine);
            let energy = difference(&energies, &fine_energies) / scale;
            println!(
                "{name} {fidelity:?} {scheme}: {error:.2e} rad, energies {energy:.2e} of {scale:.1} J from {what}"
            );
            if error >= TOLERANCE {
                failed.push(format!("{name} {scheme}: {error:.2e} rad"));
            }
            if energy >= ENERGY_TOLERANCE {
                failed.push(format!("{name} {scheme}: energies {energy:.2e} of {scale:.1} J off"));
            }
        }
        (!failed.is_empty()).then(|| failed.join(", "))
    });
    assert!(failures.is_empty(), "{fidelity:?} runs off {what}: {failures:?}");
}

/// The default parameters under the exponential scheme.
fn exponential() -> Params {
    let mut p = Params::default();
    p.numerics.scheme = Scheme::Exponential;
    p
}

/// The three schemes at their defaults against the fixed scheme at 512 sub-steps (one
/// reference run for the three).
fn converges(fidelity: Fidelity) {
    let schemes = [("fixed", common::fixed()), ("adaptive", adaptive()), ("exponential", exponential())];
    within_tolerance(&all_scenarios(), fidelity, &schemes, &fine(512, true), "512 sub-steps");
}

/// The Simplified model (every scenario as written) at its default sub-steps.
#[test]
fn every_simplified_run_is_within_1e_6_rad_of_512_substeps() {
    converges(Fidelity::Simplified);
}

/// The Full model (every scenario with `fidelity` forced to `full`) at its default sub-steps.
#[test]
fn every_full_run_is_within_1e_6_rad_of_512_substeps() {
    converges(Fidelity::Full);
}

/// The unloaded ramps (Figs. 36–41, as written), whose light links stick and slip the
/// most: the default run against the run without event location at 512 sub-steps
/// (measured 4e-8 … 9.3e-7 rad; the unlocated scheme converges at first order, so in the
/// Full model, with its gear modes, it needs more than 512 sub-steps for this bar).
#[test]
fn the_located_runs_agree_with_the_unlocated_scheme_at_512_substeps() {
    let ramps: Vec<String> = (36..=41).map(|n| format!("fig{n}")).collect();
    within_tolerance(
        &ramps,
        Fidelity::Simplified,
        &[("fixed", common::fixed())],
        &fine(512, false),
        "the unlocated scheme at 512 sub-steps",
    );
}

/// Without event location the unloaded runs do not converge at the default sub-steps
/// (link 3 sticks and slips at the step's rhythm): what the locator is for.
#[test]
fn without_event_location_an_unloaded_ramp_is_off_by_far_more() {
    let sc = scenario("fig38");
    let reference = link_angles(fine(512, true), &sc);
    let mut unlocated = common::fixed();
    unlocated.numerics.locate_events = false;
    let error = difference(&link_angles(unlocated, &sc), &reference);
    assert!(error > 100.0 * TOLERANCE, "unlocated fig38 within {error:.2e} rad");
}

/// The visible symptom of the unlocated scheme, gone: in the unloaded RMS ẋ ramp (Fig. 38)
/// link 3 turns steadily once the ramp is held (15–25 s), where at 4 unlocated sub-steps it
/// sat in a stick–slip cycle, its rate swinging between 0 and twice its mean.
#[test]
fn link_3_turns_steadily_in_the_unloaded_ramp() {
    let sc = scenario("fig38");
    let rates = |params: Params| {
        let mut sim = Simulation::new(params, &sc).unwrap();
        let mut out = Vec::new();
        sim.run_until(25.0, |s| {
            if s.t > 15.0 {
                out.push(s.qld[2]);
            }
        })
        .unwrap();
        out
    };
    let spread = |r: &[f64]| {
        let (lo, hi) = r.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
        let mean = r.iter().sum::<f64>() / r.len() as f64;
        assert!(mean > 0.01, "link 3 turns forward in the ramp: mean rate {mean} rad/s");
        (hi - lo) / mean
    };
    let located = spread(&rates(Params::default()));
    assert!(located < 0.02, "link 3 rate spread {located:.3} of its mean");
    let mut unlocated = common::fixed();
    unlocated.numerics.locate_events = false;
    let unlocated = spread(&rates(unlocated));
    assert!(unlocated > 1.5, "without location the stick–slip shows: spread {unlocated:.3}");
}

/// The exponential scheme's other linear parts, which the report's runs (all with the
/// filter `H`, no fault) leave out: the filter `H1` (a block of three), a locked joint (its
/// filter still running), a lost drive and a failed tachometer (each from 5 s on), on the
/// loaded θ̇ step (Fig. 13) and the unloaded ramp (Fig. 38), each within 1e-6 rad of the
/// fixed scheme at 512 sub-steps (at most 6.1e-7, the unloaded ramp with a failed
/// tachometer, whose motor, damped by its back EMF alone, swings on its spring inside the
/// backlash band: 1.3e-6 before the joined blocks put that spring in `L`, 5.0e-7 before a
/// joined step whose tangents moved by more than a quarter was taken as split steps), and
/// their energies within 1e-3 of their largest (at most 2.6e-4, Fig. 13 with a lost drive).
/// (With the filter `H2` these runs diverge: in their first sample under
/// the exponential scheme and the fixed one at its 4 sub-steps, Fig. 13 at 12 s at 256.)
#[test]
fn the_exponential_scheme_converges_with_every_filter_and_fault() {
    use rms_core::{Action, Event, Fault, TachFilterKind};
    let faults = [
        None,
        Some(Fault::JointLocked { joint: 1 }),
        Some(Fault::DriveLost { joint: 2 }),
        Some(Fault::TachFailed { joint: 0 }),
    ];
    let mut jobs = Vec::new();
    for name in ["fig13", "fig38"] {
        jobs.push((name, TachFilterKind::H1, None));
        for fault in faults.into_iter().flatten() {
            jobs.push((name, TachFilterKind::H, Some(fault)));
        }
    }
    let run = |params: Params, sc: &Scenario, fault: Option<Fault>| {
        let mut sim = Simulation::new(params, sc).unwrap();
        if let Some(fault) = fault {
            sim.schedule(Event { at: 5.0, action: Action::Fault { fault } }).unwrap();
        }
        run_from(sim, sc)
    };
    let failures = on_two_threads(&jobs, |&(name, filter, fault)| {
        let sc = Scenario { filter, ..scenario(name) };
        let ((angles, energies), (fine_angles, fine_energies)) =
            (run(exponential(), &sc, fault), run(fine(512, true), &sc, fault));
        let error = difference(&angles, &fine_angles);
        let scale = fine_energies.iter().flatten().fold(1.0, |m: f64, e| m.max(e.abs()));
        let energy = difference(&energies, &fine_energies) / scale;
        println!("{name} {filter:?} {fault:?}: {error:.2e} rad, energies {energy:.2e} of {scale:.1} J");
        (error >= TOLERANCE || energy >= ENERGY_TOLERANCE)
            .then(|| format!("{name} {filter:?} {fault:?}: {error:.2e} rad, energies {energy:.2e}"))
    });
    assert!(failures.is_empty(), "exponential runs off 512 sub-steps: {failures:?}");
}
