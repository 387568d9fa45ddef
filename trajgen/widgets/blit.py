"""Redraw only what moved: a cached picture of a figure's still parts, with its moving artists
drawn over it.

A full Agg draw of a lesson figure spends most of its time on things a slider never changes:
tick labels, axis labels, grids, legends. :class:`Blitter` learns which artists a figure's
``update`` touches (matplotlib marks them *stale*), draws everything else once into a
background, and afterwards restores that background and draws only the moving artists, in
matplotlib's own order. When an axis' limits change, or an artist not seen moving before
changes, it draws the whole figure again and re-learns; so it does after any draw it did not
make itself (a savefig, a static-site frame), since that draw hid which artists changed. The
picture is a full draw's, up to rounding on a few anti-aliased edge pixels (tests compare).

Still artists that matplotlib draws above a moving one (legends, mostly: their text is the
costliest thing in a frame) are drawn again only where something moving comes near them;
elsewhere their pixels are copied from a picture of the still parts taken with them.

The same works on an ipympl canvas (an Agg canvas underneath): :meth:`Blitter.draw` updates its
pixels, and the canvas' ``blit()`` sends the changed ones to the page.
"""

from __future__ import annotations

import io
from operator import methodcaller

import numpy as np
from matplotlib.axes import Axes
from matplotlib.axis import Axis
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import Image

_zorder = methodcaller("get_zorder")
#: Pixels added around an artist's extent for anti-aliasing, on top of its line width.
_PAD = 2


def _pixel_box(artist, renderer, height: int, width: int):
    """The canvas rows and columns ``(r0, r1, c0, c1)`` that ``artist`` may paint (its window
    extent, padded), ``()`` if it paints nothing, or None if its extent is unknown."""
    try:
        box = artist.get_window_extent(renderer)
    except Exception:  # an artist without a usable extent: assume it may paint anywhere
        return None
    x0, y0, x1, y1 = box.extents
    if not (x1 >= x0 and y1 >= y0):  # empty (a line without data)
        return ()
    if not all(np.isfinite([x0, y0, x1, y1])):
        return None
    lw = getattr(artist, "get_linewidth", lambda: 0)()
    lw = float(np.max(lw)) if np.size(lw) else 0.0
    pad = _PAD + lw * renderer.dpi / 72
    r0, r1 = int(np.floor(height - y1 - pad)), int(np.ceil(height - y0 + pad))
    c0, c1 = int(np.floor(x0 - pad)), int(np.ceil(x1 + pad))
    return max(r0, 0), min(r1, height), max(c0, 0), min(c1, width)


def _meet(a: tuple, b: tuple) -> bool:
    return bool(a and b) and a[0] < b[1] and b[0] < a[1] and a[2] < b[3] and b[2] < a[3]


def canvas_image(canvas) -> Image.Image:
    """The canvas' pixels as an RGBA image over its buffer (no copy)."""
    return Image.frombuffer("RGBA", canvas.get_width_height(), canvas.buffer_rgba())


def encode_png(canvas) -> bytes:
    """The canvas' pixels as PNG bytes: opaque RGB at zlib level 1, about twice as fast as the
    default RGBA at level 6 and within a few per cent of its size for line art."""
    buf = io.BytesIO()
    canvas_image(canvas).convert("RGB").save(buf, "png", compress_level=1)
    return buf.getvalue()


def _is_furniture(ax: Axes, a) -> bool:
    """The axes' own patch, spines and axis objects: they change only with its limits."""
    return a is ax.patch or isinstance(a, Axis) or a in ax.spines.values()


def _axes_children(ax: Axes) -> list:
    """What ``Axes.draw`` draws after the patch, in its order (by zorder, stable): without
    spines when the frame is off, without the axis objects when the axis is off."""
    framed = ax.axison and ax.get_frame_on()
    kids = [
        a
        for a in ax.get_children()
        if not _is_furniture(ax, a) or (ax.axison if isinstance(a, Axis) else framed)
    ]
    return sorted((a for a in kids if a is not ax.patch), key=_zorder)


def _figure_children(fig: Figure) -> list:
    """What ``Figure.draw`` draws after its patch, in its order."""
    return sorted((a for a in fig.get_children() if a is not fig.patch), key=_zorder)


class Blitter:
    """Render ``fig`` to PNG, redrawing only the artists that changed since the last render.

    Attributes
    ----------
    full_draws, fast_draws : int
        How many renders drew the whole figure, and how many only its moving artists.
    """

    def __init__(self, fig: Figure):
        self.fig = fig
        self._moving: set = set()  # every artist seen changed so far
        self._overlay: list = []  # drawn over the background, in matplotlib's order
        self._background = None
        self._covers: dict = {}  # still overlay artist -> its pixel box in self._still_picture
        self._still_picture = None
        self._key = None
        self._drawing = False
        self.full_draws = self.fast_draws = 0
        fig.canvas.mpl_connect("draw_event", self._on_draw)

    def expect_moving(self, artists) -> None:
        """Treat ``artists`` as moving from the start (handles under the mouse), so that their
        first change does not cost a whole draw."""
        self._moving |= set(artists)
        self._background = None  # the next render plans its overlay with them

    def _on_draw(self, _event) -> None:
        if not self._drawing:  # someone else drew: stale flags were reset behind our back
            self._background = None

    def _artists(self) -> list:
        """The artists whose changes are tracked: what axes and figure hold, without the axes'
        own furniture (patch, spines, axis objects), which only changes with the limits that
        :meth:`_layout_key` watches."""
        out = []
        for ax in self.fig.axes:
            out += [a for a in ax.get_children() if not _is_furniture(ax, a)]
        out += [a for a in self.fig.get_children() if a is not self.fig.patch]
        return [a for a in out if not isinstance(a, Axes)]

    def _layout_key(self) -> tuple:
        """Limits and positions of every axes: if any changes, ticks and labels move; and the
        canvas' size in pixels (ipympl changes the dpi to the screen's pixel ratio)."""
        axes = tuple(
            (tuple(ax.viewLim.bounds), tuple(ax.get_position().bounds)) for ax in self.fig.axes
        )
        return axes, tuple(self.fig.bbox.bounds)

    def _plan_overlay(self) -> list | None:
        """The artists to draw over the background, or None if the still parts cannot be
        separated (an axes itself would have to be drawn over).

        In each axes, everything from the lowest moving zorder up is redrawn, so that whatever
        matplotlib draws above a moving artist is drawn above it here too.
        """
        overlay = []
        for ax in sorted(self.fig.axes, key=_zorder):
            kids = _axes_children(ax)
            zs = [a.get_zorder() for a in kids if a in self._moving]
            if zs:
                overlay += [a for a in kids if a.get_zorder() >= min(zs)]
        kids = _figure_children(self.fig)
        zs = [a.get_zorder() for a in kids if a in self._moving]
        if zs:
            top = [a for a in kids if a.get_zorder() >= min(zs)]
            if any(isinstance(a, Axes) for a in top):
                return None
            overlay += top
        return overlay

    def _draw_all(self) -> None:
        canvas = self.fig.canvas
        self.full_draws += 1
        overlay = self._plan_overlay()
        if overlay is None:  # nothing to cache: draw everything, every time
            FigureCanvasAgg.draw(canvas)
            self._background = None
            return
        for a in overlay:
            a.set_animated(True)  # a canvas draw leaves animated artists out
        self._drawing = True
        try:
            # Agg's own draw: an ipympl canvas' draw() would also send this unfinished picture
            FigureCanvasAgg.draw(canvas)
            self._background = canvas.copy_from_bbox(self.fig.bbox)
        finally:
            self._drawing = False
            for a in overlay:
                a.set_animated(False)
        self._overlay = overlay
        self._plan_covers(overlay)
        for a in overlay:
            self.fig.draw_artist(a)

    def _plan_covers(self, overlay: list) -> None:
        """Take the picture of the background with the still overlay artists drawn on it, and
        their pixel boxes: where nothing moving comes near, their pixels are copied from it."""
        self._covers, self._still_picture = {}, None
        still = [a for a in overlay if a not in self._moving and a.get_visible()]
        if not still:
            return
        renderer = self.fig.canvas.get_renderer()
        h, w = int(renderer.height), int(renderer.width)
        boxes = {a: _pixel_box(a, renderer, h, w) for a in still}
        if any(b is None for b in boxes.values()):
            return  # one might paint anywhere: draw them all, every time
        for a in still:
            self.fig.draw_artist(a)
        self._still_picture = np.array(self.fig.canvas.buffer_rgba())
        self._covers = {a: b for a, b in boxes.items() if b}
        self.fig.canvas.restore_region(self._background)

    def _draw_overlay(self) -> None:
        """The fast path: over the restored background, the moving artists and every still one
        they come near, in matplotlib's order; the other still ones copied from the picture."""
        cached = dict(self._covers)
        if cached:
            renderer = self.fig.canvas.get_renderer()
            h, w = int(renderer.height), int(renderer.width)
            near = []  # boxes of what is drawn: a still artist meeting one is drawn too
            for a in self._overlay:
                if a in self._moving and a.get_visible():
                    box = _pixel_box(a, renderer, h, w)
                    near.append((0, h, 0, w) if box is None else box)
            grew = True
            while grew:  # until no copied artist meets a drawn one
                grew = False
                for a, box in list(cached.items()):
                    if any(_meet(box, b) for b in near):
                        del cached[a]
                        near.append(box)
                        grew = True
            pixels = np.asarray(self.fig.canvas.buffer_rgba())
            for r0, r1, c0, c1 in cached.values():
                pixels[r0:r1, c0:c1] = self._still_picture[r0:r1, c0:c1]
        for a in self._overlay:
            if a not in cached:
                self.fig.draw_artist(a)

    def render(self) -> bytes:
        """Draw the figure as it now is and return it as PNG bytes."""
        self.draw()
        return encode_png(self.fig.canvas)

    def draw(self) -> None:
        """Bring the canvas' pixels up to date with the figure, drawing only what moved."""
        for ax in self.fig.axes:
            ax.apply_aspect()  # what a draw would do to the limits first
        tracked = self._artists()
        # matplotlib marks an artist stale when it changes; on the first render all are new
        changed = {a for a in tracked if a.stale} if self.full_draws else set()
        key = self._layout_key()
        fresh = changed <= self._moving and key == self._key
        self._moving |= changed
        self._key = key
        if self._background is not None and fresh:
            self.fast_draws += 1
            self.fig.canvas.restore_region(self._background)
            self._draw_overlay()
        else:
            self._draw_all()
        for a in tracked:  # an empty text or hidden artist is never drawn, so never un-staled
            a.stale = False
