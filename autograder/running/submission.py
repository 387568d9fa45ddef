"""Read a submission and tell which exercise it is, turning every kind of damage into a message.

Nothing here executes the submission; it is parsed as JSON only.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path

import nbformat

from ..exercises import EXERCISES


@dataclass
class Submission:
    """A parsed submission: the notebook (``None`` when it could not be read) and what was wrong."""

    path: Path
    data: bytes
    nb: nbformat.NotebookNode | None
    problem: str = ""
    notes: list[str] = field(default_factory=list)

    @property
    def metadata_exercise(self):
        if self.nb is None:
            return None
        meta = self.nb.metadata.get("trajgen", {})
        return meta.get("exercise") if isinstance(meta, dict) else None


def parse(path: Path, data: bytes) -> Submission:
    """Parse ``data`` (the bytes of ``path``) as a Jupyter notebook, never raising on bad input."""
    path = Path(path)
    if not data.strip():
        return Submission(path, data, None, "the file is empty: it is not a notebook")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        return Submission(path, data, None, "the file is not text (not UTF-8), so not a notebook")
    try:
        raw = json.loads(text)
    except json.JSONDecodeError as exc:
        hint = ""
        if path.suffix == ".py" or text.lstrip().startswith(("import ", "def ", "#")):
            hint = " It looks like Python source: submit the .ipynb notebook instead."
        return Submission(
            path,
            data,
            None,
            (
                f"the file is not valid JSON (line {exc.lineno}, column {exc.colno}: {exc.msg}), "
                "so it is not a readable notebook; it may have been truncated or edited by "
                f"hand.{hint}"
            ),
        )
    if not isinstance(raw, dict) or not ("cells" in raw or "worksheets" in raw):
        return Submission(
            path,
            data,
            None,
            ("the file is JSON but not a Jupyter notebook (there is no list of cells)"),
        )
    try:
        nb = nbformat.reads(text, as_version=4)
    except Exception as exc:  # nbformat raises several kinds on malformed notebooks
        return Submission(path, data, None, f"the notebook could not be read by nbformat: {exc}")
    notes = []
    if raw.get("nbformat", 4) < 4:
        notes.append(f"the notebook is in the old format {raw.get('nbformat')}; it was converted")
    try:
        nbformat.validate(nb)
    except nbformat.ValidationError as exc:
        notes.append(
            f"the notebook does not fully follow the notebook format ({exc.message}); "
            "grading went ahead with the cells it has"
        )
    for cell in nb.cells:
        if not isinstance(cell.get("source", ""), str):
            return Submission(path, data, None, "a cell's source is not text")
    return Submission(path, data, nb, "", notes)


@dataclass
class Identity:
    """Which exercise to grade, how that was decided, and whether the notebook is another one."""

    key: str | None
    how: str
    mismatch: str = ""


def identify(sub: Submission, requested: str | None = None) -> Identity:
    """Decide the exercise: ``requested`` (--exercise), else the metadata, else the file name.

    ``key`` is None when no exercise could be decided. ``mismatch`` explains a notebook whose
    metadata names an exercise other than the requested one; it is graded as the requested one
    and scores nothing.
    """
    meta = sub.metadata_exercise
    if requested is not None:
        if requested not in EXERCISES:
            return Identity(
                None,
                f"unknown exercise {requested!r} requested; known: {', '.join(sorted(EXERCISES))}",
            )
        if meta is not None and meta != requested:
            label = f"exercise {meta}" if meta in EXERCISES else f"an unknown exercise {meta!r}"
            want = EXERCISES[requested].filename
            return Identity(
                requested,
                "as requested",
                (
                    f"this notebook is {label} (its metadata says trajgen.exercise = {meta!r}), "
                    "but "
                    f"this assignment grades exercise {requested}: submit {want} instead"
                ),
            )
        how = (
            "as requested"
            if meta == requested
            else "as requested; the notebook has no exercise metadata"
        )
        return Identity(requested, how)
    if meta in EXERCISES:
        return Identity(meta, "from the notebook's metadata")
    if meta is not None:
        return Identity(
            None,
            (
                f"the notebook's metadata names an unknown exercise {meta!r} (known: "
                f"{', '.join(sorted(EXERCISES))}); pass --exercise to grade it as one of them"
            ),
        )
    keys = list(EXERCISES)
    for key in keys:
        if re.match(rf"{re.escape(key)}[_.-]", sub.path.name):
            return Identity(
                key, f"from the file name {sub.path.name}; the notebook has no exercise metadata"
            )
    prefixes = [f"{k}_" for k in keys]
    starts = ", ".join(prefixes[:-1]) + f" or {prefixes[-1]}" if len(keys) > 1 else prefixes[0]
    return Identity(
        None,
        (
            "cannot tell which exercise this is: the notebook has no trajgen.exercise metadata "
            f"and the file name does not start with {starts}; pass --exercise {'|'.join(keys)}"
        ),
    )


def code_cells(nb: nbformat.NotebookNode) -> list[tuple[int, str]]:
    """``(cell number, source)`` of the code cells, numbered from 1 among all cells."""
    return [(i, c.source) for i, c in enumerate(nb.cells, start=1) if c.cell_type == "code"]
