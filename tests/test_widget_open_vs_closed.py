"""Chapter 9's open loop against closed loop: reproducible pushes, three runs, one figure."""

import numpy as np
import pytest

from trajgen.tracking import compare_open_closed
from trajgen.widgets import open_vs_closed
from trajgen.widgets.models.open_vs_closed import (
    DT,
    GOAL,
    N_FRAMES,
    RUNS,
    START,
    T,
    disturbance,
    open_vs_closed_frame,
)


def test_model_is_the_reference_comparison():
    f = open_vs_closed_frame(seed=3, strength=1.5)
    cmp = compare_open_closed(START, GOAL, T, DT, disturbance(3, 1.5))
    for name, attr in RUNS.items():
        np.testing.assert_array_equal(f[name]["poses"], getattr(cmp, attr).poses)
        assert f[name]["final_error"] == pytest.approx(getattr(cmp, attr).final_error(GOAL))
    np.testing.assert_allclose(f["ref"][-1], GOAL[:3], atol=1e-12)


@pytest.mark.parametrize("seed", range(6))
def test_open_loop_drifts_while_closed_loop_ends_near_the_goal(seed):
    f = open_vs_closed_frame(seed=seed, strength=1.0)
    open_, tracker, rh = (f[name]["final_error"] for name in RUNS)
    assert open_ > max(tracker, rh)
    assert tracker < 0.15 and rh < 0.15
    assert f["tracker"]["deviation"].max() < f["open loop"]["deviation"].max()


def test_the_seed_makes_the_story_reproducible():
    a = open_vs_closed_frame(seed=7)
    b = open_vs_closed_frame(seed=7)
    c = open_vs_closed_frame(seed=8)
    np.testing.assert_array_equal(a["open loop"]["poses"], b["open loop"]["poses"])
    assert not np.allclose(a["open loop"]["poses"], c["open loop"]["poses"])


def test_without_pushes_only_the_sample_and_hold_error_is_left():
    f = open_vs_closed_frame(strength=0.0)
    assert f["open loop"]["final_error"] < 0.1
    assert f["tracker"]["final_error"] < 0.02 and f["receding horizon"]["final_error"] < 0.02
    assert open_vs_closed_frame(strength=2.0)["open loop"]["final_error"] > 0.5


def test_run_control_drives_the_robots_and_grows_the_traces():
    fig = open_vs_closed()
    assert len(fig.traces["open loop"].get_xdata()) == 1
    png = fig.image.value
    fig.set(run=10)
    k = fig.frame["k"]
    assert k == 50
    for name in RUNS:
        assert len(fig.traces[name].get_xdata()) == k + 1
        pose = fig.frame[name]["poses"][k]
        centre = np.mean(fig.robots[name].get_xy()[:4], axis=0)
        assert centre == pytest.approx(pose[:2], abs=0.2)
        assert fig.err_dots[name].get_xdata()[0] == pytest.approx(k * DT)
    assert fig.now.get_xdata()[0] == pytest.approx(5.0)
    assert "off the plan at t = 5.0 s" in fig.readout.value and fig.image.value != png
    fig.set(run=N_FRAMES - 1)
    assert len(fig.traces["tracker"].get_xdata()) == round(T / DT) + 1


def test_mode_toggle_shows_one_run_at_a_time():
    fig = open_vs_closed()
    for mode in RUNS:
        fig.set(mode=mode)
        for name in RUNS:
            assert fig.traces[name].get_visible() == (name == mode)
            assert fig.robots[name].get_visible() == (name == mode)
            assert fig.err_lines[name].get_alpha() == (1.0 if name == mode else 0.25)
        assert f"<tr style='font-weight:bold'><td>{mode}</td>" in fig.readout.value
        assert fig.readout.value.count("font-weight:bold") == 1
    fig.set(mode="all three")
    assert all(fig.traces[name].get_visible() for name in RUNS)


def test_final_errors_are_read_out_for_every_run():
    fig = open_vs_closed()
    for name in RUNS:
        assert f"<td>{name}</td><td>{fig.frame[name]['final_error']:.3f} m</td>" in (
            fig.readout.value.replace("<tr style='font-weight:bold'>", "<tr>")
        )


@pytest.mark.parametrize("control, value", [("seed", 5), ("strength", 2.5)])
def test_disturbance_controls_change_the_runs(control, value):
    fig = open_vs_closed(run=N_FRAMES - 1)
    before = np.array(fig.traces["open loop"].get_xydata())
    readout = fig.readout.value
    fig.set(**{control: value})
    after = np.array(fig.traces["open loop"].get_xydata())
    assert not np.allclose(before, after)
    np.testing.assert_array_equal(after, fig.frame["open loop"]["poses"][:, :2])
    assert fig.readout.value != readout
    if control == "seed":
        assert "Pushes (seed 5)" in fig.readout.value
    else:
        assert "noise 0.125 m/√s" in fig.readout.value


def test_figure_is_updated_in_place_not_rebuilt():
    fig = open_vs_closed()
    mpl_fig, trace = fig.fig, fig.traces["tracker"]
    fig.set(run=5, seed=2, mode="tracker")
    assert fig.fig is mpl_fig and fig.traces["tracker"] is trace and len(fig.fig.axes) == 2


@pytest.mark.parametrize("params", [{"mode": "teleport"}, {"strength": -1.0}])
def test_bad_settings_give_a_message_in_the_model(params):
    assert open_vs_closed_frame(**params)["message"]


def test_extreme_values_never_raise():
    fig = open_vs_closed()
    for mode in fig.controls["mode"].options:
        fig.set(mode=mode)
        for name in ("seed", "strength", "run"):
            c = fig.controls[name]
            for v in (c.min, c.max):
                fig.set(**{name: v})
                assert not fig.message.get_visible()
                assert fig.image.value[:4] == b"\x89PNG"
    fig.set(strength=0.0)
    assert "No pushes" in fig.readout.value
    fig.update(open_vs_closed_frame(strength=-1.0))
    assert fig.message.get_visible() and not fig.robots["tracker"].get_visible()


def test_static_form_scrubs_the_run(monkeypatch):
    monkeypatch.setenv("TRAJGEN_STATIC", "1")
    fig = open_vs_closed()
    page = fig._repr_mimebundle_()["text/html"]
    assert page.count("data:image/png;base64,") == 1 + N_FRAMES
    assert 'aria-label="run"' in page and "t = 15.0 s" in page  # time, not frame
    assert 'alt="Left: the floor' in page
