"""The planar wheeled snake in pymunk and the world it moves in (thesis ch. 3, 6).

- :class:`Snake2D`, :class:`SnakeParams`, :class:`SnakeRecord`: the robot;
- :class:`World` with walls, obstacles and a moving red target ball (its tracks and the scenes
  that carry one are task content: :mod:`snakelab.tasks`);
- the eight-shaped maze (:func:`eight_maze`) and scene-building helpers;
- head sensors, one module each: :class:`Camera` (2.5-D, :mod:`~snakelab.sim2d.camera`),
  :class:`ProximitySensors` (:mod:`~snakelab.sim2d.proximity`), :class:`DVS`
  (:mod:`~snakelab.sim2d.dvs`), on the ray geometry of :mod:`~snakelab.sim2d.rays`;
- drawings: :func:`plot_top_view`, :func:`animate`, :func:`draw_world`.
"""

from snakelab.sim2d.draw import PLAYER_GLYPHS, animate, animation_html, draw_snake, plot_top_view
from snakelab.sim2d.snake import GRAVITY, Snake2D, SnakeParams, SnakeRecord
from snakelab.sim2d.world import Box, Contact, Cylinder, TargetBall, Wall, World
from snakelab.sim2d.rays import cast_rays, ray_circle_hits, ray_segment_hits
from snakelab.sim2d.camera import Camera, CameraParams, Shading, luminance, red_mask
from snakelab.sim2d.proximity import ProximitySensorParams, ProximitySensors
from snakelab.sim2d.dvs import DVS, DVSSensorParams, dvs_events, log_intensity
from snakelab.sim2d.scenes import (EightMaze, add_boundary, draw_world, eight_maze, mirror_y,
                                   turtle_polyline)

__all__ = [
    "GRAVITY", "PLAYER_GLYPHS", "Snake2D", "SnakeParams", "SnakeRecord", "animate", "animation_html",
    "draw_snake", "plot_top_view",
    "Box", "Contact", "Cylinder", "TargetBall", "Wall", "World",
    "Camera", "CameraParams", "DVS", "DVSSensorParams", "ProximitySensorParams",
    "ProximitySensors", "Shading", "cast_rays", "dvs_events", "log_intensity", "luminance",
    "ray_circle_hits", "ray_segment_hits", "red_mask",
    "EightMaze", "add_boundary", "draw_world", "eight_maze", "mirror_y", "turtle_polyline",
]
