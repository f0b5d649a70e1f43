"""The serpentine curve and the travelling-wave slithering gait (thesis §3.1, eqs. 3.1–3.8, 3.17–3.18).

Numbering and signs used throughout snakelab:

- modules are numbered 0 (head) … N (tail); joint i (i = 1 … N) sits between module i−1 and
  module i, and its angle is φ_i = θ_{i−1} − θ_i, the yaw of the front module relative to the
  rear one (positive = the front part bends counter-clockwise, seen from above). With this
  choice a positive bias C turns the snake to the left (counter-clockwise), and a positive
  turning radius means a left turn;
- the travelling wave is φ_i(t) = P_i·A·(1 − e^{−λt})·sin(ωt − (i−1)β) + C. With the minus sign
  joint i repeats what joint i−1 did a time β/ω earlier, so the wave runs from head to tail and
  the wheeled snake moves head first (tested in ``tests/test_sim2d.py``). The thesis prints
  "+", which is the same gait with joints counted from the tail.

Units: rad, s, m.
"""

from __future__ import annotations

import numpy as np

from snakelab import _validate as check
from snakelab.gait.params import SlitheringParams


def serpentine_curvature(s, alpha: float, wavelength: float) -> np.ndarray:
    """Curvature ρ(s) = −α·b·sin(b s), b = 2π/L, of the serpentine curve (3.1), 1/m."""
    wavelength = check.real("wavelength", wavelength, 0.0, lo_open=True, unit="m")
    alpha = check.real("alpha", alpha, unit="rad")
    b = 2.0 * np.pi / wavelength
    return -alpha * b * np.sin(b * check.array("s", s))


def serpentine_angle(s, alpha: float, wavelength: float) -> np.ndarray:
    """Tangent angle θ(s) = α·cos(b s) of the serpentine curve (3.2), rad."""
    wavelength = check.real("wavelength", wavelength, 0.0, lo_open=True, unit="m")
    alpha = check.real("alpha", alpha, unit="rad")
    return alpha * np.cos(2.0 * np.pi / wavelength * check.array("s", s))


def serpentine_joint_angles(alpha: float, wavelength: float, module_length: float,
                            n_joints: int) -> np.ndarray:
    """Joint angles φ_i = −2α·sin(b l)·sin((i−1)β) of a chain laid on the curve (3.3–3.5).

    This is the thesis's form, φ = θ(s + l) − θ(s − l): arc length s grows towards the head.
    Laid with s growing from the head to the tail, as snakelab numbers modules, the same chain
    has φ_i = θ_{i−1} − θ_i = +2α·sin(b l)·sin((i−1)β): the mirror image, the same shape.

    Args:
        alpha: initial bending angle α of the curve, rad.
        wavelength: L, m.
        module_length: 2l, m.
        n_joints: N.

    Returns:
        Array of shape (N,), rad.
    """
    alpha = check.real("alpha", alpha, unit="rad")
    wavelength = check.real("wavelength", wavelength, 0.0, lo_open=True, unit="m")
    module_length = check.real("module_length", module_length, 0.0, lo_open=True, unit="m")
    n = check.integer("n_joints", n_joints, lo=2)
    b = 2.0 * np.pi / wavelength
    half = module_length / 2.0
    beta = 2.0 * b * half
    i = np.arange(1, n + 1)
    return -2.0 * alpha * np.sin(b * half) * np.sin((i - 1) * beta)


def wave_amplitude(alpha: float, wavelength: float, module_length: float) -> float:
    """Joint amplitude |A| = 2α·sin(b l) that reproduces a curve of bending angle α (rad)."""
    wavelength = check.real("wavelength", wavelength, 0.0, lo_open=True, unit="m")
    module_length = check.real("module_length", module_length, 0.0, lo_open=True, unit="m")
    alpha = check.real("alpha", alpha, unit="rad")
    return float(2.0 * alpha * np.sin(np.pi * module_length / wavelength))


def body_profile(p_head: float, p_tail: float, n_joints: int) -> np.ndarray:
    """Body-regulation factors P_i, linear from ``p_head`` at joint 1 to ``p_tail`` at joint N.

    The thesis's (3.17) writes P = (k/N)·y + z with names that swap in (7.1); snakelab uses
    explicit end values. Returns an array of shape (N,).
    """
    p_head = check.real("p_head", p_head, 0.0, 1.0)
    p_tail = check.real("p_tail", p_tail, 0.0, 1.0)
    n = check.integer("n_joints", n_joints, lo=2)
    return p_head + (p_tail - p_head) * np.arange(n) / (n - 1)


def _times(t) -> tuple[np.ndarray, bool]:
    arr = np.asarray(t, dtype=float)
    if arr.ndim > 1:
        raise ValueError(f"t must be a scalar or a 1-D array of times, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"t must contain only finite times, got {t!r}")
    return np.atleast_1d(arr), arr.ndim == 0


def _params(params) -> SlitheringParams:
    return check.instance("params", params, SlitheringParams)


def wave_phase(params: SlitheringParams, t) -> np.ndarray:
    """Phase ωt − (i−1)β of every joint; shape (N,) for scalar t, (T, N) for an array."""
    _params(params)
    tt, scalar = _times(t)
    i = np.arange(params.n_joints)
    ph = params.temporal_frequency * tt[:, None] - i[None, :] * params.phase_lag
    return ph[0] if scalar else ph


def _envelope(params: SlitheringParams, tt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    lam = params.startup_rate
    if lam == 0.0:
        return np.ones_like(tt), np.zeros_like(tt)
    e = np.exp(-lam * np.maximum(tt, 0.0))
    return 1.0 - e, lam * e


def joint_angles(params: SlitheringParams, t) -> np.ndarray:
    """Commanded joint angles of the travelling wave (3.8) with body regulation (3.18).

    Head compensation, when switched on in ``params``, replaces joint 1 by the compensation
    angle computed from joints 2…N (:func:`snakelab.gait.head_compensation_angle`).

    Args:
        params: the gait.
        t: time, s, scalar or 1-D array.

    Returns:
        Angles in rad, shape (N,) for scalar t or (T, N).
    """
    _params(params)
    tt, scalar = _times(t)
    env, _ = _envelope(params, tt)
    amp = params.amplitude * body_profile(params.p_head, params.p_tail, params.n_joints)
    phase = params.temporal_frequency * tt[:, None] - np.arange(params.n_joints) * params.phase_lag
    phi = env[:, None] * amp[None, :] * np.sin(phase) + params.bias
    if params.head_compensation:
        from snakelab.gait.head import head_compensation_angle
        phi[:, 0] = head_compensation_angle(phi[:, 1:], params.phase_lag)
    return phi[0] if scalar else phi


def joint_rates(params: SlitheringParams, t) -> np.ndarray:
    """Time derivative of :func:`joint_angles`, rad/s (used as servo velocity feed-forward)."""
    _params(params)
    tt, scalar = _times(t)
    env, denv = _envelope(params, tt)
    amp = params.amplitude * body_profile(params.p_head, params.p_tail, params.n_joints)
    w = params.temporal_frequency
    phase = w * tt[:, None] - np.arange(params.n_joints) * params.phase_lag
    rate = amp[None, :] * (denv[:, None] * np.sin(phase) + env[:, None] * w * np.cos(phase))
    if params.head_compensation:
        from snakelab.gait.head import head_compensation_angle
        # the compensation angle is linear in joints 2…N, so its rate is the same map of their rates
        rate[:, 0] = head_compensation_angle(rate[:, 1:], params.phase_lag)
    return rate[0] if scalar else rate
