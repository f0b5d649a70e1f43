"""The one place where experiments of ``snakelab reproduce`` are registered.

An experiment is a function ``run(ctx: Context) -> Outcome`` decorated with
:func:`experiment`. Each chapter keeps its experiments in a module of this package
(``gait_experiments.py`` for R1–R3, …) and lists that module in :data:`EXPERIMENT_MODULES`;
nothing else needs to change to add R4 … R12::

    @experiment("R4", title="CPG convergence", thesis="Fig. 4.3: …", criterion="…", random=True)
    def r4_convergence(ctx: Context) -> Outcome:
        ...
        return Outcome(measured={"t_conv": [...]}, passed=ok, figure=fig)

``random`` says whether a result has a random part (random initial states, Poisson input,
training): ``snakelab reproduce --seeds N`` runs such a result for the seeds ``ctx.seed``,
``ctx.seed + 1``, … and judges it met when at least :func:`seeds_needed` (⌈0.8 N⌉) of them meet
the criterion; a result without one runs once. ``own_seeds`` marks a result that loops over
seeds itself (R10–R13): it runs once and takes its seeds from :meth:`Context.seeds`.

``parts`` splits one result's heavy work (R10–R13: trainings and evaluations) into pieces that
the runner spreads over the jobs: ``parts(ctx)`` lists them as ``(fn, args)`` (a module-level
function and hashable arguments, ``fn(*args)`` depending on nothing else), the runner computes
them first, in any worker, and the experiment asks for each through :meth:`Context.part`, which
returns the computed value (or computes it there when it was not listed). So the numbers do not
depend on the number of jobs: each piece is the same call wherever it runs.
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
    "snakelab.reproduce.tracking3d_experiments",
]


@dataclass(frozen=True)
class Context:
    """What an experiment gets: the run's settings.

    Attributes:
        quick: smaller sweeps (``--quick``).
        seed: the run's seed; use :meth:`rng` for every random number.
        out_dir: folder of the report (figures are saved by the runner).
        n_seeds: the number of seeds asked for (``--seeds``), or None for each result's own
            default; only results registered with ``own_seeds=True`` read it (via :meth:`seeds`).
    """

    quick: bool = True
    seed: int = 0
    out_dir: Path = Path("report")
    n_seeds: int | None = None
    #: Values of the experiment's parts computed ahead by the runner: (name, args) -> value.
    done: dict | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        if self.n_seeds is not None and (isinstance(self.n_seeds, bool)
                                         or not isinstance(self.n_seeds, int) or self.n_seeds < 1):
            raise ValueError(f"n_seeds must be a whole number ≥ 1 or None, got {self.n_seeds!r}")

    def seeds(self, default: int) -> list[int]:
        """The seeds of a result that loops over seeds itself: ``seed``, ``seed + 1``, …

        Args:
            default: how many when ``n_seeds`` is None (the result's own count, e.g. 5).
        """
        n = default if self.n_seeds is None else self.n_seeds
        return [self.seed + k for k in range(n)]

    def part(self, fn: Callable[..., Any], *args) -> Any:
        """``fn(*args)``: the value the runner computed ahead when the experiment's ``parts``
        listed this call, else computed here (the same value either way).

        Args:
            fn: a module-level function whose value depends only on ``args``.
            args: hashable arguments (numbers, strings, tuples).
        """
        if self.done is not None:
            key = part_key(fn, args)
            if key in self.done:
                return self.done[key]
        return fn(*args)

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
    """A registered result of the thesis (made by :func:`experiment`).

    Attributes:
        key: its number in the report, ``"R1"`` … ``"R13"``.
        title: a short name (``"radius control"``).
        thesis: what the thesis reports, in words and numbers.
        criterion: when snakelab's measurement counts as reproducing it.
        run: the function that runs it for a :class:`Context` and returns an :class:`Outcome`.
        random: whether the result has a random part (``--seeds`` then repeats it).
        own_seeds: whether the experiment loops over seeds itself (R10–R13).
    """

    key: str
    title: str
    thesis: str
    criterion: str
    run: Callable[[Context], Outcome] = field(compare=False)
    random: bool = True
    own_seeds: bool = False
    parts: Callable[[Context], list[tuple[Callable[..., Any], tuple]]] | None = field(
        default=None, compare=False)


def part_key(fn: Callable[..., Any], args: tuple) -> tuple[str, tuple]:
    """The name under which the value of ``fn(*args)`` is kept: (module.qualname, args)."""
    return (f"{fn.__module__}.{fn.__qualname__}", tuple(args))


def seeds_needed(n: int) -> int:
    """How many of ``n`` seeds must meet a criterion for the result to be met: ⌈0.8 n⌉."""
    return -(-4 * int(n) // 5)


def worst_summary(measured: dict[str, Any]) -> str:
    """One line from the ``"<transition> worst CPG"`` / ``"<transition> worst sinusoid"`` entries
    of a torque-at-transitions result: the worst peak ratio of each controller per transition."""
    names = [k[:-len(" worst CPG")] for k in measured if k.endswith(" worst CPG")]
    return "worst peak ÷ steady peak, CPG vs sinusoid: " + "; ".join(
        f"{n} {measured[n + ' worst CPG']:.2f} vs {measured[n + ' worst sinusoid']:.2f}"
        for n in names)


_REGISTRY: dict[str, Experiment] = {}


def experiment(key: str, *, title: str, thesis: str, criterion: str, random: bool,
               own_seeds: bool = False,
               parts: Callable[[Context], list[tuple[Callable[..., Any], tuple]]] | None = None):
    """Decorator that registers ``run(ctx) -> Outcome`` under ``key`` (e.g. ``"R1"``).

    Args:
        key: the result's key, e.g. ``"R1"``.
        title, thesis, criterion: the report's texts.
        random: True when the result has a random part (it draws from ``ctx.rng`` or a seed):
            ``--seeds N`` then runs it over N seeds; False runs it once.
        own_seeds: True when the result loops over ``ctx.seeds(...)`` itself (needs ``random``).
        parts: ``parts(ctx)`` lists the independent pieces of the result's work as ``(fn,
            args)`` pairs, the longest first (the runner starts it first), which ``run`` asks
            for through :meth:`Context.part`; the runner computes them ahead across its jobs.
            None: the result runs as one piece.

    Raises:
        TypeError: ``random`` or ``own_seeds`` is not a bool, ``parts`` not callable.
        ValueError: ``own_seeds`` without ``random``, or ``key`` registered twice.
    """
    if not isinstance(random, bool) or not isinstance(own_seeds, bool):
        raise TypeError(f"random and own_seeds must be bools, got {random!r}, {own_seeds!r}")
    if own_seeds and not random:
        raise ValueError(f"experiment {key!r}: own_seeds=True needs random=True")
    if parts is not None and not callable(parts):
        raise TypeError(f"experiment {key!r}: parts must be a function of the context, "
                        f"got {parts!r}")

    def deco(fn: Callable[[Context], Outcome]) -> Callable[[Context], Outcome]:
        if key in _REGISTRY and _REGISTRY[key].run is not fn:
            raise ValueError(f"experiment {key!r} is registered twice")
        _REGISTRY[key] = Experiment(key, title, thesis, criterion, fn, random, own_seeds, parts)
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
