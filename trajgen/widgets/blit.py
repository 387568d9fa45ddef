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

The same works on an ipympl canvas (an Agg canvas underneath): :meth:`Blitter.draw` updates its
pixels, and the canvas' ``blit()`` sends the changed ones to the page.
"""

from __future__ import annotations

import io
from operator import methodcaller

from matplotlib.axes import Axes
from matplotlib.axis import Axis
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import Image

_zorder = methodcaller("get_zorder")


def encode_png(canvas) -> bytes:
    """The canvas' pixels as PNG bytes: opaque RGB at zlib level 1, about twice as fast as the
    default RGBA at level 6 and within a few per cent of its size for line art."""
    buf = io.BytesIO()
    rgba = Image.frombuffer("RGBA", canvas.get_width_height(), canvas.buffer_rgba())
    rgba.convert("RGB").save(buf, "png", compress_level=1)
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
        for a in overlay:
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
            for a in self._overlay:
                self.fig.draw_artist(a)
        else:
            self._draw_all()
        for a in tracked:  # an empty text or hidden artist is never drawn, so never un-staled
            a.stale = False
