"""The control loop without the browser: scripted hands against the real physics and recorder."""

from __future__ import annotations

import dataclasses
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from helpers import WAIT, wait_for

from vrcatch_web import calibration, control, kinematics, sessions, world
from vrcatch_web.inputs.base import HandSample, InputStatus

SC = world.DEFAULT_SCENARIO


class ScriptedHand:
    """A device whose hand position and grip are functions of the clock's time."""

    spec = "scripted"

    def __init__(self, clock, position, grip=True, frame="robot", source=""):
        self.clock = clock
        self.position = position
        self.grip = grip
        self.frame = frame
        self.source = source
        self.observed: list[tuple] = []

    def connect(self):
        pass

    def disconnect(self):
        pass

    def read(self):
        t = self.clock.now()
        p = self.position(t) if callable(self.position) else self.position
        g = self.grip(t) if callable(self.grip) else self.grip
        source = self.source(t) if callable(self.source) else self.source
        return HandSample(np.asarray(p, dtype=float), bool(g), t, frame=self.frame, source=source)

    def status(self):
        return InputStatus(connected=True)


class WatchingHand(ScriptedHand):
    def observe_throw(self, start, velocity, launch_time):
        self.observed.append((start, velocity, launch_time))


def a_throw(seed: int = 1) -> tuple[np.ndarray, np.ndarray]:
    throws = world.sample_throws(np.random.default_rng(seed), 1, SC)
    return throws.start[0], throws.velocity[0]


def catch_point(p0: np.ndarray, v0: np.ndarray) -> tuple[float, np.ndarray]:
    """A reachable point of the ball's path a little after it enters the workspace."""
    t_in = float(world.first_reachable_time(p0, v0, SC))
    ts = t_in + np.arange(0.0, 0.5, 0.01)
    n = ts.size
    pts = world.ballistic_position(np.tile(p0, (n, 1)), np.tile(v0, (n, 1)), ts, SC.gravity)
    ok = kinematics.reachable(pts) & (pts[:, 2] > 0.2)
    i = int(np.flatnonzero(ok)[min(3, ok.sum() - 1)])
    return float(ts[i]), pts[i]


def make_loop(device, clock, **kwargs) -> control.ControlLoop:
    return control.ControlLoop(SC, device, clock=clock, rng=np.random.default_rng(0), **kwargs)


def test_scripted_hand_catches_and_the_record_reaches_the_session(tmp_path: Path) -> None:
    p0, v0 = a_throw()
    t_catch, point = catch_point(p0, v0)
    clock = control.SimClock()
    writer = sessions.SessionWriter.create(
        "caught", meta={"scenario": SC.to_dict(), "input": "scripted"}, sessions_dir=tmp_path
    )
    frames: list[control.FrameState] = []
    loop = make_loop(ScriptedHand(clock, point), clock, recorder=writer, on_frame=frames.append)
    loop.tick()
    assert loop.latest.hand_reachable
    np.testing.assert_allclose(loop.latest.tcp, point, atol=1e-6)  # the tcp is on the hand
    loop.submit(control.ThrowCommand(velocity=v0))
    loop.run_until_idle(max_time=10)
    writer.close()

    assert loop.counters == {"caught": 1, "missed": 0, "unreachable": 0, "throws": 1}
    record = sessions.load_session("caught", sessions_dir=tmp_path).throws[0]
    assert record.outcome == "caught"
    np.testing.assert_allclose(record.velocity, v0)
    np.testing.assert_allclose(record.catch_tcp, point, atol=1e-6)
    # the ball entered the detection sphere just before it would have passed the hand
    assert 0.0 < t_catch - record.catch_time < 2 * SC.detection_radius / np.linalg.norm(v0) + 0.05
    ball_at_catch = world.ballistic_position(p0, v0, record.catch_time, SC.gravity)
    assert np.linalg.norm(ball_at_catch - point) == pytest.approx(SC.detection_radius, abs=1e-3)
    series = record.series
    assert series["t"].shape[0] == series["q"].shape[0] == series["ball"].shape[0] > 10
    assert np.all(np.diff(series["t"]) > 0)
    # the caught ball rides with the gripper afterwards
    assert frames and loop.latest.ball_caught
    # (the catch point is on the step's chord, within g dt^2 / 8 of the parabola)
    np.testing.assert_allclose(loop.latest.ball - loop.latest.tcp, ball_at_catch - point, atol=1e-4)
    # scene frames come at scene_hz, not at the physics rate
    gaps = np.diff([f.t for f in frames])
    assert np.all(gaps >= 1.0 / SC.scene_hz - 1e-9)
    assert np.mean(gaps) < 1.0 / SC.scene_hz + SC.physics_dt


def test_a_throw_records_which_of_the_devices_inputs_made_its_samples() -> None:
    """A device with two kinds of input (a WebXR controller and a tracked hand) says which made
    each sample; the record counts the operator's ticks per source.  A device with one kind
    records none, and neither does the robot's own throw."""
    p0, v0 = a_throw()
    _, point = catch_point(p0, v0)
    clock = control.SimClock()
    switch: list[float] = []

    def source(t: float) -> str:  # the controller until the switch, the hand after it
        return "controller/right" if not switch or t < switch[0] else "hand/right"

    hand = ScriptedHand(clock, point, source=source)
    loop = make_loop(hand, clock)
    loop.tick()
    switch.append(clock.now() + 0.2)
    loop.submit(control.ThrowCommand(velocity=v0))
    loop.run_until_idle(max_time=10)
    record = loop.last_record
    assert record is not None and record.outcome == "caught"
    counts = record.extra["input_sources"]
    assert set(counts) == {"controller/right", "hand/right"}
    assert sum(counts.values()) == record.series["t"].size
    ticks = round(0.2 / SC.physics_dt)
    assert abs(counts["controller/right"] - ticks) <= 1

    hand.source = ""
    loop.submit(control.ThrowCommand(velocity=v0))
    loop.run_until_idle(max_time=10)
    assert "input_sources" not in loop.last_record.extra

    hand.source = "hand/left"
    loop.tick()  # the loop's newest sample is the hand's when the robot takes over
    assert loop.last_sample.source == "hand/left"
    loop.policy = lambda start, velocity: point
    loop.submit(control.ThrowCommand(velocity=v0))
    loop.run_until_idle(max_time=10)
    assert loop.last_record.controller == "policy"
    assert "input_sources" not in loop.last_record.extra


def test_a_new_hand_input_is_framed_at_once_and_frames_stay_at_most_input_frame_hz() -> None:
    p0, v0 = a_throw()
    _, a = catch_point(p0, v0)
    b = a + np.array([0.0, 0.0, 0.05])
    dt, period = SC.physics_dt, 1.0 / SC.scene_hz
    assert SC.scene_hz < control.INPUT_FRAME_HZ < SC.physics_hz
    assert dt < 1.0 / control.INPUT_FRAME_HZ < period / 2 + dt
    # the hand moves half a scene period after a scheduled frame (the frames' timeline starts
    # at t = 0), then one tick after one: on a schedule alone the move would be shown a half
    # period late, and a gap of 1 / INPUT_FRAME_HZ counted from the scheduled frame would hold
    # the second a tick
    for offset in (period / 2, dt):
        jump = 10 * period + offset
        clock = control.SimClock()
        frames: list[control.FrameState] = []
        hand = ScriptedHand(clock, lambda t, jump=jump: a if t < jump - 1e-9 else b)
        loop = make_loop(hand, clock, on_frame=frames.append)
        loop.run_for(20 * period)
        times = np.array([f.t for f in frames])
        shown = next(f for f in frames if np.allclose(f.tcp, b, atol=1e-6))
        assert jump - 1e-9 <= shown.t < jump + dt - 1e-9, offset  # the tick that read the move
        # a still hand: frames at scene_hz, before the move and after it (a new timeline)
        assert np.allclose(np.diff(times[times < jump - 1e-9]), period)
        assert np.allclose(np.diff(times[times >= shown.t - 1e-9]), period)

    # a hand that moves on every tick: a frame as often as INPUT_FRAME_HZ allows, no more
    clock = control.SimClock()
    frames = []
    hand = ScriptedHand(clock, lambda t: a + np.array([0.0, 0.0, 0.01 * t]))
    loop = make_loop(hand, clock, on_frame=frames.append)
    loop.run_for(20 * period)
    gaps = np.diff([f.t for f in frames])
    assert len(gaps) > 30
    np.testing.assert_allclose(gaps, 1.0 / control.INPUT_FRAME_HZ, atol=1e-9)


def test_a_failing_device_read_is_shown_and_the_arm_holds() -> None:
    clock = control.SimClock()
    hand = ScriptedHand(clock, [0.5, 0.3, 0.8])
    loop = make_loop(hand, clock)
    loop.tick()
    tcp = loop.latest.tcp.copy()

    def unplugged():
        raise ConnectionError("glove unplugged")

    hand.read = unplugged
    loop.tick()
    assert loop.latest.message == "input scripted: glove unplugged"
    np.testing.assert_array_equal(loop.latest.tcp, tcp)  # held where it was
    del hand.read  # the device reads again: the message goes
    loop.tick()
    assert loop.latest.message == ""


class OrientedHand(ScriptedHand):
    """A scripted hand whose samples carry ``orientation`` (None, a rotation, or not one)."""

    orientation: object = None

    def read(self):
        sample = super().read()
        return dataclasses.replace(sample, orientation=self.orientation)


@pytest.mark.parametrize(
    ("orientation", "said"),
    [
        (np.full((3, 3), np.nan), "hand orientation refused"),
        (np.zeros((3, 3)), "hand orientation refused"),
        (np.diag([1.0, 1.0, -1.0]), "hand orientation refused"),  # a mirror
        (np.eye(4), "sample refused"),  # through the workspace map
    ],
)
def test_a_bad_sample_mid_throw_is_refused_and_the_throw_still_recorded(
    orientation, said, tmp_path: Path
) -> None:
    """A tracker sample whose orientation is no rotation (or whose position is not finite)
    used to raise from the tick: the throw in flight was abandoned and never recorded.  Now
    the sample is refused, the panel's message says why, the arm holds, and the throw ends
    and is written as any other."""
    p0, v0 = a_throw()
    _, point = catch_point(p0, v0)
    clock = control.SimClock()
    writer = sessions.SessionWriter.create(
        "bad", meta={"scenario": SC.to_dict(), "input": "scripted"}, sessions_dir=tmp_path
    )
    hand = OrientedHand(clock, point, frame="tracker")
    loop = make_loop(
        hand, clock, recorder=writer, workspace_map=calibration.WorkspaceMap.identity()
    )
    loop.tick()
    hand.orientation = np.eye(3)
    loop.tick()
    assert loop.latest.message == ""
    loop.submit(control.ThrowCommand(velocity=v0))
    loop.tick()
    hand.orientation = orientation  # mid-flight
    loop.tick()
    assert said in loop.latest.message and loop.stats.tick_errors == 0
    hand.orientation, hand.position = None, [np.nan, 0.0, 1.0]
    loop.tick()
    assert "position [nan, 0.0, 1.0] is not 3 finite numbers" in loop.latest.message
    loop.run_until_idle(max_time=10)
    writer.close()
    assert loop.counters["throws"] == 1 and loop.stats.tick_errors == 0
    assert len(sessions.load_session("bad", sessions_dir=tmp_path).throws) == 1


def test_a_throw_is_recorded_with_the_input_it_was_launched_with() -> None:
    """An input switched mid-flight (the panel's Source) relabelled the throw: a simulated
    operator's throw recorded as the mouse's, a person's."""
    p0, v0 = a_throw()
    _, point = catch_point(p0, v0)
    clock = control.SimClock()
    simulated = ScriptedHand(clock, point)
    simulated.spec = "simulated:seed=1"
    person = ScriptedHand(clock, point)
    person.spec = "mouse"
    records: list[sessions.ThrowRecord] = []
    loop = make_loop(simulated, clock, on_throw_end=records.append)
    loop.submit(control.ThrowCommand(velocity=v0))
    loop.tick()
    loop.tick()
    assert loop.busy
    loop.submit(control.SetDevice(person))
    loop.run_until_idle(max_time=10)
    (record,) = records
    assert (record.input, record.simulated) == ("simulated:seed=1", True)


@pytest.mark.parametrize("seed", [-1, 2**64, 1.5, True])
def test_a_throw_seed_the_record_cannot_hold_is_refused_when_asked(seed) -> None:
    """A seed out of the record's range was taken, the throw counted, and its record then
    refused by the recorder: a throw lost."""
    with pytest.raises(ValueError, match=r"seed must be an integer in \[0, 2\*\*63\)"):
        control.ThrowCommand(velocity=[1.0, 0.0, 1.0], seed=seed)
    assert control.ThrowCommand(velocity=[1.0, 0.0, 1.0], seed=2**63 - 1).seed == 2**63 - 1


def test_open_hand_misses_the_same_throw() -> None:
    p0, v0 = a_throw()
    _, point = catch_point(p0, v0)
    clock = control.SimClock()
    loop = make_loop(ScriptedHand(clock, point, grip=False), clock)
    loop.submit(control.ThrowCommand(velocity=v0))
    loop.run_until_idle(max_time=10)
    assert loop.counters["missed"] == 1 and loop.counters["caught"] == 0
    assert loop.last_record.outcome == "missed"
    assert loop.last_record.catch_tcp is None
    # the throw ended at landing: the last ball sample is at the floor
    assert loop.last_record.series["ball"][-1, 2] <= SC.floor_z + SC.ball_radius + 1e-9


@pytest.mark.parametrize(
    ("close_at", "open_at", "expected"),
    [
        (-0.30, None, "caught"),  # closed well before the ball arrives
        (-0.02, None, "caught"),  # closed just in time (ball enters the sphere ~10 ms early)
        (+0.10, None, "missed"),  # closed after the ball went through
        (-0.30, -0.15, "missed"),  # opened again before it arrived
    ],
)
def test_grip_timing(close_at: float, open_at: float | None, expected: str) -> None:
    p0, v0 = a_throw()
    t_catch, point = catch_point(p0, v0)
    clock = control.SimClock()
    launch = {"t": None}

    def grip(t: float) -> bool:
        if launch["t"] is None:
            return False
        rel = t - launch["t"] - t_catch
        return rel >= close_at and (open_at is None or rel < open_at)

    device = WatchingHand(clock, point, grip=grip)
    loop = make_loop(device, clock)
    loop.tick()
    launch["t"] = clock.now()
    loop.submit(control.ThrowCommand(velocity=v0))
    frames = []
    while True:
        frames.append(loop.tick())
        if not loop.busy:
            break
    assert loop.last_record.outcome == expected
    # the gripper follows the hand's grip in the same tick
    for f in frames[:-1]:
        assert f.grip_closed == grip(f.t)
    assert device.observed and device.observed[0][2] == pytest.approx(launch["t"])


def test_a_fast_hand_still_catches_thanks_to_the_swept_test() -> None:
    """The hand jumps across the ball's path between two ticks; a per-tick test would miss."""
    p0, v0 = a_throw()
    t_catch, point = catch_point(p0, v0)
    velocity_dir = v0 / np.linalg.norm(v0)
    side = np.cross(velocity_dir, [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side)
    clock = control.SimClock()
    launch = {"t": 0.0}

    def position(t: float) -> np.ndarray:
        # left of the path before the ball arrives, right of it just after (0.3 m jump)
        rel = t - launch["t"] - t_catch
        return point + (0.15 if rel >= 0 else -0.15) * side

    loop = make_loop(ScriptedHand(clock, position, grip=True), clock)
    loop.tick()
    launch["t"] = clock.now()
    loop.submit(control.ThrowCommand(velocity=v0))
    loop.run_until_idle(max_time=10)
    ball_samples = loop.last_record.series["ball"]
    hand_samples = loop.last_record.series["hand"]
    dist = np.linalg.norm(ball_samples - hand_samples, axis=1)
    # no tick's sample has the ball inside the sphere; the last sample is the catch instant,
    # found by the swept test between two ticks, where the ball meets the sphere
    assert dist[:-1].min() > SC.detection_radius
    assert dist[-1] == pytest.approx(SC.detection_radius)
    assert loop.last_record.outcome == "caught"


def test_the_catch_sample_has_the_hand_where_it_was_at_the_catch_instant() -> None:
    """The catch's sample is part of a tick after the one before: its hand was the tick's
    end, so its step read as 1/fraction times the hand's speed (``sessions compare``)."""
    p0, v0 = a_throw()
    t_catch, point = catch_point(p0, v0)
    side = np.cross(v0 / np.linalg.norm(v0), [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side)
    speed = 1.5  # m/s across the ball's path, through the catch point at its time
    clock = control.SimClock()
    launch = {"t": 0.0}

    def position(t: float) -> np.ndarray:
        return point + speed * (t - launch["t"] - t_catch) * side

    loop = make_loop(ScriptedHand(clock, position, grip=True), clock)
    loop.tick()
    launch["t"] = clock.now()
    loop.submit(control.ThrowCommand(velocity=v0))
    loop.run_until_idle(max_time=10)
    record = loop.last_record
    assert record.outcome == "caught"
    t, hand = record.series["t"], record.series["hand"]
    last_dt = t[-1] - t[-2]
    assert 0 < last_dt < 0.999 * (t[-2] - t[-3])  # part of a tick
    np.testing.assert_allclose(np.linalg.norm(hand[-1] - hand[-2]) / last_dt, speed, rtol=1e-6)
    np.testing.assert_allclose(hand[-1], hand[-2] + speed * last_dt * side, atol=1e-9)


def test_outside_the_workspace_the_arm_holds_the_nearest_reachable_pose() -> None:
    clock = control.SimClock()
    hand = {"p": np.array([0.6, 0.1, 0.7])}
    loop = make_loop(ScriptedHand(clock, lambda t: hand["p"]), clock)
    inside = loop.tick()
    assert inside.hand_reachable and inside.message == ""
    np.testing.assert_allclose(inside.tcp, hand["p"], atol=1e-6)

    hand["p"] = np.array([2.5, 0.3, 0.9])  # 2.5 m out: beyond the arm's reach
    far = loop.tick()
    assert not far.hand_reachable
    assert "outside the workspace" in far.message
    assert np.all(np.isfinite(far.q))
    # the tcp went towards the hand, to the edge of the workspace
    assert np.linalg.norm(far.tcp - hand["p"]) < np.linalg.norm(inside.tcp - hand["p"]) - 0.4
    np.testing.assert_allclose(kinematics.fk_tcp(far.q)[:3, 3], far.tcp, atol=1e-9)
    shoulder = np.array([0.0, 0.0, SC.kinematic_model.base_height])
    direction = (hand["p"] - shoulder) / np.linalg.norm(hand["p"] - shoulder)
    to_tcp = (far.tcp - shoulder) / np.linalg.norm(far.tcp - shoulder)
    assert direction @ to_tcp > 0.99
    m = SC.kinematic_model
    reach = m.upper_arm + np.hypot(
        m.forearm + m.wrist_to_flange + kinematics.TCP_OFFSET, m.elbow_offset
    )
    # measured from the shoulder's circle in the hand's vertical half-plane (the arm's centre)
    radial = np.hypot(*hand["p"][:2])
    centre = np.array([*(m.shoulder_offset * hand["p"][:2] / radial), m.base_height])
    assert 0.9 * reach < np.linalg.norm(far.tcp - centre) <= reach + 1e-9
    # the point is the one world.gripper_target gives (the autonomous mode's rule too)
    np.testing.assert_allclose(far.tcp, world.gripper_target(hand["p"], SC)[0], atol=1e-9)

    held_q = far.q
    hand["p"] = np.array([0.0, 0.0, -0.6])  # under the floor, on the base's axis: no projection
    below = loop.tick()
    assert not below.hand_reachable and "holds its last reachable pose" in below.message
    np.testing.assert_array_equal(below.q, held_q)

    hand["p"] = np.array([0.5, -0.2, 0.8])  # back inside: it follows again
    back = loop.tick()
    assert back.hand_reachable
    np.testing.assert_allclose(back.tcp, hand["p"], atol=1e-6)


def test_where_the_radial_projection_is_outside_the_joint_limits_the_arm_still_follows() -> None:
    """Above the shoulder the joint limits bite: the hand's radial projection is not reachable,
    so the arm goes to the reachable point world.gripper_target finds toward the shoulder (the
    loop used to hold its last pose there)."""
    m = SC.kinematic_model
    hand = np.array([0.3, 0.0, m.base_height + 1.5])
    centre = np.array([m.shoulder_offset, 0.0, m.base_height])
    reach = m.upper_arm + np.hypot(
        m.forearm + m.wrist_to_flange + kinematics.TCP_OFFSET, m.elbow_offset
    )
    radial = centre + (hand - centre) * world.PROJECTION_FRACTION * reach / np.linalg.norm(
        hand - centre
    )
    assert not world.in_workspace(radial, SC)  # the case this test is about
    expected, inside = world.gripper_target(hand, SC)
    assert not inside and np.isfinite(expected).all()
    clock = control.SimClock()
    loop = make_loop(ScriptedHand(clock, lambda t: hand), clock)
    frame = loop.tick()
    assert not frame.hand_reachable and "nearest reachable point" in frame.message
    np.testing.assert_allclose(frame.tcp, expected, atol=1e-9)


def test_tracker_samples_go_through_the_workspace_map() -> None:
    from vrcatch_web.calibration import default_workspace_map

    wmap = default_workspace_map()
    tracker_point = np.array([0.45, 0.1, -0.05])
    clock = control.SimClock()
    loop = make_loop(ScriptedHand(clock, tracker_point, frame="tracker"), clock, workspace_map=wmap)
    frame = loop.tick()
    np.testing.assert_allclose(frame.hand, wmap.apply(tracker_point))
    assert loop.last_sample.frame == "tracker"  # the raw sample is kept for calibration


def test_deadlines_do_not_drift_and_slow_frames_are_caught_up() -> None:
    clock = control.SimClock()
    stall = {"at": {100: 0.02, 400: 0.5}}  # a 20 ms hiccup, then a half-second stall
    count = {"ticks": 0}
    loop = make_loop(ScriptedHand(clock, [0.6, 0.0, 0.7]), clock)
    original_tick = loop._tick

    def slow_tick(*args, **kwargs):
        out = original_tick(*args, **kwargs)
        count["ticks"] += 1
        extra = stall["at"].get(count["ticks"])
        if extra:
            clock.advance(extra)
        return out

    loop._tick = slow_tick  # every tick of the scheduler goes through _tick
    t0 = clock.now()
    loop.run_for(10.0)
    dt = SC.physics_dt
    # the 20 ms hiccup (< MAX_CATCHUP_TICKS) is caught up: no tick lost for it; the 0.5 s stall
    # drops its ticks instead of running them all back to back afterwards
    expected_dropped = int(0.5 / dt) - 1
    assert abs(loop.stats.dropped_ticks - expected_dropped) <= 1
    assert loop.stats.ticks + loop.stats.dropped_ticks == pytest.approx(10.0 / dt, abs=2)
    # no drift: loop time is exactly on the absolute timeline
    assert clock.now() - t0 == pytest.approx(10.0, abs=dt)
    assert loop.latest.t == pytest.approx(t0 + 10.0 - dt, abs=1.5 * dt)


def test_real_clock_keeps_the_rate() -> None:
    clock = control.RealClock()
    loop = make_loop(ScriptedHand(clock, [0.6, 0.0, 0.7]), clock)
    # 1.5 s of loop time on the real clock (the scheduler the background thread runs), timed
    # by that clock: on a loaded machine a test's own sleep can end late, the loop's cannot
    started = clock.now()
    loop.run_for(1.5)
    wall = clock.now() - started
    elapsed = loop.latest.t - loop.stats.started_at + SC.physics_dt
    assert elapsed == pytest.approx(1.5, abs=0.1)
    assert wall >= elapsed - SC.physics_dt  # the loop never ran ahead of the clock
    # every slot of the timeline was either ticked or (under heavy load) dropped, no more
    slots = loop.stats.ticks + loop.stats.dropped_ticks
    assert slots == pytest.approx(elapsed / SC.physics_dt, abs=1)
    assert loop.stats.ticks >= 0.8 * slots  # on an idle machine: all of them


class FloodedHand(ScriptedHand):
    """A scripted hand that always has a new sample waiting (``WaitsForSamples``, as the loop
    process's link does when the app sends one) and notes, at each read, how far ahead of the
    clock the reading tick's loop time is."""

    def __init__(self, clock, position):
        super().__init__(clock, position)
        self.loop: control.ControlLoop | None = None
        self.waits = 0
        self.leads: list[float] = []

    def wait_for_sample(self, timeout: float) -> bool:
        self.waits += 1
        return True

    def read(self):
        if self.loop is not None:
            self.leads.append(self.loop._t - self.clock.now())
        return super().read()


def test_a_waiting_sample_runs_its_tick_at_once_but_never_more_than_a_tick_ahead() -> None:
    dt = SC.physics_dt
    clock = control.RealClock()
    hand = FloodedHand(clock, [0.6, 0.0, 0.7])
    loop = make_loop(hand, clock)
    hand.loop = loop
    loop.run_for(0.5)
    assert hand.waits > 0
    assert max(hand.leads) > dt / 2  # a tick ran when its sample came, before its loop time
    assert max(hand.leads) <= dt + 1e-9  # and never more than one tick ahead of the clock
    headless = FloodedHand(control.SimClock(), [0.6, 0.0, 0.7])
    make_loop(headless, headless.clock).run_for(0.5)
    assert headless.waits == 0  # simulated time: nothing to wait for


def test_realtime_start_asks_for_sched_fifo_or_says_why_not() -> None:
    clock = control.RealClock()
    loops = {}
    for realtime in (False, True):
        loop = make_loop(ScriptedHand(clock, [0.6, 0.0, 0.7]), clock)
        loop.start(realtime=realtime)
        wait_for(lambda: loop.stats.ticks > 20, what="the loop thread to tick")  # noqa: B023
        policy = os.sched_getscheduler(loop._thread.native_id)
        loop.stop()
        loops[realtime] = (loop.stats.scheduling, policy, loop.stats.ticks)
    assert loops[False][:2] == ("normal", os.SCHED_OTHER)
    scheduling, policy, ticks = loops[True]
    if os.geteuid() == 0:  # root may always ask for SCHED_FIFO
        assert scheduling == f"SCHED_FIFO {control.REALTIME_PRIORITY}"
    if scheduling.startswith("SCHED_FIFO"):
        assert policy == os.SCHED_FIFO
    else:  # refused: the loop still runs, at normal priority, and says why
        assert policy == os.SCHED_OTHER and "refused" in scheduling
    assert ticks > 20  # it ran either way
    # what a refusal looks like (an out-of-range priority is refused even for root)
    refused = control.request_realtime(priority=10_000)
    assert refused.startswith("normal (SCHED_FIFO refused: ")
    assert os.sched_getscheduler(0) == os.SCHED_OTHER


def test_time_scale_slows_the_flight_and_is_recorded() -> None:
    p0, v0 = a_throw()
    ticks = {}
    for scale in (1.0, 0.5):
        clock = control.SimClock()
        loop = make_loop(ScriptedHand(clock, [0.0, 0.6, 0.5], grip=False), clock, time_scale=scale)
        loop.submit(control.ThrowCommand(velocity=v0))
        loop.run_until_idle(max_time=20)
        ticks[scale] = loop.stats.ticks
        assert loop.last_record.time_scale == scale
        # series times are flight seconds: the same landing time whatever the scale
        assert loop.last_record.series["t"][-1] == pytest.approx(
            float(world.landing_time(p0, v0, SC)), abs=2 * SC.physics_dt
        )
    assert ticks[0.5] == pytest.approx(2 * ticks[1.0], rel=0.02)
    with pytest.raises(ValueError, match="time_scale"):
        control.SetTimeScale(3.0)


def test_auto_throw_series_with_pause_and_stop() -> None:
    clock = control.SimClock()
    ends: list[float] = []
    loop = make_loop(
        ScriptedHand(clock, [0.0, 0.6, 0.5], grip=False),
        clock,
        on_throw_end=lambda record: ends.append(clock.now()),
    )
    starts: list[float] = []
    original = loop._launch

    def launch(command, t):
        starts.append(t)
        original(command, t)

    loop._launch = launch
    loop.submit(control.AutoThrow(3, pause=0.5))
    loop.run_until_idle(max_time=60)
    assert loop.counters["throws"] == 3
    for end, next_start in zip(ends[:-1], starts[1:], strict=True):
        assert next_start - end == pytest.approx(0.5, abs=2 * SC.physics_dt)

    loop.submit(control.AutoThrow(50, pause=0.0))
    loop.run_for(0.3)
    loop.submit(control.StopAuto())
    loop.run_until_idle(max_time=60)
    assert loop.counters["throws"] == 4  # the throw in flight finished, no more started
    with pytest.raises(ValueError, match="n"):
        control.AutoThrow(0)


def test_policy_drives_the_robot_and_is_marked_autonomous() -> None:
    p0, v0 = a_throw(5)
    _, point = catch_point(p0, v0)
    clock = control.SimClock()
    seen = []

    def policy(start, velocity):
        seen.append(velocity)
        return point

    loop = make_loop(ScriptedHand(clock, [0.0, 0.6, 0.5], grip=False), clock, policy=policy)
    loop.submit(control.ThrowCommand(velocity=v0))
    loop.run_until_idle(max_time=10)
    assert loop.last_record.outcome == "caught"
    assert loop.last_record.controller == "policy"
    np.testing.assert_allclose(seen[0], v0)


def test_a_model_with_predict_is_a_policy() -> None:
    """The learned network's interface: predict(inputs (N, k)) with k = 3 or 6 (start too)."""
    p0, v0 = a_throw(5)
    _, point = catch_point(p0, v0)

    class Model:
        def __init__(self, n_inputs):
            self.n_inputs = n_inputs
            self.inputs = []

        def predict(self, inputs):
            self.inputs.append(np.asarray(inputs))
            return np.tile(point, (len(inputs), 1))

    for n_inputs in (3, 6):
        model = Model(n_inputs)
        clock = control.SimClock()
        loop = make_loop(ScriptedHand(clock, [0.0, 0.6, 0.5], grip=False), clock, policy=model)
        loop.submit(control.ThrowCommand(velocity=v0))
        loop.run_until_idle(max_time=10)
        assert loop.last_record.outcome == "caught"
        expected = v0 if n_inputs == 3 else np.concatenate([p0, v0])
        np.testing.assert_allclose(model.inputs[0], expected[None, :])


def test_replay_plays_the_recorded_joints_back() -> None:
    p0, v0 = a_throw()
    _, point = catch_point(p0, v0)
    clock = control.SimClock()
    loop = make_loop(ScriptedHand(clock, point), clock)
    loop.submit(control.ThrowCommand(velocity=v0))
    loop.run_until_idle(max_time=10)
    record = loop.last_record
    frames = []
    loop.on_frame = frames.append
    loop.submit(control.Replay(record))
    loop.run_until_idle(max_time=10)
    replayed = [f for f in frames if f.mode == "replay"]
    assert len(replayed) > 10 and all(f.throw_id == record.id for f in replayed)
    assert loop.counters["throws"] == 1  # a replay is not a throw
    # the frames show the recorded joints (time scale 1: the replay clock is the record's)
    recorded_q = np.asarray(record.series["q"])
    for frame in replayed[:: max(1, len(replayed) // 10)]:
        assert any(np.allclose(frame.q, row) for row in recorded_q)
    assert record.outcome == "caught" and replayed[-1].ball_caught


def test_replay_of_a_record_without_joints_follows_the_hand() -> None:
    # batched demonstrations record no joints (NaN): replay solves them from the hand
    p0, v0 = a_throw()
    _, point = catch_point(p0, v0)
    clock = control.SimClock()
    loop = make_loop(ScriptedHand(clock, point), clock)
    loop.submit(control.ThrowCommand(velocity=v0))
    loop.run_until_idle(max_time=10)
    record = loop.last_record
    series = {**record.series, "q": np.full_like(np.asarray(record.series["q"]), np.nan)}
    frames = []
    loop.on_frame = frames.append
    loop.submit(control.Replay(dataclasses.replace(record, series=series)))
    loop.run_until_idle(max_time=10)
    replayed = [f for f in frames if f.mode == "replay"]
    assert replayed and all(np.all(np.isfinite(f.q)) for f in replayed)
    hand_end = np.asarray(record.series["hand"])[-1]
    assert np.linalg.norm(replayed[-1].tcp - hand_end) < 1e-6


def test_a_failing_tick_is_reported_and_the_thread_keeps_running() -> None:
    class Exploding(control.ThrowCommand):
        pass

    p0, v0 = a_throw()
    _, point = catch_point(p0, v0)
    loop = make_loop(ScriptedHand(control.RealClock(), point), control.RealClock())
    original = loop._apply

    def apply(command):
        if isinstance(command, Exploding):
            raise RuntimeError("boom")
        original(command)

    loop._apply = apply
    loop.start()
    try:
        loop.submit(Exploding(velocity=v0))
        assert loop.wait_idle(WAIT)  # (busy covers a submitted command: not a transient)
        assert loop.stats.tick_errors == 1 and "boom" in loop.stats.last_tick_error
        loop.submit(control.ThrowCommand(velocity=v0))  # the loop still runs throws
        assert loop.wait_idle(WAIT) and loop.counters["throws"] == 1
    finally:
        loop.stop()


def test_busy_covers_a_command_taken_off_the_queue_but_not_applied() -> None:
    clock = control.SimClock()
    p0, v0 = a_throw()
    _, point = catch_point(p0, v0)
    loop = make_loop(ScriptedHand(clock, point), clock)
    seen = []
    original = loop._apply

    def apply(command):
        seen.append(loop.busy)  # the command is off the queue here, the throw not yet launched
        original(command)

    loop._apply = apply
    loop.submit(control.ThrowCommand(velocity=v0))
    loop.tick()
    assert seen == [True]


CHILD = textwrap.dedent(
    """
    import sys
    import numpy as np
    from vrcatch_web import control, sessions, world
    from vrcatch_web.inputs.base import HandSample, InputStatus

    class Idle:
        spec = "idle"
        def connect(self): pass
        def disconnect(self): pass
        def status(self): return InputStatus(True)
        def read(self): return HandSample(np.array([0.0, 0.6, 0.5]), False, 0.0)

    writer = sessions.SessionWriter.create(
        "killed", meta={"scenario": world.DEFAULT_SCENARIO.to_dict(), "input": "idle"},
        sessions_dir=sys.argv[1],
    )
    loop = control.ControlLoop(
        world.DEFAULT_SCENARIO, Idle(), clock=control.SimClock(), recorder=writer,
        rng=np.random.default_rng(3),
        on_throw_end=lambda r: print("recorded", r.id, flush=True),
    )
    loop.submit(control.AutoThrow(100000, pause=0.0))
    loop.run_until_idle()
    """
)


def test_kill_during_a_session_keeps_every_finished_throw(tmp_path: Path) -> None:
    proc = subprocess.Popen(
        [sys.executable, "-c", CHILD, str(tmp_path)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    seen = 0
    try:
        while seen < 8:
            line = proc.stdout.readline()
            assert line, proc.stderr.read()
            seen += 1
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    session = sessions.load_session("killed", sessions_dir=tmp_path)
    ids = [r.id for r in session.throws]
    assert len(ids) >= seen and ids == list(range(len(ids)))
    # the lock died with the process: the session can be continued, numbering goes on
    writer = sessions.SessionWriter.open("killed", sessions_dir=tmp_path)
    assert writer.next_id == len(ids)
    clock = control.SimClock()
    loop = make_loop(
        ScriptedHand(clock, [0.0, 0.6, 0.5], grip=False),
        clock,
        recorder=writer,
        next_throw_id=writer.next_id,
    )
    loop.submit(control.ThrowCommand())
    loop.run_until_idle(max_time=10)
    writer.close()
    again = sessions.load_session("killed", sessions_dir=tmp_path)
    assert [r.id for r in again.throws] == [*ids, len(ids)]


# --------------------------------------------------------------------------- the headless fast paths
def test_float_flight_step_is_world_flight_step_bit_for_bit() -> None:
    loop = make_loop(ScriptedHand(control.SimClock(), [0.6, 0.0, 0.8]), control.SimClock())
    rng = np.random.default_rng(3)
    for _ in range(3000):
        p = rng.uniform(-3.0, 3.0, 3)
        v = rng.uniform(-12.0, 12.0, 3)
        h = float(rng.choice([SC.physics_dt, 0.25 * SC.physics_dt, rng.uniform(0.0, 0.01)]))
        p1, v1 = loop._flight_step(p, v, h)
        w1, u1 = world.flight_step(p, v, h, SC)
        assert p1.tobytes() == w1.tobytes() and v1.tobytes() == u1.tobytes()
    # with drag the loop uses world.flight_step itself
    draggy = dataclasses.replace(SC, drag=0.05)
    loop = control.ControlLoop(draggy, loop.device, clock=control.SimClock())
    p1, v1 = loop._flight_step(p, v, SC.physics_dt)
    w1, u1 = world.flight_step(p, v, SC.physics_dt, draggy)
    assert p1.tobytes() == w1.tobytes() and v1.tobytes() == u1.tobytes()


def test_touch_prefilter_never_hides_a_catch() -> None:
    # the loop skips world.grasp_test only where the ball cannot come within the detection
    # radius; random steps around the tcp, many of them grazing the sphere
    loop = make_loop(ScriptedHand(control.SimClock(), [0.6, 0.0, 0.8]), control.SimClock())
    rng = np.random.default_rng(4)
    r = SC.detection_radius
    skipped = hits = 0
    for _ in range(20000):
        c0 = rng.uniform(-1.0, 1.0, 3)
        c1 = c0 + rng.normal(0.0, 0.01, 3)
        direction = rng.normal(size=3)
        b0 = c0 + direction / np.linalg.norm(direction) * rng.uniform(0.0, 4.0 * r)
        b1 = b0 + rng.normal(0.0, 0.04, 3)
        caught, _ = world.grasp_test(b0, b1, c0, c1, np.bool_(True), r)
        may = loop._may_touch(b0, b1, c0, c1)
        hits += bool(caught)
        skipped += not may
        assert may or not bool(caught)
    assert hits > 1000 and skipped > 5000  # both sides are exercised


class _Counting:
    def __init__(self):
        self.records = []

    def append(self, record):
        self.records.append(record)


def test_step_is_tick_without_building_the_frame() -> None:
    # the same simulated demonstrations stepped with tick() and with step(): the same records,
    # and latest (built on demand after step()) is the frame tick() returned
    from vrcatch_web.inputs import simulated

    runs = []
    for use_step in (False, True):
        clock = control.SimClock()
        device = simulated.SimulatedOperator(seed=2, clock=clock)
        device.connect()
        recorder = _Counting()
        loop = make_loop(device, clock, recorder=recorder)
        frames = []
        for i in range(4):
            start, velocity = a_throw(10 + i)
            loop.submit(control.ThrowCommand(velocity=velocity, start=start))
            for _ in range(400):
                if use_step:
                    loop.step()
                    frames.append(loop.latest)
                else:
                    frames.append(loop.tick())
        runs.append((recorder.records, frames))
    (rec_a, fr_a), (rec_b, fr_b) = runs
    assert len(rec_a) == len(rec_b) == 4
    for a, b in zip(rec_a, rec_b, strict=True):
        assert (a.outcome, a.catch_time) == (b.outcome, b.catch_time)
        for key in a.series:
            assert a.series[key].tobytes() == b.series[key].tobytes()
    for a, b in zip(fr_a, fr_b, strict=True):
        assert a.t == b.t and a.mode == b.mode and a.grip_closed == b.grip_closed
        assert a.q.tobytes() == b.q.tobytes() and a.tcp.tobytes() == b.tcp.tobytes()
        assert (a.ball is None) == (b.ball is None)
        assert a.ball is None or a.ball.tobytes() == b.ball.tobytes()
        assert a.counters == b.counters and a.ball_caught == b.ball_caught
    assert any(f.ball_caught for f in fr_b) and any(f.mode == "flight" for f in fr_b)


def _operator_loop(seed: int, scenario: world.Scenario = SC) -> control.ControlLoop:
    """The simulated demonstrator on a SimClock, throws drawn from ``rng`` seeded ``seed``."""
    from vrcatch_web.inputs import simulated

    clock = control.SimClock(0.0)
    device = simulated.SimulatedOperator(f"simulated:seed={seed}", seed=seed, scenario=scenario)
    device.set_clock(clock)
    device.connect()
    return control.ControlLoop(scenario, device, clock=clock, rng=np.random.default_rng(seed))


def _mark_ticks(loop: control.ControlLoop) -> dict[str, bool]:
    """``{"tick": True}`` while one of ``loop``'s ticks runs (every tick goes through _tick)."""
    inside = {"tick": False}
    original_tick = loop._tick

    def tick(*args, **kwargs):
        inside["tick"] = True
        try:
            return original_tick(*args, **kwargs)
        finally:
            inside["tick"] = False

    loop._tick = tick
    return inside


def _watch_ticks(loop: control.ControlLoop, calls: list, monkeypatch) -> None:
    """Note in ``calls`` whether each throw drawn and each record handed on happened inside
    one of ``loop``'s ticks."""
    inside, original_sample = _mark_ticks(loop), world.sample_throws

    def sample_throws(*args, **kwargs):
        calls.append(("draw", inside["tick"]))
        return original_sample(*args, **kwargs)

    monkeypatch.setattr(world, "sample_throws", sample_throws)
    loop.on_throw_end = lambda record: calls.append(("record", inside["tick"], record))


def test_a_paced_loop_records_and_draws_between_ticks_and_keeps_every_throw(monkeypatch) -> None:
    """run_until_idle (the paced loop) builds each record and draws each throw after a tick,
    not in it, and gives the records of the same scheduler whose ticks do it all (as they did
    before; ``step`` keeps its own timeline, a sum of dt), bit for bit."""
    runs = {}
    for name in ("in ticks", "paced"):
        loop = _operator_loop(3)
        calls: list = []
        _watch_ticks(loop, calls, monkeypatch)
        # a throw from another start (its velocity drawn, its C3 verdict computed), then a series
        loop.submit(control.ThrowCommand(start=SC.start + np.array([0.0, 0.05, 0.0])))
        loop.submit(control.AutoThrow(6, pause=0.2))
        if name == "paced":
            loop.run_until_idle()
        else:
            loop._run(lambda loop=loop: not loop.busy, tick=loop.tick)
        monkeypatch.undo()  # the next run watches its own loop
        runs[name] = (loop, calls)
    (inline, inline_calls), (paced, paced_calls) = runs["in ticks"], runs["paced"]
    lines = {
        name: [c[2].to_json_line() for c in calls if c[0] == "record"]
        for name, (_, calls) in runs.items()
    }
    assert len(lines["paced"]) == 7 and lines["paced"] == lines["in ticks"]
    outcomes = {c[2].outcome for c in paced_calls if c[0] == "record"}
    assert "caught" in outcomes and len(outcomes) > 1  # a run with both verdicts
    assert [c[2].extra["enters_workspace"] for c in paced_calls if c[0] == "record"] == [
        bool(world.trajectory_enters_workspace(c[2].start, c[2].velocity, SC))
        for c in paced_calls
        if c[0] == "record"
    ]
    # where the work happened: all of it in the ticks of tick(); in the paced loop's, only the
    # first throw's draw (its command came with the first tick, before any gap)
    assert {c[1] for c in inline_calls} == {True}
    assert [c[1] for c in paced_calls if c[0] == "draw"][:2] == [True, False]
    assert {c[1] for c in paced_calls[1:]} == {False}
    assert sum(c[0] == "draw" for c in paced_calls) == 7  # (idle after the last record: done)
    assert len(paced.stats.between_cpu) == 7 + 6
    assert inline.counters == paced.counters and not paced.busy


def test_a_paced_loop_counts_a_throw_once_its_record_is_handed_on() -> None:
    """The record of a throw is built after the tick that ends it; until then the counters,
    and the frames that carry them, do not show the throw.  So whoever waits on the counters
    finds the record (a loop process sends it before the next frame)."""
    loop = _operator_loop(3)
    inside = _mark_ticks(loop)
    records: list = []
    loop.on_throw_end = lambda record: records.append((record, inside["tick"]))
    seen = []
    marked_tick = loop._tick

    def tick(*args, **kwargs):
        frame = marked_tick(*args, **kwargs)
        shown = None if frame is None else frame.counters["throws"]
        seen.append((dict(loop.counters), len(records), shown))
        return frame

    loop._tick = tick
    loop.submit(control.AutoThrow(4, pause=0.2))
    loop.run_until_idle()
    assert len(records) == 4 and loop.counters["throws"] == 4
    assert not any(in_tick for _, in_tick in records)  # each built in a gap after its tick
    assert [counters["throws"] for counters, _, _ in seen] == [n for _, n, _ in seen]
    assert all(shown in (None, n) for _, n, shown in seen)
    assert all(c["throws"] == c["caught"] + c["missed"] + c["unreachable"] for c, _, _ in seen)


def test_a_throw_that_cannot_be_drawn_fails_its_launch_not_the_gap_before() -> None:
    away = dataclasses.replace(  # every ball flies away from the robot: no throw passes C3
        SC, velocity_min=np.array([8.0, -1.0, 2.0]), velocity_max=np.array([9.0, 1.0, 3.0])
    )
    loop = _operator_loop(3, away)
    loop.run_for(0.05)  # idle: the draw ahead failed, and nothing said so yet
    assert loop.stats.tick_errors == 0 and loop.counters["throws"] == 0
    loop.submit(control.AutoThrow(1))
    with pytest.raises(ValueError, match="widen the velocity box"):
        loop.run_until_idle()


class _Tracked:
    """An object the garbage collector tracks (an instance of a Python class)."""


@pytest.fixture
def small_gc_thresholds():
    """Low collection thresholds (so that collections are certain in a short run), restored."""
    import gc

    thresholds, enabled = gc.get_threshold(), gc.isenabled()
    gc.collect()
    gc.set_threshold(100, 2, 2)
    yield gc
    gc.set_threshold(*thresholds)
    if enabled:
        gc.enable()
    else:
        gc.disable()


def test_collect_garbage_if_due_collects_what_the_automatic_collector_would(
    small_gc_thresholds,
) -> None:
    gc = small_gc_thresholds
    runs = {}
    for mode in ("automatic", "when due"):
        generations: list[int] = []

        def note(phase, info, _generations=generations):
            if phase == "start":
                _generations.append(info["generation"])

        (gc.enable if mode == "automatic" else gc.disable)()
        gc.collect()
        gc.callbacks.append(note)
        try:
            if mode == "when due":
                assert not control.collect_garbage_if_due()  # nothing allocated yet
            kept = []
            for _ in range(12):
                # over the youngest threshold (100): new tracked objects (empty lists would
                # come from the list free list, which the count does not see)
                kept.append([_Tracked() for _ in range(150)])
                if mode == "when due":
                    assert control.collect_garbage_if_due()
        finally:
            gc.callbacks.remove(note)
        runs[mode] = generations
    # the oldest generation over its threshold (2) goes with the younger ones, in the order
    # the automatic collector takes them (which starts more collections: 150 objects a round
    # pass its threshold of 100 every 2/3 of a round)
    assert runs["when due"] == [0, 0, 0, 1] * 3
    assert runs["automatic"][:12] == [0, 0, 0, 1] * 3


class LeakyHand(ScriptedHand):
    """A hand whose every read leaves a reference cycle behind: garbage only the collector frees."""

    def read(self):
        cycle: list = []
        cycle.append(cycle)
        return super().read()


def test_with_automatic_collection_off_the_loop_collects_only_between_ticks(
    small_gc_thresholds,
) -> None:
    gc = small_gc_thresholds
    where = {}
    for mode in ("automatic", "off"):
        clock = control.SimClock()
        loop = make_loop(LeakyHand(clock, [0.6, 0.0, 0.7]), clock)
        inside = _mark_ticks(loop)
        seen = where[mode] = []

        def note(phase, info, _inside=inside, _seen=seen):
            if phase == "start":
                _seen.append(_inside["tick"])

        (gc.enable if mode == "automatic" else gc.disable)()
        gc.collect()
        gc.callbacks.append(note)
        try:
            loop.run_for(1.0)
        finally:
            gc.callbacks.remove(note)
    assert True in where["automatic"]  # what happens without it: collections inside ticks
    assert len(where["off"]) >= 2 and True not in where["off"]  # the leak is collected, in gaps
