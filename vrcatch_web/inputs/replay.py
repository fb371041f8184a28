"""Replay of recorded throws: an input device that plays back the operator's hand and grip.

``replay:SESSION/THROW_ID`` plays one throw of ``sessions/SESSION``; ``replay:SESSION`` plays all
of its throws in file order.  The samples are timestamped on the clock the control loop gives
(``clock=`` keyword: a callable returning seconds, or an object with ``now()``; default
``time.monotonic``).  Recorded times ``t`` are flight seconds after the ball's launch; a sample
plays ``t / time_scale`` clock seconds after the launch, with ``time_scale`` the record's own
(the default: the operator's motion as it happened) or the one given (the loop's current one).

Two ways to line the playback up with the world:

* ``sync="launch"`` (default): a throw starts playing when the control loop reports a launch
  through :meth:`ReplayInput.observe_throw` (the :class:`~vrcatch_web.inputs.base.ObservesThrows`
  hook), so the hand moves relative to the ball as it did when recorded.  Launch the same ball
  with :meth:`ReplayInput.next_throw` (its ``start`` and ``velocity``) to reproduce the throw.
* ``sync="free"``: playback starts at :meth:`~ReplayInput.connect` and the throws follow one
  another with ``gap`` seconds between them; launches are ignored.

Before a throw starts the device holds that throw's first sample; after the last throw it holds
the last sample.  While holding, samples carry the current time (the hand is still and seen).
The recorded hand is in the robot frame (``HandSample.frame == "robot"``).

:func:`recorded_series` returns the series of one throw for drawing it (the app's "Replay throw").
"""

from __future__ import annotations

import logging
import os
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from vrcatch_web.inputs.base import HandSample, InputStatus, register_input
from vrcatch_web.sessions import (
    DEFAULT_SESSIONS_DIR,
    Session,
    SessionError,
    ThrowRecord,
    load_session,
    validate_session_name,
)

log = logging.getLogger(__name__)

SCHEME = "replay"
Sync = Literal["launch", "free"]


def parse_replay_spec(spec: str) -> tuple[str, int | None]:
    """``"replay:NAME"`` -> ``(NAME, None)``; ``"replay:NAME/7"`` -> ``(NAME, 7)``.

    ``ValueError`` naming the spec when the name is not a valid session name or the throw id is
    not a non-negative integer.
    """
    scheme, _, rest = spec.partition(":")
    if scheme != SCHEME or not rest:
        raise ValueError(f"input {spec!r}: expected 'replay:SESSION' or 'replay:SESSION/THROW_ID'")
    if "," in rest or "=" in rest:  # neither is in a session name: options were meant
        raise ValueError(
            f"input {spec!r}: replay takes no options; expected 'replay:SESSION' or "
            "'replay:SESSION/THROW_ID'"
        )
    name, sep, throw_text = rest.partition("/")
    try:
        validate_session_name(name)
    except ValueError as exc:
        raise ValueError(f"input {spec!r}: {exc}") from None
    if not sep:
        return name, None
    if not throw_text.isdigit() or not throw_text.isascii():
        raise ValueError(
            f"input {spec!r}: throw id must be a non-negative integer, got {throw_text!r}"
        )
    return name, int(throw_text)


def _as_session(session: Session | str | os.PathLike[str], sessions_dir: Path | str) -> Session:
    return session if isinstance(session, Session) else load_session(session, sessions_dir)


def recorded_series(
    session: Session | str | os.PathLike[str],
    throw_id: int,
    *,
    sessions_dir: Path | str = DEFAULT_SESSIONS_DIR,
) -> dict[str, np.ndarray]:
    """The recorded time series of one throw: ``t`` (T,), ``ball`` (T, 3), ``hand`` (T, 3),
    ``grip`` (T,), ``q`` (T, 6) (read-only arrays; NaN where nothing was recorded).

    ``session`` is a loaded :class:`Session`, a session name or a folder path.  ``KeyError``
    names the session when the throw is absent.  The full record (outcome, catch point) is
    ``load_session(...).throw(throw_id)``.
    """
    return dict(_as_session(session, sessions_dir).throw(throw_id).series)


@dataclass(frozen=True)
class _Track:
    """The playable part of one throw: rows where hand and grip were recorded.

    Times are clock seconds after the launch: recorded flight time divided by the time scale.
    """

    record: ThrowRecord
    t: np.ndarray  # (K,) clock seconds after launch
    hand: np.ndarray  # (K, 3)
    grip: np.ndarray  # (K,) bool
    rate_hz: float
    first_t: float  # clock seconds after launch of the first recorded sample
    duration: float  # clock seconds after launch of the last recorded sample

    @classmethod
    def of(cls, record: ThrowRecord, time_scale: float | None) -> _Track:
        series = record.series
        scale = record.time_scale if time_scale is None else time_scale
        times = series["t"] / scale
        ok = np.isfinite(series["hand"]).all(axis=1) & np.isfinite(series["grip"])
        t = times[ok]
        dt = np.diff(t)
        dt = dt[dt > 0]
        rate = float(1.0 / np.median(dt)) if dt.size else 0.0
        first, last = (float(times[0]), float(times[-1])) if times.size else (0.0, 0.0)
        return cls(record, t, series["hand"][ok], series["grip"][ok] >= 0.5, rate, first, last)

    def first(self) -> tuple[np.ndarray, bool] | None:
        return (self.hand[0], bool(self.grip[0])) if self.t.size else None

    def last(self) -> tuple[np.ndarray, bool] | None:
        return (self.hand[-1], bool(self.grip[-1])) if self.t.size else None


class ReplayInput:
    """Plays back the hand and grip of recorded throws as an input device (scheme ``replay``)."""

    def __init__(
        self,
        session: str | os.PathLike[str],
        throw_id: int | None = None,
        *,
        sessions_dir: Path | str = DEFAULT_SESSIONS_DIR,
        clock: Callable[[], float] | Any = time.monotonic,
        sync: Sync = "launch",
        gap: float = 0.5,
        time_scale: float | None = None,
        spec: str | None = None,
    ) -> None:
        """Create (not connect) a replay of ``session`` (all throws, or only ``throw_id``)."""
        if sync not in ("launch", "free"):
            raise ValueError(f"sync must be 'launch' or 'free', got {sync!r}")
        if not (isinstance(gap, int | float) and gap >= 0):
            raise ValueError(f"gap must be a non-negative number of seconds, got {gap!r}")
        if time_scale is not None and not (
            isinstance(time_scale, int | float) and 0 < time_scale < float("inf")
        ):
            raise ValueError(f"time_scale must be a positive number or None, got {time_scale!r}")
        now = getattr(clock, "now", clock)
        if not callable(now):
            raise ValueError(f"clock must be callable or have now(), got {clock!r}")
        self.spec = spec or (
            f"{SCHEME}:{os.fspath(session)}" + ("" if throw_id is None else f"/{throw_id}")
        )
        self._session_ref = session
        self._throw_id = throw_id
        self._sessions_dir = Path(sessions_dir)
        self._now: Callable[[], float] = now
        self._sync: Sync = sync
        self._gap = float(gap)
        self._time_scale = time_scale
        self._mutex = threading.Lock()
        self._tracks: list[_Track] = []
        self._connected = False
        self._message = "not connected"
        self._dropped: list[str] = []  # what the session's reading left out (a torn last record)
        # playback state: index of the playing track (-1: none yet), its time origin
        # (clock time of t = 0), and the index of the track the next launch plays
        self._playing = -1
        self._origin = 0.0
        self._next = 0
        self._last_timestamp = float("-inf")

    # -- InputDevice
    def connect(self) -> None:
        """Load the session; ``ConnectionError`` naming the session or throw when that fails."""
        try:
            session = load_session(self._session_ref, self._sessions_dir)
            records = (
                list(session.throws) if self._throw_id is None else [session.throw(self._throw_id)]
            )
        except (SessionError, KeyError, ValueError, OSError) as exc:
            message = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
            raise ConnectionError(f"input {self.spec!r}: {message}") from exc
        for message in session.dropped:
            log.warning("input %r: %s", self.spec, message)
        with self._mutex:
            self._dropped = list(session.dropped)
            self._tracks = [_Track.of(r, self._time_scale) for r in records]
            self._playing = -1
            self._next = 0
            self._last_timestamp = float("-inf")
            self._connected = True
            if self._sync == "free" and self._tracks:
                self._start_next(self._now() - self._tracks[0].first_t)
            if not self._tracks:
                self._message = f"session {session.name!r} has no throws"

    def disconnect(self) -> None:
        """Stop playing.  Safe to call twice."""
        with self._mutex:
            self._connected = False
            self._message = "disconnected"

    def read(self) -> HandSample | None:
        """The sample due now, or ``None`` before any recorded hand sample exists."""
        with self._mutex:
            if not self._connected or not self._tracks:
                return None
            now = self._now()
            if self._sync == "free":
                self._advance_free(now)
            sample = self._sample_at(now)
            if sample is None:
                return None
            position, grip, timestamp = sample
            self._last_timestamp = timestamp
            return HandSample(
                position=position.copy(), grip_closed=grip, timestamp=timestamp, frame="robot"
            )

    def status(self) -> InputStatus:
        """Connected, recorded sample rate while playing, age of the last sample, progress."""
        with self._mutex:
            now = self._now()
            playing = self._playing_track(now)
            total = len(self._tracks)
            if not self._connected or not total:
                message = self._message
            elif playing is not None:
                message = f"playing throw {playing.record.id} ({self._playing + 1}/{total})"
            elif self._next < total:
                message = f"waiting: throw {self._tracks[self._next].record.id} plays next"
            else:
                message = f"finished: {total} throw(s) played"
            if self._connected and self._dropped:  # said where the operator looks, not only logged
                message += f"; not replayed: {self._dropped[0]}"
                if len(self._dropped) > 1:
                    message += f" (and {len(self._dropped) - 1} more)"
            return InputStatus(
                connected=self._connected,
                rate_hz=playing.rate_hz if playing is not None else 0.0,
                last_sample_age=max(0.0, now - self._last_timestamp),
                message=message,
                extra={
                    "throw_id": None if playing is None else playing.record.id,
                    "played": min(self._next, total),
                    "total": total,
                    "sync": self._sync,
                },
            )

    # -- ObservesThrows
    def observe_throw(self, start: np.ndarray, velocity: np.ndarray, launch_time: float) -> None:
        """A ball was launched at ``launch_time``: start the next throw (``sync="launch"``)."""
        with self._mutex:
            if not self._connected or self._sync != "launch":
                return
            if self._next >= len(self._tracks):
                return
            record = self._tracks[self._next].record
            if not np.allclose(velocity, record.velocity, atol=1e-6):
                log.info(
                    "input %r: launch velocity %s differs from recorded throw %d's %s",
                    self.spec,
                    np.round(velocity, 3).tolist(),
                    record.id,
                    np.round(record.velocity, 3).tolist(),
                )
            self._start_next(float(launch_time))

    # -- replay-specific
    @property
    def throws(self) -> list[ThrowRecord]:
        """The recorded throws this device plays, in order (empty before :meth:`connect`)."""
        with self._mutex:
            return [track.record for track in self._tracks]

    def next_throw(self) -> ThrowRecord | None:
        """The recorded throw the next launch will play (launch that ball to reproduce it)."""
        with self._mutex:
            if self._next < len(self._tracks):
                return self._tracks[self._next].record
            return None

    @property
    def finished(self) -> bool:
        """True once every throw has started and the last one has played out."""
        with self._mutex:
            now = self._now()
            if self._sync == "free":
                self._advance_free(now)
            return (
                bool(self._tracks)
                and self._next >= len(self._tracks)
                and self._playing_track(now) is None
            )

    # -- internals (call with the mutex held)
    def _start_next(self, origin: float) -> None:
        self._playing = self._next
        self._next += 1
        self._origin = origin

    def _advance_free(self, now: float) -> None:
        """Free-running: move on to the next throw ``gap`` seconds after one ends."""
        while self._next < len(self._tracks):
            current = self._tracks[self._playing]
            ends = self._origin + current.duration
            if now < ends + self._gap:
                return
            self._start_next(ends + self._gap - self._tracks[self._next].first_t)

    def _playing_track(self, now: float) -> _Track | None:
        if self._playing < 0:
            return None
        track = self._tracks[self._playing]
        return track if now <= self._origin + track.duration else None

    def _sample_at(self, now: float) -> tuple[np.ndarray, bool, float] | None:
        """(position, grip, timestamp) due at ``now``."""
        playing = self._playing_track(now)
        if playing is not None and playing.t.size:
            index = int(np.searchsorted(playing.t, now - self._origin, side="right")) - 1
            if index >= 0:
                return (
                    playing.hand[index],
                    bool(playing.grip[index]),
                    self._origin + playing.t[index],
                )
            # launched, but the first recorded hand sample is still ahead: hold it
            return playing.hand[0], bool(playing.grip[0]), now
        # not playing: hold the first sample of the next throw, or the last of the last one
        held = None
        if self._next < len(self._tracks):
            held = self._tracks[self._next].first()
        if held is None and self._playing >= 0:
            held = self._tracks[self._playing].last()
        if held is None:
            return None
        return held[0], held[1], now


_OPTIONS = ("sessions_dir", "clock", "sync", "gap", "time_scale")


def _factory(spec: str, rest: str, **kwargs: Any) -> ReplayInput:
    """``open_input("replay:SESSION[/THROW_ID]", sessions_dir=, clock=, sync=, gap=, time_scale=)``.

    Other keyword arguments (meant for other devices) are ignored.
    """
    name, throw_id = parse_replay_spec(spec)
    options = {k: kwargs[k] for k in _OPTIONS if k in kwargs}
    ignored = sorted(set(kwargs) - set(options))
    if ignored:
        log.debug("input %r: ignoring options %s", spec, ignored)
    return ReplayInput(name, throw_id, spec=spec, **options)


register_input(SCHEME, _factory)
