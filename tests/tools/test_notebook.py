"""The tour notebook, examples/tour.ipynb, runs as a reader runs it: every cell in order in a
fresh Python kernel, in an empty folder, within a time bound. A cell that raises fails the
test; the notebook's own assertions check that the FMU flies the library's mission and that
the sweep meets the closed forms."""

import time
from pathlib import Path

import nbclient
import nbformat

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOK = ROOT / "examples" / "tour.ipynb"
# one cell builds the FMU, the others fly a few thousand steps: seconds each on 2 shared cores
CELL_TIMEOUT_S = 180
TOTAL_S = 300


def test_tour_is_committed_without_outputs():
    """Outputs would hold the figure as base64 and every number to the last digit, so each
    model change would change the notebook; a reader starts from a clean state."""
    nb = nbformat.read(NOTEBOOK, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code, "no code cells"
    assert [c.outputs for c in code] == [[] for _ in code]
    assert [c.execution_count for c in code] == [None for _ in code]


def test_tour_notebook_runs(tmp_path):
    nb = nbformat.read(NOTEBOOK, as_version=4)
    client = nbclient.NotebookClient(
        nb,
        timeout=CELL_TIMEOUT_S,
        kernel_name="python3",
        resources={"metadata": {"path": str(tmp_path)}},
    )
    start = time.perf_counter()
    client.execute()  # raises CellExecutionError, naming the cell, on any error
    seconds = time.perf_counter() - start
    print(f"examples/tour.ipynb: {seconds:.1f} s")
    assert seconds < TOTAL_S
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    assert any("image/png" in o.get("data", {}) for o in outputs), "the tour draws no figure"
    # the FMU it built is in the notebook's folder, not the checkout's build/
    assert (tmp_path / "build" / "TAV.fmu").is_file()
