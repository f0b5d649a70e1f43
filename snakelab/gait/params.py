"""Parameters of the planar slithering gait (thesis ch. 3, Table A.1).

One frozen dataclass holds every number of equations (3.6)–(3.18); it validates itself on
construction, so a gait that a servo could not follow never reaches the simulator.

Defaults: amplitude 40° (Table A.1), phase lag β = 2π/9 and temporal frequency ω = 1.5π rad/s
(the values of the thesis's experiments in ch. 3; Table A.1 prints ω = 0.5 and β = 0 without
units, which describe no travelling wave), bias 0, no start-up damping (λ = 0), no body
regulation (p_head = p_tail = 1) and 8 joints (the thesis's 9-module robot).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from snakelab import _validate as check
from snakelab.gait.head import _head_joint_gains

#: Mechanical range of every yaw joint of the planar snake, rad.
JOINT_LIMIT = math.pi / 2


@dataclass(frozen=True)
class SlitheringParams:
    """Slithering gait φ_i(t) = P_i·A·(1 − e^{−λt})·sin(ωt − (i−1)β) + C.

    Attributes:
        amplitude: A, rad, in [0, joint_limit].
        temporal_frequency: ω, rad/s, in [0, 4π] (up to 2 Hz).
        phase_lag: β, phase difference between neighbouring joints, rad, in [0, 2π].
        bias: C, added to every joint, rad; |C| + A·max(P) must stay within joint_limit.
        startup_rate: λ of the start-up damping 1 − e^{−λt}, 1/s; 0 switches damping off.
        p_head: body-regulation factor at the first joint (docs/conventions.md#body-profile), in [0, 1].
        p_tail: body-regulation factor at the last joint, in [0, 1].
        n_joints: N, number of yaw joints (modules = N + 1), ≥ 2.
        head_compensation: drive joint 1 so that the head looks along the body's mean heading
            (:func:`snakelab.gait.head_compensation_angle`) instead of following the wave.
        joint_limit: mechanical joint range, rad, in (0, π/2].
    """

    amplitude: float = math.radians(40.0)
    temporal_frequency: float = 1.5 * math.pi
    phase_lag: float = 2.0 * math.pi / 9.0
    bias: float = 0.0
    startup_rate: float = 0.0
    p_head: float = 1.0
    p_tail: float = 1.0
    n_joints: int = 8
    head_compensation: bool = False
    joint_limit: float = JOINT_LIMIT

    def __post_init__(self) -> None:
        lim = check.real("joint_limit", self.joint_limit, 0.0, JOINT_LIMIT, lo_open=True, unit="rad")
        check.integer("n_joints", self.n_joints, lo=2)
        a = check.real("amplitude", self.amplitude, 0.0, lim, unit="rad")
        check.real("temporal_frequency", self.temporal_frequency, 0.0, 4.0 * math.pi, unit="rad/s")
        check.real("phase_lag", self.phase_lag, 0.0, 2.0 * math.pi, unit="rad")
        c = check.real("bias", self.bias, -lim, lim, unit="rad")
        check.real("startup_rate", self.startup_rate, 0.0, unit="1/s")
        ph = check.real("p_head", self.p_head, 0.0, 1.0)
        pt = check.real("p_tail", self.p_tail, 0.0, 1.0)
        if not isinstance(self.head_compensation, (bool, np.bool_)):
            raise TypeError(f"head_compensation must be a bool, got {self.head_compensation!r}")
        object.__setattr__(self, "head_compensation", bool(self.head_compensation))
        peak = a * max(ph, pt) + abs(c)
        if peak > lim + 1e-12:
            raise ValueError(
                f"amplitude·max(p_head, p_tail) + |bias| must be within the joint limit "
                f"[0, {lim:.4g}] rad, got {peak:.4g} rad (amplitude={a!r}, bias={c!r})")
        if self.head_compensation:
            # joint 1 then carries g·(φ_2 … φ_N): a sine of amplitude a·|Σ g_i p_i e^(−i·iβ)|
            # and the bias times Σ g_i, which must stay within the limit too
            wave, gsum = _head_joint_gains(self.n_joints, float(self.phase_lag), ph, pt)
            head = a * wave + abs(c * gsum)
            if head > lim + 1e-9:
                raise ValueError(
                    f"with head compensation, joint 1's angle reaches {head:.4g} rad, beyond "
                    f"the joint limit {lim:.4g} rad (amplitude={a!r}, phase_lag="
                    f"{self.phase_lag!r}, bias={c!r}; a small phase lag needs large weights): "
                    f"lower the amplitude or raise the phase lag")

    @property
    def bias_room(self) -> float:
        """rad, the largest |bias| the joint limit leaves beside the wave's amplitude (the
        check above: amplitude·max(p_head, p_tail) + |bias| ≤ joint_limit)."""
        return self.joint_limit - self.amplitude * max(self.p_head, self.p_tail)

    @property
    def period(self) -> float:
        """Temporal period 2π/ω of the wave, s (inf for ω = 0)."""
        return math.inf if self.temporal_frequency == 0 else 2.0 * math.pi / self.temporal_frequency

    def with_(self, **changes) -> "SlitheringParams":
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    @classmethod
    def from_degrees(cls, amplitude_deg: float = 40.0, bias_deg: float = 0.0,
                     phase_lag_deg: float = 40.0, **kwargs) -> "SlitheringParams":
        """Build from angles in degrees (convenient for sliders)."""
        amplitude_deg = check.real("amplitude_deg", amplitude_deg, 0.0, 90.0, unit="deg")
        bias_deg = check.real("bias_deg", bias_deg, -90.0, 90.0, unit="deg")
        phase_lag_deg = check.real("phase_lag_deg", phase_lag_deg, 0.0, 360.0, unit="deg")
        return cls(amplitude=math.radians(amplitude_deg), bias=math.radians(bias_deg),
                   phase_lag=math.radians(phase_lag_deg), **kwargs)
