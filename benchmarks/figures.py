"""Figures under a dragging hand: one update versus re-creating the figure, and a burst.

Every interactive figure (each subclass of ``InteractiveFigure``) is measured the same way, in
this process with the Agg renderer and the same PNG encoding the kernel uses.
"""

from __future__ import annotations

import asyncio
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
        fresh = type(fig).__new__(type(fig))
        fresh.controls = fig.controls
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
    return rows
