"""A WebXR headset as an input device: the controller's grip pose or the tracked wrist.

Scheme ``webxr`` (``open_input("webxr", hub=xr_server)``).  The headset's browser opens the
page the app serves at ``/xr`` (:mod:`vrcatch_web.app.xr_server`), enters an immersive session
and sends, at the display rate, one JSON message per frame over a WebSocket: the pose of the
controller's grip (or of the hand-tracking wrist), the trigger (or the thumb-index pinch), the
head pose, each with the page's timestamp.  This module holds what arrives: :class:`WebXRHand`
is the device the control loop reads, :func:`parse_client_message` the one check every message
passes (known keys, finite numbers, bounded sizes), so the transport only moves bytes.

The poses are in the headset's ``local-floor`` frame (y up, metres): the device reports in the
tracker frame and the loop maps it with the workspace map, as for the PATRIOT.  Until the
operator calibrates or presses "put the robot in front of me" (:func:`placement_from_pose`),
:func:`default_workspace_map` assumes them standing at the origin of that frame, facing -z.
"""

from __future__ import annotations

import math
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import orjson

from vrcatch_web import calibration
from vrcatch_web.inputs.base import (
    HandSample,
    InputStatus,
    SampleSignal,
    parse_options,
    register_input,
)
from vrcatch_web.validation import finite_number

Source = Literal["controller", "hand"]

#: the longest client message accepted, bytes (a pose message is about 300)
MAX_MESSAGE_BYTES = 2048
#: the largest coordinate accepted, metres from the headset's floor origin
MAX_COORDINATE = 20.0
#: a quaternion whose norm is further than this from 1 is refused (rounding is normalised away)
QUATERNION_TOLERANCE = 0.05
#: the longest text field (user agent, session mode), characters
MAX_TEXT = 200
#: keys each message type may carry ("type" included); a key not listed is refused
MESSAGE_KEYS: dict[str, frozenset[str]] = {
    "pose": frozenset({"type", "seq", "t", "source", "p", "q", "grip", "head", "handedness"}),
    "place": frozenset({"type"}),
    "throw": frozenset({"type"}),
    "ping": frozenset({"type", "id"}),
    "ack": frozenset({"type", "id"}),
    "session": frozenset({"type", "state", "mode", "ua"}),
}
#: what a ``pose`` message must carry
POSE_REQUIRED = frozenset({"type", "seq", "t", "source", "p", "q", "grip"})
SESSION_STATES = ("started", "ended")
#: a pose's ``handedness``: its input's (WebXR's ``XRInputSource.handedness``)
HANDEDNESS = ("left", "right", "none")
#: the hands ``webxr:hand=...`` can follow
FOLLOWED_HANDS = ("left", "right")
#: the operator the default map assumes: hand at chest height 45 cm ahead, facing -z (WebXR)
DEFAULT_HAND = np.array([0.0, 1.15, -0.45])
DEFAULT_FORWARD = np.array([0.0, 0.0, -1.0])
#: WebXR's up axis (the tracker frame's)
XR_UP = np.array([0.0, 1.0, 0.0])
#: one page drives the hand at a time; one that has sent no pose for this long (the headset
#: taken off, a connection the network dropped without closing) lets another page take it
DRIVER_IDLE_SECONDS = 1.0


@dataclass(frozen=True)
class XRPose:
    """One validated pose message: hand (grip or wrist) and, when sent, head."""

    seq: int
    page_time_ms: float
    source: Source
    position: np.ndarray
    rotation: np.ndarray
    grip_closed: bool
    head_position: np.ndarray | None = None
    head_rotation: np.ndarray | None = None
    #: the input's hand, one of :data:`HANDEDNESS`; "" when the page did not say
    handedness: str = ""


@dataclass
class _Page:
    """What the device knows of one connected page: its poses' numbering, its immersive
    session, and when its newest accepted pose arrived."""

    last_seq: int = -1
    session: str = ""
    last_pose: float = -math.inf


#: no page drives the hand (``None`` is a page: the anonymous one of a direct caller)
_NOBODY = object()


@dataclass(frozen=True)
class XRMessage:
    """A validated client message: ``kind`` is a key of :data:`MESSAGE_KEYS`."""

    kind: str
    pose: XRPose | None = None
    #: a ``ping``'s id, or the number of the frame an ``ack`` says the page has received
    ping_id: int | None = None
    session_state: str = ""
    session_mode: str = ""


def quaternion_matrix(q: np.ndarray) -> np.ndarray:
    """The rotation matrix (3, 3) of a unit quaternion ``(x, y, z, w)`` (WebXR's order)."""
    x, y, z, w = (float(v) for v in q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def _vector(value: Any, name: str, n: int, bound: float) -> np.ndarray:
    if not isinstance(value, list) or len(value) != n:
        raise ValueError(f"{name} must be a list of {n} numbers")
    v = np.array([finite_number(x, f"{name}[{i}]") for i, x in enumerate(value)])
    if np.any(np.abs(v) > bound):
        raise ValueError(f"{name} is out of range (|value| <= {bound:g}): {v.tolist()}")
    return v


def _rotation(value: Any, name: str) -> np.ndarray:
    q = _vector(value, name, 4, 1.0 + QUATERNION_TOLERANCE)
    norm = float(np.linalg.norm(q))
    if abs(norm - 1.0) > QUATERNION_TOLERANCE:
        raise ValueError(f"{name} must be a unit quaternion (x, y, z, w), its norm is {norm:.3g}")
    return quaternion_matrix(q / norm)


def _text(value: Any, name: str) -> str:
    if not isinstance(value, str) or len(value) > MAX_TEXT or not value.isprintable():
        raise ValueError(f"{name} must be printable text of at most {MAX_TEXT} characters")
    return value


def parse_client_message(data: str | bytes) -> XRMessage:
    """Validate one WebSocket message from the page; ``ValueError`` saying what is wrong.

    Accepted: ``pose`` (``seq`` int >= 0, ``t`` page ms, ``source`` "controller"|"hand", ``p``
    [x, y, z] m, ``q`` [x, y, z, w], ``grip`` bool, optional ``head`` {``p``, ``q``} and
    ``handedness`` (one of :data:`HANDEDNESS`)),
    ``place``, ``throw`` (the controller's B/Y button: one ball, as the panel's *Throw*),
    ``ping`` (``id`` int), ``ack`` (``id`` int: the newest frame the page has received, the
    server's flow control) and ``session`` (``state`` started|ended, ``mode``, ``ua``).
    Nothing else: unknown keys, types or values are refused.
    """
    if len(data) > MAX_MESSAGE_BYTES:
        raise ValueError(f"message of {len(data)} bytes is over the {MAX_MESSAGE_BYTES} limit")
    try:
        msg = orjson.loads(data)
    except orjson.JSONDecodeError as exc:
        raise ValueError(f"message is not JSON ({exc})") from None
    if not isinstance(msg, dict):
        raise ValueError(f"message must be a JSON object, got {type(msg).__name__}")
    kind = msg.get("type")
    if not isinstance(kind, str) or kind not in MESSAGE_KEYS:
        raise ValueError(
            f"unknown message type {repr(kind)[:80]}: expected one of {sorted(MESSAGE_KEYS)}"
        )
    unknown = set(msg) - MESSAGE_KEYS[kind]
    if unknown:
        raise ValueError(f"{kind} message has unknown key(s): {', '.join(sorted(unknown))}")
    if kind in ("place", "throw"):
        return XRMessage(kind)
    if kind in ("ping", "ack"):
        ping_id = msg.get("id")
        if isinstance(ping_id, bool) or not isinstance(ping_id, int) or not 0 <= ping_id < 2**53:
            raise ValueError(f"{kind} id must be an integer in [0, 2**53)")
        return XRMessage(kind, ping_id=ping_id)
    if kind == "session":
        state = msg.get("state")
        if state not in SESSION_STATES:
            raise ValueError(f"session state must be one of {SESSION_STATES}, got {state!r}")
        mode = _text(msg.get("mode", ""), "session mode")
        _text(msg.get("ua", ""), "session ua")
        return XRMessage("session", session_state=state, session_mode=mode)
    missing = POSE_REQUIRED - set(msg)
    if missing:
        raise ValueError(f"pose message is missing key(s): {', '.join(sorted(missing))}")
    seq = msg["seq"]
    if isinstance(seq, bool) or not isinstance(seq, int) or not 0 <= seq < 2**53:
        raise ValueError("pose seq must be an integer in [0, 2**53)")
    page_time = finite_number(msg["t"], "pose t")
    if page_time < 0:
        raise ValueError(f"pose t must be >= 0 (page milliseconds), got {page_time!r}")
    source = msg["source"]
    if source not in ("controller", "hand"):
        raise ValueError(f"pose source must be 'controller' or 'hand', got {source!r}")
    if not isinstance(msg["grip"], bool):
        raise ValueError(f"pose grip must be true or false, got {msg['grip']!r}")
    handedness = msg.get("handedness", "")
    if "handedness" in msg and handedness not in HANDEDNESS:
        raise ValueError(f"pose handedness must be one of {HANDEDNESS}, got {handedness!r}")
    head_p = head_r = None
    if "head" in msg:
        head = msg["head"]
        if not isinstance(head, dict) or set(head) != {"p", "q"}:
            raise ValueError("pose head must be an object with exactly p and q")
        head_p = _vector(head["p"], "head p", 3, MAX_COORDINATE)
        head_r = _rotation(head["q"], "head q")
    pose = XRPose(
        seq=seq,
        page_time_ms=page_time,
        source=source,
        position=_vector(msg["p"], "pose p", 3, MAX_COORDINATE),
        rotation=_rotation(msg["q"], "pose q"),
        grip_closed=msg["grip"],
        head_position=head_p,
        head_rotation=head_r,
        handedness=handedness,
    )
    return XRMessage("pose", pose=pose)


def default_workspace_map() -> calibration.WorkspaceMap:
    """The map before any calibration: :func:`calibration.placement_map` for an operator with
    the hand at :data:`DEFAULT_HAND`, facing -z (true scale)."""
    return calibration.placement_map(DEFAULT_HAND, DEFAULT_FORWARD, XR_UP)


def pose_source(pose: XRPose) -> str:
    """Which input made a pose, as a sample's ``source``: ``"controller"`` or ``"hand"``, then
    ``/`` and its handedness when the page said it (``"controller/right"``)."""
    return f"{pose.source}/{pose.handedness}" if pose.handedness else pose.source


def placement_from_pose(pose: XRPose) -> calibration.WorkspaceMap:
    """ "Put the robot in front of me" from one pose: the hand goes to the gripper's home point
    and the head's forward direction (its -z, WebXR) becomes the robot's +x.  Without a head
    pose the hand's own -z is used."""
    facing = pose.head_rotation if pose.head_rotation is not None else pose.rotation
    return calibration.placement_map(pose.position, -facing[:, 2], XR_UP)


class WebXRHand:
    """The newest pose a WebXR page sent (see the module docstring).

    Thread-safe: the XR server's thread writes (:meth:`accept`, :meth:`refuse`,
    :meth:`client_connected`, ...), the control loop's pump reads.
    """

    def __init__(
        self,
        spec: str = "webxr",
        *,
        hand: str | None = None,
        hub: Any | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        """``hand``: "left" or "right" to follow that hand only (``webxr:hand=left``: the page
        sends that hand's input, and a pose of another is refused); None (plain ``webxr``)
        follows the right hand when both are tracked, else the one that is.  ``hub``: the
        app's XR server (:class:`vrcatch_web.app.xr_server.XRServer`); the device attaches to
        it on :meth:`connect` and detaches on :meth:`disconnect`."""
        if hand is not None and hand not in FOLLOWED_HANDS:
            raise ValueError(f"webxr hand must be one of {FOLLOWED_HANDS}, got {hand!r}")
        self.spec = spec
        self.hand = hand
        self._hub = hub
        self._clock = clock
        self._lock = threading.Lock()
        self._sample: HandSample | None = None
        self._pose: XRPose | None = None
        #: the page the newest pose came from (a page's placement uses only its own pose)
        self._pose_page: object = _NOBODY
        self._stamps: deque[float] = deque(maxlen=256)
        #: (seq, arrival time) of the driving page's newest poses: the latency trace's
        #: "server receive"
        self._arrivals: deque[tuple[int, float]] = deque(maxlen=512)
        #: the connected pages, by the server's connection (any hashable; None for a caller
        #: that has one page and names none)
        self._pages: dict[object, _Page] = {}
        #: the page whose poses drive the hand, or _NOBODY
        self._driver: object = _NOBODY
        self._connected = False
        #: client messages refused so far, and the reason of the newest
        self.refusals = 0
        self.last_refusal = ""
        #: pose messages accepted so far
        self.poses = 0
        self._on_place: Callable[[calibration.WorkspaceMap], None] | None = None
        self._on_throw: Callable[[], None] | None = None
        #: raised on every accepted pose (the app's device pump wakes at once)
        self.sample_signal = SampleSignal()

    # ------------------------------------------------------------------ InputDevice
    def connect(self) -> None:
        """Attach to the XR server (its page's poses reach this device from now on)."""
        if self._hub is not None:
            self._hub.attach(self)
        self._connected = True

    def read(self) -> HandSample | None:
        """The newest pose as a tracker-frame sample, or ``None`` before the first one."""
        with self._lock:
            return self._sample

    def disconnect(self) -> None:
        """Detach from the XR server.  Safe to call twice."""
        if self._hub is not None and self._connected:
            self._hub.detach(self)
        self._connected = False

    def status(self) -> InputStatus:
        """Connected while a page is connected; rate over the last 2 s; the refusals."""
        now = self._clock()
        with self._lock:
            stamps = [t for t in self._stamps if now - t < 2.0]
            rate = (len(stamps) - 1) / (stamps[-1] - stamps[0]) if len(stamps) > 2 else 0.0
            age = now - self._sample.timestamp if self._sample is not None else float("inf")
            pages = len(self._pages)
            session = self._session_locked()
            if pages == 0:
                message = "disconnected: open the /xr page serve printed in the headset"
            elif not session:
                message = "page connected: press Enter VR in the headset"
            else:
                message = f"{session}: trigger or pinch closes the grip"
            if pages > 1:
                message += (
                    f"; {pages} pages connected: one drives the hand, another's poses are "
                    "refused until it has sent none for "
                    f"{DRIVER_IDLE_SECONDS:g} s or left VR"
                )
            if self.hand is not None:
                message += f"; follows the {self.hand} hand"
            if self.last_refusal:
                message += f" (refused {self.refusals}: {self.last_refusal})"
            return InputStatus(
                connected=self._connected and pages > 0,
                rate_hz=float(rate),
                last_sample_age=float(age),
                message=message,
                extra={
                    "clients": pages,
                    "session": session,
                    "source": self._pose.source if self._pose is not None else "",
                    "hand": self.hand or "",
                    "handedness": self._pose.handedness if self._pose is not None else "",
                    "poses": self.poses,
                    "refusals": self.refusals,
                    "last_refusal": self.last_refusal,
                    "grip_closed": bool(self._sample is not None and self._sample.grip_closed),
                },
            )

    # ------------------------------------------------------------------ from the server
    def _session_locked(self) -> str:
        """The immersive session shown: the driving page's, else the first page's in one."""
        driver = self._pages.get(self._driver) if self._driver is not _NOBODY else None
        if driver is not None and driver.session:
            return driver.session
        return next((page.session for page in self._pages.values() if page.session), "")

    def _release_locked(self, page: object) -> None:
        if self._driver is not _NOBODY and self._driver == page:
            self._driver = _NOBODY
            self._arrivals.clear()

    def _driven_by_another_locked(self, page: object, now: float) -> bool:
        """Whether a page other than ``page`` drives the hand and has sent a pose within
        :data:`DRIVER_IDLE_SECONDS`."""
        if self._driver is _NOBODY or self._driver == page:
            return False
        driver = self._pages.get(self._driver)
        return driver is not None and now - driver.last_pose < DRIVER_IDLE_SECONDS

    def client_connected(self, page: object = None) -> None:
        """A page opened its WebSocket (``page``: the server's connection); its poses are
        numbered afresh."""
        with self._lock:
            self._pages[page] = _Page()
            self._release_locked(page)

    def client_disconnected(self, page: object = None) -> None:
        """A page's WebSocket closed (the last sample stays where the hand was); if it drove
        the hand, the next page to send a pose takes it."""
        with self._lock:
            self._pages.pop(page, None)
            self._release_locked(page)

    def refuse(self, reason: str) -> None:
        """Count a refused message (shown in the panel through :meth:`status`)."""
        with self._lock:
            self.refusals += 1
            self.last_refusal = reason

    def set_session(self, state: str, mode: str, page: object = None) -> None:
        """The page entered (``started``, with its mode) or left an immersive session; one that
        leaves no longer drives the hand."""
        with self._lock:
            entry = self._pages.get(page)
            if entry is None:
                return  # not connected (closed meanwhile): nothing to show
            entry.session = (mode or "immersive") if state == "started" else ""
            if not entry.session:
                self._release_locked(page)

    def on_place(self, callback: Callable[[calibration.WorkspaceMap], None] | None) -> None:
        """Call ``callback(map)`` when the page asks to put the robot in front of the operator."""
        self._on_place = callback

    def on_throw(self, callback: Callable[[], None] | None) -> None:
        """Call ``callback()`` when the page asks for a throw (it raises ``ValueError`` when
        the throw cannot be sent)."""
        self._on_throw = callback

    def accept(self, pose: XRPose, page: object = None) -> None:
        """Take a validated pose from ``page`` (the server's connection); ``ValueError`` (and
        nothing changes) when it is not newer than that page's last one, is not of the hand this
        input follows, or another page drives the hand (the caller counts it with
        :meth:`refuse`).  The first page to send a pose drives the hand until it closes, leaves
        VR or sends none for :data:`DRIVER_IDLE_SECONDS`: two pages' poses are never mixed."""
        now = self._clock()
        if self.hand is not None and pose.handedness != self.hand:
            raise ValueError(
                f"pose from the {pose.handedness or 'unnamed'} hand, but this input follows the "
                f"{self.hand} hand (webxr:hand={self.hand})"
            )
        with self._lock:
            if page not in self._pages:
                raise ValueError("pose from a page that is not connected")
            entry = self._pages[page]
            if self._driven_by_another_locked(page, now):
                raise ValueError(
                    "pose from a second page: another page drives the hand (leave VR there or "
                    f"close it; it lets go {DRIVER_IDLE_SECONDS:g} s after its last pose)"
                )
            if pose.seq <= entry.last_seq:
                raise ValueError(
                    f"pose seq {pose.seq} is not after {entry.last_seq} (out of order)"
                )
            if self._driver is _NOBODY or self._driver != page:
                self._driver = page
                self._arrivals.clear()
            entry.last_seq = pose.seq
            entry.last_pose = now
            self._pose = pose
            self._pose_page = page
            self.poses += 1
            self._stamps.append(now)
            self._arrivals.append((pose.seq, now))
            self._sample = HandSample(
                position=pose.position.copy(),
                grip_closed=pose.grip_closed,
                timestamp=now,
                orientation=pose.rotation.copy(),
                frame="tracker",
                source=pose_source(pose),
            )
        self.sample_signal.notify()

    def arrival(self, seq: int) -> float | None:
        """When the pose ``seq`` of the driving page was accepted (the device's clock), or None
        when it is not among its newest 512."""
        with self._lock:
            for number, when in reversed(self._arrivals):
                if number == seq:
                    return when
                if number < seq:
                    return None
        return None

    def place(self, page: object = _NOBODY) -> calibration.WorkspaceMap:
        """The placement map from the newest pose, handed to the :meth:`on_place` callback;
        ``ValueError`` when no pose has arrived yet, or when ``page`` (a page's request; the
        panel names none) is not the page driving the hand or did not send that pose."""
        now = self._clock()
        with self._lock:
            pose = self._pose
            if page is not _NOBODY and self._driven_by_another_locked(page, now):
                raise ValueError(
                    "another page drives the hand: place the robot from that page, or leave VR "
                    "there first"
                )
            if page is not _NOBODY and pose is not None and self._pose_page != page:
                raise ValueError(
                    "the newest pose is another page's: enter VR on this page first, so that "
                    "the robot is placed in front of you"
                )
        if pose is None:
            raise ValueError("no pose from the headset yet: enter VR first")
        workspace_map = placement_from_pose(pose)
        if self._on_place is not None:
            self._on_place(workspace_map)
        return workspace_map

    def throw(self, page: object = _NOBODY) -> None:
        """A page asks for one ball (its controller's B/Y button), handed to the
        :meth:`on_throw` callback; ``ValueError`` when another page drives the hand or nothing
        takes throws."""
        with self._lock:
            if page is not _NOBODY and self._driven_by_another_locked(page, self._clock()):
                raise ValueError("another page drives the hand: throw from that page")
        if self._on_throw is None:
            raise ValueError("this app takes no throw from the headset: use the panel's Throw")
        self._on_throw()

    @staticmethod
    def default_workspace_map() -> calibration.WorkspaceMap:
        """The map the app uses for this device until it is calibrated or placed."""
        return default_workspace_map()


def _factory(spec: str, rest: str, **kwargs: Any) -> WebXRHand:
    options = parse_options(rest, "webxr")
    hand = options.pop("hand", None)
    if options:
        raise ValueError(
            f"input {spec!r}: webxr takes only hand=left or hand=right, not "
            f"{', '.join(sorted(options))} (the page's port is serve's --xr-port)"
        )
    if hand is not None and hand not in FOLLOWED_HANDS:
        raise ValueError(f"input {spec!r}: hand must be left or right, got {hand!r}")
    allowed = {"hub", "clock"}
    return WebXRHand(spec, hand=hand, **{k: v for k, v in kwargs.items() if k in allowed})


register_input("webxr", _factory)
