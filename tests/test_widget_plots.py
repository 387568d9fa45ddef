"""The chapters' static trajectory plot and the masked sampling behind the figures."""

import numpy as np
import pytest

from trajgen import plan_unicycle
from trajgen.widgets import plot_trajectory
from trajgen.widgets.models.plots import break_wraps, trajectory_series

HOMEWORK = plan_unicycle((0, 0, -np.pi / 2, 0.5), (5, 5, -np.pi / 2, 0.5), 15.0)


def test_panels_show_the_trajectory_and_its_recovered_inputs():
    p = plot_trajectory(HOMEWORK, v_max=0.5, omega_max=1.0)
    assert list(p.axes) == ["path", "x", "y", "V", "theta", "omega"]
    s = HOMEWORK.sample(401)
    np.testing.assert_allclose(p.lines["path"].get_data(), [s.x, s.y])
    np.testing.assert_allclose(p.lines["x"].get_data(), [s.t, s.x])
    np.testing.assert_allclose(p.lines["y"].get_data(), [s.t, s.y])
    np.testing.assert_allclose(p.lines["V"].get_data(), [s.t, s.V])
    np.testing.assert_allclose(p.lines["omega"].get_data(), [s.t, s.omega])
    np.testing.assert_allclose(p.lines["theta"].get_data()[1], s.theta)  # no wrap here
    dashed = [ln.get_ydata()[0] for ln in p.axes["omega"].lines if ln.get_linestyle() == "--"]
    assert sorted(dashed) == [-1.0, 1.0]
    assert [ln.get_ydata()[0] for ln in p.axes["V"].lines if ln.get_linestyle() == "--"] == [0.5]


def test_displays_as_a_png_in_a_notebook():
    png = plot_trajectory(HOMEWORK)._repr_png_()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"


def test_no_limit_lines_unless_asked():
    p = plot_trajectory(HOMEWORK)
    assert not [ln for ln in p.axes["V"].lines if ln.get_linestyle() == "--"]


def test_rest_to_rest_trajectory_plots_with_heading_left_blank_at_the_stops():
    traj = plan_unicycle((0, 0, 0, 0), (3, 1, 0, 0), 4.0)
    p = plot_trajectory(traj)
    th = p.lines["theta"].get_data()[1]
    w = p.lines["omega"].get_data()[1]
    assert np.isnan(th[0]) and np.isnan(th[-1]) and np.all(np.isfinite(th[1:-1]))
    assert np.isnan(w[0]) and np.isnan(w[-1])
    assert "undefined where V = 0" in p.axes["theta"].get_title()


def test_series_marks_the_stops():
    traj = plan_unicycle((0, 0, 0, 0), (3, 1, 0, 0), 4.0)
    s = trajectory_series(traj, 5)
    assert s["stopped"].tolist() == [True, False, False, False, True]
    np.testing.assert_allclose(s["V"][[0, -1]], 0, atol=1e-12)  # residue of a 3 m, 4 s move


def test_break_wraps_inserts_a_gap_at_each_wrap():
    t = np.array([0.0, 1.0, 2.0, 3.0])
    th = np.array([3.0, 3.1, -3.1, -3.0])
    tt, hh = break_wraps(t, th)
    assert np.isnan(tt[2]) and np.isnan(hh[2]) and len(tt) == 5
    np.testing.assert_array_equal(hh[[0, 1, 3, 4]], th)


def test_wrong_argument_is_named():
    with pytest.raises(TypeError, match="`traj` must be a UnicycleTrajectory; got list"):
        plot_trajectory([1, 2])
