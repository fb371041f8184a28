"""The "Calibrate" panel tab: a guided procedure that correlates the tracker's and the robot's
workspaces (paper, section 2.3).

The tab marks a few target points in the robot's workspace in the 3D scene
(:data:`~vrcatch_web.calibration.CALIBRATION_TARGETS`).  The operator holds the hand where the
highlighted target should be and closes the hand (the glove button; "Capture" in the panel does
the same); the tracker position, averaged over the last quarter second, is recorded.  After the
last target the similarity transform is solved, the residual per target is shown, and the map is
handed to the app (``on_calibrated``).  Maps are saved to and loaded from
``calibrations/NAME.json``.

:class:`CalibrationProcedure` is the state of the procedure without any UI (tested directly);
:func:`build_calibration_tab` wires it to viser.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable
from pathlib import Path

import numpy as np
import viser

from vrcatch_web.calibration import (
    CALIBRATION_TARGETS,
    CalibrationResult,
    WorkspaceMap,
    default_workspace_map,
    solve_calibration,
)
from vrcatch_web.inputs.base import HandSample
from vrcatch_web.sessions import validate_session_name

__all__ = ["CalibrationProcedure", "CalibrationTab", "build_calibration_tab"]

#: positions averaged for one capture, seconds
CAPTURE_WINDOW = 0.25
#: the target to capture next: larger than the catch markers and in a colour none of them has
CURRENT_COLOR = (230, 0, 200)
CURRENT_RADIUS = 0.07


class CalibrationProcedure:
    """Targets, the tracker points captured for them so far, and the solve."""

    def __init__(self, targets: np.ndarray = CALIBRATION_TARGETS) -> None:
        targets = np.asarray(targets, dtype=float)
        if targets.ndim != 2 or targets.shape[1] != 3 or len(targets) < 3:
            raise ValueError(f"targets must be (N >= 3, 3), got {targets.shape}")
        self.targets = targets
        self.captured: list[np.ndarray] = []
        self.result: CalibrationResult | None = None

    @property
    def index(self) -> int:
        """The target to capture next (== len(targets) when all are captured)."""
        return len(self.captured)

    @property
    def done(self) -> bool:
        return self.index >= len(self.targets)

    def reset(self) -> None:
        self.captured.clear()
        self.result = None

    def capture(self, tracker_point: np.ndarray) -> CalibrationResult | None:
        """Record the tracker point for the current target; solve after the last one."""
        point = np.asarray(tracker_point, dtype=float)
        if point.shape != (3,) or not np.all(np.isfinite(point)):
            raise ValueError(f"tracker point must be 3 finite numbers, got {tracker_point!r}")
        if self.done:
            raise ValueError("all targets are captured; start again to recalibrate")
        self.captured.append(point)
        if self.done:
            self.result = solve_calibration(np.array(self.captured), self.targets)
            return self.result
        return None

    def undo(self) -> None:
        """Forget the last capture."""
        if self.captured:
            self.captured.pop()
            self.result = None


class CalibrationTab:
    """The tab's widgets and scene markers, bound to a :class:`CalibrationProcedure`."""

    def __init__(
        self,
        server: viser.ViserServer,
        *,
        get_tracker_sample: Callable[[], HandSample | None],
        on_calibrated: Callable[[WorkspaceMap], None],
        calibration_dir: Path = Path("calibrations"),
        targets: np.ndarray = CALIBRATION_TARGETS,
        get_input_spec: Callable[[], str] | None = None,
        place: Callable[[], WorkspaceMap] | None = None,
        get_default_map: Callable[[], WorkspaceMap] = default_workspace_map,
    ) -> None:
        """``place``: "put the robot in front of me" (a headset's one-button placement; it
        applies the map itself, ``ValueError`` saying why it cannot).  ``get_default_map``: the
        map "Use default map" applies (the input's own default)."""
        self.server = server
        self.place_robot = place
        self.get_default_map = get_default_map
        self.get_input_spec = get_input_spec
        self.get_tracker_sample = get_tracker_sample
        self.on_calibrated = on_calibrated
        self.calibration_dir = Path(calibration_dir)
        self.procedure = CalibrationProcedure(targets)
        self.active = False
        self._recent: deque[tuple[float, np.ndarray]] = deque(maxlen=200)
        self._last_grip: bool | None = None
        self._lock = threading.Lock()
        gui = server.gui
        gui.add_markdown(
            "Needs a tracker input (`patriot:PORT`, `webxr`).  Hold the hand at the **large magenta** "
            "target and close the hand (glove button) or press *Capture*.  The map is solved "
            "after the last target; *Cancel* keeps the map in use."
        )
        self.status = gui.add_markdown("Not calibrating (the default map is in use).")
        self.start_button = gui.add_button("Start calibration", icon="target")
        self.capture_button = gui.add_button("Capture", disabled=True)
        self.undo_button = gui.add_button("Undo last", disabled=True)
        self.cancel_button = gui.add_button("Cancel", color="gray", disabled=True)
        self.residuals = gui.add_markdown("")
        self.name = gui.add_text("Name", initial_value="default")
        self.save_button = gui.add_button("Save map")
        self.load_button = gui.add_button("Load map")
        self.default_button = gui.add_button("Use default map")
        self.place_button = gui.add_button(
            "Put the robot in front of me",
            hint="A headset (webxr): the hand where the gripper waits, the robot facing your way",
        )
        self.place_button.on_click(lambda _e: self.place())
        self.start_button.on_click(lambda _e: self.start())
        self.capture_button.on_click(lambda _e: self.capture())
        self.undo_button.on_click(lambda _e: self.undo())
        self.cancel_button.on_click(lambda _e: self.cancel())
        self.save_button.on_click(lambda _e: self.save())
        self.load_button.on_click(lambda _e: self.load())
        self.default_button.on_click(lambda _e: self.apply(self.get_default_map(), "default"))
        self.current_map: WorkspaceMap | None = None
        self._markers = [
            server.scene.add_icosphere(
                f"/calibration/target_{i}",
                radius=0.03,
                color=(120, 120, 120),
                position=tuple(p),
                visible=False,
                cast_shadow=False,
            )
            for i, p in enumerate(self.procedure.targets)
        ]
        self._current = server.scene.add_icosphere(
            "/calibration/current",
            radius=CURRENT_RADIUS,
            color=CURRENT_COLOR,
            opacity=0.6,
            visible=False,
            cast_shadow=False,
        )
        self._current_label = server.scene.add_label(
            "/calibration/current/label", "target", position=(0.0, 0.0, CURRENT_RADIUS + 0.05)
        )
        self._closed = threading.Event()
        self._poller = threading.Thread(target=self._poll, name="calibration-poll", daemon=True)
        self._poller.start()

    def stop(self) -> None:
        """End the poller thread (the app stops it with the panel)."""
        self._closed.set()
        self._poller.join(2.0)

    # -- procedure ---------------------------------------------------------------------------
    def refusal(self) -> str | None:
        """Why the procedure cannot start with the current input (None: it can).  Only a
        tracker's samples need a map: the mouse, the simulated operator and replays move in the
        robot's frame already."""
        sample = self.get_tracker_sample()
        spec = self.get_input_spec() if self.get_input_spec is not None else "this input"
        if sample is None:
            return f"no sample from `{spec}` yet: connect the tracker (`patriot:PORT`) first"
        if sample.frame != "tracker":
            return (
                f"`{spec}` moves in the robot's frame, there is nothing to calibrate: switch "
                "to the tracker (`patriot:PORT`) in the Demonstrate tab"
            )
        return None

    def start(self) -> bool:
        """Start (or restart) the procedure; False, with the reason shown, if the input is not
        a tracker."""
        reason = self.refusal()
        if reason is not None:
            self.status.content = f"**Cannot calibrate**: {reason}."
            return False
        with self._lock:
            self.procedure.reset()
            self.active = True
            self._last_grip = None
        self.capture_button.disabled = False
        self.cancel_button.disabled = False
        self._refresh()
        return True

    def cancel(self) -> None:
        """Stop the procedure; the map in use stays."""
        with self._lock:
            self.procedure.reset()
            self.active = False
        self.capture_button.disabled = True
        self.cancel_button.disabled = True
        self._refresh()
        self.status.content = "Calibration cancelled: the map in use is unchanged."

    def capture(self) -> None:
        """Capture the current target from the recent tracker samples."""
        with self._lock:
            if not self.active:
                return
            now = time.monotonic()
            points = [p for t, p in self._recent if now - t <= CAPTURE_WINDOW]
            if not points:
                sample = self.get_tracker_sample()
                points = [] if sample is None else [np.asarray(sample.position, dtype=float)]
            if not points:
                self.status.content = "**No tracker sample**: is the tracker connected?"
                return
            try:
                result = self.procedure.capture(np.mean(points, axis=0))
            except ValueError as exc:  # collinear captures, a bad sample
                self.procedure.undo()
                self.status.content = f"**Cannot solve**: {exc}. Capture the last target again."
                return
        if result is not None:
            self.active = False
            self.capture_button.disabled = True
            self.cancel_button.disabled = True
            self._show_result(result)
            self.apply(result.workspace_map, "calibrated")
        self._refresh()

    def undo(self) -> None:
        with self._lock:
            self.procedure.undo()
            self.active = True
        self.capture_button.disabled = False
        self.cancel_button.disabled = False
        self._refresh()

    def apply(self, workspace_map: WorkspaceMap, what: str) -> None:
        try:
            self.on_calibrated(workspace_map)
        except ValueError as exc:  # the control loop is down: the map was not taken
            self.status.content = f"**Not applied**: {exc}"
            return
        self.current_map = workspace_map
        if what != "calibrated":
            self.status.content = f"Using the {what} map (scale {workspace_map.scale:.3f})."

    def place(self) -> WorkspaceMap | None:
        """Put the robot in front of the operator (a headset's pose); None, with the reason
        shown, when the input cannot."""
        if self.place_robot is None:
            self.status.content = "**Cannot place**: no placement in this app."
            return None
        try:
            workspace_map = self.place_robot()
        except ValueError as exc:
            self.status.content = f"**Cannot place**: {exc}"
            return None
        self.current_map = workspace_map
        self.status.content = "Placed: the robot is in front of you, its gripper at your hand."
        return workspace_map

    def _path(self) -> Path:
        return self.calibration_dir / f"{validate_session_name(self.name.value)}.json"

    def save(self) -> Path | None:
        workspace_map = self.current_map
        if workspace_map is None:
            self.status.content = "Nothing to save yet: calibrate or load a map first."
            return None
        try:
            path = self._path()
        except ValueError as exc:
            self.status.content = f"**Bad name**: {exc}"
            return None
        extra = {}
        # the residuals describe the solved fit: only save them with the map that fit produced
        result = self.procedure.result
        if result is not None and result.workspace_map is workspace_map:
            extra = {
                "residual_rms": self.procedure.result.rms,
                "residual_max": self.procedure.result.max,
                "tracker_points": np.array(self.procedure.captured).tolist(),
                "robot_points": self.procedure.targets.tolist(),
            }
        try:
            workspace_map.save(path, **extra)
        except OSError as exc:  # a folder that cannot be made or written: said in the tab
            self.status.content = f"**Cannot save**: {exc}"
            return None
        self.status.content = f"Saved to `{path}`."
        return path

    def load(self) -> WorkspaceMap | None:
        try:
            path = self._path()
            workspace_map = WorkspaceMap.load(path)
        except FileNotFoundError:
            self.status.content = (
                f"**No such map**: `{self.calibration_dir}/{self.name.value}.json`"
            )
            return None
        except ValueError as exc:
            self.status.content = f"**Cannot load**: {exc}"
            return None
        self.apply(workspace_map, f"loaded `{path}`")
        return workspace_map

    # -- display -----------------------------------------------------------------------------
    def _refresh(self) -> None:
        proc = self.procedure
        for i, marker in enumerate(self._markers):
            marker.visible = self.active or proc.done
            if i < proc.index:
                marker.color = (60, 170, 60)
            elif i == proc.index and self.active:
                marker.color = (255, 140, 0)
            else:
                marker.color = (120, 120, 120)
        self.undo_button.disabled = proc.index == 0
        current = self.active and not proc.done
        if current:
            self._current.position = tuple(float(x) for x in proc.targets[proc.index])
            self._current_label.text = f"target {proc.index + 1} / {len(proc.targets)}"
        self._current.visible = current
        self._current_label.visible = current
        if self.active:
            self.status.content = (
                f"Target **{proc.index + 1} / {len(proc.targets)}**: hold the hand at the large "
                "magenta sphere, then close the hand or press *Capture*."
            )

    def _show_result(self, result: CalibrationResult) -> None:
        rows = "\n".join(f"| {i + 1} | {r * 1000:.1f} |" for i, r in enumerate(result.residuals))
        self.residuals.content = (
            f"Residual RMS **{result.rms * 1000:.1f} mm**, max {result.max * 1000:.1f} mm, "
            f"scale {result.workspace_map.scale:.3f}\n\n| target | error (mm) |\n|---|---|\n{rows}"
        )
        self.status.content = "Calibrated: the new map is in use. Save it to reuse it."

    def _poll(self) -> None:
        """Keep recent tracker positions; a hand closing captures the current target."""
        while not self._closed.wait(0.02):
            if not self.active:
                self._last_grip = None
                continue
            try:
                sample = self.get_tracker_sample()
            except Exception:  # the device's problem is shown by the Demonstrate tab
                continue
            if sample is None or not np.all(np.isfinite(sample.position)):
                continue
            self._recent.append((time.monotonic(), np.asarray(sample.position, dtype=float)))
            closed = bool(sample.grip_closed)
            if self._last_grip is False and closed:
                self.capture()
            self._last_grip = closed


def build_calibration_tab(
    server: viser.ViserServer,
    tab: object,
    *,
    get_tracker_sample: Callable[[], HandSample | None],
    on_calibrated: Callable[[WorkspaceMap], None],
    calibration_dir: Path = Path("calibrations"),
    get_input_spec: Callable[[], str] | None = None,
    place: Callable[[], WorkspaceMap] | None = None,
    get_default_map: Callable[[], WorkspaceMap] = default_workspace_map,
) -> CalibrationTab:
    """Fill the Calibrate ``tab`` (entered here: the caller passes it, not entered) with the
    procedure; ``get_input_spec`` names the input in the refusal when it is not a tracker;
    ``place`` and ``get_default_map`` as for :class:`CalibrationTab`."""
    with tab:
        return CalibrationTab(
            server,
            get_tracker_sample=get_tracker_sample,
            on_calibrated=on_calibrated,
            calibration_dir=calibration_dir,
            get_input_spec=get_input_spec,
            place=place,
            get_default_map=get_default_map,
        )
