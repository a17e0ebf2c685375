#!/usr/bin/env bash
# Sets up and serves the simulator: installs the wasm32 target, Trunk and the wasm-bindgen
# CLI that matches Cargo.lock when missing, builds the page offline and serves it.
set -euo pipefail
cd "$(dirname "$0")/.."

TRUNK_VERSION=0.21.14
PORT="${PORT:-8080}"

rustup show active-toolchain >/dev/null
rustup target add wasm32-unknown-unknown >/dev/null

# wasm-bindgen's CLI must equal the library version locked in Cargo.lock.
WBG_VERSION=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/[^0-9.]/, ""); print; exit }' Cargo.lock)
if [ -z "$WBG_VERSION" ]; then
  echo "serve.sh: no wasm-bindgen in Cargo.lock" >&2
  exit 1
fi
if ! grep -q "wasm_bindgen = \"$WBG_VERSION\"" Trunk.toml; then
  echo "serve.sh: Trunk.toml's wasm_bindgen differs from Cargo.lock's $WBG_VERSION" >&2
  exit 1
fi

if ! trunk --version 2>/dev/null | grep -q "$TRUNK_VERSION"; then
  echo "== installing Trunk $TRUNK_VERSION (a few minutes, once)"
  cargo install trunk --version "$TRUNK_VERSION" --locked
fi
if ! wasm-bindgen --version 2>/dev/null | grep -q "$WBG_VERSION"; then
  echo "== installing wasm-bindgen-cli $WBG_VERSION (a few minutes, once)"
  cargo install wasm-bindgen-cli --version "$WBG_VERSION"
fi

echo "== building the page"
trunk build --release
echo
echo "Simulator: http://127.0.0.1:${PORT}/"
echo
exec trunk serve --release --port "$PORT"
