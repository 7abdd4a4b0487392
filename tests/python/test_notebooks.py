"""Every notebook in examples/ runs from top to bottom (its own cells assert its claims)."""

import pathlib

import pytest
from conftest import require_module, require_or_skip

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples"
NOTEBOOKS = sorted(EXAMPLES.glob("*.ipynb"))


def test_there_are_notebooks():
    assert NOTEBOOKS, f"no notebooks in {EXAMPLES}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_executes(path, tmp_path):
    nbformat = require_module("nbformat")
    nbclient = require_module("nbclient")
    try:
        import rangefuse as rf

        rf.datasets.opencv_sample("aloeL.jpg")
        import cv2  # noqa: F401
    except (ImportError, FileNotFoundError) as error:
        require_or_skip(False, f"notebook data or OpenCV missing: {error}")
    notebook = nbformat.read(path, as_version=4)
    resources = {"metadata": {"path": str(tmp_path)}}
    client = nbclient.NotebookClient(notebook, timeout=600, kernel_name="python3", resources=resources)
    client.execute()
    errors = [o for c in notebook.cells for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_a_saved_notebook_shows_its_figures_before_any_kernel_runs(path):
    """Each notebook is saved executed (scripts/execute_notebooks.py): every cell that draws has its figure.
    Before: real_data.ipynb drew none."""
    nbformat = require_module("nbformat")
    notebook = nbformat.read(path, as_version=4)
    code = [c for c in notebook.cells if c.cell_type == "code"]
    assert all(c.get("outputs") for c in code if "plt.show()" in c.source or "plot." in c.source), path.name
    if path.name == "real_data.ipynb":
        figures = sum("image/png" in o.get("data", {}) for c in code for o in c.get("outputs", []))
        assert figures >= 2
