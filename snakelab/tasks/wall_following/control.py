"""Wall following, the controller: the network, its stack, the hand-wired baseline, training
and evaluation (thesis §6.5, Table A.5, Figs. 6.21–6.26).

The loop of Fig. 6.1 with one pathway (Fig. 6.21), every 50 ms (Table A.2):

    DVS 128×128 on the head ─► crop the bottom 48 rows ─► 128×80 ─► sum-pooled to 8×5 ─► the
    sum of the last 10 event frames ─► Poisson rates (300 Hz max) ─► all-to-all R-STDP ─►
    2 LIF outputs ─► agonist–antagonist decoder ─► turning bias C (radius in [1, 25] m) ─► CPG

Units: SI and rad; rates in Hz; weights in pA (NEST's units, as in :mod:`snakelab.snn`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from snakelab import _validate as check
from snakelab.coding.adapters import EventRateEncoder
from snakelab.tasks.wall_following.task import (DEFAULT_ENCODING, PATHWAY, TABLE_LENGTH,
                                                WALL_VARIANTS, WallFollowing, WallFollowingParams,
                                                wall_following_dvs)

__all__ = ["SHIPPED_PLAIN", "WallFollowingEvaluation", "WallFollowingTraining", "balance_weights",
           "evaluate_wall_following", "train_wall_following", "wall_following_baselines",
           "wall_following_encoder", "wall_following_network", "wall_following_stack",
           "wall_following_variant"]

#: The shipped network of the ``"plain"`` variant (:data:`~snakelab.tasks.wall_following.task.
#: WALL_VARIANTS`), a file of :mod:`snakelab.data`: snakelab 0.2's shipped network, trained in the
#: plain scene with the fixed-scale encoding (data/README.md); load it with
#: ``snakelab.tasks.load_network("wall-following", snakelab.data.shipped_file(SHIPPED_PLAIN))``.
SHIPPED_PLAIN = "wall_following_network_plain.npz"


def wall_following_encoder(params=None) -> EventRateEncoder:
    """The task's event encoder: an :class:`~snakelab.coding.EventRateEncoder` with Table A.5's
    parameters and the task's encoding of the counts (:data:`~snakelab.tasks.wall_following.
    task.DEFAULT_ENCODING`), or with ``params`` (a :class:`~snakelab.coding.DVSEncoderParams`)."""
    from snakelab.coding import DVSEncoderParams

    return EventRateEncoder(params if params is not None else
                            DVSEncoderParams(normalise=DEFAULT_ENCODING))


def wall_following_variant(name: str, **changes):
    """The task's parameters and a fresh event encoder of the variant ``name``
    (:data:`WALL_VARIANTS`).

    Args:
        name: a key of :data:`WALL_VARIANTS`.
        changes: more :class:`WallFollowingParams` fields (e.g. ``wall_height``).

    Returns:
        (:class:`WallFollowingParams`, :class:`EventRateEncoder`).

    Raises:
        ValueError: an unknown variant.
    """
    from snakelab.coding import DVSEncoderParams

    if name not in WALL_VARIANTS:
        raise ValueError(f"name must be one of {tuple(WALL_VARIANTS)}, got {name!r}")
    scene, encoding = WALL_VARIANTS[name]
    return (WallFollowingParams(dvs=wall_following_dvs(scene), **changes),
            EventRateEncoder(DVSEncoderParams(normalise=encoding)))


def wall_following_network(seed: int | np.random.Generator = 0, plastic: bool = True,
                           weights=None, grid=(5, 8)):
    """The R-STDP network of §6.5.4 with Table A.5's parameters: 40 Poisson inputs (8×5), all to
    all onto 2 LIF outputs (left, right; Table A.2), weights from U(200, 201) pA within
    [−1000, 10000] pA, λ = c_r = 0.00025, τ_n = 200 ms, τ_c = 1 s, A₊ = A₋ = 1.

    Args:
        seed: seed (or generator) of the initial weights and the Poisson inputs.
        plastic: ``False`` freezes the weights (evaluation, baselines).
        weights: (n_inputs, 2) weights instead of the random start (e.g. trained ones).
        grid: the input grid (rows, cols).
    """
    from snakelab.snn import RSTDPNetwork, RSTDPParams

    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(
        check.integer("seed", seed, lo=0))
    if isinstance(grid, (str, bytes)) or not hasattr(grid, "__len__") or len(grid) != 2:
        raise ValueError(f"grid must be (rows, cols), got {grid!r}")
    n = check.integer("grid rows", grid[0], lo=1) * check.integer("grid cols", grid[1], lo=1)
    stdp = RSTDPParams(W_min=-1000.0, W_max=10000.0, reward_factor=0.00025, tau_n=200.0,
                       tau_c=1000.0, A_plus=1.0, A_minus=1.0)
    w = (200.0, 201.0) if weights is None else check.array("weights", weights, (n, 2))
    return RSTDPNetwork(n, 2, stdp=stdp, w_init=w, rng=rng, plastic=plastic)


def balance_weights(grid=(5, 8), peak: float = 400.0) -> np.ndarray:
    """Hand-wired weights (pA, (n_inputs, 2)) that steer from the left/right event balance:
    the right output listens to the left half of the image and the left output to the right
    half, most strongly at the edges (:func:`snakelab.tasks.tracking.braitenberg_weights`
    crossed). A near wall on the left fills the left half with events and turns the snake right,
    away from it. The peak, 400 pA, keeps the outputs below saturation at the maze's event rates
    (about 15 of n_max = 25 spikes per step; at 2,500 pA, the tracking baseline's, both outputs
    fire near n_max and the balance is lost). Those rates are the textured scene's
    (``wall_following_dvs(plain=False)``), where it laps at 1.5–3 m walls; in the task's plain
    scene it gets 0.41 and 0.23 of a lap at 0.5 and 1 m walls and leaves at the first corner
    at 1.5–3 m (at 400, 1000 or 2500 pA alike; docs/conventions.md#wall-following)."""
    from snakelab.tasks.tracking.control import braitenberg_weights

    return braitenberg_weights(grid, check.real("peak", peak, unit="pA"))[:, ::-1].copy()


def wall_following_baselines(seed: int = 0, grid=(5, 8), peak: float = 400.0) -> dict[str, Any]:
    """The two baselines, frozen: ``"hand-wired"`` (:func:`balance_weights`) and
    ``"untrained"`` (the initial U(200, 201) weights of ``seed``)."""
    return {"hand-wired": wall_following_network(seed, plastic=False, grid=grid,
                                                 weights=balance_weights(grid, peak)),
            "untrained": wall_following_network(seed, plastic=False, grid=grid)}


def wall_following_stack(network, *, learn: bool = True, gait=None,
                         encoder: EventRateEncoder | None = None):
    """The hierarchy of Fig. 6.1 for wall following, around ``network``: event frames →
    :class:`~snakelab.coding.EventRateEncoder` → ``network`` → agonist–antagonist decoder → radius limit
    [1, 25] m (Table A.1) → the gradient CPG at the gait's fixed frequency (the tracking
    stack without its speed stage: there is no target to keep pace with).

    Args:
        network: anything with ``step(rates, reward) -> counts`` for 2 outputs (left, right).
        learn: pass the reward to the network (training) or not (evaluation).
        gait: the gait (default :func:`snakelab.tasks.common.tracking_gait`).
        encoder: the event encoder (default :func:`wall_following_encoder`, the task's).
    """
    from snakelab.tasks.common import steering_stack
    from snakelab.tasks.stack import Pathway, SteeringDecoderStage

    return steering_stack({PATHWAY: Pathway(encoder or wall_following_encoder(), network,
                                            SteeringDecoderStage(), learn=learn)}, gait=gait)


@dataclass
class WallFollowingTraining:
    """The outcome of :func:`train_wall_following`.

    Attributes:
        network: the trained network (still plastic).
        episodes: per episode: ``start`` (training step), ``steps``, ``termination``,
            ``direction``, ``finished``, ``laps``, ``mean_distance``, ``mean_abs_distance``.
        weight_steps, weights: the training step of every stored weight matrix and the
            (K, n_inputs, 2) matrices (pA).
        seed: the seed.
        wall_seconds: wall-clock s of the training loop.
        control_period: s per step.
    """

    network: Any
    episodes: list[dict]
    weight_steps: np.ndarray
    weights: np.ndarray
    seed: int
    wall_seconds: float = math.nan
    control_period: float = 0.05

    @property
    def steps(self) -> int:
        """Control steps of the whole training."""
        return int(sum(e["steps"] for e in self.episodes))

    @property
    def real_time_factor(self) -> float:
        """Simulated s per wall-clock s of the training."""
        return self.steps * self.control_period / self.wall_seconds

    def laps_finished(self) -> dict[int, int]:
        """Direction -> number of laps finished in training."""
        out = {1: 0, -1: 0}
        for e in self.episodes:
            out[e["direction"]] += int(e["finished"])
        return out


def train_wall_following(steps: int = 30_000, seed: int = 0, *,
                         params: WallFollowingParams | None = None, network=None,
                         weights_every: int = 250, progress: bool = False,
                         encoder: EventRateEncoder | None = None, gait=None,
                         until_laps: int | None = None) -> WallFollowingTraining:
    """Train the wall-following network for ``steps`` control steps of 50 ms in the maze with
    2 m walls, episode after episode, the direction alternating at every reset (§6.5.5).

    Args:
        steps: the budget of control steps.
        seed: seed of everything random (weights, Poisson inputs).
        params: the task's parameters (default :class:`WallFollowingParams`: 2 m walls).
        network: a network to train further (default a fresh :func:`wall_following_network`).
        weights_every: store the weights every this many steps (≥ 1).
        progress: a progress bar.
        encoder: the event encoder (default :func:`wall_following_encoder`, the task's).
        gait: the gait (default the tracking gait).
        until_laps: stop once this many laps were finished in each direction.
    """
    import time

    from snakelab.tasks.record import RecordOptions
    from snakelab.tasks.runner import Environment
    from snakelab.tasks.training import train

    steps = check.integer("steps", steps, lo=1)
    seed = check.integer("seed", seed, lo=0)
    every = check.integer("weights_every", weights_every, lo=1)
    params = params if params is not None else WallFollowingParams()
    rng = np.random.default_rng(seed)
    net = network if network is not None else wall_following_network(rng)
    env = Environment(WallFollowing(params, gait=gait),
                      wall_following_stack(net, learn=True, encoder=encoder, gait=gait),
                      record=RecordOptions(body=False, poses=False, stack=False,
                                           weights_every=every), seed=rng)
    until = None
    if until_laps is not None:
        need = check.integer("until_laps", until_laps, lo=1)

        def until(records) -> bool:
            done = {1: 0, -1: 0}
            for r in records:
                done[r.metrics["direction"]] += int(r.metrics["finished"])
            return min(done.values()) >= need

    t0 = time.perf_counter()
    records = train(env, steps, progress=progress, desc=PATHWAY, until=until,
                    summary=lambda rec: {"laps": f"{rec.metrics['laps']:.2f}",
                                         "|d|": f"{rec.metrics['mean_abs_distance']:.2f}"})
    wall = time.perf_counter() - t0
    eps, w_steps, w_hist, start = [], [], [], 0
    for rec in records:
        m = rec.metrics
        eps.append({"start": start, "steps": rec.steps, "termination": rec.termination,
                    **{k: m[k] for k in ("direction", "finished", "laps", "mean_distance",
                                         "mean_abs_distance")}})
        w_steps += [start + int(round(t / params.control_period)) for t, _ in rec.weights]
        w_hist += [w[PATHWAY] for _, w in rec.weights]
        start += rec.steps
    w_steps.append(start)
    w_hist.append(np.array(net.weights))
    return WallFollowingTraining(net, eps, np.asarray(w_steps), np.asarray(w_hist), seed, wall,
                                 params.control_period)


@dataclass
class WallFollowingEvaluation:
    """One frozen-network lap attempt (:func:`evaluate_wall_following`).

    Attributes:
        record: the episode's :class:`~snakelab.tasks.record.TaskRecord`.
        wall_height: m.
        direction: +1 or −1.
        finished: whether the lap was finished.
        termination: why the run ended.
        mean: mean signed distance to the centre line, m (+ left of travel).
        mean_inner: the same towards the inner wall (Table 6.1's sign).
        error: mean |distance|, m.
        length: Table 6.1's "length of the covered track", m, in the reading
            :data:`~snakelab.tasks.wall_following.task.TABLE_LENGTH` (the head's raw path).
        steps: control steps run.
        laps: progress, in laps.
        head_path: the head's raw path, m.
        track: the head's path averaged over one gait period
            (:func:`~snakelab.tasks.wall_following.task.track_length`), m.
        middle_path: the middle module's path, m.
        params: the task's parameters of the run (:class:`WallFollowingParams`: its maze,
            wall height, step limit and event camera; ``None``: not known).
    """

    record: Any
    wall_height: float
    direction: int
    finished: bool
    termination: str | None
    mean: float
    mean_inner: float
    error: float
    length: float
    steps: int
    laps: float
    head_path: float = math.nan
    track: float = math.nan
    middle_path: float = math.nan
    params: Any = None

    def row(self) -> dict[str, Any]:
        """Table 6.1's row: mean (thesis's sign: towards the inner wall), error, length,
        finished."""
        return {"mean": self.mean_inner, "error": self.error, "length": self.length,
                "finished": self.finished}


def evaluate_wall_following(network, wall_height: float | None = None,
                            direction: int | None = None, seed: int = 0, *,
                            params: WallFollowingParams | None = None,
                            record_body: bool = False, gait=None,
                            encoder: EventRateEncoder | None = None,
                            sensors: tuple[str, ...] = ()) -> WallFollowingEvaluation:
    """Run a network without learning for one lap of the maze with walls ``wall_height`` m high.

    Args:
        network: a network (an :class:`~snakelab.snn.RSTDPNetwork` is evaluated through a
            fresh frozen copy of its weights, with Poisson inputs from ``seed``: evaluation never
            changes it, and the same seed gives the same run).
        wall_height: m (Table 6.1: 0.5, 1, 1.5, 2, 2.5, 3); ``None``: ``params``'s (default
            2 m).
        direction: +1 or −1; ``None``: ``params``'s (default +1).
        seed: seed of the Poisson inputs.
        params: the rest of the task (default :class:`WallFollowingParams`); a
            ``wall_height`` or ``direction`` given as an argument replaces its own.
        record_body: keep the physics record too (for animations).
        gait, encoder: as in :func:`wall_following_stack`.
        sensors: more observation entries to record (e.g. ``("events",)``).

    Returns:
        :class:`WallFollowingEvaluation`: Table 6.1's numbers (``row()``), how and when the
        run ended, its record and the parameters it ran under. The run ends with the lap, a
        wall, a stall or ``params.max_steps`` control steps (15,000 by default; for a shorter
        run give ``params=WallFollowingParams(max_steps=…)``).
    """
    from snakelab.snn import RSTDPNetwork
    from snakelab.tasks.record import RecordOptions
    from snakelab.tasks.runner import Environment

    if isinstance(sensors, str):
        raise TypeError(f"sensors must be a tuple of observation names, got {sensors!r} "
                        f"(write ({sensors!r},))")
    base = params if params is not None else WallFollowingParams()
    params = base.with_(wall_height=base.wall_height if wall_height is None else wall_height,
                        direction=base.direction if direction is None else direction,
                        alternate=False)
    direction = params.direction
    if isinstance(network, RSTDPNetwork):       # a fresh frozen copy: the same seed, the same run
        network = network.frozen(seed)
    env = Environment(WallFollowing(params, gait=gait),
                      wall_following_stack(network, learn=False, gait=gait, encoder=encoder),
                      record=RecordOptions(body=record_body, sensors=("distance", *sensors)),
                      seed=check.integer("seed", seed, lo=0))
    rec = env.run(steps=params.max_steps)
    m = rec.metrics
    length = m["path_length"] if TABLE_LENGTH == "head" else m["track_length"]
    return WallFollowingEvaluation(rec, params.wall_height, direction, bool(m["finished"]),
                                   rec.termination or "step limit", float(m["mean_distance"]),
                                   float(m["mean_inner"]), float(m["mean_abs_distance"]),
                                   float(length), int(rec.steps), float(m["laps"]),
                                   float(m["path_length"]), float(m["track_length"]),
                                   float(m["middle_path"]), params)
