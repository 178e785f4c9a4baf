"""The API reference builds from the docstrings with warnings as errors, and the example notebook runs."""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def test_the_api_reference_builds_without_a_warning(tmp_path):
    result = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
                             str(ROOT / "docs"), str(tmp_path / "html")], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    page = (tmp_path / "html" / "index.html").read_text(encoding="utf-8")
    for name in ("lyapcert.verify", "lyapcert.load_gains", "lyapcert.Report", "lyapcert.synthesize"):
        assert name in page, name


@pytest.mark.slow
def test_the_example_notebook_runs_and_shows_the_refutation():
    import nbclient
    import nbformat

    notebook = nbformat.read(ROOT / "examples" / "verify_in_a_notebook.ipynb", as_version=4)
    nbclient.NotebookClient(notebook, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(ROOT)}}).execute()
    outputs = [o for cell in notebook.cells if cell.cell_type == "code" for o in cell.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    html = next(o["data"]["text/html"] for o in outputs if "text/html" in o.get("data", {}))
    assert "O5-M" in html and "refuted" in html
    texts = [o["data"]["text/plain"] for o in outputs if "text/plain" in o.get("data", {})]
    assert any("O5-M" in t and "q2" in t for t in texts)
    assert any("Verdict.REFUTED" in t and "8" in t for t in texts)
