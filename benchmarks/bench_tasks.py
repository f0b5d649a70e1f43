"""Real-time factor of the task loops in training mode: target tracking (thesis §6.3) and
tracking with obstacle avoidance (§6.4), the loop of Fig. 6.1.

Run: ``python benchmarks/bench_tasks.py [steps] [tracking|avoidance|both]`` (default 1,500
steps, both tasks).

- **Target tracking.** Times the whole closed loop of
  :class:`snakelab.tasks.tracking.TargetTracking` as
  :func:`~snakelab.tasks.tracking.train_tracking` runs it (the same environment and
  :func:`~snakelab.tasks.runner.train`; 64×64 head camera → red-target mask → 4×16 Poisson
  rates → R-STDP network learning from the reward → agonist–antagonist decoder → radius limit
  and keep-pace → gradient CPG → planar snake, 50 ms control steps, 5 ms physics steps, only
  weight snapshots recorded).
- **Tracking with obstacle avoidance.** Times the loop of
  :class:`snakelab.tasks.avoidance.TrackingWithAvoidance` as
  :func:`~snakelab.tasks.avoidance.train_avoidance` runs it (the same
  :func:`~snakelab.tasks.avoidance.training_environment` and
  :func:`~snakelab.tasks.avoidance.run_training`: the shipped tracking network frozen, the
  coward network learning from Algorithm 2's terminal reward in the mirrored obstacle-training
  scenes, the camera pathway and the proximity pathway every step, Algorithm 3 choosing,
  nothing recorded).

For each it prints:

- the real-time factor (simulated s per wall-clock s, one core) of a training of ``steps``
  control steps (episodes end as in training and the next one starts), best of five (three for
  the avoidance loop), against the target of 50× for tracking (a 25,000-step training,
  1,250 s simulated, in under 30 s); the avoidance loop against the tracking loop measured in
  the same run (what the obstacle scene — more walls for the camera and the physics — and
  the second pathway cost together; the stage shares tell them apart);
- the share of each stage — physics (``World.step``), camera (``Camera.render``), proximity
  rays (``ProximitySensors.read``), each pathway's encoder, SNN and decoder, the selection,
  the CPG (the gait controller's call at every physics step and its new command at every
  control step), the terminal-reward delivery, and the rest (mask, reward, modulators,
  collisions, episode resets, the runner) — from runs with timing wrappers around the stages,
  alternating with the plain ones (the machine may be shared), the best one shown.

Every number is measured in this run; nothing is asserted about wall-clock time. The
wrappers only time the calls they wrap: every run is checked to give the same episodes, final
poses and weights.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from snakelab.tasks import Environment, RecordOptions
from snakelab.tasks.runner import train
from snakelab.tasks.tracking import TRAINING, TargetTracking, tracking_network, tracking_stack

TARGET = 50.0
STAGES = ("physics", "camera", "encoder", "snn", "decoder", "cpg")
AVOIDANCE_STAGES = ("physics", "camera", "proximity", "tracking encoder", "tracking snn",
                    "tracking decoder", "avoidance encoder", "avoidance snn",
                    "avoidance decoder", "selection", "cpg", "delivery")


def make_environment(seed: int = 0) -> Environment:
    """The environment :func:`~snakelab.tasks.tracking.train_tracking` trains in: a fresh
    network, the tracking stack learning, the training sine with :data:`TRAINING`'s
    parameters, only the weight snapshots recorded."""
    rng = np.random.default_rng(seed)
    stack = tracking_stack(tracking_network(rng), learn=True)
    return Environment(TargetTracking(None, TRAINING), stack,
                       record=RecordOptions(body=False, poses=False, stack=False, weights_every=250),
                       seed=rng)


def make_avoidance_environment(seed: int = 0):
    """The environment and avoidance network :func:`~snakelab.tasks.avoidance.train_avoidance`
    trains (its :func:`~snakelab.tasks.avoidance.training_environment`, defaults)."""
    from snakelab.tasks.avoidance import training_environment

    return training_environment(seed)


# -- instrumentation ---------------------------------------------------------------------
class _Clock:
    def __init__(self, stages=STAGES) -> None:
        self.stages = tuple(stages)
        self.spent = dict.fromkeys(self.stages, 0.0)
        self.calls = dict.fromkeys(self.stages, 0)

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


def instrument(env: Environment, stages=STAGES, network=None) -> _Clock:
    """Put timing wrappers around the stages of ``env`` (instance attributes only).

    With one pathway its stages are "encoder", "snn", "decoder"; with several, each is named
    after its pathway ("tracking snn", "avoidance snn", …) and the selection is timed too.
    The proximity rays are timed when the task has them, and ``network.deliver`` (the
    avoidance network's terminal reward) when ``network`` is given.
    """
    clock = _Clock(stages)
    task, stack = env.task, env.stack
    task.camera.render = clock.wrap("camera", task.camera.render)
    if hasattr(task, "proximity"):
        task.proximity.read = clock.wrap("proximity", task.proximity.read)
    make_world = task._make_world

    def world():
        w = make_world()
        w.step = clock.wrap("physics", w.step)     # PlanarBody binds world.step after this
        return w

    task._make_world = world
    for name, pw in stack.pathways.items():
        label = "" if len(stack.pathways) == 1 else f"{name} "
        pw.encoder.encode = clock.wrap(f"{label}encoder", pw.encoder.encode)
        pw.network.step = clock.wrap(f"{label}snn", pw.network.step)
        pw.decoder.decode = clock.wrap(f"{label}decoder", pw.decoder.decode)
    if len(stack.pathways) > 1:
        stack.selection.select = clock.wrap("selection", stack.selection.select)
    if network is not None:
        network.deliver = clock.wrap("delivery", network.deliver)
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


def avoidance_training(env: Environment, network, steps: int) -> tuple[float, list, np.ndarray]:
    """Train the avoidance network in ``env`` for ``steps`` control steps, as
    :func:`~snakelab.tasks.avoidance.train_avoidance` does
    (:func:`~snakelab.tasks.avoidance.run_training`).

    Returns:
        (wall s, [(episode steps, its mean heading error), …] and the final module positions,
        final weights).
    """
    from snakelab.tasks.avoidance import run_training

    t0 = time.perf_counter()
    eps = run_training(env, network, steps)
    wall = time.perf_counter() - t0
    episodes = [(e["steps"], e["mean_heading_error"]) for e in eps]
    episodes.append((0, env.body.snake.positions))
    return wall, episodes, network.weights


def _same(a, b) -> bool:
    (_, ea, wa), (_, eb, wb) = a, b
    return (len(ea) == len(eb) and all(na == nb and np.array_equal(pa, pb, equal_nan=True)
                                       for (na, pa), (nb, pb) in zip(ea, eb))
            and np.array_equal(wa, wb))


def _shares(clock: _Clock, wall_i: float, rest: str) -> None:
    for k in clock.stages:
        s = clock.spent[k]
        per = 1e6 * s / max(clock.calls[k], 1)
        print(f"    {k:<18} {s / wall_i:6.1%}   {per:8.1f} us per call, {clock.calls[k]:6d} calls")
    left = wall_i - sum(clock.spent.values())
    print(f"    {'rest':<18} {left / wall_i:6.1%}   ({rest})")


def _timed_runs(make, run, steps: int, repeats: int, stages, deliver: bool = False):
    """Plain and instrumented runs of ``run(env, network, steps)`` on fresh ``make()`` =
    (env, network) pairs, alternating (so both see the same load), after a warm-up.

    Returns:
        (best plain wall s, the fastest instrumented run, its clock, whether every run gave
        the same result, the last environment).
    """
    run(*make(), 20)                                     # warm-up: numba caches, imports
    plain, timed = [], []
    for _ in range(repeats):
        plain.append(run(*make(), steps))
        env, net = make()
        clock = instrument(env, stages, network=net if deliver else None)
        timed.append((run(env, net, steps), clock))
    best = min(r[0] for r in plain)
    fastest, clock = min(timed, key=lambda rc: rc[0][0])
    same = all(_same(r, plain[0]) for r in plain[1:] + [t for t, _ in timed])
    return best, fastest, clock, same, env


def _report(title: str, steps: int, repeats: int, best: float, fastest, clock, same, env,
            rest: str, extra) -> float:
    sim = steps * env.task.params.control_period
    rtf = sim / best
    wall_i = fastest[0]
    print(f"{title}, training mode: {steps} control steps of 50 ms = {sim:.0f} s simulated "
          f"({len(fastest[1]) - 1} episodes), best of {repeats}")
    print(f"  wall time            {best:8.3f} s   ({1e3 * best / steps:.2f} ms per control step)")
    extra(rtf, best)
    print(f"  stage shares, best of {repeats} instrumented runs ({wall_i:.3f} s, {wall_i / best:.2f} x "
          f"the best plain one; every run the same result: {'yes' if same else 'NO'})")
    _shares(clock, wall_i, rest)
    return rtf


def bench_tracking(steps: int = 1500, repeats: int = 5) -> float:
    """Time the tracking loop; print its numbers. Returns the real-time factor."""
    def extra(rtf, best):
        print(f"  real-time factor     {rtf:8.1f} x   (target {TARGET:.0f} x: ratio {rtf / TARGET:.2f})")
        print(f"  25,000-step training {25000 * best / steps:8.1f} s   (target 30 s)")

    res = _timed_runs(lambda: (make_environment(), None), lambda env, _, n: training(env, n),
                      steps, repeats, STAGES)
    rtf = _report("target tracking", steps, repeats, *res,
                  "mask, reward, modulators, resets, runner", extra)
    print("  status              ", "OK" if rtf >= TARGET else "BELOW TARGET")
    return rtf


def bench_avoidance(steps: int = 1500, repeats: int = 3, tracking_rtf: float | None = None) -> float:
    """Time the avoidance loop; print its numbers (and its ratio to ``tracking_rtf``, the
    tracking loop's real-time factor measured in the same run). Returns the real-time factor."""
    def extra(rtf, best):
        line = f"  real-time factor     {rtf:8.1f} x"
        if tracking_rtf:
            line += (f"   (tracking loop alone {tracking_rtf:.1f} x: ratio "
                     f"{rtf / tracking_rtf:.2f}: {tracking_rtf / rtf:.2f} x the time per step)")
        print(line)
        print(f"  20,000-step training {20000 * best / steps:8.1f} s   (the shipped network's training)")

    res = _timed_runs(make_avoidance_environment, avoidance_training, steps, repeats,
                      AVOIDANCE_STAGES, deliver=True)
    return _report("tracking with obstacle avoidance", steps, repeats, *res,
                   "mask, rewards, collisions, modulators, resets, runner", extra)


def main(steps: int = 1500, tasks: str = "both") -> None:
    if tasks not in ("tracking", "avoidance", "both"):
        raise SystemExit(f"tasks must be tracking, avoidance or both, got {tasks!r}")
    rtf = bench_tracking(steps) if tasks in ("tracking", "both") else None
    if tasks in ("avoidance", "both"):
        if rtf is not None:
            print()
        bench_avoidance(steps, tracking_rtf=rtf)


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1500,
         sys.argv[2] if len(sys.argv) > 2 else "both")
