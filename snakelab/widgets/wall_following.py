"""Figures behind course chapter 11: wall following with an event camera (thesis §6.5).

One pathway of Fig. 6.1 (Fig. 6.21): a dynamic vision sensor (DVS, 128×128) on the head, its
event frames condensed over the last 10 control steps, cropped to 128×80 and pooled to 8×5,
turned into Poisson rates for an R-STDP network with two outputs, decoded into a turning bias
every 50 ms; the reward is the cubic eq. (6.4) of the signed distance d to the centre line of
the eight-shaped maze (Fig. 6.19). The learner sees:

- :func:`events_vs_frames`: two consecutive camera frames, the change of log intensity between
  them and the events it gives, and how few pixels report anything (why a DVS);
- :func:`state_image`: the last event frames, their sum, the crop and the 8×5 state the network
  reads (Fig. 5.6, §6.5.2);
- :func:`reward_figure`: r_left and r_right of eq. (6.4) across the corridor (Fig. 6.20) and,
  with a run, d and the reward over it;
- :func:`training_demo`: a short live training (:func:`snakelab.tasks.wall_following.
  train_wall_following`): how far each episode got and why it ended, and the weights;
- :func:`run_maze`, :func:`maze_figure`, :func:`maze_animation`: frozen runs in the maze (paths,
  d along the lap, Fig. 6.25–6.26) and an animation with the event image beside the snake;
- :func:`height_table`: one run per wall height, snakelab's Table 6.1 beside the thesis's;
- :func:`event_demo`: the slider target, the event threshold ϑ and the number of condensed
  frames k on frames rendered along a run.

As in :mod:`snakelab.widgets.avoidance`, every function takes plain numbers, returns its figure
with the numbers it shows, and picks short runs under :data:`snakelab.config.FAST` (the maze
runs then stop after a few hundred steps, long before a lap). The runs and every number come
from :mod:`snakelab.tasks.wall_following`, :mod:`snakelab.sim2d` (the maze, the DVS) and
:mod:`snakelab.coding` (the encoder); nothing here computes a model of its own.

Units: m, s; rates in Hz; weights in pA; time in control steps of 50 ms.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from snakelab import _validate as check
from snakelab.coding import DVSEncoder, DVSEncoderParams
from snakelab.config import FAST
from snakelab.sim2d import DVS, EightMaze, animation_html, dvs_events
from snakelab.sim2d.dvs import log_intensity
from snakelab.figures import plot_scene, plot_weight_map
from snakelab.tasks.wall_following import (ERROR_FACTOR, LENGTH_TOLERANCE, THESIS_TABLE_6_1,
                                           WallFollowingEvaluation, WallFollowingParams,
                                           WallFollowingTraining,
                                           evaluate_wall_following, train_wall_following,
                                           wall_reward)

__all__ = ["END_COLORS", "HEIGHTS", "EventDemo", "FramesFigure", "HeightTable", "MazeAnimation",
           "MazeFigure", "RewardFigure", "StateFigure", "TrainingDemo", "event_demo",
           "events_vs_frames", "height_table", "maze_animation", "maze_figure", "render_frames",
           "reward_figure", "run_maze", "state_image", "training_demo"]

#: The wall heights of Table 6.1, m.
HEIGHTS = tuple(THESIS_TABLE_6_1)

#: Colours of the ways an episode ends.
END_COLORS = {"lap finished": "tab:green", "left the corridor": "tab:red",
              "turned back": "tab:orange", "stalled": "tab:purple", "step limit": "0.45",
              "cut by the budget": "lightsteelblue"}

def _events_rgb(events) -> np.ndarray:
    """An event frame as an RGB image: ON red, OFF blue, no event black."""
    e = np.asarray(events)
    img = np.zeros(e.shape + (3,))
    img[e > 0] = (1.0, 0.25, 0.2)
    img[e < 0] = (0.3, 0.55, 1.0)
    return img


def _crop_line(ax, crop_rows: int = 80, width: int = 128) -> None:
    """The crop's dashed line and the cropped rows hatched in white (a dark shade was invisible
    on the black of an image without events)."""
    ax.axhline(crop_rows - 0.5, color="w", ls="--", lw=1.0)
    ax.fill_between([-0.5, width - 0.5], crop_rows - 0.5, 127.5, facecolor="none",
                    edgecolor="0.75", hatch="//", lw=0)


# -- runs -------------------------------------------------------------------------------------
def run_maze(network, wall_height: float = 2.0, *, steps: int | None = None, seed: int = 0,
             direction: int = 1, events: bool = True,
             record_body: bool = True) -> WallFollowingEvaluation:
    """A frozen run in the eight maze: :func:`~snakelab.tasks.wall_following.
    evaluate_wall_following` with at most ``steps`` control steps.

    Args:
        network: the network (e.g. the first of
            :func:`snakelab.tasks.load_shipped` of ``"wall-following"``, or
            ``wall_following_baselines()["hand-wired"]``).
        wall_height: m.
        steps: the step limit (default 300 under FAST, else the task's 15,000: a whole lap).
        seed: of the Poisson inputs.
        direction: +1 or −1.
        events: record the DVS event frame of every step (for :func:`maze_animation`,
            :func:`state_image`).
        record_body: keep the physics record (for :func:`maze_animation`).
    """
    limit = (300 if FAST else WallFollowingParams().max_steps) if steps is None else steps
    params = WallFollowingParams(max_steps=check.integer("steps", limit, lo=1))
    return evaluate_wall_following(network, wall_height, direction, seed, params=params,
                                   record_body=record_body,
                                   sensors=("events",) if events else ())


def render_frames(evaluation: WallFollowingEvaluation, steps) -> np.ndarray:
    """(K, 128, 128, 3) camera frames the DVS saw at the given control steps of a run (the
    maze re-rendered from the recorded head poses, as the task's
    :func:`~snakelab.tasks.wall_following.wall_following_dvs` renders them: walls with a face,
    area-sampled, on a plain floor)."""
    rec = evaluation.record
    params = _params(evaluation)
    world = params.world()
    dvs = DVS(params.dvs)
    ks = np.atleast_1d(np.asarray(steps, dtype=int))
    if len(ks) and (ks.min() < 0 or ks.max() >= rec.steps):
        raise ValueError(f"steps must lie in [0, {rec.steps - 1}], got {ks.min()}…{ks.max()}")
    return np.array([dvs.camera.render(world, rec.head_pose[k]) for k in ks])


def _params(evaluation: WallFollowingEvaluation) -> WallFollowingParams:
    """The task's parameters the run had (its maze, walls and camera): the default maze for
    an evaluation that does not carry them."""
    p = evaluation.params
    return p if p is not None else WallFollowingParams(wall_height=evaluation.wall_height)


def _events(evaluation: WallFollowingEvaluation) -> np.ndarray:
    ev = evaluation.record.sensors.get("events")
    if ev is None:
        raise ValueError("evaluation has no event frames: run it with events=True")
    return np.asarray(ev)


# -- 1. events against frames -----------------------------------------------------------------
@dataclass
class FramesFigure:
    """What :func:`events_vs_frames` drew: the figure, the control step, the two frames, the
    change of log intensity, the events (int8), the pixels per frame, the events at the step
    and at every step of the run."""

    figure: object
    step: int
    frames: np.ndarray
    log_change: np.ndarray
    events: np.ndarray
    pixels: int
    n_events: int
    events_per_step: np.ndarray


def events_vs_frames(evaluation: WallFollowingEvaluation, step: int | None = None,
                     threshold: float = 0.15) -> FramesFigure:
    """Two consecutive frames of the head camera, Δ log I between them and the events
    (|Δ log I| > ϑ), and below the number of events per control step over the run against
    the 16,384 pixels of every frame.

    Args:
        evaluation: :func:`run_maze` with ``events=True``.
        step: the control step (≥ 1; default a third into the run).
        threshold: ϑ (the sensor's default 0.15).
    """
    import matplotlib.pyplot as plt

    rec = evaluation.record
    per_step = np.abs(_events(evaluation)).sum(axis=(1, 2))
    k = max(1, rec.steps // 3) if step is None else check.integer("step", step, lo=1,
                                                                  hi=rec.steps - 1)
    frames = render_frames(evaluation, [k - 1, k])
    change = log_intensity(frames[1]) - log_intensity(frames[0])
    ev = dvs_events(frames[0], frames[1], threshold)
    fig = plt.figure(figsize=(14, 6.5), layout="constrained")
    grid = fig.add_gridspec(2, 4, height_ratios=[1.25, 1])
    for j, (img, title) in enumerate(((frames[0], f"frame at step {k - 1}"),
                                      (frames[1], f"frame at step {k} (50 ms later)"))):
        ax = fig.add_subplot(grid[0, j])
        ax.imshow(img)
        ax.set(title=title, xticks=[], yticks=[])
    ax = fig.add_subplot(grid[0, 2])
    lim = max(float(np.abs(change).max()), threshold * 2)
    im = ax.imshow(change, cmap="RdBu_r", vmin=-lim, vmax=lim)
    ax.set(title="Δ log I between them", xticks=[], yticks=[])
    fig.colorbar(im, ax=ax, shrink=0.8)
    ax = fig.add_subplot(grid[0, 3])
    ax.imshow(_events_rgb(ev))
    ax.set(title=f"events (|Δ log I| > {threshold:g}):\n{int(np.abs(ev).sum())} of "
                 f"{ev.size} pixels (red ON, blue OFF)", xticks=[], yticks=[])
    ax = fig.add_subplot(grid[1, :])
    t = rec.t
    ax.plot(t, per_step, color="tab:red", lw=1.0, label="pixels with an event (DVS)")
    ax.axhline(ev.size, color="k", ls="--", lw=1.0, label=f"pixels of a frame ({ev.size})")
    ax.axvline(t[k], color="0.5", lw=0.8, label=f"the step drawn above ({k})")
    ax.set(xlabel="t [s]", ylabel="values sent per step", yscale="log",
           title=f"what each sensor sends every 50 ms: on average {per_step.mean():.0f} events "
                 f"({100 * per_step.mean() / ev.size:.1f} % of the pixels)")
    ax.legend(fontsize=8, loc="lower right")
    return FramesFigure(fig, k, frames, change, ev, int(ev.size), int(np.abs(ev).sum()), per_step)


# -- 2. the state image -----------------------------------------------------------------------
@dataclass
class StateFigure:
    """What :func:`state_image` drew: the figure, the step, the frames summed, the sum of
    |events| (128×128), the 5×8 counts and the 40 rates (Hz)."""

    figure: object
    step: int
    n_frames: int
    total: np.ndarray
    counts: np.ndarray
    rates: np.ndarray


def _encode(events: np.ndarray, n_frames: int) -> DVSEncoder:
    from snakelab.tasks.wall_following import DEFAULT_ENCODING

    enc = DVSEncoder(DVSEncoderParams(n_frames=n_frames, normalise=DEFAULT_ENCODING))
    for f in events:
        enc.add(f)
    return enc


def state_image(evaluation: WallFollowingEvaluation, step: int | None = None,
                n_frames: int = 10) -> StateFigure:
    """The last ``n_frames`` event frames up to ``step`` (thumbnails), their sum over |events|
    with the cropped bottom 48 rows shaded, the 8×5 block counts the encoder makes of it
    (:class:`~snakelab.coding.DVSEncoder`) and the input rates.

    Args:
        evaluation: :func:`run_maze` with ``events=True``.
        step: the control step (default the run's middle).
        n_frames: k, frames condensed (Table A.5: 10).
    """
    import matplotlib.pyplot as plt

    events = _events(evaluation)
    n = check.integer("n_frames", n_frames, lo=1, hi=100)
    k = len(events) // 2 if step is None else check.integer("step", step, lo=0,
                                                            hi=len(events) - 1)
    window = events[max(0, k + 1 - n):k + 1]
    enc = _encode(window, n)
    total = np.abs(window.astype(int)).sum(axis=0)
    counts, rates = enc.counts(), enc.rates()
    thumbs = min(len(window), 10)
    fig = plt.figure(figsize=(14, 6.5), layout="constrained")
    grid = fig.add_gridspec(2, 1, height_ratios=[1, 3.2])
    top = grid[0].subgridspec(1, 10)
    bottom = grid[1].subgridspec(1, 3, width_ratios=[1, 1.25, 0.55])
    for j in range(thumbs):
        ax = fig.add_subplot(top[0, j])
        ax.imshow(_events_rgb(window[len(window) - thumbs + j]))
        ax.set(xticks=[], yticks=[])
        ax.set_title(f"step {k - thumbs + 1 + j}", fontsize=8)
    ax = fig.add_subplot(bottom[0])
    ax.imshow(total, cmap="magma")
    _crop_line(ax)
    ax.set(title=f"sum of |events| over the last {len(window)} frames\n(hatched: the bottom 48 "
                 "rows, cropped)", xticks=[], yticks=[])
    ax = fig.add_subplot(bottom[1])
    im = ax.imshow(counts, cmap="magma")
    for (r, c), v in np.ndenumerate(counts):
        ax.text(c, r, f"{v}", ha="center", va="center", fontsize=8,
                color="w" if v < 0.6 * max(counts.max(), 1) else "k")
    ax.set(title="the state: 8 × 5 blocks of 16 × 16 pixels\n(events per block)",
           xticks=range(8), yticks=range(5), xlabel="column block", ylabel="row block")
    fig.colorbar(im, ax=ax, shrink=0.7)
    ax = fig.add_subplot(bottom[2])
    ax.barh(np.arange(40), rates, color="tab:red")
    ax.set(xlabel="rate [Hz]", ylabel="input neuron (row-major)", xlim=(0, 310),
           title="Poisson rates", ylim=(39.5, -0.5))
    return StateFigure(fig, k, len(window), total, counts, rates)


# -- 3. the reward ----------------------------------------------------------------------------
@dataclass
class RewardFigure:
    """What :func:`reward_figure` drew: the figure, the distances (m) and the two rewards."""

    figure: object
    d: np.ndarray
    r_left: np.ndarray
    r_right: np.ndarray


def reward_figure(c_r: float = 0.00025, evaluation: WallFollowingEvaluation | None = None,
                  width: float = 5.0, thickness: float = 0.1) -> RewardFigure:
    """Eq. (6.4) across the corridor (Fig. 6.20), the walls' faces marked, and, with a run, d
    and the right output's reward over it.

    Args:
        c_r: the scaling constant (Table A.5: 0.00025).
        evaluation: a run (:func:`run_maze`) to draw d(t) and r(t) of.
        width, thickness: m, of the corridor (for the walls' faces).
    """
    import matplotlib.pyplot as plt

    half = check.real("width", width, 0.1, unit="m") / 2
    face = half - check.real("thickness", thickness, 0.0, half, unit="m") / 2
    d = np.linspace(-face, face, 201)
    r = wall_reward(d, c_r)
    panels = 2 if evaluation is not None else 1
    fig, axes = plt.subplots(1, panels, figsize=(6.5 * panels, 4), layout="constrained",
                             squeeze=False)
    ax = axes[0, 0]
    ax.plot(d, r[:, 0], color="tab:blue", label="r_left = −c_r d³")
    ax.plot(d, r[:, 1], color="tab:red", label="r_right = +c_r d³")
    ax.axvspan(-0.5, 0.5, color="tab:green", alpha=0.12, label="|d| < 0.5 m")
    for x in (-face, face):
        ax.axvline(x, color="0.3", lw=2)
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.set(xlabel="d: signed distance to the centre line [m] (+ left of travel)",
           ylabel="reward", title=f"eq. (6.4), c_r = {c_r:g}; walls at ±{face:g} m")
    ax.legend(fontsize=8)
    if evaluation is not None:
        rec = evaluation.record
        dist = np.asarray(rec.sensors["distance"])
        ax = axes[0, 1]
        ax.plot(rec.t, dist, color="k", lw=1.0, label="d [m]")
        ax.set(xlabel="t [s]", ylabel="d [m]", ylim=(-face, face),
               title=f"one run, walls {evaluation.wall_height:g} m")
        twin = ax.twinx()
        twin.plot(rec.t, wall_reward(dist, c_r)[:, 1], color="tab:red", lw=0.8)
        twin.set_ylabel("r_right", color="tab:red")
        ax.legend(fontsize=8, loc="upper left")
    return RewardFigure(fig, d, r[:, 0], r[:, 1])


# -- 4. training ------------------------------------------------------------------------------
@dataclass
class TrainingDemo:
    """What :func:`training_demo` drew: the figure and the training."""

    figure: object
    training: WallFollowingTraining

    @property
    def weight_change(self) -> np.ndarray:
        """(40, 2) change of every weight from start to end, pA."""
        return self.training.weights[-1] - self.training.weights[0]


def training_demo(steps: int | None = None, seed: int = 0) -> TrainingDemo:
    """A short training on 2 m walls (:func:`~snakelab.tasks.wall_following.
    train_wall_following`): how far along the lap each episode got (coloured by how it ended,
    hatched in the negative direction), the mean weight of each output over the left and the
    right image half during training, and the weight change as 8×5 maps.

    Args:
        steps: control steps (default 300 under FAST, else 4,000).
        seed: of the initial weights and the Poisson inputs.
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    steps = (300 if FAST else 4000) if steps is None else check.integer("steps", steps, lo=1)
    tr = train_wall_following(steps, seed, weights_every=max(1, steps // 100))
    length = EightMaze().length
    fig = plt.figure(figsize=(14, 7.5), layout="constrained")
    grid = fig.add_gridspec(2, 3)
    ax = fig.add_subplot(grid[0, :2])
    for j, e in enumerate(tr.episodes):
        ax.bar(j, max(e["laps"], 0.0) * length,
               color=END_COLORS.get(e["termination"] or "cut by the budget", "0.6"),
               hatch="//" if e["direction"] < 0 else None, edgecolor="k", lw=0.5)
    handles = [Patch(color=color, label=name) for name, color in END_COLORS.items()]
    handles.append(Patch(facecolor="w", edgecolor="k", hatch="//", label="negative direction"))
    ax.set(xlabel="episode", ylabel="progress along the centre line [m]",
           xticks=range(len(tr.episodes)),
           title=f"{len(tr.episodes)} episode{'s' if len(tr.episodes) != 1 else ''} in "
                 f"{tr.steps} steps ({tr.steps * tr.control_period:g} s)")
    # beside the bars, not over them (the first bar is often the tallest)
    ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    ax = fig.add_subplot(grid[0, 2])
    w = tr.weights.reshape(len(tr.weights), 5, 8, 2)
    for out, color in ((0, "tab:blue"), (1, "tab:red")):
        name = "left" if out == 0 else "right"
        ax.plot(tr.weight_steps, w[:, :, :4, out].mean(axis=(1, 2)), color=color,
                label=f"→ {name}, left half")
        ax.plot(tr.weight_steps, w[:, :, 4:, out].mean(axis=(1, 2)), color=color, ls="--",
                label=f"→ {name}, right half")
    ax.set(xlabel="training step", ylabel="mean weight [pA]", title="weights during training")
    ax.legend(fontsize=7)
    change = tr.weights[-1] - tr.weights[0]
    maps = [fig.add_subplot(grid[1, 0]), fig.add_subplot(grid[1, 1])]
    im = plot_weight_map(maps, change, grid=(5, 8), vmax=max(float(np.abs(change).max()), 1e-9))
    fig.colorbar(im, ax=maps, label="weight change from the start [pA]")
    ax = fig.add_subplot(grid[1, 2])
    ends = [e["termination"] or "cut by the budget" for e in tr.episodes]
    names = [name for name in END_COLORS if name in ends]
    ax.barh(names, [ends.count(name) for name in names],
            color=[END_COLORS[name] for name in names])
    ax.set(xlabel="episodes", title="how the episodes ended")
    ax.xaxis.get_major_locator().set_params(integer=True)
    return TrainingDemo(fig, tr)


# -- 5. runs in the maze ----------------------------------------------------------------------
def _maze_axes(ax, params: WallFollowingParams) -> None:
    maze = params.maze()
    plot_scene(ax, params.world(), target_path=False)
    closed = np.vstack([maze.vertices, maze.vertices[:1]])
    ax.plot(closed[:, 0], closed[:, 1], color="0.6", lw=0.8, ls=":", label="centre line")
    x, y, yaw = maze.start_pose(1)
    ax.plot([x], [y], "k|", ms=14, mew=2)
    ax.set_aspect("equal", adjustable="box")


@dataclass
class MazeFigure:
    """What :func:`maze_figure` drew: the figure and, by label, the run's (finished, error,
    length, steps); the length is Table 6.1's, the head's raw path
    (:data:`~snakelab.tasks.wall_following.TABLE_LENGTH`)."""

    figure: object
    rows: dict


def maze_figure(evaluations: dict) -> MazeFigure:
    """The head's paths in the maze (Fig. 6.26) and d over the distance travelled along the
    centre line, with its turns marked (Fig. 6.25: 16 in the thesis's maze).

    Args:
        evaluations: label -> :class:`~snakelab.tasks.wall_following.WallFollowingEvaluation`,
            all in one maze (its own: the thesis's or one of ``WallFollowingParams``' others).

    Raises:
        ValueError: no evaluations, or runs in mazes of different shapes.
    """
    import matplotlib.pyplot as plt

    if not evaluations:
        raise ValueError("evaluations must hold at least one run (label -> evaluation)")
    shapes = {(p.segment, p.width, p.turn) for p in map(_params, evaluations.values())}
    if len(shapes) > 1:
        raise ValueError(f"evaluations must be runs in one maze; got mazes of (segment, width, "
                         f"turn) {sorted(shapes)}")
    first = _params(next(iter(evaluations.values())))
    maze = first.maze()
    fig = plt.figure(figsize=(14, 6), layout="constrained")
    grid = fig.add_gridspec(1, 2, width_ratios=[1, 1.6])
    ax_map, ax_d = fig.add_subplot(grid[0]), fig.add_subplot(grid[1])
    _maze_axes(ax_map, first)
    rows = {}
    for (label, ev), color in zip(evaluations.items(), plt.rcParams["axes.prop_cycle"].by_key()
                                  ["color"]):
        rec = ev.record
        xy = rec.head_pose[:, :2]
        end = "lap finished" if ev.finished else ev.termination
        ax_map.plot(xy[:, 0], xy[:, 1], color=color, lw=1.2, label=f"{label} ({end})")
        travelled = np.unwrap(2 * np.pi * maze.progress(xy, ev.direction)) / (2 * np.pi)
        travelled = (travelled - travelled[0]) * maze.length
        ax_d.plot(travelled, rec.sensors["distance"], color=color, lw=1.0, label=label)
        rows[label] = (ev.finished, ev.error, ev.length, ev.steps)
    ax_map.set(xlabel="x [m]", ylabel="y [m]", title="head paths (start: the black bar)")
    # below the map: inside, it covered the start of the paths (the black bar)
    ax_map.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)
    turns = len(maze.vertices)
    for j in range(turns):            # the start is mid-way along segment 0: a turn every
        ax_d.axvline((j + 0.5) * maze.segment, color="0.8", lw=0.8, ls="--")  # segment from there
    ax_d.axhline(0.0, color="0.5", lw=0.6)
    ax_d.set(xlabel=f"progress along the centre line [m] (dashed: the {turns} turns)",
             ylabel="d [m] (+ left of travel)", xlim=(0, maze.length),
             title="distance to the centre line over the lap")
    ax_d.legend(fontsize=8)
    return MazeFigure(fig, rows)


@dataclass
class MazeAnimation:
    """What :func:`maze_animation` made: the ``FuncAnimation``, its HTML and the control steps
    shown."""

    animation: object
    html: str
    frame_steps: np.ndarray


def maze_animation(evaluation: WallFollowingEvaluation, frames: int | None = None,
                   n_frames: int = 10, view: float = 6.0, dpi: int = 72,
                   fps: int = 8) -> MazeAnimation:
    """Animate a run: the whole maze with the path so far, a close-up of the body around the
    head, and the sum of the last ``n_frames`` event frames the network reads at that step.

    The animation starts once the event image holds ``n_frames`` frames and at least one
    event: at the first step the head camera has no previous frame to differ from, and over the
    next few the sum of a handful of frames is nearly black. The text is sized for the player's
    default size; the layout is computed once, not per frame.

    Args:
        evaluation: :func:`run_maze` with ``events=True`` and ``record_body=True``.
        frames: how many frames (default 20 under FAST, else 60).
        n_frames: frames condensed in the event image (10).
        view: m, half-width of the close-up.
        dpi, fps: of the frames (the figure is 10 in wide: 720 px at 72 dpi) and the player.

    Raises:
        ValueError: a run without its physics record or its events.
    """
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation

    from snakelab.sim2d.draw import draw_snake

    rec = evaluation.record
    if rec.body is None:
        raise ValueError("evaluation has no physics record: run it with record_body=True")
    events = _events(evaluation)
    n = check.integer("n_frames", n_frames, lo=1, hi=100)
    frames = (20 if FAST else 60) if frames is None else check.integer("frames", frames, lo=2)
    dpi = check.integer("dpi", dpi, lo=20, hi=300)
    busy = np.flatnonzero(np.abs(events.reshape(len(events), -1)).sum(axis=1) > 0)
    first = max(int(busy[0]), n - 1) if busy.size else 0   # the event image full
    first = first if first < rec.steps - 1 else 0
    steps = np.unique(np.linspace(first, rec.steps - 1, frames).round().astype(int))
    body = rec.body
    rows = np.minimum(np.searchsorted(body.t, rec.t[steps]), len(body.t) - 1)
    xy = rec.head_pose[:, :2]
    # 3.3 in high: the maze's equal aspect left the top quarter of a 3.9 in frame empty
    fig, (ax_map, ax_near, ax_ev) = plt.subplots(1, 3, figsize=(10, 3.3), dpi=dpi,
                                                 gridspec_kw={"width_ratios": [1.5, 1, 1]})
    _maze_axes(ax_map, _params(evaluation))
    _maze_axes(ax_near, _params(evaluation))
    path, = ax_map.plot([], [], color="tab:red", lw=1.2)
    head, = ax_map.plot([], [], "o", color="tab:red", ms=5)
    trail, = ax_near.plot([], [], color="tab:red", lw=1.0)
    image = ax_ev.imshow(np.zeros((128, 128)), cmap="magma", vmin=0, vmax=n)
    _crop_line(ax_ev)
    ax_ev.set(xticks=[], yticks=[])
    ax_ev.set_xlabel("image column →", fontsize=9)
    ax_ev.set_ylabel("image row ↓", fontsize=9)
    ax_map.set_title(f"the maze, walls {evaluation.wall_height:g} m", fontsize=10)
    for ax in (ax_map, ax_near):
        ax.set_xlabel("x [m]", fontsize=9)
        ax.set_ylabel("y [m]", fontsize=9)
        ax.tick_params(labelsize=8)
    # the time and d in the close-up's title: a box inside the panel covered the walls
    near_label = ax_near.set_title("", fontsize=10)
    ev_title = ax_ev.set_title("", fontsize=10)
    drawn: list = []

    def update(j):
        k, r = steps[j], rows[j]
        path.set_data(xy[:k + 1, 0], xy[:k + 1, 1])
        head.set_data([xy[k, 0]], [xy[k, 1]])
        trail.set_data(xy[max(0, k - 200):k + 1, 0], xy[max(0, k - 200):k + 1, 1])
        for artist in drawn:
            artist.remove()
        drawn[:] = draw_snake(ax_near, body.positions[r], body.yaw[r], color="tab:gray")
        ax_near.set_xlim(xy[k, 0] - view, xy[k, 0] + view)
        ax_near.set_ylim(xy[k, 1] - view, xy[k, 1] + view)
        near_label.set_text(f"{2 * view:g} m around the head: t = {rec.t[k]:.1f} s, "
                            f"d = {rec.sensors['distance'][k]:+.2f} m")
        window = np.abs(events[max(0, k + 1 - n):k + 1].astype(int)).sum(axis=0)
        image.set_data(window)
        ev_title.set_text(f"|events|, last {n} frames: {int(window.sum())}")
        return [path, head, trail, image, near_label, ev_title, *drawn]

    update(0)
    fig.tight_layout()
    anim = FuncAnimation(fig, update, frames=len(steps), interval=1000 / fps, blit=False)
    html = animation_html(anim, fps=fps, default_mode="once")
    plt.close(fig)
    return MazeAnimation(anim, html, steps)


# -- 6. Table 6.1 -----------------------------------------------------------------------------
@dataclass
class HeightTable:
    """What :func:`height_table` ran and drew: the figure, the evaluations by wall height, the
    rows by height (``mean`` towards the inner wall, ``error``, ``length``, ``finished``,
    ``steps``, ``laps``), the thesis's rows and the printed table."""

    figure: object
    evaluations: dict
    rows: dict
    thesis: dict
    table: str


def height_table(network, heights=HEIGHTS, *, steps: int | None = None, seed: int = 0,
                 runs: dict | None = None) -> HeightTable:
    """One lap attempt per wall height (Table 6.1): snakelab's mean (towards the inner wall),
    error and length beside the thesis's, as a table and as bars.

    Args:
        network: the network.
        heights: wall heights, m.
        steps: the step limit of each run (default as :func:`run_maze`).
        seed: of the Poisson inputs.
        runs: height -> an evaluation made already (e.g. the animated ones), used instead of
            running that height again.
    """
    import matplotlib.pyplot as plt

    runs = dict(runs or {})
    evals = {}
    for h in heights:
        h = float(h)
        evals[h] = runs[h] if h in runs else run_maze(network, h, steps=steps, seed=seed,
                                                      events=False, record_body=False)
    rows = {h: {**ev.row(), "steps": ev.steps, "laps": ev.laps} for h, ev in evals.items()}
    thesis = {h: dict(zip(("mean", "error", "length"), THESIS_TABLE_6_1[h]))
              for h in evals if h in THESIS_TABLE_6_1}
    lines = [f"{'height':>6s} | {'snakelab: mean':>14s} {'error':>6s} {'length':>7s} "
             f"{'lap':>9s} | {'Table 6.1: mean':>15s} {'error':>6s} {'length':>7s}"]
    for h, row in rows.items():
        lap = "finished" if row["finished"] else f"{row['laps']:.2f} lap"
        th = thesis.get(h)
        ref = (f"{th['mean']:15.3f} {th['error']:6.3f} {th['length']:7.2f}" if th else
               f"{'—':>15s} {'—':>6s} {'—':>7s}")
        lines.append(f"{h:5.1f}m | {row['mean']:14.3f} {row['error']:6.3f} {row['length']:7.2f} "
                     f"{lap:>9s} | {ref}")
    fig, axes = plt.subplots(1, 2, figsize=(12, 3.8), layout="constrained")
    x = np.arange(len(rows))
    for ax, key, unit in ((axes[0], "error", "m"), (axes[1], "length", "m")):
        ax.bar(x - 0.2, [r[key] for r in rows.values()], 0.4, color="tab:blue",
               label="snakelab")
        ax.bar(x + 0.2, [thesis.get(h, {}).get(key, np.nan) for h in rows], 0.4,
               color="0.65", label="Table 6.1")
        # R12's criterion at each height: the error at most ERROR_FACTOR × the thesis's, the
        # length within ± LENGTH_TOLERANCE of it (a bar for the bound, a bracket for the band)
        ref = np.array([thesis.get(h, {}).get(key, np.nan) for h in rows])
        if key == "error":
            ax.hlines(ERROR_FACTOR * ref, x - 0.42, x + 0.42, color="k", lw=1.4,
                      label=f"R12's bound (≤ {ERROR_FACTOR:g} × Table 6.1)")
        else:
            ax.errorbar(x - 0.2, ref, yerr=LENGTH_TOLERANCE * ref, fmt="none", ecolor="k",
                        elinewidth=1.2, capsize=6,
                        label=f"R12's band (Table 6.1 ± {100 * LENGTH_TOLERANCE:g} %)")
        for j, r in zip(x, rows.values()):
            if not r["finished"]:
                ax.text(j - 0.2, r[key], "×", ha="center", va="bottom", color="tab:red")
        ax.set(xticks=x, xticklabels=[f"{h:g}" for h in rows], xlabel="wall height [m]",
               ylabel=f"{key} [{unit}]", title=f"{key} per wall height (×: lap not finished)")
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(0.0, -0.18), ncol=3)
    return HeightTable(fig, evals, rows, thesis, "\n".join(lines))


# -- 7. the slider demo -----------------------------------------------------------------------
@dataclass
class EventDemo:
    """What :func:`event_demo` drew: the figure, the threshold, the frames condensed, the
    rendered frames (reused by the next call), the events of the last frame, their number per
    frame, the 5×8 counts and the rates (Hz)."""

    figure: object
    threshold: float
    n_frames: int
    images: np.ndarray
    events: np.ndarray
    events_per_frame: np.ndarray
    counts: np.ndarray
    rates: np.ndarray


def event_demo(threshold: float = 0.15, n_frames: int = 10,
               evaluation: WallFollowingEvaluation | None = None, step: int | None = None,
               images: np.ndarray | None = None, span: int = 20) -> EventDemo:
    """The event threshold ϑ and the frames condensed k on frames the head camera saw along a
    run: the last frame, its events at ϑ, the sum of |events| over the last k frames and the
    8×5 state with its rates.

    Args:
        threshold: ϑ on |Δ log I| (> 0; the sensor's default 0.15).
        n_frames: k (1 … ``span``; Table A.5: 10).
        evaluation: the run whose head poses the frames are rendered from.
        step: the last control step (default the run's middle).
        images: frames rendered already (an earlier call's ``images``), instead of rendering
            ``span + 1`` frames again.
        span: the most frames the demo can condense.
    """
    import matplotlib.pyplot as plt

    th = check.real("threshold", threshold, 0.0, 100.0, lo_open=True)
    span = check.integer("span", span, lo=1, hi=200)
    n = check.integer("n_frames", n_frames, lo=1, hi=span)
    if images is None:
        if evaluation is None:
            raise ValueError("event_demo needs evaluation (a run) or images (frames)")
        k = evaluation.record.steps // 2 if step is None else check.integer(
            "step", step, lo=0, hi=evaluation.record.steps - 1)
        images = render_frames(evaluation, np.arange(max(0, k - span), k + 1))
    images = np.asarray(images)
    if len(images) < 2:
        raise ValueError(f"images must hold at least 2 frames, got {len(images)}")
    events = np.array([dvs_events(a, b, th) for a, b in zip(images[:-1], images[1:])])
    window = events[-n:]
    enc = _encode(window, n)
    counts, rates = enc.counts(), enc.rates()
    total = np.abs(window.astype(int)).sum(axis=0)
    per_frame = np.abs(events.astype(int)).sum(axis=(1, 2))
    fig, axes = plt.subplots(1, 4, figsize=(15, 3.9), layout="constrained")
    axes[0].imshow(images[-1])
    axes[0].set(title="the camera's last frame", xticks=[], yticks=[])
    axes[1].imshow(_events_rgb(events[-1]))
    axes[1].set(title=f"its events at ϑ = {th:g}: {per_frame[-1]}", xticks=[], yticks=[])
    axes[2].imshow(total, cmap="magma")
    _crop_line(axes[2])
    axes[2].set(title=f"|events| of the last {len(window)} frames: {int(total.sum())}",
                xticks=[], yticks=[])
    im = axes[3].imshow(rates.reshape(5, 8), cmap="magma", vmin=0, vmax=300)
    axes[3].set(title="the state: rates of the 8 × 5 inputs", xticks=range(8), yticks=range(5),
                xlabel="column block", ylabel="row block")
    fig.colorbar(im, ax=axes[3], label="Hz", shrink=0.8)
    return EventDemo(fig, th, n, images, events[-1], per_frame, counts, rates)
