"""Deprecated (snakelab 0.2.0): the chapter 4–5 figures moved to :mod:`snakelab.widgets.cpg`.

The CPG landscape maths moved to :mod:`snakelab.cpg` (:func:`~snakelab.cpg.potential_grid`,
:func:`~snakelab.cpg.phase_difference_paths`). Every name still answers here, with a
``DeprecationWarning`` that names its new home; this module goes away in the next release.
"""

from snakelab._compat import moved

_NEW = "snakelab.widgets.cpg"

__getattr__ = moved(__name__, {
    **{name: _NEW for name in (
        "ConvergenceDemo", "ErratumDemo", "LandscapeDemo", "TorqueDemo", "TransitionDemo",
        "convergence_demo", "erratum_demo", "landscape_demo", "torque_demo", "transition_demo",
        "transition_params", "DT")},
    "potential_grid": "snakelab.cpg",
    "phase_difference_paths": "snakelab.cpg",
})
