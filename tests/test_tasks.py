"""The tasks floor: the closed-loop runner, the controller stack, records, tracks and scenes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from snakelab.control import CPGController, SlitheringController, switch_at
from snakelab.gait import SlitheringParams
from snakelab.sim2d import Snake2D, World
from snakelab.tasks import (Command, CommandSchedule, ControllerStack, Environment,
                            FunctionEncoder, Locomotion, Pathway, PolylinePath, RecordOptions,
                            SceneTask, SteeringDecoderStage, Task, as_track, run, tracking_arena)
from snakelab.tasks.stack import Network


# -- the runner reproduces the plain physics loop -----------------------------------------------
@pytest.mark.parametrize("make", [SlitheringController, CPGController])
def test_open_loop_run_is_bit_identical_to_the_physics_loop(make):
    p0 = SlitheringParams()
    p1 = p0.with_(amplitude=math.radians(55), bias=0.1)
    plain = Snake2D().run(switch_at(make(p0), p1, 1.013), 2.5)
    rec = run(Locomotion(), ControllerStack(make(p0), schedule=[(1.013, p1)]), 2.5)
    assert rec.body.t.shape == plain.t.shape
    assert np.array_equal(rec.body.positions, plain.positions)
    assert np.array_equal(rec.body.torques, plain.torques)
    assert rec.steps == plain.t.size          # open loop: a control step per physics step


def test_control_period_sets_the_substeps_and_must_fit_the_physics_step():
    task = SceneTask(World, control_period=0.05, head_pose=(0.0, 0.0, 0.0))
    env = Environment(task, SlitheringController())
    rec = env.run(1.0)
    assert env.substeps == 10 and rec.steps == 20
    assert rec.body.t.size == 200
    np.testing.assert_allclose(np.diff(rec.t), 0.05)
    bad = Environment(SceneTask(World, control_period=0.0123), SlitheringController())
    with pytest.raises(ValueError, match="control_period"):
        bad.run(1.0)


def test_schedule_fires_once_at_the_first_step_at_or_after_its_time():
    s = CommandSchedule([(0.10, Command(bias=0.2)), (0.10, Command(frequency=3.0)),
                         (0.30, Command(bias=-0.1))])
    assert s.due(0.05) is None
    c = s.due(0.1 - 1e-12)
    assert c == Command(bias=0.2, frequency=3.0)
    assert s.due(0.2) is None
    assert s.due(0.35) == Command(bias=-0.1)
    assert s.due(10.0) is None
    s.reset()
    assert s.due(0.1) is not None


def test_command_changes_only_the_fields_it_sets():
    p = SlitheringParams()
    q = Command(bias=0.1, frequency=2.0).applied_to(p)
    assert q.bias == 0.1 and q.temporal_frequency == 2.0 and q.amplitude == p.amplitude
    assert Command().applied_to(p) is p
    whole = p.with_(amplitude=0.3)
    assert Command(params=whole, bias=0.05).applied_to(p) == whole.with_(bias=0.05)
    with pytest.raises(ValueError, match="frequency"):
        Command(frequency=-1.0)
    with pytest.raises(TypeError, match="bias"):
        Command(bias="left")


# -- a closed loop that must steer the right way -------------------------------------------------
class Wired:
    """A hand-wired 'network': output spikes proportional to the summed input of its side."""

    def __init__(self, crossed: bool) -> None:
        self.crossed = crossed
        self.weights = np.eye(2)[::-1] if crossed else np.eye(2)

    def step(self, rates, reward=None):
        return np.floor(self.weights @ np.asarray(rates) * 0.05)


def _bearing_rates(obs):
    """Left/right input rates (Hz) from the bearing of the target seen from the head."""
    x, y, yaw = obs["head_pose"]
    tx, ty = obs["target"]
    bearing = math.atan2(math.sin(math.atan2(ty - y, tx - x) - yaw),
                         math.cos(math.atan2(ty - y, tx - x) - yaw))
    left = 400.0 * max(bearing, 0.0) / math.pi
    right = 400.0 * max(-bearing, 0.0) / math.pi
    return np.array([left, right])


def _heading_change(crossed: bool) -> float:
    world = lambda: tracking_arena(path=np.array([(0.0, 6.0), (0.1, 6.0)]), walls=False)
    task = SceneTask(world, sensors={"target": lambda w, pose: w.target_xy},
                     head_pose=(0.0, 0.0, 0.0))
    stack = ControllerStack(
        SlitheringController(SlitheringParams(head_compensation=True)),
        pathways={"target": Pathway(FunctionEncoder(_bearing_rates), Wired(crossed),
                                    SteeringDecoderStage(max_bias=0.25), learn=False)})
    rec = run(task, stack, 6.0, record=RecordOptions(sensors=("target",)))
    yaw = rec.body.yaw.mean(axis=1)
    return float(yaw[-200:].mean() - yaw[:40].mean())


def test_a_wired_pathway_turns_the_snake_towards_the_target_and_crossed_wiring_away():
    toward = _heading_change(crossed=False)      # target on the left: left output fires
    away = _heading_change(crossed=True)
    assert toward > 0.3, toward
    assert away < -0.3, away


def test_record_holds_the_stack_and_sensors_and_off_keeps_only_time():
    task = SceneTask(lambda: tracking_arena(walls=False), sensors={"target": lambda w, p: w.target_xy})
    stack = ControllerStack(SlitheringController(), pathways={
        "target": Pathway(FunctionEncoder(_bearing_rates), Wired(False), SteeringDecoderStage())})
    rec = run(task, stack, 0.5, record=RecordOptions(sensors=("target",), weights_every=5))
    assert rec.sensors["target"].shape == (10, 2)
    assert rec.rates["target"].shape == (10, 2) and rec.counts["target"].shape == (10, 2)
    assert rec.selected.tolist() == ["target"] * 10
    assert np.all(np.isfinite(rec.bias)) and np.array_equal(rec.bias, rec.decoded["target"])
    assert [t for t, _ in rec.weights] == pytest.approx([0.0, 0.25])
    lean = run(task, stack, 0.5, record=RecordOptions.off())
    assert lean.body is None and lean.head_pose.shape == (0, 3) and lean.steps == 10
    with pytest.raises(ValueError, match="camera"):
        run(task, stack, 0.5, record=RecordOptions(sensors=("camera",)))


class _StopAt(Task):
    control_period = 0.05

    def __init__(self, x_stop: float) -> None:
        self.x_stop = x_stop

    def initialize_episode(self, rng):
        return Snake2D()

    def observe(self, body):
        return {"time": body.time, "x": body.head_pose[0]}

    def termination(self, body, observation):
        return "far enough" if observation["x"] > self.x_stop else None

    def metrics(self, record, body):
        return {"final_x": float(body.head_pose[0])}


def test_a_task_ends_its_episode_and_reports_metrics():
    rec = run(_StopAt(0.5), SlitheringController(), 20.0)
    assert rec.termination == "far enough"
    assert 0 < rec.steps < 400
    assert rec.metrics["final_x"] > 0.5


def test_stages_without_the_interface_are_named_in_the_error():
    with pytest.raises(TypeError, match="network must have a method step"):
        Pathway(FunctionEncoder(_bearing_rates), object(), SteeringDecoderStage())
    with pytest.raises(TypeError, match="task must be"):
        Environment(object(), SlitheringController())
    with pytest.raises(ValueError, match="exactly one"):
        run(Locomotion(), SlitheringController(), 1.0, steps=3)
    with pytest.raises(TypeError, match="world must be"):
        SceneTask(42)


def test_the_rstdp_network_is_a_network_stage():
    from snakelab.snn import RSTDPNetwork

    assert isinstance(RSTDPNetwork(4, 2, rng=np.random.default_rng(0)), Network)


def test_same_seed_same_episode():
    from snakelab.snn import RSTDPNetwork

    def once(seed):
        net = RSTDPNetwork(2, 2, rng=np.random.default_rng(seed))
        task = SceneTask(lambda: tracking_arena(walls=False),
                         sensors={"target": lambda w, p: w.target_xy})
        stack = ControllerStack(CPGController(), pathways={
            "t": Pathway(FunctionEncoder(_bearing_rates), net, SteeringDecoderStage())})
        return run(task, stack, 1.0, seed=seed)

    a, b = once(3), once(3)
    assert np.array_equal(a.counts["t"], b.counts["t"])
    assert np.array_equal(a.body.positions, b.body.positions)


# -- tracks and scenes -------------------------------------------------------------------------
def test_as_track_accepts_functions_and_polylines_and_rejects_the_rest():
    line = as_track([(0.0, 0.0), (3.0, 0.0), (3.0, 4.0)], speed=1.0)
    assert isinstance(line, PolylinePath) and line.length == pytest.approx(7.0)
    np.testing.assert_allclose(line(5.0), [3.0, 2.0])
    f = lambda t: np.stack([0.5 * np.asarray(t), np.zeros_like(np.asarray(t, float))], axis=-1)
    assert as_track(f) is f
    with pytest.raises(ValueError, match="shape"):
        as_track(lambda t: 1.0)
    with pytest.raises(ValueError, match="calling it failed"):
        as_track(lambda t: 1 / 0)
    with pytest.raises(TypeError):
        as_track("sine")
    with pytest.raises(ValueError, match="at least 2"):
        as_track([(0.0, 0.0)])


def test_any_track_makes_an_arena_with_the_start_behind_the_target():
    w = tracking_arena(path=lambda t: np.stack([np.zeros_like(np.asarray(t, float)),
                                                0.3 * np.asarray(t, float)], axis=-1),
                       duration=20.0)
    x, y, yaw = w.extras["start_pose"]
    assert yaw == pytest.approx(math.pi / 2)
    assert (x, y) == pytest.approx((0.0, -1.0))


def test_the_3d_snake_runs_through_the_same_runner_bit_identically():
    from snakelab.control import Gait3DController
    from snakelab.gait import gait3d_preset
    from snakelab.sim3d import Snake3D
    from snakelab.tasks import Locomotion3D

    gait = gait3d_preset("sidewinding")
    plain = Snake3D().run(Gait3DController(gait), 1.0)
    rec = run(Locomotion3D(), Gait3DController(gait), 1.0)
    assert np.array_equal(rec.body.module_positions, plain.module_positions)
    assert np.array_equal(rec.body.torques, plain.torques)
    assert rec.steps == plain.t.size == 20
    assert rec.head_pose.shape == (20, 3)


def test_a_scene_task_checks_its_snake_when_made():
    """Found by trying unseen cases: TargetTracking(snake=5) was accepted and failed only at
    the first episode, as 'params must be a SnakeParams'."""
    from snakelab.tasks.tracking import TargetTracking

    with pytest.raises(TypeError, match="snake must be a SnakeParams"):
        TargetTracking(snake=5)


def test_a_gait_for_another_body_is_refused_at_reset():
    """Found by trying unseen cases: the tracking stack (8 joints) on a 6-module snake failed
    at the first physics step as 'targets must have shape (5,), got (8,)'."""
    from snakelab.sim2d import SnakeParams
    from snakelab.tasks.tracking import TargetTracking, tracking_network, tracking_stack

    env = Environment(TargetTracking(snake=SnakeParams(n_modules=6)),
                      tracking_stack(tracking_network(), learn=False))
    with pytest.raises(ValueError, match="gait drives 8 joints but the robot has 5"):
        env.run(steps=2)


def test_a_scheduled_command_the_gait_cannot_take_is_refused_when_the_stack_is_built():
    """Found by a probe: Command(frequency=100.0) was taken and the run failed when it fell
    due, naming the gait's temporal_frequency, a name the user never wrote."""
    from snakelab.control import CPGController
    from snakelab.tasks.stack import Command, ControllerStack

    with pytest.raises(ValueError, match=r"schedule event 1 \(t = 2 s\): temporal_frequency must "
                                         r"be in .* \(a Command's frequency is the gait's "
                                         r"temporal_frequency\)"):
        ControllerStack(CPGController(), schedule=[(0.0, Command(bias=0.1)),
                                                   (2.0, Command(frequency=100.0))])
