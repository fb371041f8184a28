"""The analytic catching oracle and the static-gripper catch rule on hand-built cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vrcatch_web import experiments, kinematics, oracle, timing, world

SCENARIO = world.DEFAULT_SCENARIO
G = SCENARIO.gravity


def _aimed(start: np.ndarray, point: np.ndarray, t: float) -> np.ndarray:
    """Initial velocity that puts a ball launched at ``start`` on ``point`` after ``t`` s."""
    return (point - start - 0.5 * G * t * t) / t


HOME_TCP = kinematics.fk_tcp(kinematics.HOME_Q)[:3, 3]


@pytest.mark.parametrize("mode", ["ideal", "realistic"])
def test_throw_straight_at_the_tcp_is_caught(mode: str) -> None:
    start = np.array([3.0, 0.2, 1.0])
    velocity = _aimed(start, HOME_TCP, 0.6)
    r = oracle.oracle_catches(start, velocity, SCENARIO, mode=mode, step=0.005)
    assert r.caught[0] and r.reachable[0]
    # the earliest reachable point comes no later than the tcp itself, and lies on the flight
    assert r.catch_time[0] <= 0.6 + 1e-9
    on_flight = world.ballistic_position(start, velocity, r.catch_time[0], G)
    np.testing.assert_allclose(r.catch_point[0], on_flight, atol=1e-12)
    # its joint solution really puts the tcp there, inside the limits
    np.testing.assert_allclose(kinematics.fk_tcp(r.q[0])[:3, 3], r.catch_point[0], atol=1e-6)
    limits = kinematics.JOINT_LIMITS
    assert np.all(r.q[0] >= limits[:, 0] - 1e-9) and np.all(r.q[0] <= limits[:, 1] + 1e-9)
    if mode == "realistic":
        assert 0 < r.arrival_time[0] <= r.catch_time[0]
    else:
        assert r.arrival_time[0] == 0.0
    # a gripper waiting at the home tcp catches it too, just before t = 0.6 s
    caught, t_catch = oracle.static_gripper_catch(start, velocity, HOME_TCP, SCENARIO)
    speed = np.linalg.norm(world.ballistic_velocity(velocity, 0.6, G))
    assert caught[0]
    assert 0.6 - SCENARIO.detection_radius / speed - 2e-3 < t_catch[0] < 0.6


def test_throw_out_of_reach_is_not_caught() -> None:
    start = SCENARIO.start
    velocity = np.array([-1.0, 0.0, 1.0])  # lands about 0.6 m in front of the thrower
    assert not world.trajectory_enters_workspace(start, velocity, SCENARIO)
    for mode in oracle.MODES:
        r = oracle.oracle_catches(start, velocity, SCENARIO, mode=mode)
        assert not r.caught[0] and not r.reachable[0]
        assert math.isnan(r.catch_time[0]) and np.isnan(r.catch_point).all()
        assert np.isnan(r.q).all() and math.isnan(r.arrival_time[0])


def test_throw_reachable_only_too_late() -> None:
    """A fast ball crossing the space behind the robot: reachable, but A1 has to turn ~100
    degrees and more, which takes longer than the ball stays there."""
    start = np.array([-0.6, 2.5, 0.8])
    velocity = np.array([0.0, -10.0, 1.0])
    ideal = oracle.oracle_catches(start, velocity, SCENARIO, mode="ideal", step=0.005)
    late = oracle.oracle_catches(start, velocity, SCENARIO, mode="realistic", step=0.005)
    assert ideal.caught[0] and ideal.catch_time[0] < 0.2
    assert late.reachable[0] and not late.caught[0]
    # every reachable sample of the flight would need more time than the ball gives
    landing = float(world.landing_time(start, velocity, SCENARIO))
    times = np.arange(0.0, landing, 0.005)
    points = world.ballistic_position(start, velocity, times, G)
    ok = kinematics.reachable(points)
    q = kinematics.ik_position(points[ok], kinematics.HOME_Q)
    assert np.all(oracle.arrival_times(q) > times[ok])
    # an arm already waiting at the ideal catch configuration gets there in time
    ready = oracle.oracle_catches(
        start, velocity, SCENARIO, mode="realistic", step=0.005, home_q=ideal.q[0]
    )
    assert ready.caught[0] and ready.catch_time[0] == pytest.approx(ideal.catch_time[0])


def test_ideal_oracle_is_the_c3_test() -> None:
    """On the C3 grid, the ideal oracle catches exactly the throws that enter the workspace,
    at the first reachable time: its coverage is the 100 % ceiling."""
    throws = world.sample_throws(np.random.default_rng(5), 300, SCENARIO, require_reachable=False)
    first = world.first_reachable_time(throws.start, throws.velocity, SCENARIO)
    r = oracle.oracle_catches(throws.start, throws.velocity, SCENARIO)
    np.testing.assert_array_equal(r.caught, ~np.isnan(first))
    np.testing.assert_array_equal(r.catch_time[r.caught], first[r.caught])
    real = oracle.oracle_catches(throws.start, throws.velocity, SCENARIO, mode="realistic")
    assert not np.any(real.caught & ~r.caught)  # realism never adds catches
    late = oracle.oracle_catches(
        throws.start, throws.velocity, SCENARIO, mode="realistic", observe_delay=0.4
    )
    assert late.caught.sum() < real.caught.sum()
    assert np.all(late.arrival_time[late.caught] <= late.catch_time[late.caught] + 1e-12)


def test_arrival_time_worked_example() -> None:
    """A1 turning 90 degrees at 360 deg/s with a 0.25 s ramp: accelerate 0.25 s (45 deg),
    then decelerate 0.25 s (45 deg) -- exactly the triangle/trapezoid boundary, 0.5 s."""
    q = kinematics.HOME_Q + np.array([np.pi / 2, 0, 0, 0, 0, 0])
    assert oracle.arrival_times(q) == pytest.approx(0.5, abs=1e-12)
    assert oracle.arrival_times(q, observe_delay=0.2) == pytest.approx(0.7, abs=1e-12)
    np.testing.assert_allclose(
        oracle.arrival_times(q), timing.move_time(kinematics.HOME_Q, q), atol=0
    )
    assert math.isnan(oracle.arrival_times(np.full(6, np.nan)))
    with pytest.raises(ValueError, match="observe_delay"):
        oracle.arrival_times(q, observe_delay=-1.0)


@pytest.mark.parametrize("outside", ["project", "miss"])
def test_static_gripper_matches_autonomous_catching(outside) -> None:
    """With the gripper there from the launch, at the place the autonomous mode puts it, the
    rule is experiments.autonomous_catches'."""
    rng = np.random.default_rng(3)
    throws = world.sample_throws(rng, 200, SCENARIO)
    first = world.first_reachable_time(throws.start, throws.velocity, SCENARIO)
    # targets near the flight: the first reachable point, pushed off by up to 8 cm
    on_path = world.ballistic_position(throws.start, throws.velocity, first, G)
    target = on_path + rng.uniform(-0.08, 0.08, on_path.shape)
    target[::4] += 0.5 * (target[::4] - [0.0, 0.0, 0.4])  # some predictions far outside
    auto = experiments.autonomous_catches(
        lambda start, velocity: target, throws.start, throws.velocity, SCENARIO, outside=outside
    )
    assert (~auto.target_reachable).sum() >= 40
    caught, t_catch = oracle.static_gripper_catch(
        throws.start, throws.velocity, auto.gripper, SCENARIO
    )
    assert 20 < caught.sum() < 200  # both outcomes occur
    np.testing.assert_array_equal(caught, auto.caught)
    np.testing.assert_allclose(t_catch[caught], auto.catch_time[caught], atol=1e-9)


def test_a_sphere_met_only_as_the_ball_lands_is_judged_as_the_loop_judges_it() -> None:
    """Grippers just under each landing point: the ball meets the sphere in its landing step,
    before or after the landing instant.  The oracle and the loop's batched rule
    (``world.first_catch``) agree throw by throw, and a sphere met after the landing is no
    catch (before, the loop's rule caught 36 of a reviewer's 1503 such targets)."""
    rng = np.random.default_rng(5)
    throws = world.sample_throws(rng, 400, SCENARIO)
    t_land = world.landing_time(throws.start, throws.velocity, SCENARIO)
    below = world.ballistic_position(throws.start, throws.velocity, t_land, G)
    # the sphere's top from 2 cm under the landing ball's centre to 5 mm over it
    below[:, 2] -= SCENARIO.detection_radius + rng.uniform(-0.005, 0.02, len(below))
    caught, t_catch = oracle.static_gripper_catch(throws.start, throws.velocity, below, SCENARIO)

    dt = SCENARIO.physics_dt
    n_t = math.ceil(float(t_land.max()) / dt) + 2
    ball, _ = world.simulate_flight(throws.start, throws.velocity, dt * np.arange(n_t), SCENARIO)
    tcp = below[:, None, :]
    closed = np.ones((len(below), n_t - 1), dtype=bool)
    rule, k, fraction = world.first_catch(ball, tcp, tcp, closed, SCENARIO)
    np.testing.assert_array_equal(caught, rule)
    np.testing.assert_allclose(t_catch[caught], dt * (k + fraction)[caught], atol=1e-12)
    assert np.all(t_catch[caught] <= t_land[caught] + 1e-9)
    # the sphere alone (grasp_test over the landing step) was met by more than were caught
    rows = np.arange(len(below))
    met, _ = world.grasp_test(ball[rows, k], ball[rows, k + 1], below, below, np.True_, 0.05)
    assert 20 < caught.sum() < (met | caught).sum() - 20


def test_ready_time_cuts_the_passage() -> None:
    start = np.array([3.0, 0.2, 1.0])
    velocity = _aimed(start, HOME_TCP, 0.6)
    _caught, t_in = oracle.static_gripper_catch(start, velocity, HOME_TCP, SCENARIO)
    # the gripper arrives while the ball is inside the sphere: caught at the arrival
    mid = t_in[0] + 0.003
    caught_mid, t_mid = oracle.static_gripper_catch(
        start, velocity, HOME_TCP, SCENARIO, ready_time=mid
    )
    assert caught_mid[0] and t_mid[0] == pytest.approx(mid, abs=1e-12)
    # the gripper arrives after the ball has gone: missed
    missed, t_none = oracle.static_gripper_catch(
        start, velocity, HOME_TCP, SCENARIO, ready_time=0.62
    )
    assert not missed[0] and math.isnan(t_none[0])
    # NaN target (unreachable prediction) or NaN ready time: never caught
    assert not oracle.static_gripper_catch(start, velocity, np.full(3, np.nan), SCENARIO)[0][0]
    assert not oracle.static_gripper_catch(start, velocity, HOME_TCP, SCENARIO, ready_time=np.nan)[
        0
    ][0]


def test_bad_input_is_refused() -> None:
    with pytest.raises(ValueError, match="mode"):
        oracle.oracle_catches(SCENARIO.start, [-4, 0, 3], SCENARIO, mode="fast")
    with pytest.raises(ValueError, match="velocity"):
        oracle.oracle_catches(SCENARIO.start, [-4, np.nan, 3], SCENARIO)
    with pytest.raises(ValueError, match="step"):
        oracle.oracle_catches(SCENARIO.start, [-4, 0, 3], SCENARIO, step=0.0)
    with pytest.raises(ValueError, match="start"):
        oracle.static_gripper_catch([1.0, 2.0], [-4, 0, 3], HOME_TCP, SCENARIO)
