"""Exercises of chapter 3, body regulation and head compensation (thesis §3.3–3.4, eqs. 3.17–3.24).

3.1 the body-regulation factors P_i, linear from the head to the tail (3.17–3.18);
3.2 the head-yaw oscillation amplitude of a simulated run (Fig. 3.5);
3.3 the head-compensation angle for joint 1 from joints 2…N (snakelab's least-squares form).
"""

from __future__ import annotations

import math

from snakelab.analysis import yaw_amplitude
from snakelab.gait import SlitheringParams, body_profile, head_compensation_angle, joint_angles
from snakelab.grading.core import Case, Exercise, case_rng, close

#: Units of the case parameters of chapter 3.
UNITS = {"p_head": "", "p_tail": "", "N": "", "ω": "rad/s", "duration": "s", "period": "s",
         "β": "rad", "C": "rad", "t": "s", "φ_2…φ_N": "rad"}


def _cases_3_1() -> list[Case]:
    rng = case_rng(301)
    cases = [Case("", (1.0, 1.0, 8), params={"p_head": 1.0, "p_tail": 1.0, "N": 8})]
    for _ in range(4):
        ph, pt = (float(v) for v in rng.uniform(0.0, 1.0, 2))
        n = int(rng.integers(2, 15))
        cases.append(Case("", (ph, pt, n), params={"p_head": ph, "p_tail": pt, "N": n}))
    return cases


def _cases_3_2() -> list[Case]:
    from snakelab.tasks import run_gait

    rng = case_rng(302)
    cases = []
    for p_head in (1.0, 0.5, 0.2):
        omega = float(rng.uniform(1.2 * math.pi, 1.8 * math.pi))
        p = SlitheringParams(p_head=p_head, temporal_frequency=omega)
        duration = 2.0 + float(rng.uniform(0.0, 1.0))
        rec = run_gait(p, duration).after(0.5)
        cases.append(Case("simulated head yaw", (rec.t, rec.head_yaw, p.period),
                          params={"p_head": p_head, "ω": omega, "duration": duration,
                                  "period": p.period}))
    return cases


def _cases_3_3() -> list[Case]:
    rng = case_rng(303)
    cases = []
    for _ in range(5):
        n = int(rng.integers(6, 13))
        beta = float(rng.uniform(2 * math.pi / 10, 2 * math.pi / 5))
        p = SlitheringParams(amplitude=float(rng.uniform(0.3, 0.8)), phase_lag=beta, n_joints=n,
                             bias=float(rng.uniform(-0.1, 0.1)))
        t = float(rng.uniform(0.0, p.period))
        rest = joint_angles(p, t)[1:]
        cases.append(Case("", (rest, beta),
                          params={"N": n, "β": beta, "C": p.bias, "t": t, "φ_2…φ_N": rest}))
    return cases


EXERCISES = [
    Exercise(
        id="3.1", title="body-regulation factors P_i", name="body_factors",
        reference=body_profile, cases=_cases_3_1, compare=close(1e-9, 1e-12), units=UNITS,
        hint="P_i goes linearly from p_head at joint 1 to p_tail at joint N (numpy.linspace); "
             "shape (N,)"),
    Exercise(
        id="3.2", title="head-yaw oscillation amplitude", name="head_yaw_amplitude",
        reference=yaw_amplitude, cases=_cases_3_2, compare=close(1e-2, 1e-4), units=UNITS,
        unit="rad",
        hint="keep the last whole periods, remove a least-squares straight line in time from the "
             "yaw, then amplitude = √2 × RMS of what is left"),
    Exercise(
        id="3.3", title="head-compensation angle φ_1 from φ_2…φ_N", name="head_compensation",
        reference=head_compensation_angle, cases=_cases_3_3, compare=close(1e-6, 1e-9),
        units=UNITS, unit="rad",
        hint="y_k = −Σ_{j=2..k} φ_j for k = 1…N (y_1 = 0); fit y_k ≈ c + s·k + a·cos(βk) + "
             "b·sin(βk) by least squares and return c"),
]
