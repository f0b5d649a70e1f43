"""The kinematic no-slip chain: how an ideal wheeled snake moves under given joint angles.

An independent reference for the dynamics of :mod:`snakelab.sim2d` and for the radius theory of
:mod:`snakelab.gait.steering`. Each module carries an ideal passive wheel axle: it may roll
along its axis but not slide sideways. With the joint angles prescribed, only the head pose
(x_0, y_0, θ_0) is free; N + 1 > 3 no-slip conditions over-determine its velocity, so each
instant takes the head velocity that makes the sum of squared lateral slip velocities smallest
(exact when the body lies on a curve it can follow). There is no mass, no friction and no
servo: the body goes exactly where the wave and the wheels say.

Conventions as in :mod:`snakelab.gait.serpentine`: module k's yaw is θ_k = θ_0 − Σ_{j≤k} φ_j;
module centres are ``module_length`` apart along the chain.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from snakelab import _validate as check


@dataclass(frozen=True)
class ChainTrajectory:
    """Result of :func:`simulate_noslip_chain`.

    Attributes:
        t: times, s, shape (T,).
        positions: module centres, m, shape (T, N + 1, 2), module 0 = head.
        yaw: module yaw angles, rad, shape (T, N + 1).
        slip: RMS lateral slip speed over the modules, m/s, shape (T,).
    """

    t: np.ndarray
    positions: np.ndarray
    yaw: np.ndarray
    slip: np.ndarray


def chain_pose(head_pose, joint_angles, module_length: float) -> tuple[np.ndarray, np.ndarray]:
    """Module centres (N + 1, 2) and yaws (N + 1,) of the chain for a head pose (x, y, θ)."""
    x0, y0, th0 = check.array("head_pose", head_pose, shape=(3,))
    phi = check.array("joint_angles", joint_angles, shape=(None,))
    module_length = check.real("module_length", module_length, 0.0, lo_open=True, unit="m")
    yaw = th0 - np.concatenate(([0.0], np.cumsum(phi)))
    u = np.stack([np.cos(yaw), np.sin(yaw)], axis=1)
    steps = 0.5 * module_length * (u[:-1] + u[1:])
    pos = np.concatenate(([[x0, y0]], np.array([x0, y0]) - np.cumsum(steps, axis=0)))
    return pos, yaw


def noslip_head_velocity(yaw: np.ndarray, joint_rates: np.ndarray, module_length: float):
    """Head velocity (ẋ_0, ẏ_0, θ̇_0) minimising the lateral slip, and the RMS slip left."""
    n_vec = np.stack([-np.sin(yaw), np.cos(yaw)], axis=1)          # lateral unit vectors
    half = 0.5 * module_length
    d = -np.concatenate(([0.0], np.cumsum(joint_rates)))          # θ̇_k − θ̇_0
    # ṗ_k = ṗ_0 − θ̇_0·Q_k − R_k, with Q_k, R_k built from the chain between the head and k.
    seg_q = half * (n_vec[:-1] + n_vec[1:])
    seg_r = half * (d[:-1, None] * n_vec[:-1] + d[1:, None] * n_vec[1:])
    q = np.concatenate(([[0.0, 0.0]], np.cumsum(seg_q, axis=0)))
    r = np.concatenate(([[0.0, 0.0]], np.cumsum(seg_r, axis=0)))
    rows = np.column_stack([n_vec[:, 0], n_vec[:, 1], -(n_vec * q).sum(axis=1)])
    rhs = (n_vec * r).sum(axis=1)
    sol, *_ = np.linalg.lstsq(rows, rhs, rcond=None)
    slip = rows @ sol - rhs
    return sol, float(np.sqrt(np.mean(slip**2)))


def simulate_noslip_chain(joint_angles_fn: Callable[[float], np.ndarray],
                          joint_rates_fn: Callable[[float], np.ndarray],
                          duration: float, dt: float = 0.005, module_length: float = 0.35,
                          head_pose=(0.0, 0.0, 0.0)) -> ChainTrajectory:
    """Integrate the no-slip chain (midpoint rule) under prescribed joint angles.

    Args:
        joint_angles_fn: t ↦ φ(t), shape (N,), rad.
        joint_rates_fn: t ↦ φ̇(t), shape (N,), rad/s.
        duration: s, > 0.
        dt: integration step, s, in (0, 0.1].
        module_length: m, > 0.
        head_pose: initial (x, y, θ) of the head.

    Raises:
        ValueError: a parameter out of range, or functions whose outputs at t = 0 are not
            finite 1-D arrays of the same length.
    """
    duration = check.real("duration", duration, 0.0, lo_open=True, unit="s")
    dt = check.real("dt", dt, 0.0, 0.1, lo_open=True, unit="s")
    l0 = check.real("module_length", module_length, 0.0, lo_open=True, unit="m")
    pose = check.array("head_pose", head_pose, shape=(3,)).copy()
    if not (callable(joint_angles_fn) and callable(joint_rates_fn)):
        raise TypeError(f"joint_angles_fn and joint_rates_fn must be functions of t, got "
                        f"{joint_angles_fn!r} and {joint_rates_fn!r}")
    phi0 = check.array("joint_angles_fn(0)", joint_angles_fn(0.0), shape=(None,))
    check.array("joint_rates_fn(0)", joint_rates_fn(0.0), shape=phi0.shape)   # one per joint
    steps = int(round(duration / dt))
    t = np.arange(steps + 1) * dt
    poses = np.empty((steps + 1, 3))
    slip = np.empty(steps + 1)

    def vel(tk, p):
        phi = np.asarray(joint_angles_fn(tk), dtype=float)
        _, yaw = chain_pose(p, phi, l0)
        return noslip_head_velocity(yaw, np.asarray(joint_rates_fn(tk), dtype=float), l0)

    for k in range(steps + 1):
        poses[k] = pose
        v1, slip[k] = vel(t[k], pose)
        if k == steps:
            break
        v2, _ = vel(t[k] + dt / 2, pose + dt / 2 * v1)
        pose = pose + dt * v2
    chains = [chain_pose(poses[k], joint_angles_fn(t[k]), l0) for k in range(steps + 1)]
    return ChainTrajectory(t=t, positions=np.stack([c[0] for c in chains]),
                           yaw=np.stack([c[1] for c in chains]), slip=slip)
