"""Grading of the course's exercises (after Tedrake's ``underactuated`` graders and nbgrader).

In a notebook::

    from snakelab.grading import check, grade
    check("1.1", curve_joint_angles)      # feedback on one exercise, one line per case
    report = grade(1, globals())          # every exercise of chapter 1: prints the table

From a shell, ``snakelab grade NOTEBOOK.ipynb [--json]`` runs a notebook in a fresh kernel and
grades it (:mod:`snakelab.grading.notebook`).

Each exercise (see :mod:`snakelab.grading.ch01`, ``ch02``, ``ch03``) names the function the
learner defines, a reference implementation from snakelab and seeded cases; the engine is
:mod:`snakelab.grading.core`.
"""

from __future__ import annotations

from typing import Any, Mapping

from snakelab.grading.core import (Case, CaseResult, Exercise, ExerciseResult, GradeTable,
                                   call_with_timeout, close)
from snakelab.grading.core import check as _check
from snakelab.grading.core import printed_by_check
from snakelab.grading.registry import CHAPTERS, chapter, exercise


def check(exercise_id: str | Exercise, student_fn: Any, *, verbose: bool = True) -> ExerciseResult:
    """Check one exercise: run ``student_fn`` on the seeded cases and print the feedback.

    Args:
        exercise_id: ``"N.k"`` or an :class:`Exercise`.
        student_fn: the learner's function.
        verbose: print one line per case.
    """
    ex = exercise_id if isinstance(exercise_id, Exercise) else exercise(exercise_id)
    return _check(ex, student_fn, verbose=verbose)


def grade(chapter_number: int, namespace: Mapping[str, Any], *, verbose: bool = True) -> GradeTable:
    """Grade every exercise of a chapter, looking the learner's functions up by name.

    Args:
        chapter_number: 1, 2 or 3.
        namespace: where the functions live, usually ``globals()`` of the notebook.
        verbose: print the score table and the feedback of every case that failed; an
            exercise whose :func:`check` printed that same feedback for the same function
            (its cell, above) gets one line that points there instead of the lines again.

    Returns:
        :class:`GradeTable` (``.to_dict()`` for JSON).
    """
    functions = [(ex, namespace.get(ex.name)) for ex in chapter(chapter_number)]
    results = [_check(ex, fn, verbose=False) for ex, fn in functions]
    table = GradeTable(chapter_number, results)
    if verbose:
        print(table)
        failed = []
        for (ex, fn), r in zip(functions, results):
            lines = r.feedback_lines(failed_only=True)   # each exercise's hint once, at its end
            if lines and printed_by_check(r, fn):        # the same lines, printed by check()
                lines = [(f"{r.id}: {r.n_passed}/{len(r.cases)} cases, as check() printed "
                          f"above for `{ex.name}` (same function, same feedback)")]
            failed += lines
        if failed:
            print("\nFeedback:")
            for line in failed:
                print("  " + line)
    return table


__all__ = ["CHAPTERS", "Case", "CaseResult", "Exercise", "ExerciseResult", "GradeTable",
           "call_with_timeout", "chapter", "check", "close", "exercise", "grade"]
