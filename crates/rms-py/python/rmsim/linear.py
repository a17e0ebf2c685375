"""The sampled closed loop linearized: :func:`rmsim.linearize` and :class:`LinearModel`.

The model is the core's (``rmsim linearize --json``): ``x[k+1] = A x[k] + B r[k]``,
``y[k] = C x[k] + D r[k]`` in deviations from the operating point, ``dt`` the 8.75 ms
sample period; the states are the plant's (link and motor angles and rates, the tachometer
filter's), the controller's sampled state and the desired link angles; the inputs the
commanded rates; the outputs the end-effector, link and motor rates. ``K`` and ``B_u``
break each joint's loop at its held digital output (``u = K x``; ``B_u`` how a held voltage
moves the state). ``control.ss(m.A, m.B, m.C, m.D, m.dt)`` takes the matrices unchanged.
"""

from __future__ import annotations

import importlib
import json
from typing import Any, Dict, List

import numpy as np
import numpy.typing as npt

from rmsim import _core
from rmsim.errors import InputError, MissingDependency

__all__ = ["LinearModel", "linearize"]

Floats = npt.NDArray[np.float64]


class LinearModel:
    """The linear model of the sampled closed loop at one operating point."""

    def __init__(self, data: Dict[str, Any]) -> None:
        def matrix(key: str, cols: int) -> Floats:
            rows = data[key]
            out = np.array(rows, dtype=np.float64).reshape(len(rows), cols)
            out.flags.writeable = False
            return out

        n, m = len(data["states"]), len(data["inputs"])
        self.A: Floats = matrix("A", n)
        self.B: Floats = matrix("B", m)
        self.C: Floats = matrix("C", n)
        self.D: Floats = matrix("D", m)
        self.K: Floats = matrix("K", n)
        self.B_u: Floats = matrix("B_u", 3)
        self.dt: float = float(data["dt"])
        self.states: List[str] = list(data["states"])
        self.inputs: List[str] = list(data["inputs"])
        self.outputs: List[str] = list(data["outputs"])
        #: Where it was taken and what the rules made of it (deflections, stiffnesses,
        #: bodies held, the frozen rate scale, the command).
        self.operating_point: Dict[str, Any] = dict(data["operating_point"])
        #: The closed loop's poles and the reference's, as the core lists them (``re``,
        #: ``im``, ``magnitude``, ``frequency`` in Hz, ``damping``).
        self.loop_poles: List[Dict[str, float]] = list(data["loop_poles"])
        self.reference_poles: List[Dict[str, float]] = list(data["reference_poles"])
        #: Each joint's margins, its loop broken at the held digital output (``rmsim margins``).
        self.margins: List[Dict[str, Any]] = list(data["margins"])
        plant = data["plant"]
        n_plant = len(plant["A"])
        #: The plant alone in continuous time (its states the model's first ``len(plant_A)``,
        #: the motor rates at rows 9 to 11): ``ẋ = plant_A x + plant_B u`` from the held
        #: voltage with the analog loop closed; ``torque_A``, ``torque_B`` the mechanical
        #: plant (the first 12 states) from motor torque.
        self.plant_A: Floats = _frozen(plant["A"], n_plant)
        self.plant_B: Floats = _frozen(plant["B"], 3)
        self.torque_A: Floats = _frozen(plant["A_torque"], 12)
        self.torque_B: Floats = _frozen(plant["B_torque"], 3)
        p = data["plant_passivity"]
        #: The plant's motor ports against passivity (``rmsim passivity SCEN --at T``): the
        #: index ``ν = λ_min(G + Gᴴ)/(2 σ_max(G))`` over ``passivity_hz`` (Hz) for ``torque``
        #: (motor torque to motor rate), ``voltage`` (held voltage to motor rate) and
        #: ``sampled`` (the same over a held sample); ``ν ≥ 0`` is passive.
        self.passivity_hz: Floats = _frozen(p["hz"], None)
        self.passivity: Dict[str, Floats] = {k: _frozen(p[k], None) for k in ("torque", "voltage", "sampled")}
        #: How many modes of each port's model are unstable (where any is, ``passivity`` on
        #: the imaginary axis or the unit circle says less).
        self.unstable_modes: Dict[str, int] = dict(zip(("torque", "voltage", "sampled"), p["unstable_modes"]))

    @property
    def poles(self) -> npt.NDArray[np.complex128]:
        """The closed loop's poles (the reference's left out) in the z-plane."""
        return np.array([p["re"] + 1j * p["im"] for p in self.loop_poles])

    @property
    def stable(self) -> bool:
        """No pole of the loop outside the unit circle (beyond 1e-7)."""
        return bool(np.all(np.abs(self.poles) <= 1.0 + 1e-7))

    def loop(self, joint: int) -> Dict[str, Floats]:
        """Joint ``joint``'s loop (1 to 3) broken at its held digital output, the others
        closed, as state-space matrices ``A``, ``B``, ``C``, ``D`` (with ``dt``) of
        ``L = −K_j (zI − A + B_u,j K_j)⁻¹ B_u,j``: the closed loop is ``1 + L``."""
        if joint not in (1, 2, 3):
            raise InputError(f"joint {joint!r}: must be 1, 2 or 3")
        j = joint - 1
        # The reference's states (the desired angles, the last ones) are not driven by the
        # voltage and drop out of L, with their poles at z = 1.
        n = len(self.states) - sum(1 for _ in _reference(self.states))
        b = self.B_u[:n, j : j + 1]
        k = self.K[j : j + 1, :n]
        return {"A": self.A[:n, :n] - b @ k, "B": b, "C": -k, "D": np.zeros((1, 1))}

    def to_control(self) -> Any:
        """The model as python-control's ``StateSpace`` (``control.ss(A, B, C, D, dt)``)."""
        try:
            control = importlib.import_module("control")
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise MissingDependency("LinearModel.to_control needs python-control: pip install control") from e
        return control.ss(self.A, self.B, self.C, self.D, self.dt)

    def __repr__(self) -> str:
        t = self.operating_point.get("t", float("nan"))
        return f"<rmsim.LinearModel: {len(self.states)} states at t {t:.4g} s, {'stable' if self.stable else 'not stable'}>"


def _frozen(rows: Any, cols: Any) -> Floats:
    """A read-only array of `rows` (reshaped to `cols` columns where given)."""
    out = np.array(rows, dtype=np.float64)
    if cols is not None:
        out = out.reshape(len(rows), cols)
    out.flags.writeable = False
    return out


def _reference(states: List[str]) -> List[str]:
    """The reference's states: the trailing ``q_des*``."""
    out: List[str] = []
    for name in reversed(states):
        if not name.startswith("q_des"):
            break
        out.append(name)
    return out


def linearize(scenario: Any, at: float, params: Any = None, engaged: bool = False) -> LinearModel:
    """The sampled closed loop of ``scenario``'s run linearized at ``at`` s, frozen there
    (the first sample at or after it), as ``rmsim linearize`` gives it. ``engaged`` takes
    every spring on its engaged branch (stiffness ``K_G``) instead of its tangent at the
    present deflection (zero at rest). Raises :class:`rmsim.InputError` on bad input or a
    time outside the run."""
    return LinearModel(json.loads(_core.linearize_json(scenario, at, params, engaged)))
