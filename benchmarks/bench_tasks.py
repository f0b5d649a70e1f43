"""Real-time factor of the task loops in training mode: target tracking (thesis §6.3),
tracking with obstacle avoidance (§6.4) and wall following with the event camera (§6.5), the
loop of Fig. 6.1.

Run: ``python benchmarks/bench_tasks.py [steps] [tracking|avoidance|wall|3d|both|all]`` (default
1,500 steps, all four tasks; ``both``: tracking and avoidance; ``3d``: the 3-D tracking loop of
``bench_tracking3d.py``, at most 600 steps, with its stage shares).

- **Target tracking.** Times the whole closed loop of
  :class:`snakelab.tasks.tracking.TargetTracking` as
  :func:`~snakelab.tasks.tracking.train_tracking` runs it (the same environment and
  :func:`~snakelab.tasks.training.train`; 64×64 head camera → red-target mask → 4×16 Poisson
  rates → R-STDP network learning from the reward → agonist–antagonist decoder → radius limit
  and keep-pace → gradient CPG → planar snake, 50 ms control steps, 5 ms physics steps, only
  weight snapshots recorded).
- **Tracking with obstacle avoidance.** Times the loop of
  :class:`snakelab.tasks.avoidance.TrackingWithAvoidance` as
  :func:`~snakelab.tasks.avoidance.train_avoidance` runs it (the same
  :func:`~snakelab.tasks.avoidance.training_environment` and the one training loop
  :func:`~snakelab.tasks.training.train`: the shipped tracking network frozen, the
  coward network learning from Algorithm 2's terminal reward in the mirrored obstacle-training
  scenes, the camera pathway and the proximity pathway every step, Algorithm 3 choosing,
  nothing recorded).
- **Wall following.** Times the loop of :class:`snakelab.tasks.wall_following.WallFollowing` as
  :func:`~snakelab.tasks.wall_following.train_wall_following` runs it (checked to give its
  weights: DVS 128×128 on the head → 10-frame event sum → 8×5 Poisson rates → R-STDP learning
  from eq. 6.4 → decoder → radius limit → gradient CPG → planar snake in the eight-shaped maze
  with 2 m walls, the direction alternating at every reset, weight snapshots only).

For each it prints:

- the real-time factor (simulated s per wall-clock s, one core) of a training of ``steps``
  control steps (episodes end as in training and the next one starts), best of five (three for
  the avoidance loop), against the goal of 100× for tracking (a 25,000-step training,
  1,250 s simulated, in under 12.5 s) and 60× for avoidance; the avoidance loop against the
  tracking loop measured in
  the same run (what the obstacle scene — more walls for the camera and the physics — and
  the second pathway cost together; the stage shares tell them apart); the wall-following
  loop against its goal of 100× (a 30,000-step training in 15 s), and against the
  same loop with the camera's numpy renderer (``snakelab.sim2d._render.FAST = False``: the
  renderer before its compiled kernels, bit-identical, checked), alternating in this run;
- the share of each stage — physics and CPG (the gait's ``drive``: the CPG and the physics
  steps of a control period in one compiled call, or ``World.step`` and the gait's call where
  that does not apply), camera (``Camera.render``), DVS
  (``DVS.step``: render and events), proximity rays (``ProximitySensors.read``), each
  pathway's encoder, SNN and decoder, the selection, the gait's new command at every control
  step (stage "command"), the terminal-reward
  delivery, and the rest (mask, reward, modulators, collisions, distance and progress along
  the maze, episode resets, the runner) — from runs with timing wrappers around the stages,
  alternating with the plain ones (the machine may be shared), the best one shown; for the
  wall-following loop also the DVS's frames/s in the loop and what the loop would reach
  without it.

Every number is measured in this run; nothing is asserted about wall-clock time. The
wrappers only time the calls they wrap: every run is checked to give the same episodes, final
poses and weights.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from snakelab.sim2d import World
from snakelab.tasks import Environment, RecordOptions
from snakelab.tasks.training import train
from snakelab.tasks.tracking import TRAINING, TargetTracking, tracking_network, tracking_stack

TARGET = 100.0
WALL_TARGET = 100.0
AVOIDANCE_TARGET = 60.0
STAGES = ("physics + cpg", "camera", "encoder", "snn", "decoder", "command")
WALL_STAGES = ("physics + cpg", "dvs", "encoder", "snn", "decoder", "command")
AVOIDANCE_STAGES = ("physics + cpg", "camera", "proximity", "tracking encoder", "tracking snn",
                    "tracking decoder", "avoidance encoder", "avoidance snn",
                    "avoidance decoder", "selection", "command", "delivery")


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


def make_wall_environment(seed: int = 0):
    """The environment and network :func:`~snakelab.tasks.wall_following.train_wall_following`
    trains (defaults: 2 m walls, a fresh network, weights every 250 steps), built in the same
    order from the same generator."""
    from snakelab.tasks.wall_following import (WallFollowing, WallFollowingParams,
                                               wall_following_network, wall_following_stack)

    rng = np.random.default_rng(seed)
    net = wall_following_network(rng)
    env = Environment(WallFollowing(WallFollowingParams()), wall_following_stack(net, learn=True),
                      record=RecordOptions(body=False, poses=False, stack=False, weights_every=250),
                      seed=rng)
    return env, net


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
    """The stack's gait stage with its new command at every control step timed (stage
    "command") and the physics steps it drives in between (stage "physics + cpg":
    ``drive``, the CPG and the physics steps of a control period in one compiled call, or,
    where that does not apply, the gait's call and the world's step at every physics step)."""

    def __init__(self, gait, clock: _Clock) -> None:
        self._gait = gait
        self._call = clock.wrap("physics + cpg", lambda t, body: self._gait(t, body))
        self.drive = clock.wrap("physics + cpg", lambda body, steps: self._gait.drive(body, steps))
        self.command = clock.wrap("command", lambda command: self._gait.command(command))

    def __call__(self, t, body):
        return self._call(t, body)

    def reset(self, rng=None) -> None:
        self._gait.reset(rng)

    @property
    def params(self):
        return self._gait.params


class _TimedStep:
    """``World.step`` timed (stage "physics + cpg"), for the physics steps the gait does not
    drive itself; it passes for the world's own step, so that ``PlanarBody.drive`` applies."""

    __func__ = staticmethod(World.step)

    def __init__(self, step, clock: _Clock) -> None:
        self._step = clock.wrap("physics + cpg", step)

    def __call__(self, targets, rates=None):
        return self._step(targets, rates)


def instrument(env: Environment, stages=STAGES, network=None) -> _Clock:
    """Put timing wrappers around the stages of ``env`` (instance attributes only).

    With one pathway its stages are "encoder", "snn", "decoder"; with several, each is named
    after its pathway ("tracking snn", "avoidance snn", …) and the selection is timed too.
    The camera, the DVS and the proximity rays are timed when the task has them, and
    ``network.deliver`` (the avoidance network's terminal reward) when ``network`` is given.
    """
    clock = _Clock(stages)
    task, stack = env.task, env.stack
    if hasattr(task, "camera"):
        task.camera.render = clock.wrap("camera", task.camera.render)
    if hasattr(task, "dvs"):
        task.dvs.step = clock.wrap("dvs", task.dvs.step)
    if hasattr(task, "proximity"):
        task.proximity.read = clock.wrap("proximity", task.proximity.read)
    make_world = task._make_world

    def world():
        w = make_world()
        w.step = _TimedStep(w.step, clock)          # PlanarBody binds world.step after this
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
    """Train ``env`` for ``steps`` control steps (:func:`snakelab.tasks.training.train`: episode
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
    (the one training loop, :func:`~snakelab.tasks.training.train`).

    Returns:
        (wall s, [(episode steps, its mean heading error), …] and the final module positions,
        final weights).
    """

    t0 = time.perf_counter()
    records = train(env, steps)
    wall = time.perf_counter() - t0
    episodes = [(r.steps, r.metrics["mean_heading_error"]) for r in records]
    episodes.append((0, env.body.snake.positions))
    return wall, episodes, network.weights


def wall_training(env: Environment, network, steps: int) -> tuple[float, list, np.ndarray]:
    """Train the wall-following network in ``env`` for ``steps`` control steps, as
    :func:`~snakelab.tasks.wall_following.train_wall_following` does
    (:func:`snakelab.tasks.training.train`).

    Returns:
        (wall s, [(episode steps, its mean |d|), …] and the final module positions, final
        weights).
    """
    t0 = time.perf_counter()
    records = train(env, steps)
    wall = time.perf_counter() - t0
    episodes = [(r.steps, r.metrics["mean_abs_distance"]) for r in records]
    episodes.append((0, env.body.snake.positions))
    return wall, episodes, np.array(network.weights, copy=True)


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
        the same result, the last environment, the least CPU time of a plain run (s, this
        thread's: what the run costs one core, however loaded the machine is).
    """
    run(*make(), 20)                                     # warm-up: numba caches, imports
    plain, timed, cpu = [], [], []
    for _ in range(repeats):
        made = make()
        c0 = time.thread_time()
        plain.append(run(*made, steps))
        cpu.append(time.thread_time() - c0)
        env, net = make()
        clock = instrument(env, stages, network=net if deliver else None)
        timed.append((run(env, net, steps), clock))
    best = min(r[0] for r in plain)
    fastest, clock = min(timed, key=lambda rc: rc[0][0])
    same = all(_same(r, plain[0]) for r in plain[1:] + [t for t, _ in timed])
    return best, fastest, clock, same, env, min(cpu)


def _report(title: str, steps: int, repeats: int, best: float, fastest, clock, same, env,
            cpu: float, rest: str, extra) -> float:
    sim = steps * env.task.params.control_period
    rtf = sim / best
    wall_i = fastest[0]
    print(f"{title}, training mode: {steps} control steps of 50 ms = {sim:.0f} s simulated "
          f"({len(fastest[1]) - 1} episodes), best of {repeats}")
    print(f"  wall time            {best:8.3f} s   ({1e3 * best / steps:.2f} ms per control step)")
    print(f"  CPU time             {cpu:8.3f} s   ({1e3 * cpu / steps:.2f} ms per control step: "
          f"{sim / cpu:.1f} x real time on a core of its own; wall / CPU {best / cpu:.2f})")
    extra(rtf, best)
    print(f"  stage shares, best of {repeats} instrumented runs ({wall_i:.3f} s, {wall_i / best:.2f} x "
          f"the best plain one; every run the same result: {'yes' if same else 'NO'})")
    _shares(clock, wall_i, rest)
    return rtf


def bench_tracking(steps: int = 1500, repeats: int = 5) -> float:
    """Time the tracking loop; print its numbers. Returns the real-time factor."""
    def extra(rtf, best):
        print(f"  real-time factor     {rtf:8.1f} x   (target {TARGET:.0f} x: ratio {rtf / TARGET:.2f})")
        print(f"  25,000-step training {25000 * best / steps:8.1f} s   (target 12.5 s)")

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
        line = (f"  real-time factor     {rtf:8.1f} x   (goal {AVOIDANCE_TARGET:.0f} x: ratio "
                f"{rtf / AVOIDANCE_TARGET:.2f})")
        if tracking_rtf:
            line += (f"   (tracking loop alone {tracking_rtf:.1f} x: ratio "
                     f"{rtf / tracking_rtf:.2f}: {tracking_rtf / rtf:.2f} x the time per step)")
        print(line)
        print(f"  20,000-step training {20000 * best / steps:8.1f} s   (the shipped network's training)")

    res = _timed_runs(make_avoidance_environment, avoidance_training, steps, repeats,
                      AVOIDANCE_STAGES, deliver=True)
    rtf = _report("tracking with obstacle avoidance", steps, repeats, *res,
                  "mask, rewards, collisions, modulators, resets, runner", extra)
    print("  status              ", "OK" if rtf >= AVOIDANCE_TARGET else "BELOW GOAL")
    return rtf


def bench_wall_following(steps: int = 1500, repeats: int = 3, reference: int = 2) -> float:
    """Time the wall-following loop; print its numbers, and ``reference`` runs with the numpy
    renderer alternating with as many plain ones (0: none). Returns the real-time factor."""
    from snakelab.sim2d import _render
    from snakelab.tasks.wall_following import train_wall_following

    short = train_wall_following(20, 0)                 # warm-up, and the same loop as this one
    env, net = make_wall_environment(0)
    same_loop = np.array_equal(wall_training(env, net, 20)[2], short.network.weights)

    def extra(rtf, best):
        print(f"  real-time factor     {rtf:8.1f} x   (goal {WALL_TARGET:.0f} x: ratio "
              f"{rtf / WALL_TARGET:.2f})")
        print(f"  30,000-step training {30000 * best / steps:8.1f} s   (train_wall_following's "
              f"default; this loop is its loop: {'yes' if same_loop else 'NO'})")

    res = _timed_runs(make_wall_environment, wall_training, steps, repeats, WALL_STAGES)
    best, fastest, clock = res[0], res[1], res[2]
    rtf = _report("wall following (DVS)", steps, repeats, *res,
                  "distance and progress, reward, termination, resets, runner", extra)
    sim = steps * res[4].task.params.control_period
    dvs, wall_i = clock.spent["dvs"], fastest[0]
    print(f"  DVS in the loop      {clock.calls['dvs'] / dvs:8.0f} frames/s (128x128); without it "
          f"the loop would run at {sim / (wall_i - dvs):.1f} x (the DVS costs a factor "
          f"{wall_i / (wall_i - dvs):.2f})")
    if reference:
        fast, slow, same, compiled = [], [], True, _render.FAST
        for _ in range(reference):
            r = wall_training(*make_wall_environment(0), steps)
            fast.append(r[0])
            _render.FAST = False
            try:
                q = wall_training(*make_wall_environment(0), steps)
            finally:
                _render.FAST = compiled
            slow.append(q[0])
            same &= _same(r, fastest) and _same(q, fastest)
        print(f"  numpy renderer       {sim / min(slow):8.1f} x   against {sim / min(fast):.1f} x "
              f"compiled, best of {reference} alternating: the kernels make the loop "
              f"{min(slow) / min(fast):.2f} x faster (same episodes and weights: "
              f"{'yes' if same else 'NO'})")
    print("  status              ", "OK" if rtf >= WALL_TARGET else "BELOW GOAL")
    return rtf


TASKS = {"tracking": ("tracking",), "avoidance": ("avoidance",), "wall": ("wall",),
         "3d": ("3d",), "both": ("tracking", "avoidance"),
         "all": ("tracking", "avoidance", "wall", "3d")}


def bench_tracking_3d(steps: int) -> None:
    """The 3-D tracking loop (issue 24: goal ≥ 10× on one core): ``bench_tracking3d.py``'s
    measurement, its stage shares included, with at most 600 steps."""
    sys.path.insert(0, str(Path(__file__).parent))
    import bench_tracking3d

    print("Target tracking on the 3-D modular snake (training):")
    bench_tracking3d.main(min(steps, 600))


def main(steps: int = 1500, tasks: str = "all") -> None:
    if tasks not in TASKS:
        raise SystemExit(f"tasks must be one of {', '.join(TASKS)}, got {tasks!r}")
    todo = TASKS[tasks]
    rtf = bench_tracking(steps) if "tracking" in todo else None
    if "avoidance" in todo:
        if rtf is not None:
            print()
        bench_avoidance(steps, tracking_rtf=rtf)
    if "wall" in todo:
        if len(todo) > 1:
            print()
        bench_wall_following(steps)
    if "3d" in todo:
        if len(todo) > 1:
            print()
        bench_tracking_3d(steps)


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1500,
         sys.argv[2] if len(sys.argv) > 2 else "all")
