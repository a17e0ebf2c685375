#!/usr/bin/env bash
# The Python package's checks (crates/rms-py): rustfmt and clippy -D warnings on the
# extension (unless scripts/test.sh did them), then pytest: the bindings against `rmsim`'s CSV to the bit, the error
# messages against the CLI's, and Monte Carlo and the sweep on a real local Ray instance
# (loopback only, two CPUs).
#
# Needs an `rmsim` to compare with: RMSIM_BIN, or target/release/rmsim (`cargo build
# --release`); scripts/test.sh passes the one its `cargo test` built. This script does not
# build it and fails when it is missing. It sets up a virtual environment (pip: maturin,
# numpy, ray, tqdm, psutil, pytest, mypy, matplotlib, gymnasium, python-control for the
# linear model's check, and nbclient with ipykernel for the example notebook) and builds the extension in the workspace's target directory.
# The environment holds only tools, so like the cargo-installed ones it is kept between
# clones, one per Python version, in ${XDG_CACHE_HOME:-~/.cache}/rmsim (a fresh one took
# 60 s, an up-to-date one's pip check 4 s); RMS_PY_VENV names another place, and where the
# cache cannot be written it is target/py-venv.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
rmsim=${RMSIM_BIN:-$root/target/release/rmsim}
if [ ! -x "$rmsim" ]; then
    echo "test-python.sh: $rmsim is missing: run \`cargo build --release\` first, or set RMSIM_BIN" >&2
    exit 1
fi
# A Python with venv and ensurepip (Debian splits them into python3-venv).
python=${PYTHON:-python3}
if ! "$python" -c 'import ensurepip, venv' 2>/dev/null; then
    echo "test-python.sh: installing python3-venv" >&2
    apt-get update -qq && apt-get install -y -qq python3 python3-venv >/dev/null
    python=python3
fi
version=$("$python" -c 'import sys; print("%d.%d" % sys.version_info[:2])')
cache=${XDG_CACHE_HOME:-$HOME/.cache}/rmsim
if [ -n "${RMS_PY_VENV:-}" ]; then
    venv=$RMS_PY_VENV
elif mkdir -p "$cache" 2>/dev/null && [ -w "$cache" ]; then
    venv=$cache/py-venv-$version
else
    venv=$root/target/py-venv
fi
# A kept environment whose interpreter no longer runs is made again.
if [ -e "$venv" ] && ! "$venv/bin/python" -c 'import sys' 2>/dev/null; then
    rm -rf "$venv"
fi
if [ ! -x "$venv/bin/python" ]; then
    "$python" -m venv "$venv"
fi
"$venv/bin/python" -m pip install -q --disable-pip-version-check \
    "maturin>=1.7,<2" "numpy>=1.21" "ray>=2.52" "tqdm>=4" "psutil>=5.9" "pytest>=7" "mypy>=1.10,<2" "matplotlib>=3.5" "gymnasium>=1.0,<2" \
    "control>=0.10,<0.11" "nbclient>=0.9,<1" "nbformat>=5.9,<6" "ipykernel>=6.20,<8"

# Run alone, the extension's formatting and lints. scripts/test.sh (RMS_LINTED=1) has
# checked the formatting and builds with clippy-driver as the workspace's compiler wrapper:
# the extension's build below is linted as it compiles.
if [ "${RMS_LINTED:-}" != 1 ]; then
    cargo fmt -p rms-py -- --check
    cargo clippy -p rms-py --all-targets -- -D warnings
fi

# Build the wheel once with the environment's maturin (on the PATH for pip's build hook),
# into target/wheels, and install that file: the test outside the checkout installs the
# same one into a fresh environment.
wheels=$root/target/wheels
rm -f "$wheels"/rmsim-*.whl
PATH=$venv/bin:$PATH "$venv/bin/python" -m pip wheel -q --disable-pip-version-check --no-build-isolation --no-deps \
    -w "$wheels" ./crates/rms-py
wheel=$(ls "$wheels"/rmsim-*.whl)
"$venv/bin/python" -m pip install -q --disable-pip-version-check --no-deps --force-reinstall "$wheel"

# The stub of the compiled module (rmsim/_core.pyi) against the module built above: every
# function, class, argument and default of the one in the other.
(cd "$root/target" && "$venv/bin/python" -m mypy.stubtest rmsim._core)
# The gymnasium environment, typed strictly against the stub and gymnasium's own types.
(cd "$root/target" && "$venv/bin/python" -m mypy --strict -p rmsim.gym)

RMSIM_BIN=$rmsim RMSIM_WHEEL=$wheel "$venv/bin/python" -m pytest -p no:cacheprovider crates/rms-py/tests
