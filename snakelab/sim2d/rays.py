"""Ray geometry of the planar world: where rays from the head meet walls and round objects.

The head sensors (:mod:`snakelab.sim2d.camera`, :mod:`snakelab.sim2d.proximity`) look at a
:class:`~snakelab.sim2d.world.World` through its array view (:meth:`World.geometry`): wall
segments (x0, y0, x1, y1) and circles (cx, cy, r) in the floor plane.

A ray o + t·d (t ≥ 0) meets a segment p + s·e (0 ≤ s ≤ 1) where o + t·d = p + s·e; with the 2-D
cross product a×b = a_x b_y − a_y b_x and w = p − o,

    t = (w×e)/(d×e),    s = (w×d)/(d×e),

and a zero denominator (parallel lines) is no hit. It meets a circle |x − c| = r at the smaller
positive root of |d|² t² + 2 d·(o−c) t + |o−c|² − r² = 0 (from inside the circle: the exit
point). With unit directions t is the distance along the ray.

Everything is vectorised over rays and objects. Units: m, rad.
"""

from __future__ import annotations

import math

import numpy as np

from snakelab import _validate as check
from snakelab._jit import ENGINE
from snakelab._jit import jit as _jit
from snakelab.sim2d.world import Geometry

__all__ = ["cast_rays", "ray_circle_hits", "ray_segment_hits"]


#: :func:`cast_rays` finds the nearest hits in one compiled loop (:func:`_nearest`, when numba
#: is installed); ``False``: the numpy code (tests compare the two).
FAST = ENGINE == "numba"


def _pose(pose) -> tuple[float, float, float]:
    """A head pose (x, y, yaw) as three floats (m, m, rad), checked."""
    if type(pose) is np.ndarray and pose.dtype == np.float64 and pose.shape == (3,):
        x, y, yaw = pose.tolist()                     # the common case, without the copies
        if math.isfinite(x) and math.isfinite(y) and math.isfinite(yaw):
            return x, y, yaw
    p = check.array("pose", pose, shape=(3,))
    return float(p[0]), float(p[1]), float(p[2])


@_jit
def _nearest(ox, oy, dx, dy, seg, seg_id, circ, circ_id, max_range, dist, ids):  # pragma: no cover
    """Per ray, the nearest hit among the segments, then the circles (object ids ``seg_id``,
    ``circ_id``), written into ``dist`` and ``ids``: what :func:`cast_rays`'s numpy code
    computes with :func:`_seg_hits`, :func:`_circ_hits` and a first-minimum ``argmin`` over
    their columns, with the same operations in the same order (a ray that hits nothing is a
    miss, −1, whatever the range)."""
    for k in range(ox.shape[0]):
        best = math.inf
        bid = seg_id[0] if seg.shape[0] else circ_id[0]
        for j in range(seg.shape[0]):
            px, py = seg[j, 0], seg[j, 1]
            ex, ey = seg[j, 2] - px, seg[j, 3] - py
            wx, wy = px - ox[k], py - oy[k]
            den = dx[k] * ey - dy[k] * ex
            inv = 1.0 / den
            t = (wx * ey - wy * ex) * inv
            s = (wx * dy[k] - wy * dx[k]) * inv
            if t > 0 and s >= 0 and s <= 1 and math.isfinite(inv) and t < best:
                best, bid = t, seg_id[j]
        for j in range(circ.shape[0]):
            wx = ox[k] - circ[j, 0]
            wy = oy[k] - circ[j, 1]
            a = dx[k] * dx[k] + dy[k] * dy[k]
            b = dx[k] * wx + dy[k] * wy
            c = wx * wx + wy * wy - circ[j, 2] * circ[j, 2]
            disc = b * b - a * c
            sq = math.sqrt(disc) if disc >= 0 else math.nan
            t0 = (-b - sq) / a
            t1 = (-b + sq) / a
            t = t0 if t0 > 0 else t1
            if disc >= 0 and t > 0 and t < best:
                best, bid = t, circ_id[j]
        if best < math.inf and best <= max_range:
            dist[k], ids[k] = best, bid
        else:
            dist[k], ids[k] = math.inf, -1


def _seg_hits(ox, oy, dx, dy, seg):
    """Broadcasting core: o (R,) or scalar, d (R,), seg (S, 4) → t (R, S) [inf = miss], s (R, S)."""
    px, py = seg[:, 0], seg[:, 1]
    ex, ey = seg[:, 2] - px, seg[:, 3] - py
    dx, dy = dx[:, None], dy[:, None]
    wx, wy = px - np.asarray(ox)[..., None], py - np.asarray(oy)[..., None]
    den = dx * ey - dy * ex
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / den
        t = (wx * ey - wy * ex) * inv
        s = (wx * dy - wy * dx) * inv
    ok = (t > 0) & (s >= 0) & (s <= 1) & np.isfinite(inv)
    return np.where(ok, t, np.inf), s


def _circ_hits(ox, oy, dx, dy, circ):
    """Broadcasting core: → t (R, C) of the first crossing of each circle (inf = miss)."""
    wx = np.asarray(ox)[..., None] - circ[:, 0]
    wy = np.asarray(oy)[..., None] - circ[:, 1]
    dx, dy = dx[:, None], dy[:, None]
    a = dx * dx + dy * dy
    b = dx * wx + dy * wy
    c = wx * wx + wy * wy - circ[:, 2] ** 2
    disc = b * b - a * c
    with np.errstate(invalid="ignore"):
        sq = np.sqrt(disc)
    t0 = (-b - sq) / a
    t1 = (-b + sq) / a
    t = np.where(t0 > 0, t0, t1)          # inside the circle: the exit point
    return np.where((disc >= 0) & (t > 0), t, np.inf)


def ray_segment_hits(origins, directions, segments) -> np.ndarray:
    """Ray parameters t where rays cross segments.

    Args:
        origins: (R, 2) m.
        directions: (R, 2), non-zero; with unit directions t is the distance in m.
        segments: (S, 4) (x0, y0, x1, y1) m.

    Returns:
        (R, S) t ≥ 0 of each crossing, ``inf`` where the ray misses the segment.

    Raises:
        ValueError: wrong shapes, non-finite numbers or a zero direction.
    """
    o = check.array("origins", origins, shape=(None, 2))
    d = check.array("directions", directions, shape=(len(o), 2))
    seg = check.array("segments", segments, shape=(None, 4))
    if np.any(np.hypot(d[:, 0], d[:, 1]) == 0):
        raise ValueError("directions must be non-zero vectors")
    return _seg_hits(o[:, 0], o[:, 1], d[:, 0], d[:, 1], seg)[0]


def ray_circle_hits(origins, directions, circles) -> np.ndarray:
    """Ray parameters t of the first crossing of circles.

    Args:
        origins: (R, 2) m.
        directions: (R, 2), non-zero.
        circles: (C, 3) (cx, cy, r) m, r > 0.

    Returns:
        (R, C) t > 0, ``inf`` where the ray misses the circle.

    Raises:
        ValueError: wrong shapes, a zero direction or a radius ≤ 0.
    """
    o = check.array("origins", origins, shape=(None, 2))
    d = check.array("directions", directions, shape=(len(o), 2))
    c = check.array("circles", circles, shape=(None, 3))
    if np.any(np.hypot(d[:, 0], d[:, 1]) == 0):
        raise ValueError("directions must be non-zero vectors")
    if np.any(c[:, 2] <= 0):
        raise ValueError("circle radii must be positive")
    return _circ_hits(o[:, 0], o[:, 1], d[:, 0], d[:, 1], c)


def cast_rays(geometry: Geometry, origins, angles, max_range: float = math.inf,
              extra_circles=None) -> tuple[np.ndarray, np.ndarray]:
    """Distance to the first wall/obstacle along each ray.

    Args:
        geometry: :meth:`World.geometry`.
        origins: (R, 2) m.
        angles: (R,) world-frame ray directions, rad.
        max_range: m; farther hits count as misses.
        extra_circles: (E, 3) more circles (e.g. the ball), object id −2.

    Returns:
        distance (R,) m (``inf`` on a miss) and the object id hit (R,) (−1 on a miss).
    """
    check.instance("geometry", geometry, Geometry, "Geometry (World.geometry())")
    o = check.array("origins", origins, shape=(None, 2))
    ang = check.array("angles", angles, shape=(len(o),))
    if not (isinstance(max_range, (int, float, np.integer, np.floating))
            and not isinstance(max_range, (bool, np.bool_)) and max_range == math.inf):
        max_range = check.real("max_range", max_range, 0.0, math.inf, lo_open=True, unit="m")
    max_range = float(max_range)
    if extra_circles is not None:
        extra = check.array("extra_circles", extra_circles, shape=(None, 3))
        if not np.all(extra[:, 2] > 0):
            raise ValueError(f"extra_circles' radii (third column) must be > 0 m, got "
                             f"{extra[:, 2].tolist()}")
        extra_circles = extra
    dx, dy = np.cos(ang), np.sin(ang)
    if FAST and (len(geometry.segments) or len(geometry.circles) or extra_circles is not None):
        circ, circ_id = geometry.circles, geometry.circle_object
        if extra_circles is not None:
            ec = np.asarray(extra_circles, float).reshape(-1, 3)
            circ = np.concatenate([circ, ec])
            circ_id = np.concatenate([circ_id, np.full(len(ec), -2)])
        if len(geometry.segments) or len(circ):
            dist, hit = np.empty(len(o)), np.empty(len(o), dtype=np.int64)
            _nearest(np.ascontiguousarray(o[:, 0]), np.ascontiguousarray(o[:, 1]), dx, dy,
                     np.ascontiguousarray(geometry.segments, dtype=float),
                     np.ascontiguousarray(geometry.segment_object, dtype=np.int64),
                     np.ascontiguousarray(circ, dtype=float),
                     np.ascontiguousarray(circ_id, dtype=np.int64), float(max_range), dist, hit)
            return dist, hit
    ts, ids = [], []
    if len(geometry.segments):
        ts.append(_seg_hits(o[:, 0], o[:, 1], dx, dy, geometry.segments)[0])
        ids.append(geometry.segment_object)
    if len(geometry.circles):
        ts.append(_circ_hits(o[:, 0], o[:, 1], dx, dy, geometry.circles))
        ids.append(geometry.circle_object)
    if extra_circles is not None:
        ec = np.asarray(extra_circles, float).reshape(-1, 3)
        ts.append(_circ_hits(o[:, 0], o[:, 1], dx, dy, ec))
        ids.append(np.full(len(ec), -2))
    if not ts:
        return np.full(len(o), np.inf), np.full(len(o), -1)
    t = np.hstack(ts)
    oid = np.concatenate(ids)
    k = np.argmin(t, axis=1)
    dist = t[np.arange(len(o)), k]
    hit = np.isfinite(dist) & (dist <= max_range)
    return np.where(hit, dist, np.inf), np.where(hit, oid[k], -1)
