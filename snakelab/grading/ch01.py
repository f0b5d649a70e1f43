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
from snakelab.grading.core import Case, Exercise, close


def _cases_1_1() -> list[Case]:
    rng = np.random.default_rng(101)
    cases = []
    for _ in range(5):
        alpha = float(rng.uniform(0.3, 1.2))
        wavelength = float(rng.uniform(1.0, 4.0))
        module_length = float(rng.uniform(0.1, 0.5))
        n = int(rng.integers(4, 13))
        cases.append(Case(f"α={alpha:.3f} rad, L={wavelength:.2f} m, 2l={module_length:.3f} m, N={n}",
                          (alpha, wavelength, module_length, n)))
    return cases


def _cases_1_2() -> list[Case]:
    """Seeded gaits; cases 1–2 have no start-up damping, cases 1 and 3 no bias."""
    rng = np.random.default_rng(102)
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
        label = (f"A={math.degrees(amp):.1f}°, ω={omega:.2f} rad/s, β={beta:.2f} rad, "
                 f"C={math.degrees(bias):.1f}°, λ={lam:.2f}/s, N={n}")
        cases.append(Case(label, (p, t.copy())))
    return cases


def _record_case(amplitude_deg: float, omega: float, duration: float):
    from snakelab.tasks import run_gait

    p = SlitheringParams(amplitude=math.radians(amplitude_deg), temporal_frequency=omega)
    rec = run_gait(p, duration)
    return rec.t, rec.com_xy, p.period


def _cases_1_3() -> list[Case]:
    rng = np.random.default_rng(103)
    cases = []
    for _ in range(4):
        amp = float(rng.uniform(20.0, 50.0))
        omega = float(rng.uniform(1.0 * math.pi, 2.0 * math.pi))
        duration = float(rng.uniform(2.2, 3.5))
        t, xy, period = _record_case(amp, omega, duration)
        cases.append(Case(f"simulated run, A={amp:.1f}°, ω={omega:.2f} rad/s, {duration:.2f} s",
                          (t, xy, period)))
    return cases


EXERCISES = [
    Exercise(
        id="1.1", title="joint angles on the serpentine curve (3.5)", name="curve_joint_angles",
        reference=serpentine_joint_angles, cases=_cases_1_1, compare=close(1e-6, 1e-9),
        hint="φ_i = −2α·sin(b·l)·sin((i−1)·β) with b = 2π/L, l = half a module, β = 2·b·l; "
             "i runs from 1, so joint 1 is 0"),
    Exercise(
        id="1.2", title="travelling wave with bias and start-up (3.8)", name="travelling_wave",
        reference=joint_angles, cases=_cases_1_2, compare=close(1e-6, 1e-9),
        hint="A·(1 − e^{−λt})·sin(ωt − (i−1)β) + C, with the factor 1 when λ = 0; return shape "
             "(len(t), N)"),
    Exercise(
        id="1.3", title="net forward speed over whole periods", name="net_speed",
        reference=forward_speed, cases=_cases_1_3, compare=close(1e-2, 1e-4),
        hint="keep the last k whole periods of the record (k as large as fits), then divide the "
             "straight-line distance between the first and last point kept by the time between them"),
]
