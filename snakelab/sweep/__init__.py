"""``snakelab sweep``: parameter sweeps of the training tasks over seeds (thesis ch. 6).

One run trains a task's network with one parameter changed, for a budget of control steps, and
evaluates it with the task's own evaluation; a sweep runs every (value, seed) pair and collects
the task's headline metrics in one table (CSV, JSON) and one figure (PNG): each metric against
each parameter value, the seeds' mean ± sd and every seed's own value.

The built-in tasks:

- ``tracking`` (§6.3): :func:`~snakelab.tasks.tracking.train_tracking`, then
  :func:`~snakelab.tasks.tracking.evaluate_tracking` along both sides (s = ±1) of the training
  sine: the mean |d| and whether the target was kept on both (§6.3.5, Fig. 6.10);
- ``avoidance`` (§6.4): :func:`~snakelab.tasks.avoidance.train_avoidance`, then
  :func:`~snakelab.tasks.avoidance.evaluate_avoidance` in the two rooms (Fig. 6.14): the mean
  heading error, the collisions, whether the target was kept (§6.4.6, Fig. 6.18);
- ``wall-following`` (§6.5): :func:`~snakelab.tasks.wall_following.train_wall_following`,
  then :func:`~snakelab.tasks.wall_following.evaluate_wall_following`, one lap of the maze: the
  error (mean |d|), whether the lap was finished, the lap progress (Table 6.1).

Every task of the registry (:mod:`snakelab.tasks.registry`) that has a sweep
(:attr:`~snakelab.tasks.registry.TaskEntry.sweep`, a
:class:`~snakelab.tasks.registry.SweepSpec`) can be swept; this app runs the pairs and writes
the table and the figure. The parameters each task takes (:func:`sweep_parameters`) are the
real fields of its classes —
the task's parameters (:class:`~snakelab.tasks.tracking.TrackingParams`, …), the R-STDP
synapses (:class:`~snakelab.snn.RSTDPParams`: λ = ``reward_factor``, the weight bounds
``W_min``/``W_max``, τ_c, τ_n, A₊, A₋) and the input encoder (the maximum rate) — with their
defaults read from the code, so a run at the defaults is the task's plain training:
``sweep_run("tracking", defaults, seed, steps)`` trains exactly as ``train_tracking(steps,
seed)`` does. Tracking builds every network through ``train_tracking(stdp=...)``. The
training functions of avoidance and wall following take no synapse parameters: a run whose
synapse values (avoidance: or input-neuron values) differ from the defaults trains a network of
its own, built as the default one is, from a random stream spawned from the seed (its start
weights and Poisson inputs are then not those of the default run of the same seed).

Every run depends only on (task, parameter values, seed, steps, evaluation steps): the same
arguments give the same numbers in this process, in J worker processes or on a Dask cluster
(:func:`snakelab._parallel.parallel_map`). Runs with identical arguments (the default value of
two swept parameters) run once.

Units: SI, rad, Hz, pA, ms (the synapses' time constants, as in :mod:`snakelab.snn`).
"""

from __future__ import annotations

import csv
import io
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from snakelab import _validate as check
from snakelab.tasks import registry
from snakelab.tasks.registry import SweepParameter, SweepSpec

__all__ = ["SweepParameter", "SweepResult", "SweepTask", "parse_param", "plot_sweep",
           "run_sweep", "sweep_parameters", "sweep_run", "sweep_task", "sweep_tasks"]


def sweep_tasks() -> tuple[str, ...]:
    """The names of the registered tasks that can be swept."""
    return tuple(e.name for e in registry.entries() if e.sweep is not None)


@dataclass(frozen=True)
class SweepTask:
    """A task as a sweep sees it: its registry name and section, and its
    :class:`~snakelab.tasks.registry.SweepSpec` (whose fields it shows as its own:
    ``parameters``, ``metrics``, ``headline``, ``steps``, ``run`` …)."""

    name: str
    section: str
    spec: SweepSpec

    def __getattr__(self, attribute):
        return getattr(self.spec, attribute)

    def defaults(self) -> dict[str, float]:
        """Every parameter at its default."""
        return self.spec.defaults()

    def resolve(self, name: str) -> str:
        """The parameter's name for ``name`` (or an alias)."""
        return self.spec.resolve(name, self.name)

    def configure(self, values: dict[str, float]) -> dict[str, float]:
        """The defaults with ``values`` applied and checked (:meth:`SweepSpec.configure`)."""
        return self.spec.configure(values, self.name)


def sweep_task(name: str) -> SweepTask:
    """The :class:`SweepTask` of the registered task ``name``.

    Raises:
        ValueError: an unknown task, or one without a sweep (the message lists the valid ones).
    """
    valid = sweep_tasks()
    if name not in valid:
        raise ValueError(f"task must be one of {', '.join(valid)}, got {name!r}")
    entry = registry.get(name)
    return SweepTask(entry.name, entry.section, entry.resolve("sweep")())


def sweep_parameters(task: str) -> dict[str, SweepParameter]:
    """Name -> :class:`SweepParameter` of every parameter ``task`` can sweep."""
    return dict(sweep_task(task).parameters)


def sweep_run(task: str, values: dict, seed: int, steps: int,
              eval_steps: int | None = None) -> dict:
    """One run: train ``task`` with ``values`` for ``steps`` control steps, then evaluate.

    Args:
        task: a registered task with a sweep (:func:`sweep_tasks`).
        values: parameter name -> value (the others at their defaults).
        seed: seed of the training and the evaluation (≥ 0).
        steps: training budget, control steps (≥ 1).
        eval_steps: evaluation length in control steps (``None``: the task's own): tracking, the
            run along each side of the training sine (default 2,400 = 120 s); avoidance, the
            target's path in the two rooms cut after this many steps (the run goes on for the
            5 s tail); wall following, the lap's step limit (default 15,000).

    Returns:
        ``{"metrics": {name: value}, "seconds": wall-clock s}``.
    """
    spec = sweep_task(task)
    full = spec.configure(values)
    seed = check.integer("seed", seed, lo=0)
    steps = check.integer("steps", steps, lo=1)
    if eval_steps is not None:
        eval_steps = check.integer("eval_steps", eval_steps, lo=1)
    t0 = time.perf_counter()
    metrics = spec.run(full, seed, steps, eval_steps)
    return {"metrics": metrics, "seconds": time.perf_counter() - t0}


def parse_param(text: str, task: str) -> tuple[str, list]:
    """``"NAME=V1,V2,..."`` -> (parameter name, checked values).

    Raises:
        ValueError: no ``=``, an unknown name (the message lists the valid ones), a value that
            is not a number or out of the parameter's range, or a value given twice.
    """
    if not isinstance(text, str) or "=" not in text:
        raise ValueError(f"a parameter must be given as NAME=V1,V2,..., got {text!r}")
    spec = sweep_task(task)
    name, _, rest = text.partition("=")
    key = spec.resolve(name)
    values = []
    for item in rest.split(","):
        item = item.strip()
        try:
            number = float(item)
        except ValueError:
            raise ValueError(f"{key}: {item!r} is not a number (give NAME=V1,V2,...)") from None
        values.append(spec.parameters[key].check(number))
    if len(set(values)) < len(values):          # as run_sweep refuses it (the docstring's word)
        raise ValueError(f"{key}: a value is given twice in {values}")
    return key, values


# --------------------------------------------------------------------------------------------
# the sweep
# --------------------------------------------------------------------------------------------
def _jsonable(value):
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return v if math.isfinite(v) else None
    return value


@dataclass
class SweepResult:
    """The outcome of :func:`run_sweep`.

    Attributes:
        task: the task's name.
        parameters: swept name -> its values, in the order given.
        defaults: every parameter's default.
        seeds: the seeds.
        steps, eval_steps: training budget and evaluation length (control steps; ``None``:
            the task's own evaluation length).
        rows: one per (parameter, value, seed): ``parameter``, ``value``, ``seed`` and the
            metrics.
        run_seconds: wall-clock s of each row's run (rows with identical runs share one).
        seconds: wall-clock s of the whole sweep.
        runs: how many runs it took (rows at the defaults of two parameters share one).
    """

    task: str
    parameters: dict[str, list]
    defaults: dict[str, float]
    seeds: list[int]
    steps: int
    eval_steps: int | None
    rows: list[dict]
    run_seconds: list[float]
    seconds: float
    runs: int = 0

    @property
    def metrics(self) -> list[str]:
        """The names of the metrics a run of this task returns, in the task's order."""
        return list(sweep_task(self.task).metrics)

    def summary(self) -> list[dict]:
        """Per (parameter, value): the metrics' mean and sd over the seeds (ddof 0; a yes/no
        metric as the fraction of seeds); a metric some seed has no value for (``None``)
        has a mean over the others and ``n`` says how many."""
        out = []
        for name, values in self.parameters.items():
            for value in values:
                rows = [r for r in self.rows if r["parameter"] == name and r["value"] == value]
                stats = {}
                for m in self.metrics:
                    xs = np.array([float(r[m]) for r in rows if r[m] is not None], dtype=float)
                    xs = xs[np.isfinite(xs)]
                    stats[m] = {"mean": float(xs.mean()) if xs.size else None,
                                "sd": float(xs.std()) if xs.size else None, "n": int(xs.size)}
                out.append({"parameter": name, "value": value, "seeds": len(rows),
                            "metrics": stats})
        return out

    def to_dict(self) -> dict:
        """What :meth:`write` puts in the JSON file."""
        from snakelab import __version__

        spec = sweep_task(self.task)
        return {"snakelab_version": __version__, "task": self.task, "section": spec.section,
                "parameters": self.parameters,
                "defaults": {k: _jsonable(v) for k, v in self.defaults.items()},
                "seeds": self.seeds, "steps": self.steps, "eval_steps": self.eval_steps,
                "metrics": spec.metrics, "headline": list(spec.headline),
                "rows": [{k: _jsonable(v) for k, v in r.items()} for r in self.rows],
                "summary": self.summary(),
                "timing": {"seconds": round(self.seconds, 3), "runs": self.runs,
                           "run_seconds": [round(s, 3) for s in self.run_seconds]}}

    @classmethod
    def read(cls, path) -> "SweepResult":
        """A sweep back from the JSON file :meth:`write` wrote (e.g. to draw it again)."""
        doc = json.loads(Path(path).read_text(encoding="utf-8"))
        sweep_task(doc["task"])
        t = doc.get("timing", {})
        return cls(doc["task"], doc["parameters"], doc["defaults"], doc["seeds"], doc["steps"],
                   doc["eval_steps"], doc["rows"], t.get("run_seconds", []),
                   t.get("seconds", math.nan), t.get("runs", 0))

    def csv_text(self) -> str:
        """The table as CSV: parameter, value, seed, then the metrics (empty: no value)."""
        buf = io.StringIO()
        cols = ["parameter", "value", "seed", *self.metrics]
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(cols)
        for r in self.rows:
            writer.writerow(["" if r[c] is None else _jsonable(r[c]) for c in cols])
        return buf.getvalue()

    def stem(self) -> str:
        """File name stem: the task and the swept parameters (``tracking-gamma``)."""
        return "-".join([self.task.replace("-", "_"), *self.parameters])

    def write(self, out_dir) -> dict[str, Path]:
        """Write ``STEM.csv``, ``STEM.json`` and ``STEM.png`` (:meth:`stem`) into ``out_dir``
        (created); returns their paths by kind."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        paths = {k: out / f"{self.stem()}.{k}" for k in ("csv", "json", "png")}
        paths["csv"].write_text(self.csv_text(), encoding="utf-8")
        paths["json"].write_text(json.dumps(self.to_dict(), indent=2, ensure_ascii=False) + "\n",
                                 encoding="utf-8")
        import matplotlib
        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt

        fig = plot_sweep(self)
        try:
            fig.savefig(paths["png"], format="png", dpi=110, bbox_inches="tight")
        finally:
            plt.close(fig)
        return paths

    def lines(self) -> list[str]:
        """The summary as text, one line per (parameter, value): the headline metrics."""
        spec = sweep_task(self.task)
        out = []
        for s in self.summary():
            cells = []
            for m in spec.headline:
                st = s["metrics"][m]
                if st["mean"] is None:
                    cells.append(f"{m} –")
                elif _is_flag(self.rows, m):
                    cells.append(f"{m} {round(st['mean'] * st['n'])} of {st['n']}")
                else:
                    cells.append(f"{m} {st['mean']:.4g} ± {st['sd']:.2g}")
            out.append(f"{s['parameter']} = {s['value']:g}: " + ", ".join(cells))
        return out


def _is_flag(rows: list[dict], metric: str) -> bool:
    return all(isinstance(r[metric], (bool, np.bool_)) for r in rows if r[metric] is not None)


def _is_count(rows: list[dict], metric: str) -> bool:
    return all(isinstance(r[metric], (int, np.integer)) and not isinstance(r[metric], bool)
               for r in rows if r[metric] is not None)


def run_sweep(task: str, parameters: dict[str, list], *, seeds: int = 1, seed: int = 0,
              steps: int | None = None, eval_steps: int | None = None, quick: bool | None = None,
              jobs: int = 1, dask: str | None = None, progress: bool = False,
              out_dir=None) -> SweepResult:
    """Train and evaluate ``task`` for every value of every parameter and every seed.

    Each parameter is swept on its own, the others at their defaults (one parameter after the
    other, not a grid).

    Args:
        task: a registered task with a sweep (:func:`sweep_tasks`).
        parameters: name -> values (e.g. ``{"gamma": [4, 8, 16]}``); names as
            :func:`sweep_parameters` (or an alias such as ``lambda``).
        seeds: how many seeds: ``seed`` … ``seed + seeds − 1``.
        seed: the first seed.
        steps: training budget per run, control steps of 50 ms (default the task's:
            tracking 25,000, avoidance 20,000, wall following 30,000; quick 1,500, 1,000, 1,500).
        eval_steps: evaluation length, control steps (see :func:`sweep_run`; default the task's
            whole evaluation; quick: 600, 600, 1,500).
        quick: the quick defaults of ``steps`` and ``eval_steps`` (default
            :data:`snakelab.config.FAST`).
        jobs: worker processes (joblib; −1: one per core; 1: in this process).
        dask: a Dask scheduler's address: run there (the ``cluster`` extra).
        progress: a progress bar (tqdm).
        out_dir: write the CSV, JSON and PNG there (:meth:`SweepResult.write`); ``None``: don't.

    Raises:
        ValueError: an unknown task or parameter, a bad value, no values, a value given twice,
            ``seeds`` < 1, a bad ``jobs``.
    """
    from snakelab._parallel import check_jobs, parallel_map, require_cluster_extra
    from snakelab.config import FAST

    spec = sweep_task(task)
    if not isinstance(parameters, dict) or not parameters:
        raise ValueError(f"parameters must map at least one parameter name to its values, got "
                         f"{parameters!r}; valid names for {task!r}: {', '.join(spec.parameters)}")
    swept: dict[str, list] = {}
    for name, values in parameters.items():
        key = spec.resolve(name)
        if key in swept:
            raise ValueError(f"the parameter {key!r} is given twice")
        values = list(values) if isinstance(values, (list, tuple, np.ndarray)) else [values]
        if not values:
            raise ValueError(f"{key}: give at least one value")
        checked = [spec.parameters[key].check(v) for v in values]
        if len(set(checked)) != len(checked):
            raise ValueError(f"{key}: a value is given twice in {checked}")
        for v in checked:
            spec.configure({key: v})
        swept[key] = checked
    n = check.integer("seeds", seeds, lo=1)
    seed = check.integer("seed", seed, lo=0)
    check_jobs(jobs)
    quick = FAST if quick is None else bool(quick)
    steps = (spec.quick_steps if quick else spec.steps) if steps is None else check.integer(
        "steps", steps, lo=1)
    if eval_steps is None:
        eval_steps = spec.quick_eval_steps if quick else spec.eval_steps
    else:
        eval_steps = check.integer("eval_steps", eval_steps, lo=1)
    seed_list = [seed + k for k in range(n)]
    rows, keys, tasks, index = [], [], [], {}
    for name, values in swept.items():
        for value in values:
            for s in seed_list:
                # a run at the defaults is the same run whichever parameter it belongs to
                changed = () if value == spec.parameters[name].default else ((name, value),)
                key = (changed, s)
                if key not in index:
                    index[key] = len(tasks)
                    tasks.append((task, {name: value}, s, steps, eval_steps))
                keys.append(index[key])
                rows.append({"parameter": name, "value": value, "seed": s})
    if dask is not None:                        # the extra's message before any bar is drawn
        require_cluster_extra()
    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=len(tasks), desc=f"sweep {task}", unit="run")

    def advance(t, item) -> None:
        if bar is not None:
            (name, value), = t[1].items()
            bar.set_postfix_str(f"{name}={value:g} seed {t[2]}")
            bar.update(1)

    t0 = time.perf_counter()
    try:
        runs = parallel_map(sweep_run, tasks, jobs=jobs, dask=dask, on_result=advance)
    finally:
        if bar is not None:
            bar.close()
    seconds = time.perf_counter() - t0
    for row, k in zip(rows, keys):
        row.update({m: runs[k]["metrics"][m] for m in spec.metrics})
    result = SweepResult(task, swept, spec.defaults(), seed_list, steps, eval_steps, rows,
                         [runs[k]["seconds"] for k in keys], seconds, len(tasks))
    if out_dir is not None:
        result.write(out_dir)
    return result


def plot_sweep(result: SweepResult):
    """The figure of a sweep: one row of axes per headline metric, one column per swept
    parameter; each seed's value (grey dots) and the mean ± sd over the seeds (a yes/no metric
    as the fraction of seeds), the default value marked by a dotted line.

    Returns:
        The matplotlib figure.
    """
    import matplotlib.pyplot as plt

    spec = sweep_task(result.task)
    metrics, names = spec.headline, list(result.parameters)
    fig, axes = plt.subplots(len(metrics), len(names), squeeze=False, sharex="col",
                             figsize=(4.4 * len(names) + 0.6, 2.5 * len(metrics) + 0.8),
                             layout="constrained")
    summary = result.summary()
    for j, name in enumerate(names):
        p = spec.parameters[name]
        values = sorted(result.parameters[name])
        log = values[0] > 0 and len(values) > 2 and values[-1] / values[0] >= 20
        for i, m in enumerate(metrics):
            ax = axes[i, j]
            flag = _is_flag(result.rows, m)
            for r in result.rows:
                if r["parameter"] == name and r[m] is not None:
                    ax.plot(r["value"], float(r[m]), "o", mfc="none", mec="0.35", ms=5,
                            alpha=0.8, zorder=4)
            st = [next(s["metrics"][m] for s in summary
                       if s["parameter"] == name and s["value"] == v) for v in values]
            xs = [v for v, s in zip(values, st) if s["mean"] is not None]
            mean = [s["mean"] for s in st if s["mean"] is not None]
            sd = [s["sd"] for s in st if s["mean"] is not None]
            ax.errorbar(xs, mean, yerr=sd, fmt="-s", color="tab:blue", ms=5, capsize=4,
                        lw=1.5, zorder=3, label="mean ± sd over the seeds")
            ax.axvline(p.default, color="tab:red", ls=":", lw=1.2, zorder=1, label="default")
            if log:
                ax.set_xscale("log")
            ax.margins(x=0.1)
            if flag:
                ax.set_ylim(-0.08, 1.08)
                ax.set_yticks([0, 0.5, 1])
            elif _is_count(result.rows, m):             # collisions, episodes: from 0, whole
                from matplotlib.ticker import MaxNLocator

                top = max([float(r[m]) for r in result.rows
                           if r["parameter"] == name and r[m] is not None] + [1.0])
                ax.set_ylim(-0.05 * top, 1.1 * top)
                ax.yaxis.set_major_locator(MaxNLocator(integer=True))
            label = spec.metrics[m]
            ax.set_ylabel(label + ("\n(fraction of seeds)" if flag else ""))
            if i == len(metrics) - 1:
                ax.set_xlabel(f"{name}" + (f" [{p.unit}]" if p.unit else ""))
            if i == 0:
                ax.set_title(f"{name} (default {p.default:g})")
            ax.grid(alpha=0.3)
            if i == 0 and j == 0:
                ax.plot([], [], "o", mfc="none", mec="0.35", ms=5, label="each seed")
                ax.legend(fontsize=7, loc="best")
    s0, s1 = result.seeds[0], result.seeds[-1]
    seeds = f"seed {s0}" if s0 == s1 else f"seeds {s0}…{s1}"
    ev = "full evaluation" if result.eval_steps is None else f"{result.eval_steps} evaluation steps"
    fig.suptitle(f"snakelab sweep {result.task} ({spec.section}): {result.steps} training steps, "
                 f"{ev}, {seeds}")
    return fig
