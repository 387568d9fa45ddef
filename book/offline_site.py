"""Sphinx extension that keeps the static book self-contained, and checks it as it builds.

Loaded through ``sphinx.local_extensions`` in ``_config.yml``. For every HTML page it

* drops the scripts a reader without network could not use: the ipywidgets state blob (the
  figures have a static form, see :mod:`trajgen.widgets.static`) and sphinx-thebe's scripts
  (thebe is off; its inline configuration is also emitted twice, a console error);
* points the figures' "download the notebook" links at the page's own source notebook
  (``_sources/...ipynb``, the same file as the theme's download button);
* warns, so that ``make book`` (``--warningiserror``) fails, when a page would load a script or
  style from another host, shows an image without alt text, or holds a live ipywidgets output
  (a control that cannot work without a kernel).

Before the build it settles the page furniture from ``_config.yml``: the repository button is shown
exactly when ``repository.url`` names a repository, a placeholder address there or in
``launch_buttons`` (example.org, the Jupyter Book default, ...) is a warning, and the top header
stays empty (one search box: the sidebar's, or the article header's button on a narrow screen).
"""

from __future__ import annotations

import re
from html.parser import HTMLParser
from urllib.parse import urlsplit

from sphinx.util import logging

logger = logging.getLogger(__name__)

#: Placeholder href written by trajgen.widgets.static; replaced here by the notebook's URL.
NOTEBOOK_HREF = "#tg-notebook-download"
WIDGET_STATE = "application/vnd.jupyter.widget-state+json"
WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
_FILE_LIKE = re.compile(r"(^|/)[\w.-]+\.(png|jpe?g|gif|svg|webp)$", re.IGNORECASE)
#: Names reserved for examples and documentation (RFC 2606, RFC 6761): never a real service.
_RESERVED_HOST = re.compile(
    r"(^|\.)(example\.(com|net|org|edu)|example|invalid|test|localhost)$", re.IGNORECASE
)
#: What Jupyter Book links to when a book names no repository of its own.
JUPYTER_BOOK_DEFAULT_REPOSITORY = "https://github.com/executablebooks/jupyter-book"


def is_placeholder(url: str) -> bool:
    """Whether ``url`` is an address that was never filled in (reserved host, tool default)."""
    host = urlsplit(url.strip()).hostname or ""
    default = url.strip().rstrip("/").lower() == JUPYTER_BOOK_DEFAULT_REPOSITORY
    return default or not host or bool(_RESERVED_HOST.search(host))


def _configure_theme(app, config):
    options = config.html_theme_options
    repository = (options.get("repository_url") or "").strip()
    addresses = {"repository.url": repository}
    for key, value in (options.get("launch_buttons") or {}).items():
        if key.endswith("_url"):
            addresses[f"launch_buttons.{key}"] = (value or "").strip()
    for name, url in addresses.items():
        if url and is_placeholder(url):
            logger.warning(
                "_config.yml: %s is a placeholder (%s); leave it empty or give the course's real "
                "address (README, Launch buttons)",
                name,
                url,
            )
    hubs = [name for name, url in addresses.items() if url and name != "repository.url"]
    if hubs and not repository:
        logger.warning(
            "_config.yml: %s is set but repository.url is empty; a launch button needs both",
            ", ".join(hubs),
        )
    options["use_repository_button"] = bool(repository)
    # pydata-sphinx-theme adds a search field to the top header unless told otherwise; the book
    # theme already has one in the sidebar, and that header would hold nothing else.
    options.setdefault("navbar_persistent", [])


def _unwanted(js) -> bool:
    attrs = getattr(js, "attributes", {}) or {}
    name = str(getattr(js, "filename", "") or "")
    return (
        attrs.get("type") == WIDGET_STATE
        or "THEBE_JS_URL" in (attrs.get("body") or "")
        or name.endswith("sphinx-thebe.js")
    )


class _Images(HTMLParser):
    def __init__(self):
        super().__init__()
        self.found: list[dict[str, str | None]] = []

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.found.append(dict(attrs))


def images_without_alt(body: str) -> list[str]:
    """The ``src`` of every ``<img>`` in ``body`` whose alt text is missing or a file name."""
    parser = _Images()
    parser.feed(body)
    bad = []
    for img in parser.found:
        alt = (img.get("alt") or "").strip()
        src = img.get("src") or ""
        if not alt or _FILE_LIKE.search(alt) or alt == src:
            bad.append(src if not src.startswith("data:") else src[:40] + "...")
    return bad


def _page_context(app, pagename, templatename, context, doctree):
    scripts = context.get("script_files")
    if scripts is not None:
        scripts[:] = [js for js in scripts if not _unwanted(js)]
        for js in scripts:
            if "://" in str(js.filename or ""):
                logger.warning(
                    "page loads a script from another host: %s", js.filename, location=pagename
                )
    for css in context.get("css_files") or []:
        if "://" in str(getattr(css, "filename", css)):
            logger.warning("page loads a style from another host: %s", css, location=pagename)

    body = context.get("body")
    if not body:
        return
    if 'role="doc-biblioentry"' in body:
        # docutils lists citations in a role="list" whose items are doc-biblioentry, a role
        # DPUB-ARIA has deprecated: screen readers (and axe) then find a list without items.
        body = body.replace('role="doc-biblioentry"', 'role="listitem"')
        context["body"] = body
    if NOTEBOOK_HREF in body and context.get("sourcename"):
        href = context["pathto"]("_sources/" + context["sourcename"], 1)
        body = body.replace(f'href="{NOTEBOOK_HREF}"', f'href="{href}" download')
        context["body"] = body
    if WIDGET_VIEW in body:
        logger.warning(
            "a live ipywidgets output, inert without a kernel: show the figure object itself "
            "(its static form), not a widget",
            location=pagename,
        )
    for src in images_without_alt(body):
        logger.warning(
            "image without alt text (give the cell metadata mystnb.image.alt): %s",
            src,
            location=pagename,
        )


def setup(app):
    app.connect("config-inited", _configure_theme)
    # After myst-nb (priority 500) has added each page's own scripts.
    app.connect("html-page-context", _page_context, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
