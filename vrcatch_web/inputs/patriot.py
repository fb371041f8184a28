"""Polhemus PATRIOT magnetic tracker: record format, an incremental parser, the serial driver and
the ``patriot:`` input device.

The protocol facts are in ``shared/reference/patriot.md`` (binary ``PA`` records with an 8-byte
header, ASCII records with a 4-byte header, output item lists, the command set).  Layers:

* :class:`RecordParser` -- pure and incremental: ``feed(bytes)`` returns the complete records
  (and device replies) found so far.  It hunts for a header, checks station, command and length,
  checks the trailer and the values, and on any mismatch drops to the next candidate and counts
  a resync.  NaN or absurd values are refused (counted in ``rejected``), never returned.
  :func:`encode_record` is its inverse (used by the emulator and the tests).
* :class:`PatriotTracker` -- the serial driver: exclusive open (pyserial, any port or URL),
  warm reset and configuration, a reader thread, the newest record per station, a watchdog
  (no record for ``lost_timeout`` = 2 s -> "tracker lost", reconnect with back-off, re-send the
  configuration, escalating to a warm reset).
* :class:`PatriotInput` -- the :class:`~vrcatch_web.inputs.base.InputDevice` for
  ``open_input("patriot:/dev/ttyUSB0")``: hand position in the tracker frame (metres), grip from
  the stylus flag.

Input spec: ``patriot:PORT[,key=value...]`` with keys ``baud`` (115200), ``format``
(``binary``/``ascii``), ``button`` (``hold``: the hand is closed while the button is held;
``toggle``: each press flips it), ``station`` (the hand sensor, 1), ``hemisphere`` (``+x``,
``-x``, ``+y``, ``-y``, ``+z``, ``-z``), ``reset`` (``1``/``0``: warm reset on connect).
"""

from __future__ import annotations

import contextlib
import dataclasses
import errno
import logging
import math
import re
import struct
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from vrcatch_web.inputs.base import (
    HandSample,
    InputStatus,
    SampleSignal,
    parse_options,
    register_input,
)

try:  # pyserial's POSIX port raises termios.error (neither OSError nor SerialException) when the
    # line hangs up under tcflush/tcdrain/tcsetattr
    from termios import error as _TermiosError
except ImportError:  # pragma: no cover - Windows has no termios

    class _TermiosError(Exception):  # type: ignore[no-redef]
        pass


log = logging.getLogger(__name__)

__all__ = [
    "BANNER",
    "DEFAULT_ITEMS",
    "ITEMS",
    "MAX_POSITION_M",
    "DeviceReply",
    "OutputFormat",
    "PatriotInput",
    "PatriotRecord",
    "PatriotTracker",
    "RecordParser",
    "TrackerStats",
    "encode_record",
    "euler_to_matrix",
    "quaternion_to_matrix",
]

OutputFormat = Literal["binary", "ascii"]

BANNER = b"Patriot Ready!"
PREAMBLE = b"PA"
INCH = 0.0254
CM = 0.01
#: Positions farther than this from the source (metres) are refused: the PATRIOT's field is
#: specified to about 1.5 m and is useless beyond 3 m; anything larger is a corrupted record.
MAX_POSITION_M = 3.0
_MAX_REPLY = 512


@dataclass(frozen=True)
class _Item:
    code: int
    name: str
    binary: str  # struct format (little-endian, no prefix); "" for literal bytes
    literal: bytes  # bytes of items 0 and 1
    ascii_format: str  # printf format of one number
    count: int  # numbers in the item
    ascii_width: int  # characters in the ASCII record

    @property
    def binary_size(self) -> int:
        return len(self.literal) if self.literal else struct.calcsize("<" + self.binary)


#: Output items (``O`` command) this driver understands.
ITEMS: dict[int, _Item] = {
    0: _Item(0, "space", "", b" ", "", 0, 1),
    1: _Item(1, "crlf", "", b"\r\n", "", 0, 2),
    2: _Item(2, "position", "3f", b"", "%9.3f", 3, 27),
    3: _Item(3, "position", "3f", b"", "%15.6f", 3, 45),
    4: _Item(4, "euler", "3f", b"", "%9.3f", 3, 27),
    5: _Item(5, "euler", "3f", b"", "%15.6f", 3, 45),
    6: _Item(6, "matrix", "9f", b"", "%9.5f", 9, 81),
    7: _Item(7, "quaternion", "4f", b"", "%9.5f", 4, 36),
    8: _Item(8, "timestamp", "I", b"", "%10d", 1, 10),
    9: _Item(9, "frame_count", "I", b"", "%10d", 1, 10),
    10: _Item(10, "stylus", "i", b"", "%3d", 1, 3),
}

#: What the driver configures: position, quaternion, frame count, stylus flag, CR LF.
#: Binary: 8 + 12 + 16 + 4 + 4 + 2 = 46 bytes per station.
DEFAULT_ITEMS: tuple[int, ...] = (2, 7, 9, 10, 1)


def _known_items(items: Sequence[int]) -> tuple[int, ...]:
    """``items`` as a tuple of item codes the unit has; ``ValueError`` naming any other."""
    items = tuple(int(i) for i in items)
    unknown = [i for i in items if i not in ITEMS]
    if unknown:
        raise ValueError(f"unknown PATRIOT output item(s) {unknown}; known: {sorted(ITEMS)}")
    return items


def _check_items(items: Sequence[int]) -> tuple[int, ...]:
    """An item list the driver can use: known items, a position, no quantity twice."""
    items = _known_items(items)
    names = [ITEMS[i].name for i in items if ITEMS[i].count]
    if "position" not in names:
        raise ValueError(f"output items {list(items)} contain no position (item 2 or 3)")
    if len(set(names)) != len(names):
        raise ValueError(f"output items {list(items)} repeat a quantity")
    return items


def record_size(items: Sequence[int], output_format: OutputFormat) -> int:
    """Bytes per station record (header included) for an item list."""
    items = _check_items(items)
    if output_format == "binary":
        return 8 + sum(ITEMS[i].binary_size for i in items)
    return 4 + sum(ITEMS[i].ascii_width for i in items)


# --------------------------------------------------------------------------- orientation
def quaternion_to_matrix(q: object) -> np.ndarray:
    """(w, x, y, z) unit quaternion(s) (..., 4) to rotation matrices (..., 3, 3)."""
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = np.moveaxis(q, -1, 0)
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def euler_to_matrix(euler_deg: object) -> np.ndarray:
    """PATRIOT Euler angles (azimuth, elevation, roll) in degrees (..., 3) to (..., 3, 3):
    ``Rz(azimuth) @ Ry(elevation) @ Rx(roll)``."""
    a, e, r = np.moveaxis(np.radians(np.asarray(euler_deg, dtype=float)), -1, 0)
    ca, sa, ce, se, cr, sr = np.cos(a), np.sin(a), np.cos(e), np.sin(e), np.cos(r), np.sin(r)
    return np.stack(
        [
            np.stack([ca * ce, ca * se * sr - sa * cr, ca * se * cr + sa * sr], -1),
            np.stack([sa * ce, sa * se * sr + ca * cr, sa * se * cr - ca * sr], -1),
            np.stack([-se, ce * sr, ce * cr], -1),
        ],
        -2,
    )


# --------------------------------------------------------------------------- records
@dataclass(frozen=True)
class PatriotRecord:
    """One station's record, converted: ``position`` (3,) metres in the tracker frame.

    ``orientation`` is a (3, 3) rotation (tracker frame) when the item list has one;
    ``stylus`` the button flag (None when not configured); ``stylus_presses`` counts rising
    edges of the flag since the driver started (filled in by :class:`PatriotTracker`);
    ``receive_time`` is the host's ``time.monotonic()`` when the last byte was read.
    """

    station: int
    position: np.ndarray
    orientation: np.ndarray | None = None
    quaternion: np.ndarray | None = None
    euler_deg: np.ndarray | None = None
    stylus: bool | None = None
    frame_count: int | None = None
    timestamp_ms: int | None = None
    command: str = "C"
    receive_time: float = 0.0
    stylus_presses: int = 0


@dataclass(frozen=True)
class DeviceReply:
    """Anything the unit sent that is not a position record: command replies, error reports."""

    station: int
    command: str
    error: int
    payload: bytes


def encode_record(
    station: int,
    position_cm: Sequence[float],
    *,
    items: Sequence[int] = DEFAULT_ITEMS,
    output_format: OutputFormat = "binary",
    quaternion: Sequence[float] = (1.0, 0.0, 0.0, 0.0),
    euler_deg: Sequence[float] = (0.0, 0.0, 0.0),
    matrix: Sequence[float] | None = None,
    frame_count: int = 0,
    timestamp_ms: int = 0,
    stylus: bool = False,
    command: bytes = b"C",
) -> bytes:
    """The bytes a PATRIOT sends for one station record (``position_cm`` in the unit's units).

    The direction-cosine matrix (item 6) is ``quaternion``'s unless ``matrix`` (9 values, row
    major) is given, e.g. to send the rounded, slightly non-orthonormal matrix a unit may send.
    Any list of known items is encoded, as the unit sends it (one without a position, or with a
    quantity twice, is what an ``O`` command may set; the driver never asks for one).
    """
    items = _known_items(items)
    quaternion = tuple(float(v) for v in quaternion)
    euler = tuple(float(v) for v in euler_deg)
    values: dict[str, tuple[float | int, ...]] = {
        "position": tuple(float(v) for v in position_cm),
        "euler": euler,
        "quaternion": quaternion,
        "matrix": tuple(
            float(v)
            for v in (quaternion_to_matrix(quaternion).reshape(-1) if matrix is None else matrix)
        ),
        "frame_count": (int(frame_count) & 0xFFFFFFFF,),
        "timestamp": (int(timestamp_ms) & 0xFFFFFFFF,),
        "stylus": (int(bool(stylus)),),
    }
    if output_format == "binary":
        body = b"".join(
            ITEMS[i].literal or struct.pack("<" + ITEMS[i].binary, *values[ITEMS[i].name])
            for i in items
        )
        return PREAMBLE + bytes([station, command[0], 0, 0]) + struct.pack("<h", len(body)) + body
    parts = []
    for i in items:
        item = ITEMS[i]
        if item.literal:
            parts.append(item.literal.decode())
            continue
        width = item.ascii_width // item.count
        for v in values[item.name]:
            # a number wider than its field runs into the previous one, as on the unit
            parts.append((item.ascii_format % v).rjust(width))
    return f"0{station} ".encode() + b" " + "".join(parts).encode()


_NUMBER = re.compile(rb"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_ASCII_BODY = re.compile(rb"[0-9 .+\-eE]*")


class RecordParser:
    """Incremental, pure parser of a PATRIOT output stream.

    ``feed(data, now)`` returns the records and replies completed by ``data``, in order.
    Counters: ``resyncs`` (times the stream had to be re-synchronised: garbage, truncated or
    malformed frames), ``bytes_dropped``, ``rejected`` (well-framed records with NaN or absurd
    values), ``device_errors`` (replies carrying an error code).
    """

    def __init__(
        self,
        items: Sequence[int] = DEFAULT_ITEMS,
        output_format: OutputFormat = "binary",
        *,
        units: Literal["cm", "inch"] = "cm",
        stations: Iterable[int] = (1, 2),
        max_position: float = MAX_POSITION_M,
    ) -> None:
        if output_format not in ("binary", "ascii"):
            raise ValueError(f"output_format must be 'binary' or 'ascii', got {output_format!r}")
        if units not in ("cm", "inch"):
            raise ValueError(f"units must be 'cm' or 'inch', got {units!r}")
        self.items = _check_items(items)
        if output_format == "ascii" and self.items[-1] != 1:
            raise ValueError(f"ASCII output needs item 1 (CR LF) last, got items {list(items)}")
        self.output_format: OutputFormat = output_format
        self.unit = CM if units == "cm" else INCH
        self.stations = frozenset(int(s) for s in stations)
        if not self.stations or not self.stations <= {1, 2}:
            raise ValueError(f"stations must be a non-empty subset of {{1, 2}}, got {stations}")
        self.max_position = float(max_position)
        self.size = record_size(self.items, output_format)
        self._payload = self.size - 8
        self._binary_fmt = "<" + "".join(
            ITEMS[i].binary if ITEMS[i].binary else f"{ITEMS[i].binary_size}x" for i in self.items
        )
        self._trailer = b"\r\n" if self.items[-1] == 1 else b""
        self._buf = bytearray()
        self._dropping = False
        self.resyncs = 0
        self.bytes_dropped = 0
        self.rejected = 0
        self.device_errors = 0

    def reset(self) -> None:
        """Forget buffered bytes (after a reconnect); counters are kept."""
        self._buf.clear()
        self._dropping = False

    # -- framing -----------------------------------------------------------------------------
    def _drop(self, n: int) -> None:
        if n <= 0:
            return
        del self._buf[:n]
        self.bytes_dropped += n
        if not self._dropping:
            self._dropping = True
            self.resyncs += 1

    def feed(self, data: bytes, now: float = 0.0) -> list[PatriotRecord | DeviceReply]:
        """Add bytes; return every record and reply now complete."""
        self._buf += data
        out: list[PatriotRecord | DeviceReply] = []
        step = self._step_binary if self.output_format == "binary" else self._step_ascii
        while True:
            result = step(now)
            if result is None:  # need more bytes
                return out
            if result is not False:
                out.append(result)

    def _accept(self, n: int) -> None:
        del self._buf[:n]
        self._dropping = False

    def _step_binary(self, now: float) -> PatriotRecord | DeviceReply | bool | None:
        buf = self._buf
        start = buf.find(PREAMBLE)
        if start < 0:
            self._drop(len(buf) - (1 if buf.endswith(b"P") else 0))
            return None
        self._drop(start)
        if len(buf) < 8:
            return None
        station, command, error = buf[2], buf[3], buf[4]
        size = struct.unpack_from("<h", buf, 6)[0]
        if command in b"CP" and error == 0 and station in self.stations:
            if size != self._payload:
                self._drop(1)
                return False
            if len(buf) < self.size:
                return None
            frame = bytes(buf[: self.size])
            if self._trailer and not frame.endswith(self._trailer):
                self._drop(1)
                return False
            # without a trailer to end it, a frame cut short takes the next record's first bytes:
            # a header that starts in its last 7 bytes is read with the bytes after it
            window = frame if self._trailer else bytes(buf[: self.size + 7])
            if not self._trailer and len(window) < self.size + 7:
                cut = window.find(PREAMBLE, max(1, self.size - 7))
                if 0 <= cut < self.size:
                    return None  # a header may start there: wait for the rest of it
            if self._holds_header(window, self.size):
                self._drop(1)
                return False
            self._accept(self.size)
            values = struct.unpack_from(self._binary_fmt, frame, 8)
            return self._record(station, chr(command), values, now)
        plausible_command = command == 0 or 0x41 <= command <= 0x5A
        if (
            station <= 2
            and plausible_command
            and error <= 16
            and buf[5] == 0
            and 0 <= size <= _MAX_REPLY
        ):
            if len(buf) < 8 + size:
                return None
            if self._holds_header(bytes(buf[: 8 + size])):  # an interrupted header, not a reply
                self._drop(1)
                return False
            payload = bytes(buf[8 : 8 + size])
            self._accept(8 + size)
            if error:
                self.device_errors += 1
            return DeviceReply(station, chr(command) if command else "", error, payload)
        self._drop(1)
        return False

    def _holds_header(self, frame: bytes, before: int | None = None) -> bool:
        """Whether a data record's header starts inside ``frame`` (after its first byte, and
        before ``before``; all its 8 bytes in ``frame``): then ``frame`` began with a fragment
        and the real record starts there."""
        end = len(frame) if before is None else before
        pos = frame.find(PREAMBLE, 1, end + 1)
        while 0 < pos < end and pos <= len(frame) - 8:
            station, command, error = frame[pos + 2], frame[pos + 3], frame[pos + 4]
            if (
                station in self.stations
                and command in b"CP"
                and error == 0
                and struct.unpack_from("<h", frame, pos + 6)[0] == self._payload
            ):
                return True
            pos = frame.find(PREAMBLE, pos + 1, end + 1)
        return False

    def _step_ascii(self, now: float) -> PatriotRecord | DeviceReply | bool | None:
        # ASCII framing is by line: every record and reply ends in CR LF.  A data record is the
        # last ``size`` bytes of its line; anything before it on the line is garbage.
        buf = self._buf
        end = buf.find(b"\r\n")
        if end < 0:
            excess = len(buf) - (self.size + _MAX_REPLY)
            self._drop(excess)
            return None
        line = bytes(buf[: end + 2])
        if len(line) >= self.size:
            candidate = line[-self.size :]
            record = self._ascii_record(candidate, now)
            if record is not None:
                self._drop(len(line) - self.size)
                self._accept(self.size)
                return record
        reply = self._ascii_reply(line)
        if reply is not None:
            self._accept(len(line))
            return reply
        self._drop(len(line))
        return False

    def _ascii_record(self, frame: bytes, now: float) -> PatriotRecord | bool | None:
        """The record in ``frame`` (exactly ``size`` bytes), False if refused, None if not one."""
        station = frame[1] - 0x30
        if frame[0] != 0x30 or station not in self.stations or frame[2:4] != b"  ":
            return None
        body = frame[4:-2]
        numbers = self._ascii_numbers(body) if _ASCII_BODY.fullmatch(body) else None
        if numbers is None:  # a record's header and length, but not its numbers (NaN, junk)
            self.rejected += 1
            return False
        record = self._record(station, "C", numbers, now)
        return record

    def _ascii_reply(self, line: bytes) -> DeviceReply | None:
        """A command reply or error report line, or the banner; None if the line is garbage."""
        if b"Ready!" in line and len(line) <= 64:
            return DeviceReply(0, "", 0, line.strip())
        if len(line) < 6 or len(line) > _MAX_REPLY or line[0] != 0x30:
            return None
        station, kind, error = line[1] - 0x30, line[2], line[3]
        payload = line[4:-2]
        if not (0 <= station <= 2 and (kind == 0x20 or kind == 0x2A or 0x41 <= kind <= 0x5A)):
            return None
        if station in self.stations and kind == 0x20 and error == 0x20:
            # a data record's header on a line of the wrong length: a byte lost or gained on
            # the wire, not a reply (the binary path drops such a frame too)
            return None
        if not (0x20 <= error < 0x7F and all(0x20 <= c < 0x7F for c in payload)):
            return None
        code = 0 if error == 0x20 else error
        if code:
            self.device_errors += 1
        return DeviceReply(station, chr(kind).strip(), code, payload)

    def _ascii_numbers(self, body: bytes) -> tuple[float, ...] | None:
        """Split each numeric item's fixed-width field into numbers (sign-aware)."""
        values: list[float] = []
        pos = 0
        for i in self.items:
            item = ITEMS[i]
            if i == 1:
                continue
            text = body[pos : pos + item.ascii_width]
            pos += item.ascii_width
            if not item.count:
                continue
            tokens = _NUMBER.findall(text)
            if len(tokens) != item.count:
                return None
            values.extend(float(t) for t in tokens)
        return tuple(values)

    # -- values ------------------------------------------------------------------------------
    def _record(
        self, station: int, command: str, values: Sequence[float], now: float
    ) -> PatriotRecord | bool:
        fields: dict[str, Any] = {}
        pos = 0
        for i in self.items:
            item = ITEMS[i]
            if not item.count:
                continue
            chunk = values[pos : pos + item.count]
            pos += item.count
            fields[item.name] = chunk
        checked = self._check_values(fields)
        if checked is None:
            self.rejected += 1
            return False
        return PatriotRecord(station=station, command=command, receive_time=now, **checked)

    def _check_values(self, fields: dict[str, Sequence[float]]) -> dict[str, Any] | None:
        position = np.asarray(fields["position"], dtype=float) * self.unit
        if not np.all(np.isfinite(position)) or np.linalg.norm(position) > self.max_position:
            return None
        out: dict[str, Any] = {"position": position}
        if "quaternion" in fields:
            q = np.asarray(fields["quaternion"], dtype=float)
            norm = float(np.linalg.norm(q)) if np.all(np.isfinite(q)) else math.nan
            if not abs(norm - 1.0) < 0.05:
                return None
            out["quaternion"] = q / norm
            out["orientation"] = quaternion_to_matrix(out["quaternion"])
        if "euler" in fields:
            e = np.asarray(fields["euler"], dtype=float)
            if not np.all(np.abs(e) <= 360.0):  # also refuses NaN
                return None
            out["euler_deg"] = e
            out.setdefault("orientation", euler_to_matrix(e))
        if "matrix" in fields:
            m = np.asarray(fields["matrix"], dtype=float).reshape(3, 3)
            if not (np.all(np.isfinite(m)) and np.allclose(m @ m.T, np.eye(3), atol=0.05)):
                return None
            if np.linalg.det(m) <= 0:  # a reflection is not an orientation
                return None
            # Rounded direction cosines: hand on the nearest exact rotation (polar decomposition),
            # so nothing downstream sees a matrix that is only nearly orthonormal.
            u, _, vt = np.linalg.svd(m)
            out.setdefault("orientation", u @ vt)
        if "stylus" in fields:
            flag = fields["stylus"][0]
            if flag not in (0, 1):
                return None
            out["stylus"] = bool(flag)
        for name, key in (("frame_count", "frame_count"), ("timestamp", "timestamp_ms")):
            if name in fields:
                value = fields[name][0]
                if not (math.isfinite(value) and 0 <= value <= 0xFFFFFFFF):
                    return None
                out[key] = int(value)
        return out


# --------------------------------------------------------------------------- the driver
@dataclass(frozen=True)
class TrackerStats:
    """Counters and health of a :class:`PatriotTracker`."""

    #: ``stalled``: no record for ``lost_timeout`` s, and still none from the stream after a
    #: reconnect (the unit may answer a poll meanwhile); ``lost``: the port failed
    state: Literal["stopped", "connecting", "connected", "stalled", "lost"]
    message: str
    records: int
    resyncs: int
    bytes_dropped: int
    rejected: int
    device_errors: int
    reconnects: int
    rate_hz: float
    last_sample_age: float
    stations: tuple[int, ...]
    #: times the tracker went from working to lost or stalled, and the message it gave then
    #: (such a state can be over before anyone looks; these stay)
    losses: int = 0
    loss_message: str = ""
    #: records whose ``on_record`` callback raised (logged; the reader goes on)
    callback_errors: int = 0

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (for the panel and JSON)."""
        return dataclasses.asdict(self)


_HEMISPHERES = {
    "+x": (1, 0, 0),
    "-x": (-1, 0, 0),
    "+y": (0, 1, 0),
    "-y": (0, -1, 0),
    "+z": (0, 0, 1),
    "-z": (0, 0, -1),
}


def _describe_open_error(port: str, exc: BaseException) -> str:
    code = getattr(exc, "errno", None)
    text = str(exc)
    if code in (errno.ENOENT, errno.ENODEV, errno.ENXIO) or "No such file" in text:
        return (
            f"PATRIOT port {port} does not exist: is the tracker plugged in and powered "
            f"(or the emulator running)?"
        )
    if code in (errno.EACCES, errno.EPERM) or "Permission denied" in text:
        return (
            f"permission denied opening PATRIOT port {port}: add your user to the port's group "
            f"(usually 'dialout': sudo usermod -aG dialout $USER, then log in again)"
        )
    if code in (errno.EBUSY, errno.EAGAIN, errno.EWOULDBLOCK) or "exclusively lock" in text:
        return (
            f"PATRIOT port {port} is busy: another program holds it "
            f"(find it with: fuser -v {port}); close that program and retry"
        )
    return f"cannot open PATRIOT port {port}: {text}"


def _error_text(exc: BaseException) -> str:
    """An I/O error in words: termios.error carries ``(errno, text)`` and prints as a tuple."""
    if isinstance(exc, _TermiosError) and len(exc.args) == 2:
        return f"{exc.args[1]} (errno {exc.args[0]})"
    return str(exc)


#: the tracker states in which no records arrive (the watchdog's, until the stream resumes)
_DOWN = frozenset({"stalled", "lost"})


class PatriotTracker:
    """Serial driver of a PATRIOT (or its emulator): configure, read, watch, reconnect.

    ``port`` is anything ``serial.serial_for_url`` opens (a device path, a pty path, a URL).
    The port is opened exclusively.  :meth:`start` raises ``ConnectionError`` naming the port
    when it cannot be opened or the unit does not answer; afterwards faults are handled in the
    reader thread (see :meth:`stats` for the state and message).  ``on_record`` is called in the
    reader thread with each record; an exception it raises is logged and counted
    (``callback_errors``), and the reader goes on.
    """

    def __init__(
        self,
        port: str,
        baudrate: int = 115200,
        *,
        output_format: OutputFormat = "binary",
        items: Sequence[int] = DEFAULT_ITEMS,
        stations: Sequence[int] | None = None,
        hemisphere: Sequence[float] = (1.0, 0.0, 0.0),
        reset: bool = True,
        reset_timeout: float = 15.0,
        reply_timeout: float = 1.0,
        lost_timeout: float = 2.0,
        backoff: tuple[float, float] = (0.25, 4.0),
        on_record: Callable[[PatriotRecord], None] | None = None,
    ) -> None:
        if not isinstance(port, str) or not port:
            raise ValueError(f"port must be a non-empty string, got {port!r}")
        if int(baudrate) not in (2400, 4800, 9600, 19200, 38400, 57600, 115200):
            raise ValueError(f"baudrate {baudrate} is not one the PATRIOT supports")
        hemisphere = tuple(float(v) for v in hemisphere)
        if len(hemisphere) != 3 or not any(hemisphere):
            raise ValueError(f"hemisphere must be a non-zero 3-vector, got {hemisphere}")
        if stations is not None and (not stations or not set(stations) <= {1, 2}):
            raise ValueError(f"stations must be a non-empty subset of (1, 2), got {stations}")
        self.port = port
        self.baudrate = int(baudrate)
        self.output_format: OutputFormat = output_format
        self.items = _check_items(items)
        self.requested_stations = None if stations is None else tuple(sorted(set(stations)))
        self.hemisphere = hemisphere
        self.reset = reset
        self.reset_timeout = float(reset_timeout)
        self.reply_timeout = float(reply_timeout)
        self.lost_timeout = float(lost_timeout)
        self.backoff = backoff
        self.on_record = on_record
        self.parser = RecordParser(self.items, output_format, stations=(1, 2))
        self._lock = threading.Condition()
        self._serial: Any = None
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self._latest: dict[int, PatriotRecord] = {}
        self._stylus: dict[int, bool] = {}
        self._presses: dict[int, int] = {}
        self._records = 0
        self._reconnects = 0
        self._losses = 0
        self._loss_message = ""
        self._callback_errors = 0
        self._stations: tuple[int, ...] = ()
        self._arrivals: deque[float] = deque(maxlen=2048)
        self._last_record_time = -math.inf
        self._state: Literal["stopped", "connecting", "connected", "stalled", "lost"] = "stopped"
        self._message = "not started"
        self.replies: deque[DeviceReply] = deque(maxlen=64)
        #: raised on every record (a reader waiting on it wakes at once)
        self.sample_signal = SampleSignal()

    # -- public ------------------------------------------------------------------------------
    def start(self) -> None:
        """Open, reset and configure the unit, then read in a background thread."""
        if self._thread is not None:
            return
        self._stop.clear()
        self._set_state("connecting", f"connecting to {self.port}")
        try:
            self._connect(reset=self.reset)
        except ConnectionError as exc:
            self._set_state("stopped", str(exc))
            raise
        self._thread = threading.Thread(
            target=self._run, name=f"patriot-reader {self.port}", daemon=True
        )
        self._thread.start()

    def stop(self) -> None:
        """Stop continuous output, the reader thread, and close the port.  Safe to call twice."""
        self._stop.set()
        thread, self._thread = self._thread, None
        if thread is not None:
            thread.join(timeout=5.0)
        self._close(stop_output=True)
        self._set_state("stopped", "stopped")

    def latest(self) -> dict[int, PatriotRecord]:
        """The newest record per station (station number -> record)."""
        with self._lock:
            return dict(self._latest)

    def stats(self) -> TrackerStats:
        """Counters, rate over the last second and the age of the newest record."""
        now = time.monotonic()
        with self._lock:
            arrivals = [t for t in self._arrivals if now - t <= 1.0]
            stations = self._stations or (1,)
            span = arrivals[-1] - arrivals[0] if len(arrivals) > 1 else 0.0
            rate = (len(arrivals) - 1) / span / len(stations) if span > 0 else 0.0
            return TrackerStats(
                state=self._state,
                message=self._message,
                records=self._records,
                resyncs=self.parser.resyncs,
                bytes_dropped=self.parser.bytes_dropped,
                rejected=self.parser.rejected,
                device_errors=self.parser.device_errors,
                reconnects=self._reconnects,
                rate_hz=float(rate),
                last_sample_age=now - self._last_record_time,
                stations=self._stations,
                losses=self._losses,
                loss_message=self._loss_message,
                callback_errors=self._callback_errors,
            )

    def wait_for_record(self, after: int, timeout: float) -> int:
        """Block until more than ``after`` records have arrived (or timeout); return the count."""
        deadline = time.monotonic() + timeout
        with self._lock:
            while self._records <= after:
                remaining = deadline - time.monotonic()
                if remaining <= 0 or not self._lock.wait(remaining):
                    break
            return self._records

    def __enter__(self) -> PatriotTracker:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # -- state -------------------------------------------------------------------------------
    def _set_state(self, state: Any, message: str) -> None:
        with self._lock:
            if state in _DOWN and self._state not in _DOWN:
                self._losses += 1
                self._loss_message = message
            self._state = state
            self._message = message

    # -- port --------------------------------------------------------------------------------
    def _open(self) -> Any:
        import serial

        try:
            return serial.serial_for_url(
                self.port,
                baudrate=self.baudrate,
                bytesize=serial.EIGHTBITS,
                parity=serial.PARITY_NONE,
                stopbits=serial.STOPBITS_ONE,
                timeout=0.02,
                write_timeout=1.0,
                exclusive=True,
            )
        except (serial.SerialException, OSError, ValueError, _TermiosError) as exc:
            raise ConnectionError(_describe_open_error(self.port, exc)) from exc

    def _close(self, stop_output: bool = False) -> None:
        ser, self._serial = self._serial, None
        if ser is None:
            return
        with contextlib.suppress(Exception):
            if stop_output:
                ser.write(b"P")
                ser.flush()
        with contextlib.suppress(Exception):
            ser.close()

    def _write(self, ser: Any, data: bytes) -> None:
        ser.write(data)
        ser.flush()

    def _read_until(self, ser: Any, done: Callable[[bytes], bool], timeout: float) -> bytes:
        """Read until ``done(bytes so far)`` or the timeout; return what was read."""
        got = bytearray()
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and not self._stop.is_set():
            chunk = ser.read(max(1, ser.in_waiting))
            if chunk:
                got += chunk
            if got and done(bytes(got)):
                break
        return bytes(got)

    def _connect(self, reset: bool) -> None:
        """Open the port and configure the unit; ``ConnectionError`` naming the port if not."""
        import serial

        ser = self._open()
        try:
            self._configure(ser, reset)
        except (serial.SerialException, OSError, _TermiosError) as exc:
            with contextlib.suppress(Exception):
                ser.close()
            raise ConnectionError(
                f"PATRIOT on {self.port}: link failed ({_error_text(exc)})"
            ) from exc
        except BaseException:  # any failure: never leave the port open (and locked) behind
            with contextlib.suppress(Exception):
                ser.close()
            raise
        self._serial = ser

    def _configure(self, ser: Any, reset: bool) -> None:
        self._write(ser, b"P")  # stops continuous output
        time.sleep(0.05)
        ser.reset_input_buffer()
        if reset:
            self._write(ser, b"\x19")  # Ctrl-Y: warm reset, the unit re-prints its banner
            got = self._read_until(ser, lambda b: b"Ready!" in b, self.reset_timeout)
            if b"Ready!" not in got:
                raise ConnectionError(
                    f"PATRIOT on {self.port}: no 'Patriot Ready!' banner within "
                    f"{self.reset_timeout:g} s of a warm reset (Ctrl-Y); is the unit powered, "
                    f"and is its baud switch at {self.baudrate}?"
                )
            time.sleep(0.05)
        else:
            self._write(ser, b"\r")  # a lone CR is answered by an 'invalid command' reply
            if not self._read_until(ser, lambda b: len(b) >= 4, self.reply_timeout):
                raise ConnectionError(
                    f"PATRIOT on {self.port}: no answer to a link probe within "
                    f"{self.reply_timeout:g} s; is the unit powered, and is its baud switch "
                    f"at {self.baudrate}?"
                )
        hx, hy, hz = (f"{v:g}" for v in self.hemisphere)
        commands = [
            b"U1\r",  # centimetres
            f"H*,{hx},{hy},{hz}\r".encode(),
            ("O*," + ",".join(str(i) for i in self.items) + "\r").encode(),
            b"F1\r" if self.output_format == "binary" else b"F0\r",
        ]
        for command in commands:
            self._write(ser, command)
        time.sleep(0.05)
        ser.reset_input_buffer()
        self.parser.reset()
        # Poll one record per active station: proves the format, units and item list took.
        self._write(ser, b"P")
        seen: dict[int, PatriotRecord] = {}
        probe = RecordParser(self.items, self.output_format, stations=(1, 2))
        fed = 0
        first_seen = math.inf

        def complete(data: bytes) -> bool:
            nonlocal fed, first_seen
            for event in probe.feed(data[fed:]):
                if isinstance(event, PatriotRecord):
                    seen[event.station] = event
                    first_seen = min(first_seen, time.monotonic())
                else:
                    self.replies.append(event)
            fed = len(data)
            if self.requested_stations is not None:
                return set(self.requested_stations) <= set(seen)
            # auto-detect: the second station's record follows the first back to back
            return len(seen) == 2 or time.monotonic() - first_seen > 0.05

        self._read_until(ser, complete, self.reply_timeout)
        wanted = self.requested_stations
        if not seen or (wanted is not None and not set(wanted) <= set(seen)):
            raise ConnectionError(
                f"PATRIOT on {self.port}: no valid {self.output_format} record for station(s) "
                f"{list(wanted or (1,))} after configuration (got stations {sorted(seen)})"
            )
        stations = tuple(sorted(seen)) if wanted is None else wanted
        self._write(ser, b"C\r")
        now = time.monotonic()
        with self._lock:
            self._stations = stations
            self._last_record_time = max(self._last_record_time, now)
            if self._state in _DOWN:  # a reconnect: the poll answered, the stream must follow
                self._state = "stalled" if self._state == "stalled" else "lost"
                self._message = (
                    f"{self._message.partition('; reconnecting')[0]}; {self.port} answers "
                    "again, waiting for its record stream to resume"
                )
            else:
                self._state = "connected"
                self._message = f"connected to {self.port} (stations {list(stations)})"

    # -- reader thread -----------------------------------------------------------------------
    def _run(self) -> None:
        """The reader thread: read, watch, reconnect until stopped.  Nothing may end it early:
        a dead reader would leave the watchdog dead too and the state frozen."""
        while not self._stop.is_set():
            try:
                self._run_once()
            except Exception as exc:  # a bug or an error nobody foresaw: lose the link, go on
                if self._stop.is_set():
                    break
                log.exception("PATRIOT reader on %s: unexpected error", self.port)
                self._set_state(
                    "lost",
                    f"tracker lost: unexpected error on {self.port} "
                    f"({type(exc).__name__}: {_error_text(exc)})",
                )
                self._close()

    def _run_once(self) -> None:
        """One step of the reader: a read and the watchdog, or a reconnect when the port is
        closed."""
        import serial

        ser = self._serial
        if ser is None:
            self._reconnect()
            return
        try:
            data = ser.read(max(1, ser.in_waiting))
        except (serial.SerialException, OSError, _TermiosError, TypeError, AttributeError) as exc:
            if self._stop.is_set():
                return
            self._set_state("lost", f"tracker lost: {self.port} disconnected ({exc})")
            self._close()
            return
        now = time.monotonic()
        if data:
            self._handle(self.parser.feed(data, now))
        if now - self._last_record_time > self.lost_timeout:
            self._set_state(
                "stalled",
                f"tracker lost: stalled, no record from {self.port} for {self.lost_timeout:g} s",
            )
            self._close()

    def _handle(self, events: list[PatriotRecord | DeviceReply]) -> None:
        callback = self.on_record
        for event in events:
            if isinstance(event, DeviceReply):
                self.replies.append(event)
                continue
            with self._lock:
                station = event.station
                if event.stylus and not self._stylus.get(station, False):
                    self._presses[station] = self._presses.get(station, 0) + 1
                if event.stylus is not None:
                    self._stylus[station] = event.stylus
                event = dataclasses.replace(event, stylus_presses=self._presses.get(station, 0))
                self._latest[station] = event
                self._records += 1
                self._last_record_time = event.receive_time
                self._arrivals.append(event.receive_time)
                if self._state != "connected":
                    self._state = "connected"
                    self._message = f"connected to {self.port}"
                self._lock.notify_all()
            self.sample_signal.notify()
            if callback is not None:
                try:
                    callback(event)
                except Exception:  # a consumer's bug must not end the reader (and the watchdog)
                    with self._lock:
                        self._callback_errors += 1
                        first = self._callback_errors == 1
                    # the first with its traceback; after that one line per thousand records
                    if first:
                        log.exception("PATRIOT on %s: on_record callback failed", self.port)
                    elif self._callback_errors % 1000 == 0:
                        log.error(
                            "PATRIOT on %s: on_record callback failed %d times",
                            self.port,
                            self._callback_errors,
                        )

    def _reconnect(self) -> None:
        """Reopen and reconfigure with exponential back-off; the second try onward resets."""
        first, longest = self.backoff
        attempt = 0
        lost_state, lost_message = self._state, self._message
        down = lost_state if lost_state in _DOWN else "lost"
        while not self._stop.is_set():
            delay = min(longest, first * 2**attempt)
            if self._stop.wait(delay):
                return
            try:
                self._connect(reset=attempt >= 1)
            except ConnectionError as exc:
                attempt += 1
                self._set_state(down, f"{lost_message}; reconnecting (try {attempt}: {exc})")
                continue
            except Exception as exc:  # unforeseen: a failed try like any other, back-off goes on
                log.exception("PATRIOT on %s: unexpected error while reconnecting", self.port)
                attempt += 1
                self._set_state(
                    down,
                    f"{lost_message}; reconnecting (try {attempt}: unexpected "
                    f"{type(exc).__name__}: {_error_text(exc)})",
                )
                continue
            with self._lock:
                self._reconnects += 1
            return


# --------------------------------------------------------------------------- the input device
class PatriotInput:
    """``patriot:PORT`` input device: the hand sensor's position (tracker frame) and the button.

    ``button="hold"``: the hand is closed while the stylus button is held down.
    ``button="toggle"``: each press flips the hand (presses are counted in the reader thread,
    so a short click between two reads is not lost).
    """

    def __init__(
        self,
        spec: str,
        port: str,
        *,
        button: Literal["hold", "toggle"] = "hold",
        hand_station: int = 1,
        **tracker_kwargs: Any,
    ) -> None:
        if button not in ("hold", "toggle"):
            raise ValueError(f"{spec!r}: button must be 'hold' or 'toggle', got {button!r}")
        if hand_station not in (1, 2):
            raise ValueError(f"{spec!r}: station must be 1 or 2, got {hand_station!r}")
        self.spec = spec
        self.button = button
        self.hand_station = hand_station
        self.tracker = PatriotTracker(port, **tracker_kwargs)
        self.sample_signal = self.tracker.sample_signal

    def connect(self) -> None:
        """Open and configure the tracker (``ConnectionError`` naming the port)."""
        self.tracker.start()

    def disconnect(self) -> None:
        """Stop the tracker and release the port."""
        self.tracker.stop()

    def read(self) -> HandSample | None:
        """The newest hand sample (tracker frame, metres); the last one while the tracker is lost."""
        latest = self.tracker.latest()
        record = latest.get(self.hand_station)  # never another sensor's: status() says so
        if record is None:
            return None
        if self.button == "hold":
            grip = any(bool(r.stylus) for r in latest.values())
        else:
            grip = sum(r.stylus_presses for r in latest.values()) % 2 == 1
        return HandSample(
            position=record.position,
            grip_closed=grip,
            timestamp=record.receive_time,
            orientation=record.orientation,
            frame="tracker",
        )

    def status(self) -> InputStatus:
        """Connected, rate, age of the newest record, and "tracker lost ..." when lost."""
        stats = self.tracker.stats()
        message = stats.message
        others = sorted(self.tracker.latest())
        if others and self.hand_station not in others:
            message = (
                f"no record from station {self.hand_station}, the hand's (the tracker sends "
                f"station {', '.join(map(str, others))}): plug the hand sensor there or choose "
                f",station={others[0]}" + (f"; {message}" if message else "")
            )
        return InputStatus(
            connected=stats.state == "connected",
            rate_hz=stats.rate_hz,
            last_sample_age=stats.last_sample_age,
            message=message,
            extra=stats.to_dict(),
        )


def parse_spec_options(spec: str, rest: str) -> tuple[str, dict[str, Any]]:
    """``PORT[,key=value...]`` -> (port, keyword arguments of :class:`PatriotInput`)."""
    port, _, option_text = rest.partition(",")
    port = port.strip()
    if not port:
        raise ValueError(f"input {spec!r}: expected patriot:PORT, e.g. patriot:/dev/ttyUSB0")
    if "?" in port or "=" in port:
        raise ValueError(
            f"input {spec!r}: options follow the port after commas, e.g. "
            "patriot:/dev/ttyUSB0,baud=115200"
        )
    kwargs: dict[str, Any] = {}
    # the other schemes' parser: spaces around names and values are stripped
    for key, value in parse_options(option_text, f"input {spec!r}:").items():
        if key == "baud":
            # ASCII: str.isdigit also takes other scripts' digits (Arabic-Indic, say)
            if not (value.isascii() and value.isdigit()):
                raise ValueError(f"input {spec!r}: baud must be a number, got {value!r}")
            kwargs["baudrate"] = int(value)
        elif key == "format":
            if value not in ("binary", "ascii"):
                raise ValueError(f"input {spec!r}: format must be binary or ascii, got {value!r}")
            kwargs["output_format"] = value
        elif key == "button":
            kwargs["button"] = value
        elif key == "station":
            if value not in ("1", "2"):
                raise ValueError(f"input {spec!r}: station must be 1 or 2, got {value!r}")
            kwargs["hand_station"] = int(value)
        elif key == "hemisphere":
            if value not in _HEMISPHERES:
                raise ValueError(
                    f"input {spec!r}: hemisphere must be one of {', '.join(_HEMISPHERES)}"
                )
            kwargs["hemisphere"] = _HEMISPHERES[value]
        elif key == "reset":
            if value not in ("0", "1"):
                raise ValueError(f"input {spec!r}: reset must be 0 or 1, got {value!r}")
            kwargs["reset"] = value == "1"
        else:
            raise ValueError(
                f"input {spec!r}: unknown option {key!r} "
                "(known: baud, format, button, station, hemisphere, reset)"
            )
    return port, kwargs


def _factory(spec: str, rest: str, **kwargs: Any) -> PatriotInput:
    port, options = parse_spec_options(spec, rest)
    return PatriotInput(spec, port, **{**options, **kwargs})


register_input("patriot", _factory)
