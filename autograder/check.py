"""Self-check for students: ``check("1.2", cubic_coeffs)`` in a notebook cell.

Runs the question's *public* cases in the student's own kernel and prints readable feedback:
the case, what was got, what was expected and the tolerance. It never raises, so an unfinished
notebook still runs from top to bottom. Answers entered as numbers are only said to be right or
not (the expected numbers are not printed).

This module must not import the reference implementation: expected values come from
``autograder/data/public_cases.json``, which ``python -m autograder generate`` writes from the
reference. Calls and comparisons use the same code as the grader
(:mod:`autograder.kernel_side`, :mod:`autograder.compare`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

from . import kernel_side
from .compare import (
    Outcome,
    Tol,
    call_outcome,
    compare_item,
    compare_outputs,
    decode,
    outcome_lines,
)

DATA = Path(__file__).parent / "data" / "public_cases.json"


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
        results.append((label, outcome))
    return results


def evaluate(qid: str, *answers) -> SelfCheck:
    """Run the public cases of question ``qid`` on ``answers`` (a function, or entered values)."""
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
        outcomes = []
        for item, answer in zip(spec["items"], answers):
            got = decode(json.loads(kernel_side.dumps(kernel_side.encode(answer))))
            outcomes += compare_item(
                got,
                decode(item["expected"]),
                Tol.from_json(item["tol"]),
                elementwise=item["elementwise"],
                labels=item["labels"],
                name=item["name"],
                reveal=False,
            )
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
    return SelfCheck(qid, "fail", f"{title}: {passed} of {len(outcomes)} {what}.", outcomes)


def check(qid: str, *answers) -> None:
    """Print the self-check of question ``qid``; never raises."""
    try:
        result = evaluate(qid, *answers)
    except Exception as exc:  # the self-check must not stop "run all"
        print(f"check({qid!r}): could not run ({type(exc).__name__}: {exc})")
        return
    print(result.message)
    if result.status == "fail":
        for label, o in result.outcomes:
            if not o.passed:
                print("\n".join(outcome_lines(label, o)))
