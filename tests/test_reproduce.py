"""The main job: `snakelab reproduce` writes a report of the registered experiments."""

import json
import re
import subprocess
import sys

import pytest

from conftest import ROOT

from snakelab.cli import main
from snakelab.reproduce import registry

#: Results that pass today in quick mode (seed 0); R2 and R7a under the criteria of
#: docs/conventions.md#r2 and #r7a. A change that makes one of these fail is a regression.
PASSING_QUICK = ["R1", "R2", "R3", "R4", "R5", "R6", "R7a", "R7b", "R8", "R9", "R10", "R11", "R13"]
NEEDS_NEST = {"R8"}
TIMED = {"R5"}               # judged partly on wall-clock time: only its operation counts here
# The tests of the quick runs of R1–R11 (minutes of CPU) are marked slow; each result runs
# once per process, its tests in its own xdist group (pytest-xdist's loadgroup).


def test_registry_lists_the_gait_results_in_order():
    keys = list(registry())
    assert keys[:3] == ["R1", "R2", "R3"]
    for exp in registry().values():
        assert exp.title and exp.thesis and exp.criterion


@pytest.mark.slow
def test_reproduce_quick_only_r1_writes_results(tmp_path):
    out = tmp_path / "rep"
    proc = subprocess.run([sys.executable, "-m", "snakelab.cli", "reproduce", "--quick", "--only",
                           "R1", "--out", str(out), "--no-progress"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads((out / "results.json").read_text())
    assert set(doc) == {"snakelab_version", "quick", "seed", "versions", "lock", "results"}
    assert doc["quick"] is True and doc["seed"] == 0
    r1 = doc["results"]["R1"]
    for key in ("title", "thesis", "criterion", "measured", "pass", "figure", "seconds"):
        assert key in r1
    assert isinstance(r1["pass"], bool)
    assert (out / r1["figure"]).stat().st_size > 10_000
    m = r1["measured"]
    assert len(m["measured_radius_m"]) == len(m["theory_radius_m"]) == 6
    assert all(v > 0 for v in m["measured_radius_m"])
    report = (out / "report.md").read_text()
    assert "| [R1](#r1) radius control |" in report
    assert list(doc["results"]) == ["R1"]
    # the table carries a one-line summary, the section the full values
    assert len(r1["summary"]) < 200 and "max error" in r1["summary"]
    assert '<a id="r1"></a>' in report and "- measured_radius_m = " in report
    assert report.splitlines()[4].startswith("1 of 1 results pass")


#: One xdist group per result: the tests of one result share a worker and its one run, and
#: the results spread over the workers.
QUICK_KEYS = [pytest.param(k, marks=pytest.mark.xdist_group(f"quick-{k}")) for k in PASSING_QUICK]


@pytest.fixture
def quick_result(quick_run):
    """``quick_result(key)``: the result ``key`` of a quick run (seed 0), once per process
    (conftest's ``quick_run``); skips a result that needs NEST where NEST is not importable."""
    from snakelab.snn.nest_backend import nest_available

    def get(key: str) -> dict:
        if key in NEEDS_NEST and not nest_available():
            pytest.skip(f"{key} compares with NEST, which is not importable here "
                        f"(pip install nest-simulator)")
        return quick_run(key)[0]["results"][key]
    return get


@pytest.mark.slow
@pytest.mark.site_input
@pytest.mark.parametrize("key", QUICK_KEYS)
def test_results_that_pass_today_still_pass_in_quick_mode(quick_result, key):
    result = quick_result(key)
    if key in TIMED:
        # the verdict also compares wall-clock times of pure-Python steps, whose margin against
        # Kuramoto is a few per cent and flips on a loaded 2-core machine: tests assert only the
        # deterministic half (operation counts); the timing is benchmarks/bench_cpg.py's job
        ops = result["measured"]["op_ratio_to_gradient"]
        assert all(v > 1.0 for k, v in ops.items() if k != "gradient"), (
            f"{key}: the gradient CPG is no longer the cheapest in operations per step: {ops}")
        return
    assert result["pass"] is True, (f"{key} ({result['title']}) no longer passes its criterion "
                                    f"'{result['criterion']}': measured {result['measured']}")


def test_r2_reference_the_noslip_chain_regulates_the_head_yaw_to_0_28():
    import math

    from snakelab import gait
    from snakelab.reproduce.gait_experiments import R2_SETTINGS, noslip_head_yaw_amplitude

    base = gait.SlitheringParams(amplitude=math.radians(40.0))
    amps = [noslip_head_yaw_amplitude(base.with_(p_head=ph, p_tail=pt), 10.0, dt=0.02)
            for ph, pt in R2_SETTINGS]
    assert amps[0] > amps[1] > amps[2]
    assert math.degrees(amps[0]) == pytest.approx(58.2, abs=1.0)
    assert amps[2] / amps[0] == pytest.approx(0.28, abs=0.01)


@pytest.mark.slow
@pytest.mark.xdist_group("quick-R2")
def test_r2_reports_what_its_criterion_compares(quick_result):
    r2 = quick_result("R2")["measured"]
    assert r2["thesis_amplitude_deg"] == [60.0, 25.0, 10.0]
    assert all(abs(v - 1.0) <= 0.15 for v in r2["ratio_over_chain_ratio"])
    assert r2["friction_lateral_sweep"] == [1.5, 2.0, 2.5, 3.0]
    assert "10°" in quick_result("R2")["note"] and "friction_lateral" in quick_result("R2")["note"]


@pytest.mark.slow
@pytest.mark.xdist_group("quick-R7a")
def test_r7a_reports_what_its_criterion_compares(quick_result):
    r7a = quick_result("R7a")
    assert r7a["measured"]["start-up worst CPG"] < r7a["measured"]["start-up worst sinusoid"]
    for name in ("acceleration", "body shape", "steering"):
        assert r7a["measured"][f"{name} worst CPG"] < 1.5
    assert "friction limit" in r7a["note"]
    assert f"{r7a['measured']['start-up worst CPG']:.2f}" in r7a["note"]


def test_unknown_experiment_is_a_clear_error(tmp_path, capsys):
    assert main(["reproduce", "--only", "R99", "--out", str(tmp_path), "--no-progress"]) == 2
    assert "R99" in capsys.readouterr().err


def test_strict_exit_status(tmp_path, monkeypatch):
    import importlib

    from snakelab.reproduce.registry import Outcome

    reg_mod = importlib.import_module("snakelab.reproduce.registry")

    def fake(ctx):
        return Outcome({"x": 1.0}, passed=False)

    reg = reg_mod.registry()
    monkeypatch.setitem(reg_mod._REGISTRY, "R1", reg["R1"].__class__("R1", "t", "th", "c", fake))
    # --jobs 1: the fake is registered in this process only (the default runs in workers)
    args = ["reproduce", "--only", "R1", "--out", str(tmp_path), "--no-progress", "--jobs", "1"]
    assert main(args) == 0
    assert main(args + ["--strict"]) == 1


def test_version_command(capsys):
    assert main(["version"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["snakelab"] and out["pymunk"] != "not installed"


@pytest.mark.parametrize("bad", [["reproduce", "--seed", "x"]])
def test_cli_rejects_bad_arguments(bad):
    with pytest.raises(SystemExit):
        main(bad)


def test_report_table_rows_keep_their_columns_and_summary_line_names_failures():
    from snakelab.reproduce.runner import _report_md, summary_line

    results = {"R1": {"title": "a", "thesis": "x | y", "criterion": "|Θ − Θ̃| < 1", "measured": {"v": 1},
                      "pass": True, "figure": "", "seconds": 1.0, "note": "", "table": "",
                      "summary": "s"},
               "R2": {"title": "b", "thesis": "t", "criterion": "c", "measured": {}, "pass": False,
                      "figure": "", "seconds": 2.0, "note": "why", "table": "",
                      "summary": "ratio 0.28 vs 0.17"}}
    md = _report_md({"snakelab_version": "0", "quick": True, "seed": 0}, results)
    rows = [ln for ln in md.splitlines() if ln.startswith("| [R")]
    assert len(rows) == 2
    # escaped pipes do not add columns
    assert all(len(ln.replace("\\|", "").split("|")) == 8 for ln in rows)
    assert summary_line(results) == "1 of 2 results pass; failed: R2 (ratio 0.28 vs 0.17)"


@pytest.mark.slow
@pytest.mark.parametrize("key", QUICK_KEYS)
def test_every_experiment_gives_a_short_summary(quick_result, key):
    r = quick_result(key)
    if r["pass"] is not None:
        assert r["summary"] and len(r["summary"]) <= 300, (key, r["summary"])


@pytest.mark.slow
@pytest.mark.site_input
@pytest.mark.run_first                  # R12's quick run: the longest test (30 laps)
@pytest.mark.xdist_group("quick-R12")
def test_r12_quick_reports_every_height_its_variants_and_why_it_fails(quick_result):
    """R12 (which does not pass yet) runs in quick mode and reports what the criterion needs:
    a row per wall height for the shipped network, the baselines and the named variants; its
    note says which heights fail. Its run also feeds the course website's report."""
    r12 = quick_result("R12")
    rows = r12["measured"]["rows_per_seed"][0]
    assert len(rows) == 6
    assert {"hand-wired", "untrained"} <= set(r12["measured"]["baselines"])
    assert any("plain walls" in k for k in r12["measured"]["variants"])
    assert r12["pass"] in (True, False) and r12["figure"] == "R12.png"
    if r12["pass"] is False:
        assert "fail" in r12["summary"].lower() or "laps" in r12["summary"]


# -- the README's quick-run summaries, exact on the locked install ------------------------------
def readme_summaries() -> dict[str, str]:
    """The README's table of the quick run's summaries on the locked install: key -> summary."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    block = text.split("<!-- quick-summaries")[1].split("<!-- /quick-summaries -->")[0]
    rows = {}
    for line in block.splitlines():
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", line)[1:-1]]
        if len(cells) == 2 and re.fullmatch(r"R\d+\w?", cells[0]):
            rows[cells[0]] = cells[1].replace("\\|", "|")
    return rows


#: every result but R5, whose summary holds wall-clock times
SUMMARY_KEYS = [pytest.param(k, marks=pytest.mark.xdist_group(f"quick-{k}"))
                for k in [*PASSING_QUICK, "R12"] if k not in TIMED]


def test_the_readme_lists_a_summary_for_every_result_but_the_timed_one():
    assert list(readme_summaries()) == [k for k in registry() if k not in TIMED]


@pytest.mark.slow
@pytest.mark.parametrize("key", SUMMARY_KEYS)
def test_on_the_locked_install_the_quick_run_prints_the_readmes_summary(quick_result, key):
    from snakelab._versions import lock_differences

    differ = lock_differences()
    if differ is None:
        pytest.skip("no requirements/lock.txt next to this snakelab (an installed wheel)")
    if differ:
        pytest.skip("not the locked install (the README's numbers are the lock's): "
                    + ", ".join(f"{n} {a} locked, {b} here" for n, (a, b) in sorted(differ.items())))
    assert quick_result(key)["summary"] == readme_summaries()[key], (
        f"{key}'s quick run no longer prints the README's summary on the locked install: "
        "a change moved its numbers (update the README's table, and its row above, if meant)")
