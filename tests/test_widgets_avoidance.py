"""The figures of course chapter 10 (snakelab.widgets.avoidance): the numbers each one shows."""

from __future__ import annotations

import math

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from snakelab.tasks.avoidance import (choose_angle, coward_mask,  # noqa: E402
                                      hand_wired_network, obstacle_reward, train_avoidance)
from snakelab.tasks.scenes import two_rooms  # noqa: E402
from snakelab.tasks import load_shipped  # noqa: E402
from snakelab.widgets import avoidance as wa  # noqa: E402


@pytest.fixture(autouse=True)
def _close_figures():
    import matplotlib.pyplot as plt

    yield
    plt.close("all")


@pytest.fixture(scope="module")
def tracker():
    return load_shipped("tracking")[0]


@pytest.fixture(scope="module")
def trained(tracker):
    # a short training stands in for the shipped avoidance network (snakelab.tasks.shipped_pair)
    return train_avoidance(200, seed=0, tracking_network=tracker).network


@pytest.fixture(scope="module")
def run(tracker):
    return wa.run_two_rooms(load_shipped("tracking")[0], hand_wired_network(), duration=20.0,
                            record_body=True)


def test_every_box_names_a_real_snakelab_object():
    arch = wa.draw_architecture()
    texts = {t.get_text() for t in arch.figure.axes[0].texts}
    rows = wa.TRACKING_PATH + wa.AVOIDANCE_PATH + wa.ARCHITECTURE + wa.REWARD_PATH
    assert len(arch.boxes) == len(rows)
    for name, path in arch.boxes:
        assert name in texts
        assert path.startswith("snakelab.") and callable(wa.resolve(path))
    for path in wa.ASSEMBLY:
        assert callable(wa.resolve(path))
    names = [p for _, p in arch.boxes]
    assert "snakelab.tasks.avoidance.CowardNetwork" in names
    assert "snakelab.tasks.avoidance.ObstacleSelection" in names
    assert "snakelab.tasks.avoidance.obstacle_reward" in names


def test_reward_demo_shows_algorithm_2_over_a_collision_episode(tracker):
    demo = wa.reward_demo(selection="tracking", tracking_network=tracker)
    for term, row in demo.table.items():
        for case, det in wa._CASES.items():
            assert row[case] == tuple(obstacle_reward(term, det).tolist())
    assert demo.table["collision"]["both sides"] == (1.0, 1.0)
    # the right output hears the left sensors: it takes the −1 when only they saw the obstacle
    assert demo.table["target lost"]["left sensors"] == (0.0, -1.0)
    # the avoidance network never steers: the snake cuts the bend into the cylinder
    assert demo.termination == "collision" and len(demo.collisions) >= 1
    assert demo.sides.shape == (demo.steps, 2) and demo.step_rewards.shape == (demo.steps, 2)
    assert np.all(demo.step_rewards == 0)           # nothing while the episode runs
    seen = demo.sides[-demo.window - 1:].any(axis=0)
    np.testing.assert_array_equal(demo.terminal_reward, np.where(seen, 1.0, 0.0))
    assert demo.terminal_reward.max() == 1.0
    # both per-step reward lines are drawn at their value, 0, the right one dashed
    lines = {ln.get_label(): ln for ln in demo.figure.axes[2].get_lines()}
    left, right = lines["left output: reward per step"], lines["right output: reward per step"]
    assert np.all(np.asarray(left.get_ydata()) == 0) and np.all(np.asarray(right.get_ydata()) == 0)
    assert right.get_linestyle() != left.get_linestyle()


def test_training_demo_numbers(tracker, capsys):
    demo = wa.training_demo(steps=150, seed=1, tracking_network=tracker)
    tr = demo.training
    assert demo.episode_steps.sum() == tr.steps >= 150
    assert len(demo.terminations) == len(tr.episodes) == demo.rewards.shape[0]
    np.testing.assert_allclose(demo.weight_change, tr.weights[-1] - tr.weights[0])
    assert np.all(demo.weight_change[~coward_mask()] == 0)
    assert np.all((tr.weights >= 0) & (tr.weights <= 3000))
    # no progress bar by default (a saved notebook would keep it frozen at 0/150)
    assert "it/s" not in capsys.readouterr().err
    # the legend names every ending, the budget's cut (grey) included
    legend = [t.get_text() for t in demo.figure.axes[0].get_legend().get_texts()]
    assert legend == list(wa.END_COLORS) and "cut by the budget" in legend
    assert demo.weight_table == wa.weight_change_table(demo.weight_change)


def test_weight_change_table_labels_rows_columns_and_forbidden_synapses():
    from snakelab.sim2d import ProximitySensorParams

    change = np.where(coward_mask(), [[1.0, 2.0]] * 5, 0.0)
    text = wa.weight_change_table(change)
    lines = text.splitlines()
    assert "→ left output" in lines[0] and "→ right output" in lines[0]
    names = ProximitySensorParams().names
    assert [ln.split()[0] for ln in lines[1:]] == list(names)
    assert text.count("no synapse") == int((~coward_mask()).sum()) == 6
    assert "+1.00" in lines[names.index("right_front") + 1]
    assert "+2.00" in lines[names.index("left_front") + 1]
    with pytest.raises(ValueError, match="change"):
        wa.weight_change_table(np.zeros(5))
    with pytest.raises(ValueError, match="names"):
        wa.weight_change_table(change, names=["a"])


def test_selection_cases_apply_choose_angle_with_the_edge_case_and_zeros():
    demo = wa.selection_cases(margins=(0.0, 0.15))
    assert demo.margins == (0.0, 0.15) and len(demo.rows) == len(wa.SELECTION_CASES)
    for row in demo.rows:
        for m, who in row["steers"].items():
            assert who == choose_angle(row["alpha_tf"], row["beta_oa"], row["obstacle"], margin=m)
    by = {r["case"]: r["steers"] for r in demo.rows}
    assert by["same sign, tracking turns further (the edge case)"] == {0.0: "tracking",
                                                                       0.15: "avoidance"}
    assert by["equal magnitudes, same sign (> is strict)"][0.0] == "avoidance"
    assert by["avoidance command 0: sgn 0 = 0 ≠ sgn α_tf"][0.0] == "avoidance"
    assert by["both 0"][0.0] == "avoidance"
    assert by["no obstacle: tracking, whatever the angles"][0.15] == "tracking"
    with pytest.raises(ValueError, match="margin"):
        wa.selection_cases(margins=(-0.1,))


def test_collision_reward_only_drops_the_minus_one():
    net = wa.CollisionRewardOnly(rng=0)
    full = wa.CowardNetwork(rng=0)
    for n in (net, full):
        n.step(np.array([0.0, 0.0, 0.0, 0.9, 0.9]))   # the right sensors see an obstacle
    before = net.weights
    net.deliver(np.array([-1.0, -1.0]))
    np.testing.assert_array_equal(net.weights, before)     # a −1 never arrives
    full.deliver(np.array([-1.0, -1.0]))
    assert np.all(full.weights[coward_mask()] <= before[coward_mask()])
    net.deliver(np.array([1.0, 0.0]))
    assert np.all(net.weights >= before)


@pytest.fixture(scope="module")
def ablation(tracker):
    # Table A.4's λ (the terminal reward carries its episode's dopamine): seed 0 first loses
    # the target in the door (episode 2, ending at step 2,708); then "+1 only" collides
    # (episode 3) and Algorithm 2 collides (episode 4, ending at step 4,686) within 4,700 steps
    return wa.reward_ablation_demo(steps=4700, seed=0, tracking_network=tracker)


@pytest.mark.slow
@pytest.mark.xdist_group("ablation")
def test_reward_ablation_demo(ablation, tracker):
    demo = ablation
    assert set(demo.trainings) == {"Algorithm 2", "+1 only"}
    # without −1 an episode that did not end in a collision leaves the weights where they
    # were; a +1 mostly raises them (it can lower a synapse whose eligibility is negative)
    plus = demo.trainings["+1 only"]
    for k, e in enumerate(plus.episodes):
        if max(e["reward"]) <= 0:
            np.testing.assert_array_equal(plus.weights[k + 1], plus.weights[k])
    assert demo.largest_step["+1 only"] > 0
    for name, tr in demo.trainings.items():
        np.testing.assert_allclose(demo.weight_change[name], tr.weights[-1] - tr.weights[0])
    with pytest.raises(ValueError, match="reward_factor"):
        wa.reward_ablation_demo(steps=10, tracking_network=tracker, reward_factor=-1.0)


@pytest.mark.slow
@pytest.mark.xdist_group("ablation")
def test_ablation_runs_agree_episode_by_episode_until_the_first_minus_one(ablation):
    a2, plus = ablation.trainings["Algorithm 2"], ablation.trainings["+1 only"]
    first = ablation.first_lost["Algorithm 2"]
    assert first is not None and first == ablation.first_lost["+1 only"]
    assert ablation.lost_episodes["Algorithm 2"] == ablation.lost_episodes["+1 only"] >= 1
    for ea, ep in zip(a2.episodes[:first + 1], plus.episodes[:first + 1]):
        assert (ea["steps"], ea["termination"], ea["reward"], ea["scene"]) == \
               (ep["steps"], ep["termination"], ep["reward"], ep["scene"])
    assert ablation.same_episodes >= first + 1
    np.testing.assert_array_equal(a2.weights[:first + 1], plus.weights[:first + 1])
    # the −1 lowers Algorithm 2's weights and leaves the "+1 only" network's where they were
    np.testing.assert_array_equal(plus.weights[first + 1], plus.weights[first])
    assert np.all(a2.weights[first + 1] <= a2.weights[first])
    assert np.any(a2.weights[first + 1] < a2.weights[first])
    # the smallest and largest step over the rewarded episodes only (not the silent ones)
    assert ablation.rewarded_episodes["+1 only"] >= 1
    assert ablation.rewarded_episodes["Algorithm 2"] > ablation.rewarded_episodes["+1 only"]
    assert ablation.smallest_step["Algorithm 2"] < 0 < ablation.largest_step["+1 only"]
    assert ablation.smallest_step["+1 only"] <= ablation.largest_step["+1 only"]


def test_ablation_without_a_reward_has_no_step_to_show(tracker):
    demo = wa.reward_ablation_demo(steps=60, seed=0, tracking_network=tracker)
    assert demo.rewarded_episodes == {"Algorithm 2": 0, "+1 only": 0}
    assert demo.smallest_step == demo.largest_step == {"Algorithm 2": None, "+1 only": None}
    assert demo.first_lost == {"Algorithm 2": None, "+1 only": None}
    assert demo.same_episodes == 1


def test_ablation_reuses_a_given_algorithm_2_training(tracker):
    live = wa.training_demo(steps=60, seed=0, tracking_network=tracker)
    demo = wa.reward_ablation_demo(steps=60, seed=0, tracking_network=tracker,
                                   algorithm2=live.training)
    assert demo.trainings["Algorithm 2"] is live.training
    again = wa.reward_ablation_demo(steps=60, seed=0, tracking_network=tracker)
    for name in ("Algorithm 2", "+1 only"):
        np.testing.assert_array_equal(demo.trainings[name].weights, again.trainings[name].weights)
        assert demo.trainings[name].episodes == again.trainings[name].episodes
    for bad in ({"steps": 200}, {"seed": 1}, {"reward_factor": 0.015}):
        with pytest.raises(ValueError, match="algorithm2"):
            wa.reward_ablation_demo(**{"steps": 60, "seed": 0, **bad}, tracking_network=tracker,
                                    algorithm2=live.training)
    with pytest.raises(TypeError, match="algorithm2"):
        wa.reward_ablation_demo(steps=60, tracking_network=tracker, algorithm2=live)


def test_shortened_scene_cuts_the_target_path():
    full = two_rooms()
    short = wa.shortened(two_rooms, 20.0)()
    assert short.target.path.duration == pytest.approx(20.0)
    np.testing.assert_allclose(short.target.path(20.0), full.target.path(20.0), atol=1e-9)
    assert short.target.radius == full.target.radius
    assert len(short.objects) == len(full.objects)
    assert wa.shortened(two_rooms, None) is two_rooms
    assert wa.shortened(two_rooms, 1e4)().target.path.duration == full.target.path.duration
    with pytest.raises(ValueError, match="duration"):
        wa.shortened(two_rooms, 0.0)


def test_two_rooms_figure_numbers(run):
    fig = wa.two_rooms_figure(run, rays=5)
    rec = run.record
    assert rec.steps == pytest.approx(20.0 / 0.05 + 5.0 / 0.05, abs=2)
    assert fig.avoidance_share == run.avoidance_share == np.mean(rec.selected == "avoidance")
    assert fig.collisions == rec.metrics["collision_events"]
    assert fig.mean_heading_error == run.mean_heading_error
    np.testing.assert_array_equal(fig.counts, run.histogram[0])
    assert len(fig.ray_steps) <= 5
    assert np.all(np.asarray(rec.sensors["obstacle"], dtype=bool)[fig.ray_steps])
    assert wa.two_rooms_figure(run, rays=0).ray_steps.size == 0


def test_shortened_note_names_what_a_short_run_never_reached(run):
    note = wa.shortened_note(run, 20.0)
    assert note.startswith("SNAKELAB_FAST") and "20 s of the target's" in note
    xy = run.record.head_pose[:, :2]
    right_room = [o for o in two_rooms().objects
                  if hasattr(o, "center") and o.center[0] > xy[:, 0].max() + 2.0]
    assert right_room                                   # the 20 s run never gets there
    for obj in right_room:
        assert f"({obj.center[0]:.1f}, {obj.center[1]:.1f}) m" in note
    assert f"x = {xy[:, 0].max():.1f} m" in note
    assert wa.shortened_note(run, None) == "" and wa.shortened_note(run, 1e4) == ""


def test_rays_end_at_their_readings():
    pose = np.array([1.0, 2.0, 0.3])
    readings = np.array([0.5, 1.0, 0.2, 0.8, 0.1])
    seg = wa._ray_segments(pose, readings, 1.0)
    np.testing.assert_allclose(np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1), readings)


def test_animation_frames_and_choices(run):
    anim = wa.avoidance_animation(run, frames=6)
    assert len(anim.frame_steps) == 6 and anim.frame_steps[-1] == run.record.steps - 1
    np.testing.assert_array_equal(anim.selected, run.record.selected[anim.frame_steps])
    assert anim.html.startswith("\n<link") or "<script" in anim.html
    no_body = wa.run_two_rooms(load_shipped("tracking")[0], None, duration=3.0, record_body=False)
    with pytest.raises(ValueError, match="record_body"):
        wa.avoidance_animation(no_body)


def test_compare_controllers_table(trained):
    demo = wa.compare_controllers(load_shipped("tracking")[0], trained, duration=10.0)
    assert list(demo.table) == ["trained avoidance", "tracking network alone",
                                "hand-wired avoidance"]
    assert demo.table["tracking network alone"]["avoidance_share"] == 0.0
    for name, row in demo.table.items():
        ev = demo.evaluations[name]
        assert row["mean_heading_error"] == ev.mean_heading_error
        assert row["collisions"] == ev.collisions and row["kept"] == ev.kept
    with pytest.raises(ValueError, match="avoidance_network"):
        wa.compare_controllers(None, None)
    # the controllers' colours are none of the selector's (green: tracking, orange: avoidance)
    from matplotlib.colors import to_hex

    # one path panel per controller, so that no path hides another
    selector = {to_hex(c) for c in wa.SELECTION_COLORS.values()}
    panels = [[line for line in ax.get_lines() if line.get_label() in demo.table]
              for ax in demo.figure.axes]
    panels = [lines for lines in panels if lines]
    assert [[line.get_label() for line in lines] for lines in panels] == [[k] for k in demo.table]
    drawn = {to_hex(lines[0].get_color()) for lines in panels}
    assert len(drawn) == 3 and not drawn & selector
    # the printed table: one row per controller, with the criterion's three conditions
    rows = wa.comparison_table(demo.table).splitlines()
    assert rows[0].startswith("controller") and "≤ 0.148 rad, no contact, kept" in rows[0]
    for line, (name, row) in zip(rows[1:], demo.table.items()):
        met = row["kept"] and row["collisions"] == 0 and row["mean_heading_error"] <= 0.148
        assert line.startswith(name) and line.endswith("yes" if met else "no")
        assert f"{row['mean_heading_error']:.3f}" in line


def test_the_training_figure_names_the_sensors_as_the_table_does(tracker):
    from snakelab.sim2d import ProximitySensorParams

    demo = wa.training_demo(steps=30, seed=0, tracking_network=tracker)
    names = ProximitySensorParams().names
    labels = [t.get_text() for ax in demo.figure.axes if ax.get_legend()
              for t in ax.get_legend().get_texts() if "output" in t.get_text()]
    assert labels and all(label.split(" → ")[0] in names for label in labels)
    assert all(name in demo.weight_table for name in names)


def test_selection_demo_margin_hands_steps_to_avoidance():
    demos = [wa.selection_demo(1.0, m, load_shipped("tracking")[0], duration=15.0) for m in (0.0, 10.0)]
    for d, m in zip(demos, (0.0, 10.0)):
        assert d.margin == m and d.sensor_range == 1.0
        assert d.avoidance_share == d.evaluation.avoidance_share
    # an enormous margin: the avoidance command steers every step an obstacle is seen
    rec = demos[1].evaluation.record
    seen = np.asarray(rec.sensors["obstacle"], dtype=bool)
    assert np.all(rec.selected[seen] == "avoidance")
    with pytest.raises(ValueError, match="margin"):
        wa.selection_demo(1.0, -0.1)
    with pytest.raises(ValueError, match="sensor_range"):
        wa.selection_demo(0.0, 0.0)


def test_selection_demo_draws_a_given_run_without_running_again(run):
    demo = wa.selection_demo(1.0, 0.0, evaluation=run, duration=20.0)
    assert demo.evaluation is run
    assert demo.avoidance_share == run.avoidance_share and demo.collisions == run.collisions
    with pytest.raises(ValueError, match="sensor_range"):
        wa.selection_demo(0.3, 0.0, evaluation=run, duration=20.0)


def test_sensor_range_reaches_the_sensors():
    demo = wa.selection_demo(0.5, 0.0, load_shipped("tracking")[0], duration=10.0)
    prox = np.asarray(demo.evaluation.record.sensors["proximity"])
    assert prox.max() <= 0.5 + 1e-12
    assert math.isfinite(demo.mean_heading_error)


