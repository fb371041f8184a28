"""MuJoCo in the control loop: the driven arm tick by tick, both verdicts per throw, and the
demonstrations recorded through physics (``demo --physics mujoco``)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mujoco")

from test_physics_mujoco import _moved_sideways, _waiting_catches

from vrcatch_web import (
    cli,
    control,
    experiments,
    kinematics,
    learning,
    oracle,
    sessions,
    timing,
    world,
)
from vrcatch_web import physics_mujoco as pm
from vrcatch_web.inputs.base import HandSample, InputStatus

SC = world.DEFAULT_SCENARIO
MJ = dataclasses.replace(SC, physics="mujoco")
V_MAX = kinematics.VELOCITY_LIMITS
A_MAX = timing.acceleration_limits()


def test_track_target_keeps_the_limits_and_reaches_a_goal_that_stays():
    q = kinematics.HOME_Q.copy()
    goal = q + np.array([2.0, -0.4, 0.7, 0.05, 1.5, -2.5])
    v = np.zeros(6)
    dt = SC.physics_dt
    qs, vs = [q], [v]
    for _ in range(480):
        q, v = timing.track_target(q, v, goal, dt, V_MAX, A_MAX)
        qs.append(q)
        vs.append(v)
    qs, vs = np.array(qs), np.array(vs)
    assert (np.abs(vs) <= V_MAX * (1 + 1e-12)).all()
    assert (np.abs(np.diff(vs, axis=0)) <= A_MAX * dt * (1 + 1e-9)).all()
    np.testing.assert_allclose(qs[-1], goal, atol=1e-9)
    # no joint gets there sooner than its own trapezoid from rest allows
    arrive = np.argmax(np.abs(qs - goal) < 1e-6, axis=0) * dt
    assert (arrive >= timing.joint_move_time(goal - qs[0], V_MAX, A_MAX) - dt).all()
    with pytest.raises(ValueError, match="q, v and goal must end in 6 joints"):
        timing.track_target(q[:5], v[:5], goal, dt, V_MAX, A_MAX)
    with pytest.raises(ValueError, match="dt must be a positive"):
        timing.track_target(q, v, goal, 0.0, V_MAX, A_MAX)


def test_the_loop_world_arm_under_a_step_goal_keeps_the_kr6_speed_limits():
    world_ = pm.LoopWorld(MJ)
    goal = kinematics.HOME_Q + np.array([1.2, 0.4, -0.6, 0.8, 0.0, 1.0])
    qs = [world_.q]
    for _ in range(round(1.5 / SC.physics_dt)):
        world_.step(goal, False)
        qs.append(world_.q)
    qs = np.array(qs)
    speed = np.abs(np.diff(qs, axis=0)) / SC.physics_dt
    assert (speed <= 1.02 * V_MAX).all()
    near = np.all(np.abs(qs - goal) < 0.01, axis=1)
    assert near.any()
    t_reached = int(np.argmax(near)) * SC.physics_dt
    slowest = float(timing.joint_move_time(goal - kinematics.HOME_Q, V_MAX, A_MAX).max())
    assert slowest - 0.02 <= t_reached < slowest + 0.2
    np.testing.assert_allclose(world_.tcp_pose(), kinematics.fk_tcp(qs[-1]))
    assert world_.gap == pytest.approx(2 * 0.05, abs=1e-3)  # the fingers stayed open


@pytest.mark.parametrize("scale", [1.0, 0.5])
def test_the_loop_world_ball_flies_as_the_paper_model_at_any_time_scale(scale):
    """Arm still, fingers open: a ball thrown sideways follows world.simulate_flight; at a
    time scale the whole world runs slower (flight seconds per tick = scale / physics_hz)."""
    world_ = pm.LoopWorld(MJ)
    world_.set_time_scale(scale)
    start, velocity = SC.start, np.array([0.0, 2.0, 3.0])
    world_.launch(start, velocity)
    balls = []
    for _ in range(200):
        world_.step(kinematics.HOME_Q, False)
        balls.append(world_.ball)
    times = scale * SC.physics_dt * np.arange(1, 201)
    ref, _ = world.simulate_flight(start, velocity, times, SC)
    assert np.abs(np.array(balls) - ref).max() < 1e-6
    assert not world_.touch.any()
    with pytest.raises(ValueError, match="time scale must be in"):
        world_.set_time_scale(0.0)


class _Hand:
    """A scripted operator in the robot frame: the hand still at ``position`` with the
    gripper's ``orientation``, the grip closing at ``close_at`` (loop time)."""

    spec = "scripted"

    def __init__(self, clock, position, orientation, close_at):
        self.clock, self.position, self.orientation = clock, position, orientation
        self.close_at = close_at

    def connect(self):
        pass

    def disconnect(self):
        pass

    def status(self):
        return InputStatus(connected=True)

    def read(self):
        now = self.clock.now()
        return HandSample(
            position=self.position,
            grip_closed=now >= self.close_at,
            timestamp=now,
            frame="robot",
            orientation=self.orientation,
        )


def _one_throw(start, velocity, q, close):
    clock = control.SimClock()
    pose = kinematics.fk_tcp(q)
    hand = _Hand(clock, pose[:3, 3], pose[:3, :3], close)
    loop = control.ControlLoop(MJ, hand, clock=clock, q0=q)
    loop.submit(control.ThrowCommand(velocity=velocity, start=start))
    while loop.busy:
        loop.step()
    return loop.last_record, loop


def test_a_ball_into_the_loop_gripper_closing_on_time_is_held_and_late_is_dropped():
    """The loop's physical rule on the operator's grip: the hand waits facing the ball; closed
    on the plan's time the ball is held (both verdicts say caught), closed 150 ms late it is
    dropped although the paper's sphere still credits the catch."""
    start, velocity, q, close = _waiting_catches(n=2)
    for i in range(2):
        record, loop = _one_throw(start[i], velocity[i], q[i], close[i])
        assert record.outcome == "caught"
        assert record.extra["physics"] == "mujoco"
        assert record.extra["physical_caught"] and record.extra["sphere_caught"]
        assert record.catch_time == pytest.approx(record.extra["sphere_t"])
        # held for the hold time: the throw ended hold_time after the hold began
        assert record.series["t"][-1] >= record.extra["hold_start"] + 0.5 - 1e-9
        frame = loop.latest
        assert frame.physics == "mujoco" and frame.ball_caught
        # the fingers rest on the ball: the gap is about its diameter, not closed
        assert 0.05 < frame.finger_gap < 0.07
        late, _ = _one_throw(start[i], velocity[i], q[i], close[i] + 0.15)
        assert late.outcome == "missed" and late.catch_tcp is None
        assert late.extra["sphere_caught"] and not late.extra["physical_caught"]


def test_the_loop_steps_its_world_as_the_batch_does():
    """The hand waiting on the flight (the arm still) and the grip closing at a tick's start:
    the control loop's MuJoCo world is the batch's.  The same ball at every tick (1e-6 m), the
    same touches, the same verdicts and the same hold start (the start of the first held tick),
    when the fingers close early in front of the ball or on the plan's time."""
    start, velocity, q, close = _waiting_catches(n=3)
    dt = SC.physics_dt
    verdicts = set()
    for shift in (-0.04, 0.0):
        on_tick = np.ceil((close + shift) / dt - 1e-9) * dt
        # as long as the loop may run a throw (to max_flight_time + hold_time)
        longest = SC.max_flight_time + pm.PhysicsParams().hold_time
        run = pm.simulate_catches(start, velocity, q, on_tick, SC, q0=q, duration=longest)
        for i in range(len(start)):
            record, _ = _one_throw(start[i], velocity[i], q[i], on_tick[i] - dt / 2)
            k = np.rint(np.array(record.series["t"]) / dt).astype(int)
            ball = np.array(record.series["ball"])
            assert np.abs(ball - run.ball[i, k]).max() < 1e-6
            extra = record.extra
            assert extra["physical_caught"] == bool(run.physical[i])
            assert extra["sphere_caught"] == bool(run.sphere[i])
            if run.physical[i]:
                assert extra["hold_start"] == pytest.approx(run.hold_start[i], abs=1e-9)
            verdicts.add(extra["physical_caught"])
        # touches, tick by tick, on the world alone
        world_ = pm.LoopWorld(MJ, q0=q[0])
        world_.launch(start[0], velocity[0])
        touch = []
        for tick in range(len(run.times) - 1):
            world_.step(q[0], tick * dt >= on_tick[0] - dt / 2)
            touch.append(world_.touch)
        np.testing.assert_array_equal(np.array(touch), run.touch[0, 1:])
    assert verdicts == {True, False}  # both outcomes were compared


def test_a_ball_slipping_out_of_the_loop_gripper_is_not_caught():
    """The hand waits 25 mm sideways (along the faces' width) of the ball's flight and closes on
    time: both fingers touch the ball for over hold_time while it slips out past the faces'
    edge.  The loop calls it a miss, as the batch does; the sphere credits it."""
    start, velocity, q, close = _waiting_catches(n=2)
    moved = _moved_sideways(q, 0.025)
    for i in range(2):
        record, _ = _one_throw(start[i], velocity[i], moved[i], close[i])
        assert record.extra["sphere_caught"]
        assert record.outcome == "missed" and not record.extra["physical_caught"]


def test_the_robot_alone_plans_its_catch_in_the_loop_as_the_batch_does():
    """A policy in the MuJoCo loop: the arm goes to the IK facing the ball and closes on
    catch_plan's time, so the throws the batched autonomous run holds are held here, and only
    those.  The loop's arm follows per joint, the batch's synchronised, and the loop's fingers
    start closing at the first tick from the plan's time: nearly the same motion, not the same
    (other samples than this one differ in about 1 throw of 8)."""
    throws = world.sample_throws(np.random.default_rng(3), 8, SC)
    found = oracle.oracle_catches(throws.start, throws.velocity, SC, mode="realistic")
    batch = pm.autonomous_physics(throws.start, throws.velocity, found.catch_point, SC)
    assert batch.physical.sum() >= 3
    held = []
    for i in range(len(throws.start)):
        point = found.catch_point[i]
        if np.isnan(point[0]):
            continue
        clock = control.SimClock()
        rest = _Hand(clock, kinematics.fk_tcp(kinematics.HOME_Q)[:3, 3], None, np.inf)
        loop = control.ControlLoop(MJ, rest, clock=clock, policy=lambda s, v, p=point: p)
        loop.submit(control.ThrowCommand(velocity=throws.velocity[i], start=throws.start[i]))
        while loop.busy:
            loop.step()
        record = loop.last_record
        assert record.controller == "policy"
        held.append(record.extra["physical_caught"])
    planned = ~np.isnan(found.catch_point[:, 0])
    assert held == batch.physical[planned].tolist()


def test_catching_with_the_hand_is_the_paper_models_rule():
    with pytest.raises(ValueError, match="with physics 'mujoco' the fingers catch"):
        control.ControlLoop(MJ, _Hand(None, SC.start, None, 0.0), catch_with="hand")


def test_a_demo_recorded_through_physics_reloads_and_trains(tmp_path: Path, capsys):
    """``demo --physics mujoco``: the session says physics mujoco, every throw has both
    verdicts, the catches are physical ones, the arm lags the hand (driven, not teleported),
    and the session loads, shows and trains like any other."""
    base = ["--session", "phys", "--sessions-dir", str(tmp_path), "--seed", "0"]
    assert cli.main(["demo", "--physics", "mujoco", "--fast-demos", *base]) == 2
    refusal = " ".join(capsys.readouterr().err.split())  # rich wraps the line
    assert "with physics 'mujoco' the demonstrations step the control loop" in refusal
    assert cli.main(["demo", "--physics", "mujoco", "--grasps", "3", *base]) == 0
    session = sessions.load_session("phys", tmp_path)
    assert session.meta["physics"] == "mujoco"
    assert session.meta["scenario"]["physics"] == "mujoco"
    assert session.meta["schema_version"] == sessions.SCHEMA_VERSION
    throws = session.throws
    assert sum(r.outcome == "caught" for r in throws) == 3
    for r in throws:
        assert r.extra["physics"] == "mujoco"
        assert r.extra["physical_caught"] == (r.outcome == "caught")
        if r.outcome == "caught":
            assert r.catch_tcp is not None and np.isfinite(r.series["q"]).all()
    # driven: the recorded arm trails the operator's hand while it moves
    lag = [
        np.linalg.norm(kinematics.fk_tcp(r.series["q"])[:, :3, 3] - r.series["hand"], axis=-1)
        for r in throws
    ]
    assert max(float(np.nanmax(x)) for x in lag) > 0.02
    velocities, tcps = sessions.caught_pairs(session)
    assert velocities.shape == tcps.shape == (3, 3)
    capsys.readouterr()
    assert cli.main(["sessions", "show", "phys", "--sessions-dir", str(tmp_path)]) == 0
    shown = capsys.readouterr().out
    assert "physics" in shown and "mujoco" in shown and "sphere catches" in shown

    dataset = learning.Dataset.from_sessions(["phys"], sessions_dir=tmp_path)
    assert len(dataset) == 3
    split = dataset.split(2, n_test_sets=1, test_size=1, seed=0)
    model = learning.train(
        dataset,
        split,
        learning.domains_for(dataset, MJ),
        learning.TrainSettings(mode="fast", max_iterations=20),
    )
    assert np.isfinite(model.predict(velocities)).all()
    # and a run of the same seed on the paper model is another run: it cannot resume it
    with pytest.raises(ValueError, match="scenario differs"):
        experiments.record_demonstrations(4, seed=0, session="phys", sessions_dir=tmp_path)
