"""R7b: joint torque at gait transitions of the 3-D modular snake (thesis §7.3, Figs. 7.2–7.3).

Two gaits (rolling and sidewinding, :func:`snakelab.gait.gait3d_preset`) and two switches
each (:func:`snakelab.tasks.transitions_3d`), from the base gait A = 20°, f = 0.375 Hz
(ω = 0.75π rad/s):

- frequency: f 0.375 → 0.75 Hz at A = 20°;
- amplitude: A 20° → 40° at f = 0.375 Hz

(A is the lateral amplitude; the presets set the dorsal one: equal for rolling, half for
sidewinding). Each switch is made by the closed form (:class:`snakelab.control.Gait3DController`,
whose set-points jump) and by the CPG (:class:`snakelab.control.CPG3DController`, which
glides), at switch times spread evenly over one period of the base gait, after two periods of
the base gait (both controllers start on the same wave, so they are identical until the
switch).

Metric, per run: the peak over the second after the switch of the summed absolute actuator
torque Σ_n |τ_n| (the largest over the 2 ms physics sub-steps, ``summed_torque_peak`` of the
record) divided by its peak over the period before the switch (the steady state of the old
gait), :func:`r7b_ratio`. Pass: in each of the four cases the CPG's worst ratio over the
switch times is below the sinusoid's worst, and below :data:`R7B_MAX_RATIO` (1.5).

Every number is measured here; nothing is fitted to the thesis.
"""

from __future__ import annotations

import numpy as np

from snakelab import tasks
from snakelab.analysis import transition_torque_ratio as _ratio
from snakelab.control import CPG3DController, Gait3DController
from snakelab.reproduce import criteria
from snakelab.reproduce.registry import Context, Outcome, experiment, worst_summary

#: R7b's bound on the CPG's worst peak-torque ratio in each case.
R7B_MAX_RATIO = 1.5

def r7b_ratio(record, t_switch: float) -> float:
    """R7b's ratio: peak Σ|τ| in the second after the switch ÷ peak over the base period before.

    :func:`snakelab.analysis.transition_torque_ratio` of the record's ``summed_torque_peak``
    (``joints="sum"``: the sum over the joints is taken at every physics sub-step and peaked
    over them, the total load that thesis §7.3 measures as current); window edges with a
    1e-9 s tolerance, since rows and switch times lie on the same 50 ms grid.
    """
    return _ratio(record.t, record.summed_torque_peak, t_switch, joints="sum",
                  reference=(-tasks.TRANSITION_3D_PERIOD, 0.0), response=(0.0, 1.0),
                  tolerance=1e-9)


def r7b_measure(n_times: int) -> dict:
    """All runs of R7b: per case and controller the ratios and the aligned torque traces."""
    times = tasks.switch_times(n_times)
    out = {}
    for key, (p0, p1) in tasks.transitions_3d().items():
        for label, make in (("CPG", lambda p: CPG3DController(p, start="steady")),
                            ("sinusoid", Gait3DController)):
            ratios, traces = [], []
            for ts in times:
                rec = tasks.switched_run_3d(make(p0), p1, ts)
                ratios.append(r7b_ratio(rec, ts))
                m = rec.t > ts - 1.0 - 1e-9
                traces.append((rec.t[m] - ts, rec.summed_torque_peak[m]))
            n = min(len(tr[0]) for tr in traces)
            out[key + (label,)] = {"ratios": ratios, "t": traces[0][0][:n],
                                   "torque": np.array([tr[1][:n] for tr in traces])}
    return out


def _r7b_ratio_panels(axes, measured: dict) -> None:
    """R7b's comparison, one panel per gait: the ratios per switch time of each switch, the
    sinusoid's worst and the bound :data:`R7B_MAX_RATIO`, from R7b's ``measured`` entries
    ``"<gait> <kind> <CPG|sinusoid> ratios"``."""
    cases = [k[:-len(" CPG ratios")] for k in measured if k.endswith(" CPG ratios")]
    gaits = list(dict.fromkeys(c.split(" ", 1)[0] for c in cases))
    for ax, gait in zip(axes, gaits):
        mine = [c for c in cases if c.split(" ", 1)[0] == gait]
        groups = {c.split(" ", 1)[1]: (measured[f"{c} CPG ratios"],
                                       measured[f"{c} sinusoid ratios"]) for c in mine}
        criteria.ratio_panel(ax, groups, {k: R7B_MAX_RATIO for k in groups},
                             f"CPG's worst < {R7B_MAX_RATIO:g}")
        ax.set_title(f"{gait}: ratios per switch time", fontsize=9)


@experiment("R7b", random=False, title="torque at transitions (3-D)",
            thesis="Figs. 7.2–7.3: CPG transitions of rolling and sidewinding avoid the torque "
                   "peaks of sinusoid switching",
            criterion="rolling and sidewinding, f 0.375→0.75 Hz and A 20°→40°, switch times over "
                      "one period: in each of the 4 cases the CPG's worst ratio (peak Σ|τ| in the "
                      "second after the switch ÷ steady peak over the period before) < the "
                      f"sinusoid's worst, and < {R7B_MAX_RATIO:g}")
def r7b_torque_3d(ctx: Context) -> Outcome:
    import matplotlib.pyplot as plt

    n_times = 4 if ctx.quick else 8
    data = r7b_measure(n_times)
    measured, ok = {}, True
    fig, grid = plt.subplots(2, 3, figsize=(17, 8), gridspec_kw={"width_ratios": [1, 1, 0.6]})
    axes = grid[:, :2]
    for ax, (name, kind) in zip(axes.ravel(), tasks.transitions_3d()):
        worst = {}
        for label, color in (("sinusoid", "tab:red"), ("CPG", "tab:blue")):
            d = data[(name, kind, label)]
            worst[label] = max(d["ratios"])
            measured[f"{name} {kind} {label} ratios"] = d["ratios"]
            measured[f"{name} {kind} worst {label}"] = worst[label]
            mean, lo, hi = d["torque"].mean(0), d["torque"].min(0), d["torque"].max(0)
            ax.fill_between(d["t"], lo, hi, color=color, alpha=0.25, lw=0)
            ax.plot(d["t"], mean, color=color, lw=1.2, label=f"{label} (mean, band: min–max)")
        case_ok = worst["CPG"] < worst["sinusoid"] and worst["CPG"] < R7B_MAX_RATIO
        ok &= case_ok
        ax.axvline(0.0, color="k", lw=0.6, ls=":")
        ax.set(title=f"{name}, {kind} switch: worst ratio CPG {worst['CPG']:.2f}, "
                     f"sinusoid {worst['sinusoid']:.2f}", ylabel="peak Σ|τ| per step [N·m]")
        ax.legend(fontsize=8, loc="upper left")
    for ax in axes[-1]:
        ax.set_xlabel("time since the switch [s]")
    for ax in axes.ravel()[1:]:
        ax.sharex(axes[0, 0])
    _r7b_ratio_panels(grid[:, 2], measured)
    fig.suptitle(f"3-D snake: summed actuator torque around the switch ({n_times} switch times "
                 f"over one period)\nBoth controllers run the same gait before the switch, so "
                 f"their bands coincide there")
    fig.tight_layout()
    return Outcome(measured=measured, passed=bool(ok), figure=fig, summary=worst_summary(measured),
                   note=f"Snake3D, 13 joints, 4.66 N·m / 4.03 rad/s servos, 50 ms control step; "
                        f"base A = 20°, f = 0.375 Hz; switches after two base periods, "
                        f"{n_times} switch times over one period; CPG: two gradient chains, "
                        f"μ = 5 /s, a = 10 /s, started on the base wave.")
