"""Chapter 5's pipeline explorer: the homework spec, its numbers and its controls."""

import numpy as np
import pytest
from scipy.interpolate import CubicHermiteSpline

from trajgen import plan_unicycle
from trajgen.widgets import pipeline_explorer
from trajgen.widgets.models.pipeline_explorer import pipeline_explorer_frame


def test_model_reproduces_the_homework_numbers():
    f = pipeline_explorer_frame(0.5, -90.0, 15.0)
    ax, ay = f["coeffs"]
    np.testing.assert_allclose(ax, [0, 0, 1 / 15, -2 / 675], atol=1e-12)
    np.testing.assert_allclose(ay, [0, -0.5, 1 / 6, -1 / 135], atol=1e-12)
    m = f["mid"]
    assert m["t"] == 7.5
    assert m["V"] == pytest.approx(np.sqrt(13) / 4, abs=1e-12)
    assert m["theta"] == pytest.approx(0.982794, abs=1e-6)
    assert m["omega"] == pytest.approx(0, abs=1e-12)
    pk = f["peaks"]
    assert pk["V"] == pytest.approx(np.sqrt(13) / 4, abs=1e-9) and pk["t_V"] == pytest.approx(7.5)
    assert pk["omega"] == pytest.approx(1.569, abs=5e-4)
    assert min(abs(pk["t_omega"] - 1.4), abs(pk["t_omega"] - 13.6)) < 0.05
    s = f["series"]
    assert s["omega"][0] == pytest.approx(4 / 15) and s["omega"][-1] == pytest.approx(-4 / 15)
    assert f["message"] == ""


def test_path_is_scipys_hermite_cubic_through_the_flat_conditions():
    f = pipeline_explorer_frame(0.8, 30.0, 12.0)
    s = f["series"]
    v = 0.8 * np.array([np.cos(np.radians(30)), np.sin(np.radians(30))])
    hx = CubicHermiteSpline([0, 12], [0, 5], [v[0], v[0]])
    hy = CubicHermiteSpline([0, 12], [0, 5], [v[1], v[1]])
    np.testing.assert_allclose(s["x"], hx(s["t"]), atol=1e-12)
    np.testing.assert_allclose(s["y"], hy(s["t"]), atol=1e-12)


def test_default_figure_reads_out_the_midpoint_and_the_violations():
    fig = pipeline_explorer()
    r = fig.readout.value
    assert "V = <b>0.901 m/s</b>" in r and "θ = <b>0.983 rad</b>" in r
    assert "ω = <b>0.000 rad/s</b>" in r
    assert "peak |ω| = 1.569 rad/s" in r and r.count("exceeds") == 2
    assert not fig.message.get_visible()
    np.testing.assert_allclose(fig.mid_dot.get_xydata()[0], [2.5, 2.5], atol=1e-12)


def _line(fig, name):
    return np.array(getattr(fig, name).get_data(), dtype=float)


@pytest.mark.parametrize("control, value", [("V", 1.0), ("theta_deg", 0.0), ("T", 25.0)])
def test_each_control_replans_path_and_profiles(control, value):
    fig = pipeline_explorer()
    png, readout = fig.image.value, fig.readout.value
    path, speed = _line(fig, "path_line"), _line(fig, "v_line")
    fig.set(**{control: value})
    p = fig.params
    th = np.radians(p["theta_deg"])
    ref = plan_unicycle((0, 0, th, p["V"]), (5, 5, th, p["V"]), p["T"]).sample(401)
    np.testing.assert_allclose(_line(fig, "path_line"), [ref.x, ref.y], atol=1e-12)
    np.testing.assert_allclose(_line(fig, "v_line"), [ref.t, ref.V], atol=1e-12)
    np.testing.assert_allclose(_line(fig, "w_line"), [ref.t, ref.omega], atol=1e-12)
    assert not np.allclose(_line(fig, "path_line"), path) or control == "T"
    assert not np.array_equal(_line(fig, "v_line"), speed)
    assert fig.image.value != png and fig.readout.value != readout
    # one time axis for every T, so that a longer T shows as the same profile stretched
    assert fig.ax_v.get_xlim() == fig.ax_w.get_xlim() == (0.0, fig.controls["T"].max)


def test_heading_control_turns_the_end_robots():
    fig = pipeline_explorer()
    tip = fig.start_robot.get_xy()[0]  # nose of the marker
    assert tip[1] < 0 and abs(tip[0]) < 1e-9  # facing -y
    fig.set(theta_deg=0.0)
    tip = fig.start_robot.get_xy()[0]
    assert tip[0] > 0 and abs(tip[1]) < 1e-9  # facing +x


def test_longer_horizon_changes_the_path_too():
    # The end speeds are fixed in m/s, so T changes the shape, not only the clock (cf. chapter 6).
    a = pipeline_explorer_frame(0.5, -90.0, 15.0)["series"]
    b = pipeline_explorer_frame(0.5, -90.0, 30.0)["series"]
    assert b["y"].min() < a["y"].min() - 0.1


def test_zero_end_speed_shows_a_message_but_draws_the_straight_path():
    fig = pipeline_explorer(V=0.0)
    assert fig.message.get_visible() and "V = 0 at both ends" in fig.message.get_text()
    assert "undefined" in fig.readout.value
    x, y = _line(fig, "path_line")
    np.testing.assert_allclose(x, y, atol=1e-12)  # rest to rest: the straight diagonal
    _, w = _line(fig, "w_line")
    assert np.isnan(w[0]) and np.isnan(w[-1]) and np.allclose(w[1:-1], 0, atol=1e-9)
    fig.set(V=0.05)
    assert not fig.message.get_visible()


@pytest.mark.parametrize("theta_deg", [-135.0, -130.0])
def test_heading_away_from_the_goal_is_a_hairpin_with_a_message(theta_deg):
    fig = pipeline_explorer(theta_deg=theta_deg)
    assert fig.message.get_visible() and "Hairpin" in fig.message.get_text()
    assert "Hairpin" in fig.readout.value
    # the speed really does (nearly) vanish: sample densely with the reference
    th = np.radians(theta_deg)
    t = np.linspace(0, 15, 20001)
    v = plan_unicycle((0, 0, th, 0.5), (5, 5, th, 0.5), 15).flat(t, 1)
    assert np.hypot(v[:, 0], v[:, 1]).min() < 0.05 * 0.5


@pytest.mark.parametrize("T", [0.0, 0.2])
def test_tiny_horizon_shows_a_message(T):
    fig = pipeline_explorer()
    fig.set(T=T)
    assert fig.message.get_visible() and "too short" in fig.readout.value
    assert len(fig.path_line.get_data()[0]) == 0


def test_figure_is_updated_in_place_not_rebuilt():
    fig = pipeline_explorer()
    mpl_fig, line, robot = fig.fig, fig.path_line, fig.start_robot
    fig.set(V=1.2, theta_deg=45, T=9)
    assert fig.fig is mpl_fig and fig.path_line is line and fig.start_robot is robot
    assert fig.throttle.draws == 1  # set() changes all three, then draws once


def test_extreme_values_never_raise():
    fig = pipeline_explorer()
    shown = []
    for c in fig.controls.values():
        for v in (c.min, c.max):
            c.value = v
            shown.append(fig.message.get_visible())
    # hairpins: heading straight away from the goal at speed
    fig.set(V=1.5, theta_deg=-135, T=40)
    fig.set(V=1.5, theta_deg=-135, T=0.5)
    assert any(shown)  # V = 0 and T = 0 were among them
    assert fig.image.value[:4] == b"\x89PNG"


def test_static_form_has_an_image_and_a_scrubbable_animation(monkeypatch):
    monkeypatch.setenv("TRAJGEN_STATIC", "1")
    fig = pipeline_explorer()
    page = fig._repr_mimebundle_()["text/html"]
    assert page.count("data:image/png;base64,") == 1 + fig.static_frames
    assert 'type="range"' in page and "T = 5" in page and "T = 40" in page
    assert 'alt="Left: the planned path' in page
