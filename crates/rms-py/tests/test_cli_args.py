"""The Monte Carlo command refuses bad arguments before it starts Ray, naming the option."""

from __future__ import annotations

import pytest

from rmsim import _montecarlo_command as montecarlo

FIG13 = "assets/scenarios/fig13.json"


@pytest.mark.parametrize(
    "args, message",
    [
        (["--samples", "4", "--vary", "payload.mass=uniform:0.9:1.1", "--measure", "speed"], "--measure `speed`: one of"),
        (["--samples", "4", "--vary", "payload.mas=uniform:0.9:1.1"], "--vary `payload.mas`: no such field"),
        (["--samples", "4", "--vary", "payload.mass=gauss:1:0.1"], "expected PATH=uniform:LO:HI or PATH=normal:MEAN:SD"),
        (["--samples", "4", "--vary", "payload.mass=uniform:1.1:0.9"], "uniform needs LO <= HI"),
        (["--samples", "4", "--vary", "arm.masses=uniform:0.9:1.1"], "a list: vary one element, e.g. arm.masses[0]"),
        (["--samples", "4", "--vary", "numerics.substeps=uniform:0.9:1.1"], "an integer field"),
        (["--samples", "4"], "at least one --vary"),
        (["--sweep", "--x", "kp_link=1:2:3"], "--sweep needs --x and --y"),
        (["--sweep", "--x", "kp_lnk=1:2:3", "--y", "kp_motor=1:2:3"], "`kp_lnk=1:2:3`: expected NAME=LO:HI:N"),
    ],
)
def test_bad_arguments_are_refused_with_the_option_named(tmp_path, capsys, args, message):
    assert montecarlo.main([FIG13, *args, "--out", str(tmp_path / "x.csv")]) == 1
    assert message in capsys.readouterr().err
    assert not (tmp_path / "x.csv").exists()


def test_gains_of_the_rms_controller_are_refused(tmp_path, capsys):
    args = ["assets/scenarios/fig11.json", "--samples", "2", "--vary", "gains.kp_link=uniform:0.9:1.1"]
    assert montecarlo.main([*args, "--out", str(tmp_path / "x.csv")]) == 1
    assert "uses the rms controller" in capsys.readouterr().err


def test_a_cluster_that_is_not_there_is_named_at_once(tmp_path, capsys):
    import socket

    # A loopback port that nothing listens on (bound, then let go).
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    for address, message in [(f"127.0.0.1:{port}", "nothing answers there"), ("nohost", "expected HOST:PORT")]:
        args = [FIG13, "--samples", "2", "--vary", "payload.mass=uniform:0.9:1.1", "--address", address]
        assert montecarlo.main([*args, "--out", str(tmp_path / "x.csv")]) == 1
        assert message in capsys.readouterr().err
