"""Figures behind the interactive demos of course chapters 4 and 5 (thesis ch. 4, eqs. 4.1–4.17).

Like :mod:`snakelab.widgets.gait`, every ``*_demo`` function takes the plain numbers of the
notebook's sliders (degrees and Hz where the argument names say so), runs what it needs from
:mod:`snakelab.cpg`, :mod:`snakelab.control`, :mod:`snakelab.tasks` and :mod:`snakelab.analysis`,
draws one matplotlib figure and returns it with the numbers it shows, so that tests can check
the numbers and the notebook cell stays a thin ``ipywidgets.interact`` wrapper.

Chapter 4, the gradient-system CPG (§4.1–4.2, eqs. 4.1–4.17):

- :func:`filter_figure` the amplitude filter (4.14) from rest, RK4 against the closed form
  :func:`snakelab.cpg.filter_step_response`;
- :func:`locking_demo` outputs and wrapped phase errors of an 8-oscillator chain locking from
  random phases;
- :func:`convergence_scan` the convergence time (4.17) against μ for a few random starts
  (thesis Fig. 4.3);
- :func:`peers_demo` the gradient chain beside the Kuramoto, Hopf and Van der Pol chains;
- :func:`landscape_demo` the potential V = (μ/2)‖Θ − Θ̃‖² over the two phase differences of a
  3-oscillator chain (:func:`snakelab.cpg.potential_grid`) and the paths Θ(t) that descend it
  (:func:`snakelab.cpg.phase_difference_paths`), with dots at equal time steps, beside
  ‖Θ(t) − Θ̃‖ against time (μ scales the flow: same paths, speed ∝ μ);
- :func:`convergence_demo` outputs and the synchronisation tolerance (4.17) from random phases
  for a slider μ and filter gain a;
- :func:`erratum_demo` the corrected matrices against the printed (4.12)–(4.13).

Chapter 5, smooth transitions (§4.3–4.4, Figs. 4.5–4.12):

- :func:`transition_params` the gait after a switch from slider units (base:
  :data:`snakelab.tasks.SWITCH_BASE_GAIT`);
- :func:`jump_figure` the largest set-point jump of the closed form against the switch time;
- :func:`transition_demo` set-points of the closed-form ("sinusoid") controller against the CPG
  controller when the gait switches at a slider time; :func:`transition_table` its numbers
  for a few switch times;
- :func:`torque_demo` the same switch on the planar snake: joint torques and peak ratios
  (:func:`snakelab.analysis.transition_torque_ratio`); :func:`torque_ratio_scan` the ratio
  over a few switch times; :func:`torque_figure` the torque of one run;
- :func:`follow_the_leader_demo` the same amplitude switch with and without follow-the-leader:
  torque and the tail's path against the head's track
  (:func:`snakelab.analysis.track_deviation`);
- :func:`startup_scan_figure` start-up peak, steady peak and speed of
  :func:`snakelab.tasks.startup_scan` against the amplitude.

Units: SI and radians inside; degrees and Hz only in arguments named ``*_deg`` / ``*_hz``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from snakelab import _validate as check
from snakelab.analysis import track_deviation, transition_torque_ratio
from snakelab.config import FAST
from snakelab.control import SlitheringController
from snakelab.control.cpg_controller import CPGController
from snakelab.cpg import (MODELS, CPGCommand, CPGTrace, GradientCPG, GradientCPGParams,
                          convergence_run, convergence_time, convergence_tolerance,
                          filter_step_response, phase_difference_paths, potential_grid)
from snakelab.gait import SlitheringParams, joint_angles
from snakelab.sim2d import SnakeRecord
from snakelab.tasks import PLANAR_TRANSITION_GAIT, SWITCH_BASE_GAIT, setpoints, switched_run

#: One colour per controller in every figure of a gait switch, the planar snake's (notebook 5)
#: and the 3-D snake's (notebook 12): the closed-form switch (``"sinusoid"``) and the CPG, which
#: follows the leader by default (``"follow the leader"`` is the same controller); the CPG with
#: every joint switched at once has a colour of its own.
CONTROLLER_COLORS = {"sinusoid": "tab:red", "CPG": "tab:blue", "follow the leader": "tab:blue",
                     "all joints at once": "tab:purple"}

DT = 0.005


# -- chapter 4: the filters -------------------------------------------------------------------
@dataclass
class FilterFigure:
    """What :func:`filter_figure` drew: times (s) and r/R per gain a (1/s), simulated (RK4) and
    closed form."""

    figure: object
    t: np.ndarray
    simulated: dict
    closed_form: dict


def filter_figure(amplitude_deg: float = 30.0, gains=(5.0, 10.0, 20.0),
                  duration: float = 1.5) -> FilterFigure:
    """The amplitude filter (4.14) from rest for a few gains a: the CPG's RK4 run (lines) and
    :func:`snakelab.cpg.filter_step_response` (dotted)."""
    import matplotlib.pyplot as plt

    t = np.arange(0.0, duration, DT)
    R = math.radians(amplitude_deg)
    simulated, closed = {}, {}
    fig, ax = plt.subplots()
    for a in gains:
        cpg = GradientCPG(2, CPGCommand(amplitude=R), GradientCPGParams(a=a), start="rest")
        simulated[a] = cpg.run(t).amplitude[:, 0] / R
        closed[a] = filter_step_response(1.0, a, t)
        ax.plot(t, simulated[a], label=f"a = {a:g} /s (RK4)")
        ax.plot(t, closed[a], "k:", lw=0.8)
    ax.axhline(1.0, color="0.5", lw=0.6)
    ax.set(xlabel="t [s]", ylabel="r / R", title="amplitude filter from rest (dotted: closed form)")
    ax.legend()
    return FilterFigure(fig, t, simulated, closed)


# -- chapter 4: locking -----------------------------------------------------------------------
@dataclass
class LockingDemo:
    """What :func:`locking_demo` drew: the trace, the wrapped phase errors θ_i − θ̃_i (deg, one
    column per edge) and the largest |error| (deg) at each of the check times (s)."""

    figure: object
    trace: CPGTrace
    errors_deg: np.ndarray
    largest_error_deg: dict


def locking_demo(n: int = 8, mu: float = 5.0, a: float = 10.0, seed: int = 0,
                 duration: float = 8.0, check_times=(2.0, 4.0, 6.0, 7.995)) -> LockingDemo:
    """A chain with the thesis gait's command (ω = 1.5π, β = 2π/9, 40°) started at rest from
    random phases: the outputs and the wrapped phase errors."""
    import matplotlib.pyplot as plt

    lag = 2 * math.pi / 9
    cmd = CPGCommand(frequency=1.5 * math.pi, phase_lag=lag, amplitude=math.radians(40))
    phases = np.random.default_rng(seed).uniform(-math.pi, math.pi, n)
    cpg = GradientCPG(n, cmd, GradientCPGParams(mu=mu, a=a), start="rest", phases=phases)
    tr = cpg.run(np.arange(0.0, duration, DT))
    errors = np.degrees(np.angle(np.exp(1j * (tr.phase_differences - lag))))
    largest = {tc: float(np.abs(errors[round(tc / DT)]).max()) for tc in check_times}
    fig, axes = plt.subplots(1, 2, figsize=(12, 3.6))
    axes[0].plot(tr.t, np.degrees(tr.output), lw=0.8, label=_indexed("x", n))
    axes[0].set(xlabel="t [s]", ylabel="x_i [deg]", title=f"outputs of the {n} oscillators")
    axes[1].plot(tr.t, errors, lw=0.8,
                 label=[f"θ{_sub(i + 1)} − θ{_sub(i)}" for i in range(1, n)])
    axes[1].set(xlabel="t [s]", ylabel=r"$\theta_i - \tilde{\theta}_i$ [deg]",
                title="phase errors (wrapped): each neighbour pair's difference − β")
    for ax in axes:
        _oscillator_legend(ax)
    fig.tight_layout()
    return LockingDemo(fig, tr, errors, largest)


_SUBSCRIPTS = str.maketrans("0123456789", "₀₁₂₃₄₅₆₇₈₉")


def _sub(i: int) -> str:
    """``i`` in subscript digits (x₁₂)."""
    return str(i).translate(_SUBSCRIPTS)


def _indexed(symbol: str, n: int) -> list[str]:
    """The labels x₁ … xₙ of ``n`` oscillators' lines."""
    return [f"{symbol}{_sub(i)}" for i in range(1, n + 1)]


def _oscillator_legend(ax) -> None:
    """A legend of one line per oscillator beside the axes, where it hides no line (up to 16
    oscillators)."""
    n = len(ax.lines)
    if n <= 16:
        ax.legend(fontsize="x-small", ncol=1 if n <= 8 else 2, handlelength=1.2,
                  loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)


@dataclass
class ConvergenceScan:
    """What :func:`convergence_scan` drew: μ (1/s) and the convergence times (s), one row per
    start."""

    figure: object
    mus: np.ndarray
    times: np.ndarray


def convergence_scan(mus=(0.5, 1.0, 2.0, 4.0, 8.0), starts=None, duration: float = 40.0,
                     amplitude_deg: float = 20.0) -> ConvergenceScan:
    """Convergence time (4.17, below 1 % of the amplitude) against μ on log axes, one grey line
    per start (initial phases, rad), with a 1/μ guide (thesis Fig. 4.3)."""
    import matplotlib.pyplot as plt

    mus = np.asarray(mus, dtype=float)
    starts = [np.zeros(3)] if starts is None else starts
    amp = math.radians(amplitude_deg)
    times = np.array([[convergence_run(float(mu), ph, np.zeros(len(ph) - 1), duration, amp)[1] for mu in mus]
                      for ph in starts])
    fig, ax = plt.subplots()
    for row in times:
        ax.loglog(mus, row, "o-", color="0.6", lw=0.8)
    ax.loglog(mus, 2.0 / mus, "k--", label="∝ 1/μ")
    ax.xaxis.set_minor_formatter(plt.NullFormatter())      # only the μ values as labels
    ax.set_xticks(mus, [f"{m:g}" for m in mus])
    ax.set(xlabel="μ [1/s]", ylabel="convergence time [s]",
           title=f"{len(starts[0])} oscillators, random initial phases")
    ax.legend()
    return ConvergenceScan(fig, mus, times)


@dataclass
class PeersDemo:
    """What :func:`peers_demo` drew: per model, the phase-lag error θ_1 − θ̃ over time (deg) and
    the largest |error| (deg) in the last second."""

    figure: object
    t: np.ndarray
    errors_deg: dict
    last_second_error_deg: dict


def peers_demo(frequency_hz: float = 1.0, phase_lag_deg: float = 120.0,
               amplitude_deg: float = 30.0, duration: float = 4.0, seed: int = 2) -> PeersDemo:
    """The four chain models (:data:`snakelab.cpg.MODELS`) with 3 oscillators from the same
    random phases at full amplitude (``start="steady"``): the phase-lag error and x_2 against
    x_1 in the last second."""
    import matplotlib.pyplot as plt

    lag = math.radians(phase_lag_deg)
    cmd = CPGCommand(frequency=2 * math.pi * frequency_hz, phase_lag=lag,
                     amplitude=math.radians(amplitude_deg))
    t = np.arange(0.0, duration, DT)
    phases = np.random.default_rng(seed).uniform(-math.pi, math.pi, 3)     # the same start for all
    errors, last_err = {}, {}
    fig, axes = plt.subplots(1, 2, figsize=(12, 4))
    for (name, cls), style, lw in zip(MODELS.items(), ("-", "--", "-.", ":"), (3.5, 2.5, 1.7, 1.4)):
        tr = cls(3, cmd, start="steady", phases=phases).run(t)
        errors[name] = np.degrees(np.angle(np.exp(1j * (tr.phase_differences[:, 0] - lag))))
        last = t > t[-1] - 1.0
        last_err[name] = float(np.abs(errors[name][last]).max())
        axes[0].plot(t, errors[name], style, lw=lw, label=name)
        xy = np.degrees(tr.output[last])
        axes[1].plot(xy[:, 0], xy[:, 1], style, lw=lw, label=name)
    axes[0].set(xlabel="t [s]", ylabel=r"$\theta_1 - \tilde{\theta}$ [deg]",
                title="phase-lag error, same random start")
    axes[1].set(xlabel="x₁ [deg]", ylabel="x₂ [deg]", aspect="equal", title="x₂ against x₁, last second")
    axes[0].legend()
    axes[1].legend(fontsize="small")
    return PeersDemo(fig, t, errors, last_err)


# -- chapter 4: the landscape -----------------------------------------------------------------
@dataclass
class LandscapeDemo:
    """What :func:`landscape_demo` drew.

    Attributes:
        figure: the matplotlib figure.
        final: final phase differences Θ(duration), rad, (k, 2).
        t: time, s, (T,).
        error: distance ‖Θ(t) − Θ̃‖ of each path, rad, (k, T).
    """

    figure: object
    final: np.ndarray
    t: np.ndarray
    error: np.ndarray


#: Interval of the dots on the paths of :func:`landscape_demo`, s.
LANDSCAPE_DOT_INTERVAL = 0.2


def landscape_demo(mu: float = 2.0, target1_deg: float = 40.0, target2_deg: float = 40.0,
                   duration: float = 2.0, seed: int = 4) -> LandscapeDemo:
    """V over (θ_1, θ_2) with the paths Θ(t) from 8 random starts, and their distance to Θ̃.

    In the phase differences the flow is Θ̇ = −μ·TTᵀ(Θ − Θ̃): μ multiplies the whole right-hand
    side, so the *shape* of every path is the same for all μ (and V's contours only change
    scale); μ sets how fast the state runs along it. The figure therefore shows time: dots on
    each path every :data:`LANDSCAPE_DOT_INTERVAL` s (left) and ‖Θ(t) − Θ̃‖ on a log scale
    beside the slowest mode's e^{−μλ₁t}, λ₁ = 1 for three oscillators (right).

    Args:
        mu: μ, 1/s.
        target1_deg: Θ̃_1, degrees.
        target2_deg: Θ̃_2, degrees.
        duration: s.
        seed: seed of the random starts.

    Returns:
        :class:`LandscapeDemo`.
    """
    import matplotlib.pyplot as plt

    tgt = np.radians([target1_deg, target2_deg])
    t1, t2, v = potential_grid(mu, tgt)
    starts = tgt + np.random.default_rng(seed).uniform(-math.pi, math.pi, (8, 2))
    t, paths = phase_difference_paths(mu, tgt, starts, duration)
    error = np.linalg.norm(paths - tgt, axis=2)
    dots = slice(None, None, max(1, int(round(LANDSCAPE_DOT_INTERVAL / (t[1] - t[0])))))
    fig, (ax, ax_err) = plt.subplots(1, 2, figsize=(12, 5), width_ratios=(1.2, 1))
    cs = ax.contourf(np.degrees(t1), np.degrees(t2), v, levels=20, cmap="viridis")
    fig.colorbar(cs, ax=ax, label="V [rad²/s]")
    for p in paths:
        ax.plot(*np.degrees(p).T, color="w", lw=1.0)
        ax.plot(*np.degrees(p[dots]).T, ".", color="w", ms=5)
        ax.plot(*np.degrees(p[0]), "o", color="w", ms=6, mfc="none")
    ax.plot(*np.degrees(tgt), "r*", ms=14, label=r"$\tilde{\Theta}$ (minimum)")
    ax.plot([], [], ".", color="w", mec="k", ms=8, label=f"every {LANDSCAPE_DOT_INTERVAL:g} s")
    ax.set(xlabel="θ₁ = φ₁ − φ₂ [deg]", ylabel="θ₂ = φ₂ − φ₃ [deg]",
           title=f"V(Θ) and paths of Θ(t), μ = {mu:g} /s, {duration:g} s")
    ax.legend(loc="upper right", fontsize="small", facecolor="0.8")
    ax_err.semilogy(t, np.degrees(error).T, color="tab:blue", lw=0.9, alpha=0.8)
    ax_err.semilogy(t, np.degrees(error[:, 0].max()) * np.exp(-mu * t), "k--", lw=1.0,
                    label=r"$\propto e^{-\mu\lambda_1 t}$, $\lambda_1 = 1$ (slowest mode)")
    ax_err.axhline(1.0, color="0.5", lw=0.6, ls=":")
    ax_err.set(xlabel="t [s]", ylabel=r"$\|\Theta(t) - \tilde{\Theta}\|$ [deg]",
               xlim=(0.0, duration), ylim=(1e-3, 500.0),
               title="distance to the minimum: μ sets the speed, not the path")
    ax_err.legend(loc="upper right", fontsize="small")
    fig.tight_layout()
    return LandscapeDemo(fig, paths[:, -1].copy(), t, error)


# -- chapter 4: convergence -------------------------------------------------------------------
@dataclass
class ConvergenceDemo:
    """What :func:`convergence_demo` drew: the figure, the trace and the convergence time (s)."""

    figure: object
    trace: CPGTrace
    convergence_time: float


def convergence_demo(mu: float = 2.0, a: float = 10.0, n: int = 4, amplitude_deg: float = 20.0,
                     duration: float | None = None, seed: int = 1) -> ConvergenceDemo:
    """A chain with Θ̃ = 0 started at rest from random phases: outputs and tolerance (4.17).

    Args:
        mu: μ, 1/s.
        a: filter gain a, 1/s.
        n: oscillators.
        amplitude_deg: amplitude set-point, degrees.
        duration: s (default 6 s under FAST, else 10 s).
        seed: seed of the random initial phases.

    Returns:
        :class:`ConvergenceDemo`; the convergence time is when the tolerance stays below 1 % of
        the amplitude (inf if it never does within ``duration``).
    """
    import matplotlib.pyplot as plt

    duration = (6.0 if FAST else 10.0) if duration is None else duration
    amp = math.radians(amplitude_deg)
    cmd = CPGCommand(frequency=2.0 * math.pi, phase_lag=0.0, amplitude=amp)
    phases = np.random.default_rng(seed).uniform(-math.pi, math.pi, n)
    cpg = GradientCPG(n, cmd, GradientCPGParams(mu=mu, a=a), start="rest", phases=phases)
    tr = cpg.run(np.arange(0.0, duration + DT / 2, DT))
    tol = convergence_tolerance(tr.output)
    tc = convergence_time(tr.t, tol, 0.01 * amp)
    fig, axes = plt.subplots(1, 2, figsize=(12, 3.8))
    axes[0].plot(tr.t, np.degrees(tr.output), lw=0.9, label=_indexed("x", n))
    axes[0].set(xlabel="t [s]", ylabel="x_i [deg]", title=f"{n} oscillators, μ = {mu:g} /s, a = {a:g} /s")
    _oscillator_legend(axes[0])
    axes[1].semilogy(tr.t, np.maximum(tol, 1e-9) / amp, label="tolerance")
    axes[1].axhline(0.01, color="k", ls="--", lw=0.8, label="1 %")
    if math.isfinite(tc):
        axes[1].axvline(tc, color="tab:red", lw=0.8, label=f"converged at {tc:.2f} s")
    axes[1].set(xlabel="t [s]", ylabel="tolerance (thesis eq. 4.17) / amplitude", ylim=(1e-6, 3))
    axes[1].legend(fontsize="small")
    fig.tight_layout()
    return ConvergenceDemo(fig, tr, tc)


# -- chapter 4: the erratum -------------------------------------------------------------------
@dataclass
class ErratumDemo:
    """What :func:`erratum_demo` drew: final Θ with the corrected and the printed matrices (rad)."""

    figure: object
    corrected: np.ndarray
    printed: np.ndarray


def erratum_demo(mu: float = 2.0, target1_deg: float = 40.0, target2_deg: float = 40.0,
                 duration: float = 4.0) -> ErratumDemo:
    """θ_1(t), θ_2(t) from Θ = 0 with the corrected and the printed A, B; the printed settle at Θ̃/μ."""
    import matplotlib.pyplot as plt

    tgt = np.radians([target1_deg, target2_deg])
    t, good = phase_difference_paths(mu, tgt, [[0.0, 0.0]], duration)
    _, bad = phase_difference_paths(mu, tgt, [[0.0, 0.0]], duration, printed=True)
    fig, ax = plt.subplots(figsize=(8, 3.6))
    for k, color in ((0, "tab:blue"), (1, "tab:orange")):
        ax.plot(t, np.degrees(good[0, :, k]), color=color, label=f"θ{k + 1}, corrected")
        ax.plot(t, np.degrees(bad[0, :, k]), "--", color=color, label=f"θ{k + 1}, printed")
        ax.axhline(np.degrees(tgt[k]), color=color, lw=0.6, ls=":")
    ax.set(xlabel="t [s]", ylabel="phase difference [deg]",
           title=f"μ = {mu:g} /s: printed matrices settle at "
                 r"$\tilde{\Theta}/\mu$ (dotted: $\tilde{\Theta}$)")
    ax.legend(fontsize="small", ncol=2)
    fig.tight_layout()
    return ErratumDemo(fig, good[0, -1].copy(), bad[0, -1].copy())


# -- chapter 5: switching ---------------------------------------------------------------------
@dataclass
class JumpFigure:
    """What :func:`jump_figure` drew: switch times (s) and the largest set-point jump (deg) of
    the closed form at each, per labelled new gait."""

    figure: object
    switch_times: np.ndarray
    jumps_deg: dict


def jump_figure(p0: SlitheringParams, changes: dict, switch_times) -> JumpFigure:
    """The largest jump over the joints, |φ(p1, t_s) − φ(p0, t_s)|, when the closed form switches
    from ``p0`` to each ``changes[label]`` at the times ``switch_times`` (s)."""
    import matplotlib.pyplot as plt

    ts = np.asarray(switch_times, dtype=float)
    jumps = {label: np.degrees(np.abs(joint_angles(p1, ts) - joint_angles(p0, ts)).max(axis=1))
             for label, p1 in changes.items()}
    fig, ax = plt.subplots(figsize=(8, 4), layout="constrained")
    for label, jump in jumps.items():
        ax.plot(ts, jump, label=label, lw=0.9)
    ax.set(xlabel="switch time t_s [s]", ylabel="largest set-point jump [deg]",
           title=f"closed-form switching, {p0.n_joints} joints")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), title="switch")   # beside the curves
    return JumpFigure(fig, ts, jumps)


def transition_params(frequency_hz: float = 1.0, amplitude_deg: float = 30.0,
                      bias_deg: float = 0.0,
                      base: SlitheringParams = SWITCH_BASE_GAIT) -> SlitheringParams:
    """The gait after the switch: ``base`` with ω, A and C from slider units."""
    return base.with_(temporal_frequency=2.0 * math.pi * frequency_hz,
                      amplitude=math.radians(amplitude_deg), bias=math.radians(bias_deg))


@dataclass
class TransitionDemo:
    """What :func:`transition_demo` drew and measured (degrees).

    Attributes:
        sinusoid_jump_deg: largest change of any joint's set-point in the switching step,
            closed-form controller.
        cpg_max_step_deg: largest change of any joint's set-point per 5 ms step after the switch,
            CPG controller.
        steady_step_deg: largest change per step of the closed form in steady state, new gait.
    """

    figure: object
    sinusoid_jump_deg: float
    cpg_max_step_deg: float
    steady_step_deg: float


def _transition_setpoints(t_switch: float, p1: SlitheringParams, after: float):
    """Set-points of both controllers around a switch from the base gait, and the numbers of
    :class:`TransitionDemo`: (t, sinusoid, CPG, switching step k, jump, CPG step, steady step)."""
    base = SWITCH_BASE_GAIT
    t, sin_sp = setpoints(SlitheringController(base), p1, t_switch, t_switch + after)
    _, cpg_sp = setpoints(CPGController(base, start="steady"), p1, t_switch, t_switch + after)
    d_sin, d_cpg = np.abs(np.diff(sin_sp, axis=0)), np.abs(np.diff(cpg_sp, axis=0))
    k = int(np.searchsorted(t[1:], t_switch - 1e-9))
    return (t, sin_sp, cpg_sp, d_sin, k, float(np.degrees(d_sin[k].max())),
            float(np.degrees(d_cpg[k:].max())), float(np.degrees(d_sin[k + 1:].max())))


def transition_demo(t_switch: float = 1.25, frequency_hz: float = 1.0, amplitude_deg: float = 30.0,
                    bias_deg: float = 0.0, after: float = 2.5) -> TransitionDemo:
    """Set-points when the base gait (A = 30°, ω = π, C = 0) switches at ``t_switch`` (s).

    The base gait is :data:`snakelab.tasks.SWITCH_BASE_GAIT`, that of thesis Figs. 4.5–4.7.
    """
    import matplotlib.pyplot as plt

    t_switch = check.real("t_switch", t_switch, 0.0, unit="s")
    p1 = transition_params(frequency_hz, amplitude_deg, bias_deg)
    t, sin_sp, cpg_sp, d_sin, k, jump, cpg_step, steady = _transition_setpoints(t_switch, p1, after)
    joint = int(d_sin[k].argmax())
    fig, ax = plt.subplots(figsize=(9, 3.6))
    ax.plot(t, np.degrees(sin_sp[:, joint]), color=CONTROLLER_COLORS["sinusoid"],
            label="sinusoid (closed form)")
    ax.plot(t, np.degrees(cpg_sp[:, joint]), color=CONTROLLER_COLORS["CPG"], label="CPG")
    ax.axvline(t_switch, color="k", lw=0.6, ls=":")
    ax.set(xlabel="t [s]", ylabel=f"set-point of joint {joint + 1} [deg]",
           title=f"switch at {t_switch:.2f} s: jump {jump:.1f}° (sinusoid), "
                 f"largest CPG step {cpg_step:.2f}°")
    ax.legend(fontsize="small")
    fig.tight_layout()
    return TransitionDemo(fig, jump, cpg_step, steady)


def transition_table(changes: dict, switch_times, after: float = 2.5) -> dict:
    """The numbers of :func:`transition_demo` for several switch times, without the figures.

    Args:
        changes: label → keyword arguments of :func:`transition_params` (the new gait).
        switch_times: s.
        after: s simulated after each switch.

    Returns:
        label → (sinusoid jumps, CPG largest steps), degrees, one per switch time.
    """
    table = {}
    for label, new in changes.items():
        p1 = transition_params(**new)
        rows = [_transition_setpoints(check.real("t_switch", ts, 0.0, unit="s"), p1, after)[5:7]
                for ts in switch_times]
        table[label] = ([r[0] for r in rows], [r[1] for r in rows])
    return table


@dataclass
class TorqueDemo:
    """What :func:`torque_demo` drew: the two runs and their peak-torque ratios (after ÷ before)."""

    figure: object
    cpg: SnakeRecord
    sinusoid: SnakeRecord
    cpg_ratio: float
    sinusoid_ratio: float


def torque_demo(t_switch: float = 6.5, frequency_hz: float = 0.6, amplitude_deg: float = 40.0,
                bias_deg: float = 0.0) -> TorqueDemo:
    """The planar snake of R7a switching from A = 40°, ω = π at ``t_switch`` (≥ 6 s), both controllers.

    The ratio is the peak |joint torque| in the second after the switch divided by the peak in
    the 2 s before (:func:`snakelab.analysis.transition_torque_ratio`, the largest joint's
    torque, as R7a). Both runs start
    from a straight body at rest, and that start-up costs several times the steady torque for
    about 4 s; a switch before 6 s would compare against it and flatter both controllers.
    """
    import matplotlib.pyplot as plt

    t_switch = check.real("t_switch", t_switch, 6.0, unit="s")
    p0 = PLANAR_TRANSITION_GAIT
    p1 = transition_params(frequency_hz, amplitude_deg, bias_deg, base=p0)
    recs = {"CPG": switched_run(CPGController(p0), p1, t_switch, t_switch + 2.0),
            "sinusoid": switched_run(SlitheringController(p0), p1, t_switch, t_switch + 2.0)}
    ratios = {k: transition_torque_ratio(r.t, r.torques, t_switch, joints="max")
              for k, r in recs.items()}
    fig, axes = plt.subplots(1, 2, figsize=(13, 3.8))
    for label, rec in (("sinusoid", recs["sinusoid"]), ("CPG", recs["CPG"])):
        m = rec.t > t_switch - 2.0
        color = CONTROLLER_COLORS[label]
        axes[0].plot(rec.t[m], np.abs(rec.torques[m]).max(axis=1), lw=0.8, color=color,
                     label=f"{label}: ratio {ratios[label]:.2f}")
        axes[1].plot(*rec.head_xy.T, color=color, label=f"head, {label}")
        axes[1].plot(*rec.head_xy[np.searchsorted(rec.t, t_switch)], "o", color=color, ms=4)
    axes[0].axvline(t_switch, color="k", lw=0.6, ls=":")
    axes[0].set(xlabel="t [s]", ylabel="max |joint torque| [N·m]", title="torque at the switch")
    axes[0].legend(fontsize="small")
    axes[1].set(aspect="equal", xlabel="x [m]", ylabel="y [m]", title="head trajectories (dot: switch)")
    axes[1].legend(fontsize="small")
    fig.tight_layout()
    return TorqueDemo(fig, recs["CPG"], recs["sinusoid"], ratios["CPG"], ratios["sinusoid"])


@dataclass
class RatioScan:
    """What :func:`torque_ratio_scan` drew: switch times (s) and the peak-torque ratios per
    controller (``"CPG"``, ``"sinusoid"``)."""

    figure: object
    switch_times: np.ndarray
    ratios: dict


def torque_ratio_scan(p0: SlitheringParams, p1: SlitheringParams, switch_times,
                      after: float = 1.5) -> RatioScan:
    """The peak-torque ratio (:func:`snakelab.analysis.transition_torque_ratio`, R7a) of the CPG
    and the closed-form controller switching from ``p0`` to ``p1`` at each of ``switch_times``
    (s); each run ends ``after`` s after its switch."""
    import matplotlib.pyplot as plt

    ts_all = np.asarray(switch_times, dtype=float)
    ratios = {}
    for label, make in (("CPG", CPGController), ("sinusoid", SlitheringController)):
        ratios[label] = [transition_torque_ratio(rec.t, rec.torques, ts)
                         for rec, ts in ((switched_run(make(p0), p1, ts, ts + after), ts)
                                         for ts in ts_all)]
    fig, ax = plt.subplots()
    for label in ("sinusoid", "CPG"):
        ax.plot(ts_all, ratios[label], "o-", color=CONTROLLER_COLORS[label], label=label)
    ax.set(xlabel="switch time [s]", ylabel="peak-torque ratio",
           title="planar snake, ω π → 1.2π: peak torque after ÷ before the switch")
    ax.legend()
    return RatioScan(fig, ts_all, ratios)


@dataclass
class LeaderDemo:
    """What :func:`follow_the_leader_demo` drew, per label (``"follow the leader"``, ``"all
    joints at once"``): the run, its peak-torque ratio and the tail's distance to the head's
    track (m) 1–2.5 s after the switch."""

    figure: object
    records: dict
    ratios: dict
    tail_offsets: dict


def follow_the_leader_demo(p0: SlitheringParams, p1: SlitheringParams,
                           t_switch: float = 8.0, after: float = 2.5) -> LeaderDemo:
    """One switch of the CPG controller from ``p0`` to ``p1``, with and without
    follow-the-leader: the largest joint torque and the tail's path around the switch."""
    import matplotlib.pyplot as plt

    ts = check.real("t_switch", t_switch, 0.0, unit="s")
    recs = {label: switched_run(CPGController(p0, follow_the_leader=ftl), p1, ts, ts + after)
            for label, ftl in (("follow the leader", True), ("all joints at once", False))}
    ratios, offsets = {}, {}
    for label, rec in recs.items():
        late = (rec.t > ts + 1.0) & (rec.t <= ts + after)
        offsets[label] = track_deviation(rec.head_xy[rec.t <= ts + after], rec.positions[late, -1])
        ratios[label] = transition_torque_ratio(rec.t, rec.torques, ts)
    fig, axes = plt.subplots(1, 2, figsize=(13, 3.8))
    for label, rec in recs.items():
        m = rec.t > ts - 2.0
        color = CONTROLLER_COLORS[label]
        axes[0].plot(rec.t[m], np.abs(rec.torques[m]).max(axis=1), lw=0.8, color=color,
                     label=label)
        axes[1].plot(*rec.positions[m, -1].T, color=color, label=f"tail, {label}")
    rec = recs["follow the leader"]
    m = rec.t > ts - 2.0
    axes[1].plot(*rec.head_xy[m].T, color="0.6", lw=0.6, label="head (follow the leader)")
    axes[1].plot(*rec.positions[np.searchsorted(rec.t, ts), -1], "ko", ms=4, label="tail at the switch")
    axes[0].axvline(ts, color="k", lw=0.6, ls=":")
    axes[0].set(xlabel="t [s]", ylabel="max |joint torque| [N·m]",
                title=f"CPG, A {math.degrees(p0.amplitude):.0f}° → {math.degrees(p1.amplitude):.0f}°")
    axes[1].set(aspect="equal", xlabel="x [m]", ylabel="y [m]", title="tail path around the switch")
    for ax in axes:
        ax.legend(fontsize="small")
    fig.tight_layout()
    return LeaderDemo(fig, recs, ratios, offsets)


@dataclass
class StartupFigure:
    """What :func:`startup_scan_figure` drew: the amplitudes (deg) and, per row key
    (``"startup_peak"``, ``"steady_peak"`` in N·m, ``"speed"`` in m/s), the values."""

    figure: object
    amplitude_deg: list
    values: dict


def startup_scan_figure(rows) -> StartupFigure:
    """The rows of :func:`snakelab.tasks.startup_scan`: peak torque in the first second and in
    the steady gait, and the settled speed, against the final amplitude (log axis)."""
    import matplotlib.pyplot as plt

    amps = [r["amplitude_deg"] for r in rows]
    values = {k: [r[k] for r in rows] for k in ("startup_peak", "steady_peak", "speed")}
    fig, axes = plt.subplots(1, 2, figsize=(12, 3.6))
    axes[0].plot(amps, values["startup_peak"], "o-", label="first second after the start")
    axes[0].plot(amps, values["steady_peak"], "s-", label="steady gait")
    axes[0].set(xlabel="final amplitude A [°]", ylabel="peak |joint torque| [N·m]", xscale="log")
    axes[0].legend(fontsize="small")
    axes[1].plot(amps, values["speed"], "o-")
    axes[1].set(xlabel="final amplitude A [°]", ylabel="speed once settled [m/s]", xscale="log")
    for ax in axes:
        ax.set_xticks(amps, [f"{a:g}" for a in amps])
        ax.minorticks_off()
    fig.suptitle("CPG start-up from a straight body at rest")
    fig.tight_layout()
    return StartupFigure(fig, amps, values)


@dataclass
class TorqueFigure:
    """What :func:`torque_figure` drew: times (s) and the largest |joint torque| (N·m)."""

    figure: object
    t: np.ndarray
    peak: np.ndarray


def torque_figure(record: SnakeRecord, t_switch: float | None = None) -> TorqueFigure:
    """The largest |joint torque| of a run over time, with the switch time dotted."""
    import matplotlib.pyplot as plt

    peak = np.abs(record.torques).max(axis=1)
    fig, ax = plt.subplots()
    ax.plot(record.t, peak)
    if t_switch is not None:
        ax.axvline(t_switch, color="k", ls=":")
    ax.set(xlabel="t [s]", ylabel="max |joint torque| [N·m]")
    return TorqueFigure(fig, record.t, peak)


__all__ = ["ConvergenceDemo", "ConvergenceScan", "ErratumDemo", "FilterFigure", "JumpFigure",
           "LandscapeDemo", "LeaderDemo", "LockingDemo", "PeersDemo", "RatioScan",
           "StartupFigure", "TorqueDemo", "TorqueFigure", "TransitionDemo", "convergence_demo",
           "convergence_scan", "erratum_demo", "filter_figure", "follow_the_leader_demo",
           "jump_figure", "landscape_demo", "locking_demo", "peers_demo", "startup_scan_figure",
           "torque_demo", "torque_figure", "torque_ratio_scan", "transition_demo",
           "transition_params", "transition_table"]
