"""What several tasks share: the target in the image, the offset teacher, the radius limit,
keeping pace, the tracking gait and the steering stack (thesis §6.3–6.5, Fig. 6.1).

- :func:`target_offset` (eq. 6.2) and :func:`tracking_reward` (eq. 6.3): where the target is
  in the image, and the reward that pulls it to the centre; :func:`apparent_distance`, its
  distance from its size in the image. Tracking and tracking with avoidance read them;
  :func:`ball_distance`, the distance from the image area, and :func:`target_readings`, the
  offset and a distance from one pass over the mask, are the 3-D task's.
- :class:`OffsetTeacher`: the tracking pathway's teacher (its memory of the last offset);
  :class:`TargetEpisodes`: the episodes, reward, end and metrics of the tracking tasks built
  on it (planar and 3-D).
- :class:`RadiusLimit`: the decoded bias clipped to turning radii of [1, 25] m (Table A.1).
- :class:`KeepPace` (the fixed 3 m gap, the stacks' default) and :class:`FollowPace` (issue
  22's candidate: a short gap widened while the target is off centre, a stop before the
  target): the speed stage, the gait frequency from the target's distance.
- :func:`tracking_gait`: the gait of every planar task (A = 30°, 0.2 Hz cruise).
- :func:`steering_stack`: the hierarchy of Fig. 6.1 around a task's pathways: decoder → radius
  limit → (speed stage) → CPG.

Units: SI and rad; frequencies of the speed stage in Hz.
"""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from snakelab import _validate as check
from snakelab._jit import ENGINE
from snakelab._jit import jit as _jit
from snakelab.tasks.stack import Command

__all__ = ["FollowPace", "KeepPace", "OffsetTeacher", "RadiusLimit", "TargetEpisodes",
           "apparent_distance", "ball_distance", "steering_stack", "target_offset",
           "target_readings", "tracking_gait", "tracking_reward"]


# -- the target in the image ------------------------------------------------------------------
#: the moments of a boolean mask in one compiled pass (:func:`_mask_moments`); ``False``: numpy
FAST = ENGINE == "numba"


@_jit
def _mask_moments(m, out):  # pragma: no cover - compiled
    """out = [M00, M10, M01 (columns and rows weighted at k + ½), first and last column, first
    and last row with a set pixel (−1 without)] of a boolean mask, in one pass. Every term is a
    multiple of ½ and every sum exact, so the sums equal numpy's in any order."""
    h, w = m.shape
    m00 = 0.0
    m10 = 0.0
    m01 = 0.0
    c0 = w
    c1 = -1
    r0 = h
    r1 = -1
    for r in range(h):
        for c in range(w):
            if m[r, c]:
                m00 += 1.0
                m10 += c + 0.5
                m01 += r + 0.5
                c0 = min(c0, c)
                c1 = max(c1, c)
                r0 = min(r0, r)
                r1 = max(r1, r)
    out[0], out[1], out[2] = m00, m10, m01
    out[3], out[4] = (c0, c1) if c1 >= 0 else (-1, -1)
    out[5], out[6] = (r0, r1) if r1 >= 0 else (-1, -1)


def _moments(m: np.ndarray) -> list[float]:
    """[M00, M10, M01, first and last column, first and last row with a set pixel (−1
    without)] of a 2-D mask as Python floats, the readings' one input: from the compiled
    :func:`_mask_moments` for a C-contiguous boolean mask with numba, from numpy otherwise
    (pixels weighted by their values, as ``target_offset`` always read a 0/1 image). Every sum
    is exact (multiples of ½), so both give the same bits; Python floats because the readings'
    arithmetic on them is the same IEEE arithmetic as on numpy's scalars, several times
    faster."""
    if FAST and m.dtype == np.bool_ and m.ndim == 2 and m.flags.c_contiguous:
        out = np.empty(7)
        _mask_moments(m, out)
        return out.tolist()
    h, w = m.shape
    cols = m.sum(axis=0, dtype=float)
    rows = m.sum(axis=1, dtype=float)
    c, r = np.flatnonzero(cols), np.flatnonzero(rows)
    ends = [float(c[0]), float(c[-1]), float(r[0]), float(r[-1])] if c.size else [-1.0] * 4
    return [float(cols.sum()), float(cols @ (np.arange(w) + 0.5)),
            float(rows @ (np.arange(h) + 0.5)), *ends]


def _mask(mask, name: str = "mask", dtype=None) -> np.ndarray:
    m = np.asarray(mask, dtype=dtype)
    if m.ndim != 2:
        raise ValueError(f"{name} must be a 2-D image (H, W), got shape {m.shape}")
    return m


def _check_ball(radius: float, fov: float) -> None:
    check.real("radius", radius, 0.0, lo_open=True, unit="m")
    check.real("fov", fov, 0.0, math.pi, lo_open=True, hi_open=True, unit="rad")


def _offset_of(mo: list[float], w: int) -> float | None:
    """:func:`target_offset` from the moments."""
    if mo[0] <= 0:
        return None
    return float(2.0 * mo[1] / (mo[0] * w) - 1.0)


def _extent_distance_of(mo: list[float], h: int, w: int, radius: float,
                        fov: float) -> float | None:
    """:func:`apparent_distance` from the moments."""
    f = w / (2.0 * math.tan(fov / 2.0))
    c0, c1, r0, r1 = int(mo[3]), int(mo[4]), int(mo[5]), int(mo[6])
    if c1 < 0 or c0 == 0 or c1 == w - 1:
        return None
    c = math.cos(math.atan((mo[1] / mo[0] - w / 2.0) / f))
    diameter = max((c1 - c0 + 1) * c * c, (r1 - r0 + 1) * c)
    rho = math.atan(diameter / (2.0 * f))
    return radius / max(math.sin(rho), 1e-9)


def _area_distance_of(mo: list[float], h: int, w: int, radius: float,
                      fov: float) -> float | None:
    """:func:`ball_distance` from the moments."""
    c0, c1, r0, r1 = int(mo[3]), int(mo[4]), int(mo[5]), int(mo[6])
    if c1 < 0 or c0 == 0 or c1 == w - 1 or r0 == 0 or r1 == h - 1:
        return None
    f = w / (2.0 * math.tan(fov / 2.0))
    area = mo[0]
    return _area_distance(area, mo[1] / area - w / 2.0, mo[2] / area - h / 2.0, f, radius)


@_jit
def _area_distance(area: float, u: float, v: float, f: float, radius: float) -> float:
    """The distance of a ball whose image has ``area`` px and its centroid at (u, v) px from
    the image centre, for a focal length ``f`` px (:func:`ball_distance`); compiled, the same
    IEEE operations as in Python (no fast-math), about 20 µs less per reading here."""
    c2 = 1.0 / (1.0 + (u * u + v * v) / (f * f))                  # cos²α
    q = area / (math.pi * f * f)
    s2 = q * c2 ** 1.5
    for _ in range(8):
        s2 = min(q * max(c2 - s2, 1e-12) ** 1.5 / math.sqrt(max(1.0 - s2, 1e-12)), 0.999 * c2)
    return radius / max(math.sqrt(s2), 1e-9)


def target_offset(mask) -> float | None:
    """The target's horizontal position in the image, eq. (6.2): d = 2·M10/(M00·W) − 1.

    Args:
        mask: (H, W) boolean or 0/1 image of the target's pixels.

    Returns:
        d ∈ [−1, 1] (−1: left edge, 0: centre, +1: right edge), or ``None`` when no pixel is set.
        Columns are weighted at their centres (k + ½), so a one-pixel target at the centre gives 0.
    """
    m = _mask(mask)
    return _offset_of(_moments(m), m.shape[1])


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
    return _distance(mask, radius, fov, _extent_distance_of)


def ball_distance(mask, radius: float, fov: float) -> float | None:
    """Distance (m) to a ball of ``radius`` (m) from the *area* of its image in the mask of a
    camera with a horizontal field of view ``fov`` (rad) and square pixels: the 3-D head
    camera's reading (docs/conventions.md#tracking-3d), where the head's pitch and roll put the
    ball far above or below the optical axis, which :func:`apparent_distance` (extents
    corrected for the horizontal angle only) reads about 9 % short.

    A ball of angular radius ρ seen at the angle α off the optical axis (from the mask's
    centroid, both image axes) images as an ellipse of area π·f²·sin²ρ·cos ρ/(cos²α − sin²ρ)^{3/2}
    (f = W/(2·tan(fov/2)) px); the pixel count gives that area without the pixel rounding of
    an extent, and sin ρ is solved for by fixed-point iteration; the distance is radius/sin ρ.
    ``None`` without target pixels, or when they touch any border of the image (the ball is
    cut: its area says nothing).
    """
    return _distance(mask, radius, fov, _area_distance_of)


def _distance(mask, radius: float, fov: float, reading) -> float | None:
    """A distance ``reading`` (``_extent_distance_of``, ``_area_distance_of``) of the mask's
    target pixels (read as a boolean mask), after the inputs' checks."""
    m = _mask(mask, dtype=bool)
    _check_ball(radius, fov)
    return reading(_moments(m), *m.shape, radius, fov)


#: The distance readings of :func:`target_readings`: the extents (:func:`apparent_distance`)
#: and the area (:func:`ball_distance`).
_DISTANCE = {"extent": _extent_distance_of, "area": _area_distance_of}


def target_readings(mask, radius: float, fov: float,
                    distance: str = "area") -> tuple[float | None, float | None]:
    """The target's offset (:func:`target_offset`, eq. 6.2) and the ball's distance (m) from
    one pass over the mask: what the 3-D tracking task reads at every control step.

    Args:
        mask: (H, W) boolean or 0/1 image of the target's pixels.
        radius: m, the ball's radius, > 0.
        fov: rad, the camera's horizontal field of view, in (0, π).
        distance: ``"area"`` (:func:`ball_distance`) or ``"extent"``
            (:func:`apparent_distance`).

    Returns:
        ``(target_offset(mask), ball_distance(mask, radius, fov))`` (or
        ``apparent_distance``), equal to the two functions' results bit for bit: with numba,
        both come from the one compiled pass of :func:`_mask_moments` over a boolean mask.
    """
    if distance not in _DISTANCE:
        raise ValueError(f"distance must be one of {tuple(_DISTANCE)}, got {distance!r}")
    m = _mask(mask)
    _check_ball(radius, fov)
    mo = _moments(m)
    pixels = mo if m.dtype == np.bool_ else _moments(m.astype(bool))  # the distance counts pixels
    return _offset_of(mo, m.shape[1]), _DISTANCE[distance](pixels, *m.shape, radius, fov)


class OffsetTeacher:
    """The teacher of the tracking pathway (thesis §6.3.3): from the target's offset d in the
    image, the reward of eq. 6.3, −r to the left and +r to the right output. It remembers the
    last offset seen and counts the steps the target has been out of view; while it is, the
    last d stays (a lost target keeps pushing the weights the way it went out).

    :meth:`observe` is the task's bookkeeping of each control step; :meth:`reward` and
    :attr:`lost` only read.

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

    def observe(self, d: float | None) -> None:
        """The offset d of this control step (``None``: out of view)."""
        if d is None:
            self.lost += 1
        else:
            self.lost = 0
            self.d_last = d

    def reward(self) -> np.ndarray:
        """(left, right) rewards for the offset last seen."""
        r = tracking_reward(self.d_last, self.gamma)
        return np.array([-r, r])


class TargetEpisodes:
    """What the tracking tasks (planar and 3-D) share around their :class:`OffsetTeacher`:
    mirrored episodes, the start turn, the per-episode statistics, the reward, the episode end
    and the metrics (thesis §6.3.1, §6.3.5). A mixin of a :class:`~snakelab.tasks.runner.Task`
    whose ``params`` have ``gamma``, ``lost_steps``, ``max_steps``, ``control_period``,
    ``alternate`` and ``start_heading_spread``
    (:class:`~snakelab.tasks.tracking.task.TrackingParams`).

    A task calls :meth:`_next_episode` at the start of its ``initialize_episode`` (the side
    and the turn for the scene it builds) and :meth:`_clear_episode` once the scene stands.
    Its observations carry ``"offset"``, ``"head_pose"`` and ``"true_distance"``.
    """

    _side: int = 1
    _turn: float = 0.0
    episodes_started: int = 0

    @property
    def side(self) -> int:
        """s of eq. 6.1 for the current episode: +1 the track as given, −1 its mirror image."""
        return self._side

    def _next_episode(self, rng) -> None:
        """Mirror the track at every reset after the first (``params.alternate``) and draw
        the start turn U(−spread, spread)."""
        if self.episodes_started and self.params.alternate:
            self._side = -self._side
        self.episodes_started += 1
        spread = self.params.start_heading_spread
        self._turn = float(rng.uniform(-spread, spread)) if spread > 0 else 0.0

    def _clear_episode(self) -> None:
        """A new episode's teacher and statistics."""
        self.teacher.reset()
        self._stats = dict(abs_d=0.0, in_view=0, path=0.0, last_xy=None, distance=[])

    def after_observe(self, body, observation) -> None:
        st, d, xy = self._stats, observation["offset"], observation["head_pose"][:2]
        if d is not None:
            st["abs_d"] += abs(d)
            st["in_view"] += 1
        if st["last_xy"] is not None:
            st["path"] += float(np.hypot(*(xy - st["last_xy"])))
        st["last_xy"] = xy.copy()
        st["distance"].append(observation["true_distance"])

    def before_step(self, body, observation) -> None:
        self.teacher.observe(observation["offset"])

    def rewards(self, body, observation) -> dict:
        return {"tracking": self.teacher.reward()}

    def termination(self, body, observation) -> str | None:
        if self.teacher.lost >= self.params.lost_steps:
            return "target lost"
        if round(body.time / self.params.control_period) >= self.params.max_steps:
            return "step limit"
        return None

    def metrics(self, record, body) -> dict:
        """Per episode: mean |d| while the target is in view, the observations it was in view
        in (``steps_in_view``: the start's and one after each control step, so at most
        steps + 1; the mean is over the same), the step at which it counted as lost
        (``None``: never), the side, the head's path length (m) and the head–target distance
        at every observation (m: steps + 1 values)."""
        st = self._stats
        return {"mean_abs_offset": st["abs_d"] / st["in_view"] if st["in_view"] else math.nan,
                "steps_in_view": st["in_view"],
                "lost_at": record.steps if record.termination == "target lost" else None,
                "side": self._side, "path_length": st["path"],
                "distance": np.asarray(st["distance"])}


# -- stages of the stack ------------------------------------------------------------------------
class RadiusLimit:
    """Clips a decoded bias so that its turning radius r = l_e/(N·|C|) (eq. 3.15) stays in
    [r_min, r_max] (Table A.1: 1–25 m); a zero bias stays zero (straight ahead).

    Both ends clip: a bias stronger than C_max = l_e/(N·r_min) is cut to it, and a bias
    weaker than C_min = l_e/(N·r_max) (a radius beyond r_max) is *raised* to C_min, with its
    sign: only an exact zero drives straight, any other bias turns at r_max or tighter
    (``c_min``, ``c_max``, rad).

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


def _check_keys(stage, observation) -> None:
    """A speed stage's ``key`` must name an entry of the task's observation (the entry may
    hold ``None``: no reading this step); a misspelt key would leave the frequency where it is
    for the whole run. (``offset_key`` may be missing: a task without an offset reading has no
    turning floor.)"""
    k = stage.key
    if k is not None and k not in observation:
        raise ValueError(f"{type(stage).__name__}'s key must name an entry of the task's "
                         f"observation {sorted(observation)}, got {k!r}")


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
        f_cruise = check.real("f_cruise", f_cruise, unit="Hz")
        if not self.f_min <= f_cruise <= self.f_max:
            raise ValueError(f"f_cruise must be in [f_min, f_max] = [{self.f_min:g}, "
                             f"{self.f_max:g}] Hz, got {f_cruise!r} (the default is 0.2 Hz: "
                             f"with f_max below it, pass an f_cruise too)")
        self.f_cruise = f_cruise
        self.gain = check.real("gain", gain, 0.0, 100.0, unit="Hz/m")
        self.f_turn = check.real("f_turn", f_turn, 0.0, 2.0, unit="Hz")
        self.key, self.offset_key = key, offset_key
        self.frequency = self.f_cruise

    def reset(self, rng=None) -> None:
        self.frequency = self.f_cruise

    def modulate(self, command: Command, observation) -> Command:
        _check_keys(self, observation)
        dist = observation.get(self.key)
        if dist is not None:
            f = self.f_cruise + self.gain * (dist - self.distance_ref)
            d = observation.get(self.offset_key)
            if d is not None:
                f = max(f, self.f_turn * abs(d))
            self.frequency = min(max(f, self.f_min), self.f_max)
        return Command(bias=command.bias, frequency=2.0 * math.pi * self.frequency,
                       amplitude=command.amplitude, params=command.params)


class FollowPace:
    """A speed stage (issue 22's candidate, not yet the default): a short gap that follows the
    track, widened while the target is far off the centre of the view, and a stop instead of
    running into the target.

    Every control step with a distance reading D (m, the target's apparent size; see
    :class:`KeepPace`)::

        h ← max(|d|, h·e^{−Δt/τ_hold})                      held offset (d: eq. 6.2)
        g = gap + (gap_wide − gap)·clip((h − d_wide)/(1 − d_wide), 0, 1)
        f = gain·(D − g)                                      proportional on the gap
        f ← max(f, f_turn·|d|)    only while D > gap_stop     turning needs motion
        f ← clip(f, 0, f_max);    f = 0 while D < gap_stop    stop, never touch

    - A follower that heads at the target from a gap g low-passes the track (its swing is about
      1/√(1 + (2πg/λ)²) of a sine's of wavelength λ): a short ``gap`` follows the track.
    - A target far to the side (|d| near 1, the edge of the view) needs room: a turning radius
      of at least 1 m cannot point a snake at a target inside its turning circle. While the
      held offset h is above ``d_wide`` the gap grows towards ``gap_wide``: the snake slows
      and lets the target draw ahead, then closes again once it is centred.
    - A target that stands still is approached to ``gap`` and waited for (f = 0: the body
      keeps its shape and stands); below ``gap_stop`` nothing moves it forward.
    - While it stands, the bias the gait is given stays (``stand_bias="command"``: the last
      commanded one, towards which a CPG's bias still glides for about a second, curling the
      body on its wheels and swinging the head) or is the bias the gait holds at that moment
      (``stand_bias="gait"``: read from the stack's gait, :attr:`~snakelab.tasks.stack.
      GaitStage.bias_in_force`, so the body keeps the shape it has; docs/conventions.md#tracking
      measures both).

    While the target is out of view or cut by the image border (no distance), the frequency in
    force stays. See ``docs/conventions.md#tracking`` for what each choice was measured on.

    Args:
        gap: m, the gap kept to a centred target.
        gap_wide: m, the gap while the target is at the edge of the view (≥ gap).
        d_wide: |d| above which the gap widens, in [0, 1).
        tau_hold: s, how long a large offset keeps the gap wide (decay time constant).
        gain: Hz per m of distance beyond the gap.
        gap_stop: m, below it the snake stands still (≤ gap).
        f_max: Hz.
        f_turn: Hz per unit of |d|, the speed floor for turning (only beyond ``gap_stop``).
        control_period: s between two calls.
        key, offset_key: observation entries of the distance (m or ``None``) and of d.
        stand_bias: ``"command"`` or ``"gait"``: which bias stays while the snake stands (see
            above); ``"gait"`` needs a stack whose gait reports ``bias_in_force`` (a CPG's),
            else it falls back to ``"command"``.
    """

    STAND_BIAS = ("command", "gait")

    def __init__(self, gap: float = 0.9, gap_wide: float = 3.0, d_wide: float = 0.4,
                 tau_hold: float = 3.0, gain: float = 0.6, gap_stop: float = 0.7,
                 f_max: float = 0.75, f_turn: float = 0.3, control_period: float = 0.05,
                 key: str = "distance", offset_key: str = "offset",
                 stand_bias: str = "command") -> None:
        self.gap = check.real("gap", gap, 0.0, 100.0, lo_open=True, unit="m")
        self.gap_wide = check.real("gap_wide", gap_wide, self.gap, 100.0, unit="m")
        self.d_wide = check.real("d_wide", d_wide, 0.0, 1.0, hi_open=True)
        self.tau_hold = check.real("tau_hold", tau_hold, 0.0, 1e3, unit="s")
        self.gain = check.real("gain", gain, 0.0, 100.0, lo_open=True, unit="Hz/m")
        self.gap_stop = check.real("gap_stop", gap_stop, 0.0, self.gap, unit="m")
        self.f_max = check.real("f_max", f_max, 0.0, 2.0, lo_open=True, unit="Hz")
        self.f_turn = check.real("f_turn", f_turn, 0.0, 2.0, unit="Hz")
        self.control_period = check.real("control_period", control_period, 0.0, 10.0,
                                         lo_open=True, unit="s")
        self.key, self.offset_key = key, offset_key
        if stand_bias not in self.STAND_BIAS:
            raise ValueError(f"stand_bias must be one of {self.STAND_BIAS}, got {stand_bias!r}")
        self.stand_bias = stand_bias
        self._gait = None
        self.reset()

    def bind(self, gait) -> None:
        """Called by the stack with its gait stage (read for ``stand_bias="gait"``)."""
        self._gait = gait

    def reset(self, rng=None) -> None:
        self.frequency = 0.0
        self.hold = 0.0
        self.gap_now = self.gap

    def modulate(self, command: Command, observation) -> Command:
        _check_keys(self, observation)
        d = observation.get(self.offset_key)
        decay = math.exp(-self.control_period / self.tau_hold) if self.tau_hold > 0 else 0.0
        self.hold *= decay
        if d is not None:
            self.hold = max(self.hold, abs(d))
        w = min(max((self.hold - self.d_wide) / (1.0 - self.d_wide), 0.0), 1.0)
        self.gap_now = self.gap + (self.gap_wide - self.gap) * w
        dist = observation.get(self.key)
        if dist is not None:
            if dist < self.gap_stop:
                f = 0.0
            else:
                f = self.gain * (dist - self.gap_now)
                if d is not None:
                    f = max(f, self.f_turn * abs(d))
            self.frequency = min(max(f, 0.0), self.f_max)
        # standing: the bias in force stays too (a bias that changes bends the body, and a
        # body that bends on wheels crawls: it would creep into the target)
        bias = command.bias if self.frequency > 0.0 else None
        if bias is None and self.stand_bias == "gait" and self._gait is not None:
            bias = getattr(self._gait, "bias_in_force", None)
        return Command(bias=bias, frequency=2.0 * math.pi * self.frequency,
                       amplitude=command.amplitude, params=command.params)


def tracking_gait():
    """The :class:`~snakelab.gait.SlitheringParams` of the tracking controller: the thesis's
    A = 40° (Table A.1) narrowed to 30°, with body regulation from p_head = 0.3 and head
    compensation, so the head camera swings less; 0.2 Hz cruise frequency (the speed stage
    changes it). See ``docs/conventions.md#tracking``."""
    from snakelab.gait import SlitheringParams

    return SlitheringParams(amplitude=math.radians(30.0), temporal_frequency=2.0 * math.pi * 0.2,
                            p_head=0.3, head_compensation=True)


def steering_stack(pathways: Mapping, *, gait=None, pace=None, selection=None):
    """The hierarchy of Fig. 6.1 around ``pathways``: each pathway's decoder gives a turning
    bias, the selection picks one, the radius limit [1, 25] m (Table A.1) clips it, the speed
    stage (if any) sets the frequency, and the gradient CPG turns it into joint set-points
    (the thesis's plain CPG, ``follow_the_leader=False``: at the tasks' low gait frequencies a
    bias travelling with the wave reaches the tail only seconds later, far too slow for a 20 Hz
    steering loop).

    Args:
        pathways: name -> :class:`~snakelab.tasks.stack.Pathway`.
        gait: the gait (default :func:`tracking_gait`).
        pace: the speed stage (e.g. :class:`KeepPace`); ``None``: the gait's fixed frequency.
        selection: the selection stage (needed with several pathways).
    """
    from snakelab.control import CPGController
    from snakelab.gait import effective_length
    from snakelab.tasks.stack import ControllerStack

    if pace is not None and (isinstance(pace, type) or not callable(getattr(pace, "modulate", None))):
        raise TypeError(f"pace must be a speed stage with a modulate method, e.g. KeepPace() or "
                        f"FollowPace(), got {pace!r}"
                        + (" (the class: call it)" if isinstance(pace, type) else ""))
    gait = gait if gait is not None else tracking_gait()
    le = effective_length(gait.amplitude, gait.phase_lag, gait.n_joints, 0.35)
    modulators = [RadiusLimit(le, gait.n_joints)] + ([pace] if pace is not None else [])
    return ControllerStack(CPGController(gait, follow_the_leader=False), pathways=dict(pathways),
                           selection=selection, modulators=modulators)
