"""A run's telemetry as a typed object: :class:`Run`.

The flat columns of ``rmsim run``'s CSV stay its base (``run.columns``, and ``run["x_dot"]``
as on the dict :func:`rmsim.run` used to return); the attributes group them the way the
core's ``Telemetry`` does, as NumPy arrays with one row per 8.75 ms controller sample:

- per axis of the end effector, ``(N, 3)`` over θ, x, y: :attr:`Run.pose` (rad, m, m),
  :attr:`Run.pose_rate` (rad/s, m/s, m/s), :attr:`Run.pose_ref`, :attr:`Run.pose_rate_ref`;
- per joint, ``(N, 3)`` over joints 1–3: :attr:`Run.ql`, :attr:`Run.qld`, :attr:`Run.qm`,
  :attr:`Run.qmd`, :attr:`Run.qmd_over_n`, :attr:`Run.tau`, :attr:`Run.tau_demand`,
  :attr:`Run.gear_deflection`, the link states the controller read :attr:`Run.ql_est`,
  :attr:`Run.qld_est` with their errors :attr:`Run.ql_est_err`, :attr:`Run.qld_est_err`,
  the energy supplied through each motor :attr:`Run.supplied_energy`, and the flags
  :attr:`Run.torque_saturated` as booleans;
- per sample, ``(N,)``: :attr:`Run.t`, :attr:`Run.cartesian_scale`, :attr:`Run.joint_scale`,
  :attr:`Run.singularity`, :attr:`Run.energy`, :attr:`Run.governor_scale`, the passivity
  monitor's :attr:`Run.passivity_margin`, and :attr:`Run.near_singular` (booleans).

:attr:`Run.units` gives every attribute's and column's unit (a triple for the end
effector's mixed axes).
"""

from __future__ import annotations

from typing import Any, Dict, Iterator, List, Mapping, Tuple, Union

import numpy as np
import numpy.typing as npt

from rmsim import _core

__all__ = ["Run"]

Floats = npt.NDArray[np.float64]
Bools = npt.NDArray[np.bool_]
Unit = Union[str, Tuple[str, str, str]]

_AXES = ("theta", "x", "y")
# Attribute -> the flat columns it stacks, in order.
_TRIPLES: Dict[str, Tuple[str, str, str]] = {
    "pose": _AXES,
    "pose_rate": ("theta_dot", "x_dot", "y_dot"),
    "pose_ref": ("theta_ref", "x_ref", "y_ref"),
    "pose_rate_ref": ("theta_dot_ref", "x_dot_ref", "y_dot_ref"),
    "ql": ("ql1", "ql2", "ql3"),
    "qld": ("qld1", "qld2", "qld3"),
    "qm": ("qm1", "qm2", "qm3"),
    "qmd": ("qmd1", "qmd2", "qmd3"),
    "qmd_over_n": ("qmdn1", "qmdn2", "qmdn3"),
    "tau": ("tau1", "tau2", "tau3"),
    "tau_demand": ("tau_demand1", "tau_demand2", "tau_demand3"),
    "gear_deflection": ("delta1", "delta2", "delta3"),
    "torque_saturated": ("torque_sat1", "torque_sat2", "torque_sat3"),
    "ql_est": ("ql_est1", "ql_est2", "ql_est3"),
    "qld_est": ("qld_est1", "qld_est2", "qld_est3"),
    "ql_est_err": ("ql_est_err1", "ql_est_err2", "ql_est_err3"),
    "qld_est_err": ("qld_est_err1", "qld_est_err2", "qld_est_err3"),
    "supplied_energy": ("supplied_energy1", "supplied_energy2", "supplied_energy3"),
}
_SINGLES = (
    "t",
    "cartesian_scale",
    "joint_scale",
    "singularity",
    "near_singular",
    "energy",
    "governor_scale",
    "passivity_margin",
)
# The columns that are flags (0.0 or 1.0 in the CSV), as booleans here.
_FLAGS = {"torque_saturated", "near_singular"}


def _column_units() -> Dict[str, str]:
    return {c["name"]: c["unit"] for c in _core.columns()}


class Run(Mapping[str, Floats]):
    """The telemetry of one run (or of its samples up to a stop), built from the flat
    columns that :func:`rmsim.run`, :meth:`rmsim.Simulation.step` and
    :attr:`rmsim.RunStopped.columns` give. A mapping of those columns (``run["x_dot"]``,
    ``list(run)``, ``dict(run)``), with the grouped attributes above. Its arrays are its own
    copies of the columns given, read-only; two runs are equal when every column has the
    same bits."""

    def __init__(self, columns: Mapping[str, Floats]) -> None:
        missing = [c for c in _core.CSV_COLUMNS if c not in columns]
        if missing:
            raise ValueError(f"not a run's columns: {', '.join(missing)} missing")
        # Copies: freezing them must not freeze the caller's arrays.
        self._columns: Dict[str, Floats] = {name: np.array(columns[name], dtype=np.float64) for name in _core.CSV_COLUMNS}
        for array in self._columns.values():
            array.flags.writeable = False
        n = {a.shape for a in self._columns.values()}
        if len(n) != 1 or len(next(iter(n))) != 1:
            raise ValueError(f"not a run's columns: arrays of shapes {sorted(n)}")

    # The mapping of flat columns.
    def __getitem__(self, name: str) -> Floats:
        return self._columns[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._columns)

    def __len__(self) -> int:
        return len(self._columns)

    def __repr__(self) -> str:
        t = self.t
        span = f"t {t[0]:.4g}–{t[-1]:.4g} s" if t.size else "no samples"
        return f"<rmsim.Run: {t.size} samples, {span}>"

    def __reduce__(self) -> Any:
        return (type(self), (self._columns,))

    def __eq__(self, other: object) -> bool:
        """The same columns with the same bits in every element."""
        if not isinstance(other, Run):
            return NotImplemented
        return all(
            np.array_equal(a.view(np.uint64), b.view(np.uint64)) and a.shape == b.shape
            for a, b in zip(self._columns.values(), other._columns.values())
        )

    __hash__ = None  # type: ignore[assignment]

    @property
    def columns(self) -> Dict[str, Floats]:
        """The flat columns of ``rmsim run``'s CSV, in its order (flags as 0.0 and 1.0)."""
        return dict(self._columns)

    @property
    def samples(self) -> int:
        """The number of controller samples."""
        return int(self._columns["t"].size)

    def _stack(self, name: str) -> Floats:
        out = np.stack([self._columns[c] for c in _TRIPLES[name]], axis=1)
        out.flags.writeable = False
        return out

    @property
    def t(self) -> Floats:
        """Simulated time of each sample, s."""
        return self._columns["t"]

    @property
    def pose(self) -> Floats:
        """End-effector pose (θ in rad, x and y in m), (N, 3)."""
        return self._stack("pose")

    @property
    def pose_rate(self) -> Floats:
        """End-effector rates (θ̇ in rad/s, ẋ and ẏ in m/s), (N, 3)."""
        return self._stack("pose_rate")

    @property
    def pose_ref(self) -> Floats:
        """Commanded pose (rad, m, m), (N, 3)."""
        return self._stack("pose_ref")

    @property
    def pose_rate_ref(self) -> Floats:
        """Commanded rates after the rate limits (rad/s, m/s, m/s), (N, 3)."""
        return self._stack("pose_rate_ref")

    @property
    def ql(self) -> Floats:
        """Link angles θℓ, rad, (N, 3) over joints 1–3."""
        return self._stack("ql")

    @property
    def qld(self) -> Floats:
        """Link rates θ̇ℓ, rad/s, (N, 3)."""
        return self._stack("qld")

    @property
    def qm(self) -> Floats:
        """Motor angles θm (motor side), rad, (N, 3)."""
        return self._stack("qm")

    @property
    def qmd(self) -> Floats:
        """Motor rates θ̇m (motor side), rad/s, (N, 3)."""
        return self._stack("qmd")

    @property
    def qmd_over_n(self) -> Floats:
        """Motor rates over the gear ratio, θ̇m/N (link side), rad/s, (N, 3)."""
        return self._stack("qmd_over_n")

    @property
    def tau(self) -> Floats:
        """Applied motor torques, N m, (N, 3)."""
        return self._stack("tau")

    @property
    def tau_demand(self) -> Floats:
        """Demanded motor torques (before the limits), N m, (N, 3)."""
        return self._stack("tau_demand")

    @property
    def gear_deflection(self) -> Floats:
        """Gear deflections δ = θm − N θℓ (motor side), rad, (N, 3)."""
        return self._stack("gear_deflection")

    @property
    def torque_saturated(self) -> Bools:
        """Whether each joint's torque is at its limit, (N, 3) booleans."""
        out = self._stack("torque_saturated") != 0.0
        out.flags.writeable = False
        return out

    @property
    def cartesian_scale(self) -> Floats:
        """Cartesian rate scale factor r ≥ 1, (N,)."""
        return self._columns["cartesian_scale"]

    @property
    def joint_scale(self) -> Floats:
        """Joint rate scale factor s ≥ 1, (N,)."""
        return self._columns["joint_scale"]

    @property
    def singularity(self) -> Floats:
        """Singularity measure |sin θ2| at the desired link angles, (N,)."""
        return self._columns["singularity"]

    @property
    def near_singular(self) -> Bools:
        """Whether resolved rate was damped near a singularity, (N,) booleans."""
        out = self._columns["near_singular"] != 0.0
        out.flags.writeable = False
        return out

    @property
    def energy(self) -> Floats:
        """Total mechanical energy, J, (N,)."""
        return self._columns["energy"]

    @property
    def governor_scale(self) -> Floats:
        """The command governor's scale on the commanded rates, 0 to 1 (1 when it is off or
        lets the command through), (N,)."""
        return self._columns["governor_scale"]

    @property
    def passivity_margin(self) -> Floats:
        """The passivity monitor's margin, J, (N,): the energy supplied through the motors
        less the rise in mechanical energy since the start, what the plant dissipated (it
        never falls, beyond the integrator's error, for a passive plant)."""
        return self._columns["passivity_margin"]

    @property
    def supplied_energy(self) -> Floats:
        """Energy supplied through each motor since the start, ∫ τ θ̇m dt, J, (N, 3)."""
        return self._stack("supplied_energy")

    @property
    def ql_est(self) -> Floats:
        """The link angles the controller read, rad, (N, 3): the link-state observer's
        estimates where the link states are observed, else the link angles."""
        return self._stack("ql_est")

    @property
    def qld_est(self) -> Floats:
        """The link rates the controller read, rad/s, (N, 3) (the observer's estimates
        where observed)."""
        return self._stack("qld_est")

    @property
    def ql_est_err(self) -> Floats:
        """Link angle estimate errors θ̂ℓ − θℓ, rad, (N, 3) (zero where measured)."""
        return self._stack("ql_est_err")

    @property
    def qld_est_err(self) -> Floats:
        """Link rate estimate errors, rad/s, (N, 3) (zero where measured)."""
        return self._stack("qld_est_err")

    @property
    def units(self) -> Dict[str, Unit]:
        """Every attribute's and flat column's unit: ``"rad"``, ``"m/s"``, ``"N m"``, ``"1"``
        for a pure number or a flag; a triple (θ, x, y) for the end effector's attributes."""
        return units()

    def to_pandas(self) -> Any:
        """The flat columns as a ``pandas.DataFrame`` (one row per sample, flags as
        booleans); needs pandas (:class:`rmsim.MissingDependency` naming it otherwise)."""
        from rmsim.errors import require

        pd = require("pandas", "pandas", "Run.to_pandas()")
        flags = {c for name in _FLAGS for c in (_TRIPLES.get(name) or (name,))}
        return pd.DataFrame({c: (v != 0.0 if c in flags else v) for c, v in self._columns.items()})


def units() -> Dict[str, Unit]:
    """The unit of every :class:`Run` attribute and flat column."""
    by_column = _column_units()
    out: Dict[str, Unit] = dict(by_column)
    for name, cols in _TRIPLES.items():
        triple = (by_column[cols[0]], by_column[cols[1]], by_column[cols[2]])
        out[name] = triple[0] if len(set(triple)) == 1 else triple
    return out


def attribute_names() -> List[str]:
    """The grouped attributes of a :class:`Run`, per axis or joint first."""
    return list(_TRIPLES) + list(_SINGLES)
