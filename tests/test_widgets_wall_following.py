"""The figures of course chapter 11 (snakelab.widgets.wall_following): the numbers each one
shows are the package's."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from snakelab.coding import DVSEncoder  # noqa: E402
from snakelab.tasks.wall_following import (THESIS_TABLE_6_1,  # noqa: E402
                                           WallFollowingParams, evaluate_wall_following,
                                           wall_following_baselines, wall_reward)
from snakelab.widgets import wall_following as ww  # noqa: E402


@pytest.fixture(autouse=True)
def _close_figures():
    import matplotlib.pyplot as plt

    yield
    plt.close("all")


@pytest.fixture(scope="module")
def network():
    return wall_following_baselines()["hand-wired"]


@pytest.fixture(scope="module")
def run(network):
    return ww.run_maze(network, 2.0, steps=40)


def _counts(frames, n):
    # the task's encoder (its normalisation) with n frames
    from dataclasses import replace

    from snakelab.tasks.wall_following import wall_following_encoder

    enc = DVSEncoder(replace(wall_following_encoder().params, n_frames=n))
    for f in frames:
        enc.add(f)
    return enc


def test_run_maze_records_events_and_the_body(run):
    assert run.steps == 40 and run.termination == "step limit"
    ev = run.record.sensors["events"]
    assert ev.shape == (40, 128, 128) and ev.dtype == np.int8
    assert run.record.body is not None
    assert not np.abs(ev[0]).any() and np.abs(ev[1:]).sum() > 0      # the first frame: none


def test_events_vs_frames_re_renders_what_the_sensor_saw(run):
    fig = ww.events_vs_frames(run, step=20)
    recorded = run.record.sensors["events"]
    np.testing.assert_array_equal(fig.events, recorded[20])
    assert fig.n_events == int(np.abs(recorded[20]).sum()) and fig.pixels == 128 * 128
    np.testing.assert_array_equal(fig.events_per_step, np.abs(recorded).sum(axis=(1, 2)))
    assert fig.frames.shape == (2, 128, 128, 3)
    higher = ww.events_vs_frames(run, step=20, threshold=0.5)
    assert higher.n_events < fig.n_events
    with pytest.raises(ValueError, match="step"):
        ww.events_vs_frames(run, step=0)


def test_state_image_is_the_encoders_state(run):
    events = run.record.sensors["events"]
    state = ww.state_image(run, step=30, n_frames=10)
    enc = _counts(events[21:31], 10)
    np.testing.assert_array_equal(state.counts, enc.counts())
    np.testing.assert_array_equal(state.rates, enc.rates())
    assert state.counts.shape == (5, 8) and state.n_frames == 10
    assert state.total.sum() == np.abs(events[21:31].astype(int)).sum()
    early = ww.state_image(run, step=3, n_frames=10)                # only 4 frames so far
    assert early.n_frames == 4
    np.testing.assert_array_equal(early.counts, _counts(events[:4], 10).counts())
    with pytest.raises(ValueError, match="n_frames"):
        ww.state_image(run, n_frames=0)


def test_reward_figure_is_eq_6_4(run):
    fig = ww.reward_figure(c_r=0.5, evaluation=run)
    np.testing.assert_array_equal(np.column_stack([fig.r_left, fig.r_right]),
                                  wall_reward(fig.d, 0.5))
    assert fig.d[0] == pytest.approx(-2.45) and fig.d[-1] == pytest.approx(2.45)
    assert len(fig.figure.axes) == 3                                # the curves, d(t) and its twin
    assert len(ww.reward_figure().figure.axes) == 1


def test_training_demo_shows_the_training(network):
    demo = ww.training_demo(steps=40, seed=1)
    tr = demo.training
    assert tr.steps == 40 and tr.seed == 1
    np.testing.assert_array_equal(demo.weight_change, tr.weights[-1] - tr.weights[0])
    assert demo.weight_change.shape == (40, 2) and np.abs(demo.weight_change).max() > 0


def test_maze_figure_and_animation(run):
    fig = ww.maze_figure({"a": run})
    assert fig.rows["a"] == (run.finished, run.error, run.length, run.steps)
    turns = sorted(line.get_xdata()[0] for line in fig.figure.axes[1].lines
                   if line.get_linestyle() == "--")
    np.testing.assert_allclose(turns, 5.0 + 10.0 * np.arange(16))  # from mid-segment 0
    anim = ww.maze_animation(run, frames=4)
    assert len(anim.frame_steps) == 4 and anim.frame_steps[-1] == run.steps - 1
    # the first frame is not a black "0 events" panel: it starts once the image holds its
    # ten frames, with events in them
    events = np.abs(np.asarray(run.record.sensors["events"]).astype(int))
    first = anim.frame_steps[0]
    assert first >= 9 and events[first - 9:first + 1].sum() > 0
    fig = anim.animation._fig
    assert fig.dpi == 72
    for ax in fig.axes[:2]:
        assert (ax.get_xlabel(), ax.get_ylabel()) == ("x [m]", "y [m]")
    assert anim.html.count("data:image/png;base64") == 4
    assert "font-awesome" not in anim.html                          # the offline player
    bare = ww.run_maze(wall_following_baselines()["untrained"], 2.0, steps=5, events=False,
                       record_body=False)
    with pytest.raises(ValueError, match="record_body"):
        ww.maze_animation(bare)


def test_the_maze_figure_draws_the_maze_the_run_was_in(network):
    """Found by a newcomer: a run in a maze of one's own (30° turns, 8 m segments, 4 m) was drawn
    on the thesis's maze, with its 16 turns and its centre line's progress; the evaluation now
    carries its parameters, and the figure draws their maze (20 segments, 20 turns)."""
    p = WallFollowingParams(turn=np.pi / 6, segment=8.0, width=4.0, wall_height=1.5,
                            max_steps=30)
    own = evaluate_wall_following(network, params=p)
    assert own.params.maze().length == pytest.approx(own.params.maze().segment * 20)
    fig = ww.maze_figure({"own": own})
    turns = sorted(line.get_xdata()[0] for line in fig.figure.axes[1].lines
                   if line.get_linestyle() == "--")
    np.testing.assert_allclose(turns, 4.0 + 8.0 * np.arange(20))
    walls = p.world().geometry().segments
    drawn = np.vstack([np.column_stack(line.get_data()) for line in fig.figure.axes[0].lines])
    assert np.isclose(drawn[:, None, :], walls[None, :, :2]).all(axis=2).any(axis=0).mean() > 0.9
    with pytest.raises(ValueError, match="evaluations must be runs in one maze"):
        ww.maze_figure({"own": own, "thesis": ww.run_maze(network, 2.0, steps=5, events=False,
                                                           record_body=False)})
    with pytest.raises(ValueError, match="at least one run"):
        ww.maze_figure({})


def test_height_table_reuses_runs_and_prints_table_6_1(network, run):
    table = ww.height_table(network, heights=(2.0, 0.5), steps=5, runs={2.0: run})
    assert table.evaluations[2.0] is run
    assert table.evaluations[0.5].steps == 5
    assert table.rows[2.0]["mean"] == run.mean_inner and table.rows[2.0]["error"] == run.error
    for h in (2.0, 0.5):
        assert table.thesis[h] == dict(zip(("mean", "error", "length"), THESIS_TABLE_6_1[h]))
        assert f"{THESIS_TABLE_6_1[h][1]:.3f}" in table.table
    assert ww.HEIGHTS == (0.5, 1.0, 1.5, 2.0, 2.5, 3.0)


def test_event_demo_recomputes_the_sensors_events(run):
    events = run.record.sensors["events"]
    demo = ww.event_demo(0.15, 10, evaluation=run, step=30, span=12)
    assert len(demo.images) == 13
    # at the sensor's own threshold the events of the rendered frames are the recorded ones
    np.testing.assert_array_equal(demo.events, events[30])
    np.testing.assert_array_equal(demo.events_per_frame,
                                  np.abs(events[19:31].astype(int)).sum(axis=(1, 2)))
    np.testing.assert_array_equal(demo.counts, _counts(events[21:31], 10).counts())
    fewer = ww.event_demo(0.6, 10, images=demo.images, span=12)
    assert np.all(fewer.events_per_frame <= demo.events_per_frame)
    assert fewer.events_per_frame.sum() < demo.events_per_frame.sum()
    one = ww.event_demo(0.15, 1, images=demo.images, span=12)
    np.testing.assert_array_equal(one.counts, _counts(events[30:31], 1).counts())
    with pytest.raises(ValueError, match="threshold"):
        ww.event_demo(0.0, 10, images=demo.images)
    with pytest.raises(ValueError, match="n_frames"):
        ww.event_demo(0.15, 13, images=demo.images, span=12)
    with pytest.raises(ValueError, match="evaluation"):
        ww.event_demo()
