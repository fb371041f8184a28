"""Realistic arm timing: how long the KR6 needs to move between two joint configurations.

The paper assumes the gripper is wherever the network says, instantly ("the robot can reach all
points of its workspace at any time").  This module is the alternative: each joint moves with a
trapezoidal velocity profile under the KR6's joint speed limits and an acceleration limit, and
the joints are synchronised so that they all arrive together (a point-to-point move, as a KUKA
controller makes it).  The move time is then the slowest joint's.

Acceleration limits are not published per joint for the KR AGILUS; the default assumes every
joint reaches its top speed in :data:`DEFAULT_RAMP_TIME` = 0.25 s (a = v_max / 0.25 s), a
conservative value for a small, fast arm.  Pass other limits to study their effect.

Pure, batched numpy.
"""

from __future__ import annotations

import numpy as np

from vrcatch_web.kinematics import DEFAULT_MODEL, KinematicParams

__all__ = ["DEFAULT_RAMP_TIME", "acceleration_limits", "joint_move_time", "move_time"]

#: seconds each joint needs to go from rest to its top speed (defines the acceleration limit)
DEFAULT_RAMP_TIME = 0.25


def acceleration_limits(
    model: KinematicParams = DEFAULT_MODEL, ramp_time: float = DEFAULT_RAMP_TIME
) -> np.ndarray:
    """(6,) joint acceleration limits, rad/s^2: top speed reached in ``ramp_time`` seconds."""
    if not np.isfinite(ramp_time) or ramp_time <= 0:
        raise ValueError(f"ramp_time must be a positive number of seconds, got {ramp_time!r}")
    return model.velocities / ramp_time


def joint_move_time(distance: object, v_max: object, a_max: object) -> np.ndarray:
    """Time to move each joint ``distance`` (...,) from rest to rest, trapezoidal profile.

    With d = |distance|: if d >= v^2 / a the joint cruises: t = d / v + v / a; otherwise the
    profile is a triangle: t = 2 sqrt(d / a).  NaN distances give NaN.
    """
    d = np.abs(np.asarray(distance, dtype=float))
    v = np.asarray(v_max, dtype=float)
    a = np.asarray(a_max, dtype=float)
    if np.any(v <= 0) or np.any(a <= 0):
        raise ValueError("v_max and a_max must be positive")
    cruise = d >= v * v / a
    return np.where(cruise, d / v + v / a, 2.0 * np.sqrt(d / a))


def move_time(
    q_from: object,
    q_to: object,
    model: KinematicParams = DEFAULT_MODEL,
    ramp_time: float = DEFAULT_RAMP_TIME,
) -> np.ndarray:
    """Synchronised point-to-point move time (...,) between configurations (..., 6).

    The slowest joint sets the time; NaN where ``q_to`` is NaN (unreachable).
    """
    q_from = np.asarray(q_from, dtype=float)
    q_to = np.asarray(q_to, dtype=float)
    if q_from.shape[-1:] != (6,) or q_to.shape[-1:] != (6,):
        raise ValueError(f"q_from and q_to must end in 6 joints, got {q_from.shape}, {q_to.shape}")
    per_joint = joint_move_time(
        q_to - q_from, model.velocities, acceleration_limits(model, ramp_time)
    )
    return np.max(per_joint, axis=-1)
