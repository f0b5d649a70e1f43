"""Figures shared by the apps: the report, the notebooks' widgets and the sweeps.

The drawing floor: plain matplotlib on given axes, from what the tasks return. It stands
above :mod:`snakelab.tasks` and below the apps (:mod:`snakelab.reproduce`,
:mod:`snakelab.widgets`, :mod:`snakelab.grading`, :mod:`snakelab.sweep`), which may all use it
but never each other.

- :mod:`~snakelab.figures.tasks`: the autonomous tasks of thesis ch. 6 (paths, weight maps,
  weight histories, scenes, heading-error histograms).
"""

from snakelab.figures.tasks import (CONTROLLER_COLORS, plot_avoidance_paths,
                                    plot_heading_histogram, plot_paths, plot_scene,
                                    plot_weight_history, plot_weight_map)

__all__ = ["CONTROLLER_COLORS", "plot_avoidance_paths", "plot_heading_histogram", "plot_paths",
           "plot_scene", "plot_weight_history", "plot_weight_map"]
