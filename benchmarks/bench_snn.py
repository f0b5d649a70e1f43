"""Time per 50 ms control step of the thesis's tracking network: snakelab vs NEST, same run.

Network: 64 Poisson/parrot inputs → 2 LIF outputs (Table A.2), all-to-all R-STDP
(Table A.3, reward written every step), 0.1 ms resolution, 1 ms delays. Two input patterns:
"target" (a red blob: 8 of 64 inputs at 300 Hz, the tracking task's typical image) and
"dense" (all 64 inputs at 150 Hz, a worst case). Each implementation draws its own Poisson
numbers; the work per step is the same in distribution.

Prints which implementation runs snakelab's inner loop ("numba" = compiled kernel, "python" =
the same code interpreted), the best-of-3 time per step and the ratio. For reference it also
times (a) the kernel's outer loops run by the Python interpreter (its helpers stay compiled)
and (b) a numpy time loop over the 500 steps of the two LIF neurons alone, without any
synapse, input or plasticity work (:func:`snakelab.snn.simulate_lif`): already that is slower
than NEST's whole network, which is why the kernel is compiled with numba.

    python benchmarks/bench_snn.py [--steps 200]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from snakelab.snn import LIFParams, RSTDPNetwork, _kernel, simulate_lif


def time_steps(net, rates, n_steps: int, repeats: int = 3) -> float:
    """Best mean wall time per control step, ms."""
    reward = np.array([0.3, -0.3])
    net.step(rates, reward)                      # warm-up (numba compile/cache load, NEST setup)
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(n_steps):
            net.step(rates, reward)
        best = min(best, (time.perf_counter() - t0) / n_steps * 1e3)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=200, help="control steps per timing repeat")
    args = ap.parse_args()
    patterns = {"target": np.where(np.isin(np.arange(64), [26, 27, 28, 29, 42, 43, 44, 45]), 300.0, 0.0),
                "dense": np.full(64, 150.0)}
    try:
        from snakelab.snn.nest_backend import NestRSTDPNetwork
        import nest  # noqa: F401
        have_nest = True
    except ImportError:
        have_nest = False
    print(f"snakelab inner loop: {_kernel.ENGINE}")
    ex = np.zeros((500, 2))
    t0 = time.perf_counter()
    for _ in range(20):
        simulate_lif(LIFParams(), ex, record=False)
    print(f"numpy time loop, 2 LIF neurons only, no synapses: {(time.perf_counter() - t0) / 20 * 1e3:.3f} ms/step")
    for name, rates in patterns.items():
        ours = time_steps(RSTDPNetwork(rng=np.random.default_rng(0)), rates, args.steps)
        line = f"[{name:6s}] snakelab ({_kernel.ENGINE}): {ours:7.3f} ms/step"
        if _kernel.ENGINE == "numba":
            import unittest.mock as mock
            with mock.patch.object(_kernel, "run_kernel", _kernel.run_kernel.py_func):
                interp = time_steps(RSTDPNetwork(rng=np.random.default_rng(0)), rates, 1, repeats=1)
            line += f" | interpreted outer loops: {interp:6.1f} ms/step"
        if have_nest:
            ref = time_steps(NestRSTDPNetwork(rng=np.random.default_rng(0)), rates, args.steps)
            line += f" | NEST 3: {ref:7.3f} ms/step | NEST / snakelab = {ref / ours:5.1f}×"
        else:
            line += " | NEST not installed"
        print(line)


if __name__ == "__main__":
    main()
