"""What an exercise asks: questions, points, cases, tolerances and property checks.

Two kinds of question:

- :class:`FunctionQuestion`: the student writes a function. It is called on public cases (the
  same ones the self-check runs), on hidden cases drawn at random per submission, and its results
  are put through property checks (boundary conditions met, no side-slip, path unchanged).
- :class:`ValueQuestion`: the student enters numbers (worked by hand or computed). Each item is
  compared with the reference within its tolerance.

The expected values of a function question come from the reference implementation, in the
grader process only; those of a value question, and the answers the named mistakes lead to, from
the exercise's own numpy computation, which the student's kernel runs too (see
``autograder/README.md``). The exercise modules (:mod:`autograder.exercises`) are imported in the
kernel as well, so they reach the reference only through :func:`reference`.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..check.compare import Tol, is_verdict, literal
from ..check.misconceptions import Mistake
from ..check.variants import Numbers
from .rational import nearest_float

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
    why : str
        Why the case is there, in a few words ("motion along +x: ydot = 0"), shown with a
        failing case; empty for plain random draws.
    """

    label: str
    args: tuple
    array_args: tuple[int, ...] = ()
    meta: dict = field(default_factory=dict, compare=False)
    why: str = field(default="", compare=False)

    def call_args(self) -> list:
        """The arguments as the student's function receives them."""
        return [
            np.array(a, dtype=float) if i in self.array_args else a for i, a in enumerate(self.args)
        ]

    def call_text(self, name: str) -> str:
        """The call as Python text that reproduces it exactly
        (:func:`~autograder.check.compare.literal`)."""
        return f"{name}({', '.join(literal(a) for a in self.call_args())})"

    def to_json(self) -> dict:
        out = {"label": self.label, "args": list(self.args), "array_args": list(self.array_args)}
        return out | ({"why": self.why} if self.why else {})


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


def reference(name: str) -> Callable:
    """The reference implementation's function ``name`` (``"cubic_coeffs"``,
    ``"polynomial.derivative_row"``), imported when it is first called.

    Exercise modules are imported in the student's kernel too, where the reference cannot be
    imported; what they take from it through here runs only in the grader.
    """
    module, _, attr = f"trajgen.{name}".rpartition(".")

    def call(*args, **kwargs):
        return getattr(importlib.import_module(module), attr)(*args, **kwargs)

    call.__name__ = call.__qualname__ = attr
    return call


def _values(value, n_outputs: int, convert=None) -> list:
    values = [value] if n_outputs == 1 else list(value)
    return [_value(v, convert) for v in values]


def _value(v, convert=None):
    """A float, a float array, or a yes/no verdict (a bool, kept as such); ``convert`` turns an
    exact answer into doubles."""
    if is_verdict(v):
        return bool(v)
    if convert is not None:
        v = convert(v)
    return np.asarray(v, dtype=float) if np.ndim(v) else float(v)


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
    #: The named mistakes whose results ``wrong`` computes, in the order reports name them.
    mistakes: tuple[Mistake, ...] = ()
    #: ``wrong(mistake, *args)`` -> the results (one or more versions) the mistake leads to on a
    #: case, or ``[]`` when it leads to no single result.
    wrong: Callable[..., list] | None = None
    #: Mistake -> ``holds(case, got)``, for a mistake recognised in the student's result rather
    #: than computed (a singular system solved anyway).
    holds: dict = field(default_factory=dict)
    #: ``picture(case, got, expected)`` -> a feedback picture
    #: (:mod:`autograder.reporting.feedback_plot`).
    picture: Callable | None = None
    #: The reference in exact rational arithmetic (:mod:`autograder.authoring.rational`), for a
    #: function whose answers are rational: the public data then stores the same doubles on
    #: every machine.
    exact: Callable | None = None
    #: Its answer cell and each call may take this many times the usual time limits (a question
    #: that asks for dense sampling); the question's text then says what size and speed fit.
    time_factor: float = 1.0
    kind: str = "function"

    def expected(self, case: Case, *, exact: bool = False) -> list:
        """Reference result, one entry per output; ``exact``: the nearest doubles of the exact
        answer, where the question has an exact reference."""
        if exact and self.exact is not None:
            return _values(self.exact(*case.args), len(self.outputs), nearest_float)
        return _values(self.reference(*case.call_args()), len(self.outputs))

    def wrongs(self, case: Case) -> dict[str, list]:
        """Mistake key -> the results its versions lead to on ``case`` (as :meth:`expected`
        gives the reference's). A mistake whose own computation fails is left out."""
        out: dict = {}
        for m in self.mistakes if self.wrong is not None else ():
            try:
                with np.errstate(all="ignore"):
                    versions = self.wrong(m, *case.call_args())
            except Exception:  # the mistake makes the computation itself fail: nothing to match
                continue
            if versions:
                out[m.key] = [_values(v, len(self.outputs)) for v in versions]
        return out

    @property
    def names(self) -> list[str]:
        return [self.name]


@dataclass(frozen=True)
class Item:
    """One entered value of a :class:`ValueQuestion`.

    ``elementwise`` gives partial credit per entry (``labels`` names them); otherwise the value is
    one case.
    """

    name: str
    description: str
    tol: Tol
    elementwise: bool = False
    labels: tuple[str, ...] = ()


@dataclass(frozen=True)
class ValueQuestion:
    """Numbers the student enters, for the exercise's numbers (:class:`Numbers`).

    ``answers(numbers, mistake=None)`` is the exercise's numpy computation: a list of
    ``{item name: value}``, the right answers when ``mistake`` is None, else the versions the
    mistake leads to. The grader and the self-check both use it; ``reference(numbers)`` gives
    the right answers from the reference implementation, for the tests that check the two agree.
    """

    qid: str
    title: str
    points: float
    items: tuple[Item, ...]
    answers: Callable[..., list[dict]]
    mistakes: tuple[Mistake, ...] = ()
    reference: Callable[[dict], dict] | None = None
    #: ``picture(numbers, values)`` -> a feedback picture that does not reveal the answers.
    picture: Callable | None = None
    #: Its answer cell may take this many times the usual time limit (see
    #: :attr:`FunctionQuestion.time_factor`).
    time_factor: float = 1.0
    kind: str = "value"

    @property
    def names(self) -> list[str]:
        return [it.name for it in self.items]

    def right(self, numbers: dict) -> dict:
        """The right answers for ``numbers``: ``{item name: float or ndarray}``."""
        (value,) = self.answers(numbers)
        return {it.name: _values(value[it.name], 1)[0] for it in self.items}

    def mistaken(self, numbers: dict) -> dict[str, list[dict]]:
        """Mistake key -> the versions ``{item name: value}`` it leads to for ``numbers``."""
        return {m.key: self.answers(numbers, m) for m in self.mistakes}


Question = FunctionQuestion | ValueQuestion


@dataclass(frozen=True)
class Exercise:
    """One exercise: its key (the notebook's ``trajgen.exercise``), its solution notebook's file
    name, its questions, and the per-student numbers of its value questions (None when it has
    none)."""

    key: str
    title: str
    filename: str
    questions: tuple[Question, ...]
    numbers: Numbers | None = None

    @property
    def max_score(self) -> float:
        return float(sum(q.points for q in self.questions))

    @property
    def number(self) -> str:
        """The exercise's number, as its question ids begin ("1" for 1.1, 1.2, ...)."""
        return self.questions[0].qid.split(".")[0]

    @property
    def value_questions(self) -> list[ValueQuestion]:
        return [q for q in self.questions if isinstance(q, ValueQuestion)]

    def mistakes(self) -> list[Mistake]:
        """Every named mistake its questions recognise, each once, in order."""
        out: list[Mistake] = []
        for q in self.questions:
            for m in (*q.mistakes, *getattr(q, "holds", {})):
                if m not in out:
                    out.append(m)
        return out

    def question(self, qid: str) -> Question:
        for q in self.questions:
            if q.qid == qid:
                return q
        raise KeyError(qid)


def rounded(value, digits: int = 12, zero: float = 0.0, *, angle: bool = False):
    """``value`` rounded to ``digits`` significant digits, with magnitudes below ``zero`` as 0; a
    yes/no verdict stays as it is. ``angle``: a heading within rounding of -pi is written as pi.

    What a floating-point computation leaves in the last bits differs between CPUs and library
    builds; rounding it away makes a data file the same everywhere (and ``-0.0`` becomes 0).
    A robot moving left has heading pi or -pi by the sign of a residue in its y velocity.
    """
    if is_verdict(value):
        return bool(value)
    arr = np.asarray(value, dtype=float)
    if angle:
        arr = np.where(arr <= -np.pi + 1e-9, arr + 2 * np.pi, arr)
    out = np.array(
        [0.0 if abs(x) < zero else float(f"{x:.{digits}g}") + 0.0 for x in arr.ravel()]
    ).reshape(arr.shape)
    return out if arr.ndim else float(out)
