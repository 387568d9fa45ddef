"""Chapter 3's nonholonomic figure: the turn rate a curve demands, which pieces are too sharp."""

import itertools

import numpy as np
import pytest
from matplotlib.colors import to_rgba
from scipy.interpolate import BPoly

from trajgen import flat_to_state_input
from trajgen.widgets import nonholonomic
from trajgen.widgets.base import COLORS
from trajgen.widgets.models.nonholonomic import (
    P0,
    P3,
    bezier,
    nonholonomic_frame,
    unicycle_along,
)

RED, GREEN = to_rgba(COLORS["vermillion"]), to_rgba(COLORS["green"])
CUSP = {"p1x": 6.0, "p1y": 3.0, "p2x": 0.0, "p2y": 3.0}  # B'(1/2) = 0 and the tangent flips


def _control(p1x=2.0, p1y=3.0, p2x=4.0, p2y=-3.0):
    return np.array([P0, (p1x, p1y), (p2x, p2y), P3])


def _colours(collection):
    return [tuple(c) for c in collection.get_colors()]


@pytest.mark.parametrize("derivative", [0, 1, 2])
def test_bezier_matches_scipy_bernstein_form(derivative):
    P = _control(1.0, -2.0, 7.0, 3.5)
    u = np.linspace(0, 1, 57)
    ref = BPoly(P[:, None, :], [0.0, 1.0])
    for _ in range(derivative):
        ref = ref.derivative()
    np.testing.assert_allclose(bezier(P, u, derivative), ref(u), atol=1e-12)


def test_turn_rate_is_the_flatness_formula_and_the_heading_rate():
    P, T = _control(), 10.0
    t = np.linspace(0, T, 2001)
    s = unicycle_along(P, T, t)
    xdd, ydd = (bezier(P, t / T, 2) / T**2).T
    theta, V, omega = flat_to_state_input(s["xd"], s["yd"], xdd, ydd)
    np.testing.assert_allclose(s["omega"], omega, atol=1e-12)
    np.testing.assert_allclose(s["V"], V, atol=1e-12)
    # Independent: the numerical derivative of the (unwrapped) heading.
    rate = np.gradient(np.unwrap(theta), t)
    np.testing.assert_allclose(rate[5:-5], omega[5:-5], atol=1e-4)
    # Facing along the tangent means no side slip: xdot sin(theta) - ydot cos(theta) = 0.
    np.testing.assert_allclose(
        s["xd"] * np.sin(s["theta"]) - s["yd"] * np.cos(s["theta"]), 0, atol=1e-12
    )


def test_turn_rate_scales_with_one_over_T_and_the_path_does_not_move():
    a, b = nonholonomic_frame(T=10.0), nonholonomic_frame(T=20.0)
    np.testing.assert_allclose(a["x"], b["x"])
    np.testing.assert_allclose(a["y"], b["y"])
    assert b["peak_omega"] == pytest.approx(a["peak_omega"] / 2, rel=1e-9)


def test_the_symmetric_default_reports_the_first_of_its_two_peaks_and_dips():
    """The default S-bend is point-symmetric: |omega| peaks and V dips twice, at t and T - t.
    Which of each pair rounds a few ulps further differs between machines; the readout names
    the first."""
    f = nonholonomic_frame()
    T = f["t"][-1]
    assert f["t_peak"] < T / 2 and f["t_min_V"] < T / 2
    back = nonholonomic_frame(n=4001)
    t, V, w = back["t"], back["V"], np.abs(back["omega"])
    for when, series, value in ((f["t_peak"], w, f["peak_omega"]), (f["t_min_V"], V, f["min_V"])):
        assert np.interp(T - when, t, series) == pytest.approx(value, rel=1e-6)


def test_red_pieces_are_exactly_those_over_the_limit():
    f = nonholonomic_frame(omega_max=0.5)
    assert 0 < f["share_too_fast"] < 1  # the default S-bend mixes both
    np.testing.assert_array_equal(f["too_fast"], f["mid_omega"] > 0.5)
    gentle = nonholonomic_frame(p1x=2, p1y=2, p2x=4, p2y=2, omega_max=0.5)
    assert gentle["share_too_fast"] == 0 and gentle["peak_omega"] < 0.5
    assert gentle["message"] == ""


def test_hairpin_demands_ever_more_turn_rate_and_a_cusp_is_flagged():
    peaks = [nonholonomic_frame(**{**CUSP, "p2x": d})["peak_omega"] for d in (1.0, 0.5, 0.2, 0.1)]
    assert all(b > 1.5 * a for a, b in itertools.pairwise(peaks))  # sharper and sharper
    f = nonholonomic_frame(**CUSP)
    assert f["min_V"] == pytest.approx(0, abs=1e-12) and f["t_min_V"] == pytest.approx(5.0)
    assert np.isinf(f["peak_omega"])
    assert f["message"].startswith("Cusp")


def test_default_figure_colours_the_bends_red_and_the_middle_green():
    fig = nonholonomic()
    colours = _colours(fig.curve)
    assert len(colours) == len(fig.frame["too_fast"])
    for c, bad in zip(colours, fig.frame["too_fast"]):
        assert c == (RED if bad else GREEN)
    assert colours[len(colours) // 2] == GREEN and RED in colours
    assert "peak |ω| = <b>0.565 rad/s</b>" in fig.readout.value
    assert "not drivable" in fig.readout.value
    assert fig.image.value[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    "control, value", [("p1x", 6.0), ("p1y", -1.0), ("p2x", 1.0), ("p2y", 2.5)]
)
def test_each_control_point_reshapes_the_curve(control, value):
    fig = nonholonomic()
    before = fig.curve.get_segments()[10].copy()
    png, readout = fig.image.value, fig.readout.value
    fig.set(**{control: value})
    p = fig.params
    P = _control(p["p1x"], p["p1y"], p["p2x"], p["p2y"])
    expected = bezier(P, np.linspace(0, 1, len(fig.frame["t"])))
    segs = fig.curve.get_segments()
    np.testing.assert_allclose(segs[10][0], expected[10], atol=1e-12)
    assert not np.allclose(segs[10], before)
    np.testing.assert_allclose(fig.inner.get_offsets(), P[1:3])
    assert fig.image.value != png and fig.readout.value != readout


def test_omega_max_moves_the_limit_and_recolours():
    fig = nonholonomic()
    assert RED in _colours(fig.curve)
    fig.set(omega_max=1.0)
    assert fig.limit.get_ydata()[0] == 1.0
    assert set(_colours(fig.curve)) == {GREEN} and "drivable" in fig.readout.value
    fig.set(omega_max=0.2)
    assert _colours(fig.curve).count(RED) > len(fig.frame["too_fast"]) / 2


def test_T_changes_the_turn_rate_not_the_floor():
    fig = nonholonomic()
    floor = [s.copy() for s in fig.curve.get_segments()]
    fig.set(T=20.0)
    np.testing.assert_allclose(fig.curve.get_segments(), floor)
    assert fig.ax_w.get_xlim() == (0.0, 20.0)
    assert set(_colours(fig.curve)) == {GREEN}  # half the turn rate: 0.28 < 0.5
    assert "0.282 rad/s" in fig.readout.value


def test_figure_is_updated_in_place_not_rebuilt():
    fig = nonholonomic()
    mpl_fig, curve, arrows = fig.fig, fig.curve, fig.arrows
    fig.set(p1x=5.0, omega_max=1.2)
    assert fig.fig is mpl_fig and fig.curve is curve and fig.arrows is arrows
    assert len(fig.fig.axes) == 2


def test_heading_arrows_follow_the_tangent():
    fig = nonholonomic()
    a = fig.frame["arrows"]
    np.testing.assert_allclose(fig.arrows.get_offsets(), np.column_stack([a["x"], a["y"]]))
    np.testing.assert_allclose(np.arctan2(fig.arrows.V, fig.arrows.U), a["theta"], atol=1e-12)


def test_cusp_shows_a_message_and_draws_without_raising():
    fig = nonholonomic(**CUSP)
    assert fig.message.get_visible() and "Cusp" in fig.message.get_text()
    assert "Cusp" in fig.readout.value and "∞" in fig.readout.value
    assert "off the chart" in fig.clip_text.get_text()
    fig.set(p2x=4.0, p2y=-3.0, p1x=2.0)
    assert not fig.message.get_visible()


@pytest.mark.parametrize("T", [0.0, 0.2])
def test_tiny_horizon_shows_a_message(T):
    fig = nonholonomic(T=T)
    assert fig.message.get_visible() and "too short" in fig.message.get_text()
    assert "too short" in fig.readout.value
    assert len(fig.curve.get_segments()) == 0


def test_extreme_values_never_raise():
    fig = nonholonomic()
    for c in fig.controls.values():
        for v in (c.min, c.max, c.value):
            c.value = v
    for extreme in (CUSP, {"p1x": 6, "p1y": 0, "p2x": 0, "p2y": 0}, {"p1x": 0, "p1y": 0}):
        fig.set(**extreme)  # a hairpin, a stop on a straight line, a control point on an end
        assert fig.image.value[:4] == b"\x89PNG"
    fig.set(p1x=6, p1y=0, p2x=0, p2y=0)
    assert fig.message.get_visible()  # stopping mid-way is the same singularity


def test_static_form_has_an_image_and_a_scrubbable_animation(monkeypatch):
    monkeypatch.setenv("TRAJGEN_STATIC", "1")
    fig = nonholonomic()
    page = fig._repr_mimebundle_()["text/html"]
    assert 'class="tg-frame"' in page and 'type="range"' in page
    assert page.count("data:image/png;base64,") >= 1 + 2
    assert "p1x = " in page and 'alt="Two panels' in page
