"""Algorithm 3: which of the two commands steers (thesis §6.4.5).

With an obstacle detected, the tracking command wins when it has the same sign and a larger
magnitude than the avoidance command; otherwise the avoidance command wins; without obstacles
the tracking command. A ``margin`` ≥ 0 (default 0, the rule as stated) makes the tracking
command need a magnitude larger by more than the margin. A ``hold`` ≥ 0 control steps (default
0, the rule as stated) lets the avoidance command, once it has taken control, keep it for that
many further steps while an obstacle is still detected: a reading of §6.4.4.3's "Once the
proximity sensors sense a obstacle that is close to the snake the obstacle avoidance
controller becomes active and moves the snake away form the obstacle" (measured for issue 22,
docs/conventions.md#avoidance; not the default).

Units: rad; ``hold`` in control steps.
"""

from __future__ import annotations

from typing import Any, Callable, Mapping

import numpy as np

from snakelab import _validate as check
from snakelab.tasks.stack import Command

__all__ = ["ObstacleSelection", "SELECTIONS", "TrackingFirst", "choose_angle", "make_selection"]


def choose_angle(alpha_tf: float, beta_oa: float, obstacle_detected: bool,
                 margin: float = 0.0) -> str:
    """Algorithm 3: which command steers, ``"tracking"`` or ``"avoidance"``.

    With an obstacle detected, the tracking angle α_tf wins only when it has the same sign as
    the avoidance angle β_oa and a magnitude larger by more than ``margin``,
    |α_tf| > |β_oa| + margin (it already turns away further); otherwise the avoidance angle wins
    (also on equal magnitudes, and when either is 0). Without obstacles the tracking angle wins.

    Args:
        alpha_tf, beta_oa: rad, the tracking and the avoidance command (+ turns left).
        obstacle_detected: whether the side sensors see an obstacle.
        margin: rad ≥ 0, how much further the tracking command must turn to keep steering near
            an obstacle; 0 is Algorithm 3 as the thesis states it, a larger margin hands the
            edge case to the avoidance command more often.

    Raises:
        ValueError: a negative or non-finite margin.
        TypeError: ``obstacle_detected`` not a bool (a string such as ``"no"`` is truthy).
    """
    a = check.real("alpha_tf", alpha_tf, unit="rad")
    b = check.real("beta_oa", beta_oa, unit="rad")
    m = check.real("margin", margin, 0.0, unit="rad")
    if not isinstance(obstacle_detected, bool | np.bool_) and not (
            isinstance(obstacle_detected, int | np.integer) and obstacle_detected in (0, 1)):
        raise TypeError(f"obstacle_detected must be a bool (or 0/1), got {obstacle_detected!r} "
                        f"({type(obstacle_detected).__name__})")
    if not obstacle_detected:
        return "tracking"
    if abs(a) > abs(b) + m and np.sign(a) == np.sign(b):
        return "tracking"
    return "avoidance"


class ObstacleSelection:
    """Algorithm 3 as the selection stage of a :class:`~snakelab.tasks.stack.ControllerStack`.

    Args:
        tracking, avoidance: the names of the two pathways.
        key: the observation entry that says whether an obstacle is detected (a bool).
        margin: rad ≥ 0, the threshold of :func:`choose_angle` (0: Algorithm 3 as stated).
        hold: control steps ≥ 0: once Algorithm 3 has handed the avoidance command control, it
            keeps it for this many further steps while an obstacle is detected, whatever the
            tracking command (0: Algorithm 3 as stated, every step decided anew). Without an
            obstacle detected the tracking command steers and the hold ends.
    """

    def __init__(self, tracking: str = "tracking", avoidance: str = "avoidance",
                 key: str = "obstacle", margin: float = 0.0, hold: int = 0) -> None:
        for name, value in (("tracking", tracking), ("avoidance", avoidance), ("key", key)):
            if not isinstance(value, str):
                raise TypeError(f"{name} must be a str (a pathway or observation name), got "
                                f"{value!r}")
        self.tracking, self.avoidance, self.key = tracking, avoidance, key
        self.margin = check.real("margin", margin, 0.0, unit="rad")
        self.hold = check.integer("hold", hold, lo=0)
        self._left = 0                       # steps the avoidance command still holds control

    def __repr__(self) -> str:
        return f"ObstacleSelection(margin={self.margin!r}, hold={self.hold!r})"

    def reset(self, rng=None) -> None:
        """A new episode: no hold in force."""
        self._left = 0

    def select(self, commands: Mapping[str, Command], observation: Mapping[str, Any]) -> str:
        """The pathway Algorithm 3 lets steer for these commands and this observation."""
        for name in (self.tracking, self.avoidance):
            if name not in commands:
                raise ValueError(f"ObstacleSelection needs commands from a pathway named "
                                 f"{name!r}, the stack has {sorted(commands)}")
        if self.key not in observation:
            raise ValueError(f"ObstacleSelection reads observation[{self.key!r}], which the task "
                             f"does not observe (it observes {sorted(observation)})")
        a, b = commands[self.tracking].bias, commands[self.avoidance].bias
        detected = bool(observation[self.key])
        if not detected:
            self._left = 0
        elif self._left > 0:
            self._left -= 1
            return self.avoidance
        choice = choose_angle(0.0 if a is None else a, 0.0 if b is None else b, detected,
                              self.margin)
        if choice == "tracking":
            return self.tracking
        self._left = self.hold
        return self.avoidance


class TrackingFirst:
    """A selection that always lets the tracking pathway steer (the avoidance network still
    runs and learns, but never acts): the stack of the tracking network alone."""

    def __init__(self, tracking: str = "tracking") -> None:
        self.tracking = str(tracking)

    def select(self, commands, observation) -> str:
        if self.tracking not in commands:
            raise ValueError(f"TrackingFirst needs a pathway named {self.tracking!r}, the stack "
                             f"has {sorted(commands)}")
        return self.tracking


#: Selection stages by name (:func:`make_selection`).
SELECTIONS: dict[str, Callable[[], Any]] = {"algorithm 3": ObstacleSelection,
                                             "tracking": TrackingFirst}


def make_selection(selection="algorithm 3", margin: float = 0.0, hold: int = 0):
    """A selection stage: a name of :data:`SELECTIONS` or an object with ``select``.

    Args:
        selection: the name or the stage.
        margin: rad ≥ 0, the threshold of ``"algorithm 3"`` (:func:`choose_angle`); only that
            name takes one.
        hold: control steps ≥ 0 the avoidance command keeps control once taken
            (:class:`ObstacleSelection`); only ``"algorithm 3"`` takes one.

    Raises:
        ValueError: an unknown name; a negative margin or hold, or a nonzero one for another
            selection.
    """
    m = check.real("margin", margin, 0.0, unit="rad")
    h = check.integer("hold", hold, lo=0)
    named = isinstance(selection, str) and selection == "algorithm 3"
    if m and not named:
        raise ValueError(f"margin applies to the 'algorithm 3' selection only, got margin "
                         f"{margin!r} with selection {selection!r}")
    if h and not named:
        raise ValueError(f"hold applies to the 'algorithm 3' selection only, got hold "
                         f"{hold!r} with selection {selection!r}")
    if isinstance(selection, str):
        if selection not in SELECTIONS:
            raise ValueError(f"selection must be one of {sorted(SELECTIONS)} or a stage with "
                             f"select(commands, observation), got {selection!r}")
        if named:
            return SELECTIONS[selection](margin=m, hold=h)
        return SELECTIONS[selection]()
    if not hasattr(selection, "select"):
        raise TypeError(f"selection must be a name or have select(commands, observation), got "
                        f"{type(selection).__name__}")
    return selection
