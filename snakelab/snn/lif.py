"""Exact integration of the LIF neuron with alpha-shaped PSCs (NEST ``iaf_psc_alpha``).

Thesis §5.1, eqs. 5.2–5.3, parameters Table A.2. Units: ms, mV, pA, pF. Between input spikes the membrane and the
two alpha currents obey a linear ODE, so one grid step of length h is a fixed matrix
(Rotter & Diesmann 1999). With y = (dI, I, u − E_L) per synapse type,

    dI ← e^{−h/τ_s}·dI,   I ← h·e^{−h/τ_s}·dI + e^{−h/τ_s}·I,
    u ← u + expm1(−h/τ_m)·u + P₃₀·I_e + P₃₁·dI + P₃₂·I,

and an input spike of weight w (pA) adds w·e/τ_s to dI at the end of the step in which it
arrives, so that its PSC w·(t e/τ_s)·e^{−t/τ_s} peaks at w when t = τ_s. The update order
inside a step is NEST's: membrane (skipped while refractory), currents, arriving spikes,
threshold test (u ≥ V_th → spike at the end of the step, u = V_reset, refractory for
round(t_ref/h) steps). Negative weights go to the inhibitory current, as in NEST.

:func:`simulate_lif` integrates a population under given input arrays (no Python loop per
neuron); :func:`lif_rate` is the analytic f–I curve used in the tests.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from snakelab import _validate as check
from snakelab.snn.params import LIFParams, grid_steps


def _p31(tau_s: float, tau: float, c: float, h: float) -> float:
    """Propagator from dI to u over one step: (1/C)∫₀ʰ s e^{−s/τ_s} e^{−(h−s)/τ_m} ds."""
    a = 1.0 / tau_s - 1.0 / tau
    if abs(a * h) < 1e-6:          # τ_s ≈ τ_m: the singular limit (second-order series)
        return h * h / 2.0 / c * math.exp(-h / tau) * (1.0 - a * h / 1.5)
    x = a * h
    return math.exp(-h / tau) / (c * a * a) * (-math.expm1(-x) - x * math.exp(-x))


def _p32(tau_s: float, tau: float, c: float, h: float) -> float:
    """Propagator from I to u over one step."""
    if tau == tau_s:
        return h / c * math.exp(-h / tau)
    return -tau / (c * (1.0 - tau / tau_s)) * math.exp(-h / tau_s) * math.expm1(h * (1.0 / tau_s - 1.0 / tau))


@dataclass(frozen=True)
class Propagators:
    """The constants of one grid step of ``iaf_psc_alpha`` (see the module docstring)."""

    h: float
    P11_ex: float
    P21_ex: float
    P11_in: float
    P21_in: float
    P30: float
    P31_ex: float
    P32_ex: float
    P31_in: float
    P32_in: float
    expm1_tau_m: float
    psc_init_ex: float
    psc_init_in: float
    theta: float          # V_th − E_L
    v_reset: float        # V_reset − E_L
    ref_steps: int
    I_e: float

    @classmethod
    def from_params(cls, p: LIFParams, dt: float) -> "Propagators":
        """Propagators of ``p`` for the resolution ``dt`` ms."""
        h = check.real("dt", dt, 0.0, 10.0, lo_open=True, unit="ms")
        e_ex = math.exp(-h / p.tau_syn_ex)
        e_in = math.exp(-h / p.tau_syn_in)
        return cls(
            h=h, P11_ex=e_ex, P21_ex=h * e_ex, P11_in=e_in, P21_in=h * e_in,
            P30=-math.expm1(-h / p.tau_m) * p.tau_m / p.C_m,
            P31_ex=_p31(p.tau_syn_ex, p.tau_m, p.C_m, h), P32_ex=_p32(p.tau_syn_ex, p.tau_m, p.C_m, h),
            P31_in=_p31(p.tau_syn_in, p.tau_m, p.C_m, h), P32_in=_p32(p.tau_syn_in, p.tau_m, p.C_m, h),
            expm1_tau_m=math.expm1(-h / p.tau_m),
            psc_init_ex=math.e / p.tau_syn_ex, psc_init_in=math.e / p.tau_syn_in,
            theta=p.V_th - p.E_L, v_reset=p.V_reset - p.E_L,
            ref_steps=grid_steps("t_ref", p.t_ref, h), I_e=p.I_e)

    def as_array(self) -> np.ndarray:
        """The float constants in the order the compiled kernel expects."""
        return np.array([self.P11_ex, self.P21_ex, self.P11_in, self.P21_in, self.P30,
                         self.P31_ex, self.P32_ex, self.P31_in, self.P32_in, self.expm1_tau_m,
                         self.psc_init_ex, self.psc_init_in, self.theta, self.v_reset, self.I_e])


@dataclass
class LIFState:
    """State of a LIF population: ``u`` = V_m − E_L (mV), alpha currents (pA) and their
    derivatives (pA/ms), remaining refractory steps."""

    u: np.ndarray
    I_ex: np.ndarray
    dI_ex: np.ndarray
    I_in: np.ndarray
    dI_in: np.ndarray
    refractory: np.ndarray

    @classmethod
    def rest(cls, n: int) -> "LIFState":
        z = np.zeros(n)
        return cls(z.copy(), z.copy(), z.copy(), z.copy(), z.copy(), np.zeros(n, dtype=np.int64))


def simulate_lif(params: LIFParams, ex_input, in_input=None, *, dt: float = 0.1,
                 state: LIFState | None = None, record: bool = True):
    """Integrate a LIF population exactly on the grid under given synaptic input.

    Args:
        params: neuron parameters.
        ex_input: (n_steps, n) summed excitatory weights (pA, ≥ 0) of the spikes that arrive
            at the end of each step (arrival time (k+1)·dt for row k; delays already applied).
        in_input: same for inhibitory weights (pA, ≤ 0); ``None`` = none.
        dt: resolution, ms.
        state: start state (modified in place); ``None`` = at rest.
        record: also return the membrane trace.

    Returns:
        ``(spikes, v)``: bool array (n_steps, n), True where a neuron fired at the end of the
        step, and the membrane potential V_m in mV after each step (or ``None``).

    Raises:
        ValueError: wrong shapes, non-finite input, excitatory input < 0 or inhibitory > 0.
    """
    ex = check.array("ex_input", ex_input, (None, None))
    if np.any(ex < 0):
        raise ValueError("ex_input must be ≥ 0 pA (negative weights belong in in_input)")
    if in_input is None:
        inh = np.zeros_like(ex)
    else:
        inh = check.array("in_input", in_input, ex.shape)
        if np.any(inh > 0):
            raise ValueError("in_input must be ≤ 0 pA")
    P = Propagators.from_params(params, dt)
    n_steps, n = ex.shape
    s = state if state is not None else LIFState.rest(n)
    spikes = np.zeros((n_steps, n), dtype=bool)
    v = np.empty((n_steps, n)) if record else None
    for k in range(n_steps):          # loop over time only; vectorised over neurons
        free = s.refractory == 0
        u_new = (P.P30 * P.I_e + P.P31_ex * s.dI_ex + P.P32_ex * s.I_ex + P.P31_in * s.dI_in
                 + P.P32_in * s.I_in + P.expm1_tau_m * s.u + s.u)
        s.u = np.where(free, u_new, s.u)
        s.refractory = np.where(free, s.refractory, s.refractory - 1)
        s.I_ex = P.P21_ex * s.dI_ex + P.P11_ex * s.I_ex
        s.dI_ex = P.P11_ex * s.dI_ex + P.psc_init_ex * ex[k]
        s.I_in = P.P21_in * s.dI_in + P.P11_in * s.I_in
        s.dI_in = P.P11_in * s.dI_in + P.psc_init_in * inh[k]
        fire = s.u >= P.theta
        spikes[k] = fire
        s.u = np.where(fire, P.v_reset, s.u)
        s.refractory = np.where(fire, P.ref_steps, s.refractory)
        if record:
            v[k] = s.u + params.E_L
    return spikes, v


def lif_rate(params: LIFParams, current: float) -> float:
    """Analytic firing rate (Hz) of the LIF neuron under a constant current (pA).

    Continuous-time result r = 1/(t_ref + τ_m ln(R I / (R I − θ))) with R = τ_m/C_m and
    θ = V_th − V_reset measured from E_L (V_reset = E_L assumed); 0 below rheobase. On the
    grid, spike times are rounded up to the next step, so a simulation fires slightly slower.
    """
    I = check.real("current", current, unit="pA")
    ri = params.tau_m / params.C_m * I
    theta = params.V_th - params.E_L
    if ri <= theta:
        return 0.0
    isi = params.t_ref + params.tau_m * math.log((ri - (params.V_reset - params.E_L)) / (ri - theta))
    return 1000.0 / isi
