"""`snakelab reproduce --seeds N --jobs J --dask ADDRESS`: results over seeds, in parallel."""

import json

import numpy as np
import pytest

from snakelab.cli import build_parser, main
from snakelab.reproduce import Context, registry, run_experiments
from snakelab.reproduce.registry import experiment, seeds_needed
from snakelab.reproduce.runner import seed_statistics

#: R4 (random initial phases, Θ̃ and μ) is the cheap random result; R9 has no random part.
KEYS = ["R4", "R9"]


def _numbers(doc: dict) -> dict:
    """A results.json without the wall-clock seconds: what must not depend on how it ran."""
    return {k: {f: v for f, v in r.items() if f != "seconds"} for k, r in doc["results"].items()}


def _figures(out) -> dict:
    return {p.name: p.read_bytes() for p in sorted(out.glob("*.png"))}


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    return run_experiments(KEYS, quick=True, out_dir=out, seeds=2, jobs=1, progress=False), out


def test_seeds_needed_is_ceil_of_four_fifths():
    assert [seeds_needed(n) for n in range(1, 11)] == [1, 2, 3, 4, 4, 5, 6, 7, 8, 8]
    assert seeds_needed(15) == 12            # 0.8 · 15 in floating point is 12.000000000000002


def test_every_experiment_says_whether_it_has_a_random_part():
    reg = registry()
    assert {k for k, e in reg.items() if e.random} == {"R4", "R8", "R10", "R11", "R12", "R13"}
    assert {k for k, e in reg.items() if e.own_seeds} == {"R10", "R11", "R12", "R13"}
    rep = build_parser()._subparsers._group_actions[0].choices["reproduce"]
    seeds_help = next(a.help for a in rep._actions if "--seeds" in a.option_strings)
    assert "(R4, R8, R10, R11, R12, R13)" in seeds_help and "``" not in rep.format_help()


def test_the_decorator_wants_an_honest_flag():
    with pytest.raises(TypeError, match="random"):
        experiment("RX", title="t", thesis="t", criterion="c", random="yes")
    with pytest.raises(ValueError, match="own_seeds"):
        experiment("RX", title="t", thesis="t", criterion="c", random=False, own_seeds=True)


def test_context_seeds_default_and_override():
    assert Context(seed=3).seeds(5) == [3, 4, 5, 6, 7]
    assert Context(seed=3, n_seeds=2).seeds(5) == [3, 4]
    with pytest.raises(ValueError, match="n_seeds"):
        Context(n_seeds=0)


def test_seed_statistics_mean_and_sd_of_numbers_only():
    stats = seed_statistics([{"a": 1.0, "b": [1, 2], "ok": True, "d": {"x": 2}},
                             {"a": 3.0, "b": [3, 4], "ok": False, "d": {"x": 4}}])
    assert stats == {"a": {"mean": 2.0, "sd": 1.0}, "b": {"mean": [2.0, 3.0], "sd": [1.0, 1.0]},
                     "d / x": {"mean": 3.0, "sd": 1.0}}


@pytest.mark.slow
@pytest.mark.xdist_group("quick-R4")
def test_two_seeds_report_mean_sd_and_seeds_met(serial):
    doc, out = serial
    assert doc["seeds"] == 2
    r4, r9 = doc["results"]["R4"], doc["results"]["R9"]
    assert r4["seeds"] == [0, 1] and r4["seeds_met"] == 2 and r4["seeds_needed"] == 2
    assert r4["pass"] is True and r4["pass_per_seed"] == [True, True]
    per_seed = r4["measured_per_seed"]
    assert per_seed[0] == r4["measured"] and per_seed[0] != per_seed[1]
    err = [m["max_final_phase_error_rad"] for m in per_seed]
    assert r4["measured_mean_sd"]["max_final_phase_error_rad"]["mean"] == pytest.approx(sum(err) / 2)
    assert r4["summary"].startswith("2 of 2 seeds meet the criterion")
    assert r9["seeds_mode"] == "once" and "measured_per_seed" not in r9
    report = (out / "report.md").read_text()
    assert "⌈0.8 · 2⌉ = 2" in report and "No random part: it ran once" in report
    assert "mean ± sd over the seeds" in report


@pytest.mark.slow
@pytest.mark.xdist_group("quick-R4")
def test_seed_0_of_a_seeds_run_is_the_plain_run(serial, quick_run):
    plain, folder = quick_run("R4")         # the plain quick run (tests/test_reproduce.py's too)
    assert set(plain) == {"snakelab_version", "quick", "seed", "versions", "lock", "results"}
    r4 = plain["results"]["R4"]
    assert set(r4) == {"title", "thesis", "criterion", "measured", "pass", "figure", "seconds",
                       "note", "table", "summary"}
    assert r4["measured"] == serial[0]["results"]["R4"]["measured_per_seed"][0]
    assert (folder / "R4.png").read_bytes() == (serial[1] / "R4.png").read_bytes()


@pytest.mark.slow
@pytest.mark.xdist_group("quick-R4")
def test_jobs_2_gives_the_numbers_and_figures_of_jobs_1(serial, tmp_path):
    doc = run_experiments(KEYS, quick=True, out_dir=tmp_path, seeds=2, jobs=2, progress=False)
    assert _numbers(doc) == _numbers(serial[0])
    assert _figures(tmp_path) == _figures(serial[1])
    assert json.loads((tmp_path / "results.json").read_text())["seeds"] == 2


@pytest.mark.slow
@pytest.mark.xdist_group("quick-R4")
def test_dask_local_cluster_gives_the_numbers_of_the_serial_run(serial, tmp_path):
    distributed = pytest.importorskip("distributed", reason="--dask needs the 'cluster' extra")
    with distributed.LocalCluster(processes=False, n_workers=1, threads_per_worker=2,
                                  dashboard_address=None) as cluster:
        doc = run_experiments(KEYS, quick=True, out_dir=tmp_path, seeds=2, progress=False,
                              dask=cluster.scheduler_address)
    assert _numbers(doc) == _numbers(serial[0])
    assert _figures(tmp_path) == _figures(serial[1])


@pytest.mark.parametrize("bad", [["--seeds", "0"], ["--jobs", "0"], ["--jobs", "-2"]])
def test_cli_rejects_bad_seeds_and_jobs(bad, tmp_path, capsys):
    assert main(["reproduce", "--only", "R9", "--out", str(tmp_path), "--no-progress", *bad]) == 2
    assert bad[0] in capsys.readouterr().err


@pytest.mark.parametrize("only, message", [(",", "--only must name at least one"),
                                           ("R9,R9", "each experiment once"),
                                           ("R1,,R9", "--only has an empty item"),
                                           ("R9,", "--only has an empty item"),
                                           ("r9", "did you mean R9?"),
                                           ("R99", "R1, R2, R3, R4, R5, R6, R7a, R7b")])
def test_cli_rejects_an_only_without_keys_or_with_a_key_twice(only, message, tmp_path, capsys):
    assert main(["reproduce", "--only", only, "--out", str(tmp_path / "r"), "--no-progress"]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "r").exists()                  # nothing written over


@pytest.mark.parametrize("sub", ["", "inner"])
def test_cli_rejects_an_out_that_is_a_file(sub, tmp_path, capsys):
    f = tmp_path / "afile"
    f.write_text("keep")
    assert main(["reproduce", "--only", "R9", "--out", str(f / sub) if sub else str(f),
                 "--no-progress"]) == 2
    assert "--out must be a folder" in capsys.readouterr().err and f.read_text() == "keep"


def test_run_experiments_checks_only_and_out_dir(tmp_path):
    with pytest.raises(TypeError, match="list of keys"):
        run_experiments("R9", out_dir=tmp_path)
    with pytest.raises(ValueError, match="at least one"):
        run_experiments([" "], out_dir=tmp_path)
    with pytest.raises(ValueError, match=r"once, got \['R9'\]"):
        run_experiments(["R9", "R9"], out_dir=tmp_path)
    (tmp_path / "f").write_text("")
    with pytest.raises(ValueError, match="out_dir must be a folder"):
        run_experiments(["R9"], out_dir=tmp_path / "f" / "x")
    # found by a probe: seed 1.9 ran as 1, −1 failed deep in numpy, a non-string key raised
    # AttributeError, numpy integers were refused
    for seed in (1.9, -1):
        with pytest.raises((TypeError, ValueError), match="seed must be"):
            run_experiments(["R9"], out_dir=tmp_path, seed=seed)
    with pytest.raises(TypeError, match=r"list of keys \(strings\)"):
        run_experiments(["R9", 5], out_dir=tmp_path)
    with pytest.raises(ValueError, match="jobs must be"):
        run_experiments(["R9"], out_dir=tmp_path, jobs=np.int64(0))


def test_cli_rejects_an_out_it_cannot_write_in(capsys):
    assert main(["reproduce", "--only", "R9", "--out", "/proc/snakelab-report",
                 "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "cannot write in" in err and "Traceback" not in err


@pytest.mark.parametrize("command, jobs", [("reproduce", "2"), ("reproduce", "-1"),
                                           ("sweep", "2"), ("sweep", "1")])
def test_cli_jobs_and_dask_exclude_each_other(command, jobs):
    # found by a probe: a --jobs equal to the default (-1, or the sweep's 1) was taken for
    # "not given" by argparse's exclusive group, and the --dask run started
    task = ["tracking", "--param", "gamma=4"] if command == "sweep" else []
    with pytest.raises(SystemExit):
        main([command, *task, "--jobs", jobs, "--dask", "tcp://localhost:8786"])


def test_reproduce_with_an_empty_only_is_refused_not_a_full_run(tmp_path, capsys, monkeypatch):
    """Found by a probe: --only "" ran every result (it was taken for "--only not given")."""
    from snakelab import reproduce

    monkeypatch.setattr(reproduce, "run_experiments", lambda *a, **k: pytest.fail("it ran"))
    assert main(["reproduce", "--quick", "--only", "", "--out", str(tmp_path),
                 "--no-progress"]) == 2
    assert "--only must name at least one result" in capsys.readouterr().err


def test_reproduce_without_only_runs_every_result(tmp_path, monkeypatch):
    """The README's command, ``snakelab reproduce --quick``: no --only is every result (the
    refusal of an empty --only refused this too, as --only's default was "")."""
    from snakelab import reproduce

    seen = {}

    def fake(*args, **kwargs):
        seen.update(kwargs)
        return {"results": {}}

    monkeypatch.setattr(reproduce, "run_experiments", fake)
    main(["reproduce", "--quick", "--out", str(tmp_path), "--no-progress"])
    assert seen and seen["only"] is None and seen["quick"] is True


def test_a_sweep_at_an_unreachable_dask_address_says_so_in_one_line(tmp_path, capsys,
                                                                    monkeypatch):
    """Found by a probe: reproduce said it in one line, sweep ended in distributed's
    traceback (its OSError was not caught)."""
    from snakelab import sweep

    def refused(*a, **k):
        raise OSError("Timed out trying to connect to tcp://127.0.0.1:1 after 30 s")

    monkeypatch.setattr(sweep, "run_sweep", refused)
    assert main(["sweep", "tracking", "--param", "gamma=4", "--out", str(tmp_path / "s"),
                 "--dask", "tcp://127.0.0.1:1", "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.strip() == ("snakelab sweep: OSError: Timed out trying to connect to "
                           "tcp://127.0.0.1:1 after 30 s (--dask tcp://127.0.0.1:1)")


def test_cli_prints_seeds_met(tmp_path, capsys):
    assert main(["reproduce", "--quick", "--only", "R9", "--seeds", "3", "--out", str(tmp_path),
                 "--no-progress"]) == 0
    assert "R9   pass" in capsys.readouterr().out
    assert json.loads((tmp_path / "results.json").read_text())["results"]["R9"]["seeds"] == []


def _fake(monkeypatch, run, **flags):
    """Register ``run`` as R1 for this test (in-process: jobs=1)."""
    import dataclasses
    import importlib

    reg_mod = importlib.import_module("snakelab.reproduce.registry")
    fake = dataclasses.replace(registry()["R1"], run=run, **flags)
    monkeypatch.setitem(reg_mod._REGISTRY, "R1", fake)


@pytest.mark.parametrize("met_by, verdict", [({0, 2, 3, 4}, True), ({0, 1, 2}, False)])
def test_met_in_at_least_four_fifths_of_the_seeds(monkeypatch, tmp_path, met_by, verdict):
    from snakelab.reproduce import Outcome

    _fake(monkeypatch, lambda ctx: Outcome({"x": float(ctx.seed)}, passed=ctx.seed - 10 in met_by),
          random=True)
    doc = run_experiments(["R1"], out_dir=tmp_path, seed=10, seeds=5, progress=False)
    r = doc["results"]["R1"]
    assert r["seeds"] == [10, 11, 12, 13, 14] and r["seeds_met"] == len(met_by)
    assert r["pass"] is verdict
    assert r["measured_mean_sd"]["x"] == {"mean": 12.0, "sd": pytest.approx(2 ** 0.5)}


def test_a_result_with_its_own_seeds_runs_once_with_the_count(monkeypatch, tmp_path):
    from snakelab.reproduce import Outcome

    calls = []

    def run(ctx):
        calls.append(ctx.seeds(5))
        return Outcome({"seeds": ctx.seeds(5)}, passed=True)

    _fake(monkeypatch, run, random=True, own_seeds=True)
    doc = run_experiments(["R1"], out_dir=tmp_path, seed=2, seeds=3, progress=False)
    assert calls == [[2, 3, 4]] and doc["results"]["R1"]["seeds_mode"] == "own"
    assert doc["results"]["R1"]["measured"] == {"seeds": [2, 3, 4]}
    assert "seeds 2 … 4 (3, set by --seeds), met when at least ⌈0.8 · 3⌉ = 3" in (
        tmp_path / "report.md").read_text()
    run_experiments(["R1"], out_dir=tmp_path, seed=2, progress=False)
    assert calls[-1] == [2, 3, 4, 5, 6]                 # without --seeds: its own count


PART_CALLS: list[tuple] = []


def _square(x: int) -> int:
    PART_CALLS.append((x,))
    return x * x


def test_context_part_uses_the_value_computed_ahead_or_computes_it():
    from snakelab.reproduce.registry import part_key

    PART_CALLS.clear()
    assert Context().part(_square, 3) == 9 and PART_CALLS == [(3,)]
    ahead = Context(done={part_key(_square, (3,)): "computed ahead"})
    assert ahead.part(_square, 3) == "computed ahead" and PART_CALLS == [(3,)]
    assert ahead.part(_square, 4) == 16 and PART_CALLS == [(3,), (4,)]   # not listed: here
    assert ahead == Context()                   # the values are no part of the settings


def test_parts_run_once_each_ahead_and_the_run_gets_their_values(monkeypatch, tmp_path):
    from snakelab.reproduce import Outcome

    PART_CALLS.clear()
    runs = []

    def run(ctx):
        runs.append(dict(ctx.done))
        calls_before = len(PART_CALLS)
        total = sum(ctx.part(_square, x) for x in ctx.seeds(3))
        assert len(PART_CALLS) == calls_before     # every value came from the runner
        return Outcome({"total": total}, passed=True)

    # seed 2's part listed twice: computed once
    _fake(monkeypatch, run, random=True, own_seeds=True,
          parts=lambda ctx: [(_square, (s,)) for s in ctx.seeds(3)] + [(_square, (ctx.seed,))])
    doc = run_experiments(["R1"], out_dir=tmp_path, seed=2, progress=False)
    assert sorted(PART_CALLS) == [(2,), (3,), (4,)]
    assert doc["results"]["R1"]["measured"] == {"total": 4 + 9 + 16}
    assert len(runs) == 1 and len(runs[0]) == 3


def test_parts_must_be_a_function():
    with pytest.raises(TypeError, match="parts"):
        experiment("R99", title="t", thesis="t", criterion="c", random=True, parts=[1, 2])


def test_results_and_report_name_the_install(tmp_path):
    from snakelab._versions import versions

    doc = run_experiments(["R9"], quick=True, out_dir=tmp_path, progress=False)
    for name in ("python", "numpy", "numba", "pymunk", "mujoco", "nest-simulator", "snakelab"):
        assert doc["versions"][name] == versions()[name]
    assert doc["lock"].startswith(("the locked install", "not the locked install", "no lock"))
    head = (tmp_path / "report.md").read_text().splitlines()[2]
    assert f"numpy {doc['versions']['numpy']}" in head and f"numba {doc['versions']['numba']}" in head
    assert f"Python {doc['versions']['python']}" in head and doc["lock"] in head


def test_a_parts_progress_label_is_short_and_plain():
    from snakelab.reproduce.runner import part_label

    label = part_label(_square, (np.float64(2.406911957403329), (np.float64(0.5), 3), np.zeros((2, 3)),
                                 "faces", True, object()))
    assert label == "square(2.407, (0.5, 3), array(2, 3), 'faces', True, object)"


def test_cli_says_why_a_result_was_skipped(tmp_path, capsys, monkeypatch):
    """Found by a newcomer: a plain install (no NEST) printed "1 skipped (R8)" and no reason;
    the reason was only in report.md."""
    import snakelab.reproduce as reproduce

    note = "skipped: NEST (pip install nest-simulator) is not installed"

    def run(**kwargs):
        return {"results": {"R8": {"pass": None, "seconds": 0.1, "title": "LIF and R-STDP",
                                   "note": note, "summary": ""}}}

    monkeypatch.setattr(reproduce, "run_experiments", run)
    assert main(["reproduce", "--only", "R8", "--out", str(tmp_path), "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "R8   skipped" in out and note in out and "1 skipped (R8)" in out


@pytest.mark.parametrize("argv, command, near", [
    (["train", "tracking", "--stpes", "10"], "snakelab train", "--steps"),
    (["reproduce", "--qiuck"], "snakelab reproduce", "--quick"),
    (["course", "build", "--chek"], "snakelab course build", "--check"),
])
def test_a_misspelt_option_names_its_command_and_the_nearest_option(argv, command, near, capsys):
    """Found by a newcomer: argparse's error showed the top-level usage and named no command."""
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert f"usage: {command}" in err and f"{command}: error: unrecognized arguments" in err
    assert f"did you mean {near}" in err and "--help?" not in err


def test_dask_without_the_cluster_extra_says_so_before_any_progress_bar(tmp_path, capsys,
                                                                        monkeypatch):
    """Found by a newcomer: the bar was drawn, then the extra's message came."""
    import sys

    monkeypatch.setitem(sys.modules, "distributed", None)       # import distributed fails
    assert main(["reproduce", "--only", "R9", "--dask", "tcp://127.0.0.1:1",
                 "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert "the 'cluster' extra: pip install 'snakelab[cluster]'" in err and "0%" not in err
