"""Target tracking (thesis §6.3) as a Gymnasium environment, for agents that act from outside.

:class:`TrackingEnv` is a thin ``reset``/``step`` layer over the task of
:mod:`snakelab.tasks.tracking` and the :class:`~snakelab.tasks.runner.Environment` that steps
it: the world, the camera, the red-target mask, the reward, the termination and the step limit
are the task's; the agent takes the place of the spiking network and its decoder in Fig. 6.1:

    camera 64×64 ─► observation ─► agent ─► action ─► Command(bias C[, frequency]) ─►
    radius limit ─► [speed stage] ─► CPG ─► joint set-points ─► physics (50 ms per step)

- **Observation** (``observation=``): ``"image"``, the head camera's picture (uint8, H×W×3,
  64×64×3 by default), or ``"rates"``, the input layer of the network (float32, the 4×16
  grid of :class:`~snakelab.coding.MaskEncoder`, Hz, 0–300): the red-target mask
  cropped and pooled, what the network of Fig. 6.5 sees.
- **Action** (``action=``): ``"bias"``, the turning bias C (rad, + turns left) in
  [−C_max, C_max], with C_max = l_e/(N·r_min) the bias of the tightest turn the radius limit
  allows (eq. 3.15, :class:`~snakelab.tasks.common.RadiusLimit`: r ∈ [1, 25] m); the gait
  frequency is then set by the task's speed stage (:class:`~snakelab.tasks.common.KeepPace`),
  exactly as for the network. ``"bias+frequency"``: (C rad, f Hz) with f ∈ [0, f_max] (0:
  the snake stops), and no speed stage. Each action becomes a
  :class:`~snakelab.tasks.stack.Command` that goes through the same stages as the network
  decoder's (the radius limit, then the speed stage) to the CPG gait stage of a
  :class:`~snakelab.tasks.stack.ControllerStack`; actions outside the box are clipped to it.
  The gait is the tracking controller's (:func:`~snakelab.tasks.common.tracking_gait`: body
  regulation, head compensation) driven through the plain CPG, which glides between commands.
- **Reward**: ``1 − |r|`` with r = 2/(1 + e^{−γd}) − 1 the task's reward (eq. 6.3) of the
  target's image offset d (eq. 6.2) after the step. The thesis's r is signed because it teaches
  two output synapse groups with opposite signs; a single agent that steers needs one scalar
  that is best when the target is centred. 1 − |r| keeps the task's γ (the reward saturates
  beyond |d| ≈ 0.6, Fig. 6.6), lies in (0, 1] and is positive, so every step survived is worth
  something and losing the target (which ends the episode) is a loss; −|d| or −|r| would be
  ≤ 0 and make ending the episode early the best a poor agent can do. While the target is out
  of view the task keeps the last d, usually at an image edge, so the reward is ≈ 0 there.
- **Episodes**: ``terminated`` when the task reports "target lost" (out of view for
  ``params.lost_steps`` consecutive steps); ``truncated`` at the task's step limit
  (``params.max_steps``, 1,500 steps = 75 s by default). A reset shows the track's other
  mirror image each time (s = ±1 of eq. 6.1, as the task alternates it for balanced
  training, §6.3.1); a reset with a seed draws the first side from the seed, so the same seed
  gives the same episode. Nothing else in an episode is random.
- **Rendering**: ``render_mode="rgb_array"`` returns a top view (uint8, matplotlib's Agg
  canvas, headless) of the snake, the target, its track and the camera's field of view, in a
  window around the head.

Registered as ``snakelab/TargetTracking-v0`` when this module is imported::

    import gymnasium
    import snakelab.tasks.gym                       # registers snakelab/TargetTracking-v0
    env = gymnasium.make("snakelab/TargetTracking-v0", observation="rates")

(``gymnasium.make("snakelab.tasks.gym:snakelab/TargetTracking-v0")`` imports it in one go;
Gymnasium ≥ 1.0 has no entry-point plugins, so an import is needed.)

Units: SI and rad; the frequency action in Hz, the rates in Hz.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np

try:
    import gymnasium
    from gymnasium import spaces
except ImportError as exc:                                     # pragma: no cover
    raise ImportError("snakelab.tasks.gym needs Gymnasium: pip install 'snakelab[gym]' "
                      "(or pip install 'gymnasium>=0.29')") from exc

from snakelab import _validate as check
from snakelab.tasks.record import RecordOptions
from snakelab.tasks.runner import Environment
from snakelab.tasks.stack import Command, ControllerStack
from snakelab.coding.adapters import MaskEncoder
from snakelab.tasks.common import KeepPace, RadiusLimit, tracking_gait
from snakelab.tasks.tracking import TargetTracking, TrackingParams

__all__ = ["ENV_ID", "TRACKS", "TrackingEnv", "register_environments"]

#: The id under which :class:`TrackingEnv` is registered (the task registry's ``gym_id``).
ENV_ID = "snakelab/TargetTracking-v0"

#: Built-in tracks by name (Fig. 6.4): the training sine and the three test tracks.
TRACKS = ("training", "double_sine", "zigzag", "ladder")

OBSERVATIONS = ("image", "rates")
ACTIONS = ("bias", "bias+frequency")


def _track(track):
    """A track from a name of :data:`TRACKS`, or the track itself (``None``: the training sine)."""
    if not isinstance(track, str):
        return track
    from snakelab.tasks import tracks

    builders = {"training": tracks.training_sine, "double_sine": tracks.double_sine,
                "zigzag": tracks.zigzag_path, "ladder": tracks.ladder_path}
    if track not in builders:
        raise ValueError(f"track must be one of {TRACKS}, a callable t -> (x, y) or polyline "
                         f"vertices, got {track!r}")
    return builders[track]()


class _AgentCommand:
    """The stack stage that hands on the agent's command (in place of a pathway's decoder)."""

    def __init__(self) -> None:
        self.command = Command()

    def reset(self, rng=None) -> None:
        self.command = Command()

    def modulate(self, command: Command, observation) -> Command:
        return command.merged(self.command)


class TrackingEnv(gymnasium.Env):
    """The target-tracking task of thesis §6.3 as a :class:`gymnasium.Env` (see the module
    docstring for the observation, action, reward and episodes).

    Args:
        observation: ``"image"`` (uint8 camera picture) or ``"rates"`` (float32 input rates of
            the 4×16 grid, Hz).
        action: ``"bias"`` (C, rad; the speed stage sets the frequency) or ``"bias+frequency"``
            ((C rad, f Hz)).
        track: the target's track: a name of :data:`TRACKS`, a callable t -> (x, y) or (P, 2)
            polyline vertices; default the training sine (eq. 6.1). With ``params.alternate``
            it must have ``mirrored()`` (every built-in track has).
        params: the task's :class:`~snakelab.tasks.tracking.TrackingParams` (γ, lost steps,
            step limit, control period, alternation).
        render_mode: ``None`` or ``"rgb_array"``.
        gait: the slithering gait the actions change (:class:`~snakelab.gait.SlitheringParams`;
            default :func:`~snakelab.tasks.common.tracking_gait` at the speed stage's
            cruising frequency).
        pace: the speed stage of the ``"bias"`` action (default
            :class:`~snakelab.tasks.common.KeepPace`).
        frequency_max: Hz, the upper bound of the frequency action, in (0, 2].
        r_min, r_max: m, the turning-radius limits (Table A.1: 1 and 25 m).
        encoder: the ``"rates"`` encoder (default :class:`~snakelab.coding.MaskEncoder`).
        camera: the head camera (default 64×64, 90°).
        snake: the robot's parameters (:class:`~snakelab.sim2d.SnakeParams`).
        render_size: (width, height) of the top view, pixels.
        render_extent: m, half the side of the square window around the head.

    Raises:
        ValueError: an unknown ``observation``, ``action``, ``track`` or ``render_mode``, or a
            bound out of range; the task's errors (a track that leaves no room, a target out of
            view at the start).
        TypeError: ``params`` is not a ``TrackingParams``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(self, observation: str = "image", action: str = "bias", track=None,
                 params: TrackingParams | None = None, render_mode: str | None = None,
                 gait=None, pace: KeepPace | None = None, frequency_max: float = 0.75,
                 r_min: float = 1.0, r_max: float = 25.0, encoder: MaskEncoder | None = None,
                 camera=None, snake=None, render_size=(320, 320),
                 render_extent: float = 3.0) -> None:
        from snakelab.control import CPGController
        from snakelab.gait import SlitheringParams, effective_length
        from snakelab.sim2d import SnakeParams

        if observation not in OBSERVATIONS:
            raise ValueError(f"observation must be one of {OBSERVATIONS}, got {observation!r}")
        if action not in ACTIONS:
            raise ValueError(f"action must be one of {ACTIONS}, got {action!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        params = params if params is not None else TrackingParams()
        if not isinstance(params, TrackingParams):
            raise TypeError(f"params must be TrackingParams, got {type(params).__name__}")
        self.observation, self.action, self.render_mode, self.params = (
            observation, action, render_mode, params)
        self.frequency_max = check.real("frequency_max", frequency_max, 0.0, 2.0, lo_open=True,
                                        unit="Hz")
        if isinstance(render_size, (str, bytes)) or np.ndim(render_size) != 1 \
                or len(render_size) != 2:
            raise ValueError(f"render_size must be (width, height) in pixels, got {render_size!r}")
        self.render_size = tuple(int(check.integer(n, v, lo=16, hi=4096))
                                 for n, v in zip(("render_size[0]", "render_size[1]"),
                                                 render_size))
        if camera is not None:
            from snakelab.sim2d import Camera

            check.instance("camera", camera, Camera, "Camera (e.g. Camera(CameraParams(...)))")
        self.render_extent = check.real("render_extent", render_extent, 0.5, 1e3, unit="m")

        # the task, once per side: the environment chooses the side (see reset), not the task
        base = _track(track)
        once = replace(params, alternate=False)
        plus = TargetTracking(base, once, camera=camera, snake=snake)
        self._tasks = {1: plus}
        if params.alternate:
            if not hasattr(plus.track, "mirrored"):
                raise ValueError("params.alternate needs a track with mirrored() (a built-in "
                                 "track); pass TrackingParams(alternate=False) for a plain "
                                 "function")
            self._tasks[-1] = TargetTracking(plus.track.mirrored(), once, camera=plus.camera,
                                             snake=snake)
        self.camera = plus.camera

        # the stack: the agent's command → radius limit → [speed stage] → CPG gait
        self.pace = pace if pace is not None else KeepPace()
        if not isinstance(self.pace, KeepPace):
            raise TypeError(f"pace must be a KeepPace, got {type(self.pace).__name__}")
        gait = gait if gait is not None else tracking_gait().with_(
            temporal_frequency=2.0 * math.pi * self.pace.f_cruise)
        if not isinstance(gait, SlitheringParams):
            raise TypeError(f"gait must be a SlitheringParams, got {type(gait).__name__}")
        snake_params = snake if snake is not None else SnakeParams()
        if gait.n_joints != snake_params.n_joints:
            raise ValueError(f"gait.n_joints must be the snake's {snake_params.n_joints} joints, "
                             f"got {gait.n_joints}")
        le = effective_length(gait.amplitude, gait.phase_lag, gait.n_joints,
                              snake_params.module_length)
        self.radius_limit = RadiusLimit(le, gait.n_joints, r_min, r_max)
        self.max_bias = self.radius_limit.c_max
        room = gait.bias_room
        if self.max_bias > room:                 # an action the gait could not take
            r_ok = le / (gait.n_joints * room) if room > 0 else math.inf
            raise ValueError(f"r_min must be ≥ {r_ok:.3g} m for this gait (its tightest turn "
                             f"needs a bias of {self.max_bias:.3g} rad, and the amplitude leaves "
                             f"{room:.3g} rad within the joint limit), got {r_min!r}")
        self._agent = _AgentCommand()
        stages = [self._agent, self.radius_limit] + ([self.pace] if action == "bias" else [])
        self.stack = ControllerStack(CPGController(gait, follow_the_leader=False),
                                     modulators=stages)
        self._env = Environment(plus, self.stack, record=RecordOptions.off())

        # spaces
        if action == "bias":
            self.action_space = spaces.Box(-self.max_bias, self.max_bias, (1,), np.float32)
        else:
            self.action_space = spaces.Box(np.array([-self.max_bias, 0.0], np.float32),
                                           np.array([self.max_bias, self.frequency_max],
                                                    np.float32), dtype=np.float32)
        cam = self.camera.params
        self.encoder = encoder if encoder is not None else MaskEncoder()
        if not isinstance(self.encoder, MaskEncoder):
            raise TypeError(f"encoder must be a MaskEncoder, got {type(self.encoder).__name__}")
        ep = self.encoder.params
        top, bottom, left, right = ep.crop
        h, w = cam.height - top - bottom, cam.width - left - right
        if h <= 0 or w <= 0 or h % ep.grid[0] or w % ep.grid[1]:   # found at reset() before
            raise ValueError(f"the encoder's grid {tuple(ep.grid)} must split the camera's "
                             f"{cam.width}×{cam.height} image, cropped by {tuple(ep.crop)} to "
                             f"{w}×{h}, into equal blocks")
        if observation == "image":
            self.observation_space = spaces.Box(0, 255, (cam.height, cam.width, 3), np.uint8)
        else:
            ep = self.encoder.params
            self.observation_space = spaces.Box(0.0, float(ep.max_rate), tuple(ep.grid),
                                                np.float32)

        self._side = 1
        self._episodes = 0
        self._obs: dict[str, Any] | None = None
        self._done = True
        self._figure = None

    # ----------------------------------------------------------------------------------------
    @property
    def task(self) -> TargetTracking:
        """The task of the current episode (the track on the current side)."""
        return self._env.task

    @property
    def side(self) -> int:
        """s = ±1: which mirror image of the track the current episode follows (+1: as given)."""
        return self._side

    def _observation(self, obs) -> np.ndarray:
        if self.observation == "image":
            return np.array(obs["image"], dtype=np.uint8, copy=True)
        rates = self.encoder.encode(obs)
        return np.asarray(rates, dtype=np.float32).reshape(self.observation_space.shape).copy()

    def _info(self, obs, reason: str | None) -> dict[str, Any]:
        d = obs["offset"]
        command = self.stack.gait.params
        return {"time": float(obs["time"]), "offset": math.nan if d is None else float(d),
                "true_distance": float(obs["true_distance"]), "side": self._side,
                "bias": float(command.bias),
                "frequency": float(command.temporal_frequency / (2.0 * math.pi)),
                "termination": reason}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode: the snake 1 m behind the target's start, facing along the track.

        Args:
            seed: seeds the environment's generator; the first side of the track after a
                seeded reset is drawn from it, later resets alternate (``params.alternate``).
            options: not used.

        Returns:
            (observation, info).
        """
        super().reset(seed=seed)
        if self.params.alternate:
            if seed is not None or self._episodes == 0:
                self._side = 1 if self.np_random.integers(2) == 0 else -1
            else:
                self._side = -self._side
        self._env.task = self._tasks[self._side]
        self._env.rng = self.np_random
        self._obs = self._env.reset()
        self._episodes += 1
        self._done = False
        return self._observation(self._obs), self._info(self._obs, None)

    def step(self, action):
        """One control step (``params.control_period``, 50 ms): the action to the gait, the
        physics, the next observation, the task's reward and termination.

        Returns:
            (observation, reward, terminated, truncated, info).
        """
        if self._obs is None or self._done:
            raise RuntimeError("call reset() before step() (and again after an episode ended)")
        kind = np.asarray(action).dtype.kind if not isinstance(action, (str, bytes)) else "U"
        if kind not in "iuf":                # "0.1", True and None read as numbers before
            raise TypeError(f"action must be numbers ({self.action}), got {action!r}")
        try:
            a = np.asarray(action, dtype=float).reshape(-1)
        except (TypeError, ValueError) as exc:
            raise TypeError(f"action must be numbers ({self.action}), got {action!r}") from exc
        if a.shape != self.action_space.shape:
            raise ValueError(f"action must have shape {self.action_space.shape} "
                             f"({self.action}), got {np.shape(action)}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action must be finite, got {action!r}")
        a = np.clip(a, self.action_space.low, self.action_space.high)
        if self.action == "bias":
            self._agent.command = Command(bias=float(a[0]))
        else:
            self._agent.command = Command(bias=float(a[0]), frequency=2.0 * math.pi * float(a[1]))

        # the environment's own step, in the order an agent acting from outside needs: its
        # second half (the stack acts, the physics runs, the sensors read), then its first half
        # on the new observation (the task's bookkeeping, reward and termination)
        obs = self._obs = self._env.advance(self._obs, {})
        rewards, reason = self._env.assess(obs)
        r = float(rewards["tracking"][1])                         # +r: the right output's reward
        truncated = reason == "step limit"
        terminated = reason is not None and not truncated
        self._done = reason is not None
        return (self._observation(obs), 1.0 - abs(r), terminated, truncated,
                self._info(obs, reason))

    # ----------------------------------------------------------------------------------------
    def render(self):
        """The top view as an (H, W, 3) uint8 array (``render_mode="rgb_array"``), else ``None``."""
        if self.render_mode != "rgb_array" or self._obs is None:
            return None
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        from snakelab.sim2d import draw_world

        w, h = self.render_size
        if self._figure is None:
            dpi = 80
            self._figure = Figure(figsize=(w / dpi, h / dpi), dpi=dpi)
            FigureCanvasAgg(self._figure)
        fig = self._figure
        fig.clear()
        ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
        world = self._env.body.world
        draw_world(world, ax=ax, camera=self.camera)
        x, y, _ = self._obs["head_pose"]
        e = self.render_extent
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlim(x - e * w / max(w, h), x + e * w / max(w, h))
        ax.set_ylim(y - e * h / max(w, h), y + e * h / max(w, h))
        ax.set_axis_off()
        fig.canvas.draw()
        return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()

    def close(self) -> None:
        self._figure = None


def register_environments() -> list[str]:
    """Register a Gymnasium environment for every task of the registry that names one
    (:attr:`~snakelab.tasks.registry.TaskEntry.gym_id`); returns the ids registered."""
    from snakelab.tasks import registry

    ids = []
    for entry in registry.entries():
        if entry.gym_id and entry.gym_id not in gymnasium.registry:
            gymnasium.register(id=entry.gym_id, entry_point=entry.gym_entry_point)
            ids.append(entry.gym_id)
    return ids


register_environments()
