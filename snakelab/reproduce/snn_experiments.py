"""R8–R9: the spiking layer against NEST and the proximity encoder (thesis ch. 5, Fig. 5.5).

R8 feeds identical seeded random spike trains to snakelab and to NEST 3 (single
``iaf_psc_alpha`` neuron under excitatory + inhibitory input; the 64 → 2 R-STDP tracking
network with the thesis's parameters and a reward written every 50 ms step) and reports the
largest differences. It is skipped (passed = None) where NEST is not installed.

R9 sweeps the proximity encoder's input x from 0 to 1 and counts spikes per 50 ms window.
"""

from __future__ import annotations

import numpy as np

from snakelab.coding import ProximityEncoder
from snakelab.coding import ProximityEncoderParams as ProximityParams
from snakelab.reproduce import criteria
from snakelab.reproduce.registry import Context, Outcome, experiment
from snakelab.snn import LIFParams, RSTDPNetwork, poisson_counts, simulate_lif

#: Acceptance tolerances against NEST (docs/conventions.md#nest).
V_TOL_MV = 1e-6
W_TOL_REL = 1e-6
#: R9: spikes per 50 ms window the encoder must give at x = 0 and at x = 1 (Fig. 5.5).
R9_SPIKES_AT_0 = 1
R9_SPIKES_AT_1 = 11


def _lif_case(nest, rng, n_steps: int):
    from snakelab.snn.nest_backend import _quiet
    p = LIFParams()
    ex_k = np.sort(rng.choice(np.arange(1, n_steps - 20), n_steps // 10, replace=False))
    in_k = np.sort(rng.choice(np.arange(1, n_steps - 20), n_steps // 40, replace=False))
    ex_w = rng.uniform(100.0, 1500.0, ex_k.size)
    in_w = -rng.uniform(100.0, 1500.0, in_k.size)
    nest.ResetKernel()
    _quiet(nest)
    nest.resolution = 0.1
    n = nest.Create("iaf_psc_alpha", params=p.nest_dict())
    ge = nest.Create("spike_generator", params={"spike_times": (ex_k * 0.1).round(1).tolist(),
                                                "spike_weights": ex_w.tolist()})
    gi = nest.Create("spike_generator", params={"spike_times": (in_k * 0.1).round(1).tolist(),
                                                "spike_weights": in_w.tolist()})
    nest.Connect(ge, n, syn_spec={"delay": 1.0})
    nest.Connect(gi, n, syn_spec={"delay": 1.0})
    mm = nest.Create("multimeter", params={"record_from": ["V_m"], "interval": 0.1})
    sr = nest.Create("spike_recorder")
    nest.Connect(mm, n)
    nest.Connect(n, sr)
    nest.Simulate(n_steps * 0.1)
    ev = mm.get("events")
    ex = np.zeros((n_steps, 1))
    inh = np.zeros((n_steps, 1))
    ex[ex_k + 9, 0] = ex_w
    inh[in_k + 9, 0] = in_w
    spikes, v = simulate_lif(p, ex, inh)
    t_ours = (np.nonzero(spikes[:, 0])[0] + 1) * 0.1
    t_nest = np.asarray(sr.get("events")["times"])
    k = np.round(np.asarray(ev["times"]) / 0.1).astype(int) - 1
    same = t_ours.size == t_nest.size and bool(np.allclose(t_ours, t_nest, atol=1e-9, rtol=0))
    dv = float(np.max(np.abs(v[k, 0] - np.asarray(ev["V_m"]))))
    return same, dv, t_nest.size, (np.asarray(ev["times"]), np.asarray(ev["V_m"]), v[k, 0])


def _network_case(rng, n_win: int):
    from snakelab.snn.nest_backend import NestRSTDPNetwork
    rates = rng.uniform(0.0, 300.0, (n_win, 64))
    counts = np.concatenate([poisson_counts(rates[k], 500, 0.1, rng) for k in range(n_win)])
    counts[:11] = 0
    rewards = rng.uniform(-1.0, 1.0, n_win)
    seed = int(rng.integers(1 << 31))
    ours = RSTDPNetwork(rng=np.random.default_rng(seed))
    ref = NestRSTDPNetwork(rng=np.random.default_rng(seed))
    ref.schedule_trains(counts)
    count_mismatch, worst, w_ours, w_nest, rel_dw = 0, 0.0, [], [], []
    for k in range(n_win):
        r = np.array([-rewards[k], rewards[k]])
        a = ours.step_spikes(counts[500 * k:500 * (k + 1)], r)
        b = ref.simulate(500, r).sum(axis=0)
        count_mismatch += int(np.any(a != b))
        wn = ref.weights
        rel_dw.append(float(np.max(np.abs(ours.weights - wn) / np.abs(wn))))
        worst = max(worst, rel_dw[-1])
        w_ours.append(ours.weights[:, 0].mean())
        w_nest.append(wn[:, 0].mean())
    return count_mismatch, worst, np.array(w_ours), np.array(w_nest), np.array(rel_dw)


def _r8_difference_panels(ax_v, ax_w, tv, dv, rel_dw, floor: float = 1e-18) -> None:
    """R8's differences against NEST on log scales, under their tolerances :data:`V_TOL_MV`
    (|ΔV| per sample) and :data:`W_TOL_REL` (largest relative Δw per control step)."""
    dv = np.asarray(dv, dtype=float)
    rel_dw = np.asarray(rel_dw, dtype=float)
    ax_v.semilogy(tv, np.maximum(dv, floor), lw=0.6, color="C0", label="|ΔV|")
    criteria.hline(ax_v, V_TOL_MV, f"|ΔV| < {criteria.number(V_TOL_MV)} mV")
    ax_v.set(xlabel="t [ms]", ylabel=f"|V_snakelab − V_NEST| [mV] (0 at {floor:g})",
             ylim=(floor / 10, 1.0), title="membrane potential difference")
    ax_v.legend(loc="upper right", fontsize=8)
    steps = np.arange(1, rel_dw.size + 1)
    ax_w.semilogy(steps, np.maximum(rel_dw, floor), "o-", ms=3, lw=0.6, color="C1",
                  label="largest relative |Δw|")
    criteria.hline(ax_w, W_TOL_REL, f"relative |Δw| < {criteria.number(W_TOL_REL)}")
    ax_w.set(xlabel="control step (50 ms)", ylabel=f"relative |Δw| (0 at {floor:g})",
             ylim=(floor / 10, 1.0), title="R-STDP weight difference")
    ax_w.legend(loc="upper right", fontsize=8)


@experiment("R8", random=True, title="LIF and R-STDP identical to NEST",
            thesis="ch. 5: iaf_psc_alpha and stdp_dopamine_synapse in NEST",
            criterion=f"identical spike times and counts; |ΔV| < {criteria.number(V_TOL_MV)} mV; "
                      f"weights within {criteria.number(W_TOL_REL)} relative")
def r8_nest_identity(ctx: Context) -> Outcome:
    from snakelab.snn.nest_backend import import_nest

    try:
        nest = import_nest()
    except ImportError:
        return Outcome(measured={}, passed=None, note="skipped: NEST (pip install nest-simulator) is not installed")
    import matplotlib.pyplot as plt
    rng = ctx.rng(8)
    same, dv, n_spikes, (tv, v_nest, v_ours) = _lif_case(nest, rng, 2000 if ctx.quick else 10000)
    mismatch, worst, w_ours, w_nest, rel_dw = _network_case(rng, 20 if ctx.quick else 100)
    measured = {"lif_spike_times_identical": same, "lif_output_spikes": n_spikes, "lif_max_dv_mV": dv,
                "network_steps": int(w_ours.size), "network_count_mismatches": mismatch,
                "network_max_rel_dw": worst}
    passed = bool(same and dv < V_TOL_MV and mismatch == 0 and worst < W_TOL_REL)
    fig, ((ax1, ax2), (ax3, ax4)) = plt.subplots(2, 2, figsize=(11, 7.2))
    ax1.plot(tv, v_nest, lw=2.5, color="0.7", label="NEST")
    ax1.plot(tv, v_ours, lw=0.8, color="C0", label="snakelab")
    ax1.set(xlabel="t [ms]", ylabel="V_m [mV]", title=f"iaf_psc_alpha, max |ΔV| = {dv:.1e} mV")
    ax1.set_xlim(0, min(tv[-1], 100.0))
    ax1.legend(loc="lower right")
    steps = np.arange(1, w_ours.size + 1)
    ax2.plot(steps, w_nest, lw=2.5, color="0.7", label="NEST")
    ax2.plot(steps, w_ours, lw=0.8, color="C1", label="snakelab")
    ax2.set(xlabel="control step (50 ms)", ylabel="mean weight onto left output [pA]",
            title=f"R-STDP 64→2, max rel. Δw = {worst:.1e}")
    ax2.legend()
    _r8_difference_panels(ax3, ax4, tv, np.abs(v_ours - v_nest), rel_dw)
    ax3.set_xlim(ax1.get_xlim())
    fig.tight_layout()
    summary = (("identical" if measured["lif_spike_times_identical"] else "different")
               + f" LIF spike times, max ΔV {measured['lif_max_dv_mV']:.1e} mV; "
               f"{measured['network_count_mismatches']} spike-count mismatches in "
               f"{measured['network_steps']} network steps, max relative Δw "
               f"{measured['network_max_rel_dw']:.1e}")
    return Outcome(measured=measured, passed=passed, figure=fig, summary=summary,
                   note=f"{n_spikes} output spikes in the LIF case; {w_ours.size} network steps")


def _r9_criterion(ax) -> None:
    """R9's required end points of the staircase, :data:`R9_SPIKES_AT_0` and
    :data:`R9_SPIKES_AT_1`, with the rest monotone between them."""
    ax.plot([0.0, 1.0], [R9_SPIKES_AT_0, R9_SPIKES_AT_1], "o", ms=9, mfc="none", color="k",
            label=criteria.label(f"{R9_SPIKES_AT_0} at x = 0, {R9_SPIKES_AT_1} at x = 1, "
                                 f"monotone between"))
    ax.legend(fontsize=8, loc="upper left")


@experiment("R9", random=False, title="Proximity IF encoder staircase",
            thesis="Fig. 5.5: 1 spike at x = 0 to 11 spikes at x = 1 per 50 ms (a = 0.2, b = 0.025)",
            criterion=f"exactly {R9_SPIKES_AT_0} spike at x = 0, {R9_SPIKES_AT_1} at x = 1, "
                      f"monotone in between")
def r9_proximity_encoder(ctx: Context) -> Outcome:
    import matplotlib.pyplot as plt
    params = ProximityParams(a=0.2, b=0.025)
    xs = np.linspace(0.0, 1.0, 101 if ctx.quick else 1001)
    d = np.maximum(params.d_max * (1.0 - xs), 1e-9)            # a reading of exactly 0 is invalid
    enc = ProximityEncoder(xs.size, params)
    counts = enc.encode(d).sum(axis=0)
    monotone = bool(np.all(np.diff(counts) >= 0))
    passed = bool(counts[0] == R9_SPIKES_AT_0 and counts[-1] == R9_SPIKES_AT_1 and monotone)
    fig, ax = plt.subplots(figsize=(6, 3.8))
    ax.step(xs, counts, where="post", label="measured")
    _r9_criterion(ax)
    ax.set(xlabel="normalised proximity x = 1 − d/d_max", ylabel="spikes per 50 ms",
           title="proximity → IF encoder (a = 0.2, b = 0.025)", yticks=range(0, 12))
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return Outcome(measured={"spikes_at_x0": int(counts[0]), "spikes_at_x1": int(counts[-1]),
                             "monotone": monotone, "distinct_levels": int(np.unique(counts).size)},
                   passed=passed, figure=fig,
                   summary=f"{int(counts[0])} spike(s) at x = 0, {int(counts[-1])} at x = 1, "
                           f"{int(np.unique(counts).size)} levels, "
                           + ("monotone" if monotone else "not monotone"))
