"""Tracking with obstacle avoidance, the task: keep a red ball in view among walls and
obstacles (thesis §6.4, Table A.4, Algorithm 2).

The task's content, apart from its controller (:mod:`snakelab.tasks.avoidance.control`) and
its scenes (:mod:`snakelab.tasks.avoidance.scenes`, :mod:`snakelab.tasks.scenes`):

**Description.** A red ball moves along a path through a scene with walls and obstacles (the
training pairs of Fig. 6.13(b) and the door pair; the unseen two rooms of Fig. 6.14); the
planar snake must keep it in view and touch nothing.

**Observation.** What the tracking task observes (``"image"``, ``"mask"``, ``"offset"``,
``"distance"``, ``"target"``, ``"true_distance"``, ``"head_pose"``) and the five proximity
rays (``"proximity"``, m, 0.1–1 m: :class:`~snakelab.sim2d.ProximitySensors`, §6.4.2, Fig.
6.12), which output's sensors see an obstacle (``"obstacle_sides"``: the left output hears the
right sensors and vice versa), whether one is detected (``"obstacle"``), the heading error
(``"heading_error"``, rad, Fig. 6.18) and the collisions so far (``"collisions"``). The forward
ray is read and recorded but not fed to a network (the speed stage reads the distance to the
target from the camera, as in the tracking task).

**Command.** The turning bias of the pathway Algorithm 3 selects, and the speed stage's
frequency.

**Reward.** The tracking pathway's, every control step (eq. 6.3). The avoidance pathway's is
event based (Algorithm 2, :meth:`TrackingWithAvoidance.episode_rewards`): nothing during the
episode; at its end, only an output whose inputs saw an obstacle within the last
``evade_window`` control steps gets a reward: +1 if the episode ended in a collision (it should
turn away sooner), −1 if it ended because the target was lost (it turned away too much), 0
otherwise (``AvoidanceParams(loss_credit=...)``: readings of when a lost target earns the
−1, measured for issue 22). The window is 2 s by default: the 1 s (20 steps) the target must
stay out of view before it counts as lost, plus the eligibility trace's τ_c = 1 s, the time
over which the reward can still credit the synapses that caused the loss. The training loop
delivers it after the episode, in 1 s of silent input (5 τ_n, the dopamine is then spent). It
carries the dopamine of a whole episode (:func:`terminal_dopamine`): λ·r·T for an episode of
T control steps, as much as the reward r given at every step of the episode would carry. With
one step's λ·r (``AvoidanceParams(terminal_dopamine="step")``) a rewarded episode moves a
weight by less than 1 pA against Table A.4's 500 pA start, and 20,000 steps of training leave
the network as it began (docs/conventions.md#avoidance).

**Start.** Each episode runs in the scene trained on least so far (§6.4.1, ``balanced``), the
snake at the scene's start pose.

**Episode end.** A collision (a ``begin`` contact between any module and any wall or obstacle,
:meth:`snakelab.sim2d.World.collisions`) in training (``"collision"``), the target out of view
for 20 control steps (``"target lost"``), or the path's end plus ``tail`` s (``"step limit"``).

**Parameters.** :class:`AvoidanceParams`.

Units: m, s, rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from snakelab import _validate as check
from snakelab.tasks.avoidance.scenes import LEFT_SENSORS, RIGHT_SENSORS, check_scene, training_scenes
from snakelab.tasks.common import OffsetTeacher, apparent_distance, target_offset
from snakelab.tasks.runner import SceneTask

__all__ = ["AvoidanceParams", "LOSS_CREDIT", "TERMINAL_DOPAMINE", "TrackingWithAvoidance",
           "heading_error",
           "obstacle_reward", "terminal_dopamine"]


def obstacle_reward(termination: str | None, detected) -> np.ndarray:
    """The obstacle reward of Algorithm 2 for the two outputs (left, right) at an episode's end.

    Args:
        termination: why the episode ended: ``"collision"``, ``"target lost"``, anything else
            (step limit, path end) or ``None`` (not ended: no reward).
        detected: (2,) bools, whether each output's inputs saw an obstacle (the left output
            hears the right sensors and vice versa).

    Returns:
        (2,) rewards: +1 for a collision, −1 for a lost target, to the outputs that saw an
        obstacle; 0 elsewhere.
    """
    det = np.asarray(detected, dtype=bool).reshape(-1)
    if det.shape != (2,):
        raise ValueError(f"detected must hold 2 flags (left, right output), got shape {det.shape}")
    value = {"collision": 1.0, "target lost": -1.0}.get(termination, 0.0)
    return np.where(det, value, 0.0)


def heading_error(head_pose, target_xy) -> float:
    """rad in [0, π]: the angle between the head's heading and the direction to the target
    (Fig. 6.18)."""
    x, y, yaw = head_pose
    a = math.atan2(target_xy[1] - y, target_xy[0] - x) - yaw
    return abs(math.atan2(math.sin(a), math.cos(a)))


#: How much dopamine the terminal reward carries (:attr:`AvoidanceParams.terminal_dopamine`).
TERMINAL_DOPAMINE = ("episode", "step", "seen")

#: When a lost target earns Algorithm 2's −1 (:attr:`AvoidanceParams.loss_credit`).
LOSS_CREDIT = ("printed", "avoiding", "overruling")


@dataclass(frozen=True)
class AvoidanceParams:
    """Parameters of the tracking-with-avoidance task (thesis §6.4, Table A.4).

    Attributes:
        sensor_range: m, d_max of the proximity sensors (Table A.4: 1).
        min_range: m, closer readings read this (Table A.4: 0.1).
        lost_steps: control steps out of view that count as the target lost (20, as in §6.3).
        evade_window: control steps before the end in which a side's sensors must have seen an
            obstacle for its output to be rewarded (40 = 2 s; see the module docstring).
        end_on_collision: a collision ends the episode (training); ``False`` counts collisions
            and runs on (evaluation).
        tail: s the episode runs on after the target has reached the end of its path.
        max_steps: a step limit (``None``: the path's duration plus ``tail``).
        gamma: steepness of the tracking reward (eq. 6.3; for a plastic tracking network).
        control_period: s (Table A.2: 0.05).
        balanced: run each episode in the scene trained on least so far (§6.4.1); ``False``:
            the scenes in turn.
        terminal_dopamine: how much dopamine Algorithm 2's terminal reward r carries:
            ``"episode"`` (default) λ·r·T, as much as a reward r given at each of the episode's
            T control steps would carry; ``"step"`` λ·r, one control step's; ``"seen"``
            λ·r·S for an output whose inputs saw an obstacle in S of the episode's control
            steps, as much as a reward r at each step that output "received a input" (§6.4.3.1)
            would carry (measured for issue 22, not the default). See
            docs/conventions.md#avoidance.
        loss_credit: when a lost target earns the −1 (to the outputs that saw an obstacle, as
            printed): ``"printed"`` (default, Algorithm 2) always; ``"avoiding"`` only if the
            avoidance command steered in the ``loss_window`` control steps before the target
            left the view or after, turning away from the side the target was last seen on
            (§6.4.3.1: "the robot looses sight while avoiding an obstacle"), else 0;
            ``"overruling"`` as ``"avoiding"``, and that avoidance command also turned further
            than the tracking command of the same step (the −1 "prevents" the avoidance that
            turns "away as much as possible", §6.4.3.1). Measured for issue 22, not the
            default (docs/conventions.md#avoidance).
        loss_window: control steps ≥ 1 before the target left the view that ``loss_credit``
            looks back (20 = 1 s, τ_c); ignored by ``"printed"``.
    """

    sensor_range: float = 1.0
    min_range: float = 0.1
    lost_steps: int = 20
    evade_window: int = 40
    end_on_collision: bool = True
    tail: float = 5.0
    max_steps: int | None = None
    gamma: float = 8.0
    control_period: float = 0.05
    balanced: bool = True
    terminal_dopamine: str = "episode"
    loss_credit: str = "printed"
    loss_window: int = 20

    def __post_init__(self) -> None:
        check.real("sensor_range", self.sensor_range, 0.0, 100.0, lo_open=True, unit="m")
        check.real("min_range", self.min_range, 0.0, 100.0, unit="m")
        if not self.min_range < self.sensor_range:      # one of the two set too far: say both
            raise ValueError(f"sensor_range must exceed min_range (closer readings read "
                             f"min_range), got sensor_range {self.sensor_range!r} m and "
                             f"min_range {self.min_range!r} m")
        check.real("min_range", self.min_range, 0.0, self.sensor_range, hi_open=True, unit="m")
        check.integer("lost_steps", self.lost_steps, lo=1)
        check.integer("evade_window", self.evade_window, lo=1)
        check.real("tail", self.tail, 0.0, 1e4, unit="s")
        if self.max_steps is not None:
            check.integer("max_steps", self.max_steps, lo=1)
        check.real("gamma", self.gamma, 0.0, 1e3, lo_open=True)
        check.real("control_period", self.control_period, 0.0, 10.0, lo_open=True, unit="s")
        if self.terminal_dopamine not in TERMINAL_DOPAMINE:
            raise ValueError(f"terminal_dopamine must be one of {TERMINAL_DOPAMINE}, got "
                             f"{self.terminal_dopamine!r}")
        if not isinstance(self.loss_credit, str) or self.loss_credit not in LOSS_CREDIT:
            raise ValueError(f"loss_credit must be one of {LOSS_CREDIT}, got "
                             f"{self.loss_credit!r}")
        check.integer("loss_window", self.loss_window, lo=1)
        for name in ("end_on_collision", "balanced"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise TypeError(f"{name} must be a bool, got {getattr(self, name)!r}")


class TrackingWithAvoidance(SceneTask):
    """Target tracking among obstacles (thesis §6.4) on the planar snake (module docstring:
    its observation, rewards, start and episode end).

    Args:
        scenes: functions returning a fresh scene each (a :class:`~snakelab.sim2d.World` with a
            target and no snake, its start pose in ``extras["start_pose"]``); default the
            two mirrored pairs of :func:`~snakelab.tasks.avoidance.scenes.training_scenes`.
            Each is built once here and checked
            (:func:`~snakelab.tasks.avoidance.scenes.check_scene`).
        params: :class:`AvoidanceParams`.
        camera: the head camera (default 64×64, 90°).
        snake: the robot's parameters.
        mask: the target-pixel function (default :func:`snakelab.sim2d.red_mask`).

    Raises:
        ValueError: a scene whose obstacles overlap the start pose or the target's path.
    """

    def __init__(self, scenes: Sequence[Callable] | Callable | None = None,
                 params: AvoidanceParams | None = None, camera=None, snake=None,
                 mask: Callable | None = None) -> None:
        from snakelab.sim2d import Camera, ProximitySensorParams, ProximitySensors, red_mask

        self.params = params if params is not None else AvoidanceParams()
        if not isinstance(self.params, AvoidanceParams):
            raise TypeError(f"params must be AvoidanceParams, got {type(self.params).__name__}")
        scenes = training_scenes() if scenes is None else scenes
        if callable(scenes):
            scenes = (scenes,)
        if isinstance(scenes, (str, bytes)) or not hasattr(scenes, "__iter__"):
            raise TypeError(f"scenes must be a function returning a World, or a sequence of "
                            f"them, got {type(scenes).__name__}")
        self.scenes = tuple(scenes)
        if not self.scenes or not all(callable(s) for s in self.scenes):
            raise TypeError("scenes must be a function returning a World, or a sequence of them")
        for i, s in enumerate(self.scenes):
            w = s()
            try:
                check_scene(w, w.extras.get("start_pose", (0.0, 0.0, 0.0)), snake)
            except ValueError as exc:
                raise ValueError(f"scenes[{i}] cannot be run: {exc}") from exc
        self.camera = camera if camera is not None else Camera()
        self.mask = mask if mask is not None else red_mask
        p = self.params
        self.proximity = ProximitySensors(ProximitySensorParams(min_range=p.min_range,
                                                                max_range=p.sensor_range))
        self.steps_per_scene = np.zeros(len(self.scenes), dtype=int)
        self.scene_index = 0
        self.episodes_started = 0
        super().__init__(self._build, sensors={}, control_period=p.control_period, snake=snake)

    def __repr__(self) -> str:
        return (f"TrackingWithAvoidance({len(self.scenes)} scenes, params={self.params!r}, "
                f"episodes_started={self.episodes_started})")

    def _build(self):
        return self.scenes[self.scene_index]()

    def initialize_episode(self, rng):
        n = len(self.scenes)
        if self.params.balanced:
            self.scene_index = int(np.argmin(self.steps_per_scene))
        else:
            self.scene_index = self.episodes_started % n
        self.episodes_started += 1
        world = super().initialize_episode(rng)
        duration = getattr(world.target.path, "duration", None) or 120.0
        p = self.params
        self.max_steps = p.max_steps or int(round((duration + p.tail) / p.control_period))
        self.teacher = OffsetTeacher(p.gamma)
        self._steps = 0                           # control steps begun
        self._seen = np.full(2, -10**9)           # last step each output's inputs saw an obstacle
        self._seen_steps = np.zeros(2, dtype=int)  # control steps each output's inputs saw one
        self._last_sides = np.zeros(2, dtype=int)
        self._away = -10**9                       # last step the avoidance command turned away
        self._stats = dict(errors=[], collisions=[], path=0.0, last_xy=None)
        return world

    # -- reading ------------------------------------------------------------------------------
    def observe(self, body) -> dict[str, Any]:
        pose = body.head_pose
        world = body.world
        image = self.camera.render(world, pose)
        mask = self.mask(image)
        target = world.target_xy
        prox = self.proximity.read(world, pose)
        near = prox < self.params.sensor_range
        seen = np.array([near[list(RIGHT_SENSORS)].any(), near[list(LEFT_SENSORS)].any()])
        return {"time": body.time, "head_pose": pose, "image": image, "mask": mask,
                "offset": target_offset(mask),
                "distance": apparent_distance(mask, world.target.radius, self.camera.params.fov),
                "target": target, "true_distance": float(np.hypot(*(target - pose[:2]))),
                "proximity": prox, "obstacle_sides": seen, "obstacle": bool(seen.any()),
                "heading_error": heading_error(pose, target),
                "collisions": len(world.collisions())}

    def rewards(self, body, observation) -> dict[str, Any]:
        # Algorithm 2: nothing during the episode; the terminal reward is episode_rewards'
        return {"tracking": self.teacher.reward(), "avoidance": np.zeros(2)}

    def termination(self, body, observation) -> str | None:
        if self.params.end_on_collision and observation["collisions"] > 0:
            return "collision"
        if self.teacher.lost >= self.params.lost_steps:
            return "target lost"
        if self._steps - 1 >= self.max_steps:
            return "step limit"
        return None

    def terminal_reward(self, termination: str | None) -> np.ndarray:
        """Algorithm 2's reward (left, right output) for an episode that ended for
        ``termination`` now: :func:`obstacle_reward` to the outputs whose inputs saw an obstacle
        within the last ``evade_window`` control steps; 0 for an episode not ended."""
        if termination is None:
            return np.zeros(2)
        detected = (self._steps - 1 - self._seen) <= self.params.evade_window
        if termination == "target lost" and not self._loss_credited():
            return np.zeros(2)
        return obstacle_reward(termination, detected)

    def _loss_credited(self) -> bool:
        """Whether a target lost now earns the −1 under ``loss_credit``: the avoidance command
        turned away (:meth:`after_control`) within ``loss_window`` steps before the target
        left the view, or since."""
        p = self.params
        if p.loss_credit == "printed":
            return True
        left_view = self._steps - 1 - self.teacher.lost     # the last step it was seen
        return self._away >= left_view - p.loss_window

    def after_control(self, body, observation, result) -> None:
        """Remember the step in which the avoidance command steered away from the side the
        target was last seen on (and, for ``loss_credit="overruling"``, turned further than
        the tracking command); count the step in its scene (a step taken: an episode's last
        observation, which ends it, is not one)."""
        self.steps_per_scene[self.scene_index] += 1
        if self.params.loss_credit == "printed" or result.selected != "avoidance":
            return
        beta = result.commands["avoidance"].bias
        side = self.teacher.d_last               # > 0: last seen right of centre
        if beta is None or beta == 0 or side == 0 or np.sign(beta) != np.sign(side):
            return                                # + turns left: away from the right is +
        if self.params.loss_credit == "overruling":
            alpha = result.commands["tracking"].bias if "tracking" in result.commands else None
            if alpha is not None and abs(beta) <= abs(alpha):
                return
        self._away = self._steps - 1

    def episode_rewards(self, record) -> dict[str, Any]:
        """Algorithm 2's terminal reward for the avoidance pathway, with the dopamine of the
        whole episode (:func:`terminal_dopamine`)."""
        return {"avoidance": terminal_dopamine(self.terminal_reward(record.termination),
                                               record.steps, self.params.terminal_dopamine,
                                               seen=self._acted_seen(record.steps))}

    def _acted_seen(self, steps: int) -> np.ndarray:
        """Control steps each output's inputs saw an obstacle, counting only the ``steps``
        steps acted on (an episode's last observation, the one that ended it, is not)."""
        seen = self._seen_steps - (self._last_sides if self._steps > steps else 0)
        return np.clip(seen, 0, steps)

    def metrics(self, record, body) -> dict[str, Any]:
        """Per episode: the heading error every control step (rad) and its mean, the collisions
        (count and (t, module, object id, x, y) of each), the step at which the target was
        lost (``None``: kept), the scene index, the head's path length (m) and the terminal
        reward of Algorithm 2 (left, right output)."""
        st = self._stats
        e = np.asarray(st["errors"])[:len(record.t)]     # the final observation was not acted on
        lost_at = record.steps if record.termination == "target lost" else None
        return {"heading_error": e, "mean_heading_error": float(e.mean()) if e.size else math.nan,
                "collisions": len(st["collisions"]), "collision_events": list(st["collisions"]),
                "lost_at": lost_at, "kept": lost_at is None,
                "scene": self.scene_index, "path_length": st["path"],
                "terminal_reward": self.terminal_reward(record.termination)}

    # -- bookkeeping ----------------------------------------------------------------------------
    def after_observe(self, body, observation) -> None:
        st = self._stats
        self._seen[observation["obstacle_sides"]] = self._steps
        st["errors"].append(observation["heading_error"])
        xy = observation["head_pose"][:2]
        if st["last_xy"] is not None:
            st["path"] += float(np.hypot(*(xy - st["last_xy"])))
        st["last_xy"] = xy.copy()
        for c in body.world.collisions()[len(st["collisions"]):]:
            at = body.snake.positions[c.module]
            st["collisions"].append((c.t, c.module, c.object_id, float(at[0]), float(at[1])))

    def before_step(self, body, observation) -> None:
        self._last_sides = np.asarray(observation["obstacle_sides"], dtype=int)
        self._seen_steps += self._last_sides
        self._steps += 1
        self.teacher.observe(observation["offset"])


def terminal_dopamine(reward, steps: int, mode: str = "episode", seen=None) -> np.ndarray:
    """The reward to write into the network at an episode's end (:meth:`CowardNetwork.deliver`).

    Args:
        reward: (2,) terminal rewards of Algorithm 2 (left, right output).
        steps: control steps the episode lasted, T ≥ 0.
        mode: ``"episode"``: r·T, the dopamine λ·r·T that a reward r held over the episode's T
            steps would have brought; ``"step"``: r (one control step's dopamine, λ·r);
            ``"seen"``: r·S per output, S the control steps its inputs saw an obstacle.
        seen: (2,) integers in [0, T], the S of each output (needed by ``"seen"`` only).

    Returns:
        (2,) the reward handed to the synapses (their λ scales it).
    """
    r = check.array("reward", reward, (2,))
    t = check.integer("steps", steps, lo=0)
    if mode not in TERMINAL_DOPAMINE:
        raise ValueError(f"mode must be one of {TERMINAL_DOPAMINE}, got {mode!r}")
    if mode == "seen":
        if seen is None:
            raise ValueError("seen must give the control steps each output saw an obstacle "
                             "(2 integers in [0, steps]) for mode 'seen', got None")
        s = np.asarray(seen)
        if s.shape != (2,) or not np.issubdtype(s.dtype, np.integer) or np.any(s < 0) \
                or np.any(s > t):
            raise ValueError(f"seen must be 2 integers in [0, steps = {t}], got {seen!r}")
        return r * s
    return r * t if mode == "episode" else r.copy()
