"""Figures of the autonomous tasks, shared by the report and the notebooks (thesis ch. 6).

Plain matplotlib on given axes, from the records the tasks return: the target's track and the
head's path (Fig. 6.11), the learned weights as a map over the image (Fig. 6.9), the weights
over training (Fig. 6.8).

Units: m for paths, pA for weights, control steps for training time.
"""

from __future__ import annotations

import numpy as np

__all__ = ["plot_paths", "plot_weight_history", "plot_weight_map"]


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
    pts = np.asarray(track(np.linspace(0.0, duration, 600)))
    ax.plot(pts[:, 0], pts[:, 1], color="tab:blue", lw=2.0, label="target")
    ax.plot(*pts[0], "o", color="tab:green", ms=6)
    styles = ["--", ":", "-."]
    for k, (label, value) in enumerate(paths.items()):
        xy, lost = value if isinstance(value, tuple) else (value, None)
        xy = np.asarray(xy)
        line, = ax.plot(xy[:, 0], xy[:, 1], styles[k % 3], lw=1.3, label=label)
        if lost is not None and len(xy):
            ax.plot(*xy[-1], "x", color=line.get_color(), ms=9, mew=2)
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
    vmax = float(np.abs(w).max()) if vmax is None else vmax
    im = None
    for ax, k, name in zip(axes, (0, 1), ("left", "right")):
        im = ax.imshow(w[:, k].reshape(grid), cmap="RdBu_r", vmin=-vmax, vmax=vmax,
                       aspect="auto")
        ax.set(title=f"→ {name} output", xlabel="image column block", ylabel="row block",
               xticks=range(0, grid[1], max(1, grid[1] // 8)), yticks=range(grid[0]))
    return im


def plot_weight_history(ax, steps, weights, grid=(4, 16)):
    """Each output's mean weight over the left and the right half of the image, over training.

    Args:
        ax: matplotlib axes.
        steps: (K,) training steps of the snapshots.
        weights: (K, rows·cols, 2) weights, pA.
        grid: (rows, cols).
    """
    w = np.asarray(weights, dtype=float).reshape(len(steps), grid[0], grid[1], 2)
    half = grid[1] // 2
    for k, name in ((0, "left output"), (1, "right output")):
        ax.plot(steps, w[:, :, :half, k].mean(axis=(1, 2)), label=f"{name}, left half")
        ax.plot(steps, w[:, :, half:, k].mean(axis=(1, 2)), "--", label=f"{name}, right half")
    ax.set(xlabel="training step (50 ms)", ylabel="mean weight [pA]",
           title="weights during training")
    ax.legend(fontsize=8)
    return ax
