"""Wall following (thesis §6.5): the maze's turn angle and the event camera's plain scene."""

import math

import numpy as np
import pytest

from snakelab.coding import DVSEncoder
from snakelab.sim2d import DVS, EightMaze, eight_maze
from snakelab.tasks.wall_following import (WallFollowing, WallFollowingParams,
                                           wall_following_dvs)


# -- the turn angle --------------------------------------------------------------------------
def test_default_maze_is_the_thesis_turn_order():
    m = EightMaze()
    assert m.turns == EightMaze.TURNS and m.turn == pytest.approx(math.pi / 4)
    assert m.length == pytest.approx(160.0) and len(m.vertices) == 16


@pytest.mark.parametrize("k", [2, 3, 4, 5, 6, 8])
def test_turns_of_180_over_k_close_the_maze(k):
    m = EightMaze(turn=math.pi / k)
    n_right = k + 2
    assert m.turns == ((1,) + (-1,) * n_right + (1,)) * 2
    assert len(m.vertices) == 2 * k + 8
    np.testing.assert_allclose(m.b[-1], m.a[0], atol=1e-9)        # the polygon closes
    assert m.length == pytest.approx(10.0 * (2 * k + 8))
    # heading turns by −360° over a lap (one loop with a waist)
    assert sum(m.turns) * math.pi / k == pytest.approx(-2 * math.pi)


@pytest.mark.parametrize("turn", [0.5, math.radians(50), math.pi, 0.0, -math.pi / 4, math.nan])
def test_turn_that_does_not_close_is_refused(turn):
    with pytest.raises(ValueError, match="turn"):
        EightMaze(turn=turn)
    with pytest.raises(ValueError, match="turn"):
        WallFollowingParams(turn=turn)


def test_turn_reaches_world_and_task():
    w = eight_maze(1.0, turn=math.pi / 6)
    assert w.extras["maze"].turn == pytest.approx(math.pi / 6)
    task = WallFollowing(WallFollowingParams(turn=math.pi / 5, segment=8.0, width=4.0))
    assert len(task.maze.vertices) == 18 and task.maze.length == pytest.approx(144.0)


@pytest.mark.parametrize("k, wall", [(2, "left"), (3, "right")])
def test_sharp_turns_make_walls_that_cross(k, wall):
    # 90° turns: the centre line runs over itself; 60° with a 5 m corridor: a wall crosses itself
    with pytest.raises(ValueError, match=f"{wall} wall crosses itself"):
        WallFollowing(WallFollowingParams(turn=math.pi / k))



@pytest.mark.parametrize("k", [2, 3])
def test_the_world_builder_refuses_walls_that_cross(k):
    """EightMaze(turn=180°/k) is a centre line for any k ≥ 2, but at 90° and 60° its walls cross
    at any width: eight_maze (the world with walls) refused nothing and built them crossing;
    it now says so, as WallFollowingParams does."""
    assert len(EightMaze(turn=math.pi / k).vertices) == 2 * k + 8     # the centre line stays
    for width in (5.0, 0.5):
        with pytest.raises(ValueError, match=r"wall crosses itself .*turn=(90|60)°\): at 90° .* k ≥ 4"):
            eight_maze(2.0, width=width, turn=math.pi / k)
    eight_maze(2.0, turn=math.pi / 4)                                  # the thesis's maze

# -- the plain scene -------------------------------------------------------------------------
def _drive(dvs_params, offset, n=110, normalise="fixed", height=2.0, events=None):
    """Event rates along segment 0 of the maze (2 m walls), the head ``offset`` m left of the
    centre line, yawing ± 0.3 rad at 0.2 Hz like a slithering head (n = 110 steps: one period
    after the first 10 frames); returns the (n − 10, 40) rates."""
    from snakelab.coding import DVSEncoderParams

    maze = EightMaze()
    world = eight_maze(height)
    x, y, yaw = maze.start_pose(1)
    nx, ny = -math.sin(yaw), math.cos(yaw)
    dvs, enc = DVS(dvs_params), DVSEncoder(DVSEncoderParams(normalise=normalise))
    out = []
    for k in range(n):
        s = -3.0 + 0.023 * k                                      # 0.46 m/s, 50 ms steps
        pose = (x + s * math.cos(yaw) + offset * nx, y + s * math.sin(yaw) + offset * ny,
                yaw + 0.3 * math.sin(2 * math.pi * 0.2 * k * 0.05))
        ev = dvs.step(world, pose)
        if events is not None:
            events.append(ev)
        enc.add(ev)
        out.append(enc.rates())
    return np.array(out[10:])


def _balance(rates):
    r = rates.reshape(-1, 5, 8)
    return r[:, :, :4].sum(axis=(1, 2)) - r[:, :, 4:].sum(axis=(1, 2))   # left − right half


@pytest.mark.parametrize("scene, normalise", [("plain", "fixed"), ("faces", "window")])
def test_the_variants_tell_which_wall_is_near(scene, normalise):
    # what the learning needs: over a yaw period, the near wall's half of the image has more
    # events; on the fixed scale the inputs stay below saturation
    p = wall_following_dvs(scene)
    assert (p.camera.shading.texture_step == 0.0) == (scene == "plain")
    near_left, near_right = (_drive(p, 1.5, normalise=normalise),
                             _drive(p, -1.5, normalise=normalise))
    assert _balance(near_left).mean() > 0 > _balance(near_right).mean()
    if normalise == "fixed":
        assert (near_left >= 299.9).mean() < 0.1 and (near_right >= 299.9).mean() < 0.1


def test_textured_scene_saturates_the_row_above_the_horizon():
    # why the task does not draw the other tasks' scene: the far walls' fine texture flickers
    # in the 4th input row (image rows 48–63, just above the horizon) and saturates the inputs
    textured = _drive(wall_following_dvs("textured"), 1.5)
    plain = _drive(wall_following_dvs("plain"), 1.5)
    row4 = lambda r: r.reshape(-1, 5, 8)[:, 3].mean()               # noqa: E731
    assert row4(textured) > 2 * row4(plain)
    assert (textured >= 299.9).mean() > 2 * (plain >= 299.9).mean()


def test_a_checkered_floor_makes_events_only_below_the_crop():
    # the "floor" scene (docs/conventions.md#wall-following): the area-sampled 1 m squares
    # of the floor make events only nearer than 0.6 m, in the rows Table A.5's crop removes;
    # beyond, their edges move less than a pixel per frame and the mean changes too little
    ev = {}
    for scene in ("faces", "floor"):
        ev[scene] = []
        _drive(wall_following_dvs(scene), 1.5, events=ev[scene])
        ev[scene] = np.abs(np.array(ev[scene])[1:]).astype(float)
    per_frame = lambda e, a, b: e[:, a:b].sum(axis=(1, 2)).mean()
    assert per_frame(ev["floor"], 0, 64) == per_frame(ev["faces"], 0, 64)
    assert per_frame(ev["floor"], 64, 80) == pytest.approx(per_frame(ev["faces"], 64, 80), rel=0.15)
    assert per_frame(ev["faces"], 80, 128) == 0 and per_frame(ev["floor"], 80, 128) > 50


def test_area_sampled_faces_flicker_less_than_point_sampled_ones():
    from dataclasses import replace

    faces = wall_following_dvs("faces")
    point = replace(faces, camera=replace(faces.camera, texture_filter="point"))
    ev_area, ev_point = [], []
    _drive(faces, 1.5, events=ev_area)
    _drive(point, 1.5, events=ev_point)
    band = lambda ev: np.abs(np.array(ev)[1:, 48:64]).sum(axis=(1, 2)).mean()   # noqa: E731
    assert band(ev_area) < 0.7 * band(ev_point)


def test_faces_put_the_events_where_the_wall_is():
    # Fig. 6.24, §6.5.6.1: events in the top of the frame for 3 m walls, none in the middle
    # area for 0.5 m walls (the level camera's horizon is image row 64)
    def rows(height):
        ev = []
        _drive(wall_following_dvs("faces"), 1.0, height=height, events=ev)
        return np.abs(np.array(ev)[1:]).sum(axis=(0, 2))
    low, high = rows(0.5), rows(3.0)
    assert low[:40].sum() == 0 and low[48:80].sum() > 0.9 * low[:80].sum()
    assert high[:16].sum() > 0.1 * high[:80].sum()


def test_wall_following_dvs_checks_its_input():
    with pytest.raises(TypeError, match="plain"):
        wall_following_dvs(plain=1)
    with pytest.raises(ValueError, match="scene"):
        wall_following_dvs("walls")
    with pytest.raises(ValueError, match="not both"):
        wall_following_dvs("faces", plain=True)
    assert wall_following_dvs(plain=True) == wall_following_dvs("plain")
    assert wall_following_dvs(threshold=0.3).threshold == 0.3
    assert WallFollowingParams().dvs == wall_following_dvs() == wall_following_dvs("faces")


def test_variants_and_defaults():
    from snakelab.coding import DVSEncoderParams
    from snakelab.tasks.wall_following import (WALL_VARIANTS, wall_following_encoder,
                                               wall_following_network, wall_following_stack,
                                               wall_following_variant)

    assert wall_following_encoder().params == DVSEncoderParams(normalise="window")
    stack = wall_following_stack(wall_following_network(0))
    assert stack.pathways["wall-following"].encoder.params.normalise == "window"
    params, enc = wall_following_variant("plain", wall_height=1.0)
    assert params.dvs == wall_following_dvs("plain") and params.wall_height == 1.0
    assert enc.params.normalise == "fixed"
    assert set(WALL_VARIANTS) == {"faces", "plain"}
    with pytest.raises(ValueError, match="name"):
        wall_following_variant("shiny")
    assert "scene 'faces'" in repr(WallFollowing())
    # found by a newcomer: the generated repr of the parameters printed the whole event camera
    # (about 900 characters); it names the scene as WallFollowing's repr does
    text = repr(WallFollowingParams(wall_height=1.5, turn=math.pi / 6))
    assert len(text) < 250 and "turn=30°" in text and "wall_height=1.5" in text
    assert text.endswith("dvs='faces')")
    assert repr(WallFollowingParams(dvs=wall_following_dvs("plain"))).endswith("dvs='plain')")
    assert repr(WallFollowingParams(dvs=wall_following_dvs("faces", threshold=0.3))).endswith(
        "dvs='custom')")


# -- the track length (Table 6.1's length) ----------------------------------------------------
def test_track_length_removes_the_gait_wiggle():
    from snakelab.tasks.wall_following import track_length

    t = np.arange(1000) * 0.05                                       # 50 s of control steps
    x = 0.46 * t
    straight = np.column_stack([x, np.zeros_like(x)])
    assert track_length(straight, 100) == pytest.approx(x[-1], rel=1e-9)
    wiggle = np.column_stack([x, 0.4 * np.sin(2 * math.pi * 0.2 * t)])   # 0.2 Hz: 100 steps
    raw = track_length(wiggle, 1)
    assert raw > 1.2 * x[-1]                                          # the raw path
    assert track_length(wiggle, 100) == pytest.approx(x[-1], rel=0.01)
    assert track_length(wiggle[:1], 100) == 0.0
    with pytest.raises(ValueError, match="window"):
        track_length(wiggle, 0)


def test_task_window_is_one_gait_period():
    task = WallFollowing()
    assert task.track_window == 100                                   # 0.2 Hz, 50 ms steps


# -- the ratchet the textured scene runs into -------------------------------------------------
def _output_counts(plain: bool, steps: int = 800):
    from snakelab.tasks.wall_following import train_wall_following, wall_following_network

    rng = np.random.default_rng(0)
    net = wall_following_network(rng)
    counts, step = [], net.step

    def logged(rates, reward=None):
        c = step(rates, reward)
        counts.append(np.array(c))
        return c

    net.step = logged
    from snakelab.coding import DVSEncoderParams
    from snakelab.tasks.wall_following import EventRateEncoder

    train_wall_following(steps, 0, network=net, weights_every=steps,
                         params=WallFollowingParams(dvs=wall_following_dvs(plain=plain)),
                         encoder=EventRateEncoder(DVSEncoderParams(normalise="fixed")))
    return np.array(counts), np.array(net.weights)


@pytest.mark.slow
def test_plain_scene_keeps_both_outputs_alive_where_the_textured_one_silences_one():
    # textured: the outputs start near n_max = 25 and the reward, moving all of an output's
    # weights together, drives one into a silence (no post spikes: no eligibility, no change)
    tex, _ = _output_counts(False)
    assert tex[:100].mean(axis=0).min() > 15
    assert tex[-200:].mean(axis=0).min() < 1.0
    plain, w = _output_counts(True)
    assert plain[-200:].mean(axis=0).min() > 3.0
    assert np.all(plain.max(axis=0) < 25)


# -- area-sampled wall texture (CameraParams.texture_filter) ----------------------------------
def test_area_sampling_leaves_plain_walls_bit_identical_and_greys_out_far_squares():
    import math

    from snakelab.sim2d import Camera, CameraParams, EightMaze
    from snakelab.sim2d.camera import Shading
    from snakelab.sim2d.scenes import eight_maze

    world, maze = eight_maze(2.0), EightMaze()
    pose = maze.start_pose(1)
    # plain walls on a plain floor (the filter covers the floor's checkerboard too)
    plain = Shading(texture_step=0.0, floor_haze_depth=1e-9)
    a = Camera(CameraParams(width=128, height=128, shading=plain)).render(world, pose)
    b = Camera(CameraParams(width=128, height=128, shading=plain,
                            texture_filter="area")).render(world, pose)
    assert np.array_equal(a, b)
    # a wall far down the corridor: its squares are finer than a pixel; point sampling draws
    # each pixel one square or the other (aliased), area sampling the mean of the squares it
    # covers. The pattern is read against the plain render (pattern = texture_low there).
    sh = Shading()

    def pattern(filt, at):
        cam = Camera(CameraParams(width=128, height=128, stripe=0.25, texture_filter=filt))
        flat = Camera(CameraParams(width=128, height=128, stripe=0.25, shading=plain))
        img, ref = cam.render(world, at)[..., 1], flat.render(world, at)[..., 1]
        return img / np.maximum(ref, 1e-6) * sh.texture_low, cam.last_depth

    x, y, yaw = pose
    lo, hi = sh.texture_low, sh.texture_low + sh.texture_step
    pp, depth = pattern("point", pose)
    pa, _ = pattern("area", pose)
    far = np.isfinite(depth) & (depth > 12.0) & (np.arange(128)[:, None] < 64)
    between = lambda q: ((q > lo + 0.02) & (q < hi - 0.02))[far].mean()
    assert far.sum() > 50
    assert between(pp) < 0.05 and between(pa) > 0.5
    # close up the two samplings agree away from the squares' edges: the same texture
    near = (x, y, yaw + math.pi / 2)                  # facing the left wall, 2.5 m away
    (qp, _), (qa, _) = pattern("point", near), pattern("area", near)
    assert np.isclose(qp, qa, atol=1e-3).mean() > 0.6


def test_area_sampling_greys_out_the_far_floor_and_keeps_the_near_squares():
    from snakelab.sim2d import Camera, CameraParams, World
    from snakelab.sim2d.camera import FLOOR_COLORS, Shading

    world, pose = World(), (0.3, 0.2, 0.4)              # an open floor
    # the floor's checkerboard without haze: its two squares at their own grey levels
    sh = Shading(floor_haze_depth=1e4)
    frames = {filt: Camera(CameraParams(width=128, height=128, shading=sh,
                                        texture_filter=filt)) for filt in ("point", "area")}
    imgs = {k: c.render(world, pose)[..., 0] for k, c in frames.items()}
    depth = frames["point"].last_depth
    lo, hi = sorted(FLOOR_COLORS)
    rows = np.arange(128)[:, None]
    floor = (rows >= 64) & np.isfinite(depth)
    far, near = floor & (depth > 8.0), floor & (depth < 2.0)
    between = lambda img, m: ((img > lo + 0.02) & (img < hi - 0.02))[m].mean()
    assert far.sum() > 100 and near.sum() > 1000
    # point sampling draws one square or the other even where a pixel spans many (aliased),
    # area sampling their mean; close up the two agree away from the squares' edges
    assert between(imgs["point"], far) < 0.05 and between(imgs["area"], far) > 0.5
    assert np.isclose(imgs["point"], imgs["area"], atol=1e-3)[near].mean() > 0.8
    # a floor that is only a mean has no edges to make events: the far floor's pixels change
    # less between two frames a few cm apart
    x, y, yaw = pose
    moved = (x + 0.05 * np.cos(yaw), y + 0.05 * np.sin(yaw), yaw)
    change = {k: np.abs(c.render(world, moved)[..., 0] - imgs[k])[far].mean()
              for k, c in frames.items()}
    assert change["area"] < 0.5 * change["point"]


def test_texture_filter_must_be_known():
    from snakelab.sim2d import CameraParams

    with pytest.raises(ValueError, match="texture_filter"):
        CameraParams(texture_filter="mip")


def test_the_turn_message_says_which_turns_a_maze_with_walls_takes_and_bools_are_taken():
    """Found by a probe: the message listed 90° and 60°, which the walls then refuse; and
    alternate=np.True_ was refused where TrackingParams takes it."""
    with pytest.raises(ValueError, match=r"walls around it need k ≥ 4 \(45°, 36°, 30°"):
        WallFollowingParams(turn=1.0)
    assert WallFollowingParams(alternate=np.True_).alternate is True
