"""Target tracking (thesis §6.3): the image moment, the reward, the distance estimate, the task."""

from __future__ import annotations

import math

import numpy as np
import pytest

from snakelab.tasks.tracking import (KeepPace, MaskEncoder, RadiusLimit, TargetTracking,
                                     TrackingParams, apparent_distance, target_offset,
                                     tracking_reward)
from snakelab.tasks.stack import Command


def test_target_offset_is_eq_6_2_with_column_centres():
    m = np.zeros((4, 64), bool)
    assert target_offset(m) is None
    m[:, 31:33] = True                       # two centre columns
    assert target_offset(m) == pytest.approx(0.0)
    m[:] = False
    m[1, 0] = True                           # leftmost column: d = 2·0.5/64 − 1
    assert target_offset(m) == pytest.approx(1 / 64 - 1)
    m[:] = False
    m[:, 48:] = True                         # right quarter: centroid at column 56
    assert target_offset(m) == pytest.approx(2 * 56 / 64 - 1)
    with pytest.raises(ValueError, match="2-D"):
        target_offset(np.zeros(5))


def test_tracking_reward_is_eq_6_3_odd_and_bounded():
    d = np.linspace(-1, 1, 21)
    r = tracking_reward(d, 8.0)
    np.testing.assert_allclose(r, 2 / (1 + np.exp(-8 * d)) - 1, atol=1e-12)
    np.testing.assert_allclose(r, -r[::-1], atol=1e-12)
    assert tracking_reward(0.0) == 0.0 and abs(tracking_reward(1.0)) < 1
    assert tracking_reward(0.6) > 0.98            # saturates beyond ±0.6 (Fig. 6.6)
    with pytest.raises(ValueError, match="gamma"):
        tracking_reward(0.1, gamma=0.0)
    with pytest.raises(ValueError, match=r"\[-1, 1\]"):
        tracking_reward(1.5)


def test_apparent_distance_inverts_the_disc_area():
    from snakelab.sim2d import Camera, World, red_mask

    cam = Camera()
    for dist in (0.6, 1.0, 2.0):
        for bearing in (0.0, 0.5):           # straight ahead and 29° to the side
            w = World()
            w.set_target(None, radius=0.2, height=0.15,
                         start=(cam.params.mount_offset + dist * math.cos(bearing),
                                dist * math.sin(bearing)))
            mask = red_mask(cam.render(w, (0.0, 0.0, 0.0)))
            est = apparent_distance(mask, 0.2, cam.params.fov)
            if bearing + math.asin(0.2 / dist) > cam.params.fov / 2:
                assert est is None                   # cut by the image border
            else:
                assert est == pytest.approx(dist, rel=0.15), (dist, bearing, est)
    assert apparent_distance(np.zeros((8, 8)), 0.2, 1.0) is None
    edge = np.zeros((8, 8), bool)
    edge[3:5, 0:2] = True                    # cut by the left border: no distance
    assert apparent_distance(edge, 0.2, 1.0) is None


def test_encoder_reads_the_mask_not_the_red_channel():
    enc = MaskEncoder()
    mask = np.zeros((64, 64), bool)
    mask[24:40, :16] = True                  # the whole left quarter of the band
    rates = enc.encode({"mask": mask}).reshape(4, 16)
    np.testing.assert_allclose(rates[:, :4], 300.0)
    np.testing.assert_allclose(rates[:, 4:], 0.0)


def test_radius_limit_and_keep_pace():
    lim = RadiusLimit(effective_length=2.0, n_joints=8)
    assert lim.modulate(Command(bias=1.0), {}).bias == pytest.approx(2.0 / 8)
    assert lim.modulate(Command(bias=-1e-6), {}).bias == pytest.approx(-2.0 / (8 * 25))
    assert lim.modulate(Command(bias=0.0), {}).bias == 0.0
    pace = KeepPace(distance_ref=1.0, f_cruise=0.2, gain=0.3, f_min=0.05, f_max=0.75, f_turn=0.0)
    assert pace.modulate(Command(), {"distance": 1.0}).frequency == pytest.approx(2 * math.pi * 0.2)
    assert pace.modulate(Command(), {"distance": 10.0}).frequency == pytest.approx(2 * math.pi * 0.75)
    assert pace.modulate(Command(), {"distance": None}).frequency == pytest.approx(2 * math.pi * 0.75)
    assert pace.modulate(Command(), {"distance": 0.0}).frequency == pytest.approx(2 * math.pi * 0.05)
    turn = KeepPace(distance_ref=1.0, f_cruise=0.2, gain=0.3, f_turn=0.4)
    close = {"distance": 0.5, "offset": -0.75}               # close, far to the left: keep moving
    assert turn.modulate(Command(), close).frequency == pytest.approx(2 * math.pi * 0.3)
    assert turn.modulate(Command(), {"distance": 0.5, "offset": 0.0}).frequency == \
        pytest.approx(2 * math.pi * 0.05)


def test_keep_pace_with_f_max_below_the_default_cruise_says_why():
    with pytest.raises(ValueError, match=r"f_cruise must be in \[f_min, f_max\] = \[0.05, 0.1\]"
                                         r" Hz, got 0.2 \(the default"):
        KeepPace(f_max=0.1)
    assert KeepPace(f_max=0.1, f_cruise=0.1).f_cruise == 0.1


def test_task_rewards_have_opposite_signs_and_episodes_end_when_the_target_is_lost():
    from snakelab.control import SlitheringController
    from snakelab.gait import SlitheringParams
    from snakelab.tasks import run

    task = TargetTracking(params=TrackingParams(max_steps=400))
    # a snake that stands still (ω = 0) loses the target once it leaves the view
    rec = run(task, SlitheringController(SlitheringParams(temporal_frequency=0.0)), steps=400)
    assert rec.termination == "target lost"
    left, right = rec.rewards["tracking"].T
    np.testing.assert_allclose(left, -right)
    with pytest.raises(ValueError, match="alternate"):
        TargetTracking(track=lambda t: np.stack([0.3 * np.asarray(t, float),
                                                 0 * np.asarray(t, float)], axis=-1))


# -- the controller, training, evaluation, saved networks -----------------------------------
def test_braitenberg_weights_listen_to_their_own_half():
    from snakelab.tasks.tracking import braitenberg_weights

    w = braitenberg_weights((4, 16), peak=2000.0)
    left, right = w[:, 0].reshape(4, 16), w[:, 1].reshape(4, 16)
    assert left[0, 0] == pytest.approx(2000 * (1 - 1 / 16)) and np.all(left[:, 8:] == 0)
    np.testing.assert_allclose(right, left[:, ::-1])


def test_training_learns_and_is_deterministic_for_a_seed():
    from snakelab.tasks.tracking import train_tracking

    a = train_tracking(600, seed=3, weights_every=100)
    b = train_tracking(600, seed=3, weights_every=100)
    assert a.steps == 600 and sum(e["steps"] for e in a.episodes) == 600
    np.testing.assert_array_equal(a.weights, b.weights)
    assert a.weights.shape[1:] == (64, 2) and a.weight_steps[0] == 0 and a.weight_steps[-1] == 600
    assert not np.allclose(a.weights[-1], a.weights[0])        # the rewards moved the weights
    assert np.all(a.weights >= -2500) and np.all(a.weights <= 2500)


def test_evaluation_does_not_change_the_network_and_baselines_differ():
    from snakelab.tasks import training_sine
    from snakelab.tasks.tracking import baseline_networks, evaluate_tracking, tracking_network

    net = tracking_network(1)
    w0 = np.array(net.weights)
    ev = evaluate_tracking(net, training_sine(), steps=200)
    np.testing.assert_array_equal(net.weights, w0)
    assert ev.record.steps <= 200 and ev.steps == 200
    assert ev.path_length > 0.5
    base = baseline_networks(0)
    assert set(base) == {"Braitenberg", "untrained"}
    assert not np.allclose(base["Braitenberg"].weights, base["untrained"].weights)


@pytest.mark.slow
def test_the_shipped_network_still_follows_a_test_track():
    """data/tracking_network.npz (made by the command stored in it) keeps the target on the
    zigzag to its end and centres it better than the untrained network does."""
    from snakelab.tasks import load_shipped, zigzag_path
    from snakelab.tasks.tracking import baseline_networks, evaluate_tracking

    net, meta = load_shipped("tracking")
    assert meta["command"].startswith("snakelab train tracking")
    ev = evaluate_tracking(net, zigzag_path())
    assert ev.finished and ev.lost_at is None
    assert ev.mean_abs_offset < 0.188
    untrained = evaluate_tracking(baseline_networks()["untrained"], zigzag_path())
    assert not untrained.finished


@pytest.mark.parametrize("track, match", [
    (lambda t: np.stack([0.3 * np.asarray(t), np.where(np.asarray(t) > 10, np.nan, 0.0)], -1),
     "not finite at t = 10.05"),
    (lambda t: np.stack([2000.0 * np.asarray(t) / 60, 0 * np.asarray(t)], -1), "faster|arena"),
    (lambda t: np.stack([np.where(np.asarray(t) > 5, 50.0, 0.0), 0 * np.asarray(t)], -1),
     "moves at"),
    (lambda t: np.stack([2.5 * np.asarray(t), 0 * np.asarray(t)], -1), "leaves the arena"),
])
def test_tracks_the_snake_cannot_follow_are_refused(track, match):
    with pytest.raises(ValueError, match=match):
        TargetTracking(track, TrackingParams(alternate=False, max_steps=5000))


def test_bad_task_parameters_name_themselves():
    with pytest.raises(ValueError, match="max_steps"):
        TrackingParams(max_steps=0)
    with pytest.raises(ValueError, match="gamma"):
        TrackingParams(gamma=-1.0)
    with pytest.raises(ValueError, match="start_heading_spread"):
        TrackingParams(start_heading_spread=2.0)
    from snakelab.tasks import run
    from snakelab.control import SlitheringController

    blind = TargetTracking(params=TrackingParams(alternate=False),
                           mask=lambda img: np.zeros(img.shape[:2], bool))
    with pytest.raises(ValueError, match="not in view from the start"):
        run(blind, SlitheringController(), steps=1)


# -- bad input along a track (issue 22) ---------------------------------------------------------
def _still(t):
    """A target that never moves: a valid track (speed 0)."""
    return np.zeros(np.shape(t) + (2,))


@pytest.mark.parametrize("track", [_still, "profiled"])
def test_a_target_still_from_the_start_is_a_valid_track(track):
    """Nothing refuses a target that stands still; the run ends as the record says and its
    metric is finite. With the follow law that stops short of the target (FollowPace) the
    shipped network approaches and waits without touching it."""
    from snakelab.tasks import load_shipped
    from snakelab.tasks.common import FollowPace
    from snakelab.tasks.tracking import evaluate_tracking
    from snakelab.tasks.tracks import ProfiledPath

    if track == "profiled":
        track = ProfiledPath([[0.0, 0.0], [5.0, 0.0]], [0.0], [0.0])
    net, _ = load_shipped("tracking")
    ev = evaluate_tracking(net, track, steps=120)
    assert math.isfinite(ev.mean_abs_offset) and ev.record.steps >= 1
    assert ev.finished == (ev.record.termination != "target lost")
    assert (ev.lost_at is None) == ev.finished
    waits = evaluate_tracking(net, track, steps=240, pace=FollowPace())
    distance = np.asarray(waits.record.metrics["distance"])
    assert waits.finished and math.isfinite(waits.mean_abs_offset)
    assert distance.min() >= 0.5 and distance[0] - distance[-1] > 0.1   # came closer, stopped


def test_the_start_faces_the_way_a_target_leaves_after_standing_still():
    from snakelab.tasks.scenes import tracking_arena
    from snakelab.tasks.tracks import ProfiledPath

    up = ProfiledPath([[0.0, 0.0], [0.0, 5.0]], [0.0, 10.0, 11.0], [0.0, 0.0, 0.3])
    x, y, yaw = tracking_arena(up, duration=60.0, walls=False).extras["start_pose"]
    assert yaw == pytest.approx(math.pi / 2) and (x, y) == pytest.approx((0.0, -1.0))
    x, y, yaw = tracking_arena(_still, duration=60.0, walls=False).extras["start_pose"]
    assert (x, y, yaw) == (-1.0, 0.0, 0.0)


def test_the_start_heading_is_the_tangent_whatever_the_run_length():
    """The follower faces the track's start tangent, not a chord whose length grew with the
    run's duration (it was the chord over 5/399 of it: on this sine 44.0° at 120 s, 19.0° at
    600 s, against the tangent's 45°)."""
    from snakelab.tasks.scenes import start_heading, tracking_arena
    from snakelab.tasks.tracks import as_track

    sine = as_track(lambda t: np.stack([0.3 * np.asarray(t),
                                        np.sin(0.3 * np.asarray(t))], -1))
    poses = [tracking_arena(sine, duration=d, walls=False).extras["start_pose"]
             for d in (10.0, 60.0, 120.0, 600.0)]
    assert all(p == poses[0] for p in poses)
    assert poses[0][2] == pytest.approx(math.pi / 4, abs=1e-3)        # dy/dx = cos 0 = 1
    x, y, yaw = poses[0]
    assert (x, y) == pytest.approx((-math.cos(yaw), -math.sin(yaw)))
    assert start_heading(_still, 1e4) == 0.0                  # never moves: +x, in chunks


@pytest.mark.parametrize("track, words", [
    (lambda t: np.stack([0.3 * np.asarray(t), np.where(np.asarray(t) > 3, np.inf, 0.0)], -1),
     ["track", "finite", "t = 3.05 s"]),
    ("fast", ["track", "moves at 5.01 m/s", "[0, 3] m/s"]),
    (lambda t: np.stack([2.9 * np.asarray(t), 0 * np.asarray(t)], -1),
     ["track", "leaves the arena", "500 m"]),
])
def test_evaluate_tracking_refuses_a_track_naming_value_and_range(track, words):
    """Non-finite positions, a target faster than the limit, a track that leaves the arena
    within the run: a ValueError before any step, never a metric of a run that made no sense."""
    from snakelab.tasks.tracking import evaluate_tracking, tracking_network
    from snakelab.tasks.tracks import training_sine

    track = training_sine(speed=5.0) if track == "fast" else track
    with pytest.raises(ValueError) as info:
        evaluate_tracking(tracking_network(0, plastic=False), track, steps=4000)
    for w in words:
        assert w in str(info.value), (w, str(info.value))


def test_track_steps_refuses_a_duration_that_is_not_finite():
    from snakelab.tasks.tracking import track_steps

    class Endless:
        duration = math.inf

        def __call__(self, t):
            return _still(t)

    with pytest.raises(ValueError, match=r"track\.duration must be finite"):
        track_steps(Endless())


@pytest.mark.parametrize("kw, name", [({"control_period": 0}, "control_period"),
                                      ({"control_period": -1}, "control_period"),
                                      ({"default": -5}, "default"),
                                      ({"control_period": math.nan}, "control_period")])
def test_track_steps_checks_its_arguments(kw, name):
    from snakelab.tasks.tracking import track_steps

    with pytest.raises(ValueError, match=name):          # were a ZeroDivisionError, −120 steps
        track_steps(_still, **kw)


def test_a_target_at_exactly_the_speed_limit_is_a_track():
    from snakelab.tasks.tracking import MAX_TARGET_SPEED
    from snakelab.tasks.tracking.task import check_track
    from snakelab.tasks.tracks import PolylinePath

    check_track(PolylinePath([[0.0, 0.0], [200.0, 0.0]], MAX_TARGET_SPEED), 30.0)
    with pytest.raises(ValueError, match="faster than the valid"):
        check_track(PolylinePath([[0.0, 0.0], [200.0, 0.0]], MAX_TARGET_SPEED * 1.001), 30.0)


# -- found by trying unseen cases (issue probe11) -------------------------------------------
@pytest.mark.parametrize("make", ["zigzag_path", "ladder_path", "training_sine", "double_sine"])
@pytest.mark.parametrize("kw, error, name", [
    ({"side": 0}, ValueError, "side"), ({"side": 2}, ValueError, "side"),
    ({"side": True}, ValueError, "side"), ({"side": 1.0}, ValueError, "side"),
    ({"side": "a"}, ValueError, "side"), ({"heading": math.nan}, ValueError, "heading"),
    ({"heading": "x"}, TypeError, "heading"), ({"origin": (math.nan, 0.0)}, ValueError, "origin"),
    ({"origin": 3}, ValueError, "origin"), ({"origin": None}, ValueError, "origin")])
def test_track_presets_check_side_heading_origin(make, kw, error, name):
    """Were: a flat zigzag (side 0) or a doubled one (side 2) silently, 'vertices must not
    repeat', 'vertices must contain only finite numbers' for a NaN heading or origin, and
    TypeErrors such as "'NoneType' object is not iterable"."""
    from snakelab.tasks import tracks

    with pytest.raises(error, match=name):
        getattr(tracks, make)(**kw)


@pytest.mark.parametrize("kw, error, name", [
    ({"rng": 0}, TypeError, "rng"), ({"ds": 0.0}, ValueError, "ds"),
    ({"ds": -0.1}, ValueError, "ds"), ({"ds": math.nan}, ValueError, "ds"),
    ({"straight": -1.0}, ValueError, "straight"), ({"straight": math.nan}, ValueError, "straight"),
    ({"loop_radius": 0.1}, ValueError, "loop_radius")])
def test_random_curve_bad_input(kw, error, name):
    """Were ZeroDivisionError, AttributeError ('int' object has no attribute 'uniform'),
    'arange: cannot compute length', or a curve that silently started at (straight, 0)."""
    from snakelab.tasks.tracks import random_curve

    args = {"rng": np.random.default_rng(0), "length": 10.0, **kw}
    with pytest.raises(error, match=name):
        random_curve(**args)


def test_profiled_path_refuses_a_grid_too_long_to_hold():
    """times up to 10⁷ s allocated 10⁹ grid points: the process was killed for memory."""
    from snakelab.tasks.tracks import ProfiledPath

    with pytest.raises(ValueError, match="times must end by 100000 s"):
        ProfiledPath([[0.0, 0.0], [1.0, 0.0]], [0.0, 1e7], [0.1, 0.1])
    assert ProfiledPath([[0.0, 0.0], [1.0, 0.0]], [0.0, 9e4], [0.1, 0.1]).duration == 10.0


@pytest.mark.parametrize("kw, name", [({"duration": math.nan}, "duration"),
                                      ({"duration": -1.0}, "duration"),
                                      ({"duration": 1e9}, "duration"), ({"dt": 0.0}, "dt")])
def test_check_track_checks_duration_and_dt(kw, name):
    """Were 'arange: cannot compute length', IndexError, ZeroDivisionError, MemoryError."""
    from snakelab.tasks.tracking import check_track
    from snakelab.tasks.tracks import training_sine

    args = {"duration": 10.0, **kw}
    with pytest.raises(ValueError, match=name):
        check_track(training_sine(), **args)


@pytest.mark.parametrize("grid, error", [((4,), ValueError), (4, ValueError), ("ab", ValueError),
                                         ((0, 16), ValueError), ((4.5, 16), TypeError)])
def test_tracking_network_and_braitenberg_check_the_grid(grid, error):
    """Were IndexError, "'int' object is not subscriptable", and (braitenberg_weights) an empty
    weight matrix for 0 rows or numpy's 'can't multiply sequence' for 4.5."""
    from snakelab.tasks.tracking import braitenberg_weights, tracking_network

    for f in (tracking_network, braitenberg_weights):
        with pytest.raises(error, match="grid"):
            f(grid=grid)


def test_evaluation_sensors_as_a_string_is_a_type_error():
    """sensors='image' was unpacked letter by letter: "names 'i', which the task does not
    observe"."""
    from snakelab.tasks.tracking import evaluate_tracking, tracking_network
    from snakelab.tasks.tracks import training_sine
    from snakelab.tasks.wall_following import evaluate_wall_following

    with pytest.raises(TypeError, match=r"sensors must be a tuple .*\('image',\)"):
        evaluate_tracking(tracking_network(), training_sine(), steps=5, sensors="image")
    with pytest.raises(TypeError, match="sensors must be a tuple"):
        evaluate_wall_following(None, sensors="events")


def test_a_speed_stage_must_be_an_instance_reading_an_entry_the_task_gives():
    # were an AttributeError deep in the stack (the class), and a frequency that never moved
    # (a misspelt key)
    from snakelab.tasks.common import FollowPace
    from snakelab.tasks.tracking import evaluate_tracking, tracking_network
    from snakelab.tasks.tracks import training_sine

    net = tracking_network(0, plastic=False)
    with pytest.raises(TypeError, match=r"pace must be a speed stage .*\(the class: call it\)"):
        evaluate_tracking(net, training_sine(), steps=5, pace=KeepPace)
    for pace in (KeepPace(key="distanse"), FollowPace(key="distanse")):
        with pytest.raises(ValueError, match=r"key must name an entry .*'distance'.*got 'distanse'"):
            evaluate_tracking(net, training_sine(), steps=5, pace=pace)
