"""Monte Carlo runs and gain sweeps of the simulator on Ray.

Monte Carlo: relative spreads of parameters and gains, every sample a full run of the
scenario measured by the section-5 measures::

    python -m rmsim.montecarlo assets/scenarios/fig13.json --samples 1000 \\
        --vary payload.mass=uniform:0.9:1.1 --vary servo.backlash=normal:1:0.1 \\
        --vary gains.kp_link=uniform:0.8:1.2 --seed 1 --out mc.csv --hist mc.png

The CSV has the sample number, each varied value (the base value times its factor),
the measures as ``rmsim compare --csv`` writes them, ``stopped`` and ``error`` (inputs the
core refused, such as a value out of its range). ``OUT``'s stem plus ``.inputs.json`` keeps
the base scenario, the parameters, the spreads and the seed: ``python -m rmsim.reproduce``
writes any row's scenario and parameter files for ``rmsim run`` and ``rmsim compare``,
which give the row's numbers to the last digit.

Sweep: the gain grid of ``rmsim sweep`` on Ray, the same CSV byte for byte::

    python -m rmsim.montecarlo assets/scenarios/fig13.json --sweep \\
        --x kp_motor=0.5:8:32 --y kp_link=0.5:10:32 --out sweep.csv

Without ``--address`` a local Ray instance is started on loopback only, with no dashboard
and no job submission (``rmsim._ray``); ``--address HOST:PORT`` joins a cluster. The
samples run as Ray tasks in batches (``--batch``, by default about 32 tasks per CPU).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import random
import sys
import time
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from rmsim import _core, _ray, _tasks, errors, spread

#: Percentiles printed for each measure.
PERCENTILES = (5, 50, 95)


def parse_args(argv: Optional[Sequence[str]]) -> argparse.Namespace:
    """The command line."""
    p = argparse.ArgumentParser(
        prog="python -m rmsim.montecarlo",
        description="Monte Carlo spreads of parameters and gains, or the gain grid of `rmsim sweep`, on Ray.",
    )
    p.add_argument("scenario", help="scenario file (JSON), e.g. assets/scenarios/fig13.json")
    p.add_argument("--params", help="parameter file (JSON); missing fields keep the report's values")
    p.add_argument("--out", required=True, help="output CSV")
    p.add_argument("--samples", type=int, help="number of Monte Carlo samples")
    p.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="PATH=DIST:A:B",
        help="a relative spread: PATH=uniform:LO:HI or PATH=normal:MEAN:SD of the factor on the base value;"
        " PATH a parameter (payload.mass, servo.backlash, arm.masses[1]) or a gain (gains.kp_link); repeatable",
    )
    p.add_argument("--seed", type=int, help="seed of the samples (default: a fresh one, printed)")
    p.add_argument("--sweep", action="store_true", help="run the gain grid of `rmsim sweep` instead")
    p.add_argument("--x", help="with --sweep: horizontal axis GAIN=LO:HI:N")
    p.add_argument("--y", help="with --sweep: vertical axis GAIN=LO:HI:N")
    p.add_argument("--log-x", action="store_true", help="with --sweep: space the x values logarithmically")
    p.add_argument("--log-y", action="store_true", help="with --sweep: space the y values logarithmically")
    p.add_argument("--address", help="Ray cluster to join (HOST:PORT of the head node); default: a local instance")
    p.add_argument("--num-cpus", type=int, help="CPUs of the local instance (default: every core)")
    p.add_argument("--batch", type=int, help="runs per Ray task (default: about 32 tasks per CPU)")
    p.add_argument("--measure", default="peak_uncommanded", help="the measure of the histogram and summary")
    p.add_argument("--hist", help="histogram (PNG) of --measure")
    return p.parse_args(argv)


def check_args(a: argparse.Namespace) -> None:
    """The combinations the parser cannot check; ``ValueError`` naming the option."""
    if a.measure not in _core.MEASURE_COLUMNS:
        raise ValueError(f"--measure `{a.measure}`: one of {', '.join(_core.MEASURE_COLUMNS)}")
    if a.sweep:
        if not (a.x and a.y):
            raise ValueError("--sweep needs --x and --y (GAIN=LO:HI:N)")
        if a.vary or a.samples is not None:
            raise ValueError("--sweep runs the gain grid: leave out --samples and --vary")
    else:
        if a.samples is None or not a.vary:
            raise ValueError("give --samples N and at least one --vary (or --sweep with --x and --y)")
        if not 1 <= a.samples <= 10_000_000:
            raise ValueError(f"--samples {a.samples}: must be in [1, 10000000]")
        if a.x or a.y or a.log_x or a.log_y:
            raise ValueError("--x, --y, --log-x and --log-y go with --sweep")
    if a.batch is not None and a.batch < 1:
        raise ValueError(f"--batch {a.batch}: must be at least 1")
    if a.num_cpus is not None and a.num_cpus < 1:
        raise ValueError(f"--num-cpus {a.num_cpus}: must be at least 1")
    for option, path in (("--out", a.out), ("--hist", a.hist)):
        folder = os.path.dirname(os.path.abspath(path)) if path else None
        if folder and not os.path.isdir(folder):
            raise ValueError(f"{option} {path}: no directory {folder}")


def inputs_path(out: str) -> str:
    """Where the inputs of a Monte Carlo run are kept beside its CSV: ``OUT``'s stem plus
    ``.inputs.json``."""
    return os.path.splitext(out)[0] + ".inputs.json"


class MonteCarlo:
    """The samples of a Monte Carlo run, built and checked before Ray starts."""

    def __init__(self, a: argparse.Namespace):
        self.spreads = [spread.Spread.parse(v) for v in a.vary]
        paths = [s.path for s in self.spreads]
        if len(set(paths)) != len(paths):
            raise ValueError("--vary: each path once")
        self.paths = paths
        self.scenario: Dict[str, Any] = json.loads(_core.scenario_json(a.scenario))
        self.params: Dict[str, Any] = json.loads(_core.params_json(a.params))
        if any(p.startswith(spread.GAINS_PREFIX) for p in paths):
            if self.scenario["controller"] != "modified":
                raise ValueError(
                    f"{a.scenario}: gains.* are the modified controller's gains, and this scenario uses the"
                    f" {self.scenario['controller']} controller"
                )
            self.scenario["gains"] = _core.scenario_gains(a.scenario)
        bases = spread.base_values(self.spreads, self.scenario, self.params)
        self.seed = a.seed if a.seed is not None else random.SystemRandom().randrange(2**32)
        self.values = spread.samples(self.spreads, bases, a.samples, self.seed)

    def header(self) -> str:
        """The CSV header."""
        return ",".join(["sample", *self.paths, *_core.MEASURE_COLUMNS, "stopped", "error"])

    def inputs(self, a: argparse.Namespace) -> Dict[str, Any]:
        """What reproduces every row: base scenario and parameters, spreads, seed."""
        return {
            "scenario": self.scenario,
            "params": self.params,
            "paths": self.paths,
            "vary": list(a.vary),
            "seed": self.seed,
            "samples": len(self.values),
        }


def batches(n: int, size: int) -> List[List[int]]:
    """``range(n)`` in consecutive batches of ``size``."""
    return [list(range(i, min(i + size, n))) for i in range(0, n, size)]


def default_batch(n: int, cpus: int) -> int:
    """About 32 tasks per CPU: enough that no CPU idles long at the end, few enough that
    Ray's per-task cost stays small."""
    return max(1, math.ceil(n / (32 * max(1, cpus))))


def gather(futures: list, total: int, label: str) -> list:
    """Waits for every future, one at a time as each finishes (a bounded loop: one round
    per future), with a progress bar on a terminal; the results of all, concatenated."""
    import ray
    from tqdm import tqdm

    out: list = []
    pending = list(futures)
    with tqdm(total=total, unit=label, disable=not sys.stderr.isatty(), file=sys.stderr) as bar:
        for _ in range(len(futures)):
            ready, pending = ray.wait(pending, num_returns=1)
            part = ray.get(ready[0])
            out.extend(part)
            bar.update(len(part))
    return out


def quoted(message: str) -> str:
    """A message as one CSV field, as the core writes `stopped`."""
    return '"' + message.replace('"', "'") + '"' if message else ""


def run_monte_carlo(a: argparse.Namespace, mc: MonteCarlo, cpus: int) -> Tuple[List[str], float, int]:
    """Runs the samples on Ray; the CSV rows in sample order, the seconds it took and the
    number of tasks."""
    import ray

    task = ray.remote(num_cpus=1)(_tasks.measure_samples)
    scenario, params = ray.put(mc.scenario), ray.put(mc.params)
    size = a.batch or default_batch(len(mc.values), cpus)
    began = time.perf_counter()
    futures = [
        task.remote(scenario, params, mc.paths, [(k, mc.values[k]) for k in ks])
        for ks in batches(len(mc.values), size)
    ]
    results = sorted(gather(futures, len(mc.values), "runs"))
    seconds = time.perf_counter() - began
    rows = [
        ",".join([str(k), *(repr(v) for v in mc.values[k]), fields, quoted(error)]) for k, fields, error in results
    ]
    return rows, seconds, len(futures)


def run_sweep(a: argparse.Namespace, grid: _core.Grid, cpus: int) -> Tuple[List[str], float, int]:
    """Runs the grid's cells on Ray; the CSV rows in cell order, the seconds it took and
    the number of tasks."""
    import ray

    task = ray.remote(num_cpus=1)(_tasks.sweep_cells)
    grid_json = ray.put(grid.to_json())
    size = a.batch or default_batch(len(grid), cpus)
    began = time.perf_counter()
    futures = [task.remote(grid_json, ks) for ks in batches(len(grid), size)]
    results = sorted(gather(futures, len(grid), "runs"))
    seconds = time.perf_counter() - began
    return [row for _, row in results], seconds, len(futures)


def measure_table(header: str, rows: List[str]) -> Dict[str, np.ndarray]:
    """Each measure column of the CSV rows as floats (``nan`` where empty)."""
    names = header.split(",")
    table = list(csv.reader(rows))
    return {
        m: np.array([float(r[names.index(m)]) if r[names.index(m)] else np.nan for r in table])
        for m in _core.MEASURE_COLUMNS
    }


def print_percentiles(table: Dict[str, np.ndarray], chosen: str) -> None:
    """The percentiles of every measure over the runs that have it; the chosen one
    marked."""
    head = "".join(f"{'p' + str(q):>12}" for q in PERCENTILES)
    print(f"  {'measure':<24}{'runs':>6}{head}{'min':>12}{'max':>12}")
    for name, v in table.items():
        v = v[np.isfinite(v)]
        mark = "*" if name == chosen else " "
        if v.size == 0:
            print(f"{mark} {name:<24}{0:>6}  (no value)")
            continue
        ps = "".join(f"{p:>12.4e}" for p in np.percentile(v, PERCENTILES))
        print(f"{mark} {name:<24}{v.size:>6}{ps}{v.min():>12.4e}{v.max():>12.4e}")


def start_ray(a: argparse.Namespace) -> Tuple[bool, int]:
    """Starts or joins Ray unless this process is already connected; whether it was
    started here (and so is to be shut down here) and the cluster's CPUs. Ray is imported
    only after the local instance's environment is set (``rmsim._ray.start_local``)."""
    loaded = sys.modules.get("ray")
    started = False
    if loaded is None or not loaded.is_initialized():
        if a.address:
            _ray.connect(a.address)
        else:
            _ray.start_local(a.num_cpus or os.cpu_count() or 1)
        started = True
    import ray

    return started, int(ray.cluster_resources().get("CPU", 1))


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Runs the command; the exit status (0, or 1 after printing the error)."""
    a = parse_args(argv)
    try:
        for module in ("ray", "tqdm", "psutil"):
            errors.require(module, "ray", "python -m rmsim.montecarlo", load=False)
        check_args(a)
        if a.sweep:
            work: Any = _core.Grid(a.scenario, a.x, a.y, a.log_x, a.log_y, a.params)
            header = work.header
        else:
            work = MonteCarlo(a)
            header = work.header()
            if a.seed is None:
                print(f"seed {work.seed} (pass --seed {work.seed} to draw the same samples)")
        started, cpus = start_ray(a)
    except (ValueError, ConnectionError, _ray.NotLoopbackError, errors.Error) as e:
        print(f"rmsim.montecarlo: {e}", file=sys.stderr)
        return 1
    import ray

    try:
        if a.sweep:
            rows, seconds, tasks = run_sweep(a, work, cpus)
        else:
            rows, seconds, tasks = run_monte_carlo(a, work, cpus)
    finally:
        if started:
            ray.shutdown()
    try:
        with open(a.out, "w", newline="") as f:
            f.write(header + "\n" + "".join(r + "\n" for r in rows))
        if not a.sweep:
            with open(inputs_path(a.out), "w") as f:
                json.dump(work.inputs(a), f, indent=1)
                f.write("\n")
    except OSError as e:
        print(f"rmsim.montecarlo: cannot write {a.out}: {e}", file=sys.stderr)
        return 1
    scenario = json.loads(_core.scenario_json(a.scenario))
    table = measure_table(header, rows)
    stopped = sum(1 for r in csv.reader(rows) if r[header.split(",").index("stopped")])
    refused = 0 if a.sweep else sum(1 for r in csv.reader(rows) if r[-1])
    print(
        f"{len(rows)} runs of {scenario['name']} ({scenario['duration']:.0f} s each) in {seconds:.1f} s on Ray"
        f" ({cpus} CPUs, {tasks} tasks); {stopped} stopped; {refused} refused; {a.out}"
    )
    print_percentiles(table, a.measure)
    if a.hist:
        values = table[a.measure]
        try:
            _core.histogram_png(a.hist, list(values), f"{scenario['name']}: {a.measure}", a.measure, 30)
        except (ValueError, OSError) as e:
            print(f"rmsim.montecarlo: {e}", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
