"""The chapter-8 demo functions (snakelab.widgets_sensors) and the chapter-8 references."""

from __future__ import annotations

import math

import numpy as np
import pytest

from snakelab.grading import check, exercise
from snakelab.grading.ch08 import frame_events, project_points, proximity_reading
from snakelab.sim2d import Camera, CameraParams, ProximitySensors, World
from snakelab.widgets_sensors import (CONTROL_STEP, SCENES, camera_geometry_demo, drive, make_scene,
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


def test_sensor_demo_numbers_match_its_run():
    demo = sensor_demo(frequency_hz=0.75, bias_deg=0.0, scene="obstacle_training", duration=3.0)
    run = demo.run
    assert len(demo.figure.axes) >= 4
    assert demo.closest == pytest.approx(run.proximity.min())
    np.testing.assert_array_equal(demo.accumulated, run.events[-10:].astype(int).sum(axis=0))
    assert set(SCENES) >= {"obstacle_training", "two_rooms", "tracking_arena", "eight_maze"}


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
