"""Bad input raises rmsim.InputError (a ValueError) with the message `rmsim` prints for the
same input; a missing file rmsim.InputNotFound (a FileNotFoundError); every error is an
rmsim.Error, and pickles."""

from __future__ import annotations

import json
import pickle

import pytest

import rmsim
from conftest import cli_error

FIG13 = "assets/scenarios/fig13.json"


def write(tmp_path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_run_errors_read_as_rmsim_run_prints_them(tmp_path):
    out = str(tmp_path / "never.csv")
    cases = [
        ("no-such-scenario.json", None, None),
        (write(tmp_path, "truncated.json", '{"name": "x"'), None, None),
        (write(tmp_path, "unknown.json", json.dumps({**json.loads(open(FIG13).read()), "colour": 1})), None, None),
        (write(tmp_path, "short.json", json.dumps({**json.loads(open(FIG13).read()), "duration": -1})), None, None),
        (FIG13, "no-such-params.json", None),
        (FIG13, write(tmp_path, "type.json", '{"servo": {"n": "1841.95"}}'), None),
        (FIG13, write(tmp_path, "range.json", '{"numerics": {"sample_period": 1e308}}'), None),
        (FIG13, write(tmp_path, "field.json", '{"servo": {"gear": 1}}'), None),
        (FIG13, None, "sideways"),
    ]
    for scenario, params, friction in cases:
        args = ["run", scenario, "--csv", out]
        args += ["--params", params] if params else []
        args += ["--link-friction", friction] if friction else []
        expected = cli_error(*args)
        with pytest.raises(rmsim.Error) as caught:
            rmsim.run(scenario, params, friction)
        assert str(caught.value) == expected
        with pytest.raises(rmsim.Error) as caught:
            rmsim.Simulation(scenario, params, friction)
        assert str(caught.value) == expected


def test_measure_errors_read_as_rmsim_compare_prints_them(tmp_path):
    long = write(tmp_path, "long.json", json.dumps({**json.loads(open(FIG13).read()), "duration": 100000}))
    fine = write(tmp_path, "fine.json", '{"numerics": {"sample_period": 0.0001}}')
    for scenario, params in [(long, fine), ("missing.json", None), (FIG13, write(tmp_path, "p.json", "{\"servo\": 1}"))]:
        expected = cli_error("compare", scenario, *(["--params", params] if params else []))
        with pytest.raises(rmsim.Error) as caught:
            rmsim.measures(scenario, params)
        assert str(caught.value) == expected


def test_sweep_errors_read_as_rmsim_sweep_prints_them(tmp_path):
    csv = str(tmp_path / "never.csv")
    cases = [
        ("assets/scenarios/fig11.json", "kp_link=1:2:3", "kp_motor=1:2:3", False),
        (FIG13, "kp_link=1:2:3", "kp_link=1:2:3", False),
        (FIG13, "kp_lnk=1:2:3", "kp_link=1:2:3", False),
        (FIG13, "kp_link=2:1:3", "kp_motor=1:2:3", False),
        (FIG13, "kp_link=0:1:3", "kp_motor=1:2:3", True),
        (FIG13, "kp_link=1:2:65", "kp_motor=1:2:3", False),
        ("missing.json", "kp_link=1:2:3", "kp_motor=1:2:3", False),
    ]
    for scenario, x, y, log_x in cases:
        expected = cli_error("sweep", scenario, "--x", x, "--y", y, "--csv", csv, *(["--log-x"] if log_x else []))
        with pytest.raises(rmsim.Error) as caught:
            rmsim.sweep(scenario, x, y, log_x=log_x)
        assert str(caught.value) == expected


def test_every_error_is_an_rmsim_error_and_a_missing_file_is_file_not_found(tmp_path):
    missing = str(tmp_path / "no-such-scenario.json")
    for call in (lambda: rmsim.run(missing), lambda: rmsim.measures(missing), lambda: rmsim.Simulation(missing),
                 lambda: rmsim.run(FIG13, missing), lambda: rmsim.sweep(missing, "kp_link=1:2:2", "kp_motor=1:2:2")):
        with pytest.raises(rmsim.InputNotFound) as caught:
            call()
        assert isinstance(caught.value, FileNotFoundError) and isinstance(caught.value, rmsim.Error)
        assert caught.value.filename == missing
        assert str(caught.value).startswith(f"cannot read {missing}: ")
    with pytest.raises(rmsim.InputError) as caught:
        rmsim.run(write(tmp_path, "bad.json", "{"))
    assert isinstance(caught.value, ValueError) and isinstance(caught.value, rmsim.Error)
    assert not isinstance(caught.value, FileNotFoundError)


def test_a_dict_input_is_reported_as_an_input_not_a_file():
    with pytest.raises(rmsim.InputError) as caught:
        rmsim.run(FIG13, {"bogus": 1})
    assert str(caught.value).startswith("invalid parameter set: `bogus`: unknown field `bogus`")
    with pytest.raises(rmsim.InputError, match=r"^invalid parameter set: `servo` is an array"):
        rmsim._core.params_json({"servo": []})


def test_a_missing_optional_dependency_names_the_extra():
    for load in (True, False):
        with pytest.raises(rmsim.MissingDependency) as caught:
            rmsim.errors.require("no_such_module_rmsim", "ray", "python -m rmsim.montecarlo", load=load)
    assert isinstance(caught.value, ImportError) and isinstance(caught.value, rmsim.Error)
    assert str(caught.value) == (
        "python -m rmsim.montecarlo needs no_such_module_rmsim: install it with `pip install 'rmsim[ray]'`")


def test_errors_pickle_whole(tmp_path):
    missing = str(tmp_path / "gone.json")
    with pytest.raises(rmsim.InputNotFound) as caught:
        rmsim.run(missing)
    again = pickle.loads(pickle.dumps(caught.value))
    assert type(again) is rmsim.InputNotFound and str(again) == str(caught.value) and again.filename == missing
