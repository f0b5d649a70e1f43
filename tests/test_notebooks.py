"""Execute every notebook on a fresh kernel (SNAKELAB_FAST=1, from conftest) and grade.

- each lecture notebook runs top to bottom without an error;
- each solution notebook scores 100 % through the ``snakelab grade`` entry point;
- each untouched exercise notebook runs to the end without an error and scores 0;
- each executed lecture notebook is stored in the website's cache
  (``snakelab.course.notebook_cache``), so the Sphinx build shows it without running it again;
- a learner's notebook with deliberate mistakes (tests/fixtures) gets the partial score the
  exercise's own cases imply, and useful feedback.
"""

from __future__ import annotations

import json
import os

import nbformat
import pytest

from conftest import ROOT
from snakelab.course.notebook_cache import store_executed
from snakelab.grading import CHAPTERS, exercise
from snakelab.grading.execute import notebook_client
from snakelab.grading.notebook import format_result, grade_notebook, grade_notebook_cli

# a chapter may have several lecture notebooks, 08_… then 08b_… (suffix letters after the number)
LECTURES = sorted((ROOT / "notebooks").glob("[0-9][0-9]*_*.ipynb"))
SOLUTIONS = sorted((ROOT / "solutions").glob("[0-9][0-9]_*.ipynb"))
EXERCISES = sorted((ROOT / "exercises").glob("[0-9][0-9]_*.ipynb"))
FIXTURE = ROOT / "tests" / "fixtures" / "wrong_01_serpentine_gait.ipynb"


def _execute(path):
    nb = nbformat.read(path, as_version=4)
    # the kernel draws with the inline backend (not conftest's Agg) so that plt.show() leaves
    # images in the outputs and the test can see that every figure was drawn
    env = {**os.environ, "MPLBACKEND": "module://matplotlib_inline.backend_inline"}
    notebook_client(nb, timeout=60, cwd=path.parent).execute(env=env)
    return nb


@pytest.mark.notebook
@pytest.mark.site_input
# a hung cell fails at its own 60 s (_execute); the whole notebook's limit is a backstop: 120 s,
# 2.5 times notebook 10's 47 s on the idle machine, failed it on a machine loaded fivefold
@pytest.mark.timeout(300)
@pytest.mark.parametrize("path", LECTURES, ids=lambda p: p.name)
def test_lecture_notebook_runs(path):
    nb = _execute(path)                    # raises CellExecutionError on any error
    code = [c for c in nb.cells if c.cell_type == "code"]
    plots = [c for c in code if "plt.show()" in c.source and "interact(" not in c.source]
    for cell in plots:
        assert any("image/png" in o.get("data", {}) for o in cell.outputs), \
            f"this cell drew no figure:\n{cell.source}"
    assert len(plots) >= 1
    for cell in (c for c in code if "interact(" in c.source):   # the slider demo was built
        assert any("application/vnd.jupyter.widget-view+json" in o.get("data", {})
                   for o in cell.outputs), f"no widget from:\n{cell.source}"
    text = json.dumps([c.get("outputs", []) for c in nb.cells])
    assert "fast mode (SNAKELAB_FAST=1): True" in text
    store_executed(path, nb)               # the website shows this run (docs/_ext/snakelab_site.py)


@pytest.mark.notebook
@pytest.mark.timeout(120)
@pytest.mark.parametrize("path", SOLUTIONS, ids=lambda p: p.name)
def test_solution_scores_full_marks(path, capsys):
    assert grade_notebook_cli(str(path), as_json=True, timeout=60) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["cell_errors"] == []
    assert result["percent"] == pytest.approx(100.0)
    assert [e["id"] for e in result["exercises"]] == [ex.id for ex in CHAPTERS[int(path.name[:2])]]


@pytest.mark.notebook
@pytest.mark.timeout(120)
@pytest.mark.parametrize("path", EXERCISES, ids=lambda p: p.name)
def test_untouched_exercise_runs_to_the_end_and_scores_zero(path):
    result = grade_notebook(path, timeout=60)
    assert result["cell_errors"] == []
    assert result["earned"] == 0 and result["total"] > 0
    assert {e["status"] for e in result["exercises"]} == {"not attempted"}


@pytest.mark.notebook
@pytest.mark.timeout(120)
def test_wrong_answers_get_the_right_partial_score_and_feedback():
    result = grade_notebook(FIXTURE, timeout=60)
    report = format_result(result)                     # what `snakelab grade` prints
    by_id = {e["id"]: e for e in result["exercises"]}
    assert by_id["1.1"]["earned"] == by_id["1.1"]["points"]
    # 1.2 forgets the start-up damping: right exactly for the cases with λ = 0
    ex = exercise("1.2")
    cases = ex.cases()
    n_free = sum(c.args[0].startup_rate == 0.0 for c in cases)
    assert by_id["1.2"]["earned"] == pytest.approx(ex.points * n_free / len(cases))
    failed = [m for m in by_id["1.2"]["feedback"] if m.startswith("✗")]
    assert len(failed) == len(cases) - n_free
    assert all("expected" in m and "got" in m and "hint:" in m and "1 − e^{−λt}" in m for m in failed)
    # 1.3 never returns: timed out, the notebook carried on
    assert by_id["1.3"]["earned"] == 0 and "no answer within" in by_id["1.3"]["feedback"][0]
    assert result["earned"] == pytest.approx(sum(e["earned"] for e in result["exercises"]))
    assert any("NameError" in e for e in result["cell_errors"])
    assert "total" in report and "1.2" in report and "NameError" in report


def test_grade_cli_fails_only_when_the_notebook_cannot_run(tmp_path, capsys):
    assert grade_notebook_cli(str(tmp_path / "missing.ipynb")) == 2
    bad = tmp_path / "01_broken.ipynb"
    bad.write_text("{ not json")
    assert grade_notebook_cli(str(bad)) == 2
    assert "cannot read" in capsys.readouterr().err


@pytest.mark.notebook
@pytest.mark.timeout(120)
def test_a_cell_that_never_ends_is_interrupted_and_grading_goes_on(tmp_path):
    nb = nbformat.v4.new_notebook(metadata={"snakelab": {"chapter": 3}})
    nb.cells = [nbformat.v4.new_code_cell("import numpy as np"),
                nbformat.v4.new_code_cell("while True:\n    pass"),
                nbformat.v4.new_code_cell("def body_factors(p_head, p_tail, n):\n"
                                          "    return np.linspace(p_head, p_tail, n)")]
    path = tmp_path / "03_loop.ipynb"
    nbformat.write(nb, path)
    result = grade_notebook(path, timeout=3)
    by_id = {e["id"]: e for e in result["exercises"]}
    assert by_id["3.1"]["earned"] == by_id["3.1"]["points"]
    assert by_id["3.2"]["status"] == "missing" and result["earned"] == by_id["3.1"]["points"]
    assert any("cell 1" in e for e in result["cell_errors"])
