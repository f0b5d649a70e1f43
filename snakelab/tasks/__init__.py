"""Tasks: closed-loop runs of the whole controller hierarchy (thesis ch. 6, Fig. 6.1).

The floor between :mod:`snakelab.control` and the apps. A task is a world + robot + sensors +
reward + termination + metrics (:class:`Task`); a :class:`ControllerStack` is the hierarchy of
Fig. 6.1 (encoders → networks → decoder → selection → gait); an :class:`Environment` steps the
stack at the control period over the physics step and records a :class:`TaskRecord`.

- :mod:`snakelab.tasks.runner`: :class:`Environment`, :func:`run`, the bodies and the basic tasks
  (:class:`Locomotion`, :class:`Locomotion3D`, :class:`SceneTask`);
- :mod:`snakelab.tasks.stack`: the stages and :class:`Command`;
- :mod:`snakelab.tasks.record`: :class:`RecordOptions`, :class:`TaskRecord`;
- :mod:`snakelab.tasks.tracks`: target tracks (eq. 6.1, Fig. 6.4) from any function or polyline;
- :mod:`snakelab.tasks.scenes`: the worlds with a target (Figs. 6.13, 6.14);
- :mod:`snakelab.tasks.locomotion`: open-loop gait runs of the planar and the 3-D snake
  (:func:`run_gait`, :func:`head_yaw_amplitude`, :func:`run_gait_3d`);
- :mod:`snakelab.tasks.transitions`: gait switches of a running controller and the base gaits
  of the transition experiments (:func:`setpoints`, :func:`switched_run`,
  :func:`switched_run_3d`, …; thesis §4.3–4.4, §7.3);
- :mod:`snakelab.tasks.avoidance`: tracking with obstacle avoidance, the two sub-networks and
  the selector of §6.4 (:class:`TrackingWithAvoidance`, :class:`CowardNetwork`,
  :class:`ObstacleSelection`, Algorithms 2–3, :func:`train_avoidance`,
  :func:`evaluate_avoidance`, the shipped pair :func:`load_shipped_avoidance`);
- :mod:`snakelab.tasks.wall_following`: wall following with an event camera in the
  eight-shaped maze of §6.5 (:class:`WallFollowing`, :class:`WallFollowingParams`,
  :func:`train_wall_following`, :func:`evaluate_wall_following`, the baselines, the shipped
  network :func:`load_shipped_wall_following`).
"""

from snakelab.tasks.avoidance import (SHIPPED_AVOIDANCE, AvoidanceEvaluation, AvoidanceParams,
                                      AvoidanceTraining, CowardNetwork, ObstacleSelection,
                                      TrackingWithAvoidance, avoidance_network, avoidance_stack,
                                      check_scene, choose_angle, coward_mask, evaluate_avoidance,
                                      hand_wired_network, load_avoidance, load_shipped_avoidance,
                                      make_selection, obstacle_reward, save_avoidance,
                                      train_avoidance)
from snakelab.tasks.locomotion import (CONTROLLERS_3D, SETTLE, head_yaw_amplitude, run_gait,
                                       run_gait_3d)
from snakelab.tasks.record import RecordOptions, TaskRecord
from snakelab.tasks.runner import (Environment, Locomotion, Locomotion3D, ModularBody, PlanarBody,
                                   SceneTask, Task, run)
from snakelab.tasks.scenes import obstacle_training, target_training, tracking_arena, two_rooms
from snakelab.tasks.stack import (Command, CommandSchedule, ControllerStack, FunctionEncoder,
                                  GaitStage, OnlyPathway, Pathway, SteeringDecoderStage)
from snakelab.tasks.tracks import (PolylinePath, SinePath, as_track, double_sine, ladder_path,
                                   training_sine, zigzag_path)
from snakelab.tasks.wall_following import (
    PLAIN_SHADING_CHANGES, SHIPPED_WALL_FOLLOWING, THESIS_TABLE_6_1, EventRateEncoder,
    WallFollowing, WallFollowingEvaluation, WallFollowingParams, WallFollowingTraining,
    balance_weights, body_width, check_walls, evaluate_wall_following,
    load_shipped_wall_following, load_wall_following, save_wall_following, track_length,
    train_wall_following, wall_following_baselines, wall_following_dvs, wall_following_network,
    wall_following_stack, wall_reward)
from snakelab.tasks.transitions import (PLANAR_TRANSITION_GAIT, PLANAR_TRANSITION_SNAKE,
                                        SETPOINT_DT, SWITCH_BASE_GAIT, TRANSITION_3D_AMPLITUDE,
                                        TRANSITION_3D_FREQUENCY, TRANSITION_3D_GAITS,
                                        TRANSITION_3D_PERIOD, new_steady_ratio,
                                        planar_transitions, setpoints, startup_scan,
                                        switch_times, switched_run, switched_run_3d,
                                        transitions_3d)

__all__ = [
    "Command", "CommandSchedule", "ControllerStack", "Environment", "FunctionEncoder",
    "GaitStage", "Locomotion", "Locomotion3D", "ModularBody", "OnlyPathway", "Pathway",
    "PlanarBody", "PolylinePath", "RecordOptions", "SceneTask", "SinePath", "SteeringDecoderStage",
    "Task", "TaskRecord", "as_track", "double_sine", "ladder_path", "obstacle_training", "run",
    "target_training", "tracking_arena", "training_sine", "two_rooms", "zigzag_path",
    # open-loop runs (tasks.locomotion)
    "CONTROLLERS_3D", "SETTLE", "head_yaw_amplitude", "run_gait", "run_gait_3d",
    # gait transitions (tasks.transitions)
    "PLANAR_TRANSITION_GAIT", "PLANAR_TRANSITION_SNAKE", "SETPOINT_DT", "SWITCH_BASE_GAIT",
    "TRANSITION_3D_AMPLITUDE", "TRANSITION_3D_FREQUENCY", "TRANSITION_3D_GAITS",
    "TRANSITION_3D_PERIOD", "new_steady_ratio", "planar_transitions", "setpoints",
    "startup_scan", "switch_times", "switched_run", "switched_run_3d", "transitions_3d",
    # tracking with obstacle avoidance (tasks.avoidance)
    "AvoidanceEvaluation", "AvoidanceParams", "AvoidanceTraining", "CowardNetwork",
    "ObstacleSelection", "SHIPPED_AVOIDANCE", "TrackingWithAvoidance", "avoidance_network",
    "avoidance_stack", "check_scene", "choose_angle", "coward_mask", "evaluate_avoidance",
    "hand_wired_network", "load_avoidance", "load_shipped_avoidance", "make_selection",
    "obstacle_reward", "save_avoidance", "train_avoidance",
    # wall following (tasks.wall_following)
    "EventRateEncoder", "PLAIN_SHADING_CHANGES", "SHIPPED_WALL_FOLLOWING", "THESIS_TABLE_6_1",
    "WallFollowing", "WallFollowingEvaluation", "WallFollowingParams", "WallFollowingTraining",
    "balance_weights", "body_width", "check_walls", "evaluate_wall_following",
    "load_shipped_wall_following", "load_wall_following", "save_wall_following", "track_length",
    "train_wall_following", "wall_following_baselines", "wall_following_dvs",
    "wall_following_network", "wall_following_stack", "wall_reward",
]
