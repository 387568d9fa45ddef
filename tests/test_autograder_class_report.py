"""The class report and the gradebook exports of a graded batch.

One mixed class is graded once for the module by ``grade-all --report --gradebook canvas``: right,
partial (named mistakes), crashed, flagged (the reference imported, answers for the lesson's
numbers), a limit hit, unreadable, no notebook, and a student with two notebooks of one exercise.
The tests read the page as HTML and in Debian's Chromium with every request outside the page
blocked, and compare its numbers and the gradebooks with the CSV.
"""

import csv
import html
import json
import re
import shutil
import statistics
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote

import pytest
from adversarial.hostile import hostile_set
from site_browser import check_page, chromium, serve
from submissions.mutants import BROKEN, MISCONCEPTIONS, WRONG, Mutant, write

from autograder.exercises import CATALOGUE
from autograder.reporting import class_report
from autograder.reporting.batch import entries

ROOT = Path(__file__).resolve().parents[1]
SOLUTION1 = ROOT / "solutions" / "ex1_cubic.ipynb"
EXERCISE1 = ROOT / "exercises" / "ex1_cubic.ipynb"
ARGS = ["--timeout", "10", "--notebook-timeout", "120", "--memory", "1024"]
MISTAKE = next(m for m in MISCONCEPTIONS if m.name == "hand-velocity-without-3")
PARTIAL = next(m for m in WRONG if m.name == "retime-multiplies")
LESSONS_NUMBERS = Mutant(
    "lessons-numbers",
    "ex1",
    "STUDENT_ID 'ivan', but the by-hand answer of the lesson's numbers",
    (("a_hand = [x0, xdot0, a2, a3]", "a_hand = [1.0, -1.0, 2.5, -0.5]"),),
    ("1.1",),
    student_id="ivan",
)


def cli(*args, cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    """``python -m autograder ARGS``."""
    return subprocess.run(
        [sys.executable, "-m", "autograder", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=timeout,
    )


def _place(built: Path, dest: Path) -> None:
    dest.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(built, dest)


@pytest.fixture(scope="module")
def klass(tmp_path_factory):
    top = tmp_path_factory.mktemp("report")
    folder, build = top / "class", top / "build"
    _place(SOLUTION1, folder / "alice" / "ex1_cubic.ipynb")
    _place(EXERCISE1, folder / "alice" / "ex1_cubic-draft.ipynb")  # a second, worse ex1
    _place(write(PARTIAL, build), folder / "bob" / "ex3_timescaling.ipynb")
    _place(write(MISTAKE, build), folder / "carol" / "ex1_cubic.ipynb")
    _place(write(BROKEN["kernel-killers"], build), folder / "erin" / "ex3_timescaling.ipynb")
    _place(write(LESSONS_NUMBERS, build), folder / "ivan-folder" / "ex1_cubic.ipynb")
    for name, student in (("imports-reference", "dave"), ("memory-bomb", "frank")):
        h = next(h for h in hostile_set("ex1") if h.name == name)
        _place(h.build(build, {}), folder / student / "ex1_cubic.ipynb")
    (folder / "gina").mkdir()
    (folder / "gina" / "ex2_flatness.ipynb").write_text('{"cells": [')
    (folder / "hank").mkdir()
    (folder / "hank" / "answers.py").write_text("a_hand = [1, -1, 2.5, -0.5]\n")
    report_html, grades = top / "class.html", top / "grades.csv"
    args = ["grade-all", folder, "--csv", grades, "--jobs", "2", "--report", report_html]
    proc = cli(*args, "--gradebook", "canvas", *ARGS, cwd=top, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return top, folder, report_html, grades, proc


def read_csv(path: Path) -> list[list[str]]:
    with path.open(newline="", encoding="utf-8") as f:
        return list(csv.reader(f))


def csv_rows(path: Path) -> dict[str, dict]:
    with path.open(newline="", encoding="utf-8") as f:
        return {r["submission"]: r for r in csv.DictReader(f)}


class Page(HTMLParser):
    """What the tests read off the page: the rows of the submissions table, the summary rows,
    the mistakes' rows, the integrity sections, the images and the links."""

    def __init__(self, text: str):
        super().__init__()
        self.rows: dict[str, dict] = {}
        self.summary: dict[str, list[str]] = {}
        self.mistakes: dict[str, str] = {}
        self.counts: dict[str, int] = {}
        self.sections: dict[str, str] = {}
        self.images: list[dict] = []
        self.hrefs: list[str] = []
        self._row = self._summary = self._mistake = None
        self._section = None
        self._value = None
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "tr" and "data-submission" in a:
            self._row = self.rows.setdefault(a["data-submission"], {"questions": {}})
        elif tag == "tr" and "data-exercise" in a:
            self._summary = self.summary.setdefault(a["data-exercise"], [])
        elif tag == "tr" and "data-mistake" in a:
            self._mistake = a["data-mistake"]
            self.mistakes[self._mistake] = ""
            self.counts[self._mistake] = int(a["data-count"])
        elif tag == "td" and self._row is not None and "data-value" in a:
            key = a.get("data-qid") or "total"
            value = a["data-value"]
            if key == "total":
                self._row["total"] = value
            else:
                self._row["questions"][key] = value
        elif tag == "td" and self._summary is not None:
            self._summary.append(a.get("data-value"))
        elif tag == "h3" and a.get("id", "").startswith("flags-"):
            self._section = a["id"]
            self.sections[self._section] = ""
        elif tag == "img":
            self.images.append(a)
            if self._mistake:
                self.mistakes[self._mistake] += " <img> "
        elif tag == "a" and "href" in a:
            self.hrefs.append(a["href"])
            if self._section:
                self.sections[self._section] += f" [{a['href']}] "

    def handle_endtag(self, tag):
        if tag == "tr":
            self._row = self._summary = self._mistake = None
        elif tag == "section":
            self._section = None

    def handle_data(self, data):
        if self._mistake:
            self.mistakes[self._mistake] += data
        if self._section:
            self.sections[self._section] += data


@pytest.fixture(scope="module")
def page(klass):
    return Page(klass[2].read_text(encoding="utf-8"))


def test_every_submission_and_score_on_the_page_is_the_csvs(klass, page):
    _, _, _, grades, _ = klass
    rows = csv_rows(grades)
    assert set(page.rows) == set(rows)
    qids = [q for q in next(iter(rows.values())) if re.fullmatch(r"\d+\.\d+", q)]
    for label, row in rows.items():
        shown = page.rows[label]
        assert float(shown["total"]) == float(row["total"]), label
        got = {q: float(v) for q, v in shown["questions"].items()}
        assert got == {q: float(row[q]) for q in qids if row[q] != ""}, label


def test_the_summary_per_exercise_is_computed_from_the_csv(klass, page):
    rows = csv_rows(klass[3]).values()
    scored = [r for r in rows if r["status"] in ("graded", "unreadable") and r["exercise"]]
    assert set(page.summary) == {r["exercise"] for r in scored} == {"ex1", "ex2", "ex3"}
    for ex, cells in page.summary.items():
        totals = [float(r["total"]) for r in scored if r["exercise"] == ex]
        _, _, mean, median, *_ = cells
        assert float(mean) == pytest.approx(statistics.fmean(totals), abs=1e-4)
        assert float(median) == pytest.approx(statistics.median(totals), abs=1e-4)


def test_named_mistakes_come_with_their_sentence_who_made_them_and_a_picture(page):
    key = MISTAKE.mistakes["1.1"]
    text = page.mistakes[key]
    assert CATALOGUE[key].message in text and CATALOGUE[key].short in text
    assert "carol/ex1_cubic.ipynb" in text and "<img>" in text
    counts = list(page.counts.values())
    assert counts == sorted(counts, reverse=True) and counts[0] >= page.counts[key]  # frequency


def test_integrity_flags_name_the_submissions_concerned(page):
    s = page.sections
    assert "dave/ex1_cubic.ipynb" in s["flags-reference"]
    assert "the reference implementation (serves 1.2)" in s["flags-reference"]
    assert "ivan-folder/ex1_cubic.ipynb" in s["flags-numbers"]
    assert "the lesson's default numbers" in s["flags-numbers"]
    assert "frank/ex1_cubic.ipynb" in s["flags-limits"] and "memory limit" in s["flags-limits"]
    assert "alice/ex1_cubic.ipynb" not in "".join(s.values())


def test_the_page_is_self_contained_and_its_links_reach_the_results(klass, page):
    top, _, report_html, _, _ = klass
    text = report_html.read_text(encoding="utf-8")
    assert not re.search(r"""(src|href)=["']?(https?:)?//""", text)  # nothing from elsewhere
    assert "<script" not in text and "@import" not in text and "url(" not in text
    assert page.images and all(i["src"].startswith("data:image/png;base64,") for i in page.images)
    assert all(i.get("alt") for i in page.images)
    files = [unquote(h) for h in page.hrefs if not h.startswith("#")]
    assert sum(f.endswith("results.json") for f in files) == len(entries(top / "class"))
    assert any(f.endswith("feedback-1.1.png") for f in files)
    for f in files:
        assert (top / f).is_file(), f
    ids = set(re.findall(r'id="([^"]+)"', text))
    assert {h[1:] for h in page.hrefs if h.startswith("#")} <= ids


def test_report_re_renders_the_same_page_from_the_results_beside_the_submissions(klass):
    top, folder, report_html, _, _ = klass
    again = top / "again.html"
    proc = cli("report", folder, "--html", again, cwd=top)
    assert proc.returncode == 0, proc.stderr
    drawn = re.compile(r"Drawn [0-9: -]+ from")
    assert drawn.sub("", again.read_text()) == drawn.sub("", report_html.read_text())


def _edited(folder: Path, dest: Path, student: str, edit) -> Path:
    """A copy of the graded class with ``edit(extra_data)`` applied to one results.json."""
    copy = shutil.copytree(folder, dest)
    results = copy / student / "results.json"
    data = json.loads(results.read_text())
    edit(data["extra_data"])
    results.write_text(json.dumps(data))
    return copy


def test_without_isolation_the_report_says_so(klass, tmp_path):
    _, folder, _, _, _ = klass
    note = "the network was not isolated: the student's kernel could reach it"
    isolation = {"network": False, "files": "none", "note": note}
    copy = _edited(
        folder, tmp_path / "class", "bob", lambda x: x["batch"].update(isolation=isolation)
    )
    out = html.unescape(class_report.write_report(copy, tmp_path / "class.html").read_text())
    assert f"for 1 of {len(entries(copy))} submissions {note}" in out
    clean = class_report.write_report(folder, tmp_path / "clean.html").read_text()
    assert "not isolated" not in clean


def test_a_use_of_the_grader_tied_to_no_question_is_listed_as_such(klass, tmp_path):
    _, folder, _, _, _ = klass

    def untie(extra):
        for f in extra["forbidden_imports"]:
            f["questions"] = None  # what the scan gives a use it cannot tie to a question

    copy = _edited(folder, tmp_path / "class", "dave", untie)
    out = class_report.write_report(copy, tmp_path / "class.html").read_text()
    assert out.count("the reference implementation (not tied to one question)") == 2


def test_the_canvas_gradebook_has_its_columns_one_row_per_student_and_the_csvs_scores(klass):
    top, _, _, grades, proc = klass
    rows = csv_rows(grades)
    book = read_csv(top / "gradebook-canvas.csv")
    head, possible, *students = book
    assert head[:5] == ["Student", "ID", "SIS User ID", "SIS Login ID", "Section"]
    assert head[5:9] == ["ex1 total", "ex1 1.1", "ex1 1.2", "ex1 1.3"]
    assert possible[:9] == ["Points Possible", "", "", "", "", "10", "2", "4", "4"]
    by = {r[3]: dict(zip(head, r)) for r in students}
    # Identifiers: the notebook's STUDENT_ID, else the folder; no notebook, no row.
    assert sorted(by) == ["alice", "bob", "carol", "dave", "erin", "frank", "gina", "ivan"]
    assert all(r[0] == r[3] for r in students)
    alice = rows["alice/ex1_cubic.ipynb"]  # the better of her two ex1 notebooks
    assert by["alice"]["ex1 total"] == f"{float(alice['total']):g}" == "10"
    assert "not in the gradebook: alice/ex1_cubic-draft.ipynb" in proc.stderr
    bob = rows["bob/ex3_timescaling.ipynb"]
    assert float(by["bob"]["ex3 3.4"]) == float(bob["3.4"]) and by["bob"]["ex1 total"] == ""
    assert float(by["ivan"]["ex1 1.1"]) == 0 and by["gina"]["ex2 total"] == "0"


def test_the_moodle_gradebook_has_an_identifier_and_the_grade_columns(klass, tmp_path):
    top, folder, _, grades, _ = klass
    out = tmp_path / "moodle.csv"
    proc = cli("report", folder, "--gradebook", "moodle", "--gradebook-csv", out, cwd=top)
    assert proc.returncode == 0, proc.stderr
    head, *students = read_csv(out)
    canvas = read_csv(top / "gradebook-canvas.csv")
    assert head == ["Identifier", *canvas[0][5:]]
    assert [r[1:] for r in students] == [r[5:] for r in canvas[2:]]


def test_report_refuses_a_missing_folder_and_an_empty_request(tmp_path):
    missing = cli("report", tmp_path / "nope", "--html", "x.html", cwd=tmp_path)
    assert missing.returncode == 2 and "`DIR` must be a folder" in missing.stderr
    empty = cli("report", tmp_path, cwd=tmp_path)
    assert empty.returncode == 2 and "nothing to write" in empty.stderr


@pytest.mark.browser
def test_in_chromium_offline_the_page_loads_clean_and_its_totals_are_the_csvs(klass, tmp_path):
    top, _, report_html, grades, _ = klass
    with chromium(tmp_path / "profile") as (context, blocker), serve(top) as base:
        report = check_page(context, blocker, top, base, base + report_html.name, searches=None)
        page = report.page
        shown = page.evaluate(
            """() => [...document.querySelectorAll('tr[data-submission]')].map(tr => [
                tr.dataset.submission,
                tr.querySelector('td.total') ? tr.querySelector('td.total').textContent : null])"""
        )
        sizes = page.evaluate("() => [...document.images].map(i => i.naturalWidth)")
    assert report.problems == [], [str(p) for p in report.problems]
    assert blocker.external == []
    assert sizes and all(w > 0 for w in sizes)
    rows = csv_rows(grades)
    assert {label: total for label, total in shown} == {
        label: f"{float(r['total']):.2f}" for label, r in rows.items()
    }
