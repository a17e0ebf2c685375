#!/usr/bin/env bash
# Sets up what the tests need and runs every check: formatting, clippy, the native tests,
# and the core's (and page's) WebAssembly build. CI runs exactly this (.ci/run).
set -euo pipefail
cd "$(dirname "$0")/.."

# The toolchain pinned in rust-toolchain.toml, with the wasm32 target.
rustup show active-toolchain >/dev/null
rustup target add wasm32-unknown-unknown >/dev/null

echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy -D warnings"
cargo clippy --workspace --all-targets -- -D warnings
echo "== cargo test"
cargo test --workspace
echo "== wasm32 build of the core and the page"
cargo check -p rms-core -p rms-web --target wasm32-unknown-unknown
echo "== all checks passed"
