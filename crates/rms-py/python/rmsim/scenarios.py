"""The report's scenarios (section 5, Figs. 11-41), shipped inside the package::

    import rmsim
    rmsim.scenarios.names()                   # ['fig11', 'fig12', ..., 'fig41']
    fig13 = rmsim.scenarios.load("fig13")     # the scenario as a dict
    t = rmsim.run(fig13)

They are the files of the checkout's ``assets/scenarios``, compiled into the extension,
so they need no checkout. ``load`` also reads a scenario from a path to a JSON file.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Dict, List, Union

from rmsim import _core

__all__ = ["load", "names", "is_path", "resolve"]


def is_path(text: str) -> bool:
    """Whether ``text`` names a file rather than a bundled scenario: it ends in ``.json``,
    has a directory separator, or is an existing file."""
    return Path(text).suffix == ".json" or "/" in text or os.sep in text or Path(text).is_file()


def names() -> List[str]:
    """The bundled scenarios' names, in figure order."""
    return _core.bundled_names()


def load(scenario: Union[str, "os.PathLike[str]"]) -> Dict[str, Any]:
    """A bundled scenario by name (``"fig13"``) or a scenario file by path, as a dict.

    Raises ``KeyError`` naming the bundled scenarios for an unknown name that is not a
    file either, and ``FileNotFoundError`` for a path (a name with a ``/`` or ending in
    ``.json``) that does not exist."""
    text = os.fspath(scenario)
    if text not in _core.bundled_names() and is_path(text):
        with Path(text).open(encoding="utf-8") as f:
            loaded: Dict[str, Any] = json.load(f)
        return loaded
    bundled: Dict[str, Any] = json.loads(_core.bundled_scenario(text))  # KeyError: not bundled
    return bundled


def resolve(source: Any) -> Any:
    """``source`` with a bundled scenario's name (``"fig13"``, not a file here) as its dict,
    anything else (a path, a dict) unchanged. The core takes names itself; this is for code
    that wants the dict."""
    if isinstance(source, str) and source in _core.bundled_names() and not Path(source).is_file():
        return load(source)
    return source
