"""The class report: ``python -m autograder report DIR --html class.html``, or
``grade-all DIR ... --report class.html`` at the end of a batch.

One HTML page that needs nothing else to be read, offline: its pictures are inline data URLs, it
loads no script, style or font. It shows how the class did (histograms of the totals and of each
question's score, per exercise), the named mistakes by frequency (each with its sentence and one
example picture), the integrity flags with the submissions concerned (uses of the reference,
tampering, answers fitting other numbers, limits hit), the slowest submissions, and a table of
every submission linking to its ``results.json`` and feedback pictures.

It is drawn from the ``results.json`` files already beside the submissions, through the very rows
the CSV gradebook is written from (:func:`autograder.reporting.batch.entries`), so that its
numbers are the CSV's.
"""

from __future__ import annotations

import base64
import html
import io
import os
import statistics
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import quote

import numpy as np

from .batch import Entry, entries, qid_key
from .report import limit_sentence

#: Statuses whose total is a score (a notebook that could not be read is graded 0).
SCORED = ("graded", "unreadable")
SLOWEST = 10
_COLOR = "#1f5fbf"


def _esc(text) -> str:
    return html.escape(str(text), quote=True)


def _data_url(png: bytes) -> str:
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")


def _img(png: bytes, alt: str, cls: str = "") -> str:
    extra = f' class="{cls}"' if cls else ""
    return f'<img{extra} alt="{_esc(alt)}" src="{_data_url(png)}">'


def _count(n: int, word: str) -> str:
    return f"{n} {word}{'s' * (n != 1)}"


def _pts(x) -> str:
    return f"{float(x):.2f}"


def _anchor(label: str) -> str:
    return "s-" + "".join(c if c.isalnum() else "-" for c in label)


def _link(target: Path, page: Path, text: str) -> str:
    href = quote(os.path.relpath(Path(target).resolve(), page.parent).replace(os.sep, "/"))
    return f'<a href="{_esc(href)}">{_esc(text)}</a>'


def _sub_link(e: Entry) -> str:
    return f'<a href="#{_anchor(e.label)}">{_esc(e.label)}</a>'


# --- Pictures ----------------------------------------------------------------------------------


def _histograms(title: str, panels: list[tuple[str, list[float], float]]) -> bytes:
    """One row of histograms: ``(label, values, maximum)`` per panel; PNG bytes."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    n = len(panels)
    fig = Figure(figsize=(min(3.1 * n, 12.4) + 0.4, 2.7), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    for i, (label, values, top) in enumerate(panels):
        ax = fig.add_subplot(1, n, i + 1)
        # Eleven bins centred on 0, a tenth of the maximum, ..., the maximum: full marks and
        # nothing each have a bar of their own.
        width = (top if top > 0 else 1.0) / 10
        edges = (np.arange(12) - 0.5) * width
        counts, _ = np.histogram(np.clip(values, 0.0, 10 * width), bins=edges)
        ax.bar(edges[:-1] + width / 2, counts, width=0.9 * width, color=_COLOR)
        ax.set_xlim(edges[0], edges[-1])
        ax.set_title(label, fontsize=9)
        ax.set_xlabel("points", fontsize=8)
        ax.yaxis.get_major_locator().set_params(integer=True)
        ax.tick_params(labelsize=8)
        ax.grid(axis="y", alpha=0.3)
        if i == 0:
            ax.set_ylabel("submissions", fontsize=8)
    fig.suptitle(title, fontsize=10)
    out = io.BytesIO()
    fig.savefig(out, format="png", metadata={"Software": None})
    return out.getvalue()


# --- What the page shows ------------------------------------------------------------------------


@dataclass
class _Exercise:
    key: str
    title: str
    max_score: float
    questions: dict[str, tuple[str, float]]  # qid -> (title, points)
    entries: list[Entry] = field(default_factory=list)


def _exercises(scored: list[Entry]) -> list[_Exercise]:
    """The exercises of the batch, with their questions (titles and points from the registry,
    else from the results)."""
    from ..exercises import EXERCISES

    out: dict[str, _Exercise] = {}
    for e in scored:
        key = e.row["exercise"]
        if key not in out:
            ex = EXERCISES.get(key)
            if ex is not None:
                qs = {q.qid: (q.title, float(q.points)) for q in ex.questions}
                out[key] = _Exercise(key, ex.title, ex.max_score, qs)
            else:
                qs = {q: (q, 0.0) for q in sorted(e.row["questions"], key=qid_key)}
                out[key] = _Exercise(key, key, float(e.row["max_score"] or 0), qs)
        out[key].entries.append(e)
    return [out[k] for k in sorted(out, key=lambda k: (len(k), k))]  # ex10 after ex9


def _summary(exercises: list[_Exercise], es: list[Entry], page: Path) -> str:
    statuses = Counter(e.row["status"] if e.row else "not graded yet" for e in es)
    counts = ", ".join(f"{n} {s}" for s, n in sorted(statuses.items()))
    rows = []
    for ex in exercises:
        totals = [float(e.row["total"]) for e in ex.entries]
        rows.append(
            f'<tr data-exercise="{_esc(ex.key)}"><td>{_esc(ex.title)}</td>'
            f'<td class="n">{len(totals)}</td>'
            f'<td class="n" data-value="{statistics.fmean(totals):.4f}">'
            f"{_pts(statistics.fmean(totals))}</td>"
            f'<td class="n" data-value="{statistics.median(totals):.4f}">'
            f"{_pts(statistics.median(totals))}</td>"
            f'<td class="n">{_pts(min(totals))}</td><td class="n">{_pts(max(totals))}</td>'
            f'<td class="n">{ex.max_score:g}</td></tr>'
        )
    table = (
        '<table id="summary-table"><tr><th>exercise</th><th>scored</th><th>mean</th>'
        "<th>median</th><th>lowest</th><th>highest</th><th>out of</th></tr>"
        + "".join(rows)
        + "</table>"
        if rows
        else "<p>No submission has a score yet.</p>"
    )
    open_net = [e for e in es if e.data and not e.isolation.get("network", True)]
    warning = ""
    if open_net:
        note = open_net[0].isolation.get("note", "")
        warning = (
            f'<p class="warn" id="not-isolated"><strong>Not isolated:</strong> for '
            f"{len(open_net)} of {_count(len(es), 'submission')} {_esc(note)}.</p>"
        )
    return (
        f'<section id="summary"><h2>Summary</h2>{warning}<p>{_count(len(es), "submission")}: '
        f"{_esc(counts)}.</p>{table}</section>"
    )


def _distributions(exercises: list[_Exercise]) -> str:
    if not exercises:
        return ""
    totals = [
        (ex.title, [float(e.row["total"]) for e in ex.entries], ex.max_score) for ex in exercises
    ]
    parts = [
        '<section id="totals"><h2>Totals</h2>',
        _img(
            _histograms("Totals of each exercise", totals),
            "Histograms of the totals: "
            + "; ".join(f"{t}: {len(v)} submissions" for t, v, _ in totals),
            "wide",
        ),
        '</section><section id="questions"><h2>Questions</h2>',
    ]
    for ex in exercises:
        panels = [
            (
                f"{qid} {title}",
                [float(e.row["questions"].get(qid, 0.0)) for e in ex.entries],
                points,
            )
            for qid, (title, points) in ex.questions.items()
        ]
        parts.append(
            _img(
                _histograms(f"{ex.title}: each question's score", panels),
                f"Histograms of the question scores of {ex.title}",
                "wide",
            )
        )
    parts.append("</section>")
    return "".join(parts)


def _mistakes(scored: list[Entry], page: Path) -> str:
    from ..exercises import CATALOGUE

    made: dict[str, list[tuple[Entry, str]]] = {}
    for e in scored:
        for qid, keys in sorted(e.extra.get("mistakes", {}).items()):
            for key in keys:
                made.setdefault(key, []).append((e, qid))
    if not made:
        return '<section id="mistakes"><h2>Named mistakes</h2><p>None was named.</p></section>'
    rows = []
    for key in sorted(made, key=lambda k: (-len(made[k]), k)):
        who = made[key]
        m = CATALOGUE.get(key)
        short, sentence = (m.short, m.message) if m else (key, "")
        example = next(((e, q, p) for e, q in who if (p := e.picture(q)) is not None), None)
        shown = (
            _img(
                example[2].read_bytes(),
                f"The feedback picture of {example[0].label}, question {example[1]}: {short}",
                "ex",
            )
            + f'<br><span class="muted">{_esc(example[0].label)}, question {example[1]} '
            f"({_link(example[2], page, 'full size')})</span>"
            if example
            else '<span class="muted">no picture for this question</span>'
        )
        qids = sorted({q for _, q in who}, key=qid_key)
        rows.append(
            f'<tr data-mistake="{_esc(key)}" data-count="{len(who)}"><td class="n">{len(who)}</td>'
            f"<td><strong>{_esc(short)}</strong> <code>{_esc(key)}</code> "
            f"(question {_esc(', '.join(qids))})<br>{_esc(sentence)}<br>"
            f'<span class="who">{", ".join(_sub_link(e) for e, _ in who)}</span></td>'
            f"<td>{shown}</td></tr>"
        )
    return (
        '<section id="mistakes"><h2>Named mistakes</h2><table id="mistakes-table"><tr>'
        "<th>times</th><th>mistake, its sentence, and who made it</th><th>an example</th></tr>"
        + "".join(rows)
        + "</table></section>"
    )


def _integrity(es: list[Entry]) -> str:
    kinds = {
        "reference": "Uses of the reference or of the grader's internals",
        "tampering": "Tampering with the grading output",
        "numbers": "STUDENT_ID problems and answers fitting other numbers",
        "limits": "Limits hit",
    }
    found: dict[str, list[tuple[Entry, str]]] = {k: [] for k in kinds}
    for e in es:
        x = e.extra
        for f in x.get("forbidden_imports", []):
            qids = f.get("questions") or []  # None: it cannot be tied to one question
            serves = f"serves {', '.join(qids)}" if qids else "not tied to one question"
            found["reference"].append((e, f"{f.get('text', f.get('module'))} ({serves})"))
        found["tampering"] += [(e, t) for t in x.get("integrity", [])]
        found["numbers"] += [(e, t) for t in x.get("flags", [])]
        for lim in x.get("limits", []):
            found["limits"].append((e, limit_sentence(lim, "the grading cells")))
    parts = ['<section id="integrity"><h2>Integrity flags</h2>']
    for kind, title in kinds.items():
        items = found[kind]
        subs = len({e.label for e, _ in items})
        parts.append(f'<h3 id="flags-{kind}">{_esc(title)}: {_count(subs, "submission")}</h3>')
        if items:
            parts.append(
                '<table class="flags">'
                + "".join(
                    f"<tr><td>{_sub_link(e)}</td><td>{_esc(text)}</td></tr>" for e, text in items
                )
                + "</table>"
            )
    parts.append("</section>")
    return "".join(parts)


def _slowest(es: list[Entry]) -> str:
    timed = sorted((e for e in es if e.row), key=lambda e: -float(e.row["seconds"]))[:SLOWEST]
    rows = "".join(
        f'<tr><td>{_sub_link(e)}</td><td class="n">{float(e.row["seconds"]):.1f} s</td>'
        f"<td>{_esc(e.row['status'])}</td><td>{_esc(e.row['limits'])}</td></tr>"
        for e in timed
    )
    return (
        f'<section id="slowest"><h2>The slowest {len(timed)}</h2><table><tr><th>submission</th>'
        f"<th>time</th><th>status</th><th>limits hit</th></tr>{rows}</table></section>"
    )


def _points(exercise: str) -> dict[str, float]:
    from ..exercises import EXERCISES

    ex = EXERCISES.get(exercise)
    return {q.qid: float(q.points) for q in ex.questions} if ex else {}


def _grade_class(score: float, points: float | None) -> str:
    """full, part or zero: the colour of a question's score in the table."""
    if not points:
        return ""
    return "full" if score >= points - 1e-9 else ("part" if score > 0 else "zero")


def _students(es: list[Entry], page: Path) -> str:
    qids = sorted({q for e in es if e.row for q in e.row["questions"]}, key=qid_key)
    head = "".join(f"<th>{_esc(q)}</th>" for q in qids)
    rows = []
    for e in es:
        r = e.row
        if r is None:
            rows.append(
                f'<tr id="{_anchor(e.label)}" data-submission="{_esc(e.label)}">'
                f'<td>{_esc(e.label)}</td><td colspan="{len(qids) + 6}" class="muted">'
                "not graded yet: no results.json</td></tr>"
            )
            continue
        of = f"{float(r['max_score']):g}" if r["max_score"] != "" else ""
        points = _points(r["exercise"])
        scores = "".join(
            f'<td class="n {_grade_class(r["questions"][q], points.get(q))}" data-qid="{_esc(q)}"'
            f' data-value="{r["questions"][q]}">{_pts(r["questions"][q])}</td>'
            if q in r["questions"]
            else "<td></td>"
            for q in qids
        )
        pictures = [
            _link(p, page, q)
            for q in sorted(e.extra.get("pictures", {}), key=qid_key)
            if (p := e.picture(q)) is not None
        ]
        flags = len(e.extra.get("forbidden_imports", [])) + len(e.extra.get("integrity", []))
        flags += len(e.extra.get("flags", []))
        marks = []
        if flags:
            marks.append(_count(flags, "flag"))
        if r["limits"]:
            marks.append("limit")
        rows.append(
            f'<tr id="{_anchor(e.label)}" data-submission="{_esc(e.label)}">'
            f"<td>{_esc(e.label)}</td><td>{_esc(e.extra.get('student_id') or '')}</td>"
            f"<td>{_esc(r['exercise'])}</td><td>{_esc(r['status'])}</td>"
            f'<td class="n total" data-value="{r["total"]}">{_pts(r["total"])}</td>'
            f'<td class="n">{of}</td>{scores}'
            f'<td class="warn-text">{_esc(", ".join(marks))}</td>'
            f"<td>{_link(e.sub.results, page, 'results.json')}"
            f"{' &middot; pictures ' + ' '.join(pictures) if pictures else ''}</td></tr>"
        )
    return (
        '<section id="students"><h2>Submissions</h2><table id="students-table"><tr>'
        "<th>submission</th><th>STUDENT_ID</th><th>exercise</th><th>status</th><th>total</th>"
        f"<th>of</th>{head}<th>flags</th><th>files</th></tr>{''.join(rows)}</table></section>"
    )


STYLE = """
body { font: 14px/1.45 system-ui, sans-serif; margin: 1.5em auto; max-width: 1320px;
       padding: 0 1em; color: #1d1d1d; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
h2 { border-bottom: 1px solid #ccd; padding-bottom: 0.2em; margin-top: 1.6em; }
h3 { font-size: 1.05em; margin: 1em 0 0.3em; }
nav a { margin-right: 1em; }
table { border-collapse: collapse; margin: 0.4em 0; }
th, td { border: 1px solid #dde; padding: 0.25em 0.5em; vertical-align: top; text-align: left; }
th { background: #f2f4f8; }
td.n { text-align: right; font-variant-numeric: tabular-nums; }
img.wide { max-width: 100%; display: block; margin: 0.5em 0; }
#mistakes-table { width: 100%; }
img.ex { max-width: min(720px, 100%); max-height: 460px; }
table.flags td:first-child, #slowest td:first-child { white-space: nowrap; }
.muted { color: #777; }
.warn { background: #fff3cd; border: 1px solid #e0c36a; padding: 0.5em 0.8em; }
.warn-text { color: #9a3412; }
#students-table td, #students-table th { font-size: 12.5px; }
td.full { background: #eef7ee; } td.part { background: #fff6e0; } td.zero { background: #fdecec; }
"""


def render(es: list[Entry], page: Path, title: str) -> str:
    """The page for ``es`` (as it will be written at ``page``, for its relative links)."""
    scored = [e for e in es if e.row and e.row["status"] in SCORED and e.row["exercise"]]
    exercises = _exercises(scored)
    when = time.strftime("%Y-%m-%d %H:%M")
    nav = "".join(
        f'<a href="#{i}">{t}</a>'
        for i, t in [
            ("summary", "Summary"),
            ("totals", "Totals"),
            ("questions", "Questions"),
            ("mistakes", "Mistakes"),
            ("integrity", "Integrity"),
            ("slowest", "Slowest"),
            ("students", "Submissions"),
        ]
    )
    body = [
        _summary(exercises, es, page),
        _distributions(exercises),
        _mistakes(scored, page),
        _integrity([e for e in es if e.data]),
        _slowest(es),
        _students(es, page),
    ]
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>{_esc(title)}</title><style>{STYLE}</style></head><body>"
        f'<h1>{_esc(title)}</h1><p class="muted">Drawn {when} from the results.json beside '
        f"each submission.</p><nav>{nav}</nav>{''.join(body)}</body></html>\n"
    )


def write_report(root: Path, page: Path, es: list[Entry] | None = None) -> Path:
    """Write the class report of the submissions below ``root`` to ``page``; returns it."""
    root, page = Path(root), Path(page)
    if es is None:
        es = entries(root)
    page.parent.mkdir(parents=True, exist_ok=True)
    text = render(es, page.resolve(), f"Class report: {root.resolve().name}")
    tmp = page.with_name(f".{page.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, page)
    return page
