"""Tracking with obstacle avoidance in the task registry: its baselines, how a training is
summarised, and how the task is swept (``snakelab train avoidance``, ``snakelab sweep
avoidance``; thesis §6.4).

Units: SI, rad, pA, ms (the synapses' time constants), 1/ms (the input neurons').
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import replace
from functools import lru_cache
from typing import Any

from snakelab.tasks.registry import (STDP_FIELDS, SweepParameter, SweepSpec, stdp_parameters,
                                     sweep_network_rng)

__all__ = ["baselines", "episode_counts", "summarize", "sweep_spec"]


def baselines(seed: int = 0) -> dict[str, Any]:
    """The frozen avoidance networks a trained one is compared with: ``"hand-wired"`` (every
    allowed weight at Table A.4's maximum) and ``"untrained"`` (the U(500, 501) start)."""
    from snakelab.tasks.avoidance import avoidance_network, hand_wired_network

    return {"hand-wired": hand_wired_network(seed=seed),
            "untrained": avoidance_network(seed, plastic=False)}


def episode_counts(episodes) -> tuple[dict, str]:
    """A training's episodes by how they ended (one cut by the step budget: ``"budget"``), and
    the printed "N episodes (k ending, …)"."""
    ends = dict(sorted(Counter(e["termination"] or "budget" for e in episodes).items()))
    n = len(episodes)
    listed = ", ".join(f"{v} {'cut by the step budget' if k == 'budget' else k}"
                       for k, v in ends.items())
    return ends, f"{n} episode{'s' if n != 1 else ''} ({listed})"


def summarize(result) -> tuple[dict, str]:
    """(facts for the saved file, one printed line) of a :func:`train_avoidance` result made
    with its default tracking network (the shipped one, frozen)."""
    from snakelab.tasks.avoidance import AvoidanceParams, training_scenes
    from snakelab.tasks.registry import get

    tracking = get("tracking")
    meta = tracking.load_shipped(seed=result.seed)[1]
    terminations, episodes = episode_counts(result.episodes)
    extra = {"steps": result.steps, "episodes": len(result.episodes),
             "terminations": terminations,
             "collisions": int(sum(e["collisions"] for e in result.episodes)),
             "steps_per_scene": result.steps_per_scene.tolist(),
             "scenes": [scene().name for scene in training_scenes()],
             "terminal_dopamine": AvoidanceParams().terminal_dopamine,
             "tracking_network": {"file": tracking.shipped, "command": meta.get("command"),
                                  "frozen": True}}
    return extra, (f"trained {result.steps} steps in {episodes}; "
                   f"steps per scene {result.steps_per_scene.tolist()}")


@lru_cache(maxsize=None)
def _defaults():
    from snakelab.tasks.avoidance import avoidance_network

    net = avoidance_network(0)
    return net.stdp, net.encoder.params


def _build(v: dict) -> dict:
    from snakelab.tasks.avoidance import AvoidanceParams

    stdp, enc = _defaults()
    return {"params": replace(AvoidanceParams(), sensor_range=v["sensor_range"],
                              evade_window=v["evade_window"], lost_steps=v["lost_steps"]),
            "stdp": replace(stdp, **{k: v[k] for k in STDP_FIELDS}),
            "encoder": replace(enc, a=v["encoder_a"], b=v["encoder_b"]),
            "evaluation": AvoidanceParams(sensor_range=v["sensor_range"],
                                          end_on_collision=False, balanced=False)}


def _run(v: dict, seed: int, steps: int, eval_steps: int | None) -> dict:
    from snakelab.tasks.avoidance import (CowardNetwork, avoidance_network, evaluate_avoidance,
                                          train_avoidance)
    from snakelab.tasks.scenes import shortened, two_rooms

    b = _build(v)
    network = None
    defaults = sweep_spec().defaults()
    if any(v[k] != defaults[k] for k in (*STDP_FIELDS, "encoder_a", "encoder_b")):
        rng = sweep_network_rng(seed)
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


@lru_cache(maxsize=None)
def sweep_spec() -> SweepSpec:
    """How ``snakelab sweep avoidance`` trains and evaluates: train in the training scenes,
    then evaluate in the two rooms (Fig. 6.14): the mean heading error, the collisions, whether
    the target was kept (§6.4.6, Fig. 6.18). A run whose synapse or input-neuron values differ
    from the defaults trains a network of its own, built as the default one is, from a random
    stream spawned from the seed (:func:`~snakelab.tasks.registry.sweep_network_rng`)."""
    from snakelab.tasks.avoidance import AvoidanceParams

    p = AvoidanceParams()
    stdp, enc = _defaults()
    parameters = {
        "sensor_range": SweepParameter("sensor_range", p.sensor_range, 0.0, 100.0, lo_open=True,
                                       unit="m", doc="d_max of the proximity sensors (Table A.4),"
                                                     " in training and evaluation"),
        "evade_window": SweepParameter("evade_window", p.evade_window, 1, 10**6, integer=True,
                                       doc="control steps before an episode's end in which a "
                                           "side's sensors must have seen an obstacle for its "
                                           "output to be rewarded (Algorithm 2)"),
        "lost_steps": SweepParameter("lost_steps", p.lost_steps, 1, 10**6, integer=True,
                                     doc="control steps out of view that end a training episode"),
        **stdp_parameters(stdp, "Table A.4"),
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
    return SweepSpec(
        parameters, aliases={"lambda": "reward_factor"},
        metrics={"mean_heading_error": "mean heading error [rad]",
                 "collisions": "collisions", "kept": "target kept",
                 "avoidance_share": "share of steps avoidance steered",
                 "episodes": "training episodes"},
        headline=("mean_heading_error", "collisions", "kept"), steps=20_000,
        quick_steps=1_000, eval_steps=None, quick_eval_steps=600, run=_run, build=_build)
