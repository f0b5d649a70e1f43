"""Tracking with obstacle avoidance: two sub-networks and a selector (thesis §6.4).

The loop of Fig. 6.1 with two pathways side by side in one 50 ms control step:

    camera ─► red-target mask ─► 4×16 rates ─► target-following R-STDP net ─► decoder ─► α_tf ┐
    4 side proximity rays ─► x = 1 − d/d_max (Algorithm 1) ─► IF input neurons (Fig. 5.5) ─►  ├─► selection
        "coward" R-STDP net (each output hears only the opposite side) ─► decoder ─► β_oa      ┘  (Algorithm 3)
    ─► radius limit ─► speed stage ─► CPG ─► joints ─► physics

- **Sensors** (§6.4.2, Fig. 6.12, Table A.4): the five rays of
  :class:`~snakelab.sim2d.ProximitySensors`, 0.1–1 m. The four side rays feed the avoidance
  network and decide whether an obstacle is detected; the forward ray is read and recorded but
  not fed (the thesis uses it for the distance to the target; here the speed stage reads that
  distance from the camera, as in the tracking task).
- **Coward wiring** (§6.4.4.2, Braitenberg): the left output neuron is connected only to the
  right sensors and the right output only to the left ones. :class:`CowardNetwork` builds this
  from two :class:`~snakelab.snn.RSTDPNetwork` s, one per output, each with the inputs it is
  allowed: a forbidden synapse does not exist, so its weight is 0 through any training
  (:attr:`CowardNetwork.weights` shows the (sensors × 2) matrix with those zeros). Weights in
  [0, 3000] pA, initial U(500, 501) pA, λ = 0.0015, τ_c = 1 s, τ_n = 200 ms (Table A.4).
- **Reward** (Algorithm 2): event based. During an episode both outputs get 0. At its end,
  only an output whose inputs saw an obstacle within the last ``evade_window`` control steps
  gets a reward: +1 if the episode ended in a collision (it should turn away sooner), −1 if it
  ended because the target was lost (it turned away too much), 0 otherwise. The window is
  2 s by default: the 1 s (20 steps) the target must stay out of view before it counts as lost,
  plus the eligibility trace's τ_c = 1 s, the time over which the reward can still credit the
  synapses that caused the loss. The terminal reward reaches the network after the episode, in
  1 s of silent input (5 τ_n, the dopamine is then spent): :meth:`CowardNetwork.deliver`. It
  carries the dopamine of a whole episode (:func:`terminal_dopamine`): λ·r·T for an episode of
  T control steps, as much as the reward r given at every step of the episode would carry. With
  one step's λ·r (``AvoidanceParams(terminal_dopamine="step")``) a rewarded episode moves a
  weight by less than 1 pA against Table A.4's 500 pA start, and 20,000 steps of training
  leave the network as it began (docs/conventions.md#avoidance).
- **Collisions** come from the physics: a ``begin`` contact between any module and any wall
  or obstacle (:meth:`snakelab.sim2d.World.collisions`), counted per episode.
- **Selection** (Algorithm 3, :class:`ObstacleSelection`): with an obstacle detected, the
  tracking command wins when it has the same sign and a larger magnitude than the avoidance
  command; otherwise the avoidance command wins; without obstacles the tracking command. A
  ``margin`` ≥ 0 (default 0, the rule as stated) makes the tracking command need a magnitude
  larger by more than the margin.
- **Training** (§6.4.1): the thesis trains the two networks one after the other, each in its own
  scene — the target-following network in the obstacle-free scene of Fig. 6.13(a), then the
  avoidance network in the obstacle scenes of Fig. 6.13(b) while the target-following network
  steers. Here the target-following network is by default the one shipped in
  ``data/tracking_network.npz`` (trained on the sine of §6.3), frozen, and only the avoidance
  network learns, in two mirrored pairs of scenes (:func:`training_scenes`): the obstacle in
  the follower's way at a bend (Fig. 6.13(b)) and a door right after a bend, its posts at the
  follower's sides (§6.4.4.3), with equal time on each: each episode runs in the scene trained
  on least so far.

Units: m, s, rad; weights in pA; spike counts per 50 ms control step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from snakelab import _validate as check
from snakelab.tasks.runner import SceneTask
from snakelab.tasks.stack import Command
from snakelab.tasks.tracking import OffsetTeacher, apparent_distance, target_offset

__all__ = ["AvoidanceEvaluation", "AvoidanceParams", "AvoidanceTraining",
           "CowardNetwork", "ObstacleSelection", "ProximityInput", "SELECTIONS",
           "SHIPPED_AVOIDANCE", "TrackingFirst", "TrackingWithAvoidance", "avoidance_network",
           "avoidance_stack", "check_scene", "choose_angle", "coward_mask", "evaluate_avoidance",
           "hand_wired_network", "heading_error", "load_avoidance", "load_shipped_avoidance",
           "door_training_scenes", "make_selection", "obstacle_reward", "obstacle_training_scenes",
           "run_training", "training_scenes",
           "save_avoidance", "terminal_dopamine", "train_avoidance", "training_environment"]

#: Indices of the side sensors in :class:`~snakelab.sim2d.ProximitySensorParams`' default order
#: (left front, left rear, forward, right front, right rear).
LEFT_SENSORS = (0, 1)
RIGHT_SENSORS = (3, 4)


# --------------------------------------------------------------------------------------------
# Algorithm 2 and Algorithm 3
# --------------------------------------------------------------------------------------------
def obstacle_reward(termination: str | None, detected) -> np.ndarray:
    """The obstacle reward of Algorithm 2 for the two outputs (left, right) at an episode's end.

    Args:
        termination: why the episode ended: ``"collision"``, ``"target lost"``, anything else
            (step limit, path end) or ``None`` (not ended: no reward).
        detected: (2,) bools, whether each output's inputs saw an obstacle (the left output
            hears the right sensors and vice versa).

    Returns:
        (2,) rewards: +1 for a collision, −1 for a lost target, to the outputs that saw an
        obstacle; 0 elsewhere.
    """
    det = np.asarray(detected, dtype=bool).reshape(-1)
    if det.shape != (2,):
        raise ValueError(f"detected must hold 2 flags (left, right output), got shape {det.shape}")
    value = {"collision": 1.0, "target lost": -1.0}.get(termination, 0.0)
    return np.where(det, value, 0.0)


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
    """
    a = check.real("alpha_tf", alpha_tf, unit="rad")
    b = check.real("beta_oa", beta_oa, unit="rad")
    m = check.real("margin", margin, 0.0, unit="rad")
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
    """

    def __init__(self, tracking: str = "tracking", avoidance: str = "avoidance",
                 key: str = "obstacle", margin: float = 0.0) -> None:
        for name, value in (("tracking", tracking), ("avoidance", avoidance), ("key", key)):
            if not isinstance(value, str):
                raise TypeError(f"{name} must be a str (a pathway or observation name), got "
                                f"{value!r}")
        self.tracking, self.avoidance, self.key = tracking, avoidance, key
        self.margin = check.real("margin", margin, 0.0, unit="rad")

    def select(self, commands: Mapping[str, Command], observation: Mapping[str, Any]) -> str:
        for name in (self.tracking, self.avoidance):
            if name not in commands:
                raise ValueError(f"ObstacleSelection needs commands from a pathway named "
                                 f"{name!r}, the stack has {sorted(commands)}")
        if self.key not in observation:
            raise ValueError(f"ObstacleSelection reads observation[{self.key!r}], which the task "
                             f"does not observe (it observes {sorted(observation)})")
        a, b = commands[self.tracking].bias, commands[self.avoidance].bias
        choice = choose_angle(0.0 if a is None else a, 0.0 if b is None else b,
                              bool(observation[self.key]), self.margin)
        return self.tracking if choice == "tracking" else self.avoidance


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


def make_selection(selection="algorithm 3", margin: float = 0.0):
    """A selection stage: a name of :data:`SELECTIONS` or an object with ``select``.

    Args:
        selection: the name or the stage.
        margin: rad ≥ 0, the threshold of ``"algorithm 3"`` (:func:`choose_angle`); only that
            name takes one.

    Raises:
        ValueError: an unknown name; a negative margin, or a nonzero one for another selection.
    """
    m = check.real("margin", margin, 0.0, unit="rad")
    if m and not (isinstance(selection, str) and selection == "algorithm 3"):
        raise ValueError(f"margin applies to the 'algorithm 3' selection only, got margin "
                         f"{margin!r} with selection {selection!r}")
    if isinstance(selection, str):
        if selection not in SELECTIONS:
            raise ValueError(f"selection must be one of {sorted(SELECTIONS)} or a stage with "
                             f"select(commands, observation), got {selection!r}")
        return SELECTIONS[selection](margin=m) if m else SELECTIONS[selection]()
    if not hasattr(selection, "select"):
        raise TypeError(f"selection must be a name or have select(commands, observation), got "
                        f"{type(selection).__name__}")
    return selection


# --------------------------------------------------------------------------------------------
# the avoidance network
# --------------------------------------------------------------------------------------------
def _stdp():
    from snakelab.snn import RSTDPParams

    return RSTDPParams(W_min=0.0, W_max=3000.0, reward_factor=0.0015)


def coward_mask(n_sensors: int = 5, left=LEFT_SENSORS, right=RIGHT_SENSORS) -> np.ndarray:
    """(n_sensors, 2) bool: which sensor reaches which output (0 left, 1 right).

    The left output hears the right sensors, the right output the left sensors (Braitenberg's
    coward); a sensor on neither side (the forward ray) reaches no output.
    """
    n = check.integer("n_sensors", n_sensors, lo=1)
    m = np.zeros((n, 2), dtype=bool)
    for name, side, col in (("right", right, 0), ("left", left, 1)):
        for i in side:
            k = check.integer(f"{name} sensor index", i, lo=0, hi=n - 1)
            m[k, col] = True
    if np.any(m[:, 0] & m[:, 1]):
        raise ValueError("a sensor cannot be on both sides")
    if not m[:, 0].any() or not m[:, 1].any():
        raise ValueError("each side needs at least one sensor")
    return m


class CowardNetwork:
    """The obstacle-avoidance SNN of §6.4.4.2: proximity inputs → 2 LIF outputs, each output
    connected only to the sensors of the opposite side (:func:`coward_mask`).

    The inputs are integrate-and-fire neurons (Fig. 5.5, :class:`snakelab.coding.ProximityEncoder`)
    driven by x = 1 − d/d_max (Algorithm 1); their spikes reach each output through R-STDP
    synapses. Built from one :class:`~snakelab.snn.RSTDPNetwork` per output holding only its
    allowed inputs, so a forbidden weight does not exist and stays 0.

    Args:
        mask: (n_sensors, 2) bool connection mask (default :func:`coward_mask`).
        w_init: (low, high) for U(low, high) pA (Table A.4: (500, 501)) or an (n_sensors, 2)
            array (its forbidden entries must be 0).
        rng: seed or generator of the initial weights.
        plastic: ``False`` freezes the weights.
        encoder: :class:`~snakelab.coding.ProximityEncoderParams` of the input neurons
            (its ``d_max`` is ignored: the inputs are already x ∈ [0, 1]).
        stdp: synapse parameters (default Table A.4's).
    """

    def __init__(self, mask=None, w_init=(500.0, 501.0), rng=0, plastic: bool = True,
                 encoder=None, stdp=None) -> None:
        from dataclasses import replace

        from snakelab.coding import ProximityEncoder, ProximityEncoderParams
        from snakelab.snn import RSTDPNetwork, RSTDPParams

        self.mask = coward_mask() if mask is None else np.asarray(mask, dtype=bool)
        if self.mask.ndim != 2 or self.mask.shape[1] != 2:
            raise ValueError(f"mask must have shape (n_sensors, 2), got {self.mask.shape}")
        self.stdp = stdp if stdp is not None else _stdp()
        if not isinstance(self.stdp, RSTDPParams):
            raise TypeError(f"stdp must be RSTDPParams, got {type(self.stdp).__name__}")
        rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(
            check.integer("rng", rng, lo=0))
        self.n_inputs, self.n_outputs = self.mask.shape[0], 2
        self.plastic = bool(plastic)
        if isinstance(w_init, tuple) and len(w_init) == 2 and np.ndim(w_init[0]) == 0:
            lo, hi = (check.real("w_init low", w_init[0], unit="pA"),
                      check.real("w_init high", w_init[1], unit="pA"))
            full = np.where(self.mask, rng.uniform(lo, hi, size=self.mask.shape), 0.0)
        else:
            full = check.array("w_init", w_init, self.mask.shape)
            if np.any(full[~self.mask] != 0):
                raise ValueError("w_init must be 0 where the mask forbids a connection (an output "
                                 "hears only the opposite side's sensors)")
        self._inputs = [np.flatnonzero(self.mask[:, j]) for j in range(2)]
        self.nets = [RSTDPNetwork(len(idx), 1, stdp=self.stdp, w_init=full[idx, j:j + 1].copy(),
                                  rng=rng, plastic=self.plastic)
                     for j, idx in enumerate(self._inputs)]
        p = encoder if encoder is not None else ProximityEncoderParams()
        self.encoder = ProximityEncoder(self.n_inputs, replace(p, d_max=1.0))

    @property
    def lif(self):
        return self.nets[0].lif

    @property
    def weights(self) -> np.ndarray:
        """(n_sensors, 2) weights, pA; 0 where the mask forbids a connection (a copy)."""
        w = np.zeros(self.mask.shape)
        for j, (idx, net) in enumerate(zip(self._inputs, self.nets)):
            w[idx, j] = net.weights[:, 0]
        return w

    @weights.setter
    def weights(self, value) -> None:
        w = check.array("weights", value, self.mask.shape)
        if np.any(w[~self.mask] != 0):
            raise ValueError("weights must be 0 where the mask forbids a connection")
        for j, (idx, net) in enumerate(zip(self._inputs, self.nets)):
            net.weights = w[idx, j:j + 1]

    def reset(self, rng=None) -> None:
        """Input membranes back to 0 at an episode start (the synapses keep what they learned)."""
        self.encoder.reset()

    def _spikes(self, x) -> np.ndarray:
        v = check.array("x", x, (self.n_inputs,))
        if np.any((v < 0) | (v > 1)):
            raise ValueError(f"x must lie in [0, 1] (Algorithm 1), got {x!r}")
        return self.encoder.encode(1.0 - v)           # d/d_max = 1 − x

    def step(self, x, reward=None) -> np.ndarray:
        """One control step.

        Args:
            x: (n_sensors,) inputs of Algorithm 1 in [0, 1] (0: nothing in range).
            reward: ``None`` or (2,) rewards (left, right output).

        Returns:
            (2,) spike counts of the left and right outputs.
        """
        spikes = self._spikes(x)
        r = None if reward is None else check.array("reward", reward, (2,))
        return np.array([int(net.step_spikes(spikes[:, idx], None if r is None else r[j:j + 1])[0])
                         for j, (idx, net) in enumerate(zip(self._inputs, self.nets))])

    def deliver(self, reward, seconds: float = 1.0) -> None:
        """Give a reward after the episode: write it, then run ``seconds`` of silent input, so
        the dopamine (τ_n = 200 ms) acts on the eligibility the episode left behind."""
        r = check.array("reward", reward, (2,))
        if not self.plastic or not np.any(r):
            return
        n = max(1, int(round(check.real("seconds", seconds, 0.0, 60.0, lo_open=True, unit="s")
                             / (self.nets[0].step_ms / 1000.0))))
        for j, (idx, net) in enumerate(zip(self._inputs, self.nets)):
            silent = np.zeros((net.step_steps, len(idx)), dtype=np.int64)
            net.step_spikes(silent, r[j:j + 1])
            for _ in range(n - 1):
                net.step_spikes(silent, np.zeros(1))


def avoidance_network(seed: int | np.random.Generator = 0, plastic: bool = True, weights=None):
    """The avoidance network of Table A.4 (a fresh U(500, 501) pA start, or ``weights``)."""
    return CowardNetwork(w_init=(500.0, 501.0) if weights is None else weights, rng=seed,
                         plastic=plastic)


def hand_wired_network(weight: float = 3000.0, seed: int = 0) -> CowardNetwork:
    """A frozen coward network with every allowed weight at ``weight`` pA (default the maximum of
    Table A.4): the hand-wired Braitenberg vehicle that turns away from any obstacle as hard as
    its synapses allow — where the +1 reward alone pushes the network (a +1 raises a weight
    whose eligibility is positive, which is the usual case near an obstacle)."""
    w = check.real("weight", weight, 0.0, 3000.0, unit="pA")
    seed = check.integer("seed", seed, lo=0)
    return CowardNetwork(w_init=np.where(coward_mask(), w, 0.0), rng=seed, plastic=False)


class ProximityInput:
    """The pathway's encoder: Algorithm 1, x = 1 − d/d_max of each reading (0 when nothing is in
    range), for the IF input neurons of :class:`CowardNetwork`.

    Args:
        d_max: m, the sensor range (> 0).
        key: the observation entry holding the distances.
    """

    def __init__(self, d_max: float = 1.0, key: str = "proximity") -> None:
        self.d_max = check.real("d_max", d_max, 0.0, 1e3, lo_open=True, unit="m")
        self.key = key

    def encode(self, observation) -> np.ndarray:
        from snakelab.coding.encoders import proximity_input

        return proximity_input(observation[self.key], self.d_max)


# --------------------------------------------------------------------------------------------
# scenes
# --------------------------------------------------------------------------------------------
def check_scene(world, start_pose, snake=None, duration: float | None = None,
                clearance: float = 0.05) -> None:
    """Check that a scene can be run: the snake's body at ``start_pose`` and the target's path
    clear of every wall and obstacle.

    Args:
        world: the scene (without a snake).
        start_pose: (x, y, yaw) of the head; the body lies straight behind it.
        snake: the robot's parameters (:class:`~snakelab.sim2d.SnakeParams`; default robot).
        duration: s of the target's path to check (default its whole ``duration``, else 120 s).
        clearance: m of free room required around the body and the ball.

    Raises:
        ValueError: naming what overlaps what, and where.
    """
    import pymunk

    from snakelab.sim2d import SnakeParams

    p = snake if snake is not None else SnakeParams()
    x, y, yaw = check.array("start_pose", start_pose, (3,))
    cl = check.real("clearance", clearance, 0.0, 10.0, unit="m")
    space, flt = world.space, pymunk.ShapeFilter()

    def hit(xy, r):
        for q in space.point_query((float(xy[0]), float(xy[1])), r, flt):
            oid = getattr(q.shape, "object_id", None)
            if oid is not None:
                return oid
        return None

    # the body: head front to tail end, every 5 cm
    s = np.arange(-(p.n_modules - 0.5) * p.module_length, 0.5 * p.module_length + 1e-9, 0.05)
    for si in s:
        pt = (x + si * math.cos(yaw), y + si * math.sin(yaw))
        oid = hit(pt, p.module_width / 2 + cl)
        if oid is not None:
            raise ValueError(f"start_pose {tuple(map(float, (x, y, yaw)))} puts the snake's body "
                             f"into {type(world.objects[oid]).__name__.lower()} {oid} of the scene "
                             f"{world.name!r} at ({pt[0]:.2f}, {pt[1]:.2f}) m")
    ball = world.target
    if ball is None:
        raise ValueError(f"the scene {world.name!r} has no target to follow")
    if duration is None:
        duration = getattr(ball.path, "duration", None) or 120.0
    for t in np.arange(0.0, float(duration) + 1e-9, 0.1):
        xy = ball.position(t)
        oid = hit(xy, ball.radius + cl)
        if oid is not None:
            raise ValueError(f"the target's path runs into {type(world.objects[oid]).__name__.lower()} "
                             f"{oid} of the scene {world.name!r} at t = {t:.1f} s, "
                             f"({xy[0]:.2f}, {xy[1]:.2f}) m")


def obstacle_training_scenes() -> tuple[Callable, Callable]:
    """The mirrored pair of Fig. 6.13(b) (§6.4.1): an obstacle where the follower cuts a bend."""
    from snakelab.tasks.scenes import obstacle_training

    return (lambda: obstacle_training(mirrored=False), lambda: obstacle_training(mirrored=True))


def door_training_scenes() -> tuple[Callable, Callable]:
    """The mirrored pair of :func:`~snakelab.tasks.scenes.door_training`: a door right after a
    bend, its posts at the follower's sides (§6.4.4.3)."""
    from snakelab.tasks.scenes import door_training

    return (lambda: door_training(mirrored=False), lambda: door_training(mirrored=True))


def training_scenes() -> tuple[Callable, ...]:
    """The scenes the avoidance network trains in by default: both mirrored pairs,
    :func:`obstacle_training_scenes` (an obstacle in the follower's way) and
    :func:`door_training_scenes` (obstacles at its sides), equal time on each (§6.4.1; see
    docs/conventions.md#avoidance)."""
    return obstacle_training_scenes() + door_training_scenes()


# --------------------------------------------------------------------------------------------
# the task
# --------------------------------------------------------------------------------------------
def heading_error(head_pose, target_xy) -> float:
    """rad in [0, π]: the angle between the head's heading and the direction to the target
    (Fig. 6.18)."""
    x, y, yaw = head_pose
    a = math.atan2(target_xy[1] - y, target_xy[0] - x) - yaw
    return abs(math.atan2(math.sin(a), math.cos(a)))


#: How much dopamine the terminal reward carries (:attr:`AvoidanceParams.terminal_dopamine`).
TERMINAL_DOPAMINE = ("episode", "step")


@dataclass(frozen=True)
class AvoidanceParams:
    """Parameters of the tracking-with-avoidance task (thesis §6.4, Table A.4).

    Attributes:
        sensor_range: m, d_max of the proximity sensors (Table A.4: 1).
        min_range: m, closer readings read this (Table A.4: 0.1).
        lost_steps: control steps out of view that count as the target lost (20, as in §6.3).
        evade_window: control steps before the end in which a side's sensors must have seen an
            obstacle for its output to be rewarded (40 = 2 s; see the module docstring).
        end_on_collision: a collision ends the episode (training); ``False`` counts collisions
            and runs on (evaluation).
        tail: s the episode runs on after the target has reached the end of its path.
        max_steps: a step limit (``None``: the path's duration plus ``tail``).
        gamma: steepness of the tracking reward (eq. 6.3; for a plastic tracking network).
        control_period: s (Table A.2: 0.05).
        balanced: run each episode in the scene trained on least so far (§6.4.1); ``False``:
            the scenes in turn.
        terminal_dopamine: how much dopamine Algorithm 2's terminal reward r carries:
            ``"episode"`` (default) λ·r·T, as much as a reward r given at each of the episode's
            T control steps would carry; ``"step"`` λ·r, one control step's. See
            docs/conventions.md#avoidance.
    """

    sensor_range: float = 1.0
    min_range: float = 0.1
    lost_steps: int = 20
    evade_window: int = 40
    end_on_collision: bool = True
    tail: float = 5.0
    max_steps: int | None = None
    gamma: float = 8.0
    control_period: float = 0.05
    balanced: bool = True
    terminal_dopamine: str = "episode"

    def __post_init__(self) -> None:
        check.real("sensor_range", self.sensor_range, 0.0, 100.0, lo_open=True, unit="m")
        check.real("min_range", self.min_range, 0.0, self.sensor_range, hi_open=True, unit="m")
        check.integer("lost_steps", self.lost_steps, lo=1)
        check.integer("evade_window", self.evade_window, lo=1)
        check.real("tail", self.tail, 0.0, 1e4, unit="s")
        if self.max_steps is not None:
            check.integer("max_steps", self.max_steps, lo=1)
        check.real("gamma", self.gamma, 0.0, 1e3, lo_open=True)
        check.real("control_period", self.control_period, 0.0, 10.0, lo_open=True, unit="s")
        if self.terminal_dopamine not in TERMINAL_DOPAMINE:
            raise ValueError(f"terminal_dopamine must be one of {TERMINAL_DOPAMINE}, got "
                             f"{self.terminal_dopamine!r}")
        for name in ("end_on_collision", "balanced"):
            if not isinstance(getattr(self, name), bool):
                raise TypeError(f"{name} must be a bool, got {getattr(self, name)!r}")


class TrackingWithAvoidance(SceneTask):
    """Target tracking among obstacles (thesis §6.4) on the planar snake.

    Observes what the tracking task observes (camera image, target mask, offset d, apparent
    distance, the target's true position) and the proximity readings, which side saw an
    obstacle, whether one is detected, the heading error and the collisions so far.

    Args:
        scenes: functions returning a fresh scene each (a :class:`~snakelab.sim2d.World` with a
            target and no snake, its start pose in ``extras["start_pose"]``); default the
            two mirrored pairs of :func:`training_scenes`. Each is built once here and
            checked (:func:`check_scene`).
        params: :class:`AvoidanceParams`.
        camera: the head camera (default 64×64, 90°).
        snake: the robot's parameters.
        mask: the target-pixel function (default :func:`snakelab.sim2d.red_mask`).

    Raises:
        ValueError: a scene whose obstacles overlap the start pose or the target's path.
    """

    def __init__(self, scenes: Sequence[Callable] | Callable | None = None,
                 params: AvoidanceParams | None = None, camera=None, snake=None,
                 mask: Callable | None = None) -> None:
        from snakelab.sim2d import Camera, ProximitySensorParams, ProximitySensors, red_mask

        self.params = params if params is not None else AvoidanceParams()
        if not isinstance(self.params, AvoidanceParams):
            raise TypeError(f"params must be AvoidanceParams, got {type(self.params).__name__}")
        scenes = training_scenes() if scenes is None else scenes
        if callable(scenes):
            scenes = (scenes,)
        if isinstance(scenes, (str, bytes)) or not hasattr(scenes, "__iter__"):
            raise TypeError(f"scenes must be a function returning a World, or a sequence of "
                            f"them, got {type(scenes).__name__}")
        self.scenes = tuple(scenes)
        if not self.scenes or not all(callable(s) for s in self.scenes):
            raise TypeError("scenes must be a function returning a World, or a sequence of them")
        for i, s in enumerate(self.scenes):
            w = s()
            try:
                check_scene(w, w.extras.get("start_pose", (0.0, 0.0, 0.0)), snake)
            except ValueError as exc:
                raise ValueError(f"scenes[{i}] cannot be run: {exc}") from exc
        self.camera = camera if camera is not None else Camera()
        self.mask = mask if mask is not None else red_mask
        p = self.params
        self.proximity = ProximitySensors(ProximitySensorParams(min_range=p.min_range,
                                                                max_range=p.sensor_range))
        self.steps_per_scene = np.zeros(len(self.scenes), dtype=int)
        self.scene_index = 0
        self.episodes_started = 0
        super().__init__(self._build, sensors={}, control_period=p.control_period, snake=snake)

    def _build(self):
        return self.scenes[self.scene_index]()

    def initialize_episode(self, rng):
        n = len(self.scenes)
        if self.params.balanced:
            self.scene_index = int(np.argmin(self.steps_per_scene))
        else:
            self.scene_index = self.episodes_started % n
        self.episodes_started += 1
        world = super().initialize_episode(rng)
        duration = getattr(world.target.path, "duration", None) or 120.0
        p = self.params
        self.max_steps = p.max_steps or int(round((duration + p.tail) / p.control_period))
        self.teacher = OffsetTeacher(p.gamma)
        self._steps = 0
        self._seen = np.full(2, -10**9)           # last step each output's inputs saw an obstacle
        self._stats = dict(errors=[], lost_at=None, collisions=[], path=0.0, last_xy=None,
                           evading=0)
        self.terminal_reward = np.zeros(2)
        return world

    def observe(self, body) -> dict[str, Any]:
        pose = body.head_pose
        world = body.world
        image = self.camera.render(world, pose)
        mask = self.mask(image)
        d = target_offset(mask)
        target = world.target_xy
        prox = self.proximity.read(world, pose)
        near = prox < self.params.sensor_range
        seen = np.array([near[list(RIGHT_SENSORS)].any(), near[list(LEFT_SENSORS)].any()])
        self._seen[seen] = self._steps
        st = self._stats
        err = heading_error(pose, target)
        st["errors"].append(err)
        if st["last_xy"] is not None:
            st["path"] += float(np.hypot(*(pose[:2] - st["last_xy"])))
        st["last_xy"] = pose[:2].copy()
        hits = world.collisions()
        for c in hits[len(st["collisions"]):]:
            xy = body.snake.positions[c.module]
            st["collisions"].append((c.t, c.module, c.object_id, float(xy[0]), float(xy[1])))
        return {"time": body.time, "head_pose": pose, "image": image, "mask": mask, "offset": d,
                "distance": apparent_distance(mask, world.target.radius, self.camera.params.fov),
                "target": target, "true_distance": float(np.hypot(*(target - pose[:2]))),
                "proximity": prox, "obstacle_sides": seen, "obstacle": bool(seen.any()),
                "heading_error": err, "collisions": len(st["collisions"])}

    def rewards(self, body, observation) -> dict[str, Any]:
        # Algorithm 2: nothing during the episode; the terminal reward is delivered after it
        return {"tracking": self.teacher.reward(observation["offset"]), "avoidance": np.zeros(2)}

    def termination(self, body, observation) -> str | None:
        p, k = self.params, self._steps
        self._steps += 1
        self.steps_per_scene[self.scene_index] += 1
        reason = None
        if p.end_on_collision and observation["collisions"] > 0:
            reason = "collision"
        elif self.teacher.lost >= p.lost_steps:
            self._stats["lost_at"] = k
            reason = "target lost"
        elif k >= self.max_steps:
            reason = "step limit"
        if reason is not None:
            detected = (k - self._seen) <= p.evade_window
            self.terminal_reward = obstacle_reward(reason, detected)
        return reason

    def metrics(self, record, body) -> dict[str, Any]:
        """Per episode: the heading error every control step (rad) and its mean, the collisions
        (count and (t, module, object id, x, y) of each), the step at which the target was
        lost (``None``: kept), the scene index, the head's path length (m) and the terminal
        reward of Algorithm 2 (left, right output)."""
        st = self._stats
        e = np.asarray(st["errors"])[:len(record.t)]     # the final observation was not acted on
        return {"heading_error": e, "mean_heading_error": float(e.mean()) if e.size else math.nan,
                "collisions": len(st["collisions"]), "collision_events": list(st["collisions"]),
                "lost_at": st["lost_at"], "kept": st["lost_at"] is None,
                "scene": self.scene_index, "path_length": st["path"],
                "terminal_reward": self.terminal_reward.copy()}


# --------------------------------------------------------------------------------------------
# the stack, training, evaluation
# --------------------------------------------------------------------------------------------
def avoidance_stack(tracking_network, avoidance_network=None, *, selection="algorithm 3",
                    learn_tracking: bool = False, learn_avoidance: bool = True,
                    sensor_range: float = 1.0, margin: float = 0.0):
    """The hierarchy of Fig. 6.1 with both pathways (the tracking stack of
    :func:`~snakelab.tasks.tracking.tracking_stack` plus the avoidance pathway and a selection).

    Args:
        tracking_network: the target-following network (64 inputs, 2 outputs).
        avoidance_network: a :class:`CowardNetwork`; ``None``: the tracking pathway alone.
        selection: a name of :data:`SELECTIONS` or a selection stage.
        learn_tracking, learn_avoidance: pass each pathway its reward.
        sensor_range: m, d_max of Algorithm 1 (as the task's ``sensor_range``).
        margin: rad ≥ 0, the threshold of the ``"algorithm 3"`` selection (:func:`choose_angle`).
    """
    from snakelab.tasks.stack import ControllerStack, Pathway, SteeringDecoderStage
    from snakelab.tasks.tracking import tracking_stack

    check.real("sensor_range", sensor_range, 0.0, 100.0, lo_open=True, unit="m")
    for name, net in (("tracking_network", tracking_network),
                      ("avoidance_network", avoidance_network)):
        if net is not None and not callable(getattr(net, "step", None)):
            raise TypeError(f"{name} must be a network with step(inputs, reward) -> counts, got "
                            f"{type(net).__name__}")
    if tracking_network is None:
        raise TypeError("tracking_network must be a network with step(inputs, reward) -> counts, "
                        "got None")
    base = tracking_stack(tracking_network, learn=learn_tracking)
    if avoidance_network is None:
        return base
    sel = make_selection(selection, margin)
    pathways = dict(base.pathways)
    pathways["avoidance"] = Pathway(ProximityInput(sensor_range), avoidance_network,
                                    SteeringDecoderStage(), learn=learn_avoidance)
    return ControllerStack(base.gait, pathways=pathways, selection=sel,
                           modulators=base.modulators)


def _shipped_tracking(seed: int):
    from snakelab.tasks.tracking import load_shipped

    return load_shipped(seed=seed)[0]


def _fresh_tracking(network, seed):
    """A frozen copy of a target-following :class:`~snakelab.snn.RSTDPNetwork` whose Poisson
    inputs start from ``seed`` (other networks as they are): the same seed gives the same run,
    whatever the network did before."""
    from snakelab.snn import RSTDPNetwork
    from snakelab.tasks.tracking import tracking_network as make_tracking

    if isinstance(network, RSTDPNetwork):
        return make_tracking(seed, plastic=False, weights=network.weights,
                             grid=(1, network.n_inputs))
    return network


@dataclass
class AvoidanceTraining:
    """The outcome of :func:`train_avoidance`.

    Attributes:
        network: the trained :class:`CowardNetwork` (still plastic).
        episodes: per episode: ``steps``, ``termination``, ``scene``, ``collisions``,
            ``reward`` (the terminal reward, left and right), ``mean_heading_error``.
        weights: (E + 1, n_sensors, 2) weights before training and after each episode, pA.
        steps_per_scene: control steps spent in each scene.
        seed: the seed.
    """

    network: Any
    episodes: list[dict]
    weights: np.ndarray
    steps_per_scene: np.ndarray
    seed: int

    @property
    def steps(self) -> int:
        return int(sum(e["steps"] for e in self.episodes))


def training_environment(seed: int = 0, *, tracking_network=None, network=None,
                         params: AvoidanceParams | None = None, scenes=None):
    """The environment :func:`train_avoidance` trains in (also timed by
    ``benchmarks/bench_tasks.py``): the task in the training scenes, the stack of both pathways
    with only the avoidance network learning, nothing recorded.

    Args:
        seed, tracking_network, network, params, scenes: as :func:`train_avoidance`.

    Returns:
        (environment, avoidance network).
    """
    from snakelab.tasks.record import RecordOptions
    from snakelab.tasks.runner import Environment

    seed = check.integer("seed", seed, lo=0)
    rng = np.random.default_rng(seed)
    params = params if params is not None else AvoidanceParams()
    net = network if network is not None else avoidance_network(rng)
    track_net = (_fresh_tracking(tracking_network, seed) if tracking_network is not None
                 else _shipped_tracking(seed))
    task = TrackingWithAvoidance(scenes, params)
    env = Environment(task, avoidance_stack(track_net, net, sensor_range=params.sensor_range),
                      record=RecordOptions.off(), seed=rng)
    return env, net


def terminal_dopamine(reward, steps: int, mode: str = "episode") -> np.ndarray:
    """The reward to write into the network at an episode's end (:meth:`CowardNetwork.deliver`).

    Args:
        reward: (2,) terminal rewards of Algorithm 2 (left, right output).
        steps: control steps the episode lasted, T ≥ 0.
        mode: ``"episode"``: r·T, the dopamine λ·r·T that a reward r held over the episode's T
            steps would have brought; ``"step"``: r (one control step's dopamine, λ·r).

    Returns:
        (2,) the reward handed to the synapses (their λ scales it).
    """
    r = check.array("reward", reward, (2,))
    t = check.integer("steps", steps, lo=0)
    if mode not in TERMINAL_DOPAMINE:
        raise ValueError(f"mode must be one of {TERMINAL_DOPAMINE}, got {mode!r}")
    return r * t if mode == "episode" else r.copy()


def run_training(env, network, steps: int, bar=None) -> list[dict]:
    """Train in ``env`` (from :func:`training_environment`) for ``steps`` control steps:
    episode after episode, each to its end or the budget, the terminal reward of Algorithm 2
    delivered to ``network`` after each (:meth:`CowardNetwork.deliver`).

    Returns:
        Per episode: ``steps``, ``termination``, ``scene``, ``collisions``, ``reward`` and
        ``mean_heading_error``, with the weights after it under ``"weights"``.
    """
    steps = check.integer("steps", steps, lo=1)
    eps, done = [], 0
    while done < steps:
        rec = env.run(steps=steps - done)
        m = rec.metrics
        network.deliver(terminal_dopamine(m["terminal_reward"], rec.steps,
                                          env.task.params.terminal_dopamine))
        done += max(rec.steps, 1)
        eps.append({"steps": rec.steps, "termination": rec.termination, "scene": m["scene"],
                    "collisions": m["collisions"], "reward": m["terminal_reward"].tolist(),
                    "mean_heading_error": m["mean_heading_error"], "weights": network.weights})
        if bar is not None:
            bar.update(min(max(rec.steps, 1), bar.total - bar.n))
            bar.set_postfix(episodes=len(eps), last=rec.termination)
    return eps


def train_avoidance(steps: int = 20_000, seed: int = 0, *, tracking_network=None,
                    network=None, params: AvoidanceParams | None = None, scenes=None,
                    progress: bool = False) -> AvoidanceTraining:
    """Train the avoidance network in the obstacle-training scenes (§6.4.1, Fig. 6.16).

    The target-following network steers as it is (default: the shipped tracking network,
    frozen); only the avoidance network learns, from the terminal reward of Algorithm 2,
    delivered after each episode (:meth:`CowardNetwork.deliver`).

    Args:
        steps: the budget of control steps (50 ms).
        seed: seed of the initial weights, the Poisson inputs of the tracking network and the
            episodes.
        tracking_network: the target-following network (default the shipped one), run as a
            fresh frozen copy seeded with ``seed``.
        network: an avoidance network to train further (default a fresh
            :func:`avoidance_network`).
        params: the task's parameters (default :class:`AvoidanceParams`).
        scenes: training scenes (default :func:`training_scenes`: both mirrored pairs).
        progress: a progress bar.
    """
    steps = check.integer("steps", steps, lo=1)
    seed = check.integer("seed", seed, lo=0)
    env, net = training_environment(seed, tracking_network=tracking_network, network=network,
                                    params=params, scenes=scenes)
    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=steps, desc="avoidance", unit="step", leave=False)
    w0 = net.weights
    try:
        eps = run_training(env, net, steps, bar)
    finally:
        if bar is not None:
            bar.close()
    weights = [w0] + [e.pop("weights") for e in eps]
    return AvoidanceTraining(net, eps, np.asarray(weights), env.task.steps_per_scene.copy(), seed)


@dataclass
class AvoidanceEvaluation:
    """One frozen run in a scene (:func:`evaluate_avoidance`).

    Attributes:
        record: the :class:`~snakelab.tasks.record.TaskRecord` (head poses, the selection of
            every step, the heading error, proximity readings and the target as sensors).
        heading_error: (T,) rad, every control step.
        mean_heading_error: rad.
        histogram: (counts, edges) of the heading error, 0 to π/2 in 30 bins (Fig. 6.18).
        collisions: begin contacts with walls or obstacles in the episode.
        kept: whether the target was never lost; lost_at: the step it was lost (``None``).
        avoidance_share: fraction of steps the avoidance command steered.
    """

    record: Any
    heading_error: np.ndarray
    mean_heading_error: float
    histogram: tuple[np.ndarray, np.ndarray]
    collisions: int
    kept: bool
    lost_at: int | None
    avoidance_share: float


def evaluate_avoidance(tracking_network=None, avoidance_network=None, *, scene=None,
                       seed: int = 0, selection="algorithm 3", sensor_range: float = 1.0,
                       record_body: bool = False, margin: float = 0.0) -> AvoidanceEvaluation:
    """Run frozen networks through a scene (default the unseen two rooms, Fig. 6.14), counting
    collisions without ending the episode; the episode ends when the target is lost or its
    path is done (plus 5 s).

    Args:
        tracking_network: the target-following network (default the shipped one), run as a
            fresh frozen copy seeded with ``seed``.
        avoidance_network: a :class:`CowardNetwork`, or ``None`` for the tracking network alone.
            Both networks run as fresh frozen copies of their weights seeded with ``seed``, so
            the same arguments give the same run.
        scene: a function returning the scene (default :func:`~snakelab.tasks.scenes.two_rooms`).
        seed: seed of the Poisson inputs.
        selection: the selection stage (name or object).
        sensor_range: m.
        record_body: keep the physics record (animations).
        margin: rad ≥ 0, the threshold of the ``"algorithm 3"`` selection (:func:`choose_angle`).
    """
    from snakelab.tasks.record import RecordOptions
    from snakelab.tasks.runner import Environment
    from snakelab.tasks.scenes import two_rooms

    seed = check.integer("seed", seed, lo=0)
    tn = tracking_network if tracking_network is not None else _shipped_tracking(seed)
    # fresh frozen copies seeded here: the same seed gives the same run, whatever the networks
    # did before (their Poisson inputs and membranes start anew)
    tn = _fresh_tracking(tn, seed)
    an = avoidance_network
    if isinstance(an, CowardNetwork):
        an = CowardNetwork(an.mask, w_init=an.weights, rng=seed, plastic=False,
                           encoder=an.encoder.params, stdp=an.stdp)
    params = AvoidanceParams(sensor_range=sensor_range, end_on_collision=False, balanced=False)
    task = TrackingWithAvoidance(scene if scene is not None else two_rooms, params)
    stack = avoidance_stack(tn, an, selection=selection, learn_avoidance=False,
                            sensor_range=sensor_range, margin=margin)
    env = Environment(task, stack, record=RecordOptions(
        body=record_body, sensors=("heading_error", "proximity", "target", "obstacle")), seed=seed)
    rec = env.run(steps=10**7)
    m = rec.metrics
    e = m["heading_error"]
    hist = np.histogram(e, bins=30, range=(0.0, math.pi / 2))
    share = float(np.mean(rec.selected == "avoidance")) if rec.selected.size else 0.0
    return AvoidanceEvaluation(rec, e, m["mean_heading_error"], hist, m["collisions"], m["kept"],
                               m["lost_at"], share)


# --------------------------------------------------------------------------------------------
# saved networks
# --------------------------------------------------------------------------------------------
#: The trained avoidance network shipped with the course (``data/`` of the repository), made by
#: the command stored in it (``snakelab train avoidance``; see ``data/README.md``).
SHIPPED_AVOIDANCE = Path(__file__).resolve().parents[2] / "data" / "avoidance_network.npz"


def save_avoidance(path, network: CowardNetwork, *, seed: int | None = None, command: str = "",
                   extra: dict | None = None) -> None:
    """Save a trained :class:`CowardNetwork` (weights, mask, synapse and input-neuron
    parameters, provenance) with :func:`~snakelab.tasks.tracking.save_trained` for the task
    ``"avoidance"``; load it with :func:`load_avoidance`.

    Args:
        path: the ``.npz`` file (written to a temporary file, then renamed).
        network: the network.
        seed, command: how it was made.
        extra: more JSON-able facts (training steps, episodes, terminations).

    Raises:
        TypeError: ``network`` is not a :class:`CowardNetwork`.
    """
    from dataclasses import asdict

    from snakelab.tasks.tracking import save_trained

    if not isinstance(network, CowardNetwork):
        raise TypeError(f"network must be a CowardNetwork, got {type(network).__name__}")
    save_trained(path, network, task="avoidance", seed=seed, command=command,
                 extra={"encoder": asdict(network.encoder.params), **(extra or {})})


def load_avoidance(path, *, plastic: bool = False, seed: int = 0):
    """Load an avoidance network saved by :func:`save_avoidance`.

    Args:
        path: the ``.npz`` file.
        plastic: ``False`` (default) freezes the weights.
        seed: seed of the network's random state.

    Returns:
        (network, meta): the :class:`CowardNetwork` and the saved provenance.

    Raises:
        FileNotFoundError: no such file.
        ValueError: not a snakelab trained-network file, a damaged one, another format version,
            a network for another task, no connection mask, not 2 outputs, or a weight where
            the mask has no synapse.
    """
    from snakelab.coding import ProximityEncoderParams
    from snakelab.snn import RSTDPParams
    from snakelab.tasks.tracking import read_trained

    seed = check.integer("seed", seed, lo=0)
    meta, arrays = read_trained(path, "avoidance")
    w, mask = arrays["weights"], arrays.get("mask")
    if mask is None or w.shape[1] != 2:
        raise ValueError(f"path {str(path)!r} is damaged: an avoidance network needs a connection "
                         f"mask and 2 outputs, got weights of shape {w.shape} and "
                         f"{'no' if mask is None else 'a'} mask")
    try:
        enc = ProximityEncoderParams(**meta["encoder"]) if "encoder" in meta else None
        net = CowardNetwork(mask, w_init=w, rng=seed, plastic=plastic, encoder=enc,
                            stdp=RSTDPParams(**meta["stdp"]))
    except (ValueError, TypeError, KeyError) as exc:
        raise ValueError(f"path {str(path)!r} is damaged: {exc}") from exc
    return net, meta


def load_shipped_avoidance(*, plastic: bool = False, seed: int = 0):
    """The shipped pair of networks: the tracking network
    (:data:`~snakelab.tasks.tracking.SHIPPED_NETWORK`) and the avoidance network trained with
    it (:data:`SHIPPED_AVOIDANCE`).

    Args:
        plastic: ``False`` (default) freezes both.
        seed: seed of the networks' random state (the tracking network's Poisson inputs).

    Returns:
        (tracking network, :class:`CowardNetwork`).

    Raises:
        FileNotFoundError: a file is not there (snakelab run outside its repository).
    """
    from snakelab.tasks.tracking import load_shipped

    tracking = load_shipped(plastic=plastic, seed=seed)[0]
    return tracking, load_avoidance(SHIPPED_AVOIDANCE, plastic=plastic, seed=seed)[0]
