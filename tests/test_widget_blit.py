"""Redrawing only what moved: the picture must be the one a full draw gives."""

import io

import ipywidgets as W
import numpy as np
import pytest
from PIL import Image

from trajgen.widgets.base import figure_classes, new_figure, render_png
from trajgen.widgets.blit import Blitter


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
        twin.update(live.frame)  # the same frames in the same order, each drawn whole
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
