"""Feedback pictures: the student's curve against the reference, written as PNG files.

A :class:`Picture` is plain data (curves, arrows, marked points per panel) that the exercise
modules build in the grader process; :func:`draw` renders it with matplotlib's object-oriented
API (no pyplot, no global backend), so that grading never depends on a display. The reference
implementation never imports matplotlib; only this grader module does, and only when drawing.
"""

from __future__ import annotations

import base64
import html
import textwrap
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

STYLE = {
    "student": {"color": "#d95f02", "lw": 2.2, "ls": "-", "zorder": 3},
    "reference": {"color": "#1f5fbf", "lw": 1.6, "ls": "--", "zorder": 2},
    "limit": {"color": "#b2182b", "lw": 1.2, "ls": ":", "zorder": 1},
    "given": {"color": "#222222", "lw": 1.4, "ls": "-", "zorder": 4},
}
#: Arrow colours: the student's headings differ from the student's path, which they lie along.
ARROW = {"student": "#7b3294", "reference": "#1f5fbf", "given": "#222222"}


@dataclass
class Series:
    """A curve ``y(x)``; ``role`` picks its style (student, reference, limit, given)."""

    x: np.ndarray
    y: np.ndarray
    label: str
    role: str = "student"
    markers: bool = False


@dataclass
class Arrows:
    """Arrows of direction ``(u, v)`` at ``(x, y)``, drawn with one length per panel."""

    x: np.ndarray
    y: np.ndarray
    u: np.ndarray
    v: np.ndarray
    label: str
    role: str = "student"


@dataclass
class Points:
    """Marked points, such as boundary conditions a curve must pass through."""

    x: np.ndarray
    y: np.ndarray
    label: str


@dataclass
class Panel:
    xlabel: str
    ylabel: str
    series: list[Series] = field(default_factory=list)
    arrows: list[Arrows] = field(default_factory=list)
    points: list[Points] = field(default_factory=list)
    equal: bool = False
    title: str = ""
    ylim: tuple[float, float] | None = None
    #: Positions and labels of the x ticks (None: automatic).
    xticks: tuple[list, list] | None = None


@dataclass
class Picture:
    """One feedback figure: a title, one or more panels side by side, a note below."""

    title: str
    panels: list[Panel]
    note: str = ""


def _extent(panel: Panel) -> float:
    xs = [np.ravel(s.x) for s in panel.series] + [np.ravel(a.x) for a in panel.arrows]
    ys = [np.ravel(s.y) for s in panel.series] + [np.ravel(a.y) for a in panel.arrows]
    xs = np.concatenate(xs) if xs else np.zeros(1)
    ys = np.concatenate(ys) if ys else np.zeros(1)
    xs, ys = xs[np.isfinite(xs)], ys[np.isfinite(ys)]
    span = max(np.ptp(xs) if xs.size else 0.0, np.ptp(ys) if ys.size else 0.0)
    return span if span > 0 else 1.0


def _draw_panel(ax, panel: Panel) -> None:
    for s in panel.series:
        style = dict(STYLE[s.role])
        ax.plot(s.x, s.y, label=s.label, marker="o" if s.markers else None, ms=3, **style)
    length = 0.12 * _extent(panel)
    tips = []
    for a in panel.arrows:
        u, v = np.atleast_1d(np.asarray(a.u, dtype=float)), np.atleast_1d(np.asarray(a.v, float))
        norm = np.hypot(u, v)
        norm[norm == 0] = 1.0
        u, v = u / norm * length, v / norm * length
        x, y = np.atleast_1d(np.asarray(a.x, dtype=float)), np.atleast_1d(np.asarray(a.y, float))
        tips += [np.column_stack([x, y]), np.column_stack([x + u, y + v])]
        style = STYLE[a.role]
        ax.quiver(
            x,
            y,
            u,
            v,
            angles="xy",
            scale_units="xy",
            scale=1,
            color=ARROW.get(a.role, style["color"]),
            width=0.006 if a.role == "student" else 0.004,
            zorder=style["zorder"] + 1,
            label=a.label,
        )
    for p in panel.points:
        ax.plot(p.x, p.y, "o", color="black", ms=6, mfc="white", mew=1.6, zorder=6, label=p.label)
    if tips:  # quiver does not widen the axes to its arrow heads
        xy = np.vstack(
            tips + [np.column_stack([np.ravel(s.x), np.ravel(s.y)]) for s in panel.series]
        )
        xy = xy[np.all(np.isfinite(xy), axis=1)]
        lo, hi = xy.min(axis=0), xy.max(axis=0)
        pad = 0.08 * max(float(np.max(hi - lo)), 1e-9)
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(lo[1] - pad, hi[1] + pad)
    if panel.xticks:
        ax.set_xticks(*panel.xticks)
    if not panel.ylabel:
        ax.set_yticks([])
    if panel.ylim:
        ax.set_ylim(*panel.ylim)
    if panel.equal:
        ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(panel.xlabel)
    ax.set_ylabel(panel.ylabel)
    if panel.title:
        ax.set_title(panel.title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")


def draw(picture: Picture, path) -> Path:
    """Render ``picture`` as a PNG at ``path`` (folders are created); returns the path."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    n = len(picture.panels)
    fig = Figure(figsize=(max(6.4, 4.8 * n + 0.4), 4.2), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    for i, panel in enumerate(picture.panels):
        _draw_panel(fig.add_subplot(1, n, i + 1), panel)
    fig.suptitle("\n".join(textwrap.wrap(picture.title, 70 * n)), fontsize=11)
    if picture.note:
        fig.supxlabel(picture.note, fontsize=9)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format="png", metadata={"Software": None})
    return path


def html_with_image(text: str, png: Path, alt: str) -> str:
    """Gradescope ``html`` output: the report text as preformatted text, then the picture
    embedded as a data URL (Gradescope shows it inline; nothing is fetched)."""
    data = base64.b64encode(Path(png).read_bytes()).decode("ascii")
    return (
        f"<pre>{html.escape(text)}</pre>\n"
        f'<p><img alt="{html.escape(alt)}" style="max-width:100%" '
        f'src="data:image/png;base64,{data}"></p>'
    )


def write_pictures(questions, folder) -> None:
    """Draw each question's picture as ``folder/feedback-<qid>.png`` and record its path in
    ``question.picture``; an older picture of a question that has none now is removed."""
    folder = Path(folder)
    for q in questions:
        target = folder / f"feedback-{q.qid}.png"
        target.unlink(missing_ok=True)
        if q.figure is None:
            continue
        try:
            draw(q.figure, target)
        except Exception:  # a picture is a courtesy: it must never cost a grade
            target.unlink(missing_ok=True)
            continue
        q.picture = str(target)
