"""The 3-D modular snake in MuJoCo (thesis ch. 7, SPEC §6).

- :class:`ModularSnakeParams`: the robot (13 actuated modules + head, Ø 60 mm, 0.70 m, 2 kg,
  alternating lateral/dorsal joints, ±90°, DS1509MG servos through a 3.71 : 1 gearbox) and the
  numerics (2 ms physics, 50 ms control step);
- :func:`build_mjcf`, :func:`build_model`: the procedural MJCF;
- :class:`Snake3D`: ``step(joint_targets)`` per 50 ms control step, speed- and torque-limited PD
  servos, sensors, records, off-screen frames from the ``tracking`` and ``head`` cameras;
- :class:`Gait3DController`: the extended gait equation (7.1) as a controller;
- :func:`locomotion_speeds`: speeds along and across the body axis.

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
from snakelab.sim3d.sim import (CAMERAS, Gait3DController, LocomotionSpeeds,  # noqa: E402
                                SimulationError, Snake3D, Snake3DRecord, check_gait,
                                locomotion_speeds)

__all__ = [
    "GL_BACKEND", "ModularSnakeParams", "servo_torque_nm", "servo_speed_rad_s", "build_mjcf",
    "build_model", "joint_axes", "gl_backend", "make_renderer", "rendering_available",
    "CAMERAS", "Snake3D", "Snake3DRecord", "SimulationError", "Gait3DController", "check_gait",
    "LocomotionSpeeds", "locomotion_speeds",
]
