"""Compile snakelab's numba kernels into their on-disk cache before the tests start.

``python tests/numba_warm.py PART`` runs a few control steps of every closed loop the tests
drive (part ``tracking``: the tracking and avoidance loops, the bare snake under both gaits,
the CPG's sample loop; part ``wall``: the wall-following loop with its event camera), so
that every kernel is compiled once, with the argument types the tests use, and cached
(``cache=True``, :mod:`snakelab._jit`). ``tests/conftest.py`` starts both parts side by side
on the pytest-xdist controller when the cache is cold (a fresh checkout): the workers and the
notebook kernels then load the kernels instead of each compiling them again. What it runs
is thrown away; a kernel it misses is compiled where it is first called, as before.
"""

from __future__ import annotations

import sys
import time

PARTS = ("tracking", "wall")


def tracking() -> None:
    import numpy as np

    from snakelab.cpg import CPGCommand, GradientCPG
    from snakelab.gait import SlitheringParams
    from snakelab.tasks import registry
    from snakelab.tasks.avoidance import evaluate_avoidance, train_avoidance
    from snakelab.tasks.locomotion import run_gait
    from snakelab.tasks.scenes import shortened, two_rooms
    from snakelab.tasks.tracking import evaluate_tracking, train_tracking
    from snakelab.tasks.tracks import training_sine

    train_tracking(steps=20, seed=0)
    evaluate_tracking(registry.load_shipped("tracking")[0], training_sine(), steps=10, seed=0)
    train_avoidance(steps=10, seed=0)
    evaluate_avoidance(scene=shortened(two_rooms, 1.0), seed=0)
    run_gait(SlitheringParams(head_compensation=True), 0.2)
    cpg = GradientCPG(3, CPGCommand())
    cpg.run(np.arange(0.0, 0.05, 0.005))
    cpg.advance(0.1)


def wall() -> None:
    from snakelab.tasks import registry
    from snakelab.tasks.wall_following import (WallFollowingParams, evaluate_wall_following,
                                               train_wall_following)

    train_wall_following(steps=10, seed=0)
    evaluate_wall_following(registry.load_shipped("wall-following")[0], 2.0, 1, 0,
                            params=WallFollowingParams(max_steps=10))


def main(argv: list[str]) -> int:
    if len(argv) != 1 or argv[0] not in PARTS:
        print(f"usage: python tests/numba_warm.py {{{'|'.join(PARTS)}}}", file=sys.stderr)
        return 2
    started = time.perf_counter()
    globals()[argv[0]]()
    print(f"{argv[0]}: {time.perf_counter() - started:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
