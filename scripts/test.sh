#!/usr/bin/env bash
# Sets up what the tests need and runs every check: formatting, clippy, the native tests
# (core, protocol, rmsim, report, UI, the arm view rendered off-screen on lavapipe), the
# WebAssembly build, the page in Chromium, the Python package with Ray, and the npm package
# (its wasm-pack tests run the core's WebAssembly determinism tests in Chromium).
# CI runs exactly this (.ci/run). Every step builds in the one target directory, target/.
# Each step's time is printed as it ends, and all of them at the end.
set -euo pipefail
cd "$(dirname "$0")/.."

start=$SECONDS
last=$SECONDS
times=""
step() {
  if [ -n "${current:-}" ]; then
    times+="$(printf '%6ds  %s' $((SECONDS - last)) "$current")"$'\n'
    echo "   ($((SECONDS - last)) s)"
  fi
  current="$1"
  last=$SECONDS
  [ -n "$current" ] && echo "== $current"
  return 0
}

rustup show active-toolchain >/dev/null
rustup target add wasm32-unknown-unknown >/dev/null

step "cargo fmt --check"
cargo fmt --all -- --check
step "cargo clippy -D warnings (native, wasm32)"
# The benchmarks build with their feature (criterion is no dev-dependency: see Cargo.toml).
cargo clippy --workspace --all-targets --features rmsim/bench,rms-app/bench -- -D warnings
cargo clippy -p rms-core -p rms-tasks -p rms-protocol -p rms-app -p rms-worker --target wasm32-unknown-unknown -- -D warnings
step "cargo test"
./scripts/setup-gpu.sh
# Vulkan's window-system layer complains on every device without a runtime directory.
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
# rms-py's harness links only inside Python: its tests are pytest's, below.
cargo test --workspace --exclude rms-py
step "the page, built by Trunk (tools built once)"
./scripts/setup-web.sh
trunk build --release
step "the page in Chromium"
./scripts/setup-browser.sh
(cd tests/browser && npm test)
step "the core from Python (PyO3, Ray on loopback)"
# The Python and npm tests compare the bindings with the CLI: the one `cargo test` built
# (the same bits as a release build; the bindings are release builds).
export RMSIM_BIN="$PWD/target/debug/rmsim" RMSIM="$PWD/target/debug/rmsim"
# The workspace's formatting and clippy are checked above, rms-py's with them.
export RMS_LINTED=1
./scripts/test-python.sh
step "the core for JavaScript (wasm-pack, Node, the core's wasm tests in Chromium)"
./scripts/test-npm.sh
step ""
echo "== all checks passed in $((SECONDS - start)) s"
printf '%s' "$times"
