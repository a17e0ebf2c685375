"""Monte Carlo and sweeps as arrays (`rmsim.montecarlo`, `rmsim.sweep`): the same numbers
here on threads as on Ray and as the CLI, the sweep as a grid, NumPy's Generator for the
factors, Ray joined through RAY_ADDRESS, bad input refused."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import rmsim
from conftest import cli
from rmsim import _ray

FIG13 = "assets/scenarios/fig13.json"
VARY = {"payload.mass": "uniform:0.9:1.1", "servo.backlash": ("normal", 1.0, 0.1), "gains.kp_link": "uniform:0.8:1.2"}


def same_bits(a, b) -> bool:
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return a.shape == b.shape and bool(np.all(a.view(np.uint64) == b.view(np.uint64)))


def test_a_sweep_is_a_grid_per_measure_and_rmsim_sweeps_csv(tmp_path):
    x, y = "kp_motor=0.5:8:3", "kp_link=0.5:10:2"
    sw = rmsim.sweep("fig13", x, y, threads=2)
    assert sw.shape == (2, 3) and list(sw.x) == rmsim.Grid(FIG13, x, y).x_values
    overshoot = sw.grid("overshoot")
    assert overshoot.shape == (2, 3) and not overshoot.flags.writeable
    # Row j is y value j, column i x value i: cell k = j * nx + i of the CSV.
    for j in range(2):
        for i in range(3):
            assert same_bits(overshoot[j, i], sw["overshoot"][j * 3 + i])
            assert sw["kp_motor"][j * 3 + i] == sw.x[i] and sw["kp_link"][j * 3 + i] == sw.y[j]
    assert sum(s is not None for s in sw.stopped.ravel()) == 1, "kp_motor 0.5 with kp_link 10 runs away"
    done = cli("sweep", FIG13, "--x", x, "--y", y, "--csv", str(tmp_path / "cli.csv"))
    assert done.returncode == 0, done.stderr
    sw.to_csv(tmp_path / "py.csv")
    assert (tmp_path / "py.csv").read_bytes() == (tmp_path / "cli.csv").read_bytes()
    with pytest.raises(rmsim.InputError, match="measure `nope`"):
        sw.grid("nope")


def test_model_error_axes_and_spreads_as_rmsim_robust_has_them(tmp_path):
    # The controller's model of the plant wrong by factors (the report's robustness analysis).
    x, y = "mass=0.5:2:2", "spring=0.5:2:2"
    done = cli("robust", FIG13, "--x", x, "--y", y, "--csv", str(tmp_path / "cli.csv"))
    assert done.returncode == 0, done.stderr
    sw = rmsim.sweep(FIG13, x, y, threads=2)
    sw.to_csv(tmp_path / "py.csv")
    assert (tmp_path / "py.csv").read_bytes() == (tmp_path / "cli.csv").read_bytes()
    assert list(sw.x) == [0.5, 2.0] and "mass" in sw
    peaks = sw.grid("peak_uncommanded")
    assert len({float(v) for v in peaks.ravel()}) == 4, "each model error gives its own run"
    # A Monte Carlo spread on a factor of the controller's model, as on any parameter.
    mc = rmsim.montecarlo(FIG13, {"controller.mass": "uniform:0.8:1.2"}, samples=3, seed=1, threads=2)
    assert np.all((0.8 <= mc.values[:, 0]) & (mc.values[:, 0] <= 1.2)), "the base factor is 1"
    assert mc.stopped == [None] * 3
    with pytest.raises(rmsim.InputError, match="controller's model"):
        rmsim.sweep(FIG13, "mas=0.5:2:2", y)


def test_monte_carlo_here_and_on_ray_give_the_same_bits(local_ray):
    here = rmsim.montecarlo(FIG13, VARY, samples=6, seed=4, threads=2)
    assert here.where.startswith("this process") and len(here) == 6
    assert here.values.shape == (6, 3) and not here.values.flags.writeable
    base = json.loads(rmsim._core.params_json(None))["payload"]["mass"]
    assert np.all((0.9 * base <= here.values[:, 0]) & (here.values[:, 0] <= 1.1 * base))
    on_ray = rmsim.montecarlo(FIG13, VARY, samples=6, seed=4, ray=True, batch=2)
    assert on_ray.where.startswith("Ray")
    assert same_bits(here.values, on_ray.values)
    for name in rmsim.MEASURE_COLUMNS:
        assert same_bits(here.measures[name], on_ray.measures[name]), name
    assert here.rows == on_ray.rows and here.stopped == on_ray.stopped == [None] * 6
    assert len({float(v) for v in here.measures["peak_uncommanded"]}) == 6, "each sample's run differs"


def test_the_factors_come_from_numpys_generator():
    a = rmsim.montecarlo(FIG13, {"payload.mass": "uniform:0.9:1.1"}, samples=3, seed=9)
    b = rmsim.montecarlo(FIG13, {"payload.mass": "uniform:0.9:1.1"}, samples=3, seed=np.random.default_rng(9))
    assert same_bits(a.values, b.values) and a.seed == 9 and b.seed is None
    base = json.loads(rmsim._core.params_json(None))["payload"]["mass"]
    rng = np.random.default_rng(9)
    expected = [base * (0.9 + (1.1 - 0.9) * rng.random()) for _ in range(3)]
    assert same_bits(a.values[:, 0], expected)


def test_a_monte_carlo_writes_the_commands_csv_and_reproduces(tmp_path):
    # eta_f is 0.78 and at most 1: a factor above 1.28 is refused by the core.
    mc = rmsim.montecarlo(FIG13, ["servo.eta_f=uniform:0.5:2"], samples=8, seed=1)
    inputs = mc.to_csv(tmp_path / "mc.csv")
    assert json.loads(open(inputs).read())["seed"] == 1
    lines = (tmp_path / "mc.csv").read_text().splitlines()
    assert lines[0] == mc.header and lines[1:] == mc.rows
    refused = [k for k, r in enumerate(mc.refused) if r]
    assert 0 < len(refused) < 8, mc.refused
    for k in range(8):
        assert (k in refused) == bool(mc.values[k, 0] > 1.0), (k, mc.values[k, 0])
        assert (k in refused) == bool(np.isnan(mc.measures["overshoot"][k]))
    assert all("servo.eta_f" in mc.refused[k] for k in refused)
    kept = mc.measures["peak_uncommanded"][np.isfinite(mc.measures["peak_uncommanded"])]
    assert np.percentile(kept, 50) == mc.percentiles()["peak_uncommanded"][1]
    # A row reproduces with rmsim compare, from the CSV's values.
    from rmsim import reproduce

    k = next(k for k in range(8) if k not in refused)
    assert reproduce.main([str(tmp_path / "mc.csv"), str(k), str(tmp_path / "case")]) == 0
    done = cli("compare", str(tmp_path / "case" / "scenario.json"), "--params", str(tmp_path / "case" / "params.json"),
               "--csv", str(tmp_path / "m.csv"))
    assert done.returncode == 0, done.stderr
    import csv

    with open(tmp_path / "m.csv", newline="") as f:
        theirs = next(csv.DictReader(f))
    ours = dict(zip(mc.header.split(","), next(csv.reader([mc.rows[k]]))))
    for name in [*rmsim.MEASURE_COLUMNS, "stopped"]:
        assert ours[name] == theirs[name], name


def test_histograms_and_heat_maps_through_matplotlib():
    import matplotlib

    matplotlib.use("Agg")
    mc = rmsim.montecarlo(FIG13, {"payload.mass": "uniform:0.9:1.1"}, samples=4, seed=2)
    ax = mc.hist("peak_uncommanded", bins=5)
    assert sum(p.get_height() for p in ax.patches) == 4
    sw = rmsim.sweep(FIG13, "kp_motor=1:8:2", "kp_link=1:5:2")
    ax = sw.heatmap("overshoot")
    assert ax.get_xlabel() == "kp_motor" and ax.get_ylabel() == "kp_link"


def test_bad_input_is_refused_before_any_run():
    for call, message in (
        (lambda: rmsim.montecarlo(FIG13, "payload.mass=uniform:1:2", samples=2), "not one string"),
        (lambda: rmsim.montecarlo(FIG13, {"payload.mass": "uniform:2:1"}, samples=2), "LO <= HI"),
        (lambda: rmsim.montecarlo(FIG13, {"payload.mass": "uniform:1:2"}, samples=0), r"samples=0"),
        (lambda: rmsim.montecarlo(FIG13, {"nope.x": "uniform:1:2"}, samples=1), "no such field"),
        (lambda: rmsim.montecarlo(FIG13, {"payload.mass": "uniform:1:2"}, samples=1, seed=-1), "seed=-1"),
        (lambda: rmsim.sweep(FIG13, "kp_motor=1:8:2", "kp_link=1:5:2", ray=False, address="auto"), "one or the other"),
        (lambda: rmsim.sweep(FIG13, "kp_motor=1:8:2", "kp_link=1:5:2", threads=0), "threads=0"),
    ):
        with pytest.raises(rmsim.InputError, match=message):
            call()


def test_a_client_address_is_checked_for_an_answer_not_refused_by_its_form():
    with pytest.raises(ConnectionError, match="nothing answers"):
        _ray.reachable("ray://127.0.0.1:1")
    with pytest.raises(ConnectionError, match="expected HOST:PORT"):
        _ray.reachable("ray://nowhere")


def test_ray_address_in_the_environment_is_joined(local_ray, tmp_path):
    # A second process joins this one's local instance through RAY_ADDRESS, as a notebook
    # on a cluster's node would.
    address = local_ray.get_runtime_context().gcs_address
    script = (
        "import rmsim; mc = rmsim.montecarlo('fig13', {'payload.mass': 'uniform:0.9:1.1'}, samples=3, seed=1);"
        " print(mc.where); print(mc.rows[2])"
    )
    env = {**os.environ, "RAY_ADDRESS": address, "RAY_AUTH_MODE": os.environ.get("RAY_AUTH_MODE", "token")}
    done = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=180)
    assert done.returncode == 0, done.stderr
    where, row = done.stdout.strip().splitlines()[-2:]
    assert where.startswith("Ray") and address in where, where
    assert row == rmsim.montecarlo(FIG13, {"payload.mass": "uniform:0.9:1.1"}, samples=3, seed=1).rows[2]


def test_the_function_and_the_command_share_the_name_montecarlo():
    import importlib

    with pytest.raises(ImportError, match="is the function"):
        importlib.import_module("rmsim.montecarlo")
    assert callable(rmsim.montecarlo) and rmsim.montecarlo is rmsim.analysis.montecarlo
    done = subprocess.run([sys.executable, "-m", "rmsim.montecarlo", "--help"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and "--no-ray" in done.stdout, done.stderr
