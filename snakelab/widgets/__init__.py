"""Figures and sliders for the notebooks: they draw, they do not compute.

Every function here takes the plain numbers of a notebook's sliders, runs what it needs from
the floors below (:mod:`snakelab.tasks` for the runs, :mod:`snakelab.analysis`,
:mod:`snakelab.cpg`, :mod:`snakelab.gait` for the maths), draws one matplotlib figure and
returns it with the numbers it shows, so that tests can check the numbers and a notebook cell
stays a thin ``ipywidgets.interact`` wrapper.

- :mod:`snakelab.widgets.gait` course chapters 0–3 (the hierarchy, the slithering gait,
  steering, body regulation and head compensation); its names are re-exported here;
- :mod:`snakelab.widgets.cpg` chapters 4–5 (the gradient CPG, smooth transitions);
- :mod:`snakelab.widgets.snn` chapters 6–7 (the LIF neuron, STDP and R-STDP);
- :mod:`snakelab.widgets.sensors` chapter 8 (the head sensors, the encoders and the decoder);
- :mod:`snakelab.widgets.tracking` chapter 9 (target tracking: the loop, the reward, training,
  the learned weights, the trained snake on the test tracks);
- :mod:`snakelab.widgets.avoidance` chapter 10 (tracking with obstacle avoidance: the two
  pathways and the selector, the event-based reward, training, the two rooms);
- :mod:`snakelab.widgets.wall_following` chapter 11 (wall following with an event camera: events
  against frames, the condensed state, the cubic reward, training, the eight maze, Table 6.1);
- :mod:`snakelab.widgets.sim3d` chapter 12 (the 3-D modular snake; imports MuJoCo);
- :mod:`snakelab.widgets.tracking3d` chapter 13 (beyond the thesis: the steered 3-D gait, the
  still head, the tracking loop on the 3-D body seen from both cameras, the transfer question).

"""

from __future__ import annotations

from snakelab.widgets.gait import (HIERARCHY, MODULE_LENGTH, ChainFigure, CompensationDemo,
                                   CurvesFigure, GaitDemo, HeadDemo, LengthFigure, PathFigure,
                                   ProfileFigure, RadiusExperiment, RadiusFigure, RegulationDemo,
                                   SlipSweep, SteeringDemo, THESIS_REGULATION_DEG, TimeFigure,
                                   WeightsFigure, bias_figure,
                                   body_profile_figure, chain_figure, compensation_demo,
                                   compensation_weights_figure, draw_hierarchy,
                                   effective_length_figure, gait_demo, gait_params, head_demo,
                                   head_yaw_experiment, head_yaw_figure, path_figure,
                                   radius_experiment, radius_figure, regulation_demo,
                                   serpentine_curves_figure, slip_sweep_demo,
                                   startup_damping_figure,
                                   steering_demo, wave_figure)
from snakelab.widgets.gait import __all__ as _gait_all

__all__ = list(_gait_all)
