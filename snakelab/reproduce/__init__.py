"""``snakelab reproduce``: the thesis's results, measured in snakelab's own simulations.

Experiments are registered in :mod:`snakelab.reproduce.registry`; :func:`run_experiments`
runs them and writes ``report.md``, ``results.json`` and one PNG per experiment.
"""

from snakelab.reproduce.registry import Context, Experiment, Outcome, experiment, registry
from snakelab.reproduce.runner import run_experiments

__all__ = ["Context", "Experiment", "Outcome", "experiment", "registry", "run_experiments"]
