"""Per-student numbers for the by-hand questions, derived from a student identifier.

Each exercise notebook starts with ``STUDENT_ID = ""``. The numbers of its by-hand questions
(boundary values, horizon, limits) are drawn from small sets of friendly values by hashing the
identifier, so two students get different numbers, the same student always the same, and the
self-check (in the student's kernel) and the grader (which reads the identifier from the
notebook's source, never from the running kernel; :mod:`autograder.running.students`) derive the
same numbers. The empty identifier is self-study: the lesson's own numbers.

An exercise declares its numbers with :class:`Numbers`. A draw is accepted only if the exercise
finds it friendly and every named mistake of its value questions would change the answer, so
each student's numbers can tell the mistakes apart.

Standard library and numpy only: the self-check imports this.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache

import numpy as np

#: The name the notebooks' first code cell assigns.
NAME = "STUDENT_ID"


@dataclass(frozen=True)
class Numbers:
    """How an exercise's by-hand numbers are chosen.

    Parameters
    ----------
    default : dict
        The lesson's numbers, used when there is no identifier.
    choices : list of tuple
        For each choice a draw makes, the friendly values it picks from.
    build : callable
        ``build(picked)``: the numbers from one value per choice.
    describe : callable
        ``describe(numbers)``: the lines the notebook prints, one per question.
    acceptable : callable, optional
        ``acceptable(numbers)``: whether a draw keeps the arithmetic friendly (on top of telling
        the named mistakes apart, which every draw must).
    """

    default: dict
    choices: list[tuple]
    build: Callable[[list], dict]
    describe: Callable[[dict], list[str]]
    acceptable: Callable[[dict], bool] = lambda numbers: True


def normalize(student_id) -> str:
    """The identifier as it selects numbers: surrounding blanks dropped, case ignored."""
    return str(student_id or "").strip().casefold()


def _choices(exercise: str, sid: str, j: int, options: list[tuple]) -> list:
    digest = hashlib.sha256(f"trajgen-variant/{exercise}/{sid}/{j}".encode()).digest()
    n = int.from_bytes(digest, "big")
    picked = []
    for opts in options:
        n, r = divmod(n, len(opts))
        picked.append(opts[r])
    return picked


def with_numbers(key: str):
    """The exercise ``key``, which must have by-hand numbers (else a ValueError)."""
    from ..exercises import EXERCISES  # imported here: the exercise modules import this one

    ex = EXERCISES.get(key)
    if ex is None or ex.numbers is None:
        known = sorted(k for k, e in EXERCISES.items() if e.numbers is not None)
        raise ValueError(f"`exercise` must be one of {known}; got {key!r}")
    return ex


def _differs(a, b, rel: float = 1e-2) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape != b.shape or bool(np.any(np.abs(a - b) > rel * (1 + np.abs(b))))


def distinguishes(exercise, n: dict) -> bool:
    """Whether, in every value question of ``exercise``, every named mistake (bar those that
    may coincide) changes an answer, and the versions of different mistakes differ from each
    other."""
    for q in exercise.value_questions:
        right = q.answers(n)[0]
        seen = []
        for m in q.mistakes:
            for wrong in q.answers(n, m):
                changed = [k for k in right if _differs(wrong[k], right[k])]
                if not changed:
                    if m.may_coincide:
                        continue
                    return False
                for other, version in seen:
                    if other is not m and not any(_differs(wrong[k], version[k]) for k in changed):
                        return False
                seen.append((m, wrong))
    return True


def acceptable(exercise: str, numbers: dict) -> bool:
    """Whether ``numbers`` are friendly and tell every named mistake of the exercise apart."""
    ex = with_numbers(exercise)
    return ex.numbers.acceptable(numbers) and distinguishes(ex, numbers)


@cache
def _numbers(exercise: str, sid: str) -> tuple:
    spec = with_numbers(exercise).numbers
    if not sid:
        return tuple(sorted(spec.default.items()))
    for j in range(10_000):
        numbers = spec.build(_choices(exercise, sid, j, spec.choices))
        if acceptable(exercise, numbers):
            return tuple(sorted(numbers.items()))
    raise RuntimeError(f"no acceptable numbers for {exercise} and {sid!r}")  # pragma: no cover


def numbers(exercise: str, student_id="") -> dict:
    """The by-hand numbers of ``exercise`` ("ex1") for ``student_id`` ("" = the lesson's).

    Returns a new dict each call (lists inside are fresh copies).
    """
    return {
        k: list(v) if isinstance(v, list) else v
        for k, v in _numbers(exercise, normalize(student_id))
    }


def describe(exercise: str, n: dict) -> list[str]:
    """The numbers as the notebook prints them, one line per question."""
    return with_numbers(exercise).numbers.describe(n)
