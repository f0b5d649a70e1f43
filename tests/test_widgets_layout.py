"""The figures read at the website's page width (issue 26): no legend over a curve, no text
past its box, a key for every colour code, no figure drawn far wider than the page.

The course site shows a notebook figure at most about 964 px wide (10 inches at the inline
backend's 100 dpi would be 1,000 px): a wider figure is scaled down and its text with it.
"""

from __future__ import annotations

import math

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

PAGE_INCHES = 10.5


def _draw(fig):
    fig.canvas.draw()
    return fig.canvas.get_renderer()


def _legend_clear_of_lines(ax) -> bool:
    """Whether the axes' legend box overlaps no drawn point of its lines (display space)."""
    legend = ax.get_legend()
    assert legend is not None
    renderer = _draw(ax.figure)
    box = legend.get_window_extent(renderer)
    for line in ax.get_lines():
        xy = np.column_stack(line.get_data()).astype(float)
        xy = xy[np.all(np.isfinite(xy), axis=1)]
        if len(xy) == 0:
            continue
        pts = line.get_transform().transform(xy)
        inside = ((pts[:, 0] >= box.x0) & (pts[:, 0] <= box.x1)
                  & (pts[:, 1] >= box.y0) & (pts[:, 1] <= box.y1))
        if inside.any():
            return False
    return True


def test_the_check_sees_a_legend_over_a_curve():
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    t = np.linspace(0, 1, 200)
    ax.plot(t, np.ones_like(t), label="flat at the top")
    ax.plot(t, t, label="rising")
    ax.legend(loc="upper right")
    assert not _legend_clear_of_lines(ax)


def test_hierarchy_texts_fit_their_boxes():
    from matplotlib.patches import FancyBboxPatch

    from snakelab.widgets import draw_hierarchy

    fig = draw_hierarchy()
    ax = fig.axes[0]
    renderer = _draw(fig)
    boxes = [p for p in ax.patches if isinstance(p, FancyBboxPatch)]
    assert len(boxes) == 8
    for box in boxes:
        bb = box.get_window_extent(renderer)
        def centre(t):
            tb = t.get_window_extent(renderer)
            return (tb.x0 + tb.x1) / 2, (tb.y0 + tb.y1) / 2

        inside = [t for t in ax.texts
                  if bb.x0 <= centre(t)[0] <= bb.x1 and bb.y0 <= centre(t)[1] <= bb.y1]
        assert len(inside) == 3
        for text in inside:
            tb = text.get_window_extent(renderer)
            assert bb.x0 <= tb.x0 and tb.x1 <= bb.x1, f"{text.get_text()!r} runs past its box"


def test_gait_demo_joint_legend_covers_no_wave():
    from snakelab.widgets import gait_demo

    ax = gait_demo(duration=1.5).figure.axes[1]
    assert _legend_clear_of_lines(ax)


def test_jump_and_charging_legends_cover_no_curve():
    from snakelab.gait import SlitheringParams
    from snakelab.widgets.cpg import jump_figure
    from snakelab.widgets.snn import charging_demo

    p0 = SlitheringParams(amplitude=math.radians(30), temporal_frequency=math.pi)
    jumps = jump_figure(p0, {"ω π → 2π": p0.with_(temporal_frequency=2 * math.pi),
                             "A 30° → 60°": p0.with_(amplitude=math.radians(60))},
                        np.linspace(0.0, 4.0, 201))
    assert _legend_clear_of_lines(jumps.figure.axes[0])
    charging = charging_demo(duration_ms=40.0)
    assert _legend_clear_of_lines(charging.figure.axes[0])


@pytest.mark.slow
def test_sensor_demo_fits_the_page_and_its_legend_covers_no_reading():
    from snakelab.widgets.sensors import sensor_demo

    fig = sensor_demo(duration=1.0).figure
    assert fig.get_size_inches()[0] <= PAGE_INCHES
    # two legends: the top view's (its path, the target's path and its start) and the readings'
    with_legend = {ax.get_title(): ax for ax in fig.axes if ax.get_legend() is not None}
    assert len(with_legend) == 2 and "proximity readings" in with_legend
    assert _legend_clear_of_lines(with_legend["proximity readings"])


@pytest.mark.slow
def test_gait3d_demo_has_a_key_for_its_time_colours():
    from snakelab.widgets.sim3d import gait3d_demo

    fig = gait3d_demo("sidewinding", duration=1.5).figure
    labels = [ax.get_xlabel() + ax.get_ylabel() for ax in fig.axes[1:]]
    assert any("time" in label and "[s]" in label for label in labels), labels
