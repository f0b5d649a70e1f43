"""Frame rate of the head camera, the DVS and the proximity sensors (one core).

Run ``python benchmarks/bench_camera.py``. The camera target is 1,000 frames/s at 64×64
(issue 5); the ratio printed is (measured rate) / (1,000 frames/s), measured in this run for
each scene, with the head moving and turning between frames so nothing is cached; each rate
is the best of 5 runs (the machine may be shared).
"""

from __future__ import annotations

import math
import time

import numpy as np

from snakelab.sim2d.scenes import eight_maze
from snakelab.tasks.scenes import obstacle_training, tracking_arena, two_rooms
from snakelab.sim2d import DVS, Camera, ProximitySensors

TARGET_FPS = 1000.0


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


def main() -> None:
    scenes = {"tracking arena (ball)": tracking_arena(), "obstacle training": obstacle_training(),
              "two rooms (ball)": two_rooms(), "eight maze": eight_maze()}
    cam = Camera()
    dvs = DVS()
    prox = ProximitySensors()
    print(f"{'scene':24s} {'camera 64x64':>14s} {'ratio':>7s} {'DVS 128x128':>13s} "
          f"{'proximity':>11s}")
    ratios = []
    for name, w in scenes.items():
        poses = _poses(w, 200)
        w.update_target(5.0)
        fps = _rate(cam.render, w, poses)
        ratios.append(fps / TARGET_FPS)
        dvs_fps = _rate(dvs.step, w, poses[:100])
        prox_rate = _rate(prox.read, w, poses)
        print(f"{name:24s} {fps:10.0f} f/s {fps / TARGET_FPS:7.2f} {dvs_fps:9.0f} f/s "
              f"{prox_rate:7.0f} /s")
    print(f"camera at 64x64: worst ratio to {TARGET_FPS:.0f} frames/s = {min(ratios):.2f}, "
          f"best = {max(ratios):.2f}")


if __name__ == "__main__":
    main()
