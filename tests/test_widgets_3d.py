"""Figures and videos of course chapter 12 (snakelab.widgets.sim3d), with the runs and
measurements they show (snakelab.tasks.run_gait_3d, snakelab.analysis.motion3d) on the robot."""

from __future__ import annotations

import math

import numpy as np
import pytest

from snakelab.analysis import head_roll_turns, locomotion_speeds, sideways_speed
from snakelab.gait import gait3d_preset
from snakelab.sim3d import rendering_available
from snakelab.tasks import run_gait_3d
from snakelab.widgets.sim3d import (frames_animation, gait3d_demo, gait3d_params,
                                    gait_angles_figure, robot_figure, transition_demo)

needs_gl = pytest.mark.skipif(not rendering_available(), reason="no off-screen OpenGL backend")


def test_sideways_speed_agrees_with_locomotion_speeds_on_sidewinding():
    p = gait3d_params("sidewinding", 30.0, 0.5)
    rec = run_gait_3d(p, 0.5 + 2 * 2.0).after(0.5)             # two whole periods
    mine = sideways_speed(rec.t, rec.com[:, :2], rec.body_axis)
    ref = locomotion_speeds(rec.t, rec.com[:, :2], rec.body_axis, rec.t[0], window=2.0).sideways
    assert abs(mine) > 0.05
    assert mine == pytest.approx(ref, rel=0.25)


def test_rolling_turns_the_head_and_sidewinding_does_not():
    roll = run_gait_3d(gait3d_preset("rolling"), 3.0)
    side = run_gait_3d(gait3d_preset("sidewinding"), 3.0)
    assert abs(head_roll_turns(roll.after(0.5).head_quat)) > 0.6
    assert abs(head_roll_turns(side.after(0.5).head_quat)) < 0.2


def test_gait3d_params_converts_slider_units():
    p = gait3d_params("sidewinding", 25.0, 0.5, phase_offset_deg=-90.0)
    assert p.amplitude_lateral == pytest.approx(math.radians(25.0))
    assert p.frequency_lateral == pytest.approx(math.pi)
    assert p.phase_offset == pytest.approx(-math.pi / 2)
    assert gait3d_params("rolling", 10.0).phase_offset == pytest.approx(math.pi / 2)


def test_gait3d_demo_sidewinding_moves_sideways():
    demo = gait3d_demo("sidewinding", 30.0, 0.5, duration=3.2)
    assert abs(demo.speeds.sideways) > 0.05
    assert abs(demo.speeds.along) < 0.3 * abs(demo.speeds.sideways)
    assert demo.figure.axes and demo.record.t[-1] == pytest.approx(3.2, abs=0.05)


def test_transition_demo_cpg_below_sinusoid():
    fig, ratios = transition_demo("rolling", "amplitude", 0.25)
    assert ratios["CPG"] < ratios["sinusoid"]
    assert len(fig.axes[0].lines) == 3
    with pytest.raises(ValueError):
        transition_demo("slithering", "amplitude")
    with pytest.raises(ValueError):
        transition_demo("rolling", "amplitude", 1.5)


def test_gait_angles_figure_shows_both_groups():
    fig = gait_angles_figure(gait3d_preset("sidewinding", n_joints=9), duration=2.0)
    images = [ax.images[0] for ax in fig.axes if ax.images]
    assert [im.get_array().shape for im in images] == [(5, 200), (4, 200)]
    # each panel names the joints of its own group: odd (lateral) left, even (dorsal) right
    panels = [ax for ax in fig.axes if ax.images]
    labels = [[tick.get_text() for tick in ax.get_yticklabels()] for ax in panels]
    assert labels == [["1", "3", "5", "7", "9"], ["2", "4", "6", "8"]]
    assert [ax.get_ylim() for ax in panels] == [(0.5, 5.5), (0.5, 4.5)]
    fig = gait_angles_figure(gait3d_preset("rolling", n_joints=9), duration=2.0, title="rolling")
    assert fig.get_suptitle() == "rolling"
    # each panel on its own scale: a small dorsal wave is not washed out by the lateral one
    slither = gait3d_preset("slithering", n_joints=9)
    panels = [ax for ax in gait_angles_figure(slither, duration=2.0).axes if ax.images]
    scales = [ax.images[0].get_clim()[1] for ax in panels]
    peaks = [float(np.abs(ax.images[0].get_array()).max()) for ax in panels]
    np.testing.assert_allclose(scales, np.maximum(peaks, 1.0))


def test_frames_animation_and_bad_frames():
    frames = np.zeros((3, 12, 16, 3), np.uint8)
    frames[1, :, :8] = 255
    anim = frames_animation(frames, fps=4.0, title="test")
    html = anim.to_jshtml()
    assert "<img" in html or "frames[" in html
    with pytest.raises(ValueError):
        frames_animation(np.zeros((12, 16, 3)))


def test_run_gait_3d_rejects_unknown_controller():
    with pytest.raises(ValueError, match="controller"):
        run_gait_3d(gait3d_preset("rolling"), 0.1, controller="neural")


@needs_gl
def test_rendered_frames_show_the_robot():
    rec = run_gait_3d(gait3d_preset("sidewinding"), 0.4, cameras=("tracking",), fps=5.0,
                      width=64, height=48, controller="cpg")
    frames = rec.frames["tracking"]
    assert frames.shape == (3, 48, 64, 3) and frames.dtype == np.uint8
    assert frames.std() > 5.0                              # not a blank image
    fig = robot_figure(width=64, height=48, duration=0.1)
    assert len(fig.axes) == 2 and fig.axes[0].images[0].get_array().shape == (48, 64, 3)


def test_com_paths_body_path_and_ratios_figures():
    from snakelab.gait import gait3d_preset
    from snakelab.tasks import run_gait_3d
    from snakelab.widgets.sim3d import body_path_figure, com_paths_figure, ratios_figure

    runs = {name: run_gait_3d(gait3d_preset(name), 1.0) for name in ("rolling", "sidewinding")}
    paths = com_paths_figure(runs)
    for name, rec in runs.items():
        np.testing.assert_allclose(paths.paths[name][0], 0.0)
        np.testing.assert_allclose(paths.paths[name][-1], rec.com[-1, :2] - rec.com[0, :2])
    fig = body_path_figure(runs["rolling"])
    lines = fig.axes[0].lines
    assert [ln.get_label() for ln in lines] == ["centre of mass", "body at the end", "head"]
    np.testing.assert_allclose(lines[2].get_xydata()[0],
                               runs["rolling"].module_positions[-1, 0, :2])
    data = {("rolling", "amplitude", "CPG"): {"ratios": [1.1, 1.3]},
            ("rolling", "amplitude", "sinusoid"): {"ratios": [3.0, 2.0]},
            ("sidewinding", "frequency", "CPG"): {"ratios": [0.9, 1.0]},
            ("sidewinding", "frequency", "sinusoid"): {"ratios": [1.2, 1.7]}}
    worst = ratios_figure(data)
    assert worst.cases == [("rolling", "amplitude"), ("sidewinding", "frequency")]
    assert worst.worst == {"sinusoid": [3.0, 1.7], "CPG": [1.3, 1.0]}
    assert "worst of 2" in worst.figure.axes[0].get_title()


@pytest.mark.slow
def test_notebook_12_quotes_the_ratios_its_cell_prints_without_fast():
    """The text of notebook 12 quotes the worst ratios of the full run (eight switch times), in
    the order and with the rounding (two decimals) of the table that the cell prints."""
    import json
    import re
    from pathlib import Path

    from snakelab.reproduce.sim3d_experiments import r7b_measure
    from snakelab.widgets.sim3d import ratios_figure

    nb = json.loads((Path(__file__).parents[1] / "notebooks/12_modular_snake_3d.ipynb").read_text())
    text = " ".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")
    m = re.search(r"the CPG's ([\d.,\sand]+?) against the sinusoid's ([\d.,\sand]+?) \(",
                  " ".join(text.split()))
    assert m, "notebook 12 no longer quotes the full run's ratios"
    quoted = {label: re.findall(r"\d+\.\d\d", group) for label, group in zip(("CPG", "sinusoid"),
                                                                             m.groups())}
    worst = ratios_figure(r7b_measure(8)).worst
    assert quoted == {label: [f"{v:.2f}" for v in worst[label]] for label in ("CPG", "sinusoid")}
