"""The wall-following task of thesis §6.5 (snakelab.tasks.wall_following): short runs only."""

import math

import numpy as np
import pytest

from snakelab.sim2d import EightMaze
from snakelab.tasks.wall_following import (PATHWAY, THESIS_TABLE_6_1, EventRateEncoder,
                                           WallFollowing, WallFollowingParams, balance_weights,
                                           body_width, check_walls, evaluate_wall_following,
                                           train_wall_following, wall_following_baselines,
                                           wall_following_network, wall_reward)


# -- reward (eq. 6.4) ------------------------------------------------------------------------
def test_reward_is_cubic_and_opposite():
    r = wall_reward([-2.0, 0.0, 1.0, 2.0])
    assert r.shape == (4, 2)
    np.testing.assert_allclose(r[:, 1], 0.00025 * np.array([-8.0, 0.0, 1.0, 8.0]))
    np.testing.assert_allclose(r[:, 0], -r[:, 1])
    np.testing.assert_allclose(wall_reward(0.5, 1.0), [-0.125, 0.125])


def test_reward_sign_turns_away_from_the_near_wall():
    # near the left wall (d > 0, left of travel) the right output (turns right) is rewarded
    left, right = wall_reward(2.0)
    assert right > 0 > left
    with pytest.raises(ValueError, match="c_r"):
        wall_reward(1.0, -1.0)


def test_network_is_table_a5():
    net = wall_following_network(0)
    w = np.asarray(net.weights)
    assert w.shape == (40, 2)
    assert np.all((w >= 200.0) & (w <= 201.0))
    s = net.stdp
    assert (s.W_min, s.W_max, s.reward_factor, s.tau_n, s.tau_c) == (-1000.0, 10000.0, 0.00025,
                                                                    200.0, 1000.0)


def test_balance_weights_are_crossed():
    w = balance_weights((5, 8))
    left_cols = np.tile(np.arange(8) < 4, 5)
    assert np.all(w[left_cols, 0] == 0) and np.all(w[left_cols, 1] > 0)   # left half -> right out
    assert np.all(w[~left_cols, 1] == 0) and np.all(w[~left_cols, 0] > 0)
    assert set(wall_following_baselines(0)) == {"hand-wired", "untrained"}


# -- the maze and bad input ------------------------------------------------------------------
def test_signed_distance_sign_and_inner_wall():
    maze = EightMaze()
    x, y, yaw = maze.start_pose(1)
    left = np.array([x - math.sin(yaw), y + math.cos(yaw)])         # 1 m to the left of travel
    assert maze.signed_distance(left) == pytest.approx(1.0)
    # the centre line runs clockwise: the inner wall (smaller loop) is on the right
    _, right_wall = maze.walls()
    area = 0.5 * np.sum(right_wall[:, 0] * np.roll(right_wall[:, 1], -1)
                        - np.roll(right_wall[:, 0], -1) * right_wall[:, 1])
    assert area < 0 and abs(area) < 1065.7                          # inside the centre line


def test_corridor_too_narrow_for_the_snake():
    assert 0.3 < body_width() < 1.5
    with pytest.raises(ValueError, match="width must leave the snake room"):
        WallFollowing(WallFollowingParams(width=0.5))


def test_start_pose_outside_the_corridor():
    maze = EightMaze()
    x, y, yaw = maze.start_pose(1)
    out = (x - 2.6 * math.sin(yaw), y + 2.6 * math.cos(yaw), yaw)
    with pytest.raises(ValueError, match="outside the corridor"):
        WallFollowing(head_pose=out)
    across = (x, y, yaw + math.pi / 2)                               # body through the wall
    with pytest.raises(ValueError, match="module .* of the body"):
        WallFollowing(head_pose=across)


@pytest.mark.parametrize("params, snake", [(dict(segment=2.0, width=1.0), None),
                                           (dict(segment=1.5, width=1.0, thickness=0.05), None),
                                           ({}, 40)])
def test_the_maze_s_own_start_must_hold_the_body(params, snake):
    # a short segment (or a long snake) bends the straight body at the start behind the first
    # corner, through the wall: refused up front, as a head_pose of the caller is
    from snakelab.sim2d import SnakeParams

    kw = {} if snake is None else dict(snake=SnakeParams(n_modules=snake))
    with pytest.raises(ValueError, match=r"start pose in direction \+1 .* module \d+ of the body"):
        WallFollowing(WallFollowingParams(**params), **kw)
    WallFollowing(WallFollowingParams(segment=8.0, width=4.0, turn=math.pi / 5))   # R12's other maze


@pytest.mark.parametrize("bad, match", [(dict(wall_height=0.0), "wall_height"),
                                        (dict(wall_height=-1.0), "wall_height"),
                                        (dict(wall_height=math.nan), "wall_height"),
                                        (dict(direction=0), "direction"),
                                        (dict(width=7.0), "width"),
                                        (dict(reset_distance=3.0), "reset_distance")])
def test_bad_parameters(bad, match):
    with pytest.raises(ValueError, match=match):
        WallFollowingParams(**bad)


def test_walls_that_cross_are_refused():
    square = np.array([[0, 0], [4, 0], [4, 4], [0, 4]], float)
    check_walls(square * 2 - 1, square)                               # nested: a corridor
    with pytest.raises(ValueError, match="intersect"):
        check_walls(square, square + 1.0)
    bow = np.array([[0, 0], [4, 4], [4, 0], [0, 4]], float)
    with pytest.raises(ValueError, match="right wall crosses itself"):
        check_walls(square * 3 - 4, bow)
    check_walls(*EightMaze().walls())


# -- the loop ---------------------------------------------------------------------------------
def test_event_encoder_is_8x5_of_the_top_80_rows():
    enc = EventRateEncoder()
    ev = np.zeros((128, 128), np.int8)
    ev[80:, :] = 1                                                   # cropped away
    assert np.all(enc.encode({"events": ev}) == 0)
    ev[:16, :16] = -1                                                # top-left block, OFF events
    r = enc.encode({"events": ev})
    assert r.shape == (40,) and r[0] > 0 and np.all(r[1:] == 0)


def test_short_training_alternates_and_records():
    tr = train_wall_following(60, 0, params=WallFollowingParams(max_steps=30),
                              weights_every=10)
    assert tr.steps == 60
    assert [e["direction"] for e in tr.episodes] == [1, -1]
    assert [e["termination"] for e in tr.episodes] == ["step limit", None]
    assert tr.weights.shape[1:] == (40, 2) and tr.weight_steps[-1] == 60
    assert all(e["laps"] > 0 for e in tr.episodes)                   # it moves forward


def test_untrained_leaves_at_the_first_turn_and_row():
    ev = evaluate_wall_following(wall_following_baselines(0)["untrained"], 2.0, -1,
                                 params=WallFollowingParams(max_steps=700))
    assert ev.termination == "left the corridor" and not ev.finished
    assert 0.02 < ev.laps < 0.1
    row = ev.row()
    assert set(row) == {"mean", "error", "length", "finished"}
    assert row["mean"] == pytest.approx(ev.mean)                    # direction −1: inner on the left
    assert ev.record.sensors["distance"].shape == (ev.steps,)
    assert sorted(THESIS_TABLE_6_1) == [0.5, 1.0, 1.5, 2.0, 2.5, 3.0]


def test_the_pathway_is_named_as_the_task():
    assert PATHWAY == "wall-following"


@pytest.mark.parametrize("direction", [1, -1])
def test_hand_wired_takes_the_first_turn(direction):
    # the sign chain (events → crossed weights → decoder → bias) turns the snake away from a
    # near wall: in the textured scene, whose near walls fill their half of the image with
    # events, the balance controller passes the first corner, where the untrained one leaves
    # (on the fixed scale it was sized for)
    from snakelab.coding import DVSEncoderParams
    from snakelab.tasks.wall_following import wall_following_dvs

    ev = evaluate_wall_following(wall_following_baselines(0)["hand-wired"], 2.0, direction,
                                 params=WallFollowingParams(max_steps=700,
                                                            dvs=wall_following_dvs(plain=False)),
                                 encoder=EventRateEncoder(DVSEncoderParams(normalise="fixed")))
    assert ev.termination == "step limit" and ev.laps > 0.08
    assert ev.error < 0.6


def test_evaluation_is_reproducible_and_leaves_the_network_alone():
    net = wall_following_network(5)
    before = np.array(net.weights)
    p = WallFollowingParams(max_steps=40)
    a = evaluate_wall_following(net, 1.0, 1, seed=2, params=p)
    b = evaluate_wall_following(net, 1.0, 1, seed=2, params=p)
    np.testing.assert_array_equal(a.record.sensors["distance"], b.record.sensors["distance"])
    np.testing.assert_array_equal(net.weights, before)
    assert a.termination == "step limit" and a.wall_height == 1.0


def test_a_training_is_summarised_with_its_laps():
    from snakelab.tasks.wall_following.entry import summarize

    extra, line = summarize(train_wall_following(40, 2))
    assert "40 steps in 1 episode" in line
    assert extra["steps"] == 40 and extra["episodes"] == 1
    assert extra["terminations"] == {"budget": 1}
    assert extra["laps_finished"] == {"+1": 0, "-1": 0}


def test_shipped_network_loads_and_is_exported():
    import snakelab.tasks as tasks

    for name in ("WallFollowing", "WallFollowingParams", "train_wall_following",
                 "evaluate_wall_following", "wall_following_dvs", "track_length"):
        assert name in tasks.__all__ and hasattr(tasks, name)
    net, meta = tasks.load_shipped("wall-following")
    assert np.asarray(net.weights).shape == (40, 2) and not net.plastic
    assert meta["task"] in ("wall-following", "wall following") and meta["steps"] == 30_000
    assert "snakelab train wall-following" in meta["command"]
    # trained: no longer the U(200, 201) start
    assert np.ptp(np.asarray(net.weights)) > 100


def test_evaluation_takes_the_wall_height_and_direction_of_its_params():
    from snakelab.tasks.wall_following import WallFollowingParams

    net = wall_following_baselines(0)["untrained"]
    p = WallFollowingParams(wall_height=0.7, direction=-1, max_steps=5)
    ev = evaluate_wall_following(net, params=p)
    assert ev.wall_height == 0.7 and ev.direction == -1
    ev = evaluate_wall_following(net, 1.5, 1, params=p)        # arguments replace them
    assert ev.wall_height == 1.5 and ev.direction == 1


def test_a_bad_width_is_blamed_on_the_width_with_its_reasons():
    from snakelab.tasks.wall_following import WallFollowingParams

    with pytest.raises(ValueError, match=r"width must be in \[0\.4, 6\.66667\] m: at least 4 × "
                                         r"the thickness \(0\.1 m\).* got 0\.3"):
        WallFollowingParams(width=0.3)
    with pytest.raises(ValueError, match=r"width must be in \[0\.4, 1\.33333\] m.*segment \(2 m\)"):
        WallFollowingParams(segment=2.0)
    with pytest.raises(ValueError, match="thickness must be in"):
        WallFollowingParams(thickness=0.0)
    assert WallFollowingParams(width=0.4).width == 0.4


@pytest.mark.parametrize("turn", [math.pi / 2, math.pi / 3])
def test_turns_whose_maze_walls_always_cross_are_refused(turn):
    """Found by trying unseen cases: 90° and 60° are 180°/k, as WallFollowingParams' docstring
    allowed, but the walls crossed at any width (at 90° the centre line runs over itself, at
    60° its halves touch); WallFollowing failed later with 'the corridor is too wide'."""
    from snakelab.tasks.wall_following import WallFollowingParams

    for width in (5.0, 1.0, 0.5):
        with pytest.raises(ValueError, match=r"wall crosses itself .*turn=(90|60)°\): at 90° "
                                             r".* k ≥ 4"):
            WallFollowingParams(turn=turn, width=width)



def test_balance_weights_checks_the_grid():
    """grid=(5,) was an IndexError."""
    from snakelab.tasks.wall_following import balance_weights

    with pytest.raises(ValueError, match="grid must be a pair"):
        balance_weights(grid=(5,))
    assert balance_weights().shape == (40, 2)


def test_direction_must_be_a_whole_number_and_turn_may_be_a_float32():
    # direction=1.0 was taken and broke repr; a float32 45° was "not 180°/k"; turn = π/10⁶
    # ran out of memory in the walls' check
    import numpy as np

    for bad in (1.0, True):
        with pytest.raises(ValueError, match="direction must be the whole number"):
            WallFollowingParams(direction=bad)
    assert WallFollowingParams(direction=np.int64(-1)).direction == -1
    assert EightMaze(turn=np.float32(math.pi / 4)).turn == math.pi / 4
    WallFollowingParams(turn=np.float32(math.pi / 5))
    with pytest.raises(ValueError, match=r"turn must be in \[0.0174533, π/2\] rad"):
        WallFollowingParams(turn=math.pi / 1e6)


def test_odd_arguments_of_the_maze_and_the_task_get_clear_errors():
    # were an AttributeError (gait=3), a direction True taken as +1, a wall_height of 10⁶
    # refused as "height", a signed='no' taken as True
    from snakelab.coding import EventAccumulator
    from snakelab.sim2d import eight_maze

    with pytest.raises(TypeError, match="gait must be a SlitheringParams"):
        WallFollowing(gait=3)
    for f in (lambda: EightMaze().progress((0.0, 0.0), True), lambda: EightMaze().start_pose(True)):
        with pytest.raises(ValueError, match="direction must be"):
            f()
    with pytest.raises(ValueError, match=r"wall_height must be in \(0, 100\] m"):
        eight_maze(wall_height=1e6)
    with pytest.raises(TypeError, match="signed must be a bool"):
        EventAccumulator(signed="no")
