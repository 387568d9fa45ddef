"""Which student a submission is graded for: the identifier its source assigns (never what the
running kernel says), its numbers, and the other identifiers whose numbers its answers are
checked against."""

from __future__ import annotations

import ast
from dataclasses import dataclass, field
from pathlib import Path

from ..check.variants import NAME, normalize, numbers


@dataclass
class IdReading:
    """The identifier a notebook's source assigns, and what else it assigns later.

    ``student_id`` comes from the first ``STUDENT_ID = "..."`` in the code cells (normally the
    first code cell). ``others`` lists later assignments of a different identifier, as
    ``(cell number, identifier)``; ``problems`` says what was odd.
    """

    student_id: str = ""
    cell: int | None = None
    others: list[tuple[int, str]] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)


def _assignments(source: str):
    code = "\n".join("" if ln.lstrip().startswith(("%", "!")) else ln for ln in source.split("\n"))
    try:
        tree = ast.parse(code)
    except SyntaxError:
        return
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign):
            targets, value = node.targets, node.value
        elif isinstance(node, ast.AnnAssign | ast.AugAssign) and node.value is not None:
            targets, value = [node.target], node.value
        else:
            continue
        if any(isinstance(t, ast.Name) and t.id == NAME for t in targets):
            try:
                literal = ast.literal_eval(value)
            except ValueError:
                literal = None
            yield literal if isinstance(literal, str) else None


def read_student_id(cells: list[tuple[int, str]]) -> IdReading:
    """Find ``STUDENT_ID`` in ``(cell number, source)`` pairs, statically.

    The grader reads the identifier from the source so that code cannot change it while the
    notebook runs; a second assignment of another identifier is reported, and answers that fit
    that identifier's numbers are flagged.
    """
    out = IdReading()
    for number, source in cells:
        for value in _assignments(source):
            if out.cell is None:
                out.cell = number
                if value is None:
                    out.problems.append(
                        f"{NAME} in cell {number} is not a plain string, so it cannot be read "
                        "without running the notebook: graded with the lesson's default numbers"
                    )
                else:
                    out.student_id = value
                continue
            if value is None or normalize(value) != normalize(out.student_id):
                shown = "something that is not a plain string" if value is None else repr(value)
                out.problems.append(
                    f"{NAME} is set again in cell {number} (to {shown}); grading uses "
                    f"{out.student_id!r} from cell {out.cell}"
                )
                if value is not None:
                    out.others.append((number, value))
    return out


# --- What a grading needs: the numbers, and whose other numbers answers may fit -------------


@dataclass
class Context:
    """The identifier a submission is graded with, its numbers, and other identifiers whose
    numbers its answers are checked against (``(description, identifier)``)."""

    exercise: str
    student_id: str
    numbers: dict
    others: list[tuple[str, str]] = field(default_factory=list)
    flags: list[str] = field(default_factory=list)


def read_roster(path) -> list[str]:
    """Identifiers in a roster file: one per line; blank lines and ``#`` comments ignored."""
    lines = Path(path).read_text(encoding="utf-8").splitlines()
    return [ln.split("#", 1)[0].strip() for ln in lines if ln.split("#", 1)[0].strip()]


def context(exercise, cells: list[tuple[int, str]], roster=None) -> Context:
    """The grading context of a notebook of ``exercise`` with code cells ``cells`` (see
    :func:`read_student_id`); an exercise without by-hand numbers has none (``{}``).

    Answers are checked against the lesson's default numbers (when the notebook has an
    identifier), against identifiers assigned again later in the notebook, and against the
    ``roster`` (a list of identifiers), if one is given.
    """
    reading = read_student_id(cells)
    sid = reading.student_id
    mine_numbers = numbers(exercise.key, sid) if exercise.numbers is not None else {}
    ctx = Context(exercise.key, sid, mine_numbers, flags=list(reading.problems))
    mine = normalize(sid)
    if mine:
        ctx.others.append(("the lesson's default numbers (those of an empty STUDENT_ID)", ""))
    for cell, other in reading.others:
        ctx.others.append((f"the numbers of STUDENT_ID {other!r}, set in cell {cell}", other))
    if roster is not None:
        ids = {normalize(r) for r in roster}
        if not mine:
            ctx.flags.append(
                f"the notebook has no {NAME}, although this assignment has a roster: graded with "
                "the lesson's default numbers"
            )
        elif mine not in ids:
            ctx.flags.append(f"{NAME} {sid!r} is not on the roster")
        seen = {normalize(o) for _, o in ctx.others} | {mine}
        for r in roster:
            if normalize(r) not in seen:
                seen.add(normalize(r))
                ctx.others.append(("the numbers of another student on the roster", r))
    return ctx
