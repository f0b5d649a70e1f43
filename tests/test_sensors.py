"""Tests of the head sensors: ray casting, proximity, camera geometry and occlusion, DVS."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from snakelab.sim2d.camera import Camera, CameraParams, Shading, luminance, red_mask
from snakelab.sim2d.dvs import DVS, DVSSensorParams, dvs_events, log_intensity
from snakelab.sim2d.proximity import ProximitySensorParams, ProximitySensors
from snakelab.sim2d.rays import cast_rays, ray_circle_hits, ray_segment_hits
from snakelab.sim2d.world import World


def _wall_world(x=3.0, height=1.0, half_width=50.0):
    w = World()
    w.add_wall([(x, -half_width), (x, half_width)], height=height)
    return w


# -- ray casting -------------------------------------------------------------------------------
@settings(max_examples=40, deadline=None)
@given(st.floats(-5, 5), st.floats(-5, 5), st.floats(-math.pi, math.pi),
       st.floats(0.5, 4.0), st.floats(-0.9, 0.9))
def test_ray_segment_hit_lies_on_the_segment(ox, oy, ang, dist, s):
    # a segment crossing the ray at a known distance, tilted arbitrarily
    d = np.array([math.cos(ang), math.sin(ang)])
    hit = np.array([ox, oy]) + dist * d
    tilt = np.array([math.cos(ang + 1.0), math.sin(ang + 1.0)])
    a, b = hit - (1 + s) * tilt, hit + (1 - s) * tilt
    t = ray_segment_hits([[ox, oy]], [d], [[*a, *b]])
    assert t.shape == (1, 1)
    assert t[0, 0] == pytest.approx(dist, rel=1e-9, abs=1e-9)
    # and the opposite ray misses
    assert np.isinf(ray_segment_hits([[ox, oy]], [-d], [[*a, *b]])[0, 0])


def test_ray_circle_hit_distance():
    t = ray_circle_hits([[0.0, 0.0], [0.0, 0.0], [5.0, 0.0]], [[1.0, 0.0], [0.0, 1.0], [1.0, 0.0]],
                        [[5.0, 0.0, 1.0]])
    assert t[0, 0] == pytest.approx(4.0)
    assert np.isinf(t[1, 0])                 # passes beside the circle
    assert t[2, 0] == pytest.approx(1.0)     # from inside: the exit point


def test_cast_rays_returns_nearest_object():
    w = World()
    far = w.add_wall([(5.0, -1.0), (5.0, 1.0)])
    near = w.add_cylinder((2.0, 0.0), radius=0.5)
    d, oid = cast_rays(w.geometry(), [[0.0, 0.0], [0.0, 0.8]], [0.0, 0.0])
    assert d[0] == pytest.approx(1.5) and oid[0] == near
    assert d[1] == pytest.approx(5.0) and oid[1] == far
    d, oid = cast_rays(w.geometry(), [[0.0, 0.0]], [math.pi], max_range=1.0)
    assert np.isinf(d[0]) and oid[0] == -1


@pytest.mark.parametrize("fast", [True, False])
def test_a_miss_is_minus_one_at_any_range_and_bad_ranges_are_refused(fast, monkeypatch):
    """Found by a probe: with the default max_range = inf a miss gave object 0's id."""
    from snakelab.sim2d import rays

    monkeypatch.setattr(rays, "FAST", fast)
    w = World()
    w.add_wall([(5.0, -1.0), (5.0, 1.0)])
    d, oid = cast_rays(w.geometry(), [[0.0, 0.0]], [math.pi])
    assert np.isinf(d[0]) and oid[0] == -1
    for bad in (-math.inf, math.nan, "1", 0.0):
        with pytest.raises((ValueError, TypeError), match="max_range"):
            cast_rays(w.geometry(), [[0.0, 0.0]], [0.0], max_range=bad)
    for bad, needle in (([[1.0, 0.0, -0.5]], "radii"), ([[1.0, 0.0]], "shape")):
        with pytest.raises(ValueError, match=needle):
            cast_rays(w.geometry(), [[0.0, 0.0]], [0.0], extra_circles=bad)


# -- proximity ---------------------------------------------------------------------------------
def test_proximity_reads_known_distances():
    wall_x = 0.6
    w = _wall_world(x=wall_x)
    prox = ProximitySensors()
    r = prox.read(w, (0.0, 0.0, 0.0))
    names = prox.params.names
    assert r[names.index("forward")] == pytest.approx(wall_x - 0.175)
    assert r[names.index("left_front")] == pytest.approx((wall_x - 0.0875) * math.sqrt(2))
    assert r[names.index("right_front")] == pytest.approx((wall_x - 0.0875) * math.sqrt(2))
    # the 90° side sensors run parallel to the wall: nothing in range reads max range
    assert r[names.index("left_rear")] == 1.0 and r[names.index("right_rear")] == 1.0
    assert list(prox.detected(r)) == [True, False, True, True, False]


@settings(max_examples=20, deadline=None)
@given(st.floats(-math.pi, math.pi), st.floats(0.2, 0.9))
def test_proximity_is_rotation_invariant(yaw, gap):
    # rotate the scene and the robot together: same readings
    c, s = math.cos(yaw), math.sin(yaw)
    x0 = 0.175 + gap
    a = np.array([x0, -3.0]); b = np.array([x0, 3.0])
    rot = np.array([[c, -s], [s, c]])
    w = World()
    w.add_wall([rot @ a, rot @ b])
    r = ProximitySensors().read(w, (0.0, 0.0, yaw))
    assert r[2] == pytest.approx(gap, abs=1e-9)


def test_proximity_clips_to_min_and_max_range():
    w = _wall_world(x=0.2)                    # forward sensor 0.025 m from the wall
    r = ProximitySensors().read(w, (0.0, 0.0, 0.0))
    assert r[2] == 0.1
    r = ProximitySensors().read(_wall_world(x=5.0), (0.0, 0.0, 0.0))
    assert np.all(r == 1.0)


def test_proximity_sees_target_only_when_asked():
    w = World()
    w.set_target(start=(0.675, 0.0), radius=0.2)
    assert ProximitySensors().read(w, (0, 0, 0))[2] == 1.0
    seen = ProximitySensors(ProximitySensorParams(see_target=True)).read(w, (0, 0, 0))
    assert seen[2] == pytest.approx(0.675 - 0.2 - 0.175)


@pytest.mark.parametrize("kw", [dict(max_range=-1.0), dict(min_range=-0.1),
                                dict(min_range=0.5, max_range=0.4),
                                dict(angles=(0.0, 1.0))])
def test_proximity_rejects_bad_params(kw):
    with pytest.raises(ValueError):
        ProximitySensorParams(**kw)


# -- camera geometry ---------------------------------------------------------------------------
@pytest.mark.parametrize("dist,height", [(2.0, 1.0), (3.0, 0.5), (5.0, 2.0)])
def test_wall_occupies_expected_rows(dist, height):
    p = CameraParams(width=32, height=48, mount_offset=0.0, mount_height=0.15)
    cam = Camera(p)
    cam.render(_wall_world(x=dist, height=height), (0.0, 0.0, 0.0))
    on_wall = np.isclose(cam.last_depth, dist)
    f = p.focal
    centre = np.arange(p.height) + 0.5
    top = p.height / 2 - f * (height - p.mount_height) / dist
    bottom = p.height / 2 + f * p.mount_height / dist
    expected = (centre >= top) & (centre <= bottom)
    assert expected.sum() >= 2
    # every column sees the plane wall at the same forward depth and rows (no fisheye)
    assert np.array_equal(on_wall, np.broadcast_to(expected[:, None], on_wall.shape))


def test_taller_wall_behind_lower_wall_shows_above_it():
    w = World()
    w.add_wall([(2.0, -9.0), (2.0, 9.0)], height=0.3)
    w.add_wall([(4.0, -9.0), (4.0, 9.0)], height=2.0)
    cam = Camera(CameraParams(width=16, height=64, mount_offset=0.0))
    cam.render(w, (0.0, 0.0, 0.0))
    col = cam.last_depth[:, 8]
    near, far = np.isclose(col, 2.0), np.isclose(col, 4.0)
    assert near.any() and far.any()
    assert np.nonzero(far)[0].max() < np.nonzero(near)[0].min()   # far wall above the near one
    # and the lower wall hides the lower part of the far wall
    f = cam.params.focal
    assert (~far[int(32 + f * 0.15 / 4.0) - 1:]).all()


def test_walls_of_different_heights_look_different():
    cam = Camera()
    imgs = [cam.render(_wall_world(x=3.0, height=h), (0.0, 0.0, 0.0)) for h in (0.5, 1.0, 2.0)]
    tops = []
    for img, h in zip(imgs, (0.5, 1.0, 2.0)):
        sky = np.all(np.isclose(img[:, 32], np.float32((0.80, 0.86, 0.95))), axis=1)
        tops.append(np.nonzero(~sky)[0].min())
    assert tops[0] > tops[1] > tops[2]          # taller → top edge higher in the image
    assert not np.allclose(imgs[0], imgs[2])


def test_ball_straight_ahead_and_off_centre():
    p = CameraParams(width=64, height=64, mount_height=0.2, mount_offset=0.0)
    cam = Camera(p)
    w = World()
    w.set_target(start=(3.0, 0.0), radius=0.2, height=0.2)
    img = cam.render(w, (0.0, 0.0, 0.0))
    cols = np.nonzero(red_mask(img).any(axis=0))[0]
    assert len(cols) >= 4
    assert cols.min() + cols.max() == p.width - 1         # symmetric about the centre
    assert red_mask(img)[:, 31].sum() == red_mask(img)[:, 32].sum()
    # 20° to the left: the mask centroid sits f·tan(20°) px left of centre
    ang = math.radians(20)
    w.set_target(start=(3.0 * math.cos(ang), 3.0 * math.sin(ang)), radius=0.2, height=0.2)
    m = red_mask(cam.render(w, (0.0, 0.0, 0.0)))
    u = np.nonzero(m)[1].mean() + 0.5
    assert u == pytest.approx(p.width / 2 - p.focal * math.tan(ang), abs=0.5)
    # the projection helper agrees
    uu, vv, z = cam.project([[3.0 * math.cos(ang), 3.0 * math.sin(ang), 0.2]], (0, 0, 0))
    assert uu[0] == pytest.approx(p.width / 2 - p.focal * math.tan(ang))
    assert vv[0] == pytest.approx(p.height / 2) and z[0] == pytest.approx(3.0 * math.cos(ang))


def test_ball_is_hidden_behind_a_wall_and_outside_the_fov():
    w = World()
    w.set_target(start=(3.0, 0.0), radius=0.2, height=0.2)
    cam = Camera()
    assert red_mask(cam.render(w, (0.0, 0.0, 0.0))).any()
    assert not red_mask(cam.render(w, (0.0, 0.0, math.radians(60)))).any()   # FOV ±45°
    w.add_wall([(2.0, -1.0), (2.0, 1.0)], height=1.0)
    assert not red_mask(cam.render(w, (0.0, 0.0, 0.0))).any()


def test_camera_any_size_and_values_in_range():
    w = _wall_world()
    w.add_cylinder((2.0, 0.5), 0.3, height=0.7)
    for W, H in ((1, 1), (7, 3), (40, 90)):
        img = Camera(CameraParams(width=W, height=H)).render(w, (0.0, 0.0, 0.3))
        assert img.shape == (H, W, 3) and img.dtype == np.float32
        assert img.min() >= 0.0 and img.max() <= 1.0


@pytest.mark.parametrize("kw", [dict(width=0), dict(height=0), dict(fov=0.0), dict(fov=math.pi),
                                dict(fov=-1.0), dict(fov=4.0), dict(mount_height=-0.1)])
def test_camera_rejects_bad_params(kw):
    with pytest.raises(ValueError, match=next(iter(kw))):
        CameraParams(**kw)


def test_camera_rejects_bad_pose():
    with pytest.raises(ValueError, match="pose"):
        Camera().render(World(), (0.0, 0.0))


# -- DVS ---------------------------------------------------------------------------------------
def _maze_like_world():
    w = World()
    w.add_wall([(5, -5), (5, 5), (-5, 5), (-5, -5)], height=1.0, closed=True)
    w.add_cylinder((2.0, 1.0), 0.3, 1.5)
    return w


def test_still_camera_gives_no_events_turning_one_does():
    w = _maze_like_world()
    dvs = DVS(DVSSensorParams(width=64, height=64))
    assert not dvs.step(w, (0.0, 0.0, 0.0)).any()          # first frame: no reference yet
    for _ in range(3):
        assert not dvs.step(w, (0.0, 0.0, 0.0)).any()
    ev = dvs.step(w, (0.0, 0.0, 0.05))
    assert (ev == 1).sum() > 20 and (ev == -1).sum() > 20
    assert set(np.unique(ev)) <= {-1, 0, 1}


def test_dvs_default_size_and_polarity():
    dvs = DVS()
    assert dvs.camera.params.width == 128 and dvs.camera.params.height == 128
    a = np.full((2, 2), 0.2)
    b = a.copy(); b[0, 0] = 0.4; b[1, 1] = 0.1; b[0, 1] = 0.21
    ev = dvs_events(a, b, threshold=0.15)
    assert ev.tolist() == [[1, 0], [0, -1]]


def test_dvs_sensor_and_dvs_events_use_one_rule():
    # the sensor's events of a frame sequence are exactly dvs_events of consecutive frames
    w = _maze_like_world()
    dvs = DVS(DVSSensorParams(width=48, height=40, threshold=0.1))
    frames, events = [], []
    for k in range(4):
        pose = (0.1 * k, 0.0, 0.04 * k)
        frames.append(dvs.camera.render(w, pose))
        events.append(dvs.events_from_image(frames[-1]))
    assert not events[0].any()
    for k in range(1, 4):
        expected = dvs_events(frames[k - 1], frames[k], threshold=0.1, eps=dvs.params.eps)
        assert events[k].dtype == np.int8 and np.array_equal(events[k], expected)
        assert np.abs(expected).sum() > 0
    # grey frames work the same as their RGB original
    rgb = [f.astype(float) for f in frames[:2]]
    lum = [luminance(f) for f in rgb]
    assert np.array_equal(dvs_events(*lum, threshold=0.1), dvs_events(*rgb, threshold=0.1))
    np.testing.assert_array_equal(log_intensity(rgb[0]), np.log(lum[0] + 1e-3))
    assert log_intensity(frames[0]).dtype == np.float32          # the camera's precision
    assert log_intensity(np.ones((2, 2), int)).dtype == np.float64


def test_dvs_rejects_bad_input():
    with pytest.raises(ValueError, match="empty"):
        dvs_events(np.zeros((0, 4)), np.zeros((0, 4)))
    with pytest.raises(ValueError, match="shape"):
        dvs_events(np.zeros((2, 2)), np.zeros((3, 2)))
    with pytest.raises(ValueError, match="threshold"):
        DVSSensorParams(threshold=0.0)
    with pytest.raises(ValueError, match="width"):
        DVSSensorParams(width=0)
    with pytest.raises(ValueError, match="negative"):
        dvs_events(-np.ones((2, 2)), np.ones((2, 2)))
    with pytest.raises(ValueError, match="eps"):
        dvs_events(np.ones((2, 2)), np.ones((2, 2)), eps=0.0)
    with pytest.raises(ValueError, match="shape"):
        dvs_events(np.ones((2, 2, 4)), np.ones((2, 2, 4)))
    with pytest.raises(TypeError, match="DVSSensorParams"):
        DVS(CameraParams())


def test_layer_limit_does_not_change_the_maze_view():
    from snakelab.sim2d.scenes import eight_maze
    w = eight_maze(wall_height=1.0)
    x, y, yaw = w.extras["start_pose"]
    for dyaw in (0.0, 0.7, -2.0):
        pose = (x, y, yaw + dyaw)
        full = Camera(CameraParams(max_layers=1000)).render(w, pose)
        assert np.array_equal(Camera().render(w, pose), full)


# -- shading ---------------------------------------------------------------------------------
def test_shading_defaults_and_their_effect():
    sh = Shading()
    assert CameraParams().shading == sh
    w = _maze_like_world()
    base = Camera().render(w, (0.0, 0.0, 0.3))
    # brighter ambient walls → brighter image where walls are, the sky untouched
    bright = Camera(CameraParams(shading=Shading(wall_ambient=1.0, wall_diffuse=0.0,
                                                 cylinder_ambient=1.0, cylinder_diffuse=0.0)))
    img = bright.render(w, (0.0, 0.0, 0.3))
    sky = np.all(np.isclose(base, np.float32((0.80, 0.86, 0.95))), axis=2)
    assert np.array_equal(img[sky], base[sky])
    assert img.sum() > base.sum()
    # the dark cap along the wall tops uses cap_brightness
    capless = Camera(CameraParams(shading=Shading(cap_brightness=sh.texture_low)))
    assert not np.array_equal(capless.render(w, (0.0, 0.0, 0.3)), base)


@pytest.mark.parametrize("kw", [dict(wall_ambient=0.8), dict(fog_floor=1.5),
                                dict(fog_distance=0.0), dict(ball_light=(0.0, 0.0, 0.0)),
                                dict(floor_tint=(1.0, 1.2, 1.0)), dict(light_azimuth=4.0)])
def test_shading_rejects_bad_values(kw):
    with pytest.raises(ValueError, match=next(iter(kw))):
        Shading(**kw)
    with pytest.raises(TypeError, match="shading"):
        CameraParams(shading=0.5)


@pytest.mark.skipif(not __import__("snakelab.sim2d.rays", fromlist=["FAST"]).FAST,
                    reason="numba not installed: only the numpy code runs")
def test_compiled_cast_rays_equals_the_numpy_code(monkeypatch):
    # _nearest (one compiled loop) gives cast_rays's numpy distances and ids bit for bit: walls,
    # boxes, cylinders, an extra circle, rays from inside a cylinder, parallel rays, grazing
    # hits, ranges finite and infinite, a world without segments
    from snakelab.sim2d import rays
    from snakelab.tasks.scenes import obstacle_training, tracking_arena, two_rooms

    rng = np.random.default_rng(4)
    only_circles = World()
    only_circles.add_cylinder((1.0, 0.5), radius=0.4)
    worlds = [tracking_arena(), two_rooms(), obstacle_training(), only_circles]
    for world in worlds:
        g = world.geometry()
        for _ in range(40):
            o = rng.uniform(-4.0, 4.0, (7, 2))
            if len(g.circles):
                o[0] = g.circles[0, :2]                       # inside a cylinder
            ang = rng.uniform(-np.pi, np.pi, 7)
            ang[1] = 0.0                                      # parallel to axis-aligned walls
            for max_range, extra in ((math.inf, None), (1.0, None), (2.5, [[0.5, 0.5, 0.2]])):
                fast = cast_rays(g, o, ang, max_range, extra)
                monkeypatch.setattr(rays, "FAST", False)
                ref = cast_rays(g, o, ang, max_range, extra)
                monkeypatch.setattr(rays, "FAST", True)
                for a, b in zip(fast, ref):
                    assert a.dtype == b.dtype and np.array_equal(a, b), (o, ang, max_range)


def test_proximity_params_take_names_and_flags_as_they_are_meant():
    """Found by a probe: names of the wrong length were replaced by s0… without a word,
    names="x" was taken, see_target="no" read as True."""
    from snakelab.sim2d import ProximitySensorParams

    mounts, angles = ((0.1, 0.0), (0.1, 0.05)), (0.0, 0.5)
    assert ProximitySensorParams(mounts=mounts, angles=angles).names == ("s0", "s1")
    assert ProximitySensorParams(mounts=mounts, angles=angles, names=("a", "b")).names == ("a", "b")
    with pytest.raises(ValueError, match="names must name each of the 2 sensors"):
        ProximitySensorParams(mounts=mounts, angles=angles, names=("a", "b", "c"))
    with pytest.raises(TypeError, match="names must be a tuple of str"):
        ProximitySensorParams(names="x")
    with pytest.raises(TypeError, match="see_target must be a bool"):
        ProximitySensorParams(see_target="no")


@pytest.mark.parametrize("head, kind", [((0.9, 0.0, 0.0), "cylinder"), ((4.9, 0.0, 0.3), "box"),
                                        ((-0.9, 3.0, 0.0), "ball")])
def test_a_sensor_inside_an_obstacle_reads_the_least_range(head, kind):
    """Found by a probe: a mount pressed into an obstacle cast its ray from inside and read the
    obstacle's far side (farther than a sensor just outside would). It touches the obstacle:
    min_range. The same scene with the head outside is read as before."""
    from snakelab.sim2d import World

    w = World()
    w.add_cylinder((1.0, 0.0), 0.5, 0.8)
    w.add_box((5.0, 0.0), (1.0, 0.6), 0.3, 0.6)
    w.set_target(lambda t: np.array([-0.7, 3.0]) if np.ndim(t) == 0 else
                 np.tile([-0.7, 3.0], (np.size(t), 1)), radius=0.3)
    sensors = ProximitySensors(ProximitySensorParams(see_target=kind == "ball"))
    d = sensors.read(w, head)
    o, _ = sensors.rays(head)
    inside = {"cylinder": np.hypot(*(o - [1.0, 0.0]).T) < 0.5,
              "ball": np.hypot(*(o - [-0.7, 3.0]).T) < 0.3}.get(kind)
    if inside is None:                              # the box, turned by 0.3 rad
        rel = o - [5.0, 0.0]
        c, s = np.cos(0.3), np.sin(0.3)
        inside = (np.abs(rel @ [c, s]) < 0.5) & (np.abs(rel @ [-s, c]) < 0.3)
    assert inside.any()
    np.testing.assert_array_equal(d[inside], 0.1)
    far = sensors.read(w, (head[0] - 3.0, head[1] - 3.0, head[2]))
    assert np.all(far > 0.1)
