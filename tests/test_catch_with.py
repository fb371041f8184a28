"""Catching with the hand (issue 11): the detection sphere follows the operator's hand.

"The ball can be grasped by the virtual robotic arm or by the virtual hand": with
``catch_with="hand"`` the same swept-sphere rule (``world.grasp_test``) runs on the hand's motion
in the robot frame, after the workspace map, even where the arm cannot follow the hand.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from test_control import SC, ScriptedHand, a_throw, catch_point, make_loop

from vrcatch_web import calibration, control, kinematics, sessions, world


def outside_point(p0: np.ndarray, v0: np.ndarray) -> np.ndarray:
    """A point of the ball's path before it enters the workspace, well beyond the arm's reach."""
    t_in = float(world.first_reachable_time(p0, v0, SC))
    point = world.ballistic_position(p0, v0, t_in - 0.12, SC.gravity)
    assert not kinematics.reachable(point[None])[0]
    return point


def tracker_hand(clock, robot_point: np.ndarray, workspace_map) -> ScriptedHand:
    """A tracker-frame hand held still, closed, where the map puts it at ``robot_point``."""
    rotation, scale = np.asarray(workspace_map.rotation), workspace_map.scale
    tracker = rotation.T @ ((robot_point - np.asarray(workspace_map.translation)) / scale)
    return ScriptedHand(clock, tracker, grip=True, frame="tracker")


def run_throw(catch_with: str | None, hand_at: np.ndarray, v0: np.ndarray, tmp_path: Path):
    clock = control.SimClock()
    workspace_map = calibration.default_workspace_map()
    name = f"with-{catch_with}"
    writer = sessions.SessionWriter.create(
        name, meta={"scenario": SC.to_dict(), "input": "scripted"}, sessions_dir=tmp_path
    )
    kwargs = {} if catch_with is None else {"catch_with": catch_with}
    loop = make_loop(
        tracker_hand(clock, hand_at, workspace_map),
        clock,
        workspace_map=workspace_map,
        recorder=writer,
        **kwargs,
    )
    loop.run_for(0.5)  # the arm settles where it can get
    loop.submit(control.ThrowCommand(velocity=v0))
    loop.run_until_idle(max_time=10)
    writer.close()
    return loop, sessions.load_session(name, tmp_path)


def test_the_hand_catches_where_the_arm_cannot(tmp_path: Path) -> None:
    p0, v0 = a_throw(3)
    point = outside_point(p0, v0)

    loop, session = run_throw("hand", point, v0, tmp_path)
    record = loop.last_record
    assert record.outcome == "caught" and record.catch_with == "hand"
    # the sphere was on the hand (robot frame, after the map), not on the arm's tcp
    np.testing.assert_allclose(record.catch_tcp, point, atol=1e-9)
    assert np.linalg.norm(loop.latest.tcp - point) > 0.1  # the arm stayed inside its reach
    ball = record.series["ball"][-1]
    assert np.linalg.norm(ball - point) <= SC.detection_radius + 1e-9
    assert session.throws[0].catch_with == "hand"
    assert session.meta["catch_with"] == "hand"
    assert session.meta["recorded"]["catch_with"] == ["hand"]
    # the caught ball rides with the (still) hand, not with the arm's tcp
    loop.run_for(0.2)
    assert loop.latest.ball_caught
    np.testing.assert_allclose(loop.latest.ball, ball, atol=1e-9)

    loop, session = run_throw(None, point, v0, tmp_path)  # the default: the gripper
    assert loop.catch_with == "gripper"
    record = loop.last_record
    assert record.catch_with == "gripper" and record.outcome == "missed"
    assert session.meta["catch_with"] == "gripper"


def test_gripper_mode_is_unchanged_and_the_mode_switches_per_throw(tmp_path: Path) -> None:
    """Inside the workspace the arm follows the hand, so both modes catch the same ball at the
    same point; SetCatchWith takes effect at the next throw and the record says which."""
    p0, v0 = a_throw(1)
    _, point = catch_point(p0, v0)
    clock = control.SimClock()
    loop = make_loop(ScriptedHand(clock, point, grip=True), clock)
    loop.run_for(0.5)
    loop.submit(control.ThrowCommand(velocity=v0))
    loop.run_until_idle(max_time=10)
    gripper = loop.last_record
    loop.submit(control.SetCatchWith("hand"))
    loop.run_for(0.5)
    loop.submit(control.ThrowCommand(velocity=v0))
    loop.run_until_idle(max_time=10)
    hand = loop.last_record
    assert (gripper.outcome, gripper.catch_with) == ("caught", "gripper")
    assert (hand.outcome, hand.catch_with) == ("caught", "hand")
    np.testing.assert_allclose(hand.catch_tcp, gripper.catch_tcp, atol=1e-6)
    assert hand.catch_time == pytest.approx(gripper.catch_time, abs=1e-9)


def test_the_robot_alone_catches_with_its_gripper() -> None:
    p0, v0 = a_throw(5)
    _, point = catch_point(p0, v0)
    clock = control.SimClock()
    loop = make_loop(
        ScriptedHand(clock, [0.0, 0.6, 0.5], grip=False),
        clock,
        policy=lambda start, velocity: point,
        catch_with="hand",
    )
    loop.submit(control.ThrowCommand(velocity=v0))
    loop.run_until_idle(max_time=10)
    record = loop.last_record
    assert (record.outcome, record.controller, record.catch_with) == ("caught", "policy", "gripper")


def test_catch_with_is_validated() -> None:
    with pytest.raises(ValueError, match="catch_with must be one of \\('gripper', 'hand'\\)"):
        control.SetCatchWith("foot")
    clock = control.SimClock()
    with pytest.raises(ValueError, match="catch_with"):
        make_loop(ScriptedHand(clock, [0.5, 0.0, 0.8]), clock, catch_with="claw")


def test_demo_records_hand_catches_and_says_so(tmp_path: Path) -> None:
    from vrcatch_web import cli, experiments

    summary = experiments.record_demonstrations(
        2, seed=1, session="hand-demo", sessions_dir=tmp_path, catch_with="hand"
    )
    assert summary.grasps == 2
    session = sessions.load_session("hand-demo", tmp_path)
    assert {r.catch_with for r in session.throws} == {"hand"}
    assert session.meta["catch_with"] == "hand" and session.meta["simulated"] is True
    for record in session.throws:
        if record.outcome == "caught":  # the sphere was on the recorded hand at the catch
            ball, hand = record.series["ball"][-1], record.series["hand"][-1]
            assert np.linalg.norm(ball - record.catch_tcp) <= SC.detection_radius + 1e-9
            assert np.linalg.norm(record.catch_tcp - hand) < 0.02  # within one tick's move

    argv = ["demo", "--grasps", "1", "--session", "x", "--sessions-dir", str(tmp_path)]
    assert cli.main([*argv, "--fast-demos", "--catch-with", "hand"]) == 2  # refused, named
    assert not (tmp_path / "x").exists()
    assert cli.build_parser().parse_args(["serve", "--catch-with", "hand"]).catch_with == "hand"


@pytest.mark.parametrize("after_landing", [False, True])
def test_a_sphere_met_in_the_landing_step_catches_only_before_the_landing(
    after_landing: bool, tmp_path: Path
) -> None:
    """The loop's own landing step (from a first throw that nobody catches): a hand just under
    the floor whose sphere the ball enters in that step catches it before the landing instant,
    and not after it, when the ball is on the floor (``world.landing_fraction``)."""
    _, v0 = a_throw(3)
    clock = control.SimClock()
    loop = make_loop(ScriptedHand(clock, [0.0, 0.0, 2.0], grip=False), clock, catch_with="hand")
    loop.submit(control.ThrowCommand(velocity=v0))
    loop.run_until_idle(max_time=10)
    b0, b1 = loop.last_record.series["ball"][-2:]  # the step in which it landed
    f_land = float(world.landing_fraction(b0, b1, SC))
    assert 0.0 < f_land < 1.0
    entry = 0.5 * (1.0 + f_land) if after_landing else 0.5 * f_land
    # the sphere's centre one radius ahead of the ball's position at `entry`, on its line
    ahead = (b1 - b0) / np.linalg.norm(b1 - b0)
    hand = world.lerp(b0, b1, entry) + SC.detection_radius * ahead

    clock = control.SimClock()
    loop = make_loop(ScriptedHand(clock, hand), clock, catch_with="hand")
    loop.submit(control.ThrowCommand(velocity=v0))
    loop.run_until_idle(max_time=10)
    record = loop.last_record
    assert record.outcome == ("missed" if after_landing else "caught")
    if not after_landing:  # caught at the entry, in that step
        t0 = record.series["t"][-2]
        assert record.catch_time == pytest.approx(t0 + entry * SC.physics_dt, abs=1e-9)
