"""Target tracking on the 3-D modular snake (issue 24): the ball, the head camera as a sensor,
the loop in the task house, bad input."""

import math

import numpy as np
import pytest

from snakelab.sim3d import ModularSnakeParams, Snake3D, build_mjcf, rendering_available
from snakelab.sim3d.render import ball_mask

needs_gl = pytest.mark.skipif(not rendering_available(),
                              reason="no off-screen OpenGL backend works here (MUJOCO_GL)")


def _line(x0, y0, vx, vy=0.0):
    def track(t):
        t = np.asarray(t, dtype=float)
        return np.stack([x0 + vx * t, y0 + vy * t + 0.0 * t], axis=-1)
    return track


def _gait():
    from snakelab.control import SteeredSidewindingController
    from snakelab.gait import SidewindingSteering

    return SteeredSidewindingController(SidewindingSteering(head_compensation=True), curvature=0.8)


# -- the ball ---------------------------------------------------------------------------------
def test_the_ball_follows_its_track_and_never_touches_the_snake():
    # a ball that crosses the body from the side at the gait's pace
    track = _line(-0.35, -0.6, 0.0, 0.15)
    plain, with_ball = Snake3D(), Snake3D(target=track)
    c1, c2 = _gait(), _gait()
    for _ in range(80):
        plain.step(c1(plain.time, plain))
        with_ball.step(c2(with_ball.time, with_ball))
        np.testing.assert_allclose(with_ball.target_position, track(with_ball.time), atol=1e-12)
    a, b = plain.record(), with_ball.record()
    np.testing.assert_array_equal(a.module_positions, b.module_positions)
    np.testing.assert_array_equal(a.joint_angles, b.joint_angles)
    assert plain.target_position is None
    ball = with_ball.model.body("target")
    assert ball.mocapid[0] >= 0
    geom = with_ball.model.geom("target_geom")
    assert geom.contype[0] == 0 and geom.conaffinity[0] == 0


def test_the_default_head_camera_is_unchanged_and_a_yawed_one_looks_to_the_side():
    assert 'xyaxes="0 -1 0 0 0 1"' in build_mjcf()
    assert "target" not in build_mjcf()
    sim = Snake3D(ModularSnakeParams(head_camera_yaw=math.pi / 2))
    cam = sim.model.camera("head").id
    view = -sim.data.cam_xmat[cam].reshape(3, 3)[:, 2]
    np.testing.assert_allclose(view, [0.0, 1.0, 0.0], atol=1e-12)
    with pytest.raises(ValueError, match="head_camera_yaw"):
        ModularSnakeParams(head_camera_yaw=2.0)


def test_the_projection_sees_a_ball_ahead_along_the_travel_direction():
    # body across +y, so sidewinding travels along +x; the ball 1 m ahead of the head
    sim = Snake3D(ModularSnakeParams(head_camera_yaw=math.pi / 2), heading=-math.pi / 2,
                  target=_line(1.0, 0.0, 0.0))
    mask = sim.target_mask()
    assert mask.shape == (64, 64) and mask.any()
    cols = np.flatnonzero(mask.any(axis=0))
    assert abs(cols.mean() - 31.5) < 1.5                      # straight ahead: the centre
    straight = Snake3D(heading=-math.pi / 2, target=_line(1.0, 0.0, 0.0))
    assert not straight.target_mask().any()                   # the axis camera looks away
    with pytest.raises(ValueError, match="no ball"):
        Snake3D().target_mask()
    # a ball behind the camera is not seen
    assert not ball_mask([0, 0, 0.03], np.eye(3), [0, 0, 1.0], 0.1).any()


@needs_gl
def test_the_head_camera_sees_the_ball_ahead_and_agrees_with_the_projection():
    from snakelab.sim2d import red_mask

    track = _line(1.0, 0.0, 0.1, 0.0)
    sim = Snake3D(ModularSnakeParams(head_camera_yaw=math.pi / 2), heading=-math.pi / 2,
                  target=track)
    c = _gait()
    for k in range(61):
        if k % 20 == 0:
            mask = red_mask(sim.render("head", width=64, height=64).astype(np.float32) / 255)
            proj = sim.target_mask()
            assert mask.any(), k
            assert (mask & proj).sum() / (mask | proj).sum() > 0.75, k
        sim.step(c(sim.time, sim))
    sim.close()



def test_the_area_reading_of_the_distance_is_unbiased_off_the_axis_both_ways():
    from snakelab.tasks.common import apparent_distance, ball_distance

    rng = np.random.default_rng(0)
    for dist in (0.4, 0.8, 1.2):
        area, extent = [], []
        for _ in range(100):          # up to 34° to the side and 29° above or below the axis
            th, ph = rng.uniform(-0.6, 0.6), rng.uniform(-0.5, 0.5)
            c = dist * np.array([math.sin(th) * math.cos(ph), math.sin(ph),
                                 -math.cos(th) * math.cos(ph)])
            m = ball_mask(np.zeros(3), np.eye(3), c, 0.1)
            a, e = ball_distance(m, 0.1, math.pi / 2), apparent_distance(m, 0.1, math.pi / 2)
            if a is not None and e is not None:
                area.append(a / dist)
                extent.append(e / dist)
        assert np.mean(area) == pytest.approx(1.0, abs=0.025), dist
        assert np.std(area) < 0.03
        assert np.mean(extent) < 0.95                  # the extents read it short off the axis


def test_the_area_reading_refuses_a_cut_ball_and_bad_input():
    from snakelab.tasks.common import ball_distance

    assert ball_distance(np.zeros((8, 8)), 0.1, 1.0) is None
    for rows, cols in ((slice(3, 5), slice(0, 2)), (slice(0, 2), slice(3, 5)),
                       (slice(6, 8), slice(3, 5)), (slice(3, 5), slice(6, 8))):
        m = np.zeros((8, 8), bool)
        m[rows, cols] = True                           # touches a border: cut
        assert ball_distance(m, 0.1, 1.0) is None
    m = np.zeros((64, 64), bool)
    m[28:36, 28:36] = True
    assert ball_distance(m, 0.1, math.pi / 2) == pytest.approx(0.1 / math.sin(math.atan(
        math.sqrt(64 / math.pi) / 32)), rel=1e-3)      # 64 px at the centre: a disc of that area
    with pytest.raises(ValueError, match="mask"):
        ball_distance(np.zeros(8), 0.1, 1.0)
    with pytest.raises(ValueError, match="radius"):
        ball_distance(m, 0.0, 1.0)
    with pytest.raises(ValueError, match="fov"):
        ball_distance(m, 0.1, math.pi)
    from snakelab.tasks.tracking3d import Tracking3DParams

    with pytest.raises(ValueError, match="distance_reading"):
        Tracking3DParams(distance_reading="size")


# -- the loop in the task house ----------------------------------------------------------------
def _old_ball_distance(mask, radius, fov):
    """ball_distance as it read the mask before the one compiled pass (its numpy path, verbatim)."""
    m = np.asarray(mask, dtype=bool)
    h, w = m.shape
    cols = np.flatnonzero(m.any(axis=0))
    if cols.size == 0 or cols[0] == 0 or cols[-1] == w - 1:
        return None
    rows = np.flatnonzero(m.any(axis=1))
    if rows[0] == 0 or rows[-1] == h - 1:
        return None
    f = w / (2.0 * math.tan(fov / 2.0))
    area = float(m.sum())
    u = m.sum(axis=0) @ (np.arange(w) + 0.5) / area - w / 2.0
    v = m.sum(axis=1) @ (np.arange(h) + 0.5) / area - h / 2.0
    c2 = 1.0 / (1.0 + (u * u + v * v) / (f * f))
    q = area / (math.pi * f * f)
    s2 = q * c2 ** 1.5
    for _ in range(8):
        s2 = min(q * max(c2 - s2, 1e-12) ** 1.5 / math.sqrt(max(1.0 - s2, 1e-12)), 0.999 * c2)
    return radius / max(math.sqrt(s2), 1e-9)


def _masks():
    """Balls all over a 64×64 view (some cut by a border), blobs, a pixel, an empty mask, one
    48×80, a 0/1 integer mask and a strided view."""
    rng = np.random.default_rng(7)
    masks = []
    for _ in range(40):
        th, ph, dist = rng.uniform(-0.9, 0.9), rng.uniform(-0.8, 0.8), rng.uniform(0.2, 2.0)
        c = dist * np.array([math.sin(th) * math.cos(ph), math.sin(ph),
                             -math.cos(th) * math.cos(ph)])
        masks.append(ball_mask(np.zeros(3), np.eye(3), c, 0.1))
    masks += [rng.random((64, 64)) < p for p in (0.01, 0.3, 0.9)]
    one = np.zeros((64, 64), bool)
    one[31, 40] = True
    wide = np.zeros((48, 80), bool)
    wide[10:20, 50:61] = True
    strided = np.zeros((64, 128), bool)
    strided[:, ::2] = masks[0]
    masks += [one, np.zeros((64, 64), bool), wide, wide.astype(int), np.asfortranarray(wide),
              strided[:, ::2]]
    assert not masks[-1].flags.c_contiguous
    return masks


@pytest.mark.parametrize("reading", ["area", "extent"])
def test_the_offset_and_distance_share_one_pass_and_equal_the_two_readings_bit_for_bit(
        reading, monkeypatch):
    """target_readings (the 3-D observation's one compiled pass: M00, M10, M01 and the extents)
    gives exactly target_offset and the distance, and so does every function with numpy's
    path (common.FAST off) and ball_distance's code before the pass."""
    from snakelab.tasks import common

    fov, radius = math.pi / 2, 0.1
    far = common.ball_distance if reading == "area" else common.apparent_distance
    fast = [common.target_readings(m, radius, fov, reading) for m in _masks()]
    assert [(common.target_offset(m), far(m, radius, fov)) for m in _masks()] == fast
    if reading == "area":
        assert [_old_ball_distance(m, radius, fov) for m in _masks()] == [d for _, d in fast]
    monkeypatch.setattr(common, "FAST", False)                     # numpy's path throughout
    assert [common.target_readings(m, radius, fov, reading) for m in _masks()] == fast
    assert [(common.target_offset(m), far(m, radius, fov)) for m in _masks()] == fast
    seen = [d for _, d in fast]
    assert sum(d is None for d in seen) >= 3 and sum(d is not None for d in seen) >= 20
    with pytest.raises(ValueError, match="distance"):
        common.target_readings(_masks()[0], radius, fov, "size")
    with pytest.raises(ValueError, match="mask"):
        common.target_readings(np.zeros(8), radius, fov)
    with pytest.raises(ValueError, match="radius"):
        common.target_readings(_masks()[0], 0.0, fov)


def test_a_short_3d_tracking_run_records_the_same_with_the_one_pass(monkeypatch):
    """The observation's offset and distance from the one pass leave a short training and
    evaluation unchanged, bit for bit, against the readings of the code before (the numpy
    path of ball_distance, taken with common.FAST off)."""
    from dataclasses import replace

    from snakelab.tasks import common
    from snakelab.tasks.tracking3d import TRAINING_3D, evaluate_tracking_3d, train_tracking_3d

    params = replace(TRAINING_3D, sensor="projection")

    def run():
        tr = train_tracking_3d(120, seed=5, params=params)
        ev = evaluate_tracking_3d(tr.network, steps=80, seed=2, sensor="projection")
        rec = ev.record
        return {"weights": tr.network.weights.copy(), "t": rec.t, "head_pose": rec.head_pose,
                "bias": rec.bias, "frequency": rec.frequency, "selected": rec.selected,
                **{f"sensors.{k}": v for k, v in rec.sensors.items()},
                **{f"{name}.{k}": v for name in ("rewards", "rates", "counts", "decoded")
                   for k, v in getattr(rec, name).items()},
                **{f"metrics.{k}": v for k, v in rec.metrics.items()}}

    new = run()
    monkeypatch.setattr(common, "FAST", False)
    old = run()
    assert sorted(new) == sorted(old) and {"sensors.offset", "metrics.distance"} <= set(new)
    assert np.ptp(new["metrics.distance"]) > 0.05 and np.ptp(new["sensors.offset"]) > 0.05
    for key, value in new.items():
        np.testing.assert_array_equal(np.asarray(value), np.asarray(old[key]), key)


def test_the_bias_maps_to_the_curvature_of_the_steering_table():
    from snakelab.tasks.stack import Command
    from snakelab.tasks.tracking3d import CurvatureGait, StandClose, planar_full_bias

    g = CurvatureGait()
    c1, kmax = planar_full_bias(), g.params.max_curvature
    assert c1 == pytest.approx(0.3014, abs=1e-4) and kmax == pytest.approx(1.7627)
    assert g.curvature_for_bias(0.0) == 0.0
    assert g.curvature_for_bias(c1 / 2) == pytest.approx(kmax / 2)
    assert g.curvature_for_bias(-0.5) == pytest.approx(-kmax)
    g.command(Command(bias=-c1 / 4, frequency=0.0))
    assert g.target == pytest.approx(-kmax / 4) and g.standing
    assert g.curvature == 0.0                                  # it glides there (below)
    g = CurvatureGait(bias_filter=None)                        # the third round's: at once
    g.command(Command(bias=-c1 / 4, frequency=0.0))
    assert g.curvature == g.target == pytest.approx(-kmax / 4)
    pace = StandClose(0.6, 0.8)
    assert pace.modulate(Command(bias=0.1), {"distance": 0.5}).frequency == 0.0
    assert pace.modulate(Command(bias=0.1), {"distance": 0.7}).frequency == 0.0   # hysteresis
    assert pace.modulate(Command(bias=0.1), {"distance": None}).frequency == 0.0
    assert pace.modulate(Command(bias=0.1), {"distance": 0.9}).frequency > 0.0




def test_the_curvature_command_glides_as_the_planar_cpgs_bias():
    """The command passes eq. 4.15's critically damped filter with the planar CPG's gain (a =
    10/s), integrated exactly between the gait's calls: from rest, a step gives the closed form
    κ·(1 − (1 + a·t/2)·e^(−a·t/2)) whatever the call times, and the clock stands still while the
    gait stands but the filter does not."""
    from snakelab.cpg.filters import filter_step_response
    from snakelab.cpg.gradient import GradientCPGParams
    from snakelab.sim3d import ModularSnakeParams, Snake3D
    from snakelab.tasks.stack import Command
    from snakelab.tasks.tracking3d import PLANAR_FILTER_GAIN, CurvatureGait

    assert PLANAR_FILTER_GAIN == GradientCPGParams().a == 10.0
    sim = Snake3D(ModularSnakeParams())
    g = CurvatureGait()
    target = g.curvature_for_bias(0.1)
    times = [0.0, 0.05, 0.1, 0.13, 0.3, 0.31, 0.8, 1.6]
    g.command(Command(bias=0.1, frequency=0.0))                # standing
    for t in times:
        g(t, sim)
        assert g.curvature == pytest.approx(float(filter_step_response(target, 10.0, t)),
                                            rel=1e-12, abs=1e-15), t
    assert g.clock == 0.0 and 0.99 * target < g.curvature < target
    with pytest.raises(ValueError, match="bias_filter"):
        CurvatureGait(bias_filter=0.0)


def test_stand_centred_stands_only_near_and_centred_and_walks_at_the_border():
    from snakelab.tasks.stack import Command
    from snakelab.tasks.tracking3d import StandCentred

    pace = StandCentred(0.6, 0.8, 0.2, 0.4)

    def f(distance, offset):
        return pace.modulate(Command(bias=0.1), {"distance": distance, "offset": offset})

    assert f(0.5, 0.3).frequency > 0.0 and not pace.standing          # near, off-centre: walk
    assert f(0.9, 0.0).frequency > 0.0                                # centred, far: walk
    c = f(0.5, -0.1)                                                  # near and centred: stand
    assert c.frequency == 0.0 and pace.standing and c.bias == 0.1     # the bias still steers
    assert f(0.7, 0.35).frequency == 0.0                              # hysteresis on both
    assert f(0.7, -0.45).frequency > 0.0                              # off the centre: walk
    f(0.5, 0.0)
    assert f(0.85, 0.0).frequency > 0.0                               # too far: walk
    f(0.5, 0.0)
    assert f(None, 0.9).frequency > 0.0                               # cut by the border: walk
    f(0.5, 0.0)
    assert f(None, None).frequency > 0.0                              # out of view: walk
    f(0.5, 0.0)
    pace.reset()
    assert not pace.standing
    assert pace.stands(0.5, 0.2) and not pace.stands(0.6, 0.0)        # the bounds themselves

    r = 0.567                                                         # with the reach
    pace = StandCentred(0.66, 0.88, 0.2, 0.4, turn_radius=r)
    assert pace.reach(0.0) == 0.0
    assert pace.reach(-1.0) == pytest.approx(2 * r * math.sin(math.pi / 4))   # 0.80 m
    assert pace.reach(0.5) == pytest.approx(2 * r * math.sin(math.atan(0.5)))  # 0.51 m
    assert f(0.6, 0.9).frequency == 0.0                               # inside the turning circle
    assert f(0.7, 0.9).frequency == 0.0                               # still inside: stand
    assert f(0.7, 0.5).frequency > 0.0                                # reachable: walk, turn
    assert f(0.6, 0.3).frequency > 0.0                                # reachable, off-centre
    assert f(0.6, 0.1).frequency == 0.0                               # centred, near: stand
    assert f(None, 0.9).frequency == 0.0                              # cut: the last D (0.6)
    assert f(None, None).frequency > 0.0                              # out of view: walk
    pace.reset()
    assert pace.last_distance is None and f(None, 0.9).frequency > 0.0


@pytest.mark.parametrize("kwargs, name", [
    ({"stop_distance": 0.0}, "stop_distance"), ({"stop_distance": 1.2}, "go_distance"),
    ({"stand_offset": -0.1}, "stand_offset"), ({"stand_offset": 0.5}, "walk_offset"),
    ({"walk_offset": 1.5}, "walk_offset"), ({"go_distance": float("nan")}, "go_distance"),
    ({"turn_radius": 0.0}, "turn_radius"), ({"fov": math.pi}, "fov")])
def test_stand_centred_refuses_bad_bounds_by_name(kwargs, name):
    from snakelab.tasks.tracking3d import StandCentred

    with pytest.raises(ValueError, match=name):
        StandCentred(**kwargs)


def test_the_selection_probes_follow_the_stated_rule_and_are_not_the_test_shapes():
    from snakelab.tasks.tracking3d import (check_track_3d, pace_probes_3d, scaled_shapes_3d,
                                           track_seconds, training_sine_3d)
    from snakelab.tasks.tracks import PolylinePath

    probes = pace_probes_3d()
    assert list(probes) == ["training sine +1", "training sine -1", "corners", "corners, a stop",
                            "circles, slow", "circles, fast", "still"]
    sine = training_sine_3d()
    assert probes["training sine +1"][1] == probes["training sine -1"][1] == 2_400
    np.testing.assert_allclose(probes["training sine -1"][0](np.arange(0.0, 60.0, 0.5)),
                               sine.mirrored()(np.arange(0.0, 60.0, 0.5)))
    corners = probes["corners"][0]
    assert isinstance(corners, PolylinePath)
    np.testing.assert_allclose(corners.vertices, np.array([[0, 0], [6, 0], [6, 8], [12, 8]])
                               * 4 / 9)                               # k = 1 fits
    assert corners.speed == pytest.approx(0.1272, abs=1e-4)          # 0.15 lowered to the top
    stop = probes["corners, a stop"][0]
    t = np.arange(0.0, 60.0, 0.05)
    v = np.hypot(*np.diff(stop(t), axis=0).T) / 0.05
    assert v.max() == pytest.approx(0.1, abs=1e-3)                    # 0.3 m/s × 1/3
    assert np.mean(v < 1e-6) * 60.0 == pytest.approx(25.0, abs=0.2)    # the 25 s stop
    assert np.hypot(*stop(30.0)) == pytest.approx(5.0 * 4 / 9, abs=0.01)
    for name in ("circles, slow", "circles, fast"):
        track, steps = probes[name]
        xy = track(np.arange(0.0, track.duration, 0.05))
        assert xy[:, 1].max() == pytest.approx(2 * 2.5 * 4 / 9, abs=0.01)   # radius × 4/9
        assert steps == round(track_seconds(track) / 0.05)
    assert probes["circles, fast"][0].speed > probes["circles, slow"][0].speed
    np.testing.assert_array_equal(probes["still"][0](np.arange(0.0, 60.0, 1.0)), 0.0)
    for track, steps in probes.values():
        check_track_3d(track, steps * 0.05, sine_steering())
    tests = scaled_shapes_3d()
    probe_points = [tuple(np.round(p[0](20.0), 6)) for p in probes.values()]
    assert not any(tuple(np.round(tr(20.0), 6)) in probe_points for tr in tests.values())


def sine_steering():
    from snakelab.gait import SidewindingSteering

    return SidewindingSteering(head_compensation=True)


def test_a_short_training_and_evaluation_run_and_repeat_with_the_seed():
    from snakelab.tasks.tracking3d import (TRAINING_3D, evaluate_tracking_3d,
                                           train_tracking_3d)
    from dataclasses import replace

    params = replace(TRAINING_3D, sensor="projection")
    a = train_tracking_3d(200, seed=3, params=params)
    b = train_tracking_3d(200, seed=3, params=params)
    other = train_tracking_3d(200, seed=4, params=params)
    assert a.steps == 200
    np.testing.assert_array_equal(a.network.weights, b.network.weights)
    assert not np.array_equal(a.network.weights, other.network.weights)
    assert not np.allclose(a.network.weights, 500.0, atol=1.0)        # it learned something
    ev = evaluate_tracking_3d(a.network, steps=120, seed=1, sensor="projection")
    again = evaluate_tracking_3d(a.network, steps=120, seed=1, sensor="projection")
    assert ev.steps == 120 and ev.finished and ev.lost_at is None
    assert ev.mean_abs_offset == again.mean_abs_offset
    np.testing.assert_array_equal(a.network.weights, b.network.weights)   # evaluation froze it
    d = ev.record.metrics["distance"]
    assert d.min() > 0.3 and d.max() < 1.6                             # it kept pace


@needs_gl
def test_the_rendered_sensor_runs_the_loop_through_the_environment():
    from snakelab.tasks.record import RecordOptions
    from snakelab.tasks.runner import Environment
    from snakelab.tasks.training import train
    from snakelab.tasks.tracking3d import (TRAINING_3D, Tracking3D, tracking_3d_network,
                                           tracking_3d_stack)

    rng = np.random.default_rng(0)
    net = tracking_3d_network(rng)
    env = Environment(Tracking3D(params=TRAINING_3D), tracking_3d_stack(net),
                      record=RecordOptions(body=False, poses=False, stack=False), seed=rng)
    recs = train(env, steps=30)
    assert sum(r.steps for r in recs) == 30
    obs = env.task.observe(env.body)
    assert obs["image"].shape == (64, 64, 3) and obs["mask"].any()


# -- bad input ---------------------------------------------------------------------------------
def test_a_track_the_3d_snake_cannot_follow_is_a_clear_error():
    from snakelab.tasks.tracking3d import Tracking3D, Tracking3DParams, check_track_3d
    from snakelab.tasks.tracks import training_sine
    from snakelab.gait import SidewindingSteering

    proj = Tracking3DParams(sensor="projection", alternate=False)
    with pytest.raises(ValueError, match=r"faster than the 3-D snake's top speed .*slow the track"):
        Tracking3D(training_sine(), Tracking3DParams(sensor="projection"))   # the planar 0.3 m/s

    def circle(t, r=0.3, v=0.1):
        t = np.asarray(t, dtype=float)
        return np.stack([r * np.sin(v * t / r), r - r * np.cos(v * t / r)], axis=-1)

    with pytest.raises(ValueError, match=r"tighter than the 3-D snake can turn .*radius ≥ 0.567"):
        Tracking3D(circle, proj)
    with pytest.raises(ValueError, match="track"):
        check_track_3d(lambda t: np.full((np.size(t), 2), np.nan), 10.0, SidewindingSteering())
    Tracking3D(lambda t: circle(t, r=1.0), proj)                       # a 1 m circle is fine
    Tracking3D(lambda t: np.zeros((np.size(t), 2)) + 0.0 * np.asarray(t)[..., None]
               if np.ndim(t) else np.zeros(2), proj)                   # a ball that stands
    with pytest.raises(ValueError, match="sensor must be one of"):
        Tracking3DParams(sensor="lidar")


def test_the_test_shapes_are_scaled_by_the_stated_rule_and_fit_the_3d_snake():
    from snakelab.gait import SidewindingSteering
    from snakelab.tasks.tracking3d import (TEST_SHAPES, check_track_3d, scaled_shape_3d,
                                           scaled_shapes_3d, track_seconds, training_sine_3d)
    from snakelab.tasks.tracks import PolylinePath, SinePath

    shapes = scaled_shapes_3d()
    assert tuple(shapes) == TEST_SHAPES
    train = training_sine_3d()
    zig, lad, dbl = shapes["zigzag"], shapes["ladder"], shapes["double sine"]
    # the polylines fit at the training sine's own scale: A 0.5 m, wavelength 4 m, 0.1 m/s
    assert isinstance(zig, PolylinePath) and zig.speed == train.speed
    assert np.ptp(zig.vertices[:, 1]) == pytest.approx(2 * train.amplitude)
    np.testing.assert_allclose(zig.vertices[2], [1.5, 0.5])           # 0.5 m run-in + λ/4
    np.testing.assert_allclose(lad.vertices[:4], [[0, 0], [0.5, 0], [0.5, 0.5], [2.5, 0.5]])
    # the double sine: half the wavelength; its top speed along the curve the training sine's
    assert isinstance(dbl, SinePath)

    def top(p):
        return p.speed * math.sqrt(1 + (math.pi * p.amplitude / (p.speed * p.half_period)) ** 2)

    assert top(dbl) == pytest.approx(top(train)) and top(train) == pytest.approx(0.1272, abs=1e-4)
    k = dbl.amplitude / train.amplitude                                # the length factor
    assert dbl.speed * dbl.half_period == pytest.approx(k * train.speed * train.half_period / 2)
    assert k == pytest.approx(1.45) and round(k / 0.05, 9) % 1 == 0
    steer = SidewindingSteering(head_compensation=True)
    for tr in (*shapes.values(), *scaled_shapes_3d(side=-1).values()):
        check_track_3d(tr, track_seconds(tr), steer)
    less = SinePath(dbl.speed, dbl.amplitude * (k - 0.05) / k,
                    dbl.half_period * (k - 0.05) / k, dbl.straight, 1)
    with pytest.raises(ValueError, match="tighter than the 3-D snake can turn"):
        check_track_3d(less, 120.0, steer)                             # k is the smallest
    assert scaled_shape_3d("ladder", side=-1).vertices[2, 1] == pytest.approx(-0.5)


def test_a_shape_the_scaling_cannot_fit_is_a_clear_error():
    from snakelab.tasks.tracking3d import scaled_shape_3d
    from snakelab.tasks.tracks import training_sine

    steep = training_sine(speed=0.1, amplitude=1.0, half_period=5.0)   # 1 m wavelength, A 1 m
    with pytest.raises(ValueError, match=r"zigzag .* does not fit the 3-D snake even scaled up "
                                         r"1.2× \(max_scale\).*tighter than the 3-D snake can"):
        scaled_shape_3d("zigzag", training=steep, max_scale=1.2)
    with pytest.raises(ValueError, match="kind must be one of"):
        scaled_shape_3d("spiral")
    with pytest.raises(ValueError, match="side must be"):
        scaled_shape_3d("zigzag", side=0)
    with pytest.raises(ValueError, match="max_scale"):
        scaled_shape_3d("zigzag", max_scale=0.5)
    with pytest.raises(TypeError, match="training"):
        scaled_shape_3d("zigzag", training=lambda t: t)


def test_until_learned_stops_once_both_sides_reached_the_step_limit():
    from snakelab.tasks.tracking3d import Tracking3DParams, train_tracking_3d

    short = Tracking3DParams(max_steps=15, sensor="projection", start_heading_spread=0.6)
    tr = train_tracking_3d(400, seed=2, params=short, until_learned=True)
    full = [e for e in tr.episodes if e["termination"] == "step limit"]
    assert {e["side"] for e in full} == {1, -1}
    assert tr.learned_at() == tr.steps < 400                # it stopped at the learning
    assert {e["side"] for e in tr.episodes[:-1] if e["termination"] == "step limit"} != {1, -1}
    budget = train_tracking_3d(60, seed=2, params=short)
    assert budget.steps == 60 and budget.learned_at() is not None


def test_no_opengl_means_a_clear_error_that_names_the_projection(monkeypatch):
    import snakelab.sim3d as sim3d
    from snakelab.tasks.tracking3d import Tracking3D, Tracking3DParams

    monkeypatch.setattr(sim3d, "rendering_available", lambda: False)
    with pytest.raises(RuntimeError, match="sensor='projection'"):
        Tracking3D(params=Tracking3DParams(sensor="render"))
    Tracking3D(params=Tracking3DParams(sensor="projection"))           # needs no OpenGL


@pytest.mark.slow
def test_the_readmes_3d_example_runs_as_written(capsys):
    import re
    from pathlib import Path

    readme = (Path(__file__).parents[1] / "README.md").read_text()
    block = re.search(r"<!-- 3d-example -->\n```python\n(.*?)```", readme, re.S)
    assert block, "README.md lacks the 3-D example"
    exec(compile(block.group(1), "README 3-D example", "exec"), {})
    out = capsys.readouterr().out
    curvature = float(re.search(r"curvature=([-0-9.e]+)", out).group(1))
    offset = float(re.search(r"mean_abs_offset=([-0-9.e]+)", out).group(1))
    assert abs(curvature - 1.0) < 0.1 and offset > 0.188               # untrained: off-centre


def test_the_3d_task_shares_the_planar_tasks_episodes_and_checks():
    from snakelab.tasks.common import TargetEpisodes
    from snakelab.tasks.tracking import TargetTracking, TrackingParams
    from snakelab.tasks.tracking3d import Tracking3D, Tracking3DParams

    assert issubclass(Tracking3D, TargetEpisodes) and issubclass(TargetTracking, TargetEpisodes)
    assert issubclass(Tracking3DParams, TrackingParams)
    with pytest.raises(ValueError, match="lost_steps"):
        Tracking3DParams(lost_steps=0)                 # the planar checks run first
    with pytest.raises(ValueError, match="gap"):
        Tracking3DParams(gap=0.05)
    task = Tracking3D(params=Tracking3DParams(sensor="projection", start_heading_spread=0.3))
    rng = np.random.default_rng(0)
    sides, turns = [], []
    for _ in range(4):
        task._next_episode(rng)
        sides.append(task.side)
        turns.append(task._turn)
    assert sides == [1, -1, 1, -1] and task.episodes_started == 4
    assert all(abs(t) <= 0.3 for t in turns) and len(set(turns)) == 4


def test_the_entry_functions_train_the_budget_with_the_projection_and_summarise():
    from dataclasses import replace

    from snakelab.tasks.tracking3d import entry

    assert entry.TRAINING_PROJECTION.sensor == "projection"
    assert entry.TRAINING_PROJECTION.start_heading_spread == pytest.approx(math.pi / 4)
    short = replace(entry.TRAINING_PROJECTION, max_steps=15)   # learned within a few episodes
    whole = entry.train(200, seed=2, params=short)
    first = entry.train(200, seed=2, params=short, until_learned=True)
    assert whole.steps == 200 and whole.learned_at() is not None
    assert whole.learned_at() < 200
    assert first.steps == first.learned_at() == whole.learned_at()
    assert "trained on to the end" in entry.summarize(whole)[1]
    assert "stopped there" in entry.summarize(first)[1]
    tr = entry.train(40, seed=4)
    again = entry.train(40, seed=4)
    np.testing.assert_array_equal(tr.network.weights, again.network.weights)
    assert tr.budget == 40 and tr.steps == 40 and tr.learned_at() is None
    facts, line = entry.summarize(tr)
    assert facts["steps"] == 40 and facts["trained_steps"] == 40
    assert facts["learned_at_step"] is None and facts["sensor"] == "projection"
    assert line.startswith("trained 40 steps (budget 40)") and "not learned yet" in line
    spec = entry.sweep_spec()
    assert set(spec.headline) <= set(spec.metrics) and spec.steps == 30_000
    assert spec.build(spec.defaults())["params"].sensor == "projection"
    with pytest.raises(ValueError, match="W_min"):
        spec.configure({"W_min": 3000.0, "W_max": 2000.0}, "tracking-3d")
    assert set(entry.baselines(0)) == {"Braitenberg", "untrained"}
    ev = entry.evaluate(tr.network, steps=30, seed=1)
    assert ev.steps == 30 and ev.finished
