"""The chapter 0–3 figures (snakelab.widgets.gait) measure what the report measures."""

from __future__ import annotations

import math

import pytest

from snakelab.analysis import turning_circle
from snakelab.gait import SlitheringParams, bias_for_radius
from snakelab.reproduce.gait_experiments import measured_radius as r1_radius
from snakelab.tasks import run_gait
from snakelab.widgets import MODULE_LENGTH, radius_experiment


def test_radius_experiment_measures_the_head_circle_like_r1():
    duration = 12.0
    demo = radius_experiment([2.0], amplitude_deg=30.0, duration=duration)
    base = SlitheringParams(amplitude=math.radians(30.0))
    c = bias_for_radius(2.0, base.amplitude, base.phase_lag, base.n_joints, MODULE_LENGTH)
    rec = run_gait(base.with_(bias=c), duration)
    assert demo.measured[0] == turning_circle(rec.t, rec.head_xy, base.period, 1.0).radius
    fit, _ = r1_radius(base.with_(bias=c), duration)            # R1's helper, settling 5 s
    assert demo.measured[0] == pytest.approx(fit.radius, rel=0.02)


# -- the figures of notebooks 01–03 (they draw what the floors compute) -----------------------
def test_serpentine_curves_advance_less_the_more_they_bend_and_close_over_whole_waves():
    import numpy as np

    from snakelab.widgets import serpentine_curves_figure

    curves = serpentine_curves_figure((20, 45, 70), wavelength=2.0, waves=2.0, points=4000)
    ends = [p[-1] for p in curves.paths]
    assert ends[0][0] > ends[1][0] > ends[2][0]
    # x per wave is L·J0(α) (the mean of cos(α cos bs)), y returns to ≈ 0 after whole waves
    s = np.linspace(0.0, 2 * np.pi, 20001)
    for alpha, end in zip(curves.alpha_deg, ends):
        j0 = np.cos(math.radians(alpha) * np.cos(s)).mean()
        assert end[0] == pytest.approx(2 * 2.0 * j0, rel=2e-3)
        assert abs(end[1]) < 2e-3
    assert len(curves.figure.axes[0].lines) == 3


def test_chain_figure_lays_the_thesis_joint_angles_on_the_curve():
    import numpy as np

    from snakelab.gait import chain_pose, serpentine_joint_angles
    from snakelab.widgets import chain_figure

    chain = chain_figure(45.0, 9 * 0.35 / 2, 0.35, 8)
    phi = serpentine_joint_angles(math.radians(45), 9 * 0.35 / 2, 0.35, 8)
    np.testing.assert_array_equal(chain.joint_angles, phi)
    np.testing.assert_array_equal(chain.positions, chain_pose((0.0, 0.0, 0.0), phi, 0.35)[0])
    bars = [p.get_height() for p in chain.figure.axes[0].patches]
    np.testing.assert_allclose(bars, np.degrees(phi))


def test_wave_startup_and_bias_figures_show_joint_angles():
    import numpy as np

    from snakelab.gait import joint_angles
    from snakelab.widgets import bias_figure, startup_damping_figure, wave_figure

    gait = SlitheringParams()
    wave = wave_figure(gait, periods=2.0)
    np.testing.assert_allclose(wave.values_deg, np.degrees(joint_angles(gait, wave.t)).T)
    assert wave.t[-1] == pytest.approx(2 * gait.period)
    start = startup_damping_figure(gait, rates=(0.0, 1.0, 3.0), duration=4.0)
    np.testing.assert_allclose(start.values_deg[0], np.degrees(joint_angles(gait, start.t)[:, 0]))
    early = start.t < 0.5                                   # damping shrinks the start …
    assert np.abs(start.values_deg[2][early]).max() < np.abs(start.values_deg[0][early]).max()
    late = start.t > 3.0                                    # … and is gone after a few 1/λ
    np.testing.assert_allclose(start.values_deg[2][late], start.values_deg[0][late], atol=0.01)
    bias = bias_figure(SlitheringParams(amplitude=math.radians(30)), biases_deg=(0, 5, 10))
    np.testing.assert_allclose(bias.values_deg[1] - bias.values_deg[0], 5.0)


def test_effective_length_figure_compares_both_references_with_the_straight_body():
    import numpy as np

    from snakelab.gait import effective_length
    from snakelab.widgets import effective_length_figure

    fig = effective_length_figure([5.0, 30.0, 60.0])
    for ref in ("mean", "head"):
        assert fig.lengths[ref][1] == effective_length(math.radians(30), 2 * math.pi / 9, 8,
                                                       MODULE_LENGTH, reference=ref)
    assert np.all(fig.lengths["head"] < fig.lengths["mean"])
    assert np.all(fig.lengths["mean"] < 8 * MODULE_LENGTH)
    assert np.all(np.diff(fig.lengths["mean"]) < 0)          # more bent, shorter


def test_radius_figure_reports_measured_over_wanted_per_reference():
    import numpy as np

    from snakelab.widgets import RadiusExperiment, radius_figure

    mean = RadiusExperiment(np.array([2.0, -4.0]), np.zeros(2), np.array([2.1, -3.8]), "mean")
    head = RadiusExperiment(np.array([2.0, -4.0]), np.zeros(2), np.array([2.9, -5.8]), "head")
    fig = radius_figure(mean, head)
    np.testing.assert_allclose(fig.ratios["mean"], [1.05, 0.95])
    np.testing.assert_allclose(fig.ratios["head"], [1.45, 1.45])
    assert len(fig.figure.axes[0].lines) == 3                 # two runs and the diagonal


def test_body_profile_and_compensation_weight_figures():
    import numpy as np

    from snakelab.gait import body_profile, head_compensation_coefficients, joint_angles
    from snakelab.widgets import body_profile_figure, compensation_weights_figure

    prof = body_profile_figure([(1.0, 1.0), (0.2, 1.0)], n_joints=8)
    np.testing.assert_array_equal(prof.factors[1], body_profile(0.2, 1.0, 8))
    weights = compensation_weights_figure(8, 2 * math.pi / 9)
    np.testing.assert_array_equal(weights.weights, head_compensation_coefficients(8, 2 * math.pi / 9))
    # the weights applied to joints 2…N give joint 1 of the compensated gait
    gait = SlitheringParams(head_compensation=True)
    phi = joint_angles(gait, np.linspace(0.0, 3.0, 7))
    np.testing.assert_allclose(phi[:, 1:] @ weights.weights, phi[:, 0], atol=1e-12)


def test_regulation_and_compensation_demos_calm_the_head():
    from snakelab.widgets import compensation_demo, regulation_demo

    reg = regulation_demo([(1.0, 1.0, False), (0.2, 1.0, False)], duration=3.0)
    assert reg.labels == ["(1.0, 1.0)", "(0.2, 1.0)"]
    assert reg.amplitudes_deg[0] > reg.amplitudes_deg[1]
    assert [p.get_height() for p in reg.figure.axes[0].patches] == list(reg.amplitudes_deg)
    c = bias_for_radius(5.0, math.radians(40), 2 * math.pi / 9, 8, MODULE_LENGTH)
    comp = compensation_demo(c, duration=3.0)
    assert all(r > 80.0 for r in comp.reduction)
    assert comp.reduction[0] == pytest.approx(100 * (1 - comp.straight[1] / comp.straight[0]))


def test_path_and_head_yaw_figures_draw_the_run():
    import numpy as np

    from snakelab.widgets import head_yaw_figure, path_figure

    rec = run_gait(SlitheringParams(), 1.0)
    path = path_figure(rec.com_xy, title="com")
    np.testing.assert_array_equal(path.figure.axes[0].lines[0].get_xydata(), rec.com_xy)
    yaw = head_yaw_figure(rec)
    np.testing.assert_allclose(yaw.values_deg[0], np.degrees(rec.head_yaw))


def test_slip_sweep_draws_the_ratios_against_the_lateral_grip_and_the_thesis_point():
    import numpy as np

    from snakelab.widgets import THESIS_REGULATION_DEG, slip_sweep_demo

    sweep = slip_sweep_demo([2.0, 3.0], duration=3.0)
    np.testing.assert_array_equal(sweep.frictions, [2.0, 3.0])
    assert sweep.amplitudes_deg.shape == (2, 3) and sweep.ratios.shape == (2, 2)
    np.testing.assert_allclose(sweep.ratios, sweep.amplitudes_deg[:, 1:] / sweep.amplitudes_deg[:, :1])
    np.testing.assert_allclose(sweep.thesis_ratios, np.array(THESIS_REGULATION_DEG[1:]) / 60.0)
    # less grip, less head yaw at (0.2, 1): the direction the thesis's 10° lies in
    assert sweep.ratios[0, 1] < sweep.ratios[1, 1]
    ax = sweep.figure.axes[0]
    np.testing.assert_allclose(ax.lines[0].get_ydata(), sweep.ratios[:, 0])
    with pytest.raises(ValueError, match="frictions"):
        slip_sweep_demo([0.0])


def test_the_gait_figures_read_true_for_a_standing_wave_and_a_short_run():
    """Found by a probe: ω = 0 broke wave_figure and bias_figure (a period of inf s), and
    gait_demo titled a run shorter than a period 'net speed nan m/s'."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from snakelab.widgets import bias_figure, gait_demo, wave_figure

    still = SlitheringParams(temporal_frequency=0.0)
    for fig in (wave_figure(still), bias_figure(still)):
        assert np.all(np.isfinite(fig.t)) and fig.t[-1] > 0
        plt.close(fig.figure)
    for kw, words in (({"frequency_hz": 0.0}, "ω = 0"), ({"frequency_hz": 0.1}, "run ≥ 10.00 s")):
        demo = gait_demo(duration=2.0, **kw)
        title = demo.figure.axes[2].get_title()
        assert "nan" not in title and words in title, title
        plt.close(demo.figure)


def test_steering_straight_and_regulation_with_compensation_draw_what_they_say():
    """Found by a probe: steering_demo(inf) drew a NaN circle labelled r = inf m; regulation_demo
    labelled (1, 1) with and without compensation alike and drew the two bars on one spot."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from snakelab.widgets import regulation_demo, steering_demo

    demo = steering_demo(radius=math.inf, duration=3.0)
    labels = [ln.get_label() for ln in demo.figure.axes[0].get_lines()]
    assert "predicted: straight ahead (C = 0)" in labels
    assert all(np.all(np.isfinite(ln.get_xydata())) for ln in demo.figure.axes[0].get_lines())
    plt.close(demo.figure)
    reg = regulation_demo(((1.0, 1.0, False), (1.0, 1.0, True)), duration=3.0)
    assert reg.labels == ["(1.0, 1.0), no comp.", "(1.0, 1.0), comp."]
    assert len(reg.figure.axes[0].patches) == 2
    assert len({p.get_x() for p in reg.figure.axes[0].patches}) == 2
    plt.close(reg.figure)


def test_figure_helpers_refuse_what_they_cannot_draw():
    """Found by a probe: these raised IndexError (one point, no runs, no radius)."""
    from snakelab.widgets import (
        radius_experiment,
        radius_figure,
        serpentine_curves_figure,
    )

    with pytest.raises(ValueError, match="points must be"):
        serpentine_curves_figure(points=1)
    with pytest.raises(ValueError, match="at least one radius_experiment"):
        radius_figure()
    with pytest.raises(ValueError, match="at least one wanted radius"):
        radius_figure(radius_experiment([]))
