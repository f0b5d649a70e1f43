"""Target tracking in the task registry: how a training is summarised, and how the task is
swept (``snakelab train tracking``, ``snakelab sweep tracking``; thesis §6.3).

Units: SI, rad, Hz, pA, ms (the synapses' time constants).
"""

from __future__ import annotations

import math
from dataclasses import replace
from functools import lru_cache

import numpy as np

from snakelab.tasks.registry import STDP_FIELDS, SweepParameter, SweepSpec, stdp_parameters

__all__ = ["summarize", "sweep_spec"]


def summarize(result) -> tuple[dict, str]:
    """(facts for the saved file, one printed line) of a :func:`train_tracking` result."""
    learned = result.learned_at()
    last = result.episodes[-1]
    n = len(result.episodes)
    state = (f"learned (both sides reached the step limit) at step {learned}" if learned
             else "not learned yet (no full episode on both sides)")
    line = (f"trained {result.steps} steps in {n} episode{'s' if n != 1 else ''}; {state}; "
            f"last episode mean |d| {last['mean_abs_offset']:.3f}")
    return {"steps": result.steps, "episodes": n, "learned_at_step": learned}, line


def _build(v: dict) -> dict:
    from snakelab.coding import MaskEncoder
    from snakelab.tasks.tracking import TRAINING, tracking_network

    params = replace(TRAINING, gamma=v["gamma"], start_heading_spread=v["start_heading_spread"],
                     lost_steps=v["lost_steps"], max_steps=v["max_steps"])
    stdp = replace(tracking_network(0).stdp, **{k: v[k] for k in STDP_FIELDS})
    return {"params": params, "stdp": stdp, "encoder": MaskEncoder(max_rate=v["max_rate"])}


def _run(v: dict, seed: int, steps: int, eval_steps: int | None) -> dict:
    from snakelab.coding import MaskEncoder
    from snakelab.tasks.tracking import evaluate_tracking, train_tracking
    from snakelab.tasks.tracks import training_sine

    b = _build(v)
    tr = train_tracking(steps, seed, params=b["params"], stdp=b["stdp"], encoder=b["encoder"])
    evs = [evaluate_tracking(tr.network, training_sine(side=s), steps=eval_steps, seed=seed,
                             encoder=MaskEncoder(max_rate=v["max_rate"])) for s in (1, -1)]
    return {"mean_abs_d": float(np.mean([e.mean_abs_offset for e in evs])),
            "kept": all(e.finished for e in evs),
            "kept_sides": sum(bool(e.finished) for e in evs),
            "episodes": len(tr.episodes), "learned_at": tr.learned_at()}


def episode_parameters(params, target: str = "target") -> dict[str, SweepParameter]:
    """The sweep's parameters of a tracking task's training episodes (its
    :class:`~snakelab.tasks.tracking.TrackingParams` ``params``: the start turn, the steps out of
    view that end an episode, the step limit), shared by the planar and the 3-D task."""
    return {
        "start_heading_spread": SweepParameter(
            "start_heading_spread", params.start_heading_spread, 0.0, math.pi / 4, unit="rad",
            doc=f"training episodes start turned by U(−spread, spread) from the {target}"),
        "lost_steps": SweepParameter("lost_steps", params.lost_steps, 1, 10**6, integer=True,
                                     doc="control steps out of view that end a training episode "
                                         "(§6.3.5)"),
        "max_steps": SweepParameter("max_steps", params.max_steps, 1, 10**6, integer=True,
                                    doc="step limit of a training episode (Fig. 6.8)"),
    }


@lru_cache(maxsize=None)
def sweep_spec() -> SweepSpec:
    """How ``snakelab sweep tracking`` trains and evaluates: train on the training sine, then
    evaluate along both of its sides (s = ±1): the mean |d| and whether the target was kept on
    both (§6.3.5, Fig. 6.10). Tracking builds every network through ``train_tracking(stdp=...)``."""
    from snakelab.coding import MaskEncoder
    from snakelab.tasks.tracking import TRAINING, tracking_network

    parameters = {
        "gamma": SweepParameter("gamma", TRAINING.gamma, 0.0, 1e3, lo_open=True,
                                doc="steepness γ of the reward r = 2/(1 + e^(−γd)) − 1 (eq. 6.3)"),
        **stdp_parameters(tracking_network(0).stdp, "Table A.3"),
        "max_rate": SweepParameter("max_rate", MaskEncoder().params.max_rate, 0.0, 1e4,
                                   lo_open=True, where="encoder", unit="Hz",
                                   doc="Poisson rate of a block full of target pixels (§6.3.2, "
                                       "Table A.3), in training and evaluation"),
        **episode_parameters(TRAINING, "target"),
    }
    return SweepSpec(
        parameters, aliases={"lambda": "reward_factor"},
        metrics={"mean_abs_d": "mean |d| (training sine, both sides)",
                 "kept": "target kept (both sides)", "kept_sides": "sides kept (of 2)",
                 "episodes": "training episodes",
                 "learned_at": "step learned (both sides full)"},
        headline=("mean_abs_d", "kept"), steps=25_000, quick_steps=1_500, eval_steps=None,
        quick_eval_steps=600, run=_run, build=_build)
