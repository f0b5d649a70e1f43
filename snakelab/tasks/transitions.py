"""Closed-loop gait transitions: switching a running controller (thesis §4.3–4.4, §7.3).

The transition experiments run a controller under one gait and assign it a new one at a
switch time; the closed form ("sinusoid") jumps, the CPG glides. This module holds the runs
and their base gaits, so that the report (:mod:`snakelab.reproduce`), the notebooks' figures
(:mod:`snakelab.widgets`) and the graders (:mod:`snakelab.grading`) share them:

- set-points without a body: :func:`setpoints` (Figs. 4.5–4.7, base gait
  :data:`SWITCH_BASE_GAIT`);
- the planar snake: :func:`switched_run`, the four transitions of Figs. 4.9–4.12
  (:func:`planar_transitions`, base gait :data:`PLANAR_TRANSITION_GAIT` on
  :data:`PLANAR_TRANSITION_SNAKE`), :func:`new_steady_ratio`, :func:`startup_scan`;
- the 3-D robot: :func:`switched_run_3d`, :func:`switch_times`, the four cases of Figs.
  7.2–7.3 (:func:`transitions_3d`, base gait :data:`TRANSITION_3D_AMPLITUDE`,
  :data:`TRANSITION_3D_FREQUENCY`).

The torque ratio that judges a transition is measured by
:func:`snakelab.analysis.transition_torque_ratio`.

Units: SI, rad; times in s.
"""

from __future__ import annotations

import math

import numpy as np

from snakelab import _validate as check
from snakelab import gait
from snakelab.control.cpg_controller import CPGController
from snakelab.gait import Gait3DParams, gait3d_preset
from snakelab.sim2d import SnakeParams
from snakelab.tasks.runner import Environment, Locomotion, Locomotion3D, run
from snakelab.tasks.stack import Command, ControllerStack

#: Grid of :func:`setpoints`, s: the CPG's RK4 step of thesis ch. 4 (5 ms).
SETPOINT_DT = 0.005

#: Base gait of the set-point switches (Figs. 4.5–4.7): A = 30°, ω = π rad/s, C = 0, β = 2π/9.
SWITCH_BASE_GAIT = gait.SlitheringParams(amplitude=math.radians(30), temporal_frequency=math.pi,
                                         bias=0.0)

#: The snake of the planar torque transitions: the default planar snake (PD servos, 20 N·m).
PLANAR_TRANSITION_SNAKE = SnakeParams()
#: Base gait of the planar torque transitions (Figs. 4.9–4.12): A = 40°, ω = π rad/s.
PLANAR_TRANSITION_GAIT = gait.SlitheringParams(amplitude=math.radians(40),
                                               temporal_frequency=math.pi)

#: Lateral amplitude of the 3-D base gait (Figs. 7.2–7.3), rad (20°).
TRANSITION_3D_AMPLITUDE = math.radians(20.0)
#: Frequency of the 3-D base gait, rad/s (0.375 Hz).
TRANSITION_3D_FREQUENCY = 0.75 * math.pi
#: Period of the 3-D base gait, s (2.667).
TRANSITION_3D_PERIOD = 2.0 * math.pi / TRANSITION_3D_FREQUENCY
#: The 3-D gaits whose transitions are measured.
TRANSITION_3D_GAITS = ("rolling", "sidewinding")


# -- set-points -------------------------------------------------------------------------------
def setpoints(controller, p1, t_switch: float, t_end: float) -> tuple[np.ndarray, np.ndarray]:
    """Set-points of ``controller`` on the 5 ms grid, switching to ``p1`` at ``t_switch``."""
    t_switch = check.real("t_switch", t_switch, 0.0, unit="s")
    t_end = check.real("t_end", t_end, t_switch, unit="s")
    t = np.arange(0.0, t_end + SETPOINT_DT / 2, SETPOINT_DT)
    out = np.empty((t.size, controller.params.n_joints))
    for k, tk in enumerate(t):
        if tk >= t_switch - 1e-9 and controller.params is not p1:
            controller.params = p1
        out[k] = controller.targets(float(tk))[0]
    return t, out


# -- the planar snake -------------------------------------------------------------------------
def planar_transitions() -> dict[str, tuple[gait.SlitheringParams, gait.SlitheringParams]]:
    """``{name: (before, after)}`` for the four planar transitions of Figs. 4.9–4.12.

    Start-up (A 0 → 40°), acceleration (ω π → 1.2π), body shape (A 40° → 60°) and steering
    (C for a 2 m left turn), from :data:`PLANAR_TRANSITION_GAIT`.
    """
    base = PLANAR_TRANSITION_GAIT
    c = gait.bias_for_radius(2.0, base.amplitude, base.phase_lag, base.n_joints,
                             PLANAR_TRANSITION_SNAKE.module_length)
    return {
        "start-up": (base.with_(amplitude=0.0), base),
        "acceleration": (base, base.with_(temporal_frequency=1.2 * math.pi)),
        "body shape": (base, base.with_(amplitude=math.radians(60))),
        "steering": (base, base.with_(bias=c)),
    }


def switched_run(controller, p1, t_switch: float, duration: float,
                 snake: SnakeParams = PLANAR_TRANSITION_SNAKE):
    """Run ``controller`` on a fresh snake, assigning ``controller.params = p1`` at ``t_switch``."""
    t_switch = check.real("t_switch", t_switch, 0.0, unit="s")
    duration = check.real("duration", duration, 0.0, unit="s")
    stack = ControllerStack(controller, schedule=[(t_switch, Command(params=p1))])
    return run(Locomotion(snake), stack, duration).body


def new_steady_ratio(rec, t_switch: float) -> float:
    """Steady peak |τ| of the new gait (3–5 s after the switch) ÷ steady peak before it.

    Not part of the criterion: it tells how much of a ratio the new gait itself asks for.
    """
    t_switch = check.real("t_switch", t_switch, unit="s")
    tau = np.abs(rec.torques).max(axis=1)
    after = tau[(rec.t > t_switch + 3.0) & (rec.t <= t_switch + 5.0)].max()
    before = tau[(rec.t > t_switch - 2.0) & (rec.t <= t_switch)].max()
    return float(after / before)


def startup_scan(amplitudes_deg, t_switch: float = 1.0, duration: float = 7.0,
                 snake: SnakeParams = PLANAR_TRANSITION_SNAKE) -> list[dict[str, float]]:
    """Start the planar CPG gait from rest with each final amplitude and measure what it costs.

    The snake lies straight and still until ``t_switch`` (s); then ``CPGController``
    receives :data:`PLANAR_TRANSITION_GAIT` with amplitude A (degrees). For each A it returns
    ``amplitude_deg``, ``startup_peak`` (max |τ| in the second after the switch, N·m),
    ``steady_peak`` (max |τ| over the last 2 s, N·m) and ``speed`` (centre-of-mass speed over
    the last 2 s, m/s).

    It shows where the start-up torque of the planar transitions comes from: a straight body
    on no-slip wheels cannot bend in place, so the first bends drag wheels sideways at their
    Coulomb limit, whatever the amplitude; a small wave never gets the body moving and keeps
    scrubbing (measured: A = 2° stays at 0 m/s with twice the steady torque of A = 40°).
    """
    base = PLANAR_TRANSITION_GAIT
    t_switch = check.real("t_switch", t_switch, 0.0, unit="s")
    duration = check.real("duration", duration, t_switch + 3.0, unit="s")
    rows = []
    for k, deg in enumerate(amplitudes_deg):
        a = check.real(f"amplitudes_deg[{k}]", deg, 0.0, math.degrees(base.joint_limit),
                       lo_open=True)
        rec = switched_run(CPGController(base.with_(amplitude=0.0)),
                           base.with_(amplitude=math.radians(a)), t_switch, duration, snake)
        tau = np.abs(rec.torques).max(axis=1)
        last = rec.t > rec.t[-1] - 2.0
        com = rec.positions[last].mean(axis=1)
        rows.append(dict(amplitude_deg=float(a),
                         startup_peak=float(tau[(rec.t > t_switch) & (rec.t <= t_switch + 1.0)].max()),
                         steady_peak=float(tau[last].max()),
                         speed=float(np.linalg.norm(com[-1] - com[0]) / (rec.t[last][-1] - rec.t[last][0]))))
    return rows


# -- the 3-D robot ----------------------------------------------------------------------------
def transitions_3d() -> dict[tuple[str, str], tuple[Gait3DParams, Gait3DParams]]:
    """``{(gait, switch): (before, after)}`` for the four 3-D cases of Figs. 7.2–7.3.

    Rolling and sidewinding (:func:`snakelab.gait.gait3d_preset`), each with a frequency
    switch (f 0.375 → 0.75 Hz at A = 20°) and an amplitude switch (A 20° → 40° at 0.375 Hz).
    """
    out = {}
    a, w = TRANSITION_3D_AMPLITUDE, TRANSITION_3D_FREQUENCY
    for name in TRANSITION_3D_GAITS:
        base = gait3d_preset(name, amplitude=a, frequency=w)
        out[(name, "frequency")] = (base, gait3d_preset(name, amplitude=a, frequency=2.0 * w))
        out[(name, "amplitude")] = (base, gait3d_preset(name, amplitude=2.0 * a, frequency=w))
    return out


def switch_times(n: int, first: float = 2.0 * TRANSITION_3D_PERIOD,
                 period: float = TRANSITION_3D_PERIOD,
                 control_dt: float | None = None) -> list[float]:
    """``n`` switch times spread evenly over one period from ``first``, on the control grid (s).

    ``control_dt`` defaults to the 3-D robot's control step (``ModularSnakeParams().control_dt``).
    """
    n = check.integer("n", n, lo=1)
    first = check.real("first", first, 0.0, unit="s")
    period = check.real("period", period, 0.0, lo_open=True, unit="s")
    if control_dt is None:
        from snakelab.sim3d import ModularSnakeParams      # MuJoCo only when needed

        control_dt = ModularSnakeParams().control_dt
    control_dt = check.real("control_dt", control_dt, 0.0, lo_open=True, unit="s")
    return [round((first + k * period / n) / control_dt) * control_dt for k in range(n)]


def switched_run_3d(controller, p1: Gait3DParams, t_switch: float, after: float = 1.0,
                    snake=None):
    """Run ``controller`` on a fresh 3-D robot, assigning ``controller.params = p1`` at ``t_switch``.

    The switch takes effect in the first control step that starts at or after ``t_switch``;
    the run ends ``after`` seconds (plus one control step) after it.

    Args:
        controller: e.g. :class:`~snakelab.control.Gait3DController` or
            :class:`~snakelab.control.CPG3DController`.
        p1: the gait after the switch.
        t_switch, after: s.
        snake: :class:`~snakelab.sim3d.ModularSnakeParams` (default: the thesis's robot).

    Returns:
        The :class:`~snakelab.sim3d.Snake3DRecord` of the run.
    """
    from snakelab.sim3d import ModularSnakeParams      # MuJoCo only when needed

    check.instance("p1", p1, Gait3DParams)
    t_switch = check.real("t_switch", t_switch, 0.0, unit="s")
    after = check.real("after", after, 0.0, unit="s")
    params = snake if snake is not None else ModularSnakeParams()
    stack = ControllerStack(controller, schedule=[(t_switch, Command(params=p1))])
    env = Environment(Locomotion3D(params), stack)
    try:
        return env.run(t_switch + after + params.control_dt).body
    finally:
        env.body.sim.close()
