"""The static-site form of the figures: compact frames, a page-size budget, unique, linked HTML."""

import base64
import io
import json
import re

import numpy as np
import pytest
from PIL import Image

from trajgen.widgets import cubic_explorer
from trajgen.widgets import static as S
from trajgen.widgets.base import COLORS, new_figure, render_png


def _pixels(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


def test_compact_png_keeps_the_palette_colours_and_is_smaller():
    fig = new_figure(4, 2)
    ax = fig.subplots()
    for i, colour in enumerate(COLORS.values()):
        ax.plot([0, 1], [i, i], color=colour, lw=6)
    png = render_png(fig)
    small = S.compact_png(png)
    assert len(small) < len(png)
    before, after = _pixels(png), _pixels(small)
    assert before.shape == after.shape
    seen = {tuple(p) for p in after.reshape(-1, 3)}
    for colour in COLORS.values():
        rgb = tuple(int(colour[i : i + 2], 16) for i in (1, 3, 5))
        assert rgb in seen, f"{colour} lost in the palette"
    # Anti-aliased edges may move to a near colour, never far.
    assert np.abs(before.astype(int) - after.astype(int)).max() < 48


def test_compact_png_puts_transparency_on_white():
    img = Image.new("RGBA", (8, 8), (0, 0, 0, 0))
    buf = io.BytesIO()
    img.save(buf, format="png")
    assert (_pixels(S.compact_png(buf.getvalue())) == 255).all()


@pytest.mark.parametrize("n, size, budget", [(24, 100, 10_000), (24, 100, 1_000), (7, 3, 10)])
def test_thin_to_budget_keeps_the_ends_and_fits(n, size, budget):
    keep = S.thin_to_budget([size] * n, budget)
    assert keep[0] == 0 and keep[-1] == n - 1
    assert keep == sorted(set(keep))
    if n * size <= budget:
        assert keep == list(range(n))
    else:
        assert size * len(keep) <= budget or len(keep) == 2
        # As many frames as fit, give or take the rounding of even spacing.
        assert len(keep) >= min(n, budget // size) - 1


def test_a_figure_over_budget_is_thinned_but_still_scrubs(monkeypatch):
    fig = cubic_explorer()
    one = len(S.compact_png(render_png(fig.fig)))
    monkeypatch.setattr(S, "FIGURE_BUDGET", 6 * one)
    page = S.static_figure_html(fig)
    frames = int(re.search(r'type="range" min="0" max="(\d+)"', page).group(1)) + 1
    assert 2 <= frames < fig.static_frames
    assert page.count("data:image/png;base64,") == 1 + frames


def test_static_html_links_the_notebook_and_ids_are_unique():
    fig = cubic_explorer()
    a, b = S.static_figure_html(fig), S.static_figure_html(fig)
    id_a = re.search(r'class="tg-static" id="([^"]+)"', a).group(1)
    id_b = re.search(r'class="tg-static" id="([^"]+)"', b).group(1)
    assert id_a != id_b  # two copies of one figure on a page both work
    assert f'<a class="tg-notebook" href="{S.NOTEBOOK_HREF}">' in a
    assert 'aria-label="T"' in a and 'aria-live="polite"' in a
    src = re.search(r'class="tg-frame" src="data:image/png;base64,([^"]+)"', a).group(1)
    assert Image.open(io.BytesIO(base64.b64decode(src))).mode == "P"  # palette frames


def _frames(page: str) -> dict:
    return json.loads(re.search(r'<script type="application/json">(.*?)</script>', page).group(1))


def test_each_frame_carries_the_readout_the_live_figure_prints():
    fig = cubic_explorer()
    page = S.static_figure_html(fig)
    data = _frames(page)
    values, _ = S.with_default(fig.static_values(), fig.params["T"])
    assert len(data["readout"]) == len(data["src"]) == len(values) == fig.static_frames
    for value, readout in zip(values, data["readout"]):
        frame = fig.model(**{**fig.params, "T": value})
        assert readout == fig.readout_html(frame)
    assert len(set(data["readout"])) == len(values)  # the coefficients change with T
    # Under the picture the page opens with: the default state's readout, the lesson's example.
    assert "-0.75" in page.split('<div class="tg-controls">')[0]


def test_the_animation_opens_on_the_default_frame():
    """Chapter 2's figure opens at the lesson's T = 2, not at the slider's minimum."""
    fig = cubic_explorer()
    page = S.static_figure_html(fig)
    data = _frames(page)
    start = int(re.search(r'type="range" min="0" max="\d+" step="1" value="(\d+)"', page).group(1))
    assert data["label"][start] == "T = 2" and start > 0
    shown = re.search(r'class="tg-frame" src="([^"]+)"', page).group(1)
    assert shown == data["src"][start]
    assert data["readout"][start] == fig.readout_html(fig.model(**fig.params))  # the default
    assert f">{data['label'][start]}</span>" in page  # the value reads before any script runs
    assert f"show({start});" in page


def test_with_default_puts_the_default_in_place_of_its_nearest_value():
    assert S.with_default([0.5, 1.0, 1.9, 3.0], 2.0) == ([0.5, 1.0, 2.0, 3.0], 2)
    assert S.with_default([0.0, 1.0, 2.0], 1.0 + 1e-12) == ([0.0, 1.0, 2.0], 1)  # close enough
    assert S.with_default(list(range(5)), 4) == ([0, 1, 2, 3, 4], 4)
    values, start = S.with_default(list(np.linspace(0.5, 6.0, 24)), 2.0)
    assert values[start] == 2.0 and len(values) == 24 and values == sorted(values)


def test_thinning_keeps_the_default_frame():
    keep = S.thin_to_budget([100] * 24, 700, keep=5)
    assert 5 in keep and keep[0] == 0 and keep[-1] == 23 and len(keep) < 24
    assert S.thin_to_budget([100] * 24, 10, keep=5) == [0, 5, 23]


@pytest.mark.parametrize("figure", ["why_trajectories", "interactive_planner", "open_vs_closed"])
def test_drive_and_run_read_a_time_not_a_frame_number(figure):
    import trajgen.widgets as widgets

    fig = getattr(widgets, figure)()
    data = _frames(S.static_figure_html(fig))
    assert all(re.fullmatch(r"t = \d+\.\d s", label) for label in data["label"]), data["label"]
    times = [float(label[4:-2]) for label in data["label"]]
    assert times[0] == 0 and times == sorted(times) and times[-1] > 10


def test_the_heading_sweep_does_not_repeat_its_first_frame_at_the_end():
    from trajgen.widgets import boundary_conditions

    fig = boundary_conditions()
    data = _frames(S.static_figure_html(fig))
    assert len(set(data["src"])) == len(data["src"])  # every frame a different picture
    angles = [float(label.split("= ")[1]) for label in data["label"]]
    assert angles[0] == -180 and angles[-1] < 180 and -90 in angles  # a full turn, once


def _contrast(colour: str) -> float:
    def channel(c):
        c /= 255
        return c / 12.92 if c <= 0.03928 else ((c + 0.055) / 1.055) ** 2.4

    r, g, b = (channel(int(colour[i : i + 2], 16)) for i in (1, 3, 5))
    return 1.05 / (0.2126 * r + 0.7152 * g + 0.0722 * b + 0.05)  # against white


def test_text_colours_are_readable_on_white_and_the_readouts_use_them():
    from trajgen.widgets import nonholonomic, time_scaling
    from trajgen.widgets.base import TEXT_COLORS

    assert all(_contrast(c) >= 4.5 for c in TEXT_COLORS.values())  # WCAG AA, normal text
    assert _contrast(COLORS["vermillion"]) < 4.5  # why the plot colour is not used for text
    for fig in (nonholonomic(), nonholonomic(T=20.0), time_scaling(), time_scaling(T=30.0)):
        colours = set(re.findall(r"color:(#[0-9A-Fa-f]{6})", fig.readout.value))
        assert colours and colours <= set(TEXT_COLORS.values()), colours
