"""Frame rate of the head camera, the DVS and the proximity sensors (one core).

Run ``python benchmarks/bench_camera.py [--no-numpy]``. Targets: the camera 1,000 frames/s at
64×64 (issue 5), the DVS 1,700 frames/s at 128×128 (issue 14: rendering and the event rule,
what the wall-following task pays per control step). Printed per scene, all measured in this
run with the head moving and turning between frames so nothing is cached, each rate the best
of 5 runs (the machine may be shared):

- the camera's rate and its ratio to 1,000 frames/s;
- the DVS's rate, its ratio to 1,700 frames/s and to the camera's rate (a 128×128 frame has
  4× the pixels of a 64×64 one, plus the event rule);
- the same two sensors with the camera's numpy renderer (``snakelab.sim2d._render.FAST =
  False``: what runs without numba, and the renderer before its compiled kernels; the frames
  are bit-identical) and the speed-up of the kernels, unless ``--no-numpy``;
- the proximity sensors' rate.

Scenes with cylinders (obstacle training, two rooms) render with the numpy code either way
(the kernels draw walls and boxes; the ball is drawn after them in numpy).
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

from snakelab.sim2d import DVS, Camera, ProximitySensors
from snakelab.sim2d import _render
from snakelab.sim2d.scenes import eight_maze
from snakelab.tasks.scenes import obstacle_training, tracking_arena, two_rooms

TARGET_FPS = 1000.0
DVS_TARGET_FPS = 1700.0


def _poses(world, n):
    x, y, yaw = world.extras["start_pose"]
    k = np.arange(n)
    return np.column_stack([x + 0.002 * k * math.cos(yaw), y + 0.002 * k * math.sin(yaw),
                            yaw + 0.3 * np.sin(0.01 * k)])


def _rate(fn, world, poses, repeats=5):
    """Best of ``repeats`` runs over ``poses`` (frames/s): the machine is shared, so the best
    run is the closest to what one free core does."""
    fn(world, poses[0])                                    # warm-up
    best = 0.0
    for _ in range(repeats):
        t0 = time.perf_counter()
        for p in poses:
            fn(world, p)
        best = max(best, len(poses) / (time.perf_counter() - t0))
    return best


def _numpy_rate(fn, world, poses):
    compiled = _render.FAST
    _render.FAST = False
    try:
        return _rate(fn, world, poses)
    finally:
        _render.FAST = compiled


def main(numpy_too: bool = True) -> None:
    scenes = {"tracking arena (ball)": tracking_arena(), "obstacle training": obstacle_training(),
              "two rooms (ball)": two_rooms(), "eight maze": eight_maze()}
    cam = Camera()
    dvs = DVS()
    prox = ProximitySensors()
    print(f"renderer: {'compiled kernels (numba)' if _render.FAST else 'numpy (no numba)'}")
    head = (f"{'scene':22s} {'camera 64x64':>13s} {'/1000':>6s} {'DVS 128x128':>12s} "
            f"{'/1700':>6s} {'DVS/cam':>7s}")
    if numpy_too:
        head += f" | {'numpy: camera':>13s} {'DVS':>8s} {'speed-up':>8s}"
    print(head + f" {'proximity':>11s}")
    ratios, dvs_ratios = [], []
    for name, w in scenes.items():
        poses = _poses(w, 200)
        w.update_target(5.0)
        fps = _rate(cam.render, w, poses)
        dvs_fps = _rate(dvs.step, w, poses[:100])
        ratios.append(fps / TARGET_FPS)
        dvs_ratios.append(dvs_fps / DVS_TARGET_FPS)
        line = (f"{name:22s} {fps:9.0f} f/s {fps / TARGET_FPS:6.2f} {dvs_fps:8.0f} f/s "
                f"{dvs_fps / DVS_TARGET_FPS:6.2f} {dvs_fps / fps:7.2f}")
        if numpy_too:
            np_fps = _numpy_rate(cam.render, w, poses[:100])
            np_dvs = _numpy_rate(dvs.step, w, poses[:50])
            line += (f" | {np_fps:9.0f} f/s {np_dvs:4.0f} f/s  {fps / np_fps:4.1f}, "
                     f"{dvs_fps / np_dvs:4.1f}")
        prox_rate = _rate(prox.read, w, poses)
        print(line + f" {prox_rate:7.0f} /s")
    print(f"camera at 64x64: worst ratio to {TARGET_FPS:.0f} frames/s = {min(ratios):.2f}, "
          f"best = {max(ratios):.2f}")
    print(f"DVS at 128x128: worst ratio to {DVS_TARGET_FPS:.0f} frames/s = {min(dvs_ratios):.2f}, "
          f"best = {max(dvs_ratios):.2f}")


if __name__ == "__main__":
    main("--no-numpy" not in sys.argv[1:])
