"""All graded exercises by chapter and id."""

from __future__ import annotations

from snakelab.grading import ch01, ch02, ch03
from snakelab.grading.core import Exercise

CHAPTERS: dict[int, list[Exercise]] = {1: ch01.EXERCISES, 2: ch02.EXERCISES, 3: ch03.EXERCISES}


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
