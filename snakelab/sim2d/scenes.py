"""Worlds for the tasks of thesis ch. 6 that hold geometry only, and a top view of a world.

- :func:`eight_maze` — thesis §6.5: the eight-shaped corridor of 16 straight segments of 10 m
  with 45° turns (left, 6 × right, 2 × left, 6 × right, left), inner and outer walls 5 m apart,
  centre line 160 m; wall height, segment, width and turn angle (180°/k) are parameters.
  ``world.extras["maze"]`` is an :class:`EightMaze` giving the signed distance to the centre
  line and the lap progress;
- geometry helpers for building scenes: :func:`turtle_polyline`, :func:`mirror_y`,
  :func:`add_boundary`.

The scenes with a target to follow (the tracking arena, the training scenes of Fig. 6.13 and
the two rooms of Fig. 6.14) carry a track, which is task content: they live in
:mod:`snakelab.tasks.scenes`.

:func:`draw_world` draws a top view with the snake, the target (and its path), the proximity
rays and the camera's field of view.

Units: m, s, rad.
"""

from __future__ import annotations

import math

import numpy as np

from snakelab import _validate as check
from snakelab._jit import ENGINE
from snakelab._jit import jit as _jit
from snakelab.sim2d.world import World, sample_path

__all__ = ["EightMaze", "add_boundary", "check_maze_walls", "check_walls", "draw_world",
           "eight_maze", "mirror_y", "turtle_polyline"]


def turtle_polyline(start, heading: float, moves) -> np.ndarray:
    """Polyline from a start point and a heading (rad): ``moves`` = [(length m, turn after it
    rad), ...], turtle-graphics style. Returns the (len(moves) + 1, 2) vertices, m.

    Raises:
        ValueError: ``start`` not a finite (x, y), ``heading`` not finite, or a move that is
            not a finite (length, turn) pair.
    """
    pts = [check.array("start", start, shape=(2,))]
    check.real("heading", heading, unit="rad")                  # checked; used as given
    moves = list(moves)
    mv = check.array("moves", moves)
    if mv.size and (mv.ndim != 2 or mv.shape[1] != 2):
        raise ValueError(f"moves must be a sequence of (length m, turn rad) pairs, got shape "
                         f"{mv.shape}")
    h = heading
    for length, turn in moves:
        pts.append(pts[-1] + length * np.array([math.cos(h), math.sin(h)]))
        h += turn
    return np.array(pts)


def mirror_y(points) -> np.ndarray:
    """The points mirrored about the x axis (y -> -y); ``points`` (..., 2), m."""
    p = check.array("points", points).copy()
    if p.ndim < 1 or p.shape[-1] != 2:
        raise ValueError(f"points must have shape (..., 2), got shape {p.shape}")
    p[..., 1] *= -1
    return p


def add_boundary(world: World, path_pts: np.ndarray, margin: float, height: float) -> None:
    """A closed rectangular wall ``margin`` m around the bounding box of ``path_pts`` (P, 2)."""
    check.instance("world", world, World)
    path_pts = check.array("path_pts", path_pts, shape=(None, 2))
    if len(path_pts) == 0:
        raise ValueError("path_pts must hold at least one point, got shape (0, 2)")
    margin = check.real("margin", margin, 0.0, unit="m")
    height = check.real("height", height, 0.0, lo_open=True, unit="m")
    lo = path_pts.min(axis=0) - margin
    hi = path_pts.max(axis=0) + margin
    world.add_wall([(lo[0], lo[1]), (hi[0], lo[1]), (hi[0], hi[1]), (lo[0], hi[1])],
                   height=height, closed=True)


# --------------------------------------------------------------------------------------------
@_jit
def _nearest_one(px, py, a, u, length, arc0):  # pragma: no cover - compiled
    """:meth:`EightMaze._search` for one point (px, py), segment by segment in the numpy
    code's order of operations (the same bits): (distance, sign of the side, arc length)."""
    best = np.inf
    k = 0
    sk = 0.0
    for j in range(a.shape[0]):
        s = (px - a[j, 0]) * u[j, 0] + (py - a[j, 1]) * u[j, 1]
        s = min(max(s, 0.0), length[j])
        d = np.hypot(px - (a[j, 0] + s * u[j, 0]), py - (a[j, 1] + s * u[j, 1]))
        if d < best:                                # the first of equal ones, as argmin
            best, k, sk = d, j, s
    cross = u[k, 0] * (py - a[k, 1]) - u[k, 1] * (px - a[k, 0])
    return best, np.sign(cross), arc0[k] + sk


class EightMaze:
    """Centre line of the eight-shaped maze (thesis §6.5) and distances to it.

    The centre line is a closed polygon of straight segments of ``segment`` m; after each
    segment the heading turns by ``turn`` (45°, the thesis's) in the order left, n × right,
    2 × left, n × right, left with n = 2 + 180°/turn (6 for 45°, Fig. 6.19). Each half (left,
    n × right, left) turns by −180°, so the two halves are the same path rotated by 180° and
    the polygon closes; hence ``turn`` must be 180°/k for an integer k ≥ 2 (90°, 60°, 45°,
    36°, 30°, …; 2k + 8 segments). Signed distance is positive on the left of the forward
    direction of travel, negative on the right.

    Raises:
        ValueError: a segment or width out of range, or a turn that is not 180°/k.
    """

    #: The thesis's turn order (+1 left, −1 right) for 45° turns.
    TURNS = (1, -1, -1, -1, -1, -1, -1, 1, 1, -1, -1, -1, -1, -1, -1, 1)

    @staticmethod
    def turn_order(turn: float = math.pi / 4) -> tuple[int, ...]:
        """The turn order (+1 left, −1 right) for turns of ``turn`` rad (180°/k).

        Raises:
            ValueError: ``turn`` is not 180°/k for an integer k in [2, 180] (within a relative
                10⁻⁶: a float32 45° is 45°).
        """
        t = check.real("turn", turn, math.pi / 180, math.pi / 2, unit="rad")
        k = round(math.pi / t)
        if k < 2 or abs(math.pi / k - t) > 1e-6 * t:
            raise ValueError(f"turn must be 180°/k for an integer k ≥ 2 (90°, 60°, 45°, 36°, "
                             f"30°, …) so that the maze closes, got {turn!r} rad "
                             f"({math.degrees(t):.6g}°); walls around it need k ≥ 4 (45°, 36°, "
                             f"30°, …: at 90° and 60° they cross)")
        half = (1,) + (-1,) * (k + 2) + (1,)
        return half + half

    def __init__(self, segment: float = 10.0, width: float = 5.0,
                 turn: float = math.pi / 4) -> None:
        self.segment = check.real("segment", segment, 1.0, 1e3, unit="m")
        self.width = check.real("width", width, 0.1, self.segment / 1.5, unit="m")
        self.turns = self.turn_order(turn)
        self.turn = math.pi / (len(self.turns) // 2 - 4)     # 180°/k exactly (k from the order)
        th = self.turn
        moves = [(self.segment, t * th) for t in self.turns[1:]] + [(self.segment, 0.0)]
        pts = turtle_polyline((0.0, 0.0), self.turns[0] * th, moves)
        self.vertices = pts[:-1]                  # (n, 2), closed polygon
        self.a = pts[:-1]
        self.b = pts[1:]
        e = self.b - self.a
        self.length_seg = np.hypot(e[:, 0], e[:, 1])
        self.u = e / self.length_seg[:, None]
        self.arc0 = np.concatenate([[0.0], np.cumsum(self.length_seg)[:-1]])

    @property
    def length(self) -> float:
        """m, one lap along the centre line (160 m by default)."""
        return float(self.length_seg.sum())

    def __repr__(self) -> str:
        return (f"EightMaze(segment={self.segment:g} m, width={self.width:g} m, "
                f"turn={math.degrees(self.turn):.6g}°: {len(self.vertices)} segments, centre line "
                f"{self.length:g} m)")

    def walls(self) -> tuple[np.ndarray, np.ndarray]:
        """(n, 2) vertices of the left and the right wall (offset ±width/2, mitred corners)."""
        n_in = np.column_stack([-self.u[:, 1], self.u[:, 0]])          # left normals
        n_prev = np.roll(n_in, 1, axis=0)
        bis = n_in + n_prev
        bis /= np.hypot(bis[:, 0], bis[:, 1])[:, None]
        miter = (self.width / 2) / np.sum(bis * n_in, axis=1)
        return self.a + bis * miter[:, None], self.a - bis * miter[:, None]

    def _nearest(self, xy):
        p = np.asarray(xy, dtype=float)
        if p.size == 2:
            # one point: the task asks for its distance and its progress in turn (one search)
            key = (p.shape, p.tobytes())
            last = getattr(self, "_last", None)
            if last is not None and last[0] == key:
                return last[1]
            if ENGINE == "numba":
                d, sgn, arc = _nearest_one(float(p.flat[0]), float(p.flat[1]), self.a, self.u,
                                           self.length_seg, self.arc0)
                out = np.array([d]), np.array([sgn]), np.array([arc]), p.shape[:-1]
            else:
                out = self._search(p)
            self._last = (key, out)
            return out
        return self._search(p)

    def _search(self, p):
        q = p.reshape(-1, 2)
        rel = q[:, None, :] - self.a[None]                             # (P, 16, 2)
        s = np.clip(np.sum(rel * self.u[None], axis=2), 0.0, self.length_seg[None])
        foot = self.a[None] + s[..., None] * self.u[None]
        d = np.hypot(*(q[:, None, :] - foot).transpose(2, 0, 1))
        k = np.argmin(d, axis=1)
        i = np.arange(len(q))
        r = rel[i, k]
        cross = self.u[k, 0] * r[:, 1] - self.u[k, 1] * r[:, 0]
        return d[i, k], np.sign(cross), self.arc0[k] + s[i, k], p.shape[:-1]

    def signed_distance(self, xy) -> np.ndarray:
        """Signed distance (m) of point(s) (…, 2) to the centre line; + = left of travel."""
        d, sgn, _, shape = self._nearest(xy)
        return (d * np.where(sgn == 0, 1.0, sgn)).reshape(shape)

    def progress(self, xy, direction: int = 1) -> np.ndarray:
        """Lap progress in [0, 1) of the nearest centre-line point; ``direction = −1`` for laps
        driven the other way round (the sign of the signed distance flips with it).

        The origin, progress 0, is vertex 0 of the centre line, the world origin (0, 0): the
        start of segment 0, half a segment behind :meth:`start_pose` (which sits at progress
        segment/2 ÷ length: 1/32 for the thesis's maze in the positive direction, 31/32 in the
        negative one). A lap counted from the start pose (the task unwraps the progress) ends at
        that same point, the finish line of Fig. 6.19, not at progress 0."""
        if direction not in (1, -1) or isinstance(direction, (bool, np.bool_)):
            raise ValueError(f"direction must be +1 or -1, got {direction!r}")
        _, _, arc, shape = self._nearest(xy)
        f = (arc / self.length) % 1.0
        return (f if direction == 1 else (1.0 - f) % 1.0).reshape(shape)

    def start_pose(self, direction: int = 1) -> tuple[float, float, float]:
        """Head pose in the middle of segment 0, facing the direction of travel."""
        if direction not in (1, -1) or isinstance(direction, (bool, np.bool_)):
            raise ValueError(f"direction must be +1 or -1, got {direction!r}")
        m = 0.5 * (self.a[0] + self.b[0])
        yaw = math.atan2(self.u[0, 1], self.u[0, 0]) + (0.0 if direction == 1 else math.pi)
        return float(m[0]), float(m[1]), yaw


def _segments(poly: np.ndarray) -> np.ndarray:
    return np.stack([poly, np.roll(poly, -1, axis=0)], axis=1)          # (n, 2, 2) closed


def _crossings(s: np.ndarray, t: np.ndarray, same: bool) -> list[tuple[int, int]]:
    """Index pairs of segments of s and t that cross (proper crossings; with ``same``, the
    neighbours sharing a vertex are skipped)."""
    a, b = s[:, None, 0], s[:, None, 1]
    c, d = t[None, :, 0], t[None, :, 1]

    def orient(p, q, r):
        return (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0])

    hit = (orient(a, b, c) * orient(a, b, d) < 0) & (orient(c, d, a) * orient(c, d, b) < 0)
    if same:
        n = len(s)
        i, j = np.indices(hit.shape)
        hit &= (np.abs(i - j) > 1) & (np.abs(i - j) != n - 1)
        hit &= i < j
    return [tuple(map(int, k)) for k in np.argwhere(hit)]


def check_walls(left, right) -> None:
    """Check that two closed wall polygons make a corridor: neither crosses itself and they do
    not cross each other.

    Args:
        left, right: (n, 2) vertices of the closed left and right walls, m.

    Raises:
        ValueError: naming the wall and the segments that cross.
    """
    walls = {"left": check.array("left", left, (None, 2)),
             "right": check.array("right", right, (None, 2))}
    for name, w in walls.items():
        if len(w) < 3:
            raise ValueError(f"the {name} wall needs at least 3 vertices, got {len(w)}")
        x = _crossings(_segments(w), _segments(w), same=True)
        if x:
            raise ValueError(f"the {name} wall crosses itself (segments {x[0][0]} and {x[0][1]}): "
                             f"the corridor is too wide for its segments and turns")
    x = _crossings(_segments(walls["left"]), _segments(walls["right"]), same=False)
    if x:
        raise ValueError(f"the left and the right wall intersect (segments {x[0][0]} and "
                         f"{x[0][1]}): this maze has no corridor")


def check_maze_walls(maze: EightMaze) -> None:
    """:func:`check_walls` of ``maze``'s walls, the error naming the width, segment and turn
    that made them and what to change (at 90° or 60° no width helps).

    Raises:
        ValueError: the walls cross.
    """
    try:
        check_walls(*maze.walls())
    except ValueError as exc:                       # say which parameters make no corridor
        k = len(maze.turns) // 2 - 4                # turn = 180°/k: 2k + 8 segments
        hint = ("at 90° the maze's centre line runs over itself and at 60° its two halves "
                "touch, so the walls cross at any width: use turn = 180°/k with k ≥ 4 (45°, "
                "36°, 30°, …)" if k < 4 else
                "use a narrower width, a longer segment or a smaller turn")
        raise ValueError(f"{exc} (width={maze.width!r} m, segment={maze.segment!r} m, turn="
                         f"{math.degrees(maze.turn):.4g}°): {hint}") from exc


def eight_maze(wall_height: float = 2.0, segment: float = 10.0, width: float = 5.0,
               thickness: float = 0.1, turn: float = math.pi / 4) -> World:
    """Thesis §6.5: the eight-shaped maze; ``world.extras["maze"]`` is its :class:`EightMaze`
    (``turn``: the angle between two segments, 180°/k; the thesis's 45° by default)."""
    wall_height = check.real("wall_height", wall_height, 0.0, 100.0, lo_open=True, unit="m")
    thickness = check.real("thickness", thickness, 0.0, lo_open=True, unit="m")
    maze = EightMaze(segment, width, turn)
    check_maze_walls(maze)                          # walls that cross make no corridor
    left, right = maze.walls()
    w = World(name=f"eight maze (walls {wall_height:g} m)")
    w.add_wall(left, height=wall_height, thickness=thickness, closed=True)
    w.add_wall(right, height=wall_height, thickness=thickness, closed=True)
    w.extras.update(maze=maze, start_pose=maze.start_pose(1), path_points=maze.vertices)
    return w


# --------------------------------------------------------------------------------------------
def draw_world(world: World, ax=None, snake=None, proximity=None, camera=None,
               pose=None, path_duration: float | None = -1.0, fov_range: float = 3.0):
    """Top view of a world.

    Args:
        world: the world (walls shaded by height, obstacles, target ball).
        ax: matplotlib axes (new figure when omitted).
        snake: a :class:`~snakelab.sim2d.Snake2D` to draw (default: ``world.snake``).
        proximity: :class:`~snakelab.sim2d.proximity.ProximitySensors` whose rays to draw.
        camera: :class:`~snakelab.sim2d.camera.Camera` whose field of view to draw.
        pose: head pose (x, y, yaw) for the sensors (default: the snake's head).
        path_duration: s of the target path to draw (``None``: no path; the default draws the
            part the scene was built for, ``world.extras["path_points"]``, else 200 s).
        fov_range: m, length of the drawn field-of-view wedge.

    Returns:
        The axes.
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Polygon, Wedge

    from snakelab.sim2d.draw import draw_snake
    from snakelab.sim2d.world import Box, Cylinder, Wall

    check.instance("world", world, World)
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 5))
    hmax = max([getattr(o, "height", 1.0) for o in world.objects] + [1.0])
    for obj in world.objects:
        if isinstance(obj, Wall):
            s = obj.segments()
            lw = 1.0 + 2.5 * obj.height / hmax
            for seg in s:
                ax.plot(seg[[0, 2]], seg[[1, 3]], color="0.25", lw=lw, solid_capstyle="round")
        elif isinstance(obj, Cylinder):
            ax.add_patch(Circle(obj.center, obj.radius, color=obj.color, alpha=0.8))
        elif isinstance(obj, Box):
            ax.add_patch(Polygon(obj.corners(), closed=True, color=obj.color, alpha=0.8))
    if world.target is not None:
        pts = None
        if path_duration is not None and path_duration < 0:
            pts = world.extras.get("path_points")
            path_duration = None if pts is not None else 200.0
        if path_duration and world.target.path is not None:
            pts = sample_path(world.target.path, np.linspace(0.0, path_duration, 600))
        if pts is not None:
            pts = np.asarray(pts)
            ax.plot(pts[:, 0], pts[:, 1], ls="--", color="tab:red", lw=0.8, alpha=0.6,
                    label="target path")
            ax.plot(*pts[0], "o", color="tab:green", ms=5, label="path start")
        xy, r, _, color = world.target_state()
        ax.add_patch(Circle(tuple(xy), r, color=color, zorder=5))
    snake = snake if snake is not None else world.snake
    if snake is not None:
        p = snake.params
        draw_snake(ax, snake.positions, snake.module_yaw, p.module_length, p.module_width)
        if pose is None:
            pose = snake.head_pose
    if pose is not None and proximity is not None:
        o, ang = proximity.rays(pose)
        d = proximity.read(world, pose)
        hit = proximity.detected(d)
        for k in range(len(d)):
            end = o[k] + d[k] * np.array([math.cos(ang[k]), math.sin(ang[k])])
            ax.plot([o[k, 0], end[0]], [o[k, 1], end[1]], color="tab:orange" if hit[k] else "0.6",
                    lw=1)
    if pose is not None and camera is not None:
        cx, cy, yaw = camera.optical_centre(pose)
        half = math.degrees(camera.params.fov / 2)
        ax.add_patch(Wedge((cx, cy), fov_range, math.degrees(yaw) - half, math.degrees(yaw) + half,
                           color="gold", alpha=0.25, lw=0))
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(world.name)
    return ax
