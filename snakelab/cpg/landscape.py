"""The potential landscape of a 3-oscillator gradient chain and the paths that descend it.

Thesis §4.1, eqs. 4.4–4.13: the phase differences Θ = (θ_1, θ_2), θ_i = φ_i − φ_{i+1}, of a
chain of three oscillators flow down the potential

    V(Θ) = (μ/2)·‖Θ − Θ̃‖²,

whose single minimum is the commanded Θ̃. :func:`potential_grid` evaluates V on a grid for a
contour plot; :func:`phase_difference_paths` integrates Φ̇ = ω·1 + AΦ + BΘ̃ from several
initial phase differences, with the corrected matrices of :func:`~snakelab.cpg.coupling_matrices`
or with the thesis's printed (4.12)–(4.13) (:func:`~snakelab.cpg.printed_matrices`, which
settle at Θ̃/μ instead of Θ̃: ``docs/conventions.md``, "CPG coupling matrices").

Units: rad, s; μ in 1/s, V in rad²/s.
"""

from __future__ import annotations

import math

import numpy as np

from snakelab import _validate as check
from snakelab.cpg.gradient import coupling_matrices, printed_matrices
from snakelab.cpg.integrators import _rk4

#: Integration step of :func:`phase_difference_paths`, s (the CPG's 5 ms of thesis ch. 4).
DT = 0.005


def potential_grid(mu: float, target, span: float = math.pi, points: int = 81):
    """V(θ_1, θ_2) = (μ/2)·Σ (θ_k − Θ̃_k)² on a square grid around the target (3 oscillators).

    Args:
        mu: μ, 1/s, > 0.
        target: Θ̃, rad, (2,).
        span: half-width of the grid, rad.
        points: grid points per axis, ≥ 2.

    Returns:
        (θ_1 grid, θ_2 grid, V), each (points, points); V in rad²/s.

    Raises:
        ValueError: μ ≤ 0, a target of the wrong shape or fewer than 2 points.
    """
    mu = check.real("mu", mu, 0.0, lo_open=True, unit="1/s")
    tgt = check.array("target", target, shape=(2,))
    points = check.integer("points", points, lo=2)
    a = np.linspace(-span, span, points)
    t1, t2 = np.meshgrid(tgt[0] + a, tgt[1] + a)
    return t1, t2, 0.5 * mu * ((t1 - tgt[0]) ** 2 + (t2 - tgt[1]) ** 2)


def phase_difference_paths(mu: float, target, starts, duration: float, printed: bool = False,
                           omega: float = 2.0 * math.pi) -> tuple[np.ndarray, np.ndarray]:
    """Θ(t) of a 3-oscillator chain Φ̇ = ω·1 + AΦ + BΘ̃ from several initial phase differences.

    Args:
        mu: μ, 1/s, > 0.
        target: Θ̃, rad, (2,).
        starts: initial phase differences Θ(0), rad, (k, 2).
        duration: s, > 0.
        printed: use the thesis's printed A, B (4.12)–(4.13) instead of the corrected ones.
        omega: common frequency, rad/s (it drops out of Θ).

    Returns:
        (t (T,), Θ (k, T, 2)), RK4 at :data:`DT` = 5 ms.

    Raises:
        ValueError: wrong shapes or a duration ≤ 0.
    """
    tgt = check.array("target", target, shape=(2,))
    s = np.atleast_2d(np.asarray(starts, dtype=float))
    if s.ndim != 2 or s.shape[1] != 2:
        raise ValueError(f"starts must have shape (k, 2), got {np.shape(starts)}")
    duration = check.real("duration", duration, 0.0, lo_open=True, unit="s")
    A, B = (printed_matrices if printed else coupling_matrices)(3, mu)
    drive = omega + B @ tgt
    phi = np.column_stack([np.zeros(len(s)), -s[:, 0], -s[:, 0] - s[:, 1]])   # (k, 3)
    steps = int(round(duration / DT))
    out = np.empty((len(s), steps + 1, 2))
    for k in range(steps + 1):
        out[:, k] = phi[:, :-1] - phi[:, 1:]
        phi = _rk4(lambda p: drive + p @ A.T, phi, DT)
    return np.arange(steps + 1) * DT, out
