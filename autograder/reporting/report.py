"""Grading results as a terminal report and as Gradescope's ``results.json``.

The terminal report is for whoever runs the grader: every question with its points, then for
each question short of full marks the failing cases (case, got, expected, tolerance, then any
traceback), then problems with the notebook's own cells.

The Gradescope form has one test per group of checks of each question. Public cases are visible
at once; hidden cases and the properties measured on them become visible when grades are
published; entered values are shown as right or wrong without the expected numbers.
"""

from __future__ import annotations

from ..check.compare import outcome_lines
from ..check.misconceptions import lines as mistake_lines
from ..running.causes import VECTORISE
from ..running.grade import GradeResult, Group, QuestionResult
from .feedback_plot import html_with_image

GROUP_NAMES = {
    "public": "public cases",
    "hidden": "hidden cases",
    "properties": "property checks",
    "answers": "answers",
}
#: Failing cases shown per group (the rest are counted).
SHOWN = {"public": 10, "answers": 10, "hidden": 3, "properties": 3}


def limit_sentence(lim: dict, grading: str = "grading") -> str:
    """What a recorded limit says: where it was hit, the limit, and what was measured then
    ("cell 6 hit the disk limit (50 MB written): 80 MB written")."""
    where = f"cell {lim['cell']}" if lim.get("cell") else grading
    detail = f": {lim['detail']}" if lim.get("detail") else ""
    return f"{where} hit {lim.get('text', lim['limit'])}{detail}"


def _pts(x: float) -> str:
    return f"{x:.2f}"


def _group_lines(g: Group, *, reveal: bool = True, indent: str = "  ") -> list[str]:
    word = "right" if g.kind == "answers" else "pass"
    lines = [f"{indent}{GROUP_NAMES[g.kind]}: {g.passed} of {len(g.cases)} {word}"]
    failing = [(label, o) for label, o in g.cases if not o.passed]
    not_done = [o for _, o in failing if o.status == "not_implemented"]
    if failing and len(not_done) == len(failing):
        lines.append(f"{indent}  (not done yet: NotImplementedError)")
        return lines
    before = None
    for label, o in failing[: SHOWN[g.kind]]:
        same = (o.got, o.problem, o.traceback, o.mistakes, o.status)
        if same == before and o.status in ("error", "timeout", "missing"):
            lines.append(f"{indent}  FAIL {label}: the same as above")
            continue
        before = same
        lines += outcome_lines(label, o, indent + "  ", reveal=reveal)
    if len(failing) > SHOWN[g.kind]:
        lines.append(f"{indent}  ... and {len(failing) - SHOWN[g.kind]} more failing")
    return lines


def _group_mistakes(g: Group) -> list[str]:
    """Keys of the named mistakes among a group's failing cases, most frequent first."""
    counts: dict[str, int] = {}
    for _, o in g.cases:
        for k in o.mistakes if not o.passed else ():
            counts[k] = counts.get(k, 0) + 1
    return sorted(counts, key=lambda k: -counts[k])


def cause_lines(q: QuestionResult, indent: str = "  ") -> list[str]:
    """The question's real cause (:attr:`QuestionResult.cause`): ``Cause: ...`` and its
    explanation."""
    return [f"{indent}{'Cause: ' if i == 0 else '  '}{ln}" for i, ln in enumerate(q.cause)]


def question_lines(q: QuestionResult, *, reveal: bool = True) -> list[str]:
    lines = [f"{q.qid} {q.title}: {_pts(q.score)} / {q.points:g}"]
    lines += cause_lines(q)
    if q.void and not q.summary.endswith(q.void):
        lines.append(f"  scored 0: {q.void}")
    lines += mistake_lines(q.mistakes)
    if q.flag:
        lines.append(f"  FLAG: {q.flag}")
    if q.picture:
        lines.append(f"  Picture: {q.picture}")
    if q.summary:
        lines.append(f"  {q.summary}")
        if not q.groups or all(
            o.status in ("not_implemented", "missing") for g in q.groups for _, o in g.cases
        ):
            return lines
    for g in q.groups:
        lines += _group_lines(g, reveal=reveal)
    return lines


def notebook_lines(result: GradeResult) -> list[str]:
    lines = []
    for c in result.cells:
        lines.append(f"  cell {c.cell} (`{c.first_line}`) {c.error}")
        for extra in (c.where, c.known, c.note):
            if extra:
                lines.append(f"      {extra}")
        if c.traceback:
            lines += ["      " + ln for ln in c.traceback.rstrip().splitlines()[-12:]]
    if result.unfinished:
        n = len(result.unfinished)
        cells = ", ".join(str(c) for c in result.unfinished)
        lines.append(
            f"  {'cells' if n > 1 else 'cell'} {cells} still raise{'' if n > 1 else 's'} "
            "NotImplementedError (unfinished answers)"
        )
    return lines


def sandbox_lines(result: GradeResult) -> list[str]:
    """Uses of the reference or the grader, tampering, and the limits the notebook hit."""
    lines = []
    for f in result.findings:
        serves = (
            f"question {', '.join(f['questions'])}"
            if f["questions"]
            else "not tied to one question"
        )
        lines.append(f"FLAG: {f['text']} ({serves})")
    lines += [f"FLAG: {t}" for t in result.integrity]
    for lim in result.limits:
        lines.append(f"LIMIT: {limit_sentence(lim)}")
        if lim.get("where"):
            lines.append(f"  {lim['where']}: {VECTORISE}")
    return lines


def terminal(result: GradeResult) -> str:
    """The full report as text."""
    out = [f"{result.title}", f"File: {result.path}"]
    how = f"Graded as {result.exercise} ({result.identified_by})"
    if result.seed is not None:
        how += f"; hidden cases seeded {result.seed:#018x}"
    out.append(how)
    if result.numbers:
        who = repr(result.student_id) if result.student_id else "none (the lesson's numbers)"
        out.append(f"Student id: {who}")
    for note in result.notes:
        out.append(f"Note: {note}")
    out += sandbox_lines(result)
    for flag in result.flags:
        out.append(f"FLAG: {flag}")
    for problem in result.problems:
        out.append(f"NOT GRADED: {problem}")
    out.append("")
    width = 58
    for q in result.questions:
        name = f"{q.qid}  {q.title} "
        out.append(f"  {name.ljust(width, '.')} {_pts(q.score):>6} / {q.points:<3g} {q.status}")
    out.append(f"  {'Total'.ljust(width)} {_pts(result.score):>6} / {result.max_score:g}")
    detail = [q for q in result.questions if q.score < q.points - 1e-9 and not result.problems]
    for q in detail:
        out.append("")
        out += question_lines(q)
    nb = notebook_lines(result)
    if nb:
        out += ["", "Notebook cells", *nb]
    return "\n".join(out) + "\n"


def gradescope(result: GradeResult) -> dict:
    """Gradescope's ``results.json`` for ``result``."""
    tests = []
    for q in result.questions:
        if not q.groups or q.void:
            tests.append(
                {
                    "name": f"{q.qid} {q.title}",
                    "number": q.qid,
                    "score": 0.0,
                    "max_score": float(q.points),
                    "status": "failed",
                    "output": "\n".join(
                        t
                        for t in (
                            *cause_lines(q, ""),
                            q.summary,
                            q.void and f"scored 0: {q.void}",
                        )
                        if t
                    ),
                    "visibility": "visible",
                }
            )
            continue
        total = sum(g.weight for g in q.groups)
        for k, g in enumerate(q.groups, start=1):
            max_score = round(q.points * g.weight / total, 4)
            score = round(max_score * g.fraction, 4)
            text = _group_lines(g, reveal=g.kind != "answers", indent="")
            text[:0] = mistake_lines(_group_mistakes(g), indent="")
            if q.flag and g.kind == "answers":
                text.insert(0, f"FLAG: {q.flag}")
            if q.summary and k == 1:
                text.insert(0, q.summary)
            if k == 1:
                text[:0] = cause_lines(q, "")
            test = {
                "name": f"{q.qid} {q.title}: {GROUP_NAMES[g.kind]}",
                "number": f"{q.qid}.{k}",
                "score": score,
                "max_score": max_score,
                "status": "passed" if g.passed == len(g.cases) else "failed",
                "output": "\n".join(text),
                "visibility": g.visibility,
            }
            if q.picture and g.kind == q.figure_group:
                test["output"] = html_with_image(test["output"], q.picture, q.figure.title)
                test["output_format"] = "html"
            tests.append(test)
    summary = [f"{result.title}: {_pts(sum(t['score'] for t in tests))} / {result.max_score:g}"]
    summary += [f"NOT GRADED: {p}" for p in result.problems]
    summary += [f"Note: {n}" for n in result.notes]
    summary += sandbox_lines(result)
    summary += [f"FLAG: {f}" for f in result.flags]
    nb = notebook_lines(result)
    if nb:
        summary += ["", "Notebook cells", *nb]
    return {
        "score": round(sum(t["score"] for t in tests), 4),
        "execution_time": round(result.seconds, 2),
        "output": "\n".join(summary),
        "visibility": "visible",
        "stdout_visibility": "hidden",
        "tests": tests,
        "extra_data": {
            "exercise": result.exercise,
            "max_score": result.max_score,
            "seed": result.seed,
            "identified_by": result.identified_by,
            "limits": result.limits,
            "forbidden_imports": result.findings,
            "integrity": result.integrity,
            "student_id": result.student_id,
            "numbers": result.numbers,
            "flags": result.flags,
            "flagged_ids": [q.flag_id for q in result.questions if q.flag],
            "mistakes": {q.qid: q.mistakes for q in result.questions if q.mistakes},
            "causes": {q.qid: q.cause for q in result.questions if q.cause},
            "pictures": {q.qid: q.picture for q in result.questions if q.picture},
        },
    }


def not_graded(reason: str) -> dict:
    """``results.json`` when the grader could not grade at all."""
    return {
        "score": 0.0,
        "output": f"NOT GRADED: {reason}",
        "visibility": "visible",
        "stdout_visibility": "hidden",
        "tests": [],
    }
