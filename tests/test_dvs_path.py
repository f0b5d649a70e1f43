"""The fast code of the DVS path against its reference: the compiled camera/DVS kernels
(snakelab.sim2d._render) against the numpy renderer, the event encoder's shortcut for integer
frames against its checked path, the maze's one-point memo against a fresh search.

The fast code must give bit-identical frames, depth maps, events, pooled states and, through
them, whole training runs: every comparison here is ``array_equal``, never a tolerance.
``_render.FAST = False`` runs the numpy code (what the package does without numba).
"""

import math

import numpy as np
import pytest

from snakelab.coding import DVSEncoder
from snakelab.sim2d import (DVS, Camera, CameraParams, DVSSensorParams, EightMaze, World,
                            log_intensity, luminance, red_mask)
from snakelab.sim2d import _render
from snakelab.sim2d.scenes import eight_maze
from snakelab.tasks.scenes import obstacle_training, tracking_arena, two_rooms

needs_numba = pytest.mark.skipif(_render.ENGINE != "numba",
                                 reason="numba not installed: only the numpy renderer runs")


@pytest.fixture
def numpy_path(monkeypatch):
    """A function that runs ``fn()`` with the numpy renderer."""
    def run(fn):
        monkeypatch.setattr(_render, "FAST", False)
        try:
            return fn()
        finally:
            monkeypatch.setattr(_render, "FAST", True)
    return run


def _maze_poses(height: float) -> tuple[World, list]:
    """The maze with walls ``height`` m high and poses: along the corridor, turned, 0.15 m from
    a wall facing it, grazing it, in a turn, and random ones inside the corridor."""
    world, maze = eight_maze(height), EightMaze()
    x, y, yaw = maze.start_pose(1)
    nx, ny = -math.sin(yaw), math.cos(yaw)                        # left of travel
    poses = [(x, y, yaw), (x, y, yaw + 0.7), (x, y, yaw + math.pi)]
    for off, turn in ((2.3, math.pi / 2), (2.3, 0.2), (-2.3, -math.pi / 2), (-2.2, -0.05),
                      (1.9, 1.2)):
        poses.append((x + off * nx, y + off * ny, yaw + turn))
    rng = np.random.default_rng(7)
    while len(poses) < 40:
        p = (rng.uniform(-40, 40), rng.uniform(-40, 40), rng.uniform(-math.pi, math.pi))
        if abs(maze.signed_distance(np.array(p[:2]))) < 2.3:
            poses.append(p)
    return world, poses


def _walls_world() -> World:
    """Walls of different heights one behind the other (occlusion; more hits per column than
    the camera keeps layers), a low wall close by, a box and cylinders."""
    w = World()
    for i, h in enumerate((0.3, 0.8, 1.6, 0.5, 2.5, 1.0, 3.0, 0.2, 4.0, 1.2)):
        w.add_wall([(2.0 + 1.5 * i, -3.0 + 0.3 * i), (2.0 + 1.5 * i, 3.0 - 0.2 * i)], height=h,
                   color=(0.3 + 0.05 * i, 0.6, 0.9 - 0.05 * i))
    w.add_wall([(1.0, -0.5), (1.0, -4.0)], height=0.4)
    w.add_box((0.6, 1.5), size=(0.4, 0.8), yaw=0.3, height=0.7)
    w.add_cylinder((3.0, 0.5), radius=0.4, height=1.8)           # in front of the walls
    w.add_cylinder((1.6, -1.2), radius=0.25, height=0.3)
    w.add_cylinder((8.0, 1.0), radius=1.0, height=5.0)           # between them
    return w


@needs_numba
@pytest.mark.parametrize("height", [0.5, 2.0, 3.0])
@pytest.mark.parametrize("size", [64, 128])
@pytest.mark.parametrize("texture_filter", ["point", "area"])
def test_camera_frames_equal_the_numpy_ones_in_the_maze(height, size, texture_filter, numpy_path):
    world, poses = _maze_poses(height)
    cam = Camera(CameraParams(width=size, height=size, texture_filter=texture_filter,
                              stripe=1.0 if texture_filter == "area" else 0.5))
    compiled = 0
    for pose in poses:
        img = cam.render(world, pose)
        depth = cam.last_depth
        compiled += cam._render_compiled(world.geometry(), cam.optical_centre(pose)) is not None
        ref = numpy_path(lambda: cam.render(world, pose))
        assert img.dtype == ref.dtype == np.float32
        assert np.array_equal(img, ref), pose
        assert np.array_equal(depth, cam.last_depth), pose
    assert compiled == len(poses)                  # the kernels drew them all (no fallback)


@needs_numba
@pytest.mark.parametrize("params", [CameraParams(), CameraParams(texture_filter="area"),
                                    CameraParams(width=96, height=40,
                                                 max_layers=2, cap=0.2),
                                    CameraParams(width=33, height=17, fov=2.0,
                                                 mount_height=0.6, max_depth=9.0)])
def test_camera_frames_equal_with_occlusion_cylinders_few_layers_and_a_ball(params, numpy_path):
    rng = np.random.default_rng(3)
    cam = Camera(params)
    scenes = [tracking_arena(), obstacle_training(), two_rooms()]
    for w in scenes:
        w.update_target(4.0)
    for world in (_walls_world(), *scenes):
        compiled = 0
        for _ in range(25):
            pose = (rng.uniform(-1.5, 1.5), rng.uniform(-2.0, 2.0), rng.uniform(-1.2, 1.2))
            img, depth = cam.render(world, pose), cam.last_depth
            compiled += cam._render_compiled(world.geometry(), cam.optical_centre(pose)) is not None
            ref = numpy_path(lambda: cam.render(world, pose))
            assert np.array_equal(img, ref) and np.array_equal(depth, cam.last_depth), pose
        assert compiled == 25


@needs_numba
def test_equal_depths_fall_back_to_the_numpy_order(numpy_path):
    # two coincident walls: every ray hits both at the same depth, the numpy sort decides
    w = World()
    w.add_wall([(3.0, -5.0), (3.0, 5.0)], height=1.0, color=(0.9, 0.2, 0.2))
    w.add_wall([(3.0, -5.0), (3.0, 5.0)], height=1.0, color=(0.2, 0.2, 0.9))
    cam = Camera()
    assert cam._render_compiled(w.geometry(), cam.optical_centre((0.0, 0.0, 0.0))) is None
    img = cam.render(w, (0.0, 0.0, 0.0))
    assert np.array_equal(img, numpy_path(lambda: cam.render(w, (0.0, 0.0, 0.0))))


@needs_numba
def test_numpy_float32_parameters_use_the_numpy_code():
    cam = Camera(CameraParams(mount_height=np.float32(0.15)))
    assert cam._render_compiled(eight_maze().geometry(), (0.0, 0.0, 0.0)) is None


@needs_numba
@pytest.mark.parametrize("height", [0.5, 2.0, 3.0])
def test_luminance_and_log_intensity_equal_the_numpy_ones(height, numpy_path):
    world, poses = _maze_poses(height)
    dvs = DVS()
    cam = dvs.camera
    for pose in poses:
        _, depth, lum = cam._render_compiled(world.geometry(), cam.optical_centre(pose), lum=True)
        img = numpy_path(lambda: cam.render(world, pose))
        assert lum.dtype == np.float32 and np.array_equal(lum, luminance(img)), pose
        assert np.array_equal(depth, cam.last_depth)
        dvs.step(world, pose)
        assert np.array_equal(dvs._prev_log, log_intensity(img, dvs.params.eps))


def _dvs_run(world, poses, params=None):
    dvs, enc = DVS(params), DVSEncoder()
    events, rates, counts, logs = [], [], [], []
    for pose in poses:
        ev = dvs.step(world, pose)
        enc.add(ev)
        events.append(ev)
        logs.append(dvs._prev_log)
        counts.append(enc.counts())
        rates.append(enc.rates())
    return events, counts, rates, logs


@needs_numba
@pytest.mark.parametrize("height", [0.5, 3.0])
def test_dvs_events_and_pooled_state_equal_the_numpy_ones(height, numpy_path):
    world, maze = eight_maze(height), EightMaze()
    x, y, yaw = maze.start_pose(1)
    k = np.arange(60)
    # slithering along the corridor, then swinging towards the left wall until 0.2 m from it
    drift = np.minimum(0.04 * k, 2.3)
    poses = np.column_stack([x + 0.03 * k * math.cos(yaw) - drift * math.sin(yaw),
                             y + 0.03 * k * math.sin(yaw) + drift * math.cos(yaw),
                             yaw + 0.4 * np.sin(0.3 * k) + 0.01 * k])
    for params in (None, DVSSensorParams(threshold=0.05, eps=0.01)):
        fast = _dvs_run(world, poses, params)
        ref = numpy_path(lambda: _dvs_run(world, poses, params))
        for a, b in zip(fast, ref):
            assert all(np.array_equal(u, v) for u, v in zip(a, b))
        assert fast[0][-1].dtype == np.int8
        assert sum(int(np.abs(e).sum()) for e in fast[0]) > 10_000    # events to compare


@needs_numba
def test_dvs_events_equal_among_walls_boxes_and_cylinders(numpy_path):
    world = _walls_world()
    poses = [(-0.5 + 0.05 * i, 0.4 * math.sin(0.2 * i), 0.3 * math.sin(0.15 * i))
             for i in range(40)]
    fast = _dvs_run(world, poses)
    ref = numpy_path(lambda: _dvs_run(world, poses))
    for a, b in zip(fast, ref):
        assert all(np.array_equal(u, v) for u, v in zip(a, b))
    assert sum(int(np.abs(e).sum()) for e in fast[0]) > 10_000


@needs_numba
def test_dvs_with_a_ball_and_a_float64_threshold(numpy_path):
    arena = tracking_arena()
    x, y, yaw = arena.extras["start_pose"]
    poses = [(x + 0.02 * i, y, yaw + 0.05 * math.sin(i)) for i in range(20)]

    def run():
        out = []
        for i, p in enumerate(poses):
            arena.update_target(0.05 * i)
            out.append(dvs.step(arena, p))
        return out

    for thr in (0.15, np.float64(0.15)):
        dvs = DVS(DVSSensorParams(threshold=thr))
        fast = run()
        dvs = DVS(DVSSensorParams(threshold=thr))
        ref = numpy_path(run)
        assert all(np.array_equal(a, b) for a, b in zip(fast, ref))


@needs_numba
def test_interpreted_kernels_give_the_compiled_frames(monkeypatch):
    """The kernels' Python source (what runs without numba) gives the compiled numbers."""
    world, poses = _maze_poses(1.0)
    cam = Camera(CameraParams(width=20, height=14))
    fast = [cam._render_compiled(world.geometry(), cam.optical_centre(p), lum=lum)
            for p in poses[:6] for lum in (False, True)]
    for name in ("segment_layers", "fog_exponent", "fill_frame"):
        monkeypatch.setattr(_render, name, getattr(_render, name).py_func)
    slow = [cam._render_compiled(world.geometry(), cam.optical_centre(p), lum=lum)
            for p in poses[:6] for lum in (False, True)]
    for a, b in zip(fast, slow):
        for u, v in zip(a, b):
            assert (u is None and v is None) or np.array_equal(u, v)
    a, b = np.float32([[0.0, 0.3], [-0.3, 0.1]]), np.zeros((2, 2), np.float32)
    e1, e2 = np.empty((2, 2), np.int8), np.empty((2, 2), np.int8)
    _render.polarity.py_func(a, b, np.float32(0.15), e1)
    _render.polarity(a, b, np.float32(0.15), e2)
    assert np.array_equal(e1, e2) and e1.tolist() == [[0, 1], [-1, 0]]


@needs_numba
def test_wall_following_training_is_the_same_with_the_numpy_renderer(numpy_path):
    from snakelab.tasks.wall_following import train_wall_following

    fast = train_wall_following(150, 3, weights_every=25)
    ref = numpy_path(lambda: train_wall_following(150, 3, weights_every=25))
    assert np.array_equal(fast.weights, ref.weights)
    assert np.array_equal(fast.weight_steps, ref.weight_steps)
    assert [(e["steps"], e["mean_abs_distance"]) for e in fast.episodes] == \
        [(e["steps"], e["mean_abs_distance"]) for e in ref.episodes]
    assert not np.array_equal(fast.weights[0], fast.weights[-1])       # it learned something


def test_encoder_takes_integer_frames_as_the_checked_float_ones():
    rng = np.random.default_rng(5)
    frames = rng.integers(-1, 2, (14, 128, 128))
    for dtype in (np.int8, np.int16, np.int32, np.uint8, np.bool_):
        fast, checked = DVSEncoder(), DVSEncoder()
        for f in frames:
            f = np.abs(f).astype(dtype) if dtype in (np.uint8, np.bool_) else f.astype(dtype)
            fast.add(f)
            checked.add(f.astype(float))                 # through check.array
            assert np.array_equal(fast.counts(), checked.counts())
            assert np.array_equal(fast.rates(), checked.rates())
    enc = DVSEncoder()
    enc.add(np.zeros((128, 128), np.int8))
    with pytest.raises(ValueError, match="shape"):
        enc.add(np.zeros((64, 128), np.int8))
    with pytest.raises(ValueError, match="shape"):
        enc.add(np.zeros((2, 128, 128), np.int8))
    with pytest.raises(ValueError, match="finite"):
        enc.add(np.full((128, 128), np.nan))


def test_maze_one_point_memo_gives_the_search_result():
    maze = EightMaze()
    rng = np.random.default_rng(9)
    pts = rng.uniform(-30, 30, (60, 2))
    fresh = EightMaze()
    for p in np.repeat(pts, 2, axis=0):                  # each point twice, then the next one
        assert np.array_equal(maze.signed_distance(p), fresh.signed_distance(p[None])[0])
        assert np.array_equal(maze.progress(p, -1), fresh.progress(p[None], -1)[0])
        assert np.array_equal(maze.progress(tuple(p)), fresh.progress(p[None])[0])
        assert maze.signed_distance(p).shape == () and maze.signed_distance(p[None]).shape == (1,)


@needs_numba
@pytest.mark.parametrize("params", [CameraParams(), CameraParams(width=33, height=17, fov=2.0,
                                                                 mount_height=0.6)])
def test_the_ball_s_kernel_draws_the_numpy_pixels(params, numpy_path):
    # poses that look at the ball from 0.25 to 4 m, the ball off-centre, cut by the border or
    # behind a wall: the compiled ball (_render.ball) gives the numpy code's image and depth
    rng = np.random.default_rng(11)
    cam = Camera(params)
    for world in (tracking_arena(), obstacle_training()):
        world.update_target(3.0)
        bx, by = world.target_xy
        seen = 0
        for _ in range(60):
            dist, bearing = rng.uniform(0.25, 4.0), rng.uniform(-np.pi, np.pi)
            x, y = bx - dist * np.cos(bearing), by - dist * np.sin(bearing)
            pose = (x, y, bearing + rng.uniform(-0.6, 0.6))
            img, depth = cam.render(world, pose), cam.last_depth.copy()
            ref = numpy_path(lambda: cam.render(world, pose))
            assert np.array_equal(img, ref) and np.array_equal(depth, cam.last_depth), pose
            seen += bool(red_mask(img).any())
        assert seen > 30                                  # the ball was drawn in most frames


@needs_numba
def test_red_mask_kernel_equals_the_numpy_mask(numpy_path):
    # float32 frames (the camera's) go through _render.red_mask: the numpy mask, NaN and
    # infinite channels, values at a threshold that float32 rounds, and ties at R = 2·max(G, B)
    rng = np.random.default_rng(2)
    img = rng.uniform(0.0, 1.0, (40, 50, 3)).astype(np.float32)
    img[0, :3] = [[np.nan, 0.0, 0.0], [0.9, np.nan, 0.1], [0.9, 0.1, np.inf]]
    img[1, :2] = [[np.float32(0.3), 0.0, 0.0], [0.8, 0.4, 0.1]]
    img[2:, :10, 1:] = img[2:, :10, :1] / 2
    for threshold in (0.5, 0.3, 0.0, -1.0, 0.7):
        fast = red_mask(img, threshold)
        ref = numpy_path(lambda: red_mask(img, threshold))
        assert fast.dtype == bool and np.array_equal(fast, ref), threshold
    strided = img[:, ::2]                                 # not contiguous: the numpy code
    assert np.array_equal(red_mask(strided, 0.5), numpy_path(lambda: red_mask(strided, 0.5)))
