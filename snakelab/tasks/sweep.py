"""Parameter sweeps of the training tasks over seeds (thesis ch. 6: §6.3, §6.4, §6.5).

One run trains a task's network with one parameter changed, for a budget of control steps, and
evaluates it with the task's own evaluation; a sweep runs every (value, seed) pair and collects
the task's headline metrics in one table (CSV, JSON) and one figure (PNG): each metric against
each parameter value, the seeds' mean ± sd and every seed's own value.

- ``tracking`` (§6.3): :func:`~snakelab.tasks.tracking.train_tracking`, then
  :func:`~snakelab.tasks.tracking.evaluate_tracking` along both sides (s = ±1) of the training
  sine: the mean |d| and whether the target was kept on both (§6.3.5, Fig. 6.10);
- ``avoidance`` (§6.4): :func:`~snakelab.tasks.avoidance.train_avoidance`, then
  :func:`~snakelab.tasks.avoidance.evaluate_avoidance` in the two rooms (Fig. 6.14): the mean
  heading error, the collisions, whether the target was kept (§6.4.6, Fig. 6.18);
- ``wall-following`` (§6.5): :func:`~snakelab.tasks.wall_following.train_wall_following`,
  then :func:`~snakelab.tasks.wall_following.evaluate_wall_following`, one lap of the maze: the
  error (mean |d|), whether the lap was finished, the lap progress (Table 6.1).

The parameters each task takes (:func:`sweep_parameters`) are the real fields of its classes —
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
from dataclasses import dataclass, field, replace
from functools import lru_cache
from pathlib import Path
from typing import Callable

import numpy as np

from snakelab import _validate as check

__all__ = ["SWEEP_TASKS", "SweepParameter", "SweepResult", "SweepTask", "parse_param",
           "plot_sweep", "run_sweep", "sweep_parameters", "sweep_run", "sweep_task"]

#: The tasks a sweep can run, by name.
SWEEP_TASKS = ("tracking", "avoidance", "wall-following")

#: Names of the synapse parameters (fields of :class:`~snakelab.snn.RSTDPParams`).
_STDP = ("reward_factor", "W_min", "W_max", "tau_c", "tau_n", "A_plus", "A_minus")


@dataclass(frozen=True)
class SweepParameter:
    """One parameter a sweep can change.

    Attributes:
        name: its name on the command line (the field's name in the code).
        default: the value the task uses.
        lo, hi, lo_open, hi_open: the valid range.
        unit: its unit ("" for none).
        integer: whole numbers only.
        where: what it sets: ``"task"`` (the task's parameters), ``"synapses"``
            (:class:`~snakelab.snn.RSTDPParams` of the network), ``"encoder"`` (the input
            encoder, training and evaluation) or ``"evaluation"`` (the evaluation only).
        doc: what it is, with its place in the thesis.
    """

    name: str
    default: float
    lo: float
    hi: float
    doc: str
    where: str = "task"
    unit: str = ""
    integer: bool = False
    lo_open: bool = False
    hi_open: bool = False

    def check(self, value) -> float | int:
        """``value`` as this parameter's number; a ValueError naming it for a bad one."""
        if self.integer:
            if isinstance(value, float) and value.is_integer():
                value = int(value)
            try:
                return check.integer(self.name, value, int(self.lo), int(self.hi))
            except TypeError as exc:
                raise ValueError(f"{self.name} takes whole numbers only, got {value!r}") from exc
        try:
            return check.real(self.name, value, self.lo, self.hi, lo_open=self.lo_open,
                              hi_open=self.hi_open, unit=self.unit)
        except TypeError as exc:
            raise ValueError(str(exc)) from exc

    def describe(self) -> str:
        """One line: name, default with unit, range, what it is."""
        left, right = "(" if self.lo_open else "[", ")" if self.hi_open else "]"
        u = f" {self.unit}" if self.unit else ""
        lo, hi = ((str(int(self.lo)), str(int(self.hi))) if self.integer
                  else (f"{self.lo:g}", f"{self.hi:g}"))
        return (f"{self.name} (default {self.default:g}{u}, in {left}{lo}, {hi}{right}"
                f"{', whole numbers' if self.integer else ''}): {self.doc}")


@dataclass(frozen=True)
class SweepTask:
    """A task a sweep can run (one of :data:`SWEEP_TASKS`).

    Attributes:
        name: the task's name.
        section: where the thesis has it.
        parameters: name -> :class:`SweepParameter`.
        aliases: other names of parameters (``lambda`` for ``reward_factor``).
        metrics: name -> label of every metric a run returns (the headline ones first).
        headline: the metrics the figure shows.
        steps, quick_steps: training budget (control steps of 50 ms): full and quick.
        eval_steps, quick_eval_steps: evaluation length (control steps; ``None``: the task's
            own full length), full and quick; see :func:`run_sweep`.
        run: (values, seed, steps, eval_steps) -> metrics of one run.
    """

    name: str
    section: str
    parameters: dict[str, SweepParameter]
    metrics: dict[str, str]
    headline: tuple[str, ...]
    steps: int
    quick_steps: int
    eval_steps: int | None
    quick_eval_steps: int
    run: Callable[..., dict]
    aliases: dict[str, str] = field(default_factory=dict)

    def defaults(self) -> dict[str, float]:
        """Every parameter at its default."""
        return {k: p.default for k, p in self.parameters.items()}

    def resolve(self, name: str) -> str:
        """The parameter's name for ``name`` (or an alias); a ValueError listing the valid ones."""
        if not isinstance(name, str):
            raise TypeError(f"a parameter name must be a str, got {name!r}")
        key = self.aliases.get(name.strip(), name.strip())
        if key not in self.parameters:
            valid = ", ".join(self.parameters)
            alias = ", ".join(f"{a} = {k}" for a, k in self.aliases.items())
            raise ValueError(f"unknown parameter {name!r} for the task {self.name!r}: valid "
                             f"names are {valid}" + (f" (aliases: {alias})" if alias else ""))
        return key

    def configure(self, values: dict[str, float]) -> dict[str, float]:
        """The defaults with ``values`` applied, each checked, and the task's classes built
        from them once (so a combination they refuse, e.g. W_min > W_max, fails here)."""
        full = self.defaults()
        for name, value in values.items():
            key = self.resolve(name)
            full[key] = self.parameters[key].check(value)
        try:
            _build(self.name, full)
        except (TypeError, ValueError) as exc:
            changed = ", ".join(f"{k}={v!r}" for k, v in values.items())
            raise ValueError(f"{self.name}: {changed} is not a valid setting: {exc}") from exc
        return full


# --------------------------------------------------------------------------------------------
# the tasks: their parameters (defaults from the code) and one run each
# --------------------------------------------------------------------------------------------
def _stdp_parameters(stdp, table: str, lam: str = "") -> dict[str, SweepParameter]:
    syn = "synapses"
    return {
        "reward_factor": SweepParameter(
            "reward_factor", stdp.reward_factor, 0.0, 1.0, where=syn,
            doc=f"λ, the dopamine per unit of reward (eq. 5.8, {table}{lam}; alias lambda)"),
        "W_min": SweepParameter("W_min", stdp.W_min, -1e5, 1e5, where=syn, unit="pA",
                                doc=f"lower weight bound ({table})"),
        "W_max": SweepParameter("W_max", stdp.W_max, -1e5, 1e5, where=syn, unit="pA",
                                doc=f"upper weight bound ({table}; ≥ W_min)"),
        "tau_c": SweepParameter("tau_c", stdp.tau_c, 0.0, 1e5, lo_open=True, where=syn,
                                unit="ms", doc=f"eligibility-trace time constant τ_c ({table})"),
        "tau_n": SweepParameter("tau_n", stdp.tau_n, 0.0, 1e5, lo_open=True, where=syn,
                                unit="ms", doc=f"dopamine time constant τ_n ({table})"),
        "A_plus": SweepParameter("A_plus", stdp.A_plus, 0.0, 100.0, where=syn,
                                 doc="STDP amplitude of pre-before-post pairings A₊ (eq. 5.4)"),
        "A_minus": SweepParameter("A_minus", stdp.A_minus, 0.0, 100.0, where=syn,
                                  doc="STDP amplitude of post-before-pre pairings A₋ (eq. 5.5)"),
    }


@lru_cache(maxsize=None)
def _default_stdp(task: str):
    """The synapse parameters of ``task``'s fresh network, as its network function makes them."""
    if task == "tracking":
        from snakelab.tasks.tracking import tracking_network as make
    elif task == "avoidance":
        from snakelab.tasks.avoidance import avoidance_network as make
    else:
        from snakelab.tasks.wall_following import wall_following_network as make
    return make(0).stdp


@lru_cache(maxsize=None)
def _default_avoidance_encoder():
    from snakelab.tasks.avoidance import avoidance_network

    return avoidance_network(0).encoder.params


def _network_rng(seed: int) -> np.random.Generator:
    """The stream of a network a run builds itself: spawned from the seed, independent of the
    stream the training function draws from ``seed``."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(1,)))


def _changed(values: dict, defaults: dict, names) -> bool:
    return any(values[k] != defaults[k] for k in names)


# -- tracking (§6.3) ---------------------------------------------------------------------------
def _tracking_parameters() -> dict[str, SweepParameter]:
    from snakelab.tasks.tracking import TRAINING, MaskEncoder

    stdp = _default_stdp("tracking")
    return {
        "gamma": SweepParameter("gamma", TRAINING.gamma, 0.0, 1e3, lo_open=True,
                                doc="steepness γ of the reward r = 2/(1 + e^(−γd)) − 1 (eq. 6.3)"),
        **_stdp_parameters(stdp, "Table A.3"),
        "max_rate": SweepParameter("max_rate", MaskEncoder().params.max_rate, 0.0, 1e4,
                                   lo_open=True, where="encoder", unit="Hz",
                                   doc="Poisson rate of a block full of target pixels (§6.3.2, "
                                       "Table A.3), in training and evaluation"),
        "start_heading_spread": SweepParameter(
            "start_heading_spread", TRAINING.start_heading_spread, 0.0, math.pi / 4, unit="rad",
            doc="training episodes start turned by U(−spread, spread) from the target"),
        "lost_steps": SweepParameter("lost_steps", TRAINING.lost_steps, 1, 10**6, integer=True,
                                     doc="control steps out of view that end a training episode "
                                         "(§6.3.5)"),
        "max_steps": SweepParameter("max_steps", TRAINING.max_steps, 1, 10**6, integer=True,
                                    doc="step limit of a training episode (Fig. 6.8)"),
    }


def _tracking_build(v: dict) -> dict:
    from snakelab.tasks.tracking import TRAINING, MaskEncoder

    params = replace(TRAINING, gamma=v["gamma"], start_heading_spread=v["start_heading_spread"],
                     lost_steps=v["lost_steps"], max_steps=v["max_steps"])
    stdp = replace(_default_stdp("tracking"), **{k: v[k] for k in _STDP})
    return {"params": params, "stdp": stdp, "encoder": MaskEncoder(max_rate=v["max_rate"])}


def _tracking_run(v: dict, seed: int, steps: int, eval_steps: int | None) -> dict:
    from snakelab.tasks.tracking import MaskEncoder, evaluate_tracking, train_tracking
    from snakelab.tasks.tracks import training_sine

    b = _tracking_build(v)
    tr = train_tracking(steps, seed, params=b["params"], stdp=b["stdp"], encoder=b["encoder"])
    evs = [evaluate_tracking(tr.network, training_sine(side=s), steps=eval_steps, seed=seed,
                             encoder=MaskEncoder(max_rate=v["max_rate"])) for s in (1, -1)]
    return {"mean_abs_d": float(np.mean([e.mean_abs_offset for e in evs])),
            "kept": all(e.finished for e in evs),
            "kept_sides": sum(bool(e.finished) for e in evs),
            "episodes": len(tr.episodes), "learned_at": tr.learned_at()}


# -- tracking with obstacle avoidance (§6.4) ---------------------------------------------------
def _avoidance_parameters() -> dict[str, SweepParameter]:
    from snakelab.tasks.avoidance import AvoidanceParams

    p, enc = AvoidanceParams(), _default_avoidance_encoder()
    return {
        "sensor_range": SweepParameter("sensor_range", p.sensor_range, 0.0, 100.0, lo_open=True,
                                       unit="m", doc="d_max of the proximity sensors (Table A.4),"
                                                     " in training and evaluation"),
        "evade_window": SweepParameter("evade_window", p.evade_window, 1, 10**6, integer=True,
                                       doc="control steps before an episode's end in which a "
                                           "side's sensors must have seen an obstacle for its "
                                           "output to be rewarded (Algorithm 2)"),
        "lost_steps": SweepParameter("lost_steps", p.lost_steps, 1, 10**6, integer=True,
                                     doc="control steps out of view that end a training episode"),
        **_stdp_parameters(_default_stdp("avoidance"), "Table A.4"),
        "encoder_a": SweepParameter("encoder_a", enc.a, 0.0, 100.0, where="encoder", unit="1/ms",
                                    doc="gain a of the integrate-and-fire input neurons "
                                        "(Algorithm 1, Fig. 5.5)"),
        "encoder_b": SweepParameter("encoder_b", enc.b, 0.0, 100.0, lo_open=True,
                                    where="encoder", unit="1/ms",
                                    doc="bias b of the integrate-and-fire input neurons"),
        "margin": SweepParameter("margin", 0.0, 0.0, math.pi, where="evaluation", unit="rad",
                                 doc="threshold of the selection (Algorithm 3) in the "
                                     "evaluation"),
    }


def _avoidance_build(v: dict) -> dict:
    from snakelab.tasks.avoidance import AvoidanceParams

    return {"params": replace(AvoidanceParams(), sensor_range=v["sensor_range"],
                              evade_window=v["evade_window"], lost_steps=v["lost_steps"]),
            "stdp": replace(_default_stdp("avoidance"), **{k: v[k] for k in _STDP}),
            "encoder": replace(_default_avoidance_encoder(), a=v["encoder_a"], b=v["encoder_b"]),
            "evaluation": AvoidanceParams(sensor_range=v["sensor_range"],
                                          end_on_collision=False, balanced=False)}


def _avoidance_run(v: dict, seed: int, steps: int, eval_steps: int | None) -> dict:
    from snakelab.tasks.avoidance import (CowardNetwork, avoidance_network, evaluate_avoidance,
                                          train_avoidance)
    from snakelab.tasks.scenes import shortened, two_rooms

    b = _avoidance_build(v)
    network = None
    defaults = sweep_task("avoidance").defaults()
    if _changed(v, defaults, (*_STDP, "encoder_a", "encoder_b")):
        rng = _network_rng(seed)
        base = avoidance_network(rng)
        network = CowardNetwork(base.mask, w_init=base.weights, rng=rng, plastic=True,
                                encoder=b["encoder"], stdp=b["stdp"])
    tr = train_avoidance(steps, seed, params=b["params"], network=network)
    scene = shortened(two_rooms, None if eval_steps is None
                      else eval_steps * b["params"].control_period)
    ev = evaluate_avoidance(None, tr.network, scene=scene, seed=seed,
                            sensor_range=v["sensor_range"], margin=v["margin"])
    return {"mean_heading_error": float(ev.mean_heading_error),
            "collisions": int(ev.collisions), "kept": bool(ev.kept),
            "avoidance_share": float(ev.avoidance_share), "episodes": len(tr.episodes)}


# -- wall following (§6.5) -------------------------------------------------------------------
def _wall_parameters() -> dict[str, SweepParameter]:
    from snakelab.tasks.wall_following import EventRateEncoder, WallFollowingParams

    p, enc = WallFollowingParams(), EventRateEncoder().params     # the task's encoding
    return {
        "wall_height": SweepParameter("wall_height", p.wall_height, 0.0, 100.0, lo_open=True,
                                      unit="m", doc="height of the maze's walls (§6.5, Table 6.1)"
                                                    ", in training and evaluation"),
        "width": SweepParameter("width", p.width, 0.1, 100.0, unit="m",
                                doc="corridor width, between the walls' centre lines (§6.5.1); "
                                    "also at least 4 × the wall thickness and at most the "
                                    "segment / 1.5"),
        **_stdp_parameters(_default_stdp("wall-following"), "Table A.5",
                           "; it is c_r of eq. 6.4, alias c_r"),
        "max_rate": SweepParameter("max_rate", enc.max_rate, 0.0, 1e4, lo_open=True,
                                   where="encoder", unit="Hz",
                                   doc="Poisson rate of the busiest block of events (§6.5.2, "
                                       "Table A.5), in training and evaluation"),
        "n_frames": SweepParameter("n_frames", enc.n_frames, 1, 1000, integer=True,
                                   where="encoder", doc="event frames summed per encoding "
                                                        "(§6.5.2: 10)"),
    }


def _wall_build(v: dict, eval_steps: int | None = None) -> dict:
    from snakelab.tasks.wall_following import EventRateEncoder, WallFollowingParams

    params = replace(WallFollowingParams(), wall_height=v["wall_height"], width=v["width"])
    evaluation = params if eval_steps is None else replace(params, max_steps=eval_steps)
    return {"params": params, "evaluation": evaluation,
            "stdp": replace(_default_stdp("wall-following"), **{k: v[k] for k in _STDP}),
            "encoder": replace(EventRateEncoder().params, max_rate=v["max_rate"],
                               n_frames=v["n_frames"])}


def _wall_run(v: dict, seed: int, steps: int, eval_steps: int | None) -> dict:
    from snakelab.snn import RSTDPNetwork
    from snakelab.tasks.wall_following import (EventRateEncoder, evaluate_wall_following,
                                               train_wall_following, wall_following_network)

    b = _wall_build(v, eval_steps)
    network = None
    if _changed(v, sweep_task("wall-following").defaults(), _STDP):
        rng = _network_rng(seed)
        base = wall_following_network(rng)
        network = RSTDPNetwork(base.n_inputs, base.n_outputs, lif=base.lif, stdp=b["stdp"],
                               w_init=np.array(base.weights), rng=rng, plastic=True)
    tr = train_wall_following(steps, seed, params=b["params"], network=network,
                              encoder=EventRateEncoder(b["encoder"]))
    ev = evaluate_wall_following(tr.network, v["wall_height"], 1, seed, params=b["evaluation"],
                                 encoder=EventRateEncoder(b["encoder"]))
    return {"error": float(ev.error), "finished": bool(ev.finished), "laps": float(ev.laps),
            "mean_inner": float(ev.mean_inner), "length": float(ev.length),
            "episodes": len(tr.episodes)}


def _build(task: str, values: dict) -> dict:
    """The task's objects for ``values`` (checks the combination)."""
    return {"tracking": _tracking_build, "avoidance": _avoidance_build,
            "wall-following": _wall_build}[task](values)


@lru_cache(maxsize=None)
def sweep_task(name: str) -> SweepTask:
    """The :class:`SweepTask` called ``name`` (one of :data:`SWEEP_TASKS`).

    Raises:
        ValueError: an unknown task (the message lists the valid ones).
    """
    if name not in SWEEP_TASKS:
        raise ValueError(f"task must be one of {', '.join(SWEEP_TASKS)}, got {name!r}")
    if name == "tracking":
        return SweepTask(
            "tracking", "§6.3", _tracking_parameters(), aliases={"lambda": "reward_factor"},
            metrics={"mean_abs_d": "mean |d| (training sine, both sides)",
                     "kept": "target kept (both sides)", "kept_sides": "sides kept (of 2)",
                     "episodes": "training episodes",
                     "learned_at": "step learned (both sides full)"},
            headline=("mean_abs_d", "kept"), steps=25_000, quick_steps=1_500, eval_steps=None,
            quick_eval_steps=600, run=_tracking_run)
    if name == "avoidance":
        return SweepTask(
            "avoidance", "§6.4", _avoidance_parameters(), aliases={"lambda": "reward_factor"},
            metrics={"mean_heading_error": "mean heading error [rad]",
                     "collisions": "collisions", "kept": "target kept",
                     "avoidance_share": "share of steps avoidance steered",
                     "episodes": "training episodes"},
            headline=("mean_heading_error", "collisions", "kept"), steps=20_000,
            quick_steps=1_000, eval_steps=None, quick_eval_steps=600, run=_avoidance_run)
    return SweepTask(
        "wall-following", "§6.5", _wall_parameters(),
        aliases={"lambda": "reward_factor", "c_r": "reward_factor"},
        metrics={"error": "error, mean |d| [m]", "finished": "lap finished",
                 "laps": "lap progress", "mean_inner": "mean d towards the inner wall [m]",
                 "length": "track length [m]", "episodes": "training episodes"},
        headline=("error", "finished", "laps"), steps=30_000, quick_steps=1_500,
        eval_steps=None, quick_eval_steps=1_500, run=_wall_run)


def sweep_parameters(task: str) -> dict[str, SweepParameter]:
    """Name -> :class:`SweepParameter` of every parameter ``task`` can sweep."""
    return dict(sweep_task(task).parameters)


def sweep_run(task: str, values: dict, seed: int, steps: int,
              eval_steps: int | None = None) -> dict:
    """One run: train ``task`` with ``values`` for ``steps`` control steps, then evaluate.

    Args:
        task: one of :data:`SWEEP_TASKS`.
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
        task: one of :data:`SWEEP_TASKS`.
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
    from snakelab._parallel import check_jobs, parallel_map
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
