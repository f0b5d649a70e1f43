"""All graded exercises by chapter and id."""

from __future__ import annotations

import importlib
import pkgutil

import snakelab.grading as _pkg
from snakelab.grading.core import Exercise


def _discover() -> dict[int, list[Exercise]]:
    """Every module ``snakelab.grading.chNN`` with an ``EXERCISES`` list is chapter NN."""
    found = {}
    for info in pkgutil.iter_modules(_pkg.__path__):
        name = info.name
        if name.startswith("ch") and name[2:].isdigit():
            mod = importlib.import_module(f"snakelab.grading.{name}")
            found[int(name[2:])] = mod.EXERCISES
    return dict(sorted(found.items()))


#: Exercises by chapter number; a new chapter only adds its module ``chNN.py``.
CHAPTERS: dict[int, list[Exercise]] = _discover()


def exercise(exercise_id: str) -> Exercise:
    """The exercise with id ``"N.k"``; ValueError naming the valid ids otherwise."""
    for exs in CHAPTERS.values():
        for ex in exs:
            if ex.id == exercise_id:
                return ex
    valid = ", ".join(ex.id for exs in CHAPTERS.values() for ex in exs)
    raise ValueError(f"exercise_id must be one of {valid}, got {exercise_id!r}")


def chapter(number: int) -> list[Exercise]:
    """The exercises of chapter ``number``."""
    if number not in CHAPTERS:
        raise ValueError(f"chapter must be one of {sorted(CHAPTERS)}, got {number!r}")
    return CHAPTERS[number]
