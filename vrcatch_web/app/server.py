"""The browser app (viser scene, panel, control loop, recorder) that ``vrcatch-web serve`` runs.

:class:`CatchApp` wires the parts together along the one-way flow of ``docs/architecture.md``:
input device -> :class:`~vrcatch_web.control.ControlLoop` -> :class:`~vrcatch_web.app.scene.SceneView`
and :class:`~vrcatch_web.app.recording.SessionRecorder`.  The loop runs in a process of its own
(:class:`~vrcatch_web.loop_process.LoopProcess`), so its ticks never wait for this process's GIL;
the device, the scene, the panel and the recorder stay here.  The panel only reads the loop's
state and sends commands.  The server binds to 127.0.0.1 unless told otherwise and never opens a
public share tunnel.
"""

from __future__ import annotations

import contextlib
import errno
import gc
import hmac
import ipaddress
import logging
import re
import socket
import sys
import threading
import time
import urllib.parse
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import viser
from viser import _messages

from vrcatch_web import calibration, control, sessions, world
from vrcatch_web.app import gui_guard
from vrcatch_web.app.host_check import binds_loopback, host_refusal
from vrcatch_web.app.recording import SessionRecorder
from vrcatch_web.app.scene import SceneView
from vrcatch_web.app.xr_server import XRServer, one_line_handshake_failures
from vrcatch_web.defaults import DEFAULT_HOST, DEFAULT_PORT, MOUSE_TIME_SCALE
from vrcatch_web.inputs.base import InputDevice, open_input
from vrcatch_web.loop_process import SWITCH_INTERVAL, LoopProcess

_log = logging.getLogger(__name__)

#: the panel's width preset (viser: small 16 em, medium 20 em, large 24 em)
PANEL_WIDTH = "large"
#: inputs the panel offers whatever the command line said: they open no port, URL or file
PANEL_SAFE_INPUTS = ("mouse", "simulated")
#: websocket close code for a client without the right token (4000-4999: the application's)
TOKEN_REFUSED = 4003
#: websocket close code for a client that named another host than loopback's (DNS rebinding)
HOST_REFUSED = 4004


def local_serial_ports() -> list[str]:
    """The serial ports of this machine (pyserial's ``list_ports``), for the panel's Source."""
    from serial.tools import list_ports

    return sorted(port.device for port in list_ports.comports())


#: what a token may hold: URL-unreserved characters (RFC 3986), which no URL decoding changes;
#: ``secrets.token_urlsafe`` makes such tokens
TOKEN_PATTERN = re.compile(r"[A-Za-z0-9._~-]{1,200}")


def token_of(request_path: str) -> str | None:
    """The ``token`` query parameter of a request path (``/?token=...``), or None."""
    values = urllib.parse.parse_qs(urllib.parse.urlsplit(request_path).query).get("token")
    return values[0] if values else None


def is_loopback(host: str) -> bool:
    """True when ``host`` only accepts connections from this machine."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def check_host(host: str) -> None:
    """Refuse, at once, a ``host`` this machine cannot serve on: one that does not resolve, or
    an address that is not one of this machine's (``ValueError`` naming the host).  viser
    would otherwise retry 1,000 ports on it, silently."""
    try:
        infos = socket.getaddrinfo(host, None, type=socket.SOCK_STREAM)
    except (socket.gaierror, UnicodeError) as exc:
        reason = exc.strerror if isinstance(exc, socket.gaierror) else str(exc)
        raise ValueError(f"--host {host!r} cannot be resolved ({reason})") from exc
    family, _, _, _, address = infos[0]
    with socket.socket(family, socket.SOCK_STREAM) as probe:
        try:
            probe.bind((address[0], 0, *address[2:]))
        except OSError as exc:
            if exc.errno == errno.EADDRNOTAVAIL:
                raise ValueError(
                    f"--host {host!r} ({address[0]}) is not an address of this machine"
                ) from exc
            raise ValueError(f"--host {host!r}: cannot bind to it ({exc.strerror})") from exc


def open_device(
    spec: str,
    server: viser.ViserServer,
    scenario: world.Scenario = world.DEFAULT_SCENARIO,
    sessions_dir: Path = Path("sessions"),
    xr: XRServer | None = None,
) -> InputDevice:
    """Create the input device ``spec`` names: the mouse gets the server to draw its knob in,
    the simulated operator the scenario it plans its catches in, replay the app's sessions,
    webxr the app's XR server (``ValueError`` when the app runs none: ``serve --input webxr``)."""
    scheme = spec.partition(":")[0]
    kwargs: dict[str, Any] = {}
    if scheme == "mouse":
        kwargs["server"] = server
    elif scheme == "webxr":
        if xr is None:
            raise ValueError(
                "input 'webxr' needs the app's WebXR page: start it with serve --input webxr"
            )
        kwargs["hub"] = xr
    elif scheme == "simulated":
        kwargs["scenario"] = scenario
    elif scheme == "replay":
        kwargs["sessions_dir"] = sessions_dir
    return open_input(spec, **kwargs)


#: modules the loop process imports before it ticks: the Train tab's models unpickle there
LOOP_PRELOAD = ("vrcatch_web.learning",)

#: input schemes whose samples are in the tracker frame and go through the workspace map
TRACKER_FRAME_SCHEMES = frozenset({"patriot", "webxr"})


def _only_accepted_clients(server: viser.ViserServer, refused: set[int]) -> None:
    """Drop every message of a connection in ``refused`` before any handler of viser's sees it.

    A refused connection is closed in a connect callback, but viser starts reading it
    anyway, and hands on the frames that came before the close: a page's first messages,
    sent as its socket opens (a forged panel update, a share-tunnel request), were handled
    for a connection that had been refused (internal to viser 1.1, as the request read in
    :meth:`CatchApp._check_client`)."""
    interface = server._websock_server
    handle = interface._handle_incoming_message

    async def from_accepted(client_id: int, message: Any) -> None:
        if client_id in refused:
            return
        await handle(client_id, message)

    interface._handle_incoming_message = from_accepted  # type: ignore[method-assign]


def _reports_in_tracker_frame(device: InputDevice) -> bool:
    """True for devices whose samples need the workspace map (the PATRIOT, a WebXR headset)."""
    return device.spec.partition(":")[0] in TRACKER_FRAME_SCHEMES


class CatchApp:
    """The running app: viser server, scene, panel, control loop and recorder."""

    def __init__(
        self,
        *,
        host: str = DEFAULT_HOST,
        port: int = DEFAULT_PORT,
        input_spec: str = "mouse",
        session: str | None = None,
        scenario: world.Scenario = world.DEFAULT_SCENARIO,
        sessions_dir: Path = Path("sessions"),
        models_dir: Path = Path("models"),
        results_dir: Path = Path("results"),
        time_scale: float | None = None,
        seed: int | None = None,
        realtime: bool = True,
        loop_device: Callable[[], InputDevice] | None = None,
        catch_with: str = "gripper",
        token: str | None = None,
        xr_port: int | None = None,
        ssl_context: Any | None = None,
    ) -> None:
        """``realtime``: ask for SCHED_FIFO for the control loop process (when the OS allows).
        ``loop_device``: a picklable callable building a device inside the loop process, read
        there instead of ``input_spec``'s device (benchmarks).  ``catch_with``: what the
        detection sphere follows, ``"gripper"`` or ``"hand"`` (:class:`control.SetCatchWith`).
        ``token``: a browser must bring it (in :attr:`url`) or it gets nothing, not even the
        scene (:meth:`_check_client`).  ``xr_port``: the WebXR page's port when ``input_spec``
        is ``webxr`` (default: viser's + 1; 0 a free one); ``ssl_context`` serves it over TLS
        (``serve --tls``; viser itself has no TLS)."""
        control.SetCatchWith(catch_with)  # validates before a port is bound
        if scenario.physics == "mujoco" and catch_with != "gripper":
            raise ValueError(
                f"catch_with {catch_with!r} is the paper model's rule; with physics 'mujoco' "
                "the fingers catch"
            )
        if token is not None and not TOKEN_PATTERN.fullmatch(token):
            raise ValueError(
                "token must be 1-200 letters, digits and . _ ~ - (it travels in URLs, where "
                f"other characters are decoded once more than they are encoded): {token!r}"
            )
        self.token = token
        #: websocket connections refused for a missing or wrong token
        self.token_refusals = 0
        #: websocket connections refused for their Host (``host_check``: on loopback only)
        self.host_refusals = 0
        #: the input of the command line: the panel offers it (and only safe others)
        self.startup_input = input_spec
        #: what the detection sphere follows now (the panel's Catch with)
        self.catch_with = catch_with
        self.scenario = scenario
        self.realtime = realtime
        #: how the threads of :meth:`set_app_threads_realtime` are scheduled
        self.app_threads_scheduling = "normal"
        self._loop_device = loop_device
        self.sessions_dir = Path(sessions_dir)
        self.models_dir = Path(models_dir)
        self.results_dir = Path(results_dir)
        check_host(host)
        #: the port asked for; ``server.get_port()`` differs when it was taken (viser moved on)
        self.requested_port = int(port)
        # viser's WebSocket server logs through websockets' default logger: a client that
        # drops before its request is one line there too, not a traceback
        one_line_handshake_failures(logging.getLogger("websockets.server"), "panel server")
        self.server = viser.ViserServer(host=host, port=port, label="vrcatch-web", verbose=False)
        self._checks_host = binds_loopback(host)
        #: the connections :meth:`_check_client` refused: what they sent reaches no handler
        self._refused_clients: set[int] = set()
        if token is not None or self._checks_host:
            self.server._websock_server.on_client_connect(self._check_client)
        _only_accepted_clients(self.server, self._refused_clients)
        gui_guard.guard_gui_updates(self.server)  # a client's values within what the panel offers
        # viser answers any client's share-tunnel request (hiding the button does not remove
        # the handler): a public tunnel to the app, which nothing here may open
        for message in (_messages.ShareUrlRequest, _messages.ShareUrlDisconnect):
            self.server._websock_server.unregister_handler(message)
        self.loop: LoopProcess | None = None
        #: the WebXR page's server (``serve --input webxr``), else None
        self.xr: XRServer | None = None
        try:
            if input_spec.partition(":")[0] == "webxr":
                self.xr = XRServer(
                    host=host,
                    port=self.server.get_port() + 1 if xr_port is None else xr_port,
                    scenario=scenario,
                    token=token,
                    ssl_context=ssl_context,
                )
                self.xr.start()
            self._build(input_spec, session, time_scale, seed)
        except BaseException:
            if self.loop is not None:
                self.loop.stop()
            if self.xr is not None:
                self.xr.stop()
            self.server.stop()  # a refused argument must not leave the port bound
            raise

    def _build(
        self, input_spec: str, session: str | None, time_scale: float | None, seed: int | None
    ) -> None:
        scenario = self.scenario
        # "large" (24 em, 384 px): the charts and tables of the Experiments and Studies tabs
        # are drawn for that width (experiments_tab.CHART_SIZE, studies_tab.PANEL_FIGURE_SIZE)
        self.server.gui.configure_theme(control_width=PANEL_WIDTH, show_share_button=False)
        self.scene = SceneView(self.server, scenario)
        self.device = open_device(input_spec, self.server, scenario, self.sessions_dir, self.xr)
        self.device.connect()
        self._bind_device(self.device)
        if time_scale is None:
            time_scale = MOUSE_TIME_SCALE if input_spec == "mouse" else 1.0
        #: the flight time scale the app last gave the loop (the panel's Time scale)
        self.time_scale = float(time_scale)
        self.workspace_map = self.default_workspace_map()
        if self.xr is not None:
            self.xr.set_workspace_map(self.workspace_map)
        self.recorder = SessionRecorder(self.sessions_dir, self._session_meta)
        self.model: Any | None = None
        self.loop = LoopProcess(
            scenario,
            self.device,
            workspace_map=self.workspace_map,
            recorder=self.recorder,
            rng=np.random.default_rng(seed),
            time_scale=time_scale,
            catch_with=self.catch_with,
            on_frame=self._on_frame,
            on_throw_end=self.scene.on_throw_end,
            child_device=self._loop_device,
            preload=LOOP_PRELOAD,
            restart=True,  # a dead loop process comes back (the throw in flight is lost)
        )
        if session is not None:
            self.recorder.open_or_create(session)
            self.show_session_markers()
        from vrcatch_web.app.panel import Panel  # the panel needs the app's parts

        self.panel = Panel(self)
        self._stopped = threading.Event()

    # ------------------------------------------------------------------ wiring
    def _bind_device(self, device: InputDevice) -> None:
        """The mouse's drags on the hand's meshes; a headset's placement and throw buttons."""
        bind = getattr(device, "bind_drag", None)
        if callable(bind):
            for node in self.scene.hand_nodes:
                bind(node)
        on_place = getattr(device, "on_place", None)
        if callable(on_place):
            on_place(self.set_calibration)
        on_throw = getattr(device, "on_throw", None)
        if callable(on_throw):
            on_throw(self.throw_from_input)

    def throw_from_input(self) -> None:
        """One ball, as the panel's *Throw* (ignored while a ball is in flight), asked for by
        the input itself (a headset's B/Y button); ``ValueError`` when the loop is down."""
        try:
            self.loop.submit(control.ThrowCommand())
        except RuntimeError as exc:
            raise ValueError(f"throw not sent: {exc}") from None

    def _on_frame(self, frame: control.FrameState) -> None:
        """A loop frame to the scene and, when there is one, the WebXR page."""
        self.scene.on_frame(frame)
        if self.xr is not None:
            self.xr.on_frame(frame)

    def _session_meta(self) -> dict[str, Any]:
        """The meta of a session created now: the app's settings (the first throw's own
        input, time scale and catch mode replace them, ``sessions.SessionWriter``)."""
        return {
            "scenario": self.scenario.to_dict(),
            "input": self.device.spec,
            "simulated": sessions.input_is_simulated(self.device.spec),
            "catch_with": self.catch_with,
            # the map only applies to devices that report in the tracker frame
            "calibration": (
                self.workspace_map.to_dict()
                if self.workspace_map is not None and _reports_in_tracker_frame(self.device)
                else None
            ),
            "time_scale": self.time_scale,
        }

    def show_session_markers(self) -> None:
        """Markers for the throws already in the current session (after New / Open)."""
        self.scene.clear_markers()
        for record in self.recorder.loaded_throws:
            self.scene.on_throw_end(record)

    async def _check_client(self, connection: Any) -> None:
        """Close a new websocket connection, before viser sends it anything (the scene and the
        panel go out only after the connect callbacks), that names another host than an
        address or localhost while the server is on loopback (``host_check``: a web page
        reaching it by DNS rebinding), or that does not carry :attr:`token`.

        viser's client drops the page's query string when it opens its websocket, but it takes
        the websocket's address from a ``websocket=`` parameter, so :attr:`url` carries the
        token there.  The request is read from viser's live connection (internal to viser
        1.1; when it cannot be read, the connection is refused)."""
        live = getattr(self.server._websock_server, "_live_connections", {})
        ws = live.get(connection.client_id)
        request = getattr(ws, "request", None)
        if self._checks_host:
            try:
                host = request.headers.get("Host") if request is not None else None
            except LookupError:  # the header given twice (websockets' MultipleValuesError)
                host = None
            reason = host_refusal(host, self.server.get_host())
            if reason is not None or ws is None:
                self._refused_clients.add(connection.client_id)
                self.host_refusals += 1
                _log.warning("panel connection refused: %s", reason or "request not readable")
                if ws is not None:
                    await ws.close(HOST_REFUSED, "vrcatch-web: open the URL serve printed")
                return
        if self.token is None:
            return
        path = getattr(request, "path", "")
        given = token_of(path) or ""
        if ws is not None and hmac.compare_digest(given.encode(), str(self.token).encode()):
            return
        self._refused_clients.add(connection.client_id)
        self.token_refusals += 1
        if ws is not None:
            await ws.close(TOKEN_REFUSED, "vrcatch-web: open the URL serve printed (its token)")

    @property
    def url(self) -> str:
        """The address to open in a browser (with the token when there is one)."""
        host = self.server.get_host()
        shown = "127.0.0.1" if host in ("0.0.0.0", "::") else host
        if ":" in shown:
            shown = f"[{shown}]"
        base = f"http://{shown}:{self.server.get_port()}/"
        if self.token is None:
            return base.rstrip("/")
        ws = f"ws://{shown}:{self.server.get_port()}/?token={urllib.parse.quote(self.token)}"
        return f"{base}?websocket={ws}"

    def panel_inputs(self) -> tuple[str, ...]:
        """The sources the panel offers: the command line's, :data:`PANEL_SAFE_INPUTS`, and a
        PATRIOT on each serial port this machine lists.  Nothing a browser types."""
        ports = (f"patriot:{port}" for port in local_serial_ports())
        return tuple(dict.fromkeys([self.startup_input, *PANEL_SAFE_INPUTS, *ports]))

    def switch_panel_input(self, spec: str) -> InputDevice:
        """:meth:`switch_input` for a source chosen in the panel: only one it offers
        (``ValueError`` otherwise; URLs and other devices come from the command line)."""
        offered = self.panel_inputs()
        if spec not in offered:
            raise ValueError(
                f"{spec!r} is not an input the panel offers ({', '.join(offered)}); other "
                "inputs (URLs, other devices) only from the command line: serve --input SPEC"
            )
        return self.switch_input(spec)

    def switch_input(self, spec: str) -> InputDevice:
        """Connect the device ``spec`` names and make the loop read it (old one disconnected)."""
        device = open_device(spec, self.server, self.scenario, self.sessions_dir, self.xr)
        device.connect()
        self._bind_device(device)
        old, self.device = self.device, device
        self.loop.submit(control.SetDevice(device))  # returns once the old one is not read
        old.disconnect()
        return device

    def set_time_scale(self, value: float) -> None:
        """Flight speed factor from the next throw on (``ValueError`` outside the range)."""
        self.loop.submit(control.SetTimeScale(value))
        self.time_scale = float(value)

    def set_catch_with(self, value: str) -> None:
        """What the detection sphere follows from the next throw on: "gripper" or "hand" (with
        physics "mujoco" the fingers catch: the loop keeps "gripper" and says so)."""
        self.loop.submit(control.SetCatchWith(value))
        if self.scenario.physics == "paper":
            self.catch_with = value

    def new_session(self, name: str) -> sessions.SessionWriter:
        """Record into a new session ``name``; the panel's counters start again from zero."""
        return self._switch_session(self.recorder.new, name)

    def open_session(self, name: str) -> sessions.SessionWriter:
        """Continue the session ``name``; the panel's counters count from now on."""
        return self._switch_session(self.recorder.open, name)

    def _switch_session(
        self, switch: Callable[[str], sessions.SessionWriter], name: str
    ) -> sessions.SessionWriter:
        with self.loop.records_paused():  # every throw is counted where it is written
            writer = switch(name)
            # a loop that is down has no counters to reset (the panel says why it is down);
            # the session is switched all the same
            with contextlib.suppress(RuntimeError):
                self.loop.submit(control.ResetCounters())
        return writer

    def set_calibration(self, workspace_map: calibration.WorkspaceMap) -> None:
        """Use a new tracker -> robot map (from the Calibrate tab, or a headset's placement);
        ``ValueError``, and nothing changed, when the control loop is down."""
        try:
            self.loop.submit(control.SetWorkspaceMap(workspace_map))
        except RuntimeError as exc:
            raise ValueError(f"map not applied: {exc}") from None
        self.workspace_map = workspace_map
        if self.xr is not None:
            self.xr.set_workspace_map(workspace_map)

    def default_workspace_map(self) -> calibration.WorkspaceMap:
        """The map before calibration: the input's own (a headset's: true scale) or the
        PATRIOT's default."""
        own_map = getattr(self.device, "default_workspace_map", None)
        return own_map() if callable(own_map) else calibration.default_workspace_map()

    def place_robot(self) -> calibration.WorkspaceMap:
        """ "Put the robot in front of me" from the headset's newest pose, applied (through the
        device's ``on_place``); ``ValueError`` when the input is not a headset or has no pose."""
        place = getattr(self.device, "place", None)
        if not callable(place):
            raise ValueError(
                f"`{self.device.spec}` cannot place the robot: that needs a headset "
                "(serve --input webxr)"
            )
        return place()

    def set_model(self, model: Any) -> None:
        """Remember the model the Train tab loaded (the panel can let it drive the robot)."""
        self.model = model
        self.panel.model_loaded(model)

    # ------------------------------------------------------------------ running
    def start(self) -> None:
        """Start the scene thread, the control loop and the panel refresher.

        Also shortens the interpreter's thread switch interval (5 ms by default) to
        :data:`~vrcatch_web.loop_process.SWITCH_INTERVAL`, so the receiver and pump threads
        wait less for the GIL while the scene and server threads run Python code, and freezes
        the objects built so far out of the cyclic garbage collector, so its full collections
        (which pause every thread) stay short.  The loop process asks for real-time scheduling
        (``realtime``): with a browser rendering WebGL on the same cores, waiting for a core is
        what made ticks late (docs/performance.md).  This process's threads on the path from the
        hand to the WebXR page stay at the normal policy (:meth:`set_app_threads_realtime` is
        the latency benchmark's comparison: it did not help on a loaded machine, docs/webxr.md).
        """
        sys.setswitchinterval(SWITCH_INTERVAL)
        gc.collect()
        gc.freeze()  # the app's long-lived objects: out of the collector's way (shorter pauses)
        self.scene.start()
        self.loop.start(realtime=self.realtime)
        self.panel.start()

    def set_app_threads_realtime(self, realtime: bool) -> str:
        """SCHED_FIFO (``control.APP_THREAD_PRIORITY``) or the normal policy for the device
        pump, the loop's receiver and the WebXR page's server thread; what they got (also in
        ``app_threads_scheduling``)."""
        got = self.loop.set_app_threads_realtime(realtime)
        if self.xr is not None:
            self.xr.set_realtime(realtime)
        self.app_threads_scheduling = got
        return got

    def stop(self) -> None:
        """Stop everything and release the session and the device."""
        if self._stopped.is_set():
            return
        self._stopped.set()
        self.panel.stop()
        if self.loop is not None:
            self.loop.stop()
        self.scene.stop()
        self.recorder.close()
        self.device.disconnect()
        if self.xr is not None:
            self.xr.stop()
        self.server.stop()

    def wait(self) -> None:
        """Block until Ctrl-C."""
        try:
            while not self._stopped.is_set():
                time.sleep(0.5)
        except KeyboardInterrupt:
            pass
