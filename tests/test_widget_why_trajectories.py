"""Chapter 0's figure: the polyline brakes to zero at every corner, the smooth drive keeps going."""

import ipywidgets as W
import numpy as np
import pytest
from scipy.interpolate import make_interp_spline

from trajgen import V_SINGULAR, flat_to_state_input
from trajgen.widgets import why_trajectories
from trajgen.widgets.models.why_trajectories import (
    N_FRAMES,
    T_TOTAL,
    WAYPOINTS,
    polyline_schedule,
    polyline_state,
    smooth_state,
    smooth_trajectory,
    why_trajectories_frame,
)

W4 = np.array(WAYPOINTS)


def test_polyline_stops_at_every_interior_corner_and_turns_in_place():
    sched = polyline_schedule()
    assert sched["corner_times"].shape == (len(W4) - 2, 2)
    for k, (a, b) in enumerate(sched["corner_times"]):
        t = np.linspace(a, b, 21)
        s = polyline_state(t)
        np.testing.assert_allclose(s["V"], 0, atol=1e-12)  # standing still...
        np.testing.assert_allclose(s["x"], W4[k + 1, 0])
        np.testing.assert_allclose(s["y"], W4[k + 1, 1])
        turn = s["theta"][-1] - s["theta"][0]  # ...while the heading swings by the corner angle
        d = np.diff(W4, axis=0)
        want = np.angle(np.exp(1j * (np.arctan2(*d[k + 1, ::-1]) - np.arctan2(*d[k, ::-1]))))
        assert turn == pytest.approx(want, abs=1e-12)
        assert abs(s["omega"][10]) > 0.5


def test_polyline_runs_are_straight_rest_to_rest_and_total_T():
    sched = polyline_schedule()
    assert sched["breaks"][-1] == pytest.approx(T_TOTAL)
    t = np.linspace(0, T_TOTAL, 2001)
    s = polyline_state(t)
    assert s["V"].min() >= 0
    # Distance covered = the polyline's length (integrate the speed).
    length = np.hypot(*np.diff(W4, axis=0).T).sum()
    assert np.trapezoid(s["V"], t) == pytest.approx(length, rel=1e-5)
    np.testing.assert_allclose(polyline_state([0.0, T_TOTAL])["V"], 0, atol=1e-12)


def test_smooth_drive_is_the_clamped_quintic_spline_and_keeps_its_speed():
    pp = smooth_trajectory()
    knots = pp.breaks
    oracle = make_interp_spline(knots, W4, k=5, bc_type=([(1, [0, 0]), (2, [0, 0])],) * 2)
    t = np.linspace(0, T_TOTAL, 401)
    np.testing.assert_allclose(smooth_state(t)["x"], oracle(t)[:, 0], atol=1e-9)
    np.testing.assert_allclose(pp(knots), W4, atol=1e-12)  # passes every waypoint
    f = why_trajectories_frame()
    V_mean = np.hypot(*np.diff(W4, axis=0).T).sum() / T_TOTAL
    assert np.all(f["corner_V"]["smooth"] > 0.5 * V_mean)
    assert f["min_V_inner"]["smooth"] > 0.5 * V_mean
    np.testing.assert_allclose(f["corner_V"]["polyline"], 0, atol=1e-12)
    assert f["min_V_inner"]["polyline"] == 0


def test_no_side_slip_on_the_smooth_drive():
    t = np.linspace(0.1, T_TOTAL - 0.1, 301)
    s = smooth_state(t)
    v = smooth_trajectory()(t, 1)
    np.testing.assert_allclose(
        v[:, 0] * np.sin(s["theta"]) - v[:, 1] * np.cos(s["theta"]), 0, atol=1e-12
    )


def test_smooth_turn_rate_is_the_flatness_map_and_blank_only_at_rest():
    """omega is the library's flat map; NaN exactly where V < V_SINGULAR (the two ends)."""
    t = np.concatenate([[0.0, 1e-9], np.linspace(0.05, T_TOTAL - 0.05, 201), [T_TOTAL]])
    s = smooth_state(t)
    pp = smooth_trajectory()
    v, a = pp(t, 1), pp(t, 2)
    rest = np.hypot(*v.T) < V_SINGULAR
    assert rest.tolist() == [True, True] + [False] * 201 + [True]
    assert np.isnan(s["omega"][rest]).all()
    _, V, omega = flat_to_state_input(*v[~rest].T, *a[~rest].T)
    np.testing.assert_array_equal(s["omega"][~rest], omega)
    np.testing.assert_array_equal(s["V"][~rest], V)
    assert np.isfinite(s["theta"]).all()  # the robot is still drawn, facing where it moves
    assert why_trajectories_frame(mode="smooth", drive=0)["status"] == "at rest"


def test_controls_are_a_mode_toggle_and_a_play_drive():
    fig = why_trajectories()
    assert isinstance(fig.controls["mode"], W.ToggleButtons)
    play = fig.controls["drive"]
    assert isinstance(play, W.Play) and (play.min, play.max) == (0, N_FRAMES - 1)
    frames = fig.static_values()
    assert frames[0] == 0 and frames[-1] == N_FRAMES - 1 and len(frames) == fig.static_frames
    # The precomputed animation still shows the robot standing at each corner.
    times = np.array(frames) * T_TOTAL / (N_FRAMES - 1)
    for a, b in polyline_schedule()["corner_times"]:
        assert np.any((times > a) & (times < b))


def test_drive_moves_the_robot_and_the_dial():
    fig = why_trajectories()
    robot, needle = fig.robot.get_xy().copy(), np.array(fig.needle.get_data()).copy()
    png = fig.image.value
    fig.set(drive=5)
    t = fig.frame["t"]
    assert t == pytest.approx(5 * T_TOTAL / (N_FRAMES - 1))
    s = polyline_state([t])
    assert not np.allclose(fig.robot.get_xy(), robot)
    np.testing.assert_allclose(fig.robot.get_xy().mean(axis=0), [s["x"][0], s["y"][0]], atol=0.2)
    assert not np.allclose(fig.needle.get_data(), needle)
    assert fig.now_line.get_xdata()[0] == pytest.approx(t)
    assert f"V = {s['V'][0]:.2f} m/s" == fig.dial_text.get_text()
    assert fig.image.value != png


def test_dial_reads_zero_at_a_corner_in_polyline_mode_only():
    fig = why_trajectories()
    a, b = polyline_schedule()["corner_times"][0]
    frame = next(i for i in range(N_FRAMES) if a < i * T_TOTAL / (N_FRAMES - 1) < b)
    fig.set(drive=frame)
    x, y = fig.needle.get_data()
    assert np.arctan2(y[1], x[1]) == pytest.approx(np.pi)  # needle on 0
    assert fig.dial_text.get_text() == "V = 0.00 m/s" and "stopped" in fig.status.get_text()
    fig.set(mode="smooth")
    x, y = fig.needle.get_data()
    assert np.arctan2(y[1], x[1]) < 0.8 * np.pi  # needle well off 0
    assert "rolling" in fig.status.get_text() and "smooth trajectory" in fig.readout.value


def test_mode_toggle_highlights_the_chosen_path():
    fig = why_trajectories()
    assert fig.path_lines["polyline"].get_lw() > fig.path_lines["smooth"].get_lw()
    fig.set(mode="smooth", drive=20)
    assert fig.path_lines["smooth"].get_lw() > fig.path_lines["polyline"].get_lw()
    s = smooth_state([fig.frame["t"]])
    np.testing.assert_allclose(fig.now_dot.get_data()[1], s["V"])


def test_figure_is_updated_in_place_not_rebuilt():
    fig = why_trajectories()
    mpl_fig, robot, needle = fig.fig, fig.robot, fig.needle
    for d in range(0, N_FRAMES, 7):
        fig.set(drive=d, mode="smooth" if d % 2 else "polyline")
    assert fig.fig is mpl_fig and fig.robot is robot and fig.needle is needle
    assert len(fig.fig.axes) == 3


def test_widget_has_a_scrub_slider_linked_to_drive():
    fig = why_trajectories()
    sliders = [w for w in fig.widget.children[1].children if isinstance(w, W.IntSlider)]
    assert len(sliders) == 1 and sliders[0].max == N_FRAMES - 1
    assert fig.widget is fig.widget  # built once
    # It reads the time, not the frame number.
    (clock,) = [w for w in fig.widget.children[1].children if isinstance(w, W.Label)]
    assert not sliders[0].readout and clock.value == "0.0 s"
    fig.set(drive=N_FRAMES - 1)
    assert clock.value == f"{T_TOTAL:.1f} s"


def test_extreme_values_never_raise():
    fig = why_trajectories()
    for mode in ("polyline", "smooth"):
        for d in (0, N_FRAMES - 1, 1, N_FRAMES - 2):
            fig.set(mode=mode, drive=d)
            assert np.isfinite(fig.frame["robot"]["theta"])
            assert not fig.message.get_visible()
    assert fig.frame["robot"]["V"] > 0  # one frame before the end, still rolling
    with pytest.raises(ValueError, match="`mode` must be one of"):
        why_trajectories_frame(mode="teleport")


def test_static_form_animates_both_drives(monkeypatch):
    monkeypatch.setenv("TRAJGEN_STATIC", "1")
    fig = why_trajectories()
    page = fig._repr_mimebundle_()["text/html"]
    assert page.count('class="tg-static"') == 2 and page.count('type="range"') == 2
    assert 'class="tg-still"' not in page  # each animation opens on its default frame, t = 0
    assert page.count('class="tg-frame"') == 2
    assert page.index("Polyline") < page.index("Smooth trajectory")
    assert "t = 12.0 s" in page and 'alt="Left: four waypoints' in page  # time, not frame
    assert fig.controls["mode"].value == "polyline"  # left as it was
