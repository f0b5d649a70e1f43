"""Figures behind course chapter 10: tracking with obstacle avoidance (thesis §6.4).

Two sub-networks steer side by side and a selector picks one command every 50 ms (Fig. 6.1,
Algorithms 2–3, Table A.4). The learner sees:

- :func:`draw_architecture`: both pathways and the selector as boxes, each naming the snakelab
  class behind it;
- :func:`reward_demo`: the event-based reward of Algorithm 2, as a table and over one training
  episode (zero while it runs, a terminal +1/−1 to the output whose sensors saw an obstacle);
- :func:`selection_cases`: Algorithm 3 (:func:`~snakelab.tasks.avoidance.choose_angle`) as a
  table of situations: every branch, the edge case, equal magnitudes, zero commands, a threshold;
- :func:`training_demo`: a short live training (:func:`snakelab.tasks.avoidance.train_avoidance`),
  its episode endings, terminal rewards and the weights of the opposite-side synapses
  (:func:`weight_change_table`: the change by sensor and output, forbidden synapses marked);
- :func:`reward_ablation_demo`: the same training with the −1 case dropped, beside the full
  reward: the same episodes until the first −1, then what a network that is only ever told
  "you collided" drifts to;
- :func:`run_two_rooms`, :func:`two_rooms_figure`, :func:`avoidance_animation`: the snake in the
  unseen two-rooms scene, its path coloured by the selector's choice every step, collisions,
  the proximity rays, the heading-error histogram (Fig. 6.18) and an animation;
- :func:`compare_controllers`: the trained pair beside the tracking network alone and the
  hand-wired coward network (:func:`snakelab.tasks.avoidance.hand_wired_network`);
- :func:`selection_demo`: the slider target, a run with another sensor range d_max and another
  threshold (``margin``) of the selection rule;
- :func:`shortened_note`: what a run on a shortened path (under FAST) never reached, in words.

As in :mod:`snakelab.widgets.tracking`, every function takes plain numbers, returns its figure
with the numbers it shows, and picks short runs under :data:`snakelab.config.FAST` (the
two-rooms runs then follow only the first part of the target's path). The runs come from
:mod:`snakelab.tasks.avoidance`; nothing here computes a model of its own.

Units: m, s, rad; weights in pA; training time in control steps of 50 ms.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Callable

import numpy as np

from snakelab import _validate as check
from snakelab.config import FAST
from snakelab.sim2d import ProximitySensorParams, ProximitySensors, animation_html
from snakelab.tasks.avoidance import (LEFT_SENSORS, RIGHT_SENSORS, AvoidanceEvaluation,
                                      AvoidanceParams, AvoidanceTraining, CowardNetwork,
                                      TrackingWithAvoidance, avoidance_network, avoidance_stack,
                                      choose_angle, coward_mask, evaluate_avoidance,
                                      hand_wired_network, obstacle_reward, train_avoidance)
from snakelab.figures import (CONTROLLER_COLORS, plot_avoidance_paths, plot_heading_histogram,
                              plot_scene)
from snakelab.tasks.scenes import obstacle_training, shortened, two_rooms
from snakelab.tasks.registry import load_shipped
from snakelab.widgets.tracking import ArchitectureFigure, resolve

__all__ = ["ARCHITECTURE", "ASSEMBLY", "AVOIDANCE_PATH", "REWARD_PATH", "SELECTION_COLORS",
           "THESIS_MEAN_HEADING_ERROR", "TRACKING_PATH", "AblationDemo", "AvoidanceAnimation",
           "CollisionRewardOnly", "CompareDemo", "RewardDemo", "SelectionDemo", "TrainingDemo",
           "TwoRoomsFigure", "avoidance_animation", "comparison_table", "compare_controllers",
           "draw_architecture",
           "END_COLORS", "SELECTION_CASES", "SelectionCases", "resolve", "reward_ablation_demo",
           "reward_demo", "run_two_rooms", "selection_cases", "selection_demo", "shortened",
           "shortened_note", "training_demo", "two_rooms_figure", "weight_change_table"]

#: rad, the thesis's mean heading error in the two rooms (8.5°, §6.4.5).
THESIS_MEAN_HEADING_ERROR = 0.148

#: The target-following pathway (as in chapter 9): (box, what it does, snakelab object).
TRACKING_PATH = [
    ("camera", "64×64 RGB, 90°", "snakelab.sim2d.Camera"),
    ("encoder", "red mask, 4×16\nblocks, ≤ 300 Hz", "snakelab.coding.MaskEncoder"),
    ("tracking SNN", "64 inputs → 2 LIF,\nR-STDP every step", "snakelab.snn.RSTDPNetwork"),
    ("decoder", "α_tf from\nm_L − m_R", "snakelab.tasks.stack.SteeringDecoderStage"),
]
#: The obstacle-avoidance pathway (§6.4.2–6.4.4).
AVOIDANCE_PATH = [
    ("proximity", "5 rays, 0.1–1 m\n(4 side rays fed)", "snakelab.sim2d.ProximitySensors"),
    ("Algorithm 1", "x = 1 − d/d_max", "snakelab.coding.ProximityInput"),
    ("avoidance SNN", "IF inputs → 2 LIF,\nopposite sides only",
     "snakelab.tasks.avoidance.CowardNetwork"),
    ("decoder", "β_oa from\nm_L − m_R", "snakelab.tasks.stack.SteeringDecoderStage"),
]
#: After the selector: the stages both pathways share.
ARCHITECTURE = [
    ("selector", "Algorithm 3:\nα_tf or β_oa", "snakelab.tasks.avoidance.ObstacleSelection"),
    ("radius limit", "r ∈ [1, 25] m", "snakelab.tasks.common.RadiusLimit"),
    ("speed", "gait frequency\nfrom the distance", "snakelab.tasks.common.KeepPace"),
    ("CPG", "gradient chain,\nbias, ω", "snakelab.control.CPGController"),
    ("snake", "8 joints, wheels,\npymunk", "snakelab.sim2d.Snake2D"),
]
#: The avoidance network's reward: at an episode's end only (Algorithm 2).
REWARD_PATH = [
    ("Algorithm 2", "end of episode:\n+1 collision, −1 lost",
     "snakelab.tasks.avoidance.obstacle_reward"),
    ("deliver", "terminal dopamine,\n1 s of silence",
     "snakelab.tasks.avoidance.CowardNetwork.deliver"),
]
#: What assembles the boxes.
ASSEMBLY = ("snakelab.tasks.avoidance.avoidance_stack",
            "snakelab.tasks.avoidance.TrackingWithAvoidance", "snakelab.tasks.Environment")

#: The colour of each pathway when it steers.
SELECTION_COLORS = {"tracking": "tab:green", "avoidance": "tab:orange"}


# -- the architecture ---------------------------------------------------------------------------
def draw_architecture(ax=None) -> ArchitectureFigure:
    """Both pathways and the selector as boxes of Fig. 6.1, each naming its snakelab object.

    The top row is the target-following pathway, the middle row the obstacle-avoidance pathway;
    both commands meet in the selector, which hands one to the shared stages (radius limit,
    speed, CPG, snake). The bottom row is the avoidance network's reward, given only when an
    episode ends (training only).
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

    if ax is None:
        _, ax = plt.subplots(figsize=(16, 6.5))
    w, h, gap = 1.45, 1.15, 0.28
    step = w + gap

    def box(x, y, name, what, path, color):
        ax.add_patch(FancyBboxPatch((x, y), w, h, boxstyle="round,pad=0.04", fc=color,
                                    alpha=0.35, ec="k"))
        ax.text(x + w / 2, y + 0.82 * h, name, ha="center", va="center", fontsize=9,
                weight="bold")
        ax.text(x + w / 2, y + 0.48 * h, what, ha="center", va="center", fontsize=7)
        short = path.removeprefix("snakelab.")
        if len(short) > 20:
            head, _, tail = short.rpartition(".")
            short = f"{head}.\n{tail}"
        ax.text(x + w / 2, y + 0.14 * h, short, ha="center", va="center", fontsize=5.5,
                family="monospace")

    def arrow(a, b, **kw):
        ax.add_patch(FancyArrowPatch(a, b, arrowstyle="-|>", mutation_scale=11, **kw))

    y_t, y_a, y_r = 1.0, -1.0, -3.0
    for y, row, color in ((y_t, TRACKING_PATH, SELECTION_COLORS["tracking"]),
                          (y_a, AVOIDANCE_PATH, SELECTION_COLORS["avoidance"])):
        for k, (name, what, path) in enumerate(row):
            box(k * step, y, name, what, path, color)
            if k < len(row) - 1:
                arrow((k * step + w + 0.03, y + h / 2), ((k + 1) * step - 0.03, y + h / 2))
    x_sel, y_sel = len(TRACKING_PATH) * step, (y_t + y_a) / 2
    for k, (name, what, path) in enumerate(ARCHITECTURE):
        x = x_sel + k * step
        box(x, y_sel, name, what, path, "tab:purple" if k == 0 else "0.8")
        if k < len(ARCHITECTURE) - 1:
            arrow((x + w + 0.03, y_sel + h / 2), (x + step - 0.03, y_sel + h / 2))
    last = (len(TRACKING_PATH) - 1) * step + w
    arrow((last + 0.03, y_t + h / 2), (x_sel - 0.03, y_sel + 0.75 * h))
    arrow((last + 0.03, y_a + h / 2), (x_sel - 0.03, y_sel + 0.25 * h))
    ax.text(last + 0.06, y_t + h / 2 + 0.1, "α_tf", fontsize=8)
    ax.text(last + 0.06, y_a + h / 2 - 0.25, "β_oa", fontsize=8)
    for k, (name, what, path) in enumerate(REWARD_PATH):
        box((k + 1) * step, y_r, name, what, path, "tab:red")
        if k < len(REWARD_PATH) - 1:
            arrow(((k + 1) * step + w + 0.03, y_r + h / 2), ((k + 2) * step - 0.03, y_r + h / 2),
                  color="tab:red")
    arrow((2 * step + w / 2, y_r + h + 0.05), (2 * step + w / 2, y_a - 0.05), color="tab:red",
          ls="--")
    ax.text(2 * step + w / 2 + 0.08, (y_r + h + y_a) / 2, "training only, once per episode",
            fontsize=7, color="tab:red", va="center")
    ax.text(x_sel, y_r + h / 2,
            "assembled by\n" + "\n".join(p.removeprefix("snakelab.") for p in ASSEMBLY),
            fontsize=7, family="monospace", va="center")
    ax.set_xlim(-0.2, x_sel + len(ARCHITECTURE) * step)
    ax.set_ylim(y_r - 0.3, y_t + h + 0.4)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title("Tracking with obstacle avoidance: two sub-networks and a selector, every "
                 "50 ms (thesis Fig. 6.1, §6.4)")
    boxes = [(name, path) for name, _, path in
             TRACKING_PATH + AVOIDANCE_PATH + ARCHITECTURE + REWARD_PATH]
    return ArchitectureFigure(ax.figure, boxes)


# -- Algorithm 2 over an episode ---------------------------------------------------------------
@dataclass
class RewardDemo:
    """What :func:`reward_demo` drew.

    Attributes:
        figure: the figure.
        table: {termination: {"right sensors", "left sensors", "both sides", "neither"} (the
            sensors that saw an obstacle): (left output, right output)} rewards of
            :func:`~snakelab.tasks.avoidance.obstacle_reward`.
        termination: how the drawn episode ended.
        steps: its control steps.
        sides: (T, 2) bool, whether the left and the right output's sensors saw an obstacle.
        step_rewards: (T, 2) the avoidance rewards during the episode (all 0).
        terminal_reward: (2,) the reward at its end (left, right output).
        collisions: (t, module, object id, x, y) of each collision.
        window: control steps before the end that count (``evade_window``).
    """

    figure: object
    table: dict
    termination: str | None
    steps: int
    sides: np.ndarray
    step_rewards: np.ndarray
    terminal_reward: np.ndarray
    collisions: list
    window: int


#: which sensors saw an obstacle -> (left output's inputs saw one, right output's): the left
#: output hears the right sensors and the right output the left ones
_CASES = {"right sensors": (True, False), "left sensors": (False, True), "both sides": (True, True),
          "neither": (False, False)}


def reward_demo(selection: str = "tracking", mirrored: bool = False, seed: int = 0,
                tracking_network=None, network=None, max_steps: int | None = None) -> RewardDemo:
    """Algorithm 2 as a table and over one training episode in an obstacle-training scene.

    With ``selection="tracking"`` the avoidance network runs but never steers, so the snake
    cuts the bend and hits the cylinder: the episode ends in a collision and the output whose
    sensors saw it gets +1.

    Args:
        selection: ``"tracking"`` (the avoidance command never steers) or ``"algorithm 3"``.
        mirrored: the scene bending right instead of left (Fig. 6.13(b)).
        seed: of the Poisson inputs and the fresh network.
        tracking_network: default the shipped one.
        network: the avoidance network (default a fresh :func:`avoidance_network`).
        max_steps: a step limit of the episode (default the scene's path plus 5 s).
    """
    import matplotlib.pyplot as plt

    from snakelab.tasks.record import RecordOptions
    from snakelab.tasks.runner import Environment

    seed = check.integer("seed", seed, lo=0)
    tn = tracking_network if tracking_network is not None else load_shipped("tracking", seed=seed)[0]
    net = network if network is not None else avoidance_network(seed, plastic=False)
    params = AvoidanceParams(max_steps=max_steps)
    task = TrackingWithAvoidance(lambda: obstacle_training(mirrored=bool(mirrored)), params)
    stack = avoidance_stack(tn, net, selection=selection, learn_avoidance=False)
    env = Environment(task, stack, record=RecordOptions(
        body=False, sensors=("obstacle_sides", "obstacle")), seed=seed)
    rec = env.run(steps=10**7)
    sides = np.asarray(rec.sensors["obstacle_sides"], dtype=bool).reshape(-1, 2)
    step_r = np.asarray(rec.rewards["avoidance"], dtype=float).reshape(-1, 2)
    terminal = np.asarray(rec.metrics["terminal_reward"], dtype=float)
    table = {term: {case: tuple(obstacle_reward(term, det).tolist())
                    for case, det in _CASES.items()}
             for term in ("collision", "target lost", "step limit")}

    fig = plt.figure(figsize=(15, 4.2), layout="constrained")
    grid = fig.add_gridspec(1, 3, width_ratios=[1.0, 1.2, 1.6])
    ax0 = fig.add_subplot(grid[0])
    cells = np.array([[table[t][c][0] for c in _CASES] + [table[t][c][1] for c in _CASES]
                      for t in table])
    ax0.imshow(cells, cmap="RdBu_r", vmin=-1.5, vmax=1.5, aspect="auto")
    for i in range(cells.shape[0]):
        for j in range(cells.shape[1]):
            ax0.text(j, i, f"{cells[i, j]:+.0f}", ha="center", va="center", fontsize=8)
    ax0.set_xticks(range(8), [f"{c} → {o} out" for o in ("left", "right") for c in _CASES],
                   fontsize=7, rotation=40, ha="right", rotation_mode="anchor")   # side by side
                                                                                 # they overlapped
    ax0.set_yticks(range(len(table)), list(table), fontsize=8)
    ax0.set_title("Algorithm 2: reward at the end\n(columns: the sensors that saw an obstacle "
                  "→ the output rewarded)", fontsize=9)
    ax1 = fig.add_subplot(grid[1])
    world = obstacle_training(mirrored=bool(mirrored))
    plot_scene(ax1, world)
    xy = rec.head_pose[:, :2]
    ax1.plot(xy[:, 0], xy[:, 1], color="k", lw=1.2, label="head")
    hits = rec.metrics["collision_events"]
    if hits:
        ax1.plot([c[3] for c in hits], [c[4] for c in hits], "*", ms=14, color="tab:red",
                 label="collision")
    ax1.set_aspect("equal", adjustable="box")
    ax1.set(xlabel="x [m]", ylabel="y [m]", title=f"{world.name}: {rec.termination}")
    ax1.legend(fontsize=7, loc="upper left")
    ax2 = fig.add_subplot(grid[2])
    t = rec.t
    window = params.evade_window
    if len(t):
        ax2.axvspan(t[-1] - window * params.control_period, t[-1] + params.control_period,
                    color="0.9", label=f"last {window} steps")
    # both per-step reward lines lie at their value, 0: the right one dashed over the wider
    # left one so that both show; only the two terminal stems sit a hair apart (in time)
    for k, (name, color, style, off) in enumerate((("left output", "tab:blue", "-", 0.0),
                                                   ("right output", "tab:red", "--", 0.06))):
        ax2.fill_between(t, 0, 0.5 * sides[:, k], step="post", color=color, alpha=0.25,
                         label=f"{name}: its sensors see an obstacle")
        ax2.plot(t, step_r[:, k], style, color=color, lw=1.4 if k else 2.4,
                 label=f"{name}: reward per step")
        if len(t):
            ax2.stem([t[-1] + params.control_period + off], [terminal[k]], linefmt=color,
                     markerfmt="o", basefmt=" ")
    ax2.axhline(0, color="0.6", lw=0.6)
    ax2.set(xlabel="t [s]", ylabel="reward", ylim=(-1.2, 1.2),
            title=f"one episode: 0 while it runs, then ({terminal[0]:+.0f}, {terminal[1]:+.0f})")
    ax2.legend(fontsize=6, loc="lower left")
    return RewardDemo(fig, table, rec.termination, rec.steps, sides, step_r, terminal,
                      list(hits), window)


# -- Algorithm 3, case by case -------------------------------------------------------------------
#: The situations of :func:`selection_cases`: (what it shows, α_tf rad, β_oa rad, obstacle).
SELECTION_CASES = (
    ("no obstacle: tracking, whatever the angles", -0.3, 0.4, False),
    ("same sign, tracking turns further (the edge case)", 0.3, 0.2, True),
    ("the edge case to the right", -0.4, -0.1, True),
    ("same sign, avoidance turns further", 0.1, 0.3, True),
    ("opposite signs, tracking larger", -0.5, 0.2, True),
    ("equal magnitudes, same sign (> is strict)", 0.25, 0.25, True),
    ("avoidance command 0: sgn 0 = 0 ≠ sgn α_tf", 0.2, 0.0, True),
    ("tracking command 0", 0.0, 0.2, True),
    ("both 0", 0.0, 0.0, True),
)


@dataclass
class SelectionCases:
    """What :func:`selection_cases` drew: the figure (a table) and its rows, each a dict with
    ``case``, ``alpha_tf``, ``beta_oa`` (rad), ``obstacle`` and ``steers`` ({margin: "tracking"
    or "avoidance"})."""

    figure: object
    rows: list
    margins: tuple


def selection_cases(margins=(0.0, 0.15), cases=SELECTION_CASES) -> SelectionCases:
    """Algorithm 3 (:func:`~snakelab.tasks.avoidance.choose_angle`) on a table of situations:
    every branch, its edge case, equal magnitudes and zero commands (sgn 0 = 0, so a zero
    command never has the same sign as a non-zero one), one column per threshold ``margin``.

    Args:
        margins: rad ≥ 0, the thresholds to show (0: Algorithm 3 as the thesis states it).
        cases: (what it shows, α_tf, β_oa, obstacle detected) rows.
    """
    import matplotlib.pyplot as plt

    ms = tuple(check.real("margin", m, 0.0, unit="rad") for m in margins)
    if not ms:
        raise ValueError("margins must hold at least one threshold, got ()")
    rows = []
    for label, a, b, o in cases:
        rows.append({"case": str(label), "alpha_tf": float(a), "beta_oa": float(b),
                     "obstacle": bool(o),
                     "steers": {m: choose_angle(a, b, bool(o), margin=m) for m in ms}})
    sgn = {1.0: "+", -1.0: "−", 0.0: "0"}
    cells = [[r["case"], f"{r['alpha_tf']:+.2f}", f"{r['beta_oa']:+.2f}",
              "yes" if r["obstacle"] else "no",
              f"{sgn[float(np.sign(r['alpha_tf']))]} / {sgn[float(np.sign(r['beta_oa']))]}"]
             + [r["steers"][m] for m in ms] for r in rows]
    cols = (["situation", "α_tf [rad]", "β_oa [rad]", "obstacle", "sgn α / sgn β"]
            + [f"steers (m = {m:g})" for m in ms])
    fig, ax = plt.subplots(figsize=(11, 0.3 * (len(rows) + 2)), layout="constrained")
    ax.axis("off")
    widths = np.array([0.38, 0.09, 0.09, 0.08, 0.11] + [0.12] * len(ms))
    table = ax.table(cellText=cells, colLabels=cols, cellLoc="center", bbox=[0, 0, 1, 1],
                     colWidths=list(widths / widths.sum()))
    table.auto_set_font_size(False)
    table.set_fontsize(8)
    for i, r in enumerate(rows, start=1):
        table[i, 0].set_text_props(ha="left")
        for j, m in enumerate(ms):
            table[i, 5 + j].set_facecolor(SELECTION_COLORS[r["steers"][m]])
            table[i, 5 + j].set_alpha(0.45)
    ax.set_title("Algorithm 3 case by case (choose_angle): with an obstacle, tracking steers "
                 "only if sgn α_tf = sgn β_oa and |α_tf| > |β_oa| + m", fontsize=9)
    return SelectionCases(fig, rows, ms)


# -- training --------------------------------------------------------------------------------------
class CollisionRewardOnly(CowardNetwork):
    """A :class:`~snakelab.tasks.avoidance.CowardNetwork` that is never told it lost the
    target: its :meth:`deliver` drops the −1 of Algorithm 2 and keeps the +1 of a collision.
    For the question what the −1 case is for (chapter 10's Think!)."""

    def deliver(self, reward, seconds: float = 1.0) -> None:
        super().deliver(np.maximum(check.array("reward", reward, (2,)), 0.0), seconds)


def _stdp(reward_factor: float | None):
    base = avoidance_network().stdp
    if reward_factor is None:
        return base
    return dataclasses.replace(base, reward_factor=check.real(
        "reward_factor", reward_factor, 0.0, 10.0))


@dataclass
class TrainingDemo:
    """What :func:`training_demo` drew: the figure, the training, per episode its control
    steps, termination and terminal reward (E, 2), the weight change (n_sensors, 2) pA from
    start to end (0 where the wiring forbids a synapse) and that change as a labelled table
    (:func:`weight_change_table`)."""

    figure: object
    training: AvoidanceTraining
    episode_steps: np.ndarray
    terminations: list
    rewards: np.ndarray
    weight_change: np.ndarray
    weight_table: str = ""


_NAMES = ProximitySensorParams().names                       # as the table below names them
_SYNAPSES = [(i, 0, f"{_NAMES[i]} → left output") for i in RIGHT_SENSORS] + \
            [(i, 1, f"{_NAMES[i]} → right output") for i in LEFT_SENSORS]
#: The colour of each episode ending in the training figures; "cut by the budget": the
#: training's step budget ran out inside the episode (no ending, no reward).
END_COLORS = {"collision": "tab:red", "target lost": "tab:purple", "step limit": "tab:green",
              "cut by the budget": "0.7"}


def weight_change_table(change, mask=None, names=None) -> str:
    """The weight change of the avoidance network as a labelled text table: one row per
    sensor (its name), one column per output, a forbidden synapse (the wiring has none there)
    shown as ``—``.

    Args:
        change: (n_sensors, 2) pA.
        mask: (n_sensors, 2) bool, the synapses that exist (default :func:`coward_mask`).
        names: the sensors' names (default :class:`~snakelab.sim2d.ProximitySensorParams`').
    """
    c = np.asarray(change, dtype=float)
    if c.ndim != 2 or c.shape[1] != 2:
        raise ValueError(f"change must have shape (n_sensors, 2), got {c.shape}")
    m = coward_mask(c.shape[0]) if mask is None else np.asarray(mask, dtype=bool)
    if m.shape != c.shape:
        raise ValueError(f"mask must have the shape of change {c.shape}, got {m.shape}")
    names = list(ProximitySensorParams().names if names is None else names)
    if len(names) != c.shape[0]:
        raise ValueError(f"names must name {c.shape[0]} sensors, got {len(names)}")
    width = max(12, *(len(n) for n in names))
    lines = [f"{'sensor':{width}s}  {'→ left output':>14s}  {'→ right output':>14s}"]
    for name, row, allowed in zip(names, c, m):
        cells = [f"{v:+14.2f}" if ok else f"{'— (no synapse)':>14s}"
                 for v, ok in zip(row, allowed)]
        lines.append(f"{name:{width}s}  {cells[0]}  {cells[1]}")
    return "\n".join(lines)


def _draw_training(ax_eps, ax_w, tr: AvoidanceTraining, label: str = "", style: str = "-"):
    from matplotlib.patches import Patch

    steps = np.array([e["steps"] for e in tr.episodes])
    ends = [e["termination"] or "cut by the budget" for e in tr.episodes]
    start = np.concatenate([[0], np.cumsum(steps)[:-1]])
    if ax_eps is not None:
        ax_eps.bar(start, steps, width=steps, align="edge", ec="k",
                   color=[END_COLORS.get(e, "0.7") for e in ends])
        for x, s, e in zip(start, steps, tr.episodes):
            r = e["reward"]
            if any(r):
                ax_eps.text(x + s / 2, s, f"({r[0]:+.0f}, {r[1]:+.0f})", ha="center",
                            va="bottom", fontsize=7)
        ax_eps.legend(handles=[Patch(fc=c, ec="k", label=e) for e, c in END_COLORS.items()],
                      fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
        ax_eps.set(xlabel="training step (50 ms)", ylabel="episode length [steps]",
                   title="episodes by their ending; terminal reward (left, right) above")
    x = np.concatenate([[0], np.cumsum(steps)])
    for i, j, name in _SYNAPSES:
        ax_w.plot(x, tr.weights[:, i, j], style, drawstyle="steps-post",
                  label=f"{label}{name}")
    ax_w.set(xlabel="training step (50 ms)", ylabel="weight [pA]",
             title="the opposite-side weights after each episode")
    ax_w.legend(fontsize=7)
    return steps, ends


def training_demo(steps: int | None = None, seed: int = 0, tracking_network=None,
                  reward_factor: float | None = None, progress: bool = False) -> TrainingDemo:
    """A short training of the avoidance network in its training scenes (§6.4.1, Fig. 6.16;
    :func:`~snakelab.tasks.avoidance.training_scenes`: the mirrored obstacle pair and the
    mirrored door pair), live: episode endings, terminal rewards, weights.

    Args:
        steps: control steps (default 2,750 under FAST, else 6,000; seed 0's first rewarded
            episode, a target lost in the door scene, ends at step 2,708).
        seed: of the initial weights, the Poisson inputs and the episodes.
        tracking_network: the target-following network (default the shipped one, frozen).
        reward_factor: λ of the avoidance synapses (default Table A.4's 0.0015).
        progress: a progress bar (off: a saved notebook would keep it frozen at its start).
    """
    import matplotlib.pyplot as plt

    steps = (2750 if FAST else 6000) if steps is None else check.integer("steps", steps, lo=1)
    seed = check.integer("seed", seed, lo=0)
    tn = tracking_network if tracking_network is not None else load_shipped("tracking", seed=seed)[0]
    net = CowardNetwork(rng=seed, stdp=_stdp(reward_factor))
    tr = train_avoidance(steps, seed=seed, tracking_network=tn, network=net, progress=progress)
    fig, ax = plt.subplots(1, 2, figsize=(15, 3.8), layout="constrained")
    ep_steps, ends = _draw_training(ax[0], ax[1], tr)
    change = tr.weights[-1] - tr.weights[0]
    return TrainingDemo(fig, tr, ep_steps, ends,
                        np.array([e["reward"] for e in tr.episodes]).reshape(-1, 2),
                        change, weight_change_table(change, net.mask))


@dataclass
class AblationDemo:
    """What :func:`reward_ablation_demo` drew.

    Attributes:
        figure: the figure.
        trainings: the two trainings, ``"Algorithm 2"`` and ``"+1 only"``.
        weight_change: by training, (n_sensors, 2) pA from start to end.
        lost_episodes: by training, how many episodes ended with a −1 for some output (the
            "+1 only" network never received it: :class:`CollisionRewardOnly` drops it).
        rewarded_episodes: by training, how many episodes delivered a non-zero reward to the
            network (for "+1 only": a +1).
        smallest_step, largest_step: by training, the smallest and the largest weight change
            (pA) in one episode, over the episodes that delivered a reward and the synapses of
            the outputs that received it (``None``: no such episode).
        first_lost: by training, the index of the first episode ending with a −1 (``None``).
        same_episodes: how many leading episodes the two trainings share exactly (steps,
            ending, terminal reward): all of them up to and including the first −1.
    """

    figure: object
    trainings: dict
    weight_change: dict
    lost_episodes: dict
    rewarded_episodes: dict
    smallest_step: dict
    largest_step: dict
    first_lost: dict
    same_episodes: int


def _delivered(tr: AvoidanceTraining, name: str) -> np.ndarray:
    r = np.array([e["reward"] for e in tr.episodes], dtype=float).reshape(-1, 2)
    return np.maximum(r, 0.0) if name == "+1 only" else r


def _step_range(tr: AvoidanceTraining, delivered: np.ndarray, mask: np.ndarray):
    steps = np.diff(tr.weights, axis=0)                         # (E, n_sensors, 2)
    moved = [steps[k][:, j][mask[:, j]] for k in range(len(delivered))
             for j in range(2) if delivered[k, j] != 0]
    if not moved:
        return None, None
    v = np.concatenate(moved)
    return float(v.min()), float(v.max())


def reward_ablation_demo(steps: int | None = None, seed: int = 0, tracking_network=None,
                         reward_factor: float | None = None,
                         algorithm2: AvoidanceTraining | None = None) -> AblationDemo:
    """Train twice from the same start, once with Algorithm 2 and once with its −1 case
    dropped (:class:`CollisionRewardOnly`), and draw both sets of weights beside the
    hand-wired network's 3000 pA, the upper bound a network pushed only by +1 moves towards.

    Both trainings run the same episodes (same seed, a fresh frozen copy of the tracking
    network) until the first episode that ends with a −1: there the "+1 only" network keeps
    its weights, and from then on the two may part.

    Args:
        steps: control steps of each training (default 2,750 under FAST, else 6,000; seed
            0's first −1 ends at step 2,708).
        seed: of the initial weights, the Poisson inputs and the episodes (the same for both).
        tracking_network: default the shipped one.
        reward_factor: λ of the avoidance synapses (default Table A.4's 0.0015).
        algorithm2: the Algorithm 2 training already made with these ``steps``, ``seed``,
            ``reward_factor`` and tracking network (e.g. :func:`training_demo`'s), used instead
            of training it again; only the "+1 only" training then runs.

    Raises:
        ValueError: ``algorithm2`` is not a training with these steps, seed and λ from a fresh
            :class:`~snakelab.tasks.avoidance.CowardNetwork`.
    """
    import matplotlib.pyplot as plt

    steps = (2750 if FAST else 6000) if steps is None else check.integer("steps", steps, lo=1)
    seed = check.integer("seed", seed, lo=0)
    tn = tracking_network if tracking_network is not None else load_shipped("tracking", seed=seed)[0]
    stdp = _stdp(reward_factor)
    runs = {}
    if algorithm2 is not None:
        if not isinstance(algorithm2, AvoidanceTraining):
            raise TypeError(f"algorithm2 must be an AvoidanceTraining, got "
                            f"{type(algorithm2).__name__}")
        fresh = CowardNetwork(rng=seed, stdp=stdp)
        if (algorithm2.seed != seed or algorithm2.steps < steps
                or algorithm2.steps - algorithm2.episodes[-1]["steps"] >= steps
                or type(algorithm2.network) is not CowardNetwork
                or algorithm2.network.stdp != stdp
                or not np.array_equal(algorithm2.weights[0], fresh.weights)):
            raise ValueError(f"algorithm2 must be a training of steps={steps}, seed={seed} and "
                             f"reward_factor={stdp.reward_factor} from a fresh CowardNetwork; "
                             f"got one of {algorithm2.steps} steps, seed {algorithm2.seed}")
        runs["Algorithm 2"] = algorithm2
    for name, cls in (("Algorithm 2", CowardNetwork), ("+1 only", CollisionRewardOnly)):
        if name not in runs:
            runs[name] = train_avoidance(steps, seed=seed, tracking_network=tn,
                                         network=cls(rng=seed, stdp=stdp))
    fig, ax = plt.subplots(1, 2, figsize=(15, 3.8), layout="constrained", sharey=True)
    for a, (name, tr) in zip(ax, runs.items()):
        _draw_training(None, a, tr)
        a.set_title(f"{name}: weights after each episode")
    mask = coward_mask()
    change = {k: tr.weights[-1] - tr.weights[0] for k, tr in runs.items()}
    delivered = {k: _delivered(tr, k) for k, tr in runs.items()}
    ranges = {k: _step_range(tr, delivered[k], mask) for k, tr in runs.items()}
    lost = {k: sum(1 for e in tr.episodes if min(e["reward"]) < 0) for k, tr in runs.items()}
    first = {k: next((n for n, e in enumerate(tr.episodes) if min(e["reward"]) < 0), None)
             for k, tr in runs.items()}
    same = 0
    for a_ep, b_ep in zip(*(tr.episodes for tr in runs.values())):
        if any(a_ep[f] != b_ep[f] for f in ("steps", "termination", "reward")):
            break
        same += 1
    return AblationDemo(fig, runs, change, lost,
                        {k: int(np.any(d != 0, axis=1).sum()) for k, d in delivered.items()},
                        {k: r[0] for k, r in ranges.items()},
                        {k: r[1] for k, r in ranges.items()}, first, same)


# -- the two rooms --------------------------------------------------------------------------------
def shortened_note(evaluation: AvoidanceEvaluation, duration: float | None,
                   scene: Callable | None = None, sensor_range: float = 1.0) -> str:
    """What a run on a :func:`shortened` scene did not reach, in words ("" for the whole path):
    the target's path it followed, how far the head got, and the obstacles it never had in
    sensor range (under FAST the two rooms' run stops inside the corridor, before the right
    room's door, so nothing that happens beyond it can show).

    Args:
        evaluation: the run.
        duration: s of the target's path the run used (``None``: the whole path).
        scene: the full scene function (default the two rooms).
        sensor_range: m, d_max of the run.
    """
    from snakelab.sim2d.world import Box, Cylinder

    world = (scene or two_rooms)()
    full = getattr(world.target.path, "duration", None)
    if duration is None or full is None or duration >= full:
        return ""
    xy = evaluation.record.head_pose[:, :2]
    far = []
    for obj in world.objects:
        if isinstance(obj, Cylinder):
            size, kind = float(obj.radius), f"cylinder (r = {obj.radius:.2f} m)"
        elif isinstance(obj, Box):
            size, kind = 0.5 * float(np.hypot(*obj.size)), "box"
        else:
            continue
        c = np.asarray(obj.center, dtype=float)
        if not len(xy) or np.min(np.linalg.norm(xy - c, axis=1)) - size > sensor_range:
            far.append(f"{kind} at ({c[0]:.1f}, {c[1]:.1f}) m")
    x_max = float(xy[:, 0].max()) if len(xy) else float("nan")
    text = (f"SNAKELAB_FAST: this run follows only {duration:g} s of the target's "
            f"{full:.0f} s path; the head got no further than x = {x_max:.1f} m")
    if far:
        text += ", and never had these obstacles in sensor range: " + "; ".join(far)
    text += (". What happens further along the path (a contact, the target lost) cannot show "
             "here: run without SNAKELAB_FAST for the whole path.")
    return text


def run_two_rooms(tracking_network=None, avoidance_network=None, *,
                  duration: float | None = None,
                  seed: int = 0, sensor_range: float = 1.0, margin: float = 0.0,
                  record_body: bool = True,
                  scene: Callable | None = None) -> AvoidanceEvaluation:
    """A frozen run in the two-rooms scene (Fig. 6.14):
    :func:`~snakelab.tasks.avoidance.evaluate_avoidance` on :func:`shortened` ``scene``.

    Args:
        tracking_network: default the shipped one.
        avoidance_network: a :class:`~snakelab.tasks.avoidance.CowardNetwork`, or ``None`` for
            the tracking network alone.
        duration: s of the target's path (default 40 s under FAST, else the whole path).
        seed: of the Poisson inputs.
        sensor_range: m, d_max of Algorithm 1.
        margin: rad, the selection rule's threshold.
        record_body: keep the physics record (for :func:`avoidance_animation`).
        scene: default :func:`~snakelab.tasks.scenes.two_rooms`.
    """
    duration = (40.0 if FAST else None) if duration is None else duration
    return evaluate_avoidance(tracking_network, avoidance_network,
                              scene=shortened(scene or two_rooms, duration), seed=seed,
                              sensor_range=sensor_range, margin=margin, record_body=record_body)


def _ray_segments(pose, readings, sensor_range: float) -> np.ndarray:
    sensors = ProximitySensors(ProximitySensorParams(max_range=sensor_range))
    origins, angles = sensors.rays(pose)
    r = np.asarray(readings, dtype=float)
    ends = origins + r[:, None] * np.column_stack([np.cos(angles), np.sin(angles)])
    return np.stack([origins, ends], axis=1)


def _selection_path(ax, xy, selected, lw: float = 2.0):
    from matplotlib.collections import LineCollection

    seg = np.stack([xy[:-1], xy[1:]], axis=1)
    colors = [SELECTION_COLORS.get(s, "0.5") for s in selected[:len(seg)]]
    ax.add_collection(LineCollection(seg, colors=colors, linewidths=lw))
    for name, color in SELECTION_COLORS.items():
        ax.plot([], [], color=color, lw=lw, label=f"{name} steers")


def _sensor_range(ev: AvoidanceEvaluation) -> float:
    return float(np.max(ev.record.sensors["proximity"])) if ev.record.steps else 1.0


@dataclass
class TwoRoomsFigure:
    """What :func:`two_rooms_figure` drew: the figure, the share of steps the avoidance command
    steered, the collisions ((t, module, object id, x, y) each), whether the target was kept,
    the mean heading error (rad), the histogram counts (Fig. 6.18) and the control steps at
    which the proximity rays are drawn."""

    figure: object
    avoidance_share: float
    collisions: list
    kept: bool
    mean_heading_error: float
    counts: np.ndarray
    ray_steps: np.ndarray


def two_rooms_figure(evaluation: AvoidanceEvaluation, rays: int = 12, sensor_range: float = 1.0,
                     scene: Callable | None = None, title: str = "") -> TwoRoomsFigure:
    """The head's path through the scene coloured by the selector's choice every step,
    collisions (★), the proximity rays at ``rays`` steps where an obstacle was detected, and
    the heading-error histogram (Fig. 6.18).

    Args:
        evaluation: :func:`run_two_rooms`'s result.
        rays: how many steps to draw the five rays at (spread over the steps with an obstacle
            detected; 0: none).
        sensor_range: m, the range the run used (for the rays' length).
        scene: the scene function of the run (default the two rooms).
        title: a title above the path.
    """
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    rays = check.integer("rays", rays, lo=0)
    rec = evaluation.record
    world = (scene or two_rooms)()
    xy = rec.head_pose[:, :2]
    fig = plt.figure(figsize=(15, 5), layout="constrained")
    grid = fig.add_gridspec(1, 2, width_ratios=[2.6, 1])
    ax = fig.add_subplot(grid[0])
    plot_scene(ax, world)
    _selection_path(ax, xy, rec.selected)
    seen = np.flatnonzero(np.asarray(rec.sensors["obstacle"], dtype=bool))
    ray_steps = (seen[np.unique(np.linspace(0, len(seen) - 1, rays).round().astype(int))]
                 if rays and len(seen) else np.zeros(0, dtype=int))
    segs = [s for k in ray_steps
            for s in _ray_segments(rec.head_pose[k], rec.sensors["proximity"][k], sensor_range)]
    if segs:
        ax.add_collection(LineCollection(segs, colors="tab:cyan", linewidths=0.8))
        ax.plot([], [], color="tab:cyan", lw=0.8, label="proximity rays")
    hits = rec.metrics["collision_events"]
    if hits:
        ax.plot([c[3] for c in hits], [c[4] for c in hits], "*", ms=14, color="tab:red",
                label="collision")
    if not evaluation.kept and len(xy):
        ax.plot(*xy[-1], "x", ms=10, mew=2, color="k", label="target lost")
    ax.set_aspect("equal", adjustable="box")
    ax.set(xlabel="x [m]", ylabel="y [m]",
           title=title or f"avoidance steers {100 * evaluation.avoidance_share:.0f} % of the "
                          f"steps, {evaluation.collisions} collisions, target "
                          + ("kept" if evaluation.kept else f"lost at step {evaluation.lost_at}"))
    ax.legend(fontsize=7, loc="upper left")
    plot_heading_histogram(fig.add_subplot(grid[1]), evaluation, "heading error (Fig. 6.18)",
                           reference=THESIS_MEAN_HEADING_ERROR)
    return TwoRoomsFigure(fig, evaluation.avoidance_share, list(hits), evaluation.kept,
                          evaluation.mean_heading_error, evaluation.histogram[0], ray_steps)


@dataclass
class AvoidanceAnimation:
    """What :func:`avoidance_animation` made: the ``FuncAnimation``, its HTML
    (``to_jshtml``), the control steps shown and the pathway that steered at each."""

    animation: object
    html: str
    frame_steps: np.ndarray
    selected: np.ndarray


def avoidance_animation(evaluation: AvoidanceEvaluation, frames: int | None = None,
                        sensor_range: float = 1.0, scene: Callable | None = None,
                        dpi: int = 72, fps: int = 8) -> AvoidanceAnimation:
    """Animate a run: the body, the five proximity rays (their recorded readings), the path so
    far coloured by the selector's choice, and the target.

    Args:
        evaluation: :func:`run_two_rooms` with ``record_body=True``.
        frames: how many frames (default 20 under FAST, else 60).
        sensor_range: m, the range the run used.
        scene: the scene function of the run (default the two rooms).
        dpi: of the frames (the figure is 10 in wide: 720 px at 72 dpi, text of 10–11 pt).
        fps: frames per second of the player.

    Raises:
        ValueError: a run without its physics record.
    """
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation
    from matplotlib.collections import LineCollection

    from snakelab.sim2d.draw import draw_snake

    rec = evaluation.record
    if rec.body is None:
        raise ValueError("evaluation has no physics record: run it with record_body=True")
    frames = (20 if FAST else 60) if frames is None else check.integer("frames", frames, lo=2)
    steps = np.unique(np.linspace(0, rec.steps - 1, frames).round().astype(int))
    body = rec.body
    rows = np.minimum(np.searchsorted(body.t, rec.t[steps]), len(body.t) - 1)
    world = (scene or two_rooms)()
    fig, ax = plt.subplots(figsize=(10, 4.2), dpi=dpi)
    plot_scene(ax, world)
    xy = rec.head_pose[:, :2]
    pad = 1.0
    ax.set_xlim(min(xy[:, 0].min(), world.extras["path_points"][:, 0].min()) - pad,
                max(xy[:, 0].max(), world.extras["path_points"][:, 0].max()) + pad)
    ax.set_ylim(min(xy[:, 1].min(), world.extras["path_points"][:, 1].min()) - pad,
                max(xy[:, 1].max(), world.extras["path_points"][:, 1].max()) + pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [m]", fontsize=10)
    ax.set_ylabel("y [m]", fontsize=10)
    ax.tick_params(labelsize=9)
    path = LineCollection([], linewidths=2.0)
    ax.add_collection(path)
    ray_lines = LineCollection([], colors="tab:cyan", linewidths=1.0)
    ax.add_collection(ray_lines)
    drawn: list = []
    target, = ax.plot([], [], "o", color="crimson", mec="k", ms=8)
    label = ax.set_title("", fontsize=11)
    for name, color in SELECTION_COLORS.items():
        ax.plot([], [], color=color, lw=2.0, label=f"{name} steers")
    ax.plot([], [], color="tab:cyan", lw=1.0, label="proximity rays")
    ax.legend(fontsize=9, loc="lower center", ncol=2)     # below the corridor: no room there

    def update(j):
        k, r = steps[j], rows[j]
        seg = np.stack([xy[:k], xy[1:k + 1]], axis=1)
        path.set_segments(seg)
        path.set_colors([SELECTION_COLORS.get(s, "0.5") for s in rec.selected[:k]])
        ray_lines.set_segments(_ray_segments(rec.head_pose[k], rec.sensors["proximity"][k],
                                             sensor_range))
        for artist in drawn:
            artist.remove()
        drawn[:] = draw_snake(ax, body.positions[r], body.yaw[r], color="tab:gray")
        tx, ty = rec.sensors["target"][k]
        target.set_data([tx], [ty])
        who = rec.selected[k] if k < len(rec.selected) else "tracking"
        label.set_text(f"t = {rec.t[k]:.1f} s, {who} steers, "
                       f"{sum(c[0] <= rec.t[k] for c in rec.metrics['collision_events'])} "
                       "collisions")
        return [path, ray_lines, target, label, *drawn]

    fig.tight_layout()
    anim = FuncAnimation(fig, update, frames=len(steps), interval=1000 / fps, blit=False)
    html = animation_html(anim, fps=fps, default_mode="once")
    plt.close(fig)
    chosen = rec.selected[np.minimum(steps, len(rec.selected) - 1)]
    return AvoidanceAnimation(anim, html, steps, chosen)


# -- comparison and the slider demo ---------------------------------------------------------------
@dataclass
class CompareDemo:
    """What :func:`compare_controllers` drew: the figure, the evaluations by controller and a
    table by controller: ``mean_heading_error`` (rad), ``collisions``, ``kept``, ``lost_at``,
    ``avoidance_share``."""

    figure: object
    evaluations: dict
    table: dict


def compare_controllers(tracking_network=None, avoidance_network=None, *,
                        duration: float | None = None, seed: int = 0) -> CompareDemo:
    """The trained pair beside the tracking network alone and the hand-wired coward network
    (every allowed weight at 3000 pA), through the same two rooms.

    Args:
        tracking_network: default the shipped one.
        avoidance_network: the trained avoidance network.
        duration: s of the target's path (default 40 s under FAST, else the whole path).
        seed: of the Poisson inputs.
    """
    import matplotlib.pyplot as plt

    if avoidance_network is None:
        raise ValueError("avoidance_network must be the trained CowardNetwork to compare")
    tn = tracking_network if tracking_network is not None else load_shipped("tracking", seed=seed)[0]
    nets = {"trained avoidance": avoidance_network, "tracking network alone": None,
            "hand-wired avoidance": hand_wired_network()}
    duration = (40.0 if FAST else None) if duration is None else duration
    evals = {k: run_two_rooms(tn, net, duration=duration, seed=seed, record_body=False)
             for k, net in nets.items()}
    table = {k: {"mean_heading_error": e.mean_heading_error, "collisions": e.collisions,
                 "kept": e.kept, "lost_at": e.lost_at, "avoidance_share": e.avoidance_share}
             for k, e in evals.items()}
    # one row per controller (its path, its histogram): three paths through the same doors
    # drawn in one panel hide each other
    fig = plt.figure(figsize=(15, 11), layout="constrained")
    grid = fig.add_gridspec(3, 2, width_ratios=[2.6, 1])
    world = shortened(two_rooms, duration)()
    colors = list(CONTROLLER_COLORS)
    paths = [fig.add_subplot(grid[0, 0])]
    paths += [fig.add_subplot(grid[k, 0], sharex=paths[0], sharey=paths[0]) for k in (1, 2)]
    for k, (name, ev) in enumerate(evals.items()):
        plot_avoidance_paths(paths[k], world, {name: ev}, colors=[colors[k % len(colors)]],
                             title=f"{name} (rings: the avoidance command steers; ★ collision; "
                                   f"× target lost)")
        plot_heading_histogram(fig.add_subplot(grid[k, 1]), ev, name,
                               reference=THESIS_MEAN_HEADING_ERROR)
    return CompareDemo(fig, evals, table)


def comparison_table(table: dict, reference: float = THESIS_MEAN_HEADING_ERROR) -> str:
    """:func:`compare_controllers`' table as printed rows: per controller the mean heading
    error, the contacts, the target kept or where it was lost, the share of steps the avoidance
    command steered, and whether the run meets R11's three conditions (heading error ≤
    ``reference`` rad, no contact, the target kept): R11's criterion only on the whole path.

    Args:
        table: ``CompareDemo.table``.
        reference: rad, the criterion's heading error (the thesis's mean).
    """
    head = ["controller", "heading error [rad]", "contacts", "target", "avoidance steers",
            f"this run: ≤ {reference:g} rad, no contact, kept"]
    rows = [head]
    for name, r in table.items():
        met = (r["kept"] and r["collisions"] == 0 and r["mean_heading_error"] <= reference)
        rows.append([name, f"{r['mean_heading_error']:.3f}", f"{r['collisions']}",
                     "kept" if r["kept"] else f"lost at step {r['lost_at']}",
                     f"{100 * r['avoidance_share']:.0f} %", "yes" if met else "no"])
    widths = [max(len(row[k]) for row in rows) for k in range(len(head))]
    return "\n".join("  ".join(c.ljust(w) if k == 0 else c.rjust(w)
                               for k, (c, w) in enumerate(zip(row, widths))).rstrip()
                     for row in rows)


@dataclass
class SelectionDemo:
    """What :func:`selection_demo` drew: the figure, the evaluation, the sensor range (m) and
    margin (rad) used, the share of steps the avoidance command steered, the collisions, the
    mean heading error (rad) and whether the target was kept."""

    figure: object
    evaluation: AvoidanceEvaluation
    sensor_range: float
    margin: float
    avoidance_share: float
    collisions: int
    mean_heading_error: float
    kept: bool


def selection_demo(sensor_range: float = 1.0, margin: float = 0.0, tracking_network=None,
                   avoidance_network=None, *, duration: float | None = None,
                   seed: int = 0, evaluation: AvoidanceEvaluation | None = None) -> SelectionDemo:
    """One run in the two rooms with another sensor range d_max (Algorithm 1) and another
    threshold of the selection rule (:func:`~snakelab.tasks.avoidance.choose_angle`'s
    ``margin``): the path coloured by who steered, the rays, the heading-error histogram.

    Args:
        sensor_range: m (> 0; Table A.4: 1).
        margin: rad ≥ 0 (0: Algorithm 3 as stated).
        tracking_network: default the shipped one.
        avoidance_network: default the hand-wired network.
        duration: s of the target's path (default 40 s under FAST, else the whole path).
        seed: of the Poisson inputs.
        evaluation: a run already made with these networks, ``sensor_range``, ``margin`` and
            ``duration`` (e.g. :func:`run_two_rooms`' default run), drawn instead of running
            the scene again.

    Raises:
        ValueError: ``evaluation`` read proximities beyond ``sensor_range``.
    """
    r = check.real("sensor_range", sensor_range, 0.0, 100.0, lo_open=True, unit="m")
    m = check.real("margin", margin, 0.0, unit="rad")
    duration = (40.0 if FAST else None) if duration is None else duration
    if evaluation is not None:
        ev = evaluation
        if ev.record.steps and _sensor_range(ev) > r + 1e-9:
            raise ValueError(f"evaluation read proximities up to {_sensor_range(ev):g} m, beyond "
                             f"sensor_range={r!r} m: it is not a run with this range")
    else:
        net = avoidance_network if avoidance_network is not None else hand_wired_network()
        ev = run_two_rooms(tracking_network, net, duration=duration, seed=seed, sensor_range=r,
                           margin=m, record_body=False)
    fig = two_rooms_figure(ev, sensor_range=r, scene=shortened(two_rooms, duration),
                           title=f"d_max = {r:g} m, margin = {m:g} rad: avoidance steers "
                                 f"{100 * ev.avoidance_share:.0f} % of the steps, "
                                 f"{ev.collisions} collisions, target "
                                 + ("kept" if ev.kept else f"lost at step {ev.lost_at}"))
    return SelectionDemo(fig.figure, ev, r, m, ev.avoidance_share, ev.collisions,
                         ev.mean_heading_error, ev.kept)

