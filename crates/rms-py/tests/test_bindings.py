"""The bindings give the CLI's numbers to the bit: `run` against `rmsim run`'s CSV,
`measures` against `rmsim compare --json`, `sweep` against `rmsim sweep`'s CSV; and a
stepped `Simulation` against a whole run."""

from __future__ import annotations

import json
import pickle
from pathlib import Path

import numpy as np
import pytest

import rmsim
from conftest import assert_same_bits, cli, read_csv_columns

FIG13 = "assets/scenarios/fig13.json"


def gain2_with(**changes) -> dict:
    """fig13 as a dict with custom gains: Gain 2 with `changes`."""
    scenario = json.loads(Path(FIG13).read_text())
    scenario["gains"] = {**rmsim._core.scenario_gains(FIG13), **changes}
    return scenario


@pytest.mark.parametrize(
    "scenario, params",
    [
        (FIG13, None),  # modified controller, Gain 2, loaded
        ("assets/scenarios/fig11.json", None),  # RMS controller
        ("assets/scenarios/fig23.json", None),  # the loaded ẏ step saturated the whole run
        (FIG13, {"payload": {"mass": 18000.0}, "servo": {"backlash": 1.5}}),
    ],
)
def test_run_equals_rmsim_run_csv_to_the_bit(tmp_path, scenario, params):
    args = []
    if params is not None:
        (tmp_path / "params.json").write_text(json.dumps(params))
        args = ["--params", str(tmp_path / "params.json")]
    done = cli("run", scenario, "--csv", str(tmp_path / "run.csv"), *args)
    assert done.returncode == 0, done.stderr
    theirs = read_csv_columns(tmp_path / "run.csv")
    ours = rmsim.run(scenario, params)
    assert list(ours) == rmsim.CSV_COLUMNS
    assert len(ours["t"]) > 1000
    assert_same_bits(ours, theirs)


def test_a_scenario_as_a_dict_runs_as_its_file():
    as_dict = json.loads(Path(FIG13).read_text())
    assert_same_bits(rmsim.run(as_dict), rmsim.run(FIG13))
    assert_same_bits(rmsim.run(FIG13, {"payload": {"mass": 1.0}}), rmsim.run(FIG13, {"payload": {"mass": 1.0}}))
    # A different parameter set does change the numbers (the comparison can fail).
    assert not np.array_equal(rmsim.run(FIG13, {"payload": {"mass": 1.0}})["theta"], rmsim.run(FIG13)["theta"])


def test_discontinuous_link_friction_as_rmsim_run_has_it(tmp_path):
    done = cli("run", "assets/scenarios/fig14.json", "--link-friction", "discontinuous", "--csv", str(tmp_path / "d.csv"))
    assert done.returncode == 0, done.stderr
    assert_same_bits(rmsim.run("assets/scenarios/fig14.json", link_friction="discontinuous"), read_csv_columns(tmp_path / "d.csv"))


def test_the_command_governor_as_rmsim_has_it(tmp_path):
    done = cli("run", "assets/scenarios/fig23.json", "--governor", "on", "--csv", str(tmp_path / "g.csv"))
    assert done.returncode == 0, done.stderr
    governed = rmsim.run("fig23", governor="on")
    assert_same_bits(governed, read_csv_columns(tmp_path / "g.csv"))
    # It scales the command down while the torque would saturate; off, the scale is 1.
    assert governed.governor_scale.min() < 0.5 and governed.units["governor_scale"] == "1"
    assert (rmsim.run("fig23").governor_scale == 1.0).all()
    done = cli("compare", "assets/scenarios/fig23.json", "--governor", "on", "--json")
    assert rmsim.measures("fig23", governor="on") == json.loads(done.stdout)[0]
    assert rmsim.measures("fig23", governor="on")["time_at_torque_limit"] < 2.0
    with pytest.raises(rmsim.InputError, match="--governor `maybe`: must be `off` or `on`"):
        rmsim.run("fig23", governor="maybe")


def test_observed_link_states_as_rmsim_has_them(tmp_path):
    done = cli("run", "assets/scenarios/fig13.json", "--link-states", "observed", "--csv", str(tmp_path / "o.csv"))
    assert done.returncode == 0, done.stderr
    observed = rmsim.run("fig13", link_states="observed")
    assert_same_bits(observed, read_csv_columns(tmp_path / "o.csv"))
    # The controller read estimates: off the links, by less than the ambiguity the motor
    # measurements leave (3.2e-4 rad); measured, they are the links themselves.
    err = np.abs(observed.ql_est_err)
    assert 0.0 < err.max() < 3.2e-4 and observed.ql_est.shape == (observed.samples, 3)
    assert np.array_equal(observed.ql_est - observed.ql, observed.ql_est_err)
    assert (rmsim.run("fig13").ql_est_err == 0.0).all()
    assert observed.units["ql_est_err"] == "rad" and observed.units["qld_est"] == "rad/s"
    done = cli("compare", "assets/scenarios/fig13.json", "--link-states", "observed", "--json")
    assert rmsim.measures("fig13", link_states="observed") == json.loads(done.stdout)[0]
    with pytest.raises(rmsim.InputError, match="--link-states `guessed`: must be `measured` or `observed`"):
        rmsim.run("fig13", link_states="guessed")


def test_measures_equal_rmsim_compare_json():
    scenarios = [FIG13, "assets/scenarios/fig11.json", "assets/scenarios/fig31.json"]
    done = cli("compare", *scenarios, "--json")
    assert done.returncode == 0, done.stderr
    for theirs, scenario in zip(json.loads(done.stdout), scenarios):
        ours = rmsim.measures(scenario)
        assert ours == theirs
        assert set(rmsim.MEASURE_COLUMNS) <= set(ours)


def test_measure_fields_equal_rmsim_compare_csv(tmp_path):
    done = cli("compare", FIG13, "--csv", str(tmp_path / "m.csv"))
    assert done.returncode == 0, done.stderr
    header, row = (tmp_path / "m.csv").read_text().splitlines()
    assert header == "run," + ",".join(rmsim.MEASURE_COLUMNS) + ",stopped"
    assert row == "fig13," + rmsim._core.measure_fields(FIG13)


def test_sweep_equals_rmsim_sweep_csv_to_the_last_digit(tmp_path):
    # 3 × 2 cells of fig13, one of which stops (kp_motor 0.5, kp_link 10 runs away).
    x, y = "kp_motor=0.5:8:3", "kp_link=0.5:10:2"
    done = cli("sweep", FIG13, "--x", x, "--y", y, "--csv", str(tmp_path / "s.csv"))
    assert done.returncode == 0, done.stderr
    text = (tmp_path / "s.csv").read_text()
    grid = rmsim.Grid(FIG13, x, y)
    rows = grid.rows(list(range(len(grid))), 2)
    assert text == grid.header + "\n" + "".join(r + "\n" for r in rows)
    columns = rmsim.sweep(FIG13, x, y, threads=2)
    assert sum(s is not None for s in columns["stopped"]) == 1
    lines = [line.split(",") for line in text.splitlines()[1:]]
    for i, name in enumerate(grid.header.split(",")[:-1]):
        expected = np.array([float(r[i]) if r[i] else np.nan for r in lines])
        np.testing.assert_array_equal(columns[name], expected, err_msg=name)


def test_logarithmic_axes_as_rmsim_sweep_spaces_them(tmp_path):
    x, y = "kv_link=0.1:10:3", "kp_link=0.5:10:2"
    done = cli("sweep", FIG13, "--x", x, "--y", y, "--log-x", "--csv", str(tmp_path / "s.csv"))
    assert done.returncode == 0, done.stderr
    grid = rmsim.Grid(FIG13, x, y, log_x=True)
    assert (tmp_path / "s.csv").read_text().splitlines()[1:] == grid.rows(list(range(len(grid))))


def test_a_grid_travels_as_json_and_runs_the_same_cells():
    grid = rmsim.Grid(FIG13, "kp_motor=0.5:8:2", "kp_link=0.5:10:2")
    again = rmsim.Grid.from_json(grid.to_json())
    assert again.rows([3, 0]) == grid.rows([3, 0])
    with pytest.raises(ValueError, match="beyond the grid"):
        grid.rows([4])


def test_a_stopped_run_raises_run_stopped_with_the_rows_rmsim_keeps(tmp_path):
    scenario = gain2_with(kp_link=10.0, kp_motor=0.5)
    (tmp_path / "stops.json").write_text(json.dumps(scenario))
    path = str(tmp_path / "stops.json")
    done = cli("run", path, "--csv", str(tmp_path / "out.csv"))
    assert done.returncode != 0
    with pytest.raises(rmsim.RunStopped) as caught:
        rmsim.run(path)
    message = done.stderr.strip().removeprefix("rmsim: ")
    assert message == f"{caught.value}; the rows so far are in {tmp_path / 'out.csv.partial'}"
    assert caught.value.reason["quantity"] == "motor rate of joint 1"
    assert_same_bits(caught.value.columns, read_csv_columns(tmp_path / "out.csv.partial"))
    assert rmsim.measures(scenario)["stopped"] == caught.value.reason
    assert isinstance(caught.value, rmsim.Error) and isinstance(caught.value, RuntimeError)
    assert caught.value.run.samples == len(caught.value.columns["t"]) > 0
    # Pickled whole (as a Ray task's error reaches the driver): message, reason, rows.
    again = pickle.loads(pickle.dumps(caught.value))
    assert type(again) is rmsim.RunStopped and str(again) == str(caught.value)
    assert again.reason == caught.value.reason
    assert_same_bits(again.columns, caught.value.columns)


def test_stepping_a_simulation_gives_the_whole_run():
    whole = rmsim.run(FIG13)
    sim = rmsim.Simulation(FIG13)
    parts = [sim.step(1000), sim.step(2000), sim.run_for(40.0 - sim.time + 0.00875)]
    stepped = {k: np.concatenate([p[k] for p in parts]) for k in whole}
    assert_same_bits(stepped, whole)
    assert sim.sample == len(whole["t"])
    assert sim.telemetry["t"] == whole["t"][-1]


def test_a_snapshot_resumes_with_the_same_bits():
    sim = rmsim.Simulation(FIG13)
    sim.step(500)
    sim.set_operator_command([0.0, 0.0, 0.01], profile={"kind": "ramp", "time": 2.0})
    saved = sim.snapshot()
    later = sim.step(800)
    restored = rmsim.Simulation.restore(saved)
    assert restored.time == pytest.approx(500 * 0.00875)
    assert_same_bits(restored.step(800), later)
    assert_same_bits(rmsim.Simulation.restore(json.loads(saved)).step(800), later)


def test_operator_commands_and_settings_take_effect_from_the_next_sample():
    sim = rmsim.Simulation(FIG13)
    sim.step(10)
    sim.set_operator_command([0.0, 0.0, 0.02])
    after = sim.step(5)
    assert np.all(after["y_dot_ref"] > 0.0) and np.all(np.abs(after["theta_dot_ref"]) < 1e-12)
    settings = sim.settings
    assert settings["torque_limit"] is False
    settings["torque_limit"] = True
    sim.set_settings(settings)
    sim.step(1)
    assert sim.settings["torque_limit"] is True
    assert sim.telemetry_fields["tau_limit"][0] > 0.0


def test_bad_commands_settings_and_snapshots_raise_value_error():
    sim = rmsim.Simulation(FIG13)
    with pytest.raises(ValueError, match=r"operator command `rates\[1\]` = 1000 m/s is out of range"):
        sim.set_operator_command([0.0, 1000.0, 0.0])
    with pytest.raises(ValueError, match="operator command: .*unknown variant `sideways`"):
        sim.set_operator_command([0.0, 0.0, 0.0], mode="sideways")
    bad = sim.settings
    bad["gains"]["kp_link"] = -1.0
    with pytest.raises(ValueError, match="setting `gains.kp_link` = -1"):
        sim.set_settings(bad)
    with pytest.raises(ValueError, match="snapshot"):
        rmsim.Simulation.restore('{"params": {}}')
    with pytest.raises(TypeError, match="scenario: expected a path or a dict, got int"):
        rmsim.run(13)


def test_columns_give_every_run_column_with_its_unit():
    info = rmsim.columns()
    assert [c["name"] for c in info] == list(rmsim.CSV_COLUMNS)
    assert list(rmsim.run(FIG13).keys()) == [c["name"] for c in info]
    units = {c["name"]: c["unit"] for c in info}
    assert units["t"] == "s"
    assert units["qld2"] == "rad/s"
    assert units["tau3"] == "N m"
    assert units["torque_sat1"] == "1"
    assert all(c["what"] for c in info)


def test_the_package_is_typed_and_versioned():
    """The wheel carries its types (PEP 561's marker, the compiled module's stub) and the
    workspace's version."""
    import importlib.resources
    import re

    package = importlib.resources.files("rmsim")
    assert package.joinpath("py.typed").is_file()
    assert "class Simulation" in package.joinpath("_core.pyi").read_text()
    cargo = Path("Cargo.toml").read_text()
    assert rmsim.__version__ == re.search(r'^version = "([^"]+)"', cargo, re.M).group(1)


def test_the_scenarios_are_inside_the_package(tmp_path, monkeypatch):
    """`rmsim.scenarios` gives the 30 bundled scenarios without the checkout: from another
    directory, `load("fig13")` is the checkout's file and runs to the same bits."""
    here = Path.cwd()
    expected = rmsim.run(FIG13)
    monkeypatch.chdir(tmp_path)
    names = rmsim.scenarios.names()
    assert len(names) == 30 and names[0] == "fig11" and names[-1] == "fig41"
    fig13 = rmsim.scenarios.load("fig13")
    assert fig13 == json.loads((here / FIG13).read_text())
    assert_same_bits(rmsim.run(fig13), expected)
    assert rmsim.scenarios.load(here / FIG13) == fig13
    with pytest.raises(KeyError, match="fig11, fig12"):
        rmsim.scenarios.load("fig99")
    with pytest.raises(FileNotFoundError):
        rmsim.scenarios.load("missing.json")


def test_a_bundled_scenarios_name_is_taken_wherever_a_scenario_is(tmp_path, monkeypatch):
    by_dict = rmsim.Simulation(rmsim.scenarios.load("fig13"))
    by_name = rmsim.Simulation("fig13")
    assert np.array_equal(by_name.step(500)["x_dot"], by_dict.step(500)["x_dot"])
    grid = rmsim.Grid("fig13", "kp_motor=1:2:2", "kp_link=1:2:2")
    assert len(grid) == 4
    # A file of that name here is the file (a name is only a name where no file has it).
    monkeypatch.chdir(tmp_path)
    (tmp_path / "fig13").write_text("{}")
    with pytest.raises(rmsim.InputError, match="missing field"):
        rmsim.Simulation("fig13")
