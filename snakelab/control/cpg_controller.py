"""CPG-driven gait controller for the planar snake (thesis §4.3–4.4; docs/conventions.md#switching).

:class:`CPGController` takes exactly the commands of :class:`SlitheringController` (a
:class:`snakelab.gait.SlitheringParams`) and has the same call, ``controller(t, snake) ->
(targets, rates)``, so that swapping one for the other is one line::

    controller = SlitheringController(params)   # closed form: jumps when params change
    controller = CPGController(params)          # gradient CPG: glides when params change

Inside, one :class:`snakelab.cpg.GradientCPG` oscillator per joint receives the gait as a
:class:`snakelab.cpg.CPGCommand`: frequency ω, phase lag β on every edge (so that
φ_i − φ_{i+1} = β, the head-to-tail wave of :mod:`snakelab.gait`), amplitude A with the
body-regulation profile P_i (3.17–3.18) and bias C. Assigning ``controller.params`` hands the
CPG a new command; its phases, amplitudes and biases then glide to the new wave (4.14–4.16)
instead of jumping as the closed form does.

Head compensation (docs/conventions.md#head-compensation), when ``params.head_compensation`` is set, replaces the output
of joint 1 by g·(x_2 … x_N) with the weights of
:func:`snakelab.gait.head_compensation_coefficients` (from the CPG outputs, or from the
measured joint angles with ``compensation_source="measured"``), exactly as the closed-form
controller does.

Choices written down here:

- the CPG starts at rest by default (zero amplitude and bias, phases on the wave), so the gait
  starts up smoothly; ``start="steady"`` starts on the commanded wave, which reproduces the
  closed form to rounding error;
- the closed form's start-up damping λ (``startup_rate``) is not used: the amplitude filter
  plays its part;
- **follow the leader** (``follow_the_leader=True``, the default): a new amplitude or bias
  enters at the head and travels to the tail with the wave, joint i taking it a time
  (i − 1)·β/ω after joint 1, and a new frequency is approached by a critically damped ramp of
  time constant ``frequency_time_constant``. The body then passes through a transition the
  way the wave passes along it: the rear follows the path the head drew, and the no-slip
  wheels are not dragged sideways. A controller that assigns new parameters faster than a
  wave needs to reach the tail (every 50 ms, as the tasks of thesis ch. 6 do) sends a train
  of waves down the body: each joint takes the newest one that has reached it, so a steady
  stream of biases steers as the closed form does. Measured on the planar snake (R7a's transitions, peak
  torque in the second after the switch ÷ steady peak before): body shape 6.2 → 1.2,
  steering 4.6 → 1.3, acceleration 1.8 → 1.1; start-up from rest stays high (≈ 4.4), since a
  resting body has to be pushed sideways before it moves. ``False`` hands the whole new
  command to every oscillator at once, the plain CPG of the thesis;
- the CPG is integrated by RK4 in steps of at most ``max_step`` (5 ms, one step per physics
  step of :class:`snakelab.sim2d.Snake2D`), up to the time of each call;
- targets are clipped to ±``params.joint_limit`` (the filters do not overshoot, but the sum
  of a gliding amplitude and a gliding bias, or the head-compensation angle, may touch the
  limit during a transition); a clipped joint gets a zero rate.

Units: rad, rad/s, s.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Literal

import numpy as np

from snakelab import _validate as check
from snakelab._jit import ENGINE
from snakelab._jit import jit as _jit
from snakelab.cpg import CPGCommand, GradientCPG, GradientCPGParams
from snakelab.cpg.gradient import _advance_and_read, _output_and_rate
from snakelab.gait.head import head_compensation_coefficients
from snakelab.gait.params import SlitheringParams
from snakelab.gait.serpentine import body_profile
from snakelab.sim2d.snake import _drive_step

Source = Literal["command", "measured"]

#: head compensation's two dot products in one compiled call (:func:`_compensate`); ``False``:
#: numpy's ``g @ x`` (tests compare the two).
FAST = ENGINE == "numba"


@_jit
def _compensate(g, x, rate):  # pragma: no cover - compiled
    """x[0] = g·x[1:] and rate[0] = g·rate[1:], each summed from the first term to the last
    (numpy's ``g @ x[1:]`` for these lengths: compared in the tests)."""
    sx = 0.0
    sr = 0.0
    for i in range(g.shape[0]):
        sx += g[i] * x[i + 1]
        sr += g[i] * rate[i + 1]
    x[0] = sx
    rate[0] = sr


@_jit
def _drive(y, coef, work, rk4, clock_cpg, max_step, g, lim, x, rate, cmd, steps, done, ptrs,
           state, ids, bound, rows, anchor_rows, par, tau, out, clock, rec,
           count):  # pragma: no cover - compiled
    """``steps`` physics steps of the snake under the CPG controller in one call: at every step
    what :meth:`CPGController.targets` does at the snake's time (advance the CPG and read it
    out, head compensation, the clip), then the snake's step
    (:func:`snakelab.sim2d.snake._physics_step`), with the same floating-point operations in
    the same order.

    Args:
        y: the CPG's state, advanced in place; clock_cpg: [the CPG's time], s.
        g: head-compensation weights (empty: none); lim: the joint limit, rad.
        x, rate: scratch, the targets and rates of a step; cmd: out, the last step's targets.
        done: out, [steps taken, the status of the step that was not taken (0: all taken)].
        ptrs … count: :func:`~snakelab.sim2d.snake._physics_step`'s arguments.
    """
    done[0] = 0
    done[1] = 0
    for s in range(steps):
        t = clock[0]
        span = t - clock_cpg[0]
        if span < -1e-12:
            done[1] = 4
            return
        if span <= 1e-12:
            worst = _output_and_rate(y, coef, x, rate)
        else:
            k = max(1, math.ceil(span / max_step - 1e-9))
            worst = _advance_and_read(y, span / k, k, rk4, coef, work, y, x, rate)
            clock_cpg[0] = t
        if g.shape[0] > 0:
            _compensate(g, x, rate)
        if worst > lim or abs(x[0]) > lim:
            for i in range(x.shape[0]):
                if abs(x[i]) > lim:
                    x[i] = min(max(x[i], -lim), lim)
                    rate[i] = 0.0
        if _drive_step(s, x, rate, cmd, done, ptrs, state, ids, bound, rows, anchor_rows, par,
                       tau, out, clock, rec, count):
            return


_NO_WEIGHTS = np.zeros(0)


def command_from_gait(params: SlitheringParams) -> CPGCommand:
    """The CPG command that produces the slithering wave of ``params`` (without head compensation)."""
    if not isinstance(params, SlitheringParams):
        raise TypeError(f"params must be a SlitheringParams, got {type(params).__name__}")
    return CPGCommand(frequency=params.temporal_frequency, phase_lag=params.phase_lag,
                      amplitude=params.amplitude, bias=params.bias,
                      profile=_profile(params.p_head, params.p_tail, params.n_joints))


@lru_cache(maxsize=64)
def _profile(p_head: float, p_tail: float, n_joints: int) -> tuple[float, ...]:
    """:func:`snakelab.gait.serpentine.body_profile` as a tuple, remembered: a closed loop
    assigns new gait parameters every control step, mostly with the same profile."""
    return tuple(float(v) for v in body_profile(p_head, p_tail, n_joints))


class CPGController:
    """Servo set-points from a gradient-system CPG driven by slithering-gait commands.

    Args:
        params: the gait (commands); assign ``.params`` later to switch.
        cpg_params: μ and a of the CPG (default :class:`snakelab.cpg.GradientCPGParams`).
        compensation_source: ``"command"`` (CPG outputs) or ``"measured"`` joint angles for the
            head compensation.
        start: ``"rest"`` (default, smooth start-up) or ``"steady"`` (on the wave at ``t0``).
        t0: time of the first call, s.
        max_step: longest CPG integration step, s, ≤ 5 ms.
        method: ``"rk4"`` or ``"euler"``.
        follow_the_leader: let new amplitudes and biases travel from head to tail with the
            wave and ramp the frequency (see the module docstring).
        frequency_time_constant: s, time constant of the frequency ramp of a follow-the-leader
            switch (0: a step; without follow-the-leader the frequency always steps), in [0, 10].

    Example:
        >>> from snakelab.sim2d import Snake2D
        >>> ctrl = CPGController(SlitheringParams())
        >>> record = Snake2D().run(ctrl, 1.0)
        >>> ctrl.params = ctrl.params.with_(temporal_frequency=2.0 * np.pi)   # glides
    """

    def __init__(self, params: SlitheringParams | None = None,
                 cpg_params: GradientCPGParams | None = None,
                 compensation_source: Source = "command", start: str = "rest",
                 t0: float = 0.0, max_step: float = 0.005, method: str = "rk4",
                 follow_the_leader: bool = True, frequency_time_constant: float = 0.5) -> None:
        if compensation_source not in ("command", "measured"):
            raise ValueError(f"compensation_source must be 'command' or 'measured', "
                             f"got {compensation_source!r}")
        self.compensation_source = compensation_source
        self.max_step = check.real("max_step", max_step, 0.0, 0.005, lo_open=True, unit="s")
        if not isinstance(follow_the_leader, bool):
            raise TypeError(f"follow_the_leader must be a bool, got {follow_the_leader!r}")
        self.follow_the_leader = follow_the_leader
        self.frequency_time_constant = check.real(
            "frequency_time_constant", frequency_time_constant, 0.0, 10.0, unit="s")
        self._transition: dict | None = None
        self._current: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        params = params if params is not None else SlitheringParams()
        if not isinstance(params, SlitheringParams):
            raise TypeError(f"params must be a SlitheringParams, got {type(params).__name__}")
        self.cpg = GradientCPG(params.n_joints, command_from_gait(params), cpg_params,
                               start=start, t0=t0, method=method)
        self.cpg._check_step("max_step", self.max_step)        # its gains and this step
        self.params = params

    @property
    def params(self) -> SlitheringParams:
        """The gait parameters the CPG is heading to (the last command applied)."""
        return self._params

    @params.setter
    def params(self, value: SlitheringParams) -> None:
        if not isinstance(value, SlitheringParams):
            raise TypeError(f"params must be a SlitheringParams, got {type(value).__name__}")
        if value.n_joints != self.cpg.n:
            raise ValueError(f"params.n_joints must stay {self.cpg.n} (the CPG's size), "
                             f"got {value.n_joints}")
        command = command_from_gait(value)
        if self.follow_the_leader and self._current is not None:
            omega, theta, amp, bias = command.resolve(value.n_joints)
            self._hand_over(float(omega[0]), theta, amp, bias)
            self._apply_transition(self.cpg.t)
        else:
            self._transition = None
            self.cpg.command = command                  # resolves the command once
            cpg = self.cpg
            self._current = (float(cpg.omega[0]), cpg.R, cpg.C)
        self._params = value
        key = (value.n_joints, value.phase_lag) if value.head_compensation else None
        if key != getattr(self, "_g_key", ()):         # the weights depend on N and β only
            self._g = None if key is None else head_compensation_coefficients(*key)
            self._g_key = key

    def _hand_over(self, w1: float, theta, amp, bias) -> None:
        """Start (or extend) a follow-the-leader transition to a new command at the CPG's time.

        Each assignment is a *wave* of amplitude and bias that enters at the head now and reaches
        joint i a time (i − 1)·β/ω later. Assignments that follow each other faster than a wave
        needs to reach the tail (a controller fed every 50 ms) travel down the body together:
        every joint takes the newest wave that has reached it, and the values behind the oldest
        wave still in flight are kept per joint. The frequency ramp restarts only when the
        commanded frequency changes, from the frequency in force at that moment.
        """
        t = self.cpg.t
        n = len(amp)
        lag = float(theta[0])
        delay = np.arange(n) * (lag / w1 if w1 > 0 else 0.0)
        tr = self._transition
        w_now, r_now, c_now = self._current
        if tr is None:
            tr = dict(base_r=np.array(r_now, dtype=float), base_c=np.array(c_now, dtype=float),
                      waves=[], w0=float(w_now), w1=w1, t_w=t)
        elif w1 != tr["w1"]:
            tr.update(w0=float(w_now), w1=w1, t_w=t)
        tr["waves"].append((t, np.asarray(amp, dtype=float), np.asarray(bias, dtype=float), delay))
        tr["lag"] = theta
        self._transition = tr

    def _apply_transition(self, t: float) -> None:
        """Hand the CPG the command in force at time ``t`` during a follow-the-leader switch."""
        tr = self._transition
        amp, bias = tr["base_r"], tr["base_c"]
        reached = None
        for t_s, r1, c1, delay in tr["waves"]:          # oldest first: newer waves overwrite
            arrived = (t - t_s) >= delay - 1e-12
            amp = np.where(arrived, r1, amp)
            bias = np.where(arrived, c1, bias)
            reached = arrived
        # a wave that every joint has taken becomes the base of the ones behind it
        while len(tr["waves"]) > 1:
            t_s, r1, c1, delay = tr["waves"][0]
            if not np.all((t - t_s) >= delay - 1e-12):
                break
            tr["base_r"], tr["base_c"] = r1, c1
            tr["waves"].pop(0)
        tau = self.frequency_time_constant
        dt = t - tr["t_w"]
        if tau > 0.0:
            x = dt / tau
            ramp = 1.0 - (1.0 + x) * np.exp(-x)
        else:
            ramp = 1.0
        omega = tr["w0"] + (tr["w1"] - tr["w0"]) * ramp
        done = (len(tr["waves"]) == 1 and bool(np.all(reached))
                and (tau == 0.0 or dt > 12.0 * tau))
        if done:
            omega = tr["w1"]
            self._transition = None
        # Python floats (the same values): CPGCommand takes tuples of floats without a check
        self.cpg.command = CPGCommand(frequency=float(omega),
                                      phase_lag=tuple(np.asarray(tr["lag"], dtype=float).tolist()),
                                      amplitude=tuple(np.asarray(amp, dtype=float).tolist()),
                                      bias=tuple(np.asarray(bias, dtype=float).tolist()))
        self._current = (omega, amp, bias)

    @property
    def time(self) -> float:
        """The CPG's clock, s."""
        return self.cpg.t

    @property
    def bias_in_force(self) -> float:
        """rad, the bias the CPG's oscillators hold now (the mean of their bias states, which
        glide to a commanded bias through the filter (4.15), ≈ 1 s to 90 %)."""
        return float(np.mean(self.cpg.biases))

    def targets(self, t: float, measured=None) -> tuple[np.ndarray, np.ndarray]:
        """Advance the CPG to time ``t`` (s) and return joint targets and rates (rad, rad/s), (N,).

        Raises:
            ValueError: ``t`` before the CPG's current time.
        """
        if self._transition is not None:
            self._apply_transition(t)
        x, rate, worst = self.cpg._advance_and_read(t, self.max_step)   # worst: max |x_i|, i ≥ 1
        if self._g is not None:
            if FAST and (measured is None or self.compensation_source == "command"):
                _compensate(self._g, x, rate)
            else:
                src = x if measured is None or self.compensation_source == "command" else measured
                x[0] = self._g @ np.asarray(src)[1:]
                rate[0] = self._g @ rate[1:]
        lim = self._params.joint_limit
        if worst > lim or abs(x[0]) > lim:              # some |x_i| > lim: clip those
            clipped = np.abs(x) > lim
            x = np.clip(x, -lim, lim)
            rate[clipped] = 0.0
        return x, rate

    def __call__(self, t: float, snake) -> tuple[np.ndarray, np.ndarray]:
        measured = snake.joint_angles if self.compensation_source == "measured" else None
        return self.targets(t, measured)

    def drive(self, snake, steps: int) -> int:
        """Run ``steps`` physics steps of ``snake`` (a :class:`~snakelab.sim2d.Snake2D`), each
        with this controller's targets at the snake's time, in one compiled call: the same
        trajectories bit for bit as ``snake.step(*controller(snake.time, snake))`` ``steps``
        times, without the Python calls in between.

        Returns:
            The number of steps taken: ``steps``, or fewer (0 when it does not apply: no
            numba, a follow-the-leader transition in progress, measured head compensation, a
            CPG or controller subclass, a snake whose space takes no compiled steps; a bad
            target stops it before that step): the caller takes the rest the plain way (which
            raises the error of a bad target).

        Raises:
            TypeError, ValueError: ``steps`` is not an integer ≥ 0.
        """
        if type(steps) is not int or steps < 0:            # the common case, fast
            steps = check.integer("steps", steps, lo=0)
        cpg = self.cpg
        if (not FAST or self._transition is not None or not cpg._compiled
                or cpg.method not in ("rk4", "euler") or type(self) is not CPGController
                or (self._g is not None and self.compensation_source != "command")
                or not hasattr(snake, "_begin_compiled")):
            return 0
        ready = snake._begin_compiled(steps)
        if ready is None:
            return 0
        k, rec, tau = ready
        n = cpg.n
        x, rate, cmd, done = np.empty(n), np.empty(n), np.empty(n), np.zeros(2, dtype=np.int64)
        y, clock = np.array(cpg.y, dtype=float), np.array([cpg.t])
        try:
            _drive(y, cpg._coef, cpg._work, cpg.method == "rk4", clock, float(self.max_step),
                   self._g if self._g is not None else _NO_WEIGHTS,
                   float(self._params.joint_limit), x, rate, cmd, steps, done, k.ptrs, k.state,
                   k.ids, k.bound, k.rows, k.anchor_rows, k.par, tau, snake._set_arr,
                   snake._clock, rec, snake._rec_count)
        finally:
            snake.space._locked = False
        cpg.y = y
        cpg.t = float(clock[0])
        taken = int(done[0])
        snake._end_compiled(int(done[1]), cmd if taken else None, tau)
        return taken
