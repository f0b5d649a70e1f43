"""The scenes of tracking with obstacle avoidance: the checks a scene must pass, and the
mirrored pairs the avoidance network trains in (thesis §6.4.1, Fig. 6.13).

The scenes themselves (the obstacle pair, the door pair, the two rooms of Fig. 6.14) are built
by :mod:`snakelab.tasks.scenes`.

Units: m, s, rad.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from snakelab import _validate as check

__all__ = ["LEFT_SENSORS", "RIGHT_SENSORS", "check_scene", "corridor_training_scenes",
           "door_training_scenes", "obstacle_training_scenes", "training_scenes"]

#: Indices of the side sensors in :class:`~snakelab.sim2d.ProximitySensorParams`' default order
#: (left front, left rear, forward, right front, right rear).
LEFT_SENSORS = (0, 1)
RIGHT_SENSORS = (3, 4)


def check_scene(world, start_pose, snake=None, duration: float | None = None,
                clearance: float = 0.05) -> None:
    """Check that a scene can be run: the snake's body at ``start_pose`` and the target's path
    clear of every wall and obstacle.

    Args:
        world: the scene (without a snake).
        start_pose: (x, y, yaw) of the head; the body lies straight behind it.
        snake: the robot's parameters (:class:`~snakelab.sim2d.SnakeParams`; default robot).
        duration: s of the target's path to check (default its whole ``duration``, else 120 s).
        clearance: m of free room required around the body and the ball.

    Raises:
        ValueError: naming what overlaps what, and where.
    """
    import pymunk

    from snakelab.sim2d import SnakeParams

    p = snake if snake is not None else SnakeParams()
    x, y, yaw = check.array("start_pose", start_pose, (3,))
    cl = check.real("clearance", clearance, 0.0, 10.0, unit="m")
    space, flt = world.space, pymunk.ShapeFilter()

    def hit(xy, r):
        for q in space.point_query((float(xy[0]), float(xy[1])), r, flt):
            oid = getattr(q.shape, "object_id", None)
            if oid is not None:
                return oid
        return None

    # the body: head front to tail end, every 5 cm
    s = np.arange(-(p.n_modules - 0.5) * p.module_length, 0.5 * p.module_length + 1e-9, 0.05)
    for si in s:
        pt = (x + si * math.cos(yaw), y + si * math.sin(yaw))
        oid = hit(pt, p.module_width / 2 + cl)
        if oid is not None:
            raise ValueError(f"start_pose {tuple(map(float, (x, y, yaw)))} puts the snake's body "
                             f"into {type(world.objects[oid]).__name__.lower()} {oid} of the scene "
                             f"{world.name!r} at ({pt[0]:.2f}, {pt[1]:.2f}) m")
    ball = world.target
    if ball is None:
        raise ValueError(f"the scene {world.name!r} has no target to follow")
    if duration is None:
        duration = getattr(ball.path, "duration", None) or 120.0
    for t in np.arange(0.0, float(duration) + 1e-9, 0.1):
        xy = ball.position(t)
        oid = hit(xy, ball.radius + cl)
        if oid is not None:
            raise ValueError(f"the target's path runs into {type(world.objects[oid]).__name__.lower()} "
                             f"{oid} of the scene {world.name!r} at t = {t:.1f} s, "
                             f"({xy[0]:.2f}, {xy[1]:.2f}) m")


def obstacle_training_scenes() -> tuple[Callable, Callable]:
    """The mirrored pair of Fig. 6.13(b) (§6.4.1): an obstacle where the follower cuts a bend."""
    from snakelab.tasks.scenes import obstacle_training

    return (lambda: obstacle_training(mirrored=False), lambda: obstacle_training(mirrored=True))


def door_training_scenes() -> tuple[Callable, Callable]:
    """The mirrored pair of :func:`~snakelab.tasks.scenes.door_training`: a door right after a
    bend, its posts at the follower's sides (§6.4.4.3)."""
    from snakelab.tasks.scenes import door_training

    return (lambda: door_training(mirrored=False), lambda: door_training(mirrored=True))


def corridor_training_scenes() -> tuple[Callable, Callable]:
    """The mirrored pair of :func:`~snakelab.tasks.scenes.corridor_training`: the door pair's door
    extended into a corridor of :func:`~snakelab.tasks.scenes.corridor_length` (walls at both of
    the follower's sides for its whole body)."""
    from snakelab.tasks.scenes import corridor_training

    return (lambda: corridor_training(mirrored=False), lambda: corridor_training(mirrored=True))


def training_scenes(corridor: bool = False) -> tuple[Callable, ...]:
    """The scenes the avoidance network trains in by default: both mirrored pairs,
    :func:`obstacle_training_scenes` (an obstacle in the follower's way) and
    :func:`door_training_scenes` (obstacles at its sides), equal time on each (§6.4.1; see
    docs/conventions.md#avoidance).

    Args:
        corridor: also the mirrored corridor pair (:func:`corridor_training_scenes`), a third
            pair with equal time (not the default: measured for issue 22,
            docs/conventions.md#avoidance).

    Raises:
        TypeError: ``corridor`` not a bool.
    """
    if not isinstance(corridor, bool):
        raise TypeError(f"corridor must be a bool, got {corridor!r}")
    pairs = obstacle_training_scenes() + door_training_scenes()
    return pairs + corridor_training_scenes() if corridor else pairs
