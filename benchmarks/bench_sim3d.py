"""Real-time factor of the 3-D modular snake (thesis ch. 7): target ≥ 20× on one core.

The 14-module robot rolls (gait3d_preset("rolling")) for 30 s of simulated time without
rendering, at the default 2 ms physics step and 50 ms control step. Printed, each measured in
this run (best of three):

- ``Snake3D`` without records, and with records (the way experiments use it);
- the bare MuJoCo loop on the same model (targets written straight into ``ctrl``,
  ``mj_step(nstep=25)``, no speed limit, no records): the baseline that shows what the
  wrapper costs.

Real-time factor = simulated time ÷ wall-clock time. The process is pinned to one CPU.

Run: ``python benchmarks/bench_sim3d.py``
"""

from __future__ import annotations

import os
import time

import numpy as np

from snakelab.control import Gait3DController
from snakelab.gait import gait3d_joint_angles, gait3d_preset
from snakelab.sim3d import ModularSnakeParams, Snake3D, build_model

import mujoco  # noqa: E402  (after snakelab.sim3d, which chooses MUJOCO_GL)

DURATION = 30.0
REPEATS = 3
TARGET = 20.0


def _pin_one_core() -> str:
    try:
        cpu = min(os.sched_getaffinity(0))
        os.sched_setaffinity(0, {cpu})
        return f"pinned to CPU {cpu}"
    except (AttributeError, OSError):
        return "not pinned (no sched_setaffinity)"


def bench_wrapper(record: bool) -> tuple[float, float]:
    params = ModularSnakeParams()
    gait = gait3d_preset("rolling", n_joints=params.n_joints)
    best = np.inf
    for _ in range(REPEATS):
        sim = Snake3D(params, record=record)
        t = time.perf_counter()
        sim.run(Gait3DController(gait), DURATION)
        best = min(best, time.perf_counter() - t)
    return DURATION / best, best


def bench_bare() -> tuple[float, float]:
    params = ModularSnakeParams()
    gait = gait3d_preset("rolling", n_joints=params.n_joints)
    steps = int(round(DURATION / params.control_dt))
    best = np.inf
    for _ in range(REPEATS):
        model = build_model(params)
        data = mujoco.MjData(model)
        data.qpos[2] = params.radius
        t = time.perf_counter()
        for i in range(steps):
            data.ctrl[:] = gait3d_joint_angles(gait, i * params.control_dt)
            mujoco.mj_step(model, data, nstep=params.substeps)
        best = min(best, time.perf_counter() - t)
    return DURATION / best, best


def main() -> None:
    where = _pin_one_core()
    print(f"sim3d benchmark: 14-module snake rolling for {DURATION:.0f} s simulated, no rendering, "
          f"physics 2 ms, control 50 ms, best of {REPEATS}; {where}; mujoco {mujoco.__version__}")
    rows = [("Snake3D, record=False", *bench_wrapper(False)),
            ("Snake3D, record=True", *bench_wrapper(True)),
            ("bare MuJoCo loop (baseline)", *bench_bare())]
    base = rows[-1][1]
    for name, rtf, wall in rows:
        print(f"  {name:30s} wall {wall:6.3f} s   real-time factor {rtf:6.1f}x   "
              f"({rtf / base:4.2f} of the bare loop)")
    rtf = rows[1][1]
    verdict = "meets" if rtf >= TARGET else "MISSES"
    print(f"Snake3D with records runs {rtf:.1f}x faster than real time: {verdict} the "
          f"{TARGET:.0f}x target.")


if __name__ == "__main__":
    main()
