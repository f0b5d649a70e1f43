"""Closed-form response of the CPG's amplitude and bias filters (thesis eqs. 4.14–4.15).

Amplitude r and bias c follow their set-points through the critically damped second-order
filter r̈ = a·(a/4·(R − r) − ṙ): both roots of s² + a·s + a²/4 are −a/2, the fastest
second-order response without overshoot. From rest (r = ṙ = 0) under a constant set-point R,

    r(t) = R·(1 − (1 + a·t/2)·e^(−a·t/2)),

which :class:`snakelab.cpg.GradientCPG` reproduces with RK4 (course notebook 04, exercise 4.4).
Units: t in s, a in 1/s, R in whatever unit the set-point has (rad for an amplitude).
"""

from __future__ import annotations

import numpy as np

from snakelab import _validate as check

__all__ = ["filter_step_response"]


def filter_step_response(target: float, a: float, t) -> np.ndarray:
    """r(t) of the critically damped filter (4.14) started at rest, for a constant set-point.

    Args:
        target: the set-point R (rad for an amplitude, or any unit: r has the same).
        a: filter gain, 1/s, > 0.
        t: times since the start, s (array-like, ≥ 0).

    Returns:
        r(t), same shape as ``t``.

    Raises:
        ValueError: if ``a`` is not positive or a time is negative.
    """
    a = check.real("a", a, 0.0, lo_open=True, unit="1/s")
    target = check.real("target", target)
    t = check.array("t", t)
    t = np.asarray(t, dtype=float)
    if np.any(t < 0):
        raise ValueError(f"t must be ≥ 0 s, got a minimum of {t.min()!r}")
    return float(target) * (1.0 - (1.0 + 0.5 * a * t) * np.exp(-0.5 * a * t))
