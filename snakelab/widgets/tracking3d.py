"""Figures and animations behind course chapter 13, the 3-D modular snake tracks a target
(beyond the thesis; §8.3.1, docs/conventions.md#steered-sidewinding, #head-still-3d,
#tracking-3d).

Every function takes plain numbers, runs what it needs from :mod:`snakelab.control` (the
steered sidewinding), :mod:`snakelab.tasks.tracking3d` (the closed loop) and
:mod:`snakelab.analysis` (what a run did), and returns a figure or an animation together with
the numbers it shows, so that the tests can check the numbers and the notebook cells stay thin.

- :func:`curvature_response` commanded against measured curvature of the steered gait (the
  3-D counterpart of R1), with the paths;
- :func:`head_sway_demo` the head's yaw, pitch and roll swing with the compensation on or off;
- :func:`training_3d_figure` the episodes of a live training;
- :func:`tracking_3d_run`, :func:`tracking_3d_animation` a frozen network's run seen from the
  tracking camera, from above (drawn) and from the head camera side by side (MuJoCo
  off-screen; without OpenGL the head panel shows the ball's projection, and the run says so);
- :func:`transfer_runs`, :func:`transfer_figure` networks run as they are on the 3-D body,
  both mirror images of the training sine.

Units: SI and radians inside; curvature in 1/m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from snakelab import _validate as check
from snakelab.analysis import head_angles_detrended, head_sway, path_turning
from snakelab.config import FAST

__all__ = ["CurvatureResponse", "HeadSwayDemo", "Tracking3DRun", "curvature_response",
           "head_sway_demo", "tracking_3d_animation", "tracking_3d_run", "training_3d_figure",
           "transfer_figure", "transfer_runs"]


# -- the gait taking commands ---------------------------------------------------------------
@dataclass
class CurvatureResponse:
    """What :func:`curvature_response` measured: per command the curvature (1/m) and speed
    (m/s) of the period-averaged centre-of-mass path, and the figure."""

    figure: object
    commanded: np.ndarray
    measured: np.ndarray
    speed: np.ndarray
    head_compensation: bool


def curvature_response(curvatures=(-1.0, 0.0, 1.0), duration: float | None = None,
                       head_compensation: bool = True) -> CurvatureResponse:
    """Run the steered sidewinding at each curvature command from rest and measure the turn.

    Args:
        curvatures: commands κ, 1/m (+ left), within the table's range.
        duration: s of each run (default 5 under FAST, else 16); the first gait period is
            dropped.
        head_compensation: the gait with the head held along the body (its own table).
    """
    import matplotlib.pyplot as plt

    from snakelab.control import SteeredSidewindingController
    from snakelab.gait import SidewindingSteering
    from snakelab.sim3d import Snake3D

    duration = (5.0 if FAST else 16.0) if duration is None else duration
    duration = check.real("duration", duration, 3.0, 120.0, unit="s")
    steering = SidewindingSteering(head_compensation=bool(head_compensation))
    ks = np.atleast_1d(np.asarray(curvatures, dtype=float))
    for k in ks:
        steering.check_curvature(float(k))
    period = steering.period
    measured, speed, paths = [], [], []
    for k in ks:
        rec = Snake3D().run(SteeredSidewindingController(steering, curvature=float(k)), duration)
        turn = path_turning(rec.t, rec.com[:, :2], period, t0=period)
        measured.append(turn.curvature)
        speed.append(turn.speed)
        paths.append(rec.com[:, :2] - rec.com[0, :2])
    measured, speed = np.asarray(measured), np.asarray(speed)
    fig, (ax_p, ax_k) = plt.subplots(1, 2, figsize=(10, 4.2))
    for k, xy in zip(ks, paths):            # each path named at its end: no key over a path
        line, = ax_p.plot(xy[:, 0], xy[:, 1], lw=1.3)
        ax_p.annotate(f"{k:+.2g}", xy[-1], textcoords="offset points", xytext=(3, 3),
                      fontsize=8, color=line.get_color())
    ax_p.set(xlabel="x [m]", ylabel="y [m]",
             title=f"centre of mass, {duration:g} s from rest (κ in 1/m at each end)")
    ax_p.set_aspect("equal", adjustable="datalim")
    lim = steering.max_curvature
    ax_k.plot([-lim, lim], [-lim, lim], color="0.6", ls="--", label="measured = commanded")
    ax_k.plot(ks, measured, "o", color="tab:red", label="measured")
    for k, m, v in zip(ks, measured, speed):
        ax_k.annotate(f"{100 * v:.0f} cm/s", (k, m), textcoords="offset points", xytext=(6, -10),
                      fontsize=8)
    ax_k.set(xlabel="commanded curvature κ [1/m]", ylabel="measured curvature [1/m]",
             title="the turning command" + (" (head compensated)" if head_compensation else ""))
    ax_k.legend(fontsize=8)
    fig.tight_layout()
    return CurvatureResponse(fig, ks, measured, speed, bool(head_compensation))


# -- the head held still ----------------------------------------------------------------------
@dataclass
class HeadSwayDemo:
    """What :func:`head_sway_demo` measured: the head's sway (std of yaw, pitch, roll about
    their trend, degrees) without and with the compensation, and the figure."""

    figure: object
    off_deg: tuple[float, float, float]
    on_deg: tuple[float, float, float]
    compensated: bool
    curvature: float

    @property
    def reduction(self) -> tuple[float, float, float]:
        """Per cent by which the compensation reduces the yaw, pitch and roll sway (negative:
        it grows)."""
        return tuple(100.0 * (1.0 - on / off) for on, off in zip(self.on_deg, self.off_deg))


def _head_run(compensated: bool, curvature: float, duration: float):
    from snakelab.control import SteeredSidewindingController
    from snakelab.gait import SidewindingSteering
    from snakelab.sim3d import Snake3D

    steering = SidewindingSteering(head_compensation=compensated)
    return Snake3D().run(SteeredSidewindingController(steering, curvature=curvature), duration), \
        steering.period


def head_sway_demo(compensated: bool = True, curvature: float = 0.0,
                   duration: float | None = None) -> HeadSwayDemo:
    """The head's orientation swing in the steered gait, compensation off (grey) against the
    chosen setting (colour), on a straight run or a turn.

    Args:
        compensated: the head's two joints hold it along the body axis (from the measured joint
            angles) or carry the wave.
        curvature: κ, 1/m, within both tables' range (±1.55).
        duration: s (default 4 under FAST, else 10); the first gait period is dropped.
    """
    import matplotlib.pyplot as plt

    duration = (4.0 if FAST else 10.0) if duration is None else duration
    duration = check.real("duration", duration, 2.0, 60.0, unit="s")
    curvature = check.real("curvature", curvature, -1.55, 1.55, unit="1/m")
    runs = {False: _head_run(False, curvature, duration)}
    runs[True] = _head_run(True, curvature, duration)
    sway = {c: tuple(math.degrees(v) for v in head_sway(r.t, r.head_quat, t0=p))
            for c, (r, p) in runs.items()}
    fig, axes = plt.subplots(3, 1, figsize=(9, 6.4), sharex=True)
    shown = {False: ("compensation off", "0.55", 1.0)}
    if compensated:
        shown[True] = ("compensation on", "tab:red", 1.4)
    for c, (label, color, lw) in shown.items():
        rec, period = runs[c]
        tt, ang = head_angles_detrended(rec.t, rec.head_quat, t0=period)
        for j, ax in enumerate(axes):
            ax.plot(tt, np.degrees(ang[:, j]), color=color, lw=lw, label=label)
    for j, (ax, name) in enumerate(zip(axes, ("yaw", "pitch", "roll"))):
        ax.set_ylabel(f"{name} [°]")
        text = f"sway (std): off {sway[False][j]:.1f}°"
        if compensated:
            text += f", on {sway[True][j]:.1f}°"
        ax.set_title(text, fontsize=9, loc="right")
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(f"the head (and its camera) about its trend, κ = {curvature:+.2f} /m",
                 fontsize=11, y=0.99)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper left", bbox_to_anchor=(0.01, 0.99), fontsize=8,
               frameon=False)
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 0.95))
    return HeadSwayDemo(fig, sway[False], sway[True], bool(compensated), float(curvature))


# -- training -----------------------------------------------------------------------------------
def training_3d_figure(training):
    """Episode lengths of a :class:`~snakelab.tasks.tracking3d.Tracking3DTraining`, coloured by
    the side of the mirrored track, a dot where the ball was lost."""
    import matplotlib.pyplot as plt

    eps = training.episodes
    if not eps:
        raise ValueError("training must hold at least one episode")
    fig, ax = plt.subplots(figsize=(8, 3))
    starts = np.array([e["start"] for e in eps])
    lengths = np.array([e["steps"] for e in eps])
    colors = ["tab:blue" if e["side"] > 0 else "tab:orange" for e in eps]
    ax.bar(starts, lengths, width=np.maximum(lengths, 1), align="edge", color=colors,
           edgecolor="k", lw=0.4)
    lost = [e["termination"] == "target lost" for e in eps]
    ax.plot(starts[lost] + lengths[lost], lengths[lost], "kx", ms=6, label="ball lost")
    ax.bar([0], [0], color="tab:blue", label="side +1")
    ax.bar([0], [0], color="tab:orange", label="side −1 (mirrored)")
    ax.set_ylim(0.0, 1.45 * lengths.max())              # room for the key above the bars
    ax.set(xlabel="control step of the training", ylabel="episode length [steps]",
           title=f"{len(eps)} episode{'' if len(eps) == 1 else 's'}, {training.steps} steps "
                 f"(seed {training.seed})")
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    return fig


# -- the run seen from both cameras ---------------------------------------------------------------
@dataclass
class Tracking3DRun:
    """A frozen network's run of the 3-D tracking task with pictures (:func:`tracking_3d_run`).

    Attributes:
        t: s, the times of the pictures (F,).
        overhead: tracking-camera frames (F, H, W, 3) uint8, or ``None`` without OpenGL.
        head: head-camera frames (F, n, n, 3) uint8, or the ball's projection masks (F, n, n)
            bool without OpenGL.
        modules: module centres (F, M, 2), m; ball: the ball's centre (F, 2), m.
        offset: d of eq. 6.2 at each picture (NaN out of view).
        steps: control steps run; termination: the task's reason or ``None``.
        rendered: whether MuJoCo rendered the pictures; note: what was shown instead, if not.
    """

    t: np.ndarray
    overhead: np.ndarray | None
    head: np.ndarray
    modules: np.ndarray
    ball: np.ndarray
    offset: np.ndarray
    steps: int
    termination: str | None
    rendered: bool
    note: str = ""
    track: object = field(default=None, repr=False)


def tracking_3d_run(network, track=None, *, steps: int | None = None, every: int = 5,
                    size: tuple[int, int] = (240, 180), head_size: int = 64,
                    seed: int = 0) -> Tracking3DRun:
    """Run ``network`` frozen on the 3-D tracking task (the ball's projection as its sensor) and
    take a picture from the tracking camera and one from the head camera every ``every``
    control steps.

    Args:
        network: the tracking network (e.g. :func:`~snakelab.tasks.tracking3d.tracking_3d_network`
            with Braitenberg weights, or a trained one); an RSTDPNetwork runs as its frozen copy.
        track: the ball's track (default :func:`~snakelab.tasks.tracking3d.training_sine_3d`).
        steps: control steps (default 120 under FAST, else 600).
        every: control steps between pictures.
        size: (width, height) of the tracking camera's frames, px.
        head_size: side of the head camera's frames, px (the network sees 64).
        seed: seed of the Poisson inputs.
    """
    from snakelab.sim3d import rendering_available
    from snakelab.snn import RSTDPNetwork
    from snakelab.tasks.record import RecordOptions
    from snakelab.tasks.runner import Environment
    from snakelab.tasks.tracking3d import (Tracking3D, Tracking3DParams, tracking_3d_stack,
                                           training_sine_3d)
    from snakelab.tasks.tracks import as_track

    steps = (120 if FAST else 600) if steps is None else steps
    steps = check.integer("steps", steps, lo=1)
    every = check.integer("every", every, lo=1)
    track = as_track(track) if track is not None else training_sine_3d()
    if isinstance(network, RSTDPNetwork):
        network = network.frozen(seed)
    task = Tracking3D(track, Tracking3DParams(max_steps=steps, alternate=False,
                                              sensor="projection"))
    env = Environment(task, tracking_3d_stack(network, learn=False),
                      record=RecordOptions(body=False, poses=False, stack=False), seed=seed)
    rendered = rendering_available()
    note = "" if rendered else ("no off-screen OpenGL back end here: the top view is drawn from "
                                "the module positions and the head panel shows the ball's "
                                "projection mask instead of MuJoCo's frames")
    pics: dict[str, list] = {"t": [], "overhead": [], "head": [], "modules": [], "ball": [],
                             "offset": []}
    obs = env.reset()
    reason = None
    for k in range(steps + 1):
        if k % every == 0 or k == steps:
            sim = env.body.sim
            pics["t"].append(sim.time)
            pics["modules"].append(sim.module_positions[:, :2].copy())
            pics["ball"].append(np.asarray(sim.target_position, dtype=float)[:2].copy())
            d = obs.get("offset")
            pics["offset"].append(np.nan if d is None else float(d))
            if rendered:
                pics["overhead"].append(sim.render("tracking", width=size[0], height=size[1]))
                pics["head"].append(sim.render("head", width=head_size, height=head_size))
            else:
                pics["head"].append(sim.target_mask("head", width=head_size, height=head_size))
        if k == steps:
            break
        obs, reason = env.step(obs)
        if reason is not None:
            break
    return Tracking3DRun(np.asarray(pics["t"]),
                         np.asarray(pics["overhead"]) if rendered else None,
                         np.asarray(pics["head"]), np.asarray(pics["modules"]),
                         np.asarray(pics["ball"]), np.asarray(pics["offset"]), k, reason,
                         rendered, note, track)


def tracking_3d_animation(run: Tracking3DRun, fps: float = 6.0, dpi: int = 72):
    """The run as a matplotlib animation: the tracking camera (when MuJoCo rendered), the top
    view drawn from the module positions with the ball and its track (the tracking camera
    follows the body and often leaves the ball out of its frame), and the head camera (or the
    ball's projection), captioned with the time and d."""
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation

    fps = check.real("fps", fps, 0.0, 60.0, lo_open=True, unit="Hz")
    n = 3 if run.overhead is not None else 2
    ratios = [1.5, 1.2, 1.0][3 - n:]
    fig, axes = plt.subplots(1, n, figsize=(3.4 * n, 3.2), dpi=dpi,
                             gridspec_kw={"width_ratios": ratios})
    if run.overhead is not None:
        ax_c, ax_o, ax_h = axes
        over = ax_c.imshow(run.overhead[0])
        ax_c.set_axis_off()
        ax_c.set_title("tracking camera", fontsize=10)
    else:
        ax_o, ax_h = axes
    pts = np.asarray(run.track(np.linspace(0.0, max(run.t[-1], 1.0) + 2.0, 300)))
    ax_o.plot(pts[:, 0], pts[:, 1], color="tab:blue", alpha=0.4, lw=1.2)
    both = np.vstack([run.modules.reshape(-1, 2), run.ball])
    ax_o.set_xlim(both[:, 0].min() - 0.4, both[:, 0].max() + 0.4)
    ax_o.set_ylim(both[:, 1].min() - 0.4, both[:, 1].max() + 0.4)
    ax_o.set_aspect("equal", adjustable="box")
    ax_o.tick_params(labelsize=8)
    ax_o.set_title("top view" + ("" if run.rendered else " (no OpenGL: drawn)"), fontsize=10)
    body, = ax_o.plot(*run.modules[0].T, "-o", color="0.3", ms=2.5, lw=2)
    ball, = ax_o.plot(*run.ball[0], "o", color="crimson", ms=8, mec="k")
    img = run.head[0]
    cam = ax_h.imshow(img, cmap="gray" if img.ndim == 2 else None, interpolation="nearest")
    ax_h.set_xticks([])
    ax_h.set_yticks([])
    ax_h.set_title("head camera" if run.rendered else "head camera: the ball's projection",
                   fontsize=10)

    def caption(j):
        d = run.offset[j]
        return f"t = {run.t[j]:.1f} s, " + ("ball out of view" if np.isnan(d) else f"d = {d:+.2f}")

    label = ax_h.set_xlabel(caption(0), fontsize=9)

    def update(j):
        if run.overhead is not None:
            over.set_data(run.overhead[j])
        body.set_data(*run.modules[j].T)
        ball.set_data([run.ball[j, 0]], [run.ball[j, 1]])
        cam.set_data(run.head[j])
        label.set_text(caption(j))
        return []

    fig.tight_layout()
    anim = FuncAnimation(fig, update, frames=len(run.t), interval=1000.0 / fps, blit=False)
    plt.close(fig)
    return anim


# -- the transfer question ----------------------------------------------------------------------
def transfer_runs(networks: dict, steps: int | None = None, seed: int = 0) -> dict:
    """Each network, frozen, on both mirror images of the training sine at the 3-D scale (the
    ball's projection as the sensor): name -> {side: :class:`Tracking3DEvaluation`}.

    Args:
        networks: name -> network.
        steps: control steps of each run (default 200 under FAST, else 1,500).
        seed: seed of the Poisson inputs.
    """
    from snakelab.tasks.tracking3d import evaluate_tracking_3d, training_sine_3d

    if not networks:
        raise ValueError("networks must name at least one network")
    steps = (200 if FAST else 1500) if steps is None else steps
    steps = check.integer("steps", steps, lo=1)
    return {name: {side: evaluate_tracking_3d(net, training_sine_3d(side), steps=steps,
                                              seed=seed, sensor="projection")
                   for side in (1, -1)}
            for name, net in networks.items()}


def transfer_figure(runs: dict):
    """d (eq. 6.2) over time for every network of :func:`transfer_runs`, one panel per side,
    the step where a run lost the ball marked."""
    import matplotlib.pyplot as plt

    if not runs:
        raise ValueError("runs must hold at least one network")
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), sharey=True)
    for j, side in enumerate((1, -1)):
        ax = axes[j]
        for k, (name, by_side) in enumerate(runs.items()):
            ev = by_side[side]
            d = np.asarray(ev.record.sensors["offset"], dtype=float)     # NaN: out of view
            verdict = "kept" if ev.finished else f"lost at step {ev.lost_at}"
            line, = ax.plot(ev.record.t, d, lw=1.1,
                            label=f"{name}: {verdict}, mean |d| {ev.mean_abs_offset:.3f}")
            if not ev.finished:
                ax.axvline(ev.record.t[-1], color=line.get_color(), ls=":", lw=1)
        ax.axhline(0.0, color="0.7", lw=0.8)
        ax.set(xlabel="t [s]", title=f"training sine, side {side:+d}")
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2))   # below it
    axes[0].set_ylabel("offset d of the ball in the image")
    fig.tight_layout()
    return fig
