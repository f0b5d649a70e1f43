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
- :func:`two_rooms` — Fig. 6.14: two rooms joined by a corridor, with a few obstacles; the
  target leads the robot from one room to the other and back.

Units: m, s, rad.
"""

from __future__ import annotations

import math

import numpy as np

from snakelab import _validate as check
from snakelab.sim2d import World
from snakelab.sim2d.scenes import add_boundary, mirror_y, turtle_polyline
from snakelab.tasks.tracks import PolylinePath, as_track, training_sine

__all__ = ["obstacle_training", "target_training", "tracking_arena", "two_rooms"]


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
        The world; the snake should start 1 m behind the target's start, facing along the path.
    """
    path = as_track(path) if path is not None else training_sine()
    duration = check.real("duration", duration, 0.0, 1e6, lo_open=True, unit="s")
    w = World(name="tracking arena")
    w.set_target(path)
    pts = np.asarray(path(np.linspace(0.0, duration, 400)))
    if walls:
        add_boundary(w, pts, check.real("margin", margin, 1.0, 1e3, unit="m"), wall_height)
    d = pts[min(5, len(pts) - 1)] - pts[0]
    yaw = math.atan2(d[1], d[0]) if np.hypot(*d) > 0 else 0.0
    w.extras["start_pose"] = (pts[0, 0] - math.cos(yaw), pts[0, 1] - math.sin(yaw), yaw)
    w.extras["path_points"] = pts
    return w


def target_training(mirrored: bool = False, speed: float = 0.3, wall_height: float = 1.0) -> World:
    """Fig. 6.13(a): no obstacles; the target turns left, left, then right (mirrored: right,
    right, left), each turn 90° cut into two 45° bends."""
    c = math.pi / 4
    moves = [(4.0, c), (1.5, c), (5.0, c), (1.5, c), (5.0, -c), (1.5, -c), (6.0, 0.0)]
    pts = turtle_polyline((0.0, 0.0), 0.0, moves)
    if mirrored:
        pts = mirror_y(pts)
    w = World(name="target training" + (" (mirrored)" if mirrored else ""))
    w.set_target(PolylinePath(pts, speed))
    add_boundary(w, pts, 5.0, wall_height)
    w.extras.update(start_pose=(-1.0, 0.0, 0.0), path_points=pts)
    return w


def obstacle_training(mirrored: bool = False, speed: float = 0.3, obstacle_radius: float = 0.4,
                      obstacle_height: float = 0.6, wall_height: float = 1.0) -> World:
    """Fig. 6.13(b): the target runs 3 m straight, then bends 90° left (mirrored: right) around
    a cylinder standing on the inside of the bend, then runs on straight."""
    c = math.pi / 4
    moves = [(3.0, c), (2.5, c), (8.0, 0.0)]
    pts = turtle_polyline((0.0, 0.0), 0.0, moves)
    # the cylinder sits inside the bend, 0.9 m from the chamfer's midpoint
    corner_mid = 0.5 * (pts[1] + pts[2])
    inward = np.array([-math.sin(c), math.cos(c)])
    centre = corner_mid + (0.9 + obstacle_radius) * inward
    if mirrored:
        pts, centre = mirror_y(pts), mirror_y(centre)
    w = World(name="obstacle training" + (" (mirrored)" if mirrored else ""))
    w.add_cylinder(tuple(centre), obstacle_radius, obstacle_height)
    w.set_target(PolylinePath(pts, speed))
    add_boundary(w, pts, 5.0, wall_height)
    w.extras.update(start_pose=(-1.0, 0.0, 0.0), path_points=pts)
    return w


def two_rooms(speed: float = 0.3, room: float = 10.0, corridor_length: float = 6.0,
              corridor_width: float = 2.5, wall_height: float = 1.0) -> World:
    """Fig. 6.14: two square rooms (side ``room``) joined by a corridor along x, with obstacles.

    The target starts in the left room, crosses to the right room, loops round an obstacle
    there and comes back through the corridor to the left room.
    """
    L = check.real("room", room, 4.0, 100.0, unit="m")
    cl = check.real("corridor_length", corridor_length, 1.0, 100.0, unit="m")
    cw = check.real("corridor_width", corridor_width, 1.0, L - 1.0, unit="m")
    h = L / 2
    x1 = L + cl                                   # left edge of the right room
    w = World(name="two rooms")
    # left room (x in [0, L]) and right room (x in [x1, x1 + L]), y in [−h, h]; door gaps ±cw/2
    g = cw / 2
    w.add_wall([(L, g), (L, h), (0, h), (0, -h), (L, -h), (L, -g)], height=wall_height)
    w.add_wall([(x1, g), (x1, h), (x1 + L, h), (x1 + L, -h), (x1, -h), (x1, -g)],
               height=wall_height)
    w.add_wall([(L, g), (x1, g)], height=wall_height)
    w.add_wall([(L, -g), (x1, -g)], height=wall_height)
    w.add_cylinder((0.35 * L, 0.28 * L), 0.4, 0.8)
    w.add_box((0.3 * L, -0.3 * L), (1.0, 0.6), 0.4, 0.6)
    w.add_cylinder((x1 + 0.65 * L, 0.0), 0.5, 0.8)
    w.add_box((x1 + 0.3 * L, 0.3 * L), (0.8, 0.8), 0.0, 0.6)
    cx = x1 + 0.65 * L
    pts = np.array([(0.45 * L, 0.0), (L + cl / 2, 0.0), (cx - 2.5, 0.0), (cx, 2.5), (cx + 2.5, 0.0),
                    (cx, -2.5), (cx - 2.5, -0.3), (L + cl / 2, -0.3), (0.3 * L, -0.3),
                    (0.15 * L, 0.0)])
    w.set_target(PolylinePath(pts, speed))
    w.extras.update(start_pose=(0.45 * L - 1.0, 0.0, 0.0), path_points=pts)
    return w
