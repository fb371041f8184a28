"""The analytic catching oracle and the static-gripper catch test: the ceiling of every study.

The paper lets a human solve the "meeting problem" (section 3.1) and a network imitate him.  The
oracle solves it exactly instead: it knows the launch state, predicts the flight, and puts the
gripper on the earliest point of the flight the arm can reach -- so its coverage is the ceiling
any learned catcher can reach under the same rules.  Two modes:

* ``"ideal"`` -- the paper's assumption: the arm is wherever it is sent, at once.  The earliest
  flight sample (every ``step`` seconds, by default the scenario's ``workspace_step``, the grid of
  the C3 test) where ``kinematics.reachable`` is true.  On that grid the oracle catches exactly
  the throws that ``world.first_reachable_time`` calls reachable: its ideal coverage is 100 %.
* ``"realistic"`` -- the arm starts from ``home_q`` when the ball is observed (``observe_delay``
  after the launch) and makes a synchronised point-to-point move under the KR6's joint speed and
  acceleration limits (:func:`vrcatch_web.timing.move_time`).  The oracle takes the earliest
  flight sample the gripper reaches *before the ball does*.

:func:`static_gripper_catch` is the catch rule for a gripper waiting at a fixed point (what the
autonomous robot does: go to the predicted point, close when the ball's centre enters the
detection sphere), with an optional per-throw ``ready_time`` before which the gripper is not
there yet (the realistic mode of a learned model).  It is tested continuously over physics steps
with the loop's rule (:func:`vrcatch_web.world.grasp_test`), each step from the moment the
gripper is there.  Where the gripper waits for a prediction is the caller's to give:
:func:`vrcatch_web.world.gripper_target`'s point (``AutonomousResult.gripper``), as the
autonomous mode does.

Pure, batched numpy; no I/O, no threads.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from vrcatch_web import kinematics, timing, world
from vrcatch_web.validation import finite_array
from vrcatch_web.world import Scenario

__all__ = [
    "MODES",
    "OracleResult",
    "arrival_times",
    "oracle_catches",
    "static_gripper_catch",
]

Mode = Literal["ideal", "realistic"]
MODES: tuple[str, ...] = ("ideal", "realistic")
#: the paper's torus enlarged by this much (m) narrows the samples before the exact IK test
_TORUS_MARGIN = 0.02


@dataclass(frozen=True)
class OracleResult:
    """The oracle's catch of N throws.

    ``reachable`` (N,) some flight sample is reachable by the tcp; ``caught`` (N,) the oracle
    catches it (ideal: = reachable; realistic: the gripper gets to a reachable sample first);
    ``catch_time`` (N,) s after launch and ``catch_point`` (N, 3) of the chosen sample, ``q``
    (N, 6) the arm's configuration there, ``arrival_time`` (N,) when the gripper is there (0 in
    ideal mode) -- NaN where not caught.  ``mode`` as asked.
    """

    mode: str
    reachable: np.ndarray
    caught: np.ndarray
    catch_time: np.ndarray
    catch_point: np.ndarray
    q: np.ndarray
    arrival_time: np.ndarray

    def __len__(self) -> int:
        return len(self.caught)


def _throw_arrays(start: object, velocity: object) -> tuple[np.ndarray, np.ndarray]:
    p0, v0 = np.broadcast_arrays(
        np.atleast_2d(finite_array(start, "start", (3,), ndim=(1, 2))),
        np.atleast_2d(finite_array(velocity, "velocity", (3,), ndim=(1, 2))),
    )
    return np.ascontiguousarray(p0), np.ascontiguousarray(v0)


def arrival_times(
    q: object,
    home_q: object = kinematics.HOME_Q,
    *,
    model: kinematics.KinematicParams = kinematics.DEFAULT_MODEL,
    ramp_time: float = timing.DEFAULT_RAMP_TIME,
    observe_delay: float = 0.0,
) -> np.ndarray:
    """When a gripper starting from ``home_q`` at ``observe_delay`` s after the launch is at the
    configurations ``q`` (..., 6): ``observe_delay + timing.move_time`` (NaN where q is NaN)."""
    if not math.isfinite(observe_delay) or observe_delay < 0:
        raise ValueError(f"observe_delay must be >= 0 seconds, got {observe_delay!r}")
    q = np.asarray(q, dtype=float)
    home = np.broadcast_to(np.asarray(home_q, dtype=float), q.shape)
    return observe_delay + timing.move_time(home, q, model=model, ramp_time=ramp_time)


def oracle_catches(
    start: object,
    velocity: object,
    scenario: Scenario = world.DEFAULT_SCENARIO,
    *,
    mode: Mode = "ideal",
    step: float | None = None,
    home_q: object = kinematics.HOME_Q,
    ramp_time: float = timing.DEFAULT_RAMP_TIME,
    observe_delay: float = 0.0,
) -> OracleResult:
    """The oracle's catch of throws launched at ``start`` with ``velocity`` ((3,) or (N, 3)).

    The flight is sampled every ``step`` s (default ``scenario.workspace_step``) from launch to
    landing; samples outside the enlarged torus are dropped, the rest solved with one batched
    :func:`kinematics.ik_position` (reference ``home_q``, default approach).  ``"ideal"``: the
    earliest solvable sample.  ``"realistic"``: the earliest one with
    ``observe_delay + move_time(home_q, q) <= t`` (see :func:`arrival_times`).
    """
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
    step = scenario.workspace_step if step is None else float(step)
    if not math.isfinite(step) or step <= 0:
        raise ValueError(f"step must be a positive number of seconds, got {step!r}")
    p0, v0 = _throw_arrays(start, velocity)
    n = len(p0)
    model = scenario.kinematic_model
    t_land = world.landing_time(p0, v0, scenario)
    n_samples = math.floor(float(np.max(t_land, initial=0.0)) / step + 1e-9) + 1
    times = step * np.arange(n_samples)
    positions, _ = world.simulate_flight(p0, v0, times, scenario)  # (N, T, 3)
    candidate = (times[None, :] <= t_land[:, None] + 1e-12) & kinematics.reachable_torus(
        positions, model=model, tool_length=kinematics.TCP_OFFSET + _TORUS_MARGIN
    )
    q_all = np.full((*candidate.shape, 6), np.nan)
    if np.any(candidate):
        q_all[candidate] = kinematics.ik_position(positions[candidate], home_q, model=model)
    solvable = ~np.isnan(q_all[..., 0])
    arrival = np.zeros(candidate.shape)
    if mode == "realistic":
        arrival = np.full(candidate.shape, np.nan)
        if np.any(solvable):
            arrival[solvable] = arrival_times(
                q_all[solvable],
                home_q,
                model=model,
                ramp_time=ramp_time,
                observe_delay=observe_delay,
            )
        feasible = solvable & (arrival <= times[None, :] + 1e-12)
    else:
        feasible = solvable
    caught = feasible.any(axis=1)
    first = np.argmax(feasible, axis=1)
    rows = np.arange(n)
    pick = caught[:, None]
    return OracleResult(
        mode=mode,
        reachable=solvable.any(axis=1),
        caught=caught,
        catch_time=np.where(caught, times[first] if n_samples else np.nan, np.nan),
        catch_point=np.where(pick, positions[rows, first], np.nan),
        q=np.where(pick, q_all[rows, first], np.nan),
        arrival_time=np.where(caught, arrival[rows, first], np.nan),
    )


def static_gripper_catch(
    start: object,
    velocity: object,
    target: object,
    scenario: Scenario = world.DEFAULT_SCENARIO,
    *,
    ready_time: object = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """The catch by a gripper waiting (closing on detection) at ``target`` (N, 3).

    The ball is caught when its centre is within ``scenario.detection_radius`` of ``target`` at
    some moment ``t`` with ``ready_time <= t`` (scalar or (N,), the gripper's arrival) before it
    lands.  Tested continuously: the flight is sampled at the physics rate and every step, from
    the gripper's arrival on, goes through :func:`world.grasp_test` (the ball moving linearly
    over it).  A NaN ``target`` row (no gripper there: an unreachable prediction under
    ``outside="miss"``) or NaN ``ready_time`` is never caught.  Returns
    ``caught`` (N,) and ``catch_time`` (N,) s after launch (NaN where not caught).
    """
    p0, v0 = _throw_arrays(start, velocity)
    n = len(p0)
    target = np.broadcast_to(np.asarray(target, dtype=float), (n, 3))
    ready = np.broadcast_to(np.asarray(ready_time, dtype=float), (n,))
    valid = np.isfinite(target).all(axis=1) & np.isfinite(ready)
    caught = np.zeros(n, dtype=bool)
    catch_time = np.full(n, np.nan)
    if not np.any(valid):
        return caught, catch_time
    idx = np.flatnonzero(valid)
    p0, v0, tgt, rdy = p0[idx], v0[idx], target[idx], ready[idx]
    dt = scenario.physics_dt
    t_land = world.landing_time(p0, v0, scenario)
    n_steps = max(1, math.ceil(float(np.max(t_land)) / dt))
    times = dt * np.arange(n_steps + 1)
    ball, _ = world.simulate_flight(p0, v0, times, scenario)  # (M, S+1, 3)
    # each step from the moment the gripper is there (a fraction f_lo of the step, >= 0) to
    # its end, tested with the loop's rule; a catch counts before the landing (f_hi, as the
    # loop reads it: world.landing_fraction)
    t0 = times[None, :-1]
    f_lo = np.maximum((rdy[:, None] - t0) / dt, 0.0)
    f_hi = np.minimum(world.landing_fraction(ball[:, :-1], ball[:, 1:], scenario), 1.0)
    there = f_lo <= f_hi
    ball_from = world.lerp(ball[:, :-1], ball[:, 1:], np.minimum(f_lo, 1.0))
    gripper = np.broadcast_to(tgt[:, None, :], ball_from.shape)
    hit, frac = world.grasp_test(
        ball_from, ball[:, 1:], gripper, gripper, there, scenario.detection_radius
    )
    moment = f_lo + (1.0 - f_lo) * np.nan_to_num(frac)
    inside = hit & (moment <= f_hi)
    hit = inside.any(axis=1)
    first = np.argmax(inside, axis=1)
    rows = np.arange(len(idx))
    caught[idx] = hit
    catch_time[idx] = np.where(hit, times[first] + dt * moment[rows, first], np.nan)
    return caught, catch_time
