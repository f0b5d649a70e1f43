"""Figures behind the interactive demos of course chapters 6, 7 and 8 (part 2): spiking neurons,
R-STDP, the sensor encoders (thesis ch. 5).

Like :mod:`snakelab.widgets`, every ``*_demo`` function takes the plain numbers of a notebook's
sliders, runs what it needs from :mod:`snakelab.snn` and :mod:`snakelab.coding` through their
public API, draws one matplotlib figure and returns it together with the numbers it shows, so
that tests can check the numbers and the notebook cell stays a thin ``ipywidgets.interact``
wrapper. The numbers themselves are computed in :mod:`snakelab.snn`; this module only draws.

Chapter 6, the LIF neuron with alpha-shaped PSCs (§5.1, eqs. 5.2–5.3, NEST ``iaf_psc_alpha``):

- :func:`lif_demo` a neuron under a constant current plus excitatory and inhibitory input
  spikes (membrane trace, currents, spikes; :func:`snakelab.snn.lif_response`);
- :func:`fi_demo` the firing rate under constant current measured on the 0.1 ms grid
  (:func:`snakelab.snn.fi_curve`) against the analytic rate :func:`snakelab.snn.lif_rate`.

Chapter 7, STDP and R-STDP (§5.2, eqs. 5.4–5.8, NEST ``stdp_dopamine_synapse``):

- :func:`stdp_demo` the STDP window (Fig. 5.1) with points measured in a network
  (:func:`snakelab.snn.measured_window`);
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

__all__ = ["DT", "LIFDemo", "lif_demo", "FIDemo", "fi_demo", "STDPDemo", "stdp_demo",
           "RSTDPDemo", "rstdp_demo", "ProximityDemo", "proximity_demo"]

#: Resolution of the spiking layer, ms (Table A.2).
DT = 0.1

# -- chapter 6: the LIF neuron ---------------------------------------------------------------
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
