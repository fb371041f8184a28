"""Realistic arm timing: how long the KR6 needs to move between two joint configurations.

The paper assumes the gripper is wherever the network says, instantly ("the robot can reach all
points of its workspace at any time").  This module is the alternative: each joint moves with a
trapezoidal velocity profile under the KR6's joint speed limits and an acceleration limit, and
the joints are synchronised so that they all arrive together (a point-to-point move, as a KUKA
controller makes it).  The move time is then the slowest joint's.

Acceleration limits are not published per joint for the KR AGILUS; the default assumes every
joint reaches its top speed in :data:`DEFAULT_RAMP_TIME` = 0.25 s (a = v_max / 0.25 s), a
conservative value for a small, fast arm.  Pass other limits to study their effect.

:func:`track_target` is the same limits applied online, one control tick at a time, for a
target that moves while the arm is on its way (the MuJoCo arm in the control loop, whose
target is the IK of the operator's hand).

Pure, batched numpy.
"""

from __future__ import annotations

import numpy as np

from vrcatch_web.kinematics import DEFAULT_MODEL, KinematicParams

__all__ = [
    "DEFAULT_RAMP_TIME",
    "acceleration_limits",
    "joint_move_time",
    "move_time",
    "synchronised_profile",
    "track_target",
]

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


def synchronised_profile(
    q_from: object,
    q_to: object,
    t: object,
    model: KinematicParams = DEFAULT_MODEL,
    ramp_time: float = DEFAULT_RAMP_TIME,
) -> np.ndarray:
    """Joint positions (..., T, 6) at times ``t`` (T,) of a synchronised move (..., 6) -> (..., 6).

    Every joint follows one normalised trapezoidal profile s(t) in [0, 1] (q = q_from + s d), whose
    speed and acceleration are the largest that keep every joint within its limits (so no joint is
    faster than :attr:`KinematicParams.velocities` nor accelerates more than
    :func:`acceleration_limits`); the move lasts at least :func:`move_time`.  Times before 0 give
    ``q_from``, after the end ``q_to``.
    """
    q_from = np.asarray(q_from, dtype=float)
    q_to = np.asarray(q_to, dtype=float)
    t = np.asarray(t, dtype=float)
    if q_from.shape[-1:] != (6,) or q_to.shape[-1:] != (6,):
        raise ValueError(f"q_from and q_to must end in 6 joints, got {q_from.shape}, {q_to.shape}")
    if t.ndim != 1 or not np.all(np.isfinite(t)):
        raise ValueError(f"t must be a 1-D array of finite times, got shape {t.shape}")
    d = q_to - q_from
    span = np.max(np.abs(d), axis=-1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        # speed and acceleration of s (1/s, 1/s^2): the tightest joint sets them
        vs = np.min(np.where(d != 0, model.velocities / np.abs(d), np.inf), axis=-1)
        acc = acceleration_limits(model, ramp_time)
        as_ = np.min(np.where(d != 0, acc / np.abs(d), np.inf), axis=-1)
    moving = span[..., 0] > 0
    vs = np.where(moving, vs, 1.0)[..., None]
    as_ = np.where(moving, as_, 1.0)[..., None]
    t_ramp = np.minimum(vs / as_, np.sqrt(1.0 / as_))  # the triangle when s never cruises
    v_peak = as_ * t_ramp
    total = t_ramp + 1.0 / v_peak
    tt = np.clip(t, 0.0, None)
    tt = np.minimum(tt, total)  # (..., T)
    s = np.where(
        tt < t_ramp,
        0.5 * as_ * tt * tt,
        np.where(
            tt <= total - t_ramp,
            0.5 * as_ * t_ramp * t_ramp + v_peak * (tt - t_ramp),
            1.0 - 0.5 * as_ * (total - tt) ** 2,
        ),
    )
    s = np.where(moving[..., None], np.clip(s, 0.0, 1.0), 1.0)
    return q_from[..., None, :] + s[..., None] * d[..., None, :]


def track_target(
    q: object,
    v: object,
    goal: object,
    dt: float,
    v_max: np.ndarray,
    a_max: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """One tick of ``dt`` seconds of a joint reference (..., 6) at ``q`` moving at ``v``
    towards ``goal`` (..., 6), each joint on its own online trapezoid under the speed limits
    ``v_max`` (6,) and the acceleration limits ``a_max`` (6,) (``model.velocities`` and
    :func:`acceleration_limits`, computed once by the caller): the fastest speed towards the
    goal from which braking at ``a_max`` still stops on it (at most ``v_max``, and no faster than
    reaching the goal in this tick), approached by at most ``a_max dt``.  Returns ``(q, v)``
    after the tick.  So the speed never exceeds ``v_max``, the speed changes by at most
    ``a_max dt`` a tick, and a goal that stays put is reached and held (a goal that moves is
    followed with the lag those limits impose).  The joints are not synchronised: a moving
    hand's goal changes every tick, so there is no single move to share."""
    q = np.asarray(q, dtype=float)
    v = np.asarray(v, dtype=float)
    goal = np.asarray(goal, dtype=float)
    if q.shape[-1:] != (6,) or v.shape != q.shape or goal.shape[-1:] != (6,):
        raise ValueError(
            f"q, v and goal must end in 6 joints (q and v alike), got {q.shape}, {v.shape}, "
            f"{goal.shape}"
        )
    if not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
    e = goal - q
    d = np.abs(e)
    step = a_max * dt
    # the discrete braking law: from speed u, braking by a dt per tick covers u^2 / 2a + u dt / 2
    brake = step * (np.sqrt(0.25 + 2.0 * d / (step * dt)) - 0.5)
    want = np.sign(e) * np.minimum(np.minimum(v_max, brake), d / dt)
    v1 = np.clip(want, v - step, v + step)
    return q + v1 * dt, v1
