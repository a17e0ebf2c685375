"""`rmsim.run` returns a `Run`: the flat columns of `rmsim run`'s CSV (as the dict it
returned before), grouped as the core's telemetry is: (N, 3) arrays per axis and per joint,
booleans for flags, units for every attribute and column."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import rmsim
from conftest import assert_same_bits

FIG14 = "assets/scenarios/fig14.json"  # the loaded θ̇ step at the torque limit


@pytest.fixture(scope="module")
def run() -> rmsim.Run:
    return rmsim.run(FIG14)


def test_a_run_is_the_mapping_of_the_csv_columns(run):
    assert isinstance(run, rmsim.Run)
    assert list(run) == rmsim.CSV_COLUMNS and list(run.columns) == rmsim.CSV_COLUMNS
    assert run.samples == run.t.size == 4572
    assert "x_dot" in run and run["x_dot"] is run.columns["x_dot"]
    assert repr(run).startswith("<rmsim.Run: 4572 samples, t ")


def test_grouped_arrays_stack_the_columns_per_axis_and_joint(run):
    for name, columns in [("pose", ["theta", "x", "y"]), ("pose_rate", ["theta_dot", "x_dot", "y_dot"]),
                          ("pose_rate_ref", ["theta_dot_ref", "x_dot_ref", "y_dot_ref"]),
                          ("ql", ["ql1", "ql2", "ql3"]), ("qmd_over_n", ["qmdn1", "qmdn2", "qmdn3"]),
                          ("tau", ["tau1", "tau2", "tau3"]), ("gear_deflection", ["delta1", "delta2", "delta3"])]:
        array = getattr(run, name)
        assert array.shape == (run.samples, 3) and array.dtype == np.float64, name
        for k, column in enumerate(columns):
            assert np.array_equal(array[:, k].view(np.uint64), run[column].view(np.uint64)), f"{name}[:, {k}]"
    # Link rate against motor rate over N: the plot the page draws, per joint.
    assert np.max(np.abs(run.qld - run.qmd_over_n)) > 0


def test_flags_are_booleans_and_agree_with_the_columns(run):
    sat = run.torque_saturated
    assert sat.dtype == np.bool_ and sat.shape == (run.samples, 3)
    assert np.array_equal(sat[:, 0], run["torque_sat1"] == 1.0)
    assert sat[:, 0].any(), "fig14 reaches joint 1's torque limit"
    assert run.near_singular.dtype == np.bool_ and run.near_singular.shape == (run.samples,)
    assert np.isin(run["torque_sat1"], [0.0, 1.0]).all()


def test_units_name_every_attribute_and_column(run):
    units = run.units
    assert units["t"] == "s" and units["ql"] == "rad" and units["qld"] == "rad/s" and units["tau"] == "N m"
    assert units["pose"] == ("rad", "m", "m") and units["pose_rate"] == ("rad/s", "m/s", "m/s")
    assert units["x_dot"] == "m/s" and units["energy"] == "J" and units["torque_saturated"] == "1"
    assert all(name in units for name in rmsim.CSV_COLUMNS)
    assert all(name in units for name in rmsim.results.attribute_names())


def test_arrays_are_read_only_views_and_a_run_pickles_whole(run):
    with pytest.raises(ValueError):
        run.ql[0, 0] = 1.0
    with pytest.raises(ValueError):
        run["t"][0] = 1.0
    again = pickle.loads(pickle.dumps(run))
    assert_same_bits(again.columns, run.columns)
    assert again == run and again != rmsim.Run({**run.columns, "x": run["x"] + 1.0})


def test_the_passivity_monitor_rides_along(run):
    # Fig. 14 at the torque limit: the motors supply energy, the frictions dissipate it, and
    # the margin (supplied less stored) never falls.
    assert run.supplied_energy.shape == (run.samples, 3)
    assert run.units["passivity_margin"] == "J" and run.units["supplied_energy"] == "J"
    assert np.all(np.diff(run.passivity_margin) >= 0.0)
    assert run.passivity_margin[-1] > 1.0
    stored = run.energy[-1] - run.energy[0]
    assert run.supplied_energy[-1].sum() - stored == pytest.approx(run.passivity_margin[-1], rel=1e-9)


def test_a_run_from_stepped_columns_and_bad_columns():
    sim = rmsim.Simulation("assets/scenarios/fig13.json")
    rows = sim.step(10)
    part = rmsim.Run(rows)
    assert part.samples == 10 and part.ql.shape == (10, 3)
    rows["t"][0] = -1.0  # the caller's arrays stay theirs, writable
    assert part.t[0] != -1.0
    with pytest.raises(ValueError, match="not a run's columns: .*governor_scale, ql_est1, .*passivity_margin, .*supplied_energy3 missing"):
        rmsim.Run({"t": np.zeros(3)})


def test_to_pandas_gives_a_frame_or_names_what_to_install(run):
    try:
        import pandas  # noqa: F401
    except ModuleNotFoundError:
        with pytest.raises(rmsim.MissingDependency, match=r"pip install 'rmsim\[pandas\]'"):
            run.to_pandas()
        return
    frame = run.to_pandas()
    assert list(frame.columns) == rmsim.CSV_COLUMNS and len(frame) == run.samples
    assert frame["torque_sat1"].dtype == bool and frame["x_dot"].dtype == np.float64
