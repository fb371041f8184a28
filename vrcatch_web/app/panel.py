"""The control panel (viser GUI): tabs Demonstrate, Train, Experiments, Studies, Compare,
Calibrate.

The panel reads the control loop's state (a refresher thread redraws the status a few times a
second) and only sends commands into the loop's queue; it never changes loop state directly.
The other tabs come from their own modules (``app/train_tab.py``, ``app/experiments_tab.py``,
``app/studies_tab.py``, ``app/compare_tab.py``, ``app/calibration_tab.py``): each builder takes the tab and enters it,
and gets what it needs from the app through :class:`TabHost`.
"""

from __future__ import annotations

import threading
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import viser

from vrcatch_web import calibration, control, sessions
from vrcatch_web.app import (
    calibration_tab,
    compare_tab,
    experiments_tab,
    studies_tab,
    train_tab,
)
from vrcatch_web.app.markup import boxed

if TYPE_CHECKING:
    from vrcatch_web.app.server import CatchApp
    from vrcatch_web.world import Scenario


class TabHost(Protocol):
    """What the Train, Experiments, Studies, Compare and Calibrate tabs need from the app
    (:class:`~vrcatch_web.app.server.CatchApp` is one)."""

    server: viser.ViserServer
    scenario: Scenario
    sessions_dir: Path
    models_dir: Path
    results_dir: Path
    #: the loaded model (a :class:`~vrcatch_web.learning.TrainedModel`) or None
    model: Any | None
    #: the control loop (its ``last_sample``: what the Calibrate tab captures)
    loop: control.LoopHandle
    #: the input device (its ``spec`` names it in the Calibrate tab's refusal)
    device: Any

    def set_model(self, model: Any) -> None: ...

    def set_calibration(self, workspace_map: calibration.WorkspaceMap) -> None: ...

    def default_workspace_map(self) -> calibration.WorkspaceMap: ...

    def place_robot(self) -> calibration.WorkspaceMap: ...


#: status refreshes per second
REFRESH_HZ = 4.0
#: the serial ports offered as inputs are listed again every this many refreshes (5 s)
RESCAN_EVERY = 20
_NO_THROWS = "(no throws yet)"
#: fixed heights (lines) of the status boxes: a status that wraps never moves a control
INPUT_STATUS_LINES = 5
COUNTERS_LINES = 3
SESSION_STATUS_LINES = 3


def time_scale_note(value: float, applied: float) -> tuple[str, bool]:
    """The one line shown under the Time scale field for ``value`` (what the field holds) and
    whether to apply it: a value outside :data:`control.TIME_SCALE_RANGE` (``0`` while "0.25"
    is being typed) is not applied and says so; ``applied`` is the value in force."""
    lo, hi = control.TIME_SCALE_RANGE
    if lo <= value <= hi:
        return f"<small>flight speed x{value:g} from the next throw ({lo:g}-{hi:g})</small>", True
    return f"<small>**{value:g} is outside {lo:g}-{hi:g}**: x{applied:g} kept</small>", False


class Panel:
    """Builds the tabs and keeps the Demonstrate tab's status current."""

    def __init__(self, app: CatchApp) -> None:
        self.app = app
        gui = app.server.gui
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._shown: dict[str, Any] = {}
        tabs = gui.add_tab_group()
        self.demo_tab = tabs.add_tab("Demonstrate", icon="hand-grab")
        with self.demo_tab:
            self._build_demonstrate()
        self._build_tabs(tabs, app)

    def _build_tabs(self, tabs: Any, host: TabHost) -> None:
        """The Train, Experiments, Studies, Compare and Calibrate tabs, each in its own tab."""
        self.train_panel = train_tab.build_train_tab(
            host.server,
            tabs.add_tab("Train", icon="brain"),
            sessions_dir=host.sessions_dir,
            models_dir=host.models_dir,
            on_model_loaded=host.set_model,
        )
        self.experiments_panel = experiments_tab.build_experiments_tab(
            host.server,
            tabs.add_tab("Experiments", icon="chart-dots"),
            get_model=lambda: host.model,
            scenario=host.scenario,
            sessions_dir=host.sessions_dir,
        )
        self.studies_panel = studies_tab.build_studies_tab(
            host.server, tabs.add_tab("Studies", icon="flask"), out_dir=host.results_dir / "studies"
        )
        self.compare_panel = compare_tab.build_compare_tab(
            host.server, tabs.add_tab("Compare", icon="scale"), sessions_dir=host.sessions_dir
        )
        self.calibration_panel = calibration_tab.build_calibration_tab(
            host.server,
            tabs.add_tab("Calibrate", icon="target"),
            get_tracker_sample=lambda: host.loop.last_sample,
            on_calibrated=host.set_calibration,
            get_input_spec=lambda: str(getattr(host.device, "spec", "?")),
            place=host.place_robot,
            get_default_map=host.default_workspace_map,
        )

    # ------------------------------------------------------------------ Demonstrate
    def _build_demonstrate(self) -> None:
        app, gui = self.app, self.app.server.gui
        loop = app.loop
        self.input_folder = gui.add_folder("Input")
        with self.input_folder:
            self.input_choice = gui.add_dropdown(
                "Source",
                app.panel_inputs(),
                initial_value=app.device.spec,
                hint="The command line's input, the mouse, the simulated operator, or a "
                "PATRIOT on a serial port of this machine (others: serve --input SPEC)",
            )
            self.input_button = gui.add_button("Switch input")
            # last in the folder (after the device's controls, added later): its text grows
            self.input_status = gui.add_markdown(boxed("", lines=INPUT_STATUS_LINES), order=1e6)
        self.device_folder: Any | None = None
        self.device_controls(app.device)

        with gui.add_folder("Throws"):
            lo, hi = control.TIME_SCALE_RANGE
            self.time_scale = gui.add_slider(
                "Time scale",
                min=lo,
                max=hi,
                step=0.05,
                initial_value=min(max(loop.time_scale, lo), hi),
                hint="Ball flight speed: slower balls are easier to catch with the mouse",
            )
            self.time_scale_note = gui.add_markdown(
                time_scale_note(loop.time_scale, loop.time_scale)[0]
            )
            self.catch_with = gui.add_dropdown(
                "Catch with",
                ("gripper", "hand"),
                initial_value=app.catch_with,
                hint="What catches the ball: the robot's gripper, or your own virtual hand "
                "(the detection sphere follows the hand, even where the arm cannot)",
            )
            self.throw_button = gui.add_button("Throw", icon="ball-tennis", color="orange")
            self.auto_n = gui.add_number("Auto-throw N", initial_value=10, min=1, max=10000, step=1)
            self.auto_pause = gui.add_slider(
                "Pause (s)", min=0.0, max=5.0, step=0.1, initial_value=1.0
            )
            self.auto_button = gui.add_button("Auto-throw")
            self.stop_button = gui.add_button("Stop auto-throw", color="gray")
            self.reset_button = gui.add_button("Reset counters", color="gray")
            self.autonomous = gui.add_checkbox(
                "Robot catches alone",
                initial_value=False,
                disabled=True,
                hint="Needs a model loaded in the Train tab.  The robot's throws are recorded "
                "as its own (controller policy), never as demonstrations",
            )
            self.counters = gui.add_markdown(boxed("", lines=COUNTERS_LINES))

        with gui.add_folder("Session"):
            self.session_name = gui.add_text("Name", initial_value=app.recorder.name or "")
            self.new_button = gui.add_button("New session")
            self.open_button = gui.add_button("Open session")
            self.replay_choice = gui.add_dropdown("Throw", (_NO_THROWS,), initial_value=_NO_THROWS)
            self.replay_button = gui.add_button("Replay", icon="player-play")
            self.session_status = gui.add_markdown(boxed("", lines=SESSION_STATUS_LINES))

        with gui.add_folder("View"):
            self.torus_box = gui.add_checkbox("Workspace torus", initial_value=False)
            self.clear_markers = gui.add_button("Clear markers", color="gray")

        self._wire()

    def _wire(self) -> None:
        app = self.app

        @self.throw_button.on_click
        def _(_e: Any) -> None:
            self.submit(control.ThrowCommand())

        @self.time_scale.on_update
        def _(_e: Any) -> None:
            value = float(self.time_scale.value)
            note, valid = time_scale_note(value, app.time_scale)
            if valid:
                try:
                    app.set_time_scale(value)
                except RuntimeError as exc:  # the loop is down: said, not raised in viser
                    note = f"<small>**not applied:** {exc}; x{app.time_scale:g} kept</small>"
                    self.time_scale.value = app.time_scale  # the field shows what is in force
            self.time_scale_note.content = note

        @self.catch_with.on_update
        def _(_e: Any) -> None:
            try:
                app.set_catch_with(str(self.catch_with.value))
            except RuntimeError as exc:  # the loop is down: said, not raised in viser
                self._say_session(f"**Catch with not applied:** {exc}")
                self.catch_with.value = app.catch_with  # the field shows what is in force

        @self.auto_button.on_click
        def _(_e: Any) -> None:
            self._shown.pop("auto_refused", None)
            try:
                self.submit(control.AutoThrow(int(self.auto_n.value), float(self.auto_pause.value)))
            except (ValueError, TypeError, OverflowError) as exc:  # int(inf) overflows
                self._shown["auto_refused"] = f"**Auto-throw refused:** {exc}"

        @self.stop_button.on_click
        def _(_e: Any) -> None:
            self.submit(control.StopAuto())

        @self.reset_button.on_click
        def _(_e: Any) -> None:
            self.submit(control.ResetCounters())

        @self.autonomous.on_update
        def _(_e: Any) -> None:
            policy = app.model if self.autonomous.value else None
            self.submit(control.SetPolicy(policy))

        @self.new_button.on_click
        def _(_e: Any) -> None:
            self._session_action(app.new_session, "created")

        @self.open_button.on_click
        def _(_e: Any) -> None:
            self._session_action(app.open_session, "opened")

        @self.replay_button.on_click
        def _(_e: Any) -> None:
            choice = str(self.replay_choice.value)
            if choice == _NO_THROWS or not choice.split():
                return
            try:
                record = app.recorder.load_throw(int(choice.split()[0]))
            except (ValueError, KeyError, OSError) as exc:
                self._say_session(f"replay failed: {exc}")
                return
            self.submit(control.Replay(record))

        @self.input_button.on_click
        def _(_e: Any) -> None:
            self.switch_input(str(self.input_choice.value))

        @self.torus_box.on_update
        def _(_e: Any) -> None:
            app.scene.show_torus(bool(self.torus_box.value))

        @self.clear_markers.on_click
        def _(_e: Any) -> None:
            app.scene.clear_markers()

    def submit(self, command: Any) -> bool:
        """Send a panel command to the loop; False, said in the session status, when the loop
        process is down and could not be restarted (not an exception in viser's callback)."""
        try:
            self.app.loop.submit(command)
        except RuntimeError as exc:
            self._say_session(f"**{type(command).__name__} not sent:** {exc}")
            return False
        return True

    def switch_input(self, spec: str) -> bool:
        """Switch to the panel's chosen source ``spec`` (only one it offers: a client can send
        any value); False, with the reason in the input status, when refused or failed."""
        try:
            device = self.app.switch_panel_input(spec)
        except (ValueError, ConnectionError, OSError) as exc:
            self._shown["input_note"] = f"**Cannot open input** `{spec}`: {exc}"
            self.refresh()
            return False
        self._shown.pop("input_note", None)
        self.device_controls(device)
        return True

    def _rescan_inputs(self) -> None:
        """Offer the serial ports plugged in (or pulled) since the last look."""
        options = self.app.panel_inputs()
        if tuple(self.input_choice.options) != options:
            self.input_choice.options = options

    def device_controls(self, device: Any) -> None:
        """Show the device's own controls (the mouse's grip button ...), replacing the last ones."""
        if self.device_folder is not None:
            self.device_folder.remove()
            self.device_folder = None
        build = getattr(device, "build_controls", None)
        if not callable(build):
            return
        gui = self.app.server.gui
        with self.input_folder:
            self.device_folder = gui.add_folder(device.spec.partition(":")[0].capitalize())
            with self.device_folder:
                build(gui)

    def _session_action(self, action: Any, verb: str) -> None:
        name = str(self.session_name.value).strip()
        try:
            writer = action(name)
        except (ValueError, FileExistsError, FileNotFoundError, OSError) as exc:
            self._say_session(f"**Refused:** {exc}")
            return
        except sessions.SessionLockedError as exc:
            self._say_session(f"**Refused:** {exc}")
            return
        self.app.show_session_markers()
        note = "; ".join(getattr(writer, "repaired", []) or [])
        self._say_session(
            f"Session `{writer.name}` {verb}." + (f" Repaired: {note}" if note else "")
        )
        self._shown.pop("replay", None)

    def _say_session(self, text: str) -> None:
        self._shown["session_note"] = text

    def model_loaded(self, model: Any) -> None:
        """A model is available: let the operator hand the robot over to it."""
        self.autonomous.disabled = model is None
        if model is None and self.autonomous.value:
            self.autonomous.value = False
            self.submit(control.SetPolicy(None))
        elif self.autonomous.value:
            self.submit(control.SetPolicy(model))

    # ------------------------------------------------------------------ refresh
    def start(self) -> None:
        """Start refreshing the status."""
        if self._thread is None:
            self._thread = threading.Thread(target=self._run, name="vrcatch-panel", daemon=True)
            self._thread.start()

    def stop(self) -> None:
        """Stop refreshing, and the Calibrate tab's poller."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(2.0)
            self._thread = None
        self.calibration_panel.stop()

    def _run(self) -> None:
        n = 0
        while not self._stop.wait(1.0 / REFRESH_HZ):
            try:
                self.refresh()
                n += 1
                if n % RESCAN_EVERY == 0:
                    self._rescan_inputs()
            except Exception as exc:  # the panel must keep refreshing
                print(f"vrcatch-web: panel refresh failed: {exc!r}")

    def _set(self, key: str, handle: Any, content: str, lines: int) -> None:
        """Show ``content`` in ``handle``'s fixed box of ``lines`` lines, if it changed."""
        if self._shown.get(key) != content:
            handle.content = boxed(content, lines=lines)
            self._shown[key] = content

    def refresh(self) -> None:
        """Redraw the status from the loop's state (only what changed is sent)."""
        app, loop = self.app, self.app.loop
        frame = loop.latest
        status = loop.device_status()
        loop_stats = loop.stats
        stats = loop_stats.summary()
        scheduling = loop_stats.scheduling
        priority = (  # "normal (SCHED_FIFO refused: ...)": asked for and not granted
            f" · {scheduling}: a busy machine will drop ticks (user guide)"
            if scheduling.startswith("normal (")
            else ""
        )
        conn = "connected" if status.connected else "**not connected**"
        age = status.last_sample_age
        age_text = "no sample yet" if age == float("inf") else f"last sample {age:.1f} s ago"
        rate = f" · {status.rate_hz:.0f} Hz · {age_text}"
        if status.connected and status.extra.get("waiting_for_drag"):
            rate = " · waiting for a drag"  # an idle mouse is not a fault
        arm = frame.message or (
            "hand inside the workspace" if frame.hand is not None else "no hand sample"
        )
        if frame.autonomous:
            arm = "robot catching alone (its throws are recorded as its own). " + arm
        elif frame.catch_with == "hand":
            arm = "the hand catches (the detection sphere follows it). " + arm
        self._set(
            "input",
            self.input_status,
            f"`{getattr(app.device, 'spec', '?')}` {conn}{rate}  \n"
            f"Loop {app.scenario.physics_hz:.0f} Hz ({app.scenario.physics} physics) · tick p99 "
            f"{stats.get('p99_ms', 0):.2f} ms"
            f" · dropped {int(stats['dropped_ticks'])}{priority}  \n"
            f"Arm: {arm}"
            + (f"  \n{status.message}" if status.message else "")
            + (f"  \n{self._shown['input_note']}" if "input_note" in self._shown else ""),
            INPUT_STATUS_LINES,
        )
        c = frame.counters
        # over the throws that enter the workspace, as sessions compare and the coverage count
        unreachable = c.get("unreachable", 0)
        throws = c.get("throws", 0) - unreachable
        ratio = f"{100.0 * c.get('caught', 0) / throws:.0f} %" if throws > 0 else "-"
        left_out = f" ({unreachable} unreachable left out)" if unreachable else ""
        self._set(
            "counters",
            self.counters,
            f"caught **{c.get('caught', 0)}** · missed **{c.get('missed', 0)}** · "
            f"unreachable **{c.get('unreachable', 0)}**  \n"
            f"catch ratio **{ratio}** of {throws}{left_out} since New / Open session (the paper's "
            "operator: 2/3)"
            + ("  \n*ball in flight*" if frame.mode == "flight" else "")
            + (f"  \n{self._shown['auto_refused']}" if "auto_refused" in self._shown else ""),
            COUNTERS_LINES,
        )
        rec = app.recorder
        note = self._shown.get("session_note", "")
        error = loop_stats.recorder_error
        if rec.meta_error:
            error = (error + "  \n" if error else "") + rec.meta_error
        if loop.restarting:
            error = (
                error + "  \n" if error else ""
            ) + "the control loop process died: restarting it"
        if loop_stats.tick_errors:
            error = (error + "  \n" if error else "") + (
                f"control loop: {loop_stats.tick_errors} error(s), last: "
                f"{loop_stats.last_tick_error}"
            )
        where = (
            f"Recording to `{rec.name}` ({rec.count} throws)"
            if rec.name
            else f"A session is created in `{rec.sessions_dir}/` at the first throw"
        )
        self._set(
            "session",
            self.session_status,
            where + (f"  \n{note}" if note else "") + (f"  \n**{error}**" if error else ""),
            SESSION_STATUS_LINES,
        )
        # the Train tab lists what is being recorded without a press of its Refresh
        recording = (rec.name, rec.count)
        if rec.name is not None and self._shown.get("train_session") != recording:
            self.train_panel.show_session_count(rec.name, rec.count)
            self._shown["train_session"] = recording
        options = tuple(f"{i} {outcome}" for i, outcome in reversed(rec.index)) or (_NO_THROWS,)
        if self._shown.get("replay") != options:
            self.replay_choice.options = options
            self._shown["replay"] = options
