"""`snakelab sweep TASK --param NAME=V1,V2,... --seeds N`: training tasks over parameter values.

Every run here is tiny (tens of control steps): what is tested is the plumbing — the
parameters reach the training and the evaluation, the table and the figure hold the right rows,
and the numbers do not depend on where the runs ran.
"""

import csv
import io
import json

import numpy as np
import pytest

from snakelab.cli import build_parser, main
from snakelab.sweep import (parse_param, run_sweep, sweep_parameters, sweep_tasks,
                                  sweep_run, sweep_task)

#: Tiny runs: training steps and evaluation steps.
STEPS, EVAL = 20, 20
#: max_rate reaches the evaluation's encoder, so the rows differ even after a tiny training.
PARAM = {"max_rate": [150.0, 300.0]}


def _numbers(result) -> dict:
    """What must not depend on how the sweep ran: everything but the wall-clock times."""
    doc = result.to_dict()
    doc.pop("timing")
    return doc


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    result = run_sweep("tracking", PARAM, seeds=2, steps=STEPS, eval_steps=EVAL, jobs=1,
                       out_dir=out)
    return result, out


# -- bad input ---------------------------------------------------------------------------------
def test_unknown_task_lists_the_tasks():
    with pytest.raises(ValueError, match="tracking, avoidance, wall-following"):
        sweep_task("walking")
    with pytest.raises(ValueError, match="task must be one of"):
        run_sweep("walking", {"gamma": [1.0]})


def test_unknown_parameter_lists_the_valid_names():
    with pytest.raises(ValueError) as err:
        run_sweep("tracking", {"gama": [1.0]}, steps=STEPS)
    msg = str(err.value)
    assert "'gama'" in msg and "tracking" in msg
    assert all(name in msg for name in sweep_parameters("tracking"))
    with pytest.raises(ValueError, match="sensor_range"):
        parse_param("gamma=1", "avoidance")          # tracking's γ is not avoidance's


@pytest.mark.parametrize("task, text, match", [
    ("tracking", "gamma=-1", r"gamma must be in \(0, 1000\], got -1"),
    ("tracking", "gamma=0", r"gamma must be in \(0, 1000\]"),
    ("tracking", "gamma=nan", "gamma must be finite"),
    ("tracking", "gamma=8,x", "'x' is not a number"),
    ("tracking", "gamma=", "'' is not a number"),
    ("tracking", "gamma", "NAME=V1,V2"),
    ("tracking", "lost_steps=2.5", "lost_steps takes whole numbers only, got 2.5"),
    ("tracking", "start_heading_spread=1", r"start_heading_spread must be in \[0, π/4\]"),
    ("avoidance", "sensor_range=0", "sensor_range must be in"),
    ("wall-following", "max_rate=-3", "max_rate must be in"),
    # found by a probe: a repeated value passed, though the docstring says it is refused
    ("tracking", "gamma=4,4", r"gamma: a value is given twice in \[4.0, 4.0\]"),
    # the width's range is the default maze's (it said [0.1, 100] and the task refused most)
    ("wall-following", "width=10", r"width must be in \[0.4, 6.66667\]"),
])
def test_bad_values_name_the_parameter_value_and_range(task, text, match):
    with pytest.raises(ValueError, match=match):
        parse_param(text, task)


def test_bad_combinations_and_sweep_arguments():
    with pytest.raises(ValueError, match=r"W_min=3000.0 is not a valid setting: W_max must be"):
        run_sweep("tracking", {"W_min": [0.0, 3000.0]}, steps=STEPS)
    with pytest.raises(ValueError, match="given twice"):
        run_sweep("tracking", {"gamma": [4.0, 4]}, steps=STEPS)
    with pytest.raises(ValueError, match="given twice"):
        run_sweep("tracking", {"reward_factor": [0.001], "lambda": [0.002]}, steps=STEPS)
    with pytest.raises(ValueError, match="at least one value"):
        run_sweep("tracking", {"gamma": []}, steps=STEPS)
    with pytest.raises(ValueError, match="at least one parameter"):
        run_sweep("tracking", {}, steps=STEPS)
    with pytest.raises(ValueError, match="seeds"):
        run_sweep("tracking", {"gamma": [4.0]}, seeds=0, steps=STEPS)
    with pytest.raises(ValueError, match="jobs"):
        run_sweep("tracking", {"gamma": [4.0]}, jobs=0, steps=STEPS)
    with pytest.raises(ValueError, match="steps"):
        sweep_run("tracking", {}, 0, 0)


@pytest.mark.parametrize("argv, needle", [
    (["--param", "gama=1"], "unknown parameter 'gama'"),
    (["--param", "gamma=-1"], "gamma must be in"),
    (["--param", "gamma=1", "--param", "gamma=2"], "given twice"),
    (["--param", "gamma=1", "--seeds", "0"], "--seeds must be"),
    (["--param", "gamma=1", "--jobs", "0"], "--jobs must be"),
    (["--param", "gamma=1", "--steps", "0"], "--steps must be"),
    ([], "give at least one --param"),
])
def test_cli_rejects_bad_input_with_exit_2(argv, needle, tmp_path, capsys):
    assert main(["sweep", "tracking", "--out", str(tmp_path), "--no-progress", *argv]) == 2
    assert needle in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


def test_cli_refuses_an_out_it_cannot_write_before_the_runs(tmp_path, capsys, monkeypatch):
    """Found by a probe: a file as --out failed in result.write, after every run."""
    import snakelab.sweep as sw

    monkeypatch.setattr(sw, "run_sweep", lambda *a, **k: pytest.fail("the runs started"))
    (tmp_path / "afile").write_text("x")
    for out in (tmp_path / "afile", tmp_path / "afile" / "sub", "/proc/snakelab-sweep"):
        argv = ["sweep", "tracking", "--param", "gamma=4", "--out", str(out), "--no-progress"]
        assert main(argv) == 2
        assert "--out must be a folder snakelab can write in" in capsys.readouterr().err


def test_cli_unknown_task_and_jobs_with_dask_are_usage_errors():
    with pytest.raises(SystemExit):
        main(["sweep", "walking", "--param", "gamma=1"])
    with pytest.raises(SystemExit):
        main(["sweep", "tracking", "--param", "gamma=1", "--jobs", "2", "--dask", "tcp://x:1"])


def test_help_and_list_name_the_real_parameters_without_double_backticks(capsys):
    sweep = build_parser()._subparsers._group_actions[0].choices["sweep"]
    text = sweep.format_help()
    assert "``" not in text and "--list" in text
    for task in sweep_tasks():
        assert main(["sweep", task, "--list"]) == 0
        out = capsys.readouterr().out
        spec = sweep_task(task)
        assert f"training {spec.steps} steps per run" in out
        listed = [line.split(" (default")[0].strip() for line in out.splitlines()[1:]]
        assert listed == list(spec.parameters)
        assert main(["sweep", task]) == 2                  # no --param: the names, and how to list
        err = capsys.readouterr().err
        assert all(name in err for name in spec.parameters) and "--list" in err
    assert main(["sweep", "wall-following", "--list"]) == 0
    out = capsys.readouterr().out
    assert "reward_factor (default 0.00025" in out and "c_r of eq. 6.4" in out


# -- what a run does ---------------------------------------------------------------------------
def test_a_run_at_the_defaults_is_the_tasks_plain_training_and_evaluation():
    from snakelab.tasks.tracking import evaluate_tracking, train_tracking
    from snakelab.tasks.tracks import training_sine

    run = sweep_run("tracking", {}, 3, STEPS, EVAL)["metrics"]
    tr = train_tracking(STEPS, 3)
    evs = [evaluate_tracking(tr.network, training_sine(side=s), steps=EVAL, seed=3)
           for s in (1, -1)]
    assert run["mean_abs_d"] == np.mean([e.mean_abs_offset for e in evs])
    assert run["kept"] == all(e.finished for e in evs)
    assert run["episodes"] == len(tr.episodes)


def test_train_tracking_stdp_default_is_the_plain_network_and_other_bounds_bite():
    from snakelab.tasks.tracking import train_tracking, tracking_network

    stdp = tracking_network(0).stdp
    plain = train_tracking(STEPS, 1).network.weights
    assert np.array_equal(train_tracking(STEPS, 1, stdp=stdp).network.weights, plain)
    from dataclasses import replace

    capped = train_tracking(STEPS, 1, stdp=replace(stdp, W_max=400.0)).network.weights
    assert capped.max() <= 400.0 < plain.max()            # U(500, 501) starts clipped to 400
    with pytest.raises(ValueError, match="network or stdp"):
        train_tracking(STEPS, 1, network=tracking_network(1), stdp=stdp)
    with pytest.raises(ValueError, match="reward_factor or stdp"):
        tracking_network(0, reward_factor=0.003, stdp=stdp)


def test_the_same_seed_gives_the_same_run_and_another_seed_another():
    a = sweep_run("tracking", {"max_rate": 150.0}, 1, STEPS, EVAL)["metrics"]
    assert sweep_run("tracking", {"max_rate": 150.0}, 1, STEPS, EVAL)["metrics"] == a
    assert sweep_run("tracking", {"max_rate": 150.0}, 2, STEPS, EVAL)["metrics"] != a


@pytest.mark.parametrize("task, values, keys", [
    ("avoidance", {"W_max": 2000.0}, {"mean_heading_error", "collisions", "kept",
                                       "avoidance_share", "episodes"}),
    ("wall-following", {"reward_factor": 0.0005}, {"error", "finished", "laps", "mean_inner",
                                                   "length", "episodes"}),
])
def test_avoidance_and_wall_following_runs_return_their_metrics(task, values, keys):
    m = sweep_run(task, values, 0, STEPS, EVAL)["metrics"]
    assert set(m) == keys == set(sweep_task(task).metrics)
    assert isinstance(m["episodes"], int) and m["episodes"] >= 1
    flag = "kept" if task == "avoidance" else "finished"
    assert isinstance(m[flag], bool)
    main_metric = "mean_heading_error" if task == "avoidance" else "error"
    assert np.isfinite(m[main_metric]) and m[main_metric] >= 0


# -- the sweep: table, figure, backends ------------------------------------------------------
def test_two_values_two_seeds_write_the_table_and_the_figure(serial):
    result, out = serial
    stem = "tracking-max_rate"
    rows = list(csv.DictReader(io.StringIO((out / f"{stem}.csv").read_text())))
    assert [(r["parameter"], float(r["value"]), int(r["seed"])) for r in rows] == [
        ("max_rate", 150.0, 0), ("max_rate", 150.0, 1), ("max_rate", 300.0, 0),
        ("max_rate", 300.0, 1)]
    assert list(rows[0]) == ["parameter", "value", "seed", *sweep_task("tracking").metrics]
    assert [float(r["mean_abs_d"]) for r in rows] == [r["mean_abs_d"] for r in result.rows]
    assert rows[0]["mean_abs_d"] != rows[2]["mean_abs_d"]            # the value reached the run
    doc = json.loads((out / f"{stem}.json").read_text())
    assert doc["task"] == "tracking" and doc["seeds"] == [0, 1] and doc["steps"] == STEPS
    assert doc["parameters"] == {"max_rate": [150.0, 300.0]} and len(doc["rows"]) == 4
    assert doc["rows"] == json.loads(json.dumps(result.to_dict()["rows"]))
    first = doc["summary"][0]
    d = [r["mean_abs_d"] for r in result.rows[:2]]
    assert first["value"] == 150.0 and first["seeds"] == 2
    assert first["metrics"]["mean_abs_d"]["mean"] == pytest.approx(np.mean(d))
    assert first["metrics"]["mean_abs_d"]["sd"] == pytest.approx(np.std(d))
    assert first["metrics"]["kept"]["mean"] == np.mean([r["kept"] for r in result.rows[:2]])
    png = (out / f"{stem}.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000


def test_a_sweep_reads_back_from_its_json(serial, tmp_path):
    from snakelab.sweep import SweepResult

    result, out = serial
    again = SweepResult.read(out / "tracking-max_rate.json")
    assert again.csv_text() == result.csv_text() and again.summary() == result.summary()
    again.write(tmp_path)
    assert ((tmp_path / "tracking-max_rate.png").read_bytes()
            == (out / "tracking-max_rate.png").read_bytes())


def test_several_parameters_one_at_a_time_share_the_default_run():
    result = run_sweep("tracking", {"gamma": [4.0, 8.0], "max_rate": [300.0, 150.0]}, seeds=1,
                       steps=STEPS, eval_steps=EVAL)
    assert [(r["parameter"], r["value"]) for r in result.rows] == [
        ("gamma", 4.0), ("gamma", 8.0), ("max_rate", 300.0), ("max_rate", 150.0)]
    assert result.runs == 3                           # gamma = 8 and max_rate = 300: the defaults
    assert result.rows[1]["mean_abs_d"] == result.rows[2]["mean_abs_d"]
    assert result.run_seconds[1] == result.run_seconds[2]
    assert result.stem() == "tracking-gamma-max_rate"


def test_jobs_2_gives_the_numbers_and_figure_of_the_serial_run(serial, tmp_path):
    result = run_sweep("tracking", PARAM, seeds=2, steps=STEPS, eval_steps=EVAL, jobs=2,
                       out_dir=tmp_path)
    assert _numbers(result) == _numbers(serial[0])
    for kind in ("csv", "png"):
        name = f"tracking-max_rate.{kind}"
        assert (tmp_path / name).read_bytes() == (serial[1] / name).read_bytes()


def test_dask_local_cluster_gives_the_numbers_of_the_serial_run(serial, tmp_path):
    distributed = pytest.importorskip("distributed", reason="--dask needs the 'cluster' extra")
    with distributed.LocalCluster(processes=False, n_workers=1, threads_per_worker=2,
                                  dashboard_address=None) as cluster:
        result = run_sweep("tracking", PARAM, seeds=2, steps=STEPS, eval_steps=EVAL,
                           dask=cluster.scheduler_address, out_dir=tmp_path)
    assert _numbers(result) == _numbers(serial[0])
    name = "tracking-max_rate.csv"
    assert (tmp_path / name).read_bytes() == (serial[1] / name).read_bytes()


def test_cli_writes_the_files_of_the_python_sweep(serial, tmp_path, capsys):
    assert main(["sweep", "tracking", "--param", "max_rate=150,300", "--seeds", "2",
                 "--steps", str(STEPS), "--eval-steps", str(EVAL), "--out", str(tmp_path),
                 "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "sweep tracking: 4 runs (20 training steps, 20 evaluation steps, seeds 0…1)" in out
    assert "max_rate = 150: mean_abs_d" in out and "kept" in out
    name = "tracking-max_rate.csv"
    assert (tmp_path / name).read_bytes() == (serial[1] / name).read_bytes()


def test_quick_picks_the_short_defaults(monkeypatch):
    import snakelab.sweep as sweep_mod

    seen = []
    monkeypatch.setattr(sweep_mod, "sweep_run",
                        lambda task, values, seed, steps, eval_steps=None:
                        seen.append((steps, eval_steps)) or
                        {"metrics": dict.fromkeys(sweep_task(task).metrics, 0.0), "seconds": 0.0})
    spec = sweep_task("avoidance")
    run_sweep("avoidance", {"margin": [0.0]}, quick=True)
    run_sweep("avoidance", {"margin": [0.0]}, quick=False)
    run_sweep("avoidance", {"margin": [0.0]}, quick=True, steps=7, eval_steps=9)
    assert seen == [(spec.quick_steps, spec.quick_eval_steps), (spec.steps, spec.eval_steps),
                    (7, 9)]


def test_a_whole_number_parameter_takes_numpy_floats_that_are_whole():
    """Found by a probe: np.float64(3.0) was taken, np.float32(3.0) refused."""
    import numpy as np

    from snakelab.sweep import sweep_parameters

    p = sweep_parameters("tracking")["lost_steps"]
    assert p.check(np.float32(3.0)) == p.check(np.float64(3.0)) == p.check(3) == 3
    with pytest.raises(ValueError, match="whole numbers"):
        p.check(np.float32(3.5))
