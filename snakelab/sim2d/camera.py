"""The head camera of the planar snake: a pinhole camera rendered in 2.5-D (thesis §6.3, Fig. 6.5).

A pinhole camera at ``mount_height`` on the front of the head looks along the head's yaw, with
horizontal field of view ``fov`` (90°) and square pixels, so the focal length is
f = (W/2)/tan(fov/2) px. A world point at forward depth z, lateral offset y (left +) and height
h lands at column u = W/2 − f·y/z and row v = H/2 − f·(h − h_c)/z (:meth:`Camera.project`).

The world is planar, so it renders in 2.5-D: one ray per image column in the floor plane,
d = forward + a_u·left with a_u = −(u + ½ − W/2)/f (the ray parameter is then the forward depth
z; ray geometry in :mod:`snakelab.sim2d.rays`). A floor-standing object hit at depth z with
height h covers the rows whose pixel ray height h_c + b_v·z lies in [0, h], with
b_v = −(v + ½ − H/2)/f: its bottom edge is at row H/2 + f·h_c/z and its top at
H/2 − f·(h − h_c)/z. Each pixel shows the nearest covering object (occlusion; a taller wall
behind a lower one shows above it), else the floor (checkerboard) below the horizon, else the
sky. The ball is a sphere, intersected per pixel and depth-tested against the rest.

Walls carry a world-fixed texture (``stripe`` m stripes along the wall and bands up it, a dark
cap along the top edge) and every surface is shaded (:class:`Shading`), so that a moving camera
produces brightness changes (DVS events, :mod:`snakelab.sim2d.dvs`) and walls of different
heights differ in their top edge and their number of bands. The shading is this package's
choice: the thesis's simulator (Gazebo in the NRP) renders with its own lights.

With numba, frames render through compiled kernels (:mod:`snakelab.sim2d._render`: one pass
per frame, no (H, W) temporaries) that do the numpy code's arithmetic in its order and
precision, so the frames are bit-identical; frames where a ray meets two objects at exactly
the same depth, and cameras whose parameters are not Python numbers, render with the numpy
code (``Camera._render_numpy``, the reference), and so does everything without numba. The
ball is drawn in numpy either way.

Units: m, rad; images are float32 RGB in [0, 1], shape (H, W, 3), row 0 at the top, column 0 at
the left.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from snakelab import _validate as check
from snakelab.sim2d import _render as _kernels
from snakelab.sim2d.rays import _circ_hits, _pose, _seg_hits
from snakelab.sim2d.world import Geometry, World

__all__ = ["Camera", "CameraParams", "FLOOR_COLORS", "SKY_COLOR", "Shading", "TEXTURE_FILTERS",
           "luminance", "red_mask"]

#: RGB of every pixel above the horizon that no object covers.
SKY_COLOR = (0.80, 0.86, 0.95)
#: Grey levels of the two squares of the floor's 1 m checkerboard (near the camera).
FLOOR_COLORS = (0.42, 0.50)
#: How a pixel samples the wall texture (:attr:`CameraParams.texture_filter`).
TEXTURE_FILTERS = ("point", "area")


def _unit(name: str, value, lo: float = 0.0, hi: float = 1.0) -> float:
    return check.real(name, value, lo, hi)


@dataclass(frozen=True)
class Shading:
    """How bright each surface the camera sees is drawn (a simple, deterministic light model).

    Brightness factors multiply an object's colour; "ambient + diffuse" terms are
    ambient + diffuse·(cosine of the angle to the light), so a surface is never darker than the
    ambient part and never brighter than its colour.

    Attributes:
        light_azimuth: rad, world-frame direction in the floor plane the light comes from;
            walls and cylinder sides that face it are drawn brighter.
        wall_ambient, wall_diffuse: a wall's brightness is wall_ambient + wall_diffuse·|sin| of
            the angle between the wall and the light direction, so walls of different
            orientation differ.
        cylinder_ambient, cylinder_diffuse: the same for the side of a cylinder, per column,
            with the cosine between its outward normal and the light.
        fog_floor, fog_distance: m; distance fog, brightness × (fog_floor + (1 − fog_floor)·
            exp(−z/fog_distance)), so far walls look darker and flatter than near ones.
        texture_low, texture_step: the wall texture's squares (``stripe`` m along × ``stripe``
            m up) alternate between texture_low and texture_low + texture_step.
        cap_brightness: brightness of the dark band (``cap`` m) along the top edge of walls and
            obstacles, which marks their height.
        floor_haze, floor_haze_depth: the floor's checkerboard fades into the grey level
            floor_haze with depth, weight exp(−z/(floor_haze_depth·max_depth)) for the
            checkerboard, like haze.
        floor_tint: RGB factors of the floor (slightly yellow, to tell it from grey walls).
        ball_light: the light on the ball as a vector (forward, left, up) in the camera frame
            (from above, to the left, behind the camera); Lambert shading n·l, clipped at 0. It
            is not normalised: its length scales the diffuse term (the default's is 0.99).
        ball_ambient, ball_diffuse: the ball's brightness is ball_ambient + ball_diffuse·n·l.
    """

    light_azimuth: float = 0.6
    wall_ambient: float = 0.65
    wall_diffuse: float = 0.35
    cylinder_ambient: float = 0.55
    cylinder_diffuse: float = 0.45
    fog_floor: float = 0.4
    fog_distance: float = 20.0
    texture_low: float = 0.82
    texture_step: float = 0.18
    cap_brightness: float = 0.45
    floor_haze: float = 0.9
    floor_haze_depth: float = 0.5
    floor_tint: tuple = (1.0, 1.0, 0.95)
    ball_light: tuple = (-0.5, 0.3, 0.8)
    ball_ambient: float = 0.55
    ball_diffuse: float = 0.45

    def __post_init__(self) -> None:
        check.real("light_azimuth", self.light_azimuth, -math.pi, math.pi, unit="rad")
        for name in ("wall_ambient", "wall_diffuse", "cylinder_ambient", "cylinder_diffuse",
                     "fog_floor", "texture_low", "texture_step", "cap_brightness", "floor_haze",
                     "ball_ambient", "ball_diffuse"):
            _unit(name, getattr(self, name))
        for a, b in (("wall_ambient", "wall_diffuse"), ("cylinder_ambient", "cylinder_diffuse"),
                     ("texture_low", "texture_step"), ("ball_ambient", "ball_diffuse")):
            total = getattr(self, a) + getattr(self, b)
            if total > 1.0 + 1e-12:
                raise ValueError(f"{a} + {b} must be ≤ 1 (brightness in [0, 1]), got {total!r}")
        check.real("fog_distance", self.fog_distance, 0.0, lo_open=True, unit="m")
        check.real("floor_haze_depth", self.floor_haze_depth, 0.0, lo_open=True)
        tint = check.array("floor_tint", self.floor_tint, shape=(3,))
        if np.any((tint < 0) | (tint > 1)):
            raise ValueError(f"floor_tint must lie in [0, 1], got {self.floor_tint!r}")
        light = check.array("ball_light", self.ball_light, shape=(3,))
        if not np.any(light):
            raise ValueError("ball_light must be a non-zero vector")
        object.__setattr__(self, "floor_tint", tuple(tint.tolist()))
        object.__setattr__(self, "ball_light", tuple(light.tolist()))


@dataclass(frozen=True)
class CameraParams:
    """The head camera (thesis §6.3, Fig. 6.5: 64×64 px).

    Attributes:
        width, height: image size in pixels (≥ 1).
        fov: horizontal field of view, rad, in (0, π).
        mount_height: m, height of the optical centre above the floor.
        mount_offset: m, forward offset from the head centre (front of a 0.35 m head).
        max_depth: m, no wall, obstacle or floor farther is drawn (the floor fades into the
            sky); the target ball is drawn at any distance.
        stripe: m, period of the wall texture (stripes along, bands up).
        cap: m, height of the dark band along the top edge of walls and obstacles.
        max_layers: how many hits per column are kept for occlusion (the nearest ones).
        shading: the light model, :class:`Shading`.
        texture_filter: how a pixel samples the wall texture: ``"point"`` (the square at the
            pixel's centre; texture finer than a pixel aliases, and a moving camera makes it
            flicker) or ``"area"`` (the mean of the texture over the pixel's footprint on the
            wall, a box filter: squares finer than a pixel average out to grey, so only what
            the camera resolves makes DVS events; cylinders are filtered up their side only;
            the floor's checkerboard over the box, aligned with its squares, around the
            pixel's footprint on the floor). The dark cap and the walls' edges are
            point-sampled either way.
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
    shading: Shading = field(default_factory=Shading)
    texture_filter: str = "point"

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
        if not isinstance(self.shading, Shading):
            raise TypeError(f"shading must be a Shading, got {type(self.shading).__name__}")
        if self.texture_filter not in TEXTURE_FILTERS:
            raise ValueError(f"texture_filter must be one of {TEXTURE_FILTERS}, got "
                             f"{self.texture_filter!r}")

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
        sh = p.shading
        f = p.focal
        self.col_slope = -(np.arange(p.width) + 0.5 - p.width / 2) / f     # a_u (left +)
        self.row_slope = -(np.arange(p.height) + 0.5 - p.height / 2) / f   # b_v (up +)
        self.last_depth: np.ndarray | None = None
        self._light = np.array([math.cos(sh.light_azimuth), math.sin(sh.light_azimuth)])
        # floor rows (below the horizon, nearer than max_depth): depth and shading per row
        with np.errstate(divide="ignore"):
            fz = np.where(self.row_slope < 0, p.mount_height / -self.row_slope, np.inf)
        rows = np.nonzero(fz <= p.max_depth)[0]
        self._floor_row0 = int(rows[0]) if len(rows) else p.height
        self._floor_zc = fz[self._floor_row0:, None]
        fade = np.exp(-self._floor_zc / (sh.floor_haze_depth * p.max_depth))
        self._floor_base = FLOOR_COLORS[0] * fade + sh.floor_haze * (1 - fade)
        self._floor_amp = (FLOOR_COLORS[1] - FLOOR_COLORS[0]) * fade
        self._floor_tint = np.array(sh.floor_tint)
        # the depths of each floor row's edges (its footprint on the floor: far edge inf where
        # the row's top edge reaches the horizon), and whether the floor's checkerboard is
        # area-sampled (only where it is drawn at all: a plain floor is the same either way)
        r = np.arange(self._floor_row0, p.height)
        with np.errstate(divide="ignore"):
            top, bot = -(r - p.height / 2) / f, -(r + 1 - p.height / 2) / f
            self._floor_far = np.where(top < 0, p.mount_height / -top, np.inf)
            self._floor_near = p.mount_height / -bot
        self._floor_area = p.texture_filter == "area" and bool(np.any(self._floor_amp != 0))
        self._ball_light = np.array(sh.ball_light)
        # for the compiled kernels (snakelab.sim2d._render): per-row floor terms, buffers
        self._floor_z = np.ascontiguousarray(self._floor_zc[:, 0])
        self._floor_base_r = np.ascontiguousarray(self._floor_base[:, 0])
        self._floor_amp_r = np.ascontiguousarray(self._floor_amp[:, 0])
        self._sky = np.array(SKY_COLOR)
        L = p.max_layers
        self._layer_buffers = (np.empty((p.width, L)), np.empty((p.width, L)),
                               np.empty((p.width, L), np.int64), np.empty(p.width, np.int64))
        self._empty, self._empty2 = np.empty(0), np.empty((0, 0), np.float32)
        self._empty3, self._empty_fog = np.empty((0, 3)), np.empty((0, 0))
        self._empty_img = np.empty((0, 0, 3), np.float32)
        self._empty_seg = np.empty((0, 4))
        self._half_px = 0.5 / f
        self._label = self._layer = None
        # the kernels do the numpy code's arithmetic in float64: exact for parameters that are
        # Python (or numpy float64) numbers; others (numpy float32, …) round differently in
        # numpy's promotion rules, and their frames are rendered with the numpy code
        self._compiled = all(type(v) in (int, float, np.float64) for v in (
            p.mount_height, p.max_depth, p.stripe, p.cap, sh.fog_floor, sh.fog_distance,
            sh.texture_low, sh.texture_step, sh.cap_brightness))
        self._ball_compiled = (all(type(v) in (int, float, np.float64) for v in (
            p.mount_height, sh.ball_ambient, sh.ball_diffuse))
            and self._ball_light.dtype == np.float64 and self._ball_light.shape == (3,))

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
        check.instance("world", world, World)
        return self._render(world.geometry(), world.target_state(), self.optical_centre(pose))

    def _render(self, g: Geometry, target, cam) -> np.ndarray:
        cx, cy, yaw = cam
        c, s = math.cos(yaw), math.sin(yaw)
        frame = self._render_compiled(g, cam) if _kernels.FAST else None
        img, depth = frame[:2] if frame is not None else self._render_numpy(g, cam)
        if target is not None:
            self._ball(img, depth, target, cx, cy, c, s)
        self.last_depth = depth
        return img

    def _render_compiled(self, g: Geometry, cam, lum: bool = False):
        """The frame from the compiled kernels (:mod:`snakelab.sim2d._render`): (img float32
        (H, W, 3), depth (H, W), ``None``), without the ball, or with ``lum`` (``None``, depth,
        the luminance float32 (H, W)); or
        ``None`` when the kernels do not cover the parameters (not Python numbers) or the frame
        (two hits at the same depth), and the numpy code renders it."""
        if not self._compiled:
            return None
        p = self.params
        sh = p.shading
        H, W = p.height, p.width
        cx, cy, dx, dy = self._rays(cam)
        zl, sl, il, cnt = self._layer_buffers
        n = 0
        if len(g.circles):
            # the cylinders' hits, texture and shade as the numpy code computes them
            shape = (len(dx), len(g.circles))
            ct, ya, xa = np.empty(shape), np.empty(shape), np.empty(shape)
            _kernels.circle_hits(float(cx), float(cy), dx, dy, g.circles, ct, ya, xa)
            ang = np.arctan2(ya, xa)
            ctex = ang * g.circles[:, 2]
            cshade = (sh.cylinder_ambient
                      + sh.cylinder_diffuse * np.abs(np.cos(ang - sh.light_azimuth)))
            ch, cc = g.circle_height, g.circle_color
        else:
            ct = ctex = cshade = self._empty_fog
            ch, cc = self._empty, self._empty3
        if len(g.segments) or len(g.circles):
            if _kernels.segment_layers(cx, cy, dx, dy, g.segments, ct, float(p.max_depth),
                                       zl, sl, il, cnt):
                return None                             # a tie: the numpy order decides
            n = int(min(p.max_layers, cnt.max()))
        if n > 0:
            # the fog's exp in numpy, on a (W, n) array like the numpy code's
            fog = np.empty((W, n))
            _kernels.fog_exponent(zl, float(sh.fog_distance), fog)
            np.exp(fog, out=fog)
            seg_len, seg_shade = self._seg_len(g), self._seg_shade(g)
            seg_h, seg_c = g.segment_height, g.segment_color
        else:
            seg_len = seg_shade = seg_h = self._empty
            fog, seg_c = self._empty_fog, self._empty3
        img = self._empty_img if lum else np.empty((H, W, 3), np.float32)
        depth = np.empty((H, W))
        out = np.empty((H, W), np.float32) if lum else self._empty2
        label, layer = self._scratch(n)
        area, hlx, hly = self._area_terms(cam)
        _kernels.fill_frame(cx, cy, dx, dy, self.row_slope, n, zl, sl, il, fog,
                            float(sh.fog_floor), seg_len, seg_shade, seg_h, seg_c, ctex, cshade,
                            ch, cc, float(p.focal), float(p.mount_height),
                            1 / p.stripe, float(p.cap), float(sh.texture_low),
                            float(sh.texture_step), float(sh.cap_brightness), self._floor_row0,
                            self._floor_z, self._floor_base_r, self._floor_amp_r,
                            self._floor_tint, self._sky, label, layer, img, not lum, depth,
                            out, lum, area, g.segments if len(g.segments) else self._empty_seg,
                            hlx, hly, self._half_px, self._floor_area, self._floor_near,
                            self._floor_far)
        return (None if lum else img), depth, (out if lum else None)

    def _area_terms(self, cam) -> tuple[bool, float, float]:
        """Whether the texture is area-sampled (and a texture is drawn at all: a plain wall,
        ``texture_step = 0``, is the same either way), and half a column's step of the ray
        direction, (hlx, hly) = left unit vector / (2·focal)."""
        area = self.params.texture_filter == "area" and self.params.shading.texture_step != 0.0
        yaw = cam[2]
        return area, -math.sin(yaw) * self._half_px, math.cos(yaw) * self._half_px

    def _scratch(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """The kernels' scratch arrays: a row label per pixel, 6 numbers per wall layer."""
        p = self.params
        if self._label is None:
            self._label = np.empty((p.height, p.width), np.int32)
            self._layer = np.empty((p.width, p.max_layers, 6))
        return self._label, self._layer

    def _rays(self, cam) -> tuple[float, float, np.ndarray, np.ndarray]:
        """The camera's position and every column's ray direction, forward + a·left ((W,) each,
        not normalised), for a camera pose (x, y, yaw)."""
        cx, cy, yaw = cam
        c, s = math.cos(yaw), math.sin(yaw)
        a = self.col_slope
        return cx, cy, c - s * a, s + c * a

    def _render_numpy(self, g: Geometry, cam) -> tuple[np.ndarray, np.ndarray]:
        """The reference renderer (numpy): img float32 (H, W, 3) and depth, without the ball."""
        p = self.params
        sh = p.shading
        H, W = p.height, p.width
        cx, cy, dx, dy = self._rays(cam)
        img, depth = self._floor(cx, cy, dx, dy, cam)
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
            shade.append(sh.cylinder_ambient
                         + sh.cylinder_diffuse * np.abs(np.cos(ang - sh.light_azimuth)))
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
                fog = sh.fog_floor + (1.0 - sh.fog_floor) * np.exp(-zz / sh.fog_distance)
                lcol = (CO[idx] * (SH[cols, idx] * fog)[..., None]).reshape(-1, 3)
                ltex = TEX[cols, idx].ravel()
                area, hlx, hly = self._area_terms(cam)
                if area:
                    ltex = self._layer_means(g, cx, cy, dx, dy, hlx, hly, idx, fin,
                                             TEX[cols, idx]).ravel()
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
                if area:
                    inv = 1 / st
                    hv = h * inv
                    dv = z * self._half_px * inv
                    mx = ltex[lin]
                    my = _square_mean(hv - dv, hv + dv)
                    checks = mx + my - 2.0 * mx * my
                else:
                    checks = (np.floor(ltex[lin] * (1 / st)) + np.floor(h * (1 / st))) % 2
                pattern = checks * sh.texture_step + sh.texture_low
                pattern = np.where(h > hk.ravel()[lin] - p.cap, sh.cap_brightness, pattern)
                wall = lcol[lin] * pattern[..., None]
                img = np.where(hit[..., None], wall, img)
                depth = np.where(hit, z, depth)
        return img.astype(np.float32), depth

    def _layer_means(self, g: Geometry, cx, cy, dx, dy, hlx, hly, idx, fin, tex) -> np.ndarray:
        """(W, n) the mean of the texture's square wave along each layer over its column's
        footprint (area sampling; the compiled ``_segment_mean``'s arithmetic): between the
        column's edge rays for a segment, the square at the centre for a cylinder (``tex``:
        the layers' texture coordinates, m)."""
        p = self.params
        inv = 1 / p.stripe
        K = len(g.segments)
        out = np.full(idx.shape, 0.5)
        segs = fin & (idx < K)
        if K:
            w_, j_ = np.nonzero(segs)
            k = idx[w_, j_]
            seg = g.segments[k]
            px, py = seg[:, 0], seg[:, 1]
            ex, ey = seg[:, 2] - px, seg[:, 3] - py
            wx, wy = px - cx, py - cy
            dxw, dyw = dx[w_], dy[w_]
            dxa, dya, dxb, dyb = dxw - hlx, dyw - hly, dxw + hlx, dyw + hly
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                ia = 1.0 / (dxa * ey - dya * ex)
                ib = 1.0 / (dxb * ey - dyb * ex)
                ta = (wx * ey - wy * ex) * ia
                tb = (wx * ey - wy * ex) * ib
                length = self._seg_len(g)[k]
                ua = (wx * dya - wy * dxa) * ia * length * inv
                ub = (wx * dyb - wy * dxb) * ib * length * inv
                lo, hi = np.minimum(ua, ub), np.maximum(ua, ub)
                ok = (ta > 0) & (tb > 0) & np.isfinite(lo) & np.isfinite(hi) & (hi - lo <= 64.0)
                out[w_, j_] = np.where(ok, _square_mean(np.where(ok, lo, 0.0),
                                                        np.where(ok, hi, 0.0)), 0.5)
        circ = fin & (idx >= K)
        out[circ] = _mod2(np.floor(tex[circ] * inv))
        return out

    def _seg_len(self, g: Geometry) -> np.ndarray:
        if getattr(self, "_cache_g", None) is not g:
            sh = self.params.shading
            seg = g.segments
            ex, ey = seg[:, 2] - seg[:, 0], seg[:, 3] - seg[:, 1]
            ln = np.hypot(ex, ey)
            self._cache_len = ln
            self._cache_shade = sh.wall_ambient + sh.wall_diffuse * np.abs(
                ex * self._light[1] - ey * self._light[0]) / ln
            self._cache_g = g
        return self._cache_len

    def _seg_shade(self, g: Geometry) -> np.ndarray:
        self._seg_len(g)
        return self._cache_shade

    def _floor(self, cx, cy, dx, dy, cam) -> tuple[np.ndarray, np.ndarray]:
        """Sky and floor: image (H, W, 3) float64 and depth (H, W)."""
        p = self.params
        H, W = p.height, p.width
        img = np.empty((H, W, 3))
        img[:] = SKY_COLOR
        depth = np.full((H, W), np.inf)
        r0 = self._floor_row0
        if r0 < H:
            z = self._floor_zc                                         # (r, 1)
            if self._floor_area:
                _, hlx, hly = self._area_terms(cam)
                z0, z1 = self._floor_near[:, None], self._floor_far[:, None]
                mx = _span_mean(cx, z0, z1, dx, hlx)
                my = _span_mean(cy, z0, z1, dy, hly)
                checker = mx + my - 2.0 * mx * my
            else:
                checker = (np.floor(cx + z * dx) + np.floor(cy + z * dy)) % 2
            lum = self._floor_base + self._floor_amp * checker
            img[r0:] = lum[..., None] * self._floor_tint
            depth[r0:] = z
        return img, depth

    def _ball(self, img, depth, target, cx, cy, c, s) -> None:
        p = self.params
        sh = p.shading
        (bx, by), r, bz, color = target
        rx, ry = bx - cx, by - cy
        P = np.array([c * rx + s * ry, -s * rx + c * ry, bz - p.mount_height])  # fwd, left, up
        pp = P @ P
        if P[0] <= r:
            if P[0] <= -r or pp <= r * r:
                return                                                 # behind, or camera inside
            u0, u1, v0, v1 = 0, p.width, 0, p.height
        else:
            # bounding box of the sphere's image (angular radius asin(r/|P|), with a margin)
            f = p.focal
            half = r / math.sqrt(max(pp - r * r, 1e-12)) * 1.2
            zc = P[0]
            au, bv = P[1] / zc, P[2] / zc
            ext = half * (1 + au * au + bv * bv) ** 0.5 * (1 + half)
            u0 = max(0, int(math.floor(p.width / 2 - f * (au + ext))))
            u1 = min(p.width, int(math.ceil(p.width / 2 - f * (au - ext))) + 1)
            v0 = max(0, int(math.floor(p.height / 2 - f * (bv + ext))))
            v1 = min(p.height, int(math.ceil(p.height / 2 - f * (bv - ext))) + 1)
            if u0 >= u1 or v0 >= v1:
                return
        if _kernels.FAST and self._ball_compiled and type(r) is float:
            _kernels.ball(float(P[0]), float(P[1]), float(P[2]), float(pp - r * r), r,
                          self.col_slope, self.row_slope, u0, u1, v0, v1, self._ball_light,
                          np.asarray(color, np.float32), float(sh.ball_ambient),
                          float(sh.ball_diffuse), img, depth)
            return
        A = self.col_slope[None, u0:u1]
        B = self.row_slope[v0:v1, None]
        dd = 1.0 + A * A + B * B
        dp = P[0] + A * P[1] + B * P[2]
        disc = dp * dp - dd * (pp - r * r)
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
        # outward normal at the hit point, Lambert shading by the ball's light
        n = np.stack([tv - P[0], tv * A[0, uu] - P[1], tv * B[vv, 0] - P[2]], axis=1) / r
        lam = np.clip(n @ self._ball_light, 0.0, 1.0)
        img[v0 + vv, u0 + uu] = np.asarray(color, np.float32) * (
            sh.ball_ambient + sh.ball_diffuse * lam)[:, None]
        depth[v0 + vv, u0 + uu] = tv


def _mod2(x):
    """x % 2 for whole numbers x, as the compiled kernels compute it (exact)."""
    return x - 2.0 * np.floor(x * 0.5)


def _square_mean(a, b):
    """The mean of the 0/1 square wave floor(x) mod 2 over [a, b] (arrays, a ≤ b; its value
    at the midpoint for an empty interval): the compiled ``_square_mean``'s arithmetic."""
    def integral(x):
        fl = np.floor(x * 0.5)
        return fl + np.maximum(0.0, x - 2.0 * fl - 1.0)

    a, b = np.asarray(a, float), np.asarray(b, float)
    width = b - a
    with np.errstate(divide="ignore", invalid="ignore"):
        mean = (integral(b) - integral(a)) / width
    return np.where(width < 1e-12, _mod2(np.floor(0.5 * (a + b))), mean)


def _span_mean(c, z0, z1, d, hl):
    """The compiled ``_span_mean``'s arithmetic on arrays: the mean of the square wave over
    the range of c + z·(d ± hl), z ∈ {z0, z1}; 0.5 where it is not finite or spans more than
    64 squares."""
    with np.errstate(invalid="ignore"):
        a = (c + z0 * (d - hl), c + z0 * (d + hl), c + z1 * (d - hl), c + z1 * (d + hl))
        lo = np.minimum(np.minimum(a[0], a[1]), np.minimum(a[2], a[3]))
        hi = np.maximum(np.maximum(a[0], a[1]), np.maximum(a[2], a[3]))
        ok = np.isfinite(a[0]) & np.isfinite(a[1]) & np.isfinite(a[2]) & np.isfinite(a[3])
        ok &= hi - lo <= 64.0
    return np.where(ok, _square_mean(np.where(ok, lo, 0.0), np.where(ok, hi, 0.0)), 0.5)


_FLOAT32_MAX = float(np.finfo(np.float32).max)


def _rgb(img) -> np.ndarray:
    """``img`` as an array of numbers of shape (…, 3), else a clear error (cheap: no copy)."""
    a = np.asarray(img)
    if a.dtype.kind not in "fiub":
        raise TypeError(f"img must be an RGB image of numbers, got {type(img).__name__} "
                        f"of dtype {a.dtype}")
    if a.ndim < 3 or a.shape[-1] != 3:
        raise ValueError(f"img must have shape (H, W, 3), got shape {a.shape}")
    return a


def luminance(img) -> np.ndarray:
    """ITU-R BT.601 luminance of an (H, W, 3) RGB image: 0.299 R + 0.587 G + 0.114 B."""
    img = _rgb(img)
    return img[..., 0] * 0.299 + img[..., 1] * 0.587 + img[..., 2] * 0.114


def red_mask(img, threshold: float = 0.5) -> np.ndarray:
    """Pixels that belong to the red target: R > threshold and R > 2·max(G, B)."""
    img = _rgb(img)
    threshold = check.real("threshold", threshold)
    if (_kernels.FAST and img.dtype == np.float32 and img.ndim == 3 and img.flags.c_contiguous
            and abs(threshold) <= _FLOAT32_MAX):
        out = np.empty(img.shape[:2], dtype=bool)       # the camera's frames: one compiled pass
        _kernels.red_mask(img, float(np.float32(threshold)), out)
        return out
    return (img[..., 0] > threshold) & (img[..., 0] > 2 * np.maximum(img[..., 1], img[..., 2]))
