#!/usr/bin/env bash
# The core's determinism test compiled to wasm32, run in a dedicated worker in headless
# Chromium through ChromeDriver by wasm-bindgen's test runner (installed with the
# wasm-bindgen CLI by setup-web.sh); capabilities in crates/rms-core/webdriver.json.
set -euo pipefail
cd "$(dirname "$0")/.."
export CHROMEDRIVER=/usr/bin/chromedriver
export CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER=wasm-bindgen-test-runner
cargo test -p rms-core --target wasm32-unknown-unknown --test wasm_determinism
