"""Open-loop locomotion runs: a gait on a fresh robot (thesis ch. 3 and §7.2).

The simplest task: no sensors, no network, a closed-form (or CPG) gait driving the robot for a
given time. The report (:mod:`snakelab.reproduce`), the notebooks' figures
(:mod:`snakelab.widgets`), the exercises and the graders all run the robot through these:

- :func:`run_gait` the planar snake under :class:`~snakelab.control.SlitheringController`
  (eqs. 3.5–3.8, 3.17–3.24);
- :func:`head_yaw_amplitude` such a run and its head-yaw amplitude after the start-up
  (Figs. 3.5, 3.8);
- :func:`run_gait_3d` the 3-D robot under the extended gait equation (7.1), closed form or CPG,
  optionally with rendered frames;
- :func:`steering_table_3d` the steering table of the steerable sidewinding gait (C_odd →
  curvature and speed, docs/conventions.md#steered-sidewinding).

Units: SI, rad; times in s.
"""

from __future__ import annotations

import math

from snakelab import _validate as check
from snakelab import gait
from snakelab.analysis import yaw_amplitude
from snakelab.control import SlitheringController
from snakelab.control.cpg3d_controller import CPG3DController
from snakelab.control.gait3d_controller import Gait3DController
from snakelab.sim2d import SnakeParams
from snakelab.tasks.runner import Environment, Locomotion, Locomotion3D, run

#: Seconds of start-up excluded from the planar measurements of the report (R1–R3).
SETTLE = 5.0

#: The 3-D controllers of :func:`run_gait_3d`, by name.
CONTROLLERS_3D = ("sinusoid", "cpg")


def run_gait(params: gait.SlitheringParams, duration: float, snake: SnakeParams | None = None,
             compensation_source: str = "command"):
    """Simulate ``params`` on a fresh planar snake for ``duration`` s; returns the record.

    Args:
        params: the gait.
        duration: s.
        snake: the robot (default: the default planar snake with ``params.n_joints`` joints).
        compensation_source: ``"command"`` or ``"measured"`` joint angles for head compensation
            (:class:`~snakelab.control.SlitheringController`).

    Returns:
        The :class:`~snakelab.sim2d.SnakeRecord` of the run.
    """
    check.instance("params", params, gait.SlitheringParams)
    task = Locomotion(snake or SnakeParams(n_modules=params.n_joints + 1))
    return run(task, SlitheringController(params, compensation_source), duration).body


def head_yaw_amplitude(params: gait.SlitheringParams, duration: float,
                       snake: SnakeParams | None = None, settle: float = SETTLE):
    """Head-yaw oscillation amplitude (rad) about the mean heading after start-up, and the record.

    The amplitude is :func:`snakelab.analysis.yaw_amplitude` of the head yaw over the whole gait
    periods after ``settle`` s.

    Returns:
        (amplitude rad, the whole record).
    """
    check.instance("params", params, gait.SlitheringParams)
    settle = check.real("settle", settle, 0.0, unit="s")
    duration = check.real("duration", duration, 0.0, lo_open=True, unit="s")
    if not math.isfinite(params.period):
        raise ValueError("params.temporal_frequency must be > 0: a gait with ω = 0 has no head "
                         "oscillation to measure")
    if duration < settle + params.period:
        raise ValueError(f"duration must cover the start-up (settle = {settle:g} s) and one gait "
                         f"period ({params.period:.3g} s) after it, ≥ {settle + params.period:.3g} "
                         f"s, got {duration!r} s")
    rec = run_gait(params, duration, snake)
    part = rec.after(settle)
    return yaw_amplitude(part.t, part.head_yaw, period=params.period), rec


def run_gait_3d(params: gait.Gait3DParams, duration: float, *, controller: str = "sinusoid",
                cameras: tuple[str, ...] = (), fps: float = 5.0, width: int = 240,
                height: int = 180):
    """Run the default 3-D robot (with ``params.n_joints`` joints) under a gait.

    Args:
        params: the gait.
        duration: s.
        controller: ``"sinusoid"`` (closed form) or ``"cpg"`` (two CPG chains from rest).
        cameras, fps, width, height: frames to render (see :meth:`snakelab.sim3d.Snake3D.run`).

    Returns:
        The :class:`~snakelab.sim3d.Snake3DRecord` of the run.

    Raises:
        ValueError: an unknown controller.
    """
    if controller not in CONTROLLERS_3D:
        raise ValueError(f"controller must be 'sinusoid' or 'cpg', got {controller!r}")
    from snakelab.sim3d import ModularSnakeParams      # MuJoCo only when needed

    ctrl = Gait3DController(params) if controller == "sinusoid" else CPG3DController(params)
    task = Locomotion3D(ModularSnakeParams(n_modules=params.n_joints + 1,
                                           first_lateral=params.first_lateral),
                        cameras=cameras, fps=fps, width=width, height=height)
    env = Environment(task, ctrl)
    try:
        return env.run(duration).body
    finally:
        if env.body is not None:
            env.body.sim.close()


def steering_table_3d(steering: gait.SidewindingSteering | None = None, offsets_deg=None,
                      duration: float = 60.0) -> dict[str, list[float]]:
    """Measure the steering table of the sidewinding gait: C_odd → curvature and speed.

    One run per offset on the default 3-D robot from rest, under
    :class:`~snakelab.control.SteeredSidewindingController` with the offset commanded
    directly (and the steering's head compensation); :func:`snakelab.analysis.path_turning`
    of the centre of mass after the first gait period. This is how
    :data:`snakelab.gait.STEERING_TABLE` was measured (docs/conventions.md#steered-sidewinding).

    Args:
        steering: the gait (default :class:`~snakelab.gait.SidewindingSteering`; its own table
            is not used).
        offsets_deg: C_odd values, deg (default −10 … +10 in steps of 1.25).
        duration: s per run, longer than two gait periods.

    Returns:
        ``{"offset_deg", "curvature" (1/m), "speed" (m/s), "heading_rate" (rad/s)}``, lists in
        the order of the offsets.
    """
    from snakelab.analysis import path_turning
    from snakelab.control import SteeredSidewindingController
    from snakelab.sim3d import ModularSnakeParams, Snake3D     # MuJoCo only when needed

    steer = steering if steering is not None else gait.SidewindingSteering()
    check.instance("steering", steer, gait.SidewindingSteering)
    duration = check.real("duration", duration, 2.0 * steer.period, 3600.0, unit="s")
    offs = [float(c) for c in check.array(
        "offsets_deg", offsets_deg if offsets_deg is not None else [1.25 * k for k in range(-8, 9)],
        shape=(None,))]
    out: dict[str, list[float]] = {"offset_deg": [], "curvature": [], "speed": [],
                                   "heading_rate": []}
    robot = ModularSnakeParams(n_modules=steer.n_joints + 1)
    for c in offs:
        ctrl = SteeredSidewindingController(steer)
        ctrl.command_offset(math.radians(c))
        sim = Snake3D(robot)
        try:
            rec = sim.run(ctrl, duration)
        finally:
            sim.close()
        turn = path_turning(rec.t, rec.com[:, :2], steer.period, t0=steer.period)
        out["offset_deg"].append(c)
        out["curvature"].append(turn.curvature)
        out["speed"].append(turn.speed)
        out["heading_rate"].append(turn.heading_rate)
    return out
