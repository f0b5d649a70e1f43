"""Figures behind the interactive demos of course chapters 6, 7 and 8 (part 2): spiking neurons,
R-STDP, the sensor encoders (thesis ch. 5, SPEC §3).

Like :mod:`snakelab.widgets`, every ``*_demo`` function takes the plain numbers of a notebook's
sliders, runs what it needs from :mod:`snakelab.snn` and :mod:`snakelab.coding` through their
public API, draws one matplotlib figure and returns it together with the numbers it shows, so
that tests can check the numbers and the notebook cell stays a thin ``ipywidgets.interact``
wrapper.

Chapter 6, the LIF neuron with alpha-shaped PSCs (§5.1, NEST ``iaf_psc_alpha``):

- :func:`alpha_psc` the postsynaptic current of one input spike, w·(e/τ_s)·t·e^{−t/τ_s};
- :func:`lif_demo` a neuron under a constant current plus excitatory and inhibitory input
  spikes (membrane trace, currents, spikes);
- :func:`fi_curve` and :func:`fi_demo` the firing rate under constant current measured on
  the 0.1 ms grid against the analytic rate :func:`snakelab.snn.lif_rate`.

Chapter 7, STDP and R-STDP (§5.2, eqs. 5.4–5.8, NEST ``stdp_dopamine_synapse``):

- :func:`measured_window` the STDP window read off the eligibility of a real network;
- :func:`eligibility_trace` the closed form of c(t) for all-to-all pairings;
- :func:`rstdp_demo` Fig. 5.3: pre/post spikes, eligibility, dopamine and weight of one
  synapse with a delayed reward, as dopamine spikes or written every control step.

Chapter 8, part 2, the encoders (§5.3, SPEC §3.3): :func:`proximity_demo` (Fig. 5.5).

Units: ms, mV, pA, pF, Hz (NEST's, as in :mod:`snakelab.snn`); distances in m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from snakelab import _validate as check
from snakelab.coding import ProximityEncoder, proximity_input
from snakelab.coding import ProximityEncoderParams as ProximityParams
from snakelab.snn import LIFParams, RSTDPNetwork, RSTDPParams, lif_rate, simulate_lif, stdp_window

__all__ = ["DT", "alpha_psc", "LIFDemo", "lif_demo", "FICurve", "fi_curve", "fi_demo",
           "measured_window", "STDPDemo", "stdp_demo", "eligibility_trace", "RSTDPDemo",
           "rstdp_run", "rstdp_demo", "ProximityDemo", "proximity_demo"]

#: Resolution of the spiking layer, ms (Table A.2).
DT = 0.1


# -- chapter 6: the LIF neuron ---------------------------------------------------------------
def alpha_psc(t_ms, weight: float, tau_syn: float) -> np.ndarray:
    """Alpha-shaped PSC (pA) of one spike of weight ``weight`` (pA) arriving at t = 0:
    I(t) = w·(e/τ_s)·t·e^{−t/τ_s} for t ≥ 0, 0 before; the peak is w at t = τ_s (ms)."""
    t = check.array("t_ms", t_ms)
    tau = check.real("tau_syn", tau_syn, 0.0, lo_open=True, unit="ms")
    w = check.real("weight", weight, unit="pA")
    tp = np.maximum(t, 0.0)
    return np.where(t >= 0.0, w * math.e / tau * tp * np.exp(-tp / tau), 0.0)


#: Arrival times (ms) of the excitatory and inhibitory input spikes in :func:`lif_demo`.
EX_TIMES = (10.0, 30.0, 32.0, 34.0, 36.0, 38.0)
IN_TIMES = (60.0, 62.0, 64.0)


@dataclass
class LIFDemo:
    """What :func:`lif_demo` drew: times (ms), membrane V_m (mV), the synaptic and external
    currents (pA) and the output spike times (ms)."""

    figure: object
    t: np.ndarray
    v: np.ndarray
    i_ex: np.ndarray
    i_in: np.ndarray
    spike_times: np.ndarray
    params: LIFParams


def lif_demo(current_pA: float = 0.0, weight_ex: float = 600.0, weight_in: float = -600.0,
             duration_ms: float = 100.0, params: LIFParams | None = None) -> LIFDemo:
    """One LIF neuron under a constant current and fixed input spikes (exact grid integration).

    Excitatory spikes of ``weight_ex`` (pA, ≥ 0) arrive at :data:`EX_TIMES`, inhibitory ones of
    ``weight_in`` (pA, ≤ 0) at :data:`IN_TIMES`; ``current_pA`` is the external current I_e.

    Returns:
        :class:`LIFDemo`.
    """
    import matplotlib.pyplot as plt

    we = check.real("weight_ex", weight_ex, 0.0, unit="pA")
    wi = check.real("weight_in", weight_in, hi=0.0, unit="pA")
    T = check.real("duration_ms", duration_ms, 1.0, 10000.0, unit="ms")
    p = replace(params or LIFParams(), I_e=check.real("current_pA", current_pA, unit="pA"))
    n = int(round(T / DT))
    ex, inh = np.zeros((n, 1)), np.zeros((n, 1))
    for times, arr, w in ((EX_TIMES, ex, we), (IN_TIMES, inh, wi)):
        k = np.round(np.asarray(times) / DT).astype(int) - 1      # arrives at the end of row k
        arr[k[k < n], 0] += w
    spikes, v = simulate_lif(p, ex, inh, dt=DT)
    t = (np.arange(n) + 1) * DT
    i_ex = sum(alpha_psc(t - s, we, p.tau_syn_ex) for s in EX_TIMES)
    i_in = sum(alpha_psc(t - s, wi, p.tau_syn_in) for s in IN_TIMES)
    st = t[spikes[:, 0]]
    fig, ax = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    ax[0].plot(t, i_ex, color="tab:red", label="excitatory PSCs")
    ax[0].plot(t, i_in, color="tab:blue", label="inhibitory PSCs")
    ax[0].axhline(p.I_e, color="k", ls=":", label=f"I_e = {p.I_e:.0f} pA")
    ax[0].set(ylabel="current [pA]", title="input currents")
    ax[0].legend(fontsize="small", loc="upper right")
    ax[1].plot(t, v[:, 0], color="k")
    ax[1].axhline(p.V_th, color="tab:red", ls="--", lw=1, label="V_th")
    ax[1].vlines(st, p.V_th, p.V_th + 5.0, color="tab:green", label="spikes")
    ax[1].set(xlabel="t [ms]", ylabel="V_m [mV]", title=f"membrane: {st.size} spikes")
    ax[1].legend(fontsize="small", loc="upper right")
    fig.tight_layout()
    return LIFDemo(fig, t, v[:, 0], i_ex, i_in, st, p)


@dataclass
class FICurve:
    """Firing rates (Hz) under constant currents (pA): measured on the grid (from the first
    inter-spike interval) and the continuous-time analytic rate."""

    currents: np.ndarray
    simulated: np.ndarray
    analytic: np.ndarray


def fi_curve(currents, params: LIFParams | None = None, duration_ms: float = 300.0,
             dt: float = DT) -> FICurve:
    """f–I curve: simulate one neuron per current from rest and measure 1000/ISI (Hz).

    The ISI is that of the first and second spike (the neuron is regular under a constant
    current); fewer than two spikes within ``duration_ms`` count as 0 Hz.
    """
    cur = check.array("currents", currents, (None,))
    p0 = params or LIFParams()
    T = check.real("duration_ms", duration_ms, 1.0, 100000.0, unit="ms")
    n = int(round(T / dt))
    sim = np.zeros(cur.size)
    for k, c in enumerate(cur):      # I_e is a scalar of LIFParams: one short run per current
        spikes, _ = simulate_lif(replace(p0, I_e=float(c)), np.zeros((n, 1)), dt=dt, record=False)
        steps = np.nonzero(spikes[:, 0])[0]
        if steps.size >= 2:
            sim[k] = 1000.0 / ((steps[1] - steps[0]) * dt)
    ana = np.array([lif_rate(p0, float(c)) for c in cur])
    return FICurve(cur, sim, ana)


def fi_demo(t_ref: float = 2.0, tau_m: float = 10.0, points: int = 12) -> FICurve:
    """Plot the f–I curve for a refractory period ``t_ref`` (ms, a multiple of 0.1) and a
    membrane time constant ``tau_m`` (ms); returns the :class:`FICurve` (figure in ``.figure``)."""
    import matplotlib.pyplot as plt

    p = replace(LIFParams(), t_ref=check.real("t_ref", t_ref, 0.0, 20.0, unit="ms"),
                tau_m=check.real("tau_m", tau_m, 1.0, 100.0, unit="ms"))
    rheobase = (p.V_th - p.E_L) * p.C_m / p.tau_m
    currents = np.linspace(0.5 * rheobase, 4.0 * rheobase, check.integer("points", points, lo=3))
    fc = fi_curve(currents, p)
    fine = np.linspace(currents[0], currents[-1], 200)
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(fine, [lif_rate(p, c) for c in fine], color="tab:blue", label="analytic")
    ax.plot(currents, fc.simulated, "o", color="tab:orange", label="simulated (0.1 ms grid)")
    top = 1.1 * max(fc.analytic.max(), 1.0)
    if p.t_ref > 0:
        ceiling = 1000.0 / p.t_ref
        if ceiling <= top:
            ax.axhline(ceiling, color="0.5", ls=":", label=f"ceiling 1/t_ref = {ceiling:.0f} Hz")
        else:   # keep the data readable; name the ceiling in the legend instead
            ax.plot([], [], color="0.5", ls=":", label=f"ceiling 1/t_ref = {ceiling:.0f} Hz (above)")
    ax.axvline(rheobase, color="k", ls="--", lw=1, label=f"rheobase {rheobase:.0f} pA")
    ax.set(xlabel="I_e [pA]", ylabel="rate [Hz]", ylim=(0, top),
           title=f"f–I curve, τ_m = {p.tau_m:g} ms, t_ref = {p.t_ref:g} ms")
    ax.legend(fontsize="small")
    fc.figure = fig
    return fc


# -- chapter 7: STDP and R-STDP --------------------------------------------------------------
def measured_window(offsets_ms, stdp: RSTDPParams | None = None, lif: LIFParams | None = None,
                    delay: float = 1.0):
    """The STDP window read off a real R-STDP network (no dopamine, so weights stay put).

    One output neuron is driven to fire once (at about 50 ms); input i spikes once, at
    t_post + delay − offset_i, so that its pairing has Δt ≈ offsets_ms[i] as the synapse sees it
    (pre times are rounded to the grid). The eligibility of synapse i, divided by its decay
    since the later spike of the pair, is W(Δt).

    Returns:
        (Δt (ms) of each pair as realised on the grid, measured W).
    """
    off = check.array("offsets_ms", offsets_ms, (None,))
    stdp = stdp or RSTDPParams()
    lif = lif or LIFParams()
    n_steps, drive_step = 1000, 489
    probe = RSTDPNetwork(1, 1, lif=lif, stdp=stdp, w_init=np.zeros((1, 1)), dopamine="spikes",
                         delay=delay)
    drive = np.zeros((n_steps, 1))
    drive[drive_step, 0] = 1500.0
    out = probe.run(np.zeros((n_steps, 1), dtype=np.int64), drive_ex=drive)
    t_post = (np.nonzero(out[:, 0])[0][0] + 1) * DT
    t_pre = np.round((t_post + delay - off) / DT) * DT
    if np.any(t_pre <= 0) or np.any(t_pre >= n_steps * DT):
        raise ValueError("offsets_ms must lie within about ±45 ms")
    net = RSTDPNetwork(off.size, 1, lif=lif, stdp=stdp, w_init=np.zeros((off.size, 1)),
                       dopamine="spikes", delay=delay)
    x = np.zeros((n_steps, off.size), dtype=np.int64)
    x[np.round(t_pre / DT).astype(int) - 1, np.arange(off.size)] = 1
    net.run(x, drive_ex=drive)
    dt_real = t_post + delay - t_pre
    later = np.maximum(t_pre, t_post + delay)
    return dt_real, net.eligibility[:, 0] / np.exp(-(n_steps * DT - later) / stdp.tau_c)


@dataclass
class STDPDemo:
    """What :func:`stdp_demo` drew: the window W(Δt) on a fine axis and the values measured
    in a network at a few Δt."""

    figure: object
    dt: np.ndarray
    window: np.ndarray
    measured_dt: np.ndarray
    measured: np.ndarray


def stdp_demo(A_plus: float = 1.0, A_minus: float = 1.0, tau_plus: float = 20.0,
              tau_minus: float = 20.0) -> STDPDemo:
    """Plot the STDP window for the slider values, with points measured in a network."""
    import matplotlib.pyplot as plt

    stdp = RSTDPParams(A_plus=A_plus, A_minus=A_minus, tau_plus=tau_plus)
    lif = LIFParams(tau_minus=tau_minus)
    d = np.linspace(-80.0, 80.0, 401)
    w = stdp_window(d, stdp, lif)
    md, mw = measured_window(np.array([-40.0, -20.0, -10.0, -3.0, 3.0, 10.0, 20.0, 40.0]), stdp, lif)
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(d, w, color="tab:blue", label="W(Δt)")
    ax.plot(md, mw, "o", color="tab:orange", label="measured in an RSTDPNetwork")
    ax.axhline(0, color="0.5", lw=0.8)
    ax.axvline(0, color="0.5", lw=0.8)
    ax.set(xlabel="Δt = t_post − t_pre [ms]", ylabel="change of eligibility c",
           title="STDP window: pre before post potentiates")
    ax.legend(fontsize="small")
    return STDPDemo(fig, d, w, md, mw)


def eligibility_trace(pre_times, post_times, t, stdp: RSTDPParams | None = None,
                      lif: LIFParams | None = None) -> np.ndarray:
    """Closed form of the eligibility c(t) under all-to-all pairing (eq. 5.6).

    c(t) = Σ_{pre i, post j} W(p_j − q_i)·e^{−(t − max(p_j, q_i))/τ_c} over the pairs whose later
    spike is at or before t. ``post_times`` must be the times *as the synapse sees them* (the
    output spike times plus the dendritic delay, as in NEST); coincident pairs count 0.
    (An :class:`~snakelab.snn.RSTDPNetwork` read at time t has not yet processed the pre spikes
    of the last delay before t: a pre spike reaches the synapse one delay after it is emitted.
    It also counts a pair twice when the pre spike comes less than one delay after the post
    spike at the soma, 0 < Δt < d, because a volume-transmitter delivery in between makes NEST
    revisit that post spike; this function gives the rule without that artefact.)

    Args:
        pre_times, post_times: spike times, ms (1-D).
        t: times at which to evaluate c, ms (1-D).

    Returns:
        c at ``t``, same shape as ``t``.
    """
    stdp = stdp or RSTDPParams()
    q = check.array("pre_times", pre_times, (None,))[:, None]
    p = check.array("post_times", post_times, (None,))[None, :]
    tt = check.array("t", t, (None,))
    w = stdp_window(p - q, stdp, lif or LIFParams())              # (pre, post)
    later = np.maximum(p, q)
    age = tt[:, None, None] - later[None]
    return np.sum(np.where(age >= 0, w[None] * np.exp(-np.maximum(age, 0.0) / stdp.tau_c), 0.0),
                  axis=(1, 2))


#: Pre- and postsynaptic spike times (ms) of the Fig. 5.3 demo: a pre→post pair, a second
#: pre→post pair and a post→pre pair (depression).
FIG53_PRE = (100.0, 400.0, 712.0)
FIG53_POST_DRIVE = (104.0, 404.0, 700.0)


@dataclass
class RSTDPDemo:
    """A run of one R-STDP synapse sampled every ms: times t (ms), eligibility c, dopamine n,
    weight w (pA), the pre spike times and the post spike times (ms, at the soma)."""

    t: np.ndarray
    c: np.ndarray
    n: np.ndarray
    w: np.ndarray
    pre_times: np.ndarray
    post_times: np.ndarray
    stdp: RSTDPParams
    figure: object = None


def rstdp_run(tau_c: float = 1000.0, tau_n: float = 200.0, reward_time_ms: float = 500.0,
              mode: str = "spikes", duration_ms: float = 1000.0, reward: float = 1.0,
              reward_ms: float = 50.0) -> RSTDPDemo:
    """One input → one output synapse through three pairings (:data:`FIG53_PRE`), rewarded late.

    The output is driven to fire by an external current shortly after each time in
    :data:`FIG53_POST_DRIVE`. The reward comes at ``reward_time_ms``:

    - ``mode="spikes"``: as one burst of ``reward``·τ_n dopamine spikes through a volume
      transmitter at ``reward_time_ms`` (each spike raises n by 1/τ_n, so n jumps by
      ``reward``), then n decays with τ_n;
    - ``mode="write"``: the thesis's mode, n = λ·r written at the start of every 50 ms control
      step, r = ``reward`` in the steps that start in [reward_time, reward_time + reward_ms),
      0 in the others (λ = 1 here, so that one step moves the weight visibly).

    Returns:
        :class:`RSTDPDemo` (no figure).
    """
    if mode not in ("spikes", "write"):
        raise ValueError(f"mode must be 'spikes' or 'write', got {mode!r}")
    T = check.real("duration_ms", duration_ms, 50.0, 10000.0, unit="ms")
    tr = check.real("reward_time_ms", reward_time_ms, 0.0, T, unit="ms")
    rms = check.real("reward_ms", reward_ms, 1.0, T, unit="ms")
    stdp = RSTDPParams(tau_c=check.real("tau_c", tau_c, 0.0, lo_open=True, unit="ms"),
                       tau_n=check.real("tau_n", tau_n, 0.0, lo_open=True, unit="ms"),
                       reward_factor=1.0)
    net = RSTDPNetwork(1, 1, stdp=stdp, w_init=np.zeros((1, 1)), dopamine=mode)
    n = int(round(T / 50.0)) * 500
    x = np.zeros((n, 1), dtype=np.int64)
    x[np.round(np.asarray(FIG53_PRE) / DT).astype(int) - 1, 0] = 1
    drive = np.zeros((n, 1))
    drive[np.round(np.asarray(FIG53_POST_DRIVE) / DT).astype(int) - 1, 0] = 1500.0
    dopa = np.zeros(n)
    dopa[min(int(round(tr / DT)), n - 1)] = reward * stdp.tau_n
    samples, fired = [], []
    for k in range(0, n, 10):                 # 1 ms chunks (the delay), sampled after each
        if mode == "write" and k % 500 == 0:
            t0 = k * DT
            net.write_reward(reward if tr <= t0 < tr + rms else 0.0)
        out = net.run(x[k:k + 10], drive_ex=drive[k:k + 10],
                      dopamine_spikes=dopa[k:k + 10] if mode == "spikes" else None)
        fired.extend((k + np.nonzero(out[:, 0])[0] + 1) * DT)
        samples.append((net.eligibility[0, 0], net.dopamine[0, 0], net.weights[0, 0]))
    s = np.array(samples)
    return RSTDPDemo((np.arange(len(s)) + 1) * 1.0, s[:, 0], s[:, 1], s[:, 2],
                     np.asarray(FIG53_PRE), np.asarray(fired), stdp)


def rstdp_demo(tau_c: float = 1000.0, tau_n: float = 200.0, reward_time_ms: float = 500.0,
               mode: str = "spikes") -> RSTDPDemo:
    """Fig. 5.3 for the slider values: spikes, reward (dopamine n), eligibility c, weight w."""
    import matplotlib.pyplot as plt

    run = rstdp_run(tau_c, tau_n, reward_time_ms, mode)
    fig, ax = plt.subplots(4, 1, figsize=(9, 7), sharex=True)
    ax[0].vlines(run.pre_times, 0.5, 1.0, color="tab:red", label="pre")
    ax[0].vlines(run.post_times, 0.0, 0.5, color="tab:green", label="post")
    ax[0].set(yticks=[], title="spikes")
    ax[0].legend(fontsize="small", loc="upper right")
    for a, y, label in ((ax[1], run.n, "dopamine n"), (ax[2], run.c, "eligibility c"),
                        (ax[3], run.w, "weight w [pA]")):
        a.plot(run.t, y, color="tab:blue")
        a.set_ylabel(label)
    ax[2].axhline(0, color="0.5", lw=0.8)
    ax[3].set_xlabel("t [ms]")
    fig.suptitle(f"R-STDP ({mode}): τ_c = {tau_c:g} ms, τ_n = {tau_n:g} ms, "
                 f"reward at {reward_time_ms:g} ms, final w = {run.w[-1]:.2f} pA")
    fig.tight_layout()
    run.figure = fig
    return run


# -- chapter 8, part 2: the proximity encoder ------------------------------------------------
@dataclass
class ProximityDemo:
    """What :func:`proximity_demo` drew: spike counts per window for inputs x in [0, 1]
    (closed form and from the encoder) and the spike steps of the chosen distance."""

    figure: object
    x: np.ndarray
    counts: np.ndarray
    encoded: np.ndarray
    distance_x: float
    spike_times: np.ndarray


def proximity_demo(a: float = 0.2, b: float = 0.025, distance_m: float = 0.4,
                   d_max: float = 1.0) -> ProximityDemo:
    """Spikes per 50 ms window against x = 1 − d/d_max (the staircase of Fig. 5.5) and the
    spike train for one distance (m)."""
    import matplotlib.pyplot as plt

    p = ProximityParams(a=a, b=b, d_max=d_max)
    x = np.linspace(0.0, 1.0, 201)
    counts = ProximityEncoder.spike_count(x, p)
    enc = ProximityEncoder(x.size, p)
    encoded = enc.encode(np.maximum((1.0 - x) * d_max, 1e-12)).sum(axis=0)   # d = 0 is invalid
    xd = float(proximity_input([distance_m], d_max)[0])
    one = ProximityEncoder(1, p).encode([distance_m])[:, 0]
    st = (np.nonzero(one)[0] + 1) * p.dt
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.8), gridspec_kw={"width_ratios": [1.3, 1]})
    ax[0].step(x, counts, where="post", color="tab:blue", label="closed form")
    ax[0].plot(x[::10], encoded[::10], "o", ms=4, color="tab:orange", label="encoder")
    ax[0].axvline(xd, color="tab:green", ls="--", label=f"d = {distance_m:.2f} m")
    ax[0].set(xlabel="x = 1 − d/d_max", ylabel=f"spikes per {p.window_ms:g} ms",
              title=f"proximity IF encoder, a = {a:g}, b = {b:g}")
    ax[0].legend(fontsize="small")
    ax[1].vlines(st, 0, 1, color="tab:green")
    ax[1].set(xlim=(0, p.window_ms), yticks=[], xlabel="t [ms]",
              title=f"x = {xd:.2f}: {st.size} spikes")
    fig.tight_layout()
    return ProximityDemo(fig, x, counts, encoded, xd, st)
