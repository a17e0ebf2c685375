"""The example notebook (examples/tuning.ipynb) as its reader runs it: executed headless by
nbclient in a Jupyter kernel of this environment, from a directory outside the checkout,
and its code type-checked by `mypy --strict` as one script. It cannot rot unnoticed: a cell
that raises fails the test, and the numbers it prints are the package's."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import nbclient
import nbformat
import numpy as np

import rmsim

REPO = Path(__file__).resolve().parents[3]
NOTEBOOK = REPO / "examples" / "tuning.ipynb"
CACHE = REPO / "target" / ".mypy_cache"


def code_cells() -> list:
    nb = nbformat.read(NOTEBOOK, as_version=4)
    return [c for c in nb.cells if c.cell_type == "code"]


def test_the_notebook_runs_headless_and_shows_the_packages_numbers(tmp_path):
    nb = nbformat.read(NOTEBOOK, as_version=4)
    # The kernel is ipykernel's own spec: this interpreter, so the rmsim installed here.
    client = nbclient.NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}
    )
    client.execute()  # raises CellExecutionError naming the cell and its traceback

    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    images = [o for o in outputs if o.output_type == "display_data" and "image/png" in o.data]
    assert not [o for o in outputs if o.output_type == "error"]
    # Fig. 13/14, the sweep's heat map, the Monte Carlo histogram.
    assert len(images) == 3, f"{len(images)} figures"
    assert f"{rmsim.__version__} 30 bundled scenarios" in text
    # The comparison table prints what rmsim.measures gives here.
    overshoots = [f"{rmsim.measures(rmsim.scenarios.load(n))['overshoot']:.3g}" for n in ("fig11", "fig14", "fig13")]
    row = next(line for line in text.splitlines() if line.startswith("overshoot "))
    assert row.split()[1:] == overshoots, row
    # The sweep's best cell is the grid's.
    grid = rmsim.sweep("fig13", x="kp_motor=0.5:8:8", y="kp_link=0.5:10:8", progress=False)
    best = float(np.nanmin(grid.grid("peak_uncommanded")))
    assert f"smallest peak uncommanded motion {best:.3g} m" in text


def test_the_notebooks_code_passes_mypy_strict(tmp_path):
    script = tmp_path / "tuning.py"
    script.write_text("\n\n".join("".join(c.source) for c in code_cells()) + "\n")
    done = subprocess.run(
        # The cache the test command's other mypy runs keep in target/ (NumPy's stubs checked once).
        [sys.executable, "-m", "mypy", "--strict", "--no-error-summary", "--cache-dir", str(CACHE), str(script)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stdout + done.stderr


def test_the_notebook_is_stored_without_outputs():
    """Committed clean: outputs are made by running it, not kept in the repository."""
    raw = json.loads(NOTEBOOK.read_text())
    assert all(not c.get("outputs") and c.get("execution_count") is None for c in raw["cells"] if c["cell_type"] == "code")
