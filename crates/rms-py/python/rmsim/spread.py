"""Relative spreads of parameters and gains for Monte Carlo runs.

A spread is ``PATH=uniform:LO:HI`` (a factor drawn uniformly from [LO, HI]) or
``PATH=normal:MEAN:SD`` (a factor drawn from a normal distribution); the sampled value is
the base value times the factor. ``PATH`` is a field of the parameter set
(``payload.mass``, ``servo.backlash``, an element of a list as ``arm.masses[1]``) or one
of the modified controller's gains in the scenario (``gains.kp_link``, ``gains.kv_link``,
``gains.kp_motor``, ``gains.kv_motor``).

Factors are drawn from NumPy's ``Generator`` (``numpy.random.default_rng(seed)``): a
uniform factor is ``LO + (HI - LO) * rng.random()``, a normal one
``MEAN + SD * rng.standard_normal()``, sample by sample and spread by spread in order. The
values drawn are written with the results, so a row is reproduced from its values
(``python -m rmsim.reproduce``), not by drawing again.
"""

from __future__ import annotations

import copy
import math
import re
from dataclasses import dataclass
from typing import Any, Dict, List, Sequence, Tuple, Union

import numpy as np

#: Paths of the scenario's gains, by their prefix.
GAINS_PREFIX = "gains."

_SEGMENT = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?$")


@dataclass(frozen=True)
class Spread:
    """One ``--vary``: a path and the distribution of its factor."""

    path: str
    kind: str  # "uniform" or "normal"
    a: float  # uniform: low factor; normal: mean factor
    b: float  # uniform: high factor; normal: standard deviation of the factor

    @staticmethod
    def parse(text: str) -> "Spread":
        """Parses ``PATH=uniform:LO:HI`` or ``PATH=normal:MEAN:SD``; raises ``ValueError``
        naming the option."""
        bad = f"--vary `{text}`: expected PATH=uniform:LO:HI or PATH=normal:MEAN:SD (relative factors)"
        path, sep, dist = text.partition("=")
        parts = dist.split(":")
        if not sep or not path or len(parts) != 3 or parts[0] not in ("uniform", "normal"):
            raise ValueError(bad)
        try:
            a, b = float(parts[1]), float(parts[2])
        except ValueError:
            raise ValueError(bad) from None
        if not (math.isfinite(a) and math.isfinite(b)):
            raise ValueError(f"--vary `{text}`: the factors must be finite")
        if parts[0] == "uniform" and not a <= b:
            raise ValueError(f"--vary `{text}`: uniform needs LO <= HI")
        if parts[0] == "normal" and not b >= 0:
            raise ValueError(f"--vary `{text}`: normal needs SD >= 0")
        return Spread(path, parts[0], a, b)

    def factor(self, rng: np.random.Generator) -> float:
        """One factor drawn from ``rng``."""
        if self.kind == "uniform":
            return self.a + (self.b - self.a) * float(rng.random())
        return self.a + self.b * float(rng.standard_normal())


def _steps(path: str) -> List[Tuple[str, Any]]:
    """``arm.masses[1]`` as ``[("arm", None), ("masses", 1)]``."""
    steps = []
    for segment in path.split("."):
        m = _SEGMENT.match(segment)
        if not m:
            raise ValueError(f"--vary `{path}`: `{segment}` is not a field name (e.g. payload.mass, arm.masses[1])")
        steps.append((m.group(1), None if m.group(2) is None else int(m.group(2))))
    return steps


def _locate(root: Dict[str, Any], path: str) -> Tuple[Any, Any]:
    """The container and key of the number at ``path`` in ``root``; ``ValueError`` when
    there is none."""
    node: Any = root
    parent, key = None, None
    for name, index in _steps(path):
        if not isinstance(node, dict) or name not in node:
            raise ValueError(f"--vary `{path}`: no such field (e.g. payload.mass, servo.backlash, gains.kp_link)")
        parent, key, node = node, name, node[name]
        if index is not None:
            if not isinstance(node, list) or index >= len(node):
                raise ValueError(f"--vary `{path}`: `{name}` has no element {index}")
            parent, key, node = node, index, node[index]
    if isinstance(node, bool) or not isinstance(node, (int, float)):
        kind = "a list: vary one element, e.g. " + path + "[0]" if isinstance(node, list) else "not a number"
        raise ValueError(f"--vary `{path}`: the field is {kind}")
    return parent, key


def base_values(spreads: Sequence[Spread], scenario: Dict[str, Any], params: Dict[str, Any]) -> List[float]:
    """The base value of each spread's path: in ``scenario["gains"]`` (the four gains as
    numbers) for ``gains.*``, else in the full parameter set ``params``."""
    out = []
    for s in spreads:
        root, path = (scenario, s.path) if s.path.startswith(GAINS_PREFIX) else (params, s.path)
        parent, key = _locate(root, path)
        if isinstance(parent[key], int):
            raise ValueError(f"--vary `{s.path}`: an integer field (a count), not a quantity to spread")
        out.append(float(parent[key]))
    return out


def samples(
    spreads: Sequence[Spread], bases: Sequence[float], count: int, rng: Union[int, np.random.Generator]
) -> List[List[float]]:
    """``count`` samples of the values (base times factor), sample by sample, spread by
    spread in order, from ``rng`` (a ``Generator``, or a seed for ``default_rng``)."""
    if not isinstance(rng, np.random.Generator):
        rng = np.random.default_rng(rng)
    return [[base * s.factor(rng) for s, base in zip(spreads, bases)] for _ in range(count)]


def apply(
    scenario: Dict[str, Any], params: Dict[str, Any], paths: Sequence[str], values: Sequence[float]
) -> Tuple[Dict[str, Any], Dict[str, Any]]:
    """Copies of ``scenario`` and ``params`` with each path set to its value (the
    scenario's ``gains`` must already be the four numbers for ``gains.*``)."""
    scenario, params = copy.deepcopy(scenario), copy.deepcopy(params)
    for path, value in zip(paths, values):
        root = scenario if path.startswith(GAINS_PREFIX) else params
        parent, key = _locate(root, path)
        parent[key] = value
    return scenario, params
