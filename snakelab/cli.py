"""The ``snakelab`` command line.

    snakelab reproduce [--quick] [--only R1,R2] [--out DIR] [--seed N] [--seeds N]
                       [--jobs J | --dask ADDRESS] [--strict] [--no-progress]
    snakelab course build [--check]
    snakelab grade PATH.ipynb [--json] [--timeout S] [--case-timeout S] [--cell-timeout S]
                   [--cases-seed N | --self-check-cases]
    snakelab train tracking [--steps N] [--seed S] [--out FILE] [--no-progress]
    snakelab train avoidance [--steps N] [--seed S] [--out FILE] [--no-progress]
    snakelab train wall-following [--steps N] [--seed S] [--out FILE] [--no-progress]
    snakelab train tracking-3d [--steps N] [--seed S] [--out FILE] [--no-progress]
    snakelab sweep TASK --param NAME=V1,V2,... [--param ...] [--seeds N] [--seed S]
                   [--jobs J | --dask ADDRESS] [--out DIR] [--steps S] [--eval-steps E]
                   [--quick] [--list] [--no-progress]
    snakelab version
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path



def _cmd_reproduce(args: argparse.Namespace) -> int:
    from snakelab.reproduce import run_experiments
    from snakelab.reproduce.runner import file_in_the_way, summary_line

    if args.seed < 0:
        print(f"snakelab reproduce: --seed must be a whole number ≥ 0, got {args.seed}", file=sys.stderr)
        return 2
    if args.seeds is not None and args.seeds < 1:
        print(f"snakelab reproduce: --seeds must be a whole number ≥ 1, got {args.seeds}", file=sys.stderr)
        return 2
    if args.jobs is None:                          # not given (the default: one per core)
        args.jobs = -1
    if args.jobs == 0 or args.jobs < -1:
        print(f"snakelab reproduce: --jobs must be a whole number ≥ 1, or -1 for one per core, "
              f"got {args.jobs}", file=sys.stderr)
        return 2
    # "" is a list of no results too (it ran them all): only a missing --only means all
    only = list(args.only.split(",")) if args.only is not None else None
    if only is not None and not any(k.strip() for k in only):
        print(f"snakelab reproduce: --only must name at least one result (e.g. R1,R3), got "
              f"{args.only!r}; leave it out to run them all", file=sys.stderr)
        return 2
    if only is not None and "" in (k.strip() for k in only):    # "R1,,R2" or "R1,"
        print(f"snakelab reproduce: --only has an empty item, got {args.only!r} (keys "
              f"separated by single commas, e.g. R1,R3)", file=sys.stderr)
        return 2
    # unknown keys: run_experiments refuses them (in the registry's order, with a hint)
    out = Path(args.out)
    blocked = file_in_the_way(out)
    if blocked is not None:
        print(f"snakelab reproduce: --out must be a folder, got {args.out}"
              + ("" if blocked == out else f" (inside the file {blocked})"), file=sys.stderr)
        return 2
    folder = _existing(out.resolve())
    if folder is None or not _can_create_in(folder):
        print(f"snakelab reproduce: --out {args.out}: cannot write in {folder} (checked before "
              f"the runs)", file=sys.stderr)
        return 2
    try:
        doc = run_experiments(only=only, quick=args.quick, out_dir=args.out, seed=args.seed,
                              progress=not args.no_progress, seeds=args.seeds, jobs=args.jobs,
                              dask=args.dask)
    except ValueError as exc:
        print(f"snakelab reproduce: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:                         # e.g. no Dask scheduler at --dask ADDRESS
        where = f" (--dask {args.dask})" if args.dask else ""
        print(f"snakelab reproduce: {type(exc).__name__}: {exc}{where}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"\nsnakelab reproduce: interrupted; the runs were dropped and no report was "
              f"written ({args.out}/report.md and results.json are as they were)", file=sys.stderr)
        return 130
    failed = []
    for key, r in doc["results"].items():
        verdict = {True: "pass", False: "FAIL", None: "skipped"}[r["pass"]]
        over = f"  ({r['seeds_met']} of {len(r['seeds'])} seeds)" if "seeds_met" in r else ""
        why = f"  ({r['note']})" if r["pass"] is None and r.get("note") else ""
        print(f"{key:4s} {verdict:7s} {r['seconds']:7.1f} s  {r['title']}{over}{why}")
        if r["pass"] is False:
            failed.append(key)
    print(summary_line(doc["results"]))
    print(f"report written to {args.out}/report.md")
    return 1 if (args.strict and failed) else 0


def _cmd_course(args: argparse.Namespace) -> int:
    from snakelab import course

    return course.main(["build"] + (["--check"] if args.check else []))


def _existing(path: Path) -> Path | None:
    """``path`` or its nearest existing parent (where an ``--out`` would be made), else None."""
    return next((q for q in (path, *path.parents) if q.exists()), None)


def _can_create_in(folder) -> bool:
    """Whether a file can be made in ``folder``: tried with a temporary file, since
    ``os.access`` says yes to root for folders no file can be made in (``/proc``, a read-only
    mount)."""
    import os
    import tempfile

    if not os.access(folder, os.W_OK):
        return False
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError:
        return False
    return True


def _cmd_train(args: argparse.Namespace) -> int:
    import shlex

    from snakelab.snn.io import is_network_file
    from snakelab.tasks import registry

    entry = registry.get(args.task)
    args.steps = entry.train_steps if args.steps is None else args.steps
    args.out = (entry.shipped or f"{entry.name}_network.npz") if args.out is None else args.out
    if args.steps < 1:
        print(f"snakelab train: --steps must be a whole number ≥ 1, got {args.steps}", file=sys.stderr)
        return 2
    if args.seed < 0:
        print(f"snakelab train: --seed must be a whole number ≥ 0, got {args.seed}", file=sys.stderr)
        return 2
    out = Path(args.out)
    if not args.out.strip():
        print("snakelab train: --out must name an .npz file, got ''", file=sys.stderr)
        return 2
    if out.is_dir():
        print(f"snakelab train: --out must be a file (.npz), got the folder {args.out!r}",
              file=sys.stderr)
        return 2
    if out.suffix != ".npz":
        print(f"snakelab train: --out must name an .npz file, got {args.out!r}", file=sys.stderr)
        return 2
    if out.exists() and not is_network_file(out):
        print(f"snakelab train: --out {args.out} exists and is not a network snakelab wrote; "
              f"it is left alone (remove it or choose another path)", file=sys.stderr)
        return 2
    folder = _existing(out.resolve().parent)
    if folder is None or not folder.is_dir() or not _can_create_in(folder):
        print(f"snakelab train: --out {args.out}: cannot write in {folder} (checked before "
              f"training)", file=sys.stderr)
        return 2
    command = "snakelab " + " ".join(shlex.quote(a) for a in args.argv)
    existed = out.exists()
    try:
        result = entry.resolve("train")(args.steps, seed=args.seed, progress=not args.no_progress)
        summarize = entry.resolve("summarize")
        extra, line = summarize(result) if summarize is not None else ({}, "")
        try:
            entry.save(args.out, result.network, seed=args.seed, command=command,
                       extra=extra)
        except OSError as exc:                 # the folder changed while the network trained
            print(f"snakelab train: --out {args.out}: cannot write the trained network: "
                  f"{exc}", file=sys.stderr)
            return 1
    except KeyboardInterrupt:
        kept = f"{args.out} is unchanged" if existed else f"{args.out} was not written"
        print(f"\nsnakelab train {entry.name}: interrupted; the training was dropped and {kept}",
              file=sys.stderr)
        return 130
    if line:
        print(line)
    print(f"network written to {args.out}")
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from snakelab.sweep import parse_param, run_sweep, sweep_parameters

    if args.list:
        from snakelab.sweep import sweep_task

        spec = sweep_task(args.task)
        full = "the task's own" if spec.eval_steps is None else str(spec.eval_steps)
        print(f"{spec.name} ({spec.section}): training {spec.steps} steps per run "
              f"({spec.quick_steps} with --quick), evaluation {full} "
              f"({spec.quick_eval_steps} with --quick); parameters:")
        for p in sweep_parameters(args.task).values():
            print("  " + p.describe())
        return 0
    for flag, value, lo in (("--seeds", args.seeds, 1), ("--seed", args.seed, 0),
                            ("--steps", args.steps, 1), ("--eval-steps", args.eval_steps, 1)):
        if value is not None and value < lo:
            print(f"snakelab sweep: {flag} must be a whole number ≥ {lo}, got {value}",
                  file=sys.stderr)
            return 2
    if args.jobs is None:                          # not given (the default: this process)
        args.jobs = 1
    if args.jobs == 0 or args.jobs < -1:
        print(f"snakelab sweep: --jobs must be a whole number ≥ 1, or -1 for one per core, "
              f"got {args.jobs}", file=sys.stderr)
        return 2
    if not args.param:
        names = ", ".join(sweep_parameters(args.task))
        print(f"snakelab sweep: give at least one --param NAME=V1,V2,... (for {args.task}: "
              f"{names}; --list describes them)", file=sys.stderr)
        return 2
    from snakelab.reproduce.runner import file_in_the_way

    out = Path(args.out)
    blocked = file_in_the_way(out)
    folder = _existing(out.resolve())
    if blocked is not None or folder is None or not _can_create_in(folder):
        why = (f"{blocked} is a file" if blocked is not None else f"cannot write in {folder}")
        print(f"snakelab sweep: --out must be a folder snakelab can write in, got {args.out!r}: "
              f"{why} (checked before the runs)", file=sys.stderr)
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
    except OSError as exc:                         # e.g. no Dask scheduler at --dask ADDRESS
        where = f" (--dask {args.dask})" if args.dask else ""
        print(f"snakelab sweep: {type(exc).__name__}: {exc}{where}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"\nsnakelab sweep {args.task}: interrupted; the runs were dropped and nothing was "
              f"written to {args.out}/", file=sys.stderr)
        return 130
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
    if args.cases_seed is not None and args.cases_seed < 0:
        print(f"snakelab grade: --cases-seed must be a whole number ≥ 0, got {args.cases_seed}",
              file=sys.stderr)
        return 2
    draw = None if args.self_check_cases else args.cases_seed
    return grade_notebook_cli(args.path, as_json=args.json, timeout=cell,
                              notebook_timeout=args.timeout, case_timeout=args.case_timeout,
                              cases_seed=draw)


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
                     help="smaller sweeps and one seed (1 to 4 minutes on a 2-core machine)")
    # default None: "" is an --only of no keys, refused above
    rep.add_argument("--only", default=None, help="comma-separated keys, e.g. R1,R3")
    rep.add_argument("--out", default="report", help="output folder (default: report/)")
    rep.add_argument("--seed", type=int, default=0, help="seed of every random number (default 0)")
    rep.add_argument("--seeds", type=int, default=None, metavar="N",
                     help="run every result with a random part (R4, R8, R10, R11, R12, R13) "
                          "over the seeds SEED … SEED+N-1: the report shows mean ± sd and how "
                          "many seeds met the criterion (met: in at least ⌈0.8 N⌉); results "
                          "without one run once. R10-R13 already loop over seeds: N replaces "
                          "their own count (1 quick, 5 full). Default: one seed each, R10-R13 "
                          "their own count")
    par = rep.add_mutually_exclusive_group()
    # default None: argparse's exclusive group took "--jobs -1 --dask …" (a value that is the
    # default, as a small int the same object) for --dask alone
    par.add_argument("--jobs", type=int, default=None, metavar="J",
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
    draws = grd.add_mutually_exclusive_group()
    draws.add_argument("--cases-seed", type=int, default=1, metavar="N",
                     help="draw the graded cases with N (default 1): the self-check's kinds of "
                          "case with other numbers; a teacher gives a number the learners do "
                          "not know")
    draws.add_argument("--self-check-cases", action="store_true",
                     help="grade on the self-check's cases instead (the ones the notebook shows)")
    grd.set_defaults(func=_cmd_grade)

    from snakelab.tasks import registry       # the entries only: no task is imported here

    tasks = registry.entries()
    trn = sub.add_parser("train", help="train a task's network and save it")
    trn.add_argument("task", choices=[e.name for e in tasks],
                     help="the task: " + "; ".join(e.summary for e in tasks))
    trn.add_argument("--steps", type=int, default=None,
                     help="control steps of 50 ms (default: "
                          + ", ".join(f"{e.train_steps} for {e.name}" for e in tasks) + ")")
    trn.add_argument("--seed", type=int, default=0, help="seed of every random number (default 0)")
    trn.add_argument("--out", default=None,
                     help="the .npz file to write (default: "
                          + ", ".join(f"{e.shipped} for {e.name}" for e in tasks if e.shipped)
                          + ", here; a missing folder is made)")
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
        epilog="snakelab sweep TASK --list names and describes its parameters (default, range, "
               "thesis).")
    swp.add_argument("task", choices=[e.name for e in tasks if e.sweep is not None],
                     help="tracking (§6.3: mean |d| on both sides of the training sine, target "
                          "kept), avoidance (§6.4: mean heading error, collisions, target kept "
                          "in the two rooms), wall-following (§6.5: error, lap finished, lap "
                          "progress) or tracking-3d (beyond the thesis: tracking on the 3-D "
                          "body)")
    swp.add_argument("--param", action="append", default=[], metavar="NAME=V1,V2,...",
                     help="a parameter and its values, e.g. gamma=4,8,16 (repeat for more)")
    swp.add_argument("--seeds", type=int, default=3, metavar="N",
                     help="seeds SEED … SEED+N-1 for every value (default 3)")
    swp.add_argument("--seed", type=int, default=0, help="the first seed (default 0)")
    spar = swp.add_mutually_exclusive_group()
    spar.add_argument("--jobs", type=int, default=None, metavar="J",                 # as above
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
                     help="training steps of 50 ms per run (default: the task's own, full or "
                          "with --quick; --list says them)")
    swp.add_argument("--eval-steps", type=int, default=None, metavar="E",
                     help="evaluation length in control steps: tracking, along each side of "
                          "the training sine; avoidance, the two rooms' target path cut after E "
                          "steps; wall-following, the lap's step limit (default: the task's "
                          "own, full or with --quick; --list says them)")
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


def _subcommand_parser(parser: argparse.ArgumentParser, args) -> argparse.ArgumentParser:
    """The (sub)command's own parser of ``args`` (``course build``: the innermost)."""
    for dest in ("command", "course_command"):
        name = getattr(args, dest, None)
        subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        if name is None or not subs or name not in subs[0].choices:
            break
        parser = subs[0].choices[name]
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra:
        # the command's own usage and, for a misspelt option, the nearest ones (argparse's own
        # error shows the top-level usage and names no command)
        import difflib

        cmd = _subcommand_parser(parser, args)
        options = [o for a in cmd._actions for o in a.option_strings
                   if o.startswith("--") and o != "--help"]
        near = {e: difflib.get_close_matches(e.split("=")[0], options, n=2, cutoff=0.6)
                for e in extra if e.startswith("-")}
        hint = "".join(f"; {e}: did you mean {' or '.join(n)}?" for e, n in near.items() if n)
        cmd.error(f"unrecognized arguments: {' '.join(extra)}{hint}")
    args.argv = list(sys.argv[1:] if argv is None else argv)
    return int(args.func(args) or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
