"""The package as a user outside the checkout has it: the wheel the test command built,
installed into a fresh virtual environment (NumPy its one dependency), used from a
directory with no checkout around it."""

from __future__ import annotations

import os
import subprocess
import venv
from pathlib import Path

import pytest

import rmsim

WHEEL = os.environ.get("RMSIM_WHEEL")


@pytest.mark.skipif(not WHEEL, reason="RMSIM_WHEEL (the built wheel) is set by scripts/test-python.sh")
def test_the_wheel_works_in_a_fresh_environment_away_from_the_checkout(tmp_path):
    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=True)
    python = str(env_dir / "bin" / "python")
    quiet = ["-m", "pip", "install", "-q", "--disable-pip-version-check"]
    done = subprocess.run([python, *quiet, str(WHEEL)], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    work = tmp_path / "elsewhere"
    work.mkdir()
    script = (
        "import rmsim, sys\n"
        "r = rmsim.run(rmsim.scenarios.load('fig13'))\n"
        "assert r.ql.shape == (len(r.t), 3), r.ql.shape\n"
        "print(rmsim.__version__, len(r.t), repr(float(r['x_dot'][-1])), rmsim.__file__)\n"
    )
    clean = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "RMSIM_BIN")}
    done = subprocess.run([python, "-c", script], cwd=work, env=clean, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    version, samples, last, where = done.stdout.split()
    assert Path(where).is_relative_to(env_dir), f"imported from {where}, not the fresh environment"
    # The same run as here, to the bit.
    here = rmsim.run(rmsim.scenarios.load("fig13"))
    assert (int(samples), last) == (len(here.t), repr(float(here["x_dot"][-1])))
    assert version == rmsim.__version__
    # The package's command, from the same place.
    done = subprocess.run([python, "-m", "rmsim", "scenarios"], cwd=work, env=clean, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and "fig13" in done.stdout, done.stderr
