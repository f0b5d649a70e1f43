"""What several tasks share: the target in the image, the offset teacher, the radius limit,
keeping pace, the tracking gait and the steering stack (thesis §6.3–6.5, Fig. 6.1).

- :func:`target_offset` (eq. 6.2) and :func:`tracking_reward` (eq. 6.3): where the target is
  in the image, and the reward that pulls it to the centre; :func:`apparent_distance`, its
  distance from its size in the image. Tracking and tracking with avoidance read them.
- :class:`OffsetTeacher`: the tracking pathway's teacher (its memory of the last offset).
- :class:`RadiusLimit`: the decoded bias clipped to turning radii of [1, 25] m (Table A.1).
- :class:`KeepPace`: the speed stage, the gait frequency from the target's distance.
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
from snakelab.tasks.stack import Command

__all__ = ["KeepPace", "OffsetTeacher", "RadiusLimit", "apparent_distance", "steering_stack",
           "target_offset", "tracking_gait", "tracking_reward"]


# -- the target in the image ------------------------------------------------------------------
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


# -- stages of the stack ------------------------------------------------------------------------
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

    gait = gait if gait is not None else tracking_gait()
    le = effective_length(gait.amplitude, gait.phase_lag, gait.n_joints, 0.35)
    modulators = [RadiusLimit(le, gait.n_joints)] + ([pace] if pace is not None else [])
    return ControllerStack(CPGController(gait, follow_the_leader=False), pathways=dict(pathways),
                           selection=selection, modulators=modulators)
