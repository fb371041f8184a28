"""The world: the scenario file, the ball's flight, random throws and the catch rule.

Pure, batched numpy (leading ``...`` dimensions), no I/O except :func:`load_scenario`, no threads.

* **Scenario** -- every physical constant of an experiment (launch point, velocity box, gravity,
  drag, radii, rates) in one frozen :class:`Scenario`, read from a TOML file
  (``vrcatch_web/data/default_scenario.toml`` is :data:`DEFAULT_SCENARIO`).
* **Flight** -- Newton's second law for a point ball: ``a = g - k |v| v`` (quadratic air drag with
  coefficient ``k`` in 1/m).  With ``k = 0`` (the paper's parabola, constraint C2) every function
  uses the closed form; with ``k > 0`` :func:`flight_step` integrates with classical fourth-order
  Runge-Kutta in sub-steps no longer than ``1 / physics_hz``.  RK4 is exact for constant
  acceleration, so the integrator converges to the closed form as ``k -> 0`` (error O(k)).
  The floor does not stop the flight functions; :func:`landing_time` says when the ball lands.
* **Throws** -- the paper's protocol (section 3.2): fixed start (C1), random initial velocity
  uniform in a box, kept only if the trajectory enters the reachable workspace (C3) and no two
  velocity vectors are identical.
* **Where the gripper goes** -- :func:`gripper_target`: a target inside the workspace
  (:func:`in_workspace`, one of :data:`WORKSPACES`) is kept; one outside goes to the reachable
  point found along the line to the shoulder centre (:func:`project_to_workspace`).  The control
  loop uses it for the operator's hand, the autonomous mode for the network's predictions.
* **Grasp** -- the paper's rule (section 2.4): the gripper is closed and the ball centre is inside
  the detection sphere around the tcp.  The test is continuous over each physics step
  (:func:`swept_sphere_hit`), so a fast ball cannot slip through the sphere between two frames.
  After a catch the ball moves with the gripper: the control loop keeps the ball's offset to the
  tcp at the moment of the catch (:func:`lerp` gives both positions at that moment).  In the
  step in which the ball lands, a catch counts only before the landing (:func:`landing_fraction`).
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, fields
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from vrcatch_web import kinematics
from vrcatch_web.defaults import DEFAULT_PHYSICS, DEFAULT_WORKSPACE, PHYSICS_MODES, WORKSPACES
from vrcatch_web.validation import finite_array

__all__ = [
    "DEFAULT_SCENARIO",
    "DEFAULT_WORKSPACE",
    "PACKAGED_SCENARIOS",
    "PROJECTION_FRACTION",
    "WORKSPACES",
    "Scenario",
    "Throws",
    "ballistic_position",
    "ballistic_velocity",
    "check_workspace",
    "first_catch",
    "first_reachable_time",
    "flight_step",
    "grasp_test",
    "gripper_target",
    "in_workspace",
    "landing_fraction",
    "landing_time",
    "lerp",
    "load_scenario",
    "project_to_workspace",
    "sample_throws",
    "simulate_flight",
    "swept_sphere_hit",
    "trajectory_enters_workspace",
    "velocities_from_seeds",
]

#: the lowest physics rate accepted: at 200 Hz a 10 m/s ball moves 5 cm per step
MIN_PHYSICS_HZ = 200.0
#: the largest values accepted for these fields (beyond them a run would not end in useful time)
_UPPER_BOUNDS: dict[str, float] = {
    "physics_hz": 10_000.0,
    "scene_hz": 1_000.0,
    "max_flight_time": 60.0,
    "drag": 10.0,
    "ball_radius": 1.0,
    "detection_radius": 1.0,
}
#: the largest component of a scenario's vectors (start m, velocities m/s, gravity m/s^2): far
#: beyond any throw, and far below where the flight's squares overflow (a box of 1e300 did)
MAX_VECTOR_COMPONENT = 1e3
#: the finest sampling of the C3 workspace test accepted, seconds
MIN_WORKSPACE_STEP = 1e-4
#: extra length (m) added to the paper's torus when pre-filtering points before the exact test
_TORUS_MARGIN = 0.02
#: candidate samples per throw tested in the first batched reachability call
_FIRST_PASS = 2


# --------------------------------------------------------------------------- validation helpers
def _vector(value: object, name: str, shape_tail: tuple[int, ...] = (3,)) -> np.ndarray:
    """``value`` as a finite float array ending in ``shape_tail`` (default: 3-vectors)."""
    return finite_array(value, name, shape_tail)


def _finite(value: object, name: str) -> np.ndarray:
    return finite_array(value, name)


def _frozen(arr: np.ndarray) -> np.ndarray:
    arr = np.array(arr, dtype=float)
    arr.flags.writeable = False
    return arr


# --------------------------------------------------------------------------- scenario
_VECTOR_FIELDS = ("start", "velocity_min", "velocity_max", "gravity")
_SCALAR_FIELDS = (
    "drag",
    "ball_radius",
    "detection_radius",
    "physics_hz",
    "scene_hz",
    "max_flight_time",
    "floor_z",
    "workspace_step",
)


#: the scenario fields that do not change where a throw is caught: the viewer's redraw rate and
#: the grid the workspace is sampled on to choose throws.  Sessions that differ only in them
#: train one network, and one may be continued by an app running the other
#: (:meth:`Scenario.differences` ``catch_only``)
CATCH_NEUTRAL_FIELDS: tuple[str, ...] = ("scene_hz", "workspace_step")


@dataclass(frozen=True, eq=False)
class Scenario:
    """Every physical constant of an experiment.  SI units, z up, robot base at the origin.

    Fields: ``start`` (3,) launch point of every throw (paper C1); ``velocity_min`` /
    ``velocity_max`` (3,) the box the initial velocities are drawn from; ``gravity`` (3,);
    ``drag`` quadratic drag coefficient k in 1/m (``a = g - k |v| v``; 0 = the paper's parabola);
    ``ball_radius``; ``detection_radius`` of the grasp sphere around the tcp; ``physics_hz``
    (>= 200) and ``scene_hz`` rates; ``max_flight_time`` after which a throw is over;
    ``floor_z`` height of the floor; ``workspace_step`` sampling step of the C3 test (s);
    ``model`` a key of :data:`vrcatch_web.kinematics.MODELS`; ``physics`` the world model, one of
    :data:`~vrcatch_web.defaults.PHYSICS_MODES` (``"paper"``, the default, is left out of
    :meth:`to_dict` so that every paper-model scenario dict is as it was).

    Construction validates every field (``ValueError`` naming it); arrays are read-only.
    """

    start: np.ndarray
    velocity_min: np.ndarray
    velocity_max: np.ndarray
    gravity: np.ndarray
    drag: float
    ball_radius: float
    detection_radius: float
    physics_hz: float
    scene_hz: float
    max_flight_time: float
    floor_z: float
    workspace_step: float
    model: str
    physics: str = DEFAULT_PHYSICS

    def __post_init__(self) -> None:
        for name in _VECTOR_FIELDS:
            value = getattr(self, name)
            arr = _field_vector(value, name)
            object.__setattr__(self, name, _frozen(arr))
        for name in _SCALAR_FIELDS:
            object.__setattr__(self, name, _field_scalar(getattr(self, name), name))
        if not isinstance(self.model, str) or self.model not in kinematics.MODELS:
            raise ValueError(
                f"field 'model': must be one of {sorted(kinematics.MODELS)}, got {self.model!r}"
            )
        if self.physics not in PHYSICS_MODES:
            raise ValueError(
                f"field 'physics': must be one of {list(PHYSICS_MODES)}, got {self.physics!r}"
            )
        positive = ("ball_radius", "detection_radius", "scene_hz", "max_flight_time")
        for name in positive:
            if getattr(self, name) <= 0:
                raise ValueError(f"field {name!r}: must be > 0, got {getattr(self, name)}")
        if self.drag < 0:
            raise ValueError(f"field 'drag': must be >= 0, got {self.drag}")
        if self.physics_hz < MIN_PHYSICS_HZ:
            raise ValueError(
                f"field 'physics_hz': must be >= {MIN_PHYSICS_HZ:g}, got {self.physics_hz}"
            )
        # Upper bounds: a typo here would otherwise make throws, landing times and the C3 test
        # run for hours or allocate without limit instead of being refused.
        for name, limit in _UPPER_BOUNDS.items():
            if getattr(self, name) > limit:
                raise ValueError(f"field {name!r}: must be <= {limit:g}, got {getattr(self, name)}")
        for name in _VECTOR_FIELDS:
            big = np.abs(getattr(self, name)).max()
            if big > MAX_VECTOR_COMPONENT:
                raise ValueError(
                    f"field {name!r}: components must be within +-{MAX_VECTOR_COMPONENT:g}, "
                    f"got {getattr(self, name).tolist()}"
                )
        if 0 < self.workspace_step < MIN_WORKSPACE_STEP:
            raise ValueError(
                f"field 'workspace_step': must be >= {MIN_WORKSPACE_STEP:g} s, "
                f"got {self.workspace_step}"
            )
        if self.scene_hz > self.physics_hz:
            raise ValueError(
                f"field 'scene_hz': must be <= physics_hz ({self.physics_hz}), got {self.scene_hz}"
            )
        if not 0 < self.workspace_step <= self.max_flight_time:
            raise ValueError(
                f"field 'workspace_step': must be in (0, max_flight_time], got {self.workspace_step}"
            )
        bad = np.flatnonzero(self.velocity_min > self.velocity_max)
        if bad.size:
            axis = "xyz"[int(bad[0])]
            raise ValueError(
                f"field 'velocity_min': {axis} component {self.velocity_min[bad[0]]} is greater "
                f"than velocity_max's {self.velocity_max[bad[0]]}"
            )
        if self.start[2] - self.ball_radius <= self.floor_z:
            raise ValueError(
                f"field 'start': the ball (z = {self.start[2]}, radius {self.ball_radius}) must "
                f"start above the floor (floor_z = {self.floor_z})"
            )

    # -- derived values
    @property
    def physics_dt(self) -> float:
        """Length of one physics step, seconds."""
        return 1.0 / self.physics_hz

    @property
    def kinematic_model(self) -> kinematics.KinematicParams:
        """The arm's kinematic parameters (``kinematics.MODELS[self.model]``)."""
        return kinematics.MODELS[self.model]

    # -- serialisation
    def to_dict(self) -> dict[str, Any]:
        """Plain JSON/TOML-ready dict (lists and floats), the inverse of :meth:`from_dict`."""
        out: dict[str, Any] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "physics" and value == DEFAULT_PHYSICS:
                continue
            out[f.name] = value.tolist() if isinstance(value, np.ndarray) else value
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], *, source: str = "scenario dict") -> Scenario:
        """A scenario from a mapping (e.g. session metadata), validated like :func:`load_scenario`.

        Keys left out take the packaged default's value; unknown keys are refused.
        """
        return _from_mapping(data, source, defaults=DEFAULT_SCENARIO.to_dict())

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Scenario):
            return NotImplemented
        return self.to_dict() == other.to_dict()

    def __hash__(self) -> int:
        return hash(repr(sorted(self.to_dict().items())))

    def differences(self, other: Scenario, *, catch_only: bool = False) -> list[str]:
        """The names of the fields whose values differ from ``other``'s (empty when equal);
        ``catch_only`` leaves out :data:`CATCH_NEUTRAL_FIELDS`."""
        here, there = self.to_dict(), other.to_dict()
        here.setdefault("physics", DEFAULT_PHYSICS)
        there.setdefault("physics", DEFAULT_PHYSICS)
        skip = CATCH_NEUTRAL_FIELDS if catch_only else ()
        return [name for name in here if name not in skip and here[name] != there.get(name)]


def _field_vector(value: object, name: str) -> np.ndarray:
    if isinstance(value, np.ndarray):
        items = value.tolist() if value.ndim == 1 else None
    else:
        items = list(value) if isinstance(value, list | tuple) else None
    if items is None or len(items) != 3:
        raise ValueError(f"field {name!r}: must be a list of 3 numbers, got {value!r}")
    for item in items:
        if isinstance(item, bool) or not isinstance(item, int | float):
            raise ValueError(f"field {name!r}: must be a list of 3 numbers, got {value!r}")
    arr = np.asarray(items, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"field {name!r}: contains NaN or inf: {value!r}")
    return arr


def _field_scalar(value: object, name: str) -> float:
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"field {name!r}: must be a number, got {value!r}")
    if not math.isfinite(value):
        raise ValueError(f"field {name!r}: must be finite, got {value!r}")
    return float(value)


_FIELD_NAMES = (*_VECTOR_FIELDS, *_SCALAR_FIELDS, "model", "physics")
#: fields a scenario may leave out even with no defaults to merge
_OPTIONAL_FIELDS = {"physics": DEFAULT_PHYSICS}


def _from_mapping(
    data: Mapping[str, Any], source: str, defaults: Mapping[str, Any] | None
) -> Scenario:
    if not isinstance(data, Mapping):
        raise ValueError(f"{source}: a scenario must be a table of fields, got {type(data)}")
    unknown = sorted(set(data) - set(_FIELD_NAMES))
    if unknown:
        raise ValueError(
            f"{source}: unknown field {unknown[0]!r} (known fields: {', '.join(_FIELD_NAMES)})"
        )
    merged = {**_OPTIONAL_FIELDS, **(defaults or {})}
    merged.update(data)
    missing = [name for name in _FIELD_NAMES if name not in merged]
    if missing:
        raise ValueError(f"{source}: missing field {missing[0]!r}")
    try:
        return Scenario(**{name: merged[name] for name in _FIELD_NAMES})
    except ValueError as exc:
        raise ValueError(f"{source}: {exc}") from None


#: the scenarios packaged in ``vrcatch_web/data/NAME_scenario.toml``, loadable by name
PACKAGED_SCENARIOS = ("default", "kr6_2")


def load_scenario(path: str | Path) -> Scenario:
    """Read a scenario TOML file (top-level keys = :class:`Scenario` fields).

    Keys left out take the packaged default's value.  Unknown keys, wrong types, vectors that are
    not 3 numbers, NaN/inf, ``velocity_min > velocity_max`` and non-positive rates or radii raise
    ``ValueError`` naming the field and the file.  ``path`` may also be the name of a packaged
    scenario (:data:`PACKAGED_SCENARIOS`; ``"kr6_2"``: the paper's arm, docs/scenario.md) when no
    file of that name exists.
    """
    path = Path(path)
    if not path.exists() and str(path) in PACKAGED_SCENARIOS:
        ref = resources.files("vrcatch_web").joinpath(f"data/{path}_scenario.toml")
        data = tomllib.loads(ref.read_text(encoding="utf-8"))
        return _from_mapping(
            data, f"packaged {path}_scenario.toml", defaults=DEFAULT_SCENARIO.to_dict()
        )
    try:
        with path.open("rb") as fh:
            data = tomllib.load(fh)
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"scenario file {path}: not valid TOML: {exc}") from None
    return _from_mapping(data, f"scenario file {path}", defaults=DEFAULT_SCENARIO.to_dict())


def _load_packaged_default() -> Scenario:
    ref = resources.files("vrcatch_web").joinpath("data/default_scenario.toml")
    data = tomllib.loads(ref.read_text(encoding="utf-8"))
    return _from_mapping(data, "packaged default_scenario.toml", defaults=None)


DEFAULT_SCENARIO: Scenario = _load_packaged_default()
"""The packaged default scenario (``vrcatch_web/data/default_scenario.toml``)."""


# --------------------------------------------------------------------------- flight
def ballistic_position(p0: object, v0: object, t: object, gravity: object) -> np.ndarray:
    """Drag-free position ``p0 + v0 t + g t^2 / 2``; ``p0``, ``v0`` (..., 3), ``t`` broadcastable
    against the leading dimensions (``t[..., None]`` is taken)."""
    p0 = _vector(p0, "p0")
    v0 = _vector(v0, "v0")
    g = _vector(gravity, "gravity")
    t = _finite(t, "t")[..., None]
    return p0 + v0 * t + 0.5 * g * t * t


def ballistic_velocity(v0: object, t: object, gravity: object) -> np.ndarray:
    """Drag-free velocity ``v0 + g t``; shapes as :func:`ballistic_position`."""
    v0 = _vector(v0, "v0")
    g = _vector(gravity, "gravity")
    t = _finite(t, "t")[..., None]
    return v0 + g * t


def _acceleration(v: np.ndarray, g: np.ndarray, k: float) -> np.ndarray:
    return g - k * np.linalg.norm(v, axis=-1, keepdims=True) * v


def _rk4(
    p: np.ndarray, v: np.ndarray, h: np.ndarray, g: np.ndarray, k: float
) -> tuple[np.ndarray, np.ndarray]:
    """One classical Runge-Kutta step of length ``h`` (..., 1) for p' = v, v' = g - k|v|v."""
    a1 = _acceleration(v, g, k)
    v2 = v + 0.5 * h * a1
    a2 = _acceleration(v2, g, k)
    v3 = v + 0.5 * h * a2
    a3 = _acceleration(v3, g, k)
    v4 = v + h * a3
    a4 = _acceleration(v4, g, k)
    p_new = p + h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4)
    v_new = v + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
    return p_new, v_new


def flight_step(
    p: object, v: object, dt: object, scenario: Scenario
) -> tuple[np.ndarray, np.ndarray]:
    """Advance balls at ``p``, ``v`` (..., 3) by ``dt`` seconds (scalar or (...,), >= 0).

    Exact closed form when ``scenario.drag == 0``; otherwise RK4 in equal sub-steps no longer
    than ``1 / physics_hz`` (so a long ``dt`` stays accurate).  Returns ``(p, v)``.
    """
    p = _vector(p, "p")
    v = _vector(v, "v")
    dt = _finite(dt, "dt")
    if np.any(dt < 0):
        raise ValueError("dt must be >= 0")
    g = scenario.gravity
    if scenario.drag == 0.0:
        h = dt[..., None]
        return p + v * h + 0.5 * g * h * h, v + g * h
    n_sub = max(1, math.ceil(float(np.max(dt, initial=0.0)) * scenario.physics_hz - 1e-9))
    h = (dt / n_sub)[..., None]
    p, v = np.broadcast_arrays(p, v)
    for _ in range(n_sub):
        p, v = _rk4(p, v, h, g, scenario.drag)
    return p, v


def simulate_flight(
    p0: object, v0: object, times: object, scenario: Scenario
) -> tuple[np.ndarray, np.ndarray]:
    """Positions and velocities (..., T, 3) of balls launched at ``p0``, ``v0`` (..., 3), at
    ``times`` (T,) seconds after launch (non-decreasing, >= 0).  The floor is ignored: cut the
    result with :func:`landing_time`."""
    p0 = _vector(p0, "p0")
    v0 = _vector(v0, "v0")
    times = _finite(times, "times")
    if times.ndim != 1:
        raise ValueError(f"times must be a 1-D array, got shape {times.shape}")
    if times.size and (times[0] < 0 or np.any(np.diff(times) < 0)):
        raise ValueError("times must be non-decreasing and >= 0")
    p0, v0 = np.broadcast_arrays(p0, v0)
    if scenario.drag == 0.0:
        g = scenario.gravity
        t = times[:, None]
        return (
            p0[..., None, :] + v0[..., None, :] * t + 0.5 * g * t * t,
            v0[..., None, :] + g * t,
        )
    positions = np.empty((*p0.shape[:-1], times.size, 3))
    velocities = np.empty_like(positions)
    p, v, now = p0, v0, 0.0
    for i, t in enumerate(times):
        p, v = flight_step(p, v, t - now, scenario)
        now = float(t)
        positions[..., i, :] = p
        velocities[..., i, :] = v
    return positions, velocities


def landing_time(p0: object, v0: object, scenario: Scenario) -> np.ndarray:
    """Time (...,) at which the ball centre comes down to ``floor_z + ball_radius``, or
    ``max_flight_time`` if it does not land before then.  Closed form without drag; with drag
    the integrator's crossing, refined by bisection on the last step to 1e-12 s."""
    p0 = _vector(p0, "p0")
    v0 = _vector(v0, "v0")
    p0, v0 = np.broadcast_arrays(p0, v0)
    t_max = scenario.max_flight_time
    height = p0[..., 2] - (scenario.floor_z + scenario.ball_radius)  # > 0 for a valid start
    gz = scenario.gravity[2]
    if scenario.drag == 0.0:
        # first t > 0 with height + vz t + gz t^2 / 2 = 0
        vz = v0[..., 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            if gz == 0.0:
                t = np.where(vz < 0, -height / vz, t_max)
            else:
                disc = vz * vz - 2.0 * gz * height
                root = (-vz - np.sqrt(np.maximum(disc, 0.0))) / gz
                # gz < 0: always one positive root; gz > 0: only if it starts downwards fast enough
                valid = (disc >= 0) & (root >= 0) & ((gz < 0) | (vz < 0))
                t = np.where(valid, root, t_max)
        return np.minimum(np.where(height <= 0, 0.0, t), t_max)
    dt = scenario.physics_dt
    n_steps = math.ceil(t_max / dt)
    floor = scenario.floor_z + scenario.ball_radius
    result = np.full(p0.shape[:-1], t_max)
    done = height <= 0
    result[done] = 0.0
    p, v = p0.copy(), v0.copy()
    for i in range(n_steps):
        h = min(dt, t_max - i * dt)
        p_new, v_new = flight_step(p, v, h, scenario)
        crossed = ~done & (p_new[..., 2] <= floor)
        if np.any(crossed):
            lo = np.zeros(crossed.sum())
            hi = np.full(crossed.sum(), h)
            pc, vc = p[crossed], v[crossed]
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                pm, _vm = flight_step(pc, vc, mid, scenario)
                below = pm[:, 2] <= floor
                hi = np.where(below, mid, hi)
                lo = np.where(below, lo, mid)
                if np.max(hi - lo) < 1e-12:
                    break
            result[crossed] = i * dt + 0.5 * (lo + hi)
            done = done | crossed
        if np.all(done):
            break
        p, v = p_new, v_new
    return result


# --------------------------------------------------------------------------- workspace (C3)
def first_reachable_time(p0: object, v0: object, scenario: Scenario) -> np.ndarray:
    """Time (...,) of the first flight sample (every ``workspace_step`` from launch to landing)
    at which the tcp could be put on the ball centre inside the joint limits
    (``kinematics.reachable``); NaN if none.

    All throws are evaluated together in (at most) two batched calls to
    ``kinematics.reachable``: the samples are first narrowed with the paper's torus test,
    enlarged by a margin so that it contains every point the tcp can reach; then the first few
    samples inside it of every throw are tested exactly, and the later ones only for the throws
    not yet found reachable (about 90 % of the samples inside the torus are reachable, so the
    second call is small).
    """
    p0 = _vector(p0, "p0")
    v0 = _vector(v0, "v0")
    p0, v0 = np.broadcast_arrays(p0, v0)
    batch = p0.shape[:-1]
    p0f, v0f = p0.reshape(-1, 3), v0.reshape(-1, 3)
    t_land = landing_time(p0f, v0f, scenario)
    step = scenario.workspace_step
    n_samples = math.floor(float(np.max(t_land, initial=0.0)) / step + 1e-9) + 1
    times = step * np.arange(n_samples)
    positions, _ = simulate_flight(p0f, v0f, times, scenario)  # (N, T, 3)
    in_flight = times[None, :] <= t_land[:, None] + 1e-12
    model = scenario.kinematic_model
    candidate = in_flight & kinematics.reachable_torus(
        positions, model=model, tool_length=kinematics.TCP_OFFSET + _TORUS_MARGIN
    )
    # pass 1: each throw's first _FIRST_PASS candidates; pass 2: the rest, for unresolved throws
    rank = np.cumsum(candidate, axis=1)
    ok = np.zeros(candidate.shape, dtype=bool)
    for chosen in (candidate & (rank <= _FIRST_PASS), None):
        if chosen is None:
            chosen = candidate & (rank > _FIRST_PASS) & ~ok.any(axis=1, keepdims=True)
        if np.any(chosen):
            ok[chosen] = kinematics.reachable(positions[chosen], model=model)
    first = np.argmax(ok, axis=1)
    result = (
        np.where(ok.any(axis=1), times[first], np.nan) if ok.size else np.full(len(p0f), np.nan)
    )
    return result.reshape(batch)


def trajectory_enters_workspace(p0: object, v0: object, scenario: Scenario) -> np.ndarray:
    """The C3 filter (...,) bool: some flight sample before landing is reachable by the tcp."""
    return ~np.isnan(first_reachable_time(p0, v0, scenario))


# --------------------------------------------------------------------------- where the gripper goes
# the workspaces and the default: vrcatch_web.defaults (shared with the commands)
#: a point outside is first moved along the line from the shoulder centre to this fraction of
#: the arm's full stretch (the torus radius with the tool extended to the tcp).  1: the nearest
#: point of the workspace, on its boundary (the loop's hand path used 0.97 before; the paper
#: gives no margin, and "the reachable point nearest to it" has none: docs/results.md)
PROJECTION_FRACTION = 1.0
#: when the radial projection is not reachable: samples along the segment toward the shoulder
#: centre, tested from the outer end until one is inside, then bisections of that bracket
#: (1/16/2**10 of the segment: under 0.07 mm)
_PROJECTION_SAMPLES = 16
_PROJECTION_BISECTIONS = 10


def check_workspace(workspace: object) -> str:
    """``workspace`` if it is one of :data:`WORKSPACES`, else ``ValueError`` naming them."""
    if workspace not in WORKSPACES:
        raise ValueError(f"workspace: one of {WORKSPACES}, got {workspace!r}")
    return str(workspace)


def _points(points: object, name: str = "points") -> np.ndarray:
    """``points`` as a float array (..., 3); NaN allowed (it means "no point")."""
    try:
        arr = np.asarray(points, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be numeric, got {type(points).__name__}") from exc
    if arr.ndim < 1 or arr.shape[-1] != 3:
        raise ValueError(f"{name} must have shape (..., 3), got {arr.shape}")
    return arr


def in_workspace(
    points: object, scenario: Scenario = DEFAULT_SCENARIO, workspace: str = DEFAULT_WORKSPACE
) -> np.ndarray:
    """(...,) True where the tcp can be put at ``points`` (..., 3) in ``workspace``: inside the
    joint limits (``"joint-limits"``) or inside the paper's torus with the tcp tool length
    (``"torus"``).  NaN points are outside."""
    check_workspace(workspace)
    points = _points(points)
    finite = np.all(np.isfinite(points), axis=-1)
    inside = np.zeros(points.shape[:-1], dtype=bool)
    if np.any(finite):
        model = scenario.kinematic_model
        if workspace == "torus":
            inside[finite] = kinematics.reachable_torus(
                points[finite], model=model, tool_length=kinematics.TCP_OFFSET
            )
        elif finite.sum() == 1:
            # one point (the control loop's case): ik_position's compiled one-point path;
            # kinematics.reachable is defined as exactly its NaN test
            q = kinematics.ik_position(points[finite][0], kinematics.HOME_Q, model=model)
            inside[finite] = not np.isnan(q[0])
        else:
            inside[finite] = kinematics.reachable(points[finite], model=model)
    return inside


def _shoulder_centres(points: np.ndarray, m: kinematics.KinematicParams) -> np.ndarray:
    """The point of the shoulder's circle (radius ``shoulder_offset`` about the A1 axis, at
    ``base_height``) in the vertical half-plane of each point (N, 3); NaN on the A1 axis."""
    radial = np.hypot(points[:, 0], points[:, 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.where(radial >= 1e-9, m.shoulder_offset / radial, np.nan)
    return np.stack(
        [
            points[:, 0] * scale,
            points[:, 1] * scale,
            np.where(radial >= 1e-9, m.base_height, np.nan),
        ],
        axis=-1,
    )


def project_to_workspace(
    points: object, scenario: Scenario = DEFAULT_SCENARIO, workspace: str = DEFAULT_WORKSPACE
) -> np.ndarray:
    """Where the gripper goes for targets (..., 3) outside ``workspace``: a reachable point on
    the line from the shoulder centre (:func:`_shoulder_centres`) to the target.

    First the target is moved along that line to :data:`PROJECTION_FRACTION` of the arm's full
    stretch R (``hypot(forearm + wrist_to_flange + TCP_OFFSET, elbow_offset) + upper_arm``) if
    it is farther; for ``"torus"`` that point is inside (the torus is the points within R of the
    centre).  If it is not in ``workspace`` (the joint limits bite), the segment from it to the
    centre is sampled from the outer end on and the bracket before the first sample in
    ``workspace`` bisected; the point returned is one the test accepted, so the loop's IK
    reaches it.
    NaN where there is none on the segment, on the A1 axis, or for a NaN target.  A target
    inside is not kept as it is: use :func:`gripper_target` for that.
    """
    check_workspace(workspace)
    points = _points(points)
    lead = points.shape[:-1]
    p = points.reshape(-1, 3)
    m = scenario.kinematic_model
    stretch = math.hypot(m.forearm + m.wrist_to_flange + kinematics.TCP_OFFSET, m.elbow_offset)
    limit = PROJECTION_FRACTION * (stretch + m.upper_arm)
    centre = _shoulder_centres(p, m)
    d = p - centre
    dist = np.linalg.norm(d, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        shrink = np.where(dist > limit, limit / dist, 1.0)
    first = centre + d * shrink[:, None]
    out = np.full_like(p, np.nan)
    ok = np.all(np.isfinite(first), axis=-1)
    idx = np.flatnonzero(ok)
    good = in_workspace(first[idx], scenario, workspace)
    out[idx[good]] = first[idx[good]]
    todo = idx[~good]
    if todo.size:
        out[todo] = _search_segment(first[todo], centre[todo], scenario, workspace)
    return out.reshape(*lead, 3)


def _search_segment(
    outer: np.ndarray, inner: np.ndarray, scenario: Scenario, workspace: str
) -> np.ndarray:
    """The outermost point in ``workspace`` on each segment ``outer`` -> ``inner`` (N, 3): the
    samples are tested from the outer end on (each call only for the rows still without one),
    then the bracket before the first one inside is bisected.  NaN rows where no sample is
    inside.  Every row gets the same points whatever the batch, so one call and a batch agree."""
    n = len(outer)
    step = inner - outer
    best = np.full_like(outer, np.nan)  # the innermost bracket's inside end, as tested
    hi = np.full(n, np.nan)
    todo = np.arange(n)
    for j in range(1, _PROJECTION_SAMPLES + 1):
        if not todo.size:
            break
        s = j / _PROJECTION_SAMPLES
        points = outer[todo] + s * step[todo]
        ok = in_workspace(points, scenario, workspace)
        hi[todo[ok]] = s
        best[todo[ok]] = points[ok]
        todo = todo[~ok]
    rows = np.flatnonzero(~np.isnan(hi))
    hi = hi[rows]
    lo = hi - 1.0 / _PROJECTION_SAMPLES
    for _ in range(_PROJECTION_BISECTIONS if rows.size else 0):
        mid = 0.5 * (lo + hi)
        points = outer[rows] + mid[:, None] * step[rows]
        ok = in_workspace(points, scenario, workspace)
        best[rows[ok]] = points[ok]
        hi = np.where(ok, mid, hi)
        lo = np.where(ok, lo, mid)
    return best


def gripper_target(
    points: object, scenario: Scenario = DEFAULT_SCENARIO, workspace: str = DEFAULT_WORKSPACE
) -> tuple[np.ndarray, np.ndarray]:
    """Where the gripper goes for targets ``points`` (..., 3): the target itself where it is in
    ``workspace`` (:func:`in_workspace`), else :func:`project_to_workspace` (NaN where no
    reachable point was found, and for NaN input).  Returns ``(position (..., 3), inside
    (...,))``, ``inside`` saying which targets were kept as they are."""
    points = _points(points)
    inside = in_workspace(points, scenario, workspace)
    out = points.copy()
    if not np.all(inside):
        out[~inside] = project_to_workspace(points[~inside], scenario, workspace)
    return out, inside


# --------------------------------------------------------------------------- throws
@dataclass(frozen=True, eq=False)
class Throws:
    """A batch of N throws: ``start`` (N, 3), initial ``velocity`` (N, 3) and per-throw ``seeds``
    (N,) int64 -- :func:`velocities_from_seeds` rebuilds each velocity from its seed alone."""

    start: np.ndarray
    velocity: np.ndarray
    seeds: np.ndarray

    def __post_init__(self) -> None:
        start = _vector(self.start, "start")
        velocity = _vector(self.velocity, "velocity")
        seeds = np.asarray(self.seeds)
        if start.ndim != 2 or velocity.shape != start.shape:
            raise ValueError(
                f"start and velocity must both be (N, 3), got {start.shape} and {velocity.shape}"
            )
        if seeds.shape != start.shape[:1] or not np.issubdtype(seeds.dtype, np.integer):
            raise ValueError(
                f"seeds must be ({len(start)},) integers, got {seeds.shape} {seeds.dtype}"
            )
        object.__setattr__(self, "start", _frozen(start))
        object.__setattr__(self, "velocity", _frozen(velocity))
        seeds = np.array(seeds, dtype=np.int64)
        seeds.flags.writeable = False
        object.__setattr__(self, "seeds", seeds)

    def __len__(self) -> int:
        return len(self.seeds)


def velocities_from_seeds(seeds: object, scenario: Scenario) -> np.ndarray:
    """Initial velocities (N, 3), each uniform in the scenario's box, drawn from a numpy
    Generator seeded with that throw's seed (so one seed reproduces one throw)."""
    seeds = np.asarray(seeds, dtype=np.int64).reshape(-1)
    lo, hi = scenario.velocity_min, scenario.velocity_max
    unit = np.array([np.random.default_rng(int(s)).random(3) for s in seeds]).reshape(-1, 3)
    return lo + (hi - lo) * unit


def _row_keys(v: np.ndarray) -> list[bytes]:
    # +0.0 so that -0.0 and 0.0 count as the same value
    return [row.tobytes() for row in np.ascontiguousarray(v + 0.0)]


def sample_throws(
    rng: np.random.Generator,
    n: int,
    scenario: Scenario = DEFAULT_SCENARIO,
    require_reachable: bool = True,
    exclude: object | None = None,
    max_candidates: int | None = None,
) -> Throws:
    """``n`` throws from ``scenario.start`` with velocities uniform in the scenario's box.

    The protocol of the paper (section 3.2): each candidate gets a seed from ``rng`` and its
    velocity from that seed (:func:`velocities_from_seeds`); with ``require_reachable`` it is
    kept only if its trajectory enters the reachable workspace (C3,
    :func:`trajectory_enters_workspace`); a velocity identical to an earlier one or to a row of
    ``exclude`` (M, 3) is dropped.  Candidates are tested in batches, in the order drawn, so the
    result depends only on the generator's state.  ``ValueError`` if ``max_candidates``
    (default ``1000 * n + 1000``) are used up first.
    """
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng must be a numpy Generator, got {type(rng).__name__}")
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 0:
        raise ValueError(f"n must be a non-negative integer, got {n!r}")
    n = int(n)
    used: set[bytes] = set()
    if exclude is not None:
        ex = _vector(exclude, "exclude")
        used.update(_row_keys(ex.reshape(-1, 3)))
    limit = 1000 * n + 1000 if max_candidates is None else int(max_candidates)
    start = scenario.start
    seeds_out: list[int] = []
    vel_out: list[np.ndarray] = []
    drawn = 0
    accept_rate = 1.0
    while len(seeds_out) < n:
        if drawn >= limit:
            raise ValueError(
                f"sample_throws: only {len(seeds_out)} of {n} unique"
                f"{' reachable' if require_reachable else ''} throws after {drawn} candidates; "
                "widen the velocity box or move the start position"
            )
        need = n - len(seeds_out)
        batch = min(limit - drawn, max(8, math.ceil(1.25 * need / max(accept_rate, 0.05))))
        seeds = rng.integers(0, np.iinfo(np.int64).max, size=batch, dtype=np.int64)
        velocity = velocities_from_seeds(seeds, scenario)
        if require_reachable:
            ok = trajectory_enters_workspace(
                np.broadcast_to(start, velocity.shape), velocity, scenario
            )
        else:
            ok = np.ones(batch, dtype=bool)
        accepted = 0
        for seed, vel, good, key in zip(seeds, velocity, ok, _row_keys(velocity), strict=True):
            if not good or key in used:
                continue
            used.add(key)
            accepted += 1
            if len(seeds_out) < n:
                seeds_out.append(int(seed))
                vel_out.append(vel)
        drawn += batch
        accept_rate = max(accepted / batch, 0.0)
    velocity = np.array(vel_out).reshape(-1, 3)
    return Throws(
        start=np.broadcast_to(start, velocity.shape).copy(),
        velocity=velocity,
        seeds=np.array(seeds_out, dtype=np.int64),
    )


# --------------------------------------------------------------------------- grasp
def swept_sphere_hit(
    ball0: object, ball1: object, tcp0: object, tcp1: object, radius: object
) -> tuple[np.ndarray, np.ndarray]:
    """Continuous test of a ball centre against the detection sphere over one step.

    The ball goes linearly from ``ball0`` to ``ball1`` and the tcp from ``tcp0`` to ``tcp1``
    (all (..., 3)) during the step.  Returns ``hit`` (...,) bool -- the centre distance is
    ``<= radius`` at some moment of the step -- and ``fraction`` (...,) in [0, 1], the earliest
    such moment as a fraction of the step (0 if it starts inside), NaN where there is no hit.
    (Over a 1/240 s step the ball's real parabola leaves its chord by g dt^2 / 8 = 21 um.)
    """
    b0 = _vector(ball0, "ball0")
    b1 = _vector(ball1, "ball1")
    c0 = _vector(tcp0, "tcp0")
    c1 = _vector(tcp1, "tcp1")
    r = _finite(radius, "radius")
    if np.any(r <= 0):
        raise ValueError("radius must be > 0")
    d0 = b0 - c0
    dv = (b1 - b0) - (c1 - c0)
    a = np.sum(dv * dv, axis=-1)
    b = np.sum(d0 * dv, axis=-1)
    c = np.sum(d0 * d0, axis=-1) - r * r
    disc = b * b - a * c
    inside = c <= 0
    # entry root s = (-b - sqrt(disc)) / a = c / (-b + sqrt(disc)): stable when approaching (b<0);
    # a relative motion so slow that the root overflows to inf enters after the step, not in it
    approaching = (b < 0) & (disc >= 0)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        s = c / (-b + np.sqrt(np.maximum(disc, 0.0)))
    enters = ~inside & approaching & (s <= 1.0)
    hit = inside | enters
    fraction = np.where(inside, 0.0, np.where(enters, np.clip(s, 0.0, 1.0), np.nan))
    return hit, fraction


def grasp_test(
    ball0: object, ball1: object, tcp0: object, tcp1: object, closed: object, radius: object
) -> tuple[np.ndarray, np.ndarray]:
    """The paper's catch rule over one step: the gripper is ``closed`` (bool, (...,)) and the ball
    centre comes inside the detection sphere (:func:`swept_sphere_hit`).

    Returns ``caught`` (...,) and ``fraction`` (...,) of the step at the catch, NaN where not
    caught.  From then on the ball moves with the gripper: the caller stores
    ``lerp(ball0, ball1, f) - lerp(tcp0, tcp1, f)`` and keeps the ball at tcp + that offset.
    """
    closed_arr = np.asarray(closed)
    if closed_arr.dtype != bool:
        raise ValueError(f"closed must be boolean, got dtype {closed_arr.dtype}")
    hit, fraction = swept_sphere_hit(ball0, ball1, tcp0, tcp1, radius)
    caught = hit & closed_arr
    return caught, np.where(caught, fraction, np.nan)


def landing_fraction(ball0: object, ball1: object, scenario: Scenario) -> np.ndarray:
    """The fraction (...,) of a step at which the ball reaches the floor, the ball going
    linearly from ``ball0`` to ``ball1`` (..., 3) as in :func:`swept_sphere_hit`.

    It is ``inf`` where the ball is still above the floor at the step's end, 0 where it starts
    on the floor and ``-inf`` where it starts below (no moment of the step is before the
    landing).  A catch in the step counts only up to this moment: past it the ball is on the
    floor (the flight functions carry it on below; see the module docstring).
    """
    h0 = _vector(ball0, "ball0")[..., 2] - (scenario.ball_radius + scenario.floor_z)
    h1 = _vector(ball1, "ball1")[..., 2] - (scenario.ball_radius + scenario.floor_z)
    with np.errstate(divide="ignore", invalid="ignore"):
        crossing = np.where(h0 > 0.0, h0 / (h0 - h1), 0.0)
    return np.where(h0 < 0.0, -np.inf, np.where(h1 <= 0.0, crossing, np.inf))


def first_catch(
    ball: np.ndarray,
    tcp0: np.ndarray,
    tcp1: np.ndarray,
    closed: np.ndarray,
    scenario: Scenario,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The control loop's catch rule for N throws on the tick grid, all at once.

    ``ball`` (N, T, 3) is the ball at the ticks ``k * scenario.physics_dt`` after the launch;
    the step ``k`` (from tick ``k`` to ``k + 1``) is tested with :func:`grasp_test` against the
    tcp going from ``tcp0`` to ``tcp1`` and the grip ``closed`` (each (N, T-1, ...) or
    broadcastable).  A throw ends at the first step after which the ball is on the floor or the
    flight has lasted ``max_flight_time`` (the last step if neither), and is caught when a step
    up to that one catches it -- in the landing step, before the moment the ball reaches the
    floor (:func:`landing_fraction`).  Returns ``caught`` (N,), ``k`` (N,) the step of the catch or of
    the end, and ``fraction`` (N,) of step ``k`` at the catch (NaN where not caught).
    """
    if ball.ndim != 3 or ball.shape[1] < 2 or ball.shape[2] != 3:
        raise ValueError(f"ball must be (N, T >= 2, 3): two ticks make a step, got {ball.shape}")
    n, n_t = ball.shape[:2]
    dt = scenario.physics_dt
    hit, fraction = grasp_test(
        ball[:, :-1], ball[:, 1:], tcp0, tcp1, closed, scenario.detection_radius
    )
    hit &= fraction <= landing_fraction(ball[:, :-1], ball[:, 1:], scenario)
    fraction = np.where(hit, fraction, np.nan)
    t_after = dt * np.arange(1, n_t)
    ended = (ball[:, 1:, 2] - scenario.ball_radius <= scenario.floor_z) | (
        t_after[None, :] >= scenario.max_flight_time
    )
    first_end = np.where(ended.any(axis=1), np.argmax(ended, axis=1), n_t - 2)
    first_hit = np.where(hit.any(axis=1), np.argmax(hit, axis=1), n_t)
    caught = first_hit <= first_end
    k = np.where(caught, first_hit, first_end)
    rows = np.arange(n)
    at_k = np.where(caught, fraction[rows, np.minimum(k, n_t - 2)], np.nan)
    return caught, k, at_k


def lerp(x0: object, x1: object, fraction: object) -> np.ndarray:
    """Point (..., 3) a ``fraction`` (...,) of the way from ``x0`` to ``x1`` (..., 3)."""
    x0 = _vector(x0, "x0")
    x1 = _vector(x1, "x1")
    f = np.asarray(fraction, dtype=float)[..., None]
    return x0 + f * (x1 - x0)
