"""Controllers that turn gait commands into servo set-points (thesis ch. 3, 4, 6.1)."""

from snakelab.control.gait_controller import SlitheringController

__all__ = ["SlitheringController"]
