"""The static-site form of an interactive figure: no kernel, so no live controls.

It is a precomputed animation of the figure's main control: frames rendered in the build, a
range input to scrub them and a play button, driven by a few lines of inline JavaScript (nothing
is loaded from elsewhere), and a link to download the chapter's notebook for the live figure. It
opens on the figure's default value, the chapter's own case, so that its first picture, a plain
``<img>`` in the page, is the figure's default state. It is worked from the keyboard too: Tab
reaches its button and slider, the arrow keys (and Home, End) move it, Space plays and pauses.
On a narrow screen (a phone) the picture keeps its own size, so that its labels stay legible, and
scrolls sideways in its box; the box then takes the focus too, and its arrow keys scroll it.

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

from .base import png_data_url
from .blit import canvas_image

#: Bytes of PNG data one figure's animation may take before frames are thinned out.
FIGURE_BUDGET = 2_500_000
#: Colours kept in each frame's palette.
PALETTE_COLOURS = 64
#: The book's build (book/offline_site.py) replaces this href by the page's notebook download.
NOTEBOOK_HREF = "#tg-notebook-download"

_SERIAL = itertools.count(1)

# Scoped to the figure; readout tables are unstyled in the book's theme otherwise. The focus ring
# is drawn by the figure itself, so that it shows whatever the theme does with outlines.
_STYLE = (
    ".tg-static table.tg-readout{margin:0.3em 0}"
    ".tg-static table.tg-readout td,.tg-static table.tg-readout th{padding:0.05em 0.45em;"
    "text-align:right;font-variant-numeric:tabular-nums}"
    # Row names stay on one line; long headings wrap, so that a wide table still fits the figure.
    ".tg-static table.tg-readout td:first-child{white-space:nowrap}"
    "@media (max-width:600px){.tg-static .tg-readout{font-size:0.85em}}"
    ".tg-static .tg-controls{display:flex;align-items:center;gap:0.5em}"
    ".tg-static .tg-controls input{flex:1 1 auto;min-width:5em;max-width:36em}"
    ".tg-static .tg-value{white-space:nowrap}"
    ".tg-static .tg-controls button:focus-visible,.tg-static .tg-controls input:focus-visible,"
    ".tg-static .tg-frame-box:focus-visible{outline:3px solid #0072B2;outline-offset:2px}"
    # Scaled to the column on a wide screen; its own size, scrolled sideways, on a phone (at half
    # size the two-panel figures' tick labels are 5 px high).
    ".tg-static .tg-frame-box{overflow-x:auto}"
    ".tg-static img.tg-frame{display:block;max-width:100%;height:auto}"
    ".tg-static .tg-narrow{display:none;margin:0.3em 0 0;font-size:0.85em}"
    "@media (max-width:600px){.tg-static img.tg-frame{max-width:none}"
    ".tg-static .tg-narrow{display:block}}"
)

_SCRIPT = """
(function () {
  var root = document.getElementById(%(id)s);
  var frames = JSON.parse(root.querySelector('script[type="application/json"]').textContent);
  var img = root.querySelector('img.tg-frame'), range = root.querySelector('input'),
      label = root.querySelector('.tg-value'), button = root.querySelector('button'),
      readout = root.querySelector('.tg-anim > div.tg-readout'), timer = null,
      last = frames.src.length - 1;
  function show(i) {
    img.src = frames.src[i]; img.alt = frames.alt[i]; readout.innerHTML = frames.readout[i];
    range.value = i; range.setAttribute('aria-valuetext', frames.label[i]);
    label.textContent = frames.label[i];
  }
  function stop() {
    clearInterval(timer); timer = null;
    button.textContent = '\\u25B6 Play'; button.setAttribute('aria-pressed', 'false');
  }
  function play() {
    if (timer) { stop(); return; }
    button.textContent = '\\u275A\\u275A Pause'; button.setAttribute('aria-pressed', 'true');
    timer = setInterval(function () {
      var i = (+range.value + 1) %% frames.src.length; show(i);
      if (i === last) { stop(); }
    }, 150);
  }
  // A picture wider than its box (a phone) scrolls: the box is then a stop for Tab, for its keys.
  var box = root.querySelector('.tg-frame-box');
  function fit() {
    if (box.scrollWidth > box.clientWidth + 1) {
      box.tabIndex = 0; box.setAttribute('role', 'group');
      box.setAttribute('aria-label', 'The picture, wider than the screen: scroll it sideways');
    } else {
      box.removeAttribute('tabindex'); box.removeAttribute('role');
      box.removeAttribute('aria-label');
    }
  }
  img.addEventListener('load', fit); window.addEventListener('resize', fit);
  range.addEventListener('input', function () { stop(); show(+range.value); });
  button.addEventListener('click', play);
  // Keys anywhere in the animation: the slider moves itself, the button clicks itself.
  var steps = {ArrowLeft: -1, ArrowDown: -1, ArrowRight: 1, ArrowUp: 1, PageDown: -5, PageUp: 5};
  root.querySelector('.tg-anim').addEventListener('keydown', function (e) {
    if (e.key === ' ' && e.target !== button) { e.preventDefault(); play(); return; }
    if (e.target === range || e.target === box) { return; }
    var i = e.key === 'Home' ? 0 : e.key === 'End' ? last
      : e.key in steps ? Math.min(last, Math.max(0, +range.value + steps[e.key])) : null;
    if (i !== null) { e.preventDefault(); stop(); show(i); }
  });
  show(%(start)d); fit();
})();
"""


def compact_png(png: bytes, colours: int = PALETTE_COLOURS) -> bytes:
    """``png`` re-encoded as an optimized palette PNG of at most ``colours`` colours.

    Transparent pixels are composited on white first (the page background).
    """
    return _compact(Image.open(io.BytesIO(png)), colours)


def compact_canvas(canvas, colours: int = PALETTE_COLOURS) -> bytes:
    """What :func:`compact_png` makes of the canvas' pixels, read from its buffer directly."""
    return _compact(canvas_image(canvas), colours)


def _compact(image: Image.Image, colours: int) -> bytes:
    rgba = image.convert("RGBA")
    white = Image.new("RGBA", rgba.size, (255, 255, 255, 255))
    rgb = Image.alpha_composite(white, rgba).convert("RGB")
    paletted = rgb.quantize(
        colors=colours, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE
    )
    out = io.BytesIO()
    paletted.save(out, format="png", optimize=True)
    return out.getvalue()


def thin_to_budget(sizes: list[int], budget: int, keep: int | None = None) -> list[int]:
    """Indices of evenly spaced frames, first and last kept, whose sizes sum to <= ``budget``.

    All indices when everything fits; never fewer than two (one when there is one frame).
    Frame ``keep`` (the default state), when given, is always among them.
    """
    n = len(sizes)
    if n <= 2 or sum(sizes) <= budget:
        return list(range(n))
    must = {0, n - 1} | ({keep} if keep is not None else set())
    for count in range(n - 1, 2, -1):
        idx = sorted({round(i * (n - 1) / (count - 1)) for i in range(count)} | must)
        if sum(sizes[i] for i in idx) <= budget:
            return idx
    return sorted(must)


def with_default(values: list, default) -> tuple[list, int]:
    """``values`` with ``default`` among them, and its index: where the animation opens.

    A numeric sweep that misses the default has its nearest value replaced by it: the number of
    frames stays, and an increasing sweep stays increasing (the default lies between the
    neighbours of its nearest value).
    """
    values = list(values)
    numeric = all(isinstance(v, (int, float)) for v in [*values, default])
    if not numeric:
        return values, values.index(default) if default in values else 0
    i = min(range(len(values)), key=lambda k: abs(values[k] - default))
    if abs(values[i] - default) > 1e-9 * max(1.0, abs(default)):
        values[i] = default
    return values, i


def static_figure_html(figure) -> str:
    """HTML for ``figure`` (an :class:`~trajgen.widgets.base.InteractiveFigure`), no kernel.

    The main control's precomputed frames in ``img.tg-frame``, opening on the default state,
    scrubbed by an ``input[type=range]`` and played by a ``button``; under the image its readout
    (``.tg-readout``, the numbers the live figure prints); a link (``a.tg-notebook``) to the
    chapter's notebook, where every control is live.
    """
    name = figure.main_control
    default = figure.params
    alt = figure.alt or type(figure).__name__
    values, start = with_default(figure.static_values(), default[name])
    pngs, labels, readouts = [], [], []
    for value in values:
        frame = figure.model(**{**default, name: value})
        figure.update(frame)
        figure.blitter.draw()  # only what the sweep moves (the same picture as a full draw)
        pngs.append(compact_canvas(figure.fig.canvas))
        labels.append(figure.static_label(value, frame))
        readouts.append(figure.readout_html(frame))
    figure.update(figure.model(**default))  # leave the figure as the controls say
    keep = thin_to_budget([len(p) for p in pngs], FIGURE_BUDGET, keep=start)
    start = keep.index(start)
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
    return (
        f'<div class="tg-static" id="{uid}"><style>{_STYLE}</style>'
        f'<div class="tg-anim" role="group" aria-label="Precomputed animation of {code}" '
        'style="border:1px solid #999;border-radius:6px;padding:0.5em;margin-top:0.5em">'
        '<p class="tg-caption">Precomputed: drag the slider (or use the arrow keys) and press Play '
        f"(or Space) to change <code>{code}</code>. For the live figure with every control, "
        f'<a class="tg-notebook" href="{NOTEBOOK_HREF}">download this chapter as a notebook</a>.'
        "</p>"
        f'<div class="tg-frame-box"><img class="tg-frame" src="{frames["src"][start]}" '
        f'alt="{html.escape(frames["alt"][start])}"></div>'
        '<p class="tg-narrow">The picture is wider than the screen: scroll it sideways.</p>'
        f'<div class="tg-readout">{frames["readout"][start]}</div>'
        f'<div class="tg-controls"><button type="button" aria-pressed="false">\u25b6 Play</button> '
        f'<input type="range" min="0" max="{len(frames["src"]) - 1}" step="1" value="{start}" '
        f'aria-label="{code}" aria-valuetext="{html.escape(frames["label"][start])}"> '
        f'<span class="tg-value" aria-live="polite">{html.escape(frames["label"][start])}</span>'
        "</div>"
        f'<script type="application/json">{data}</script>'
        f"<script>{_SCRIPT % {'id': json.dumps(uid), 'start': start}}</script></div></div>"
    )
