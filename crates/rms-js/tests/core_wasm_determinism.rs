//! The core's WebAssembly tests (`crates/rms-core/tests/wasm_determinism.rs`: Fig. 14 ends
//! in the native bits, every scenario in both models gives the native digest, the tuner's
//! path and a log sweep axis are the native bits), compiled here so that `wasm-pack test`
//! runs them in headless Chromium:
//!
//! ```sh
//! WASM_BINDGEN_TEST_WEBDRIVER_JSON=$PWD/crates/rms-core/webdriver.json \
//!   wasm-pack test --release --headless --chrome --chromedriver /usr/bin/chromedriver --mode no-install crates/rms-js
//! ```
//!
//! `wasm-pack test crates/rms-core` cannot build them yet: it builds every test target of
//! the crate for wasm32 (`cargo build --tests`), and some of the core's native tests use
//! dev-dependencies that exist only natively (proptest, approx).

#![cfg(target_arch = "wasm32")]

#[path = "../../rms-core/tests/wasm_determinism.rs"]
mod wasm_determinism;
