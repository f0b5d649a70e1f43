"""Figures behind the interactive demos of course chapters 6, 7 and 8 (part 2): spiking neurons,
R-STDP, the sensor encoders (thesis ch. 5).

Like :mod:`snakelab.widgets`, every ``*_demo`` function takes the plain numbers of a notebook's
sliders, runs what it needs from :mod:`snakelab.snn` and :mod:`snakelab.coding` through their
public API, draws one matplotlib figure and returns it together with the numbers it shows, so
that tests can check the numbers and the notebook cell stays a thin ``ipywidgets.interact``
wrapper. The numbers themselves are computed in :mod:`snakelab.snn`; this module only draws.

Chapter 6, the LIF neuron with alpha-shaped PSCs (§5.1, eqs. 5.2–5.3, NEST ``iaf_psc_alpha``):

- :func:`charging_demo` the membrane charging under a constant current, with the closed form
  :func:`snakelab.snn.membrane_charging`;
- :func:`psc_demo` alpha PSCs (:func:`snakelab.snn.alpha_psc`) and the PSPs they cause;
- :func:`exact_vs_euler_demo` one PSP on a fine and a coarse grid, exact, against forward
  Euler (:func:`snakelab.snn.euler_psp`);
- :func:`lif_demo` a neuron under a constant current plus excitatory and inhibitory input
  spikes (membrane trace, currents, spikes; :func:`snakelab.snn.lif_response`);
- :func:`fi_demo` the firing rate under constant current measured on the 0.1 ms grid
  (:func:`snakelab.snn.fi_curve`) against the analytic rate :func:`snakelab.snn.lif_rate`.

Chapter 7, STDP and R-STDP (§5.2, eqs. 5.4–5.8, NEST ``stdp_dopamine_synapse``):

- :func:`stdp_demo` the STDP window (Fig. 5.1) with points measured in a network
  (:func:`snakelab.snn.measured_window`);
- :func:`eligibility_demo` the eligibility trace of a network beside the closed form
  :func:`snakelab.snn.eligibility_trace`;
- :func:`reward_delay_demo` the final weight against the time of the reward;
- :func:`rstdp_demo` Fig. 5.3: pre/post spikes, eligibility, dopamine and weight of one
  synapse with a delayed reward, as dopamine spikes or written every control step
  (:func:`snakelab.snn.rstdp_run`).

Chapter 8, part 2, the encoders (§5.3): :func:`proximity_demo` (Fig. 5.5).

The maths these figures show (``alpha_psc``, ``fi_curve``, ``eligibility_trace``,
``measured_window``, ``rstdp_run``) lives in :mod:`snakelab.snn`.

Units: ms, mV, pA, pF, Hz (NEST's, as in :mod:`snakelab.snn`); distances in m.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from snakelab import _validate as check
from snakelab import snn
from snakelab.coding import ProximityEncoder, ProximityEncoderParams, proximity_input
from snakelab.snn import LIFParams, RSTDPParams, lif_rate, stdp_window

__all__ = ["DT", "ChargingDemo", "charging_demo", "PSCDemo", "psc_demo", "EulerDemo",
           "exact_vs_euler_demo", "EligibilityDemo", "eligibility_demo", "RewardDelayDemo",
           "reward_delay_demo", "LIFDemo", "lif_demo", "FIDemo", "fi_demo", "STDPDemo", "stdp_demo",
           "RSTDPDemo", "rstdp_demo", "ProximityDemo", "proximity_demo"]

#: Resolution of the spiking layer, ms (Table A.2).
DT = 0.1

# -- chapter 6: the LIF neuron ---------------------------------------------------------------
@dataclass
class ChargingDemo:
    """What :func:`charging_demo` drew: times (ms), V_m (mV) per current (pA) and the closed
    form for the first current."""

    figure: object
    t: np.ndarray
    v: dict
    analytic: np.ndarray


def charging_demo(currents=(200.0, 350.0, 450.0), duration_ms: float = 60.0,
                  params: LIFParams | None = None) -> ChargingDemo:
    """The membrane under a few constant currents (exact grid integration), the closed-form
    charging curve of the first one and the threshold."""
    import matplotlib.pyplot as plt

    p = params or LIFParams()
    steps = int(duration_ms / DT)
    t = (np.arange(steps) + 1) * DT
    v = {c: snn.simulate_lif(replace(p, I_e=c), np.zeros((steps, 1)), dt=DT)[1][:, 0]
         for c in currents}
    analytic = snn.membrane_charging(p, currents[0], t)
    fig, ax = plt.subplots(figsize=(9, 3.5), layout="constrained")
    for c, vc in v.items():
        ax.plot(t, vc, label=f"I_e = {c:.0f} pA")
    ax.plot(t, analytic, "k:", label=f"analytic, {currents[0]:.0f} pA")
    ax.axhline(p.V_th, color="tab:red", ls="--", lw=1, label="V_th")
    ax.set(xlabel="t [ms]", ylabel="V_m [mV]", title="charging under a constant current")
    ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.02, 1.0))   # beside the curves
    return ChargingDemo(fig, t, v, analytic)


@dataclass
class PSCDemo:
    """What :func:`psc_demo` drew: the PSCs (pA) per (w, τ_s) on ``t`` (ms), the membrane (mV)
    of one excitatory and one inhibitory spike, and the excitatory PSP's peak (mV above E_L)
    and its time (ms)."""

    figure: object
    t: np.ndarray
    pscs: dict
    v_ex: np.ndarray
    v_in: np.ndarray
    psp_peak: float
    psp_peak_time: float


def psc_demo(weight: float = 500.0, arrival_ms: float = 1.0, duration_ms: float = 40.0,
             params: LIFParams | None = None) -> PSCDemo:
    """Left: the PSC of one spike for ±``weight`` (pA) and two τ_s; right: the PSPs of an
    excitatory and an inhibitory spike arriving at ``arrival_ms``."""
    import matplotlib.pyplot as plt

    p = params or LIFParams()
    t = np.linspace(0.0, duration_ms, 401)
    cases = ((weight, 2.0, "tab:red"), (weight, 5.0, "salmon"), (-weight, 2.0, "tab:blue"))
    pscs = {(w, tau): snn.alpha_psc(t, w, tau) for w, tau, _ in cases}
    steps = int(round(duration_ms / DT))
    ex, inh = np.zeros((steps, 2)), np.zeros((steps, 2))
    k = int(round(arrival_ms / DT)) - 1              # rows end at (k + 1)·dt
    ex[k, 0], inh[k, 1] = weight, -weight
    _, v = snn.simulate_lif(p, ex, inh, dt=DT)
    tv = (np.arange(steps) + 1) * DT
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.5))
    for w, tau, col in cases:
        ax[0].plot(t, pscs[(w, tau)], color=col, label=f"w = {w:+.0f} pA, τ_s = {tau:g} ms")
    ax[0].set(xlabel="t since the spike's arrival [ms]", ylabel="I [pA]",
              title="the PSC of one spike, for two τ_s")
    ax[0].legend(fontsize="small")
    ax[1].plot(tv, v[:, 0], color="tab:red", label="excitatory")
    ax[1].plot(tv, v[:, 1], color="tab:blue", label="inhibitory")
    ax[1].set(xlabel="t [ms]", ylabel="V_m [mV]",
              title=f"the PSPs of ±{weight:g} pA arriving at {arrival_ms:g} ms")
    ax[1].legend(fontsize="small")
    fig.tight_layout()
    peak = int(np.argmax(v[:, 0]))
    return PSCDemo(fig, t, pscs, v[:, 0], v[:, 1], float(v[peak, 0] - p.E_L), float(tv[peak]))


@dataclass
class EulerDemo:
    """What :func:`exact_vs_euler_demo` drew: V_m (mV) exact on the fine and the coarse grid and
    by forward Euler on the coarse grid, and the largest differences (mV) from the fine run."""

    figure: object
    fine: np.ndarray
    coarse: np.ndarray
    euler: np.ndarray
    exact_error: float
    euler_error: float


def exact_vs_euler_demo(weight: float = 800.0, duration_ms: float = 30.0, coarse_dt: float = 1.0,
                        params: LIFParams | None = None) -> EulerDemo:
    """One excitatory spike at ``coarse_dt`` ms, integrated exactly on a 0.1 ms and on a
    ``coarse_dt`` grid, and by forward Euler with ``coarse_dt`` steps."""
    import matplotlib.pyplot as plt

    p = params or LIFParams()
    ratio = int(round(coarse_dt / DT))
    n_fine, n_coarse = int(round(duration_ms / DT)), int(round(duration_ms / coarse_dt))
    fine_ex, coarse_ex = np.zeros((n_fine, 1)), np.zeros((n_coarse, 1))
    fine_ex[ratio - 1, 0] = weight                   # both arrive at coarse_dt
    coarse_ex[0, 0] = weight
    _, v_fine = snn.simulate_lif(p, fine_ex, dt=DT)
    _, v_coarse = snn.simulate_lif(p, coarse_ex, dt=coarse_dt)
    euler = snn.euler_psp(p, weight, n_coarse - 1, dt=coarse_dt)
    on_coarse = v_fine[ratio - 1::ratio, 0]
    fig, ax = plt.subplots()
    ax.plot((np.arange(n_fine) + 1) * DT, v_fine[:, 0], label=f"exact, h = {DT:g} ms")
    ax.plot((np.arange(n_coarse) + 1) * coarse_dt, v_coarse[:, 0], "o",
            label=f"exact, h = {coarse_dt:g} ms")
    ax.plot((np.arange(n_coarse - 1) + 2) * coarse_dt, euler, "x",
            label=f"Euler, h = {coarse_dt:g} ms")
    ax.set(xlabel="t [ms]", ylabel="V_m [mV]",
           title=f"one spike of {weight:g} pA at {coarse_dt:g} ms: exact on two grids, and Euler")
    ax.legend()
    return EulerDemo(fig, v_fine[:, 0], v_coarse[:, 0], euler,
                     float(np.abs(v_coarse[:, 0] - on_coarse).max()),
                     float(np.abs(euler - on_coarse[1:]).max()))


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

    p = replace(params or LIFParams(), I_e=check.real("current_pA", current_pA, unit="pA"))
    r = snn.lif_response(p, EX_TIMES, weight_ex, IN_TIMES, weight_in, duration_ms, dt=DT)
    t, i_ex, i_in, st = r.t, r.i_ex, r.i_in, r.spike_times
    fig, ax = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    ax[0].plot(t, i_ex, color="tab:red", label="excitatory PSCs")
    ax[0].plot(t, i_in, color="tab:blue", label="inhibitory PSCs")
    ax[0].axhline(p.I_e, color="k", ls=":", label=f"I_e = {p.I_e:.0f} pA")
    ax[0].set(ylabel="current [pA]", title="input currents")
    ax[0].legend(fontsize="small", loc="upper right")
    ax[1].plot(t, r.v, color="k")
    ax[1].axhline(p.V_th, color="tab:red", ls="--", lw=1, label="V_th")
    ax[1].vlines(st, p.V_th, p.V_th + 5.0, color="tab:green", label="spikes")
    ax[1].set(xlabel="t [ms]", ylabel="V_m [mV]", title=f"membrane: {st.size} spikes")
    ax[1].legend(fontsize="small", loc="upper right")
    fig.tight_layout()
    return LIFDemo(fig, t, r.v, i_ex, i_in, st, p)


@dataclass(frozen=True)
class FIDemo(snn.FICurve):
    """What :func:`fi_demo` drew: the :class:`snakelab.snn.FICurve` and its figure."""

    figure: object = None


def fi_demo(t_ref: float = 2.0, tau_m: float = 10.0, points: int = 12) -> FIDemo:
    """Plot the f–I curve for a refractory period ``t_ref`` (ms, a multiple of 0.1) and a
    membrane time constant ``tau_m`` (ms); returns the :class:`FIDemo` (figure in ``.figure``)."""
    import matplotlib.pyplot as plt

    p = replace(LIFParams(), t_ref=check.real("t_ref", t_ref, 0.0, 20.0, unit="ms"),
                tau_m=check.real("tau_m", tau_m, 1.0, 100.0, unit="ms"))
    rheobase = snn.rheobase(p)
    currents = np.linspace(0.5 * rheobase, 4.0 * rheobase, check.integer("points", points, lo=3))
    fc = snn.fi_curve(currents, p, dt=DT)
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
    return FIDemo(fc.currents, fc.simulated, fc.analytic, figure=fig)


# -- chapter 7: STDP and R-STDP --------------------------------------------------------------
@dataclass
class EligibilityDemo:
    """What :func:`eligibility_demo` drew: the network's run and the closed-form trace on its
    times, with the largest difference between the two."""

    figure: object
    run: snn.RSTDPRun
    closed_form: np.ndarray
    largest_difference: float


def eligibility_demo(delay_ms: float = 1.0) -> EligibilityDemo:
    """The Fig. 5.3 spikes without reward: the eligibility c of an :class:`RSTDPNetwork` and
    :func:`snakelab.snn.eligibility_trace` with the post spikes shifted by the delay (ms)."""
    import matplotlib.pyplot as plt

    run = snn.rstdp_run(reward=0.0)
    closed = snn.eligibility_trace(run.pre_times, run.post_times + delay_ms, run.t, run.stdp)
    fig, ax = plt.subplots(figsize=(9, 3))
    ax.plot(run.t, run.c, lw=3, alpha=0.5, label="RSTDPNetwork")
    ax.plot(run.t, closed, "k--", lw=1, label="closed form")
    ax.vlines(run.pre_times, -1.2, -1.0, color="tab:red", label="pre")
    ax.vlines(run.post_times, -1.0, -0.8, color="tab:green",
              label=f"post (at the soma; the synapse sees it {delay_ms:g} ms later)")
    ax.set(xlabel="t [ms]", ylabel="c", title="eligibility of three pairings")
    # beside the axes: inside, the legend covered the spike ticks along the bottom
    ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    return EligibilityDemo(fig, run, closed, float(np.abs(run.c - closed).max()))


@dataclass
class RewardDelayDemo:
    """What :func:`reward_delay_demo` drew: the reward times (ms) and the final weight (pA) per
    τ_c (ms)."""

    figure: object
    reward_times: np.ndarray
    final_weights: dict


def reward_delay_demo(reward_times, tau_cs=(200.0, 1000.0),
                      duration_ms: float = 1000.0) -> RewardDelayDemo:
    """The final weight of the Fig. 5.3 run (:func:`snakelab.snn.rstdp_run`) against the time
    of the reward, for a few eligibility time constants."""
    import matplotlib.pyplot as plt

    times = np.asarray(reward_times, dtype=float)
    final = {tc: np.array([snn.rstdp_run(tau_c=tc, reward_time_ms=tr, duration_ms=duration_ms).w[-1]
                           for tr in times]) for tc in tau_cs}
    fig, ax = plt.subplots(figsize=(7, 3.5))
    for tc, w in final.items():
        ax.plot(times, w, "o-", label=f"τ_c = {tc:g} ms")
    ax.axhline(0.0, color="0.5", lw=0.8, ls="--", label="w = 0 (not a bound)")
    ax.set(xlabel="reward time [ms] (pre→post ≈100 and 400 ms, post→pre ≈700 ms)",
           ylabel="final w [pA]", title="the final weight against the time of the reward")
    ax.legend()
    fig.tight_layout()
    return RewardDelayDemo(fig, times, final)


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
    md, mw = snn.measured_window(np.array([-40.0, -20.0, -10.0, -3.0, 3.0, 10.0, 20.0, 40.0]), stdp, lif)
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(d, w, color="tab:blue", label="W(Δt)")
    ax.plot(md, mw, "o", color="tab:orange", label="measured in an RSTDPNetwork")
    ax.axhline(0, color="0.5", lw=0.8)
    ax.axvline(0, color="0.5", lw=0.8)
    ax.set(xlabel="Δt = t_post − t_pre [ms]", ylabel="change of eligibility c",
           title="STDP window: pre before post potentiates")
    ax.legend(fontsize="small")
    return STDPDemo(fig, d, w, md, mw)


@dataclass(frozen=True)
class RSTDPDemo(snn.RSTDPRun):
    """What :func:`rstdp_demo` drew: the :class:`snakelab.snn.RSTDPRun` and its figure."""

    figure: object = None


def rstdp_demo(tau_c: float = 1000.0, tau_n: float = 200.0, reward_time_ms: float = 500.0,
               mode: str = "spikes") -> RSTDPDemo:
    """Fig. 5.3 for the slider values: spikes, reward (dopamine n), eligibility c, weight w."""
    import matplotlib.pyplot as plt

    run = snn.rstdp_run(tau_c, tau_n, reward_time_ms, mode)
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
    return RSTDPDemo(**vars(run), figure=fig)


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

    p = ProximityEncoderParams(a=a, b=b, d_max=d_max)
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
