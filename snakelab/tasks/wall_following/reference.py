"""A reference lap of the eight-shaped maze: the snake driven along the centre line (thesis §6.5).

Table 6.1 gives a "length of the covered track" for each lap, 163–172 m, but the thesis does not
say which point of the snake it follows or how. A lap that stays on the centre line (the
thesis's best, 2 m walls, has a mean of 0.005 m) tells the readings apart: the centre line is
160 m (§6.5.1), so a reading that gives 160 m for a centred lap cannot give Table 6.1's
169.48 m for the thesis's. :func:`centre_line_lap` drives the wall-following gait round the
maze with a pure-pursuit steering law on the centre line (no network, no camera) and
:func:`length_readings` measures the lap each way (docs/conventions.md#wall-following):

- ``head``: the raw head path (the gait's lateral oscillation included);
- ``head_period``: the head path averaged over one gait period
  (:func:`snakelab.tasks.wall_following.track_length`);
- ``com``: the raw path of the centre of mass (the mean of the module centres);
- ``middle``: the raw path of the middle module (module (M − 1)/2 of M).

The steering law is this package's: the bias C = l_e/N · κ (eq. 3.15 inverted, the radius
1/κ) for the pure-pursuit curvature κ = 2·sin α / L towards the centre-line point ``lookahead``
m ahead of the body's centre, α its bearing from the body axis (head minus tail). Its
``gain`` scales κ.

Units: m, rad, s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from snakelab import _validate as check

__all__ = ["LENGTH_READINGS", "CentreLineLap", "centre_line_lap", "length_readings"]

#: The readings of Table 6.1's "length of the covered track" (:func:`length_readings`).
LENGTH_READINGS = ("head", "head_period", "com", "middle")


@dataclass
class CentreLineLap:
    """A lap of :func:`centre_line_lap`.

    Attributes:
        positions: (T, M, 2) module centres after each of the T control steps, m (module 0
            the head).
        distance: (T + 1,) the head's signed distance to the centre line at the start and
            after each control step, m (+ left of travel).
        finished: whether the lap was finished; termination: why the run ended (``None``:
            ``max_steps`` ran out first).
        track_window: control steps of one gait period.
        centre_line: the maze's centre-line length, m.
        events: (T, H, W) int8 DVS event frames of the lap (``render=True``), else ``None``.
    """

    positions: np.ndarray
    distance: np.ndarray
    finished: bool
    termination: str | None
    track_window: int
    centre_line: float
    events: np.ndarray | None = None

    @property
    def error(self) -> float:
        """Mean |d| of the head, m."""
        return float(np.mean(np.abs(self.distance)))

    @property
    def mean(self) -> float:
        """Mean d of the head, m (+ left of travel)."""
        return float(np.mean(self.distance))


def _path(xy: np.ndarray) -> float:
    return float(np.hypot(*np.diff(xy, axis=0).T).sum())


def length_readings(positions, track_window: int) -> dict[str, float]:
    """The lap's length in each reading of :data:`LENGTH_READINGS`, m.

    Args:
        positions: (T, M, 2) module centres per control step, m (module 0 the head).
        track_window: control steps of one gait period (the head-period reading's window).
    """
    from snakelab.tasks.wall_following.task import track_length

    p = check.array("positions", positions, (None, None, 2))
    if p.shape[1] < 1:
        raise ValueError(f"positions must hold at least one module, got shape {p.shape}")
    return {"head": _path(p[:, 0]), "head_period": track_length(p[:, 0], track_window),
            "com": _path(p.mean(axis=1)), "middle": _path(p[:, (p.shape[1] - 1) // 2])}


class _PursuitEncoder:
    """Observation → the pure-pursuit bias (one number), read from the task's snake."""

    def __init__(self, task, lookahead: float, gain: float, effective_length: float,
                 n_joints: int) -> None:
        self.task, self.lookahead, self.gain = task, lookahead, gain
        self.scale = effective_length / n_joints
        self.positions: list[np.ndarray] = []
        self.events: list[np.ndarray] = []

    def reset(self, rng=None) -> None:
        self.positions, self.events = [], []

    def encode(self, observation) -> np.ndarray:
        maze, direction = self.task.maze, self.task.direction
        pos = self.task.world.snake.positions
        self.positions.append(pos)
        if observation.get("events") is not None:
            self.events.append(observation["events"])
        centre = pos.mean(axis=0)
        axis = pos[0] - pos[-1]
        yaw = math.atan2(axis[1], axis[0])
        arc = float(maze.progress(centre, 1)) * maze.length + direction * self.lookahead
        arc %= maze.length
        k = int(np.searchsorted(maze.arc0, arc, side="right") - 1)
        goal = maze.a[k] + (arc - maze.arc0[k]) * maze.u[k]
        rel = goal - centre
        alpha = (math.atan2(rel[1], rel[0]) - yaw + math.pi) % (2 * math.pi) - math.pi
        kappa = self.gain * 2.0 * math.sin(alpha) / self.lookahead
        return np.array([kappa * self.scale])


class _PassThrough:
    def step(self, rates, reward=None):
        return np.asarray(rates)


class _BiasDecoder:
    def decode(self, counts):
        from snakelab.tasks.stack import Command

        return Command(bias=float(np.asarray(counts).reshape(-1)[0]))


def centre_line_lap(wall_height: float = 2.0, direction: int = 1, *, params=None, gait=None,
                    lookahead: float = 3.0, gain: float = 1.0, render: bool = False,
                    max_steps: int | None = None) -> CentreLineLap:
    """Drive the snake one lap along the maze's centre line with the wall-following gait and
    a pure-pursuit steering law (module docstring), through the task's own episode rules
    (walls, finish line, radius limit [1, 25] m); no camera is rendered.

    Args:
        wall_height: m.
        direction: +1 or −1.
        params: the task (:class:`~snakelab.tasks.wall_following.WallFollowingParams`).
        gait: the gait (default the tracking gait, the task's).
        lookahead: m, the pursuit point's distance ahead along the centre line (> 0).
        gain: the pursuit curvature's factor (> 0).
        render: render the task's event camera and keep its frames (``events``).
        max_steps: stop after this many control steps (default the task's limit).
    """
    from snakelab.control import CPGController
    from snakelab.gait import effective_length
    from snakelab.tasks.runner import Environment
    from snakelab.tasks.stack import ControllerStack, Pathway
    from snakelab.tasks.common import RadiusLimit, tracking_gait
    from snakelab.tasks.wall_following.task import WallFollowing, WallFollowingParams

    look = check.real("lookahead", lookahead, 0.0, 100.0, lo_open=True, unit="m")
    g = check.real("gain", gain, 0.0, 100.0, lo_open=True)
    base = params if params is not None else WallFollowingParams()
    p = base.with_(wall_height=wall_height, direction=direction, alternate=False)
    gait = gait if gait is not None else tracking_gait()
    le = effective_length(gait.amplitude, gait.phase_lag, gait.n_joints, 0.35)

    class _Blind(WallFollowing):                 # the same task without rendering the DVS
        def observe(self, body):
            dvs_step, self.dvs.step = self.dvs.step, lambda world, pose: None
            try:
                return super().observe(body)
            finally:
                self.dvs.step = dvs_step

    if not isinstance(render, bool):
        raise TypeError(f"render must be a bool, got {render!r}")
    task = (WallFollowing if render else _Blind)(p, gait=gait)
    enc = _PursuitEncoder(task, look, g, le, gait.n_joints)
    stack = ControllerStack(CPGController(gait, follow_the_leader=False),
                            pathways={"centre line": Pathway(enc, _PassThrough(), _BiasDecoder(),
                                                             learn=False)},
                            modulators=[RadiusLimit(le, gait.n_joints)])
    from snakelab.tasks.record import RecordOptions

    rec = Environment(task, stack, record=RecordOptions(body=False, poses=False, stack=False),
                      seed=0).run(steps=p.max_steps if max_steps is None else
                                 check.integer("max_steps", max_steps, lo=1))
    m = rec.metrics
    return CentreLineLap(np.asarray(enc.positions), np.asarray(m["distance"]),
                         bool(m["finished"]), rec.termination, task.track_window,
                         task.maze.length, np.asarray(enc.events) if render else None)
