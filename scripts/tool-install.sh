#!/usr/bin/env bash
# `cargo install` of one of the project's build tools (Trunk, the wasm-bindgen CLI,
# wasm-pack), built once per machine. The tools only move files and rewrite wasm, so they
# are built without link-time optimization at opt-level 1 (their own release profiles ask
# for more) and in one target directory the three share (they have many dependencies in
# common). Arguments: those of `cargo install`.
set -euo pipefail
export CARGO_PROFILE_RELEASE_LTO=false
export CARGO_PROFILE_RELEASE_CODEGEN_UNITS=16
export CARGO_PROFILE_RELEASE_OPT_LEVEL=1
export CARGO_PROFILE_RELEASE_DEBUG=0
export CARGO_PROFILE_RELEASE_STRIP=true
export CARGO_TARGET_DIR="${CARGO_HOME:-$HOME/.cargo}/rms-tools-target"
cargo install "$@"
