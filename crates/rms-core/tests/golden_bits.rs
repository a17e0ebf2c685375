//! The native run of Fig. 14 ends in the bits recorded in `tests/golden/fig14_bits.json`;
//! `wasm_determinism.rs` checks that the WebAssembly build ends in the same bits, so that
//! native and browser runs agree bit for bit. `UPDATE_GOLDEN=1` rewrites the file (only
//! when the model changes on purpose).

#![cfg(not(target_arch = "wasm32"))]

mod common;

fn fig14_bits() -> Vec<String> {
    let sc = common::scenario("fig14");
    let mut sim = rms_core::Simulation::new(rms_core::Params::default(), &sc).unwrap();
    sim.run_until(sc.duration, |_| {}).unwrap();
    sim.state().bits().iter().map(|b| format!("{b:016x}")).collect()
}

#[test]
fn native_fig14_ends_in_the_recorded_bits() {
    let path = format!("{}/tests/golden/fig14_bits.json", env!("CARGO_MANIFEST_DIR"));
    let bits = fig14_bits();
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::write(&path, serde_json::to_string_pretty(&bits).unwrap() + "\n").unwrap();
    }
    let golden: Vec<String> = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(bits, golden, "the final state of fig14 changed; if on purpose, UPDATE_GOLDEN=1");
}
