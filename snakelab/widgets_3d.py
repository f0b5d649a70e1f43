"""Figures, videos and measurements behind course chapter 12, the 3-D modular snake (thesis ch. 7).

Every function takes plain numbers (slider units: degrees, Hz, as the argument names say),
runs what it needs from :mod:`snakelab.gait`, :mod:`snakelab.sim3d` and :mod:`snakelab.control`,
and returns a figure or an animation together with the numbers it shows, so that the tests
can check the numbers and the notebook cells stay thin. Durations and frame counts are small
under :data:`snakelab.config.FAST`. Rendering is off-screen (``MUJOCO_GL``, chosen when
:mod:`snakelab.sim3d` is imported).

- :func:`simulate_gait` a run of the closed-form or the CPG controller, optionally with frames;
- :func:`sideways_speed`, :func:`head_roll_turns` what a run did: speed across the body axis,
  turns of the head about its own long axis (rolling turns it, sidewinding does not);
- :func:`frames_animation` a matplotlib animation of rendered frames (``.to_jshtml()``);
- :func:`robot_figure` the robot seen from the tracking and the head camera;
- :func:`gait_angles_figure` the joint angles of (7.1) over time;
- :func:`gait3d_params`, :func:`gait3d_demo` a gait from slider values and its short run;
- :func:`transition_demo` one gait switch, sinusoid against CPG, summed torque (R7b).

Units: SI and radians inside, degrees only in arguments whose names end in ``_deg``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from snakelab import _validate as check
from snakelab.config import FAST
from snakelab.control.cpg3d_controller import CPG3DController
from snakelab.gait import Gait3DParams, gait3d_joint_angles, gait3d_preset
from snakelab.sim3d import (Gait3DController, LocomotionSpeeds, ModularSnakeParams, Snake3D,
                            Snake3DRecord, locomotion_speeds)

GAITS: tuple[str, ...] = ("slithering", "rolling", "sidewinding")


def simulate_gait(params: Gait3DParams, duration: float, *, controller: str = "sinusoid",
                  cameras: tuple[str, ...] = (), fps: float = 5.0, width: int = 240,
                  height: int = 180) -> Snake3DRecord:
    """Run the default robot (with ``params.n_joints`` joints) under a gait.

    Args:
        params: the gait.
        duration: s.
        controller: ``"sinusoid"`` (closed form) or ``"cpg"`` (two CPG chains from rest).
        cameras, fps, width, height: frames to render (see :meth:`Snake3D.run`).
    """
    if controller not in ("sinusoid", "cpg"):
        raise ValueError(f"controller must be 'sinusoid' or 'cpg', got {controller!r}")
    ctrl = Gait3DController(params) if controller == "sinusoid" else CPG3DController(params)
    sim = Snake3D(ModularSnakeParams(n_modules=params.n_joints + 1,
                                     first_lateral=params.first_lateral))
    try:
        return sim.run(ctrl, duration, cameras=cameras, fps=fps, width=width, height=height)
    finally:
        sim.close()


def sideways_speed(t, com_xy, body_axis) -> float:
    """Mean speed of the centre of mass across the mean body axis, m/s (positive: to the left).

    Args:
        t: s, (T,).
        com_xy: centre of mass on the ground, m, (T, 2).
        body_axis: unit body direction tail → head, (T, 2) (:attr:`Snake3DRecord.body_axis`).

    The net displacement from the first to the last sample divided by the elapsed time is
    projected on the left normal (−a_y, a_x) of the normalised mean body axis a. Over whole
    gait periods this removes the sway within a cycle.
    """
    t = check.array("t", t, shape=(None,))
    xy = check.array("com_xy", com_xy, shape=(t.size, 2))
    ax = check.array("body_axis", body_axis, shape=(t.size, 2))
    if t.size < 2 or t[-1] <= t[0]:
        raise ValueError("t must hold at least two increasing times")
    a = ax.mean(axis=0)
    a = a / np.linalg.norm(a)
    v = (xy[-1] - xy[0]) / (t[-1] - t[0])
    return float(-v[0] * a[1] + v[1] * a[0])


def head_roll_turns(record: Snake3DRecord) -> float:
    """Net turns of the head module about its own long axis over the record (signed).

    The angle of the head's local z axis about its local x axis (the module's long axis),
    measured from the world-vertical components of its local y and z axes, unwrapped.
    """
    w, x, y, z = np.asarray(record.head_quat, dtype=float).T
    up_y = 2.0 * (y * z + w * x)              # world z component of the local y axis
    up_z = 1.0 - 2.0 * (x * x + y * y)        # world z component of the local z axis
    ang = np.unwrap(np.arctan2(up_y, up_z))
    return float((ang[-1] - ang[0]) / (2.0 * math.pi)) if ang.size else 0.0


def frames_animation(frames, fps: float = 5.0, title: str = ""):
    """A matplotlib animation of ``frames`` (F, H, W, 3); show it with ``HTML(a.to_jshtml())``."""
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

    sim = Snake3D()
    try:
        sim.run(Gait3DController(gait3d_preset("sidewinding")), duration)
        views = {c: sim.render(c, width=width, height=height) for c in ("tracking", "head")}
    finally:
        sim.close()
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for ax, (cam, img) in zip(axes, views.items()):
        ax.imshow(img)
        ax.set_axis_off()
        ax.set_title(f"camera '{cam}'")
    fig.tight_layout()
    return fig


def gait_angles_figure(params: Gait3DParams, duration: float = 2 * 8 / 3, title: str = ""):
    """Lateral and dorsal joint angles of (7.1) over ``duration`` s as two colour maps.

    Each panel's y axis is labelled with the joint numbers n of its own group (odd or even,
    depending on ``params.first_lateral``); ``title`` goes above both panels.
    """
    import matplotlib.pyplot as plt

    t = np.linspace(0.0, duration, 200)
    phi = np.degrees(gait3d_joint_angles(params, t))
    lat = params.lateral_mask
    idx = np.arange(1, params.n_joints + 1)
    lim = max(float(np.abs(phi).max()), 1.0)
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.6), layout="constrained")
    for ax, mask, name in ((axes[0], lat, "lateral (yaw)"), (axes[1], ~lat, "dorsal (pitch)")):
        im = ax.imshow(phi[:, mask].T, aspect="auto", origin="lower", cmap="coolwarm",
                       vmin=-lim, vmax=lim, extent=(0, duration, 0.5, mask.sum() + 0.5))
        ax.set_yticks(np.arange(1, mask.sum() + 1), [str(i) for i in idx[mask]])
        ax.set(xlabel="t [s]", ylabel="joint n", title=f"{name} joints")
    fig.colorbar(im, ax=axes, label="φ [deg]")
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
    rec = simulate_gait(p, duration)
    window = min(period, duration - 1.0 - 0.05)
    speeds = locomotion_speeds(rec, 1.0, window=window)
    turns = head_roll_turns(rec)
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    pos = rec.module_positions
    for k in np.linspace(0, len(rec.t) - 1, 5).astype(int):
        ax.plot(pos[k, :, 0], pos[k, :, 1], "-", color=plt.cm.viridis(k / len(rec.t)), lw=2)
        ax.plot(*pos[k, 0, :2], "o", color="tab:red", ms=4)
    ax.plot(rec.com[:, 0], rec.com[:, 1], "k--", lw=1, label="centre of mass")
    ax.set(aspect="equal", xlabel="x [m]", ylabel="y [m]",
           title=f"{gait}: along {100 * speeds.along:.1f} cm/s, sideways "
                 f"{100 * speeds.sideways:.1f} cm/s, head roll {turns:.1f} turns")
    ax.legend(fontsize=8)
    fig.tight_layout()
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

    from snakelab.reproduce.sim3d_experiments import (R7B_PERIOD, r7b_cases, switch_times,
                                                      switched_run_3d, transition_torque_ratio)

    cases = r7b_cases()
    if (gait, switch) not in cases:
        raise ValueError(f"(gait, switch) must be one of {sorted(cases)}, got {(gait, switch)!r}")
    switch_phase = check.real("switch_phase", switch_phase, 0.0, 1.0)
    p0, p1 = cases[(gait, switch)]
    ts = switch_times(1, first=2.0 * R7B_PERIOD + switch_phase * R7B_PERIOD)[0]
    fig, ax = plt.subplots(figsize=(8, 3.6))
    ratios = {}
    for label, ctrl, color in (("sinusoid", Gait3DController(p0), "tab:red"),
                               ("CPG", CPG3DController(p0, start="steady"), "tab:blue")):
        rec = switched_run_3d(ctrl, p1, ts)
        ratios[label] = transition_torque_ratio(rec, ts)
        m = rec.t > ts - 1.5
        ax.plot(rec.t[m] - ts, rec.summed_torque_peak[m], color=color,
                label=f"{label}: ratio {ratios[label]:.2f}")
    ax.axvline(0.0, color="k", lw=0.6, ls=":")
    ax.set(xlabel="time since the switch [s]", ylabel="peak Σ|τ| per step [N·m]",
           title=f"{gait}, {switch} switch at {ts:.2f} s")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig, ratios
