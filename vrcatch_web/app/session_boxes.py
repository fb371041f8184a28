"""One checkbox per recorded session, in a panel folder: what the Train and Compare tabs choose
sessions with."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import viser


def session_label(name: str, shown: str) -> str:
    """A session checkbox's label: ``NAME (N throws)`` or ``NAME (damaged)``."""
    return f"{name} ({shown})"


def refresh_session_boxes(
    gui: Any, folder: Any, sessions_dir: Path, boxes: dict[str, viser.GuiCheckboxHandle]
) -> dict[str, viser.GuiCheckboxHandle]:
    """Replace ``boxes`` (in ``folder``) with one checkbox per session of ``sessions_dir``,
    those that were ticked still ticked; a damaged session is listed (its hint says the file
    and why) but cannot be chosen.  Returns the new boxes by session name."""
    from vrcatch_web import sessions

    chosen = {name for name, box in boxes.items() if box.value}
    for box in boxes.values():
        box.remove()
    fresh: dict[str, viser.GuiCheckboxHandle] = {}
    with folder:
        for info in sessions.list_sessions(sessions_dir):
            shown = "damaged" if info.damaged else f"{info.throws} throws"
            fresh[info.name] = gui.add_checkbox(
                session_label(info.name, shown),
                info.name in chosen and not info.damaged,
                disabled=info.damaged,
                hint=info.problem or f"created {info.created}",
            )
    return fresh


def chosen_sessions(boxes: dict[str, viser.GuiCheckboxHandle]) -> list[str]:
    """The names of the ticked sessions, in the folder's order."""
    return [name for name, box in boxes.items() if box.value]
