"""Scenes with a target to follow: the worlds of the tracking tasks (thesis §6.3, §6.4).

Each scene is a function returning a :class:`~snakelab.sim2d.World` with a target on a track and
no snake yet; the suggested start pose of the head is ``world.extras["start_pose"]`` and the
drawn part of the track ``world.extras["path_points"]``:

- :func:`tracking_arena` — the open arena of target tracking (§6.3, eq. 6.1): a floor, the
  target on any track (default the training sine), boundary walls far away;
- :func:`target_training` — Fig. 6.13(a): the target leads the robot through two left turns and
  one right turn; ``mirrored=True`` gives the mirror image, so that training can be balanced
  between both (§6.4.1);
- :func:`obstacle_training` — Fig. 6.13(b): the target passes close by an obstacle on the inside
  of a bend, so a robot cutting the corner runs into it; ``mirrored=True`` bends the other way.
  The thesis shows these scenes only as pictures; the layouts here are our reading of the text
  (the target reaches the obstacle after ≈ 10 s and has passed it after ≈ 25 s at 0.3 m/s);
- :func:`door_training` — a door right after a bend, its posts at the follower's sides;
  :func:`corridor_training` — the same door extended into a corridor (:func:`corridor_length`);
- :func:`two_rooms` — Fig. 6.14: two rooms joined by a corridor, with a few obstacles; the
  target leads the robot from one room to the other and back;
- :func:`shortened` — any of these whose target stops after a given time on its path (short
  runs that start as the full ones do: ``SNAKELAB_FAST``, ``snakelab sweep --quick``).

Two design rules make the scenes sound for the tracking controller, which keeps a 3 m gap to
the target (:data:`TRACKING_GAP`) and turns no tighter than 1 m (:data:`MIN_TURN_RADIUS`):

- a track the controller must follow turns on arcs of radius at least :func:`follow_radius`
  (sqrt(1² + 3²) ≈ 3.16 m, from pure pursuit), so the two rooms' loop has no sharp corners;
- an obstacle meant to be hit by a robot that cuts a bend stands on the :func:`pursuit_curve`
  of the track (the path of a follower at the 3 m gap), where that curve is farthest inside
  the bend.

Units: m, s, rad.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from snakelab import _validate as check
from snakelab.sim2d import World
from snakelab.sim2d.scenes import add_boundary, mirror_y, turtle_polyline
from snakelab.tasks.tracks import PolylinePath, as_track, training_sine

__all__ = ["CORRIDOR_WIDTH", "MIN_TURN_RADIUS", "TRACKING_GAP", "TWO_ROOMS_OBSTACLES",
           "START_CHORD", "START_DT", "arc_polyline", "corridor_length", "corridor_training", "door_training",
           "follow_radius", "obstacle_training", "pursuit_curve",
           "shortened", "start_heading", "target_training", "tracking_arena", "two_rooms", "two_rooms_layouts",
           "LAYOUT_RANGES", "LAYOUT_CLEARANCE"]


def tracking_arena(path=None, duration: float = 120.0, margin: float = 8.0,
                   wall_height: float = 1.0, walls: bool = True) -> World:
    """Open arena for target tracking (thesis §6.3).

    Args:
        path: the target's track: any callable t -> (x, y) or (P, 2) polyline vertices
            (:func:`~snakelab.tasks.tracks.as_track`); default
            :func:`~snakelab.tasks.tracks.training_sine`.
        duration: s, the part of the path the arena must contain.
        margin: m between the path's bounding box and the boundary walls.
        wall_height: m.
        walls: add the boundary walls (``False``: an unbounded floor).

    Returns:
        The world; the snake should start 1 m behind the target's start, facing along the path
        (:func:`start_heading`: the same for any ``duration``).
    """
    path = as_track(path) if path is not None else training_sine()
    duration = check.real("duration", duration, 0.0, 1e6, lo_open=True, unit="s")
    walls = _flag("walls", walls)
    w = World(name="tracking arena")
    w.set_target(path)
    pts = np.asarray(path(np.linspace(0.0, duration, 400)))
    if walls:
        add_boundary(w, pts, check.real("margin", margin, 1.0, 1e3, unit="m"),
                     _wall_height(wall_height))
    yaw = start_heading(path, duration)
    w.extras["start_pose"] = (pts[0, 0] - math.cos(yaw), pts[0, 1] - math.sin(yaw), yaw)
    w.extras["path_points"] = pts
    return w


#: m, how far the target must have gone for :func:`start_heading`'s chord (a tangent).
START_CHORD = 1e-3
#: s, the time step on which :func:`start_heading` looks for that point.
START_DT = 0.05


def start_heading(path, duration: float) -> float:
    """The yaw (rad) a follower behind the track's start faces: that of the chord from the
    target's start to its first point :data:`START_CHORD` m or more away, on a grid of
    :data:`START_DT` s (the start tangent; a target that stands still first is faced the way it
    leaves). The same for any ``duration`` in which the target gets that far; a target that
    never does within ``duration`` is faced +x.

    Args:
        path: callable t -> (x, y), vectorised (:func:`~snakelab.tasks.tracks.as_track`).
        duration: s, the part of the track the run uses.
    """
    duration = check.real("duration", duration, 0.0, 1e6, lo_open=True, unit="s")
    start = np.asarray(path(np.zeros(1)), float)[0]
    chunk = 2000
    for k0 in range(0, max(1, math.ceil(duration / START_DT)), chunk):
        t = START_DT * np.arange(k0 + 1, k0 + chunk + 1)
        t = t[t <= duration]
        if not t.size:
            break
        pts = np.asarray(path(t), float)
        hit = np.flatnonzero(np.hypot(*(pts - start).T) >= START_CHORD)
        if hit.size:
            d = pts[hit[0]] - start
            return math.atan2(d[1], d[0])
    return 0.0

def _flag(name: str, value) -> bool:
    """``value`` as a bool (``mirrored``, ``walls``): a bool or numpy bool, not a string."""
    return bool(check.instance(name, value, (bool, np.bool_), "bool"))


def _wall_height(value) -> float:
    return check.real("wall_height", value, 0.0, 100.0, lo_open=True, unit="m")


def target_training(mirrored: bool = False, speed: float = 0.3, wall_height: float = 1.0) -> World:
    """Fig. 6.13(a): no obstacles; the target turns left, left, then right (mirrored: right,
    right, left), each turn 90° cut into two 45° bends."""
    c = math.pi / 4
    mirrored = _flag("mirrored", mirrored)
    moves = [(4.0, c), (1.5, c), (5.0, c), (1.5, c), (5.0, -c), (1.5, -c), (6.0, 0.0)]
    pts = turtle_polyline((0.0, 0.0), 0.0, moves)
    if mirrored:
        pts = mirror_y(pts)
    w = World(name="target training" + (" (mirrored)" if mirrored else ""))
    w.set_target(PolylinePath(pts, speed))
    add_boundary(w, pts, 5.0, _wall_height(wall_height))
    w.extras.update(start_pose=(-1.0, 0.0, 0.0), path_points=pts)
    return w


#: m, the smallest turning radius of the planar snake (``snakelab.tasks.tracking.KeepPace``).
MIN_TURN_RADIUS = 1.0
#: m, the gap the tracking controller keeps to the target (``KeepPace.distance_ref``).
TRACKING_GAP = 3.0


def follow_radius(gap: float = TRACKING_GAP, min_turn_radius: float = MIN_TURN_RADIUS) -> float:
    """m, the smallest radius of a target's circle that a follower at ``gap`` can keep up with.

    A follower that keeps a distance D to a target on a circle of radius R and always heads at
    it settles on the concentric circle of radius ρ with its line of sight tangent to that
    circle: R² = ρ² + D² (pure pursuit). The snake turns no tighter than r_min, so ρ ≥ r_min
    gives R ≥ sqrt(r_min² + D²): 3.16 m for the default 1 m and 3 m. The target paths of the
    scenes here turn on arcs no tighter than that.
    """
    d = check.real("gap", gap, 0.0, 100.0, lo_open=True, unit="m")
    r = check.real("min_turn_radius", min_turn_radius, 0.0, 100.0, unit="m")
    return math.hypot(r, d)


def arc_polyline(start, heading: float, moves, step: float = 0.05) -> np.ndarray:
    """Vertices of a smooth path: ``moves`` = [(length m, 0) for a straight, or (radius m,
    turn rad) for an arc turning left (turn > 0) or right (turn < 0)], sampled every ``step`` m
    or less. Returns (P, 2) vertices, m.

    Raises:
        ValueError: a move that is not a pair of numbers, a length or radius not in
            (0, 10⁴] m, a turn not in [−100, 100] rad.
    """
    pts = [check.array("start", start, shape=(2,))]
    h = check.real("heading", heading, unit="rad")
    step = check.real("step", step, 0.0, 100.0, lo_open=True, unit="m")
    if isinstance(moves, str | bytes) or not hasattr(moves, "__iter__"):
        raise TypeError(f"moves must be a sequence of (length, 0) or (radius, turn) pairs, "
                        f"got {moves!r}")
    moves = [tuple(float(x) for x in check.array(f"moves[{k}]", m, shape=(2,)))
             for k, m in enumerate(moves)]
    for k, (a, turn) in enumerate(moves):
        check.real(f"moves[{k}] length or radius", a, 0.0, 1e4, lo_open=True, unit="m")
        check.real(f"moves[{k}] turn", turn, -100.0, 100.0, unit="rad")
        if a * max(1.0, abs(turn)) / step > 1e6:
            raise ValueError(f"moves[{k}] = {moves[k]!r} would take more than 10⁶ points at "
                             f"step {step:g} m: use a larger step")
    for a, turn in moves:
        p = pts[-1]
        if turn == 0.0:
            n = max(1, int(math.ceil(a / step)))
            s = np.linspace(0.0, a, n + 1)[1:]
            pts.extend(p + np.outer(s, [math.cos(h), math.sin(h)]))
        else:
            side = math.copysign(1.0, turn)
            c = p + a * side * np.array([-math.sin(h), math.cos(h)])    # centre, left or right
            n = max(1, int(math.ceil(a * abs(turn) / step)))
            th = h + np.linspace(0.0, turn, n + 1)[1:]
            pts.extend(c + a * side * np.stack([np.sin(th), -np.cos(th)], axis=1))
            h += turn
    return np.array(pts)


def pursuit_curve(path, gap: float = TRACKING_GAP, t0: float = 0.0, t1: float | None = None,
                  dt: float = 0.01) -> np.ndarray:
    """(T, 2) m: where a follower goes that keeps ``gap`` to the target and always heads at it.

    The tractrix of the target's track (the follower drawn on a leash of length ``gap``): it
    starts ``gap`` behind the target's point at ``t0``, along the direction the track arrives
    there in (a target standing at ``t0``: the direction it leaves in; one that never moves
    within [t0, t1]: +x), and each step moves along its line of sight by as much as the
    target's move projects on it. This is the path the tracking controller (which keeps a 3 m gap,
    ``KeepPace``) takes when it cuts a bend, computed from the track alone.

    Args:
        path: the target's track, t (s) -> (x, y) (m).
        gap: m, the leash.
        t0, t1: s, the part of the track to follow (default ``t1``: the track's ``duration``,
            else 120 s).
        dt: s, the integration step.
    """
    g = check.real("gap", gap, 0.0, 100.0, lo_open=True, unit="m")
    dt = check.real("dt", dt, 0.0, 10.0, lo_open=True, unit="s")
    t0 = check.real("t0", t0, 0.0, 1e6, unit="s")
    if t1 is None:
        t1 = getattr(path, "duration", None) or 120.0
    t1 = check.real("t1", t1, t0, 1e6, unit="s")
    if not callable(path):
        raise TypeError(f"path must be a callable t -> (x, y), got {path!r}")
    p0 = np.asarray(path(t0), dtype=float)
    d0 = p0 - np.asarray(path(t0 - dt), dtype=float) if t0 >= dt else np.zeros(2)
    if not np.any(d0):                             # no way in: along the way out
        d0 = np.asarray(path(t0 + dt), dtype=float) - p0
    if not np.any(d0):                             # standing at t0: the way it leaves, later
        ahead = np.asarray(path(np.arange(t0 + dt, t1 + dt / 2, dt)), dtype=float) - p0
        moved = np.flatnonzero(np.any(ahead != 0.0, axis=1))
        d0 = ahead[moved[0]] if moved.size else np.array([1.0, 0.0])    # never: along +x
    f = p0 - g * d0 / np.linalg.norm(d0)
    out = [f.copy()]
    a = p0
    for t in np.arange(t0 + dt, t1 + 1e-9, dt):
        b = np.asarray(path(t), dtype=float)
        u = (a - f) / np.linalg.norm(a - f)
        f = f + u * float(np.dot(b - a, u))
        f = b - g * (b - f) / np.linalg.norm(b - f)
        out.append(f.copy())
        a = b
    return np.array(out)


def _distance_to_polyline(pts: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    a, b = vertices[:-1], vertices[1:]
    e = b - a
    rel = pts[:, None, :] - a[None]
    s = np.clip(np.sum(rel * e[None], axis=2) / np.sum(e * e, axis=1)[None], 0.0, 1.0)
    return np.linalg.norm(rel - s[..., None] * e[None], axis=2).min(axis=1)


def obstacle_training(mirrored: bool = False, speed: float = 0.3, obstacle_radius: float = 0.4,
                      obstacle_height: float = 0.6, wall_height: float = 1.0) -> World:
    """Fig. 6.13(b): the target runs 3 m straight, then bends 90° left (mirrored: right) and
    runs on straight; a cylinder stands on the inside of the bend, where a robot cutting the
    corner runs into it.

    Design rule: the cylinder's centre is the point of the :func:`pursuit_curve` (the path of a
    follower at the tracking controller's 3 m gap, :data:`TRACKING_GAP`) farthest inside the
    bend, i.e. on the chord the tracking-only snake cuts; the 3 m straight lets the snake fall
    back to that gap before the bend. The bend is two 45° turns joined by 2.5 m.
    """
    r = check.real("obstacle_radius", obstacle_radius, 0.0, 5.0, lo_open=True, unit="m")
    mirrored = _flag("mirrored", mirrored)
    c = math.pi / 4
    moves = [(3.0, c), (2.5, c), (8.0, 0.0)]
    pts = turtle_polyline((0.0, 0.0), 0.0, moves)
    track = PolylinePath(pts, speed)
    # the follower's path from where it keeps its gap (target at the end of the straight)
    t0 = 3.0 / speed
    cut = pursuit_curve(track, TRACKING_GAP, t0=t0, t1=t0 + 12.0 / speed, dt=0.01 / speed)
    inside = _distance_to_polyline(cut, pts)
    centre = cut[int(np.argmax(inside))]
    if mirrored:
        pts, centre = mirror_y(pts), mirror_y(centre)
    w = World(name="obstacle training" + (" (mirrored)" if mirrored else ""))
    w.add_cylinder(tuple(centre), r, obstacle_height)
    w.set_target(PolylinePath(pts, speed))
    add_boundary(w, pts, 5.0, _wall_height(wall_height))
    w.extras.update(start_pose=(-1.0, 0.0, 0.0), path_points=pts,
                    pursuit_curve=mirror_y(cut) if mirrored else cut)
    return w


def door_training(mirrored: bool = False, speed: float = 0.3, door_width: float | None = None,
                  door_depth: float = 2.0, wing: float = 3.0, lead: float = 3.0,
                  turn: float = math.pi / 2, after: float = 6.0, wall_height: float = 1.0) -> World:
    """A door right after a bend: the target runs ``lead`` m straight, turns ``turn`` rad left
    (mirrored: right) on an arc of :func:`follow_radius`, and at the arc's end passes a door,
    ``door_width`` wide and ``door_depth`` deep, in a wall across its way (``wing`` m on each
    side), then runs on ``after`` m.

    The two door posts are the scene's two obstacles. Design rule: the door begins where the
    arc ends, as at the right room's door of :func:`two_rooms` (whose loop ends at the door), and
    is as wide as that scene's corridor (:data:`CORRIDOR_WIDTH`): a follower cutting the bend
    comes at the door at an angle, with the posts at its sides rather than in its line of
    sight to the target (§6.4.4.3).

    Raises:
        ValueError: a parameter out of range, a door too narrow for the target.
    """
    R = follow_radius()
    mirrored = _flag("mirrored", mirrored)
    g = (CORRIDOR_WIDTH if door_width is None else check.real(
        "door_width", door_width, 0.6, 20.0, unit="m")) / 2
    depth = check.real("door_depth", door_depth, 0.05, 50.0, unit="m")
    wing = check.real("wing", wing, 0.0, 50.0, unit="m")
    lead = check.real("lead", lead, 1.0, 100.0, unit="m")
    turn = check.real("turn", turn, 0.0, math.pi, unit="rad")
    after = check.real("after", after, 0.5, 100.0, unit="m")
    height = _wall_height(wall_height)
    moves = [(lead, 0.0)] + ([(R, turn)] if turn > 0 else []) + [(depth + after, 0.0)]
    pts = arc_polyline((0.0, 0.0), 0.0, moves)
    # the door's frame in the frame of the last straight (u along it, v to its left)
    n_lead = int(math.ceil(lead / 0.05)) + (int(math.ceil(R * turn / 0.05)) if turn > 0 else 0)
    o = pts[n_lead]
    u = np.array([math.cos(turn), math.sin(turn)])
    v = np.array([-u[1], u[0]])
    posts = [[o + side * (g + wing) * v, o + side * g * v, o + side * g * v + depth * u]
             for side in (1.0, -1.0)]
    if mirrored:
        pts = mirror_y(pts)
        posts = [mirror_y(np.array(q)) for q in posts]
    w = World(name="door training" + (" (mirrored)" if mirrored else ""))
    for q in posts:
        w.add_wall(np.asarray(q), height=height, thickness=0.1)
    w.set_target(PolylinePath(pts, speed))
    add_boundary(w, pts, 5.0, height)
    w.extras.update(start_pose=(-1.0, 0.0, 0.0), path_points=pts, door=o if not mirrored
                    else mirror_y(o))
    return w


def corridor_length(gap: float = TRACKING_GAP, snake=None) -> float:
    """m, the length of :func:`corridor_training`'s corridor: the follower's gap plus its body
    length (3 + 3.15 m for the default robot), so the follower's whole body is between the
    corridor's walls when the target, ``gap`` ahead, leaves it.

    Args:
        gap: m, the gap the follower keeps (default :data:`TRACKING_GAP`).
        snake: the robot's parameters (:class:`~snakelab.sim2d.SnakeParams`; default robot).
    """
    g = check.real("gap", gap, 0.0, 100.0, lo_open=True, unit="m")
    return g + _body_length(snake)


def _body_length(snake=None) -> float:
    """m, the robot's body length, its modules end to end (3.15 m for the default robot)."""
    from snakelab.sim2d import SnakeParams

    p = snake if snake is not None else SnakeParams()
    if not isinstance(p, SnakeParams):
        raise TypeError(f"snake must be SnakeParams, got {type(p).__name__}")
    return p.n_modules * p.module_length


def corridor_training(mirrored: bool = False, speed: float = 0.3,
                      length: float | None = None, wall_height: float = 1.0) -> World:
    """A corridor right after a bend: :func:`door_training`'s door (as wide as
    :data:`CORRIDOR_WIDTH`, beginning where an arc of :func:`follow_radius` ends) extended into
    a corridor ``length`` m long (default :func:`corridor_length`, 6.15 m), the target running
    on 6 m beyond it.

    Design rule: the same placement as the door's; the length is the follower's gap plus its
    body, so the whole body is between the walls when the target leaves the corridor and the
    side sensors see a wall on both sides for as long as the follower is in it. Nothing of
    :func:`two_rooms`' geometry or of :data:`LAYOUT_RANGES` is used.

    Args:
        mirrored: bend right instead of left.
        speed: m/s of the target.
        length: m, the corridor's length (default :func:`corridor_length`).
        wall_height: m.

    Raises:
        ValueError: a parameter out of range.
    """
    depth = corridor_length() if length is None else check.real(
        "length", length, 0.05, 50.0, unit="m")
    w = door_training(mirrored=mirrored, speed=speed, door_depth=depth, wall_height=wall_height)
    w.name = "corridor training" + (" (mirrored)" if mirrored else "")
    w.extras["corridor_length"] = depth
    return w


#: The obstacles of :func:`two_rooms` for a room of side 1: ("cylinder", (x, y), radius) or
#: ("box", (x, y), (length, width), yaw); x from the room's left wall, y from its middle, as
#: fractions of the room's side; "left" or "right" room. A position ``"cut"`` instead of (x, y)
#: puts the obstacle where a follower cuts the track in that room: on the track's
#: :func:`pursuit_curve` at the point farthest from the track. (Such an obstacle also stands in
#: the follower's line of sight to the target, which it hides while the follower approaches.)
TWO_ROOMS_OBSTACLES = (
    ("left", "cylinder", (0.35, 0.28), 0.04),
    ("left", "box", (0.3, -0.3), (0.1, 0.06), 0.4),
    ("right", "cylinder", (0.5, 0.0), 0.05),
    ("right", "box", (0.5, 0.42), (0.08, 0.08), 0.0),
)

#: m, the least distance from the track at which the follower's path counts as cutting it (a
#: ``"cut"`` position; the run-in of the follower's first body length is left out)
CUT_MIN = 0.1

#: m, the default corridor of :func:`two_rooms`: narrow enough that the tracking network alone
#: scrapes its walls at the doors (seeds 0–2; with 2.5 m it touched nothing).
CORRIDOR_WIDTH = 1.8


def two_rooms(speed: float = 0.3, room: float = 10.0, corridor_length: float = 6.0,
              corridor_width: float = CORRIDOR_WIDTH, wall_height: float = 1.0,
              obstacles=TWO_ROOMS_OBSTACLES, loop_radius: float | None = None,
              lane: float = 0.3) -> World:
    """Fig. 6.14: two square rooms (side ``room``) joined by a corridor along x, with obstacles.

    The target starts in the left room, runs east along y = +``lane`` through the corridor into
    the right room, loops clockwise round the middle of the right room (where a cylinder
    stands) and comes back west along y = −``lane`` to the left room. Design rules: every turn
    of the track is an arc of radius ``loop_radius`` (default :func:`follow_radius`, 3.16 m),
    so the tracking controller, keeping its 3 m gap with a turning radius of at least 1 m, can
    follow it (the loop is a bulb: a left arc away from the lane, a clockwise arc round the
    room's middle, and a left arc back into the other lane); the corridor
    (:data:`CORRIDOR_WIDTH`) is narrow enough that a robot which only tracks scrapes its walls,
    mostly where it cuts into the doors: the obstacles are at its sides, not in its line of
    sight to the target.

    Args:
        speed: m/s of the target.
        room: m, side of each room, in [4, 100]. Not every side there makes a scene a snake
            can run (:func:`~snakelab.tasks.avoidance.check_scene` tells): the default snake's
            body fits the left room from about 9.15 m, and the default obstacles, which grow
            with the room while the loop does not, meet the target's path in very large rooms
            (100 m).
        corridor_length, corridor_width: m.
        wall_height: m.
        obstacles: ((room, kind, position, size...), ...) in fractions of ``room``, position
            (x, y) in [0, 1] × [−0.5, 0.5] or ``"cut"`` (see :data:`TWO_ROOMS_OBSTACLES`);
            ``()`` for the same rooms without obstacles.
        loop_radius: m, radius of the track's arcs (at least ``lane``).
        lane: m, the outward lane is y = +lane, the way back y = −lane.

    Raises:
        ValueError: a parameter out of range, a loop that does not fit in the right room or
            whose arc runs into the corridor's walls, a lane wider than ``loop_radius``, an
            unknown obstacle room, kind or position, an obstacle outside its room.
        TypeError: ``obstacles`` is not a sequence of tuples.
    """
    L = check.real("room", room, 4.0, 100.0, unit="m")
    cl = check.real("corridor_length", corridor_length, 1.0, 100.0, unit="m")
    cw = check.real("corridor_width", corridor_width, 1.0, L - 1.0, unit="m")
    R = follow_radius() if loop_radius is None else check.real(
        "loop_radius", loop_radius, 0.5, 100.0, unit="m")
    # the bound rounded to a µm: corridor_width/2 − 0.4 in floats refused its own printed
    # maximum (1.0 m: 0.09999999999999998 against lane = 0.1)
    lane_max = cw / 2 - 0.4
    e = check.real("lane", lane, 0.0, round(lane_max, 6), unit="m")
    wall_height = _wall_height(wall_height)
    h = L / 2
    x1 = L + cl                                   # left edge of the right room
    cx = x1 + L / 2
    if R > h - 0.5:
        raise ValueError(f"loop_radius {R:g} m does not fit in a room of {L:g} m "
                         f"(at most {h - 0.5:g} m)")
    if e > R:                                     # the left arc cannot meet the loop's circle
        raise ValueError(f"lane must be in [0, {R:g}] m (at most loop_radius, so that the "
                         f"track's arcs meet), got {lane!r}")
    # the bulb: left arc (radius R) from the lane, tangent to the clockwise circle (radius R)
    # round (cx, 0), then the mirror image back into the other lane
    phi = math.atan2(math.sqrt((2 * R) ** 2 - (e + R) ** 2), e + R)
    x0 = cx - 2 * R * math.sin(phi)               # where the left arc leaves the lane
    x_start, x_end = 0.45 * L, 0.3 * L
    moves = [(x0 - x_start, 0.0), (R, phi), (R, -(math.pi + 2 * phi)), (R, phi),
             (x0 - x_end, 0.0)]
    pts = arc_polyline((x_start, e), 0.0, moves)
    in_corridor = pts[(pts[:, 0] > L) & (pts[:, 0] < x1)]
    y_max = float(np.abs(in_corridor[:, 1]).max()) if len(in_corridor) else 0.0
    if y_max > lane_max + 1e-9:               # the loop begins in the corridor: it must not
        raise ValueError(                         # run into the corridor's walls
            f"loop_radius {R:g} m is too large for a corridor {cw:g} m wide: the loop's arc "
            f"begins in the corridor and the track reaches |y| = {y_max:.4g} m there, beyond "
            f"the lane's limit corridor_width/2 − 0.4 = {lane_max:.4g} m (the corridor's "
            f"wall is at {cw / 2:g} m); use a smaller loop_radius or a wider corridor_width")
    track = PolylinePath(pts, speed)
    w = World(name="two rooms")
    # left room (x in [0, L]) and right room (x in [x1, x1 + L]), y in [−h, h]; door gaps ±cw/2
    g = cw / 2
    w.add_wall([(L, g), (L, h), (0, h), (0, -h), (L, -h), (L, -g)], height=wall_height)
    w.add_wall([(x1, g), (x1, h), (x1 + L, h), (x1 + L, -h), (x1, -h), (x1, -g)],
               height=wall_height)
    w.add_wall([(L, g), (x1, g)], height=wall_height)
    w.add_wall([(L, -g), (x1, -g)], height=wall_height)
    cut = None
    for spec in _obstacle_specs(obstacles):
        side, kind, where = spec[0], spec[1], spec[2]
        x_room = 0.0 if side == "left" else x1
        if isinstance(where, str):
            if where != "cut":
                raise ValueError(f"obstacle position must be (x, y) fractions or 'cut', "
                                 f"got {where!r}")
            if cut is None:
                cut = pursuit_curve(track, TRACKING_GAP)
                # without the follower's first body length: it starts off the track, behind
                # the target, and that run-in is not a cut (in the left room it was the
                # "farthest" point, inside the snake's own start; found by a probe)
                run_in = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(cut, axis=0).T))])
                body = _body_length()
                cut = cut[run_in >= body]
            inside = cut[(cut[:, 0] > x_room + 0.5) & (cut[:, 0] < x_room + L - 0.5)]
            if not len(inside):
                raise ValueError(f"the follower's path does not enter the {side} room")
            off = _distance_to_polyline(inside, pts)
            if off.max() < CUT_MIN:
                raise ValueError(f"obstacle position 'cut': the follower does not cut the track "
                                 f"in the {side} room (its path, after its first "
                                 f"{body:g} m, comes at most {off.max():.3f} m off the "
                                 f"track, under {CUT_MIN:g} m): give (x, y) fractions there")
            xy = tuple(inside[int(np.argmax(off))])
        else:
            fx, fy = where
            xy = (x_room + fx * L, fy * L)
        if kind == "cylinder":
            w.add_cylinder(xy, spec[3] * L, 0.8)
        else:
            w.add_box(xy, (spec[3][0] * L, spec[3][1] * L), spec[4], 0.6)
    w.set_target(track)
    w.extras.update(start_pose=(x_start - 1.0, e, 0.0), path_points=pts)
    if cut is not None:
        w.extras["pursuit_curve"] = cut
    return w


def _obstacle_specs(obstacles) -> list[tuple]:
    """Check :func:`two_rooms`' ``obstacles`` (see :data:`TWO_ROOMS_OBSTACLES`) and return them
    as a list: each ``(room, "cylinder", position, radius)`` or ``(room, "box", position,
    (length, width), yaw)``, position ``"cut"`` or (x, y) fractions of the room in [0, 1] ×
    [−0.5, 0.5] (inside it), sizes fractions of the room's side > 0, yaw in rad."""
    if isinstance(obstacles, str | bytes) or not hasattr(obstacles, "__iter__"):
        raise TypeError(f"obstacles must be a sequence of obstacle tuples (see "
                        f"TWO_ROOMS_OBSTACLES), got {obstacles!r}")
    out = []
    for spec in obstacles:
        if isinstance(spec, str | bytes) or not isinstance(spec, tuple | list) or len(spec) < 2:
            raise ValueError(f"obstacle must be (room, 'cylinder', position, radius) or (room, "
                             f"'box', position, (length, width), yaw), got {spec!r}")
        side, kind = spec[0], spec[1]
        if side not in ("left", "right"):
            raise ValueError(f"obstacle room must be 'left' or 'right', got {side!r}")
        if kind not in ("cylinder", "box"):
            raise ValueError(f"obstacle kind must be 'cylinder' or 'box', got {kind!r}")
        n = 4 if kind == "cylinder" else 5
        if len(spec) != n:
            raise ValueError(f"a {kind} obstacle must be (room, {kind!r}, position, "
                             + ("radius" if kind == "cylinder" else "(length, width), yaw")
                             + f"): {n} entries, got {len(spec)} in {spec!r}")
        where = spec[2]
        if not isinstance(where, str):
            fx, fy = check.array("obstacle position", where, shape=(2,))
            if not (0.0 <= fx <= 1.0 and -0.5 <= fy <= 0.5):
                raise ValueError(f"obstacle position must be (x, y) fractions of the room in "
                                 f"[0, 1] × [-0.5, 0.5] (inside it), or 'cut', got {where!r}")
        if kind == "cylinder":
            check.real("obstacle radius", spec[3], 0.0, 0.5, lo_open=True)
        else:
            size = check.array("obstacle size", spec[3], shape=(2,))
            if np.any(size <= 0) or np.any(size > 1):
                raise ValueError(f"obstacle size must be (length, width) fractions of the "
                                 f"room in (0, 1], got {spec[3]!r}")
            check.real("obstacle yaw", spec[4], unit="rad")
        out.append(tuple(spec))
    return out


#: The ranges :func:`two_rooms_layouts` draws from (uniformly): m, except ``speed`` in m/s and
#: ``lane`` as a fraction of its largest value, corridor_width / 2 − 0.4 m. Each alone is a
#: range :func:`two_rooms` accepts (a few combinations it refuses; :func:`two_rooms_layouts`
#: draws those again); the room side starts at the default 10 m (below about 9.1 m — 9.15 m
#: passes, 9.1 m does not — the
#: snake's 3.15 m body, started 1 m behind the target at 0.45 of the room, does not fit in the
#: left room: :func:`~snakelab.tasks.avoidance.check_scene` refuses such a scene), the corridor
#: width at 1.5 m, the narrowest
#: door the follower's 0.35 m modules pass with a body width on each side, and ends at the 2.5 m
#: in which the tracking network alone touched nothing; the speed is the training sine's
#: 0.3 m/s ± a third.
LAYOUT_RANGES = {"room": (10.0, 14.0), "corridor_length": (3.0, 12.0),
                 "corridor_width": (1.5, 2.5), "lane": (0.0, 1.0), "speed": (0.2, 0.4)}
#: m, the least room between an obstacle of :func:`two_rooms_layouts` and the target's path (a
#: module's length: the follower must fit between them).
LAYOUT_CLEARANCE = 0.35


def two_rooms_layouts(n: int = 8, seed: int = 0) -> list[dict]:
    """``n`` layouts of :func:`two_rooms` drawn by rule from ``seed``: room side, corridor length
    and width, lane, target speed uniform in :data:`LAYOUT_RANGES`, and the places of the four
    obstacles of :data:`TWO_ROOMS_OBSTACLES` (same kinds, sizes and rooms) uniform in x ∈ [0.15,
    0.85] and y ∈ [−0.4, 0.4] of their room, drawn again while one comes closer to the target's
    path than :data:`LAYOUT_CLEARANCE` (its size counted) or to the snake's start. The few
    combinations of the ranges that :func:`two_rooms` refuses (a room near 10 m with a narrow
    corridor and the outermost lane: the loop's arc begins in the corridor) are drawn again,
    and a lane that rounds up past corridor_width/2 − 0.4 m is rounded down. Nothing was
    chosen on them: they test whether a controller holds beside the built-in rooms.

    Args:
        n: how many layouts (≥ 1).
        seed: the seed of the draw.

    Returns:
        ``n`` dicts of keyword arguments of :func:`two_rooms` (``two_rooms(**layout)``).
    """
    n = check.integer("n", n, lo=1)
    rng = np.random.default_rng(check.integer("seed", seed, lo=0))
    out = []
    lo, hi = zip(*LAYOUT_RANGES.values())
    for _ in range(n):
        for _draw in range(1000):
            room, length, width, lane, speed = rng.uniform(lo, hi)
            lane = lane * (width / 2 - 0.4)
            base = dict(room=round(float(room), 2), corridor_length=round(float(length), 2),
                        corridor_width=round(float(width), 2), speed=round(float(speed), 3))
            cap = base["corridor_width"] / 2 - 0.4
            base["lane"] = round(float(min(lane, cap)), 2)
            if base["lane"] > cap:                 # rounded up past its limit: round down
                base["lane"] = math.floor(cap * 100) / 100
            try:                                   # a few corners of the ranges two_rooms
                empty = two_rooms(obstacles=(), **base)    # refuses: drawn again
            except ValueError:
                continue
            break
        else:                                      # pragma: no cover - the ranges leave room
            raise ValueError(f"no layout of LAYOUT_RANGES that two_rooms accepts: {base}")
        pts = np.asarray(empty.extras["path_points"])
        start = np.array(empty.extras["start_pose"][:2])
        body = start - np.outer(np.linspace(0.0, 3.5, 15), [1.0, 0.0])
        obstacles = []
        for spec in TWO_ROOMS_OBSTACLES:
            side, kind, _, *size = spec
            extent = (size[0] if kind == "cylinder" else 0.5 * math.hypot(*size[0])) * room
            x_room = 0.0 if side == "left" else room + length
            for _attempt in range(1000):
                fx, fy = rng.uniform((0.15, -0.4), (0.85, 0.4))
                xy = np.array([[x_room + fx * room, fy * room]])
                free = min(_distance_to_polyline(xy, pts)[0],
                           float(np.min(np.hypot(*(body - xy[0]).T))))
                if free - extent >= LAYOUT_CLEARANCE:
                    break
            else:                                  # pragma: no cover - the ranges leave room
                raise ValueError(f"no place for the {side} {kind} in layout {base}")
            obstacles.append((side, kind, (round(float(fx), 3), round(float(fy), 3)), *size))
        out.append({**base, "obstacles": tuple(obstacles)})
    return out


def shortened(scene: Callable, duration: float | None) -> Callable:
    """A scene function whose target stops after ``duration`` s of its path (``None``: the
    whole path), so that a fast run still starts as the full one does.

    Args:
        scene: a function returning a world whose target follows a
            :class:`~snakelab.tasks.tracks.PolylinePath`.
        duration: s (> 0).
    """
    if duration is None:
        return scene
    d = check.real("duration", duration, 0.0, 1e5, lo_open=True, unit="s")

    def build():
        w = scene()
        path, ball = w.target.path, w.target
        if not isinstance(path, PolylinePath) or d >= path.duration:
            return w
        cut = path.vertices[path.arc < d * path.speed]
        end = np.asarray(path(d))
        vertices = np.vstack([cut, end]) if np.linalg.norm(cut[-1] - end) > 0 else cut
        w.set_target(PolylinePath(vertices, path.speed), radius=ball.radius, height=ball.height,
                     color=ball.color)
        w.extras["path_points"] = vertices
        return w

    return build
