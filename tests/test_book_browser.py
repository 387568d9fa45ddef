"""The built book in a real browser (Debian's Chromium) with every request off 127.0.0.1 blocked.

The site is built here with ``make book`` when ``_build/html`` is missing or older than any of
its sources (the Makefile's stamp ``_build/html/.book-stamp`` marks a complete, warning-free
build), so ``make test`` and a bare ``pytest tests/test_book_browser.py`` both check a current
site. Building executes the chapters: a few minutes from scratch, seconds when cached. The
tests check a copy of the site, taken under the build lock, so that a rebuild by someone else
in this tree cannot pull pages away mid-test. The instructor edition (``make
book-instructor``) is built and checked the same way.

Every page is also read by axe-core (npm, pinned by ``book/package-lock.json``, copied by
``scripts/vendor-assets`` into ``book/test-vendor/``, outside what the site publishes), injected
into the page by the test only; a serious or critical violation fails. The precomputed figures
are worked with the keyboard alone.

Failures leave a full-page screenshot and the console log of each failing page under
``test-artifacts/browser/``.
"""

from __future__ import annotations

import fcntl
import http.server
import json
import re
import shutil
import subprocess
import threading
from pathlib import Path

import pytest
import yaml
from playwright.sync_api import TimeoutError as PlaywrightTimeout
from site_browser import (
    LAYOUT_RULES,
    MARK_RECOLOURED,
    RECOLOURED,
    REMEMBER_COLOURS,
    WIDTH_COLOUR_RULES,
    Problem,
    check_accessibility,
    check_figures,
    check_keyboard,
    check_page,
    chromium,
    pages_of,
    serve,
)

# Building from scratch executes every chapter: minutes, not the seconds a global timeout expects.
pytestmark = [pytest.mark.browser, pytest.mark.slow, pytest.mark.timeout(1800)]

ROOT = Path(__file__).resolve().parents[1]
SITE = ROOT / "_build" / "html"
INSTRUCTOR_SITE = ROOT / "_build" / "instructor" / "_build" / "html"
ARTIFACTS = ROOT / "test-artifacts" / "browser"
#: What the student site is built from (a change to any of these makes the build stale).
SOURCES = [
    "_config.yml",
    "_toc.yml",
    "*.md",
    "*.bib",
    "chapters/*.ipynb",
    "chapters/*.md",
    "exercises/*.ipynb",
    "trajgen/**/*.py",
    "book/*.py",
    "book/*.json",
    "book/*.svg",
    "book/templates/*.html",
]
AXE = ROOT / "book" / "test-vendor" / "axe-core" / "axe.min.js"
MB = 1024 * 1024
SITE_LIMIT, PAGE_LIMIT = 60 * MB, 10 * MB


def _stale(site: Path, sources: list[str]) -> bool:
    stamp = site / ".book-stamp"  # written by the Makefile after a warning-free build
    if not stamp.is_file():
        return True
    built = stamp.stat().st_mtime
    return any(p.stat().st_mtime > built for pat in sources for p in ROOT.glob(pat) if p.is_file())


def _make(target: str, site: Path, sources: list[str]) -> dict:
    """Run ``make target`` unless ``site`` is current; ``{"ok": bool, "log": str}``."""
    if not _stale(site, sources):
        return {"ok": True, "log": "up to date"}
    run = subprocess.run(["make", target], cwd=ROOT, capture_output=True, text=True)
    log = re.sub(r"\x1b\[[0-9;]*m", "", run.stdout + run.stderr)
    return {"ok": run.returncode == 0, "log": log}


def _warnings(build: dict) -> str:
    found = [line for line in build["log"].splitlines() if "WARNING:" in line or "ERROR:" in line]
    return "\n".join(found) or build["log"][-4000:]


def _toc_files() -> list[str]:
    found = []

    def walk(node):
        if isinstance(node, dict):
            if "file" in node:
                found.append(str(node["file"]))
            for value in node.values():
                walk(value)
        elif isinstance(node, list):
            for item in node:
                walk(item)

    walk(yaml.safe_load((ROOT / "_toc.yml").read_text(encoding="utf8")))
    return found


@pytest.fixture(scope="session")
def axe() -> str:
    """axe-core's source, vendored from npm at the version book/package-lock.json pins."""
    lock = json.loads((ROOT / "book" / "package-lock.json").read_text(encoding="utf8"))
    version = lock["packages"]["node_modules/axe-core"]["version"]
    if not AXE.is_file() or f"axe v{version}" not in AXE.read_text(encoding="utf8")[:200]:
        run = subprocess.run(["bash", "scripts/vendor-assets"], cwd=ROOT, capture_output=True)
        assert run.returncode == 0, "scripts/vendor-assets failed:\n" + run.stderr.decode()[-2000:]
    source = AXE.read_text(encoding="utf8")
    assert f"axe v{version}" in source[:200], f"{AXE} is not axe-core {version}"
    return source


@pytest.fixture(scope="session")
def build() -> dict:
    """Build the student book if needed (``make book``)."""
    return _make("book", SITE, SOURCES)


@pytest.fixture(scope="session")
def instructor_build(build) -> dict:
    """Build the instructor edition if needed (after the student book: they share one cache)."""
    return _make("book-instructor", INSTRUCTOR_SITE, [*SOURCES, "solutions/*.ipynb"])


@pytest.fixture(scope="session")
def site(build, tmp_path_factory) -> Path:
    return _snapshot(SITE, build, tmp_path_factory)


@pytest.fixture(scope="session")
def instructor_site(instructor_build, tmp_path_factory) -> Path:
    return _snapshot(INSTRUCTOR_SITE, instructor_build, tmp_path_factory)


def _snapshot(built: Path, build: dict, tmp_path_factory) -> Path:
    """A copy of the site ``built``, taken while no build runs (the Makefile's flock).

    Others may rebuild the book in this tree while the tests run; the copy stays put.
    """
    lock = ROOT / "_build" / ".book.lock"
    lock.parent.mkdir(exist_ok=True)
    with open(lock, "a") as fd:
        fcntl.flock(fd, fcntl.LOCK_SH)
        try:
            if not (built / "index.html").is_file():
                pytest.fail("the build wrote no site:\n" + build["log"][-4000:])
            copy = tmp_path_factory.mktemp("site") / "html"
            shutil.copytree(built, copy)
        finally:
            fcntl.flock(fd, fcntl.LOCK_UN)
    return copy


# Module scope: Playwright's sync API keeps an asyncio loop marked running while it is open,
# which later tests (and the figures' Throttle) would take for a kernel's event loop.
@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    with chromium(tmp_path_factory.mktemp("chromium-profile")) as (context, blocker):
        yield context, blocker


@pytest.fixture(scope="module")
def served(site):
    with serve(site) as base:
        yield base


def _url(base: str, root: Path, page: Path) -> str:
    return base + page.relative_to(root).as_posix()


def _save_failure(report, root: Path, page: Path, prefix: str = "") -> None:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    stem = prefix + page.relative_to(root).as_posix().replace("/", "__").removesuffix(".html")
    if report.page is not None:
        try:
            report.page.screenshot(path=str(ARTIFACTS / f"{stem}.png"), full_page=True)
        except Exception as exc:  # a screenshot is a help, not the verdict
            report.console.append(f"(no screenshot: {exc!r})")
    lines = [
        report.url,
        "",
        "problems:",
        *map(str, report.problems),
        "",
        "console:",
        *report.console,
    ]
    (ARTIFACTS / f"{stem}.log").write_text("\n".join(lines) + "\n", encoding="utf8")


def _figure_page(root: Path) -> Path:
    """The lightest page with a static figure: what the checks of one page are tried on."""
    pages = [p for p in pages_of(root) if 'class="tg-static"' in p.read_text(encoding="utf8")]
    return min(pages, key=lambda p: p.stat().st_size)


# -- the site as built
def test_book_builds_without_warnings(build):
    assert build["ok"], "`make book` failed:\n" + _warnings(build)


def test_student_site_has_the_exercises_but_no_solutions(site):
    exercises = [f for f in _toc_files() if f.startswith("exercises/")]
    missing = [f for f in exercises if not (site / f"{f}.html").is_file()]
    assert not missing, f"exercises in _toc.yml without a page: {missing}"
    assert not (site / "solutions").exists() and not (site / "_sources" / "solutions").exists()
    leaked = [p.name for p in pages_of(site) if "### BEGIN SOLUTION" in p.read_text("utf8")]
    assert not leaked, f"solution code on student pages: {leaked}"


def test_site_and_pages_fit_the_size_limits(site):
    total = sum(f.stat().st_size for f in site.rglob("*") if f.is_file())
    assert total < SITE_LIMIT, f"the site is {total / MB:.1f} MB"
    heavy = {
        p.name: p.stat().st_size / MB for p in pages_of(site) if p.stat().st_size >= PAGE_LIMIT
    }
    assert not heavy, f"pages over 10 MB: {heavy}"


def test_the_site_publishes_no_test_tools_and_no_placeholder_buttons(site):
    """axe-core is injected by the test only; no launch button leads to an address never set."""
    leaked = [
        f.relative_to(site).as_posix()
        for f in site.rglob("*")
        if f.is_file() and ("axe" in f.name.lower() or b"Deque Systems" in f.read_bytes())
    ]
    assert not leaked, f"the site publishes axe-core: {leaked}"
    config = yaml.safe_load((ROOT / "_config.yml").read_text(encoding="utf8"))
    if not (config.get("repository") or {}).get("url"):
        chapter = (site / "chapters" / "02_polynomials.html").read_text(encoding="utf8")
        assert "launch-buttons" not in chapter and "repository-button" not in chapter
        assert "btn-download-source-button" in chapter  # the download button stays


def test_citations_read_as_authors_and_years(site):
    chapter = (site / "chapters" / "04_flatness.html").read_text(encoding="utf8")
    listing = (site / "bibliography.html").read_text(encoding="utf8")
    text = re.sub(r"<[^>]+>", "", chapter + listing)
    assert "Fliess et al. (1995)" in text and "(Lynch and Park, 2017)" in text.replace("\n", " ")
    assert "Lynch and Park, 2017" in re.sub(r"<[^>]+>", "", listing)
    keys = re.findall(r"\[(?:[A-Z][A-Za-z]*|v[A-Z]+)\d\d\]", text)  # alpha keys: [FLevineMR95]
    assert not keys, f"citation keys instead of authors and years: {sorted(set(keys))}"


#: What a visit of the student site finds: the checks a page gets, in the order they run on it.
CHECKS = ("clean", "figures", "keyboard", "narrow")


@pytest.fixture(scope="module")
def visits(site, served, browser, axe) -> dict[str, dict]:
    """Every page of the student site loaded once and checked as a reader meets it: clean
    (:func:`check_page` with axe). A page with static figures is then worked in the same tab:
    scrubbed and played, worked from the keyboard, and last narrowed to a phone's width. Each
    check leaves the page as the next expects it (a figure paused, the focus anywhere).

    ``{page: {"figures_in_html": n, check: (figures found, [Problem])}}``; a failing check
    leaves a screenshot and log under test-artifacts/browser/ (prefixed by the check).
    """
    context, blocker = browser
    found = {}
    for page in pages_of(site):
        name = page.relative_to(site).as_posix()
        expected = page.read_text(encoding="utf8").count('class="tg-static"')
        report = check_page(context, blocker, site, served, _url(served, site, page), axe)
        if report.local_bytes >= PAGE_LIMIT:
            weight = f"{report.local_bytes / MB:.1f} MB with all it loads"
            report.problems.append(Problem("page-weight", weight))
        found[name] = {"figures_in_html": expected, "clean": (expected, list(report.problems))}
        if report.problems:
            _save_failure(report, site, page)
        live = report.problems  # where the page's console errors and exceptions go
        if expected and report.page is not None:
            for check, run in (
                ("figures", check_figures),
                ("keyboard", check_keyboard),
                ("narrow", lambda p: _narrow(p, axe)),
            ):
                before = len(live)
                try:
                    n, problems = run(report.page)
                except Exception as exc:  # one check failing to run is its problem, not all's
                    n, problems = 0, [Problem(f"{check}-error", repr(exc))]
                problems = live[before:] + problems  # what the page logged while worked
                found[name][check] = (n, problems)
                if problems:
                    report.problems = problems
                    _save_failure(report, site, page, prefix=f"{check}__")
        if report.page is not None:
            report.page.close()
    return found


def _failures(visits: dict, check: str) -> list[str]:
    return [
        f"{name}: {p}" for name, seen in visits.items() if check in seen for p in seen[check][1]
    ]


def _figures_worked(visits: dict, check: str) -> int:
    return sum(seen[check][0] for seen in visits.values() if check in seen)


def test_every_page_is_clean_in_chromium_offline(site, visits):
    assert "index.html" in visits and len(visits) >= 4
    assert len(visits) == len(pages_of(site))
    failures = _failures(visits, "clean")
    assert not failures, "\n".join(failures)


def test_static_figures_scrub_and_play(visits):
    figure_pages = [name for name, seen in visits.items() if seen["figures_in_html"]]
    assert figure_pages, "no page has a static figure (chapter 2 has the cubic explorer)"
    failures = _failures(visits, "figures")
    for name in figure_pages:
        n, expected = visits[name].get("figures", (0, []))[0], visits[name]["figures_in_html"]
        if n != expected:
            failures.append(f"{name}: [figure-count] {n} in the browser, {expected} in the HTML")
    assert _figures_worked(visits, "figures") >= 1
    assert not failures, "\n".join(failures)


def test_static_figures_work_from_the_keyboard(visits):
    """Tab reaches every figure (focus ring visible), an arrow key moves it, Space plays it."""
    assert _figures_worked(visits, "keyboard") >= 10  # every chapter with a figure
    failures = _failures(visits, "keyboard")
    assert not failures, "\n".join(failures)


#: The theme makes each scrolling code block a Tab stop 300 ms after a resize (debounced):
#: until then axe sees scrolling regions the keyboard cannot reach.
_TAB_STOPS_SET = """() => [...document.querySelectorAll("pre")].every(
    (e) => e.scrollWidth <= e.clientWidth || e.tabIndex === 0)"""

_NARROW = """() => ({
  page: document.documentElement.scrollWidth - document.documentElement.clientWidth,
  figures: [...document.querySelectorAll('.tg-static')].map(f => {
    const img = f.querySelector('img.tg-frame'), box = f.querySelector('.tg-frame-box');
    return {id: f.id, shown: img.getBoundingClientRect().width, natural: img.naturalWidth,
            scrolls: box.scrollWidth > box.clientWidth, tabindex: box.getAttribute('tabindex')};
  }),
})"""


def _narrow(page, axe: str) -> tuple[int, list[Problem]]:
    """The page at 400 px wide (a phone): its figures checked, and axe's rules that depend on
    the layout run again there, colour contrast on what the width recoloured or showed."""
    # The pointer leaves the page first: what it hovers moves with the layout, and a hovered code
    # cell shows its copy button, which is no colour the width set.
    page.mouse.move(-1, -1)
    page.evaluate(REMEMBER_COLOURS)
    page.set_viewport_size({"width": 400, "height": 900})
    page.wait_for_timeout(200)  # the figures refit on the resize event
    try:
        page.wait_for_function(_TAB_STOPS_SET, timeout=5000)
    except PlaywrightTimeout:  # axe below says which region cannot be reached
        pass
    seen = page.evaluate(_NARROW)
    problems = []
    if seen["page"] > 0:
        problems.append(Problem("narrow-page", f"the page scrolls {seen['page']} px sideways"))
    for fig in seen["figures"]:
        if fig["shown"] < fig["natural"] - 1:
            detail = f"{fig['id']}: shown {fig['shown']:.0f} px of {fig['natural']}"
            problems.append(Problem("narrow-figure", detail))
        if fig["scrolls"] and fig["tabindex"] != "0":
            detail = f"{fig['id']}: scrolls sideways but Tab cannot reach it"
            problems.append(Problem("narrow-figure", detail))
    problems.extend(check_accessibility(page, axe, LAYOUT_RULES))
    if page.evaluate(MARK_RECOLOURED):
        problems.extend(check_accessibility(page, axe, WIDTH_COLOUR_RULES, include=RECOLOURED))
    return len(seen["figures"]), problems


def test_figures_stay_legible_on_a_narrow_screen(visits):
    """At 400 px (a phone) a figure keeps its own size and scrolls sideways in a focusable box.

    Scaled to the column, a two-panel figure's tick labels would be 5 px high. The page itself
    must not scroll sideways, and axe must find nothing serious there either.
    """
    assert _figures_worked(visits, "narrow") >= 10
    failures = _failures(visits, "narrow")
    assert not failures, "\n".join(failures)


#: Pale text that only a phone's width shows: recoloured by the width, or shown only there.
NARROW_ONLY_PALE = {
    "recoloured": "<style>@media (max-width: 500px) { main p { color: #d0d0d0; } }</style>",
    "shown": (
        "<style>.tg-phone-note { display: none; color: #d0d0d0; } "
        "@media (max-width: 500px) { .tg-phone-note { display: block; } }</style>"
    ),
}


@pytest.mark.parametrize("how", sorted(NARROW_ONLY_PALE))
def test_pale_text_that_only_the_narrow_screen_shows_is_caught_there(
    site, browser, axe, tmp_path, how
):
    """Contrast is checked again at 400 px on what the resize recoloured or showed: text that
    turns pale on a phone, or a pale note shown only there, passes at full width and must fail
    on the narrow screen."""
    context, blocker = browser
    copy = tmp_path / "site"
    shutil.copytree(site, copy)
    page = _figure_page(copy)
    html = page.read_text(encoding="utf8").replace("</head>", NARROW_ONLY_PALE[how] + "</head>", 1)
    note = '<p class="tg-phone-note">Turn the phone sideways to see the whole figure.</p>'
    page.write_text(html.replace("</main>", note + "</main>", 1), encoding="utf8")
    with serve(copy) as base:
        report = check_page(context, blocker, copy, base, _url(base, copy, page))
        wide = check_accessibility(report.page, axe, WIDTH_COLOUR_RULES)
        _, narrow = _narrow(report.page, axe)
        report.page.close()
    assert not wide and not report.problems, wide + report.problems
    assert any(p.detail.startswith("color-contrast") for p in narrow), narrow


def test_a_chapter_opened_from_disk_works_too(site, browser):
    """A reader with the site on a USB stick opens it as file://, with no server at all."""
    context, blocker = browser
    base = site.as_uri() + "/"
    page = _figure_page(site)
    report = check_page(context, blocker, site, base, _url(base, site, page))
    n, figure_problems = check_figures(report.page)
    report.problems.extend(figure_problems)
    if report.problems:
        _save_failure(report, site, page, prefix="file__")
    report.page.close()
    assert n >= 1
    assert not report.problems, "\n".join(map(str, report.problems))


# -- the checker itself
BREAKAGE = {
    "broken-link": '<a href="no-such-page.html">a page that is not there</a>',
    "broken-anchor": '<a href="#no-such-section">a section that is not there</a>',
    "broken-xref": '<span class="xref myst">a reference Sphinx could not resolve</span>',
    "broken-image": '<img src="no-such-figure.png" alt="a figure that is not there">',
    "missing-alt": '<img src="{image}">',
    "exception": "<script>throw new Error('deliberately broken page');</script>",
    "inert-widget": '<script type="application/vnd.jupyter.widget-view+json">{}</script>',
    "external-request": '<script src="https://cdn.example.org/library.js"></script>',
    "placeholder-link": '<a href="https://jupyterhub.example.edu/hub">a hub nobody set up</a>',
    "search-boxes": '<input type="search" aria-label="a second search box">',
    "axe-critical": '<button type="button"></button>',  # a button without a name
}
#: A page whose MathJax does not load leaves its TeX raw, as a CDN-loaded MathJax would offline.
MATH_BREAKAGE = {"raw-math", "math-unrendered"}


def _break_page(html: str) -> str:
    """``html`` with each breakage, MathJax missing and a static figure's frames all the same."""
    image = "../_static/images/logo_binder.svg"  # an image the theme ships (nothing shows it)
    injected = "".join(s.replace("{image}", image) for s in BREAKAGE.values())
    html = html.replace("</main>", injected + "</main>", 1)
    html = html.replace("vendor/mathjax/tex-mml-chtml.js", "vendor/mathjax/not-there.js")
    # A readout wider than its figure is cut off.
    html = html.replace("</main>", "<style>.tg-readout table{width:3000px}</style></main>", 1)
    # A figure whose animation shows the same picture on every frame cannot be scrubbed.
    first = re.search(r'"src": \["(data:image/png;base64,[^"]+)"', html).group(1)
    return re.sub(r'"data:image/png;base64,[^"]+"', f'"{first}"', html)


def test_the_checker_reports_a_deliberately_broken_page(site, browser, axe, tmp_path):
    context, blocker = browser
    copy = tmp_path / "site"
    shutil.copytree(site, copy)
    page = _figure_page(copy)
    with serve(copy) as base:
        clean = check_page(context, blocker, copy, base, _url(base, copy, page), axe)
        _, clean_figures = check_figures(clean.page)
        clean.page.close()
        page.write_text(_break_page(page.read_text(encoding="utf8")), encoding="utf8")
        broken = check_page(context, blocker, copy, base, _url(base, copy, page), axe)
        _, broken_figures = check_figures(broken.page)
        broken.page.close()
    # Only what the breakage added counts (the real page is judged by the tests above).
    new = set(broken.problems + broken_figures) - set(clean.problems + clean_figures)
    kinds = {p.kind for p in new}
    missing = (set(BREAKAGE) | MATH_BREAKAGE) - kinds
    assert not missing, f"the checker missed {missing}; it reported {sorted(map(str, new))}"
    assert {"figure-scrub", "figure-play", "figure-readout"} <= kinds
    assert any("no-such-page.html" in p.detail for p in new)
    assert any("cdn.example.org" in p.detail for p in new)
    assert any("deliberately broken page" in p.detail for p in new)


def test_a_request_that_never_ends_fails_the_page_and_is_named(browser, tmp_path):
    context, blocker = browser
    (tmp_path / "held.html").write_text("<!doctype html>", encoding="utf8")  # no redirect
    released = threading.Event()

    class Holding(http.server.BaseHTTPRequestHandler):
        """A page that fetches ``held.txt``, which is answered only once released."""

        def do_GET(self):
            if self.path.endswith("held.txt"):
                released.wait()
            self.send_response(200)
            self.send_header("Content-Type", "text/html")
            self.end_headers()
            self.wfile.write(b"<!doctype html><script>fetch('held.txt')</script>")

        def log_message(self, *args):
            pass

    with serve(tmp_path, handler=Holding) as base:
        try:
            report = check_page(context, blocker, tmp_path, base, base + "held.html", patience=3)
        finally:
            released.set()
    if report.page is not None:
        report.page.close()
    loads = [p for p in report.problems if p.kind == "load"]
    assert loads and "held.txt" in loads[0].detail, report.problems


# -- the instructor edition
def test_instructor_edition_builds_without_warnings(instructor_build):
    assert instructor_build["ok"], "`make book-instructor` failed:\n" + _warnings(instructor_build)


def test_instructor_edition_adds_the_solutions_and_they_are_clean(instructor_site, browser, axe):
    site = instructor_site
    solutions = sorted((ROOT / "solutions").glob("*.ipynb"))
    assert solutions, "no solutions/*.ipynb"
    pages = [site / "solutions" / f"{s.stem}.html" for s in solutions]
    missing = [p.name for p in pages if not p.is_file()]
    assert not missing, f"solutions without a page in the instructor edition: {missing}"
    chapters = [f for f in _toc_files() if f.startswith(("chapters/", "exercises/"))]
    assert all((site / f"{f}.html").is_file() for f in chapters)  # the student book is all there
    context, blocker = browser
    failures = {}
    with serve(site) as base:
        for page in [site / "intro.html", *pages]:
            report = check_page(context, blocker, site, base, _url(base, site, page), axe)
            if report.problems:
                _save_failure(report, site, page, prefix="instructor__")
                failures[page.name] = [str(p) for p in report.problems]
            if report.page is not None:
                report.page.close()
    assert not failures, "\n".join(f"{n}:\n  " + "\n  ".join(p) for n, p in failures.items())
