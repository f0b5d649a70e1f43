"""Joint torque at a gait transition: the peak-torque ratio (thesis §4.4 and §7.3).

The thesis judges a gait switch by the torque it costs: Figs. 4.9–4.12 plot the joint torques
of the planar snake around the switch, Figs. 7.2–7.3 the total current (∝ summed torque) of
the 3-D robot. One number captures both: the peak of a torque load in a *response* window
just after the switch divided by its peak in a *reference* window of steady gait. A smooth
transition keeps the ratio near what the new gait needs in steady state; a switch whose
set-points jump shows a spike.

The load per record row is the joint torques reduced over the joints, and the reduction is
part of what is measured, so it is an explicit argument:

- ``joints="max"``: the largest |τ_n| of any joint, the load of the worst servo (the planar
  experiments, Figs. 4.9–4.12, R7a);
- ``joints="sum"``: Σ_n |τ_n|, the total load the power supply sees (the current measured in
  §7.3, Figs. 7.2–7.3, R7b). A 1-D input is one load per row already (e.g. the 3-D record's
  ``summed_torque_peak``, the sum taken at every physics sub-step and peaked over them).

Times are those of the record rows: each row describes the step that *ends* at its time, so
the first row under the new command is the first row after ``t_switch``. A row exactly on a
window edge belongs to the window that ends there. Whether a row that lies on an edge in
exact arithmetic compares equal in floating point depends on how the simulator keeps its
clock, so the edge tolerance is an argument too:

- ``tolerance=0`` (default): plain comparisons. The planar snake's clock adds dt = 5 ms
  per step, so a row near an edge may land a few 1e-13 s either side of it; R7a and
  exercise 5.3 are measured this way.
- ``tolerance=1e-9``: rows within 1e-9 s of an edge count as on it. The 3-D robot's clock is
  steps × 50 ms and its switch times are put on the same grid, so rows and edges agree up
  to rounding; R7b is measured this way.

Units: s, N·m (the ratio is dimensionless).
"""

from __future__ import annotations

import numpy as np

from snakelab import _validate as check

#: Slack of the check that a record covers the windows, s.
_COVER_SLACK = 1e-9

JOINT_REDUCTIONS = ("max", "sum")


def torque_load(torques, joints: str = "max") -> np.ndarray:
    """One torque load per record row: |τ| reduced over the joints, N·m, (T,).

    Args:
        torques: joint torques, N·m, (T, N); or (T,), one load per row already.
        joints: ``"max"`` (the worst servo) or ``"sum"`` (the total over the joints).

    Raises:
        ValueError: unknown ``joints``, an array that is not 1-D or 2-D, or NaN/inf torques.
    """
    if joints not in JOINT_REDUCTIONS:
        raise ValueError(f"joints must be one of {JOINT_REDUCTIONS}, got {joints!r}")
    tau = np.abs(check.array("torques", torques))
    if tau.ndim == 1:
        return tau
    if tau.ndim != 2:
        raise ValueError(f"torques must have shape (T, N) or (T,), got {tau.shape}")
    return tau.max(axis=1) if joints == "max" else tau.sum(axis=1)


def transition_torque_ratio(t, torques, t_switch: float, *, joints: str = "max",
                            reference: tuple[float, float] = (-2.0, 0.0),
                            response: tuple[float, float] = (0.0, 1.0),
                            tolerance: float = 0.0) -> float:
    """Peak torque load in the response window ÷ peak in the reference window.

    Both windows are given relative to the switch, as half-open intervals
    (t_switch + lo, t_switch + hi]. The reference is the steady state the transition is judged
    against: usually the old gait before the switch (``(-2, 0)``: one period of the planar
    R7a gait at ω = π; one base period for R7b), or, for a start-up from rest, the steady new
    gait some seconds later (R7a uses ``(4, 6)``).

    Args:
        t: row times, s, (T,), increasing.
        torques: joint torques, N·m, (T, N), or one load per row, (T,) (see :func:`torque_load`).
        t_switch: s.
        joints: ``"max"`` or ``"sum"``, how the joints are combined (module docstring).
        reference: (lo, hi) of the steady window relative to ``t_switch``, s.
        response: (lo, hi) of the window after the switch relative to ``t_switch``, s.
        tolerance: s, ≥ 0; rows within it of a window edge count as on the edge (module
            docstring).

    Returns:
        The ratio of the two peaks.

    Raises:
        ValueError: wrong shapes, an empty window, a record that does not cover both
            windows (from one sample spacing before their start to their end), or a
            reference window whose peak is 0 (no ratio).
    """
    tt = check.array("t", t, shape=(None,))
    load = torque_load(torques, joints)
    if load.shape != tt.shape:
        raise ValueError(f"torques must have one row per time ({tt.size}), got {load.shape[0]}")
    t_switch = check.real("t_switch", t_switch, unit="s")
    tol = check.real("tolerance", tolerance, 0.0, unit="s")
    windows = {}
    for name, win in (("reference", reference), ("response", response)):
        lo, hi = (check.real(f"{name}[{k}]", v, unit="s") for k, v in enumerate(win))
        if not hi > lo:
            raise ValueError(f"{name} must be an interval (lo, hi) with hi > lo, got {win!r}")
        windows[name] = (t_switch + lo, t_switch + hi)
    start = min(w[0] for w in windows.values())
    end = max(w[1] for w in windows.values())
    spacing = float(np.median(np.diff(tt))) if tt.size > 1 else 0.0
    if tt.size < 2 or tt[0] - spacing > start + _COVER_SLACK or tt[-1] < end - _COVER_SLACK:
        span = f"{tt[0]:.3g}–{tt[-1]:.3g} s" if tt.size else "empty"
        raise ValueError(f"the record ({span}) must cover {start:.3g}–{end:.3g} s")
    peaks = {}
    for name, (lo, hi) in windows.items():
        m = (tt > lo + tol) & (tt <= hi + tol)
        if not m.any():
            raise ValueError(f"no record row falls in the {name} window ({lo:.3g}, {hi:.3g}] s")
        peaks[name] = load[m].max()
    if not peaks["reference"] > 0:
        lo, hi = windows["reference"]
        raise ValueError(f"the reference window ({lo:.3g}, {hi:.3g}] s has a peak torque load of "
                         f"{peaks['reference']:g} N·m: a ratio needs a reference peak > 0")
    return float(peaks["response"] / peaks["reference"])
