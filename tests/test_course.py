"""Course machinery: the exercise build, the committed notebooks' form, the widget helpers."""

from __future__ import annotations

import math
import re
import shutil

import nbformat
import numpy as np
import pytest

from conftest import ROOT
from snakelab import course
from snakelab.grading import CHAPTERS

# a chapter may have several lecture notebooks, 08_… then 08b_… (suffix letters after the number)
LECTURES = sorted((ROOT / "notebooks").glob("[0-9][0-9]*_*.ipynb"))
SOLUTIONS = sorted((ROOT / "solutions").glob("[0-9][0-9]_*.ipynb"))
EXERCISES = sorted((ROOT / "exercises").glob("[0-9][0-9]_*.ipynb"))
COMMITTED = LECTURES + SOLUTIONS + EXERCISES + sorted((ROOT / "tests" / "fixtures").glob("*.ipynb"))


def _code(path):
    return [c.source for c in nbformat.read(path, as_version=4).cells if c.cell_type == "code"]


# -- the build -------------------------------------------------------------------------------
def test_strip_solution_replaces_the_block_by_a_stub_at_its_indentation():
    src = ("# Exercise 4.2: add one\n"
           "def f(x):\n"
           "    y = x\n"
           "    # BEGIN SOLUTION\n"
           "    y = x + 1\n"
           "    # END SOLUTION\n"
           "    return y\n")
    out = course.strip_solution(src)
    assert "x + 1" not in out and "SOLUTION" not in out
    assert '    raise NotImplementedError("Exercise 4.2: add one")' in out
    assert out.startswith("# Exercise 4.2: add one\ndef f(x):\n    y = x\n")
    assert out.endswith("    return y\n")
    assert course.strip_solution("x = 1") == "x = 1"


@pytest.mark.parametrize("bad", [
    "# Exercise 1.1: t\n# BEGIN SOLUTION\nx = 1\n",                        # no END
    "# Exercise 1.1: t\nx = 1\n# END SOLUTION\n",                          # no BEGIN
    "# Exercise 1.1: t\n# BEGIN SOLUTION\n# BEGIN SOLUTION\n# END SOLUTION\n",
    "# BEGIN SOLUTION\nx = 1\n# END SOLUTION\n",                           # no exercise line
])
def test_malformed_solution_blocks_are_rejected(bad):
    with pytest.raises(course.BuildError):
        course.strip_solution(bad)


def test_nbgrader_style_markers_and_two_exercises_in_a_cell_never_leak():
    """Found by a probe: ``### BEGIN SOLUTION`` (nbgrader's own) and a marker with text after
    it were copied into the exercise verbatim; two exercises in one cell both got the first's
    stub."""
    src = ("# Exercise 2.1: first\n### BEGIN SOLUTION\nreturn 42  # SECRET\n### END SOLUTION\n"
           "# Exercise 2.2: second\n# BEGIN SOLUTION (reference)\nreturn 43  # SECRET\n"
           "# END SOLUTION\n")
    out = course.strip_solution(src)
    assert "SECRET" not in out and "SOLUTION" not in out
    assert out.count('raise NotImplementedError("Exercise 2.1: first")') == 1
    assert out.count('raise NotImplementedError("Exercise 2.2: second")') == 1
    with pytest.raises(course.BuildError, match="names a solution marker but is none"):
        course.strip_solution("# Exercise 1.1: t\nx = 1  # BEGIN SOLUTION\ny = 2  # END SOLUTION\n")


def test_committed_exercises_match_a_fresh_build(capsys):
    assert course.main(["build", "--check"]) == 0
    assert "up to date" in capsys.readouterr().out


def test_check_detects_stale_missing_and_extra_exercises(tmp_path, capsys):
    shutil.copytree(ROOT / "solutions", tmp_path / "solutions")
    assert course.main(["build", "--root", str(tmp_path)]) == 0
    assert course.main(["build", "--check", "--root", str(tmp_path)]) == 0
    target = tmp_path / "exercises" / SOLUTIONS[0].name
    nb = nbformat.read(target, as_version=4)
    nb.cells[-1].source += "\n# a hand edit"
    nbformat.write(nb, target)
    assert course.main(["build", "--check", "--root", str(tmp_path)]) == 1
    target.unlink()
    assert course.main(["build", "--check", "--root", str(tmp_path)]) == 1
    course.main(["build", "--root", str(tmp_path)])
    shutil.copy(target, tmp_path / "exercises" / "99_extra.ipynb")
    assert course.main(["build", "--check", "--root", str(tmp_path)]) == 1
    out = capsys.readouterr().out
    assert "differs" in out and "missing" in out and "no solution notebook" in out


def test_cli_course_build_check():
    from snakelab.cli import main

    assert main(["course", "build", "--check"]) == 0


@pytest.mark.parametrize("path", SOLUTIONS, ids=lambda p: p.name)
def test_every_graded_exercise_has_a_solution_and_a_stub(path):
    chapter = int(path.name[:2])
    sol = "\n".join(_code(path))
    stub = "\n".join(_code(ROOT / "exercises" / path.name))
    assert "BEGIN SOLUTION" not in stub and "END SOLUTION" not in stub
    assert len(CHAPTERS[chapter]) >= 3
    for ex in CHAPTERS[chapter]:
        assert f"def {ex.name}(" in sol and f"def {ex.name}(" in stub
        assert f'raise NotImplementedError("Exercise {ex.id}: ' in stub
        assert f'check("{ex.id}", {ex.name})' in sol
    assert f"grade({chapter}, globals())" in sol.splitlines()[-1]


# -- the committed form ----------------------------------------------------------------------
def test_there_are_notebooks_to_check():
    assert [p.name[:2] for p in LECTURES][:4] == ["00", "01", "02", "03"]
    assert [p.name for p in SOLUTIONS] == [p.name for p in EXERCISES]
    assert len(SOLUTIONS) >= 3
    # every chapter with a solution notebook has a lecture notebook of the same number
    assert {p.name[:2] for p in SOLUTIONS} <= {p.name[:2] for p in LECTURES}


def _as_tracked(path):
    """The notebook as git stores it (the index: after the clean filter, when one is set up),
    or the file itself where there is no git or the file is not tracked yet."""
    import subprocess

    rel = path.relative_to(ROOT).as_posix()
    try:
        proc = subprocess.run(["git", "-C", str(ROOT), "show", f":{rel}"], capture_output=True,
                              text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired):
        return nbformat.read(path, as_version=4)
    if proc.returncode != 0:
        return nbformat.read(path, as_version=4)
    return nbformat.reads(proc.stdout, as_version=4)


@pytest.mark.parametrize("path", COMMITTED, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_committed_notebooks_have_no_outputs(path):
    nb = _as_tracked(path)
    nbformat.validate(nb)
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [], f"{path.name}: a cell has outputs"
            assert cell.execution_count is None, f"{path.name}: a cell has an execution count"
    assert nb.metadata.get("kernelspec", {}).get("name") == "python3"


def _packed_statements(source: str) -> list[int]:
    """Lines of a cell where ``;`` separates two statements on one line (a trailing ``;``, which
    only hides a value, is allowed)."""
    import io
    import tokenize

    toks = list(tokenize.generate_tokens(io.StringIO(source).readline))
    end = (tokenize.NEWLINE, tokenize.NL, tokenize.COMMENT, tokenize.ENDMARKER)
    return [t.start[0] for t, nxt in zip(toks, toks[1:])
            if t.type == tokenize.OP and t.string == ";" and nxt.type not in end]


# The course's rule: no plotting or model logic in a cell that the package could hold, and no
# cell made short by packing statements with ";". Every notebook, solution and exercise follows it.
UNPACKED = LECTURES + SOLUTIONS + EXERCISES


@pytest.mark.parametrize("path", UNPACKED, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_cells_do_not_pack_statements_with_semicolons(path):
    assert _packed_statements("x = 1; y = 2\nz = 3") == [1]
    assert _packed_statements('interact(f, a=1);\ns = "a; b"') == []
    for cell in nbformat.read(path, as_version=4).cells:
        if cell.cell_type == "code":
            assert not _packed_statements(cell.source), f"{path.name}: packed cell:\n{cell.source}"


_FIGURE_NAME = re.compile(r"^(ax|axes|fig)\d*$")


def _root_name(node):
    """The name a chain like ``axes[0].plot`` or ``plt.gca().xaxis`` starts from, or None."""
    import ast

    while isinstance(node, (ast.Attribute, ast.Subscript, ast.Call)):
        node = node.func if isinstance(node, ast.Call) else node.value
    return node.id if isinstance(node, ast.Name) else None


def _drawing_code(source: str, lecture: bool = True) -> list[str]:
    """What in a cell draws or defines what the package should hold: attribute use of a figure
    or axes (``ax.``, ``axes[0].``, ``fig.``), any ``plt.`` call but ``plt.show()``, and, in a
    lecture, a ``def`` or ``class`` other than the slider function passed to ``interact(...)``
    (whose body may call, print and branch, but not loop)."""
    import ast

    tree = ast.parse(source)
    found = []
    interacted = {node.args[0].id for node in ast.walk(tree)
                  if isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                  and node.func.id == "interact" and node.args and isinstance(node.args[0], ast.Name)}
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute):
            root = _root_name(node.value)
            if root is not None and _FIGURE_NAME.match(root) and isinstance(node.value, ast.Name):
                found.append(f"line {node.lineno}: {root}.{node.attr}")
            if root == "plt" and isinstance(node.value, ast.Name) and node.attr != "show":
                found.append(f"line {node.lineno}: plt.{node.attr}")
            if isinstance(node.value, ast.Subscript) and root is not None and _FIGURE_NAME.match(root):
                found.append(f"line {node.lineno}: {root}[...].{node.attr}")
        if lecture and isinstance(node, ast.ClassDef):
            found.append(f"line {node.lineno}: class {node.name}")
        if lecture and isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            loops = [n for n in ast.walk(node) if isinstance(n, (ast.For, ast.While))]
            if node.name not in interacted or loops:
                found.append(f"line {node.lineno}: def {node.name}")
    return found


def test_drawing_code_detector():
    assert _drawing_code("fig, ax = plt.subplots()\nax.plot(x, y)\nplt.show()") == [
        "line 1: plt.subplots", "line 2: ax.plot"]
    assert _drawing_code("axes[1].set(xlabel='t')") == ["line 1: axes[...].set"]
    assert _drawing_code("plt.xlabel('t')\nplt.gca().set_aspect('equal')") == [
        "line 1: plt.xlabel", "line 2: plt.gca"]
    assert _drawing_code("def helper(x):\n    return x") == ["line 1: def helper"]
    assert _drawing_code("def f(a=1):\n    for k in a:\n        g(k)\ninteract(f, a=1)") == [
        "line 1: def f"]
    slider = "def show(a=1):\n    if a:\n        demo(a)\n    plt.show()\n\n\ninteract(show, a=1);"
    assert _drawing_code(slider) == []
    assert _drawing_code("fig = draw_hierarchy()\nplt.show()") == []
    assert _drawing_code("def curve(x):\n    return x", lecture=False) == []


@pytest.mark.parametrize("path", LECTURES + SOLUTIONS + EXERCISES,
                         ids=lambda p: f"{p.parent.name}/{p.name}")
def test_cells_hold_no_drawing_code(path):
    """The notebook explains, the package computes: a figure is one call of a
    ``snakelab.widgets`` function, followed by ``plt.show()``. In a lecture the only function a
    cell defines is the thin slider wrapper handed to ``interact``; in the exercises the
    functions the student writes are the point."""
    lecture = path.parent.name == "notebooks"
    for cell in nbformat.read(path, as_version=4).cells:
        if cell.cell_type == "code":
            found = _drawing_code(cell.source, lecture=lecture)
            assert not found, f"{path.parent.name}/{path.name}: {found} in:\n{cell.source}"


@pytest.mark.parametrize("path", LECTURES + SOLUTIONS, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_notebooks_follow_the_skeleton(path):
    nb = nbformat.read(path, as_version=4)
    text = "\n".join(c.source for c in nb.cells)
    for must in ("Estimated time", "## Setup", "version_report()"):
        assert must in text, f"{path.name} lacks {must!r}"
    if path.parent.name == "notebooks":
        assert "Learning objectives" in text and "## Think!" in text and "## Summary" in text
        assert "$$" in text
    if path.parent.name == "notebooks" and not path.name.startswith("00"):
        assert "interact(" in text and "FloatSlider(" in text and "description=" in text
        demo = [c.source for c in nb.cells if "interact(" in c.source][0]
        assert "plt.show()" in demo
        i = [k for k, c in enumerate(nb.cells) if "interact(" in c.source][0]
        assert "_demo(" in nb.cells[i - 1].source and "plt.show()" in nb.cells[i - 1].source
    if path.parent.name == "solutions":
        assert "## How this is graded" in nb.cells[-2].source


def test_overview_draws_the_hierarchy_with_matplotlib():
    text = "\n".join(_code(ROOT / "notebooks" / "00_overview.ipynb"))
    assert "draw_hierarchy()" in text
    assert not re.search(r"\.(png|jpe?g|svg|gif)\b", text)


# -- widgets ---------------------------------------------------------------------------------
def test_draw_hierarchy_has_every_stage():
    import importlib

    from snakelab.widgets import HIERARCHY, draw_hierarchy

    fig = draw_hierarchy()
    texts = {t.get_text() for t in fig.axes[0].texts}
    assert all(name in texts for name, _, _ in HIERARCHY)
    # every box names the subpackages that implement it, and they exist
    for name, _, packages in HIERARCHY:
        names = [p.strip() for p in packages.split(",")]
        assert names and all(names), f"box {name!r} names no subpackage"
        for pkg in names:
            assert importlib.import_module(f"snakelab.{pkg}").__file__.endswith("__init__.py"), (
                f"box {name!r}: snakelab.{pkg} is not a subpackage")


def test_gait_demo_converts_slider_units_and_reports_the_run_speed():
    from snakelab.analysis import forward_speed
    from snakelab.widgets import gait_demo

    demo = gait_demo(amplitude_deg=30.0, frequency_hz=0.5, phase_lag_deg=45.0, startup_rate=1.0,
                     duration=2.5)
    p = demo.params
    assert p.amplitude == pytest.approx(math.radians(30.0))
    assert p.temporal_frequency == pytest.approx(math.pi)
    assert p.phase_lag == pytest.approx(math.pi / 4) and p.startup_rate == 1.0
    assert demo.speed == pytest.approx(forward_speed(demo.record.t, demo.record.com_xy, p.period))
    assert demo.speed > 0.3 and demo.record.com_xy[-1, 0] > 0.5      # moves forward (+x)
    assert len(demo.figure.axes) >= 3


def test_radius_experiment_agrees_with_the_mean_theory_and_exposes_the_head_erratum():
    from snakelab.widgets import radius_experiment

    mean = radius_experiment([3.0, -3.0], amplitude_deg=30.0, reference="mean", duration=4.0)
    head = radius_experiment([3.0], amplitude_deg=30.0, reference="head", duration=4.0)
    np.testing.assert_allclose(mean.measured, mean.wanted, rtol=0.15)
    assert np.sign(mean.bias).tolist() == [1.0, -1.0]
    assert 1.2 < head.measured[0] / head.wanted[0] < 1.7


def test_steering_demo_numbers():
    from snakelab.gait import effective_length
    from snakelab.widgets import MODULE_LENGTH, steering_demo

    demo = steering_demo(radius=4.0, amplitude_deg=30.0, duration=4.0)
    assert demo.predicted == pytest.approx(4.0)
    a, b, n = math.radians(30.0), 2 * math.pi / 9, 8
    ratio = n * effective_length(a, b, n, MODULE_LENGTH, "head") / effective_length(a, b, n, MODULE_LENGTH)
    assert demo.printed / demo.predicted == pytest.approx(ratio)
    assert demo.measured == pytest.approx(4.0, rel=0.15)


def test_head_helpers_show_regulation_and_compensation():
    from snakelab.widgets import head_demo, head_yaw_experiment

    amps = head_yaw_experiment([(1, 1, False), (0.5, 1, False), (0.2, 1, False), (1, 1, True)])
    assert amps[0] > amps[1] > amps[2]
    assert 45.0 < amps[0] < 70.0
    assert amps[3] < 0.1 * amps[0]                                   # ≥ 90 % reduction
    demo = head_demo(0.5, 1.0, False)
    assert demo.amplitude_deg == pytest.approx(amps[1])


def test_python_dash_m_entry_point():
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-m", "snakelab.course", "build", "--check"],
                          capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "up to date" in proc.stdout


def test_git_filter_keeps_outputs_out_of_git_and_the_ids_in(tmp_path):
    """``python -m snakelab.course git-filter`` in a fresh repository: a notebook run in place
    is stored without outputs, with its cell ids, and a clean one is stored byte for byte."""
    import shutil
    import subprocess

    pytest.importorskip("nbstripout", reason="nbstripout is not installed (the docs extra)")
    if shutil.which("git") is None:
        pytest.skip("git is not on PATH")
    from snakelab.course import main

    def git(*args):
        return subprocess.run(["git", "-C", str(tmp_path), *args], capture_output=True,
                              text=True, check=True).stdout

    git("init", "-q")
    shutil.copy(ROOT / ".gitattributes", tmp_path / ".gitattributes")
    assert main(["git-filter", "--root", str(tmp_path)]) == 0
    clean = LECTURES[1]
    shutil.copy(clean, tmp_path / "clean.ipynb")
    nb = nbformat.read(clean, as_version=4)
    code = next(c for c in nb.cells if c.cell_type == "code")
    code.outputs = [nbformat.v4.new_output("stream", name="stdout", text="ran\n")]
    code.execution_count = 3
    nbformat.write(nb, tmp_path / "ran.ipynb")
    git("add", "clean.ipynb", "ran.ipynb")
    assert git("show", ":clean.ipynb") == clean.read_text()
    stored = nbformat.reads(git("show", ":ran.ipynb"), as_version=4)
    assert all(c.outputs == [] and c.execution_count is None
               for c in stored.cells if c.cell_type == "code")
    assert [c.id for c in stored.cells] == [c.id for c in nb.cells]
    assert "ran" in (tmp_path / "ran.ipynb").read_text()      # the working copy keeps them


def test_git_filter_outside_a_repository_is_a_clear_error(tmp_path, capsys):
    pytest.importorskip("nbstripout", reason="nbstripout is not installed (the docs extra)")
    from snakelab.course import main

    assert main(["git-filter", "--root", str(tmp_path)]) == 2
    assert "git work tree" in capsys.readouterr().err


def test_the_notebook_cache_treats_a_damaged_copy_as_missing(tmp_path):
    """Found by a probe: a damaged copy under a current key raised NotJSONError (and the copy
    was not written atomically, so a cut write left exactly that); a plain dict was stored as
    an invalid notebook."""
    import nbformat

    from snakelab.course.notebook_cache import load_executed, store_executed

    src = tmp_path / "nb.ipynb"
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("1 + 1")])
    nbformat.write(nb, src)
    cache = tmp_path / "cache"
    copy = store_executed(src, nb, cache)
    assert load_executed(src, cache).cells[0].source == "1 + 1"
    copy.write_text("{ not json")
    assert load_executed(src, cache) is None
    with pytest.raises(TypeError, match="NotebookNode"):
        store_executed(src, {"cells": []}, cache)
    assert [p.name for p in cache.iterdir() if p.suffix not in (".ipynb", ".key")] == []
