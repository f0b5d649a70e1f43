"""Figures and videos behind course chapter 12, the 3-D modular snake (thesis ch. 7, eq. 7.1).

Every function takes plain numbers (slider units: degrees, Hz, as the argument names say),
runs what it needs from :mod:`snakelab.gait`, :mod:`snakelab.tasks` (the runs:
:func:`~snakelab.tasks.run_gait_3d`, :func:`~snakelab.tasks.switched_run_3d`) and
:mod:`snakelab.analysis` (what a run did: :func:`~snakelab.analysis.locomotion_speeds`,
:func:`~snakelab.analysis.head_roll_turns`, :func:`~snakelab.analysis.transition_torque_ratio`),
and returns a figure or an animation together with the numbers it shows, so that the tests
can check the numbers and the notebook cells stay thin. Durations and frame counts are small
under :data:`snakelab.config.FAST`. Rendering is off-screen (``MUJOCO_GL``, chosen when
:mod:`snakelab.sim3d` is imported).

- :func:`frames_animation` a matplotlib animation of rendered frames (``animation_html``);
- :func:`robot_figure` the robot seen from the tracking and the head camera;
- :func:`gait_angles_figure` the joint angles of (7.1) over time;
- :func:`gait3d_params`, :func:`gait3d_demo` a gait from slider values and its short run;
- :func:`com_paths_figure`, :func:`body_path_figure` where runs went: the centre of mass
  relative to its start, or one run's path with the body at the end;
- :func:`transition_demo` one gait switch, sinusoid against CPG, summed torque (R7b);
  :func:`ratios_figure` the worst ratios of the R7b measurement per case.

Units: SI and radians inside, degrees only in arguments whose names end in ``_deg``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from snakelab import _validate as check
from snakelab.analysis import (LocomotionSpeeds, head_roll_turns, locomotion_speeds,
                               transition_torque_ratio)
from snakelab.config import FAST
from snakelab.control import CPG3DController, Gait3DController
from snakelab.gait import Gait3DParams, gait3d_joint_angles, gait3d_preset
from snakelab.sim3d import Snake3DRecord
from snakelab.tasks import (TRANSITION_3D_PERIOD, Environment, Locomotion3D, RecordOptions,
                            run_gait_3d, switch_times, switched_run_3d, transitions_3d)
from snakelab.widgets.cpg import CONTROLLER_COLORS  # one palette for the planar and 3-D switches

GAITS: tuple[str, ...] = ("slithering", "rolling", "sidewinding")


def frames_animation(frames, fps: float = 5.0, title: str = ""):
    """A matplotlib animation of ``frames`` (F, H, W, 3); show it with
    ``HTML(snakelab.sim2d.animation_html(a))`` (works offline)."""
    import matplotlib.pyplot as plt
    from matplotlib import animation

    frames = np.asarray(frames)
    if frames.ndim != 4 or frames.shape[0] == 0:
        raise ValueError(f"frames must have shape (F, H, W, 3) with F ≥ 1, got {frames.shape}")
    fps = check.real("fps", fps, 0.0, 100.0, lo_open=True, unit="Hz")
    h, w = frames.shape[1:3]
    fig, ax = plt.subplots(figsize=(w / 80, h / 80))
    im = ax.imshow(frames[0])
    ax.set_axis_off()
    if title:
        ax.set_title(title, fontsize=9)
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.0, top=0.88 if title else 1.0)

    def update(i):
        im.set_data(frames[i])
        return [im]

    anim = animation.FuncAnimation(fig, update, frames=frames.shape[0], interval=1000.0 / fps,
                                   blit=True)
    plt.close(fig)
    return anim


def robot_figure(width: int = 320, height: int = 240, duration: float = 1.0):
    """The robot after ``duration`` s of sidewinding, from the tracking and the head camera."""
    import matplotlib.pyplot as plt

    env = Environment(Locomotion3D(), Gait3DController(gait3d_preset("sidewinding")),
                      record=RecordOptions.off())
    try:
        env.run(duration)
        views = {c: env.body.sim.render(c, width=width, height=height) for c in ("tracking", "head")}
    finally:
        if env.body is not None:
            env.body.sim.close()
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for ax, (cam, img) in zip(axes, views.items()):
        ax.imshow(img)
        ax.set_axis_off()
        ax.set_title(f"camera '{cam}'")
    fig.tight_layout()
    return fig


def gait_angles_figure(params: Gait3DParams, duration: float = 2 * 8 / 3, title: str = ""):
    """Lateral and dorsal joint angles of (7.1) over ``duration`` s as two colour maps, each
    on its own scale (its title gives the range).

    Each panel's y axis is labelled with the joint numbers n of its own group (odd or even,
    depending on ``params.first_lateral``); ``title`` goes above both panels.
    """
    import matplotlib.pyplot as plt

    t = np.linspace(0.0, duration, 200)
    phi = np.degrees(gait3d_joint_angles(params, t))
    lat = params.lateral_mask
    idx = np.arange(1, params.n_joints + 1)
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.6), layout="constrained")
    for ax, mask, name in ((axes[0], lat, "lateral (yaw)"), (axes[1], ~lat, "dorsal (pitch)")):
        # a scale per panel: slithering's 7.5° dorsal wave was a faint pastel on the lateral
        # wave's ±30° (found by a student)
        lim = max(float(np.abs(phi[:, mask]).max()) if mask.any() else 0.0, 1.0)
        im = ax.imshow(phi[:, mask].T, aspect="auto", origin="lower", cmap="coolwarm",
                       vmin=-lim, vmax=lim, extent=(0, duration, 0.5, mask.sum() + 0.5))
        ax.set_yticks(np.arange(1, mask.sum() + 1), [str(i) for i in idx[mask]])
        ax.set(xlabel="t [s]", ylabel="joint n", title=f"{name} joints (±{lim:.0f}°)")
        fig.colorbar(im, ax=ax, label="φ [deg]")
    if title:
        fig.suptitle(title)
    return fig


def gait3d_params(gait: str = "sidewinding", amplitude_deg: float = 30.0,
                  frequency_hz: float = 0.375, phase_offset_deg: float | None = None,
                  waves: float = 1.0) -> Gait3DParams:
    """A preset gait from slider units; ``phase_offset_deg`` overrides the preset's δ."""
    p = gait3d_preset(gait, amplitude=math.radians(amplitude_deg),
                      frequency=2.0 * math.pi * frequency_hz, waves=waves)
    return p if phase_offset_deg is None else p.with_(phase_offset=math.radians(phase_offset_deg))


@dataclass
class Gait3DDemo:
    """What :func:`gait3d_demo` drew: the figure, the gait, the run and its speeds."""

    figure: object
    params: Gait3DParams
    record: Snake3DRecord
    speeds: LocomotionSpeeds
    roll_turns: float


def gait3d_demo(gait: str = "sidewinding", amplitude_deg: float = 30.0,
                frequency_hz: float = 0.375, phase_offset_deg: float | None = None,
                duration: float | None = None) -> Gait3DDemo:
    """A short re-simulation of a gait: the path seen from above and the speeds.

    Args:
        gait: ``"slithering"``, ``"rolling"`` or ``"sidewinding"``.
        amplitude_deg: lateral amplitude A, degrees.
        frequency_hz: ω/2π, Hz.
        phase_offset_deg: δ, degrees (None: the preset's).
        duration: s (default: 1 s + one period under FAST, 1 s + three periods otherwise).
    """
    import matplotlib.pyplot as plt

    p = gait3d_params(gait, amplitude_deg, frequency_hz, phase_offset_deg)
    period = 1.0 / frequency_hz
    if duration is None:
        duration = 1.0 + (1.0 if FAST else 3.0) * period + 0.1
    rec = run_gait_3d(p, duration)
    window = min(period, duration - 1.0 - 0.05)
    speeds = locomotion_speeds(rec.t, rec.com[:, :2], rec.body_axis, 1.0, window=window)
    turns = head_roll_turns(rec.head_quat)
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    fig, ax = plt.subplots(figsize=(7.5, 4.5), layout="constrained")
    pos = rec.module_positions
    # the body at five times, coloured by the time (the colour bar is the key)
    when = ScalarMappable(Normalize(rec.t[0], rec.t[-1]), cmap="viridis")
    for k in np.linspace(0, len(rec.t) - 1, 5).astype(int):
        ax.plot(pos[k, :, 0], pos[k, :, 1], "-", color=when.to_rgba(rec.t[k]), lw=2)
        ax.plot(*pos[k, 0, :2], "o", color="tab:red", ms=4)
    ax.plot([], [], "o", color="tab:red", ms=4, label="head")
    ax.plot(rec.com[:, 0], rec.com[:, 1], "k--", lw=1, label="centre of mass")
    ax.set(aspect="equal", xlabel="x [m]", ylabel="y [m]",
           title=f"{gait}: along {100 * speeds.along:.1f} cm/s, sideways "
                 f"{100 * speeds.sideways:.1f} cm/s, head roll {turns:.1f} turns")
    ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.02, 1.0))
    fig.colorbar(when, ax=ax, label="time of each body shape [s]", location="bottom",
                 shrink=0.6, aspect=30)
    return Gait3DDemo(fig, p, rec, speeds, turns)


def transition_demo(gait: str = "rolling", switch: str = "amplitude", switch_phase: float = 0.0):
    """One R7b switch (A 20° → 40° or f 0.375 → 0.75 Hz), sinusoid against CPG.

    Args:
        gait: ``"rolling"`` or ``"sidewinding"``.
        switch: ``"amplitude"`` or ``"frequency"``.
        switch_phase: where in the base period the switch falls, in [0, 1).

    Returns:
        (figure, {"sinusoid": ratio, "CPG": ratio}) with the peak-torque ratios of R7b.
    """
    import matplotlib.pyplot as plt

    cases = transitions_3d()
    if (gait, switch) not in cases:
        raise ValueError(f"(gait, switch) must be one of {sorted(cases)}, got {(gait, switch)!r}")
    switch_phase = check.real("switch_phase", switch_phase, 0.0, 1.0)
    p0, p1 = cases[(gait, switch)]
    period = TRANSITION_3D_PERIOD
    ts = switch_times(1, first=2.0 * period + switch_phase * period)[0]
    fig, ax = plt.subplots(figsize=(8, 3.6))
    ratios = {}
    # the period before the switch, whose largest peak each ratio divides by, in the view
    ax.axvspan(-period, 0.0, color="0.93", lw=0, label="the period before (the ratio's base)")
    for label, ctrl in (("sinusoid", Gait3DController(p0)),
                        ("CPG", CPG3DController(p0, start="steady"))):
        rec = switched_run_3d(ctrl, p1, ts)
        ratios[label] = transition_torque_ratio(rec.t, rec.summed_torque_peak, ts, joints="sum",
                                                reference=(-period, 0.0), tolerance=1e-9)
        m = rec.t > ts - period - 0.3
        ax.plot(rec.t[m] - ts, rec.summed_torque_peak[m], color=CONTROLLER_COLORS[label],
                label=f"{'sinusoid (closed form)' if label == 'sinusoid' else label}: "
                      f"ratio {ratios[label]:.2f}")
    ax.axvline(0.0, color="k", lw=0.6, ls=":")
    ax.set(xlabel="time since the switch [s]", ylabel="peak Σ|τ| per step [N·m]",
           title=f"{gait}, {switch} switch at {ts:.2f} s")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig, ratios


@dataclass
class PathsFigure:
    """What :func:`com_paths_figure` drew: each run's centre-of-mass displacement from its start
    (m, (k, 2)), by name."""

    figure: object
    paths: dict


def com_paths_figure(records: dict, duration_label: str | None = None) -> PathsFigure:
    """The centre of mass of each run (name → :class:`~snakelab.sim3d.Snake3DRecord`) relative
    to its start, seen from above, with a dot at the end."""
    import matplotlib.pyplot as plt

    paths = {name: rec.com[:, :2] - rec.com[0, :2] for name, rec in records.items()}
    if duration_label is None:
        duration_label = f"{max(rec.t[-1] for rec in records.values()):.0f} s"
    fig, ax = plt.subplots(figsize=(7, 5.5))
    for name, path in paths.items():
        line, = ax.plot(*path.T, label=name)
        ax.plot(*path[-1], "o", color=line.get_color())
    ax.plot(0.0, 0.0, "k+", ms=12, mew=2, label="start")
    ax.set(aspect="equal", adjustable="datalim", xlabel="Δx [m]", ylabel="Δy [m]",
           title=f"centre of mass over {duration_label}, relative to its start (dot: end)\n"
                 "at t = 0 the body lies along x, head towards +x")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0))
    return PathsFigure(fig, paths)


def body_path_figure(record: Snake3DRecord):
    """One run seen from above: the path of the centre of mass and the body at the end, its
    head marked red."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    ax.plot(record.com[:, 0], record.com[:, 1], label="centre of mass")
    ax.plot(record.module_positions[-1, :, 0], record.module_positions[-1, :, 1], "o-",
            label="body at the end")
    # the head, as in the lecture's figures (which end is "left" depends on it)
    ax.plot(*record.module_positions[-1, 0, :2], "o", color="tab:red", ms=7, label="head")
    ax.set_aspect("equal")
    ax.set(xlabel="x [m]", ylabel="y [m]")
    ax.legend()
    return fig


@dataclass
class RatiosFigure:
    """What :func:`ratios_figure` drew: the (gait, switch) cases and the worst peak-torque ratio
    of each per controller (``"sinusoid"``, ``"CPG"``)."""

    figure: object
    cases: list
    worst: dict


def ratios_figure(data: dict, limit: float = 1.5) -> RatiosFigure:
    """Bars of the worst peak-torque ratio per case and controller, from a measurement keyed
    (gait, switch, controller) → {"ratios": [...], ...} (the form of the R7b experiment)."""
    import matplotlib.pyplot as plt

    cases = sorted({key[:2] for key in data})
    worst = {label: [max(data[c + (label,)]["ratios"]) for c in cases] for label in ("sinusoid", "CPG")}
    n_times = len(data[cases[0] + ("CPG",)]["ratios"])
    x = np.arange(len(cases))
    fig, ax = plt.subplots()
    for dx, label in ((-0.2, "sinusoid"), (0.2, "CPG")):
        ax.bar(x + dx, worst[label], 0.4, label=label, color=CONTROLLER_COLORS[label])
    ax.axhline(limit, color="k", ls="--", lw=0.8, label=f"limit {limit:g}")
    ax.set_xticks(x, [f"{g}\n{s}" for g, s in cases])
    ax.set(ylabel="worst peak-torque ratio", title=f"worst of {n_times} switch times per case")
    ax.legend()
    return RatiosFigure(fig, cases, worst)


__all__ = ["GAITS", "Gait3DDemo", "PathsFigure", "RatiosFigure", "body_path_figure",
           "com_paths_figure", "frames_animation", "gait3d_demo", "gait3d_params",
           "gait_angles_figure", "ratios_figure", "robot_figure", "transition_demo"]
