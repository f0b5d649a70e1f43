"""R13 (beyond the thesis): target tracking on the 3-D modular snake (issue 24).

The thesis ends where this begins (§8.3.1 names the modular snake doing the tasks as future
work): the R-STDP network of Table A.3, the mask encoder, the decoder and the reward of §6.3
close the loop through the MuJoCo snake of chapter 7, its head camera mounted at +90° and its
head compensated, steering the sidewinding gait by its curvature, which glides to the command
as the planar bias does through the CPG's filter (eq. 4.15; docs/conventions.md#tracking-3d). The head camera is the ball's analytic projection (the
rendered frame costs 22–112 ms; the projection 0.07 ms).

Training: the mirrored 3-D training sine (:func:`~snakelab.tasks.tracking3d.training_sine_3d`)
for the printed 30,000 steps, each episode starting with the ball anywhere in the view (start
heading spread π/4); learned means an episode on each side has reached the 1,500-step limit
within them (``snakelab train tracking-3d``, :mod:`snakelab.tasks.tracking3d.entry`).
Evaluation: the frozen network along both sides of the training sine (2,400 steps each, as R10)
and the three test shapes of Fig. 6.4 scaled to the 3-D snake
(:func:`~snakelab.tasks.tracking3d.scaled_shapes_3d`), each to its end; beside it the planar
snake's shipped network used as it is (does it transfer?), the Braitenberg weights and the
untrained network, through the same stack.

- quick run: the shipped network (``data/tracking_3d_network.npz``, made by
  ``snakelab train tracking-3d --seed 0``: the full run's seed-0 network, the same numbers)
  along the five runs, no training and no baselines. Without a shipped file (a registry
  without the entry) the quick run trains seed 0 in place by the same command
  (:func:`snakelab.tasks.tracking3d.entry.train`: 30,000 steps, about 2 minutes);
- full run: five seeds trained and evaluated; the criterion must hold for at least four.
"""

from __future__ import annotations

import numpy as np

from snakelab.reproduce.registry import Context, Outcome, experiment, seeds_needed
from snakelab.tasks import registry

#: The thesis's mean |d| on the training track (§6.3.5): R10's bound, R13's too.
THESIS_MEAN_ABS_D = 0.188
#: Control steps within which the 3-D network must learn (issue 24).
TRAINING_BUDGET = 30_000
#: Control steps of a run along the training sine (as R10: 120 s).
SINE_STEPS = 2_400
#: The evaluation runs, by name: both sides of the training sine, then the test shapes.
EVAL_RUNS = ("training sine +1", "training sine -1", "double sine", "zigzag", "ladder")
#: The rows beside the trained network.
BESIDE = ("planar network", "Braitenberg", "untrained")


def _track(name: str):
    from snakelab.tasks.tracking3d import scaled_shape_3d, training_sine_3d

    if name.startswith("training sine"):
        return training_sine_3d(side=1 if name.endswith("+1") else -1)
    return scaled_shape_3d(name)


def _steps(name: str) -> int:
    from snakelab.tasks.tracking3d import track_seconds

    if name.startswith("training sine"):
        return SINE_STEPS
    return int(round(track_seconds(_track(name)) / 0.05))


def _run(network, name: str, seed: int) -> dict:
    """One frozen run: what the verdict and the figure need (no records kept)."""
    from snakelab.tasks.tracking3d.entry import evaluate

    ev = evaluate(network, _track(name), steps=_steps(name), seed=seed)
    return {"finished": bool(ev.finished), "lost_at": ev.lost_at,
            "mean_abs_d": float(ev.mean_abs_offset), "steps": ev.steps,
            "path": np.asarray(ev.record.head_pose[:, :2], dtype=np.float32)}


def _network(name: str, seed: int):
    if name == "shipped":
        return registry.load_shipped("tracking-3d")[0]
    if name == "planar network":
        return registry.load_shipped("tracking")[0]
    from snakelab.tasks.tracking3d.entry import baselines

    return baselines(seed)[name]


def _r13_evaluation(name: str, seed: int, run: str) -> dict:
    """R13's part: the network ``name`` along the run ``run``."""
    return _run(_network(name, seed), run, seed)


def _r13_trained_run(seed: int):
    """R13's part in a full run: one seed's training (30,000 steps) and its
    five runs: (learned_at, trained steps, {run: result})."""
    from snakelab.tasks.tracking3d.entry import train

    tr = train(TRAINING_BUDGET, seed)
    return tr.learned_at(), tr.steps, {run: _run(tr.network, run, seed) for run in EVAL_RUNS}


def _shipped() -> bool:
    """Whether the task ``tracking-3d`` is registered with a shipped network."""
    try:
        registry.get("tracking-3d").shipped_path()
    except (ValueError, FileNotFoundError):
        return False
    return True


def _parts(ctx: Context) -> list:
    if ctx.quick:
        if not _shipped():
            return [(_r13_trained_run, (seed,)) for seed in ctx.seeds(1)]
        return [(_r13_evaluation, ("shipped", seed, run)) for seed in ctx.seeds(1)
                for run in EVAL_RUNS]
    out = [(_r13_trained_run, (seed,)) for seed in ctx.seeds(5)]
    return out + [(_r13_evaluation, (name, ctx.seed, run)) for name in BESIDE
                  for run in EVAL_RUNS]


def summary_of(runs: dict) -> dict:
    """The verdict's numbers of one network's five runs."""
    sine = [runs["training sine +1"], runs["training sine -1"]]
    return {"train_mean_abs_d": float(np.mean([r["mean_abs_d"] for r in sine])),
            "train_kept": all(r["finished"] for r in sine),
            "tests_kept": {k: runs[k]["finished"] for k in EVAL_RUNS[2:]},
            "tests_mean_abs_d": {k: runs[k]["mean_abs_d"] for k in EVAL_RUNS[2:]},
            "lost_at": {k: runs[k]["lost_at"] for k in EVAL_RUNS}}


def verdict(learned_at, s: dict) -> bool:
    """Learned within the budget, both sides of the training sine and every test shape kept to
    the end, mean |d| on the training sine ≤ 0.188 (R10's reading of the bound)."""
    return (learned_at is not None and learned_at <= TRAINING_BUDGET and s["train_kept"]
            and s["train_mean_abs_d"] <= THESIS_MEAN_ABS_D and all(s["tests_kept"].values()))


def table(rows: dict) -> str:
    """Markdown: per network and run, kept or where lost, and the mean |d|."""
    lines = ["| network | " + " | ".join(EVAL_RUNS) + " |", "|---" * (len(EVAL_RUNS) + 1) + "|"]
    for label, runs in rows.items():
        cells = [(f"kept, \\|d\\| {r['mean_abs_d']:.3f}" if r["finished"] else
                  f"lost at step {r['lost_at']}, \\|d\\| {r['mean_abs_d']:.3f}")
                 for r in (runs[k] for k in EVAL_RUNS)]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def figure(rows: dict, title: str):
    """The head's path of every network along each run, over the ball's track."""
    import matplotlib.pyplot as plt

    from snakelab.figures import plot_paths

    fig = plt.figure(figsize=(15, 13), layout="constrained")
    grid = fig.add_gridspec(len(EVAL_RUNS), 1)
    for k, run in enumerate(EVAL_RUNS):
        ax = fig.add_subplot(grid[k, 0])
        steps = max(r[run]["steps"] for r in rows.values())
        plot_paths(ax, _track(run), {label: (r[run]["path"], r[run]["lost_at"])
                                     for label, r in rows.items()}, steps * 0.05,
                   title=f"{run} (× where the ball was lost; the trained network must keep it "
                         f"to the end)")
        ax.set_aspect("equal", adjustable="box")
        if k == 0:
            ax.legend(fontsize=8, ncol=4, loc="upper right")
    fig.suptitle(title)
    return fig


@experiment("R13", random=True, own_seeds=True, title="target tracking on the 3-D body "
            "(beyond the thesis)", parts=_parts,
            thesis="beyond the thesis: §8.3.1 names the modular snake doing the tasks as future "
                   "work; no published result. Reference: R10's bounds (Figs. 6.8–6.11)",
            criterion=f"trained in closed loop on the 3-D training sine, an episode on each side "
                      f"reaches the 1,500-step limit within {TRAINING_BUDGET:,} steps; the frozen "
                      f"network keeps the ball to the end of both sides of the training sine and "
                      f"of the double sine, zigzag and ladder scaled to the 3-D snake, with mean "
                      f"|d| on the training sine ≤ {THESIS_MEAN_ABS_D} (full run: in ≥ 4 of 5 "
                      f"seeds; with --seeds N: in ≥ ⌈0.8 N⌉ of N; quick: the shipped network)")
def r13_tracking_3d(ctx: Context) -> Outcome:
    shipped = ctx.quick and _shipped()
    if shipped:
        meta = registry.load_shipped("tracking-3d")[1]
        per_seed = [(seed, meta.get("learned_at_step"), meta.get("trained_steps"),
                     {run: ctx.part(_r13_evaluation, "shipped", seed, run) for run in EVAL_RUNS})
                    for seed in ctx.seeds(1)]
        beside = {}
    elif ctx.quick:
        per_seed = [(seed, *ctx.part(_r13_trained_run, seed)) for seed in ctx.seeds(1)]
        beside = {}
    else:
        per_seed = [(seed, *ctx.part(_r13_trained_run, seed)) for seed in ctx.seeds(5)]
        beside = {name: {run: ctx.part(_r13_evaluation, name, ctx.seed, run)
                         for run in EVAL_RUNS} for name in BESIDE}
    sums = [summary_of(runs) for *_, runs in per_seed]
    ok = [verdict(learned, s) for (_, learned, _, _), s in zip(per_seed, sums)]
    n = len(per_seed)
    passed = bool(ok[0]) if n == 1 else sum(ok) >= seeds_needed(n)
    d = np.array([s["train_mean_abs_d"] for s in sums])
    kept = sum(sum(s["tests_kept"].values()) for s in sums)
    measured = {
        "beyond_the_thesis": True,
        "seeds": [p[0] for p in per_seed], "criterion_met_per_seed": ok,
        "learned_at_step": [p[1] for p in per_seed],
        "trained_steps": [p[2] for p in per_seed],
        "train_mean_abs_d": d.tolist(),
        "train_mean_abs_d_mean_sd": [float(d.mean()), float(d.std())],
        "tests_kept_per_seed": [s["tests_kept"] for s in sums],
        "tests_mean_abs_d_per_seed": [s["tests_mean_abs_d"] for s in sums],
        "lost_at_per_seed": [s["lost_at"] for s in sums],
        "beside": {name: summary_of(runs) for name, runs in beside.items()},
    }
    if shipped:
        measured["evaluated_network"] = {"file": registry.get("tracking-3d").shipped,
                                         "command": meta["command"], "seed": meta["seed"]}
    elif ctx.quick:
        measured["evaluated_network"] = {"file": None, "seed": per_seed[0][0],
                                         "command": "snakelab.tasks.tracking3d.entry.train("
                                                    f"{TRAINING_BUDGET}, {per_seed[0][0]}), "
                                                    "in place: no network shipped yet"}
    first = ("shipped network" if shipped else f"trained network (seed {per_seed[0][0]})")
    rows = {first: per_seed[0][3], **beside}
    fig = figure(rows, "R13 (beyond the thesis) target tracking on the 3-D body: head paths of "
                       f"the {first}" + (", the planar network as it is, Braitenberg and "
                                         "untrained" if beside else ""))
    learned = ", ".join("never" if s is None else f"{s:,}" for s in measured["learned_at_step"])
    head = ("quick: the shipped network" if shipped else
            f"quick: seed {per_seed[0][0]} trained in place (no network shipped yet: issue 24 "
            f"ships one only when the full run meets the criterion)" if ctx.quick else
            f"{sum(ok)} of {n} seeds meet the criterion")
    note = (f"**Beyond the thesis** (issue 24; no published result to compare with). {head}; "
            f"mean |d| on the training sine {d.mean():.3f}"
            + (f" ± {d.std():.3f} (mean ± sd over the seeds)" if n > 1 else "")
            + f" (R10's bound {THESIS_MEAN_ABS_D})")
    lost = {}
    for runs in measured["lost_at_per_seed"]:
        for run, step in runs.items():
            lost[run] = lost.get(run, 0) + (step is not None)
    if any(lost.values()):
        note += "; lost (where the criterion fails): " + ", ".join(
            f"{run} in {k} of {n} seed{'s' if n > 1 else ''}" for run, k in lost.items() if k)
        note += " (why: docs/conventions.md#tracking-3d)"
    if beside:
        note += "; beside: " + "; ".join(
            f"{name} {s['train_mean_abs_d']:.3f} on the training sine, "
            f"{'kept' if s['train_kept'] else 'lost'} there, test shapes kept "
            f"{sum(s['tests_kept'].values())} of 3" for name, s in measured["beside"].items())
    summary = (f"learned at step {learned}; mean |d| {d.mean():.3f} on the training sine "
               f"(bound {THESIS_MEAN_ABS_D}); test shapes kept {kept} of {3 * n}; "
               f"{sum(ok)} of {n} meet the criterion")
    return Outcome(measured, passed, fig, note, table=table(rows), summary=summary)
