"""Measurements on trajectories: circle fits, head-yaw amplitude, speed, path length,
distance from a track.

All functions take plain numpy arrays (SI units, rad) so they work on records of
:mod:`snakelab.sim2d`, :mod:`snakelab.gait.kinematics` or any other source.
"""

from snakelab.analysis.metrics import (CircleFit, fit_circle, forward_speed, path_length,
                                       track_deviation, whole_periods, yaw_amplitude)

__all__ = ["CircleFit", "fit_circle", "forward_speed", "path_length", "track_deviation",
           "whole_periods", "yaw_amplitude"]
