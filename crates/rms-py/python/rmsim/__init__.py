"""The flexible-joint Shuttle RMS arm simulator (NASA-CR-188176) from Python.

The simulation core is the Rust crate the command-line tool ``rmsim`` uses; these
functions give its numbers to the bit::

    import rmsim
    r = rmsim.run(rmsim.scenarios.load("fig13"))          # a Run: r.t, r.ql (N, 3), r["x_dot"]
    m = rmsim.measures("assets/scenarios/fig13.json")     # the section-5 measures
    g = rmsim.sweep("fig13", x="kp_motor=0.5:8:8", y="kp_link=0.5:10:8")   # g.grid("overshoot"): (8, 8)
    mc = rmsim.montecarlo("fig13", {"payload.mass": "uniform:0.9:1.1"}, samples=100, seed=1)
    sim = rmsim.Simulation("assets/scenarios/fig13.json", params={"payload": {"mass": 1000.0}})
    sim.step(100); sim.set_operator_command([0.0, 0.01, 0.0]); sim.run_for(2.0)
    f = rmsim.task("berth"); f.command([0.0, -0.02, 0.02]); f.step(400); f.score, f.state

Scenarios are a bundled scenario's name (``"fig13"``, :mod:`rmsim.scenarios`), paths to
JSON files or dicts of the same JSON; parameter sets are paths or dicts (a parameter set may give any subset of fields; the rest keep the report's values). Every
error is an :class:`Error` (:mod:`rmsim.errors`): bad input raises :class:`InputError` (a
``ValueError``) with the message ``rmsim`` prints, a missing file :class:`InputNotFound`
(a ``FileNotFoundError``), a run that stops on a non-finite or runaway value
:class:`RunStopped` (with its samples so far). All quantities are SI; angles are in radians.

:func:`montecarlo` and :func:`sweep` (:mod:`rmsim.analysis`) return arrays, run on every
core here or on Ray; ``python -m rmsim.montecarlo`` is their command. The training tasks
fly from :func:`task` (a :class:`Flight`, scored as the page scores a trainee) and, for
agents, :class:`rmsim.gym.TaskEnv` (the ``[gym]`` extra); :meth:`Simulation.inject` injects
a fault.
"""

from __future__ import annotations

import os
from typing import Any, Dict, List, Optional, Union

from rmsim import _core, analysis, errors, scenarios
from rmsim.analysis import MonteCarlo, Sweep, montecarlo, sweep
from rmsim._core import __version__
from rmsim._core import CSV_COLUMNS, GAIN_NAMES, MEASURE_COLUMNS, Flight, Grid, Simulation, columns
from rmsim.errors import Error, InputError, InputNotFound, MissingDependency, RunStopped
from rmsim.linear import LinearModel, linearize
from rmsim.results import Run, units

__all__ = [
    "__version__",
    "CSV_COLUMNS",
    "GAIN_NAMES",
    "MEASURE_COLUMNS",
    "Error",
    "Flight",
    "Grid",
    "MonteCarlo",
    "InputError",
    "InputNotFound",
    "LinearModel",
    "MissingDependency",
    "Run",
    "RunStopped",
    "Simulation",
    "Sweep",
    "analysis",
    "columns",
    "errors",
    "linearize",
    "measures",
    "montecarlo",
    "run",
    "scenarios",
    "sweep",
    "task",
    "task_names",
    "units",
]

Source = Union[str, "os.PathLike[str]", Dict[str, Any]]


def run(
    scenario: Source,
    params: Optional[Source] = None,
    link_friction: Optional[str] = None,
    governor: Optional[str] = None,
    link_states: Optional[str] = None,
) -> Run:
    """Runs a scenario to its end and returns its telemetry as a :class:`Run`: one sample
    per 8.75 ms controller sample, ``(N, 3)`` arrays per joint and per axis, booleans for
    flags, :attr:`Run.units`; its flat columns (``run["x_dot"]``, :attr:`Run.columns`) are
    those of ``rmsim run``'s CSV (see :data:`CSV_COLUMNS`), bit for bit its numbers.

    ``link_friction`` (``"sticking"`` or ``"discontinuous"``), ``governor`` (``"off"`` or
    ``"on"``, the command governor) and ``link_states`` (``"measured"`` or ``"observed"``,
    the link-state observer's estimates for the modified controller) override the
    scenario's, as ``rmsim run --link-friction``, ``--governor`` and ``--link-states`` do. Raises :class:`InputError` on bad input,
    :class:`InputNotFound` for a missing file, and :class:`RunStopped` (with ``.reason`` and
    ``.run``, the samples so far) when the run stops before its end.
    """
    return Run(_core.run(scenario, params, link_friction, governor, link_states))


def measures(
    scenario: Source,
    params: Optional[Source] = None,
    link_friction: Optional[str] = None,
    governor: Optional[str] = None,
    link_states: Optional[str] = None,
) -> Dict[str, Any]:
    """The section-5 measures of a run by the core's names (those of
    ``rmsim compare --json`` and ``assets/report_claims.json``): ``peak_uncommanded``,
    ``final_uncommanded`` (rad or m), ``peak_uncommanded_rate`` (rad/s or m/s),
    ``overshoot`` (fraction), ``settling_time`` (s, ``None`` if it never settles),
    ``final_rate_error``, ``final_position_error`` (at the run's end), ``steady_uncommanded``,
    ``steady_uncommanded_rate``, ``steady_rate_error``, ``steady_position_error`` (means over the
    command's last second; ``None`` for a run that stopped before it), ``peak_torque``,
    ``peak_torque_demand`` (N m), ``time_at_torque_limit`` (s), the high-frequency
    measures, per-coordinate ``uncommanded`` deviations, and ``stopped`` (``None`` or the
    stop reason: a stopped run is measured up to its stop). ``link_friction``,
    ``governor`` and ``link_states`` override the scenario's, as for :func:`run`.
    """
    return _core.measures(scenario, params, link_friction, governor, link_states)


def task(name: Any, params: Optional[Source] = None) -> Flight:
    """A flight of a training task at its start: a bundled task's name (:func:`task_names`)
    or a task as a dict. Command the hand controller with :meth:`Flight.command`, fly with
    :meth:`Flight.step`; :attr:`Flight.score`, :attr:`Flight.state` and :attr:`Flight.sheet`
    say how it goes. Raises ``KeyError`` for an unknown name."""
    return Flight(name, params)


def task_names() -> List[str]:
    """The bundled training tasks' names."""
    return list(_core.task_names())
