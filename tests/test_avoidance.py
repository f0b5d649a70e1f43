"""Tracking with obstacle avoidance (thesis §6.4): Algorithms 2–3, the coward wiring, the task."""

import math

import numpy as np
import pytest

from snakelab.sim2d import World
from snakelab.tasks import Command
from snakelab.tasks.avoidance import (AvoidanceParams, CowardNetwork, ObstacleSelection,
                                      TrackingFirst, TrackingWithAvoidance, avoidance_network,
                                      avoidance_stack, check_scene, choose_angle, coward_mask,
                                      evaluate_avoidance, hand_wired_network, heading_error,
                                      make_selection, obstacle_reward, train_avoidance)
from snakelab.tasks.scenes import obstacle_training, two_rooms
from snakelab.tasks.tracking import tracking_network
from snakelab.tasks.tracks import PolylinePath


# -- Algorithm 2 ------------------------------------------------------------------------------
@pytest.mark.parametrize("termination, detected, expected", [
    ("collision", (True, False), (1.0, 0.0)),
    ("collision", (False, True), (0.0, 1.0)),
    ("collision", (True, True), (1.0, 1.0)),
    ("target lost", (False, True), (0.0, -1.0)),
    ("target lost", (True, True), (-1.0, -1.0)),
    ("collision", (False, False), (0.0, 0.0)),        # no obstacle seen: nobody is rewarded
    ("target lost", (False, False), (0.0, 0.0)),
    ("step limit", (True, True), (0.0, 0.0)),
    (None, (True, True), (0.0, 0.0)),                 # not ended: no reward
])
def test_obstacle_reward_every_branch(termination, detected, expected):
    assert obstacle_reward(termination, detected).tolist() == list(expected)


def test_obstacle_reward_bad_shape():
    with pytest.raises(ValueError, match="detected"):
        obstacle_reward("collision", (True, False, True))


# -- Algorithm 3 ------------------------------------------------------------------------------
@pytest.mark.parametrize("alpha, beta, detected, expected", [
    (0.3, -0.1, False, "tracking"),       # no obstacle: tracking whatever the angles
    (0.0, 0.5, False, "tracking"),
    (-0.3, -0.1, True, "tracking"),       # same sign, tracking turns away further: edge case
    (0.3, 0.1, True, "tracking"),
    (0.1, 0.3, True, "avoidance"),        # same sign, avoidance larger
    (0.3, -0.1, True, "avoidance"),       # opposite signs: avoidance, however large tracking is
    (-0.5, 0.1, True, "avoidance"),
    (0.2, 0.2, True, "avoidance"),        # equal magnitude and sign: not larger -> avoidance
    (0.3, 0.0, True, "avoidance"),        # avoidance straight: signs differ -> avoidance
    (0.0, 0.0, True, "avoidance"),
])
def test_choose_angle_every_branch(alpha, beta, detected, expected):
    assert choose_angle(alpha, beta, detected) == expected


def test_obstacle_selection_stage():
    sel = ObstacleSelection()
    cmds = {"tracking": Command(bias=0.3), "avoidance": Command(bias=-0.1)}
    assert sel.select(cmds, {"obstacle": False}) == "tracking"
    assert sel.select(cmds, {"obstacle": True}) == "avoidance"
    assert sel.select({"tracking": Command(bias=-0.3), "avoidance": Command(bias=-0.1)},
                      {"obstacle": True}) == "tracking"
    with pytest.raises(ValueError, match="'avoidance'"):
        sel.select({"tracking": Command(bias=0.1)}, {"obstacle": True})
    with pytest.raises(ValueError, match="'obstacle'"):
        sel.select(cmds, {})
    assert TrackingFirst().select(cmds, {"obstacle": True}) == "tracking"


def test_make_selection_names():
    assert isinstance(make_selection("algorithm 3"), ObstacleSelection)
    assert isinstance(make_selection("tracking"), TrackingFirst)
    with pytest.raises(ValueError, match="selection must be one of"):
        make_selection("coward")
    with pytest.raises(TypeError, match="selection"):
        make_selection(3)


# -- the coward wiring --------------------------------------------------------------------------
def test_coward_mask_opposite_sides():
    m = coward_mask()
    assert m.tolist() == [[False, True], [False, True], [False, False], [True, False], [True, False]]
    with pytest.raises(ValueError, match="both sides"):
        coward_mask(5, left=(0, 1), right=(1, 3))


@pytest.mark.slow
def test_forbidden_weights_stay_zero_through_training():
    net = avoidance_network(seed=3)
    w0 = net.weights
    m = coward_mask()
    assert np.all(w0[~m] == 0) and np.all((w0[m] >= 500) & (w0[m] <= 501))
    rng = np.random.default_rng(0)
    for k in range(200):
        x = rng.uniform(0, 1, 5)
        net.step(x, rng.choice([-1.0, 0.0, 1.0], 2) if k % 10 == 0 else None)
    net.deliver([1.0, 1.0])
    w = net.weights
    assert np.all(w[~m] == 0)
    assert not np.allclose(w[m], w0[m])                 # the allowed ones did learn
    assert np.all((w >= 0) & (w <= 3000))
    with pytest.raises(ValueError, match="forbids"):
        net.weights = np.ones((5, 2))
    with pytest.raises(ValueError, match="w_init"):
        CowardNetwork(w_init=np.ones((5, 2)))


def test_collision_reward_strengthens_the_side_that_saw_the_obstacle():
    net = avoidance_network(seed=0)
    x = np.array([0.8, 0.8, 0.0, 0.0, 0.0])             # an obstacle close on the left
    for _ in range(20):
        net.step(x, np.zeros(2))
    w0 = net.weights
    net.deliver(obstacle_reward("collision", (False, True)))
    dw = net.weights - w0
    assert np.all(dw[[0, 1], 1] > 0)                    # left sensors -> right output grew
    assert np.all(dw[:, 0] == 0)


def test_terminal_dopamine_is_an_episode_of_rewards():
    from snakelab.tasks.avoidance import terminal_dopamine

    r = np.array([1.0, -1.0])
    assert np.array_equal(terminal_dopamine(r, 480), [480.0, -480.0])
    assert np.array_equal(terminal_dopamine(r, 480, "step"), r)
    assert np.array_equal(terminal_dopamine(np.zeros(2), 480), [0.0, 0.0])
    with pytest.raises(ValueError, match="mode"):
        terminal_dopamine(r, 10, "held")
    with pytest.raises(ValueError, match="steps"):
        terminal_dopamine(r, -1)
    with pytest.raises(ValueError, match="terminal_dopamine"):
        AvoidanceParams(terminal_dopamine="burst")


def test_a_terminal_reward_moves_the_weights_by_what_an_episode_of_rewards_would():
    """One step's dopamine (λ·r, Table A.4's λ = 0.0015) moves a weight by a few pA at most, even
    after 2 s with an obstacle close by; the episode's dopamine (λ·r·T) by T times as much,
    hundreds of pA for an episode of 480 steps."""
    from snakelab.tasks.avoidance import terminal_dopamine

    moved = {}
    for mode in ("step", "episode"):
        net = avoidance_network(seed=0)
        x = np.array([0.8, 0.8, 0.0, 0.0, 0.0])          # an obstacle close on the left
        for _ in range(40):
            net.step(x, np.zeros(2))
        w0 = net.weights
        net.deliver(terminal_dopamine(obstacle_reward("collision", (False, True)), 480, mode))
        moved[mode] = net.weights - w0
    assert 0 < moved["step"][0, 1] < 5.0
    assert moved["episode"][0, 1] > 100.0
    assert np.all(moved["episode"][:, 0] == 0)           # the other output: no reward
    ratio = moved["episode"][[0, 1], 1] / moved["step"][[0, 1], 1]
    assert np.allclose(ratio, 480, rtol=0.05)            # within the clip: linear in the reward


def test_obstacle_on_the_right_drives_the_left_output():
    net = hand_wired_network()
    counts = np.sum([net.step([0, 0, 0, 0.7, 0.7]) for _ in range(10)], axis=0)
    assert counts[0] > 3 * max(counts[1], 1)


# -- scenes and bad input ---------------------------------------------------------------------
def test_builtin_scenes_pass_the_check():
    for w in (obstacle_training(), obstacle_training(mirrored=True), two_rooms()):
        check_scene(w, w.extras["start_pose"])


def test_obstacle_on_the_start_pose_is_refused():
    def scene():
        w = obstacle_training()
        w.add_cylinder((-2.0, 0.0), 0.3)                # on the body behind the head
        return w
    with pytest.raises(ValueError, match="start_pose .* body into cylinder"):
        TrackingWithAvoidance([scene])


def test_obstacle_on_the_target_path_is_refused():
    def scene():
        w = World(name="blocked")
        w.add_box((4.0, 0.0), (0.5, 0.5))
        w.set_target(PolylinePath([(0.0, 0.0), (8.0, 0.0)]))
        w.extras["start_pose"] = (-1.0, 0.0, 0.0)
        return w
    with pytest.raises(ValueError, match=r"target.s path runs into box 0 .* t = 11\.7 s"):
        TrackingWithAvoidance(scene)


@pytest.mark.parametrize("field, value", [("sensor_range", 0.0), ("sensor_range", -1.0),
                                          ("min_range", -0.1), ("min_range", 1.0)])
def test_bad_sensor_ranges(field, value):
    with pytest.raises(ValueError, match=field):
        AvoidanceParams(**{field: value})


def test_heading_error():
    assert heading_error((0, 0, 0), (1, 0)) == 0
    assert heading_error((0, 0, 0), (0, 1)) == pytest.approx(math.pi / 2)
    assert heading_error((0, 0, math.pi / 2), (0, -1)) == pytest.approx(math.pi)


# -- the task -----------------------------------------------------------------------------------
@pytest.mark.slow
def test_training_is_balanced_and_keeps_the_wiring():
    tr = train_avoidance(500, seed=1, params=AvoidanceParams(max_steps=100))
    assert [e["scene"] for e in tr.episodes] == [0, 1, 2, 3, 0]   # the two pairs in turn
    assert len(tr.steps_per_scene) == 4
    assert tr.steps_per_scene.max() - tr.steps_per_scene.min() <= 101
    # the steps taken in each scene: an episode's last observation, which ends it, is no step
    taken = np.bincount([e["scene"] for e in tr.episodes], [e["steps"] for e in tr.episodes], 4)
    assert tr.steps_per_scene.tolist() == taken.astype(int).tolist() == [200, 100, 100, 100]
    assert np.all(tr.weights[:, ~coward_mask()] == 0)


def test_evaluation_records_selection_and_collisions():
    # a wall the target passes 0.45 m from, on the snake's left: it comes into range
    def scene():
        w = World(name="wall")
        w.add_wall([(2.0, 0.45), (12.0, 0.45)])
        w.set_target(PolylinePath([(0.0, 0.0), (12.0, 0.0)]))
        w.extras["start_pose"] = (-1.0, 0.0, 0.0)
        return w
    ev = evaluate_avoidance(avoidance_network=hand_wired_network(), scene=scene)
    rec = ev.record
    assert rec.selected.shape == rec.t.shape
    assert set(rec.selected) <= {"tracking", "avoidance"}
    assert "avoidance" in set(rec.selected)
    sees = rec.sensors["obstacle"].astype(bool)
    assert np.all(rec.selected[~sees] == "tracking")   # without obstacles, tracking steers
    assert ev.collisions == rec.metrics["collisions"] >= 0
    assert ev.heading_error.shape == rec.t.shape
    assert ev.histogram[0].sum() == np.sum(ev.heading_error <= math.pi / 2)


def test_collisions_come_from_the_physics():
    # the target turns left round a box 0.6 m inside the corner; the tracking snake, 3 m behind
    # it, cuts the corner and runs into the box with its head
    def scene():
        w = World(name="corner")
        w.add_box((3.0, 1.0), (0.8, 0.8))
        w.set_target(PolylinePath([(0.0, 0.0), (4.0, 0.0), (4.0, 6.0)]))
        w.extras["start_pose"] = (-1.0, 0.0, 0.0)
        return w
    from snakelab.tasks import Environment, load_shipped
    task = TrackingWithAvoidance(scene, AvoidanceParams(max_steps=600))
    rec = Environment(task, avoidance_stack(load_shipped("tracking")[0], None),
                      seed=0).run(steps=600)
    assert rec.termination == "collision"
    assert rec.metrics["collisions"] == 1
    t, module, oid, x, y = rec.metrics["collision_events"][0]
    assert oid == 0 and 0 <= module < 9 and 2.5 < x < 3.5 and 0.4 < y < 1.5
    assert rec.metrics["terminal_reward"].tolist() == [0.0, 1.0]   # the left sensors saw the box


# -- saved networks -----------------------------------------------------------------------------
def test_saved_avoidance_network_keeps_its_mask_and_input_neurons_and_refuses_damage(tmp_path):
    """What the coward kind adds to the registry's round trip (tests/test_registry.py): the
    mask, the input neurons, a trained 0 that stays 0, and the damages only a masked file has."""
    import json

    from snakelab.tasks import load_network, save_network
    from snakelab.snn import load_trained

    net = avoidance_network(3)
    net.weights = np.where(coward_mask(), [[0.0, 700.0]] * 5, 0.0)    # a trained 0 stays a 0
    path = tmp_path / "avoid.npz"
    save_network("avoidance", path, net, seed=3, command="snakelab train avoidance --seed 3",
                 extra={"steps": 0, "terminations": {"collision": 1}})
    back, meta = load_network("avoidance", path)
    assert isinstance(back, CowardNetwork) and not back.plastic
    np.testing.assert_array_equal(back.weights, net.weights)
    np.testing.assert_array_equal(back.mask, net.mask)
    assert back.stdp == net.stdp and back.encoder.params == net.encoder.params
    assert meta["kind"] == "coward" and meta["terminations"] == {"collision": 1}
    with pytest.raises(ValueError, match="kind 'coward'.*not 'rstdp'"):
        load_trained(path, task="avoidance", kind="rstdp")

    def rewrite(name, **change):
        with np.load(path) as f:
            arrays = dict(f)
        meta = json.loads(str(arrays["meta"]))
        for k in change.pop("drop", ()):
            meta.pop(k)
        meta.update(change.pop("meta", {}))
        arrays.update(change, meta=np.array(json.dumps(meta)))
        out = tmp_path / name
        np.savez(out, **arrays)
        return out

    with pytest.raises(ValueError, match="damaged: a mask of shape"):
        load_network("avoidance", rewrite("m.npz", mask=np.ones((5, 3), dtype=bool)))
    with pytest.raises(ValueError, match="damaged: .*w_init must be 0 where the mask forbids"):
        load_network("avoidance", rewrite("f.npz", weights=np.full((5, 2), 600.0)))
    with np.load(path) as f:
        np.savez(tmp_path / "nomask.npz", meta=f["meta"], weights=f["weights"])
    with pytest.raises(ValueError, match="needs a connection mask"):
        load_network("avoidance", tmp_path / "nomask.npz")
    # a file of the format before files named their kind (the shipped one's) loads as coward
    old = rewrite("old.npz", drop=("kind",))
    assert isinstance(load_network("avoidance", old)[0], CowardNetwork)


def test_shipped_pair_loads_frozen_and_says_how_it_was_made():
    from snakelab.tasks import load_shipped, shipped_pair

    tracking, avoid = shipped_pair()
    assert not tracking.plastic and not avoid.plastic
    np.testing.assert_array_equal(tracking.weights, load_shipped("tracking")[0].weights)
    assert np.all(avoid.weights[~coward_mask()] == 0)
    _, meta = load_shipped("avoidance")
    assert meta["command"] == ("snakelab train avoidance --steps 20000 --seed 0 "
                               "--out data/avoidance_network.npz --no-progress")
    assert meta["steps"] == 20_000 and meta["seed"] == 0
    assert sum(meta["terminations"].values()) == meta["episodes"]
    assert max(meta["steps_per_scene"]) - min(meta["steps_per_scene"]) < 0.1 * meta["steps"]
    assert meta["scenes"] == ["obstacle training", "obstacle training (mirrored)",
                              "door training", "door training (mirrored)"]
    assert meta["terminal_dopamine"] == "episode"
    t2, a2 = shipped_pair(plastic=True, seed=1)
    assert t2.plastic and a2.plastic


def test_a_training_is_summarised_with_its_scenes_and_its_frozen_tracker():
    """What ``snakelab train avoidance`` saves beside the weights (the command itself is
    checked for every task in tests/test_registry.py)."""
    from snakelab.tasks.avoidance.entry import summarize

    tr = train_avoidance(60, seed=4)
    extra, line = summarize(tr)
    assert "60 steps in 1 episode" in line
    assert extra["steps"] == 60 and extra["episodes"] == 1
    assert extra["terminations"] == {"budget": 1}
    assert extra["tracking_network"]["file"] == "tracking_network.npz"
    assert extra["tracking_network"]["frozen"] is True
    assert len(extra["scenes"]) == len(extra["steps_per_scene"]) == 4


def test_train_help_has_no_double_backticks(capsys):
    from snakelab.cli import main

    with pytest.raises(SystemExit):
        main(["train", "--help"])
    text = capsys.readouterr().out
    assert "avoidance" in text and "tracking" in text and "``" not in text


def test_training_environment_is_what_train_avoidance_runs():
    from snakelab.tasks import train
    from snakelab.tasks.avoidance import training_environment

    env, net = training_environment(2, params=AvoidanceParams(max_steps=50))
    weights = []
    records = train(env, 120, after_episode=lambda rec: weights.append(net.weights))
    tr = train_avoidance(120, seed=2, params=AvoidanceParams(max_steps=50))
    assert [w.tolist() for w in weights] == tr.weights[1:].tolist()
    assert [(r.steps, r.termination) for r in records] == \
        [(e["steps"], e["termination"]) for e in tr.episodes]


# -- the selection's threshold (margin) ------------------------------------------------------------
@pytest.mark.parametrize("alpha, beta, margin, expected", [
    (0.3, 0.1, 0.0, "tracking"),          # margin 0: Algorithm 3 as stated
    (0.3, 0.1, 0.1, "tracking"),          # 0.3 > 0.1 + 0.1
    (0.3, 0.1, 0.2, "avoidance"),         # 0.3 = 0.1 + 0.2: not larger by more than the margin
    (0.3, 0.1, 0.5, "avoidance"),
    (-0.6, -0.1, 0.4, "tracking"),        # same sign to the right, far enough
    (0.9, -0.1, 0.0, "avoidance"),        # opposite signs: avoidance whatever the margin
    (0.9, -0.1, 0.5, "avoidance"),
])
def test_choose_angle_margin(alpha, beta, margin, expected):
    assert choose_angle(alpha, beta, True, margin=margin) == expected
    assert choose_angle(alpha, beta, False, margin=margin) == "tracking"


@pytest.mark.parametrize("alpha, beta, detected", [
    (a, b, d) for a in (-0.4, -0.1, 0.0, 0.1, 0.4) for b in (-0.3, 0.0, 0.1, 0.3)
    for d in (False, True)])
def test_margin_zero_is_algorithm_3(alpha, beta, detected):
    assert choose_angle(alpha, beta, detected, margin=0.0) == choose_angle(alpha, beta, detected)
    cmds = {"tracking": Command(bias=alpha), "avoidance": Command(bias=beta)}
    obs = {"obstacle": detected}
    assert ObstacleSelection(margin=0.0).select(cmds, obs) == ObstacleSelection().select(cmds, obs)


@pytest.mark.parametrize("margin", [-0.01, -1.0, math.inf, math.nan])
def test_bad_margin_is_refused(margin):
    with pytest.raises(ValueError, match="margin"):
        choose_angle(0.3, 0.1, True, margin=margin)
    with pytest.raises(ValueError, match="margin"):
        ObstacleSelection(margin=margin)
    with pytest.raises(ValueError, match="margin"):
        make_selection("algorithm 3", margin=margin)


def test_margin_reaches_the_selection_stage():
    sel = make_selection("algorithm 3", margin=0.25)
    assert isinstance(sel, ObstacleSelection) and sel.margin == 0.25
    cmds = {"tracking": Command(bias=0.3), "avoidance": Command(bias=0.1)}
    assert sel.select(cmds, {"obstacle": True}) == "avoidance"
    assert make_selection("algorithm 3").margin == 0.0
    with pytest.raises(ValueError, match="'algorithm 3' selection only"):
        make_selection("tracking", margin=0.1)
    with pytest.raises(ValueError, match="'algorithm 3' selection only"):
        make_selection(ObstacleSelection(), margin=0.1)
    assert isinstance(make_selection("tracking", margin=0.0), TrackingFirst)
    stack = avoidance_stack(tracking_network(0), hand_wired_network(), margin=0.25)
    assert stack.selection.margin == 0.25


def test_a_larger_margin_lets_avoidance_steer_at_least_as_often():
    def scene():
        w = World(name="wall")
        w.add_wall([(2.0, 0.45), (12.0, 0.45)])
        w.set_target(PolylinePath([(0.0, 0.0), (6.0, 0.0)]))
        w.extras["start_pose"] = (-1.0, 0.0, 0.0)
        return w
    runs = [evaluate_avoidance(avoidance_network=hand_wired_network(), scene=scene, margin=m)
            for m in (0.0, 10.0)]
    assert runs[1].record.selected.shape == runs[1].record.t.shape
    sees = runs[1].record.sensors["obstacle"].astype(bool)
    # with a huge margin the avoidance command steers whenever an obstacle is seen
    assert np.all(runs[1].record.selected[sees] == "avoidance")
    assert np.all(runs[1].record.selected[~sees] == "tracking")


def test_evaluation_is_the_same_for_the_same_seed_whatever_ran_before():
    from snakelab.tasks import load_shipped

    tracker = load_shipped("tracking", seed=0)[0]
    scene = lambda: obstacle_training()                          # noqa: E731
    net = hand_wired_network()
    runs = [evaluate_avoidance(tracker, net, scene=scene, seed=3) for _ in range(2)]
    assert np.array_equal(runs[0].record.head_pose, runs[1].record.head_pose)
    assert runs[0].mean_heading_error == runs[1].mean_heading_error


def test_training_is_the_same_for_the_same_seed_whatever_the_tracker_did_before():
    from snakelab.tasks import load_shipped

    tracker = load_shipped("tracking", seed=0)[0]
    params = AvoidanceParams(max_steps=200)
    runs = [train_avoidance(300, seed=1, tracking_network=tracker, params=params)
            for _ in range(2)]
    assert runs[0].episodes == runs[1].episodes
    assert np.array_equal(runs[0].weights, runs[1].weights)


# -- the selection's hold (a reading measured for issue 22) ----------------------------------------
def test_hold_keeps_the_avoidance_command_in_control_while_an_obstacle_is_seen():
    follow = {"tracking": Command(bias=-0.3), "avoidance": Command(bias=-0.1)}  # tracking wins
    evade = {"tracking": Command(bias=0.3), "avoidance": Command(bias=-0.1)}   # avoidance wins
    seen, clear = {"obstacle": True}, {"obstacle": False}
    sel = ObstacleSelection(hold=2)
    assert sel.select(follow, seen) == "tracking"
    assert sel.select(evade, seen) == "avoidance"              # taken: held two more steps
    assert [sel.select(follow, seen) for _ in range(3)] == ["avoidance", "avoidance", "tracking"]
    sel.select(evade, seen)
    assert sel.select(follow, clear) == "tracking"              # no obstacle: the hold ends
    assert sel.select(follow, seen) == "tracking"
    sel.select(evade, seen)
    sel.reset()                                                 # a new episode: no hold
    assert sel.select(follow, seen) == "tracking"


def test_hold_zero_is_algorithm_3():
    rng = np.random.default_rng(0)
    a, b = ObstacleSelection(), ObstacleSelection(hold=0)
    for _ in range(200):
        cmds = {"tracking": Command(bias=float(rng.normal())),
                "avoidance": Command(bias=float(rng.normal()))}
        obs = {"obstacle": bool(rng.random() < 0.7)}
        assert a.select(cmds, obs) == b.select(cmds, obs) == ("avoidance" if choose_angle(
            cmds["tracking"].bias, cmds["avoidance"].bias, obs["obstacle"]) == "avoidance"
            else "tracking")


@pytest.mark.parametrize("hold, error", [(-1, ValueError), (1.5, TypeError), (True, TypeError),
                                         ("20", TypeError)])
def test_bad_hold_is_refused(hold, error):
    with pytest.raises(error, match="hold"):
        ObstacleSelection(hold=hold)
    with pytest.raises(error, match="hold"):
        make_selection("algorithm 3", hold=hold)


def test_hold_reaches_the_selection_stage_and_the_training():
    sel = make_selection("algorithm 3", hold=20)
    assert isinstance(sel, ObstacleSelection) and sel.hold == 20 and "hold=20" in repr(sel)
    assert make_selection("algorithm 3").hold == 0
    with pytest.raises(ValueError, match="hold applies"):
        make_selection("tracking", hold=3)
    from snakelab.tasks.avoidance import training_environment

    env, _ = training_environment(0, tracking_network=tracking_network(0),
                                  selection=ObstacleSelection(hold=20),
                                  scenes=[lambda: obstacle_training()])
    assert env.stack.selection.hold == 20
    with pytest.raises(ValueError, match="selection must be one of"):
        training_environment(0, tracking_network=tracking_network(0), selection="coward")


# -- the corridor pair (a training scene measured for issue 22) ------------------------------------
def test_training_scenes_with_the_corridor_pair():
    from snakelab.tasks.avoidance import training_scenes

    base, more = training_scenes(), training_scenes(corridor=True)
    assert len(base) == 4 and len(more) == 6
    assert [s().name for s in more[4:]] == ["corridor training", "corridor training (mirrored)"]
    assert [s().name for s in more[:4]] == [s().name for s in base]
    task = TrackingWithAvoidance(more)                   # every scene passes check_scene
    assert len(task.steps_per_scene) == 6
    for bad in (1, "yes", None):
        with pytest.raises(TypeError, match="corridor"):
            training_scenes(corridor=bad)


# -- the dopamine of the steps an output saw an obstacle (a reading measured for issue 22) ---------
def test_terminal_dopamine_seen_counts_each_outputs_steps():
    from snakelab.tasks.avoidance import terminal_dopamine

    r = np.array([1.0, -1.0])
    assert np.array_equal(terminal_dopamine(r, 480, "seen", seen=[30, 120]), [30.0, -120.0])
    assert np.array_equal(terminal_dopamine(r, 480, "seen", seen=np.array([0, 480])), [0.0, -480.0])
    assert np.array_equal(terminal_dopamine(r, 480, "episode", seen=[1, 2]), [480.0, -480.0])
    assert AvoidanceParams(terminal_dopamine="seen").terminal_dopamine == "seen"


@pytest.mark.parametrize("seen", [None, [1], [1.5, 2], [-1, 3], [10, 481], "ab"])
def test_terminal_dopamine_seen_bad_input(seen):
    from snakelab.tasks.avoidance import terminal_dopamine

    with pytest.raises(ValueError, match="seen"):
        terminal_dopamine(np.ones(2), 480, "seen", seen=seen)


def test_an_episode_delivers_the_dopamine_of_its_seen_steps():
    """A training episode in the obstacle scene: the task hands each output r·S, S the control
    steps (of those acted on) its inputs saw an obstacle."""
    from snakelab.tasks.record import RecordOptions
    from snakelab.tasks.runner import Environment

    task = TrackingWithAvoidance([lambda: obstacle_training()],
                                 AvoidanceParams(terminal_dopamine="seen"))
    from snakelab.tasks import registry

    tracker = registry.load_shipped("tracking", seed=0)[0]       # alone, it hits the obstacle
    env = Environment(task, avoidance_stack(tracker, hand_wired_network(), selection="tracking",
                                            learn_avoidance=False),
                      record=RecordOptions(sensors=("obstacle_sides",)), seed=0)
    rec = env.run(steps=10**6)
    sides = rec.sensors["obstacle_sides"].astype(int)
    assert len(sides) == rec.steps and rec.termination in ("collision", "target lost")
    r = task.terminal_reward(rec.termination)
    assert np.any(r)
    assert np.array_equal(task.episode_rewards(rec)["avoidance"], r * sides.sum(axis=0))


# -- when a lost target earns the −1 (readings measured for issue 22) ---------------------------
def _lost_task(credit, steps=100, lost=20):
    """A task of the obstacle scene, mid-episode: ``steps`` control steps begun, the target out
    of view for the last ``lost`` of them, last seen right of centre, both sides' sensors
    seeing an obstacle at the end."""
    from snakelab.tasks.avoidance.task import AvoidanceParams as P

    task = TrackingWithAvoidance([lambda: obstacle_training()], P(loss_credit=credit))
    task.initialize_episode(np.random.default_rng(0))
    task._steps = steps
    task._seen[:] = steps - 1
    task.teacher.d_last, task.teacher.lost = 0.4, lost
    return task


def _control(task, step, selected, beta, alpha=0.0):
    from snakelab.tasks.stack import StepResult

    task._steps = step + 1
    task.after_control(None, {}, StepResult(commands={"tracking": Command(bias=alpha),
                                                      "avoidance": Command(bias=beta)},
                                            selected=selected))


def test_loss_credit_printed_always_gives_the_minus_one():
    task = _lost_task("printed")
    assert np.array_equal(task.terminal_reward("target lost"), [-1.0, -1.0])


def test_loss_credit_avoiding_needs_the_avoidance_command_turning_away():
    # the target was last seen right (d > 0): turning away is a left turn, bias > 0
    task = _lost_task("avoiding")
    assert np.array_equal(task.terminal_reward("target lost"), [0.0, 0.0])   # never steered
    assert np.array_equal(task.terminal_reward("collision"), [1.0, 1.0])     # unchanged
    _control(task, 70, "avoidance", -0.1)              # towards the target's side: no credit
    _control(task, 72, "tracking", +0.1)               # the tracking command steered
    task._steps = 100
    assert np.array_equal(task.terminal_reward("target lost"), [0.0, 0.0])
    _control(task, 75, "avoidance", +0.1)              # away, within 1 s before it left view
    task._steps = 100
    assert np.array_equal(task.terminal_reward("target lost"), [-1.0, -1.0])


def test_loss_credit_window_is_counted_from_the_step_the_target_left_the_view():
    # last seen at step 99 − 20 = 79; the window reaches back loss_window = 20 steps to 59
    early, edge = _lost_task("avoiding"), _lost_task("avoiding")
    _control(early, 58, "avoidance", +0.1)
    _control(edge, 59, "avoidance", +0.1)
    early._steps = edge._steps = 100
    assert np.array_equal(early.terminal_reward("target lost"), [0.0, 0.0])
    assert np.array_equal(edge.terminal_reward("target lost"), [-1.0, -1.0])


def test_loss_credit_overruling_needs_the_avoidance_command_to_turn_further():
    weak, strong = _lost_task("overruling"), _lost_task("overruling")
    _control(weak, 90, "avoidance", +0.1, alpha=-0.2)      # won by its sign alone
    _control(strong, 90, "avoidance", +0.3, alpha=-0.2)
    weak._steps = strong._steps = 100
    assert np.array_equal(weak.terminal_reward("target lost"), [0.0, 0.0])
    assert np.array_equal(strong.terminal_reward("target lost"), [-1.0, -1.0])


@pytest.mark.parametrize("field, value, error", [
    ("loss_credit", "avoid", ValueError), ("loss_credit", None, ValueError),
    ("loss_credit", 1, ValueError), ("loss_window", 0, ValueError),
    ("loss_window", 1.5, (TypeError, ValueError)), ("loss_window", -20, ValueError)])
def test_bad_loss_credit_is_refused(field, value, error):
    with pytest.raises(error, match=field):
        AvoidanceParams(**{field: value})


def test_the_task_sees_what_the_stack_decided_every_step_acted_on():
    from snakelab.tasks import registry
    from snakelab.tasks.record import RecordOptions
    from snakelab.tasks.runner import Environment

    seen = []

    class Watching(TrackingWithAvoidance):
        def after_control(self, body, observation, result):
            super().after_control(body, observation, result)
            seen.append((self._steps, result.selected, set(result.commands)))

    task = Watching([lambda: obstacle_training()], AvoidanceParams(loss_credit="avoiding"))
    tracker = registry.load_shipped("tracking", seed=0)[0]
    env = Environment(task, avoidance_stack(tracker, hand_wired_network(), learn_avoidance=False),
                      record=RecordOptions(), seed=0)
    rec = env.run(steps=12)
    assert [s[0] for s in seen] == list(range(1, 13))
    assert [s[1] for s in seen] == list(rec.selected)
    assert all(s[2] == {"tracking", "avoidance"} for s in seen)


# -- found by trying unseen cases (issue probe11) -------------------------------------------
def test_choose_angle_refuses_a_string_flag():
    """obstacle_detected='no' is truthy: the avoidance command steered, silently."""
    from snakelab.tasks.avoidance import choose_angle

    with pytest.raises(TypeError, match="obstacle_detected must be a bool"):
        choose_angle(0.1, 0.2, "no")
    with pytest.raises(TypeError, match="obstacle_detected"):
        choose_angle(0.1, 0.2, 2)
    assert choose_angle(0.1, 0.2, np.bool_(False)) == choose_angle(0.1, 0.2, 0) == "tracking"


def test_a_sensor_range_below_min_range_names_both():
    # was "min_range must be in [0, 0.05) m, got 0.1" for a caller who set only sensor_range
    from snakelab.tasks.avoidance import AvoidanceParams

    with pytest.raises(ValueError, match=r"sensor_range must exceed min_range .* 0.05 m and min_range 0.1 m"):
        AvoidanceParams(sensor_range=0.05)
