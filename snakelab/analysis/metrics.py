"""Trajectory metrics used by the experiments and the exercises (thesis Fig. 3.3–3.8).

Circle fits and the turning circle of a steered snake (Figs. 3.3–3.4), head-yaw amplitude
(Figs. 3.5, 3.8), speed, path length, distance from a track. Units: m, s, rad.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from snakelab import _validate as check


@dataclass(frozen=True)
class CircleFit:
    """Result of :func:`fit_circle`.

    Attributes:
        center: (x, y) of the centre, m.
        radius: m.
        residuals: distance of each point from the circle (|p − c| − r), m, shape (T,).
        rms: root-mean-square of the residuals, m.
    """

    center: np.ndarray
    radius: float
    residuals: np.ndarray
    rms: float


def fit_circle(points) -> CircleFit:
    """Least-squares circle through 2-D points (algebraic Kåsa fit refined by Gauss–Newton).

    Args:
        points: shape (T, 2), T ≥ 3, not all on one line.

    Returns:
        :class:`CircleFit`.

    Raises:
        ValueError: wrong shape, fewer than 3 points, non-finite values or collinear points.
    """
    xy = check.array("points", points, shape=(None, 2))
    if len(xy) < 3:
        raise ValueError(f"points must hold at least 3 points, got {len(xy)}")
    mean = xy.mean(axis=0)
    p = xy - mean
    scale = np.sqrt((p**2).sum(axis=1).mean())
    if scale == 0:
        raise ValueError("points must not all coincide")
    q = p / scale
    sv = np.linalg.svd(q, compute_uv=False)
    if sv[-1] < 1e-9 * sv[0]:
        raise ValueError("points are collinear: no finite circle fits them")
    a = np.column_stack([q, np.ones(len(q))])
    b = (q**2).sum(axis=1)
    sol, *_ = np.linalg.lstsq(a, b, rcond=None)
    c = sol[:2] / 2.0
    r2 = sol[2] + c @ c
    if not np.isfinite(r2) or r2 <= 0 or np.linalg.norm(c) > 1e6:
        raise ValueError("points are (nearly) collinear: no finite circle fits them")
    r = np.sqrt(r2)
    for _ in range(20):                       # geometric refinement of the algebraic fit
        d = q - c
        dist = np.linalg.norm(d, axis=1)
        if np.any(dist == 0):
            break
        res = dist - r
        jac = np.column_stack([-d / dist[:, None], -np.ones(len(q))])
        step, *_ = np.linalg.lstsq(jac, -res, rcond=None)
        c, r = c + step[:2], r + step[2]
        if np.abs(step).max() < 1e-12:
            break
    center = c * scale + mean
    radius = float(abs(r) * scale)
    residuals = np.linalg.norm(xy - center, axis=1) - radius
    return CircleFit(center=center, radius=radius, residuals=residuals,
                     rms=float(np.sqrt(np.mean(residuals**2))))


def whole_periods(t, period: float, start: float) -> np.ndarray:
    """Boolean mask of the samples in the largest whole number of periods after ``start``.

    The window ends at the last sample and reaches back k·period (k as large as fits after
    ``start``). Raises ValueError if not one full period fits.
    """
    tt = check.times("t", t)
    period = check.real("period", period, 0.0, lo_open=True, unit="s")
    check.real("start", start, unit="s")                          # checked; used as given
    end = tt[-1]
    k = np.floor((end - start) / period + 1e-9)
    if k < 1:
        raise ValueError(f"the record must hold at least one period ({period:.3g} s) after "
                         f"start={start!r} s, it ends at {end:.3g} s")
    return tt >= end - k * period - 1e-9


def yaw_amplitude(t, yaw, period: float | None = None) -> float:
    """Oscillation amplitude of a yaw angle about its mean heading, rad.

    The mean heading is removed by a least-squares line in time (so a steady turn counts as
    heading, not as oscillation); the amplitude is √2 × the RMS of what is left, which is the
    amplitude of a sinusoid and insensitive to single outliers. With ``period`` the signal is
    cut to whole periods first.
    """
    tt = check.array("t", t, shape=(None,))
    y = check.array("yaw", yaw, shape=(len(tt),))
    if len(tt) < 3:
        raise ValueError(f"t must hold at least 3 samples, got {len(tt)}")
    if period is not None:
        m = whole_periods(tt, period, tt[0])
        tt, y = tt[m], y[m]
    y = np.unwrap(y)
    design = np.column_stack([np.ones_like(tt), tt - tt.mean()])
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    rest = y - design @ coef
    return float(np.sqrt(2.0) * np.sqrt(np.mean(rest**2)))


def path_length(points) -> float:
    """Length of the polyline through the points (T, 2), m."""
    xy = check.array("points", points, shape=(None, 2))
    if len(xy) < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(xy, axis=0), axis=1).sum())


def forward_speed(t, points, period: float | None = None) -> float:
    """Net speed: straight-line distance from first to last point over the elapsed time, m/s.

    With ``period`` the window is cut to whole gait periods, so the lateral wiggle cancels.
    """
    tt = check.times("t", t, min_len=2)
    xy = check.array("points", points, shape=(len(tt), 2))
    if period is not None:
        m = whole_periods(tt, period, tt[0])
        tt, xy = tt[m], xy[m]
    if len(tt) < 2 or tt[-1] == tt[0]:
        raise ValueError("t must span a positive duration")
    return float(np.linalg.norm(xy[-1] - xy[0]) / (tt[-1] - tt[0]))


def track_deviation(path, points) -> np.ndarray:
    """Distance from each of ``points`` (M, 2) to the polyline ``path`` (K ≥ 2, 2), m, shape (M,).

    The distance to a polyline is the smallest distance to any of its segments, each segment
    being the set a + s (b − a) for 0 ≤ s ≤ 1. Use it to ask how far a follower strays from a
    leader's track, e.g. the tail of the snake from the path the head drew.
    """
    track = check.array("path", path, shape=(None, 2))
    pts = check.array("points", points, shape=(None, 2))
    if len(track) < 2:
        raise ValueError(f"path must hold at least 2 points, got {len(track)}")
    a, d = track[:-1], np.diff(track, axis=0)
    length2 = np.einsum("kj,kj->k", d, d)
    out = np.empty(len(pts))
    for start in range(0, len(pts), 256):          # bounded memory: 256 points at a time
        rel = pts[start:start + 256, None, :] - a[None]
        s = np.einsum("mkj,kj->mk", rel, d) / np.where(length2 > 0, length2, 1.0)
        s = np.clip(np.where(length2 > 0, s, 0.0), 0.0, 1.0)
        gap = rel - s[..., None] * d
        out[start:start + 256] = np.sqrt(np.einsum("mkj,mkj->mk", gap, gap).min(axis=1))
    return out


@dataclass(frozen=True)
class TurningCircle:
    """Result of :func:`turning_circle`.

    Attributes:
        radius: signed turning radius, m: positive for a left (counter-clockwise) turn.
        fit: the least-squares circle through the points in the window (unsigned radius).
        window: boolean mask of the samples used, (T,).
    """

    radius: float
    fit: CircleFit
    window: np.ndarray


def turning_circle(t, path, period: float, start: float) -> TurningCircle:
    """The circle a turning snake drives: a least-squares circle through its head's path.

    This is the measurement of thesis Fig. 3.4 (and of R1): the path of the head module,
    cut to the largest whole number of gait periods after ``start`` (:func:`whole_periods`),
    fitted by :func:`fit_circle`; the sign tells the direction of the turn (+ = left).

    Why the head and whole periods: the radius theory (thesis eqs. 3.9–3.16, Fig. 3.2A)
    describes the circle along which the modules travel, each following the one in front of it
    without lateral slip; the head draws that circle, wiggling about it. The centre of mass
    does not: it lies inside the arc the body covers, at about r·sin(x)/x from the centre with
    x = l_e/2r for a body of effective length l_e, so a fit to it measures a smaller circle than
    the theory predicts, the more so the tighter the turn (measured on the planar snake at
    A = 30°, 12 s runs: 0.73 m for a wanted 1 m, where the head gives 1.02 m; 1.87 m against
    2.03 m for 2 m). Whole periods make the wiggle average out; a part period leaves a
    one-sided bulge that pulls the fit.

    Args:
        t: s, (T,).
        path: the head's positions on the ground, m, (T, 2).
        period: gait period 2π/ω, s.
        start: s, the end of the start-up; only later samples are used.

    Returns:
        :class:`TurningCircle`.

    Raises:
        ValueError: not one whole period after ``start``, or a path that fits no circle.
    """
    tt = check.array("t", t, shape=(None,))
    xy = check.array("path", path, shape=(len(tt), 2))
    mask = whole_periods(tt, period, start)
    part = xy[mask]
    fit = fit_circle(part)
    d = np.diff(part, axis=0)
    turn = np.sum(d[:-1, 0] * d[1:, 1] - d[:-1, 1] * d[1:, 0])
    return TurningCircle(radius=float(fit.radius if turn >= 0 else -fit.radius), fit=fit,
                         window=mask)
