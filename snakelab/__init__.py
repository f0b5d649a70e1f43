"""snakelab: bio-inspired hierarchical control of snake robots.

A course and a reference package after Zhenshan Bing's thesis *Biological-inspired
Hierarchical Control of a Snake-like Robot for Autonomous Locomotion*. One subpackage per
layer of the thesis's controller (see ``README.md``):

- :mod:`snakelab.gait` closed-form slithering gait, steering, body regulation, head
  compensation, the 3-D gait equation (thesis ch. 3, 7.2);
- :mod:`snakelab.sim2d` the planar wheeled snake in pymunk;
- :mod:`snakelab.analysis` circle fits, yaw amplitudes, speeds;
- :mod:`snakelab.reproduce` the registered experiments behind ``snakelab reproduce``.

Units are SI and radians throughout, except where a name says otherwise.
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
