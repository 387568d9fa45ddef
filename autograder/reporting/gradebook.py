"""Gradebook exports: the CSV columns Canvas and Moodle import (``--gradebook canvas|moodle``).

One row per student, one column for each exercise's total and one per question. The student is
the ``STUDENT_ID`` the notebook assigns; a notebook without one stands for the folder it was
submitted in (the first folder below the batch's), or for its own name when it lies directly in
the batch's folder. A student with two scored notebooks of one exercise gets the higher total
(:func:`gradebook_rows` says which were left out). Only scores are exported: a submission the
grader could not score (``not_graded``, ``grader_error``) leaves its cells empty, and so does a
folder without a notebook.

- **Canvas** (Grades, Import): the columns ``Student``, ``ID``, ``SIS User ID``, ``SIS Login ID``,
  ``Section``, then one per assignment, and a second row ``Points Possible``. Canvas matches
  students by ``SIS Login ID`` here (the identifier, also shown as ``Student``); a column whose
  name is not an assignment of the course becomes a new assignment, so delete the question
  columns you do not want as assignments before the upload.
- **Moodle** (Grades, Import, CSV file): ``Identifier`` then the grade columns. Map
  ``Identifier`` to the user field your identifiers are (username, ID number or email) and each
  grade column to a grade item, or to a new one.
"""

from __future__ import annotations

import csv
import os
from pathlib import Path

from .batch import Entry, qid_key

FORMATS = ("canvas", "moodle")
SCORED = ("graded", "unreadable")


def identifier(e: Entry) -> str:
    """Who a submission is: its ``STUDENT_ID``, else its folder below the batch's, else its
    file name without the extension."""
    sid = str(e.extra.get("student_id") or "").strip()
    if sid:
        return sid
    first = Path(e.label).parts[0]
    return first if len(Path(e.label).parts) > 1 else Path(first).stem


def gradebook_rows(es: list[Entry]) -> tuple[list[str], dict[str, float], dict, list[str]]:
    """``(columns, points, students, left_out)``: the grade columns in order, each column's
    maximum, identifier -> {column: score}, and the submissions not exported beside another
    of the same student and exercise."""
    from ..exercises import EXERCISES

    groups: dict[tuple[str, str], list[Entry]] = {}
    for e in es:
        if e.row and e.row["status"] in SCORED and e.row["exercise"]:
            groups.setdefault((identifier(e), e.row["exercise"]), []).append(e)
    best = {k: max(g, key=lambda e: float(e.row["total"])) for k, g in groups.items()}
    left_out = [
        f"{e.label} (student {who}, {ex}: {best[who, ex].label} is exported)"
        for (who, ex), g in groups.items()
        for e in g
        if e is not best[who, ex]
    ]
    columns: list[str] = []
    points: dict[str, float] = {}
    students: dict[str, dict[str, float]] = {}
    for ex_key in sorted({k for _, k in best}, key=lambda k: (len(k), k)):
        mine = {who: e for (who, k), e in best.items() if k == ex_key}
        ex = EXERCISES.get(ex_key)
        if ex is not None:
            qs = {q.qid: float(q.points) for q in ex.questions}
        else:  # an exercise this grader no longer has: the questions its results name
            qs = {q: 0.0 for q in sorted({q for e in mine.values() for q in e.row["questions"]})}
        total = f"{ex_key} total"
        columns.append(total)
        points[total] = sum(qs.values())
        for q, pts in sorted(qs.items(), key=lambda item: qid_key(item[0])):
            columns.append(f"{ex_key} {q}")
            points[f"{ex_key} {q}"] = pts
        for who, e in mine.items():
            row = students.setdefault(who, {})
            row[total] = float(e.row["total"])
            for q in qs:
                row[f"{ex_key} {q}"] = float(e.row["questions"].get(q, 0.0))
    return columns, points, dict(sorted(students.items())), left_out


def _num(x: float | None) -> str:
    return "" if x is None else f"{x:g}"


def write_gradebook(path: Path, fmt: str, es: list[Entry]) -> list[str]:
    """Write the ``fmt`` gradebook of ``es`` to ``path``; returns the submissions left out.

    Raises
    ------
    ValueError
        If ``fmt`` is not one of :data:`FORMATS`.
    """
    if fmt not in FORMATS:
        raise ValueError(f"`gradebook` must be one of {list(FORMATS)}; got {fmt!r}")
    columns, points, students, left_out = gradebook_rows(es)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    with tmp.open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        if fmt == "canvas":
            w.writerow(["Student", "ID", "SIS User ID", "SIS Login ID", "Section", *columns])
            w.writerow(["Points Possible", "", "", "", "", *(_num(points[c]) for c in columns)])
            for who, scores in students.items():
                w.writerow([who, "", "", who, "", *(_num(scores.get(c)) for c in columns)])
        else:
            w.writerow(["Identifier", *columns])
            for who, scores in students.items():
                w.writerow([who, *(_num(scores.get(c)) for c in columns)])
    os.replace(tmp, path)
    return left_out
