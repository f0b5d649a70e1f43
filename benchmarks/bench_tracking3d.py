"""Real-time factor of the tracking loop on the 3-D modular snake (issue 24): goal ≥ 10× on one
core.

Times :func:`snakelab.tasks.tracking3d.train_tracking_3d`'s loop (the same environment and the
one training loop :func:`~snakelab.tasks.training.train`: head camera 64×64 turned +90° →
red-target mask → 4×16 Poisson rates → R-STDP network learning from eq. 6.3 → decoder →
stand-close → curvature → steered sidewinding with head compensation → MuJoCo, 50 ms control
steps of 25 × 2 ms) with the two sensors of the head camera: the analytic projection of the
ball (``sensor="projection"``) and MuJoCo's off-screen frame (``sensor="render"``, the
baseline, skipped without OpenGL). Printed for each, best of three after a warm-up: the
real-time factor, the projection's against the render's, and each stage's share (physics, the
gait and its head compensation, the camera, the mask's offset and distance, encoder, network,
decoder, the rest: the runner, the stack, the reward) from a run with timing wrappers.

Run: ``python benchmarks/bench_tracking3d.py [steps]`` (default 600).
"""

from __future__ import annotations

import collections
import sys
import time
from dataclasses import replace

import numpy as np

from snakelab.control import SteeredSidewindingController
from snakelab.sim3d import Snake3D, rendering_available
from snakelab.tasks.record import RecordOptions
from snakelab.tasks.runner import Environment
from snakelab.tasks.tracking3d import (TRAINING_3D, Tracking3D, tracking_3d_network,
                                       tracking_3d_stack)
from snakelab.tasks.tracking3d import task as task_module
from snakelab.tasks.training import train

GOAL = 10.0


def make_environment(sensor: str, seed: int = 0) -> Environment:
    rng = np.random.default_rng(seed)
    net = tracking_3d_network(rng)
    return Environment(Tracking3D(params=replace(TRAINING_3D, sensor=sensor)),
                       tracking_3d_stack(net),
                       record=RecordOptions(body=False, poses=False, stack=False), seed=rng)


def run(sensor: str, steps: int, clock=None) -> float:
    """Wall-clock seconds of a ``steps``-step training (after a 50-step warm-up)."""
    env = make_environment(sensor)
    if clock is not None:
        pw = env.stack.pathways["tracking"]
        for obj, name, key in ((pw.encoder, "encode", "encoder"), (pw.network, "step", "network"),
                               (pw.decoder, "decode", "decoder")):
            f = getattr(obj, name)
            setattr(obj, name, clock.wrap(key, f))
    train(env, 50)
    if clock is not None:
        clock.clear()
    t0 = time.perf_counter()
    train(env, steps)
    return time.perf_counter() - t0


class Clock(collections.defaultdict):
    def __init__(self) -> None:
        super().__init__(float)

    def wrap(self, key, f):
        def timed(*a, **k):
            t0 = time.perf_counter()
            out = f(*a, **k)
            self[key] += time.perf_counter() - t0
            return out
        return timed


def shares(sensor: str, steps: int) -> None:
    clock = Clock()
    patched = [(Snake3D, "step", "physics"), (Snake3D, "render", "camera"),
               (Snake3D, "target_mask", "camera"),
               (SteeredSidewindingController, "__call__", "gait"),
               (task_module.Tracking3D, "observe", "observe")]
    saved = [(cls, name, getattr(cls, name)) for cls, name, _ in patched]
    try:
        for cls, name, key in patched:
            setattr(cls, name, clock.wrap(key, getattr(cls, name)))
        wall = run(sensor, steps, clock)
    finally:
        for cls, name, f in saved:
            setattr(cls, name, f)
    clock["mask offset, distance"] = clock.pop("observe") - clock["camera"]
    clock["rest (runner, stack, reward)"] = wall - sum(clock.values())
    for key, v in sorted(clock.items(), key=lambda kv: -kv[1]):
        print(f"    {key:30s} {1e3 * v / steps:7.2f} ms/step  {100 * v / wall:5.1f} %")


def main(steps: int = 600) -> None:
    sensors = ["projection"] + (["render"] if rendering_available() else [])
    rtf = {}
    for sensor in sensors:
        n = steps if sensor == "projection" else max(50, steps // 5)
        best = min(run(sensor, n) for _ in range(3))
        rtf[sensor] = n * 0.05 / best
        print(f"{sensor}: {n} steps, {1e3 * best / n:.2f} ms/step, {rtf[sensor]:.1f}× real time "
              f"(goal {GOAL:g}×)")
        shares(sensor, n)
    if "render" in rtf:
        print(f"projection against render: {rtf['projection'] / rtf['render']:.1f}× faster")
    else:
        print("render: skipped, no off-screen OpenGL backend works here")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 600)
