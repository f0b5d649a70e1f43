"""Tests of worlds: scene objects in pymunk, contacts, target paths, ready-made scenes."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from snakelab import gait
from snakelab.control import SlitheringController
from snakelab.sim2d import SnakeParams
from snakelab.sim2d.world import World
from snakelab.tasks.tracks import (PolylinePath, SinePath, double_sine, ladder_path, training_sine,
                                   zigzag_path)


# -- objects and contacts ------------------------------------------------------------------------
def test_geometry_flattens_objects():
    w = World()
    wall = w.add_wall([(0, 0), (1, 0), (1, 1)], height=0.5)
    room = w.add_wall([(0, 0), (2, 0), (2, 2)], closed=True)
    box = w.add_box((5, 5), (1.0, 0.5), yaw=0.3, height=0.4)
    cyl = w.add_cylinder((3, 3), 0.25, height=2.0)
    g = w.geometry()
    assert g.segments.shape == (2 + 3 + 4, 4)
    assert g.segment_object.tolist() == [wall] * 2 + [room] * 3 + [box] * 4
    assert g.segment_height.tolist() == [0.5] * 2 + [1.0] * 3 + [0.4] * 4
    assert g.circles.tolist() == [[3.0, 3.0, 0.25]] and g.circle_object.tolist() == [cyl]
    # the box outline has the right side lengths
    e = g.segments[5:, 2:] - g.segments[5:, :2]
    assert np.allclose(np.sort(np.hypot(*e.T)), [0.5, 0.5, 1.0, 1.0])


@pytest.mark.parametrize("bad", [dict(points=[(0, 0)]), dict(points=[(0, 0), (0, 0)]),
                                 dict(points=[(0, 0), (1, 0)], height=0.0),
                                 dict(points=[(0, 0), (1, 0)], color=(2, 0, 0))])
def test_bad_walls_raise(bad):
    with pytest.raises(ValueError):
        World().add_wall(**bad)


def test_no_contacts_in_free_space():
    w = World()
    w.add_wall([(5.0, -5.0), (5.0, 5.0)])
    snake = w.add_snake(SnakeParams(), head_pose=(0.0, 0.0, 0.0))
    for _ in range(50):
        w.step(np.zeros(snake.n_joints))
    assert w.contacts == [] and not w.in_contact


def test_snake_bumps_into_wall_and_is_stopped():
    wall_x = 1.2
    w = World()
    # long enough that the snake cannot slither around its end within the 6 s
    wall = w.add_wall([(wall_x, -20.0), (wall_x, 20.0)], height=0.5, thickness=0.05)
    snake = w.add_snake(SnakeParams(), head_pose=(0.0, 0.0, 0.0))
    ctrl = SlitheringController(gait.SlitheringParams(amplitude=math.radians(30)))
    max_x = -np.inf
    for _ in range(1200):
        w.step(*ctrl(snake.time, snake))
        max_x = max(max_x, snake.positions[:, 0].max())
    hits = w.collisions()
    assert hits, "the snake should reach the wall"
    first = hits[0]
    assert first.object_id == wall and first.module in (0, 1)       # head first
    assert 0.0 < first.t <= snake.time
    # the static wall holds: no module centre passes it
    assert max_x < wall_x


def test_contact_with_obstacle_reports_module_object_and_time():
    w = World()
    w.add_wall([(9.0, -1.0), (9.0, 1.0)])
    cyl = w.add_cylinder((-1.2, 0.0), radius=0.2)     # under modules 3-4 of the straight body
    snake = w.add_snake(head_pose=(0.0, 0.0, 0.0))
    w.step(np.zeros(snake.n_joints))
    begun = {(c.module, c.object_id) for c in w.collisions()}
    assert (3, cyl) in begun
    assert all(c.t == pytest.approx(snake.params.dt) for c in w.collisions())
    assert w.in_contact


def test_world_refuses_second_snake_and_step_without_snake():
    w = World()
    with pytest.raises(RuntimeError):
        w.step(np.zeros(8))
    w.add_snake()
    with pytest.raises(RuntimeError):
        w.add_snake()


def test_target_moves_with_the_snake_clock():
    w = World()
    path = training_sine(speed=0.5)
    w.set_target(path)
    snake = w.add_snake(head_pose=(-1.0, 0.0, 0.0))
    for _ in range(100):
        w.step(np.zeros(snake.n_joints))
    assert snake.time == pytest.approx(0.5)
    assert np.allclose(w.target_xy, path(0.5))
    w.advance(1.0)
    assert np.allclose(w.target_xy, path(1.5))


def test_target_path_is_evaluated_when_asked_not_per_physics_step():
    calls = []

    def path(t):
        calls.append(t)
        return np.array([0.3 * t, np.sin(t)])

    w = World()
    w.set_target(path)
    snake = w.add_snake(head_pose=(-1.0, 0.0, 0.0))
    calls.clear()
    for _ in range(40):
        w.step(np.zeros(snake.n_joints))
    assert calls == []                                   # the ball is not a body
    xy = w.target_xy
    assert np.array_equal(xy, path(snake.time)) and w.time == snake.time
    calls.clear()
    xy2, radius, _, _ = w.target_state()
    assert calls == [] and np.array_equal(xy, xy2)       # remembered until the clock moves
    xy2[0] = 99.0                                        # callers get copies
    assert w.target_xy[0] != 99.0
    w.advance(0.5)
    assert np.array_equal(w.target_xy, path(snake.time + 0.5))
    w.set_target(start=(2.0, 3.0))                       # a new ball is seen at once
    assert np.array_equal(w.target_xy, [2.0, 3.0])


# -- paths ------------------------------------------------------------------------------------
def test_training_sine_matches_eq_6_1_after_straight_part():
    p = SinePath(speed=0.3, amplitude=2.0, half_period=10.0, straight=4.0, side=-1)
    t = np.linspace(0, 40, 401)
    xy = p(t)
    assert xy.shape == (401, 2)
    assert np.allclose(xy[:, 0], 0.3 * t)
    assert np.all(xy[t <= 4.0, 1] == 0.0)
    assert xy[:, 1].min() == pytest.approx(-2.0) and xy[:, 1].max() == pytest.approx(2.0)
    assert p(9.0)[1] == pytest.approx(-2.0)               # first bend goes right for s = −1
    assert np.allclose(p.mirrored()(t)[:, 1], -xy[:, 1])
    d = double_sine(amplitude=2.0, half_period=10.0, straight=4.0)
    assert d(4.0 + 2.5)[1] == pytest.approx(2.0)          # peak after τ/4 of the halved period


@settings(max_examples=20, deadline=None)
@given(st.floats(0.1, 2.0), st.floats(-math.pi, math.pi))
def test_polyline_paths_move_at_constant_speed(speed, heading):
    for make in (zigzag_path, ladder_path):
        p = make(speed=speed, amplitude=1.0, wavelength=6.0, n_waves=2, heading=heading)
        assert np.allclose(p(0.0), (0.0, 0.0))
        t = np.linspace(0, p.duration, 2001)
        step = np.linalg.norm(np.diff(p(t), axis=0), axis=1)
        # chords never exceed the arc; they equal it away from corners
        assert step.max() <= speed * (t[1] - t[0]) + 1e-9
        assert np.median(step) == pytest.approx(speed * (t[1] - t[0]))
        assert np.allclose(p(p.duration + 10.0), p.vertices[-1])


def test_zigzag_and_ladder_shapes():
    z = zigzag_path(amplitude=1.5, wavelength=8.0, n_waves=3, straight=2.0)
    v = z.vertices
    assert np.allclose(v[:2], [[0, 0], [2, 0]])          # straight start
    assert np.allclose(np.abs(v[2:-1, 1]), 1.5)
    assert np.allclose(np.diff(v[2:-1, 0]), 4.0)         # peaks half a wavelength apart
    lad = ladder_path(amplitude=1.0, wavelength=4.0, n_waves=2, straight=1.0)
    e = np.diff(lad.vertices, axis=0)
    assert np.all((e[:, 0] == 0) | (e[:, 1] == 0))       # only axis-aligned runs: 90° corners
    assert set(np.round(lad.vertices[:, 1], 9)) == {-1.0, 0.0, 1.0}
    m = lad.mirrored()
    assert np.allclose(m.vertices[:, 1], -lad.vertices[:, 1])


def test_polyline_path_validation():
    with pytest.raises(ValueError):
        PolylinePath([(0, 0)])
    with pytest.raises(ValueError):
        PolylinePath([(0, 0), (0, 0), (1, 0)])
    with pytest.raises(ValueError, match="speed"):
        PolylinePath([(0, 0), (1, 0)], speed=-1.0)
    with pytest.raises(ValueError, match="side"):
        SinePath(side=0)


# -- scenes -----------------------------------------------------------------------------------
from snakelab.sim2d.scenes import EightMaze, draw_world, eight_maze  # noqa: E402
from snakelab.tasks.scenes import (obstacle_training, target_training, tracking_arena,  # noqa: E402
                                   two_rooms)


def _segment_point_distance(seg, pts):
    a, b = seg[:, None, :2], seg[:, None, 2:]
    e = b - a
    s = np.clip(np.sum((pts[None] - a) * e, axis=2) / np.sum(e * e, axis=2), 0, 1)
    return np.linalg.norm(pts[None] - (a + s[..., None] * e), axis=2).min(axis=0)


SCENES = [tracking_arena, target_training, lambda: target_training(mirrored=True),
          obstacle_training, lambda: obstacle_training(mirrored=True), two_rooms]


@pytest.mark.parametrize("make", SCENES)
def test_scene_paths_stay_clear_of_walls_and_obstacles(make):
    w = make()
    g = w.geometry()
    t = np.linspace(0.0, 120.0, 1500)
    pts = np.asarray(w.target.path(t))
    clear = _segment_point_distance(g.segments, pts)
    if len(g.circles):
        dc = np.linalg.norm(pts[:, None] - g.circles[None, :, :2], axis=2) - g.circles[None, :, 2]
        clear = np.minimum(clear, dc.min(axis=1))
    assert clear.min() > w.target.radius + 0.2
    # a snake at the suggested start pose touches nothing
    snake = w.add_snake(head_pose=w.extras["start_pose"])
    w.step(np.zeros(snake.n_joints))
    assert not w.in_contact


def test_mirrored_scenes_are_mirror_images():
    for make in (target_training, obstacle_training):
        a, b = make(), make(mirrored=True)
        pa, pb = a.target.path(np.linspace(0, 60, 50)), b.target.path(np.linspace(0, 60, 50))
        assert np.allclose(pa[:, 0], pb[:, 0]) and np.allclose(pa[:, 1], -pb[:, 1])
        ga, gb = a.geometry(), b.geometry()
        assert np.allclose(ga.circles[:, 1], -gb.circles[:, 1])
    # target training: two left turns and one right turn (heading changes of the path)
    v = target_training().target.path.vertices
    e = np.diff(v, axis=0)
    turns = np.sign(e[:-1, 0] * e[1:, 1] - e[:-1, 1] * e[1:, 0])
    assert turns.tolist() == [1, 1, 1, 1, -1, -1]          # each 90° turn as two 45° bends


def test_two_rooms_corridor_joins_the_rooms():
    w = two_rooms(room=10.0, corridor_length=6.0, corridor_width=2.5)
    x = np.asarray(w.target.path(np.linspace(0, 300, 3000)))[:, 0]
    assert x.min() < 10.0 and x.max() > 16.0                # visits both rooms
    assert x[-1] < 10.0                                     # and comes back
    # the corridor is open along y ∈ (−1.25, 1.25) at the doors, closed beyond
    from snakelab.sim2d import cast_rays
    d, _ = cast_rays(w.geometry(), [[5.0, 0.0], [5.0, 3.0]], [0.0, 0.0])
    cyl_x = 16.0 + 5.0                                      # obstacle mid right room
    assert d[0] == pytest.approx(cyl_x - 0.5 - 5.0) and d[1] == pytest.approx(5.0)


def test_eight_maze_geometry():
    m = EightMaze()
    assert m.length == pytest.approx(160.0)
    assert np.allclose(m.length_seg, 10.0) and len(m.length_seg) == 16
    # a repr a researcher can read (it was "<… EightMaze object at 0x…>"; found by a newcomer)
    assert repr(m) == "EightMaze(segment=10 m, width=5 m, turn=45°: 16 segments, centre line 160 m)"
    heading = np.arctan2(m.u[:, 1], m.u[:, 0])
    turns = np.round(np.degrees(np.angle(np.exp(1j * (np.roll(heading, -1) - heading)))))
    assert turns.tolist() == [-45.0] * 6 + [45.0] * 2 + [-45.0] * 6 + [45.0, 45.0]
    assert np.allclose(m.b[-1], m.a[0])                     # closed
    left, right = m.walls()
    mid = lambda v: 0.5 * (v + np.roll(v, -1, axis=0))     # noqa: E731
    assert np.allclose(m.signed_distance(mid(left)), 2.5)      # walls 2.5 m either side
    assert np.allclose(m.signed_distance(mid(right)), -2.5)
    w = eight_maze(wall_height=0.5)
    assert w.geometry().segments.shape == (32, 4)
    assert np.all(w.geometry().segment_height == 0.5)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 15), st.floats(0.05, 0.95), st.floats(-2.4, 2.4))
def test_eight_maze_signed_distance_and_progress(k, s, off):
    m = EightMaze()
    u = m.u[k]
    normal = np.array([-u[1], u[0]])                        # left of travel
    p = m.a[k] + s * 10.0 * u + off * normal
    # near a corner the nearest point may lie on the neighbouring segment: stay mid-segment
    if min(s, 1 - s) * 10.0 > abs(off) * math.tan(math.pi / 8) + 1e-6:
        assert m.signed_distance(p) == pytest.approx(off, abs=1e-9)
        assert m.progress(p) == pytest.approx((10.0 * k + 10.0 * s) / 160.0, abs=1e-9)
        assert m.progress(p, direction=-1) == pytest.approx(1.0 - (10.0 * k + 10.0 * s) / 160.0)


def test_eight_maze_progress_increases_along_a_lap():
    m = EightMaze()
    pts = np.vstack([m.a[k] + np.outer(np.linspace(0, 9.9, 10), m.u[k]) for k in range(16)])
    prog = m.progress(pts)
    assert np.all(np.diff(prog) > 0) and prog[0] == 0.0 and prog[-1] < 1.0


@pytest.mark.parametrize("segment, width, turn", [(10.0, 5.0, math.pi / 4), (7.3, 3.1, math.pi / 3),
                                                  (12.0, 6.0, math.pi / 6)])
def test_eight_maze_one_point_gives_the_bits_of_many_points(segment, width, turn):
    # one point (the task's every step) takes the compiled search; a batch takes numpy's: the same
    # distance, side and progress to the bit, on the corners and the segments' middles too
    m = EightMaze(segment, width, turn)
    rng = np.random.default_rng(3)
    pts = np.vstack([rng.uniform(-30, 30, (3000, 2)), m.a, 0.5 * (m.a + m.b),
                     m.a + rng.normal(0.0, 1e-9, m.a.shape)])
    d, prog, back = m.signed_distance(pts), m.progress(pts), m.progress(pts, direction=-1)
    for k, p in enumerate(pts):
        assert m.signed_distance(p) == d[k] and m.progress(p) == prog[k]
        assert m.progress(p, direction=-1) == back[k]
        assert m.signed_distance(p[None])[0] == d[k]


def test_draw_world_with_sensors():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from snakelab.sim2d import Camera, ProximitySensors

    w = obstacle_training()
    w.add_snake(head_pose=w.extras["start_pose"])
    ax = draw_world(w, proximity=ProximitySensors(), camera=Camera())
    n_wall_lines = len(w.geometry().segments)
    assert len(ax.lines) >= n_wall_lines + 5                 # walls + 5 sensor rays (+ path)
    assert len(ax.patches) >= 3                              # obstacle, ball, FOV wedge
    plt.close(ax.figure)


def test_draw_world_shows_the_part_of_the_path_the_scene_was_built_for():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from snakelab.sim2d import draw_world
    from snakelab.tasks import tracking_arena

    w = tracking_arena()
    fig, ax = plt.subplots()
    draw_world(w, ax=ax)
    path_line = next(line for line in ax.get_lines() if line.get_label() == "target path")
    walls_x = np.concatenate([np.asarray(obj.points)[:, 0] for obj in w.objects if hasattr(obj, "points")])
    assert path_line.get_xdata().max() < walls_x.max()
    plt.close(fig)


@pytest.mark.parametrize("path", [lambda t: (0.3 * t, 0.0),
                                  lambda t: (math.cos(t), math.sin(t))])
def test_draw_world_and_plot_paths_take_a_path_written_for_a_scalar_time(path):
    """Found by a probe: set_target documents t -> (x, y), and these two paths, fine for the
    ball, crashed the drawings, which called them with an array of times."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from snakelab.figures import plot_paths
    from snakelab.sim2d import draw_world

    w = World()
    w.set_target(path=path)
    fig, (a, b) = plt.subplots(1, 2)
    draw_world(w, ax=a, path_duration=10.0)
    line = next(ln for ln in a.get_lines() if ln.get_label() == "target path")
    assert len(line.get_xdata()) == 600
    assert line.get_xdata()[-1] == pytest.approx(np.asarray(path(10.0), float)[0])
    plot_paths(b, path, {"head": np.zeros((3, 2))}, duration=10.0)
    plt.close(fig)


def test_a_target_path_that_gives_nan_names_the_path():
    """Found by a probe: a NaN position was taken, then the camera failed with 'cannot convert
    float NaN to integer' and the proximity sensors ignored the ball."""
    with pytest.raises(ValueError, match=r"path\(t\) must return a finite \(x, y\)"):
        World().set_target(path=lambda t: (np.nan, 0.0))
    w = World()
    w.set_target(path=lambda t: (0.0, 0.0) if t < 1.0 else (np.nan, 0.0))
    w.time = 2.0
    with pytest.raises(ValueError, match=r"got \[nan, 0.0\] at t = 2.0 s"):
        _ = w.target_xy


def test_a_target_path_of_the_wrong_shape_names_the_path():
    """Found by trying unseen cases: a path returning 3 numbers failed with numpy's 'cannot
    reshape array of size 3 into shape (2,)'."""
    with pytest.raises(ValueError, match=r"path\(t\) must return \(x, y\)"):
        World().set_target(lambda t: (1.0, 2.0, 3.0))


def test_a_closed_wall_takes_a_bool_and_no_repeated_end_point():
    # closed="no" was taken as True; a closed wall repeating its first point made a segment of
    # length 0 and a divide warning in the camera
    import numpy as np

    from snakelab.sim2d import World

    w = World()
    with pytest.raises(ValueError, match="must not repeat its first point"):
        w.add_wall([(0, 0), (1, 0), (1, 1), (0, 0)], closed=True)
    with pytest.raises(TypeError, match="closed must be a bool, got 'no'"):
        w.add_wall([(0, 0), (1, 0)], closed="no")
    w.add_wall([(0, 0), (1, 0), (1, 1)], closed=np.True_)


def test_drawing_helpers_check_their_counts_and_margins():
    """Found by a probe: bounds(margin=nan) gave NaN bounds, animate(fps=0) an OverflowError
    (fps=−5 was taken), plot_top_view(snapshots=10**6) of a 50-step record drew for minutes."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from snakelab.sim2d import Snake2D, animate, plot_top_view

    w = World()
    w.add_wall([(1.0, 0.0), (2.0, 0.0)])
    with pytest.raises(ValueError, match="margin must be"):
        w.bounds(margin=math.nan)
    rec = Snake2D().run(SlitheringController(gait.SlitheringParams()), 0.25)
    for fps in (0, -5):
        with pytest.raises(ValueError, match="fps must be"):
            animate(rec, fps=fps)
    ax = plot_top_view(rec, snapshots=10**6)
    assert len(ax.patches) <= len(rec.t) * 9
    plt.close(ax.figure)
