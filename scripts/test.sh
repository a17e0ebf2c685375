#!/usr/bin/env bash
# Sets up what the tests need and runs every check: formatting, clippy, the native tests
# (core, protocol, rmsim, report, UI, the arm view rendered off-screen on lavapipe), the
# WebAssembly build, the page in Chromium, the Python package with Ray, and the npm package.
# CI runs exactly this (.ci/run).
set -euo pipefail
cd "$(dirname "$0")/.."

rustup show active-toolchain >/dev/null
rustup target add wasm32-unknown-unknown >/dev/null

echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy -D warnings"
cargo clippy --workspace --all-targets -- -D warnings
cargo clippy -p rms-core -p rms-app -p rms-worker --target wasm32-unknown-unknown -- -D warnings
echo "== cargo test"
./scripts/setup-gpu.sh
# Vulkan's window-system layer complains on every device without a runtime directory.
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
cargo test --workspace
echo "== the page, built by Trunk"
./scripts/setup-web.sh
trunk build --release
echo "== the page in Chromium"
./scripts/setup-browser.sh
./scripts/test-wasm.sh
(cd tests/browser && npm test)
echo "== the core from Python (PyO3, Ray on loopback)"
# The Python tests compare the bindings with the release CLI.
cargo build --release --bin rmsim
./scripts/test-python.sh
echo "== the core for JavaScript (wasm-pack, Node, wasm-pack test in Chromium)"
./scripts/test-npm.sh
echo "== all checks passed"
