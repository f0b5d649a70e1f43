"""Target tracking: the whole hierarchy learns to follow a moving red ball (thesis §6.3).

The loop of Fig. 6.1 with one pathway, every 50 ms (Table A.2):

    camera 64×64 ─► red-target mask ─► crop 24 px top and bottom ─► pooled to 4×16 ─► Poisson
    rates (300 Hz max) ─► parrots ─► all-to-all R-STDP ─► 2 LIF outputs ─► agonist–antagonist
    decoder ─► turning bias C (radius clipped to [1, 25] m) ─► CPG ─► joint set-points ─► physics

and a speed stage beside it (:class:`KeepPace`), which sets the gait frequency from the
target's apparent distance so that the snake neither falls behind nor runs past the target.

- **Mask, not the red channel.** The renderer's floor and sky are high in red, so the raw red
  channel is bright almost everywhere; the encoder and the reward read the red-target mask
  (:func:`snakelab.sim2d.red_mask`: red and not grey or white) — see ``docs/conventions.md``.
- **Reward** (eqs. 6.2–6.3): the target's horizontal centroid in the mask,
  d = 2·M10/(M00·W) − 1 ∈ [−1, 1] (d < 0: the target is on the snake's left, since image
  column 0 is the left edge), and r = 2/(1 + e^{−γd}) − 1 with γ = 8. The left and right output
  synapses get −r and +r: a target on the left (r < 0) rewards the left output, whose spikes
  (m_left > m_right) turn the snake left. While the target is out of view the last d stays, so
  a lost target keeps pushing the weights the way it went out (thesis §6.3.5).
- **Episodes** end when the target has been out of view for 20 consecutive control steps, or at
  the step limit. The thesis gives 1,500 (Fig. 6.8's line) and 2,500 (its text); this task uses
  1,500: 75 s, two and a half periods of the training sine, enough to see both turns several
  times, and it keeps a 25,000-step training at ≈ 17 episodes when the snake follows well.
- **Balanced training** (§6.3.1): each reset mirrors the track (s = ±1 in eq. 6.1), so the
  robot sees the target turn left and right equally often.

Units: SI and rad; rates in Hz; weights in pA (NEST's units, as in :mod:`snakelab.snn`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from snakelab import _validate as check
from snakelab.tasks.runner import SceneTask
from snakelab.tasks.stack import Command

__all__ = ["KeepPace", "MaskEncoder", "OffsetTeacher", "RadiusLimit", "TRAINING", "TargetTracking",
           "TrackingEvaluation", "TrackingParams", "TrackingTraining", "apparent_distance",
           "SHIPPED_NETWORK", "baseline_networks", "braitenberg_weights", "check_track",
           "evaluate_tracking", "load_shipped", "load_trained",
           "read_trained", "save_trained", "target_offset", "track_steps", "tracking_gait", "tracking_network",
           "tracking_reward", "tracking_stack", "train_tracking"]


# --------------------------------------------------------------------------------------------
def target_offset(mask) -> float | None:
    """The target's horizontal position in the image, eq. (6.2): d = 2·M10/(M00·W) − 1.

    Args:
        mask: (H, W) boolean or 0/1 image of the target's pixels.

    Returns:
        d ∈ [−1, 1] (−1: left edge, 0: centre, +1: right edge), or ``None`` when no pixel is set.
        Columns are weighted at their centres (k + ½), so a one-pixel target at the centre gives 0.
    """
    m = np.asarray(mask)
    if m.ndim != 2:
        raise ValueError(f"mask must be a 2-D image (H, W), got shape {m.shape}")
    cols = m.sum(axis=0, dtype=float)
    m00 = cols.sum()
    if m00 <= 0:
        return None
    w = m.shape[1]
    m10 = cols @ (np.arange(w) + 0.5)
    return float(2.0 * m10 / (m00 * w) - 1.0)


def tracking_reward(d, gamma: float = 8.0):
    """Reward of eq. (6.3): r = 2/(1 + e^{−γ·d}) − 1 = tanh(γ·d/2), in (−1, 1).

    Args:
        d: target offset(s), eq. (6.2), in [−1, 1].
        gamma: steepness γ (thesis: 8), > 0.
    """
    g = check.real("gamma", gamma, 0.0, 1e3, lo_open=True)
    x = check.array("d", d)
    if np.any(np.abs(x) > 1.0 + 1e-12):
        raise ValueError(f"d must lie in [-1, 1], got {d!r}")
    r = np.tanh(0.5 * g * x)
    return float(r) if r.ndim == 0 else r


def apparent_distance(mask, radius: float, fov: float) -> float | None:
    """Distance (m) to a ball of ``radius`` (m) from its size in the mask of a camera with a
    horizontal field of view ``fov`` (rad) and square pixels.

    A ball seen at an angle θ off the optical axis (from the mask's mean column) images as an
    ellipse stretched by 1/cos θ across the direction to the centre and by 1/cos² θ along it;
    its diameter is taken as the larger of the two corrected extents (rows·cos θ, columns·cos² θ),
    because the image border cuts a ball at the side of the view in width only and one straight
    ahead at close range in height only. With the focal length f = W/(2·tan(fov/2)) px, the
    angular radius is ρ = atan(D/(2f)) and the distance radius/sin ρ. ``None`` without target
    pixels, or when they touch the left or right border (the ball is cut: its size says
    nothing).
    """
    m = np.asarray(mask, dtype=bool)
    if m.ndim != 2:
        raise ValueError(f"mask must be a 2-D image (H, W), got shape {m.shape}")
    check.real("radius", radius, 0.0, lo_open=True, unit="m")
    check.real("fov", fov, 0.0, math.pi, lo_open=True, hi_open=True, unit="rad")
    cols = np.flatnonzero(m.any(axis=0))
    if cols.size == 0 or cols[0] == 0 or cols[-1] == m.shape[1] - 1:
        return None
    rows = np.flatnonzero(m.any(axis=1))
    f = m.shape[1] / (2.0 * math.tan(fov / 2.0))
    u = m.sum(axis=0) @ (np.arange(m.shape[1]) + 0.5) / m.sum()
    c = math.cos(math.atan((u - m.shape[1] / 2.0) / f))
    diameter = max((cols[-1] - cols[0] + 1) * c * c, (rows[-1] - rows[0] + 1) * c)
    rho = math.atan(diameter / (2.0 * f))
    return radius / max(math.sin(rho), 1e-9)


class OffsetTeacher:
    """The teacher of the tracking pathway (thesis §6.3.3): from the target's offset d in the
    image it writes the reward of eq. 6.3, −r to the left and +r to the right output, and counts
    the steps the target has been out of view; while it is, the last d stays (a lost target
    keeps pushing the weights the way it went out).

    Args:
        gamma: steepness γ of eq. 6.3.
    """

    def __init__(self, gamma: float = 8.0) -> None:
        self.gamma = check.real("gamma", gamma, 0.0, 1e3, lo_open=True)
        self.reset()

    def reset(self) -> None:
        """A new episode: the target in view, d = 0."""
        self.lost = 0
        self.d_last = 0.0

    def reward(self, d: float | None) -> np.ndarray:
        """(left, right) rewards for the offset d of this step (``None``: out of view)."""
        if d is None:
            self.lost += 1
            d = self.d_last
        else:
            self.lost = 0
            self.d_last = d
        r = tracking_reward(d, self.gamma)
        return np.array([-r, r])


# --------------------------------------------------------------------------------------------
class MaskEncoder:
    """Camera mask → input rates (thesis §6.3.2, Fig. 6.5): crop, block-average, × max rate.

    Args:
        crop: pixels cut (top, bottom, left, right); Table A.3: 24 top and bottom.
        grid: (rows, cols) of the input layer; Table A.3: 4×16 = 64 inputs (2×8 = 16 in §6.3.4).
        max_rate: Hz of a block full of target pixels (300).
        key: the observation entry holding the mask.
    """

    def __init__(self, crop=(24, 24, 0, 0), grid=(4, 16), max_rate: float = 300.0,
                 key: str = "mask") -> None:
        from snakelab.coding import ImageRateParams

        self.params = ImageRateParams(crop=tuple(crop), grid=tuple(grid), max_rate=max_rate,
                                      full_scale=1.0)
        self.key = key

    @property
    def n_inputs(self) -> int:
        return self.params.grid[0] * self.params.grid[1]

    def encode(self, observation) -> np.ndarray:
        from snakelab.coding import image_to_rates

        return image_to_rates(np.asarray(observation[self.key], dtype=float), self.params)


class RadiusLimit:
    """Clips a decoded bias so that its turning radius r = l_e/(N·|C|) (eq. 3.15) stays in
    [r_min, r_max] (Table A.1: 1–25 m); a zero bias stays zero (straight ahead).

    Args:
        effective_length: l_e of the gait, m (:func:`snakelab.gait.effective_length`).
        n_joints: N.
        r_min, r_max: m.
    """

    def __init__(self, effective_length: float, n_joints: int, r_min: float = 1.0,
                 r_max: float = 25.0) -> None:
        le = check.real("effective_length", effective_length, 0.0, lo_open=True, unit="m")
        n = check.integer("n_joints", n_joints, lo=1)
        check.real("r_min", r_min, 0.0, lo_open=True, unit="m")
        check.real("r_max", r_max, r_min, unit="m")
        self.c_max = le / (n * r_min)
        self.c_min = le / (n * r_max)

    def modulate(self, command: Command, observation) -> Command:
        if command.bias is None or command.bias == 0.0:
            return command
        c = math.copysign(min(max(abs(command.bias), self.c_min), self.c_max), command.bias)
        return Command(bias=c, frequency=command.frequency, amplitude=command.amplitude,
                       params=command.params)


class KeepPace:
    """Speed stage: sets the gait frequency from the target's apparent distance.

    f = f_cruise + gain·(distance − distance_ref), clipped to [f_min, f_max] (Hz), and at least
    f_turn·|d| (d: the target's offset in the image, eq. 6.2): a snake turns only while it
    moves (its yaw rate is speed ÷ radius, the radius at least r_min), so a target far to the
    side needs some speed even when it is close. While the target is out of view, or touches
    the left or right image border (where its size, hence its distance, cannot be read), the
    frequency in force stays. The law is a proportional controller on
    the gap to the target (the thesis adjusts the gait frequency for the travel speed, §5.4,
    and measures the distance to the target to track it "with speed control", §6.4); its gains
    are the project's own (``docs/conventions.md#tracking``). The default gap, 3 m, is about
    one body length (9 × 0.35 m): with a turning radius of at least 1 m the snake needs that
    much room to follow a target that turns sharply (the ladder's right angles); with 2 m it
    lost the target at a ladder corner in 2 of 2 seeds, with 3 m in 0 of 2.

    Args:
        distance_ref: m, the gap to keep.
        f_cruise: Hz at that gap.
        gain: Hz per m.
        f_min, f_max: Hz bounds.
        f_turn: Hz per unit of |d|, the speed floor for turning.
        key: observation entry holding the distance estimate (m, or ``None``).
        offset_key: observation entry holding the offset d (or ``None``).
    """

    def __init__(self, distance_ref: float = 3.0, f_cruise: float = 0.2, gain: float = 0.3,
                 f_min: float = 0.05, f_max: float = 0.75, f_turn: float = 0.3,
                 key: str = "distance", offset_key: str = "offset") -> None:
        self.distance_ref = check.real("distance_ref", distance_ref, 0.0, 100.0, lo_open=True, unit="m")
        self.f_min = check.real("f_min", f_min, 0.0, 2.0, lo_open=True, unit="Hz")
        self.f_max = check.real("f_max", f_max, self.f_min, 2.0, unit="Hz")
        self.f_cruise = check.real("f_cruise", f_cruise, self.f_min, self.f_max, unit="Hz")
        self.gain = check.real("gain", gain, 0.0, 100.0, unit="Hz/m")
        self.f_turn = check.real("f_turn", f_turn, 0.0, 2.0, unit="Hz")
        self.key, self.offset_key = key, offset_key
        self.frequency = self.f_cruise

    def reset(self, rng=None) -> None:
        self.frequency = self.f_cruise

    def modulate(self, command: Command, observation) -> Command:
        dist = observation.get(self.key)
        if dist is not None:
            f = self.f_cruise + self.gain * (dist - self.distance_ref)
            d = observation.get(self.offset_key)
            if d is not None:
                f = max(f, self.f_turn * abs(d))
            self.frequency = min(max(f, self.f_min), self.f_max)
        return Command(bias=command.bias, frequency=2.0 * math.pi * self.frequency,
                       amplitude=command.amplitude, params=command.params)


#: The fastest a target may move, m/s (the snake's top speed is about 1.6 m/s at 0.75 Hz).
MAX_TARGET_SPEED = 3.0

#: How far from its start a target may go within an episode, m (the arena's half width).
ARENA_RADIUS = 500.0


def check_track(track, duration: float, dt: float = 0.05) -> None:
    """Check that ``track`` stays a track over ``duration`` s: finite positions within
    :data:`ARENA_RADIUS` of its start, and no faster than :data:`MAX_TARGET_SPEED` between
    samples ``dt`` apart (a jump is not a target the snake can follow).

    Raises:
        ValueError: naming the time and what went wrong.
    """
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
        raise ValueError(f"the track is not finite at t = {t[np.argmax(bad)]:g} s")
    speed = np.hypot(*np.diff(xy, axis=0).T) / dt
    if speed.size and speed.max() > MAX_TARGET_SPEED:
        k = int(np.argmax(speed))
        raise ValueError(f"the target moves at {speed[k]:.3g} m/s at t = {t[k]:g} s, faster than "
                         f"{MAX_TARGET_SPEED:g} m/s: the snake cannot follow it")
    far = np.hypot(*(xy - xy[0]).T) > ARENA_RADIUS
    if np.any(far):
        raise ValueError(f"the track leaves the arena: {ARENA_RADIUS:g} m from its start at "
                         f"t = {t[np.argmax(far)]:g} s")


# --------------------------------------------------------------------------------------------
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
        if not isinstance(self.alternate, bool):
            raise TypeError(f"alternate must be a bool, got {self.alternate!r}")


class TargetTracking(SceneTask):
    """The target-tracking task of thesis §6.3 on the planar snake.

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
        self._side = 1
        self._turn = 0.0
        self.episodes_started = 0
        super().__init__(self._world, sensors={}, control_period=self.params.control_period,
                         snake=snake)
        self.teacher = OffsetTeacher(self.params.gamma)

    def _world(self):
        from snakelab.tasks.scenes import tracking_arena

        track = self.track if self._side > 0 else self.track.mirrored()
        duration = self.params.max_steps * self.params.control_period
        world = tracking_arena(path=track, duration=duration, walls=False)
        x, y, yaw = world.extras["start_pose"]
        world.extras["start_pose"] = (x, y, yaw + self._turn)
        return world

    def initialize_episode(self, rng):
        if self.episodes_started and self.params.alternate:
            self._side = -self._side
        self.episodes_started += 1
        spread = self.params.start_heading_spread
        self._turn = float(rng.uniform(-spread, spread)) if spread > 0 else 0.0
        world = super().initialize_episode(rng)
        self.teacher.reset()
        self._stats = dict(abs_d=0.0, in_view=0, lost_at=None, path=0.0, last_xy=None,
                           distance=[])
        first = self.mask(self.camera.render(world, world.snake.head_pose))
        if not np.any(first):
            raise ValueError("the target is not in view from the start pose: start the track "
                             "ahead of the snake (tracking_arena puts the head 1 m behind the "
                             "track's start, facing along it)")
        return world

    @property
    def side(self) -> int:
        """s of eq. 6.1 for the current episode: +1 the track as given, −1 its mirror image."""
        return self._side

    def observe(self, body) -> dict[str, Any]:
        pose = body.head_pose
        image = self.camera.render(body.world, pose)
        mask = self.mask(image)
        d = target_offset(mask)
        target = body.world.target_xy
        st = self._stats
        if d is not None:
            st["abs_d"] += abs(d)
            st["in_view"] += 1
        if st["last_xy"] is not None:
            st["path"] += float(np.hypot(*(pose[:2] - st["last_xy"])))
        st["last_xy"] = pose[:2].copy()
        st["distance"].append(float(np.hypot(*(target - pose[:2]))))
        return {"time": body.time, "head_pose": pose, "image": image, "mask": mask, "offset": d,
                "distance": apparent_distance(mask, body.world.target.radius,
                                              self.camera.params.fov),
                "target": target, "true_distance": float(np.hypot(*(target - pose[:2])))}

    def rewards(self, body, observation) -> dict[str, Any]:
        return {"tracking": self.teacher.reward(observation["offset"])}

    def termination(self, body, observation) -> str | None:
        if self.teacher.lost >= self.params.lost_steps:
            self._stats["lost_at"] = round(body.time / self.params.control_period)
            return "target lost"
        if round(body.time / self.params.control_period) >= self.params.max_steps:
            return "step limit"
        return None

    def metrics(self, record, body) -> dict[str, Any]:
        """Per episode: mean |d| while the target is in view, the control steps run and the
        step at which the target counted as lost (``None``: never), the head's path length (m)
        and the distance to the target at every control step (m)."""
        st = self._stats
        return {"mean_abs_offset": st["abs_d"] / st["in_view"] if st["in_view"] else math.nan,
                "steps_in_view": st["in_view"], "lost_at": st["lost_at"], "side": self._side,
                "path_length": st["path"], "distance": np.asarray(st["distance"])}


# --------------------------------------------------------------------------------------------
# the controller, training, evaluation, baselines, saved networks
# --------------------------------------------------------------------------------------------
def tracking_gait():
    """The :class:`~snakelab.gait.SlitheringParams` of the tracking controller: the thesis's
    A = 40° (Table A.1) narrowed to 30°, with body regulation from p_head = 0.3 and head
    compensation, so the head camera swings less; 0.2 Hz cruise frequency (the speed stage
    changes it). See ``docs/conventions.md#tracking``."""
    from snakelab.gait import SlitheringParams

    return SlitheringParams(amplitude=math.radians(30.0), temporal_frequency=2.0 * math.pi * 0.2,
                            p_head=0.3, head_compensation=True)


def tracking_network(seed: int | np.random.Generator = 0, grid=(4, 16), plastic: bool = True,
                     weights=None, reward_factor: float = 0.0015, stdp=None):
    """The R-STDP network of §6.3 with Table A.3's parameters: 64 Poisson/parrot inputs, all to
    all onto 2 LIF outputs (left, right), weights from U(500, 501) pA in [−2500, 2500],
    λ = 0.0015, τ_c = 1 s, τ_n = 200 ms.

    Args:
        seed: seed (or generator) of the initial weights and the Poisson inputs.
        grid: the input grid (rows, cols).
        plastic: ``False`` freezes the weights (evaluation, baselines).
        weights: (n_inputs, 2) weights instead of the random start (e.g. trained ones).
        reward_factor: λ, the dopamine written per unit of reward (Table A.3: 0.0015).
        stdp: :class:`~snakelab.snn.RSTDPParams` instead of Table A.3's (other weight bounds,
            time constants, λ; ``snakelab sweep``); then ``reward_factor`` stays at its default.
    """
    from snakelab.snn import RSTDPNetwork, RSTDPParams

    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(
        check.integer("seed", seed, lo=0))
    n = check.integer("grid rows", grid[0], lo=1) * check.integer("grid cols", grid[1], lo=1)
    if stdp is None:
        stdp = RSTDPParams(W_min=-2500.0, W_max=2500.0, reward_factor=reward_factor)
    else:
        check.instance("stdp", stdp, RSTDPParams)
        if reward_factor != 0.0015:
            raise ValueError(f"give either reward_factor or stdp, not both (reward_factor="
                             f"{reward_factor!r}; set stdp.reward_factor instead)")
    w = (500.0, 501.0) if weights is None else np.asarray(weights, dtype=float)
    return RSTDPNetwork(n, 2, stdp=stdp, w_init=w, rng=rng, plastic=plastic)


def braitenberg_weights(grid=(4, 16), peak: float = 2500.0) -> np.ndarray:
    """Hand-wired weights (pA, (n_inputs, 2)): each output listens to its own half of the image,
    most strongly at the edge — the left output to the left columns, falling linearly to 0 at
    the centre, the right output mirrored. A target on the left drives the left output, which
    turns the snake left (Braitenberg's vehicle that turns towards a light)."""
    rows, cols = grid
    c = (np.arange(cols) + 0.5) / cols                  # column centres in (0, 1)
    left = np.clip(1.0 - 2.0 * c, 0.0, None)
    right = np.clip(2.0 * c - 1.0, 0.0, None)
    w = np.stack([np.tile(left, rows), np.tile(right, rows)], axis=1)
    return check.real("peak", peak, 0.0, lo_open=True, unit="pA") * w


def tracking_stack(network, *, learn: bool = True, gait=None, pace: KeepPace | None = None,
                   encoder: MaskEncoder | None = None):
    """The hierarchy of Fig. 6.1 for target tracking, around ``network``.

    Camera mask → :class:`MaskEncoder` → ``network`` → agonist–antagonist decoder → radius
    limit [1, 25] m (Table A.1) → :class:`KeepPace` → the gradient CPG (the thesis's plain CPG,
    ``follow_the_leader=False``: at the task's low gait frequencies a bias travelling with the
    wave reaches the tail only seconds later, far too slow for a 20 Hz steering loop).

    Args:
        network: anything with ``step(rates, reward) -> counts`` for 2 outputs (left, right).
        learn: pass the reward to the network (training) or not (evaluation).
        gait: the gait (default :func:`tracking_gait`).
        pace: the speed stage (default :class:`KeepPace`).
        encoder: the image encoder (default :class:`MaskEncoder`).
    """
    from snakelab.control import CPGController
    from snakelab.gait import effective_length
    from snakelab.tasks.stack import ControllerStack, Pathway, SteeringDecoderStage

    gait = gait if gait is not None else tracking_gait()
    le = effective_length(gait.amplitude, gait.phase_lag, gait.n_joints, 0.35)
    return ControllerStack(
        CPGController(gait, follow_the_leader=False),
        pathways={"tracking": Pathway(encoder or MaskEncoder(), network, SteeringDecoderStage(),
                                      learn=learn)},
        modulators=[RadiusLimit(le, gait.n_joints), pace if pace is not None else KeepPace()])


#: Training defaults: balanced mirrored tracks and a start heading spread of 0.6 rad.
TRAINING = TrackingParams(start_heading_spread=0.6)


@dataclass
class TrackingTraining:
    """The outcome of :func:`train_tracking`.

    Attributes:
        network: the trained network (still plastic).
        episodes: per episode: ``steps``, ``termination``, ``mean_abs_offset``.
        weight_steps, weights: the training step of every stored weight matrix and the
            (K, n_inputs, 2) matrices (pA).
        first_full_episode_step: the training step at which the first episode that reached the
            step limit began (``None``: none did).
        seed: the seed.
    """

    network: Any
    episodes: list[dict]
    weight_steps: np.ndarray
    weights: np.ndarray
    first_full_episode_step: int | None
    seed: int

    @property
    def steps(self) -> int:
        return int(sum(e["steps"] for e in self.episodes))

    def learned_at(self) -> int | None:
        """The training step at which an episode on each side (s = ±1) had reached the step
        limit (the end of the later of the two first full episodes), or ``None``."""
        ends = {}
        for e in self.episodes:
            if e["termination"] == "step limit" and e["side"] not in ends:
                ends[e["side"]] = e["start"] + e["steps"]
        return max(ends.values()) if len(ends) == 2 else None


def train_tracking(steps: int = 25_000, seed: int = 0, *, track=None,
                   params: TrackingParams = TRAINING, network=None, weights_every: int = 250,
                   progress: bool = False, until_learned: bool = False,
                   encoder: MaskEncoder | None = None, stdp=None) -> TrackingTraining:
    """Train the tracking network on ``track`` (default the training sine) for ``steps``
    control steps of 50 ms, episode after episode (thesis §6.3.5).

    Args:
        steps: the budget of control steps.
        seed: seed of everything random (weights, Poisson inputs, start headings).
        track: the training track (it must have ``mirrored()`` with ``params.alternate``).
        params: the task's parameters (default :data:`TRAINING`).
        network: a network to train further (default a fresh :func:`tracking_network`).
        weights_every: store the weights every this many steps (≥ 1).
        progress: a progress bar (steps, episodes, the last episode's mean |d|).
        until_learned: stop as soon as an episode on each side of the track (s = +1 and −1)
            has reached the step limit (the thesis's sign of a learned task, Fig. 6.8).
        encoder: the image encoder (default :class:`MaskEncoder`; e.g. another maximum rate).
        stdp: synapse parameters of the fresh network (:func:`tracking_network`'s ``stdp``;
            default Table A.3's); not with ``network``.
    """
    from snakelab.tasks.record import RecordOptions
    from snakelab.tasks.runner import Environment, train

    steps = check.integer("steps", steps, lo=1)
    seed = check.integer("seed", seed, lo=0)
    every = check.integer("weights_every", weights_every, lo=1)
    if network is not None and stdp is not None:
        raise ValueError("stdp sets the synapses of a fresh network: give either network or "
                         "stdp, not both")
    rng = np.random.default_rng(seed)
    net = network if network is not None else tracking_network(rng, stdp=stdp)
    env = Environment(TargetTracking(track, params),
                      tracking_stack(net, learn=True, encoder=encoder),
                      record=RecordOptions(body=False, poses=False, stack=False,
                                           weights_every=every), seed=rng)
    def learned(records) -> bool:
        sides = {r.metrics["side"] for r in records if r.termination == "step limit"}
        return sides >= {1, -1}

    records = train(env, steps, progress=progress, desc="tracking",
                    summary=lambda rec: {"mean|d|": f"{rec.metrics['mean_abs_offset']:.3f}"},
                    until=learned if until_learned else None)
    eps, w_steps, w_hist, start, first_full = [], [], [], 0, None
    for rec in records:
        eps.append({"steps": rec.steps, "termination": rec.termination, "start": start,
                    "side": rec.metrics["side"],
                    "mean_abs_offset": float(rec.metrics["mean_abs_offset"])})
        if first_full is None and rec.termination == "step limit":
            first_full = start
        for t, w in rec.weights:
            w_steps.append(start + int(round(t / params.control_period)))
            w_hist.append(w["tracking"])
        start += rec.steps
    w_steps.append(start)
    w_hist.append(np.array(net.weights))
    return TrackingTraining(net, eps, np.asarray(w_steps), np.asarray(w_hist), first_full, seed)


@dataclass
class TrackingEvaluation:
    """One frozen-network run along a track (:func:`evaluate_tracking`).

    Attributes:
        record: the episode's :class:`~snakelab.tasks.record.TaskRecord` (head poses every
            control step, the offset d, the true distance and the target's position as sensors).
        track: the track.
        steps: control steps the track asked for; finished: whether the target was kept to the
            end; lost_at: the step at which it was lost (``None``: kept).
        mean_abs_offset: mean |d| while the target was in view; path_length: m, the length
            of the head's path (the head slithers, so it is longer than the track).
    """

    record: Any
    track: Any
    steps: int
    finished: bool
    lost_at: int | None
    mean_abs_offset: float
    path_length: float


def track_steps(track, control_period: float = 0.05, default: float = 120.0) -> int:
    """Control steps to run along ``track``: its ``duration`` (a polyline's) plus 5 s, else
    ``default`` s (120 s = 2,400 steps: the sines never end)."""
    duration = getattr(track, "duration", None)
    duration = default if duration is None else float(duration) + 5.0
    return int(round(duration / control_period))


def evaluate_tracking(network, track, *, steps: int | None = None, seed: int = 0,
                      record_body: bool = False, encoder: MaskEncoder | None = None,
                      sensors: tuple[str, ...] = ()) -> TrackingEvaluation:
    """Run a network without learning along ``track`` from the start.

    The snake starts as in every tracking episode (:func:`~snakelab.tasks.scenes.tracking_arena`):
    its head 1 m behind the track's point at t = 0, facing the direction the track leaves it in,
    so the target is straight ahead.

    Args:
        network: a network (its weights are used as they are; a plastic
            :class:`~snakelab.snn.RSTDPNetwork` is evaluated through a frozen copy of its
            weights, so evaluation never changes it).
        track: a callable t -> (x, y) or polyline vertices.
        steps: control steps (default :func:`track_steps`).
        seed: seed of the Poisson inputs.
        record_body: keep the physics record too (for animations).
        encoder: the image encoder (default :class:`MaskEncoder`).
        sensors: more observation entries to record (e.g. ``("image", "mask")`` for an
            animation with the camera's view).
    """
    from snakelab.snn import RSTDPNetwork
    from snakelab.tasks.record import RecordOptions
    from snakelab.tasks.runner import Environment
    from snakelab.tasks.tracks import as_track

    track = as_track(track)
    n = track_steps(track) if steps is None else check.integer("steps", steps, lo=1)
    if isinstance(network, RSTDPNetwork):
        network = tracking_network(seed, plastic=False, weights=network.weights,
                                   grid=(1, network.n_inputs))
    task = TargetTracking(track, TrackingParams(max_steps=n, alternate=False))
    env = Environment(task, tracking_stack(network, learn=False, encoder=encoder),
                      record=RecordOptions(body=record_body,
                                           sensors=("offset", "target", "true_distance",
                                                    *sensors)),
                      seed=seed)
    rec = env.run(steps=n)
    m = rec.metrics
    finished = rec.termination != "target lost"
    return TrackingEvaluation(rec, track, n, finished, m["lost_at"], float(m["mean_abs_offset"]),
                              float(m["path_length"]))


def baseline_networks(seed: int = 0, grid=(4, 16)) -> dict[str, Any]:
    """The two baselines of the task, frozen: ``"Braitenberg"`` (:func:`braitenberg_weights`)
    and ``"untrained"`` (the initial U(500, 501) weights of ``seed``)."""
    return {"Braitenberg": tracking_network(seed, grid, plastic=False,
                                            weights=braitenberg_weights(grid)),
            "untrained": tracking_network(seed, grid, plastic=False)}


# -- saved networks ------------------------------------------------------------------------------
#: Version of the trained-network file format written by :func:`save_trained`.
TRAINED_VERSION = 1


def save_trained(path, network, *, task: str = "tracking", seed: int | None = None,
                 command: str = "", extra: dict | None = None) -> None:
    """Save a trained network's weights and provenance to a versioned ``.npz``.

    Written to a temporary file in the same folder, then renamed: an interrupted save leaves
    no half-written file behind. Used for every task's network: a network with a connection
    ``mask`` (the avoidance task's :class:`~snakelab.tasks.avoidance.CowardNetwork`) has it
    saved beside its weights.

    Args:
        path: the ``.npz`` file.
        network: the network (its ``weights``, ``mask`` if it has one, and ``stdp``/``lif``
            parameters are kept).
        task: which task it was trained for (checked on loading).
        seed, command: how it was made (the exact command line and seed).
        extra: more JSON-able facts (e.g. training steps, episodes).
    """
    import json
    import os
    import tempfile
    from dataclasses import asdict
    from pathlib import Path

    from snakelab import __version__

    path = Path(path)
    meta = {"format": "snakelab trained network", "version": TRAINED_VERSION, "task": task,
            "snakelab_version": __version__, "seed": seed, "command": command,
            "n_inputs": int(network.n_inputs), "n_outputs": int(network.n_outputs),
            "stdp": asdict(network.stdp), "lif": asdict(network.lif), **(extra or {})}
    arrays = {"weights": np.asarray(network.weights)}
    if getattr(network, "mask", None) is not None:
        arrays["mask"] = np.asarray(network.mask, dtype=bool)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".npz", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            np.savez(f, meta=np.array(json.dumps(meta)), **arrays)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)        # a temporary file is private; the result is not
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def read_trained(path, task: str) -> tuple[dict, dict[str, np.ndarray]]:
    """Read and check a file written by :func:`save_trained` for ``task``, without building
    the network (each task's loader builds its own: :func:`load_trained`,
    :func:`snakelab.tasks.avoidance.load_avoidance`).

    Returns:
        (meta, arrays): the saved provenance, and ``"weights"`` ((n_inputs, n_outputs) finite
        floats) plus ``"mask"`` (bools of the same shape) if the network had one.

    Raises:
        FileNotFoundError: no such file.
        ValueError: not a snakelab trained-network file, a damaged one, another format version,
            a network for another task, or weights (or a mask) of the wrong shape.
    """
    import json
    import zipfile
    from pathlib import Path

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no trained network at path {str(path)!r}")
    try:
        with np.load(path, allow_pickle=False) as f:
            meta = json.loads(str(f["meta"]))
            arrays = {"weights": np.array(f["weights"], dtype=float)}
            if "mask" in f.files:
                arrays["mask"] = np.array(f["mask"])
    except (KeyError, ValueError, OSError, zipfile.BadZipFile, json.JSONDecodeError) as exc:
        raise ValueError(f"path {str(path)!r} is not a readable snakelab trained-network file "
                         f"({type(exc).__name__}: {exc})") from exc
    if not isinstance(meta, dict) or meta.get("format") != "snakelab trained network":
        raise ValueError(f"path {str(path)!r} is not a snakelab trained-network file")
    if meta.get("version") != TRAINED_VERSION:
        raise ValueError(f"path {str(path)!r} has format version {meta.get('version')!r}; this "
                         f"snakelab reads version {TRAINED_VERSION}")
    if meta.get("task") != task:
        raise ValueError(f"path {str(path)!r} holds a network for the task {meta.get('task')!r}, "
                         f"not {task!r}")
    weights = arrays["weights"]
    shape = (meta.get("n_inputs"), meta.get("n_outputs"))
    if weights.shape != shape or not np.all(np.isfinite(weights)):
        raise ValueError(f"path {str(path)!r} is damaged: weights of shape {weights.shape}, "
                         f"expected {shape} finite values")
    mask = arrays.get("mask")
    if mask is not None and (mask.dtype != bool or mask.shape != shape):
        raise ValueError(f"path {str(path)!r} is damaged: a mask of shape {mask.shape} and type "
                         f"{mask.dtype}, expected {shape} bools")
    return meta, arrays


def load_trained(path, *, task: str = "tracking", plastic: bool = False, seed: int = 0):
    """Load a network saved by :func:`save_trained` for ``task``.

    Returns:
        (network, meta): a :func:`tracking_network` with the saved weights (frozen unless
        ``plastic``), and the saved provenance.

    Raises:
        FileNotFoundError: no such file.
        ValueError: not a snakelab trained-network file, a damaged one, another format version,
            a network for another task, or a masked network (load those with their task's
            loader, e.g. :func:`snakelab.tasks.avoidance.load_avoidance`).
    """
    from snakelab.snn import LIFParams, RSTDPNetwork, RSTDPParams

    meta, arrays = read_trained(path, task)
    if "mask" in arrays:
        raise ValueError(f"path {str(path)!r} holds a network with a connection mask (task "
                         f"{task!r}); load it with that task's loader, e.g. "
                         f"snakelab.tasks.avoidance.load_avoidance")
    weights = arrays["weights"]
    net = RSTDPNetwork(weights.shape[0], weights.shape[1], lif=LIFParams(**meta["lif"]),
                       stdp=RSTDPParams(**meta["stdp"]), w_init=weights,
                       rng=np.random.default_rng(check.integer("seed", seed, lo=0)),
                       plastic=bool(plastic))
    return net, meta


#: The trained tracking network shipped with the course (``data/`` of the repository).
SHIPPED_NETWORK = Path(__file__).resolve().parents[2] / "data" / "tracking_network.npz"


def load_shipped(*, plastic: bool = False, seed: int = 0):
    """The shipped trained network, :data:`SHIPPED_NETWORK`, through :func:`load_trained`.

    Returns:
        (network, meta), as :func:`load_trained`.

    Raises:
        FileNotFoundError: the file is not there (snakelab run outside its repository).
    """
    return load_trained(SHIPPED_NETWORK, plastic=plastic, seed=seed)
