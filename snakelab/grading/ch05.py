"""Exercises of chapter 5, smooth gait transitions (thesis §4.3–4.4, Figs. 4.5–4.12).

5.1 the set-point jump of the closed-form ("sinusoid") gait when its parameters switch;
5.2 the CPG controller's largest set-point change per 5 ms step across a switch;
5.3 the peak-torque ratio of a simulated transition on the planar snake;
5.4 how far a follower strays from a leader's track (the tail from the head's path).

Cases are drawn from fixed seeds; expected answers come from the reference implementation
(:mod:`snakelab.gait`, :mod:`snakelab.control`, :mod:`snakelab.tasks`, :mod:`snakelab.analysis`)
at grading time. The simulated records of 5.3 are computed once per process (they are
deterministic) and handed to the learner's function as deep copies.
"""

from __future__ import annotations

import copy
import math
from functools import lru_cache

import numpy as np

from snakelab.analysis import track_deviation, transition_torque_ratio
from snakelab.control import SlitheringController
from snakelab.control.cpg_controller import CPGController
from snakelab.gait import SlitheringParams, joint_angles
from snakelab.grading.core import Case, Exercise, case_rng, close
from snakelab.tasks import PLANAR_TRANSITION_GAIT, setpoints, switched_run


def sinusoid_jump(p0: SlitheringParams, p1: SlitheringParams, t_switch: float) -> float:
    """Reference of 5.1: max_i |φ_i(p1, t_s) − φ_i(p0, t_s)| of the closed form (3.8), rad."""
    return float(np.max(np.abs(joint_angles(p1, t_switch) - joint_angles(p0, t_switch))))


def cpg_largest_step(p0: SlitheringParams, p1: SlitheringParams, t_switch: float,
                     t_end: float) -> float:
    """Reference of 5.2: largest |Δx_i| per 5 ms step of a CPGController (start="steady"), rad."""
    _, sp = setpoints(CPGController(p0, start="steady"), p1, t_switch, t_end)
    return float(np.abs(np.diff(sp, axis=0)).max())


def torque_peak_ratio(record, t_switch: float) -> float:
    """Reference of 5.3: peak |τ| in (t_s, t_s + 1] ÷ peak |τ| in (t_s − 2, t_s]."""
    return transition_torque_ratio(record.t, record.torques, t_switch, joints="max",
                                   reference=(-2.0, 0.0), response=(0.0, 1.0))


#: Units of the case parameters of chapter 5 (₀ before the switch, ₁ after it).
UNITS = {"ω₀": "rad/s", "ω₁": "rad/s", "A₀": "rad", "A₁": "rad", "C₀": "rad", "C₁": "rad",
         "t_switch": "s", "t_end": "s"}


def _change(rng, p0: SlitheringParams, kind: str) -> tuple[SlitheringParams, dict]:
    """The gait after a switch of ``kind``, and the changed parameter before and after."""
    if kind == "frequency":
        w = float(rng.uniform(1.3, 2.0) * p0.temporal_frequency)
        return p0.with_(temporal_frequency=w), {"ω₀": p0.temporal_frequency, "ω₁": w}
    if kind == "amplitude":
        a = float(rng.uniform(math.radians(45), math.radians(60)))
        return p0.with_(amplitude=a), {"A₀": p0.amplitude, "A₁": a}
    c = float(rng.uniform(math.radians(10), math.radians(30)))
    return p0.with_(bias=c), {"C₀": p0.bias, "C₁": c}


def _base(rng) -> SlitheringParams:
    return SlitheringParams(amplitude=float(rng.uniform(math.radians(20), math.radians(40))),
                            temporal_frequency=float(rng.uniform(0.8, 1.5) * math.pi))


def _cases_5_1() -> list[Case]:
    rng = case_rng(501)
    cases = []
    for kind in ("frequency", "amplitude", "bias", "frequency", "amplitude"):
        p0 = _base(rng)
        p1, what = _change(rng, p0, kind)
        ts = float(np.round(rng.uniform(5.0, 10.0), 3))
        cases.append(Case(f"{kind} switch", (p0, p1, ts), params={**what, "t_switch": ts}))
    return cases


def _cases_5_2() -> list[Case]:
    rng = case_rng(502)
    cases = []
    for kind in ("frequency", "amplitude", "bias", "frequency"):
        p0 = _base(rng)
        p1, what = _change(rng, p0, kind)
        ts = float(np.round(rng.uniform(0.5, 1.5), 3))
        cases.append(Case(f"{kind} switch", (p0, p1, ts, ts + 2.0),
                          params={**what, "t_switch": ts, "t_end": ts + 2.0}))
    return cases


@lru_cache(maxsize=None)
def _torque_record(controller: str, kind: str, t_switch: float):
    p0 = PLANAR_TRANSITION_GAIT
    p1 = (p0.with_(temporal_frequency=1.2 * math.pi) if kind == "acceleration"
          else p0.with_(amplitude=math.radians(60)))
    make = CPGController if controller == "CPG" else SlitheringController
    return switched_run(make(p0), p1, t_switch, t_switch + 1.5)


def _cases_5_3() -> list[Case]:
    rng = case_rng(503)
    cases = []
    for controller, kind in (("CPG", "acceleration"), ("sinusoid", "acceleration"),
                             ("CPG", "body shape"), ("sinusoid", "body shape")):
        ts = float(np.round(rng.uniform(6.0, 7.0), 3))   # after the start-up has died out
        cases.append(Case(f"{controller}, {kind}", (_torque_record(controller, kind, ts), ts),
                          params={"t_switch": ts}))
    # the windows' edges: a sample at exactly t = t_s belongs to the window before, (t_s − 2, t_s],
    # not to the one after (found by a student: swapped edges, t_s ≤ t < t_s + 1, passed every
    # case, as no real sample's torque at an edge was a window's peak)
    # (its switch time, joint and height drawn like the others': a fixed case had the same
    # answer in the self-check and in the grade, so a memorised number earned it)
    ts = float(np.round(rng.uniform(6.0, 7.0), 3))
    rec = copy.deepcopy(_torque_record("CPG", "acceleration", ts))
    k = int(np.argmin(np.abs(rec.t - ts)))
    joint = int(rng.integers(0, rec.torques.shape[1]))
    rec.torques[k, joint] = float(rng.uniform(2.0, 4.0)) * float(np.abs(rec.torques).max())
    ts = float(rec.t[k])
    cases.append(Case("CPG, acceleration, a made-up torque spike at exactly t = t_s",
                      (rec, ts), params={"t_switch": ts}))
    return cases


def _cases_5_4() -> list[Case]:
    rng = case_rng(504)
    cases = []
    for k in range(3):                      # random polylines and points around them
        track = np.cumsum(rng.normal(0.0, 1.0, (int(rng.integers(2, 9)), 2)), axis=0)
        pts = track.mean(axis=0) + rng.normal(0.0, 2.0, (int(rng.integers(1, 12)), 2))
        m = len(pts)
        cases.append(Case(f"random track of {len(track)} points, {m} point{'s' if m > 1 else ''}",
                          (track, pts)))
    track = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 1.0]])     # a repeated point
    cases.append(Case("track with a zero-length segment, points beyond both ends",
                      (track, np.array([[-1.0, -1.0], [2.0, 2.0], [0.5, 0.25], [1.0, 0.5]]))))
    rec = _torque_record("CPG", "body shape", 6.5)                        # a real snake run
    # every 50 ms of the head's path (4–5 cm apart) and every 20 ms of the tail: 160 × 50
    # pairs, so that an honest loop over segments and points (the hint's) ends in well under
    # the case's time limit (with every 5 ms sample, 1,600 × 200, a loop took 8.3 s)
    head = rec.head_xy[rec.t <= 8.0][::10]
    tail = rec.positions[(rec.t > 7.0) & (rec.t <= 8.0), -1][::4]
    cases.append(Case("the snake's tail against its head's path (CPG, A 40° → 60°)", (head, tail)))
    return cases


EXERCISES = [
    Exercise(
        id="5.1", title="set-point jump of the closed-form switch", name="sinusoid_jump",
        reference=sinusoid_jump, cases=_cases_5_1, compare=close(1e-9, 1e-9), units=UNITS,
        unit="rad",
        hint="evaluate joint_angles(p0, t_switch) and joint_angles(p1, t_switch) (3.8) and return "
             "the largest absolute difference over the joints, in rad"),
    Exercise(
        id="5.2", title="CPG's largest set-point step across a switch", name="cpg_largest_step",
        reference=cpg_largest_step, cases=_cases_5_2, compare=close(1e-6, 1e-9), units=UNITS,
        unit="rad",
        hint="CPGController(p0, start='steady'); for t on np.arange(0, t_end + dt/2, dt) with "
             "dt = 5 ms, assign .params = p1 once t ≥ t_switch, then take .targets(t)[0]; "
             "return the largest |difference| between consecutive samples over all joints"),
    Exercise(
        id="5.3", title="peak-torque ratio of a transition", name="torque_peak_ratio",
        reference=torque_peak_ratio, cases=_cases_5_3, compare=close(1e-9, 1e-9), units=UNITS,
        hint="m = max over joints of |record.torques| per sample; peak of m for t_s < t ≤ t_s + 1 "
             "divided by the peak of m for t_s − 2 < t ≤ t_s"),
    Exercise(
        id="5.4", title="distance from a track", name="track_distance",
        reference=track_deviation, cases=_cases_5_4, compare=close(1e-9, 1e-9), units=UNITS,
        unit="m",
        hint="for each segment a→b: s = clip(((p − a)·(b − a)) / |b − a|², 0, 1) (s = 0 when "
             "a = b), distance |p − a − s (b − a)|; return, for every point, the smallest "
             "distance over all segments, as an array of shape (M,)"),
]
