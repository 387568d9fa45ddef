"""Axis limits that hold still while a slider is dragged.

Refitting the limits to the data on every change makes the axes jitter under the hand and forces
a full redraw (every tick label moves). Instead the limits stay as they are while the data fit
inside them and fill a good part of them, and otherwise jump once to round numbers around the
data.
"""

from __future__ import annotations

import math

#: The data must span at least this share of held limits, or the view is refitted.
FILL = 0.5
#: On a refit, room added beyond the side the data grew past, so that a steady drag in one
#: direction refits every 25 % of growth, not on every change.
HEADROOM = 0.25
#: Quotients this close to a whole number (or to a half, for the nearest) count as on it: the
#: limits must not depend on which way another CPU rounds 3.4 / 0.2 or a centre of exactly 2.5.
SNAP = 1e-9


def _floor(v: float) -> int:
    return math.floor(v + SNAP)


def _ceil(v: float) -> int:
    return math.ceil(v - SNAP)


def _nearest(v: float) -> int:
    """The nearest whole number, a half (within rounding) going up."""
    return math.floor(v + 0.5 + SNAP)


def _round_step(span: float) -> float:
    """The smallest of 1, 2, 2.5, 5 times a power of ten that is at least ``span``."""
    e = 10.0 ** math.floor(math.log10(span))
    return next(m * e for m in (1, 2, 2.5, 5, 10) if m * e >= span * (1 - 1e-12))


def _box_held(ax, lo, hi, fill: float) -> bool:
    """Whether the view of ``ax`` holds the box ``lo``..``hi`` and the box fills at least
    ``fill`` of it in one direction (the direction an equal aspect does not widen)."""
    (x0, x1), (y0, y1) = sorted(ax.get_xlim()), sorted(ax.get_ylim())
    inside = x0 <= lo[0] and hi[0] <= x1 and y0 <= lo[1] and hi[1] <= y1
    return inside and max((hi[0] - lo[0]) / (x1 - x0), (hi[1] - lo[1]) / (y1 - y0)) >= fill


def hold_limits(current, lo: float, hi: float, fill: float = FILL) -> tuple[float, float]:
    """Limits for data spanning ``[lo, hi]``, given the ``current`` limits.

    The current limits are kept while they contain ``[lo, hi]`` and the data span at least
    ``fill`` of them. Otherwise ``[lo, hi]`` is widened by :data:`HEADROOM` on the side the
    data grew past the current limits, or by half of it on each side if both (and not across
    zero), then outward to multiples of a round step (a tenth of the span, rounded up to 1, 2,
    2.5 or 5 times a power of ten). The data then fill at least 1 / (1.25 + 0.5) = 0.57 of the
    new limits, so a refit is never followed by another until the data change again.
    """
    lo, hi = float(lo), float(hi)
    if not hi > lo:
        lo, hi = lo - 0.5, hi + 0.5
    c0, c1 = sorted(float(c) for c in current)
    if c0 <= lo and hi <= c1 and hi - lo >= fill * (c1 - c0):
        return c0, c1
    room = HEADROOM * (hi - lo)
    # room on the side the data grew past (a drag), half on each if past both (a symmetric
    # turn-rate axis), and never across zero: a speed that is never negative gets no negative
    # axis
    grew_hi, grew_lo = hi > c1, lo < c0
    if grew_hi and grew_lo:
        room /= 2
    if grew_hi:
        hi = min(hi + room, 0.0) if hi <= 0 else hi + room
    if grew_lo:
        lo = max(lo - room, 0.0) if lo >= 0 else lo - room
    step = _round_step((hi - lo) / 10)
    # min/max: a multiple of the step may round to just inside the data (17 * 0.2 > 3.4)
    return min(_floor(lo / step) * step, lo), max(_ceil(hi / step) * step, hi)


def hold_view(ax, x=None, y=None) -> None:
    """Apply :func:`hold_limits` to ``ax``: ``x`` and ``y`` are the data's (lo, hi), if given.

    An equal-aspect axes that adjusts its data limits keeps autoscaling (fixing both limits
    would fight the aspect): it is held while the data lie inside and fill one direction well,
    and otherwise autoscaled to the data it holds.
    """
    if ax.get_aspect() != "auto" and ax.get_adjustable() == "datalim":
        if not _box_held(ax, (x[0], y[0]), (x[1], y[1]), FILL):
            ax.autoscale_view()
        return
    if x is not None:
        ax.set_xlim(*hold_limits(ax.get_xlim(), *x))
    if y is not None:
        ax.set_ylim(*hold_limits(ax.get_ylim(), *y))


def hold_square(ax, lo, hi, fill: float = FILL) -> None:
    """A square view of ``ax`` holding the box ``lo = (x0, y0)`` .. ``hi = (x1, y1)``.

    Kept while the box lies inside and its larger side spans at least ``fill`` of the view;
    otherwise centred on the box with a half-width rounded up to a round step.
    """
    if _box_held(ax, lo, hi, fill):
        return
    need = max(hi[0] - lo[0], hi[1] - lo[1]) / 2
    step = _round_step(need / 5)
    half = max(_ceil(need / step) * step, need)
    cx = _nearest((lo[0] + hi[0]) / 2 / step) * step
    cy = _nearest((lo[1] + hi[1]) / 2 / step) * step
    half += max(abs(cx - (lo[0] + hi[0]) / 2), abs(cy - (lo[1] + hi[1]) / 2))
    ax.set_xlim(cx - half, cx + half)
    ax.set_ylim(cy - half, cy + half)
