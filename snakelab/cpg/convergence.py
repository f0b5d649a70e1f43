"""One convergence run of the gradient CPG (thesis Fig. 4.3, eq. 4.17).

A short chain started from given phases with the phase differences commanded to Θ̃: when do
its outputs lock (Θ̃ = 0: the tolerance of eq. 4.17, the mean |x_i − x_{i+1}|, stays below 1 % of
the amplitude), and how far from Θ̃ does it end. The report (R4) and the notebook's scan
(chapter 4) both measure with this one function.

Units: rad, rad/s, s.
"""

from __future__ import annotations

import math

import numpy as np

from snakelab import _validate as check
from snakelab.cpg.base import CPGCommand
from snakelab.cpg.gradient import (GradientCPG, GradientCPGParams, convergence_time,
                                   convergence_tolerance)

__all__ = ["CONVERGENCE_FRACTION", "convergence_run"]

#: Locked (eq. 4.17): the mean |x_i − x_{i+1}| stays below this fraction of the amplitude.
CONVERGENCE_FRACTION = 0.01


def convergence_run(mu: float, phases, theta, duration: float,
                    amplitude: float = math.radians(20), frequency: float = 2.0 * math.pi,
                    dt: float = 0.005):
    """Run a gradient CPG of ``len(phases)`` oscillators from ``phases`` (rad) towards the
    phase differences ``theta`` (rad) with coupling ``mu`` (1/s) for ``duration`` s (RK4, ``dt``).

    Returns:
        (the :class:`~snakelab.cpg.base.CPGTrace`, the convergence time in s — NaN unless
        Θ̃ = 0, where eq. 4.17 applies —, the final max |Θ − Θ̃| in rad).
    """
    mu = check.real("mu", mu, 0.0, lo_open=True, unit="1/s")
    duration = check.real("duration", duration, 0.0, unit="s")
    dt = check.real("dt", dt, 0.0, 0.005, lo_open=True, unit="s")
    th = check.array("theta", theta)
    if th.ndim > 1:
        raise ValueError(f"theta must be a number or one phase difference per edge, got shape "
                         f"{th.shape}")
    cmd = CPGCommand(frequency=frequency, phase_lag=tuple(theta) if th.ndim else float(th),
                     amplitude=amplitude)
    cpg = GradientCPG(len(phases), cmd, GradientCPGParams(mu=mu), start="steady", phases=phases)
    tr = cpg.run(np.arange(0.0, duration + dt / 2, dt))
    if np.allclose(theta, 0.0):
        t_conv = convergence_time(tr.t, convergence_tolerance(tr.output),
                                  CONVERGENCE_FRACTION * amplitude)
    else:
        t_conv = math.nan
    err = float(np.max(np.abs(tr.phase_differences[-1] - np.asarray(theta))))
    return tr, t_conv, err
