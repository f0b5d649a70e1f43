"""Real-time factor of the wall-following training loop (thesis §6.5), and where the time goes.

Run: ``python benchmarks/bench_wall_following.py [steps]`` (default 1,500 control steps).

Times :func:`snakelab.tasks.wall_following.train_wall_following` (DVS 128×128 on the head →
10-frame event sum → 8×5 Poisson rates → R-STDP learning from eq. 6.4 → decoder → radius limit
→ gradient CPG → planar snake; 50 ms control steps, 5 ms physics steps, weight snapshots only),
best of three, against the goal of 25× real time. Then, from runs with timing wrappers (checked
to give the same weights as the plain run), the share of each stage: the DVS (the camera's
render and the event rule), the physics (``World.step``), the SNN (``RSTDPNetwork.step``), the
CPG (the gait controller at every physics step) and the rest (encoder, decoder, distance and
progress, the runner). It also prints what the loop would reach without the DVS, so the
sensor's cost reads as a ratio against a baseline measured in the same run.

Every number is measured in this run; nothing is asserted about wall-clock time.
"""

from __future__ import annotations

import sys
import time
from contextlib import contextmanager

import numpy as np

GOAL = 25.0


@contextmanager
def _timed(cls, name: str, totals: dict):
    original = getattr(cls, name)

    def wrapper(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return original(*args, **kwargs)
        finally:
            totals[cls.__name__ + "." + name] = totals.get(cls.__name__ + "." + name, 0.0) + \
                time.perf_counter() - t0

    setattr(cls, name, wrapper)
    try:
        yield
    finally:
        setattr(cls, name, original)


def main(steps: int = 1500) -> None:
    from snakelab.control import CPGController
    from snakelab.sim2d import DVS, World
    from snakelab.snn import RSTDPNetwork
    from snakelab.tasks.wall_following import train_wall_following

    train_wall_following(100, 0)                                  # compile the numba kernels
    best, ref = np.inf, None
    for _ in range(3):
        tr = train_wall_following(steps, 0)
        best = min(best, tr.wall_seconds)
        ref = np.asarray(tr.network.weights)
    sim = steps * 0.05
    print(f"wall-following training, {steps} steps ({sim:g} s simulated), best of 3: "
          f"{best:.2f} s wall, real-time factor {sim / best:.1f}x (goal {GOAL:g}x)")
    totals: dict = {}
    with _timed(DVS, "step", totals), _timed(World, "step", totals), \
            _timed(RSTDPNetwork, "step", totals), _timed(CPGController, "__call__", totals):
        tr = train_wall_following(steps, 0)
    if not np.array_equal(np.asarray(tr.network.weights), ref):
        raise RuntimeError("the timed run differs from the plain one")
    whole = tr.wall_seconds
    names = {"DVS.step": "DVS (render + events)", "World.step": "physics",
             "RSTDPNetwork.step": "SNN", "CPGController.__call__": "CPG"}
    rest = whole - sum(totals.values())
    for key, label in names.items():
        print(f"  {label:<24s} {100 * totals.get(key, 0.0) / whole:5.1f} %")
    print(f"  {'rest':<24s} {100 * rest / whole:5.1f} %")
    dvs = totals.get("DVS.step", 0.0)
    print(f"DVS: {steps / dvs:.0f} frames/s; the loop without it would run at "
          f"{sim / (whole - dvs):.1f}x real time (the DVS costs a factor "
          f"{whole / (whole - dvs):.2f})")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1500)
