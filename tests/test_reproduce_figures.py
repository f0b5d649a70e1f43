"""Each result's figure marks what its verdict compares, from the verdict's own constants.

The drawing helpers are called with synthetic measured values (the experiments themselves take
minutes); R9, which runs in a fraction of a second, is also run whole.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from snakelab.reproduce import criteria  # noqa: E402
from snakelab.reproduce import cpg_experiments as cpg_exp  # noqa: E402
from snakelab.reproduce import gait_experiments as gait_exp  # noqa: E402
from snakelab.reproduce import sim3d_experiments as sim3d_exp  # noqa: E402
from snakelab.reproduce import snn_experiments as snn_exp  # noqa: E402
from snakelab.reproduce import task_experiments as task_exp  # noqa: E402
from snakelab.reproduce.registry import Context, registry  # noqa: E402


@pytest.fixture
def fig():
    f = plt.figure()
    yield f
    plt.close(f)


def _marks(figure) -> list[str]:
    """Labels of the criterion marks; each must also be shown in a legend."""
    labels = [a.get_label() for a in criteria.criterion_artists(figure)]
    shown = criteria.legend_labels(figure)
    assert labels, "no criterion mark on the figure"
    assert all(lb in shown for lb in labels), (labels, shown)
    return labels


def test_number_writes_exponents_as_the_report_does():
    assert criteria.number(1e-6) == "1e-6"
    assert criteria.number(2.5e-12) == "2.5e-12"
    assert criteria.number(0.188) == "0.188"
    assert criteria.number(1.5) == "1.5"


def test_r1_band_is_the_tolerance_about_the_theory(fig):
    ax = fig.add_subplot()
    c = np.linspace(1.0, 20.0, 50)
    theory = 10.0 / c
    gait_exp._r1_band(ax, c, theory)
    ax.legend()
    (lab,) = _marks(fig)
    assert f"±{100 * gait_exp.R1_TOLERANCE:g} %" in lab and "8 %" in lab
    (band,) = criteria.criterion_artists(fig)
    ys = np.concatenate([p.vertices[:, 1] for p in band.get_paths()])
    assert ys.max() == pytest.approx((1 + gait_exp.R1_TOLERANCE) * theory.max())
    assert ys.min() == pytest.approx((1 - gait_exp.R1_TOLERANCE) * theory.min())


def test_r2_band_and_floor(fig):
    ax = fig.add_subplot()
    gait_exp._r2_criterion(ax, np.arange(2), [0.5, 0.28])
    ax.legend()
    labels = _marks(fig)
    assert any("±15 %" in lb for lb in labels)
    assert any(f"{gait_exp.R2_MAX_LAST_RATIO:.3g}" in lb for lb in labels)


def test_r3_reductions_show_each_floor(fig):
    ax = fig.add_subplot()
    gait_exp._r3_reductions(ax, {"straight": 0.95, "5 m turn": 0.8})
    labels = _marks(fig)
    assert any("≥ 90 % (straight)" in lb for lb in labels)
    assert any("≥ 75 % (5 m turn)" in lb for lb in labels)
    ys = sorted(float(np.ravel(a.get_segments())[1]) for a in criteria.criterion_artists(fig))
    assert ys == [100 * gait_exp.R3_MIN_REDUCTION["5 m turn"],
                  100 * gait_exp.R3_MIN_REDUCTION["straight"]]


def test_r4_panels_show_the_bound_and_the_monotone_trials(fig):
    ax1, ax2 = fig.subplots(1, 2)
    times = np.array([[8.0, 4.0, 2.0], [8.0, 9.0, 2.0]])       # the second trial does not fall
    cpg_exp._r4_times_panel(ax1, [1.0, 2.0, 4.0], times)
    cpg_exp._r4_error_panel(ax2, [0.0, 1e-12, 3e-9])
    labels = _marks(fig)
    assert any("strictly falls with μ" in lb for lb in labels)
    assert any("< 1e-6 rad" in lb for lb in labels)
    assert "a trial that does not fall" in criteria.legend_labels(fig)
    assert "1 of 2 trials fall" in ax1.get_title()


def test_r5_lines_are_the_ratio_bound_and_the_thesis_claim(fig):
    ax = fig.add_subplot()
    ax.bar(["gradient", "kuramoto"], [100, 130])
    cpg_exp._r5_cost_lines(ax, 100.0)
    (lab,) = _marks(fig)
    assert f"> {cpg_exp.R5_MIN_RATIO:g}×" in lab
    assert any(f"≥ {cpg_exp.R5_THESIS_RATIO:g}×" in t for t in criteria.legend_labels(fig))
    ys = sorted(line.get_ydata()[0] for line in ax.get_lines())
    assert ys == [cpg_exp.R5_MIN_RATIO * 100.0, cpg_exp.R5_THESIS_RATIO * 100.0]


def test_r6_panels_show_both_thresholds(fig):
    ax1, ax2 = fig.subplots(1, 2)
    rows = {k: {"switch_times_s": [1.0, 2.0], "sinusoid_jump_deg": [40.0, 10.0],
                "cpg_max_step_over_steady": [1.1, 1.3]} for k in ("frequency", "amplitude")}
    cpg_exp._r6_panels(ax1, ax2, rows)
    labels = _marks(fig)
    assert any("≥ 30°" in lb for lb in labels)
    assert any("< 2×" in lb for lb in labels)


@pytest.mark.parametrize("name, bounded", [("acceleration", True), ("start-up", False)])
def test_r7a_ratio_panel(fig, name, bounded):
    ax = fig.add_subplot()
    cpg_exp._r7a_ratio_panel(ax, name, [1.1, 1.2, 1.0, 1.3], [2.0, 1.5, 3.0, 1.1])
    labels = _marks(fig)
    assert any("CPG's worst < the sinusoid's worst" in lb for lb in labels)
    assert any(f"< {cpg_exp.R7A_MAX_RATIO:g}" in lb and "sinusoid" not in lb
               for lb in labels) == bounded


def test_r7b_ratio_panels_one_per_gait(fig):
    axes = fig.subplots(2, 1)
    measured = {f"{g} {k} {c} ratios": [1.0, 1.2, 1.1] for g in ("rolling", "sidewinding")
                for k in ("frequency", "amplitude") for c in ("CPG", "sinusoid")}
    sim3d_exp._r7b_ratio_panels(axes, measured)
    labels = _marks(fig)
    assert sum(f"< {sim3d_exp.R7B_MAX_RATIO:g}" in lb and "sinusoid" not in lb
               for lb in labels) == 2
    assert [t.get_text() for t in axes[0].get_xticklabels()] == ["frequency", "amplitude"]


def test_r8_difference_panels_show_the_tolerances(fig):
    ax1, ax2 = fig.subplots(1, 2)
    snn_exp._r8_difference_panels(ax1, ax2, np.arange(5.0), np.zeros(5), [0.0, 1e-15])
    labels = _marks(fig)
    assert any("|ΔV| < 1e-6 mV" in lb for lb in labels)
    assert any("relative |Δw| < 1e-6" in lb for lb in labels)


def test_r9_whole_figure_marks_the_end_points():
    out = registry()["R9"].run(Context(quick=True))
    try:
        (lab,) = _marks(out.figure)
        assert "1 at x = 0, 11 at x = 1" in lab
        (dots,) = criteria.criterion_artists(out.figure)
        assert list(dots.get_ydata()) == [snn_exp.R9_SPIKES_AT_0, snn_exp.R9_SPIKES_AT_1]
    finally:
        plt.close(out.figure)


def test_r10_offsets_and_budget(fig):
    ax1, ax2 = fig.subplots(1, 2)
    evals = {"trained": {"train_mean_abs_d": 0.15, "train_kept": True},
             "untrained": {"train_mean_abs_d": 0.4, "train_kept": False}}
    task_exp._r10_offsets(ax1, evals)
    ax2.plot([0, 12_000], [0, 1], label="w")
    task_exp._r10_budget(ax2, 12_000)
    labels = _marks(fig)
    assert any(f"≤ {task_exp.THESIS_MEAN_ABS_D}" in lb for lb in labels)
    assert any("30,000 steps" in lb for lb in labels)
    assert "learned at step 12,000" in criteria.legend_labels(fig)


def test_criterion_texts_read_the_verdicts_constants():
    reg = registry()
    assert f"{100 * gait_exp.R1_TOLERANCE:g} %" in reg["R1"].criterion
    assert f"< {cpg_exp.R7A_MAX_RATIO:g};" in reg["R7a"].criterion
    assert reg["R7b"].criterion.endswith(f"< {sim3d_exp.R7B_MAX_RATIO:g}")
    assert f"≥ {cpg_exp.R6_MIN_SINUSOID_JUMP_DEG:g}°" in reg["R6"].criterion
    assert f"< {criteria.number(cpg_exp.R4_MAX_PHASE_ERROR)} rad" in reg["R4"].criterion
    assert f"{snn_exp.R9_SPIKES_AT_1} at x = 1" in reg["R9"].criterion
