"""Tests of snakelab.analysis against signals with known answers."""

import math

import numpy as np
import pytest

from snakelab.analysis import (fit_circle, forward_speed, head_roll_turns, locomotion_speeds,
                               path_length, sideways_speed, torque_load, track_deviation,
                               transition_torque_ratio, turning_circle, whole_periods,
                               yaw_amplitude)


def test_fit_circle_recovers_centre_and_radius_from_a_noisy_arc():
    rng = np.random.default_rng(0)
    th = np.linspace(0.3, 2.5, 200)
    xy = np.c_[4 + 7 * np.cos(th), -2 + 7 * np.sin(th)] + rng.normal(0, 0.02, (200, 2))
    fit = fit_circle(xy)
    assert fit.radius == pytest.approx(7, rel=0.01)
    np.testing.assert_allclose(fit.center, [4, -2], atol=0.1)
    assert fit.rms == pytest.approx(0.02, rel=0.3)
    assert fit.residuals.shape == (200,)


def test_fit_circle_rejects_bad_points():
    with pytest.raises(ValueError, match="collinear"):
        fit_circle(np.c_[np.arange(10.0), 2 * np.arange(10.0)])
    with pytest.raises(ValueError, match="shape"):
        fit_circle(np.zeros((5, 3)))
    with pytest.raises(ValueError, match="at least 3"):
        fit_circle(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="finite"):
        fit_circle([[0, 0], [1, np.nan], [2, 1]])


def test_yaw_amplitude_ignores_the_mean_heading_drift():
    t = np.linspace(0, 10, 2001)
    yaw = 0.3 * t + 0.5 * np.sin(2 * np.pi * 0.75 * t)
    assert yaw_amplitude(t, yaw, period=1 / 0.75) == pytest.approx(0.5, rel=0.01)
    wrapped = np.angle(np.exp(1j * yaw))           # wrapping to (−π, π] must not matter
    assert yaw_amplitude(t, wrapped, period=1 / 0.75) == pytest.approx(0.5, rel=0.01)


def test_whole_periods_window():
    t = np.arange(0, 10.001, 0.01)
    m = whole_periods(t, 2.0, 3.0)
    assert t[m][0] == pytest.approx(4.0, abs=0.011)
    with pytest.raises(ValueError, match="period"):
        whole_periods(t, 20.0, 0.0)


def test_path_length_and_speed():
    t = np.linspace(0, 2, 5)
    xy = np.c_[t * 3.0, np.zeros(5)]
    assert path_length(xy) == pytest.approx(6.0)
    assert forward_speed(t, xy) == pytest.approx(3.0)
    zig = np.array([[0, 0], [1, 1], [2, 0]])
    assert path_length(zig) == pytest.approx(2 * np.sqrt(2))


def test_track_deviation_known_distances():
    track = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]])          # an L: along x, then up
    pts = np.array([[1.0, 0.5],      # above the first leg: 0.5
                    [3.0, 1.0],      # right of the second leg: 1
                    [-3.0, 4.0],     # beyond the start: distance to (0, 0) = 5
                    [2.0, 0.0],      # on the corner: 0
                    [1.5, 0.2]])     # inside the corner, nearer the first leg: 0.2
    np.testing.assert_allclose(track_deviation(track, pts), [0.5, 1.0, 5.0, 0.0, 0.2], atol=1e-12)
    # repeated track points (zero-length segments) change nothing
    np.testing.assert_allclose(track_deviation(np.repeat(track, 2, axis=0), pts),
                               track_deviation(track, pts), atol=1e-12)
    # a point on a densely sampled circle's track lies on it; the centre is one radius away
    a = np.linspace(0, 2 * np.pi, 2001)
    circle = np.column_stack([np.cos(a), np.sin(a)])
    sagitta = 1.0 - np.cos(np.pi / 2000)                               # chords cut inside the circle
    assert 1.0 - sagitta - 1e-12 <= track_deviation(circle, [[0.0, 0.0]])[0] <= 1.0
    assert track_deviation(circle, circle[::7] * 1.1).max() == pytest.approx(0.1, abs=1e-12)
    # more than one chunk of points
    many = np.column_stack([np.linspace(0, 2, 1000), np.full(1000, -0.3)])
    np.testing.assert_allclose(track_deviation(track, many), 0.3, atol=1e-12)


def test_track_deviation_rejects_bad_input():
    with pytest.raises(ValueError, match="path"):
        track_deviation([[0.0, 0.0]], [[1.0, 1.0]])
    with pytest.raises(ValueError, match="points"):
        track_deviation([[0.0, 0.0], [1.0, 0.0]], [[1.0, np.nan]])
    with pytest.raises(ValueError, match="path"):
        track_deviation([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], [[1.0, 1.0]])


# -- the turning circle (thesis Fig. 3.4) ---------------------------------------------------------
def _wiggly_circle(radius, period=4.0 / 3.0, duration=12.0, dt=0.01, wiggle=0.2):
    """A head path: a circle of signed radius around (1, 2) with a lateral wiggle of one period."""
    t = np.arange(0.0, duration + dt / 2, dt)
    speed = 0.5
    ang = speed * t / radius                               # counter-clockwise for radius > 0
    r = abs(radius) + wiggle * np.sin(2 * np.pi * t / period)
    start = -np.pi / 2 if radius > 0 else np.pi / 2
    xy = np.c_[1.0 + r * np.cos(start + ang), 2.0 + r * np.sin(start + ang)]
    return t, xy, period


@pytest.mark.parametrize("radius", [1.0, 3.0, -2.0])
def test_turning_circle_recovers_the_signed_radius_of_a_wiggly_path(radius):
    t, xy, period = _wiggly_circle(radius)
    circle = turning_circle(t, xy, period, start=1.0)
    assert circle.radius == pytest.approx(radius, rel=2e-3)
    assert circle.fit.radius == pytest.approx(abs(radius), rel=2e-3)
    np.testing.assert_allclose(circle.fit.center, [1.0, 2.0], atol=0.01 * abs(radius))
    kept = t[circle.window]
    n_periods = (kept[-1] - kept[0]) / period
    assert kept[0] >= 1.0 and n_periods == pytest.approx(round(n_periods), abs=0.01 / period)


def test_turning_circle_needs_a_whole_period_after_the_start():
    t, xy, period = _wiggly_circle(2.0, duration=2.0)
    with pytest.raises(ValueError, match="period"):
        turning_circle(t, xy, period, start=1.0)


# -- the peak-torque ratio of a transition (thesis §4.4, §7.3) -------------------------------------
def _torque_record():
    t = np.round(np.arange(1, 101) * 0.05, 10)             # 0.05 … 5 s
    tau = np.full((t.size, 3), 1.0)
    tau[(t > 2.5) & (t <= 3.0), 1] = -4.0                  # steady peak of one joint before 3 s
    tau[np.isclose(t, 3.5)] = [3.0, -3.0, 3.0]             # all joints after the switch
    tau[(t > 0.5) & (t < 0.95), 0] = 9.0                   # an old peak, outside the windows
    tau[np.isclose(t, 4.5), 2] = 50.0                      # more than a second after: ignored
    return t, tau


def test_transition_torque_ratio_max_and_sum_over_the_joints():
    t, tau = _torque_record()
    assert transition_torque_ratio(t, tau, 3.0, joints="max") == pytest.approx(3.0 / 4.0)
    assert transition_torque_ratio(t, tau, 3.0, joints="sum") == pytest.approx(9.0 / 6.0)
    np.testing.assert_array_equal(torque_load(tau, "sum"), np.abs(tau).sum(axis=1))
    load = np.abs(tau).sum(axis=1)                          # one load per row: used as it is
    assert transition_torque_ratio(t, load, 3.0, joints="sum") == pytest.approx(9.0 / 6.0)


def test_transition_torque_ratio_windows_and_tolerance():
    t, tau = _torque_record()
    # a reference after the switch (a start-up from rest): steady 1.0 in (4.6, 5.0]
    assert transition_torque_ratio(t, tau, 3.0, reference=(1.6, 2.0)) == pytest.approx(3.0)
    # the row at t = 3.0 holds the old peak; a switch a hair before it moves the row after it
    # only without tolerance
    assert transition_torque_ratio(t, tau, 3.0 - 1e-12) == pytest.approx(4.0 / 4.0)
    assert transition_torque_ratio(t, tau, 3.0 - 1e-12, tolerance=1e-9) == pytest.approx(0.75)


@pytest.mark.parametrize("kwargs", [dict(joints="mean"), dict(reference=(0.0, -1.0)),
                                    dict(tolerance=-1.0)])
def test_transition_torque_ratio_rejects_bad_arguments(kwargs):
    t, tau = _torque_record()
    with pytest.raises(ValueError):
        transition_torque_ratio(t, tau, 3.0, **kwargs)


def test_transition_torque_ratio_rejects_a_record_too_short():
    t, tau = _torque_record()
    with pytest.raises(ValueError, match="cover"):
        transition_torque_ratio(t, tau, 4.5)                 # ends before 5.5 s
    with pytest.raises(ValueError, match="cover"):
        transition_torque_ratio(t, tau, 1.0)                 # starts after −1 s
    with pytest.raises(ValueError, match="one row per time"):
        transition_torque_ratio(t[:-1], tau, 3.0)


# -- motion of the 3-D snake relative to its body (thesis §7.2) -----------------------------------
@pytest.mark.parametrize("heading", [0.0, 0.7, -2.5])
def test_sideways_speed_known_answer_in_any_heading(heading):
    t = np.linspace(0.0, 2.0, 41)
    c, s = math.cos(heading), math.sin(heading)
    axis = np.tile([c, s], (t.size, 1))
    v_along, v_left = 0.05, -0.12
    vel = v_along * np.array([c, s]) + v_left * np.array([-s, c])
    wobble = 0.01 * np.sin(2 * math.pi * t)[:, None] * np.array([c, s])   # back to 0 at the end
    xy = np.array([1.0, -2.0]) + t[:, None] * vel + wobble
    assert sideways_speed(t, xy, axis) == pytest.approx(v_left, abs=1e-12)


def test_sideways_speed_rejects_bad_input():
    with pytest.raises(ValueError):
        sideways_speed([0.0, 1.0], np.zeros((3, 2)), np.ones((2, 2)))
    with pytest.raises(ValueError):
        sideways_speed([1.0, 1.0], np.zeros((2, 2)), np.ones((2, 2)))


def test_locomotion_speeds_known_answer_turning_body():
    t = np.arange(0.0, 10.0 + 1e-9, 0.05)
    heading = 0.3 + 0.02 * t                               # the body turns slowly
    axis = np.c_[np.cos(heading), np.sin(heading)]
    v_along, v_left = 0.04, -0.1
    vel = v_along * axis + v_left * np.c_[-axis[:, 1], axis[:, 0]]
    xy = np.cumsum(vel * 0.05, axis=0)
    sp = locomotion_speeds(t, xy, axis, t0=2.0, window=2.0)
    assert sp.along == pytest.approx(v_along, rel=0.01)
    assert sp.sideways == pytest.approx(v_left, rel=0.01)
    assert sp.turn == pytest.approx(0.02 * 8.0, rel=1e-6)
    assert sp.speed == pytest.approx(math.hypot(v_along, v_left), rel=0.02)
    with pytest.raises(ValueError, match="window"):
        locomotion_speeds(t, xy, axis, t0=9.0, window=2.0)
    with pytest.raises(ValueError, match="two records"):
        locomotion_speeds(t, xy, axis, t0=20.0)


def test_head_roll_turns_known_answer():
    ang = np.linspace(0.0, -2.5 * 2 * math.pi, 200)      # 2.5 turns about the local x axis
    yaw = 0.8                                             # in any heading
    qx = np.stack([np.cos(ang / 2), np.sin(ang / 2), 0 * ang, 0 * ang], axis=1)
    qz = np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])
    w1, x1, y1, z1 = qz
    w2, x2, y2, z2 = qx.T                                 # q = qz ⊗ qx
    q = np.stack([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                  w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2], 1)
    assert head_roll_turns(q) == pytest.approx(-2.5, abs=1e-9)
    assert head_roll_turns(np.zeros((0, 4))) == 0.0


# -- found by trying unseen cases (issue probe11) -------------------------------------------
def test_transition_ratio_of_a_zero_reference_is_an_error_not_nan():
    """All-zero torques gave nan (0/0) with a RuntimeWarning."""
    from snakelab.analysis import transition_torque_ratio

    t = np.linspace(0.0, 10.0, 101)
    with pytest.raises(ValueError, match="reference window .* peak torque load of 0"):
        transition_torque_ratio(t, np.zeros((101, 8)), 5.0)


def test_body_axes_must_be_directions():
    """Zero body axes gave nan from sideways_speed and locomotion_speeds."""
    from snakelab.analysis import sideways_speed

    t = np.linspace(0.0, 10.0, 101)
    xy = np.stack([0.1 * t, 0.0 * t], axis=1)
    with pytest.raises(ValueError, match="body_axis must hold nonzero directions"):
        sideways_speed(t, xy, np.zeros((101, 2)))
    with pytest.raises(ValueError, match="body_axis must hold nonzero directions"):
        locomotion_speeds(t, xy, np.zeros((101, 2)))
    back_and_forth = np.where((np.arange(101) % 2 == 0)[:, None], [1.0, 0.0], [-1.0, 0.0])
    with pytest.raises(ValueError, match="body_axis must not average to zero"):
        sideways_speed(t[:100], xy[:100], back_and_forth[:100])


@pytest.mark.parametrize("q", [np.zeros((5, 4)), np.tile([2.0, 0.0, 0.0, 0.0], (5, 1))])
def test_head_quaternions_must_be_unit(q):
    """A zero quaternion (or one of norm 2) gave 0 turns and 0 sway silently."""
    from snakelab.analysis import head_sway

    with pytest.raises(ValueError, match="unit quaternions"):
        head_roll_turns(q)
    with pytest.raises(ValueError, match="unit quaternions"):
        head_sway(np.linspace(0.0, 1.0, 5), q)


def test_degenerate_clocks_are_clear_errors():
    """Found by a probe: an empty record gave IndexError, equal times ZeroDivisionError or
    LAPACK's 'SVD did not converge', reversed times a speed of −1 m/s, t0="a" numpy's error."""
    from snakelab.analysis import motion3d

    line = np.column_stack([np.arange(5.0), np.zeros(5)])
    q = np.tile([1.0, 0.0, 0.0, 0.0], (5, 1))
    calls = [lambda: whole_periods([], 1.0, 0.0),
             lambda: forward_speed([], np.zeros((0, 2)), period=1.0),
             lambda: forward_speed(np.arange(5.0)[::-1], line),
             lambda: motion3d.locomotion_speeds(np.zeros(5), line, np.ones((5, 2))),
             lambda: motion3d.path_turning(np.zeros(5), line, 1.0),
             lambda: motion3d.head_sway(np.zeros(5), q)]
    for call in calls:
        with pytest.raises(ValueError, match=r"^t must"):
            call()
    with pytest.raises(TypeError, match="t0 must be a real number"):
        motion3d.locomotion_speeds(np.arange(5.0), line, np.ones((5, 2)), t0="a")
    assert forward_speed(np.arange(5.0), line) == pytest.approx(1.0)
