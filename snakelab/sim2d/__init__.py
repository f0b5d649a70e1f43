"""The planar wheeled snake in pymunk and the world it moves in (thesis ch. 3, 6).

- :class:`Snake2D`, :class:`SnakeParams`, :class:`SnakeRecord`: the robot;
- :class:`World` with walls, obstacles and a moving red target ball; target paths;
- ready-made scenes (:func:`tracking_arena`, :func:`two_rooms`, :func:`eight_maze`, …);
- head sensors: :class:`Camera` (2.5-D), :class:`ProximitySensors`, :class:`DVS`;
- drawings: :func:`plot_top_view`, :func:`animate`, :func:`draw_world`.
"""

from snakelab.sim2d.draw import animate, draw_snake, plot_top_view
from snakelab.sim2d.snake import GRAVITY, Snake2D, SnakeParams, SnakeRecord
from snakelab.sim2d.world import (Box, Contact, Cylinder, PolylinePath, SinePath, TargetBall, Wall,
                                  World, double_sine, ladder_path, training_sine, zigzag_path)
from snakelab.sim2d.sensors import (DVS, Camera, CameraParams, DVSParams, EventAccumulator,
                                    ProximityParams, ProximitySensors, cast_rays, dvs_events,
                                    red_mask)
from snakelab.sim2d.scenes import (EightMaze, draw_world, eight_maze, obstacle_training,
                                   target_training, tracking_arena, two_rooms)

__all__ = [
    "GRAVITY", "Snake2D", "SnakeParams", "SnakeRecord", "animate", "draw_snake", "plot_top_view",
    "Box", "Contact", "Cylinder", "PolylinePath", "SinePath", "TargetBall", "Wall", "World",
    "double_sine", "ladder_path", "training_sine", "zigzag_path",
    "DVS", "Camera", "CameraParams", "DVSParams", "EventAccumulator", "ProximityParams",
    "ProximitySensors", "cast_rays", "dvs_events", "red_mask",
    "EightMaze", "draw_world", "eight_maze", "obstacle_training", "target_training",
    "tracking_arena", "two_rooms",
]
