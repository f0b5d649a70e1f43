"""Exact integration of the LIF neuron with alpha-shaped PSCs (NEST ``iaf_psc_alpha``).

Thesis §5.1, eqs. 5.2–5.3, parameters Table A.2. Units: ms, mV, pA, pF, Hz. Between input
spikes the membrane and the two alpha currents obey a linear ODE, so one grid step of length
h is a fixed matrix (Rotter & Diesmann 1999). With y = (dI, I, u − E_L) per synapse type,

    dI ← e^{−h/τ_s}·dI,   I ← h·e^{−h/τ_s}·dI + e^{−h/τ_s}·I,
    u ← u + expm1(−h/τ_m)·u + P₃₀·I_e + P₃₁·dI + P₃₂·I,

and an input spike of weight w (pA) adds w·e/τ_s to dI at the end of the step in which it
arrives, so that its PSC w·(t e/τ_s)·e^{−t/τ_s} peaks at w when t = τ_s. The update order
inside a step is NEST's: membrane (skipped while refractory), currents, arriving spikes,
threshold test (u ≥ V_th → spike at the end of the step, u = V_reset, refractory for
round(t_ref/h) steps). Negative weights go to the inhibitory current, as in NEST.

- :func:`simulate_lif` integrates a population under given input arrays (no Python loop per
  neuron); :func:`lif_response` runs one neuron under input spikes at given times;
- :func:`alpha_psc` is the PSC of one input spike (eq. 5.2 made concrete: NEST's
  normalisation, peak w at t = τ_s);
- :func:`lif_rate` is the analytic f–I curve, :func:`fi_curve` the rate the 0.1 ms grid
  gives, :func:`rheobase` the smallest current that makes the neuron fire;
- :func:`membrane_charging` is the closed-form approach of the free membrane to
  E_L + I_e·τ_m/C_m, :func:`euler_psp` the forward-Euler integration of one PSP, the
  step-size error that the exact propagators avoid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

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
        """The float constants as one array (P11_ex, P21_ex, …, v_reset, I_e; the network's
        kernel takes them as :class:`snakelab.snn._kernel.LIFConstants`)."""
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
        """The resting state of ``n`` neurons: V_m = E_L, no current, not refractory."""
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
    check.instance("params", params, LIFParams)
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
    check.instance("params", params, LIFParams)
    I = check.real("current", current, unit="pA")
    ri = params.tau_m / params.C_m * I
    theta = params.V_th - params.E_L
    if ri <= theta:
        return 0.0
    isi = params.t_ref + params.tau_m * math.log((ri - (params.V_reset - params.E_L)) / (ri - theta))
    return 1000.0 / isi


def rheobase(params: LIFParams) -> float:
    """Smallest constant current (pA) that makes the neuron fire: (V_th − E_L)·C_m/τ_m
    (375 pA for Table A.2)."""
    check.instance("params", params, LIFParams)
    return (params.V_th - params.E_L) * params.C_m / params.tau_m


def membrane_charging(params: LIFParams, current: float, t_ms) -> np.ndarray:
    """Membrane potential (mV) from E_L under a constant current, without threshold:
    V(t) = E_L + I·τ_m/C_m·(1 − e^{−t/τ_m}).

    Args:
        params: the neuron (E_L, C_m, τ_m are used).
        current: constant current I, pA.
        t_ms: times since the current was switched on, ms (array).

    Returns:
        V at ``t_ms``, mV, same shape.
    """
    check.instance("params", params, LIFParams)
    I = check.real("current", current, unit="pA")
    t = check.array("t_ms", t_ms)
    return params.E_L + I * params.tau_m / params.C_m * -np.expm1(-t / params.tau_m)


def euler_psp(params: LIFParams, weight: float, steps: int, dt: float = 1.0) -> np.ndarray:
    """The PSP of one excitatory spike integrated with forward Euler (for comparison with the
    exact grid integration of :func:`simulate_lif`).

    The state (u = V − E_L, I, dI) starts at (0, 0, w·e/τ_s): the spike has just arrived. One
    step of length h is u ← u + h(−u/τ_m + I/C_m), I ← I + h(dI − I/τ_s), dI ← dI(1 − h/τ_s),
    all from the old values; no threshold, no constant current.

    Args:
        params: the neuron (τ_m, C_m, τ_s,ex, E_L are used).
        weight: synaptic weight w, pA.
        steps: number of Euler steps.
        dt: step h, ms.

    Returns:
        V_m (mV) after each step, shape (steps,): at dt, 2·dt, … after the spike.
    """
    check.instance("params", params, LIFParams)
    w = check.real("weight", weight, unit="pA")
    h = check.real("dt", dt, 0.0, lo_open=True, unit="ms")
    n = check.integer("steps", steps, lo=0)
    u, i_syn, di_syn = 0.0, 0.0, w * math.e / params.tau_syn_ex
    out = np.empty(n)
    for k in range(n):
        u, i_syn, di_syn = (u + h * (-u / params.tau_m + i_syn / params.C_m),
                            i_syn + h * (di_syn - i_syn / params.tau_syn_ex),
                            di_syn * (1.0 - h / params.tau_syn_ex))
        out[k] = u + params.E_L
    return out


def alpha_psc(t_ms, weight: float, tau_syn: float) -> np.ndarray:
    """Alpha-shaped PSC (pA) of one spike of weight ``weight`` (pA) arriving at t = 0.

    I(t) = w·(e/τ_s)·t·e^{−t/τ_s} for t ≥ 0, 0 before: the α-function of eq. 5.2 with NEST's
    normalisation, so that the peak is w at t = τ_s and the charge ∫I dt = w·e·τ_s.

    Args:
        t_ms: times, ms (array).
        weight: synaptic weight, pA (negative = inhibitory).
        tau_syn: synaptic time constant τ_s, ms (> 0; 2 ms in Table A.2).

    Returns:
        I at ``t_ms``, pA, same shape.

    Raises:
        ValueError: non-finite times or weight, τ_s ≤ 0.
    """
    t = check.array("t_ms", t_ms)
    tau = check.real("tau_syn", tau_syn, 0.0, lo_open=True, unit="ms")
    w = check.real("weight", weight, unit="pA")
    tp = np.maximum(t, 0.0)
    return np.where(t >= 0.0, w * math.e / tau * tp * np.exp(-tp / tau), 0.0)


@dataclass(frozen=True)
class LIFResponse:
    """One neuron's run under input spikes (:func:`lif_response`).

    Attributes:
        t: (n_steps,) times at the ends of the grid steps, ms.
        v: (n_steps,) membrane potential V_m, mV.
        i_ex: (n_steps,) summed excitatory PSCs (:func:`alpha_psc`), pA.
        i_in: (n_steps,) summed inhibitory PSCs, pA.
        spike_times: output spike times, ms.
    """

    t: np.ndarray
    v: np.ndarray
    i_ex: np.ndarray
    i_in: np.ndarray
    spike_times: np.ndarray


def lif_response(params: LIFParams, ex_times, weight_ex: float, in_times=(), weight_in: float = 0.0,
                 duration_ms: float = 100.0, dt: float = 0.1) -> LIFResponse:
    """One LIF neuron under its constant current ``params.I_e`` and input spikes.

    Each excitatory spike (weight ``weight_ex``) arrives at a time of ``ex_times``, each
    inhibitory one (``weight_in``) at a time of ``in_times``, rounded to the grid (two spikes
    of one kind at the same step count once); the membrane is integrated exactly
    (:func:`simulate_lif`), the currents are the closed forms of :func:`alpha_psc`.

    Args:
        params: neuron parameters (Table A.2 by default).
        ex_times, in_times: arrival times, ms, each rounding to a grid time ≥ ``dt`` (a spike
            arrives at the end of a grid step; one at 0 would come before the run); those
            after ``duration_ms`` fall outside the run and are left out.
        weight_ex: excitatory weight, pA (≥ 0).
        weight_in: inhibitory weight, pA (≤ 0).
        duration_ms: length of the run, ms (≥ 1).
        dt: resolution, ms, in (0, 10].

    Returns:
        :class:`LIFResponse`.

    Raises:
        ValueError: a weight of the wrong sign, a duration or resolution out of range, an
            arrival time that is not finite or rounds to a grid time before ``dt``.
    """
    check.instance("params", params, LIFParams)
    we = check.real("weight_ex", weight_ex, 0.0, unit="pA")
    wi = check.real("weight_in", weight_in, hi=0.0, unit="pA")
    T = check.real("duration_ms", duration_ms, 1.0, 10000.0, unit="ms")
    dt = check.real("dt", dt, 0.0, 10.0, lo_open=True, unit="ms")
    for name, times in (("ex_times", ex_times), ("in_times", in_times)):
        tt = check.array(name, times, shape=(None,))
        if tt.size and np.round(tt.min() / dt) < 1:   # row −1 or before: numpy would wrap it
            raise ValueError(f"{name} must round to a grid time ≥ dt = {dt:g} ms (a spike "
                             f"arrives at the end of a grid step), got {float(tt.min())!r} ms")
    n = int(round(T / dt))
    ex, inh = np.zeros((n, 1)), np.zeros((n, 1))
    arrivals = []                     # the grid times the membrane got, for the currents too
    for times, arr, w in ((ex_times, ex, we), (in_times, inh, wi)):
        k = np.round(np.asarray(times, dtype=float) / dt).astype(int) - 1   # arrives at the end of row k
        k = np.unique(k[k < n])
        arr[k, 0] += w
        arrivals.append((k + 1) * dt)
    spikes, v = simulate_lif(params, ex, inh, dt=dt)
    t = (np.arange(n) + 1) * dt
    # the currents of the spikes the membrane received: on the grid, a repeated one once (its
    # exact time or a second copy drew a current the membrane never had)
    i_ex = sum((alpha_psc(t - s, we, params.tau_syn_ex) for s in arrivals[0]), np.zeros(n))
    i_in = sum((alpha_psc(t - s, wi, params.tau_syn_in) for s in arrivals[1]), np.zeros(n))
    return LIFResponse(t, v[:, 0], i_ex, i_in, t[spikes[:, 0]])


@dataclass(frozen=True)
class FICurve:
    """Firing rates (Hz) under constant currents (pA): measured on the grid (from the first
    inter-spike interval) and the continuous-time analytic rate (:func:`lif_rate`)."""

    currents: np.ndarray
    simulated: np.ndarray
    analytic: np.ndarray


def fi_curve(currents, params: LIFParams | None = None, duration_ms: float = 300.0,
             dt: float = 0.1) -> FICurve:
    """f–I curve: simulate one neuron per current from rest and measure 1000/ISI (Hz).

    The ISI is that of the first and second spike (the neuron is regular under a constant
    current); fewer than two spikes within ``duration_ms`` count as 0 Hz. On the grid a spike
    lands at the end of the step in which V_m crosses V_th, so the simulated rate lies a
    little below the analytic one (the ISI is longer by less than one step).

    Args:
        currents: (n,) constant currents I_e, pA.
        params: neuron parameters (``None`` = Table A.2); their ``I_e`` is replaced.
        duration_ms: simulated time per current, ms.
        dt: resolution, ms.

    Returns:
        :class:`FICurve`.
    """
    cur = check.array("currents", currents, (None,))
    p0 = check.instance("params", params or LIFParams(), LIFParams)
    T = check.real("duration_ms", duration_ms, 1.0, 100000.0, unit="ms")
    check.real("dt", dt, 0.0, 10.0, lo_open=True, unit="ms")     # as simulate_lif; used as given
    n = int(round(T / dt))
    sim = np.zeros(cur.size)
    for k, c in enumerate(cur):      # I_e is a scalar of LIFParams: one short run per current
        spikes, _ = simulate_lif(replace(p0, I_e=float(c)), np.zeros((n, 1)), dt=dt, record=False)
        steps = np.nonzero(spikes[:, 0])[0]
        if steps.size >= 2:
            sim[k] = 1000.0 / ((steps[1] - steps[0]) * dt)
    ana = np.array([lif_rate(p0, float(c)) for c in cur])
    return FICurve(cur, sim, ana)
