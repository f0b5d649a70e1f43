"""Figures behind the notebooks' interactive demos (course chapters 0–3).

Every ``*_demo`` function takes plain numbers (the values of the notebook's sliders, angles in
degrees as the labels say), runs what it needs from :mod:`snakelab.gait`, :mod:`snakelab.tasks`
and :mod:`snakelab.analysis`, draws one matplotlib figure and returns it together with the
numbers it shows, so that the tests can check the numbers and the notebook cell stays a thin
``ipywidgets.interact`` wrapper. Durations default to short runs under ``snakelab.config.FAST``.
The runs are :func:`snakelab.tasks.run_gait`; the measurements those of the report (R1–R3):
the turning radius is :func:`snakelab.analysis.turning_circle` (the head's path over whole
periods), the head yaw :func:`snakelab.analysis.yaw_amplitude`. Only the settling time is the
demos' own: 1 s (a third of very short runs), so that a run of a few seconds still shows it.

- :func:`draw_hierarchy` the controller hierarchy of thesis Fig. 6.1 (chapter 0);
- :func:`gait_demo` body shape, joint angles and a short run of the slithering gait (ch. 1,
  thesis §3.1, eqs. 3.5–3.8);
- :func:`radius_experiment`, :func:`steering_demo` bias steering against the radius theory
  (ch. 2, §3.2, eqs. 3.9–3.16);
- :func:`head_yaw_experiment`, :func:`head_demo` body regulation and head compensation
  (ch. 3, §3.3–3.4, Figs. 3.5 and 3.8).

Units: SI and radians inside, degrees only in the arguments whose names end in ``_deg``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from snakelab.analysis import forward_speed, turning_circle
from snakelab.config import FAST
from snakelab.gait import (SlitheringParams, bias_for_radius, chain_pose, joint_angles,
                           turning_radius, turning_radius_printed)
from snakelab.sim2d import SnakeParams, SnakeRecord, plot_top_view
from snakelab.tasks import head_yaw_amplitude, run_gait

#: Module length of the planar snake, m (SnakeParams' default).
MODULE_LENGTH = SnakeParams().module_length


def _settle(duration: float, settle: float = 1.0) -> float:
    """The demos' settling time: ``settle`` s, or 1/3 of a very short run, s."""
    return min(settle, duration / 3.0)


def _turning_circle(record: SnakeRecord, period: float):
    """The turning circle of a demo run (head path, whole periods after the settling time)."""
    return turning_circle(record.t, record.head_xy, period, _settle(record.t[-1]))


# -- chapter 0 --------------------------------------------------------------------------------
HIERARCHY = [
    ("sensors", "camera,\nproximity, DVS", "sim2d"),
    ("encoders", "Poisson rate,\nIF, DVS pool", "coding"),
    ("SNN controllers", "LIF + R-STDP,\nreward: dopamine", "snn, tasks"),
    ("decoder", "spikes → bias C,\nspeed ω", "coding"),
    ("selection", "which sub-\ncontroller wins", "control"),
    ("CPG", "gradient chain,\nsmooth changes", "cpg"),
    ("joint targets", "PD servos,\ntorque limits", "gait, control"),
    ("physics", "pymunk 2-D,\nMuJoCo 3-D", "sim2d, sim3d"),
]


def draw_hierarchy(ax=None):
    """Draw the controller hierarchy (thesis Fig. 6.1) as boxes and arrows; returns the figure.

    Each box shows the stage, what it does and the snakelab subpackage that implements it;
    an arrow from the physics back to the sensors closes the loop through the world.
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

    if ax is None:
        _, ax = plt.subplots(figsize=(12, 3.2))
    n = len(HIERARCHY)
    w, h, gap = 1.25, 1.1, 0.35
    colors = plt.cm.viridis(np.linspace(0.15, 0.85, n))
    for k, (name, what, pkg) in enumerate(HIERARCHY):
        x = k * (w + gap)
        ax.add_patch(FancyBboxPatch((x, 0), w, h, boxstyle="round,pad=0.04", fc=colors[k],
                                    alpha=0.35, ec="k"))
        ax.text(x + w / 2, 0.80 * h, name, ha="center", va="center", fontsize=9, weight="bold")
        ax.text(x + w / 2, 0.45 * h, what, ha="center", va="center", fontsize=7)
        ax.text(x + w / 2, 0.10 * h, f"snakelab.{pkg}" if "," not in pkg else pkg,
                ha="center", va="center", fontsize=7, family="monospace")
        if k < n - 1:
            ax.add_patch(FancyArrowPatch((x + w + 0.04, h / 2), (x + w + gap - 0.04, h / 2),
                                         arrowstyle="-|>", mutation_scale=12))
    right = (n - 1) * (w + gap) + w / 2
    ax.add_patch(FancyArrowPatch((right, -0.05), (w / 2, -0.05), connectionstyle="arc3,rad=-0.12",
                                 arrowstyle="-|>", mutation_scale=12, color="tab:gray"))
    ax.text(right / 2 + w / 4, -1.05, "world state: target, walls, obstacles", ha="center",
            fontsize=8, color="tab:gray")
    ax.set_xlim(-0.2, n * (w + gap))
    ax.set_ylim(-1.5, h + 0.25)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title("The controller hierarchy, one control step every 50 ms")
    return ax.figure


# -- chapter 1 --------------------------------------------------------------------------------
@dataclass
class GaitDemo:
    """What :func:`gait_demo` drew: the figure, the gait, the run and its net speed (m/s)."""

    figure: object
    params: SlitheringParams
    record: SnakeRecord
    speed: float


def gait_params(amplitude_deg: float = 40.0, frequency_hz: float = 0.75,
                phase_lag_deg: float = 40.0, startup_rate: float = 0.0) -> SlitheringParams:
    """The slithering gait from slider units (degrees, Hz, 1/s)."""
    return SlitheringParams(amplitude=math.radians(amplitude_deg),
                            temporal_frequency=2.0 * math.pi * frequency_hz,
                            phase_lag=math.radians(phase_lag_deg), startup_rate=startup_rate)


def gait_demo(amplitude_deg: float = 40.0, frequency_hz: float = 0.75, phase_lag_deg: float = 40.0,
              startup_rate: float = 0.0, duration: float | None = None) -> GaitDemo:
    """Body shape, joint angles over time and a short simulated run of the slithering gait.

    Args:
        amplitude_deg: A, degrees.
        frequency_hz: ω/2π, Hz.
        phase_lag_deg: β, degrees.
        startup_rate: λ, 1/s (0 = no start-up damping).
        duration: simulated time, s (default 3 s under FAST, else 8 s).
    """
    import matplotlib.pyplot as plt

    duration = (3.0 if FAST else 8.0) if duration is None else duration
    p = gait_params(amplitude_deg, frequency_hz, phase_lag_deg, startup_rate)
    rec = run_gait(p, duration)
    t = np.linspace(0.0, duration, 400)
    phi = joint_angles(p, t)
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    pos, _ = chain_pose((0.0, 0.0, 0.0), joint_angles(p, duration), MODULE_LENGTH)
    axes[0].plot(pos[:, 0], pos[:, 1], "o-", color="tab:green")
    axes[0].plot(*pos[0], "o", color="tab:red", label="head")
    axes[0].set_aspect("equal", adjustable="datalim")
    axes[0].set(title=f"body shape at t = {duration:.1f} s", xlabel="x [m]", ylabel="y [m]")
    axes[0].legend(fontsize="small")
    for i in (0, p.n_joints // 2, p.n_joints - 1):
        axes[1].plot(t, np.degrees(phi[:, i]), label=f"joint {i + 1}")
    axes[1].set(title="commanded joint angles", xlabel="t [s]", ylabel="φ [deg]")
    axes[1].legend(fontsize="small")
    plot_top_view(rec, ax=axes[2], snapshots=3, trajectory="com")
    moving = p.temporal_frequency > 0 and duration >= p.period
    speed = forward_speed(rec.t, rec.com_xy, p.period) if moving else float("nan")
    axes[2].set_title(f"simulated run, net speed {speed:.2f} m/s")
    fig.tight_layout()
    return GaitDemo(fig, p, rec, speed)


# -- chapter 2 --------------------------------------------------------------------------------
@dataclass
class RadiusExperiment:
    """Wanted radii (m), the bias used (rad) and the radius measured in the simulation (m)."""

    wanted: np.ndarray
    bias: np.ndarray
    measured: np.ndarray
    reference: str


def radius_experiment(radii, amplitude_deg: float = 30.0, reference: str = "mean",
                      duration: float | None = None) -> RadiusExperiment:
    """Steer with C = bias_for_radius(r, …, reference) for every wanted r and measure the circle.

    The measured radius is signed (+ = left), :func:`snakelab.analysis.turning_circle` of the
    head's path after the settling time.

    Args:
        radii: wanted signed radii, m.
        amplitude_deg: A, degrees (β = 2π/9 and ω = 1.5π as in the thesis's experiments).
        reference: which effective length picks the bias: ``"mean"`` or ``"head"``.
        duration: simulated time per run, s (default 4 s under FAST, else 12 s).
    """
    duration = (4.0 if FAST else 12.0) if duration is None else duration
    wanted = np.asarray(radii, dtype=float)
    base = SlitheringParams(amplitude=math.radians(amplitude_deg))
    biases, measured = [], []
    for r in wanted:
        c = bias_for_radius(float(r), base.amplitude, base.phase_lag, base.n_joints, MODULE_LENGTH,
                            reference=reference)
        p = base.with_(bias=c)
        biases.append(c)
        measured.append(_turning_circle(run_gait(p, duration), p.period).radius)
    return RadiusExperiment(wanted, np.array(biases), np.array(measured), reference)


@dataclass
class SteeringDemo:
    """What :func:`steering_demo` drew; radii in m, bias in rad."""

    figure: object
    bias: float
    predicted: float
    printed: float
    measured: float


def steering_demo(radius: float = 3.0, amplitude_deg: float = 30.0,
                  duration: float | None = None) -> SteeringDemo:
    """Pick the bias for a wanted radius, simulate, and draw the predicted and the driven circle.

    Args:
        radius: wanted signed radius, m (positive = left).
        amplitude_deg: A, degrees.
        duration: simulated time, s (default 4 s under FAST, else 12 s).
    """
    import matplotlib.pyplot as plt

    duration = (4.0 if FAST else 12.0) if duration is None else duration
    base = SlitheringParams(amplitude=math.radians(amplitude_deg))
    args = (base.amplitude, base.phase_lag, base.n_joints, MODULE_LENGTH)
    c = bias_for_radius(radius, *args)
    p = base.with_(bias=c)
    rec = run_gait(p, duration)
    predicted = turning_radius(c, *args)
    printed = turning_radius_printed(c, *args)
    circle = _turning_circle(rec, p.period)
    measured, fit = circle.radius, circle.fit
    fig, ax = plt.subplots(figsize=(6, 5.5))
    plot_top_view(rec, ax=ax, snapshots=2, trajectory="head")
    ang = np.linspace(0, 2 * np.pi, 200)
    ax.plot(*(fit.center[:, None] + abs(predicted) * np.stack([np.cos(ang), np.sin(ang)])), "--",
            color="tab:orange", label=f"predicted r = {predicted:.2f} m")
    ax.legend(loc="best", fontsize="small")
    ax.set_title(f"C = {math.degrees(c):.2f}°: measured r = {measured:.2f} m "
                 f"(printed (3.16): {printed:.1f} m)", fontsize=10)
    return SteeringDemo(fig, c, predicted, printed, measured)


# -- chapter 3 --------------------------------------------------------------------------------
def head_yaw_experiment(settings, duration: float | None = None, bias: float = 0.0) -> np.ndarray:
    """Head-yaw amplitude (deg) for each (p_head, p_tail, compensation) in ``settings``.

    The gait is the thesis's (A = 40°, β = 2π/9, ω = 1.5π) with the given bias (rad); the
    amplitude is :func:`snakelab.tasks.head_yaw_amplitude` over the whole periods after 1 s of
    settling.
    """
    duration = (4.0 if FAST else 10.0) if duration is None else duration
    out = []
    for p_head, p_tail, comp in settings:
        p = SlitheringParams(p_head=p_head, p_tail=p_tail, head_compensation=bool(comp), bias=bias)
        amp, _ = head_yaw_amplitude(p, duration, settle=_settle(duration))
        out.append(math.degrees(amp))
    return np.array(out)


@dataclass
class HeadDemo:
    """What :func:`head_demo` drew: the figure, the run and the head-yaw amplitude (deg)."""

    figure: object
    record: SnakeRecord
    amplitude_deg: float


def head_demo(p_head: float = 1.0, p_tail: float = 1.0, compensation: bool = False,
              duration: float | None = None) -> HeadDemo:
    """Head yaw over time (world frame) for a body-regulation setting, compensation on or off.

    Args:
        p_head, p_tail: body-regulation factors at the first and the last joint, in [0, 1].
        compensation: drive joint 1 with the head-compensation angle.
        duration: simulated time, s (default 4 s under FAST, else 10 s).
    """
    import matplotlib.pyplot as plt

    duration = (4.0 if FAST else 10.0) if duration is None else duration
    p = SlitheringParams(p_head=p_head, p_tail=p_tail, head_compensation=bool(compensation))
    amp_rad, rec = head_yaw_amplitude(p, duration, settle=_settle(duration))
    amp = math.degrees(amp_rad)
    fig, axes = plt.subplots(1, 2, figsize=(12, 3.8))
    axes[0].plot(rec.t, np.degrees(rec.head_yaw), label="head")
    axes[0].plot(rec.t, np.degrees(rec.yaw.mean(axis=1)), "--", label="mean of all modules")
    axes[0].set(xlabel="t [s]", ylabel="yaw [deg]",
                title=f"head yaw: amplitude {amp:.1f}° (p_head={p_head:.2f}, p_tail={p_tail:.2f}, "
                      f"compensation {'on' if compensation else 'off'})")
    axes[0].title.set_fontsize(9)
    axes[0].legend(fontsize="small")
    plot_top_view(rec, ax=axes[1], snapshots=3, trajectory="head")
    fig.tight_layout()
    return HeadDemo(fig, rec, amp)


__all__ = ["GaitDemo", "HIERARCHY", "HeadDemo", "MODULE_LENGTH", "RadiusExperiment",
           "SteeringDemo", "draw_hierarchy", "gait_demo", "gait_params", "head_demo",
           "head_yaw_experiment", "radius_experiment", "steering_demo"]
