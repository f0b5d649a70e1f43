"""R10: target tracking (thesis §6.3), R11: tracking with obstacle avoidance (§6.4) and R12:
wall following with an event camera (§6.5).

R10 — the whole hierarchy learns to follow a moving target.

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

``--seeds N`` overrides the number of seeds of R10, R11 and R12 (quick: 1, full: 5): they then
run the seeds ``seed`` … ``seed + N − 1`` and are met in at least ⌈0.8 N⌉ of them (4 of 5 as
before).

R11 — two sub-networks and a selector (Algorithms 2–3, Figs. 6.14–6.18): the shipped tracking
network steers (frozen), the coward avoidance network of Table A.4 learns in the two mirrored
pairs of training scenes (an obstacle in the follower's way at a bend, Fig. 6.13(b); a door
right after a bend), equal time on each, from Algorithm 2's terminal reward carrying the dopamine
of its episode (docs/conventions.md#avoidance); then both run frozen through the unseen
two-rooms scene (Fig. 6.14), beside the tracking network alone and a hand-wired coward network at
the maximum weight. Quick: a 6,000-step training of the run's seed shows the learning, and the
verdict is the pair shipped in ``data/avoidance_network.npz`` (20,000 steps, seed 0; as R10's
quick run evaluates the shipped tracking network); full: five seeds, 20,000 steps each, each
pair evaluated, the criterion in at least four.

R12 — Table 6.1: the network of Table A.5 learns on 2 m walls for 30,000 steps and runs frozen
for one lap in the positive direction at each wall height 0.5–3 m; per height the mean
distance, the error (mean |d|) and the track length (the head's path over one gait period)
beside the thesis's, with the untrained network and the hand-wired balance controller
(:func:`~snakelab.tasks.wall_following.balance_weights`). Quick: the shipped network
``data/wall_following_network.npz`` (no training; ``--seeds N``: N seeds of its Poisson
inputs); full: five seeds trained and evaluated, the criterion in at least four. The stretch
goal (error ≤ the thesis's at every height) is reported beside the verdict, not in it.
"""

from __future__ import annotations

import math

import numpy as np

from snakelab.reproduce import criteria
from snakelab.reproduce.registry import Context, Outcome, experiment, seeds_needed
from snakelab.tasks import double_sine, ladder_path, registry, training_sine, zigzag_path
from snakelab.tasks.tracking import baseline_networks, evaluate_tracking, train_tracking
# R12's tolerances (error ≤ 1.25 × the thesis's, length within ± 5 %): the task's, which
# notebook 11's figures draw too
from snakelab.tasks.wall_following import ERROR_FACTOR, LENGTH_TOLERANCE

#: The thesis's mean |d| on the training track (§6.3.5) and the training budget of R10.
THESIS_MEAN_ABS_D = 0.188
TRAINING_BUDGET = 30_000


def _missing(task: str) -> str | None:
    """Why the shipped network of ``task`` cannot be read (``None``: it can)."""
    try:
        registry.get(task).shipped_path()
    except FileNotFoundError as exc:
        return f"the shipped network of {task} is missing: {exc}"
    return None


def test_tracks() -> dict:
    """The three test tracks of Fig. 6.4, by name."""
    return {"double sine": double_sine(), "zigzag": zigzag_path(), "ladder": ladder_path()}


#: The evaluation runs of R10, by name: both sides of the training sine, then the test tracks.
EVAL_RUNS = ("training sine +1", "training sine -1", "double sine", "zigzag", "ladder")


def _eval_track(name: str):
    if name.startswith("training sine"):
        return training_sine(side=1 if name.endswith("+1") else -1)
    return test_tracks()[name]


def evaluate(network, seed: int, runs: dict | None = None) -> dict:
    """Mean |d| on the training sine (both sides) and every test track's outcome.

    Args:
        network: the frozen network.
        seed: seed of the Poisson inputs.
        runs: the evaluations of :data:`EVAL_RUNS` by name, when computed elsewhere (R10's
            parts); None runs them here.
    """
    if runs is None:
        runs = {name: evaluate_tracking(network, _eval_track(name), seed=seed)
                for name in EVAL_RUNS}
    train = [runs["training sine +1"], runs["training sine -1"]]
    tests = {name: runs[name] for name in test_tracks()}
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

    from snakelab.figures import plot_paths, plot_weight_history, plot_weight_map

    fig = plt.figure(figsize=(17, 12), layout="constrained")
    grid = fig.add_gridspec(5, 4, height_ratios=[1, 1, 1, 1, 1.6])
    names = ["training sine"] + list(test_tracks())
    for k, name in enumerate(names):
        ax = fig.add_subplot(grid[k, :])
        paths, e0 = {}, None
        for label, ev in evals.items():
            e = ev["train"][0] if name == "training sine" else ev["tests"][name]
            e0 = e0 or e
            paths[label] = (e.record.head_pose[:, :2], e.lost_at)
        plot_paths(ax, e0.track, paths, e0.steps * 0.05,
                   title=f"{name} (× where the target was lost; criterion: the trained snake "
                         f"follows {'both sides' if name == 'training sine' else 'it'} to the end)")
        ax.set_aspect("equal", adjustable="box")
        if k == 0:
            ax.legend(fontsize=8, ncol=4, loc="upper right")
    if training is not None:
        im = plot_weight_map([fig.add_subplot(grid[4, 0]), fig.add_subplot(grid[4, 1])],
                             training.weights[-1])
        fig.colorbar(im, ax=fig.axes[-2:], shrink=0.8, label="weight of the training run [pA]")
        ax = plot_weight_history(fig.add_subplot(grid[4, 2]), training.weight_steps,
                                 training.weights)
        _r10_budget(ax, training.learned_at())
    _r10_offsets(fig.add_subplot(grid[4, 3]), evals)
    fig.suptitle(title)
    return fig


def _r10_budget(ax, learned_at) -> None:
    """R10's training budget (:data:`TRAINING_BUDGET`) on the weight history, and the step at
    which the run learned (None: never)."""
    criteria.vline(ax, TRAINING_BUDGET, f"learned within {TRAINING_BUDGET:,} steps")
    if learned_at is not None:
        ax.axvline(learned_at, color="tab:green", ls=":", lw=1.2,
                   label=f"learned at step {learned_at:,}")
    ax.legend(fontsize=7, loc="center")       # between the training curves and the budget


def _r10_offsets(ax, evals: dict) -> None:
    """Mean |d| on the training sine per controller against :data:`THESIS_MEAN_ABS_D` (the
    criterion applies to the trained network; the others are baselines)."""
    names = list(evals)
    d = [evals[n]["train_mean_abs_d"] for n in names]
    ax.bar(range(len(names)), d, 0.6, color=[f"C{k}" for k in range(len(names))])
    for k, n in enumerate(names):
        ax.text(k, d[k], f"{d[k]:.3f}" + ("" if evals[n]["train_kept"] else "\nlost"),
                ha="center", va="bottom", fontsize=8)
    criteria.hline(ax, THESIS_MEAN_ABS_D, f"trained ≤ {THESIS_MEAN_ABS_D}")
    ax.set_xticks(range(len(names)), names, fontsize=8, rotation=15)
    ax.set(ylabel="mean |d| on the training sine", title="offset from the target",
           ylim=(0, 1.35 * max(THESIS_MEAN_ABS_D, *d)))
    ax.legend(fontsize=8, loc="upper left")


def _r10_training(steps: int, seed: int, until_learned: bool):
    """R10's part: one training of the tracking network."""
    return train_tracking(steps, seed=seed, until_learned=until_learned)


def _r10_network(name: str, seed: int):
    """The network R10 evaluates by name: ``"shipped"`` or a baseline of ``seed``."""
    if name == "shipped":
        return registry.load_shipped("tracking")[0]
    return baseline_networks(seed)[name]


def _r10_evaluation(name: str, seed: int, run: str):
    """R10's part: the network ``name`` along the evaluation run ``run`` (:data:`EVAL_RUNS`)."""
    return evaluate_tracking(_r10_network(name, seed), _eval_track(run), seed=seed)


def _r10_trained_run(seed: int):
    """R10's part in a full run: one seed's training (25,000 steps) and its evaluation."""
    tr = _r10_training(25_000, seed, False)
    return tr, evaluate(tr.network, seed)


def _r10_evaluate(ctx: Context, name: str, seed: int) -> dict:
    return evaluate(None, seed, {run: ctx.part(_r10_evaluation, name, seed, run)
                                 for run in EVAL_RUNS})


def _r10_parts(ctx: Context) -> list:
    """R10's independent pieces: per seed the training (quick: and the shipped network's five
    runs; full: training and evaluation together), and the baselines' runs."""
    out = []
    for seed in ctx.seeds(1 if ctx.quick else 5):
        if ctx.quick:
            out.append((_r10_training, (TRAINING_BUDGET, seed, True)))
            if not _missing("tracking"):
                out += [(_r10_evaluation, ("shipped", seed, run)) for run in EVAL_RUNS]
        else:
            out.append((_r10_trained_run, (seed,)))
    out += [(_r10_evaluation, (name, ctx.seed, run)) for name in ("Braitenberg", "untrained")
            for run in EVAL_RUNS]
    return out


@experiment("R10", random=True, own_seeds=True, title="target tracking", parts=_r10_parts,
            thesis="Figs. 6.8–6.11: learned in ≈ 25,000 steps; mean |d| ≈ 0.188 on the training "
                   "track; follows the double-sine, zigzag and ladder tracks",
            criterion=f"an episode on each side of the training sine reaches the 1,500-step limit "
                      f"within {TRAINING_BUDGET:,} steps; mean |d| on the training sine ≤ "
                      f"{THESIS_MEAN_ABS_D}; each test track followed to its end (full run: "
                      f"in ≥ 4 of 5 seeds; with --seeds N: in ≥ ⌈0.8 N⌉ of N)")
def r10_target_tracking(ctx: Context) -> Outcome:
    seeds = ctx.seeds(1 if ctx.quick else 5)
    rows, first = [], None
    for seed in seeds:
        if ctx.quick:
            tr = ctx.part(_r10_training, TRAINING_BUDGET, seed, True)
            if _missing("tracking"):
                return Outcome({}, None, note=_missing("tracking"))
            meta = registry.load_shipped("tracking")[1]
            ev = _r10_evaluate(ctx, "shipped", seed)
        else:
            (tr, ev), meta = ctx.part(_r10_trained_run, seed), None
        rows.append((seed, tr, ev, meta))
        if first is None:
            first = (tr, ev)
    base = {name: _r10_evaluate(ctx, name, ctx.seed) for name in baseline_networks(ctx.seed)}
    ok = [_verdict(tr.learned_at(), ev) for _, tr, ev, _ in rows]
    passed = bool(ok[0]) if len(seeds) == 1 else sum(ok) >= seeds_needed(len(seeds))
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
        measured["evaluated_network"] = {"file": registry.get("tracking").shipped,
                                         "command": rows[0][3]["command"],
                                         "seed": rows[0][3]["seed"]}
    evals = {"trained": first[1], **base}
    fig = _figure(evals, first[0],
                  f"R10 target tracking: paths of the trained "
                  f"({'shipped network' if ctx.quick else f'seed {seeds[0]}'}), Braitenberg and "
                  f"untrained controllers; weights of the training run of seed {seeds[0]}")
    if ctx.quick:
        head = (f"quick: training of seed {seeds[0]} until learned" if len(seeds) == 1 else
                f"quick: training of seeds {seeds[0]} … {seeds[-1]} until learned, {sum(ok)} of "
                f"{len(seeds)} seeds meet the criterion")
        head += "; evaluation of the shipped network"
    else:
        head = f"{sum(ok)} of {len(seeds)} seeds meet the criterion"
    note = (head + f"; mean |d| on the training sine {d.mean():.3f}"
            + (f" ± {d.std():.3f}" if len(d) > 1 else "") + f" (thesis {THESIS_MEAN_ABS_D})")
    kept = measured["tests_kept_per_seed"]
    n_kept = sum(sum(map(bool, k.values())) for k in kept)
    n_tests = sum(len(k) for k in kept)
    learned_at = ", ".join("never" if s is None else f"{s:,}" for s in measured["learned_at_step"])
    summary = (f"learned at step {learned_at}; "
               f"mean |d| {d.mean():.3f} on the training sine (thesis {THESIS_MEAN_ABS_D}); "
               f"test tracks kept {n_kept} of {n_tests}")
    return Outcome(measured, passed, fig, note, table=_table(evals), summary=summary)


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


# --------------------------------------------------------------------------------------------
# R11: tracking with obstacle avoidance (thesis §6.4)
# --------------------------------------------------------------------------------------------
#: The thesis's mean heading error in the unseen two-rooms scene (§6.4.6: 0.148 rad, 8.5°).
THESIS_MEAN_HEADING_ERROR = 0.148
#: Control steps of avoidance training: quick run and full run (per seed).
AVOIDANCE_STEPS_QUICK = 6_000
AVOIDANCE_STEPS_FULL = 20_000


def _avoidance_row(ev) -> dict:
    return {"mean_heading_error": float(ev.mean_heading_error), "collisions": int(ev.collisions),
            "kept": bool(ev.kept), "lost_at": ev.lost_at,
            "avoidance_share": round(float(ev.avoidance_share), 4)}


def _avoidance_ok(ev) -> bool:
    return ev.kept and ev.collisions == 0 and ev.mean_heading_error <= THESIS_MEAN_HEADING_ERROR


def _avoidance_figure(evals: dict, title: str):
    import matplotlib.pyplot as plt

    from snakelab.figures import plot_avoidance_paths, plot_heading_histogram
    from snakelab.tasks.scenes import two_rooms

    fig = plt.figure(figsize=(15, 8), layout="constrained")
    grid = fig.add_gridspec(2, 3, height_ratios=[1.3, 1])
    plot_avoidance_paths(fig.add_subplot(grid[0, :]), two_rooms(), evals)
    for k, (label, ev) in enumerate(evals.items()):
        plot_heading_histogram(fig.add_subplot(grid[1, k]), ev, label,
                               reference=THESIS_MEAN_HEADING_ERROR)
    fig.suptitle(title)
    return fig


def _r11_training(steps: int, seed: int):
    """R11's part: one avoidance training with the shipped tracking network (inputs of ``seed``)."""
    from snakelab.tasks.avoidance import train_avoidance

    return train_avoidance(steps, seed=seed,
                           tracking_network=registry.load_shipped("tracking", seed=seed)[0])


def _r11_evaluation(name: str, seed: int):
    """R11's part: the shipped tracking network with the avoidance network ``name`` in the
    two rooms: ``"shipped"`` (the shipped pair), ``"alone"`` (no avoidance network) or
    ``"hand-wired"``."""
    from snakelab.tasks.avoidance import evaluate_avoidance, hand_wired_network

    tracker = registry.load_shipped("tracking", seed=seed)[0]
    net = {"shipped": lambda: registry.load_shipped("avoidance", seed=seed)[0],
           "alone": lambda: None, "hand-wired": hand_wired_network}[name]()
    return evaluate_avoidance(tracker, net, seed=seed)


def _r11_trained_run(steps: int, seed: int):
    """R11's part when the pair trained here is the one judged: its training and evaluation."""
    from snakelab.tasks.avoidance import evaluate_avoidance

    tr = _r11_training(steps, seed)
    return tr, evaluate_avoidance(registry.load_shipped("tracking", seed=seed)[0], tr.network,
                                  seed=seed)


def _r11_shipped(ctx: Context, seeds: list[int]) -> bool:
    return ctx.quick and len(seeds) == 1 and not _missing("avoidance")


def _r11_parts(ctx: Context) -> list:
    """R11's independent pieces: per seed the training (and, unless the shipped pair is judged,
    its evaluation), the shipped pair's evaluation, and the two baselines'."""
    if _missing("tracking"):
        return []
    seeds = ctx.seeds(1 if ctx.quick else 5)
    budget = AVOIDANCE_STEPS_QUICK if ctx.quick else AVOIDANCE_STEPS_FULL
    if _r11_shipped(ctx, seeds):
        out = [(_r11_training, (budget, seeds[0])), (_r11_evaluation, ("shipped", seeds[0]))]
    else:
        out = [(_r11_trained_run, (budget, seed)) for seed in seeds]
    return out + [(_r11_evaluation, (name, ctx.seed)) for name in ("alone", "hand-wired")]


@experiment("R11", random=True, own_seeds=True, title="tracking with obstacle avoidance",
            parts=_r11_parts,
            thesis="§6.4, Figs. 6.14–6.18: mean heading error 0.148 rad (8.5°) in the unseen "
                   "two-rooms scene, target followed without collisions",
            criterion=f"in the two-rooms scene: mean angle between heading and the direction to "
                      f"the target ≤ {THESIS_MEAN_HEADING_ERROR} rad, zero collisions, the "
                      f"target never lost (full run: in ≥ 4 of 5 seeds; with --seeds N: in "
                      f"≥ ⌈0.8 N⌉ of N)")
def r11_obstacle_avoidance(ctx: Context) -> Outcome:
    if _missing("tracking"):
        return Outcome({}, None, note=_missing("tracking"))
    seeds = ctx.seeds(1 if ctx.quick else 5)
    budget = AVOIDANCE_STEPS_QUICK if ctx.quick else AVOIDANCE_STEPS_FULL
    # quick, one seed: a short live training shows the learning; the verdict is the shipped pair's
    shipped = _r11_shipped(ctx, seeds)
    rows, first = [], None
    for seed in seeds:
        if shipped:
            tr = ctx.part(_r11_training, budget, seed)
            ev = ctx.part(_r11_evaluation, "shipped", seed)
        else:
            tr, ev = ctx.part(_r11_trained_run, budget, seed)
        rows.append((seed, tr, ev))
        if first is None:
            first = (tr, ev)
    base = {"tracking network alone": ctx.part(_r11_evaluation, "alone", ctx.seed),
            "hand-wired avoidance": ctx.part(_r11_evaluation, "hand-wired", ctx.seed)}
    ok = [_avoidance_ok(ev) for _, _, ev in rows]
    passed = bool(ok[0]) if len(seeds) == 1 else sum(ok) >= seeds_needed(len(seeds))
    e = np.array([ev.mean_heading_error for _, _, ev in rows])
    tr0 = first[0]
    measured = {
        "seeds": seeds, "criterion_met_per_seed": ok, "training_steps": budget,
        "trained": [_avoidance_row(ev) for _, _, ev in rows],
        "mean_heading_error_mean_sd": [float(e.mean()), float(e.std())],
        "training_first_seed": {
            "episodes": len(tr0.episodes),
            "terminations": [ep["termination"] for ep in tr0.episodes],
            "collisions": int(sum(ep["collisions"] for ep in tr0.episodes)),
            "steps_per_scene": tr0.steps_per_scene.tolist(),
            "weights_start": tr0.weights[0].round(1).tolist(),
            "weights_end": tr0.weights[-1].round(1).tolist()},
        "baselines": {k: _avoidance_row(ev) for k, ev in base.items()},
    }
    label = "shipped pair" if shipped else f"trained pair (seed {seeds[0]})"
    measured["evaluated"] = ("the shipped pair (data/avoidance_network.npz)" if shipped
                             else f"the pairs trained here, {budget} steps per seed")
    evals = {label: first[1], **base}
    fig = _avoidance_figure(evals, "R11 tracking with obstacle avoidance in the two-rooms scene")
    lost = [ev.lost_at for _, _, ev in rows]
    note = (f"{'quick: the shipped pair (data/avoidance_network.npz, 20,000 training steps, seed 0)' if shipped else 'quick: 1 seed' if ctx.quick and len(seeds) == 1 else f'{sum(ok)} of {len(seeds)} seeds meet the criterion'}; "
            f"mean heading error {e.mean():.3f}" + (f" ± {e.std():.3f}" if len(e) > 1 else "")
            + f" rad (thesis {THESIS_MEAN_HEADING_ERROR}); collisions "
            f"{[ev.collisions for _, _, ev in rows]}; target lost at step {lost}")
    alone = base["tracking network alone"]
    if _avoidance_ok(alone):
        note += (f". The tracking network alone meets the criterion too ({alone.mean_heading_error:.3f}"
                 f" rad, {alone.collisions} collisions, target kept): this scene does not put an "
                 f"obstacle in the tracking snake's way, so it does not test what avoidance adds")
    moved = float(np.abs(tr0.weights[-1] - tr0.weights[0]).max())
    rewarded = sum(1 for ep in tr0.episodes if any(ep["reward"]))
    note += (f"; training{' here' if shipped else ''} ({budget} steps, seed {seeds[0]}) moved "
             f"the avoidance weights by at most {moved:.0f} pA in {len(tr0.episodes)} episodes, "
             f"{rewarded} of them rewarded (Algorithm 2 rewards only an episode's end, with the "
             f"dopamine of the whole episode)")
    measured["baseline_tracking_alone_meets_criterion"] = bool(_avoidance_ok(alone))
    table = ["| controller | mean heading error [rad] | collisions | target |", "|---|---|---|---|"]
    for label, ev in evals.items():
        table.append(f"| {label} | {ev.mean_heading_error:.3f} | {ev.collisions} | "
                     + ("kept" if ev.kept else f"lost at step {ev.lost_at}") + " |")
    tr = measured["trained"]
    summary = (f"{'shipped' if shipped else 'trained'} pair {e.mean():.3f} rad, collisions {[r['collisions'] for r in tr]}, "
               f"target kept in {sum(r['kept'] for r in tr)} of {len(tr)}; {sum(ok)} of "
               f"{len(ok)} seeds meet the criterion; tracking alone "
               f"{alone.mean_heading_error:.3f} rad with {alone.collisions} collisions")
    return Outcome(measured, passed, fig, note, table="\n".join(table), summary=summary)


# --------------------------------------------------------------------------------------------
# R12: wall following with an event camera (thesis §6.5)
# --------------------------------------------------------------------------------------------
#: The wall heights of Table 6.1, m.
WALL_HEIGHTS = (0.5, 1.0, 1.5, 2.0, 2.5, 3.0)
#: Control steps of a full run's training per seed (``snakelab train wall-following``'s default).
WALL_TRAINING_STEPS = 30_000


#: A maze nobody chose anything on (R12's extra row): 36° turns, 8 m segments, a 4 m corridor
#: (18 segments, a 144 m centre line; :class:`~snakelab.tasks.wall_following.WallFollowingParams`).
OTHER_MAZE = {"turn": math.pi / 5, "segment": 8.0, "width": 4.0}


def wall_rows(network, seed: int, *, params=None, encoder=None) -> dict:
    """Table 6.1's rows of ``network`` (frozen) in the positive direction: wall height ->
    {mean (towards the inner wall), error, length (Table 6.1's: the raw head path), track
    (the head path averaged over a gait period), middle_path (the middle module's path),
    finished, termination, laps}."""
    return {h: wall_row(network, h, seed, params=params, encoder=encoder) for h in WALL_HEIGHTS}


def wall_row(network, height: float, seed: int, *, params=None, encoder=None) -> dict:
    """One row of :func:`wall_rows`: ``network`` (frozen) for one lap at walls ``height`` m."""
    from snakelab.tasks.wall_following import evaluate_wall_following

    ev = evaluate_wall_following(network, height, 1, seed=seed, params=params, encoder=encoder)
    return {**ev.row(), "track": ev.track, "middle_path": ev.middle_path,
            "termination": ev.termination, "laps": ev.laps,
            "distance": ev.record.sensors["distance"]}


def _r12_row(name: str, seed: int, height: float) -> dict:
    """R12's part: the network ``name`` (``"shipped"``, inputs of ``seed``, or a baseline of
    ``seed``) for one lap at walls ``height`` m."""
    from snakelab.tasks.wall_following import wall_following_baselines

    net = (registry.load_shipped("wall-following", seed=seed)[0] if name == "shipped"
           else wall_following_baselines(seed)[name])
    return wall_row(net, height, seed)


def _r12_trained_run(seed: int):
    """R12's part in a full run: one seed's training and its rows."""
    from snakelab.tasks.wall_following import train_wall_following

    tr = train_wall_following(WALL_TRAINING_STEPS, seed)
    return tr, wall_rows(tr.network, seed)


def _r12_rows(ctx: Context, name: str, seed: int) -> dict:
    return {h: ctx.part(_r12_row, name, seed, h) for h in WALL_HEIGHTS}


def _r12_variant_row(variant: str, seed: int, height: float) -> dict:
    """R12's part in a quick run: one lap at walls ``height`` m of a variant, ``"plain"`` (the
    plain walls with the fixed-scale encoding, and snakelab 0.2's shipped network, trained
    there) or ``"other maze"`` (the shipped network in :data:`OTHER_MAZE`), inputs of ``seed``."""
    from snakelab.data import shipped_file
    from snakelab.tasks.wall_following import (SHIPPED_PLAIN, WallFollowingParams,
                                               wall_following_variant)

    if variant == "plain":
        params, encoder = wall_following_variant("plain")
        net, _ = registry.load_network("wall-following", shipped_file(SHIPPED_PLAIN), seed=seed)
        return wall_row(net, height, seed, params=params, encoder=encoder)
    if variant == "other maze":
        net, _ = registry.load_shipped("wall-following", seed=seed)
        return wall_row(net, height, seed, params=WallFollowingParams(**OTHER_MAZE))
    raise ValueError(f"variant must be 'plain' or 'other maze', got {variant!r}")


def _r12_parts(ctx: Context) -> list:
    """R12's independent pieces: one lap per network and wall height (a full run: per seed the
    training and its laps), and the baselines' laps."""
    from snakelab.data import shipped_files
    from snakelab.tasks.wall_following import SHIPPED_PLAIN, wall_following_baselines

    if ctx.quick:
        if _missing("wall-following"):
            return []
        out = [(_r12_row, ("shipped", seed, h)) for seed in ctx.seeds(1) for h in WALL_HEIGHTS]
        out += [(_r12_variant_row, ("other maze", ctx.seeds(1)[0], h)) for h in WALL_HEIGHTS]
    else:
        out = [(_r12_trained_run, (seed,)) for seed in ctx.seeds(5)]
    if SHIPPED_PLAIN in shipped_files():          # the same network in both runs
        first = ctx.seeds(1 if ctx.quick else 5)[0]
        out += [(_r12_variant_row, ("plain", first, h)) for h in WALL_HEIGHTS]
    return out + [(_r12_row, (name, ctx.seed, h)) for name in wall_following_baselines(ctx.seed)
                  for h in WALL_HEIGHTS]


def wall_checks(rows: dict) -> dict:
    """Per height: finished, error within ERROR_FACTOR × the thesis's, length within ±
    LENGTH_TOLERANCE, error ≤ the thesis's (the stretch goal)."""
    from snakelab.tasks.wall_following import THESIS_TABLE_6_1

    out = {}
    for h, r in rows.items():
        _, err, length = THESIS_TABLE_6_1[h]
        fin = bool(r["finished"])
        out[h] = {"finished": fin,
                  "error_ok": fin and r["error"] <= ERROR_FACTOR * err,
                  "length_ok": fin and abs(r["length"] - length) <= LENGTH_TOLERANCE * length,
                  "stretch_ok": fin and r["error"] <= err}
    return out


def wall_verdict(rows: dict) -> bool:
    """R12's criterion for one network: every lap finished, every error ≤ 1.25 × and every
    length within ± 5 % of Table 6.1's."""
    c = wall_checks(rows)
    return all(v["finished"] and v["error_ok"] and v["length_ok"] for v in c.values())


def wall_stretch(rows: dict) -> bool:
    """The stretch goal: every lap finished with an error ≤ Table 6.1's."""
    return all(v["stretch_ok"] for v in wall_checks(rows).values())


def _public_rows(rows: dict) -> dict:
    return {str(h): {k: (float(v) if isinstance(v, (float, np.floating)) else v)
                     for k, v in r.items() if k != "distance"} for h, r in rows.items()}


def _wall_table(trained: list[dict], base: dict) -> str:
    """Markdown: Table 6.1 beside snakelab's (mean ± sd over the trained networks) and the
    baselines' errors."""
    from snakelab.tasks.wall_following import THESIS_TABLE_6_1

    def stat(key, h, digits=3):
        v = np.array([r[h][key] for r in trained], float)
        text = f"{v.mean():.{digits}f}" + (f" ± {v.std():.{digits}f}" if len(trained) > 1 else "")
        return text + (" *" if not all(r[h]["finished"] for r in trained) else "")

    def length(h):
        return stat("length", h, 2)

    def base_cell(r):
        return (f"{r['error']:.3f}, {r['length']:.1f} m" if r["finished"] else
                f"not finished ({r['termination']}, {r['laps']:.2f} lap)")

    head = ("| wall [m] | thesis mean | snakelab mean | thesis error | bound (×1.25) | "
            "snakelab error | thesis length | band ± 5 % | snakelab length | laps finished | "
            + " | ".join(f"{k}: error, length" for k in base) + " |")
    lines = [head, "|---" * (10 + len(base)) + "|"]
    for h in WALL_HEIGHTS:
        m, e, L = THESIS_TABLE_6_1[h]
        fin = sum(bool(r[h]["finished"]) for r in trained)
        lines.append(f"| {h:g} | {m:.3f} | {stat('mean', h)} | {e:.3f} | {ERROR_FACTOR * e:.3f} | "
                     f"{stat('error', h)} | {L:.2f} | {L * (1 - LENGTH_TOLERANCE):.1f}–"
                     f"{L * (1 + LENGTH_TOLERANCE):.1f} | {length(h)} | {fin} of {len(trained)} | "
                     + " | ".join(base_cell(b[h]) for b in base.values()) + " |")
    if any(not r[h]["finished"] for r in trained for h in WALL_HEIGHTS):
        lines += ["", "\\* a lap not finished (in at least one network): the numbers are "
                  "those of the part driven until the run ended."]
    return "\n".join(lines)


def _variant_table(variants: dict) -> str:
    """Markdown: per variant and wall height, the error and length of the lap (or how far it
    got), and whether the variant meets R12's criterion (Table 6.1's maze only)."""
    lines = ["| variant | " + " | ".join(f"{h:g} m: error, length" for h in WALL_HEIGHTS)
             + " | criterion |", "|---" * (len(WALL_HEIGHTS) + 2) + "|"]
    for name, (rows, judged) in variants.items():
        cells = [f"{r['error']:.3f}, {r['length']:.1f} m" if r["finished"] else
                 f"left at {r['laps']:.2f} ({r['termination']})" for r in
                 (rows[h] for h in WALL_HEIGHTS)]
        verdict = ("met" if wall_verdict(rows) else "not met") if judged else "— (another maze)"
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {verdict} |")
    return "\n".join(lines)


def _wall_figure(trained: list[dict], labels: list[str], base: dict, training, title: str):
    import matplotlib.pyplot as plt

    from snakelab.reproduce.criteria import band, number
    from snakelab.tasks.wall_following import THESIS_TABLE_6_1

    hs = np.array(WALL_HEIGHTS)
    err = np.array([THESIS_TABLE_6_1[h][1] for h in hs])
    length = np.array([THESIS_TABLE_6_1[h][2] for h in hs])
    fig = plt.figure(figsize=(15, 9), layout="constrained")
    grid = fig.add_gridspec(2, 3)
    ax_e, ax_l = fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[0, 1])
    band(ax_e, hs, 0, ERROR_FACTOR * err, f"error ≤ {number(ERROR_FACTOR)} × thesis")
    ax_e.plot(hs, err, "k--o", label="thesis (Table 6.1)")
    band(ax_l, hs, length * (1 - LENGTH_TOLERANCE), length * (1 + LENGTH_TOLERANCE),
         f"thesis ± {number(100 * LENGTH_TOLERANCE)} %")
    ax_l.plot(hs, length, "k--o", label="thesis (Table 6.1)")
    series = list(zip(labels, trained)) + list(base.items())
    for k, (label, rows) in enumerate(series):
        fin = np.array([rows[h]["finished"] for h in hs])
        e = np.array([rows[h]["error"] for h in hs])
        L = np.array([rows[h]["length"] for h in hs])
        style = dict(color=f"C{k}", label=label)
        for ax, y in ((ax_e, e), (ax_l, L)):
            ax.plot(hs, np.where(fin, y, np.nan), "-o", **style)
            if (~fin).any():
                ax.plot(hs[~fin], y[~fin], "x", color=f"C{k}", ms=9)
    ax_e.set(xlabel="wall height [m]", ylabel="error: mean |d| [m]",
             title="error per wall height (× = lap not finished)")
    ax_l.set(xlabel="wall height [m]", ylabel="track length of the lap [m]",
             title="lap length per wall height (× = not finished)")
    ax_e.legend(fontsize=8)
    ax_l.legend(fontsize=8)
    ax_d = fig.add_subplot(grid[0, 2])
    for h in [h for h in (0.5, 2.0, 3.0) if h in trained[0]]:
        d = trained[0][h]["distance"]
        ax_d.plot(np.arange(len(d)) * 0.05, -d, label=f"{h:g} m walls", lw=0.8)
    ax_d.axhline(0, color="k", lw=0.5)
    ax_d.set(xlabel="time [s]", ylabel="distance towards the inner wall [m]",
             title=f"{labels[0]}: distance to the centre line (cf. Fig. 6.25)")
    ax_d.legend(fontsize=8)
    if training is not None:
        from snakelab.figures import plot_weight_history, plot_weight_map

        # the DVS state's grid: 5 rows × 8 columns of blocks (Table A.5), not the camera's 4 × 16
        n_rows, n_cols = WALL_INPUT_GRID
        im = plot_weight_map([fig.add_subplot(grid[1, 0]), fig.add_subplot(grid[1, 1])],
                             training.weights[-1], grid=(n_rows, n_cols))
        fig.colorbar(im, ax=fig.axes[-2:], shrink=0.8, label="weight [pA]")
        plot_weight_history(fig.add_subplot(grid[1, 2]), training.weight_steps, training.weights,
                            grid=(n_rows, n_cols))
    fig.suptitle(title)
    return fig


#: The wall-following network's input grid (rows, columns of DVS blocks; Table A.5: 8×5).
WALL_INPUT_GRID = (5, 8)


@experiment("R12", random=True, own_seeds=True, title="wall following with an event camera",
            parts=_r12_parts,
            thesis="§6.5, Table 6.1: trained on 2 m walls, the snake finishes a lap of the "
                   "eight-shaped maze at every wall height 0.5–3 m with errors 0.253–0.414 m "
                   "and lap lengths 163.4–172.2 m",
            criterion=f"a lap finished at every wall height "
                      f"{', '.join(f'{h:g}' for h in WALL_HEIGHTS)} m; per height the error "
                      f"(mean |d|) ≤ {ERROR_FACTOR:g} × Table 6.1's and the track length (the "
                      f"head's path) within ± {100 * LENGTH_TOLERANCE:g} % "
                      f"of Table 6.1's (quick: the shipped network; full run: five seeds "
                      f"trained for {WALL_TRAINING_STEPS:,} steps, in ≥ 4 of 5; with --seeds N: "
                      f"in ≥ ⌈0.8 N⌉ of N)")
def r12_wall_following(ctx: Context) -> Outcome:
    from snakelab.data import shipped_files as _shipped_files
    from snakelab.tasks.wall_following import (SHIPPED_PLAIN, WallFollowingParams,
                                               wall_following_baselines)

    training, meta = None, None
    if ctx.quick:
        if _missing("wall-following"):
            return Outcome({}, None, note=_missing("wall-following"))
        seeds = ctx.seeds(1)                     # seeds of the Poisson inputs
        trained, labels, first = [], [], None
        for seed in seeds:
            net, meta = registry.load_shipped("wall-following", seed=seed)
            first = net if first is None else first
            trained.append(_r12_rows(ctx, "shipped", seed))
            labels.append(f"shipped network (inputs of seed {seed})")
    else:
        seeds = ctx.seeds(5)
        trained, labels = [], []
        for seed in seeds:
            tr, rows = ctx.part(_r12_trained_run, seed)
            training = training or tr
            trained.append(rows)
            labels.append(f"trained, seed {seed}")
        first = training.network
    base = {name: _r12_rows(ctx, name, ctx.seed) for name in wall_following_baselines(ctx.seed)}
    # the named variant (plain walls, fixed scale: snakelab 0.2's shipped network) and a maze
    # nobody chose anything on, for the first network
    # (quick: each lap is a part, run ahead across the workers)
    variants = {}
    if SHIPPED_PLAIN in _shipped_files():
        rows = {h: ctx.part(_r12_variant_row, "plain", seeds[0], h) for h in WALL_HEIGHTS}
        variants["plain walls, fixed scale (snakelab 0.2's shipped network, trained there)"] = (
            rows, True)
    rows = ({h: ctx.part(_r12_variant_row, "other maze", seeds[0], h) for h in WALL_HEIGHTS}
            if ctx.quick else wall_rows(first, seeds[0], params=WallFollowingParams(**OTHER_MAZE)))
    variants[f"{labels[0]} in another maze (36° turns, 8 m segments, 4 m corridor, "
             f"144 m centre line)"] = (rows, False)
    ok = [wall_verdict(r) for r in trained]
    stretch = [wall_stretch(r) for r in trained]
    passed = bool(ok[0]) if len(trained) == 1 else sum(ok) >= seeds_needed(len(trained))
    err = np.array([[r[h]["error"] for h in WALL_HEIGHTS] for r in trained])
    length = np.array([[r[h]["length"] for h in WALL_HEIGHTS] for r in trained])
    measured = {
        "evaluated": ("the shipped network" if ctx.quick else
                      f"{len(seeds)} networks trained for {WALL_TRAINING_STEPS:,} steps"),
        "seeds": seeds, "criterion_met_per_seed": ok, "stretch_met_per_seed": stretch,
        "checks_per_seed": [{str(h): v for h, v in wall_checks(r).items()} for r in trained],
        "rows_per_seed": [_public_rows(r) for r in trained],
        "error_mean_sd": [err.mean(axis=0).tolist(), err.std(axis=0).tolist()],
        "length_mean_sd": [length.mean(axis=0).tolist(), length.std(axis=0).tolist()],
        "baselines": {k: _public_rows(r) for k, r in base.items()},
        "baselines_meet_criterion": {k: wall_verdict(r) for k, r in base.items()},
        "variants": {k: _public_rows(r) for k, (r, _) in variants.items()},
        "variants_meet_criterion": {k: wall_verdict(r) for k, (r, judged) in variants.items()
                                    if judged},
    }
    if ctx.quick:
        measured["evaluated_network"] = {"file": registry.get("wall-following").shipped,
                                         "command": meta.get("command"), "seed": meta.get("seed")}
    if training is not None:
        measured["training_first_seed"] = {
            "steps": training.steps, "episodes": len(training.episodes),
            "laps_finished": {str(k): v for k, v in training.laps_finished().items()},
            "wall_seconds": round(training.wall_seconds, 1)}
    head = ("quick: evaluation of the shipped network (data/wall_following_network.npz, made by "
            f"`{meta.get('command')}`); no training in this run" if ctx.quick else "")
    head += ("; " if head else "") + f"{sum(ok)} of {len(ok)} seeds meet the criterion"
    fin = [sum(bool(r[h]["finished"]) for h in WALL_HEIGHTS) for r in trained]
    note = (head + f"; laps finished {fin} of {len(WALL_HEIGHTS)} heights; error per height "
            + ", ".join(f"{h:g} m {m:.3f}" for h, m in zip(WALL_HEIGHTS, err.mean(axis=0)))
            + ". Stretch goal (not the verdict): error ≤ the thesis's at every height — met in "
            f"{sum(stretch)} of {len(stretch)}. Baselines: "
            + "; ".join(f"{k} finishes {sum(bool(r[h]['finished']) for h in WALL_HEIGHTS)} of "
                        f"{len(WALL_HEIGHTS)} laps"
                        + (" and meets the criterion" if wall_verdict(r) else "")
                        for k, r in base.items()))
    e_mean = err.mean(axis=0)
    summary = (f"laps {fin}/{len(WALL_HEIGHTS)}; error {e_mean.min():.3f}–{e_mean.max():.3f} m "
               f"(thesis 0.253–0.414); {sum(ok)} of {len(ok)} meet the criterion; stretch "
               f"{sum(stretch)} of {len(stretch)}")
    fig = _wall_figure(trained, labels, base, training,
                       "R12 wall following: error and track length per wall height against "
                       "Table 6.1 (grey: the criterion's bands)")
    table = _wall_table(trained, base) + "\n\nVariants:\n\n" + _variant_table(variants)
    return Outcome(measured, passed, fig, note, table=table, summary=summary)
