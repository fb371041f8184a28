"""A Polhemus PATRIOT emulator on a pseudo-terminal, so the whole serial path runs without hardware.

:class:`PatriotEmulator` opens a pty (``os.openpty``, slave in raw mode) and plays the unit on
the master side: the ``Patriot Ready!`` banner, the command set of the reference (``P``, ``C``,
``F0``/``F1``/``F``, ``U0``/``U1``, ``O``, ``H``, ``B``/Ctrl-B, ``L``, Ctrl-Y with a delay,
Ctrl-V, Ctrl-U, a lone CR), binary and ASCII records for one or two stations at 60 Hz (up to
1 kHz for benchmarks), the stylus flag, the hemisphere sign flip, and fault injection
(garbage, truncated records, NaN records, a stall, a stalled stream, a disconnect, a power
cycle).

A pty does not enforce a baud rate: records arrive as fast as they are written.

The driver connects to :attr:`PatriotEmulator.path`, or to a stable symlink (``link=``) that
the emulator re-points when it re-creates its pty after a disconnect or is restarted: that is
how a reconnecting driver finds the new pty.

``vrcatch-web patriot-emulator [--rate 60] [--stations 1] [--link PATH]`` runs one in the
foreground.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import select
import threading
import time
import tty
from collections import deque
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from vrcatch_web.inputs.patriot import BANNER, ITEMS, OutputFormat, encode_record
from vrcatch_web.validation import finite_number

__all__ = ["PatriotEmulator", "default_hand_motion"]

log = logging.getLogger(__name__)

Trajectory = Callable[[float], np.ndarray]
"""``trajectory(t)`` -> hand position (3,) in metres, tracker frame, ``t`` seconds since start."""

#: the fastest output rate (Hz) and the longest warm reset (s) the emulator takes: a unit
#: resets in seconds, and the driver waits 15 s for it by default
MAX_RATE = 1000.0
MAX_RESET_DELAY = 60.0

#: offset of the second sensor (a glove sensor on the back of the hand) from the first, metres
SECOND_SENSOR_OFFSET = np.array([0.0, 0.03, -0.02])


def default_hand_motion(t: float) -> np.ndarray:
    """A smooth, slow hand motion 45 cm in front of the source (tracker frame, z down)."""
    return np.array(
        [
            0.45 + 0.12 * math.sin(0.7 * t),
            0.20 * math.sin(0.5 * t + 0.3),
            -0.10 + 0.10 * math.sin(0.9 * t + 1.0),
        ]
    )


def _orientation(t: float) -> tuple[float, float, float, float]:
    """A slowly wobbling hand orientation as a (w, x, y, z) quaternion."""
    yaw, pitch = 0.3 * math.sin(0.4 * t), 0.2 * math.sin(0.6 * t)
    cy, sy, cp, sp = math.cos(yaw / 2), math.sin(yaw / 2), math.cos(pitch / 2), math.sin(pitch / 2)
    return (cy * cp, -sy * sp, cy * sp, sy * cp)


def _euler(t: float) -> tuple[float, float, float]:
    return (math.degrees(0.3 * math.sin(0.4 * t)), math.degrees(0.2 * math.sin(0.6 * t)), 0.0)


def _check_link(link: Path) -> Path:
    """``link`` if the emulator may keep its symlink there: a path that is free or already a
    symlink (an earlier emulator's), in a folder that exists; ``ValueError`` naming it if not."""
    if os.path.lexists(link) and not link.is_symlink():
        # it would be replaced by the symlink and deleted on stop: a user's file, say
        raise ValueError(
            f"link {link} exists and is not a symlink; refusing to replace it (choose another path)"
        )
    if not link.parent.is_dir():
        raise ValueError(f"link {link}: folder {link.parent} does not exist")
    return link


class PatriotEmulator:
    """A PATRIOT on the master side of a pty.  Start with :meth:`start`, stop with :meth:`stop`.

    ``rate`` is the continuous output rate (Hz, up to 1000); ``stations`` 1 or 2;
    ``trajectory`` the hand motion; ``reset_delay`` how long a Ctrl-Y warm reset takes;
    ``link`` an optional symlink kept pointing at the current pty; ``log_writes`` records
    ``(frame_count, time.monotonic() after the last byte was written)`` in :attr:`write_log`.
    """

    def __init__(
        self,
        *,
        rate: float = 60.0,
        stations: int = 1,
        trajectory: Trajectory = default_hand_motion,
        reset_delay: float = 1.0,
        link: str | Path | None = None,
        log_writes: bool = False,
        seed: int = 0,
    ) -> None:
        # finite: a NaN delay never ends (the unit stays deaf after a Ctrl-Y), a NaN rate
        # never sends
        rate = finite_number(rate, "rate")
        if not 1.0 <= rate <= MAX_RATE:
            raise ValueError(f"rate must be in [1, {MAX_RATE:g}] Hz, got {rate!r}")
        if stations not in (1, 2):
            raise ValueError(f"stations must be 1 or 2, got {stations!r}")
        reset_delay = finite_number(reset_delay, "reset_delay")
        if not 0.0 <= reset_delay <= MAX_RESET_DELAY:
            raise ValueError(
                f"reset_delay must be in [0, {MAX_RESET_DELAY:g}] s, got {reset_delay!r}"
            )
        self.rate = float(rate)
        self.active_stations = tuple(range(1, stations + 1))
        self.trajectory = trajectory
        self.reset_delay = float(reset_delay)
        self.link = _check_link(Path(link)) if link is not None else None
        self.write_log: deque[tuple[int, float]] | None = (
            deque(maxlen=200_000) if log_writes else None
        )
        self.commands: deque[bytes] = deque(maxlen=1000)
        self._rng = np.random.default_rng(seed)
        self._lock = threading.Lock()
        self._master: int | None = None
        self._slave: int | None = None
        self.path: str = ""
        self._thread: threading.Thread | None = None
        self._running = threading.Event()
        self._t0 = time.monotonic()
        self._inbuf = bytearray()
        self._button = False
        self.button_station = 1
        self._pending: deque[tuple[str, Any]] = deque()
        self._stall_until = 0.0
        self._stream_stall_until = 0.0
        self._reset_done_at: float | None = None
        self._reopen_at: float | None = None
        self._hang_up_on: tuple[bytes, float | None] | None = None
        self.frames_sent = 0
        self.bytes_dropped = 0
        #: times the plug was pulled (:meth:`disconnect`, :meth:`hang_up_on`)
        self.disconnects = 0
        self._power_on_defaults()

    # -- state -------------------------------------------------------------------------------
    def _power_on_defaults(self) -> None:
        self.output_format: OutputFormat = "ascii"
        self.units = "inch"
        self.continuous = False
        self.items: dict[int, tuple[int, ...]] = {1: (2, 4, 1), 2: (2, 4, 1)}
        self.hemisphere: dict[int, np.ndarray] = {
            1: np.array([1.0, 0.0, 0.0]),
            2: np.array([1.0, 0.0, 0.0]),
        }
        self.boresight: dict[int, tuple[float, float, float]] = {}
        self.frame_count = 0

    # -- lifecycle ---------------------------------------------------------------------------
    def start(self, banner: bool = True) -> str:
        """Open the pty, start the emulator thread and return the pty path.  ``OSError`` (and
        nothing left open) when the link cannot be made, ``ValueError`` when a file took its place."""
        if self._thread is not None:
            return self.path
        self._open_pty()
        self._running.set()
        self._thread = threading.Thread(target=self._run, name="patriot-emulator", daemon=True)
        self._thread.start()
        if banner:
            self._schedule_banner(0.0)
        return self.path

    def stop(self) -> None:
        """Stop the thread, close the pty and remove the link.  Safe to call twice."""
        self._running.clear()
        thread, self._thread = self._thread, None
        if thread is not None:
            thread.join(timeout=5.0)
        path = self.path
        self._close_pty()
        # only our own link: another emulator started on the same path may have re-pointed it
        with contextlib.suppress(OSError):
            if self.link is not None and os.readlink(self.link) == path:
                self.link.unlink()

    def __enter__(self) -> PatriotEmulator:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def _open_pty(self) -> None:
        master, slave = os.openpty()
        tty.setraw(slave)
        os.set_blocking(master, False)
        with self._lock:
            self._master, self._slave = master, slave
            self.path = os.ttyname(slave)
            self._inbuf.clear()
        if self.link is not None:
            try:
                self._point_link()
            except BaseException:  # no pty left open behind a failed start
                self._close_pty()
                raise

    def _point_link(self) -> None:
        """Point the link at the current pty (atomically: a reader never finds it missing)."""
        assert self.link is not None
        _check_link(self.link)  # again: a file may have appeared there since
        tmp = self.link.with_name(self.link.name + f".tmp{os.getpid()}")
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        os.symlink(self.path, tmp)
        try:
            os.replace(tmp, self.link)
        except OSError:
            with contextlib.suppress(OSError):
                tmp.unlink()
            raise

    def _close_pty(self) -> None:
        with self._lock:
            fds = (self._master, self._slave)
            self._master = self._slave = None
        for fd in fds:
            if fd is not None:
                with contextlib.suppress(OSError):
                    os.close(fd)

    # -- controls from Python (thread-safe) --------------------------------------------------
    def press(self) -> None:
        """Hold the glove button down (stylus flag 1)."""
        self._button = True

    def release(self) -> None:
        """Release the glove button."""
        self._button = False

    @property
    def button(self) -> bool:
        """Whether the button is held."""
        return self._button

    def inject_garbage(self, n: int = 64, data: bytes | None = None) -> None:
        """Write ``n`` random bytes (or ``data``) before the next record."""
        self._pending.append(("garbage", data if data is not None else None if n <= 0 else n))

    def inject_truncated(self, keep: int | None = None) -> None:
        """Cut the next record after ``keep`` bytes (default: half of it)."""
        self._pending.append(("truncate", keep))

    def inject_nan(self) -> None:
        """Send the next record with a NaN position."""
        self._pending.append(("nan", None))

    def inject_absurd(self) -> None:
        """Send the next record with a position 100 m from the source."""
        self._pending.append(("absurd", None))

    def stall(self, seconds: float) -> None:
        """Go silent and deaf (no records, no command processing) for ``seconds``."""
        self._stall_until = time.monotonic() + float(seconds)

    def stall_stream(self, seconds: float) -> None:
        """Stop the continuous record stream for ``seconds`` while still answering commands
        (a poll ``P`` gets its record): a unit whose stream hangs.  ``0`` resumes it now."""
        self._stream_stall_until = time.monotonic() + float(seconds)

    def disconnect(self, reconnect_after: float | None = 0.5) -> None:
        """Pull the plug: close the pty; after ``reconnect_after`` s open a new one (and re-point
        the link), powered up with the defaults; ``None`` stays disconnected."""
        self._close_pty()
        self.disconnects += 1
        with self._lock:
            self._power_on_defaults()
            self._reopen_at = (
                None if reconnect_after is None else time.monotonic() + reconnect_after
            )

    def hang_up_on(self, data: bytes, reconnect_after: float | None = 0.5) -> None:
        """Pull the plug (:meth:`disconnect`) as soon as the host sends bytes holding ``data``,
        before answering them: a cable pulled while the driver configures the unit."""
        self._hang_up_on = (bytes(data), reconnect_after)

    def power_cycle(self) -> None:
        """Lose the configuration and re-print the banner after ``reset_delay`` (same pty)."""
        with self._lock:
            self._power_on_defaults()
        self._schedule_banner(self.reset_delay)

    # -- I/O ---------------------------------------------------------------------------------
    def _write(self, data: bytes) -> int:
        """Write to the master without blocking; bytes that do not fit are lost (as on a wire
        nobody listens to).  Returns the bytes written."""
        with self._lock:
            fd = self._master
            if fd is None:
                return 0
            written = 0
            try:
                while written < len(data):
                    written += os.write(fd, data[written:])
            except (BlockingIOError, OSError):
                self.bytes_dropped += len(data) - written
            return written

    def _schedule_banner(self, delay: float) -> None:
        self._reset_done_at = time.monotonic() + delay

    def _reply(self, station: int, command: str, payload: bytes, error: int = 0) -> None:
        if self.output_format == "binary":
            head = b"PA" + bytes([station, ord(command) if command else 0, error, 0])
            self._write(head + len(payload).to_bytes(2, "little", signed=True) + payload)
        else:
            err = b" " if not error else b"E"
            cmd = command.encode() if command else b" "
            self._write(b"0" + str(station).encode() + cmd + err + payload + b"\r\n")

    def _error(self, code: int, message: bytes) -> None:
        self._reply(0, "", message if self.output_format == "ascii" else b"", error=code)

    # -- commands ----------------------------------------------------------------------------
    def _handle_input(self, data: bytes) -> None:
        self._inbuf += data
        while self._inbuf:
            first = self._inbuf[0]
            if first == 0x19:  # Ctrl-Y warm reset
                del self._inbuf[:1]
                self.commands.append(b"^Y")
                with self._lock:
                    self._power_on_defaults()
                self._schedule_banner(self.reset_delay)
                self._inbuf.clear()
                return
            if first in (0x50, 0x70):  # P: one record per station, stops continuous output
                del self._inbuf[:1]
                self.commands.append(b"P")
                self.continuous = False
                self._send_frame(command=b"P")
                continue
            end = self._inbuf.find(b"\r")
            if end < 0:
                if len(self._inbuf) > 256:
                    self._inbuf.clear()
                    self._error(16, b"too many characters")
                return
            line = bytes(self._inbuf[:end])
            del self._inbuf[: end + 1]
            self.commands.append(line)
            try:
                self._command(line)
            except Exception:  # an emulator bug: a unit never goes deaf over one command
                log.exception("PATRIOT emulator: command %r failed", line)
                self._error(1, b"Invalid Command")

    def _stations_of(self, text: str) -> tuple[int, ...] | None:
        if text in ("*", ""):
            return (1, 2)
        if text in ("1", "2"):
            return (int(text),)
        return None

    def _command(self, line: bytes) -> None:
        if not line:
            self._error(1, b"Invalid Command")
            return
        if line[0] == 0x16:  # Ctrl-V WhoAmI
            self._reply(0, "V", b"PATRIOT emulator (vrcatch_web), 2 stations, firmware 1.0")
            return
        if line[0] == 0x15:  # Ctrl-U active station map
            mask = sum(1 << (s - 1) for s in self.active_stations)
            self._reply(0, "U", f"{mask:04X}".encode())
            return
        if line[0] == 0x02:  # Ctrl-B boresight clear
            self.boresight.clear()
            return
        try:
            text = line.decode("ascii").upper()
        except UnicodeDecodeError:
            self._error(1, b"Invalid Command")
            return
        letter, args = text[0], text[1:]
        if letter == "C" and not args:
            self.continuous = True
            self._next_frame = time.monotonic()
        elif letter == "F":
            if args == "":
                self._reply(0, "F", b"1" if self.output_format == "binary" else b"0")
            elif args in ("0", "1"):
                self.output_format = "binary" if args == "1" else "ascii"
            else:
                self._error(3, b"Invalid Parameter")
        elif letter == "U":
            if args in ("0", "1"):
                self.units = "cm" if args == "1" else "inch"
            elif args == "":
                self._reply(0, "U", b"1" if self.units == "cm" else b"0")
            else:
                self._error(3, b"Invalid Parameter")
        elif letter in "OHBL":
            self._station_command(letter, args)
        else:
            self._error(1, b"Invalid Command")

    def _station_command(self, letter: str, args: str) -> None:
        station_text, _, rest = args.partition(",")
        stations = self._stations_of(station_text)
        if stations is None:
            self._error(2, b"Invalid Station")
            return
        try:
            values = [float(v) for v in rest.split(",")] if rest else []
        except ValueError:
            self._error(3, b"Invalid Parameter")
            return
        if not all(math.isfinite(v) for v in values):  # "nan", "inf" parse as floats
            self._error(3, b"Invalid Parameter")
            return
        if letter == "O":
            # any list of known items, as the unit takes it (even one without a position)
            if not values or any(v != int(v) or int(v) not in ITEMS for v in values):
                self._error(3, b"Invalid Parameter")
                return
            items = tuple(int(v) for v in values)
            for s in stations:
                self.items[s] = items
        elif letter == "H":
            if len(values) != 3 or not any(values):
                self._error(4, b"Parameter Count")
                return
            for s in stations:
                self.hemisphere[s] = np.asarray(values, dtype=float)
        elif letter == "B":
            for s in stations:
                self.boresight[s] = tuple(values[:3]) if len(values) >= 3 else (0.0, 0.0, 0.0)
        # "L" (stylus sends a record): accepted, nothing to change in continuous mode

    # -- records -----------------------------------------------------------------------------
    def _station_position(self, station: int, t: float) -> np.ndarray:
        p = np.asarray(self.trajectory(t), dtype=float)
        if station == 2:
            p = p + SECOND_SENSOR_OFFSET
        if float(np.dot(p, self.hemisphere[station])) < 0:  # magnetic symmetry: signs flip
            p = -p
        return p

    def _send_frame(self, command: bytes = b"C") -> None:
        now = time.monotonic()
        t = now - self._t0
        self.frame_count += 1
        chunks = []
        faults = []
        while self._pending:
            faults.append(self._pending.popleft())
        for kind, arg in faults:
            if kind == "garbage":
                chunks.append(arg if isinstance(arg, bytes) else self._rng.bytes(int(arg)))
        scale = 100.0 if self.units == "cm" else 100.0 / 2.54
        for station in self.active_stations:
            position = self._station_position(station, t) * scale
            if any(k == "nan" for k, _ in faults):
                position = np.array([math.nan, position[1], position[2]])
            if any(k == "absurd" for k, _ in faults):
                position = np.array([10000.0 * scale / 100.0, 0.0, 0.0])
            record = encode_record(
                station,
                position,
                items=self.items[station],
                output_format=self.output_format,
                quaternion=_orientation(t),
                euler_deg=_euler(t),
                frame_count=self.frame_count,
                timestamp_ms=int(t * 1000.0),
                stylus=self._button and station == self.button_station,
                command=command,
            )
            for kind, arg in faults:
                if kind == "truncate":
                    record = record[: len(record) // 2 if arg is None else int(arg)]
            chunks.append(record)
        self._write(b"".join(chunks))
        self.frames_sent += 1
        if self.write_log is not None:
            self.write_log.append((self.frame_count, time.monotonic()))

    # -- the loop ----------------------------------------------------------------------------
    def _run(self) -> None:
        self._next_frame = time.monotonic()
        period = 1.0 / self.rate
        while self._running.is_set():
            now = time.monotonic()
            if self._reopen_at is not None and now >= self._reopen_at:
                self._reopen_at = None
                try:
                    self._open_pty()
                except (OSError, ValueError) as exc:  # the link's folder went away, say: retry
                    log.error("PATRIOT emulator: cannot re-create the link %s: %s", self.link, exc)
                    self._reopen_at = now + 1.0
                    continue
                self._schedule_banner(0.0)
            master = self._master
            if master is None or now < self._stall_until:
                time.sleep(0.005)
                continue
            if self._reset_done_at is not None and now >= self._reset_done_at:
                self._reset_done_at = None
                self._write(BANNER + b"\r\n")
            resetting = self._reset_done_at is not None
            wait = 0.02
            if self.continuous and not resetting:
                wait = max(0.0, min(wait, self._next_frame - now))
            try:
                readable, _, _ = select.select([master], [], [], wait)
            except (OSError, ValueError):
                continue
            if readable:
                try:
                    data = os.read(master, 4096)
                except BlockingIOError:
                    data = b""
                except OSError:
                    continue
                hang_up = self._hang_up_on
                if hang_up is not None and data and hang_up[0] in data:
                    self._hang_up_on = None
                    self.disconnect(reconnect_after=hang_up[1])
                    continue
                if data and not resetting:
                    self._handle_input(data)
                elif data and b"\x19" in data:
                    self._handle_input(data[data.rindex(b"\x19") :])
            now = time.monotonic()
            if self.continuous and not resetting and now >= self._next_frame:
                if now < self._stall_until:
                    continue
                if now < self._stream_stall_until:
                    self._next_frame = now + period  # no burst of old frames afterwards
                    continue
                self._send_frame()
                self._next_frame += period
                if now - self._next_frame > period:  # fell behind: do not burst to catch up
                    self._next_frame = now + period
