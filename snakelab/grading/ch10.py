"""Exercises of chapter 10: tracking with obstacle avoidance (thesis §6.4, Algorithms 2–3,
Fig. 6.12, Table A.4).

10.1 the event-based reward of Algorithm 2 over a whole episode: nothing during the episode; at
     its last step, only to an output whose sensors saw an obstacle in the last ``window``
     steps, +1 after a collision, −1 after the target was lost, 0 after any other ending;
10.2 the controller selection of Algorithm 3 for many situations at once, with its edge case:
     with an obstacle detected the tracking command steers only when it has the same sign as the
     avoidance command (sgn 0 = 0) and a strictly larger magnitude; without obstacles it always
     steers. A wrong answer is shown at its first wrong situation (the inputs, expected and got
     as pathway names) with a hint for the mistake that situation reveals (:data:`HINTS_10_2`);
10.3 the opposite-side ("coward", Braitenberg) wiring matrix of the avoidance network for a
     sensor layout given by the rays' mounting angles: the left output hears the right-side
     sensors, the right output the left-side ones, a ray straight ahead or back neither.

Cases are drawn from fixed seeds. Expected answers come from :mod:`snakelab.tasks.avoidance`
(``obstacle_reward``, ``choose_angle``, ``coward_mask``) at grading time; the default sensor
layout is :class:`snakelab.sim2d.ProximitySensorParams`' (our reading of Fig. 6.12).
"""

from __future__ import annotations

import math

import numpy as np

from snakelab.grading.core import Case, Exercise, case_rng, close, num
from snakelab.sim2d import ProximitySensorParams
from snakelab.tasks.avoidance import choose_angle, coward_mask, obstacle_reward

#: The ways an episode can end in the cases of 10.1 (the task's own reasons).
ENDINGS = ("collision", "target lost", "step limit")


# -- references (thin wrappers with the exercises' signatures) --------------------------------
def episode_rewards(termination, detected, window) -> np.ndarray:
    """(T, 2) rewards (left, right output) for every control step of an episode of T steps that
    ended with ``termination``: zeros, except the last row, Algorithm 2's terminal reward to each
    output whose sensors saw an obstacle (``detected[t, j]``) in the last ``window`` steps."""
    det = np.asarray(detected, dtype=bool)
    rewards = np.zeros(det.shape)
    rewards[-1] = obstacle_reward(termination, det[-int(window):].any(axis=0))
    return rewards


def tracking_wins(alpha_tf, beta_oa, obstacle) -> np.ndarray:
    """(K,) bools: True where Algorithm 3 lets the tracking command α_tf steer, False where the
    avoidance command β_oa does, for K situations (``obstacle[k]``: an obstacle is detected)."""
    return np.array([choose_angle(a, b, bool(o)) == "tracking"
                     for a, b, o in zip(np.asarray(alpha_tf, float).tolist(),
                                        np.asarray(beta_oa, float).tolist(),
                                        np.asarray(obstacle, bool).tolist())])


def coward_wiring(angles) -> np.ndarray:
    """(n, 2) bools: sensor i reaches output j (0 left, 1 right). A ray pointing left
    (0 < angle < π) is a left sensor, one pointing right (−π < angle < 0) a right sensor, one
    straight ahead (0) or back (π) on neither side; the left output hears the right sensors."""
    a = np.asarray(angles, dtype=float)
    s = np.sin(a)
    left = tuple(int(i) for i in np.flatnonzero(s > 1e-9))
    right = tuple(int(i) for i in np.flatnonzero(s < -1e-9))
    return coward_mask(len(a), left=left, right=right)


# -- feedback ---------------------------------------------------------------------------------
def _steers(wins) -> str:
    return "tracking" if wins else "avoidance"


#: 10.2: a hint for each known mistake (and for each kind of situation it shows up in).
HINTS_10_2 = {
    "no obstacle": "without an obstacle the tracking command always steers, whatever the "
                   "angles (return True where obstacle is False)",
    "equal": "equal magnitudes with the same sign (both 0 included) go to avoidance: the edge "
             "case needs |α_tf| > |β_oa| strictly — is there a >= where a > belongs?",
    "zero": "sgn(0) = 0: a zero command turns neither way, so it never has the sign of a "
            "non-zero one and avoidance steers; np.sign gives 0 for 0, a test like "
            "(α_tf >= 0) == (β_oa >= 0) counts 0 as positive",
    "signs": "the two commands turn opposite ways here: the tracking command keeps control "
             "only when sgn(α_tf) = sgn(β_oa) as well as |α_tf| > |β_oa| — are the signs "
             "compared, not only the magnitudes?",
    "edge case": "this is the edge case: same sign and |α_tf| > |β_oa|, so the tracking "
                 "command already turns away further and keeps steering",
    "avoidance larger": "with an obstacle the avoidance command steers unless the tracking "
                        "command turns the same way and further: here |α_tf| < |β_oa|",
}


def _slips_10_2(a: np.ndarray, b: np.ndarray, o: np.ndarray) -> dict:
    """The answers of the known mistakes of 10.2, by the hint that fits each."""
    same, larger = np.sign(a) == np.sign(b), np.abs(a) > np.abs(b)
    return {"equal": np.where(o, same & (np.abs(a) >= np.abs(b)), True),      # >= for >
            "signs": np.where(o, larger, True),                                # no sign test
            "zero": np.where(o, larger & ((a >= 0) == (b >= 0)), True),        # sgn via >= 0
            "no obstacle": np.where(o, larger & same, False)}


def _kind_10_2(a: float, b: float, o: bool) -> str:
    """What the situation a wrong element is in tests (a key of :data:`HINTS_10_2`)."""
    if not o:
        return "no obstacle"
    if abs(a) == abs(b) and np.sign(a) == np.sign(b):
        return "equal"
    if a == 0.0 or b == 0.0:
        return "zero"
    if np.sign(a) != np.sign(b):
        return "signs"
    return "edge case" if abs(a) > abs(b) else "avoidance larger"


def explain_10_2(got, expected, alpha_tf, beta_oa, obstacle):
    """10.2's feedback: the situation at the first wrong element (α_tf, β_oa, obstacle →
    expected and got as pathway names), how many are wrong, and a hint: the one of the known
    mistake the whole answer matches (of several, the one the first wrong situation tests),
    else the one for the first wrong situation (:data:`HINTS_10_2`). ``None`` for an answer of
    the wrong shape."""
    e = np.asarray(expected, dtype=bool)
    g = np.asarray(got, dtype=float)
    if g.shape != e.shape:
        return None
    g = g != 0
    wrong = np.flatnonzero(g != e)
    if not wrong.size:
        return None
    a, b = np.asarray(alpha_tf, float) + 0.0, np.asarray(beta_oa, float) + 0.0   # no −0
    o = np.asarray(obstacle, bool)
    k = int(wrong[0])
    here = _kind_10_2(a[k], b[k], bool(o[k]))
    matches = [name for name, slip in _slips_10_2(a, b, o).items() if np.array_equal(slip, g)]
    kind = here if here in matches or not matches else matches[0]
    what = (f"{wrong.size} of {e.size} situations wrong; the first, k = {k}: "
            f"α_tf = {num(a[k], '+.2f')} rad, β_oa = {num(b[k], '+.2f')} rad, "
            f"{'an obstacle' if o[k] else 'no obstacle'} → expected {_steers(e[k])} "
            f"({bool(e[k])}), got {_steers(g[k])} ({bool(g[k])})")
    return what, HINTS_10_2[kind]


# -- cases ------------------------------------------------------------------------------------
def _episode(steps: int, left_at=(), right_at=()) -> np.ndarray:
    """(steps, 2) detections: True at the listed steps."""
    det = np.zeros((steps, 2), dtype=bool)
    for col, at in ((0, left_at), (1, right_at)):
        for t in at:
            det[t, col] = True
    return det


def _cases_10_1() -> list[Case]:
    rng = case_rng(1001)
    cases = [
        Case("collision, only the left output's sensors (the right side) saw the obstacle, "
             "just before the end", (ENDINGS[0], _episode(30, left_at=range(22, 30)), 10)),
        Case("target lost while evading an obstacle seen by the right output's sensors",
             (ENDINGS[1], _episode(50, right_at=range(30, 45)), 20)),
        Case("collision with obstacles on both sides", (ENDINGS[0], _episode(
            25, left_at=range(15, 25), right_at=range(18, 24)), 8)),
        Case("target lost, no obstacle seen at all: no reward",
             (ENDINGS[1], _episode(40), 20)),
        Case("the step limit, an obstacle seen near the end: 0 (neither Algorithm 2 case)",
             (ENDINGS[2], _episode(35, left_at=range(28, 35)), 10)),
        Case("target lost; the left output's sensors saw an obstacle long ago, outside the "
             "window, the right output's just now",
             (ENDINGS[1], _episode(60, left_at=range(5, 15), right_at=range(50, 58)), 12)),
        Case("collision; obstacles seen on the window's first step (left output: in) and one "
             "step before it (right output: out)",
             (ENDINGS[0], _episode(20, left_at=(15,), right_at=(14,)), 5)),
    ]
    for k in range(4):
        steps = int(rng.integers(10, 80))
        window = int(rng.integers(1, 25))
        det = np.zeros((steps, 2), dtype=bool)
        for col in range(2):
            if rng.random() < 0.7:
                a = int(rng.integers(0, steps))
                det[a:min(steps, a + int(rng.integers(1, 15))), col] = True
        det[steps - int(rng.integers(1, window + 1)), int(rng.integers(0, 2))] = True   # in it
        end = ENDINGS[k % 2] if k < 2 else str(rng.choice(ENDINGS[:2]))
        cases.append(Case(f"random episode of {steps} steps ending in {end!r}, window {window}",
                          (end, det, window)))
    return cases


def _cases_10_2() -> list[Case]:
    rng = case_rng(1002)
    # (α_tf, β_oa, obstacle): every branch of Algorithm 3 and its edge case
    table = [(0.3, 0.2, True),      # same sign, tracking larger: the edge case, tracking
             (-0.4, -0.1, True),    # the same to the right
             (0.1, 0.3, True),      # same sign, avoidance larger: avoidance
             (-0.5, 0.2, True),     # opposite signs, tracking larger: avoidance
             (0.5, -0.2, True),
             (0.25, 0.25, True),    # equal: avoidance (strictly larger needed)
             (-0.3, -0.3, True),
             (0.0, 0.0, True),      # both 0: avoidance
             (0.2, 0.0, True),      # avoidance 0, tracking not: signs differ, avoidance
             (-0.3, 0.4, False),    # no obstacle: tracking, whatever the angles
             (0.1, 0.3, False),
             (0.25, 0.25, False)]
    a, b, o = (np.array(col) for col in zip(*table))
    cases = [Case("hand-picked: every branch, the edge case, equal magnitudes, zeros", (a, b, o))]
    for k in range(4):
        n = int(rng.integers(12, 30))
        # angles on a coarse grid (steps of 0.1 rad) so that equal magnitudes and zeros occur
        a = rng.integers(-5, 6, n) / 10.0
        b = rng.integers(-5, 6, n) / 10.0
        b[: n // 4] = a[: n // 4] * rng.choice([-1.0, 1.0], n // 4)   # |α| = |β|
        o = rng.random(n) < 0.7
        cases.append(Case(f"{n} random situations on a 0.1 rad grid, some of equal magnitude, "
                          f"{int(o.sum())} with an obstacle", (a, b, o)))
    return cases


def _cases_10_3() -> list[Case]:
    rng = case_rng(1003)
    q = math.pi / 4
    cases = [Case("the five rays of Fig. 6.12 (left front, left rear, forward, right front, "
                  "right rear)", (np.array(ProximitySensorParams().angles),)),
             Case("three rays: left, forward, right", (np.array([q, 0.0, -q]),)),
             Case("right side listed first, a forward ray in the middle",
                  (np.array([-q, -2 * q, 0.0, 2 * q, q]),)),
             Case("eight rays around the head, one straight back (π)",
                  (np.array([0.0, q, 2 * q, 3 * q, math.pi, -3 * q, -2 * q, -q]),))]
    for _ in range(3):
        n = int(rng.integers(4, 10))
        a = rng.uniform(0.1, math.pi - 0.1, n) * rng.choice([-1.0, 1.0], n)
        a[0], a[1] = abs(a[0]), -abs(a[1])                       # at least one on each side
        a[rng.integers(2, n)] = 0.0                              # a forward ray somewhere
        a = a[rng.permutation(n)]
        cases.append(Case(f"{n} rays at random angles, one forward", (a,)))
    return cases


EXERCISES = [
    Exercise(
        id="10.1", title="Algorithm 2: the terminal obstacle reward", name="episode_rewards",
        reference=episode_rewards, cases=_cases_10_1, compare=close(0.0, 1e-12),
        hint="every row 0 except the last; an output saw an obstacle when detected[-window:, j] "
             "has a True; it gets +1 after 'collision', −1 after 'target lost', 0 after any "
             "other ending; an output that saw nothing gets 0"),
    Exercise(
        id="10.2", title="Algorithm 3: which command steers", name="tracking_wins",
        reference=tracking_wins, cases=_cases_10_2, compare=close(0.0, 1e-12),
        hint="without an obstacle the tracking command steers; with one, only when "
             "sgn(α_tf) = sgn(β_oa) and |α_tf| > |β_oa| (strictly: equal magnitudes and "
             "opposite signs go to avoidance; sgn(0) = 0, so a zero command does too)",
        explain=explain_10_2),
    Exercise(
        id="10.3", title="the opposite-side (coward) wiring matrix", name="coward_wiring",
        reference=coward_wiring, cases=_cases_10_3, compare=close(0.0, 1e-12),
        hint="shape (n_sensors, 2), column 0 the left output, column 1 the right; a left ray "
             "(sin(angle) > 0) reaches the right output, a right ray (sin(angle) < 0) the left "
             "one; a ray at 0 or π reaches neither"),
]
