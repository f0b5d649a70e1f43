"""Closed-form controller of the 3-D modular snake: the extended gait equation (7.1).

:class:`Gait3DController` evaluates :func:`snakelab.gait.gait3d_joint_angles` (thesis §7.2,
eq. 7.1) at the time of each control step and returns the joint targets of
:meth:`snakelab.sim3d.Snake3D.run`: ``controller(t, sim) -> φ(t − t0)``. Assigning its
``params`` switches the gait at once, so the set-points jump where the closed form does: the
"sinusoid-based" switching that thesis §4.3 and §7.3 compare with the CPG
(:class:`~snakelab.control.CPG3DController`, which glides). It is the 3-D sibling of
:class:`~snakelab.control.SlitheringController`.

Importing this module does not import MuJoCo; :mod:`snakelab.sim3d` is needed only to run.

Units: rad, s.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from snakelab import _validate as check
from snakelab.gait.gait3d import Gait3DParams, gait3d_joint_angles

if TYPE_CHECKING:
    from snakelab.sim3d import ModularSnakeParams, Snake3D


class Gait3DController:
    """Joint targets from the extended gait equation (7.1): ``controller(t, sim) -> φ(t − t0)``.

    Args:
        params: the gait (see :func:`snakelab.gait.gait3d_preset`).
        t0: s, time origin of the gait.

    Assigning ``params`` switches the gait instantly (set-points jump where the closed form
    does: the "sinusoid-based" switching of thesis §4.3 and §7.3).

    Raises:
        TypeError: ``params`` is not a :class:`~snakelab.gait.Gait3DParams`.
        ValueError: (at the first call) the gait does not fit the robot
            (:func:`snakelab.sim3d.check_gait`).
    """

    def __init__(self, params: Gait3DParams, t0: float = 0.0) -> None:
        self.t0 = check.real("t0", t0, unit="s")
        self._checked: "tuple[ModularSnakeParams] | None" = None
        self.params = params

    @property
    def params(self) -> Gait3DParams:
        """The 3-D gait parameters in force."""
        return self._params

    @params.setter
    def params(self, value: Gait3DParams) -> None:
        if not isinstance(value, Gait3DParams):
            raise TypeError(f"params must be a Gait3DParams, got {type(value).__name__}")
        self._params = value
        self._checked = None

    def targets(self, t: float) -> np.ndarray:
        """φ_1 … φ_N at time t, rad, (N,)."""
        return gait3d_joint_angles(self._params, t - self.t0)

    def __call__(self, t: float, sim: "Snake3D") -> np.ndarray:
        if self._checked is None or self._checked[0] is not sim.params:
            # imported here, not at the top: `import snakelab.control` should not load MuJoCo
            from snakelab.sim3d.sim import check_gait

            check_gait(self._params, sim.params)
            self._checked = (sim.params,)
        return self.targets(t)
