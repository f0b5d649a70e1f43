"""Closed-form gait controller for the planar snake (thesis ch. 3).

:class:`SlitheringController` turns a :class:`snakelab.gait.SlitheringParams` into servo
commands at every physics step: ``controller(t, snake) -> (targets, rates)``, the interface of
:meth:`snakelab.sim2d.Snake2D.run`. Assigning ``controller.params`` switches the gait at once:
the set-points are re-evaluated from the closed form with the new parameters (the
"sinusoid-based" switching of thesis §4.3, whose jumps the CPG removes).

Head compensation (docs/conventions.md#head-compensation) can use the *commanded* angles of joints 2…N (feed-forward; the
default) or the *measured* ones (feedback through the servos' lag).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

from snakelab import _validate as check
from snakelab._jit import ENGINE
from snakelab._jit import jit as _jit
from snakelab.gait.head import head_compensation_coefficients
from snakelab.gait.params import SlitheringParams
from snakelab.gait.serpentine import body_profile
from snakelab.control import cpg_controller as _cpg
from snakelab.control.cpg_controller import _compensate
from snakelab.sim2d.snake import _drive_step

Source = Literal["command", "measured"]


@_jit
def _wave(amp, s, c, env, denv, w, bias, phi, rate):  # pragma: no cover - compiled
    """phi = env·amp·s + bias and rate = amp·(denv·s + env·w·c), element by element in the
    order of the numpy formulas of :meth:`SlitheringController.targets` (sin and cos come
    from numpy)."""
    ew = env * w
    for i in range(amp.shape[0]):
        phi[i] = env * amp[i] * s[i] + bias
        rate[i] = amp[i] * (denv * s[i] + ew * c[i])


@_jit
def _drive_wave(amp, s, c, w, bias, g, x, rate, cmd, done, ptrs, state, ids, bound, rows,
                anchor_rows, par, tau, out, clock, rec, count):  # pragma: no cover - compiled
    """Physics steps of the snake under the closed-form wave in one call: at step k the
    targets of :meth:`SlitheringController.targets` from ``s[k]``, ``c[k]`` (numpy's sine and
    cosine of the step's phases, computed by the caller), without start-up damping, with head
    compensation when ``g`` has weights, then the snake's step
    (:func:`snakelab.sim2d.snake._physics_step`). ``done``: [steps taken, the status of the
    step not taken]; ``cmd``: the last step's targets."""
    done[0] = 0
    done[1] = 0
    for k in range(s.shape[0]):
        _wave(amp, s[k], c[k], 1.0, 0.0, w, bias, x, rate)
        if g.shape[0] > 0:
            _compensate(g, x, rate)
        if _drive_step(k, x, rate, cmd, done, ptrs, state, ids, bound, rows, anchor_rows, par,
                       tau, out, clock, rec, count):
            return


_NO_WEIGHTS = np.zeros(0)


class SlitheringController:
    """Evaluates φ_i(t) = P_i·A·(1 − e^{−λ(t − t_0)})·sin(ω t − (i−1)β) + C for the servos.

    Args:
        params: the gait; ``params.head_compensation`` switches the compensation on.
        compensation_source: ``"command"`` or ``"measured"`` joint angles for the compensation
            (measured: joint 1's target is held at the joint limit when the weighted sum of the
            measured angles passes it, with a zero rate).
        t0: start time of the start-up damping, s.
    """

    def __init__(self, params: SlitheringParams | None = None,
                 compensation_source: Source = "command", t0: float = 0.0) -> None:
        if compensation_source not in ("command", "measured"):
            raise ValueError(f"compensation_source must be 'command' or 'measured', "
                             f"got {compensation_source!r}")
        self.compensation_source = compensation_source
        self.t0 = check.real("t0", t0, unit="s")
        self.params = params if params is not None else SlitheringParams()

    @property
    def params(self) -> SlitheringParams:
        """The slithering-gait parameters in force."""
        return self._params

    @params.setter
    def params(self, value: SlitheringParams) -> None:
        if not isinstance(value, SlitheringParams):
            raise TypeError(f"params must be a SlitheringParams, got {type(value).__name__}")
        self._params = value
        n = value.n_joints
        self._amp = value.amplitude * body_profile(value.p_head, value.p_tail, n)
        self._lag = np.arange(n) * value.phase_lag
        self._g = head_compensation_coefficients(n, value.phase_lag) if value.head_compensation else None

    def targets(self, t: float, measured=None) -> tuple[np.ndarray, np.ndarray]:
        """Joint targets and rates at time t (rad, rad/s), each of shape (N,)."""
        if not math.isfinite(t):                   # NaN/inf gave NaN targets without a word
            raise ValueError(f"t must be finite, got {t!r}")
        p = self._params
        w = p.temporal_frequency
        ph = w * t - self._lag
        if p.startup_rate > 0.0:
            e = np.exp(-p.startup_rate * max(t - self.t0, 0.0))
            env, denv = 1.0 - e, p.startup_rate * e
        else:
            env, denv = 1.0, 0.0
        s, c = np.sin(ph), np.cos(ph)
        if ENGINE == "numba" and type(env) is type(denv) is type(w) is type(p.bias) is float:
            phi, rate = np.empty_like(s), np.empty_like(s)
            _wave(self._amp, s, c, env, denv, w, p.bias, phi, rate)
        else:
            phi = env * self._amp * s + p.bias
            rate = self._amp * (denv * s + env * w * c)
        if self._g is not None:
            src = phi if measured is None or self.compensation_source == "command" else measured
            phi[0] = self._g @ src[1:]
            rate[0] = self._g @ rate[1:]
            lim = p.joint_limit
            if src is not phi and abs(phi[0]) > lim:
                # measured angles are not the gait's: their weighted sum can pass the stop
                # (SlitheringParams bounds only the commanded one); the servo holds at it, as
                # CPGController's clip does
                phi[0] = math.copysign(lim, phi[0])
                rate[0] = 0.0
        return phi, rate

    def __call__(self, t: float, snake) -> tuple[np.ndarray, np.ndarray]:
        measured = snake.joint_angles if self.compensation_source == "measured" else None
        return self.targets(t, measured)

    def drive(self, snake, steps: int) -> int:
        """Run ``steps`` physics steps of ``snake`` (a :class:`~snakelab.sim2d.Snake2D`), each
        with this controller's targets at the snake's time, in one compiled call (the sines and
        cosines of all steps' phases in one numpy call): the same trajectories bit for bit as
        ``snake.step(*controller(snake.time, snake))`` ``steps`` times.

        Returns:
            The number of steps taken: ``steps``, or fewer (0 when it does not apply: no
            numba, start-up damping, measured head compensation, parameters that are not
            floats, a subclass, a snake whose space takes no compiled steps; a bad target stops
            it before that step): the caller takes the rest the plain way.

        Raises:
            TypeError, ValueError: ``steps`` is not an integer ≥ 0.
        """
        if type(steps) is not int or steps < 0:            # the common case, fast
            steps = check.integer("steps", steps, lo=0)
        p = self._params
        w, bias = p.temporal_frequency, p.bias
        if (ENGINE != "numba" or not _cpg.FAST or p.startup_rate > 0.0
                or type(w) is not float or type(bias) is not float
                or type(self) is not SlitheringController
                or (self._g is not None and self.compensation_source != "command")
                or not hasattr(snake, "_begin_compiled")):
            return 0
        ready = snake._begin_compiled(steps)
        if ready is None:
            return 0
        k, rec, tau = ready
        try:
            dt = snake.params.dt
            times = np.empty(steps)
            t = snake.time
            for i in range(steps):                  # the clock of the plain loop: t += dt
                times[i] = t
                t += dt
            ph = w * times[:, None] - self._lag
            n = len(self._lag)
            x, rate, cmd, done = np.empty(n), np.empty(n), np.empty(n), np.zeros(2, dtype=np.int64)
            _drive_wave(self._amp, np.sin(ph), np.cos(ph), w, bias,
                        self._g if self._g is not None else _NO_WEIGHTS, x, rate, cmd, done,
                        k.ptrs, k.state, k.ids, k.bound, k.rows, k.anchor_rows, k.par, tau,
                        snake._set_arr, snake._clock, rec, snake._rec_count)
        finally:
            snake.space._locked = False
        taken = int(done[0])
        snake._end_compiled(int(done[1]), cmd if taken else None, tau)
        return taken
