"""Self-check for students: ``check("1.2", cubic_coeffs)`` in a notebook cell.

Runs the question's *public* cases in the student's own kernel and prints readable feedback:
the case, what was got, what was expected and the tolerance, and the named mistake a wrong
value fits (:mod:`autograder.check.misconceptions`). It never raises, so an unfinished
notebook still runs from top to bottom. Answers entered as numbers are only said to be right
or not (the expected numbers are not printed).

The by-hand numbers are the student's own: ``your_numbers("ex1", STUDENT_ID)`` prints them, and
``check`` reads ``STUDENT_ID`` from the notebook that calls it (:mod:`.variants`).

This package runs in the student's kernel, where the reference implementation cannot be
imported: the public cases' expected values (and the results of the named mistakes on them) come
from ``autograder/data/public_cases.json``, which ``python -m autograder generate`` writes from
the reference; the answers of the by-hand questions, right and mistaken, come from the
exercise's own numpy computation (its module in :mod:`autograder.exercises`). Calls and
comparisons use the same code as the grader (:mod:`.kernel_side`, :mod:`.compare`).
"""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

from . import kernel_side, misconceptions, variants
from .compare import (
    Outcome,
    Tol,
    call_outcome,
    compare_item,
    compare_outputs,
    decode,
    outcome_lines,
)

__all__ = ["check", "evaluate", "your_numbers"]

DATA = Path(__file__).resolve().parents[1] / "data" / "public_cases.json"


@cache
def public_cases() -> dict:
    """The public cases of every question, keyed by question id ("1.2")."""
    return json.loads(DATA.read_text(encoding="utf-8"))["questions"]


@dataclass
class SelfCheck:
    """What a self-check found: ``status`` is pass, fail, not_done or misuse."""

    qid: str
    status: str
    message: str
    outcomes: list[tuple[str, Outcome]] = field(default_factory=list)
    #: Named mistakes the wrong values fit, and a warning about someone else's numbers.
    mistakes: list[str] = field(default_factory=list)
    flag: str = ""


def your_numbers(exercise: str, student_id="") -> dict:
    """Print and return the numbers of the by-hand questions for ``student_id``.

    ``""`` (self-study) gives the lesson's own numbers. The same identifier always gives the
    same numbers, here and in the grader.
    """
    n = variants.numbers(exercise, student_id)
    who = (
        f"STUDENT_ID {student_id!r}"
        if variants.normalize(student_id)
        else "no STUDENT_ID: the lesson's own numbers"
    )
    print(f"Your numbers for exercise {variants.with_numbers(exercise).number} ({who}):")
    for line in variants.describe(exercise, n):
        print("  " + line)
    return n


def _function_outcomes(spec, fn) -> list[tuple[str, Outcome]]:
    tols = [Tol.from_json(o["tol"]) for o in spec["outputs"]]
    names = [o["name"] for o in spec["outputs"]]
    results = []
    namespace = getattr(fn, "__globals__", {})
    calls = kernel_side.run_cases(fn, spec["cases"], namespace, spec.get("isolate"))
    for case, call in zip(spec["cases"], calls):
        label = f"{case['label']}: {case['call']}"
        outcome = call_outcome(call)
        if outcome is None:
            # Through JSON and back, exactly as a graded answer travels.
            got = decode(json.loads(kernel_side.dumps(call["value"])))
            expected = [decode(e) for e in case["expected"]]
            outcome = compare_outputs(got, expected, names, tols)
            if not outcome.passed and (len(names) == 1 or isinstance(got, list)):
                wrongs = {
                    k: [[decode(c) for c in v] for v in versions]
                    for k, versions in case.get("mistakes", {}).items()
                }
                parts = [got] if len(names) == 1 else got
                if len(parts) == len(names):
                    outcome.mistakes = tuple(misconceptions.diagnose(parts, expected, wrongs, tols))
        outcome.why = case.get("why", "")
        results.append((label, outcome))
    return results


def _value_outcomes(spec, qid, answers, student_id):
    q = variants.with_numbers(spec["exercise"]).question(qid)
    n = variants.numbers(spec["exercise"], student_id)
    right = q.right(n)
    outcomes, got, tols = [], {}, {}
    for item, answer in zip(spec["items"], answers):
        name = item["name"]
        got[name] = decode(json.loads(kernel_side.dumps(kernel_side.encode(answer))))
        tols[name] = Tol.from_json(item["tol"])
        outcomes += compare_item(
            got[name],
            right[name],
            tols[name],
            elementwise=item["elementwise"],
            labels=item["labels"],
            name=name,
            reveal=False,
        )
    by_item = misconceptions.diagnose_items(got, right, q.mistaken(n), tols)
    for label, o in outcomes:
        key = by_item.get(label.split("[")[0].split(" ")[0])
        if key and not o.passed:
            o.mistakes = (key,)
    keys = misconceptions.summarise([[k] for k in by_item.values() if k])
    flag = ""
    wrong = [k for k, v in got.items() if not misconceptions.close(v, right[k], tols[k])]
    if wrong and variants.normalize(student_id):
        lesson = q.right(variants.numbers(spec["exercise"], ""))
        if all(misconceptions.close(got[k], lesson[k], tols[k]) for k in wrong):
            flag = (
                f"{', '.join(wrong)} fit the lesson's default numbers, not those of your "
                f"STUDENT_ID {student_id!r}: use the numbers printed at the top of the notebook."
            )
    return outcomes, keys, flag


def evaluate(qid: str, *answers, student_id="") -> SelfCheck:
    """Run the public cases of question ``qid`` on ``answers`` (a function, or entered values).

    ``student_id`` selects the numbers of a by-hand question (``check`` passes the notebook's
    ``STUDENT_ID``).
    """
    cases = public_cases()
    if qid not in cases:
        known = ", ".join(sorted(cases))
        return SelfCheck(qid, "misuse", f"check: there is no question {qid!r}; known: {known}")
    spec = cases[qid]
    if spec["kind"] == "function":
        title = f"Question {qid} ({spec['name']})"
        if len(answers) != 1 or not callable(answers[0]):
            return SelfCheck(
                qid,
                "misuse",
                f"{title}: pass the function itself, e.g. check({qid!r}, {spec['name']})",
            )
        outcomes = _function_outcomes(spec, answers[0])
        if outcomes and all(o.status == "not_implemented" for _, o in outcomes):
            return SelfCheck(
                qid,
                "not_done",
                (
                    f"{title}: not done yet - it still raises NotImplementedError. Replace the "
                    "`raise NotImplementedError(...)` line with your code, run that cell, then run "
                    "this one again."
                ),
                outcomes,
            )
    else:
        names = [it["name"] for it in spec["items"]]
        title = f"Question {qid} ({', '.join(names)})"
        if len(answers) != len(names):
            return SelfCheck(
                qid,
                "misuse",
                f"{title}: pass {len(names)} values, e.g. check({qid!r}, {', '.join(names)})",
            )
        missing = [n for n, a in zip(names, answers) if a is None or a is Ellipsis]
        if missing:
            return SelfCheck(
                qid,
                "not_done",
                (
                    f"{title}: not done yet - {', '.join(missing)} still None. Enter your answer, "
                    "delete the `raise NotImplementedError(...)` line, run that cell, then "
                    "this one."
                ),
            )
        outcomes, keys, flag = _value_outcomes(spec, qid, answers, student_id)
    passed = sum(o.passed for _, o in outcomes)
    if passed == len(outcomes):
        what = "public cases pass" if spec["kind"] == "function" else "answers are right"
        return SelfCheck(
            qid,
            "pass",
            f"{title}: all {len(outcomes)} {what}. "
            + (
                "Hidden cases and property checks run when the notebook is graded."
                if spec["kind"] == "function"
                else ""
            ),
            outcomes,
        )
    what = "public cases pass" if spec["kind"] == "function" else "answers are right"
    if spec["kind"] == "function":
        keys = misconceptions.summarise([list(o.mistakes) for _, o in outcomes])
        flag = ""
    return SelfCheck(
        qid, "fail", f"{title}: {passed} of {len(outcomes)} {what}.", outcomes, keys, flag
    )


def check(qid: str, *answers) -> None:
    """Print the self-check of question ``qid``; never raises.

    The numbers of a by-hand question are those of ``STUDENT_ID`` in the calling notebook.
    """
    try:
        student_id = sys._getframe(1).f_globals.get(variants.NAME, "")
        result = evaluate(
            qid, *answers, student_id=student_id if isinstance(student_id, str) else ""
        )
    except Exception as exc:  # the self-check must not stop "run all"
        print(f"check({qid!r}): could not run ({type(exc).__name__}: {exc})")
        return
    print(result.message)
    if result.status == "fail":
        for line in misconceptions.lines(result.mistakes, indent=""):
            print(line)
        if result.flag:
            print(f"Note: {result.flag}")
        for label, o in result.outcomes:
            if not o.passed:
                print("\n".join(outcome_lines(label, o)))
