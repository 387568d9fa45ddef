"""Write the instructor edition's table of contents: ``_toc.yml`` plus a part with the solutions.

Usage: ``python scripts/instructor_toc.py _toc.yml OUT.yml``. Every ``solutions/*.ipynb`` is
listed, in name order, in a part "Solutions (instructor edition)" after the exercises; a
solution already in ``_toc.yml`` is not listed twice. The student build (``_toc.yml`` itself)
carries no solutions.
"""

from __future__ import annotations

import sys
from pathlib import Path

import yaml

CAPTION = "Solutions (instructor edition)"


def _files(node) -> set[str]:
    found = set()
    if isinstance(node, dict):
        if "file" in node:
            found.add(str(node["file"]).removesuffix(".ipynb").removesuffix(".md"))
        for value in node.values():
            found |= _files(value)
    elif isinstance(node, list):
        for item in node:
            found |= _files(item)
    return found


def instructor_toc(toc: dict, root: Path) -> dict:
    """``toc`` (a parsed jb-book toc) with a part listing the solutions under ``root``.

    The part goes right after the part holding the exercises, or last when there is none.
    """
    listed = _files(toc)
    solutions = [
        name
        for name in (
            p.relative_to(root).with_suffix("").as_posix() for p in root.glob("solutions/*.ipynb")
        )
        if name not in listed
    ]
    if not solutions:
        return toc
    part = {"caption": CAPTION, "chapters": [{"file": s} for s in sorted(solutions)]}
    out = dict(toc)
    parts = list(out.pop("parts", None) or [{"chapters": out.pop("chapters", [])}])
    at = len(parts)
    for i, existing in enumerate(parts):
        if any(f.startswith("exercises/") for f in _files(existing)):
            at = i + 1
    parts.insert(at, part)
    out["parts"] = parts
    return out


def main(src: str, dst: str) -> None:
    root = Path(src).resolve().parent
    toc = yaml.safe_load(Path(src).read_text(encoding="utf8"))
    Path(dst).parent.mkdir(parents=True, exist_ok=True)
    Path(dst).write_text(yaml.safe_dump(instructor_toc(toc, root), sort_keys=False), "utf8")


if __name__ == "__main__":
    main(*sys.argv[1:3])
