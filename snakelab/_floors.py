"""The floors of the package: which unit may import which, stated in one place.

snakelab is built the way the thesis's controller is (Fig. 6.1): data flows one way, from the
sensors and the mathematics up to the applications. Every top-level unit of the package (a
subpackage or a top-level module of ``snakelab/``) stands on one floor:

====  ==============================================================  ========================
floor units                                                           holds
====  ==============================================================  ========================
0     ``snakelab`` (the package root, its version), ``_validate``,    checks, settings, the
      ``_floors``, ``_jit``, ``_parallel``, ``_versions``,            numba switch, the
      ``config``, ``data`` (the shipped files, ``snakelab.data``)     joblib/Dask map, the
                                                                      install's versions, data
1     ``gait``, ``cpg``, ``snn``, ``coding``, ``analysis``            the models and metrics
2     ``sim2d``, ``sim3d``                                            the simulated robots
3     ``control``                                                     gait commands → servos
4     ``tasks``                                                       closed loops (ch. 6)
5     ``figures``                                                     drawings the apps share
6     ``reproduce``, ``widgets``, ``grading``, ``course``, ``sweep``  what people run
      (the apps)
7     ``cli``                                                         the command line
====  ==============================================================  ========================

The rule: a unit imports only from lower floors — never sideways from another unit of its own
floor (``gait`` knows nothing of ``cpg``, the apps never import each other: when a grader needs
a widget's mathematics, that mathematics belongs a floor lower); the infrastructure of floor 0
may be imported from anywhere. ``tests/test_floors.py`` reads every ``import`` of the package's
source and fails on an import that goes up a floor or sideways, and on a unit that is missing
here: a new subpackage must be given a floor.
"""

from __future__ import annotations

#: Name of the package whose floors these are.
PACKAGE = "snakelab"

#: Unit name of the package root (``snakelab/__init__.py``).
ROOT = "snakelab"

#: Floor of every top-level unit, lowest first.
FLOORS: dict[str, int] = {
    ROOT: 0, "_validate": 0, "_floors": 0, "_jit": 0, "_parallel": 0, "_versions": 0,
    "config": 0, "data": 0,
    "gait": 1, "cpg": 1, "snn": 1, "coding": 1, "analysis": 1,
    "sim2d": 2, "sim3d": 2,
    "control": 3,
    "tasks": 4,
    "figures": 5,
    "reproduce": 6, "widgets": 6, "grading": 6, "course": 6, "sweep": 6,
    "cli": 7,
}

#: The applications: they stand on one floor and never import each other.
APPS: frozenset[str] = frozenset({"reproduce", "widgets", "grading", "course", "sweep"})


def unit_of(name: str) -> str:
    """The unit of a top-level name of ``snakelab/`` (``"snakelab.gait.head"`` → ``"gait"``).

    Args:
        name: a module or subpackage name directly under ``snakelab/`` (``"gait"``,
            ``"cli"``, ``"__init__"``), or a dotted module path (``"snakelab.gait.head"``).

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
    return parts[0]
