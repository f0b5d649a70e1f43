"""The planar wheeled snake in pymunk: :class:`Snake2D`, its records and drawings."""

from snakelab.sim2d.draw import animate, draw_snake, plot_top_view
from snakelab.sim2d.snake import GRAVITY, Snake2D, SnakeParams, SnakeRecord

__all__ = ["GRAVITY", "Snake2D", "SnakeParams", "SnakeRecord", "animate", "draw_snake",
           "plot_top_view"]
