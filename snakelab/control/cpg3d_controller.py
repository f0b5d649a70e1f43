"""CPG-driven controller for the 3-D modular snake (thesis §4.3, §7.2–7.3, eq. 7.1).

:class:`CPG3DController` takes the commands of :class:`snakelab.control.Gait3DController` (a
:class:`snakelab.gait.Gait3DParams`) and has the same call, ``controller(t, sim) -> joint
targets`` (rad, (N,)), so that swapping the closed form for the CPG is one line::

    controller = Gait3DController(params)   # closed form: jumps when params change
    controller = CPG3DController(params)    # two gradient CPG chains: glide

Inside there is one oscillator per joint, in two chains of :class:`snakelab.cpg.GradientCPG`:
a *lateral* chain for the yaw joints and a *dorsal* chain for the pitch joints (oscillator g of
a chain drives the g-th joint of that group, from the head). The extended gait equation (7.1)
gives the g-th joint of a group the phase Ω·g + ω·t + δ, so each chain is commanded

- frequency ω of its group;
- phase lag β = −Ω on every edge (the chain's convention φ_g − φ_{g+1} = β);
- amplitude A with the body-regulation factors P_n of the group's joints as profile;
- bias C of the group,

and the output of oscillator g is x_g = c_g + r_g·sin(φ_g + ψ) with ψ = Ω·ḡ + δ (δ = 0 for the
lateral group, ḡ = (G + 1)/2 the mean index of the group's G joints). The chain's phases start
at φ_g = ω·t0 + (g − ḡ)·Ω, i.e. with mean ω·t0. The gradient coupling never changes the mean
phase of a chain (every row of T sums to zero, so 1ᵀTᵀ = 0), so the mean keeps turning at ω
while the phase differences settle, and φ_g + ψ = Ω·g + ω·t + δ holds again exactly once a new
Ω has settled: the chains' phase relation δ survives any change of Ω. ψ follows the same
critically damped second-order filter as amplitude and bias (4.14)–(4.15), so that a change of
Ω or of the phase offset δ between the chains glides as well; it is integrated exactly
(closed-form solution of the filter), between the same call times as the chains.

While both chains run at the same frequency (rolling, sidewinding) they turn by the same
amount in every integration step, so their phase relation δ is kept exactly; in slithering the
dorsal chain runs at 2ω and keeps its relation to the lateral chain in the same way. No
coupling edge between the two chains is needed (and a gradient edge could not hold a relation
between oscillators of different frequencies).

Choices written down here:

- ``start="rest"`` (default) starts with zero amplitude and bias on the commanded phases, so
  the gait starts up smoothly; ``start="steady"`` starts on the commanded wave at ``t0`` and
  then reproduces :class:`snakelab.control.Gait3DController` to rounding error;
- the CPG is integrated by RK4 in steps of at most ``max_step`` (5 ms) up to each call's time;
- μ and a must be single numbers (the two chains have different lengths);
- targets are clipped to ±joint limit of the robot (the filters do not overshoot, but the
  sum of a gliding amplitude and a gliding bias may touch the limit in a transition).

Units: rad, rad/s, s.
"""

from __future__ import annotations

import math

import numpy as np

from snakelab import _validate as check
from snakelab.cpg import CPGCommand, GradientCPG, GradientCPGParams
from snakelab.gait.gait3d import JOINT_LIMIT_3D, Gait3DParams

SIDES: tuple[str, str] = ("lateral", "dorsal")


def _check_gait(params: Gait3DParams) -> None:
    if not isinstance(params, Gait3DParams):
        raise TypeError(f"params must be a Gait3DParams, got {type(params).__name__}")
    if params.n_joints < 4:
        raise ValueError(f"params.n_joints must be ≥ 4 for two CPG chains of ≥ 2 oscillators, "
                         f"got {params.n_joints}")


def joint_profile(params: Gait3DParams) -> np.ndarray:
    """Body-regulation factors P_n of (7.1), linear from head to tail over all joints, (N,)."""
    n = params.n_joints
    return params.p_head + (params.p_tail - params.p_head) * np.arange(n) / (n - 1)


def commands_from_gait3d(params: Gait3DParams) -> dict[str, tuple[CPGCommand, float]]:
    """The chain commands and phase shifts ψ that produce (7.1).

    Returns:
        ``{"lateral": (command, ψ), "dorsal": (command, ψ)}``: each chain's
        :class:`snakelab.cpg.CPGCommand` and the output phase shift ψ = Ω·ḡ + δ (rad),
        ḡ = (G + 1)/2 the mean group index of the chain's G joints.
    """
    _check_gait(params)
    prof = joint_profile(params)
    lat = params.lateral_mask
    out = {}
    for side, mask in (("lateral", lat), ("dorsal", ~lat)):
        spatial = getattr(params, f"spatial_{side}")
        delta = 0.0 if side == "lateral" else params.phase_offset
        cmd = CPGCommand(frequency=getattr(params, f"frequency_{side}"), phase_lag=-spatial,
                         amplitude=getattr(params, f"amplitude_{side}"),
                         bias=getattr(params, f"offset_{side}"), profile=tuple(prof[mask]))
        gbar = 0.5 * (int(mask.sum()) + 1)
        out[side] = (cmd, spatial * gbar + delta)
    return out


def _critically_damped(x: np.ndarray, v: np.ndarray, target: np.ndarray, a: float,
                       dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact step of ẍ = a(a/4·(target − x) − ẋ) over ``dt`` (double pole at −a/2)."""
    lam = 0.5 * a
    e0 = x - target
    k = v + lam * e0
    decay = math.exp(-lam * dt)
    return target + (e0 + k * dt) * decay, (v - lam * k * dt) * decay


class CPG3DController:
    """Joint targets of the 3-D snake from a lateral and a dorsal gradient-CPG chain.

    Args:
        params: the gait commands (see :func:`snakelab.gait.gait3d_preset`); assign
            ``.params`` later to switch, the outputs then glide to the new gait.
        cpg_params: μ and a (single numbers) of both chains (default
            :class:`snakelab.cpg.GradientCPGParams`: μ = 5 /s, a = 10 /s).
        start: ``"rest"`` (default, smooth start-up) or ``"steady"`` (on the wave at ``t0``).
        t0: s, time of the first call.
        max_step: s, longest CPG integration step, ≤ 5 ms.
        method: ``"rk4"`` or ``"euler"``.

    Example:
        >>> from snakelab.gait import gait3d_preset
        >>> from snakelab.sim3d import Snake3D
        >>> ctrl = CPG3DController(gait3d_preset("sidewinding"))
        >>> record = Snake3D().run(ctrl, 2.0)
        >>> ctrl.params = gait3d_preset("sidewinding", frequency=1.5 * np.pi)   # glides
    """

    def __init__(self, params: Gait3DParams, cpg_params: GradientCPGParams | None = None,
                 start: str = "rest", t0: float = 0.0, max_step: float = 0.005,
                 method: str = "rk4") -> None:
        _check_gait(params)
        cpg_params = cpg_params if cpg_params is not None else GradientCPGParams()
        if not isinstance(cpg_params, GradientCPGParams):
            raise TypeError(f"cpg_params must be a GradientCPGParams, got "
                            f"{type(cpg_params).__name__}")
        if np.ndim(cpg_params.mu) or np.ndim(cpg_params.a):
            raise ValueError(f"cpg_params.mu and cpg_params.a must be single numbers for the "
                             f"two chains, got mu={cpg_params.mu!r}, a={cpg_params.a!r}")
        if start not in ("rest", "steady"):
            raise ValueError(f"start must be 'rest' or 'steady', got {start!r}")
        self.max_step = check.real("max_step", max_step, 0.0, 0.005, lo_open=True, unit="s")
        t0 = check.real("t0", t0, unit="s")
        self.cpg_params = cpg_params
        self._a = float(cpg_params.a)
        self._n = params.n_joints
        self._first_lateral = params.first_lateral
        self._lat = params.lateral_mask
        cmds = commands_from_gait3d(params)
        self.chains = {}
        for side in SIDES:
            g = np.arange(1, int(np.sum(self._lat if side == "lateral" else ~self._lat)) + 1)
            spatial = getattr(params, f"spatial_{side}")
            omega = getattr(params, f"frequency_{side}")
            phases = omega * t0 + (g - g.mean()) * spatial      # mean ω·t0, lags −Ω
            self.chains[side] = GradientCPG(g.size, cmds[side][0], cpg_params, start=start,
                                            phases=phases, t0=t0, method=method)
        self._psi_target = np.array([cmds[s][1] for s in SIDES])
        self._psi = self._psi_target.copy()
        self._psi_rate = np.zeros(2)
        self._t = t0
        self._params = params

    # -- commands --------------------------------------------------------------------------
    @property
    def params(self) -> Gait3DParams:
        """The gait in force; assigning a new one makes the CPG glide to it."""
        return self._params

    @params.setter
    def params(self, value: Gait3DParams) -> None:
        _check_gait(value)
        if value.n_joints != self._n:
            raise ValueError(f"params.n_joints must stay {self._n} (the CPG's size), "
                             f"got {value.n_joints}")
        if value.first_lateral != self._first_lateral:
            raise ValueError(f"params.first_lateral must stay {self._first_lateral}, "
                             f"got {value.first_lateral}")
        cmds = commands_from_gait3d(value)
        for side in SIDES:
            self.chains[side].command = cmds[side][0]
        self._psi_target = np.array([cmds[s][1] for s in SIDES])
        self._params = value

    @property
    def time(self) -> float:
        """The CPG's clock, s."""
        return self._t

    @property
    def phase_shift(self) -> np.ndarray:
        """Current ψ of the lateral and the dorsal chain, rad, (2,)."""
        return self._psi.copy()

    # -- outputs ---------------------------------------------------------------------------
    def advance(self, t: float) -> None:
        """Integrate both chains and the phase shifts up to time ``t`` (s).

        Raises:
            ValueError: ``t`` before the CPG's current time.
        """
        t = float(t)
        if t < self._t - 1e-12:
            raise ValueError(f"t must not lie before the CPG's time {self._t:.6g} s, got {t!r}")
        for chain in self.chains.values():
            chain.advance(t, self.max_step)
        if t > self._t:
            self._psi, self._psi_rate = _critically_damped(self._psi, self._psi_rate,
                                                           self._psi_target, self._a, t - self._t)
        self._t = max(t, self._t)

    def output(self) -> np.ndarray:
        """Joint targets φ_1 … φ_N at the CPG's current time, rad, (N,) (not clipped)."""
        out = np.empty(self._n)
        for k, side in enumerate(SIDES):
            phi, r, _, c, _ = self.chains[side].y
            mask = self._lat if side == "lateral" else ~self._lat
            out[mask] = c + r * np.sin(phi + self._psi[k])
        return out

    def targets(self, t: float, joint_limit: float = JOINT_LIMIT_3D) -> np.ndarray:
        """Advance to ``t`` (s); the joint targets clipped to ±``joint_limit``, rad, (N,)."""
        self.advance(t)
        return np.clip(self.output(), -joint_limit, joint_limit)

    def __call__(self, t: float, sim) -> np.ndarray:
        if sim.params.n_joints != self._n or sim.params.first_lateral != self._first_lateral:
            raise ValueError(f"the robot must have {self._n} joints with first_lateral="
                             f"{self._first_lateral}, got {sim.params.n_joints} joints, "
                             f"first_lateral={sim.params.first_lateral}")
        return self.targets(t, sim.params.joint_limit)
