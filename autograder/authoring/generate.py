"""Write the student notebooks (``exercises/``) from the solutions (``solutions/``).

In a solution cell, the answer sits between ``### BEGIN SOLUTION`` and ``### END SOLUTION``, with
one or more ``### HINT: ...`` lines inside. The generator replaces each such block by a stub that
raises ``NotImplementedError`` with the question number and the hint (a block at the top level of
a cell first sets the names it assigned to ``None``, so later self-check cells still run), tags
the cell ``raises-exception``, and clears all outputs. The same solutions always give the same
bytes. It also writes ``autograder/data/public_cases.json``: the public cases, their expected
values and the results the named mistakes lead to on them, from the reference, for the
self-check (which cannot import the reference). The by-hand answers are not stored: they depend
on the student's numbers, and the self-check computes them with the exercise's own numpy
computation.

The data does not depend on one machine's floating-point rounding. Where a question has an exact
reference (:mod:`autograder.authoring.rational`), its expected values are the nearest doubles of
the exact answers. Every other value is rounded to :data:`DIGITS` significant digits, and a
magnitude below :data:`ZERO` times the case's scale (the largest magnitude among its arguments,
expected values and the named mistakes' results) is written as 0. Every machine then writes the
same bytes, but for a value that happens to lie within rounding error of a boundary of the last
digit: the drift check (``generate --check``) compares structure and text exactly and numbers
within what the rounding allows (:func:`same_data`).

Nothing is ever written into ``solutions/``.
"""

from __future__ import annotations

import ast
import copy
import json
import textwrap
from dataclasses import dataclass
from pathlib import Path

import nbformat
import numpy as np

from ..check.compare import decode
from ..check.kernel_side import encode
from ..check.misconceptions import close
from ..exercises import EXERCISES
from .spec import FunctionQuestion, rounded

ROOT = Path(__file__).resolve().parents[2]
SOLUTIONS = ROOT / "solutions"
EXERCISES_DIR = ROOT / "exercises"
DATA = Path(__file__).resolve().parents[1] / "data" / "public_cases.json"

#: Significant digits of a value computed in floating point.
DIGITS = 12
#: Magnitudes below ZERO times the case's scale are rounding residue and are written as 0.
ZERO = 1e-12

BEGIN, END, HINT = "### BEGIN SOLUTION", "### END SOLUTION", "### HINT:"
TAG = "raises-exception"
LINE = 88


class GenerateError(ValueError):
    """A solution notebook that cannot be turned into an exercise (the message says where)."""


@dataclass
class Written:
    path: Path
    changed: bool


def _raise_lines(indent: str, message: str) -> list[str]:
    one = f"{indent}raise NotImplementedError({json.dumps(message)})"
    if len(one) <= LINE:
        return [one]
    chunks = textwrap.wrap(message, LINE - len(indent) - 8)
    body = [
        f"{indent}    {json.dumps(c + (' ' if i < len(chunks) - 1 else ''))}"
        for i, c in enumerate(chunks)
    ]
    return [f"{indent}raise NotImplementedError(", *body, f"{indent})"]


def _assigned_names(block: list[str], where: str) -> list[str]:
    try:
        tree = ast.parse(textwrap.dedent("\n".join(block)))
    except SyntaxError as exc:
        raise GenerateError(f"{where}: the solution block is not valid Python ({exc})") from None
    names: list[str] = []

    def add(target):
        if isinstance(target, ast.Name) and target.id not in names:
            names.append(target.id)
        elif isinstance(target, ast.Tuple | ast.List):
            for t in target.elts:
                add(t)

    for node in tree.body:
        if isinstance(node, ast.Assign):
            for t in node.targets:
                add(t)
        elif isinstance(node, ast.AnnAssign | ast.AugAssign):
            add(node.target)
    return names


def imports_trajgen(source: str) -> bool:
    """Whether a cell imports the reference implementation (IPython magics are ignored)."""
    code = "\n".join("" if ln.lstrip().startswith(("%", "!")) else ln for ln in source.split("\n"))
    try:
        tree = ast.parse(code)
    except SyntaxError:
        return False
    for node in ast.walk(tree):
        if isinstance(node, ast.Import) and any(
            a.name.split(".")[0] == "trajgen" for a in node.names
        ):
            return True
        if isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] == "trajgen":
            return True
    return False


def stub_source(source: str, qid: str, where: str, names=()) -> str:
    """``source`` with every solution block replaced by its stub.

    A block at the top level of the cell must assign ``names`` (the answers of a value question);
    its stub sets them to ``None`` before raising, so later self-check cells still run.
    """
    lines = source.split("\n")
    out: list[str] = []
    i = 0
    found = False
    while i < len(lines):
        line = lines[i]
        if line.strip() != BEGIN:
            if line.strip() == END:
                raise GenerateError(f"{where}: `{END}` without `{BEGIN}`")
            out.append(line)
            i += 1
            continue
        found = True
        indent = line[: len(line) - len(line.lstrip())]
        j = i + 1
        while j < len(lines) and lines[j].strip() != END:
            if lines[j].strip() == BEGIN:
                raise GenerateError(f"{where}: `{BEGIN}` inside a solution block")
            j += 1
        if j == len(lines):
            raise GenerateError(f"{where}: `{BEGIN}` without `{END}`")
        block = lines[i + 1 : j]
        hints = [b.strip()[len(HINT) :].strip() for b in block if b.strip().startswith(HINT)]
        if not hints:
            raise GenerateError(f"{where}: the solution block has no `{HINT} ...` line")
        message = f"Question {qid}: " + " ".join(hints)
        if not indent:
            assigned = _assigned_names(block, where)
            for name in names:
                if name not in assigned:
                    raise GenerateError(f"{where}: the solution block does not assign `{name}`")
                out.append(f"{name} = None  # your answer")
        out += _raise_lines(indent, message)
        i = j + 1
    if not found:
        raise GenerateError(f"{where}: a cell marked as an answer has no `{BEGIN}` block")
    return "\n".join(out)


def exercise_notebook(solution: nbformat.NotebookNode, name: str) -> nbformat.NotebookNode:
    """The student version of one solution notebook (the input is not modified)."""
    nb = copy.deepcopy(solution)
    meta = nb.metadata.setdefault("trajgen", {})
    key = meta.get("exercise")
    if key not in EXERCISES:
        raise GenerateError(
            f"{name}: metadata trajgen.exercise must be one of {sorted(EXERCISES)}; got {key!r}"
        )
    exercise = EXERCISES[key]
    if name != exercise.filename:
        raise GenerateError(f"{name}: exercise {key} must be in {exercise.filename}")
    answers, checks = set(), set()
    for n, cell in enumerate(nb.cells, start=1):
        where = f"{name}, cell {n}"
        info = cell.metadata.get("trajgen", {})
        if cell.cell_type == "code":
            cell.outputs = []
            cell.execution_count = None
            cell.metadata.pop("execution", None)
            if imports_trajgen(cell.source):
                raise GenerateError(f"{where}: exercise cells must not import trajgen")
        if "question" in info:
            qid = info["question"]
            answers.add(qid)
            try:
                names = (
                    exercise.question(qid).names if exercise.question(qid).kind == "value" else ()
                )
            except KeyError:
                raise GenerateError(f"{where}: exercise {key} has no question {qid!r}") from None
            cell.source = stub_source(cell.source, qid, where, names)
            tags = cell.metadata.setdefault("tags", [])
            if TAG not in tags:
                tags.append(TAG)
        elif BEGIN in cell.source:
            raise GenerateError(f"{where}: solution markers in a cell without trajgen.question")
        if "self_check" in info:
            checks.add(info["self_check"])
    qids = {q.qid for q in exercise.questions}
    for label, seen in (("an answer cell", answers), ("a self-check cell", checks)):
        if seen != qids:
            raise GenerateError(
                f"{name}: questions {sorted(qids ^ seen)} lack or do not "
                f"match {label} (trajgen metadata)"
            )
    meta["generated_from"] = f"solutions/{name}"
    return nb


def magnitude(*values) -> float:
    """The largest finite magnitude among numbers, lists and arrays (0 for none)."""
    found = [
        np.abs(a[np.isfinite(a)]).max(initial=0.0)
        for a in (np.asarray(v, dtype=float).ravel() for v in _numbers(values))
    ]
    return float(max(found, default=0.0))


def _numbers(value):
    if isinstance(value, list | tuple):
        for v in value:
            yield from _numbers(v)
    elif isinstance(value, np.ndarray) or (
        isinstance(value, int | float) and not isinstance(value, bool)
    ):
        yield value


def _case_data(q: FunctionQuestion, case) -> dict:
    """One public case: its call, expected values and the named mistakes' results on it (where
    they differ from the right ones), written as the module docstring says."""
    expected = q.expected(case)
    tols = [o.tol for o in q.outputs]
    mistakes = {
        key: kept
        for key, versions in q.wrongs(case).items()
        if (kept := [v for v in versions if not all(map(close, v, expected, tols))])
    }
    zero = ZERO * magnitude(case.args, expected, list(mistakes.values()))

    def written(values):
        return [encode(rounded(v, DIGITS, zero, angle=tol.angle)) for v, tol in zip(values, tols)]

    return {
        **case.to_json(),
        "call": case.call_text(q.name),
        "expected": (
            [encode(e) for e in q.expected(case, exact=True)] if q.exact else written(expected)
        ),
        "mistakes": {key: [written(v) for v in kept] for key, kept in mistakes.items()},
    }


def public_data() -> dict:
    """Public cases with expected values from the reference, for :mod:`autograder.check`."""
    questions = {}
    for exercise in EXERCISES.values():
        for q in exercise.questions:
            d = {"exercise": exercise.key, "kind": q.kind, "title": q.title, "points": q.points}
            if isinstance(q, FunctionQuestion):
                d["name"], d["signature"] = q.name, q.signature
                d["isolate"] = dict(q.isolate)
                d["outputs"] = [{"name": o.name, "tol": o.tol.to_json()} for o in q.outputs]
                d["cases"] = [_case_data(q, c) for c in q.public]
            else:
                d["items"] = [
                    {
                        "name": it.name,
                        "description": it.description,
                        "tol": it.tol.to_json(),
                        "elementwise": it.elementwise,
                        "labels": list(it.labels),
                    }
                    for it in q.items
                ]
            questions[q.qid] = d
    return {"format": 2, "written_by": "python -m autograder generate", "questions": questions}


def case_scale(case: dict) -> float:
    """The scale of a written public case: the largest magnitude among its numbers."""
    return magnitude(
        case["args"], decode(case["expected"]), decode(list(case["mistakes"].values()))
    )


def written_close(a, b, scale: float) -> bool:
    """Whether two writings of a value agree within the rounding of the data: one unit in the
    last of :data:`DIGITS` significant digits, or :data:`ZERO` times ``scale`` (a value that one
    machine writes as 0). Nested lists or arrays compare elementwise; NaN agrees with NaN."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape:
        return False
    with np.errstate(invalid="ignore"):
        allowed = 10.0 ** (1 - DIGITS) * np.maximum(np.abs(a), np.abs(b)) + ZERO * scale
        ok = (a == b) | (np.abs(a - b) <= allowed) | (np.isnan(a) & np.isnan(b))
    return bool(ok.all())


def _agree(old, new, scale: float = 0.0) -> bool:
    """Same structure and text, numbers within :func:`written_close` (scaled per public case)."""
    if isinstance(new, dict):
        if not isinstance(old, dict) or old.keys() != new.keys():
            return False
        if "args" in new and "expected" in new:
            scale = case_scale(new)
        return all(_agree(old[k], new[k], scale) for k in new)
    if isinstance(new, list):
        return (
            isinstance(old, list)
            and len(old) == len(new)
            and all(_agree(o, n, scale) for o, n in zip(old, new))
        )
    if type(new) in (int, float):
        return type(old) in (int, float) and written_close(old, new, scale)
    return type(old) is type(new) and old == new


def same_data(old_text: str | None, new_text: str) -> bool:
    """Whether the public data ``old_text`` is what ``new_text`` holds, up to its rounding."""
    try:
        return old_text is not None and _agree(json.loads(old_text), json.loads(new_text))
    except ValueError:  # not JSON
        return False


def render_data() -> str:
    return json.dumps(public_data(), indent=1, sort_keys=True) + "\n"


def render_exercise(path: Path) -> str:
    solution = nbformat.read(path, as_version=4)
    return nbformat.writes(exercise_notebook(solution, path.name)) + "\n"


def generate(
    solutions: Path = SOLUTIONS,
    exercises: Path = EXERCISES_DIR,
    data: Path = DATA,
    *,
    write: bool = True,
) -> list[Written]:
    """Render every ``solutions/ex*.ipynb`` into ``exercises/`` and the public-case data.

    With ``write=False`` nothing is written; the result still says which files would change.
    """
    solutions, exercises = Path(solutions).resolve(), Path(exercises).resolve()
    if exercises == solutions:
        raise GenerateError("the exercises folder must not be the solutions folder")
    sources = sorted(solutions.glob("ex*.ipynb"))
    if not sources:
        raise GenerateError(f"no solution notebooks (ex*.ipynb) in {solutions}")
    targets = [(exercises / p.name, render_exercise(p)) for p in sources]
    targets.append((Path(data), render_data()))
    written = []
    for path, text in targets:
        old = path.read_text(encoding="utf-8") if path.exists() else None
        # The data may differ from another machine's writing in a last rounded digit: only a
        # difference beyond that is a change (and only then is the file written).
        changed = not same_data(old, text) if path == Path(data) else old != text
        if changed and write:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text, encoding="utf-8")
        written.append(Written(path, changed))
    return written
