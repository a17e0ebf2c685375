#!/usr/bin/env bash
# Installs what building the page needs, when missing: the wasm32 target, Trunk, and the
# wasm-bindgen CLI of the version locked in Cargo.lock (Trunk is told that version and
# to download nothing: Trunk.toml).
set -euo pipefail
cd "$(dirname "$0")/.."

TRUNK_VERSION=0.21.14

rustup show active-toolchain >/dev/null
rustup target add wasm32-unknown-unknown >/dev/null

WBG_VERSION=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/[^0-9.]/, ""); print; exit }' Cargo.lock)
if [ -z "$WBG_VERSION" ]; then
  echo "setup-web: no wasm-bindgen in Cargo.lock" >&2
  exit 1
fi
if ! grep -q "wasm_bindgen = \"$WBG_VERSION\"" Trunk.toml; then
  echo "setup-web: Trunk.toml's wasm_bindgen differs from Cargo.lock's $WBG_VERSION" >&2
  exit 1
fi
if ! trunk --version 2>/dev/null | grep -q "$TRUNK_VERSION"; then
  echo "== installing Trunk $TRUNK_VERSION (several minutes, once)"
  ./scripts/tool-install.sh trunk --version "$TRUNK_VERSION" --locked
fi
if ! wasm-bindgen --version 2>/dev/null | grep -q "$WBG_VERSION"; then
  echo "== installing wasm-bindgen-cli $WBG_VERSION (a few minutes, once)"
  ./scripts/tool-install.sh wasm-bindgen-cli --version "$WBG_VERSION"
fi
