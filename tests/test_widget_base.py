"""The shared figure machinery: coalesced redraws, messages, static form."""

import asyncio
import time

from trajgen.widgets import cubic_explorer
from trajgen.widgets.base import Throttle, add_message, new_figure, show_message


def test_throttle_draws_at_once_outside_an_event_loop():
    calls = []
    th = Throttle(lambda: calls.append(1))
    for _ in range(5):
        th.request()
    assert len(calls) == 5


def test_throttle_coalesces_a_burst_and_draws_the_last_state():
    state = {"value": None, "drawn": []}

    def draw():
        time.sleep(0.02)  # a draw that costs something
        state["drawn"].append(state["value"])

    async def burst():
        th = Throttle(draw, gap=0.05)
        for i in range(60):  # 60 changes at about 600 per second
            state["value"] = i
            th.request()
            await asyncio.sleep(0.001)
        await asyncio.sleep(0.3)
        return th

    th = asyncio.run(burst())
    assert state["drawn"][-1] == 59  # the final value is shown
    assert len(state["drawn"]) < 10  # not one draw per event
    assert th.draws == len(state["drawn"])


def test_figure_in_an_event_loop_shows_the_final_value_after_a_burst():
    async def drag():
        fig = cubic_explorer()
        for T in [2.0 + 0.05 * i for i in range(1, 41)]:
            fig.set(T=T)
            await asyncio.sleep(0.002)
        await asyncio.sleep(0.5)
        return fig

    fig = asyncio.run(drag())
    assert fig.line_x.get_data()[0][-1] == fig.params["T"] == 4.0
    assert fig.throttle.draws < 40


def test_message_is_wrapped_and_hidden_when_empty():
    fig = new_figure(4, 3)
    m = add_message(fig)
    assert show_message(m, "word " * 30) and m.get_visible() and "\n" in m.get_text()
    assert not show_message(m, "") and not m.get_visible()
