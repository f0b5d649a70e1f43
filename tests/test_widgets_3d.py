"""Figures, videos and measurements of course chapter 12 (snakelab.widgets_3d)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from snakelab.gait import gait3d_preset
from snakelab.sim3d import Snake3DRecord, locomotion_speeds, rendering_available
from snakelab.widgets_3d import (frames_animation, gait3d_demo, gait3d_params, gait_angles_figure,
                                 head_roll_turns, robot_figure, sideways_speed, simulate_gait,
                                 transition_demo)

needs_gl = pytest.mark.skipif(not rendering_available(), reason="no off-screen OpenGL backend")


@pytest.mark.parametrize("heading", [0.0, 0.7, -2.5])
def test_sideways_speed_known_answer_in_any_heading(heading):
    t = np.linspace(0.0, 2.0, 41)
    c, s = math.cos(heading), math.sin(heading)
    axis = np.tile([c, s], (t.size, 1))
    v_along, v_left = 0.05, -0.12
    vel = v_along * np.array([c, s]) + v_left * np.array([-s, c])
    wobble = 0.01 * np.sin(2 * math.pi * t)[:, None] * np.array([c, s])   # back to 0 at the end
    xy = np.array([1.0, -2.0]) + t[:, None] * vel + wobble
    assert sideways_speed(t, xy, axis) == pytest.approx(v_left, abs=1e-12)


def test_sideways_speed_rejects_bad_input():
    with pytest.raises(ValueError):
        sideways_speed([0.0, 1.0], np.zeros((3, 2)), np.ones((2, 2)))
    with pytest.raises(ValueError):
        sideways_speed([1.0, 1.0], np.zeros((2, 2)), np.ones((2, 2)))


def test_sideways_speed_agrees_with_locomotion_speeds_on_sidewinding():
    p = gait3d_params("sidewinding", 30.0, 0.5)
    rec = simulate_gait(p, 0.5 + 2 * 2.0).after(0.5)           # two whole periods
    mine = sideways_speed(rec.t, rec.com[:, :2], rec.body_axis)
    ref = locomotion_speeds(rec, rec.t[0], window=2.0).sideways
    assert abs(mine) > 0.05
    assert mine == pytest.approx(ref, rel=0.25)


def _record_with_quats(quat):
    n = len(quat)
    z = np.zeros
    return Snake3DRecord(t=np.arange(n) * 0.05, module_positions=z((n, 2, 3)), head_quat=quat,
                         com=z((n, 3)), joint_angles=z((n, 1)), joint_velocities=z((n, 1)),
                         commanded=z((n, 1)), setpoints=z((n, 1)), torques=z((n, 1)),
                         torque_peak=z((n, 1)), summed_torque_peak=z(n))


def test_head_roll_turns_known_answer():
    ang = np.linspace(0.0, -2.5 * 2 * math.pi, 200)      # 2.5 turns about the local x axis
    yaw = 0.8                                             # in any heading
    qx = np.stack([np.cos(ang / 2), np.sin(ang / 2), 0 * ang, 0 * ang], axis=1)
    qz = np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])
    w1, x1, y1, z1 = qz
    w2, x2, y2, z2 = qx.T                                 # q = qz ⊗ qx
    q = np.stack([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                  w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2], 1)
    assert head_roll_turns(_record_with_quats(q)) == pytest.approx(-2.5, abs=1e-9)


def test_rolling_turns_the_head_and_sidewinding_does_not():
    roll = simulate_gait(gait3d_preset("rolling"), 3.0)
    side = simulate_gait(gait3d_preset("sidewinding"), 3.0)
    assert abs(head_roll_turns(roll.after(0.5))) > 0.6
    assert abs(head_roll_turns(side.after(0.5))) < 0.2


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


def test_frames_animation_and_bad_frames():
    frames = np.zeros((3, 12, 16, 3), np.uint8)
    frames[1, :, :8] = 255
    anim = frames_animation(frames, fps=4.0, title="test")
    html = anim.to_jshtml()
    assert "<img" in html or "frames[" in html
    with pytest.raises(ValueError):
        frames_animation(np.zeros((12, 16, 3)))


def test_simulate_gait_rejects_unknown_controller():
    with pytest.raises(ValueError, match="controller"):
        simulate_gait(gait3d_preset("rolling"), 0.1, controller="neural")


@needs_gl
def test_rendered_frames_show_the_robot():
    rec = simulate_gait(gait3d_preset("sidewinding"), 0.4, cameras=("tracking",), fps=5.0,
                        width=64, height=48, controller="cpg")
    frames = rec.frames["tracking"]
    assert frames.shape == (3, 48, 64, 3) and frames.dtype == np.uint8
    assert frames.std() > 5.0                              # not a blank image
    fig = robot_figure(width=64, height=48, duration=0.1)
    assert len(fig.axes) == 2 and fig.axes[0].images[0].get_array().shape == (48, 64, 3)
