"""The control loop in its own process: a real spawned child, real pipes, a session on disk."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import textwrap
import threading
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from helpers import WAIT, wait_for

from vrcatch_web import control, sessions, world
from vrcatch_web.app.recording import SessionRecorder
from vrcatch_web.inputs.base import HandSample, InputStatus
from vrcatch_web.inputs.mouse import MouseHand
from vrcatch_web.loop_process import LoopProcess

SC = world.DEFAULT_SCENARIO


def a_throw_and_its_catch_point(seed: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """A throw and a reachable point of its path a little after it enters the workspace."""
    from vrcatch_web import kinematics

    throws = world.sample_throws(np.random.default_rng(seed), 1, SC)
    p0, v0 = throws.start[0], throws.velocity[0]
    ts = float(world.first_reachable_time(p0, v0, SC)) + np.arange(0.0, 0.5, 0.01)
    n = ts.size
    pts = world.ballistic_position(np.tile(p0, (n, 1)), np.tile(v0, (n, 1)), ts, SC.gravity)
    ok = kinematics.reachable(pts) & (pts[:, 2] > 0.2)
    return v0, pts[int(np.flatnonzero(ok)[min(3, ok.sum() - 1)])]


def meta() -> dict:
    return {"scenario": SC.to_dict(), "input": "mouse", "time_scale": 1.0}


class FixedTarget:
    """A policy (module level, so it pickles by reference into the loop process)."""

    def __init__(self, point: np.ndarray) -> None:
        self.point = np.asarray(point, dtype=float)

    def target(self, start: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        return self.point


class DisconnectedDevice:
    """A device in the app process (it need not pickle) that reports itself not connected."""

    spec = "none"

    def connect(self) -> None:
        pass

    def disconnect(self) -> None:
        pass

    def status(self) -> InputStatus:
        return InputStatus(connected=False)


class UnpluggedGlove(DisconnectedDevice):
    """A device whose reads fail."""

    spec = "glove"

    def read(self) -> HandSample | None:
        raise ConnectionError("glove unplugged")


@pytest.fixture
def hand_at_catch_point() -> tuple[np.ndarray, MouseHand]:
    v0, point = a_throw_and_its_catch_point()
    hand = MouseHand(start=point)
    hand.connect()
    hand.set_grip(True)
    return v0, hand


def test_a_hand_in_the_app_catches_and_the_throw_is_on_disk_when_the_loop_is_idle(
    tmp_path: Path, hand_at_catch_point
) -> None:
    v0, hand = hand_at_catch_point
    recorder = SessionRecorder(tmp_path, meta)
    ended: list[tuple[int, int]] = []  # (record id, throws on disk when the scene heard of it)
    frames: list[control.FrameState] = []
    loop = LoopProcess(
        SC,
        hand,
        recorder=recorder,
        rng=np.random.default_rng(0),
        on_frame=frames.append,
        on_throw_end=lambda record: ended.append((record.id, recorder.count)),
    )
    try:
        assert loop.process.pid != os.getpid() and loop.process.is_alive()
        assert loop.latest.mode == "idle" and not loop.busy
        loop.start()
        point = hand.read().position
        wait_for(lambda: np.allclose(loop.latest.tcp, point, atol=1e-6), what="the arm at the hand")
        assert loop.latest.grip_closed and loop.latest.hand_reachable
        loop.submit(control.ThrowCommand(velocity=v0))
        assert loop.busy  # at once: the command is counted before the child has seen it
        assert loop.wait_idle(WAIT)
        # idle means recorded: the session on disk already has the throw
        assert recorder.count == 1 and ended == [(0, 1)]
        assert loop.counters == {"caught": 1, "missed": 0, "unreachable": 0, "throws": 1}
        record = loop.last_record
        assert record.outcome == "caught" and record.input == "mouse"
        np.testing.assert_allclose(record.catch_tcp, point, atol=1e-6)
        np.testing.assert_allclose(record.velocity, v0)
        assert record.series["t"].size > 10  # the time series at control rate came across
        # frames come at the scene rate of the loop's timeline (not a 240 Hz flood)
        n0 = len(frames)
        ticks0 = loop.stats.ticks
        wait_for(
            lambda: len(frames) > n0 + 10 and loop.stats.ticks > max(ticks0, SC.physics_hz),
            what="more frames and a second of loop time",
        )
        times = np.array([f.t for f in frames[n0:]])
        gaps = np.diff(times)
        assert len(times) > 10 and np.all(gaps >= 1.0 / SC.scene_hz - 1e-9)
        assert np.median(gaps) < 1.0 / SC.scene_hz + SC.physics_dt
        assert loop.stats.ticks > SC.physics_hz  # counted in the child, reported here
        assert len(loop.stats.tick_cost) > 0 and loop.stats.summary()["p99_ms"] > 0
        name = recorder.name
    finally:
        loop.stop()
        recorder.close()
    assert loop.exitcode == 0
    saved = sessions.load_session(name, sessions_dir=tmp_path).throws
    assert [t.outcome for t in saved] == ["caught"]


def test_a_device_that_signals_its_samples_is_read_at_once_not_at_the_next_poll(
    hand_at_catch_point,
) -> None:
    # the pump polls once an hour here: only the mouse's sample signal can bring the move over
    _, hand = hand_at_catch_point
    first = hand.read().position
    moved = first + np.array([0.0, 0.0, 0.05])
    loop = LoopProcess(SC, hand, rng=np.random.default_rng(0))
    loop.dt = 3600.0
    try:
        loop.start()
        wait_for(lambda: np.allclose(loop.latest.tcp, first, atol=1e-6), what="the arm at the hand")
        assert hand.set_position(moved)
        wait_for(
            lambda: np.allclose(loop.latest.tcp, moved, atol=1e-6), what="the arm at the moved hand"
        )
        pump = loop._pump
    finally:
        loop.stop()
    assert loop.exitcode == 0
    # a stop ends the pump's wait on the signal too (it does not sleep out its hour)
    assert pump is not None and not pump.is_alive()


def test_a_policy_is_sent_into_the_loop_process_and_catches_alone(
    tmp_path: Path, hand_at_catch_point
) -> None:
    v0, _ = hand_at_catch_point
    _, point = a_throw_and_its_catch_point()
    resting = MouseHand(start=np.array([0.0, 0.6, 0.5]))  # the operator's hand is elsewhere
    loop = LoopProcess(SC, resting, rng=np.random.default_rng(0))
    try:
        loop.start()
        loop.submit(control.SetPolicy(FixedTarget(point)))
        loop.submit(control.ThrowCommand(velocity=v0))
        assert loop.wait_idle(WAIT)
        record = loop.last_record
        assert record.outcome == "caught" and record.controller == "policy"
        np.testing.assert_allclose(record.extra["target"], point)
    finally:
        loop.stop()


def test_a_command_that_cannot_cross_is_refused_and_not_left_pending() -> None:
    loop = LoopProcess(SC, MouseHand(), rng=np.random.default_rng(0))
    try:
        # the app's loop and the headless one have the surface the panel is typed against
        assert isinstance(loop, control.LoopHandle)
        assert isinstance(control.ControlLoop(SC, MouseHand()), control.LoopHandle)
        assert not isinstance(object(), control.LoopHandle)
        loop.start()
        with pytest.raises(ValueError, match=r"SetPolicy cannot be sent .* pickle"):
            loop.submit(control.SetPolicy(lambda start, velocity: start))
        assert not loop.busy
        loop.submit(control.SetTimeScale(0.5))  # the pipe still works
        wait_for(lambda: loop.time_scale == 0.5, what="the time scale to reach the loop")
    finally:
        loop.stop()


class LoadsOnlyHere:
    """Pickles in the app, fails to load in the loop process (as a missing module would)."""

    def __reduce__(self):
        return (int, ("not a number",))


def test_a_command_that_cannot_be_loaded_in_the_loop_process_is_reported() -> None:
    loop = LoopProcess(SC, MouseHand(), rng=np.random.default_rng(0))
    try:
        loop.start()
        loop.submit(control.SetPolicy(LoadsOnlyHere()))
        assert loop.wait_idle(WAIT)  # counted as received: not pending for ever
        wait_for(lambda: "could not be loaded" in loop.stats.last_tick_error, what="the report")
        assert "ValueError" in loop.stats.last_tick_error and loop.alive
        loop.submit(control.SetTimeScale(0.5))  # and the loop goes on
        wait_for(lambda: loop.time_scale == 0.5, what="the next command")
    finally:
        loop.stop()


def test_a_failing_device_in_the_app_is_reported_by_the_loop() -> None:
    loop = LoopProcess(SC, UnpluggedGlove(), rng=np.random.default_rng(0))
    try:
        loop.start()
        wait_for(lambda: "glove unplugged" in loop.latest.message, what="the device error")
        assert loop.latest.message == "input glove: glove unplugged"
        assert loop.latest.hand is None
        assert loop.device_status().connected is False  # the app's device answers, not the link
    finally:
        loop.stop()


def test_switching_the_device_changes_what_the_loop_reads() -> None:
    first = MouseHand(start=np.array([0.5, 0.3, 0.8]))
    second = MouseHand("mouse:second", start=np.array([0.6, -0.3, 0.7]))
    loop = LoopProcess(SC, first, rng=np.random.default_rng(0))
    try:
        loop.start()
        wait_for(lambda: np.allclose(loop.latest.tcp, [0.5, 0.3, 0.8], atol=1e-6), what="first")
        loop.submit(control.SetDevice(second))
        assert loop.device is second
        first.set_position(np.array([0.4, 0.4, 0.9]))  # no longer read
        wait_for(lambda: np.allclose(loop.latest.tcp, [0.6, -0.3, 0.7], atol=1e-6), what="second")
        ticks = loop.stats.ticks  # and it stays there: 0.1 s of loop time later
        wait_for(lambda: loop.stats.ticks > ticks + 0.1 * SC.physics_hz, what="0.1 s of ticks")
        np.testing.assert_allclose(loop.latest.tcp, [0.6, -0.3, 0.7], atol=1e-6)
    finally:
        loop.stop()


class WakingHand(MouseHand):
    """A hand whose reads wait until ``release`` is set (a device still waking up)."""

    def __init__(self, spec: str, start: np.ndarray) -> None:
        super().__init__(spec, start=start)
        self.release = threading.Event()

    def read(self) -> HandSample | None:
        self.release.wait(WAIT)
        return super().read()


def test_a_throw_submitted_after_a_switch_is_recorded_under_the_new_input() -> None:
    """The record's input is the device's at the launch.  The loop process learned a switch's
    spec from the pump, after the new device's first read; a throw submitted after the switch
    could launch before that and be recorded under the old input (a person's throw as the
    simulated operator's, or the other way round)."""
    v0, point = a_throw_and_its_catch_point()
    first = MouseHand("simulated:seed=1", start=point)
    records: list[sessions.ThrowRecord] = []
    loop = LoopProcess(SC, first, rng=np.random.default_rng(0), on_throw_end=records.append)
    second = WakingHand("mouse:second", point)
    try:
        loop.start()
        wait_for(lambda: np.allclose(loop.latest.tcp, point, atol=1e-6), what="the first hand")
        loop.submit(control.SetDevice(second))  # the pump now waits in the new device's read
        loop.submit(control.ThrowCommand(velocity=v0))
        wait_for(lambda: loop.throws_started == 1, what="the launch")
        second.release.set()
        assert loop.wait_idle(WAIT)
    finally:
        second.release.set()
        loop.stop()
    (record,) = records
    assert (record.input, record.simulated) == ("mouse:second", False)


class NoHandYet(DisconnectedDevice):
    """A device with no sample yet (a headset that has not sent a pose)."""

    spec = "webxr"

    def read(self) -> HandSample | None:
        return None


class LosesTracking(MouseHand):
    """A hand that gives no sample once ``lost`` is set (tracking lost)."""

    def __init__(self, start: np.ndarray) -> None:
        super().__init__(start=start)
        self.lost = threading.Event()

    def read(self) -> HandSample | None:
        return None if self.lost.is_set() else super().read()


def test_after_a_switch_the_loop_never_follows_the_old_devices_hand() -> None:
    """The old device's last message (no sample) was still in the pipe when the switch's spec
    came; the link dropped it, and the new device's first message, equal to it, was never
    sent: the arm followed the old hand under the new input's name for good."""
    old = LosesTracking(start=np.array([0.5, 0.3, 0.8]))
    loop = LoopProcess(SC, old, rng=np.random.default_rng(0))
    try:
        loop.start()
        wait_for(lambda: loop.latest.hand is not None, what="the old hand")
        os.kill(loop.process.pid, signal.SIGSTOP)  # it reads nothing until the switch is sent
        try:
            old.lost.set()  # no sample from now on
            wait_for(lambda: loop.last_sample is None, what="the pump to read no sample")
            loop.submit(control.SetDevice(NoHandYet()))
        finally:
            os.kill(loop.process.pid, signal.SIGCONT)
        ticks = loop.stats.ticks
        wait_for(lambda: loop.stats.ticks > ticks + SC.physics_hz, what="a second of ticks")
        assert loop.latest.hand is None
    finally:
        loop.stop()


class MovingHand(MouseHand):
    """A hand that moves a little at every read (a tracked hand): every read is sent."""

    def read(self) -> HandSample | None:
        sample = super().read()
        self.set_position(sample.position + np.array([1e-6, 0.0, 0.0]))
        return sample


def test_a_throw_after_a_restart_and_a_switch_is_recorded_under_the_new_input() -> None:
    """During a restart the pump fills the new hand pipe with a moving hand's samples; a
    switch's spec behind more of them than a tick drains was not seen by the launch."""
    v0, point = a_throw_and_its_catch_point()
    records: list[sessions.ThrowRecord] = []
    loop = LoopProcess(
        SC,
        MovingHand("simulated:seed=1", start=point),
        rng=np.random.default_rng(0),
        on_throw_end=records.append,
        restart=True,
    )
    try:
        loop.start()
        wait_for(lambda: loop.stats.ticks > 0, what="the first ticks")
        os.kill(loop.process.pid, signal.SIGKILL)
        wait_for(lambda: loop.restarts == 1 and loop.alive, what="the restart")
        loop.submit(control.SetDevice(MovingHand("mouse:after", start=point)))
        loop.submit(control.ThrowCommand(velocity=v0))
        assert loop.wait_idle(WAIT)
    finally:
        loop.stop()
    (record,) = records
    assert record.input == "mouse:after"


def _load_once_file_exists(path: str, command: object) -> object:
    """Called where a :class:`HeldCommand` is unpickled: waits for ``path``, gives ``command``."""
    control.wait_until(lambda: os.path.exists(path), WAIT)
    return command


class HeldCommand:
    """``command``, which the loop process can load only once ``path`` exists: the commands
    sent after it wait in the pipe (a loop process slow to take them)."""

    def __init__(self, path: Path, command: object) -> None:
        self.path, self.command = path, command

    def __reduce__(self):
        return (_load_once_file_exists, (str(self.path), self.command))


def test_a_throw_recorded_across_a_session_switch_is_counted_in_the_session_it_is_in(
    tmp_path: Path, hand_at_catch_point
) -> None:
    """New session clicked while a finished throw's record was on its way: the record went to
    the new session, but the loop had counted the throw before the reset that followed, so the
    new session's counters said 0 with a throw on disk."""
    v0, hand = hand_at_catch_point
    recorder = SessionRecorder(tmp_path, meta)
    recorder.new("before")
    loop = LoopProcess(SC, hand, recorder=recorder, rng=np.random.default_rng(0))
    gate = tmp_path / "gate"
    try:
        loop.start()
        loop.submit(control.ThrowCommand(velocity=v0))
        loop.submit(HeldCommand(gate, control.StopAuto()))  # the reset waits behind it
        with loop.records_paused():  # as the app's New session does
            recorder.new("after")
            loop.submit(control.ResetCounters())
        wait_for(lambda: recorder.count == 1, what="the throw's record")  # counted before the reset
        gate.touch()
        assert loop.wait_idle(WAIT)  # the reset has reached the loop and zeroed its counters
        assert loop.counters == {"caught": 1, "missed": 0, "unreachable": 0, "throws": 1}
        loop.submit(control.ThrowCommand(velocity=v0))  # the next one counts as usual
        assert loop.wait_idle(WAIT)
        assert loop.counters == {"caught": 2, "missed": 0, "unreachable": 0, "throws": 2}
    finally:
        gate.touch()
        loop.stop()
        recorder.close()
    assert len(sessions.load_session("after", sessions_dir=tmp_path).throws) == 2
    assert len(sessions.load_session("before", sessions_dir=tmp_path).throws) == 0


def _thread_policies(pid: int) -> list[int]:
    """Scheduling policy (field 41 of /proc/PID/task/TID/stat) of every thread of ``pid``."""
    policies = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        fields = (task / "stat").read_text().rpartition(")")[2].split()
        policies.append(int(fields[41 - 3]))  # fields 1-2 are pid and (comm); 3 is the state
    return policies


def test_realtime_covers_every_thread_of_the_loop_process_or_says_why_not() -> None:
    loop = LoopProcess(SC, MouseHand(), rng=np.random.default_rng(0))
    try:
        loop.start(realtime=True)
        wait_for(
            lambda: loop.stats.scheduling != "normal", what="the loop to report its scheduling"
        )
        scheduling = loop.stats.scheduling
        if scheduling.startswith("SCHED_FIFO"):
            policies = _thread_policies(loop.process.pid)
            assert len(policies) >= 3  # receiver (main), sender, loop
            assert set(policies) == {os.SCHED_FIFO}, policies
            # and nothing of the app process was made real-time
            assert set(_thread_policies(os.getpid())) == {os.SCHED_OTHER}
        else:
            assert "refused" in scheduling or "not available" in scheduling
    finally:
        loop.stop()


@pytest.mark.parametrize("preload", [(), ("torch",)])
def test_preloaded_modules_are_imported_before_the_first_tick(preload: tuple[str, ...]) -> None:
    loop = LoopProcess(SC, MouseHand(), rng=np.random.default_rng(0), preload=preload)
    try:
        loop.start()
        wait_for(lambda: loop.stats.ticks > 0, what="the first ticks")
        # the loop itself never needs torch: only a preload puts it there before ticking
        maps = Path(f"/proc/{loop.process.pid}/maps").read_text()
        assert ("libtorch" in maps) == bool(preload)
    finally:
        loop.stop()


def test_a_dead_loop_process_is_reported_and_the_app_keeps_running() -> None:
    loop = LoopProcess(SC, MouseHand(), rng=np.random.default_rng(0))
    try:
        loop.start()
        wait_for(lambda: loop.stats.ticks > 0, what="the first ticks")
        loop.submit(control.AutoThrow(5, pause=0.1))
        os.kill(loop.process.pid, signal.SIGKILL)
        wait_for(lambda: not loop.alive, what="the app to notice")
        assert not loop.busy  # a dead loop is not busy: wait_idle returns
        assert loop.wait_idle(0.1)
        assert "exited" in loop.stats.last_tick_error and loop.stats.tick_errors == 1
        with pytest.raises(RuntimeError, match="not running"):
            loop.submit(control.ThrowCommand())
    finally:
        loop.stop()


def test_the_loop_process_ends_when_the_app_is_killed(tmp_path: Path) -> None:
    script = textwrap.dedent(
        """
        import sys, time
        import numpy as np
        from vrcatch_web import world
        from vrcatch_web.inputs.mouse import MouseHand
        from vrcatch_web.loop_process import LoopProcess

        loop = LoopProcess(world.DEFAULT_SCENARIO, MouseHand(), rng=np.random.default_rng(0))
        loop.start()
        print(loop.process.pid, flush=True)
        time.sleep(600)
        """
    )
    app = subprocess.Popen(
        [sys.executable, "-c", script], stdout=subprocess.PIPE, text=True, cwd=tmp_path
    )
    try:
        child = int(app.stdout.readline())
        assert Path(f"/proc/{child}").exists()
        app.send_signal(signal.SIGKILL)
        app.wait(10)

        def gone() -> bool:
            stat = Path(f"/proc/{child}/stat")
            try:
                return stat.read_text().rpartition(")")[2].split()[0] in ("Z", "X")
            except FileNotFoundError:
                return True

        wait_for(gone, what="the orphaned loop process to exit")
    finally:
        app.kill()
        app.wait(10)


def test_the_link_to_the_apps_device_can_be_waited_on_for_its_next_sample() -> None:
    """``LinkedDevice.wait_for_sample`` (what the loop process's ticks wait on between them)
    says False when the app sent nothing within the timeout, True once it has sent a sample,
    and the read that follows has that sample; a link whose pipe is closed says False."""
    import multiprocessing

    from vrcatch_web import loop_messages
    from vrcatch_web.inputs.base import WaitsForSamples
    from vrcatch_web.loop_process import LinkedDevice

    loop_end, app_end = multiprocessing.Pipe(duplex=False)
    link = LinkedDevice(loop_end, "mouse")
    assert isinstance(link, WaitsForSamples)
    assert link.wait_for_sample(0.01) is False
    app_end.send(loop_messages.SampleMessage((0.6, 0.0, 0.7), True, None, "robot", 1.0))
    assert link.wait_for_sample(WAIT) is True
    sample = link.read()
    np.testing.assert_allclose(sample.position, [0.6, 0.0, 0.7])
    assert sample.grip_closed
    assert link.wait_for_sample(0.01) is False  # read: nothing new
    # which of the device's inputs made a sample comes across with it (the record counts it)
    from vrcatch_web.inputs.base import HandSample
    from vrcatch_web.loop_process import _sample_message

    app_end.send(_sample_message(HandSample(np.zeros(3), False, 2.0, source="hand/left")))
    assert link.wait_for_sample(WAIT) is True
    assert link.read().source == "hand/left"
    app_end.close()
    loop_end.close()
    assert link.wait_for_sample(0.01) is False


def test_a_ready_message_behind_a_sample_or_a_failure_does_not_discard_it() -> None:
    """The app answers every launch with ``OperatorReady``; a sample (a grip pressed at the
    throw) or a failure that came just before it in the hand pipe was dropped unapplied, and the
    pump, which sends only changes, never sent it again.  A switch does discard the old
    device's sample before it: what follows the switch is the new device's."""
    import multiprocessing

    from vrcatch_web import loop_messages
    from vrcatch_web.loop_process import LinkedDevice

    loop_end, app_end = multiprocessing.Pipe(duplex=False)
    link = LinkedDevice(loop_end, "mouse")
    app_end.send(loop_messages.SampleMessage((0.5, 0.0, 0.6), False, None, "robot", 1.0))
    assert link.read().grip_closed is False
    # the grip closes, then the app's answer to a launch
    app_end.send(loop_messages.SampleMessage((0.7, 0.2, 0.8), True, None, "robot", 2.0))
    app_end.send(loop_messages.OperatorReady(3.0))
    sample = link.read()
    assert (sample.grip_closed, sample.timestamp) == (True, 2.0)
    np.testing.assert_allclose(sample.position, [0.7, 0.2, 0.8])
    assert link.ready_at() == 3.0
    # a failing read, then the answer: the failure is reported
    app_end.send(loop_messages.DeviceFailed("glove unplugged"))
    app_end.send(loop_messages.OperatorReady(4.0))
    with pytest.raises(RuntimeError, match="glove unplugged"):
        link.read()
    # the newest still wins: a sample after the failure clears it
    app_end.send(loop_messages.SampleMessage((0.6, 0.1, 0.7), False, None, "robot", 5.0))
    assert link.read().timestamp == 5.0
    # a switch: the old device's sample before it is not the new one's
    link.switched("mouse:second", 1)
    app_end.send(loop_messages.SampleMessage((0.4, 0.4, 0.9), True, None, "robot", 6.0))
    app_end.send(loop_messages.HandSwitched(1))
    app_end.send(loop_messages.OperatorReady(7.0))
    assert link.read() is None
    app_end.send(loop_messages.SampleMessage((0.6, -0.3, 0.7), False, None, "robot", 8.0))
    assert link.read().timestamp == 8.0
    app_end.close()
    loop_end.close()


def _process_stopped(pid: int) -> bool:
    """Every thread of ``pid`` is stopped (state T in /proc/PID/task/TID/stat)."""
    tasks = Path(f"/proc/{pid}/task").iterdir()
    return all((t / "stat").read_text().rpartition(")")[2].split()[0] == "T" for t in tasks)


class PressesAtTheLaunch(MouseHand):
    """A hand whose grip closes at a launch, with the loop process stopped from before the
    press until the app has answered the launch (``OperatorReady``, sent when this device's
    ``observe_throw`` returns): both wait in the hand pipe for the same tick, as when they come
    between two ticks."""

    def __init__(self, start: np.ndarray) -> None:
        super().__init__(start=start)
        self.reads = 0
        self.pid = 0
        self.poll_out: Callable[[], bool] = lambda: False
        self.stopped = threading.Event()

    def read(self) -> HandSample | None:
        self.reads += 1
        return super().read()

    def observe_throw(self, start: np.ndarray, velocity: np.ndarray, launch_time: float) -> None:
        # (in the app's receiver) a message after the launch is waiting for it: the receiver
        # reads it right after its answer, and the test lets the loop process go on there
        wait_for(self.poll_out, what="a frame after the launch")
        os.kill(self.pid, signal.SIGSTOP)
        wait_for(lambda: _process_stopped(self.pid), what="the loop process to stop")
        self.stopped.set()
        reads = self.reads
        self.set_grip(True)
        # the third read is after the second one's send: the press is in the pipe
        wait_for(lambda: self.reads >= reads + 3, what="the pump to send the press")


def test_a_grip_pressed_at_a_launch_reaches_the_loop_process() -> None:
    """The press came just before the app's answer to the launch; the loop process dropped it
    (the newest message was the answer) and the arm kept the grip open for good."""
    v0, point = a_throw_and_its_catch_point()
    hand = PressesAtTheLaunch(point)
    hand.connect()
    continued = threading.Event()

    def on_frame(frame: control.FrameState) -> None:
        if hand.stopped.is_set() and not continued.is_set():
            continued.set()  # the answer is in the hand pipe, behind the press
            os.kill(hand.pid, signal.SIGCONT)

    loop = LoopProcess(SC, hand, rng=np.random.default_rng(0), on_frame=on_frame)
    hand.pid, hand.poll_out = loop.process.pid, loop._out.poll
    try:
        loop.start()
        wait_for(lambda: np.allclose(loop.latest.tcp, point, atol=1e-6), what="the arm at the hand")
        assert not loop.latest.grip_closed
        loop.submit(control.ThrowCommand(velocity=v0))
        wait_for(continued.is_set, what="the loop process to go on")
        wait_for(lambda: loop.latest.grip_closed, what="the loop to close the grip")
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.kill(hand.pid, signal.SIGCONT)
        loop.stop()
    assert loop.exitcode == 0


class TrackedHand(DisconnectedDevice):
    """A tracked hand: a new sample at every read, each a large message (a long ``source``),
    so that the hand pipe holds only a few of them."""

    spec = "tracker"

    def __init__(self) -> None:
        self.reads = 0

    def read(self) -> HandSample | None:
        self.reads += 1
        return HandSample(
            np.array([0.55, 0.0, 0.65]), False, float(self.reads), frame="robot", source="x" * 4096
        )


def test_the_hand_pipe_is_drained_while_a_policy_drives() -> None:
    """While a policy drove, the loop read no sample: the hand pipe filled up, the app's pump
    blocked in its send (the app's last sample, which the Calibrate tab captures, froze; a
    stop waited for the pump's timeout), and the hand took over from old samples."""
    hand = TrackedHand()
    loop = LoopProcess(SC, hand, rng=np.random.default_rng(0))
    try:
        loop.start()
        loop.submit(control.SetPolicy(FixedTarget(np.array([0.6, 0.0, 0.7]))))
        wait_for(lambda: loop.latest.autonomous, what="the policy to drive")
        # far more samples than the pipe holds (64 KiB: about 15 of them) go across
        reads = hand.reads
        wait_for(lambda: hand.reads > reads + 200, what="the pump to go on reading")
        stamp = loop.last_sample.timestamp
        wait_for(lambda: loop.last_sample.timestamp > stamp, what="the app's last sample to move")
        pump = loop._pump
    finally:
        loop.stop()
    assert loop.exitcode == 0
    assert pump is not None and not pump.is_alive()  # it ended on the stop, not blocked in a send
