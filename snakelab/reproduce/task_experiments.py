"""R10: target tracking — the whole hierarchy learns to follow a moving target (thesis §6.3).

Training (Fig. 6.8): the R-STDP network of Table A.3 learns on the training sine (eq. 6.1),
mirrored at every reset, until an episode on each side has reached the 1,500-step limit.
Evaluation (Figs. 6.10–6.11): the frozen network along the training sine (both sides: mean |d|)
and the three test tracks of Fig. 6.4 (double sine, zigzag, ladder), each to its end; beside
it the hand-wired Braitenberg network and the untrained one, through the same stack.

- quick run: one training (seed of the run) until learned, at most 30,000 steps; the
  evaluation uses the network shipped in ``data/tracking_network.npz`` (trained by the command
  stored in it), so the quick report shows a fully trained snake in a minute;
- full run: five seeds, each trained for 25,000 steps and evaluated; the criterion must hold
  for at least four of them; mean ± sd over the seeds.
"""

from __future__ import annotations

import numpy as np

from snakelab.reproduce.registry import Context, Outcome, experiment
from snakelab.tasks import double_sine, ladder_path, training_sine, zigzag_path
from snakelab.tasks.tracking import (SHIPPED_NETWORK, baseline_networks, evaluate_tracking,
                                     load_trained, train_tracking)

#: The thesis's mean |d| on the training track (§6.3.5) and the training budget of R10.
THESIS_MEAN_ABS_D = 0.188
TRAINING_BUDGET = 30_000


def test_tracks() -> dict:
    """The three test tracks of Fig. 6.4, by name."""
    return {"double sine": double_sine(), "zigzag": zigzag_path(), "ladder": ladder_path()}


def evaluate(network, seed: int) -> dict:
    """Mean |d| on the training sine (both sides) and every test track's outcome."""
    train = [evaluate_tracking(network, training_sine(side=s), seed=seed) for s in (1, -1)]
    tests = {name: evaluate_tracking(network, tr, seed=seed) for name, tr in test_tracks().items()}
    return {"train": train, "tests": tests,
            "train_mean_abs_d": float(np.mean([e.mean_abs_offset for e in train])),
            "train_kept": all(e.finished for e in train),
            "tests_kept": {k: e.finished for k, e in tests.items()},
            "tests_mean_abs_d": {k: e.mean_abs_offset for k, e in tests.items()}}


def _verdict(learned_at, ev) -> bool:
    return (learned_at is not None and learned_at <= TRAINING_BUDGET and ev["train_kept"]
            and ev["train_mean_abs_d"] <= THESIS_MEAN_ABS_D and all(ev["tests_kept"].values()))


def _figure(evals: dict, training, title: str):
    import matplotlib.pyplot as plt

    from snakelab.tasks.plots import plot_paths, plot_weight_history, plot_weight_map

    fig = plt.figure(figsize=(15, 12), layout="constrained")
    grid = fig.add_gridspec(5, 3, height_ratios=[1, 1, 1, 1, 1.6])
    names = ["training sine"] + list(test_tracks())
    for k, name in enumerate(names):
        ax = fig.add_subplot(grid[k, :])
        paths, e0 = {}, None
        for label, ev in evals.items():
            e = ev["train"][0] if name == "training sine" else ev["tests"][name]
            e0 = e0 or e
            paths[label] = (e.record.head_pose[:, :2], e.lost_at)
        plot_paths(ax, e0.track, paths, e0.steps * 0.05, title=f"{name} (× where the target was lost)")
        ax.set_aspect("equal", adjustable="box")
        if k == 0:
            ax.legend(fontsize=8, ncol=4, loc="upper right")
    if training is not None:
        im = plot_weight_map([fig.add_subplot(grid[4, 0]), fig.add_subplot(grid[4, 1])],
                             training.weights[-1])
        fig.colorbar(im, ax=fig.axes[-2:], shrink=0.8, label="weight of the training run [pA]")
        plot_weight_history(fig.add_subplot(grid[4, 2]), training.weight_steps, training.weights)
    fig.suptitle(title)
    return fig


@experiment("R10", title="target tracking",
            thesis="Figs. 6.8–6.11: learned in ≈ 25,000 steps; mean |d| ≈ 0.188 on the training "
                   "track; follows the double-sine, zigzag and ladder tracks",
            criterion=f"an episode on each side of the training sine reaches the 1,500-step limit "
                      f"within {TRAINING_BUDGET:,} steps; mean |d| on the training sine ≤ "
                      f"{THESIS_MEAN_ABS_D}; each test track followed to its end (full run: "
                      f"in ≥ 4 of 5 seeds)")
def r10_target_tracking(ctx: Context) -> Outcome:
    seeds = [ctx.seed] if ctx.quick else [ctx.seed + k for k in range(5)]
    rows, first = [], None
    for seed in seeds:
        tr = train_tracking(TRAINING_BUDGET if ctx.quick else 25_000, seed=seed,
                            until_learned=ctx.quick)
        if ctx.quick:
            if not SHIPPED_NETWORK.is_file():
                return Outcome({}, None, note=f"the shipped network {SHIPPED_NETWORK} is missing")
            net, meta = load_trained(SHIPPED_NETWORK)
        else:
            net, meta = tr.network, None
        ev = evaluate(net, seed)
        rows.append((seed, tr, ev, meta))
        if first is None:
            first = (tr, ev)
    base = {name: evaluate(net, ctx.seed) for name, net in baseline_networks(ctx.seed).items()}
    ok = [_verdict(tr.learned_at(), ev) for _, tr, ev, _ in rows]
    passed = bool(ok[0]) if ctx.quick else sum(ok) >= 4
    d = np.array([ev["train_mean_abs_d"] for _, _, ev, _ in rows])
    learned = [tr.learned_at() for _, tr, _, _ in rows]
    measured = {
        "seeds": seeds, "criterion_met_per_seed": ok,
        "learned_at_step": learned,
        "train_mean_abs_d": d.tolist(), "train_mean_abs_d_mean_sd": [float(d.mean()), float(d.std())],
        "tests_kept_per_seed": [ev["tests_kept"] for _, _, ev, _ in rows],
        "tests_mean_abs_d_first": first[1]["tests_mean_abs_d"],
        "baselines": {name: {"train_mean_abs_d": ev["train_mean_abs_d"],
                             "train_kept": ev["train_kept"], "tests_kept": ev["tests_kept"],
                             "tests_lost_at": {k: e.lost_at for k, e in ev["tests"].items()}}
                      for name, ev in base.items()},
    }
    if ctx.quick:
        measured["evaluated_network"] = {"file": SHIPPED_NETWORK.name, "command": rows[0][3]["command"],
                                         "seed": rows[0][3]["seed"]}
    evals = {"trained": first[1], **base}
    fig = _figure(evals, first[0],
                  f"R10 target tracking: paths of the trained "
                  f"({'shipped network' if ctx.quick else f'seed {seeds[0]}'}), Braitenberg and "
                  f"untrained controllers; weights of the training run of seed {seeds[0]}")
    note = (f"{'quick: training of seed ' + str(seeds[0]) + ' until learned; evaluation of the shipped network' if ctx.quick else f'{sum(ok)} of 5 seeds meet the criterion'}"
            f"; mean |d| on the training sine {d.mean():.3f}"
            + (f" ± {d.std():.3f}" if len(d) > 1 else "") + f" (thesis {THESIS_MEAN_ABS_D})")
    return Outcome(measured, passed, fig, note, table=_table(evals))


def _table(evals: dict) -> str:
    """Markdown: per controller and track, whether the target was kept and the mean |d|."""
    names = ["training sine", *test_tracks()]
    lines = ["| controller | " + " | ".join(names) + " |", "|---" * (len(names) + 1) + "|"]
    for label, ev in evals.items():
        cells = []
        for name in names:
            runs = ev["train"] if name == "training sine" else [ev["tests"][name]]
            kept = all(e.finished for e in runs)
            lost = [e.lost_at for e in runs if e.lost_at is not None]
            d = np.mean([e.mean_abs_offset for e in runs])
            cells.append(f"kept, \\|d\\| {d:.3f}" if kept else
                         f"lost at step {min(lost)}, \\|d\\| {d:.3f}")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)
