"""Benchmark: the README's 32×32 sweep of fig13 (1024 runs of 40 s) through
``python -m rmsim.montecarlo --sweep`` on a local Ray instance against ``rmsim sweep``
(rayon), on the same cores. Ray's start-up (``ray.init`` and the workers loading the
extension) is left out; everything else the command does is timed (building the grid,
shipping it, the tasks, the CSV). Both CSVs must be equal byte for byte.

Run from the repository root, after ``cargo build --release`` and installing the package::

    python crates/rms-py/bench/sweep_ray.py [--repeat 3] [--num-cpus 2] [--batch N]

Prints each wall time, the best of each and their ratio (target: Ray within 1.5× of
``rmsim sweep``), and the ratio of each back-to-back pair (steadier on a busy machine). A
report, not a test: timings on a shared machine vary.
"""

from __future__ import annotations

import argparse
import contextlib
import filecmp
import io
import os
import subprocess
import sys
import tempfile
import time

SCENARIO = "assets/scenarios/fig13.json"
X, Y = "kp_motor=0.5:8:32", "kp_link=0.5:10:32"
TARGET = 1.5


def time_rmsim(rmsim: str, csv: str, threads: int) -> float:
    """Wall time of one ``rmsim sweep`` of the grid in s."""
    env = {**os.environ, "RAYON_NUM_THREADS": str(threads)}
    began = time.perf_counter()
    subprocess.run([rmsim, "sweep", SCENARIO, "--x", X, "--y", Y, "--csv", csv], check=True, env=env, stdout=subprocess.DEVNULL)
    return time.perf_counter() - began


def time_ray(csv: str, batch: int | None) -> float:
    """Wall time of one ``--sweep`` of the grid through the command's own ``main`` on the
    running Ray instance, in s."""
    from rmsim import _montecarlo_command as montecarlo

    args = [SCENARIO, "--sweep", "--x", X, "--y", Y, "--out", csv]
    args += ["--batch", str(batch)] if batch else []
    printed = io.StringIO()
    began = time.perf_counter()
    with contextlib.redirect_stdout(printed):
        status = montecarlo.main(args)
    seconds = time.perf_counter() - began
    if status != 0:
        raise SystemExit(f"the Ray sweep failed: {printed.getvalue()}")
    return seconds


def main() -> int:
    """Runs both, alternating, and prints the comparison."""
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--rmsim", default="target/release/rmsim")
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--num-cpus", type=int, default=os.cpu_count() or 1)
    p.add_argument("--batch", type=int, help="cells per Ray task (default: the command's)")
    a = p.parse_args()
    if not os.path.exists(a.rmsim):
        raise SystemExit(f"{a.rmsim} is missing: run `cargo build --release` first")
    from rmsim import _ray, _tasks

    began = time.perf_counter()
    _ray.start_local(a.num_cpus)
    import ray

    warm = ray.remote(num_cpus=1)(_tasks.warm)
    ray.get([warm.remote() for _ in range(4 * a.num_cpus)])
    print(f"Ray start-up (not timed below): {time.perf_counter() - began:.1f} s, {a.num_cpus} CPUs")
    cli_times, ray_times = [], []
    with tempfile.TemporaryDirectory() as tmp:
        cli_csv, ray_csv = os.path.join(tmp, "cli.csv"), os.path.join(tmp, "ray.csv")
        try:
            for _ in range(a.repeat):
                cli_times.append(time_rmsim(a.rmsim, cli_csv, a.num_cpus))
                ray_times.append(time_ray(ray_csv, a.batch))
        finally:
            ray.shutdown()
        same = filecmp.cmp(cli_csv, ray_csv, shallow=False)
    best_cli, best_ray = min(cli_times), min(ray_times)
    print(f"rmsim sweep (rayon, {a.num_cpus} threads): " + ", ".join(f"{t:.2f}" for t in cli_times) + " s")
    print(f"--sweep on local Ray ({a.num_cpus} CPUs):   " + ", ".join(f"{t:.2f}" for t in ray_times) + " s")
    ratio = best_ray / best_cli
    verdict = "met" if ratio <= TARGET else "NOT met"
    print(f"best: {best_cli:.2f} s against {best_ray:.2f} s: Ray takes {ratio:.2f}× (target ≤ {TARGET}×: {verdict})")
    pairs = sorted(r / c for r, c in zip(ray_times, cli_times))
    print(f"each pair run back to back, Ray over rmsim: {', '.join(f'{q:.2f}' for q in pairs)}× (median {pairs[len(pairs) // 2]:.2f}×)")
    print(f"CSVs {'identical' if same else 'DIFFER'}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
