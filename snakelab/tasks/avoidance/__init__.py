"""Tracking with obstacle avoidance (thesis §6.4): the task
(:mod:`~snakelab.tasks.avoidance.task`), its scenes (:mod:`~snakelab.tasks.avoidance.scenes`),
its controller (:mod:`~snakelab.tasks.avoidance.control`) and the selection of Algorithm 3
(:mod:`~snakelab.tasks.avoidance.selection`).

Saved networks are read and written through the task registry
(:func:`snakelab.tasks.load_shipped`, :func:`snakelab.tasks.load_network`,
:func:`snakelab.tasks.save_network`); :func:`shipped_pair` loads the shipped tracking and
avoidance networks together.
"""

from snakelab.coding.adapters import ProximityInput
from snakelab.tasks.avoidance.control import (AvoidanceEvaluation, AvoidanceTraining,
                                              CowardNetwork, avoidance_network, avoidance_stack,
                                              coward_mask, evaluate_avoidance, hand_wired_network,
                                              shipped_pair, train_avoidance, training_environment)
from snakelab.tasks.avoidance.scenes import (LEFT_SENSORS, RIGHT_SENSORS, check_scene,
                                             corridor_training_scenes, door_training_scenes, obstacle_training_scenes,
                                             training_scenes)
from snakelab.tasks.avoidance.selection import (SELECTIONS, ObstacleSelection, TrackingFirst,
                                                choose_angle, make_selection)
from snakelab.tasks.avoidance.task import (LOSS_CREDIT, TERMINAL_DOPAMINE, AvoidanceParams,
                                           TrackingWithAvoidance, heading_error, obstacle_reward,
                                           terminal_dopamine)

__all__ = ["AvoidanceEvaluation", "AvoidanceParams", "AvoidanceTraining", "CowardNetwork",
           "LEFT_SENSORS", "LOSS_CREDIT", "ObstacleSelection", "RIGHT_SENSORS", "SELECTIONS",
           "TERMINAL_DOPAMINE", "TrackingFirst", "TrackingWithAvoidance", "avoidance_network",
           "avoidance_stack", "check_scene", "choose_angle", "corridor_training_scenes", "coward_mask",
           "door_training_scenes", "evaluate_avoidance", "hand_wired_network", "heading_error",
           "make_selection", "obstacle_reward", "obstacle_training_scenes", "ProximityInput", "shipped_pair",
           "terminal_dopamine", "train_avoidance", "training_environment", "training_scenes"]
