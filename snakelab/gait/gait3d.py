"""The extended gait equation for the 3-D modular snake (thesis §7.2, eq. 7.1).

Joints alternate lateral (yaw; odd joints n = 1, 3, …) and dorsal (pitch; even joints):

    φ_odd(n, t)  = C_odd  + P_n·A_odd ·sin(Ω_odd·n  + ω_odd·t)
    φ_even(n, t) = C_even + P_n·A_even·sin(Ω_even·n + ω_even·t + δ)

with spatial frequency Ω = x·2π/N_group (x waves along the body; each group, lateral or dorsal,
holds about half of the joints) and body-regulation factors P_n (linear head → tail as in
:func:`snakelab.gait.body_profile`). n counts joints from the head, 1 … N.

Parameter sets (:func:`gait3d_preset`):

- slithering: a lateral travelling wave plus a dorsal wave of twice the lateral frequency and
  twice the spatial frequency that lifts the parts of the body that are not pushing;
- rolling: Ω = 0 (the whole body bends into one arc), equal amplitudes, δ = π/2, so the arc
  rotates about the body axis and the robot rolls sideways;
- sidewinding: both waves travelling (Ω ≠ 0) with δ = π/2; the robot moves sideways, at an angle
  to its body axis. (The thesis's sentence that sidewinding has Ω = 0 describes rolling.)

Units: rad, s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from snakelab import _validate as check

JOINT_LIMIT_3D = math.pi / 2


@dataclass(frozen=True)
class Gait3DParams:
    """Parameters of (7.1).

    Attributes:
        n_joints: total number of joints (lateral and dorsal), ≥ 2.
        amplitude_lateral, amplitude_dorsal: A_odd, A_even, rad, in [0, π/2].
        frequency_lateral, frequency_dorsal: ω_odd, ω_even, rad/s, in [0, 4π].
        spatial_lateral, spatial_dorsal: Ω_odd, Ω_even, rad per joint of the group, in [−2π, 2π].
        offset_lateral, offset_dorsal: C_odd, C_even, rad.
        phase_offset: δ between the dorsal and the lateral wave, rad.
        p_head, p_tail: body-regulation factors, in [0, 1].
        first_lateral: joint 1 is lateral (True) or dorsal (False).
    """

    n_joints: int = 13
    amplitude_lateral: float = math.radians(30.0)
    amplitude_dorsal: float = math.radians(30.0)
    frequency_lateral: float = 0.75 * math.pi
    frequency_dorsal: float = 0.75 * math.pi
    spatial_lateral: float = 0.0
    spatial_dorsal: float = 0.0
    offset_lateral: float = 0.0
    offset_dorsal: float = 0.0
    phase_offset: float = math.pi / 2
    p_head: float = 1.0
    p_tail: float = 1.0
    first_lateral: bool = True

    def __post_init__(self) -> None:
        check.integer("n_joints", self.n_joints, lo=2)
        lim = JOINT_LIMIT_3D
        for side in ("lateral", "dorsal"):
            a = check.real(f"amplitude_{side}", getattr(self, f"amplitude_{side}"), 0.0, lim, unit="rad")
            check.real(f"frequency_{side}", getattr(self, f"frequency_{side}"), 0.0, 4 * math.pi, unit="rad/s")
            check.real(f"spatial_{side}", getattr(self, f"spatial_{side}"), -2 * math.pi, 2 * math.pi, unit="rad")
            c = check.real(f"offset_{side}", getattr(self, f"offset_{side}"), -lim, lim, unit="rad")
            peak = a * max(self.p_head, self.p_tail) + abs(c)
            if peak > lim + 1e-12:
                raise ValueError(f"amplitude_{side}·max(P) + |offset_{side}| must be within the joint "
                                 f"limit [0, {lim:.4g}] rad, got {peak:.4g} rad")
        check.real("phase_offset", self.phase_offset, unit="rad")
        check.real("p_head", self.p_head, 0.0, 1.0)
        check.real("p_tail", self.p_tail, 0.0, 1.0)

    def with_(self, **changes) -> "Gait3DParams":
        """A copy with the named fields changed (validated again)."""
        return replace(self, **changes)

    @property
    def lateral_mask(self) -> np.ndarray:
        """Boolean array (N,): True where joint n is lateral."""
        n = np.arange(1, self.n_joints + 1)
        odd = n % 2 == 1
        return odd if self.first_lateral else ~odd


def gait3d_joint_angles(params: Gait3DParams, t) -> np.ndarray:
    """Joint angles of (7.1), rad; shape (N,) for scalar t, (T, N) for a 1-D array."""
    check.instance("params", params, Gait3DParams)
    arr = np.asarray(t, dtype=float)
    if arr.ndim > 1 or not np.all(np.isfinite(arr)):
        raise ValueError(f"t must be a finite scalar or 1-D array, got {t!r}")
    tt = np.atleast_1d(arr)
    lat = params.lateral_mask
    n = np.arange(1, params.n_joints + 1)
    group_index = (n - 1) // 2 + 1                    # n-th joint of its own group, from 1
    prof = params.p_head + (params.p_tail - params.p_head) * (n - 1) / (params.n_joints - 1)
    amp = np.where(lat, params.amplitude_lateral, params.amplitude_dorsal) * prof
    spatial = np.where(lat, params.spatial_lateral, params.spatial_dorsal)
    freq = np.where(lat, params.frequency_lateral, params.frequency_dorsal)
    off = np.where(lat, params.offset_lateral, params.offset_dorsal)
    delta = np.where(lat, 0.0, params.phase_offset)
    phase = spatial[None, :] * group_index[None, :] + freq[None, :] * tt[:, None] + delta[None, :]
    out = off[None, :] + amp[None, :] * np.sin(phase)
    return out[0] if arr.ndim == 0 else out


def gait3d_preset(name: str, n_joints: int = 13, amplitude: float | None = None,
                  frequency: float = 0.75 * math.pi, waves: float = 1.0) -> Gait3DParams:
    """Standard parameter sets: ``"slithering"``, ``"rolling"`` or ``"sidewinding"``.

    Args:
        name: the gait.
        n_joints: total joints.
        amplitude: lateral amplitude, rad (dorsal as the gait needs). Default 30°, except
            rolling: 10°. With alternating joints the rolling arc spans about
            (N/2)·amplitude, so 30° on 13 joints bends the body into a ~195° C whose parts
            would have to roll in opposite directions; at 10° (~65° of arc) it rolls like a log.
        frequency: temporal frequency ω, rad/s, in [0, 4π] (slithering: [0, 2π], its dorsal
            wave runs at 2ω).
        waves: number of waves along the body for the travelling gaits, at most one per joint
            of a group (⌊N/2⌋; slithering: half that, its dorsal wave has twice as many).
    """
    n = check.integer("n_joints", n_joints, lo=2)
    if name not in ("slithering", "rolling", "sidewinding"):
        raise ValueError(f"name must be one of 'slithering', 'rolling', 'sidewinding', got "
                         f"{name!r}")
    # checked here so that the message names these arguments, not the fields they fill: the
    # ranges Gait3DParams enforces on the fields, through the factors each gait puts on them
    # (slithering's dorsal wave runs at twice the frequency and twice the spatial frequency)
    k = 2 if name == "slithering" else 1
    check.real("frequency", frequency, 0.0, 4 * math.pi / k, unit="rad/s")
    per = max(1, n // 2)
    w_max = per / k if name != "rolling" else math.inf
    check.real("waves", waves, -w_max, w_max)
    if amplitude is None:
        amplitude = math.radians(10.0 if name == "rolling" else 30.0)
    check.real("amplitude", amplitude, 0.0, JOINT_LIMIT_3D, unit="rad")
    per_group = max(1, n // 2)
    omega_s = -2.0 * math.pi * waves / per_group      # minus: the wave travels head → tail
    if name == "slithering":
        return Gait3DParams(n_joints=n, amplitude_lateral=amplitude, amplitude_dorsal=amplitude / 4,
                            frequency_lateral=frequency, frequency_dorsal=2 * frequency,
                            spatial_lateral=omega_s, spatial_dorsal=2 * omega_s, phase_offset=0.0)
    if name == "rolling":
        return Gait3DParams(n_joints=n, amplitude_lateral=amplitude, amplitude_dorsal=amplitude,
                            frequency_lateral=frequency, frequency_dorsal=frequency,
                            spatial_lateral=0.0, spatial_dorsal=0.0, phase_offset=math.pi / 2)
    if name == "sidewinding":
        return Gait3DParams(n_joints=n, amplitude_lateral=amplitude, amplitude_dorsal=amplitude / 2,
                            frequency_lateral=frequency, frequency_dorsal=frequency,
                            spatial_lateral=omega_s, spatial_dorsal=omega_s, phase_offset=math.pi / 2)
    raise ValueError(f"name must be one of 'slithering', 'rolling', 'sidewinding', got {name!r}")
