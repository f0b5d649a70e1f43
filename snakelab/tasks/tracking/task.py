"""Target tracking, the task: follow a moving red ball (thesis §6.3, Table A.3).

The task's content, apart from its controller (:mod:`snakelab.tasks.tracking.control`):

**Description.** A red ball moves along a track (:mod:`snakelab.tasks.tracks`: the training
sine of eq. 6.1, the test shapes of Fig. 6.11, any function of time or polyline); the planar
snake starts 1 m behind it, facing along the track, and must keep it in view.

**Observation.** ``"image"`` (the 64×64 head camera), ``"mask"`` (its red-target pixels:
:func:`snakelab.sim2d.red_mask`, red and not grey or white, since the renderer's floor and sky
are high in red; ``docs/conventions.md``), ``"offset"`` d of eq. 6.2 (``None`` out of view),
``"distance"`` (m, the ball's apparent distance from its size, ``None`` when it cannot be read),
``"target"`` (its true position), ``"true_distance"`` (m), ``"head_pose"``, ``"time"``.

**Command.** The turning bias of the agonist–antagonist decoder and the gait frequency of the
speed stage (:mod:`snakelab.tasks.common`).

**Reward** (eqs. 6.2–6.3). r = 2/(1 + e^{−γd}) − 1 with γ = 8; the left and right output
synapses get −r and +r (:class:`~snakelab.tasks.common.OffsetTeacher`): a target on the left
(r < 0) rewards the left output, whose spikes turn the snake left. While the target is out of
view the last d stays, so a lost target keeps pushing the weights the way it went out (§6.3.5).

**Start.** Each reset mirrors the track (s = ±1 in eq. 6.1: balanced training, §6.3.1) and,
in training, turns the snake by U(−spread, spread) away from the target.

**Episode end.** The target out of view for 20 consecutive control steps (``"target lost"``),
or the step limit (``"step limit"``). The thesis gives 1,500 (Fig. 6.8's line) and 2,500 (its
text); this task uses 1,500: 75 s, two and a half periods of the training sine, enough to see
both turns several times, and it keeps a 25,000-step training at ≈ 17 episodes when the snake
follows well.

**Parameters.** :class:`TrackingParams` (:data:`TRAINING` for training).

Units: SI and rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from snakelab import _validate as check
from snakelab.tasks.common import OffsetTeacher, TargetEpisodes, apparent_distance, target_offset
from snakelab.tasks.runner import SceneTask

__all__ = ["ARENA_RADIUS", "MAX_TARGET_SPEED", "TRAINING", "TargetTracking", "TrackingParams",
           "check_track"]


#: The fastest a target may move, m/s (the snake's top speed is about 1.6 m/s at 0.75 Hz).
MAX_TARGET_SPEED = 3.0

#: How far from its start a target may go within an episode, m (the arena's half width).
ARENA_RADIUS = 500.0


def check_track(track, duration: float, dt: float = 0.05) -> None:
    """Check that ``track`` stays a track over ``duration`` s: finite positions within
    :data:`ARENA_RADIUS` of its start, and no faster than :data:`MAX_TARGET_SPEED` between
    samples ``dt`` apart (a jump is not a target the snake can follow). A target that stands
    still, from the start or for good, is a track (speed 0).

    Args:
        track: the track, a callable t (s) -> (x, y) (m).
        duration: s, in (0, 10⁶].
        dt: s, the sampling step, in (0, 1]; at most 10⁷ samples.

    Raises:
        ValueError: naming ``track``, the time, the value found and the valid range; or
            ``duration`` or ``dt`` out of range.
    """
    duration = check.real("duration", duration, 0.0, 1e6, lo_open=True, unit="s")
    dt = check.real("dt", dt, 0.0, 1.0, lo_open=True, unit="s")
    if duration / dt > 1e7:
        raise ValueError(f"duration / dt must be at most 1e7 samples, got duration {duration:g} s "
                         f"at dt {dt:g} s")
    t = np.arange(0.0, duration + dt / 2, dt)
    try:
        xy = np.asarray(track(t), dtype=float)
    except Exception as exc:  # a user's function may fail in any way: say where
        raise ValueError(f"track(t) failed for t in [0, {duration:g}] s: {exc!r}") from exc
    if xy.shape != (t.size, 2):
        raise ValueError(f"track(t) must return shape ({t.size}, 2) for {t.size} times, "
                         f"got {xy.shape}")
    bad = ~np.all(np.isfinite(xy), axis=1)
    if np.any(bad):
        k = int(np.argmax(bad))
        raise ValueError(f"track must give finite positions over the run's {duration:g} s: it "
                         f"is not finite at t = {t[k]:g} s (got {xy[k].tolist()})")
    speed = np.hypot(*np.diff(xy, axis=0).T) / dt
    # a relative 1e-9 for the rounding of positions sampled dt apart: a track at exactly
    # MAX_TARGET_SPEED (ProfiledPath's limit) is a valid one
    if speed.size and speed.max() > MAX_TARGET_SPEED * (1 + 1e-9):
        k = int(np.argmax(speed))
        raise ValueError(f"track: the target moves at {speed[k]:.3g} m/s at t = {t[k]:g} s, "
                         f"faster than the valid [0, {MAX_TARGET_SPEED:g}] m/s "
                         f"(MAX_TARGET_SPEED): the snake cannot follow it")
    far = np.hypot(*(xy - xy[0]).T)
    # the same relative 1e-9: a track that ends on the arena's edge is inside (a probe saw
    # "500 m from its start … beyond the valid 500 m")
    beyond = far > ARENA_RADIUS * (1 + 1e-9)
    if np.any(beyond):
        k = int(np.argmax(beyond))
        raise ValueError(f"track leaves the arena: the target is {far[k]:.4g} m from its start "
                         f"at t = {t[k]:g} s, beyond the valid {ARENA_RADIUS:g} m "
                         f"(ARENA_RADIUS); run fewer steps or a track that stays closer")


@dataclass(frozen=True)
class TrackingParams:
    """Parameters of the tracking task (thesis §6.3, Table A.3).

    Attributes:
        gamma: steepness γ of the reward (6.3).
        lost_steps: consecutive control steps without the target that end an episode (20).
        max_steps: the step limit of an episode (1,500; see the module docstring).
        control_period: s (Table A.2: 0.05).
        alternate: mirror the track at every reset (s = ±1 of eq. 6.1).
        start_heading_spread: rad; each episode starts with the snake turned by an angle drawn
            from U(−spread, spread) away from the target, so that training sees the target
            anywhere in the field of view, not only near its centre (a network that only ever
            saw a centred target has no answer for one at the edge). 0 for evaluation (the
            thesis starts facing the target).
    """

    gamma: float = 8.0
    lost_steps: int = 20
    max_steps: int = 1500
    control_period: float = 0.05
    alternate: bool = True
    start_heading_spread: float = 0.0

    def __post_init__(self) -> None:
        check.real("gamma", self.gamma, 0.0, 1e3, lo_open=True)
        check.integer("lost_steps", self.lost_steps, lo=1)
        check.integer("max_steps", self.max_steps, lo=1)
        check.real("control_period", self.control_period, 0.0, 10.0, lo_open=True, unit="s")
        check.real("start_heading_spread", self.start_heading_spread, 0.0, math.pi / 4,
                   unit="rad")
        if not isinstance(self.alternate, (bool, np.bool_)):
            raise TypeError(f"alternate must be a bool, got {self.alternate!r}")


class TargetTracking(TargetEpisodes, SceneTask):
    """The target-tracking task of thesis §6.3 on the planar snake (module docstring: its
    observation, reward, start and episode end).

    Args:
        track: the target's track: a callable t -> (x, y) or (P, 2) polyline vertices
            (:func:`~snakelab.tasks.tracks.as_track`); default the training sine (eq. 6.1).
            With ``params.alternate`` it must have ``mirrored()`` (every built-in track has).
        params: :class:`TrackingParams`.
        camera: the head camera (default 64×64, 90°).
        snake: the robot's parameters.
        mask: the target-pixel function (default :func:`snakelab.sim2d.red_mask`).

    Raises:
        ValueError: the track leaves no room (see :func:`~snakelab.tasks.scenes.tracking_arena`),
            or the target is not in view from the start pose.
    """

    def __init__(self, track=None, params: TrackingParams | None = None, camera=None,
                 snake=None, mask: Callable | None = None) -> None:
        from snakelab.sim2d import Camera, red_mask
        from snakelab.tasks.tracks import as_track, training_sine

        self.params = params if params is not None else TrackingParams()
        if not isinstance(self.params, TrackingParams):
            raise TypeError(f"params must be TrackingParams, got {type(self.params).__name__}")
        self.track = as_track(track) if track is not None else training_sine()
        if self.params.alternate and not hasattr(self.track, "mirrored"):
            raise ValueError("params.alternate needs a track with mirrored() (a built-in track); "
                             "pass TrackingParams(alternate=False) for a plain function")
        check_track(self.track, self.params.max_steps * self.params.control_period)
        self.camera = camera if camera is not None else Camera()
        self.mask = mask if mask is not None else red_mask
        super().__init__(self._world, sensors={}, control_period=self.params.control_period,
                         snake=snake)
        self.teacher = OffsetTeacher(self.params.gamma)

    def __repr__(self) -> str:
        return (f"TargetTracking(track={self.track!r}, params={self.params!r}, "
                f"episodes_started={self.episodes_started})")

    def _world(self):
        from snakelab.tasks.scenes import tracking_arena

        track = self.track if self._side > 0 else self.track.mirrored()
        duration = self.params.max_steps * self.params.control_period
        world = tracking_arena(path=track, duration=duration, walls=False)
        x, y, yaw = world.extras["start_pose"]
        world.extras["start_pose"] = (x, y, yaw + self._turn)
        return world

    def initialize_episode(self, rng):
        self._next_episode(rng)
        world = super().initialize_episode(rng)
        self._clear_episode()
        first = self.mask(self.camera.render(world, world.snake.head_pose))
        if not np.any(first):
            raise ValueError("the target is not in view from the start pose: start the track "
                             "ahead of the snake (tracking_arena puts the head 1 m behind the "
                             "track's start, facing along it)")
        return world

    def observe(self, body) -> dict[str, Any]:
        pose = body.head_pose
        image = self.camera.render(body.world, pose)
        mask = self.mask(image)
        target = body.world.target_xy
        return {"time": body.time, "head_pose": pose, "image": image, "mask": mask,
                "offset": target_offset(mask),
                "distance": apparent_distance(mask, body.world.target.radius,
                                              self.camera.params.fov),
                "target": target, "true_distance": float(np.hypot(*(target - pose[:2])))}


#: Training defaults: balanced mirrored tracks and a start heading spread of 0.6 rad.
TRAINING = TrackingParams(start_heading_spread=0.6)
