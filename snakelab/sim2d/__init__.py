"""The planar wheeled snake in pymunk and the world it moves in (thesis ch. 3, 6).

- :class:`Snake2D`, :class:`SnakeParams`, :class:`SnakeRecord`: the robot;
- :class:`World` with walls, obstacles and a moving red target ball (its tracks and the scenes
  that carry one are task content: :mod:`snakelab.tasks`);
- the eight-shaped maze (:func:`eight_maze`) and scene-building helpers;
- head sensors: :class:`Camera` (2.5-D), :class:`ProximitySensors`, :class:`DVS`;
- drawings: :func:`plot_top_view`, :func:`animate`, :func:`draw_world`.
"""

from snakelab.sim2d.draw import animate, draw_snake, plot_top_view
from snakelab.sim2d.snake import GRAVITY, Snake2D, SnakeParams, SnakeRecord
from snakelab.sim2d.world import Box, Contact, Cylinder, TargetBall, Wall, World
from snakelab.sim2d.sensors import (DVS, Camera, CameraParams, DVSParams, EventAccumulator,
                                    ProximityParams, ProximitySensors, cast_rays, dvs_events,
                                    red_mask)
from snakelab.sim2d.scenes import (EightMaze, add_boundary, draw_world, eight_maze, mirror_y,
                                   turtle_polyline)
from snakelab._compat import moved

# target tracks and the scenes that carry one moved to snakelab.tasks (one release of grace)
__getattr__ = moved(__name__, {
    **{n: "snakelab.tasks.tracks" for n in ("PolylinePath", "SinePath", "double_sine",
                                            "ladder_path", "training_sine", "zigzag_path")},
    **{n: "snakelab.tasks.scenes" for n in ("obstacle_training", "target_training",
                                            "tracking_arena", "two_rooms")}})

__all__ = [
    "GRAVITY", "Snake2D", "SnakeParams", "SnakeRecord", "animate", "draw_snake", "plot_top_view",
    "Box", "Contact", "Cylinder", "TargetBall", "Wall", "World",
    "DVS", "Camera", "CameraParams", "DVSParams", "EventAccumulator", "ProximityParams",
    "ProximitySensors", "cast_rays", "dvs_events", "red_mask",
    "EightMaze", "add_boundary", "draw_world", "eight_maze", "mirror_y", "turtle_polyline",
]
