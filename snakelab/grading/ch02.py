"""Exercises of chapter 2, steering with a bias (thesis §3.2, eqs. 3.9–3.16).

The two errata of the turning-radius relation: ``docs/conventions.md``, "Turning radius: two
errata".

2.1 the effective body length l_e measured from the mean heading, averaged over a period;
2.2 the bias C = l_e/(N·r) for a wanted signed radius (the corrected (3.15));
2.3 fitting a circle to a trajectory (centre and radius).
"""

from __future__ import annotations

import math

import numpy as np

from snakelab.analysis import fit_circle
from snakelab.gait import bias_for_radius, effective_length
from snakelab.grading.core import Case, Exercise, case_rng, close


def _gait(rng: np.random.Generator) -> tuple[float, float, int, float]:
    amp = float(rng.uniform(math.radians(15), math.radians(45)))
    beta = float(rng.uniform(0.4, 1.2))
    n = int(rng.integers(5, 13))
    l0 = float(rng.uniform(0.2, 0.5))
    return amp, beta, n, l0


def _params(amp, beta, n, l0) -> dict:
    return {"A": amp, "β": beta, "N": n, "l0": l0}


#: Units of the case parameters of chapter 2.
UNITS = {"A": "rad", "β": "rad", "N": "", "l0": "m", "r": "m", "arc": "rad", "radius": "m"}


def _cases_2_1() -> list[Case]:
    rng = case_rng(201)
    return [Case("", g, params=_params(*g)) for g in (_gait(rng) for _ in range(5))]


def _cases_2_2() -> list[Case]:
    rng = case_rng(202)
    cases = []
    for radius in (2.0, -3.0, 5.5, -8.0, 12.0):
        g = _gait(rng)
        cases.append(Case("", (radius, *g), params={"r": radius, **_params(*g)}))
    return cases


def _effective_length_mean(amplitude, phase_lag, n_joints, module_length):
    return effective_length(amplitude, phase_lag, n_joints, module_length, reference="mean")


def _bias_for_radius_mean(radius, amplitude, phase_lag, n_joints, module_length):
    return bias_for_radius(radius, amplitude, phase_lag, n_joints, module_length, reference="mean")


def _circle(points):
    fit = fit_circle(points)
    return np.array([fit.center[0], fit.center[1], fit.radius])


def _cases_2_3() -> list[Case]:
    rng = case_rng(203)
    cases = []
    for _ in range(5):
        r = float(rng.uniform(1.0, 12.0))
        c = rng.uniform(-5.0, 5.0, size=2)
        span = float(rng.uniform(math.radians(150), math.radians(360)))
        start = float(rng.uniform(0.0, 2 * math.pi))
        ang = start + np.linspace(0.0, span, 200)
        pts = c + r * np.column_stack([np.cos(ang), np.sin(ang)]) + rng.normal(0.0, 0.005, (200, 2))
        cases.append(Case("200 noisy points on an arc", (pts,), params={"arc": span, "radius": r}))
    return cases


EXERCISES = [
    Exercise(
        id="2.1", title="effective body length l_e (mean heading)", name="effective_body_length",
        reference=_effective_length_mean, cases=_cases_2_1, compare=close(1e-4, 1e-9),
        units=UNITS, unit="m",
        hint="θ_k = A·Σ_{p≤k} sin(βp + ψ); subtract the mean over k, sum l0·cos(θ_k − mean), and "
             "average over many phases ψ of one period"),
    Exercise(
        id="2.2", title="bias for a wanted radius, C = l_e/(N·r)", name="bias_for_wanted_radius",
        reference=_bias_for_radius_mean, cases=_cases_2_2, compare=close(1e-4, 1e-9),
        units=UNITS, unit="rad",
        hint="C = l_e/(N·r) with the mean-heading l_e of 2.1; a negative radius (right turn) "
             "gives a negative bias"),
    Exercise(
        id="2.3", title="fit a circle to a trajectory: (x_c, y_c, r)", name="fit_circle_to_path",
        reference=_circle, cases=_cases_2_3, compare=close(1e-2, 1e-2),
        units=UNITS, unit="m",
        hint="x² + y² = 2·x_c·x + 2·y_c·y + (r² − x_c² − y_c²) is linear in the unknowns: solve it "
             "by least squares (numpy.linalg.lstsq) and return (x_c, y_c, r)"),
]
