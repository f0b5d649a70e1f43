"""Controllers that turn gait commands into servo set-points (thesis ch. 3, 4, 6.1).

- :class:`SlitheringController`: the closed-form gait; switching parameters re-evaluates the
  closed form at once (the "sinusoid-based" switching whose jumps the CPG removes);
- :class:`CPGController`: the same commands through the gradient-system CPG, which glides;
- :class:`CPG3DController`: the 3-D gait commands (:class:`~snakelab.gait.Gait3DParams`)
  through a lateral and a dorsal gradient-CPG chain, which glide.
"""

from snakelab.control.cpg3d_controller import CPG3DController, commands_from_gait3d
from snakelab.control.cpg_controller import CPGController, command_from_gait
from snakelab.control.gait_controller import SlitheringController
from snakelab.control.schedule import switch_at

__all__ = ["CPG3DController", "CPGController", "SlitheringController", "command_from_gait",
           "commands_from_gait3d", "switch_at"]
