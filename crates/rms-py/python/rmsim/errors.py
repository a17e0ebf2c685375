"""The errors the simulator raises, all under :class:`Error`::

    Error
    ├── InputError (also a ValueError)            a bad scenario, parameter set or argument
    ├── InputNotFound (also a FileNotFoundError)  an input file that does not exist
    ├── RunStopped (also a RuntimeError)          a run that stopped on a runaway value
    └── MissingDependency (also an ImportError)   an optional package not installed

The compiled core raises these very classes (``rmsim._core`` imports them from here), so
``except rmsim.Error`` catches every one, and ``except ValueError`` or
``except FileNotFoundError`` what it caught before. :class:`RunStopped` pickles with its
reason and its samples (a Ray worker's error reaches the driver whole).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Dict

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    from rmsim.results import Run

__all__ = ["Error", "InputError", "InputNotFound", "MissingDependency", "RunStopped"]


class Error(Exception):
    """The base of every error of the simulator's own."""


class InputError(Error, ValueError):
    """A scenario, parameter set, settings or argument that is not valid: the message is the
    one ``rmsim`` prints, naming the file (where the input was one) and the field."""


class InputNotFound(Error, FileNotFoundError):
    """An input file that does not exist; ``filename`` is the path as given."""

    def __init__(self, message: str, filename: str) -> None:
        super().__init__(message)
        self.filename = filename

    def __reduce__(self) -> Any:
        return (type(self), (str(self), self.filename))

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class MissingDependency(Error, ImportError):
    """An optional package a function needs is not installed; the message names the
    extra that installs it (``pip install 'rmsim[ray]'``)."""


class RunStopped(Error, RuntimeError):
    """A run stopped before its end on a non-finite or runaway value (the message names the
    quantity, joint and time).

    ``reason`` is the core's stop reason as a dict (``t`` in s, ``quantity``, ``value``,
    ``limit``); ``columns`` the telemetry up to the stop, as :func:`rmsim.run` has it in
    :attr:`rmsim.Run.columns`; :attr:`run` the same as a :class:`rmsim.Run`.
    """

    def __init__(self, message: str, reason: Dict[str, Any], columns: Dict[str, npt.NDArray[np.float64]]) -> None:
        super().__init__(message)
        self.reason = reason
        self.columns = columns

    def __reduce__(self) -> Any:
        return (type(self), (str(self), self.reason, self.columns))

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""

    @property
    def run(self) -> "Run":
        """The samples up to the stop as a :class:`rmsim.Run`."""
        from rmsim.results import Run

        return Run(self.columns)


def require(module: str, extra: str, needed_by: str, load: bool = True) -> Any:
    """Imports ``module`` (with ``load=False`` only checks that it is installed, without
    importing it: Ray must not be imported before its environment is set); a
    :class:`MissingDependency` naming ``extra`` when it is not installed."""
    import importlib
    import importlib.util

    top = module.split(".")[0]
    missing = MissingDependency(f"{needed_by} needs {top}: install it with `pip install 'rmsim[{extra}]'`")
    if not load:
        if importlib.util.find_spec(top) is None:
            raise missing
        return None
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as e:
        if e.name != top:
            raise
        raise missing from e
