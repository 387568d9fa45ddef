"""Command line: ``python -m autograder generate`` and ``python -m autograder grade NOTEBOOK``.

Exit status of ``grade``: 0 whenever grading completed, whatever the score (a broken, empty or
wrong notebook is a graded result); 2 when the grader could not grade (unreadable path, no way to
tell the exercise, no kernel), with the reason on stderr. ``generate --check`` exits 1 when the
committed files differ from what the generator writes.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .generate import DATA, EXERCISES_DIR, SOLUTIONS, GenerateError, generate
from .grade import CannotGrade, Limits, grade_file
from .report import gradescope, not_graded, terminal


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m autograder", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)

    g = sub.add_parser("generate", help="write exercises/ (and the public cases) from solutions/")
    g.add_argument("--solutions", type=Path, default=SOLUTIONS)
    g.add_argument("--exercises", type=Path, default=EXERCISES_DIR)
    g.add_argument("--data", type=Path, default=DATA, help="where the public cases go")
    g.add_argument(
        "--check", action="store_true", help="write nothing; exit 1 if any file would change"
    )

    r = sub.add_parser("grade", help="grade one notebook")
    r.add_argument("notebook", type=Path)
    r.add_argument(
        "--json",
        type=Path,
        metavar="RESULTS_JSON",
        help="also write Gradescope's results.json here",
    )
    r.add_argument(
        "--exercise",
        choices=None,
        metavar="exN",
        help="grade as this exercise (default: from the notebook's metadata)",
    )
    r.add_argument(
        "--timeout",
        type=float,
        default=Limits.cell,
        metavar="S",
        help=f"time limit per notebook cell [s] (default {Limits.cell:g})",
    )
    r.add_argument(
        "--case-timeout",
        type=float,
        default=Limits.case,
        metavar="S",
        help=f"time limit per call of a student function [s] (default {Limits.case:g})",
    )
    r.add_argument(
        "--seed",
        type=int,
        default=None,
        help="seed of the hidden cases (default: from the file's contents)",
    )
    return p


def _generate(args) -> int:
    try:
        written = generate(args.solutions, args.exercises, args.data, write=not args.check)
    except GenerateError as exc:
        print(f"generate: {exc}", file=sys.stderr)
        return 2
    changed = [w for w in written if w.changed]
    for w in written:
        state = ("differs" if args.check else "written") if w.changed else "unchanged"
        print(f"{state:>9}  {w.path}")
    if args.check and changed:
        print(
            f"generate --check: {len(changed)} file(s) differ from the solutions; run "
            "`python -m autograder generate`",
            file=sys.stderr,
        )
        return 1
    return 0


def _grade(args) -> int:
    limits = Limits(cell=args.timeout, case=args.case_timeout)
    try:
        result = grade_file(args.notebook, exercise=args.exercise, limits=limits, seed=args.seed)
    except CannotGrade as exc:
        print(f"grade: could not grade {args.notebook}: {exc}", file=sys.stderr)
        if args.json:
            args.json.write_text(json.dumps(not_graded(str(exc)), indent=1) + "\n")
        return 2
    sys.stdout.write(terminal(result))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(gradescope(result), indent=1) + "\n", encoding="utf-8")
    return 0


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    return _generate(args) if args.command == "generate" else _grade(args)
