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

LECTURES = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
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


@pytest.mark.parametrize("path", COMMITTED, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_committed_notebooks_have_no_outputs_and_short_cells(path):
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [], f"{path.name}: a cell has outputs"
            assert cell.execution_count is None, f"{path.name}: a cell has an execution count"
            assert len(cell.source.splitlines()) <= 16, f"{path.name}: cell too long:\n{cell.source}"
    assert nb.metadata.get("kernelspec", {}).get("name") == "python3"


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
