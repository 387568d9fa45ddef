"""The static-site form of an interactive figure: no kernel, so no live controls.

It shows the default state as a plain ``<img>`` and, below it, a precomputed animation of the
figure's main control: frames rendered in the build, a range input to scrub them and a play
button, driven by a few lines of inline JavaScript (nothing is loaded from elsewhere), and a
link to download the chapter's notebook for the live figure.

Frames are palette PNGs (64 colours; the figures' flat Okabe-Ito colours survive exactly and
the files are about four times smaller than matplotlib's RGBA output), and a figure's frames
are thinned to stay within :data:`FIGURE_BUDGET`, so that a page stays well under 10 MB.
"""

from __future__ import annotations

import hashlib
import html
import io
import itertools
import json

from PIL import Image

from .base import png_data_url, render_png

#: Bytes of PNG data one figure's animation may take before frames are thinned out.
FIGURE_BUDGET = 2_500_000
#: Colours kept in each frame's palette.
PALETTE_COLOURS = 64
#: The book's build (book/offline_site.py) replaces this href by the page's notebook download.
NOTEBOOK_HREF = "#tg-notebook-download"

_SERIAL = itertools.count(1)

# Scoped to the figure; readout tables are unstyled in the book's theme otherwise.
_STYLE = (
    ".tg-static table.tg-readout{margin:0.3em 0}"
    ".tg-static table.tg-readout td,.tg-static table.tg-readout th{padding:0.05em 0.45em;"
    "text-align:right;font-variant-numeric:tabular-nums}"
)

_SCRIPT = """
(function () {
  var root = document.getElementById(%(id)s);
  var frames = JSON.parse(root.querySelector('script[type="application/json"]').textContent);
  var img = root.querySelector('img.tg-frame'), range = root.querySelector('input'),
      label = root.querySelector('.tg-value'), button = root.querySelector('button'),
      readout = root.querySelector('.tg-anim > div.tg-readout'), timer = null;
  function show(i) {
    img.src = frames.src[i]; img.alt = frames.alt[i]; readout.innerHTML = frames.readout[i];
    range.value = i; range.setAttribute('aria-valuetext', frames.label[i]);
    label.textContent = frames.label[i];
  }
  function stop() {
    clearInterval(timer); timer = null;
    button.textContent = '\\u25B6 Play'; button.setAttribute('aria-pressed', 'false');
  }
  range.addEventListener('input', function () { show(+range.value); });
  button.addEventListener('click', function () {
    if (timer) { stop(); return; }
    button.textContent = '\\u275A\\u275A Pause'; button.setAttribute('aria-pressed', 'true');
    timer = setInterval(function () {
      var i = (+range.value + 1) %% frames.src.length; show(i);
      if (i === frames.src.length - 1) { stop(); }
    }, 150);
  });
  show(0);
})();
"""


def _label(name: str, value) -> str:
    if isinstance(value, float):
        return f"{name} = {value:.3g}"
    return f"{name} = {value}"


def compact_png(png: bytes, colours: int = PALETTE_COLOURS) -> bytes:
    """``png`` re-encoded as an optimized palette PNG of at most ``colours`` colours.

    Transparent pixels are composited on white first (the page background).
    """
    rgba = Image.open(io.BytesIO(png)).convert("RGBA")
    white = Image.new("RGBA", rgba.size, (255, 255, 255, 255))
    rgb = Image.alpha_composite(white, rgba).convert("RGB")
    paletted = rgb.quantize(
        colors=colours, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE
    )
    out = io.BytesIO()
    paletted.save(out, format="png", optimize=True)
    return out.getvalue()


def thin_to_budget(sizes: list[int], budget: int) -> list[int]:
    """Indices of evenly spaced frames, first and last kept, whose sizes sum to <= ``budget``.

    All indices when everything fits; never fewer than two (one when there is one frame).
    """
    n = len(sizes)
    if n <= 2 or sum(sizes) <= budget:
        return list(range(n))
    for keep in range(n - 1, 2, -1):
        idx = sorted({round(i * (n - 1) / (keep - 1)) for i in range(keep)})
        if sum(sizes[i] for i in idx) <= budget:
            return idx
    return [0, n - 1]


def static_figure_html(figure) -> str:
    """HTML for ``figure`` (an :class:`~trajgen.widgets.base.InteractiveFigure`), no kernel.

    The default state as ``img.tg-still``; the main control's precomputed frames in
    ``img.tg-frame``, scrubbed by an ``input[type=range]`` and played by a ``button``; under each
    image its readout (``.tg-readout``, the numbers the live figure prints); a link
    (``a.tg-notebook``) to the chapter's notebook, where every control is live.
    """
    name = figure.main_control
    default = figure.params
    alt = figure.alt or type(figure).__name__
    frame = figure.model(**default)
    figure.update(frame)
    still = png_data_url(compact_png(render_png(figure.fig)))
    still_readout = figure.readout_html(frame)
    pngs, labels, readouts = [], [], []
    for value in figure.static_values():
        frame = figure.model(**{**default, name: value})
        figure.update(frame)
        pngs.append(compact_png(render_png(figure.fig)))
        labels.append(_label(name, value))
        readouts.append(figure.readout_html(frame))
    figure.update(figure.model(**default))  # leave the figure as the controls say
    keep = thin_to_budget([len(p) for p in pngs], FIGURE_BUDGET)
    frames = {
        "src": [png_data_url(pngs[i]) for i in keep],
        "label": [labels[i] for i in keep],
        "alt": [f"{alt} ({labels[i]})" for i in keep],
        "readout": [readouts[i] for i in keep],
    }
    # Unique on the page even for two identical figures; stable from one build to the next.
    digest = hashlib.sha1("".join(frames["src"]).encode()).hexdigest()[:10]
    uid = f"tg-{digest}-{next(_SERIAL)}"
    data = json.dumps(frames).replace("</", "<\\/")
    code = html.escape(name)
    fit = 'style="max-width:100%;height:auto"'
    return (
        f'<div class="tg-static" id="{uid}"><style>{_STYLE}</style>'
        f'<img class="tg-still" src="{still}" alt="{html.escape(alt)}" {fit}>'
        f'<div class="tg-readout">{still_readout}</div>'
        f'<div class="tg-anim" role="group" aria-label="Precomputed animation of {code}" '
        'style="border:1px solid #999;border-radius:6px;padding:0.5em;margin-top:1em">'
        f'<p class="tg-caption">Precomputed: drag the slider or press Play to change '
        f"<code>{code}</code>. For the live figure with every control, "
        f'<a class="tg-notebook" href="{NOTEBOOK_HREF}">download this chapter as a notebook</a> '
        "(or use the launch button at the top of the page).</p>"
        f'<img class="tg-frame" src="{frames["src"][0]}" '
        f'alt="{html.escape(frames["alt"][0])}" {fit}>'
        f'<div class="tg-readout">{frames["readout"][0]}</div>'
        f'<div class="tg-controls"><button type="button" aria-pressed="false">\u25b6 Play</button> '
        f'<input type="range" min="0" max="{len(frames["src"]) - 1}" step="1" value="0" '
        f'aria-label="{code}" style="width:60%;vertical-align:middle"> '
        '<span class="tg-value" aria-live="polite"></span></div>'
        f'<script type="application/json">{data}</script>'
        f"<script>{_SCRIPT % {'id': json.dumps(uid)}}</script></div></div>"
    )
