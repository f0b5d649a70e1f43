"""Head-mounted sensors of the planar snake: camera, proximity sensors and DVS (thesis ch. 6).

All three are mounted on the head module and read a :class:`~snakelab.sim2d.world.World`
through its array view (:meth:`World.geometry`); pose = (x, y, yaw) of the head, e.g.
``snake.head_pose``. Everything is vectorised numpy and deterministic.

**Ray casting** (:func:`ray_segment_hits`, :func:`ray_circle_hits`, :func:`cast_rays`). A ray
o + t·d (t ≥ 0) meets a segment p + s·e (0 ≤ s ≤ 1) where o + t·d = p + s·e; with the 2-D cross
product a×b = a_x b_y − a_y b_x, t = ((p−o)×e)/(d×e) and s = ((p−o)×d)/(d×e). It meets a circle
|x − c| = r at the smaller positive root of |d|² t² + 2 d·(o−c) t + |o−c|² − r² = 0.

**Camera** (SPEC §4, thesis Fig. 6.5): a pinhole camera at ``mount_height`` on the front of the
head, looking along the head's yaw, horizontal field of view ``fov`` (90°), square pixels, so
the focal length is f = (W/2)/tan(fov/2) px. The world is planar, so it renders in 2.5-D: one
ray per image column, d = forward + a_u·left with a_u = −(u + ½ − W/2)/f (the ray parameter is
then the forward depth z). A floor-standing object hit at depth z with height h covers the rows
whose pixel ray height z_cam + b_v·z lies in [0, h], with b_v = −(v + ½ − H/2)/f: so its bottom
edge is at row H/2 + f·z_cam/z and its top at H/2 − f·(h − z_cam)/z. Each pixel shows the
nearest covering object (occlusion; a taller wall behind a lower one shows above it), else the
floor (checkerboard) below the horizon, else the sky. The ball is a sphere, intersected per
pixel and depth-tested against the rest. Walls carry a world-fixed texture (0.5 m stripes along
the wall and 0.5 m bands up it, a dark cap along the top edge) and are shaded by orientation and
distance, so a moving camera produces brightness changes (DVS events), and walls of different
heights differ in their top edge and their number of bands.

**Proximity sensors** (SPEC §4, Table A.4, Fig. 6.12): rays from points on the head, range
[0.1, 1] m. A ray that hits nothing within ``max_range`` reads ``max_range`` (the convention of
the thesis's Algorithm 1 for invalid readings); a hit closer than ``min_range`` reads
``min_range``. They see walls and obstacles (not the ball, unless ``see_target``), ignoring
heights.

**DVS** (SPEC §3.3, Fig. 5.6): an event camera on top of the camera (128×128 by default): an event
where |Δ log I| between consecutive frames exceeds ``threshold``, with polarity ±1 (I = luminance);
:class:`EventAccumulator` sums the event counts of the last N frames.

Units: m, rad; images are float32 RGB in [0, 1], shape (H, W, 3), row 0 at the top, column 0 at
the left.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from snakelab import _validate as check
from snakelab.sim2d.world import Geometry, World

__all__ = ["Camera", "CameraParams", "DVS", "DVSParams", "EventAccumulator", "ProximityParams", "ProximitySensors", "cast_rays", "dvs_events", "luminance", "ray_circle_hits", "ray_segment_hits", "red_mask"]

SKY_COLOR = (0.80, 0.86, 0.95)
FLOOR_COLORS = (0.42, 0.50)          # grey levels of the floor checkerboard
_LIGHT = np.array([math.cos(0.6), math.sin(0.6)])


def _pose(pose) -> tuple[float, float, float]:
    p = check.array("pose", pose, shape=(3,))
    return float(p[0]), float(p[1]), float(p[2])


# --------------------------------------------------------------------------------------------
# ray casting
# --------------------------------------------------------------------------------------------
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
    """
    o = check.array("origins", origins, shape=(None, 2))
    d = check.array("directions", directions, shape=(len(o), 2))
    seg = check.array("segments", segments, shape=(None, 4))
    if np.any(np.hypot(d[:, 0], d[:, 1]) == 0):
        raise ValueError("directions must be non-zero vectors")
    return _seg_hits(o[:, 0], o[:, 1], d[:, 0], d[:, 1], seg)[0]


def ray_circle_hits(origins, directions, circles) -> np.ndarray:
    """Ray parameters t of the first crossing of circles (cx, cy, r): (R, C), ``inf`` = miss."""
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
    o = check.array("origins", origins, shape=(None, 2))
    ang = check.array("angles", angles, shape=(len(o),))
    max_range = check.real("max_range", max_range, 0.0, math.inf, lo_open=True, unit="m") \
        if math.isfinite(max_range) else math.inf
    dx, dy = np.cos(ang), np.sin(ang)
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
    hit = dist <= max_range
    return np.where(hit, dist, np.inf), np.where(hit, oid[k], -1)


# --------------------------------------------------------------------------------------------
# proximity sensors
# --------------------------------------------------------------------------------------------
def _default_mounts():
    # head module 0.35 m × 0.10 m: two sensors on each side (front and rear quarter), one at the nose
    return ((0.0875, 0.05), (-0.0875, 0.05), (0.175, 0.0), (0.0875, -0.05), (-0.0875, -0.05))


@dataclass(frozen=True)
class ProximityParams:
    """Proximity sensors on the head (thesis Fig. 6.12, Table A.4).

    Defaults: 2 on the left side, 1 forward, 2 on the right side, in that order; side sensors
    look 45° (front) and 90° (rear) off the heading. The angles are our reading of Fig. 6.12.

    Attributes:
        mounts: ((x, y), ...) m, sensor positions in the head frame (x forward, y left).
        angles: rad, ray directions in the head frame (0 = forward, + = left).
        min_range: m, closer hits read ``min_range``.
        max_range: m, no hit within it reads ``max_range``.
        see_target: also detect the target ball (as a circle).
        names: labels.
    """

    mounts: tuple = _default_mounts()
    angles: tuple = (math.pi / 4, math.pi / 2, 0.0, -math.pi / 4, -math.pi / 2)
    min_range: float = 0.1
    max_range: float = 1.0
    see_target: bool = False
    names: tuple = ("left_front", "left_rear", "forward", "right_front", "right_rear")

    def __post_init__(self) -> None:
        m = check.array("mounts", self.mounts, shape=(None, 2))
        a = check.array("angles", self.angles, shape=(len(m),))
        if len(m) == 0:
            raise ValueError("at least one proximity sensor is needed")
        object.__setattr__(self, "mounts", tuple(map(tuple, m.tolist())))
        object.__setattr__(self, "angles", tuple(a.tolist()))
        lo = check.real("min_range", self.min_range, 0.0, 1e3, unit="m")
        check.real("max_range", self.max_range, lo, 1e3, lo_open=True, unit="m")
        if len(self.names) != len(m):
            object.__setattr__(self, "names", tuple(f"s{i}" for i in range(len(m))))

    @property
    def n_sensors(self) -> int:
        return len(self.mounts)


class ProximitySensors:
    """Ray-cast proximity sensors; :meth:`read` gives distances in [min_range, max_range] m."""

    def __init__(self, params: ProximityParams | None = None) -> None:
        self.params = params or ProximityParams()
        self._m = np.asarray(self.params.mounts, float)
        self._a = np.asarray(self.params.angles, float)

    def rays(self, pose) -> tuple[np.ndarray, np.ndarray]:
        """World-frame ray origins (n, 2) m and directions (n,) rad for head pose (x, y, yaw)."""
        x, y, yaw = _pose(pose)
        c, s = math.cos(yaw), math.sin(yaw)
        o = np.column_stack([x + c * self._m[:, 0] - s * self._m[:, 1],
                             y + s * self._m[:, 0] + c * self._m[:, 1]])
        return o, yaw + self._a

    def read(self, world: World, pose) -> np.ndarray:
        """Distances (n,) m: max_range when nothing is within range, min_range when closer."""
        p = self.params
        o, ang = self.rays(pose)
        extra = None
        if p.see_target and world.target is not None:
            xy, r, _, _ = world.target_state()
            extra = [[xy[0], xy[1], r]]
        d, _ = cast_rays(world.geometry(), o, ang, p.max_range, extra)
        return np.clip(np.where(np.isfinite(d), d, p.max_range), p.min_range, p.max_range)

    def detected(self, readings) -> np.ndarray:
        """Which readings saw something (reading < max_range)."""
        return np.asarray(readings) < self.params.max_range


# --------------------------------------------------------------------------------------------
# camera
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class CameraParams:
    """The head camera (SPEC §4; thesis Fig. 6.5).

    Attributes:
        width, height: image size in pixels (≥ 1).
        fov: horizontal field of view, rad, in (0, π).
        mount_height: m, height of the optical centre above the floor.
        mount_offset: m, forward offset from the head centre (front of a 0.35 m head).
        max_depth: m, nothing farther is drawn (the floor fades into the sky).
        stripe: m, period of the wall texture (stripes along, bands up).
        cap: m, height of the dark band along the top edge of walls and obstacles.
        max_layers: how many hits per column are kept for occlusion (the nearest ones).
    """

    width: int = 64
    height: int = 64
    fov: float = math.pi / 2
    mount_height: float = 0.15
    mount_offset: float = 0.175
    max_depth: float = 60.0
    stripe: float = 0.5
    cap: float = 0.06
    max_layers: int = 8

    def __post_init__(self) -> None:
        check.integer("width", self.width, lo=1, hi=8192)
        check.integer("height", self.height, lo=1, hi=8192)
        check.real("fov", self.fov, 0.0, math.pi, lo_open=True, hi_open=True, unit="rad")
        check.real("mount_height", self.mount_height, 0.0, 100.0, lo_open=True, unit="m")
        check.real("mount_offset", self.mount_offset, -10.0, 10.0, unit="m")
        check.real("max_depth", self.max_depth, 0.0, 1e5, lo_open=True, unit="m")
        check.real("stripe", self.stripe, 0.0, 100.0, lo_open=True, unit="m")
        check.real("cap", self.cap, 0.0, 100.0, unit="m")
        check.integer("max_layers", self.max_layers, lo=1, hi=1000)

    @property
    def focal(self) -> float:
        """Focal length, px."""
        return (self.width / 2) / math.tan(self.fov / 2)


class Camera:
    """Perspective 2.5-D camera on the head; :meth:`render` returns an (H, W, 3) float32 image."""

    def __init__(self, params: CameraParams | None = None) -> None:
        self.params = p = params or CameraParams()
        if not isinstance(p, CameraParams):
            raise TypeError(f"params must be a CameraParams, got {type(p).__name__}")
        f = p.focal
        self.col_slope = -(np.arange(p.width) + 0.5 - p.width / 2) / f     # a_u (left +)
        self.row_slope = -(np.arange(p.height) + 0.5 - p.height / 2) / f   # b_v (up +)
        self.last_depth: np.ndarray | None = None
        # floor rows (below the horizon, nearer than max_depth): depth and shading per row
        with np.errstate(divide="ignore"):
            fz = np.where(self.row_slope < 0, p.mount_height / -self.row_slope, np.inf)
        rows = np.nonzero(fz <= p.max_depth)[0]
        self._floor_row0 = int(rows[0]) if len(rows) else p.height
        self._floor_zc = fz[self._floor_row0:, None]
        fade = np.exp(-self._floor_zc / (0.5 * p.max_depth))
        self._floor_base = FLOOR_COLORS[0] * fade + 0.9 * (1 - fade)
        self._floor_amp = (FLOOR_COLORS[1] - FLOOR_COLORS[0]) * fade

    # -- geometry ----------------------------------------------------------------------------
    def optical_centre(self, pose) -> tuple[float, float, float]:
        """(x, y, yaw) of the camera for head pose (x, y, yaw)."""
        x, y, yaw = _pose(pose)
        off = self.params.mount_offset
        return x + off * math.cos(yaw), y + off * math.sin(yaw), yaw

    def project(self, points, pose) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Project 3-D world points (N, 3) m into the image: column u, row v (px, continuous,
        pixel centres at k + ½) and forward depth z (m; ≤ 0 means behind the camera)."""
        pts = check.array("points", points, shape=(None, 3))
        cx, cy, yaw = self.optical_centre(pose)
        c, s = math.cos(yaw), math.sin(yaw)
        rx, ry = pts[:, 0] - cx, pts[:, 1] - cy
        z = c * rx + s * ry
        lat = -s * rx + c * ry
        up = pts[:, 2] - self.params.mount_height
        p = self.params
        with np.errstate(divide="ignore", invalid="ignore"):
            u = p.width / 2 - p.focal * lat / z
            v = p.height / 2 - p.focal * up / z
        return u, v, z

    def ray_angles(self, pose) -> np.ndarray:
        """World-frame direction of the ray through each column centre, rad, (W,)."""
        return _pose(pose)[2] + np.arctan(self.col_slope)

    # -- rendering ---------------------------------------------------------------------------
    def render(self, world: World, pose) -> np.ndarray:
        """Render the world seen from head pose (x, y, yaw); also sets :attr:`last_depth`
        (forward depth per pixel, m, ``inf`` for the sky)."""
        return self._render(world.geometry(), world.target_state(), self.optical_centre(pose))

    def _render(self, g: Geometry, target, cam) -> np.ndarray:
        p = self.params
        H, W = p.height, p.width
        cx, cy, yaw = cam
        c, s = math.cos(yaw), math.sin(yaw)
        a = self.col_slope
        dx, dy = c - s * a, s + c * a                   # forward + a·left, (W,)
        img, depth = self._floor(cx, cy, dx, dy)
        ts, tex, shade, hgt, col = [], [], [], [], []
        if len(g.segments):
            t, sp = _seg_hits(cx, cy, dx, dy, g.segments)
            ts.append(t)
            tex.append(sp * self._seg_len(g))
            shade.append(np.broadcast_to(self._seg_shade(g), t.shape))
            hgt.append(g.segment_height)
            col.append(g.segment_color)
        if len(g.circles):
            t = _circ_hits(cx, cy, dx, dy, g.circles)
            tt = np.where(np.isfinite(t), t, 0.0)
            ang = np.arctan2(cy + tt * dy[:, None] - g.circles[:, 1],
                             cx + tt * dx[:, None] - g.circles[:, 0])
            ts.append(t)
            tex.append(ang * g.circles[:, 2])
            shade.append(0.55 + 0.45 * np.abs(np.cos(ang - 0.6)))
            hgt.append(g.circle_height)
            col.append(g.circle_color)
        if ts:
            T = np.hstack(ts) if len(ts) > 1 else ts[0]
            T = np.where(T > p.max_depth, np.inf, T)
            n = int(min(p.max_layers, np.isfinite(T).sum(axis=1).max()))
            if n > 0:
                TEX = np.hstack(tex) if len(tex) > 1 else tex[0]
                SH = np.hstack(shade) if len(shade) > 1 else shade[0]
                HG = np.concatenate(hgt)
                CO = np.vstack(col)
                K = T.shape[1]
                if n < K:
                    idx = np.argpartition(T, n - 1, axis=1)[:, :n]
                    cols = np.arange(W)[:, None]
                    Tn = T[cols, idx]
                    order = np.argsort(Tn, axis=1)
                    idx = idx[cols, order]
                else:
                    idx = np.argsort(T, axis=1)
                    cols = np.arange(W)[:, None]
                Tn = T[cols, idx]                                      # (W, n) nearest first
                fin = np.isfinite(Tn)
                zz = np.where(fin, Tn, 1.0)
                hk = np.where(fin, HG[idx], -1.0)                      # misses never cover
                # per layer (small arrays): colour × orientation shade × distance fog
                fog = 0.4 + 0.6 * np.exp(-zz / 20.0)
                lcol = (CO[idx] * (SH[cols, idx] * fog)[..., None]).reshape(-1, 3)
                ltex = TEX[cols, idx].ravel()
                # rows each layer covers: ray height hc + b_v·z within [0, h]  ⇔  top ≤ v ≤ bot
                f = p.focal
                c0 = H / 2 - 0.5
                top = np.where(fin, np.ceil(c0 - f * (hk - p.mount_height) / zz), H + 1.0)
                bot = np.where(fin, np.floor(c0 + f * p.mount_height / zz), -1.0)
                # a nearer layer has a lower bottom edge, so layer j shows in the rows above
                # every nearer layer's top: [top_j, min(bot_j + 1, min_{i<j} top_i))
                prev = np.minimum.accumulate(top, axis=1)
                stop = np.minimum(bot + 1, np.concatenate([np.full((W, 1), H + 1.0),
                                                           prev[:, :-1]], axis=1))
                a0 = np.clip(top, 0, H).astype(np.intp)
                b0 = np.clip(stop, 0, H).astype(np.intp)
                ok = a0 < b0
                cw = np.broadcast_to(cols, ok.shape)[ok]
                lab = np.broadcast_to(np.arange(1, n + 1, dtype=np.int32), ok.shape)[ok]
                marks = np.zeros((2, H + 1, W), np.int32)
                marks[0, a0[ok], cw] = lab
                marks[1, b0[ok], cw] = lab
                label = np.cumsum(marks[0, :H] - marks[1, :H], axis=0) - 1     # −1: no layer
                hit = label >= 0
                lin = np.maximum(label, 0) + (n * np.arange(W))[None, :]
                z = zz.ravel()[lin]
                h = p.mount_height + self.row_slope[:, None] * z
                st = p.stripe
                pattern = ((np.floor(ltex[lin] * (1 / st)) + np.floor(h * (1 / st))) % 2) * 0.18 \
                    + 0.82
                pattern = np.where(h > hk.ravel()[lin] - p.cap, 0.45, pattern)
                wall = lcol[lin] * pattern[..., None]
                img = np.where(hit[..., None], wall, img)
                depth = np.where(hit, z, depth)
        img = img.astype(np.float32)
        if target is not None:
            self._ball(img, depth, target, cx, cy, c, s)
        self.last_depth = depth
        return img

    def _seg_len(self, g: Geometry) -> np.ndarray:
        if getattr(self, "_cache_g", None) is not g:
            seg = g.segments
            ex, ey = seg[:, 2] - seg[:, 0], seg[:, 3] - seg[:, 1]
            ln = np.hypot(ex, ey)
            self._cache_len = ln
            self._cache_shade = 0.65 + 0.35 * np.abs(ex * _LIGHT[1] - ey * _LIGHT[0]) / ln
            self._cache_g = g
        return self._cache_len

    def _seg_shade(self, g: Geometry) -> np.ndarray:
        self._seg_len(g)
        return self._cache_shade

    def _floor(self, cx, cy, dx, dy) -> tuple[np.ndarray, np.ndarray]:
        """Sky and floor: image (H, W, 3) float64 and depth (H, W)."""
        p = self.params
        H, W = p.height, p.width
        img = np.empty((H, W, 3))
        img[:] = SKY_COLOR
        depth = np.full((H, W), np.inf)
        r0 = self._floor_row0
        if r0 < H:
            z = self._floor_zc                                         # (r, 1)
            checker = (np.floor(cx + z * dx) + np.floor(cy + z * dy)) % 2
            lum = self._floor_base + self._floor_amp * checker
            img[r0:] = lum[..., None] * np.array([1.0, 1.0, 0.95])
            depth[r0:] = z
        return img, depth

    def _ball(self, img, depth, target, cx, cy, c, s) -> None:
        p = self.params
        (bx, by), r, bz, color = target
        rx, ry = bx - cx, by - cy
        P = np.array([c * rx + s * ry, -s * rx + c * ry, bz - p.mount_height])  # fwd, left, up
        if P[0] <= r:
            if P[0] <= -r or P @ P <= r * r:
                return                                                 # behind, or camera inside
            u0, u1, v0, v1 = 0, p.width, 0, p.height
        else:
            # bounding box of the sphere's image (angular radius asin(r/|P|), with a margin)
            f = p.focal
            half = r / math.sqrt(max(P @ P - r * r, 1e-12)) * 1.2
            zc = P[0]
            au, bv = P[1] / zc, P[2] / zc
            ext = half * (1 + au * au + bv * bv) ** 0.5 * (1 + half)
            u0 = max(0, int(math.floor(p.width / 2 - f * (au + ext))))
            u1 = min(p.width, int(math.ceil(p.width / 2 - f * (au - ext))) + 1)
            v0 = max(0, int(math.floor(p.height / 2 - f * (bv + ext))))
            v1 = min(p.height, int(math.ceil(p.height / 2 - f * (bv - ext))) + 1)
            if u0 >= u1 or v0 >= v1:
                return
        A = self.col_slope[None, u0:u1]
        B = self.row_slope[v0:v1, None]
        dd = 1.0 + A * A + B * B
        dp = P[0] + A * P[1] + B * P[2]
        disc = dp * dp - dd * (P @ P - r * r)
        inside = disc > 0
        if not inside.any():
            return
        t = (dp - np.sqrt(np.where(inside, disc, 0.0))) / dd
        sub = depth[v0:v1, u0:u1]
        vis = inside & (t > 0) & (t < sub)
        if not vis.any():
            return
        vv, uu = np.nonzero(vis)
        tv = t[vv, uu]
        # outward normal at the hit point, Lambert shading from above-left
        n = np.stack([tv - P[0], tv * A[0, uu] - P[1], tv * B[vv, 0] - P[2]], axis=1) / r
        lam = np.clip(n @ np.array([-0.5, 0.3, 0.8]), 0.0, 1.0)
        img[v0 + vv, u0 + uu] = np.asarray(color, np.float32) * (0.55 + 0.45 * lam)[:, None]
        depth[v0 + vv, u0 + uu] = tv


def luminance(img) -> np.ndarray:
    """ITU-R BT.601 luminance of an (H, W, 3) RGB image."""
    img = np.asarray(img)
    return img[..., 0] * 0.299 + img[..., 1] * 0.587 + img[..., 2] * 0.114


def red_mask(img, threshold: float = 0.5) -> np.ndarray:
    """Pixels that belong to the red target: R > threshold and R > 2·max(G, B)."""
    img = np.asarray(img)
    return (img[..., 0] > threshold) & (img[..., 0] > 2 * np.maximum(img[..., 1], img[..., 2]))


# --------------------------------------------------------------------------------------------
# DVS
# --------------------------------------------------------------------------------------------
def dvs_events(previous, current, threshold: float = 0.15, eps: float = 1e-3) -> np.ndarray:
    """Events between two frames: +1 / −1 where log(I + eps) rose / fell by more than
    ``threshold``, else 0. Frames are (H, W) intensities or (H, W, 3) RGB; returns int8 (H, W)."""
    a = np.asarray(previous, dtype=float)
    b = np.asarray(current, dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"frames must have the same shape, got {a.shape} and {b.shape}")
    if a.size == 0:
        raise ValueError("frames must not be empty")
    threshold = check.real("threshold", threshold, 0.0, 100.0, lo_open=True)
    if a.ndim == 3:
        a, b = luminance(a), luminance(b)
    d = np.log(b + eps) - np.log(a + eps)
    return (np.sign(d) * (np.abs(d) > threshold)).astype(np.int8)


@dataclass(frozen=True)
class DVSParams:
    """Event camera (SPEC §3.3): 128×128 px, log-intensity contrast threshold.

    Attributes:
        width, height: px.
        threshold: contrast threshold on |Δ log I|.
        eps: offset inside the logarithm (dark pixels).
        camera: the underlying camera (its size is replaced by width × height).
    """

    width: int = 128
    height: int = 128
    threshold: float = 0.15
    eps: float = 1e-3
    camera: CameraParams = CameraParams()

    def __post_init__(self) -> None:
        check.integer("width", self.width, lo=1, hi=8192)
        check.integer("height", self.height, lo=1, hi=8192)
        check.real("threshold", self.threshold, 0.0, 100.0, lo_open=True)
        check.real("eps", self.eps, 0.0, 1.0, lo_open=True)
        if not isinstance(self.camera, CameraParams):
            raise TypeError(f"camera must be a CameraParams, got {type(self.camera).__name__}")


class DVS:
    """Dynamic vision sensor: :meth:`step` renders a frame and returns its events (int8 (H, W),
    +1 ON, −1 OFF) against the previous frame; the first frame gives no events."""

    def __init__(self, params: DVSParams | None = None) -> None:
        from dataclasses import replace
        self.params = p = params or DVSParams()
        self.camera = Camera(replace(p.camera, width=p.width, height=p.height))
        self._prev_log: np.ndarray | None = None

    def reset(self) -> None:
        self._prev_log = None

    def step(self, world: World, pose) -> np.ndarray:
        return self.events_from_image(self.camera.render(world, pose))

    def events_from_image(self, img) -> np.ndarray:
        """Events of a new frame (H, W, 3) against the previous one."""
        logi = np.log(luminance(img) + self.params.eps)
        if self._prev_log is None:
            self._prev_log = logi
            return np.zeros(logi.shape, np.int8)
        d = logi - self._prev_log
        self._prev_log = logi
        th = self.params.threshold
        return ((d > th).astype(np.int8) - (d < -th).astype(np.int8))

    @staticmethod
    def event_list(events) -> np.ndarray:
        """(E, 3) int array of (row, column, polarity) for an event frame."""
        ev = np.asarray(events)
        r, c = np.nonzero(ev)
        return np.column_stack([r, c, ev[r, c]]).astype(int)


class EventAccumulator:
    """Sum of event counts over the last ``n_frames`` frames (polarity ignored unless
    ``signed``), as the DVS encoder of SPEC §3.3 uses (10 frames)."""

    def __init__(self, n_frames: int = 10, signed: bool = False) -> None:
        self.n_frames = check.integer("n_frames", n_frames, lo=1, hi=100000)
        self.signed = bool(signed)
        self._buf: deque = deque()
        self._sum: np.ndarray | None = None

    def reset(self) -> None:
        self._buf.clear()
        self._sum = None

    def push(self, events) -> np.ndarray:
        """Add one event frame (H, W); returns the current sum (H, W) int32."""
        ev = np.asarray(events).astype(np.int32)
        if not self.signed:
            ev = np.abs(ev)
        if self._sum is None:
            self._sum = np.zeros(ev.shape, np.int32)
        elif ev.shape != self._sum.shape:
            raise ValueError(f"event frame shape {ev.shape} differs from {self._sum.shape}")
        self._buf.append(ev)
        self._sum += ev
        if len(self._buf) > self.n_frames:
            self._sum -= self._buf.popleft()
        return self._sum.copy()

    @property
    def total(self) -> np.ndarray | None:
        return None if self._sum is None else self._sum.copy()
