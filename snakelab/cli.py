"""The ``snakelab`` command line.

    snakelab reproduce [--quick] [--only R1,R2] [--out DIR] [--seed N] [--seeds N]
                       [--jobs J | --dask ADDRESS] [--strict] [--no-progress]
    snakelab course build [--check]
    snakelab grade PATH.ipynb [--json] [--timeout S] [--case-timeout S] [--cell-timeout S]
    snakelab train tracking [--steps N] [--seed S] [--out FILE] [--no-progress]
    snakelab train avoidance [--steps N] [--seed S] [--out FILE] [--no-progress]
    snakelab train wall-following [--steps N] [--seed S] [--out FILE] [--no-progress]
    snakelab sweep TASK --param NAME=V1,V2,... [--param ...] [--seeds N] [--seed S]
                   [--jobs J | --dask ADDRESS] [--out DIR] [--steps S] [--eval-steps E]
                   [--quick] [--list] [--no-progress]
    snakelab version
"""

from __future__ import annotations

import argparse
import json
import sys

from snakelab import __version__


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from snakelab.reproduce import run_experiments
    from snakelab.reproduce.runner import summary_line

    if args.seed < 0:
        print(f"snakelab reproduce: --seed must be a whole number ≥ 0, got {args.seed}", file=sys.stderr)
        return 2
    if args.seeds is not None and args.seeds < 1:
        print(f"snakelab reproduce: --seeds must be a whole number ≥ 1, got {args.seeds}", file=sys.stderr)
        return 2
    if args.jobs == 0 or args.jobs < -1:
        print(f"snakelab reproduce: --jobs must be a whole number ≥ 1, or -1 for one per core, "
              f"got {args.jobs}", file=sys.stderr)
        return 2
    only = [k for k in args.only.split(",")] if args.only else None
    try:
        doc = run_experiments(only=only, quick=args.quick, out_dir=args.out, seed=args.seed,
                              progress=not args.no_progress, seeds=args.seeds, jobs=args.jobs,
                              dask=args.dask)
    except ValueError as exc:
        print(f"snakelab reproduce: {exc}", file=sys.stderr)
        return 2
    failed = []
    for key, r in doc["results"].items():
        verdict = {True: "pass", False: "FAIL", None: "skipped"}[r["pass"]]
        over = f"  ({r['seeds_met']} of {len(r['seeds'])} seeds)" if "seeds_met" in r else ""
        print(f"{key:4s} {verdict:7s} {r['seconds']:7.1f} s  {r['title']}{over}")
        if r["pass"] is False:
            failed.append(key)
    print(summary_line(doc["results"]))
    print(f"report written to {args.out}/report.md")
    return 1 if (args.strict and failed) else 0


def _cmd_course(args: argparse.Namespace) -> int:
    from snakelab import course

    return course.main(["build"] + (["--check"] if args.check else []))


#: Per task of ``snakelab train``: the default budget of control steps and output file.
TRAIN_DEFAULTS = {"tracking": (25_000, "tracking_network.npz"),
                  "avoidance": (20_000, "avoidance_network.npz"),
                  "wall-following": (30_000, "wall_following_network.npz")}


def _cmd_train(args: argparse.Namespace) -> int:
    import shlex

    steps_default, out_default = TRAIN_DEFAULTS[args.task]
    args.steps = steps_default if args.steps is None else args.steps
    args.out = out_default if args.out is None else args.out
    if args.steps < 1:
        print(f"snakelab train: --steps must be a whole number ≥ 1, got {args.steps}", file=sys.stderr)
        return 2
    if args.seed < 0:
        print(f"snakelab train: --seed must be a whole number ≥ 0, got {args.seed}", file=sys.stderr)
        return 2
    command = "snakelab " + " ".join(shlex.quote(a) for a in args.argv)
    train = {"tracking": _train_tracking, "avoidance": _train_avoidance,
             "wall-following": _train_wall_following}[args.task]
    train(args, command)
    print(f"network written to {args.out}")
    return 0


def _train_tracking(args: argparse.Namespace, command: str) -> None:
    from snakelab.tasks.tracking import save_trained, train_tracking

    result = train_tracking(args.steps, seed=args.seed, progress=not args.no_progress)
    learned = result.learned_at()
    save_trained(args.out, result.network, task="tracking", seed=args.seed, command=command,
                 extra={"steps": result.steps, "episodes": len(result.episodes),
                        "learned_at_step": learned})
    last = result.episodes[-1]
    n_ep = len(result.episodes)
    print(f"trained {result.steps} steps in {n_ep} episode{'s' if n_ep != 1 else ''}; "
          f"{'learned (both sides reached the step limit) at step ' + str(learned) if learned else 'not learned yet (no full episode on both sides)'}; "
          f"last episode mean |d| {last['mean_abs_offset']:.3f}")


def _episodes(episodes) -> tuple[dict, str]:
    """A training's episodes by how they ended (one cut by the step budget: ``"budget"``), and
    the printed "N episodes (k ending, …)"."""
    from collections import Counter

    ends = dict(sorted(Counter(e["termination"] or "budget" for e in episodes).items()))
    n = len(episodes)
    listed = ", ".join(f"{v} {k}" for k, v in ends.items())
    return ends, f"{n} episode{'s' if n != 1 else ''} ({listed})"


def _train_avoidance(args: argparse.Namespace, command: str) -> None:
    from snakelab.tasks.avoidance import (AvoidanceParams, save_avoidance, train_avoidance,
                                          training_scenes)
    from snakelab.tasks.tracking import SHIPPED_NETWORK, load_shipped

    tracking, tracking_meta = load_shipped(seed=args.seed)      # train_avoidance's default
    result = train_avoidance(args.steps, seed=args.seed, tracking_network=tracking,
                             progress=not args.no_progress)
    terminations, episodes = _episodes(result.episodes)
    save_avoidance(args.out, result.network, seed=args.seed, command=command,
                   extra={"steps": result.steps, "episodes": len(result.episodes),
                          "terminations": terminations,
                          "collisions": int(sum(e["collisions"] for e in result.episodes)),
                          "steps_per_scene": result.steps_per_scene.tolist(),
                          "scenes": [scene().name for scene in training_scenes()],
                          "terminal_dopamine": AvoidanceParams().terminal_dopamine,
                          "tracking_network": {"file": SHIPPED_NETWORK.name,
                                               "command": tracking_meta.get("command"),
                                               "frozen": True}})
    print(f"trained {result.steps} steps in {episodes}; "
          f"steps per scene {result.steps_per_scene.tolist()}")


def _train_wall_following(args: argparse.Namespace, command: str) -> None:
    from snakelab.tasks.wall_following import save_wall_following, train_wall_following

    result = train_wall_following(args.steps, seed=args.seed, progress=not args.no_progress)
    terminations, episodes = _episodes(result.episodes)
    laps = result.laps_finished()
    save_wall_following(args.out, result.network, seed=args.seed, command=command,
                        extra={"steps": result.steps, "episodes": len(result.episodes),
                               "terminations": terminations,
                               "laps_finished": {"+1": laps[1], "-1": laps[-1]},
                               "wall_seconds": round(result.wall_seconds, 1)})
    print(f"trained {result.steps} steps in {episodes}; "
          f"laps finished: {laps[1]} in the positive direction, {laps[-1]} in the negative; "
          f"{result.wall_seconds:.0f} s")


#: The parameters of each task of ``snakelab sweep`` (checked against
#: :func:`snakelab.tasks.sweep.sweep_parameters` by the tests; listed here so that the help
#: needs no import of the tasks).
SWEEP_PARAMETERS = {
    "tracking": "gamma, reward_factor (lambda), W_min, W_max, tau_c, tau_n, A_plus, A_minus, "
                "max_rate, start_heading_spread, lost_steps, max_steps",
    "avoidance": "sensor_range, evade_window, lost_steps, reward_factor (lambda), W_min, W_max, "
                 "tau_c, tau_n, A_plus, A_minus, encoder_a, encoder_b, margin",
    "wall-following": "wall_height, width, reward_factor (lambda, c_r), W_min, W_max, tau_c, "
                      "tau_n, A_plus, A_minus, max_rate, n_frames",
}


def _cmd_sweep(args: argparse.Namespace) -> int:
    from snakelab.tasks.sweep import parse_param, run_sweep, sweep_parameters

    if args.list:
        for p in sweep_parameters(args.task).values():
            print(p.describe())
        return 0
    for flag, value, lo in (("--seeds", args.seeds, 1), ("--seed", args.seed, 0),
                            ("--steps", args.steps, 1), ("--eval-steps", args.eval_steps, 1)):
        if value is not None and value < lo:
            print(f"snakelab sweep: {flag} must be a whole number ≥ {lo}, got {value}",
                  file=sys.stderr)
            return 2
    if args.jobs == 0 or args.jobs < -1:
        print(f"snakelab sweep: --jobs must be a whole number ≥ 1, or -1 for one per core, "
              f"got {args.jobs}", file=sys.stderr)
        return 2
    if not args.param:
        print(f"snakelab sweep: give at least one --param NAME=V1,V2,... (for {args.task}: "
              f"{SWEEP_PARAMETERS[args.task]}; --list describes them)", file=sys.stderr)
        return 2
    try:
        params: dict[str, list] = {}
        for text in args.param:
            name, values = parse_param(text, args.task)
            if name in params:
                raise ValueError(f"--param {name} is given twice")
            params[name] = values
        result = run_sweep(args.task, params, seeds=args.seeds, seed=args.seed, steps=args.steps,
                           eval_steps=args.eval_steps, quick=True if args.quick else None,
                           jobs=args.jobs, dask=args.dask, progress=not args.no_progress)
    except ValueError as exc:
        print(f"snakelab sweep: {exc}", file=sys.stderr)
        return 2
    paths = result.write(args.out)
    ev = "full evaluation" if result.eval_steps is None else f"{result.eval_steps} evaluation steps"
    n, (s0, s1) = len(result.rows), (result.seeds[0], result.seeds[-1])
    seeds = f"seed {s0}" if s0 == s1 else f"seeds {s0}…{s1}"
    runs = f"{result.runs} run{'s' if result.runs != 1 else ''}"
    if result.runs != n:
        runs = f"{n} rows, {runs} (the defaults run once)"
    print(f"sweep {result.task}: {runs} ({result.steps} training steps, {ev}, {seeds}) in "
          f"{result.seconds:.1f} s")
    for line in result.lines():
        print("  " + line)
    print(f"table written to {paths['csv']} and {paths['json']}, figure to {paths['png']}")
    return 0


def _cmd_grade(args: argparse.Namespace) -> int:
    from snakelab.grading.notebook import grade_notebook_cli

    cell = args.timeout if args.cell_timeout is None else args.cell_timeout
    return grade_notebook_cli(args.path, as_json=args.json, timeout=cell,
                              notebook_timeout=args.timeout, case_timeout=args.case_timeout)


def _positive_seconds(flag: str):
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = float("nan")
        if not value > 0 or value == float("inf"):
            raise argparse.ArgumentTypeError(f"{flag} must be a positive number of seconds, "
                                             f"got {text!r}")
        return value

    return parse


def build_parser() -> argparse.ArgumentParser:
    summary = __doc__.split("\n\n")[0].replace("``", "")
    parser = argparse.ArgumentParser(prog="snakelab", description=summary)
    sub = parser.add_subparsers(dest="command", required=True)

    rep = sub.add_parser("reproduce", help="run the thesis's experiments and write a report")
    rep.add_argument("--quick", action="store_true",
                     help="smaller sweeps and one seed (about 4 minutes on 2 cores)")
    rep.add_argument("--only", default="", help="comma-separated keys, e.g. R1,R3")
    rep.add_argument("--out", default="report", help="output folder (default: report/)")
    rep.add_argument("--seed", type=int, default=0, help="seed of every random number (default 0)")
    rep.add_argument("--seeds", type=int, default=None, metavar="N",
                     help="run every result with a random part (R4, R8, R10, R11, R12) over the "
                          "seeds SEED … SEED+N-1: the report shows mean ± sd and how many seeds "
                          "met the criterion (met: in at least ⌈0.8 N⌉); results without one run "
                          "once. R10, R11 and R12 already loop over seeds: N replaces their own "
                          "count (1 quick, 5 full). Default: one seed each, R10-R12 their own "
                          "count")
    par = rep.add_mutually_exclusive_group()
    par.add_argument("--jobs", type=int, default=-1, metavar="J",
                     help="worker processes through joblib, one run (result × seed, or one "
                          "part of R4 or R10-R12: a training, an evaluation) each; -1: one per "
                          "core (the default); 1: all in this process. The numbers do not "
                          "depend on J, apart from R5's timings, which share the cores")
    par.add_argument("--dask", default=None, metavar="ADDRESS",
                     help="run on a Dask cluster through joblib's dask backend, e.g. "
                          "tcp://host:8786 (needs the cluster extra: pip install "
                          "'snakelab[cluster]'); start the workers with --nthreads 1, since one "
                          "worker process runs one result at a time")
    rep.add_argument("--strict", action="store_true", help="exit 1 if any result fails")
    rep.add_argument("--no-progress", action="store_true", help="no progress bar")
    rep.set_defaults(func=_cmd_reproduce)

    crs = sub.add_parser("course", help="course maintenance")
    crs_sub = crs.add_subparsers(dest="course_command", required=True)
    bld = crs_sub.add_parser("build", help="write exercises/ from solutions/")
    bld.add_argument("--check", action="store_true", help="only check that exercises/ is up to date")
    bld.set_defaults(func=_cmd_course)

    grd = sub.add_parser("grade", help="execute a student notebook in a fresh kernel and grade it")
    grd.add_argument("path", help="the notebook (.ipynb)")
    grd.add_argument("--json", action="store_true", help="print the scores as JSON")
    grd.add_argument("--timeout", type=_positive_seconds("--timeout"), default=300.0,
                     help="seconds for the whole notebook: cells, cases and restarts (default 300)")
    grd.add_argument("--case-timeout", type=_positive_seconds("--case-timeout"), default=10.0,
                     help="seconds per graded case; the kernel is killed past it (default 10)")
    grd.add_argument("--cell-timeout", type=_positive_seconds("--cell-timeout"), default=None,
                     help="seconds per notebook cell (default: the notebook's --timeout)")
    grd.set_defaults(func=_cmd_grade)

    trn = sub.add_parser("train", help="train a task's network and save it")
    trn.add_argument("task", choices=list(TRAIN_DEFAULTS),
                     help="the task: tracking (thesis §6.3), avoidance (§6.4: the avoidance "
                          "network, with the shipped tracking network frozen) or wall-following "
                          "(§6.5)")
    trn.add_argument("--steps", type=int, default=None,
                     help="control steps of 50 ms (default 25000 for tracking, the thesis's "
                          "training; 20000 for avoidance; 30000 for wall-following)")
    trn.add_argument("--seed", type=int, default=0, help="seed of every random number (default 0)")
    trn.add_argument("--out", default=None,
                     help="the .npz file to write (default: tracking_network.npz, "
                          "avoidance_network.npz or wall_following_network.npz here)")
    trn.add_argument("--no-progress", action="store_true", help="no progress bar")
    trn.set_defaults(func=_cmd_train)

    swp = sub.add_parser(
        "sweep", help="train a task for several values of a parameter over seeds: a table "
                      "(CSV, JSON) and a figure (PNG)",
        description="Train a task of thesis ch. 6 for every value of a parameter and every seed, "
                    "evaluate each trained network with the task's own evaluation, and write "
                    "one table (CSV, JSON: parameter, value, seed, metrics) and one figure (PNG: "
                    "each headline metric against each parameter value, mean ± sd over the "
                    "seeds and every seed). Several --param run one after the other, the "
                    "others at their defaults. The same seed gives the same numbers, whatever "
                    "--jobs or --dask.",
        epilog="parameters: " + "; ".join(f"{t}: {p}" for t, p in SWEEP_PARAMETERS.items())
               + ". snakelab sweep TASK --list describes them (default, range, thesis).")
    swp.add_argument("task", choices=list(SWEEP_PARAMETERS),
                     help="tracking (§6.3: mean |d| on both sides of the training sine, target "
                          "kept), avoidance (§6.4: mean heading error, collisions, target kept "
                          "in the two rooms) or wall-following (§6.5: error, lap finished, lap "
                          "progress)")
    swp.add_argument("--param", action="append", default=[], metavar="NAME=V1,V2,...",
                     help="a parameter and its values, e.g. gamma=4,8,16 (repeat for more)")
    swp.add_argument("--seeds", type=int, default=3, metavar="N",
                     help="seeds SEED … SEED+N-1 for every value (default 3)")
    swp.add_argument("--seed", type=int, default=0, help="the first seed (default 0)")
    spar = swp.add_mutually_exclusive_group()
    spar.add_argument("--jobs", type=int, default=1, metavar="J",
                      help="worker processes through joblib, one run (value × seed) each; -1: "
                           "one per core (default 1: all in this process)")
    spar.add_argument("--dask", default=None, metavar="ADDRESS",
                      help="run on a Dask cluster through joblib's dask backend, e.g. "
                           "tcp://host:8786 (needs the cluster extra: pip install "
                           "'snakelab[cluster]'); a run holds Python's lock most of the time, so "
                           "start the workers with --nthreads 1, one per core")
    swp.add_argument("--out", default="sweep", metavar="DIR",
                     help="output folder (default: sweep/); the files are named after the task "
                          "and the parameters, e.g. tracking-gamma.csv")
    swp.add_argument("--steps", type=int, default=None, metavar="S",
                     help="training steps of 50 ms per run (default 25000 for tracking, 20000 "
                          "for avoidance, 30000 for wall-following; with --quick 1500, 1000, "
                          "1500)")
    swp.add_argument("--eval-steps", type=int, default=None, metavar="E",
                     help="evaluation length in control steps: tracking, along each side of "
                          "the training sine (default 2400); avoidance, the two rooms' target "
                          "path cut after E steps (default the whole path); wall-following, the "
                          "lap's step limit (default 15000); with --quick 600, 600, 1500")
    swp.add_argument("--quick", action="store_true",
                     help="the short defaults of --steps and --eval-steps (also with "
                          "SNAKELAB_FAST=1): seconds to a minute per run, for trying a sweep out; "
                          "the networks learn little in so few steps")
    swp.add_argument("--list", action="store_true",
                     help="describe the task's parameters (default, range, thesis) and exit")
    swp.add_argument("--no-progress", action="store_true", help="no progress bar")
    swp.set_defaults(func=_cmd_sweep)

    ver = sub.add_parser("version", help="print the versions of snakelab and its main dependencies")
    ver.set_defaults(func=lambda a: (print(json.dumps(version_report(), indent=2)), 0)[1])
    return parser


def version_report() -> dict:
    """Versions of snakelab, Python and the main dependencies (for bug reports and notebooks),
    and whether this is the locked install of ``requirements/lock.txt``
    (:mod:`snakelab._versions`, the versions ``snakelab reproduce`` records)."""
    from snakelab._versions import lock_status, versions

    return {**versions(), "lock": lock_status()}


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)
    return int(args.func(args) or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
