"""Figures and runs of course chapter 13 (snakelab.widgets.tracking3d): the steered 3-D gait's
turning, the head's sway with and without compensation, the tracking run seen from both
cameras (and its fallback without OpenGL), the transfer runs. Each run is a few seconds of
robot time."""

from __future__ import annotations

import numpy as np
import pytest

from snakelab.analysis import head_angles_detrended, head_sway
from snakelab.sim2d.draw import animation_html
from snakelab.sim3d import rendering_available
from snakelab.tasks.tracking import braitenberg_weights
from snakelab.tasks.tracking3d import Tracking3DTraining, tracking_3d_network
from snakelab.widgets import tracking3d as w
from test_widgets_layout import PAGE_INCHES, _legend_clear_of_lines

needs_gl = pytest.mark.skipif(not rendering_available(), reason="no off-screen OpenGL backend")
# the animations are built to be counted, not played
pytestmark = pytest.mark.filterwarnings("ignore:Animation was deleted without rendering")


def _braitenberg():
    return tracking_3d_network(plastic=False, weights=braitenberg_weights())


def test_curvature_response_follows_the_command_both_ways():
    res = w.curvature_response((-1.0, 1.0), duration=4.0)
    assert res.head_compensation and len(res.figure.axes) == 2
    np.testing.assert_allclose(res.measured, res.commanded, atol=0.25)
    assert np.all(res.speed > 0.1)                                  # ≥ 10 cm/s
    assert res.figure.get_size_inches()[0] <= PAGE_INCHES
    assert res.figure.axes[0].get_legend() is None and _legend_clear_of_lines(res.figure.axes[1])
    with pytest.raises(ValueError, match="curvature"):
        w.curvature_response((3.0,), duration=4.0)


def test_head_sway_demo_cuts_yaw_and_pitch_but_not_roll():
    demo = w.head_sway_demo(True, 0.0, duration=4.0)
    yaw, pitch, roll = demo.reduction
    assert yaw >= 80.0 and pitch >= 80.0 and roll < 50.0
    assert len(demo.figure.axes) == 3
    assert len(demo.figure.axes[0].lines) == 2                      # off and on
    assert demo.figure.get_size_inches()[0] <= PAGE_INCHES
    assert all(ax.get_legend() is None for ax in demo.figure.axes)  # one key above them all
    off = w.head_sway_demo(False, 0.0, duration=4.0)
    assert off.off_deg == demo.off_deg and len(off.figure.axes[0].lines) == 1
    with pytest.raises(ValueError, match="curvature"):
        w.head_sway_demo(True, 2.0)


def test_detrended_head_angles_are_what_head_sway_measures():
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 4.0, 81)
    yaw, pitch, roll = 0.3 * t + 0.2 * np.sin(5 * t), 0.1 * np.cos(3 * t), 0.05 * rng.normal(size=t.size)
    cy, sy, cp, sp, cr, sr = (f(a / 2) for a in (yaw, pitch, roll) for f in (np.cos, np.sin))
    q = np.column_stack([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                         cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy])
    tt, ang = head_angles_detrended(t, q, t0=1.0)
    assert tt[0] >= 1.0 and ang.shape == (tt.size, 3)
    np.testing.assert_allclose(np.std(ang, axis=0), head_sway(t, q, t0=1.0), rtol=1e-12)
    np.testing.assert_allclose(ang[:, 0].std(), np.std(0.2 * np.sin(5 * tt) - np.polyval(
        np.polyfit(tt, 0.2 * np.sin(5 * tt), 1), tt)), rtol=1e-9)


def test_tracking_run_without_opengl_falls_back_and_says_so(monkeypatch):
    import snakelab.sim3d

    monkeypatch.setattr(snakelab.sim3d, "rendering_available", lambda: False)
    run = w.tracking_3d_run(_braitenberg(), steps=20, every=10)
    assert not run.rendered and run.overhead is None and "no off-screen OpenGL" in run.note
    assert run.head.dtype == bool and run.head.shape == (3, 64, 64) and run.head.any()
    assert run.modules.shape == (3, 14, 2) and run.ball.shape == (3, 2)
    anim = w.tracking_3d_animation(run)
    assert len(anim._fig.axes) == 2
    # the animation plays: one PNG per frame (rendered, it is not deleted unseen either)
    assert animation_html(anim).count("data:image/png;base64") == len(run.t)


@needs_gl
def test_tracking_run_renders_both_cameras():
    run = w.tracking_3d_run(_braitenberg(), steps=10, every=10, size=(80, 60), head_size=32)
    assert run.rendered and run.note == "" and run.steps == 10 and run.termination is None
    assert run.overhead.shape == (2, 60, 80, 3) and run.head.shape == (2, 32, 32, 3)
    anim = w.tracking_3d_animation(run)
    assert len(anim._fig.axes) == 3
    assert animation_html(anim).count("data:image/png;base64") == len(run.t)


def test_transfer_runs_and_figure():
    runs = w.transfer_runs({"Braitenberg": _braitenberg()}, steps=20)
    assert set(runs["Braitenberg"]) == {1, -1}
    assert all(ev.steps == 20 for ev in runs["Braitenberg"].values())
    fig = w.transfer_figure(runs)
    assert len(fig.axes) == 2 and "kept" in fig.axes[0].get_legend().get_texts()[0].get_text()
    assert all(_legend_clear_of_lines(ax) for ax in fig.axes)
    with pytest.raises(ValueError, match="networks"):
        w.transfer_runs({})


def test_a_recorded_offset_out_of_view_reads_as_nan():
    """The record turns a scalar sensor's ``None`` (the ball out of view) into NaN, and keeps
    readings of other shapes as they came."""
    from snakelab.tasks.record import RecordOptions, Recorder

    rec = Recorder(RecordOptions(sensors=("offset", "mask", "target"), stack=False))
    for d, mask in [(0.25, np.zeros((2, 2))), (None, None), (-0.5, np.ones((2, 2)))]:
        rec.row(0.0, {"offset": d, "mask": mask, "target": np.array([1.0, 2.0])}, {}, None)
    out = rec.finish()
    np.testing.assert_array_equal(out.sensors["offset"], [0.25, np.nan, -0.5])
    assert out.sensors["offset"].dtype == float
    assert out.sensors["mask"].dtype == object and out.sensors["mask"][1] is None
    assert out.sensors["target"].shape == (3, 2)


def test_training_figure_marks_the_lost_episodes():
    eps = [{"steps": 40, "termination": "target lost", "start": 0, "side": 1,
            "mean_abs_offset": 0.3},
           {"steps": 60, "termination": None, "start": 40, "side": -1, "mean_abs_offset": 0.2}]
    fig = w.training_3d_figure(Tracking3DTraining(None, eps, 0))
    lost = [ln for ln in fig.axes[0].lines if ln.get_label() == "ball lost"][0]
    np.testing.assert_array_equal(lost.get_xdata(), [40])
    assert "2 episodes, 100 steps" in fig.axes[0].get_title()
    one = w.training_3d_figure(Tracking3DTraining(None, eps[:1], 0))
    assert one.axes[0].get_title().startswith("1 episode, 40 steps")   # not "1 episodes"
    with pytest.raises(ValueError, match="episode"):
        w.training_3d_figure(Tracking3DTraining(None, [], 0))
