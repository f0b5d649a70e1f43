"""The closed loops of this checkout against the same loops of another commit, measured in one
run: how much faster (or slower) a change made them, on a machine whose speed moves.

Run: ``python benchmarks/bench_against.py REF [steps] [rounds]`` — ``REF`` is a commit (checked
out into a temporary git worktree, removed at the end) or the path of another checkout; default
1,500 control steps and 3 rounds. Example, the baseline of the speed work (main before its first
speed change)::

    python benchmarks/bench_against.py 4f1d064

Why: a real-time factor measured at one hour is not comparable with one measured at another
on this shared machine (the same commit measured 47× and 118× on the same day). So the two
checkouts are measured alternately, each measurement a fresh process (the other checkout's
``snakelab`` first on ``sys.path``), in rounds ``REF, here, REF, here, …``; the best of each side
is compared. Each process also times a yardstick that is the same code in both: pymunk's own
solver stepping the bare 9-module snake (``Snake2D.space.step``, the installed pymunk); the
ratio normalised by it (each side's best real-time factor times its best yardstick time, µs per
step) corrects for a machine that ran one side's best moments faster than the other's.

The loops (each checkout's own, through its own ``benchmarks/bench_tasks.py`` functions):

- ``tracking``, ``avoidance``, ``wall``: the training loops that ``bench_tasks.py`` times
  (``make_environment`` + ``training``, ``make_avoidance_environment`` + ``avoidance_training``,
  ``make_wall_environment`` + ``wall_training``), best of 2 runs of ``steps`` control steps after
  a 200-step warm-up;
- ``wall, plain walls``: here only, the wall-following loop in its ``"plain"`` variant
  (``wall_following_variant``), for a checkout older than the walls' faces, whose task drew
  plain walls: the same scene on both sides;
- ``planar``: the bare planar snake of ``bench_sim2d.py`` (60 s of slithering).

Nothing is asserted: the script prints the numbers of this run.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]

#: The measurement, run in a fresh process with the checkout's root first on sys.path.
CHILD = r"""
import json, math, sys, time
import numpy as np
root, loop, steps = sys.argv[1], sys.argv[2], int(sys.argv[3])
sys.path.insert(0, root + "/benchmarks")
import snakelab
assert snakelab.__file__.startswith(root), (snakelab.__file__, root)
from snakelab.sim2d import Snake2D, SnakeParams

def yardstick():
    sim = Snake2D(SnakeParams())
    dt, best = sim.params.dt, math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(2000):
            sim.space.step(dt)
        best = min(best, (time.perf_counter() - t0) / 2000)
    return best * 1e6

if loop == "planar":
    from snakelab import gait
    from snakelab.control import SlitheringController
    def once(duration):
        sim = Snake2D(SnakeParams())
        ctrl = SlitheringController(gait.SlitheringParams(amplitude=math.radians(30)))
        t0 = time.perf_counter()
        sim.run(ctrl, duration)
        return duration / (time.perf_counter() - t0)
    once(2.0)
    rtf = max(once(60.0) for _ in range(2))
else:
    import bench_tasks as B
    if loop == "tracking":
        def once(n):
            env = B.make_environment(0)
            return n * env.task.params.control_period / B.training(env, n)[0]
    else:
        if loop == "wall-plain":
            from snakelab.tasks.wall_following import (WallFollowing, wall_following_network,
                                                       wall_following_stack)
            from snakelab.tasks.wall_following.control import wall_following_variant
            def make(seed=0):
                rng = np.random.default_rng(seed)
                net = wall_following_network(rng)
                params, enc = wall_following_variant("plain")
                env = B.Environment(WallFollowing(params),
                                    wall_following_stack(net, learn=True, encoder=enc),
                                    record=B.RecordOptions(body=False, poses=False, stack=False,
                                                           weights_every=250), seed=rng)
                return env, net
            run = B.wall_training
        elif loop == "wall":
            make, run = B.make_wall_environment, B.wall_training
        else:
            make, run = B.make_avoidance_environment, B.avoidance_training
        def once(n):
            env, net = make(0)
            return n * env.task.params.control_period / run(env, net, n)[0]
    once(200)
    rtf = max(once(steps) for _ in range(2))
print(json.dumps({"rtf": rtf, "yard_us": yardstick()}))
"""

LOOPS = {"tracking": "tracking", "avoidance": "avoidance", "wall": "wall following",
         "wall-plain": "wall, plain walls", "planar": "planar snake"}


def measure(root: Path, loop: str, steps: int) -> dict:
    """One measurement of ``loop`` in the checkout at ``root`` (a fresh process)."""
    env = dict(os.environ, PYTHONPATH=str(root), PYTHONHASHSEED="0")
    proc = subprocess.run([sys.executable, "-c", CHILD, str(root), loop, str(steps)],
                          capture_output=True, text=True, env=env, cwd=root)
    if proc.returncode != 0:
        raise RuntimeError(f"measuring {loop!r} in {root} failed:\n{proc.stderr[-2000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def has_plain_variant(root: Path) -> bool:
    """Whether the checkout at ``root`` has the wall-following task's named variants."""
    path = root / "snakelab" / "tasks" / "wall_following" / "control.py"
    return path.is_file() and "def wall_following_variant" in path.read_text(encoding="utf-8")


def describe(root: Path) -> str:
    """The commit at ``root``: short hash and date."""
    out = subprocess.run(["git", "-C", str(root), "log", "-1", "--format=%h %ci"],
                         capture_output=True, text=True)
    return out.stdout.strip() or str(root)


def compare(ref: Path, steps: int, rounds: int) -> None:
    """Measure every loop in ``ref`` and here, alternating, and print the comparison."""
    print(f"this checkout ({describe(HERE)}) against {describe(ref)}: {rounds} rounds "
          f"alternating, {steps} control steps, best of each side; yardstick: pymunk's solver on "
          f"the bare snake, µs per 5 ms step")
    print(f"  {'loop':20s} {'ref x':>8s} {'here x':>8s} {'ratio':>7s}   {'yardstick ref/here':>18s}"
          f"   {'normalised ratio':>16s}")
    for loop, title in LOOPS.items():
        here_loop = loop
        ref_loop = "wall" if loop == "wall-plain" else loop
        if loop == "wall-plain" and (not has_plain_variant(HERE) or has_plain_variant(ref)):
            continue                    # only against a checkout that drew plain walls only
        ref_runs, here_runs = [], []
        for _ in range(rounds):
            ref_runs.append(measure(ref, ref_loop, steps))
            here_runs.append(measure(HERE, here_loop, steps))
        a = max(r["rtf"] for r in ref_runs)
        b = max(r["rtf"] for r in here_runs)
        ya = min(r["yard_us"] for r in ref_runs)
        yb = min(r["yard_us"] for r in here_runs)
        # best against best: the fastest loop and the fastest yardstick of each side
        print(f"  {title:20s} {a:8.1f} {b:8.1f} {b / a:7.2f}   {ya:8.2f} / {yb:<8.2f}"
              f"   {(b * yb) / (a * ya):16.2f}", flush=True)


def main(ref: str, steps: int = 1500, rounds: int = 3) -> None:
    path = Path(ref)
    if path.is_dir():
        compare(path.resolve(), steps, rounds)
        return
    with tempfile.TemporaryDirectory(prefix="snakelab-ref-") as tmp:
        tree = Path(tmp) / "ref"
        subprocess.run(["git", "-C", str(HERE), "worktree", "add", "--detach", "-q", str(tree), ref],
                       check=True)
        try:
            compare(tree, steps, rounds)
        finally:
            subprocess.run(["git", "-C", str(HERE), "worktree", "remove", "--force", str(tree)],
                           check=False)


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__.split("\n\n")[1])
    main(sys.argv[1], *(int(a) for a in sys.argv[2:4]))
