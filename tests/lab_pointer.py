"""Dragging, drawing and hovering on the chapters' figures in a real JupyterLab, for the
chapter tests of ``test_lab_e2e.py``: they run these on the notebook they have just run and
worked, so each chapter is opened once.

A figure is an ipympl canvas. Playwright's mouse works it: button down on a handle, a dozen
moves, button up. For every handle:

* the model's values change by what the drag implies in data coordinates (within a few
  pixels), computed here from the axes' box and limits, independently of the figure's code;
* the canvas' pixels change;
* the linked slider's readout and knob follow.

A drag that starts away from every handle changes nothing. In chapter 4 a drawn stroke becomes
the curve, and a hover near it moves the read-out point. The kernel is asked for the figure's
state through the notebook's kernel connection (outside any cell); the figure is the cell's
result, ``Out[n]``. Each check returns what went wrong (empty when all is right).
"""

from __future__ import annotations

import json
import math
import re

from handle_meaning import HANDLES, MEANING
from lab_helpers import NotebookPage, wait_widgets_rendered

#: How far the checks let the model miss the drag [px]: rounding of pointer positions.
TOLERANCE_PX = 3.0
#: The pointer's travel in a drag [CSS px]; tried in turn until the target is inside the
#: controls' ranges and the axes.
MOVES = [(36, -24), (-36, 24), (36, 24), (-36, -24), (24, 0), (-24, 0)]
#: Moves in a drag after the press (the brief: down, a dozen moves, up).
STEPS = 12

#: The chapters whose figure has handles: the figure's factory and the controls to set first.
HANDLE_FIGURES = {
    "chapters/01_path_vs_trajectory.ipynb": ("boundary_conditions", {}),
    "chapters/03_nonholonomic.ipynb": ("nonholonomic", {}),
    "chapters/06_time_scaling.ipynb": ("time_scaling", {}),
    "chapters/08_interactive_planner.ipynb": ("interactive_planner", {"via": True}),
}
#: The chapter whose figure is drawn on with the pointer.
STROKE_FIGURE = ("chapters/04_flatness.ipynb", "flatness_explorer")

# Printed by the kernel: the figure's controls and, per handle shown, where its dot is drawn
# and its axes' box [px from the bottom left] and limits.
PROBE = """
import json as _json
_f = Out[{n}]
print(_json.dumps({{
    "canvas": type(_f.fig.canvas).__name__,
    "size": [float(v) for v in _f.fig.bbox.size],
    "params": _f.params,
    "controls": {{k: [w.description, getattr(w, "readout_format", ""),
                     getattr(w, "min", None), getattr(w, "max", None), getattr(w, "step", None)]
                 for k, w in _f.controls.items()}},
    "handles": {{h.name: {{"dot": [float(v) for v in h.dot.get_xydata()[0]],
                          "axes": list(_f.fig.axes).index(h.ax)}}
                for h in (_f.drag.handles if _f.drag else []) if h.dot.get_visible()}},
    "axes": [[list(map(float, a.bbox.bounds)), list(map(float, a.get_xlim())),
              list(map(float, a.get_ylim()))] for a in _f.fig.axes],
    "curve": [[float(v) for v in xy] for xy in getattr(_f, "frame", {{}}).get("path", [])],
    "times": [float(v) for v in getattr(_f, "frame", {{}}).get("series", {{}}).get("t", [])],
}}))
"""


class Axes:
    """An axes' linear map between data coordinates and canvas pixels (from the bottom left)."""

    def __init__(self, bounds, xlim, ylim):
        (self.x0, self.y0, self.w, self.h), self.xlim, self.ylim = bounds, xlim, ylim

    def to_px(self, x, y):
        (a, b), (c, d) = self.xlim, self.ylim
        return self.x0 + (x - a) / (b - a) * self.w, self.y0 + (y - c) / (d - c) * self.h

    def to_data(self, px, py):
        (a, b), (c, d) = self.xlim, self.ylim
        return a + (px - self.x0) / self.w * (b - a), c + (py - self.y0) / self.h * (d - c)

    def data_per_px(self):
        return abs(self.xlim[1] - self.xlim[0]) / self.w, abs(self.ylim[1] - self.ylim[0]) / self.h

    def holds(self, px, py, margin=2.0):
        return (
            self.x0 + margin <= px <= self.x0 + self.w - margin
            and self.y0 + margin <= py <= self.y0 + self.h - margin
        )


class Canvas:
    """Page coordinates of canvas pixels, for one probe of the figure."""

    def __init__(self, box, size):
        self.box, (self.w, self.h) = box, size

    def page(self, px, py):
        """Viewport CSS pixels of canvas pixel (px, py), counted from the bottom left."""
        b = self.box
        return b["x"] + px * b["width"] / self.w, b["y"] + (self.h - py) * b["height"] / self.h

    def css_to_px(self, dx, dy):
        """A pointer travel in CSS pixels as canvas pixels (y up)."""
        return dx * self.w / self.box["width"], -dy * self.h / self.box["height"]


class Figure:
    """The chapter's figure in the page and in the kernel."""

    def __init__(self, nb, factory: str):
        self.nb = nb
        cells = wait_widgets_rendered(nb)
        call = re.compile(rf"\b{factory}\(")
        cell = next(c for c in cells if c["type"] == "code" and call.search(c["source"]))
        self.count = cell["execution_count"]
        found = [f for f in nb.figures() if f["cell"] == cell["index"]]
        assert found, f"the cell calling {factory}() shows no figure"
        self.el = nb.figure(found[0]["id"])
        nb.focus = self.el
        nb.wait_rendered(self.el)

    def probe(self) -> dict:
        return json.loads(self.nb.kernel_eval(PROBE.format(n=self.count)))

    def settled(self) -> dict:
        return self.nb.settle(self.el)

    def canvas(self, state) -> Canvas:
        return Canvas(self.nb.canvas_box(self.el), state["size"])

    def run(self, code: str) -> None:
        self.nb.kernel_eval(f"_f = Out[{self.count}]\n{code}")


def _path(start, travel, steps=STEPS):
    (x, y), (dx, dy) = start, travel
    return [(x + dx * i / steps, y + dy * i / steps) for i in range(steps + 1)]


def _in_range(values, controls) -> bool:
    for name, v in values.items():
        _, _, lo, hi, _ = controls[name]
        if lo is not None and not lo <= v <= hi:
            return False
    return True


def _number(text: str) -> float:
    return float(text.replace("\u2212", "-"))  # d3-format writes a real minus sign


def _decimals(fmt: str) -> int:
    m = re.search(r"\.(\d+)", fmt or "")
    return int(m.group(1)) if m else 2


def check_handle_drag(fig: Figure, name: str) -> list[str]:
    """Drag handle ``name`` with the mouse; what went wrong (empty when all is right)."""
    problems = []
    before_view = fig.settled()
    s = fig.probe()
    if name not in s["handles"]:
        return [f"{name}: no such handle is drawn (drawn: {sorted(s['handles'])})"]
    h = s["handles"][name]
    ax = Axes(*s["axes"][h["axes"]])
    canvas = fig.canvas(s)
    px0 = ax.to_px(*h["dot"])
    for travel in MOVES:
        dpx, dpy = canvas.css_to_px(*travel)
        target_px = (px0[0] + dpx, px0[1] + dpy)
        target = ax.to_data(*target_px)
        want = MEANING[name](*target, s["params"])
        if ax.holds(*target_px) and _in_range(want, s["controls"]):
            break
    else:
        return [f"{name}: no drag of {MOVES} stays inside the axes and the sliders' ranges"]
    start_page = canvas.page(*px0)
    fig.nb.mouse_path(_path(start_page, travel))
    after_view = fig.settled()
    after = fig.probe()

    ex, ey = ax.data_per_px()
    for control, value in want.items():
        got = after["params"][control]
        if control.endswith("_theta"):
            end = control.removesuffix("_theta")
            reach = math.dist(
                ax.to_px(after["params"][f"{end}_x"], after["params"][f"{end}_y"]), target_px
            )
            tol = math.degrees(TOLERANCE_PX / max(reach, 1.0))
            off = (got - value + 180) % 360 - 180
        else:
            tol = TOLERANCE_PX * (ex if control.endswith(("x", "T")) else ey)
            off = got - value
        if abs(off) > tol:
            problems.append(
                f"{name}: {control} = {got:.4g} after the drag, the drag implies {value:.4g} "
                f"(off by {abs(off):.3g}, allowed {tol:.3g})"
            )
        label, fmt, _, _, step = after["controls"][control]
        reading = fig.nb.slider_reading(fig.el, label)
        if reading is None:
            problems.append(f"{name}: no slider labelled {label!r}")
            continue
        # the readout rounds to its format; the knob sits on the slider's step
        for what, unit in (("readout", 10.0 ** -_decimals(fmt)), ("knob", step)):
            shown = reading[what]
            if shown is None or abs(_number(shown) - got) > unit / 2 + 1e-9:
                problems.append(
                    f"{name}: the {label!r} slider's {what} shows {shown}, the model has {got:.4g}"
                )
    if after_view["pictures"] == before_view["pictures"]:
        problems.append(f"{name}: the canvas did not change")
    return problems


def _far_from_handles(s, ax: Axes, travel_px, min_px: float) -> tuple[float, float] | None:
    """A canvas pixel in ``ax`` from which a drag by ``travel_px`` keeps ``min_px`` away from
    every handle shown, or None."""
    dots = [Axes(*s["axes"][h["axes"]]).to_px(*h["dot"]) for h in s["handles"].values()]
    for fx in (0.15, 0.85, 0.5, 0.3, 0.7):
        for fy in (0.85, 0.15, 0.5, 0.3, 0.7):
            p = (ax.x0 + fx * ax.w, ax.y0 + fy * ax.h)
            path = _path(p, travel_px, 4)
            if all(ax.holds(*q) for q in path) and all(
                math.dist(q, d) >= min_px for q in path for d in dots
            ):
                return p
    return None


def check_press_away_changes_nothing(fig: Figure, axes_index: int) -> list[str]:
    """Press in axes ``axes_index`` away from every handle, drag, release: nothing changes.

    The pointer goes to the press point first (leaving a handle un-highlights it)."""
    s = fig.probe()
    ax = Axes(*s["axes"][axes_index])
    canvas = fig.canvas(s)
    travel = (30, 20)
    start = _far_from_handles(s, ax, canvas.css_to_px(*travel), min_px=40)
    if start is None:
        return ["no place away from the handles to press on"]
    fig.nb.mouse_path([canvas.page(*start)], press=False)
    before_view = fig.settled()
    fig.nb.mouse_path(_path(canvas.page(*start), travel))
    after_view = fig.settled()
    after = fig.probe()
    problems = []
    if after["params"] != s["params"]:
        changed = {k: (v, after["params"][k]) for k, v in s["params"].items()}
        changed = {k: v for k, v in changed.items() if v[0] != v[1]}
        problems.append(f"a drag away from every handle changed {changed}")
    if after_view != before_view:
        problems.append("a drag away from every handle changed the picture or the readout")
    return problems


def shown_figure(nb: NotebookPage, factory: str) -> tuple[Figure | None, list[str]]:
    """The figure the chapter's ``factory()`` cell shows, once it draws on ipympl's canvas."""
    fig = Figure(nb, factory)
    canvas = fig.probe()["canvas"]
    if canvas != "Canvas":
        return None, [f"{factory}: the figure draws on {canvas}, not on ipympl's canvas"]
    return fig, []


def check_every_handle(nb: NotebookPage, factory: str, setup: dict) -> list[str]:
    """Each handle of the ``factory()`` figure dragged in turn, and a drag away from them all
    in each axes that has one. ``setup``: control values to set first (by clicking their
    checkbox), e.g. the via point, which is drawn only when it is on."""
    fig, problems = shown_figure(nb, factory)
    if fig is None:
        return problems
    for name, value in setup.items():
        if fig.probe()["params"][name] != value:
            fig.el.locator(".widget-checkbox input").first.click()
            fig.settled()
        if fig.probe()["params"][name] != value:
            return [f"{factory}: clicking its checkbox did not set {name} = {value}"]
    shown = sorted(fig.probe()["handles"])
    if shown != sorted(HANDLES[factory]):
        return [f"{factory}: handles drawn {shown}, expected {sorted(HANDLES[factory])}"]
    for name in HANDLES[factory]:
        problems += check_handle_drag(fig, name)
    axes_of_handles = {h["axes"] for h in fig.probe()["handles"].values()}
    for index in sorted(axes_of_handles):
        problems += check_press_away_changes_nothing(fig, index)
    return problems


def check_stroke_and_hover(nb: NotebookPage, factory: str) -> list[str]:
    """A stroke drawn on the floor becomes the curve; a hover near the curve moves the read-out
    point and the time slider; a press on the time panels changes nothing."""
    fig, problems = shown_figure(nb, factory)
    if fig is None:
        return problems
    before_view = fig.settled()
    s = fig.probe()
    floor = Axes(*s["axes"][0])
    canvas = fig.canvas(s)

    # A stroke: half a circle across the floor, down, a dozen moves, up.
    cx, cy, r = floor.x0 + floor.w / 2, floor.y0 + floor.h / 2, 0.3 * min(floor.w, floor.h)
    stroke = [
        (cx - r * math.cos(math.pi * i / STEPS), cy + r * math.sin(math.pi * i / STEPS))
        for i in range(STEPS + 1)
    ]
    nb.mouse_path([canvas.page(*p) for p in stroke])
    drawn_view = fig.settled()
    d = fig.probe()
    if d["params"]["curve"] != "your drawing":
        return [f"after a stroke the curve is {d['params']['curve']!r}, not 'your drawing'"]
    if drawn_view["pictures"] == before_view["pictures"]:
        problems.append("the canvas did not change after a stroke")
    curve = [floor.to_px(*xy) for xy in d["curve"]]
    misses = [min(math.dist(p, q) for q in curve) for p in stroke]
    if max(misses) > 4 * TOLERANCE_PX:
        problems.append(f"the curve misses the stroke by up to {max(misses):.1f} px")
    for end, i in (("start", 0), ("end", -1)):  # drawn from its start to its end, in time
        if math.dist(curve[i], stroke[i]) > 4 * TOLERANCE_PX:
            problems.append(f"the curve's {end} is {math.dist(curve[i], stroke[i]):.1f} px off")

    # Hover near the curve, away from the current time: the read-out point follows.
    i = min(range(len(d["times"])), key=lambda k: abs(d["times"][k] - 14.0))
    target = (curve[i][0], curve[i][1] + 2)
    nb.mouse_path([canvas.page(target[0] - 20, target[1] - 20), canvas.page(*target)], press=False)
    hovered_view = fig.settled()
    h = fig.probe()
    nearest = min(range(len(curve)), key=lambda k: math.dist(curve[k], target))
    if abs(h["params"]["t"] - d["times"][nearest]) > 0.15:
        problems.append(
            f"hovered at t = {d['times'][nearest]:.2f} s, the read-out is at t = "
            f"{h['params']['t']:.2f} s"
        )
    if hovered_view["readout"] == drawn_view["readout"]:
        problems.append("the readout did not change on a hover")
    reading = nb.slider_reading(fig.el, "t [s]")
    if reading is None or abs(_number(reading["readout"]) - h["params"]["t"]) > 0.05 + 1e-9:
        problems.append(f"the t slider shows {reading}, the model has t = {h['params']['t']}")

    # A press on the time panels is away from the floor: it draws nothing, changes nothing.
    return problems + check_press_away_changes_nothing(fig, 1)
