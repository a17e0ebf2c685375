#!/usr/bin/env bash
# The npm package of the core, `@rmsim/core` (crates/rms-js), built and tested: clippy -D
# warnings for wasm32 and rustfmt (unless scripts/test.sh did them); the package built as
# it ships (`npm run build`: wasm-pack's web target into dist/web, then build.mjs writes
# the declarations); tsc over its declarations, a TypeScript example and the declarations
# against what the package returns (`npm run typecheck`); its Node tests (fig13 against
# `rmsim run`'s CSV to the bit through the Node and the browser entries, snapshots,
# commands, errors, the packed tarball installed outside the checkout, the example page
# examples/web in Chromium); and the core's WebAssembly tests through `wasm-pack test` in
# Debian's headless Chromium.
#
# Needs what scripts/test.sh sets up and builds before it calls this: scripts/setup-web.sh
# (the wasm32 target and the wasm-bindgen CLI of Cargo.lock's version; called again here,
# a no-op once done), scripts/setup-browser.sh (Chromium, ChromeDriver and playwright-core), and
# an `rmsim` to compare with (RMSIM=path, or target/release/rmsim from `cargo build
# --release`; scripts/test.sh passes the one its `cargo test` built). Installs wasm-pack with
# cargo when missing, and TypeScript and Binaryen (the lock file's versions) with npm. Nothing is
# downloaded at build or test time: `--mode no-install`
# makes wasm-pack fail rather than fetch a tool, the wasm-bindgen CLI on the PATH is
# Cargo.lock's version, wasm-opt is the npm package binaryen's (crates/rms-js/build.mjs)
# and ChromeDriver is Debian's.
set -euo pipefail
cd "$(dirname "$0")/.."

WASM_PACK_VERSION=0.15.1
CHROMEDRIVER=/usr/bin/chromedriver
export RMSIM="$(realpath -m "${RMSIM:-target/release/rmsim}")"

if [ ! -x "$RMSIM" ]; then
  echo "test-npm: no rmsim at $RMSIM: build it first with cargo build --release, or set RMSIM" >&2
  exit 1
fi
if [ ! -x "$CHROMEDRIVER" ] || [ ! -x /usr/bin/chromium ]; then
  echo "test-npm: no Chromium or ChromeDriver in /usr/bin: run scripts/setup-browser.sh first" >&2
  exit 1
fi
./scripts/setup-web.sh
if ! wasm-pack --version 2>/dev/null | grep -qx "wasm-pack $WASM_PACK_VERSION"; then
  echo "== installing wasm-pack $WASM_PACK_VERSION (a few minutes, once)"
  ./scripts/tool-install.sh wasm-pack --version "$WASM_PACK_VERSION" --locked
fi

# Run alone, the crate's formatting and lints. scripts/test.sh (RMS_LINTED=1) has checked
# the formatting and builds with clippy-driver as the workspace's compiler wrapper: the
# wasm-pack builds below are linted as they compile.
if [ "${RMS_LINTED:-}" != 1 ]; then
  echo "== rms-js: rustfmt, clippy -D warnings for wasm32"
  cargo fmt -p rms-js -- --check
  cargo clippy -p rms-js --no-deps --all-targets --target wasm32-unknown-unknown -- -D warnings
fi

echo "== rms-js: the package built as it ships (npm run build), TypeScript from the lock file"
(cd crates/rms-js && npm ci --no-audit --no-fund --loglevel=error && npm run --silent build)

echo "== rms-js: tsc over the declarations, the TypeScript example, the declarations against the package"
(cd crates/rms-js && npm run --silent typecheck)

echo "== rms-js: Node tests"
node --test crates/rms-js/tests/*.test.mjs

echo "== the core's WebAssembly tests through wasm-pack test, headless Chromium"
# wasm-pack test builds every test target of the crate it is given for wasm32, and some of
# the core's native tests need dev-dependencies that exist only natively: the core's
# WebAssembly tests are compiled into rms-js (tests/core_wasm_determinism.rs) and run there.
# wasm-bindgen-test gives up on a test after 20 s by default; the 60 runs of the digest test
# took about 12 s and were cut off once at 20 s on this 2-core machine: two minutes are time enough.
WASM_BINDGEN_TEST_TIMEOUT="${WASM_BINDGEN_TEST_TIMEOUT:-120}" \
WASM_BINDGEN_TEST_WEBDRIVER_JSON="$PWD/crates/rms-core/webdriver.json" \
  wasm-pack test --release --headless --chrome --chromedriver "$CHROMEDRIVER" --mode no-install crates/rms-js

echo "== rms-js: all checks passed"
