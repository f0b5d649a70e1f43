"""Target tracking (thesis §6.3): the task (:mod:`~snakelab.tasks.tracking.task`) and its
controller (:mod:`~snakelab.tasks.tracking.control`).

The stages the tracking task shares with the other tasks live in :mod:`snakelab.tasks.common`
and its encoder in :mod:`snakelab.coding.adapters`; since this is where the thesis brings them
in (eqs. 6.2–6.3, the speed stage, the gait), they can be imported from here too.

Saved networks are read and written through the task registry
(:func:`snakelab.tasks.load_shipped`, :func:`snakelab.tasks.load_network`,
:func:`snakelab.tasks.save_network`).
"""

from snakelab.coding.adapters import MaskEncoder
from snakelab.tasks.common import (KeepPace, OffsetTeacher, RadiusLimit, apparent_distance,
                                   target_offset, tracking_gait, tracking_reward)
from snakelab.tasks.tracking.control import (TrackingEvaluation, TrackingTraining,
                                             baseline_networks, braitenberg_weights,
                                             evaluate_tracking, track_steps, tracking_network,
                                             tracking_stack, train_tracking)
from snakelab.tasks.tracking.task import (ARENA_RADIUS, MAX_TARGET_SPEED, TRAINING,
                                          TargetTracking, TrackingParams, check_track)

__all__ = ["ARENA_RADIUS", "MAX_TARGET_SPEED", "TRAINING", "TargetTracking",
           "TrackingEvaluation", "TrackingParams", "TrackingTraining", "baseline_networks",
           "braitenberg_weights", "check_track", "evaluate_tracking", "track_steps",
           "tracking_network", "tracking_stack", "train_tracking",
           # shared with the other tasks (tasks.common, coding.adapters)
           "KeepPace", "MaskEncoder", "OffsetTeacher", "RadiusLimit", "apparent_distance",
           "target_offset", "tracking_gait", "tracking_reward"]
