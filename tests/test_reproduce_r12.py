"""R12 (wall following, thesis §6.5, Table 6.1): the criterion, the table and the figure on
made-up rows (the runs themselves take minutes: `snakelab reproduce --only R12`)."""

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from snakelab.reproduce import registry  # noqa: E402
from snakelab.reproduce.task_experiments import (ERROR_FACTOR, LENGTH_TOLERANCE,  # noqa: E402
                                                 WALL_HEIGHTS, _wall_figure, _wall_table,
                                                 wall_checks, wall_stretch, wall_verdict)
from snakelab.tasks.wall_following import THESIS_TABLE_6_1  # noqa: E402


def rows(error_factor=1.0, length_factor=1.0, finished=True, **at):
    """Rows at the thesis's numbers, scaled; ``at={h: dict}`` overrides single heights."""
    out = {}
    for h in WALL_HEIGHTS:
        m, e, L = THESIS_TABLE_6_1[h]
        out[h] = {"mean": m, "error": e * error_factor, "length": L * length_factor,
                  "finished": finished, "termination": "lap finished", "laps": 1.0,
                  "distance": np.zeros(5)}
        out[h].update(at.get(f"h{h:g}".replace(".", "_"), {}))
    return out


def test_thesis_numbers_meet_the_criterion_and_the_stretch_goal():
    r = rows()
    assert wall_verdict(r) and wall_stretch(r)


def test_error_bound_is_one_and_a_quarter_times_the_thesis():
    assert ERROR_FACTOR == 1.25 and LENGTH_TOLERANCE == 0.05
    assert wall_verdict(rows(1.249)) and not wall_stretch(rows(1.249))
    assert not wall_verdict(rows(1.251))
    # one height above its bound fails the whole network
    assert not wall_verdict(rows(h0_5={"error": 0.414 * 1.26}))
    assert wall_verdict(rows(h0_5={"error": 0.414 * 1.24}))


@pytest.mark.parametrize("factor, ok", [(0.951, True), (1.049, True), (0.949, False),
                                        (1.051, False)])
def test_length_band_is_five_percent(factor, ok):
    assert wall_verdict(rows(length_factor=factor)) is ok


def test_an_unfinished_lap_fails_whatever_its_numbers():
    r = rows(h3={"finished": False, "termination": "left the corridor", "laps": 0.4})
    assert not wall_verdict(r) and not wall_stretch(r)
    c = wall_checks(r)[3.0]
    assert c == {"finished": False, "error_ok": False, "length_ok": False, "stretch_ok": False}


def test_table_prints_the_thesis_beside_snakelab_and_the_figure_draws():
    trained = [rows(1.1), rows(0.9)]
    base = {"untrained": rows(finished=False), "hand-wired": rows(1.5)}
    table = _wall_table(trained, base)
    assert table.count("\n") == len(WALL_HEIGHTS) + 1 and "*" not in table
    unfinished = _wall_table([rows(h1={"finished": False})], base)
    assert "0.280 *" in unfinished and "a lap not finished" in unfinished
    assert "0.280" in table and "0.350" in table              # thesis error and its bound
    assert "163.75" in table and "2 of 2" in table and "not finished" in table
    assert f"{0.414 * 1.0:.3f} ± {0.414 * 0.1:.3f}" in table   # mean ± sd over the networks
    fig = _wall_figure(trained, ["a", "b"], base, None, "t")
    assert len(fig.axes) >= 3
    from snakelab.reproduce.criteria import criterion_artists, legend_labels

    assert len(criterion_artists(fig)) == 2                      # the error and the length band
    labels = legend_labels(fig)
    assert "criterion: error ≤ 1.25 × thesis" in labels and "criterion: thesis ± 5 %" in labels


def test_r12_is_registered_with_its_own_seeds():
    e = registry()["R12"]
    assert e.random and e.own_seeds
    assert "1.25" in e.criterion and "5 %" in e.criterion


def test_criterion_text_reads_the_verdicts_constants():
    from snakelab.reproduce import task_experiments as te

    text = registry()["R12"].criterion
    assert f"≤ {te.ERROR_FACTOR:g} ×" in text and f"± {100 * te.LENGTH_TOLERANCE:g} %" in text
    assert f"{te.WALL_TRAINING_STEPS:,} steps" in text and "0.5, 1, 1.5, 2, 2.5, 3 m" in text


def test_the_figure_draws_a_training_on_the_dvs_grid():
    """The full run passes its training: its weight maps are 5 × 8 blocks (Table A.5), not the
    camera's 4 × 16 (a full run once stopped there: 'cannot reshape array of size 40')."""
    from types import SimpleNamespace

    rng = np.random.default_rng(0)
    training = SimpleNamespace(weights=rng.uniform(-1000, 10000, (3, 40, 2)),
                               weight_steps=np.array([0, 250, 500]))
    fig = _wall_figure([rows()], ["a"], {"untrained": rows(finished=False)}, training, "t")
    maps = [im.get_array().shape for ax in fig.axes for im in ax.get_images()]
    assert maps == [(5, 8), (5, 8)]


def test_variant_table_judges_only_table_6_1s_maze():
    from snakelab.reproduce.task_experiments import _variant_table

    table = _variant_table({"plain": (rows(1.5), True), "other maze": (rows(), False),
                            "short": (rows(h0_5={"finished": False, "laps": 0.47,
                                                 "termination": "left the corridor"}), True)})
    lines = table.splitlines()
    assert len(lines) == 5
    assert lines[2].endswith("| not met |") and lines[3].endswith("| — (another maze) |")
    assert "left at 0.47 (left the corridor)" in lines[4]
    assert f"{0.263 * 1.5:.3f}, 169.5 m" in lines[2]
