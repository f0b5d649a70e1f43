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


def test_landscape_demo_mu_sets_the_speed_along_the_same_paths():
    slow = landscape_demo(mu=1.0, target1_deg=40.0, target2_deg=-20.0, duration=4.0)
    fast = landscape_demo(mu=2.0, target1_deg=40.0, target2_deg=-20.0, duration=2.0)
    assert fast.error.shape == (8, len(fast.t)) and slow.t[-1] == pytest.approx(4.0)
    # Θ(t) at 2μ is Θ(2t) at μ: the same curves, run twice as fast
    np.testing.assert_allclose(fast.error, slow.error[:, ::2], atol=1e-6)
    np.testing.assert_allclose(fast.final, slow.final, atol=1e-6)
    # ‖Θ − Θ̃‖ ≤ ‖Θ(0) − Θ̃‖·e^{−μλ₁t} with λ₁ = 1, the smaller eigenvalue of TTᵀ (n = 3)
    assert np.all(fast.error <= fast.error[:, :1] * np.exp(-2.0 * fast.t) + 1e-9)
    ax_paths, ax_err = fast.figure.axes[:2]                    # then the colour bar
    labels = [t.get_text() for t in ax_paths.get_legend().get_texts()]
    assert r"$\tilde{\Theta}$ (minimum)" in labels
    assert ax_err.get_yscale() == "log" and len(ax_err.lines) >= 8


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


# -- the figures of notebooks 04–05 -----------------------------------------------------------
def _line_colors(fig) -> dict[str, str]:
    """label -> colour (hex) of every labelled line of ``fig``."""
    from matplotlib.colors import to_hex

    return {line.get_label(): to_hex(line.get_color()) for ax in fig.axes for line in ax.lines
            if not line.get_label().startswith("_")}


def test_every_oscillator_of_the_chain_figures_is_named_in_a_legend():
    """Found by a student (notebook 4): the locking and convergence figures drew one line per
    oscillator and said nowhere which was which."""
    from snakelab.widgets.cpg import locking_demo

    lock = locking_demo(n=5, duration=1.0, check_times=(0.5,))
    outputs, errors = lock.figure.axes
    assert [t.get_text() for t in outputs.get_legend().get_texts()] == ["x₁", "x₂", "x₃", "x₄", "x₅"]
    assert [t.get_text() for t in errors.get_legend().get_texts()][0] == "θ₂ − θ₁"
    assert len(errors.get_legend().get_texts()) == 4
    conv = convergence_demo(n=3, duration=1.0).figure.axes[0]
    assert [t.get_text() for t in conv.get_legend().get_texts()] == ["x₁", "x₂", "x₃"]


def test_a_controller_keeps_its_colour_in_every_switch_figure():
    """Found by a student (notebook 5): the closed form and the CPG were C0 and C1 in the
    ratio scan, and C0 and C1 were then follow-the-leader and all-joints-at-once, two CPGs."""
    from matplotlib.colors import to_hex

    from snakelab.widgets.cpg import CONTROLLER_COLORS

    colors = {k: to_hex(v) for k, v in CONTROLLER_COLORS.items()}
    got = _line_colors(transition_demo(t_switch=1.25, frequency_hz=1.0).figure)
    assert got == {"sinusoid (closed form)": colors["sinusoid"], "CPG": colors["CPG"]}
    # the CPG follows the leader by default; without it, a colour no other controller has
    assert colors["follow the leader"] == colors["CPG"]
    assert colors["all joints at once"] not in {colors["sinusoid"], colors["CPG"]}


def test_filter_step_response_is_the_cpg_filter_and_checks_its_input():
    from snakelab.cpg import filter_step_response
    from snakelab.widgets.cpg import filter_figure

    fig = filter_figure(30.0, gains=(5.0, 20.0), duration=1.5)
    for a in (5.0, 20.0):
        np.testing.assert_allclose(fig.simulated[a], fig.closed_form[a], atol=1e-6)
    assert filter_step_response(2.0, 10.0, [0.0])[0] == 0.0
    assert filter_step_response(2.0, 10.0, 100.0) == pytest.approx(2.0)
    with pytest.raises(ValueError, match="a must be"):
        filter_step_response(1.0, 0.0, [1.0])
    with pytest.raises(ValueError, match="t must be"):
        filter_step_response(1.0, 1.0, [-1.0])


def test_locking_demo_phase_errors_shrink():
    from snakelab.widgets.cpg import locking_demo

    lock = locking_demo(duration=8.0)
    errs = list(lock.largest_error_deg.values())
    assert errs == sorted(errs, reverse=True)
    assert errs[-1] < 1.0 < errs[0]
    assert lock.errors_deg.shape == (lock.trace.t.size, 7)


def test_convergence_scan_is_the_report_convergence_time():
    from snakelab.cpg import convergence_run
    from snakelab.widgets.cpg import convergence_scan

    start = np.random.default_rng(3).uniform(-math.pi, math.pi, 3)
    scan = convergence_scan([1.0, 4.0], [start], duration=15.0)
    for mu, t in zip(scan.mus, scan.times[0]):
        assert t == convergence_run(mu, start, [0.0, 0.0], 15.0)[1]
    assert scan.times[0, 1] < scan.times[0, 0] / 2                 # ∝ 1/μ, roughly


def test_peers_demo_every_chain_holds_the_lag():
    from snakelab.cpg import MODELS
    from snakelab.widgets.cpg import peers_demo

    peers = peers_demo()
    assert set(peers.last_second_error_deg) == set(MODELS)
    assert max(peers.last_second_error_deg.values()) < 3.0
    assert peers.last_second_error_deg["gradient"] < 0.01


def test_jump_figure_and_transition_table():
    from snakelab.gait import SlitheringParams
    from snakelab.widgets.cpg import jump_figure, transition_demo, transition_table

    p0 = SlitheringParams(amplitude=math.radians(30), temporal_frequency=math.pi)
    fig = jump_figure(p0, {"ω": p0.with_(temporal_frequency=2 * math.pi),
                           "C": p0.with_(bias=math.radians(30))}, np.linspace(0.0, 4.0, 401))
    assert fig.jumps_deg["ω"].max() <= 60.0 + 1e-9                    # at most 2A
    assert fig.jumps_deg["ω"][200] == pytest.approx(0.0, abs=1e-9)     # t_s = 2 s: zero
    np.testing.assert_allclose(fig.jumps_deg["C"], 30.0)
    table = transition_table({"ω": dict(frequency_hz=1.0)}, (1.0, 1.5))
    one = transition_demo(t_switch=1.5, frequency_hz=1.0)
    assert table["ω"][0][1] == one.sinusoid_jump_deg and table["ω"][1][1] == one.cpg_max_step_deg


def test_torque_figures_and_follow_the_leader():
    from snakelab.tasks import PLANAR_TRANSITION_GAIT as p0
    from snakelab.widgets.cpg import (follow_the_leader_demo, startup_scan_figure, torque_figure,
                                      torque_ratio_scan)

    from matplotlib.colors import to_hex

    from snakelab.widgets.cpg import CONTROLLER_COLORS

    scan = torque_ratio_scan(p0, p0.with_(temporal_frequency=1.2 * math.pi), [6.5], after=1.5)
    assert scan.ratios["CPG"][0] < scan.ratios["sinusoid"][0]
    assert _line_colors(scan.figure) == {k: to_hex(CONTROLLER_COLORS[k]) for k in ("sinusoid", "CPG")}
    lead = follow_the_leader_demo(p0, p0.with_(amplitude=math.radians(60)), t_switch=6.5)
    tails = {k: v for k, v in _line_colors(lead.figure).items() if k.startswith("tail, ")}
    assert tails == {f"tail, {k}": to_hex(CONTROLLER_COLORS[k])
                     for k in ("follow the leader", "all joints at once")}
    assert lead.ratios["follow the leader"] < lead.ratios["all joints at once"]
    assert lead.tail_offsets["follow the leader"].mean() < lead.tail_offsets["all joints at once"].mean()
    rec = lead.records["follow the leader"]
    peak = torque_figure(rec, t_switch=6.5)
    np.testing.assert_array_equal(peak.peak, np.abs(rec.torques).max(axis=1))
    rows = [dict(amplitude_deg=2.0, startup_peak=5.0, steady_peak=4.0, speed=0.0),
            dict(amplitude_deg=40.0, startup_peak=13.0, steady_peak=3.2, speed=0.3)]
    start = startup_scan_figure(rows)
    assert start.amplitude_deg == [2.0, 40.0] and start.values["steady_peak"] == [4.0, 3.2]
