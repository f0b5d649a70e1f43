"""Controllers that turn gait commands into servo set-points (thesis ch. 3, 4, 6.1).

- :class:`SlitheringController`: the closed-form gait; switching parameters re-evaluates the
  closed form at once (the "sinusoid-based" switching whose jumps the CPG removes);
- :class:`CPGController`: the same commands through the gradient-system CPG, which glides;
- :class:`Gait3DController`: the extended gait equation (7.1) of the 3-D snake in closed form;
  switching jumps, like :class:`SlitheringController`;
- :class:`CPG3DController`: the 3-D gait commands (:class:`~snakelab.gait.Gait3DParams`)
  through a lateral and a dorsal gradient-CPG chain, which glide;
- :class:`SteeredSidewindingController`: the 3-D snake's sidewinding on a turning or a
  travel-heading command, with optional head compensation.
"""

from snakelab.control.cpg3d_controller import CPG3DController, commands_from_gait3d
from snakelab.control.cpg_controller import CPGController, command_from_gait
from snakelab.control.gait3d_controller import Gait3DController
from snakelab.control.gait_controller import SlitheringController
from snakelab.control.schedule import switch_at
from snakelab.control.sidewinding_controller import SteeredSidewindingController

__all__ = ["CPG3DController", "CPGController", "Gait3DController", "SlitheringController",
           "SteeredSidewindingController", "command_from_gait", "commands_from_gait3d", "switch_at"]
