"""Bad input raises ValueError with the message `rmsim` prints for the same input."""

from __future__ import annotations

import json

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
        with pytest.raises(ValueError) as caught:
            rmsim.run(scenario, params, friction)
        assert str(caught.value) == expected
        with pytest.raises(ValueError) as caught:
            rmsim.Simulation(scenario, params, friction)
        assert str(caught.value) == expected


def test_measure_errors_read_as_rmsim_compare_prints_them(tmp_path):
    long = write(tmp_path, "long.json", json.dumps({**json.loads(open(FIG13).read()), "duration": 100000}))
    fine = write(tmp_path, "fine.json", '{"numerics": {"sample_period": 0.0001}}')
    for scenario, params in [(long, fine), ("missing.json", None), (FIG13, write(tmp_path, "p.json", "{\"servo\": 1}"))]:
        expected = cli_error("compare", scenario, *(["--params", params] if params else []))
        with pytest.raises(ValueError) as caught:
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
        with pytest.raises(ValueError) as caught:
            rmsim.sweep(scenario, x, y, log_x=log_x)
        assert str(caught.value) == expected
