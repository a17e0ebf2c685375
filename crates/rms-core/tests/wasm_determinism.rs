//! The core's determinism in WebAssembly: Fig. 14 run inside a dedicated worker in
//! headless Chromium ends in the same bits as the native run (`golden_bits.rs`).
//! Run: `./scripts/test-wasm.sh`.

#![cfg(target_arch = "wasm32")]

use wasm_bindgen_test::{wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_dedicated_worker);

#[wasm_bindgen_test]
fn fig14_in_wasm_ends_in_the_native_bits() {
    let sc = rms_core::Scenario::from_json(include_str!("../../../assets/scenarios/fig14.json")).unwrap();
    let mut sim = rms_core::Simulation::new(rms_core::Params::default(), &sc).unwrap();
    sim.run_until(sc.duration, |_| {}).unwrap();
    let bits: Vec<String> = sim.state().bits().iter().map(|b| format!("{b:016x}")).collect();
    let golden: Vec<String> = serde_json::from_str(include_str!("golden/fig14_bits.json")).unwrap();
    assert_eq!(bits, golden);
}
