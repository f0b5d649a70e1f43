"""Tests of the planar pymunk snake: direction, determinism, servos, limits, stability, drawing."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from snakelab import gait
from snakelab.control import SlitheringController
from snakelab.sim2d import Snake2D, SnakeParams, animate, plot_top_view


def _run(params, duration, snake=None, **kw):
    return Snake2D(snake or SnakeParams(), **kw).run(SlitheringController(params), duration)


def test_snake_moves_head_first():
    rec = _run(gait.SlitheringParams(amplitude=math.radians(30)), 6.0)
    start_heading = np.array([1.0, 0.0])
    advance = (rec.head_xy[-1] - rec.head_xy[0]) @ start_heading
    assert advance > 3.0                     # metres, forward along the initial heading
    # and the tail follows behind the head
    assert (rec.positions[-1, 0] - rec.positions[-1, -1]) @ start_heading > 0


def test_reversed_wave_moves_tail_first():
    p = gait.SlitheringParams(amplitude=math.radians(30), temporal_frequency=1.5 * math.pi)
    ctrl = SlitheringController(p)
    sim = Snake2D()
    # run the same wave backwards in time: it travels tail → head
    rec = sim.run(lambda t, s: (ctrl.targets(-t)[0], -ctrl.targets(-t)[1]), 6.0)
    assert (rec.head_xy[-1] - rec.head_xy[0])[0] < -2.0


def test_simulation_is_bit_identical_for_identical_inputs():
    p = gait.SlitheringParams(bias=0.05)
    a, b = _run(p, 2.0), _run(p, 2.0)
    assert np.array_equal(a.positions, b.positions)
    assert np.array_equal(a.torques, b.torques)


def test_servos_track_the_gait_and_respect_the_torque_limit():
    snake = SnakeParams()
    rec = _run(gait.SlitheringParams(amplitude=math.radians(30)), 6.0, snake).after(2.0)
    err = np.abs(rec.joint_angles - rec.commanded)
    assert err.max() < math.radians(3)
    assert np.abs(rec.torques).max() <= snake.torque_limit * (1 + 1e-9)
    assert np.abs(rec.torques).max() > 0.05                  # the servos do work


def test_torque_limit_saturates_and_slows_the_servo():
    weak = SnakeParams(torque_limit=0.05)
    rec = _run(gait.SlitheringParams(amplitude=math.radians(40)), 3.0, weak).after(1.0)
    assert np.abs(rec.torques).max() == pytest.approx(0.05, rel=1e-6)
    assert np.abs(rec.joint_angles - rec.commanded).max() > math.radians(5)


def test_step_sign_convention_matches_the_gait():
    # a positive command on joint 1 pushes with a positive torque and turns the head to the left
    # (counter-clockwise) in the world, while the body behind it, on its wheels, hardly turns
    sim = Snake2D()
    yaw0 = sim.module_yaw.copy()
    target = np.zeros(8)
    target[0] = 0.3
    sim.step(target)
    assert sim.record().torques[0, 0] > 0
    for _ in range(99):
        sim.step(target)
    assert sim.joint_angles[0] == pytest.approx(0.3, abs=0.01)      # a P servo under friction
    turn = sim.module_yaw - yaw0
    assert turn[0] > 0.25                              # the head (on its caster) turned left
    assert np.abs(turn[1:]).max() < 0.05               # the body stayed put


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_positive_bias_turns_left(sign):
    rec = _run(gait.SlitheringParams(amplitude=math.radians(30), bias=sign * 0.1), 8.0)
    heading = np.unwrap(rec.yaw[:, 1:].mean(axis=1))   # mean heading of the body
    assert sign * (heading[-1] - heading[0]) > 2.0     # rad: left for C > 0, right for C < 0
    # the head's path curves the same way: its velocity rotates with the sign of C
    v = np.diff(rec.head_xy[::40], axis=0)
    cross = v[:-1, 0] * v[1:, 1] - v[:-1, 1] * v[1:, 0]
    assert sign * cross.sum() > 0


@pytest.mark.parametrize("n_modules", [3, 5, 14])
def test_any_number_of_modules(n_modules):
    snake = SnakeParams(n_modules=n_modules)
    p = gait.SlitheringParams(n_joints=n_modules - 1, amplitude=math.radians(25))
    rec = _run(p, 2.0, snake)
    assert rec.positions.shape == (len(rec.t), n_modules, 2)
    assert rec.joint_angles.shape[1] == n_modules - 1
    assert np.all(np.isfinite(rec.positions))


def test_head_pose_places_the_body():
    sim = Snake2D(head_pose=(1.0, 2.0, math.pi / 2))
    pos = sim.positions
    np.testing.assert_allclose(pos[0], [1.0, 2.0])
    np.testing.assert_allclose(pos[1], [1.0, 2.0 - 0.35], atol=1e-12)


def test_bad_commands_raise():
    sim = Snake2D()
    with pytest.raises(ValueError, match="shape"):
        sim.step(np.zeros(7))
    with pytest.raises(ValueError, match="finite"):
        sim.step(np.full(8, np.nan))
    with pytest.raises(ValueError, match="within"):
        sim.step(np.full(8, 2.0))
    with pytest.raises(ValueError, match="rates"):
        sim.step(np.zeros(8), rates=np.zeros(3))


def _drive(sim, steps, through_bodies=False):
    """Step ``sim`` with a slithering gait; ``through_bodies``: the per-body reference path."""
    ctrl = SlitheringController(gait.SlitheringParams(n_joints=sim.n_joints, bias=0.2,
                                                      amplitude=math.radians(40)))
    for _ in range(steps):
        x, r = ctrl(sim.time, sim)
        if through_bodies:
            sim._step_bodies(np.asarray(x, dtype=float), np.asarray(r, dtype=float), r)
        else:
            sim.step(x, r)
    return sim.record()


@pytest.mark.parametrize("snake", [SnakeParams(), SnakeParams(n_modules=5, head_caster=False,
                                                              torque_limit=2.0)])
def test_batch_step_is_bit_identical_to_per_body_step(snake):
    # the batch read/write and the compiled servo loop give the very numbers of the array
    # formulas through the bodies' properties, torque limit and speed line included
    a = _drive(Snake2D(snake, head_pose=(0.3, -0.2, 0.4)), 600)
    b = _drive(Snake2D(snake, head_pose=(0.3, -0.2, 0.4)), 600, through_bodies=True)
    for field in ("positions", "yaw", "joint_angles", "commanded", "torques"):
        assert np.array_equal(getattr(a, field), getattr(b, field)), field
    assert np.abs(a.torques).max() > 0.5 * snake.torque_limit      # the limits were exercised


def test_state_reads_agree_with_the_bodies():
    sim = Snake2D()
    _drive(sim, 50)
    assert np.array_equal(sim.positions, np.array([tuple(b.position) for b in sim.modules]))
    assert np.array_equal(sim.module_yaw, np.array([b.angle for b in sim.modules]))


def test_space_with_other_bodies_falls_back_to_per_body_access():
    import pymunk

    sim, ref = Snake2D(), Snake2D()
    extra = pymunk.Body(1.0, 1.0)
    extra.position = (50.0, 50.0)
    extra.torque = 0.25
    sim.space.add(extra)
    a, b = _drive(sim, 200), _drive(ref, 200)
    assert sim._bound is None
    assert np.array_equal(a.positions, b.positions)
    assert extra.angular_velocity != 0.0             # its own torque was not overwritten
    sim.space.remove(extra)
    sim.step(np.zeros(sim.n_joints))                   # batch access again once it is gone
    assert sim._bound is not None


def test_batch_step_in_a_world_with_walls_is_bit_identical_and_keeps_them_still():
    # walls and obstacles hang on the space's static body, which the batch records list too:
    # it is written back as it is, and the snake in a walled world steps through the batch
    from snakelab.sim2d import World

    def walled():
        w = World()
        w.space.static_body.position = (0.25, -0.125)             # kept where it is
        w.add_wall([(-4.0, 0.9), (4.0, 0.9)], height=1.0)         # the snake runs into it
        w.add_box((1.5, -1.2), size=(0.6, 0.6), height=0.5)
        w.add_cylinder((-2.0, -1.0), radius=0.3)
        return w, w.add_snake(head_pose=(0.0, 0.0, 0.5))

    (wa, a), (wb, b) = walled(), walled()
    ra, rb = _drive(a, 800), _drive(b, 800, through_bodies=True)
    assert a._bound is not None and a._static_row >= 0       # batch access, the static body in it
    for field in ("positions", "yaw", "joint_angles", "commanded", "torques"):
        assert np.array_equal(getattr(ra, field), getattr(rb, field)), field
    assert wa.collisions() and len(wa.collisions()) == len(wb.collisions())   # contacts happened
    static = wa.space.static_body
    assert tuple(static.position) == (0.25, -0.125) and static.angle == 0.0
    assert static.torque == 0.0


def test_direct_batch_calls_give_the_public_batch_api_s_numbers(monkeypatch):
    # the batch calls made once (_BatchIO) read and write the same records as pymunk.batch's
    # get_space_bodies/set_space_bodies: the same trajectory bit for bit, alone and in a world
    # with walls (the static body's record), and after the space changed under a bound snake
    import pymunk

    from snakelab.sim2d import World
    from snakelab.sim2d import snake as snake_module

    if not snake_module._DIRECT:
        pytest.skip("this pymunk has no Buffer._float_arr: the public batch API is used")

    def walled():
        w = World()
        w.add_wall([(-4.0, 0.9), (4.0, 0.9)], height=1.0)
        w.add_cylinder((-2.0, -1.0), radius=0.3)
        return w.add_snake(head_pose=(0.0, 0.0, 0.5))

    def run(make):
        sim = make()
        a = _drive(sim, 300)
        extra = pymunk.Body(1.0, 1.0)
        sim.space.add(extra)                              # per-body access while it is there
        _drive(sim, 50)
        sim.space.remove(extra)                           # bound again, new records
        return sim, _drive(sim, 300), a

    for make in (Snake2D, walled):
        fast, rec, first = run(make)
        assert fast._io is not None and fast._bound is not None
        monkeypatch.setattr(snake_module, "_DIRECT", False)
        slow, ref, ref_first = run(make)
        monkeypatch.setattr(snake_module, "_DIRECT", True)
        assert slow._io is None
        assert np.array_equal(first.positions, ref_first.positions)
        for field in ("positions", "yaw", "joint_angles", "commanded", "torques"):
            assert np.array_equal(getattr(rec, field), getattr(ref, field)), field


def _walled():
    from snakelab.sim2d import World

    w = World()
    w.add_wall([(-4.0, 0.9), (4.0, 0.9)], height=1.0)
    w.add_cylinder((-2.0, -1.0), radius=0.3)
    w.add_snake(head_pose=(0.0, 0.0, 0.5))
    return w


def test_compiled_step_equals_the_batch_calls(monkeypatch):
    # the step as one compiled call into pymunk's C library (_physics_step) gives the
    # trajectory, the record and the contact log (times included: the clock the callbacks
    # read advances inside it) of the batch calls made from Python, bit for bit
    from snakelab.sim2d import snake as snake_module

    if not snake_module._COMPILED_STEP:
        pytest.skip("no compiled step here (numba or this pymunk's internals missing)")
    runs = []
    for compiled in (True, False):
        monkeypatch.setattr(snake_module, "_COMPILED_STEP", compiled)
        w = _walled()
        rec = _drive(w.snake, 900)
        assert (w.snake._kernel is not None) == compiled
        runs.append((rec, [(c.t, c.module, c.object_id, c.kind) for c in w.contacts],
                     w.snake.time))
    (a, ca, ta), (b, cb, tb) = runs
    for field in ("t", "positions", "yaw", "joint_angles", "commanded", "torques"):
        assert np.array_equal(getattr(a, field), getattr(b, field)), field
    assert ca and ca == cb and ta == tb


def test_compiled_step_runs_what_a_callback_defers(monkeypatch):
    # a collision callback's post-step callback and its removal of a shape run right after
    # the step that registered them, seeing the clock as pymunk's Space.step leaves it, and
    # the record is the same as with the batch calls made from Python
    import pymunk

    from snakelab.sim2d import snake as snake_module
    from snakelab.sim2d.world import OBJECT_COLLISION_TYPE, SNAKE_COLLISION_TYPE

    if not snake_module._COMPILED_STEP:
        pytest.skip("no compiled step here (numba or this pymunk's internals missing)")

    def run():
        w = _walled()
        ran = []
        marker = pymunk.Circle(w.space.static_body, 0.01, (50.0, 50.0))
        w.space.add(marker)

        def begin(arbiter, space, data):
            space.add_post_step_callback(lambda sp, key: ran.append(w.snake.time), "once")
            if marker in space.shapes:
                space.remove(marker)              # deferred: the space is locked in a step

        w.space.on_collision(SNAKE_COLLISION_TYPE, OBJECT_COLLISION_TYPE, begin=begin)
        rec = _drive(w.snake, 900)
        assert marker not in w.space.shapes
        return ran, rec, w.snake._kernel is not None

    ran, rec, compiled = run()
    monkeypatch.setattr(snake_module, "_COMPILED_STEP", False)
    ref, ref_rec, plain = run()
    assert compiled and not plain and len(ran) > 3 and ran == ref
    for field in ("t", "positions", "yaw", "joint_angles", "commanded", "torques"):
        assert np.array_equal(getattr(rec, field), getattr(ref_rec, field)), field


def test_snake_copies_and_pickles():
    import copy
    import pickle

    sim = Snake2D()
    twins = [copy.deepcopy(sim), pickle.loads(pickle.dumps(sim))]
    a = _drive(sim, 200)
    for twin in twins:
        assert np.array_equal(_drive(twin, 200).positions, a.positions)
        assert twin._bound is not None                   # bound to its own space's bodies


def test_bad_commands_leave_the_snake_untouched():
    sim = Snake2D()
    _drive(sim, 20)
    before = sim.positions, sim.time
    for bad in (np.full(8, np.nan), np.r_[np.zeros(7), 2.0]):
        with pytest.raises(ValueError):
            sim.step(bad)
    with pytest.raises(ValueError, match="rates"):
        sim.step(np.zeros(8), rates=np.r_[np.zeros(7), np.inf])
    assert np.array_equal(sim.positions, before[0]) and sim.time == before[1]


@pytest.mark.parametrize("kwargs, name", [
    (dict(n_modules=2), "n_modules"), (dict(module_mass=0.0), "module_mass"),
    (dict(dt=0.5), "dt"), (dict(torque_limit=-1.0), "torque_limit"),
    (dict(friction_lateral=float("nan")), "friction_lateral"),
])
def test_snake_params_validate(kwargs, name):
    with pytest.raises(ValueError, match=name):
        SnakeParams(**kwargs)


MAX_BIAS = gait.bias_for_radius(1.0, math.radians(60), 2 * math.pi / 9, 8, 0.35)


def _check_stable(amplitude_deg, frequency_hz, bias_fraction, phase_lag):
    a = math.radians(amplitude_deg)
    bias = bias_fraction * min(MAX_BIAS, math.pi / 2 - a)
    p = gait.SlitheringParams(amplitude=a, temporal_frequency=2 * math.pi * frequency_hz,
                              phase_lag=phase_lag, bias=bias)
    snake = SnakeParams()
    rec = _run(p, 2.5, snake)
    assert np.all(np.isfinite(rec.positions)) and np.all(np.isfinite(rec.torques))
    # the stop acts once a joint has entered it: by at most one step at the servo's top speed
    slack = snake.servo_max_speed * snake.dt + 0.005
    assert np.abs(rec.joint_angles).max() <= snake.joint_limit + slack
    assert np.abs(rec.torques).max() <= snake.torque_limit * (1 + 1e-9)
    speed = np.linalg.norm(np.diff(rec.head_xy, axis=0), axis=1).max() / snake.dt
    assert speed < 10.0                               # m/s: no blow-up


@settings(max_examples=12, deadline=None)
@given(amplitude_deg=st.floats(0.0, 60.0), frequency_hz=st.floats(0.0, 2.0),
       bias_fraction=st.floats(-1.0, 1.0), phase_lag=st.floats(0.2, 1.2))
def test_stable_over_the_validated_gait_range(amplitude_deg, frequency_hz, bias_fraction, phase_lag):
    _check_stable(amplitude_deg, frequency_hz, bias_fraction, phase_lag)


@pytest.mark.xfail(strict=True, reason="known limit: when the body jack-knifes, the load drives a "
                   "joint into its stop at 8–15 rad/s (servo top speed 6.3 rad/s), and the stop, "
                   "active from the next step, lets it 2.2–3.4° past the limit; found by "
                   "hypothesis once and in 2 of 400 random gaits")
@pytest.mark.parametrize("case", [(44.0, 0.75, 0.75, 0.25), (58.0, 1.75, 0.75, 0.68),
                                  (50.0, 0.97, 0.67, 0.36)])
def test_known_stop_overshoots(case):
    _check_stable(*case)


def test_drawing_helpers(tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    rec = _run(gait.SlitheringParams(), 1.0)
    ax = plot_top_view(rec, snapshots=2)
    ax.figure.savefig(tmp_path / "top.png")
    assert (tmp_path / "top.png").stat().st_size > 1000
    anim = animate(rec, fps=10, max_frames=5)
    html = anim.to_jshtml()
    assert "<script" in html
    with pytest.raises(ValueError, match="trajectory"):
        plot_top_view(rec, trajectory="tail")


def test_animation_html_needs_no_network():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation

    from snakelab.sim2d import PLAYER_GLYPHS, animation_html

    fig, ax = plt.subplots()
    line, = ax.plot([0, 1])
    anim = FuncAnimation(fig, lambda i: (line,), frames=3)
    html = animation_html(anim, default_mode="once")
    plt.close(fig)
    assert "http" not in html and "font-awesome" not in html and 'class="fa' not in html
    assert PLAYER_GLYPHS["fa-play"] in html and 'title="Play"' in html
    with pytest.raises(TypeError, match="animation"):
        animation_html("not an animation")


def test_animation_html_draws_each_frame_once_and_the_same_frames():
    """The idle redraw after each frame and savefig's dry run for tight_layout's placeholder
    engine are skipped: fewer draws, the same PNGs as to_jshtml, the figure as it was."""
    import re

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation

    from snakelab.sim2d import animation_html

    def make():
        fig, ax = plt.subplots()
        line, = ax.plot([0, 1])
        title = ax.set_title("")

        def update(i):
            line.set_ydata([0, i])
            title.set_text(f"frame {i}")
            return line, title

        fig.tight_layout()
        draws = []
        fig.canvas.mpl_connect("draw_event", lambda event: draws.append(1))
        return fig, FuncAnimation(fig, update, frames=3), draws

    fig, anim, draws = make()
    engine, idle = fig.get_layout_engine(), fig.canvas.draw_idle
    html = animation_html(anim, default_mode="once")
    assert fig.get_layout_engine() is engine and fig.canvas.draw_idle == idle
    fig_plain, anim_plain, draws_plain = make()
    plain = anim_plain.to_jshtml(default_mode="once")
    plt.close(fig)
    plt.close(fig_plain)
    png = re.compile(r'data:image/png;base64,([^"]+)"')
    assert png.findall(html) == png.findall(plain) and len(png.findall(html)) == 3
    assert 0 < len(draws) < len(draws_plain)
