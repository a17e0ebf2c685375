#!/usr/bin/env bash
# Sets up and serves the simulator: installs the wasm32 target, Trunk and the wasm-bindgen
# CLI that matches Cargo.lock when missing, builds the page offline and serves it.
set -euo pipefail
cd "$(dirname "$0")/.."
PORT="${PORT:-8080}"

./scripts/setup-web.sh
echo "== building the page"
trunk build --release
echo
echo "Simulator: http://127.0.0.1:${PORT}/"
echo
exec trunk serve --release --port "$PORT"
