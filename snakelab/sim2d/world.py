"""Worlds for the planar snake: walls, obstacles, a moving target ball and contacts (thesis ch. 6).

A :class:`World` holds the static scene of the autonomous tasks of thesis ch. 6:

- **walls** — polylines (a single segment is a two-point polyline) with a height;
- **obstacles** — upright cylinders and boxes with a height;
- a red **target ball** (radius, centre height) that moves along a path of time.

Walls and obstacles are added to a ``pymunk.Space`` as static shapes, so a :class:`Snake2D`
built inside the world (:meth:`World.add_snake`) bumps into them. Every contact between a snake
module and a scene object is reported through ``space.on_collision`` (pymunk ≥ 7) as a
:class:`Contact` (time, module index, object id, begin/separate). The ball is not a physical
body: in the thesis the robot chases it and never touches it.

The sensors (:mod:`~snakelab.sim2d.rays`, :mod:`~snakelab.sim2d.camera`,
:mod:`~snakelab.sim2d.proximity`, :mod:`~snakelab.sim2d.dvs`) see the world through
:meth:`World.geometry`, the scene flattened into numpy arrays (segments and circles with
heights and colours), and :meth:`World.target_state`. For the sensors, walls are thin (their
centre line); for the physics they have ``thickness``.

The ball follows any callable of time; the target tracks of the tasks (thesis eq. 6.1,
Fig. 6.4) are task content and live in :mod:`snakelab.tasks.tracks`.

Units: m, s, rad. Heights are above the floor (z = 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import pymunk

from snakelab import _validate as check
from snakelab.sim2d.snake import Snake2D, SnakeParams

__all__ = ["Box", "Contact", "Cylinder", "Geometry", "OBJECT_COLLISION_TYPE", "SNAKE_COLLISION_TYPE",
           "TargetBall", "Wall", "World"]

#: pymunk collision types used by worlds (snake modules and scene objects).
SNAKE_COLLISION_TYPE = 1
OBJECT_COLLISION_TYPE = 2

WALL_COLOR = (0.72, 0.72, 0.78)
OBSTACLE_COLOR = (0.25, 0.45, 0.80)
TARGET_COLOR = (0.90, 0.05, 0.05)


def _color(name: str, value) -> tuple[float, float, float]:
    c = check.array(name, value, shape=(3,))
    if np.any(c < 0) or np.any(c > 1):
        raise ValueError(f"{name} must be an RGB triple in [0, 1], got {value!r}")
    return tuple(float(v) for v in c)


# --------------------------------------------------------------------------------------------
# scene objects
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Wall:
    """A wall along a polyline.

    Attributes:
        points: ((x, y), ...) m, at least 2 vertices.
        height: m above the floor.
        thickness: m, for the physics (sensors see the centre line).
        color: RGB in [0, 1].
        closed: join the last vertex back to the first.
    """

    points: tuple
    height: float = 1.0
    thickness: float = 0.05
    color: tuple = WALL_COLOR
    closed: bool = False

    def __post_init__(self) -> None:
        p = check.array("points", self.points, shape=(None, 2))
        if len(p) < 2:
            raise ValueError(f"a wall needs at least 2 points, got {len(p)}")
        if np.any(np.linalg.norm(np.diff(p, axis=0), axis=1) <= 0):
            raise ValueError("wall points must not repeat consecutively")
        if not isinstance(self.closed, (bool, np.bool_)):
            raise TypeError(f"closed must be a bool, got {self.closed!r}")
        if self.closed and np.array_equal(p[0], p[-1]):
            raise ValueError(f"a closed wall must not repeat its first point at the end (closed "
                             f"joins the last vertex to the first), got {tuple(p[0].tolist())!r} at both "
                             f"ends")
        object.__setattr__(self, "closed", bool(self.closed))
        object.__setattr__(self, "points", tuple(map(tuple, p.tolist())))
        check.real("height", self.height, 0.0, 100.0, lo_open=True, unit="m")
        check.real("thickness", self.thickness, 0.0, 10.0, lo_open=True, unit="m")
        object.__setattr__(self, "color", _color("color", self.color))

    def segments(self) -> np.ndarray:
        """(S, 4) segments (x0, y0, x1, y1), m."""
        p = np.asarray(self.points)
        if self.closed:
            p = np.vstack([p, p[:1]])
        return np.hstack([p[:-1], p[1:]])


@dataclass(frozen=True)
class Cylinder:
    """An upright cylinder obstacle: centre (m), radius (m), height (m), colour."""

    center: tuple
    radius: float = 0.3
    height: float = 1.0
    color: tuple = OBSTACLE_COLOR

    def __post_init__(self) -> None:
        c = check.array("center", self.center, shape=(2,))
        object.__setattr__(self, "center", (float(c[0]), float(c[1])))
        check.real("radius", self.radius, 0.0, 100.0, lo_open=True, unit="m")
        check.real("height", self.height, 0.0, 100.0, lo_open=True, unit="m")
        object.__setattr__(self, "color", _color("color", self.color))


@dataclass(frozen=True)
class Box:
    """An upright box obstacle: centre (m), size (length along ``yaw``, width) m, yaw, height."""

    center: tuple
    size: tuple = (0.5, 0.5)
    yaw: float = 0.0
    height: float = 1.0
    color: tuple = OBSTACLE_COLOR

    def __post_init__(self) -> None:
        c = check.array("center", self.center, shape=(2,))
        object.__setattr__(self, "center", (float(c[0]), float(c[1])))
        s = check.array("size", self.size, shape=(2,))
        if np.any(s <= 0):
            raise ValueError(f"size must be positive (m), got {self.size!r}")
        object.__setattr__(self, "size", (float(s[0]), float(s[1])))
        check.real("yaw", self.yaw, unit="rad")
        check.real("height", self.height, 0.0, 100.0, lo_open=True, unit="m")
        object.__setattr__(self, "color", _color("color", self.color))

    def corners(self) -> np.ndarray:
        """(4, 2) corners, counter-clockwise, m."""
        hl, hw = self.size[0] / 2, self.size[1] / 2
        local = np.array([[hl, hw], [-hl, hw], [-hl, -hw], [hl, -hw]])
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return local @ np.array([[c, s], [-s, c]]) + np.asarray(self.center)


@dataclass(frozen=True)
class TargetBall:
    """The red target ball.

    Attributes:
        path: callable t (s) → (x, y) m; ``None`` keeps the ball at ``start``.
        radius: m.
        height: m, height of the ball's centre above the floor.
        color: RGB in [0, 1].
        start: (x, y) m, position when there is no path.
    """

    path: Callable | None = None
    radius: float = 0.2
    height: float = 0.2
    color: tuple = TARGET_COLOR
    start: tuple = (0.0, 0.0)

    def __post_init__(self) -> None:
        if self.path is not None and not callable(self.path):
            raise TypeError(f"path must be callable t -> (x, y), got {self.path!r}")
        check.real("radius", self.radius, 0.0, 100.0, lo_open=True, unit="m")
        check.real("height", self.height, 0.0, 100.0, unit="m")
        object.__setattr__(self, "color", _color("color", self.color))
        s = check.array("start", self.start, shape=(2,))
        object.__setattr__(self, "start", (float(s[0]), float(s[1])))

    def position(self, t: float) -> np.ndarray:
        """(x, y) m at time t (s)."""
        if self.path is None:
            return np.asarray(self.start, dtype=float)
        xy = np.asarray(self.path(float(t)), dtype=float)
        if xy.size != 2:
            raise ValueError(f"path(t) must return (x, y), m: got shape {xy.shape} at t = {t!r} s")
        if not np.all(np.isfinite(xy)):        # a NaN ball crashed the camera deep inside
            raise ValueError(f"path(t) must return a finite (x, y), m: got {xy.tolist()} at "
                             f"t = {t!r} s")
        return xy.reshape(2)


def sample_path(path: Callable, times) -> np.ndarray:
    """(T, 2) positions of ``path`` (t -> (x, y), m) at ``times`` (s): one vectorised call when
    the path takes an array of times, else one call per time (a path written for a scalar t,
    as :meth:`World.set_target` documents, is valid too)."""
    t = np.asarray(times, dtype=float)
    try:
        xy = np.asarray(path(t), dtype=float)
    except (TypeError, ValueError):
        xy = None
    if xy is None or xy.shape != (t.size, 2):
        xy = np.array([np.asarray(path(float(ti)), dtype=float).reshape(2) for ti in t])
    return xy.reshape(t.size, 2)


@dataclass(frozen=True)
class Contact:
    """A contact event between a snake module and a scene object.

    Attributes:
        t: s, simulation time at the end of the physics step in which it happened.
        module: index of the snake module (0 = head).
        object_id: index into :attr:`World.objects`.
        kind: ``"begin"`` or ``"separate"``.
    """

    t: float
    module: int
    object_id: int
    kind: str


@dataclass(frozen=True)
class Geometry:
    """The scene flattened for the sensors (all float arrays).

    Attributes:
        segments: (S, 4) wall/box segments (x0, y0, x1, y1), m.
        segment_height: (S,) m.
        segment_color: (S, 3) RGB.
        segment_object: (S,) object id.
        circles: (C, 3) cylinders (cx, cy, r), m.
        circle_height: (C,) m.
        circle_color: (C, 3) RGB.
        circle_object: (C,) object id.
        boxes: (B, 5) boxes (cx, cy, half length, half width, yaw), m and rad: their outlines
            are among the segments; this is their inside (a proximity mount pressed into one).
    """

    segments: np.ndarray
    segment_height: np.ndarray
    segment_color: np.ndarray
    segment_object: np.ndarray
    circles: np.ndarray
    circle_height: np.ndarray
    circle_color: np.ndarray
    circle_object: np.ndarray
    boxes: np.ndarray = field(default_factory=lambda: np.zeros((0, 5)))


class World:
    """A planar scene: walls, obstacles, a target ball, and optionally a snake in it.

    Args:
        space: the ``pymunk.Space`` to build into (a new one when omitted).
        name: a label for plots.

    Example:
        >>> w = World()
        >>> wall = w.add_wall([(2.0, -1.0), (2.0, 1.0)], height=0.5)
        >>> snake = w.add_snake(head_pose=(0.0, 0.0, 0.0))
        >>> w.geometry().segments.shape
        (1, 4)
    """

    def __init__(self, space: pymunk.Space | None = None, name: str = "world") -> None:
        self.space = space if space is not None else pymunk.Space()
        self.name = name
        self.objects: list = []
        self.shapes: list[list[pymunk.Shape]] = []
        self.target: TargetBall | None = None
        self.snake: Snake2D | None = None
        self.contacts: list[Contact] = []
        self._begins: list[Contact] = []              # the "begin" ones of contacts, in order
        self.touching: set[tuple[int, int]] = set()    # (module, object_id) now in contact
        self.time = 0.0
        self._target_xy = np.zeros(2)
        self._target_at: tuple | None = None          # (time, ball) _target_xy belongs to
        self._geometry: Geometry | None = None
        self.space.on_collision(SNAKE_COLLISION_TYPE, OBJECT_COLLISION_TYPE,
                                begin=self._on_begin, separate=self._on_separate)
        self.extras: dict = {}                        # scene-specific data (e.g. the maze)

    # -- building ----------------------------------------------------------------------------
    def _add(self, obj, shapes: list[pymunk.Shape]) -> int:
        oid = len(self.objects)
        for s in shapes:
            s.collision_type = OBJECT_COLLISION_TYPE
            s.object_id = oid
            s.friction = 0.5
        self.space.add(*shapes)
        self.objects.append(obj)
        self.shapes.append(shapes)
        self._geometry = None
        return oid

    def add_wall(self, points, height: float = 1.0, thickness: float = 0.05,
                 color=WALL_COLOR, closed: bool = False) -> int:
        """Add a wall along a polyline (see :class:`Wall`); returns its object id."""
        wall = Wall(tuple(map(tuple, np.asarray(points, dtype=float).tolist())), height,
                    thickness, color, closed)
        body = self.space.static_body
        shapes = [pymunk.Segment(body, tuple(s[:2]), tuple(s[2:]), thickness / 2)
                  for s in wall.segments()]
        return self._add(wall, shapes)

    def add_cylinder(self, center, radius: float = 0.3, height: float = 1.0,
                     color=OBSTACLE_COLOR) -> int:
        """Add an upright cylinder (see :class:`Cylinder`); returns its object id."""
        cyl = Cylinder(tuple(center), radius, height, color)
        shape = pymunk.Circle(self.space.static_body, cyl.radius, cyl.center)
        return self._add(cyl, [shape])

    def add_box(self, center, size=(0.5, 0.5), yaw: float = 0.0, height: float = 1.0,
                color=OBSTACLE_COLOR) -> int:
        """Add an upright box (see :class:`Box`); returns its object id."""
        box = Box(tuple(center), tuple(size), yaw, height, color)
        shape = pymunk.Poly(self.space.static_body, [tuple(c) for c in box.corners()])
        return self._add(box, [shape])

    def set_target(self, path: Callable | None = None, radius: float = 0.2,
                   height: float | None = None, color=TARGET_COLOR, start=(0.0, 0.0)) -> TargetBall:
        """Put the red ball in the world (centre height defaults to its radius: on the floor)."""
        self.target = TargetBall(path, radius, radius if height is None else height, color,
                                 tuple(start))
        self._target_now()
        return self.target

    def add_snake(self, params: SnakeParams | None = None, head_pose=(0.0, 0.0, 0.0)) -> Snake2D:
        """Build a :class:`Snake2D` in this world's space; its contacts are then reported."""
        if self.snake is not None:
            raise RuntimeError("this world already holds a snake")
        snake = Snake2D(params, head_pose, space=self.space)
        snake.quiet_callbacks = frozenset((self._on_begin, self._on_separate))
        for s in snake.shapes:
            s.collision_type = SNAKE_COLLISION_TYPE
        snake.time = self.time
        self.snake = snake
        return snake

    # -- contacts ----------------------------------------------------------------------------
    def _pair(self, arbiter) -> tuple[int, int]:
        a, b = arbiter.shapes
        if not hasattr(a, "module_index"):
            a, b = b, a
        return int(a.module_index), int(b.object_id)

    def _step_time(self) -> float:
        if self.snake is None:
            return self.time
        return self.snake.time + self.snake.params.dt      # callbacks run inside the step

    def _on_begin(self, arbiter, space, data) -> None:
        m, o = self._pair(arbiter)
        self.touching.add((m, o))
        contact = Contact(self._step_time(), m, o, "begin")
        self.contacts.append(contact)
        self._begins.append(contact)

    def _on_separate(self, arbiter, space, data) -> None:
        m, o = self._pair(arbiter)
        self.touching.discard((m, o))
        self.contacts.append(Contact(self._step_time(), m, o, "separate"))

    def collisions(self, since: float = -math.inf) -> list[Contact]:
        """The ``"begin"`` contacts at time ≥ ``since`` (s)."""
        if since == -math.inf:
            return list(self._begins)
        return [c for c in self._begins if c.t >= since]

    @property
    def in_contact(self) -> bool:
        """Whether any snake module touches any scene object now."""
        return bool(self.touching)

    def clear_contacts(self) -> None:
        """Forget the contact log (the ``touching`` set keeps the live state)."""
        self.contacts.clear()
        self._begins.clear()

    # -- time --------------------------------------------------------------------------------
    def _target_now(self) -> np.ndarray:
        """The ball's position at the world's time (m, (2,), not a copy).

        The ball is not a physical body: its path is a function of time, evaluated when the
        world is asked for it (:meth:`target_state`, :attr:`target_xy`), not at every physics
        step, and remembered until the clock or the ball changes."""
        ball = self.target
        if ball is not None:
            at = self._target_at
            if at is None or at[0] != self.time or at[1] is not ball:
                self._target_xy = ball.position(self.time)
                self._target_at = (self.time, ball)
        return self._target_xy

    def update_target(self, t: float | None = None) -> np.ndarray:
        """Move the ball to its path position at ``t`` (s; default: the world's time)."""
        if t is not None:
            self.time = check.real("t", t, unit="s")
        return self._target_now().copy()

    def step(self, targets, rates=None) -> None:
        """Advance the snake one physics step (``Snake2D.step``) and the clock (and so the
        target) with it."""
        if self.snake is None:
            raise RuntimeError("add a snake first (World.add_snake)")
        self.snake.step(targets, rates)
        self.time = self.snake.time

    def advance(self, dt: float) -> None:
        """Advance the clock (and the target) by ``dt`` seconds without physics."""
        self.update_target(self.time + check.real("dt", dt, 0.0, unit="s"))

    def target_state(self) -> tuple[np.ndarray, float, float, tuple] | None:
        """((x, y), radius, centre height, colour) of the ball now, or ``None`` without one."""
        if self.target is None:
            return None
        return self._target_now().copy(), self.target.radius, self.target.height, self.target.color

    @property
    def target_xy(self) -> np.ndarray | None:
        """m, where the target ball is now (x, y); None in a world without a target."""
        return None if self.target is None else self._target_now().copy()

    # -- sensor view -------------------------------------------------------------------------
    def geometry(self) -> Geometry:
        """The scene as arrays for ray casting (cached until an object is added)."""
        if self._geometry is None:
            segs, sh, sc, so, circ, ch, cc, co = [], [], [], [], [], [], [], []
            boxes = []
            for oid, obj in enumerate(self.objects):
                if isinstance(obj, Box):
                    boxes.append([*obj.center, obj.size[0] / 2, obj.size[1] / 2, obj.yaw])
                if isinstance(obj, Wall | Box):
                    s = obj.segments() if isinstance(obj, Wall) else \
                        np.hstack([obj.corners(), np.roll(obj.corners(), -1, axis=0)])
                    segs.append(s)
                    sh += [obj.height] * len(s)
                    sc += [obj.color] * len(s)
                    so += [oid] * len(s)
                elif isinstance(obj, Cylinder):
                    circ.append([*obj.center, obj.radius])
                    ch.append(obj.height)
                    cc.append(obj.color)
                    co.append(oid)
            self._geometry = Geometry(
                segments=np.vstack(segs) if segs else np.zeros((0, 4)),
                segment_height=np.asarray(sh, float), segment_color=np.asarray(sc, float).reshape(-1, 3),
                segment_object=np.asarray(so, int),
                circles=np.asarray(circ, float).reshape(-1, 3), circle_height=np.asarray(ch, float),
                circle_color=np.asarray(cc, float).reshape(-1, 3), circle_object=np.asarray(co, int),
                boxes=np.asarray(boxes, float).reshape(-1, 5))
        return self._geometry

    def bounds(self, margin: float = 0.5) -> tuple[float, float, float, float]:
        """(xmin, xmax, ymin, ymax) m of all objects (and the target path start)."""
        margin = check.real("margin", margin, 0.0, 1e6, unit="m")
        g = self.geometry()
        pts = [g.segments[:, :2], g.segments[:, 2:]]
        if len(g.circles):
            r = g.circles[:, 2:3]
            pts += [g.circles[:, :2] - r, g.circles[:, :2] + r]
        if self.target is not None:
            pts.append(self._target_now()[None])
        if self.snake is not None:
            pts.append(self.snake.positions)
        p = np.vstack(pts) if pts else np.zeros((1, 2))
        if len(p) == 0:
            p = np.zeros((1, 2))
        return (p[:, 0].min() - margin, p[:, 0].max() + margin,
                p[:, 1].min() - margin, p[:, 1].max() + margin)

    def __repr__(self) -> str:
        return f"World({self.name!r}, {len(self.objects)} objects, " \
               f"target={'yes' if self.target else 'no'}, snake={'yes' if self.snake else 'no'})"
