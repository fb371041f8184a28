"""A throw and a catch: one ball from the scenario's start, caught by a gripper waiting on its
path.

Draws a throw the way the app does (:func:`world.sample_throws`: a random velocity whose flight
enters the reachable workspace), finds when the ball first passes where the arm can reach
(:func:`world.first_reachable_time`), puts the closed gripper there, and tests the catch with the
paper's rule (the ball centre inside the detection sphere around the gripper, swept over every
physics step: :func:`oracle.static_gripper_catch`).

    .venv/bin/python examples/02_throw_and_catch.py
"""

from __future__ import annotations

import numpy as np

from vrcatch_web import oracle, world


def main() -> None:
    scenario = world.DEFAULT_SCENARIO
    throws = world.sample_throws(np.random.default_rng(1), 1, scenario)
    start, velocity = throws.start[0], throws.velocity[0]
    t = float(world.first_reachable_time(start, velocity, scenario))
    positions, _ = world.simulate_flight(start, velocity, np.array([t + 0.05]), scenario)
    gripper = positions[0]  # where the ball is 50 ms later
    caught, catch_time = oracle.static_gripper_catch(start, velocity, gripper, scenario)
    print(f"start {np.round(start, 3).tolist()} m, velocity {np.round(velocity, 3).tolist()} m/s")
    print(f"the ball enters the reachable workspace {t:.3f} s after the launch")
    print(f"gripper waiting closed at {np.round(gripper, 3).tolist()} m")
    print(
        f"caught: {bool(caught[0])} at {catch_time[0]:.3f} s "
        f"(detection sphere {100 * scenario.detection_radius:.1f} cm)"
    )
    # a gripper 20 cm off the path misses
    caught, _ = oracle.static_gripper_catch(
        start, velocity, gripper + np.array([0.0, 0.2, 0.0]), scenario
    )
    print(f"20 cm to the side: caught {bool(caught[0])}")


if __name__ == "__main__":
    main()
