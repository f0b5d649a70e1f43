"""Tests of snakelab.analysis against signals with known answers."""

import numpy as np
import pytest

from snakelab.analysis import (fit_circle, forward_speed, path_length, track_deviation,
                               whole_periods, yaw_amplitude)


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
