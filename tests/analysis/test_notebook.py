"""notebooks/paper_figures.ipynb runs top to bottom on a real (small) paper run and draws figures."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

from cerebellum_lab.paths import REPO_ROOT

NOTEBOOK = REPO_ROOT / "notebooks" / "paper_figures.ipynb"


def test_notebook_is_committed_without_outputs() -> None:
    nb = nbformat.read(NOTEBOOK, as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(not c.outputs and c.execution_count is None for c in code)
    assert "CEREBELLUM_LAB_RUNS" in code[0].source and "RUN_DIRS" in code[0].source


def test_notebook_finds_runs_where_the_commands_write_them(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The commands write runs/ in the folder they were started in, and Jupyter runs the notebook in
    notebooks/ below it: the first cell must find runs there, not in the installed package's tree."""
    nb = nbformat.read(NOTEBOOK, as_version=4)
    intro = nb.cells[0].source
    assert nb.cells[0].cell_type == "markdown" and "cerebellum-lab-paper" in intro
    run = tmp_path / "runs" / "paper" / "2026-12-16_08-48-24" / "radial"
    (run / "without_cb").mkdir(parents=True)
    (run / "summary.json").write_text(json.dumps({"job": "paper", "experiment": "radial"}))
    (tmp_path / "notebooks").mkdir()
    monkeypatch.delenv("CEREBELLUM_LAB_RUNS", raising=False)
    monkeypatch.chdir(tmp_path / "notebooks")
    first = next(c for c in nb.cells if c.cell_type == "code")
    namespace: dict = {}
    exec(compile(first.source, "first cell", "exec"), namespace)  # the notebook's own code, as a kernel runs it
    assert namespace["RUN_DIRS"] == [run]


def use_this_python_as_the_kernel(runs: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A kernelspec named python3 for *this* interpreter, found first via JUPYTER_PATH, so the kernel imports the
    same (editable) cerebellum_lab as the test whatever other kernels are installed; the notebook reads ``runs``."""
    spec = tmp_path / "jupyter" / "kernels" / "python3"
    spec.mkdir(parents=True)
    (spec / "kernel.json").write_text(json.dumps({
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "test python", "language": "python"}))
    monkeypatch.setenv("JUPYTER_PATH", str(tmp_path / "jupyter"))
    monkeypatch.setenv("CEREBELLUM_LAB_RUNS", str(runs))  # the kernel inherits os.environ
    monkeypatch.setenv("MPLBACKEND", "agg")


def test_notebook_executes_on_a_paper_run(
    small_paper_run: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    use_this_python_as_the_kernel(small_paper_run, tmp_path, monkeypatch)
    nb = nbformat.read(NOTEBOOK, as_version=4)
    NotebookClient(nb, kernel_name="python3", timeout=180,
                   resources={"metadata": {"path": str(NOTEBOOK.parent)}}).execute()  # raises on a cell error
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    assert str(small_paper_run) in outputs[0]["data"]["text/plain"]  # RUN_DIRS came from the environment
    pngs = [o for o in outputs if o.output_type == "display_data" and "image/png" in o.get("data", {})]
    assert len(pngs) >= 5  # 4 radial figures + the raw e_pred trace
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    assert "max deviation reduction" in text and "e_pred" in text
