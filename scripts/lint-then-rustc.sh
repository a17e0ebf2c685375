#!/usr/bin/env bash
# A RUSTC_WORKSPACE_WRAPPER that lints each workspace crate with clippy before compiling it
# with rustc unchanged: the page's release builds (Trunk) get clippy's lints for wasm32
# without a second `cargo clippy --target wasm32` that type-checks every dependency again,
# and without clippy-driver compiling the code itself (it turns off rustc's MIR
# optimizations, which made the app's single-unit release build 3 min slower).
#
# Cargo calls it as `WRAPPER RUSTC ARGS...`. For a crate (`--crate-name` among the
# arguments) it first runs clippy-driver on the same arguments emitting only metadata into
# a directory of its own (RMS_LINT_DIR), with `CLIPPY_ARGS` as cargo-clippy passes them
# (e.g. `-D warnings`), and stops on its errors; then it runs rustc. Cargo's own probes
# (`rustc -vV`, `--print`) go to rustc directly.
set -euo pipefail
rustc="$1"
shift
case " $* " in
  *" --print"* | *" - "*) exec "$rustc" "$@" ;;
  *" --crate-name "*) ;;
  *) exec "$rustc" "$@" ;;
esac
: "${RMS_LINT_DIR:?set RMS_LINT_DIR: where the lint pass writes its metadata}"
mkdir -p "$RMS_LINT_DIR"
original=("$@")
lint=()
while [ $# -gt 0 ]; do
  arg="$1"
  shift
  case "$arg" in
    --emit=*) lint+=("--emit=metadata") ;;
    --out-dir)
      lint+=("--out-dir" "$RMS_LINT_DIR")
      shift
      ;;
    # Cargo reads "artifact" notices from rustc to start dependent crates early: the lint
    # pass must not announce metadata that is not where cargo looks for it.
    --json=*)
      json="${arg//,artifacts/}"
      json="${json//artifacts,/}"
      [ "$json" = "--json=artifacts" ] && json="--json=diagnostic-short"
      lint+=("$json")
      ;;
    -C)
      case "${1:-}" in
        incremental=*) shift ;;
        *) lint+=("$arg") ;;
      esac
      ;;
    *) lint+=("$arg") ;;
  esac
done
# The clippy-driver of rustc's own toolchain.
clippy="$(dirname "$rustc")/clippy-driver"
[ -x "$clippy" ] || clippy="$(rustup which clippy-driver)"
"$clippy" "$rustc" "${lint[@]}"
exec "$rustc" "${original[@]}"
