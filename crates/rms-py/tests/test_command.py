"""`python -m rmsim`: the package's own command writes the files `rmsim` writes, from any
directory, with the bundled scenarios by name; its errors are `rmsim`'s."""

from __future__ import annotations

import json
import subprocess
import sys

from conftest import REPO, cli


def package_command(*args: str, cwd) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "rmsim", *args], cwd=cwd, capture_output=True, text=True, timeout=300)


def test_run_and_compare_write_what_rmsim_writes_from_another_directory(tmp_path):
    params = tmp_path / "params.json"
    params.write_text(json.dumps({"payload": {"mass": 15000.0}}))
    done = package_command("run", "fig13", "--params", str(params), "--csv", str(tmp_path / "py.csv"), cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    done = cli("run", "assets/scenarios/fig13.json", "--params", str(params), "--csv", str(tmp_path / "cli.csv"))
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "py.csv").read_bytes() == (tmp_path / "cli.csv").read_bytes()

    done = package_command("compare", "fig11", "fig14", "--csv", str(tmp_path / "py-m.csv"), cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    done = cli("compare", "assets/scenarios/fig11.json", "assets/scenarios/fig14.json", "--csv", str(tmp_path / "cli-m.csv"))
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "py-m.csv").read_bytes() == (tmp_path / "cli-m.csv").read_bytes()


def test_scenarios_lists_the_bundled_ones_and_errors_read_as_rmsims(tmp_path):
    done = package_command("scenarios", cwd=tmp_path)
    assert done.returncode == 0 and done.stdout.split()[:2] == ["fig11", "fig12"] and len(done.stdout.split()) == 30
    out = str(tmp_path / "never.csv")
    copy = tmp_path / "fig13.json"
    copy.write_text((REPO / "assets/scenarios/fig13.json").read_text())
    for args in (["run", "nope.json", "--csv", out], ["run", str(copy), "--csv", str(copy)]):
        ours = package_command(*args, cwd=REPO)
        theirs = cli(*args)
        assert ours.returncode == 1 and theirs.returncode != 0
        assert ours.stderr.strip() == theirs.stderr.strip().splitlines()[-1]
    assert copy.read_text() == (REPO / "assets/scenarios/fig13.json").read_text()
