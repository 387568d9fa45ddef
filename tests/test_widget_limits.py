"""Axis limits that hold still while a slider is dragged and jump to round numbers when needed."""

import logging

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from trajgen.widgets.base import new_figure, render_png
from trajgen.widgets.limits import FILL, hold_limits, hold_square, hold_view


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
    lo, hi = hold_limits((-2, 2), -2.2, 2.2)  # a symmetric axis growing: room on both sides
    assert lo == -hi and hi >= 2.2 + 0.125 * 4.4
    assert hold_limits((lo, hi), -2.6, 2.6) == (lo, hi)  # and the next growth fits in it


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


@pytest.mark.parametrize("ulps", [-2, -1, 1, 2])
def test_views_do_not_depend_on_which_way_a_cpu_rounds(ulps):
    """A box whose centre is exactly 2.5 steps, or an end exactly 6 steps, computed a few
    units of rounding either way (as another CPU might), gets the same view (to within that
    rounding: not one step off)."""

    def nudged(v):
        return v * (1 + ulps * np.finfo(float).eps)

    def square(lo, hi):
        ax = new_figure(3, 3).subplots()
        hold_square(ax, np.asarray(lo, dtype=float), np.asarray(hi, dtype=float))
        return [*ax.get_xlim(), *ax.get_ylim()]

    lo, hi = (-0.7, -1.1), (5.7, 6.1)  # centre (2.5, 2.5), a step of 1
    assert square(lo, [nudged(v) for v in hi]) == pytest.approx(square(lo, hi), abs=1e-9)
    # Grown from (0, 1) to 2.4, with 25 % headroom: 3.0, six steps of 0.5.
    assert hold_limits((0, 1), 0.0, 2.4) == pytest.approx((0.0, 3.0))
    assert hold_limits((0, 1), 0.0, nudged(2.4)) == pytest.approx((0.0, 3.0), abs=1e-9)
