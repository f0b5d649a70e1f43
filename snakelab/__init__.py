"""snakelab: bio-inspired hierarchical control of snake robots.

A course and a reference package after Zhenshan Bing's thesis *Biological-inspired
Hierarchical Control of a Snake-like Robot for Autonomous Locomotion*. One subpackage per
layer of the thesis's controller (see ``README.md``):

- :mod:`snakelab.gait` closed-form slithering gait, steering, body regulation, head
  compensation, the 3-D gait equation (thesis ch. 3, 7.2);
- :mod:`snakelab.cpg` the gradient-system chain CPG and its peers (ch. 4);
- :mod:`snakelab.snn` LIF neurons and R-STDP, identical to NEST (ch. 5);
- :mod:`snakelab.coding` the sensor encoders and the steering decoder (§5.3–5.4);
- :mod:`snakelab.analysis` circle fits, yaw amplitudes, speeds, torque ratios;
- :mod:`snakelab.sim2d` the planar wheeled snake in pymunk, its worlds and head sensors;
- :mod:`snakelab.sim3d` the MuJoCo modular snake (ch. 7);
- :mod:`snakelab.control` gait controllers, closed form and CPG;
- :mod:`snakelab.tasks` the closed loop of Fig. 6.1: tasks, the controller stack, the runner;
- :mod:`snakelab.reproduce`, :mod:`snakelab.widgets`, :mod:`snakelab.grading`,
  :mod:`snakelab.course` the apps (the report, the notebooks' figures, the grader, the build).

The floors these stand on are listed in ``snakelab/_floors.py``; the conventions in
``docs/conventions.md``.

Units are SI and radians throughout, except where a name says otherwise.
"""

__version__ = "0.2.0.dev0"

__all__ = ["__version__"]
