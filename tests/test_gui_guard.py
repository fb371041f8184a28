"""A client's panel updates within what the panel offers (``app/gui_guard.py``): forged
``GuiUpdateMessage``s through viser's own incoming-message path, first with no page, then as
the client of a real page in headless Chromium, which is told why."""

from __future__ import annotations

import asyncio
import math
from typing import Any

import pytest
from helpers import BROWSER_WAIT, open_page, wait_for
from viser import _messages

WAIT = 30.0


def send(app: Any, handle: Any, updates: dict[str, Any], client_id: int = -1) -> None:
    """``updates`` of ``handle`` as client ``client_id`` sends them: through viser's handlers
    of incoming messages, the ones a real client's messages go through."""
    message = _messages.GuiUpdateMessage(handle._impl.uuid, updates)
    interface = app.server._websock_server
    coroutine = interface._handle_incoming_message(client_id, message)
    asyncio.run_coroutine_threadsafe(coroutine, app.server.gui._event_loop).result(WAIT)


def forged(app: Any) -> list[tuple[Any, dict[str, Any], str]]:
    """(input, update, the reason's words) a browser never sends; each is refused."""
    panel = app.panel
    return [
        (panel.autonomous, {"value": True}, "Robot catches alone is disabled"),
        (panel.autonomous, {"disabled": False}, "only its value, not disabled"),
        (panel.catch_with, {"value": "elbow"}, "'elbow' is not one of its options"),
        (panel.auto_n, {"value": 10**9}, "above its maximum"),
        (panel.auto_n, {"value": 2.5}, "whole number"),
        (panel.auto_n, {"value": "ten"}, "expects a number"),
        (panel.experiments_panel.n_throws, {"value": 0}, "below its minimum 10"),
        (panel.experiments_panel.n_throws, {"value": 60000}, "above its maximum 20000"),
        (panel.studies_panel.seeds, {"value": 100000}, "above its maximum 100"),
        (panel.studies_panel.study, {"value": "nope"}, "'nope' is not one of its options"),
        (panel.time_scale, {"value": math.nan}, "expects a finite number"),
    ]


def test_a_forged_update_changes_nothing_and_a_browsers_own_goes_through(make_app) -> None:
    app = make_app()
    for handle, updates, _ in forged(app):
        before = (handle.value, handle.disabled)
        send(app, handle, updates)
        assert (handle.value, handle.disabled) == before, (handle.label, updates)
    send(app, app.panel.auto_n, {"value": 25})  # within the field: taken
    assert app.panel.auto_n.value == 25
    send(app, app.panel.catch_with, {"value": "hand"})
    assert app.panel.catch_with.value == "hand"


@pytest.mark.browser
def test_a_panel_change_with_the_loop_down_is_said_in_the_panel(make_app) -> None:
    """Time scale, Catch with and a model loaded with Robot catches alone on sent to a dead
    loop without the guard the panel's buttons have: the RuntimeError left viser's callback
    and the panel said nothing."""
    app = make_app()
    with open_page(app):  # (viser runs a field's callbacks for a connected client only)
        wait_for(lambda: len(app.server._connected_clients) == 1, BROWSER_WAIT, "the page")
        (client_id,) = app.server._connected_clients
        app.loop.stop()
        send(app, app.panel.time_scale, {"value": 0.3}, client_id)  # (the callback: a thread)
        wait_for(lambda: "**not applied:**" in app.panel.time_scale_note.content, WAIT, "a note")
        assert app.time_scale != 0.3 and app.panel.time_scale.value == app.time_scale
        send(app, app.panel.catch_with, {"value": "hand"}, client_id)
        wait_for(
            lambda: "**Catch with not applied:**" in app.panel._shown.get("session_note", ""),
            WAIT,
            "the catch-with note",
        )
        assert app.panel.catch_with.value == app.catch_with == "gripper"
    app.panel.autonomous.value = True
    app.panel._shown.pop("session_note")
    app.panel.model_loaded(None)  # the Train tab's "no model" with the policy on
    assert "**SetPolicy not sent:**" in app.panel._shown["session_note"]


@pytest.mark.browser
def test_the_page_that_sent_a_forged_update_is_told_why(make_app) -> None:
    app = make_app()
    with open_page(app) as page:
        wait_for(lambda: len(app.server._connected_clients) == 1, BROWSER_WAIT, "the page")
        (client_id,) = app.server._connected_clients
        for handle, updates, why in forged(app)[:3]:
            send(app, handle, updates, client_id)
            page.get_by_text(why).first.wait_for(timeout=BROWSER_WAIT * 1000)
        assert not app.panel.autonomous.value and app.panel.autonomous.disabled


@pytest.mark.browser
def test_a_number_typed_key_by_key_is_the_number_typed(make_app) -> None:
    """viser's field sends every keystroke: the "5" of "500" in a field from 10, the "0" of
    "0.05".  Refused with the server's value put back mid-typing, "500" read "001000" and
    "0.05" applied 0.052.  A number left outside the range is brought into it as the field
    loses focus (the field clamps it), so page and server agree."""
    from test_browser_workflow import field

    app = make_app()
    throws = app.panel.experiments_panel.n_throws
    rate = app.panel.train_panel.learning_rate
    with open_page(app) as page:
        for tab, handle, typed, wanted in (
            ("Experiments", throws, "500", 500),
            ("Train", rate, "0.05", 0.05),
            ("Experiments", throws, "5", 10),  # below its minimum, 10: the minimum
        ):
            page.get_by_role("tab", name=tab).click()
            box = field(page, handle.label)
            box.click()
            box.press("Control+a")
            box.press_sequentially(typed, delay=120)  # a person's pace, slower than the throttle
            box.press("Tab")  # leaves the field
            wait_for(lambda h=handle, w=wanted: h.value == w, BROWSER_WAIT, f"{typed} applied")
            assert float(box.input_value()) == wanted
        assert page.get_by_text("Refused").count() == 0
