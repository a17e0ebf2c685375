#![allow(dead_code, missing_docs)]
//! Helpers shared by the core's tests.

use rms_core::{Params, Scenario};

/// A scenario from `assets/scenarios/`.
pub fn scenario(name: &str) -> Scenario {
    let path = format!("{}/../../assets/scenarios/{name}.json", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    Scenario::from_json(&text).unwrap()
}

/// The report's configuration (53).
pub const CONFIG_53: [f64; 3] = [-0.6242, 1.3002, -0.6260];

/// A coasting scenario: controller off, no command, at (53) with the given gear deflections.
pub fn coasting(payload: bool, deflection: [f64; 3], duration: f64) -> Scenario {
    let mut s = scenario("fig11");
    s.name = "coast".into();
    s.payload = payload;
    s.controller = rms_core::ControllerKind::Off;
    s.command.level = 0.0;
    s.initial_gear_deflection = deflection;
    s.duration = duration;
    s
}

/// The report's parameters under the fixed scheme (4 Runge–Kutta sub-steps a sample), the
/// scheme of the golden files made before the exponential scheme became the default
/// (`digests.json`, `fig14_bits.json`, the governed, observed and tuning bits).
pub fn fixed() -> Params {
    let mut p = Params::default();
    p.numerics.scheme = rms_core::Scheme::Fixed;
    p
}

/// Parameters with all friction removed.
pub fn frictionless() -> Params {
    let mut p = Params::default();
    p.servo.t_mf = 0.0;
    p.servo.t_of = 0.0;
    p
}

/// The report's scenarios, bundled (for the WebAssembly tests, which have no files).
pub const SCENARIO_TEXTS: [&str; 30] = [
    include_str!("../../../assets/scenarios/fig11.json"),
    include_str!("../../../assets/scenarios/fig12.json"),
    include_str!("../../../assets/scenarios/fig13.json"),
    include_str!("../../../assets/scenarios/fig14.json"),
    include_str!("../../../assets/scenarios/fig16.json"),
    include_str!("../../../assets/scenarios/fig17.json"),
    include_str!("../../../assets/scenarios/fig18.json"),
    include_str!("../../../assets/scenarios/fig19.json"),
    include_str!("../../../assets/scenarios/fig20.json"),
    include_str!("../../../assets/scenarios/fig21.json"),
    include_str!("../../../assets/scenarios/fig22.json"),
    include_str!("../../../assets/scenarios/fig23.json"),
    include_str!("../../../assets/scenarios/fig24.json"),
    include_str!("../../../assets/scenarios/fig25.json"),
    include_str!("../../../assets/scenarios/fig26.json"),
    include_str!("../../../assets/scenarios/fig27.json"),
    include_str!("../../../assets/scenarios/fig28.json"),
    include_str!("../../../assets/scenarios/fig29.json"),
    include_str!("../../../assets/scenarios/fig30.json"),
    include_str!("../../../assets/scenarios/fig31.json"),
    include_str!("../../../assets/scenarios/fig32.json"),
    include_str!("../../../assets/scenarios/fig33.json"),
    include_str!("../../../assets/scenarios/fig34.json"),
    include_str!("../../../assets/scenarios/fig35.json"),
    include_str!("../../../assets/scenarios/fig36.json"),
    include_str!("../../../assets/scenarios/fig37.json"),
    include_str!("../../../assets/scenarios/fig38.json"),
    include_str!("../../../assets/scenarios/fig39.json"),
    include_str!("../../../assets/scenarios/fig40.json"),
    include_str!("../../../assets/scenarios/fig41.json"),
];

/// The digest of every scenario in both models under the fixed scheme, keyed
/// `fig11/simplified`, as hex.
pub fn every_run_digest() -> std::collections::BTreeMap<String, String> {
    let mut out = std::collections::BTreeMap::new();
    for text in SCENARIO_TEXTS {
        let base = Scenario::from_json(text).unwrap();
        for (fidelity, label) in
            [(rms_core::Fidelity::Simplified, "simplified"), (rms_core::Fidelity::Full, "full")]
        {
            let sc = Scenario { fidelity, ..base.clone() };
            let mut sim = rms_core::Simulation::new(fixed(), &sc).unwrap();
            let mut digest = rms_core::digest::RunDigest::default();
            sim.run_until(sc.duration, |s| digest.push(s)).unwrap();
            out.insert(format!("{}/{label}", sc.name), format!("{:016x}", digest.finish(sim.state())));
        }
    }
    out
}

/// The bits of a short tuning's path (fig13 from Gain 2, 6 iterations, seed 1) and of a
/// logarithmic sweep axis: the tuner and the page's sweep give the CLI's numbers only if
/// these agree between the targets.
pub fn tune_and_axis_bits() -> Vec<String> {
    let fig13 = Scenario::from_json(include_str!("../../../assets/scenarios/fig13.json")).unwrap();
    let spec = rms_core::tune::Spec {
        params: fixed(),
        scenarios: vec![fig13],
        start: rms_core::GainSet::Gain2.gains(),
        max_limit_time: 0.5,
        iterations: 6,
        seed: 1,
    };
    let tuned = rms_core::tune::tune(&spec).unwrap();
    let axis = rms_core::sweep::GainAxis::new("kv_motor", 0.3, 70.0, 17, true).unwrap();
    let gains = |g: &rms_core::Gains| [g.kp_link, g.kv_link, g.kp_motor, g.kv_motor];
    tuned
        .path
        .iter()
        .flat_map(|s| gains(&s.gains).into_iter().chain([s.cost]))
        .chain(axis.values)
        .map(|x| format!("{:016x}", x.to_bits()))
        .collect()
}

/// The scenarios whose runs with the command governor on are recorded
/// (`golden/governor_digests.json`): saturating steps of both controllers and a ramp.
pub const GOVERNED: [&str; 4] = ["fig14", "fig23", "fig29", "fig30"];

/// The scenarios whose runs on the link-state observer's estimates are recorded
/// (`golden/observer_digests.json`): the loaded θ̇ step with and without the torque limit
/// and the unloaded ramp, the cases REPORT.md compares.
pub const OBSERVED: [&str; 3] = ["fig13", "fig14", "fig37"];

/// The digest of each [`GOVERNED`] scenario run with the command governor on, keyed by
/// name, as hex.
pub fn governed_digests() -> std::collections::BTreeMap<String, String> {
    digests_of(&GOVERNED, |sc| Scenario { governor: rms_core::Governor::On, ..sc })
}

/// The digest of each [`OBSERVED`] scenario run with observed link states, keyed by name.
pub fn observed_digests() -> std::collections::BTreeMap<String, String> {
    digests_of(&OBSERVED, |sc| Scenario { link_states: rms_core::LinkStates::Observed, ..sc })
}

/// The scenarios whose runs under the adaptive scheme are recorded
/// (`golden/adaptive_digests.json`), in the Simplified model as written and, with `_full`,
/// in the Full model: steps of both controllers, saturating and not, a ramp, a payload
/// release and the Full model's gear modes.
pub const ADAPTIVE: [&str; 10] =
    ["fig11", "fig13", "fig14", "fig22", "fig23", "fig30", "fig37", "fig40", "fig14_full", "fig23_full"];

/// The digest of each [`ADAPTIVE`] run under `numerics.scheme = "adaptive"`, keyed by name.
pub fn adaptive_digests() -> std::collections::BTreeMap<String, String> {
    scheme_digests(rms_core::Scheme::Adaptive, &ADAPTIVE)
}

/// Runs under the exponential scheme recorded (`golden/exponential_digests.json`): every
/// scenario in both models.
pub const EXPONENTIAL_RUNS: usize = 60;

/// The digest of every scenario's run under `numerics.scheme = "exponential"`, as written
/// and (`NAME_full`) in the Full model, keyed by name.
pub fn exponential_digests() -> std::collections::BTreeMap<String, String> {
    let names: Vec<String> = SCENARIO_TEXTS
        .iter()
        .map(|t| Scenario::from_json(t).unwrap().name)
        .flat_map(|n| [format!("{n}_full"), n])
        .collect();
    scheme_digests(rms_core::Scheme::Exponential, &names.iter().map(String::as_str).collect::<Vec<_>>())
}

/// The digest of each run of `names` (`NAME` as written, `NAME_full` in the Full model)
/// under `scheme`, keyed by name.
fn scheme_digests(scheme: rms_core::Scheme, names: &[&str]) -> std::collections::BTreeMap<String, String> {
    let mut params = Params::default();
    params.numerics.scheme = scheme;
    let mut out = std::collections::BTreeMap::new();
    for &name in names {
        let (base, full) = match name.strip_suffix("_full") {
            Some(base) => (base, true),
            None => (name, false),
        };
        let text = SCENARIO_TEXTS.iter().find(|t| Scenario::from_json(t).unwrap().name == base).unwrap();
        let mut sc = Scenario::from_json(text).unwrap();
        if full {
            sc.fidelity = rms_core::Fidelity::Full;
        }
        out.insert(name.to_string(), digest_of(&params, &sc));
    }
    out
}

/// The digest of the run of `sc` under `params`, as hex.
fn digest_of(params: &Params, sc: &Scenario) -> String {
    let mut sim = rms_core::Simulation::new(params.clone(), sc).unwrap();
    let mut digest = rms_core::digest::RunDigest::default();
    sim.run_until(sc.duration, |s| digest.push(s)).unwrap();
    format!("{:016x}", digest.finish(sim.state()))
}

/// The digests of the runs of the scenarios `names`, each changed by `change`.
fn digests_of(
    names: &[&str],
    change: fn(Scenario) -> Scenario,
) -> std::collections::BTreeMap<String, String> {
    let mut out = std::collections::BTreeMap::new();
    for text in SCENARIO_TEXTS {
        let base = Scenario::from_json(text).unwrap();
        if !names.contains(&base.name.as_str()) {
            continue;
        }
        let sc = change(base);
        out.insert(sc.name.clone(), digest_of(&fixed(), &sc));
    }
    out
}

/// The energies at the end of every scenario's run in both models under the fixed and the
/// exponential schemes (the work supplied through each motor and the passivity margin, J,
/// as hex bits), keyed `fig11/simplified/exponential`: the run digests cover no energy
/// column, so these show that the energies' arithmetic is the same natively and in
/// WebAssembly.
pub fn energy_bits() -> std::collections::BTreeMap<String, String> {
    let mut out = std::collections::BTreeMap::new();
    for text in SCENARIO_TEXTS {
        let base = Scenario::from_json(text).unwrap();
        for (fidelity, model) in
            [(rms_core::Fidelity::Simplified, "simplified"), (rms_core::Fidelity::Full, "full")]
        {
            for (scheme, name) in
                [(rms_core::Scheme::Fixed, "fixed"), (rms_core::Scheme::Exponential, "exponential")]
            {
                let sc = Scenario { fidelity, ..base.clone() };
                let mut params = Params::default();
                params.numerics.scheme = scheme;
                let mut sim = rms_core::Simulation::new(params, &sc).unwrap();
                let mut last = None;
                sim.run_until(sc.duration, |s| last = Some(*s)).unwrap();
                let s = last.unwrap();
                let [a, b, c] = s.supplied_energy;
                let bits: Vec<String> =
                    [a, b, c, s.passivity_margin].iter().map(|x| format!("{:016x}", x.to_bits())).collect();
                out.insert(format!("{}/{model}/{name}", sc.name), bits.join(","));
            }
        }
    }
    out
}
