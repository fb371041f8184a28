"""Autonomous catching, the paper's experiments (section 4, Tables 2-5) and the demonstrations.

* **Autonomous mode** -- the ball's initial velocity goes through the trained network; the
  gripper is at the predicted tcp position from the launch on (the paper applies no kinematic
  constraints: the arm is there in time) and closed, so the ball is caught as soon as its centre
  enters the detection sphere (the same continuous rule as for the operator,
  :func:`vrcatch_web.world.grasp_test`).  A prediction outside the reachable workspace is
  counted and reported; with ``outside="project"`` (:data:`DEFAULT_OUTSIDE`) the gripper goes
  to the reachable point :func:`vrcatch_web.world.gripper_target` gives for it (the loop's rule
  for the operator's hand), with ``"miss"`` it is a miss.  :class:`NetworkPolicy` is this for the
  :class:`~vrcatch_web.control.ControlLoop` (its ``policy``); :func:`autonomous_catches` is the
  same for a whole batch of throws at once (the experiments).
* **Experiment 1** (:func:`experiment1`) replays every throw of the learning set and of the five
  test sets; **Experiment 2** (:func:`experiment2`) throws 1,000 new random balls (unique
  velocities, no C3 filter) and counts grasps, unreachable throws (the trajectory never enters
  the reachable workspace) and coverage = grasps / (throws - unreachable); beside it the second
  reading of "unreachable", the prediction is outside the workspace (``unreachable_prediction``,
  ``coverage_prediction_reading``).
* **Demonstrations** -- :func:`record_demonstrations` drives the simulated operator through the
  real control loop and session recorder on a simulated clock until it has caught the asked
  number of balls; :func:`fast_demonstrations` computes the same throws batched
  (:func:`vrcatch_web.inputs.simulated.evaluate_plans`) and is tested to give the same catches.
* ``vrcatch-web demo`` (:mod:`vrcatch_web.commands.reproduce`) records a demonstration session.
  The whole paper end to end (training with 100 and 50 trials, both experiments, the tables
  beside the paper's numbers, ``results.json``, the report and the plots) is
  :mod:`vrcatch_web.reproduce`.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vrcatch_web import world
from vrcatch_web.defaults import DEFAULT_OUTSIDE, OUTSIDE_MODES
from vrcatch_web.inputs import simulated
from vrcatch_web.world import Scenario

__all__ = [
    "DEFAULT_OUTSIDE",
    "DEFAULT_WORKSPACE",
    "DEMO_CHUNK",
    "OUTSIDE_MODES",
    "PHYSICS_SETTLE_TIME",
    "WORKSPACES",
    "AutonomousResult",
    "DemoSummary",
    "Experiment1Row",
    "Experiment2Result",
    "NetworkPolicy",
    "UnreachableTarget",
    "autonomous_catches",
    "coverage",
    "demo_throws",
    "experiment1",
    "experiment2",
    "fast_demonstrations",
    "in_workspace",
    "record_demonstrations",
    "resume_differences",
    "trajectory_enters",
]

#: throws are drawn for a demonstration in chunks of this many (same order in every path)
DEMO_CHUNK = 100


# --------------------------------------------------------------------------- workspaces
# the workspace tests live in world.py, beside the rule of where the gripper goes
WORKSPACES = world.WORKSPACES
DEFAULT_WORKSPACE = world.DEFAULT_WORKSPACE
in_workspace = world.in_workspace
_check_workspace = world.check_workspace

# OUTSIDE_MODES, DEFAULT_OUTSIDE: vrcatch_web.defaults (shared with the commands)


def _check_outside(outside: object) -> str:
    if outside not in OUTSIDE_MODES:
        raise ValueError(f"outside: one of {OUTSIDE_MODES}, got {outside!r}")
    return str(outside)


def trajectory_enters(
    start: object,
    velocity: object,
    scenario: Scenario = world.DEFAULT_SCENARIO,
    workspace: str = DEFAULT_WORKSPACE,
) -> np.ndarray:
    """(N,) the trajectory enters ``workspace`` before landing (sampled every
    ``scenario.workspace_step`` from the launch, as the C3 filter
    :func:`vrcatch_web.world.trajectory_enters_workspace`, which is the ``"joint-limits"`` case)."""
    _check_workspace(workspace)
    velocity = np.atleast_2d(np.asarray(velocity, dtype=float))
    start = np.broadcast_to(np.asarray(start, dtype=float), velocity.shape)
    if workspace == "joint-limits":
        return np.asarray(world.trajectory_enters_workspace(start, velocity, scenario), bool)
    t_land = world.landing_time(start, velocity, scenario)
    step = scenario.workspace_step
    n_samples = math.floor(float(np.max(t_land, initial=0.0)) / step + 1e-9) + 1
    times = step * np.arange(n_samples)
    positions, _ = world.simulate_flight(start, velocity, times, scenario)
    in_flight = times[None, :] <= t_land[:, None] + 1e-12
    return np.any(in_flight & in_workspace(positions, scenario, "torus"), axis=1)


# --------------------------------------------------------------------------- autonomous mode
class UnreachableTarget(ValueError):
    """The network's predicted tcp position is outside the reachable workspace."""


def _model_inputs(model: Any, start: np.ndarray, velocity: np.ndarray) -> np.ndarray:
    n_inputs = getattr(model, "n_inputs", 3)
    return np.hstack([start, velocity]) if n_inputs == 6 else velocity


def _predict(model: Any, start: np.ndarray, velocity: np.ndarray) -> np.ndarray:
    if callable(model) and not hasattr(model, "predict"):
        return np.asarray(model(start, velocity), dtype=float).reshape(-1, 3)
    return np.asarray(model.predict(_model_inputs(model, start, velocity)), float).reshape(-1, 3)


class NetworkPolicy:
    """The learned network as the control loop's ``policy``: :meth:`target` gives the tcp
    position for a launch.  ``workspace`` is the reachability test (one of :data:`WORKSPACES`),
    ``outside`` (one of :data:`OUTSIDE_MODES`) what a prediction outside it gives: ``"project"``
    the point :func:`vrcatch_web.world.gripper_target` gives (counted in
    :attr:`projected_targets`), ``"miss"`` -- or a projection that finds no reachable point --
    :class:`UnreachableTarget` (the loop then leaves the gripper out of play: a miss).  Every
    prediction outside is counted in :attr:`unreachable_targets`, whatever ``outside``."""

    def __init__(
        self,
        model: Any,
        scenario: Scenario = world.DEFAULT_SCENARIO,
        *,
        workspace: str = DEFAULT_WORKSPACE,
        outside: str = DEFAULT_OUTSIDE,
    ) -> None:
        self.model = model
        self.scenario = scenario
        self.workspace = _check_workspace(workspace)
        self.outside = _check_outside(outside)
        self.targets = 0
        self.unreachable_targets = 0
        self.projected_targets = 0

    def target(self, start: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """Where the tcp goes (3,) for a ball launched at ``start`` with ``velocity``."""
        start = np.asarray(start, dtype=float).reshape(1, 3)
        velocity = np.asarray(velocity, dtype=float).reshape(1, 3)
        point = _predict(self.model, start, velocity)[0]
        self.targets += 1
        gripper, inside = _gripper(point[None, :], self.scenario, self.workspace, self.outside)
        if bool(inside[0]):
            return point
        self.unreachable_targets += 1
        if not np.isnan(gripper[0, 0]):
            self.projected_targets += 1
            return gripper[0]
        raise UnreachableTarget(
            f"predicted tcp ({point[0]:.3f}, {point[1]:.3f}, {point[2]:.3f}) m is outside "
            f"the reachable workspace ({self.workspace}, outside={self.outside}): a miss"
        )


def _gripper(
    target: np.ndarray, scenario: Scenario, workspace: str, outside: str
) -> tuple[np.ndarray, np.ndarray]:
    """Where the gripper stands for predictions (N, 3) -- NaN rows: out of play -- and which
    predictions are inside ``workspace``."""
    if outside == "project":
        return world.gripper_target(target, scenario, workspace)
    inside = world.in_workspace(target, scenario, workspace)
    return np.where(inside[:, None], target, np.nan), inside


@dataclass(frozen=True)
class AutonomousResult:
    """Autonomous catching of N throws.  ``target`` (N, 3) predicted tcp; ``target_reachable``
    (N,) the prediction is inside the workspace; ``gripper`` (N, 3) where the closed gripper
    stood (the prediction, its projection, or NaN: out of play); ``enters_workspace`` (N,) the
    trajectory enters the reachable workspace (C3); ``caught`` (N,); ``catch_time`` (N,) seconds
    after launch (NaN: not caught).  Every field is an (N, ...) array (code concatenates
    results field by field)."""

    start: np.ndarray
    velocity: np.ndarray
    target: np.ndarray
    target_reachable: np.ndarray
    gripper: np.ndarray
    enters_workspace: np.ndarray
    caught: np.ndarray
    catch_time: np.ndarray

    def __len__(self) -> int:
        return len(self.caught)

    @property
    def outcomes(self) -> np.ndarray:
        """(N,) strings: caught / missed / unreachable (trajectory outside the workspace),
        the control loop's outcome names."""
        out = np.where(
            self.caught, "caught", np.where(self.enters_workspace, "missed", "unreachable")
        )
        return out.astype(object)


def autonomous_catches(
    model: Any,
    start: object,
    velocity: object,
    scenario: Scenario = world.DEFAULT_SCENARIO,
    *,
    enters_workspace: np.ndarray | None = None,
    workspace: str = DEFAULT_WORKSPACE,
    outside: str = DEFAULT_OUTSIDE,
) -> AutonomousResult:
    """Autonomous mode for N throws at once (``start``, ``velocity`` (N, 3) or (3,)).

    ``model`` is a :class:`~vrcatch_web.learning.TrainedModel` (anything with ``predict``) or a
    callable ``(start (N, 3), velocity (N, 3)) -> (N, 3)``.  The gripper stands closed at the
    prediction -- outside ``workspace`` (one of :data:`WORKSPACES`, also the test of the
    trajectories) at its projection (``outside="project"``, :func:`world.gripper_target`) or
    nowhere (``"miss"``); the ball is stepped at the physics rate and tested with
    :func:`world.grasp_test` on every step until it reaches the floor or ``max_flight_time``,
    as the control loop does.  Pass ``enters_workspace`` when it is known already (it costs a
    second reachability call).
    """
    _check_workspace(workspace)
    _check_outside(outside)
    velocity = np.atleast_2d(np.asarray(velocity, dtype=float))
    start = np.broadcast_to(np.asarray(start, dtype=float), velocity.shape).copy()
    if velocity.ndim != 2 or velocity.shape[1] != 3:
        raise ValueError(f"velocity must be (N, 3), got {velocity.shape}")
    n = len(velocity)
    target = _predict(model, start, velocity)
    if target.shape != (n, 3):
        raise ValueError(f"the model gave {target.shape} predictions for {n} throws")
    gripper, reachable = _gripper(target, scenario, workspace, outside)
    in_play = ~np.isnan(gripper[:, 0])
    if enters_workspace is None:
        enters_workspace = trajectory_enters(start, velocity, scenario, workspace)
    enters_workspace = np.asarray(enters_workspace, dtype=bool).reshape(n)

    dt = scenario.physics_dt
    n_t = int(np.ceil(scenario.max_flight_time / dt)) + 2
    times = dt * np.arange(n_t)
    ball, _ = world.simulate_flight(start, velocity, times, scenario)  # (N, T, 3)
    safe_tcp = np.nan_to_num(gripper)[:, None, :]
    caught, k, fraction = world.first_catch(
        ball, safe_tcp, safe_tcp, np.broadcast_to(in_play[:, None], (n, n_t - 1)), scenario
    )
    catch_time = np.where(caught, times[k] + dt * np.nan_to_num(fraction), np.nan)
    return AutonomousResult(
        start=start,
        velocity=velocity,
        target=target,
        target_reachable=reachable,
        gripper=gripper,
        enters_workspace=enters_workspace,
        caught=caught,
        catch_time=catch_time,
    )


# --------------------------------------------------------------------------- experiments
def coverage(grasps: int, throws: int, unreachable: int = 0) -> float:
    """The paper's task coverage: grasps / (throws - unreachable); NaN when nothing was
    reachable."""
    reachable_throws = throws - unreachable
    if throws < 0 or unreachable < 0 or grasps < 0 or reachable_throws < 0:
        raise ValueError(
            f"coverage: counts must be >= 0 and unreachable <= throws, got grasps={grasps}, "
            f"throws={throws}, unreachable={unreachable}"
        )
    return grasps / reachable_throws if reachable_throws else math.nan


@dataclass(frozen=True)
class Experiment1Row:
    """One row of Table 2: a set replayed autonomously."""

    set: str
    eqmt: float | None
    throws: int
    grasps: int
    coverage: float
    unreachable_targets: int
    outside: str = DEFAULT_OUTSIDE
    #: grasps of the throws whose prediction is inside the workspace
    grasps_prediction_reading: int = 0
    #: the second reading: the prediction is outside the workspace (= unreachable_targets)
    coverage_prediction_reading: float = math.nan
    result: AutonomousResult | None = field(default=None, repr=False, compare=False)

    @property
    def unreachable_prediction(self) -> int:
        """Throws of the set whose prediction is outside the workspace (the second reading)."""
        return self.unreachable_targets

    def to_dict(self) -> dict[str, Any]:
        return {
            "set": self.set,
            "EQMT": self.eqmt,
            "throws": self.throws,
            "grasps": self.grasps,
            "coverage": self.coverage,
            "unreachable_targets": self.unreachable_targets,
            "outside": self.outside,
            "unreachable_prediction": self.unreachable_prediction,
            "grasps_prediction_reading": self.grasps_prediction_reading,
            "coverage_prediction_reading": self.coverage_prediction_reading,
        }


@dataclass(frozen=True)
class Experiment2Result:
    """Table 3: new random throws.

    Two readings of "unreachable": ``unreachable`` the trajectory never enters the workspace
    (``coverage`` = grasps / (throws - unreachable)); ``unreachable_prediction`` the prediction
    is outside the workspace, whatever ``outside`` did with it (``coverage_prediction_reading``
    = grasps_prediction_reading / (throws - unreachable_prediction), the grasps of the other
    throws: with ``outside="miss"`` every grasp).  ``unreachable_targets`` counts the
    predictions outside among the throws whose trajectory enters it, ``grasps_of_projected``
    the catches by a projected gripper."""

    throws: int
    grasps: int
    unreachable: int
    coverage: float
    unreachable_targets: int
    grasps_of_unreachable: int
    outside: str = DEFAULT_OUTSIDE
    unreachable_prediction: int = 0
    grasps_prediction_reading: int = 0
    coverage_prediction_reading: float = math.nan
    grasps_of_projected: int = 0
    result: AutonomousResult | None = field(default=None, repr=False, compare=False)

    def to_dict(self) -> dict[str, Any]:
        return {
            "throws": self.throws,
            "grasps": self.grasps,
            "unreachable": self.unreachable,
            "coverage": self.coverage,
            "unreachable_targets": self.unreachable_targets,
            "grasps_of_unreachable": self.grasps_of_unreachable,
            "outside": self.outside,
            "unreachable_prediction": self.unreachable_prediction,
            "grasps_prediction_reading": self.grasps_prediction_reading,
            "coverage_prediction_reading": self.coverage_prediction_reading,
            "grasps_of_projected": self.grasps_of_projected,
        }


def _summarise_set(
    name: str, eqmt: float | None, result: AutonomousResult, outside: str
) -> Experiment1Row:
    grasps = int(result.caught.sum())
    outside_count = int((~result.target_reachable).sum())
    grasps_inside = int((result.caught & result.target_reachable).sum())
    return Experiment1Row(
        set=name,
        eqmt=eqmt,
        throws=len(result),
        grasps=grasps,
        coverage=coverage(grasps, len(result)),
        unreachable_targets=outside_count,
        outside=outside,
        grasps_prediction_reading=grasps_inside,
        coverage_prediction_reading=coverage(grasps_inside, len(result), outside_count),
        result=result,
    )


def experiment1(
    model: Any,
    dataset: Any,
    scenario: Scenario = world.DEFAULT_SCENARIO,
    *,
    progress: Callable[[float], None] | None = None,
    workspace: str = DEFAULT_WORKSPACE,
    outside: str = DEFAULT_OUTSIDE,
    sessions_dir: Path | str | None = None,
) -> list[Experiment1Row]:
    """Experiment 1: the model's learning set and test sets replayed autonomously (Table 2).

    ``dataset`` is the :class:`~vrcatch_web.learning.Dataset` the model was trained on (its
    ``split`` indexes it).  Coverage is grasps / throws: every throw of these sets was caught by
    the operator, so all are reachable.  All sets are computed in one batch.  ``outside`` as
    :func:`autonomous_catches`; each row also gives the second reading (predictions outside
    the workspace left out).  A dataset whose content hash differs is refused; with
    ``sessions_dir`` the error says what changed in the model's sessions
    (:func:`~vrcatch_web.sessions.describe_changes`).
    """
    _check_outside(outside)
    provenance = getattr(model, "provenance", {})
    expected = provenance.get("dataset_sha256")
    if expected and getattr(dataset, "sha256", expected) != expected:
        from vrcatch_web import sessions

        changes = (
            sessions.describe_changes(provenance.get("sessions", []), sessions_dir)
            if sessions_dir is not None
            else []
        )
        raise ValueError(
            "the dataset is not the one the model was trained on (its content hash differs"
            + (": " + "; ".join(changes) if changes else ": a session changed")
            + f"; it has {len(dataset)} pairs, the model's had "
            f"{provenance.get('dataset_size', '?')}).  Train a new model on the sessions as "
            "they are now, or record further demonstrations into a new session so that the "
            "model's sessions stay as they were"
        )
    split = model.split
    sets = [("learn", None, split.learn)] + [
        (f"test{i + 1}", float(model.metrics.eqmt[i]), idx) for i, idx in enumerate(split.tests)
    ]
    inputs = np.asarray(dataset.inputs, dtype=float)
    all_idx = np.concatenate([idx for _, _, idx in sets]).astype(int)
    if all_idx.size and all_idx.max() >= len(inputs):
        raise ValueError(
            f"the model's split indexes {int(all_idx.max()) + 1} pairs, the dataset has "
            f"{len(inputs)}: give the dataset the model was trained on"
        )
    x = inputs[all_idx]
    start = x[:, :3] if x.shape[1] == 6 else np.broadcast_to(scenario.start, (len(x), 3))
    velocity = x[:, 3:] if x.shape[1] == 6 else x
    # the operator caught every one of these throws, so each trajectory enters the workspace
    result = autonomous_catches(
        model,
        start,
        velocity,
        scenario,
        enters_workspace=np.ones(len(x), dtype=bool),
        workspace=workspace,
        outside=outside,
    )
    rows, offset = [], 0
    for name, eqmt, idx in sets:
        part = _slice_result(result, offset, offset + len(idx))
        rows.append(_summarise_set(name, eqmt, part, outside))
        offset += len(idx)
        if progress is not None:
            progress(offset / max(len(all_idx), 1))
    return rows


def _slice_result(result: AutonomousResult, lo: int, hi: int) -> AutonomousResult:
    return AutonomousResult(
        *(getattr(result, f)[lo:hi] for f in AutonomousResult.__dataclass_fields__)
    )


#: Experiment 2 draws its throws from ``seed + EXPERIMENT2_SEED_OFFSET`` so that, for the seed
#: the demonstrations were recorded with, its random stream is not the demonstrations' own
EXPERIMENT2_SEED_OFFSET = 1000


def experiment2(
    model: Any,
    scenario: Scenario = world.DEFAULT_SCENARIO,
    *,
    n: int = 1000,
    seed: int = 2,
    exclude: np.ndarray | None = None,
    progress: Callable[[float], None] | None = None,
    workspace: str = DEFAULT_WORKSPACE,
    outside: str = DEFAULT_OUTSIDE,
) -> Experiment2Result:
    """Experiment 2: ``n`` new random throws (unique velocities, none equal to a row of
    ``exclude``, no C3 filter) caught autonomously (Table 3).

    Unreachable = the trajectory never enters the reachable workspace (``workspace``, one of
    :data:`WORKSPACES`, also the test of the predictions); coverage = grasps /
    (throws - unreachable).  ``grasps`` counts every catch; ``grasps_of_unreachable`` says how
    many of them were of "unreachable" throws (the ball passing within the detection radius of
    a reachable point while its centre stays outside: normally 0).  ``outside`` as
    :func:`autonomous_catches`; the second reading of "unreachable" (the prediction is outside
    the workspace) is counted beside the first (:class:`Experiment2Result`).
    """
    _check_outside(outside)
    throws = world.sample_throws(
        np.random.default_rng(seed), n, scenario, require_reachable=False, exclude=exclude
    )
    if progress is not None:
        progress(0.3)
    result = autonomous_catches(
        model, throws.start, throws.velocity, scenario, workspace=workspace, outside=outside
    )
    if progress is not None:
        progress(1.0)
    return summarise_experiment2(result, outside)


def summarise_experiment2(
    result: AutonomousResult, outside: str = DEFAULT_OUTSIDE
) -> Experiment2Result:
    """Counts of Table 3 from an :class:`AutonomousResult` (``outside``: the mode it ran with,
    recorded with the counts)."""
    throws = len(result)
    unreachable = int((~result.enters_workspace).sum())
    grasps = int(result.caught.sum())
    outside_count = int((~result.target_reachable).sum())
    grasps_inside = int((result.caught & result.target_reachable).sum())
    return Experiment2Result(
        throws=throws,
        grasps=grasps,
        unreachable=unreachable,
        coverage=coverage(grasps, throws, unreachable),
        unreachable_targets=int((result.enters_workspace & ~result.target_reachable).sum()),
        grasps_of_unreachable=int((result.caught & ~result.enters_workspace).sum()),
        outside=_check_outside(outside),
        unreachable_prediction=outside_count,
        grasps_prediction_reading=grasps_inside,
        coverage_prediction_reading=coverage(grasps_inside, throws, outside_count),
        grasps_of_projected=int((result.caught & ~result.target_reachable).sum()),
        result=result,
    )


# --------------------------------------------------------------------------- demonstrations
#: seconds the MuJoCo arm settles on the operator's resting hand before a demonstration run's
#: first throw (record_demonstrations)
PHYSICS_SETTLE_TIME = 1.0


def demo_throws(seed: int, scenario: Scenario = world.DEFAULT_SCENARIO) -> Iterator[world.Throws]:
    """The throws of a demonstration session seeded ``seed``, in chunks of :data:`DEMO_CHUNK`:
    C3-filtered (they enter the workspace), every velocity unique within the session."""
    rng = np.random.default_rng(seed)
    seen = np.zeros((0, 3))
    while True:
        chunk = world.sample_throws(rng, DEMO_CHUNK, scenario, exclude=seen if len(seen) else None)
        seen = np.vstack([seen, chunk.velocity])
        yield chunk


@dataclass(frozen=True)
class DemoSummary:
    """What a demonstration run produced: counts, the catches and where the session is."""

    throws: int
    grasps: int
    velocities: np.ndarray  # (throws, 3)
    caught: np.ndarray  # (throws,)
    catch_tcp: np.ndarray  # (throws, 3), NaN rows where missed
    session: Path | None
    seconds: float
    path: str  # "loop" or "fast"

    @property
    def ratio(self) -> float:
        """Catches per throw."""
        return self.grasps / self.throws if self.throws else math.nan

    def to_dict(self) -> dict[str, Any]:
        return {"throws": self.throws, "grasps": self.grasps, "ratio": self.ratio}


def _session_meta(
    seed: int,
    params: simulated.OperatorParams,
    scenario: Scenario,
    path: str,
    catch_with: str = "gripper",
) -> dict[str, Any]:
    return {
        "scenario": scenario.to_dict(),
        "input": f"simulated:seed={seed}",
        "simulated": True,
        "time_scale": 1.0,
        "catch_with": catch_with,
        "extra": {
            "operator": "simulated",
            "operator_seed": seed,
            "operator_params": params.to_dict(),
            "demonstration_path": path,
            "throw_chunk": DEMO_CHUNK,
        },
    }


def _differences(here: Any, there: Any, prefix: str) -> list[str]:
    """The keys of two JSON objects whose values differ, as ``prefix.key``."""
    if isinstance(here, dict) and isinstance(there, dict):
        keys = sorted(set(here) | set(there))
        return [f"{prefix}.{k}" for k in keys if here.get(k) != there.get(k)]
    return [] if here == there else [prefix]


def resume_differences(stored: Mapping[str, Any], meta: Mapping[str, Any]) -> list[str]:
    """What differs between a demonstration session's ``meta.json`` (``stored``) and the meta
    a demonstration run would create (``meta``, :func:`_session_meta`): one phrase per
    difference (seed, scenario fields, operator parameters, catch mode, loop or fast path, or
    throws the session holds that this run would not make); empty when it can be resumed."""
    from vrcatch_web import sessions

    want = sessions.make_meta(str(stored.get("name", "")), meta)
    out: list[str] = []
    extra, stored_extra = want["extra"], stored.get("extra") or {}
    names = {
        "operator_seed": "the operator's seed (--seed)",
        "operator_params": "the operator's parameters",
        "demonstration_path": "the path (loop, or --fast-demos)",
        "throw_chunk": "the throw chunk size",
        "operator": "the operator",
    }
    for key, what in names.items():
        if stored_extra.get(key) != extra[key]:
            shown = ", ".join(_differences(extra[key], stored_extra.get(key), key))
            out.append(
                f"{what}: {extra[key]!r} here, {stored_extra.get(key)!r} in the session"
                if not isinstance(extra[key], dict)
                else f"{what} differ ({shown})"
            )
    if stored.get("scenario") != want["scenario"]:
        fields = _differences(want["scenario"], stored.get("scenario"), "scenario")
        out.append(f"the scenario differs ({', '.join(fields)})")
    for key in ("input", "time_scale", "catch_with"):
        if stored.get(key) != want[key]:
            out.append(f"{key}: {want[key]!r} here, {stored.get(key)!r} in the session")
    recorded = stored.get("recorded") or {}
    allowed = {
        "input": [want["input"]],
        "time_scale": [want["time_scale"]],
        "catch_with": [want["catch_with"]],
        "controller": ["operator"],
    }
    for key, values in allowed.items():
        other = [v for v in recorded.get(key, []) if v not in values]
        if other:
            out.append(f"the session holds throws recorded with {key} {other}")
    return out


def _open_demo_session(
    session: str | None, sessions_dir: Path | str, meta: dict[str, Any], grasps: int
) -> tuple[Any | None, list[Any]]:
    """The writer of a demonstration run and the throws already in its session: a new session,
    or -- when ``session`` exists -- the same run continued (:func:`resume_differences` must be
    empty, and the session must hold at most ``grasps`` catches, else ``ValueError`` saying
    what differs, before anything is changed)."""
    from vrcatch_web import sessions

    if session is None:
        return None, []
    base = Path(sessions_dir)
    folder = sessions.session_path(session, base)
    if not os.path.lexists(folder):
        return sessions.SessionWriter.create(session, meta=meta, sessions_dir=base), []

    def refuse_another_run(stored: Mapping[str, Any]) -> None:
        differ = resume_differences(stored, meta)
        if differ:
            raise ValueError(
                f"session {session!r} exists and was not recorded by this demonstration run, "
                f"so it cannot be resumed: {'; '.join(differ)}.  Use another --session name, "
                "or the session's own settings"
            )

    refuse_another_run(sessions.load_meta(folder))  # before a repair changes anything
    writer = sessions.SessionWriter.open(session, base)  # a torn last record is repaired
    try:
        loaded = sessions.load_session(writer.path)
        refuse_another_run(loaded.meta)  # as it is now that this run holds the lock
        held = sum(r.outcome == "caught" for r in loaded.throws)
        if held > grasps:  # a run for more demonstrations: its session is not this run's
            raise ValueError(
                f"session {session!r} holds {held} caught demonstrations, more than the "
                f"{grasps} this run records (--grasps): it was recorded by a run for more, so "
                "it cannot be resumed.  Use another --session (or --out), or --grasps "
                f"{held} or more"
            )
    except BaseException:
        writer.close()
        raise
    return writer, list(loaded.throws)


def _check_resumed_throw(record: Any, seed: int, velocity: np.ndarray, index: int) -> None:
    """``ValueError`` unless a session's throw ``index`` is the one the seeded run makes."""
    if record.seed != seed or not np.array_equal(record.velocity, velocity):
        raise ValueError(
            f"throw {index} of the session (id {record.id}, seed {record.seed}) is not the "
            f"throw this run makes there (seed {seed}): the session cannot be resumed"
        )


def _check_replayed_throw(kept: Any, replayed: Any, index: int) -> None:
    """``ValueError`` unless the replay of a session's throw ``index`` ends as it was recorded."""
    if replayed.outcome != kept.outcome:
        raise ValueError(
            f"throw {index} of the session (id {kept.id}) was recorded {kept.outcome!r} but "
            f"this code's replay of it is {replayed.outcome!r}: the session was recorded by "
            "other code and cannot be resumed exactly; use another --session name"
        )


def record_demonstrations(
    grasps: int,
    *,
    seed: int = 0,
    session: str | None = None,
    sessions_dir: Path | str = Path("sessions"),
    scenario: Scenario = world.DEFAULT_SCENARIO,
    params: simulated.OperatorParams = simulated.DEFAULT_PARAMS,
    max_throws: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    catch_with: str = "gripper",
) -> DemoSummary:
    """Throw balls at the simulated operator through the real :class:`ControlLoop` (simulated
    clock, no sleeping) until it has caught ``grasps`` of them; record them with the
    :class:`~vrcatch_web.sessions.SessionWriter` into ``session`` (if given).  ``catch_with``:
    what the detection sphere follows (``"gripper"`` or ``"hand"``, ``control.SetCatchWith``).

    Between throws the loop keeps ticking until the operator's hand is back at rest, as a human
    waits to be ready.  ``progress(grasps_so_far, throws_so_far)`` after every throw.

    With the scenario's ``physics = "mujoco"`` the loop runs its world in MuJoCo (the arm
    driven, a catch the ball held between both fingers; :mod:`vrcatch_web.control`); the loop
    first ticks :data:`PHYSICS_SETTLE_TIME` so that the arm is on the operator's resting hand
    when the first ball comes (the paper's arm is there at once).  The session's meta then
    says ``physics: mujoco`` and each throw has both verdicts in its ``extra``.

    An existing ``session`` recorded by the same run (seed, scenario, operator, catch mode,
    loop path: :func:`resume_differences`) is resumed: its throws are kept, the run continues
    with the next throw seed, and the session ends with exactly the throws an uninterrupted run
    records (a killed run finishes where it stopped).  The summary counts all of them.  The
    kept throws are first played again through the loop, unrecorded, so that the arm, the
    operator and the clock are where the uninterrupted run had them when its next throw came
    (the arm's joints at rest depend on how it got there, to the sign of a zero); a kept throw
    whose outcome the replay does not give is ``ValueError`` (the session was recorded by
    other code), before anything is written.
    """
    from vrcatch_web import control

    _check_demo_counts(grasps, seed, max_throws)
    limit = max_throws if max_throws is not None else 20 * grasps + 100
    device = simulated.SimulatedOperator(
        f"simulated:seed={seed}", seed=seed, params=params, scenario=scenario
    )
    meta = _session_meta(seed, params, scenario, "loop", catch_with)
    writer, records = _open_demo_session(session, sessions_dir, meta, grasps)
    done = len(records)  # kept throws (resume): played again first, neither recorded nor listed
    try:
        clock = control.SimClock(0.0)
        device.set_clock(clock)
        device.connect()
        loop = control.ControlLoop(
            scenario,
            device,
            clock=clock,
            recorder=None if done else writer,
            rng=np.random.default_rng(seed),
            on_throw_end=None if done else records.append,
            catch_with=catch_with,
        )
    except BaseException:
        if writer is not None:
            writer.close()
        raise
    if scenario.physics == "mujoco":
        for _ in range(round(PHYSICS_SETTLE_TIME / scenario.physics_dt)):
            loop.step()
    started = time.perf_counter()
    caught = sum(r.outcome == "caught" for r in records)
    if done and progress is not None:
        progress(caught, done)
    index = 0
    try:
        for chunk in demo_throws(seed, scenario):
            if caught >= grasps or len(records) >= limit:
                break
            for i in range(len(chunk)):
                index += 1
                kept = records[index - 1] if index <= done else None
                if kept is not None:  # in the session already: played again, unrecorded
                    _check_resumed_throw(kept, int(chunk.seeds[i]), chunk.velocity[i], index - 1)
                loop.submit(
                    control.ThrowCommand(
                        velocity=chunk.velocity[i], start=chunk.start[i], seed=int(chunk.seeds[i])
                    )
                )
                while loop.busy:
                    loop.step()
                ready = device.ready_at()
                while clock.now() < ready:
                    loop.step()
                if kept is not None:
                    _check_replayed_throw(kept, loop.last_record, index - 1)
                    if index == done:  # caught up: record and list from the next throw on
                        loop.submit(control.SetRecorder(writer, next_id=writer.next_id))
                        loop.on_throw_end = records.append
                    continue
                if loop.stats.recorder_error:
                    raise RuntimeError(loop.stats.recorder_error)
                caught += records[-1].outcome == "caught"
                if progress is not None:
                    progress(caught, len(records))
                if caught >= grasps or len(records) >= limit:
                    break
            if caught >= grasps or len(records) >= limit:
                break
    finally:
        device.disconnect()
        if writer is not None:
            writer.close()
    return _summary_from_records(
        records,
        None if writer is None else writer.path,
        time.perf_counter() - started,
        "loop",
    )


def _summary_from_records(
    records: list[Any], path: Path | None, seconds: float, how: str
) -> DemoSummary:
    velocities = np.array([r.velocity for r in records], dtype=float).reshape(-1, 3)
    caught = np.array([r.outcome == "caught" for r in records], dtype=bool)
    tcp = np.array(
        [r.catch_tcp if r.catch_tcp is not None else np.full(3, np.nan) for r in records], float
    ).reshape(-1, 3)
    return DemoSummary(len(records), int(caught.sum()), velocities, caught, tcp, path, seconds, how)


def _check_demo_counts(grasps: int, seed: int, max_throws: int | None) -> None:
    """``ValueError`` naming a count or seed that cannot run, before a session is touched."""
    for name, value, low in (
        ("grasps", grasps, 1),
        ("seed", seed, 0),
        ("max_throws", max_throws, 1),
    ):
        if value is None and name == "max_throws":
            continue
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < low:
            raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")


def fast_demonstrations(
    grasps: int,
    *,
    seed: int = 0,
    session: str | None = None,
    sessions_dir: Path | str = Path("sessions"),
    scenario: Scenario = world.DEFAULT_SCENARIO,
    params: simulated.OperatorParams = simulated.DEFAULT_PARAMS,
    max_throws: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> DemoSummary:
    """The throws :func:`record_demonstrations` makes, computed in batches of
    :data:`DEMO_CHUNK` (:func:`simulated.plan_catches` + :func:`simulated.evaluate_plans`): the
    same catches, catch times and tcp positions (tests/test_experiments.py checks it).

    Every throw starts with the hand at rest, as in the loop runs.  With ``session`` the throws
    are recorded through the :class:`~vrcatch_web.sessions.SessionWriter` with their ball, hand
    and grip series at the physics rate; the joint series is NaN (no IK is run) and the session
    says ``demonstration_path: fast``.  An existing ``session`` of the same run is resumed, as
    in :func:`record_demonstrations`.
    """
    _check_demo_counts(grasps, seed, max_throws)
    if scenario.physics != "paper":
        raise ValueError(
            "fast demonstrations compute the paper model's catches (batched); with physics "
            f"{scenario.physics!r} the demonstrations step the control loop (drop --fast-demos)"
        )
    limit = max_throws if max_throws is not None else 20 * grasps + 100
    meta = _session_meta(seed, params, scenario, "fast")
    writer, existing = _open_demo_session(session, sessions_dir, meta, grasps)
    started = time.perf_counter()
    velocities, caught_all, tcp_all = [], [], []
    n_caught = n_throws = 0
    rest = np.asarray(params.rest, dtype=float)
    try:
        for chunk in demo_throws(seed, scenario):
            if n_caught >= grasps or n_throws >= limit:
                break
            done = min(max(len(existing) - n_throws, 0), len(chunk))  # in the session already
            for i in range(done):
                record = existing[n_throws + i]
                _check_resumed_throw(record, int(chunk.seeds[i]), chunk.velocity[i], n_throws + i)
            if done == len(chunk):  # the whole chunk: counted from the session
                for record in existing[n_throws : n_throws + done]:
                    velocities.append(record.velocity)
                    caught_all.append(record.outcome == "caught")
                    n_caught += record.outcome == "caught"
                    tcp_all.append(
                        record.catch_tcp if record.catch_tcp is not None else np.full(3, np.nan)
                    )
                n_throws += done
                continue
            idx = np.arange(n_throws, n_throws + len(chunk))
            noise = simulated.throw_noise(seed, idx)
            plan = simulated.plan_catches(
                chunk.start, chunk.velocity, noise, scenario, params, hand_start=rest
            )
            out = simulated.evaluate_plans(chunk.start, chunk.velocity, plan, scenario)
            cum = n_caught + np.cumsum(out.caught)
            stop_at = len(chunk)
            reached = np.flatnonzero(cum >= grasps)
            if reached.size:
                stop_at = int(reached[0]) + 1
            stop_at = min(stop_at, limit - n_throws)
            for i in range(stop_at):
                if writer is not None and i >= done:
                    writer.append(_fast_record(int(idx[i]), chunk, i, plan, out, scenario, seed))
                velocities.append(chunk.velocity[i])
                caught_all.append(bool(out.caught[i]))
                tcp_all.append(out.catch_tcp[i])
            n_throws += stop_at
            n_caught += int(out.caught[:stop_at].sum())
            if progress is not None:
                progress(n_caught, n_throws)
            if n_caught >= grasps or n_throws >= limit:
                break
    finally:
        if writer is not None:
            writer.close()
    return DemoSummary(
        n_throws,
        n_caught,
        np.array(velocities, float).reshape(-1, 3),
        np.array(caught_all, bool),
        np.array(tcp_all, float).reshape(-1, 3),
        None if writer is None else writer.path,
        time.perf_counter() - started,
        "fast",
    )


def _fast_record(
    throw_id: int,
    chunk: world.Throws,
    i: int,
    plan: simulated.CatchPlan,
    out: simulated.DemoOutcomes,
    scenario: Scenario,
    seed: int,
) -> Any:
    from vrcatch_web.sessions import ThrowRecord

    dt = scenario.physics_dt
    n_samples = int(out.end_step[i]) + 1  # the loop records one sample per physics step
    times = dt * np.arange(1, n_samples + 1)
    if out.caught[i]:
        times[-1] = out.catch_time[i]
    ball, _ = world.simulate_flight(chunk.start[i], chunk.velocity[i], times, scenario)
    one = simulated.CatchPlan(
        **{
            f: (
                getattr(plan, f)
                if f in ("return_duration", "rest")
                else getattr(plan, f)[i : i + 1]
            )
            for f in simulated.CatchPlan.__dataclass_fields__
        }
    )
    hand, grip = simulated.hand_state(one, (times - dt)[None, :])
    caught = bool(out.caught[i])
    return ThrowRecord(
        id=throw_id,
        seed=int(chunk.seeds[i]),
        start=chunk.start[i],
        velocity=chunk.velocity[i],
        outcome="caught" if caught else "missed",
        catch_time=float(out.catch_time[i]) if caught else None,
        catch_tcp=out.catch_tcp[i] if caught else None,
        time_scale=1.0,
        series={
            "t": times,
            "ball": ball,
            "hand": hand[0],
            "grip": grip[0],
            "q": np.full((len(times), 6), np.nan),
        },
        extra={"path": "fast"},
        input=f"simulated:seed={seed}",
        simulated=True,
    )
