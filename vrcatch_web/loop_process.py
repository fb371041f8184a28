"""The control loop in a process of its own, so that its ticks never wait for the web app's GIL.

In one process, the 240 Hz :class:`~vrcatch_web.control.ControlLoop` thread shares Python's GIL
with the viser server, the scene thread, the panel and training.  When a browser renders on the
same cores, one of those threads can be pushed off its core while it holds the GIL, and the loop
waits for it (10-35 ms stalls, about 1 % of ticks dropped: docs/performance.md).  A
:class:`LoopProcess` runs the same :class:`~vrcatch_web.control.ControlLoop` in a child process
(``multiprocessing`` *spawn*: no threads are forked) and gives the app the surface it used:
:meth:`~LoopProcess.submit`, :attr:`~LoopProcess.latest`, :attr:`~LoopProcess.busy`,
:meth:`~LoopProcess.wait_idle`, :attr:`~LoopProcess.stats`, :attr:`~LoopProcess.counters`,
:attr:`~LoopProcess.last_record`, :attr:`~LoopProcess.last_sample`,
:meth:`~LoopProcess.device_status`, :meth:`~LoopProcess.start` / :meth:`~LoopProcess.stop`.

The cut keeps the one-way flow (three pipes, each one way)::

    app process                                   loop process
    input device --pump thread-- hand pipe ---->  LinkedDevice.read (in the tick)
    panel: submit(command) ----- command pipe ->  command reader (main) -> ControlLoop.submit
    scene.on_frame, recorder  <- out pipe ------  sender thread <- on_frame / finished throws
    (receiver thread)                             (the tick only queues; it never blocks on I/O)

* The input device stays in the app (the mouse needs the viser server; the PATRIOT's port, the
  Calibrate tab and the panel's device controls stay where they were).  A pump thread reads it
  at the physics rate, and at once when the device signals a new sample (WebXR poses, mouse
  drags, PATRIOT records: ``SignalsSamples``), and sends each *changed* sample; the loop reads
  the newest one.
* Finished throws come back to the app, which writes them to the session and then draws their
  markers, in that order.  Frames carry the loop's state captured in the tick, and every message
  travels on one ordered pipe, so when :attr:`busy` turns False the throw that just ended is
  already on disk (as with the in-process loop).
* The loop process asks for ``SCHED_FIFO`` (``start(realtime=True)``) for *all* its threads:
  the threads it creates inherit its policy.  That is safe there and not in the app process:
  they only tick, queue and pickle (a tick is a fraction of its period and the threads sleep in
  between), while the app process also trains networks.
* Python's automatic garbage collection is off in the loop process (after ``gc.freeze()``);
  the loop collects in its gaps between ticks, as collections fall due, so that none lands in
  a tick (:func:`vrcatch_web.control.collect_garbage_if_due`).
* If the app process dies, the loop process sees its command pipe close and exits; if the loop
  process dies, :attr:`stats` says so (``tick_errors``, ``last_tick_error``) and the app keeps
  running; with ``restart=True`` (the app's) a new loop process takes its place.
* Ctrl-C reaches the loop process too (one process group); it ignores SIGINT and is stopped by
  the app through the command pipe.

A command the child cannot receive (a policy that does not pickle) is refused at
:meth:`~LoopProcess.submit` with a ``ValueError``.
"""

from __future__ import annotations

import collections
import contextlib
import dataclasses
import gc
import importlib
import itertools
import logging
import math
import multiprocessing
import os
import pickle
import queue
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from multiprocessing.connection import Connection
from typing import Any

import numpy as np

from vrcatch_web import control, world
from vrcatch_web import loop_messages as msg
from vrcatch_web.inputs.base import (
    HandSample,
    InputDevice,
    InputStatus,
    ObservesThrows,
    SampleSignal,
    SignalsSamples,
)
from vrcatch_web.sessions import ThrowRecord

__all__ = ["SWITCH_INTERVAL", "LinkedDevice", "LoopProcess", "LoopState"]

_log = logging.getLogger(__name__)

#: thread switch interval in both processes, seconds (Python's default is 0.005): a thread that
#: wants the GIL waits at most this long for the one holding it
SWITCH_INTERVAL = 0.0005
#: seconds the app waits for the loop process to start (imports) or to stop
START_TIMEOUT = 60.0
STOP_TIMEOUT = 5.0
#: at most this many hand messages are drained per read (the pump sends at the physics rate)
_MAX_DRAIN = 64
#: commands that set a state of the loop: the last of each kind is sent to a restarted loop
STICKY_COMMANDS = (
    control.SetTimeScale,
    control.SetCatchWith,
    control.SetWorkspaceMap,
    control.SetPolicy,
)


@dataclass(frozen=True)
class LoopState:
    """The loop's state, captured in the tick that published a frame."""

    #: commands the loop process has handed to its loop so far
    received: int
    busy: bool
    time_scale: float
    ticks: int
    dropped_ticks: int
    max_lateness: float
    ik_solves: int
    tick_errors: int
    last_tick_error: str
    scheduling: str
    started_at: float | None
    #: loop time of the tick that published the frame (its deadline on the loop's timeline)
    t: float
    #: the loop clock's reading at that moment (``published_at - t``: how late the tick ran)
    published_at: float


def _state(loop: control.ControlLoop, received: int, t: float) -> LoopState:
    """Read ``received`` before ``loop.busy``: a command counted as received is already in the
    loop's queue (the command reader submits, then counts), so ``busy`` covers it."""
    s = loop.stats
    return LoopState(
        received=received,
        busy=loop.busy,
        time_scale=loop.time_scale,
        ticks=s.ticks,
        dropped_ticks=s.dropped_ticks,
        max_lateness=s.max_lateness,
        ik_solves=s.ik_solves,
        tick_errors=s.tick_errors,
        last_tick_error=s.last_tick_error,
        scheduling=s.scheduling,
        started_at=s.started_at,
        t=t,
        published_at=loop.clock.now(),
    )


# --------------------------------------------------------------------------- hand link
def _sample_signal(device: InputDevice) -> SampleSignal | None:
    """The device's sample signal if it has one (:class:`SignalsSamples`), else None: the pump
    then polls it at the physics rate."""
    if isinstance(device, SignalsSamples) and isinstance(device.sample_signal, SampleSignal):
        return device.sample_signal
    return None


def _sample_message(sample: HandSample | None) -> msg.SampleMessage | msg.NoSample:
    """A hand sample as plain values (cheap to pickle; the pump skips exact repeats)."""
    if sample is None:
        return msg.NoSample()
    position = tuple(np.asarray(sample.position, dtype=float).reshape(-1).tolist())
    orientation = (
        None
        if sample.orientation is None
        else tuple(np.asarray(sample.orientation, dtype=float).reshape(-1).tolist())
    )
    timestamp = float(sample.timestamp)
    return msg.SampleMessage(
        position, bool(sample.grip_closed), orientation, sample.frame, timestamp, sample.source
    )


class LinkedDevice:
    """The loop process's side of the app's input device: the newest sample the pump sent.

    ``read`` never blocks: it drains the hand pipe and keeps the newest message.  A read the app
    saw fail is raised again here, so the loop reports it as it would for the device itself.
    Launches go back to the app (``observe_throw``) for devices that plan on them.
    """

    def __init__(
        self,
        conn: Connection,
        spec: str,
        on_launch: Callable[[msg.LaunchMessage], None] | None = None,
        switch: int = 0,
    ) -> None:
        self.spec = spec
        #: the app's device switches: the newest the command pipe announced (the spec above is
        #: its device's) and the newest whose samples have begun on the hand pipe
        self._switch = switch
        self._hand_switch = switch
        self._conn = conn
        self._on_launch = on_launch
        self._sample: HandSample | None = None
        self._error = ""
        self._ready_at = -math.inf

    def connect(self) -> None:
        """Nothing to open: the app connected the device."""

    def disconnect(self) -> None:
        """Nothing to release: the app owns the device."""

    def status(self) -> InputStatus:
        """Only the app knows the device's status; this is the link's."""
        return InputStatus(connected=True, message=f"linked to the app's {self.spec}")

    def switched(self, spec: str, switch: int) -> None:
        """The app switched to the device ``spec`` (its ``switch``-th switch).  Called by the
        loop process's command reader, in order with the commands: a throw that a later
        command launches is recorded under ``spec`` even when the tick has not read the hand
        pipe yet.  Until the new device's samples begin there, :meth:`read` gives none."""
        if switch > self._switch:  # (two switches racing in the app: the newest wins)
            self.spec = str(spec)
            self._switch = switch

    def read(self) -> HandSample | None:
        """The newest sample from the app (None before the first one, and after a switch until
        the new device's first one)."""
        # the newest sample (or failure) drained; the control messages are applied in order
        # as they come, and only a switch discards it: what came before a switch is the old
        # device's (a ready message before the sample does not make it stale: the app sends
        # one after every launch, and the pump never sends an unchanged sample again)
        message: msg.HandMessage | None = None
        try:
            for _ in range(_MAX_DRAIN):
                if not self._conn.poll():
                    break
                received = self._conn.recv()
                if isinstance(received, msg.HandSwitched | msg.OperatorReady):
                    if isinstance(received, msg.HandSwitched):
                        message = None
                    self._apply(received)
                else:
                    message = received
        except (EOFError, OSError):  # the app is gone; the command reader ends the process
            pass
        if message is not None:
            self._apply(message)
        if self._hand_switch < self._switch:  # what the pipe holds is the old device's
            return None
        if self._error:
            raise RuntimeError(self._error)
        return self._sample

    def wait_for_sample(self, timeout: float) -> bool:
        """Block until the app has sent something (a sample, a spec) or ``timeout`` seconds;
        True if there is something to read (``inputs.base.WaitsForSamples``)."""
        try:
            return bool(self._conn.poll(max(0.0, timeout)))
        except (EOFError, OSError):  # the app is gone; the command reader ends the process
            return False

    def _apply(self, message: msg.HandMessage) -> None:
        if isinstance(message, msg.HandSwitched):  # its samples follow this message
            self._hand_switch = max(self._hand_switch, int(message.switch))
            self._sample, self._error = None, ""  # the old device's, not the new one's
            self._ready_at = -math.inf
            return
        if isinstance(message, msg.OperatorReady):
            self._ready_at = float(message.at)
            return
        if isinstance(message, msg.DeviceFailed):
            self._error = str(message.message)
            return
        self._error = ""
        if isinstance(message, msg.NoSample):
            self._sample = None
            return
        self._sample = HandSample(
            position=np.array(message.position, dtype=float),
            grip_closed=message.grip_closed,
            timestamp=message.timestamp,
            orientation=(
                None if message.orientation is None else np.array(message.orientation).reshape(3, 3)
            ),
            frame=message.frame,
            source=message.source,
        )

    def observe_throw(self, start: np.ndarray, velocity: np.ndarray, launch_time: float) -> None:
        """Tell the app's device about a launch (it may plan on it: the simulated operator)."""
        self._ready_at = math.inf  # until the app's device answers (auto-throw waits for it)
        if self._on_launch is not None:
            self._on_launch(msg.LaunchMessage(start.copy(), velocity.copy(), float(launch_time)))

    def ready_at(self) -> float:
        """Loop time at which the app's device says its operator is ready for the next ball
        (``ready_at`` of the simulated operator; -inf for a device that does not say)."""
        self.read()  # applies a "ready" message waiting in the pipe
        return self._ready_at


# --------------------------------------------------------------------------- the loop process
@dataclass(frozen=True)
class _ChildConfig:
    scenario: world.Scenario
    device_spec: str
    #: the app's device switches so far (:class:`LinkedDevice`)
    device_switch: int
    workspace_map: Any
    rng: np.random.Generator
    time_scale: float
    catch_with: str
    next_throw_id: int
    q0: np.ndarray | None
    #: a picklable callable building a device inside the loop process (instead of the link)
    child_device: Callable[[], InputDevice] | None
    #: modules imported before the loop starts (what later commands need to unpickle)
    preload: tuple[str, ...]


class _RecordForwarder:
    """The child loop's recorder: finished throws go back to the app, which writes them, each
    with the number of counter resets it was counted after (``resets()``, read in the loop's
    thread, which counts the throw right after this)."""

    def __init__(self, put: Callable[[msg.OutMessage], None], resets: Callable[[], int]) -> None:
        self._put = put
        self._resets = resets

    def append(self, record: ThrowRecord) -> None:
        self._put(msg.RecordMessage(record, self._resets()))


class _Sender:
    """Pickles and writes the child's messages in its own thread, so a tick only queues them
    (a full pipe, when the app is busy, blocks this thread, never the loop)."""

    def __init__(self, conn: Connection) -> None:
        self._conn = conn
        self._queue: queue.SimpleQueue = queue.SimpleQueue()
        self._thread: threading.Thread | None = None

    def start(self) -> None:
        self._thread = threading.Thread(target=self._run, name="vrcatch-loop-sender", daemon=True)
        self._thread.start()

    def put(self, message: msg.OutMessage) -> None:
        self._queue.put(message)

    def close(self) -> None:
        """Send what is queued, then stop."""
        self._queue.put(None)
        if self._thread is not None:
            self._thread.join(STOP_TIMEOUT)

    def _run(self) -> None:
        while True:
            message = self._queue.get()
            if message is None:
                return
            try:
                self._conn.send(message)
            except (BrokenPipeError, EOFError, OSError):
                return  # the app is gone


def _child_main(
    config: _ChildConfig, commands: Connection, out: Connection, hand: Connection
) -> None:
    """Entry point of the loop process: build the loop, then serve the app's commands.

    Ctrl-C in a terminal reaches the whole process group; the app stops this process through
    the command pipe, so here SIGINT is ignored (it was blocked since the spawn, see
    :func:`_child_environment`) and no KeyboardInterrupt traceback is printed."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    sys.setswitchinterval(SWITCH_INTERVAL)
    sender = _Sender(out)
    try:
        device = (
            config.child_device()
            if config.child_device is not None
            else LinkedDevice(hand, config.device_spec, sender.put, config.device_switch)
        )
        device.connect()
        received = 0
        costs_sent = 0

        def on_frame(frame: control.FrameState) -> None:
            # in the tick, before it counts itself: ticks == entries appended so far
            nonlocal costs_sent
            stats = loop.stats
            new = min(stats.ticks - costs_sent, len(stats.tick_cost))
            costs_sent = stats.ticks
            wall = list(itertools.islice(reversed(stats.tick_cost), new))
            cpu = list(itertools.islice(reversed(stats.tick_cpu), new))
            sender.put(
                msg.FrameMessage(frame, _state(loop, received, frame.t), wall[::-1], cpu[::-1])
            )

        loop = control.ControlLoop(
            config.scenario,
            device,
            workspace_map=config.workspace_map,
            recorder=_RecordForwarder(sender.put, lambda: loop.counter_resets),
            rng=config.rng,
            time_scale=config.time_scale,
            catch_with=config.catch_with,
            on_frame=on_frame,
            next_throw_id=config.next_throw_id,
            q0=config.q0,
        )
        first = loop.latest
        out.send(msg.LoopReady(first, _state(loop, 0, first.t)))
    except Exception as exc:  # reported to the app, which raises it
        with contextlib.suppress(OSError):
            out.send(msg.LoopFailed(f"{type(exc).__name__}: {exc}"))
        return
    for module in config.preload:  # now, not in the middle of ticking
        try:
            importlib.import_module(module)
        except ImportError as exc:
            _log.warning("loop process: cannot preload %s: %s", module, exc)
    gc.collect()
    gc.freeze()
    # collections run in the loop's gaps between ticks, as they fall due, never in a tick (a
    # young collection in a tick cost it 0.05-0.9 ms, a full one 13 ms: docs/performance.md)
    gc.disable()
    started = False
    while True:
        try:
            data = commands.recv_bytes()
        except (EOFError, OSError):  # the app process is gone
            break
        try:
            message = pickle.loads(data)
        except Exception as exc:  # pickled in the app, but not loadable here: say so, go on
            loop.stats.tick_errors += 1
            loop.stats.last_tick_error = (
                f"a command could not be loaded in the loop process: {type(exc).__name__}: {exc}"
            )
            _log.error(loop.stats.last_tick_error)
            received += 1  # every command the app sent is counted, or it stays busy
            continue
        if isinstance(message, msg.RunCommand):
            command = message.command
            if isinstance(command, control.SetRecorder):  # the app holds the real recorder
                command = control.SetRecorder(loop.recorder, command.next_id)
            loop.submit(command)
            received += 1  # after submit (see _state)
        elif isinstance(message, msg.SwitchDevice):
            if isinstance(device, LinkedDevice):
                device.switched(message.spec, message.switch)
        elif isinstance(message, msg.ResetStats):
            loop.stats.max_lateness = 0.0
        elif isinstance(message, msg.StartTicking) and not started:
            started = True
            if message.realtime:  # before any thread exists: they all inherit SCHED_FIFO
                control.request_realtime()
            sender.start()
            loop.start(realtime=bool(message.realtime))
        elif isinstance(message, msg.StopLoop):
            break
    loop.stop()
    with contextlib.suppress(Exception):
        device.disconnect()
    sender.put(msg.LoopStopped())
    if started:
        sender.close()
    else:
        with contextlib.suppress(OSError):
            out.send(msg.LoopStopped())


#: environment of the loop process: one BLAS thread (its arrays are tiny; a BLAS worker pool
#: would only add threads that compete for the cores, outside the real-time policy)
CHILD_ENVIRONMENT = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
_environment_lock = threading.Lock()


@contextlib.contextmanager
def _child_environment() -> Iterator[None]:
    """:data:`CHILD_ENVIRONMENT` set while the child is spawned (it copies the environment),
    and SIGINT blocked in this thread: the child inherits the mask, so a Ctrl-C during its
    start-up (imports) stays pending until :func:`_child_main` ignores it."""
    with _environment_lock:
        saved = {key: os.environ.get(key) for key in CHILD_ENVIRONMENT}
        os.environ.update(CHILD_ENVIRONMENT)
        mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        try:
            yield
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, mask)
            for key, value in saved.items():
                if value is None:
                    os.environ.pop(key, None)
                else:
                    os.environ[key] = value


class LoopProcess:
    """A :class:`~vrcatch_web.control.ControlLoop` in a child process (module docstring).

    Takes :class:`~vrcatch_web.control.ControlLoop`'s arguments (no ``clock`` or ``policy``:
    the child runs on the real clock, policies arrive with ``SetPolicy``).  ``device`` is read
    in this process; ``child_device``, a picklable callable, instead builds a device inside the
    loop process and reads it there (benchmarks; it cannot be switched).  ``on_frame`` and
    ``on_throw_end`` are called from this process's receiver thread.  ``preload`` names modules
    the child imports before its loop starts ticking: what later commands need to unpickle
    (a trained model needs :mod:`vrcatch_web.learning`; when it still imported torch, importing
    it while ticking stalled the loop ~0.2 s).  Blocks
    until the child has built its loop (``RuntimeError`` naming the child's error if it could
    not); the preloading runs after that, while the app finishes starting.

    ``restart=True`` (the app): when the loop process dies (a crash, SIGKILL), a new one is
    started with the same device, the same recorder and the last time scale, catch mode,
    workspace map and policy sent; the counters and stats go on from where they were.  The
    throw in flight, if any, is lost and counted (:attr:`throws_lost`), and a running
    auto-throw series ends; :attr:`restart_message` and ``stats.last_tick_error`` say so.  A
    command submitted while the new process starts waits for it; one sent to the process that
    died and not yet confirmed by it (it may have died first) is named in
    :attr:`restart_message`, unless the restart sends it again.
    """

    def __init__(
        self,
        scenario: world.Scenario,
        device: InputDevice,
        *,
        workspace_map: Any | None = None,
        recorder: Any | None = None,
        rng: np.random.Generator | None = None,
        time_scale: float = 1.0,
        on_frame: Callable[[control.FrameState], None] | None = None,
        on_throw_end: Callable[[ThrowRecord], None] | None = None,
        next_throw_id: int = 0,
        q0: np.ndarray | None = None,
        child_device: Callable[[], InputDevice] | None = None,
        preload: tuple[str, ...] = (),
        catch_with: str = "gripper",
        restart: bool = False,
    ) -> None:
        if not isinstance(scenario, world.Scenario):
            raise ValueError(f"scenario must be a world.Scenario, got {type(scenario).__name__}")
        control.SetTimeScale(time_scale)  # validates
        control.SetCatchWith(catch_with)  # validates
        self.scenario = scenario
        self.dt = scenario.physics_dt
        self.device = device
        self.recorder = recorder
        self.on_frame = on_frame
        self.on_throw_end = on_throw_end
        self.stats = control.LoopStats()
        self.last_record: ThrowRecord | None = None
        self._child_device = child_device is not None
        self._last_sample: HandSample | None = None
        self._device_lock = threading.Lock()
        self._hand_lock = threading.Lock()  # the pump and the receiver both send on the hand pipe
        #: the app's device switches so far, and the newest one's (spec, number) while the
        #: pump has not sent it (it goes before the new device's first sample)
        self._switches = 0
        self._new_spec: tuple[str, int] | None = None
        self._send_lock = threading.Lock()
        self._sent = 0
        #: (index, command name) of the last commands counted in ``_sent``: a restart names
        #: those its dead loop had not confirmed
        self._sent_log: collections.deque[tuple[int, str]] = collections.deque(maxlen=64)
        self._alive = False
        self._stopping = False
        self._pump: threading.Thread | None = None
        self._receiver: threading.Thread | None = None
        self._pump_stop = threading.Event()
        self._pump_wakes: SampleSignal | None = None  # the signal the pump may be waiting on

        config = _ChildConfig(
            scenario=scenario,
            device_spec=str(getattr(device, "spec", "")),
            device_switch=0,
            workspace_map=workspace_map,
            rng=rng if rng is not None else np.random.default_rng(),
            time_scale=float(time_scale),
            catch_with=catch_with,
            next_throw_id=int(next_throw_id),
            q0=None if q0 is None else np.array(q0, dtype=float),
            child_device=child_device,
            preload=tuple(preload),
        )
        self._config = config
        self._restart = bool(restart)
        self._realtime = False
        self._app_realtime = False
        #: loop processes started again after one died (``restart=True``)
        self.restarts = 0
        #: the operator's throws the loop launched (``launch`` messages) and finished
        self.throws_started = 0
        self.throws_finished = 0
        #: throws lost in flight with a dead loop process (at most one per death)
        self.throws_lost = 0
        self._operator_lost = 0
        #: what the last restart said (empty before the first one)
        self.restart_message = ""
        # the last command of each kind that sets the loop's state: sent again to a new child
        self._sticky: dict[type, Any] = {}
        # counters and stats of the children that died: the new child's are added to them
        self._counter_base: dict[str, int] = {}
        #: the throws whose records reached this process since the last ResetCounters, by
        #: outcome and in all ("throws"): a restarted loop's counters start from them
        self._received_counts: dict[str, int] = {}
        self._stats_base = control.LoopStats()
        #: held while a record is counted and written, and while the counters are reset:
        #: :meth:`records_paused`
        self._records_lock = threading.RLock()
        #: held while the counts above change (never while waiting: a restart takes it)
        self._counts_lock = threading.Lock()
        #: ``ResetCounters`` sent to all loop processes, and to those before the current one
        self._resets_sent = 0
        self._resets_base = 0
        self._up = threading.Event()
        #: the loop process's exit code once it has been reaped (None while it may run)
        self.exitcode: int | None = None
        self._spawn(config)

    def _spawn(self, config: _ChildConfig, first: Sequence[Any] = ()) -> None:
        """Start a loop process on ``config`` and its receiver thread (blocks until ready)."""
        ctx = multiprocessing.get_context("spawn")
        cmd_read, self._commands = ctx.Pipe(duplex=False)
        self._out, out_write = ctx.Pipe(duplex=False)
        hand_read, self._hand = ctx.Pipe(duplex=False)
        self.process = ctx.Process(
            target=_child_main,
            args=(config, cmd_read, out_write, hand_read),
            name="vrcatch-loop",
            daemon=True,
        )
        self.exitcode = None
        try:
            with _child_environment():
                self.process.start()
        except Exception as exc:  # e.g. an argument that does not pickle
            for end in (cmd_read, out_write, hand_read, self._commands, self._out, self._hand):
                end.close()
            raise ValueError(f"the control loop process could not be started: {exc}") from exc
        for end in (cmd_read, out_write, hand_read):  # the child's ends: EOF when it dies
            end.close()
        message = self._first_message()
        if not isinstance(message, msg.LoopReady):
            self._reap()
            raise RuntimeError(f"the control loop process could not start: {message.message}")
        self._latest, self._state = message.frame, message.state
        self._latest = self._with_base_counters(self._latest)
        self._apply_state(self._state)
        self._sent = 0
        self._sent_log.clear()
        with self._counts_lock:
            self._resets_base = self._resets_sent  # this loop has applied none of them
        # a restart's settings reach the new loop before anything another thread sends: those
        # threads wait for _up, which is set only after them
        for message in first:
            self._commands.send_bytes(pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL))
            if isinstance(message, msg.RunCommand):
                self._sent += 1
        self._alive = True
        self._up.set()
        self._receiver = threading.Thread(
            target=self._receive, name="vrcatch-loop-receiver", daemon=True
        )
        self._receiver.start()
        if self._app_realtime:  # a restart's receiver is on the hand-to-page path too
            control.thread_scheduling(self._receiver, True, control.APP_THREAD_PRIORITY)

    def set_app_threads_realtime(self, realtime: bool) -> str:
        """SCHED_FIFO (at :data:`~vrcatch_web.control.APP_THREAD_PRIORITY`) or the normal
        policy for this side's device pump and receiver threads (a restart's receiver too),
        which sit between the hand and the loop and between the loop and the page: the latency
        benchmark's comparison (docs/webxr.md).  Both only move messages and sleep in between.
        Returns what the pump got."""
        self._app_realtime = bool(realtime)
        priority = control.APP_THREAD_PRIORITY
        control.thread_scheduling(self._receiver, realtime, priority)
        return control.thread_scheduling(self._pump, realtime, priority)

    def _first_message(self) -> msg.OutMessage:
        deadline = time.monotonic() + START_TIMEOUT
        while time.monotonic() < deadline:
            if self._out.poll(0.05):
                try:
                    return self._out.recv()
                except (EOFError, OSError):
                    break
            if not self.process.is_alive():
                break
        self.process.join(STOP_TIMEOUT)
        if self.process.exitcode is None:
            return msg.LoopFailed(f"no answer within {START_TIMEOUT:.0f} s")
        return msg.LoopFailed(
            f"it exited during start-up (exit code {self.process.exitcode}; its error is printed"
            " above).  A script that starts the app must do so under"
            " `if __name__ == '__main__':`, because the loop process imports the main module",
        )

    # ------------------------------------------------------------------ the ControlLoop surface
    def submit(self, command: Any) -> None:
        """Send a command to the loop (thread-safe).  ``SetDevice`` and ``SetRecorder`` act
        here: the device and the recorder live in this process.  ``SetDevice`` returns once the
        old device is no longer read, and every command submitted after it launches its throws
        under the new input."""
        if isinstance(command, control.SetDevice):
            self._switch_device(command.device)
            return
        if isinstance(command, control.SetRecorder):
            self.recorder = command.recorder
            self.stats.recorder_error = ""
            command = control.SetRecorder(None, command.next_id)
        if isinstance(command, control.ResetCounters):
            with self._records_lock:  # no record is counted between these
                with self._counts_lock:
                    self._counter_base = {}
                    self._received_counts = {}
                    # before the send: a loop process started meanwhile has it in its base
                    self._resets_sent += 1
                try:
                    self._send(msg.RunCommand(command), counted=True)
                except Exception:
                    with self._counts_lock:
                        self._resets_sent -= 1
                    raise
            return
        self._send(msg.RunCommand(command), counted=True)
        if isinstance(command, STICKY_COMMANDS):
            self._sticky[type(command)] = command

    @contextlib.contextmanager
    def records_paused(self) -> Iterator[None]:
        """No finished throw reaches the recorder or the counters inside this block (they wait
        for it to end): a session switch and its ``ResetCounters`` fall between two records,
        so that every throw is counted in the session it is written to."""
        with self._records_lock:
            yield

    def _send(
        self,
        message: msg.RunCommand
        | msg.SwitchDevice
        | msg.ResetStats
        | msg.StartTicking
        | msg.StopLoop,
        counted: bool = False,
    ) -> None:
        try:
            payload = pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL)
        except Exception as exc:
            inner = message.command if isinstance(message, msg.RunCommand) else message
            name = type(inner).__name__
            raise ValueError(
                f"{name} cannot be sent to the control loop process (it must pickle): {exc}"
            ) from exc
        if not self._alive and self._restart and not self._stopping:
            self._up.wait(START_TIMEOUT)  # a new loop process is starting: wait for it
        with self._send_lock:
            if not self._alive:
                raise RuntimeError(
                    f"the control loop process is not running ({self.stats.last_tick_error})"
                )
            try:
                self._commands.send_bytes(payload)
            except OSError as exc:  # died, and the receiver has not noticed yet
                raise RuntimeError(f"the control loop process is not running ({exc})") from exc
            if counted:
                inner = message.command if isinstance(message, msg.RunCommand) else message
                self._sent_log.append((self._sent, type(inner).__name__))
                self._sent += 1

    @property
    def latest(self) -> control.FrameState:
        """The newest frame the loop published (at ``scenario.scene_hz``)."""
        return self._latest

    @property
    def last_sample(self) -> HandSample | None:
        """The newest raw sample of the device, in its own frame (for calibration)."""
        return self._last_sample

    @property
    def counters(self) -> dict[str, int]:
        """Caught / missed / unreachable / throws, as of the newest frame."""
        return dict(self._latest.counters)

    @property
    def state(self) -> LoopState:
        """The loop's state captured with the newest frame."""
        return self._state

    @property
    def time_scale(self) -> float:
        """The loop's flight time scale, as of the newest frame."""
        return self._state.time_scale

    @property
    def busy(self) -> bool:
        """A throw, a series, a replay or a command sent here is pending in the loop."""
        return self._alive and (self._sent > self._state.received or self._state.busy)

    @property
    def alive(self) -> bool:
        """The loop process is running."""
        return self._alive

    @property
    def restarting(self) -> bool:
        """A dead loop process is being replaced (``restart=True``)."""
        return self._restart and not self._up.is_set()

    def device_status(self) -> InputStatus:
        """The device's status (never raises: a failing device reports disconnected)."""
        if self._child_device:
            return InputStatus(connected=True, message="device inside the control process")
        return control.device_status(self.device)

    def wait_idle(self, timeout: float) -> bool:
        """Block until the loop is idle; False on timeout."""
        return control.wait_until(lambda: not self.busy, timeout)

    def reset_stats(self) -> None:
        """Forget the tick costs and the worst lateness so far (benchmarks: the steady state)."""
        self.stats.tick_cost.clear()
        self.stats.tick_cpu.clear()
        self._send(msg.ResetStats())

    def start(self, *, realtime: bool = False) -> None:
        """Start ticking (``realtime``: ``SCHED_FIFO`` for the loop process, when the OS
        allows; ``stats.scheduling`` says what it got) and the device pump."""
        self._realtime = bool(realtime)
        self._send(msg.StartTicking(bool(realtime)))
        if not self._child_device and self._pump is None:
            self._pump = threading.Thread(target=self._run_pump, name="vrcatch-pump", daemon=True)
            self._pump.start()

    def stop(self, timeout: float = STOP_TIMEOUT) -> None:
        """Stop the loop process (the throw in flight is abandoned, not recorded)."""
        self._stopping = True
        self._up.set()  # nobody waits for a restart any more
        self._pump_stop.set()
        self._wake_pump()
        if self._pump is not None:
            self._pump.join(timeout)
            self._pump = None
        with contextlib.suppress(Exception):
            self._send(msg.StopLoop())
        receiver = self._receiver
        if receiver is not None and receiver is not threading.current_thread():
            receiver.join(timeout)
            self._receiver = None
        self._reap(timeout)

    def _reap(self, timeout: float = STOP_TIMEOUT) -> None:
        if self.exitcode is None:
            self.process.join(timeout)
            if self.process.is_alive():
                self.process.kill()
                self.process.join(timeout)
            self.exitcode = self.process.exitcode
            self.process.close()  # its sentinel fds now, not at garbage collection
        self._alive = False
        for conn in (self._commands, self._out, self._hand):
            conn.close()

    # ------------------------------------------------------------------ device pump
    def _switch_device(self, device: InputDevice) -> None:
        if self._child_device:
            raise ValueError("this loop reads a device inside its own process; it cannot switch")
        with self._device_lock:  # the pump is not inside the old device's read after this
            self.device = device
            self._switches += 1
            switch = (str(getattr(device, "spec", "")), self._switches)
            self._new_spec = switch  # the pump sends it first, then the new device's samples
        self._wake_pump()  # it may wait on the old device's signal: on to the new one now
        # and on the command pipe: every command submitted after this is received after it
        # (a loop that is down gets the device from its restart's config, or is not needed)
        with contextlib.suppress(RuntimeError):
            self._send(msg.SwitchDevice(*switch))

    def _wake_pump(self) -> None:
        """End the pump's wait on a device's sample signal (a stop, a device switch)."""
        wakes = self._pump_wakes
        if wakes is not None:
            wakes.notify()

    def _run_pump(self) -> None:
        """Read the device at the physics rate, and at once when a device that signals its
        samples (:class:`~vrcatch_web.inputs.base.SignalsSamples`) has a new one; send each
        sample that changed."""
        period = self.dt
        next_t = time.monotonic()
        last: tuple | None = None
        hand: Connection | None = self._hand  # a new pipe (a restarted loop) gets the sample
        while not self._pump_stop.is_set():
            with self._device_lock:
                wakes = _sample_signal(self.device)
                self._pump_wakes = wakes
                spec, self._new_spec = self._new_spec, None
                switch = self._switches
                try:
                    sample = self.device.read()
                    message = _sample_message(sample)
                    self._last_sample = sample
                except Exception as exc:  # reported by the loop, as a failing read
                    name = getattr(self.device, "spec", "?")
                    message = msg.DeviceFailed(
                        f"{exc}" if str(exc) else f"{type(exc).__name__} ({name})"
                    )
            if spec is not None or message != last or self._hand is not hand:
                # a new pipe (a restarted loop) is told the device too, should a switch's
                # marker have gone to the dead one
                marker = spec is not None or self._hand is not hand
                hand = self._hand
                try:
                    with self._hand_lock:
                        if marker:  # before the new device's first sample
                            self._hand.send(msg.HandSwitched(switch))
                        self._hand.send(message)
                except (BrokenPipeError, EOFError, OSError):
                    if not self._restart or self._stopping:
                        return
                    hand = None  # a new loop process is coming: send again to it
                last = message
            delay = next_t - time.monotonic()
            if delay <= 0:  # this read was the period's: on to the next
                next_t += period
                delay += period
                if delay < -control.MAX_CATCHUP_TICKS * period:
                    next_t = time.monotonic()  # fell behind: restart the timeline
            if delay > 0:
                if wakes is not None:
                    if self._pump_stop.is_set():  # stopped after the read: no wait
                        break
                    wakes.wait(delay)  # a new sample, a stop or a switch ends the wait
                else:
                    self._pump_stop.wait(delay)

    # ------------------------------------------------------------------ receiving
    def _apply_state(self, state: LoopState) -> None:
        s, base = self.stats, self._stats_base
        s.ticks = base.ticks + state.ticks
        s.dropped_ticks = base.dropped_ticks + state.dropped_ticks
        s.max_lateness = max(base.max_lateness, state.max_lateness)
        s.ik_solves = base.ik_solves + state.ik_solves
        s.tick_errors = base.tick_errors + state.tick_errors
        s.last_tick_error = state.last_tick_error or base.last_tick_error
        s.scheduling = state.scheduling
        s.started_at = state.started_at if base.started_at is None else base.started_at

    def _with_base_counters(self, frame: control.FrameState) -> control.FrameState:
        """``frame`` with the counters of the loop processes that died added to its own."""
        base = self._counter_base
        if not base:
            return frame
        counters = {k: base.get(k, 0) + frame.counters.get(k, 0) for k in base | frame.counters}
        return dataclasses.replace(frame, counters=counters)

    def _receive(self) -> None:
        """Frames to the scene, throws to the recorder then the scene, launches to the device."""
        while True:
            try:
                message = self._out.recv()
            except (EOFError, OSError):
                break
            try:
                if isinstance(message, msg.FrameMessage):
                    self.stats.tick_cost.extend(message.wall)
                    self.stats.tick_cpu.extend(message.cpu)
                    frame = self._with_base_counters(message.frame)
                    self._latest = frame
                    self._apply_state(message.state)
                    self._state = message.state
                    if self.on_frame is not None:
                        self.on_frame(frame)
                elif isinstance(message, msg.RecordMessage):
                    self._finished(message.record, message.resets)
                elif isinstance(message, msg.LaunchMessage):
                    self.throws_started += 1
                    device = self.device
                    if isinstance(device, ObservesThrows):
                        device.observe_throw(message.start, message.velocity, message.launch_time)
                    if not self._child_device:  # the LinkedDevice reads the hand pipe
                        ready_at = getattr(device, "ready_at", None)
                        # -inf: a device that does not say (a human chooses the pause)
                        ready = float(ready_at()) if callable(ready_at) else -math.inf
                        try:
                            with self._hand_lock:
                                self._hand.send(msg.OperatorReady(ready))
                        except (BrokenPipeError, EOFError, OSError):
                            pass  # the child died after the launch: the restart takes over
                elif isinstance(message, msg.LoopStopped):
                    break
            except Exception:  # a scene or device bug must not stop the frames
                _log.exception(
                    "handling %s from the control loop process failed", type(message).__name__
                )
        if self._stopping:
            self._alive = False
            return
        # the reason first: who sees "not alive" can read why
        self.process.join(1.0)
        exited = f"the control loop process exited (exit code {self.process.exitcode})"
        self.stats.tick_errors += 1
        self.stats.last_tick_error = exited
        _log.error(exited)
        if not self._restart:
            self._alive = False
            return
        with self._send_lock:
            self._up.clear()
            self._alive = False
        self._restart_child(exited)

    def _needs_preload(self) -> bool:
        """A policy is among the commands sent again to a restarted loop."""
        policy = self._sticky.get(control.SetPolicy)
        return policy is not None and policy.policy is not None

    def _restart_child(self, exited: str) -> None:
        """Start a new loop process in place of the dead one (``restart=True``)."""
        lost = self.throws_started - self.throws_finished - self._operator_lost
        self._operator_lost += lost
        frame, last = self._latest, self.last_record
        if (
            frame.autonomous
            and frame.mode == "flight"
            and (last is None or last.id < frame.throw_id)
        ):
            lost += 1  # the robot's own throw (no launch message: the policy is not a device)
        state = self._state
        self.throws_lost += lost
        # commands sent that its last frame had not counted as received (it may have taken
        # them since, or died first); those a restart sends again are not named
        resent = {kind.__name__ for kind in STICKY_COMMANDS} | {"ResetCounters"}
        unconfirmed = [
            name for index, name in self._sent_log if index >= state.received and name not in resent
        ]
        # what the dead loops counted is what reached this process: its frame may predate the
        # last record (a child that died between a throw's record and the frame counting it)
        # (not under the records lock: a ResetCounters may hold it, waiting for this restart)
        with self._counts_lock:
            self._counter_base = dict(self._received_counts)
        base = self._stats_base
        base.ticks, base.dropped_ticks = self.stats.ticks, self.stats.dropped_ticks
        base.max_lateness, base.ik_solves = self.stats.max_lateness, self.stats.ik_solves
        base.tick_errors, base.last_tick_error = self.stats.tick_errors, exited
        base.started_at = self.stats.started_at
        with self._hand_lock, self._send_lock:
            self._reap()
        next_id = 0 if self.last_record is None else self.last_record.id + 1
        config = dataclasses.replace(
            self._config,
            device_spec=str(getattr(self.device, "spec", "")),
            device_switch=self._switches,  # (a switch since is sent again: SwitchDevice)
            rng=self._config.rng.spawn(1)[0],  # new throws, not the first ones again
            time_scale=float(state.time_scale),
            next_throw_id=next_id,
            q0=np.array(self._latest.q, dtype=float),
            # the preload (the learning module) delays the first tick; a restart
            # pays it only when a policy is to be sent again (a later one imports while ticking)
            preload=self._config.preload if self._needs_preload() else (),
        )
        try:
            self._spawn(
                config,
                first=[
                    *(msg.RunCommand(command) for command in self._sticky.values()),
                    msg.StartTicking(self._realtime),
                ],
            )
            if self._stopping:  # stop() ran meanwhile: this one must not outlive it
                self._send(msg.StopLoop())
                return
        except Exception as exc:  # could not come back: say so, stay down
            self.restart_message = f"{exited}; restarting it failed: {exc}"
            self.stats.last_tick_error = self._stats_base.last_tick_error = self.restart_message
            _log.error(self.restart_message)
            self._alive = False
            self._up.set()
            return
        self.restarts += 1
        self.restart_message = (
            f"{exited}; restarted it ({self.restarts} restart"
            f"{'s' if self.restarts > 1 else ''}) with the same device, recorder and time scale"
            + ("; the throw in flight was lost" if lost else "")
            + (
                f"; {', '.join(unconfirmed)} sent just before it exited may not have reached it"
                " (send again if nothing happened)"
                if unconfirmed
                else ""
            )
        )
        self.stats.last_tick_error = self._stats_base.last_tick_error = self.restart_message
        _log.warning(self.restart_message)

    def _finished(self, record: ThrowRecord, resets: int) -> None:
        """Count and write a finished throw; ``resets``: the counter resets the loop had
        applied when it counted it."""
        if record.controller == "operator":  # (launch messages are the operator's throws)
            self.throws_finished += 1
        with self._records_lock:
            with self._counts_lock:
                counts = self._received_counts
                for key in (record.outcome, "throws"):
                    counts[key] = counts.get(key, 0) + 1
                if self._resets_base + resets < self._resets_sent:
                    # counted by the loop before a reset sent since (New session clicked while
                    # this record was on its way): the reset will zero the loop's count, but
                    # the throw is written to the session recorded now, so it is counted here
                    base = self._counter_base
                    for key in (record.outcome, "throws"):
                        base[key] = base.get(key, 0) + 1
            recorder = self.recorder
            if recorder is not None:
                try:
                    recorder.append(record)
                    self.stats.recorder_error = ""
                except Exception as exc:  # disk full, lock lost: say so, keep running
                    self.stats.recorder_error = f"recording throw {record.id} failed: {exc}"
        self.last_record = record
        if self.on_throw_end is not None:
            self.on_throw_end(record)
