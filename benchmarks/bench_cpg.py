"""Cost per RK4 step of the four chain CPGs (thesis Fig. 4.4).

Prints, for 3-oscillator chains at a 5 ms step, the operations per step counted from the
scalar right-hand sides and the time per step of the scalar (pure-Python) implementation and
of the vectorised numpy classes, all measured in this run, with the ratios to the gradient
model. The gradient class steps through compiled loops when numba is installed; the numpy
column times its numpy path, like the peers', and one more line the compiled one.
Run: ``python benchmarks/bench_cpg.py [steps]`` (``steps``/25 paired rounds of the scalar
models, :func:`snakelab.cpg.scalar.time_ratios`; ``steps``/5 numpy steps).
"""

from __future__ import annotations

import math
import sys
import time

from snakelab.cpg import MODELS, CPGCommand
from snakelab.cpg.scalar import count_operations, time_ratios


def vector_time(models, steps: int, repeats: int = 5) -> dict[str, float]:
    best = {k: math.inf for k in models}
    for _ in range(repeats):
        for name, cpg in models.items():
            t0 = time.perf_counter()
            for _ in range(steps):
                cpg.step(0.005)
            best[name] = min(best[name], (time.perf_counter() - t0) / steps)
    return best


def main(steps: int = 5000) -> None:
    cmd = CPGCommand(frequency=2 * math.pi, phase_lag=2 * math.pi / 3, amplitude=math.radians(30))
    models = {name: cls(3, cmd) for name, cls in MODELS.items()}
    ops = {k: count_operations(m) for k, m in models.items()}
    timing = time_ratios(models, "gradient", steps=100, rounds=max(steps // 25, 20))
    scalar, ratio = timing.seconds, timing.ratio
    compiled = models["gradient"]._compiled
    models["gradient"]._compiled = False                 # its numpy path, as the peers run
    vector = vector_time(models, steps=max(steps // 5, 200))
    models["gradient"]._compiled = compiled
    fast = vector_time({"gradient": models["gradient"]}, steps=max(steps // 5, 200))["gradient"]
    g = "gradient"
    print(f"3-oscillator chains, RK4, dt = 5 ms; scalar: the median of {timing.rounds} paired "
          f"rounds of {timing.steps} steps (×grad: the median of per-round ratios); numpy: "
          f"{max(steps // 5, 200)} steps, best of 5 rounds\n")
    print(f"{'model':<10} {'+−':>5} {'×':>5} {'÷':>3} {'sin/cos':>7} {'total':>6} {'ops/grad':>8} "
          f"{'scalar µs':>9} {'×grad':>6} {'numpy µs':>9} {'×grad':>6}")
    for k in models:
        o = ops[k]
        print(f"{k:<10} {o.add:>5} {o.mul:>5} {o.div:>3} {o.trig:>7} {o.total:>6} "
              f"{o.total / ops[g].total:>8.2f} {scalar[k] * 1e6:>9.2f} {ratio[k]:>6.2f} "
              f"{vector[k] * 1e6:>9.2f} {vector[k] / vector[g]:>6.2f}")
    if compiled:
        print(f"{'gradient, compiled loops (numba)':<46} {fast * 1e6:>9.2f} µs per step "
              f"({vector[g] / fast:.1f}× faster than its numpy path)")
    print("\nthesis claim: every peer ≥ 3× the gradient model's cost")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 5000)
