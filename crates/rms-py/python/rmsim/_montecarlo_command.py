"""Monte Carlo runs and gain sweeps of the simulator on Ray.

Monte Carlo: relative spreads of parameters and gains, every sample a full run of the
scenario measured by the section-5 measures::

    python -m rmsim.montecarlo assets/scenarios/fig13.json --samples 1000 \\
        --vary payload.mass=uniform:0.9:1.1 --vary servo.backlash=normal:1:0.1 \\
        --vary gains.kp_link=uniform:0.8:1.2 --vary controller.mass=uniform:0.8:1.2 \\
        --seed 1 --out mc.csv --hist mc.png

The CSV has the sample number, each varied value (the base value times its factor),
the measures as ``rmsim compare --csv`` writes them, ``stopped`` and ``error`` (inputs the
core refused, such as a value out of its range). ``OUT``'s stem plus ``.inputs.json`` keeps
the base scenario, the parameters, the spreads and the seed: ``python -m rmsim.reproduce``
writes any row's scenario and parameter files for ``rmsim run`` and ``rmsim compare``,
which give the row's numbers to the last digit.

Sweep: the gain grid of ``rmsim sweep`` on Ray, the same CSV byte for byte::

    python -m rmsim.montecarlo assets/scenarios/fig13.json --sweep \\
        --x kp_motor=0.5:8:32 --y kp_link=0.5:10:32 --out sweep.csv

Without ``--address`` (and without ``RAY_ADDRESS``) a local Ray instance is started on
loopback only, with no dashboard and no job submission (``rmsim._ray``); ``--address
HOST:PORT`` (or ``ray://HOST:PORT``, or ``RAY_ADDRESS``) joins a cluster; ``--no-ray`` runs
on this process's threads. The samples run as Ray tasks in batches (``--batch``, by
default about 32 tasks per CPU). The command is a thin layer over :func:`rmsim.montecarlo`
and :func:`rmsim.sweep` (:mod:`rmsim.analysis`), which return the same results as arrays.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from typing import Any, Dict, Optional, Sequence

import numpy as np

from rmsim import _core, _ray, analysis, errors

#: Percentiles printed for each measure.
PERCENTILES = analysis.PERCENTILES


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
    p.add_argument("--x", help="with --sweep: horizontal axis NAME=LO:HI:N (a gain or a model factor)")
    p.add_argument("--y", help="with --sweep: vertical axis NAME=LO:HI:N")
    p.add_argument("--log-x", action="store_true", help="with --sweep: space the x values logarithmically")
    p.add_argument("--log-y", action="store_true", help="with --sweep: space the y values logarithmically")
    p.add_argument(
        "--address",
        help="Ray cluster to join (HOST:PORT of the head node, ray://HOST:PORT of its client server, or auto);"
        " default: RAY_ADDRESS when set, else a local instance",
    )
    p.add_argument("--no-ray", action="store_true", help="run on this process's threads (--num-cpus of them) instead of Ray")
    p.add_argument("--num-cpus", type=int, help="CPUs of the local instance, or threads with --no-ray (default: every core)")
    p.add_argument("--batch", type=int, help="runs per Ray task (default: about 32 tasks per CPU)")
    p.add_argument("--measure", default="peak_uncommanded", help="the measure of the histogram and summary")
    p.add_argument("--hist", help="histogram (PNG) of --measure, drawn by matplotlib (the [plot] extra)")
    return p.parse_args(argv)


def check_args(a: argparse.Namespace) -> None:
    """The combinations the parser cannot check; ``ValueError`` naming the option."""
    if a.measure not in _core.MEASURE_COLUMNS:
        raise ValueError(f"--measure `{a.measure}`: one of {', '.join(_core.MEASURE_COLUMNS)}")
    if a.sweep:
        if not (a.x and a.y):
            raise ValueError("--sweep needs --x and --y (NAME=LO:HI:N)")
        if a.vary or a.samples is not None:
            raise ValueError("--sweep runs the gain grid: leave out --samples and --vary")
    else:
        if a.samples is None or not a.vary:
            raise ValueError("give --samples N and at least one --vary (or --sweep with --x and --y)")
        if not 1 <= a.samples <= 10_000_000:
            raise ValueError(f"--samples {a.samples}: must be in [1, 10000000]")
        if a.x or a.y or a.log_x or a.log_y:
            raise ValueError("--x, --y, --log-x and --log-y go with --sweep")
    if a.no_ray and a.address:
        raise ValueError("--no-ray runs here: leave out --address")
    if a.batch is not None and a.batch < 1:
        raise ValueError(f"--batch {a.batch}: must be at least 1")
    if a.num_cpus is not None and a.num_cpus < 1:
        raise ValueError(f"--num-cpus {a.num_cpus}: must be at least 1")
    for option, path in (("--out", a.out), ("--hist", a.hist)):
        folder = os.path.dirname(os.path.abspath(path)) if path else None
        if folder and not os.path.isdir(folder):
            raise ValueError(f"{option} {path}: no directory {folder}")


def print_percentiles(table: Dict[str, "np.typing.NDArray[np.float64]"], chosen: str) -> None:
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


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Runs the command; the exit status (0, or 1 after printing the error)."""
    a = parse_args(argv)
    ray = not a.no_ray
    try:
        if ray:
            for module in ("ray", "tqdm", "psutil"):
                errors.require(module, "ray", "python -m rmsim.montecarlo", load=False)
        if a.hist:
            errors.require("matplotlib", "plot", "--hist", load=False)
        check_args(a)
        options: Dict[str, Any] = dict(
            ray=ray, address=a.address, threads=a.num_cpus, batch=a.batch, progress=None
        )
        if a.sweep:
            work: Any = analysis.sweep(a.scenario, a.x, a.y, a.log_x, a.log_y, a.params, **options)
            work.to_csv(a.out)
            table = {m: np.asarray(work[m]) for m in work.measures}
            stopped, refused = sum(s is not None for s in work["stopped"]), 0
        else:
            work = analysis.montecarlo(a.scenario, a.vary, a.samples, seed=a.seed, params=a.params, **options)
            if a.seed is None:
                print(f"seed {work.seed} (pass --seed {work.seed} to draw the same samples)")
            work.to_csv(a.out)
            table = dict(work.measures)
            stopped = sum(s is not None for s in work.stopped)
            refused = sum(r is not None for r in work.refused)
    except (ValueError, OSError, _ray.NotLoopbackError, errors.Error) as e:
        print(f"rmsim.montecarlo: {e}", file=sys.stderr)
        return 1
    scenario = json.loads(_core.scenario_json(a.scenario))
    n = len(table[_core.MEASURE_COLUMNS[0]])
    print(
        f"{n} runs of {scenario['name']} ({scenario['duration']:.0f} s each) in {work.seconds:.1f} s on"
        f" {work.where}; {stopped} stopped; {refused} refused; {a.out}"
    )
    print_percentiles(table, a.measure)
    if a.hist:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        values = table[a.measure][np.isfinite(table[a.measure])]
        fig, ax = plt.subplots()
        ax.hist(values, bins=30)
        ax.set_xlabel(a.measure)
        ax.set_ylabel("runs")
        ax.set_title(f"{scenario['name']}: {a.measure} ({values.size} of {n} runs)")
        try:
            fig.savefig(a.hist, dpi=100)
        except (ValueError, OSError) as e:
            print(f"rmsim.montecarlo: {e}", file=sys.stderr)
            return 1
        finally:
            plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
