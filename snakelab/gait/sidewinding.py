"""The steerable sidewinding gait of the 3-D modular snake (beyond the thesis; §7.2, eq. 7.1).

Issue 24 asks for a 3-D gait that goes along a commanded heading at ≥ 7 cm/s, with a turning
command that sets its radius the way the planar bias does (thesis (3.15); R1). The choice,
measured in docs/conventions.md#steered-sidewinding: sidewinding, the extended gait equation
(7.1) with both waves travelling (A_odd = 30°, A_even = 15°, one wave per group of joints), at
twice the preset's temporal frequency (ω = 1.5π rad/s, a peak joint speed A·ω = 2.5 rad/s of
the servo's 4.03 rad/s), the dorsal wave ahead of the lateral one by δ = π/2 + 0.25, and
steered by the lateral offset C_odd, the 3-D counterpart of the planar bias.

The turning command is the **curvature** κ = 1/r of the path (1/m, positive: a left turn,
0: straight), as the planar bias sets 1/r = N·C/l_e. The modular snake on isotropic friction
has no closed form for it (no wheels to turn about), so the map κ → C_odd is a **measured
table**: :data:`STEERING_TABLE` (curvature and speed of the gait-averaged path at 17 offsets
from −10° to +10°, from rest, 60 s each, the first period dropped; measured with
:func:`snakelab.tasks.steering_table_3d`, which recomputes it for any other setting), made
strictly increasing by :func:`monotone_table` and read by linear interpolation. The command
range is the largest symmetric one the table covers
(:attr:`SidewindingSteering.max_curvature`).

The gait travels across its body axis, to the body's left: the **travel heading** is the
world-frame direction of the gait-averaged motion of the centre of mass (its displacement over
one gait period), about the body axis + 90°. :func:`wrap_angle` and the heading checks are
here; the heading loop is :class:`snakelab.control.SteeredSidewindingController`.

Units: rad, s, m; curvature 1/m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from numbers import Real

import numpy as np

from snakelab import _validate as check
from snakelab.gait.gait3d import JOINT_LIMIT_3D, Gait3DParams, gait3d_joint_angles, gait3d_preset
from snakelab.gait.head3d import head_compensation_3d

#: The measured steering tables of the default robot and gait (13 joints, A = 30°,
#: ω = 1.5π rad/s, δ = π/2 + 0.25), without and with head compensation (its default
#: "measured" source): C_odd (deg) → curvature of the gait-averaged path (1/m, + left) and its
#: speed (m/s), as measured by :func:`snakelab.tasks.steering_table_3d` (60 s from rest, the
#: first period dropped; printed in docs/conventions.md#steered-sidewinding). The steering
#: reads them through :func:`monotone_table`.
STEERING_TABLE: dict[bool, dict[str, tuple[float, ...]]] = {
    False: {
        "offset_deg": (-10, -8.75, -7.5, -6.25, -5, -3.75, -2.5, -1.25, 0, 1.25, 2.5, 3.75, 5,
                       6.25, 7.5, 8.75, 10),
        "curvature": (-1.5507, -1.3581, -1.0911, -0.9393, -0.3268, 0.1082, 0.6355, 0.7440,
                      0.9500, 1.0794, 1.4209, 1.5505, 1.8068, 2.0549, 2.1418, 2.3749, 2.8255),
        "speed": (0.1039, 0.1085, 0.1151, 0.1363, 0.1618, 0.1716, 0.1722, 0.1740, 0.1717,
                  0.1675, 0.1687, 0.1686, 0.1671, 0.1624, 0.1567, 0.1588, 0.1563),
    },
    True: {
        "offset_deg": (-10, -8.75, -7.5, -6.25, -5, -3.75, -2.5, -1.25, 0, 1.25, 2.5, 3.75, 5,
                       6.25, 7.5, 8.75, 10),
        "curvature": (-1.7627, -1.3723, -1.5884, -0.9679, -0.3350, -0.00002, 0.1965, 0.5884,
                      0.7274, 0.7487, 0.8907, 0.9296, 1.2536, 1.6547, 1.6341, 1.7108, 2.2841),
        "speed": (0.1027, 0.1140, 0.1356, 0.1437, 0.1536, 0.1606, 0.1643, 0.1637, 0.1616,
                  0.1612, 0.1595, 0.1551, 0.1492, 0.1438, 0.1397, 0.1408, 0.1568),
    },
}


def wrap_angle(angle):
    """Angle(s) wrapped to (−π, π], rad (finite scalars or arrays)."""
    a = np.asarray(angle, dtype=float)
    if not np.all(np.isfinite(a)):
        raise ValueError(f"angle must be finite, got {angle!r}")
    out = np.pi - np.mod(np.pi - a, 2.0 * np.pi)
    return float(out) if out.ndim == 0 else out


def monotone_table(offsets, curvatures) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """A strictly increasing steering table from measured rows (isotonic regression).

    The measured curvature need not grow strictly with the offset (a wiggle of a few tenths
    per metre between neighbouring offsets). Pool-adjacent-violators gives the closest
    non-decreasing curve in the least-squares sense; each pooled block becomes one row (its
    mean offset, its mean curvature), so that the map curvature → offset is single-valued.

    Args:
        offsets: C_odd, strictly increasing, (K,).
        curvatures: measured curvature at each, (K,).

    Returns:
        (offsets, curvatures) of the monotone table.
    """
    o = check.array("offsets", offsets, shape=(None,))
    k = check.array("curvatures", curvatures, shape=(o.size,))
    if o.size < 1 or np.any(np.diff(o) <= 0):
        raise ValueError(f"offsets must be strictly increasing, got {offsets!r}")
    blocks: list[list[float]] = []                 # [sum of curvatures, sum of offsets, count]
    for oi, ki in zip(o, k):
        blocks.append([ki, oi, 1.0])
        while len(blocks) > 1 and blocks[-2][0] / blocks[-2][2] >= blocks[-1][0] / blocks[-1][2]:
            kk, oo, nn = blocks.pop()
            blocks[-1][0] += kk
            blocks[-1][1] += oo
            blocks[-1][2] += nn
    return (tuple(float(b[1] / b[2]) for b in blocks), tuple(float(b[0] / b[2]) for b in blocks))


#: (n_joints, amplitude, frequency, phase_offset) of :data:`STEERING_TABLE`.
_SHIPPED_SETTING = (13, math.radians(30.0), 1.5 * math.pi, math.pi / 2 + 0.25)


def _shipped(head_compensation: bool) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The shipped table of that setting, monotone, offsets in rad."""
    tab = STEERING_TABLE[bool(head_compensation)]
    offs, curv = monotone_table(tab["offset_deg"], tab["curvature"])
    return tuple(math.radians(c) for c in offs), curv


@dataclass(frozen=True)
class SidewindingSteering:
    """The steerable sidewinding gait: (7.1) with C_odd set from a curvature command.

    Attributes:
        n_joints: joints of the robot.
        amplitude: A_odd, rad (A_even = A_odd/2), in (0, π/2).
        frequency: ω of both waves, rad/s, in (0, 4π].
        phase_offset: δ, the dorsal wave ahead of the lateral one, rad.
        head_compensation: the head's two joints hold the head along the body axis
            (:func:`snakelab.gait.head3d.head_compensation_3d`) instead of carrying the wave.
        offsets: C_odd of the calibration, rad, strictly increasing. Default: the shipped table
            of this ``head_compensation`` setting, which holds only for the default n_joints,
            amplitude, frequency and phase_offset; any other setting needs its own table
            (:func:`snakelab.tasks.steering_table_3d` measures it, run with a placeholder
            table such as ``offsets=(-0.1, 0.1), curvatures=(-1.0, 1.0)``).
        curvatures: measured curvature at each offset, 1/m, strictly increasing, both signs.

    Raises:
        ValueError: out-of-range fields, a table that is not strictly increasing in both
            columns, an offset that would push a joint beyond its limit, or no table for a
            setting other than the shipped one.
    """

    n_joints: int = 13
    amplitude: float = math.radians(30.0)
    frequency: float = 1.5 * math.pi
    phase_offset: float = math.pi / 2 + 0.25
    head_compensation: bool = False
    offsets: tuple[float, ...] | None = None
    curvatures: tuple[float, ...] | None = None
    _gait: Gait3DParams = field(init=False, repr=False, compare=False)
    _lateral: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        check.integer("n_joints", self.n_joints, lo=3)
        check.real("amplitude", self.amplitude, 0.0, JOINT_LIMIT_3D, lo_open=True, hi_open=True,
                   unit="rad")
        check.real("frequency", self.frequency, 0.0, 4 * math.pi, lo_open=True, unit="rad/s")
        check.real("phase_offset", self.phase_offset, unit="rad")
        if not isinstance(self.head_compensation, bool):
            raise TypeError(f"head_compensation must be a bool, got {self.head_compensation!r}")
        if (self.offsets is None) != (self.curvatures is None):
            raise ValueError("offsets and curvatures must be given together (or neither)")
        if self.offsets is None:
            setting = (self.n_joints, self.amplitude, self.frequency, self.phase_offset)
            if setting != _SHIPPED_SETTING:
                raise ValueError(
                    f"offsets and curvatures must be given for a setting other than the shipped "
                    f"table's (n_joints, amplitude, frequency, phase_offset) = "
                    f"{_SHIPPED_SETTING!r}, got {setting!r}: measure them with "
                    f"snakelab.tasks.steering_table_3d")
            offs, curv = _shipped(self.head_compensation)
        else:
            offs = tuple(float(x) for x in self.offsets)
            curv = tuple(float(x) for x in self.curvatures)
        o = check.array("offsets", offs, shape=(None,))
        k = check.array("curvatures", curv, shape=(o.size,))
        if o.size < 2 or np.any(np.diff(o) <= 0):
            raise ValueError(f"offsets must hold ≥ 2 strictly increasing values, got {offs!r}")
        if np.any(np.diff(k) <= 0) or not (k[0] < 0.0 < k[-1]):
            raise ValueError(f"curvatures must be strictly increasing in the offset and span both "
                             f"signs (a table for turns both ways), got {curv!r}")
        lim = JOINT_LIMIT_3D - self.amplitude
        if np.abs(o).max() > lim + 1e-12:
            raise ValueError(f"offsets must lie within ±(π/2 − amplitude) = ±{lim:.4g} rad, got "
                             f"{offs!r}")
        object.__setattr__(self, "offsets", offs)
        object.__setattr__(self, "curvatures", curv)
        base = gait3d_preset("sidewinding", n_joints=self.n_joints, amplitude=self.amplitude,
                             frequency=self.frequency)
        object.__setattr__(self, "_gait", base.with_(phase_offset=self.phase_offset))
        object.__setattr__(self, "_lateral", base.lateral_mask)

    def with_(self, **changes) -> "SidewindingSteering":
        """A copy with the named fields changed (validated again). A copy on the shipped table
        whose setting changes (``head_compensation``, ``n_joints``, ``amplitude``,
        ``frequency``, ``phase_offset``) takes that setting's shipped table, or, for a setting
        without one, needs ``offsets`` and ``curvatures`` given."""
        setting = ("head_compensation", "n_joints", "amplitude", "frequency", "phase_offset")
        if any(k in changes for k in setting) and "offsets" not in changes \
                and "curvatures" not in changes \
                and (self.offsets, self.curvatures) == _shipped(self.head_compensation):
            changes.update(offsets=None, curvatures=None)
        return replace(self, **changes)

    # -- the command ----------------------------------------------------------------------
    @property
    def period(self) -> float:
        """s, one gait period 2π/ω."""
        return 2.0 * math.pi / self.frequency

    @property
    def max_curvature(self) -> float:
        """1/m, the largest curvature the table covers both ways (left and right)."""
        return float(min(-self.curvatures[0], self.curvatures[-1]))

    @property
    def min_radius(self) -> float:
        """m, the tightest radius that can be commanded both ways, 1/:attr:`max_curvature`."""
        return 1.0 / self.max_curvature

    def check_curvature(self, curvature: float) -> float:
        """``curvature`` as a float if it is finite and within ±:attr:`max_curvature`."""
        k = self.max_curvature
        return check.real("curvature", curvature, -k, k, unit="1/m")

    def curvature_for_radius(self, radius: float) -> float:
        """Curvature 1/r of a signed radius r (m, + left, ±inf straight), abs(r) ≥
        :attr:`min_radius`."""
        if isinstance(radius, bool) or not isinstance(radius, Real | np.floating | np.integer):
            raise TypeError(f"radius must be a real number, got {radius!r} "
                            f"({type(radius).__name__})")
        r = float(radius)
        if math.isinf(r):
            return 0.0
        rmin = self.min_radius
        if not abs(r) >= rmin:                   # also refuses NaN
            raise ValueError(f"radius must be ±inf or |radius| ≥ min_radius = {rmin:.4g} m "
                             f"(+ left, − right), got {radius!r}")
        return 1.0 / r

    def offset_for_curvature(self, curvature: float) -> float:
        """C_odd (rad) that the table gives for the curvature κ (1/m, + left)."""
        return float(np.interp(self.check_curvature(curvature), self.curvatures, self.offsets))

    def gait(self, curvature: float = 0.0) -> Gait3DParams:
        """The gait (7.1) that turns with curvature κ (1/m)."""
        return self._gait.with_(offset_lateral=self.offset_for_curvature(curvature))

    def targets(self, t: float, offset: float, shape=None) -> np.ndarray:
        """Joint targets at time t (s) for C_odd = ``offset`` (rad), (N,).

        With :attr:`head_compensation` joints 1 and 2 hold the head along the body axis of
        ``shape`` (joint angles (N,), e.g. the measured ones), or of the commanded shape when
        ``shape`` is None.
        """
        phi = self.shape(t, offset)
        if self.head_compensation:
            phi[:2] = head_compensation_3d(phi if shape is None else shape, self._lateral)
        return phi

    def shape(self, t: float, offset: float) -> np.ndarray:
        """The gait's own joint angles (7.1) at time t for C_odd = ``offset`` (rad), without
        compensation, (N,). (C_odd only adds to the lateral joints, so the wave is evaluated
        once with C_odd = 0 and the offset added: the same numbers as
        ``gait3d_joint_angles(self.gait(κ), t)``.)"""
        return gait3d_joint_angles(self._gait, t) + self._lateral * float(offset)


def check_heading(heading: float) -> float:
    """A travel heading (rad, world frame) if finite and within [−π, π]."""
    return check.real("heading", heading, -math.pi, math.pi, unit="rad")
