"""The machinery every interactive figure shares: model, view, controls.

A figure subclasses :class:`InteractiveFigure` and supplies

* ``model(**params)`` -> a frame (a dict of arrays and strings), computed by a pure function in
  :mod:`trajgen.widgets.models` (no matplotlib, no ipywidgets there);
* ``build(frame)`` -> creates the matplotlib figure and its artists once;
* ``update(frame)`` -> moves those artists (``set_data``, ``set_text``...), never re-creating them;
* ``make_controls()`` -> a dict of ipywidgets, observed on ``"value"``.

The rendered figure is a PNG in an ``ipywidgets.Image``. Slider bursts are coalesced by
:class:`Throttle`, so a drag draws the newest state instead of queueing one draw per event, and
each draw redraws only the artists that moved (:class:`~trajgen.widgets.blit.Blitter`).
With ``TRAJGEN_STATIC=1`` (set by ``make book``) a figure displays as plain HTML: its default
state as an image plus a precomputed, scrubbable animation of its main control, since the
static site has no kernel to answer a slider.
"""

from __future__ import annotations

import asyncio
import base64
import html
import io
import os
import textwrap
import time
from collections.abc import Callable, Sequence

import ipywidgets as W
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .blit import Blitter, encode_png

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


def new_figure(width: float, height: float, **kwargs) -> Figure:
    """A matplotlib figure outside pyplot, so nothing is displayed twice or kept alive."""
    fig = Figure(figsize=(width, height), dpi=DPI, layout="constrained", **kwargs)
    FigureCanvasAgg(fig)
    return fig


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

    def __init__(self, **params):
        self.controls: dict[str, W.ValueWidget] = self.make_controls()
        for name, value in params.items():
            if name not in self.controls:
                raise TypeError(
                    f"unknown control `{name}`; this figure has {sorted(self.controls)}"
                )
            self.controls[name].value = value
        self.frame = self.model(**self.params)
        self.fig = new_figure(*self.size)
        self.build(self.frame)
        # flex-start: the VBox would otherwise stretch the PNG past its pixel width (blurry)
        self.image = W.Image(
            format="png", layout=W.Layout(max_width="100%", height="auto", align_self="flex-start")
        )
        self.readout = W.HTML()
        self.blitter = Blitter(self.fig)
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

    # -- shared behaviour ---------------------------------------------------------------------
    @property
    def params(self) -> dict:
        return {name: w.value for name, w in self.controls.items()}

    def _on_change(self, _change) -> None:
        self.throttle.request()

    def redraw(self) -> None:
        """Recompute the frame from the controls, move the artists, render what moved."""
        self.frame = self.model(**self.params)
        self.update(self.frame)
        self.image.value = self.blitter.render()
        self.readout.value = self.readout_html(self.frame)

    def set(self, **values) -> None:
        """Set several controls at once (what a person does with the mouse, in code)."""
        for name, value in values.items():
            self.controls[name].value = value

    @property
    def widget(self) -> W.Widget:
        controls = W.HBox(list(self.controls.values()), layout=W.Layout(flex_flow="row wrap"))
        return W.VBox([controls, self.image, self.readout])

    def static_values(self) -> Sequence:
        """Values of :attr:`main_control` for the static animation (override for non-sliders)."""
        w = self.controls[self.main_control]
        lo, hi = w.min, w.max
        n = self.static_frames
        return [lo + (hi - lo) * i / (n - 1) for i in range(n)]

    def static_html(self) -> str:
        """Default state as an image plus a scrubbable animation of the main control."""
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
