"""Chapter 1's boundary-conditions figure: the trajectory honours both poses and speeds."""

import numpy as np
import pytest
from scipy.interpolate import CubicHermiteSpline

from trajgen import plan_unicycle
from trajgen.widgets import boundary_conditions
from trajgen.widgets.models.boundary_conditions import N_TICKS, boundary_conditions_frame


def _pose(p, end):
    return (p[f"{end}_x"], p[f"{end}_y"], np.radians(p[f"{end}_theta"]), p[f"{end}_V"])


def test_default_is_the_homework_spec_and_meets_all_eight_conditions():
    f = boundary_conditions_frame()
    a = f["achieved"]
    want = {"x0": 0, "y0": 0, "theta0": -np.pi / 2, "V0": 0.5}
    want |= {"xT": 5, "yT": 5, "thetaT": -np.pi / 2, "VT": 0.5}
    for key, value in want.items():
        assert a[key] == pytest.approx(value, abs=1e-12), key
    # The lesson's midpoint numbers (chapter 5): V(7.5) = sqrt(13)/4 is also the peak speed.
    assert f["peak_V"] == pytest.approx(np.sqrt(13) / 4, abs=1e-9)


def test_curve_is_the_cubic_hermite_interpolant_of_each_coordinate():
    f = boundary_conditions_frame(
        start_x=-3,
        start_y=1,
        start_theta=30,
        start_V=1.2,
        goal_x=4,
        goal_y=-2,
        goal_theta=135,
        goal_V=0.3,
        T=8,
    )
    t = f["t"]
    for coord, k in (("x", 0), ("y", 1)):
        p0, pT = f["start"], f["goal"]
        trig = np.cos if k == 0 else np.sin
        ref = CubicHermiteSpline([0, 8], [p0[k], pT[k]], [p0[3] * trig(p0[2]), pT[3] * trig(pT[2])])
        np.testing.assert_allclose(f[coord], ref(t), atol=1e-12)


def test_clock_ticks_are_equal_time_steps():
    f = boundary_conditions_frame(T=12.0)
    traj = plan_unicycle(f["start"], f["goal"], 12.0)
    np.testing.assert_allclose(f["ticks"], traj.flat(np.linspace(0, 12, N_TICKS + 1)))


def test_default_figure_draws_the_curve_arrows_and_readout():
    fig = boundary_conditions()
    x, y = fig.curve.get_data()
    assert (x[0], y[0]) == pytest.approx((0, 0)) and (x[-1], y[-1]) == pytest.approx((5, 5))
    start, tip = fig.arrows["start"].get_position(), fig.arrows["start"].xy
    assert np.arctan2(tip[1] - start[1], tip[0] - start[0]) == pytest.approx(-np.pi / 2)
    assert fig.readout.value.count("<td>-90.0°</td>") == 4  # asked and achieved, both ends
    assert "peak speed on the way 0.901" in fig.readout.value
    assert fig.image.value[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    "control, value",
    [
        ("start_x", -3.0),
        ("start_y", 2.0),
        ("start_theta", 45.0),
        ("start_V", 1.5),
        ("goal_x", -1.0),
        ("goal_y", -4.0),
        ("goal_theta", 180.0),
        ("goal_V", 0.1),
        ("T", 6.0),
    ],
)
def test_each_control_redraws_the_curve_that_honours_it(control, value):
    fig = boundary_conditions()
    png, readout = fig.image.value, fig.readout.value
    fig.set(**{control: value})
    p = fig.params
    traj = plan_unicycle(_pose(p, "start"), _pose(p, "goal"), p["T"])
    x, y = fig.curve.get_data()
    t, xt = fig.line_x.get_data()
    np.testing.assert_allclose(np.column_stack([x, y]), traj.flat(t), atol=1e-12)
    np.testing.assert_allclose(xt, x)
    _, V = fig.line_v.get_data()
    np.testing.assert_allclose(V, np.hypot(*traj.flat(t, 1).T), atol=1e-12)
    assert t[-1] == pytest.approx(p["T"])
    # The velocity at each end is the asked speed along the asked heading.
    v0, vT = traj.flat(np.array([0.0, p["T"]]), 1)
    for v, end in ((v0, "start"), (vT, "goal")):
        _, _, th, speed = _pose(p, end)
        np.testing.assert_allclose(v, speed * np.array([np.cos(th), np.sin(th)]), atol=1e-12)
    assert fig.image.value != png and fig.readout.value != readout


@pytest.mark.parametrize("end", ["start", "goal"])
def test_heading_controls_turn_the_arrow_and_the_robot(end):
    fig = boundary_conditions()
    robot = fig.robots[end].get_xy().copy()
    fig.set(**{f"{end}_theta": 30.0})
    a, b = fig.arrows[end].get_position(), fig.arrows[end].xy
    assert np.degrees(np.arctan2(b[1] - a[1], b[0] - a[0])) == pytest.approx(30.0)
    assert not np.allclose(fig.robots[end].get_xy(), robot)


def test_figure_is_updated_in_place_not_rebuilt():
    fig = boundary_conditions()
    mpl_fig, curve, arrow = fig.fig, fig.curve, fig.arrows["goal"]
    fig.set(goal_x=-2.0, T=20.0)
    assert fig.fig is mpl_fig and fig.curve is curve and fig.arrows["goal"] is arrow
    assert len(fig.fig.axes) == 3


def test_start_equal_to_goal_at_rest_shows_a_message():
    fig = boundary_conditions(goal_x=0.0, goal_y=0.0, start_V=0.0, goal_V=0.0)
    assert fig.message.get_visible() and "Start equals goal" in fig.message.get_text()
    assert "Start equals goal" in fig.readout.value
    assert np.all(np.isnan(fig.curve.get_data()[0]))
    fig.set(goal_V=0.5)  # a speed at one end: now there is a (looping) motion to draw
    assert not fig.message.get_visible()
    assert np.all(np.isfinite(fig.curve.get_data()[0]))


def test_zero_speed_at_an_end_notes_the_heading_is_not_imposed():
    fig = boundary_conditions(start_V=0.0)
    assert not fig.message.get_visible()
    assert "<td>undefined</td>" in fig.readout.value and "V = 0 at the start" in fig.readout.value


def test_doubling_back_is_noted_as_a_cusp():
    f = boundary_conditions_frame(goal_x=0.0, goal_y=0.0)  # same place, heading south, 0.5 m/s
    v, t = f["slowest"]
    assert v == pytest.approx(0, abs=1e-7)
    # x stays 0; ydot = -1/2 + t/5 - t^2/75 vanishes first at t = 37.5 (1/5 - sqrt(1/25 - 2/75)).
    assert t == pytest.approx(37.5 * (0.2 - np.sqrt(0.04 - 2 / 75)), rel=1e-9)
    traj = plan_unicycle(f["start"], f["goal"], f["T"])
    assert np.hypot(*traj.flat(t, 1)) == pytest.approx(0, abs=1e-7)
    assert any("cusp" in n for n in f["notes"])


@pytest.mark.parametrize("T", [0.0, 0.3])
def test_tiny_horizon_shows_a_message(T):
    fig = boundary_conditions(T=T)
    assert fig.message.get_visible() and "too short" in fig.readout.value


def test_extreme_values_never_raise():
    fig = boundary_conditions()
    for c in fig.controls.values():
        for v in (c.min, c.max):
            c.value = v
        assert fig.image.value[:4] == b"\x89PNG"
    fig.set(start_x=0, start_y=0, goal_x=0, goal_y=0, start_V=0, goal_V=0, T=10)
    assert fig.message.get_visible()


def test_static_form_has_an_image_and_a_scrubbable_animation(monkeypatch):
    monkeypatch.setenv("TRAJGEN_STATIC", "1")
    fig = boundary_conditions()
    page = fig._repr_mimebundle_()["text/html"]
    assert 'class="tg-frame"' in page and 'type="range"' in page
    assert page.count("data:image/png;base64,") >= 1 + 2
    assert "start_theta = " in page and 'alt="Left, the floor' in page
