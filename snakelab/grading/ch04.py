"""Exercises of chapter 4, the gradient-system CPG (thesis §4.1, eqs. 4.4–4.16).

The erratum of the printed coupling matrices (4.12)–(4.13): ``docs/conventions.md``, "CPG coupling
matrices".

4.1 the incidence matrix T of a chain (4.4);
4.2 the phase velocity Φ̇ = ω·1 + AΦ + BΘ̃ with the corrected A = −μTᵀT, B = μTᵀ (4.11);
4.3 one classic RK4 step of the phase dynamics;
4.4 the step response of the critically damped amplitude filter (4.14).

Cases are drawn from fixed seeds; expected answers come from the reference implementation
(:mod:`snakelab.cpg`) at grading time. Units: rad, rad/s, s; μ and a in 1/s.
"""

from __future__ import annotations

import math

import numpy as np

from snakelab.cpg import (CPGCommand, GradientCPG, GradientCPGParams, coupling_matrices,
                          incidence_matrix, rk4_step)
from snakelab.grading.core import Case, Exercise, case_rng, close


def phase_velocity(phases, omega, phase_lag, mu) -> np.ndarray:
    """Reference of 4.2: Φ̇ = ω·1 + AΦ + BΘ̃ (rad/s, (n,)) with the corrected matrices."""
    phi = np.asarray(phases, dtype=float)
    A, B = coupling_matrices(phi.size, mu)
    return omega + A @ phi + B @ np.asarray(phase_lag, dtype=float)


def rk4_phase_step(phases, omega, phase_lag, mu, dt) -> np.ndarray:
    """Reference of 4.3: the phases after one RK4 step of ``dt`` s (rad, (n,))."""
    return rk4_step(lambda p: phase_velocity(p, omega, phase_lag, mu),
                    np.asarray(phases, dtype=float), dt)


def amplitude_response(R, a, t) -> np.ndarray:
    """Reference of 4.4: r(t) of the amplitude filter from r = ṙ = 0, simulated by the CPG (RK4)."""
    cpg = GradientCPG(2, CPGCommand(amplitude=R), GradientCPGParams(a=a), start="rest")
    return cpg.run(np.asarray(t, dtype=float)).amplitude[:, 0]


#: Units of the case parameters of chapter 4.
UNITS = {"n": "", "ω": "rad/s", "μ": "1/s", "dt": "s", "R": "rad", "a": "1/s", "t": "s"}


def _phase_case(rng, with_dt: bool = False) -> Case:
    n = int(rng.integers(3, 10))
    phases = rng.uniform(-math.pi, math.pi, n)
    omega = float(rng.uniform(0.5 * math.pi, 2.0 * math.pi))
    lag = rng.uniform(-1.0, 1.0, n - 1)
    mu = float(rng.uniform(0.5, 8.0))
    params = {"n": n, "ω": omega, "μ": mu}
    if not with_dt:
        return Case("", (phases, omega, lag, mu), params=params)
    dt = float(rng.uniform(0.005, 0.05))
    return Case("", (phases, omega, lag, mu, dt), params={**params, "dt": dt})


def _cases_4_1() -> list[Case]:
    return [Case("", (n,), params={"n": n}) for n in (2, 3, 5, 8)]


def _cases_4_2() -> list[Case]:
    rng = case_rng(402)
    return [_phase_case(rng) for _ in range(5)]


def _cases_4_3() -> list[Case]:
    rng = case_rng(403)
    return [_phase_case(rng, with_dt=True) for _ in range(5)]


def _cases_4_4() -> list[Case]:
    rng = case_rng(404)
    cases = []
    for _ in range(4):
        R = float(rng.uniform(math.radians(10), math.radians(60)))
        a = float(rng.uniform(2.0, 20.0))
        t = np.round(np.linspace(0.0, 6.0 / a, 13), 6)
        cases.append(Case("", (R, a, t), params={"R": R, "a": a, "t": t}))
    return cases


EXERCISES = [
    Exercise(
        id="4.1", title="incidence matrix T of the chain (eq. 4.4)", name="incidence",
        reference=incidence_matrix, cases=_cases_4_1, compare=close(1e-12, 1e-12), units=UNITS,
        hint="shape (n−1, n); row i has +1 in column i and −1 in column i+1, zeros elsewhere"),
    Exercise(
        id="4.2", title="phase velocity, corrected A and B (eq. 4.11)", name="phase_velocity",
        reference=phase_velocity, cases=_cases_4_2, compare=close(1e-9, 1e-9), units=UNITS,
        unit="rad/s",
        hint="A = −μ·TᵀT and B = μ·Tᵀ (the thesis prints B without μ); "
             "return ω + A @ phases + B @ phase_lag"),
    Exercise(
        id="4.3", title="one RK4 step of the phase dynamics", name="rk4_phase_step",
        reference=rk4_phase_step, cases=_cases_4_3, compare=close(1e-9, 1e-9), units=UNITS,
        unit="rad",
        hint="k1 = f(Φ), k2 = f(Φ + dt/2·k1), k3 = f(Φ + dt/2·k2), k4 = f(Φ + dt·k3); "
             "Φ + dt/6·(k1 + 2k2 + 2k3 + k4), with f your phase_velocity (4.3 is only as right "
             "as your 4.2: if 4.2 fails, fix it first)"),
    Exercise(
        id="4.4", title="critically damped amplitude filter (eq. 4.14)", name="amplitude_response",
        reference=amplitude_response, cases=_cases_4_4, compare=close(1e-6, 1e-7), units=UNITS,
        unit="rad",
        hint="from r = ṙ = 0: r(t) = R·(1 − (1 + a·t/2)·e^{−a·t/2}); return one value per time"),
]
