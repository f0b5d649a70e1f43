"""Wall time of ``snakelab reproduce --quick`` in one process and on every core, in one run.

Runs the quick run (or the results named on the command line) twice, ``jobs=1`` and
``jobs=-1`` (one worker per core; R4's and R10–R12's parts spread over the workers), prints both
wall times, their ratio and the slowest results, and checks that the two runs give the same
numbers (every value of ``results.json`` but the seconds and R5's timings).
Run: ``python benchmarks/bench_reproduce.py [R1,R10,...]`` (about 6 minutes of CPU for all).
"""

from __future__ import annotations

import os
import sys
import tempfile
import time

from snakelab.reproduce import run_experiments

#: R5's measured values that are wall-clock timings (they differ between any two runs).
TIMINGS = {"R5"}


def numbers(doc: dict) -> dict:
    return {k: {f: v for f, v in r.items() if f != "seconds"}
            for k, r in doc["results"].items() if k not in TIMINGS}


def main() -> int:
    only = sys.argv[1].split(",") if len(sys.argv) > 1 else None
    walls, docs = {}, {}
    for jobs in (1, -1):
        with tempfile.TemporaryDirectory() as out:
            t0 = time.perf_counter()
            docs[jobs] = run_experiments(only, quick=True, out_dir=out, progress=False, jobs=jobs)
            walls[jobs] = time.perf_counter() - t0
    cores = os.cpu_count()
    print(f"snakelab reproduce --quick{' --only ' + sys.argv[1] if only else ''}: "
          f"{walls[1]:.1f} s in one process, {walls[-1]:.1f} s on {cores} cores "
          f"(×{walls[1] / walls[-1]:.2f}, measured in this run; goal: ≤ 120 s on 2 cores)")
    slow = sorted(docs[1]["results"].items(), key=lambda kv: -kv[1]["seconds"])[:5]
    print("slowest results (seconds of work, jobs=1): "
          + ", ".join(f"{k} {r['seconds']:.1f}" for k, r in slow))
    same = numbers(docs[1]) == numbers(docs[-1])
    print(f"same numbers and verdicts with jobs=1 and jobs=-1: {same}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
