"""The notebook runs top to bottom (nbclient), so it cannot rot.

With COOPARM_NOTEBOOK_CONFIG set (scripts/test-python.sh points it at
py/notebooks/quick.toml) the DLCC searches are coarser; otherwise they are
the paper's scenario (a few minutes). The notebook is executed in memory with
run_notebook.py's own ``execute`` and ``figures``; only that script's
``main`` writes the notebook file and docs/figures, and this test checks that
executing the notebook writes neither."""

import base64
import hashlib
import importlib.util
from pathlib import Path

import pytest

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
ROOT = NOTEBOOKS.parents[1]


def _runner():
    spec = importlib.util.spec_from_file_location("run_notebook", NOTEBOOKS / "run_notebook.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _digests():
    files = [NOTEBOOKS / "reproduce_paper.ipynb", *sorted((ROOT / "docs" / "figures").glob("*"))]
    return {f.name: hashlib.sha256(f.read_bytes()).hexdigest() for f in files}


def test_reproduce_paper_notebook_runs():
    pytest.importorskip("nbformat")
    pytest.importorskip("nbclient")
    pytest.importorskip("matplotlib")
    runner = _runner()
    before = _digests()
    nb = runner.execute(runner.NOTEBOOK)
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    errors = [o for o in outputs if o.get("output_type") == "error"]
    assert not errors, errors
    # Every cell that names a figure drew exactly one, and they cover the
    # paper's Figs. 3, 4, 9 and 10, the attachment / distribution / SDRE bars, the
    # load shares and the Qbar sweep.
    pngs = runner.figures(nb)
    assert {"fig03_torques.png", "fig04_errors.png", "fig09_dlcc_trials.png",
            "fig10_dlcc.png", "dlcc_variants.png", "load_split.png", "qbar_sweep.png"} <= set(pngs)
    assert all(data.startswith(b"\x89PNG") for data in pngs.values())
    assert _digests() == before


def test_figures_are_taken_only_from_cells_that_draw_exactly_one():
    pytest.importorskip("nbformat")
    pytest.importorskip("nbclient")
    from nbformat.v4 import new_code_cell, new_notebook, new_output

    runner = _runner()
    png = b"\x89PNG\r\n\x1a\n"

    def notebook(name, images):
        cell = new_code_cell("", metadata={"figure": name})
        cell.outputs = [new_output("display_data", data={"image/png": base64.b64encode(png).decode()})
                        for _ in range(images)]
        return new_notebook(cells=[cell, new_code_cell("")])

    assert runner.figures(notebook("a.png", 1)) == {"a.png": png}
    for images in (0, 2):
        with pytest.raises(RuntimeError, match=f"drew {images} PNG images"):
            runner.figures(notebook("a.png", images))
    for name in ("../a.png", "a.svg"):
        with pytest.raises(RuntimeError, match="expected a file name"):
            runner.figures(notebook(name, 1))
