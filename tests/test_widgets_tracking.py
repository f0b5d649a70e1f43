"""The figures of course chapter 9 (snakelab.widgets.tracking): the numbers each one shows."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from snakelab.sim2d import red_mask  # noqa: E402
from snakelab.tasks import training_sine  # noqa: E402
from snakelab.tasks import load_shipped  # noqa: E402
from snakelab.tasks.tracking import (evaluate_tracking, target_offset,  # noqa: E402
                                     tracking_network, tracking_reward)
from snakelab.widgets import tracking as wt  # noqa: E402


@pytest.fixture(autouse=True)
def _close_figures():
    import matplotlib.pyplot as plt

    yield
    plt.close("all")


@pytest.fixture(scope="module")
def shipped():
    return load_shipped("tracking")[0]


def test_every_box_of_the_architecture_names_a_real_snakelab_object():
    arch = wt.draw_architecture()
    texts = {t.get_text() for t in arch.figure.axes[0].texts}
    assert len(arch.boxes) == len(wt.ARCHITECTURE) + len(wt.REWARD_PATH)
    for name, path in arch.boxes:
        assert name in texts
        assert path.startswith("snakelab.") and callable(wt.resolve(path))
    for path in wt.ASSEMBLY:
        assert callable(wt.resolve(path))
    with pytest.raises(AttributeError):
        wt.resolve("snakelab.tasks.tracking.no_such_thing")


@pytest.mark.parametrize("turn", [15.0, -15.0])
def test_mask_demo_shows_why_the_encoder_reads_the_mask(turn):
    demo = wt.mask_demo(turn_deg=turn)
    np.testing.assert_array_equal(demo.mask, red_mask(demo.image))
    assert demo.offset == pytest.approx(target_offset(demo.mask))
    # head turned left (+): the ball appears right of the centre (d > 0), and vice versa
    assert np.sign(demo.offset) == np.sign(turn)
    # the raw red channel is bright almost everywhere, the target is a few hundred pixels
    assert demo.bright_fraction > 0.5 and demo.red_background > 0.5
    assert demo.mask.mean() < 0.1 and demo.red_target > demo.red_background
    assert demo.rates_red.mean() > 3 * demo.rates_mask.mean() > 0
    assert demo.rates_mask.max() <= 300.0 and demo.rates_mask.shape == (64,)


@pytest.mark.parametrize("gamma", [8.0, 2.5])
def test_reward_demo_draws_eq_6_3_and_the_opposite_signs(gamma):
    demo = wt.reward_demo(gamma, n=41)
    np.testing.assert_allclose(demo.r, 2.0 / (1.0 + np.exp(-gamma * demo.d)) - 1.0, atol=1e-12)
    np.testing.assert_allclose(demo.r, tracking_reward(demo.d, gamma))
    np.testing.assert_allclose(demo.r_thesis, np.tanh(4.0 * demo.d))
    np.testing.assert_allclose(demo.left, -demo.right)
    np.testing.assert_allclose(demo.r, -demo.r[::-1], atol=1e-12)       # odd in d
    assert demo.r[20] == 0.0                                           # d = 0
    assert tracking_reward(0.6, 8.0) > 0.98                            # saturated beyond ±0.6
    with pytest.raises(ValueError, match="gamma"):
        wt.reward_demo(0.0)


def test_training_demo_counts_steps_and_weight_changes():
    demo = wt.training_demo(steps=30, seed=2, progress=False)
    assert demo.episode_steps.sum() == demo.training.steps == 30
    assert len(demo.terminations) == len(demo.episode_mean_abs_d) == len(demo.training.episodes)
    w0 = tracking_network(2).weights
    np.testing.assert_allclose(demo.weight_change, demo.training.weights[-1] - w0)
    assert np.abs(demo.weight_change).max() > 0
    again = wt.training_demo(steps=30, seed=2, progress=False)           # deterministic
    np.testing.assert_array_equal(again.weight_change, demo.weight_change)
    # λ = 0 writes no dopamine: the weights cannot move
    still = wt.training_demo(steps=20, seed=2, reward_factor=0.0, progress=False)
    assert np.abs(still.weight_change).max() == 0.0
    # with a maximum rate of 0 Hz no input spikes: no pairings, no eligibility, no change
    silent = wt.training_demo(steps=20, seed=2, max_rate=0.0, progress=False)
    assert np.abs(silent.weight_change).max() == 0.0
    with pytest.raises(ValueError, match="max_rate"):
        wt.training_demo(steps=5, max_rate=-1.0, progress=False)


def test_weights_demo_of_the_shipped_network_has_the_learned_pattern(shipped):
    demo = wt.weights_demo(shipped.weights)
    m = demo.half_means                     # rows: left, right image half; columns: outputs
    w = shipped.weights.reshape(4, 16, 2)
    assert m[0, 0] == pytest.approx(w[:, :8, 0].mean())
    assert m[0, 0] > m[1, 0] and m[1, 1] > m[0, 1]  # each output listens to its own side
    assert len(demo.figure.axes) == 3                # two maps and the colour bar
    tr = wt.training_demo(steps=10, progress=False).training
    assert len(wt.weights_demo(tr.weights[-1], tr).figure.axes) == 4
    with pytest.raises(ValueError):
        wt.weights_demo(np.zeros((10, 2)))


def test_evaluate_tracks_and_tracks_figure(shipped):
    evs = wt.evaluate_tracks(shipped, steps=25)
    assert list(evs) == ["double sine", "zigzag", "ladder"]
    assert all(ev.record.steps == 25 and ev.finished for ev in evs.values())
    fig = wt.tracks_figure(evs, label="trained")
    assert len(fig.axes) == 3 and "double sine" in fig.axes[0].get_title()
    for ax in fig.axes:              # the legend names the track, the green dot and the head
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        assert labels == ["target's track", "target at t = 0", "head path (trained)"]


def test_training_figure_has_integer_block_ticks_one_map_per_output_and_an_axis_from_0():
    demo = wt.training_demo(steps=12, seed=0, progress=False)
    ax = demo.figure.axes
    assert ax[1].get_xlim()[0] == 0.0 and ax[1].get_xlim()[1] >= 12      # not 142.5–157.5
    maps = [a for a in ax if a.images]
    assert [a.get_title() for a in maps] == ["Δw → left output", "Δw → right output"]
    for a in maps:
        assert a.get_xlim() == (-0.5, 15.5)                                # 16 columns each
        assert all(float(t).is_integer() for t in a.get_xticks())
        assert all(float(t).is_integer() for t in a.get_yticks())
    assert maps[0].images[0].get_clim() == maps[1].images[0].get_clim()   # one scale (pA)


def test_thesis_table_sets_the_thesis_beside_the_shipped_training(shipped):
    meta = load_shipped("tracking")[1]
    run = wt.evaluate_tracks(shipped, {"training sine": training_sine()}, steps=20)
    table = wt.thesis_table(meta, run["training sine"])
    assert "0.188" in table and "20,000" in table and "25,000" in table
    assert f"step {meta['learned_at_step']:,}" in table
    assert f"{run['training sine'].mean_abs_offset:.3f} over 20 steps" in table


def test_comparison_summary_is_computed_from_the_table():
    table = {"trained": {"finished": True, "lost_at": None, "mean_abs_offset": 0.133},
             "Braitenberg": {"finished": True, "lost_at": None, "mean_abs_offset": 0.286},
             "untrained": {"finished": False, "lost_at": 141, "mean_abs_offset": 0.381}}
    lines = wt.comparison_summary(table).splitlines()
    assert lines == ["The Braitenberg network keeps the target to the end too, with a mean |d| "
                     "2.2 times the trained network's (0.286 against 0.133).",
                     "The untrained network loses the target at step 141, with a mean |d| "
                     "2.9 times the trained network's (0.381 against 0.133)."]
    with pytest.raises(ValueError, match="reference"):
        wt.comparison_summary(table, reference="nobody")


def test_camera_frames_render_what_the_snake_saw(shipped):
    ev = evaluate_tracking(shipped, training_sine(), steps=20, sensors=("image",))
    steps = [0, 7, 19]
    np.testing.assert_allclose(wt.camera_frames(ev, steps), ev.record.sensors["image"][steps],
                               atol=1e-6)


def test_tracking_animation_frames(shipped):
    evs = wt.evaluate_tracks(shipped, {"a": training_sine(), "b": training_sine(side=-1)},
                             steps=12)
    anim = wt.tracking_animation(evs, frames=4, dpi=30)
    np.testing.assert_array_equal(anim.frame_steps, [0, 4, 7, 11])
    assert set(anim.images) == {"a", "b"} and anim.images["a"].shape == (4, 64, 64, 3)
    assert "<script" in anim.html and len(anim.html) < 2_000_000


def test_tracking_animation_reads_at_its_default_size(shipped):
    """Text of at least 8 pt at 72 dpi (the old 50 dpi frames had titles ~6 px high), top views
    with axis labels, camera captions below the images (not over the row above)."""
    evs = wt.evaluate_tracks(shipped, {"a": training_sine(), "b": training_sine(side=-1)},
                             steps=8)
    fig = wt.tracking_animation(evs, frames=2).animation._fig
    assert fig.dpi == 72
    top, cam = fig.axes[0::2], fig.axes[1::2]
    for ax in top:
        assert (ax.get_xlabel(), ax.get_ylabel()) == ("x [m]", "y [m]")
        assert ax.title.get_fontsize() >= 10
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)                  # the closed figure's canvas, drawn again
    canvas.draw()
    renderer = canvas.get_renderer()
    for upper, lower in zip(cam[:-1], cam[1:]):
        assert lower.title.get_window_extent(renderer).y1 < upper.get_window_extent(renderer).y0
    for ax in cam:
        assert ax.get_xlabel().startswith("t = ") and ax.xaxis.label.get_fontsize() >= 8
    with pytest.raises(ValueError):
        wt.tracking_animation({})


def test_compare_controllers_reports_each_controller(shipped):
    demo = wt.compare_controllers(steps=30, network=shipped)
    assert list(demo.table) == ["trained", "Braitenberg", "untrained"]
    for name, row in demo.table.items():
        ev = demo.evaluations[name]
        assert row["mean_abs_offset"] == pytest.approx(ev.mean_abs_offset)
        assert row["path_length"] > 0 and row["mean_distance"] > 0.5
        assert row["finished"] == ev.finished


def test_evaluation_demo_uses_the_maximum_rate(shipped):
    low = wt.evaluation_demo(max_rate=100.0, track="training sine", steps=15, network=shipped)
    rates = low.evaluation.record.rates["tracking"]
    assert rates.max() <= 100.0 + 1e-9 and rates.max() > 0
    assert low.evaluation.record.steps == 15
    with pytest.raises(ValueError, match="track"):
        wt.evaluation_demo(track="nowhere", steps=5)


def test_the_animation_caption_says_no_target_where_it_was_out_of_view():
    from types import SimpleNamespace

    from snakelab.tasks.record import RecordOptions, Recorder

    rec = Recorder(RecordOptions(sensors=("offset",), stack=False))
    for t, d in [(0.0, 0.125), (0.05, None)]:
        rec.row(t, {"offset": d}, {}, None)
    ev = SimpleNamespace(record=rec.finish())
    assert wt._camera_caption(ev, 0) == "t = 0.0 s, d = +0.12"
    assert wt._camera_caption(ev, 1) == "t = 0.1 s, no target"
