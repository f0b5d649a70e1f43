"""Fixed-step integrators for the CPG models (thesis §4.2: classic RK4 at a 5 ms step).

Both integrators advance an *autonomous* right-hand side ``f(y) -> dy/dt`` by one step ``dt``:
the CPG's commands are held constant during a step (zero-order hold), so the time does not
enter ``f``. ``y`` may be an array of any shape; ``f`` must return the same shape.

- :func:`rk4_step`: the classic fourth-order Runge–Kutta method (four evaluations of ``f``,
  local error O(dt⁵), global error O(dt⁴));
- :func:`euler_step`: the explicit Euler method (one evaluation, global error O(dt)).

Units: ``dt`` in s, ``y`` in whatever units the model uses (rad, rad/s).
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from snakelab import _validate as check

RHS = Callable[[np.ndarray], np.ndarray]

#: Names accepted by :func:`get_stepper` and the ``method`` arguments of the CPG classes.
METHODS = ("rk4", "euler")


def rk4_step(f: RHS, y: np.ndarray, dt: float) -> np.ndarray:
    """One classic RK4 step: y + dt/6·(k1 + 2k2 + 2k3 + k4).

    Args:
        f: autonomous right-hand side.
        y: state.
        dt: step, s.

    Returns:
        The state after ``dt`` (a new array).

    Raises:
        TypeError: ``f`` is not callable, or ``dt`` is not a number.
        ValueError: ``dt`` is not a finite number > 0.
    """
    return _rk4(_rhs(f), y, _dt(dt))


def euler_step(f: RHS, y: np.ndarray, dt: float) -> np.ndarray:
    """One explicit Euler step: y + dt·f(y).

    Raises:
        TypeError: ``f`` is not callable, or ``dt`` is not a number.
        ValueError: ``dt`` is not a finite number > 0.
    """
    return _euler(_rhs(f), y, _dt(dt))


def _rhs(f):
    if not callable(f):
        raise TypeError(f"f must be a callable f(y) -> dy/dt, got {f!r} ({type(f).__name__})")
    return f


def _dt(dt) -> float:
    if type(dt) is float and 0.0 < dt < float("inf"):      # the common case, fast; kept as is
        return dt
    return check.real("dt", dt, 0.0, lo_open=True, unit="s")


# The unchecked steps the CPG classes loop over (their inputs are checked once, at the boundary).
def _rk4(f: RHS, y: np.ndarray, dt: float) -> np.ndarray:
    k1 = f(y)
    k2 = f(y + (0.5 * dt) * k1)
    k3 = f(y + (0.5 * dt) * k2)
    k4 = f(y + dt * k3)
    return y + (dt / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)


def _euler(f: RHS, y: np.ndarray, dt: float) -> np.ndarray:
    return y + dt * f(y)


def get_stepper(method: str) -> Callable[[RHS, np.ndarray, float], np.ndarray]:
    """The step function for ``method`` (``"rk4"`` or ``"euler"``).

    Raises:
        ValueError: an unknown method name.
    """
    if method == "rk4":
        return _rk4
    if method == "euler":
        return _euler
    raise ValueError(f"method must be one of {METHODS}, got {method!r}")
