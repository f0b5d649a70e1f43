"""Target tracking, the controller: the network, its stack, its baselines, training and
evaluation (thesis §6.3, Table A.3, Figs. 6.8–6.11).

The loop of Fig. 6.1 with one pathway, every 50 ms (Table A.2):

    camera 64×64 ─► red-target mask ─► crop 24 px top and bottom ─► pooled to 4×16 ─► Poisson
    rates (300 Hz max) ─► parrots ─► all-to-all R-STDP ─► 2 LIF outputs ─► agonist–antagonist
    decoder ─► turning bias C (radius clipped to [1, 25] m) ─► CPG ─► joint set-points ─► physics

and a speed stage beside it (:class:`~snakelab.tasks.common.KeepPace`), which sets the gait
frequency from the target's apparent distance so that the snake neither falls behind nor runs
past the target. :class:`~snakelab.tasks.common.FollowPace` (a short gap widened while the
target is far off the centre of the view, and a stop instead of running into it) is the
candidate law of issue 22, not yet the default (docs/conventions.md#tracking).

Units: SI and rad; rates in Hz; weights in pA (NEST's units, as in :mod:`snakelab.snn`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from snakelab import _validate as check
from snakelab.coding.adapters import MaskEncoder
from snakelab.tasks.common import FollowPace, KeepPace
from snakelab.tasks.tracking.task import TRAINING, TargetTracking, TrackingParams

__all__ = ["TrackingEvaluation", "TrackingTraining", "baseline_networks", "braitenberg_weights",
           "evaluate_tracking", "follow_metrics", "gait_averaged_path", "track_steps",
           "tracking_network", "tracking_stack", "train_tracking"]


def tracking_network(seed: int | np.random.Generator = 0, grid=(4, 16), plastic: bool = True,
                     weights=None, reward_factor: float = 0.0015, stdp=None):
    """The R-STDP network of §6.3 with Table A.3's parameters: 64 Poisson/parrot inputs, all to
    all onto 2 LIF outputs (left, right), weights from U(500, 501) pA in [−2500, 2500],
    λ = 0.0015, τ_c = 1 s, τ_n = 200 ms.

    Args:
        seed: seed (or generator) of the initial weights and the Poisson inputs.
        grid: the input grid (rows, cols).
        plastic: ``False`` freezes the weights (evaluation, baselines).
        weights: (n_inputs, 2) weights instead of the random start (e.g. trained ones).
        reward_factor: λ, the dopamine written per unit of reward (Table A.3: 0.0015).
        stdp: :class:`~snakelab.snn.RSTDPParams` instead of Table A.3's (other weight bounds,
            time constants, λ; ``snakelab sweep``); then ``reward_factor`` stays at its default.
    """
    from snakelab.snn import RSTDPNetwork, RSTDPParams

    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(
        check.integer("seed", seed, lo=0))
    rows, cols = _grid(grid)
    n = rows * cols
    if stdp is None:
        stdp = RSTDPParams(W_min=-2500.0, W_max=2500.0, reward_factor=reward_factor)
    else:
        check.instance("stdp", stdp, RSTDPParams)
        if reward_factor != 0.0015:
            raise ValueError(f"give either reward_factor or stdp, not both (reward_factor="
                             f"{reward_factor!r}; set stdp.reward_factor instead)")
    w = (500.0, 501.0) if weights is None else np.asarray(weights, dtype=float)
    return RSTDPNetwork(n, 2, stdp=stdp, w_init=w, rng=rng, plastic=plastic)


def _grid(grid) -> tuple[int, int]:
    """``grid`` as (rows, cols), each an integer ≥ 1."""
    if isinstance(grid, str | bytes) or not hasattr(grid, "__len__") or len(grid) != 2:
        raise ValueError(f"grid must be a pair (rows, cols) of integers ≥ 1, got {grid!r}")
    return check.integer("grid rows", grid[0], lo=1), check.integer("grid cols", grid[1], lo=1)


def braitenberg_weights(grid=(4, 16), peak: float = 2500.0) -> np.ndarray:
    """Hand-wired weights (pA, (n_inputs, 2)): each output listens to its own half of the image,
    most strongly at the edge — the left output to the left columns, falling linearly to 0 at
    the centre, the right output mirrored. A target on the left drives the left output, which
    turns the snake left (Braitenberg's vehicle that turns towards a light)."""
    rows, cols = _grid(grid)
    c = (np.arange(cols) + 0.5) / cols                  # column centres in (0, 1)
    left = np.clip(1.0 - 2.0 * c, 0.0, None)
    right = np.clip(2.0 * c - 1.0, 0.0, None)
    w = np.stack([np.tile(left, rows), np.tile(right, rows)], axis=1)
    return check.real("peak", peak, 0.0, lo_open=True, unit="pA") * w


def tracking_stack(network, *, learn: bool = True, gait=None,
                   pace: FollowPace | KeepPace | None = None, encoder: MaskEncoder | None = None):
    """The hierarchy of Fig. 6.1 for target tracking, around ``network``: camera mask →
    :class:`~snakelab.coding.MaskEncoder` → ``network`` → agonist–antagonist decoder → radius
    limit [1, 25] m (Table A.1) → the speed stage → the gradient CPG
    (:func:`~snakelab.tasks.common.steering_stack`).

    Args:
        network: anything with ``step(rates, reward) -> counts`` for 2 outputs (left, right).
        learn: pass the reward to the network (training) or not (evaluation).
        gait: the gait (default :func:`~snakelab.tasks.common.tracking_gait`).
        pace: the speed stage (default :class:`~snakelab.tasks.common.KeepPace`, the fixed 3 m
            gap; :class:`~snakelab.tasks.common.FollowPace` is the candidate law of issue 22).
        encoder: the image encoder (default :class:`~snakelab.coding.MaskEncoder`).
    """
    from snakelab.tasks.common import steering_stack
    from snakelab.tasks.stack import Pathway, SteeringDecoderStage

    return steering_stack(
        {"tracking": Pathway(encoder or MaskEncoder(), network, SteeringDecoderStage(),
                             learn=learn)},
        gait=gait, pace=pace if pace is not None else KeepPace())


@dataclass
class TrackingTraining:
    """The outcome of :func:`train_tracking`.

    Attributes:
        network: the trained network (still plastic).
        episodes: per episode: ``steps``, ``termination``, ``mean_abs_offset``.
        weight_steps, weights: the training step of every stored weight matrix and the
            (K, n_inputs, 2) matrices (pA).
        first_full_episode_step: the training step at which the first episode that reached the
            step limit began (``None``: none did).
        seed: the seed.
    """

    network: Any
    episodes: list[dict]
    weight_steps: np.ndarray
    weights: np.ndarray
    first_full_episode_step: int | None
    seed: int

    @property
    def steps(self) -> int:
        """Control steps of the whole training."""
        return int(sum(e["steps"] for e in self.episodes))

    def learned_at(self) -> int | None:
        """The training step at which an episode on each side (s = ±1) had reached the step
        limit (the end of the later of the two first full episodes), or ``None``."""
        ends = {}
        for e in self.episodes:
            if e["termination"] == "step limit" and e["side"] not in ends:
                ends[e["side"]] = e["start"] + e["steps"]
        return max(ends.values()) if len(ends) == 2 else None


def train_tracking(steps: int = 25_000, seed: int = 0, *, track=None,
                   params: TrackingParams = TRAINING, network=None, weights_every: int = 250,
                   progress: bool = False, until_learned: bool = False,
                   encoder: MaskEncoder | None = None, stdp=None) -> TrackingTraining:
    """Train the tracking network on ``track`` (default the training sine) for ``steps``
    control steps of 50 ms, episode after episode (thesis §6.3.5).

    Args:
        steps: the budget of control steps.
        seed: seed of everything random (weights, Poisson inputs, start headings).
        track: the training track (it must have ``mirrored()`` with ``params.alternate``).
        params: the task's parameters (default :data:`TRAINING`).
        network: a network to train further (default a fresh :func:`tracking_network`).
        weights_every: store the weights every this many steps (≥ 1).
        progress: a progress bar (steps, episodes, the last episode's mean |d|).
        until_learned: stop as soon as an episode on each side of the track (s = +1 and −1)
            has reached the step limit (the thesis's sign of a learned task, Fig. 6.8).
        encoder: the image encoder (default :class:`MaskEncoder`; e.g. another maximum rate).
        stdp: synapse parameters of the fresh network (:func:`tracking_network`'s ``stdp``;
            default Table A.3's); not with ``network``.
    """
    from snakelab.tasks.record import RecordOptions
    from snakelab.tasks.runner import Environment
    from snakelab.tasks.training import train

    steps = check.integer("steps", steps, lo=1)
    seed = check.integer("seed", seed, lo=0)
    every = check.integer("weights_every", weights_every, lo=1)
    if network is not None and stdp is not None:
        raise ValueError("stdp sets the synapses of a fresh network: give either network or "
                         "stdp, not both")
    rng = np.random.default_rng(seed)
    net = network if network is not None else tracking_network(rng, stdp=stdp)
    env = Environment(TargetTracking(track, params),
                      tracking_stack(net, learn=True, encoder=encoder),
                      record=RecordOptions(body=False, poses=False, stack=False,
                                           weights_every=every), seed=rng)
    def learned(records) -> bool:
        sides = {r.metrics["side"] for r in records if r.termination == "step limit"}
        return sides >= {1, -1}

    records = train(env, steps, progress=progress, desc="tracking",
                    summary=lambda rec: {"mean|d|": f"{rec.metrics['mean_abs_offset']:.3f}"},
                    until=learned if until_learned else None)
    eps, w_steps, w_hist, start, first_full = [], [], [], 0, None
    for rec in records:
        eps.append({"steps": rec.steps, "termination": rec.termination, "start": start,
                    "side": rec.metrics["side"],
                    "mean_abs_offset": float(rec.metrics["mean_abs_offset"])})
        if first_full is None and rec.termination == "step limit":
            first_full = start
        for t, w in rec.weights:
            w_steps.append(start + int(round(t / params.control_period)))
            w_hist.append(w["tracking"])
        start += rec.steps
    w_steps.append(start)
    w_hist.append(np.array(net.weights))
    return TrackingTraining(net, eps, np.asarray(w_steps), np.asarray(w_hist), first_full, seed)


@dataclass
class TrackingEvaluation:
    """One frozen-network run along a track (:func:`evaluate_tracking`).

    Attributes:
        record: the episode's :class:`~snakelab.tasks.record.TaskRecord` (head poses every
            control step, the offset d, the true distance and the target's position as sensors).
        track: the track.
        steps: control steps the track asked for; finished: whether the target was kept to the
            end; lost_at: the step at which it was lost (``None``: kept).
        mean_abs_offset: mean |d| while the target was in view; path_length: m, the length
            of the head's path (the head slithers, so it is longer than the track).
    """

    record: Any
    track: Any
    steps: int
    finished: bool
    lost_at: int | None
    mean_abs_offset: float
    path_length: float


def gait_averaged_path(t, xy, frequency) -> tuple[np.ndarray, np.ndarray]:
    """The head's path averaged over one gait period: each position replaced by the mean of the
    positions within half a period of gait phase either side (the phase is the integral of the
    commanded frequency, so the window follows the speed stage; while the gait stands, the
    window spans the stop). Positions whose window is cut by the ends of the record are dropped.

    Args:
        t: (T,) s, increasing; xy: (T, 2) m, finite; frequency: (T,) rad/s commanded at
            each step, ≥ 0 (NaN: none commanded, read as 0).

    Returns:
        (t', xy'): the times and averaged positions kept.

    Raises:
        ValueError: shapes that disagree, times that do not increase, positions that are not
            finite, a negative frequency.
    """
    t = np.asarray(t, dtype=float)
    xy = np.asarray(xy, dtype=float)
    w = np.nan_to_num(np.asarray(frequency, dtype=float))
    if not (t.ndim == 1 and xy.shape == (t.size, 2) and w.shape == t.shape):
        raise ValueError(f"t (T,), xy (T, 2) and frequency (T,) must agree, got {t.shape}, "
                         f"{xy.shape}, {w.shape}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(xy))):
        raise ValueError("t and xy must be finite (a record's times and head positions)")
    if t.size > 1 and not np.all(np.diff(t) > 0):
        k = int(np.argmax(np.diff(t) <= 0))
        raise ValueError(f"t must increase step by step, got t[{k}] = {t[k]!r} s, then "
                         f"t[{k + 1}] = {t[k + 1]!r} s")
    if np.any(w < 0):
        raise ValueError(f"frequency must be ≥ 0 rad/s (the gait's ω; a step without one may "
                         f"be NaN), got {float(w.min())!r}")
    if t.size < 2:
        return t[:0], xy[:0]
    dt = np.diff(t, prepend=t[0] - (t[1] - t[0]))
    phase = np.cumsum(np.maximum(w, 0.0) * dt)
    lo = np.searchsorted(phase, phase - math.pi, side="left")
    hi = np.searchsorted(phase, phase + math.pi, side="right")
    keep = (phase - math.pi >= phase[0]) & (phase + math.pi <= phase[-1])
    c = np.vstack([np.zeros((1, 2)), np.cumsum(xy, axis=0)])
    mean = (c[hi] - c[lo]) / np.maximum(hi - lo, 1)[:, None]
    return t[keep], mean[keep]


def follow_metrics(evaluation) -> dict[str, float]:
    """How closely a run followed the target's track (the paths of thesis Fig. 6.11).

    From the head's path averaged over one gait period (:func:`gait_averaged_path`):

    - ``mean_track_distance``: m, mean distance from each averaged position to the nearest point
      of the track the target has covered by then;
    - ``swing``: the averaged path's lateral range over the track's (lateral: across the track's
      main axis: the ``heading`` of a track that has one, like the sines of eq. 6.1, else the
      first principal axis of its points), both over the span the averaged path covers;
    - ``closest``: m, the smallest head–target distance of the run (the snake must not touch);
    - ``lateral_range``: m, the track's lateral range over that span.

    Args:
        evaluation: a :class:`TrackingEvaluation` (or anything with ``record`` and ``track``).
    """
    rec = evaluation.record
    t_a, p = gait_averaged_path(rec.t, rec.head_pose[:, :2], rec.frequency)
    dist = np.asarray(rec.metrics["distance"], dtype=float)
    closest = float(dist.min()) if dist.size else math.nan
    if t_a.size == 0:
        return {"mean_track_distance": math.nan, "swing": math.nan, "closest": closest,
                "lateral_range": math.nan}
    tt = np.arange(0.0, float(rec.t[-1]) + 1e-9, 0.05)
    trk = np.asarray(evaluation.track(tt), dtype=float)
    k = np.searchsorted(tt, t_a, side="right")          # track points up to each time
    near = np.empty(len(p))
    idx = np.arange(tt.size)[None, :]
    for a in range(0, len(p), 256):                      # in blocks: memory ∝ the run, not its square
        d2 = ((p[a:a + 256, None, :] - trk[None, :, :]) ** 2).sum(axis=2)
        d2[idx >= k[a:a + 256, None]] = np.inf
        near[a:a + 256] = np.sqrt(d2.min(axis=1))
    span = trk[(tt >= t_a[0]) & (tt <= t_a[-1])]
    centre = trk.mean(axis=0)
    heading = getattr(evaluation.track, "heading", None)
    if heading is not None:                               # a sine of eq. 6.1: its own axis
        across = np.array([-math.sin(heading), math.cos(heading)])
    else:
        _, _, vt = np.linalg.svd(trk - centre, full_matrices=False)
        across = np.array([-vt[0, 1], vt[0, 0]])
    lat_track = (span - centre) @ across
    lat_path = (p - centre) @ across
    rng_track = float(np.ptp(lat_track)) if lat_track.size else math.nan
    swing = float(np.ptp(lat_path) / rng_track) if rng_track > 1e-9 else math.nan
    return {"mean_track_distance": float(near.mean()), "swing": swing, "closest": closest,
            "lateral_range": rng_track}


def track_steps(track, control_period: float = 0.05, default: float = 120.0) -> int:
    """Control steps to run along ``track``: its ``duration`` (a polyline's) plus 5 s, else
    ``default`` s (120 s = 2,400 steps: the sines never end)."""
    control_period = check.real("control_period", control_period, 0.0, 10.0, lo_open=True,
                                unit="s")
    default = check.real("default", default, 0.0, 1e6, lo_open=True, unit="s")
    duration = getattr(track, "duration", None)
    if duration is not None:
        duration = check.real("track.duration", duration, 0.0, 1e6, unit="s")
    duration = default if duration is None else float(duration) + 5.0
    return int(round(duration / control_period))


def evaluate_tracking(network, track, *, steps: int | None = None, seed: int = 0,
                      record_body: bool = False, encoder: MaskEncoder | None = None,
                      sensors: tuple[str, ...] = (), pace=None) -> TrackingEvaluation:
    """Run a network without learning along ``track`` from the start.

    The snake starts as in every tracking episode (:func:`~snakelab.tasks.scenes.tracking_arena`):
    its head 1 m behind the track's point at t = 0, facing the direction the track leaves it in,
    so the target is straight ahead.

    Args:
        network: a network (its weights are used as they are; an
            :class:`~snakelab.snn.RSTDPNetwork` is evaluated through its frozen copy seeded
            with ``seed`` (:meth:`~snakelab.snn.RSTDPNetwork.frozen`), so evaluation never
            changes it and the same seed gives the same run).
        track: a callable t -> (x, y) or polyline vertices.
        steps: control steps (default :func:`track_steps`).
        seed: seed of the Poisson inputs.
        record_body: keep the physics record too (for animations).
        encoder: the image encoder (default :class:`MaskEncoder`).
        sensors: more observation entries to record (e.g. ``("image", "mask")`` for an
            animation with the camera's view).
        pace: the speed stage (default :func:`tracking_stack`'s).
    """
    from snakelab.snn import RSTDPNetwork
    from snakelab.tasks.record import RecordOptions
    from snakelab.tasks.runner import Environment
    from snakelab.tasks.tracks import as_track

    track = as_track(track)
    n = track_steps(track) if steps is None else check.integer("steps", steps, lo=1)
    if isinstance(sensors, str):
        raise TypeError(f"sensors must be a tuple of observation names, got {sensors!r} "
                        f"(write ({sensors!r},))")
    if isinstance(network, RSTDPNetwork):
        network = network.frozen(seed)
    task = TargetTracking(track, TrackingParams(max_steps=n, alternate=False))
    env = Environment(task, tracking_stack(network, learn=False, encoder=encoder, pace=pace),
                      record=RecordOptions(body=record_body,
                                           sensors=("offset", "target", "true_distance",
                                                    *sensors)),
                      seed=seed)
    rec = env.run(steps=n)
    m = rec.metrics
    finished = rec.termination != "target lost"
    return TrackingEvaluation(rec, track, n, finished, m["lost_at"], float(m["mean_abs_offset"]),
                              float(m["path_length"]))


def baseline_networks(seed: int = 0, grid=(4, 16)) -> dict[str, Any]:
    """The two baselines of the task, frozen: ``"Braitenberg"`` (:func:`braitenberg_weights`)
    and ``"untrained"`` (the initial U(500, 501) weights of ``seed``)."""
    return {"Braitenberg": tracking_network(seed, grid, plastic=False,
                                            weights=braitenberg_weights(grid)),
            "untrained": tracking_network(seed, grid, plastic=False)}
