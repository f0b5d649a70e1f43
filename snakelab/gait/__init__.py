"""Closed-form gaits (thesis ch. 3 and §7.2): pure numpy, no simulator.

- :class:`SlitheringParams`, :func:`joint_angles`, :func:`joint_rates`: the travelling wave
  with start-up damping, bias and body regulation (3.6–3.8, 3.17–3.18);
- serpentine curve (3.1–3.5);
- :func:`turning_radius`, :func:`bias_for_radius`, :func:`effective_length`: radius control
  with the corrected r = l_e/(N·C), and :func:`turning_radius_printed` (the erratum);
- :func:`head_compensation_angle`: head orientation compensation (3.19–3.24, own derivation);
- :func:`simulate_noslip_chain`: the ideal kinematic wheeled snake;
- :class:`Gait3DParams`, :func:`gait3d_joint_angles`, :func:`gait3d_preset`: (7.1);
- :class:`SidewindingSteering`: the steerable sidewinding gait (C_odd from a measured
  curvature table) and :func:`head_compensation_3d`, the 3-D head compensation from joint
  angles (beyond the thesis).
"""

from snakelab.gait.gait3d import Gait3DParams, gait3d_joint_angles, gait3d_preset
from snakelab.gait.head3d import (body_axis, head_axis_error, head_compensation_3d,
                                  module_frames, yaw_pitch_roll)
from snakelab.gait.head import (head_compensation_angle, head_compensation_coefficients,
                                head_relative_heading)
from snakelab.gait.kinematics import ChainTrajectory, chain_pose, simulate_noslip_chain
from snakelab.gait.params import JOINT_LIMIT, SlitheringParams
from snakelab.gait.serpentine import (body_profile, joint_angles, joint_rates,
                                      serpentine_angle, serpentine_curvature,
                                      serpentine_joint_angles, wave_amplitude, wave_phase)
from snakelab.gait.sidewinding import (STEERING_TABLE, SidewindingSteering, check_heading,
                                       wrap_angle)
from snakelab.gait.steering import (bias_for_radius, effective_length, module_angles,
                                    turning_radius, turning_radius_printed)

__all__ = [
    "JOINT_LIMIT", "SlitheringParams", "joint_angles", "joint_rates", "wave_phase",
    "body_profile", "serpentine_curvature", "serpentine_angle", "serpentine_joint_angles",
    "wave_amplitude", "module_angles", "effective_length", "turning_radius",
    "bias_for_radius", "turning_radius_printed", "head_compensation_angle",
    "head_compensation_coefficients", "head_relative_heading", "ChainTrajectory",
    "chain_pose", "simulate_noslip_chain", "Gait3DParams", "gait3d_joint_angles",
    "gait3d_preset", "SidewindingSteering", "STEERING_TABLE", "check_heading", "wrap_angle",
    "body_axis", "head_axis_error", "head_compensation_3d", "module_frames", "yaw_pitch_roll",
]
