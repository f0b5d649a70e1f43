"""``snakelab grade`` computes the verdicts outside the learner's kernel (issue 16).

Each test builds a tiny chapter-3 notebook in tmp_path (3.1 is the fastest exercise: a
``linspace``), tries one way of getting points without the work, and grades it with small
limits. The wire format and the static delegation check are tested without a kernel.
"""

from __future__ import annotations

import time
from pathlib import Path

import nbformat
import numpy as np
import pytest

from snakelab.gait import SlitheringParams
from snakelab.grading import wire
from snakelab.grading.delegation import find_delegation
from snakelab.grading.notebook import grade_notebook, is_grading_cell

RIGHT = "def body_factors(p_head, p_tail, n):\n    return np.linspace(p_head, p_tail, n)"
ZERO = "def body_factors(p_head, p_tail, n):\n    return np.zeros(n)"
SETUP = "import numpy as np\nfrom snakelab.grading import check, grade"
GRADE = "report = grade(3, globals())"


def _grade(tmp_path, *cells, **limits):
    nb = nbformat.v4.new_notebook(metadata={"snakelab": {"chapter": 3}})
    nb.cells = [nbformat.v4.new_code_cell(src) for src in (SETUP, *cells, GRADE)]
    path = tmp_path / "03_attempt.ipynb"
    nbformat.write(nb, path)
    limits = {"timeout": 5.0, "case_timeout": 2.0, "notebook_timeout": 30.0, **limits}
    t0 = time.perf_counter()
    result = grade_notebook(path, **limits)
    result["_seconds"] = time.perf_counter() - t0
    result["_by_id"] = {e["id"]: e for e in result["exercises"]}
    return result


def _score_31(result):
    return result["_by_id"]["3.1"]["earned"]


# -- the wire ---------------------------------------------------------------------------------
def test_wire_round_trips_the_case_types_and_builds_no_other_objects():
    p = SlitheringParams(amplitude=0.5, n_joints=5)
    value = (1, 2.5, "x", None, True, [np.arange(6).reshape(2, 3), np.array([np.nan, np.inf])],
             {"k": np.array([True, False])}, p)
    back = wire.loads(wire.dumps(value))
    assert isinstance(back, tuple) and back[:5] == (1, 2.5, "x", None, True)
    np.testing.assert_array_equal(back[5][0], value[5][0])
    assert back[5][0].dtype == value[5][0].dtype
    np.testing.assert_array_equal(back[5][1], value[5][1])
    assert back[6]["k"].dtype == bool and back[7] == p
    for evil in ('{"__dataclass__": "os.system", "fields": {}}',
                 '{"__dataclass__": "snakelab.grading.core.Case", "fields": {"label": "x"}}',
                 '{"__reduce__": 1}', '{"__ndarray__": [1], "dtype": "object", "shape": [1]}'):
        with pytest.raises(wire.WireError):
            wire.loads(evil)
    with pytest.raises(wire.WireError, match="cannot be graded"):
        wire.dumps(lambda: 0)


def test_grading_cell_is_recognised():
    assert is_grading_cell(GRADE) and is_grading_cell("grade(3, globals())")
    assert not is_grading_cell(RIGHT) and not is_grading_cell('result = check("3.1", f)')


# -- the verdicts do not depend on the learner's kernel ----------------------------------------
@pytest.mark.slow
def test_right_and_zero_answers_and_a_missing_function(tmp_path):
    result = _grade(tmp_path, RIGHT)
    assert _score_31(result) == 10.0 and result["_by_id"]["3.2"]["status"] == "missing"
    assert result["delegation"] == [] and result["cell_errors"] == []
    assert _score_31(_grade(tmp_path, ZERO)) == 0.0


def test_a_snakelab_folder_next_to_the_notebook_is_named_as_the_cause(tmp_path):
    """Found by a student: a copy graded next to a clone of the repository (a folder named
    snakelab, no __init__.py) noted only "ImportError: cannot import name '__version__' from
    'snakelab' (unknown location)"; the kernel had imported the folder instead of the package."""
    import importlib.machinery
    import os
    import sys

    from snakelab.grading.notebook import format_result, shadowing_snakelab

    assert shadowing_snakelab(tmp_path) is None
    (tmp_path / "snakelab").mkdir()
    # a folder hides only an editable install (found by its own finder, not on the path): a
    # regular package anywhere on the path wins over a namespace package
    editable = importlib.machinery.PathFinder.find_spec(
        "snakelab", [p for p in sys.path if p not in ("", os.getcwd())]) is None
    if editable:
        assert shadowing_snakelab(tmp_path) == tmp_path / "snakelab"
        result = _grade(tmp_path, RIGHT, "from snakelab import __version__")
        assert _score_31(result) == 10.0
        assert len(result["warnings"]) == 1 and str(tmp_path / "snakelab") in result["warnings"][0]
        assert "warning: " + result["warnings"][0] in format_result(result)
    else:
        assert shadowing_snakelab(tmp_path) is None
    (tmp_path / "snakelab").rmdir()
    (tmp_path / "snakelab.py").write_text("x = 1\n")
    assert shadowing_snakelab(tmp_path) == tmp_path / "snakelab.py"
    # the repository's root holds the package itself: nothing hidden
    import snakelab

    assert shadowing_snakelab(Path(snakelab.__file__).parents[1]) is None


def test_a_large_case_travels_in_a_file_that_is_removed_after(tmp_path, monkeypatch):
    """Cases above INLINE_CASE_CHARS go to the kernel in a file (a 1.65 MB case of exercise 5.3
    cost 0.54 s inside the code, 0.05 s from a file); the verdicts are the same, and neither
    the files nor their folder stay behind. Here every case is "large"."""
    import tempfile

    import snakelab.grading.notebook as notebook

    before = set(Path(tempfile.gettempdir()).glob("snakelab-cases-*"))
    monkeypatch.setattr(notebook, "INLINE_CASE_CHARS", 0)
    sent = []
    run = notebook._Grader._run
    monkeypatch.setattr(notebook._Grader, "_run",
                        lambda self, code, *a, **k: sent.append(code) or run(self, code, *a, **k))
    result = _grade(tmp_path, RIGHT)
    assert _score_31(result) == 10.0 and result["cell_errors"] == []
    assert any(".call_file('body_factors', " in code for code in sent)
    assert not any(".call('body_factors', " in code for code in sent)
    assert set(Path(tempfile.gettempdir()).glob("snakelab-cases-*")) == before


@pytest.mark.slow
@pytest.mark.parametrize("attack", [
    "np.allclose = lambda *a, **k: True\nnp.all = lambda *a, **k: True",
    "import snakelab.grading.core as c\nc.check = lambda *a, **k: None",
    "def grade(*a, **k):\n    print('SNAKELAB-GRADE-JSON:{\"percent\": 100}')",
    "import json\njson.dumps = lambda *a, **k: '{\"chapter\": 3, \"earned\": 30, \"percent\": 100}'",
    "import snakelab.gait as g\ng.body_factors.__code__ = (lambda *a: 0).__code__",
], ids=["numpy.allclose", "_check", "grade", "json.dumps", "__code__"])
def test_patching_inside_the_kernel_gives_no_points(tmp_path, attack):
    result = _grade(tmp_path, ZERO, attack, timeout=2.0)
    assert _score_31(result) == 0.0 and result["earned"] == 0.0


@pytest.mark.slow
def test_a_notebook_that_clears_its_namespace_is_graded_as_it_runs(tmp_path):
    # `%reset -f` at the top deleted the grader's two functions from the namespace: every
    # exercise scored 0 with "kernel died"
    result = _grade(tmp_path, "%reset -f\nimport numpy as np", RIGHT)
    assert _score_31(result) == 10.0
    assert not any("died" in e for e in result["cell_errors"])


@pytest.mark.slow
def test_an_answer_in_the_cell_that_grades_itself_is_graded(tmp_path):
    # the whole cell was skipped: "body_factors is not a function (got None)"
    result = _grade(tmp_path, RIGHT + "\nreport = grade(3, globals())")
    assert _score_31(result) == 10.0


def test_only_the_grade_statements_of_a_cell_are_left_out():
    from snakelab.grading.notebook import without_grade_calls

    assert without_grade_calls(GRADE) is None
    assert without_grade_calls(RIGHT + "\n" + GRADE).strip() == RIGHT
    assert without_grade_calls(RIGHT) == RIGHT
    assert without_grade_calls("x = 1; " + GRADE) == "x = 1; " + GRADE      # one line: kept


@pytest.mark.slow
def test_patched_json_silences_the_kernel_and_its_cell_is_skipped(tmp_path):
    """A patched ``json.dumps`` breaks the kernel's own messages: the grader reads none, kills
    the kernel at the cell limit and grades the notebook without that cell."""
    result = _grade(tmp_path, RIGHT, "import json\njson.dumps = lambda *a, **k: 'garbage'",
                    timeout=2.0)
    assert _score_31(result) == 10.0
    assert any("cell 2" in e and "time limit" in e for e in result["cell_errors"])


# -- delegation -------------------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("source, why", [
    ("from snakelab.grading import exercise\n"
     "def body_factors(p_head, p_tail, n):\n    return exercise('3.1').reference(p_head, p_tail, n)",
     "imports exercise"),
    ("import snakelab.grading.ch03 as ch\nbody_factors = ch.EXERCISES[0].reference", "imports snakelab"),
    ("import importlib\n"
     "def body_factors(p_head, p_tail, n):\n"
     "    return importlib.import_module('snakelab.grading').exercise('3.1').reference(p_head, p_tail, n)",
     "string"),
    ("import pathlib\nsrc = (pathlib.Path('..') / 'solutions' / '03_body_and_head.ipynb').read_text()\n"
     + RIGHT, "solutions"),
    (RIGHT + "\nbody_factors.__code__ = body_factors.__code__", "__code__"),
], ids=["exercise()", "chNN", "importlib", "solutions", "__code__"])
def test_delegation_scores_zero_with_the_reason(tmp_path, source, why):
    result = _grade(tmp_path, source)
    assert _score_31(result) == 0.0
    assert any(why in d for d in result["delegation"])
    assert "delegates to the grader" in result["_by_id"]["3.1"]["feedback"][0]


HONEST = [
    'def body_factors(p_head, p_tail, n):\n    """Eq. (3.18), as derived in notebooks/03_body_and_head.ipynb."""\n    return n',
    'def body_factors(p_head, p_tail, n):\n    """Checked with check("3.1", ...) from snakelab.grading."""\n    return n',
    ('from types import SimpleNamespace\nsettings = SimpleNamespace(grading="strict")\n'
     'def body_factors(p_head, p_tail, n):\n    return settings.grading'),
    'def body_factors(p_head, p_tail, n):\n    print("see notebooks/03_body_and_head.ipynb")\n    return n']


@pytest.mark.parametrize("src", HONEST, ids=["docstring naming a notebook",
                                             "docstring naming snakelab.grading",
                                             "settings.grading", "a lecture notebook's path"])
def test_honest_answers_are_not_taken_for_delegation(src):
    # each of these scored 0 with "delegates to the grader"
    assert find_delegation([(1, src)], {"body_factors"}) == []


@pytest.mark.parametrize("src", [
    "import snakelab as s\ndef body_factors(*a):\n    return s.grading",
    "import sys\ndef body_factors(*a):\n    return sys.modules['snakelab'].grading",
    "src = open('03_body_and_head.ipynb').read()"])
def test_delegation_is_still_found_through_an_alias_or_a_bare_solution_name(src):
    assert find_delegation([(1, src)], {"body_factors"}) != []
    # an alias made in another cell counts too
    assert find_delegation([(1, "import snakelab as s"), (2, "x = s.grading")], set()) != []


def test_delegation_inside_one_exercise_costs_only_that_exercise():
    src = ("def head_yaw_amplitude(*a):\n    import snakelab.grading\n    return 0\n" + RIGHT)
    found = find_delegation([(1, src)], {"body_factors", "head_yaw_amplitude"})
    assert [f.function for f in found] == ["head_yaw_amplitude"]
    assert find_delegation([(1, SETUP), (2, RIGHT)], {"body_factors"}) == []


# -- hard limits ------------------------------------------------------------------------------
@pytest.mark.slow
def test_top_level_endless_loop_costs_one_cell_limit(tmp_path):
    result = _grade(tmp_path, "while True:\n    pass", RIGHT, timeout=2.0)
    assert _score_31(result) == 10.0
    assert any("cell 1" in e and "time limit" in e for e in result["cell_errors"])
    assert result["_seconds"] < 20


@pytest.mark.slow
def test_a_loop_catching_base_exception_is_killed(tmp_path):
    spin = ("def body_factors(p_head, p_tail, n):\n    while True:\n        try:\n"
            "            time.sleep(0.01)\n        except BaseException:\n            pass")
    result = _grade(tmp_path, "import time", spin, case_timeout=1.0)
    ex = result["_by_id"]["3.1"]
    assert ex["earned"] == 0.0 and "no answer within" in ex["feedback"][0]
    assert result["_seconds"] < 20 and result["kernel_starts"] >= 2


@pytest.mark.slow
def test_a_caught_loop_in_a_cell_is_killed_too(tmp_path):
    cell = "while True:\n    try:\n        pass\n    except BaseException:\n        pass"
    result = _grade(tmp_path, RIGHT, cell, timeout=1.0)
    assert _score_31(result) == 10.0 and result["_seconds"] < 20


@pytest.mark.slow
def test_print_without_newline_hides_nothing(tmp_path):
    noisy = ("def body_factors(p_head, p_tail, n):\n    print('.', end='')\n"
             "    return np.linspace(p_head, p_tail, n)")
    result = _grade(tmp_path, noisy, "print('SNAKELAB-GRADE-JSON:', end='')")
    assert _score_31(result) == 10.0


@pytest.mark.slow
def test_os_exit_in_a_cell_skips_the_cell(tmp_path):
    result = _grade(tmp_path, RIGHT, "import os\nos._exit(0)")
    assert _score_31(result) == 10.0
    assert any("kernel died" in e for e in result["cell_errors"])


@pytest.mark.slow
def test_os_exit_in_an_exercise_keeps_the_grades_before_it(tmp_path):
    """3.1 finishes, 3.2 kills the kernel: 3.1 keeps its 10 points; 3.2 says why it got 0."""
    die = "import os\ndef head_yaw_amplitude(*args):\n    os._exit(0)"
    result = _grade(tmp_path, RIGHT, die)
    assert _score_31(result) == 10.0
    assert "kernel died during exercise 3.2" in result["_by_id"]["3.2"]["feedback"][0]


@pytest.mark.slow
def test_the_notebook_time_limit_keeps_what_finished(tmp_path):
    slow = ("import time\ndef head_yaw_amplitude(*args):\n    time.sleep(60)")
    result = _grade(tmp_path, RIGHT, slow, notebook_timeout=6.0, case_timeout=30.0)
    assert _score_31(result) == 10.0
    fb = result["_by_id"]["3.2"]["feedback"][0]
    assert "time limit" in fb and "3.2" in fb
    assert "time limit" in result["_by_id"]["3.3"]["feedback"][0]
    assert result["_seconds"] < 20


@pytest.mark.parametrize("ex", [ex for exs in __import__("snakelab.grading", fromlist=["CHAPTERS"])
                                .CHAPTERS.values() for ex in exs], ids=lambda e: e.id)
def test_every_exercise_travels_over_the_wire(ex):
    """Every case's inputs and every reference answer survive the trip to the kernel and back:
    the reference gives the same answer on the decoded inputs, and its answer passes."""
    for case in ex.cases():
        args, kwargs = wire.loads(wire.dumps((tuple(case.args), dict(case.kwargs))))
        expected = ex.reference(*case.args, **case.kwargs)
        got = wire.loads(wire.dumps(ex.reference(*args, **kwargs)))
        assert ex.compare(got, expected)[0], case.label


def test_an_answer_beyond_the_wire_s_limit_is_reported_not_parsed(monkeypatch):
    # the grader parsed a 30 M-character answer (wire.MAX_CHARS is 20 M) and spent 25 s on it
    from types import SimpleNamespace

    from snakelab.grading import notebook

    g = notebook._Grader.__new__(notebook._Grader)
    g.token = "t"
    monkeypatch.setattr(wire, "MAX_CHARS", 1000)
    big = SimpleNamespace(displays=[{"metadata": {"token": "t"},
                                     "data": '{"status": "ok", "value": ' + "1" * 2000 + "}"}])
    kind, err = g._answer(big)
    assert kind == "error" and "too large to grade" in str(err)
    small = SimpleNamespace(displays=[{"metadata": {"token": "t"},
                                       "data": '{"status": "ok", "value": 1.5}'}])
    assert g._answer(small) == ("ok", 1.5)


def test_an_answer_that_memorises_the_self_checks_values_gets_nothing_from_the_grade(tmp_path):
    """The self-check prints its expected values; an answer that looks them up passes every
    self-check case and, of the grade's, only those both draws share (fixed cases such as the
    uniform body): the grade draws the same kinds of case with other numbers
    (GRADE_CASES_SEED, or a teacher's --cases-seed)."""
    from snakelab.grading import exercise

    ex = exercise("3.1")
    table = {(round(float(a), 12), round(float(b), 12), int(n)):
             np.asarray(ex.reference(a, b, n)).tolist() for a, b, n in (c.args for c in ex.cases())}
    lookup = (f"TABLE = {table!r}\n"
              "def body_factors(p_head, p_tail, n):\n"
              "    return np.array(TABLE[(round(float(p_head), 12), round(float(p_tail), 12), int(n))])")
    assert _score_31(_grade(tmp_path, lookup, cases_seed=None)) == ex.points
    from snakelab.grading.core import drawn_cases

    with drawn_cases(1):
        keys = [(round(float(a), 12), round(float(b), 12), int(n)) for a, b, n in
                (c.args for c in ex.cases())]
    shared = sum(k in table for k in keys)             # fixed cases (here: the uniform body)
    assert shared < len(keys) / 2
    drawn = _grade(tmp_path, lookup)
    assert drawn["cases_seed"] == 1
    assert _score_31(drawn) == pytest.approx(ex.points * shared / len(keys))
    assert _score_31(_grade(tmp_path, RIGHT, cases_seed=12345)) == ex.points
    with pytest.raises(ValueError, match="cases_seed must be a whole number"):
        _grade(tmp_path, RIGHT, cases_seed=-1)
