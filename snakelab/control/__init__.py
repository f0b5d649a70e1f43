"""Controllers that turn gait commands into servo set-points (thesis ch. 3, 4, 6.1).

- :class:`SlitheringController`: the closed-form gait; switching parameters re-evaluates the
  closed form at once (the "sinusoid-based" switching whose jumps the CPG removes);
- :class:`CPGController`: the same commands through the gradient-system CPG, which glides.
"""

from snakelab.control.cpg_controller import CPGController, command_from_gait
from snakelab.control.gait_controller import SlitheringController

__all__ = ["CPGController", "SlitheringController", "command_from_gait"]
