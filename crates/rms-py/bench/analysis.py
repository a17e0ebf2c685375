"""Benchmark: ``rmsim.sweep`` of an 8 × 8 grid of fig13 and ``rmsim.montecarlo`` of 20
samples, run in this process (threads, no Ray), against the same number of runs of the same
scenario made by the Rust core in-process: ``rmsim sweep`` of the same grid, and of a
20-cell grid for the Monte Carlo (20 runs of 40 s, as the 20 samples are). Then the same two
on a local Ray instance, with Ray's fixed cost (``ray.init`` and the first task, the
workers loading the extension) printed apart.

Run from the repository root, after ``cargo build --release`` and installing the package::

    python crates/rms-py/bench/analysis.py [--repeat 3] [--threads 2]

Prints each wall time, the best of each, and the ratios (target: at most 1.5× the core's).
A report, not a test: timings on a shared machine vary.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import rmsim

SCENARIO = "assets/scenarios/fig13.json"
X, Y = "kp_motor=0.5:8:8", "kp_link=0.5:10:8"
# 20 runs of fig13 for the core, as the 20 Monte Carlo samples are.
MC_X, MC_Y = "kp_link=2:3:20", "kp_motor=4:4:1"
VARY = {"payload.mass": "uniform:0.9:1.1", "servo.backlash": "normal:1:0.1"}
TARGET = 1.5


def core(rmsim_bin: str, x: str, y: str, threads: int) -> float:
    """Wall time of one ``rmsim sweep`` in s (its process's start included)."""
    env = {**os.environ, "RAYON_NUM_THREADS": str(threads)}
    with tempfile.TemporaryDirectory() as d:
        began = time.perf_counter()
        subprocess.run(
            [rmsim_bin, "sweep", SCENARIO, "--x", x, "--y", y, "--csv", os.path.join(d, "s.csv")],
            check=True,
            env=env,
            stdout=subprocess.DEVNULL,
        )
        return time.perf_counter() - began


def timed(call) -> float:
    began = time.perf_counter()
    call()
    return time.perf_counter() - began


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    p.add_argument("--rmsim", default="target/release/rmsim")
    a = p.parse_args()
    rows = {"sweep 8×8": [], "core sweep 8×8": [], "montecarlo 20": [], "core 20 runs": []}
    for _ in range(a.repeat):
        rows["core sweep 8×8"].append(core(a.rmsim, X, Y, a.threads))
        rows["sweep 8×8"].append(timed(lambda: rmsim.sweep(SCENARIO, X, Y, threads=a.threads, ray=False)))
        rows["core 20 runs"].append(core(a.rmsim, MC_X, MC_Y, a.threads))
        rows["montecarlo 20"].append(
            timed(lambda: rmsim.montecarlo(SCENARIO, VARY, 20, seed=1, threads=a.threads, ray=False))
        )
    for name, times in rows.items():
        print(f"{name:<16} best {min(times):7.3f} s   ({', '.join(f'{t:.3f}' for t in times)})")
    for ours, theirs in (("sweep 8×8", "core sweep 8×8"), ("montecarlo 20", "core 20 runs")):
        ratio = min(rows[ours]) / min(rows[theirs])
        print(f"{ours} / {theirs}: {ratio:.2f}× (target ≤ {TARGET}×)")
    from rmsim import _ray

    began = time.perf_counter()
    _ray.start_local(a.threads)
    import ray

    from rmsim import _tasks

    ray.get(ray.remote(_tasks.warm).remote())
    fixed = time.perf_counter() - began
    try:
        on_ray = [timed(lambda: rmsim.sweep(SCENARIO, X, Y, ray=True)) for _ in range(a.repeat)]
        mc_ray = [timed(lambda: rmsim.montecarlo(SCENARIO, VARY, 20, seed=1, ray=True)) for _ in range(a.repeat)]
    finally:
        ray.shutdown()
    print(f"Ray's fixed cost (ray.init and a first task): {fixed:.2f} s")
    print(f"sweep 8×8 on Ray best {min(on_ray):.3f} s ({min(on_ray) / min(rows['core sweep 8×8']):.2f}× the core's)")
    print(f"montecarlo 20 on Ray best {min(mc_ray):.3f} s ({min(mc_ray) / min(rows['core 20 runs']):.2f}× the core's)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
