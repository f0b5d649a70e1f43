"""Deprecated (snakelab 0.2.0): the chapter-12 figures moved to :mod:`snakelab.widgets.sim3d`.

The run moved to :func:`snakelab.tasks.run_gait_3d` (was ``simulate_gait``), the measurements
to :mod:`snakelab.analysis` (:func:`~snakelab.analysis.sideways_speed`,
:func:`~snakelab.analysis.head_roll_turns`, which now takes the quaternions
``record.head_quat``). Every name still answers here, with a ``DeprecationWarning`` that names
its new home; this module goes away in the next release.
"""

import warnings

from snakelab._compat import moved

_NEW = "snakelab.widgets.sim3d"


def head_roll_turns(record) -> float:
    """Deprecated: :func:`snakelab.analysis.head_roll_turns` of ``record.head_quat``."""
    warnings.warn("snakelab.widgets_3d.head_roll_turns(record) moved to "
                  "snakelab.analysis.head_roll_turns(record.head_quat) in snakelab 0.2.0; the old "
                  "path goes away in the next release", DeprecationWarning, stacklevel=2)
    from snakelab.analysis import head_roll_turns as turns

    return turns(record.head_quat)


__getattr__ = moved(__name__, {
    **{name: _NEW for name in (
        "GAITS", "Gait3DDemo", "frames_animation", "gait3d_demo", "gait3d_params",
        "gait_angles_figure", "robot_figure", "transition_demo")},
    "simulate_gait": "snakelab.tasks:run_gait_3d",
    "sideways_speed": "snakelab.analysis",
})
