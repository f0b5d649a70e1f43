"""Target tracking on the 3-D modular snake (beyond the thesis; issue 24): the task
(:mod:`~snakelab.tasks.tracking3d.task`) and its controller
(:mod:`~snakelab.tasks.tracking3d.control`), judged by R13. Registered as
``"tracking-3d"`` (:mod:`~snakelab.tasks.tracking3d.entry`: train, summarise, sweep, evaluate;
``snakelab train tracking-3d``) with a shipped network, seed 0 of R13's full run (R13 met in 5 of
5 seeds: docs/conventions.md#tracking-3d).
"""

from snakelab.tasks.tracking3d.control import (PLANAR_FILTER_GAIN, CurvatureGait, StandCentred,
                                               StandClose,
                                               Tracking3DEvaluation, Tracking3DTraining,
                                               evaluate_tracking_3d, planar_full_bias,
                                               tracking_3d_network, tracking_3d_stack,
                                               train_tracking_3d)
from snakelab.tasks.tracking3d.task import (FOLLOW_WINDOW, GAIT_PACE, SENSORS, TEST_SHAPES,
                                            TRAINING_3D, Tracking3D, Tracking3DParams,
                                            check_track_3d, pace_probes_3d, scaled_shape_3d,
                                            scaled_shapes_3d, track_seconds, training_sine_3d)

__all__ = ["CurvatureGait", "FOLLOW_WINDOW", "GAIT_PACE", "PLANAR_FILTER_GAIN", "SENSORS",
           "StandCentred", "StandClose", "TEST_SHAPES", "TRAINING_3D", "Tracking3D",
           "Tracking3DEvaluation", "Tracking3DParams", "Tracking3DTraining", "check_track_3d",
           "evaluate_tracking_3d", "pace_probes_3d", "planar_full_bias", "scaled_shape_3d",
           "scaled_shapes_3d", "track_seconds", "tracking_3d_network", "tracking_3d_stack",
           "train_tracking_3d", "training_sine_3d"]
