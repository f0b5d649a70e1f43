"""Tasks: closed-loop runs of the whole controller hierarchy (thesis ch. 6, Fig. 6.1).

The floor between :mod:`snakelab.control` and the apps. A task is a world + robot + sensors +
controller stack + reward + termination + metrics, stepped at the control period over the
physics step.

- :mod:`~snakelab.tasks.locomotion`: open-loop gait runs of the planar and the 3-D snake
  (:func:`run_gait`, :func:`head_yaw_amplitude`, :func:`run_gait_3d`);
- :mod:`~snakelab.tasks.transitions`: gait switches of a running controller and the base gaits
  of the transition experiments (:func:`setpoints`, :func:`switched_run`,
  :func:`switched_run_3d`, …; thesis §4.3–4.4, §7.3).

Importing this package does not import MuJoCo; the 3-D runs load it when they start.
"""

from snakelab.tasks.locomotion import (CONTROLLERS_3D, SETTLE, head_yaw_amplitude, run_gait,
                                       run_gait_3d)
from snakelab.tasks.transitions import (PLANAR_TRANSITION_GAIT, PLANAR_TRANSITION_SNAKE,
                                        SETPOINT_DT, SWITCH_BASE_GAIT, TRANSITION_3D_AMPLITUDE,
                                        TRANSITION_3D_FREQUENCY, TRANSITION_3D_GAITS,
                                        TRANSITION_3D_PERIOD, new_steady_ratio,
                                        planar_transitions, setpoints, startup_scan,
                                        switch_times, switched_run, switched_run_3d,
                                        transitions_3d)

__all__ = [
    "CONTROLLERS_3D", "SETTLE", "head_yaw_amplitude", "run_gait", "run_gait_3d",
    "PLANAR_TRANSITION_GAIT", "PLANAR_TRANSITION_SNAKE", "SETPOINT_DT", "SWITCH_BASE_GAIT",
    "TRANSITION_3D_AMPLITUDE", "TRANSITION_3D_FREQUENCY", "TRANSITION_3D_GAITS",
    "TRANSITION_3D_PERIOD", "new_steady_ratio", "planar_transitions", "setpoints",
    "startup_scan", "switch_times", "switched_run", "switched_run_3d", "transitions_3d",
]
