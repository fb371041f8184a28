"""The real-time control loop: input -> workspace map -> IK -> robot -> ball flight and grasp.

One :class:`ControlLoop` owns time.  Every physics step (:meth:`ControlLoop.tick`, at
``scenario.physics_hz``) it

1. applies the commands the UI queued (:meth:`ControlLoop.submit`: throw, auto-throw, time
   scale, session recorder, calibration, policy, replay ...);
2. reads the newest hand sample from the input device and maps it into the robot frame with the
   session's :class:`~vrcatch_web.calibration.WorkspaceMap` (tracker-frame devices only);
3. solves the position IK for the tcp (:func:`vrcatch_web.kinematics.ik_position`, nearest to the
   current joints).  Outside the reachable workspace the arm goes to the nearest point of the
   workspace on the way to the hand (the hand projected onto the paper's torus) when that is
   reachable, and otherwise holds its last reachable pose; the frame says so;
4. the gripper follows the hand's grip;
5. advances the ball (:func:`vrcatch_web.world.flight_step`) and applies the continuous catch
   rule (:func:`vrcatch_web.world.grasp_test`) over the step, its detection sphere on the
   gripper's tcp or, with ``catch_with="hand"`` (the paper's "grasped ... by the virtual
   hand"), on the operator's hand in the robot frame, wherever the arm is; a caught ball rides
   with what caught it;
6. ends a throw on catch, landing or ``max_flight_time`` and hands a
   :class:`~vrcatch_web.sessions.ThrowRecord` to the recorder.

With the scenario's ``physics = "mujoco"`` steps 4-6 run in MuJoCo instead
(:class:`vrcatch_web.physics_mujoco.LoopWorld`, docs/physics.md): the IK solution is the *goal*
of the arm's joint position actuators, followed within the KR6's speed and acceleration limits,
the fingers close and open at the gripper's speed, and the arm, the fingers and the ball the
frame shows are MuJoCo's.  A throw then gets both verdicts: the paper's sphere rule on the
MuJoCo ball and tcp (the gripper counted closed from the close command), and the physical
catch (the ball touching both fingers, its centre over their faces, for ``hold_time`` after
the close command, off the floor), which is the record's ``outcome``; the throw ends on the
physical catch, the ball on the floor or ``max_flight_time + hold_time``.  The robot alone
(a policy) moves to the IK of its target facing the ball and closes on
:func:`~vrcatch_web.physics_mujoco.catch_plan`'s time.

Time: each tick is ``1 / physics_hz`` of loop time.  Ball flight advances ``time_scale`` times
that, so a mouse user can slow the ball down (recorded with each throw; series and catch times
are in flight seconds).  :meth:`ControlLoop.start` runs ticks in a thread on deadlines of an
absolute timeline ``t0 + k / physics_hz``, so timing does not drift (with a device it can wait
on, :class:`~vrcatch_web.inputs.base.WaitsForSamples`, the next tick runs as soon as a sample
comes, for its own loop time and never more than one tick early); a slow tick is caught up by
running the following ticks back to back, and if the loop falls more than
:data:`MAX_CATCHUP_TICKS` behind, the missed ticks are dropped (counted in
:class:`LoopStats`) instead of accumulating.  :class:`SimClock` makes the same loop run headless
as fast as the CPU allows (tests, the simulated demonstrator); there :meth:`ControlLoop.step` is
a tick that builds the frame only when someone reads it.

The scene is fed through ``on_frame`` at ``scenario.scene_hz`` with a frozen :class:`FrameState`,
and at once on the tick that took a new hand input (a pose or a grip the arm follows), at most
:data:`INPUT_FRAME_HZ` times a second (counted between the frames for inputs: a scheduled frame
just before does not hold one back): the operator sees the arm answer a move without waiting
for the next scheduled frame.  Finished throws also go to ``on_throw_end``.  Nothing here
touches the browser.

Between ticks: a paced loop (:meth:`ControlLoop.start`, :meth:`ControlLoop.run_until_idle`,
:meth:`ControlLoop.run_for`) does the work a throw needs but the tick does not, in the time it
would otherwise sleep: right after the tick that ended a throw it builds that throw's
:class:`~vrcatch_web.sessions.ThrowRecord` and hands it on (the loop reads as busy until then),
and when it is idle it draws the next throw from its ``rng`` ahead of the launch (the C3
filter, :func:`~vrcatch_web.world.sample_throws`).  Throws are drawn in the same order as
when each launch drew its own, so every throw and record is the same, bit for bit; the ticks
keep only the real-time path.  :meth:`ControlLoop.tick` and :meth:`ControlLoop.step` do it all
inside the tick.  ``LoopStats.between_cpu`` has the cost of that work; a next tick it delays
shows as lateness.  In a process that has turned Python's automatic garbage collection off
(``gc.disable()``: the loop process, :mod:`vrcatch_web.loop_process`) the gaps also run the
collections as they fall due (:func:`collect_garbage_if_due`), so that none lands in a tick.
A gap sees the count of tracked objects still alive since the last collection, so it collects
only once that many have stayed; the automatic collector also starts one whenever a tick's
short-lived objects pass the threshold for a moment, which frees next to nothing.
"""

from __future__ import annotations

import gc
import logging
import math
import os
import queue
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np

from vrcatch_web import kinematics, world
from vrcatch_web.inputs.base import HandSample, InputDevice, InputStatus, ObservesThrows
from vrcatch_web.sessions import CATCH_WITH, MAX_SEED, ThrowRecord, input_is_simulated
from vrcatch_web.validation import finite_array

_log = logging.getLogger(__name__)

if TYPE_CHECKING:
    from vrcatch_web.calibration import WorkspaceMap

__all__ = [
    "INPUT_FRAME_HZ",
    "MAX_CATCHUP_TICKS",
    "REALTIME_PRIORITY",
    "AutoThrow",
    "Clock",
    "ControlLoop",
    "FrameState",
    "LoopHandle",
    "LoopStats",
    "RealClock",
    "Replay",
    "ResetCounters",
    "SetCatchWith",
    "SetDevice",
    "SetPolicy",
    "SetRecorder",
    "SetTimeScale",
    "SetWorkspaceMap",
    "SimClock",
    "StopAuto",
    "ThrowCommand",
    "collect_garbage_if_due",
    "device_status",
    "request_realtime",
    "wait_until",
]

#: a loop more than this many ticks behind its timeline drops the missed ticks
MAX_CATCHUP_TICKS = 10
#: SCHED_FIFO priority the real-time loop thread asks for (``start(realtime=True)``, Linux)
REALTIME_PRIORITY = 10
#: SCHED_FIFO priority of the app process's threads on the hand-to-page path (the device pump,
#: the loop's receiver, the WebXR page's server): below the loop's, so a tick comes first
APP_THREAD_PRIORITY = 5
#: a tick that took a new hand input builds its frame at once if the last frame is at least
#: 1 / this old (the fastest headset display, 120 Hz; scheduled frames come at ``scene_hz``)
INPUT_FRAME_HZ = 120.0
INPUT_FRAME_GAP = 1.0 / INPUT_FRAME_HZ
#: accepted range of the flight time scale
TIME_SCALE_RANGE = (0.1, 1.0)
#: seconds a missed ball stays on the floor before it disappears (display only)
_REST_TIME = 1.5
#: an auto-throw waits, after its pause, until a device that says when its operator is ready
#: (``ready_at()``: the simulated operator's hand back at rest) is ready, as the headless
#: demonstrations do -- but no longer than this after the pause
READY_MAX_WAIT = 5.0


# --------------------------------------------------------------------------- clocks
class Clock(Protocol):
    """Where the loop gets its time from."""

    def now(self) -> float:
        """Current time, seconds."""

    def sleep_until(self, t: float) -> None:
        """Return at (or after) time ``t``; immediately if ``t`` has passed."""


class RealClock:
    """Wall time (``time.monotonic``); sleeps in short slices so deadlines are met to ~0.1 ms."""

    def now(self) -> float:
        """``time.monotonic()``."""
        return time.monotonic()

    def sleep_until(self, t: float) -> None:
        """Sleep until ``t``: a coarse sleep, then a short fine-grained wait."""
        remaining = t - time.monotonic()
        if remaining > 0.002:
            time.sleep(remaining - 0.001)
        while time.monotonic() < t:
            time.sleep(0.0001)


class SimClock:
    """Simulated time: :meth:`sleep_until` just moves the time forward (no sleeping)."""

    def __init__(self, start: float = 0.0) -> None:
        self._t = float(start)

    def now(self) -> float:
        """The simulated time."""
        return self._t

    def sleep_until(self, t: float) -> None:
        """Advance to ``t`` (never backwards)."""
        self._t = max(self._t, float(t))

    def advance(self, dt: float) -> None:
        """Advance by ``dt`` seconds."""
        self._t += max(0.0, float(dt))


def wait_until(condition: Callable[[], bool], timeout: float, poll: float = 0.01) -> bool:
    """Poll ``condition`` in real time until it holds (True) or ``timeout`` s pass (its last value)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(poll)
    return bool(condition())


def collect_garbage_if_due() -> bool:
    """Run the collection Python's automatic garbage collector would run now, if one is due;
    True if it ran.  As CPython decides (``gc.get_count`` against ``gc.get_threshold``): due
    when the youngest generation's count is over its threshold, and then the oldest generation
    whose count is over its threshold is collected with the younger ones -- without CPython's
    extra condition on the oldest one (fewer than a quarter new long-lived objects skip it),
    which after ``gc.freeze()`` (the loop process) rarely holds.  For a process that turned
    automatic collection off (``gc.disable()``) to collect where it chooses: the control
    loop's gaps between ticks."""
    generation = _garbage_due()
    if generation < 0:
        return False
    gc.collect(generation)
    return True


def _garbage_due() -> int:
    """The generation automatic collection would collect now, or -1 (no collection due)."""
    counts, thresholds = gc.get_count(), gc.get_threshold()
    if thresholds[0] <= 0 or counts[0] <= thresholds[0]:
        return -1
    return max(i for i in range(len(counts)) if counts[i] > thresholds[i])


def device_status(device: InputDevice) -> InputStatus:
    """``device.status()``, never raising: a failing device reports disconnected (for the panel)."""
    try:
        return device.status()
    except Exception as exc:  # a device bug must not take the panel down
        return InputStatus(connected=False, message=f"status failed: {exc}")


def request_realtime(priority: int = REALTIME_PRIORITY, thread_id: int = 0) -> str:
    """Put the calling thread (or the thread whose ``native_id`` is ``thread_id``) under
    SCHED_FIFO ``priority`` (threads it creates afterwards inherit it); returns the resulting
    scheduling, e.g. ``"SCHED_FIFO 10"`` or why not."""
    if not hasattr(os, "sched_setscheduler"):
        return "normal (SCHED_FIFO is not available on this OS)"
    try:
        os.sched_setscheduler(thread_id, os.SCHED_FIFO, os.sched_param(priority))  # 0: this one
    except OSError as exc:
        return f"normal (SCHED_FIFO refused: {exc.strerror or exc})"
    return f"SCHED_FIFO {priority}"


def normal_scheduling(thread_id: int = 0) -> str:
    """Put a thread (``native_id``; 0 the calling one) back under the normal policy."""
    if not hasattr(os, "sched_setscheduler"):
        return "normal"
    try:
        os.sched_setscheduler(thread_id, os.SCHED_OTHER, os.sched_param(0))
    except OSError as exc:
        return f"unchanged ({exc.strerror or exc})"
    return "normal"


def thread_scheduling(thread: threading.Thread | None, realtime: bool, priority: int) -> str:
    """SCHED_FIFO ``priority`` (``realtime``) or the normal policy for a running ``thread``;
    what it got, or "not running"."""
    if thread is None or not thread.is_alive() or thread.native_id is None:
        return "not running"
    if realtime:
        return request_realtime(priority, thread.native_id)
    return normal_scheduling(thread.native_id)


# --------------------------------------------------------------------------- commands
def _vector3(value: object, name: str) -> np.ndarray:
    return finite_array(value, name, (3,), ndim=1)


@dataclass(frozen=True)
class ThrowCommand:
    """Throw one ball: ``velocity`` (3,) m/s and ``start`` (3,) m, or random / the scenario's."""

    velocity: np.ndarray | None = None
    start: np.ndarray | None = None
    seed: int | None = None

    def __post_init__(self) -> None:
        if self.velocity is not None:
            object.__setattr__(self, "velocity", _vector3(self.velocity, "velocity"))
        if self.start is not None:
            object.__setattr__(self, "start", _vector3(self.start, "start"))
        seed = self.seed  # the record's (sessions.MAX_SEED): refused now, not when it is written
        if seed is not None and (
            isinstance(seed, bool)
            or not isinstance(seed, int | np.integer)
            or not 0 <= seed < MAX_SEED
        ):
            raise ValueError(f"seed must be an integer in [0, 2**63), got {seed!r}")


@dataclass(frozen=True)
class AutoThrow:
    """Throw ``n`` random balls, ``pause`` seconds (loop time) after each throw ends."""

    n: int
    pause: float = 1.0

    def __post_init__(self) -> None:
        if isinstance(self.n, bool) or not isinstance(self.n, int) or not 1 <= self.n <= 100000:
            raise ValueError(
                f"n (number of throws) must be an integer in 1..100000, got {self.n!r}"
            )
        if not (isinstance(self.pause, int | float) and 0.0 <= self.pause <= 60.0):
            raise ValueError(f"pause must be between 0 and 60 seconds, got {self.pause!r}")


@dataclass(frozen=True)
class StopAuto:
    """Stop an auto-throw series after the throw in flight."""


@dataclass(frozen=True)
class SetTimeScale:
    """Flight speed factor, in :data:`TIME_SCALE_RANGE` (takes effect at the next throw)."""

    value: float

    def __post_init__(self) -> None:
        lo, hi = TIME_SCALE_RANGE
        if not (isinstance(self.value, int | float) and lo <= float(self.value) <= hi):
            raise ValueError(f"time_scale must be between {lo} and {hi}, got {self.value!r}")


@dataclass(frozen=True)
class SetCatchWith:
    """What the detection sphere follows from the next throw on: ``"gripper"`` (the tcp) or
    ``"hand"`` (the operator's hand; the robot alone always catches with the gripper)."""

    value: str

    def __post_init__(self) -> None:
        if self.value not in CATCH_WITH:
            raise ValueError(f"catch_with must be one of {CATCH_WITH}, got {self.value!r}")


@dataclass(frozen=True)
class SetRecorder:
    """Record finished throws with ``recorder`` (``append(record)``), or stop recording (None).

    ``next_id`` is the id of the next throw (continue an opened session's numbering).
    """

    recorder: Any | None
    next_id: int = 0


@dataclass(frozen=True)
class SetWorkspaceMap:
    """Use ``workspace_map`` for tracker-frame samples (None: identity)."""

    workspace_map: Any | None


@dataclass(frozen=True)
class SetDevice:
    """Read hand samples from ``device`` from now on (the caller connects it)."""

    device: InputDevice


@dataclass(frozen=True)
class SetPolicy:
    """Let ``policy`` drive the robot (None: back to the input device).  See :class:`ControlLoop`."""

    policy: Any | None


@dataclass(frozen=True)
class Replay:
    """Play a recorded throw back in the scene (no physics, nothing recorded)."""

    record: Any


@dataclass(frozen=True)
class ResetCounters:
    """Zero the caught / missed / unreachable counters."""


# --------------------------------------------------------------------------- published state
@dataclass(frozen=True)
class FrameState:
    """What the loop publishes to the scene and tests (one consistent snapshot)."""

    t: float
    q: np.ndarray
    tcp: np.ndarray
    grip_closed: bool
    hand: np.ndarray | None
    hand_reachable: bool
    ball: np.ndarray | None
    ball_caught: bool
    throw_id: int | None
    counters: dict[str, int]
    #: tcp orientation (3, 3), so the scene can draw the hand merged with the gripper
    tcp_rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    #: "idle", "flight" (a throw is running), "replay"
    mode: str = "idle"
    #: human-readable state for the panel (e.g. why the arm is holding)
    message: str = ""
    #: True while the robot follows a policy instead of the operator
    autonomous: bool = False
    #: what the detection sphere follows for the operator's throws: "gripper" or "hand"
    catch_with: str = "gripper"
    #: ``timestamp`` of the device sample the arm followed in this frame (the device's clock,
    #: ``time.monotonic()`` for real devices: when the sample reached the app); NaN without one
    sample_time: float = math.nan
    #: ``time.monotonic()`` when the loop built this frame (the latency trace, docs/webxr.md)
    built_at: float = math.nan
    #: the world model: "paper" or "mujoco" (then q, tcp and ball are MuJoCo's)
    physics: str = "paper"
    #: the opening between the fingers, m, with physics "mujoco" (None: the paper's gripper,
    #: open or closed as ``grip_closed`` says)
    finger_gap: float | None = None


@dataclass
class LoopStats:
    """Timing of the loop (for the panel and the benchmark)."""

    ticks: int = 0
    dropped_ticks: int = 0
    max_lateness: float = 0.0
    #: wall time of recent ticks, seconds (includes waiting for the CPU and the GIL)
    tick_cost: deque = field(default_factory=lambda: deque(maxlen=4096))
    #: CPU time of the same ticks in the loop's thread, seconds (the loop's own work)
    tick_cpu: deque = field(default_factory=lambda: deque(maxlen=4096))
    #: CPU time of the work done between ticks (a record, a collection, a throw), seconds, one
    #: entry per tick that was followed by some (module docstring)
    between_cpu: deque = field(default_factory=lambda: deque(maxlen=4096))
    started_at: float | None = None
    recorder_error: str = ""
    #: position IK solves (ticks whose hand had moved)
    ik_solves: int = 0
    #: errors of the running loop, reported while it kept running: ticks that raised and, in a
    #: :class:`~vrcatch_web.loop_process.LoopProcess`, commands the child could not load and
    #: the child's death (``last_tick_error`` says which)
    tick_errors: int = 0
    last_tick_error: str = ""
    #: how the OS schedules the loop thread: "SCHED_FIFO 10", or "normal" and why
    scheduling: str = "normal"

    def summary(self) -> dict[str, float]:
        """p50 / p99 / max tick cost (ms) over the recent ticks, counts and lateness."""
        costs = np.asarray(self.tick_cost, dtype=float) * 1e3
        out = {
            "ticks": float(self.ticks),
            "dropped_ticks": float(self.dropped_ticks),
            "max_lateness_ms": self.max_lateness * 1e3,
        }
        if costs.size:
            out.update(
                p50_ms=float(np.percentile(costs, 50)),
                p99_ms=float(np.percentile(costs, 99)),
                max_ms=float(costs.max()),
            )
        return out


@dataclass
class _Flight:
    """The throw in flight."""

    throw_id: int
    seed: int
    start: np.ndarray
    velocity: np.ndarray
    launch_t: float
    time_scale: float
    enters_workspace: bool
    autonomous: bool
    #: what the detection sphere follows during this throw
    catch_with: str
    target: np.ndarray | None
    p: np.ndarray
    v: np.ndarray
    t: float = 0.0
    series: dict[str, list] = field(
        default_factory=lambda: {"t": [], "ball": [], "hand": [], "grip": [], "q": []}
    )
    #: the operator's ticks per sample ``source`` (which of the device's inputs made the
    #: sample: a WebXR controller or tracked hand), for the record's ``input_sources``
    sources: dict[str, int] = field(default_factory=dict)
    #: the input device's spec at the launch: the record's ``input`` (a switch mid-flight
    #: does not make a simulated operator's throw a person's)
    input_spec: str = ""
    # physics "mujoco": the sphere rule's catch (flight time, tcp), the ticks the ball has been
    # held between both fingers so far and when that hold began, the policy's plan
    sphere_t: float | None = None
    sphere_tcp: np.ndarray | None = None
    hold_ticks: int = 0
    hold_start: float | None = None
    hold_tcp: np.ndarray | None = None
    plan_q: np.ndarray | None = None
    close_time: float = math.inf


def _call_policy(policy: Any, start: np.ndarray, velocity: np.ndarray) -> np.ndarray:
    """The tcp target (3,) of a policy: an object with ``target(start, velocity)``, a callable
    ``policy(start, velocity)``, or a model with ``predict(inputs (N, k)) -> (N, 3)`` whose
    inputs are the velocity (k = 3) or start + velocity (k = 6, ``n_inputs``)."""
    if hasattr(policy, "target"):
        out = policy.target(start, velocity)
    elif hasattr(policy, "predict"):
        n_inputs = int(getattr(policy, "n_inputs", 3))
        inputs = velocity if n_inputs == 3 else np.concatenate([start, velocity])
        out = np.asarray(policy.predict(inputs[None, :]))[0]
    elif callable(policy):
        out = policy(start, velocity)
    else:
        raise ValueError(f"policy {policy!r} is neither callable nor has target()/predict()")
    return _vector3(out, "policy target")


# --------------------------------------------------------------------------- the loop
@runtime_checkable
class LoopHandle(Protocol):
    """What the app and its panel use of a control loop: :class:`ControlLoop` (headless, in
    this process) and :class:`~vrcatch_web.loop_process.LoopProcess` (the app's, in its own
    process) both have it, so the panel is typed against this and not against either."""

    device: Any
    stats: LoopStats
    last_record: ThrowRecord | None
    counters: dict[str, int]
    time_scale: float

    def submit(self, command: Any) -> None:
        """Queue a command (``ThrowCommand``, ``SetRecorder``, ...); thread-safe."""

    @property
    def latest(self) -> FrameState:
        """The newest frame."""

    @property
    def last_sample(self) -> HandSample | None:
        """The newest raw sample of the device."""

    @property
    def busy(self) -> bool:
        """A throw is being launched, in flight or waiting to be recorded."""

    def device_status(self) -> InputStatus:
        """The device's status as the loop sees it."""

    def wait_idle(self, timeout: float) -> bool:
        """Block until not busy; False on timeout."""

    def start(self, *, realtime: bool = False) -> None:
        """Start ticking."""

    def stop(self, timeout: float = ...) -> None:
        """Stop ticking."""


class ControlLoop:
    """The fixed-rate loop from input device to scene and recorder (module docstring).

    ``policy`` is an optional autonomous controller (e.g. the learned network): at each launch it
    gets the ball's start and initial velocity and returns the tcp target (3,) -- a callable
    ``policy(start, velocity)``, or an object with ``target(start, velocity)`` or
    ``predict(velocities)``.  While set it replaces the device: the arm goes to the target and
    the gripper closes for the flight (the device is still read every tick, and ignored).
    """

    def __init__(
        self,
        scenario: world.Scenario,
        device: InputDevice,
        *,
        clock: Clock | None = None,
        workspace_map: WorkspaceMap | None = None,
        recorder: Any | None = None,
        rng: np.random.Generator | None = None,
        time_scale: float = 1.0,
        on_frame: Callable[[FrameState], None] | None = None,
        on_throw_end: Callable[[ThrowRecord], None] | None = None,
        policy: Any | None = None,
        next_throw_id: int = 0,
        q0: np.ndarray | None = None,
        catch_with: str = "gripper",
    ) -> None:
        if not isinstance(scenario, world.Scenario):
            raise ValueError(f"scenario must be a world.Scenario, got {type(scenario).__name__}")
        SetTimeScale(time_scale)  # validates
        SetCatchWith(catch_with)  # validates
        if scenario.physics == "mujoco" and catch_with != "gripper":
            raise ValueError(
                f"catch_with {catch_with!r} is the paper model's rule; with physics 'mujoco' "
                "the fingers catch (catch_with 'gripper')"
            )
        #: what the detection sphere follows for the operator's throws (:class:`SetCatchWith`)
        self.catch_with = catch_with
        self.scenario = scenario
        self.model = scenario.kinematic_model
        self.dt = scenario.physics_dt
        self.clock: Clock = clock if clock is not None else RealClock()
        self.device = device
        self.workspace_map = workspace_map
        self.recorder = recorder
        self.rng = rng if rng is not None else np.random.default_rng()
        self.time_scale = float(time_scale)
        self.on_frame = on_frame
        self.on_throw_end = on_throw_end
        self.policy = policy
        self.stats = LoopStats()

        self._commands: queue.SimpleQueue = queue.SimpleQueue()
        self._t = self.clock.now()
        self._next_frame_t = self._t
        self._frame_period = 1.0 / scenario.scene_hz
        self._last_input_frame_t = -math.inf  # when on_frame last had a frame for an input
        self._input_since_frame = False  # a new hand input not yet shown (INPUT_FRAME_HZ)
        self._q = np.array(kinematics.HOME_Q if q0 is None else q0, dtype=float)
        pose = kinematics.fk_tcp(self._q, self.model)
        self._tcp = pose[:3, 3].copy()
        self._tcp_rot = pose[:3, :3].copy()
        self._grip = False
        self._hand: np.ndarray | None = None
        self._hand_prev: np.ndarray | None = None  # the hand one tick earlier (hand catches)
        self._held_by = "gripper"  # what a caught ball rides with
        self._hand_reachable = True
        self._message = ""
        self._read_error = ""  # why the last device read failed ("" when it did not)
        self._ik_key: bytes | None = None
        self._ik_result: tuple[np.ndarray | None, bool, str] = (None, True, "")
        self._last_sample: HandSample | None = None
        self._tcp_prev = self._tcp.copy()
        #: the MuJoCo world with physics "mujoco" (None: the paper's model)
        self._world: Any | None = None
        self._q_goal = self._q.copy()  # the arm's goal there: the last IK solution
        self._gap: float | None = None
        self._holding = False  # the ball is between both closed fingers now
        self._held_last = False  # the last throw ended in a physical catch
        if scenario.physics == "mujoco":
            from vrcatch_web import physics_mujoco

            self._world = physics_mujoco.LoopWorld(scenario, q0=self._q)
            self._gap = self._world.gap
            self._hold_need = self._world.params.hold_time

        # the no-drag flight in floats (_flight_step): 0.5 g and g as numpy computes them
        self._half_gravity: list[float] | None = None
        self._gravity: list[float] | None = None
        if scenario.drag == 0.0:
            self._half_gravity = (0.5 * np.asarray(scenario.gravity, dtype=float)).tolist()
            self._gravity = np.asarray(scenario.gravity, dtype=float).tolist()
        self._flight: _Flight | None = None
        self._ball: np.ndarray | None = None  # displayed ball when no flight (held / resting)
        self._ball_vel: np.ndarray | None = None
        self._held_offset: np.ndarray | None = None  # ball - tcp while held
        self._rest_until = -math.inf
        self._next_id = int(next_throw_id)
        self._auto_left = 0
        self._auto_pause = 1.0
        self._auto_next_t = math.inf
        self._replay: tuple[Any, float] | None = None
        self.counters = {"caught": 0, "missed": 0, "unreachable": 0, "throws": 0}
        #: ``ResetCounters`` applied so far (a record is counted under the resets before it)
        self.counter_resets = 0
        self.last_record: ThrowRecord | None = None
        #: the next throw of ``rng`` (velocity, seed), drawn between ticks; or why it failed
        self._drawn: tuple[np.ndarray, int] | Exception | None = None
        #: a throw that ended in this tick, recorded between ticks (``_finish``'s arguments)
        self._ended: tuple | None = None
        self._defer = False  # this tick leaves the record to the work between ticks

        self._latest: FrameState | None = self._frame()
        self._latest_t = self._t
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        #: commands submitted and not yet applied (a popped command still counts until applied)
        self._pending = 0
        self._pending_lock = threading.Lock()

    # ------------------------------------------------------------------ public API
    def submit(self, command: Any) -> None:
        """Queue a command for the next tick (thread-safe)."""
        with self._pending_lock:
            self._pending += 1
        self._commands.put(command)

    @property
    def latest(self) -> FrameState:
        """The most recent frame (published every tick, whatever the scene rate; after
        :meth:`step` it is built when first asked for, from the state that step left).  The
        loop running in its thread (:meth:`start`) with an ``on_frame`` consumer builds frames
        only for it: ``latest`` is then the frame last handed to ``on_frame`` (at most one
        scene period old), never one built outside the loop's thread."""
        if self._latest is None:
            self._latest = self._frame(self._latest_t)
        return self._latest

    @property
    def last_sample(self) -> HandSample | None:
        """The newest raw sample from the device, in its own frame (for calibration)."""
        return self._last_sample

    @property
    def busy(self) -> bool:
        """A throw, an auto-throw series, a replay or queued commands are pending."""
        return (
            self._flight is not None
            or self._ended is not None
            or self._auto_left > 0
            or self._replay is not None
            or self._pending > 0
        )

    def device_status(self) -> InputStatus:
        """The device's status (never raises: a failing device reports disconnected)."""
        return device_status(self.device)

    def tick(self) -> FrameState:
        """One physics step (module docstring); returns the frame it published."""
        frame = self._tick(publish=True, cpu=True)
        assert frame is not None
        return frame

    def step(self) -> None:
        """One physics step, exactly :meth:`tick`, but the frame is built only when ``on_frame``
        is due (:attr:`latest` builds it on demand): for headless runs that step the loop from
        the thread that reads it (the simulated demonstrations), not for a running loop.  It
        records the tick's wall time but not its CPU time (``stats.tick_cpu``): the thread's
        CPU clock is a system call (4-5 us on this machine's VM, two per tick), a quarter of a
        headless tick."""
        self._tick(publish=False, cpu=False)

    def _tick(self, publish: bool, cpu: bool, defer: bool = False) -> FrameState | None:
        """A tick; the frame is built if ``publish`` or ``on_frame`` is due.  ``cpu``: record
        the thread's CPU time of the tick, and keep the last built frame as :attr:`latest`
        when this tick builds none (the running loop); without it (:meth:`step`) ``latest``
        is built on demand.  ``defer``: the record of a throw that ends here is built by
        :meth:`_between_ticks`, which the caller runs next."""
        started = time.perf_counter()
        started_cpu = time.thread_time() if cpu else 0.0
        self._defer = defer
        if not self._commands.empty():
            self._apply_commands()
        t = self._t
        self._maybe_auto_throw(t)
        frame = None
        if self._replay is not None:
            frame = self._tick_replay(t)
        else:
            self._hand_prev = self._hand
            self._update_arm(t)
            if self._world is None:
                self._update_ball(t)
            else:
                self._update_world(t)
        due = self.on_frame is not None and (
            t >= self._next_frame_t - 1e-9
            or (self._input_since_frame and t >= self._last_input_frame_t + INPUT_FRAME_GAP - 1e-9)
        )
        if frame is None and (publish or due):
            frame = self._frame(t)
        if frame is not None or not cpu:
            self._latest = frame
            self._latest_t = t
        if due:
            if t >= self._next_frame_t - 1e-9:
                self._next_frame_t += self._frame_period
            if self._next_frame_t <= t or self._input_since_frame:
                # fell behind (a stall), or a frame for a new input: restart the timeline
                self._next_frame_t = t + self._frame_period
            if self._input_since_frame:
                self._last_input_frame_t = t
            self._input_since_frame = False
            self.on_frame(frame)  # type: ignore[misc]
        self._t = t + self.dt
        if isinstance(self.clock, SimClock):
            self.clock.sleep_until(self._t)
        self.stats.ticks += 1
        self.stats.tick_cost.append(time.perf_counter() - started)
        if cpu:
            self.stats.tick_cpu.append(time.thread_time() - started_cpu)
        return frame

    def run_until_idle(self, max_time: float | None = None) -> None:
        """Tick until no throw, series, replay or command is pending (or ``max_time`` seconds
        of loop time have passed).  With a :class:`SimClock` this runs as fast as possible."""
        end = math.inf if max_time is None else self._t + float(max_time)
        self._run(lambda: not self.busy or self._t >= end)

    def run_for(self, duration: float) -> None:
        """Tick for ``duration`` seconds of loop time."""
        end = self._t + float(duration)
        self._run(lambda: self._t >= end - 1e-12)

    def start(self, *, realtime: bool = False) -> None:
        """Run the loop in a background thread until :meth:`stop`.

        ``realtime=True`` asks the OS to schedule that thread ``SCHED_FIFO`` at
        :data:`REALTIME_PRIORITY` (Linux; needs root, ``CAP_SYS_NICE`` or an ``RLIMIT_RTPRIO``
        allowance), so it gets a core as soon as a deadline comes even when a browser rendering
        on the CPU keeps both cores busy.  The thread sleeps between ticks (a tick is well
        under its period), so it cannot starve the machine.  When the OS refuses, the loop runs
        at normal priority; :attr:`LoopStats.scheduling` says which.
        """
        if self._thread is not None and self._thread.is_alive():
            return
        self._stop.clear()
        self._thread = threading.Thread(
            target=self._run_thread, args=(realtime,), name="vrcatch-control", daemon=True
        )
        self._thread.start()

    def _run_thread(self, realtime: bool) -> None:
        self.stats.scheduling = request_realtime() if realtime else "normal"
        self._run(self._stop.is_set, tick=self._guarded_tick)

    def _guarded_tick(self) -> None:
        """A tick of the background thread: an error abandons the throw or replay in progress
        and is reported (panel message, ``stats.tick_errors``) instead of ending the thread.
        With an ``on_frame`` consumer the frame is built only when it is due (scene_hz of the
        physics_hz ticks: the loop process's, docs/performance.md)."""
        try:
            self._tick(publish=self.on_frame is None, cpu=True, defer=True)
            self._between_ticks()
        except Exception as exc:
            self.stats.tick_errors += 1
            self._flight = None
            self._ended = None
            self._replay = None
            self.stats.last_tick_error = f"{type(exc).__name__}: {exc}"
            self._message = f"tick failed ({self.stats.last_tick_error}); throw abandoned"
            _log.exception("control loop tick failed")

    def _paced_tick(self) -> None:
        """A tick of :meth:`run_until_idle` / :meth:`run_for`, then the work between ticks."""
        self._tick(publish=True, cpu=True, defer=True)
        self._between_ticks()

    def _between_ticks(self) -> None:
        """After a tick of a paced loop, one job at most (a slow host spreads them over several
        gaps): the record of the throw that ended in it; else a garbage collection that is due
        while automatic collection is off; else, when the loop is idle, the next throw drawn.
        Its CPU time goes to ``stats.between_cpu``."""
        ended = self._ended
        draw = self._drawn is None and self._flight is None and self._replay is None
        collect = not gc.isenabled() and _garbage_due() >= 0
        if ended is None and not collect and not draw:
            return
        started = time.thread_time()
        if ended is not None:
            try:
                self._record(*ended)
            finally:  # only now: the loop reads as busy until the record is on disk
                self._ended = None
        elif collect:
            collect_garbage_if_due()
        else:
            try:
                self._drawn = self._draw_throw()
            except Exception as exc:  # raised again by the launch that needs this throw
                self._drawn = exc
        self.stats.between_cpu.append(time.thread_time() - started)

    def stop(self, timeout: float = 2.0) -> None:
        """Stop the background thread (the throw in flight is abandoned, not recorded)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout)
            self._thread = None

    def wait_idle(self, timeout: float) -> bool:
        """Block (real time) until the running loop is idle; False on timeout."""
        return wait_until(lambda: not self.busy, timeout)

    # ------------------------------------------------------------------ scheduling
    def _run(self, done: Callable[[], bool], tick: Callable[[], object] | None = None) -> None:
        """Ticks on deadlines t0 + k * dt of the clock, each followed by the work between ticks
        (module docstring)."""
        tick = self._paced_tick if tick is None else tick
        clock = self.clock
        t0 = clock.now()
        self._t = t0
        self.stats.started_at = t0
        k = 0
        while not done():
            tick()
            k += 1
            deadline = t0 + k * self.dt
            late = clock.now() - deadline
            if late > self.stats.max_lateness:
                self.stats.max_lateness = late
            if late > MAX_CATCHUP_TICKS * self.dt:
                skip = int(late / self.dt)
                k += skip
                self.stats.dropped_ticks += skip
                deadline = t0 + k * self.dt
            self._t = deadline
            self._sleep_until_due(clock, deadline)

    def _sleep_until_due(self, clock: Clock, deadline: float) -> None:
        """Sleep until the next tick's ``deadline``.  On the real clock, with a device the loop
        can wait on (:class:`~vrcatch_web.inputs.base.WaitsForSamples`: the loop process's
        link), the sleep ends as soon as a new sample can be read, and the tick runs then, for
        its own loop time: a move does not wait for the tick grid.  The loop is never more
        than one tick ahead of the clock: the wait starts at the loop time of the tick before."""
        wait = getattr(self.device, "wait_for_sample", None)
        if wait is None or not isinstance(clock, RealClock):
            clock.sleep_until(deadline)
            return
        clock.sleep_until(deadline - self.dt)
        remaining = deadline - clock.now()
        if remaining <= 0:
            return
        try:
            if wait(remaining):
                return
        except Exception:  # a failing device is reported by the tick's read
            pass
        clock.sleep_until(deadline)

    # ------------------------------------------------------------------ commands
    def _apply_commands(self) -> None:
        while True:
            try:
                command = self._commands.get_nowait()
            except queue.Empty:
                return
            try:
                self._apply(command)
            finally:
                with self._pending_lock:
                    self._pending -= 1

    def _apply(self, command: Any) -> None:
        if isinstance(command, ThrowCommand):
            if self._flight is None and self._replay is None:
                self._launch(command, self._t)
        elif isinstance(command, AutoThrow):
            self._auto_left = command.n
            self._auto_pause = float(command.pause)
            self._auto_next_t = self._t
        elif isinstance(command, StopAuto):
            self._auto_left = 0
            self._auto_next_t = math.inf
        elif isinstance(command, SetTimeScale):
            self.time_scale = float(command.value)
        elif isinstance(command, SetCatchWith):
            if self._world is not None and command.value != "gripper":
                self._message = "physics mujoco: the fingers catch (catch with gripper)"
            else:
                self.catch_with = command.value
        elif isinstance(command, SetRecorder):
            self.recorder = command.recorder
            self._next_id = int(command.next_id)
            self.stats.recorder_error = ""
        elif isinstance(command, SetWorkspaceMap):
            self.workspace_map = command.workspace_map
            self._ik_key = None
        elif isinstance(command, SetDevice):
            self.device = command.device
            self._ik_key = None
        elif isinstance(command, SetPolicy):
            self.policy = command.policy
            self._ik_key = None
        elif isinstance(command, Replay):
            if self._flight is None:
                self._replay = (command.record, self._t)
        elif isinstance(command, ResetCounters):
            self.counters = dict.fromkeys(self.counters, 0)
            self.counter_resets += 1
        else:
            raise ValueError(f"unknown command {command!r}")

    def _maybe_auto_throw(self, t: float) -> None:
        idle = self._flight is None and self._replay is None
        if self._auto_left > 0 and idle and t >= self._auto_next_t:
            if not self._operator_ready(t) and t < self._auto_next_t + READY_MAX_WAIT:
                return
            self._auto_left -= 1
            self._launch(ThrowCommand(), t)
            self._auto_next_t = math.inf

    def _operator_ready(self, t: float) -> bool:
        """The device's operator is ready for the next ball (True for a device that does not
        say: a human operator chooses the pause)."""
        ready_at = getattr(self.device, "ready_at", None)
        if not callable(ready_at):
            return True
        try:
            return t >= float(ready_at())
        except Exception:  # a device's bug must not stop the series
            return True

    # ------------------------------------------------------------------ arm
    def _read_device(self) -> tuple[np.ndarray | None, np.ndarray | None, bool]:
        """Hand position and orientation in the robot frame, and the grip."""
        try:
            sample = self.device.read()
        except Exception as exc:  # a failing device: keep the arm where it is, say why
            self._read_error = f"input {getattr(self.device, 'spec', '?')}: {exc}"
            return None, None, self._grip
        self._read_error = ""
        self._last_sample = sample
        if sample is None:
            return None, None, False
        grip = bool(sample.grip_closed)
        position = sample.position
        try:
            if type(position) is not np.ndarray or position.dtype != np.float64:
                position = np.asarray(position, dtype=float)
            # (3,) finite, tested on floats: np.isfinite costs more than the rest of the read
            if position.shape != (3,) or not all(map(math.isfinite, position.tolist())):
                raise ValueError(
                    f"position {np.asarray(position).tolist()!r} is not 3 finite numbers"
                )
            orientation = sample.orientation
            if sample.frame == "tracker" and self.workspace_map is not None:
                position = self.workspace_map.apply(position)
                if orientation is not None:
                    orientation = self.workspace_map.apply_rotation(orientation)
        except (ValueError, TypeError) as exc:  # the arm holds, the panel says why
            self._read_error = f"input {getattr(self.device, 'spec', '?')}: sample refused ({exc})"
            return None, None, grip
        return position, orientation, grip

    def _solve(
        self, target: np.ndarray, orientation: np.ndarray | None
    ) -> tuple[np.ndarray | None, bool, str]:
        """Joints for the tcp at ``target``: (q or None to hold, reachable, message)."""
        q = kinematics.ik_position(target, self._q, orientation=orientation, model=self.model)
        if not math.isnan(q[0]):  # (math: numpy's isnan of a scalar costs a microsecond)
            return q, True, ""
        # Outside: the arm goes to the reachable point world.gripper_target picks for it (the
        # rule of the autonomous mode too); the IK above failed, so project directly.
        projected = world.project_to_workspace(target, self.scenario)
        if not math.isnan(projected[0]):
            q = kinematics.ik_position(projected, self._q, model=self.model)
            if not math.isnan(q[0]):
                return q, False, "hand outside the workspace: arm at the nearest reachable point"
        return None, False, "hand outside the workspace: arm holds its last reachable pose"

    def _update_arm(self, t: float) -> None:
        flight = self._flight
        if self.policy is not None:
            # the arm ignores the device, but it is still read: its last sample stays current,
            # and a device that is sent its samples (the loop process's link to the app) takes
            # them, so that its sender never blocks and the hand takes over from the newest
            self._read_device()
        if self._world is not None and self.policy is not None:
            self._policy_goal(flight)
            return
        if self.policy is not None and flight is not None and flight.target is not None:
            target, orientation, grip = flight.target, None, True
        elif self.policy is not None:
            target, orientation, grip = None, None, self._held_offset is not None
        else:
            target, orientation, grip = self._read_device()
        if grip != self._grip:
            self._input_since_frame = True
        self._grip = grip
        self._hand = target
        tcp0 = self._tcp
        if target is not None:
            key = target.tobytes() + (b"" if orientation is None else orientation.tobytes())
            if key != self._ik_key:
                try:
                    result = self._solve(target, orientation)
                except ValueError as exc:  # the input's orientation is no rotation: refused
                    spec = getattr(self.device, "spec", "?")
                    result = (None, True, f"input {spec}: hand orientation refused ({exc})")
                self._ik_key = key
                self._input_since_frame = True
                self._ik_result = result
                self.stats.ik_solves += 1
            q, reachable, message = self._ik_result
            self._hand_reachable = reachable
            self._message = message
            if self._world is not None:
                if q is not None:
                    self._q_goal = q  # MuJoCo's arm moves towards it (_update_world)
            # (float lists compare like np.array_equal: -0.0 == 0.0; q is never NaN here)
            elif q is not None and q is not self._q and q.tolist() != self._q.tolist():
                self._q = q
                pose = kinematics.fk_tcp(q, self.model)
                self._tcp = pose[:3, 3].copy()
                self._tcp_rot = pose[:3, :3].copy()
        else:
            self._hand_reachable = True
            self._message = (
                "autonomous: waiting for a throw" if self.policy is not None else self._read_error
            )
        self._tcp_prev = tcp0

    def _policy_goal(self, flight: _Flight | None) -> None:
        """The robot alone in MuJoCo: the arm's goal is the plan's joints (facing the ball),
        the fingers close on the plan's time; between throws it holds, closed on a ball it
        caught."""
        self._hand = None
        self._hand_reachable = True
        if flight is None:
            self._grip = self._held_last
            self._message = "autonomous: waiting for a throw"
            return
        if flight.plan_q is not None:
            self._q_goal = flight.plan_q
            self._message = ""
        else:
            self._message = "autonomous: no catch plan for this throw (out of play)"
        self._grip = flight.t >= flight.close_time

    # ------------------------------------------------------------------ ball
    def _launch(self, command: ThrowCommand, t: float) -> None:
        sc = self.scenario
        start = sc.start.copy() if command.start is None else command.start
        if command.velocity is None:
            drawn = self._draw_throw() if self._drawn is None else self._drawn
            self._drawn = None
            if isinstance(drawn, Exception):
                raise drawn
            velocity, seed = drawn
        else:
            velocity = command.velocity
            seed = 0 if command.seed is None else int(command.seed)
        if command.start is None and command.velocity is None:
            enters = True  # drawn from the start by the C3 filter: it enters the workspace
        else:
            enters = bool(world.trajectory_enters_workspace(start, velocity, sc))
        target = None
        if self.policy is not None:
            try:
                target = _call_policy(self.policy, start, velocity)
            except Exception as exc:
                self._message = f"policy failed: {exc}"
        self._flight = _Flight(
            throw_id=self._next_id,
            seed=seed,
            start=np.array(start, dtype=float),
            velocity=np.array(velocity, dtype=float),
            launch_t=t,
            time_scale=self.time_scale,
            enters_workspace=enters,
            autonomous=self.policy is not None,
            catch_with="gripper" if self.policy is not None else self.catch_with,
            target=target,
            p=np.array(start, dtype=float),
            v=np.array(velocity, dtype=float),
            input_spec=str(getattr(self.device, "spec", "")),
        )
        self._next_id += 1
        self._ball, self._held_offset, self._ball_vel = None, None, None
        if self._world is not None:
            self._launch_world(self._flight)
        if isinstance(self.device, ObservesThrows) and self.policy is None:
            self.device.observe_throw(self._flight.start.copy(), self._flight.velocity.copy(), t)

    def _draw_throw(self) -> tuple[np.ndarray, int]:
        """The next throw of the loop's ``rng`` from the scenario's start: (velocity, seed)."""
        throws = world.sample_throws(self.rng, 1, self.scenario, require_reachable=True)
        return np.array(throws.velocity[0]), int(throws.seeds[0])

    def _launch_world(self, flight: _Flight) -> None:
        """Physics "mujoco": the ball into the world, slowed as the throw's time scale says;
        the robot alone plans its catch from where the arm is."""
        world_ = self._world
        world_.set_time_scale(flight.time_scale)
        world_.launch(flight.start, flight.velocity)
        self._held_last = False
        if flight.target is not None:
            from vrcatch_web import physics_mujoco

            q, close = physics_mujoco.catch_plan(
                flight.start, flight.velocity, flight.target[None], self.scenario, home_q=self._q
            )
            if not np.isnan(q[0, 0]):
                flight.plan_q = q[0]
                flight.close_time = float(close[0])

    def _update_world(self, t: float) -> None:
        """Physics "mujoco": one tick of the world (module docstring); the throw's verdicts."""
        world_, flight, sc = self._world, self._flight, self.scenario
        ball0, tcp0 = world_.ball, self._tcp
        world_.step(self._q_goal, self._grip)
        self._q = world_.q
        pose = world_.tcp_pose()
        self._tcp, self._tcp_rot, self._tcp_prev = pose[:3, 3].copy(), pose[:3, :3].copy(), tcp0
        self._gap = world_.gap
        ball1 = world_.ball
        on_floor = world_.on_floor()
        # held this tick: closed, both fingers touched, the ball over both faces, off the floor
        # (the batch's rule, physics_mujoco.physical_verdicts; the throw ends at the floor)
        self._holding = bool(
            self._grip and world_.touch.all() and not on_floor and world_.ball_over_faces(pose)
        )
        if flight is None:  # after a throw: the ball stays in the world until it has rested
            if self._ball is not None:
                self._ball = ball1
                if not on_floor:
                    self._rest_until = math.inf
                elif self._rest_until == math.inf:
                    self._rest_until = t + _REST_TIME
                elif t >= self._rest_until:
                    world_.park_ball()
                    self._ball = None
            return
        h = world_.tick
        if (
            flight.sphere_t is None
            and self._grip
            and self._may_touch(ball0, ball1, tcp0, self._tcp)
        ):
            caught, fraction = world.grasp_test(
                ball0, ball1, tcp0, self._tcp, np.bool_(True), sc.detection_radius
            )
            if bool(caught) and fraction <= world.landing_fraction(ball0, ball1, sc):
                flight.sphere_t = flight.t + float(fraction) * h
                flight.sphere_tcp = world.lerp(tcp0, self._tcp, float(fraction))
        flight.t += h
        flight.p, flight.v = ball1, world_.ball_velocity
        if self._holding:
            if flight.hold_ticks == 0:  # the hold began with this tick
                flight.hold_start, flight.hold_tcp = flight.t - h, tcp0.copy()
            flight.hold_ticks += 1
        else:
            flight.hold_ticks = 0
        self._record_sample(flight)
        need = max(1, math.ceil(self._hold_need / h - 1e-9))
        held = flight.hold_ticks >= need
        if held or on_floor or flight.t >= sc.max_flight_time + self._hold_need:
            self._finish_world(flight, held, t)

    def _finish_world(self, flight: _Flight, held: bool, t: float) -> None:
        """End a throw in MuJoCo: the physical verdict is the outcome; the catch point is the
        sphere rule's catch (where the paper's gripper would have caught it) or, without one,
        where the hold began; both verdicts go in the record's ``extra``."""
        sphere = flight.sphere_t is not None
        verdicts = {
            "physics": "mujoco",
            "sphere_caught": sphere,
            "physical_caught": held,
            "sphere_t": flight.sphere_t,
            "sphere_tcp": None if flight.sphere_tcp is None else flight.sphere_tcp.tolist(),
            "hold_start": flight.hold_start if held else None,
        }
        self._held_last = held
        self._ball = flight.p.copy()
        self._rest_until = math.inf
        self._world.set_time_scale(1.0)
        if held:
            catch_t, catch_tcp = (
                (flight.sphere_t, flight.sphere_tcp)
                if sphere
                else (flight.hold_start, flight.hold_tcp)
            )
            self._finish(flight, "caught", catch_t, catch_tcp, t, verdicts)
        else:
            outcome = "missed" if flight.enters_workspace else "unreachable"
            self._finish(flight, outcome, None, None, t, verdicts)

    def _update_ball(self, t: float) -> None:
        flight = self._flight
        sc = self.scenario
        if flight is None:
            self._update_loose_ball(t)
            return
        h = self.dt * flight.time_scale
        p1, v1 = self._flight_step(flight.p, flight.v, h)
        # the detection sphere's centre at the start and the end of the step
        if flight.catch_with == "hand":
            tcp0, tcp1 = self._hand_prev, self._hand
            if tcp0 is None:  # the hand's first sample: it has not moved yet
                tcp0 = tcp1
        else:
            tcp0, tcp1 = self._tcp_prev, self._tcp
        caught = False
        if tcp1 is not None and self._grip and self._may_touch(flight.p, p1, tcp0, tcp1):
            caught, fraction = world.grasp_test(
                flight.p, p1, tcp0, tcp1, np.bool_(self._grip), sc.detection_radius
            )
            caught = caught and fraction <= world.landing_fraction(flight.p, p1, sc)
        if bool(caught):
            f = float(fraction)
            ball_c = world.lerp(flight.p, p1, f)
            tcp_c = world.lerp(tcp0, tcp1, f)
            flight.t += f * h
            flight.p = ball_c
            # the hand where it was at the catch instant, as the ball and the tcp are: at the
            # tick's end, its last step over part of a tick read as a speed 1/f times its own
            hand_c = None
            if self._hand is not None and self._hand_prev is not None:
                hand_c = world.lerp(self._hand_prev, self._hand, f)
            self._record_sample(flight, hand=hand_c)
            self._held_by = flight.catch_with
            self._held_offset = ball_c - tcp_c
            self._ball = tcp1 + self._held_offset
            self._finish(flight, "caught", flight.t, tcp_c, t)
            return
        flight.p, flight.v, flight.t = p1, v1, flight.t + h
        self._record_sample(flight)
        landed = float(p1[2]) - sc.ball_radius <= sc.floor_z
        if landed or flight.t >= sc.max_flight_time:
            outcome = "missed" if flight.enters_workspace else "unreachable"
            self._ball = p1.copy()
            self._ball[2] = max(p1[2], sc.floor_z + sc.ball_radius)
            self._rest_until = t + _REST_TIME
            self._finish(flight, outcome, None, None, t)

    def _flight_step(self, p: np.ndarray, v: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
        """:func:`world.flight_step` of one ball over ``h`` seconds.  Without drag its closed
        form in Python floats -- the same operations in the same order, so the same bits
        (tests/test_control.py) -- as numpy's per-call overhead is most of a tick's physics."""
        if self._half_gravity is None:
            return world.flight_step(p, v, h, self.scenario)
        (px, py, pz), (vx, vy, vz) = p.tolist(), v.tolist()
        (ax, ay, az), (gx, gy, gz) = self._half_gravity, self._gravity
        return (
            np.array(
                [px + vx * h + ax * h * h, py + vy * h + ay * h * h, pz + vz * h + az * h * h]
            ),
            np.array([vx + gx * h, vy + gy * h, vz + gz * h]),
        )

    def _may_touch(
        self, ball0: np.ndarray, ball1: np.ndarray, tcp0: np.ndarray, tcp1: np.ndarray
    ) -> bool:
        """False only if the ball centre cannot come within the detection radius of the tcp
        during the step (then :func:`world.grasp_test` says "no catch" too): their distance
        never drops below the start distance minus both moves.  The 1 um margin is far above
        rounding, so every step the swept test could catch in is handed to it."""
        (bx, by, bz), (cx, cy, cz) = ball0.tolist(), tcp0.tolist()
        (ux, uy, uz), (wx, wy, wz) = ball1.tolist(), tcp1.tolist()
        reach = (
            self.scenario.detection_radius
            + 1e-6
            + math.sqrt((ux - bx) ** 2 + (uy - by) ** 2 + (uz - bz) ** 2)
            + math.sqrt((wx - cx) ** 2 + (wy - cy) ** 2 + (wz - cz) ** 2)
        )
        return (bx - cx) ** 2 + (by - cy) ** 2 + (bz - cz) ** 2 <= reach * reach

    def _update_loose_ball(self, t: float) -> None:
        """A caught ball rides with the closed gripper; released, it falls (display only)."""
        sc = self.scenario
        if self._held_offset is not None:
            if self._grip:
                anchor = self._hand if self._held_by == "hand" else self._tcp
                if anchor is not None:  # a hand without a sample leaves the ball where it is
                    self._ball = anchor + self._held_offset
                return
            self._held_offset = None
            self._ball_vel = np.zeros(3)
        if self._ball is not None and self._ball_vel is not None:
            p1, v1 = self._flight_step(self._ball, self._ball_vel, self.dt)
            if p1[2] - sc.ball_radius <= sc.floor_z:
                p1[2] = sc.floor_z + sc.ball_radius
                self._ball_vel = None
                self._rest_until = t + _REST_TIME
            else:
                self._ball_vel = v1
            self._ball = p1
        elif self._ball is not None and t >= self._rest_until:
            self._ball = None

    def _record_sample(self, flight: _Flight, hand: np.ndarray | None = None) -> None:
        """Append the flight's sample now (``hand``: the hand's position, if not this tick's)."""
        s = flight.series
        s["t"].append(flight.t)
        s["ball"].append(flight.p.copy())
        if hand is None:
            hand = np.full(3, np.nan) if self._hand is None else self._hand.copy()
        s["hand"].append(hand)
        s["grip"].append(self._grip)
        s["q"].append(self._q.copy())
        sample = self._last_sample
        if sample is not None and sample.source and not flight.autonomous:
            flight.sources[sample.source] = flight.sources.get(sample.source, 0) + 1

    def _finish(
        self,
        flight: _Flight,
        outcome: str,
        catch_time: float | None,
        catch_tcp: np.ndarray | None,
        t: float,
        physics: dict[str, Any] | None = None,
    ) -> None:
        """End the throw: record and count it now or, in a deferring tick, right after the
        tick (:meth:`_between_ticks`)."""
        if self._auto_left > 0:
            self._auto_next_t = t + self._auto_pause
        ended = (flight, outcome, catch_time, catch_tcp, physics)
        if self._defer:
            self._ended = ended  # before the flight goes: the loop stays busy until recorded
        else:
            self._record(*ended)
        self._flight = None  # last: the loop reads as busy until the record is on disk

    def _record(
        self,
        flight: _Flight,
        outcome: str,
        catch_time: float | None,
        catch_tcp: np.ndarray | None,
        physics: dict[str, Any] | None,
    ) -> None:
        """The ended throw's record to ``last_record``, the recorder and ``on_throw_end``, then
        the throw counted: a throw the counters show has its record (a loop process sends its
        record before the next frame, which carries the counters)."""
        try:
            s = flight.series
            record = ThrowRecord(
                id=flight.throw_id,
                seed=flight.seed,
                start=flight.start,
                velocity=flight.velocity,
                outcome=outcome,  # type: ignore[arg-type]
                catch_time=catch_time,
                catch_tcp=None if catch_tcp is None else np.asarray(catch_tcp, dtype=float),
                time_scale=flight.time_scale,
                series={
                    "t": np.asarray(s["t"], dtype=float),
                    "ball": np.asarray(s["ball"], dtype=float).reshape(-1, 3),
                    "hand": np.asarray(s["hand"], dtype=float).reshape(-1, 3),
                    "grip": np.asarray(s["grip"], dtype=bool),
                    "q": np.asarray(s["q"], dtype=float).reshape(-1, 6),
                },
                extra={
                    "enters_workspace": flight.enters_workspace,
                    **({} if flight.target is None else {"target": flight.target.tolist()}),
                    **({"input_sources": dict(flight.sources)} if flight.sources else {}),
                    **(physics or {}),
                },
                controller="policy" if flight.autonomous else "operator",
                input=flight.input_spec,
                simulated=input_is_simulated(flight.input_spec),
                catch_with=flight.catch_with,  # type: ignore[arg-type]
            )
            self.last_record = record
            if self.recorder is not None:
                try:
                    self.recorder.append(record)
                    self.stats.recorder_error = ""
                except Exception as exc:  # disk full, lock lost: say so, keep running
                    self.stats.recorder_error = f"recording throw {record.id} failed: {exc}"
            if self.on_throw_end is not None:
                self.on_throw_end(record)
        finally:
            self.counters[outcome] += 1
            self.counters["throws"] += 1

    # ------------------------------------------------------------------ replay
    def _tick_replay(self, t: float) -> FrameState:
        record, started = self._replay  # type: ignore[misc]
        series = record.series
        times = np.asarray(series["t"], dtype=float)
        scale = float(getattr(record, "time_scale", 1.0) or 1.0)
        elapsed = (t - started) * scale
        if times.size == 0 or elapsed > times[-1] + 0.5:
            self._replay = None
            return self._frame()
        i = int(np.clip(np.searchsorted(times, elapsed), 0, times.size - 1))
        q = np.asarray(series["q"][i], dtype=float)
        hand = np.asarray(series["hand"][i], dtype=float)
        if not np.all(np.isfinite(q)):
            # a record without joints (batched demonstrations): follow the recorded hand
            q_hand = (
                kinematics.ik_position(hand, self._q, model=self.model)
                if np.all(np.isfinite(hand))
                else self._q
            )
            q = np.asarray(q_hand if np.all(np.isfinite(q_hand)) else self._q, dtype=float)
        pose = kinematics.fk_tcp(q, self.model)
        caught = record.outcome == "caught" and elapsed >= times[-1]
        ball = np.asarray(series["ball"][i], dtype=float)
        if caught:
            ball = pose[:3, 3] + (ball - np.asarray(record.catch_tcp, dtype=float))
        return FrameState(
            t=t,
            q=q,
            tcp=pose[:3, 3],
            grip_closed=bool(series["grip"][i]),
            hand=hand if np.all(np.isfinite(hand)) else None,
            hand_reachable=True,
            ball=ball,
            ball_caught=caught,
            throw_id=int(record.id),
            counters=dict(self.counters),
            tcp_rotation=pose[:3, :3],
            mode="replay",
            message=f"replaying throw {record.id} ({record.outcome})",
        )

    def _frame(self, t: float | None = None) -> FrameState:
        flight = self._flight
        sample = self._last_sample if self.policy is None else None
        ball = flight.p.copy() if flight is not None else self._ball
        return FrameState(
            t=self._t if t is None else t,
            q=self._q.copy(),
            tcp=self._tcp.copy(),
            grip_closed=self._grip,
            hand=None if self._hand is None else self._hand.copy(),
            hand_reachable=self._hand_reachable,
            ball=None if ball is None else np.array(ball),
            ball_caught=self._held_offset is not None or self._holding,
            throw_id=None if flight is None else flight.throw_id,
            counters=dict(self.counters),
            tcp_rotation=self._tcp_rot.copy(),
            mode="flight" if flight is not None else "idle",
            message=self._message,
            autonomous=self.policy is not None,
            catch_with=self.catch_with,
            sample_time=math.nan if sample is None else float(sample.timestamp),
            built_at=time.monotonic(),
            physics=self.scenario.physics,
            finger_gap=self._gap,
        )
