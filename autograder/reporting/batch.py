"""Grade a whole class: ``python -m autograder grade-all DIR --csv grades.csv [--jobs N]``.

Every ``*.ipynb`` below ``DIR`` (``.ipynb_checkpoints`` aside) is a submission; so is a folder
directly in ``DIR`` that holds no notebook at all (a student who uploaded something else gets a
row that says so). Each submission is graded in a process of its own, ``N`` at a time, each in its
own sandbox (:mod:`autograder.sandbox`): whatever one submission does, the others are graded as
if it were not there; as root, its kernel does not even see the batch's folder (the other
notebooks and their results). Its ``results.json`` (Gradescope's form, see
:mod:`autograder.reporting.report`) is written beside it: ``results.json`` when it is the only
notebook of its folder, else ``<name>.results.json``.

Resuming: a ``results.json`` that records the same file contents (SHA-256), the same grading
options and the same grader code is kept, so an interrupted batch picks up where it stopped.
A submission the grader itself failed on is graded again. ``--force`` regrades everything.

The CSV has one row per submission: the submission, exercise, status, total, maximum, one column
per question, the limits hit, the flags raised, the time taken and a message.

``status`` is ``graded`` (whatever the score), ``unreadable`` (not a notebook: graded 0 with the
reason), ``not_graded`` (the exercise could not be told, and so on), ``no_notebook``, or
``grader_error`` (the grader failed or overran; nothing was scored).
"""

from __future__ import annotations

import csv
import hashlib
import importlib
import json
import multiprocessing
import os
import signal
import sys
import tempfile
import time
import traceback
from dataclasses import asdict, dataclass, field
from multiprocessing.connection import wait
from pathlib import Path

import nbformat

import trajgen

from .. import sandbox
from ..exercises import exercises
from ..running.grade import CannotGrade, grade_file
from ..sandbox import Limits
from .report import gradescope, not_graded

PACKAGE = Path(__file__).resolve().parents[1]
#: Beyond the notebook's own limit, a grading gets this long for starting and scoring [s].
OVERHEAD = 120.0


@dataclass
class Options:
    """What a batch grades with; all of it is part of the key that decides about resuming."""

    limits: Limits = field(default_factory=Limits)
    exercise: str | None = None
    forbidden_imports: str = "flag"
    seed: int | None = None
    #: The class's student identifiers (answers fitting another one's numbers are flagged).
    roster: tuple[str, ...] | None = None

    def key(self) -> str:
        text = json.dumps(
            {
                "limits": asdict(self.limits),
                "exercise": self.exercise,
                "forbidden_imports": self.forbidden_imports,
                "seed": self.seed,
                "roster": list(self.roster) if self.roster is not None else None,
                "grader": grader_version(),
            },
            sort_keys=True,
        )
        return hashlib.sha256(text.encode()).hexdigest()[:16]


_VERSION: list[str] = []


def grader_version() -> str:
    """Hash of the grader's code and data: results of another version are not reused."""
    if not _VERSION:
        from ..exercises import module_files

        h = hashlib.sha256()
        for p in sorted(PACKAGE.rglob("*")):
            if p.is_file() and p.suffix in (".py", ".json") and "__pycache__" not in p.parts:
                h.update(str(p.relative_to(PACKAGE)).encode())
                h.update(p.read_bytes())
        for p in module_files():  # exercises of extra folders
            if not p.is_relative_to(PACKAGE):
                h.update(p.name.encode())
                h.update(p.read_bytes())
        _VERSION.append(h.hexdigest()[:16])
    return _VERSION[0]


@dataclass
class Submission:
    path: Path
    results: Path
    notebook: bool = True


def discover(root: Path) -> list[Submission]:
    """The submissions below ``root``, sorted by path."""
    notebooks = sorted(
        p
        for p in root.rglob("*.ipynb")
        if p.is_file() and ".ipynb_checkpoints" not in p.relative_to(root).parts
    )
    per_folder: dict[Path, int] = {}
    for nb in notebooks:
        per_folder[nb.parent] = per_folder.get(nb.parent, 0) + 1
    subs = [
        Submission(
            nb,
            nb.parent
            / ("results.json" if per_folder[nb.parent] == 1 else f"{nb.stem}.results.json"),
        )
        for nb in notebooks
    ]
    for folder in sorted(p for p in root.iterdir() if p.is_dir() and not p.name.startswith(".")):
        if not any(nb.is_relative_to(folder) for nb in notebooks):
            subs.append(Submission(folder, folder / "results.json", notebook=False))
    return sorted(subs, key=lambda s: str(s.path))


def _sha256(path: Path) -> str:
    """SHA-256 of a notebook's bytes, or of a folder's list of files."""
    try:
        if path.is_dir():
            names = sorted(p.name for p in path.iterdir() if not p.name.endswith("results.json"))
            return hashlib.sha256("\n".join(names).encode()).hexdigest()
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError:
        return ""


def finished(sub: Submission, key: str) -> dict | None:
    """The stored results of ``sub`` when they can be reused, else None."""
    try:
        data = json.loads(sub.results.read_text(encoding="utf-8"))
        batch = data["extra_data"]["batch"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    if batch.get("status") == "grader_error" or batch.get("key") != key:
        return None
    return data if batch.get("sha256") == _sha256(sub.path) else None


def _question_scores(data: dict) -> dict[str, float]:
    """Question id -> points, from Gradescope's tests (numbers "1.2" or "1.2.3")."""
    scores: dict[str, float] = {}
    for t in data.get("tests", []):
        parts = str(t.get("number", "")).split(".")
        qid = ".".join(parts[:2])
        scores[qid] = round(scores.get(qid, 0.0) + float(t.get("score", 0.0)), 4)
    return scores


def _flags(extra: dict) -> list[str]:
    flags = [
        f"uses {f['module']} (cell {f['cell']}, line {f['line']})"
        for f in extra.get("forbidden_imports", [])
    ]
    flags += [f"tampering: {t}" for t in extra.get("integrity", [])]
    flags += [str(f) for f in extra.get("flags", [])]  # other graders' flags (variants)
    return flags


def _annotate(data: dict, sub: Submission, key: str, status: str, message: str, seconds: float):
    extra = data.setdefault("extra_data", {})
    extra["batch"] = {
        "sha256": _sha256(sub.path),
        "key": key,
        "status": status,
        "questions": _question_scores(data),
        "total": data.get("score", 0.0),
        "max_score": extra.get("max_score"),
        "limits": [f"{lim['limit']} (cell {lim['cell']})" for lim in extra.get("limits", [])],
        "flags": _flags(extra),
        "message": message,
        "seconds": round(seconds, 2),
        "isolation": sandbox.isolation(os.geteuid() == 0).to_json(),
    }
    return data


def write_json(path: Path, data: dict) -> None:
    """Write ``data`` to ``path`` atomically (a reader never sees half a file)."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    os.replace(tmp, path)


def pictures_folder(results: Path, single: bool) -> Path:
    """Where the feedback pictures of a submission go: beside its results.json, in a folder of
    their own when its folder holds several notebooks (``single`` False)."""
    return results.parent if single else results.parent / f"{results.stem}.pictures"


def _grade_kwargs(options: Options, results: Path, single: bool) -> dict:
    """``grade_file``'s arguments."""
    return {
        "exercise": options.exercise,
        "limits": options.limits,
        "seed": options.seed,
        "forbidden_imports": options.forbidden_imports,
        "roster": list(options.roster) if options.roster is not None else None,
        "pictures": pictures_folder(results, single),
    }


def grade_one(sub: Submission, options: Options) -> dict:
    """Grade ``sub`` and write its results.json; returns what was written."""
    t0 = time.monotonic()
    key = options.key()
    if not sub.notebook:
        names = sorted(p.name for p in sub.path.iterdir() if not p.name.endswith("results.json"))
        shown = ", ".join(names[:10]) or "nothing"
        message = f"no .ipynb notebook in this folder (found: {shown})"
        data = not_graded(message)
        status = "no_notebook"
    else:
        try:
            result = grade_file(
                sub.path, **_grade_kwargs(options, sub.results, sub.results.name == "results.json")
            )
            data = gradescope(result)
            status = "unreadable" if result.problems else "graded"
            message = "; ".join(result.problems)
        except CannotGrade as exc:
            data, status, message = not_graded(str(exc)), "not_graded", str(exc)
        except Exception as exc:  # the grader's own failure: recorded, never fatal to the batch
            message = f"the grader failed: {type(exc).__name__}: {exc}"
            data, status = not_graded(message), "grader_error"
            data["extra_data"] = {"traceback": traceback.format_exc()[-4000:]}
    data = _annotate(data, sub, key, status, message, time.monotonic() - t0)
    write_json(sub.results, data)
    return data


def _stop(signum, frame):
    raise SystemExit(1)  # unwinds the grading: its kernel and sandbox are cleaned up


def _worker(sub: Submission, options: Options, root: Path) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the batch decides when to stop
    signal.signal(signal.SIGTERM, _stop)
    sandbox.files.ALSO_HIDDEN[:] = [str(root)]  # the kernel sees no other submission
    try:
        grade_one(sub, options)
    finally:
        sys.stdout.flush()
        os._exit(0)  # nothing inherited from the batch process runs at exit


def _end(proc, grace: float = 10.0) -> None:
    """Stop a worker: SIGTERM (it cleans up after itself), then SIGKILL."""
    proc.terminate()
    proc.join(grace)
    if proc.is_alive():
        proc.kill()
        proc.join()


def _failed(sub: Submission, options: Options, why: str, seconds: float) -> dict:
    data = _annotate(not_graded(why), sub, options.key(), "grader_error", why, seconds)
    try:
        write_json(sub.results, data)
    except OSError as exc:  # the row still says what happened
        data["extra_data"]["batch"]["message"] += (
            f" (and {sub.results} could not be written: {exc})"
        )
    return data


def _duration(seconds: float) -> str:
    seconds = int(round(seconds))
    return f"{seconds // 60}m{seconds % 60:02d}s" if seconds >= 60 else f"{seconds}s"


class Progress:
    """One line on stderr: count, rate, time left (rewritten in place on a terminal)."""

    def __init__(self, total: int, stream=None):
        self.total, self.stream = total, stream or sys.stderr
        self.done = self.reused = 0
        self.t0 = time.monotonic()
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()

    def line(self, running: int) -> str:
        graded = self.done - self.reused
        elapsed = time.monotonic() - self.t0
        text = f"[{self.done:>{len(str(self.total))}}/{self.total}]"
        if graded and elapsed > 0:
            rate = graded / elapsed * 60
            left = (self.total - self.done) / (graded / elapsed)
            text += f" {rate:.1f} per minute, about {_duration(left)} left"
        if self.reused:
            text += f", {self.reused} kept from before"
        return text + (f", {running} running" if running else "")

    def update(self, running: int, last: str = "", final: bool = False) -> None:
        text = self.line(running)
        if self.tty:
            self.stream.write("\r" + text.ljust(78) + ("\n" if final else ""))
        elif last or (final and self.done == self.reused):
            self.stream.write(text + (f"  {last}" if last else "") + "\n")
        self.stream.flush()


def grade_all(
    root: Path, csv_path: Path, *, jobs: int = 1, options: Options | None = None, force=False
) -> list[dict]:
    """Grade every submission below ``root``; write the CSV. Returns the rows.

    Raises
    ------
    ValueError
        If ``jobs`` is not positive or ``root`` is not a folder.
    """
    if jobs < 1:
        raise ValueError(f"`jobs` must be positive; got {jobs}")
    root = Path(root)
    if not root.is_dir():
        raise ValueError(f"`DIR` must be a folder; got {str(root)!r}")
    options = options or Options()
    key = options.key()
    subs = discover(root)
    results: dict[Path, dict] = {}
    todo = []
    for sub in subs:
        data = None if force else finished(sub, key)
        if data is None:
            todo.append(sub)
        else:
            results[sub.path] = data
    if todo:
        _warm_up()
    progress = Progress(len(subs))
    progress.done = progress.reused = len(results)
    progress.update(0, final=not todo)
    ctx = multiprocessing.get_context("fork")
    running: dict[int, tuple[multiprocessing.Process, Submission, float]] = {}
    hard_limit = options.limits.notebook + OVERHEAD
    try:
        while todo or running:
            while todo and len(running) < jobs:
                sub = todo.pop(0)
                proc = ctx.Process(target=_worker, args=(sub, options, root), daemon=False)
                proc.start()
                running[proc.sentinel] = (proc, sub, time.monotonic())
            ready = wait(list(running), timeout=1.0)
            now = time.monotonic()
            for sentinel in list(running):
                proc, sub, started = running[sentinel]
                overdue = now - started > hard_limit
                if sentinel not in ready and not overdue:
                    continue
                if overdue:
                    _end(proc)
                proc.join()
                del running[sentinel]
                data = None if overdue else _read(sub.results)
                if data is None:
                    why = (
                        f"the grader did not finish within {hard_limit:g} s"
                        if overdue
                        else f"the grader's process ended without a result (exit {proc.exitcode})"
                    )
                    data = _failed(sub, options, why, now - started)
                results[sub.path] = data
                progress.done += 1
                progress.update(len(running), last=_label(root, sub))
            if not ready:
                progress.update(len(running))
        progress.update(0, final=True)
    finally:
        for proc, _, _ in running.values():  # interrupted: stop what is still running
            _end(proc)
        rows = [_row(root, sub, results[sub.path]) for sub in subs if sub.path in results]
        write_csv(csv_path, rows)
    return rows


def _warm_up() -> None:
    """Probe the kernel's isolation and find its interpreter once, here, rather than in every
    worker; import the scipy the references compute with, which the workers then inherit, and
    do here what every grading would otherwise do again in its worker (half the grader's
    own time per notebook): import the exercises, the cell scanner's IPython and the kernel
    spec, list the files the kernel gets and compile the notebook schema's validator."""
    for name in (
        *trajgen.SCIPY_SUBPACKAGES,
        "IPython.core.inputtransformer2",
        "ipykernel.kernelspec",
    ):
        importlib.import_module(name)
    try:
        exercises()
        sandbox.files.kernel_sources()
    except Exception:  # a broken exercise module (AUTOGRADER_EXERCISES): each grading says so
        pass
    nbformat.validate(nbformat.v4.new_notebook())
    with sandbox.account() as acct, tempfile.TemporaryDirectory(prefix="autograder-") as tmp:
        os.chmod(tmp, 0o711)
        try:
            sandbox.find_interpreter(acct, Path(tmp), sandbox.isolation(acct.separate))
        except sandbox.SandboxError:
            pass  # each grading reports it


def _read(path: Path) -> dict | None:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        return data if "batch" in data.get("extra_data", {}) else None
    except (OSError, ValueError):
        return None


def _label(root: Path, sub: Submission) -> str:
    return str(sub.path.relative_to(root))


def _row(root: Path, sub: Submission, data: dict) -> dict:
    b = data["extra_data"]["batch"]
    return {
        "submission": _label(root, sub),
        "exercise": data["extra_data"].get("exercise") or "",
        "status": b["status"],
        "total": b["total"],
        "max_score": b["max_score"] if b["max_score"] is not None else "",
        "questions": b["questions"],
        "limits": "; ".join(b["limits"]),
        "flags": "; ".join(b["flags"]),
        "seconds": b["seconds"],
        "message": b["message"],
    }


def qid_key(qid: str):
    """Sort key of question ids: "1.10" after "1.9"."""
    return tuple(int(p) if p.isdigit() else p for p in qid.split("."))


@dataclass
class Entry:
    """A submission, what its results.json says (``data``; None: not graded yet) and its row
    of the CSV gradebook (``row``)."""

    sub: Submission
    label: str
    data: dict | None
    row: dict | None

    @property
    def extra(self) -> dict:
        return (self.data or {}).get("extra_data", {})

    @property
    def isolation(self) -> dict:
        return self.extra.get("batch", {}).get("isolation", {})

    def picture(self, qid: str) -> Path | None:
        """The feedback picture of question ``qid``, if it was drawn and is there."""
        if qid not in self.extra.get("pictures", {}):
            return None
        single = self.sub.results.name == "results.json"
        path = pictures_folder(self.sub.results, single) / f"feedback-{qid}.png"
        return path if path.is_file() else None


def entries(root: Path) -> list[Entry]:
    """The submissions below ``root`` with the results already beside them (none are graded)."""
    root = Path(root)
    out = []
    for sub in discover(root):
        data = _read(sub.results)
        out.append(Entry(sub, _label(root, sub), data, _row(root, sub, data) if data else None))
    return out


def write_csv(path: Path, rows: list[dict]) -> None:
    """The gradebook: one row per submission, one column per question seen in the batch."""
    qids = sorted({q for r in rows for q in r["questions"]}, key=qid_key)
    head = ["submission", "exercise", "status", "total", "max_score", *qids]
    head += ["limits", "flags", "seconds", "message"]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    with tmp.open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(head)
        for r in rows:
            scores = [r["questions"].get(q, "") for q in qids]
            w.writerow(
                [r["submission"], r["exercise"], r["status"], r["total"], r["max_score"], *scores]
                + [r["limits"], r["flags"], r["seconds"], r["message"]]
            )
    os.replace(tmp, path)
