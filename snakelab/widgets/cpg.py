"""Figures behind the interactive demos of course chapters 4 and 5 (thesis ch. 4, eqs. 4.1–4.17).

Like :mod:`snakelab.widgets.gait`, every ``*_demo`` function takes the plain numbers of the
notebook's sliders (degrees and Hz where the argument names say so), runs what it needs from
:mod:`snakelab.cpg`, :mod:`snakelab.control`, :mod:`snakelab.tasks` and :mod:`snakelab.analysis`,
draws one matplotlib figure and returns it with the numbers it shows, so that tests can check
the numbers and the notebook cell stays a thin ``ipywidgets.interact`` wrapper.

Chapter 4, the gradient-system CPG (§4.1–4.2, eqs. 4.1–4.17):

- :func:`landscape_demo` the potential V = (μ/2)‖Θ − Θ̃‖² over the two phase differences of a
  3-oscillator chain (:func:`snakelab.cpg.potential_grid`) and the paths Θ(t) that descend it
  (:func:`snakelab.cpg.phase_difference_paths`), contours and trajectories;
- :func:`convergence_demo` outputs and the synchronisation tolerance (4.17) from random phases
  for a slider μ and filter gain a;
- :func:`erratum_demo` the corrected matrices against the printed (4.12)–(4.13).

Chapter 5, smooth transitions (§4.3–4.4, Figs. 4.5–4.12):

- :func:`transition_params` the gait after a switch from slider units (base:
  :data:`snakelab.tasks.SWITCH_BASE_GAIT`);
- :func:`transition_demo` set-points of the closed-form ("sinusoid") controller against the CPG
  controller when the gait switches at a slider time;
- :func:`torque_demo` the same switch on the planar snake: joint torques and peak ratios
  (:func:`snakelab.analysis.transition_torque_ratio`).

Units: SI and radians inside; degrees and Hz only in arguments named ``*_deg`` / ``*_hz``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from snakelab import _validate as check
from snakelab.analysis import transition_torque_ratio
from snakelab.config import FAST
from snakelab.control import SlitheringController
from snakelab.control.cpg_controller import CPGController
from snakelab.cpg import (CPGCommand, CPGTrace, GradientCPG, GradientCPGParams, convergence_time,
                          convergence_tolerance, phase_difference_paths, potential_grid)
from snakelab.gait import SlitheringParams
from snakelab.sim2d import SnakeRecord
from snakelab.tasks import PLANAR_TRANSITION_GAIT, SWITCH_BASE_GAIT, setpoints, switched_run

DT = 0.005


# -- chapter 4: the landscape -----------------------------------------------------------------
@dataclass
class LandscapeDemo:
    """What :func:`landscape_demo` drew: the figure and the final phase differences (rad, (k, 2))."""

    figure: object
    final: np.ndarray


def landscape_demo(mu: float = 2.0, target1_deg: float = 40.0, target2_deg: float = 40.0,
                   duration: float = 2.0, seed: int = 4) -> LandscapeDemo:
    """Contours of V over (θ_1, θ_2) and the paths of Θ(t) from 8 random starts running down it."""
    import matplotlib.pyplot as plt

    tgt = np.radians([target1_deg, target2_deg])
    t1, t2, v = potential_grid(mu, tgt)
    starts = tgt + np.random.default_rng(seed).uniform(-math.pi, math.pi, (8, 2))
    _, paths = phase_difference_paths(mu, tgt, starts, duration)
    fig, ax = plt.subplots(figsize=(6, 5))
    cs = ax.contourf(np.degrees(t1), np.degrees(t2), v, levels=20, cmap="viridis")
    fig.colorbar(cs, ax=ax, label="V [rad²/s]")
    for p in paths:
        ax.plot(*np.degrees(p).T, color="w", lw=1.2)
        ax.plot(*np.degrees(p[0]), "o", color="w", ms=4)
    ax.plot(*np.degrees(tgt), "r*", ms=14, label="Θ̃ (minimum)")
    ax.set(xlabel="θ₁ = φ₁ − φ₂ [deg]", ylabel="θ₂ = φ₂ − φ₃ [deg]",
           title=f"V(Θ) and paths of Θ(t), μ = {mu:g} /s, {duration:g} s")
    ax.legend(loc="upper right", fontsize="small")
    return LandscapeDemo(fig, paths[:, -1].copy())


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
    axes[0].plot(tr.t, np.degrees(tr.output), lw=0.9)
    axes[0].set(xlabel="t [s]", ylabel="x_i [deg]", title=f"{n} oscillators, μ = {mu:g} /s, a = {a:g} /s")
    axes[1].semilogy(tr.t, np.maximum(tol, 1e-9) / amp)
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
           title=f"μ = {mu:g} /s: printed matrices settle at Θ̃/μ (dotted: Θ̃)")
    ax.legend(fontsize="small", ncol=2)
    fig.tight_layout()
    return ErratumDemo(fig, good[0, -1].copy(), bad[0, -1].copy())


# -- chapter 5: switching ---------------------------------------------------------------------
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


def transition_demo(t_switch: float = 1.25, frequency_hz: float = 1.0, amplitude_deg: float = 30.0,
                    bias_deg: float = 0.0, after: float = 2.5) -> TransitionDemo:
    """Set-points when the base gait (A = 30°, ω = π, C = 0) switches at ``t_switch`` (s).

    The base gait is :data:`snakelab.tasks.SWITCH_BASE_GAIT`, that of thesis Figs. 4.5–4.7.
    """
    import matplotlib.pyplot as plt

    t_switch = check.real("t_switch", t_switch, 0.0, unit="s")
    p1 = transition_params(frequency_hz, amplitude_deg, bias_deg)
    base = SWITCH_BASE_GAIT
    t, sin_sp = setpoints(SlitheringController(base), p1, t_switch, t_switch + after)
    _, cpg_sp = setpoints(CPGController(base, start="steady"), p1, t_switch, t_switch + after)
    d_sin, d_cpg = np.abs(np.diff(sin_sp, axis=0)), np.abs(np.diff(cpg_sp, axis=0))
    k = int(np.searchsorted(t[1:], t_switch - 1e-9))
    joint = int(d_sin[k].argmax())
    fig, ax = plt.subplots(figsize=(9, 3.6))
    ax.plot(t, np.degrees(sin_sp[:, joint]), label="sinusoid (closed form)")
    ax.plot(t, np.degrees(cpg_sp[:, joint]), label="CPG")
    ax.axvline(t_switch, color="k", lw=0.6, ls=":")
    ax.set(xlabel="t [s]", ylabel=f"set-point of joint {joint + 1} [deg]",
           title=f"switch at {t_switch:.2f} s: jump {np.degrees(d_sin[k].max()):.1f}° (sinusoid), "
                 f"largest CPG step {np.degrees(d_cpg[k:].max()):.2f}°")
    ax.legend(fontsize="small")
    fig.tight_layout()
    return TransitionDemo(fig, float(np.degrees(d_sin[k].max())), float(np.degrees(d_cpg[k:].max())),
                          float(np.degrees(d_sin[k + 1:].max())))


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
        axes[0].plot(rec.t[m], np.abs(rec.torques[m]).max(axis=1), lw=0.8,
                     label=f"{label}: ratio {ratios[label]:.2f}")
        line, = axes[1].plot(*rec.head_xy.T, label=f"head, {label}")
        axes[1].plot(*rec.head_xy[np.searchsorted(rec.t, t_switch)], "o", color=line.get_color(), ms=4)
    axes[0].axvline(t_switch, color="k", lw=0.6, ls=":")
    axes[0].set(xlabel="t [s]", ylabel="max |joint torque| [N·m]", title="torque at the switch")
    axes[0].legend(fontsize="small")
    axes[1].set(aspect="equal", xlabel="x [m]", ylabel="y [m]", title="head trajectories (dot: switch)")
    axes[1].legend(fontsize="small")
    fig.tight_layout()
    return TorqueDemo(fig, recs["CPG"], recs["sinusoid"], ratios["CPG"], ratios["sinusoid"])


__all__ = ["ConvergenceDemo", "ErratumDemo", "LandscapeDemo", "TorqueDemo",
           "TransitionDemo", "convergence_demo", "erratum_demo", "landscape_demo",
           "torque_demo", "transition_demo", "transition_params"]
