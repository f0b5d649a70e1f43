"""The grading engine and the exercises of chapters 1–3 (no notebook kernels here)."""

from __future__ import annotations

import dataclasses
import json
import threading
import time

import numpy as np
import pytest

from snakelab.grading import CHAPTERS, Case, Exercise, call_with_timeout, check, close, exercise, grade
from snakelab.grading.core import fmt

ALL = [ex for exs in CHAPTERS.values() for ex in exs]


def _stub(*args, **kwargs):
    raise NotImplementedError("Exercise 9.9: not done")


def _spin(*args, **kwargs):
    while True:
        pass


# -- running learner code -------------------------------------------------------------------
def test_call_with_timeout_returns_value_and_error():
    assert call_with_timeout(lambda a, b=1: a + b, (2,), {"b": 3}, 1.0) == ("ok", 5)
    kind, exc = call_with_timeout(lambda: 1 / 0, timeout=1.0)
    assert kind == "error" and isinstance(exc, ZeroDivisionError)
    kind, exc = call_with_timeout(lambda: (_ for _ in ()).throw(SystemExit(3)), timeout=1.0)
    assert kind == "error" and isinstance(exc, SystemExit)        # even SystemExit is caught


def test_endless_loop_times_out_and_is_stopped():
    before = threading.active_count()
    t0 = time.perf_counter()
    assert call_with_timeout(_spin, timeout=0.2) == ("timeout", None)
    assert time.perf_counter() - t0 < 5.0
    deadline = time.perf_counter() + 3.0
    while threading.active_count() > before and time.perf_counter() < deadline:
        time.sleep(0.05)
    assert threading.active_count() == before                     # the loop was stopped


# -- every exercise --------------------------------------------------------------------------
@pytest.mark.parametrize("ex", ALL, ids=lambda e: e.id)
def test_reference_scores_full_marks(ex):
    res = check(ex, ex.reference, verbose=False)
    assert res.earned == ex.points and res.status == "passed"
    assert len(res.cases) >= 3 and all(c.message.startswith("✓") for c in res.cases)


@pytest.mark.parametrize("ex", ALL, ids=lambda e: e.id)
def test_cases_are_seeded_and_reproducible(ex):
    a, b = ex.cases(), ex.cases()
    assert [c.label for c in a] == [c.label for c in b]
    for ca, cb in zip(a, b):
        ea, eb = ex.reference(*ca.args, **ca.kwargs), ex.reference(*cb.args, **cb.kwargs)
        np.testing.assert_array_equal(np.asarray(ea), np.asarray(eb))


@pytest.mark.parametrize("ex", ALL, ids=lambda e: e.id)
def test_a_perturbed_answer_fails_every_case(ex):
    def wrong(*args, **kwargs):
        return np.asarray(ex.reference(*args, **kwargs)) * 1.1 + 0.05

    res = check(ex, wrong, verbose=False)
    assert res.earned == 0 and res.status == "failed"
    for c in res.cases:
        assert "expected" in c.message and "got" in c.message and "hint:" in c.message


@pytest.mark.parametrize("ex", ALL, ids=lambda e: e.id)
def test_untouched_stub_scores_zero(ex, capsys):
    res = check(ex, _stub)
    assert res.earned == 0 and res.status == "not attempted"
    out = capsys.readouterr().out
    assert "not attempted" in out and "Exercise 9.9" in out


def test_exceptions_wrong_shapes_and_non_functions_are_feedback():
    ex = exercise("1.1")
    res = check(ex, lambda *a: {}["missing"], verbose=False)
    assert res.earned == 0 and all("KeyError" in c.message for c in res.cases)
    res = check(ex, lambda *a: np.zeros(3), verbose=False)
    assert res.earned == 0 and all("shape" in c.message for c in res.cases)
    res = check(ex, lambda *a: np.full(a[3], np.nan), verbose=False)
    assert res.earned == 0 and all("NaN" in c.message for c in res.cases)
    res = check(ex, 42, verbose=False)
    assert res.status == "missing" and "not a function" in res.cases[0].message


def test_a_loop_costs_one_time_limit_and_the_rest_is_not_run():
    ex = dataclasses.replace(exercise("3.1"), timeout=0.2)
    t0 = time.perf_counter()
    res = check(ex, _spin, verbose=False)
    assert time.perf_counter() - t0 < 3.0
    assert res.earned == 0 and "no answer within 0.2 s" in res.cases[0].message
    assert all("not run" in c.message for c in res.cases[1:])


def test_partial_credit_counts_the_cases_that_pass():
    """1.2 without the start-up factor is right exactly for the cases with λ = 0."""
    from snakelab.gait import joint_angles

    ex = exercise("1.2")

    def no_damping(params, t):
        return joint_angles(params.with_(startup_rate=0.0), t)

    res = check(ex, no_damping, verbose=False)
    n_free = sum(c.args[0].startup_rate == 0.0 for c in ex.cases())
    assert 0 < n_free < len(res.cases)
    assert res.n_passed == n_free
    assert res.earned == pytest.approx(ex.points * n_free / len(res.cases))
    assert res.status == "partial"


def test_inputs_are_copied_so_a_mutating_answer_cannot_change_the_expectation():
    ex = exercise("3.3")
    from snakelab.gait import head_compensation_angle

    def mutate_then_answer(rest, beta):
        value = head_compensation_angle(rest, beta)
        rest *= 0.0
        return value

    assert check(ex, mutate_then_answer, verbose=False).earned == ex.points


def test_fit_circle_exercise_accepts_the_algebraic_fit():
    """The linear (Kåsa) fit the notebook teaches agrees with the geometric reference."""
    def kasa(points):
        x, y = points[:, 0], points[:, 1]
        sol, *_ = np.linalg.lstsq(np.column_stack([2 * x, 2 * y, np.ones_like(x)]), x**2 + y**2,
                                  rcond=None)
        return np.array([sol[0], sol[1], np.sqrt(sol[2] + sol[0] ** 2 + sol[1] ** 2)])

    assert check("2.3", kasa, verbose=False).earned == 10.0


# -- grade() ---------------------------------------------------------------------------------
def test_grade_prints_a_table_and_scores_add_up(capsys):
    ns = {ex.name: ex.reference for ex in CHAPTERS[2]}
    ns[CHAPTERS[2][1].name] = _stub
    table = grade(2, ns)
    out = capsys.readouterr().out
    assert "Chapter 2" in out and "total" in out and "not attempted" in out
    assert table.earned == pytest.approx(sum(r.earned for r in table.results))
    assert table.total == sum(ex.points for ex in CHAPTERS[2])
    assert table.earned == table.total - CHAPTERS[2][1].points
    assert table.percent == pytest.approx(100 * table.earned / table.total)
    doc = json.loads(json.dumps(table.to_dict()))
    assert [e["id"] for e in doc["exercises"]] == [ex.id for ex in CHAPTERS[2]]


def test_grade_of_an_empty_namespace_is_zero_not_an_error():
    table = grade(3, {}, verbose=False)
    assert table.earned == 0 and all(r.status == "missing" for r in table.results)


def test_unknown_ids_and_chapters_are_rejected():
    with pytest.raises(ValueError, match="exercise_id"):
        exercise("7.7")
    with pytest.raises(ValueError, match="chapter"):
        grade(9, {})


def test_custom_exercise_and_close(capsys):
    ex = Exercise(id="0.1", title="double", name="double", reference=lambda x: 2 * x,
                  cases=lambda: [Case(f"x={x}", (x,)) for x in (1.0, 2.0, 3.0)],
                  compare=close(1e-9), hint="multiply by two", points=3.0)
    res = check(ex, lambda x: 2 * x if x < 2.5 else 0.0, verbose=False)
    assert res.n_passed == 2 and res.earned == pytest.approx(2.0)
    assert "hint: multiply by two" in res.cases[2].message
    assert close()([1.0, 2.0], [1.0, 2.0]) == (True, "")
    # printed feedback: one line per case, the hint once however many cases fail
    check(ex, lambda x: 0.0, verbose=True)
    out = capsys.readouterr().out
    assert out.count("multiply by two") == 1 and out.count("✗ 0.1 case") == 3
    assert close()("abc", 1.0)[0] is False


def test_fmt_is_one_short_line():
    text = fmt(np.arange(100.0).reshape(10, 10))
    assert "\n" not in text and "shape (10, 10)" in text and len(text) < 80
    assert fmt(1.23456789) == "1.23457"
