"""The controller stack of thesis Fig. 6.1: encoder(s) → network(s) → decoder → selection → gait.

Every control step, each *pathway* (one sub-controller of Fig. 6.1: the target-following
network, the obstacle-avoidance network, …) turns the observation into a :class:`Command`:

    observation ──encoder──► input rates ──network(reward)──► spike counts ──decoder──► Command

the *selection* picks one pathway's command (Algorithm 3 of the thesis in the avoidance task;
the only pathway otherwise), optional *modulators* adjust it (e.g. a speed stage that sets the
gait frequency from the distance to the target), and the low-level *gait* (the CPG or the
closed form) receives it and produces joint set-points at every physics step until the next
control step.

Each stage is one small interface, so a hand-wired network, a closed-form gait or a user's own
object with the same methods plugs in:

=============  ===================================================  ==========================
stage          method                                               e.g.
=============  ===================================================  ==========================
encoder        ``encode(observation) -> rates`` (Hz, 1-D array)     :class:`FunctionEncoder`
network        ``step(rates, reward) -> counts`` (spikes per step)  :class:`snakelab.snn.RSTDPNetwork`
decoder        ``decode(counts) -> Command``                        :class:`SteeringDecoderStage`
selection      ``select(commands, observation) -> name``            :class:`OnlyPathway`
modulator      ``modulate(command, observation) -> Command``        (the speed stage of ch. 9)
gait           ``command(Command)``; ``(t, body) -> set-points``    :class:`GaitStage`
=============  ===================================================  ==========================

Every stage may also have ``reset(rng)``, called at the start of each episode (a missing one is
skipped). A modulator may have ``bind(gait)``, called when the stack is built with its gait
stage, to read the gait's state (:class:`~snakelab.tasks.common.FollowPace` reads the bias in
force, :attr:`GaitStage.bias_in_force`). A :class:`CommandSchedule` changes the gait at given times without any sensor: the
open-loop runs of the gait and CPG chapters (a gait switch at t_s) are stacks with a schedule
and no pathway.

Units: SI and rad; the network's rates in Hz and its spike counts per control step.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field, fields, replace
from typing import Any, Callable, Mapping, Protocol, Sequence, runtime_checkable

import numpy as np

from snakelab import _validate as check

__all__ = ["Command", "CommandSchedule", "ControllerStack", "Decoder", "Encoder",
           "FunctionEncoder", "Gait", "GaitStage", "Modulator", "Network", "OnlyPathway",
           "Pathway", "Selection", "SteeringDecoderStage", "StepResult"]


# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Command:
    """A change of the gait's parameters: the fields that are not ``None`` are set.

    Attributes:
        bias: the turning bias C, rad (+ turns left).
        frequency: the temporal frequency ω, rad/s.
        amplitude: the amplitude A, rad.
        params: a whole new gait (e.g. a :class:`snakelab.gait.SlitheringParams`) for a switch
            of everything at once; the other fields then change that one.
    """

    bias: float | None = None
    frequency: float | None = None
    amplitude: float | None = None
    params: Any = None

    def __post_init__(self) -> None:
        for name in ("bias", "frequency", "amplitude"):
            v = getattr(self, name)
            if v is not None:
                object.__setattr__(self, name, check.real(name, v, unit="rad" if name != "frequency" else "rad/s"))
        if self.frequency is not None and self.frequency < 0:
            raise ValueError(f"frequency must be ≥ 0 rad/s, got {self.frequency!r}")

    @property
    def empty(self) -> bool:
        """Whether the command changes nothing."""
        return all(getattr(self, f.name) is None for f in fields(self))

    def merged(self, other: "Command") -> "Command":
        """This command with the fields ``other`` sets replaced by ``other``'s."""
        return replace(self, **{f.name: getattr(other, f.name) for f in fields(other)
                                if getattr(other, f.name) is not None})

    def applied_to(self, params):
        """``params`` with this command's changes (``params.with_(…)`` of the gait's type)."""
        base = self.params if self.params is not None else params
        changes = {}
        if self.bias is not None:
            changes["bias"] = self.bias
        if self.frequency is not None:
            changes["temporal_frequency"] = self.frequency
        if self.amplitude is not None:
            changes["amplitude"] = self.amplitude
        return base.with_(**changes) if changes else base


_NO_COMMAND = Command()


# --------------------------------------------------------------------------------------------
@runtime_checkable
class Encoder(Protocol):
    def encode(self, observation: Mapping[str, Any]) -> np.ndarray: ...


@runtime_checkable
class Network(Protocol):
    def step(self, rates, reward=None) -> np.ndarray: ...


@runtime_checkable
class Decoder(Protocol):
    def decode(self, counts) -> Command: ...


@runtime_checkable
class Selection(Protocol):
    def select(self, commands: Mapping[str, Command], observation: Mapping[str, Any]) -> str: ...


@runtime_checkable
class Modulator(Protocol):
    def modulate(self, command: Command, observation: Mapping[str, Any]) -> Command: ...


@runtime_checkable
class Gait(Protocol):
    def command(self, command: Command) -> None: ...

    def __call__(self, t: float, body) -> Any: ...


def _require(obj, protocol, role: str) -> None:
    if not isinstance(obj, protocol):
        need = {Encoder: "encode(observation)", Network: "step(rates, reward)",
                Decoder: "decode(counts)", Selection: "select(commands, observation)",
                Modulator: "modulate(command, observation)",
                Gait: "command(Command) and __call__(t, body)"}[protocol]
        raise TypeError(f"{role} must have a method {need}, got {type(obj).__name__}")


def _reset(stage, rng: np.random.Generator) -> None:
    reset = getattr(stage, "reset", None)
    if reset is None:
        return
    try:
        reset(rng)
    except TypeError:            # a reset() without an rng (e.g. SteeringDecoder.reset())
        reset()


# --------------------------------------------------------------------------------------------
class FunctionEncoder:
    """An encoder from a plain function ``observation -> rates`` (Hz).

    Args:
        function: the encoding.
        name: a label for records and errors.
    """

    def __init__(self, function: Callable[[Mapping[str, Any]], np.ndarray], name: str = "") -> None:
        if not callable(function):
            raise TypeError(f"function must be callable observation -> rates, got {function!r}")
        self.function = function
        self.name = name or getattr(function, "__name__", "encoder")

    def encode(self, observation):
        """The function's rates for ``observation``."""
        return np.asarray(self.function(observation), dtype=float)


class SteeringDecoderStage:
    """The agonist–antagonist decoder (thesis eqs. 5.10–5.14) as a stack stage.

    Output neuron 0 is the left one, 1 the right one; the decoded bias C (rad, + turns left)
    is clipped to ±``max_bias`` (the gait's safe range), when given.

    Args:
        decoder: a :class:`snakelab.coding.SteeringDecoder` (a default one when omitted).
        max_bias: rad, |C| bound, or ``None`` for none.
    """

    def __init__(self, decoder=None, max_bias: float | None = None) -> None:
        if decoder is None:
            from snakelab.coding import SteeringDecoder
            decoder = SteeringDecoder()
        if not hasattr(decoder, "update"):
            raise TypeError(f"decoder must have update(n_left, n_right), got {type(decoder).__name__}")
        self.decoder = decoder
        self.max_bias = None if max_bias is None else check.real("max_bias", max_bias, 0.0, math.pi / 2,
                                                                lo_open=True, unit="rad")

    def reset(self, rng=None) -> None:
        """A new episode: the decoder's smoothing starts from 0."""
        self.decoder.reset()

    def decode(self, counts) -> Command:
        """The turning command of the output spike counts (left, right)."""
        c = np.asarray(counts, dtype=float).reshape(-1)
        if c.shape != (2,):
            raise ValueError(f"counts must hold 2 values (left, right output), got shape {c.shape}")
        bias = float(self.decoder.update(c[0], c[1]))
        if self.max_bias is not None:
            bias = float(np.clip(bias, -self.max_bias, self.max_bias))
        return Command(bias=bias)


@dataclass
class Pathway:
    """One sub-controller of Fig. 6.1: encoder → network → decoder.

    Attributes:
        encoder: ``encode(observation) -> rates``.
        network: ``step(rates, reward) -> counts``.
        decoder: ``decode(counts) -> Command``.
        learn: pass the task's reward to the network (``False``: evaluation, reward ``None``).
    """

    encoder: Any
    network: Any
    decoder: Any
    learn: bool = True

    def __post_init__(self) -> None:
        if not isinstance(self.learn, bool):
            raise TypeError(f"learn must be a bool, got {self.learn!r}")
        _require(self.encoder, Encoder, "encoder")
        _require(self.network, Network, "network")
        _require(self.decoder, Decoder, "decoder")

    def reset(self, rng: np.random.Generator) -> None:
        """A new episode: reset the encoder, the network and the decoder."""
        for stage in (self.encoder, self.network, self.decoder):
            _reset(stage, rng)


class OnlyPathway:
    """The selection of a stack with one pathway: its command always wins."""

    def select(self, commands, observation) -> str:
        """The stack's only pathway."""
        if len(commands) != 1:
            raise ValueError(f"OnlyPathway selects from exactly one pathway, got {sorted(commands)}")
        return next(iter(commands))


class CommandSchedule:
    """Commands at given times: ``[(t_s, Command), …]`` (s), each applied once at the first
    control step with t ≥ t_s (1 ns of slack for the float grid)."""

    def __init__(self, events: Sequence[tuple[float, Command]] = ()) -> None:
        ev = []
        for k, item in enumerate(events):
            try:
                t, cmd = item
            except (TypeError, ValueError) as exc:
                raise TypeError(f"events[{k}] must be a pair (time s, Command), got {item!r}") from exc
            if not isinstance(cmd, Command):
                if not hasattr(cmd, "with_"):
                    raise TypeError(f"events[{k}] must pair a time with a Command or a whole gait "
                                    f"(e.g. a SlitheringParams), got {cmd!r}")
                cmd = Command(params=cmd)      # a whole gait: a switch of everything
            ev.append((check.real(f"events[{k}] time", t, 0.0, unit="s"), cmd))
        self.events = sorted(ev, key=lambda e: e[0])
        self._next = 0

    def reset(self, rng=None) -> None:
        """A new episode: every event is due again."""
        self._next = 0

    def due(self, t: float) -> Command | None:
        """The command to apply at time ``t`` (merged if several fall due at once), or ``None``."""
        out = None
        while self._next < len(self.events) and t >= self.events[self._next][0] - 1e-9:
            cmd = self.events[self._next][1]
            out = cmd if out is None else out.merged(cmd)
            self._next += 1
        return out


class GaitStage:
    """A gait controller of :mod:`snakelab.control` as the stack's low-level stage.

    Wraps anything with a ``params`` attribute and the call ``controller(t, body)`` (the planar
    :class:`~snakelab.control.SlitheringController` and :class:`~snakelab.control.CPGController`,
    the 3-D controllers). A :class:`Command` becomes ``controller.params = command.applied_to(
    controller.params)``; a command that changes nothing is not assigned, so a controller that
    glides (the CPG) is not disturbed by an unchanged command. At every episode start
    (:meth:`reset`) the controller goes back to a copy of the state it was handed in, so a new
    episode starts its clock (and a CPG its oscillators) at t = 0 again.

    Args:
        controller: the gait controller.
    """

    def __init__(self, controller) -> None:
        if not hasattr(controller, "params") or not callable(controller):
            raise TypeError(f"controller must have .params and be callable (t, body), got "
                            f"{type(controller).__name__}")
        self.controller = controller
        self._initial = copy.deepcopy(controller)
        self._fresh = True

    def reset(self, rng=None) -> None:
        """A new episode: the controller starts again."""
        if not self._fresh:
            self.controller = copy.deepcopy(self._initial)
        self._fresh = False

    @property
    def params(self):
        """The gait parameters in force."""
        return self.controller.params

    @property
    def bias_in_force(self) -> float | None:
        """rad, the bias the controller holds now (a CPG's gliding bias state), or ``None``
        when the controller does not say."""
        value = getattr(self.controller, "bias_in_force", None)
        return None if value is None else float(value)

    def command(self, command: Command) -> None:
        """Hand ``command`` to the gait controller."""
        new = command.applied_to(self.controller.params)
        if new is not self.controller.params and new != self.controller.params:
            self.controller.params = new

    def __call__(self, t: float, body):
        return self.controller(t, body)

    def drive(self, body, steps: int) -> int:
        """The controller's ``drive(body, steps)`` (physics steps in one call, see
        :meth:`snakelab.control.CPGController.drive`), or 0 steps without one."""
        drive = getattr(self.controller, "drive", None)
        return drive(body, steps) if drive is not None else 0


# --------------------------------------------------------------------------------------------
@dataclass
class StepResult:
    """What the stack decided in one control step (for the record).

    Attributes:
        rates: pathway -> input rates, Hz.
        counts: pathway -> output spike counts.
        commands: pathway -> decoded :class:`Command`.
        selected: the pathway whose command won ("" without pathways).
        command: the command handed to the gait (after selection and modulation).
    """

    rates: dict = field(default_factory=dict)
    counts: dict = field(default_factory=dict)
    commands: dict = field(default_factory=dict)
    selected: str = ""
    command: Command = _NO_COMMAND


class ControllerStack:
    """The hierarchy of Fig. 6.1 as one object.

    Args:
        gait: the low-level gait: a :class:`Gait` (``command`` + call), or a controller of
            :mod:`snakelab.control` (wrapped in :class:`GaitStage`).
        pathways: name -> :class:`Pathway` (none for open-loop locomotion).
        selection: chooses a pathway each step (default :class:`OnlyPathway`).
        modulators: applied in order to the selected command.
        schedule: a :class:`CommandSchedule` (or a list of (t, Command) pairs) applied before the
            pathways at each control step.

    Example:
        >>> from snakelab.control import SlitheringController
        >>> stack = ControllerStack(SlitheringController())      # open loop, no sensors
    """

    def __init__(self, gait, pathways: Mapping[str, Pathway] | None = None, selection=None,
                 modulators: Sequence[Any] = (), schedule=None) -> None:
        if not isinstance(gait, Gait) and not (hasattr(gait, "params") and callable(gait)):
            raise TypeError(f"gait must be a gait controller (.params and a call (t, body)) or a "
                            f"Gait stage, got {gait!r}")
        self.gait = gait if isinstance(gait, Gait) else GaitStage(gait)
        if pathways is not None and not isinstance(pathways, Mapping):
            raise TypeError(f"pathways must be a mapping name -> Pathway, got {pathways!r}")
        self.pathways: dict[str, Pathway] = dict(pathways or {})
        for name, pw in self.pathways.items():
            if not isinstance(pw, Pathway):
                raise TypeError(f"pathways[{name!r}] must be a Pathway, got {type(pw).__name__}")
        self.selection = selection if selection is not None else OnlyPathway()
        if self.pathways:
            _require(self.selection, Selection, "selection")
        self.modulators = list(modulators)
        for k, m in enumerate(self.modulators):
            _require(m, Modulator, f"modulators[{k}]")
            if callable(getattr(m, "bind", None)):
                m.bind(self.gait)             # a modulator that reads the gait's state
        if schedule is not None and not isinstance(schedule, CommandSchedule):
            schedule = CommandSchedule(schedule)
        self.schedule = schedule
        self._check_schedule()

    def _check_schedule(self) -> None:
        """Every scheduled command must be one the gait takes: checked here, not at the step it
        falls due (found by a probe: ``Command(frequency=100.0)`` failed mid-run, naming the
        gait's ``temporal_frequency``)."""
        base = getattr(self.gait, "params", None)
        if self.schedule is None or base is None or not hasattr(base, "with_"):
            return
        for k, (t, cmd) in enumerate(self.schedule.events):
            try:
                cmd.applied_to(base)
            except ValueError as exc:
                alias = (" (a Command's frequency is the gait's temporal_frequency)"
                         if "temporal_frequency" in str(exc) and cmd.frequency is not None else "")
                raise ValueError(f"schedule event {k} (t = {t:g} s): {exc}{alias}") from None

    def reset(self, rng: np.random.Generator) -> None:
        """Reset every stage for a new episode."""
        for pw in self.pathways.values():
            pw.reset(rng)
        for stage in (self.selection, *self.modulators, self.schedule, self.gait):
            if stage is not None:
                _reset(stage, rng)

    def control(self, observation: Mapping[str, Any], rewards: Mapping[str, Any]) -> StepResult:
        """One control step: pathways → selection → modulators → the gait's new command.

        Args:
            observation: the task's observation (its ``"time"`` is used by the schedule).
            rewards: pathway -> reward for its network this step (missing: ``None``).
        """
        command = _NO_COMMAND
        if self.schedule is not None:
            due = self.schedule.due(float(observation.get("time", 0.0)))
            if due is not None:
                command = due
        if not self.pathways and not self.modulators:        # open loop: the schedule only
            if command is not _NO_COMMAND:
                self.gait.command(command)
            return StepResult(command=command)
        out = StepResult()
        for name, pw in self.pathways.items():
            rates = np.asarray(pw.encoder.encode(observation), dtype=float)
            counts = pw.network.step(rates, rewards.get(name) if pw.learn else None)
            out.rates[name] = rates
            out.counts[name] = np.asarray(counts)
            out.commands[name] = pw.decoder.decode(counts)
        if self.pathways:
            out.selected = self.selection.select(out.commands, observation)
            if out.selected not in out.commands:
                raise ValueError(f"selection chose {out.selected!r}, not one of {sorted(out.commands)}")
            command = command.merged(out.commands[out.selected])
        for m in self.modulators:
            command = m.modulate(command, observation)
        out.command = command
        if not command.empty:
            self.gait.command(command)
        return out
