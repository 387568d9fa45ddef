"""Chapter 4's flatness explorer: theta, V, omega and the curvature circle at a chosen time."""

import numpy as np
import pytest

from trajgen.widgets import flatness_explorer
from trajgen.widgets.models.flatness_explorer import (
    CURVES,
    DRAWN,
    PERIOD,
    fit_stroke,
    flatness_explorer_frame,
)


def lesson_flat_to_state_input(xd, yd, xdd, ydd):
    # The lesson's three-line function, as an independent oracle.
    V2 = xd * xd + yd * yd
    return np.arctan2(yd, xd), np.sqrt(V2), (xd * ydd - yd * xdd) / V2


@pytest.mark.parametrize("curve", ["figure eight", "ellipse", "cycloid (stops)"])
@pytest.mark.parametrize("t", [1.3, 4.0, 7.7, 12.1, 17.9])
def test_model_matches_the_lesson_formulas(curve, t):
    f = flatness_explorer_frame(curve, t, 2.0)
    (xd, yd), (xdd, ydd) = f["vel"], f["acc"]
    theta, V, omega = lesson_flat_to_state_input(xd, yd, xdd, ydd)
    assert (f["theta"], f["V"], f["omega"]) == pytest.approx((theta, V, omega), abs=1e-12)


@pytest.mark.parametrize("curve", list(CURVES))
def test_derivatives_of_each_curve_are_consistent(curve):
    # Velocity and acceleration are the time derivatives of the drawn position (central diff).
    h, t = 1e-5, 6.3
    p = [flatness_explorer_frame(curve, s, 2.0)["point"] for s in (t - h, t, t + h)]
    f = flatness_explorer_frame(curve, t, 2.0)
    np.testing.assert_allclose((p[2] - p[0]) / (2 * h), f["vel"], atol=1e-8)
    np.testing.assert_allclose((p[2] - 2 * p[1] + p[0]) / h**2, f["acc"], atol=1e-4)


@pytest.mark.parametrize("curve", ["figure eight", "ellipse"])
def test_omega_is_the_rate_of_change_of_the_heading(curve):
    f = flatness_explorer_frame(curve, 0.0, 2.0, n=4001)
    t = f["series"]["t"]
    _, v, _ = CURVES[curve](t, 2.0)
    theta = np.unwrap(np.arctan2(v[:, 1], v[:, 0]))
    np.testing.assert_allclose(np.gradient(theta, t)[2:-2], f["series"]["omega"][2:-2], atol=1e-4)


def test_curvature_circle_is_the_osculating_circle():
    f = flatness_explorer_frame("ellipse", 4.0, 2.0)
    h = 1e-3
    pts = [flatness_explorer_frame("ellipse", s, 2.0)["point"] for s in (4.0 - h, 4.0, 4.0 + h)]
    # Circle through three nearby points of the curve (circumcentre), independent of the formula.
    (ax, ay), (bx, by), (cx, cy) = pts
    d = 2 * (ax * (by - cy) + bx * (cy - ay) + cx * (ay - by))
    ux = (ax**2 + ay**2) * (by - cy) + (bx**2 + by**2) * (cy - ay) + (cx**2 + cy**2) * (ay - by)
    uy = (ax**2 + ay**2) * (cx - bx) + (bx**2 + by**2) * (ax - cx) + (cx**2 + cy**2) * (bx - ax)
    centre = np.array([ux, uy]) / d
    np.testing.assert_allclose(f["centre"], centre, atol=1e-4)
    assert f["radius"] == pytest.approx(np.linalg.norm(centre - pts[1]), rel=1e-4)
    assert f["radius"] == pytest.approx(f["V"] / abs(f["omega"]))


@pytest.mark.parametrize("t", [2.0, 8.0, 13.0, 17.0])
def test_circle_centre_is_on_the_normal_side_of_the_turn(t):
    f = flatness_explorer_frame("figure eight", t, 2.0)
    heading = np.array([np.cos(f["theta"]), np.sin(f["theta"])])
    r = f["centre"] - f["point"]
    assert r @ heading == pytest.approx(0, abs=1e-9)  # perpendicular to the motion
    cross = heading[0] * r[1] - heading[1] * r[0]
    assert np.sign(cross) == np.sign(f["omega"])  # left for a left turn


def test_default_figure_shows_the_readout_arrow_and_circle():
    fig = flatness_explorer()
    f = fig.frame
    assert fig.circle.get_visible() and fig.arrow.get_visible()
    assert fig.circle.get_radius() == pytest.approx(f["V"] / abs(f["omega"]))
    np.testing.assert_allclose(fig.arrow.get_offsets()[0], f["point"])
    assert np.arctan2(fig.arrow.V[0], fig.arrow.U[0]) == pytest.approx(f["theta"])
    assert f"{f['theta']:+.4f} rad" in fig.readout.value
    assert f"{f['V']:.4f} m/s" in fig.readout.value
    assert f"{f['omega']:+.4f} rad/s" in fig.readout.value
    assert fig.image.value[:8] == b"\x89PNG\r\n\x1a\n"


def test_time_slider_moves_robot_arrow_circle_cursor_and_readout():
    fig = flatness_explorer()
    png, readout = fig.image.value, fig.readout.value
    before = fig.robot.get_xy().copy(), fig.circle.get_center()
    fig.set(t=13.0)
    f = fig.frame
    assert not np.allclose(fig.robot.get_xy(), before[0])
    assert fig.circle.get_center() != pytest.approx(before[1])
    np.testing.assert_allclose(fig.circle.get_center(), f["centre"])
    np.testing.assert_allclose(fig.arrow.get_offsets()[0], f["point"])
    assert all(c.get_xdata()[0] == 13.0 for c in fig.cursors)
    assert fig.dots[1].get_ydata()[0] == pytest.approx(f["V"])
    assert "t = 13.00 s" in fig.readout.value
    assert fig.image.value != png and fig.readout.value != readout


def test_curve_control_redraws_the_path():
    fig = flatness_explorer()
    eight = np.array(fig.path_line.get_data())
    fig.set(curve="ellipse")
    ellipse = np.array(fig.path_line.get_data())
    assert not np.allclose(eight, ellipse)
    x, y = ellipse
    np.testing.assert_allclose((x / 2.0) ** 2 + (y / 1.2) ** 2, 1.0, atol=1e-12)


def test_size_control_scales_the_path_and_speed_but_not_the_turn_rate():
    fig = flatness_explorer()
    x1 = np.array(fig.path_line.get_data())
    V1, w1 = fig.frame["V"], fig.frame["omega"]
    fig.set(size=1.0)
    np.testing.assert_allclose(np.array(fig.path_line.get_data()), x1 / 2, atol=1e-12)
    assert fig.frame["V"] == pytest.approx(V1 / 2)
    assert fig.frame["omega"] == pytest.approx(w1)  # omega is scale-free
    assert fig.circle.get_radius() == pytest.approx(fig.frame["V"] / abs(w1))


def test_straight_moment_hides_the_circle_and_says_infinite_radius():
    fig = flatness_explorer(t=10.0)  # the crossing of the figure eight: an inflection
    assert abs(fig.frame["omega"]) < 1e-9
    assert not fig.circle.get_visible() and fig.arrow.get_visible()
    assert "straight (infinite radius)" in fig.readout.value
    assert "straight (infinite radius)" in fig.ax.get_title()
    fig.set(t=11.0)
    assert fig.circle.get_visible()


def test_quadrant_remark_when_the_robot_heads_left():
    fig = flatness_explorer(t=10.0)  # xd < 0 here
    xd, yd = fig.frame["vel"]
    assert xd < 0
    assert f"{np.arctan(yd / xd):+.3f} rad, off by π" in fig.readout.value
    assert abs(fig.frame["theta"]) > np.pi / 2


def test_stop_shows_a_message_and_hides_arrow_and_circle():
    fig = flatness_explorer(curve="cycloid (stops)", t=10.0)
    assert fig.message.get_visible() and "V = 0" in fig.message.get_text()
    assert "undefined" in fig.readout.value
    assert not fig.arrow.get_visible() and not fig.circle.get_visible()
    fig.set(t=5.0)
    assert not fig.message.get_visible() and fig.arrow.get_visible()


def test_zero_size_means_no_motion_and_a_message():
    fig = flatness_explorer(size=0.0)
    assert fig.message.get_visible() and "standing still" in fig.message.get_text()


def test_figure_is_updated_in_place_not_rebuilt():
    fig = flatness_explorer()
    mpl_fig, circle, arrow = fig.fig, fig.circle, fig.arrow
    fig.set(t=5.0, curve="ellipse", size=1.5)
    assert fig.fig is mpl_fig and fig.circle is circle and fig.arrow is arrow
    assert fig.throttle.draws == 1  # set() changes all three, then draws once


def test_extreme_values_never_raise():
    fig = flatness_explorer()
    for curve in CURVES:
        fig.set(curve=curve)
        for name in ("t", "size"):
            c = fig.controls[name]
            for v in (c.min, c.max, c.min):
                c.value = v
    assert fig.message.get_visible()  # size 0 at the end: nothing moves
    assert fig.image.value[:4] == b"\x89PNG"


def test_unknown_curve_is_named():
    with pytest.raises(ValueError, match="`curve` must be one of"):
        flatness_explorer_frame("spiral", 1.0, 1.0)


def test_static_form_has_an_image_and_a_scrubbable_animation(monkeypatch):
    monkeypatch.setenv("TRAJGEN_STATIC", "1")
    fig = flatness_explorer()
    page = fig._repr_mimebundle_()["text/html"]
    assert page.count("data:image/png;base64,") == 1 + fig.static_frames
    assert 'type="range"' in page and "t = 0" in page and f"t = {PERIOD:g}" in page
    assert 'alt="Left: a figure-eight' in page


# -- a curve drawn by hand -------------------------------------------------------------------


def _arc(n=120, radius=2.0, jitter=0.0, seed=0):
    """Half a circle, drawn unevenly fast (as a hand does), optionally with jitter [m]."""
    u = np.linspace(0.0, 1.0, n)
    a = np.pi * (u + 0.15 * np.sin(2 * np.pi * u))
    pts = radius * np.column_stack([-np.cos(a), np.sin(a)])
    return pts + np.random.default_rng(seed).normal(0.0, jitter, pts.shape)


def test_a_stroke_becomes_a_flat_output_timed_by_its_arc_length():
    R = 2.0
    d = fit_stroke(_arc(radius=R), tolerance=0.01)
    assert d.rms <= 0.01
    # times are proportional to the length drawn so far, over the whole period
    s = np.r_[0.0, np.cumsum(np.hypot(*np.diff(d.points, axis=0).T))]
    np.testing.assert_allclose(d.times, PERIOD * s / s[-1])
    # so the robot drives at about constant speed: the half circle's length over the period
    f = flatness_explorer_frame(curve=DRAWN, t=10.0, drawn=d)
    inner = (f["series"]["t"] > 2) & (f["series"]["t"] < 18)
    V, omega = f["series"]["V"][inner], f["series"]["omega"][inner]
    np.testing.assert_allclose(V, np.pi * R / PERIOD, rtol=0.02)
    # a circle of radius R turned at speed V: omega = -V/R (clockwise, drawn left to right);
    # the smoothing allowed by the tolerance tightens the circle by a few per cent at most
    np.testing.assert_allclose(omega, -V / R, rtol=0.05)
    assert f["status"] == "turning" and f["radius"] == pytest.approx(R, rel=0.05)


def test_a_stroke_in_whole_pixels_is_smoothed_but_keeps_its_shape():
    # As drawn with a mouse: positions on a grid of pixels, 50 px per metre here; the figure's
    # tolerance is one pixel.
    R, px = 2.0, 0.02
    pts = np.round(_arc(radius=R) / px) * px
    d = fit_stroke(pts, tolerance=px)
    t = np.linspace(2.0, 18.0, 200)
    p, v, a = d(t)
    np.testing.assert_allclose(np.hypot(*p.T), R, atol=2 * px)  # still the circle
    _, V, omega = lesson_flat_to_state_input(v[:, 0], v[:, 1], a[:, 0], a[:, 1])
    np.testing.assert_allclose(np.abs(omega), V / R, rtol=0.15)  # the grid does not reach omega


def test_repeated_points_are_dropped_and_too_short_strokes_refused():
    pts = np.repeat(_arc(n=30), 3, axis=0)  # a hand resting: the same point three times
    assert len(fit_stroke(pts).points) == 30
    with pytest.raises(ValueError, match="at least 8 distinct points; got 2"):
        fit_stroke([[0.0, 0.0]] * 5 + [[1.0, 0.0]] * 5)
    with pytest.raises(ValueError, match="at least 0.5 m long; got 0.09 m"):
        fit_stroke(np.column_stack([np.linspace(0, 0.09, 20), np.zeros(20)]))
    with pytest.raises(ValueError, match="`tolerance` must be positive; got 0"):
        fit_stroke(_arc(), tolerance=0)


def test_the_drawn_curve_needs_a_drawing():
    with pytest.raises(ValueError, match="`drawn` must be given"):
        flatness_explorer_frame(curve=DRAWN)
