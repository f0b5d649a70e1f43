"""Time per 50 ms control step of the thesis's tracking network: snakelab vs NEST, same run.

Network: 64 Poisson/parrot inputs → 2 LIF outputs (Table A.2), all-to-all R-STDP
(Table A.3, reward written every step), 0.1 ms resolution, 1 ms delays. Two input patterns:
"target" (a red blob: 8 of 64 inputs at 300 Hz, the tracking task's typical image) and
"dense" (all 64 inputs at 150 Hz, a worst case). Each implementation draws its own Poisson
numbers; the work per step is the same in distribution.

Prints

- which implementation runs snakelab's inner loop ("numba" = compiled kernel, "python" = the
  same code interpreted);
- the compile time on first use, measured in a fresh process with an empty numba cache
  (``NUMBA_CACHE_DIR`` set to a new temporary directory: what a CI job or a fresh notebook
  kernel on a new machine pays once), as wall time and as CPU time (the machine may be
  shared, so the wall time can be longer than the work);
- for each pattern the *median* over ``--repeats`` timing runs of the mean time per control
  step (``--steps`` steps each, a fresh network each run), for snakelab and for NEST (the
  :class:`~snakelab.snn.nest_backend.NestRSTDPNetwork` step: set the rates, write the
  reward, ``Simulate``, read the spikes), the runs of the two interleaved so that both see
  the same machine load, and the ratio of the medians (plus the smallest per-run ratio);
  also NEST's bare ``Simulate`` time, the part of its step spent in its C++ kernel;
- for reference, (a) the kernel's outer loops run by the Python interpreter (its helpers
  stay compiled) and (b) a numpy time loop over the 500 steps of the two LIF neurons alone,
  without any synapse, input or plasticity work (:func:`snakelab.snn.simulate_lif`): already
  that is slower than NEST's whole network, which is why the kernel is compiled with numba.

    python benchmarks/bench_snn.py [--steps 200] [--repeats 7] [--no-compile]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from snakelab.snn import LIFParams, RSTDPNetwork, _kernel, simulate_lif

REWARD = np.array([0.3, -0.3])

_COMPILE_SNIPPET = """
import resource, time
t = time.perf_counter()
import numpy as np
from snakelab.snn import RSTDPNetwork
net = RSTDPNetwork(rng=np.random.default_rng(0))
net.step(np.full(64, 150.0), [0.3, -0.3])
net.weights                                    # the flush path
spk = RSTDPNetwork(4, 2, dopamine="spikes")    # the dopamine-spike path
spk.run(np.ones((20, 4), dtype=int), dopamine_spikes=np.ones(20))
spk.weights
ru = resource.getrusage(resource.RUSAGE_SELF)
print(time.perf_counter() - t, ru.ru_utime + ru.ru_stime)
"""


def cold_compile_time() -> tuple[float, float]:
    """(wall, CPU) seconds of import + first use in a fresh process with an empty numba cache."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        out = subprocess.run([sys.executable, "-c", _COMPILE_SNIPPET], env=env, check=True,
                             capture_output=True, text=True).stdout.split()
    return float(out[-2]), float(out[-1])


def time_once(net, rates, n_steps: int) -> float:
    """Mean wall time per control step over ``n_steps`` steps, ms."""
    t0 = time.perf_counter()
    for _ in range(n_steps):
        net.step(rates, REWARD)
    return (time.perf_counter() - t0) / n_steps * 1e3


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=200, help="control steps per timing run")
    ap.add_argument("--repeats", type=int, default=7, help="timing runs per implementation (median)")
    ap.add_argument("--no-compile", action="store_true", help="skip the cold-cache compile timing")
    args = ap.parse_args()
    patterns = {"target": np.where(np.isin(np.arange(64), [26, 27, 28, 29, 42, 43, 44, 45]), 300.0, 0.0),
                "dense": np.full(64, 150.0)}
    try:
        from snakelab.snn.nest_backend import NestRSTDPNetwork, import_nest
        import_nest()
        have_nest = True
    except ImportError:
        have_nest = False
    print(f"snakelab inner loop: {_kernel.ENGINE}")
    if not args.no_compile and _kernel.ENGINE == "numba":
        wall, cpu = cold_compile_time()
        print(f"first use with an empty numba cache (import + compile): {wall:.1f} s wall, {cpu:.1f} s CPU")
    ex = np.zeros((500, 2))
    t0 = time.perf_counter()
    for _ in range(20):
        simulate_lif(LIFParams(), ex, record=False)
    print(f"numpy time loop, 2 LIF neurons only, no synapses: {(time.perf_counter() - t0) / 20 * 1e3:.3f} ms/step")
    print(f"medians of {args.repeats} runs of {args.steps} control steps, fresh networks each run:")
    for name, rates in patterns.items():
        ours, ref, sim = [], [], []
        for rep in range(args.repeats):                # interleaved: both see the same load
            net = RSTDPNetwork(rng=np.random.default_rng(rep))
            net.step(rates, REWARD)                    # warm-up (cache load)
            ours.append(time_once(net, rates, args.steps))
            if have_nest:
                # fresh NEST network per run: in NEST 3.10 every Simulate call makes later
                # kernel-status queries and conns.set() slower, so one long-lived network
                # would make NEST look slower and slower
                nst = NestRSTDPNetwork(rng=np.random.default_rng(rep))
                nst.step(rates, REWARD)
                ref.append(time_once(nst, rates, args.steps))
                t0 = time.perf_counter()
                for _ in range(args.steps // 4):
                    nst.nest.Simulate(nst.step_ms)
                sim.append((time.perf_counter() - t0) / (args.steps // 4) * 1e3)
        m = float(np.median(ours))
        line = f"[{name:6s}] snakelab ({_kernel.ENGINE}): {m:6.3f} ms/step"
        if have_nest:
            r = float(np.median(ref))
            worst = min(b / a for a, b in zip(ours, ref))
            line += (f" | NEST 3: {r:6.3f} ms/step | NEST / snakelab = {r / m:5.1f}× "
                     f"(smallest per-run ratio {worst:4.1f}×)")
            s = float(np.median(sim))
            line += (f"\n         NEST's Simulate() alone, without setting rates and rewards and "
                     f"reading spikes: {s:6.3f} ms/step ({s / m:4.1f}× snakelab's whole step)")
        else:
            line += " | NEST not installed"
        print(line)
        if _kernel.ENGINE == "numba":
            import unittest.mock as mock
            with mock.patch.object(_kernel, "run_kernel", _kernel.run_kernel.py_func):
                net = RSTDPNetwork(rng=np.random.default_rng(0))
                time_once(net, rates, 1)               # compiles the helpers called from Python
                interp = time_once(net, rates, 1)
            print(f"         interpreted outer loops (reference): {interp:6.1f} ms/step")


if __name__ == "__main__":
    main()
