"""The slider functions of course chapters 4 and 5 (snakelab.widgets_cpg): their numbers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from snakelab.cpg import incidence_matrix
from snakelab.widgets_cpg import (convergence_demo, erratum_demo, landscape_demo,
                                  phase_difference_paths, potential_grid, torque_demo,
                                  transition_demo, transition_params)


def test_potential_is_zero_at_the_target_and_quadratic_around_it():
    t1, t2, v = potential_grid(3.0, [0.4, -0.2], span=1.0, points=21)
    k = np.unravel_index(np.argmin(v), v.shape)
    assert v[k] == pytest.approx(0.0) and t1[k] == pytest.approx(0.4) and t2[k] == pytest.approx(-0.2)
    assert v[0, 0] == pytest.approx(0.5 * 3.0 * 2.0)          # corner: (±1, ±1) away
    with pytest.raises(ValueError, match="mu"):
        potential_grid(0.0, [0.0, 0.0])


def test_paths_follow_the_linear_error_dynamics_and_reach_the_target():
    mu, tgt = 2.0, np.array([0.5, -0.3])
    starts = np.array([[2.0, 1.0], [-1.0, 0.5]])
    t, paths = phase_difference_paths(mu, tgt, starts, 1.0)
    # exact solution E(t) = expm(−μ T Tᵀ t) E(0), by eigen-decomposition
    T = incidence_matrix(3)
    w, q = np.linalg.eigh(T @ T.T)
    exact = (q @ np.diag(np.exp(-mu * w * t[-1])) @ q.T @ (starts - tgt).T).T + tgt
    np.testing.assert_allclose(paths[:, -1], exact, atol=1e-8)
    np.testing.assert_allclose(paths[:, 0], starts)
    _, long = phase_difference_paths(mu, tgt, starts, 10.0)
    np.testing.assert_allclose(long[:, -1], np.tile(tgt, (2, 1)), atol=1e-6)
    _, bad = phase_difference_paths(mu, tgt, starts, 10.0, printed=True)
    np.testing.assert_allclose(bad[:, -1], np.tile(tgt / mu, (2, 1)), atol=1e-6)
    with pytest.raises(ValueError, match="starts"):
        phase_difference_paths(mu, tgt, [1.0, 2.0, 3.0], 1.0)


def test_landscape_and_erratum_demos_report_where_the_chain_settles():
    demo = landscape_demo(mu=4.0, target1_deg=30.0, target2_deg=-10.0, duration=4.0)
    np.testing.assert_allclose(np.degrees(demo.final), np.tile([30.0, -10.0], (8, 1)), atol=0.01)
    err = erratum_demo(mu=2.5, target1_deg=40.0, target2_deg=20.0, duration=8.0)
    np.testing.assert_allclose(np.degrees(err.corrected), [40.0, 20.0], atol=1e-3)
    np.testing.assert_allclose(np.degrees(err.printed), [16.0, 8.0], atol=1e-3)


def test_convergence_demo_converges_faster_with_larger_mu():
    times = [convergence_demo(mu=mu, a=10.0, duration=8.0).convergence_time for mu in (1.0, 2.0, 4.0)]
    assert all(math.isfinite(t) for t in times)
    assert times[0] > times[1] > times[2]
    assert times[0] / times[2] == pytest.approx(4.0, rel=0.3)        # time ∝ 1/μ
    slow = convergence_demo(mu=0.2, a=10.0, duration=2.0)
    assert slow.convergence_time == math.inf
    assert slow.trace.output.shape == (401, 4)


def test_transition_params_converts_slider_units():
    p = transition_params(frequency_hz=1.0, amplitude_deg=45.0, bias_deg=-15.0)
    assert p.temporal_frequency == pytest.approx(2 * math.pi)
    assert p.amplitude == pytest.approx(math.pi / 4) and p.bias == pytest.approx(-math.pi / 12)


def test_transition_demo_shows_the_sinusoid_jump_and_the_cpg_glide():
    from snakelab.gait import joint_angles
    from snakelab.reproduce.cpg_experiments import R6_BASE

    demo = transition_demo(t_switch=1.25, frequency_hz=1.0)
    p1 = transition_params(frequency_hz=1.0)
    # the change in the switching step: old gait at t_s − 5 ms, new gait at t_s
    expected = np.abs(joint_angles(p1, 1.25) - joint_angles(R6_BASE, 1.25 - 0.005)).max()
    assert demo.sinusoid_jump_deg == pytest.approx(math.degrees(expected), rel=1e-6)
    assert demo.sinusoid_jump_deg > 30.0
    assert demo.cpg_max_step_deg < 2.0 * demo.steady_step_deg
    same = transition_demo(t_switch=1.0, frequency_hz=0.5)          # no change: an ordinary step
    assert same.sinusoid_jump_deg == pytest.approx(30.0 * math.pi * 0.005, rel=1e-3)


def test_torque_demo_cpg_has_the_smaller_peak_ratio():
    demo = torque_demo(t_switch=6.5, frequency_hz=0.6)
    assert demo.sinusoid_ratio > 2.0 and 0.8 < demo.cpg_ratio < 1.5
    assert demo.cpg.t[-1] == pytest.approx(8.5, abs=0.01)
    with pytest.raises(ValueError, match="t_switch"):
        torque_demo(t_switch=5.0)
