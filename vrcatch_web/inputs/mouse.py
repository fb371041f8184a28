"""The mouse as an input device: the operator drags the virtual hand in the 3D view.

Scheme ``mouse`` (``open_input("mouse", server=viser_server)``).  The device works in the robot
frame (no calibration).  Its state is a hand position and a grip flag, changed by:

* dragging the hand's grab knob (or any node passed to :meth:`MouseHand.bind_drag`) with the
  left mouse button: the hand moves in the camera-aligned plane through the grab point;
  holding **Shift** while dragging (or choosing "horizontal" in the panel) moves it in the
  horizontal plane instead, so depth can be reached;
* dragging with the **right** mouse button: the same motion with the grip closed for as long as
  the button is held;
* the panel's "Hold to grip" button (closed while pressed), and the **G** key (toggles).

Everything a browser sends is validated: non-finite coordinates are ignored and the hand is kept
inside :data:`HAND_BOUNDS`.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable
from typing import Any, Literal

import numpy as np

from vrcatch_web.inputs.base import HandSample, InputStatus, SampleSignal, register_input

DragPlane = Literal["view", "horizontal"]

#: where the mouse may put the hand (robot frame, metres): [[xmin, xmax], [ymin, ymax], [zmin, zmax]]
HAND_BOUNDS = np.array([[-2.0, 2.0], [-2.0, 2.0], [0.0, 2.5]])
#: the hand's initial position: in front of the robot, inside the workspace
DEFAULT_START = np.array([0.55, 0.0, 0.75])
#: the grab knob's radius (m): about 20 px at the default camera on a 800 px high view, a
#: target as easy to hit as a panel button (the hand's own meshes are draggable too)
KNOB_RADIUS = 0.11
#: the "hold to grip" button repeats at this rate while pressed; the grip opens when it stops
HOLD_HZ = 20.0
#: a hold older than this many repeat periods counts as released (a lost release event)
HOLD_TIMEOUT_PERIODS = 3.0


class MouseHand:
    """Hand pose and grip driven from the browser (see the module docstring).

    Thread-safe: viser callbacks (its thread pool) write, the control loop reads.
    """

    def __init__(
        self,
        spec: str = "mouse",
        *,
        server: Any | None = None,
        start: np.ndarray | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.spec = spec
        self._server = server
        self._clock = clock
        self._lock = threading.Lock()
        self._position = np.array(DEFAULT_START if start is None else start, dtype=float)
        self._toggled = False  # G key / set_grip
        self._drag_grip = False  # right-button drag in progress
        self._hold_until = -np.inf  # "hold to grip" button pressed until this time
        self._stamp = clock()
        self._updates: deque[float] = deque(maxlen=64)
        self._connected = False
        self.drag_plane: DragPlane = "view"
        self._grab_offset = np.zeros(3)
        self._handle: Any | None = None
        self._command: Any | None = None
        self._drags_ended = 0
        #: raised on every move and grip change (the app's device pump wakes at once)
        self.sample_signal = SampleSignal()

    # ------------------------------------------------------------------ InputDevice
    def connect(self) -> None:
        """Put the grab knob in the scene (when a viser server was given)."""
        if self._connected:
            return
        if self._server is not None:
            self._handle = self._server.scene.add_icosphere(
                "/mouse/grab",
                radius=KNOB_RADIUS,
                color=(120, 180, 255),
                opacity=0.3,
                position=tuple(self._position),
            )
            self.bind_drag(self._handle)
            self._command = self._server.gui.add_command(
                "Toggle grip", description="Close or open the hand", hotkey="G"
            )
            self._command.on_trigger(lambda _event: self.toggle_grip())
        self._connected = True

    def read(self) -> HandSample | None:
        """The current hand position and grip (never ``None``: the hand rests where it was left)."""
        with self._lock:
            return HandSample(
                position=self._position.copy(),
                grip_closed=self._grip_locked(),
                timestamp=self._stamp,
                frame="robot",
            )

    def disconnect(self) -> None:
        """Remove the grab knob and the key binding.  Safe to call twice."""
        if self._handle is not None:
            self._handle.remove()
            self._handle = None
        if self._command is not None:
            self._command.remove()
            self._command = None
        self._connected = False

    def status(self) -> InputStatus:
        """Connected state, drag update rate over the last updates, time since the last one;
        ``extra["waiting_for_drag"]`` when no drag moved the hand in the last 2 s (idle is the
        mouse's normal state, not a lost connection)."""
        now = self._clock()
        with self._lock:
            stamps = [t for t in self._updates if now - t < 2.0]
            rate = (len(stamps) - 1) / (stamps[-1] - stamps[0]) if len(stamps) > 2 else 0.0
            return InputStatus(
                connected=self._connected,
                rate_hz=float(rate),
                last_sample_age=float(now - self._stamp),
                message="drag the hand; Shift+drag: horizontal plane; right-drag or G: grip",
                extra={
                    "drag_plane": self.drag_plane,
                    "grip_closed": self._grip_locked(),
                    "waiting_for_drag": len(stamps) == 0,
                },
            )

    # ------------------------------------------------------------------ state changes
    def set_position(self, position: np.ndarray) -> bool:
        """Move the hand (clamped to :data:`HAND_BOUNDS`).  False (ignored) if not finite."""
        p = np.asarray(position, dtype=float).reshape(-1)
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            return False
        p = np.clip(p, HAND_BOUNDS[:, 0], HAND_BOUNDS[:, 1])
        now = self._clock()
        with self._lock:
            self._position = p
            self._stamp = now
            self._updates.append(now)
        self.sample_signal.notify()
        if self._handle is not None:
            self._handle.position = tuple(p)
        return True

    def set_grip(self, closed: bool) -> None:
        """Set the toggled grip state (what the G key flips)."""
        with self._lock:
            self._toggled = bool(closed)
            self._stamp = self._clock()
        self.sample_signal.notify()

    def toggle_grip(self) -> None:
        """Flip the grip (the G key)."""
        with self._lock:
            self._toggled = not self._toggled
            self._stamp = self._clock()
        self.sample_signal.notify()

    def hold_grip(self) -> None:
        """Called repeatedly while the panel's hold button is pressed."""
        with self._lock:
            self._hold_until = self._clock() + HOLD_TIMEOUT_PERIODS / HOLD_HZ
            self._stamp = self._clock()
        self.sample_signal.notify()

    def release_hold(self) -> None:
        """The panel's hold button was released."""
        with self._lock:
            self._hold_until = -np.inf
            self._stamp = self._clock()
        self.sample_signal.notify()

    def _grip_locked(self) -> bool:
        return self._toggled or self._drag_grip or self._clock() < self._hold_until

    @property
    def drags_ended(self) -> int:
        """Drags finished so far (counted once the hand is where the drag's end left it)."""
        with self._lock:
            return self._drags_ended

    # ------------------------------------------------------------------ browser bindings
    def bind_drag(self, node: Any) -> None:
        """Let ``node`` (a viser mesh handle) move the hand when dragged."""

        def on_drag(event: Any) -> None:
            self._on_drag(event, plane=self.drag_plane)

        def on_shift_drag(event: Any) -> None:
            other: DragPlane = "horizontal" if self.drag_plane == "view" else "view"
            self._on_drag(event, plane=other)

        def on_right_drag(event: Any) -> None:
            with self._lock:
                self._drag_grip = event.phase != "end"
                self._stamp = self._clock()
            self.sample_signal.notify()
            self._on_drag(event, plane=self.drag_plane)

        node.on_drag("left")(on_drag)
        node.on_drag("left", modifier="shift")(on_shift_drag)
        node.on_drag("right")(on_right_drag)

    def _on_drag(self, event: Any, plane: DragPlane) -> None:
        try:
            self._drag(event, plane)
        finally:
            if event.phase == "end":
                with self._lock:
                    self._drags_ended += 1

    def _drag(self, event: Any, plane: DragPlane) -> None:
        grab = np.asarray(event.start_position, dtype=float)
        pointer = np.asarray(event.end_position, dtype=float)
        if not (np.all(np.isfinite(grab)) and np.all(np.isfinite(pointer))):
            return
        if event.phase == "start":
            with self._lock:
                self._grab_offset = self._position - grab
            return
        if plane == "horizontal":
            camera = np.asarray(event.client.camera.position, dtype=float)
            hit = ray_plane_z(camera, pointer - camera, float(grab[2]))
            if hit is None:
                return
            pointer = hit
        self.set_position(pointer + self._grab_offset)

    def build_controls(self, gui: Any) -> None:
        """Add the mouse's own panel controls (hold-to-grip button, drag plane) to ``gui``."""
        hold = gui.add_button("Hold to grip", icon="hand-grab", hint="Closed while pressed")
        hold.on_hold(lambda _event: self.hold_grip(), callback_hz=HOLD_HZ)
        hold.on_click(lambda _event: self.release_hold())
        plane = gui.add_dropdown(
            "Drag plane",
            ("view", "horizontal"),
            initial_value=self.drag_plane,
            hint="Plane the hand moves in while dragging; Shift+drag uses the other one",
        )

        @plane.on_update
        def _(_event: Any) -> None:
            if plane.value in ("view", "horizontal"):
                self.drag_plane = plane.value

        reset = gui.add_button("Hand to start", hint="Put the hand back in front of the robot")
        reset.on_click(lambda _event: self.set_position(DEFAULT_START))


def ray_plane_z(origin: np.ndarray, direction: np.ndarray, z: float) -> np.ndarray | None:
    """Where the ray ``origin + s * direction`` (s > 0) meets the plane at height ``z``, or None."""
    dz = float(direction[2])
    if abs(dz) < 1e-9:
        return None
    s = (z - float(origin[2])) / dz
    if s <= 0.0 or not np.isfinite(s):
        return None
    return origin + s * direction


def _factory(spec: str, rest: str, **kwargs: Any) -> MouseHand:
    if rest:
        raise ValueError(f"input {spec!r}: the mouse takes no options (use plain 'mouse')")
    allowed = {"server", "start", "clock"}
    return MouseHand(spec, **{k: v for k, v in kwargs.items() if k in allowed})


register_input("mouse", _factory)
