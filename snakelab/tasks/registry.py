"""The task registry: one entry per task, read by every tool (thesis ch. 6).

Each entry (:class:`TaskEntry`) says, for one task, everything a tool needs: its name (one
spelling, the one the command line takes), its thesis section, its parameters, task, network
factory, controller stack, baselines, training and evaluation functions, the file of its
shipped network, its training defaults, its sweep parameters and its metrics. ``snakelab
train``, ``snakelab sweep``, ``snakelab reproduce``, the Gymnasium registration and the tests
read the registry, never a table of their own.

Entries name their objects by string entry points, ``"package.module:attribute"`` (as
Gymnasium's ``register(id, entry_point=...)`` does), resolved on first use: reading the
registry imports no task, so the command line's help stays fast. An object may be given
directly instead of a string.

Saved networks go through the entry (:meth:`TaskEntry.save`, :meth:`TaskEntry.load`,
:meth:`TaskEntry.load_shipped`) and so through one layer, :mod:`snakelab.snn.io`.

A task of your own is one entry::

    from snakelab.tasks import registry
    registry.register(registry.TaskEntry(name="my-task", ...))

(README, "Adding a task"). Units: control steps of 50 ms (Table A.2) for the training budgets.
"""

from __future__ import annotations

import importlib
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from snakelab import _validate as check

__all__ = ["STDP_FIELDS", "SweepParameter", "SweepSpec", "TaskEntry", "entries", "get",
           "load_network", "load_shipped", "names", "register", "resolve", "save_network",
           "stdp_parameters", "sweep_network_rng", "unregister"]


def resolve(target):
    """The object ``target`` names: ``"package.module:attribute"`` (the attribute may be
    dotted), or ``target`` itself when it is not a string.

    Raises:
        ValueError: a string that is not ``module:attribute``, or names nothing.
    """
    if not isinstance(target, str):
        return target
    module, sep, attr = target.partition(":")
    if not sep or not module or not attr:
        raise ValueError(f"an entry point must read 'package.module:attribute', got {target!r}")
    try:
        obj = importlib.import_module(module)
        for part in attr.split("."):
            obj = getattr(obj, part)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"the entry point {target!r} names nothing: {exc}") from exc
    return obj


# -- sweeps ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SweepParameter:
    """One parameter a sweep can change (``snakelab sweep``).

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
            if isinstance(value, (float, np.floating)) and float(value).is_integer():
                value = int(value)                 # 3.0 as 3, np.float32 as np.float64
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
                  else (check.bound(self.lo), check.bound(self.hi)))
        return (f"{self.name} (default {self.default:g}{u}, in {left}{lo}, {hi}{right}"
                f"{', whole numbers' if self.integer else ''}): {self.doc}")


@dataclass(frozen=True)
class SweepSpec:
    """How a task is swept: its parameters, one run, its metrics.

    Attributes:
        parameters: name -> :class:`SweepParameter`.
        metrics: name -> label of every metric a run returns (the headline ones first).
        headline: the metrics the sweep's figure shows.
        steps, quick_steps: training budget (control steps): full and quick.
        eval_steps, quick_eval_steps: evaluation length (control steps; ``None``: the task's
            own full length), full and quick.
        run: (values, seed, steps, eval_steps) -> metrics of one run.
        build: values -> the task's objects (checks a combination, e.g. W_min > W_max).
        aliases: other names of parameters (``lambda`` for ``reward_factor``).
    """

    parameters: dict[str, SweepParameter]
    metrics: dict[str, str]
    headline: tuple[str, ...]
    steps: int
    quick_steps: int
    eval_steps: int | None
    quick_eval_steps: int
    run: Callable[..., dict]
    build: Callable[[dict], Any]
    aliases: dict[str, str] = field(default_factory=dict)

    def defaults(self) -> dict[str, float]:
        """Every parameter at its default."""
        return {k: p.default for k, p in self.parameters.items()}

    def resolve(self, name: str, task: str = "") -> str:
        """The parameter's name for ``name`` (or an alias); a ValueError listing the valid ones."""
        if not isinstance(name, str):
            raise TypeError(f"a parameter name must be a str, got {name!r}")
        key = self.aliases.get(name.strip(), name.strip())
        if key not in self.parameters:
            valid = ", ".join(self.parameters)
            alias = ", ".join(f"{a} = {k}" for a, k in self.aliases.items())
            raise ValueError(f"unknown parameter {name!r} for the task {task!r}: valid "
                             f"names are {valid}" + (f" (aliases: {alias})" if alias else ""))
        return key

    def configure(self, values: dict[str, float], task: str = "") -> dict[str, float]:
        """The defaults with ``values`` applied, each checked, and the task's objects built
        from them once (so a combination they refuse, e.g. W_min > W_max, fails here)."""
        full = self.defaults()
        for name, value in values.items():
            key = self.resolve(name, task)
            full[key] = self.parameters[key].check(value)
        try:
            self.build(full)
        except (TypeError, ValueError) as exc:
            changed = ", ".join(f"{k}={v!r}" for k, v in values.items())
            raise ValueError(f"{task}: {changed} is not a valid setting: {exc}") from exc
        return full


#: Names of the synapse parameters a sweep can set (fields of :class:`~snakelab.snn.RSTDPParams`).
STDP_FIELDS = ("reward_factor", "W_min", "W_max", "tau_c", "tau_n", "A_plus", "A_minus")


def stdp_parameters(stdp, table: str, lam: str = "") -> dict[str, SweepParameter]:
    """The sweep parameters of a network's R-STDP synapses, their defaults from ``stdp``
    (a :class:`~snakelab.snn.RSTDPParams`); ``table`` names the thesis's table."""
    from snakelab.snn.params import MIN_TAU

    syn = "synapses"
    return {
        "reward_factor": SweepParameter(
            "reward_factor", stdp.reward_factor, 0.0, 1.0, where=syn,
            doc=f"λ, the dopamine per unit of reward (eq. 5.8, {table}{lam}; alias lambda)"),
        "W_min": SweepParameter("W_min", stdp.W_min, -1e5, 1e5, where=syn, unit="pA",
                                doc=f"lower weight bound ({table})"),
        "W_max": SweepParameter("W_max", stdp.W_max, -1e5, 1e5, where=syn, unit="pA",
                                doc=f"upper weight bound ({table}; ≥ W_min)"),
        "tau_c": SweepParameter("tau_c", stdp.tau_c, MIN_TAU, 1e5, where=syn,
                                unit="ms", doc=f"eligibility-trace time constant τ_c ({table})"),
        "tau_n": SweepParameter("tau_n", stdp.tau_n, MIN_TAU, 1e5, where=syn,
                                unit="ms", doc=f"dopamine time constant τ_n ({table})"),
        "A_plus": SweepParameter("A_plus", stdp.A_plus, 0.0, 100.0, where=syn,
                                 doc="STDP amplitude of pre-before-post pairings A₊ (eq. 5.4)"),
        "A_minus": SweepParameter("A_minus", stdp.A_minus, 0.0, 100.0, where=syn,
                                  doc="STDP amplitude of post-before-pre pairings A₋ (eq. 5.5)"),
    }


def sweep_network_rng(seed: int):
    """The random stream of a network a sweep run builds itself: spawned from the seed,
    independent of the stream the training function draws from ``seed``."""
    import numpy as np

    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(1,)))


# -- the entries ------------------------------------------------------------------------------------
#: a task's name: lower-case words of letters and digits joined by single '-'
_NAME = re.compile(r"[a-z0-9]+(?:-[a-z0-9]+)*")


@dataclass(frozen=True)
class TaskEntry:
    """One task, as every tool sees it. The object fields take a string entry point
    (:func:`resolve`) or the object itself.

    Attributes:
        name: the task's one name (``snakelab train NAME``; lower case, words joined by ``-``).
        title: a few words for people ("target tracking").
        section: where the thesis has it ("§6.3").
        summary: one line for the command line's help.
        params: the parameters class of the task (frozen dataclass).
        task: the task class (a :class:`~snakelab.tasks.runner.Task`).
        network: ``(seed, plastic=True) -> network``, a fresh network of the task.
        stack: ``(network, learn=...) -> ControllerStack``.
        baselines: ``(seed) -> {name: frozen network}``.
        train: ``(steps, seed, progress=...) -> training`` (with ``.network``, ``.episodes``).
        evaluate: the task's evaluation function.
        shipped: the file of the shipped network in :mod:`snakelab.data` (``""``: none).
        train_steps: the default training budget of ``snakelab train``.
        summarize: ``(training) -> (facts for the saved file, one line to print)``.
        sweep: ``() -> SweepSpec``, how the task is swept (``None``: not swept).
        metrics: name -> what an evaluation measures, for people.
        aliases: older names of the task in saved files (still loaded).
        gym_id: the Gymnasium id registered for the task (``None``: none), with
            ``gym_entry_point`` its environment class.
    """

    name: str
    title: str
    section: str
    summary: str
    params: Any
    task: Any
    network: Any
    stack: Any
    baselines: Any
    train: Any
    evaluate: Any
    shipped: str = ""
    train_steps: int = 10_000
    summarize: Any = None
    sweep: Any = None
    metrics: dict[str, str] = field(default_factory=dict)
    aliases: tuple[str, ...] = ()
    gym_id: str | None = None
    gym_entry_point: str | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not _NAME.fullmatch(self.name):
            raise ValueError(f"name must be a lower-case word or words joined by '-' (letters "
                             f"a–z and digits; one spelling everywhere), got {self.name!r}")
        check.integer("train_steps", self.train_steps, lo=1)
        if not isinstance(self.aliases, tuple) or not all(
                isinstance(a, str) and a.strip() for a in self.aliases):
            raise TypeError(f"aliases must be a tuple of non-empty str (older names of the task "
                            f"in saved files), got {self.aliases!r}")

    def resolve(self, attribute: str):
        """The object of the field ``attribute`` (``"train"``, ``"sweep"``, …)."""
        return resolve(getattr(self, attribute))

    @property
    def file_names(self) -> tuple[str, ...]:
        """The task names a saved network of this task may carry (its name and aliases)."""
        return (self.name, *self.aliases)

    def shipped_path(self) -> Path:
        """The shipped network's file (:func:`snakelab.data.shipped_file`).

        Raises:
            FileNotFoundError: the task ships no network, or the file is missing.
        """
        if not self.shipped:
            raise FileNotFoundError(f"the task {self.name!r} ships no trained network")
        from snakelab.data import shipped_file

        return shipped_file(self.shipped)

    def save(self, path, network, *, seed: int | None = None, command: str = "",
             extra: dict | None = None) -> None:
        """Save a trained ``network`` of this task (:func:`snakelab.snn.io.save_trained`).

        Raises:
            TypeError: ``network`` is not of the kind this task's networks are, or a ``seed``
                that is not a whole number.
            ValueError: its weights' shape is not the task's, or a ``seed`` below 0.
        """
        import numpy as np

        from snakelab.snn import io

        if seed is not None:
            check.integer("seed", seed, lo=0)
        fresh = self.resolve("network")(0, plastic=False)
        if not isinstance(network, type(fresh)):
            raise TypeError(f"network must be a {type(fresh).__name__} for the task "
                            f"{self.name!r}, got {type(network).__name__}")
        want, got = np.shape(fresh.weights), np.shape(getattr(network, "weights", None))
        if got != want:
            raise ValueError(f"network must have the task {self.name!r}'s weights of shape "
                             f"{want}, got {got}")
        io.save_trained(path, network, task=self.name, seed=seed, command=command, extra=extra)

    def load(self, path, *, plastic: bool = False, seed: int = 0):
        """Load a network saved for this task; returns (network, meta)
        (:func:`snakelab.snn.io.load_trained`)."""
        from snakelab.snn import io

        self.resolve("network")                       # the module registers the network's kind
        return io.load_trained(path, task=self.file_names, plastic=plastic, seed=seed)

    def load_shipped(self, *, plastic: bool = False, seed: int = 0):
        """The shipped network and its provenance: (network, meta)."""
        return self.load(self.shipped_path(), plastic=plastic, seed=seed)


_ENTRIES: dict[str, TaskEntry] = {}


def register(entry: TaskEntry, *, replace: bool = False) -> TaskEntry:
    """Add ``entry`` to the registry (``replace=True`` to put a new entry under a name in use).

    Raises:
        TypeError: not a :class:`TaskEntry`.
        ValueError: the name is taken (and ``replace`` is false).
    """
    if not isinstance(entry, TaskEntry):
        raise TypeError(f"entry must be a TaskEntry, got {type(entry).__name__}")
    if entry.name in _ENTRIES and not replace:
        raise ValueError(f"a task named {entry.name!r} is registered already (pass replace=True "
                         f"to replace it)")
    _ENTRIES[entry.name] = entry
    return entry


def unregister(name: str) -> None:
    """Remove the task ``name`` (or one of its aliases) from the registry (a task of your own)."""
    del _ENTRIES[get(name).name]


def names() -> tuple[str, ...]:
    """The registered tasks' names, in the order they were registered."""
    return tuple(_ENTRIES)


def entries() -> tuple[TaskEntry, ...]:
    """The registered entries, in the order they were registered."""
    return tuple(_ENTRIES.values())


def get(name: str) -> TaskEntry:
    """The entry of the task ``name`` (or of a task whose saved files use ``name``).

    Raises:
        ValueError: no such task (the message lists the registered ones).
    """
    if isinstance(name, str):
        if name in _ENTRIES:
            return _ENTRIES[name]
        for e in _ENTRIES.values():
            if name in e.aliases:
                return e
    raise ValueError(f"task must be one of {', '.join(_ENTRIES)}, got {name!r}")


def save_network(task: str, path, network, *, seed: int | None = None, command: str = "",
                 extra: dict | None = None) -> None:
    """Save ``network`` as trained for ``task`` (:meth:`TaskEntry.save`)."""
    get(task).save(path, network, seed=seed, command=command, extra=extra)


def load_network(task: str, path, *, plastic: bool = False, seed: int = 0):
    """Load a network saved for ``task``: (network, meta) (:meth:`TaskEntry.load`)."""
    return get(task).load(path, plastic=plastic, seed=seed)


def load_shipped(task: str, *, plastic: bool = False, seed: int = 0):
    """The network shipped for ``task``: (network, meta) (:meth:`TaskEntry.load_shipped`).

    Raises:
        ValueError: an unknown task.
        FileNotFoundError: the task ships no network.
    """
    return get(task).load_shipped(plastic=plastic, seed=seed)


# -- the tasks of the thesis ----------------------------------------------------------------------
_T, _A, _W = "snakelab.tasks.tracking", "snakelab.tasks.avoidance", "snakelab.tasks.wall_following"

register(TaskEntry(
    name="tracking", title="target tracking", section="§6.3",
    summary="tracking (thesis §6.3, target tracking): the camera network learns to follow a red ball",
    params=f"{_T}.task:TrackingParams", task=f"{_T}.task:TargetTracking",
    network=f"{_T}.control:tracking_network", stack=f"{_T}.control:tracking_stack",
    baselines=f"{_T}.control:baseline_networks", train=f"{_T}.control:train_tracking",
    evaluate=f"{_T}.control:evaluate_tracking", shipped="tracking_network.npz",
    train_steps=25_000, summarize=f"{_T}.entry:summarize", sweep=f"{_T}.entry:sweep_spec",
    metrics={"mean_abs_offset": "mean |d| while the target is in view (eq. 6.2)",
             "finished": "target kept to the end of the track",
             "path_length": "length of the head's path, m"},
    gym_id="snakelab/TargetTracking-v0", gym_entry_point="snakelab.tasks.gym:TrackingEnv"))

register(TaskEntry(
    name="avoidance", title="tracking with obstacle avoidance", section="§6.4",
    summary="avoidance (thesis §6.4): the proximity network learns to avoid obstacles, with "
            "the shipped tracking network frozen",
    params=f"{_A}.task:AvoidanceParams", task=f"{_A}.task:TrackingWithAvoidance",
    network=f"{_A}.control:avoidance_network", stack=f"{_A}.control:avoidance_stack",
    baselines=f"{_A}.entry:baselines", train=f"{_A}.control:train_avoidance",
    evaluate=f"{_A}.control:evaluate_avoidance", shipped="avoidance_network.npz",
    train_steps=20_000, summarize=f"{_A}.entry:summarize", sweep=f"{_A}.entry:sweep_spec",
    metrics={"mean_heading_error": "mean heading error, rad (Fig. 6.18)",
             "collisions": "contacts with walls and obstacles",
             "kept": "target kept to the end of its path"}))

register(TaskEntry(
    name="wall-following", title="wall following", section="§6.5",
    summary="wall-following (thesis §6.5): the event-camera network learns to keep to the "
            "middle of a corridor",
    params=f"{_W}.task:WallFollowingParams", task=f"{_W}.task:WallFollowing",
    network=f"{_W}.control:wall_following_network", stack=f"{_W}.control:wall_following_stack",
    baselines=f"{_W}.control:wall_following_baselines",
    train=f"{_W}.control:train_wall_following", evaluate=f"{_W}.control:evaluate_wall_following",
    shipped="wall_following_network.npz", train_steps=30_000,
    summarize=f"{_W}.entry:summarize", sweep=f"{_W}.entry:sweep_spec",
    metrics={"error": "mean |d| to the centre line, m (Table 6.1)",
             "finished": "lap finished", "length": "length of the covered track, m"},
    aliases=("wall following",)))

# -- beyond the thesis ------------------------------------------------------------------------------
_T3 = "snakelab.tasks.tracking3d"

register(TaskEntry(
    name="tracking-3d", title="target tracking on the 3-D body",
    section="§8.3.1 (beyond the thesis)",
    summary="tracking-3d (beyond the thesis, §8.3.1's future work): the head-camera network of "
            "§6.3 learns to follow a red ball on the 3-D modular snake",
    params=f"{_T3}.task:Tracking3DParams", task=f"{_T3}.task:Tracking3D",
    network=f"{_T3}.control:tracking_3d_network", stack=f"{_T3}.control:tracking_3d_stack",
    baselines=f"{_T3}.entry:baselines", train=f"{_T3}.entry:train",
    evaluate=f"{_T3}.entry:evaluate", shipped="tracking_3d_network.npz",
    train_steps=30_000, summarize=f"{_T3}.entry:summarize", sweep=f"{_T3}.entry:sweep_spec",
    metrics={"mean_abs_offset": "mean |d| while the ball is in view (eq. 6.2)",
             "finished": "ball kept to the end of the track",
             "path_length": "length of the head's path, m"}))
