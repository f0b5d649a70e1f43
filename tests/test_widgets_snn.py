"""The chapter 6–8 demo functions (snakelab.widgets_snn) and the references of chapters 6–8."""

from __future__ import annotations

import math

import numpy as np
import pytest

from snakelab.coding import ProximityEncoder, ProximityEncoderParams
from snakelab.grading.ch06 import grid_rate, lif_step
from snakelab.grading.ch07 import write_mode_weights
from snakelab.grading.ch08 import decode_steering, proximity_spikes
from snakelab.snn import LIFParams, RSTDPNetwork, RSTDPParams, lif_rate, simulate_lif, stdp_window
from snakelab.widgets_snn import (alpha_psc, eligibility_trace, fi_curve, fi_demo, lif_demo,
                                  measured_window, proximity_demo, rstdp_demo, rstdp_run)

_trapz = getattr(np, "trapezoid", None) or np.trapz       # numpy < 2 has only trapz


# -- chapter 6 -------------------------------------------------------------------------------
def test_alpha_psc_peaks_at_the_weight_and_carries_the_right_charge():
    t = np.linspace(-5.0, 200.0, 200001)
    i = alpha_psc(t, 300.0, 2.5)
    assert i.max() == pytest.approx(300.0, rel=1e-8)
    assert t[np.argmax(i)] == pytest.approx(2.5, abs=1e-3)
    assert np.all(i[t < 0] == 0.0)
    assert _trapz(i, t) == pytest.approx(300.0 * math.e * 2.5, rel=1e-6)   # ∫ = w·e·τ_s
    with pytest.raises(ValueError, match="tau_syn"):
        alpha_psc(t, 1.0, 0.0)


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


def test_fi_curve_matches_analytic_rate_within_one_grid_step():
    p = LIFParams()
    fc = fi_curve(np.array([300.0, 380.0, 500.0, 1000.0, 3000.0]), p)
    assert fc.simulated[0] == 0.0 and fc.analytic[0] == 0.0
    ok = fc.analytic > 0
    isi_sim, isi_ana = 1000.0 / fc.simulated[ok], 1000.0 / fc.analytic[ok]
    assert np.all(isi_sim >= isi_ana - 1e-9) and np.all(isi_sim < isi_ana + 0.1 + 1e-9)
    assert np.all(np.diff(fc.simulated) > 0)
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
def test_measured_window_equals_the_formula_and_has_the_right_signs():
    stdp, lif = RSTDPParams(A_plus=0.7, A_minus=1.3, tau_plus=15.0), LIFParams(tau_minus=25.0)
    dt, w = measured_window(np.array([-30.0, -5.0, 5.0, 30.0]), stdp, lif)
    np.testing.assert_allclose(w, stdp_window(dt, stdp, lif), rtol=1e-10, atol=1e-14)
    assert np.all(w[dt < 0] < 0) and np.all(w[dt > 0] > 0)


def test_eligibility_closed_form_matches_the_network():
    """Random pre trains and a driven output: c read from RSTDPNetwork at every ms equals the
    closed form (post spikes seen one delay late), except at samples less than one delay after
    a pre spike, which the network processes only when it reaches the synapse."""
    rng = np.random.default_rng(7)
    n_in, n_steps = 3, 3000
    drive = np.where(rng.random((n_steps, 1)) < 0.008, 1500.0, 0.0)
    probe = RSTDPNetwork(1, 1, w_init=np.zeros((1, 1)), dopamine="spikes")
    t_out = (np.nonzero(probe.run(np.zeros((n_steps, 1), np.int64), drive_ex=drive)[:, 0])[0] + 1) * 0.1
    x = (rng.random((n_steps, n_in)) < 0.004).astype(np.int64)
    t_in = (np.arange(n_steps) + 1) * 0.1
    # NEST counts a pair twice when a pre spike falls less than one delay after a post spike
    # (a delivery between the two moves t_last_update back): keep such pairs out
    near = np.any((t_in[:, None] > t_out[None] - 0.05) & (t_in[:, None] < t_out[None] + 1.05), axis=1)
    x[near] = 0
    net = RSTDPNetwork(n_in, 1, w_init=np.zeros((n_in, 1)), dopamine="spikes")
    c, post = [], []
    for k in range(0, n_steps, 10):
        out = net.run(x[k:k + 10], drive_ex=drive[k:k + 10])
        post.extend((k + np.nonzero(out[:, 0])[0] + 1) * 0.1)
        c.append(net.eligibility[:, 0])
    c, post = np.array(c), np.round(np.array(post), 6)
    t = np.arange(1, len(c) + 1) * 1.0
    assert post.size >= 5
    for i in range(n_in):
        pre = np.round((np.nonzero(x[:, i])[0] + 1) * 0.1, 6)
        assert not np.any(np.isclose(pre[:, None], post[None] + 1.0))          # no Δt = 0 pairs
        keep = ~np.any((pre[None] > t[:, None] - 1.0 - 1e-9) & (pre[None] <= t[:, None] + 1e-9), axis=1)
        expect = eligibility_trace(pre, post + 1.0, t)
        np.testing.assert_allclose(c[keep, i], expect[keep], rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("mode", ["spikes", "write"])
def test_rstdp_run_weight_is_the_integral_of_c_times_n(mode):
    run = rstdp_run(tau_c=800.0, tau_n=150.0, reward_time_ms=450.0, mode=mode)
    assert run.post_times.size == 3 and np.all(run.w[run.t < 450.0] == 0.0)
    assert run.n.max() == pytest.approx(1.0, rel=0.01)
    dw = _trapz(run.c * run.n, run.t)      # ẇ = c·n (b = 0), sampled every ms
    assert run.w[-1] == pytest.approx(dw, rel=0.02)
    assert run.w[-1] > 0                          # the rewarded pairs were potentiating
    late = rstdp_run(tau_c=800.0, tau_n=150.0, reward_time_ms=900.0, mode=mode)
    assert 0 < late.w[-1] < run.w[-1]


def test_rstdp_demo_draws_four_panels_and_rejects_bad_modes():
    demo = rstdp_demo(mode="write", reward_time_ms=300.0)
    assert len(demo.figure.axes) == 4
    with pytest.raises(ValueError, match="mode"):
        rstdp_run(mode="hold")
    with pytest.raises(ValueError, match="tau_c"):
        rstdp_run(tau_c=0.0)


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
