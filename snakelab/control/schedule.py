"""Scheduling a gait switch for a controller (the transition experiments of thesis §4.4, §7.3)."""

from __future__ import annotations

from typing import Any, Callable

from snakelab import _validate as check


def switch_at(controller, params: Any, t_switch: float) -> Callable:
    """A controller that runs ``controller`` and assigns ``controller.params = params`` once, at
    the first call with ``t ≥ t_switch``.

    Works for every controller of :mod:`snakelab.control` and for
    :class:`snakelab.control.Gait3DController` (anything with a ``params`` attribute and the
    call ``controller(t, sim)``).
    """
    t_switch = check.real("t_switch", t_switch, unit="s")
    state = {"done": False}

    def run(t: float, sim):
        if not state["done"] and t >= t_switch - 1e-9:
            controller.params = params
            state["done"] = True
        return controller(t, sim)

    return run
