"""Monte Carlo spreads and gain sweeps as arrays, for a notebook or a script::

    import rmsim
    mc = rmsim.montecarlo("fig13", {"payload.mass": "uniform:0.9:1.1"}, samples=200, seed=1)
    mc.measures["peak_uncommanded"]            # (200,) float64, nan where a run has none
    mc.hist("peak_uncommanded")                # matplotlib (the [plot] extra)
    sw = rmsim.sweep("fig13", x="kp_motor=0.5:8:8", y="kp_link=0.5:10:8")
    sw.grid("peak_uncommanded")                # (8, 8): row j is y value j, column i x value i
    sw.heatmap("peak_uncommanded")

Both run in this process on every core by default (the core releases the GIL while it
runs), and on Ray when asked (``ray=True``), when given an ``address`` (``HOST:PORT`` of a
head node, ``auto``, or a ``ray://HOST:PORT`` client address) or when ``RAY_ADDRESS`` is set
(``ray=False`` keeps them here regardless). On Ray, the package travels to the cluster's
workers with ``runtime_env`` when the caller gives one (Ray's own argument, e.g.
``{"py_modules": [rmsim.analysis.package_dir()]}``); without one every node must have
rmsim installed. A local Ray instance is confined to loopback (:mod:`rmsim._ray`).

A Monte Carlo's factors come from NumPy's ``Generator`` (``numpy.random.default_rng(seed)``
or a ``Generator`` given as ``seed``): a uniform factor ``lo + (hi - lo) * rng.random()``, a
normal one ``mean + sd * rng.standard_normal()``, sample by sample and spread by spread in
order. The values drawn are kept with the results (:attr:`MonteCarlo.values`, and the
CSV), so a row is reproduced from them, not from the seed.

Progress shows with ``tqdm.auto`` (a widget in a notebook, a bar on a terminal) when tqdm
is installed and ``progress`` is not ``False``; by default it shows in a notebook and on a
terminal only.
"""

from __future__ import annotations

import copy
import json
import math
import numbers
import os
import sys
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from contextlib import contextmanager
from typing import Any, Callable, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from rmsim import _core, _ray, _tasks, errors, scenarios, spread

Source = Union[str, "os.PathLike[str]", Dict[str, Any]]
#: ``vary``: ``["PATH=uniform:LO:HI", ...]`` or ``{"PATH": "uniform:LO:HI" or ("normal", MEAN, SD)}``.
Vary = Union[Sequence[str], Mapping[str, Union[str, Tuple[str, float, float]]]]
Seed = Union[None, int, np.random.Generator]

#: Percentiles of :meth:`MonteCarlo.percentiles` by default.
PERCENTILES = (5, 50, 95)


def package_dir() -> str:
    """The directory of the installed ``rmsim`` package (with its compiled core), for Ray's
    ``runtime_env={"py_modules": [package_dir()]}``: the cluster's workers then import this
    copy. The core is built for this machine's platform (abi3, Python 3.9 or later): the
    nodes must share it."""
    return os.path.dirname(os.path.abspath(__file__))


def _array(values: Any) -> npt.NDArray[np.float64]:
    out = np.asarray(values, dtype=np.float64)
    out.setflags(write=False)
    return out


def _field(text: str) -> float:
    return float(text) if text else math.nan


def _split_row(row: str) -> List[str]:
    """A CSV row as the core writes it: numbers, and a last field that may be quoted."""
    head, sep, quoted = row.partition('"')
    fields = head.split(",")
    if sep:
        fields[-1] = quoted.rstrip('"')
    return fields


# ---------------------------------------------------------------------------------------
# Where the runs go: threads here, or Ray.


def _ray_address(ray: Optional[bool], address: Optional[str]) -> Tuple[bool, Optional[str]]:
    """Whether to use Ray, and the address to join (``None``: a local instance)."""
    if address and ray is False:
        raise errors.InputError("ray=False with an address: give one or the other")
    env = os.environ.get("RAY_ADDRESS") or None
    if ray is False:
        return False, None
    if address or ray or env:
        return True, address or env
    return False, None


@contextmanager
def _ray_session(address: Optional[str], threads: Optional[int], runtime_env: Optional[Dict[str, Any]]) -> Iterator[int]:
    """Ray for the duration of a block: this process's connection when it has one (kept),
    else the cluster at ``address`` or a local instance on loopback (shut down after); the
    cluster's CPUs."""
    for module in ("ray", "psutil"):
        errors.require(module, "ray", "Ray runs", load=False)
    loaded = sys.modules.get("ray")
    started = False
    if loaded is None or not loaded.is_initialized():
        if address:
            _ray.connect(address, runtime_env=runtime_env)
        else:
            _ray.start_local(threads or os.cpu_count() or 1, runtime_env=runtime_env)
        started = True
    import ray

    try:
        yield int(ray.cluster_resources().get("CPU", 1))
    finally:
        if started:
            ray.shutdown()


def _bar(total: int, progress: Optional[bool]) -> Any:
    """A ``tqdm.auto`` bar of ``total`` runs, or ``None``: off when ``progress`` is false, when
    tqdm is missing, and by default outside a notebook and a terminal."""
    if progress is False:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        if progress:
            raise errors.MissingDependency("progress=True needs tqdm: install it with `pip install 'rmsim[ray]'`") from None
        return None
    if progress is None and not (sys.stderr.isatty() or "ipykernel" in sys.modules):
        return None
    return tqdm(total=total, unit="runs")


def _batches(n: int, size: int) -> List[List[int]]:
    return [list(range(i, min(i + size, n))) for i in range(0, n, size)]


def _run_batches(
    task: Callable[..., List[Any]],
    args: Tuple[Any, ...],
    n: int,
    *,
    ray: Optional[bool],
    address: Optional[str],
    runtime_env: Optional[Dict[str, Any]],
    threads: Optional[int],
    batch: Optional[int],
    progress: Optional[bool],
) -> Tuple[List[Any], str, float]:
    """Runs ``task(*args, batch)`` over ``range(n)`` in batches (a function of
    :mod:`rmsim._tasks`, which Ray's workers import by name), here on threads or as Ray
    tasks; the results of every batch concatenated in batch order, where they ran, and the
    seconds the runs took (Ray's start left out)."""
    use_ray, at = _ray_address(ray, address)
    if threads is not None and threads < 1:
        raise errors.InputError(f"threads={threads}: must be at least 1")
    if batch is not None and batch < 1:
        raise errors.InputError(f"batch={batch}: must be at least 1")
    bar = _bar(n, progress)
    try:
        if use_ray:
            with _ray_session(at, threads, runtime_env) as cpus:
                import ray as ray_module

                remote = ray_module.remote(num_cpus=1)(task)
                if runtime_env is not None:
                    # Also when this process was connected before: the tasks carry it.
                    remote = remote.options(runtime_env=runtime_env)
                shared = [ray_module.put(a) for a in args]
                size = batch or max(1, math.ceil(n / (32 * cpus)))
                began = time.perf_counter()
                parts = _batches(n, size)
                futures = {remote.remote(*shared, ks): i for i, ks in enumerate(parts)}
                done: Dict[int, List[Any]] = {}
                pending = list(futures)
                while pending:
                    ready, pending = ray_module.wait(pending, num_returns=1)
                    done[futures[ready[0]]] = ray_module.get(ready[0])
                    if bar is not None:
                        bar.update(len(done[futures[ready[0]]]))
                gcs = ray_module.get_runtime_context().gcs_address
                where = f"Ray ({cpus} CPUs, {len(parts)} tasks, {gcs})"
        else:
            workers = threads or os.cpu_count() or 1
            size = batch or max(1, min(16, math.ceil(n / (4 * workers))))
            parts = _batches(n, size)
            began = time.perf_counter()
            done = {}
            pool = ThreadPoolExecutor(max_workers=workers)
            try:
                futures_here = {pool.submit(task, *args, ks): i for i, ks in enumerate(parts)}
                for f in as_completed(futures_here):
                    done[futures_here[f]] = f.result()
                    if bar is not None:
                        bar.update(len(done[futures_here[f]]))
            finally:
                # An error or an interrupt drops the batches not started yet.
                pool.shutdown(wait=True, cancel_futures=True)
            where = f"this process ({workers} threads)"
        seconds = time.perf_counter() - began
    finally:
        if bar is not None:
            bar.close()
    return [r for i in range(len(done)) for r in done[i]], where, seconds


# ---------------------------------------------------------------------------------------
# Sweeps.


class Sweep(Mapping[str, Any]):
    """A gain sweep's results: each measure as an ``ny × nx`` grid (:meth:`grid`; row ``j``
    is the y gain's value ``j``, column ``i`` the x gain's value ``i``), and as a mapping the
    flat columns of ``rmsim sweep``'s CSV in cell order (x fastest): the two gains and the
    measures as float64 arrays (``nan`` where a run never settles), ``stopped`` as a list of
    the stop reasons (``None`` for a run that reached its end)."""

    def __init__(self, grid: _core.Grid, rows: Sequence[str], where: str = "", seconds: float = math.nan):
        self.x_gain: str = grid.x_gain
        self.y_gain: str = grid.y_gain
        #: The x gain's values (nx,) and the y gain's (ny,), in the gain's unit (1/s² for kp_*, 1/s for kv_*).
        self.x = _array(grid.x_values)
        self.y = _array(grid.y_values)
        self.header: str = grid.header
        #: The CSV rows as ``rmsim sweep`` writes them, in cell order.
        self.rows: Tuple[str, ...] = tuple(rows)
        #: Where the runs ran, and the seconds they took (Ray's start left out).
        self.where, self.seconds = where, seconds
        names = self.header.split(",")
        table = [_split_row(r) for r in self.rows]
        self._columns: Dict[str, Any] = {
            name: _array([_field(r[i]) for r in table]) for i, name in enumerate(names[:-1])
        }
        self._columns["stopped"] = [r[-1] or None for r in table]

    def __getitem__(self, name: str) -> Any:
        return self._columns[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._columns)

    def __len__(self) -> int:
        return len(self._columns)

    @property
    def shape(self) -> Tuple[int, int]:
        """``(ny, nx)``."""
        return (len(self.y), len(self.x))

    @property
    def measures(self) -> List[str]:
        """The measures of each cell, in the CSV's order."""
        return list(self.header.split(",")[2:-1])

    def grid(self, measure: str) -> npt.NDArray[np.float64]:
        """``measure`` over the grid, ``(ny, nx)``."""
        if measure not in self.measures:
            raise errors.InputError(f"measure `{measure}`: one of {', '.join(self.measures)}")
        out = np.asarray(self._columns[measure]).reshape(self.shape)
        out.setflags(write=False)
        return out

    @property
    def stopped(self) -> npt.NDArray[np.object_]:
        """The stop reason of each cell (``None`` for a run that reached its end), ``(ny, nx)``."""
        return np.array(self._columns["stopped"], dtype=object).reshape(self.shape)

    def to_csv(self, path: Union[str, "os.PathLike[str]"]) -> None:
        """Writes ``rmsim sweep``'s CSV, byte for byte."""
        with open(path, "w", newline="") as f:
            f.write(self.header + "\n" + "".join(r + "\n" for r in self.rows))

    def heatmap(self, measure: str = "peak_uncommanded", ax: Any = None, log: bool = True) -> Any:
        """A heat map of ``measure`` over the two gains with matplotlib (the ``[plot]`` extra),
        logarithmic colours by default, stopped cells left blank; returns the Axes."""
        plt = errors.require("matplotlib.pyplot", "plot", "Sweep.heatmap")
        from matplotlib.colors import LogNorm

        values = self.grid(measure)
        if ax is None:
            _, ax = plt.subplots()
        finite = values[np.isfinite(values) & (values > 0)]
        norm = LogNorm(vmin=finite.min(), vmax=finite.max()) if log and finite.size else None
        mesh = ax.pcolormesh(self.x, self.y, values, norm=norm, shading="nearest")
        ax.figure.colorbar(mesh, ax=ax, label=measure + (" (log)" if norm is not None else ""))
        ax.set_xlabel(self.x_gain)
        ax.set_ylabel(self.y_gain)
        return ax

    def __repr__(self) -> str:
        return f"<rmsim.Sweep {self.y_gain} × {self.x_gain}: {self.shape[0]} × {self.shape[1]} cells, {self.where}>"


def sweep(
    scenario: Source,
    x: str,
    y: str,
    log_x: bool = False,
    log_y: bool = False,
    params: Optional[Source] = None,
    threads: Optional[int] = None,
    *,
    ray: Optional[bool] = None,
    address: Optional[str] = None,
    runtime_env: Optional[Dict[str, Any]] = None,
    batch: Optional[int] = None,
    progress: Optional[bool] = None,
) -> Sweep:
    """The gain grid of ``rmsim sweep``: every cell a full run of ``scenario`` with two of the
    modified controller's gains or its model's factors set (axes ``"NAME=LO:HI:N"``, NAME a
    gain, kp_link, kv_link, kp_motor, kv_motor, or a factor of the controller's model of the
    plant, mass, spring, backlash, link_friction, motor_friction, as ``rmsim robust`` maps
    them; ``log_x``/``log_y`` for logarithmic spacing). Runs here on ``threads``
    threads (default: every core) or on Ray (see the module); the same numbers as
    ``rmsim sweep``'s CSV to the last digit either way. Raises :class:`rmsim.InputError` with
    ``rmsim sweep``'s messages."""
    grid = _core.Grid(scenario, x, y, log_x, log_y, params)
    results, where, seconds = _run_batches(
        _tasks.sweep_cells,
        (grid.to_json(),),
        len(grid),
        ray=ray,
        address=address,
        runtime_env=runtime_env,
        threads=threads,
        batch=batch,
        progress=progress,
    )
    return Sweep(grid, [row for _, row in sorted(results)], where, seconds)


# ---------------------------------------------------------------------------------------
# Monte Carlo.


def _spreads(vary: Vary) -> Tuple[List[spread.Spread], List[str]]:
    if isinstance(vary, str):
        raise errors.InputError("vary: a list of 'PATH=DIST:A:B' or a dict {PATH: 'DIST:A:B'}, not one string")
    if isinstance(vary, Mapping):
        texts = []
        for path, dist in vary.items():
            if isinstance(dist, str):
                texts.append(f"{path}={dist}")
            elif isinstance(dist, (tuple, list)) and len(dist) == 3:
                texts.append(f"{path}={dist[0]}:{float(dist[1])!r}:{float(dist[2])!r}")
            else:
                raise errors.InputError(f"vary[{path!r}]: 'uniform:LO:HI', 'normal:MEAN:SD' or a (kind, a, b) tuple")
    else:
        texts = list(vary)
    if not texts:
        raise errors.InputError("vary: at least one spread")
    try:
        spreads = [spread.Spread.parse(t) for t in texts]
    except ValueError as e:
        raise errors.InputError(str(e)) from None
    paths = [s.path for s in spreads]
    if len(set(paths)) != len(paths):
        raise errors.InputError("vary: each path once")
    return spreads, texts


class MonteCarlo:
    """A Monte Carlo run's results: the values drawn, sample by sample (:attr:`values`,
    ``(n, len(paths))``, the base value times its factor), each measure of each sample's
    run (:attr:`measures`, ``(n,)`` float64 arrays, ``nan`` where a run has no value),
    why a run stopped (:attr:`stopped`) and why the core refused a sample's inputs
    (:attr:`refused`, such as a value out of its range)."""

    def __init__(
        self,
        scenario: Dict[str, Any],
        params: Dict[str, Any],
        vary: Sequence[str],
        paths: Sequence[str],
        values: Sequence[Sequence[float]],
        results: Sequence[Tuple[int, str, str]],
        seed: Optional[int],
        where: str = "",
        seconds: float = math.nan,
    ):
        self.scenario, self.params = scenario, params
        self.vary: Tuple[str, ...] = tuple(vary)
        self.paths: Tuple[str, ...] = tuple(paths)
        self.values = _array(values).reshape(len(values), len(self.paths))
        #: The seed the factors were drawn from (``None`` when a Generator was given).
        self.seed = seed
        self.where, self.seconds = where, seconds
        fields = [(k, _split_row(f), e) for k, f, e in sorted(results)]
        names = list(_core.MEASURE_COLUMNS)
        self.measures: Dict[str, npt.NDArray[np.float64]] = {
            m: _array([_field(f[i]) for _, f, _ in fields]) for i, m in enumerate(names)
        }
        self.stopped: List[Optional[str]] = [f[len(names)] or None for _, f, _ in fields]
        self.refused: List[Optional[str]] = [e or None for _, _, e in fields]
        self._fields = [",".join(f[: len(names)]) + "," + _quoted(f[len(names)]) for _, f, _ in fields]

    def __len__(self) -> int:
        return len(self.values)

    @property
    def header(self) -> str:
        """The CSV header of ``python -m rmsim.montecarlo``."""
        return ",".join(["sample", *self.paths, *_core.MEASURE_COLUMNS, "stopped", "error"])

    @property
    def rows(self) -> List[str]:
        """The CSV rows, in sample order."""
        return [
            ",".join([str(k), *(repr(float(v)) for v in self.values[k]), self._fields[k], _quoted(self.refused[k] or "")])
            for k in range(len(self))
        ]

    def inputs(self) -> Dict[str, Any]:
        """What reproduces every row: base scenario and parameters, spreads, seed (``python -m
        rmsim.reproduce`` reads it beside the CSV)."""
        return {
            "scenario": self.scenario,
            "params": self.params,
            "paths": list(self.paths),
            "vary": list(self.vary),
            "seed": self.seed,
            "samples": len(self),
        }

    def to_csv(self, path: Union[str, "os.PathLike[str]"]) -> str:
        """Writes the CSV and, beside it, ``OUT``'s stem plus ``.inputs.json``; returns the
        latter's path."""
        with open(path, "w", newline="") as f:
            f.write(self.header + "\n" + "".join(r + "\n" for r in self.rows))
        inputs = inputs_path(os.fspath(path))
        with open(inputs, "w") as f:
            json.dump(self.inputs(), f, indent=1)
            f.write("\n")
        return inputs

    def percentiles(self, q: Sequence[float] = PERCENTILES) -> Dict[str, Optional[npt.NDArray[np.float64]]]:
        """Each measure's percentiles ``q`` over the runs that have it (``None`` for a measure
        no run has)."""
        out: Dict[str, Optional[npt.NDArray[np.float64]]] = {}
        for name, v in self.measures.items():
            v = v[np.isfinite(v)]
            out[name] = np.percentile(v, q) if v.size else None
        return out

    def hist(self, measure: str = "peak_uncommanded", ax: Any = None, bins: int = 30) -> Any:
        """A histogram of ``measure`` with matplotlib (the ``[plot]`` extra); returns the Axes."""
        if measure not in self.measures:
            raise errors.InputError(f"measure `{measure}`: one of {', '.join(self.measures)}")
        plt = errors.require("matplotlib.pyplot", "plot", "MonteCarlo.hist")
        v = self.measures[measure]
        v = v[np.isfinite(v)]
        if ax is None:
            _, ax = plt.subplots()
        ax.hist(v, bins=bins)
        ax.set_xlabel(measure)
        ax.set_ylabel("runs")
        ax.set_title(f"{self.scenario.get('name', '')}: {measure} ({v.size} of {len(self)} runs)")
        return ax

    def __repr__(self) -> str:
        return f"<rmsim.MonteCarlo {len(self)} samples of {', '.join(self.paths)}, {self.where}>"


def inputs_path(out: str) -> str:
    """Where the inputs of a Monte Carlo run are kept beside its CSV: ``OUT``'s stem plus
    ``.inputs.json``."""
    return os.path.splitext(out)[0] + ".inputs.json"


def _quoted(message: str) -> str:
    """A message as one CSV field, as the core writes ``stopped``."""
    return '"' + message.replace('"', "'") + '"' if message else ""


def montecarlo(
    scenario: Source,
    vary: Vary,
    samples: int,
    *,
    seed: Seed = None,
    params: Optional[Source] = None,
    threads: Optional[int] = None,
    ray: Optional[bool] = None,
    address: Optional[str] = None,
    runtime_env: Optional[Dict[str, Any]] = None,
    batch: Optional[int] = None,
    progress: Optional[bool] = None,
) -> MonteCarlo:
    """Relative spreads of parameters and gains, every sample a full run of ``scenario``
    measured by the section-5 measures (those of ``rmsim compare``).

    ``vary`` gives each spread as ``"PATH=uniform:LO:HI"`` or ``"PATH=normal:MEAN:SD"`` (a
    list), or as ``{PATH: "uniform:LO:HI"}`` / ``{PATH: ("normal", MEAN, SD)}``: factors on
    the base value; ``PATH`` a parameter (``payload.mass``, ``servo.backlash``,
    ``arm.masses[1]``), a factor of the controller's model of the plant (``controller.mass``,
    ``controller.spring``: the controller's value over the plant's, 1 by default) or a gain
    of the modified controller (``gains.kp_link``). ``seed`` an
    int or a NumPy ``Generator`` (default: a fresh seed, kept in :attr:`MonteCarlo.seed`).
    Runs here on ``threads`` threads or on Ray (see the module). Raises
    :class:`rmsim.InputError` for bad input; a sample whose values the core refuses is a
    result with its message in :attr:`MonteCarlo.refused`, not an error."""
    if isinstance(samples, bool) or not isinstance(samples, numbers.Integral) or not 1 <= samples <= 10_000_000:
        raise errors.InputError(f"samples={samples!r}: an integer in [1, 10000000]")
    spreads, texts = _spreads(vary)
    paths = [s.path for s in spreads]
    scenario = scenarios.resolve(scenario)
    base_scenario: Dict[str, Any] = json.loads(_core.scenario_json(scenario))
    base_params: Dict[str, Any] = json.loads(_core.params_json(params))
    if any(p.startswith(spread.GAINS_PREFIX) for p in paths):
        if base_scenario["controller"] != "modified":
            raise errors.InputError(
                f"gains.* are the modified controller's gains, and this scenario uses the"
                f" {base_scenario['controller']} controller"
            )
        base_scenario["gains"] = _core.scenario_gains(scenario)
    try:
        bases = spread.base_values(spreads, base_scenario, base_params)
    except ValueError as e:
        raise errors.InputError(str(e)) from None
    if isinstance(seed, np.random.Generator):
        rng, kept = seed, None
    else:
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0):
            raise errors.InputError(f"seed={seed!r}: a non-negative integer or a numpy.random.Generator")
        kept = int(np.random.SeedSequence().generate_state(1)[0]) if seed is None else int(seed)
        rng = np.random.default_rng(kept)
    samples = int(samples)
    values = spread.samples(spreads, bases, samples, rng)
    results, where, seconds = _run_batches(
        _tasks.measure_sample_numbers,
        (base_scenario, base_params, paths, values),
        samples,
        ray=ray,
        address=address,
        runtime_env=runtime_env,
        threads=threads,
        batch=batch,
        progress=progress,
    )
    return MonteCarlo(
        copy.deepcopy(base_scenario), base_params, texts, paths, values, results, kept, where, seconds
    )
