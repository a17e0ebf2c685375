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
# Clippy lints the native workspace crates while they are compiled for the tests, instead
# of a `cargo clippy` that type-checks every dependency a second time (about 5 min on 2
# cores): clippy-driver is rustc with clippy's lints, as `cargo clippy` runs it
# (RUSTC_WORKSPACE_WRAPPER: the workspace's crates only; CLIPPY_ARGS carries `-D warnings`
# in the form cargo-clippy gives it). `cargo test` lints every native target (the
# benchmarks with their feature: criterion runs each once), the Python build rms-py, the
# wasm-pack builds rms-js. The page's build is linted by scripts/lint-then-rustc.sh, which
# runs clippy-driver for metadata only beside the real rustc: clippy-driver compiling the
# code itself turns off rustc's MIR optimizations, which made Trunk's single-unit release
# build of the app 3 min slower. The golden digests check the compiled bits.
export RUSTC_WORKSPACE_WRAPPER="$(rustup which clippy-driver)"
export CLIPPY_ARGS="-D__CLIPPY_HACKERY__warnings__CLIPPY_HACKERY__"
export RMS_LINTED=1
step "cargo test, linted by clippy -D warnings"
./scripts/setup-gpu.sh
# Vulkan's window-system layer complains on every device without a runtime directory.
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
# rms-py's harness links only inside Python: its tests are pytest's, below. `--all-targets`
# leaves out the documentation's examples: `--doc` runs them, with the same features (other
# features would build serde, nalgebra and the workspace's libraries once more: 90 s).
cargo test --workspace --exclude rms-py --all-targets --features rmsim/bench,rms-app/bench
cargo test --workspace --exclude rms-py --doc --features rmsim/bench,rms-app/bench
step "the page, built by Trunk and linted by clippy -D warnings for wasm32 (tools built once)"
./scripts/setup-web.sh
RUSTC_WORKSPACE_WRAPPER="$PWD/scripts/lint-then-rustc.sh" RMS_LINT_DIR="$PWD/target/lint-wasm" \
    trunk build --release
step "the page in Chromium"
./scripts/setup-browser.sh
(cd tests/browser && npm test)
step "the core from Python (PyO3, Ray on loopback)"
# The Python and npm tests compare the bindings with the CLI: the one `cargo test` built
# (the same bits as a release build; the bindings are release builds).
export RMSIM_BIN="$PWD/target/debug/rmsim" RMSIM="$PWD/target/debug/rmsim"
./scripts/test-python.sh
step "the core for JavaScript (wasm-pack, Node, the core's wasm tests in Chromium)"
./scripts/test-npm.sh
step ""
echo "== all checks passed in $((SECONDS - start)) s"
printf '%s' "$times"
