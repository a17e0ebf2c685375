"""Shared fixtures: the repository root (the tests run there, so that paths in messages
read as the CLI prints them) and the release `rmsim` binary the bindings are compared with."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[3]
RMSIM = Path(os.environ.get("RMSIM_BIN", REPO / "target" / "release" / "rmsim"))


@pytest.fixture(autouse=True)
def at_repo_root(monkeypatch):
    """Every test runs in the repository root."""
    monkeypatch.chdir(REPO)


def cli(*args: str) -> subprocess.CompletedProcess:
    """Runs the release `rmsim` with `args` in the repository root."""
    if not RMSIM.exists():
        pytest.fail(f"{RMSIM} is missing: build it with `cargo build --release` first (or set RMSIM_BIN)")
    return subprocess.run([str(RMSIM), *args], cwd=REPO, capture_output=True, text=True, timeout=300)


def cli_error(*args: str) -> str:
    """The one-line error `rmsim` prints for `args` (without its `rmsim: ` prefix); the
    command must fail."""
    done = cli(*args)
    assert done.returncode != 0, f"rmsim {' '.join(args)} succeeded"
    line = done.stderr.strip().splitlines()[-1]
    assert line.startswith("rmsim: "), line
    return line[len("rmsim: ") :]


def read_csv_columns(path: Path) -> dict:
    """A CSV of numbers as {column: float64 array}, each field read back exactly."""
    lines = Path(path).read_text().splitlines()
    names = lines[0].split(",")
    rows = [[float(v) for v in line.split(",")] for line in lines[1:]]
    values = np.array(rows, dtype=np.float64).reshape(len(rows), len(names))
    return {name: values[:, i] for i, name in enumerate(names)}


def assert_same_bits(ours: dict, theirs: dict) -> None:
    """The same columns, in the same order, with the same bits in every element."""
    assert list(ours) == list(theirs)
    for name in theirs:
        a, b = np.asarray(ours[name]), np.asarray(theirs[name])
        assert a.dtype == np.float64 and a.shape == b.shape, name
        different = np.flatnonzero(a.view(np.uint64) != b.view(np.uint64))
        assert different.size == 0, f"{name} differs first at row {different[:1]}: {a[different[:1]]} vs {b[different[:1]]}"


@pytest.fixture(scope="module")
def local_ray():
    """A local Ray instance with two CPUs on loopback (rmsim's own start), shut down after
    the module's tests (a test of another module may start or join Ray itself)."""
    from rmsim import _ray

    _ray.start_local(2)
    import ray

    yield ray
    ray.shutdown()
