"""The chapter 6–8 demo functions (snakelab.widgets.snn) and the references of chapters 6–8.

The maths the demos draw (alpha PSC, f–I curve, eligibility trace, measured window, the Fig. 5.3
run) lives in snakelab.snn and is tested in tests/test_snn.py."""

from __future__ import annotations

import math

import numpy as np
import pytest

from snakelab.coding import ProximityEncoder, ProximityEncoderParams
from snakelab.grading.ch06 import grid_rate, lif_step
from snakelab.grading.ch07 import write_mode_weights
from snakelab.grading.ch08 import decode_steering, proximity_spikes
from snakelab.snn import LIFParams, RSTDPNetwork, RSTDPParams, alpha_psc, lif_rate, rstdp_run, simulate_lif
from snakelab.widgets.snn import fi_demo, lif_demo, proximity_demo, rstdp_demo

_trapz = getattr(np, "trapezoid", None) or np.trapz       # numpy < 2 has only trapz


# -- chapter 6 -------------------------------------------------------------------------------
def test_lif_demo_membrane_is_the_filtered_psc():
    """Below threshold the membrane equals E_L + (1/C)∫ I(s) e^{−(t−s)/τ_m} ds of the plotted
    currents (a fine quadrature of the ODE), so the demo's two panels agree."""
    demo = lif_demo(current_pA=0.0, weight_ex=150.0, weight_in=-300.0, duration_ms=100.0)
    p = demo.params
    assert demo.spike_times.size == 0
    s = np.linspace(0.0, 100.0, 100001)
    i = sum(alpha_psc(s - t0, 150.0, p.tau_syn_ex) for t0 in (10.0, 30.0, 32.0, 34.0, 36.0, 38.0)) \
        + sum(alpha_psc(s - t0, -300.0, p.tau_syn_in) for t0 in (60.0, 62.0, 64.0))
    for t_check in (15.0, 45.0, 70.0):
        m = s <= t_check
        u = _trapz(i[m] * np.exp(-(t_check - s[m]) / p.tau_m), s[m]) / p.C_m
        k = int(round(t_check / 0.1)) - 1
        assert demo.v[k] == pytest.approx(p.E_L + u, abs=2e-4)
    fired = lif_demo(current_pA=500.0)
    assert fired.spike_times.size > 0 and np.all(np.diff(fired.spike_times) >= p.t_ref)


def test_lif_demo_rejects_wrong_signs():
    with pytest.raises(ValueError, match="weight_ex"):
        lif_demo(weight_ex=-1.0)
    with pytest.raises(ValueError, match="weight_in"):
        lif_demo(weight_in=1.0)


def test_fi_demo_draws_the_curve_and_names_the_ceiling():
    p = LIFParams()
    demo = fi_demo(t_ref=5.0, tau_m=10.0, points=5)
    assert demo.simulated.max() < 1000.0 / 5.0 and len(demo.figure.axes) == 1
    # the refractory ceiling is named in the legend whether or not it fits in the plot
    for t_ref in (2.0, 10.0):
        labels = fi_demo(t_ref=t_ref, tau_m=10.0, points=5).figure.axes[0].get_legend_handles_labels()[1]
        assert any(f"1/t_ref = {1000.0 / t_ref:.0f} Hz" in lab for lab in labels), labels


def test_lif_step_reference_agrees_with_a_two_step_simulation():
    p = LIFParams(I_e=100.0)
    ex = np.array([[250.0], [0.0]])
    _, v = simulate_lif(p, ex)
    y = lif_step(p.E_L, 0.0, 0.0, 250.0, p, 0.1)
    y2 = lif_step(y[0], y[1], y[2], 0.0, p, 0.1)
    np.testing.assert_allclose([y[0], y2[0]], v[:, 0], rtol=0, atol=1e-12)
    assert y[2] == pytest.approx(250.0 * math.e / p.tau_syn_ex)


def test_grid_rate_counts_whole_steps():
    p = LIFParams()
    r = grid_rate(600.0, p, 0.1)
    ri, theta = p.tau_m / p.C_m * 600.0, p.V_th - p.E_L
    k = math.ceil(p.tau_m * math.log(ri / (ri - theta)) / 0.1)    # steps to threshold
    assert r == pytest.approx(1000.0 / ((k + 20) * 0.1), rel=1e-12)
    assert r < lif_rate(p, 600.0)


# -- chapter 7 -------------------------------------------------------------------------------
def test_rstdp_demo_draws_four_panels_of_the_run():
    demo = rstdp_demo(mode="write", reward_time_ms=300.0)
    assert len(demo.figure.axes) == 4
    run = rstdp_run(mode="write", reward_time_ms=300.0)
    np.testing.assert_array_equal(demo.w, run.w)
    with pytest.raises(ValueError, match="mode"):
        rstdp_demo(mode="hold")


def test_write_mode_weights_reference_matches_the_network():
    stdp = RSTDPParams(reward_factor=0.5, tau_c=600.0, tau_n=120.0)
    net = RSTDPNetwork(1, 1, stdp=stdp, w_init=np.zeros((1, 1)), dopamine="write")
    x = np.zeros((500, 1), dtype=np.int64)
    x[99, 0] = 1                                           # pre at 10 ms
    drive = np.zeros((500, 1))
    drive[149, 0] = 1500.0                                 # post soon after 15 ms
    net.run(x, drive_ex=drive)
    c0, w0 = net.eligibility[0, 0], net.weights[0, 0]
    assert c0 > 0 and w0 == 0.0
    rewards = [1.0, -0.5, 0.0, 2.0]
    got = []
    for r in rewards:
        net.step_spikes(np.zeros((500, 1), dtype=np.int64), r)
        got.append(net.weights[0, 0])
    expect = write_mode_weights(w0, c0, rewards, 50.0, 0.5, 600.0, 120.0)
    np.testing.assert_allclose(got, expect, rtol=1e-9)


# -- chapter 8, part 2 -----------------------------------------------------------------------
def test_proximity_demo_staircase_from_1_to_11():
    demo = proximity_demo()
    assert demo.counts[0] == 1 and demo.counts[-1] == 11
    assert np.all(np.diff(demo.counts) >= 0)
    np.testing.assert_array_equal(demo.encoded, demo.counts)
    assert demo.distance_x == pytest.approx(0.6)
    assert demo.spike_times.size == ProximityEncoder.spike_count([0.6])[0]


def test_proximity_spikes_reference_handles_invalid_readings():
    got = proximity_spikes(np.array([np.nan, -0.3, 0.0, 5.0, 1.0, 1e-9]), 0.2, 0.025, 1.0, 50.0, 0.1)
    np.testing.assert_array_equal(got, [1, 1, 1, 1, 1, 11])
    assert ProximityEncoderParams().a == 0.2


def test_decode_steering_reference():
    # both silent: the bias stays; one saturated side: τ = 1/√2
    b = decode_steering([0, 30], [0, 0], 50.0, 2.0, 0.5)
    assert b[0] == 0.0
    assert b[1] == pytest.approx(0.5 * math.sqrt(0.5))
    b = decode_steering([25, 25], [0, 25], 50.0, 2.0, 0.5)
    assert b[1] == 0.0                                      # both at full activity: τ = 1, C = 0


# -- the figures of notebooks 06–07 -----------------------------------------------------------
def test_charging_demo_matches_the_closed_form_below_threshold():
    from snakelab.snn import membrane_charging
    from snakelab.widgets.snn import charging_demo

    demo = charging_demo((200.0, 450.0), duration_ms=60.0)
    np.testing.assert_allclose(demo.v[200.0], demo.analytic, atol=1e-9)
    p = LIFParams()
    assert demo.v[450.0].max() < p.V_th and demo.v[450.0].min() == p.V_reset     # it fires
    assert membrane_charging(p, 375.0, [1e6])[0] == pytest.approx(p.V_th)        # the rheobase


def test_psc_demo_peaks_at_the_weight_and_both_psps_have_their_sign():
    from snakelab.widgets.snn import psc_demo

    demo = psc_demo(weight=500.0, arrival_ms=1.0)
    k = int(np.argmin(np.abs(demo.t - 2.0)))
    assert demo.pscs[(500.0, 2.0)][k] == pytest.approx(500.0)
    assert demo.pscs[(-500.0, 2.0)].min() == pytest.approx(-500.0)
    assert demo.psp_peak > 0 and demo.v_in.min() < LIFParams().E_L
    assert 2.0 < demo.psp_peak_time < 15.0


def test_exact_grids_agree_and_euler_does_not():
    from snakelab.snn import euler_psp
    from snakelab.widgets.snn import exact_vs_euler_demo

    demo = exact_vs_euler_demo(weight=800.0)
    assert demo.exact_error < 1e-9
    assert demo.euler_error > 0.5
    np.testing.assert_array_equal(demo.euler, euler_psp(LIFParams(), 800.0, 29, dt=1.0))
    with pytest.raises(ValueError, match="dt"):
        euler_psp(LIFParams(), 800.0, 3, dt=0.0)


def test_eligibility_and_reward_delay_demos():
    from snakelab.snn import eligibility_trace
    from snakelab.widgets.snn import eligibility_demo, reward_delay_demo

    el = eligibility_demo()
    closed = eligibility_trace(el.run.pre_times, el.run.post_times + 1.0, el.run.t, el.run.stdp)
    np.testing.assert_array_equal(el.closed_form, closed)
    early = el.run.t < el.run.post_times.max()              # before the pair that NEST counts twice
    np.testing.assert_allclose(el.run.c[early], closed[early], atol=0.05)
    assert el.largest_difference == pytest.approx(np.abs(el.run.c - closed).max())
    delays = reward_delay_demo([150.0, 900.0], tau_cs=(1000.0,))
    w = delays.final_weights[1000.0]
    assert w[1] < w[0]                                       # a late reward teaches less


def test_the_reward_delay_figure_shows_what_notebook_7_says_of_it():
    """Notebook 7: with τ_c = 1 s a reward after the second pre→post pairing teaches more than
    one after the first; after the post→pre pairing the weight falls, with τ_c = 200 ms below 0."""
    from snakelab.widgets.snn import reward_delay_demo

    d = reward_delay_demo([150.0, 400.0, 650.0], tau_cs=(200.0, 1000.0))
    long, short = d.final_weights[1000.0], d.final_weights[200.0]
    assert long[1] > long[0] and long[2] < long[1]
    assert short[2] < 0.0
    ax = d.figure.axes[0]
    assert "w = 0 (not a bound)" in [t.get_text() for t in ax.get_legend().get_texts()]
