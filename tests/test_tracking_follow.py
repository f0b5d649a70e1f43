"""Tracking that keeps any target and follows its track (issue 22): the speed stage
FollowPace, speed profiles with stops, the generated evaluation set and the follow metrics."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from snakelab.tasks.stack import Command
from snakelab.tasks.tracking import (MAX_TARGET_SPEED, FollowPace, KeepPace, check_track,
                                     follow_metrics, gait_averaged_path, tracking_stack)
from snakelab.tasks.tracks import (EVALUATION_KINDS, ProfiledPath, evaluation_tracks,
                                   pace_probes, random_curve)


# -- ProfiledPath ---------------------------------------------------------------------------
def test_profiled_path_stops_and_moves_on():
    p = ProfiledPath([[0, 0], [20, 0]], [0, 10, 10.5, 30.5, 31], [0.3, 0.3, 0.0, 0.0, 0.3])
    x = p(np.array([0.0, 10.0, 11.0, 20.0, 30.0, 41.0]))[:, 0]
    assert x[0] == 0.0 and x[1] == pytest.approx(3.0, abs=1e-6)
    assert x[2] == x[3] == x[4]                        # standing from 10.5 s to 30.5 s
    assert x[2] == pytest.approx(3.0 + 0.075, abs=1e-6)
    assert x[5] == pytest.approx(x[4] + 0.075 + 0.3 * 10.0, abs=1e-6)
    assert p(5.0).shape == (2,)
    assert p.duration == pytest.approx(31.0 + (20.0 - 3.15) / 0.3, abs=0.02)


def test_profiled_path_standing_from_the_start_is_a_track():
    p = ProfiledPath([[0, 0], [1, 0]], [0.0], [0.0])
    assert p.duration is None
    assert np.all(p(np.linspace(0, 100, 7)) == 0.0)
    check_track(p, 60.0)                               # valid: a target that waits


def test_profiled_path_rejects_bad_profiles():
    with pytest.raises(ValueError, match="speeds must lie in"):
        ProfiledPath([[0, 0], [1, 0]], [0.0], [MAX_TARGET_SPEED + 1.0])
    with pytest.raises(ValueError, match="speeds must lie in"):
        ProfiledPath([[0, 0], [1, 0]], [0.0, 1.0], [0.3, -0.1])
    with pytest.raises(ValueError, match="increase"):
        ProfiledPath([[0, 0], [1, 0]], [1.0, 1.0], [0.3, 0.3])
    with pytest.raises(ValueError):
        ProfiledPath([[0, 0], [np.nan, 0]], [0.0], [0.3])


def test_profiled_path_mirrored_keeps_the_profile():
    p = ProfiledPath([[0, 0], [2, 0], [2, 2]], [0, 5], [0.2, 0.4])
    m = p.mirrored()
    t = np.linspace(0, 20, 9)
    assert np.allclose(m(t)[:, 0], p(t)[:, 0]) and np.allclose(m(t)[:, 1], -p(t)[:, 1])


@pytest.mark.parametrize("straight, heading", [(0.0, 0.0), (1.5, 0.0), (0.0, 1.0), (3.0, -2.0)])
def test_a_zigzag_mirrored_is_the_zigzag_bending_the_other_way(straight, heading):
    """Found by a probe: with straight=0 the zigzag's first segment is diagonal, and its mirror
    image about that segment was the zigzag turned by 67°, not side=−1's."""
    from snakelab.tasks.tracks import zigzag_path

    z = zigzag_path(straight=straight, heading=heading)
    np.testing.assert_allclose(z.mirrored().vertices,
                               zigzag_path(straight=straight, heading=heading, side=-1).vertices,
                               atol=1e-12)
    assert z.mirrored().mirrored().axis == z.axis


# -- the generated evaluation set ------------------------------------------------------------
def test_evaluation_tracks_are_built_by_rule_from_the_seed():
    a, b, c = evaluation_tracks(0), evaluation_tracks(0), evaluation_tracks(1)
    assert len(a) == 12 and list(a) == list(b)
    t = np.linspace(0.0, 80.0, 161)
    for name in a:
        assert np.array_equal(a[name](t), b[name](t))
    assert any(not np.allclose(a[n](t), c[n](t)) for n in a)
    kinds = [name.split(": ", 1)[1] for name in a]
    assert kinds == [EVALUATION_KINDS[k % len(EVALUATION_KINDS)] for k in range(12)]


def test_evaluation_tracks_hold_what_they_promise():
    tracks = evaluation_tracks(3)
    for name, tr in tracks.items():
        kind = name.split(": ", 1)[1]
        duration = tr.duration
        assert duration is not None and 40.0 < duration < 200.0, name
        check_track(tr, duration + 5.0)              # finite, within the speed limit and arena
        v = tr.speeds
        assert v.max() <= 0.45 + 1e-12 and v.min() >= 0.0
        start = tr(np.array([0.0, 0.05]))
        if kind == "still at the start":
            assert np.all(start[1] == start[0]) and tr.times[1] >= 20.0
        if kind == "stops":
            still = (tr.speeds[1:] == 0.0) & (tr.speeds[:-1] == 0.0)
            pauses = np.diff(tr.times)[still]
            assert pauses.size and pauses.min() >= 20.0 - 1e-9
        if kind == "slow":
            assert v.max() <= 0.15
        if kind == "fast":
            assert v.min() >= 0.4
        # the curve's first 1.5 m run straight along +x: the target is ahead of the snake
        assert np.allclose(tr.vertices[:15, 1], 0.0)


def test_pace_probes_are_the_stated_eight_and_valid_tracks():
    from snakelab.tasks.tracking import track_steps

    probes = pace_probes()
    assert len(probes) == 8
    for name, (tr, steps) in probes.items():
        n = steps if steps is not None else track_steps(tr)
        check_track(tr, n * 0.05)
    still, _ = probes["still"]
    assert np.all(still(np.linspace(0.0, 60.0, 7)) == 0.0)
    stop, _ = probes["corners, a stop"]
    assert np.allclose(stop(np.array([20.0, 40.0])), [[5.0, 0.0], [5.0, 0.0]], atol=0.01)
    circles, _ = probes["circles 0.3 m/s"]
    r = np.hypot(*(circles(np.linspace(12.0, 60.0, 50)) - [3.0, 2.5]).T)
    assert np.allclose(r, 2.5, atol=0.01)               # on the circle after the run-in


def test_random_curve_bends_no_tighter_than_its_radius():
    rng = np.random.default_rng(5)
    v = random_curve(rng, 40.0, min_radius=2.5, loop_radius=3.0)
    seg = np.diff(v, axis=0)
    heading = np.unwrap(np.arctan2(seg[:, 1], seg[:, 0]))
    kappa = np.abs(np.diff(heading)) / 0.1
    assert kappa.max() <= 1.0 / 2.5 + 1e-6
    assert heading[-1] - heading[0] != 0.0
    # the loop turns a full circle: the heading covers more than 2π somewhere
    assert np.ptp(heading) > 2.0 * math.pi - 0.5


# -- the speed stage ----------------------------------------------------------------------------
def _step(pace, distance, offset, bias=0.1):
    return pace.modulate(Command(bias=bias), {"distance": distance, "offset": offset})


def test_follow_pace_stands_when_close_and_keeps_its_bias():
    pace = FollowPace(gap=0.9, gap_stop=0.7)
    cmd = _step(pace, 0.5, 0.0)
    assert cmd.frequency == 0.0 and cmd.bias is None    # stands, the body keeps its shape
    cmd = _step(pace, 2.0, 0.0)
    assert cmd.frequency == pytest.approx(2 * math.pi * 0.6 * (2.0 - 0.9))
    assert cmd.bias == 0.1


def test_follow_pace_widens_the_gap_while_the_target_is_off_centre():
    pace = FollowPace(gap=1.0, gap_wide=3.0, d_wide=0.4, tau_hold=3.0, f_turn=0.0)
    _step(pace, 2.0, 0.0)
    assert pace.gap_now == 1.0
    _step(pace, 2.0, 1.0)                               # at the edge of the view: widest
    assert pace.gap_now == pytest.approx(3.0)
    assert pace.frequency == 0.0                         # 2 m < 3 m: waits
    for _ in range(200):                                 # centred again for 10 s
        _step(pace, 2.0, 0.0)
    assert pace.gap_now == pytest.approx(1.0)
    assert pace.frequency == pytest.approx(0.6)


def test_follow_pace_turning_floor_and_hold_without_a_distance():
    pace = FollowPace(gap=1.0, gap_stop=0.7, f_turn=0.3, d_wide=0.99)
    _step(pace, 1.0, -0.5)
    assert pace.frequency == pytest.approx(0.15)         # a snake turns only while it moves
    cmd = _step(pace, None, None)                       # out of view: the frequency stays
    assert cmd.frequency == pytest.approx(2 * math.pi * 0.15)
    pace.reset()
    assert pace.frequency == 0.0 and pace.gap_now == 1.0


class _FakeGait:
    bias_in_force = 0.05


def test_follow_pace_stands_on_the_bias_the_gait_holds_when_asked():
    pace = FollowPace(gap=0.9, gap_stop=0.7, stand_bias="gait")
    assert _step(pace, 0.5, 0.0, bias=0.3).bias is None   # not bound: the command's stays
    pace.bind(_FakeGait())
    cmd = _step(pace, 0.5, 0.0, bias=0.3)
    assert cmd.frequency == 0.0 and cmd.bias == 0.05       # standing: the gait's bias now
    cmd = _step(pace, 2.0, 0.0, bias=0.3)
    assert cmd.frequency > 0.0 and cmd.bias == 0.3         # moving: the decoder's bias
    held = FollowPace(gap=0.9, gap_stop=0.7)               # the default keeps the command's
    held.bind(_FakeGait())
    assert _step(held, 0.5, 0.0, bias=0.3).bias is None


def test_the_stack_binds_its_gait_and_the_cpg_reports_its_bias():
    from snakelab.tasks.stack import Command as Cmd
    from snakelab.tasks.tracking import tracking_network

    pace = FollowPace(stand_bias="gait")
    stack = tracking_stack(tracking_network(0, plastic=False), learn=False, pace=pace)
    assert pace._gait is stack.gait
    assert stack.gait.bias_in_force == 0.0                 # the CPG starts at rest
    stack.gait.command(Cmd(bias=0.2))
    stack.gait.controller.targets(3.0)                     # the bias glides (4.15)
    assert stack.gait.bias_in_force == pytest.approx(0.2, abs=0.01)


@pytest.mark.parametrize("kw", [{"gap": 0.0}, {"gap": 2.0, "gap_wide": 1.0},
                                {"d_wide": 1.0}, {"gap": 1.0, "gap_stop": 1.5},
                                {"gain": -1.0}, {"f_max": 0.0}, {"tau_hold": math.nan},
                                {"stand_bias": "cpg"}])
def test_follow_pace_rejects_bad_parameters(kw):
    with pytest.raises(ValueError):
        FollowPace(**kw)


def test_tracking_stack_keeps_the_3_m_law_and_takes_follow_pace_on_request():
    from snakelab.tasks.tracking import tracking_network

    net = tracking_network(0, plastic=False)
    assert isinstance(tracking_stack(net, learn=False).modulators[-1], KeepPace)
    new = FollowPace()
    assert tracking_stack(net, learn=False, pace=new).modulators[-1] is new


# -- the follow metrics -------------------------------------------------------------------------
def test_gait_averaged_path_removes_the_slither():
    t = np.arange(0.0, 40.0, 0.05)
    omega = np.full(t.size, 2 * math.pi * 0.2)           # 5 s period
    xy = np.stack([0.3 * t, 0.4 * np.sin(omega * t)], axis=1)
    ta, avg = gait_averaged_path(t, xy, omega)
    assert ta[0] >= 2.5 - 0.05 and ta[-1] <= t[-1] - 2.5 + 0.05
    assert np.abs(avg[:, 1]).max() < 0.02
    assert np.allclose(avg[:, 0], 0.3 * ta, atol=0.02)
    with pytest.raises(ValueError):
        gait_averaged_path(t, xy[:-1], omega)


def _fake_evaluation(track, offset, t_end=60.0, lag=0.0):
    t = np.arange(0.0, t_end, 0.05)
    omega = np.full(t.size, 2 * math.pi * 0.2)
    head = track(t - lag) + np.asarray(offset)
    target = track(t)
    rec = SimpleNamespace(t=t, head_pose=np.column_stack([head, np.zeros(t.size)]),
                          frequency=omega,
                          metrics={"distance": np.hypot(*(target - head).T)})
    return SimpleNamespace(record=rec, track=track)


def test_follow_metrics_measure_distance_swing_and_closest():
    from snakelab.tasks import training_sine

    tr = training_sine()
    m = follow_metrics(_fake_evaluation(tr, (0.0, 0.0), lag=4.0))
    assert m["mean_track_distance"] < 0.05 and m["swing"] > 0.95
    assert m["closest"] == pytest.approx(1.2, abs=0.05)     # 4 s behind at 0.3 m/s, at least
    straight = lambda t: np.stack([0.3 * np.asarray(t), 0.0 * np.asarray(t)], axis=-1)  # noqa: E731
    far = follow_metrics(SimpleNamespace(record=_fake_evaluation(straight, (0, 0)).record,
                                         track=tr))
    assert far["swing"] < 0.05 and far["mean_track_distance"] > 0.5


def test_follow_metrics_of_a_long_run_need_memory_in_proportion_to_the_run():
    # a (T × T × 2) table of differences took 378 MB at 4,000 steps (0.6 GB at 6,000)
    import tracemalloc

    from snakelab.tasks import training_sine

    ev = _fake_evaluation(training_sine(), (0.0, 0.0), t_end=300.0, lag=4.0)     # 6,000 steps
    tracemalloc.start()
    m = follow_metrics(ev)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 100e6 and m["mean_track_distance"] < 0.05


# -- closed loop: a target that stands still from the start ------------------------------------
def test_a_target_standing_still_from_the_start_is_approached_and_waited_for():
    from snakelab.tasks import load_shipped
    from snakelab.tasks.tracking import evaluate_tracking

    net, _ = load_shipped("tracking")
    ev = evaluate_tracking(net, ProfiledPath([[0, 0], [1, 0]], [0.0], [0.0]), steps=300,
                           pace=FollowPace())
    m = follow_metrics(ev)
    assert ev.finished and m["closest"] >= 0.5


@pytest.mark.parametrize("t, xy, w, match", [
    ([0.0, 0.1, 0.05], np.zeros((3, 2)), np.ones(3), "t must increase"),
    ([0.0, 0.05, 0.1], [[0, 0], [np.nan, 0], [0, 0]], np.ones(3), "finite"),
    ([0.0, 0.05, 0.1], np.zeros((3, 2)), [1.0, -1.0, 1.0], "frequency must be ≥ 0")])
def test_gait_averaged_path_refuses_what_no_record_holds(t, xy, w, match):
    # were an empty result, NaN positions and a negative frequency read as 0, silently
    with pytest.raises(ValueError, match=match):
        gait_averaged_path(np.asarray(t), np.asarray(xy, float), np.asarray(w))
    t_ok, p_ok = gait_averaged_path(np.arange(3) * 0.05, np.zeros((3, 2)), [np.nan, 1.0, 1.0])
    assert t_ok.size == p_ok.shape[0]


def test_a_sine_path_keeps_plain_numbers_and_hashes():
    """Found by a probe: SinePath(origin=[1, 2]) kept the list (the frozen path could not be
    hashed) and side=np.int64(-1) stayed numpy."""
    from snakelab.tasks.tracks import SinePath

    p = SinePath(origin=[1, 2], side=np.int64(-1))
    assert p.origin == (1.0, 2.0) and type(p.side) is int and hash(p) == hash(SinePath(
        origin=(1.0, 2.0), side=-1))
