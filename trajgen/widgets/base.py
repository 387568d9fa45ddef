"""The machinery every interactive figure shares: model, view, controls.

A figure subclasses :class:`InteractiveFigure` and supplies

* ``model(**params)`` -> a frame (a dict of arrays and strings), computed by a pure function in
  :mod:`trajgen.widgets.models` (no matplotlib, no ipywidgets there);
* ``build(frame)`` -> creates the matplotlib figure and its artists once;
* ``update(frame)`` -> moves those artists (``set_data``, ``set_text``...), never re-creating them;
* ``make_controls()`` -> a dict of ipywidgets, observed on ``"value"``.

The rendered figure is a PNG in an ``ipywidgets.Image``. A figure that can be handled directly
(``make_handles()``, or the free gestures of :mod:`~trajgen.widgets.handles`) draws instead on
an ipympl canvas when the kernel has ipympl and a front end that shows it (JupyterLab): the
figure switches the canvas itself, no ``%matplotlib widget`` needed, and its handles and
sliders are one state. Elsewhere it keeps the slider form, with a line saying that dragging
needs JupyterLab. Bursts of slider or mouse events are coalesced by :class:`Throttle`, so a drag
draws the newest state instead of queueing one draw per event, and each draw redraws only the
artists that moved (:class:`~trajgen.widgets.blit.Blitter`).
With ``TRAJGEN_STATIC=1`` (set by ``make book``) a figure displays as plain HTML: a precomputed,
scrubbable animation of its main control that opens on its default state, since the static site
has no kernel to answer a slider.
"""

from __future__ import annotations

import asyncio
import base64
import html
import io
import os
import sys
import textwrap
import time
import warnings
from collections.abc import Callable, Sequence

import ipywidgets as W
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .blit import Blitter, encode_png
from .handles import DragController

#: Colour-blind-safe palette (Okabe-Ito) used by every figure.
COLORS = {
    "orange": "#E69F00",
    "sky": "#56B4E9",
    "green": "#009E73",
    "yellow": "#F0E442",
    "blue": "#0072B2",
    "vermillion": "#D55E00",
    "purple": "#CC79A7",
    "black": "#000000",
    "grey": "#999999",
}

#: Darker shades of two palette colours for text on white (contrast >= 4.5:1, WCAG AA).
TEXT_COLORS = {"green": "#00785A", "vermillion": "#B34700"}

DPI = 80


def slider(
    description: str, value: float, lo: float, hi: float, step: float = 0.1, fmt: str = ".2f"
) -> W.FloatSlider:
    """The course's float slider: live updates while dragging, readable label."""
    return W.FloatSlider(
        value=value,
        min=lo,
        max=hi,
        step=step,
        description=description,
        continuous_update=True,
        readout_format=fmt,
        style={"description_width": "initial"},
    )


def log_slider(
    description: str, value: float, lo_exp: float, hi_exp: float, step: float = 0.05
) -> W.FloatLogSlider:
    """A slider over ``10**lo_exp .. 10**hi_exp`` for weights that matter by orders of magnitude.

    As in ipywidgets, ``min``/``max``/``step`` are exponents; ``value`` is the number itself.
    """
    return W.FloatLogSlider(
        value=value,
        base=10,
        min=lo_exp,
        max=hi_exp,
        step=step,
        description=description,
        continuous_update=True,
        readout_format=".3g",
        style={"description_width": "initial"},
    )


def pose_controls(
    prefix: str, label: str, x: float, y: float, theta_deg: float, lim: float = 6.0
) -> dict[str, W.FloatSlider]:
    """Sliders ``{prefix}_x``, ``{prefix}_y`` [m] and ``{prefix}_theta`` [deg] for one pose.

    Headings are shown in degrees (easier to set by hand); models convert to radians.
    """
    return {
        f"{prefix}_x": slider(f"{label} x", x, -lim, lim),
        f"{prefix}_y": slider(f"{label} y", y, -lim, lim),
        f"{prefix}_theta": slider(f"{label} θ [°]", theta_deg, -180, 180, 5, ".0f"),
    }


def static_mode() -> bool:
    """True while building the static book: figures render as HTML without controls."""
    return os.environ.get("TRAJGEN_STATIC", "") not in ("", "0")


#: Shown under a figure with handles where they cannot work.
NO_DRAG_NOTE = (
    "<i>Dragging on this figure needs JupyterLab with ipympl (the <code>lab</code> extras); "
    "here the sliders set the same values.</i>"
)
#: Milliseconds between two mouse moves the canvas sends (ipympl's default is 33).
MOUSE_INTERVAL_MS = 16


def drag_available() -> bool:
    """Whether figures here can take the mouse: an IPython kernel with ipympl importable,
    outside the static build and outside a plain Colab (which shows no third-party widgets)."""
    if static_mode() or "google.colab" in sys.modules:
        return False
    try:
        import ipympl.backend_nbagg  # noqa: F401
        from IPython import get_ipython
    except ImportError:
        return False
    shell = get_ipython()
    return shell is not None and getattr(shell, "kernel", None) is not None


def new_figure(width: float, height: float, live: bool = False, **kwargs) -> Figure:
    """A matplotlib figure outside pyplot, so nothing is displayed twice or kept alive.

    With ``live`` its canvas is an ipympl widget that takes mouse events; otherwise Agg.
    """
    fig = Figure(figsize=(width, height), dpi=DPI, layout="constrained", **kwargs)
    if live:
        _ipympl_canvas(fig)
    else:
        FigureCanvasAgg(fig)
    return fig


def _ipympl_canvas(fig: Figure):
    """An ipympl canvas for ``fig``, without pyplot: a plain picture that takes the mouse.

    No header, footer or toolbar, and the toolbar's pan/zoom and matplotlib's keyboard
    shortcuts are disconnected: a drag on the figure moves its handles, never its axes.
    """
    from ipympl.backend_nbagg import Canvas, FigureManager

    canvas = Canvas(fig)
    with warnings.catch_warnings():  # ipympl's toolbar passes traitlets an argument it drops
        warnings.filterwarnings("ignore", "Passing unrecognized arguments", DeprecationWarning)
        manager = FigureManager(canvas, 0)  # not registered with pyplot
    toolbar = manager.toolbar
    for cid in (manager.key_press_handler_id, toolbar._id_press, toolbar._id_release):
        canvas.mpl_disconnect(cid)
    canvas.mpl_disconnect(toolbar._id_drag)  # also saves a message per mouse move
    canvas.header_visible = canvas.footer_visible = canvas.resizable = False
    canvas.toolbar_visible = False
    canvas.pan_zoom_throttle = MOUSE_INTERVAL_MS
    # ipympl keeps a copy of every frame in the widget state until the page says it is there,
    # and only its own display path gives it the data-URL prefix: inside a VBox the page would
    # get an image it cannot load. The page asks for a full frame when it shows the canvas.
    canvas.syncing_data_url = False
    return canvas


def add_message(fig: Figure):
    """A centred, boxed text artist for "this combination cannot be drawn" messages."""
    return fig.text(
        0.5,
        0.5,
        "",
        ha="center",
        va="center",
        fontsize=12,
        visible=False,
        zorder=10,
        color=COLORS["vermillion"],
        bbox={"facecolor": "white", "edgecolor": COLORS["vermillion"], "boxstyle": "round"},
    )


def show_message(artist, text: str) -> bool:
    """Show ``text`` (wrapped) in ``artist``, or hide it when empty; returns whether shown."""
    artist.set_text(textwrap.fill(text, 60))
    artist.set_visible(bool(text))
    return bool(text)


def render_png(fig: Figure, dpi: int | None = None) -> bytes:
    """The whole figure drawn afresh, as PNG bytes, at its own dpi unless ``dpi`` says otherwise.

    At the figure's dpi it draws the canvas and encodes its pixel buffer directly: a third
    cheaper than ``savefig``, which re-does the figure's set-up on every call. (A live figure
    redraws through its :class:`~trajgen.widgets.blit.Blitter` instead.)
    """
    if dpi is not None and dpi != fig.dpi:
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=dpi)
        return buf.getvalue()
    fig.canvas.draw()
    return encode_png(fig.canvas)


class Throttle:
    """Coalesce draw requests so that a burst of slider events draws the newest state promptly.

    Inside a running event loop (the kernel) a request arriving less than ``gap`` seconds after
    the previous draw *finished* schedules one trailing draw; requests before it fires are
    absorbed, since the draw reads the newest control values. The gap after each draw lets the
    kernel drain the queued events, so draws never pile up (at most one per draw time), and the
    final value is on screen within one draw time plus ``gap`` of the last event. Outside a
    loop (plain scripts, tests) it draws at once.
    """

    def __init__(self, draw: Callable[[], None], gap: float = 0.01):
        self._draw = draw
        self.gap = gap
        self._last = -float("inf")
        self._pending = None
        self.draws = 0

    def request(self) -> None:
        try:
            loop = asyncio.get_running_loop()
        except RuntimeError:
            self._run()
            return
        if self._pending is not None:
            return
        wait = self._last + self.gap - time.perf_counter()
        if wait <= 0:
            self._run()
        else:
            self._pending = loop.call_later(wait, self._run)

    def _run(self) -> None:
        self._pending = None
        self._draw()
        self.draws += 1
        self._last = time.perf_counter()


class InteractiveFigure:
    """Base class of the lesson's interactive figures (see the module docstring)."""

    #: Name of the control that the static site animates.
    main_control: str = ""
    #: Alt text for the static image: what the figure shows.
    alt: str = ""
    #: Figure size in inches.
    size: tuple[float, float] = (9.0, 3.5)
    #: Number of frames in the static animation.
    static_frames: int = 24

    #: Whether presses away from every handle and moves without a button mean something here
    #: (see :meth:`free_press`); a figure with handles or free gestures can be handled directly.
    free_gestures: bool = False

    def __init__(self, draggable: bool | None = None, **params):
        """Build the figure; ``params`` set initial control values.

        ``draggable``: draw on an ipympl canvas that takes the mouse (True), as a PNG with
        sliders only (False), or the first where it works (None: see :func:`drag_available`).
        Only figures with handles or free gestures (:meth:`handled_directly`) use the canvas.
        """
        self.controls: dict[str, W.ValueWidget] = self.make_controls()
        for name, value in params.items():
            if name not in self.controls:
                raise TypeError(
                    f"unknown control `{name}`; this figure has {sorted(self.controls)}"
                )
            self.controls[name].value = value
        self.frame = self.model(**self.params)
        self.dragging = False  # a handle is being dragged: views hold still under the hand
        self.drag_note = ""  # why the last drag stopped short, for the readout
        self._batch = False
        self._quiet: set[str] = set()  # sliders apply(pointer=True) stopped from sending
        self.direct = self.handled_directly()
        live = self.direct and (drag_available() if draggable is None else draggable)
        self.live = live
        self.fig = new_figure(*self.size, live=live)
        self.build(self.frame)
        handles = self.make_handles() if live else []
        self.drag = DragController(self, handles) if live else None
        if live:
            self.image = None
            self.picture = self.fig.canvas
        else:
            # flex-start: the VBox would otherwise stretch the PNG past its pixel width (blurry)
            self.image = self.picture = W.Image(
                format="png",
                layout=W.Layout(max_width="100%", height="auto", align_self="flex-start"),
            )
        self.readout = W.HTML()
        self.note = W.HTML(NO_DRAG_NOTE if self.direct and not live else "")
        self.blitter = Blitter(self.fig)
        if self.drag is not None:
            self.blitter.expect_moving(a for h in handles for a in h.artists)
        self.throttle = Throttle(self.redraw)
        self.redraw()
        # The layout solver dominates a draw; solve it once for the first frame, then keep it.
        self.fig.set_layout_engine("none")
        for w in self.controls.values():
            w.observe(self._on_change, names="value")

    # -- to be supplied by each figure -------------------------------------------------------
    def make_controls(self) -> dict[str, W.ValueWidget]:
        raise NotImplementedError

    def model(self, **params) -> dict:
        raise NotImplementedError

    def build(self, frame: dict) -> None:
        raise NotImplementedError

    def update(self, frame: dict) -> None:
        raise NotImplementedError

    def readout_html(self, frame: dict) -> str:
        """Text under the figure (numbers students compare with the lesson)."""
        return html.escape(frame.get("message") or "")

    @classmethod
    def handled_directly(cls) -> bool:
        """Whether the figure has handles or free gestures (else it never needs the canvas)."""
        return cls.make_handles is not InteractiveFigure.make_handles or cls.free_gestures

    def make_handles(self) -> list:
        """The figure's :class:`~trajgen.widgets.handles.Handle` s (none by default).

        Called after :meth:`build`; only a live canvas gets them (see :attr:`drag`).
        """
        return []

    def rejection(self, params: dict) -> str:
        """Why the model refuses ``params`` (a handle then stops short), or "" if it does not."""
        return ""

    # Presses away from every handle, and moves without a button (canvas events, pixels in
    # ``event.x``, ``event.y``); used where :attr:`free_gestures` is set.
    def free_press(self, event) -> bool:
        """A press away from every handle; return True to follow it (drag, then release)."""
        return False

    def free_drag(self, event) -> None:
        """The pointer moved while a press accepted by :meth:`free_press` is held."""

    def free_release(self, event) -> None:
        """The button of a press accepted by :meth:`free_press` was released."""

    def free_hover(self, event):
        """The pointer moved without a button, away from the handles; may return a cursor."""
        return None

    # -- shared behaviour ---------------------------------------------------------------------
    @property
    def params(self) -> dict:
        return {name: w.value for name, w in self.controls.items()}

    def _on_change(self, _change) -> None:
        if self._batch:  # apply() requests once for the whole batch
            return
        self.drag_note = ""  # a slider moved by hand: the last drag's note is stale
        self.throttle.request()

    def redraw(self) -> None:
        """Recompute the frame from the controls, move the artists, render what moved."""
        self.frame = self.model(**self.params)
        self.update(self.frame)
        if self.drag is not None:
            self.drag.sync()
            self.blitter.draw()
            self.fig.canvas.blit()  # ipympl sends the changed pixels to the page
        else:
            self.image.value = self.blitter.render()
        readout = self.readout_html(self.frame)
        if self.drag_note:
            readout += f"<br><b>{html.escape(self.drag_note)}</b>"
        self.readout.value = readout

    def apply(self, values: dict, pointer: bool = False) -> bool:
        """Set several controls without drawing (the caller requests one draw for all);
        returns whether any value changed.

        ``pointer``: the values come from the mouse (a handle, a hover). A slider that updates
        continuously rounds a value set from here to its step and sends that back, which
        would fight the pointer (a late rounded value undoes a newer one); so these sliders
        stop sending until :meth:`release_sliders`, and show the values as they are.
        """
        changed = False
        self._batch = True
        try:
            for name, value in values.items():
                w = self.controls[name]
                if pointer and getattr(w, "continuous_update", False):
                    w.continuous_update = False
                    self._quiet.add(name)
                before = w.value
                w.value = value
                changed |= w.value != before
        finally:
            self._batch = False
        return changed

    def release_sliders(self) -> None:
        """The pointer is done (button up, or off the figure): the sliders that
        :meth:`apply` quietened update continuously again."""
        for name in self._quiet:
            self.controls[name].continuous_update = True
        self._quiet.clear()

    def set(self, **values) -> None:
        """Set several controls at once and draw once (what a person does, in code)."""
        if self.apply(values):
            self.drag_note = ""
            self.throttle.request()

    @property
    def widget(self) -> W.Widget:
        controls = W.HBox(list(self.controls.values()), layout=W.Layout(flex_flow="row wrap"))
        return W.VBox([controls, *self.view_widgets()])

    def view_widgets(self) -> list[W.Widget]:
        """The picture, its readout and (in the slider form of a draggable figure) the note."""
        return [self.picture, self.readout] + ([self.note] if self.note.value else [])

    def static_values(self) -> Sequence:
        """Values of :attr:`main_control` for the static animation (override for non-sliders)."""
        w = self.controls[self.main_control]
        lo, hi = w.min, w.max
        n = self.static_frames
        return [lo + (hi - lo) * i / (n - 1) for i in range(n)]

    def static_label(self, value, frame: dict) -> str:
        """What the static animation's slider reads at ``value`` (``frame``: the model's)."""
        shown = f"{value:.3g}" if isinstance(value, float) else f"{value}"
        return f"{self.main_control} = {shown}"

    def static_html(self) -> str:
        """A scrubbable animation of the main control, opening on the default state."""
        from .static import static_figure_html

        return static_figure_html(self)

    def _repr_mimebundle_(self, include=None, exclude=None):
        if static_mode():
            return {"text/html": self.static_html(), "text/plain": repr(self)}
        return self.widget._repr_mimebundle_(include=include, exclude=exclude)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({', '.join(f'{k}={v!r}' for k, v in self.params.items())})"


def figure_classes() -> list[type[InteractiveFigure]]:
    """Every interactive figure class of :mod:`trajgen.widgets`, ordered by module."""
    import trajgen.widgets  # noqa: F401  (imports every figure module)

    seen, todo = [], list(InteractiveFigure.__subclasses__())
    while todo:
        cls = todo.pop(0)
        if cls not in seen:
            seen.append(cls)
            todo.extend(cls.__subclasses__())
    return sorted(seen, key=lambda c: c.__module__)


def png_data_url(png: bytes) -> str:
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")
