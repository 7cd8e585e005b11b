"""examples/quickstart.ipynb runs from top to bottom without an error (nbclient, the venv's
ipykernel), and draws its figures."""

import pathlib

import nbformat
from nbclient import NotebookClient

from pilc_package import import_pilc

import_pilc()

NOTEBOOK = pathlib.Path(__file__).resolve().parents[2] / "examples" / "quickstart.ipynb"


def test_quickstart_runs(tmp_path):
    nb = nbformat.read(NOTEBOOK, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert len(code) == 3  # Case 1 in three cells
    NotebookClient(nb, timeout=300, kernel_name="python3",
                   resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = [o for c in code for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) == 2  # RMS and theta; fmpy's x beside pilc's
