//! The native runs end in the bits recorded in `tests/golden/`: Fig. 14's final state in
//! `fig14_bits.json`, and a digest of every scenario's telemetry and final state, in both
//! models, in `digests.json` (with the other schemes', settings' and the energies' files
//! beside it). `wasm_determinism.rs` checks that the WebAssembly build gives
//! the same, so that native and browser runs agree bit for bit (a math function or
//! floating-point contraction differing between the targets cannot hide). `UPDATE_GOLDEN=1`
//! rewrites the files (only when the model changes on purpose).

#![cfg(not(target_arch = "wasm32"))]

mod common;

use std::collections::BTreeMap;

fn fig14_bits() -> Vec<String> {
    let sc = common::scenario("fig14");
    let mut sim = rms_core::Simulation::new(common::fixed(), &sc).unwrap();
    sim.run_until(sc.duration, |_| {}).unwrap();
    sim.state().bits().iter().map(|b| format!("{b:016x}")).collect()
}

fn golden(name: &str) -> String {
    format!("{}/tests/golden/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn native_fig14_ends_in_the_recorded_bits() {
    let path = golden("fig14_bits.json");
    let bits = fig14_bits();
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::write(&path, serde_json::to_string_pretty(&bits).unwrap() + "\n").unwrap();
    }
    let golden: Vec<String> = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(bits, golden, "the final state of fig14 changed; if on purpose, UPDATE_GOLDEN=1");
}

#[test]
fn native_runs_of_every_scenario_in_both_models_match_their_digests() {
    let path = golden("digests.json");
    let digests: BTreeMap<String, String> = common::every_run_digest();
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::write(&path, serde_json::to_string_pretty(&digests).unwrap() + "\n").unwrap();
    }
    let golden: BTreeMap<String, String> =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(golden.len(), 60);
    let changed: Vec<&String> = digests.keys().filter(|k| golden.get(*k) != digests.get(*k)).collect();
    assert!(changed.is_empty(), "runs changed: {changed:?}; if on purpose, UPDATE_GOLDEN=1");
}

#[test]
fn native_tuning_and_log_axis_give_the_recorded_bits() {
    let path = golden("tune_bits.json");
    let bits = common::tune_and_axis_bits();
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::write(&path, serde_json::to_string_pretty(&bits).unwrap() + "\n").unwrap();
    }
    let golden: Vec<String> = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert!(golden.len() > 40, "a path of several evaluations and the axis");
    assert_eq!(bits, golden, "the tuner's path changed; if on purpose, UPDATE_GOLDEN=1");
}

/// `digests` against the golden file `name` of `runs` entries (`UPDATE_GOLDEN=1` writes it).
fn check_digests(name: &str, digests: BTreeMap<String, String>, runs: usize, what: &str) {
    let path = golden(name);
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::write(&path, serde_json::to_string_pretty(&digests).unwrap() + "\n").unwrap();
    }
    let golden: BTreeMap<String, String> =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(golden.len(), runs);
    assert_eq!(digests, golden, "{what} runs changed; if on purpose, UPDATE_GOLDEN=1");
}

#[test]
fn native_runs_under_the_adaptive_scheme_match_their_digests() {
    check_digests("adaptive_digests.json", common::adaptive_digests(), common::ADAPTIVE.len(), "adaptive");
}

#[test]
fn native_runs_under_the_exponential_scheme_match_their_digests() {
    check_digests(
        "exponential_digests.json",
        common::exponential_digests(),
        common::EXPONENTIAL_RUNS,
        "exponential",
    );
}

#[test]
fn native_runs_with_the_command_governor_match_their_digests() {
    check_digests("governor_digests.json", common::governed_digests(), common::GOVERNED.len(), "governed");
}

#[test]
fn native_runs_on_observed_link_states_match_their_digests() {
    check_digests("observer_digests.json", common::observed_digests(), common::OBSERVED.len(), "observed");
}

#[test]
fn native_runs_end_in_their_recorded_energies() {
    check_digests("energy_bits.json", common::energy_bits(), 120, "energies of");
}
