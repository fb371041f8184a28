"""The simulated demonstrator: its catch ratio, its planning and hand motion, the device."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from vrcatch_web import control, experiments, world
from vrcatch_web.inputs import simulated as sim
from vrcatch_web.inputs.base import InputDevice, ObservesThrows
from vrcatch_web.inputs.base import open_input as open_spec

SC = world.DEFAULT_SCENARIO


@pytest.fixture(scope="module")
def throws() -> world.Throws:
    return world.sample_throws(np.random.default_rng(11), 300, SC)


@pytest.fixture(scope="module")
def default_outcome(throws):
    noise = sim.throw_noise(5, np.arange(len(throws)))
    plan = sim.plan_catches(throws.start, throws.velocity, noise, SC)
    return plan, sim.evaluate_plans(throws.start, throws.velocity, plan, SC)


def test_default_operator_catches_about_two_thirds(default_outcome) -> None:
    _plan, out = default_outcome
    ratio = out.caught.mean()
    # the paper's operator: about 600 catches in 900 throws; 300 throws give +-0.03 (1 sigma)
    assert 0.58 <= ratio <= 0.76, ratio


def test_noise_free_operator_catches_nearly_everything(throws) -> None:
    quiet = replace(
        sim.DEFAULT_PARAMS, velocity_noise=0, endpoint_noise=0, close_jitter=0, reaction_jitter=0
    )
    noise = sim.throw_noise(0, np.arange(100))
    plan = sim.plan_catches(throws.start[:100], throws.velocity[:100], noise, SC, quiet)
    out = sim.evaluate_plans(throws.start[:100], throws.velocity[:100], plan, SC)
    assert out.caught.mean() >= 0.9
    # perception noise is what makes the operator miss


def test_catch_points_lie_on_the_flight_inside_the_sphere(throws, default_outcome) -> None:
    plan, out = default_outcome
    idx = np.flatnonzero(out.caught)
    ball = world.ballistic_position(
        throws.start[idx], throws.velocity[idx], out.catch_time[idx], SC.gravity
    )
    gap = np.linalg.norm(ball - out.catch_tcp[idx], axis=1)
    # the step's chord leaves the parabola by at most g dt^2 / 8 (21 um at 240 Hz)
    assert np.all(gap <= SC.detection_radius + 1e-4)
    assert np.all(out.catch_time[idx] >= plan.close_time[idx] - SC.physics_dt)


def test_plan_is_consistent_and_speed_limited(throws, default_outcome) -> None:
    plan, _ = default_outcome
    p = sim.DEFAULT_PARAMS
    found = np.isfinite(plan.catch_time)
    assert found.mean() > 0.95
    assert np.all(plan.move_start >= 0.05)
    distance = np.linalg.norm(plan.target - plan.hand_start, axis=1)
    peak = 1.875 * distance / np.maximum(plan.move_duration, 1e-9)
    assert np.all(peak[found] <= p.peak_speed + 1e-9)
    # the same throw and the same noise give the same plan, batched or one at a time
    noise = sim.throw_noise(5, [7])
    one = sim.plan_catches(throws.start[7], throws.velocity[7], noise, SC)
    np.testing.assert_array_equal(one.target[0], plan.target[7])


def test_hand_follows_minimum_jerk_and_returns_to_rest(default_outcome) -> None:
    plan, _ = default_outcome
    i = int(np.flatnonzero(np.isfinite(plan.catch_time))[0])
    rows = np.array([i])
    t0 = plan.move_start[i]
    t1 = t0 + plan.move_duration[i]
    times = np.array([[0.0, t0, 0.5 * (t0 + t1), t1, plan.ready_time[i] + 0.1]])
    one = sim.CatchPlan(
        **{
            f: getattr(plan, f) if f in ("return_duration", "rest") else getattr(plan, f)[rows]
            for f in sim.CatchPlan.__dataclass_fields__
        }
    )
    pos, closed = sim.hand_state(one, times)
    np.testing.assert_allclose(pos[0, 0], plan.hand_start[i])
    np.testing.assert_allclose(pos[0, 1], plan.hand_start[i])
    np.testing.assert_allclose(pos[0, 2], 0.5 * (plan.hand_start[i] + plan.target[i]))
    np.testing.assert_allclose(pos[0, 3], plan.target[i])
    np.testing.assert_array_equal(pos[0, 4], plan.rest)
    assert not closed[0, 0] and closed[0, 4]
    assert sim.min_jerk(0.0) == 0.0 and sim.min_jerk(1.0) == 1.0


def test_noise_streams_do_not_depend_on_batching() -> None:
    batch = sim.throw_noise(3, np.arange(5))
    single = sim.throw_noise(3, [4])
    np.testing.assert_array_equal(batch.velocity[4], single.velocity[0])
    assert not np.array_equal(batch.velocity[0], batch.velocity[1])


def test_device_spec_and_options() -> None:
    device = open_spec("simulated:seed=3,velocity_noise=0.02")
    assert isinstance(device, sim.SimulatedOperator)
    assert isinstance(device, InputDevice) and isinstance(device, ObservesThrows)
    assert device.seed == 3 and device.params.velocity_noise == 0.02
    with pytest.raises(ValueError, match="unknown simulated-operator option 'speed'"):
        open_spec("simulated:speed=3")
    for bad in ("x", "-1"):  # numpy takes no negative seed: it failed at the first throw
        with pytest.raises(ValueError, match=f"seed must be an integer >= 0, got '{bad}'"):
            open_spec(f"simulated:seed={bad}")
    with pytest.raises(ValueError, match="option 'seed' is given twice"):
        open_spec("simulated:seed=1,seed=2")
    with pytest.raises(ValueError, match="peak_speed"):
        sim.OperatorParams(peak_speed=0.0)
    assert device.read() is None  # not connected
    device.connect()
    sample = device.read()
    assert sample is not None and not sample.grip_closed
    np.testing.assert_array_equal(sample.position, device.params.rest)
    status = device.status()
    assert status.connected and status.extra["simulated"]


@pytest.mark.parametrize(
    "option, said",
    [
        ("plan_step=1e-9", r"'plan_step' must be in \[0.0005, 0.05\] s, got 1e-09"),
        ("plan_step=1e-300", r"'plan_step' must be in \[0.0005, 0.05\] s"),
        ("plan_step=1", r"'plan_step' must be in \[0.0005, 0.05\] s, got 1.0"),
        ("reaction_time=1e9", r"'reaction_time' must be in \[0, 2\] s"),
        ("hold_time=1e9", r"'hold_time' must be in \[0, 10\] s"),
        ("return_time=0", r"'return_time' must be in \(0, 10\] s, got 0.0"),
        ("close_jitter=-0.1", r"'close_jitter' must be in \[0, 1\] s"),
        ("peak_speed=1e6", r"'peak_speed' must be in \(0, 20\] m/s"),
    ],
)
def test_parameters_out_of_their_range_are_refused_naming_it(option: str, said: str) -> None:
    """``plan_step=1e-9`` was taken; the first throw then asked for 3e9 samples per throw."""
    with pytest.raises(ValueError, match=said):
        open_spec(f"simulated:{option}")


def test_device_in_the_control_loop_matches_the_batched_verdict() -> None:
    """Through the real loop, throw by throw, the operator catches exactly what the batched
    evaluation says (the basis of ``--fast-demos``)."""
    loop_run = experiments.record_demonstrations(6, seed=4, max_throws=14)
    fast_run = experiments.fast_demonstrations(6, seed=4, max_throws=14)
    assert loop_run.throws == fast_run.throws
    np.testing.assert_array_equal(loop_run.caught, fast_run.caught)
    np.testing.assert_array_equal(loop_run.velocities, fast_run.velocities)
    np.testing.assert_allclose(loop_run.catch_tcp, fast_run.catch_tcp, atol=1e-9)
    assert loop_run.grasps >= 3


def test_device_plans_on_launch_and_closes() -> None:
    clock = control.SimClock()
    device = sim.SimulatedOperator(seed=1, clock=clock)
    device.connect()
    th = world.sample_throws(np.random.default_rng(2), 1, SC)
    device.observe_throw(th.start[0], th.velocity[0], clock.now())
    plan = device.last_plan
    assert plan is not None and device.throws_seen == 1
    clock.advance(float(plan.close_time[0]) + 0.01)
    sample = device.read()
    assert sample.grip_closed
    assert device.ready_at() == pytest.approx(float(plan.ready_time[0]))


def test_device_read_is_bit_identical_to_the_batched_hand_state(throws) -> None:
    """The device's per-tick scalar path gives exactly what hand_state gives for the plan."""
    n = 40
    noise = sim.throw_noise(4, np.arange(n))
    hand0 = np.random.default_rng(3).uniform([0.3, -0.3, 0.5], [0.8, 0.3, 1.0], (n, 3))
    plan = sim.plan_catches(throws.start[:n], throws.velocity[:n], noise, hand_start=hand0)
    times = np.concatenate(
        [np.linspace(-0.1, 3.0, 301), plan.move_start[:5], plan.close_time[:5], plan.ready_time[:5]]
    )
    times = times[np.isfinite(times)]
    batched_pos, batched_closed = sim.hand_state(plan, np.broadcast_to(times, (n, len(times))))
    for row in range(n):
        one = sim._OnePlan(plan, row)
        for k, t in enumerate(times):
            pos, closed = one.state(float(t))
            assert np.array_equal(pos, batched_pos[row, k]) and closed == batched_closed[row, k]
