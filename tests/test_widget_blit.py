"""Redrawing only what moved: the picture must be the one a full draw gives."""

import io
import logging

import ipywidgets as W
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from PIL import Image

from trajgen.widgets.base import figure_classes, new_figure, render_png
from trajgen.widgets.blit import Blitter
from trajgen.widgets.limits import FILL, hold_limits, hold_square, hold_view


def pixels(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def assert_same_picture(live: bytes, full: bytes, what: str) -> None:
    """Equal but for rounding: at most 2 levels of 255 on at most 20 anti-aliased pixels."""
    d = np.abs(pixels(live) - pixels(full)).max(axis=2)
    bad = int((d > 0).sum())
    assert d.max() <= 2 and bad <= 20, f"{what}: {bad} pixels differ, by up to {d.max()} of 255"


def _changes(fig) -> list:
    """A drag of the main control, every slider to both ends and back, every toggle/option."""
    drag = list(fig.static_values())[::4]
    seq = [(fig.main_control, v) for v in drag]
    for name, w in fig.controls.items():
        if isinstance(w, W.FloatLogSlider):
            seq += [(name, 10.0**w.min), (name, 10.0**w.max), (name, w.value)]
        elif isinstance(w, (W.FloatSlider, W.IntSlider)):
            seq += [(name, w.min), (name, w.max), (name, w.value)]
        elif isinstance(w, (W.Checkbox, W.ToggleButton)):
            seq += [(name, not w.value), (name, w.value)]
        elif isinstance(w, (W.Dropdown, W.ToggleButtons)):
            seq += [(name, v) for _, v in w._options_full] + [(name, w.value)]
    return seq + [(fig.main_control, v) for v in drag[::-1]]


@pytest.mark.parametrize("cls", figure_classes(), ids=lambda c: c.__name__)
def test_live_figure_shows_what_a_full_draw_shows(cls):
    live, twin = cls(), cls()
    for name, value in _changes(live):
        live.controls[name].value = value  # redraws through the blitter (no event loop: at once)
        twin.controls[name].value = value
        twin.update(twin.model(**twin.params))
        assert_same_picture(live.image.value, render_png(twin.fig), f"{name} = {value!r}")
    assert live.blitter.fast_draws > 0  # the cached background was used, and checked


@pytest.mark.parametrize("cls", figure_classes(), ids=lambda c: c.__name__)
def test_a_drag_of_the_main_control_mostly_redraws_only_what_moved(cls):
    fig = cls()
    w = fig.controls[fig.main_control]
    full = fig.blitter.full_draws
    values = list(fig.static_values())
    for v in values:
        w.value = v
    assert fig.blitter.full_draws - full < len(values) / 2


def _tiny():
    fig = new_figure(3, 2)
    ax = fig.subplots()
    ax.set(xlim=(0, 1), ylim=(0, 1), title="still")
    ax.grid(True)
    (moving,) = ax.plot([0, 1], [0, 1], lw=3)
    (still,) = ax.plot([0, 1], [1, 0], lw=3, zorder=1.8)  # under the mover, over the grid
    label = ax.text(0.5, 0.5, "label")
    blit = Blitter(fig)
    blit.render()
    moving.set_ydata([0.2, 0.8])
    blit.render()  # learns that `moving` moves
    return fig, ax, moving, still, label, blit


def _check(fig, blit, what):
    live = blit.render()
    assert_same_picture(live, render_png(fig), what)


def test_moving_artist_is_redrawn_alone_over_the_background():
    fig, ax, moving, still, label, blit = _tiny()
    full = blit.full_draws
    moving.set_ydata([0.9, 0.1])
    live = blit.render()
    assert blit.full_draws == full and blit.fast_draws >= 1
    assert moving in blit._overlay and still not in blit._overlay
    assert_same_picture(live, render_png(fig), "moved line")


@pytest.mark.parametrize(
    "change",
    [
        lambda ax, still, label: still.set_color("red"),  # an artist not seen moving before
        lambda ax, still, label: ax.set_xlim(0, 2),  # limits: ticks move
        lambda ax, still, label: label.set_text(""),  # text emptied: no ghost left behind
        lambda ax, still, label: still.set_visible(False),
        lambda ax, still, label: ax.set_title("changed title"),
    ],
    ids=["new-mover", "limits", "emptied-text", "hidden", "title"],
)
def test_any_other_change_draws_the_whole_figure(change):
    fig, ax, moving, still, label, blit = _tiny()
    full = blit.full_draws
    change(ax, still, label)
    _check(fig, blit, "after the change")
    assert blit.full_draws == full + 1
    moving.set_ydata([0.5, 0.5])  # and blitting resumes, still right
    _check(fig, blit, "next move")


def test_a_draw_made_elsewhere_invalidates_the_background():
    fig, ax, moving, still, label, blit = _tiny()
    still.set_color("red")
    render_png(fig)  # e.g. a static-site frame: it resets the stale flags the blitter reads
    full = blit.full_draws
    _check(fig, blit, "after a foreign draw")
    assert blit.full_draws == full + 1


def test_a_hidden_message_shown_later_appears():
    fig, ax, moving, still, label, blit = _tiny()
    msg = fig.text(0.5, 0.5, "", zorder=10)
    _check(fig, blit, "empty message")
    msg.set_text("cannot be drawn")
    _check(fig, blit, "message shown")
    msg.set_text("")
    _check(fig, blit, "message hidden again")


# -- limits that hold still --------------------------------------------------------------------


def test_limits_are_kept_while_the_data_fit_and_fill_them():
    assert hold_limits((0, 10), 1, 9) == (0, 10)
    assert hold_limits((0, 10), 0, 5) == (0, 10)  # exactly half: still kept
    assert hold_limits((0, 10), 0, 4.9) != (0, 10)  # less than FILL = 0.5: refitted


def test_refit_adds_headroom_on_the_side_the_data_left_by():
    lo, hi = hold_limits((0, 10), 0, 12)
    assert lo == 0 and 15 <= hi <= 16  # 12 + 25 % = 15, rounded up to a step of 2
    lo, hi = hold_limits((0, 10), -2, 8)
    assert lo <= -4.5 and hi == 8  # room below, none above
    assert hold_limits((0.45, 0.55), 0.0, 1.0)[0] == 0.0  # no room across zero


@given(
    st.floats(-1e3, 1e3),
    st.floats(1e-3, 1e3),
    st.floats(-1e3, 1e3),
    st.floats(1e-3, 1e3),
)
def test_refitted_limits_hold_the_data_and_then_stay(c0, cspan, lo, span):
    hi = lo + span
    new = hold_limits((c0, c0 + cspan), lo, hi)
    assert new[0] <= lo and hi <= new[1]
    assert span >= FILL * (new[1] - new[0])  # a refit fills enough not to refit again
    assert hold_limits(new, lo, hi) == new


def test_square_view_holds_the_box_and_stays_square():
    fig = new_figure(3, 3)
    ax = fig.subplots()
    hold_square(ax, np.array([-1.0, 0.5]), np.array([3.3, 2.0]))
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    assert x1 - x0 == pytest.approx(y1 - y0)
    assert x0 <= -1 and 3.3 <= x1 and y0 <= 0.5 and 2.0 <= y1
    before = (ax.get_xlim(), ax.get_ylim())
    hold_square(ax, np.array([-0.9, 0.6]), np.array([3.2, 2.1]))  # a small move: held
    assert (ax.get_xlim(), ax.get_ylim()) == before


def test_equal_aspect_view_autoscales_without_warnings(caplog):
    fig = new_figure(4, 3)
    ax = fig.subplots()
    ax.set_aspect("equal", adjustable="datalim")
    ax.plot([0, 10], [0, 1])
    with caplog.at_level(logging.WARNING, logger="matplotlib"):
        for k in (1, 2, 3):
            ax.relim()
            box = ax.dataLim
            hold_view(ax, x=(box.x0, box.x1), y=(box.y0, box.y1))
            render_png(fig)
            ax.lines[0].set_data([0, 10 * k], [0, k])
    assert not caplog.records
    x0, x1 = ax.get_xlim()
    assert x0 <= 0 and 20 <= x1
