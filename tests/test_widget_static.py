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
    assert page.count("data:image/png;base64,") == 2 + frames


def test_static_html_links_the_notebook_and_ids_are_unique():
    fig = cubic_explorer()
    a, b = S.static_figure_html(fig), S.static_figure_html(fig)
    id_a = re.search(r'class="tg-static" id="([^"]+)"', a).group(1)
    id_b = re.search(r'class="tg-static" id="([^"]+)"', b).group(1)
    assert id_a != id_b  # two copies of one figure on a page both work
    assert f'<a class="tg-notebook" href="{S.NOTEBOOK_HREF}">' in a
    assert 'aria-label="T"' in a and 'aria-live="polite"' in a
    src = re.search(r'class="tg-still" src="data:image/png;base64,([^"]+)"', a).group(1)
    assert Image.open(io.BytesIO(base64.b64decode(src))).mode == "P"  # palette frames


def test_each_frame_carries_the_readout_the_live_figure_prints():
    fig = cubic_explorer()
    page = S.static_figure_html(fig)
    data = json.loads(re.search(r'<script type="application/json">(.*?)</script>', page).group(1))
    assert len(data["readout"]) == len(data["src"]) == fig.static_frames
    for value, readout in zip(fig.static_values(), data["readout"]):
        frame = fig.model(**{**fig.params, "T": value})
        assert readout == fig.readout_html(frame)
    assert len(set(data["readout"])) == fig.static_frames  # the coefficients change with T
    # Under the still image: the default state's readout, the lesson's worked example.
    assert "-0.75" in page.split('class="tg-anim"')[0]
