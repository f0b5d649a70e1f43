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


def test_moved_names_still_answer_with_a_deprecation_warning():
    import snakelab.widgets as widgets

    with pytest.warns(DeprecationWarning, match=r"snakelab\.tasks\.run_gait"):
        assert widgets.simulate is run_gait
    p = SlitheringParams(amplitude=math.radians(30.0), bias=math.radians(5.0))
    rec = run_gait(p, 4.0)
    with pytest.warns(DeprecationWarning, match="turning_circle"):
        old = widgets.measured_radius(rec)
    assert old == turning_circle(rec.t, rec.head_xy, p.period, 1.0).radius > 0
    with pytest.raises(AttributeError):
        widgets.no_such_name
