"""Runs registered experiments headless and writes the report (PNG, ``report.md``, ``results.json``).

Each run (one result for one seed) is a task for joblib: in this process (``jobs=1``), in worker
processes (``jobs=J``), or on a Dask cluster (``dask=ADDRESS``, joblib's ``dask`` backend). A
run returns plain data and its figure as PNG bytes, which this process writes, so the numbers and
the files do not depend on where a run ran. Over several seeds (``seeds=N``) a result with a
random part is met when at least ⌈0.8 N⌉ seeds meet its criterion, and its numeric measured
values are reported as mean ± sd (ddof 0, as R10 and R11 do over their own seeds).
"""

from __future__ import annotations

import io
import json
import math
import threading
import time
from dataclasses import replace
from pathlib import Path
from typing import Iterable

import numpy as np

from snakelab import __version__
from snakelab import _validate as check
from snakelab._parallel import check_jobs, parallel_map, require_cluster_extra
from snakelab._versions import lock_status, versions
from snakelab.reproduce.registry import Context, Outcome, part_key, registry, seeds_needed

#: Held while an experiment runs in a process: pyplot's state is global per process.
_PYPLOT_LOCK = threading.Lock()


def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return v if math.isfinite(v) else str(v)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def _fmt_value(v) -> str:
    if isinstance(v, (bool, np.bool_)):
        return str(bool(v))
    if isinstance(v, (float, np.floating)):
        return f"{v:.4g}"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {_fmt_value(x)}" for k, x in v.items()) + "}"
    if isinstance(v, (list, tuple, np.ndarray)):
        items = list(np.asarray(v, dtype=object).ravel())
        if len(items) > 6:
            return f"{len(items)} values (see results.json)"
        return "[" + ", ".join(_fmt_value(x) for x in items) + "]"
    return str(v)


def _fmt_measured(measured: dict) -> str:
    return "; ".join(f"{k} = {_fmt_value(v)}" for k, v in measured.items())


def _run_one(key: str, ctx: Context, figure: bool) -> dict:
    """Run one experiment for one context, in whichever process or thread joblib chose.

    The figure is rendered here to PNG bytes (``figure`` True) and closed, so nothing but plain
    data crosses back to the parent, and a remote Dask worker needs no access to ``out_dir``.
    """
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    with _PYPLOT_LOCK:                       # pyplot is not thread-safe (threaded Dask workers)
        exp = registry()[key]
        t0 = time.perf_counter()
        outcome: Outcome = exp.run(ctx)
        seconds = time.perf_counter() - t0
        png = None
        if outcome.figure is not None:
            if figure:
                buf = io.BytesIO()
                outcome.figure.savefig(buf, format="png", dpi=110, bbox_inches="tight")
                png = buf.getvalue()
            plt.close(outcome.figure)
    measured = _jsonable(outcome.measured)
    return {"measured": measured, "pass": outcome.passed, "png": png,
            "seconds": seconds, "note": outcome.note, "table": outcome.table,
            "summary": outcome.summary or _short(_fmt_measured(measured))}


def _run_part(fn, args: tuple) -> dict:
    """One piece of an experiment's work (its ``parts``): ``fn(*args)`` and the seconds it took."""
    t0 = time.perf_counter()
    value = fn(*args)
    return {"value": value, "seconds": time.perf_counter() - t0}


def _run_task(kind: str, *payload):
    """A task of :func:`_parallel_map`: ``("part", fn, args)`` or ``("run", key, ctx, figure)``."""
    return _run_part(*payload) if kind == "part" else _run_one(*payload)


def part_label(fn, args: tuple) -> str:
    """A part's name for the progress bar: ``fn(args)`` (without the leading underscores of a
    private function's name) with numbers to 4 significant digits
    (numpy scalars as plain numbers), arrays by their shape, other objects by their type."""
    def short(v) -> str:
        if isinstance(v, (bool, np.bool_)):
            return str(bool(v))
        if isinstance(v, (int, np.integer)):
            return str(int(v))
        if isinstance(v, (float, np.floating)):
            return f"{float(v):.4g}"
        if isinstance(v, (tuple, list)):
            return "(" + ", ".join(short(x) for x in v) + ")"
        if isinstance(v, np.ndarray):
            return f"array{v.shape}"
        if isinstance(v, str) and len(v) <= 20:
            return repr(v)
        return type(v).__name__
    name = getattr(fn, "__name__", type(fn).__name__).lstrip("_") or "part"
    return f"{name}({', '.join(short(a) for a in args)})"


def _parallel_map(tasks: list, jobs: int, dask: str | None, bar) -> list:
    """``_run_task`` over ``tasks`` through joblib: ``jobs`` processes, or a Dask cluster
    (:func:`snakelab._parallel.parallel_map`)."""
    def advance(task, item) -> None:
        if bar is not None:
            label = (f"{task[1]} seed {task[2].seed}" if task[0] == "run" else
                     "part " + part_label(task[1], task[2]))
            bar.set_postfix_str(label[:60])
            bar.update(1)

    return parallel_map(_run_task, tasks, jobs=jobs, dask=dask, on_result=advance)


def _run_all(tasks: list[tuple[str, Context, bool]], reg: dict, jobs: int, dask: str | None,
             progress: bool) -> list[dict]:
    """Every task's run, in the order of ``tasks``.

    Two rounds through joblib: first every part of the experiments that list ``parts``
    (R10–R13's trainings and evaluations), together with the experiments that run as one
    piece; then the experiments with parts, each given its parts' values
    (:meth:`Context.part`). Each part is the same call wherever it runs, so the numbers do not
    depend on ``jobs``; a result's seconds add its parts' seconds.
    """
    staged = [i for i, (key, _, _) in enumerate(tasks) if reg[key].parts is not None]
    plain = [i for i in range(len(tasks)) if i not in set(staged)]
    calls: dict[tuple, tuple] = {}               # part key -> (fn, args), in the listed order
    keys_of: dict[int, list[tuple]] = {}
    for i in staged:
        key, ctx, _ = tasks[i]
        keys_of[i] = []
        for fn, args in reg[key].parts(ctx):
            k = part_key(fn, tuple(args))
            calls.setdefault(k, (fn, tuple(args)))
            keys_of[i].append(k)
    # the longest pieces first, the small ones fill the workers at the end: each experiment's
    # first part (its training: experiments list their longest part first), then the
    # experiments that run as one piece, then the other parts
    heads = list(dict.fromkeys(keys_of[i][0] for i in staged if keys_of[i]))
    rest = [k for k in calls if k not in set(heads)]
    first = ([("part", *calls[k]) for k in heads] + [("run", *tasks[i]) for i in plain]
             + [("part", *calls[k]) for k in rest])
    if dask is not None:                        # the extra's message before any bar is drawn
        require_cluster_extra()
    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=len(first) + len(staged), desc="reproduce", unit="run")
    try:
        out1 = _parallel_map(first, jobs, dask, bar)
        n_heads = len(heads)
        done = dict(zip(heads + rest, out1[:n_heads] + out1[n_heads + len(plain):]))
        second = []
        for i in staged:
            key, ctx, figure = tasks[i]
            values = {k: done[k]["value"] for k in keys_of[i]}
            second.append(("run", key, replace(ctx, done=values), figure))
        out2 = _parallel_map(second, jobs, dask, bar) if second else []
    finally:
        if bar is not None:
            bar.close()
    runs: list[dict] = [{} for _ in tasks]
    for i, run in zip(plain, out1[n_heads:n_heads + len(plain)]):
        runs[i] = run
    for i, run in zip(staged, out2):
        run["seconds"] += sum(done[k]["seconds"] for k in dict.fromkeys(keys_of[i]))
        runs[i] = run
    return runs


def file_in_the_way(folder: Path) -> Path | None:
    """The file that keeps ``folder`` from being a folder (itself, or the first existing
    parent that is a file), else ``None``."""
    blocked = next((q for q in (folder, *folder.parents) if q.exists()), None)
    return None if blocked is None or blocked.is_dir() else blocked


def run_experiments(only: Iterable[str] | None = None, quick: bool = False,
                    out_dir: str | Path = "report", seed: int = 0,
                    progress: bool = True, seeds: int | None = None, jobs: int = 1,
                    dask: str | None = None) -> dict:
    """Run experiments and write the report.

    Args:
        only: keys to run (e.g. ``["R1", "R3"]``); all when None.
        quick: the smaller sweeps.
        out_dir: output folder (created).
        seed: the run's seed.
        progress: show a tqdm progress bar.
        seeds: run every result with a random part over the seeds ``seed`` … ``seed + seeds − 1``
            and report mean ± sd and how many met the criterion (met: in ≥ ⌈0.8 seeds⌉ of them);
            results without one run once; R10–R13, which loop over seeds themselves, take
            this as their number of seeds. None: one seed each (R10–R13: their own count).
        jobs: worker processes (joblib; -1: one per core). 1 runs everything in this process.
        dask: address of a Dask scheduler (``tcp://host:8786``): run through joblib's Dask
            backend instead of local processes (needs the ``cluster`` extra).

    Returns:
        The dictionary written to ``results.json``.

    Raises:
        ValueError: an unknown or repeated key in ``only``, an ``only`` without keys,
            ``seeds`` < 1, ``jobs`` = 0 or below −1, an ``out_dir`` that is (or lies in) a
            file.
        TypeError: ``only`` a string instead of a list of keys.
    """
    if seeds is not None and (isinstance(seeds, (bool, np.bool_))
                              or not isinstance(seeds, (int, np.integer)) or seeds < 1):
        raise ValueError(f"seeds must be a whole number ≥ 1 or None, got {seeds!r}")
    seeds = None if seeds is None else int(seeds)
    jobs = check_jobs(jobs)
    seed = check.integer("seed", seed, lo=0)       # 1.9 ran as seed 1, −1 failed deep in numpy
    reg = registry()
    if isinstance(only, str):
        raise TypeError(f"only must be a list of keys, e.g. ['R1', 'R3'], got the string {only!r}")
    if only is not None and not all(isinstance(k, str) for k in only):
        raise TypeError(f"only must be a list of keys (strings), got {list(only)!r}")
    keys = list(reg) if only is None else [k.strip() for k in only if k.strip()]
    if only is not None and not keys:
        raise ValueError(f"only must name at least one experiment of {sorted(reg)}, got "
                         f"{list(only)!r} (None runs them all)")
    unknown = [k for k in keys if k not in reg]
    if unknown:
        near = {k: next((n for n in reg if n.lower() == k.lower()), None) for k in unknown}
        hint = "".join(f" ({k}: did you mean {n}?)" for k, n in near.items() if n)
        raise ValueError(f"only must name registered experiments, {', '.join(reg)}; got unknown "
                         f"{', '.join(unknown)}{hint}")
    twice = sorted({k for k in keys if keys.count(k) > 1})
    if twice:
        raise ValueError(f"only must name each experiment once, got {twice} more than once "
                         f"(in {keys})")
    out = Path(out_dir)
    blocked = file_in_the_way(out)
    if blocked is not None:
        raise ValueError(f"out_dir must be a folder, got {str(out)!r}"
                         + ("" if blocked == out else f" (inside the file {str(blocked)!r})"))
    out.mkdir(parents=True, exist_ok=True)
    ctx = Context(quick=quick, seed=int(seed), out_dir=out)
    n = 1 if seeds is None else seeds
    tasks: list[tuple[str, Context, bool]] = []
    for key in keys:
        exp = reg[key]
        if exp.own_seeds:
            tasks.append((key, replace(ctx, n_seeds=seeds), True))
        elif exp.random:
            tasks += [(key, replace(ctx, seed=ctx.seed + k), k == 0) for k in range(n)]
        else:
            tasks.append((key, ctx, True))
    runs = _run_all(tasks, reg, jobs, dask, progress)
    by_key: dict[str, list[dict]] = {key: [] for key in keys}
    for (key, _, _), run in zip(tasks, runs):
        by_key[key].append(run)
    results: dict[str, dict] = {}
    for key in keys:
        exp, key_runs = reg[key], by_key[key]
        first = key_runs[0]
        fig_name = ""
        if first["png"] is not None:
            fig_name = f"{key}.png"
            (out / fig_name).write_bytes(first["png"])
        results[key] = {
            "title": exp.title,
            "thesis": exp.thesis,
            "criterion": exp.criterion,
            "measured": first["measured"],
            "pass": first["pass"],
            "figure": fig_name,
            "seconds": round(sum(r["seconds"] for r in key_runs), 3),
            "note": first["note"],
            "table": first["table"],
            "summary": first["summary"],
        }
        if seeds is not None:
            results[key].update(_over_seeds(exp, ctx.seed, seeds, key_runs))
    doc = {"snakelab_version": __version__, "quick": bool(quick), "seed": int(seed),
           "versions": versions(), "lock": lock_status(), "results": results}
    if seeds is not None:
        doc["seeds"] = seeds
    write_report(doc, out)
    return doc


def write_report(doc: dict, out_dir: str | Path) -> None:
    """Write ``results.json`` and ``report.md`` of a run's document into ``out_dir``.

    The figures named in ``doc["results"][key]["figure"]`` must already be in ``out_dir``. The
    course website uses this to join the results of two runs (the test suite's and its own).

    Args:
        doc: a document as :func:`run_experiments` returns it.
        out_dir: the report folder (created).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "results.json").write_text(json.dumps(doc, indent=2, ensure_ascii=False) + "\n")
    (out / "report.md").write_text(_report_md(doc, doc["results"]), encoding="utf-8")


def _leaves(value, prefix: str = ""):
    """(name, value) of every leaf of nested dicts, names joined by " / "."""
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _leaves(v, f"{prefix} / {k}" if prefix else str(k))
    else:
        yield prefix, value


def _numeric(value) -> bool:
    if isinstance(value, bool):
        return False
    if isinstance(value, (int, float)):
        return True
    return (isinstance(value, list) and len(value) > 0
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value))


def seed_statistics(measured_per_seed: list[dict]) -> dict[str, dict]:
    """Mean and sd (over seeds, ddof 0) of every numeric measured value.

    Args:
        measured_per_seed: the ``measured`` dictionary of each seed (as in ``results.json``).

    Returns:
        ``{name: {"mean": m, "sd": s}}`` for each leaf (nested names joined by " / ") that is a
        number, or a list of numbers of one length, in every seed; element-wise for lists.
    """
    per_name: dict[str, list] = {}
    for measured in measured_per_seed:
        for name, value in _leaves(measured):
            per_name.setdefault(name, []).append(value)
    stats = {}
    for name, values in per_name.items():
        if len(values) != len(measured_per_seed) or not all(_numeric(v) for v in values):
            continue
        if len({len(v) if isinstance(v, list) else -1 for v in values}) != 1:
            continue
        arr = np.asarray(values, dtype=float)
        mean, sd = arr.mean(axis=0), arr.std(axis=0)
        stats[name] = {"mean": _jsonable(mean), "sd": _jsonable(sd)}
    return stats


def _fmt_mean_sd(stat: dict) -> str:
    m, s = stat["mean"], stat["sd"]
    if isinstance(m, list):
        return "[" + ", ".join(f"{a:.4g} ± {b:.4g}" for a, b in zip(m, s)) + "]"
    return f"{m:.4g} ± {s:.4g}"


def _over_seeds(exp, seed0: int, n: int, runs: list[dict]) -> dict:
    """The fields a ``--seeds`` run adds to a result (and, over several seeds, replaces)."""
    if exp.own_seeds:
        return {"random": True, "seeds_mode": "own", "seeds": [seed0 + k for k in range(n)]}
    if not exp.random or n == 1:
        return {"random": exp.random, "seeds_mode": "per seed" if exp.random else "once",
                "seeds": [seed0] if exp.random else []}
    passes = [r["pass"] for r in runs]
    met = sum(p is True for p in passes)
    need = seeds_needed(n)
    stats = seed_statistics([r["measured"] for r in runs])
    scalars = "; ".join(f"{k} {_fmt_mean_sd(v)}" for k, v in stats.items()
                        if not isinstance(v["mean"], list))
    if all(p is None for p in passes):
        verdict = None
    else:
        verdict = met >= need
    return {"random": True, "seeds_mode": "per seed", "seeds": [seed0 + k for k in range(n)],
            "pass": verdict, "seeds_met": met, "seeds_needed": need,
            "pass_per_seed": passes, "measured_mean_sd": stats,
            "measured_per_seed": [r["measured"] for r in runs],
            "summary": f"{met} of {n} seeds meet the criterion"
                       + (f"; {_short(scalars, 140)}" if scalars else "")}


def _short(text: str, limit: int = 160) -> str:
    """The first ``limit`` characters of ``text``, cut at a separator, with an ellipsis."""
    if len(text) <= limit:
        return text
    cut = text.rfind("; ", 0, limit)
    return text[:cut if cut > 0 else limit] + " …"


def summary_line(results: dict) -> str:
    """One line: how many results passed, and which failed with their one-line summary."""
    n = len(results)
    passed = [k for k, r in results.items() if r["pass"] is True]
    failed = [k for k, r in results.items() if r["pass"] is False]
    skipped = [k for k, r in results.items() if r["pass"] is None]
    line = f"{len(passed)} of {n} results pass"
    if skipped:
        line += f", {len(skipped)} skipped ({', '.join(skipped)})"
    if failed:
        line += "; failed: " + "; ".join(f"{k} ({results[k]['summary']})" for k in failed)
    return line


def _report_md(doc: dict, results: dict) -> str:
    lines = [
        "# snakelab reproduce",
        "",
        f"snakelab {doc['snakelab_version']} · {'quick' if doc['quick'] else 'full'} run · seed {doc['seed']}"
        + (f" · {doc['seeds']} seeds" if "seeds" in doc else "")
        + (f" · {install_line(doc['versions'], doc['lock'])}" if "versions" in doc else ""),
        "",
        summary_line(results),
        "",
    ]
    if "seeds" in doc:
        n = doc["seeds"]
        lines += [
            f"Over seeds: every result with a random part (initial states, Poisson input, "
            f"training) ran for the seeds {doc['seed']} … {doc['seed'] + n - 1}; it is met when "
            f"at least ⌈0.8 · {n}⌉ = {seeds_needed(n)} of them meet the criterion, and its "
            f"numbers are shown as mean ± sd (over seeds, ddof 0). Results without a random part "
            f"ran once. R10–R13 loop over seeds themselves: --seeds sets their number of "
            f"seeds (instead of 1 in a quick run, 5 in a full run). The figure, note and table "
            f"of a result are those of its first seed.",
            "",
        ]
    lines += [
        "| result | thesis | snakelab | criterion | verdict | seconds, parts added |",
        "|---|---|---|---|---|---|",
    ]
    for key, r in results.items():
        verdict = {True: "pass", False: "**FAIL**", None: "skipped"}[r["pass"]]
        cells = [f"[{key}](#{key.lower()}) {r['title']}", r["thesis"], r["summary"],
                 r["criterion"], verdict, f"{r['seconds']:.1f}"]
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    lines += ["", "(The last column adds the seconds of a result's parts, its trainings and "
              "evaluations; with more than one worker they run side by side, so it can exceed "
              "the run's wall time.)", ""]
    for key, r in results.items():
        lines += [f'<a id="{key.lower()}"></a>', f"## {key} {r['title']}", ""]
        verdict = {True: "passes", False: "fails", None: "was skipped"}[r["pass"]]
        lines.append(f"**{key} {verdict}.** Criterion: {r['criterion']}")
        if "seeds_mode" in r:
            lines += ["", _seeds_sentence(r)]
        if r["note"]:
            lines += ["", r["note"]]
        if r.get("table"):
            lines += ["", r["table"].rstrip("\n")]
        if r["figure"]:
            lines += ["", f"![{key}]({r['figure']})"]
        if r["measured"]:
            lines += ["", "<details><summary>all measured values</summary>", ""]
            lines += [f"- {k} = {_fmt_value(v)}" for k, v in r["measured"].items()]
            lines += ["", "</details>"]
        if r.get("measured_mean_sd"):
            lines += ["", "<details><summary>mean ± sd over the seeds</summary>", ""]
            lines += [f"- {k} = {_fmt_mean_sd(v)}" for k, v in r["measured_mean_sd"].items()]
            lines += ["", "</details>"]
        lines.append("")
    return "\n".join(lines) + "\n"


def install_line(vers: dict, lock: str = "") -> str:
    """The report header's words on the install: Python and the packages that move numbers."""
    names = {"numpy": "numpy", "numba": "numba", "pymunk": "pymunk", "mujoco": "MuJoCo",
             "nest-simulator": "NEST"}
    parts = [f"Python {vers['python']}"] + [f"{label} {vers[k]}" for k, label in names.items()
                                             if k in vers]
    return ", ".join(parts) + (f" · {lock}" if lock else "")


def _seeds_sentence(r: dict) -> str:
    """How a result ran over the seeds of a ``--seeds`` run, in one sentence."""
    if r["seeds_mode"] == "once":
        return "No random part: it ran once (every seed gives the same numbers)."
    if r["seeds_mode"] == "own":
        s = r["seeds"]
        if len(s) == 1:
            return f"It loops over its seeds itself: seed {s[0]} only (--seeds 1)."
        return (f"It loops over its seeds itself: seeds {s[0]} … {s[-1]} ({len(s)}, set by "
                f"--seeds), met when at least ⌈0.8 · {len(s)}⌉ = {seeds_needed(len(s))} of them "
                f"meet the criterion.")
    if len(r["seeds"]) == 1:
        return f"Random part: seed {r['seeds'][0]} only."
    verdicts = ", ".join(f"seed {s}: " + {True: "met", False: "not met", None: "skipped"}[p]
                         for s, p in zip(r["seeds"], r["pass_per_seed"]))
    return (f"Random part: {r['seeds_met']} of {len(r['seeds'])} seeds meet the criterion "
            f"({r['seeds_needed']} needed; {verdicts}). The measured values, note, table and "
            f"figure below are those of seed {r['seeds'][0]}; mean ± sd over the seeds follow them.")
