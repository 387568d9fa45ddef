"""Check a built static site in Debian's Chromium with the network cut (used by test_book_browser).

:func:`serve` publishes a folder on 127.0.0.1; :func:`chromium` starts Chromium (Playwright,
fresh profile) with every request that is not for 127.0.0.1 aborted; :func:`check_page` loads
one page and returns the :class:`Problem` list a reader would meet there: console errors,
uncaught exceptions, failed, erroring, external or never-ending requests, broken images, images
without alt text, unrendered or erroneous math, broken local links, anchors and
cross-references, links to placeholder addresses, more or fewer than one search box, and (given
axe-core's source) every serious or critical accessibility violation axe finds.
:func:`check_figures` scrubs and plays every static figure (``.tg-static``) and reports a
displayed frame that does not change; :func:`check_keyboard` works each one with Tab, the arrow
keys and Space only.
"""

from __future__ import annotations

import contextlib
import functools
import http.server
import re
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urljoin, urlsplit

from chromium_launch import CHROMIUM, CHROMIUM_ARGS, require_chromium

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "book"))
from offline_site import is_placeholder  # noqa: E402  (the build's own notion of a placeholder)

LOOPBACK = "127.0.0.1"


@dataclass(frozen=True)
class Problem:
    """One thing wrong on a page: ``kind`` (e.g. ``"broken-link"``) and what exactly."""

    kind: str
    detail: str

    def __str__(self) -> str:
        return f"[{self.kind}] {self.detail}"


@dataclass
class PageReport:
    url: str
    problems: list[Problem] = field(default_factory=list)
    console: list[str] = field(default_factory=list)
    local_bytes: int = 0  # the page and every local file it loaded
    page: object = None  # the Playwright page, left open for screenshots and figures


# -- serving
class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):  # keep pytest's output for failures
        pass


class _Server(http.server.ThreadingHTTPServer):
    # socketserver's backlog of 5 is less than Chromium's 6 connections to a host: when a busy
    # machine accepts late, a connection beyond it can have its SYN dropped and wait out TCP's
    # retry backoff (seconds, doubling).
    request_queue_size = 64


@contextlib.contextmanager
def serve(root: Path, handler=None) -> Iterator[str]:
    """Serve ``root`` on a free loopback port; yields the base URL (ending in ``/``).

    ``handler``: a request handler class of the caller's instead (a test's misbehaving server).
    """
    handler = handler or functools.partial(_QuietHandler, directory=str(root))
    server = _Server((LOOPBACK, 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://{LOOPBACK}:{server.server_address[1]}/"
    finally:
        server.shutdown()
        server.server_close()
        thread.join()


# -- the browser
class Blocker:
    """Route handler: requests for 127.0.0.1 (or files on disk) go through; all else is aborted.

    The aborted URLs are noted in :attr:`external`, the others in :attr:`local`.
    """

    def __init__(self):
        self.external: list[str] = []
        self.local: list[str] = []

    def __call__(self, route):
        url = route.request.url
        if urlsplit(url).hostname == LOOPBACK or url.startswith("file:"):
            self.local.append(url)
            route.continue_()
        else:
            self.external.append(url)
            route.abort("blockedbyclient")


@contextlib.contextmanager
def chromium(profile: Path):
    """A Playwright browser context on Debian's Chromium, profile in ``profile``, network cut.

    Yields ``(context, blocker)``.
    """
    from playwright.sync_api import sync_playwright

    require_chromium()
    with sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            str(profile),
            executable_path=CHROMIUM,
            headless=True,
            args=CHROMIUM_ARGS,
            viewport={"width": 1280, "height": 900},
            service_workers="block",
        )
        blocker = Blocker()
        context.route("**/*", blocker)
        try:
            yield context, blocker
        finally:
            context.close()


# -- what is looked at in the page
_WAIT_FOR_MATH = """async () => {
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) {
    await MathJax.startup.promise;
  }
  const imgs = [...document.images];
  imgs.forEach(img => { img.loading = 'eager'; });
  await Promise.all(imgs.map(img => img.decode().catch(() => null)));
}"""

#: How long a page may take to load, and then to fall quiet: long enough for a busy two-core
#: machine, short enough that a request that never ends fails the page rather than the run [s].
PATIENCE = 90.0
#: How long no request may be open before a page counts as loaded [s].
QUIET = 0.5


def _settle(page, open_requests: set, patience: float) -> None:
    """Wait until ``page`` has had no request open (``open_requests``, kept by the page's
    request events) for :data:`QUIET`. Raises TimeoutError naming the requests still open after
    ``patience``. Playwright's own "networkidle" once waited out its 30 s on a busy machine
    without saying what it waited for.
    """
    deadline = time.monotonic() + patience
    quiet_since = time.monotonic()
    while True:
        now = time.monotonic()
        if open_requests:
            quiet_since = now
        elif now - quiet_since >= QUIET:
            return
        if now > deadline:
            still = ", ".join(sorted(_short(r.url) for r in open_requests))
            raise TimeoutError(f"requests still open after {patience:.0f} s: {still}")
        page.wait_for_timeout(50)  # lets Playwright deliver the page's events meanwhile


_INSPECT = """() => {
  const skip = 'pre, code, script, style, textarea, mjx-container, .highlight';
  const raw = [];
  const walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
  for (let n = walker.nextNode(); n; n = walker.nextNode()) {
    if (n.parentElement && n.parentElement.closest(skip)) continue;
    const m = n.textContent.match(/\\\\\\(|\\\\\\)|\\\\\\[|\\\\\\]|\\$\\$|\\\\begin\\{/);
    if (m) raw.push(n.textContent.trim().slice(0, 80));
  }
  const math = [...document.querySelectorAll('.math')];
  return {
    images: [...document.images].map(img => ({
      src: img.getAttribute('src') || '', alt: img.getAttribute('alt'),
      ok: img.complete && img.naturalWidth > 0})),
    raw_math: raw,
    math: math.length,
    math_unrendered: math.filter(e => !e.querySelector('mjx-container'))
                         .map(e => e.textContent.trim().slice(0, 80)),
    math_errors: [...document.querySelectorAll('mjx-merror')]
                    .map(e => (e.getAttribute('data-mjx-error') || e.textContent).slice(0, 80)),
    unresolved: [...document.querySelectorAll('.xref')].filter(e => !e.closest('a[href]'))
                   .map(e => e.textContent.trim().slice(0, 80)),
    widgets: document.querySelectorAll(
      'script[type="application/vnd.jupyter.widget-view+json"], .jupyter-widgets').length,
    hrefs: [...document.querySelectorAll('a[href]')].map(a => a.href),
    // The page furniture's search boxes (the search page's own form, in the article, aside).
    searches: [...document.querySelectorAll('.search-button-field, .search-button, ' +
                                             'input[type="search"]')]
                 .filter(e => !e.closest('.bd-article, .bd-search-container') &&
                              e.getClientRects().length &&
                              getComputedStyle(e).visibility !== 'hidden')
                 .length,
    ids: [...document.querySelectorAll('[id], a[name]')].map(e => e.id || e.getAttribute('name')),
  };
}"""

_FILE_LIKE = re.compile(r"(^|/)[\w.-]+\.(png|jpe?g|gif|svg|webp)$", re.IGNORECASE)


class _Ids(HTMLParser):
    def __init__(self):
        super().__init__()
        self.ids: set[str] = set()

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if a.get("id"):
            self.ids.add(a["id"])
        if tag == "a" and a.get("name"):
            self.ids.add(a["name"])


@functools.lru_cache(maxsize=256)
def _ids_in(path: Path) -> frozenset[str]:
    parser = _Ids()
    parser.feed(path.read_text(encoding="utf8", errors="replace"))
    return frozenset(parser.ids)


def _local_file(root: Path, base: str, url: str) -> Path:
    """The file under ``root`` that ``url`` (below ``base``, http or file) names."""
    rel = unquote(urlsplit(url).path).removeprefix(unquote(urlsplit(base).path))
    target = root / rel
    return target / "index.html" if rel == "" or rel.endswith("/") or target.is_dir() else target


def _short(src: str) -> str:
    return src[:60] + "..." if src.startswith("data:") else src


def check_links(root: Path, base: str, page_url: str, hrefs, page_ids) -> list[Problem]:
    """Every local href's file exists under ``root`` and its ``#fragment`` names an element."""
    problems = []
    here = urlsplit(page_url)
    for href in dict.fromkeys(hrefs):
        parts = urlsplit(href)
        if not href.startswith(base):
            continue  # links to outside are fine as links; nothing is loaded from them
        target = _local_file(root, base, href)
        if not target.is_file():
            problems.append(Problem("broken-link", f"{href} (no file {target.relative_to(root)})"))
            continue
        frag = unquote(parts.fragment)
        if not frag:
            continue
        same_page = parts.path == here.path
        ids = set(page_ids) if same_page else _ids_in(target)
        if target.suffix == ".html" and frag not in ids:
            problems.append(Problem("broken-anchor", href))
    return problems


#: The page's serious and critical violations, as axe-core (injected by the test) sees them:
#: of every rule, or of the rules named; in the whole document, or in the elements a selector
#: names.
_AXE_RUN = """async ([rules, include]) => {
  // No preload: axe would fetch the theme's @import-ed styles from a wrong URL (a 404).
  const options = {resultTypes: ['violations'], preload: false};
  if (rules) options.runOnly = {type: 'rule', values: rules};
  const result = await axe.run(include || document, options);
  return result.violations.filter(v => v.impact === 'serious' || v.impact === 'critical')
    .map(v => ({id: v.id, impact: v.impact, help: v.help,
                nodes: v.nodes.map(n => n.target.join(' '))}));
}"""

#: The axe rules whose verdict a narrower window can change: what scrolls, how large a target
#: is, whether zoom is allowed. The rest read the document, which a resize leaves as it was.
#: Colour contrast changes only where the width changes what is shown: :data:`WIDTH_COLOUR_RULES`
#: are run again on the elements that :data:`MARK_RECOLOURED` finds.
LAYOUT_RULES = (
    "scrollable-region-focusable",
    "target-size",
    "meta-viewport",
    "meta-viewport-large",
)
WIDTH_COLOUR_RULES = ("color-contrast",)

# How an element looks at rest: hidden, or its colours. Running transitions end first (a copy
# button still fading out after the pointer left it is not what the width set).
_LOOKS = """async () => {
  await Promise.all(document.getAnimations().filter((a) => a instanceof CSSTransition)
    .map((a) => a.finished.catch(() => null)));
  return (e) => {
    const s = getComputedStyle(e);
    if (!e.getClientRects().length || s.visibility === 'hidden') return null;
    return [s.color, s.backgroundColor, s.backgroundImage, s.opacity].join(' ');
  };
}"""
#: Before a resize: how every element looks, kept in the page for :data:`MARK_RECOLOURED`.
REMEMBER_COLOURS = f"""async () => {{
  const look = await ({_LOOKS})();
  window.__tgLooks = new Map([...document.querySelectorAll('body *')].map((e) => [e, look(e)]));
}}"""
#: After it: each element shown now in colours it did not show before (recoloured, or hidden
#: until now, as a phone's menu button) gets ``RECOLOURED``; returns how many did.
_MARK = "data-tg-recoloured"
RECOLOURED = f"[{_MARK}]"
MARK_RECOLOURED = f"""async () => {{
  const look = await ({_LOOKS})();
  document.querySelectorAll('{RECOLOURED}').forEach((e) => e.removeAttribute('{_MARK}'));
  let n = 0;
  for (const e of document.querySelectorAll('body *')) {{
    const now = look(e);
    if (now !== null && now !== window.__tgLooks.get(e)) {{
      e.setAttribute('{_MARK}', '');
      n += 1;
    }}
  }}
  return n;
}}"""


def check_accessibility(
    page, axe_source: str, rules=None, include: str | None = None
) -> list[Problem]:
    """axe-core's serious and critical violations on ``page`` (axe is added to it, not the site,
    once), of every rule or of ``rules``, in the whole page or in the elements ``include``
    selects."""
    if not page.evaluate("typeof axe !== 'undefined'"):
        page.add_script_tag(content=axe_source)
    found = page.evaluate(_AXE_RUN, [list(rules) if rules else None, include])
    return [
        Problem(
            f"axe-{v['impact']}",
            f"{v['id']}: {v['help']} ({len(v['nodes'])}: {', '.join(v['nodes'][:3])})",
        )
        for v in found
    ]


_REFRESH = re.compile(r'<meta\s+http-equiv="refresh"\s+content="\d+;\s*url=([^"]+)"', re.IGNORECASE)


def check_page(
    context,
    blocker: Blocker,
    root: Path,
    base: str,
    url: str,
    axe: str | None = None,
    searches: int | None = 1,
    patience: float = PATIENCE,
) -> PageReport:
    """Load ``url`` (a page of the site ``root`` served at ``base``) and report what is wrong.

    ``axe``, axe-core's source, adds its serious and critical violations to the report.
    ``searches``: how many visible search boxes the page has (a book page: one; None for a
    page that is not the book's). ``patience``: seconds the loaded page may take to fall quiet
    (:func:`_settle`). A redirect page (``<meta http-equiv="refresh">``, the site's
    index.html) is checked for its target only; the target is a page of its own.
    """
    report = PageReport(url)
    source = _local_file(root, base, url)
    redirect = _REFRESH.search(source.read_text(encoding="utf8", errors="replace"))
    if redirect:
        href = urljoin(url, redirect.group(1).strip())
        report.problems.extend(check_links(root, base, url, [href], []))
        return report
    page = context.new_page()
    problems = report.problems
    local_before = len(blocker.local)
    external_before = len(blocker.external)

    def on_console(msg):
        report.console.append(f"{msg.type}: {msg.text}")
        if msg.type == "error":
            problems.append(Problem("console-error", msg.text))

    def on_failed(request):
        if request.url.startswith(base):
            problems.append(Problem("request-failed", f"{request.url} ({request.failure})"))

    def on_response(response):
        if response.status >= 400:
            problems.append(Problem("http-status", f"{response.status} {response.url}"))

    open_requests = set()  # from a request's start to its end or failure
    page.on("console", on_console)
    page.on("pageerror", lambda exc: problems.append(Problem("exception", str(exc))))
    page.on("request", open_requests.add)
    page.on("requestfinished", open_requests.discard)
    page.on("requestfailed", on_failed)
    page.on("requestfailed", open_requests.discard)
    page.on("response", on_response)
    try:
        page.goto(url, wait_until="load", timeout=PATIENCE * 1000)
        page.evaluate(_WAIT_FOR_MATH)
        _settle(page, open_requests, patience)
        seen = page.evaluate(_INSPECT)
    except Exception as exc:  # a page that cannot even be inspected is one problem, not a crash
        problems.append(Problem("load", repr(exc)))
        report.page = page
        return report
    for url_ in blocker.external[external_before:]:
        problems.append(Problem("external-request", url_))
    for img in seen["images"]:
        if not img["ok"]:
            problems.append(Problem("broken-image", _short(img["src"])))
        alt = (img["alt"] or "").strip()
        if not alt or _FILE_LIKE.search(alt):
            problems.append(Problem("missing-alt", f"{_short(img['src'])} alt={img['alt']!r}"))
    for text in seen["raw_math"]:
        problems.append(Problem("raw-math", text))
    for text in seen["math_unrendered"]:
        problems.append(Problem("math-unrendered", text))
    for text in seen["math_errors"]:
        problems.append(Problem("math-error", text))
    if seen["widgets"]:  # a live control on a page without a kernel is inert
        problems.append(Problem("inert-widget", f"{seen['widgets']} ipywidgets outputs"))
    for text in seen["unresolved"]:  # a cross-reference Sphinx could not resolve: no link
        problems.append(Problem("broken-xref", text))
    problems.extend(check_links(root, base, page.url, seen["hrefs"], seen["ids"]))
    for href in dict.fromkeys(seen["hrefs"]):
        if urlsplit(href).scheme in ("http", "https") and is_placeholder(href):
            problems.append(Problem("placeholder-link", href))
    if searches is not None and seen["searches"] != searches:
        problems.append(Problem("search-boxes", f"{seen['searches']} visible, {searches} expected"))
    if axe is not None:
        try:
            problems.extend(check_accessibility(page, axe))
        except Exception as exc:  # axe itself failing must not pass for a clean page
            problems.append(Problem("axe-error", repr(exc)))
    for loaded in dict.fromkeys(blocker.local[local_before:]):
        f = _local_file(root, base, loaded)
        report.local_bytes += f.stat().st_size if f.is_file() else 0
    report.page = page
    return report


#: How far a static figure's readout reaches past the figure's width [px].
_READOUT_OVERFLOW = """(fig) => {
  const r = fig.querySelector('.tg-readout');
  return r ? r.scrollWidth - r.clientWidth : 0;
}"""


def check_figures(page) -> tuple[int, list[Problem]]:
    """Scrub and play every static figure on ``page``; returns (figures, problems).

    A figure passes when moving its range input (to the middle and to the last frame) changes
    the displayed ``img.tg-frame`` and the new frame decodes, when Play advances the frame on
    its own, and when the readout of each frame shown fits the figure's width (what sticks out
    is cut off by the page's output area).
    """
    problems = []
    figures = page.locator(".tg-static")
    n = figures.count()
    for i in range(n):
        fig = figures.nth(i)
        fig.scroll_into_view_if_needed()
        name = fig.get_attribute("id")
        frame, rng = fig.locator("img.tg-frame"), fig.locator('input[type="range"]')
        first = frame.get_attribute("src")
        last = int(rng.get_attribute("max"))
        shown = set()
        wider = fig.evaluate(_READOUT_OVERFLOW)  # the opening frame's, then the others'
        for i in sorted({last // 2, last}):  # the middle too: a sweep may end where it began
            rng.fill(str(i))
            shown.add(frame.get_attribute("src"))
            wider = max(wider, fig.evaluate(_READOUT_OVERFLOW))
        if wider > 1:
            detail = f"{name}: the readout is {wider} px wider than the figure"
            problems.append(Problem("figure-readout", detail))
        decoded = frame.evaluate("i => i.decode().then(() => i.naturalWidth > 0, () => false)")
        if shown == {first} or not decoded:
            problems.append(Problem("figure-scrub", f"{name}: the range input did not change it"))
        rng.fill("0")
        before = frame.get_attribute("src")
        button = fig.locator("button")
        button.click()
        try:
            page.wait_for_function(
                "([img, src]) => img.getAttribute('src') !== src",
                arg=[frame.element_handle(), before],
                timeout=5000,
            )
        except Exception:
            problems.append(Problem("figure-play", f"{name}: Play did not advance the frame"))
        if button.get_attribute("aria-pressed") == "true":
            button.click()  # pause again
    return n, problems


_FOCUS = """() => {
  const e = document.activeElement, fig = e && e.closest('.tg-static');
  if (!fig) return null;
  const style = getComputedStyle(e);
  return {figure: fig.id, tag: e.tagName.toLowerCase(), ring: e.matches(':focus-visible') &&
          style.outlineStyle !== 'none' && parseFloat(style.outlineWidth) >= 2,
          src: fig.querySelector('img.tg-frame').getAttribute('src'),
          value: fig.querySelector('input[type="range"]').value,
          pressed: fig.querySelector('button').getAttribute('aria-pressed')};
}"""


def check_keyboard(page, max_tabs: int = 400) -> tuple[int, list[Problem]]:
    """Work every static figure on ``page`` with the keyboard alone; returns (figures, problems).

    Tab from the top of the page must reach each figure's controls, with a visible focus ring
    (``:focus-visible`` and an outline at least 2 px wide); there an arrow key must move the
    animation to another frame and Space must start it (and Space again pause it).
    """
    figures = page.eval_on_selector_all(".tg-static", "els => els.map(e => e.id)")
    problems, reached = [], set()
    page.evaluate("() => { document.activeElement && document.activeElement.blur(); }")
    page.evaluate("() => window.scrollTo(0, 0)")
    for _ in range(max_tabs):
        if reached == set(figures):
            break
        page.keyboard.press("Tab")
        here = page.evaluate(_FOCUS)
        if here is None or here["figure"] in reached:
            continue
        name = here["figure"]
        reached.add(name)
        if not here["ring"]:
            problems.append(
                Problem("figure-focus", f"{name}: no visible focus ring on the {here['tag']}")
            )
        key = "ArrowLeft" if int(here["value"]) > 0 else "ArrowRight"
        page.keyboard.press(key)
        moved = page.evaluate(_FOCUS)
        if moved is None or moved["src"] == here["src"] or moved["value"] == here["value"]:
            problems.append(Problem("figure-keys", f"{name}: {key} did not move it"))
            continue
        page.keyboard.press(" ")
        try:
            page.wait_for_function(
                "([id, src]) => { const f = document.getElementById(id);"
                " return f.querySelector('img.tg-frame').getAttribute('src') !== src &&"
                " f.querySelector('button').getAttribute('aria-pressed') === 'true'; }",
                arg=[name, moved["src"]],
                timeout=5000,
            )
        except Exception:
            problems.append(Problem("figure-keys", f"{name}: Space did not start it"))
            continue
        page.keyboard.press(" ")
        if page.evaluate(_FOCUS)["pressed"] != "false":
            problems.append(Problem("figure-keys", f"{name}: Space again did not pause it"))
    for name in figures:
        if name not in reached:
            problems.append(Problem("figure-focus", f"{name}: Tab never reached it"))
    return len(figures), problems


def pages_of(root: Path) -> list[Path]:
    """Every HTML page of the built site, in a stable order."""
    return sorted(p for p in root.rglob("*.html") if "_static" not in p.parts)
