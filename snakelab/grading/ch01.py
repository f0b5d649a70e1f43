"""Exercises of chapter 1, the serpentine gait (thesis §3.1, eqs. 3.1–3.8).

1.1 joint angles of a chain laid on the serpentine curve (3.3–3.5);
1.2 the travelling wave with bias and start-up damping (3.6–3.8);
1.3 the net forward speed of a simulated snake over whole gait periods.

Cases are drawn from fixed seeds; expected answers come from the reference implementation
(:mod:`snakelab.gait`, :mod:`snakelab.analysis`) at grading time.
"""

from __future__ import annotations

import math

import numpy as np

from snakelab.analysis import forward_speed
from snakelab.gait import SlitheringParams, joint_angles, serpentine_joint_angles
from snakelab.grading.core import Case, Exercise, case_rng, close

#: Units of the slithering gait's parameters (3.8) as the feedback shows them.
UNITS_GAIT = {"A": "rad", "ω": "rad/s", "β": "rad", "C": "rad", "λ": "1/s", "N": "", "t": "s"}


def _cases_1_1() -> list[Case]:
    rng = case_rng(101)
    cases = []
    for _ in range(5):
        alpha = float(rng.uniform(0.3, 1.2))
        wavelength = float(rng.uniform(1.0, 4.0))
        module_length = float(rng.uniform(0.1, 0.5))
        n = int(rng.integers(4, 13))
        cases.append(Case("", (alpha, wavelength, module_length, n),
                          params={"α": alpha, "L": wavelength, "2l": module_length, "N": n}))
    return cases


def _cases_1_2() -> list[Case]:
    """Seeded gaits; cases 1–2 have no start-up damping, cases 1 and 3 no bias."""
    rng = case_rng(102)
    t = np.linspace(0.0, 3.0, 7)
    cases = []
    for k in range(5):
        amp = float(rng.uniform(math.radians(10), math.radians(50)))
        omega = float(rng.uniform(0.5 * math.pi, 2.0 * math.pi))
        beta = float(rng.uniform(0.3, 1.2))
        bias = 0.0 if k in (0, 2) else float(rng.uniform(-0.3, 0.3))
        lam = 0.0 if k in (0, 1) else float(rng.uniform(0.5, 3.0))
        n = int(rng.integers(4, 11))
        p = SlitheringParams(amplitude=amp, temporal_frequency=omega, phase_lag=beta, bias=bias,
                             startup_rate=lam, n_joints=n)
        cases.append(Case("", (p, t.copy()),
                          params={"A": amp, "ω": omega, "β": beta, "C": bias, "λ": lam, "N": n,
                                  "t": t}))
    return cases


def _record_case(amplitude_deg: float, omega: float, duration: float):
    from snakelab.tasks import run_gait

    p = SlitheringParams(amplitude=math.radians(amplitude_deg), temporal_frequency=omega)
    rec = run_gait(p, duration)
    return rec.t, rec.com_xy, p.period


def _cases_1_3() -> list[Case]:
    rng = case_rng(103)
    cases = []
    for _ in range(4):
        amp = float(rng.uniform(20.0, 50.0))
        omega = float(rng.uniform(1.0 * math.pi, 2.0 * math.pi))
        duration = float(rng.uniform(2.2, 3.5))
        t, xy, period = _record_case(amp, omega, duration)
        cases.append(Case("simulated run", (t, xy, period),
                          params={"A": math.radians(amp), "ω": omega, "duration": duration,
                                  "period": period}))
    # a drawn path that turns through 1 rad and wiggles once per period: its path length is
    # 6 % longer than the chord (and the net speed without the whole-period cut 4 % lower), so
    # an answer that sums the path fails here
    period, radius, speed = 2.0, 0.6, 0.15
    t = np.arange(0.0, 5.3, 0.05)
    angle = speed * t / radius
    wiggle = 0.02 * np.sin(2.0 * math.pi * t / period)
    xy = np.column_stack([(radius - wiggle) * np.sin(angle),
                          radius - (radius - wiggle) * np.cos(angle)])
    cases.append(Case("a drawn path that turns", (t, xy, period),
                      params={"duration": float(t[-1]), "period": period}))
    return cases


EXERCISES = [
    Exercise(
        id="1.1", title="joint angles on the serpentine curve (eq. 3.5)", name="curve_joint_angles",
        reference=serpentine_joint_angles, cases=_cases_1_1, compare=close(1e-6, 1e-9),
        units={"α": "rad", "L": "m", "2l": "m", "N": ""}, unit="rad",
        hint="φ_i = −2α·sin(b·l)·sin((i−1)·β) with b = 2π/L, l = half a module, β = 2·b·l; "
             "i runs from 1, so joint 1 is 0"),
    Exercise(
        id="1.2", title="travelling wave with bias and start-up (eq. 3.8)", name="travelling_wave",
        reference=joint_angles, cases=_cases_1_2, compare=close(1e-6, 1e-9),
        units=UNITS_GAIT, unit="rad",
        hint="A·(1 − e^{−λt})·sin(ωt − (i−1)β) + C, with the factor 1 when λ = 0; return shape "
             "(len(t), N)"),
    Exercise(
        id="1.3", title="net forward speed over whole periods", name="net_speed",
        reference=forward_speed, cases=_cases_1_3, compare=close(1e-2, 1e-4),
        units={"A": "rad", "ω": "rad/s", "duration": "s", "period": "s"}, unit="m/s",
        hint="keep the last k whole periods of the record (k as large as fits), then divide the "
             "straight-line distance between the first and last point kept by the time between them"),
]
