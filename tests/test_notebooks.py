"""The notebooks (notebooks/*.ipynb) run top to bottom in quick mode and are stored stripped.

Every notebook found is picked up: a failing cell (including the notebooks' own assertions on
their results) fails the test. The kernel gets ``DRAKE_CABLE_QUICK=1`` (shortened runs),
``LCM_DEFAULT_URL=memq://`` (no network traffic), ``MPLBACKEND=Agg`` (headless) and a
``TMPDIR`` inside pytest's temporary folder (where quick mode writes its results).
"""

from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_is_stored_without_outputs(path):
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    code_cells = [c for c in nb.cells if c.cell_type == "code"]
    assert code_cells, f"{path.name} has no code cell"
    for i, cell in enumerate(code_cells):
        assert cell.get("outputs") == [], f"{path.name}: code cell {i} has outputs (clear them before saving)"
        assert cell.get("execution_count") is None, f"{path.name}: code cell {i} has an execution count"


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs_in_quick_mode(path, tmp_path, monkeypatch):
    # The kernel inherits os.environ when it starts.
    monkeypatch.setenv("DRAKE_CABLE_QUICK", "1")
    monkeypatch.setenv("LCM_DEFAULT_URL", "memq://")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.setenv("TMPDIR", str(tmp_path))  # the notebooks' quick-mode result folders
    from nbclient import NotebookClient  # only here: the newest-Python CI pass installs no kernel

    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(
        nb,
        timeout=900,
        kernel_name="python3",
        resources={"metadata": {"path": str(tmp_path)}},  # run outside the repository
    )
    client.execute()  # raises CellExecutionError on the first failing cell
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
    assert not errors
