"""Every panel value a client sends is checked against what the panel offers, before viser
takes it.

viser applies a client's ``GuiUpdateMessage`` as it comes: any property the message names
(``disabled``, ``max``, ``options`` as well as ``value``), a number outside the field's
``min``/``max``, a dropdown value that is not among its options, a tick of a disabled
checkbox (the panel's *Robot catches alone* before a model is loaded).  A browser never sends
such a message; a forged client can.  :func:`guard_gui_updates` puts :func:`refusal` in front
of viser's own handler: a refused update changes nothing, runs no callback, is logged, and the
client that sent it gets a notification naming the field and the reason, and its field back at
the server's value.

A number outside the field's range is the exception: a browser sends one on the way to
another (the "5" of "500" in a field from 10, the "0" of "0.05"), since viser's field sends
every keystroke.  It is dropped as the others are, without a notification, and the field is
left as the operator typed it: putting the server's value back mid-typing made "500" read
"001000" and "0.05" apply 0.052.  The field (Mantine's) clamps its value into its range when
it loses focus and sends that, so the server and the page agree once the operator leaves it.
"""

from __future__ import annotations

import logging
import math
from typing import Any

from viser import _messages

log = logging.getLogger(__name__)

#: the longest text a client may put in a text field, characters
MAX_TEXT = 1000


class OutOfRange(str):
    """A refusal of a number outside its field's range (see the module docstring)."""


def refusal(state: Any, updates: dict[str, Any]) -> str | None:
    """Why the client update ``updates`` of the GUI input whose viser state is ``state`` is
    refused, or None: only ``value`` may change, not of a disabled or hidden input, and the
    value must be of the input's kind and within what it offers (a number within ``min`` and
    ``max``, whole when the field is; a dropdown's option; a checkbox's bool; text not
    overlong)."""
    props = state.props
    label = getattr(props, "label", None) or "a field"
    if set(updates) - {"value"}:
        names = ", ".join(sorted(set(updates) - {"value"}))
        return f"{label}: a client may change only its value, not {names}"
    if getattr(props, "disabled", False) or not getattr(props, "visible", True):
        return f"{label} is disabled"
    if "value" not in updates or state.is_button:
        return None
    value, current = updates["value"], state.value
    if hasattr(props, "options"):
        if value not in props.options:
            return f"{label}: {str(value)[:80]!r} is not one of its options"
        return None
    if isinstance(current, bool):
        return None if isinstance(value, bool) else f"{label}: expects true or false"
    if isinstance(current, int | float):
        if isinstance(value, bool) or not isinstance(value, int | float):
            return f"{label}: expects a number, got {str(value)[:80]!r}"
        if not math.isfinite(value):
            return f"{label}: expects a finite number, got {value!r}"
        low, high = getattr(props, "min", None), getattr(props, "max", None)
        if low is not None and value < low:
            return OutOfRange(f"{label}: {value:g} is below its minimum {low:g}")
        if high is not None and value > high:
            return OutOfRange(f"{label}: {value:g} is above its maximum {high:g}")
        if isinstance(current, int) and value != int(value):
            return f"{label}: expects a whole number, got {value!r}"
        return None
    if isinstance(current, str):
        if not isinstance(value, str):
            return f"{label}: expects text"
        if len(value) > MAX_TEXT:
            return f"{label}: text of {len(value)} characters is over the {MAX_TEXT} limit"
    return None


def guard_gui_updates(server: Any) -> None:
    """Check every client update of ``server``'s GUI inputs with :func:`refusal` before viser
    applies it (see the module docstring)."""
    gui = server.gui
    interface = server._websock_server  # viser 1.1: the handlers of incoming messages
    original = gui._handle_gui_updates
    interface.unregister_handler(_messages.GuiUpdateMessage, original)

    async def checked(client_id: int, message: _messages.GuiUpdateMessage) -> None:
        handle = gui._gui_input_handle_from_uuid.get(message.uuid, None)
        if handle is None or handle._impl.removed:
            return await original(client_id, message)
        why = refusal(handle._impl, dict(message.updates))
        if why is None:
            return await original(client_id, message)
        if isinstance(why, OutOfRange):  # typing on its way to a number in range
            log.info("panel update not applied (client %s): %s", client_id, why)
            return None
        log.warning("panel update refused (client %s): %s", client_id, why)
        client = server._connected_clients.get(client_id)
        if client is not None:
            client.add_notification(
                "Refused", why, color="red", auto_close_seconds=8.0, with_close_button=True
            )
            # the client's field shows what it sent: put the server's value back there
            client._websock_connection.queue_message(
                _messages.GuiUpdateMessage(message.uuid, {"value": handle._impl.value})
            )
        return None

    interface.register_handler(_messages.GuiUpdateMessage, checked)
