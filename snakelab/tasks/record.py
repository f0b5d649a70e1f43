"""What a closed-loop run keeps: one record type for every task (thesis ch. 6).

A :class:`TaskRecord` holds one row per control step — time, head pose, the sensor readings
asked for, each pathway's input rates, output spike counts and decoded command, the selected
pathway, the command handed to the gait, the rewards — plus the weights every k steps and the
physics record of the body (poses, set-points and torques at every physics step). What is
recorded is set by :class:`RecordOptions`; :meth:`RecordOptions.off` keeps nothing but the
time, for training at full speed.

Units: s, m, rad; rates in Hz; counts in spikes per control step.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from snakelab import _validate as check

__all__ = ["RecordOptions", "Recorder", "TaskRecord"]


@dataclass(frozen=True)
class RecordOptions:
    """What a run records.

    Attributes:
        body: the physics record at every physics step (``Snake2D``/``Snake3D`` records).
        poses: the head pose at every control step.
        sensors: names of observation entries to keep at every control step (camera images are
            large: keep them only for plots and animations).
        stack: each pathway's rates, counts and decoded command, and the selection.
        weights_every: store each network's weights every this many control steps (0: never).
    """

    body: bool = True
    poses: bool = True
    sensors: tuple[str, ...] = ()
    stack: bool = True
    weights_every: int = 0

    def __post_init__(self) -> None:
        for name in ("body", "poses", "stack"):
            if not isinstance(getattr(self, name), bool):
                raise TypeError(f"{name} must be a bool, got {getattr(self, name)!r}")
        if isinstance(self.sensors, str) or not all(isinstance(s, str) for s in self.sensors):
            raise TypeError(f"sensors must be a tuple of observation names, got {self.sensors!r}")
        object.__setattr__(self, "sensors", tuple(self.sensors))
        check.integer("weights_every", self.weights_every, lo=0)

    @classmethod
    def off(cls) -> "RecordOptions":
        """Record nothing but the time (training speed)."""
        return cls(body=False, poses=False, sensors=(), stack=False, weights_every=0)


@dataclass
class TaskRecord:
    """One episode of a task, one row per control step.

    Attributes:
        t: s, (T,) time of each control step (before the step's motion).
        head_pose: (T, 3) x, y (m), yaw (rad); empty when not recorded.
        sensors: observation name -> (T, …) readings; a scalar reading of ``None`` (the
            target out of view: ``"offset"``, ``"distance"``) is NaN.
        rewards: pathway -> (T, …) rewards.
        rates, counts: pathway -> (T, n) input rates (Hz) and output spike counts.
        bias, frequency: (T,) the bias (rad) and frequency (rad/s) commanded to the gait at each
            step (NaN where the step commanded none).
        decoded: pathway -> (T,) decoded bias, rad.
        selected: (T,) the winning pathway of each step.
        weights: [(t, {pathway: weights})] every ``weights_every`` steps.
        body: the physics record (:class:`snakelab.sim2d.SnakeRecord` or
            :class:`snakelab.sim3d.Snake3DRecord`), or ``None``.
        termination: why the episode ended (the task's reason), or ``None`` at the time limit.
        metrics: the task's metrics of the episode.
    """

    t: np.ndarray
    head_pose: np.ndarray
    sensors: dict[str, np.ndarray] = field(default_factory=dict)
    rewards: dict[str, np.ndarray] = field(default_factory=dict)
    rates: dict[str, np.ndarray] = field(default_factory=dict)
    counts: dict[str, np.ndarray] = field(default_factory=dict)
    bias: np.ndarray = field(default_factory=lambda: np.zeros(0))
    frequency: np.ndarray = field(default_factory=lambda: np.zeros(0))
    decoded: dict[str, np.ndarray] = field(default_factory=dict)
    selected: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=str))
    weights: list[tuple[float, dict[str, np.ndarray]]] = field(default_factory=list)
    body: Any = None
    termination: str | None = None
    metrics: dict[str, Any] = field(default_factory=dict)

    @property
    def steps(self) -> int:
        """Number of control steps."""
        return len(self.t)


def _nan(x) -> float:
    return np.nan if x is None else float(x)


def _readings(values: list) -> np.ndarray:
    """One sensor's readings as an array: a scalar sensor that sometimes reads ``None`` (the
    offset or the distance with the target out of view) as floats with NaN there; any other
    as numpy stacks it (an object array where the readings differ in shape)."""
    if any(v is None for v in values) and all(
            v is None or (v.ndim == 0 and v.dtype.kind in "biuf") for v in values):
        return np.array([np.nan if v is None else float(v) for v in values], dtype=float)
    if any(v is None for v in values):
        out = np.empty(len(values), dtype=object)
        out[:] = values
        return out
    return np.asarray(values)


class Recorder:
    """Collects the rows of one episode and turns them into a :class:`TaskRecord`."""

    def __init__(self, options: RecordOptions) -> None:
        self.options = options
        self._t: list[float] = []
        self._pose: list[np.ndarray] = []
        self._sensors: dict[str, list] = {k: [] for k in options.sensors}
        self._rewards: dict[str, list] = {}
        self._rates: dict[str, list] = {}
        self._counts: dict[str, list] = {}
        self._decoded: dict[str, list] = {}
        self._bias: list[float] = []
        self._freq: list[float] = []
        self._selected: list[str] = []
        self.weights: list[tuple[float, dict[str, np.ndarray]]] = []

    def row(self, t: float, observation, rewards, result, head_pose=None, networks=None) -> None:
        """Add one control step (``result``: the stack's :class:`~snakelab.tasks.stack.StepResult`)."""
        o = self.options
        k = len(self._t)
        self._t.append(t)
        if o.poses and head_pose is not None:
            self._pose.append(np.asarray(head_pose, dtype=float))
        for name in o.sensors:
            if name not in observation:
                raise ValueError(f"RecordOptions.sensors names {name!r}, which the task does not "
                                 f"observe (it observes {sorted(observation)})")
            value = observation[name]
            self._sensors[name].append(None if value is None else np.asarray(value).copy())
        if o.weights_every and networks and k % o.weights_every == 0:
            self.weights.append((t, {n: np.array(net.weights, copy=True)
                                     for n, net in networks.items() if hasattr(net, "weights")}))
        if not o.stack:
            return
        for name, r in rewards.items():
            self._rewards.setdefault(name, []).append(np.asarray(r, dtype=float))
        for name in result.rates:
            self._rates.setdefault(name, []).append(result.rates[name])
            self._counts.setdefault(name, []).append(result.counts[name])
            self._decoded.setdefault(name, []).append(_nan(result.commands[name].bias))
        self._bias.append(_nan(result.command.bias))
        self._freq.append(_nan(result.command.frequency))
        self._selected.append(result.selected)

    def finish(self, body_record=None, termination=None) -> TaskRecord:
        stack = lambda d: {k: np.asarray(v) for k, v in d.items()}
        return TaskRecord(
            t=np.asarray(self._t, dtype=float),
            head_pose=np.asarray(self._pose, dtype=float).reshape(-1, 3),
            sensors={k: _readings(v) for k, v in self._sensors.items()},
            rewards=stack(self._rewards), rates=stack(self._rates),
            counts=stack(self._counts), bias=np.asarray(self._bias, dtype=float),
            frequency=np.asarray(self._freq, dtype=float), decoded=stack(self._decoded),
            selected=np.asarray(self._selected, dtype=str), weights=self.weights,
            body=body_record, termination=termination)
