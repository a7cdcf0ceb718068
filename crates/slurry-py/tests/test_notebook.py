"""examples/notebook.ipynb runs headless (nbclient) without an error, and its answers are
the package's."""

from pathlib import Path

import nbclient
import nbformat

ROOT = Path(__file__).resolve().parents[3]


def test_notebook_executes():
    nb = nbformat.read(ROOT / "examples" / "notebook.ipynb", as_version=4)
    # The repository keeps the notebook with its outputs cleared.
    assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code")
    nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                            resources={"metadata": {"path": str(ROOT)}}).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    # Both cases: the inverted yield stress rises where the spread falls.
    assert "Case-1 yield stress rises where the spread falls: True" in text
    assert "Case-2 yield stress rises where the spread falls: True" in text
    images = [o for o in outputs if o.output_type == "display_data" and "image/png" in o.data]
    assert len(images) == 2
