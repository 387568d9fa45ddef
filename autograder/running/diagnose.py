"""Naming the mistakes of a graded question, flagging answers that fit someone else's numbers,
and choosing its feedback picture.

The matching itself is :mod:`autograder.check.misconceptions`, shared with the self-check; the
answers a mistake leads to come from the question (:meth:`FunctionQuestion.wrongs
<autograder.authoring.spec.FunctionQuestion.wrongs>`, :meth:`ValueQuestion.mistaken
<autograder.authoring.spec.ValueQuestion.mistaken>`).
"""

from __future__ import annotations

import numpy as np

from ..check import variants
from ..check.misconceptions import close, diagnose, diagnose_items, summarise


def diagnose_function(q, case, got, expected) -> list[str]:
    """Mistakes explaining the student's wrong result ``got`` of function question ``q``."""
    n = len(q.outputs)
    if n > 1 and (not isinstance(got, list) or len(got) != n):
        return []
    parts = [got] if n == 1 else got
    keys = diagnose(parts, expected, q.wrongs(case), [o.tol for o in q.outputs])
    for m, holds in q.holds.items():
        if not keys:
            try:
                if holds(case, got):
                    keys.append(m.key)
            except Exception:  # a test on a hostile result must not stop grading
                pass
    return keys


def _safe_picture(make, *args):
    try:
        return make(*args)
    except Exception:  # a picture is a courtesy: a hostile answer must not stop grading
        return None


def annotate_function(q, cases, gots, outcomes, res, no_result) -> None:
    """Name the mistakes of a function question's failing cases and choose its picture.

    Sets ``Outcome.mistakes`` per case, ``res.mistakes`` (most frequent first) and, when the
    question draws pictures, ``res.figure`` from the first failing public case (the one with
    the most input points), else the first failing hidden one.
    """
    per_case, candidates = [], []
    n_public = len(q.public)
    for i, (case, got, (_, o)) in enumerate(zip(cases, gots, outcomes)):
        if o.passed or got is no_result:
            continue
        try:
            expected = q.expected(case)
        except Exception:  # pragma: no cover - the reference answers every case
            continue
        keys = diagnose_function(q, case, got, expected)
        o.mistakes = tuple(keys)
        per_case.append(keys)
        candidates.append((i >= n_public, -np.size(case.args[0]), i, case, got, expected))
    res.mistakes = summarise(per_case)
    if q.picture is None:
        return
    for hidden, _, _, case, got, expected in sorted(candidates, key=lambda c: c[:3]):
        picture = _safe_picture(q.picture, case, got, expected)
        if picture is not None:
            res.figure, res.figure_group = picture, "hidden" if hidden else "public"
            return


def annotate_values(q, ctx, got: dict, cases, res) -> None:
    """Name the mistakes of a value question's wrong answers, flag answers that fit another
    identifier's numbers (``res.flag``, ``res.flag_id``) and build its picture."""
    expected = q.right(ctx.numbers)
    tols = {it.name: it.tol for it in q.items}
    answered = {n: v for n, v in got.items() if v is not None and n in tols}
    by_item = diagnose_items(answered, expected, q.mistaken(ctx.numbers), tols)
    for label, o in cases:
        key = by_item.get(label.split("[")[0].split(" ")[0])
        if not o.passed and key:
            o.mistakes = (key,)
    res.mistakes = summarise([[k] for k in by_item.values() if k])
    wrong = [n for n, v in answered.items() if not close(v, expected[n], tols[n])]
    for description, other in ctx.others if wrong else ():
        fit = q.right(variants.numbers(ctx.exercise, other))
        if all(close(answered[n], fit[n], tols[n]) for n in wrong):
            mine = f"{variants.NAME} {ctx.student_id!r}" if ctx.student_id else "this notebook"
            res.flag = (
                f"{q.qid}: the answers {', '.join(wrong)} fit {description}, not those of "
                f"{mine}: they are graded as wrong. Use the numbers the notebook prints for "
                f"your {variants.NAME}."
            )
            res.flag_id = other
            break
    if q.picture is not None and answered and not all(o.passed for _, o in cases):
        res.figure = _safe_picture(q.picture, ctx.numbers, answered)
        res.figure_group = "answers" if res.figure is not None else ""
