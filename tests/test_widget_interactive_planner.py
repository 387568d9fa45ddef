"""Chapter 8's interactive planner: every control changes what the figure shows."""

import numpy as np
import pytest

from trajgen import (
    NoMotionError,
    ViaPointError,
    check_limits,
    plan_unicycle,
    required_stretch,
    retime,
)
from trajgen.widgets import interactive_planner
from trajgen.widgets.models import interactive_planner as model
from trajgen.widgets.models.interactive_planner import N_FRAMES, interactive_planner_frame

HOMEWORK = dict(start_x=0, start_y=0, start_theta=-90, start_V=0.5)
HOMEWORK.update(goal_x=5, goal_y=5, goal_theta=-90, goal_V=0.5, T=15)


def test_model_reproduces_the_homework_numbers():
    f = interactive_planner_frame(**HOMEWORK)
    traj = f["traj"]
    np.testing.assert_allclose(traj.ax, [0, 0, 1 / 15, -2 / 675], atol=1e-12)
    np.testing.assert_allclose(traj.ay, [0, -1 / 2, 1 / 6, -1 / 135], atol=1e-12)
    r = f["report"]
    assert r.peak_V == pytest.approx(np.sqrt(13) / 4, rel=1e-9)
    assert r.t_peak_V == pytest.approx(7.5, abs=1e-6)
    assert r.peak_omega == pytest.approx(1.569, abs=1e-3)
    assert not r.feasible and f["stretch"] == pytest.approx(1.802776, abs=1e-6)
    # the chapter-6 claim: the stretch fixes both limits on the same path
    slow = check_limits(retime(traj, f["stretch"]), 0.5, 1.0)
    assert slow.feasible and slow.peak_omega == pytest.approx(0.870, abs=1e-3)


def test_drive_frames_walk_the_robot_from_start_to_goal():
    first = interactive_planner_frame(**HOMEWORK, drive=0)["now"]
    last = interactive_planner_frame(**HOMEWORK, drive=N_FRAMES - 1)["now"]
    np.testing.assert_allclose(first[:4], [0, 0, 0, -np.pi / 2], atol=1e-12)
    np.testing.assert_allclose(first[4:], [0.5, 4 / 15], atol=1e-12)  # V, omega at the start
    np.testing.assert_allclose(last[:4], [15, 5, 5, -np.pi / 2], atol=1e-9)
    mid = interactive_planner_frame(**HOMEWORK, drive=(N_FRAMES - 1) / 2)
    s = plan_unicycle((0, 0, -np.pi / 2, 0.5), (5, 5, -np.pi / 2, 0.5), 15).evaluate(mid["now"][0])
    np.testing.assert_allclose(mid["now"][1:], [s.x, s.y, s.theta, s.V, s.omega], atol=1e-12)


def test_default_figure_shows_the_homework_plan_as_infeasible():
    fig = interactive_planner()
    segs = fig.path.get_segments()
    assert len(segs) == 300
    np.testing.assert_allclose(segs[0][0], [0, 0], atol=1e-12)
    np.testing.assert_allclose(segs[-1][1], [5, 5], atol=1e-12)
    assert "infeasible" in fig.readout.value and "k = 1.803" in fig.readout.value
    assert "0.901 m/s" in fig.readout.value and "1.569 rad/s" in fig.readout.value
    colours = {tuple(np.round(c, 3)) for c in fig.path.get_colors()}
    assert len(colours) == 2  # some of the path is within the limits and some is not
    assert fig.image.value[:8] == b"\x89PNG\r\n\x1a\n"


def test_drive_moves_the_robot_and_the_time_markers():
    fig = interactive_planner()
    xy, png = fig.robot.get_xy().copy(), fig.image.value
    fig.set(drive=10)
    t = 15 * 10 / (N_FRAMES - 1)
    assert not np.allclose(fig.robot.get_xy(), xy)
    assert fig.now_V.get_xdata()[0] == pytest.approx(t)
    assert fig.dot_w.get_xdata()[0] == pytest.approx(t)
    s = fig.frame["traj"].evaluate(t)
    assert fig.dot_V.get_ydata()[0] == pytest.approx(s.V)
    assert np.mean(fig.robot.get_xy()[:4], axis=0) == pytest.approx([s.x, s.y], abs=0.2)
    assert f"t = {t:.2f} s" in fig.readout.value and fig.image.value != png


@pytest.mark.parametrize(
    "control, value",
    [
        ("start_x", -1.0),
        ("start_y", 1.0),
        ("start_theta", 0.0),
        ("start_V", 1.0),
        ("goal_x", 3.0),
        ("goal_y", 2.0),
        ("goal_theta", 90.0),
        ("goal_V", 0.2),
    ],
)
def test_each_pose_control_replans_the_path(control, value):
    fig = interactive_planner()
    before = fig.path.get_segments()[150].copy()
    fig.set(**{control: value})
    p = fig.params
    traj = plan_unicycle(
        (p["start_x"], p["start_y"], np.deg2rad(p["start_theta"]), p["start_V"]),
        (p["goal_x"], p["goal_y"], np.deg2rad(p["goal_theta"]), p["goal_V"]),
        p["T"],
    )
    seg = fig.path.get_segments()
    t = np.linspace(0, p["T"], 301)
    np.testing.assert_allclose(np.array([s[0] for s in seg]), traj.flat(t[:-1]), atol=1e-12)
    assert not np.allclose(seg[150], before)
    np.testing.assert_allclose(fig.line_V.get_ydata(), traj.evaluate(t).V, atol=1e-12)


def test_longer_T_lowers_speed_and_turn_rate_until_feasible():
    fig = interactive_planner()
    peaks = []
    for T in (10.0, 15.0, 20.0, 40.0):
        fig.set(T=T)
        r = fig.frame["report"]
        peaks.append((r.peak_V, r.peak_omega))
        assert fig.line_V.get_xdata()[-1] == pytest.approx(T)
        assert fig.lim_V.get_xdata()[-1] == pytest.approx(T)
    peak_V, peak_w = np.array(peaks).T
    assert np.all(np.diff(peak_V) < 0) and np.all(np.diff(peak_w) < 0)
    assert fig.frame["report"].feasible and "feasible</b>: both limits hold" in fig.readout.value
    bad = {tuple(np.round(c, 3)) for c in fig.path.get_colors()}
    assert len(bad) == 1  # all blue


def test_limit_sliders_move_the_dashed_lines_and_the_verdict():
    fig = interactive_planner()
    fig.set(v_max=1.0)
    assert fig.lim_V.get_ydata()[0] == pytest.approx(1.0)
    assert "V_max = 1: ok" in fig.readout.value and "ω_max = 1: over" in fig.readout.value
    fig.set(omega_max=2.0)
    np.testing.assert_allclose(np.asarray(fig.lim_w.get_ydata())[[0, 3]], [2.0, -2.0])
    assert "feasible</b>" in fig.readout.value and "infeasible" not in fig.readout.value
    traj = fig.frame["traj"]
    assert fig.frame["stretch"] == pytest.approx(required_stretch(traj, 1.0, 2.0)) == 1.0


def test_via_toggle_bends_the_path_through_the_point():
    fig = interactive_planner()
    assert fig.controls["via_x"].disabled
    assert len(fig.via_mark.get_offsets()) == 0
    fig.set(via=True)
    assert not fig.controls["via_x"].disabled
    assert len(fig.via_mark.get_offsets()) == 1
    pts = np.array([s[0] for s in fig.path.get_segments()])
    assert np.min(np.linalg.norm(pts - [3.0, 1.5], axis=1)) < 0.05
    assert "via point is passed at t =" in fig.readout.value
    fig.set(via_x=2.0, via_y=-1.0)
    traj = fig.frame["traj"]
    np.testing.assert_allclose(traj.flat(traj.breaks[1]), [2.0, -1.0], atol=1e-12)
    np.testing.assert_allclose(fig.via_mark.get_offsets()[0], [2.0, -1.0])
    fig.set(via=False)
    assert len(fig.frame["traj"].breaks) == 2


def test_zero_end_speed_shows_the_singularity_and_keeps_the_path():
    fig = interactive_planner()
    fig.set(start_V=0.0)
    assert fig.message.get_visible() and "singularity" in fig.message.get_text()
    assert "V = 0 at the start" in fig.readout.value and "undefined" in fig.readout.value
    assert len(fig.path.get_segments()) == 300
    assert np.isnan(fig.line_w.get_ydata()[0])  # omega is not drawn where it is undefined
    fig.set(goal_V=0.0)
    assert "the start and the goal" in fig.message.get_text()
    fig.set(start_V=0.5, goal_V=0.5)
    assert not fig.message.get_visible()


def test_start_equal_to_goal_at_rest_is_a_message_not_a_traceback():
    fig = interactive_planner()
    fig.set(start_V=0.0, goal_V=0.0, goal_x=0.0, goal_y=0.0)
    assert fig.message.get_visible() and "never moves" in fig.message.get_text()
    assert len(fig.path.get_segments()) == 0 and not fig.robot.get_visible()
    assert "never moves" in fig.readout.value


def test_a_reversing_plan_reports_the_stop_in_the_middle():
    fig = interactive_planner()
    fig.set(start_theta=180.0, goal_theta=0.0, start_y=5.0, start_V=1.0, goal_V=1.0)
    assert fig.frame["singular"] == "interior"
    assert "drops to zero at t =" in fig.message.get_text()


@pytest.mark.parametrize("T", [0.0, 0.1])
def test_tiny_duration_shows_a_message_instead_of_raising(T):
    fig = interactive_planner()
    fig.set(T=T)
    assert fig.message.get_visible() and "too short" in fig.message.get_text()
    assert "too short" in fig.readout.value
    assert len(fig.path.get_segments()) == 0 and not fig.robot.get_visible()
    fig.set(T=15.0)
    assert not fig.message.get_visible() and fig.robot.get_visible()


def test_via_on_the_start_is_a_message():
    fig = interactive_planner(via=True)
    fig.set(via_x=0.0, via_y=0.0)
    assert "via point sits on the start" in fig.message.get_text()


def test_figure_is_updated_in_place_not_rebuilt():
    fig = interactive_planner()
    mpl_fig, path, robot = fig.fig, fig.path, fig.robot
    fig.set(T=20.0, drive=5, via=True)
    assert fig.fig is mpl_fig and fig.path is path and fig.robot is robot
    assert len(fig.fig.axes) == 3


def test_extreme_values_never_raise():
    fig = interactive_planner(via=True)
    for name, c in fig.controls.items():
        values = (False, True) if name == "via" else (c.min, c.max)
        for v in values:
            c.value = v
            assert fig.image.value[:4] == b"\x89PNG"
    fig.set(start_x=0, start_y=0, goal_x=0, goal_y=0, via_x=0, via_y=0, start_V=0, goal_V=0)
    assert fig.message.get_visible()


def test_static_form_scrubs_the_drive(monkeypatch):
    monkeypatch.setenv("TRAJGEN_STATIC", "1")
    fig = interactive_planner()
    page = fig._repr_mimebundle_()["text/html"]
    assert page.count("data:image/png;base64,") == 1 + N_FRAMES
    assert 'aria-label="drive"' in page and "t = 15.0 s" in page  # time, not frame
    assert 'alt="Left: the floor' in page
    assert fig.params["drive"] == 0  # the live figure is left as the controls say


def test_model_catches_the_plan_errors_by_class_not_by_message(monkeypatch):
    """The friendly messages follow the exception class, whatever the library's text says."""
    for exc, shown in ((NoMotionError, "never moves"), (ViaPointError, "via point sits on")):

        def fail(*args, exc=exc, **kwargs):
            raise exc("reworded library message")

        monkeypatch.setattr(model, "plan_unicycle", fail)
        model.plan.cache_clear()
        f = interactive_planner_frame(**HOMEWORK)
        assert shown in f["message"] and f["traj"] is None
    model.plan.cache_clear()
    monkeypatch.undo()
    # any other ValueError is shown as the library words it
    f = model.plan((0, 0, 0, 1), (1, 0, 0, -1), 15.0, None, 0.5, 1.0)
    assert f["message"] == "`goal` speed V must be >= 0 (no reversing); got -1.0"


def test_the_planner_uses_the_librarys_stretch_and_masking():
    f = interactive_planner_frame(**HOMEWORK)
    traj = f["traj"]
    assert f["stretch"] == required_stretch(traj, 0.5, 1.0) == f["report"].stretch
    rest = interactive_planner_frame(**{**HOMEWORK, "start_V": 0.0})
    s = rest["traj"].evaluate(rest["t"], at_rest="nan")
    np.testing.assert_array_equal(rest["omega"], s.omega)
    assert np.isnan(rest["omega"][0]) and np.isfinite(rest["omega"][1:]).all()
    assert rest["V"][0] < 1e-12  # rounding noise, well under the V_SINGULAR that masks it


def test_sliders_start_at_the_models_defaults():
    fig = interactive_planner()
    for name, value in model.DEFAULTS.items():
        assert fig.controls[name].value == value, name
    assert model.DEFAULTS["via_x"] == 3.0 and model.DEFAULTS["via_y"] == 1.5
    # so the model called with no arguments draws what the untouched figure draws
    f = interactive_planner_frame(via=True)
    fig.set(via=True)
    np.testing.assert_array_equal(fig.frame["x"], f["x"])
