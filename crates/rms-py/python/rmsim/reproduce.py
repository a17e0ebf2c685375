"""Writes the inputs of one Monte Carlo row, for ``rmsim run`` and ``rmsim compare``::

    python -m rmsim.reproduce mc.csv 17 case17/

writes ``case17/scenario.json`` (the scenario with the row's gains) and
``case17/params.json`` (the parameter set with the row's values) from ``mc.csv`` and the
``mc.inputs.json`` beside it, and prints the two commands (``python -m rmsim``, from the
package; ``rmsim`` writes the same files); ``compare --csv`` then writes the row's measure
fields to the last digit, and ``run`` the run itself.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import sys
from typing import Any, Dict, Optional, Sequence, Tuple

from rmsim import spread
from rmsim.analysis import inputs_path


def row_inputs(results: str, sample: int) -> Tuple[Dict[str, Any], Dict[str, Any]]:
    """The scenario and parameter set of row ``sample`` of the Monte Carlo CSV
    ``results``; ``ValueError`` when the row or the inputs file is missing."""
    try:
        with open(inputs_path(results)) as f:
            inputs = json.load(f)
        with open(results, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        raise ValueError(f"cannot read the Monte Carlo run: {e}") from None
    row = next((r for r in rows if r["sample"] == str(sample)), None)
    if row is None:
        raise ValueError(f"{results}: no sample {sample} (samples 0 to {len(rows) - 1})")
    paths = inputs["paths"]
    values = [float(row[p]) for p in paths]
    return spread.apply(inputs["scenario"], inputs["params"], paths, values)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Writes the row's two files and prints the commands; the exit status."""
    p = argparse.ArgumentParser(prog="python -m rmsim.reproduce", description=__doc__.split("\n")[0])
    p.add_argument("results", help="the Monte Carlo CSV (with its .inputs.json beside it)")
    p.add_argument("sample", type=int, help="the row's sample number")
    p.add_argument("dir", help="directory for scenario.json and params.json")
    a = p.parse_args(argv)
    try:
        scenario, params = row_inputs(a.results, a.sample)
        os.makedirs(a.dir, exist_ok=True)
        files = {}
        for name, value in (("scenario", scenario), ("params", params)):
            files[name] = os.path.join(a.dir, f"{name}.json")
            with open(files[name], "w") as f:
                json.dump(value, f, indent=1)
                f.write("\n")
    except (ValueError, OSError) as e:
        print(f"rmsim.reproduce: {e}", file=sys.stderr)
        return 1
    sc, pa = files["scenario"], files["params"]
    # `rmsim` (the checkout's tool) and `python -m rmsim` (the package's) write the same files.
    print(f"python -m rmsim run {sc} --params {pa} --csv {os.path.join(a.dir, 'run.csv')}")
    print(f"python -m rmsim compare {sc} --params {pa} --csv {os.path.join(a.dir, 'measures.csv')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
