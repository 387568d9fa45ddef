"""Chapter 7's effort trade-off: an exactly solved optimal control problem and its figure."""

import numpy as np
import pytest
from scipy.optimize import minimize

from trajgen import timing_law
from trajgen.widgets import effort_tradeoff
from trajgen.widgets.limits import FILL
from trajgen.widgets.models.effort_tradeoff import effort_tradeoff_frame, solve_tradeoff


def simulate(u, T):
    """Step the zero-order-hold double integrator from rest at 0: positions and velocities."""
    dt = T / len(u)
    x, v = [0.0], [0.0]
    for uk in u:
        x.append(x[-1] + dt * v[-1] + dt**2 / 2 * uk)
        v.append(v[-1] + dt * uk)
    return np.array(x), np.array(v)


def cost(u, w, T):
    x, _ = simulate(u, T)
    dt = T / len(u)
    return w * np.sum(u**2) * dt + np.sum((x[1:] - 1) ** 2) * dt


@pytest.mark.parametrize("w", [1e-2, 1.0])
def test_kkt_solution_matches_a_general_purpose_solver(w):
    T, N = 2.0, 12
    u = solve_tradeoff(w, T, N)
    ends = [
        {"type": "eq", "fun": lambda u: simulate(u, T)[0][-1] - 1},
        {"type": "eq", "fun": lambda u: simulate(u, T)[1][-1]},
    ]
    res = minimize(
        cost,
        np.zeros(N),
        args=(w, T),
        constraints=ends,
        method="SLSQP",
        options={"ftol": 1e-14, "maxiter": 500},
    )
    assert res.success
    np.testing.assert_allclose(u, res.x, atol=1e-5)
    assert cost(u, w, T) <= res.fun + 1e-12


def test_frame_obeys_the_dynamics_and_the_end_conditions():
    f = effort_tradeoff_frame(w=0.05, T=3.0)
    x, v = simulate(f["u"], 3.0)
    np.testing.assert_allclose(f["x"], x, atol=1e-12)
    np.testing.assert_allclose(f["v"], v, atol=1e-12)
    assert x[-1] == pytest.approx(1, abs=1e-12) and v[-1] == pytest.approx(0, abs=1e-12)
    dt = 3.0 / len(f["u"])
    assert f["effort"] == pytest.approx(np.sum(f["u"] ** 2) * dt)
    assert f["tracking"] == pytest.approx(np.sum((x[1:] - 1) ** 2) * dt)
    assert f["cost"] == pytest.approx(cost(f["u"], 0.05, 3.0))


def test_large_weight_tends_to_the_minimum_effort_cubic():
    T = 2.0
    f = effort_tradeoff_frame(w=1e6, T=T)
    s, sdot, _ = timing_law(f["t"], T)
    np.testing.assert_allclose(f["x"], s, atol=1e-3)  # the chapter-6 cubic timing law
    np.testing.assert_allclose(f["v"], sdot, atol=2e-3)
    assert f["effort"] == pytest.approx(12 / T**3, rel=1e-3)  # integral of (6/T^2 - 12t/T^3)^2
    assert f["peak_u"] == pytest.approx(6 / T**2, rel=0.02)
    assert f["peak_v"] == pytest.approx(1.5 / T, rel=1e-3)


def test_raising_the_weight_lowers_peak_acceleration_and_raises_tracking():
    frames = [effort_tradeoff_frame(w=w, T=2.0) for w in 10.0 ** np.arange(-3, 3)]
    peak = np.array([f["peak_u"] for f in frames])
    tracking = np.array([f["tracking"] for f in frames])
    effort = np.array([f["effort"] for f in frames])
    arrive = np.array([f["t90"] for f in frames])
    assert np.all(np.diff(peak) < 0)
    assert np.all(np.diff(tracking) > 0)
    assert np.all(np.diff(effort) < 0)
    assert np.all(np.diff(arrive) >= 0)
    assert peak[0] > 10 * peak[-1]  # a rush against a glide


def test_weight_control_redraws_curves_and_readout():
    fig = effort_tradeoff()
    png, readout = fig.image.value, fig.readout.value
    peak_before = np.max(np.abs(fig.line_u.get_ydata()))
    fig.set(w=10.0)
    f = effort_tradeoff_frame(w=10.0, T=2.0)
    np.testing.assert_allclose(fig.line_x.get_ydata(), f["x"])
    np.testing.assert_allclose(fig.line_v.get_ydata(), f["v"])
    assert np.max(np.abs(fig.line_u.get_ydata())) < peak_before
    assert f"{f['peak_u']:.3f} m/s²" in fig.readout.value
    assert f"L = {f['tracking']:8.3f}" in fig.terms.get_text()
    assert fig.image.value != png and fig.readout.value != readout


def test_horizon_control_stretches_the_time_axis_and_the_reference():
    fig = effort_tradeoff()
    fig.set(T=4.0)
    t = fig.line_x.get_xdata()
    lo, hi = fig.ax_x.get_xlim()  # held limits: from 0, holding T, which fills at least half
    assert t[-1] == pytest.approx(4.0) and lo == 0.0 and FILL * hi <= 4.0 <= hi
    np.testing.assert_allclose(fig.ref_u.get_ydata(), [6 / 16, -6 / 16])
    assert "6/T² = 0.375" in fig.readout.value


def test_figure_is_updated_in_place_not_rebuilt():
    fig = effort_tradeoff()
    mpl_fig, line = fig.fig, fig.line_x
    fig.set(w=1.0, T=3.0)
    assert fig.fig is mpl_fig and fig.line_x is line and len(fig.fig.axes) == 3


@pytest.mark.parametrize("params", [{"T": 0.0}, {"T": 0.1}, {"w": 0.0}, {"w": -1.0}])
def test_bad_parameters_give_a_message_in_the_model(params):
    f = effort_tradeoff_frame(**params)
    assert f["message"] and len(f["x"]) == 0


def test_extreme_values_never_raise_and_the_slider_ends_are_sane():
    fig = effort_tradeoff()
    w = fig.controls["w"]
    for v in (10**w.min, 10**w.max):
        fig.set(w=v)
        assert not fig.message.get_visible()
        assert np.all(np.isfinite(fig.line_u.get_ydata()))
    fig.set(T=fig.controls["T"].max)
    assert not fig.message.get_visible()
    fig.set(T=fig.controls["T"].min)  # T = 0
    assert fig.message.get_visible() and "too short" in fig.message.get_text()
    assert "too short" in fig.readout.value and len(fig.line_x.get_xdata()) == 0
    fig.set(T=2.0)
    assert not fig.message.get_visible()


def test_static_form_scrubs_the_weight(monkeypatch):
    monkeypatch.setenv("TRAJGEN_STATIC", "1")
    fig = effort_tradeoff()
    page = fig._repr_mimebundle_()["text/html"]
    assert page.count("data:image/png;base64,") == 1 + fig.static_frames
    assert "w = 0.001" in page and "w = 100" in page
    assert 'alt="Three panels' in page
