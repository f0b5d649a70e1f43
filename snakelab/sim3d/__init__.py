"""The 3-D modular snake in MuJoCo (thesis ch. 7, §7.1–7.2).

- :class:`ModularSnakeParams`: the robot (13 actuated modules + head, Ø 60 mm, 0.70 m, 2 kg,
  alternating lateral/dorsal joints, ±90°, DS1509MG servos through a 3.71 : 1 gearbox, thesis
  Table 7.1) and the numerics (2 ms physics, 50 ms control step);
- :func:`build_mjcf`, :func:`build_model`: the procedural MJCF;
- :class:`Snake3D`: ``step(joint_targets)`` per 50 ms control step, speed- and torque-limited PD
  servos, sensors, records, off-screen frames from the ``tracking`` and ``head`` cameras;
- :func:`check_gait`: does a gait of eq. (7.1) fit the robot.

The controllers that drive it live one floor up, in :mod:`snakelab.control`
(:class:`~snakelab.control.Gait3DController`, :class:`~snakelab.control.CPG3DController`);
the measurements of a run in :mod:`snakelab.analysis` (:func:`~snakelab.analysis.locomotion_speeds`,
:func:`~snakelab.analysis.head_roll_turns`).

Importing this package chooses MuJoCo's off-screen OpenGL backend *before* ``mujoco`` is
imported (``MUJOCO_GL``: a value already set is kept; else ``egl``, then ``osmesa``); see
:mod:`snakelab.sim3d._gl`. Units: SI, rad.
"""

from snakelab.sim3d._gl import select_gl_backend

GL_BACKEND = select_gl_backend()

from snakelab.sim3d.params import (ModularSnakeParams, servo_speed_rad_s,  # noqa: E402
                                   servo_torque_nm)
from snakelab.sim3d.mjcf import build_mjcf, build_model, joint_axes  # noqa: E402
from snakelab.sim3d.render import gl_backend, make_renderer, rendering_available  # noqa: E402
from snakelab.sim3d.sim import (CAMERAS, SimulationError, Snake3D, Snake3DRecord,  # noqa: E402
                                check_gait)

__all__ = [
    "GL_BACKEND", "ModularSnakeParams", "servo_torque_nm", "servo_speed_rad_s", "build_mjcf",
    "build_model", "joint_axes", "gl_backend", "make_renderer", "rendering_available",
    "CAMERAS", "Snake3D", "Snake3DRecord", "SimulationError", "check_gait",
]

