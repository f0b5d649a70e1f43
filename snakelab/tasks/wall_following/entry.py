"""Wall following in the task registry: how a training is summarised, and how the task is
swept (``snakelab train wall-following``, ``snakelab sweep wall-following``; thesis §6.5).

Units: SI, Hz, pA, ms (the synapses' time constants).
"""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache

from snakelab.tasks.registry import (STDP_FIELDS, SweepParameter, SweepSpec, stdp_parameters,
                                     sweep_network_rng)

__all__ = ["summarize", "sweep_spec"]


def summarize(result) -> tuple[dict, str]:
    """(facts for the saved file, one printed line) of a :func:`train_wall_following` result."""
    from snakelab.tasks.avoidance.entry import episode_counts

    terminations, episodes = episode_counts(result.episodes)
    laps = result.laps_finished()
    extra = {"steps": result.steps, "episodes": len(result.episodes),
             "terminations": terminations,
             "laps_finished": {"+1": laps[1], "-1": laps[-1]},
             "wall_seconds": round(result.wall_seconds, 1)}
    return extra, (f"trained {result.steps} steps in {episodes}; laps finished: {laps[1]} in "
                   f"the positive direction, {laps[-1]} in the negative; "
                   f"{result.wall_seconds:.0f} s")


def _build(v: dict, eval_steps: int | None = None) -> dict:
    from snakelab.coding import DVSEncoderParams
    from snakelab.tasks.wall_following import (DEFAULT_ENCODING, WallFollowingParams,
                                               wall_following_network)

    params = replace(WallFollowingParams(), wall_height=v["wall_height"], width=v["width"])
    evaluation = params if eval_steps is None else replace(params, max_steps=eval_steps)
    return {"params": params, "evaluation": evaluation,
            "stdp": replace(wall_following_network(0).stdp, **{k: v[k] for k in STDP_FIELDS}),
            "encoder": replace(DVSEncoderParams(normalise=DEFAULT_ENCODING),
                               max_rate=v["max_rate"], n_frames=v["n_frames"])}


def _run(v: dict, seed: int, steps: int, eval_steps: int | None) -> dict:
    import numpy as np

    from snakelab.coding import EventRateEncoder
    from snakelab.snn import RSTDPNetwork
    from snakelab.tasks.wall_following import (evaluate_wall_following, train_wall_following,
                                               wall_following_network)

    b = _build(v, eval_steps)
    network = None
    defaults = sweep_spec().defaults()
    if any(v[k] != defaults[k] for k in STDP_FIELDS):
        rng = sweep_network_rng(seed)
        base = wall_following_network(rng)
        network = RSTDPNetwork(base.n_inputs, base.n_outputs, lif=base.lif, stdp=b["stdp"],
                               w_init=np.array(base.weights), rng=rng, plastic=True)
    tr = train_wall_following(steps, seed, params=b["params"], network=network,
                              encoder=EventRateEncoder(b["encoder"]))
    ev = evaluate_wall_following(tr.network, v["wall_height"], 1, seed, params=b["evaluation"],
                                 encoder=EventRateEncoder(b["encoder"]))
    return {"error": float(ev.error), "finished": bool(ev.finished), "laps": float(ev.laps),
            "mean_inner": float(ev.mean_inner), "length": float(ev.length),
            "episodes": len(tr.episodes)}


@lru_cache(maxsize=None)
def sweep_spec() -> SweepSpec:
    """How ``snakelab sweep wall-following`` trains and evaluates: train in the maze, then
    one lap of it: the error (mean |d|), whether the lap was finished, the lap progress
    (Table 6.1)."""
    from snakelab.tasks.wall_following import WallFollowingParams, wall_following_network

    from snakelab.tasks.wall_following import wall_following_encoder

    p, enc = WallFollowingParams(), wall_following_encoder().params     # the task's encoding
    parameters = {
        "wall_height": SweepParameter("wall_height", p.wall_height, 0.0, 100.0, lo_open=True,
                                      unit="m", doc="height of the maze's walls (§6.5, Table 6.1)"
                                                    ", in training and evaluation"),
        # the maze's own bounds at its other defaults: ≥ 4 × the wall thickness, ≤ the
        # segment / 1.5 (the sweep said [0.1, 100] and the task refused most of it)
        "width": SweepParameter("width", p.width, max(0.1, 4 * p.thickness), p.segment / 1.5,
                                unit="m",
                                doc="corridor width, between the walls' centre lines (§6.5.1): "
                                    "at least 4 × the wall thickness and at most the segment / "
                                    "1.5 (the range above is the default maze's)"),
        **stdp_parameters(wall_following_network(0).stdp, "Table A.5",
                          "; it is c_r of eq. 6.4, alias c_r"),
        "max_rate": SweepParameter("max_rate", enc.max_rate, 0.0, 1e4, lo_open=True,
                                   where="encoder", unit="Hz",
                                   doc="Poisson rate of the busiest block of events (§6.5.2, "
                                       "Table A.5), in training and evaluation"),
        "n_frames": SweepParameter("n_frames", enc.n_frames, 1, 1000, integer=True,
                                   where="encoder", doc="event frames summed per encoding "
                                                        "(§6.5.2: 10)"),
    }
    return SweepSpec(
        parameters, aliases={"lambda": "reward_factor", "c_r": "reward_factor"},
        metrics={"error": "error, mean |d| [m]", "finished": "lap finished",
                 "laps": "lap progress", "mean_inner": "mean d towards the inner wall [m]",
                 "length": "track length [m]", "episodes": "training episodes"},
        headline=("error", "finished", "laps"), steps=30_000, quick_steps=1_500,
        eval_steps=None, quick_eval_steps=1_500, run=_run, build=_build)
