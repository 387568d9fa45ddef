"""Chapter 6's time-scaling figure: same path, slower clock, profiles under the limits."""

import numpy as np
import pytest

from trajgen import check_limits, plan_unicycle, required_stretch, retime
from trajgen.widgets import time_scaling
from trajgen.widgets.models.time_scaling import T0, homework_trajectory, time_scaling_frame

HOMEWORK = plan_unicycle((0, 0, -np.pi / 2, 0.5), (5, 5, -np.pi / 2, 0.5), 15.0)


def test_model_uses_the_homework_trajectory():
    np.testing.assert_allclose(homework_trajectory().coeffs, HOMEWORK.coeffs, atol=1e-12)
    f = time_scaling_frame(15.0, 0.5, 1.0)
    assert f["peak_V"] == pytest.approx(np.sqrt(13) / 4, abs=1e-9)
    assert f["peak_omega"] == pytest.approx(1.569, abs=5e-4)
    assert not f["speed_ok"] and not f["turn_ok"] and not f["feasible"]


def test_shortest_feasible_duration_is_the_required_stretch():
    f = time_scaling_frame(15.0, 0.5, 1.0)
    k = required_stretch(HOMEWORK, 0.5, 1.0)
    assert k == pytest.approx(np.sqrt(13) / 2, abs=1e-9)  # the speed limit binds
    assert f["k_needed"] == pytest.approx(k, abs=1e-9)
    assert f["T_needed"] == pytest.approx(27.04, abs=0.005)
    g = time_scaling_frame(f["T_needed"], 0.5, 1.0)
    assert g["feasible"] and g["peak_omega"] == pytest.approx(0.870, abs=5e-4)


@pytest.mark.parametrize("T", [8.0, 20.0, 33.3])
def test_peaks_scale_as_one_over_the_stretch(T):
    f, g = time_scaling_frame(15.0), time_scaling_frame(T)
    assert g["peak_V"] * T == pytest.approx(f["peak_V"] * 15.0, rel=1e-6)
    assert g["peak_omega"] * T == pytest.approx(f["peak_omega"] * 15.0, rel=1e-6)
    r = check_limits(retime(HOMEWORK, T / 15.0), 0.5, 1.0)
    assert g["peak_V"] == pytest.approx(r.peak_V) and g["peak_omega"] == pytest.approx(r.peak_omega)


def test_path_line_is_identical_for_every_T():
    fig = time_scaling()
    x0, y0 = (np.array(a) for a in fig.path_line.get_data())
    for T in np.linspace(8.0, 40.0, 9):
        fig.set(T=T)
        x, y = fig.path_line.get_data()
        assert np.array_equal(x, x0) and np.array_equal(y, y0)
    # ... and it is the path of the retimed trajectory, which visits the same points
    slow = retime(HOMEWORK, 40 / 15).sample(401)
    np.testing.assert_allclose(np.array([slow.x, slow.y]), np.array([x0, y0]), atol=1e-12)


def test_readout_flips_from_infeasible_at_15_to_feasible_at_27_1():
    fig = time_scaling()
    assert fig.verdict.get_text() == "infeasible" and "infeasible" in fig.readout.value
    fig.set(T=27.1)
    assert fig.verdict.get_text() == "feasible" and ">feasible<" in fig.readout.value
    fig.set(T=27.0)
    assert fig.verdict.get_text() == "infeasible"


def test_T_control_stretches_the_profiles_and_spreads_the_clock_ticks():
    fig = time_scaling()
    png = fig.image.value
    n_ticks = len(fig.tick_dots.get_data()[0])
    fig.set(T=30.0)
    t, V = fig.v_line.get_data()
    ref = retime(HOMEWORK, 2.0).sample(401)
    np.testing.assert_allclose(t, ref.t)
    np.testing.assert_allclose(V, ref.V, atol=1e-12)
    np.testing.assert_allclose(fig.w_line.get_data()[1], ref.omega, atol=1e-12)
    assert t[-1] == pytest.approx(30.0) and fig.end_lines[0].get_xdata()[0] == 30.0
    assert n_ticks == 16 and len(fig.tick_dots.get_data()[0]) == 31  # one dot per second
    assert fig.image.value != png


def test_over_limit_parts_are_drawn_red_only_where_the_limit_is_exceeded():
    fig = time_scaling()
    _, over = fig.v_over.get_data()
    _, V = fig.v_line.get_data()
    assert np.all(np.isnan(over[V <= 0.5])) and np.array_equal(over[V > 0.5], V[V > 0.5])
    fig.set(T=30.0)
    assert np.all(np.isnan(fig.v_over.get_data()[1])) and np.all(np.isnan(fig.w_over.get_data()[1]))


def test_limit_controls_move_the_dashed_lines_and_the_verdict():
    fig = time_scaling()
    fig.set(v_max=1.0)
    assert fig.v_lim.get_ydata()[0] == 1.0
    assert fig.verdict.get_text() == "infeasible"  # the turn rate still exceeds 1 rad/s
    assert "peak ω = 1.569 rad/s > ω_max" in fig.readout.value
    fig.set(omega_max=1.6)
    assert [line.get_ydata()[0] for line in fig.w_lims] == [1.6, -1.6]
    assert fig.verdict.get_text() == "feasible"
    # with these limits the trajectory could even be faster
    assert fig.frame["T_needed"] == pytest.approx(15 * 1.5692 / 1.6, abs=1e-3)


def test_figure_is_updated_in_place_not_rebuilt():
    fig = time_scaling()
    mpl_fig, line, verdict = fig.fig, fig.path_line, fig.verdict
    fig.set(T=20.0, v_max=0.8, omega_max=2.0)
    assert fig.fig is mpl_fig and fig.path_line is line and fig.verdict is verdict
    assert fig.throttle.draws == 1  # set() changes all three, then draws once


@pytest.mark.parametrize("limit", ["v_max", "omega_max"])
def test_zero_limit_shows_a_message(limit):
    fig = time_scaling()
    fig.set(**{limit: 0.0})
    assert fig.message.get_visible() and "cannot be met" in fig.message.get_text()
    assert fig.verdict.get_text() == "infeasible"


def test_extreme_values_never_raise():
    fig = time_scaling()
    for c in fig.controls.values():
        for v in (c.min, c.max):
            c.value = v
    fig.set(v_max=0.0, omega_max=0.0, T=8.0)
    assert fig.message.get_visible()
    assert fig.image.value[:4] == b"\x89PNG"


def test_model_rejects_a_nonpositive_duration():
    with pytest.raises(ValueError, match="`T` must be positive; got 0"):
        time_scaling_frame(0.0)


def test_static_form_scrubs_T_through_the_feasibility_flip(monkeypatch):
    monkeypatch.setenv("TRAJGEN_STATIC", "1")
    fig = time_scaling()
    values = fig.static_values()
    assert 27.1 in values and 26.0 in values and values == sorted(values)
    page = fig._repr_mimebundle_()["text/html"]
    assert page.count("data:image/png;base64,") == 1 + len(values)
    assert "T = 27.1" in page and 'alt="Top: the fixed path' in page
    assert fig.params["T"] == T0  # the live state is left as the controls say
