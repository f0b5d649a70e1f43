"""The chapter-8 demo functions (snakelab.widgets.sensors) and the chapter-8 references."""

from __future__ import annotations

import math

import numpy as np
import pytest

from snakelab.grading import check, exercise
from snakelab.grading.ch08 import frame_events, project_points, proximity_reading
from snakelab.sim2d import Camera, CameraParams, ProximitySensors, World
from snakelab.widgets.sensors import (CONTROL_STEP, SCENES, camera_geometry_demo, camera_view,
                                      decoder_demo, drive, dvs_encoder_demo, dvs_turn_demo,
                                      frame_pair, image_encoder_demo, make_scene,
                                      proximity_encoding_demo, proximity_sweep, scene_view,
                                      sensor_demo, wall_edge_rows)


def _box_world() -> World:
    """A closed 6 m × 4 m room without a target (so only the snake's motion changes images)."""
    w = World(name="box")
    w.add_wall([(-4.0, -2.0), (2.0, -2.0), (2.0, 2.0), (-4.0, 2.0)], height=0.8, closed=True)
    return w


# -- the camera model --------------------------------------------------------------------------
def test_wall_edge_rows_agree_with_camera_project():
    p = CameraParams(width=80, height=60)
    cam = Camera(p)
    for z, h in [(1.0, 0.5), (2.5, 1.0), (7.0, 3.0)]:
        top, bottom = wall_edge_rows(z, h, p)
        x = p.mount_offset + z                            # head at the origin facing +x
        _, v, depth = cam.project([[x, 0.3, h], [x, -0.2, 0.0]], (0.0, 0.0, 0.0))
        np.testing.assert_allclose([top, bottom], v, rtol=1e-12)
        np.testing.assert_allclose(depth, [z, z], rtol=1e-12)
    # a wall at the camera's height has its top edge on the horizon (the middle row)
    assert wall_edge_rows(3.0, p.mount_height, p)[0] == pytest.approx(p.height / 2)


@pytest.mark.parametrize("zn, hn, zf, hf", [(2.0, 0.3, 4.0, 1.0), (1.3, 0.5, 3.1, 2.0)])
def test_rendered_walls_cover_the_predicted_rows_with_occlusion(zn, hn, zf, hf):
    demo = camera_geometry_demo(zn, hn, zf, hf, width=96, height=96)
    covered = lambda top, bottom: (math.ceil(top - 0.5), math.floor(bottom - 0.5))  # noqa: E731
    assert demo.centre_near == covered(*demo.near_rows)
    assert demo.edge_far == covered(*demo.far_rows)
    # in the centre column the far wall shows only above the near wall's top edge
    assert demo.centre_far == (demo.edge_far[0], demo.centre_near[0] - 1)
    assert demo.image.shape == (96, 96, 3)


def test_camera_geometry_bad_input():
    with pytest.raises(ValueError, match="distance"):
        wall_edge_rows(0.0, 1.0)
    with pytest.raises(ValueError, match="far_distance"):
        camera_geometry_demo(near_distance=3.0, far_distance=2.0)


# -- driving -------------------------------------------------------------------------------------
def test_drive_samples_every_control_step_and_reads_consistently():
    run = drive(_box_world(), frequency_hz=0.75, bias_deg=0.0, duration=1.0,
                head_pose=(0.0, 0.0, 0.0))
    n = int(round(1.0 / CONTROL_STEP)) + 1
    assert run.t.shape == (n,) and run.poses.shape == (n, 3)
    np.testing.assert_allclose(np.diff(run.t), CONTROL_STEP, atol=1e-9)
    assert run.images.shape == (n, 64, 64, 3) and run.events.shape == (n, 128, 128)
    assert run.proximity.shape == (n, 5)
    assert np.all((run.proximity >= 0.1) & (run.proximity <= 1.0))
    sensors = ProximitySensors()
    for k in (0, n // 2, n - 1):
        np.testing.assert_allclose(run.proximity[k], sensors.read(run.world, run.poses[k]))
        np.testing.assert_array_equal(run.images[k], Camera().render(run.world, run.poses[k]))
    assert run.n_events[0] == 0 and run.n_events[1:].sum() > 100   # a moving head sees edges


def test_a_still_head_sees_no_events_and_a_moving_one_goes_forward():
    # f = 0 freezes the wave: the body bends into it, creeps and comes to rest
    still = drive(World(name="empty"), frequency_hz=0.0, duration=8.0, head_pose=(0.0, 0.0, 0.0))
    at_rest = np.all(np.abs(np.diff(still.poses, axis=0)) < 1e-9, axis=1)
    assert at_rest.sum() >= 5
    assert np.all(still.n_events[1:][at_rest] == 0)
    assert still.n_events[1:][~at_rest].sum() > 0
    go = drive(_box_world(), frequency_hz=0.75, duration=2.0, head_pose=(-0.5, 0.0, 0.0))
    assert go.poses[-1, 0] - go.poses[0, 0] > 0.3


def test_bias_steers_left_and_right():
    def heading_change(bias):
        w = World(name="empty")
        run = drive(w, frequency_hz=0.75, bias_deg=bias, duration=2.5, head_pose=(0.0, 0.0, 0.0))
        return run.poses[-1, 2] - run.poses[0, 2]

    left, right = heading_change(5.0), heading_change(-5.0)
    assert left > 0.3 and right < -0.3


def test_proximity_sees_a_wall_ahead():
    run = drive(_box_world(), frequency_hz=0.0, duration=0.1, head_pose=(1.2, 0.0, 0.0))
    forward = run.sensors.params.names.index("forward")
    # the nose sensor is 0.175 m ahead of the head centre; the wall is at x = 2
    assert run.proximity[0, forward] == pytest.approx(2.0 - 1.2 - 0.175)


def test_drive_and_scene_bad_input():
    w = _box_world()
    drive(w, duration=0.1, head_pose=(0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="already holds a snake"):
        drive(w, duration=0.1)
    with pytest.raises(ValueError, match="frequency_hz"):
        drive(_box_world(), frequency_hz=-1.0)
    with pytest.raises(ValueError, match="bias_deg"):
        drive(_box_world(), bias_deg=90.0)
    with pytest.raises(ValueError, match="scene"):
        make_scene("moon")
    # found by a probe: 0.0074 s sampled every 5 ms without a word
    with pytest.raises(ValueError, match=r"control_step must be a multiple of the physics step "
                                         r"0\.005 s, got 0\.0074 s \(the nearest: 0\.005 s\)"):
        drive(_box_world(), duration=0.1, control_step=0.0074)
    run = drive(_box_world(), duration=0.1, control_step=0.025)
    np.testing.assert_allclose(np.diff(run.t), 0.025)


def test_sensor_demo_numbers_match_its_run():
    demo = sensor_demo(frequency_hz=0.75, bias_deg=0.0, scene="obstacle_training", duration=3.0)
    run = demo.run
    assert len(demo.figure.axes) >= 4
    assert demo.closest == pytest.approx(run.proximity.min())
    np.testing.assert_array_equal(demo.accumulated, run.events[-10:].astype(int).sum(axis=0))
    assert set(SCENES) >= {"obstacle_training", "two_rooms", "tracking_arena", "eight_maze"}
    assert demo.figure.axes[2].get_title().startswith("DVS: last 10 frames")


def test_sensor_demo_says_how_many_frames_a_short_drive_summed():
    """Found by a probe: a 0.1 s drive has 3 frames, and the title said "last 10 frames"."""
    demo = sensor_demo(duration=0.1)
    assert len(demo.run.events) == 3
    assert demo.figure.axes[2].get_title().startswith("DVS: all 3 frames of the drive")


# -- the other figures of part 1 ---------------------------------------------------------------
def test_scene_view_sets_the_limits_and_draws_the_sensors():
    w = make_scene("obstacle_training")
    pose = w.extras["start_pose"]
    ax = scene_view(w, camera=Camera(), sensors=ProximitySensors(), xlim=(-5, 6), ylim=(-3, 5),
                    pose=pose)
    assert ax.get_xlim() == (-5.0, 6.0) and ax.get_ylim() == (-3.0, 5.0)
    assert len(ax.lines) >= len(w.geometry().segments) + 5 and len(ax.patches) >= 2


def test_camera_view_shows_the_frame_and_its_depth():
    w = _box_world()
    view = camera_view(w, (0.0, 0.0, 0.0), depth_clip=3.0)
    cam = Camera()
    np.testing.assert_array_equal(view.image, cam.render(w, (0.0, 0.0, 0.0)))
    np.testing.assert_array_equal(view.depth, cam.last_depth)
    shown = view.figure.axes[1].images[0].get_array()
    assert float(shown.max()) == 3.0
    with pytest.raises(ValueError, match="depth_clip"):
        camera_view(w, (0.0, 0.0, 0.0), depth_clip=0.0)


def test_proximity_sweep_reads_each_pose():
    w = _box_world()
    xs = np.linspace(-1.0, 1.0, 5)
    sweep = proximity_sweep(w, xs, y=0.0, yaw=0.0)
    sensors = ProximitySensors()
    np.testing.assert_array_equal(sweep.readings, [sensors.read(w, (x, 0.0, 0.0)) for x in xs])
    forward = sensors.params.names.index("forward")
    # the wall at x = 2 comes nearer as the head moves towards it
    assert np.all(np.diff(sweep.readings[xs > 0.7, forward]) <= 0)
    assert sweep.readings[-1, forward] == pytest.approx(2.0 - 1.0 - 0.175)


def test_dvs_turn_demo_still_sees_nothing_turning_sees_edges():
    w = make_scene("obstacle_training")
    demo = dvs_turn_demo(w, w.extras["start_pose"], turn_deg=2.0, size=64)
    assert not demo.still.any()
    assert (demo.events > 0).sum() > 10 and (demo.events < 0).sum() > 10
    assert demo.before.shape == (64, 64, 3) and len(demo.figure.axes) == 4   # 3 panels, 1 key
    key = demo.figure.axes[3]
    assert [t.get_text() for t in key.get_yticklabels()] == ["OFF (darker)", "none", "ON (brighter)"]
    assert all(a.get_xlabel() == "column [px]" for a in demo.figure.axes[:3])


def test_frame_pair_draws_two_frames():
    fig = frame_pair(np.zeros((4, 4, 3)), np.ones((4, 4, 3)), titles=("a", "b"))
    assert [a.get_title() for a in fig.axes] == ["a", "b"]


# -- part 2: encoders and decoder ---------------------------------------------------------------
def test_image_encoder_demo_encodes_the_ball_only_in_the_mask():
    from snakelab.coding import ImageRateParams, image_to_rates
    from snakelab.sim2d import red_mask

    run = drive(make_scene("tracking_arena"), frequency_hz=0.75, duration=1.0)
    k = int(np.argmax(run.target_pixels))
    assert run.target_pixels[k] == red_mask(run.images[k]).sum() > 0
    demo = image_encoder_demo(run.images[k], seed=3)
    p = ImageRateParams(full_scale=1.0)
    np.testing.assert_array_equal(demo.rates_red, image_to_rates(run.images[k], p))
    np.testing.assert_array_equal(demo.rates_mask,
                                  image_to_rates(red_mask(run.images[k]).astype(float), p))
    assert demo.rates_mask.max() > 0 and demo.rates_red.mean() > demo.rates_mask.mean()
    assert demo.counts.shape == (500, 64)
    np.testing.assert_array_equal(image_encoder_demo(run.images[k], seed=3).counts, demo.counts)


def test_proximity_encoding_demo_counts_one_window_per_sample():
    from snakelab.coding import ProximityEncoder

    run = drive(_box_world(), frequency_hz=0.75, duration=1.0, head_pose=(0.8, 0.0, 0.0))
    demo = proximity_encoding_demo(run)
    enc = ProximityEncoder(5)
    np.testing.assert_array_equal(demo.spikes, [enc.encode(d).sum(axis=0) for d in run.proximity])
    assert demo.spikes.min() >= 1 and demo.spikes.max() <= 11


def test_the_notebook_drive_passes_the_obstacle_within_sensor_range():
    # notebook 08b, §2: start 3 m before the cylinder and 1.5 m to its right, heading 16° right
    # (the wave's first strokes turn the snake ≈ 16° left), so the head passes 0.5–1 m from it
    world = make_scene("obstacle_training")
    cylinder = world.objects[0]
    cx, cy = cylinder.center
    for duration in (3.0, 4.0):                                   # fast mode and the full drive
        run = drive(make_scene("obstacle_training"), frequency_hz=0.75, duration=duration,
                    head_pose=(cx - 3.0, cy - 1.5, math.radians(-16.0)))
        assert not run.collided
        assert run.proximity.min() < 0.5 * run.sensors.params.max_range
        left = [run.sensors.params.names.index(n) for n in ("left_front", "left_rear")]
        right = [run.sensors.params.names.index(n) for n in ("right_front", "right_rear")]
        assert run.proximity[:, left].min() < 1.0 and np.all(run.proximity[:, right] == 1.0)
        spikes = proximity_encoding_demo(run).spikes
        # nothing near: 1 or 2 spikes per window (bias alone, the membrane carried over)
        assert spikes[:, right].min() == 1 and spikes[:, right].max() == 2
        assert spikes[:, left].max() >= 6


def test_the_carried_membrane_gives_1_25_spikes_per_window_for_nothing_near():
    from snakelab.coding import ProximityEncoder, ProximityEncoderParams

    far = ProximityEncoder(1).encode_counts(np.ones((40, 1)))[:, 0]
    np.testing.assert_array_equal(far[:4], [1, 1, 1, 2])        # one spike every 40 ms
    assert far.mean() == pytest.approx(1.25)
    assert ProximityEncoder.spike_count(0.0, ProximityEncoderParams()) == 1   # from u = 0
    touching = ProximityEncoder(1).encode_counts(np.full((90, 1), 1e-6))[:, 0]  # x = 1
    assert set(touching) == {11, 12} and touching.mean() == pytest.approx(500 / 45, abs=0.02)


def test_dvs_encoder_demo_uses_the_last_ten_frames():
    from snakelab.coding import DVSEncoder

    run = drive(make_scene("eight_maze"), frequency_hz=0.75, duration=1.0)
    demo = dvs_encoder_demo(run.events)
    np.testing.assert_array_equal(demo.accumulated, np.abs(run.events[-10:].astype(int)).sum(axis=0))
    enc = DVSEncoder()
    for ev in run.events[-10:]:
        enc.add(ev)
    np.testing.assert_array_equal(demo.counts, enc.counts())
    np.testing.assert_array_equal(demo.rates, enc.rates())
    assert demo.counts.shape == (5, 8)
    assert demo.saturated == int(np.sum(demo.rates >= 300.0))
    assert len(demo.figure.axes) == 6                             # three images, three colour bars
    # a larger count_max keeps the wall structure: fewer blocks saturate
    from snakelab.coding import DVSEncoderParams

    coarse = dvs_encoder_demo(run.events, DVSEncoderParams(count_max=4 * 256))
    assert coarse.saturated < demo.saturated
    np.testing.assert_array_equal(coarse.counts, demo.counts)
    with pytest.raises(ValueError, match="events"):
        dvs_encoder_demo(run.events[0])


def test_decoder_demo_bias_and_radius():
    from snakelab.coding import SteeringDecoder, bias_to_radius

    nl, nr = np.array([0, 25, 25, 0, 0]), np.array([0, 0, 25, 25, 0])
    demo = decoder_demo(nl, nr, effective_length=2.5, n_joints=8)
    dec = SteeringDecoder()
    np.testing.assert_array_equal(demo.bias, [dec.update(a, b) for a, b in zip(nl, nr)])
    turning = demo.bias != 0
    np.testing.assert_array_equal(demo.radius[turning], bias_to_radius(demo.bias[turning], 2.5, 8))
    assert demo.bias[0] == 0.0 and demo.bias[1] > 0 and demo.bias[3] < demo.bias[2]
    assert demo.bias[4] == demo.bias[3]                          # a silent step keeps the course
    # a zero bias drives straight ahead (as RadiusLimit leaves it), not on a 25 m circle
    assert demo.radius[0] == np.inf and demo.radius[2] == np.inf   # 25 vs 25 spikes: C = 0
    counts_ax, bias_ax = demo.figure.axes[:2]
    # the count of step k spans k − ½ … k + ½, centred on the bias point k
    for stairs in counts_ax.patches:
        np.testing.assert_allclose(stairs.get_data().edges, np.arange(len(nl) + 1) - 0.5)
    np.testing.assert_array_equal(bias_ax.lines[0].get_xdata(), np.arange(len(nl)))
    assert counts_ax.get_shared_x_axes().joined(counts_ax, bias_ax)


# -- the chapter-8 references -------------------------------------------------------------------
def test_project_points_known_answers():
    p = CameraParams(width=64, height=48, fov=math.pi / 2)
    ahead = [p.mount_offset + 2.0, 0.0, p.mount_height]          # on the optical axis
    left45 = [p.mount_offset + 2.0, 2.0, p.mount_height]         # 45° left, on the horizon
    got = project_points(np.array([ahead, left45]), np.zeros(3), p)
    np.testing.assert_allclose(got, [[32.0, 24.0, 2.0], [0.0, 24.0, 2.0]], atol=1e-12)
    # the same point seen from a head turned by +90° about (1, 1)
    q = project_points(np.array([[1.0, 1.0 + p.mount_offset + 2.0, p.mount_height]]),
                       np.array([1.0, 1.0, math.pi / 2]), p)
    np.testing.assert_allclose(q, [[32.0, 24.0, 2.0]], atol=1e-12)


def test_proximity_reading_known_answers_and_the_sensor_class():
    wall = np.array([[0.5, -1.0, 0.5, 1.0]])
    assert proximity_reading([0.0, 0.0], 0.0, wall, 0.1, 1.0) == pytest.approx(0.5)
    assert proximity_reading([0.0, 0.0], math.pi / 4, wall, 0.1, 1.0) == pytest.approx(0.5 * 2**0.5)
    assert proximity_reading([0.45, 0.0], 0.0, wall, 0.1, 1.0) == pytest.approx(0.1)   # too close
    assert proximity_reading([-0.7, 0.0], 0.0, wall, 0.1, 1.0) == 1.0                   # too far
    assert proximity_reading([0.0, 0.0], math.pi, wall, 0.1, 1.0) == 1.0                # behind
    # the reference agrees with ProximitySensors on a room
    w = _box_world()
    sensors = ProximitySensors()
    for pose in [(1.3, 1.2, 0.3), (-3.5, -1.4, 2.5)]:
        origins, angles = sensors.rays(pose)
        mine = [proximity_reading(o, a, w.geometry().segments, 0.1, 1.0)
                for o, a in zip(origins, angles)]
        np.testing.assert_allclose(mine, sensors.read(w, pose))


def _events_log_ratio(previous, current, threshold, eps):
    lum = lambda im: 0.299 * im[..., 0] + 0.587 * im[..., 1] + 0.114 * im[..., 2]  # noqa: E731
    d = np.log((lum(np.asarray(current)) + eps) / (lum(np.asarray(previous)) + eps))
    return np.where(d > threshold, 1, np.where(d < -threshold, -1, 0))


def test_frame_events_grading_accepts_equivalent_formulas_and_rejects_a_flipped_sign():
    ex = exercise("8.3")
    assert check(ex, _events_log_ratio, verbose=False).earned == ex.points
    flipped = lambda a, b, th, eps: -frame_events(a, b, th, eps)  # noqa: E731
    assert check(ex, flipped, verbose=False).earned < ex.points
    a = np.full((2, 2, 3), 0.5)
    b = a.copy()
    b[0, 0], b[1, 1] = 0.9, 0.2
    np.testing.assert_array_equal(frame_events(a, b, 0.15, 1e-3), [[1, 0], [0, -1]])
