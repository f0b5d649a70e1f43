"""R13 (beyond the thesis: target tracking on the 3-D body, issue 24): the criterion, the table
and the figure on made-up rows (the runs take minutes: `snakelab reproduce --only R13`)."""

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402

from snakelab.reproduce import registry  # noqa: E402
from snakelab.reproduce.tracking3d_experiments import (EVAL_RUNS, THESIS_MEAN_ABS_D,  # noqa: E402
                                                       TRAINING_BUDGET, figure, summary_of,
                                                       table, verdict)


def runs(d=0.12, **lost):
    """Five runs at mean |d| ``d``, all kept; ``lost={run: step}`` loses some."""
    out = {}
    for name in EVAL_RUNS:
        step = lost.get(name.replace(" ", "_").replace("+1", "p").replace("-1", "m"))
        out[name] = {"finished": step is None, "lost_at": step, "mean_abs_d": d, "steps": 40,
                     "path": np.zeros((step or 40, 2), dtype=np.float32)}
    return out


def test_the_criterion_needs_learning_both_sides_every_shape_and_the_bound():
    assert TRAINING_BUDGET == 30_000 and THESIS_MEAN_ABS_D == 0.188
    assert verdict(3_476, summary_of(runs()))
    assert verdict(TRAINING_BUDGET, summary_of(runs(0.188)))
    assert not verdict(TRAINING_BUDGET + 1, summary_of(runs()))          # learned too late
    assert not verdict(None, summary_of(runs()))                         # never learned
    assert not verdict(3_476, summary_of(runs(0.189)))                   # over the bound
    assert not verdict(3_476, summary_of(runs(training_sine_p=1_249)))   # one side lost
    assert not verdict(3_476, summary_of(runs(ladder=900)))              # a test shape lost
    s = summary_of(runs(zigzag=12))
    assert s["tests_kept"] == {"double sine": True, "zigzag": False, "ladder": True}
    assert s["lost_at"]["zigzag"] == 12


def test_the_table_and_the_figure_show_every_network_and_run():
    rows = {"trained (seed 0)": runs(), "planar network": runs(0.3, training_sine_p=551)}
    text = table(rows)
    assert text.count("\n") == 3 and "lost at step 551, \\|d\\| 0.300" in text
    assert all(name in text.splitlines()[0] for name in EVAL_RUNS)
    fig = figure(rows, "t")
    assert len(fig.axes) == len(EVAL_RUNS)


def test_r13_is_registered_beyond_the_thesis_with_its_own_seeds():
    e = registry()["R13"]
    assert e.random and e.own_seeds and "beyond the thesis" in e.title
    assert "30,000" in e.criterion and "0.188" in e.criterion and "4 of 5" in e.criterion
