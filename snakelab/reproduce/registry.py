"""The one place where experiments of ``snakelab reproduce`` are registered.

An experiment is a function ``run(ctx: Context) -> Outcome`` decorated with
:func:`experiment`. Each chapter keeps its experiments in a module of this package
(``gait_experiments.py`` for R1–R3, …) and lists that module in :data:`EXPERIMENT_MODULES`;
nothing else needs to change to add R4 … R12::

    @experiment("R4", title="CPG convergence", thesis="Fig. 4.3: …", criterion="…")
    def r4_convergence(ctx: Context) -> Outcome:
        ...
        return Outcome(measured={"t_conv": [...]}, passed=ok, figure=fig)
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

#: Modules that define experiments, imported on first use of :func:`registry`.
EXPERIMENT_MODULES = [
    "snakelab.reproduce.gait_experiments",
    "snakelab.reproduce.cpg_experiments",
    "snakelab.reproduce.snn_experiments",
    "snakelab.reproduce.sim3d_experiments",
    "snakelab.reproduce.task_experiments",
]


@dataclass(frozen=True)
class Context:
    """What an experiment gets: the run's settings.

    Attributes:
        quick: smaller sweeps (``--quick``).
        seed: the run's seed; use :meth:`rng` for every random number.
        out_dir: folder of the report (figures are saved by the runner).
    """

    quick: bool = True
    seed: int = 0
    out_dir: Path = Path("report")

    def rng(self, stream: int = 0) -> np.random.Generator:
        """An independent, reproducible generator for this run and ``stream``."""
        return np.random.default_rng([self.seed, stream])


@dataclass
class Outcome:
    """What an experiment returns.

    Attributes:
        measured: numbers (or lists of numbers) that the criterion was judged on.
        passed: True/False, or None when the experiment was skipped (then say why in ``note``).
        figure: a matplotlib figure, saved by the runner as ``<key>.png``.
        note: what the reader should know to interpret it, shown in the result's section.
        table: a markdown table shown in the result's section of the report (optional).
        summary: one short line of what was measured, in the report's table (the full
            ``measured`` values go in the result's section and ``results.json``).
    """

    measured: dict[str, Any]
    passed: bool | None
    figure: Any = None
    note: str = ""
    table: str = ""
    summary: str = ""


@dataclass(frozen=True)
class Experiment:
    key: str
    title: str
    thesis: str
    criterion: str
    run: Callable[[Context], Outcome] = field(compare=False)


def worst_summary(measured: dict[str, Any]) -> str:
    """One line from the ``"<transition> worst CPG"`` / ``"<transition> worst sinusoid"`` entries
    of a torque-at-transitions result: the worst peak ratio of each controller per transition."""
    names = [k[:-len(" worst CPG")] for k in measured if k.endswith(" worst CPG")]
    return "worst peak ÷ steady peak, CPG vs sinusoid: " + "; ".join(
        f"{n} {measured[n + ' worst CPG']:.2f} vs {measured[n + ' worst sinusoid']:.2f}"
        for n in names)


_REGISTRY: dict[str, Experiment] = {}


def experiment(key: str, *, title: str, thesis: str, criterion: str):
    """Decorator that registers ``run(ctx) -> Outcome`` under ``key`` (e.g. ``"R1"``)."""
    def deco(fn: Callable[[Context], Outcome]) -> Callable[[Context], Outcome]:
        if key in _REGISTRY and _REGISTRY[key].run is not fn:
            raise ValueError(f"experiment {key!r} is registered twice")
        _REGISTRY[key] = Experiment(key, title, thesis, criterion, fn)
        return fn
    return deco


def _sort_key(key: str):
    digits = "".join(ch for ch in key if ch.isdigit())
    return (int(digits) if digits else 0, key)


def registry() -> dict[str, Experiment]:
    """All registered experiments, in scoreboard order (R1, R2, …, R7a, R7b, …)."""
    for mod in EXPERIMENT_MODULES:
        importlib.import_module(mod)
    return {k: _REGISTRY[k] for k in sorted(_REGISTRY, key=_sort_key)}
