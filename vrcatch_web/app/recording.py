"""The app's session recorder: which session finished throws go to, switchable from the panel.

:class:`SessionRecorder` is what the control loop holds as its ``recorder``.  It forwards each
:class:`~vrcatch_web.sessions.ThrowRecord` to the current
:class:`~vrcatch_web.sessions.SessionWriter`, numbering throws by the session
(``writer.next_id``), and lets the panel start a new session or continue an existing one at any
time.  Without a chosen session it creates one named ``session-YYYYmmdd-HHMMSS`` at the first
finished throw, so nothing is lost and no empty sessions pile up.
"""

from __future__ import annotations

import dataclasses
import threading
from collections.abc import Callable
from datetime import datetime
from pathlib import Path
from typing import Any

from vrcatch_web import sessions, world


class SessionRecorder:
    """Thread-safe proxy from the control loop to the current session writer."""

    def __init__(self, sessions_dir: Path, meta: Callable[[], dict[str, Any]]) -> None:
        self.sessions_dir = Path(sessions_dir)
        self._meta = meta
        self._lock = threading.Lock()
        self._writer: sessions.SessionWriter | None = None
        #: (id, outcome) of every throw in the current session, oldest first
        self.index: list[tuple[int, str]] = []
        #: the throws already in the session when it was last opened (for the scene's markers)
        self.loaded_throws: list[sessions.ThrowRecord] = []
        self.last_error = ""

    @property
    def name(self) -> str | None:
        """The current session's name (None until one is chosen or the first throw ends)."""
        writer = self._writer
        return None if writer is None else writer.name

    @property
    def count(self) -> int:
        """Throws in the current session."""
        writer = self._writer
        return 0 if writer is None else writer.count

    def new(self, name: str) -> sessions.SessionWriter:
        """Start recording into a new session ``name`` (validated; refused if it exists)."""
        name = sessions.validate_session_name(name)
        writer = sessions.SessionWriter.create(
            name, meta=self._meta(), sessions_dir=self.sessions_dir
        )
        self._switch(writer, [])
        self.loaded_throws = []
        return writer

    def open(self, name: str) -> sessions.SessionWriter:
        """Continue recording into the existing session ``name`` (torn tail repaired); refused
        (``ValueError``, before anything is changed) when it was recorded in another world
        model (``physics``) or another scenario (start, velocity box, sphere, arm, ...)."""
        name = sessions.validate_session_name(name)
        if name == self.name:  # (its lock is this app's: "another writer" would be wrong)
            raise ValueError(f"session {name!r} is the one being recorded now")
        writer = sessions.SessionWriter.open(  # the world checked once held, before a repair
            name,
            sessions_dir=self.sessions_dir,
            check=lambda meta: self._refuse_another_world(name, meta),
        )
        try:
            loaded = sessions.load_session(writer.path)
            index = [(r.id, r.outcome) for r in loaded.throws]
        except Exception:
            writer.close()
            raise
        self._switch(writer, index)
        self.loaded_throws = list(loaded.throws)
        return writer

    def _refuse_another_world(self, name: str, stored: dict[str, Any]) -> None:
        """``ValueError`` when session ``name`` (its meta ``stored``) was recorded in another
        world than this app's: its new throws would sit under a meta that says otherwise, and
        a data set would take them as the meta's.  A scenario that cannot be read is refused
        too."""
        scenario = sessions.make_meta(name, self._meta())["scenario"]
        here = sessions.scenario_physics(scenario)
        if stored["physics"] != here:
            raise ValueError(
                f"session {name!r} was recorded with physics {stored['physics']!r} and "
                f"this app runs {here!r}: its throws would sit under a meta that says "
                f"otherwise.  Start a new session, or serve with --physics {stored['physics']}"
            )
        try:
            recorded = world.Scenario.from_dict(stored["scenario"], source="its meta's scenario")
        except ValueError as exc:
            raise ValueError(f"session {name!r} cannot be continued: {exc}") from None
        differ = world.Scenario.from_dict(scenario).differences(recorded, catch_only=True)
        if differ:
            raise ValueError(
                f"session {name!r} was recorded in another scenario (it differs in "
                f"{', '.join(differ)}): its throws would sit under a meta that says otherwise.  "
                "Start a new session, or serve with the session's scenario"
            )

    def open_or_create(self, name: str) -> sessions.SessionWriter:
        """:meth:`open` if the session exists, else :meth:`new`."""
        if sessions.session_path(sessions.validate_session_name(name), self.sessions_dir).is_dir():
            return self.open(name)
        return self.new(name)

    def _switch(self, writer: sessions.SessionWriter, index: list[tuple[int, str]]) -> None:
        with self._lock:
            old, self._writer = self._writer, writer
            self.index = index
        if old is not None:
            old.close()

    def append(self, record: sessions.ThrowRecord) -> None:
        """Write one finished throw to the current session (creating one if needed)."""
        with self._lock:
            if self._writer is None:
                self._writer = self._create_auto()
                self.index = []
            writer = self._writer
            if record.id != writer.next_id:
                record = dataclasses.replace(record, id=writer.next_id)
            writer.append(record)
            self.index.append((record.id, record.outcome))

    @property
    def meta_error(self) -> str:
        """Why the session's meta.json was not updated after the last throw (which is on
        disk), "" when it was."""
        writer = self._writer
        return "" if writer is None else writer.meta_error

    def _create_auto(self) -> sessions.SessionWriter:
        stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
        for suffix in ["", *(f"-{i}" for i in range(1, 100))]:
            name = f"session-{stamp}{suffix}"
            if not sessions.session_path(name, self.sessions_dir).exists():
                return sessions.SessionWriter.create(
                    name, meta=self._meta(), sessions_dir=self.sessions_dir
                )
        raise FileExistsError(f"no free automatic session name for {stamp} in {self.sessions_dir}")

    def load_throw(self, throw_id: int) -> sessions.ThrowRecord:
        """Read one throw of the current session back from disk."""
        writer = self._writer
        if writer is None:
            raise ValueError("no session yet: throw a ball first")
        return sessions.load_session(writer.path).throw(int(throw_id))

    def close(self) -> None:
        """Close the current writer (releases the session's lock)."""
        with self._lock:
            writer, self._writer = self._writer, None
        if writer is not None:
            writer.close()
