"""Tracking with obstacle avoidance, the controller: two sub-networks and a selector
(thesis §6.4, Algorithm 3, Table A.4).

The loop of Fig. 6.1 with two pathways side by side in one 50 ms control step:

    camera ─► red-target mask ─► 4×16 rates ─► target-following R-STDP net ─► decoder ─► α_tf ┐
    4 side proximity rays ─► x = 1 − d/d_max (Algorithm 1) ─► IF input neurons (Fig. 5.5) ─►  ├─► selection
        "coward" R-STDP net (each output hears only the opposite side) ─► decoder ─► β_oa      ┘  (Algorithm 3)
    ─► radius limit ─► speed stage ─► CPG ─► joints ─► physics

- **Coward wiring** (§6.4.4.2, Braitenberg): the left output neuron is connected only to the
  right sensors and the right output only to the left ones: a
  :class:`~snakelab.snn.MaskedRSTDPNetwork` with :func:`coward_mask`, and the integrate-and-fire
  input neurons of Fig. 5.5 in front of it (:class:`CowardNetwork`). Weights in [0, 3000] pA,
  initial U(500, 501) pA, λ = 0.0015, τ_c = 1 s, τ_n = 200 ms (Table A.4).
- **Selection** (Algorithm 3, :class:`~snakelab.tasks.avoidance.selection.ObstacleSelection`): with an obstacle detected, the
  tracking command wins when it has the same sign and a larger magnitude than the avoidance
  command; otherwise the avoidance command wins; without obstacles the tracking command. A
  ``margin`` ≥ 0 (default 0, the rule as stated) makes the tracking command need a magnitude
  larger by more than the margin.
- **Training** (§6.4.1): the thesis trains the two networks one after the other, each in its own
  scene — the target-following network in the obstacle-free scene of Fig. 6.13(a), then the
  avoidance network in the obstacle scenes of Fig. 6.13(b) while the target-following network
  steers. Here the target-following network is by default the shipped one (trained on the sine
  of §6.3), frozen, and only the avoidance network learns, in two mirrored pairs of scenes
  (:func:`~snakelab.tasks.avoidance.scenes.training_scenes`): the obstacle in the follower's way
  at a bend (Fig. 6.13(b)) and a door right after a bend, its posts at the follower's sides
  (§6.4.4.3), with equal time on each.

Units: m, s, rad; weights in pA; spike counts per 50 ms control step.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np

from snakelab import _validate as check
from snakelab.snn import io
from snakelab.snn.masked import MaskedRSTDPNetwork, trained_arrays, trained_meta
from snakelab.tasks.avoidance.scenes import LEFT_SENSORS, RIGHT_SENSORS
from snakelab.tasks.avoidance.selection import make_selection
from snakelab.tasks.avoidance.task import AvoidanceParams, TrackingWithAvoidance

__all__ = ["AvoidanceEvaluation", "AvoidanceTraining", "CowardNetwork", "avoidance_network",
           "avoidance_stack", "coward_mask", "evaluate_avoidance", "hand_wired_network",
           "shipped_pair", "train_avoidance", "training_environment"]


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


class CowardNetwork(MaskedRSTDPNetwork):
    """The obstacle-avoidance SNN of §6.4.4.2: proximity inputs → 2 LIF outputs, each output
    connected only to the sensors of the opposite side (:func:`coward_mask`).

    A :class:`~snakelab.snn.MaskedRSTDPNetwork` with integrate-and-fire input neurons in front
    (Fig. 5.5, :class:`snakelab.coding.ProximityEncoder`), driven by x = 1 − d/d_max
    (Algorithm 1). A forbidden weight does not exist and stays 0.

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
        from snakelab.coding import ProximityEncoder, ProximityEncoderParams
        from snakelab.snn import RSTDPParams

        mask = coward_mask() if mask is None else np.asarray(mask, dtype=bool)
        if mask.ndim != 2 or mask.shape[1] != 2:
            raise ValueError(f"mask must have shape (n_sensors, 2), got {mask.shape}")
        stdp = stdp if stdp is not None else _stdp()
        if not isinstance(stdp, RSTDPParams):
            raise TypeError(f"stdp must be RSTDPParams, got {type(stdp).__name__}")
        super().__init__(mask, w_init=w_init, rng=rng, plastic=plastic, stdp=stdp)
        p = encoder if encoder is not None else ProximityEncoderParams()
        self.encoder = ProximityEncoder(self.n_inputs, replace(p, d_max=1.0))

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
        return self.step_spikes(self._spikes(x), reward)

    def frozen(self, seed: int = 0) -> "CowardNetwork":
        """A frozen copy with the same weights, input neurons and synapses, its random state
        started afresh from ``seed``."""
        return CowardNetwork(self.mask, w_init=self.weights, rng=seed, plastic=False,
                             encoder=self.encoder.params, stdp=self.stdp)


def _build_coward(meta: dict, arrays: dict, plastic: bool, rng) -> CowardNetwork:
    from snakelab.coding import ProximityEncoderParams
    from snakelab.snn import RSTDPParams

    w, mask = arrays["weights"], arrays.get("mask")
    if mask is None or w.shape[1] != 2:
        raise ValueError(f"an avoidance network needs a connection mask and 2 outputs, got "
                         f"weights of shape {w.shape} and {'no' if mask is None else 'a'} mask")
    enc = ProximityEncoderParams(**meta["encoder"]) if "encoder" in meta else None
    return CowardNetwork(mask, w_init=w, rng=rng, plastic=plastic, encoder=enc,
                         stdp=RSTDPParams(**meta["stdp"]))


io.register_trained(io.TrainedKind(
    "coward", CowardNetwork,
    lambda net: {**trained_meta(net), "encoder": asdict(net.encoder.params)},
    trained_arrays, _build_coward))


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


def avoidance_stack(tracking_network, avoidance_network=None, *, selection="algorithm 3",
                    learn_tracking: bool = False, learn_avoidance: bool = True,
                    sensor_range: float = 1.0, margin: float = 0.0, pace=None):
    """The hierarchy of Fig. 6.1 with both pathways (the tracking stack of
    :func:`~snakelab.tasks.tracking.tracking_stack` plus the avoidance pathway and a selection).

    Args:
        tracking_network: the target-following network (64 inputs, 2 outputs).
        avoidance_network: a :class:`CowardNetwork`; ``None``: the tracking pathway alone.
        selection: a name of :data:`SELECTIONS` or a selection stage.
        learn_tracking, learn_avoidance: pass each pathway its reward.
        sensor_range: m, d_max of Algorithm 1 (as the task's ``sensor_range``).
        margin: rad ≥ 0, the threshold of the ``"algorithm 3"`` selection
            (:func:`~snakelab.tasks.avoidance.selection.choose_angle`).
        pace: the speed stage (default :class:`~snakelab.tasks.common.KeepPace`, the 3 m gap
            the avoidance scenes are laid out for: :data:`~snakelab.tasks.scenes.TRACKING_GAP`).
    """
    from snakelab.coding.adapters import ProximityInput
    from snakelab.tasks.common import KeepPace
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
    base = tracking_stack(tracking_network, learn=learn_tracking,
                          pace=pace if pace is not None else KeepPace())
    if avoidance_network is None:
        return base
    sel = make_selection(selection, margin)
    pathways = dict(base.pathways)
    pathways["avoidance"] = Pathway(ProximityInput(sensor_range), avoidance_network,
                                    SteeringDecoderStage(), learn=learn_avoidance)
    return ControllerStack(base.gait, pathways=pathways, selection=sel,
                           modulators=base.modulators)


def _shipped_tracking(seed: int):
    from snakelab.tasks.registry import load_shipped

    return load_shipped("tracking", seed=seed)[0]


def _fresh_tracking(network, seed):
    """A frozen copy of a target-following network whose Poisson inputs start from ``seed``
    (a network without :meth:`~snakelab.snn.RSTDPNetwork.frozen` as it is): the same seed
    gives the same run, whatever the network did before."""
    return network.frozen(seed) if hasattr(network, "frozen") else network


def shipped_pair(*, plastic: bool = False, seed: int = 0):
    """The shipped pair of networks: the tracking network and the avoidance network trained
    with it (:func:`snakelab.tasks.load_shipped` of ``"tracking"`` and ``"avoidance"``).

    Args:
        plastic: ``False`` (default) freezes both.
        seed: seed of the networks' random state (the tracking network's Poisson inputs).

    Returns:
        (tracking network, :class:`CowardNetwork`).
    """
    from snakelab.tasks.registry import load_shipped

    return (load_shipped("tracking", plastic=plastic, seed=seed)[0],
            load_shipped("avoidance", plastic=plastic, seed=seed)[0])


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
        """Control steps of the whole training."""
        return int(sum(e["steps"] for e in self.episodes))


def training_environment(seed: int = 0, *, tracking_network=None, network=None,
                         params: AvoidanceParams | None = None, scenes=None,
                         selection="algorithm 3"):
    """The environment :func:`train_avoidance` trains in (also timed by
    ``benchmarks/bench_tasks.py``): the task in the training scenes, the stack of both pathways
    with only the avoidance network learning, nothing recorded.

    Args:
        seed, tracking_network, network, params, scenes, selection: as
            :func:`train_avoidance`.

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
    env = Environment(task, avoidance_stack(track_net, net, selection=selection,
                                            sensor_range=params.sensor_range),
                      record=RecordOptions.off(), seed=rng)
    return env, net


def train_avoidance(steps: int = 20_000, seed: int = 0, *, tracking_network=None,
                    network=None, params: AvoidanceParams | None = None, scenes=None,
                    selection="algorithm 3", progress: bool = False) -> AvoidanceTraining:
    """Train the avoidance network in the obstacle-training scenes (§6.4.1, Fig. 6.16).

    The target-following network steers as it is (default: the shipped tracking network,
    frozen); only the avoidance network learns, from the terminal reward of Algorithm 2,
    which the training loop (:func:`snakelab.tasks.training.train`) delivers after each
    episode (:meth:`~snakelab.tasks.avoidance.task.TrackingWithAvoidance.episode_rewards`).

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
        selection: the selection stage, a name of
            :data:`~snakelab.tasks.avoidance.selection.SELECTIONS` or a stage (default
            Algorithm 3 as printed; e.g. ``ObstacleSelection(hold=20)``). A stage is used as
            it is, so evaluate with the same reading.
        progress: a progress bar.
    """
    steps = check.integer("steps", steps, lo=1)
    seed = check.integer("seed", seed, lo=0)
    env, net = training_environment(seed, tracking_network=tracking_network, network=network,
                                    params=params, scenes=scenes, selection=selection)
    from snakelab.tasks.training import train

    weights = [net.weights]
    records = train(env, steps, progress=progress, desc="avoidance",
                    summary=lambda rec: {"last": rec.termination},
                    after_episode=lambda rec: weights.append(net.weights))
    eps = [{"steps": rec.steps, "termination": rec.termination, "scene": rec.metrics["scene"],
            "collisions": rec.metrics["collisions"],
            "reward": rec.metrics["terminal_reward"].tolist(),
            "mean_heading_error": rec.metrics["mean_heading_error"]} for rec in records]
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
    an = avoidance_network.frozen(seed) if isinstance(avoidance_network, CowardNetwork) \
        else avoidance_network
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
