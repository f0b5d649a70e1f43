"""The slider functions of course chapters 4 and 5 (snakelab.widgets.cpg): their numbers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from snakelab.widgets.cpg import (convergence_demo, erratum_demo, landscape_demo, torque_demo,
                                  transition_demo, transition_params)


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
    from snakelab.tasks import SWITCH_BASE_GAIT

    demo = transition_demo(t_switch=1.25, frequency_hz=1.0)
    p1 = transition_params(frequency_hz=1.0)
    # the change in the switching step: old gait at t_s − 5 ms, new gait at t_s
    expected = np.abs(joint_angles(p1, 1.25) - joint_angles(SWITCH_BASE_GAIT, 1.25 - 0.005)).max()
    assert demo.sinusoid_jump_deg == pytest.approx(math.degrees(expected), rel=1e-6)
    assert demo.sinusoid_jump_deg > 30.0
    assert demo.cpg_max_step_deg < 2.0 * demo.steady_step_deg
    same = transition_demo(t_switch=1.0, frequency_hz=0.5)          # no change: an ordinary step
    assert same.sinusoid_jump_deg == pytest.approx(30.0 * math.pi * 0.005, rel=1e-3)


def test_torque_demo_cpg_has_the_smaller_peak_ratio():
    from snakelab.analysis import transition_torque_ratio

    demo = torque_demo(t_switch=6.5, frequency_hz=0.6)
    assert demo.cpg_ratio == transition_torque_ratio(demo.cpg.t, demo.cpg.torques, 6.5)
    assert demo.sinusoid_ratio > 2.0 and 0.8 < demo.cpg_ratio < 1.5
    assert demo.cpg.t[-1] == pytest.approx(8.5, abs=0.01)
    with pytest.raises(ValueError, match="t_switch"):
        torque_demo(t_switch=5.0)


def test_old_module_path_still_works_with_a_deprecation_warning():
    import snakelab.widgets_cpg as old

    with pytest.warns(DeprecationWarning, match=r"snakelab\.widgets\.cpg\.torque_demo"):
        assert old.torque_demo is torque_demo
    with pytest.warns(DeprecationWarning, match=r"snakelab\.cpg\.potential_grid"):
        from snakelab.widgets_cpg import potential_grid
    from snakelab.cpg import potential_grid as new

    assert potential_grid is new
    with pytest.raises(AttributeError):
        old.no_such_name
