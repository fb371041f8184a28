"""The simulated demonstrator: a model of the human operator who catches balls for the robot.

It stands in for the paper's operator (section 3.1) so demonstrations can be produced headless,
in tests and without a tracker.  The model, per throw:

1. **Sees the ball late**: it starts to react ``reaction_time`` (+ jitter) after the launch.
2. **Misjudges the flight a little**: it perceives the initial velocity with a relative error
   (``velocity_noise``, Weber-like: proportional to each component) and predicts the parabola of
   that perceived velocity.
3. **Picks a catch point consistently but imperfectly**: among the points of the *predicted*
   trajectory that the tcp can reach and that its hand can get to in time (speed-limited
   motion, below), the one nearest its comfortable catching spot ``preferred_point`` (in front
   of the robot at chest height).  None it can get to in time -> the reachable one nearest the
   spot (it will be late); none reachable -> it does not move.  The rule is the same on every
   throw, so the recorded catch point is a smooth function of the launch velocity (what the
   network has to learn), blurred by the perceptual and motor noise.
4. **Moves the hand like a human**: a minimum-jerk movement from where the hand is to the
   chosen point, as fast as its peak-speed limit allows (min-jerk peak speed is 1.875 x the mean
   speed), never shorter than ``min_move_time``; the end point has motor noise
   (``endpoint_noise``, metres, per axis) unless that would put it outside the workspace.
5. **Closes the hand with timing noise**: at the predicted arrival time of the ball minus
   ``close_lead``, plus Gaussian jitter (``close_jitter``).  Once closed it stays closed (a
   caught ball rides with the gripper) until ``hold_time`` later, then it goes back to ``rest``
   with the hand still closed and opens when it sees the next launch.

Whether a throw is caught is not decided here: the control loop applies the paper's rule (closed
gripper, ball centre inside the detection sphere, tested continuously) to the hand it reads.

The pure part -- :func:`draw_operator_noise`, :func:`plan_catches`, :func:`hand_state` and
:func:`evaluate_plans` -- is batched numpy over throws.  :class:`SimulatedOperator` wraps it as an
:class:`~vrcatch_web.inputs.base.InputDevice` (scheme ``simulated``, e.g. ``"simulated"``,
``"simulated:seed=3"``) that also :class:`~vrcatch_web.inputs.base.ObservesThrows`.  Each
throw's noise comes from its own generator, ``default_rng((seed, throw_index))``, so a batch of
throws planned at once gets exactly the noise the device would draw throw by throw.

The defaults (:data:`DEFAULT_PARAMS`) are calibrated on the default scenario to catch about 2 of
3 reachable throws, the paper's operator ratio (docs/results.md lists them and how).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, fields, replace
from typing import Any

import numpy as np

from vrcatch_web import kinematics, world
from vrcatch_web.inputs.base import HandSample, InputStatus, parse_options, register_input
from vrcatch_web.world import Scenario

__all__ = [
    "DEFAULT_PARAMS",
    "CatchPlan",
    "DemoOutcomes",
    "OperatorNoise",
    "OperatorParams",
    "SimulatedOperator",
    "draw_operator_noise",
    "evaluate_plans",
    "hand_state",
    "min_jerk",
    "plan_catches",
    "throw_noise",
]

#: min-jerk peak speed / mean speed
_MIN_JERK_PEAK = 1.875
#: parameters that are points (3,), not scalars
_POINT_FIELDS = ("rest", "preferred_point")
#: the range of each scalar parameter: (low, high, unit, whether low itself is refused).  Beyond
#: them the model is no human operator, and a tiny ``plan_step`` made the planner allocate
#: ``max_flight_time / plan_step`` samples per throw (1e-9: hundreds of GB)
_BOUNDS: dict[str, tuple[float, float, str, bool]] = {
    "reaction_time": (0.0, 2.0, "s", False),
    "reaction_jitter": (0.0, 1.0, "s", False),
    "velocity_noise": (0.0, 1.0, "(relative)", False),
    "endpoint_noise": (0.0, 0.5, "m", False),
    "peak_speed": (0.0, 20.0, "m/s", True),
    "min_move_time": (0.0, 5.0, "s", False),
    "comfort_radius": (0.0, 5.0, "m", True),
    "close_lead": (0.0, 1.0, "s", False),
    "close_jitter": (0.0, 1.0, "s", False),
    "hold_time": (0.0, 10.0, "s", False),
    "return_time": (0.0, 10.0, "s", True),
    "plan_step": (0.0005, 0.05, "s", False),
}
#: candidate points farther than this beyond the nearest one to the preferred spot are not tested
_SEARCH_WINDOW = 0.15


@dataclass(frozen=True)
class OperatorParams:
    """The simulated operator's parameters (SI units).  See the module docstring."""

    reaction_time: float = 0.20
    reaction_jitter: float = 0.03
    velocity_noise: float = 0.0135
    endpoint_noise: float = 0.012
    peak_speed: float = 2.5
    min_move_time: float = 0.25
    preferred_point: tuple[float, float, float] = (0.45, 0.0, 0.85)
    comfort_radius: float = 0.35
    close_lead: float = 0.03
    close_jitter: float = 0.03
    hold_time: float = 0.4
    return_time: float = 0.6
    rest: tuple[float, float, float] = (0.55, 0.0, 0.75)
    plan_step: float = 0.005

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in _POINT_FIELDS:
                arr = np.asarray(value, dtype=float)
                if arr.shape != (3,) or not np.all(np.isfinite(arr)):
                    raise ValueError(
                        f"operator parameter {f.name!r} must be 3 finite numbers, got {value!r}"
                    )
                object.__setattr__(self, f.name, tuple(float(x) for x in arr))
                continue
            if (
                isinstance(value, bool)
                or not isinstance(value, int | float)
                or not np.isfinite(value)
            ):
                raise ValueError(
                    f"operator parameter {f.name!r} must be a finite number, got {value!r}"
                )
            low, high, unit, open_low = _BOUNDS[f.name]
            if not (low < value if open_low else low <= value) or value > high:
                bracket = "(" if open_low else "["
                raise ValueError(
                    f"operator parameter {f.name!r} must be in {bracket}{low:g}, {high:g}] "
                    f"{unit}, got {value!r}"
                )

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready dict."""
        out = asdict(self)
        for name in _POINT_FIELDS:
            out[name] = list(getattr(self, name))
        return out

    @classmethod
    def from_options(
        cls, options: dict[str, str], base: OperatorParams | None = None
    ) -> OperatorParams:
        """Parameters with some fields overridden from strings (``{"velocity_noise": "0.02"}``)."""
        base = base or cls()
        known = {f.name for f in fields(cls)} - set(_POINT_FIELDS)
        changes: dict[str, float] = {}
        for key, text in options.items():
            if key not in known:
                raise ValueError(
                    f"unknown simulated-operator option {key!r} (known: seed, {', '.join(sorted(known))})"
                )
            try:
                changes[key] = float(text)
            except ValueError:
                raise ValueError(
                    f"simulated-operator option {key}={text!r} is not a number"
                ) from None
        return replace(base, **changes)


DEFAULT_PARAMS = OperatorParams()


# --------------------------------------------------------------------------- noise
@dataclass(frozen=True)
class OperatorNoise:
    """Standard-normal draws behind one batch of throws (scaled by the parameters when planning).

    ``reaction`` (N,), ``velocity`` (N, 3), ``endpoint`` (N, 3), ``close`` (N,).
    """

    reaction: np.ndarray
    velocity: np.ndarray
    endpoint: np.ndarray
    close: np.ndarray

    def __len__(self) -> int:
        return len(self.reaction)


def draw_operator_noise(rng: np.random.Generator, n: int) -> OperatorNoise:
    """``n`` throws' worth of operator noise from ``rng`` (8 normals per throw, in a fixed order)."""
    z = rng.standard_normal((n, 8))
    return OperatorNoise(reaction=z[:, 0], velocity=z[:, 1:4], endpoint=z[:, 4:7], close=z[:, 7])


def throw_noise(seed: int, throw_indices: object) -> OperatorNoise:
    """The noise of throws ``throw_indices`` of an operator seeded ``seed``: throw ``i`` draws from
    ``default_rng((seed, i))``, the same stream the device uses for its ``i``-th throw."""
    idx = np.atleast_1d(np.asarray(throw_indices, dtype=np.int64))
    parts = [draw_operator_noise(np.random.default_rng((int(seed), int(i))), 1) for i in idx]
    return OperatorNoise(
        reaction=np.concatenate([p.reaction for p in parts]) if parts else np.zeros(0),
        velocity=np.concatenate([p.velocity for p in parts]) if parts else np.zeros((0, 3)),
        endpoint=np.concatenate([p.endpoint for p in parts]) if parts else np.zeros((0, 3)),
        close=np.concatenate([p.close for p in parts]) if parts else np.zeros(0),
    )


# --------------------------------------------------------------------------- planning
@dataclass(frozen=True)
class CatchPlan:
    """What the operator will do for each of N throws; times in seconds after the launch.

    ``hand_start`` (N, 3) where the hand is at the launch; ``target`` (N, 3) where it goes
    (NaN-free: a throw without any reachable point keeps the hand where it is); ``catch_time``
    (N,) the predicted arrival of the ball at the chosen point (NaN: no point found);
    ``move_start`` / ``move_duration`` (N,); ``close_time`` (N,) (inf: never closes);
    ``perceived_velocity`` (N, 3); ``comfortable`` (N,) the point is within ``comfort_radius`` of
    the preferred spot;
    ``rest`` (3,) where the hand returns after ``return_start`` (N,) over ``return_duration``.
    """

    hand_start: np.ndarray
    target: np.ndarray
    catch_time: np.ndarray
    move_start: np.ndarray
    move_duration: np.ndarray
    close_time: np.ndarray
    perceived_velocity: np.ndarray
    comfortable: np.ndarray
    return_start: np.ndarray
    return_duration: float
    rest: np.ndarray

    def __len__(self) -> int:
        return len(self.catch_time)

    @property
    def ready_time(self) -> np.ndarray:
        """(N,) when the hand is back at rest (inf if it never left)."""
        return self.return_start + self.return_duration


def _move_duration(distance: np.ndarray, params: OperatorParams) -> np.ndarray:
    return np.maximum(params.min_move_time, _MIN_JERK_PEAK * distance / params.peak_speed)


def plan_catches(
    start: object,
    velocity: object,
    noise: OperatorNoise,
    scenario: Scenario = world.DEFAULT_SCENARIO,
    params: OperatorParams = DEFAULT_PARAMS,
    hand_start: object | None = None,
) -> CatchPlan:
    """Plan the operator's catch of N throws (``start``, ``velocity`` (N, 3)), batched.

    ``hand_start`` (N, 3) or (3,) is where the hand is at each launch (default ``params.rest``).
    The workspace test is one call to :func:`kinematics.reachable` over every candidate point.
    """
    start = np.atleast_2d(np.asarray(start, dtype=float))
    velocity = np.atleast_2d(np.asarray(velocity, dtype=float))
    start, velocity = np.broadcast_arrays(start, velocity)
    n = len(velocity)
    if len(noise) != n:
        raise ValueError(f"noise is for {len(noise)} throws, velocity for {n}")
    rest = np.asarray(params.rest, dtype=float)
    hand0 = np.broadcast_to(
        rest if hand_start is None else np.asarray(hand_start, float), (n, 3)
    ).copy()

    reaction = np.maximum(0.05, params.reaction_time + params.reaction_jitter * noise.reaction)
    perceived = velocity * (1.0 + params.velocity_noise * noise.velocity)

    # the predicted flight, sampled every plan_step until its predicted landing
    t_land = world.landing_time(start, perceived, scenario)
    n_t = int(np.ceil(scenario.max_flight_time / params.plan_step)) + 1
    times = params.plan_step * np.arange(n_t)
    predicted, _ = world.simulate_flight(start, perceived, times, scenario)  # (N, T, 3)
    in_flight = times[None, :] <= t_land[:, None]

    model = scenario.kinematic_model
    preferred = np.asarray(params.preferred_point, dtype=float)
    to_spot = np.where(in_flight, np.linalg.norm(predicted - preferred, axis=-1), np.inf)
    hand_dist = np.linalg.norm(predicted - hand0[:, None, :], axis=-1)
    in_time = reaction[:, None] + _move_duration(hand_dist, params) <= times[None, :]
    torus = in_flight & kinematics.reachable_torus(
        predicted, model=model, tool_length=kinematics.TCP_OFFSET + 0.02
    )
    # test only the points near the closest approach to the spot first (one batched call), then
    # every remaining point of the throws left without a candidate (a second call, rarely needed)
    nearest = np.min(np.where(torus, to_spot, np.inf), axis=1, keepdims=True)
    window = torus & (to_spot <= nearest + _SEARCH_WINDOW)
    reach = np.zeros(torus.shape, dtype=bool)
    if np.any(window):
        reach[window] = kinematics.reachable(predicted[window], model=model)
    retry = torus & ~window & ~reach.any(axis=1, keepdims=True)
    if np.any(retry):
        reach[retry] = kinematics.reachable(predicted[retry], model=model)

    choice = np.full(n, -1)
    for mask in (reach & in_time, reach):
        undecided = choice < 0
        has = mask.any(axis=1) & undecided
        choice[has] = np.argmin(np.where(mask[has], to_spot[has], np.inf), axis=1)
    found = choice >= 0
    rows = np.arange(n)
    idx = np.where(found, choice, 0)
    catch_time = np.where(found, times[idx], np.nan)
    aim = predicted[rows, idx]
    target = np.where(found[:, None], aim + params.endpoint_noise * noise.endpoint, hand0)
    # motor noise cannot take the hand out of the workspace: there it aims at the point itself
    if np.any(found):
        noisy_ok = kinematics.reachable(target[found], model=model)
        fix = np.flatnonzero(found)[~noisy_ok]
        target[fix] = aim[fix]
    is_comfortable = found & (np.linalg.norm(aim - preferred, axis=-1) <= params.comfort_radius)
    move_duration = np.where(
        found, _move_duration(np.linalg.norm(target - hand0, axis=-1), params), 0.0
    )
    close_time = np.where(
        found,
        np.maximum(reaction, catch_time - params.close_lead + params.close_jitter * noise.close),
        np.inf,
    )
    return_start = np.where(
        found,
        np.maximum(close_time, reaction + move_duration) + params.hold_time,
        reaction,  # nothing to catch: the hand just goes (back) to rest
    )
    return CatchPlan(
        hand_start=hand0,
        target=target,
        catch_time=catch_time,
        move_start=reaction,
        move_duration=move_duration,
        close_time=close_time,
        perceived_velocity=perceived,
        comfortable=is_comfortable,
        return_start=return_start,
        return_duration=params.return_time,
        rest=rest,
    )


def min_jerk(fraction: object) -> np.ndarray:
    """The minimum-jerk profile s(x) = 10x^3 - 15x^4 + 6x^5 for x clipped to [0, 1]."""
    x = np.clip(np.asarray(fraction, dtype=float), 0.0, 1.0)
    return x * x * x * (10.0 + x * (-15.0 + 6.0 * x))


def hand_state(plan: CatchPlan, t: object) -> tuple[np.ndarray, np.ndarray]:
    """Hand position (N, ..., 3) and grip closed (N, ...) at times ``t`` after each launch.

    ``t`` is (N,) (one time per throw) or (N, T) / broadcastable against (N, T).
    """
    t = np.asarray(t, dtype=float)
    expand = (slice(None),) + (None,) * max(t.ndim - 1, 0)
    move_start = plan.move_start[expand]
    with np.errstate(invalid="ignore", divide="ignore"):
        frac = np.where(
            plan.move_duration[expand] > 0,
            (t - move_start) / np.where(plan.move_duration > 0, plan.move_duration, 1.0)[expand],
            1.0,
        )
    s = min_jerk(frac)[..., None]
    p0 = plan.hand_start[expand]
    p1 = plan.target[expand]
    position = p0 + s * (p1 - p0)
    back = min_jerk((t - plan.return_start[expand]) / plan.return_duration)[..., None]
    position = position + back * (plan.rest - p1)
    # back at rest: exactly there (the next throw then starts from the same point)
    position = np.where((t >= plan.ready_time[expand])[..., None], plan.rest, position)
    closed = t >= plan.close_time[expand]
    return position, closed


def _clip01(x: float) -> float:
    # np.clip(x, 0, 1) for one float, NaN kept
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)


def _min_jerk1(x: float) -> float:
    x = _clip01(x)
    return x * x * x * (10.0 + x * (-15.0 + 6.0 * x))


class _OnePlan:
    """One throw's plan as Python floats: :func:`hand_state` for a single time, without numpy's
    per-call overhead (the device is read on every physics tick).  The same operations in the
    same order on IEEE doubles, so the result is bit-identical (tests/test_simulated.py)."""

    __slots__ = (
        "close_time",
        "move_duration",
        "move_start",
        "p0",
        "p1",
        "ready_time",
        "rest",
        "return_duration",
        "return_start",
    )

    def __init__(self, plan: CatchPlan, row: int = 0) -> None:
        self.move_start = float(plan.move_start[row])
        self.move_duration = float(plan.move_duration[row])
        self.p0 = tuple(float(v) for v in plan.hand_start[row])
        self.p1 = tuple(float(v) for v in plan.target[row])
        self.rest = tuple(float(v) for v in plan.rest)
        self.return_start = float(plan.return_start[row])
        self.return_duration = float(plan.return_duration)
        self.ready_time = float(plan.ready_time[row])
        self.close_time = float(plan.close_time[row])

    def state(self, t: float) -> tuple[np.ndarray, bool]:
        frac = (t - self.move_start) / self.move_duration if self.move_duration > 0 else 1.0
        closed = t >= self.close_time
        if t >= self.ready_time:
            return np.array(self.rest), closed
        s = _min_jerk1(frac)
        back = _min_jerk1((t - self.return_start) / self.return_duration)
        p0, p1, rest = self.p0, self.p1, self.rest
        return (
            np.array([p0[i] + s * (p1[i] - p0[i]) + back * (rest[i] - p1[i]) for i in range(3)]),
            closed,
        )


@dataclass(frozen=True)
class DemoOutcomes:
    """Outcomes of N demonstrated throws: ``caught`` (N,), ``catch_time`` (N,) (NaN: missed),
    ``catch_tcp`` (N, 3) (NaN rows: missed), ``end_time`` (N,) when the throw ended (catch,
    landing or ``max_flight_time``), seconds after the launch, and ``end_step`` (N,) the
    physics step (0 = the launch tick) in which it ended."""

    caught: np.ndarray
    catch_time: np.ndarray
    catch_tcp: np.ndarray
    end_time: np.ndarray
    end_step: np.ndarray


def evaluate_plans(
    start: object,
    velocity: object,
    plan: CatchPlan,
    scenario: Scenario = world.DEFAULT_SCENARIO,
) -> DemoOutcomes:
    """The control loop's verdict on planned throws, computed for all of them at once.

    It follows :class:`vrcatch_web.control.ControlLoop` step for step, for a device in the robot
    frame whose hand stays inside the reachable workspace while the grip is closed (so the tcp is
    the hand): at tick ``k`` (time ``k dt`` after the launch) the hand and grip are read, the tcp
    goes to the hand, and the ball's step from ``k dt`` to ``(k+1) dt`` is tested with
    :func:`world.grasp_test` against the tcp's move of that tick and the grip read at its start;
    the throw ends on the catch, or when the ball reaches the floor or ``max_flight_time``.
    Flight time scale 1.  The launch tick starts from the hand at ``plan.hand_start``.
    """
    start = np.atleast_2d(np.asarray(start, dtype=float))
    velocity = np.atleast_2d(np.asarray(velocity, dtype=float))
    start, velocity = np.broadcast_arrays(start, velocity)
    n = len(plan)
    dt = scenario.physics_dt
    n_t = int(np.ceil(scenario.max_flight_time / dt)) + 2
    times = dt * np.arange(n_t)
    ball, _ = world.simulate_flight(start, velocity, times, scenario)  # ball at tick k: (N, T, 3)
    hand, closed = hand_state(plan, np.broadcast_to(times, (n, n_t)))
    tcp_before = np.concatenate([plan.hand_start[:, None, :], hand[:, :-1]], axis=1)
    steps = slice(0, n_t - 1)
    is_caught, k, f = world.first_catch(
        ball, tcp_before[:, steps], hand[:, steps], closed[:, steps], scenario
    )
    rows = np.arange(n)
    catch_time = np.where(is_caught, times[k] + f * dt, np.nan)
    catch_tcp = np.where(
        is_caught[:, None],
        world.lerp(tcp_before[rows, k], hand[rows, k], np.nan_to_num(f)),
        np.nan,
    )
    end_time = np.where(is_caught, catch_time, times[k + 1])
    return DemoOutcomes(is_caught, catch_time, catch_tcp, end_time, k)


# --------------------------------------------------------------------------- the device
class SimulatedOperator:
    """The simulated demonstrator as an input device (scheme ``simulated``).

    Works in the robot frame.  ``clock`` is the control loop's clock (a :class:`Clock` with
    ``now()``, or a callable; ``time.monotonic`` by default, the real-time loop's); the device
    plans a throw when :meth:`observe_throw` tells it about a launch and afterwards
    :meth:`read` returns the planned hand at the clock's current time.
    """

    def __init__(
        self,
        spec: str = "simulated",
        *,
        seed: int = 0,
        params: OperatorParams = DEFAULT_PARAMS,
        scenario: Scenario = world.DEFAULT_SCENARIO,
        clock: Callable[[], float] | Any = time.monotonic,
    ) -> None:
        self.spec = spec
        self.seed = int(seed)
        self.params = params
        self.scenario = scenario
        self._clock = clock
        self._lock = threading.Lock()
        self._connected = False
        self._plan: CatchPlan | None = None
        self._one: _OnePlan | None = None
        self._launch_time = 0.0
        self._throws_seen = 0
        self._last_t = -np.inf
        self._reads = 0

    # ------------------------------------------------------------------ clock
    def set_clock(self, clock: Callable[[], float] | Any) -> None:
        """Use ``clock`` (a callable or an object with ``now()``) for the sample timestamps."""
        self._clock = clock

    def _now(self) -> float:
        clock = self._clock
        return float(clock.now() if hasattr(clock, "now") else clock())

    # ------------------------------------------------------------------ InputDevice
    def connect(self) -> None:
        """Nothing to open: the operator is a model."""
        self._connected = True

    def disconnect(self) -> None:
        """Stop producing samples (safe to call twice)."""
        self._connected = False

    def status(self) -> InputStatus:
        """Connected state, throws observed and the operator's parameters."""
        return InputStatus(
            connected=self._connected,
            rate_hz=self.scenario.physics_hz if self._connected else 0.0,
            last_sample_age=0.0 if self._reads else float("inf"),
            message=f"simulated operator (seed {self.seed}), {self._throws_seen} throws seen",
            extra={"simulated": True, "seed": self.seed, "params": self.params.to_dict()},
        )

    def read(self) -> HandSample | None:
        """The operator's hand at the clock's current time (at rest before the first throw)."""
        if not self._connected:
            return None
        now = self._now()
        with self._lock:
            position, closed = self._state_at(now)
        self._last_t = now
        self._reads += 1
        return HandSample(position=position, grip_closed=closed, timestamp=now, frame="robot")

    def _state_at(self, now: float) -> tuple[np.ndarray, bool]:
        if self._one is None:
            return np.array(self.params.rest, dtype=float), False
        return self._one.state(now - self._launch_time)

    # ------------------------------------------------------------------ ObservesThrows
    def observe_throw(self, start: np.ndarray, velocity: np.ndarray, launch_time: float) -> None:
        """Plan the catch of a ball launched now; the hand opens at once (a new throw)."""
        with self._lock:
            hand_now, _closed = self._state_at(launch_time)
            noise = throw_noise(self.seed, self._throws_seen)
            self._plan = plan_catches(
                np.asarray(start, float)[None],
                np.asarray(velocity, float)[None],
                noise,
                self.scenario,
                self.params,
                hand_start=hand_now[None],
            )
            self._one = _OnePlan(self._plan)
            self._launch_time = float(launch_time)
            self._throws_seen += 1

    def ready_at(self) -> float:
        """Loop time at which the hand is back at rest after the current throw (-inf: at rest)."""
        with self._lock:
            if self._plan is None:
                return -np.inf
            return self._launch_time + float(self._plan.ready_time[0])

    @property
    def throws_seen(self) -> int:
        """How many launches the operator has observed."""
        return self._throws_seen

    @property
    def last_plan(self) -> CatchPlan | None:
        """The plan of the current throw (for the panel and tests)."""
        return self._plan


def _factory(spec: str, rest: str, **kwargs: Any) -> SimulatedOperator:
    options = parse_options(rest, "simulated-operator")
    seed_text = options.pop("seed", None)
    seed = kwargs.pop("seed", 0)
    if seed_text is not None:
        try:
            seed = int(seed_text)
        except ValueError:
            seed = -1
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        given = seed_text if seed_text is not None else seed
        raise ValueError(f"input {spec!r}: seed must be an integer >= 0, got {given!r}")
    params = OperatorParams.from_options(options, kwargs.pop("params", DEFAULT_PARAMS))
    scenario = kwargs.pop("scenario", world.DEFAULT_SCENARIO)
    clock = kwargs.pop("clock", time.monotonic)
    if kwargs:
        raise ValueError(f"input {spec!r}: unexpected arguments {sorted(kwargs)}")
    return SimulatedOperator(spec, seed=seed, params=params, scenario=scenario, clock=clock)


register_input("simulated", _factory)
