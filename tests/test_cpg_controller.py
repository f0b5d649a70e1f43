"""Tests of snakelab.control.cpg_controller: swap-in interface, equivalence, glide, limits."""

import math

import numpy as np
import pytest

from snakelab.control import SlitheringController
from snakelab.control.cpg_controller import CPGController, command_from_gait
from snakelab.gait import SlitheringParams, head_compensation_coefficients
from snakelab.sim2d import Snake2D


@pytest.mark.parametrize("kw", [{}, {"p_head": 0.3, "head_compensation": True, "bias": 0.1}])
def test_steady_start_reproduces_closed_form(kw):
    p = SlitheringParams(**kw)
    a, b = CPGController(p, start="steady"), SlitheringController(p)
    for t in np.arange(0.0, 3.0, 0.005):
        xa, ra = a.targets(t)
        xb, rb = b.targets(t)
        np.testing.assert_allclose(xa, xb, atol=1e-9)
        np.testing.assert_allclose(ra, rb, atol=1e-8)


@pytest.mark.parametrize("kw", [{}, {"p_head": 0.3, "head_compensation": True, "bias": 0.1}])
def test_swap_in_one_line_on_the_snake(kw):
    # the one-line swap changes nothing when nothing is switched: a CPG started on the wave
    # drives the snake exactly as the closed form does
    p = SlitheringParams(temporal_frequency=math.pi, **kw)
    cpg = Snake2D().run(CPGController(p, start="steady"), 5.0)
    closed = Snake2D().run(SlitheringController(p), 5.0)
    np.testing.assert_allclose(cpg.commanded, closed.commanded, rtol=0, atol=1e-9)
    np.testing.assert_allclose(cpg.positions, closed.positions, rtol=0, atol=1e-6)
    np.testing.assert_allclose(cpg.torques, closed.torques, rtol=0, atol=1e-5)
    assert np.linalg.norm(closed.head_xy[-1] - closed.head_xy[0]) > 3.0     # m: it did move


def test_head_compensation_uses_the_gait_coefficients():
    p = SlitheringParams(head_compensation=True)
    ctrl = CPGController(p, start="rest")
    for t in np.arange(0.0, 1.0, 0.005):
        x, _ = ctrl.targets(t)
    g = head_compensation_coefficients(8, p.phase_lag)
    assert x[0] == pytest.approx(g @ ctrl.cpg.output()[1:])


def test_switch_glides_where_closed_form_jumps():
    p0 = SlitheringParams(amplitude=math.radians(30), temporal_frequency=math.pi)
    p1 = p0.with_(temporal_frequency=2 * math.pi, amplitude=math.radians(50), bias=math.radians(20))
    steps = {}
    for name, ctrl in (("cpg", CPGController(p0, start="steady")), ("sin", SlitheringController(p0))):
        prev, worst = None, 0.0
        for t in np.arange(0.0, 4.0, 0.005):
            if abs(t - 1.5) < 1e-9:
                ctrl.params = p1
            x, _ = ctrl.targets(t)
            if prev is not None:
                worst = max(worst, np.abs(x - prev).max())
            prev = x
        steps[name] = worst
    steady_new = p1.amplitude * p1.temporal_frequency * 0.005
    assert steps["cpg"] < 1.5 * steady_new
    assert steps["sin"] > 5 * steps["cpg"]


def test_start_from_rest_rises_smoothly_and_targets_stay_within_limit():
    p = SlitheringParams(amplitude=math.radians(70), bias=math.radians(20))
    ctrl = CPGController(p)
    xs = np.array([ctrl.targets(t)[0] for t in np.arange(0.0, 3.0, 0.005)])
    assert np.all(np.abs(xs[0]) < 1e-12)
    assert np.abs(xs).max() <= p.joint_limit + 1e-12
    assert np.abs(np.diff(xs, axis=0)).max() < 0.05
    # a switch from a big bias to a big amplitude keeps the clip active but bounded
    ctrl.params = SlitheringParams(amplitude=math.radians(10), bias=math.radians(-80))
    xs = np.array([ctrl.targets(t)[0] for t in np.arange(3.0, 5.0, 0.005)])
    assert np.abs(xs).max() <= p.joint_limit + 1e-12


def test_command_from_gait_and_errors():
    p = SlitheringParams(p_head=0.5)
    cmd = command_from_gait(p)
    assert cmd.profile[0] == pytest.approx(0.5) and cmd.profile[-1] == pytest.approx(1.0)
    with pytest.raises(TypeError, match="SlitheringParams"):
        CPGController({"amplitude": 0.3})
    ctrl = CPGController(p)
    with pytest.raises(ValueError, match="n_joints"):
        ctrl.params = p.with_(n_joints=5)
    with pytest.raises(ValueError, match="compensation_source"):
        CPGController(p, compensation_source="world")
    with pytest.raises(ValueError, match="max_step"):
        CPGController(p, max_step=0.01)
    ctrl.targets(1.0)
    with pytest.raises(ValueError, match="before"):
        ctrl.targets(0.5)


def test_follow_the_leader_sends_a_new_amplitude_from_head_to_tail():
    from snakelab.control import CPGController
    from snakelab.gait import SlitheringParams

    p0 = SlitheringParams(amplitude=np.radians(30), temporal_frequency=np.pi)
    p1 = p0.with_(amplitude=np.radians(50))
    ctrl = CPGController(p0, start="steady")
    ctrl.targets(1.0)
    ctrl.params = p1
    delay = p1.phase_lag / p1.temporal_frequency               # s per joint
    ctrl.targets(1.0 + 3.5 * delay)
    amp = np.asarray(ctrl.cpg.command.amplitude)
    np.testing.assert_allclose(amp[:4], p1.amplitude)          # joints 1-4 have it
    np.testing.assert_allclose(amp[4:], p0.amplitude)          # joints 5-8 not yet
    ctrl.targets(1.0 + 8 * delay + 10.0)
    assert ctrl._transition is None
    np.testing.assert_allclose(np.asarray(ctrl.cpg.command.amplitude), p1.amplitude)


def test_follow_the_leader_ramps_the_frequency_and_can_be_switched_off():
    from snakelab.control import CPGController
    from snakelab.gait import SlitheringParams

    p0 = SlitheringParams(temporal_frequency=np.pi)
    p1 = p0.with_(temporal_frequency=2 * np.pi)
    ramped = CPGController(p0, start="steady", frequency_time_constant=0.5)
    plain = CPGController(p0, start="steady", follow_the_leader=False)
    for c in (ramped, plain):
        c.targets(1.0)
        c.params = p1
        c.targets(1.5)                                             # one time constant later
    w = float(np.asarray(ramped.cpg.command.frequency))
    expected = np.pi + np.pi * (1 - 2 * np.exp(-1.0))              # critically damped ramp
    assert w == pytest.approx(expected, rel=1e-9)
    assert float(np.asarray(plain.cpg.command.frequency)) == pytest.approx(2 * np.pi)
    with pytest.raises(ValueError, match="frequency_time_constant"):
        CPGController(p0, frequency_time_constant=-1.0)


def test_switch_at_assigns_params_once_at_the_switch_time():
    from snakelab.control import switch_at

    p0, p1 = SlitheringParams(), SlitheringParams(bias=0.1)
    inner = SlitheringController(p0)
    ctrl = switch_at(inner, p1, 0.5)
    sim = Snake2D()
    ctrl(0.49, sim)
    assert inner.params is p0
    ctrl(0.5, sim)
    assert inner.params is p1
    inner.params = p0                      # assigned once only: a later call does not re-switch
    ctrl(0.6, sim)
    assert inner.params is p0


def test_startup_from_rest_is_bounded_by_wheel_friction():
    """R7a's start-up diagnostic: a small wave from rest scrubs in place, a full one moves."""
    from snakelab.tasks import startup_scan

    small, full = startup_scan((2.0, 40.0), duration=5.0)
    assert small["speed"] < 0.02 < 0.8 < full["speed"]
    # the scrubbing 2° wave costs more torque than the moving 40° gait ...
    assert small["steady_peak"] > full["steady_peak"]
    # ... and the first second of a start-up drags wheels well beyond the steady torque
    assert full["startup_peak"] > 2.0 * full["steady_peak"]
    with pytest.raises(ValueError, match=r"amplitudes_deg\[0\]"):
        startup_scan((0.0,))
    with pytest.raises(ValueError, match="duration"):
        startup_scan((10.0,), t_switch=1.0, duration=2.0)


def test_a_controller_fed_every_50_ms_steers_with_follow_the_leader():
    """Re-assigning the gait every control step must not restart the head-to-tail hand-over:
    a steady bias (with a jitter that makes every assignment a new command) turns the body as
    much as the plain CPG does (before the fix: 0.15 rad against 18.6 rad in 20 s)."""
    from snakelab.sim2d import Snake2D

    def turn(ftl: bool) -> float:
        p = SlitheringParams(head_compensation=True)
        ctrl = CPGController(p, follow_the_leader=ftl)
        k = [0]

        def fed(t, snake):
            if t >= 0.05 * k[0] - 1e-9:
                k[0] += 1
                ctrl.params = p.with_(bias=0.15 + 1e-7 * (k[0] % 2))
            return ctrl(t, snake)

        yaw = Snake2D().run(fed, 10.0).yaw.mean(axis=1)
        return float(yaw[-1] - yaw[0])

    leader, plain = turn(True), turn(False)
    assert plain > 5.0
    assert abs(leader - plain) < 0.1 * plain, (leader, plain)


def test_head_compensation_weights_follow_phase_lag_and_switch():
    p = SlitheringParams(head_compensation=True)
    ctrl = CPGController(p, follow_the_leader=False)
    np.testing.assert_array_equal(ctrl._g, head_compensation_coefficients(8, p.phase_lag))
    ctrl.params = p.with_(bias=0.1)                           # N and β unchanged: same weights
    np.testing.assert_array_equal(ctrl._g, head_compensation_coefficients(8, p.phase_lag))
    ctrl.params = p.with_(phase_lag=1.0)
    np.testing.assert_array_equal(ctrl._g, head_compensation_coefficients(8, 1.0))
    ctrl.params = p.with_(head_compensation=False)
    assert ctrl._g is None
    ctrl.params = p.with_(phase_lag=1.0)
    np.testing.assert_array_equal(ctrl._g, head_compensation_coefficients(8, 1.0))


def test_command_from_gait_profile_follows_the_gait():
    a = command_from_gait(SlitheringParams(p_head=0.3))
    b = command_from_gait(SlitheringParams(p_head=0.5))
    assert a.profile[0] == pytest.approx(0.3) and b.profile[0] == pytest.approx(0.5)
    assert a.profile[-1] == b.profile[-1] == pytest.approx(1.0)


@pytest.mark.parametrize("head_compensation", [False, True])
def test_targets_equal_the_reference_read_out_and_clip(head_compensation):
    # targets() reads the CPG in one fused call and tests for clipping by the largest |x_i|:
    # the same numbers as advance, the read-out, head compensation and np.clip, clipping included
    # (with head compensation 40°: at 60° joint 1's command would pass the limit, which
    # SlitheringParams refuses; the push below drives the state past it either way)
    p = SlitheringParams(amplitude=math.radians(40 if head_compensation else 60),
                         bias=math.radians(25), head_compensation=head_compensation)
    ctrl, ref = CPGController(p, start="steady"), CPGController(p, start="steady")
    clipped = 0
    for k, t in enumerate(np.arange(0.005, 4.0, 0.005)):
        if k == 200:                  # a switch, and amplitudes pushed beyond the limit
            for c in (ctrl, ref):
                c.params = p.with_(amplitude=math.radians(10), bias=math.radians(-70))
                c.cpg.y[1, ::2] += 1.0
        x, rate = ctrl.targets(float(t))
        if ref._transition is not None:
            ref._apply_transition(float(t))
        ref.cpg.advance(float(t), ref.max_step)
        xr, rr = ref.cpg._output_and_rate()
        if ref._g is not None:
            xr[0] = ref._g @ xr[1:]
            rr[0] = ref._g @ rr[1:]
        lim = p.joint_limit
        over = np.abs(xr) > lim
        if over.any():
            clipped += 1
            xr = np.clip(xr, -lim, lim)
            rr[over] = 0.0
        assert np.array_equal(x, xr) and np.array_equal(rate, rr)
    assert clipped > 50                                   # the clip was exercised


@pytest.mark.parametrize("startup_rate, head_compensation",
                         [(0.0, False), (0.0, True), (2.0, False)])
def test_slithering_targets_compiled_equal_numpy(monkeypatch, startup_rate, head_compensation):
    # the closed form's wave written by _wave (numba) is the numpy formulas' bit for bit
    from snakelab.control import gait_controller

    if gait_controller.ENGINE != "numba":
        pytest.skip("numba not installed: only the numpy code runs")
    p = SlitheringParams(amplitude=math.radians(35), bias=0.1, p_head=0.4,
                         startup_rate=startup_rate, head_compensation=head_compensation)
    ctrl = SlitheringController(p)
    for t in np.arange(0.0, 3.0, 0.0137):
        x, r = ctrl.targets(float(t))
        monkeypatch.setattr(gait_controller, "ENGINE", "python")
        xr, rr = ctrl.targets(float(t))
        monkeypatch.setattr(gait_controller, "ENGINE", "numba")
        assert np.array_equal(x, xr) and np.array_equal(r, rr)


def test_compiled_head_compensation_equals_numpy_dot():
    # _compensate sums g·x from the first term to the last: numpy's g @ x[1:] (BLAS) gives the
    # same bits for these short vectors on this machine; a BLAS that sums otherwise fails here
    from snakelab.control import cpg_controller

    if not cpg_controller.FAST:
        pytest.skip("numba not installed: numpy's dot runs")
    rng = np.random.default_rng(12)
    for n, lag in ((8, 2 * np.pi / 9), (8, 0.3), (4, 1.1), (12, 0.5)):
        g = head_compensation_coefficients(n, lag)
        for _ in range(3000):
            x, rate = rng.normal(0.0, 0.6, n), rng.normal(0.0, 3.0, n)
            want = (g @ x[1:], g @ rate[1:])
            cpg_controller._compensate(g, x, rate)
            assert (x[0], rate[0]) == want


def _world_with_walls():
    from snakelab.sim2d import World

    w = World()
    w.add_wall([(-4.0, 0.9), (4.0, 0.9)], height=1.0)
    w.add_cylinder((-2.0, -1.0), radius=0.3)
    w.add_snake(head_pose=(0.0, 0.0, 0.5))
    return w


@pytest.mark.parametrize("recording", [False, True])
def test_drive_equals_the_plain_loop(recording):
    # CPGController.drive (a control period's CPG and physics steps in one compiled call)
    # gives what world.step(*controller(snake.time, snake)) gives step by step: trajectory,
    # record, contacts (with their times), the CPG's state and clock, bit for bit, with a new
    # bias and frequency every 10 steps as the tasks assign them
    from snakelab.control import cpg_controller as module

    if not module.FAST:
        pytest.skip("no numba: drive takes no steps")
    p = SlitheringParams(amplitude=math.radians(30), p_head=0.3, head_compensation=True)
    runs = []
    for driven in (True, False):
        w = _world_with_walls()
        w.snake.recording = recording
        ctrl = CPGController(p, follow_the_leader=False)
        taken = 0
        for k in range(120):
            ctrl.params = p.with_(bias=0.3 * math.sin(0.1 * k),
                                  temporal_frequency=1.0 + 0.5 * math.cos(0.07 * k))
            n = ctrl.drive(w.snake, 10) if driven else 0
            taken += n
            if n:
                w.time = w.snake.time
            for _ in range(10 - n):
                w.step(*ctrl(w.snake.time, w.snake))
        rec = w.snake.record()
        runs.append((taken, rec, [(c.t, c.module, c.kind) for c in w.contacts], ctrl.cpg.y.copy(),
                     ctrl.cpg.t, w.snake.time, w.time))
    (taken, a, ca, ya, ta, sa, wa), (_, b, cb, yb, tb, sb, wb) = runs
    assert taken >= 1190                          # all but the first control step (pymunk checks
    assert ca and ca == cb                        # new bodies in its own step)
    assert np.array_equal(ya, yb) and (ta, sa, wa) == (tb, sb, wb)
    for field in ("t", "positions", "yaw", "joint_angles", "commanded", "torques"):
        assert np.array_equal(getattr(a, field), getattr(b, field)), field
    assert len(a.t) == (1200 if recording else 0)


def test_drive_leaves_to_the_plain_loop_what_it_cannot_take():
    from snakelab.control import cpg_controller as module
    from snakelab.sim2d import SnakeParams
    from snakelab.sim2d.world import OBJECT_COLLISION_TYPE, SNAKE_COLLISION_TYPE

    if not module.FAST:
        pytest.skip("no numba: drive takes no steps")
    p = SlitheringParams(amplitude=math.radians(30), head_compensation=True)
    w = _world_with_walls()
    w.step(np.zeros(8))                           # pymunk's own first step
    assert CPGController(p, follow_the_leader=False).drive(w.snake, 10) == 10
    # measured head compensation, a follow-the-leader transition: the plain loop
    assert CPGController(p, compensation_source="measured").drive(w.snake, 10) == 0
    glide = CPGController(p)
    glide(w.snake.time, w.snake)
    glide.params = p.with_(bias=0.2)
    assert glide._transition is not None and glide.drive(w.snake, 10) == 0
    # a collision callback of the user's (it may defer work to after its step): the plain loop
    w.space.on_collision(SNAKE_COLLISION_TYPE, OBJECT_COLLISION_TYPE, pre_solve=lambda *a: None)
    assert CPGController(p, follow_the_leader=False).drive(w.snake, 10) == 0
    # a target beyond the snake's joint limit: drive stops before that step, and the plain
    # step raises the snake's error there, as the plain loop does at the same step
    snake = Snake2D(SnakeParams(joint_limit=0.3))
    snake.step(np.zeros(8))
    ctrl = CPGController(SlitheringParams(amplitude=0.5), start="steady",
                         follow_the_leader=False)
    ref = Snake2D(SnakeParams(joint_limit=0.3))
    ref.step(np.zeros(8))
    ref_ctrl = CPGController(SlitheringParams(amplitude=0.5), start="steady",
                             follow_the_leader=False)
    taken = ctrl.drive(snake, 50)
    for _ in range(taken):
        ref.step(*ref_ctrl(ref.time, ref))
    assert taken < 50 and snake.time == ref.time
    assert np.array_equal(snake.positions, ref.positions)
    with pytest.raises(ValueError, match="targets"):
        snake.step(*ctrl(snake.time, snake))
    with pytest.raises(ValueError, match="targets"):
        ref.step(*ref_ctrl(ref.time, ref))


@pytest.mark.parametrize("make", [
    lambda: SlitheringController(SlitheringParams(amplitude=math.radians(30))),
    lambda: SlitheringController(SlitheringParams(p_head=0.3, head_compensation=True, bias=0.1)),
    lambda: SlitheringController(SlitheringParams(startup_rate=2.0)),      # drive: plain loop
    lambda: CPGController(SlitheringParams(head_compensation=True, p_head=0.3)),
])
def test_run_with_drive_equals_the_plain_loop(make):
    # Snake2D.run lets a controller with drive() take its steps in compiled chunks: the same
    # record bit for bit as the plain loop (a wrapper without drive), also across a chunk
    # boundary and a switch of the gait in between (CPG: a follow-the-leader transition)
    class Plain:
        def __init__(self, ctrl):
            self.ctrl = ctrl

        def __call__(self, t, snake):
            return self.ctrl(t, snake)

    recs = []
    for wrap in (lambda c: c, Plain):
        ctrl = make()
        sim = Snake2D()
        sim.run(wrap(ctrl), 6.0)                            # 1,200 steps: two chunks
        ctrl.params = ctrl.params.with_(temporal_frequency=2.0, bias=-0.1)
        recs.append((sim.run(wrap(ctrl), 1.0), sim.time))
    (a, ta), (b, tb) = recs
    assert ta == tb and len(a.t) == 1400
    for field in ("t", "positions", "yaw", "joint_angles", "commanded", "torques"):
        assert np.array_equal(getattr(a, field), getattr(b, field)), field


def test_slithering_drive_takes_the_steps():
    from snakelab.control import cpg_controller as module

    if not module.FAST:
        pytest.skip("no numba: drive takes no steps")
    sim = Snake2D()
    ctrl = SlitheringController(SlitheringParams())
    sim.step(*ctrl(sim.time, sim))                          # pymunk's own first step
    assert ctrl.drive(sim, 50) == 50 and len(sim.record().t) == 51
    assert SlitheringController(SlitheringParams(startup_rate=1.0)).drive(sim, 5) == 0
    assert SlitheringController(SlitheringParams(head_compensation=True),
                                compensation_source="measured").drive(sim, 5) == 0


# -- found by trying unseen cases (issue probe11) -------------------------------------------
@pytest.mark.parametrize("make", [CPGController, SlitheringController])
@pytest.mark.parametrize("steps, error", [(-1, ValueError), (1.5, TypeError), ("3", TypeError),
                                          (True, TypeError)])
def test_drive_refuses_a_bad_step_count(make, steps, error):
    """drive(snake, -1) and drive(snake, 1.5) returned 0 (taken as 'does not apply') silently."""
    with pytest.raises(error, match="steps"):
        make().drive(Snake2D(), steps)
    assert make().drive(Snake2D(), 0) == 0


def test_the_closed_form_controller_refuses_a_time_that_is_not_finite():
    # SlitheringController.targets(nan) gave NaN targets; CPGController already refused it
    import math

    from snakelab.control import SlitheringController

    for t in (math.nan, math.inf):
        with pytest.raises(ValueError, match="t must be finite"):
            SlitheringController().targets(t)
