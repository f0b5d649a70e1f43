"""Tasks: closed-loop runs of the whole controller hierarchy (thesis ch. 6, Fig. 6.1).

The floor between :mod:`snakelab.control` and the apps. A task is a world + robot + sensors +
reward + termination + metrics (:class:`Task`); a :class:`ControllerStack` is the hierarchy of
Fig. 6.1 (encoders → networks → decoder → selection → gait); an :class:`Environment` steps the
stack at the control period over the physics step and records a :class:`TaskRecord`; one
training loop (:func:`train`) runs episodes and delivers their end-of-episode rewards.

The house:

- :mod:`snakelab.tasks.registry`: one entry per task (name, section, parameters, task, network,
  stack, baselines, training, evaluation, shipped network, sweep), read by every tool;
  :func:`load_shipped`, :func:`load_network`, :func:`save_network` go through it;
- :mod:`snakelab.tasks.runner`: :class:`Environment`, :func:`run`, the bodies and the basic
  tasks (:class:`Locomotion`, :class:`Locomotion3D`, :class:`SceneTask`);
- :mod:`snakelab.tasks.training`: :func:`train`, the one training loop;
- :mod:`snakelab.tasks.stack`: the stages and :class:`Command`;
- :mod:`snakelab.tasks.common`: the stages several tasks share (radius limit, keeping pace, the
  offset teacher, the tracking gait, the steering stack);
- :mod:`snakelab.tasks.record`: :class:`RecordOptions`, :class:`TaskRecord`;
- :mod:`snakelab.tasks.tracks`: target tracks (eq. 6.1, Fig. 6.4) from any function or polyline;
- :mod:`snakelab.tasks.scenes`: the worlds with a target (Figs. 6.13, 6.14);
- :mod:`snakelab.tasks.locomotion`, :mod:`snakelab.tasks.transitions`: open-loop gait runs and
  gait switches (thesis ch. 3–4, §7.3);
- the three tasks of ch. 6, each a package with its task (``task``), its controller
  (``control``) and its registry entry's pieces (``entry``): :mod:`snakelab.tasks.tracking`
  (§6.3), :mod:`snakelab.tasks.avoidance` (§6.4, with its ``scenes``) and
  :mod:`snakelab.tasks.wall_following` (§6.5);
- beyond the thesis, :mod:`snakelab.tasks.tracking3d`: target tracking on the 3-D modular
  snake (issue 24; not yet in the registry, it ships no network).
"""

from snakelab.tasks import registry
from snakelab.tasks.locomotion import (CONTROLLERS_3D, SETTLE, head_yaw_amplitude, run_gait,
                                       run_gait_3d, steering_table_3d)
from snakelab.tasks.record import RecordOptions, TaskRecord
from snakelab.tasks.registry import TaskEntry, load_network, load_shipped, save_network
from snakelab.tasks.runner import (Environment, Locomotion, Locomotion3D, ModularBody, PlanarBody,
                                   SceneTask, Task, run)
from snakelab.tasks.scenes import obstacle_training, target_training, tracking_arena, two_rooms
from snakelab.tasks.stack import (Command, CommandSchedule, ControllerStack, FunctionEncoder,
                                  GaitStage, OnlyPathway, Pathway, SteeringDecoderStage)
from snakelab.tasks.tracks import (PolylinePath, ProfiledPath, SinePath, as_track, double_sine,
                                   evaluation_tracks, ladder_path, training_sine, zigzag_path)
from snakelab.tasks.training import train
from snakelab.tasks.transitions import (PLANAR_TRANSITION_GAIT, PLANAR_TRANSITION_SNAKE,
                                        SETPOINT_DT, SWITCH_BASE_GAIT, TRANSITION_3D_AMPLITUDE,
                                        TRANSITION_3D_FREQUENCY, TRANSITION_3D_GAITS,
                                        TRANSITION_3D_PERIOD, new_steady_ratio,
                                        planar_transitions, setpoints, startup_scan,
                                        switch_times, switched_run, switched_run_3d,
                                        transitions_3d)
from snakelab.tasks.avoidance import (AvoidanceEvaluation, AvoidanceParams,  # noqa: E402
                                      AvoidanceTraining, CowardNetwork, ObstacleSelection,
                                      TrackingWithAvoidance, avoidance_network, avoidance_stack,
                                      check_scene, choose_angle, coward_mask, evaluate_avoidance,
                                      hand_wired_network, make_selection, obstacle_reward,
                                      shipped_pair, train_avoidance)
from snakelab.tasks.tracking import (TargetTracking, TrackingEvaluation,  # noqa: E402
                                     TrackingParams, TrackingTraining, evaluate_tracking,
                                     tracking_network, tracking_stack, train_tracking)
from snakelab.tasks.wall_following import (  # noqa: E402
    PLAIN_SHADING_CHANGES, THESIS_TABLE_6_1, WallFollowing, WallFollowingEvaluation,
    WallFollowingParams, WallFollowingTraining, balance_weights, body_width, check_walls,
    evaluate_wall_following, track_length, train_wall_following, wall_following_baselines,
    wall_following_dvs, wall_following_network, wall_following_stack, wall_reward)

__all__ = [
    "Command", "CommandSchedule", "ControllerStack", "Environment", "FunctionEncoder",
    "GaitStage", "Locomotion", "Locomotion3D", "ModularBody", "OnlyPathway", "Pathway",
    "PlanarBody", "PolylinePath", "ProfiledPath", "RecordOptions", "SceneTask", "SinePath",
    "SteeringDecoderStage", "Task", "TaskRecord", "as_track", "double_sine", "evaluation_tracks",
    "ladder_path", "obstacle_training", "run",
    "target_training", "tracking_arena", "training_sine", "two_rooms", "zigzag_path", "train",
    # the registry
    "registry", "TaskEntry", "load_network", "load_shipped", "save_network",
    # open-loop runs (tasks.locomotion)
    "CONTROLLERS_3D", "SETTLE", "head_yaw_amplitude", "run_gait", "run_gait_3d",
    "steering_table_3d",
    # gait transitions (tasks.transitions)
    "PLANAR_TRANSITION_GAIT", "PLANAR_TRANSITION_SNAKE", "SETPOINT_DT", "SWITCH_BASE_GAIT",
    "TRANSITION_3D_AMPLITUDE", "TRANSITION_3D_FREQUENCY", "TRANSITION_3D_GAITS",
    "TRANSITION_3D_PERIOD", "new_steady_ratio", "planar_transitions", "setpoints",
    "startup_scan", "switch_times", "switched_run", "switched_run_3d", "transitions_3d",
    # target tracking (tasks.tracking)
    "TargetTracking", "TrackingEvaluation", "TrackingParams", "TrackingTraining",
    "evaluate_tracking", "tracking_network", "tracking_stack", "train_tracking",
    # tracking with obstacle avoidance (tasks.avoidance)
    "AvoidanceEvaluation", "AvoidanceParams", "AvoidanceTraining", "CowardNetwork",
    "ObstacleSelection", "TrackingWithAvoidance", "avoidance_network", "avoidance_stack",
    "check_scene", "choose_angle", "coward_mask", "evaluate_avoidance", "hand_wired_network",
    "make_selection", "obstacle_reward", "shipped_pair", "train_avoidance",
    # wall following (tasks.wall_following)
    "PLAIN_SHADING_CHANGES", "THESIS_TABLE_6_1", "WallFollowing", "WallFollowingEvaluation",
    "WallFollowingParams", "WallFollowingTraining", "balance_weights", "body_width",
    "check_walls", "evaluate_wall_following", "track_length", "train_wall_following",
    "wall_following_baselines", "wall_following_dvs", "wall_following_network",
    "wall_following_stack", "wall_reward",
]
