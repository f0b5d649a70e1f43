"""R7b: joint torque at gait transitions of the 3-D modular snake (thesis §7.3, Figs. 7.2–7.3).

Two gaits (rolling and sidewinding, :func:`snakelab.gait.gait3d_preset`) and two switches
each, from the base gait A = 20°, f = 0.375 Hz (ω = 0.75π rad/s):

- frequency: f 0.375 → 0.75 Hz at A = 20°;
- amplitude: A 20° → 40° at f = 0.375 Hz

(A is the lateral amplitude; the presets set the dorsal one: equal for rolling, half for
sidewinding). Each switch is made by the closed form (:class:`snakelab.sim3d.Gait3DController`,
whose set-points jump) and by the CPG (:class:`snakelab.control.CPG3DController`, which
glides), at switch times spread evenly over one period of the base gait, after two periods of
the base gait (both controllers start on the same wave, so they are identical until the
switch).

Metric, per run: the peak over the second after the switch of the summed absolute actuator
torque Σ_n |τ_n| (the largest over the 2 ms physics sub-steps, ``summed_torque_peak`` of the
record) divided by its peak over the period before the switch (the steady state of the old
gait). Pass: in each of the four cases the CPG's worst ratio over the switch times is below
the sinusoid's worst, and below 1.5.

Every number is measured here; nothing is fitted to the thesis.
"""

from __future__ import annotations

import math

import numpy as np

from snakelab.control.cpg3d_controller import CPG3DController
from snakelab.control.schedule import switch_at
from snakelab.gait import Gait3DParams, gait3d_preset
from snakelab.reproduce.registry import Context, Outcome, experiment
from snakelab.sim3d import Gait3DController, ModularSnakeParams, Snake3D, Snake3DRecord

R7B_AMPLITUDE = math.radians(20.0)
R7B_FREQUENCY = 0.75 * math.pi                  # rad/s, 0.375 Hz
R7B_PERIOD = 2.0 * math.pi / R7B_FREQUENCY      # s, 2.667
R7B_GAITS = ("rolling", "sidewinding")


def r7b_cases() -> dict[tuple[str, str], tuple[Gait3DParams, Gait3DParams]]:
    """``{(gait, switch): (before, after)}`` for the four cases of R7b."""
    out = {}
    for name in R7B_GAITS:
        base = gait3d_preset(name, amplitude=R7B_AMPLITUDE, frequency=R7B_FREQUENCY)
        out[(name, "frequency")] = (base, gait3d_preset(name, amplitude=R7B_AMPLITUDE,
                                                        frequency=2.0 * R7B_FREQUENCY))
        out[(name, "amplitude")] = (base, gait3d_preset(name, amplitude=2.0 * R7B_AMPLITUDE,
                                                        frequency=R7B_FREQUENCY))
    return out


def switch_times(n: int, first: float = 2.0 * R7B_PERIOD, period: float = R7B_PERIOD,
                 control_dt: float = ModularSnakeParams().control_dt) -> list[float]:
    """``n`` switch times spread evenly over one period from ``first``, on the control grid (s)."""
    return [round((first + k * period / n) / control_dt) * control_dt for k in range(n)]


def switched_run_3d(controller, p1: Gait3DParams, t_switch: float, after: float = 1.0,
                    snake: ModularSnakeParams | None = None) -> Snake3DRecord:
    """Run ``controller`` on a fresh robot, assigning ``controller.params = p1`` at ``t_switch``.

    The switch takes effect in the first control step that starts at or after ``t_switch``;
    the run ends ``after`` seconds (plus one control step) after it.
    """
    sim = Snake3D(snake if snake is not None else ModularSnakeParams())
    return sim.run(switch_at(controller, p1, t_switch), t_switch + after + sim.params.control_dt)


def transition_torque_ratio(record: Snake3DRecord, t_switch: float,
                            before: float = R7B_PERIOD, after: float = 1.0) -> float:
    """Peak Σ|τ| over (t_switch, t_switch + after] ÷ peak over (t_switch − before, t_switch].

    Each record row describes the control step that ends at its time, so the first step under
    the new command is the first row after ``t_switch``.

    Raises:
        ValueError: the record does not cover both windows.
    """
    t, s = record.t, record.summed_torque_peak
    eps = 1e-9
    pre = (t > t_switch - before + eps) & (t <= t_switch + eps)
    post = (t > t_switch + eps) & (t <= t_switch + after + eps)
    if t.size == 0 or t[0] > t_switch - before + 0.1 or t[-1] < t_switch + after - eps:
        raise ValueError(f"the record ({t[0] if t.size else 0:.3g}–{t[-1] if t.size else 0:.3g} s) "
                         f"must cover {t_switch - before:.3g}–{t_switch + after:.3g} s")
    return float(s[post].max() / s[pre].max())


def r7b_measure(n_times: int) -> dict:
    """All runs of R7b: per case and controller the ratios and the aligned torque traces."""
    times = switch_times(n_times)
    out = {}
    for key, (p0, p1) in r7b_cases().items():
        for label, make in (("CPG", lambda p: CPG3DController(p, start="steady")),
                            ("sinusoid", Gait3DController)):
            ratios, traces = [], []
            for ts in times:
                rec = switched_run_3d(make(p0), p1, ts)
                ratios.append(transition_torque_ratio(rec, ts))
                m = rec.t > ts - 1.0 - 1e-9
                traces.append((rec.t[m] - ts, rec.summed_torque_peak[m]))
            n = min(len(tr[0]) for tr in traces)
            out[key + (label,)] = {"ratios": ratios, "t": traces[0][0][:n],
                                   "torque": np.array([tr[1][:n] for tr in traces])}
    return out


@experiment("R7b", title="torque at transitions (3-D)",
            thesis="Figs. 7.2–7.3: CPG transitions of rolling and sidewinding avoid the torque "
                   "peaks of sinusoid switching",
            criterion="rolling and sidewinding, f 0.375→0.75 Hz and A 20°→40°, switch times over "
                      "one period: in each of the 4 cases the CPG's worst ratio (peak Σ|τ| in the "
                      "second after the switch ÷ steady peak over the period before) < the "
                      "sinusoid's worst, and < 1.5")
def r7b_torque_3d(ctx: Context) -> Outcome:
    import matplotlib.pyplot as plt

    n_times = 4 if ctx.quick else 8
    data = r7b_measure(n_times)
    measured, ok = {}, True
    fig, axes = plt.subplots(2, 2, figsize=(13, 8), sharex=True)
    for ax, (name, kind) in zip(axes.ravel(), r7b_cases()):
        worst = {}
        for label, color in (("sinusoid", "tab:red"), ("CPG", "tab:blue")):
            d = data[(name, kind, label)]
            worst[label] = max(d["ratios"])
            measured[f"{name} {kind} {label} ratios"] = d["ratios"]
            measured[f"{name} {kind} worst {label}"] = worst[label]
            mean, lo, hi = d["torque"].mean(0), d["torque"].min(0), d["torque"].max(0)
            ax.fill_between(d["t"], lo, hi, color=color, alpha=0.25, lw=0)
            ax.plot(d["t"], mean, color=color, lw=1.2, label=f"{label} (mean, band: min–max)")
        case_ok = worst["CPG"] < worst["sinusoid"] and worst["CPG"] < 1.5
        ok &= case_ok
        ax.axvline(0.0, color="k", lw=0.6, ls=":")
        ax.set(title=f"{name}, {kind} switch: worst ratio CPG {worst['CPG']:.2f}, "
                     f"sinusoid {worst['sinusoid']:.2f}", ylabel="peak Σ|τ| per step [N·m]")
        ax.legend(fontsize=8, loc="upper left")
    for ax in axes[-1]:
        ax.set_xlabel("time since the switch [s]")
    fig.suptitle(f"3-D snake: summed actuator torque around the switch ({n_times} switch times "
                 f"over one period)\nBoth controllers run the same gait before the switch, so "
                 f"their bands coincide there")
    fig.tight_layout()
    return Outcome(measured=measured, passed=bool(ok), figure=fig,
                   note=f"Snake3D, 13 joints, 4.66 N·m / 4.03 rad/s servos, 50 ms control step; "
                        f"base A = 20°, f = 0.375 Hz; switches after two base periods, "
                        f"{n_times} switch times over one period; CPG: two gradient chains, "
                        f"μ = 5 /s, a = 10 /s, started on the base wave.")
