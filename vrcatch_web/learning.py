"""Learning from demonstrations: the paper's 3-8-3 sigmoid network, its training and model files.

The pieces, in the order data flows through them:

* :class:`Dataset`: (inputs, outputs) pairs, one per caught throw -- the ball's initial velocity
  (optionally preceded by its start position: the 6-input variant) and the tcp position at the
  catch.  Built from sessions (:meth:`Dataset.from_sessions`) or arrays
  (:meth:`Dataset.from_arrays`); duplicate input vectors, NaN/inf, text or booleans and wrong or
  ragged shapes are refused.
* :class:`Split`: the paper's sets, reproducible from a seed (:meth:`Dataset.split`).
* :class:`Scaling`: inputs and outputs mapped into [0.1, 0.9] (inside the sigmoid's range) from
  the closed domains: the scenario's velocity box and a box around the reachable workspace.
* :class:`Network`: the network (inputs -> sigmoid hidden -> sigmoid outputs), numpy weights;
  torch is imported only by the fast mode (:meth:`Network.to_torch`).
* :func:`train`: ``faithful`` mode (the paper's back-propagation, learning rate 0.2, NI in one of
  three units) or ``fast`` mode (full batch, L-BFGS or Adam, same network).
* :class:`TrainedModel`: the trained network with its scaling, settings, sets, errors and
  provenance; :meth:`TrainedModel.predict` maps velocities to tcp positions in metres;
  :meth:`TrainedModel.save` / :meth:`TrainedModel.load` use a JSON file (no pickle).

The paper's error measures (section 3.3), computed on *scaled* outputs as the paper's values
(about 0.05) suggest, and also reported in metres:

* ``E = 1/2 * sum_e |s_e - y_e|^2`` over the learning set,
* ``EQMA = sqrt(1/Na * sum_ea |s_ea - y_ea|^2)`` (learning set), ``EQMT`` likewise per test set,

where ``|.|`` is the Euclidean norm of the 3-vector of one pattern.  What one ``NI`` counts in
faithful mode is ``TrainSettings.ni_unit`` (:data:`NI_UNITS`): a pattern presentation, an epoch
of them, or a full-batch gradient step on E (the default, :data:`DEFAULT_NI_UNIT`); the loops
are compiled with numba (:mod:`vrcatch_web.learning_kernels`, loaded on the first faithful
training of a process).  See ``docs/learning.md`` for the three readings.

The sub-command ``vrcatch-web train`` lives in :mod:`vrcatch_web.commands.train`.
"""

from __future__ import annotations

import datetime as _dt
import functools
import hashlib
import importlib.metadata
import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from vrcatch_web import __version__, files
from vrcatch_web.defaults import (
    DEFAULT_NI_UNIT,
    FAST_MAX_EVALUATIONS,
    NI_UNITS,
    OUTPUT_DOMAINS,
    PAPER_LEARNING_RATE,
    PAPER_NI,
    PAPER_NI_FIFTY,
)
from vrcatch_web.kinematics import DEFAULT_MODEL, TCP_OFFSET, KinematicParams
from vrcatch_web.validation import finite_array, finite_number, numeric_array, whole_number

__all__ = [
    "CHECK_INTERVAL",
    "DEFAULT_NI_UNIT",
    "FAST_MAX_EVALUATIONS",
    "FAST_NI_OVERSHOOT",
    "FORMAT",
    "FORMAT_VERSION",
    "NI_UNITS",
    "OUTPUT_DOMAINS",
    "OUTPUT_DOMAIN_GRID",
    "OUTPUT_DOMAIN_SLACK",
    "PAPER_LEARNING_RATE",
    "PAPER_NI",
    "PAPER_NI_FIFTY",
    "Dataset",
    "LearningDataError",
    "Metrics",
    "ModelFileError",
    "Network",
    "NotEnoughCatchesError",
    "Scaling",
    "SourceInfo",
    "Split",
    "TrainProgress",
    "TrainSettings",
    "TrainedModel",
    "domains_for",
    "paper_errors",
    "paper_iterations",
    "read_file_array",
    "read_model_file",
    "scenario_of_sessions",
    "scenario_velocity_bounds",
    "split_advice",
    "synthetic_catches",
    "train",
    "trajectory_output_bounds",
    "workspace_bounds",
]

FORMAT = "vrcatch_web.model"
FORMAT_VERSION = 2
"""Model-file schema version.  2 added ``scaling.output_domain``; files of version 1 (whose
scaling is stored numerically just the same) still load, their domain named ``"unrecorded"``."""
READABLE_FORMAT_VERSIONS = (1, 2)
OUTPUT_DOMAIN_GRID = 17
"""Velocities per axis of the fixed grid over the velocity box that :func:`trajectory_output_bounds`
flies (17^3 = 4,913 trajectories, sampled every half physics step)."""
OUTPUT_DOMAIN_SLACK = 0.01
"""Metres added to the detection radius around the sampled reachable points: allowance for the
grid (the bounds move by at most 1.6 mm from a 17^3 to a 25^3 grid, docs/learning.md)."""
CHECK_INTERVAL = 100
"""Epochs (``epoch`` unit) or steps (``batch`` unit) between two checks of faithful training:
E recorded, progress reported, divergence, early stopping and the stop request tested (the
``presentation`` unit checks after every epoch).  The target E is tested at every unit."""

_LBFGS_ITERATIONS = 5
"""L-BFGS iterations in one optimiser step of fast mode."""
_LBFGS_MAX_EVAL = _LBFGS_ITERATIONS * 5 // 4
"""Evaluations after which a step ends: torch's default, written out because the bound below
rests on it."""
FAST_NI_OVERSHOOT = _LBFGS_MAX_EVAL
"""How far beyond ``max_iterations`` fast mode's NI can end with L-BFGS: the budget is tested
between steps (a step cannot be cut short without changing its line search, and with it every
fast-mode result), a step starts below it and makes at most ``_LBFGS_MAX_EVAL + 1``
evaluations (its line search may take one beyond ``max_eval``).  NI records the evaluations
made.  Adam makes one per step and stops exactly at the budget."""

_NI_UNIT_WORDS = {"presentation": "presentations", "epoch": "epochs", "batch": "batch steps"}

VELOCITY_NAMES = ("vx", "vy", "vz")
START_NAMES = ("px", "py", "pz")
OUTPUT_NAMES = ("tcp_x", "tcp_y", "tcp_z")


class LearningDataError(ValueError):
    """Training data that cannot be used: names what is wrong (field, rows, counts)."""


class NotEnoughCatchesError(LearningDataError):
    """The data is too small for the requested split: ``available`` pairs, ``needed`` ones
    (``parts`` says how they add up); ``advice`` ends the message."""

    def __init__(
        self,
        available: int,
        needed: int,
        parts: str,
        advice: str = "record more catches or ask for fewer",
    ) -> None:
        self.available, self.needed, self.parts = available, needed, parts
        self.summary = (
            f"not enough catches: the data has {available}, the split needs {needed} ({parts})"
        )
        super().__init__(f"{self.summary}; {advice}")


def paper_iterations(trials: int) -> int:
    """The paper's NI for a learning set of ``trials`` patterns: :data:`PAPER_NI` (86,000,
    Table 2) for 100 trials, :data:`PAPER_NI_FIFTY` (137,000, Table 4) for 50.  The paper has no
    other sizes: 50 or fewer get 137,000, more than 50 get 86,000."""
    if int(trials) != trials or trials < 1:
        raise ValueError(f"trials: a positive integer, got {trials!r}")
    return PAPER_NI_FIFTY if trials <= 50 else PAPER_NI


class ModelFileError(ValueError):
    """A model file that is malformed or does not match: names the file and the field."""


# --------------------------------------------------------------------------- domains and scaling
def workspace_bounds(
    model: KinematicParams = DEFAULT_MODEL, tcp_offset: float = TCP_OFFSET
) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned box around the reachable tcp workspace (the paper's torus), metres.

    The torus of :func:`vrcatch_web.kinematics.reachable_torus` with the tool extended to the tcp:
    radius ``R = hypot(forearm + wrist_to_flange + tcp_offset, elbow_offset) + upper_arm`` around
    a circle of radius ``M = shoulder_offset`` at shoulder height.  The box is
    ``|x|, |y| <= M + R`` and ``h - R <= z <= h + R``.
    """
    big_r = (
        math.hypot(model.forearm + model.wrist_to_flange + tcp_offset, model.elbow_offset)
        + model.upper_arm
    )
    radial = model.shoulder_offset + big_r
    low = np.array([-radial, -radial, model.base_height - big_r])
    high = np.array([radial, radial, model.base_height + big_r])
    return low, high


def scenario_velocity_bounds(scenario: Any) -> tuple[np.ndarray, np.ndarray]:
    """The velocity box ``(velocity_min, velocity_max)`` of a :class:`vrcatch_web.world.Scenario`."""
    try:
        low = np.asarray(scenario.velocity_min, dtype=float).reshape(3)
        high = np.asarray(scenario.velocity_max, dtype=float).reshape(3)
    except (AttributeError, ValueError, TypeError) as exc:
        raise LearningDataError(
            f"scenario: need velocity_min and velocity_max as 3-vectors ({exc})"
        ) from exc
    return low, high


_OUTPUT_BOUNDS_CACHE: dict[str, tuple[np.ndarray, np.ndarray]] = {}


def trajectory_output_bounds(
    scenario: Any | None = None,
    *,
    grid: int = OUTPUT_DOMAIN_GRID,
    margin: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The closed domain of the outputs for a scenario: the per-axis box of the points where
    the tcp can be at a catch, metres.

    Flies a fixed grid of ``grid``^3 initial velocities spanning the scenario's velocity box
    (corners and faces included) from its start, samples every trajectory every half physics
    step from the launch to the landing (or ``max_flight_time``), keeps the samples the tcp can
    reach inside the joint limits (:func:`vrcatch_web.kinematics.reachable`) and returns their
    bounding box widened on every side by ``margin`` -- by default the scenario's
    ``detection_radius`` (at a catch the tcp is within that distance of the ball's centre) plus
    :data:`OUTPUT_DOMAIN_SLACK` (sampling allowance) -- and clipped to :func:`workspace_bounds`.
    Computed from the scenario and the arm only (never from demonstrations), deterministic, and
    cached per scenario.  :class:`LearningDataError` if no sampled trajectory is reachable.
    The flights start at ``scenario.start`` only: for throws from a box of starts (the 6-input
    studies) use the torus box (:func:`workspace_bounds`) or a scenario per start.
    """
    from vrcatch_web import kinematics, world

    if scenario is None:
        scenario = _default_scenario()
    if int(grid) != grid or grid < 2:
        raise ValueError(f"grid: integer >= 2, got {grid!r}")
    if margin is None:
        margin = float(scenario.detection_radius) + OUTPUT_DOMAIN_SLACK
    if not (math.isfinite(margin) and margin >= 0):
        raise ValueError(f"margin: a number >= 0, got {margin!r}")
    key = json.dumps([scenario.to_dict(), int(grid), float(margin)], sort_keys=True, default=str)
    cached = _OUTPUT_BOUNDS_CACHE.get(key)
    if cached is None:
        v_low, v_high = scenario_velocity_bounds(scenario)
        axes = [
            np.linspace(lo, hi, int(grid)) if hi > lo else np.array([lo])
            for lo, hi in zip(v_low, v_high, strict=True)
        ]
        velocity = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
        start = np.broadcast_to(np.asarray(scenario.start, float), velocity.shape)
        t_land = world.landing_time(start, velocity, scenario)
        step = 0.5 * scenario.physics_dt
        times = step * np.arange(math.floor(float(np.max(t_land)) / step) + 2)
        arm = scenario.kinematic_model
        low = np.full(3, np.inf)
        high = np.full(3, -np.inf)
        for rows in np.array_split(np.arange(len(velocity)), max(1, len(velocity) // 512)):
            points, _ = world.simulate_flight(start[rows], velocity[rows], times, scenario)
            in_flight = times[None, :] <= t_land[rows, None] + 1e-12
            near = in_flight & kinematics.reachable_torus(
                points, model=arm, tool_length=TCP_OFFSET + 0.02
            )
            candidates = points[near]
            if len(candidates):
                reach = candidates[kinematics.reachable(candidates, model=arm)]
                if len(reach):
                    low = np.minimum(low, reach.min(axis=0))
                    high = np.maximum(high, reach.max(axis=0))
        if not np.all(np.isfinite(low)):
            raise LearningDataError(
                "output domain: no trajectory of the scenario's velocity box enters the reachable "
                "workspace; use output_domain='torus' or fix the scenario"
            )
        w_low, w_high = workspace_bounds(arm)
        cached = (np.maximum(low - margin, w_low), np.minimum(high + margin, w_high))
        _OUTPUT_BOUNDS_CACHE[key] = cached
    return cached[0].copy(), cached[1].copy()


def _vector(value: Any, name: str, size: int | None = None) -> np.ndarray:
    return finite_array(value, name, () if size is None else (size,), ndim=1)


@dataclass(frozen=True)
class Scaling:
    """Affine maps of inputs and outputs onto ``[low, high]`` (default [0.1, 0.9]).

    A domain axis of zero width (a fixed start coordinate) maps to the middle of the range.
    ``output_domain`` names where the output box came from (``"trajectories"``, ``"torus"``,
    ``"custom"``; ``"unrecorded"`` for a model file of format version 1).
    """

    input_low: np.ndarray
    input_high: np.ndarray
    output_low: np.ndarray
    output_high: np.ndarray
    low: float = 0.1
    high: float = 0.9
    output_domain: str = "custom"

    def __post_init__(self) -> None:
        for name in ("input_low", "input_high", "output_low", "output_high"):
            object.__setattr__(self, name, _vector(getattr(self, name), f"scaling.{name}"))
        if self.input_low.shape != self.input_high.shape:
            raise ValueError("scaling: input_low and input_high differ in length")
        if self.output_low.shape != self.output_high.shape:
            raise ValueError("scaling: output_low and output_high differ in length")
        if np.any(self.input_high < self.input_low):
            raise ValueError("scaling: input_high below input_low")
        if np.any(self.output_high <= self.output_low):
            raise ValueError("scaling: output_high must exceed output_low on every axis")
        if not (0.0 <= self.low < self.high <= 1.0):
            raise ValueError(f"scaling: need 0 <= low < high <= 1, got {self.low}, {self.high}")
        if not isinstance(self.output_domain, str) or not self.output_domain:
            raise ValueError(f"scaling: output_domain must be a name, got {self.output_domain!r}")

    @classmethod
    def from_domains(
        cls,
        input_low: Any,
        input_high: Any,
        output_low: Any | None = None,
        output_high: Any | None = None,
        *,
        margin: float = 0.1,
        isotropic_outputs: bool = True,
        output_domain: str | None = None,
    ) -> Scaling:
        """Scaling from closed domains; outputs default to :func:`workspace_bounds` (the torus
        box of the default arm; :func:`domains_for` builds the scenario's tighter domain).

        With ``isotropic_outputs`` the output box is widened to a cube (its largest side, same
        centre), so one scaled unit is the same length on every axis and scaled errors convert
        to metres by one factor.  ``output_domain`` is the name stored with the scaling
        (default ``"torus"`` for the default box, ``"custom"`` for a given one).
        """
        if output_low is None or output_high is None:
            output_low, output_high = workspace_bounds()
            output_domain = output_domain or "torus"
        out_low = _vector(output_low, "output_low")
        out_high = _vector(output_high, "output_high", out_low.shape[0])
        if isotropic_outputs:
            centre = 0.5 * (out_low + out_high)
            half = 0.5 * float(np.max(out_high - out_low))
            out_low, out_high = centre - half, centre + half
        return cls(
            np.asarray(input_low, float),
            np.asarray(input_high, float),
            out_low,
            out_high,
            margin,
            1.0 - margin,
            output_domain or "custom",
        )

    @property
    def n_inputs(self) -> int:
        return int(self.input_low.shape[0])

    @property
    def n_outputs(self) -> int:
        return int(self.output_low.shape[0])

    def _forward(self, x: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        span = hi - lo
        safe = np.where(span > 0, span, 1.0)
        unit = np.where(span > 0, (x - lo) / safe, 0.5)
        return self.low + (self.high - self.low) * unit

    def scale_inputs(self, inputs: np.ndarray) -> np.ndarray:
        """(..., n_inputs) physical inputs -> network inputs."""
        return self._forward(np.asarray(inputs, float), self.input_low, self.input_high)

    def scale_outputs(self, outputs: np.ndarray) -> np.ndarray:
        """(..., 3) tcp positions in metres -> network targets."""
        return self._forward(np.asarray(outputs, float), self.output_low, self.output_high)

    def unscale_outputs(self, scaled: np.ndarray) -> np.ndarray:
        """(..., 3) network outputs -> tcp positions in metres."""
        unit = (np.asarray(scaled, float) - self.low) / (self.high - self.low)
        return self.output_low + unit * (self.output_high - self.output_low)

    @property
    def metres_per_unit(self) -> np.ndarray:
        """(3,) metres per scaled output unit on each axis (all equal when isotropic)."""
        return (self.output_high - self.output_low) / (self.high - self.low)

    def check_inputs_inside(self, inputs: np.ndarray, what: str = "inputs") -> None:
        """Raise :class:`LearningDataError` if a physical input lies outside its domain."""
        _check_inside(inputs, self.input_low, self.input_high, what)

    def check_outputs_inside(self, outputs: np.ndarray, what: str = "outputs") -> None:
        """Raise :class:`LearningDataError` if a tcp position lies outside the output box."""
        _check_inside(
            outputs,
            self.output_low,
            self.output_high,
            f"{what} (output domain {self.output_domain})",
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "input_low": self.input_low.tolist(),
            "input_high": self.input_high.tolist(),
            "output_low": self.output_low.tolist(),
            "output_high": self.output_high.tolist(),
            "low": self.low,
            "high": self.high,
            "output_domain": self.output_domain,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Scaling:
        return cls(
            data["input_low"],
            data["input_high"],
            data["output_low"],
            data["output_high"],
            finite_number(data["low"], "low"),
            finite_number(data["high"], "high"),
            data.get("output_domain", "unrecorded"),
        )


def _check_inside(values: np.ndarray, low: np.ndarray, high: np.ndarray, what: str) -> None:
    tol = 1e-9 * np.maximum(1.0, np.abs(high - low))
    bad = (values < low - tol) | (values > high + tol)
    if np.any(bad):
        row, axis = (int(i) for i in np.argwhere(bad)[0])
        raise LearningDataError(
            f"{what}: {int(bad.any(axis=1).sum())} row(s) outside the domain, first row {row} "
            f"axis {axis}: {values[row, axis]:.6g} not in [{low[axis]:.6g}, {high[axis]:.6g}] "
            "(wrong scenario or workspace bounds?)"
        )


# --------------------------------------------------------------------------- data
@dataclass(frozen=True)
class SourceInfo:
    """Where training pairs came from: a session and the content hash of its throws file."""

    name: str
    throws_sha256: str
    catches: int


@dataclass(frozen=True)
class Split:
    """Indices into a :class:`Dataset`: the learning set, the test sets, an optional validation set.

    Drawn from one permutation of the dataset (``seed``): the test sets are its *last*
    ``n_test_sets * test_size`` entries and the learning set its *first* ``n_learn``, so for one
    seed the 50-trial learning set is the first half of the 100-trial one and the test sets are
    the same, as in the paper's second study.  The validation set (for early stopping) comes from
    the entries in between.

    Built in code or read from a file, the sets are checked alike: integer indices >= 0, no
    index in two sets (a test set that shares catches with the learning set would measure
    recall, not generalisation); :meth:`check_within` checks them against a dataset's size.
    """

    seed: int
    learn: np.ndarray
    tests: tuple[np.ndarray, ...]
    validation: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))

    def __post_init__(self) -> None:
        if isinstance(self.seed, bool) or not isinstance(self.seed, int | np.integer):
            raise LearningDataError(f"split.seed: must be an integer, got {self.seed!r}")
        if not isinstance(self.tests, list | tuple):
            raise LearningDataError("split.tests: must be a list of index lists")
        learn = _index_array(self.learn, "split.learn")
        tests = tuple(_index_array(t, f"split.tests[{i}]") for i, t in enumerate(self.tests))
        validation = _index_array(self.validation, "split.validation")
        everything = np.concatenate([learn, *tests, validation])
        if np.unique(everything).size != everything.size:
            raise LearningDataError("split: the learning, test and validation sets overlap")
        object.__setattr__(self, "seed", int(self.seed))
        object.__setattr__(self, "learn", learn)
        object.__setattr__(self, "tests", tests)
        object.__setattr__(self, "validation", validation)

    def check_within(self, size: int) -> None:
        """Raise :class:`LearningDataError` naming the set if an index is beyond ``size`` pairs."""
        named = [("learn", self.learn), *[(f"tests[{i}]", t) for i, t in enumerate(self.tests)]]
        for name, idx in [*named, ("validation", self.validation)]:
            if idx.size and int(idx.max()) >= size:
                raise LearningDataError(f"split.{name}: index {int(idx.max())} beyond {size} pairs")

    def to_dict(self) -> dict[str, Any]:
        return {
            "seed": self.seed,
            "learn": self.learn.tolist(),
            "tests": [t.tolist() for t in self.tests],
            "validation": self.validation.tolist(),
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Split:
        """The split of :meth:`to_dict`; the checks are those of a split built in code."""
        for key in ("learn", "validation"):
            if not isinstance(data.get(key, []), list):
                raise LearningDataError(f"split.{key}: must be a list of integer indices")
        if not isinstance(data["tests"], list):
            raise LearningDataError("split.tests: must be a list of index lists")
        return cls(data["seed"], data["learn"], tuple(data["tests"]), data.get("validation", []))


def _index_array(value: Any, name: str) -> np.ndarray:
    """``value`` (a list or array) as 1-D int64 indices >= 0; integers only: a float, a bool or
    text is refused, not truncated (:class:`LearningDataError` naming ``name``)."""
    if isinstance(value, np.ndarray):
        integers = value.ndim == 1 and (value.dtype.kind in "iu" or value.size == 0)
    else:
        integers = isinstance(value, list | tuple) and all(
            isinstance(i, int | np.integer) and not isinstance(i, bool) for i in value
        )
    if not integers:
        raise LearningDataError(f"{name}: must be a list of integer indices")
    try:
        array = np.asarray(value, dtype=np.int64).reshape(-1)
    except OverflowError:
        raise LearningDataError(f"{name}: an index too large to be one") from None
    if np.any(array < 0):
        # numpy would wrap -1 round to the last pair
        raise LearningDataError(f"{name}: negative index {int(array.min())}")
    return array


@dataclass(frozen=True)
class Dataset:
    """Training pairs: ``inputs`` (N, D) physical inputs, ``outputs`` (N, 3) tcp in metres."""

    inputs: np.ndarray
    outputs: np.ndarray
    input_names: tuple[str, ...] = VELOCITY_NAMES
    sources: tuple[SourceInfo, ...] = ()
    scenario: Any | None = None  # the sessions' Scenario (domains for the scaling), if known

    def __post_init__(self) -> None:
        inputs, outputs = _validate_pairs(self.inputs, self.outputs)
        if len(self.input_names) != inputs.shape[1]:
            raise LearningDataError(
                f"input_names: {len(self.input_names)} names for {inputs.shape[1]} input columns"
            )
        object.__setattr__(self, "inputs", inputs)
        object.__setattr__(self, "outputs", outputs)

    @classmethod
    def from_arrays(
        cls,
        inputs: Any,
        outputs: Any,
        *,
        input_names: Sequence[str] | None = None,
        sources: Sequence[SourceInfo] = (),
        scenario: Any | None = None,
    ) -> Dataset:
        """Pairs from arrays: velocities (N, 3) (or start + velocity, (N, 6)) and tcp (N, 3);
        ``scenario`` (optional) is the one they were recorded in (domains for the scaling).
        Numbers only: text, booleans and ragged rows are refused (:class:`LearningDataError`)."""
        # checked before the width is read: a ragged or text array has none
        inputs, outputs = _validate_pairs(inputs, outputs)
        if input_names is None:
            input_names = START_NAMES + VELOCITY_NAMES if inputs.shape[1] == 6 else VELOCITY_NAMES
        return cls(inputs, outputs, tuple(input_names), tuple(sources), scenario)

    @classmethod
    def from_sessions(
        cls,
        sessions: Sequence[Any],
        *,
        sessions_dir: Path = Path("sessions"),
        include_start: bool = False,
    ) -> Dataset:
        """Pairs from the caught throws of sessions (names, paths or loaded ``Session`` objects).

        With ``include_start`` the inputs are (start, velocity), the 6-input variant.
        """
        from vrcatch_web import sessions as sessions_module

        if isinstance(sessions, (str, Path)) or not sessions:
            raise LearningDataError("sessions: give a non-empty list of session names")
        inputs, outputs, sources = [], [], []
        scenario, scenario_from = None, ""
        for item in sessions:
            session = (
                item
                if hasattr(item, "throws")
                else sessions_module.load_session(item, sessions_dir=sessions_dir)
            )
            name = Path(session.path).name
            scenario, scenario_from = _same_domain(
                scenario, scenario_from, _session_scenario(session.meta, name), name
            )
            if include_start:
                caught = sessions_module.caught_records(session)  # the operator's only
                velocity = np.array([t.velocity for t in caught], float).reshape(-1, 3)
                start = np.array([t.start for t in caught], float).reshape(-1, 3)
                tcp = np.array([t.catch_tcp for t in caught], float).reshape(-1, 3)
                x = np.hstack([start, velocity])
            else:
                x, tcp = sessions_module.caught_pairs(session)
            inputs.append(np.asarray(x, float).reshape(-1, 6 if include_start else 3))
            outputs.append(np.asarray(tcp, float).reshape(-1, 3))
            sources.append(SourceInfo(name, session.throws_sha256, len(outputs[-1])))
        names = START_NAMES + VELOCITY_NAMES if include_start else VELOCITY_NAMES
        return cls(np.vstack(inputs), np.vstack(outputs), names, tuple(sources), scenario)

    @classmethod
    def from_lerobot(cls, root: Path | str, *, include_start: bool = False) -> Dataset:
        """Pairs from a LeRobotDataset folder written by ``vrcatch-web sessions export``: the
        operator's caught throws, as :meth:`from_sessions` gives them for the sessions
        exported, with the same ``sources`` (session name, ``throws.jsonl`` hash, catches as
        at export) and scenario.  Needs pyarrow (the ``lerobot`` extra)."""
        from vrcatch_web import lerobot

        try:
            pairs = lerobot.read_pairs(root)
        except lerobot.LeRobotFormatError as exc:
            raise LearningDataError(str(exc)) from None
        scenario, scenario_from = None, ""
        for name, meta in pairs.session_meta.items():
            this = _session_scenario(meta, name)
            scenario, scenario_from = _same_domain(scenario, scenario_from, this, name)
        inputs = np.hstack([pairs.starts, pairs.velocities]) if include_start else pairs.velocities
        names = START_NAMES + VELOCITY_NAMES if include_start else VELOCITY_NAMES
        sources = tuple(SourceInfo(*source) for source in pairs.sources)
        return cls(inputs, pairs.tcps, names, sources, scenario)

    def __len__(self) -> int:
        return int(self.inputs.shape[0])

    @property
    def sha256(self) -> str:
        """Content hash of the pairs (float64 bytes of inputs then outputs)."""
        digest = hashlib.sha256(np.ascontiguousarray(self.inputs).tobytes())
        digest.update(np.ascontiguousarray(self.outputs).tobytes())
        return digest.hexdigest()

    def split(
        self,
        n_learn: int = 100,
        *,
        n_test_sets: int = 5,
        test_size: int = 100,
        n_validation: int = 0,
        seed: int = 0,
    ) -> Split:
        """The paper's sets from one seeded permutation (see :class:`Split`)."""
        for name, value, minimum in (
            ("n_learn", n_learn, 1),
            ("n_test_sets", n_test_sets, 0),
            ("test_size", test_size, 1),
            ("n_validation", n_validation, 0),
        ):
            if int(value) != value or value < minimum:
                raise LearningDataError(f"{name}: must be an integer >= {minimum}, got {value!r}")
        n_tests = n_test_sets * test_size
        needed = n_learn + n_tests + n_validation
        if len(self) < needed:
            parts = f"{n_learn} learning + {n_test_sets} test sets of {test_size}"
            if n_validation:
                parts += f" + {n_validation} validation"
            raise NotEnoughCatchesError(len(self), needed, parts)
        order = np.random.default_rng(seed).permutation(len(self))
        tail = order[len(self) - n_tests :]
        tests = tuple(tail[i * test_size : (i + 1) * test_size] for i in range(n_test_sets))
        validation = order[n_learn : n_learn + n_validation]
        return Split(int(seed), order[:n_learn].copy(), tests, validation.copy())


def _validate_pairs(inputs: Any, outputs: Any) -> tuple[np.ndarray, np.ndarray]:
    arrays = []
    for name, value, widths in (("inputs", inputs, (3, 6)), ("outputs", outputs, (3,))):
        try:  # the strict reader: "0.5" or true is refused, not converted
            array = np.array(numeric_array(value, name), dtype=float)  # a copy: frozen data
        except ValueError as exc:
            raise LearningDataError(str(exc)) from None
        if array.ndim != 2 or array.shape[1] not in widths:
            want = " or ".join(f"(N, {w})" for w in widths)
            raise LearningDataError(f"{name}: expected shape {want}, got {array.shape}")
        bad = ~np.isfinite(array).all(axis=1)
        if bad.any():
            rows = np.flatnonzero(bad)
            raise LearningDataError(
                f"{name}: {len(rows)} row(s) with NaN or infinite values (first rows "
                f"{rows[:5].tolist()})"
            )
        arrays.append(array)
    inputs_a, outputs_a = arrays
    if inputs_a.shape[0] != outputs_a.shape[0]:
        raise LearningDataError(
            f"inputs and outputs differ in length: {inputs_a.shape[0]} vs {outputs_a.shape[0]}"
        )
    if inputs_a.shape[0] == 0:
        raise LearningDataError("inputs: no pairs (no caught throws)")
    _, first, counts = np.unique(inputs_a, axis=0, return_index=True, return_counts=True)
    if np.any(counts > 1):
        row = int(first[np.argmax(counts > 1)])
        twins = np.flatnonzero(np.all(inputs_a == inputs_a[row], axis=1)).tolist()
        raise LearningDataError(
            f"inputs: {int(np.sum(counts - 1))} duplicate input vector(s); rows {twins} are "
            f"identical ({inputs_a[row].tolist()}); the paper requires distinct throws"
        )
    return inputs_a, outputs_a


def _session_scenario(meta: Any, name: str) -> Any | None:
    """The ``Scenario`` of session ``name`` from its ``meta.json`` content, if it has one."""
    data = meta.get("scenario") if isinstance(meta, dict) else None
    if not isinstance(data, dict):
        return None
    from vrcatch_web import world

    try:
        return world.Scenario.from_dict(data, source=f"session {name} scenario")
    except ValueError as exc:
        raise LearningDataError(str(exc)) from None


def _same_domain(
    scenario: Any | None, scenario_from: str, this: Any | None, name: str
) -> tuple[Any | None, str]:
    """The data set's scenario after adding source ``name`` (recorded in ``this``): the first
    known one; a source recorded in another scenario is refused.  Every field but
    :data:`~vrcatch_web.world.CATCH_NEUTRAL_FIELDS` counts: the velocity box, the start and
    the arm set the data's domains, and the flight (gravity, drag, the physics) and the grasp
    sphere set where a throw is caught, so one velocity would map to two catch points."""
    if scenario is None:
        return this, name
    differ = [] if this is None else this.differences(scenario, catch_only=True)
    if differ:
        raise LearningDataError(
            f"sessions {scenario_from!r} and {name!r} were recorded with different "
            f"scenarios (they differ in {', '.join(differ)}); train them separately"
        )
    return scenario, scenario_from


def scenario_of_sessions(sessions: Sequence[Any]) -> Any | None:
    """The ``Scenario`` loaded ``sessions`` were recorded with (the first that says; None when
    none does); :class:`LearningDataError` when two differ in any field (their
    catches cannot train one network), the rule of :meth:`Dataset.from_sessions`."""
    scenario, scenario_from = None, ""
    for session in sessions:
        name = Path(session.path).name
        this = _session_scenario(session.meta, name)
        scenario, scenario_from = _same_domain(scenario, scenario_from, this, name)
    return scenario


def synthetic_catches(
    n: int,
    rng: np.random.Generator,
    velocity_low: Any = (-5.0, -0.8, 1.0),
    velocity_high: Any = (-3.5, 0.8, 3.0),
    start: Any = (2.5, 0.0, 1.0),
    catch_radius: float = 0.7,
    gravity: float = 9.81,
) -> tuple[np.ndarray, np.ndarray]:
    """A smooth stand-in for demonstrations: velocities (n, 3) and catch points (n, 3).

    The ball flies from ``start``; the "catch" is where its horizontal distance to the robot's
    base axis first equals ``catch_radius``.  For tests, benchmarks and demos (not the paper's
    data: real catches come from sessions).
    """
    low = _vector(velocity_low, "velocity_low", 3)
    high = _vector(velocity_high, "velocity_high", 3)
    p0 = _vector(start, "start", 3)
    v = rng.uniform(low, high, size=(n, 3))
    # |p0_xy + v_xy t| = r  ->  a t^2 + b t + c = 0, smaller root
    a = np.sum(v[:, :2] ** 2, axis=1)
    b = 2.0 * (v[:, :2] @ p0[:2])
    c = float(p0[:2] @ p0[:2]) - catch_radius**2
    disc = b * b - 4 * a * c
    if np.any(disc < 0):
        raise ValueError("synthetic_catches: some trajectories never reach the catch radius")
    t = (-b - np.sqrt(disc)) / (2 * a)
    tcp = p0 + v * t[:, None]
    tcp[:, 2] -= 0.5 * gravity * t**2
    return v, tcp


def paper_errors(wanted: np.ndarray, obtained: np.ndarray) -> tuple[float, float]:
    """The paper's ``(E, EQM)`` of one set: ``1/2 sum |s - y|^2`` and ``sqrt(mean |s - y|^2)``."""
    squared = np.sum((np.asarray(wanted) - np.asarray(obtained)) ** 2, axis=-1)
    return 0.5 * float(np.sum(squared)), float(np.sqrt(np.mean(squared)))


# --------------------------------------------------------------------------- the network
class Network:
    """Inputs -> sigmoid hidden layer -> sigmoid outputs (float64; the paper's 3-8-3 by default).

    The weights live in numpy in the packed layout ``A = [W1 | b1]``, ``B = [W2 | b2]`` that the
    compiled training loops update; faithful training and prediction need no torch.  The fast
    mode trains a torch copy (:meth:`to_torch`) and loads it back (:meth:`load_torch`), so torch is
    imported only by the processes that use it (it takes seconds to import).
    """

    def __init__(self, n_inputs: int = 3, n_hidden: int = 8, n_outputs: int = 3) -> None:
        for name, value in (
            ("n_inputs", n_inputs),
            ("n_hidden", n_hidden),
            ("n_outputs", n_outputs),
        ):
            if int(value) != value or value < 1:
                raise ValueError(f"{name}: must be a positive integer, got {value!r}")
        self._a = np.zeros((int(n_hidden), int(n_inputs) + 1))
        self._b = np.zeros((int(n_outputs), int(n_hidden) + 1))

    @property
    def sizes(self) -> tuple[int, int, int]:
        return self._a.shape[1] - 1, self._a.shape[0], self._b.shape[0]

    def init_parameters(self, rng: np.random.Generator) -> None:
        """Uniform in +-1/sqrt(fan_in) (torch's default bound), drawn from ``rng``."""
        n_in, n_hidden, n_out = self.sizes
        a = rng.uniform(-1.0, 1.0, (n_hidden, n_in + 1)) / math.sqrt(n_in)
        b = rng.uniform(-1.0, 1.0, (n_out, n_hidden + 1)) / math.sqrt(n_hidden)
        self.set_packed(a, b)

    def packed(self) -> tuple[np.ndarray, np.ndarray]:
        """Weights as ``A = [W1 | b1]`` (hidden, in + 1) and ``B = [W2 | b2]`` (out, hidden + 1)."""
        return self._a.copy(), self._b.copy()

    def set_packed(self, a: np.ndarray, b: np.ndarray) -> None:
        """Load weights from the packed layout of :meth:`packed`."""
        n_in, n_hidden, n_out = self.sizes
        if a.shape != (n_hidden, n_in + 1) or b.shape != (n_out, n_hidden + 1):
            raise ValueError(
                f"weights: expected A {(n_hidden, n_in + 1)} and B {(n_out, n_hidden + 1)}, "
                f"got {a.shape} and {b.shape}"
            )
        self._a = np.array(a, dtype=np.float64)
        self._b = np.array(b, dtype=np.float64)

    def predict_scaled(self, x: np.ndarray) -> np.ndarray:
        """Batched numpy forward pass on scaled inputs."""
        return _forward_packed(self._a, self._b, np.asarray(x, np.float64))

    def to_torch(self) -> Any:
        """A ``torch.nn.Module`` with these weights (two float64 ``Linear`` layers, ``hidden`` and
        ``output``, and sigmoids); :meth:`load_torch` reads it back."""
        import torch

        module = _torch_network_class()(*self.sizes)
        with torch.no_grad():
            module.hidden.weight.copy_(torch.from_numpy(np.ascontiguousarray(self._a[:, :-1])))
            module.hidden.bias.copy_(torch.from_numpy(np.ascontiguousarray(self._a[:, -1])))
            module.output.weight.copy_(torch.from_numpy(np.ascontiguousarray(self._b[:, :-1])))
            module.output.bias.copy_(torch.from_numpy(np.ascontiguousarray(self._b[:, -1])))
        return module

    def load_torch(self, module: Any) -> None:
        """Take the weights of a module made by :meth:`to_torch` (after training it)."""
        import torch

        with torch.no_grad():
            a = torch.cat([module.hidden.weight, module.hidden.bias[:, None]], 1)
            b = torch.cat([module.output.weight, module.output.bias[:, None]], 1)
        self.set_packed(a.numpy().copy(), b.numpy().copy())


@functools.cache
def _torch_network_class() -> type:
    """The torch twin of :class:`Network`, defined on first use so that importing this module
    does not import torch."""
    import torch

    class TorchNetwork(torch.nn.Module):
        def __init__(self, n_inputs: int, n_hidden: int, n_outputs: int) -> None:
            super().__init__()
            self.hidden = torch.nn.Linear(n_inputs, n_hidden, dtype=torch.float64)
            self.output = torch.nn.Linear(n_hidden, n_outputs, dtype=torch.float64)

        def forward(self, x: torch.Tensor) -> torch.Tensor:
            return torch.sigmoid(self.output(torch.sigmoid(self.hidden(x))))

    return TorchNetwork


def _torch_version() -> str | None:
    """torch's installed version, without importing it (for the provenance)."""
    try:
        return importlib.metadata.version("torch")
    except importlib.metadata.PackageNotFoundError:
        return None


def _forward_packed(a: np.ndarray, b: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Batched numpy forward pass with packed weights (used while training)."""
    h = 1.0 / (1.0 + np.exp(-(x @ a[:, :-1].T + a[:, -1])))
    return 1.0 / (1.0 + np.exp(-(h @ b[:, :-1].T + b[:, -1])))


def _sgd_presentations(
    a: np.ndarray, b: np.ndarray, xb: np.ndarray, s: np.ndarray, lr: float
) -> None:
    """Per-pattern back-propagation: one gradient step on ``1/2 |s_k - y_k|^2`` per row, in order.

    ``xb`` is (n, in + 1) scaled inputs with a trailing column of ones, ``s`` (n, out) targets;
    ``a`` and ``b`` (packed weights) are updated in place.  Hand-written numpy on small arrays:
    a torch call per tiny tensor op costs several microseconds, which would make the paper's
    86,000 presentations take tens of seconds (see docs/learning.md); the gradient is checked
    against torch autograd and finite differences in the tests.
    """
    hb = np.ones(a.shape[0] + 1)
    h = hb[:-1]
    bw = b[:, :-1]
    exp, dot, outer, divide = np.exp, np.dot, np.outer, np.divide
    for k in range(xb.shape[0]):
        x = xb[k]
        z = dot(a, x)
        exp(-z, out=z)
        z += 1.0
        divide(1.0, z, out=h)
        y = dot(b, hb)
        exp(-y, out=y)
        y += 1.0
        y = 1.0 / y
        d2 = (y - s[k]) * y * (1.0 - y)
        d1 = dot(d2, bw) * h * (1.0 - h)
        d2 *= lr
        d1 *= lr
        b -= outer(d2, hb)
        a -= outer(d1, x)


# --------------------------------------------------------------------------- training
@dataclass(frozen=True)
class TrainSettings:
    """How to train.  ``max_iterations`` is NI: in faithful mode counted in ``ni_unit`` (default
    :data:`PAPER_NI`; :func:`paper_iterations` gives the paper's for a number of trials), in
    fast mode full-batch gradient evaluations (default :data:`FAST_MAX_EVALUATIONS`), tested
    between optimiser steps: with L-BFGS the NI recorded (the evaluations made) can end up to
    :data:`FAST_NI_OVERSHOOT` beyond it.

    ``ni_unit`` (faithful mode; one of :data:`NI_UNITS`, default :data:`DEFAULT_NI_UNIT`; fast
    mode ignores it): ``"presentation"`` one per-pattern update, ``"epoch"`` one pass of
    per-pattern updates over the learning set, ``"batch"`` one full-batch gradient step on
    ``E = 1/2 sum |s - y|^2`` at ``learning_rate``.  Model files written before it existed load
    as ``"presentation"``, the reading they were trained with.

    ``target_error`` stops on E <= target (tested after every epoch, or before every batch
    step); ``fast_target_eqma`` stops fast mode once EQMA <= target; ``early_stop_patience``
    (epochs in the presentation and epoch units, steps in the batch unit and in fast mode) stops
    when the validation error has not improved for that long, tested at every check (see
    :data:`CHECK_INTERVAL`), and restores the best weights (needs a validation set)."""

    mode: Literal["faithful", "fast"] = "faithful"
    learning_rate: float = PAPER_LEARNING_RATE
    hidden: int = 8
    max_iterations: int | None = None
    target_error: float | None = None
    order: Literal["shuffled", "cyclic"] = "shuffled"
    early_stop_patience: int | None = None
    fast_optimizer: Literal["lbfgs", "adam"] = "lbfgs"
    fast_learning_rate: float = 0.02
    fast_target_eqma: float | None = None
    seed: int = 0
    ni_unit: Literal["presentation", "epoch", "batch"] = DEFAULT_NI_UNIT

    def __post_init__(self) -> None:
        if self.mode not in ("faithful", "fast"):
            raise ValueError(f"mode: 'faithful' or 'fast', got {self.mode!r}")
        if self.ni_unit not in NI_UNITS:
            raise ValueError(
                f"ni_unit: one of {', '.join(repr(u) for u in NI_UNITS)}, got {self.ni_unit!r}"
            )
        if self.order not in ("shuffled", "cyclic"):
            raise ValueError(f"order: 'shuffled' or 'cyclic', got {self.order!r}")
        if self.fast_optimizer not in ("lbfgs", "adam"):
            raise ValueError(f"fast_optimizer: 'lbfgs' or 'adam', got {self.fast_optimizer!r}")
        for name in ("learning_rate", "fast_learning_rate"):
            value = getattr(self, name)
            if not (
                isinstance(value, (int, float))
                and not isinstance(value, bool)
                and math.isfinite(value)
                and value > 0
            ):
                raise ValueError(f"{name}: must be a positive number, got {value!r}")
        if self.max_iterations is None:
            default = PAPER_NI if self.mode == "faithful" else FAST_MAX_EVALUATIONS
            object.__setattr__(self, "max_iterations", default)
        for name in ("max_iterations", "hidden", "early_stop_patience"):
            value = getattr(self, name)
            if value is None and name == "early_stop_patience":
                continue
            # a whole float (1e5 from a study's parameters) is a count; True, 2.5 or inf is not
            try:
                count = whole_number(value, name, minimum=1, whole_floats=True)
            except ValueError:
                raise ValueError(f"{name}: positive integer, got {value!r}") from None
            # kept as an int: the model file holds it as a JSON integer
            object.__setattr__(self, name, count)
        if (
            isinstance(self.seed, bool)
            or not isinstance(self.seed, int | np.integer)
            or self.seed < 0
        ):
            raise ValueError(f"seed: an integer >= 0, got {self.seed!r}")
        object.__setattr__(self, "seed", int(self.seed))
        for name in ("target_error", "fast_target_eqma"):
            value = getattr(self, name)
            if value is not None and not (
                isinstance(value, (int, float))
                and not isinstance(value, bool)
                and math.isfinite(value)
                and value >= 0
            ):
                raise ValueError(f"{name}: a finite number >= 0 or None, got {value!r}")

    @property
    def ni_description(self) -> str:
        """What NI counts: ``"batch steps (faithful)"``, ``"evaluations (fast)"``, ..."""
        if self.mode == "fast":
            return "evaluations (fast)"
        return f"{_NI_UNIT_WORDS[self.ni_unit]} (faithful)"

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> TrainSettings:
        """Settings from a model file's ``training``: counts must be whole numbers (``1000.0``,
        which files written before 18 Dec 2026 may hold, is read as 1000; ``2.5``, ``true``,
        ``"0.2"`` are refused, not converted) and rates JSON numbers."""
        known = {f for f in cls.__dataclass_fields__}
        unknown = set(data) - known
        if unknown:
            raise ValueError(f"unknown setting(s) {sorted(unknown)}")
        for key in ("hidden", "max_iterations", "early_stop_patience", "seed"):
            if key in data and not (data[key] is None and key in _OPTIONAL_SETTINGS):
                data = {**data, key: whole_number(data[key], key, whole_floats=True)}
        for key in ("learning_rate", "fast_learning_rate", "target_error", "fast_target_eqma"):
            if key in data and not (data[key] is None and key in _OPTIONAL_SETTINGS):
                finite_number(data[key], key)
        # files written before ni_unit existed were trained with per-pattern presentations
        return cls(**{"ni_unit": "presentation", **data})


#: the settings a model file may hold as null (their default, or "none")
_OPTIONAL_SETTINGS = ("max_iterations", "early_stop_patience", "target_error", "fast_target_eqma")


@dataclass(frozen=True)
class TrainProgress:
    """One progress report: NI so far, its maximum, E and EQMA on the learning set (scaled)."""

    iterations: int
    max_iterations: int
    error: float
    eqma: float
    elapsed: float

    @property
    def fraction(self) -> float:
        return min(1.0, self.iterations / self.max_iterations)


@dataclass(frozen=True)
class Metrics:
    """The paper's errors after training (scaled outputs) and the same in metres."""

    error: float  # E on the learning set
    iterations: int  # NI
    eqma: float
    eqmt: tuple[float, ...]
    eqma_m: float
    eqmt_m: tuple[float, ...]
    eqm_validation: float | None
    epochs: int
    seconds: float
    stop_reason: str
    history_ni: tuple[int, ...] = ()
    history_e: tuple[float, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        data = asdict(self)
        data["eqmt"] = list(self.eqmt)
        data["eqmt_m"] = list(self.eqmt_m)
        data["history_ni"] = list(self.history_ni)
        data["history_e"] = list(self.history_e)
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Metrics:
        known = {f for f in cls.__dataclass_fields__}
        unknown = set(data) - known
        if unknown:
            raise ValueError(f"unknown field(s) {sorted(unknown)}")
        data = dict(data)
        # errors and times are never negative: a file that says so is corrupt
        for key in ("error", "eqma", "eqma_m", "seconds"):
            data[key] = finite_number(data.get(key), key, minimum=0)
        for key in ("iterations", "epochs"):
            data[key] = whole_number(data.get(key), key, minimum=0)
        if data.get("eqm_validation") is not None:
            data["eqm_validation"] = finite_number(
                data["eqm_validation"], "eqm_validation", minimum=0
            )
        if not isinstance(data.get("stop_reason"), str):
            raise ValueError(f"stop_reason: text, got {data.get('stop_reason')!r}")
        for key in ("eqmt", "eqmt_m", "history_e", "history_ni"):
            if not isinstance(data.get(key, []), list | tuple):
                raise ValueError(f"{key}: a list, got {data.get(key)!r}")
        for key in ("eqmt", "eqmt_m", "history_e"):
            data[key] = tuple(
                finite_number(v, f"{key}[{i}]", minimum=0) for i, v in enumerate(data.get(key, ()))
            )
        data["history_ni"] = tuple(
            whole_number(v, f"history_ni[{i}]", minimum=0)
            for i, v in enumerate(data.get("history_ni", ()))
        )
        if len(data["eqmt"]) != len(data["eqmt_m"]):
            raise ValueError(
                f"eqmt has {len(data['eqmt'])} test sets and eqmt_m {len(data['eqmt_m'])}"
            )
        if len(data["history_e"]) != len(data["history_ni"]):
            raise ValueError("history_e and history_ni differ in length")
        return cls(**data)

    def table_rows(self) -> list[tuple[str, str, str]]:
        """Rows (set, EQM scaled, EQM metres) in the paper's terms (Table 2 layout)."""
        rows = [("learn.", f"EQMA {self.eqma:.3f}", f"{self.eqma_m:.3f}")]
        for i, (scaled, metres) in enumerate(zip(self.eqmt, self.eqmt_m, strict=True), 1):
            rows.append((f"test{i}", f"{scaled:.3f}", f"{metres:.3f}"))
        return rows


def _downsample(ni: list[int], e: list[float], limit: int = 1000) -> tuple[tuple, tuple]:
    if len(ni) <= limit:
        return tuple(ni), tuple(e)
    keep = np.unique(np.linspace(0, len(ni) - 1, limit).round().astype(int))
    return tuple(ni[i] for i in keep), tuple(e[i] for i in keep)


def train(
    dataset: Dataset,
    split: Split,
    scaling: Scaling,
    settings: TrainSettings = TrainSettings(),
    *,
    progress: Callable[[TrainProgress], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    provenance: dict[str, Any] | None = None,
) -> TrainedModel:
    """Train a network on ``split.learn`` and measure E, NI, EQMA and EQMT per test set.

    ``progress`` is called at every check (faithful: every epoch in the presentation unit,
    every :data:`CHECK_INTERVAL` epochs or steps in the others) or optimiser step (fast);
    ``should_stop`` (e.g. ``threading.Event().is_set``) is polled as often and ends training
    early with the weights reached so far.  Data outside the scaling's domains is refused.
    """
    if scaling.n_inputs != dataset.inputs.shape[1] or scaling.n_outputs != 3:
        raise LearningDataError(
            f"scaling is for {scaling.n_inputs} inputs, the dataset has {dataset.inputs.shape[1]}"
        )
    split.check_within(len(dataset))
    scaling.check_inputs_inside(dataset.inputs, "inputs")
    scaling.check_outputs_inside(dataset.outputs, "outputs (tcp)")
    if settings.early_stop_patience is not None and split.validation.size == 0:
        raise LearningDataError("early_stop_patience needs a validation set (split n_validation)")

    x_all = scaling.scale_inputs(dataset.inputs)
    s_all = scaling.scale_outputs(dataset.outputs)
    x, s = x_all[split.learn], s_all[split.learn]
    x_val, s_val = x_all[split.validation], s_all[split.validation]

    network = Network(dataset.inputs.shape[1], settings.hidden, 3)
    rng = np.random.default_rng(settings.seed)
    network.init_parameters(rng)
    start = time.perf_counter()
    if settings.mode == "faithful":
        ni, epochs, reason, hist_ni, hist_e = _train_faithful(
            network, x, s, x_val, s_val, settings, rng, progress, should_stop, start
        )
    else:
        ni, epochs, reason, hist_ni, hist_e = _train_fast(
            network, x, s, x_val, s_val, settings, progress, should_stop, start
        )
    seconds = time.perf_counter() - start

    def errors(idx: np.ndarray) -> tuple[float, float, float]:
        y = network.predict_scaled(x_all[idx])
        e, eqm = paper_errors(s_all[idx], y)
        _, eqm_m = paper_errors(dataset.outputs[idx], scaling.unscale_outputs(y))
        return e, eqm, eqm_m

    e_learn, eqma, eqma_m = errors(split.learn)
    tests = [errors(t) for t in split.tests]
    eqm_val = errors(split.validation)[1] if split.validation.size else None
    hist_ni, hist_e = _downsample(hist_ni, hist_e)
    metrics = Metrics(
        error=e_learn,
        iterations=ni,
        eqma=eqma,
        eqmt=tuple(t[1] for t in tests),
        eqma_m=eqma_m,
        eqmt_m=tuple(t[2] for t in tests),
        eqm_validation=eqm_val,
        epochs=epochs,
        seconds=seconds,
        stop_reason=reason,
        history_ni=hist_ni,
        history_e=hist_e,
    )
    prov = {
        "sessions": [asdict(src) for src in dataset.sources],
        "dataset_size": len(dataset),
        "dataset_sha256": dataset.sha256,
        "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "software": {
            "vrcatch_web": __version__,
            "torch": _torch_version(),
            "numpy": np.__version__,
        },
    }
    prov.update(provenance or {})
    return TrainedModel(network, scaling, settings, split, metrics, prov, dataset.input_names)


def _epoch_orders(rng: np.random.Generator, n: int, epochs: int, order: str) -> np.ndarray:
    """The presentation order of ``epochs`` epochs of ``n`` patterns, flat (epochs * n,) int64:
    a fresh permutation per epoch from ``rng`` (``"shuffled"``) or ``0..n-1`` (``"cyclic"``).
    ``rng.permuted`` on the stacked rows draws exactly what ``epochs`` calls of
    ``rng.permutation(n)`` would (tested), so every NI unit sees the same order stream."""
    rows = np.tile(np.arange(n, dtype=np.int64), (epochs, 1))
    if order == "shuffled":
        rows = rng.permuted(rows, axis=1)
    return np.ascontiguousarray(rows.reshape(-1), dtype=np.int64)


def _train_faithful(
    network: Network,
    x: np.ndarray,
    s: np.ndarray,
    x_val: np.ndarray,
    s_val: np.ndarray,
    settings: TrainSettings,
    rng: np.random.Generator,
    progress: Callable[[TrainProgress], None] | None,
    should_stop: Callable[[], bool] | None,
    start: float,
) -> tuple[int, int, str, list[int], list[float]]:
    """Back-propagation at the learning rate, NI counted in ``settings.ni_unit``.

    The compiled kernels (:mod:`vrcatch_web.learning_kernels`) run between checks: every epoch
    for ``presentation``, every :data:`CHECK_INTERVAL` epochs or steps for ``epoch`` and
    ``batch``.  A check records E, reports progress, tests divergence, early stopping and the
    stop request; the target E is tested inside the kernels (after every epoch, before every
    batch step), so it stops where it is reached.
    """
    from vrcatch_web import learning_kernels as kernels

    a, b = network.packed()
    xb = np.ascontiguousarray(np.hstack([x, np.ones((x.shape[0], 1))]))
    s = np.ascontiguousarray(s)
    n = x.shape[0]
    unit = settings.ni_unit
    lr = float(settings.learning_rate)
    target = -math.inf if settings.target_error is None else float(settings.target_error)
    per_check = n if unit == "presentation" else CHECK_INTERVAL
    ni = epochs = 0
    reason = "max_iterations"
    hist_ni, hist_e = [], []
    best_val, best_weights, since_best = math.inf, (a.copy(), b.copy()), 0
    while ni < settings.max_iterations:
        want = min(per_check, settings.max_iterations - ni)
        if unit == "presentation":
            # one epoch (the last one cut at NI); the target is tested below, per epoch
            order = _epoch_orders(rng, n, 1, settings.order)[:want]
            done = kernels.sgd_presentations(a, b, xb, s, order, lr, n, -math.inf)
            reached = False
            units = 1
        elif unit == "epoch":
            order = _epoch_orders(rng, n, want, settings.order)
            done = kernels.sgd_presentations(a, b, xb, s, order, lr, n, target) // n
            reached = done < want
            units = done
        else:
            done = kernels.batch_steps(a, b, xb, s, want, lr, target)
            reached = done < want
            units = done
        ni += done
        epochs += units
        e, eqma = paper_errors(s, _forward_packed(a, b, x))
        if not math.isfinite(e):
            reason = "diverged"
            break
        hist_ni.append(ni)
        hist_e.append(e)
        if progress is not None:
            progress(
                TrainProgress(ni, settings.max_iterations, e, eqma, time.perf_counter() - start)
            )
        if reached or (settings.target_error is not None and e <= settings.target_error):
            reason = "target_error"
            break
        if settings.early_stop_patience is not None:
            val = paper_errors(s_val, _forward_packed(a, b, x_val))[1]
            if val < best_val:
                best_val, best_weights, since_best = val, (a.copy(), b.copy()), 0
            else:
                since_best += units
                if since_best >= settings.early_stop_patience:
                    a, b = best_weights
                    reason = "early_stop"
                    break
        if should_stop is not None and should_stop():
            reason = "stopped"
            break
    network.set_packed(a, b)
    return ni, epochs, reason, hist_ni, hist_e


def _train_fast(
    network: Network,
    x: np.ndarray,
    s: np.ndarray,
    x_val: np.ndarray,
    s_val: np.ndarray,
    settings: TrainSettings,
    progress: Callable[[TrainProgress], None] | None,
    should_stop: Callable[[], bool] | None,
    start: float,
) -> tuple[int, int, str, list[int], list[float]]:
    """Full-batch L-BFGS or Adam on E, on the torch twin of ``network`` (weights loaded back)."""
    import torch

    module = network.to_torch()  # trained in torch, the weights loaded back at the end
    try:
        xt, st = torch.from_numpy(x), torch.from_numpy(s)
        xv, sv = torch.from_numpy(x_val), torch.from_numpy(s_val)
        n = x.shape[0]
        params = list(module.parameters())
        if settings.fast_optimizer == "lbfgs":
            optimizer: torch.optim.Optimizer = torch.optim.LBFGS(
                params,
                lr=1.0,
                max_iter=_LBFGS_ITERATIONS,
                max_eval=_LBFGS_MAX_EVAL,
                history_size=20,
                line_search_fn="strong_wolfe",
                tolerance_grad=1e-12,
                tolerance_change=1e-16,
            )
        else:
            optimizer = torch.optim.Adam(params, lr=settings.fast_learning_rate)
        evaluations = 0

        def closure() -> torch.Tensor:
            nonlocal evaluations
            evaluations += 1
            optimizer.zero_grad()
            loss = 0.5 * torch.sum((module(xt) - st) ** 2)
            loss.backward()
            return loss

        steps = 0
        reason = "max_iterations"
        hist_ni, hist_e = [], []
        best_val, best_state, since_best = math.inf, None, 0
        stall = 0
        last_e = math.inf
        while evaluations < settings.max_iterations:
            optimizer.step(closure)
            steps += 1
            with torch.no_grad():
                e = 0.5 * float(torch.sum((module(xt) - st) ** 2))
            eqma = math.sqrt(2.0 * e / n)
            if not math.isfinite(e):
                reason = "diverged"
                break
            hist_ni.append(evaluations)
            hist_e.append(e)
            if progress is not None:
                progress(
                    TrainProgress(
                        min(evaluations, settings.max_iterations),
                        settings.max_iterations,
                        e,
                        eqma,
                        time.perf_counter() - start,
                    )
                )
            if settings.fast_target_eqma is not None and eqma <= settings.fast_target_eqma:
                reason = "target_eqma"
                break
            if settings.target_error is not None and e <= settings.target_error:
                reason = "target_error"
                break
            stall = stall + 1 if e >= last_e * (1 - 1e-12) else 0
            last_e = min(last_e, e)
            if settings.fast_optimizer == "lbfgs" and stall >= 10:
                reason = "converged"
                break
            if settings.early_stop_patience is not None:
                with torch.no_grad():
                    val = math.sqrt(float(torch.mean(torch.sum((module(xv) - sv) ** 2, 1))))
                if val < best_val:
                    best_val, since_best = val, 0
                    best_state = {k: v.clone() for k, v in module.state_dict().items()}
                else:
                    since_best += 1
                    if since_best >= settings.early_stop_patience:
                        module.load_state_dict(best_state)
                        reason = "early_stop"
                        break
            if should_stop is not None and should_stop():
                reason = "stopped"
                break
        return evaluations, steps, reason, hist_ni, hist_e
    finally:
        network.load_torch(module)


# --------------------------------------------------------------------------- the trained model
@dataclass
class TrainedModel:
    """A trained network with everything needed to use, compare and reproduce it."""

    network: Network
    scaling: Scaling
    settings: TrainSettings
    split: Split
    metrics: Metrics
    provenance: dict[str, Any]
    input_names: tuple[str, ...] = VELOCITY_NAMES

    @property
    def n_inputs(self) -> int:
        return self.network.sizes[0]

    def predict(self, inputs: Any) -> np.ndarray:
        """tcp positions (N, 3) in metres for inputs (N, n_inputs): velocities, or start +
        velocity for a 6-input model.  A single (n_inputs,) vector gives a (3,) result."""
        what = f"inputs ({', '.join(self.input_names)})"
        array = finite_array(inputs, what, (self.n_inputs,), ndim=(1, 2))
        single = array.ndim == 1
        batch = array[None, :] if single else array
        tcp = self.scaling.unscale_outputs(
            self.network.predict_scaled(self.scaling.scale_inputs(batch))
        )
        return tcp[0] if single else tcp

    def to_dict(self) -> dict[str, Any]:
        n_in, n_hidden, n_out = self.network.sizes
        a, b = self.network.packed()
        return {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "architecture": {
                "inputs": n_in,
                "hidden": n_hidden,
                "outputs": n_out,
                "activation": "sigmoid",
                "input_names": list(self.input_names),
                "output_names": list(OUTPUT_NAMES),
            },
            "weights": {
                "hidden.weight": a[:, :-1].tolist(),
                "hidden.bias": a[:, -1].tolist(),
                "output.weight": b[:, :-1].tolist(),
                "output.bias": b[:, -1].tolist(),
            },
            "scaling": self.scaling.to_dict(),
            "training": self.settings.to_dict(),
            "split": self.split.to_dict(),
            "metrics": self.metrics.to_dict(),
            "provenance": self.provenance,
        }

    def save(self, path: Path | str) -> Path:
        """Write the model as JSON, atomically (:func:`vrcatch_web.files.atomic_open`: a
        temporary file beside it, fsynced, renamed into place); the folder is created."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        return files.write_json_atomic(path, self.to_dict(), indent=1)

    @classmethod
    def from_dict(cls, data: Any, source: str = "model") -> TrainedModel:
        """Rebuild a model from :meth:`to_dict` output; :class:`ModelFileError` names the field."""

        def fail(what: str) -> ModelFileError:
            return ModelFileError(f"{source}: {what}")

        if not isinstance(data, dict):
            raise fail("top level is not a JSON object")
        if data.get("format") != FORMAT:
            raise fail(f"'format' is {data.get('format')!r}, expected {FORMAT!r}")
        version = data.get("format_version")
        # 2.0 == 2 in Python, but a file saying 2.0 was not written by this software
        if (
            isinstance(version, bool)
            or not isinstance(version, int)
            or version not in READABLE_FORMAT_VERSIONS
        ):
            newer = isinstance(version, int) and not isinstance(version, bool)
            newer = newer and version > FORMAT_VERSION
            raise fail(
                f"'format_version' is {version!r}, this software reads "
                f"{' and '.join(map(str, READABLE_FORMAT_VERSIONS))}"
                + (" (written by a newer vrcatch_web?)" if newer else "")
            )
        for key in (
            "architecture",
            "weights",
            "scaling",
            "training",
            "split",
            "metrics",
            "provenance",
        ):
            if not isinstance(data.get(key), dict):
                raise fail(f"missing or non-object field '{key}'")
        if version >= 2 and not isinstance(data["scaling"].get("output_domain"), str):
            raise fail("'scaling.output_domain' is missing (format_version 2 records it)")
        arch = data["architecture"]
        sizes = []
        for key in ("inputs", "hidden", "outputs"):
            value = arch.get(key)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise fail(f"'architecture.{key}' must be a positive integer, got {value!r}")
            sizes.append(value)
        n_in, n_hidden, n_out = sizes
        if arch.get("activation") != "sigmoid":
            raise fail(
                f"'architecture.activation' is {arch.get('activation')!r}, expected 'sigmoid'"
            )
        if n_out != 3 or n_in not in (3, 6):
            raise fail(f"'architecture' {n_in}-{n_hidden}-{n_out}: need 3 or 6 inputs, 3 outputs")
        names = arch.get("input_names")
        if not (
            isinstance(names, list)
            and len(names) == n_in
            and all(isinstance(v, str) for v in names)
        ):
            raise fail(f"'architecture.input_names' must list {n_in} names")

        weights = data["weights"]
        expected = {
            "hidden.weight": (n_hidden, n_in),
            "hidden.bias": (n_hidden,),
            "output.weight": (n_out, n_hidden),
            "output.bias": (n_out,),
        }
        arrays = {
            key: read_file_array(
                weights.get(key),
                f"weights.{key}",
                shape,
                fail,
                f" (architecture {n_in}-{n_hidden}-{n_out})",
            )
            for key, shape in expected.items()
        }
        try:
            scaling = Scaling.from_dict(data["scaling"])
        except (KeyError, ValueError, TypeError) as exc:
            raise fail(f"'scaling' is invalid ({exc})") from None
        if scaling.n_inputs != n_in or scaling.n_outputs != n_out:
            raise fail(
                f"'scaling' is for {scaling.n_inputs} inputs and {scaling.n_outputs} outputs, "
                f"the network has {n_in} and {n_out}"
            )
        try:
            settings = TrainSettings.from_dict(data["training"])
        except (ValueError, TypeError, OverflowError) as exc:  # int(inf) overflows
            raise fail(f"'training' is invalid ({exc})") from None
        if settings.hidden != n_hidden:
            raise fail(f"'training.hidden' is {settings.hidden}, the network has {n_hidden}")
        try:
            split = Split.from_dict(data["split"])
        except (KeyError, ValueError, TypeError, OverflowError) as exc:
            raise fail(f"'split' is invalid ({exc})") from None
        try:
            metrics = Metrics.from_dict(data["metrics"])
        except (KeyError, ValueError, TypeError, OverflowError) as exc:
            raise fail(f"'metrics' is invalid ({exc})") from None
        if len(metrics.eqmt) != len(split.tests):
            raise fail(
                f"'metrics.eqmt' has {len(metrics.eqmt)} test sets, 'split.tests' "
                f"{len(split.tests)}"
            )

        network = Network(n_in, n_hidden, n_out)
        network.set_packed(
            np.hstack([arrays["hidden.weight"], arrays["hidden.bias"][:, None]]),
            np.hstack([arrays["output.weight"], arrays["output.bias"][:, None]]),
        )
        return cls(
            network, scaling, settings, split, metrics, dict(data["provenance"]), tuple(names)
        )

    @classmethod
    def load(cls, path: Path | str) -> TrainedModel:
        """Read a model file written by :meth:`save`; :class:`ModelFileError` names the problem."""
        return read_model_file(path, cls.from_dict)

    @property
    def ni_description(self) -> str:
        """What NI counted (:attr:`TrainSettings.ni_description`)."""
        return self.settings.ni_description

    def summary_markdown(self) -> str:
        """The results in the paper's terms (Table 2 layout) as a markdown table."""
        m = self.metrics
        lines = [
            "| set | EQM (scaled) | EQM (m) | n |",
            "|---|---|---|---|",
            f"| learn. (EQMA) | {m.eqma:.3f} | {m.eqma_m:.3f} | {self.split.learn.size} |",
        ]
        for i, (scaled, metres) in enumerate(zip(m.eqmt, m.eqmt_m, strict=True), 1):
            lines.append(
                f"| test{i} (EQMT) | {scaled:.3f} | {metres:.3f} | {self.split.tests[i - 1].size} |"
            )
        lines.append("")
        lines.append(
            f"E = {m.error:.4f}, NI = {m.iterations:,} {self.ni_description}, "
            f"{m.seconds:.2f} s, stop: {m.stop_reason}"
        )
        return "\n".join(lines)


def read_file_array(
    value: Any,
    name: str,
    shape: tuple[int | None, ...],
    fail: Callable[[str], Exception],
    why: str = "",
) -> np.ndarray:
    """Field ``name`` of a model file as a finite float array of ``shape`` (None: any length);
    ``fail(words)`` is raised naming the field when it is not: text, booleans or null anywhere
    in it (:func:`vrcatch_web.validation.numeric_array`, naming the element), another shape
    (``why`` says what decides it), NaN or inf."""
    try:
        array = numeric_array(value, name)
    except ValueError as exc:
        raise fail(str(exc)) from None
    if array.ndim != len(shape) or any(
        want is not None and got != want for got, want in zip(array.shape, shape, strict=True)
    ):
        want = "(" + ", ".join("N" if w is None else str(w) for w in shape) + ")"
        raise fail(f"'{name}' has shape {array.shape}, need {want}{why}")
    if not np.all(np.isfinite(array)):
        raise fail(f"'{name}' contains NaN or infinite values")
    return array


def read_model_file(path: Path | str, from_dict: Callable[[Any, str], Any]) -> Any:
    """The model ``from_dict(data, source)`` builds from the JSON file at ``path``;
    :class:`ModelFileError` names the file and what is wrong (unreadable, not JSON, a field)."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ModelFileError(f"{path}: cannot read ({exc.strerror or exc})") from None
    except UnicodeDecodeError:
        raise ModelFileError(f"{path}: not a text (JSON) file") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ModelFileError(
            f"{path}: not valid JSON ({exc.msg} at line {exc.lineno} column {exc.colno})"
        ) from None
    except RecursionError:
        raise ModelFileError(f"{path}: not valid JSON (nested too deeply)") from None
    try:
        return from_dict(data, str(path))
    except RecursionError:
        raise ModelFileError(f"{path}: a field is nested too deeply") from None


# --------------------------------------------------------------------------- the CLI
def _default_scenario() -> Any:
    from vrcatch_web import world

    return world.DEFAULT_SCENARIO


def domains_for(
    dataset: Dataset,
    scenario: Any | None = None,
    *,
    output_domain: str = "trajectories",
    isotropic_outputs: bool | None = None,
) -> Scaling:
    """The default scaling for a dataset, from the closed domains of the scenario: inputs from
    its velocity box (and, for 6 inputs, the box spanned by its fixed ``start`` and the
    dataset's starts: a scenario has one start, variable starts come from the data); outputs
    from ``output_domain``:

    * ``"trajectories"`` (default): :func:`trajectory_output_bounds`, the box of the reachable
      points the scenario's trajectories can cross (plus the detection radius), each axis
      scaled on its own (``isotropic_outputs`` default False);
    * ``"torus"``: :func:`workspace_bounds` of the arm widened to a cube (``isotropic_outputs``
      default True), one scaled unit = 2.83 m for the KR6 R900 sixx.

    The scenario is ``scenario``, else the one the sessions were recorded with, else
    :data:`vrcatch_web.world.DEFAULT_SCENARIO`."""
    if output_domain not in OUTPUT_DOMAINS:
        raise ValueError(f"output_domain: one of {OUTPUT_DOMAINS}, got {output_domain!r}")
    if scenario is None:
        scenario = dataset.scenario if dataset.scenario is not None else _default_scenario()
    v_low, v_high = scenario_velocity_bounds(scenario)
    if output_domain == "torus":
        from vrcatch_web.kinematics import MODELS

        arm = MODELS.get(getattr(scenario, "model", None) or "", DEFAULT_MODEL)
        w_low, w_high = workspace_bounds(arm)
        isotropic = True if isotropic_outputs is None else bool(isotropic_outputs)
    else:
        w_low, w_high = trajectory_output_bounds(scenario)
        isotropic = False if isotropic_outputs is None else bool(isotropic_outputs)
    if dataset.inputs.shape[1] == 3:
        in_low, in_high = v_low, v_high
    else:
        # a scenario has one fixed start: the starts that vary come from the data
        starts = np.vstack([np.asarray(scenario.start, float).reshape(1, 3), dataset.inputs[:, :3]])
        p_low, p_high = starts.min(axis=0), starts.max(axis=0)
        in_low, in_high = np.concatenate([p_low, v_low]), np.concatenate([p_high, v_high])
    return Scaling.from_domains(
        in_low,
        in_high,
        w_low,
        w_high,
        isotropic_outputs=isotropic,
        output_domain=output_domain,
    )


_CLI_FIELDS = ("--trials", "--test-sets", "--test-size")


def split_advice(
    error: NotEnoughCatchesError,
    trials: int,
    test_size: int,
    fields: Sequence[str | None] = _CLI_FIELDS,
) -> NotEnoughCatchesError:
    """``error`` again, its advice naming the ``fields`` to change -- trials, test sets and
    test size, as command-line flags or panel fields (``None``: no such field) -- and what fits
    the data."""
    f_trials, f_sets, f_size = fields
    have = error.available
    if have <= trials:
        fits = f"{f_trials} must be below the {have} catches"
    else:
        room = (have - trials) // test_size
        fits = f"{f_trials} {trials} leaves room for {room} test set(s) of {test_size}"
        if room < 1 and f_size is not None:
            fits += f", or for one with {f_size} {have - trials}"
    lower = f"{f_trials}, {f_sets} or {f_size}" if f_size else f"{f_trials} or {f_sets}"
    advice = f"record more catches, or lower {lower} ({fits})"
    return NotEnoughCatchesError(error.available, error.needed, error.parts, advice)
