"""Execute reproduce_paper.ipynb (nbclient) with the default configuration,
save it with its outputs and write the figures of docs/figures/:

    python py/notebooks/run_notebook.py

A code cell whose metadata names a file (``"figure": "fig03_torques.png"``)
draws exactly one figure; its PNG output is written to docs/figures/ under
that name, so the committed figures and the notebook's plots are the same
images.

With COOPARM_NOTEBOOK_CONFIG set to a TOML file the notebook runs that
configuration and nothing is written (the notebook file and the figures
show the paper's scenario only)."""

import base64
import os
import sys
from pathlib import Path

import nbclient
import nbformat

HERE = Path(__file__).resolve().parent
NOTEBOOK = HERE / "reproduce_paper.ipynb"
FIGURES = HERE.parents[1] / "docs" / "figures"


def execute(path: Path) -> nbformat.NotebookNode:
    """The notebook at ``path`` executed in its own directory (an error in a
    cell raises nbclient's CellExecutionError)."""
    nb = nbformat.read(path, as_version=4)
    nbclient.NotebookClient(nb, timeout=1800, kernel_name="python3", record_timing=False,
                            resources={"metadata": {"path": str(path.parent)}}).execute()
    return nb


def figures(nb: nbformat.NotebookNode) -> dict:
    """``{file name: PNG bytes}`` of the cells that name a figure; a name
    that is not a plain ``.png`` file name, or a named cell without exactly
    one PNG output, is an error."""
    out = {}
    for cell in nb.cells:
        name = cell.get("metadata", {}).get("figure")
        if name is None:
            continue
        if Path(name).name != name or not name.endswith(".png"):
            raise RuntimeError(f"figure name {name!r}: expected a file name ending in .png")
        pngs = [o["data"]["image/png"] for o in cell.get("outputs", [])
                if "image/png" in o.get("data", {})]
        if len(pngs) != 1:
            raise RuntimeError(f"the cell of figure {name} drew {len(pngs)} PNG images, expected 1")
        out[name] = base64.b64decode(pngs[0])
    return out


def write(path: Path, data: bytes) -> None:
    """``data`` to ``path`` through a temporary file: never half written."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def main() -> int:
    nb = execute(NOTEBOOK)
    for cell in nb.cells:
        for out in cell.get("outputs", []):
            if out.get("output_type") == "stream":
                print(out["text"], end="")
    pngs = figures(nb)
    if os.environ.get("COOPARM_NOTEBOOK_CONFIG"):
        print("COOPARM_NOTEBOOK_CONFIG is set: the notebook and docs/figures are not written")
        return 0
    FIGURES.mkdir(exist_ok=True)
    for name, data in pngs.items():
        write(FIGURES / name, data)
        print(f"wrote docs/figures/{name} ({len(data) // 1024} KB)")
    write(NOTEBOOK, (nbformat.writes(nb) + "\n").encode())
    print(f"wrote {NOTEBOOK.relative_to(HERE.parents[1])} ({NOTEBOOK.stat().st_size // 1024} KB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
