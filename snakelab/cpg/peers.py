"""The comparison CPG models of thesis §4.2: Kuramoto, Hopf and Van der Pol chains (Fig. 4.4).

Each drives the same chain as :class:`~snakelab.cpg.GradientCPG`, takes the same
:class:`~snakelab.cpg.CPGCommand` (ω, Θ̃, A, C, profile) and puts out the same wave
x_i ≈ c_i + R_i·sin(ωt − Σ_{k<i} Θ̃_k) once settled. The bias c_i follows the critically damped
filter (4.15) in all of them (none of the original models has a bias of its own). The
neighbour couplings are chosen so that, linearised about the locked wave, the phase errors of
every model obey the same diffusion Θ̇ ≈ −κ·TTᵀ(Θ − Θ̃) as the gradient model with μ = κ.
Couplings run along the chain's edges, in both directions.

**Kuramoto** (Ijspeert et al. 2007; Ma's snake CPGs), rows φ, r, ṙ, c, ċ::

    φ̇_i = ω_i + Σ_j w·r_j·sin(φ_j − φ_i + θ_ij),   r̈_i = a(a/4 (R_i − r_i) − ṙ_i),
    x_i = c_i + r_i sin φ_i,

with θ_{i,i+1} = Θ̃_i and θ_{i+1,i} = −Θ̃_i (so sin(φ_{i+1} − φ_i + Θ̃_i) is computed once per
edge). Ijspeert's output r(1 + cos φ) is replaced by c + r sin φ to give the same wave.
Locked linearisation: κ = w·R.

**Hopf** (Seo & Slotine 2007), rows u, v, c, ċ, with z_i = (u_i, v_i) = ρ_i(cos φ_i, sin φ_i)::

    ż_i = [γ(R_i² − ρ_i²) −ω_i; ω_i γ(R_i² − ρ_i²)] z_i + k Σ_j (s_ij·Rot(θ_ij) z_j − z_i),
    x_i = c_i + v_i,

Rot(θ) the planar rotation; the amplitude ratio s_ij = R_i/R_j makes the coupling vanish on
the locked wave even when the body-regulation profile gives neighbours different
amplitudes (Seo & Slotine use equal amplitudes, s = 1). κ = k; radial rate 2γR².

**Van der Pol** (Yu et al.'s robotic-fish CPG), rows x̂, v, c, ċ (v = dx̂/dt)::

    v̇_i = α(p_i² − x̂_i²)v_i − ω_i² x̂_i + k Σ_j (s_ij·v̂_j^{θ_ij} − v_i),   p_i = R_i/2,
    x_i = c_i + x̂_i,

where v̂_j^θ = v_j cos θ − ω_j x̂_j sin θ is the velocity of neighbour j shifted in phase by θ
(exact for a sinusoid). The limit cycle has amplitude ≈ 2p = R and frequency ≈ ω when
ε = αp²/ω is small (α = 10 gives ε ≈ 0.25 at A = 40°, ω = 1.5π: harmonics ≈ 3 %, amplitude
and frequency within ≈ 1 %). κ = k/2; radial rate ≈ αR²/4.

Units: rad, rad/s, s; the couplings in 1/s except Kuramoto's w (1/(rad·s)) and Hopf's γ
(1/(rad²·s)) and Van der Pol's α (1/(rad²·s)), which multiply amplitudes.
The defaults make κ ≈ 5 /s at A = 40° like the gradient model's default μ.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from snakelab.cpg.base import ChainCPG, PhaseAmplitudeChain, expand, neighbour_ratios, scalar_or_vector

#: Radius (rad) that the planar oscillators start from "at rest": exactly zero is an
#: equilibrium of the Hopf and Van der Pol oscillators, so they would never start.
REST_RADIUS = 1e-3


def _positive(obj, *names, unit="1/s"):
    for name in names:
        object.__setattr__(obj, name, scalar_or_vector(name, getattr(obj, name), 0.0,
                                                       lo_open=True, unit=unit))


@dataclass(frozen=True)
class KuramotoCPGParams:
    """Parameters of :class:`KuramotoCPG`.

    Attributes:
        coupling: w, 1/(rad·s), > 0, a number or one per edge.
        a: amplitude and bias filter gain, 1/s, > 0, a number or one per oscillator.
    """

    coupling: float | tuple[float, ...] = 7.0
    a: float | tuple[float, ...] = 10.0

    def __post_init__(self) -> None:
        _positive(self, "coupling", "a")


@dataclass(frozen=True)
class HopfCPGParams:
    """Parameters of :class:`HopfCPG`.

    Attributes:
        gamma: γ, radial convergence, 1/(rad²·s), > 0, a number or one per oscillator.
        coupling: k, 1/s, > 0, a number or one per edge.
        a: bias filter gain, 1/s, > 0, a number or one per oscillator.
    """

    gamma: float | tuple[float, ...] = 10.0
    coupling: float | tuple[float, ...] = 5.0
    a: float | tuple[float, ...] = 10.0

    def __post_init__(self) -> None:
        _positive(self, "gamma", "coupling", "a")


@dataclass(frozen=True)
class VanDerPolCPGParams:
    """Parameters of :class:`VanDerPolCPG`.

    Attributes:
        alpha: α, nonlinear damping, 1/(rad²·s), > 0, a number or one per oscillator.
        coupling: k, 1/s, > 0, a number or one per edge.
        a: bias filter gain, 1/s, > 0, a number or one per oscillator.
    """

    alpha: float | tuple[float, ...] = 10.0
    coupling: float | tuple[float, ...] = 10.0
    a: float | tuple[float, ...] = 10.0

    def __post_init__(self) -> None:
        _positive(self, "alpha", "coupling", "a")


def _fastest(*rates) -> float:
    """1/s, the largest of the rate arrays (the model's ``rate_max``)."""
    return max(float(np.max(np.abs(r))) if np.size(r) else 0.0 for r in rates)


class KuramotoCPG(PhaseAmplitudeChain):
    """Chain of Kuramoto phase oscillators with amplitude filters (Ijspeert style)."""

    name = "kuramoto"
    n_rows = 5
    params_class = KuramotoCPGParams

    def _set_params(self, params: KuramotoCPGParams) -> None:
        self.w = expand("coupling", params.coupling, self.n - 1, "edge between neighbours")
        self.a = expand("a", params.a, self.n, "oscillator")
        self.a4 = self.a / 4.0

    def _prepare(self) -> None:
        # the fastest linear rates: the phase coupling's (an edge weight w·R, each phase in two
        # edges: below 4·w·R), the filters' double pole a/2 (a = 100/s from rest with a 0.1 s
        # step gave a finite 2·10⁷)
        wr = (float(np.max(self.w)) if self.w.size else 0.0) * float(np.max(np.abs(self.R)))
        self.rate_max = _fastest(4.0 * wr, self.a / 2.0)

    def _initial_state(self, phases, steady):
        y = np.zeros((5, self.n))
        y[0] = phases
        if steady:
            y[1] = self.R
            y[3] = self.C
        return y

    def rhs(self, y):
        phi, r, dr, c, dc = y
        s = np.sin(phi[1:] - phi[:-1] + self.theta)          # one sine per edge
        out = np.empty_like(y)
        dphi = self.omega.copy()
        dphi[:-1] += self.w * r[1:] * s
        dphi[1:] -= self.w * r[:-1] * s
        out[0] = dphi
        out[1] = dr
        out[2] = self._filter(r, dr, self.R, self.a, self.a4)
        out[3] = dc
        out[4] = self._filter(c, dc, self.C, self.a, self.a4)
        return out


class HopfCPG(ChainCPG):
    """Chain of Hopf oscillators with rotation coupling (Seo & Slotine style)."""

    name = "hopf"
    n_rows = 4
    params_class = HopfCPGParams

    def _set_params(self, params: HopfCPGParams) -> None:
        self.gamma = expand("gamma", params.gamma, self.n, "oscillator")
        self.k = expand("coupling", params.coupling, self.n - 1, "edge between neighbours")
        self.a = expand("a", params.a, self.n, "oscillator")
        self.a4 = self.a / 4.0

    def _prepare(self) -> None:
        fwd, bwd = neighbour_ratios(self.R)          # R_i/R_{i+1}, R_{i+1}/R_i
        cos_t, sin_t = np.cos(self.theta), np.sin(self.theta)
        self.R2 = self.R ** 2
        # oscillator i ← i+1 through Rot(+Θ̃_i); oscillator i+1 ← i through Rot(−Θ̃_i)
        self.fc, self.fs = self.k * fwd * cos_t, self.k * fwd * sin_t
        self.bc, self.bs = self.k * bwd * cos_t, self.k * bwd * sin_t
        deg = np.zeros(self.n)
        deg[:-1] += self.k
        deg[1:] += self.k
        self.kdeg = deg
        # the fastest linear rates: the radius's pull 2γR² with the coupling's damping, the
        # rotation ω, the filters' double pole a/2 (a single long step gave finite garbage)
        self.rate_max = _fastest(self.gamma * 2.0 * self.R2 + deg, self.omega, self.a / 2.0)

    def _initial_state(self, phases, steady):
        rho = self.R if steady else np.full(self.n, REST_RADIUS)
        y = np.zeros((4, self.n))
        y[0] = rho * np.cos(phases)
        y[1] = rho * np.sin(phases)
        if steady:
            y[2] = self.C
        return y

    def rhs(self, y):
        u, v, c, dc = y
        g = self.gamma * (self.R2 - (u * u + v * v)) - self.kdeg
        du = g * u - self.omega * v
        dv = g * v + self.omega * u
        du[:-1] += self.fc * u[1:] - self.fs * v[1:]
        dv[:-1] += self.fs * u[1:] + self.fc * v[1:]
        du[1:] += self.bc * u[:-1] + self.bs * v[:-1]
        dv[1:] += -self.bs * u[:-1] + self.bc * v[:-1]
        out = np.empty_like(y)
        out[0], out[1], out[2] = du, dv, dc
        out[3] = self._filter(c, dc, self.C, self.a, self.a4)
        return out

    def _readout(self, y, dy):
        u, v, c, dc = y
        x = c + v
        rate = None if dy is None else dy[2] + dy[1]
        return x, rate, np.arctan2(v, u), np.hypot(u, v)


class VanDerPolCPG(ChainCPG):
    """Chain of Van der Pol oscillators with phase-shifted velocity coupling (Yu et al. style)."""

    name = "vanderpol"
    n_rows = 4
    params_class = VanDerPolCPGParams

    def _set_params(self, params: VanDerPolCPGParams) -> None:
        self.alpha = expand("alpha", params.alpha, self.n, "oscillator")
        self.k = expand("coupling", params.coupling, self.n - 1, "edge between neighbours")
        self.a = expand("a", params.a, self.n, "oscillator")
        self.a4 = self.a / 4.0

    def _prepare(self) -> None:
        fwd, bwd = neighbour_ratios(self.R)
        cos_t, sin_t = np.cos(self.theta), np.sin(self.theta)
        self.p2 = (self.R / 2.0) ** 2
        self.w2 = self.omega ** 2
        # v̂ of i+1 shifted by +Θ̃_i (drives i); of i shifted by −Θ̃_i (drives i+1)
        self.fc, self.fs = self.k * fwd * cos_t, self.k * fwd * sin_t * self.omega[1:]
        self.bc, self.bs = self.k * bwd * cos_t, self.k * bwd * sin_t * self.omega[:-1]
        deg = np.zeros(self.n)
        deg[:-1] += self.k
        deg[1:] += self.k
        self.kdeg = deg
        # the fastest linear rates: the damping α·(R/2)² with the coupling's, the frequency ω,
        # the filters' double pole a/2 (a single 1 s step gave a finite 7.7e60)
        self.rate_max = _fastest(self.alpha * self.p2 + deg, self.omega, self.a / 2.0)

    def _initial_state(self, phases, steady):
        rho = self.R if steady else np.full(self.n, REST_RADIUS)
        y = np.zeros((4, self.n))
        y[0] = rho * np.sin(phases)
        y[1] = rho * self.omega * np.cos(phases)
        if steady:
            y[2] = self.C
        return y

    def rhs(self, y):
        x, v, c, dc = y
        dv = (self.alpha * (self.p2 - x * x) - self.kdeg) * v - self.w2 * x
        dv[:-1] += self.fc * v[1:] - self.fs * x[1:]
        dv[1:] += self.bc * v[:-1] + self.bs * x[:-1]
        out = np.empty_like(y)
        out[0], out[1], out[2] = v, dv, dc
        out[3] = self._filter(c, dc, self.C, self.a, self.a4)
        return out

    def _readout(self, y, dy):
        x, v, c, dc = y
        w = np.where(self.omega > 0, self.omega, 1.0)
        out = c + x
        rate = None if dy is None else dc + v
        return out, rate, np.arctan2(x, v / w), np.hypot(x, v / w)


#: The four chain models by name.
MODELS: dict[str, type[ChainCPG]] = {}


def _register():
    from snakelab.cpg.gradient import GradientCPG
    for cls in (GradientCPG, KuramotoCPG, HopfCPG, VanDerPolCPG):
        MODELS[cls.name] = cls


_register()
