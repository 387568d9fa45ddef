"""The real cause of a question's lost points, for the first lines of its section.

When a notebook's code fails, the checks of a question only see the consequence: an answer that
is not defined, a call that raised, values that are None. This module names what happened: the
cell that raised, with the exception, the student's line and the cell's number; an import that
failed, with the module and the name (and what replaces an API its library removed,
:mod:`autograder.check.known_errors`); a name that is not defined because an earlier cell
raised before defining it; a time limit, with the line that was running. It reads the
tracebacks as text, the only form in which they leave the kernel, and finds each line in the
submitted cells.
"""

from __future__ import annotations

import ast
import re
from collections import Counter
from dataclasses import dataclass

from ..check.known_errors import explain

#: What a time limit suggests.
VECTORISE = (
    "a Python loop over many points is slow: compute on whole numpy arrays at once "
    "(vectorise), for instance np.linspace for the times and one call on the whole array"
)

_CELL = re.compile(r"^Cell In\[\d+\], line (?P<line>\d+)(?:, in (?P<function>\w+))?")
_ARROW = re.compile(r"^-+> ?(?P<line>\d+) (?P<text>.*)$")
_FILE = re.compile(r'^\s*File "<notebook cell>", line (?P<line>\d+), in (?P<function>\S+)')
_UNDEFINED = re.compile(r"name '(?P<name>\w+)' is not defined")
_PATH = re.compile(r" \((?:/|[A-Za-z]:\\)[^()]*\)$")


@dataclass(frozen=True)
class Frame:
    """A line of the student's code in a traceback: the cell it is in (None when it is found in
    none), its line number in that cell, its text and the function it is in ("" at top level)."""

    cell: int | None
    line: int
    text: str
    function: str = ""

    def describe(self, running: int | None = None) -> str:
        """``cell 7, line 3 in f: `text` `` (without the cell when it is ``running``)."""
        here = not self.cell or self.cell == running
        where = f"line {self.line}" if here else f"cell {self.cell}, line {self.line}"
        inside = f" in {self.function}" if self.function and self.function != "<module>" else ""
        return f"{where}{inside}: `{self.text}`" if self.text else where + inside


def _find(line: int, text: str, cells, running: int | None, *, top: bool) -> int | None:
    """The cell whose line ``line`` reads ``text``: the ``running`` cell for the ``top`` frame
    when it does, else the last such cell before it (where a function it calls was defined),
    else the first."""
    hits = [n for n, src in cells if _line(src, line) == text.strip()]
    if top and running in hits:
        return running
    before = [n for n in hits if running is None or n < running]
    return before[-1] if before else (hits or [None])[0]


def _line(source: str, line: int) -> str:
    lines = source.split("\n")
    return lines[line - 1].strip() if 0 < line <= len(lines) else ""


def frames(traceback: str, cells, running: int | None = None) -> list[Frame]:
    """The frames of the student's code in ``traceback``, outermost first.

    Reads IPython's form for a cell that raised (``Cell In[7], line 3`` then ``----> 3 ...``)
    and Python's for a call the grader made (``File "<notebook cell>", line 3, in f``).
    ``cells`` are the submission's ``(number, source)``; ``running`` the cell that ran.
    """
    out: list[Frame] = []
    lines = traceback.splitlines()
    for i, row in enumerate(lines):
        m = _CELL.match(row)
        if m:
            line, text = int(m["line"]), ""
            for follow in lines[i + 1 : i + 40]:
                arrow = _ARROW.match(follow)
                if arrow and int(arrow["line"]) == line:
                    text = arrow["text"].strip()
                    break
                if _CELL.match(follow) or follow.startswith(("File ", "---")):
                    break
            if not text:  # a syntax error shows the line itself, without an arrow
                text = next((f.strip() for f in lines[i + 1 : i + 2] if f.strip()), "")
            top = not out
            cell = _find(line, text, cells, running, top=top) or (running if top else None)
            text = text or _line(dict(cells).get(cell, ""), line)
            out.append(Frame(cell, line, text, m["function"] or ""))
            continue
        m = _FILE.match(row)
        if m:
            text = lines[i + 1].strip() if i + 1 < len(lines) else ""
            if text.startswith(("File ", "Traceback")):
                text = ""
            line = int(m["line"])
            cell = _find(line, text, cells, running, top=not out)
            out.append(Frame(cell, line, text, m["function"]))
    return out


def where(found: list[Frame], running: int | None = None) -> str:
    """``at cell 7, line 3: `...` `` for the innermost student frame (``at line 3`` in the
    ``running`` cell), and the line of the cell that ran when the two differ."""
    if not found:
        return ""
    inner, outer = found[-1], found[0]
    text = f"at {inner.describe(running)}"
    if len(found) > 1 and (outer.cell, outer.line) != (inner.cell, inner.line):
        text += f" (called from {outer.describe(running)})"
    return text


def running(where: str) -> str:
    """``while running cell 7, line 3: ...`` of a :func:`where` text, for a limit hit there."""
    return where.replace("at ", "while running ", 1)


def short_error(ename: str, evalue: str) -> str:
    """``ImportError: cannot import name 'cumtrapz' from 'scipy.integrate'`` (without the
    grading machine's file path)."""
    return f"{ename}: {_PATH.sub('', evalue.strip())}".rstrip(": ")


@dataclass
class Failure:
    """What a cell or a call raised, where, and why when the reason is known."""

    error: str
    where: str = ""
    known: str = ""


def failure(
    ename: str, evalue: str, traceback: str, cells, running=None, undefined=None, *, prefer=None
) -> Failure:
    """The :class:`Failure` of an exception raised in cell ``running`` (None: in a call the
    grader made to a function of cell ``prefer``). A NameError for a name that an earlier cell
    left undefined when it raised (``undefined``: name -> ``(cell, Failure)``, see
    :func:`bound_from`) says so: a failed import is named, not a missing name."""
    found = frames(traceback, cells, running or prefer)
    known = explain(ename, evalue)
    m = _UNDEFINED.search(evalue) if ename == "NameError" else None
    if m and undefined and m["name"] in undefined:
        cell, first = undefined[m["name"]]
        known = (
            f"`{m['name']}` is not defined because cell {cell} raised {first.error} before "
            "defining it." + (f" {first.known}" if first.known else "")
        )
    return Failure(short_error(ename, evalue), where(found, running), known)


def bound_from(source: str, line: int = 1) -> list[str]:
    """The names a cell's top-level statements from line ``line`` on bind (``def``, ``class``,
    assignment, import): those it leaves undefined when that line raises."""
    names: list[str] = []
    for node in _body(source):
        if (node.end_lineno or node.lineno) < line:
            continue
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            names.append(node.name)
        elif isinstance(node, ast.Import | ast.ImportFrom):
            names += [a.asname or a.name.split(".")[0] for a in node.names]
        else:
            names += [
                n.id
                for n in ast.walk(node)
                if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)
            ]
    return names


def defines(source: str, names) -> bool:
    """Whether a cell defines one of ``names`` at its top level (a plain look for ``def name``
    or ``name =`` when it does not parse)."""
    if _body(source) or not source.strip():
        return bool(set(names) & set(bound_from(source)))
    return any(re.search(rf"^\s*(def\s+{n}\b|{n}\s*=)", source, re.M) for n in names)


def _body(source: str) -> list:
    code = "\n".join("" if ln.lstrip().startswith(("%", "!")) else ln for ln in source.split("\n"))
    try:
        return list(ast.parse(code).body)
    except SyntaxError:
        return []


def raised_at(traceback: str, cells, running: int) -> int:
    """The line of cell ``running`` that raised (1 when the traceback does not show it)."""
    return next((f.line for f in frames(traceback, cells, running) if f.cell == running), 1)


def most_common(failures: list[Failure]) -> tuple[Failure, int]:
    """The most frequent failure (by its error and line) and how often it occurs."""
    counts = Counter((f.error, f.where) for f in failures)
    (error, at), k = counts.most_common(1)[0]
    return next(f for f in failures if (f.error, f.where) == (error, at)), k
