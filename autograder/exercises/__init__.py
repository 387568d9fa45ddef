"""The graded exercises: one module per exercise, each defining ``EXERCISE``.

Expected values come from the reference implementation (:mod:`trajgen`), in the grader process.
"""

from __future__ import annotations

from ..authoring.spec import Exercise
from . import ex1, ex2, ex3

EXERCISES: dict[str, Exercise] = {e.key: e for e in (ex1.EXERCISE, ex2.EXERCISE, ex3.EXERCISE)}


def get_exercise(key: str) -> Exercise:
    """The exercise called ``key``, or a ValueError listing the known ones."""
    try:
        return EXERCISES[key]
    except KeyError:
        raise ValueError(f"`exercise` must be one of {sorted(EXERCISES)}; got {key!r}") from None
