"""Every notebook in a real JupyterLab, driven in Debian's Chromium like a student would.

Chapters: open, wait for the kernel, Run All, no cell shows an error; then every interactive
figure (a displayed widget with a picture) has each of its controls worked by hand, keyboard on
a slider handle, a click on a toggle or on Play, and the picture in the page must change, and
its readout too where it has one. Last, in the same notebook, the figures are worked with the
mouse on their canvas (:mod:`lab_pointer`): every handle dragged, a stroke drawn, a hover read
out; a deliberately broken drag handler shows that those checks catch a wrong drag.

Exercises: run untouched; the self-check cells must print their "not done yet" feedback and the
only tracebacks allowed are the stubs' NotImplementedError in cells tagged ``raises-exception``.

One JupyterLab server and one browser serve all notebooks (module fixtures); both are shut
down also when a test fails. The served notebooks are copies in a temporary folder, so the
committed ones never get outputs. A failing test leaves a screenshot, the browser console and
the cells as run in ``test-artifacts/lab/`` beside the test report.
"""

from __future__ import annotations

import json
import re
import time
from functools import cache

import pytest
from handle_meaning import HANDLES
from lab_helpers import (
    ROOT,
    Lab,
    log_console_text,
    notebook_id,
    opened,
    rel,
    start_lab,
    wait_widgets_rendered,
)
from lab_pointer import (
    HANDLE_FIGURES,
    STROKE_FIGURE,
    check_every_handle,
    check_handle_drag,
    check_stroke_and_hover,
    shown_figure,
)

CHAPTERS = sorted(ROOT.glob("chapters/*.ipynb"))
EXERCISES = sorted(ROOT.glob("exercises/*.ipynb"))

pytestmark = [pytest.mark.lab, pytest.mark.timeout(360)]

STUB_TAG = "raises-exception"
# autograder.check prints "Question 1.2 (cubic_coeffs): not done yet - ..." for an unfinished
# answer; a self-check cell is one that calls check("<question id>", ...).
CHECK_CALL = re.compile(r"""\bcheck\(\s*["']([^"']+)["']""")


@cache
def interactive_figures() -> frozenset[str]:
    """Names of the functions in :mod:`trajgen.widgets` that build an interactive figure."""
    import trajgen.widgets as widgets
    from trajgen.widgets.base import figure_classes

    classes = {cls.__name__ for cls in figure_classes()}
    names = set()
    for name in widgets.__all__:
        ret = getattr(getattr(widgets, name), "__annotations__", {}).get("return")
        if (ret if isinstance(ret, str) else getattr(ret, "__name__", "")) in classes:
            names.add(name)
    return frozenset(names)


# Module scope: Playwright's sync API keeps an asyncio loop marked running while it is open,
# which later tests (and the figures' Throttle) would take for a kernel's event loop.
@pytest.fixture(scope="module")
def lab(request) -> Lab:
    return start_lab(request, "lab")


def _cell_problems(cells: list[dict], allow_stub_errors: bool) -> list[str]:
    """Errors and warnings a reader would see, cell by cell (numbered from 1 as in the page)."""
    problems = []
    for c in cells:
        if c["type"] != "code":
            continue
        where = f"cell {c['index'] + 1}"
        if c["execution_count"] is None and c["source"].strip():
            problems.append(f"{where} never ran")
        stub = allow_stub_errors and STUB_TAG in c["tags"]
        for o in c["outputs"]:
            if o["output_type"] == "error":
                if stub and o["ename"] == "NotImplementedError":
                    continue
                problems.append(f"{where} raised {o['ename']}: {o['evalue']}")
            elif o["output_type"] == "stream" and o["name"] == "stderr":
                problems.append(f"{where} wrote to stderr: {o['text'].strip()[:300]}")
        errors_in_model = sum(o["output_type"] == "error" for o in c["outputs"]) + sum(
            o["output_type"] == "stream" and o["name"] == "stderr" for o in c["outputs"]
        )
        if c["shown_errors"] > errors_in_model:
            problems.append(f"{where} shows an error output the notebook model does not hold")
    return problems


def _pointer_checks(nb, path) -> tuple[str, list[str]]:
    """The mouse on the chapter's canvas, if its figure has handles or is drawn on: what was
    done, and what went wrong."""
    name = rel(path)
    if name in HANDLE_FIGURES:
        factory, setup = HANDLE_FIGURES[name]
        return f"dragged {HANDLES[factory]}", check_every_handle(nb, factory, setup)
    if name == STROKE_FIGURE[0]:
        return "stroke, hover, press away", check_stroke_and_hover(nb, STROKE_FIGURE[1])
    return "", []


@pytest.mark.parametrize("path", CHAPTERS, ids=notebook_id)
def test_chapter_runs_and_every_figure_answers_its_controls_and_the_mouse(lab, path):
    with opened(lab, path) as nb:
        t0 = time.monotonic()
        nb.open()
        t1 = time.monotonic()
        finished = nb.run_all()
        t2 = time.monotonic()
        cells = nb.cells()
        problems = _cell_problems(cells, allow_stub_errors=False)
        assert not problems, f"{rel(path)}:\n" + "\n".join(problems)
        assert finished, f"{rel(path)}: Run All did not finish"
        cells = wait_widgets_rendered(nb)

        figures = nb.figures()
        # Each cell that builds an interactive figure shows one in the page, and every widget
        # the notebook displays is such a figure (a picture with controls).
        missing = []
        factories = interactive_figures()
        for c in cells:
            if c["type"] != "code":
                continue
            shown = sum(f["cell"] == c["index"] for f in figures)
            called = sorted(n for n in factories if re.search(rf"\b{n}\(", c["source"]))
            if called and not shown:
                missing.append(f"cell {c['index'] + 1} calls {called} but shows no figure")
            if c["widget_views"] > shown:
                missing.append(f"cell {c['index'] + 1} shows a widget without a picture")
        assert not missing, f"{rel(path)}:\n" + "\n".join(missing)

        reports, failures = nb.work_figures(figures, cells)
        t3 = time.monotonic()
        done, pointer = _pointer_checks(nb, path)
        failures += [f"mouse: {p}" for p in pointer]

        t4 = time.monotonic()
        lines = [
            f"{rel(path)}: {len(reports)} figure(s) "
            f"[open to idle kernel {t1 - t0:.1f} s, run all {t2 - t1:.1f} s, "
            f"controls {t3 - t2:.1f} s, mouse {t4 - t3:.1f} s; "
            f"{nb.unsettled} waits for a figure to rest ran out]"
        ]
        for r in reports:
            lines.append(f"  {r.figure}" + ("" if r.has_readout else " (no readout)"))
            lines += [f"    {op}" for op in r.operations]
            lines += [f"    not operated: {o}" for o in r.other_inputs]
        if done:
            lines.append(f"  mouse: {done}; problems: {pointer or 'none'}")
        lab.summary += lines
        print("\n".join(lines))

        logged = log_console_text(nb)
        if "Traceback" in logged or "Error" in logged:
            failures.append(f"the log console holds an error:\n{logged[-3000:]}")
        after = _cell_problems(nb.cells(), allow_stub_errors=False)
        failures += [f"after working the figures: {p}" for p in after]
        assert not failures, f"{rel(path)}:\n" + "\n".join(failures)


@pytest.mark.parametrize("path", EXERCISES, ids=notebook_id)
def test_exercise_untouched_shows_not_done_feedback(lab, path):
    with opened(lab, path) as nb:
        nb.open()
        nb.run_all()  # False when a stub raised; the tagged cells do not stop Run All
        cells = nb.cells()
        problems = _cell_problems(cells, allow_stub_errors=True)

        stubs = [c for c in cells if STUB_TAG in c["tags"]]
        if not stubs:
            problems.append(f"no cell is tagged {STUB_TAG}: is this an exercise?")
        checks = [c for c in cells if c["type"] == "code" and CHECK_CALL.search(c["source"])]
        if not checks:
            problems.append("no self-check cell (a cell calling check(...))")
        for c in checks:
            where = f"self-check cell {c['index'] + 1}"
            shown = c["shown_text"]
            if "Traceback" in shown or any(o["output_type"] == "error" for o in c["outputs"]):
                problems.append(f"{where} shows a traceback:\n{shown[-1500:]}")
            for qid in CHECK_CALL.findall(c["source"]):
                if not re.search(rf"Question {re.escape(qid)}\b.*: not done yet\b", shown):
                    problems.append(
                        f"{where} does not show question {qid} as not done yet; "
                        f"it shows {shown.strip()[:500]!r}"
                    )
        summary = (
            f"{rel(path)}: {len(checks)} self-check cell(s) "
            f"({', '.join(q for c in checks for q in CHECK_CALL.findall(c['source']))}) "
            f"show 'not done yet'; {len(stubs)} stub cell(s), "
            f"{sum(any(o['ename'] == 'NotImplementedError' for o in c['outputs']) for c in stubs)}"
            " raised NotImplementedError"
        )
        lab.summary.append(summary)
        print(summary)
        assert not problems, f"{rel(path)}:\n" + "\n".join(problems)


def test_a_broken_drag_handler_fails_the_check(lab):
    """The mouse checks are not blind: a handler that drops the vertical part of a drag is
    caught."""
    with opened(lab, ROOT / "chapters/03_nonholonomic.ipynb") as nb:
        nb.open()
        assert nb.run_all(), "Run All did not finish"
        fig, problems = shown_figure(nb, "nonholonomic")
        assert fig is not None, problems
        fig.run(
            "_h = next(h for h in _f.drag.handles if h.name == 'P1')\n"
            "_h.drag = lambda x, y, p: {'p1x': x, 'p1y': p['p1y']}  # forgets y\n"
        )
        problems = check_handle_drag(fig, "P1")
        assert any("p1y" in p and "the drag implies" in p for p in problems), problems


def test_the_chapters_worked_with_the_mouse_are_chapters_of_the_course():
    """A renamed chapter would otherwise lose its drags without a word."""
    names = {rel(p) for p in CHAPTERS}
    missing = sorted((set(HANDLE_FIGURES) | {STROKE_FIGURE[0]}) - names)
    assert not missing, f"lab_pointer names chapters that do not exist: {missing}"


def test_every_interactive_figure_is_shown_by_a_chapter():
    """So that working the chapters' figures in the browser covers every figure there is."""
    assert interactive_figures(), "no interactive figure found in trajgen.widgets"
    sources = "\n".join(
        "".join(c["source"])
        for path in CHAPTERS
        for c in json.loads(path.read_text(encoding="utf-8"))["cells"]
        if c["cell_type"] == "code"
    )
    unshown = sorted(n for n in interactive_figures() if not re.search(rf"\b{n}\(", sources))
    assert not unshown, f"interactive figures no chapter shows: {unshown}"


def test_served_notebooks_are_copies_and_the_committed_ones_stay_clean(lab):
    """The page worked on copies: the repository's notebooks still have no outputs."""
    served = lab.server.notebook_dir
    assert served != ROOT and ROOT not in served.parents
    for path in CHAPTERS + EXERCISES:
        nb = json.loads(path.read_text(encoding="utf-8"))
        dirty = [
            i + 1
            for i, c in enumerate(nb["cells"])
            if c["cell_type"] == "code" and (c.get("outputs") or c.get("execution_count"))
        ]
        assert not dirty, f"{rel(path)} has outputs in cells {dirty}"
        assert (served / rel(path)).exists()
