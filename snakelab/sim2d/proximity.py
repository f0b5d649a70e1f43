"""Proximity sensors on the head of the planar snake (thesis §6.4, Fig. 6.12, Table A.4).

Each sensor casts one ray from a point on the head module (:func:`~snakelab.sim2d.rays.cast_rays`)
and reads the distance to the nearest wall or obstacle, within [0.1, 1] m (Table A.4). A ray
that hits nothing within ``max_range`` reads ``max_range`` (the convention of the thesis's
Algorithm 1 for invalid readings); a hit closer than ``min_range`` reads ``min_range``. The
sensors see walls and obstacles (not the ball, unless ``see_target``), ignoring heights.

The readings are distances; turning them into spikes is encoding
(:class:`snakelab.coding.ProximityEncoder`). Units: m, rad; pose = (x, y, yaw) of the head.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from snakelab import _validate as check
from snakelab.sim2d.rays import _pose, cast_rays
from snakelab.sim2d.world import World

__all__ = ["ProximitySensorParams", "ProximitySensors"]


def _default_mounts():
    # head module 0.35 m × 0.10 m: two sensors on each side (front and rear quarter), one at the nose
    return ((0.0875, 0.05), (-0.0875, 0.05), (0.175, 0.0), (0.0875, -0.05), (-0.0875, -0.05))


#: the default sensor names (with other mounts and no names, the sensors are s0, s1, …)
_DEFAULT_NAMES = ("left_front", "left_rear", "forward", "right_front", "right_rear")


@dataclass(frozen=True)
class ProximitySensorParams:
    """Proximity sensors on the head (thesis Fig. 6.12, Table A.4).

    Defaults: 2 on the left side, 1 forward, 2 on the right side, in that order; side sensors
    look 45° (front) and 90° (rear) off the heading. The angles are our reading of Fig. 6.12.
    (Called ``ProximityParams`` before 0.2.0; the encoder's parameters are
    :class:`snakelab.coding.ProximityEncoderParams`.)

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
    names: tuple = _DEFAULT_NAMES

    def __post_init__(self) -> None:
        m = check.array("mounts", self.mounts, shape=(None, 2))
        a = check.array("angles", self.angles, shape=(len(m),))
        if len(m) == 0:
            raise ValueError("at least one proximity sensor is needed")
        object.__setattr__(self, "mounts", tuple(map(tuple, m.tolist())))
        object.__setattr__(self, "angles", tuple(a.tolist()))
        lo = check.real("min_range", self.min_range, 0.0, 1e3, unit="m")
        check.real("max_range", self.max_range, lo, 1e3, lo_open=True, unit="m")
        if not isinstance(self.see_target, (bool, np.bool_)):      # "no" read as True
            raise TypeError(f"see_target must be a bool, got {self.see_target!r}")
        object.__setattr__(self, "see_target", bool(self.see_target))
        if isinstance(self.names, str) or not all(isinstance(n, str) for n in self.names):
            raise TypeError(f"names must be a tuple of str, one per sensor, got {self.names!r}")
        if tuple(self.names) == _DEFAULT_NAMES and len(m) != len(_DEFAULT_NAMES):
            object.__setattr__(self, "names", tuple(f"s{i}" for i in range(len(m))))
        elif len(self.names) != len(m):
            raise ValueError(f"names must name each of the {len(m)} sensors, got "
                             f"{len(self.names)}: {tuple(self.names)!r}")
        object.__setattr__(self, "names", tuple(self.names))

    @property
    def n_sensors(self) -> int:
        """Number of proximity sensors (one per mount)."""
        return len(self.mounts)


def _inside_obstacles(geometry, points: np.ndarray, extra=None) -> np.ndarray:
    """(n,) whether each point lies inside one of the geometry's cylinders or boxes (or the
    ``extra`` circles (cx, cy, r)); walls have no inside."""
    pts = np.asarray(points, dtype=float)
    circles = geometry.circles
    if extra is not None:
        circles = np.vstack([circles.reshape(-1, 3), np.asarray(extra, dtype=float)])
    gap = pts[:, None, :] - circles[None, :, :2]
    inside = (np.hypot(gap[..., 0], gap[..., 1]) < circles[None, :, 2]).any(axis=1)
    b = geometry.boxes
    if len(b):
        c, s = np.cos(b[:, 4]), np.sin(b[:, 4])
        rel = pts[:, None, :] - b[None, :, :2]
        along = rel[..., 0] * c + rel[..., 1] * s
        across = rel[..., 1] * c - rel[..., 0] * s
        inside |= ((np.abs(along) < b[:, 2]) & (np.abs(across) < b[:, 3])).any(axis=1)
    return inside


class ProximitySensors:
    """Ray-cast proximity sensors; :meth:`read` gives distances in [min_range, max_range] m."""

    def __init__(self, params: ProximitySensorParams | None = None) -> None:
        self.params = check.instance("params", params or ProximitySensorParams(),
                                     ProximitySensorParams)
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
        check.instance("world", world, World)
        p = self.params
        o, ang = self.rays(pose)
        extra = None
        if p.see_target and world.target is not None:
            xy, r, _, _ = world.target_state()
            extra = [[xy[0], xy[1], r]]
        geometry = world.geometry()
        d, _ = cast_rays(geometry, o, ang, p.max_range, extra)
        d = np.where(np.isfinite(d), d, p.max_range)
        # a sensor whose mount lies inside an obstacle (a head pressed into it) touches it: its
        # ray met the obstacle's far side from within and read that distance (found by a probe)
        inside = _inside_obstacles(geometry, o, extra)
        if inside.any():
            d = np.where(inside, p.min_range, d)
        return np.clip(d, p.min_range, p.max_range)

    def detected(self, readings) -> np.ndarray:
        """Which readings saw something (reading < max_range)."""
        return np.asarray(readings) < self.params.max_range
