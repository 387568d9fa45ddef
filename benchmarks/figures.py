"""Figures under a dragging hand: one update versus re-creating the figure, and a burst.

Every interactive figure (each subclass of ``InteractiveFigure``) is measured the same way, in
this process with the Agg renderer and the same PNG encoding the kernel uses. A figure with
handles is also dragged on its ipympl canvas: mouse messages as the page sends them, through
ipympl's own handler, each draw sending its changed pixels as in JupyterLab.
"""

from __future__ import annotations

import asyncio
import copy
import gc
import time

import numpy as np

from trajgen.widgets.base import InteractiveFigure, figure_classes, new_figure, render_png


def _values(fig: InteractiveFigure, n: int) -> list:
    vals = list(fig.static_values())
    idx = np.linspace(0, len(vals) - 1, n).round().astype(int)
    return [vals[i] for i in idx]


def update_times(fig: InteractiveFigure, n: int = 30):
    """Seconds per change of the main control: in place (what a redraw does: model, moved
    artists, render through the blitter), and re-created from scratch and drawn whole."""
    name = fig.main_control
    inplace, rebuilt = [], []
    for v in _values(fig, n):
        params = {**fig.params, name: v}
        t0 = time.perf_counter()
        fig.update(fig.model(**params))
        fig.blitter.render()
        t1 = time.perf_counter()
        inplace.append(t1 - t0)
        # the baseline: what a naive figure does on every change
        t0 = time.perf_counter()
        fresh = copy.copy(fig)  # the same state; build() gives it artists of its own
        frame = fresh.model(**params)
        fresh.fig = new_figure(*fig.size)
        fresh.build(frame)
        fresh.update(frame)
        render_png(fresh.fig)
        rebuilt.append(time.perf_counter() - t0)
    return np.array(inplace), np.array(rebuilt)


def _distinct_values(fig: InteractiveFigure, n: int) -> list:
    """``n`` different values of the main control, low to high (a drag across its range)."""
    w = fig.controls[fig.main_control]
    vals = np.linspace(w.min, w.max, n)
    if isinstance(w.value, int):
        vals = np.unique(vals.round().astype(int))
    return [type(w.value)(v) for v in vals]


def burst(fig: InteractiveFigure, naive: bool, n: int = 60, rate: float = 60.0):
    """Deliver ``n`` changes at ``rate`` per second through an event loop, as comm messages are.

    A change "arrives" at its scheduled time; a synchronous draw blocks the loop, so later
    changes are handled late, as in a kernel. ``naive`` wires the observer to draw on every
    change. Returns (seconds from the arrival of the last change until the final value is
    drawn, number of draws).
    """
    name = fig.main_control
    values = _distinct_values(fig, n)
    control = fig.controls[name]
    control.value = values[0]
    drawn = []

    def draw():
        fig.redraw()
        drawn.append((time.perf_counter(), fig.params[name]))

    fig.throttle._draw = draw
    handler = (lambda _c: draw()) if naive else fig._on_change
    control.unobserve(fig._on_change, names="value")
    control.observe(handler, names="value")

    async def deliver():
        start = time.perf_counter() + 0.05
        loop = asyncio.get_running_loop()
        for i, v in enumerate(values[1:], 1):
            loop.call_later(start + i / rate - time.perf_counter(), setattr, control, "value", v)
        while not drawn or drawn[-1][1] != values[-1]:
            await asyncio.sleep(0.002)
        return drawn[-1][0] - (start + (len(values) - 1) / rate)

    try:
        latency = asyncio.run(deliver())
    finally:
        control.unobserve(handler, names="value")
        control.observe(fig._on_change, names="value")
        fig.throttle._draw = fig.redraw
    return latency, len(drawn)


def _gesture(fig: InteractiveFigure, n: int):
    """Pointer positions [canvas px, from the bottom left] of a drag: the first handle pressed
    and moved right by 2 px a move; or, for a figure without handles (the flatness explorer),
    a hover along its curve. Returns (press point or None, n move points)."""
    if fig.drag.handles:
        x, y = fig.drag.handles[0].pixel(fig.params)
        return (x, y), [(x + 2.0 * i, y) for i in range(1, n + 1)]
    curve = fig.ax.transData.transform(fig.frame["path"])
    idx = np.linspace(len(curve) // 4, 3 * len(curve) // 4, n).round().astype(int)
    return None, [tuple(curve[i] + 2.0) for i in idx]


def drag_burst(fig: InteractiveFigure, naive: bool, n: int = 60, rate: float = 60.0):
    """``n`` mouse moves at ``rate`` per second on the figure's canvas, as comm messages from
    the page arrive: ipympl's handler turns them into canvas events. ``naive`` redraws on every
    move instead of through the throttle. Returns (seconds from the arrival of the last move
    until it is drawn, the draws from the first move until then, and their durations [s]).
    The press (and its draw, the first since the figure was built) comes before the moves."""
    canvas = fig.fig.canvas
    height = canvas.get_renderer().height
    press, moves = _gesture(fig, n)
    drawn, durations = [], []  # (start, end, params) of each draw; seconds per draw

    def draw():
        t0 = time.perf_counter()
        fig.redraw()
        drawn.append((t0, time.perf_counter(), fig.params))

    def send(kind, x, y, buttons):
        # what ipympl's page sends: y from the top, JS button numbers
        msg = {"type": kind, "x": x, "y": height - y, "button": 0, "buttons": buttons}
        canvas.handle_event({**msg, "modifiers": [], "guiEvent": None})

    fig.throttle._draw = draw
    if naive:
        fig.throttle.request = draw  # the naive figure: one draw per mouse event
    held = int(press is not None)

    async def deliver():
        loop = asyncio.get_running_loop()
        to_perf = time.perf_counter() - loop.time()
        if press:
            send("button_press", *press, 1)
        start = loop.time() + 0.05
        for i, (x, y) in enumerate(moves):
            loop.call_at(start + i / rate, send, "motion_notify", x, y, held)
        last = start + (n - 1) / rate
        await asyncio.sleep(last + 0.001 - loop.time())  # wakes after every move is handled
        target = fig.params
        while not drawn or drawn[-1][2] != target:
            await asyncio.sleep(0.002)
        end = next(e for _, e, p in drawn if p == target)
        burst = [(b, e) for b, e, _ in drawn if start + to_perf <= e <= end]
        durations.extend(e - b for b, e in burst)
        return end - (last + to_perf), len(burst)

    try:
        latency, draws = asyncio.run(deliver())
    finally:
        if press:
            send("button_release", *moves[-1], 0)
        vars(fig.throttle).pop("request", None)  # the class' method again
        fig.throttle._draw = fig.redraw
    return latency, draws, durations


def run() -> list[dict]:
    rows = []
    for cls in figure_classes():
        gc.collect()  # each figure starts clean, as in its own chapter's kernel
        fig = cls()
        whole = fig.blitter.full_draws
        inplace, rebuilt = update_times(fig)
        whole = fig.blitter.full_draws - whole
        med, base = float(np.median(inplace)), float(np.median(rebuilt))
        rows.append(
            {
                "group": "figures",
                "what": f"{cls.__name__}: one update (median / p95; {whole} of {len(inplace)} "
                "drawn whole)",
                "value": f"{med * 1e3:.0f} / {np.percentile(inplace, 95) * 1e3:.0f} ms",
                "baseline": f"re-created: {base * 1e3:.0f} / "
                f"{np.percentile(rebuilt, 95) * 1e3:.0f} ms",
                "ratio": base / med,
                "target": ">= 2x faster",
                "met": base / med >= 2,
            }
        )
        # the last change lands at a random point of a draw: the median of five bursts
        runs = [burst(fig, naive=False) for _ in range(5)]
        lat, draws = float(np.median([r[0] for r in runs])), max(r[1] for r in runs)
        nlat, ndraws = burst(cls(), naive=True)
        rows.append(
            {
                "group": "figures",
                "what": f"{cls.__name__}: burst of 60 at 60/s, final value shown after "
                "(median of 5)",
                "value": f"{lat * 1e3:.0f} ms, {draws} draws",
                "baseline": f"naive: {nlat * 1e3:.0f} ms, {ndraws} draws",
                "ratio": nlat / max(lat, 1e-3),
                "target": f"<= one update + 50 ms ({(med + 0.05) * 1e3:.0f} ms), "
                f"<= 1 draw per update time",
                # the burst lasts one second: at most one draw per update time in it, plus the last
                "met": lat <= med + 0.05 and draws <= 1 + 1.0 / med,
            }
        )
        if cls.handled_directly():
            rows.append(drag_row(cls))
    return rows


def drag_row(cls) -> dict:
    """A drag on the ipympl canvas: throttled (median of 3) against a redraw per mouse move."""
    gc.collect()
    figs = [cls(draggable=True) for _ in range(4)]
    runs = [drag_burst(f, naive=False) for f in figs[:3]]
    lat, draws = float(np.median([r[0] for r in runs])), max(r[1] for r in runs)
    per_draw = float(np.median([d for r in runs for d in r[2]]))  # one update, in these drags
    nlat, ndraws, _ = drag_burst(figs[3], naive=True)
    handles = figs[0].drag.handles
    what = f"drag of `{handles[0].name}`" if handles else "hover on the curve"
    seconds = 1.0  # the 60 moves at 60/s
    return {
        "group": "figures",
        "what": f"{cls.__name__}: {what}, 60 mouse moves at 60/s on the ipympl canvas, "
        "final position shown after (median of 3)",
        "value": f"{lat * 1e3:.0f} ms, {draws} draws",
        "baseline": f"naive redraw per move: {nlat * 1e3:.0f} ms, {ndraws} draws",
        "ratio": nlat / max(lat, 1e-3),
        "target": f"<= one update ({per_draw * 1e3:.0f} ms, median) + 50 ms, "
        "<= 1 draw per update time",
        # the moves last a second: at most one draw per update time in it, plus the last
        "met": lat <= per_draw + 0.05 and draws <= 1 + (seconds + lat) / per_draw,
    }
