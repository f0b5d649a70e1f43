"""Wall following with an event camera (thesis §6.5): the task
(:mod:`~snakelab.tasks.wall_following.task`) and its controller
(:mod:`~snakelab.tasks.wall_following.control`).

Saved networks are read and written through the task registry
(:func:`snakelab.tasks.load_shipped`, :func:`snakelab.tasks.load_network`,
:func:`snakelab.tasks.save_network`).
"""

from snakelab.coding.adapters import EventRateEncoder
from snakelab.tasks.wall_following.control import (SHIPPED_PLAIN, WallFollowingEvaluation,
                                                   WallFollowingTraining, balance_weights,
                                                   evaluate_wall_following, train_wall_following,
                                                   wall_following_baselines,
                                                   wall_following_encoder,
                                                   wall_following_network, wall_following_stack,
                                                   wall_following_variant)
from snakelab.tasks.wall_following.task import (DEFAULT_ENCODING, DEFAULT_SCENE, ERROR_FACTOR,
                                                FACE_STRIPE, LENGTH_TOLERANCE, PATHWAY,
                                                PLAIN_SHADING_CHANGES, TABLE_LENGTH,
                                                THESIS_TABLE_6_1, WALL_SCENES, WALL_VARIANTS,
                                                WallFollowing, WallFollowingParams, body_width,
                                                check_walls, track_length, wall_following_dvs,
                                                wall_reward)

__all__ = ["DEFAULT_ENCODING", "DEFAULT_SCENE", "ERROR_FACTOR", "FACE_STRIPE", "LENGTH_TOLERANCE",
           "SHIPPED_PLAIN", "TABLE_LENGTH",
           "WALL_SCENES", "WALL_VARIANTS", "wall_following_encoder", "wall_following_variant",
           "EventRateEncoder", "PATHWAY", "PLAIN_SHADING_CHANGES", "THESIS_TABLE_6_1", "WallFollowing",
           "WallFollowingEvaluation", "WallFollowingParams", "WallFollowingTraining",
           "balance_weights", "body_width", "check_walls", "evaluate_wall_following",
           "track_length", "train_wall_following", "wall_following_baselines",
           "wall_following_dvs", "wall_following_network", "wall_following_stack", "wall_reward"]
