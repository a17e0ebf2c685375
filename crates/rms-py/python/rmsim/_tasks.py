"""The work of one Ray task: a batch of Monte Carlo samples or of sweep cells. Kept in a
module of its own so that Ray's workers import it by name (with the extension) instead of
receiving pickled code."""

from __future__ import annotations

from typing import Any, Dict, List, Sequence, Tuple

from rmsim import _core, spread

#: The empty measure fields (and `stopped`) of a sample whose inputs were refused.
EMPTY_FIELDS = "," * len(_core.MEASURE_COLUMNS)


def measure_samples(
    scenario: Dict[str, Any],
    params: Dict[str, Any],
    paths: Sequence[str],
    batch: Sequence[Tuple[int, Sequence[float]]],
) -> List[Tuple[int, str, str]]:
    """Runs each ``(sample, values)`` of ``batch``: the scenario and parameters with the
    paths set to the values, measured as ``rmsim compare --csv`` measures them. Returns
    ``(sample, measure fields, error)``: the fields of ``_core.measure_fields`` and an empty
    error, or empty fields and the message of inputs the core refused (a value out of its
    range)."""
    out = []
    for sample, values in batch:
        sc, p = spread.apply(scenario, params, paths, values)
        try:
            out.append((sample, _core.measure_fields(sc, p), ""))
        except ValueError as e:
            out.append((sample, EMPTY_FIELDS, str(e)))
    return out


def measure_sample_numbers(
    scenario: Dict[str, Any],
    params: Dict[str, Any],
    paths: Sequence[str],
    values: Sequence[Sequence[float]],
    samples: Sequence[int],
) -> List[Tuple[int, str, str]]:
    """:func:`measure_samples` of the samples numbered ``samples`` out of every sample's
    ``values`` (shipped once to the cluster, each task naming its part)."""
    return measure_samples(scenario, params, paths, [(k, values[k]) for k in samples])


def sweep_cells(grid_json: str, ks: Sequence[int]) -> List[Tuple[int, str]]:
    """Runs the cells ``ks`` of the grid (``Grid.to_json``'s text) on this worker's one
    thread: ``(k, CSV row as rmsim sweep writes it)``."""
    grid = _core.Grid.from_json(grid_json)
    return list(zip(ks, grid.rows(list(ks), 1)))


def warm() -> int:
    """Nothing but loading the extension in a worker (used to leave the workers' start-up
    out of a timing)."""
    return len(_core.CSV_COLUMNS)
