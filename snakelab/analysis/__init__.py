"""Measurements on trajectories and records (thesis Figs. 3.3–3.8, 4.9–4.12, 7.2–7.3).

All functions take plain numpy arrays (SI units, rad) so they work on records of
:mod:`snakelab.sim2d`, :mod:`snakelab.sim3d`, :mod:`snakelab.gait.kinematics` or any other
source.

- :mod:`~snakelab.analysis.metrics`: circle fits and the turning circle of a steered snake,
  head-yaw amplitude, speed, path length, distance from a track;
- :mod:`~snakelab.analysis.transitions`: the peak-torque ratio of a gait transition;
- :mod:`~snakelab.analysis.motion3d`: how the 3-D snake moves relative to its own body
  (speeds along and across the body axis, head roll, the turning of the gait-averaged path,
  the head's sway in yaw, pitch and roll).
"""

from snakelab.analysis.metrics import (CircleFit, TurningCircle, fit_circle, forward_speed,
                                       path_length, track_deviation, turning_circle,
                                       whole_periods, yaw_amplitude)
from snakelab.analysis.motion3d import (HeadSway, LocomotionSpeeds, PathTurning,
                                        head_angles_detrended, head_roll_turns,
                                        head_sway, locomotion_speeds, path_turning,
                                        sideways_speed)
from snakelab.analysis.transitions import torque_load, transition_torque_ratio

__all__ = ["CircleFit", "HeadSway", "LocomotionSpeeds", "PathTurning", "head_angles_detrended", "head_sway", "path_turning", "TurningCircle", "fit_circle", "forward_speed",
           "head_roll_turns", "locomotion_speeds", "path_length", "sideways_speed",
           "torque_load", "track_deviation", "transition_torque_ratio", "turning_circle",
           "whole_periods", "yaw_amplitude"]
