"""Monte Carlo and the sweep on a real local Ray instance (two CPUs, loopback only),
started here by the same function the command uses: samples are reproducible from their
seed, any row reproduces with `rmsim compare` and `rmsim run` to the last digit, and
`--sweep` writes `rmsim sweep`'s CSV byte for byte."""

from __future__ import annotations

import csv
import json

import pytest

import rmsim
from conftest import assert_same_bits, cli, read_csv_columns
from rmsim import _montecarlo_command as montecarlo
from rmsim import reproduce

FIG13 = "assets/scenarios/fig13.json"
VARY = [
    "--vary", "payload.mass=uniform:0.9:1.1",
    "--vary", "servo.backlash=normal:1:0.1",
    "--vary", "arm.masses[2]=uniform:0.5:1.5",
    "--vary", "gains.kp_link=uniform:0.8:1.2",
]  # fmt: skip


def rows(path) -> list:
    """The CSV's rows as dicts; every row has a field for every column."""
    with open(path, newline="") as f:
        table = list(csv.reader(f))
    assert all(len(r) == len(table[0]) for r in table), "a row with a missing or extra field"
    return [dict(zip(table[0], r)) for r in table[1:]]


def test_monte_carlo_samples_the_spreads_reproducibly(local_ray, tmp_path, capsys):
    out, again, other = tmp_path / "mc.csv", tmp_path / "again.csv", tmp_path / "other.csv"
    args = [FIG13, "--samples", "12", *VARY, "--out"]
    assert montecarlo.main([*args, str(out), "--seed", "7", "--hist", str(tmp_path / "mc.png")]) == 0
    printed = capsys.readouterr().out
    assert "12 runs of fig13" in printed and "* peak_uncommanded" in printed
    table = rows(out)
    assert [r["sample"] for r in table] == [str(k) for k in range(12)]
    base_mass = json.loads(rmsim._core.params_json(None))["payload"]["mass"]
    masses = [float(r["payload.mass"]) for r in table]
    assert all(0.9 * base_mass <= m <= 1.1 * base_mass for m in masses) and len(set(masses)) == 12
    kp = rmsim._core.scenario_gains(FIG13)["kp_link"]
    assert all(0.8 * kp <= float(r["gains.kp_link"]) <= 1.2 * kp for r in table)
    assert all(r["peak_uncommanded"] and not r["error"] for r in table)
    assert len({r["peak_uncommanded"] for r in table}) == 12, "each sample's run differs"
    assert (tmp_path / "mc.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert montecarlo.main([*args, str(again), "--seed", "7"]) == 0
    assert again.read_text() == out.read_text()
    assert montecarlo.main([*args, str(other), "--seed", "8"]) == 0
    assert other.read_text() != out.read_text()


def test_a_row_reproduces_with_rmsim_compare_and_rmsim_run(local_ray, tmp_path):
    out = tmp_path / "mc.csv"
    assert montecarlo.main([FIG13, "--samples", "6", *VARY, "--seed", "11", "--out", str(out)]) == 0
    row = rows(out)[4]
    case = tmp_path / "case4"
    assert reproduce.main([str(out), "4", str(case)]) == 0
    scenario, params = str(case / "scenario.json"), str(case / "params.json")
    done = cli("compare", scenario, "--params", params, "--csv", str(case / "measures.csv"))
    assert done.returncode == 0, done.stderr
    theirs = rows(case / "measures.csv")[0]
    for name in [*rmsim.MEASURE_COLUMNS, "stopped"]:
        assert theirs[name] == row[name], name
    assert json.loads((case / "params.json").read_text())["payload"]["mass"] == float(row["payload.mass"])
    done = cli("run", scenario, "--params", params, "--csv", str(case / "run.csv"))
    assert done.returncode == 0, done.stderr
    assert_same_bits(rmsim.run(scenario, params), read_csv_columns(case / "run.csv"))


def test_refused_samples_are_rows_with_their_error(local_ray, tmp_path):
    out = tmp_path / "wide.csv"
    # A factor up to 100 puts eta_f (at most 1) out of range in most samples.
    assert montecarlo.main([FIG13, "--samples", "8", "--vary", "servo.eta_f=uniform:0.5:100", "--seed", "1", "--out", str(out)]) == 0
    table = rows(out)
    refused = [r for r in table if r["error"]]
    assert refused and all("servo.eta_f" in r["error"] and not r["peak_uncommanded"] for r in refused)
    assert all(r["peak_uncommanded"] for r in table if not r["error"])


def test_sweep_on_ray_writes_rmsim_sweeps_csv(local_ray, tmp_path):
    x, y = "kp_motor=0.5:8:4", "kp_link=0.5:10:3"
    assert montecarlo.main([FIG13, "--sweep", "--x", x, "--y", y, "--batch", "5", "--out", str(tmp_path / "ray.csv")]) == 0
    done = cli("sweep", FIG13, "--x", x, "--y", y, "--csv", str(tmp_path / "cli.csv"))
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "ray.csv").read_bytes() == (tmp_path / "cli.csv").read_bytes()


def test_the_local_instance_listens_on_loopback_only(local_ray):
    import psutil

    names, addresses = set(), set()
    me = psutil.Process()
    for p in [me, *me.children(recursive=True)]:
        names.add(p.name())
        for c in p.net_connections(kind="inet"):
            if c.status == psutil.CONN_LISTEN or (c.type == 2 and not c.raddr):
                addresses.add(c.laddr.ip)
    assert {"gcs_server", "raylet"} <= names, names
    assert addresses, "Ray's servers listen somewhere"
    assert all(ip in ("127.0.0.1", "::1", "::ffff:127.0.0.1") for ip in addresses), addresses
