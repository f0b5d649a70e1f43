"""Matplotlib drawings of the planar snake: a top view and an animation for notebooks."""

from __future__ import annotations

import numpy as np

from snakelab import _validate as check
from snakelab.sim2d.snake import SnakeRecord


def _record(record) -> SnakeRecord:
    """``record`` after checking that it carries what the drawings read (a SnakeRecord's)."""
    if not all(hasattr(record, a) for a in ("t", "positions", "yaw", "head_xy", "com_xy")):
        raise TypeError(f"record must be a SnakeRecord (t, positions, yaw), got {record!r} "
                        f"({type(record).__name__})")
    return record


def _module_outline(center, yaw, length, width):
    c, s = np.cos(yaw), np.sin(yaw)
    hx, hy = length / 2, width / 2
    corners = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy], [hx, hy]])
    rot = np.array([[c, -s], [s, c]])
    return corners @ rot.T + center


def draw_snake(ax, positions, yaw, module_length: float = 0.35, module_width: float = 0.1,
               color="tab:green", head_color="tab:red", alpha: float = 1.0):
    """Draw one configuration (modules as rectangles, head in ``head_color``); returns artists.

    Args:
        ax: matplotlib axes.
        positions: module centres, m, (M, 2), module 0 = head.
        yaw: module yaw, rad, (M,).
        module_length, module_width: m, for the outlines.

    Raises:
        ValueError: ``positions`` not (M, 2) or ``yaw`` not (M,), or not finite.
        TypeError: ``ax`` is not a matplotlib axes.
    """
    positions = check.array("positions", positions, shape=(None, 2))
    yaw = check.array("yaw", yaw, shape=(len(positions),))
    if not callable(getattr(ax, "fill", None)):
        raise TypeError(f"ax must be a matplotlib Axes, got {ax!r} ({type(ax).__name__})")
    artists = []
    for k, (p, y) in enumerate(zip(positions, yaw)):
        outline = _module_outline(p, y, module_length * 0.96, module_width)
        (line,) = ax.fill(outline[:, 0], outline[:, 1], color=head_color if k == 0 else color,
                          alpha=alpha, lw=0)
        artists.append(line)
    return artists


def plot_top_view(record: SnakeRecord, ax=None, snapshots: int = 3, module_length: float = 0.35,
                  module_width: float = 0.1, trajectory: str = "head", title: str | None = None):
    """Top view of a run: the head (or centre-of-mass) path and a few snapshots of the body.

    Args:
        record: a :class:`~snakelab.sim2d.SnakeRecord`.
        ax: matplotlib axes (a new figure when omitted).
        snapshots: how many body configurations to draw, spread over the run.
        module_length, module_width: m, for the outlines.
        trajectory: ``"head"``, ``"com"`` or ``"none"``.
        title: axes title.

    Returns:
        The axes.
    """
    import matplotlib.pyplot as plt

    _record(record)
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 5))
    if len(record.t) == 0:
        raise ValueError("record is empty: run the simulation first")
    if trajectory == "head":
        ax.plot(*record.head_xy.T, color="tab:blue", lw=1, label="head path")
    elif trajectory == "com":
        ax.plot(*record.com_xy.T, color="tab:blue", lw=1, label="centre-of-mass path")
    elif trajectory != "none":
        raise ValueError(f"trajectory must be 'head', 'com' or 'none', got {trajectory!r}")
    snapshots = check.integer("snapshots", snapshots, lo=0)
    # no more snapshots than the record has steps (10⁶ of a 50-step run drew for minutes)
    idx = np.unique(np.linspace(0, len(record.t) - 1, min(max(1, snapshots), len(record.t)))
                    .round().astype(int))
    for j, i in enumerate(idx):
        draw_snake(ax, record.positions[i], record.yaw[i], module_length, module_width,
                   alpha=0.35 + 0.65 * (j + 1) / len(idx))
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    if title:
        ax.set_title(title)
    if trajectory != "none":
        ax.legend(loc="best", fontsize="small")
    return ax


def animate(record: SnakeRecord, fps: int = 20, max_frames: int = 200, module_length: float = 0.35,
            module_width: float = 0.1, figsize=(6, 5)):
    """A ``matplotlib.animation.FuncAnimation`` of the run (show it with :func:`animation_html`).

    Frames are taken every 1/fps s of simulated time, at most ``max_frames`` of them.
    """
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation

    _record(record)
    if len(record.t) < 2:
        raise ValueError("record must hold at least two steps to animate")
    fps = check.real("fps", fps, 0.0, 1e4, lo_open=True, unit="frames/s")
    max_frames = check.integer("max_frames", max_frames, lo=1)
    dt = record.t[1] - record.t[0]
    every = max(1, int(round(1.0 / (fps * dt))))
    frames = np.arange(0, len(record.t), every)[:max_frames]
    fig, ax = plt.subplots(figsize=figsize)
    xy = record.positions.reshape(-1, 2)
    pad = module_length
    ax.set_xlim(xy[:, 0].min() - pad, xy[:, 0].max() + pad)
    ax.set_ylim(xy[:, 1].min() - pad, xy[:, 1].max() + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    (path,) = ax.plot([], [], color="tab:blue", lw=1)
    patches = draw_snake(ax, record.positions[0], record.yaw[0], module_length, module_width)
    label = ax.text(0.02, 0.95, "", transform=ax.transAxes)

    def update(i):
        path.set_data(*record.head_xy[: i + 1].T)
        for k, patch in enumerate(patches):
            patch.set_xy(_module_outline(record.positions[i, k], record.yaw[i, k],
                                         module_length * 0.96, module_width))
        label.set_text(f"t = {record.t[i]:.2f} s")
        return [path, label, *patches]

    anim = FuncAnimation(fig, update, frames=frames, interval=1000 / fps, blit=True)
    plt.close(fig)
    return anim


#: The player buttons of matplotlib's HTML animations, drawn with Unicode glyphs instead of the
#: Font Awesome icons that matplotlib loads from a CDN (so the player works offline).
PLAYER_GLYPHS = {"fa-minus": "−", "fa-plus": "+", "fa-fast-backward": "|◀◀",
                 "fa-step-backward": "◀|", "fa-flip-horizontal": "◀", "fa-play": "▶",
                 "fa-pause": "❚❚", "fa-step-forward": "|▶", "fa-fast-forward": "▶▶|"}


def animation_html(animation, **kwargs) -> str:
    """An animation as self-contained HTML (``animation.to_jshtml(**kwargs)``) that needs no
    network: the icon font matplotlib links from a CDN is dropped and the player's buttons
    show :data:`PLAYER_GLYPHS` instead; the buttons keep their titles."""
    import re

    to_html = getattr(animation, "to_jshtml", None)
    if not callable(to_html):
        raise TypeError(f"animation must be a matplotlib animation, got {type(animation).__name__}")
    # Saving draws each frame into its PNG. Two more draws per frame show nothing: the idle
    # draw matplotlib's animation asks for after each frame (a full draw on a non-interactive
    # canvas), and the dry-run draw savefig makes before printing whenever the figure holds a
    # layout engine, even the placeholder one that ``fig.tight_layout()`` leaves behind (a
    # layout already made, nothing to redo). Both are skipped while saving; the frames are
    # the same.
    import matplotlib as mpl
    from matplotlib.layout_engine import PlaceHolderLayoutEngine

    fig = getattr(animation, "_fig", None)
    canvas = getattr(fig, "canvas", None)
    idle = canvas.__dict__.get("draw_idle") if canvas is not None else None
    engine = fig.get_layout_engine() if fig is not None else None
    drop_engine = (isinstance(engine, PlaceHolderLayoutEngine)
                   and not mpl.rcParams["figure.autolayout"]
                   and not mpl.rcParams["figure.constrained_layout.use"])
    if canvas is not None:
        canvas.draw_idle = lambda *args, **kw: None
    if drop_engine:
        fig.set_layout_engine(None)
    try:
        html = to_html(**kwargs)
    finally:
        if drop_engine:
            fig.set_layout_engine(engine)
        if canvas is not None:
            if idle is None:
                del canvas.draw_idle
            else:
                canvas.draw_idle = idle
    html = re.sub(r'<link rel="stylesheet"\s+href="https?://[^"]*font-awesome[^"]*">', "", html)

    def glyph(match: re.Match) -> str:
        classes = match.group(1).split()
        for c in classes:
            if c in PLAYER_GLYPHS:
                return PLAYER_GLYPHS[c]
        return ""

    return re.sub(r'<i class="([^"]*\bfa\b[^"]*)"></i>', glyph, html)
