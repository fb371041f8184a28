"""The realistic-timing model against worked examples."""

import numpy as np
import pytest

from vrcatch_web import kinematics
from vrcatch_web.timing import acceleration_limits, joint_move_time, move_time


def test_worked_example_a1():
    # A1: 360 deg/s, reached in 0.25 s -> a = 8*pi rad/s^2; v^2/a = pi/2 (90 degrees).
    q0 = np.zeros(6)
    at_boundary = move_time(q0, [np.pi / 2, 0, 0, 0, 0, 0])
    assert at_boundary == pytest.approx(0.5)  # d/v + v/a = 0.25 + 0.25 = 2 sqrt(d/a)
    assert move_time(q0, [np.pi, 0, 0, 0, 0, 0]) == pytest.approx(0.75)  # cruise 0.5 + 0.25
    assert move_time(q0, [np.pi / 4, 0, 0, 0, 0, 0]) == pytest.approx(2 * np.sqrt(1 / 32))


def test_slowest_joint_sets_the_time():
    # A2 is the slowest joint (300 deg/s): moving A1 and A2 by the same angle takes A2's time.
    d = np.pi / 3
    both = move_time(np.zeros(6), [d, d, 0, 0, 0, 0])
    a2_alone = joint_move_time(d, kinematics.VELOCITY_LIMITS[1], acceleration_limits()[1])
    assert both == pytest.approx(float(a2_alone))
    assert both > move_time(np.zeros(6), [d, 0, 0, 0, 0, 0])


def test_batched_and_nan():
    q_to = np.array([[0.1, 0, 0, 0, 0, 0], [np.nan] * 6])
    t = move_time(kinematics.HOME_Q, q_to)
    assert t.shape == (2,)
    assert np.isnan(t[1]) and np.isfinite(t[0])


def test_bad_input():
    with pytest.raises(ValueError, match="ramp_time"):
        acceleration_limits(ramp_time=0)
    with pytest.raises(ValueError, match="6 joints"):
        move_time(np.zeros(5), np.zeros(6))
