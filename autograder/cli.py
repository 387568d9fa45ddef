"""Command line: ``python -m autograder generate``, ``python -m autograder grade NOTEBOOK``,
``python -m autograder grade-all DIR --csv grades.csv [--jobs N] [--report class.html]
[--gradebook canvas|moodle]``, ``python -m autograder report DIR --html class.html`` and
``python -m autograder gradescope --out build/gradescope.zip``.

Exit status of ``grade``: 0 whenever grading completed, whatever the score (a broken, empty or
wrong notebook is a graded result); 2 when the grader could not grade (unreadable path, no way to
tell the exercise, no kernel), with the reason on stderr. ``grade-all`` exits 0 when every
submission got a row (whatever happened to it), 2 when DIR is not a folder, 130 when
interrupted (finished results are kept; run it again to go on). ``report`` exits 2 when DIR is
not a folder or nothing was asked of it. ``generate --check`` exits 1 when
the committed files differ from what the generator writes.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .authoring.generate import DATA, EXERCISES_DIR, SOLUTIONS, GenerateError, generate
from .reporting.gradebook import FORMATS
from .reporting.report import gradescope, not_graded, terminal
from .running.grade import FORBIDDEN_IMPORTS, CannotGrade, Limits, grade_file
from .running.students import read_roster


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m autograder",
        description="Grade the course's exercises (one notebook, a class, its report, the "
        "Gradescope zip) and write the exercises from the solutions.",
        epilog=__doc__.split("\n\n")[1].replace("``", ""),  # the exit statuses
    )
    sub = p.add_subparsers(dest="command", required=True)

    def command(name: str, text: str) -> argparse.ArgumentParser:
        # The one line both in the list of commands and atop the command's own --help.
        return sub.add_parser(name, help=text, description=text[0].upper() + text[1:] + ".")

    g = command("generate", "write exercises/ (and the public cases) from solutions/")
    g.add_argument("--solutions", type=Path, default=SOLUTIONS)
    g.add_argument("--exercises", type=Path, default=EXERCISES_DIR)
    g.add_argument("--data", type=Path, default=DATA, help="where the public cases go")
    g.add_argument(
        "--check", action="store_true", help="write nothing; exit 1 if any file would change"
    )

    r = command("grade", "grade one notebook; the report goes to the terminal")
    r.add_argument("notebook", type=Path, help="the student's .ipynb")
    r.add_argument(
        "--json",
        type=Path,
        metavar="RESULTS_JSON",
        help="also write Gradescope's results.json here, with the feedback pictures beside it",
    )
    r.add_argument(
        "--roster",
        type=Path,
        metavar="FILE",
        help="the class's STUDENT_IDs, one per line: flag answers that fit another one's numbers",
    )
    r.add_argument(
        "--exercise",
        choices=None,
        metavar="exN",
        help="grade as this exercise (default: from the notebook's metadata)",
    )
    _limit_args(r)
    r.add_argument(
        "--seed",
        type=int,
        default=None,
        help="seed of the hidden cases (default: from the file's contents)",
    )
    a = command(
        "grade-all",
        "grade every notebook below DIR (--jobs N at a time); a CSV gradebook and a "
        "results.json beside each notebook",
    )
    a.add_argument("dir", type=Path, metavar="DIR", help="the class's submissions")
    a.add_argument(
        "--csv", type=Path, required=True, metavar="GRADES_CSV", help="the gradebook to write"
    )
    a.add_argument("--jobs", type=int, default=1, metavar="N", help="gradings at once (default 1)")
    a.add_argument(
        "--exercise", metavar="exN", help="grade all as this exercise (default: each's metadata)"
    )
    a.add_argument("--seed", type=int, default=None, help="seed of the hidden cases")
    a.add_argument("--force", action="store_true", help="regrade even submissions already graded")
    a.add_argument(
        "--roster",
        type=Path,
        metavar="FILE",
        help="the class's STUDENT_IDs, one per line: flag answers that fit another one's numbers",
    )
    _limit_args(a)
    _output_args(a)

    c = command(
        "report",
        "the class report (and CSV, gradebook) from the results.json beside each notebook",
    )
    c.add_argument("dir", type=Path, metavar="DIR", help="a folder graded by grade-all")
    c.add_argument("--csv", type=Path, metavar="GRADES_CSV", help="also write the CSV gradebook")
    _output_args(c)

    z = command("gradescope", "build the Gradescope autograder zip")
    z.add_argument("--out", type=Path, default=Path("build/gradescope.zip"), metavar="ZIP")
    z.add_argument(
        "--exercise",
        metavar="exN",
        help="the exercise the assignment grades (default: each submission's metadata)",
    )
    z.add_argument(
        "--roster",
        type=Path,
        metavar="FILE",
        help="the class's STUDENT_IDs, one per line, built into the zip",
    )
    _limit_args(z)
    return p


def _output_args(p: argparse.ArgumentParser) -> None:
    """The class report and the gradebook export."""
    p.add_argument(
        "--report",
        "--html",
        dest="html",
        type=Path,
        metavar="HTML",
        help="write the class report, one self-contained page (histograms, named mistakes, "
        "integrity flags, the slowest, every submission)",
    )
    p.add_argument(
        "--gradebook",
        choices=FORMATS,
        help="also write the CSV that this gradebook imports (one row per student)",
    )
    p.add_argument(
        "--gradebook-csv",
        type=Path,
        metavar="FILE",
        help="where the gradebook goes (default: gradebook-FORMAT.csv beside the CSV or report)",
    )


def _limit_args(p: argparse.ArgumentParser) -> None:
    """The sandbox's limits and the policy for imports of the reference."""
    limits = [
        ("--timeout", "cell", float, "S", "time limit per notebook cell [s]"),
        ("--case-timeout", "case", float, "S", "time limit per call of a student function [s]"),
        ("--notebook-timeout", "notebook", float, "S", "time limit for the whole notebook [s]"),
        ("--memory", "memory", int, "MB", "memory limit of the student's kernel [MB]"),
        ("--processes", "processes", int, "N", "processes and threads the kernel may have"),
        ("--output-limit", "output", int, "MB", "output one cell may print [MB]"),
        ("--disk", "disk", int, "MB", "what the kernel may write [MB]"),
    ]
    for flag, name, kind, metavar, text in limits:
        default = getattr(Limits, name)
        p.add_argument(
            flag,
            dest=f"limit_{name}",
            type=kind,
            default=default,
            metavar=metavar,
            help=f"{text} (default {default:g})",
        )
    p.add_argument(
        "--forbidden-imports",
        choices=FORBIDDEN_IMPORTS,
        default="flag",
        help="for an answer that imports trajgen or the grader's internals: flag it in the "
        "report (default), or also score its question 0",
    )


def _limits(args) -> Limits:
    return Limits(
        **{k[len("limit_") :]: v for k, v in vars(args).items() if k.startswith("limit_")}
    )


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
    limits = _limits(args)
    try:
        roster = read_roster(args.roster) if args.roster else None
    except OSError as exc:
        print(
            f"grade: cannot read the roster {args.roster}: {exc.strerror or exc}", file=sys.stderr
        )
        return 2
    try:
        result = grade_file(
            args.notebook,
            exercise=args.exercise,
            limits=limits,
            seed=args.seed,
            forbidden_imports=args.forbidden_imports,
            roster=roster,
            pictures=args.json.parent if args.json else None,
        )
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


def _roster(args, command: str):
    """The roster named by ``--roster`` (None without one); exits 2 when it cannot be read."""
    if not args.roster:
        return None
    try:
        return read_roster(args.roster)
    except OSError as exc:
        print(
            f"{command}: cannot read the roster {args.roster}: {exc.strerror or exc}",
            file=sys.stderr,
        )
        raise SystemExit(2) from None


def _grade_all(args) -> int:
    from .reporting.batch import Options, grade_all

    roster = _roster(args, "grade-all")
    options = Options(
        limits=_limits(args),
        exercise=args.exercise,
        forbidden_imports=args.forbidden_imports,
        seed=args.seed,
        roster=tuple(roster) if roster is not None else None,
    )
    try:
        rows = grade_all(args.dir, args.csv, jobs=args.jobs, options=options, force=args.force)
    except ValueError as exc:
        print(f"grade-all: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(
            f"grade-all: interrupted; finished results are kept, {args.csv} lists them; run the "
            "same command again to grade the rest",
            file=sys.stderr,
        )
        return 130
    counts: dict[str, int] = {}
    for row in rows:
        counts[row["status"]] = counts.get(row["status"], 0) + 1
    summary = ", ".join(f"{n} {status}" for status, n in sorted(counts.items()))
    print(f"{len(rows)} submissions ({summary}); gradebook: {args.csv}")
    _write_outputs(args, "grade-all", beside=args.csv)
    return 0


def _write_outputs(args, command: str, beside: Path | None) -> None:
    """The class report and the gradebook export asked for, from the results beside the
    submissions."""
    from .reporting.batch import entries
    from .reporting.class_report import write_report
    from .reporting.gradebook import write_gradebook

    if not (args.html or args.gradebook):
        return
    es = entries(args.dir)
    if args.html:
        print(f"class report: {write_report(args.dir, args.html, es)}")
    if args.gradebook:
        base = beside or args.html
        folder = base.parent if base else Path(".")
        out = args.gradebook_csv or folder / f"gradebook-{args.gradebook}.csv"
        left_out = write_gradebook(out, args.gradebook, es)
        print(f"{args.gradebook} gradebook: {out}")
        for text in left_out:
            print(f"{command}: not in the gradebook: {text}", file=sys.stderr)


def _report(args) -> int:
    from .reporting.batch import entries, write_csv

    if not args.dir.is_dir():
        print(f"report: `DIR` must be a folder; got {str(args.dir)!r}", file=sys.stderr)
        return 2
    if not (args.html or args.csv or args.gradebook):
        print("report: nothing to write; give --html, --csv or --gradebook", file=sys.stderr)
        return 2
    es = entries(args.dir)
    missing = [e.label for e in es if e.row is None]
    if args.csv:
        write_csv(args.csv, [e.row for e in es if e.row is not None])
        print(f"gradebook: {args.csv}")
    _write_outputs(args, "report", beside=args.csv)
    if missing:
        print(
            f"report: {len(missing)} of {len(es)} submissions have no results yet (run "
            f"grade-all): {', '.join(missing[:5])}{' ...' if len(missing) > 5 else ''}",
            file=sys.stderr,
        )
    return 0


def _gradescope(args) -> int:
    from .reporting.gradescope import build

    out = build(
        args.out,
        exercise=args.exercise,
        limits=_limits(args),
        forbidden_imports=args.forbidden_imports,
        roster=_roster(args, "gradescope"),
    )
    print(f"written {out} (upload it as the assignment's autograder)")
    return 0


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    commands = {
        "generate": _generate,
        "grade": _grade,
        "grade-all": _grade_all,
        "report": _report,
        "gradescope": _gradescope,
    }
    return commands[args.command](args)
