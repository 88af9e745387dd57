"""Issue #30: the example notebook (examples/notebook.ipynb) run by nbclient
in a fresh kernel, its outputs checked: each record shows itself as HTML."""

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]

nbclient = pytest.importorskip("nbclient", reason="nbclient missing (pip install '.[test]')")
nbformat = pytest.importorskip("nbformat", reason="nbformat missing (pip install '.[test]')")
pytest.importorskip("ipykernel", reason="ipykernel missing (pip install '.[test]')")


def test_the_example_notebook_runs_and_shows_each_record():
    nb = nbformat.read(ROOT / "examples" / "notebook.ipynb", as_version=4)
    env = os.environ.get("PYTHONPATH")
    os.environ["PYTHONPATH"] = str(ROOT) + (os.pathsep + env if env else "")
    try:
        nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                                resources={"metadata": {"path": str(ROOT)}}).execute()
    finally:
        if env is None:
            os.environ.pop("PYTHONPATH")
        else:
            os.environ["PYTHONPATH"] = env
    code = [c for c in nb.cells if c.cell_type == "code"]
    shown = [o["data"] for c in code for o in c.outputs if o.get("output_type") == "execute_result"]
    assert len(shown) == 5 and all("text/html" in d for d in shown)
    problem, graph, sol, output, verdict = (d["text/html"] for d in shown)
    assert "Force source, mass and damper" in problem and problem.count("<svg") == 1
    assert "image/svg+xml" in shown[1] and graph.count("<svg") == 1
    # the worked solution: its sections, its math as MathML, its three figures
    assert "1. Linear graph" in sol and "<math" in sol and sol.count("<svg") == 3
    assert "merror" not in sol
    # by hand: the ODE M v' + b v = F, with its response's sketch
    assert "<mfrac>" in output and output.count("<svg") == 1
    assert "<strong>Wrong</strong>" in verdict and "wrong sign" in verdict
    assert not [o for c in code for o in c.outputs if o.get("output_type") == "error"]
