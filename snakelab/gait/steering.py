"""Bias steering and the turning-radius theory (thesis §3.2, eqs. 3.9–3.16; errata: docs/conventions.md#turning-radius).

A bias C added to every joint bends the mean body line: over one effective body length l_e the
heading turns by α = N·C (3.11), so the snake drives a circle of radius

    r = l_e / (N·C)        (3.15, corrected)

With snakelab's sign convention (:mod:`snakelab.gait.serpentine`) a positive C turns left and
gives a positive r.

The effective length is the length of the body measured along its mean heading,
l_e = Σ_{k=1..N} l_0·cos(θ_k − θ_snake) with θ_k = A·Σ_{p=1..k} sin(βp + ψ) (3.12–3.14).
Two errata are kept here, clearly named, so that the course can compare them:

- the thesis sets θ_snake = 0 (module angles from the head) and ψ = 0; this underestimates
  l_e by ≈ 30 % at A = 30° (``reference="head"``). snakelab's default measures the module angles
  from their mean and averages over one period of the wave (``reference="mean"``);
- the printed (3.16) drops the factor N: :func:`turning_radius_printed` returns that formula.
"""

from __future__ import annotations

from numbers import Real
from typing import Literal

import numpy as np

from snakelab import _validate as check

Reference = Literal["mean", "head"]


def module_angles(amplitude: float, phase_lag: float, n_joints: int, phase: float = 0.0) -> np.ndarray:
    """θ_k = A·Σ_{p=1..k} sin(βp + ψ), k = 1 … N (3.14), rad; shape (N,)."""
    a = check.real("amplitude", amplitude, 0.0, np.pi / 2, unit="rad")
    b = check.real("phase_lag", phase_lag, 0.0, 2 * np.pi, unit="rad")
    n = check.integer("n_joints", n_joints, lo=2)
    psi = check.real("phase", phase, unit="rad")
    return a * np.cumsum(np.sin(b * np.arange(1, n + 1) + psi))


def effective_length(amplitude: float, phase_lag: float, n_joints: int, module_length: float,
                     reference: Reference = "mean", n_phases: int = 72) -> float:
    """Effective body length l_e along the mean heading (3.12–3.13), m.

    Args:
        amplitude: A, rad.
        phase_lag: β, rad.
        n_joints: N.
        module_length: l_0, m.
        reference: ``"mean"`` (default; module angles from their mean, averaged over
            ``n_phases`` phases of one period) or ``"head"`` (the thesis's θ_snake = 0, t = 0).
        n_phases: number of phases for the period average.
    """
    l0 = check.real("module_length", module_length, 0.0, lo_open=True, unit="m")
    n_ph = check.integer("n_phases", n_phases, lo=1)
    if reference == "head":
        return float(l0 * np.cos(module_angles(amplitude, phase_lag, n_joints)).sum())
    if reference != "mean":
        raise ValueError(f"reference must be 'mean' or 'head', got {reference!r}")
    psi = np.linspace(0.0, 2.0 * np.pi, n_ph, endpoint=False)
    theta = np.stack([module_angles(amplitude, phase_lag, n_joints, p) for p in psi])
    theta -= theta.mean(axis=1, keepdims=True)
    return float(l0 * np.cos(theta).sum(axis=1).mean())


def turning_radius(bias: float, amplitude: float, phase_lag: float, n_joints: int,
                   module_length: float, reference: Reference = "mean") -> float:
    """Signed turning radius r = l_e/(N·C), m (positive = left); inf for C = 0."""
    c = check.real("bias", bias, -np.pi / 2, np.pi / 2, unit="rad")
    le = effective_length(amplitude, phase_lag, n_joints, module_length, reference)
    return np.inf if c == 0.0 else le / (n_joints * c)


def bias_for_radius(radius: float, amplitude: float, phase_lag: float, n_joints: int,
                    module_length: float, reference: Reference = "mean") -> float:
    """Bias C = l_e/(N·r) that steers on a circle of signed radius r (positive = left), rad.

    ``radius = inf`` gives 0 (straight). Raises ValueError if the gait could not take C: with a
    wave of ``amplitude`` A on top, |C| ≤ π/2 − A keeps every joint within ±π/2 (what
    :class:`~snakelab.gait.SlitheringParams` checks for a full body profile).
    """
    if isinstance(radius, bool) or not isinstance(radius, Real | np.floating | np.integer):
        raise TypeError(f"radius must be a non-zero number of metres (inf for straight), "
                        f"got {radius!r} ({type(radius).__name__})")
    r = float(radius)
    if np.isnan(r) or r == 0.0:
        raise ValueError(f"radius must be a non-zero number of metres (inf for straight), got {radius!r}")
    if np.isinf(r):
        return 0.0
    le = effective_length(amplitude, phase_lag, n_joints, module_length, reference)
    c = le / (n_joints * r)
    room = np.pi / 2 - abs(float(amplitude))          # the bias the joint limit leaves
    if abs(c) > room:
        if room <= 0:
            raise ValueError(f"amplitude {amplitude!r} rad leaves no room for a bias within the "
                             f"joint limit π/2: this gait cannot turn")
        rmin = le / (n_joints * room)
        raise ValueError(f"radius must satisfy |radius| ≥ {rmin:.3g} m for this gait (|C| ≤ "
                         f"π/2 − amplitude = {room:.3g} rad keeps the joints within their "
                         f"limit), got {radius!r}")
    return float(c)


def turning_radius_printed(bias: float, amplitude: float, phase_lag: float, n_joints: int,
                           module_length: float) -> float:
    """The thesis's printed (3.16), r = l_0·Σ cos(A·Σ sin(βp))/C: an erratum (factor N missing).

    Kept so the course can show that it is off by N against the simulation; do not use it to
    steer.
    """
    c = check.real("bias", bias, -np.pi / 2, np.pi / 2, unit="rad")
    le = effective_length(amplitude, phase_lag, n_joints, module_length, reference="head")
    return np.inf if c == 0.0 else le / c
