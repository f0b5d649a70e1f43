"""The grading engine and the exercises of chapters 1–3 (no notebook kernels here)."""

from __future__ import annotations

import dataclasses
import json
import math
import re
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


def test_exercise_1_3_tells_the_net_speed_from_the_path_speed():
    """Summing the path instead of taking the chord fails at least one case (found by a probe:
    the simulated runs alone could not tell them apart within the tolerance)."""
    from snakelab.analysis.metrics import whole_periods

    ex = exercise("1.3")

    def path_speed(t, xy, period):
        m = whole_periods(t, period, t[0])
        return float(np.hypot(*np.diff(xy[m], axis=0).T).sum() / (t[m][-1] - t[m][0]))

    assert check(ex, ex.reference, verbose=False).status == "passed"
    res = check(ex, path_speed, verbose=False)
    assert res.status != "passed" and not res.cases[-1].passed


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
        grade(99, {})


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
    # a number written as text is not the number (found by a probe: "0.5" scored full marks)
    for text in ("1.0", ["1.0", "2.0"], np.array(["1.0"]), [1.0, "2.0"], b"1.0"):
        ok, why = close()(text, 1.0 if np.ndim(text) == 0 else [1.0, 2.0][:len(text)])
        assert ok is False and "text instead of a number" in why, (text, why)
    assert close()(np.float32(1.0), 1.0) == (True, "") and close()([1, 2], [1.0, 2.0])[0]


def test_none_and_text_answers_are_told_what_is_wrong_once():
    """Found by a probe: a function without ``return`` got "shape () instead of (1,)", a list
    of None "the answer contains NaN or inf" (numpy reads None as NaN, and the line showed
    [nan]), and text "got '0.5', … got [0.5], text instead …" (the answer twice)."""
    ex = Exercise(id="0.3", title="pairs", name="pairs", reference=lambda n: np.arange(n) * 1.0,
                  cases=lambda: [Case("n=2", (2,))], compare=close(1e-9), hint="h", unit="m")
    for answer, said, shown in [(None, "the function returned None: is its `return` missing?",
                                 "got None"),
                                ([None, 1.0], "the answer holds None where numbers belong",
                                 "got [None, 1.0]"),
                                (["0.0", "1.0"], "text instead of a number", "got ['0.0', '1.0']")]:
        msg = check(ex, lambda n, a=answer: a, verbose=False).cases[0].message
        assert said in msg and shown in msg and msg.count("got ") == 1, msg
        assert "nan" not in msg and "shape ()" not in msg, msg


def test_the_snake_run_case_of_5_4_is_small_enough_for_a_loop_answer():
    """A loop over segments and points (the hint's) took 8.3 s on the 1,600 × 200 samples of
    the snake's run, near the 10 s limit of a case on a loaded machine; the case now takes the
    head's path every 50 ms and the tail every 20 ms (160 × 50 pairs), still a real run."""
    from snakelab.grading import ch05

    track, pts = ch05._cases_5_4()[-1].args
    assert len(track) * len(pts) <= 10_000 and len(track) >= 100 and len(pts) >= 40
    seg = np.linalg.norm(np.diff(track, axis=0), axis=1)
    assert 0.0 < np.median(seg) < 0.1                      # a path of 4–5 cm steps, not a sketch


def test_a_wrong_number_is_named_once_with_how_far_off_it_is():
    """A scalar's line shows the expected and the given value already: the comparison adds by
    how much they differ, not the two numbers again; an array's adds where it differs most and
    by how much of the expected value there (found by a newcomer: 13.3's preview hid index 7)."""
    ex = Exercise(id="0.2", title="speed", name="speed", reference=lambda: 1.634,
                  cases=lambda: [Case("", ())], compare=close(1e-3), hint="h", unit="m/s")
    msg = check(ex, lambda: 1.7, verbose=False).cases[0].message
    assert msg.count("1.634") == 1 and msg.count("1.7") == 1, msg
    assert "off by 0.066 (4 %)" in msg, msg
    assert close()(0.5, 0.0) == (False, "off by 0.5")
    ok, why = close()([1.0, 2.0, 3.0], [1.0, 2.5, 3.0])
    assert not ok and why == "largest difference 0.5 (20 %) at index 1 (expected 2.5, got 2)"
    ok, why = close()([[0.0, 1.0]], [[0.0, 0.0]])
    assert why == "largest difference 1 at index (0, 1) (expected 0, got 1)"


def test_an_exercise_can_explain_a_wrong_answer_with_its_own_hint(capsys):
    """``Exercise.explain`` replaces the preview and the generic hint of a failed case; if it
    returns None or raises, the usual feedback stays."""
    def explain(got, expected, x):
        if x == 3.0:
            raise RuntimeError("a bug in the explanation")
        return (f"for x = {x:g}: {got:g} instead of {expected:g}",
                "halved, not doubled?" if got == x / 2 else None)

    ex = Exercise(id="0.2", title="double", name="double", reference=lambda x: 2 * x,
                  cases=lambda: [Case(f"x={x}", (x,)) for x in (1.0, 2.0, 3.0)],
                  compare=close(1e-9), hint="multiply by two", explain=explain)
    res = check(ex, lambda x: x / 2 if x < 1.5 else x, verbose=True)
    out = capsys.readouterr().out
    assert res.n_passed == 0
    assert "for x = 1: 0.5 instead of 2 – hint: halved, not doubled?" in res.cases[0].message
    assert "for x = 2: 2 instead of 4 – hint: multiply by two" in res.cases[1].message
    assert "expected 6, got 3" in res.cases[2].message              # explain raised: as usual
    assert "halved, not doubled?" in out
    ok = check(ex, lambda x: 2 * x, verbose=False)
    assert ok.status == "passed" and "expected 2, got 2" in ok.cases[0].message


def test_fmt_is_one_short_line():
    text = fmt(np.arange(100.0).reshape(10, 10))
    assert "\n" not in text and "shape (10, 10)" in text and len(text) < 80
    assert fmt(1.23456789) == "1.23457"


# -- chapter 9: the seeded cases catch the common mistakes ------------------------------------
def _moment(mask, edges=False, by_height=False, sign=1.0):
    m = np.asarray(mask, dtype=float)
    cols = m.sum(axis=0)
    k = np.arange(m.shape[1]) + (0.0 if edges else 0.5)
    return sign * (2.0 * (cols @ k) / (cols.sum() * m.shape[0 if by_height else 1]) - 1.0)


def _with_reward(d, gamma, form="eq"):
    r = {"eq": 2.0 / (1.0 + np.exp(-gamma * d)) - 1.0, "linear": gamma * d,
         "sigmoid": 1.0 / (1.0 + np.exp(-gamma * d)), "tanh": np.tanh(gamma * d)}[form]
    return np.array([d, r])


def _safe(d, d_last):
    return d_last if not np.isfinite(d) else d


MISTAKES_9_1 = {
    "pixel edges instead of centres":
        lambda mask, g, dl: _with_reward(_safe(_moment(mask, edges=True), dl), g),
    "divided by the height": lambda mask, g, dl: _with_reward(_safe(_moment(mask, by_height=True), dl), g),
    "the empty mask forgotten": lambda mask, g, dl: _with_reward(_moment(mask), g),
    "the empty mask read as d = 0": lambda mask, g, dl: _with_reward(_safe(_moment(mask), 0.0), g),
    "the sign of d": lambda mask, g, dl: _with_reward(_safe(_moment(mask, sign=-1.0), -dl), g),
    "r = γ·d": lambda mask, g, dl: _with_reward(_safe(_moment(mask), dl), g, "linear"),
    "r = 1/(1 + e^{−γd})": lambda mask, g, dl: _with_reward(_safe(_moment(mask), dl), g, "sigmoid"),
    "r = tanh(γd)": lambda mask, g, dl: _with_reward(_safe(_moment(mask), dl), g, "tanh"),
}


def _smooth(prev, nl, nr, step_ms, t_ref, c_turn, tau_from_counts=False, clip=True, swap=False,
            mean=False):
    n_max = step_ms / t_ref
    nl, nr = (np.asarray(nr, float), np.asarray(nl, float)) if swap else (np.asarray(nl, float),
                                                                            np.asarray(nr, float))
    ml, mr = nl / n_max, nr / n_max
    if clip:
        ml, mr = np.minimum(ml, 1.0), np.minimum(mr, 1.0)
    a, b = (nl, nr) if tau_from_counts else (ml, mr)
    tau = (a + b) / 2 if mean else np.sqrt((a * a + b * b) / 2)
    return tau * c_turn * (ml - mr) + (1 - tau) * np.asarray(prev, float)


MISTAKES_9_2 = {
    "τ from the counts": lambda *a: _smooth(*a, tau_from_counts=True),
    "no clip of m at 1": lambda *a: _smooth(*a, clip=False),
    "left and right swapped": lambda *a: _smooth(*a, swap=True),
    "the mean instead of the RMS": lambda *a: _smooth(*a, mean=True),
}


def _update(w, c, r, T, lam, tau_c, tau_n, w_min, w_max, decay="both", signs=(-1, 1), clip=True):
    n0 = lam * r * np.asarray(signs, float)
    ts = 1.0 / (1.0 / tau_c + 1.0 / tau_n)
    factor = {"both": ts * -np.expm1(-T / ts), "only c": tau_c * -np.expm1(-T / tau_c),
              "only n": tau_n * -np.expm1(-T / tau_n), "neither": T}[decay]
    w = np.asarray(w, float) + np.asarray(c, float) * n0 * factor
    return np.clip(w, w_min, w_max) if clip else w


MISTAKES_9_3 = {
    "no decay of n": lambda *a: _update(*a, decay="only c"),
    "c held, only n decays": lambda *a: _update(*a, decay="only n"),
    "neither decays": lambda *a: _update(*a, decay="neither"),
    "the same reward for both outputs": lambda *a: _update(*a, signs=(1, 1)),
    "the signs of the outputs swapped": lambda *a: _update(*a, signs=(1, -1)),
    "no clip to [W_min, W_max]": lambda *a: _update(*a, clip=False),
}


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_chapter_9_right_answers_written_out_pass():
    """The formulas the mistakes start from are right when the mistake is left out."""
    ok_9_1 = lambda mask, g, dl: _with_reward(_safe(_moment(mask), dl), g)   # noqa: E731
    assert check("9.1", ok_9_1, verbose=False).status == "passed"
    assert check("9.2", lambda *a: _smooth(*a), verbose=False).status == "passed"
    assert check("9.3", lambda *a: _update(*a), verbose=False).status == "passed"


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
@pytest.mark.parametrize("exercise_id, mistake", [("9.1", k) for k in MISTAKES_9_1]
                         + [("9.2", k) for k in MISTAKES_9_2] + [("9.3", k) for k in MISTAKES_9_3])
def test_chapter_9_cases_catch_the_common_mistakes(exercise_id, mistake):
    table = {"9.1": MISTAKES_9_1, "9.2": MISTAKES_9_2, "9.3": MISTAKES_9_3}[exercise_id]
    res = check(exercise_id, table[mistake], verbose=False)
    assert res.n_passed < len(res.cases), f"{exercise_id}: no case catches {mistake!r}"


def test_exercise_9_3_reference_is_what_the_network_does_in_a_quiet_step():
    """One 50 ms step without spikes of snakelab's R-STDP network moves the weights exactly as
    the closed form of exercise 9.3 says (reward written at the start of the step)."""
    from snakelab.grading.ch09 import _tracking_mask, rstdp_step
    from snakelab.tasks.tracking import MaskEncoder, tracking_network

    net = tracking_network(5, reward_factor=5.0)
    rates = MaskEncoder().encode({"mask": _tracking_mask(5)})
    for r in (0.3, -0.6, 0.9):
        net.step(rates, np.array([-r, r]))
    net.step(np.zeros(net.n_inputs), np.zeros(2))        # let the last spikes arrive
    w, c = net.weights, net.eligibility
    assert np.abs(c).max() > 1.0
    net.step(np.zeros(net.n_inputs), np.array([-0.8, 0.8]))
    s = net.stdp
    expected = rstdp_step(w, c, 0.8, 50.0, 5.0, s.tau_c, s.tau_n, s.W_min, s.W_max)
    assert np.abs(expected - w).max() > 10.0 and np.any(np.abs(expected) == s.W_max)
    np.testing.assert_allclose(net.weights, expected, rtol=1e-9, atol=1e-9)


# -- chapter 10: the seeded cases catch the common mistakes -----------------------------------
def _rewards(term, det, window, every_step=False, both=False, lost=-1.0, ignore_seen=False,
             other=0.0, whole_episode=False):
    det = np.asarray(det, dtype=bool)
    seen = det.any(axis=0) if whole_episode else det[-window:].any(axis=0)
    if both:
        seen = np.repeat(seen.any(), 2)
    if ignore_seen:
        seen = np.ones(2, dtype=bool)
    value = {"collision": 1.0, "target lost": lost}.get(term, other)
    out = np.zeros(det.shape)
    if every_step:
        out[:] = np.where(seen, value, 0.0)
    else:
        out[-1] = np.where(seen, value, 0.0)
    return out


MISTAKES_10_1 = {
    "rewarding every step": lambda *a: _rewards(*a, every_step=True),
    "rewarding both outputs": lambda *a: _rewards(*a, both=True),
    "+1 for a lost target": lambda *a: _rewards(*a, lost=1.0),
    "ignoring whether the output's sensors saw an obstacle": lambda *a: _rewards(*a, ignore_seen=True),
    "−1 for every ending but a collision (Algorithm 2 read literally)":
        lambda *a: _rewards(*a, other=-1.0),
    "the whole episode instead of the last window steps": lambda *a: _rewards(*a, whole_episode=True),
}


def _wins(a, b, o, sign_check=True, strict=True, no_obstacle_tracking=True):
    a, b, o = np.asarray(a, float), np.asarray(b, float), np.asarray(o, bool)
    larger = np.abs(a) > np.abs(b) if strict else np.abs(a) >= np.abs(b)
    same = np.sign(a) == np.sign(b) if sign_check else np.ones(a.shape, dtype=bool)
    return np.where(o, larger & same, no_obstacle_tracking)


def _wins_sign_by_ge(a, b, o):
    """sgn read as ``x >= 0``: a zero command counted as turning left."""
    a, b, o = np.asarray(a, float), np.asarray(b, float), np.asarray(o, bool)
    return np.where(o, (np.abs(a) > np.abs(b)) & ((a >= 0) == (b >= 0)), True)


MISTAKES_10_2 = {
    "magnitude without the sign check": lambda *a: _wins(*a, sign_check=False),
    "≥ instead of >": lambda *a: _wins(*a, strict=False),
    "no obstacle: avoidance": lambda *a: _wins(*a, no_obstacle_tracking=False),
    "sgn by ≥ 0 (0 counted as positive)": _wins_sign_by_ge,
}
#: What the feedback of each mistake must say: its own hint (a piece of it).
HINT_OF_10_2 = {"magnitude without the sign check": "are the signs compared",
                "≥ instead of >": "is there a >= where a > belongs",
                "no obstacle: avoidance": "without an obstacle the tracking command always",
                "sgn by ≥ 0 (0 counted as positive)": "sgn(0) = 0"}


def _wiring(angles, same_side=False, forward=False, transpose=False):
    s = np.sin(np.asarray(angles, float))
    left, right = s > 1e-9, s < -1e-9
    m = np.stack([left, right] if same_side else [right, left], axis=1)
    if forward:
        m[~(left | right)] = True
    return m.T if transpose else m


MISTAKES_10_3 = {
    "same-side wiring": lambda a: _wiring(a, same_side=True),
    "the forward sensor wired": lambda a: _wiring(a, forward=True),
    "the transposed matrix": lambda a: _wiring(a, transpose=True),
}


def test_chapter_10_right_answers_written_out_pass():
    """The formulas the mistakes start from are right when the mistake is left out; the sign
    test by a product (α·β > 0) is as good as comparing signs."""
    assert check("10.1", _rewards, verbose=False).status == "passed"
    assert check("10.2", _wins, verbose=False).status == "passed"
    def by_product(a, b, o):
        return np.where(o, (np.abs(a) > np.abs(b)) & (a * b > 0), True)

    assert check("10.2", by_product, verbose=False).status == "passed"
    assert check("10.3", _wiring, verbose=False).status == "passed"


@pytest.mark.parametrize("exercise_id, mistake", [("10.1", k) for k in MISTAKES_10_1]
                         + [("10.2", k) for k in MISTAKES_10_2]
                         + [("10.3", k) for k in MISTAKES_10_3])
def test_chapter_10_cases_catch_the_common_mistakes(exercise_id, mistake):
    table = {"10.1": MISTAKES_10_1, "10.2": MISTAKES_10_2, "10.3": MISTAKES_10_3}[exercise_id]
    res = check(exercise_id, table[mistake], verbose=False)
    assert res.n_passed < len(res.cases), f"{exercise_id}: no case catches {mistake!r}"


@pytest.mark.parametrize("mistake", list(MISTAKES_10_2))
def test_chapter_10_2_feedback_names_the_first_wrong_situation_and_the_mistake(mistake):
    """Not the first elements of both arrays (they may agree) but the inputs where the answer
    goes wrong, expected and got as pathway names, and the hint for that mistake, not only the
    generic one."""
    from snakelab.grading.ch10 import HINTS_10_2

    res = check("10.2", MISTAKES_10_2[mistake], verbose=False)
    failed = [c.message for c in res.cases if not c.passed]
    assert failed
    for msg in failed:
        assert "the first, k = " in msg and "α_tf = " in msg and "β_oa = " in msg
        assert "expected avoidance" in msg or "expected tracking" in msg
        assert "got avoidance" in msg or "got tracking" in msg
        assert "expected [" not in msg                     # no preview of the first elements
        assert any(h in msg for h in HINTS_10_2.values())
    assert any(HINT_OF_10_2[mistake] in msg for msg in failed), failed
    # the inputs shown are those of the first wrong element
    case = exercise("10.2").cases()[0]
    a, b, o = case.args
    got = np.asarray(MISTAKES_10_2[mistake](a, b, o))
    k = int(np.flatnonzero(got != exercise("10.2").reference(a, b, o))[0])
    assert (f"k = {k}: α_tf = {a[k] + 0.0:+.2f} rad, β_oa = {b[k] + 0.0:+.2f} rad"
            in res.cases[0].message)


def test_chapter_10_2_feedback_for_a_wrong_shape_is_the_usual_one():
    res = check("10.2", lambda a, b, o: np.zeros(3, dtype=bool), verbose=False)
    assert "shape (3,) instead of" in res.cases[0].message


def test_chapter_10_references_are_the_tasks_functions():
    """10.1's last row is what the task's ``obstacle_reward`` gives, 10.3's default layout is
    the avoidance network's own mask."""
    from snakelab.grading.ch10 import coward_wiring, episode_rewards
    from snakelab.sim2d import ProximitySensorParams
    from snakelab.tasks.avoidance import coward_mask, obstacle_reward

    det = np.zeros((12, 2), dtype=bool)
    det[9, 1] = True
    for term in ("collision", "target lost", "step limit", None):
        r = episode_rewards(term, det, 4)
        np.testing.assert_array_equal(r[-1], obstacle_reward(term, [False, True]))
        assert not r[:-1].any()
    np.testing.assert_array_equal(coward_wiring(ProximitySensorParams().angles), coward_mask())


# -- chapter 11: the seeded cases catch the common mistakes -----------------------------------
def _distance(points, line, flip=False, vertex=False, infinite=False, unsigned=False):
    p = np.asarray(points, float).reshape(-1, 2)
    v = np.asarray(line, float)
    a, e = v[:-1], v[1:] - v[:-1]
    rel = p[:, None, :] - a[None]
    s = np.sum(rel * e[None], axis=2) / np.sum(e * e, axis=1)[None]
    if not infinite:
        s = np.clip(s, 0.0, 1.0)
    gap = rel - s[..., None] * e[None]
    dist = np.hypot(gap[..., 0], gap[..., 1])
    k = np.argmin(dist, axis=1)
    i = np.arange(len(p))
    cross = e[k, 0] * rel[i, k, 1] - e[k, 1] * rel[i, k, 0]
    size = dist[i, k]
    if vertex:
        size = np.min(np.linalg.norm(p[:, None, :] - v[None], axis=2), axis=1)
    sign = np.where(cross < 0, -1.0, 1.0)
    if unsigned:
        sign = 1.0
    return size * (-sign if flip else sign)


MISTAKES_11_1 = {
    "sign flipped (+ on the right)": lambda p, v: _distance(p, v, flip=True),
    "distance to the nearest vertex, not segment": lambda p, v: _distance(p, v, vertex=True),
    "distance to the segment's infinite line (no clipping)":
        lambda p, v: _distance(p, v, infinite=True),
    "no sign at all": lambda p, v: _distance(p, v, unsigned=True),
}


def _reward(d, c_r=0.00025, power=3, absolute=False, flip=False, axis=-1):
    d = np.asarray(d, float)
    x = np.abs(d) ** power if absolute else d ** power
    r = c_r * x
    out = np.stack([r, -r] if flip else [-r, r], axis=axis)
    return out


MISTAKES_11_2 = {
    "sign flipped (left +, right −)": lambda d, c=0.00025: _reward(d, c, flip=True),
    "d² instead of d³": lambda d, c=0.00025: _reward(d, c, power=2),
    "|d|³ instead of d³": lambda d, c=0.00025: _reward(d, c, absolute=True),
    "stacked on the first axis (2, ...)": lambda d, c=0.00025: _reward(d, c, axis=0),
    "c_r ignored": lambda d, c=0.00025: _reward(d, 0.00025),
}


def _condense(frames, k, window=None, mean=False, window_mean=False, signed=False,
              strided=False, transposed=False, top=False):
    f = np.asarray(frames).astype(int)
    f = f[-k:] if window is None else window(f, k)
    f = f if signed else np.abs(f)
    total = f.mean(axis=0) if window_mean else f.sum(axis=0)
    total = total[48:] if top else total[:80]
    if strided:
        blocks = total.reshape(16, 5, 16, 8).sum(axis=(0, 2))
    elif transposed:
        blocks = total.T.reshape(8, 16, 5, 16).sum(axis=(1, 3))
    else:
        blocks = total.reshape(5, 16, 8, 16)
        blocks = blocks.mean(axis=(1, 3)) if mean else blocks.sum(axis=(1, 3))
    return blocks


MISTAKES_11_3 = {
    "one frame too many (the last k + 1)": lambda f, k: _condense(f, k, window=lambda f, k: f[-k - 1:]),
    "one frame too few (the last k − 1)":
        lambda f, k: _condense(f, k, window=lambda f, k: f[len(f) - k + 1:]),
    "the k frames before the newest (f[-k-1:-1])":
        lambda f, k: _condense(f, k, window=lambda f, k: f[-k - 1:-1] if len(f) > 1 else f[:0]),
    "the first k frames, not the last": lambda f, k: _condense(f, k, window=lambda f, k: f[:k]),
    "mean over each block instead of the sum": lambda f, k: _condense(f, k, mean=True),
    "mean over the frames instead of the sum": lambda f, k: _condense(f, k, window_mean=True),
    "polarity kept (ON − OFF)": lambda f, k: _condense(f, k, signed=True),
    "strided pooling (reshape(16, 5, 16, 8))": lambda f, k: _condense(f, k, strided=True),
    "8 rows × 5 columns (the grid transposed)": lambda f, k: _condense(f, k, transposed=True),
    "the top 48 rows cropped instead of the bottom": lambda f, k: _condense(f, k, top=True),
}


def test_chapter_11_right_answers_written_out_pass():
    """The formulas the mistakes start from are right when the mistake is left out."""
    assert check("11.1", _distance, verbose=False).status == "passed"
    assert check("11.2", _reward, verbose=False).status == "passed"
    assert check("11.3", _condense, verbose=False).status == "passed"


@pytest.mark.parametrize("exercise_id, mistake", [("11.1", k) for k in MISTAKES_11_1]
                         + [("11.2", k) for k in MISTAKES_11_2]
                         + [("11.3", k) for k in MISTAKES_11_3])
def test_chapter_11_cases_catch_the_common_mistakes(exercise_id, mistake):
    table = {"11.1": MISTAKES_11_1, "11.2": MISTAKES_11_2, "11.3": MISTAKES_11_3}[exercise_id]
    res = check(exercise_id, table[mistake], verbose=False)
    assert res.n_passed < len(res.cases), f"{exercise_id}: no case catches {mistake!r}"


def test_chapter_11_references_are_the_packages_own():
    """11.1 agrees with the maze's own signed distance on its closed centre line (both
    directions), 11.2 is the task's reward, 11.3 what the task's encoder counts after the same
    frames."""
    from snakelab.coding import DVSEncoder
    from snakelab.grading.ch11 import condense_events, cubic_reward, signed_distance
    from snakelab.sim2d import EightMaze
    from snakelab.tasks.wall_following import EventRateEncoder, wall_reward

    maze = EightMaze()
    closed = np.vstack([maze.vertices, maze.vertices[:1]])
    pts = np.random.default_rng(5).uniform([-20, -35], [20, 35], (300, 2))
    np.testing.assert_allclose(signed_distance(pts, closed), maze.signed_distance(pts), atol=1e-9)
    np.testing.assert_allclose(signed_distance(pts, closed[::-1]), -maze.signed_distance(pts),
                               atol=1e-9)
    d = np.linspace(-2.5, 2.5, 7)
    np.testing.assert_array_equal(cubic_reward(d), wall_reward(d))
    frames = exercise("11.3").cases()[-1].args[0]
    enc = EventRateEncoder()
    for f in frames:
        enc.encode({"events": f})
    assert isinstance(enc.encoder, DVSEncoder)
    np.testing.assert_array_equal(condense_events(frames, 10), enc.encoder.counts())
    assert condense_events(frames, 10).shape == (5, 8)


# -- units and signs in the feedback (issue 15) ---------------------------------------------
def test_a_case_with_an_angle_parameter_shows_its_unit_and_the_answers_unit():
    ex = Exercise(id="0.3", title="half angle", name="half", reference=lambda a, t: a / 2,
                  cases=lambda: [Case("", (0.5, 2.0), params={"A": 0.5, "t": 2.0, "N": 3})],
                  compare=close(1e-9), hint="divide by two", units={"A": "rad", "t": "s", "N": ""},
                  unit="rad")
    res = check(ex, lambda a, t: a, verbose=False)
    msg = res.cases[0].message
    assert "(A=0.5 rad (28.6°), t=2 s, N=3)" in msg
    assert "expected 0.25 rad, got 0.5 rad" in msg


@pytest.mark.parametrize("ex", [e for e in ALL if e.unit == "rad"], ids=lambda e: e.id)
def test_an_answer_in_degrees_is_shown_in_degrees_not_labelled_rad(ex):
    """13.2 reads a table in degrees and answers in rad: an answer left in degrees used to read
    "got [-10, -4.061, …] rad"; every exercise answered in rad shows such an answer in °, says
    so, and still scores 0 for it."""
    def in_degrees(*args, **kwargs):
        return np.degrees(np.asarray(ex.reference(*args, **kwargs), dtype=float))

    res = check(ex, in_degrees, verbose=False)
    failed = [c.message for c in res.cases if not c.passed]
    assert failed and res.n_passed < len(res.cases)
    for msg in failed:
        assert "the answer is in degrees (× π/180 it is right)" in msg, msg
        assert "]°, shape" in msg or re.search(r"got -?[\d.]+(e[-+]\d+)?°", msg), msg
        assert "hint: return radians" in msg
        assert " rad, shape" not in msg.split(", got ")[1], msg   # the got part: no "rad"


def test_an_answer_in_degrees_of_a_scalar_exercise():
    ex = Exercise(id="0.4", title="half angle", name="half", reference=lambda a: a / 2,
                  cases=lambda: [Case("", (0.5,), params={"A": 0.5})], compare=close(1e-9),
                  hint="divide by two", units={"A": "rad"}, unit="rad")
    msg = check(ex, lambda a: math.degrees(a / 2), verbose=False).cases[0].message
    assert "expected 0.25 rad, got 14.3239°: the answer is in degrees" in msg
    other = Exercise(id="0.5", title="half length", name="half", reference=lambda a: a / 2,
                     cases=lambda: [Case("", (0.5,))], compare=close(1e-9), hint="halve it",
                     unit="m")                    # not an angle: the usual feedback
    msg = check(other, lambda a: math.degrees(a / 2), verbose=False).cases[0].message
    assert "expected 0.25 m, got 14.3239 m" in msg and "degrees" not in msg


def test_every_case_parameter_of_every_exercise_declares_its_unit():
    """A parameter shown in the feedback has an entry in its exercise's ``units`` ("" for a pure
    number), and the chapters whose parameters are angles show them in rad and degrees."""
    from snakelab.grading.core import describe

    for ex in ALL:
        for case in ex.cases():
            missing = [name for name in case.params if name not in ex.units]
            assert not missing, (ex.id, case.label, missing)
    a = describe(exercise("1.2").cases()[0], exercise("1.2").units)
    assert " rad (" in a and "rad/s" in a and "t=[" in a and "] s, shape" in a
    dt = describe(exercise("4.3").cases()[0], exercise("4.3").units)   # dt in s, as passed
    assert "dt=0.0" in dt and dt.endswith(" s")


def test_negative_zero_prints_as_zero():
    from snakelab.grading.core import num, param

    assert fmt(-0.0) == "0" and fmt(np.float64(-0.0)) == "0"
    assert num(-0.0001, ".2f") == "0.00" and num(-0.004, "+.2f") == "0.00"
    assert num(-0.5, ".2f") == "-0.50"
    assert param("C", -0.0, "rad") == "C=0 rad (0°)"
    assert param("C", -1e-9, "rad") == "C=-1e-09 rad (-5.73e-08°)"    # not a zero: signed


def test_arrays_with_negative_zeros_print_without_the_minus():
    text = fmt(np.array([-0.0, 1.0, -0.0, -2.5]), unit="rad")
    assert text == "[0, 1, 0, -2.5] rad, shape (4,)"
    assert "-0" not in fmt([[-0.0, -0.0], [0.0, -0.0]])
    ok, why = close()(np.array([1.0, -0.0]), np.array([1.0, 0.5]))
    assert not ok and "got 0)" in why and "-0" not in why


def test_the_hint_is_printed_once_per_exercise_by_grade_and_by_snakelab_grade(capsys):
    from snakelab.grading.notebook import format_result

    table = grade(1, {"travelling_wave": lambda p, t: np.zeros((len(t), p.n_joints)),
                      "curve_joint_angles": lambda *a: np.zeros(a[3])}, verbose=True)
    out = capsys.readouterr().out
    for ex_id in ("1.1", "1.2"):
        hint = exercise(ex_id).hint
        assert out.count(hint) == 1, (ex_id, out)
        assert out.count(f"✗ {ex_id} case") == len(exercise(ex_id).cases())
    result = {"notebook": "nb.ipynb", "cell_errors": [], **table.to_dict()}
    report = format_result(result)
    assert report.count(exercise("1.2").hint) == 1
    # the messages themselves still carry the hint (JSON output, notebooks)
    assert all("hint:" in m for m in result["exercises"][1]["feedback"])
    assert result["exercises"][1]["hint"] == exercise("1.2").hint


def test_grade_does_not_print_again_the_failure_lines_check_printed_above(capsys):
    """In a notebook each exercise's cell calls check(), which prints its verdict and its
    failure lines; the grading cell's grade() then points there instead of printing the same
    lines again under "Feedback:", and prints them in full for a function check() did not run
    (or ran with other feedback)."""
    def wrong_wave(p, t):
        return np.zeros((len(t), p.n_joints))

    def wrong_curve(*a):
        return np.zeros(a[3])

    cases = {ex_id: len(exercise(ex_id).cases()) for ex_id in ("1.1", "1.2")}
    check("1.2", wrong_wave)
    grade(1, {"travelling_wave": wrong_wave, "curve_joint_angles": wrong_curve})
    out = capsys.readouterr().out
    assert out.count("✗ 1.2 case") == cases["1.2"]                  # check()'s lines, once
    assert out.count(exercise("1.2").hint) == 1
    assert f"1.2: 0/{cases['1.2']} cases, as check() printed above for `travelling_wave`" in out
    assert out.count("✗ 1.1 case") == cases["1.1"]                  # not checked: in full
    # another function (the learner edited the cell but did not run check() again): in full
    grade(1, {"travelling_wave": lambda p, t: wrong_wave(p, t)})
    out = capsys.readouterr().out
    assert out.count("✗ 1.2 case") == cases["1.2"] and "as check() printed" not in out


def test_chapter_11_1_names_the_flipped_and_the_missing_sign():
    from snakelab.grading.ch11 import explain_11_1

    res = check("11.1", MISTAKES_11_1["sign flipped (+ on the right)"], verbose=False)
    assert "signs are flipped" in str(res.to_dict())
    res = check("11.1", MISTAKES_11_1["no sign at all"], verbose=False)
    assert "carry no sign" in str(res.to_dict())
    pts, line = np.array([[2.0, 1.5], [5.0, -2.0]]), np.array([[0.0, 0.0], [10.0, 0.0]])
    assert explain_11_1(np.array([1.0, 0.0]), np.array([1.5, -2.0]), pts, line) is None
    # found by a newcomer: the distance to the segments' infinite lines (no clip) is named, and
    # a case's own hint that every case shares is said once, after the lines
    res = check("11.1", MISTAKES_11_1["distance to the segment's infinite line (no clipping)"], verbose=False)
    told = [c.message for c in res.cases if not c.passed]
    assert told and all("the segments' infinite lines, not to the segments" in m for m in told)
    lines = res.feedback_lines()
    assert sum("clip the projection to the segment" in line for line in lines) == 1
    assert lines[-1].startswith("hint: clip the projection")
    res = check("11.1", MISTAKES_11_1["sign flipped (+ on the right)"], verbose=False)
    assert sum("the sign is that of the cross product" in line
               for line in res.feedback_lines()) == 1


def test_feedback_says_a_shared_hint_once_and_keeps_a_case_s_own_in_its_line():
    from snakelab.grading.core import feedback_lines

    msgs = ["✗ a – hint: H", "✗ b – hint: own", "✗ c – hint: shared", "✗ d – hint: shared", "✓ e"]
    assert feedback_lines(msgs, "H") == ["✗ a", "✗ b – hint: own", "✗ c", "✗ d", "✓ e",
                                         "hint: H", "hint: shared"]
    assert feedback_lines(["✓ a"], "H") == ["✓ a"]


# -- chapter 13: the seeded cases catch the common mistakes -----------------------------------
def _head_angles(joint_angles, lateral_mask, passes=8, swap=False, unsigned=False,
                 head_frame=False):
    from snakelab.gait import module_frames

    phi = np.array(joint_angles, dtype=float)
    lat = np.asarray(lateral_mask, dtype=bool)
    phi[:2] = 0.0
    for _ in range(passes):
        rot, pos = module_frames(phi, lat)
        x = pos - pos.mean(axis=0)
        d = np.linalg.eigh(x.T @ x)[1][:, -1]
        if not unsigned and d @ (pos[0] - pos[-1]) < 0:
            d = -d
        d2 = d if head_frame else rot[2].T @ d
        up, side = (d2[1], d2[2]) if lat[0] != swap else (d2[2], d2[1])
        phi[0], phi[1] = np.arcsin(np.clip(up, -1.0, 1.0)), np.arctan2(side, d2[0])
    return phi[:2].copy()


MISTAKES_13_1 = {
    "one pass (the head's own share left out)": lambda a, m: _head_angles(a, m, passes=1),
    "y and z swapped (joint 1 taken as dorsal)": lambda a, m: _head_angles(a, m, swap=True),
    "the axis left in the head's frame": lambda a, m: _head_angles(a, m, head_frame=True),
    "φ_1 and φ_2 in the wrong order": lambda a, m: _head_angles(a, m)[::-1],
}


def _offsets(curvature, table, pool=True, degrees=False, swapped=False):
    from snakelab.gait.sidewinding import monotone_table

    o, k = (table["offset_deg"], table["curvature"])
    if pool:
        o, k = monotone_table(o, k)
    out = np.interp(curvature, o, k) if swapped else np.interp(curvature, k, o)
    return np.asarray(out) if degrees else np.radians(out)


MISTAKES_13_2 = {
    "no pooling (np.interp on the raw table)": lambda k, t: _offsets(k, t, pool=False),
    "degrees, not radians": lambda k, t: _offsets(k, t, degrees=True),
    "the table read the wrong way (offset → curvature)": lambda k, t: _offsets(k, t, swapped=True),
}


def _kappa(bias, gait, kmax, reference="mean", clip=True, planar=False):
    from snakelab.gait import effective_length

    le = effective_length(gait.amplitude, gait.phase_lag, gait.n_joints, 0.35, reference)
    share = np.asarray(bias, dtype=float) * gait.n_joints / le
    if planar:
        return share                                     # 1/r of the planar snake itself
    return kmax * (np.clip(share, -1.0, 1.0) if clip else share)


MISTAKES_13_3 = {
    "the thesis's head reference for l_e": lambda b, g, k: _kappa(b, g, k, reference="head"),
    "no saturation at ±C_1": lambda b, g, k: _kappa(b, g, k, clip=False),
    "the planar curvature N·C/l_e itself": lambda b, g, k: _kappa(b, g, k, planar=True),
}


def test_chapter_13_right_answers_written_out_pass():
    assert check("13.1", _head_angles, verbose=False).status == "passed"
    assert check("13.1", lambda a, m: _head_angles(a, m, passes=4), verbose=False).status == "passed"
    assert check("13.2", _offsets, verbose=False).status == "passed"
    assert check("13.3", _kappa, verbose=False).status == "passed"


@pytest.mark.parametrize("exercise_id, mistake", [("13.1", k) for k in MISTAKES_13_1]
                         + [("13.2", k) for k in MISTAKES_13_2]
                         + [("13.3", k) for k in MISTAKES_13_3])
def test_chapter_13_cases_catch_the_common_mistakes(exercise_id, mistake):
    table = {"13.1": MISTAKES_13_1, "13.2": MISTAKES_13_2, "13.3": MISTAKES_13_3}[exercise_id]
    res = check(exercise_id, table[mistake], verbose=False)
    assert res.n_passed < len(res.cases), f"{exercise_id}: no case catches {mistake!r}"


def test_chapter_13_references_are_the_packages_own():
    """13.1 is head3d's compensation (the head then lies on the body axis), 13.2 the steering's
    own reading of its shipped tables, 13.3 the 3-D tracking gait's bias → curvature rule."""
    from snakelab.gait import STEERING_TABLE, SidewindingSteering, head_axis_error
    from snakelab.grading.ch13 import curvature_for_bias, offset_for_curvature
    from snakelab.tasks.common import tracking_gait
    from snakelab.tasks.tracking3d import CurvatureGait

    for case in exercise("13.1").cases():
        phi, lat = case.args
        phi = phi.copy()
        phi[:2] = exercise("13.1").reference(phi, lat)
        assert np.abs(head_axis_error(phi, lat)).max() < 1e-4
    for comp in (False, True):
        s = SidewindingSteering(head_compensation=comp)
        k = np.linspace(-s.max_curvature, s.max_curvature, 23)
        np.testing.assert_allclose(offset_for_curvature(k, STEERING_TABLE[comp]),
                                   [s.offset_for_curvature(v) for v in k], atol=1e-12)
    gait = CurvatureGait()
    b = np.linspace(-0.5, 0.5, 21)
    np.testing.assert_allclose(curvature_for_bias(b, tracking_gait(), gait.params.max_curvature),
                               [gait.curvature_for_bias(v) for v in b], atol=1e-12)


def test_a_renamed_copy_of_an_exercise_notebook_knows_its_chapter(tmp_path):
    import nbformat

    from snakelab.grading.notebook import NotebookError, notebook_chapter

    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell("grade(2, globals())"),
                nbformat.v4.new_code_cell("x = 1"),
                nbformat.v4.new_code_cell("report = grade(13, globals())")]
    assert notebook_chapter(nb, tmp_path / "my answers.ipynb") == 13
    assert notebook_chapter(nb, tmp_path / "07_renamed.ipynb") == 13      # the cell decides
    nb.metadata["snakelab"] = {"chapter": 9}
    assert notebook_chapter(nb, tmp_path / "my answers.ipynb") == 9
    bare = nbformat.v4.new_notebook()
    bare.cells = [nbformat.v4.new_code_cell("grade(n, globals())")]   # not a literal
    assert notebook_chapter(bare, tmp_path / "12_copy.ipynb") == 12
    with pytest.raises(NotebookError, match="grading cell"):
        notebook_chapter(bare, tmp_path / "copy.ipynb")


def test_a_learner_s_own_not_implemented_case_costs_that_case_only():
    # a NotImplementedError in case 1 (a case left for later) made the whole exercise "not
    # attempted": 0 of 4 though the other cases passed
    from snakelab.grading.core import check
    from snakelab.grading.registry import exercise

    ex = exercise("3.1")
    cases = list(ex.cases())

    def partly(*args, **kwargs):
        if args == tuple(cases[0].args):
            raise NotImplementedError("this special case later")
        return ex.reference(*args, **kwargs)

    res = check(ex, partly, verbose=False)
    assert res.status == "partial" and res.n_passed == len(cases) - 1
    assert "NotImplementedError" in res.cases[0].message

    def stub(*args, **kwargs):
        raise NotImplementedError

    res = check(ex, stub, verbose=False)
    assert res.status == "not attempted" and res.earned == 0.0


def test_the_self_check_reads_an_answer_as_the_grader_does():
    # an object array passed check() 4/4 and scored 0 in `snakelab grade` (the wire refuses it)
    from snakelab.grading.core import check
    from snakelab.grading.registry import exercise

    ex = exercise("3.1")
    res = check(ex, lambda a, b, n: np.array(list(np.linspace(a, b, n)), dtype=object),
                verbose=False)
    assert res.earned == 0.0 and "dtype object cannot be graded" in res.cases[0].message
    assert check(ex, lambda a, b, n: np.linspace(a, b, n), verbose=False).status == "passed"


@pytest.mark.slow
def test_every_exercise_draws_other_cases_for_the_grade_and_its_reference_takes_them():
    """The grade's draw: the same number of cases, most of them new, each one the reference
    answers (a drawn case the reference refused would cost every learner that case)."""
    import copy

    from snakelab.grading.core import case_rng, drawn_cases

    assert case_rng(5).random() == np.random.default_rng(5).random()
    new = total = 0
    for exs in CHAPTERS.values():
        for ex in exs:
            base = ex.cases()
            for draw in (1,):                      # the grade's default draw
                with drawn_cases(draw):
                    cases = ex.cases()
                assert len(cases) == len(base), ex.id
                for c in cases:
                    ex.reference(*copy.deepcopy(c.args), **copy.deepcopy(c.kwargs))
                if draw == 1:
                    total += len(cases)
                    new += sum(repr(c.args) != repr(b.args) for c, b in zip(cases, base))
    assert case_rng(5).random() == np.random.default_rng(5).random()     # the draw is undone
    assert new > 0.75 * total, (new, total)
    with pytest.raises(ValueError, match="cases_seed must be a whole number"), drawn_cases(-1):
        pass


def test_a_memorised_5_3_answer_earns_only_the_case_the_servo_limit_fixes():
    """Found by a student: the torque-spike case of 5.3 had a fixed switch time, so the
    self-check's answer earned it in the grade too. Now only the closed form's body-shape case
    repeats a self-check answer: its servos saturate at 20 N·m whatever the switch time, so
    its ratio is 20 N·m over the same steady peak in every draw."""
    from snakelab.grading.core import drawn_cases

    ex = exercise("5.3")
    memorised = [ex.reference(*c.args) for c in ex.cases()]
    with drawn_cases(1):
        cases = ex.cases()
    earned = [c.label for c, m in zip(cases, memorised)
              if math.isclose(ex.reference(*c.args), m, rel_tol=1e-9)]
    assert earned == ["sinusoid, body shape"]


def test_grade_cli_takes_a_draw_or_the_self_check_cases_not_both(capsys):
    from snakelab.cli import main

    assert main(["grade", "missing.ipynb", "--cases-seed", "-1"]) == 2
    assert "--cases-seed must be a whole number ≥ 0" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["grade", "x.ipynb", "--cases-seed", "3", "--self-check-cases"])


def test_the_grade_table_holds_every_exercise_title_whole():
    """Found by a newcomer: the 44-character title column cut eight titles ("one R-STDP update
    from eligibility and rewa…")."""
    from snakelab.grading import CHAPTERS, chapter

    for number in CHAPTERS:
        table = str(grade(number, {}, verbose=False))
        for ex in chapter(number):
            assert ex.title in table, (number, ex.title)


@dataclasses.dataclass(frozen=True)
class _Gait:
    amplitude: float
    phase_offset: float
    n: int = 3


def test_a_dataclass_answer_is_told_the_fields_that_differ_from_the_reference():
    """Found by a student (12.2): the feedback printed both parameter sets cut to one line, where
    they looked the same ("expected Gait3DParams(n_joints=13, amplitude_lateral=0.14…, got
    Gait3DParams(n_joints=13, amplitude_lateral=0.14…"), and an answer in degrees that still
    rolled passed without a word."""
    from snakelab.grading.core import differing_fields

    ref = _Gait(0.2, math.pi / 2)
    assert differing_fields(_Gait(0.2, 90.0), ref) == "phase_offset 90 (reference 1.5708)"
    assert differing_fields(_Gait(0.2 * (1 + 1e-12), math.pi / 2), ref) == ""
    assert differing_fields(_Gait(0.3, 0.0, 4), ref).count("(reference") == 3
    assert differing_fields(0.2, 0.2) is None and differing_fields(ref, (0.2, 1.0)) is None
    # a compare that accepts both (a behaviour, as 12.2's rolling): the pass says what differs
    # (answers cross the wire from the learner's kernel: a snakelab dataclass)
    from snakelab.gait import gait3d_preset

    gait = gait3d_preset("rolling", n_joints=9, amplitude=0.2, frequency=3.0)
    ex = Exercise(id="0.4", title="gait", name="gait", reference=lambda: gait,
                  cases=lambda: [Case("", ())], hint="h",
                  compare=lambda got, exp: (got.amplitude_lateral > 0.1, "too small"))
    msg = check(ex, lambda: dataclasses.replace(gait, phase_offset=90.0), verbose=False).cases[0].message
    assert msg.startswith("✓") and "differs from the reference in phase_offset 90 (reference" in msg
    assert "reference's values" in check(ex, lambda: gait, verbose=False).cases[0].message
    small = dataclasses.replace(gait, amplitude_lateral=0.05)
    msg = check(ex, lambda: small, verbose=False).cases[0].message
    assert msg.startswith("✗") and "amplitude_lateral 0.05 (reference 0.2)" in msg
    assert "too small" in msg


# -- chapter 6: the mistakes a student made that earned (nearly) full marks ----------------------
def _ch06_mistake(name: str):
    """A wrong answer to 6.1–6.3 built from the reference with one mistake."""
    from dataclasses import replace

    from snakelab.grading import ch06

    def reset_to_rest(p):
        return replace(p, V_reset=p.E_L)

    return {
        "6.1: resets to E_L": lambda v, i, di, w, p, dt: ch06.lif_step(v, i, di, w, reset_to_rest(p), dt),
        "6.1: no reset": lambda v, i, di, w, p, dt: ch06.lif_step(v, i, di, w, replace(p, V_th=p.V_th + 500.0), dt),
        "6.2: resets to E_L": lambda c, p: ch06.analytic_rate(c, reset_to_rest(p)),
        "6.2: forgets t_ref": lambda c, p: ch06.analytic_rate(c, replace(p, t_ref=0.0)),
        "6.2: t_ref in s": lambda c, p: ch06.analytic_rate(c, replace(p, t_ref=p.t_ref / 1000.0)),
        "6.3: resets to E_L": lambda c, p, dt: ch06.grid_rate(c, reset_to_rest(p), dt),
        "6.3: forgets t_ref": lambda c, p, dt: ch06.grid_rate(c, replace(p, t_ref=0.0), dt),
    }[name]


CH06_MISTAKES = ["6.1: resets to E_L", "6.1: no reset", "6.2: resets to E_L", "6.2: forgets t_ref",
                 "6.2: t_ref in s", "6.3: resets to E_L", "6.3: forgets t_ref"]


@pytest.mark.parametrize("mistake", CH06_MISTAKES)
@pytest.mark.parametrize("draw", [None, 1, 2])
def test_chapter_6_cases_fail_the_common_mistakes_in_at_least_two_cases(mistake, draw):
    """A reset to E_L (every case had V_reset = E_L: 10/10), a step without the reset (one
    crossing case: 8/10) and a rate without t_ref (cases with t_ref = 0: 8/10) each fail at
    least two cases, in the self-check (``draw`` None) and in the grade's draws."""
    from snakelab.grading.core import drawn_cases

    with drawn_cases(draw):
        res = check(mistake.split(":")[0], _ch06_mistake(mistake), verbose=False)
    assert len(res.cases) - res.n_passed >= 2, (mistake, draw, res.n_passed, len(res.cases))


# -- chapter 8: the wrong answers of a student that earned 10/10 on 8.2 and 8.4 -------------------
def _reading(origin, angle, segs, lo, hi, *, order=False, line=False, behind=False):
    """8.2 written out, with one of the student's mistakes switched on."""
    o = np.asarray(origin, float)
    d = np.array([np.cos(angle), np.sin(angle)])
    hits = []
    for x0, y0, x1, y1 in np.asarray(segs, float):
        e = np.array([x1 - x0, y1 - y0])
        den = d[0] * (-e[1]) - d[1] * (-e[0])
        if abs(den) < 1e-12:
            continue
        r = np.array([x0, y0]) - o
        t = (r[0] * (-e[1]) - r[1] * (-e[0])) / den
        s = (d[0] * r[1] - d[1] * r[0]) / den
        if behind:
            t = abs(t)
        if (line or 0.0 <= s <= 1.0) and t > 0.0:
            hits.append(t)
    if not hits:
        return float(hi)
    t = hits[0] if order else min(hits)
    return float(hi) if t > hi else float(max(t, lo))


def _if_spikes(d, a, b, d_max, window, dt, *, tol=1e-9, strict=False, extra_step=0):
    """8.4 written out as a step-by-step accumulation, with one of the student's mistakes."""
    d = np.asarray(d, float)
    valid = np.isfinite(d) & (d > 0) & (d <= d_max)
    x = np.where(valid, 1.0 - np.where(valid, d, d_max) / d_max, 0.0)
    inc = (a * x + b) * dt
    u, n = np.zeros(d.size), np.zeros(d.size, int)
    for _ in range(int(round(window / dt)) + extra_step):
        u = u + inc
        fire = u > 1.0 + 1e-9 if strict else u >= 1.0 - tol
        n += fire
        u = np.where(fire, 0.0, u)
    return n


CH08_MISTAKES = {
    "8.2: the first hit in list order": lambda *a: _reading(*a, order=True),
    "8.2: walls as infinite lines": lambda *a: _reading(*a, line=True),
    "8.2: walls behind the sensor count": lambda *a: _reading(*a, behind=True),
    "8.4: u ≥ 1 without a tolerance": lambda *a: _if_spikes(*a, tol=0.0),
    "8.4: u > 1": lambda *a: _if_spikes(*a, strict=True),
    "8.4: one step too many": lambda *a: _if_spikes(*a, extra_step=1),
}


def test_chapter_8_right_answers_written_out_pass():
    assert check("8.2", lambda *a: _reading(*a), verbose=False).status == "passed"
    assert check("8.4", lambda *a: _if_spikes(*a), verbose=False).status == "passed"


@pytest.mark.parametrize("mistake", list(CH08_MISTAKES))
@pytest.mark.parametrize("draw", [None, 1, 2])
def test_chapter_8_cases_catch_the_answers_that_earned_full_marks(mistake, draw):
    """Each of these earned 10/10 on several seeds before 8.2 had its nearest-of-two, beside
    and behind cases and 8.4 its rounding and window-edge cases."""
    from snakelab.grading.core import drawn_cases

    with drawn_cases(draw):
        res = check(mistake.split(":")[0], CH08_MISTAKES[mistake], verbose=False)
    assert res.n_passed < len(res.cases), (mistake, draw)


@pytest.mark.parametrize("scale, unit", [(100.0, "cm"), (1000.0, "mm")])
def test_a_length_in_cm_or_mm_is_told_its_unit(scale, unit):
    """8.2 in cm was told only "off by 28 (9.9e+03 %)"; now as a wrong answer in degrees is."""
    from snakelab.grading import ch08

    res = check("8.2", lambda *a: scale * ch08.proximity_reading(*a), verbose=False)
    assert res.n_passed == 0
    assert all(f"the answer is in {unit}" in c.message and f"return m, not {unit}" in c.message
               for c in res.cases)
    off = check("8.2", lambda *a: 3.0 * ch08.proximity_reading(*a), verbose=False)
    assert not any("the answer is in" in c.message for c in off.cases)
