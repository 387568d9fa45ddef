"""Grade one submission: run it in its own kernel, then score its answers against the reference.

The notebook's code cells run as they are, in a sandbox (:mod:`autograder.sandbox`), followed by
one grader cell per question. Each grader cell calls the student's function on that question's
cases (or reads the entered values) and prints the results as JSON behind a marker that changes
with every grading (:mod:`autograder.running.channel`). Back in this process the JSON is checked
for its shape and compared with the reference implementation; no object from the student's kernel is
ever unpickled or imported here. Before anything runs, the cells are scanned for imports of the
reference or of the grader (:mod:`autograder.running.scan`).

Hidden cases are drawn from a generator seeded with a hash of the submitted file, so grading the
same file twice gives the same cases and the same result.
"""

from __future__ import annotations

import hashlib
import time
from dataclasses import dataclass, field
from difflib import get_close_matches
from pathlib import Path

import numpy as np

from ..authoring.spec import GROUP_WEIGHTS, Exercise, FunctionQuestion, ValueQuestion
from ..check.compare import Outcome, call_outcome, compare_item, compare_outputs, decode
from ..exercises import EXERCISES
from ..reporting import feedback_plot
from ..sandbox import Limits
from . import causes, channel, diagnose, runner, scan, students
from .submission import code_cells, identify, parse

#: What to do with a question whose answer uses the reference or the grader's internals.
FORBIDDEN_IMPORTS = ("flag", "zero")

#: Gradescope visibility of each group of checks: hidden cases and the properties measured on
#: them appear once grades are published; entered values are shown without the expected numbers.
VISIBILITY = {
    "public": "visible",
    "answers": "visible",
    "hidden": "after_published",
    "properties": "after_published",
}


class CannotGrade(RuntimeError):
    """The grader itself could not grade (the message says why); nothing was scored."""


@dataclass
class Group:
    """One group of checks of a question (public, hidden, properties, or answers)."""

    kind: str
    weight: float
    cases: list[tuple[str, Outcome]]

    @property
    def passed(self) -> int:
        return sum(o.passed for _, o in self.cases)

    @property
    def fraction(self) -> float:
        return self.passed / len(self.cases) if self.cases else 0.0

    @property
    def visibility(self) -> str:
        return VISIBILITY[self.kind]


@dataclass
class QuestionResult:
    qid: str
    title: str
    points: float
    names: list[str]
    groups: list[Group] = field(default_factory=list)
    #: One sentence when the whole question failed for one reason (not done, missing, ...).
    summary: str = ""
    #: The real cause, named first in the question's section: the cell or the calls that
    #: raised (the exception, the student's line, the cell), a failed import, a time limit.
    cause: list[str] = field(default_factory=list)
    #: Why the question scores 0 whatever its checks say (the answer used the reference, or
    #: the notebook tampered with its grading).
    void: str = ""
    #: Named mistakes that explain wrong results, most frequent first (misconceptions keys).
    mistakes: list[str] = field(default_factory=list)
    #: Answers that fit another identifier's numbers: why (shown), and which identifier.
    flag: str = ""
    flag_id: str = ""
    #: The feedback picture (data), the group of checks it belongs to, and its PNG once drawn.
    figure: object = None
    figure_group: str = ""
    picture: str = ""

    @property
    def score(self) -> float:
        total = sum(g.weight for g in self.groups)
        if not total or self.void:
            return 0.0
        return round(self.points * sum(g.weight * g.fraction for g in self.groups) / total, 4)

    @property
    def status(self) -> str:
        if self.void:
            return "scored 0"
        if self.score >= self.points - 1e-9:
            return "full marks"
        return "partial credit" if self.score > 0 else "no credit"


@dataclass
class CellProblem:
    """A notebook cell that raised, ran out of time, or ended the kernel."""

    cell: int
    first_line: str
    status: str
    error: str
    traceback: str = ""
    note: str = ""
    #: The student's line that raised or was running, and the known reason of the error.
    where: str = ""
    known: str = ""


@dataclass
class GradeResult:
    path: str
    exercise: str | None
    title: str
    identified_by: str
    seed: int | None
    questions: list[QuestionResult]
    problems: list[str] = field(default_factory=list)  # why the notebook scored nothing
    cells: list[CellProblem] = field(default_factory=list)
    #: Numbers of the cells that still raise NotImplementedError (unfinished answers).
    unfinished: list[int] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    seconds: float = 0.0
    #: Limits the notebook hit: ``{"limit", "cell", "text"}`` (cell 0: the grading cells).
    limits: list[dict] = field(default_factory=list)
    #: Uses of the reference or of the grader's internals (``scan.Finding.to_json``), with the
    #: questions each can serve, and grading output the notebook tampered with.
    findings: list[dict] = field(default_factory=list)
    integrity: list[str] = field(default_factory=list)
    #: The identifier read from the notebook's source, its numbers, and what looks wrong
    #: about either (a second STUDENT_ID, answers fitting someone else's numbers).
    student_id: str = ""
    numbers: dict = field(default_factory=dict)
    flags: list[str] = field(default_factory=list)

    @property
    def score(self) -> float:
        return round(sum(q.score for q in self.questions), 4)

    @property
    def max_score(self) -> float:
        return float(sum(q.points for q in self.questions))


def submission_seed(data: bytes) -> int:
    """Seed of the hidden cases: the first 8 bytes of the file's SHA-256."""
    return int.from_bytes(hashlib.sha256(data).digest()[:8], "big")


def hidden_cases(exercise: Exercise, seed: int) -> dict[str, list]:
    """The hidden cases of every function question, drawn reproducibly from ``seed``."""
    out = {}
    for n, q in enumerate(exercise.questions):
        if isinstance(q, FunctionQuestion):
            out[q.qid] = q.hidden(np.random.default_rng([seed, n]))
    return out


def _empty(exercise: Exercise, why: str) -> list[QuestionResult]:
    return [
        QuestionResult(q.qid, q.title, q.points, q.names, summary=why) for q in exercise.questions
    ]


def grade_file(
    path,
    *,
    exercise: str | None = None,
    limits: Limits | None = None,
    seed: int | None = None,
    forbidden_imports: str = "flag",
    roster: list[str] | None = None,
    pictures=None,
) -> GradeResult:
    """Grade the notebook at ``path``.

    Parameters
    ----------
    path : str or Path
        The submission.
    exercise : str, optional
        Grade as this exercise ("ex1"); by default the notebook's metadata decides (then its
        file name). A notebook whose metadata names another exercise scores nothing.
    limits : Limits, optional
        Time limits.
    seed : int, optional
        Seed of the hidden cases; by default derived from the file's bytes.
    forbidden_imports : {"flag", "zero"}
        A question whose answer uses the reference implementation or the grader's internals
        is flagged (``"flag"``), or also scored 0 (``"zero"``).
    roster : list of str, optional
        The class's student identifiers: answers that fit another one's numbers are flagged.
    pictures : str or Path, optional
        Folder for the feedback pictures (``feedback-<question>.png``); none are drawn without.

    Raises
    ------
    CannotGrade
        When the file cannot be read, no exercise can be decided, or no kernel starts.
    """
    t0 = time.monotonic()
    if forbidden_imports not in FORBIDDEN_IMPORTS:
        raise ValueError(
            f"`forbidden_imports` must be one of {FORBIDDEN_IMPORTS}; got {forbidden_imports!r}"
        )
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise CannotGrade(f"cannot read {path}: {exc.strerror or exc}") from None
    sub = parse(path, data)
    who = identify(sub, exercise)
    if who.key is None:
        raise CannotGrade(who.how)
    ex = EXERCISES[who.key]
    result = GradeResult(str(path), ex.key, ex.title, who.how, None, [], notes=list(sub.notes))
    if sub.nb is None or who.mismatch:
        why = sub.problem or who.mismatch
        result.problems.append(why)
        result.questions = _empty(ex, "not graded: " + why)
        result.seconds = time.monotonic() - t0
        return result
    limits = limits or Limits()
    result.seed = submission_seed(data) if seed is None else seed
    _scan(sub.nb, ex, result)
    ctx = students.context(ex, code_cells(sub.nb), roster)
    result.student_id, result.numbers, result.flags = ctx.student_id, ctx.numbers, ctx.flags
    _grade_notebook(sub.nb, ex, result, limits, ctx)
    _apply_findings(result, forbidden_imports)
    result.flags += [q.flag for q in result.questions if q.flag]
    if pictures is not None:
        feedback_plot.write_pictures(result.questions, pictures)
    result.seconds = time.monotonic() - t0
    return result


@dataclass
class _Notebook:
    """The submission's code cells as they ran: their sources, their runs, the answer cells of
    each question, and the names a cell that raised left undefined (name -> cell, failure)."""

    cells: list[tuple[int, str]]
    answers: dict[str, list[int]]
    runs: dict[int, runner.CellRun] = field(default_factory=dict)
    undefined: dict[str, tuple[int, causes.Failure]] = field(default_factory=dict)

    def failure(self, number: int) -> causes.Failure:
        run = self.runs[number]
        return causes.failure(
            run.ename, run.evalue, run.traceback, self.cells, number, self.undefined
        )

    def call_failure(self, call: dict, qid: str) -> causes.Failure:
        ename, _, evalue = str(call.get("error", "")).partition(": ")
        answer = (self.answers.get(qid) or [None])[0]
        return causes.failure(
            ename,
            evalue,
            call.get("traceback", ""),
            self.cells,
            None,
            self.undefined,
            prefer=answer,
        )


def _answer_cells(nb, ex: Exercise) -> dict[str, list[int]]:
    """Question id -> the cells that answer it: marked as its answer, or defining its names."""
    out: dict[str, list[int]] = {q.qid: [] for q in ex.questions}
    for number, cell in enumerate(nb.cells, start=1):
        if cell.cell_type != "code":
            continue
        marked = cell.get("metadata", {}).get("trajgen", {})
        marked = marked.get("question") if isinstance(marked, dict) else None
        for q in ex.questions:
            if marked == q.qid or causes.defines(cell.source, q.names):
                out[q.qid].append(number)
    return out


def _grade_notebook(nb, ex: Exercise, result: GradeResult, limits: Limits, ctx) -> None:
    hidden = hidden_cases(ex, result.seed)
    cells = code_cells(nb)
    book = _Notebook(cells, _answer_cells(nb, ex))
    factor = {n: q.time_factor for q in ex.questions for n in book.answers[q.qid]}
    ch = channel.Channel.new()
    specs = []
    for q in ex.questions:
        call_time = limits.for_question(q.time_factor)[1]
        spec = {"qid": q.qid, "kind": q.kind, "names": q.names, "timeout": call_time}
        if isinstance(q, FunctionQuestion):
            spec["cases"] = [c.to_json() for c in (*q.public, *hidden[q.qid])]
            spec["isolate"] = q.isolate
        specs.append(spec)
    sources = [src for _, src in cells] + [ch.grader_cell(s) for s in specs]
    n_student = len(cells)
    timeouts = [limits.for_question(factor.get(n, 1.0))[0] for n, _ in cells] + [
        s["timeout"] * max(1, len(s.get("cases", []))) + 10 for s in specs
    ]
    try:
        execution = runner.execute(
            sources,
            timeouts,
            limits=limits,
            prelude=ch.prelude(),
            marker=ch.marker,
            marked=set(range(n_student, len(sources))),
        )
    except runner.KernelUnavailable as exc:
        raise CannotGrade(str(exc)) from None
    result.notes += execution.notes
    for (number, src), run in zip(cells, execution.runs[:n_student]):
        book.runs[number] = run
        _note_cell(result, book, number, src, run)
        _note_limit(result, number, run, book)
    for q, spec, run in zip(ex.questions, specs, execution.runs[n_student:]):
        _note_limit(result, 0, run, book)
        payload, tampered = ch.read(run.marked, spec)
        if tampered:
            result.integrity.append(f"question {q.qid}: {tampered}")
        if payload is None:
            why = f"scored 0: {tampered}" if tampered else _lost(run, q)
            result.questions.append(
                QuestionResult(q.qid, q.title, q.points, q.names, summary=why, void=tampered)
            )
        elif isinstance(q, FunctionQuestion):
            res = _score_function(q, hidden[q.qid], payload)
            _function_cause(q, res, payload, book, spec["timeout"])
            result.questions.append(res)
        else:
            res = _score_values(q, payload, ctx)
            _value_cause(q, res, book)
            result.questions.append(res)


def _lost(run: runner.CellRun, q) -> str:
    what = ", ".join(q.names)
    if run.limit and run.limit != "cell_time":
        return f"grading {what} hit {run.limit_text} and the kernel was stopped"
    if run.status == "died":
        return f"the kernel died while {what} was being graded (os._exit, a crash, or memory)"
    if run.status in ("timeout", "unresponsive"):
        return f"grading {what} ran out of time and the kernel did not recover"
    if run.status == "not_run":
        return f"{what} could not be graded: the kernel was lost too many times"
    return f"grading {what} produced no result ({run.ename}: {run.evalue})".rstrip(": ()")


def _note_cell(result: GradeResult, book: _Notebook, number: int, src: str, run) -> None:
    if run.status == "ok":
        return
    if run.status == "error" and run.ename == "NotImplementedError":
        result.unfinished.append(number)
        return
    first = next((ln.strip() for ln in src.splitlines() if ln.strip()), "")
    failure = book.failure(number)
    error = {
        "error": f"raised {failure.error}",
        "timeout": "ran out of time and was interrupted",
        "unresponsive": "ran out of time and the kernel did not respond to an interrupt",
        "died": "ended the kernel (os._exit, a crash, or memory)",
        "not_run": "was not run",
    }.get(run.status, run.status)
    if run.limit and run.status in ("died", "unresponsive"):
        error = f"hit {run.limit_text}; the kernel was stopped"
    elif run.cause:
        error = f"broke the kernel: {run.cause}"
    elif run.limit and run.status == "error":
        error += f" (it hit {run.limit_text})"
    if run.status == "error":
        for name in causes.bound_from(src, causes.raised_at(run.traceback, book.cells, number)):
            book.undefined.setdefault(name, (number, failure))
    result.cells.append(
        CellProblem(
            number,
            first[:70],
            run.status,
            error,
            run.traceback,
            run.note,
            where=failure.where if run.status == "error" else causes.running(failure.where),
            known=failure.known if run.status == "error" else "",
        )
    )


def _missing(q, payload, name) -> str:
    defined = payload.get("defined", [])
    close = get_close_matches(name, defined, n=3, cutoff=0.8)
    text = f"`{name}` is not defined after running the notebook"
    if close:
        return (
            text + f"; found {', '.join(f'`{c}`' for c in close)}: was it renamed? "
            f"Keep the name `{name}`"
        )
    return text + "; was its cell deleted, or did the cell fail before defining it?"


def _score_function(q: FunctionQuestion, hidden, payload) -> QuestionResult:
    res = QuestionResult(q.qid, q.title, q.points, q.names)
    status = payload.get("status")
    if status == "missing":
        res.summary = _missing(q, payload, q.name) + f" (expected `def {q.signature}`)"
        return res
    if status == "not_callable":
        res.summary = (
            f"`{q.name}` is a {payload.get('type')}, not a function (expected `def {q.signature}`)"
        )
        return res
    cases = [*q.public, *hidden]
    calls = payload.get("cases", [])
    if len(calls) != len(cases):
        res.summary = "the grading cell returned an unexpected number of results"
        return res
    names = [o.name for o in q.outputs]
    tols = [o.tol for o in q.outputs]
    outcomes, gots = [], []
    for case, call in zip(cases, calls):
        o = call_outcome(call)
        got = None
        if o is None:
            got = decode(call["value"])
            o = compare_outputs(got, q.expected(case), names, tols)
        o.why = case.why
        outcomes.append((f"{case.label}: {case.call_text(q.name)}", o))
        gots.append(got if call.get("status") == "ok" else _NO_RESULT)
    n_pub = len(q.public)
    groups = [("public", outcomes[:n_pub]), ("hidden", outcomes[n_pub:])]
    if q.properties:
        props = []
        for prop in q.properties:
            for case, got, (_, o) in zip(hidden, gots[n_pub:], outcomes[n_pub:]):
                label = f"{prop.name}, {case.label}: {case.call_text(q.name)}"
                if got is _NO_RESULT:
                    props.append(
                        (
                            label,
                            Outcome(
                                False, got=o.got, problem="no result to check", status=o.status
                            ),
                        )
                    )
                    continue
                try:
                    ok, message = prop.check(case, got)
                except Exception as exc:  # a property must never crash the grading
                    ok, message = False, f"could not check ({type(exc).__name__}: {exc})"
                props.append(
                    (
                        label,
                        Outcome(
                            bool(ok), problem="" if ok else message, status="ok" if ok else "wrong"
                        ),
                    )
                )
        groups.append(("properties", props))
    weights = {k: GROUP_WEIGHTS[k] for k, _ in groups}
    if not q.properties:
        weights["hidden"] = GROUP_WEIGHTS["hidden"] + GROUP_WEIGHTS["properties"]
    res.groups = [Group(k, weights[k], cs) for k, cs in groups]
    diagnose.annotate_function(q, cases, gots, outcomes, res, _NO_RESULT)
    if all(o.status == "not_implemented" for _, o in outcomes):
        res.summary = f"not done yet: `{q.name}` still raises NotImplementedError"
    return res


_NO_RESULT = object()


def _score_values(q: ValueQuestion, payload, ctx) -> QuestionResult:
    res = QuestionResult(q.qid, q.title, q.points, q.names)
    values = payload.get("values", {})
    cases = []
    unanswered = []
    got = {}
    expected = q.right(ctx.numbers)
    for item in q.items:
        entry = values.get(item.name, {"status": "missing"})
        n = len(item.labels) if item.elementwise else 1
        labels = [f"{item.name}[{i}] ({lab})" for i, lab in enumerate(item.labels)] or [item.name]
        if entry.get("status") != "ok":
            why = _missing(q, payload, item.name)
            cases += [
                (lab, Outcome(False, got="not defined", problem=why, status="missing"))
                for lab in labels[:n]
            ]
            unanswered.append(item.name)
            continue
        got[item.name] = decode(entry["value"])
        if got[item.name] is None:
            unanswered.append(item.name)
            cases += [
                (
                    lab,
                    Outcome(
                        False, got="None", problem="not answered yet", status="not_implemented"
                    ),
                )
                for lab in labels[:n]
            ]
            continue
        cases += compare_item(
            got[item.name],
            expected[item.name],
            item.tol,
            elementwise=item.elementwise,
            labels=item.labels,
            name=item.name,
        )
    res.groups = [Group("answers", 1.0, cases)]
    diagnose.annotate_values(q, ctx, got, cases, res)
    if len(unanswered) == len(q.items):
        res.summary = f"{', '.join(unanswered)} not answered"
    return res


def _note_limit(result: GradeResult, number: int, run: runner.CellRun, book: _Notebook) -> None:
    """Record the limit a cell hit (``number`` 0: a grading cell), once per limit and cell,
    with the line that was running when it was a time limit."""
    if not run.limit or (run.status == "not_run" and result.limits):
        return
    entry = {"limit": run.limit, "cell": number, "text": run.limit_text}
    if run.limit_detail:
        entry["detail"] = run.limit_detail
    if number and run.limit == "cell_time":
        entry["where"] = causes.running(book.failure(number).where)
    if entry not in result.limits:
        result.limits.append(entry)


def _calls_share(k: int, n: int) -> str:
    return "every call" if k == n else f"{k} of {n} calls"


def _function_cause(q: FunctionQuestion, res: QuestionResult, payload, book, seconds) -> None:
    """Name what made the function's cases fail, before the cases: the cell that failed before
    defining it, or the error (and its line) the calls raised, or the time-outs."""
    if payload.get("status") == "missing":
        for number in book.answers[q.qid]:
            failed = _cell_failed(book, number)
            if failed:
                what, where, notes = failed
                res.cause = [f"`{q.name}` was never defined: cell {number} {what} {where}".rstrip()]
                res.cause += notes
                res.summary = ""
                return
        return
    calls = payload.get("cases") or []
    errors = [c for c in calls if c.get("status") == "error"]
    if errors:
        f, k = causes.most_common([book.call_failure(c, q.qid) for c in errors])
        res.cause.append(f"{_calls_share(k, len(calls))} raised {f.error} {f.where}".rstrip())
        res.cause += [f.known] if f.known else []
        if len(errors) > k:
            res.cause.append(f"({len(errors) - k} other calls raised other errors: see below)")
    slow = [c for c in calls if c.get("status") == "timeout"]
    if slow:
        where = causes.running(book.call_failure(slow[0], q.qid).where)
        share = _calls_share(len(slow), len(calls))
        res.cause.append(f"{share} did not return within {seconds:g} s {where}".rstrip())
        res.cause.append(f"Hint: {causes.VECTORISE}.")


def _value_cause(q: ValueQuestion, res: QuestionResult, book) -> None:
    """Name the failure of the cell that computes the answers, before the answers: a crashed
    cell is not an unanswered question. The stub (NotImplementedError) is "not done yet"."""
    for number in book.answers[q.qid]:
        run = book.runs.get(number)
        if run is not None and run.status == "error" and run.ename == "NotImplementedError":
            if res.summary:  # the answer is still the stub
                res.summary = f"not done yet: {res.summary}"
            return
        failed = _cell_failed(book, number)
        if not failed:
            continue
        what, where, notes = failed
        res.cause = [f"cell {number} {what} {where}".rstrip(), *notes]
        for g in res.groups:
            for _, o in g.cases:
                if o.status in ("missing", "not_implemented"):
                    o.status, o.got = "error", "not set"
                    o.problem = f"not assigned: cell {number} {what} before it was"
        res.summary = ""
        return
    for g in res.groups:  # the cell ran, not the stub: the answers were left None
        for _, o in g.cases:
            if o.status == "not_implemented":
                o.status, o.problem = "wrong", "None: the answer cell ran without setting it"


def _cell_failed(book: _Notebook, number: int) -> tuple[str, str, list[str]] | None:
    """What cell ``number`` did instead of finishing, ``(what, where, notes)``, or None when it
    finished (or is the stub, which raises NotImplementedError)."""
    run = book.runs.get(number)
    if run is None or run.status == "ok" or run.ename == "NotImplementedError":
        return None
    f = book.failure(number)
    if run.status == "error":
        return f"raised {f.error}", f.where, [f.known] if f.known else []
    if run.limit:
        hint = [f"Hint: {causes.VECTORISE}."] if run.limit == "cell_time" else []
        return f"hit {run.limit_text}", causes.running(f.where), hint
    what = {"not_run": "was not run", "died": "ended the kernel"}.get(run.status, "ran out of time")
    return what, "", []


def _scan(nb, ex: Exercise, result: GradeResult) -> None:
    """Record the cells' uses of the reference or of the grader (:mod:`autograder.running.scan`)."""
    cells = [
        (i, c.source, c.get("metadata", {}))
        for i, c in enumerate(nb.cells, start=1)
        if c.cell_type == "code"
    ]
    found = scan.scan_cells(cells)
    served = scan.attribute(found, cells, ex.questions)
    for k, f in enumerate(found):
        qids = served[k]
        entry = {**f.to_json(), "text": f.describe()}
        entry["questions"] = sorted(qids) if qids else None
        result.findings.append(entry)


def _apply_findings(result: GradeResult, policy: str) -> None:
    """With ``policy`` "zero", the questions a finding can serve score 0 (all of them when it
    cannot be tied to any)."""
    if policy != "zero":
        return
    for f in result.findings:
        qids = f["questions"] or [q.qid for q in result.questions]
        for q in result.questions:
            if q.qid in qids and not q.void:
                what = scan.FORBIDDEN.get(f["module"].split(".")[0], f["module"])
                q.void = f"its answer uses {what} (cell {f['cell']}, line {f['line']})"
