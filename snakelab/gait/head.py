"""Head orientation compensation from joint angles alone (thesis §3.4; docs/conventions.md#head-compensation).

The idea: the body behind the first joint carries the travelling wave; the head should look
along the body's *mean heading* rather than swing with the wave. Only joint angles are used,
no world sensing.

Derivation used here (the thesis's (3.19)–(3.24) are loose, so this is our own form). With
modules 0 (head) … N and φ_k = θ_{k−1} − θ_k, the yaw of module k relative to module 1 is

    y_k = θ_k − θ_1 = −Σ_{j=2..k} φ_j,      k = 1 … N.

For a travelling wave of phase lag β the cumulative sum of sines is again a sinusoid in k, so

    y_k = c + s·k + (a_0 + a_1·k)·cos(βk) + (b_0 + b_1·k)·sin(βk)

holds exactly (s ≠ 0 when a bias makes the body curve; a_1, b_1 ≠ 0 when body regulation makes
the amplitude grow linearly along the body). Fitting this model by least squares
over the modules behind the head separates the wave (a, b) from the mean heading line
c + s·k; this is the "window of whole waves" done right, for any number of modules and any
fraction of a wave on the body, where a plain average of the y_k would still contain part of
the wave. The head (k = 0) should point along the mean heading line at its own place,
θ_0 = θ_1 + c, hence

    φ_1 = θ_0 − θ_1 = c.

The map from (φ_2 … φ_N) to φ_1 is linear; its coefficients are computed once per (N, β).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from snakelab import _validate as check


@lru_cache(maxsize=64)
def _coefficients(n_rest: int, phase_lag: float) -> np.ndarray:
    n_modules = n_rest + 1                 # modules 1 … N behind the head
    k = np.arange(1, n_modules + 1, dtype=float)
    c, s = np.cos(phase_lag * k), np.sin(phase_lag * k)
    cols = [np.ones_like(k), k, c, s, k * c, k * s]
    design = np.stack(cols[: min(len(cols), n_modules - 1)], axis=1)
    first_row = np.linalg.pinv(design, rcond=1e-10)[0]          # c = first_row · y
    cumsum = np.tril(np.ones((n_modules, n_rest)), k=-1)       # y = −cumsum · (φ_2 … φ_N)
    coeff = -(first_row @ cumsum)                               # φ_1 = c = first_row · y
    coeff.setflags(write=False)
    return coeff


def head_compensation_coefficients(n_joints: int, phase_lag: float) -> np.ndarray:
    """Weights g with φ_1 = g · (φ_2 … φ_N); shape (N − 1,)."""
    n = check.integer("n_joints", n_joints, lo=2)
    beta = check.real("phase_lag", phase_lag, 0.0, 2.0 * np.pi, unit="rad")
    return _coefficients(n - 1, beta)


@lru_cache(maxsize=256)
def _head_joint_gains(n_joints: int, phase_lag: float, p_head: float,
                     p_tail: float) -> tuple[float, float]:
    """(|Σ_i g_i·p_i·e^(−i·i·β)|, Σ_i g_i) over joints 2…N: joint 1's amplitude per unit of
    the gait's amplitude under head compensation (g: :func:`head_compensation_coefficients`,
    p_i the body profile), and its gain on the bias; ``SlitheringParams`` keeps joint 1 within
    the joint limit with them."""
    from snakelab.gait.serpentine import body_profile

    g = head_compensation_coefficients(n_joints, phase_lag)
    prof = body_profile(p_head, p_tail, n_joints)[1:]
    i = np.arange(1, n_joints)
    return float(abs(np.sum(g * prof * np.exp(-1j * i * phase_lag)))), float(np.sum(g))


def head_compensation_angle(rest_joint_angles, phase_lag: float) -> np.ndarray:
    """Angle for joint 1 that points the head along the body's mean heading.

    Args:
        rest_joint_angles: φ_2 … φ_N, rad, shape (N − 1,) or (T, N − 1).
        phase_lag: β of the wave on the body, rad.

    Returns:
        φ_1, rad: a float for one configuration, shape (T,) for many.
    """
    rest = np.asarray(rest_joint_angles, dtype=float)
    if rest.ndim not in (1, 2) or rest.shape[-1] < 1:
        raise ValueError(
            f"rest_joint_angles must have shape (N-1,) or (T, N-1) with N ≥ 2, got {rest.shape}")
    if not np.all(np.isfinite(rest)):
        raise ValueError("rest_joint_angles must contain only finite angles")
    g = head_compensation_coefficients(rest.shape[-1] + 1, phase_lag)
    out = rest @ g
    return float(out) if rest.ndim == 1 else out


def head_relative_heading(joint_angles_all, phase_lag: float) -> np.ndarray:
    """Yaw of the head relative to the body's mean heading, from all N joint angles, rad.

    θ_0 − (θ_1 + c) = φ_1 − c: zero when joint 1 equals :func:`head_compensation_angle` of
    the others.
    """
    phi = np.asarray(joint_angles_all, dtype=float)
    if phi.ndim not in (1, 2) or phi.shape[-1] < 2:
        raise ValueError(f"joint_angles_all must have shape (N,) or (T, N), N ≥ 2, got {phi.shape}")
    if not np.all(np.isfinite(phi)):
        raise ValueError(f"joint_angles_all must contain only finite angles, got {phi!r}")
    return phi[..., 0] - head_compensation_angle(phi[..., 1:], phase_lag)
