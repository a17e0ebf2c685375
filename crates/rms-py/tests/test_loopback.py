"""Nothing the Monte Carlo command starts listens beyond loopback: the command runs as
its own process, and every process under it (Ray's GCS, raylet, agents, workers) is
inspected while it runs."""

from __future__ import annotations

import subprocess
import sys
import time

import psutil

from rmsim._ray import is_loopback


def test_the_monte_carlo_command_listens_on_loopback_only(tmp_path):
    command = [
        sys.executable, "-m", "rmsim.montecarlo", "assets/scenarios/fig13.json",
        "--samples", "120", "--vary", "payload.mass=uniform:0.9:1.1", "--seed", "1",
        "--num-cpus", "2", "--out", str(tmp_path / "mc.csv"),
    ]  # fmt: skip
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seen, listening = set(), set()
    deadline = time.monotonic() + 240
    try:
        while process.poll() is None and time.monotonic() < deadline:
            try:
                tree = psutil.Process(process.pid).children(recursive=True)
            except psutil.NoSuchProcess:
                break
            for p in tree:
                try:
                    seen.add(p.name())
                    for c in p.net_connections(kind="inet"):
                        if c.status == psutil.CONN_LISTEN or (c.type == 2 and not c.raddr):
                            listening.add((p.name(), c.laddr.ip, c.laddr.port))
                except (psutil.NoSuchProcess, psutil.AccessDenied, psutil.ZombieProcess):
                    continue
            time.sleep(0.2)
    finally:
        if process.poll() is None:
            process.kill()
        out, err = process.communicate(timeout=60)
    assert process.returncode == 0, err
    assert "120 runs of fig13" in out
    assert {"gcs_server", "raylet"} <= seen, f"Ray's processes were seen: {seen}"
    assert any(name == "gcs_server" for name, _, _ in listening), listening
    beyond = [s for s in listening if not is_loopback(s[1])]
    assert not beyond, f"listening beyond loopback: {beyond}"
