"""Unit tests of snakelab.gait: closed-form slithering gait, steering theory, head compensation, 3-D gait."""

import math

import numpy as np
import pytest

from snakelab import gait
from snakelab.analysis import fit_circle


def test_joint_angles_match_hand_computed_values():
    p = gait.SlitheringParams(amplitude=0.5, temporal_frequency=2.0, phase_lag=0.3, bias=0.1,
                              n_joints=4)
    t = 0.7
    expected = [0.5 * math.sin(2.0 * t - i * 0.3) + 0.1 for i in range(4)]
    np.testing.assert_allclose(gait.joint_angles(p, t), expected, rtol=0, atol=1e-15)


def test_body_regulation_and_startup_damping_by_hand():
    p = gait.SlitheringParams(amplitude=0.4, temporal_frequency=1.0, phase_lag=0.5,
                              startup_rate=2.0, p_head=0.2, p_tail=1.0, n_joints=5)
    t = 0.3
    prof = [0.2, 0.4, 0.6, 0.8, 1.0]
    env = 1 - math.exp(-2.0 * t)
    expected = [prof[i] * 0.4 * env * math.sin(t - i * 0.5) for i in range(5)]
    np.testing.assert_allclose(gait.joint_angles(p, t), expected, atol=1e-15)
    np.testing.assert_allclose(gait.body_profile(0.2, 1.0, 5), prof)


def test_zero_startup_rate_means_no_damping():
    p = gait.SlitheringParams(startup_rate=0.0)
    q = gait.SlitheringParams(startup_rate=1e6)
    np.testing.assert_allclose(gait.joint_angles(p, 0.5), gait.joint_angles(q, 0.5), atol=1e-12)


def test_wave_travels_from_head_to_tail():
    p = gait.SlitheringParams()
    delay = p.phase_lag / p.temporal_frequency
    t = np.linspace(0, 3, 31)
    now = gait.joint_angles(p, t)
    later = gait.joint_angles(p, t + delay)
    # joint i+1 does, a time β/ω later, what joint i does now
    np.testing.assert_allclose(later[:, 1:], now[:, :-1], atol=1e-12)


def test_vectorised_over_time_matches_scalar_calls():
    p = gait.SlitheringParams(bias=0.1, p_head=0.5, head_compensation=True)
    t = np.array([0.0, 0.4, 1.3])
    many = gait.joint_angles(p, t)
    assert many.shape == (3, 8)
    for k, tk in enumerate(t):
        np.testing.assert_allclose(many[k], gait.joint_angles(p, tk))


def test_joint_rates_are_the_time_derivative():
    p = gait.SlitheringParams(startup_rate=1.5, bias=0.05, p_head=0.4, head_compensation=True)
    t, h = 0.8, 1e-6
    fd = (gait.joint_angles(p, t + h) - gait.joint_angles(p, t - h)) / (2 * h)
    np.testing.assert_allclose(gait.joint_rates(p, t), fd, rtol=1e-6, atol=1e-7)


def test_serpentine_joint_angles_are_differences_of_the_curve():
    alpha, wavelength, module = 0.6, 3.15, 0.35
    n = 8
    phi = gait.serpentine_joint_angles(alpha, wavelength, module, n)
    half = module / 2
    s = np.arange(n) * module
    theta = lambda x: gait.serpentine_angle(x, alpha, wavelength)  # noqa: E731
    np.testing.assert_allclose(phi, theta(s + half) - theta(s - half), atol=1e-12)
    # the curvature is the derivative of the tangent angle
    x, h = 0.37, 1e-6
    np.testing.assert_allclose(gait.serpentine_curvature(x, alpha, wavelength),
                               (theta(x + h) - theta(x - h)) / (2 * h), rtol=1e-6)
    assert gait.wave_amplitude(alpha, wavelength, module) == pytest.approx(np.abs(phi).max(), rel=0.02)


def test_effective_length_head_reference_underestimates_by_about_30_percent():
    a, b = math.radians(30), 2 * math.pi / 9
    mean = gait.effective_length(a, b, 8, 0.35, "mean")
    head = gait.effective_length(a, b, 8, 0.35, "head")
    assert head / mean == pytest.approx(0.70, abs=0.03)
    assert mean < 8 * 0.35


def test_radius_relation_and_its_inverse():
    a, b = math.radians(30), 2 * math.pi / 9
    for r in (1.0, -2.5, 12.0):
        c = gait.bias_for_radius(r, a, b, 8, 0.35)
        assert np.sign(c) == np.sign(r)
        assert gait.turning_radius(c, a, b, 8, 0.35) == pytest.approx(r, rel=1e-12)
    c = gait.bias_for_radius(4.0, a, b, 8, 0.35)
    # the printed (3.16) forgets the factor N (and uses the head-referenced l_e)
    printed = gait.turning_radius_printed(c, a, b, 8, 0.35)
    head_ref = gait.turning_radius(c, a, b, 8, 0.35, reference="head")
    assert printed == pytest.approx(8 * head_ref, rel=1e-12)
    assert gait.bias_for_radius(math.inf, a, b, 8, 0.35) == 0.0


@pytest.mark.parametrize("radius", [1.5, -3.0])
def test_radius_relation_against_the_kinematic_noslip_chain(radius):
    p = gait.SlitheringParams(amplitude=math.radians(30))
    c = gait.bias_for_radius(radius, p.amplitude, p.phase_lag, 8, 0.35)
    q = p.with_(bias=c)
    tr = gait.simulate_noslip_chain(lambda t: gait.joint_angles(q, t),
                                    lambda t: gait.joint_rates(q, t), 12.0, dt=0.01)
    fit = fit_circle(tr.positions[tr.t > 4, 0])
    assert fit.radius == pytest.approx(abs(radius), rel=0.04)
    # turning direction: positive radius = counter-clockwise (left)
    yaw = np.unwrap(tr.yaw[:, 0])
    assert np.sign(yaw[-1] - yaw[len(yaw) // 3]) == np.sign(radius)


def test_noslip_chain_moves_head_first_without_slip():
    p = gait.SlitheringParams(amplitude=math.radians(30))
    tr = gait.simulate_noslip_chain(lambda t: gait.joint_angles(p, t),
                                    lambda t: gait.joint_rates(p, t), 6.0, dt=0.01)
    assert tr.slip.max() < 0.01
    heading = np.array([math.cos(tr.yaw[0, 0]), math.sin(tr.yaw[0, 0])])
    assert (tr.positions[-1, 0] - tr.positions[0, 0]) @ heading > 3.0


def test_head_compensation_recovers_the_mean_heading_of_a_wave():
    rng = np.random.default_rng(3)
    n = 8
    for _ in range(20):
        beta = rng.uniform(0.4, 1.2)
        mean_heading, amp, psi, theta0 = rng.uniform(-1, 1), rng.uniform(0.1, 0.8), rng.uniform(0, 6), 0.0
        k = np.arange(1, n + 1)
        slope = rng.uniform(-0.05, 0.05)
        growth = rng.uniform(-0.05, 0.05)                                  # body regulation
        theta = mean_heading + slope * k + (amp + growth * k) * np.cos(beta * k + psi)
        rest = theta[:-1] - theta[1:]                                      # φ_2 … φ_N
        phi1 = gait.head_compensation_angle(rest, beta)
        # the head should point along the mean-heading line at k = 0: θ_0 = mean_heading
        head_yaw = theta[0] + phi1                                         # θ_0 = θ_1 + φ_1
        assert head_yaw == pytest.approx(mean_heading, abs=1e-9)
        assert gait.head_relative_heading(np.r_[phi1, rest], beta) == pytest.approx(0.0, abs=1e-12)


def test_head_compensation_is_vectorised():
    rest = np.random.default_rng(0).normal(size=(5, 7)) * 0.3
    many = gait.head_compensation_angle(rest, 0.7)
    assert many.shape == (5,)
    assert many[2] == pytest.approx(gait.head_compensation_angle(rest[2], 0.7))


@pytest.mark.parametrize("kwargs, name", [
    (dict(temporal_frequency=-1.0), "temporal_frequency"),
    (dict(amplitude=math.radians(100)), "amplitude"),
    (dict(amplitude=math.radians(60), bias=math.radians(40)), "bias"),
    (dict(n_joints=1), "n_joints"),
    (dict(amplitude=float("nan")), "amplitude"),
    (dict(phase_lag=float("inf")), "phase_lag"),
    (dict(p_head=1.5), "p_head"),
    (dict(startup_rate=-0.1), "startup_rate"),
])
def test_params_reject_bad_values_with_a_clear_message(kwargs, name):
    with pytest.raises(ValueError, match=name):
        gait.SlitheringParams(**kwargs)


def test_params_reject_wrong_types():
    with pytest.raises(TypeError, match="n_joints"):
        gait.SlitheringParams(n_joints=8.0)
    with pytest.raises(TypeError, match="amplitude"):
        gait.SlitheringParams(amplitude="30")
    with pytest.raises(TypeError, match="head_compensation"):
        gait.SlitheringParams(head_compensation=1)


def test_error_messages_name_value_and_range():
    with pytest.raises(ValueError) as info:
        gait.SlitheringParams(temporal_frequency=-2.0)
    msg = str(info.value)
    assert "temporal_frequency" in msg and "-2.0" in msg and "[0" in msg


def test_wrong_array_shapes_are_rejected():
    with pytest.raises(ValueError, match="t must"):
        gait.joint_angles(gait.SlitheringParams(), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="rest_joint_angles"):
        gait.head_compensation_angle(np.zeros((2, 2, 2)), 0.7)
    with pytest.raises(ValueError, match="radius"):
        gait.bias_for_radius(0.0, 0.5, 0.7, 8, 0.35)
    with pytest.raises(ValueError, match="radius"):
        gait.bias_for_radius(0.01, 0.5, 0.7, 8, 0.35)
    with pytest.raises(ValueError, match="reference"):
        gait.effective_length(0.5, 0.7, 8, 0.35, reference="tail")


def test_with_and_from_degrees():
    p = gait.SlitheringParams.from_degrees(amplitude_deg=30, bias_deg=5)
    assert p.amplitude == pytest.approx(math.radians(30))
    assert p.with_(bias=0.0).bias == 0.0
    with pytest.raises(ValueError):
        p.with_(amplitude=3.0)


# -- 3-D gait equation --------------------------------------------------------------------
def test_gait3d_alternates_lateral_and_dorsal():
    p = gait.gait3d_preset("rolling", n_joints=6, amplitude=0.5, frequency=2.0)
    assert list(p.lateral_mask) == [True, False] * 3
    q = gait.gait3d_joint_angles(p, 0.3)
    # rolling: Ω = 0, so every lateral joint equals every other lateral joint, same for dorsal
    np.testing.assert_allclose(q[0::2], q[0])
    np.testing.assert_allclose(q[1::2], q[1])
    np.testing.assert_allclose(q[0], 0.5 * math.sin(0.6))
    np.testing.assert_allclose(q[1], 0.5 * math.sin(0.6 + math.pi / 2))


def test_gait3d_travelling_gaits_have_a_phase_lag_and_shapes():
    for name in ("slithering", "sidewinding"):
        p = gait.gait3d_preset(name, n_joints=14)
        q = gait.gait3d_joint_angles(p, np.linspace(0, 1, 7))
        assert q.shape == (7, 14)
        assert not np.allclose(q[:, 0], q[:, 2])
        assert np.all(np.abs(q) <= math.pi / 2)


def test_gait3d_rejects_bad_input():
    with pytest.raises(ValueError, match="name"):
        gait.gait3d_preset("swimming")
    with pytest.raises(ValueError, match="amplitude_lateral"):
        gait.Gait3DParams(amplitude_lateral=2.0)
    with pytest.raises(ValueError, match="n_joints"):
        gait.Gait3DParams(n_joints=0)


# -- found by trying unseen cases (issue probe11) -------------------------------------------
def test_noslip_chain_checks_its_functions():
    """Angles of 3 joints with rates of 8 failed deep inside with numpy's 'operands could not
    be broadcast together with shapes (8,1) (3,2)'."""
    from snakelab.gait import simulate_noslip_chain

    with pytest.raises(ValueError, match=r"joint_rates_fn\(0\) must have shape \(3,\)"):
        simulate_noslip_chain(lambda t: np.zeros(3), lambda t: np.zeros(8), 0.1)
    with pytest.raises(TypeError, match="joint_angles_fn"):
        simulate_noslip_chain(np.zeros(3), np.zeros(3), 0.1)


@pytest.mark.parametrize("kw", [{"amplitude": 1.2}, {"amplitude": 1.0, "phase_lag": 0.3}])
def test_head_compensation_that_drives_joint_one_past_the_limit_is_refused(kw):
    # joint 1 reached 1.65 and 3.35 rad: the closed-form controller then stopped mid-run, the
    # CPG controller clipped it without a word
    with pytest.raises(ValueError, match="with head compensation, joint 1's angle reaches"):
        gait.SlitheringParams(head_compensation=True, **kw)
    gait.SlitheringParams(**kw)                                   # without it the gait is valid


def test_joint_one_s_bound_under_head_compensation_is_its_sampled_peak():
    from snakelab.gait.head import _head_joint_gains

    rng = np.random.default_rng(1)
    for _ in range(40):
        p = gait.SlitheringParams(amplitude=rng.uniform(0.0, 0.6), phase_lag=rng.uniform(0.5, 6.0),
                             bias=rng.uniform(-0.2, 0.2), p_head=rng.uniform(0.0, 1.0),
                             head_compensation=True)
        t = np.linspace(0.0, 2 * np.pi / p.temporal_frequency, 2001)
        wave, gsum = _head_joint_gains(p.n_joints, p.phase_lag, p.p_head, p.p_tail)
        peak = np.abs(gait.joint_angles(p, t)[:, 0]).max()
        assert peak <= p.amplitude * wave + abs(p.bias * gsum) + 1e-12
        assert peak >= p.amplitude * wave + abs(p.bias * gsum) - 2e-3 * (p.amplitude + 1)


@pytest.mark.parametrize("preset, kw, name", [
    ("slithering", {"frequency": 3 * math.pi}, "frequency"),
    ("slithering", {"n_joints": 3}, "waves"), ("sidewinding", {"waves": 10.0}, "waves")])
def test_gait3d_preset_names_its_own_arguments(preset, kw, name):
    # the messages named frequency_dorsal, spatial_dorsal and spatial_lateral, fields the
    # caller never set
    with pytest.raises(ValueError, match=rf"^{name} must be in"):
        gait.gait3d_preset(preset, **kw)


def test_measured_compensation_runs_in_the_closed_form_controller_too():
    """Found by a probe: SlitheringController(compensation_source="measured") stopped within
    0.03–0.15 s (joint 1's target 2.33 rad, past the limit); it now holds at the stop as
    CPGController's clip does."""
    from snakelab.control import SlitheringController
    from snakelab.tasks import run_gait

    p = gait.SlitheringParams(amplitude=math.radians(40.0), head_compensation=True)
    rec = run_gait(p, 3.0, compensation_source="measured")
    assert rec.t[-1] == pytest.approx(3.0) and np.all(np.isfinite(rec.com_xy))
    ctrl = SlitheringController(p, compensation_source="measured")
    g = gait.head_compensation_coefficients(8, p.phase_lag)
    measured = np.concatenate([[0.0], 1.5 * np.sign(g)])          # g·measured = 1.5·Σ|g|
    phi, rate = ctrl.targets(1.0, measured=measured)
    assert abs(phi[0]) == p.joint_limit and rate[0] == 0.0


def test_bias_for_radius_refuses_what_the_gait_cannot_take():
    """Found by a probe: at A = 30° it refused only r < 0.192 m (|C| > π/2), and r in
    0.192–0.288 m returned a bias SlitheringParams then refused (A + |C| > π/2)."""
    from snakelab.gait import bias_for_radius

    a, beta, n, l0 = math.radians(30.0), 2 * math.pi / 9, 8, 0.35
    c = bias_for_radius(0.3, a, beta, n, l0)
    gait.SlitheringParams(amplitude=a, phase_lag=beta, bias=c)            # takes it
    with pytest.raises(ValueError, match=r"π/2 − amplitude = 1.05 rad"):
        bias_for_radius(0.25, a, beta, n, l0)
    with pytest.raises(ValueError, match="cannot turn"):
        bias_for_radius(1.0, math.pi / 2, beta, n, l0)
