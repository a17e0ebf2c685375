"""Types of the compiled core (``rmsim._core``, built from ``crates/rms-py/src``).

``scripts/test-python.sh`` checks this stub against the built module with mypy's
``stubtest``: a function or argument added there and not here fails the tests.
"""

import os
from typing import Any, Dict, List, Optional, Union

import numpy as np
import numpy.typing as npt
from typing import final

__all__ = [
    "__version__",
    "CSV_COLUMNS",
    "MEASURE_COLUMNS",
    "GAIN_NAMES",
    "run",
    "columns",
    "measures",
    "measure_fields",
    "write_run_csv",
    "params_json",
    "scenario_json",
    "scenario_gains",
    "bundled_names",
    "bundled_scenario",
    "linearize_json",
    "Grid",
    "Simulation",
    "Flight",
    "task_names",
    "task_reference",
]

# A scenario, parameter set, settings or snapshot: a path to a JSON file, or a dict of the
# same JSON (a parameter set may give any subset of its fields).
_Source = Union[str, "os.PathLike[str]", Dict[str, Any]]
_Columns = Dict[str, npt.NDArray[np.float64]]

__version__: str
"""The package's version (the workspace's)."""
CSV_COLUMNS: List[str]
"""The telemetry columns of ``rmsim run``'s CSV, in its order."""
MEASURE_COLUMNS: List[str]
"""The measures of a sweep's cell, in ``rmsim sweep``'s CSV order."""
GAIN_NAMES: List[str]
"""The modified controller's gains a sweep can vary: kp_link, kv_link, kp_motor, kv_motor."""

def run(
    scenario: _Source,
    params: Optional[_Source] = None,
    link_friction: Optional[str] = None,
    governor: Optional[str] = None,
    link_states: Optional[str] = None,
) -> _Columns: ...
def columns() -> List[Dict[str, str]]: ...
def measures(
    scenario: _Source,
    params: Optional[_Source] = None,
    link_friction: Optional[str] = None,
    governor: Optional[str] = None,
    link_states: Optional[str] = None,
) -> Dict[str, Any]: ...
def measure_fields(
    scenario: _Source,
    params: Optional[_Source] = None,
    link_friction: Optional[str] = None,
    governor: Optional[str] = None,
    link_states: Optional[str] = None,
) -> str: ...
def write_run_csv(
    scenario: _Source,
    out: Union[str, "os.PathLike[str]"],
    params: Optional[_Source] = None,
    link_friction: Optional[str] = None,
    governor: Optional[str] = None,
    link_states: Optional[str] = None,
) -> None: ...
def params_json(params: Optional[_Source] = None) -> str: ...
def linearize_json(scenario: _Source, at: float, params: Optional[_Source] = None, engaged: bool = False) -> str: ...
def scenario_json(scenario: _Source) -> str: ...
def scenario_gains(scenario: _Source) -> Dict[str, float]: ...
def bundled_names() -> List[str]: ...
def bundled_scenario(name: str) -> str: ...
def task_names() -> List[str]: ...
def task_reference(name: str) -> Dict[str, Any]: ...

@final
class Grid:
    """A gain grid of ``rmsim sweep``: every cell a run of one scenario with two gains set."""

    def __new__(
        cls,
        scenario: _Source,
        x: str,
        y: str,
        log_x: bool = False,
        log_y: bool = False,
        params: Optional[_Source] = None,
    ) -> "Grid": ...
    @staticmethod
    def from_json(text: str) -> "Grid": ...
    def to_json(self) -> str: ...
    def __len__(self) -> int: ...
    @property
    def x_gain(self) -> str: ...
    @property
    def y_gain(self) -> str: ...
    @property
    def x_values(self) -> List[float]: ...
    @property
    def y_values(self) -> List[float]: ...
    @property
    def header(self) -> str: ...
    def rows(self, ks: List[int], threads: int = 1) -> List[str]: ...

@final
class Simulation:
    """A run stepped from Python: one 8.75 ms controller sample per step."""

    def __new__(
        cls,
        scenario: _Source,
        params: Optional[_Source] = None,
        link_friction: Optional[str] = None,
        governor: Optional[str] = None,
        link_states: Optional[str] = None,
    ) -> "Simulation": ...
    def step(self, n: int = 1) -> _Columns: ...
    def run_for(self, seconds: float) -> _Columns: ...
    @property
    def time(self) -> float: ...
    @property
    def sample(self) -> int: ...
    @property
    def telemetry(self) -> Dict[str, float]: ...
    @property
    def telemetry_fields(self) -> Dict[str, Any]: ...
    @property
    def stopped(self) -> Optional[Dict[str, Any]]: ...
    @property
    def params(self) -> Dict[str, Any]: ...
    @property
    def settings(self) -> Dict[str, Any]: ...
    def set_settings(self, settings: Dict[str, Any]) -> None: ...
    def set_operator_command(
        self, rates: List[float], mode: str = "cartesian", profile: Optional[Dict[str, Any]] = None
    ) -> None: ...
    def inject(self, fault: Dict[str, Any]) -> None: ...
    def snapshot(self) -> str: ...
    @staticmethod
    def restore(snapshot: Union[str, Dict[str, Any]]) -> "Simulation": ...

@final
class Flight:
    """A flight of a training task, scored sample by sample as the page scores it."""

    def __new__(cls, task: Union[str, Dict[str, Any]], params: Optional[_Source] = None) -> "Flight": ...
    def command(
        self, rates: List[float], mode: str = "cartesian", profile: Optional[Dict[str, Any]] = None
    ) -> None: ...
    def step(self, n: int = 1) -> int: ...
    @property
    def telemetry(self) -> Dict[str, float]: ...
    @property
    def sheet(self) -> Dict[str, Any]: ...
    @property
    def score(self) -> float: ...
    @property
    def state(self) -> str: ...
    @property
    def stopped(self) -> Optional[str]: ...
    @property
    def time(self) -> float: ...
    @property
    def time_limit(self) -> float: ...
    @property
    def params(self) -> Dict[str, Any]: ...
    @property
    def task(self) -> Dict[str, Any]: ...
