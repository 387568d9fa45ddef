"""Chapter 2's cubic explorer: every control changes what the figure shows."""

import numpy as np
import pytest

from trajgen import cubic_coeffs, poly_eval
from trajgen.widgets import cubic_explorer
from trajgen.widgets.models.cubic_explorer import cubic_explorer_frame


def test_model_reproduces_the_lesson_numbers():
    f = cubic_explorer_frame(0, 1, 4, 0, 2)
    np.testing.assert_allclose(f["coeffs"], [0, 1, 2, -0.75], atol=1e-12)
    np.testing.assert_allclose(f["M"] @ f["coeffs"], f["b"], atol=1e-12)
    assert f["x"][-1] == pytest.approx(4) and f["xdot"][-1] == pytest.approx(0, abs=1e-12)


def test_default_figure_shows_the_worked_example():
    fig = cubic_explorer()
    x, y = fig.line_x.get_data()
    assert x[-1] == pytest.approx(2.0) and y[-1] == pytest.approx(4.0)
    assert "a3 = -0.7500" in fig.coeff_text.get_text()
    assert "a3 = -0.7500" in fig.readout.value
    assert fig.image.value[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    "control, value", [("x0", -2.0), ("xdot0", 2.5), ("xf", 1.0), ("xdotf", -1.5), ("T", 4.0)]
)
def test_each_control_redraws_the_curves_it_should(control, value):
    fig = cubic_explorer()
    png, readout = fig.image.value, fig.readout.value
    fig.set(**{control: value})
    p = fig.params
    a = cubic_coeffs(p["x0"], p["xdot0"], p["xf"], p["xdotf"], p["T"])
    t, x = fig.line_x.get_data()
    _, v = fig.line_v.get_data()
    np.testing.assert_allclose(x, poly_eval(a, t), atol=1e-12)
    np.testing.assert_allclose(v, poly_eval(a, t, 1), atol=1e-12)
    assert t[-1] == pytest.approx(p["T"])
    assert fig.image.value != png and fig.readout.value != readout
    assert f"a3 = {a[3]:+.4f}" in fig.coeff_text.get_text()


def test_figure_is_updated_in_place_not_rebuilt():
    fig = cubic_explorer()
    mpl_fig, line = fig.fig, fig.line_x
    fig.set(T=3.0, xf=-1.0)
    assert fig.fig is mpl_fig and fig.line_x is line
    assert fig.throttle.draws == 1  # set() changes both controls, then draws once


@pytest.mark.parametrize("T", [0.0, 0.01, 0.05])
def test_tiny_horizon_shows_a_message_instead_of_raising(T):
    fig = cubic_explorer()
    fig.set(T=T)
    assert fig.message.get_visible()
    assert "too short" in fig.message.get_text()
    assert "too short" in fig.readout.value
    assert len(fig.line_x.get_data()[0]) == 0
    fig.set(T=2.0)
    assert not fig.message.get_visible()


def test_extreme_values_never_raise():
    fig = cubic_explorer()
    for c in fig.controls.values():
        for v in (c.min, c.max):
            c.value = v
    assert fig.image.value[:4] == b"\x89PNG"


def test_unknown_control_is_named():
    with pytest.raises(TypeError, match="unknown control `speed`"):
        cubic_explorer(speed=3)


def test_static_form_has_an_image_and_a_scrubbable_animation(monkeypatch):
    monkeypatch.setenv("TRAJGEN_STATIC", "1")
    fig = cubic_explorer()
    bundle = fig._repr_mimebundle_()
    assert "application/vnd.jupyter.widget-view+json" not in bundle
    page = bundle["text/html"]
    assert page.count('src="data:image/png;base64,') == 1  # the frame the animation opens on
    assert 'type="range"' in page and "Play" in page
    assert page.count("data:image/png;base64,") == 1 + fig.static_frames
    assert 'alt="Two panels' in page


def test_live_form_is_the_widget(monkeypatch):
    monkeypatch.delenv("TRAJGEN_STATIC", raising=False)
    bundle = cubic_explorer()._repr_mimebundle_()
    assert "application/vnd.jupyter.widget-view+json" in bundle
