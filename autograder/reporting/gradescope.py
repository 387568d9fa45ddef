"""The Gradescope autograder: build its zip, and grade inside Gradescope's container.

``python -m autograder gradescope --out build/gradescope.zip [--exercise exN]`` writes a zip with,
at its root:

- ``setup.sh``: run once by Gradescope when it builds the image (root, network): installs a
  Python of the version the zip was built with and the pinned ``requirements.txt`` into
  ``/autograder/venv``;
- ``run_autograder``: run for each submission: grades the notebook in
  ``/autograder/submission`` and writes ``/autograder/results/results.json``, even when the
  submission (or the grader) crashes;
- ``config.json``: the exercise the assignment grades (none: the notebook's metadata decides),
  the limits and the policy for imports of the reference;
- ``autograder/`` (with the hidden-case generators in ``autograder/checks``) and ``trajgen/``
  (the reference implementation, without its figures).

Gradescope unpacks the zip into ``/autograder/source``. Two environment variables move things for
a test or another host: ``AUTOGRADER_ROOT`` (default ``/autograder``, holding ``source/``,
``submission/`` and ``results/``) and ``AUTOGRADER_PYTHON`` (default
``$AUTOGRADER_ROOT/venv/bin/python``). As root, the student's kernel runs as an unprivileged user
that cannot read ``source/`` (see :mod:`autograder.sandbox`).
"""

from __future__ import annotations

import argparse
import json
import os
import stat
import sys
import traceback
import zipfile
from dataclasses import asdict
from importlib import metadata
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1]
#: What the grader needs at run time, pinned to the versions of the building environment.
REQUIREMENTS = (
    "numpy",
    "scipy",
    "matplotlib",
    "nbformat",
    "nbclient",
    "jupyter_client",
    "ipykernel",
    "ipython",
    "pyzmq",
    "traitlets",
)
_EPOCH = (1980, 1, 1, 0, 0, 0)  # fixed times: the same tree always gives the same zip

SETUP_SH = """\
#!/usr/bin/env bash
# Gradescope runs this once, as root and with network, while it builds the autograder's image.
set -euo pipefail
SOURCE="$(cd "$(dirname "$0")" && pwd)"
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
PY=""
for v in {version} 3.12 3.11; do
    if apt-get install -y -q --no-install-recommends "python$v" "python$v-venv"; then
        PY="python$v"
        break
    fi
done
if [ -z "$PY" ]; then
    echo "setup.sh: no Python 3.11 or newer could be installed" >&2
    exit 1
fi
"$PY" -m venv /autograder/venv
/autograder/venv/bin/pip install -q --upgrade pip
/autograder/venv/bin/pip install -q --no-cache-dir -r "$SOURCE/requirements.txt"
# The student's kernel runs as unprivileged users (trajgen-student0, 1, ...) created at grading
# time; the interpreter and its packages are readable by them, the grader's source is not.
chmod -R go-w /autograder/venv
"""

RUN_AUTOGRADER = """\
#!/usr/bin/env bash
# Gradescope runs this for every submission. It always leaves a results.json.
set -u
ROOT="${AUTOGRADER_ROOT:-/autograder}"
PY="${AUTOGRADER_PYTHON:-$ROOT/venv/bin/python}"
mkdir -p "$ROOT/results"
rm -f "$ROOT/results/results.json"
cd "$ROOT/source" || exit 1
PYTHONPATH="$ROOT/source" "$PY" -m autograder.reporting.gradescope run --root "$ROOT"
status=$?
if [ ! -s "$ROOT/results/results.json" ]; then
    printf '%s\\n' '{"score": 0.0, "output": "NOT GRADED: the autograder stopped before it \
could write a result (exit status '"$status"'); please tell the course staff.", "visibility": \
"visible", "tests": []}' > "$ROOT/results/results.json"
fi
exit 0
"""


def requirements() -> str:
    """``requirements.txt``: the packages the grader runs on, at this environment's versions."""
    lines = [f"{name}=={metadata.version(name)}" for name in REQUIREMENTS]
    return "\n".join(lines) + "\n"


def _files() -> list[tuple[str, Path]]:
    """(name in the zip, file) of the grader (exercise modules of extra folders included) and of
    the reference core."""
    import trajgen

    from ..exercises import module_files

    out = []
    for p in sorted(PACKAGE.rglob("*")):
        if p.is_file() and "__pycache__" not in p.parts and p.suffix in (".py", ".json"):
            out.append((f"autograder/{p.relative_to(PACKAGE).as_posix()}", p))
    for p in module_files():
        if not p.is_relative_to(PACKAGE):
            out.append((f"autograder/exercises/{p.name}", p))
    ref = Path(trajgen.__file__).resolve().parent
    for p in sorted(ref.glob("*.py")):  # the core; the figures (trajgen.widgets) are not needed
        out.append((f"trajgen/{p.name}", p))
    return out


def _add(z: zipfile.ZipFile, name: str, data: bytes, mode: int = 0o644) -> None:
    info = zipfile.ZipInfo(name, date_time=_EPOCH)
    info.external_attr = (stat.S_IFREG | mode) << 16
    info.compress_type = zipfile.ZIP_DEFLATED
    z.writestr(info, data)


def build(
    out: Path, *, exercise: str | None = None, limits=None, forbidden_imports="flag", roster=None
) -> Path:
    """Write the autograder zip to ``out`` (readable by its owner only: it holds the hidden
    material). ``roster``: the class's student identifiers, to flag answers that fit another
    student's numbers."""
    from ..exercises import EXERCISES
    from ..sandbox import Limits

    if exercise is not None and exercise not in EXERCISES:
        raise ValueError(f"`exercise` must be one of {sorted(EXERCISES)}; got {exercise!r}")
    config = {
        "exercise": exercise,
        "limits": asdict(limits or Limits()),
        "forbidden_imports": forbidden_imports,
        "roster": list(roster) if roster is not None else None,
    }
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "wb") as f, zipfile.ZipFile(f, "w") as z:
        version = "{}.{}".format(*sys.version_info[:2])
        _add(z, "setup.sh", SETUP_SH.replace("{version}", version).encode(), 0o755)
        _add(z, "run_autograder", RUN_AUTOGRADER.encode(), 0o755)
        _add(z, "requirements.txt", requirements().encode())
        _add(z, "config.json", (json.dumps(config, indent=1) + "\n").encode())
        for name, path in _files():
            _add(z, name, path.read_bytes())
    os.chmod(tmp, 0o600)
    os.replace(tmp, out)
    return out


# --- Inside the container --------------------------------------------------------------------


def pick_notebook(submission: Path, exercise: str | None) -> tuple[Path | None, str]:
    """The notebook to grade among the submitted files, and a note when there was a choice."""
    from ..exercises import EXERCISES

    found = sorted(
        p
        for p in submission.rglob("*.ipynb")
        if p.is_file() and ".ipynb_checkpoints" not in p.relative_to(submission).parts
    )
    if not found:
        return None, ""
    if len(found) == 1:
        return found[0], ""
    wanted = EXERCISES[exercise].filename if exercise else None
    best = next((p for p in found if p.name == wanted), None)
    best = best or next((p for p in found if p.name.startswith(tuple(EXERCISES))), found[0])
    names = ", ".join(p.relative_to(submission).as_posix() for p in found)
    return best, f"{len(found)} notebooks were submitted ({names}); graded {best.name}"


def run(root: Path) -> int:
    """Grade ``root/submission`` into ``root/results/results.json``. Always writes a result."""
    from ..running.grade import CannotGrade, grade_file
    from ..sandbox import Limits
    from .batch import write_json
    from .report import gradescope, not_graded, terminal

    source, submission, results = root / "source", root / "submission", root / "results"
    results.mkdir(parents=True, exist_ok=True)
    out = results / "results.json"
    try:
        # The kernel's user may write neither the results nor the submission.
        for folder in (results, submission):
            if folder.is_dir() and os.geteuid() == 0:
                os.chmod(folder, stat.S_IMODE(folder.stat().st_mode) & ~0o022)
        config = json.loads((source / "config.json").read_text(encoding="utf-8"))
        exercise = config.get("exercise")
        nb, note = pick_notebook(submission, exercise)
        if nb is None:
            files = sorted(p.name for p in submission.rglob("*") if p.is_file()) or ["nothing"]
            data = not_graded(
                "no Jupyter notebook (.ipynb) was submitted; found: " + ", ".join(files[:20])
            )
        else:
            kw = {
                "exercise": exercise,
                "limits": Limits(**config.get("limits", {})),
                "forbidden_imports": config.get("forbidden_imports", "flag"),
                "roster": config.get("roster"),
                "pictures": results,  # embedded in the tests' output as well
            }
            try:
                result = grade_file(nb, **kw)
                if note:
                    result.notes.append(note)
                data = gradescope(result)
                sys.stdout.write(terminal(result))
            except CannotGrade as exc:
                data = not_graded(str(exc))
    except Exception as exc:  # the grader's own failure still leaves a result
        traceback.print_exc()
        data = not_graded(
            f"the autograder failed ({type(exc).__name__}: {exc}); please tell the course staff"
        )
    write_json(out, data)
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m autograder.reporting.gradescope")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="grade the submission inside Gradescope's container")
    r.add_argument(
        "--root", type=Path, default=Path(os.environ.get("AUTOGRADER_ROOT", "/autograder"))
    )
    args = p.parse_args(argv)
    return run(args.root)


if __name__ == "__main__":
    sys.exit(main())
