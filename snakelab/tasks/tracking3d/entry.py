"""Target tracking on the 3-D body for the task registry (beyond the thesis; issue 24): how it is
trained, summarised and swept, the functions the ``"tracking-3d"`` entry names (its shipped network is seed 0 of R13's full
run, which meets R13's criterion in 5 of 5 seeds: docs/conventions.md#tracking-3d).

Training and evaluation here take the analytic projection of the ball as the head camera
(``sensor="projection"``: 0.07 ms against 22–112 ms a rendered frame, so a 30,000-step training
takes about 2 minutes instead of 20–45; docs/conventions.md#tracking-3d). Training runs the
whole budget, the thesis's 30,000 steps, with episodes that start with the ball anywhere in the
view (:data:`~snakelab.tasks.tracking3d.TRAINING_3D`: start heading spread π/4); stopping as
soon as learned (``until_learned=True``, the planar task's rule, the choice until the third
round) leaves the view's outer columns unlearned. Both were chosen on seeds 0–1 and the
selection scenes alone (docs/conventions.md#tracking-3d).

Units: SI, rad, Hz, pA, ms (the synapses' time constants); budgets in control steps of 50 ms.
"""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache

import numpy as np

from snakelab.tasks.registry import STDP_FIELDS, SweepParameter, SweepSpec, stdp_parameters

__all__ = ["TRAINING_BUDGET_3D", "TRAINING_PROJECTION", "baselines", "evaluate", "summarize",
           "sweep_spec", "train"]

#: The training budget of the 3-D task (control steps; issue 24: learned within 30,000).
TRAINING_BUDGET_3D = 30_000


def _training_params():
    from snakelab.tasks.tracking3d.task import TRAINING_3D

    return replace(TRAINING_3D, sensor="projection")


#: The training parameters: :data:`~snakelab.tasks.tracking3d.TRAINING_3D` with the projection.
TRAINING_PROJECTION = _training_params()


def train(steps: int = TRAINING_BUDGET_3D, seed: int = 0, *, progress: bool = False,
          params=None, stdp=None, pace=None, until_learned: bool = False):
    """Train the 3-D tracking network on the mirrored training sine with the projection for
    ``steps`` control steps (or, with ``until_learned``, until an episode on each side has
    reached the step limit, at most ``steps``).

    Args:
        steps: the budget (≥ 1).
        seed: the seed of everything random.
        progress: a progress bar.
        params: the task's parameters (default :data:`TRAINING_PROJECTION`).
        stdp: synapse parameters of the fresh network (default Table A.3's).
        pace: the speed stage (default that of
            :func:`~snakelab.tasks.tracking3d.tracking_3d_stack`).
        until_learned: stop once learned (the second round's rule, a named variant).

    Returns:
        a :class:`~snakelab.tasks.tracking3d.Tracking3DTraining` (its ``budget`` is ``steps``).
    """
    from snakelab.tasks.tracking3d.control import train_tracking_3d, tracking_3d_network

    net = None
    if stdp is not None:
        from snakelab.tasks.registry import sweep_network_rng
        from snakelab.tasks.tracking import tracking_network

        net = tracking_network(sweep_network_rng(seed), stdp=stdp)
    return train_tracking_3d(steps, seed, params=params or TRAINING_PROJECTION, network=net,
                             progress=progress, until_learned=until_learned, pace=pace)


def evaluate(network, track=None, *, steps: int = 600, seed: int = 0, pace=None, params=None):
    """:func:`~snakelab.tasks.tracking3d.evaluate_tracking_3d` with the projection (``pace``:
    the speed stage, default that of :func:`~snakelab.tasks.tracking3d.tracking_3d_stack`;
    ``params``: the task's other parameters, default
    :class:`~snakelab.tasks.tracking3d.Tracking3DParams`)."""
    from snakelab.tasks.tracking3d.control import evaluate_tracking_3d

    return evaluate_tracking_3d(network, track, steps=steps, seed=seed, sensor="projection",
                                pace=pace, params=params)


def baselines(seed: int = 0) -> dict:
    """The planar task's two baselines, frozen, which fit the 3-D stack as they are (the same
    64 → 2 network): ``"Braitenberg"`` and ``"untrained"``
    (:func:`snakelab.tasks.tracking.baseline_networks`)."""
    from snakelab.tasks.tracking import baseline_networks

    return baseline_networks(seed)


def summarize(result) -> tuple[dict, str]:
    """(facts for the saved file, one printed line) of a :func:`train` result. ``steps`` is
    the budget asked for (``--steps``), ``trained_steps`` the control steps it ran."""
    learned = result.learned_at()
    n = len(result.episodes)
    budget = result.budget if result.budget is not None else result.steps
    if learned is None:
        state = "not learned yet (no full episode on both sides)"
    else:
        state = (f"learned (both sides reached the step limit) at step {learned}, "
                 + ("stopped there" if learned == result.steps else "trained on to the end"))
    line = (f"trained {result.steps} steps (budget {budget}) in {n} episode"
            f"{'s' if n != 1 else ''}; {state}; last episode mean |d| "
            f"{result.episodes[-1]['mean_abs_offset']:.3f}")
    return {"steps": budget, "trained_steps": result.steps, "episodes": n,
            "learned_at_step": learned, "sensor": "projection"}, line


def _build(v: dict) -> dict:
    from snakelab.tasks.tracking import tracking_network

    params = replace(TRAINING_PROJECTION, gamma=v["gamma"],
                     start_heading_spread=v["start_heading_spread"],
                     lost_steps=v["lost_steps"], max_steps=v["max_steps"])
    stdp = replace(tracking_network(0).stdp, **{k: v[k] for k in STDP_FIELDS})
    return {"params": params, "stdp": stdp}


def _run(v: dict, seed: int, steps: int, eval_steps: int | None) -> dict:
    from snakelab.tasks.tracking3d.task import training_sine_3d

    b = _build(v)
    tr = train(steps, seed, params=b["params"], stdp=b["stdp"])
    evs = [evaluate(tr.network, training_sine_3d(side=s), steps=eval_steps or 2_400, seed=seed)
           for s in (1, -1)]
    return {"mean_abs_d": float(np.mean([e.mean_abs_offset for e in evs])),
            "kept": all(e.finished for e in evs),
            "kept_sides": sum(bool(e.finished) for e in evs),
            "episodes": len(tr.episodes), "learned_at": tr.learned_at()}


@lru_cache(maxsize=None)
def sweep_spec() -> SweepSpec:
    """How ``snakelab sweep tracking-3d`` trains (the whole budget) and evaluates: along both
    sides of the 3-D training sine, the mean |d| and whether the ball was kept on both."""
    from snakelab.tasks.tracking import tracking_network
    from snakelab.tasks.tracking.entry import episode_parameters

    t = TRAINING_PROJECTION
    parameters = {
        "gamma": SweepParameter("gamma", t.gamma, 0.0, 1e3, lo_open=True,
                                doc="steepness γ of the reward r = 2/(1 + e^(−γd)) − 1 (eq. 6.3)"),
        **stdp_parameters(tracking_network(0).stdp, "Table A.3"),
        **episode_parameters(t, "ball"),
    }
    return SweepSpec(
        parameters, aliases={"lambda": "reward_factor"},
        metrics={"mean_abs_d": "mean |d| (3-D training sine, both sides)",
                 "kept": "ball kept (both sides)", "kept_sides": "sides kept (of 2)",
                 "episodes": "training episodes",
                 "learned_at": "step learned (both sides full)"},
        headline=("mean_abs_d", "kept"), steps=TRAINING_BUDGET_3D, quick_steps=1_500,
        eval_steps=2_400, quick_eval_steps=600, run=_run, build=_build)
