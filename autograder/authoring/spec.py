"""What an exercise asks: questions, points, cases, tolerances and property checks.

Two kinds of question:

- :class:`FunctionQuestion`: the student writes a function. It is called on public cases (the
  same ones the self-check runs), on hidden cases drawn at random per submission, and its results
  are put through property checks (boundary conditions met, no side-slip, path unchanged).
- :class:`ValueQuestion`: the student enters numbers (worked by hand or computed). Each item is
  compared with the reference within its tolerance.

Expected values are computed by the reference implementation in the grader process; the
per-exercise modules in :mod:`autograder.exercises` say how.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..check.compare import Tol, fmt

#: Share of a function question's points for each group of checks (renormalised over the groups
#: a question has).
GROUP_WEIGHTS = {"public": 0.4, "hidden": 0.4, "properties": 0.2}


@dataclass(frozen=True)
class Case:
    """One call of a student's function.

    Parameters
    ----------
    label : str
        Short name shown in reports ("chapter example", "hidden 3").
    args : tuple
        JSON-compatible positional arguments.
    array_args : tuple of int
        Positions passed to the student as float numpy arrays rather than lists.
    meta : dict
        Extra facts the property checks need (not sent to the kernel).
    """

    label: str
    args: tuple
    array_args: tuple[int, ...] = ()
    meta: dict = field(default_factory=dict, compare=False)

    def call_args(self) -> list:
        """The arguments as the student's function receives them."""
        return [
            np.array(a, dtype=float) if i in self.array_args else a for i, a in enumerate(self.args)
        ]

    def call_text(self, name: str) -> str:
        return f"{name}({', '.join(fmt(a, 5) for a in self.args)})"

    def to_json(self) -> dict:
        return {"label": self.label, "args": list(self.args), "array_args": list(self.array_args)}


@dataclass(frozen=True)
class Output:
    """One component of a function's result (``theta`` of ``(theta, V, omega)``)."""

    name: str
    tol: Tol


@dataclass(frozen=True)
class Property:
    """A check on the student's own result that needs no reference value.

    ``check(case, got)`` receives the case and the decoded result and returns
    ``(passed, message)``; the message says what was measured.
    """

    name: str
    check: Callable[[Case, Any], tuple[bool, str]]


@dataclass(frozen=True)
class Mistake:
    """A typical mistake (named in :mod:`autograder.check.misconceptions`) and the result it
    leads to.

    For a function question ``wrong`` takes the case's arguments, like the reference, and returns
    what the reference returns with the mistake made; for a value question it takes the
    exercise's numbers and returns ``{item name: value}``. Several entries with one key are
    versions of one mistake. ``holds(case, got)`` instead tests the student's result, for a
    mistake that leads to no single result (a singular system solved anyway).
    """

    key: str
    wrong: Callable | None = None
    holds: Callable | None = None


@dataclass(frozen=True)
class FunctionQuestion:
    qid: str
    title: str
    points: float
    name: str
    signature: str
    outputs: tuple[Output, ...]
    reference: Callable
    public: tuple[Case, ...]
    hidden: Callable[[np.random.Generator], list[Case]]
    properties: tuple[Property, ...] = ()
    #: Names of earlier answers this function may call, with reference source text (numpy only)
    #: swapped in while it is graded, so that a mistake there is not charged twice.
    isolate: dict = field(default_factory=dict)
    mistakes: tuple[Mistake, ...] = ()
    #: ``picture(case, got, expected)`` -> a feedback picture
    #: (:mod:`autograder.reporting.feedback_plot`).
    picture: Callable | None = None
    kind: str = "function"

    def expected(self, case: Case) -> list:
        """Reference result, one entry per output."""
        value = self.reference(*case.call_args())
        values = [value] if len(self.outputs) == 1 else list(value)
        return [np.asarray(v, dtype=float) if np.ndim(v) else float(v) for v in values]

    @property
    def names(self) -> list[str]:
        return [self.name]


@dataclass(frozen=True)
class Item:
    """One entered value of a :class:`ValueQuestion`.

    ``elementwise`` gives partial credit per entry (``labels`` names them); otherwise the value is
    one case. ``expected(numbers)`` gets the exercise's numbers (:mod:`autograder.check.variants`).
    """

    name: str
    description: str
    expected: Callable[[dict], Any]
    tol: Tol
    elementwise: bool = False
    labels: tuple[str, ...] = ()

    def expected_value(self, numbers: dict):
        v = self.expected(numbers)
        return np.asarray(v, dtype=float) if np.ndim(v) else float(v)


@dataclass(frozen=True)
class ValueQuestion:
    qid: str
    title: str
    points: float
    items: tuple[Item, ...]
    mistakes: tuple[Mistake, ...] = ()
    #: ``picture(numbers, values)`` -> a feedback picture that does not reveal the answers.
    picture: Callable | None = None
    kind: str = "value"

    @property
    def names(self) -> list[str]:
        return [it.name for it in self.items]


Question = FunctionQuestion | ValueQuestion


@dataclass(frozen=True)
class Exercise:
    key: str
    title: str
    filename: str
    questions: tuple[Question, ...]

    @property
    def max_score(self) -> float:
        return float(sum(q.points for q in self.questions))

    def question(self, qid: str) -> Question:
        for q in self.questions:
            if q.qid == qid:
                return q
        raise KeyError(qid)


def rounded(value, digits: int = 12):
    """``value`` rounded to ``digits`` significant digits (stable data files across BLAS builds)."""
    arr = np.asarray(value, dtype=float)
    out = np.array([float(f"{x:.{digits}g}") + 0.0 for x in arr.ravel()]).reshape(arr.shape)
    return out if arr.ndim else float(out)
