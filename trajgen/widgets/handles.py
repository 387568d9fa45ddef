"""Direct manipulation: handles dragged on an ipympl canvas, one state with the sliders.

A :class:`Handle` is a point of a figure that the mouse can move: a dot with a visible,
translucent hit area, placed from the figure's control values and turning a pointer position
(data coordinates of its axes) back into control values. :class:`DragController` listens to the
canvas' press, motion and release events and

* hit-tests the handles in screen pixels (the nearest hit area under the pointer wins) and shows
  a hand cursor and a highlight over one;
* while dragging, moves the pointer's target by the pointer's own movement (the handle keeps
  its offset from the pointer), holds it inside the axes and the controls' ranges, refuses what
  the handle or the model rejects (it stays at the last accepted place and the readout says why)
  and sets the controls in one batch, so that sliders and handle are the same state and the
  figure redraws through its throttle, as for a slider;
* passes presses away from every handle, and moves without a button, to the figure
  (:meth:`~trajgen.widgets.base.InteractiveFigure.free_press` and friends): most figures ignore
  them, the flatness explorer draws and hovers with them.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from matplotlib.backend_bases import MouseButton
from matplotlib.backend_tools import Cursors

#: Radius of a handle's hit area [points]; also the size of the translucent disk that shows it.
HIT_RADIUS = 11.0
#: Radius of the solid dot at the handle's centre [points].
DOT_RADIUS = 4.0
#: Opacity of the hit area, idle and under the pointer.
HIT_ALPHA, HOVER_ALPHA = 0.22, 0.5
#: Bisection steps when a drag runs into a configuration the model rejects.
BISECT_STEPS = 12


class Refused(ValueError):
    """A handle cannot be placed where the pointer is; the message says why."""


def _sentence(text: str) -> str:
    return f"{text[0].upper()}{text[1:]}." if text else ""


@dataclass(eq=False)
class Handle:
    """One draggable point of a figure.

    Parameters
    ----------
    name : str
        Identifier (also used by the tests), e.g. ``"start"``, ``"start_heading"``.
    label : str
        What a reader calls it, for the readout ("the start", "the start heading dot").
    ax : matplotlib.axes.Axes
        The axes the handle lives in; its data coordinates are what ``place`` returns.
    place : callable
        ``place(params) -> (x, y)``: where the handle sits for the figure's control values.
    drag : callable
        ``drag(x, y, params) -> dict``: the control values that put the handle at data point
        ``(x, y)``; raises :class:`Refused` when no value does.
    color : str
        Colour of the dot and its hit area.
    shown : callable, optional
        ``shown(params) -> bool``; a hidden handle cannot be grabbed (the via point when off).
    """

    name: str
    label: str
    ax: object
    place: Callable[[dict], tuple[float, float]]
    drag: Callable[[float, float, dict], dict]
    color: str
    shown: Callable[[dict], bool] = lambda params: True
    artists: tuple = field(default=(), repr=False)

    def attach(self) -> None:
        """Create the hit area and the dot in the handle's axes, above everything else there."""
        self.area = self.ax.plot(
            [],
            [],
            "o",
            ms=2 * HIT_RADIUS,
            color=self.color,
            alpha=HIT_ALPHA,
            mec="none",
            zorder=8,
        )[0]
        self.dot = self.ax.plot(
            [], [], "o", ms=2 * DOT_RADIUS, color=self.color, mec="black", mew=1, zorder=9
        )[0]
        self.artists = (self.area, self.dot)

    def radius_px(self) -> float:
        """The hit radius in the canvas' pixels (points scale with the figure's dpi)."""
        return HIT_RADIUS * self.ax.figure.dpi / 72.0

    def pixel(self, params: dict) -> np.ndarray:
        """Where the handle is on the canvas [px, from the bottom left], for ``params``."""
        return self.ax.transData.transform(self.place(params))

    def sync(self, params: dict, hovered: bool) -> None:
        """Move and show (or hide) the artists as ``params`` say."""
        visible = self.shown(params)
        x, y = self.place(params)
        for a in self.artists:
            a.set_data([x], [y])
            a.set_visible(visible)
        self.area.set_alpha(HOVER_ALPHA if hovered else HIT_ALPHA)


def clamp_to_box(px: float, py: float, bbox) -> tuple[float, float, bool]:
    """``(px, py)`` held inside ``bbox`` (display pixels); also whether it had to be."""
    x = min(max(px, bbox.x0), bbox.x1)
    y = min(max(py, bbox.y0), bbox.y1)
    return x, y, (x, y) != (px, py)


def heading_deg(x: float, y: float, cx: float, cy: float, min_distance: float) -> float:
    """Heading [deg] from ``(cx, cy)`` towards ``(x, y)``; :class:`Refused` too close to it.

    At the centre itself the direction is atan2(0, 0): undefined, so the heading is kept.
    """
    dx, dy = x - cx, y - cy
    if math.hypot(dx, dy) < min_distance:
        raise Refused("the heading is undefined at the robot's centre; move the dot further out")
    return math.degrees(math.atan2(dy, dx))


class DragController:
    """Turns a figure's canvas events into control values (see the module docstring).

    Attributes
    ----------
    handles : list of Handle
    active : Handle or None
        The handle being dragged.
    hovered : Handle or None
        The handle under the pointer (highlighted, hand cursor).
    gesture : bool
        True while a press away from every handle is being followed (the figure asked for it).
    """

    def __init__(self, figure, handles: list[Handle]):
        self.figure = figure
        self.handles = handles
        for h in handles:
            h.attach()
        self.active: Handle | None = None
        self.hovered: Handle | None = None
        self.gesture = False
        self._grab = None  # (pointer px at the press, handle px at the press)
        self._accepted = None  # last accepted target of the drag [px]
        self._refusing = True  # whether the model's refusals stop this drag
        self._cursor = Cursors.POINTER
        canvas = figure.fig.canvas
        self._cids = [
            canvas.mpl_connect("button_press_event", self.on_press),
            canvas.mpl_connect("motion_notify_event", self.on_motion),
            canvas.mpl_connect("button_release_event", self.on_release),
            canvas.mpl_connect("figure_leave_event", self.on_leave),
        ]

    # -- queries ----------------------------------------------------------------------------
    def hit(self, px: float, py: float) -> Handle | None:
        """The handle whose hit area holds the pixel ``(px, py)``, nearest first; or None."""
        params = self.figure.params
        best, best_d = None, math.inf
        for h in self.handles:
            if not h.shown(params):
                continue
            d = math.dist((px, py), h.pixel(params))
            if d <= h.radius_px() and d < best_d:
                best, best_d = h, d
        return best

    def sync(self) -> None:
        """Place every handle's artists from the figure's current control values."""
        params = self.figure.params
        for h in self.handles:
            h.sync(params, hovered=h is (self.active or self.hovered))

    # -- events -----------------------------------------------------------------------------
    def on_press(self, event) -> None:
        # a double click comes as one more press, with no release after it
        if event.button != MouseButton.LEFT or event.dblclick or self.active is not None:
            return
        handle = self.hit(event.x, event.y)
        self.figure.drag_note = ""
        if handle is None:
            self.gesture = bool(self.figure.free_press(event))
            return
        self.active = handle
        # a drag may not lead into a state the model refuses, unless it starts in one
        self._refusing = not self.figure.rejection(self.figure.params)
        start = handle.pixel(self.figure.params)
        self._grab = (np.array([event.x, event.y]), start)
        self._accepted = start
        self.figure.dragging = True
        self._set_cursor(Cursors.MOVE)
        self.figure.throttle.request()  # the highlight

    def on_motion(self, event) -> None:
        if self.active is not None or self.gesture:
            # ipympl sends the held buttons with every move: none held means the button came
            # up off the canvas, where no release reaches us; the drag ends where it was
            if MouseButton.LEFT not in event.buttons:
                self._finish(event, moved=False)
            elif self.active is not None:
                self.move_to(event.x, event.y)
            else:
                self.figure.free_drag(event)
        else:
            self._hover(event)

    def on_release(self, event) -> None:
        if event.button == MouseButton.LEFT:
            self._finish(event)

    def _finish(self, event, moved: bool = True) -> None:
        """The button came up: end the drag (at ``event``, if ``moved``) or the gesture."""
        if self.active is not None:
            if moved:
                self.move_to(event.x, event.y)
            self.active = None
            self.figure.dragging = False
            self.figure.release_sliders()
            self._hover(event)
            self.figure.throttle.request()  # refit what a drag held still
        elif self.gesture:
            self.gesture = False
            self.figure.free_release(event)

    def on_leave(self, event) -> None:
        if self.active is not None or self.gesture:
            return  # the button may come up back on the canvas
        self.figure.release_sliders()  # a hover may have set them
        if self.hovered is not None:
            self.hovered = None
            self._set_cursor(Cursors.POINTER)
            self.figure.throttle.request()

    # -- dragging ---------------------------------------------------------------------------
    def move_to(self, px: float, py: float) -> None:
        """Drag the active handle as the pointer moved to ``(px, py)`` [canvas px]."""
        h = self.active
        pointer0, handle0 = self._grab
        tx, ty = handle0 + (np.array([px, py]) - pointer0)
        tx, ty, clipped = clamp_to_box(tx, ty, h.ax.bbox)
        notes = [f"{h.label} stops at the edge of the plot"] if clipped else []
        target = np.array([tx, ty])
        try:
            values, held = self._values_at(h, target)
        except Refused as why:
            self._show({}, _sentence(f"{h.label}: {why}"))
            return
        notes += held
        candidate = {**self.figure.params, **values}
        reason = self._refusing and self.figure.rejection(candidate)
        if reason:
            values = self._last_accepted_values(h, target) or {}
            notes.append(reason)
        else:
            self._accepted = target
        self._show(values, _sentence("; ".join(notes)))

    def _show(self, values: dict, note: str) -> None:
        """Set the controls in one batch and redraw once, if anything (or the note) changed."""
        changed = self.figure.apply(values, pointer=True)
        if changed or note != self.figure.drag_note:
            self.figure.drag_note = note
            self.figure.throttle.request()

    def _values_at(self, h: Handle, target) -> tuple[dict, list[str]]:
        """Control values that put ``h`` at pixel ``target``, held to the controls' ranges."""
        x, y = h.ax.transData.inverted().transform(target)
        values = h.drag(float(x), float(y), self.figure.params)
        held = []
        for name, v in values.items():
            w = self.figure.controls[name]
            lo, hi = getattr(w, "min", None), getattr(w, "max", None)
            if lo is not None and not lo <= v <= hi:
                values[name] = min(max(v, lo), hi)
                held.append(
                    f"{w.description} is held at {values[name]:g}, the end of its slider's range"
                )
        return values, held

    def _last_accepted_values(self, h: Handle, target) -> dict | None:
        """Bisect from the last accepted target towards ``target``: the values of the farthest
        point the model accepts (None if nothing but the last accepted point is)."""
        good, bad, best = np.asarray(self._accepted, float), np.asarray(target, float), None
        for _ in range(BISECT_STEPS):
            mid = (good + bad) / 2
            try:
                values, _ = self._values_at(h, mid)
            except Refused:
                bad = mid
                continue
            if self.figure.rejection({**self.figure.params, **values}):
                bad = mid
            else:
                good, best = mid, values
        if best is not None:
            self._accepted = good
        return best

    # -- hover ------------------------------------------------------------------------------
    def _hover(self, event) -> None:
        handle = self.hit(event.x, event.y)
        if handle is not self.hovered:
            self.hovered = handle
            self.figure.throttle.request()
        if handle is None:
            self._set_cursor(self.figure.free_hover(event) or Cursors.POINTER)
        else:
            self._set_cursor(Cursors.HAND)

    def _set_cursor(self, cursor) -> None:
        if cursor == self._cursor:
            return
        self._cursor = cursor
        canvas = self.figure.fig.canvas
        canvas.set_cursor(cursor)
        toolbar = getattr(canvas, "toolbar", None)
        if toolbar is not None:
            # matplotlib restores the toolbar's last cursor after a slow draw; keep it ours
            toolbar._last_cursor = cursor


def pose_handles(ax, prefix: str, label: str, color: str, arrow: float) -> list[Handle]:
    """A position handle and a heading dot for the pose controls ``{prefix}_x``,
    ``{prefix}_y`` [m] and ``{prefix}_theta`` [deg] (as :func:`~trajgen.widgets.base.
    pose_controls` makes them).

    The heading dot sits ``arrow`` metres from the position along the heading; dragging it
    points the heading at the pointer. Dragging the position carries the dot along.
    """
    x, y, th = f"{prefix}_x", f"{prefix}_y", f"{prefix}_theta"

    def tip(p):
        rad = math.radians(p[th])
        return p[x] + arrow * math.cos(rad), p[y] + arrow * math.sin(rad)

    return [
        Handle(
            name=prefix,
            label=f"the {label}",
            ax=ax,
            place=lambda p: (p[x], p[y]),
            drag=lambda px, py, p: {x: px, y: py},
            color=color,
        ),
        Handle(
            name=f"{prefix}_heading",
            label=f"the {label} heading dot",
            ax=ax,
            place=tip,
            drag=lambda px, py, p: {th: heading_deg(px, py, p[x], p[y], 0.1 * arrow)},
            color=color,
        ),
    ]
