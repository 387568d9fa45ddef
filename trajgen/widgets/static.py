"""The static-site form of an interactive figure: no kernel, so no live controls.

It shows the default state as a plain ``<img>`` and, below it, a precomputed animation of the
figure's main control: frames rendered in the build, a range input to scrub them and a play
button, driven by a few lines of inline JavaScript (nothing is loaded from elsewhere).
"""

from __future__ import annotations

import hashlib
import html
import json

from .base import png_data_url, render_png

_SCRIPT = """
(function () {
  var root = document.getElementById(%(id)s);
  var frames = JSON.parse(root.querySelector('script[type="application/json"]').textContent);
  var img = root.querySelector('img.tg-frame'), range = root.querySelector('input'),
      label = root.querySelector('.tg-value'), button = root.querySelector('button'), timer = null;
  function show(i) {
    img.src = frames.src[i]; img.alt = frames.alt[i];
    range.value = i; label.textContent = frames.label[i];
  }
  range.addEventListener('input', function () { show(+range.value); });
  button.addEventListener('click', function () {
    if (timer) { clearInterval(timer); timer = null; button.textContent = '\\u25B6 Play'; return; }
    button.textContent = '\\u275A\\u275A Pause';
    timer = setInterval(function () {
      var i = (+range.value + 1) %% frames.src.length; show(i);
      if (i === frames.src.length - 1) {
        clearInterval(timer); timer = null; button.textContent = '\\u25B6 Play';
      }
    }, 150);
  });
  show(0);
})();
"""


def _label(name: str, value) -> str:
    if isinstance(value, float):
        return f"{name} = {value:.3g}"
    return f"{name} = {value}"


def static_figure_html(figure) -> str:
    """HTML for ``figure`` (an :class:`~trajgen.widgets.base.InteractiveFigure`), no kernel."""
    name = figure.main_control
    default = figure.params
    alt = figure.alt or type(figure).__name__
    figure.update(figure.model(**default))
    still = png_data_url(render_png(figure.fig))
    frames = {"src": [], "alt": [], "label": []}
    for value in figure.static_values():
        figure.update(figure.model(**{**default, name: value}))
        frames["src"].append(png_data_url(render_png(figure.fig)))
        frames["label"].append(_label(name, value))
        frames["alt"].append(f"{alt} ({_label(name, value)})")
    figure.update(figure.model(**default))  # leave the figure as the controls say
    uid = "tg-" + hashlib.sha1("".join(frames["src"]).encode()).hexdigest()[:10]
    data = json.dumps(frames).replace("</", "<\\/")
    return (
        f'<div class="tg-static" id="{uid}">'
        f'<img class="tg-still" src="{still}" alt="{html.escape(alt)}">'
        f'<div class="tg-anim"><p class="tg-caption">Precomputed: drag the slider or press Play to '
        f"change <code>{html.escape(name)}</code>. Open this chapter as a notebook for the live "
        "figure with every control.</p>"
        f'<img class="tg-frame" src="{frames["src"][0]}" alt="{html.escape(frames["alt"][0])}">'
        f'<div class="tg-controls"><button type="button">\u25b6 Play</button> '
        f'<input type="range" min="0" max="{len(frames["src"]) - 1}" step="1" value="0" '
        f'aria-label="{html.escape(name)}"> <span class="tg-value"></span></div>'
        f'<script type="application/json">{data}</script>'
        f"<script>{_SCRIPT % {'id': json.dumps(uid)}}</script></div></div>"
    )
