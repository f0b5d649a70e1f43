"""Real-time factor of the target-tracking loop in training mode (thesis §6.3, Fig. 6.1).

Run: ``python benchmarks/bench_tasks.py [steps]``. Times the whole closed loop of
:class:`snakelab.tasks.tracking.TargetTracking` as :func:`~snakelab.tasks.tracking.train_tracking`
runs it (the same environment and :func:`~snakelab.tasks.runner.train`; 64×64 head camera →
red-target mask → 4×16 Poisson rates → R-STDP network learning from the reward →
agonist–antagonist decoder → radius limit and keep-pace → gradient CPG → planar snake, 50 ms
control steps, 5 ms physics steps, only weight snapshots recorded) and prints:

- the real-time factor (simulated s per wall-clock s, one core) of a training of ``steps``
  control steps (default 1,500; episodes end as in training and the next one starts), best
  of five, against the target of 50× (a 25,000-step training, 1,250 s simulated, in under
  30 s);
- the share of each stage — physics (``World.step``), camera (``Camera.render``), encoder,
  SNN, decoder, CPG (the gait controller's call at every physics step and its new command at
  every control step) and the rest (mask, reward, modulators, episode resets, the runner) —
  from runs with timing wrappers around the stages, alternating with the plain ones (the
  machine may be shared), the best one shown.

Every number is measured in this run; nothing is asserted about wall-clock time. The
wrappers only time the calls they wrap: every run is checked to give the same episodes, final
poses and weights.
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

from snakelab.tasks import Environment, RecordOptions
from snakelab.tasks.runner import train
from snakelab.tasks.tracking import TRAINING, TargetTracking, tracking_network, tracking_stack

TARGET = 50.0
STAGES = ("physics", "camera", "encoder", "snn", "decoder", "cpg")


def make_environment(seed: int = 0) -> Environment:
    """The environment :func:`~snakelab.tasks.tracking.train_tracking` trains in: a fresh
    network, the tracking stack learning, the training sine with :data:`TRAINING`'s
    parameters, only the weight snapshots recorded."""
    rng = np.random.default_rng(seed)
    stack = tracking_stack(tracking_network(rng), learn=True)
    return Environment(TargetTracking(None, TRAINING), stack,
                       record=RecordOptions(body=False, poses=False, stack=False, weights_every=250),
                       seed=rng)


# -- instrumentation ---------------------------------------------------------------------
class _Clock:
    def __init__(self) -> None:
        self.spent = dict.fromkeys(STAGES, 0.0)
        self.calls = dict.fromkeys(STAGES, 0)

    def wrap(self, stage: str, fn):
        spent, calls, clock = self.spent, self.calls, time.perf_counter

        def timed(*args, **kwargs):
            t0 = clock()
            try:
                return fn(*args, **kwargs)
            finally:
                spent[stage] += clock() - t0
                calls[stage] += 1

        return timed


class _TimedGait:
    """The stack's gait stage with its call and its command timed (stage "cpg")."""

    def __init__(self, gait, clock: _Clock) -> None:
        self._gait = gait
        self._call = clock.wrap("cpg", lambda t, body: self._gait(t, body))
        self.command = clock.wrap("cpg", lambda command: self._gait.command(command))

    def __call__(self, t, body):
        return self._call(t, body)

    def reset(self, rng=None) -> None:
        self._gait.reset(rng)

    @property
    def params(self):
        return self._gait.params


def instrument(env: Environment) -> _Clock:
    """Put timing wrappers around the stages of ``env`` (instance attributes only)."""
    clock = _Clock()
    task, stack = env.task, env.stack
    task.camera.render = clock.wrap("camera", task.camera.render)
    make_world = task._make_world

    def world():
        w = make_world()
        w.step = clock.wrap("physics", w.step)     # PlanarBody binds world.step after this
        return w

    task._make_world = world
    for pw in stack.pathways.values():
        pw.encoder.encode = clock.wrap("encoder", pw.encoder.encode)
        pw.network.step = clock.wrap("snn", pw.network.step)
        pw.decoder.decode = clock.wrap("decoder", pw.decoder.decode)
    stack.gait = _TimedGait(stack.gait, clock)
    return clock


# -- runs --------------------------------------------------------------------------------
def training(env: Environment, steps: int) -> tuple[float, list, np.ndarray]:
    """Train ``env`` for ``steps`` control steps (:func:`snakelab.tasks.runner.train`: episode
    after episode, each to its end: target lost, step limit, or the budget).

    Returns:
        (wall s, [(episode steps, its mean |d|), …] and the final module positions, final weights).
    """
    t0 = time.perf_counter()
    records = train(env, steps)
    wall = time.perf_counter() - t0
    episodes = [(r.steps, r.metrics["mean_abs_offset"]) for r in records]
    episodes.append((0, env.body.snake.positions))
    net = env.stack.pathways["tracking"].network
    return wall, episodes, np.array(net.weights, copy=True)


def _same(a, b) -> bool:
    (_, ea, wa), (_, eb, wb) = a, b
    return (len(ea) == len(eb) and all(na == nb and np.array_equal(pa, pb, equal_nan=True)
                                       for (na, pa), (nb, pb) in zip(ea, eb))
            and np.array_equal(wa, wb))


def main(steps: int = 1500, repeats: int = 5) -> None:
    training(make_environment(), 20)                     # warm-up: numba caches, imports
    plain, timed = [], []
    for _ in range(repeats):                             # alternate, so both see the same load
        plain.append(training(make_environment(), steps))
        env = make_environment()
        clock = instrument(env)
        timed.append((training(env, steps), clock))
    best = min(r[0] for r in plain)
    run, clock = min(timed, key=lambda rc: rc[0][0])
    wall_i = run[0]
    same = all(_same(r, plain[0]) for r in plain[1:] + [t for t, _ in timed])
    sim = steps * env.task.params.control_period
    rtf = sim / best
    print(f"target tracking, training mode: {steps} control steps of 50 ms = {sim:.0f} s "
          f"simulated ({len(run[1]) - 1} episodes), best of {repeats}")
    print(f"  wall time            {best:8.3f} s   ({1e3 * best / steps:.2f} ms per control step)")
    print(f"  real-time factor     {rtf:8.1f} x   (target {TARGET:.0f} x: ratio {rtf / TARGET:.2f})")
    print(f"  25,000-step training {25000 * best / steps:8.1f} s   (target 30 s)")
    print(f"  stage shares, best of {repeats} instrumented runs ({wall_i:.3f} s, {wall_i / best:.2f} x "
          f"the best plain one; every run the same result: {'yes' if same else 'NO'})")
    rest = wall_i - sum(clock.spent.values())
    for k in STAGES:
        s = clock.spent[k]
        per = 1e6 * s / max(clock.calls[k], 1)
        print(f"    {k:<10} {s / wall_i:6.1%}   {per:8.1f} us per call, {clock.calls[k]:6d} calls")
    print(f"    {'rest':<10} {rest / wall_i:6.1%}   (mask, reward, modulators, resets, runner)")
    print("  status              ", "OK" if rtf >= TARGET else "BELOW TARGET")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1500)
