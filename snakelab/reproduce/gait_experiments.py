"""R1–R3: the slithering gait in the planar simulation (thesis ch. 3, Figs. 3.3–3.8).

Every number is measured in :class:`snakelab.sim2d.Snake2D` with the default
:class:`~snakelab.sim2d.SnakeParams` (9 modules of 0.35 m), run by
:mod:`snakelab.tasks.locomotion`; nothing is fitted to the thesis. The turning radius is
:func:`snakelab.analysis.turning_circle`, the head-yaw amplitude
:func:`snakelab.analysis.yaw_amplitude`. R2 compares the snake with the ideal kinematic no-slip
chain (:func:`snakelab.gait.simulate_noslip_chain`), measured the same way.
"""

from __future__ import annotations

import math

import numpy as np

from snakelab import gait, tasks
from snakelab.analysis import turning_circle, yaw_amplitude
from snakelab.reproduce import criteria
from snakelab.reproduce.registry import Context, Outcome, experiment
from snakelab.sim2d import SnakeParams

#: Seconds of start-up excluded from every measurement (:data:`snakelab.tasks.SETTLE`).
SETTLE = tasks.SETTLE


def measured_radius(params: gait.SlitheringParams, duration: float, snake: SnakeParams | None = None):
    """Run ``params`` and fit its turning circle (:func:`snakelab.analysis.turning_circle`).

    The head's path over the whole periods after :data:`SETTLE` s, as in thesis Fig. 3.4.

    Returns:
        (the :class:`~snakelab.analysis.CircleFit`, the part of the record that was fitted).
    """
    rec = tasks.run_gait(params, duration, snake)
    circle = turning_circle(rec.t, rec.head_xy, params.period, SETTLE)
    return circle.fit, rec.after(rec.t[circle.window][0])


def _pct(fraction: float) -> str:
    """A fraction as a percentage for the report's texts: 0.15 → "15"."""
    return f"{100 * fraction:g}"


# --------------------------------------------------------------------------------------------
#: R1's bounds on the relative error of the measured radius against l_e/(N·C): every run, median.
R1_TOLERANCE = 0.15
R1_MEDIAN_TOLERANCE = 0.08


def _r1_band(ax, bias_deg, theory_radius) -> None:
    """R1's pass band on a radius-against-bias plot: ±:data:`R1_TOLERANCE` about the theory."""
    theory_radius = np.asarray(theory_radius, dtype=float)
    criteria.band(ax, bias_deg, (1 - R1_TOLERANCE) * theory_radius,
                  (1 + R1_TOLERANCE) * theory_radius,
                  f"each within ±{_pct(R1_TOLERANCE)} % of l_e/(N·C) "
                  f"(median within {_pct(R1_MEDIAN_TOLERANCE)} %)")


@experiment("R1", random=False, title="radius control",
            thesis="Fig. 3.3/3.4: measured radius follows r = l_e/(N·C), 1–12 m, left and right",
            criterion=f"every radius within {_pct(R1_TOLERANCE)} % of l_e/(N·C) (l_e from the mean "
                      f"heading), median within {_pct(R1_MEDIAN_TOLERANCE)} %")
def r1_radius_control(ctx: Context) -> Outcome:
    import matplotlib.pyplot as plt

    snake = SnakeParams()
    n, l0 = snake.n_joints, snake.module_length
    radii = [1.0, 4.0, 12.0] if ctx.quick else [1.0, 2.0, 4.0, 8.0, 12.0]
    amplitudes = [30.0] if ctx.quick else [20.0, 30.0]
    duration = 25.0 if ctx.quick else 35.0
    rows = []
    fits = {}
    for a_deg in amplitudes:
        base = gait.SlitheringParams(amplitude=math.radians(a_deg))
        for side in (+1, -1):
            for r in radii:
                c = gait.bias_for_radius(side * r, base.amplitude, base.phase_lag, n, l0)
                theory = abs(gait.turning_radius(c, base.amplitude, base.phase_lag, n, l0))
                fit, part = measured_radius(base.with_(bias=c), duration, snake)
                rows.append((a_deg, side, r, c, theory, fit.radius, fit.rms))
                if a_deg == amplitudes[-1] and side == 1:
                    fits[r] = (fit, part)
    arr = np.array(rows)
    rel = np.abs(arr[:, 5] - arr[:, 4]) / arr[:, 4]
    passed = bool(np.all(rel <= R1_TOLERANCE) and np.median(rel) <= R1_MEDIAN_TOLERANCE)

    fig = plt.figure(figsize=(13, 8.5), layout="constrained")
    top, bottom = fig.subfigures(2, 1, height_ratios=[1.1, 1.0])
    top_axes = top.subplots(1, len(amplitudes), squeeze=False)[0]
    for ax, a_deg in zip(top_axes, amplitudes):
        amp = math.radians(a_deg)
        cs = np.radians(np.linspace(0.4, 20, 200))
        le_mean = gait.effective_length(amp, base.phase_lag, n, l0, "mean")
        le_head = gait.effective_length(amp, base.phase_lag, n, l0, "head")
        _r1_band(ax, np.degrees(cs), le_mean / (n * cs))
        ax.plot(np.degrees(cs), le_mean / (n * cs), "k-", label="r = l_e/(N·C), l_e from mean heading")
        ax.plot(np.degrees(cs), le_head / (n * cs), "k--", label="erratum: l_e from the head")
        ax.plot(np.degrees(cs), le_head / cs, "k:", label="erratum: printed (3.16), no N")
        sel = arr[:, 0] == a_deg
        for side, mk, name in ((1, "s", "left"), (-1, "D", "right")):
            m = sel & (arr[:, 1] == side)
            ax.plot(np.degrees(np.abs(arr[m, 3])), arr[m, 5], mk, mfc="none", ms=8,
                    label=f"measured, {name}")
        ax.set_ylim(0, 16)
        ax.set_xlim(0, 20)
        ax.set_xlabel("|bias C| [deg]")
        ax.set_ylabel("turning radius [m]")
        ax.set_title(f"A = {a_deg:.0f}°, β = 2π/9, ω = 1.5π")
    top_axes[-1].legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.02, 1.0))
    bottom_axes = bottom.subplots(1, len(radii), squeeze=False)[0]
    for ax, r in zip(bottom_axes, radii):
        fit, part = fits[r]
        sc = ax.scatter(*part.head_xy[::10].T, c=fit.residuals[::10] * 100, s=4, cmap="coolwarm")
        th = np.linspace(0, 2 * np.pi, 200)
        ax.plot(fit.center[0] + fit.radius * np.cos(th), fit.center[1] + fit.radius * np.sin(th),
                "r--", lw=0.8)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set(xlabel="x [m]", ylabel="y [m]")
        ax.set_title(f"target {r:g} m (left) → fit {fit.radius:.2f} m", fontsize="small")
        fig.colorbar(sc, ax=ax, shrink=0.8, pad=0.02, label="residual [cm]")
    fig.suptitle("R1 radius control: head path of the planar snake")
    measured = {
        "target_radius_m": arr[:, 2].tolist(),
        "side": ["left" if s > 0 else "right" for s in arr[:, 1]],
        "amplitude_deg": arr[:, 0].tolist(),
        "bias_deg": np.degrees(arr[:, 3]).round(4).tolist(),
        "theory_radius_m": arr[:, 4].round(4).tolist(),
        "measured_radius_m": arr[:, 5].round(4).tolist(),
        "relative_error": rel.round(4).tolist(),
        "max_relative_error": float(rel.max()),
        "median_relative_error": float(np.median(rel)),
    }
    sides = []
    for side in ("left", "right"):
        k = [i for i, sd in enumerate(measured["side"]) if sd == side]
        if k:
            sides.append(", ".join(f"{measured['measured_radius_m'][i]:.2f}" for i in k)
                         + f" m ({side})")
    targets = sorted(set(measured["target_radius_m"]))
    summary = (f"targets {', '.join(f'{t:g}' for t in targets)} m → " + "; ".join(sides)
               + f"; max error {100 * rel.max():.1f} %")
    return Outcome(measured, passed, fig, summary=summary)


# --------------------------------------------------------------------------------------------
R2_SETTINGS = [(1.0, 1.0), (0.5, 1.0), (0.2, 1.0)]
R2_THESIS_DEG = [60.0, 25.0, 10.0]
#: R2's band: each ratio to the unregulated gait within ±15 % of the no-slip chain's.
R2_CHAIN_TOLERANCE = 0.15
#: R2's floor: (0.2, 1) cuts the head yaw to at most this fraction of the unregulated gait's.
R2_MAX_LAST_RATIO = 1.0 / 3.0
#: Lateral friction coefficients of R2's grip sweep (the default snake has 3.0).
R2_FRICTION_SWEEP = (1.5, 2.0, 2.5, 3.0)


def noslip_head_yaw_amplitude(params: gait.SlitheringParams, duration: float,
                              module_length: float = 0.35, settle: float = SETTLE,
                              dt: float = 0.01) -> float:
    """Head-yaw amplitude (rad) of the kinematic no-slip chain under ``params``.

    The ideal wheeled snake of :func:`snakelab.gait.simulate_noslip_chain` (no mass, no
    friction, no servo), measured as the planar runs are: :func:`snakelab.analysis.yaw_amplitude`
    of the head yaw over the whole gait periods after ``settle`` s.

    Args:
        params: the gait.
        duration: s.
        module_length: m.
        settle: s of start-up left out.
        dt: integration step, s.
    """
    tr = gait.simulate_noslip_chain(lambda t: gait.joint_angles(params, t),
                                    lambda t: gait.joint_rates(params, t), duration, dt=dt,
                                    module_length=module_length)
    m = tr.t >= settle
    return yaw_amplitude(tr.t[m], tr.yaw[m, 0], period=params.period)


def _r2_amplitudes(base: gait.SlitheringParams, duration: float, snake: SnakeParams | None = None):
    """Head-yaw amplitudes (deg) of the planar snake over :data:`R2_SETTINGS`, and the records."""
    amps, recs = [], []
    for ph, pt in R2_SETTINGS:
        a, rec = tasks.head_yaw_amplitude(base.with_(p_head=ph, p_tail=pt), duration, snake)
        amps.append(math.degrees(a))
        recs.append(rec)
    return amps, recs


def _ratios(amps):
    return [amps[1] / amps[0], amps[2] / amps[0]]


def _side_by_side(ax, thesis, chain, snakelab, width: float = 0.27) -> np.ndarray:
    """Bars of the thesis's, the no-slip chain's and snakelab's values side by side per
    setting; returns the settings' x positions."""
    x = np.arange(len(thesis))
    for dx, values, label in ((-width, thesis, "thesis"), (0.0, chain, "no-slip chain"),
                              (width, snakelab, "snakelab")):
        ax.bar(x + dx, values, width, label=label)
    return x


def _r2_criterion(ax, x, chain_ratios) -> None:
    """R2's pass band (±:data:`R2_CHAIN_TOLERANCE` about each ratio of the no-slip chain) and
    its floor (:data:`R2_MAX_LAST_RATIO` for (0.2, 1)) on the ratio bars at ``x``."""
    for xi, cr in zip(x, chain_ratios):
        ax.fill_between([xi - 0.42, xi + 0.42], (1 - R2_CHAIN_TOLERANCE) * cr,
                        (1 + R2_CHAIN_TOLERANCE) * cr, color="0.85", zorder=0,
                        label=criteria.label(f"pass band, ±{_pct(R2_CHAIN_TOLERANCE)} % of the "
                                             f"chain") if xi == x[0] else None)
    criteria.hline(ax, R2_MAX_LAST_RATIO, f"(0.2, 1) ≤ {R2_MAX_LAST_RATIO:.3g} (a third)",
                   xmin=x[-1] - 0.42, xmax=x[-1] + 0.42, ls=":")


@experiment("R2", random=False, title="body regulation",
            thesis="Fig. 3.5: head yaw ≈ 60° / 25° / 10° for (p_head, p_tail) = (1,1) / (0.5,1) / (0.2,1)",
            criterion="amplitudes decrease; each ratio to (1,1) within ±15 % of the kinematic "
                      "no-slip chain's; (0.2,1) cuts the head yaw to at most a third")
def r2_body_regulation(ctx: Context) -> Outcome:
    import matplotlib.pyplot as plt

    duration = 15.0 if ctx.quick else 25.0
    base = gait.SlitheringParams(amplitude=math.radians(40.0))
    snake = SnakeParams()
    amps, recs = _r2_amplitudes(base, duration, snake)
    ratios = _ratios(amps)
    chain_amps = [math.degrees(noslip_head_yaw_amplitude(base.with_(p_head=ph, p_tail=pt), duration,
                                                         snake.module_length))
                  for ph, pt in R2_SETTINGS]
    chain_ratios = _ratios(chain_amps)
    thesis_ratios = _ratios(R2_THESIS_DEG)
    within = [abs(r / cr - 1.0) <= R2_CHAIN_TOLERANCE for r, cr in zip(ratios, chain_ratios)]
    passed = bool(amps[0] > amps[1] > amps[2] and all(within) and ratios[1] <= R2_MAX_LAST_RATIO)

    # How much lateral grip the thesis's ratios need (diagnostic, not part of the criterion).
    sweep = {}
    for mu in R2_FRICTION_SWEEP:
        if mu == snake.friction_lateral:
            sweep[mu] = ratios
        else:
            sweep[mu] = _ratios(_r2_amplitudes(base, duration, snake.with_(friction_lateral=mu))[0])
    # "met" as registered before: each ratio within 0.5–1.5× the thesis's
    met = [mu for mu, rs in sweep.items()
           if all(0.5 * tr <= r <= 1.5 * tr for r, tr in zip(rs, thesis_ratios))]
    closest = min(sweep, key=lambda mu: math.dist(sweep[mu], thesis_ratios))

    fig, (ax1, ax2, ax3) = plt.subplots(1, 3, figsize=(15, 4),
                                        gridspec_kw={"width_ratios": [2, 1, 1]})
    for (ph, pt), rec, a in zip(R2_SETTINGS, recs, amps):
        part = rec.after(SETTLE)
        yaw = np.unwrap(part.head_yaw)
        ax1.plot(part.t, np.degrees(yaw - yaw.mean()), label=f"p_head={ph}, p_tail={pt}: {a:.1f}°")
    ax1.set_xlabel("t [s]")
    ax1.set_ylabel("head yaw − mean [deg]")
    ax1.legend(fontsize="small")
    ax1.set_title("head yaw in the world frame, straight slithering, A = 40°")
    x = _side_by_side(ax2, R2_THESIS_DEG, chain_amps, amps)
    ax2.set_xticks(x, [f"({ph}, {pt})" for ph, pt in R2_SETTINGS])
    ax2.set_ylabel("head yaw amplitude [deg]")
    ax2.legend(fontsize="small")
    ax2.set_title("amplitudes")
    x = _side_by_side(ax3, thesis_ratios, chain_ratios, ratios)
    _r2_criterion(ax3, x, chain_ratios)
    ax3.set_xticks(x, ["(0.5, 1) ÷ (1, 1)", "(0.2, 1) ÷ (1, 1)"])
    ax3.set_ylabel("ratio to the unregulated gait")
    ax3.set_ylim(0, 0.9)
    ax3.legend(fontsize="x-small", ncol=2, loc="upper right")
    ax3.set_title("ratios and the pass band")
    fig.suptitle("R2 body regulation")
    fig.tight_layout()
    measured = {"head_yaw_amplitude_deg": [round(a, 3) for a in amps],
                "ratio_to_unregulated": [round(r, 4) for r in ratios],
                "noslip_chain_amplitude_deg": [round(a, 3) for a in chain_amps],
                "noslip_chain_ratio": [round(r, 4) for r in chain_ratios],
                "ratio_over_chain_ratio": [round(r / cr, 4) for r, cr in zip(ratios, chain_ratios)],
                "thesis_amplitude_deg": R2_THESIS_DEG,
                "thesis_ratio": [round(r, 4) for r in thesis_ratios],
                "friction_lateral_sweep": list(sweep),
                "friction_lateral_sweep_ratios": [[round(r, 4) for r in rs] for rs in sweep.values()],
                "friction_lateral_thesis_ratios_met": met,
                "friction_lateral_closest_to_thesis": closest}
    table = ("| (p_head, p_tail) | thesis | no-slip chain | snakelab |\n|---|---|---|---|\n"
             + "\n".join(f"| ({ph}, {pt}) | {t:.0f}° | {c:.1f}° | {a:.1f}° |"
                         for (ph, pt), t, c, a in zip(R2_SETTINGS, R2_THESIS_DEG, chain_amps, amps))
             + "\n\n| friction_lateral | ratio (0.5, 1) | ratio (0.2, 1) |\n|---|---|---|\n"
             + "\n".join(f"| {mu:g}{' (default)' if mu == snake.friction_lateral else ''} | "
                         f"{rs[0]:.2f} | {rs[1]:.2f} |" for mu, rs in sweep.items())
             + f"\n| thesis | {thesis_ratios[0]:.2f} | {thesis_ratios[1]:.2f} |")
    met_text = (f"met (each within 0.5–1.5× the thesis's) at friction_lateral = "
                f"{', '.join(f'{mu:g}' for mu in met)}" if met else
                "met (each within 0.5–1.5× the thesis's) at none of the swept friction_lateral")
    note = (f"Thesis 60° / 25° / 10°, snakelab {amps[0]:.1f}° / {amps[1]:.1f}° / {amps[2]:.1f}°, "
            f"the kinematic no-slip chain {chain_amps[0]:.1f}° / {chain_amps[1]:.1f}° / "
            f"{chain_amps[2]:.1f}° (ratios: thesis {thesis_ratios[0]:.2f} / {thesis_ratios[1]:.2f}, "
            f"snakelab {ratios[0]:.2f} / {ratios[1]:.2f}, chain {chain_ratios[0]:.2f} / "
            f"{chain_ratios[1]:.2f}). They differ because snakelab's wheels barely slip sideways, "
            f"so its body follows the no-slip chain, while the thesis's 10° needs a head that "
            f"slides sideways more than wheels with grip let it. Lateral-grip sweep (default "
            f"friction_lateral = {snake.friction_lateral:g}, unchanged): the thesis's ratios are "
            f"{met_text}; closest at {closest:g} (see the table; docs/conventions.md#r2).")
    summary = (" / ".join(f"{a:.1f}°" for a in amps) + " (ratios "
               + ", ".join(f"{r:.2f}" for r in ratios) + " vs the no-slip chain's "
               + ", ".join(f"{r:.2f}" for r in chain_ratios) + "; thesis 60° / 25° / 10°)")
    return Outcome(measured, passed, fig, note=note, table=table, summary=summary)


# --------------------------------------------------------------------------------------------
#: R3's floors on the reduction of the head-yaw amplitude by the compensation, per case.
R3_MIN_REDUCTION = {"straight": 0.90, "5 m turn": 0.75}


def _r3_reductions(ax, reductions) -> None:
    """R3's reductions as bars, each with its floor from :data:`R3_MIN_REDUCTION`."""
    names = list(reductions)
    ax.bar(range(len(names)), [100 * reductions[n] for n in names], 0.6, color="tab:orange",
           alpha=0.6, label="measured")
    for k, name in enumerate(names):
        floor = R3_MIN_REDUCTION[name]
        ax.text(k, 100 * reductions[name] + 1.0, f"{100 * reductions[name]:.0f} %", ha="center",
                va="bottom", fontsize=8)
        criteria.hline(ax, 100 * floor, f"≥ {_pct(floor)} % ({name})", xmin=k - 0.4, xmax=k + 0.4,
                       color=("k", "tab:purple")[k % 2], lw=1.6)
    ax.set_xticks(range(len(names)), names)
    ax.set(ylim=(0, 140), yticks=range(0, 101, 20), ylabel="head-yaw reduction [%]",
           title="reduction and its floor")
    ax.legend(fontsize="x-small", loc="upper center")


@experiment("R3", random=False, title="head compensation",
            thesis="Fig. 3.8: head yaw ≈ 50° → ≈ 5° (≥ 90 % less), also on a 5 m turn",
            criterion=f"≥ {_pct(R3_MIN_REDUCTION['straight'])} % reduction of the head-yaw "
                      f"amplitude straight, ≥ {_pct(R3_MIN_REDUCTION['5 m turn'])} % on the 5 m "
                      f"turn")
def r3_head_compensation(ctx: Context) -> Outcome:
    import matplotlib.pyplot as plt

    snake = SnakeParams()
    duration = 15.0 if ctx.quick else 25.0
    # Gait of R3: A = 30°, β = 2π/9, ω = 1.5π rad/s (the parameters of the thesis's ch. 3 runs).
    base = gait.SlitheringParams(amplitude=math.radians(30.0))
    turn_bias = gait.bias_for_radius(5.0, base.amplitude, base.phase_lag, snake.n_joints,
                                     snake.module_length)
    cases = {"straight": base, "5 m turn": base.with_(bias=turn_bias)}
    result, recs = {}, {}
    for name, p in cases.items():
        off, rec_off = tasks.head_yaw_amplitude(p, duration, snake)
        on, rec_on = tasks.head_yaw_amplitude(p.with_(head_compensation=True), duration, snake)
        result[name] = (math.degrees(off), math.degrees(on), 1.0 - on / off)
        recs[name] = (rec_off, rec_on)
    red_straight = result["straight"][2]
    red_turn = result["5 m turn"][2]
    passed = bool(red_straight >= R3_MIN_REDUCTION["straight"]
                  and red_turn >= R3_MIN_REDUCTION["5 m turn"])

    fig, axes = plt.subplots(1, 3, figsize=(15, 4), sharey=False,
                             gridspec_kw={"width_ratios": [1, 1, 0.6]})
    for ax, (name, (rec_off, rec_on)) in zip(axes, recs.items()):
        for rec, label in ((rec_off, "without compensation"), (rec_on, "with compensation")):
            ax.plot(rec.t, np.degrees(np.unwrap(rec.head_yaw)), label=label)
        off, on, red = result[name]
        ax.set_title(f"{name}: {off:.1f}° → {on:.1f}° ({100 * red:.0f} % less)")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("head yaw [deg]")
        ax.legend(fontsize="small")
    _r3_reductions(axes[2], {name: red for name, (_, _, red) in result.items()})
    fig.suptitle("R3 head orientation compensation (A = 30°, β = 2π/9, ω = 1.5π)")
    measured = {
        "straight_amplitude_deg": [round(result["straight"][0], 3), round(result["straight"][1], 3)],
        "turn_amplitude_deg": [round(result["5 m turn"][0], 3), round(result["5 m turn"][1], 3)],
        "reduction_straight": round(red_straight, 4),
        "reduction_turn": round(red_turn, 4),
    }
    summary = (f"head yaw {measured['straight_amplitude_deg'][0]:.1f}° → "
               f"{measured['straight_amplitude_deg'][1]:.1f}° straight, "
               f"{measured['turn_amplitude_deg'][0]:.1f}° → {measured['turn_amplitude_deg'][1]:.1f}° "
               f"on the turn ({100 * min(red_straight, red_turn):.0f} % less)")
    return Outcome(measured, passed, fig, summary=summary)
