"""Real-time factor of the planar snake: 9 modules slithering for 60 s of simulated time.

Run: ``python benchmarks/bench_sim2d.py``. Prints the real-time factor (simulated seconds per
wall-clock second, on one core) against the goal of 300×, the same by CPU time (this
thread's, what the run costs one core on a shared machine), and how the time splits between
pymunk's solver and snakelab's Python side, all measured in this one run.
"""

from __future__ import annotations

import math
import time

import numpy as np

from snakelab import gait
from snakelab.control import SlitheringController
from snakelab.sim2d import Snake2D, SnakeParams

TARGET = 300.0


def main(duration: float = 60.0, repeats: int = 3) -> None:
    params = gait.SlitheringParams(amplitude=math.radians(30))
    best = cpu = math.inf
    for _ in range(repeats):
        sim = Snake2D(SnakeParams())
        ctrl = SlitheringController(params)
        t0, c0 = time.perf_counter(), time.thread_time()
        sim.run(ctrl, duration)
        best = min(best, time.perf_counter() - t0)
        cpu = min(cpu, time.thread_time() - c0)
    # the same number of bare pymunk steps, for the split
    sim = Snake2D(SnakeParams())
    steps = int(round(duration / sim.params.dt))
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.space.step(sim.params.dt)
    solver = time.perf_counter() - t0
    rtf = duration / best
    print(f"planar snake, 9 modules, slithering {duration:.0f} s simulated, best of {repeats}")
    print(f"  wall time            {best:8.3f} s")
    print(f"  real-time factor     {rtf:8.1f} x   (goal {TARGET:.0f} x: ratio {rtf / TARGET:.2f})")
    print(f"  by CPU time          {duration / cpu:8.1f} x   ({1e6 * cpu / steps:.1f} us per step; "
          f"wall / CPU {best / cpu:.2f})")
    print(f"  pymunk solver share  {solver / best:8.2f}   ({1e6 * solver / steps:.1f} us of "
          f"{1e6 * best / steps:.1f} us per 5 ms step)")
    print("  status              ", "OK" if rtf >= TARGET else "BELOW GOAL")


if __name__ == "__main__":
    np.seterr(all="raise")
    main()
