"""R4–R7a: the gradient-system CPG, its peers and smooth gait transitions (thesis ch. 4).

- R4 (Fig. 4.2/4.3): convergence of the phase differences to Θ̃ for several μ, and the
  multi-change run of Fig. 4.2;
- R5 (Fig. 4.4): operations and scalar time per RK4 step of the four 3-oscillator models;
- R6 (Figs. 4.5–4.7): set-points of the closed-form ("sinusoid") switch against the CPG;
- R7a (Figs. 4.9–4.12): joint torques of the planar snake at start-up, acceleration, body-shape
  change and steering, CPG against sinusoid.

Every number is measured here; nothing is fitted to the thesis.
"""

from __future__ import annotations

import math

import numpy as np

from snakelab import tasks
from snakelab.analysis import transition_torque_ratio
from snakelab.control import SlitheringController
from snakelab.control.cpg_controller import CPGController
from snakelab.cpg.convergence import CONVERGENCE_FRACTION
from snakelab.cpg.convergence import convergence_run  # noqa: F401  (R4; also re-exported)
from snakelab.cpg import (MODELS, CPGCommand, GradientCPG, GradientCPGParams, convergence_time,
                          convergence_tolerance)
from snakelab.cpg.scalar import count_operations, time_ratios
from snakelab.reproduce import criteria
from snakelab.reproduce.registry import Context, Outcome, experiment, worst_summary

DT = 0.005
#: R4's bound on the final |Θ − Θ̃| of every run, rad.
R4_MAX_PHASE_ERROR = 1e-6
#: R5: the gradient CPG must cost less than each peer (ratio above this); the thesis claims 3×.
R5_MIN_RATIO = 1.0
R5_THESIS_RATIO = 3.0
#: R6: some ω switch of the sinusoid jumps by at least this (deg); the CPG's largest step per
#: 5 ms stays below this multiple of its largest steady-state step.
R6_MIN_SINUSOID_JUMP_DEG = 30.0
R6_MAX_CPG_STEP_RATIO = 2.0
#: R7a's bound on the CPG's worst peak-torque ratio at a transition between moving gaits.
R7A_MAX_RATIO = 1.5

# --------------------------------------------------------------------------------------------
def fig42_run(duration: float = 40.0):
    """The multi-change run of Fig. 4.2 (4 oscillators); returns the trace."""
    cmd = CPGCommand(frequency=2 * math.pi, phase_lag=0.0, amplitude=math.radians(20), bias=0.0)
    cpg = GradientCPG(4, cmd, start="steady")

    def schedule(t, c):
        changes = {}
        if t >= 10.0:
            changes.update(phase_lag=math.pi, frequency=math.pi)
        changes["bias"] = math.radians(15.0) * min(max((t - 10.0) / 10.0, 0.0), 1.0)
        if t >= 30.0:
            changes["amplitude"] = math.radians(30)
        c.set_command(**changes)

    return cpg.run(np.arange(0.0, duration + DT / 2, DT), schedule=schedule)


def _r4_times_panel(ax, mus, times) -> None:
    """R4's convergence time against μ: the median, and every trial, grey where it strictly
    falls with μ (the criterion) and red where it does not."""
    ax.plot(mus, np.median(times, axis=0), "o-", label="median")
    falls = np.all(np.diff(times, axis=1) < 0, axis=1)
    for k, (row, ok) in enumerate(zip(times, falls)):
        first_ok = ok and not falls[:k].any()
        first_bad = not ok and falls[:k].all()
        ax.plot(mus, row, color="0.7" if ok else "tab:red", lw=0.6 if ok else 1.2,
                label=(criteria.label("every trial strictly falls with μ") if first_ok else
                       "a trial that does not fall" if first_bad else None))
    ax.set(xscale="log", yscale="log", xlabel="μ [1/s]", ylabel="convergence time [s]",
           title=f"convergence time vs μ ({int(falls.sum())} of {len(falls)} trials fall)")
    ax.legend(fontsize=8)


def _r4_error_panel(ax, errors, floor: float = 1e-18) -> None:
    """R4's final |Θ − Θ̃| of every run on a log scale, under :data:`R4_MAX_PHASE_ERROR`."""
    errors = np.asarray(errors, dtype=float)
    ax.semilogy(np.arange(1, errors.size + 1), np.maximum(errors, floor), "o", ms=3,
                label="runs")
    criteria.hline(ax, R4_MAX_PHASE_ERROR, f"every run < {criteria.number(R4_MAX_PHASE_ERROR)} rad")
    ax.set(xlabel="run", ylabel=f"final max |Θ − Θ̃| [rad] (0 drawn at {floor:g})",
           title="final phase error of every run", ylim=(floor / 10, 1.0))
    ax.legend(fontsize=8)


#: R4's coupling strengths (1/s) and the length of each run (s).
R4_MUS = (0.5, 1.0, 2.0, 4.0, 8.0)
R4_DURATION = 40.0


def _r4_draws(ctx: Context) -> tuple[list, list]:
    """R4's random numbers, in the order they are drawn from ``ctx.rng(4)``: the initial phases
    of every trial, then (Θ̃, μ, initial phases) of every run with random Θ̃ and μ."""
    rng = ctx.rng(4)
    trials = 4 if ctx.quick else 20
    phases = [tuple(rng.uniform(-math.pi, math.pi, 3)) for _ in range(trials)]
    free = []
    for _ in range(trials):
        theta = tuple(rng.uniform(-math.pi, math.pi, 2))
        mu = float(rng.uniform(0.5, 10.0))
        free.append((theta, mu, tuple(rng.uniform(-math.pi, math.pi, 3))))
    return phases, free


def _r4_run(mu: float, phases: tuple, theta: tuple):
    """R4's part: one convergence run (:func:`~snakelab.cpg.convergence.convergence_run`)."""
    return convergence_run(mu, np.array(phases), theta, R4_DURATION)


def _r4_parts(ctx: Context) -> list:
    phases, free = _r4_draws(ctx)
    return ([(_r4_run, (mu, ph, (0.0, 0.0))) for ph in phases for mu in R4_MUS]
            + [(_r4_run, (mu, ph, theta)) for theta, mu, ph in free])


@experiment("R4", random=True, title="CPG convergence", parts=_r4_parts,
            thesis="Fig. 4.2/4.3: phase differences converge to Θ̃; convergence faster with larger μ",
            criterion=f"every run ends with |Θ − Θ̃| < {criteria.number(R4_MAX_PHASE_ERROR)} rad "
                      f"(random Θ̃ and μ too); convergence time (thesis eq. 4.17: mean |x_i − x_{{i+1}}| below "
                      f"{100 * CONVERGENCE_FRACTION:g} % of the amplitude) strictly decreases "
                      f"with μ in every trial")
def r4_convergence(ctx: Context) -> Outcome:
    import matplotlib.pyplot as plt

    mus = list(R4_MUS)
    initial, free = _r4_draws(ctx)
    trials = len(initial)
    times = np.zeros((trials, len(mus)))
    errs = []
    traces = {}
    for k, phases in enumerate(initial):
        for j, mu in enumerate(mus):
            tr, tc, err = ctx.part(_r4_run, mu, phases, (0.0, 0.0))
            times[k, j] = tc
            errs.append(err)
            if k == 0:
                traces[mu] = tr
    # random Θ̃ and random μ
    for theta, mu, phases in free:
        errs.append(ctx.part(_r4_run, mu, phases, theta)[2])
    monotone = bool(np.all(np.diff(times, axis=1) < 0))
    converged = bool(np.all(np.isfinite(times)) and max(errs) < R4_MAX_PHASE_ERROR)
    fig42 = fig42_run()
    steps = np.abs(np.diff(fig42.output, axis=0))
    passed = monotone and converged

    fig, axes = plt.subplots(1, 4, figsize=(20, 4))
    ax = axes[0]
    for mu, tr in traces.items():
        ax.semilogy(tr.t, np.maximum(convergence_tolerance(tr.output), 1e-8) / math.radians(20),
                    label=f"μ = {mu:g}")
    criteria.hline(ax, CONVERGENCE_FRACTION, f"converged below {100 * CONVERGENCE_FRACTION:g} % "
                   f"(eq. 4.17)", lw=0.8)
    ax.set(xlabel="t [s]", ylabel="tolerance (4.17) / amplitude", ylim=(1e-5, 2),
           title="synchronisation of 3 oscillators (trial 1)")
    ax.legend(fontsize=8)
    _r4_times_panel(axes[1], mus, times)
    _r4_error_panel(axes[3], errs)
    ax = axes[2]
    ax.plot(fig42.t, np.degrees(fig42.output))
    ax.set(xlabel="t [s]", ylabel="x_i [°]", title="Fig. 4.2: Θ̃ 0→π, ω 2π→π @10 s, C ramp 10–20 s, A 20→30° @30 s")
    fig.tight_layout()
    return Outcome(
        measured={"mu": mus, "median_convergence_time_s": np.median(times, axis=0),
                  "max_final_phase_error_rad": max(errs), "monotone_in_every_trial": monotone,
                  "fig42_max_change_per_step_deg": float(np.degrees(steps.max()))},
        passed=passed, figure=fig,
        note=f"{trials} trials of random initial phases (and {trials} of random Θ̃ and μ); RK4 at 5 ms.",
        summary="median " + ", ".join(f"{t:.2g}" for t in np.median(times, axis=0)) + " s for μ = "
                + ", ".join(f"{m:g}" for m in mus) + " /s")


# --------------------------------------------------------------------------------------------
def _r5_cost_lines(ax, gradient_cost: float) -> None:
    """R5's lines on a cost-per-step bar chart: the gradient's own cost times
    :data:`R5_MIN_RATIO` (each peer must lie above it) and times :data:`R5_THESIS_RATIO`
    (the thesis's claim, reported, not judged)."""
    criteria.hline(ax, R5_MIN_RATIO * gradient_cost,
                   f"each peer > {R5_MIN_RATIO:g}× the gradient's cost")
    ax.axhline(R5_THESIS_RATIO * gradient_cost, color="tab:red", ls=":", lw=1.0,
               label=f"thesis: ≥ {R5_THESIS_RATIO:g}× the gradient's (reported)")
    ax.set_ylim(0, max(ax.get_ylim()[1], 1.08 * R5_THESIS_RATIO * gradient_cost))
    ax.legend(fontsize=8, loc="upper left")


@experiment("R5", random=False, title="CPG cost per step",
            thesis="Fig. 4.4: gradient CPG ≥ 3× cheaper per RK4 step than Kuramoto, Hopf, Van der Pol",
            criterion="gradient cheaper than each peer in operations per RK4 step and in scalar time "
                      f"per step (3-oscillator chains, 5 ms; time: the median of paired rounds); "
                      f"ratios reported against the "
                      f"thesis's {R5_THESIS_RATIO:g}×")
def r5_cost(ctx: Context) -> Outcome:
    import matplotlib.pyplot as plt

    cmd = CPGCommand(frequency=2 * math.pi, phase_lag=2 * math.pi / 3, amplitude=math.radians(30))
    models = {name: cls(3, cmd) for name, cls in MODELS.items()}
    ops = {name: count_operations(m, DT) for name, m in models.items()}
    # paired rounds (the median of per-round ratios): the best round of each model, taken
    # separately, flipped the verdict from run to run on a loaded machine
    timing = time_ratios(models, "gradient", steps=100, rounds=300 if ctx.quick else 1000, dt=DT)
    secs = timing.seconds
    op_ratio = {k: ops[k].total / ops["gradient"].total for k in models}
    t_ratio = timing.ratio
    peers = [k for k in models if k != "gradient"]
    passed = all(op_ratio[k] > R5_MIN_RATIO and t_ratio[k] > R5_MIN_RATIO for k in peers)

    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    names = list(models)
    axes[0].bar(names, [ops[k].arithmetic for k in names], label="+ − × ÷")
    axes[0].bar(names, [ops[k].trig for k in names], bottom=[ops[k].arithmetic for k in names],
                label="sin/cos")
    axes[0].set(ylabel="operations per RK4 step", title="counted from the right-hand sides")
    _r5_cost_lines(axes[0], ops["gradient"].total)
    axes[1].bar(names, [secs[k] * 1e6 for k in names])
    axes[1].set(ylabel="µs per step (pure Python)",
                title=f"scalar implementation, median of {timing.rounds} paired rounds")
    _r5_cost_lines(axes[1], secs["gradient"] * 1e6)
    fig.tight_layout()
    return Outcome(
        measured={"ops_total": {k: ops[k].total for k in names},
                  "ops_trig": {k: ops[k].trig for k in names},
                  "us_per_step": {k: secs[k] * 1e6 for k in names},
                  "op_ratio_to_gradient": op_ratio, "time_ratio_to_gradient": t_ratio,
                  "time_ratio_quartiles": {k: list(v) for k, v in timing.quartiles.items()},
                  "timing_rounds": timing.rounds, "timing_steps_per_round": timing.steps,
                  "thesis_claim_3x_met": all(op_ratio[k] >= R5_THESIS_RATIO
                                             and t_ratio[k] >= R5_THESIS_RATIO for k in peers)},
        passed=passed, figure=fig,
        note=f"Ratios measured here are far below the thesis's ≥ {R5_THESIS_RATIO:g}×: "
             + ", ".join(
            f"{k} {op_ratio[k]:.2f}× ops / {t_ratio[k]:.3f}× time (rounds "
            f"{timing.quartiles[k][0]:.3f}–{timing.quartiles[k][1]:.3f}, quartiles)" for k in peers)
             + f"; times: the median over {timing.rounds} rounds of {timing.steps} steps of each "
               "model, each divided by the gradient's of the same round",
        summary="operations ÷ gradient: " + ", ".join(f"{k} {op_ratio[k]:.2f}×" for k in peers)
                + "; time ÷ gradient: " + ", ".join(f"{k} {t_ratio[k]:.3f}×" for k in peers))


# --------------------------------------------------------------------------------------------
R6_SWITCHES = {
    "frequency": (tasks.SWITCH_BASE_GAIT.with_(temporal_frequency=2 * math.pi),
                  [14.0, 14.5, 15.0, 15.5]),
    "amplitude": (tasks.SWITCH_BASE_GAIT.with_(amplitude=math.radians(60)),
                  [13.5, 13.75, 14.0, 14.25]),
    "bias": (tasks.SWITCH_BASE_GAIT.with_(bias=math.radians(30)), [13.5, 13.75, 14.0, 14.25]),
}


def _r6_panels(ax_jump, ax_ratio, rows) -> None:
    """R6's two comparisons per switch: the sinusoid's jump against
    :data:`R6_MIN_SINUSOID_JUMP_DEG` (needed for some frequency switch) and the CPG's largest
    step ÷ its steady step against :data:`R6_MAX_CPG_STEP_RATIO` (every switch).

    Args:
        rows: ``{kind: {"switch_times_s", "sinusoid_jump_deg", "cpg_max_step_over_steady"}}``.
    """
    x0 = 0
    ticks, names = [], []
    for g, (kind, d) in enumerate(rows.items()):
        x = x0 + np.arange(len(d["switch_times_s"]))
        ax_jump.bar(x, d["sinusoid_jump_deg"], 0.7, color=f"C{g}", label=kind)
        ax_ratio.bar(x, d["cpg_max_step_over_steady"], 0.7, color=f"C{g}", label=kind)
        if kind == "frequency":
            criteria.hline(ax_jump, R6_MIN_SINUSOID_JUMP_DEG,
                           f"some ω switch ≥ {R6_MIN_SINUSOID_JUMP_DEG:g}°",
                           xmin=x[0] - 0.45, xmax=x[-1] + 0.45)
        ticks += list(x)
        names += [f"{t:g} s" for t in d["switch_times_s"]]
        x0 += len(x) + 1
    criteria.hline(ax_ratio, R6_MAX_CPG_STEP_RATIO, f"every switch < {R6_MAX_CPG_STEP_RATIO:g}×")
    for ax in (ax_jump, ax_ratio):
        ax.set_xticks(ticks, names, fontsize=7)
        ax.set_xlabel("switch time")
        ax.legend(fontsize=7, ncol=4, loc="upper left")
    ax_jump.set(ylabel="sinusoid jump [°]", title="sinusoid: largest change in the switching step",
                ylim=(0, 1.3 * max(R6_MIN_SINUSOID_JUMP_DEG,
                                   *(max(d["sinusoid_jump_deg"]) for d in rows.values()))))
    ax_ratio.set(ylabel="largest step ÷ steady step", ylim=(0, 1.3 * max(
        R6_MAX_CPG_STEP_RATIO, *(max(d["cpg_max_step_over_steady"]) for d in rows.values()))),
                 title="CPG: largest step per 5 ms ÷ its steady-state step")


@experiment("R6", random=False, title="set-point continuity",
            thesis="Figs. 4.5–4.7: sinusoid switching jumps (> 30° for ω), CPG continuous",
            criterion=f"sinusoid jump ≥ {R6_MIN_SINUSOID_JUMP_DEG:g}° for some ω switch time; the "
                      f"CPG's largest change per 5 ms step < {R6_MAX_CPG_STEP_RATIO:g} × its "
                      f"largest steady-state change per step (old or new gait)")
def r6_continuity(ctx: Context) -> Outcome:
    import matplotlib.pyplot as plt

    rows = {}
    fig = plt.figure(figsize=(16, 12))
    grid = fig.add_gridspec(4, 4, height_ratios=[1, 1, 1, 1.1])
    axes = np.array([[fig.add_subplot(grid[r, c]) for c in range(4)] for r in range(3)])
    ok_cpg = True
    for r, (kind, (p1, switch_times)) in enumerate(R6_SWITCHES.items()):
        jumps, cpg_ratio = [], []
        for c, ts in enumerate(switch_times):
            base = tasks.SWITCH_BASE_GAIT
            t, sin_sp = tasks.setpoints(SlitheringController(base), p1, ts, ts + 6.0)
            _, cpg_sp = tasks.setpoints(CPGController(base, start="steady"), p1, ts, ts + 6.0)
            d_sin = np.abs(np.diff(sin_sp, axis=0))
            d_cpg = np.abs(np.diff(cpg_sp, axis=0)).max(axis=1)
            tt = t[1:]
            k_sw = np.searchsorted(tt, ts - 1e-9)
            jumps.append(float(np.degrees(d_sin[k_sw].max())))
            steady_old = d_cpg[(tt > ts - 4.0) & (tt < ts - 0.5)].max()
            steady_new = d_cpg[tt > ts + 4.0].max()
            steady = max(steady_old, steady_new)
            trans = d_cpg[(tt >= ts - 1e-9) & (tt <= ts + 4.0)].max()
            cpg_ratio.append(float(trans / steady))
            j = int(d_sin[k_sw].argmax())
            ax = axes[r, c]
            m = (t > ts - 1.5) & (t < ts + 2.5)
            ax.plot(t[m], np.degrees(sin_sp[m, j]), label="sinusoid")
            ax.plot(t[m], np.degrees(cpg_sp[m, j]), label="CPG")
            ax.axvline(ts, color="k", lw=0.6, ls=":")
            ax.set_title(f"{kind} switch at {ts:g} s (joint {j + 1})", fontsize=9)
            if c == 0:
                ax.set_ylabel("set-point [°]")
                ax.legend(fontsize=7)
        rows[kind] = {"switch_times_s": switch_times, "sinusoid_jump_deg": jumps,
                      "cpg_max_step_over_steady": cpg_ratio}
        ok_cpg &= max(cpg_ratio) < R6_MAX_CPG_STEP_RATIO
    _r6_panels(fig.add_subplot(grid[3, :2]), fig.add_subplot(grid[3, 2:]), rows)
    fig.tight_layout()
    passed = bool(max(rows["frequency"]["sinusoid_jump_deg"]) >= R6_MIN_SINUSOID_JUMP_DEG
                  and ok_cpg)
    measured = {f"{k}_{m}": v for k, d in rows.items() for m, v in d.items() if m != "switch_times_s"}
    summary = "; ".join(f"{k}: sinusoid jumps up to {max(d['sinusoid_jump_deg']):.0f}°, CPG ≤ "
                        f"{max(d['cpg_max_step_over_steady']):.2f}× its steady step"
                        for k, d in rows.items())
    return Outcome(measured=measured, passed=passed, figure=fig, summary=summary,
                   note="8 joints, β = 2π/9, base A = 30°, ω = π, C = 0; CPG μ = 5 /s, a = 10 /s, "
                        "RK4 at 5 ms; jumps = largest change of any joint in the switching step.")


# --------------------------------------------------------------------------------------------
def _r7a_ratio(rec, t_switch: float, startup: bool) -> float:
    """R7a's ratio: peak max-over-joints |τ| in the second after the switch ÷ the steady peak.

    The steady peak is taken over the 2 s (one period at ω = π) before the switch; at start-up
    the body rests before, so the steady peak of the new gait (4–6 s after) is used.
    """
    return transition_torque_ratio(rec.t, rec.torques, t_switch, joints="max",
                                   reference=(4.0, 6.0) if startup else (-2.0, 0.0))


def _largest_setpoint_step(rec, t_switch: float) -> float:
    """Largest change of any commanded joint angle per physics step from 0.1 s before the switch, rad."""
    steps = np.abs(np.diff(rec.commanded, axis=0)).max(axis=1)
    return float(steps[rec.t[1:] > t_switch - 0.1].max())


def _r7a_ratio_panel(ax, name: str, cpg_ratios, sinusoid_ratios) -> None:
    """R7a's comparison for one transition: the ratios per switch time, the sinusoid's worst
    and, between moving gaits (not at the start-up), the bound :data:`R7A_MAX_RATIO`."""
    criteria.ratio_panel(ax, {name: (cpg_ratios, sinusoid_ratios)},
                         {name: None if name == "start-up" else R7A_MAX_RATIO},
                         f"CPG's worst < {R7A_MAX_RATIO:g}")
    ax.set_title(f"{name}: ratios per switch time" + (" (no bound from rest)"
                                                     if name == "start-up" else ""), fontsize=9)


@experiment("R7a", random=False, title="torque at transitions (planar)",
            thesis="Figs. 4.9–4.12: CPG transitions avoid the torque spikes of sinusoid switching",
            criterion=f"for every transition between moving gaits, the CPG's worst peak-torque "
                      f"ratio (second after the switch ÷ steady peak before, switch times over one "
                      f"period) < the sinusoid's worst, and < {R7A_MAX_RATIO:g}; for the start-up "
                      f"from rest, the CPG's worst (first second ÷ steady peak of the gait it "
                      f"starts into) < the sinusoid's")
def r7a_planar_torque(ctx: Context) -> Outcome:
    import matplotlib.pyplot as plt

    n_times = 4 if ctx.quick else 8
    t_first = 8.0
    period = tasks.PLANAR_TRANSITION_GAIT.period
    switch_times = [t_first + k * period / n_times for k in range(n_times)]
    measured, ok = {}, True
    fig, axes = plt.subplots(4, 4, figsize=(19, 14),
                             gridspec_kw={"width_ratios": [1, 1, 1, 0.55]})
    for r, (name, (p0, p1)) in enumerate(tasks.planar_transitions().items()):
        startup = name == "start-up"
        worst, all_recs = {}, {}
        for label, make in (("CPG", CPGController), ("sinusoid", SlitheringController)):
            ratios, jumps, recs = [], [], []
            for ts in switch_times:
                rec = tasks.switched_run(make(p0), p1, ts, ts + (6.5 if startup else 5.0))
                ratios.append(_r7a_ratio(rec, ts, startup))
                jumps.append(math.degrees(_largest_setpoint_step(rec, ts)))
                recs.append(rec)
            worst[label] = max(ratios)
            all_recs[label] = recs
            measured[f"{name} {label} ratios"] = ratios
            measured[f"{name} {label} max set-point step [deg]"] = max(jumps)
        cpg_recs, sin_recs = all_recs["CPG"], all_recs["sinusoid"]
        k = int(np.argmax(measured[f"{name} sinusoid ratios"]))
        ts = switch_times[k]
        for c, (label, recs) in enumerate((("CPG", cpg_recs), ("sinusoid", sin_recs))):
            rec = recs[k]
            ax = axes[r, c]
            ax.plot(rec.head_xy[:, 0], rec.head_xy[:, 1], label="head")
            ax.plot(rec.positions[:, -1, 0], rec.positions[:, -1, 1], "--", label="tail")
            i_sw = np.searchsorted(rec.t, ts)
            ax.plot(*rec.head_xy[i_sw], "ko", ms=4)
            ax.set(aspect="equal", title=f"{name}: {label} (switch at {ts:.2f} s, dot)",
                   xlabel="x [m]", ylabel="y [m]")
            ax.legend(fontsize=7)
        ax = axes[r, 2]
        for label, recs in (("sinusoid", sin_recs), ("CPG", cpg_recs)):
            rec = recs[k]
            m = (rec.t > ts - 2.0) & (rec.t <= ts + 2.5)
            ax.plot(rec.t[m], np.abs(rec.torques[m]).max(axis=1), label=label, lw=0.8)
        ax.axvline(ts, color="k", lw=0.6, ls=":")
        ax.set(xlabel="t [s]", ylabel="max |joint torque| [N·m]",
               title=f"{name}: worst ratio CPG {worst['CPG']:.2f}, sinusoid {worst['sinusoid']:.2f}")
        ax.legend(fontsize=7)
        _r7a_ratio_panel(axes[r, 3], name, measured[f"{name} CPG ratios"],
                         measured[f"{name} sinusoid ratios"])
        if startup:
            measured["start-up steady peak [N·m]"] = float(np.median(
                [np.abs(rec.torques[(rec.t > t + 4.0) & (rec.t <= t + 6.0)]).max()
                 for rec, t in zip(cpg_recs, switch_times)]))
        else:
            measured[f"{name} new-gait steady peak ÷ old (CPG runs)"] = max(
                tasks.new_steady_ratio(rec, t) for rec, t in zip(cpg_recs, switch_times))
        measured[f"{name} worst CPG"] = worst["CPG"]
        measured[f"{name} worst sinusoid"] = worst["sinusoid"]
        # start-up from rest: the relative claim of Fig. 4.9 only (docs/conventions.md#r7a)
        ok &= worst["CPG"] < worst["sinusoid"] and (startup or worst["CPG"] < R7A_MAX_RATIO)
    fig.tight_layout()
    # diagnostic, not part of the criterion: the start-up cost of small waves from rest
    for row in tasks.startup_scan((2.0, 10.0)):
        a = f"{row['amplitude_deg']:.0f}°"
        measured[f"start-up to A = {a}: peak in 1 s ÷ A = 40° steady peak"] = (
            row["startup_peak"] / measured["start-up steady peak [N·m]"])
        measured[f"start-up to A = {a}: steady peak [N·m]"] = row["steady_peak"]
        measured[f"start-up to A = {a}: speed 4–6 s after the start [m/s]"] = row["speed"]
    moving = [n for n in tasks.planar_transitions() if n != "start-up"]
    worst_moving = max(measured[f"{n} worst CPG"] for n in moving)
    return Outcome(measured=measured, passed=bool(ok), figure=fig, summary=worst_summary(measured),
                   note=f"default Snake2D (PD servos, 20 N·m limit); base gait "
                        f"A = 40°, ω = π, β = 2π/9; {n_times} switch times over one period; CPG with "
                        f"default μ = 5 /s, a = 10 /s. Steering: C for a 2 m left turn. "
                        f"Start-up from rest has no steady gait before the switch, so it is judged "
                        f"on the relative claim of Fig. 4.9 alone: the CPG's peak in the first "
                        f"second ÷ the steady peak of the gait it starts into is "
                        f"{measured['start-up worst CPG']:.2f}, the sinusoid's "
                        f"{measured['start-up worst sinusoid']:.2f}. No {R7A_MAX_RATIO:g} bound "
                        f"there, because a resting body on wheels scrubs at the friction limit: "
                        f"the first bends of a straight body drag its no-slip wheels sideways at "
                        f"their Coulomb limit, whatever the smoothness of the command, and even a "
                        f"2° wave scrubs in place (see the 'start-up to A = …' rows and notebook "
                        f"05). Between moving gaits the CPG's worst is {worst_moving:.2f} "
                        f"(bound < {R7A_MAX_RATIO:g} and below the sinusoid's).")
