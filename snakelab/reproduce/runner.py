"""Runs registered experiments headless and writes the report (PNG, ``report.md``, ``results.json``)."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Iterable

import numpy as np

from snakelab import __version__
from snakelab.reproduce.registry import Context, Outcome, registry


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


def run_experiments(only: Iterable[str] | None = None, quick: bool = False,
                    out_dir: str | Path = "report", seed: int = 0,
                    progress: bool = True) -> dict:
    """Run experiments and write the report.

    Args:
        only: keys to run (e.g. ``["R1", "R3"]``); all when None.
        quick: the smaller sweeps.
        out_dir: output folder (created).
        seed: the run's seed.
        progress: show a tqdm progress bar.

    Returns:
        The dictionary written to ``results.json``.

    Raises:
        ValueError: an unknown key in ``only``.
    """
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    reg = registry()
    keys = list(reg) if only is None else [k.strip() for k in only if k.strip()]
    unknown = [k for k in keys if k not in reg]
    if unknown:
        raise ValueError(f"only must name registered experiments {sorted(reg)}, got unknown {unknown}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    ctx = Context(quick=quick, seed=int(seed), out_dir=out)
    results: dict[str, dict] = {}
    iterator = keys
    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(keys, desc="reproduce", unit="exp")
        iterator = bar
    for key in iterator:
        exp = reg[key]
        if bar is not None:
            bar.set_postfix_str(key)
        t0 = time.perf_counter()
        outcome: Outcome = exp.run(ctx)
        seconds = time.perf_counter() - t0
        fig_name = ""
        if outcome.figure is not None:
            fig_name = f"{key}.png"
            outcome.figure.savefig(out / fig_name, dpi=110, bbox_inches="tight")
            plt.close(outcome.figure)
        results[key] = {
            "title": exp.title,
            "thesis": exp.thesis,
            "criterion": exp.criterion,
            "measured": _jsonable(outcome.measured),
            "pass": outcome.passed,
            "figure": fig_name,
            "seconds": round(seconds, 3),
            "note": outcome.note,
            "table": outcome.table,
            "summary": outcome.summary or _short(_fmt_measured(_jsonable(outcome.measured))),
        }
    doc = {"snakelab_version": __version__, "quick": bool(quick), "seed": int(seed), "results": results}
    (out / "results.json").write_text(json.dumps(doc, indent=2, ensure_ascii=False) + "\n")
    (out / "report.md").write_text(_report_md(doc, results), encoding="utf-8")
    return doc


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
        f"snakelab {doc['snakelab_version']} · {'quick' if doc['quick'] else 'full'} run · seed {doc['seed']}",
        "",
        summary_line(results),
        "",
        "| result | thesis | snakelab | criterion | verdict | seconds |",
        "|---|---|---|---|---|---|",
    ]
    for key, r in results.items():
        verdict = {True: "pass", False: "**FAIL**", None: "skipped"}[r["pass"]]
        cells = [f"[{key}](#{key.lower()}) {r['title']}", r["thesis"], r["summary"],
                 r["criterion"], verdict, f"{r['seconds']:.1f}"]
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    lines.append("")
    for key, r in results.items():
        lines += [f'<a id="{key.lower()}"></a>', f"## {key} {r['title']}", ""]
        verdict = {True: "passes", False: "fails", None: "was skipped"}[r["pass"]]
        lines.append(f"**{key} {verdict}.** Criterion: {r['criterion']}")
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
        lines.append("")
    return "\n".join(lines) + "\n"
