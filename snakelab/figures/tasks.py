"""Figures of the autonomous tasks, shared by the report and the notebooks (thesis ch. 6).

Plain matplotlib on given axes, from the records the tasks return: the target's track and the
head's path (Fig. 6.11), the learned weights as a map over the image (Fig. 6.9), the weights
over training (Fig. 6.8); for tracking with obstacle avoidance (§6.4) a scene's walls and
obstacles, the head paths through it with where the avoidance command steered, the collisions
and where the target was lost (Fig. 6.17), and the heading-error histogram (Fig. 6.18).

Units: m for paths, pA for weights, control steps for training time.
"""

from __future__ import annotations

import numpy as np

__all__ = ["CONTROLLER_COLORS", "plot_avoidance_paths", "plot_heading_histogram", "plot_paths",
           "plot_scene", "plot_weight_history", "plot_weight_map"]


def plot_paths(ax, track, paths: dict, duration: float, title: str = ""):
    """The target's track over ``duration`` s and each controller's head path.

    Args:
        ax: matplotlib axes.
        track: callable t -> (x, y).
        paths: label -> (T, 2) head positions (m), or -> (positions, lost) where ``lost`` marks
            the point where the target was lost (``None``: kept to the end).
        duration: s of track to draw.
        title: axes title.
    """
    from snakelab.sim2d.world import sample_path

    pts = sample_path(track, np.linspace(0.0, duration, 600))
    ax.plot(pts[:, 0], pts[:, 1], color="tab:blue", lw=2.0, label="target's track")
    ax.plot(*pts[0], "o", color="k", ms=6, label="target's start")
    styles = ["--", ":", "-."]
    # the heads' colours: none of them the track's blue or the start's black
    colors = ["tab:red", "tab:green", "tab:purple", "tab:brown", "tab:orange", "tab:olive"]
    lost_drawn = False
    for k, (label, value) in enumerate(paths.items()):
        xy, lost = value if isinstance(value, tuple) else (value, None)
        xy = np.asarray(xy)
        line, = ax.plot(xy[:, 0], xy[:, 1], styles[k % 3], color=colors[k % len(colors)],
                        lw=1.3, label=label)
        if lost is not None and len(xy):
            ax.plot(*xy[-1], "x", color=line.get_color(), ms=9, mew=2,
                    label=None if lost_drawn else "target lost")
            lost_drawn = True
    ax.set_aspect("equal", adjustable="box")
    ax.set(xlabel="x [m]", ylabel="y [m]", title=title)
    return ax


def plot_weight_map(axes, weights, grid=(4, 16), vmax: float | None = None):
    """The weights onto the left and the right output as two maps over the input grid.

    Args:
        axes: two matplotlib axes (left output, right output).
        weights: (rows·cols, 2) weights, pA, row-major over the grid.
        grid: (rows, cols).
        vmax: colour limit (default the largest |w|).

    Returns:
        The image of the last map (for a colour bar).
    """
    w = np.asarray(weights, dtype=float)
    rows, cols = grid
    if w.shape != (rows * cols, 2):          # a third column was left out without a word
        raise ValueError(f"weights must have shape ({rows * cols}, 2) for the grid {tuple(grid)} "
                         f"and two outputs, got {w.shape}")
    vmax = float(np.abs(w).max()) if vmax is None else vmax
    vmax = vmax if vmax > 0 else 1.0          # all-zero weights: a flat map, not NaN colours
    im = None
    for ax, k, name in zip(axes, (0, 1), ("left", "right")):
        im = ax.imshow(w[:, k].reshape(grid), cmap="RdBu_r", vmin=-vmax, vmax=vmax,
                       aspect="auto")
        ax.set(title=f"→ {name} output", xlabel="image column block", ylabel="row block",
               xticks=range(0, grid[1], max(1, grid[1] // 8)), yticks=range(grid[0]))
    return im


def plot_weight_history(ax, steps, weights, grid=(4, 16)):
    """Each output's mean weight over the left and the right half of the image, over training
    (with an odd number of columns the middle one belongs to neither half).

    Args:
        ax: matplotlib axes.
        steps: (K,) training steps of the snapshots.
        weights: (K, rows·cols, 2) weights, pA.
        grid: (rows, cols).
    """
    rows, cols = grid
    w = np.asarray(weights, dtype=float)
    if w.shape != (len(steps), rows * cols, 2):
        raise ValueError(f"weights must have shape ({len(steps)}, {rows * cols}, 2) for "
                         f"{len(steps)} steps, the grid {tuple(grid)} and two outputs, got "
                         f"{w.shape}")
    if cols < 2:
        raise ValueError(f"grid must have at least 2 columns to have halves, got {tuple(grid)}")
    w = w.reshape(len(steps), rows, cols, 2)
    # an odd middle column belongs to neither half (it was counted in the right one)
    left, right = slice(0, cols // 2), slice(cols - cols // 2, cols)
    for k, name in ((0, "left output"), (1, "right output")):
        ax.plot(steps, w[:, :, left, k].mean(axis=(1, 2)), label=f"{name}, left half")
        ax.plot(steps, w[:, :, right, k].mean(axis=(1, 2)), "--", label=f"{name}, right half")
    ax.set(xlabel="training step (50 ms)", ylabel="mean weight [pA]",
           title="weights during training")
    ax.legend(fontsize=8)
    return ax


def plot_scene(ax, world, target_path: bool = True):
    """A scene's walls and boxes (grey lines), cylinders (blue discs) and, optionally, the
    target's path (``world.extras["path_points"]``, dashed red), read from the world itself.

    Args:
        ax: matplotlib axes.
        world: a :class:`~snakelab.sim2d.World`.
        target_path: draw the target's path.
    """
    from matplotlib.patches import Circle

    g = world.geometry()
    for s in g.segments:
        ax.plot(s[[0, 2]], s[[1, 3]], color="0.3", lw=1.5)
    for c in g.circles:
        ax.add_patch(Circle(c[:2], c[2], color="tab:blue", alpha=0.6))
    if target_path and "path_points" in world.extras:
        pts = np.asarray(world.extras["path_points"])
        ax.plot(pts[:, 0], pts[:, 1], color="tab:red", lw=1.0, ls="--", label="target path")
    return ax


#: The colours of the controllers in :func:`plot_avoidance_paths`: none of them green or orange,
#: the colours the notebooks give the selector's choice (tracking, avoidance steers), nor the
#: red of the target's path.
CONTROLLER_COLORS = ("tab:blue", "tab:purple", "tab:brown", "tab:gray")


def plot_avoidance_paths(ax, world, evaluations: dict, title: str | None = None,
                         colors=CONTROLLER_COLORS):
    """Head paths through an obstacle scene (Fig. 6.17): rings where the avoidance command
    steered (one every fifth such step), ★ at each collision (the module's position), × where the target was lost.

    Args:
        ax: matplotlib axes.
        world: the scene (:func:`plot_scene`).
        evaluations: label -> :class:`~snakelab.tasks.avoidance.AvoidanceEvaluation`.
        title: axes title (default names the markers).
        colors: one colour per controller, in order (repeated if there are more).
    """
    plot_scene(ax, world)
    colors = list(colors)
    for k, ((label, ev), style) in enumerate(zip(evaluations.items(), ["-", "--", ":"])):
        xy = ev.record.head_pose[:, :2]
        line, = ax.plot(xy[:, 0], xy[:, 1], style, lw=1.2, label=label,
                        color=colors[k % len(colors)])
        # every fifth step the avoidance command steered (one dot per step drew a thick line)
        sel = np.flatnonzero(np.asarray(ev.record.selected) == "avoidance")[::5]
        ax.plot(xy[sel, 0], xy[sel, 1], "o", ms=4, mfc="none", mew=0.9, color=line.get_color())
        hits = ev.record.metrics["collision_events"]
        if hits:
            ax.plot([h[3] for h in hits], [h[4] for h in hits], "*", ms=12, color=line.get_color())
        if not ev.kept:
            ax.plot(*xy[-1], "x", ms=10, mew=2, color=line.get_color())
    ax.set_aspect("equal", adjustable="box")
    ax.set(xlabel="x [m]", ylabel="y [m]",
           title=title if title is not None else
           "two rooms (rings: the avoidance command steers; ★ collision; × target lost)")
    ax.legend(fontsize=8, loc="upper left")
    return ax


def plot_heading_histogram(ax, evaluation, title: str = "", reference: float | None = None,
                           reference_label: str = "thesis"):
    """The histogram of the angle between the head's heading and the direction to the target
    (Fig. 6.18), with its mean and, optionally, a reference value.

    Args:
        ax: matplotlib axes.
        evaluation: an :class:`~snakelab.tasks.avoidance.AvoidanceEvaluation`.
        title: axes title.
        reference: rad, drawn dotted (e.g. the thesis's mean).
        reference_label: its label.
    """
    counts, edges = evaluation.histogram
    ax.bar(edges[:-1], counts, width=np.diff(edges), align="edge", color="0.5")
    ax.axvline(evaluation.mean_heading_error, color="tab:red",
               label=f"mean {evaluation.mean_heading_error:.3f} rad")
    if reference is not None:
        ax.axvline(reference, color="k", ls=":", label=f"{reference_label} {reference:g} rad")
    ax.set(xlabel="heading error [rad]", ylabel="control steps", title=title)
    ax.legend(fontsize=8)
    return ax
