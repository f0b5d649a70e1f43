"""Head compensation of the 3-D modular snake from its joint angles (beyond the thesis).

The thesis compensates the planar head (§3.4, (3.19)–(3.24); docs/conventions.md#head-compensation)
and names the waggling head of the modular snake as what makes sensing hard (§8.3.1). This is the
3-D counterpart (docs/conventions.md#head-still-3d): the head's own two joints counter-rotate so
that its camera axis keeps to the body axis, computed from the joint angles alone.

Forward kinematics (:func:`module_frames`). Module 0 is the head, module k sits behind joint k.
With the joint conventions of :mod:`snakelab.sim3d.mjcf` (a joint angle turns the module *in
front* relative to the one behind: lateral joints about the rear module's −z, dorsal joints
about its +y), the rotation from module k − 1 to module k is

    Q_k = R_z(−φ_k)  (lateral joint),     Q_k = R_y(φ_k)  (dorsal joint),

so R_k = Q_1 ⋯ Q_k is module k's orientation in the head frame, and its centre, one pitch ℓ
behind the one in front with the joint half-way, is p_k = p_{k−1} − R_{k−1}·(ℓ/2, 0, 0) −
R_k·(ℓ/2, 0, 0).

The body axis (:func:`body_axis`) is the first principal axis of the module centres 0 … N,
signed tail → head: the line the travelling waves swing about, as
:attr:`snakelab.sim3d.Snake3DRecord.body_axis` measures it on the ground. (Measured on the
robot, it is the steadiest of the frames tried: the chordal mean of the modules' rotations
sways about twice as much in yaw.)

Compensation (:func:`head_compensation_3d`). The head's camera axis (its local +x) should point
along the body axis. Expressed in the frame of module 2 (behind the head's two joints, so fixed
by joints 3 … N) that direction is d; the head's two joints set the head's +x there:

- joint 1 lateral, joint 2 dorsal (the default robot): R_y(−φ_2)·R_z(φ_1)·e_x
  = (cos φ_2 cos φ_1, sin φ_1, sin φ_2 cos φ_1), so φ_1 = asin d_y, φ_2 = atan2(d_z, d_x);
- joint 1 dorsal, joint 2 lateral: R_z(φ_2)·R_y(−φ_1)·e_x
  = (cos φ_2 cos φ_1, sin φ_2 cos φ_1, sin φ_1), so φ_1 = asin d_z, φ_2 = atan2(d_y, d_x).

The head and module 1 are part of the body whose axis they follow, so (φ_1, φ_2) is a fixed
point: starting from 0, each pass re-places modules 0 and 1 and re-fits the axis; four passes
leave under 10⁻³° (the head's share of the body is small). The map depends on φ_3 … φ_N only.
One configuration (a controller's call) runs through a compiled kernel (:mod:`snakelab._jit`,
the axis by power iteration, about 20 µs), many through numpy (``eigh``); they agree to
rounding.

That fixes the camera axis, i.e. the head's yaw and pitch. Its roll about that axis is what the
two joints cannot set: aiming the axis uses both, and a yaw–pitch pair adds a roll of about
φ_1·φ_2 (7.9° at 34° and 14°), so the head rolls with module 2 plus that term.

Units: rad; positions in module pitches unless ``pitch`` is given (m).
"""

from __future__ import annotations

import math

import numpy as np

from snakelab import _validate as check
from snakelab._jit import ENGINE
from snakelab._jit import jit as _jit

#: Fixed-point passes of :func:`head_compensation_3d` (the head's own joints move the body
#: axis a little; each pass cuts the mismatch by about the head's share of the body).
_ITERATIONS = 4


def _joint_rotations(phi: np.ndarray, lateral: np.ndarray) -> np.ndarray:
    """Q_k for every joint, (..., N, 3, 3): R_z(−φ) for lateral, R_y(φ) for dorsal joints."""
    c, s = np.cos(phi), np.sin(phi)
    q = np.zeros((*phi.shape, 3, 3))
    q[..., 0, 0] = c
    q[..., 0, 1] = np.where(lateral, s, 0.0)        # R_z(−φ) = [[c, s, 0], [−s, c, 0], [0, 0, 1]]
    q[..., 1, 0] = np.where(lateral, -s, 0.0)
    q[..., 1, 1] = np.where(lateral, c, 1.0)
    q[..., 0, 2] = np.where(lateral, 0.0, s)        # R_y(φ) = [[c, 0, s], [0, 1, 0], [−s, 0, c]]
    q[..., 2, 0] = np.where(lateral, 0.0, -s)
    q[..., 2, 2] = np.where(lateral, 1.0, c)
    return q


def _angles(name: str, joint_angles, lateral_mask) -> tuple[np.ndarray, np.ndarray]:
    phi = np.asarray(joint_angles, dtype=float)
    lat = np.asarray(lateral_mask)
    if lat.ndim != 1 or lat.dtype != bool or lat.size < 2:
        raise ValueError(f"lateral_mask must be a 1-D boolean array of N ≥ 2 joints, got "
                         f"{lateral_mask!r}")
    if phi.ndim not in (1, 2) or phi.shape[-1] != lat.size:
        raise ValueError(f"{name} must have shape (N,) or (T, N) with N = {lat.size} "
                         f"(the length of lateral_mask), got {phi.shape}")
    if not np.all(np.isfinite(phi)):
        raise ValueError(f"{name} must contain only finite angles, got {joint_angles!r}")
    return phi, lat


def module_frames(joint_angles, lateral_mask, pitch: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Orientations and centres of modules 0 … N in the head's frame.

    Args:
        joint_angles: φ_1 … φ_N, rad, (N,) or (T, N).
        lateral_mask: (N,) bool, True where joint n is lateral (yaw).
        pitch: distance between neighbouring module centres (m, or 1 for pitches).

    Returns:
        (R, p): rotations (…, N + 1, 3, 3) (R[..., 0] is the identity) and centres
        (…, N + 1, 3) (p[..., 0] = 0).

    Raises:
        ValueError: shapes that do not match, non-finite angles, a non-positive pitch.
    """
    phi, lat = _angles("joint_angles", joint_angles, lateral_mask)
    ell = check.real("pitch", pitch, 0.0, lo_open=True, unit="m")
    return _chain(phi, lat, ell)


def _chain(phi: np.ndarray, lat: np.ndarray, ell: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """:func:`module_frames` without the checks."""
    q = _joint_rotations(phi, lat)
    lead = phi.shape[:-1]
    n = lat.size
    rot = np.empty((*lead, n + 1, 3, 3))
    pos = np.empty((*lead, n + 1, 3))
    rot[..., 0, :, :] = np.eye(3)
    pos[..., 0, :] = 0.0
    half = np.array([0.5 * ell, 0.0, 0.0])
    for k in range(1, n + 1):           # a chain: each frame needs the one in front of it
        rot[..., k, :, :] = rot[..., k - 1, :, :] @ q[..., k - 1, :, :]
        pos[..., k, :] = (pos[..., k - 1, :] - rot[..., k - 1, :, :] @ half
                          - rot[..., k, :, :] @ half)
    return rot, pos


def body_axis(joint_angles, lateral_mask) -> np.ndarray:
    """The body's principal axis in the head's frame, unit, signed tail → head.

    The direction of largest spread of the module centres 0 … N (the first principal axis of
    their covariance), as :attr:`snakelab.sim3d.Snake3DRecord.body_axis` measures it on the
    ground, but in 3-D and from the joint angles alone.

    Args:
        joint_angles: φ_1 … φ_N, rad, (N,) or (T, N).
        lateral_mask: (N,) bool.

    Returns:
        (3,) or (T, 3).
    """
    phi, lat = _angles("joint_angles", joint_angles, lateral_mask)
    return _axis(_chain(phi, lat)[1])


def _axis(pos: np.ndarray) -> np.ndarray:
    x = pos - pos.mean(axis=-2, keepdims=True)
    _, vec = np.linalg.eigh(np.einsum("...mi,...mj->...ij", x, x))
    ax = vec[..., :, -1]
    sign = np.sign(np.einsum("...i,...i->...", ax, pos[..., 0, :] - pos[..., -1, :]))
    return ax * np.where(sign == 0, 1.0, sign)[..., None]


def head_compensation_3d(joint_angles, lateral_mask) -> np.ndarray:
    """Angles of the head's two joints that point the head along the body axis.

    Args:
        joint_angles: φ_1 … φ_N, rad, (N,) or (T, N): the shape whose body axis the head
            should follow (φ_1 and φ_2 are not used: they are what is computed).
        lateral_mask: (N,) bool, N ≥ 3; joints 1 and 2 must be one lateral and one dorsal.

    Returns:
        (φ_1, φ_2), rad: shape (2,) for one configuration, (T, 2) for many. They are the
        geometric solution, in [−π, π], not limited to a robot's joint range: a strongly
        curled body whose axis points far off the head's module asks for more than ±π/2 (on
        random shapes with every joint in ±π/2, the second head joint in 27 % of them, up to
        3.14 rad; with ±0.5 rad joints, at most 1.44 rad). :meth:`snakelab.sim3d.Snake3D.step`
        refuses targets beyond its ``joint_limit``: clip or check them where such shapes can
        occur.

    Raises:
        ValueError: bad shapes, non-finite angles, fewer than 3 joints, or joints 1 and 2 of
            the same kind.
    """
    phi, lat = _angles("joint_angles", joint_angles, lateral_mask)
    if lat.size < 3:
        raise ValueError(f"lateral_mask must hold N ≥ 3 joints (two for the head, one for "
                         f"the body), got {lat.size}")
    if lat[0] == lat[1]:
        raise ValueError(f"joints 1 and 2 must be one lateral and one dorsal joint, got "
                         f"lateral_mask[:2] = {lat[:2].tolist()}")
    if phi.ndim == 1 and ENGINE == "numba":
        out = np.empty(2)
        _compensate_one(np.ascontiguousarray(phi[2:]), np.ascontiguousarray(lat[2:]),
                        bool(lat[0]), _ITERATIONS, out)
        return out
    return _compensate_numpy(phi, lat)


def _compensate_numpy(phi: np.ndarray, lat: np.ndarray) -> np.ndarray:
    """:func:`head_compensation_3d` for checked input, vectorised over leading axes."""
    # modules 2 … N in module 2's frame depend on joints 3 … N only; the head's two joints
    # move modules 0 and 1, whose centres enter the body axis: a fixed point, a few passes
    _, rest = _chain(phi[..., 2:], lat[2:])              # modules 2 … N, module 2 at 0
    lead = phi.shape[:-1]
    pos = np.empty((*lead, lat.size + 1, 3))
    pos[..., 2:, :] = rest
    half = np.array([0.5, 0.0, 0.0])
    phi1 = np.zeros(lead)
    phi2 = np.zeros(lead)
    for _ in range(_ITERATIONS):
        q = _joint_rotations(np.stack([phi1, phi2], axis=-1), lat[:2])
        r1 = np.swapaxes(q[..., 1, :, :], -1, -2)                       # module 1 in module 2
        r0 = r1 @ np.swapaxes(q[..., 0, :, :], -1, -2)                  # the head in module 2
        pos[..., 1, :] = r1 @ half + half
        pos[..., 0, :] = pos[..., 1, :] + r0 @ half + r1 @ half
        d = _axis(pos)                                                  # in module 2's frame
        if lat[0]:
            phi1 = np.arcsin(np.clip(d[..., 1], -1.0, 1.0))
            phi2 = np.arctan2(d[..., 2], d[..., 0])
        else:
            phi1 = np.arcsin(np.clip(d[..., 2], -1.0, 1.0))
            phi2 = np.arctan2(d[..., 1], d[..., 0])
    return np.stack([phi1, phi2], axis=-1)


@_jit
def _compensate_one(rest, lat_rest, lat0, iterations, out):  # pragma: no cover - compiled
    """:func:`_compensate_numpy` for one configuration, compiled: the same chain and fixed
    point, with the body axis found by power iteration on the 3 × 3 covariance (the numpy
    path uses ``eigh``; they agree to rounding, ``tests/test_steering3d.py``). ``rest``:
    φ_3 … φ_N; ``lat_rest``: their kinds; ``lat0``: joint 1 is lateral; ``out``: (φ_1, φ_2)."""
    m = rest.shape[0] + 1                      # modules 2 … N
    r00, r01, r02 = 1.0, 0.0, 0.0              # R, module k in module 2's frame
    r10, r11, r12 = 0.0, 1.0, 0.0
    r20, r21, r22 = 0.0, 0.0, 1.0
    px, py, pz = 0.0, 0.0, 0.0                 # its centre, in pitches
    s1x, s1y, s1z = 0.0, 0.0, 0.0              # Σ p and Σ p pᵀ over modules 2 … N
    sxx, sxy, sxz, syy, syz, szz = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    for k in range(m):
        if k > 0:
            c = math.cos(rest[k - 1])
            s = math.sin(rest[k - 1])
            # Q: lateral R_z(−φ) = [[c, s, 0], [−s, c, 0], [0, 0, 1]],
            #    dorsal  R_y(φ)  = [[c, 0, s], [0, 1, 0], [−s, 0, c]]
            if lat_rest[k - 1]:
                q00, q01, q02, q10, q11, q12, q20, q21, q22 = c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0
            else:
                q00, q01, q02, q10, q11, q12, q20, q21, q22 = c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c
            a0, a1, a2 = r00, r10, r20         # R·e_x before the joint
            n00 = r00 * q00 + r01 * q10 + r02 * q20
            n01 = r00 * q01 + r01 * q11 + r02 * q21
            n02 = r00 * q02 + r01 * q12 + r02 * q22
            n10 = r10 * q00 + r11 * q10 + r12 * q20
            n11 = r10 * q01 + r11 * q11 + r12 * q21
            n12 = r10 * q02 + r11 * q12 + r12 * q22
            n20 = r20 * q00 + r21 * q10 + r22 * q20
            n21 = r20 * q01 + r21 * q11 + r22 * q21
            n22 = r20 * q02 + r21 * q12 + r22 * q22
            r00, r01, r02 = n00, n01, n02
            r10, r11, r12 = n10, n11, n12
            r20, r21, r22 = n20, n21, n22
            px = px - 0.5 * a0 - 0.5 * r00
            py = py - 0.5 * a1 - 0.5 * r10
            pz = pz - 0.5 * a2 - 0.5 * r20
        s1x += px
        s1y += py
        s1z += pz
        sxx += px * px
        sxy += px * py
        sxz += px * pz
        syy += py * py
        syz += py * pz
        szz += pz * pz
    tx, ty, tz = px, py, pz                    # the tail's centre
    total = m + 2.0
    phi1 = 0.0
    phi2 = 0.0
    for _ in range(iterations):
        c1, s1 = math.cos(phi1), math.sin(phi1)
        c2, s2 = math.cos(phi2), math.sin(phi2)
        # first rows of Q_1 and Q_2 (Qᵀ·e_x), and Q_2ᵀ·(Q_1ᵀ·e_x)
        if lat0:                               # joint 1 lateral, joint 2 dorsal
            e1x, e1y, e1z = c1, s1, 0.0
            e2x, e2y, e2z = c2, 0.0, s2
            # Q_2ᵀ for R_y(φ_2): [[c, 0, −s], [0, 1, 0], [s, 0, c]]
            hx = c2 * e1x - s2 * e1z
            hy = e1y
            hz = s2 * e1x + c2 * e1z
        else:                                  # joint 1 dorsal, joint 2 lateral
            e1x, e1y, e1z = c1, 0.0, s1
            e2x, e2y, e2z = c2, s2, 0.0
            # Q_2ᵀ for R_z(−φ_2): [[c, −s, 0], [s, c, 0], [0, 0, 1]]
            hx = c2 * e1x - s2 * e1y
            hy = s2 * e1x + c2 * e1y
            hz = e1z
        # module 1: p_1 = ½·Q_2ᵀe_x + ½·e_x; the head: p_0 = p_1 + ½·(Q_2ᵀQ_1ᵀ)e_x + ½·Q_2ᵀe_x
        p1x, p1y, p1z = 0.5 * e2x + 0.5, 0.5 * e2y, 0.5 * e2z
        p0x = p1x + 0.5 * hx + 0.5 * e2x
        p0y = p1y + 0.5 * hy + 0.5 * e2y
        p0z = p1z + 0.5 * hz + 0.5 * e2z
        mx = (s1x + p0x + p1x) / total
        my = (s1y + p0y + p1y) / total
        mz = (s1z + p0z + p1z) / total
        cxx = (sxx + p0x * p0x + p1x * p1x) / total - mx * mx
        cxy = (sxy + p0x * p0y + p1x * p1y) / total - mx * my
        cxz = (sxz + p0x * p0z + p1x * p1z) / total - mx * mz
        cyy = (syy + p0y * p0y + p1y * p1y) / total - my * my
        cyz = (syz + p0y * p0z + p1y * p1z) / total - my * mz
        czz = (szz + p0z * p0z + p1z * p1z) / total - mz * mz
        # the principal axis: power iteration from the head-to-tail direction
        vx, vy, vz = p0x - tx, p0y - ty, p0z - tz
        for _ in range(200):
            wx = cxx * vx + cxy * vy + cxz * vz
            wy = cxy * vx + cyy * vy + cyz * vz
            wz = cxz * vx + cyz * vy + czz * vz
            norm = math.sqrt(wx * wx + wy * wy + wz * wz)
            if norm == 0.0:
                break
            wx, wy, wz = wx / norm, wy / norm, wz / norm
            diff = abs(wx - vx) + abs(wy - vy) + abs(wz - vz)
            vx, vy, vz = wx, wy, wz
            if diff < 1e-15:
                break
        norm = math.sqrt(vx * vx + vy * vy + vz * vz)
        vx, vy, vz = vx / norm, vy / norm, vz / norm
        if vx * (p0x - tx) + vy * (p0y - ty) + vz * (p0z - tz) < 0.0:
            vx, vy, vz = -vx, -vy, -vz
        if lat0:
            phi1 = math.asin(min(1.0, max(-1.0, vy)))
            phi2 = math.atan2(vz, vx)
        else:
            phi1 = math.asin(min(1.0, max(-1.0, vz)))
            phi2 = math.atan2(vy, vx)
    out[0] = phi1
    out[1] = phi2


def yaw_pitch_roll(rotations) -> np.ndarray:
    """Z-Y-X (yaw, pitch, roll) angles of rotations (…, 3, 3), rad, (…, 3).

    R = R_z(yaw)·R_y(pitch)·R_x(roll): yaw and pitch are the direction of the local +x axis
    (pitch positive nose-down, the sense of R_y), roll the turn about it.
    """
    r = np.asarray(rotations, dtype=float)
    if r.ndim < 2 or r.shape[-2:] != (3, 3):
        raise ValueError(f"rotations must have shape (..., 3, 3), got {r.shape}")
    yaw = np.arctan2(r[..., 1, 0], r[..., 0, 0])
    pitch = -np.arcsin(np.clip(r[..., 2, 0], -1.0, 1.0))
    roll = np.arctan2(r[..., 2, 1], r[..., 2, 2])
    return np.stack([yaw, pitch, roll], axis=-1)


def head_axis_error(joint_angles, lateral_mask) -> np.ndarray:
    """Yaw and pitch of the head's camera axis (+x) relative to the body axis, rad.

    Zero when joints 1 and 2 hold :func:`head_compensation_3d` of the others.

    Args:
        joint_angles: φ_1 … φ_N, rad, (N,) or (T, N).
        lateral_mask: (N,) bool.

    Returns:
        (yaw, pitch), rad: (2,) or (T, 2), in the sense of :func:`yaw_pitch_roll` (yaw + left,
        pitch + nose down), of the head relative to the body axis.
    """
    phi, lat = _angles("joint_angles", joint_angles, lateral_mask)
    d = _axis(_chain(phi, lat)[1])
    yaw = -np.arctan2(d[..., 1], d[..., 0])
    pitch = np.arcsin(np.clip(d[..., 2], -1.0, 1.0))
    return np.stack([yaw, pitch], axis=-1)
