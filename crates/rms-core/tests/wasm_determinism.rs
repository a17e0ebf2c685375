//! The core's determinism in WebAssembly: inside a dedicated worker in headless Chromium,
//! Fig. 14 ends in the native bits, and every scenario in both models gives the native
//! digest of its telemetry and final state (`golden_bits.rs` records them), and the tuner's
//! path, a logarithmic sweep axis, the runs with the command governor and those on the link-state
//! observer's estimates are the native bits.
//! Run through the npm package, which compiles this file in (`crates/rms-js/tests/core_wasm_determinism.rs`): `./scripts/test-npm.sh`.

#![cfg(target_arch = "wasm32")]

mod common;

use std::collections::BTreeMap;
use wasm_bindgen_test::{wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_dedicated_worker);

#[wasm_bindgen_test]
fn fig14_in_wasm_ends_in_the_native_bits() {
    let sc = rms_core::Scenario::from_json(include_str!("../../../assets/scenarios/fig14.json")).unwrap();
    let mut sim = rms_core::Simulation::new(common::fixed(), &sc).unwrap();
    sim.run_until(sc.duration, |_| {}).unwrap();
    let bits: Vec<String> = sim.state().bits().iter().map(|b| format!("{b:016x}")).collect();
    let golden: Vec<String> = serde_json::from_str(include_str!("golden/fig14_bits.json")).unwrap();
    assert_eq!(bits, golden);
}

#[wasm_bindgen_test]
fn every_scenario_in_both_models_gives_the_native_digest_in_wasm() {
    let golden: BTreeMap<String, String> = serde_json::from_str(include_str!("golden/digests.json")).unwrap();
    let digests = common::every_run_digest();
    assert_eq!(golden.len(), 60);
    let changed: Vec<&String> = digests.keys().filter(|k| golden.get(*k) != digests.get(*k)).collect();
    assert!(changed.is_empty(), "runs that differ in WebAssembly: {changed:?}");
}

#[wasm_bindgen_test]
fn the_tuner_and_a_log_sweep_axis_give_the_native_bits_in_wasm() {
    let golden: Vec<String> = serde_json::from_str(include_str!("golden/tune_bits.json")).unwrap();
    assert_eq!(common::tune_and_axis_bits(), golden);
}

/// `digests` against the golden file's text `golden` of `runs` entries.
fn same_as_golden(golden: &str, runs: usize, digests: BTreeMap<String, String>, what: &str) {
    let golden: BTreeMap<String, String> = serde_json::from_str(golden).unwrap();
    assert_eq!(golden.len(), runs);
    assert_eq!(digests, golden, "{what} runs that differ in WebAssembly");
}

#[wasm_bindgen_test]
fn runs_under_the_adaptive_scheme_give_the_native_digests_in_wasm() {
    let golden = include_str!("golden/adaptive_digests.json");
    same_as_golden(golden, common::ADAPTIVE.len(), common::adaptive_digests(), "adaptive");
}

#[wasm_bindgen_test]
fn runs_under_the_exponential_scheme_give_the_native_digests_in_wasm() {
    let golden = include_str!("golden/exponential_digests.json");
    same_as_golden(golden, common::EXPONENTIAL_RUNS, common::exponential_digests(), "exponential");
}

#[wasm_bindgen_test]
fn runs_with_the_command_governor_give_the_native_digests_in_wasm() {
    let golden = include_str!("golden/governor_digests.json");
    same_as_golden(golden, common::GOVERNED.len(), common::governed_digests(), "governed");
}

#[wasm_bindgen_test]
fn runs_on_observed_link_states_give_the_native_digests_in_wasm() {
    let golden = include_str!("golden/observer_digests.json");
    same_as_golden(golden, common::OBSERVED.len(), common::observed_digests(), "observed");
}

#[wasm_bindgen_test]
fn runs_end_in_the_native_energies_in_wasm() {
    same_as_golden(include_str!("golden/energy_bits.json"), 120, common::energy_bits(), "energies of");
}
