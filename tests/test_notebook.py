"""The quickstart notebook runs from a clean kernel (nbclient), as a reader would run it."""

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_the_quickstart_notebook_runs():
    nbformat = pytest.importorskip("nbformat", reason="the docs extra: pip install -e .[docs]")
    nbclient = pytest.importorskip("nbclient", reason="the docs extra: pip install -e .[docs]")
    nb = nbformat.read(ROOT / "examples" / "quickstart.ipynb", as_version=4)
    nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": str(ROOT / "examples")}}).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.get("output_type") == "error"]
    text = " ".join(o.get("data", {}).get("text/plain", "") for o in outputs)
    assert "RMS error [deg]" in text and "energy [J]" in text
