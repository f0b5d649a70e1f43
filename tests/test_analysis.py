"""Tests of snakelab.analysis against signals with known answers."""

import numpy as np
import pytest

from snakelab.analysis import fit_circle, forward_speed, path_length, whole_periods, yaw_amplitude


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
