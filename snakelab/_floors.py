"""The floors of the package: which unit may import which, stated in one place.

snakelab is built the way the thesis's controller is (Fig. 6.1): data flows one way, from the
sensors and the mathematics up to the applications. Every top-level unit of the package (a
subpackage or a top-level module of ``snakelab/``) stands on one floor:

====  ==============================================================  ========================
floor units                                                           holds
====  ==============================================================  ========================
0     ``snakelab`` (the package root, its version), ``_validate``,    checks, settings, shims,
      ``_compat``, ``_floors``, ``_jit``, ``_parallel``,              the numba switch, the
      ``_versions``, ``config``                                       joblib/Dask map, the
                                                                      install's versions
1     ``gait``, ``cpg``, ``snn``, ``coding``, ``analysis``            the models and metrics
2     ``sim2d``, ``sim3d``                                            the simulated robots
3     ``control``                                                     gait commands → servos
4     ``tasks``                                                       closed loops (ch. 6)
5     ``reproduce``, ``widgets``, ``grading``, ``course`` (the apps)  what people run
6     ``cli``                                                         the command line
====  ==============================================================  ========================

The rule: a unit imports only from lower floors — never sideways from another unit of its own
floor (``gait`` knows nothing of ``cpg``, the apps never import each other: when a grader needs
a widget's mathematics, that mathematics belongs a floor lower); the infrastructure of floor 0
may be imported from anywhere. Every ``widgets*.py`` module (``widgets_cpg``, ``widgets_3d``, …) belongs to the unit
``widgets``. ``tests/test_floors.py`` reads every ``import`` of the package's source and fails on
an import that goes up a floor or sideways, and on a unit that is missing here:
a new subpackage must be given a floor.

Forwarding an old import path through :mod:`snakelab._compat` (a name resolved by
``importlib`` at first use, with a ``DeprecationWarning``) is not an import in this sense.
"""

from __future__ import annotations

#: Name of the package whose floors these are.
PACKAGE = "snakelab"

#: Unit name of the package root (``snakelab/__init__.py``).
ROOT = "snakelab"

#: Floor of every top-level unit, lowest first.
FLOORS: dict[str, int] = {
    ROOT: 0, "_validate": 0, "_compat": 0, "_floors": 0, "_jit": 0, "_parallel": 0,
    "_versions": 0, "config": 0,
    "gait": 1, "cpg": 1, "snn": 1, "coding": 1, "analysis": 1,
    "sim2d": 2, "sim3d": 2,
    "control": 3,
    "tasks": 4,
    "reproduce": 5, "widgets": 5, "grading": 5, "course": 5,
    "cli": 6,
}

#: The applications: they stand on one floor and never import each other.
APPS: frozenset[str] = frozenset({"reproduce", "widgets", "grading", "course"})


def unit_of(name: str) -> str:
    """The unit of a top-level name of ``snakelab/`` (``"widgets_cpg"`` → ``"widgets"``).

    Args:
        name: a module or subpackage name directly under ``snakelab/`` (``"gait"``,
            ``"widgets_3d"``, ``"__init__"``), or a dotted module path (``"snakelab.gait.head"``).

    Returns:
        The unit's name, a key of :data:`FLOORS` when the unit is known.
    """
    if not isinstance(name, str) or not name:
        raise TypeError(f"name must be a non-empty str, got {name!r}")
    parts = name.split(".")
    if parts[0] == PACKAGE:
        parts = parts[1:]
    if not parts or parts[0] == "__init__":
        return ROOT
    top = parts[0]
    if top == "widgets" or top.startswith("widgets_"):
        return "widgets"
    return top
