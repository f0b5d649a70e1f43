"""How the 3-D snake moves relative to its own body (thesis ch. 7, §7.2).

A gait of the extended gait equation (7.1) is told apart by what it does with the body's own
frame: slithering goes along the body axis, sidewinding and rolling go across it, and rolling
also turns the head about its own long axis. These measurements take plain arrays from any
record (``Snake3DRecord`` of :mod:`snakelab.sim3d` gives them as ``t``, ``com[:, :2]``,
``body_axis`` and ``head_quat``).

- :func:`sideways_speed` net speed across the mean body axis over a whole run;
- :func:`locomotion_speeds` speeds along and across the body axis, averaged over sliding
  windows of one gait period, with the ground speed and the turn of the body axis;
- :func:`head_roll_turns` net turns of the head about its own long axis;
- :func:`path_turning` speed, heading rate and curvature of the gait-averaged path (the
  steering table of docs/conventions.md#steered-sidewinding);
- :func:`head_sway` the head's swing in yaw, pitch and roll about its trend
  (docs/conventions.md#head-still-3d).

Units: SI (m, s, m/s), angles in rad; quaternions (w, x, y, z).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from snakelab import _validate as check


def _axes(name: str, value, n: int) -> np.ndarray:
    """``value`` as (n, 2) body directions, each of length > 0 (they are normalised here)."""
    ax = check.array(name, value, shape=(n, 2))
    if n and not (np.hypot(ax[:, 0], ax[:, 1]) > 1e-12).all():
        k = int(np.argmin(np.hypot(ax[:, 0], ax[:, 1])))
        raise ValueError(f"{name} must hold nonzero directions, got {ax[k].tolist()} in row {k}")
    return ax


def _quaternions(name: str, value, n: int | None) -> np.ndarray:
    """``value`` as (n, 4) unit quaternions (w, x, y, z): a norm off 1 by more than 10⁻³ (a
    zero quaternion, a vector of angles) is no rotation."""
    q = check.array(name, value, shape=(n, 4))
    norm = np.sqrt(np.einsum("ti,ti->t", q, q))
    if q.size and not (np.abs(norm - 1.0) <= 1e-3).all():
        k = int(np.argmax(np.abs(norm - 1.0)))
        raise ValueError(f"{name} must hold unit quaternions (w, x, y, z), got norm "
                         f"{norm[k]:.6g} in row {k}")
    return q


def sideways_speed(t, com_xy, body_axis) -> float:
    """Mean speed of the centre of mass across the mean body axis, m/s (positive: to the left).

    The net displacement from the first to the last sample divided by the elapsed time is
    projected on the left normal (−a_y, a_x) of the normalised mean body axis a. Over whole
    gait periods this removes the sway within a cycle.

    Args:
        t: s, (T,).
        com_xy: centre of mass on the ground, m, (T, 2).
        body_axis: unit body direction tail → head, (T, 2).

    Returns:
        The sideways speed, m/s.

    Raises:
        ValueError: wrong shapes, or fewer than two increasing times.
    """
    t = check.times("t", t, min_len=2)
    xy = check.array("com_xy", com_xy, shape=(t.size, 2))
    ax = _axes("body_axis", body_axis, t.size)
    a = ax.mean(axis=0)
    if not np.linalg.norm(a) > 1e-12:
        raise ValueError(f"body_axis must not average to zero over the record, got mean "
                         f"{a.tolist()}")
    a = a / np.linalg.norm(a)
    v = (xy[-1] - xy[0]) / (t[-1] - t[0])
    return float(-v[0] * a[1] + v[1] * a[0])


class LocomotionSpeeds(NamedTuple):
    """Mean velocity of the centre of mass in the robot's own frame, m/s.

    Attributes:
        along: along the body axis, positive towards the head.
        sideways: across the body axis, positive to the robot's left.
        speed: mean ground speed |Δcom| / Δt.
        turn: change of the body-axis heading over the interval, rad.
    """

    along: float
    sideways: float
    speed: float
    turn: float


def locomotion_speeds(t, com_xy, body_axis, t0: float = 0.0,
                      window: float = 8.0 / 3.0) -> LocomotionSpeeds:
    """How the robot moved after ``t0`` relative to its own body axis.

    The centre of mass's displacement over every window of ``window`` seconds (sliding by one
    sample) is projected on the mean body axis of that window and on its left normal; the
    projections, divided by the window, are averaged. A window of one gait period removes the
    within-cycle sway; the default is the period of the presets' default frequency 0.375 Hz.

    Args:
        t: s, (T,), equally spaced.
        com_xy: centre of mass on the ground, m, (T, 2).
        body_axis: unit body direction tail → head, (T, 2).
        t0: s, ignore the samples before (the start-up).
        window: s, averaging window, ideally one gait period.

    Returns:
        :class:`LocomotionSpeeds`.

    Raises:
        ValueError: wrong shapes, or fewer samples after ``t0`` than one window.
    """
    t = check.times("t", t)
    t0 = check.real("t0", t0, unit="s")
    xy_all = check.array("com_xy", com_xy, shape=(t.size, 2))
    ax_all = check.array("body_axis", body_axis, shape=(t.size, 2))
    window = check.real("window", window, 0.0, lo_open=True, unit="s")
    _axes("body_axis", ax_all, t.size)
    keep = t >= t0
    tt, xy, ax = t[keep], xy_all[keep], ax_all[keep]
    if len(tt) < 2:
        raise ValueError(f"need at least two records after t0 = {t0!r} s, got {len(tt)}")
    dt = float(np.median(np.diff(tt)))
    w = int(round(window / dt))
    if w < 1 or w >= len(tt):
        raise ValueError(f"window must span between one record and the whole run after t0 "
                         f"({(len(tt) - 1) * dt:.3g} s), got {window!r} s")
    csum = np.concatenate([np.zeros((1, 2)), np.cumsum(ax, axis=0)])
    mean_ax = csum[w + 1:] - csum[:-w - 1]                  # sum over samples i … i + w
    norm = np.linalg.norm(mean_ax, axis=1, keepdims=True)
    if not (norm > 1e-12).all():
        raise ValueError(f"body_axis must not average to zero over a window of {window!r} s "
                         f"(it does from t = {tt[int(np.argmin(norm))]:.6g} s)")
    mean_ax /= norm
    disp = xy[w:] - xy[:-w]
    span = tt[w:] - tt[:-w]
    along = float(np.mean(np.einsum("ti,ti->t", disp, mean_ax) / span))
    side = float(np.mean((disp[:, 1] * mean_ax[:, 0] - disp[:, 0] * mean_ax[:, 1]) / span))
    speed = float(np.linalg.norm(xy[-1] - xy[0]) / (tt[-1] - tt[0]))
    yaw = np.unwrap(np.arctan2(ax[:, 1], ax[:, 0]))
    return LocomotionSpeeds(along, side, speed, float(yaw[-1] - yaw[0]))


def head_roll_turns(head_quat) -> float:
    """Net turns of the head module about its own long axis (signed; 0 for no samples).

    The angle of the head's local z axis about its local x axis (the module's long axis),
    measured from the world-vertical components of its local y and z axes, unwrapped; the
    net change over the samples divided by 2π.

    Args:
        head_quat: head orientation quaternions (w, x, y, z), (T, 4).
    """
    q = np.asarray(head_quat, dtype=float)
    if q.size == 0:
        return 0.0
    w, x, y, z = _quaternions("head_quat", q, None).T
    up_y = 2.0 * (y * z + w * x)              # world z component of the local y axis
    up_z = 1.0 - 2.0 * (x * x + y * y)        # world z component of the local z axis
    ang = np.unwrap(np.arctan2(up_y, up_z))
    return float((ang[-1] - ang[0]) / (2.0 * math.pi))


class PathTurning(NamedTuple):
    """How the gait-averaged path of the centre of mass turns.

    Attributes:
        speed: m/s along the averaged path (its length over its duration).
        heading_rate: rad/s, the turn of the averaged path's direction (+ left), a least-squares
            slope against time.
        curvature: 1/m (+ left), the slope of the path's direction against the distance
            travelled: 1/r on a circle, 0 straight.
        heading: rad, the averaged path's direction at its end (world frame).
    """

    speed: float
    heading_rate: float
    curvature: float
    heading: float


def path_turning(t, com_xy, period: float, t0: float = 0.0) -> PathTurning:
    """Speed and turning of the centre of mass's path, averaged over one gait period.

    The path is the moving average of the centre of mass over ``period`` (which removes the
    sway within a cycle); its direction between consecutive samples, unwrapped, is fitted
    against time (the heading rate) and against the arc length (the curvature).

    Args:
        t: s, (T,), equally spaced.
        com_xy: m, (T, 2).
        period: s, the gait period.
        t0: s, ignore the samples before (the start-up).

    Raises:
        ValueError: wrong shapes, or fewer than three averaged samples after ``t0``.
    """
    t = check.times("t", t)
    t0 = check.real("t0", t0, unit="s")
    xy = check.array("com_xy", com_xy, shape=(t.size, 2))
    period = check.real("period", period, 0.0, lo_open=True, unit="s")
    keep = t >= t0
    tt, xy = t[keep], xy[keep]
    if len(tt) < 2:
        raise ValueError(f"need at least two records after t0 = {t0!r} s, got {len(tt)}")
    w = max(1, int(round(period / float(np.median(np.diff(tt))))))
    if len(tt) - w + 1 < 4:
        raise ValueError(f"the run after t0 must be longer than one period ({period:.3g} s) "
                         f"by at least three samples, got {len(tt)} samples")
    kern = np.ones(w) / w
    avg = np.column_stack([np.convolve(xy[:, i], kern, "valid") for i in range(2)])
    ta = np.convolve(tt, kern, "valid")
    d = np.diff(avg, axis=0)
    step = np.linalg.norm(d, axis=1)
    direction = np.unwrap(np.arctan2(d[:, 1], d[:, 0]))
    s = np.concatenate([[0.0], np.cumsum(step)])[1:] - 0.5 * step
    tm = 0.5 * (ta[1:] + ta[:-1])
    rate = float(np.polyfit(tm, direction, 1)[0])
    curvature = float(np.polyfit(s, direction, 1)[0]) if s[-1] > s[0] else 0.0
    speed = float(step.sum() / (ta[-1] - ta[0]))
    return PathTurning(speed, rate, curvature, float(math.atan2(d[-1, 1], d[-1, 0])))


def _quat_yaw_pitch_roll(q: np.ndarray) -> np.ndarray:
    """Z-Y-X yaw, pitch, roll of quaternions (w, x, y, z), (T, 3), rad."""
    w, x, y, z = q.T
    yaw = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    pitch = np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    roll = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    return np.column_stack([yaw, pitch, roll])


class HeadSway(NamedTuple):
    """Standard deviations of the head's orientation angles about their linear trend, rad.

    Attributes:
        yaw, pitch, roll: Z-Y-X angles of the head (its camera looks along the head's +x).
    """

    yaw: float
    pitch: float
    roll: float


def head_angles_detrended(t, head_quat, t0: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """The head's yaw, pitch and roll after ``t0``, each minus its least-squares line in time:
    the swing whose standard deviations :func:`head_sway` reports (for plotting it).

    Args:
        t: s, (T,).
        head_quat: (T, 4), (w, x, y, z).
        t0: s, e.g. one gait period (the start-up).

    Returns:
        (times after t0 (T',), angles (T', 3): yaw, pitch, roll, rad).

    Raises:
        ValueError: wrong shapes, or fewer than three samples after ``t0``.
    """
    t = check.times("t", t)
    t0 = check.real("t0", t0, unit="s")
    q = _quaternions("head_quat", head_quat, t.size)
    keep = t >= t0
    if keep.sum() < 3:
        raise ValueError(f"need at least three records after t0 = {t0!r} s, got {int(keep.sum())}")
    tt = t[keep]
    ang = np.unwrap(_quat_yaw_pitch_roll(q[keep]), axis=0)
    out = np.empty_like(ang)
    for j in range(3):
        out[:, j] = ang[:, j] - np.polyval(np.polyfit(tt, ang[:, j], 1), tt)
    return tt, out


def head_sway(t, head_quat, t0: float = 0.0) -> HeadSway:
    """The sway of the head's yaw, pitch and roll after ``t0``.

    Each angle (Z-Y-X, unwrapped) minus its least-squares line in time, then its standard
    deviation: the line takes out a steady turn, so what is left is the head's swing in the gait.

    Args:
        t: s, (T,).
        head_quat: (T, 4), (w, x, y, z).
        t0: s, e.g. one gait period (the start-up).

    Raises:
        ValueError: wrong shapes, or fewer than three samples after ``t0``.
    """
    _, swing = head_angles_detrended(t, head_quat, t0)
    return HeadSway(*(float(np.std(swing[:, j])) for j in range(3)))
