"""Figures behind course chapter 9: target tracking, the whole hierarchy learning (thesis §6.3).

The learner sees the loop of Fig. 6.1 for one task — camera → red-target mask → rates →
R-STDP network → decoder → bias → CPG → joints → physics, with the reward of eqs. 6.2–6.3
written into the synapses every 50 ms — and watches it learn:

- :func:`draw_architecture` names the snakelab module or class behind every box;
- :func:`mask_demo` shows why the encoder reads the red-target mask, not the raw red channel
  (the renderer's floor and sky are high in red, ``docs/conventions.md#red-target-mask``);
- :func:`reward_demo` draws r(d) = 2/(1 + e^{−γd}) − 1 (eq. 6.3) for a γ and the two output
  groups' opposite-sign rewards;
- :func:`training_demo` runs a short training (:func:`snakelab.tasks.tracking.train_tracking`)
  with γ, λ and the maximum input rate as arguments, and draws episode lengths, mean |d|, the
  weights during training and the weight change (Fig. 6.8);
- :func:`weights_demo` draws a network's weights as maps over the image (Fig. 6.9) and, with a
  training, their trajectories;
- :func:`evaluate_tracks`, :func:`tracks_figure`, :func:`compare_controllers` and
  :func:`evaluation_demo` run frozen networks along tracks
  (:func:`snakelab.tasks.tracking.evaluate_tracking`) and draw the paths (Fig. 6.11);
- :func:`tracking_animation` animates the runs: the top view beside the head camera's view.

As in :mod:`snakelab.widgets`, every function takes plain numbers, returns its figure together
with the numbers it shows so that tests can check them, and picks short runs under
:data:`snakelab.config.FAST`. The runs come from :mod:`snakelab.tasks`; nothing here computes a
model of its own.

Units: m, s, rad; rates in Hz; weights in pA; training time in control steps of 50 ms.
"""

from __future__ import annotations

import dataclasses
import importlib
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from snakelab import _validate as check
from snakelab.coding import image_to_rates
from snakelab.config import FAST
from snakelab.sim2d import Camera, animation_html, red_mask
from snakelab.tasks import double_sine, ladder_path, tracking_arena, training_sine, zigzag_path
from snakelab.figures import plot_paths, plot_weight_history, plot_weight_map
from snakelab.coding import MaskEncoder
from snakelab.tasks.common import target_offset, tracking_reward
from snakelab.tasks.registry import load_shipped
from snakelab.tasks.tracking import (TRAINING, TrackingEvaluation, TrackingTraining,
                                     baseline_networks, evaluate_tracking, tracking_network,
                                     train_tracking)


__all__ = ["ARCHITECTURE", "ASSEMBLY", "REWARD_PATH", "ArchitectureFigure", "CompareDemo",
           "EvaluationDemo", "MaskDemo", "RewardDemo", "TrackingAnimation", "TrainingDemo",
           "THESIS_LEARNED_BY", "THESIS_MEAN_ABS_D", "THESIS_TRAINING_STEPS", "WeightsDemo",
           "camera_frames", "compare_controllers", "comparison_summary", "draw_architecture",
           "evaluate_tracks", "evaluation_demo", "mask_demo", "resolve", "reward_demo",
           "start_frame", "test_tracks", "thesis_table", "tracking_animation", "tracks_figure",
           "training_demo", "weights_demo"]

#: The boxes of the tracking loop (Fig. 6.1 for this task), in signal order: the box, what it
#: does, the snakelab object that does it.
ARCHITECTURE = [
    ("camera", "64×64 RGB, 90°", "snakelab.sim2d.Camera"),
    ("red mask", "red, not grey\nor white", "snakelab.sim2d.red_mask"),
    ("encoder", "crop, 4×16 blocks,\n≤ 300 Hz", "snakelab.coding.MaskEncoder"),
    ("SNN", "Poisson → parrots\n→ R-STDP → 2 LIF", "snakelab.snn.RSTDPNetwork"),
    ("decoder", "C = c·(m_L − m_R),\nsmoothed by τ", "snakelab.coding.SteeringDecoder"),
    ("radius limit", "r ∈ [1, 25] m", "snakelab.tasks.common.RadiusLimit"),
    ("speed", "gait frequency\nfrom the distance", "snakelab.tasks.common.KeepPace"),
    ("CPG", "gradient chain,\nbias C, ω", "snakelab.control.CPGController"),
    ("snake", "8 joints, wheels,\npymunk", "snakelab.sim2d.Snake2D"),
]

#: The reward branch: from the mask to the dopamine of the two output groups.
REWARD_PATH = [
    ("offset d", "2·M10/(M00·W) − 1\n(eq. 6.2)", "snakelab.tasks.common.target_offset"),
    ("reward r", "2/(1 + e^(−γd)) − 1\n(eq. 6.3)", "snakelab.tasks.common.tracking_reward"),
    ("dopamine", "n = λ·(−r, +r)\nleft, right group", "snakelab.snn.RSTDPNetwork.step"),
]

#: What assembles the boxes: the stack, the task, the loop.
ASSEMBLY = ("snakelab.tasks.tracking.tracking_stack", "snakelab.tasks.tracking.TargetTracking",
            "snakelab.tasks.Environment")


def resolve(path: str) -> Any:
    """The object a dotted ``snakelab.…`` path names (module, then attributes)."""
    parts = path.split(".")
    for k in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:k]))
        except ImportError:
            continue
        for name in parts[k:]:
            obj = getattr(obj, name)
        return obj
    raise ImportError(f"cannot import any prefix of {path!r}")


# -- the architecture ---------------------------------------------------------------------------
@dataclass
class ArchitectureFigure:
    """What :func:`draw_architecture` drew: the figure and the (box, snakelab path) pairs."""

    figure: object
    boxes: list


def draw_architecture(ax=None) -> ArchitectureFigure:
    """The tracking loop as a block diagram: every box with what it does and where it lives.

    The top row is the control path of one 50 ms step (:data:`ARCHITECTURE`), the bottom row
    the reward branch (:data:`REWARD_PATH`) that writes dopamine into the network's synapses
    during training; an arrow from the snake back to the camera closes the loop through the
    world (the target moves, the head turns).
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

    if ax is None:
        _, ax = plt.subplots(figsize=(16, 5))
    w, h, gap = 1.45, 1.15, 0.28
    colors = plt.cm.viridis(np.linspace(0.1, 0.9, len(ARCHITECTURE)))

    def box(x, y, name, what, path, color, fontsize=7):
        ax.add_patch(FancyBboxPatch((x, y), w, h, boxstyle="round,pad=0.04", fc=color,
                                    alpha=0.35, ec="k"))
        ax.text(x + w / 2, y + 0.82 * h, name, ha="center", va="center", fontsize=9,
                weight="bold")
        ax.text(x + w / 2, y + 0.48 * h, what, ha="center", va="center", fontsize=fontsize)
        short = path.removeprefix("snakelab.")
        if len(short) > 20:                  # two lines, split at the last dot: a long path
            head, _, name = short.rpartition(".")        # ran into its neighbour's box
            short = f"{head}.\n{name}"
        ax.text(x + w / 2, y + 0.14 * h, short, ha="center", va="center", fontsize=6,
                family="monospace")

    def arrow(a, b, **kw):
        ax.add_patch(FancyArrowPatch(a, b, arrowstyle="-|>", mutation_scale=11, **kw))

    for k, (name, what, path) in enumerate(ARCHITECTURE):
        x = k * (w + gap)
        box(x, 0.0, name, what, path, colors[k])
        if k < len(ARCHITECTURE) - 1:
            arrow((x + w + 0.03, h / 2), (x + w + gap - 0.03, h / 2))
    y_r = -2.0
    x_mask, x_snn = 1 * (w + gap), 3 * (w + gap)
    xs = [x_mask, 2 * (w + gap), x_snn]
    for k, (name, what, path) in enumerate(REWARD_PATH):
        box(xs[k], y_r, name, what, path, "tab:orange")
        if k < len(REWARD_PATH) - 1:
            arrow((xs[k] + w + 0.03, y_r + h / 2), (xs[k + 1] - 0.03, y_r + h / 2),
                  color="tab:orange")
    arrow((x_mask + w / 2, -0.05), (x_mask + w / 2, y_r + h + 0.05), color="tab:orange")
    arrow((x_snn + w / 2, y_r + h + 0.05), (x_snn + w / 2, -0.05), color="tab:orange", ls="--")
    ax.text(x_snn + w / 2 + 0.08, (y_r + h) / 2 - 0.05, "training only", fontsize=7,
            color="tab:orange", va="center")
    right = (len(ARCHITECTURE) - 1) * (w + gap) + w / 2
    ax.add_patch(FancyArrowPatch((right, h + 0.05), (w / 2, h + 0.05),
                                 connectionstyle="arc3,rad=0.12", arrowstyle="-|>",
                                 mutation_scale=11, color="tab:gray"))
    ax.text(right / 2 + w / 4, h + 1.05, "the world: the target moves, the head turns",
            ha="center", fontsize=8, color="tab:gray")
    ax.text(6 * (w + gap), y_r + h / 2,
            "assembled by\n" + "\n".join(p.removeprefix("snakelab.") for p in ASSEMBLY),
            fontsize=7, family="monospace", va="center")
    ax.set_xlim(-0.2, len(ARCHITECTURE) * (w + gap))
    ax.set_ylim(y_r - 0.3, h + 1.5)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title("Target tracking: one control step every 50 ms (thesis Fig. 6.1, §6.3)")
    boxes = [(name, path) for name, _, path in ARCHITECTURE + REWARD_PATH]
    return ArchitectureFigure(ax.figure, boxes)


# -- mask and reward ------------------------------------------------------------------------------
def start_frame(turn_deg: float = 15.0, track=None, camera: Camera | None = None):
    """The head camera's frame at the start of a tracking episode, the head turned by
    ``turn_deg`` (degrees, + left) away from facing the target.

    Returns:
        (image (H, W, 3) in [0, 1], the world, the head pose).
    """
    turn = math.radians(check.real("turn_deg", turn_deg, -45.0, 45.0, unit="deg"))
    world = tracking_arena(path=track, walls=False)
    x, y, yaw = world.extras["start_pose"]
    pose = np.array([x, y, yaw + turn])
    return (camera or Camera()).render(world, pose), world, pose


@dataclass
class MaskDemo:
    """What :func:`mask_demo` drew: the frame, its red-target mask, the offset d of the mask
    (eq. 6.2), the mean red value of the pixels outside and inside the mask, the share of all
    pixels whose red value exceeds 0.5, and the encoder's rates (Hz) from the red channel and
    from the mask."""

    figure: object
    image: np.ndarray
    mask: np.ndarray
    offset: float | None
    red_background: float
    red_target: float
    bright_fraction: float
    rates_red: np.ndarray
    rates_mask: np.ndarray


def mask_demo(turn_deg: float = 15.0, encoder: MaskEncoder | None = None) -> MaskDemo:
    """The raw red channel beside the red-target mask, and what the encoder makes of each.

    Args:
        turn_deg: degrees the head is turned away from the target at the start pose (+ left,
            so the target appears right of the centre).
        encoder: the image encoder (default :class:`~snakelab.coding.MaskEncoder`).
    """
    import matplotlib.pyplot as plt

    image, _, _ = start_frame(turn_deg)
    mask = red_mask(image)
    enc = encoder or MaskEncoder()
    params = enc.params
    rates_red = image_to_rates(image[..., 0], params)
    rates_mask = enc.encode({enc.key: mask})
    d = target_offset(mask)
    red = image[..., 0]
    fig, ax = plt.subplots(1, 5, figsize=(18, 3.6), layout="constrained")
    ax[0].imshow(image, interpolation="nearest")
    ax[0].set_title("camera frame (blue: crop)")
    ax[1].imshow(red, cmap="Reds", vmin=0, vmax=1, interpolation="nearest")
    ax[1].set_title(f"red channel: {100 * (red > 0.5).mean():.0f} % > 0.5")
    ax[2].imshow(mask, cmap="gray_r", interpolation="nearest")
    if d is not None:
        ax[2].axvline((d + 1) / 2 * mask.shape[1] - 0.5, color="tab:orange",
                      label=f"d = {d:+.2f}")
        ax[2].legend(fontsize="x-small", loc="lower right")
    ax[2].set_title(f"red-target mask: {int(mask.sum())} px")
    for a in ax[:3]:
        for row in (params.crop[0], image.shape[0] - params.crop[1]):
            a.axhline(row - 0.5, color="tab:blue", lw=0.8)
    for a, r, title in ((ax[3], rates_red, "rates: red channel"),
                        (ax[4], rates_mask, "rates: mask")):
        im = a.imshow(r.reshape(params.grid), cmap="magma", vmin=0, vmax=params.max_rate,
                      aspect="auto")
        a.set(title=title, xlabel="column block")
        a.xaxis.get_major_locator().set_params(integer=True)   # whole blocks, no 2.5
        a.yaxis.get_major_locator().set_params(integer=True)
    ax[3].set_ylabel("row block")
    fig.colorbar(im, ax=ax[3:], shrink=0.8, label="Hz")
    return MaskDemo(fig, image, mask, d, float(red[~mask].mean()),
                    float(red[mask].mean()) if mask.any() else math.nan,
                    float((red > 0.5).mean()), rates_red, rates_mask)


@dataclass
class RewardDemo:
    """What :func:`reward_demo` drew: the offsets d, the reward r(d) for γ and for the
    thesis's γ = 8, and the reward of the left and the right output group (−r, +r)."""

    figure: object
    d: np.ndarray
    r: np.ndarray
    r_thesis: np.ndarray
    left: np.ndarray
    right: np.ndarray


def reward_demo(gamma: float = 8.0, n: int = 201) -> RewardDemo:
    """The reward of eq. 6.3 over the offset d ∈ [−1, 1] and how it reaches the two outputs.

    Args:
        gamma: steepness γ (> 0); the thesis's γ = 8 is drawn dashed beside it.
        n: points on the d axis.
    """
    import matplotlib.pyplot as plt

    g = check.real("gamma", gamma, 0.0, 1e3, lo_open=True)
    d = np.linspace(-1.0, 1.0, check.integer("n", n, lo=3))
    r, r8 = tracking_reward(d, g), tracking_reward(d, 8.0)
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.6))
    ax[0].plot(d, r, lw=2, label=f"γ = {g:g}" + (" (the thesis's)" if g == 8.0 else ""))
    if g != 8.0:                                 # the thesis's curve, when it is another one
        ax[0].plot(d, r8, "--", color="0.5", label="γ = 8 (the thesis's)")
    ax[0].axhline(0, color="0.8", lw=0.8)
    ax[0].axvline(0, color="0.8", lw=0.8)
    ax[0].set(xlabel="offset d of the target (−1: left edge, +1: right edge)",
              ylabel="reward r", title=r"$r = 2/(1 + e^{-\gamma d}) - 1$  (eq. 6.3)",
              ylim=(-1.05, 1.05))
    ax[0].legend(fontsize="small")
    ax[1].plot(d, -r, color="tab:blue", label="to the left output: −r")
    ax[1].plot(d, r, color="tab:red", label="to the right output: +r")
    ax[1].axhline(0, color="0.8", lw=0.8)
    ax[1].set(xlabel="offset d", ylabel="reward of the synapse group",
              title="opposite signs for the two output groups", ylim=(-1.05, 1.05))
    ax[1].legend(fontsize="small")
    fig.tight_layout()
    return RewardDemo(fig, d, np.asarray(r), np.asarray(r8), -np.asarray(r), np.asarray(r))


# -- training -------------------------------------------------------------------------------------
@dataclass
class TrainingDemo:
    """What :func:`training_demo` drew: the figure, the training, per episode its control steps,
    termination and mean |d| (NaN if the target was never in view), and the weight change
    (n_inputs, 2) pA from the start to the end of the training."""

    figure: object
    training: TrackingTraining
    episode_steps: np.ndarray
    terminations: list
    episode_mean_abs_d: np.ndarray
    weight_change: np.ndarray


def training_demo(steps: int | None = None, seed: int = 0, gamma: float = 8.0,
                  reward_factor: float = 0.0015, max_rate: float = 300.0,
                  progress: bool = True) -> TrainingDemo:
    """A short training from the untrained network (thesis §6.3.5, Fig. 6.8), live.

    Args:
        steps: control steps of 50 ms (default 150 under FAST, else 3,000).
        seed: seed of the weights, the Poisson inputs and the start headings.
        gamma: γ of the reward (eq. 6.3).
        reward_factor: λ, the dopamine written per unit of reward (Table A.3: 0.0015).
        max_rate: Hz of an input block full of target pixels (300).
        progress: a tqdm bar (steps, episodes, the last episode's mean |d|).
    """
    import matplotlib.pyplot as plt

    steps = (150 if FAST else 3000) if steps is None else check.integer("steps", steps, lo=1)
    params = dataclasses.replace(TRAINING, gamma=check.real("gamma", gamma, 0.0, 1e3,
                                                             lo_open=True))
    net = tracking_network(seed, reward_factor=check.real("reward_factor", reward_factor,
                                                          0.0, 10.0))
    w0 = net.weights
    encoder = MaskEncoder(max_rate=check.real("max_rate", max_rate, 0.0, 1000.0, unit="Hz"))
    tr = train_tracking(steps, seed, params=params, network=net, encoder=encoder,
                        weights_every=max(1, steps // 100), progress=progress)
    ep_steps = np.array([e["steps"] for e in tr.episodes])
    ep_start = np.array([e["start"] for e in tr.episodes])
    ep_d = np.array([e["mean_abs_offset"] for e in tr.episodes])
    terms = [e["termination"] for e in tr.episodes]
    dw = tr.weights[-1] - w0
    fig, ax = plt.subplots(1, 5, figsize=(18, 3.8), layout="constrained",
                           gridspec_kw={"width_ratios": [1, 1, 1.3, 0.75, 0.75]})
    colors = {"target lost": "tab:red", "step limit": "tab:green", None: "tab:gray"}
    ax[0].bar(ep_start, ep_steps, width=ep_steps, align="edge",
              color=[colors.get(t, "tab:gray") for t in terms], edgecolor="k", lw=0.5)
    ax[0].axhline(params.max_steps, color="tab:green", ls="--", lw=1)
    ax[0].set(xlabel="training step", ylabel="steps in the episode",
              title="episodes (red: lost, green: step limit, grey: cut)")
    ax[1].plot(ep_start + ep_steps, ep_d, "o-")
    ax[1].set(xlabel="training step (end of episode)", ylabel="mean |d| in view",
              title="mean offset per episode", ylim=(0, 1), xlim=(0, 1.04 * max(tr.steps, 1)))
    plot_weight_history(ax[2], tr.weight_steps, tr.weights)
    # one map per output, integer block indices, one colour scale: the same quantity (pA)
    lim = max(float(np.abs(dw).max()), 1e-9)
    rows, cols = encoder.params.grid
    for a, k, name in ((ax[3], 0, "left"), (ax[4], 1, "right")):
        img = a.imshow(dw[:, k].reshape(rows, cols), cmap="RdBu_r", vmin=-lim, vmax=lim,
                       aspect="auto")
        a.set(title=f"Δw → {name} output", xlabel="column block",
              xticks=range(0, cols, max(1, cols // 4)), yticks=range(rows))
    ax[3].set_ylabel("row block")
    ax[4].tick_params(labelleft=False)
    fig.colorbar(img, ax=list(ax[3:]), label="weight change [pA]")
    fig.suptitle(f"{tr.steps} training steps, γ = {gamma:g}, λ = {reward_factor:g}, "
                 f"max rate {max_rate:g} Hz: {len(tr.episodes)} episode(s)")
    return TrainingDemo(fig, tr, ep_steps, terms, ep_d, dw)


@dataclass
class WeightsDemo:
    """What :func:`weights_demo` drew: the figure and the mean weight (pA) of each output
    (columns: left, right) over the left and the right half of the image (rows)."""

    figure: object
    half_means: np.ndarray


def weights_demo(weights, training: TrackingTraining | None = None, grid=(4, 16)) -> WeightsDemo:
    """A network's weights as two maps over the input grid (Fig. 6.9) and, given the training
    that made them, the weights during that training (Fig. 6.8, bottom).

    Args:
        weights: (rows·cols, 2) weights, pA (e.g. ``network.weights``).
        training: a :class:`~snakelab.tasks.tracking.TrackingTraining` (optional).
        grid: (rows, cols) of the input layer.
    """
    import matplotlib.pyplot as plt

    w = check.array("weights", weights, shape=(grid[0] * grid[1], 2))
    ncols = 3 if training is not None else 2
    fig, ax = plt.subplots(1, ncols, figsize=(5.5 * ncols, 3.6), layout="constrained")
    im = plot_weight_map(ax[:2], w, grid)
    fig.colorbar(im, ax=list(ax[:2]), shrink=0.85, label="pA")
    if training is not None:
        plot_weight_history(ax[2], training.weight_steps, training.weights, grid)
    half = grid[1] // 2
    wg = w.reshape(grid[0], grid[1], 2)
    means = np.array([[wg[:, :half, k].mean() for k in (0, 1)],
                      [wg[:, half:, k].mean() for k in (0, 1)]])
    return WeightsDemo(fig, means)


#: The thesis's trained network on its training track: mean |d| ≈ 0.188 (§6.3.5, Fig. 6.10).
THESIS_MEAN_ABS_D = 0.188
#: Steps the thesis trained for, and the step shortly before which its network first followed
#: the target through the first turn, its episodes growing from then on (§6.3.5, Fig. 6.8).
THESIS_TRAINING_STEPS = 25_000
THESIS_LEARNED_BY = 20_000


def thesis_table(meta: dict, training_run: TrackingEvaluation) -> str:
    """The shipped network's training beside the thesis's (§6.3.5), as a printed table.

    Args:
        meta: the shipped network's metadata (:func:`snakelab.tasks.load_shipped`): ``steps``
            and ``learned_at_step``.
        training_run: the network evaluated on the training sine (its mean |d| is compared with
            :data:`THESIS_MEAN_ABS_D`; a run cut short says over how many steps).
    """
    learned = meta.get("learned_at_step")
    ours_learned = ("never" if learned is None else
                    f"step {learned:,} (an episode on each side ran to the step limit)")
    run = f"{training_run.mean_abs_offset:.3f} over {training_run.record.steps:,} steps"
    if not training_run.finished:
        run += f", target lost at step {training_run.lost_at}"
    rows = [("", "thesis (§6.3.5)", "snakelab (data/tracking_network.npz)"),
            ("training steps", f"{THESIS_TRAINING_STEPS:,}", f"{meta.get('steps', 0):,}"),
            ("learned by", f"shortly before step {THESIS_LEARNED_BY:,} (first turn, Fig. 6.8)",
             ours_learned),
            ("mean |d|, training sine", f"≈ {THESIS_MEAN_ABS_D} (Fig. 6.10)", run)]
    w0, w1 = (max(len(r[k]) for r in rows) for k in (0, 1))
    return "\n".join(f"{a:{w0}s}  {b:{w1}s}  {c}" for a, b, c in rows)


# -- evaluation -----------------------------------------------------------------------------------
def test_tracks() -> dict:
    """The three test tracks of Fig. 6.4, by name (double sine, zigzag, ladder)."""
    return {"double sine": double_sine(), "zigzag": zigzag_path(), "ladder": ladder_path()}


test_tracks.__test__ = False          # not a pytest test, despite its name


def evaluate_tracks(network, tracks: dict | None = None, steps: int | None = None,
                    seed: int = 0) -> dict[str, TrackingEvaluation]:
    """A frozen network along each track (:func:`~snakelab.tasks.tracking.evaluate_tracking`).

    Args:
        network: the network (e.g. :func:`snakelab.tasks.load_shipped`'s).
        tracks: name -> track (default :func:`test_tracks`).
        steps: control steps per track (default: each track to its end).
        seed: of the Poisson inputs.
    """
    tracks = test_tracks() if tracks is None else dict(tracks)
    return {name: evaluate_tracking(network, track, steps=steps, seed=seed)
            for name, track in tracks.items()}


def _path(ev: TrackingEvaluation):
    return ev.record.head_pose[:, :2], ev.lost_at


def tracks_figure(evaluations: dict[str, TrackingEvaluation], label: str = "snake"):
    """The target's track and the head's path on each track (Fig. 6.11); returns the figure.

    Each panel's legend, outside it on the right, names the target's track (solid blue), the
    target's position at t = 0 (the green dot: the snake starts 1 m behind it), the head's
    path (dashed) and, for a lost target, the × where it was lost.
    """
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    n = len(evaluations)
    fig, ax = plt.subplots(n, 1, figsize=(10.5, 1.8 * n + 0.4), squeeze=False,
                           layout="constrained")
    for a, (name, ev) in zip(ax[:, 0], evaluations.items()):
        kept = (f"target kept for all {ev.record.steps} steps" if ev.finished
                else f"target lost at step {ev.lost_at}")
        plot_paths(a, ev.track, {f"head path ({label})": _path(ev)}, ev.record.steps * 0.05,
                   title=f"{name}: {kept}, mean |d| = {ev.mean_abs_offset:.3f}")
        handles, labels = a.get_legend_handles_labels()
        labels = ["target at t = 0" if t == "target's start" else t for t in labels]
        if not ev.finished:
            handles.append(Line2D([], [], ls="", marker="x", color="k", ms=8, mew=2))
            labels.append("target lost here")
        a.legend(handles, labels, fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig


@dataclass
class CompareDemo:
    """What :func:`compare_controllers` drew: the figure, the evaluations by controller and a
    table by controller: ``finished``, ``lost_at``, ``mean_abs_offset``, ``path_length`` (m),
    ``mean_distance`` (m, to the target)."""

    figure: object
    evaluations: dict
    table: dict


def compare_controllers(track=None, steps: int | None = None, seed: int = 0,
                        network=None) -> CompareDemo:
    """The trained network beside the Braitenberg and the untrained baselines on one track.

    Args:
        track: the track (default the double sine of Fig. 6.4).
        steps: control steps (default 300 under FAST, else the whole track).
        seed: of the Poisson inputs and the untrained weights.
        network: the trained network (default the shipped one).
    """
    import matplotlib.pyplot as plt

    track = double_sine() if track is None else track
    steps = (300 if FAST else None) if steps is None else steps
    nets = {"trained": network if network is not None else load_shipped("tracking")[0],
            **baseline_networks(seed)}
    evals = {k: evaluate_tracking(net, track, steps=steps, seed=seed) for k, net in nets.items()}
    table = {k: {"finished": e.finished, "lost_at": e.lost_at,
                 "mean_abs_offset": e.mean_abs_offset, "path_length": e.path_length,
                 "mean_distance": float(np.mean(e.record.sensors["true_distance"]))}
             for k, e in evals.items()}
    fig, ax = plt.subplots(2, 1, figsize=(12, 6.5), gridspec_kw={"height_ratios": [1.4, 1]})
    longest = max(e.record.steps for e in evals.values())
    plot_paths(ax[0], track, {k: _path(e) for k, e in evals.items()}, longest * 0.05,
               title="three controllers, one track (× where the target was lost)")
    ax[0].legend(fontsize="small", loc="upper right", ncol=4)
    for k, e in evals.items():
        ax[1].plot(e.record.t, e.record.sensors["true_distance"], label=k)
    ax[1].set(xlabel="t [s]", ylabel="distance to the target [m]")
    ax[1].legend(fontsize="small")
    fig.tight_layout()
    return CompareDemo(fig, evals, table)


def comparison_summary(table: dict, reference: str = "trained") -> str:
    """One sentence per baseline of :func:`compare_controllers`' table, computed from its
    numbers: whether it kept the target, and its mean |d| as a multiple of ``reference``'s.

    Args:
        table: ``CompareDemo.table`` (name -> ``finished``, ``lost_at``, ``mean_abs_offset``).
        reference: the row the others are measured against.
    """
    if reference not in table:
        raise ValueError(f"reference must be one of {sorted(table)}, got {reference!r}")
    ref = table[reference]
    d_ref = ref["mean_abs_offset"]
    lines = []
    for name, row in table.items():
        if name == reference:
            continue
        kept = ("keeps the target to the end" if row["finished"]
                else f"loses the target at step {row['lost_at']}")
        also = " too" if row["finished"] and ref["finished"] else ""
        d = row["mean_abs_offset"]
        if math.isfinite(d) and math.isfinite(d_ref) and d_ref > 0:
            how = (f", with a mean |d| {d / d_ref:.1f} times the {reference} network's "
                   f"({d:.3f} against {d_ref:.3f})")
        else:
            how = ""
        lines.append(f"The {name} network {kept}{also}{how}.")
    return "\n".join(lines)


@dataclass
class EvaluationDemo:
    """What :func:`evaluation_demo` drew: the figure and the evaluation."""

    figure: object
    evaluation: TrackingEvaluation


def evaluation_demo(max_rate: float = 300.0, track: str = "double sine",
                    steps: int | None = None, seed: int = 0, network=None) -> EvaluationDemo:
    """The shipped (or a given) network along a track with another maximum input rate: fewer
    input spikes drive the outputs less, so the decoder's activity τ and the turns shrink.

    Args:
        max_rate: Hz of an input block full of target pixels (trained with 300).
        track: ``"training sine"`` or a name of :func:`test_tracks`.
        steps: control steps (default 200 under FAST, else 1,200).
        seed: of the Poisson inputs.
        network: the network (default the shipped one).
    """
    import matplotlib.pyplot as plt

    tracks = {"training sine": training_sine(), **test_tracks()}
    if track not in tracks:
        raise ValueError(f"track must be one of {sorted(tracks)}, got {track!r}")
    steps = (200 if FAST else 1200) if steps is None else steps
    net = network if network is not None else load_shipped("tracking")[0]
    enc = MaskEncoder(max_rate=check.real("max_rate", max_rate, 0.0, 1000.0, unit="Hz"))
    ev = evaluate_tracking(net, tracks[track], steps=steps, seed=seed, encoder=enc)
    d = np.asarray(ev.record.sensors["offset"], dtype=float)          # NaN: out of view
    fig, ax = plt.subplots(1, 2, figsize=(14, 3.6), gridspec_kw={"width_ratios": [1.6, 1]})
    plot_paths(ax[0], ev.track, {"head path": _path(ev)}, ev.record.steps * 0.05,
               title=f"{track}, max rate {max_rate:g} Hz: "
                     + ("kept" if ev.finished else f"lost at step {ev.lost_at}"))
    ax[0].legend(fontsize="small", loc="best")      # which line is the target's, which the head's
    ax[1].plot(ev.record.t, d, lw=1)
    ax[1].axhline(0, color="0.7", lw=0.8)
    ax[1].set(xlabel="t [s]", ylabel="offset d", ylim=(-1, 1),
              title=f"mean |d| = {ev.mean_abs_offset:.3f}")
    fig.tight_layout()
    return EvaluationDemo(fig, ev)


# -- animation ------------------------------------------------------------------------------------
@dataclass
class TrackingAnimation:
    """What :func:`tracking_animation` made: the ``FuncAnimation``, its HTML (``to_jshtml``),
    the control steps shown, and the camera frames of each track at those steps
    (name -> (frames, H, W, 3))."""

    animation: object
    html: str
    frame_steps: np.ndarray
    images: dict


def camera_frames(evaluation: TrackingEvaluation, steps, camera: Camera | None = None) -> np.ndarray:
    """The head camera's frames at the given control steps of an evaluation, rendered again
    from the recorded head poses with the target where it was (the task's arena, without
    walls), so an animation need not keep every frame of a long run."""
    cam = camera or Camera()
    world = tracking_arena(path=evaluation.track, duration=evaluation.steps * 0.05, walls=False)
    rec = evaluation.record
    out = []
    for k in np.asarray(steps, dtype=int):
        world.update_target(float(rec.t[k]))
        out.append(cam.render(world, rec.head_pose[k]))
    return np.asarray(out)


def _camera_caption(ev: TrackingEvaluation, k: int) -> str:
    d = float(ev.record.sensors["offset"][k])
    return f"t = {ev.record.t[k]:.1f} s, " + ("no target" if math.isnan(d) else f"d = {d:+.2f}")


def tracking_animation(evaluations: dict[str, TrackingEvaluation], frames: int | None = None,
                       dpi: int = 72, fps: int = 8) -> TrackingAnimation:
    """Animate the runs: per track, the top view (track, head path so far, target) beside the
    head camera's view, at ``frames`` control steps spread over the longest run.

    The text is sized for the player's default size (about 10 pt at ``dpi``); the layout is
    computed once, not per frame, so each frame costs one draw.

    Args:
        evaluations: name -> evaluation (e.g. :func:`evaluate_tracks`).
        frames: how many frames (default 20 under FAST, else 40).
        dpi: of the frames (the figure is 8 in wide: 576 px at 72 dpi).
        fps: frames per second of the player.
    """
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation

    if not evaluations:
        raise ValueError("evaluations must name at least one run")
    frames = (20 if FAST else 40) if frames is None else check.integer("frames", frames, lo=2)
    dpi = check.integer("dpi", dpi, lo=20, hi=300)
    longest = max(ev.record.steps for ev in evaluations.values())
    steps = np.unique(np.linspace(0, longest - 1, frames).round().astype(int))
    names = list(evaluations)
    idx = {n: np.minimum(steps, evaluations[n].record.steps - 1) for n in names}
    images = {n: camera_frames(evaluations[n], idx[n]) for n in names}
    fig, ax = plt.subplots(len(names), 2, figsize=(8, 2.5 * len(names) + 0.5), squeeze=False,
                           gridspec_kw={"width_ratios": [2.6, 1]}, dpi=dpi)
    artists = []
    for r, (row, n) in enumerate(zip(ax, names)):
        ev = evaluations[n]
        xy = ev.record.head_pose[:, :2]
        pts = np.asarray(ev.track(np.linspace(0.0, ev.record.steps * 0.05, 400)))
        row[0].plot(pts[:, 0], pts[:, 1], color="tab:blue", lw=1.5, alpha=0.5,
                    label="target's track")
        path, = row[0].plot([], [], color="tab:red", lw=1.2, label="head path so far")
        head, = row[0].plot([], [], "o", color="tab:red", ms=4, label="head")
        target, = row[0].plot([], [], "o", color="crimson", mec="k", ms=7, label="target")
        both = np.vstack([pts, xy])
        row[0].set_xlim(both[:, 0].min() - 1, both[:, 0].max() + 1)
        row[0].set_ylim(both[:, 1].min() - 1, both[:, 1].max() + 1)
        row[0].set_aspect("equal", adjustable="box")
        row[0].set_title(f"{n}: top view", fontsize=11)
        row[0].set_xlabel("x [m]", fontsize=10)
        row[0].set_ylabel("y [m]", fontsize=10)
        row[0].tick_params(labelsize=9)
        if r == 0:
            row[0].legend(fontsize=8, loc="upper left", ncol=2, framealpha=0.8)
        cam = row[1].imshow(images[n][0], interpolation="nearest")
        row[1].set_xticks([])
        row[1].set_yticks([])
        row[1].set_title("head camera", fontsize=11)
        label = row[1].set_xlabel(_camera_caption(ev, idx[n][0]), fontsize=10)
        artists.append((n, path, head, target, cam, label))

    def update(j):
        out = []
        for n, path, head, target, cam, label in artists:
            ev, k = evaluations[n], idx[n][j]
            xy = ev.record.head_pose[: k + 1, :2]
            path.set_data(xy[:, 0], xy[:, 1])
            head.set_data([xy[-1, 0]], [xy[-1, 1]])
            tx, ty = ev.record.sensors["target"][k]
            target.set_data([tx], [ty])
            cam.set_data(images[n][j])
            label.set_text(_camera_caption(ev, k))
            out += [path, head, target, cam, label]
        return out

    fig.tight_layout()
    anim = FuncAnimation(fig, update, frames=len(steps), interval=1000 / fps, blit=False)
    html = animation_html(anim, fps=fps, default_mode="once")
    plt.close(fig)
    return TrackingAnimation(anim, html, steps, images)
