"""Feedback pictures: the student's curve against the reference, written as PNG files.

A :class:`Picture` is plain data (curves, arrows, marked points per panel) that the exercise
modules build in the grader process; :func:`draw` renders it with matplotlib's object-oriented
API (no pyplot, no global backend), so that grading never depends on a display. The reference
implementation never imports matplotlib; only this grader module does, and only when drawing.
"""

from __future__ import annotations

import base64
import html
import math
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
    """A curve ``y(x)``; ``role`` picks its style (student, reference, limit, given).

    ``line=False`` draws the points alone (values per input rather than a curve). Where a
    student's ``y`` is not finite (0 / 0 gives NaN) a cross on the bottom edge marks it."""

    x: np.ndarray
    y: np.ndarray
    label: str
    role: str = "student"
    markers: bool = False
    line: bool = True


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
    #: Arrow length in data units (``None``: 0.12 of the data's extent).
    arrow_length: float | None = None
    #: Height over width of the panel's box (``None``: from the data for an equal aspect, else
    #: :data:`ASPECT`).
    aspect: float | None = None


@dataclass
class Picture:
    """One feedback figure: a title, one or more panels, a note below.

    ``columns``: panels per row (all in one row by default; 1 stacks them, sharing nothing but
    the width)."""

    title: str
    panels: list[Panel]
    note: str = ""
    columns: int | None = None


#: Width of one panel [in] and the height-to-width ratio of a panel without an equal aspect.
PANEL_WIDTH = 4.6
ASPECT = 0.62
#: Limits of the height-to-width ratio of an equal-aspect panel (a strip of arrows, a tall path).
ASPECT_RANGE = (0.22, 1.3)


def _finite_xy(x, y) -> np.ndarray:
    xy = np.column_stack([np.ravel(np.asarray(x, float)), np.ravel(np.asarray(y, float))])
    return xy[np.all(np.isfinite(xy), axis=1)]


def _extent(panel: Panel) -> float:
    parts = [_finite_xy(s.x, s.y) for s in panel.series] + [
        _finite_xy(a.x, a.y) for a in panel.arrows
    ]
    xy = np.vstack(parts) if parts else np.zeros((1, 2))
    span = float(np.max(np.ptp(xy, axis=0))) if xy.size else 0.0
    return span if span > 0 else 1.0


def _arrow_vectors(panel: Panel, a: Arrows):
    length = (panel.arrow_length or 0.12) * (1.0 if panel.arrow_length else _extent(panel))
    u, v = np.atleast_1d(np.asarray(a.u, dtype=float)), np.atleast_1d(np.asarray(a.v, float))
    norm = np.hypot(u, v)
    norm[~(norm > 0)] = 1.0
    x, y = np.atleast_1d(np.asarray(a.x, dtype=float)), np.atleast_1d(np.asarray(a.y, float))
    return x, y, u / norm * length, v / norm * length


def _limits(panel: Panel):
    """Axis limits that hold the arrow heads too (quiver does not widen the axes to them), or
    None when matplotlib's own will do."""
    if not panel.arrows:
        return None
    parts = [_finite_xy(s.x, s.y) for s in panel.series]
    parts += [_finite_xy(p.x, p.y) for p in panel.points]
    for a in panel.arrows:
        x, y, u, v = _arrow_vectors(panel, a)
        parts += [_finite_xy(x, y), _finite_xy(x + u, y + v)]
    xy = np.vstack(parts)
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    pad = 0.06 * max(float(np.max(hi - lo)), 1e-9)
    return (lo[0] - pad, hi[0] + pad), (lo[1] - pad, hi[1] + pad)


def _aspect(panel: Panel) -> float:
    """Height over width of the panel's box: the data's for an equal-aspect panel, so that the
    box fills its share of the figure."""
    if not panel.equal:
        return ASPECT
    lim = _limits(panel)
    if lim is None:
        xy = np.vstack([_finite_xy(s.x, s.y) for s in panel.series] or [np.zeros((1, 2))])
        lim = tuple((float(lo), float(hi)) for lo, hi in zip(xy.min(axis=0), xy.max(axis=0)))
    (x0, x1), (y0, y1) = lim
    ratio = (y1 - y0) / (x1 - x0) if x1 > x0 else 1.0
    return float(np.clip(ratio, *ASPECT_RANGE))


def _not_finite(s: Series) -> np.ndarray:
    """Where a student's curve is not a number (drawn as crosses), else nowhere."""
    y = np.asarray(s.y, dtype=float)
    return ~np.isfinite(y) if s.role == "student" else np.zeros(y.shape, bool)


def _nan_label(s: Series) -> str:
    return f"{s.label}: not a number (NaN)"


def _labels(panel: Panel) -> list[str]:
    """The legend labels the panel draws, in order."""
    out = []
    for s in panel.series:
        out += [s.label] + ([_nan_label(s)] if np.any(_not_finite(s)) else [])
    return out + [a.label for a in panel.arrows] + [p.label for p in panel.points]


def _draw_panel(ax, panel: Panel) -> None:
    for s in panel.series:
        style = dict(STYLE[s.role])
        if not s.line:
            style.update(ls="none", marker="o" if s.role == "student" else "s", ms=7)
            style["mfc"] = "none" if s.role != "student" else style["color"]
        elif s.markers:
            style.update(marker="o", ms=3)
        ax.plot(s.x, s.y, label=s.label, **style)
        bad = _not_finite(s)
        if np.any(bad):
            ax.plot(
                np.asarray(s.x, float)[bad],
                np.full(int(bad.sum()), 0.04),
                "x",
                color=style["color"],
                ms=9,
                mew=2.2,
                transform=ax.get_xaxis_transform(),
                label=_nan_label(s),
                clip_on=False,
            )
    for a in panel.arrows:
        x, y, u, v = _arrow_vectors(panel, a)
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
            width=0.005 if a.role == "student" else 0.0035,
            zorder=style["zorder"] + 1,
            label=a.label,
        )
    for p in panel.points:
        ax.plot(p.x, p.y, "o", color="black", ms=6, mfc="white", mew=1.6, zorder=6, label=p.label)
    lim = _limits(panel)
    if lim is not None:
        ax.set_xlim(*lim[0])
        ax.set_ylim(*lim[1])
    if panel.xticks:
        ax.set_xticks(*panel.xticks)
    if not panel.ylabel:
        ax.set_yticks([])
    if panel.ylim:
        ax.set_ylim(*panel.ylim)
    if panel.equal:
        ax.set_aspect("equal", adjustable="datalim" if lim is None else "box")
    ax.set_xlabel(panel.xlabel)
    ax.set_ylabel(panel.ylabel)
    if panel.title:
        ax.set_title(panel.title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.margins(x=0.02)


def _key(axes) -> tuple[list, list]:
    """The legend's entries over all panels, each label once."""
    seen: dict = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(label, handle)
    return list(seen.values()), list(seen)


#: Legend entries per row, and the height of one row of the legend and of a line of the note [in].
KEY_COLUMNS, KEY_ROW, NOTE_LINE = 3, 0.24, 0.2
#: Margin around the drawn content's box [in]: about 6 px of white at 100 dpi (text's ink reaches
#: a little past its box).
PAD = 0.09


def draw(picture: Picture, path) -> Path:
    """Render ``picture`` as a PNG at ``path`` (folders are created); returns the path.

    Each panel gets a box of the shape its content needs (an equal-aspect panel the shape of
    its data), the figure is sized to those boxes, one legend for all panels and the note sit
    under them (never over the data), and the margins are trimmed, so that the content fills
    the picture."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from PIL import Image

    n = len(picture.panels)
    cols = max(1, min(picture.columns or n, n))
    rows = -(-n // cols)
    width = PANEL_WIDTH * (1.35 if cols == 1 else 1.0)
    aspects = [p.aspect or _aspect(p) for p in picture.panels]
    heights = [max(aspects[r * cols : (r + 1) * cols]) * width for r in range(rows)]
    chars = int(100 * cols * width / PANEL_WIDTH)
    note = textwrap.wrap(picture.note, chars)
    labels = list(dict.fromkeys(label for p in picture.panels for label in _labels(p)))
    ncol = min(len(labels), KEY_COLUMNS * cols) or 1
    key = KEY_ROW * -(-len(labels) // ncol) + NOTE_LINE * len(note) + 0.05
    fig = Figure(
        figsize=(width * cols + 0.3, sum(heights) + 0.5 * rows + key + 0.5),
        dpi=100,
        layout="constrained",
    )
    fig.get_layout_engine().set(w_pad=0.03, h_pad=0.03, wspace=0.03, hspace=0.04)
    canvas = FigureCanvasAgg(fig)
    grid = fig.add_gridspec(rows + 1, cols, height_ratios=[*heights, key])
    axes = [
        _drawn(fig.add_subplot(grid[i // cols, i % cols]), p) for i, p in enumerate(picture.panels)
    ]
    fig.suptitle("\n".join(textwrap.wrap(picture.title, int(0.55 * chars))), fontsize=11)
    below = fig.add_subplot(grid[rows, :])
    below.axis("off")
    if labels:
        below.legend(
            *_key(axes),
            loc="upper center",
            ncol=ncol,
            fontsize=8.5,
            frameon=False,
            borderaxespad=0.0,
            columnspacing=1.4,
        )
    if note:
        below.text(
            0.5,
            0.0,
            "\n".join(note),
            ha="center",
            va="bottom",
            fontsize=9,
            transform=below.transAxes,
        )
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # One draw, cropped to what it drew plus a margin: savefig's tight box would draw it twice.
    canvas.draw()
    box = fig.get_tightbbox(canvas.get_renderer()).padded(PAD)  # inches, from the bottom left
    (width, height), dpi = canvas.get_width_height(), fig.dpi
    crop = (
        max(0, math.floor(box.x0 * dpi)),
        max(0, math.floor(height - box.y1 * dpi)),
        min(width, math.ceil(box.x1 * dpi)),
        min(height, math.ceil(height - box.y0 * dpi)),
    )
    image = Image.frombuffer("RGBA", (width, height), canvas.buffer_rgba())
    image.crop(crop).save(path, format="png")
    return path


def _drawn(ax, panel: Panel):
    _draw_panel(ax, panel)
    return ax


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
