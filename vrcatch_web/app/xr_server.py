"""The WebXR page's server: ``/xr`` (page, vendored three.js, the URDF) and its WebSocket.

viser serves its own client and offers no way to add a route or TLS, so ``serve --input webxr``
runs this small server beside it, on a second port (``--xr-port``, by default viser's + 1), with
the ``websockets`` package viser itself uses.  One port carries both:

* ``GET /xr`` the page (``app/webxr/index.html``), ``/xr/*.js`` its scripts (the page's, and
  its socket's worker), ``/xr/vendor/...`` three.js, urdf-loader, iwer and the WebXR input
  profiles' controller and hand models (``app/webxr/vendor/README.md``), ``/xr/urdf/...`` the
  KR6's URDF and STL meshes (``urdf/kr6/``), ``/xr/hand/open.stl`` and ``closed.stl`` the
  desktop view's hand (:func:`.scene.hand_meshes`, made here).  Nothing else is served;
  nothing is fetched from elsewhere.
* ``/xr/ws`` the WebSocket: the page's poses in (each checked by
  :func:`vrcatch_web.inputs.webxr.parse_client_message`, handed to the attached
  :class:`~vrcatch_web.inputs.webxr.WebXRHand`), the loop's frames out (joints, gripper, ball),
  newest only, and one at a time: a page gets the next frame once it has acknowledged
  (``ack``) the one before, so no frame waits in the browser behind older ones (the kernel's
  and the browser's buffers would otherwise hold a queue the server cannot see).  The page
  reads its socket in a worker, which acknowledges a frame as it arrives and leaves only the
  newest for the page's next frame callback (in a shared buffer: every response carries the
  cross-origin isolation headers it needs).  A client whose socket has not drained is
  skipped as well.  Each frame carries its ``trace``: when its hand sample reached the app, when
  the loop built it, when the app received it and when it was sent (ms since the epoch), the
  hops of the latency benchmark (docs/webxr.md).

The WebSocket is refused (HTTP 403, counted, the reason in the panel) without the app's token
(``?token=``, the rule of ``server.CatchApp``) or from a page of another origin (its ``Origin``
must be this server's own).  With an ``ssl_context`` (``serve --tls``, :mod:`.tls`) it is
``https`` / ``wss``, which a headset on the LAN needs for WebXR.
"""

from __future__ import annotations

import asyncio
import contextlib
import functools
import hmac
import http
import logging
import math
import threading
import time
import urllib.parse
from pathlib import Path
from typing import Any

import orjson
import websockets
from websockets.asyncio.server import ServerConnection, serve
from websockets.datastructures import Headers
from websockets.http11 import Request, Response

from vrcatch_web import calibration, control, robot_model, world
from vrcatch_web.app import scene
from vrcatch_web.app.host_check import host_refusal
from vrcatch_web.control import FrameState
from vrcatch_web.inputs.webxr import MAX_MESSAGE_BYTES, WebXRHand, parse_client_message

_log = logging.getLogger(__name__)

#: the page and its script
PAGE_DIR = Path(__file__).resolve().parent / "webxr"
#: files under these URL prefixes, from these folders, with these suffixes
ROUTES: dict[str, tuple[Path, frozenset[str]]] = {
    # the modules, and the input profiles' lists and glTF models (controller, hand)
    "vendor": (PAGE_DIR / "vendor", frozenset({".js", ".json", ".glb"})),
    "urdf": (robot_model.URDF_DIR, frozenset({".urdf", ".stl"})),
}
CONTENT_TYPES = {
    ".html": "text/html; charset=utf-8",
    ".js": "text/javascript; charset=utf-8",
    ".urdf": "application/xml",
    ".stl": "model/stl",
    ".json": "application/json",
    ".glb": "model/gltf-binary",
}
#: the desktop view's open and closed hand (URLs under ``/xr/``), which the page draws merged
#: with the gripper
HAND_MESH_URLS = {"open": "hand/open.stl", "closed": "hand/closed.stl"}
#: on every response: the page is cross-origin isolated, which its shared frame buffer needs
#: (the socket's worker writes the newest frame there, ``webxr/xr-socket.js``); the page loads
#: nothing from another origin, so nothing is lost
ISOLATION_HEADERS = {
    "Cross-Origin-Opener-Policy": "same-origin",
    "Cross-Origin-Embedder-Policy": "require-corp",
}
#: a client's unsent bytes above which it gets no new frame until they drain
SEND_BACKLOG_LIMIT = 64 * 1024
#: a frame not acknowledged within this many seconds no longer holds the next one back (a page
#: that does not acknowledge still gets a frame a second)
ACK_TIMEOUT = 1.0
WS_PATH = "/xr/ws"
#: what a client did wrong when its connection fails in the opening handshake: it closed or reset
#: the connection, sent no valid HTTP request or upgrade, or took too long (a headset's
#: browser closing, a scanner on the LAN); any other failure there is a bug of the server's
CLIENT_HANDSHAKE_FAILURES = (
    websockets.exceptions.InvalidHandshake,
    EOFError,
    ConnectionError,
    TimeoutError,
)


class OneLineHandshakeFailures(logging.Filter):
    """websockets logs every failed opening handshake as an error with its traceback (30
    lines for a client that closed mid-request); one that is the client's doing becomes a
    one-line warning naming the server (``label``), the client and why.  Other records pass
    unchanged."""

    def __init__(self, label: str) -> None:
        super().__init__()
        self.label = label

    def filter(self, record: logging.LogRecord) -> bool:
        exc = record.exc_info[1] if record.exc_info else None
        if record.msg != "opening handshake failed" or not isinstance(
            exc, CLIENT_HANDSHAKE_FAILURES
        ):
            return True
        connection = getattr(record, "websocket", None)
        peer = getattr(connection, "remote_address", None)
        where = f"{peer[0]}:{peer[1]}" if isinstance(peer, tuple) and len(peer) >= 2 else "?"
        why = f"{exc}: {exc.__cause__}" if exc.__cause__ is not None else str(exc)
        record.msg = "%s: a connection from %s ended before it was served (%s)"
        record.args = (self.label, where, why or type(exc).__name__)
        record.exc_info = None
        record.exc_text = None
        record.levelno, record.levelname = logging.WARNING, "WARNING"
        return True


def one_line_handshake_failures(logger: logging.Logger, label: str) -> logging.Logger:
    """``logger`` with :class:`OneLineHandshakeFailures` for the server ``label`` (once)."""
    if not any(isinstance(f, OneLineHandshakeFailures) for f in logger.filters):
        logger.addFilter(OneLineHandshakeFailures(label))
    return logger


#: the XR server's websockets logger (``serve(logger=...)``)
HANDSHAKE_LOG = one_line_handshake_failures(
    logging.getLogger("vrcatch_web.xr_server.websockets"), "XR server"
)


def _response(status: http.HTTPStatus, body: bytes, content_type: str) -> Response:
    headers = Headers(
        {
            "Content-Type": content_type,
            "Content-Length": str(len(body)),
            "Cache-Control": "no-cache",
            "X-Content-Type-Options": "nosniff",
            **ISOLATION_HEADERS,
        }
    )
    return Response(status.value, status.phrase, headers, body)


def _refuse(status: http.HTTPStatus, reason: str) -> Response:
    return _response(status, f"vrcatch-web: {reason}\n".encode(), "text/plain; charset=utf-8")


def _may_ask_the_loop(data: str | bytes) -> bool:
    """Whether a page's message is a throw or a placement: those submit to the control loop,
    which waits while a dead loop process is restarted (seconds), so they are handled in a
    thread.  Its ``type`` as the message's parser reads it (orjson: of a key given twice, the
    last), so no other message, an ack above all, is handled off the server's loop; the
    message is validated as any other."""
    text = data if isinstance(data, str) else data.decode("utf-8", "replace")
    if '"throw"' not in text and '"place"' not in text:
        return False  # (the cheap look first: poses come at the display rate)
    try:
        message = orjson.loads(data)
    except orjson.JSONDecodeError:
        return False
    return isinstance(message, dict) and message.get("type") in ("throw", "place")


def static_file(path: str) -> Path | None:
    """The file a ``/xr...`` URL path names, or None (not served: unknown, outside its folder,
    another suffix)."""
    path = urllib.parse.unquote(path.partition("?")[0])
    if path in ("/xr", "/xr/"):
        return PAGE_DIR / "index.html"
    segments = [s for s in path.split("/") if s]
    if len(segments) < 2 or segments[0] != "xr" or any(s in (".", "..") for s in segments):
        return None
    if len(segments) == 2 and segments[1].endswith(".js"):
        candidate, root, suffixes = PAGE_DIR / segments[1], PAGE_DIR, frozenset({".js"})
    elif segments[1] in ROUTES:
        root, suffixes = ROUTES[segments[1]]
        candidate = root.joinpath(*segments[2:])
    else:
        return None
    try:
        resolved = candidate.resolve(strict=True)
    except (OSError, RuntimeError, ValueError):  # ValueError: a NUL byte (%00) in the path
        return None
    if not resolved.is_file() or resolved.suffix.lower() not in suffixes:
        return None
    if not resolved.is_relative_to(root.resolve()):
        return None
    return resolved


@functools.cache
def hand_mesh_stl(closed: bool) -> bytes:
    """The desktop view's open or closed hand (tcp frame, :func:`.scene.hand_meshes`) as
    binary STL."""
    return scene.hand_meshes()[int(closed)].export(file_type="stl")


def epoch_ms(monotonic: float, offset: float) -> float | None:
    """A ``time.monotonic()`` time as ms since the epoch (``offset`` = ``time.time() -
    time.monotonic()`` now), None for NaN: the page compares it with its own
    ``performance.timeOrigin + performance.now()``."""
    return None if math.isnan(monotonic) else 1000.0 * (monotonic + offset)


def frame_message(frame: FrameState, number: int = 0, received_at: float = math.nan) -> str:
    """A loop frame as the page reads it (JSON text): ``n`` its number (the page acknowledges
    it), ``trace`` the hops it went through (ms since the epoch, see the module docstring;
    ``received_at`` is when the app received it, ``time.monotonic()``)."""
    cfg = robot_model.configuration(frame.q, frame.grip_closed)
    drawn = scene.hand_drawn_at(frame)
    now = time.monotonic()
    offset = time.time() - now
    return orjson.dumps(
        {
            "type": "frame",
            "n": number,
            "trace": {
                "sample": epoch_ms(frame.sample_time, offset),
                "built": epoch_ms(frame.built_at, offset),
                "app": epoch_ms(received_at, offset),
                "sent": epoch_ms(now, offset),
            },
            "t": frame.t,
            "cfg": cfg,
            "tcp": frame.tcp,
            "grip": frame.grip_closed,
            "hand": frame.hand,
            # the hand as the desktop view draws it (robot frame): p, R (the tcp's, rows)
            "hand_model": None
            if drawn is None
            else {"p": drawn[0], "R": frame.tcp_rotation, "merged": drawn[1]},
            "ball": frame.ball,
            "caught": frame.ball_caught,
            "throw": frame.throw_id,
            "mode": frame.mode,
            "counters": frame.counters,
        },
        option=orjson.OPT_SERIALIZE_NUMPY,
    ).decode()


class XRServer:
    """The ``/xr`` page and its WebSocket, on a thread of its own (see the module docstring)."""

    def __init__(
        self,
        *,
        host: str,
        port: int,
        scenario: world.Scenario = world.DEFAULT_SCENARIO,
        workspace_map: calibration.WorkspaceMap | None = None,
        token: str | None = None,
        ssl_context: Any | None = None,
        flow_control: bool = True,
    ) -> None:
        """``port`` 0 picks a free one (:attr:`port` says which once started).
        ``flow_control=False`` sends every frame whether or not the page has acknowledged the
        one before (the benchmark's comparison; see the module docstring)."""
        self.host = host
        self.requested_port = int(port)
        self.port = int(port)
        self.scenario = scenario
        self.token = token
        self.ssl_context = ssl_context
        self._workspace_map = workspace_map or calibration.WorkspaceMap.identity()
        self._device: WebXRHand | None = None
        self._lock = threading.Lock()
        self._clients: set[ServerConnection] = set()
        self.flow_control = flow_control
        #: seconds after which an unacknowledged frame no longer holds the next one back
        self.ack_timeout = ACK_TIMEOUT
        #: the newest frame: (its number, the frame, when it reached this server, monotonic)
        self._latest: tuple[int, FrameState, float] | None = None
        self._frame_count = 0
        #: per client: (number, monotonic time) of the frame sent and not yet acknowledged
        self._unacked: dict[ServerConnection, tuple[int, float]] = {}
        #: per client: the number of the newest frame it was sent
        self._sent: dict[ServerConnection, int] = {}
        #: clients whose socket had not drained when the config changed: they get the newest
        #: config before their next frame (a config is state, not a frame a newer one replaces)
        self._config_owed: set[ServerConnection] = set()
        #: configs not sent at once to a client with a backlog (each sent later)
        self.configs_deferred = 0
        self._loop: asyncio.AbstractEventLoop | None = None
        self._frame_event: asyncio.Event | None = None
        self._stop_event: asyncio.Event | None = None
        self._thread: threading.Thread | None = None
        self._ready = threading.Event()
        self._error: BaseException | None = None
        #: WebSocket connections refused (token, origin), frames sent, frames skipped (backlog),
        #: frames not sent to a page still to acknowledge the one before (newer ones replace
        #: them), acknowledgements received
        self.refused_connections = 0
        self.frames_sent = 0
        self.frames_skipped = 0
        self.frames_held = 0
        self.acks = 0

    # ------------------------------------------------------------------ the device side
    def attach(self, device: WebXRHand) -> None:
        """Hand the page's poses to ``device`` from now on (the pages are told which hand it
        follows: the config again)."""
        with self._lock:  # under the lock: a page that closes meanwhile is not left behind
            self._device = device
            for ws in self._clients:
                device.client_connected(ws)
        self._send_config()

    def detach(self, device: WebXRHand) -> None:
        """Stop handing poses to ``device`` (another input is used)."""
        with self._lock:
            if self._device is device:
                self._device = None
                for ws in self._clients:
                    device.client_disconnected(ws)

    @property
    def device(self) -> WebXRHand | None:
        """The device the page's poses go to now, if any."""
        with self._lock:
            return self._device

    def _refuse_reason(self, reason: str) -> None:
        device = self.device
        if device is not None:
            device.refuse(reason)

    # ------------------------------------------------------------------ the loop side
    def on_frame(self, frame: FrameState) -> None:
        """Hand over a loop frame (any thread; returns at once): the pages get the newest."""
        self._frame_count += 1
        self._latest = (self._frame_count, frame, time.monotonic())
        loop, event = self._loop, self._frame_event
        if loop is not None and event is not None:
            with contextlib.suppress(RuntimeError):  # the server's loop has closed
                loop.call_soon_threadsafe(event.set)

    def set_workspace_map(self, workspace_map: calibration.WorkspaceMap) -> None:
        """The map the pages place the robot with (sent to every page again)."""
        self._workspace_map = workspace_map
        self._send_config()

    def _send_config(self) -> None:
        """Send every connected page the config again (from any thread)."""
        loop = self._loop
        if loop is not None:
            with contextlib.suppress(RuntimeError):
                loop.call_soon_threadsafe(self._send_config_to_all)

    def config_message(self) -> str:
        """What a page needs before frames: the workspace map, the URDF, the launch point, and
        which hand the device follows (``follow``: "left", "right" or null, either)."""
        model = self.scenario.model
        device = self.device
        return orjson.dumps(
            {
                "type": "config",
                "map": self._workspace_map.to_dict(),
                "urdf": f"urdf/{robot_model.urdf_path(model).name}",
                "joints": list(robot_model.CONFIG_JOINTS),
                "start": self.scenario.start,
                "ball_radius": self.scenario.ball_radius,
                "detection_radius": self.scenario.detection_radius,
                "hand": {
                    **HAND_MESH_URLS,
                    "color": scene.SKIN,
                    "far_color": scene.SKIN_FAR,
                    "opacity": scene.HAND_OPACITY,
                },
                "follow": device.hand if device is not None else None,
                "max_message_bytes": MAX_MESSAGE_BYTES,
            },
            option=orjson.OPT_SERIALIZE_NUMPY,
        ).decode()

    # ------------------------------------------------------------------ running
    @property
    def scheme(self) -> str:
        """``https`` with TLS, else ``http``."""
        return "https" if self.ssl_context is not None else "http"

    @property
    def url(self) -> str:
        """The page's address (with the token when there is one)."""
        shown = "127.0.0.1" if self.host in ("0.0.0.0", "::") else self.host
        if ":" in shown:
            shown = f"[{shown}]"
        base = f"{self.scheme}://{shown}:{self.port}/xr"
        if self.token is None:
            return base
        return f"{base}?token={urllib.parse.quote(self.token)}"

    def start(self) -> None:
        """Bind and serve on a thread (again after :meth:`stop`: pages reconnect); ``OSError``
        naming the port when it cannot bind."""
        if self._thread is not None:
            return
        self._ready.clear()  # a server started again waits for its own binding
        self._error = None
        self._thread = threading.Thread(target=self._run, name="vrcatch-xr", daemon=True)
        self._thread.start()
        self._ready.wait(30.0)
        if self._error is not None:
            self._thread.join(5.0)
            self._thread = None
            error = self._error
            raise OSError(f"the WebXR page cannot be served on {self.host}:{self.port}: {error}")

    def set_realtime(self, realtime: bool) -> str:
        """SCHED_FIFO (``control.APP_THREAD_PRIORITY``) or the normal policy for the server's
        thread, which moves the poses in and the frames out; what it got."""
        return control.thread_scheduling(self._thread, realtime, control.APP_THREAD_PRIORITY)

    def stop(self) -> None:
        """Close every connection and stop serving.  Safe to call twice."""
        loop, stop = self._loop, self._stop_event
        if loop is not None and stop is not None:
            with contextlib.suppress(RuntimeError):
                loop.call_soon_threadsafe(stop.set)
        if self._thread is not None:
            self._thread.join(10.0)
            self._thread = None

    def _run(self) -> None:
        loop = asyncio.new_event_loop()
        try:
            loop.run_until_complete(self._serve())
        except BaseException as exc:  # a bind failure: start() raises it
            self._error = exc
        finally:
            self._ready.set()
            self._loop = None
            loop.close()

    async def _serve(self) -> None:
        self._frame_event = asyncio.Event()
        self._stop_event = asyncio.Event()
        async with serve(
            self._session,
            self.host,
            self.requested_port,
            ssl=self.ssl_context,
            process_request=self._process_request,
            max_size=MAX_MESSAGE_BYTES,
            compression=None,
            logger=HANDSHAKE_LOG,
        ) as server:
            self.port = int(server.sockets[0].getsockname()[1])
            self._loop = asyncio.get_running_loop()
            self._ready.set()
            broadcaster = asyncio.create_task(self._broadcast())
            await self._stop_event.wait()
            broadcaster.cancel()
            server.close()

    # ------------------------------------------------------------------ HTTP and WebSocket
    def check_websocket(self, request: Request) -> str | None:
        """Why a WebSocket request is refused (missing/wrong token, a header given twice, a
        foreign origin, a host that is not loopback's while the server is on it), or None."""
        for header in ("Origin", "Host"):
            if len(request.headers.get_all(header)) > 1:
                return f"WebSocket request with more than one {header} header"
        reason = host_refusal(request.headers.get("Host"), self.host)
        if reason is not None:
            return f"WebSocket {reason}"
        if self.token is not None:
            values = urllib.parse.parse_qs(urllib.parse.urlsplit(request.path).query).get("token")
            given = values[0] if values else ""
            if not hmac.compare_digest(given.encode(), self.token.encode()):
                return "WebSocket without the right token (open the /xr URL serve printed)"
        origin = request.headers.get("Origin")
        host = request.headers.get("Host")
        if origin is None or host is None:
            return "WebSocket without an Origin (only the /xr page may connect)"
        if origin != f"{self.scheme}://{host}":
            return f"WebSocket from another origin ({origin[:80]}): only the /xr page may connect"
        return None

    def _process_request(self, connection: ServerConnection, request: Request) -> Response | None:
        path = request.path.partition("?")[0]
        if path == WS_PATH:
            reason = self.check_websocket(request)
            if reason is None:
                return None  # the WebSocket handshake goes on
            self.refused_connections += 1
            self._refuse_reason(reason)
            return _refuse(http.HTTPStatus.FORBIDDEN, reason)
        if request.headers.get("Upgrade", "").lower() == "websocket":
            return _refuse(http.HTTPStatus.NOT_FOUND, f"no WebSocket at {path[:80]}")
        for name, url in HAND_MESH_URLS.items():
            if path == f"/xr/{url}":
                return _response(http.HTTPStatus.OK, hand_mesh_stl(name == "closed"), "model/stl")
        file = static_file(request.path)
        if file is None:
            return _refuse(http.HTTPStatus.NOT_FOUND, "not found")
        body = file.read_bytes()
        content_type = CONTENT_TYPES.get(file.suffix.lower(), "application/octet-stream")
        return _response(http.HTTPStatus.OK, body, content_type)

    async def _session(self, ws: ServerConnection) -> None:
        """One page: config out, then its messages in until it closes."""
        with self._lock:
            self._clients.add(ws)
            if self._device is not None:
                self._device.client_connected(ws)
        try:
            await ws.send(self.config_message())
            latest = self._latest
            if latest is not None:
                self._send_frame(ws, latest, frame_message(latest[1], latest[0], latest[2]))
            async for data in ws:
                if _may_ask_the_loop(data):  # off the event loop: the other pages go on
                    reply = await asyncio.to_thread(self._handle, data, ws)
                else:
                    reply = self._handle(data, ws)
                if reply is not None:
                    await ws.send(reply)
        except websockets.ConnectionClosed as exc:
            codes = {close.code for close in (exc.rcvd, exc.sent) if close is not None}
            if 1009 in codes:  # "message too big": websockets closed it (max_size)
                self._refuse_reason(f"message over the {MAX_MESSAGE_BYTES} byte limit (closed)")
        finally:
            with self._lock:
                self._clients.discard(ws)
                if self._device is not None:
                    self._device.client_disconnected(ws)
            self._unacked.pop(ws, None)
            self._sent.pop(ws, None)
            self._config_owed.discard(ws)

    def _handle(self, data: str | bytes, ws: ServerConnection | None = None) -> str | None:
        """One client message: validated, then given to the device; the reply, if any."""
        device = self.device
        try:
            message = parse_client_message(data)
            if message.kind == "ping":
                return orjson.dumps({"type": "pong", "id": message.ping_id}).decode()
            if message.kind == "ack":
                if ws is not None:
                    self._acknowledged(ws, int(message.ping_id or 0))
                return None
            if device is None:
                raise ValueError("webxr is not the input now (choose it in the panel's Source)")
            if message.kind == "pose":
                assert message.pose is not None
                # ValueError (counted below): out of order, another hand, another page driving
                device.accept(message.pose, ws)
                return None
            if message.kind == "session":
                device.set_session(message.session_state, message.session_mode, ws)
                return None
            if message.kind == "throw":
                device.throw(ws)  # the app submits the throw through device.on_throw
                return None
            device.place(ws)  # "place": the app takes the new map through device.on_place
            return None
        except ValueError as exc:
            reason = str(exc)
        except Exception as exc:  # a bug here must not close the page's socket: say it
            _log.exception("handling a WebXR message failed")
            reason = f"the server failed on this message ({type(exc).__name__}: {exc})"
        if device is not None:
            device.refuse(reason)
        return orjson.dumps({"type": "error", "reason": reason}).decode()

    def _send_config_to_all(self) -> None:
        """The config to every page now; a page whose socket has not drained gets the newest
        config before its next frame, when it has (on the server's loop)."""
        message = self.config_message()
        with self._lock:
            clients = list(self._clients)
        for ws in clients:
            if not self._send_one(ws, message) and ws not in self._config_owed:
                self._config_owed.add(ws)
                self.configs_deferred += 1

    def _send_owed_config(self, ws: ServerConnection) -> None:
        if ws in self._config_owed and self._send_one(ws, self.config_message()):
            self._config_owed.discard(ws)

    def _send_one(self, ws: ServerConnection, message: str) -> bool:
        transport = ws.transport
        if transport is None or transport.is_closing():
            return False
        if transport.get_write_buffer_size() > SEND_BACKLOG_LIMIT:
            return False
        websockets.broadcast([ws], message)
        return True

    def _acknowledged(self, ws: ServerConnection, number: int) -> None:
        """The page says it has received frame ``number``: send it the newest if newer."""
        self.acks += 1
        pending = self._unacked.get(ws)
        if pending is None or number < pending[0]:
            return
        del self._unacked[ws]
        latest = self._latest
        if latest is not None and latest[0] > self._sent.get(ws, 0):
            self._send_frame(ws, latest, frame_message(latest[1], latest[0], latest[2]))

    def _send_frame(
        self, ws: ServerConnection, latest: tuple[int, FrameState, float], message: str
    ) -> None:
        """Frame ``latest`` to ``ws`` unless it has it, still owes an acknowledgement (flow
        control) or its socket has not drained; counted as sent, held or skipped."""
        self._send_owed_config(ws)  # whatever the frame: the config is not flow controlled
        if latest[0] <= self._sent.get(ws, 0):
            return  # this client has it already
        now = time.monotonic()
        pending = self._unacked.get(ws)
        if self.flow_control and pending is not None and now - pending[1] < self.ack_timeout:
            self.frames_held += 1
            return
        if not self._send_one(ws, message):
            self.frames_skipped += 1
            return
        self.frames_sent += 1
        self._sent[ws] = latest[0]
        self._unacked[ws] = (latest[0], now)

    async def _broadcast(self) -> None:
        assert self._frame_event is not None
        while True:
            await self._frame_event.wait()
            self._frame_event.clear()
            latest = self._latest
            with self._lock:
                clients = list(self._clients)
            if latest is None or not clients:
                continue
            message = frame_message(latest[1], latest[0], latest[2])
            for ws in clients:
                self._send_frame(ws, latest, message)
