"""One closed-loop runner for both simulators (thesis ch. 6, Fig. 6.1).

The split follows dm_control's ``Task``/``Environment``, not Gymnasium's single ``Env``:

- a :class:`Task` is the content — which world and robot an episode starts in, what the
  sensors observe, the rewards, when an episode ends, the metrics of an episode;
- the :class:`Environment` is the mechanics shared by every task — it steps the controller
  stack once per control period (50 ms in the thesis, Table A.2) and the low-level gait and
  the physics at every physics step in between, records, and resets.

Why this split here: the three tasks of ch. 6 and the open-loop runs of the gait and CPG
chapters differ only in their content, while the stepping (control period over physics step,
gait evaluated at every physics step so the CPG integrates at ≤ 5 ms) is the same for all; and
the controller is a whole stack (encoders, networks, decoder, selection, gait), not one action
passed in from outside. A Gymnasium ``reset``/``step`` environment is a thin layer over
:class:`Environment` for agents that act from outside.

Bodies: :class:`PlanarBody` wraps a :class:`snakelab.sim2d.Snake2D` (alone or in a
:class:`snakelab.sim2d.World`); :class:`ModularBody` wraps a :class:`snakelab.sim3d.Snake3D`.
Both offer the same few members (``time``, ``dt``, ``head_pose``, ``apply``, ``record``).

Units: s, m, rad.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Mapping

import numpy as np

from snakelab import _validate as check
from snakelab.tasks.record import RecordOptions, Recorder, TaskRecord
from snakelab.tasks.stack import ControllerStack

__all__ = ["Environment", "Locomotion", "Locomotion3D", "ModularBody", "PlanarBody",
           "SceneTask", "Task", "run"]


# --------------------------------------------------------------------------------------------
class PlanarBody:
    """The planar snake (and its world, if any) as the runner sees it.

    Args:
        robot: a :class:`~snakelab.sim2d.Snake2D`, or a :class:`~snakelab.sim2d.World` holding one.
    """

    def __init__(self, robot) -> None:
        from snakelab.sim2d import Snake2D, World

        if isinstance(robot, World):
            if robot.snake is None:
                raise ValueError("the world holds no snake: add one with World.add_snake first")
            self.world, self.snake = robot, robot.snake
        elif isinstance(robot, Snake2D):
            self.world, self.snake = None, robot
        else:
            raise TypeError(f"robot must be a Snake2D or a World, got {type(robot).__name__}")
        self._step = self.world.step if self.world is not None else self.snake.step
        # the gait may drive the physics steps in one compiled call (:meth:`drive`) while
        # the step is the class's own (not a wrapper: benchmarks time it)
        self._plain = getattr(self._step, "__func__", None) in (World.step, Snake2D.step)

    @property
    def physics(self):
        """What a gait controller is called with: the snake."""
        return self.snake

    @property
    def time(self) -> float:
        """Simulated time, s."""
        return self.snake.time

    @property
    def dt(self) -> float:
        """s, the physics step, at which the gait is evaluated."""
        return self.snake.params.dt

    @property
    def head_pose(self) -> np.ndarray:
        """(x, y, yaw) of the head, m and rad."""
        return self.snake.head_pose

    def set_recording(self, on: bool) -> None:
        """Record every physics step (``True``) or nothing."""
        self.snake.recording = bool(on)

    def drive(self, gait, steps: int) -> int:
        """Let ``gait`` take up to ``steps`` physics steps in one call when it can
        (``gait.drive(snake, steps)``, e.g. :meth:`snakelab.control.CPGController.drive`: the
        same steps as ``apply(gait(time, physics))`` repeated); returns the number taken."""
        drive = getattr(gait, "drive", None)
        if drive is None or not self._plain:
            return 0
        taken = drive(self.snake, steps)
        if taken and self.world is not None:
            self.world.time = self.snake.time
        return taken

    def apply(self, out) -> None:
        """One physics step with the gait's output ``(targets, rates)`` (or bare targets)."""
        if isinstance(out, tuple):
            self._step(*out)
        else:
            self._step(out)

    def record(self):
        """The snake's record of the episode."""
        return self.snake.record()


class ModularBody:
    """The 3-D modular snake as the runner sees it.

    Args:
        sim: a :class:`~snakelab.sim3d.Snake3D`.
        cameras: camera names to render while running (off-screen).
        fps: frames per second for the cameras (at most the control rate).
        width, height: frame size, pixels.
    """

    def __init__(self, sim, cameras=(), fps: float = 20.0, width: int = 320, height: int = 240) -> None:
        from snakelab.sim3d import CAMERAS, Snake3D

        if not isinstance(sim, Snake3D):
            raise TypeError(f"sim must be a Snake3D, got {type(sim).__name__}")
        self.sim = sim
        self.cameras = tuple(cameras)
        for c in self.cameras:
            if c not in CAMERAS:
                raise ValueError(f"cameras must be among {CAMERAS}, got {c!r}")
        self.every = 1
        if self.cameras:
            fps = check.real("fps", fps, 0.0, 1.0 / sim.params.control_dt, lo_open=True, unit="Hz")
            self.every = max(1, int(round(1.0 / (fps * sim.params.control_dt))))
        self.size = (width, height)
        self._steps = 0

    @property
    def physics(self):
        """The simulator the gait controller drives."""
        return self.sim

    @property
    def time(self) -> float:
        """Simulated time, s."""
        return self.sim.time

    @property
    def dt(self) -> float:
        """s, the control step of the simulator (its servos sub-step the physics inside)."""
        return self.sim.params.control_dt

    @property
    def head_pose(self) -> np.ndarray:
        """(x, y, yaw) of the head, m and rad."""
        pos, quat = self.sim.head_pose
        w, x, y, z = quat
        yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
        return np.array([pos[0], pos[1], yaw])

    def set_recording(self, on: bool) -> None:
        """Record every physics step (``True``) or nothing."""
        self.sim.recording = bool(on)

    def start(self) -> None:
        """Render the first camera frames of an episode."""
        if self.cameras:
            self.sim.grab_frames(self.cameras, *self.size)

    def apply(self, out) -> None:
        """Apply one physics step of set-points ``out``."""
        self.sim.step(out[0] if isinstance(out, tuple) else out)
        self._steps += 1
        if self.cameras and self._steps % self.every == 0:
            self.sim.grab_frames(self.cameras, *self.size)

    def record(self):
        """The simulator's record of the episode."""
        return self.sim.record()


# --------------------------------------------------------------------------------------------
class Task:
    """The content of a task (dm_control's ``Task``): override what the task needs.

    The :class:`Environment` calls, in every control step, :meth:`before_step` (bookkeeping of
    the step about to be taken), then :meth:`rewards` and :meth:`termination` (which only read),
    then the stack, :meth:`after_control` (bookkeeping of what the stack decided), the
    physics, then :meth:`observe` (the sensors) and
    :meth:`after_observe` (bookkeeping of what they read, also at the episode's start). After
    an episode the one training loop (:func:`snakelab.tasks.training.train`) delivers
    :meth:`episode_rewards`, the rewards an episode earns only at its end (Algorithm 2's).

    Attributes:
        control_period: s between control steps (a whole multiple of the body's step);
            ``None``: every physics step.
    """

    control_period: float | None = None

    def initialize_episode(self, rng: np.random.Generator):
        """Build the world and robot of a new episode; return a body (:class:`PlanarBody`,
        :class:`ModularBody`) or a ``Snake2D``/``World``/``Snake3D`` to wrap."""
        raise NotImplementedError

    def observe(self, body) -> dict[str, Any]:
        """What the sensors read now (always includes ``"time"``)."""
        return {"time": body.time}

    def after_observe(self, body, observation) -> None:
        """Bookkeeping of an observation (running sums for :meth:`metrics`): called once for
        every observation the environment makes, the episode's first included."""

    def before_step(self, body, observation) -> None:
        """Bookkeeping of the control step about to be taken from ``observation`` (counters,
        a teacher's memory), before :meth:`rewards` and :meth:`termination` read it."""

    def after_control(self, body, observation, result) -> None:
        """Bookkeeping of what the stack decided from ``observation`` in the control step
        being taken (``result``: its :class:`~snakelab.tasks.stack.StepResult`: the commands,
        the pathway selected); called once for every control step acted on."""

    def rewards(self, body, observation) -> dict[str, Any]:
        """Pathway name -> reward for its network this control step (reads only)."""
        return {}

    def termination(self, body, observation) -> str | None:
        """A reason to end the episode now, or ``None`` (reads only)."""
        return None

    def episode_rewards(self, record: TaskRecord) -> dict[str, Any]:
        """Pathway name -> reward earned by the whole episode, delivered to that pathway's
        network after the episode (``network.deliver(reward)``) by the training loop; none by
        default."""
        return {}

    def metrics(self, record: TaskRecord, body) -> dict[str, Any]:
        """Numbers that describe a finished episode."""
        return {}


class Locomotion(Task):
    """Open-loop locomotion of the planar snake: no sensors, no reward (thesis ch. 3–4).

    Args:
        snake: the robot's parameters (:class:`~snakelab.sim2d.SnakeParams`; default robot).
        head_pose: start pose (x, y, yaw) of the head, the body straight behind it.
    """

    def __init__(self, snake=None, head_pose=(0.0, 0.0, 0.0)) -> None:
        from snakelab.sim2d import SnakeParams

        if snake is not None:
            check.instance("snake", snake, SnakeParams)
        self.snake = snake
        self.head_pose = tuple(check.array("head_pose", head_pose, shape=(3,)))

    def initialize_episode(self, rng):
        from snakelab.sim2d import Snake2D

        return Snake2D(self.snake, self.head_pose)


class Locomotion3D(Task):
    """Open-loop locomotion of the 3-D modular snake (thesis ch. 7).

    Args:
        params: the robot (:class:`~snakelab.sim3d.ModularSnakeParams`; default robot).
        position: (x, y) of the head, m.
        heading: yaw of the body axis, rad.
        cameras, fps, width, height: frames to render during the run (see :class:`ModularBody`).
    """

    def __init__(self, params=None, position=(0.0, 0.0), heading: float = 0.0, cameras=(),
                 fps: float = 20.0, width: int = 320, height: int = 240) -> None:
        self.params = params
        self.position = tuple(check.array("position", position, (2,)))
        self.heading = check.real("heading", heading, unit="rad")
        check.real("fps", fps, 0.0, 1000.0, lo_open=True, unit="Hz")
        self.camera_options = dict(cameras=tuple(cameras), fps=fps, width=width, height=height)

    def initialize_episode(self, rng):
        from snakelab.sim3d import Snake3D

        sim = Snake3D(self.params, position=self.position, heading=self.heading)
        return ModularBody(sim, **self.camera_options)


def _sensor_reader(name: str, sensor) -> Callable:
    """A function (world, pose) -> reading for a snakelab head sensor or a plain callable."""
    for method in ("read", "render", "step"):          # proximity, camera, DVS
        if hasattr(sensor, method) and not isinstance(sensor, type):
            return getattr(sensor, method)
    if callable(sensor):
        return sensor
    raise TypeError(f"sensors[{name!r}] must be a head sensor (read/render/step(world, pose)) "
                    f"or a callable (world, pose) -> reading, got {type(sensor).__name__}")


class SceneTask(Task):
    """A planar snake in a world, with head sensors read every control step.

    The base of the autonomous tasks of ch. 6; on its own it drives a gait through a scene and
    samples the sensors (chapter 8's drives).

    Args:
        world: a function returning a fresh :class:`~snakelab.sim2d.World` without a snake (called
            at every episode), or a world (used once).
        sensors: observation name -> a head sensor (``Camera``, ``ProximitySensors``, ``DVS``)
            or a callable (world, head pose) -> reading.
        control_period: s between control steps (thesis: 0.05).
        head_pose: the start pose; default ``world.extras["start_pose"]``.
        snake: the robot's parameters.
    """

    def __init__(self, world, sensors: Mapping[str, Any] | None = None,
                 control_period: float = 0.05, head_pose=None, snake=None) -> None:
        self._make_world = world if callable(world) else None
        self._world = None if callable(world) else world
        from snakelab.sim2d import World

        if self._make_world is None and not isinstance(world, World):
            raise TypeError(f"world must be a World or a function returning one, got {world!r}")
        self.sensors = dict(sensors or {})
        self._readers = {k: _sensor_reader(k, s) for k, s in self.sensors.items()}
        self.control_period = check.real("control_period", control_period, 0.0, 10.0,
                                         lo_open=True, unit="s")
        self.head_pose = None if head_pose is None else tuple(check.array("head_pose", head_pose, (3,)))
        if snake is not None:
            from snakelab.sim2d import SnakeParams

            check.instance("snake", snake, SnakeParams)
        self.snake = snake
        self.world = None

    def initialize_episode(self, rng):
        if self._make_world is not None:
            world = self._make_world()
        else:
            if self._world is None:
                raise RuntimeError("this SceneTask was given one world, which its first episode "
                                   "used up; pass a function returning a fresh world")
            world, self._world = self._world, None
        if world.snake is not None:
            raise ValueError("the world already holds a snake; the task adds its own")
        pose = self.head_pose or world.extras.get("start_pose", (0.0, 0.0, 0.0))
        world.add_snake(self.snake, head_pose=tuple(pose))
        for s in self.sensors.values():
            if hasattr(s, "reset"):
                s.reset()
        self.world = world
        return world

    def observe(self, body) -> dict[str, Any]:
        pose = body.head_pose
        obs = {"time": body.time, "head_pose": pose}
        for name, read in self._readers.items():
            obs[name] = read(body.world, pose)
        return obs


# --------------------------------------------------------------------------------------------
def _as_body(obj):
    if isinstance(obj, PlanarBody | ModularBody):
        return obj
    from snakelab.sim2d import Snake2D, World

    if isinstance(obj, Snake2D | World):
        return PlanarBody(obj)
    from snakelab.sim3d import Snake3D          # MuJoCo only when a 3-D snake is asked for

    if isinstance(obj, Snake3D):
        return ModularBody(obj)
    raise TypeError(f"initialize_episode must return a Snake2D, a World, a Snake3D or a body, "
                    f"got {type(obj).__name__}")


class Environment:
    """Steps a :class:`Task` with a :class:`~snakelab.tasks.stack.ControllerStack`.

    Args:
        task: the task.
        stack: the controller stack (a gait controller alone is wrapped in one).
        record: what to record (:class:`~snakelab.tasks.record.RecordOptions`).
        seed: seed of the episode generator (or a ``numpy.random.Generator``).

    Example:
        >>> from snakelab.control import SlitheringController
        >>> env = Environment(Locomotion(), SlitheringController())
        >>> rec = env.run(1.0)
        >>> print(f"{rec.body.t[-1]:.3f} s")
        1.000 s
    """

    def __init__(self, task: Task, stack, record: RecordOptions | None = None, seed=0) -> None:
        if not isinstance(task, Task):
            raise TypeError(f"task must be a snakelab.tasks.Task, got {type(task).__name__}")
        self.task = task
        self.stack = stack if isinstance(stack, ControllerStack) else ControllerStack(stack)
        self.options = record if record is not None else RecordOptions()
        if not isinstance(self.options, RecordOptions):
            raise TypeError(f"record must be a RecordOptions, got {type(self.options).__name__}")
        if isinstance(seed, np.random.Generator):
            self.rng = seed
        else:
            self.rng = np.random.default_rng(check.integer("seed", seed, lo=0))
        self.body = None
        self.episodes = 0

    @property
    def substeps(self) -> int:
        """Physics steps per control step."""
        period = self.task.control_period
        if period is None:
            return 1
        n = period / self.body.dt
        if abs(n - round(n)) > 1e-6 or round(n) < 1:
            raise ValueError(f"control_period must be a whole multiple of the physics step "
                             f"{self.body.dt:g} s, got {period!r} s")
        return int(round(n))

    def reset(self) -> dict[str, Any]:
        """Start a new episode; returns the first observation."""
        self.body = _as_body(self.task.initialize_episode(self.rng))
        self.body.set_recording(self.options.body)
        self.stack.reset(self.rng)
        gait_n = getattr(getattr(self.stack.gait, "params", None), "n_joints", None)
        body_n = getattr(self.body.physics, "n_joints", None)
        if (isinstance(gait_n, int | np.integer) and isinstance(body_n, int | np.integer)
                and gait_n != body_n):
            raise ValueError(f"the stack's gait drives {gait_n} joints but the robot has "
                             f"{body_n}: give the gait n_joints={body_n} (or the robot "
                             f"{gait_n} joints)")
        self._n_sub = self.substeps
        self._recorder = Recorder(self.options)
        self.episodes += 1
        if hasattr(self.body, "start"):
            self.body.start()
        return self._observe()

    def _observe(self) -> dict[str, Any]:
        observation = self.task.observe(self.body)
        self.task.after_observe(self.body, observation)
        return observation

    def assess(self, observation: Mapping[str, Any]) -> tuple[dict[str, Any], str | None]:
        """The first half of a control step: the task's bookkeeping of ``observation``
        (:meth:`Task.before_step`), its rewards and whether the episode ends.

        Returns:
            (pathway name -> reward, the termination reason or ``None``).
        """
        body, task = self.body, self.task
        task.before_step(body, observation)
        return task.rewards(body, observation), task.termination(body, observation)

    def advance(self, observation: Mapping[str, Any], rewards: Mapping[str, Any]) -> dict[str, Any]:
        """The second half: the stack acts on ``observation`` (its networks learn from
        ``rewards``), the gait and the physics run for one control period, the sensors read.

        Returns:
            The next observation.
        """
        body = self.body
        result = self.stack.control(observation, rewards)
        self.task.after_control(body, observation, result)
        self._recorder.row(body.time, observation, rewards, result,
                           body.head_pose if self.options.poses else None,
                           {n: p.network for n, p in self.stack.pathways.items()})
        gait, physics = self.stack.gait, body.physics
        taken = body.drive(gait, self._n_sub) if isinstance(body, PlanarBody) else 0
        for _ in range(self._n_sub - taken):
            body.apply(gait(body.time, physics))
        return self._observe()

    def step(self, observation: Mapping[str, Any]) -> tuple[dict[str, Any], str | None]:
        """One control step from ``observation``: :meth:`assess`, then (unless the episode
        ends) :meth:`advance`.

        Returns:
            (the next observation, the termination reason or ``None``).
        """
        rewards, reason = self.assess(observation)
        if reason is not None:
            return observation, reason
        return self.advance(observation, rewards), None

    def run(self, duration: float | None = None, *, steps: int | None = None,
            progress: bool = False) -> TaskRecord:
        """One episode: reset, then control steps until the task ends it or the limit.

        Args:
            duration: s of simulated time (rounded to whole control steps), or
            steps: the number of control steps.
            progress: a tqdm progress bar.

        Returns:
            The episode's :class:`~snakelab.tasks.record.TaskRecord`.
        """
        if (duration is None) == (steps is None):
            raise ValueError("give exactly one of duration (s) and steps")
        obs = self.reset()
        if steps is None:
            duration = check.real("duration", duration, 0.0, unit="s")
            period = self.task.control_period or self.body.dt
            steps = int(round(duration / period))
        steps = check.integer("steps", steps, lo=0)
        it = range(steps)
        if progress:
            from tqdm.auto import tqdm
            it = tqdm(it, desc=type(self.task).__name__, leave=False)
        reason = None
        for _ in it:
            obs, reason = self.step(obs)
            if reason is not None:
                break
        rec = self._recorder.finish(self.body.record() if self.options.body else None, reason)
        rec.metrics = self.task.metrics(rec, self.body)
        return rec


def run(task: Task, stack, duration: float | None = None, *, steps: int | None = None,
        record: RecordOptions | None = None, seed=0, progress: bool = False) -> TaskRecord:
    """One episode of ``task`` under ``stack``: ``Environment(task, stack, record, seed).run(…)``."""
    return Environment(task, stack, record, seed).run(duration, steps=steps, progress=progress)
