"""Handles on the ipympl canvas, headless: synthetic mouse events through the canvas' callbacks.

Hit-testing, dragging in data coordinates, clamping (axes, slider ranges, what the handle or the
model refuses) with the readout saying why, handles and sliders as one state, throttled
drawing, presses away from every handle, the chapter-4 stroke and hover, and the slider form
where the canvas cannot work.
"""

import asyncio
import html
import math
import time
from functools import partial

import ipywidgets as W
import numpy as np
import pytest
from handle_meaning import HANDLES, MEANING
from matplotlib.backend_bases import MouseEvent
from test_widget_blit import assert_same_picture

from trajgen import widgets
from trajgen.widgets.base import drag_available, render_png
from trajgen.widgets.blit import encode_png
from trajgen.widgets.handles import HIT_RADIUS
from trajgen.widgets.models.flatness_explorer import DRAWN


def event(fig, kind, x, y, **kw):
    MouseEvent(kind, fig.fig.canvas, x, y, **kw)._process()


def drag(fig, start, travel, steps=12):
    """Button down at pixel ``start``, ``steps`` moves along ``travel`` [px], button up."""
    (x, y), (dx, dy) = start, travel
    event(fig, "button_press_event", x, y, button=1)
    for i in range(1, steps + 1):
        event(fig, "motion_notify_event", x + dx * i / steps, y + dy * i / steps, buttons={1})
    event(fig, "button_release_event", x + dx, y + dy, button=1)


def handle(fig, name):
    return next(h for h in fig.drag.handles if h.name == name)


def live(factory, **params):
    fig = getattr(widgets, factory)(draggable=True, **params)
    assert type(fig.fig.canvas).__name__ == "Canvas"  # ipympl's
    return fig


def readout(fig) -> str:
    return html.unescape(fig.readout.value)


def pixels(fig) -> np.ndarray:
    return np.asarray(fig.fig.canvas.buffer_rgba()).copy()


CASES = [(factory, name) for factory, names in HANDLES.items() for name in names]


@pytest.mark.parametrize(("factory", "name"), CASES, ids=lambda v: str(v))
def test_a_drag_moves_the_controls_by_what_it_implies_in_data_coordinates(factory, name):
    fig = live(factory, **({"via": True} if name == "via" else {}))
    h = handle(fig, name)
    before = fig.params
    start = h.pixel(before)
    travel = (18.0, -12.0)
    target = h.ax.transData.inverted().transform(start + np.array(travel))
    want = MEANING[name](*target, before)
    shot = pixels(fig)
    drag(fig, start + (2.0, 1.0), travel)  # grabbed off-centre: the handle keeps its offset
    for control, value in want.items():
        assert fig.params[control] == pytest.approx(value, abs=1e-6), control
        # the slider is the same state: its widget holds the value the page shows
        assert fig.controls[control].value == fig.params[control]
    moved = set(want)
    assert all(fig.params[k] == v for k, v in before.items() if k not in moved)
    assert not np.array_equal(pixels(fig), shot)  # the canvas shows it
    assert fig.drag_note == "" and fig.drag.active is None and not fig.dragging


@pytest.mark.parametrize("factory", sorted(HANDLES))
def test_a_slider_moves_the_handles_drawn_on_the_canvas(factory):
    fig = live(factory, via=True) if factory == "interactive_planner" else live(factory)
    name = HANDLES[factory][0]
    h = handle(fig, name)
    control = next(iter(MEANING[name](0.0, 0.0, fig.params)))
    w = fig.controls[control]
    w.value = w.value + 0.25 * (w.max - w.value)
    np.testing.assert_allclose(h.dot.get_xydata()[0], h.place(fig.params))
    if control.endswith("_x") or control == "T":
        assert h.dot.get_xydata()[0][0] == pytest.approx(w.value)


def test_the_page_rounding_a_dragged_slider_to_its_step_does_not_undo_the_drag():
    # A continuously updating slider in the page rounds a value set by the kernel to its step
    # and sends that back, late. Emulate that page: while a drag sets the values, the sliders
    # must not be continuous, so nothing comes back; afterwards they are again.
    fig = live("boundary_conditions")
    echoes = []

    def page(change):
        w = change["owner"]
        if w.continuous_update and not replaying:
            echoes.append((w, round(change["new"] / w.step) * w.step))

    replaying = False
    for w in fig.controls.values():
        w.observe(page, names="value")
    h = handle(fig, "start_heading")
    drag(fig, h.pixel(fig.params), (25.0, 12.0))
    want = fig.params["start_theta"]
    assert want % 5 != 0  # off the slider's 5° grid
    replaying = True
    for w, value in echoes:  # what the page sent back arrives now
        w.value = value
    assert fig.params["start_theta"] == want and not echoes
    assert all(w.continuous_update for w in fig.controls.values() if hasattr(w, "step"))


def test_only_a_press_inside_a_hit_area_grabs_and_the_nearest_handle_wins():
    fig = live("nonholonomic", p1x=2.0, p1y=0.0, p2x=2.4, p2y=0.0)
    p1, p2 = handle(fig, "P1"), handle(fig, "P2")
    a, b = p1.pixel(fig.params), p2.pixel(fig.params)
    assert 0 < math.dist(a, b) < 2 * p1.radius_px()  # the hit areas overlap
    assert fig.drag.hit(*(a + 0.3 * (b - a))) is p1
    assert fig.drag.hit(*(a + 0.7 * (b - a))) is p2
    r = p1.radius_px()
    assert r == pytest.approx(HIT_RADIUS * fig.fig.dpi / 72)
    assert fig.drag.hit(*(a - (r - 1.0, 0))) is p1
    assert fig.drag.hit(*(a - (r + 1.0, 0))) is None


def test_a_drag_away_from_every_handle_changes_nothing():
    fig = live("boundary_conditions")
    before, draws, shot = fig.params, fig.throttle.draws, pixels(fig)
    ax = fig.ax_map
    corner = ax.transData.transform((-5.0, 5.0))  # far from both poses
    assert fig.drag.hit(*corner) is None
    drag(fig, corner, (40.0, -30.0))
    assert fig.params == before and fig.throttle.draws == draws
    assert np.array_equal(pixels(fig), shot)


def test_hovering_a_handle_highlights_it_and_shows_a_hand_cursor():
    fig = live("nonholonomic")
    canvas, h = fig.fig.canvas, handle(fig, "P1")
    idle = h.area.get_alpha()
    event(fig, "motion_notify_event", *h.pixel(fig.params))
    assert fig.drag.hovered is h and h.area.get_alpha() > idle
    assert canvas._cursor == "pointer"  # ipympl's name for the hand
    event(fig, "button_press_event", *h.pixel(fig.params), button=1)
    assert canvas._cursor == "move"
    event(fig, "button_release_event", *h.pixel(fig.params), button=1)
    event(fig, "motion_notify_event", 5.0, 5.0)
    assert fig.drag.hovered is None and h.area.get_alpha() == idle
    assert canvas._cursor == "default"


def test_a_button_released_off_the_canvas_ends_the_drag_and_a_double_click_starts_none():
    fig = live("nonholonomic")
    h = handle(fig, "P1")
    x, y = h.pixel(fig.params)
    event(fig, "button_press_event", x, y, button=1)
    event(fig, "motion_notify_event", x + 10, y, buttons={1})
    moved = fig.params["p1x"]
    # the release happened outside; the next move comes with no button held
    event(fig, "motion_notify_event", x + 40, y)
    assert fig.drag.active is None and not fig.dragging and fig.params["p1x"] == moved
    x, y = h.pixel(fig.params)
    event(fig, "button_press_event", x, y, button=1, dblclick=True)
    assert fig.drag.active is None


def test_a_handle_is_held_at_the_end_of_its_sliders_range_and_the_readout_says_why():
    fig = live("nonholonomic")
    h = handle(fig, "P1")
    right_edge = h.ax.transData.transform((8.5, 0.0))[0]  # past the slider's 8 m
    start = h.pixel(fig.params)
    drag(fig, start, (right_edge - start[0], 0.0))
    assert fig.params["p1x"] == 8.0
    assert "P1 x [m] is held at 8, the end of its slider's range" in readout(fig)
    fig.controls["p1y"].value = 1.0  # a slider moved by hand: the note goes
    assert "held at" not in readout(fig)


def test_a_handle_stays_inside_its_axes():
    fig = live("interactive_planner")
    h = handle(fig, "start")
    bbox = h.ax.bbox
    x_left = h.ax.transData.inverted().transform((bbox.x0, bbox.y0))[0]  # held while dragging
    assert x_left > -6.0  # the plot's edge comes before the slider's
    drag(fig, h.pixel(fig.params), (-3 * bbox.width, 0.0))
    assert fig.params["start_x"] == pytest.approx(x_left, abs=1e-6)
    assert "the start stops at the edge of the plot" in readout(fig).lower()


def test_a_heading_dot_dragged_onto_its_robot_keeps_the_heading_and_says_why():
    fig = live("boundary_conditions")
    h = handle(fig, "start_heading")
    tip, centre = h.pixel(fig.params), fig.ax_map.transData.transform((0.0, 0.0))
    drag(fig, tip, centre - tip)
    assert fig.params["start_theta"] == pytest.approx(-90.0)
    assert "heading is undefined at the robot's centre" in readout(fig)


def test_the_figures_refuse_what_their_models_refuse():
    # At rest at both ends, start and goal may not coincide: there is nothing to plan. The
    # models refuse only exact coincidence, which a drag (whole pixels) cannot hit; the
    # figures pass the refusal on, and a drag would stop short (next test).
    for factory in ("boundary_conditions", "interactive_planner"):
        fig = live(factory, start_V=0.0, goal_V=0.0)
        p = {**fig.params, "goal_x": 0.0, "goal_y": 0.0}
        assert fig.rejection(p) == fig.model(**p)["message"] != ""
        assert fig.rejection(fig.params) == ""
    fig = live("interactive_planner", via=True)
    p = {**fig.params, "via_x": 0.0, "via_y": 0.0}
    assert "via point sits on the start or the goal" in fig.rejection(p)


def test_bisection_finds_the_last_accepted_place_along_the_drag(monkeypatch):
    fig = live("nonholonomic")
    reason = "P1 may not pass x = 3 m (a test rule)"
    monkeypatch.setattr(fig, "rejection", lambda p: reason if p["p1x"] > 3.0 else "")
    h = handle(fig, "P1")
    start = h.pixel(fig.params)
    drag(fig, start, (h.ax.transData.transform((5.0, 0.0))[0] - start[0], 0.0))
    one_px = 1.0 / h.ax.transData.get_matrix()[0, 0]
    assert 3.0 - one_px <= fig.params["p1x"] <= 3.0
    assert reason in readout(fig)


def test_a_drag_that_starts_in_a_refused_state_is_not_blocked():
    fig = live("boundary_conditions", T=0.0)  # T too short: the figure shows a message
    assert fig.frame["message"]
    h = handle(fig, "start")
    drag(fig, h.pixel(fig.params), (20.0, 0.0))
    assert fig.params["start_x"] > 0.1


def test_the_floor_holds_still_while_dragging_and_refits_after_release():
    fig = live("interactive_planner")
    h = handle(fig, "goal")
    limits = fig.ax_xy.get_xlim(), fig.ax_xy.get_ylim()
    x, y = h.pixel(fig.params)
    event(fig, "button_press_event", x, y, button=1)
    # To the bottom edge: the goal's downward heading dot and the path's margin then lie below
    # the view, whichever way the view's centre was rounded.
    bottom = fig.ax_xy.bbox.y0 + 2
    for i in range(1, 13):
        event(fig, "motion_notify_event", x, y + (bottom - y) * i / 12, buttons={1})
        assert (fig.ax_xy.get_xlim(), fig.ax_xy.get_ylim()) == limits
    event(fig, "button_release_event", x, bottom, button=1)
    assert fig.params["goal_y"] < limits[1][0] + 0.1  # the goal is at the bottom of the old view
    assert fig.ax_xy.get_ylim()[0] < limits[1][0]  # the path now pokes out: refitted


def test_a_burst_of_mouse_moves_draws_a_few_times_and_ends_on_the_final_position():
    fig = live("nonholonomic")
    h = handle(fig, "P1")
    start = h.pixel(fig.params)
    slow = fig.redraw

    def redraw():
        time.sleep(0.03)  # a draw that costs something, as in the kernel
        slow()

    fig.throttle._draw = redraw
    n, rate = 60, 500.0

    def deliver(kind, i, **kw):
        event(fig, kind, start[0] + i, start[1], **kw)

    async def burst():
        # The moves arrive on a clock, as comm messages do: a draw blocks the loop and the
        # moves queue up behind it.
        loop = asyncio.get_running_loop()
        t0 = loop.time() + 0.01
        deliver("button_press_event", 0, button=1)
        for i in range(1, n + 1):
            loop.call_at(t0 + i / rate, partial(deliver, "motion_notify_event", i, buttons={1}))
        loop.call_at(t0 + (n + 1) / rate, partial(deliver, "button_release_event", n, button=1))
        await asyncio.sleep((n + 1) / rate + 0.5)

    draws_before = fig.throttle.draws
    asyncio.run(burst())
    px_per_m = h.ax.transData.get_matrix()[0, 0]
    assert fig.params["p1x"] == pytest.approx(2.0 + n / px_per_m)  # P1 starts at x = 2 m
    assert fig.throttle.draws - draws_before < n / 3  # coalesced, not one draw per move
    np.testing.assert_allclose(h.dot.get_xydata()[0], (fig.params["p1x"], fig.params["p1y"]))


def test_the_live_canvas_shows_what_a_full_draw_shows():
    fig = live("boundary_conditions")
    for name, travel in (("start", (15, 10)), ("goal_heading", (-10, 12)), ("goal", (-20, 0))):
        fast = fig.blitter.fast_draws
        drag(fig, handle(fig, name).pixel(fig.params), travel)
        assert fig.blitter.fast_draws > fast  # mostly only the moving artists were redrawn
        live_pixels = encode_png(fig.fig.canvas)
        assert_same_picture(live_pixels, render_png(fig.fig), name)  # a full draw of it


# -- chapter 4: draw a curve, hover to read -------------------------------------------------


def _stroke(fig, n=25, radius=70.0):
    bb = fig.ax.bbox
    cx, cy = (bb.x0 + bb.x1) / 2, (bb.y0 + bb.y1) / 2
    a = np.pi * np.arange(n + 1) / n  # whole pixels, as mouse events come
    return [(round(x), round(y)) for x, y in zip(cx - radius * np.cos(a), cy + radius * np.sin(a))]


def _draw(fig, pts):
    event(fig, "button_press_event", *pts[0], button=1)
    for p in pts[1:-1]:
        event(fig, "motion_notify_event", *p, buttons={1})
    event(fig, "button_release_event", *pts[-1], button=1)


def test_a_stroke_on_the_floor_becomes_the_curve():
    fig = live("flatness_explorer")
    pts = _stroke(fig)
    event(fig, "button_press_event", *pts[0], button=1)
    for p in pts[1:13]:
        event(fig, "motion_notify_event", *p, buttons={1})
    assert len(fig.ink.get_xdata()) == 13  # the ink follows the hand
    for p in pts[13:-1]:
        event(fig, "motion_notify_event", *p, buttons={1})
    event(fig, "button_release_event", *pts[-1], button=1)
    assert fig.params["curve"] == DRAWN and DRAWN in fig.controls["curve"].options
    assert len(fig.ink.get_xdata()) == 0 and fig.controls["size"].disabled
    drawn = fig.ax.transData.transform(fig.frame["path"])
    miss = [np.min(np.hypot(*(drawn - p).T)) for p in pts]
    assert max(miss) < 3.0  # pixels
    # it starts and ends where the stroke does (within a pixel: events come in whole pixels)
    assert math.dist(drawn[0], pts[0]) < 1.5 and math.dist(drawn[-1], pts[-1]) < 1.5
    # the preset curves remain
    fig.controls["curve"].value = "ellipse"
    assert fig.frame["curve"] == "ellipse" and not fig.controls["size"].disabled


def test_a_stroke_too_short_is_not_used_and_the_readout_says_why():
    fig = live("flatness_explorer")
    pts = _stroke(fig, n=3, radius=3.0)
    _draw(fig, pts)
    assert fig.params["curve"] == "figure eight"
    assert "That stroke was not used" in readout(fig)
    assert DRAWN not in fig.controls["curve"].options


def test_hovering_near_the_curve_moves_the_read_out_point():
    fig = live("flatness_explorer")
    i = 280  # t = 14 s on the figure eight
    p = fig.ax.transData.transform(fig.frame["path"][i])
    readout = fig.readout.value
    event(fig, "motion_notify_event", p[0] + 2, p[1] + 1)
    assert fig.params["t"] == pytest.approx(fig.frame["series"]["t"][i], abs=0.15)
    assert fig.readout.value != readout and fig.controls["t"].value == fig.params["t"]
    assert fig.fig.canvas._cursor == "pointer"
    t = fig.params["t"]
    event(fig, "motion_notify_event", fig.ax.bbox.x0 + 3, fig.ax.bbox.y0 + 3)  # off the curve
    assert fig.params["t"] == t and fig.fig.canvas._cursor == "crosshair"


def test_a_press_on_the_time_panels_draws_nothing():
    fig = live("flatness_explorer")
    before, shot = fig.params, pixels(fig)
    bb = fig.ax_th.bbox
    drag(fig, ((bb.x0 + bb.x1) / 2, (bb.y0 + bb.y1) / 2), (30.0, -10.0))
    assert fig.params == before and np.array_equal(pixels(fig), shot)


# -- where the canvas cannot work -------------------------------------------------------------


def test_outside_a_kernel_figures_keep_the_slider_form_and_say_dragging_needs_jupyterlab():
    assert not drag_available()  # plain pytest: no kernel to talk to a page
    fig = widgets.boundary_conditions()
    assert fig.drag is None and isinstance(fig.picture, W.Image)
    assert fig.note in fig.widget.children
    assert "Dragging on this figure needs JupyterLab with ipympl" in fig.note.value


def test_a_figure_without_handles_never_takes_the_canvas():
    fig = widgets.cubic_explorer(draggable=True)
    assert fig.drag is None and isinstance(fig.picture, W.Image) and not fig.note.value


def test_the_static_build_never_takes_the_canvas(monkeypatch):
    monkeypatch.setenv("TRAJGEN_STATIC", "1")
    assert not drag_available()
