"""Beyond the paper: the studies its future work asks for, run as resumable parallel sweeps.

Each study is a grid of *points* (study, parameters, seed).  A point is a pure function of
those: it records simulated demonstrations (the batched simulated operator of
:mod:`vrcatch_web.experiments` / :mod:`vrcatch_web.inputs.simulated`), trains the paper's
network in the fast mode (:mod:`vrcatch_web.learning`) and measures Experiment 2's coverage
(:func:`vrcatch_web.experiments.experiment2`: new random throws, coverage = grasps / (throws -
unreachable)), also as a fraction of the analytic oracle's (:mod:`vrcatch_web.oracle`).

Studies (:data:`STUDIES`):

* ``min-demos`` -- coverage against the number of trials N; the smallest N whose Wilson 95 %
  lower bound reaches 90 % (the paper's "minimum number of trials", section 4.4).
* ``sampling`` -- the learning set chosen at random from the recorded catches, as equally
  distributed ones (Sobol, Latin hypercube over the velocity box, nearest recorded catch), or
  by active learning (the next throws to demonstrate are those where an ensemble disagrees).
* ``variable-start`` -- constraint C1 lifted (start drawn in a box, 6 inputs): trials needed for
  90 % beside the paper's Shannon-law estimates (2,500 to 10,000).
* ``sphere`` -- coverage against the detection-sphere radius.
* ``ceiling`` -- the oracle and the learned model, each in the paper's ideal mode and in the
  realistic arm-timing mode (:mod:`vrcatch_web.timing`), against the observation delay.

:func:`run_study` evaluates the points through ``joblib`` (worker processes on this machine, or
the workers of a dask or Ray cluster: :data:`BACKENDS`), stores each finished point as JSON
under ``DIR/points/`` (a finished point is never recomputed), and writes ``DIR/<study>.json``,
``DIR/<study>.csv`` and ``DIR/<study>.png``.  ``vrcatch-web study NAME`` is :mod:`vrcatch_web.commands.study`.
The statistics and designs are scipy's: :func:`wilson_interval` (``scipy.stats.binomtest``),
:func:`sobol_unit` and :func:`lhs_unit` (``scipy.stats.qmc``).
"""

from __future__ import annotations

import contextlib
import csv
import errno
import fcntl
import hashlib
import itertools
import json
import logging
import math
import multiprocessing
import os
import re
import sys
import threading
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vrcatch_web import files, kinematics, oracle, timing, world
from vrcatch_web.defaults import (
    DEFAULT_PHYSICS,
    DEFAULT_STUDY_BACKEND,
    PHYSICS_MODES,
    STUDY_BACKENDS,
)
from vrcatch_web.world import Scenario

log = logging.getLogger(__name__)

__all__ = [
    "BACKENDS",
    "PAPER_SHANNON_ESTIMATES",
    "PHYSICS_STUDIES",
    "STUDIES",
    "Point",
    "Study",
    "StudyResult",
    "learners_figure",
    "lhs_unit",
    "run_study",
    "select_equally_distributed",
    "simulated_catches",
    "sobol_unit",
    "wilson_interval",
]

#: z of a two-sided 95 % normal interval
Z95 = 1.959963984540054
#: the coverage the paper calls efficient
TARGET_COVERAGE = 0.9
#: the paper's Shannon-law estimates of trials needed with a variable start (section 4.3)
PAPER_SHANNON_ESTIMATES = {"from 50 trials": 2500, "from 100 trials": 10000}
#: the paper's Experiment 2 coverage for 100 and 50 trials (Tables 3 and 5)
PAPER_EXPERIMENT2 = {100: 0.913, 50: 0.914}
#: a box of start positions for the variable-start study (a thrower moving about), metres
START_BOX = (np.array([3.0, -0.5, 1.0]), np.array([4.0, 0.5, 1.4]))
#: seed offset of Experiment 2's throws (distinct from the demonstrations' stream)
EXPERIMENT_SEED_OFFSET = 1_000_003
#: version of a stored point; 2: the 3-input studies scale outputs with learning.domains_for
#: (the trajectory box) instead of the torus cube, so points of format 1 are recomputed
POINT_FORMAT = 2
#: full-batch gradient evaluations of the fast training mode in every study: the budget
#: ``reproduce`` uses (learning.FAST_MAX_EVALUATIONS), so a study point is the network reproduce
#: trains.  Measured over 10 seeds (docs/studies.md): 1,000 beats 300 by 1-4 points from 50
#: trials on; 300 is better only below 30 trials, where every budget stays far from 90 %.
TRAIN_EVALUATIONS = 1000
#: where :func:`run_study` can evaluate points: the command's joblib backends and ``"pool"``
BACKENDS = (*STUDY_BACKENDS, "pool")


# --------------------------------------------------------------------------- statistics
def wilson_interval(successes: int, trials: int, confidence_z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (default 95 %); (nan, nan) for 0 trials.

    ``scipy.stats.binomtest(successes, trials).proportion_ci(method="wilson")`` at the
    confidence level of the two-sided normal ``confidence_z``.  0 successes give a lower bound
    of 0 (and ``trials`` successes an upper bound of 1); 0 trials, no proportion, give
    ``(nan, nan)`` rather than an error, so a study row with no reachable throw still prints.
    """
    if isinstance(successes, bool) or isinstance(trials, bool):
        raise ValueError("successes and trials must be integers")
    if int(successes) != successes or int(trials) != trials:
        raise ValueError(f"successes and trials must be integers, got {successes}, {trials}")
    if trials < 0 or successes < 0 or successes > trials:
        raise ValueError(f"need 0 <= successes <= trials, got {successes}, {trials}")
    if not confidence_z > 0:
        raise ValueError(f"confidence_z must be positive, got {confidence_z!r}")
    if trials == 0:
        return math.nan, math.nan
    from scipy import stats

    level = 2.0 * stats.norm.cdf(confidence_z) - 1.0
    ci = stats.binomtest(int(successes), int(trials)).proportion_ci(level, method="wilson")
    return float(ci.low), float(ci.high)


# --------------------------------------------------------------------------- sampling designs
def sobol_unit(n: int, dim: int, seed: int) -> np.ndarray:
    """The first ``n`` points of a scrambled Sobol sequence in [0, 1)^dim
    (``scipy.stats.qmc.Sobol``), reproducible from ``seed``."""
    from scipy.stats import qmc

    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    engine = qmc.Sobol(dim, scramble=True, rng=int(seed))
    # drawn as a whole power of two (scipy's balanced unit) and cut: the same first n points
    return engine.random_base2(max(0, math.ceil(math.log2(n))))[:n]


def lhs_unit(n: int, dim: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` Latin-hypercube points in [0, 1)^dim (``scipy.stats.qmc.LatinHypercube``): one per
    stratum on every axis, jittered inside it, drawn from ``rng``."""
    from scipy.stats import qmc

    return qmc.LatinHypercube(dim, rng=rng).random(n)


def select_equally_distributed(
    velocities: np.ndarray, design_unit: np.ndarray, low: np.ndarray, high: np.ndarray
) -> np.ndarray:
    """Indices of the recorded throws nearest the design points (each used once, greedily).

    ``design_unit`` (n, 3) points in the unit cube are mapped onto the velocity box
    ``[low, high]``; distances are measured in the box's unit coordinates.
    """
    span = np.where(high > low, high - low, 1.0)
    pool = (np.asarray(velocities, float) - low) / span
    if len(design_unit) > len(pool):
        raise ValueError(f"asked for {len(design_unit)} throws from {len(pool)} recorded catches")
    distance = np.linalg.norm(pool[None, :, :] - design_unit[:, None, :], axis=-1)
    chosen: list[int] = []
    taken = np.zeros(len(pool), dtype=bool)
    for row in distance:
        row = np.where(taken, np.inf, row)
        pick = int(np.argmin(row))
        taken[pick] = True
        chosen.append(pick)
    return np.array(chosen, dtype=int)


# --------------------------------------------------------------------------- shared pipeline
@dataclass(frozen=True)
class Catches:
    """Demonstrated catches: ``start`` (n, 3), ``velocity`` (n, 3), ``tcp`` (n, 3); ``throws``
    is how many throws the operator needed for them."""

    start: np.ndarray
    velocity: np.ndarray
    tcp: np.ndarray
    throws: int


def simulated_catches(
    grasps: int,
    seed: int,
    scenario: Scenario = world.DEFAULT_SCENARIO,
    *,
    start_box: tuple[np.ndarray, np.ndarray] | None = None,
) -> Catches:
    """The first ``grasps`` catches of the simulated operator seeded ``seed``.

    Fixed start: :func:`vrcatch_web.experiments.fast_demonstrations` (the batched twin of a
    recorded session).  With ``start_box`` (C1 lifted) the starts are drawn uniformly in the box
    and velocities in the scenario's, kept if they enter the workspace (C3), and the same
    simulated operator (:func:`~vrcatch_web.inputs.simulated.plan_catches`,
    :func:`~vrcatch_web.inputs.simulated.evaluate_plans`) demonstrates them.
    """
    from vrcatch_web import experiments

    if start_box is None:
        demo = experiments.fast_demonstrations(grasps, seed=seed, scenario=scenario)
        ok = demo.caught
        v = demo.velocities[ok]
        return Catches(
            np.broadcast_to(scenario.start, v.shape).copy(), v, demo.catch_tcp[ok], demo.throws
        )
    rng = np.random.default_rng(seed)
    low, high = (np.asarray(b, float) for b in start_box)
    starts, vels, tcps = [], [], []
    caught_total = throws = 0
    chunk = 200
    while caught_total < grasps:
        p0 = rng.uniform(low, high, (chunk * 2, 3))
        v0 = rng.uniform(scenario.velocity_min, scenario.velocity_max, (chunk * 2, 3))
        keep = world.trajectory_enters_workspace(p0, v0, scenario)
        p0, v0 = p0[keep][:chunk], v0[keep][:chunk]
        out = _operator_attempts(p0, v0, seed, throws, scenario)
        cum = caught_total + np.cumsum(out.caught)
        stop = len(p0)
        if cum[-1] >= grasps:
            stop = int(np.flatnonzero(cum >= grasps)[0]) + 1
        ok = out.caught[:stop]
        starts.append(p0[:stop][ok])
        vels.append(v0[:stop][ok])
        tcps.append(out.catch_tcp[:stop][ok])
        caught_total += int(ok.sum())
        throws += stop
    return Catches(np.vstack(starts), np.vstack(vels), np.vstack(tcps), throws)


def _train(
    inputs: np.ndarray,
    tcp: np.ndarray,
    seed: int,
    scenario: Scenario,
    *,
    start_box: tuple[np.ndarray, np.ndarray] | None = None,
    max_iterations: int | None = None,
    output_domain: str = "trajectories",
) -> Any:
    """The paper's network trained (fast mode) on all the given pairs.

    Fixed start (3 inputs): the scaling of ``reproduce`` and the Train tab,
    :func:`vrcatch_web.learning.domains_for` (``output_domain`` ``"trajectories"``: outputs over
    the box of reachable points the scenario's trajectories cross; ``"torus"`` for comparison).  Variable start (6 inputs): inputs over ``start_box`` and
    the velocity box, outputs over the torus cube (:func:`~vrcatch_web.learning.workspace_bounds`),
    because :func:`~vrcatch_web.learning.trajectory_output_bounds` flies from the fixed start only.
    """
    from vrcatch_web import learning

    dataset = learning.Dataset.from_arrays(inputs, tcp)
    split = dataset.split(len(dataset), n_test_sets=0, seed=seed)
    if inputs.shape[1] == 6:
        v_low, v_high = learning.scenario_velocity_bounds(scenario)
        p_low, p_high = start_box if start_box is not None else (scenario.start, scenario.start)
        scaling = learning.Scaling.from_domains(
            np.concatenate([p_low, v_low]), np.concatenate([p_high, v_high])
        )
    else:
        scaling = learning.domains_for(dataset, scenario, output_domain=output_domain)
    settings = learning.TrainSettings(mode="fast", seed=seed, max_iterations=max_iterations)
    return learning.train(dataset, split, scaling, settings)


def _experiment_throws(
    seed: int,
    n: int,
    scenario: Scenario,
    exclude: np.ndarray,
    start_box: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Experiment 2's new random throws (no C3 filter; velocities unique and not demonstrated)."""
    rng = np.random.default_rng(seed + EXPERIMENT_SEED_OFFSET)
    throws = world.sample_throws(rng, n, scenario, require_reachable=False, exclude=exclude)
    start = throws.start
    if start_box is not None:
        start = rng.uniform(start_box[0], start_box[1], (n, 3))
    return start, throws.velocity


def _evaluate(
    model: Any,
    start: np.ndarray,
    velocity: np.ndarray,
    scenario: Scenario,
    *,
    enters: np.ndarray | None = None,
) -> dict[str, Any]:
    """Experiment 2 counts of ``model`` on the given throws (ideal mode)."""
    from vrcatch_web import experiments

    result = experiments.autonomous_catches(
        model, start, velocity, scenario, enters_workspace=enters
    )
    summary = experiments.summarise_experiment2(result)
    return {
        "throws": summary.throws,
        "grasps": summary.grasps,
        "unreachable": summary.unreachable,
        "coverage": summary.coverage,
        "unreachable_targets": summary.unreachable_targets,
        "grasps_of_unreachable": summary.grasps_of_unreachable,
        "_result": result,
    }


def _oracle_counts(res: oracle.OracleResult, enters: np.ndarray) -> dict[str, Any]:
    return _catch_counts(res.caught, enters)


def _catch_counts(caught: np.ndarray, enters: np.ndarray) -> dict[str, Any]:
    """Grasps, throws, unreachable throws and the coverage of catches ``caught`` (N,) of N
    throws whose flights enter the workspace where ``enters`` (N,) says."""
    from vrcatch_web import experiments

    throws, unreachable = len(caught), int((~enters).sum())
    grasps = int(caught.sum())
    return {
        "grasps": grasps,
        "throws": throws,
        "unreachable": unreachable,
        "coverage": experiments.coverage(grasps, throws, unreachable),
        "grasps_of_unreachable": int((caught & ~enters).sum()),
    }


def _public(counts: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in counts.items() if not k.startswith("_")}


def _scenario_from(params: dict[str, Any]) -> Scenario:
    radius = params.get("detection_radius")
    base = world.DEFAULT_SCENARIO
    if radius is None or radius == base.detection_radius:
        return base
    return Scenario.from_dict({**base.to_dict(), "detection_radius": float(radius)})


def _learned_point(
    n: int, seed: int, params: dict[str, Any], *, start_box=None, with_oracle: bool = True
) -> dict[str, Any]:
    """Demonstrate, learn from the first ``n`` catches, run Experiment 2: one study point."""
    scenario = _scenario_from(params)
    t0 = time.perf_counter()
    catches = simulated_catches(n, seed, scenario, start_box=start_box)
    t1 = time.perf_counter()
    inputs = catches.velocity if start_box is None else np.hstack([catches.start, catches.velocity])
    model = _train(
        inputs,
        catches.tcp,
        seed,
        scenario,
        start_box=start_box,
        max_iterations=params["train_evaluations"],
        output_domain=params.get("output_domain", "trajectories"),
    )
    t2 = time.perf_counter()
    start, velocity = _experiment_throws(
        seed, params["throws"], scenario, catches.velocity, start_box
    )
    enters = world.trajectory_enters_workspace(start, velocity, scenario)
    counts = _evaluate(model, start, velocity, scenario, enters=enters)
    out = _public(counts)
    out.update(
        demo_throws=catches.throws,
        demo_ratio=n / catches.throws,
        eqma_m=model.metrics.eqma_m,
        output_domain=model.scaling.output_domain,
        seconds={"demonstrate": t1 - t0, "train": t2 - t1, "experiment": time.perf_counter() - t2},
    )
    if with_oracle:
        ideal = oracle.oracle_catches(start, velocity, scenario, mode="ideal")
        out["oracle"] = _oracle_counts(ideal, enters)
        out["fraction_of_oracle"] = _ratio(out["coverage"], out["oracle"]["coverage"])
    if params.get("physics", DEFAULT_PHYSICS) == "mujoco":
        out["physics"] = _physical_counts(counts["_result"], scenario)
        out["seconds"]["physics"] = out["physics"].pop("seconds")
    return out


def _physical_counts(result: Any, scenario: Scenario) -> dict[str, Any]:
    """The same Experiment-2 throws through MuJoCo (``study --physics mujoco``): the physical
    catches counted as the paper's grasps are (coverage over the reachable throws), and the
    2x2 table of the paper model's verdict against the physical one (docs/physics.md)."""
    from vrcatch_web import physics_mujoco

    t0 = time.perf_counter()
    run = physics_mujoco.autonomous_physics(result.start, result.velocity, result.gripper, scenario)
    return {
        **_catch_counts(run.physical, result.enters_workspace),
        "sphere_grasps_mujoco": int(run.sphere.sum()),
        "paper_model_vs_physical": physics_mujoco.verdict_table(result.caught, run.physical),
        "seconds": time.perf_counter() - t0,
    }


def _ratio(a: float, b: float) -> float:
    return a / b if b and math.isfinite(a) and math.isfinite(b) else math.nan


# --------------------------------------------------------------------------- learners side by side
#: how ``min-demos --sampling`` chooses the demonstrations (issue 19): the operator's first N
#: catches of random throws; throws thrown at a Sobol or Latin-hypercube design over the
#: velocity box; active learning where a GP's predictive variance is largest (after 5 Sobol)
SAMPLINGS = ("random", "sobol", "lhs", "gp-variance")
#: a design throw the operator misses is thrown again (fresh noise) up to this many times in all
DESIGN_ATTEMPTS = 3
#: the GP-variance sampler: its space-filling start, the throws chosen per round (the kernel is
#: refitted by marginal likelihood between rounds), the fresh C3 candidates drawn per round
ACTIVE_START, ACTIVE_BATCH, ACTIVE_CANDIDATES = 5, 5, 300
#: the operator's noise stream of chosen throws (apart from the random demonstrations')
CHOSEN_NOISE_OFFSET = 20_000_000
#: the Ns whose missed Experiment-2 throws a point keeps one by one (the misses plot)
MISS_DETAIL_NS = (20, 50)
#: the kinds of an Experiment-2 miss (a throw whose trajectory enters the workspace, not caught)
MISS_KINDS = ("edge", "outside", "off_trajectory")


def _design_candidates(sampling: str, seed: int, scenario: Scenario) -> Iterator[np.ndarray]:
    """The design's velocities in order, endless: scrambled Sobol (seeded) or Latin hypercubes
    of 64 (one after another), mapped onto the velocity box."""
    low = np.asarray(scenario.velocity_min, float)
    high = np.asarray(scenario.velocity_max, float)
    if sampling == "sobol":
        unit = sobol_unit(4096, 3, seed)
        for row in unit:
            yield low + row * (high - low)
        raise ValueError("sobol design: 4,096 points used up")
    rng = np.random.default_rng((seed, 17))
    while True:
        for row in lhs_unit(64, 3, rng):
            yield low + row * (high - low)


def _demonstrate_chosen(
    velocity: np.ndarray, seed: int, scenario: Scenario, thrown: int
) -> tuple[np.ndarray | None, int]:
    """The operator tries one chosen throw up to :data:`DESIGN_ATTEMPTS` times: its catch tcp
    (or None) and the throws made, counted from ``thrown`` so far (the noise index)."""
    start = np.asarray(scenario.start, float)[None, :]
    for attempt in range(DESIGN_ATTEMPTS):
        out = _operator_attempts(
            start, velocity[None, :], seed, CHOSEN_NOISE_OFFSET + thrown + attempt, scenario
        )
        if out.caught[0]:
            return out.catch_tcp[0], attempt + 1
    return None, DESIGN_ATTEMPTS


def _chosen_stream(
    sampling: str, seed: int, scenario: Scenario
) -> Iterator[tuple[np.ndarray, np.ndarray, int]]:
    """The demonstrations of a chosen-throws sampling, one catch at a time: (velocity, tcp,
    throws so far).  Deterministic given the seed, and the same stream whatever N is asked
    for, so the set for N is the first N catches and its cost the throws until the N-th."""
    thrown = 0
    if sampling in ("sobol", "lhs"):
        for v in _design_candidates(sampling, seed, scenario):
            if not world.trajectory_enters_workspace(scenario.start[None, :], v[None, :], scenario)[
                0
            ]:
                continue  # C3: a throw the robot cannot reach is not thrown
            tcp, used = _demonstrate_chosen(v, seed, scenario, thrown)
            thrown += used
            if tcp is not None:
                yield v, tcp, thrown
        return
    # gp-variance: a Sobol start, then rounds of the largest predictive variance
    from vrcatch_web import learners, learning

    v_set: list[np.ndarray] = []
    tcp_set: list[np.ndarray] = []
    for v, tcp, thrown in _chosen_stream("sobol", seed, scenario):
        v_set.append(v)
        tcp_set.append(tcp)
        yield v, tcp, thrown
        if len(v_set) == ACTIVE_START:
            break
    rng = np.random.default_rng((seed, 19))
    while True:
        dataset = learning.Dataset.from_arrays(np.array(v_set), np.array(tcp_set))
        split = dataset.split(len(dataset), n_test_sets=0, seed=seed)
        scaling = learning.domains_for(dataset, scenario)
        gp = learners.fit("gp", dataset, split, scaling, seed)
        cand = world.sample_throws(rng, ACTIVE_CANDIDATES, scenario, exclude=dataset.inputs)
        for v in _largest_variance(gp, cand.velocity, ACTIVE_BATCH):
            tcp, used = _demonstrate_chosen(v, seed, scenario, thrown)
            thrown += used
            if tcp is not None:
                v_set.append(v)
                tcp_set.append(tcp)
                yield v, tcp, thrown


def _largest_variance(gp: Any, candidates: np.ndarray, batch: int) -> list[np.ndarray]:
    """``batch`` candidates chosen one by one where ``gp`` is least sure, each chosen one then
    taken as known (a GP's variance does not depend on the values, so the batch is the one
    sequential queries would choose with the kernel kept)."""
    from vrcatch_web import learners

    chosen: list[np.ndarray] = []
    model = gp
    for _ in range(batch):
        pick = int(np.argmax(model.predict_std(candidates)))
        chosen.append(candidates[pick])
        candidates = np.delete(candidates, pick, axis=0)
        x = np.vstack([model.x_train, model.scaling.scale_inputs(chosen[-1][None, :])])
        y = np.vstack([model.y_train, model.predict(chosen[-1])[None, :]])
        model = learners.GPModel(
            x_train=x,
            y_train=y,
            theta=gp.theta,
            scaling=gp.scaling,
            split=gp.split,
            input_names=gp.input_names,
        )
    return chosen


_STREAMS: dict[tuple[str, int], tuple[Iterator, list]] = {}


def chosen_demonstrations(
    sampling: str, n: int, seed: int, scenario: Scenario = world.DEFAULT_SCENARIO
) -> Catches:
    """The first ``n`` catches of ``sampling`` (one of :data:`SAMPLINGS`) and the throws they
    cost the operator.  ``random`` is :func:`simulated_catches`; the chosen-throws samplings
    keep their stream per process (a longer N continues it, the same catches either way)."""
    if sampling not in SAMPLINGS:
        raise ValueError(f"sampling: one of {', '.join(SAMPLINGS)}, got {sampling!r}")
    if sampling == "random":
        return simulated_catches(n, seed, scenario)
    fresh = (_chosen_stream(sampling, int(seed), scenario), [])
    if scenario is world.DEFAULT_SCENARIO:  # a Scenario is frozen: the default is one object
        fresh = _STREAMS.setdefault((sampling, int(seed)), fresh)
    generator, got = fresh
    while len(got) < n:
        got.append(next(generator))
    v = np.array([g[0] for g in got[:n]])
    tcp = np.array([g[1] for g in got[:n]])
    return Catches(np.broadcast_to(scenario.start, v.shape).copy(), v, tcp, int(got[n - 1][2]))


#: the samplings whose streams run as tasks of their own before a study's points, once per seed,
#: and are kept in ``DIR/streams/``: a GP-variance stream refits the GP 40 times up to 200
#: catches (about 130 s a seed), and each worker process used to compute it for itself.  Sobol
#: and Latin-hypercube streams cost seconds and stay per process.
SHARED_STREAM_SAMPLINGS = ("gp-variance",)
#: the layout of ``DIR/streams/*.json``
STREAM_FORMAT = 1

#: a stream's catches: velocities (n, 3), catch tcps (n, 3), the throws made up to each (n,)
StreamCatches = tuple[np.ndarray, np.ndarray, np.ndarray]


def _stream_constants() -> dict[str, Any]:
    """What a stored stream depends on besides its sampling and seed (a file made with other
    values is recomputed)."""
    return {
        "active": [ACTIVE_START, ACTIVE_BATCH, ACTIVE_CANDIDATES],
        "attempts": DESIGN_ATTEMPTS,
        "noise_offset": CHOSEN_NOISE_OFFSET,
    }


def stream_catches(sampling: str, n: int, seed: int) -> StreamCatches:
    """The first ``n`` catches of ``sampling``'s stream for ``seed`` (the default scenario), as
    :func:`chosen_demonstrations` makes them, with the throws made up to each catch."""
    if sampling not in SAMPLINGS or sampling == "random":
        raise ValueError(f"sampling: one of {', '.join(SAMPLINGS[1:])}, got {sampling!r}")
    chosen_demonstrations(sampling, n, seed)
    got = _STREAMS[(sampling, int(seed))][1][:n]
    return (
        np.array([g[0] for g in got], float).reshape(-1, 3),
        np.array([g[1] for g in got], float).reshape(-1, 3),
        np.array([g[2] for g in got], np.int64),
    )


def install_stream(sampling: str, seed: int, catches: StreamCatches) -> None:
    """Make ``catches`` (:func:`stream_catches`, computed elsewhere) this process's stream of
    ``sampling`` and ``seed``: :func:`chosen_demonstrations` then answers from them, and goes
    on computing (from the start, skipping them) only past their end.  A longer stream already
    here is kept."""
    key = (sampling, int(seed))
    velocity, tcp, thrown = catches
    known = _STREAMS.get(key)
    if known is not None and len(known[1]) >= len(velocity):
        return
    got = [(velocity[i].copy(), tcp[i].copy(), int(thrown[i])) for i in range(len(velocity))]
    rest = itertools.islice(
        _chosen_stream(sampling, key[1], world.DEFAULT_SCENARIO), len(got), None
    )
    _STREAMS[key] = (rest, got)


def _stream_path(out_dir: Path, sampling: str, seed: int) -> Path:
    return out_dir / "streams" / f"{sampling}__seed={int(seed)}.json"


def _load_stream(path: Path, sampling: str, seed: int, n: int) -> StreamCatches | None:
    """The stored stream at ``path`` if it is ``sampling``'s for ``seed``, made with today's
    constants and holds at least ``n`` well-formed catches; else None (it is recomputed)."""
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError, UnicodeDecodeError):
        return None
    head = {"format": STREAM_FORMAT, "sampling": sampling, "seed": int(seed)}
    if not isinstance(data, dict) or any(data.get(k) != v for k, v in head.items()):
        return None
    if data.get("constants") != _stream_constants():
        return None
    try:
        velocity = np.array(data["velocity"], float)
        tcp = np.array(data["tcp"], float)
        thrown = np.array(data["thrown"])
    except (KeyError, TypeError, ValueError):
        return None
    k = len(thrown)
    if (
        k < n
        or velocity.shape != (k, 3)
        or tcp.shape != (k, 3)
        or thrown.shape != (k,)
        or thrown.dtype.kind != "i"
        or not (np.all(np.isfinite(velocity)) and np.all(np.isfinite(tcp)))
        or np.any(thrown < np.arange(1, k + 1))
        or np.any(np.diff(thrown) < 1)
    ):
        return None
    return velocity, tcp, thrown.astype(np.int64)


def _store_stream(
    path: Path, sampling: str, seed: int, catches: StreamCatches, seconds: float | None = None
) -> None:
    """Keep a stream at ``path`` (atomically), with the ``seconds`` it took to compute."""
    velocity, tcp, thrown = catches
    payload = {
        "format": STREAM_FORMAT,
        "sampling": sampling,
        "seed": int(seed),
        "constants": _stream_constants(),
        "seconds": seconds,
        "velocity": velocity.tolist(),  # floats as repr: read back bit for bit
        "tcp": tcp.tolist(),
        "thrown": [int(t) for t in thrown],
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    files.write_json_atomic(path, payload)


def _run_stream(sampling: str, n: int, seed: int) -> tuple[tuple[str, int], StreamCatches, float]:
    """A stream task: ``sampling``'s first ``n`` catches for ``seed``, and the seconds taken."""
    started = time.perf_counter()
    catches = stream_catches(sampling, n, seed)
    return (sampling, int(seed)), catches, time.perf_counter() - started


#: flight samples per block in :func:`edge_throws`: a throw found deep in one block is not
#: tested in the next ones
EDGE_BLOCK = 8


def edge_throws(start: np.ndarray, velocity: np.ndarray, scenario: Scenario) -> np.ndarray:
    """(N,) throws reachable only at the edge of the workspace: no point of the flight (sampled
    every ``workspace_step``) lies a whole detection radius inside it, i.e. with its six axis
    neighbours at that distance reachable too.

    The answer is that of testing all seven points of every in-flight sample, with less work
    (each point's test is its own): the flight is taken :data:`EDGE_BLOCK` samples at a time,
    a throw with a deep point is done, and a sample's neighbours are tested only while every
    point before them (the centre first) is reachable."""
    t_land = world.landing_time(start, velocity, scenario)
    step = scenario.workspace_step
    times = step * np.arange(math.floor(float(np.max(t_land, initial=0.0)) / step) + 1)
    points, _ = world.simulate_flight(start, velocity, times, scenario)  # (N, T, 3)
    in_flight = times[None, :] <= t_land[:, None] + 1e-12
    offsets = scenario.detection_radius * np.vstack([np.zeros(3), np.eye(3), -np.eye(3)])
    deep_found = np.zeros(len(in_flight), dtype=bool)
    for first in range(0, len(times), EDGE_BLOCK):
        open_rows = np.flatnonzero(~deep_found)
        if open_rows.size == 0:
            break
        block = slice(first, first + EDGE_BLOCK)
        deep = in_flight[open_rows, block]
        samples = points[open_rows, block]
        for offset in offsets:
            rows, cols = np.nonzero(deep)
            if rows.size == 0:
                break
            deep[rows, cols] = world.in_workspace(samples[rows, cols] + offset, scenario)
        deep_found[open_rows] = np.any(deep, axis=1)
    return ~deep_found


def classify_misses(result: Any, scenario: Scenario) -> np.ndarray:
    """(N,) the kind of each Experiment-2 miss (:data:`MISS_KINDS`; ``""`` for a catch or a throw
    that never enters the workspace): ``edge`` the throw is reachable only at the edge
    (:func:`edge_throws`), else ``outside`` the prediction is outside the workspace (the
    gripper stood at its projection, or nowhere), else ``off_trajectory`` the prediction is
    inside but farther from the flight than the detection sphere."""
    missed = result.enters_workspace & ~result.caught
    kind = np.full(len(missed), "", dtype=object)
    if np.any(missed):
        edge = np.zeros(len(missed), bool)
        edge[missed] = edge_throws(result.start[missed], result.velocity[missed], scenario)
        kind[missed] = np.where(
            edge[missed],
            "edge",
            np.where(result.target_reachable[missed], "off_trajectory", "outside"),
        )
    return kind


def _learner_point(n: int, seed: int, params: dict[str, Any]) -> dict[str, Any]:
    """One learner, one sampling, N demonstrations, one seed: Experiment 2 with the fidelity
    defaults (predictions outside the workspace projected onto it; the networks trained in
    faithful mode with NI in full-batch steps), beside the oracle."""
    from vrcatch_web import learners, learning

    scenario = world.DEFAULT_SCENARIO
    learner, sampling = params["learner"], params.get("sampling", "random")
    if learner not in learners.LEARNERS:
        raise ValueError(f"learner: one of {', '.join(learners.LEARNERS)}, got {learner!r}")
    t0 = time.perf_counter()
    catches = chosen_demonstrations(sampling, n, seed, scenario)
    t1 = time.perf_counter()
    dataset = learning.Dataset.from_arrays(catches.velocity, catches.tcp, scenario=scenario)
    split = dataset.split(len(dataset), n_test_sets=0, seed=seed)
    scaling = learning.domains_for(dataset, scenario)
    model = learners.fit(learner, dataset, split, scaling, seed)
    t2 = time.perf_counter()
    start, velocity = _experiment_throws(seed, params["throws"], scenario, catches.velocity)
    enters = world.trajectory_enters_workspace(start, velocity, scenario)
    counts = _evaluate(model, start, velocity, scenario, enters=enters)
    kinds = classify_misses(counts["_result"], scenario)
    out = _public(counts)
    out.update(
        learner=learner,
        sampling=sampling,
        demo_throws=catches.throws,
        demo_ratio=n / catches.throws,
        eqma_m=learners.learning_error_m(model, dataset, split),
        misses={k: int(np.sum(kinds == k)) for k in MISS_KINDS},
    )
    if n in MISS_DETAIL_NS:
        rows = np.flatnonzero(kinds != "")
        out["missed_throws"] = [
            [*np.round(velocity[i], 4).tolist(), MISS_KINDS.index(kinds[i])] for i in rows
        ]
    ideal = oracle.oracle_catches(start, velocity, scenario, mode="ideal")
    out["oracle"] = _oracle_counts(ideal, enters)
    out["fraction_of_oracle"] = _ratio(out["coverage"], out["oracle"]["coverage"])
    out["seconds"] = {
        "demonstrate": t1 - t0,
        "train": t2 - t1,
        "experiment": time.perf_counter() - t2,
    }
    return out


# --------------------------------------------------------------------------- point evaluators
def _eval_min_demos(point: Point) -> dict[str, Any]:
    if "learner" in point.params:  # --learner: the learners side by side (issue 19)
        return _learner_point(point.params["n"], point.seed, point.params)
    if "sampling" in point.params:
        raise ValueError("min-demos: samplings need learners (the learners side by side)")
    return _learned_point(point.params["n"], point.seed, point.params)


def _eval_variable_start(point: Point) -> dict[str, Any]:
    return _learned_point(
        point.params["n"], point.seed, point.params, start_box=START_BOX, with_oracle=True
    )


def _eval_sphere(point: Point) -> dict[str, Any]:
    return _learned_point(point.params["n"], point.seed, point.params)


def _eval_sampling(point: Point) -> dict[str, Any]:
    """One strategy, one seed: the whole coverage-against-N curve."""
    params, seed = point.params, point.seed
    scenario = world.DEFAULT_SCENARIO
    strategy = params["strategy"]
    sizes = [int(n) for n in params["sizes"]]
    pool = simulated_catches(params["pool"], seed, scenario)
    start, velocity = _experiment_throws(seed, params["throws"], scenario, pool.velocity)
    enters = world.trajectory_enters_workspace(start, velocity, scenario)
    low, high = scenario.velocity_min, scenario.velocity_max
    curve = []
    if strategy == "active":
        chosen_sets = _active_learning(pool, sizes, seed, scenario, params)
    for n in sizes:
        if strategy == "random":
            idx = np.random.default_rng((seed, 7)).permutation(len(pool.velocity))[:n]
            v, tcp = pool.velocity[idx], pool.tcp[idx]
        elif strategy == "sobol":
            idx = select_equally_distributed(pool.velocity, sobol_unit(n, 3, seed), low, high)
            v, tcp = pool.velocity[idx], pool.tcp[idx]
        elif strategy == "lhs":
            design = lhs_unit(n, 3, np.random.default_rng((seed, 11, n)))
            idx = select_equally_distributed(pool.velocity, design, low, high)
            v, tcp = pool.velocity[idx], pool.tcp[idx]
        elif strategy == "active":
            v, tcp, demo_throws = chosen_sets[n]
        else:
            raise ValueError(f"sampling: unknown strategy {strategy!r}")
        model = _train(v, tcp, seed, scenario, max_iterations=params["train_evaluations"])
        counts = _public(_evaluate(model, start, velocity, scenario, enters=enters))
        counts["n"] = n
        if strategy == "active":
            counts["demo_throws"] = demo_throws
        curve.append(counts)
    return {"curve": curve}


def _active_learning(
    pool: Catches, sizes: Sequence[int], seed: int, scenario: Scenario, params: dict[str, Any]
) -> dict[int, tuple[np.ndarray, np.ndarray, int]]:
    """Query by committee (in the spirit of Cooper et al. 2007).

    Start from the first ``sizes[0]`` recorded catches; then, round after round, train an
    ensemble (different initial weights, each on a random 80 % of the set), draw fresh candidate
    throws (C3), and ask the simulated operator to demonstrate the ``batch`` candidates where the
    ensemble's predicted tcp positions disagree most (largest total variance).  A missed throw is
    shown again (fresh operator noise) up to ``retries`` times.  Returns, for every size, the
    learning set reached and the demonstration throws it cost.
    """
    rng = np.random.default_rng((seed, 13))
    members, batch, retries = params["ensemble"], params["batch"], 3
    n0 = sizes[0]
    v = pool.velocity[:n0].copy()
    tcp = pool.tcp[:n0].copy()
    # the first n0 catches cost the operator about n0 / ratio throws
    demo_throws = round(n0 * pool.throws / len(pool.velocity))
    noise_index = 10_000_000  # the operator's noise stream for the extra demonstrations
    sets = {n0: (v.copy(), tcp.copy(), demo_throws)}
    seen = v.copy()
    for target in sizes[1:]:
        while len(v) < target:
            committee = []
            for m in range(members):
                sub = rng.permutation(len(v))[: max(3, int(0.8 * len(v)))]
                committee.append(
                    _train(
                        v[sub],
                        tcp[sub],
                        seed * 100 + m,
                        scenario,
                        max_iterations=params["train_evaluations"],
                    )
                )
            cand = world.sample_throws(rng, params["candidates"], scenario, exclude=seen)
            preds = np.stack([c.predict(cand.velocity) for c in committee])
            disagreement = preds.var(axis=0).sum(axis=1)
            order = np.argsort(-disagreement)[: min(batch, target - len(v))]
            queue = list(order)
            attempts = {int(i): 0 for i in order}
            while queue:
                idx = np.array(queue)
                out = _operator_attempts(
                    cand.start[idx], cand.velocity[idx], seed, noise_index, scenario
                )
                noise_index += len(idx)
                demo_throws += len(idx)
                queue = []
                for j, i in enumerate(idx):
                    if out.caught[j]:
                        v = np.vstack([v, cand.velocity[i]])
                        tcp = np.vstack([tcp, out.catch_tcp[j]])
                    else:
                        attempts[int(i)] += 1
                        if attempts[int(i)] < retries:
                            queue.append(int(i))
            seen = np.vstack([seen, cand.velocity[order]])
        sets[target] = (v[:target].copy(), tcp[:target].copy(), demo_throws)
    return sets


def _operator_attempts(
    start: np.ndarray, velocity: np.ndarray, seed: int, noise_start: int, scenario: Scenario
) -> Any:
    """The simulated operator seeded ``seed`` tries once to catch each throw (N, 3): its noise
    from throw index ``noise_start`` on; the :func:`~vrcatch_web.inputs.simulated.evaluate_plans`
    outcome (``caught``, ``catch_tcp``)."""
    from vrcatch_web.inputs import simulated

    noise = simulated.throw_noise(seed, np.arange(noise_start, noise_start + len(velocity)))
    rest = np.asarray(simulated.DEFAULT_PARAMS.rest, float)
    plan = simulated.plan_catches(start, velocity, noise, scenario, hand_start=rest)
    return simulated.evaluate_plans(start, velocity, plan, scenario)


def _eval_ceiling(point: Point) -> dict[str, Any]:
    """Oracle and learned model, ideal and realistic, for every observation delay."""
    params, seed = point.params, point.seed
    scenario = world.DEFAULT_SCENARIO
    catches = simulated_catches(params["n"], seed, scenario)
    model = _train(
        catches.velocity, catches.tcp, seed, scenario, max_iterations=params["train_evaluations"]
    )
    start, velocity = _experiment_throws(seed, params["throws"], scenario, catches.velocity)
    enters = world.trajectory_enters_workspace(start, velocity, scenario)
    learned = _evaluate(model, start, velocity, scenario, enters=enters)
    result = learned.pop("_result")
    ideal = _oracle_counts(oracle.oracle_catches(start, velocity, scenario, mode="ideal"), enters)
    target = result.gripper  # where the autonomous mode put the gripper (NaN: out of play)
    q = np.full((len(target), 6), np.nan)
    ok = ~np.isnan(target[:, 0])
    if np.any(ok):
        q[ok] = kinematics.ik_position(target[ok], kinematics.HOME_Q)
    rows = []
    for delay in params["delays"]:
        real_oracle = oracle.oracle_catches(
            start, velocity, scenario, mode="realistic", observe_delay=delay
        )
        arrival = oracle.arrival_times(q, observe_delay=delay)
        caught, _ = oracle.static_gripper_catch(
            start, velocity, target, scenario, ready_time=arrival
        )
        from vrcatch_web import experiments

        grasps = int(caught.sum())
        rows.append(
            {
                "delay": delay,
                "oracle_realistic": _oracle_counts(real_oracle, enters),
                "learned_realistic": {
                    "grasps": grasps,
                    # the catches of throws that never enter the workspace: not in the interval
                    "grasps_of_unreachable": int((caught & ~enters).sum()),
                    "coverage": experiments.coverage(grasps, len(caught), int((~enters).sum())),
                    "median_arrival": float(np.nanmedian(arrival)) if np.any(ok) else math.nan,
                },
            }
        )
    return {
        "learned_ideal": _public(learned),
        "oracle_ideal": ideal,
        "delays": rows,
        "ramp_time": timing.DEFAULT_RAMP_TIME,
    }


# --------------------------------------------------------------------------- summaries and plots
def _reachable_grasps(result: dict[str, Any]) -> int:
    """The catches among a point's reachable throws: the successes of its Wilson interval.

    The paper's coverage, grasps / (throws - unreachable), also counts the catches of throws
    whose flight the workspace test calls unreachable (the 5 cm detection sphere reaches past
    the workspace), so it can pass 100 %, and a proportion's interval cannot.  Points record
    ``grasps_of_unreachable``; learner points stored before it have ``misses``, one per missed
    reachable throw.  Without either, the grasps (0 such catches assumed, as before)."""
    if "grasps_of_unreachable" in result:
        return int(result["grasps"]) - int(result["grasps_of_unreachable"])
    reach = int(result["throws"]) - int(result["unreachable"])
    if "misses" in result:
        return reach - sum(int(v) for v in result["misses"].values())
    grasps = int(result["grasps"])
    if grasps > reach:
        raise ValueError(
            f"a point caught {grasps} throws of which only {reach} enter the workspace, and it "
            "does not record how many of its catches were of the others (grasps_of_unreachable):"
            " it was computed by an older version; remove its file from DIR/points and rerun"
        )
    return grasps


def _mean(values: list[Any]) -> float:
    """The mean of a stored result's numbers over seeds; a NaN (stored as null: a point with
    no reachable throw, say) gives NaN, not an error."""
    return float(np.mean([math.nan if v is None else float(v) for v in values]))


def _check_distinct(what: str, values: list[Any]) -> None:
    """``ValueError`` when a value is given twice (its point would be counted as two seeds)."""
    seen: list[Any] = []
    for value in values:
        if value in seen:
            raise ValueError(f"{what}: {value!r} is given twice")
        seen.append(value)


def _pooled(results: list[dict[str, Any]]) -> dict[str, Any]:
    """Mean coverage over seeds (the paper's), the pooled coverage, and the Wilson interval of
    the pooled proportion of reachable throws caught (:func:`_reachable_grasps`)."""
    grasps = sum(int(r["grasps"]) for r in results)
    reach = sum(int(r["throws"]) - int(r["unreachable"]) for r in results)
    # a point with no reachable throw has no coverage (NaN, stored as null)
    cov = [math.nan if r["coverage"] is None else float(r["coverage"]) for r in results]
    entering = sum(_reachable_grasps(r) for r in results)
    lo, hi = wilson_interval(entering, reach)
    finite = [i for i, c in enumerate(cov) if math.isfinite(c)]
    worst = results[min(finite, key=lambda i: cov[i]) if finite else 0]
    worst_lo, worst_hi = wilson_interval(
        _reachable_grasps(worst), int(worst["throws"]) - int(worst["unreachable"])
    )
    return {
        "seeds": len(results),
        "mean": float(np.mean(cov)),
        "std": float(np.std(cov, ddof=1)) if len(cov) > 1 else 0.0,
        "min": float(np.min(cov)),
        # the worst seed's own Wilson 95 % interval (its catches of its reachable throws)
        "min_wilson_low": worst_lo,
        "min_wilson_high": worst_hi,
        "max": float(np.max(cov)),
        "pooled": grasps / reach if reach else math.nan,
        # what the interval is of: the pooled coverage counts the catches of throws that never
        # enter the workspace too (so it may lie above the interval; multiseed's name)
        "interval_proportion": entering / reach if reach else math.nan,
        "wilson_low": lo,
        "wilson_high": hi,
        "seeds_at_target": int(sum(c >= TARGET_COVERAGE for c in cov)),
    }


def _smallest(rows: list[dict[str, Any]], key: str, value_key: str) -> Any:
    for row in sorted(rows, key=lambda r: r[key]):
        if row[value_key] >= TARGET_COVERAGE:
            return row[key]
    return None


def _sweep_rows(
    pairs: list[tuple[Point, dict[str, Any]]], key: str, extra: Callable | None = None
) -> list[dict[str, Any]]:
    groups: dict[Any, list[dict[str, Any]]] = {}
    caught: dict[Any, int] = {}  # the operator's catches (each point's n), pooled per value
    for point, result in pairs:
        groups.setdefault(point.params[key], []).append(result)
        caught[point.params[key]] = caught.get(point.params[key], 0) + int(point.params["n"])
    rows = []
    for value in sorted(groups):
        results = groups[value]
        row = {key: value, **_pooled(results)}
        row["eqma_m"] = _mean([r["eqma_m"] for r in results])
        row["demo_ratio"] = _mean([r["demo_ratio"] for r in results])
        # the operator's catch ratio is a proportion too: its pooled Wilson interval
        demo_low, demo_high = wilson_interval(
            caught[value], sum(int(r["demo_throws"]) for r in results)
        )
        row["demo_wilson_low"], row["demo_wilson_high"] = demo_low, demo_high
        if "fraction_of_oracle" in results[0]:
            row["oracle_coverage"] = _mean([r["oracle"]["coverage"] for r in results])
            row["fraction_of_oracle"] = _mean([r["fraction_of_oracle"] for r in results])
        if "physics" in results[0]:  # --physics mujoco: the physical catches, pooled alike
            physical = _pooled([r["physics"] for r in results])
            row["physical"] = {
                k: physical[k] for k in ("mean", "pooled", "wilson_low", "wilson_high")
            }
        if extra is not None:
            row.update(extra(results))
        rows.append(row)
    return rows


def _summarize_min_demos(pairs, options) -> dict[str, Any]:
    if "learner" in pairs[0][0].params:
        return _summarize_learners(pairs)
    rows = _sweep_rows(pairs, "n")
    return {
        "rows": rows,
        "smallest_n_wilson_low_90": _smallest(rows, "n", "wilson_low"),
        "smallest_n_mean_90": _smallest(rows, "n", "mean"),
        "paper": PAPER_EXPERIMENT2,
    }


def _summarize_variable_start(pairs, options) -> dict[str, Any]:
    rows = _sweep_rows(pairs, "n")
    return {
        "rows": rows,
        "smallest_n_wilson_low_90": _smallest(rows, "n", "wilson_low"),
        "smallest_n_mean_90": _smallest(rows, "n", "mean"),
        "paper_estimates": PAPER_SHANNON_ESTIMATES,
        "start_box": [START_BOX[0].tolist(), START_BOX[1].tolist()],
    }


def _summarize_sphere(pairs, options) -> dict[str, Any]:
    return {"rows": _sweep_rows(pairs, "detection_radius")}


def _summarize_sampling(pairs, options) -> dict[str, Any]:
    groups: dict[tuple[str, int], list[dict[str, Any]]] = {}
    for point, result in pairs:
        for entry in result["curve"]:
            groups.setdefault((point.params["strategy"], entry["n"]), []).append(entry)
    rows = []
    for (strategy, n), results in sorted(groups.items()):
        row = {"strategy": strategy, "n": n, **_pooled(results)}
        if "demo_throws" in results[0]:
            row["demo_throws"] = _mean([r["demo_throws"] for r in results])
        rows.append(row)
    smallest = {}
    for strategy in sorted({r["strategy"] for r in rows}):
        smallest[strategy] = _smallest(
            [r for r in rows if r["strategy"] == strategy], "n", "wilson_low"
        )
    return {"rows": rows, "smallest_n_wilson_low_90": smallest}


def _summarize_ceiling(pairs, options) -> dict[str, Any]:
    results = [r for _, r in pairs]
    by_delay: dict[float, dict[str, list[dict[str, Any]]]] = {}
    for r in results:
        for row in r["delays"]:
            slot = by_delay.setdefault(row["delay"], {"oracle": [], "learned": []})
            slot["oracle"].append(row["oracle_realistic"])
            slot["learned"].append(row["learned_realistic"])
    learned_ideal = _pooled([r["learned_ideal"] for r in results])
    oracle_ideal = _pooled([r["oracle_ideal"] for r in results])
    reach = [
        int(r["learned_ideal"]["throws"]) - int(r["learned_ideal"]["unreachable"]) for r in results
    ]
    rows = [
        {"series": "oracle", "mode": "ideal", "delay": None, **oracle_ideal},
        {
            "series": "learned",
            "mode": "ideal",
            "delay": None,
            **learned_ideal,
            "fraction_of_oracle": learned_ideal["mean"] / oracle_ideal["mean"],
        },
    ]
    for delay in sorted(by_delay):
        slot = by_delay[delay]
        o = _pooled(slot["oracle"])
        learned = [
            dict(x, throws=n, unreachable=0) for x, n in zip(slot["learned"], reach, strict=True)
        ]
        m = _pooled(learned)
        rows.append({"series": "oracle", "mode": "realistic", "delay": delay, **o})
        rows.append(
            {
                "series": "learned",
                "mode": "realistic",
                "delay": delay,
                **m,
                "fraction_of_oracle": m["mean"] / o["mean"] if o["mean"] else math.nan,
                "median_arrival": float(np.nanmean([x["median_arrival"] for x in slot["learned"]])),
            }
        )
    return {"rows": rows, "ramp_time": timing.DEFAULT_RAMP_TIME}


def _learner_rows(pairs: list[tuple[Point, dict[str, Any]]]) -> list[dict[str, Any]]:
    """One row per (learner, sampling, N): the pooled coverage, its spread over seeds, the
    oracle's, the demonstration throws and the misses by kind."""
    groups: dict[tuple[str, str, int], list[dict[str, Any]]] = {}
    for point, result in pairs:
        key = (result["learner"], result["sampling"], int(point.params["n"]))
        groups.setdefault(key, []).append(result)
    rows = []
    for (learner, sampling, n), results in sorted(groups.items()):
        row = {"learner": learner, "sampling": sampling, "n": n, **_pooled(results)}
        row["oracle_coverage"] = _mean([r["oracle"]["coverage"] for r in results])
        row["fraction_of_oracle"] = _mean([r["fraction_of_oracle"] for r in results])
        row["demo_throws"] = _mean([r["demo_throws"] for r in results])
        row["eqma_m"] = _mean([r["eqma_m"] for r in results])
        row["misses"] = {k: int(sum(r["misses"][k] for r in results)) for k in MISS_KINDS}
        rows.append(row)
    return rows


def _ranking(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The (learner, sampling) pairs by the smallest N whose pooled Wilson lower bound reaches
    90 % (none: last), then by the mean coverage at the largest N they share."""
    pairs: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for row in rows:
        pairs.setdefault((row["learner"], row["sampling"]), []).append(row)
    ranked = []
    for (learner, sampling), part in pairs.items():
        by_n = {r["n"]: r for r in part}
        smallest = _smallest(part, "n", "wilson_low")
        ranked.append(
            {
                "learner": learner,
                "sampling": sampling,
                "smallest_n_wilson_low_90": smallest,
                "smallest_n_mean_90": _smallest(part, "n", "mean"),
                "demo_throws_at_smallest": by_n[smallest]["demo_throws"] if smallest else None,
                "mean_by_n": {str(n): by_n[n]["mean"] for n in sorted(by_n)},
            }
        )
    largest = max(r["n"] for r in rows)
    ranked.sort(
        key=lambda r: (
            r["smallest_n_wilson_low_90"] is None,
            r["smallest_n_wilson_low_90"] or 0,
            -r["mean_by_n"].get(str(largest), 0.0),
        )
    )
    return ranked


def _miss_maps(
    pairs: list[tuple[Point, dict[str, Any]]], learner: str, sampling: str
) -> dict[str, Any]:
    """The missed Experiment-2 throws of one (learner, sampling) pair at :data:`MISS_DETAIL_NS`,
    pooled over seeds: counts by kind and the throws (vx, vy, vz, kind index)."""
    maps: dict[str, Any] = {}
    for n in MISS_DETAIL_NS:
        throws = [
            row
            for point, result in pairs
            if result["learner"] == learner
            and result["sampling"] == sampling
            and point.params["n"] == n
            for row in result.get("missed_throws", [])
        ]
        if throws:
            kinds = [MISS_KINDS[int(t[3])] for t in throws]
            maps[str(n)] = {
                "counts": {k: kinds.count(k) for k in MISS_KINDS},
                "throws": throws,
            }
    return {"learner": learner, "sampling": sampling, "kinds": list(MISS_KINDS), "by_n": maps}


def _summarize_learners(pairs: list[tuple[Point, dict[str, Any]]]) -> dict[str, Any]:
    rows = _learner_rows(pairs)
    ranking = _ranking(rows)
    best = ranking[0]
    return {
        "rows": rows,
        "ranking": ranking,
        "smallest_n_wilson_low_90": {
            f"{r['learner']}/{r['sampling']}": r["smallest_n_wilson_low_90"] for r in ranking
        },
        "misses": _miss_maps(pairs, best["learner"], best["sampling"]),
        "uses_physics": False,
        "paper": PAPER_EXPERIMENT2,
    }


def _plot_learners(summary: dict[str, Any], path: Path) -> None:
    """:func:`learners_figure` saved to ``path``; then the misses of the best pair over the
    velocity box beside it (``*-misses.png``)."""
    plt, fig = learners_figure(summary)
    files.save_figure(fig, path)
    plt.close(fig)
    _plot_misses(summary["misses"], path.with_name(path.stem + "-misses.png"))


def learners_figure(summary: dict[str, Any]) -> tuple[Any, Any]:
    """Every (learner, sampling) pair of a learners' ``min-demos`` summary on one plot (colour
    and marker: the learner; line: the sampling), the oracle's mean beside, with Wilson 95 %
    bands.  The legends stand to the right of the axes, one for the learners and one for the
    samplings, so that no curve is hidden behind them (24 pairs do not fit a legend inside).
    Returns ``(pyplot, figure)``."""
    from matplotlib.lines import Line2D

    from vrcatch_web.learners import LEARNER_LABELS, LEARNERS

    plt, fig, ax = _figure()
    if getattr(_figure_override, "value", None) is None:
        fig.set_size_inches(10.0, 5.6)  # room for the legends beside the axes
    rows = summary["rows"]
    styles = dict(zip(SAMPLINGS, ("-", "--", ":", "-."), strict=True))
    markers = dict(zip(LEARNERS, "os^Dvx", strict=True))
    samplings = sorted({r["sampling"] for r in rows}, key=SAMPLINGS.index)
    learners = [name for name in LEARNERS if any(r["learner"] == name for r in rows)]
    for learner in learners:
        colour = f"C{LEARNERS.index(learner)}"
        for sampling in samplings:
            part = [r for r in rows if r["learner"] == learner and r["sampling"] == sampling]
            if part:
                line = _band(ax, [r["n"] for r in part], part, "_nolegend_", markers[learner])
                line.set_color(colour)
                line.set_linestyle(styles[sampling])
                ax.collections[-1].set_color(colour)
    ns = sorted({r["n"] for r in rows})
    oracle = [np.mean([r["oracle_coverage"] for r in rows if r["n"] == n]) for n in ns]
    ax.plot(ns, oracle, "k-", lw=2, alpha=0.5)
    _trials_axis(ax, ns)
    ax.text(0.01, 0.01, "bands: Wilson 95 % (pooled)", transform=ax.transAxes, fontsize=7)
    handles = [
        Line2D(
            [], [], color=f"C{LEARNERS.index(name)}", marker=markers[name],
            label=LEARNER_LABELS[name],
        )
        for name in learners
    ]  # fmt: skip
    handles += [
        Line2D([], [], color="k", lw=2, alpha=0.5, label="oracle (uses physics: upper reference)"),
        Line2D([], [], color="grey", ls="--", lw=1, label=f"{TARGET_COVERAGE * 100:.0f} %"),
    ]
    legends = [
        ax.legend(
            handles=handles, title="learner", fontsize=7, title_fontsize=8,
            loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0,
        )
    ]  # fmt: skip
    if len(samplings) > 1:
        ax.add_artist(legends[0])
        legends.append(
            ax.legend(
                handles=[Line2D([], [], color="grey", ls=styles[s], label=s) for s in samplings],
                title="throws (sampling)", fontsize=7, title_fontsize=8,
                loc="lower left", bbox_to_anchor=(1.01, 0.0), borderaxespad=0.0,
            )
        )  # fmt: skip
    _finish(plt, fig, ax, None, "Learners side by side", "demonstrated catches N", legend=False)
    # tight_layout does not make all the room legends beside the axes need: narrow the axes by
    # what the widest one overhangs the figure, so the legends end inside it
    renderer = fig.canvas.get_renderer()
    overhang = max(lg.get_window_extent(renderer).x1 for lg in legends) / fig.bbox.width - 0.99
    if overhang > 0:
        fig.subplots_adjust(right=fig.subplotpars.right - overhang)
    return plt, fig


def _plot_misses(misses: dict[str, Any], path: Path) -> None:
    """The missed throws of the best pair over the velocity box (vx-vz and vy-vz), by kind."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    by_n = misses["by_n"]
    if not by_n:
        return
    fig, axes = plt.subplots(len(by_n), 2, figsize=(8, 3.4 * len(by_n)), dpi=FIGURE_DPI)
    axes = np.atleast_2d(axes)
    labels = {
        "edge": "reachable only at the edge",
        "outside": "prediction outside the workspace (projected)",
        "off_trajectory": "prediction off the trajectory (> sphere)",
    }
    for row, (n, entry) in zip(axes, by_n.items(), strict=True):
        throws = np.asarray(entry["throws"], float)
        for k, kind in enumerate(misses["kinds"]):
            part = throws[throws[:, 3] == k]
            label = f"{labels[kind]}: {entry['counts'][kind]}"
            for ax, axis in zip(row, (0, 1), strict=True):
                ax.scatter(part[:, axis], part[:, 2], s=6, alpha=0.6, label=label, color=f"C{k}")
        low, high = world.DEFAULT_SCENARIO.velocity_min, world.DEFAULT_SCENARIO.velocity_max
        for ax, axis, name in zip(row, (0, 1), ("vx", "vy"), strict=True):
            ax.set_xlim(low[axis], high[axis])  # the whole velocity box
            ax.set_ylim(low[2], high[2])
            ax.set_xlabel(f"{name} (m/s)")
            ax.set_ylabel("vz (m/s)")
            ax.grid(alpha=0.3)
        row[0].set_title(f"{misses['learner']}/{misses['sampling']}, N = {n}", fontsize=9)
        row[1].legend(fontsize=7, loc="best")
    fig.suptitle("Where the misses are (Experiment 2, pooled over seeds)", fontsize=10)
    fig.tight_layout()
    files.save_figure(fig, path)
    plt.close(fig)


#: the plots' size (inches) and resolution; :func:`figure_size` changes them in one thread
FIGURE_SIZE, FIGURE_DPI = (7.0, 4.2), 110
_figure_override = threading.local()


@contextlib.contextmanager
def figure_size(size: tuple[float, float], dpi: int) -> Iterator[None]:
    """Draw this thread's study plots at ``size`` inches and ``dpi`` (the panel's Studies tab
    draws them at its own width, where the labels stay readable)."""
    if len(size) != 2 or min(size) <= 0 or dpi <= 0:
        raise ValueError(f"figure size must be two positive inches and dpi > 0, got {size}, {dpi}")
    previous = getattr(_figure_override, "value", None)
    _figure_override.value = (tuple(size), int(dpi))
    try:
        yield
    finally:
        _figure_override.value = previous


def _figure():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    size, dpi = getattr(_figure_override, "value", None) or (FIGURE_SIZE, FIGURE_DPI)
    fig, ax = plt.subplots(figsize=size, dpi=dpi)
    return plt, fig, ax


def _band(ax, x, rows, label, marker="o"):
    mean = [r["mean"] for r in rows]
    lo = [r["wilson_low"] for r in rows]
    hi = [r["wilson_high"] for r in rows]
    line = ax.plot(x, mean, marker=marker, label=label)[0]
    ax.fill_between(x, lo, hi, color=line.get_color(), alpha=0.2)
    return line


def _trials_axis(ax, values: Sequence[float]) -> None:
    """A log axis of trials ticked at the values themselves, in plain numbers (1,000 not 10^3)."""
    from matplotlib.ticker import FuncFormatter, NullFormatter

    ax.set_xscale("log")
    ax.set_xticks(sorted(set(values)))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _: f"{x:,.0f}"))
    ax.xaxis.set_minor_formatter(NullFormatter())


def _finish(
    plt,
    fig,
    ax,
    path: Path | None,
    title: str,
    xlabel: str,
    ylabel: str = "coverage (Experiment 2)",
    *,
    legend: bool = True,
) -> None:
    """The 90 % line, the titles, the grid and (``legend``) a legend of the labelled lines;
    the figure is saved to ``path`` and closed, or left open when ``path`` is None."""
    ax.axhline(TARGET_COVERAGE, color="grey", ls="--", lw=1, label="90 %")
    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    if legend:
        ax.legend(fontsize=8)
    fig.tight_layout()
    if path is not None:
        files.save_figure(fig, path)
        plt.close(fig)


def _plot_min_demos(summary, path: Path) -> None:
    if "ranking" in summary:
        _plot_learners(summary, path)
        return
    plt, fig, ax = _figure()
    rows = summary["rows"]
    _band(ax, [r["n"] for r in rows], rows, "mean, Wilson 95 % (pooled)")
    # a summary written before the rows carried the worst seed's interval has markers only
    worst = np.array(
        [[r["min"], r.get("min_wilson_low", r["min"]), r.get("min_wilson_high", r["min"])]
         for r in rows]
    )  # fmt: skip
    ax.errorbar(
        [r["n"] for r in rows],
        worst[:, 0],
        yerr=[worst[:, 0] - worst[:, 1], worst[:, 2] - worst[:, 0]],
        fmt="v",
        ms=4,
        capsize=2,
        color="grey",
        label="worst seed, its Wilson 95 %",
    )
    ax.plot(
        list(PAPER_EXPERIMENT2),
        list(PAPER_EXPERIMENT2.values()),
        "r*",
        ms=10,
        label="paper (Tables 3, 5)",
    )
    _trials_axis(ax, [r["n"] for r in rows])
    _finish(plt, fig, ax, path, "Coverage against the number of trials", "trials N")


def _plot_variable_start(summary, path: Path) -> None:
    plt, fig, ax = _figure()
    rows = summary["rows"]
    _band(ax, [r["n"] for r in rows], rows, "6 inputs, variable start: mean, Wilson 95 %")
    ax.axvspan(2500, 10000, color="orange", alpha=0.15, label="paper's estimate 2,500-10,000")
    _trials_axis(ax, [r["n"] for r in rows] + [10000])
    _finish(plt, fig, ax, path, "C1 lifted: coverage against trials", "trials N")


def _plot_sphere(summary, path: Path) -> None:
    plt, fig, ax = _figure()
    rows = summary["rows"]
    x = [1000 * r["detection_radius"] for r in rows]
    _band(ax, x, rows, "learned (100 trials): mean, Wilson 95 %")
    ratio = [r["demo_ratio"] for r in rows]
    line = ax.plot(x, ratio, "s--", label="operator catch ratio, Wilson 95 % (pooled)")[0]
    if all("demo_wilson_low" in r for r in rows):  # summaries written before the interval
        low, high = [r["demo_wilson_low"] for r in rows], [r["demo_wilson_high"] for r in rows]
        ax.fill_between(x, low, high, color=line.get_color(), alpha=0.2)
    _finish(
        plt,
        fig,
        ax,
        path,
        "Detection-sphere sensitivity",
        "detection radius (mm)",
        "coverage (Exp. 2) / operator catch ratio",
    )


def _plot_sampling(summary, path: Path) -> None:
    plt, fig, ax = _figure()
    rows = summary["rows"]
    labels = {
        "random": ("random", "o"),
        "sobol": ("Sobol design, nearest catch", "s"),
        "lhs": ("Latin hypercube, nearest catch", "^"),
        "active": ("active (query by committee)", "D"),
    }
    for strategy, (label, marker) in labels.items():
        part = [r for r in rows if r["strategy"] == strategy]
        if part:
            _band(ax, [r["n"] for r in part], part, label, marker)
    _trials_axis(ax, [r["n"] for r in rows])
    ax.text(0.01, 0.01, "bands: Wilson 95 % (pooled)", transform=ax.transAxes, fontsize=7)
    _finish(plt, fig, ax, path, "Choosing the learning set", "trials N")


def _plot_ceiling(summary, path: Path) -> None:
    plt, fig, ax = _figure()
    rows = summary["rows"]
    real = [r for r in rows if r["mode"] == "realistic"]
    for series, marker in (("oracle", "o"), ("learned", "s")):
        part = [r for r in real if r["series"] == series]
        _band(ax, [r["delay"] for r in part], part, f"{series}, realistic timing", marker)
        ideal = next(r for r in rows if r["series"] == series and r["mode"] == "ideal")
        color = "C0" if series == "oracle" else "C1"
        ax.axhline(
            ideal["mean"],
            lw=4,
            alpha=0.3,  # a wide pale line, so the 90 % line stays visible on top of it
            color=color,
            label=f"{series}, ideal ({ideal['mean']:.1%}, "
            f"Wilson {ideal['wilson_low']:.1%}-{ideal['wilson_high']:.1%})",
        )
        ax.axhspan(ideal["wilson_low"], ideal["wilson_high"], color=color, alpha=0.12)
    _finish(
        plt,
        fig,
        ax,
        path,
        "Ceiling: ideal vs realistic arm timing",
        "observation delay after launch (s)",
    )


# --------------------------------------------------------------------------- study registry
@dataclass(frozen=True)
class Point:
    """One evaluation of a study: its parameters (JSON values) and seed."""

    study: str
    params: dict[str, Any]
    seed: int

    @property
    def key(self) -> str:
        """A file-safe name unique to the point."""
        parts = [self.study]
        for name in sorted(self.params):
            value = self.params[name]
            if isinstance(value, list):
                value = "-".join(map(str, value))
            parts.append(f"{name}={value}")
        parts.append(f"seed={self.seed}")
        return re.sub(r"[^A-Za-z0-9_.=+-]", "_", "__".join(parts))

    def to_dict(self) -> dict[str, Any]:
        return {"study": self.study, "params": self.params, "seed": self.seed}


@dataclass(frozen=True)
class Study:
    """A study: how to lay out its points, evaluate one, summarise them and plot."""

    name: str
    title: str
    default_seeds: int
    defaults: dict[str, Any]
    sweep: tuple[str, str] | None  # (option listing the values, the point's parameter), if any
    evaluate: Callable[[Point], dict[str, Any]]
    summarize: Callable[..., dict[str, Any]]
    plot: Callable[[dict[str, Any], Path], None]
    description: str = ""
    #: (option listing values, the point's parameter) crossed with the sweep; an empty list
    #: leaves the parameter out of the points (so the points of a run without it keep their keys)
    crossed: tuple[tuple[str, str], ...] = ()

    def points(self, seeds: int, options: dict[str, Any] | None = None) -> list[Point]:
        """Every point for ``seeds`` seeds (0..seeds-1), with ``options`` over the defaults.

        ``options["physics"]`` (:data:`~vrcatch_web.defaults.PHYSICS_MODES`, default the paper's)
        ``"mujoco"`` also runs each point's Experiment-2 throws through MuJoCo (the studies of
        :data:`PHYSICS_STUDIES`, not the learners side by side); it is a parameter of those
        points only, so the points of a paper run keep their keys."""
        options = dict(options or {})
        physics = options.pop("physics", DEFAULT_PHYSICS)
        if physics not in PHYSICS_MODES:
            raise ValueError(
                f"study {self.name}: physics must be one of {list(PHYSICS_MODES)}, got {physics!r}"
            )
        if physics != DEFAULT_PHYSICS and (
            self.name not in PHYSICS_STUDIES or options.get("learners")
        ):
            raise ValueError(
                f"study {self.name}: physics {physics!r} is for the studies "
                f"{', '.join(PHYSICS_STUDIES)} (the paper's network, not --learner)"
            )
        points = self._points(seeds, options)
        if physics == DEFAULT_PHYSICS:
            return points
        return [Point(p.study, {**p.params, "physics": physics}, p.seed) for p in points]

    def _check_swept(self, values_key: str, values: list[Any]) -> None:
        """``ValueError`` for a swept value unlike the defaults': a count (``ns``, ``sizes``)
        is a whole number >= 1, a length (``detection_radii``) a finite number > 0, a name
        (``strategies``) one of the defaults'."""
        defaults = self.defaults[values_key]
        kinds = {type(v) for v in defaults}
        for value in values:
            number = isinstance(value, int | float) and not isinstance(value, bool)
            if kinds == {int}:  # (5.0 is no count: the point's training refused it, later)
                ok, want = isinstance(value, int) and number and value >= 1, "whole numbers >= 1"
            elif kinds <= {int, float} and min(defaults) == 0:  # a delay: 0 is one
                ok = number and math.isfinite(value) and value >= 0
                want = "finite numbers >= 0"
            elif kinds <= {int, float}:
                ok = number and math.isfinite(value) and value > 0
                want = "finite numbers > 0"
            else:
                ok, want = value in defaults, f"some of {', '.join(map(str, defaults))}"
            if not ok:
                raise ValueError(f"study {self.name}: {values_key} must be {want}, got {value!r}")
        _check_distinct(f"study {self.name}: {values_key}", values)

    def _points(self, seeds: int, options: dict[str, Any]) -> list[Point]:
        opts = dict(self.defaults)
        unknown = set(options or {}) - set(opts)
        if unknown:
            raise ValueError(f"study {self.name}: unknown option(s) {sorted(unknown)}")
        opts.update(options or {})
        if seeds < 1:
            raise ValueError(f"seeds must be >= 1, got {seeds}")
        if self.sweep is None:  # (the ceiling's delays: each point evaluates them all)
            for key, default in self.defaults.items():
                given = opts[key]
                if isinstance(default, list) and given is not default:
                    if not isinstance(given, list) or not given:
                        raise ValueError(f"study {self.name}: {key} must be a non-empty list")
                    self._check_swept(key, given)
            return [Point(self.name, opts, s) for s in range(seeds)]
        grids: list[dict[str, Any]] = [{}]
        for list_key, param in self.crossed:
            options_list = opts.pop(list_key)
            if not isinstance(options_list, list):
                raise ValueError(f"study {self.name}: {list_key} must be a list")
            _check_distinct(f"study {self.name}: {list_key}", options_list)
            if options_list:
                grids = [{**g, param: v} for g in grids for v in options_list]
        values_key, param = self.sweep
        values = opts.pop(values_key)
        if not isinstance(values, list) or not values:
            raise ValueError(f"study {self.name}: {values_key} must be a non-empty list")
        self._check_swept(values_key, values)
        return [
            Point(self.name, {**opts, **grid, param: v}, s)
            for grid in grids
            for v in values
            for s in range(seeds)
        ]


#: the studies ``physics = "mujoco"`` can run (those whose points are the paper's network on
#: Experiment 2's throws: :func:`_learned_point`)
PHYSICS_STUDIES: tuple[str, ...] = ("min-demos", "variable-start", "sphere")

STUDIES: dict[str, Study] = {
    s.name: s
    for s in (
        Study(
            "min-demos",
            "Minimum number of demonstrations",
            10,
            {
                "ns": [5, 10, 20, 30, 50, 100, 200],
                "throws": 1000,
                "train_evaluations": TRAIN_EVALUATIONS,
                "learners": [],
                "samplings": [],
            },
            ("ns", "n"),
            _eval_min_demos,
            _summarize_min_demos,
            _plot_min_demos,
            "coverage of Experiment 2 against the number of trials N",
            (("learners", "learner"), ("samplings", "sampling")),
        ),
        Study(
            "sampling",
            "Random, equally distributed and active learning sets",
            5,
            {
                "strategies": ["random", "sobol", "lhs", "active"],
                "sizes": [10, 20, 30, 50, 100],
                "pool": 600,
                "throws": 1000,
                "train_evaluations": TRAIN_EVALUATIONS,
                "ensemble": 4,
                "batch": 5,
                "candidates": 300,
            },
            ("strategies", "strategy"),
            _eval_sampling,
            _summarize_sampling,
            _plot_sampling,
            "coverage against N for four ways of choosing the learning set",
        ),
        Study(
            "variable-start",
            "Variable start position (C1 lifted, 6 inputs)",
            3,
            {
                "ns": [50, 100, 200, 500, 1000, 2500],
                "throws": 1000,
                "train_evaluations": TRAIN_EVALUATIONS,
            },
            ("ns", "n"),
            _eval_variable_start,
            _summarize_variable_start,
            _plot_variable_start,
            "trials needed for 90 % with 6 inputs, against the paper's 2,500-10,000",
        ),
        Study(
            "sphere",
            "Detection-sphere radius",
            5,
            {
                "detection_radii": [0.02, 0.03, 0.04, 0.05, 0.075, 0.1],
                "n": 100,
                "throws": 1000,
                "train_evaluations": TRAIN_EVALUATIONS,
            },
            ("detection_radii", "detection_radius"),
            _eval_sphere,
            _summarize_sphere,
            _plot_sphere,
            "coverage against the detection-sphere radius (100 trials)",
        ),
        Study(
            "ceiling",
            "Oracle ceiling, ideal vs realistic arm timing",
            10,
            {
                "n": 100,
                "throws": 1000,
                "train_evaluations": TRAIN_EVALUATIONS,
                "delays": [0.0, 0.1, 0.2, 0.3, 0.4],
            },
            None,
            _eval_ceiling,
            _summarize_ceiling,
            _plot_ceiling,
            "oracle and learned coverage, ideal and realistic timing, against observation delay",
        ),
    )
}


# --------------------------------------------------------------------------- the runner
@dataclass
class StudyResult:
    """What :func:`run_study` wrote: the summary and the files."""

    study: str
    summary: dict[str, Any]
    points: list[tuple[Point, dict[str, Any]]]
    computed: int
    reused: int
    seconds: float
    files: dict[str, Path] = field(default_factory=dict)
    #: the point files found but not reused, each with why (they were computed again)
    not_reused: list[str] = field(default_factory=list)


def _point_path(out_dir: Path, point: Point) -> Path:
    return out_dir / "points" / f"{point.key}.json"


def _result_digest(result: Any) -> str:
    """The SHA-256 of a stored result's canonical JSON (what a point file carries to be
    trusted on a rerun)."""
    text = json.dumps(result, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()


def point_context() -> dict[str, Any]:
    """What every point is computed in beside its parameters: the packaged scenario and the
    simulated operator's parameters (a point file made under others is not reused)."""
    from vrcatch_web.inputs import simulated

    return json.loads(
        json.dumps(
            {
                "scenario": world.DEFAULT_SCENARIO.to_dict(),
                "operator_params": simulated.DEFAULT_PARAMS.to_dict(),
            }
        )
    )


def _load_point(path: Path, point: Point) -> tuple[dict[str, Any] | None, str]:
    """The stored result of ``point`` and "", or None and why it is not reused ("" when the
    file is absent): unreadable, for another point, made in another :func:`point_context`,
    or a result that is not the one written (its digest; files written before the digest, or
    before the context, are trusted as they were)."""
    if not path.exists():
        return None, ""
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError, UnicodeDecodeError, RecursionError) as exc:
        return None, f"{path}: unreadable ({exc})"
    if not isinstance(data, dict) or data.get("format") != POINT_FORMAT:
        return None, f"{path}: not a point file of this version"
    if data.get("point") != json.loads(json.dumps(point.to_dict())):
        return None, f"{path}: for another point"
    here = point_context()
    if "context" in data and data["context"] != here:
        there = data["context"] if isinstance(data["context"], dict) else {}
        changed = [
            f"{part}.{key}"
            for part in here
            for key in sorted(set(here[part]) | set(there.get(part) or {}))
            if here[part].get(key) != (there.get(part) or {}).get(key)
        ]
        return None, f"{path}: made with another {', '.join(changed) or 'context'}"
    result = data.get("result")
    if not isinstance(result, dict):
        return None, f"{path}: has no result"
    if "sha256" in data and data["sha256"] != _result_digest(result):
        return None, f"{path}: its result is not the one written (changed or damaged)"
    return result, ""


def _clean(value: Any) -> Any:
    """JSON-safe copy: numpy scalars to Python, NaN/inf to None."""
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def plottable(summary: dict[str, Any]) -> dict[str, Any]:
    """A stored summary (``NAME.json``, null for NaN) with its rows' nulls NaN again, as the
    plots take them (the run plots the summary before it is cleaned)."""

    def numbers(value: Any) -> Any:
        if isinstance(value, dict):
            return {k: numbers(v) for k, v in value.items()}
        if isinstance(value, list):
            return [numbers(v) for v in value]
        return math.nan if value is None else value

    return {**summary, "rows": numbers(summary["rows"])}


def _store_point(path: Path, point: Point, result: dict[str, Any], seconds: float) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    cleaned = _clean(result)
    payload = {
        "format": POINT_FORMAT,
        "point": point.to_dict(),
        "context": point_context(),
        "seconds": seconds,
        "result": cleaned,
        "sha256": _result_digest(cleaned),
    }
    files.write_json_atomic(path, payload, indent=1)


#: the thread-count variables a worker sets to 1 (OpenMP: torch's intra-op pool; the BLASes)
WORKER_THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def _worker_init() -> None:
    """One torch thread in a worker process (the points run side by side), without importing
    torch: only fast-mode training uses it, and its import takes seconds.  torch imported later
    in this process reads ``OMP_NUM_THREADS``; one already imported is set directly."""
    for name in WORKER_THREAD_VARIABLES:
        os.environ[name] = "1"
    torch = sys.modules.get("torch")
    if torch is not None:
        torch.set_num_threads(1)


def _run_point(
    point_dict: dict[str, Any], stream: tuple[str, int, StreamCatches] | None = None
) -> tuple[dict[str, Any], dict[str, Any], float]:
    """A point task; ``stream`` (sampling, seed, catches) computed beforehand is installed
    first (:func:`install_stream`), so the point does not compute it again."""
    point = Point(point_dict["study"], point_dict["params"], point_dict["seed"])
    if stream is not None:
        install_stream(*stream)
    started = time.perf_counter()
    result = _clean(STUDIES[point.study].evaluate(point))
    return point_dict, result, time.perf_counter() - started


def _in_worker(task: Callable[..., Any], *args: Any) -> Any:
    """``task(*args)`` in a joblib worker (loky, dask, ray): one thread, as in the pool's."""
    _worker_init()
    return task(*args)


PointOutput = tuple[dict[str, Any], dict[str, Any], float]


def _pool_outputs(task: Callable[..., Any], todo: Sequence[tuple], jobs: int) -> Iterator[Any]:
    """``task(*args)`` for every ``args`` of ``todo``, the outputs as they finish, on a
    ``ProcessPoolExecutor`` (backend ``"pool"``: the runner before joblib, the benchmarks'
    baseline).  Closing the iterator cancels the tasks not started and waits for the running
    ones."""
    context = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(jobs, mp_context=context, initializer=_worker_init)
    try:
        for future in as_completed([pool.submit(task, *args) for args in todo]):
            yield future.result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


@contextlib.contextmanager
def _joblib_backend(backend: str, scheduler: str | None) -> Iterator[None]:
    """joblib's ``parallel_config`` for ``backend``: loky with one BLAS/OpenMP thread per worker;
    dask on a ``distributed.Client`` of ``scheduler`` for the run; ray on ``scheduler`` (or a
    local Ray).  A backend whose package is missing is a ValueError naming the package."""
    import joblib

    if backend == "loky":
        with joblib.parallel_config(backend="loky", inner_max_num_threads=1):
            yield
    elif backend == "dask":
        try:
            import distributed
        except ImportError as exc:
            raise ValueError(
                "backend 'dask' needs the distributed package: "
                "pip install 'vrcatch_web[cluster]' (or 'dask[distributed]')"
            ) from exc
        if scheduler is None:
            raise ValueError(
                "backend 'dask' needs scheduler, a dask scheduler's address (tcp://HOST:8786)"
            )
        try:
            client = distributed.Client(scheduler)
        except OSError as exc:
            raise ValueError(f"scheduler {scheduler!r}: cannot connect ({exc})") from exc
        with client, joblib.parallel_config(backend="dask", client=client):
            yield
    elif backend == "ray":
        try:
            import ray
            from ray.util.joblib import register_ray
        except ImportError as exc:
            raise ValueError(
                "backend 'ray' needs the ray package: pip install 'ray[default]'"
            ) from exc
        register_ray()
        if not ray.is_initialized():
            ray.init(address=scheduler)
        with joblib.parallel_config(backend="ray"):
            yield
    else:  # run_study checked the name
        raise AssertionError(backend)


def _joblib_outputs(
    task: Callable[..., Any],
    todo: Sequence[tuple],
    backend: str,
    jobs: int,
    scheduler: str | None,
) -> Iterator[Any]:
    """``task(*args)`` for every ``args`` of ``todo``, the outputs as they finish, through
    ``joblib.Parallel`` on ``backend`` (``jobs`` processes for loky; every worker of the cluster
    for dask and ray).  One call per joblib task, so each output reaches the caller when it
    finishes; closing the iterator aborts the rest."""
    import joblib

    with _joblib_backend(backend, scheduler):
        n_jobs = jobs if backend == "loky" else -1
        parallel = joblib.Parallel(n_jobs=n_jobs, batch_size=1, return_as="generator_unordered")
        outputs = parallel(joblib.delayed(_in_worker)(task, *args) for args in todo)
        try:
            for output in outputs:  # noqa: UP028 (`yield from` would close outputs outside the finally)
                yield output
        finally:
            with warnings.catch_warnings():  # joblib says that tasks were dropped: we stopped
                warnings.simplefilter("ignore", UserWarning)
                outputs.close()


def _stream_needs(points: Sequence[Point]) -> dict[tuple[str, int], int]:
    """(sampling, seed) -> the most catches a point of ``points`` takes from that stream, for
    the samplings whose streams are shared (:data:`SHARED_STREAM_SAMPLINGS`)."""
    needs: dict[tuple[str, int], int] = {}
    for p in points:
        sampling = p.params.get("sampling")
        if p.study == "min-demos" and "learner" in p.params and sampling in SHARED_STREAM_SAMPLINGS:
            key = (sampling, int(p.seed))
            needs[key] = max(needs.get(key, 0), int(p.params["n"]))
    return needs


def _shared_streams(
    todo: Sequence[Point],
    out_dir: Path,
    run: Callable[[Callable[..., Any], list[tuple]], Iterator[Any]],
    on_streams: Callable[[int, int], None] | None,
    stop_asked: Callable[[], bool],
) -> dict[tuple[str, int], StreamCatches]:
    """The shared streams the points ``todo`` need: read from ``DIR/streams/`` where a stored
    one is long enough, else computed as tasks of their own (``run``, as the points run) and
    stored the moment each finishes, so a stopped run keeps them.  ``on_streams(done, total)``
    after each."""
    needs = _stream_needs(todo)
    streams: dict[tuple[str, int], StreamCatches] = {}
    missing: list[tuple] = []
    for (sampling, seed), n in needs.items():
        stored = _load_stream(_stream_path(out_dir, sampling, seed), sampling, seed, n)
        if stored is None:
            missing.append((sampling, n, seed))
        else:
            streams[(sampling, seed)] = stored
    if on_streams is not None and needs:
        on_streams(len(streams), len(needs))
    if not missing:
        return streams
    outputs = run(_run_stream, missing)
    with contextlib.closing(outputs):
        for key, catches, seconds in outputs:
            _store_stream(_stream_path(out_dir, *key), *key, catches, seconds)
            streams[key] = catches
            if on_streams is not None:
                on_streams(len(streams), len(needs))
            if len(streams) < len(needs) and stop_asked():
                raise InterruptedError(
                    f"study stopped while computing its streams; {len(streams)} of "
                    f"{len(needs)} kept in {out_dir / 'streams'}"
                )
    return streams


def _stream_of(
    point: Point, streams: dict[tuple[str, int], StreamCatches]
) -> tuple[str, int, StreamCatches] | None:
    """The shared stream ``point`` takes its demonstrations from, if any."""
    key = (point.params.get("sampling"), int(point.seed))
    return (key[0], key[1], streams[key]) if key in streams else None


def run_study(
    name: str,
    out_dir: Path | str,
    *,
    seeds: int | None = None,
    jobs: int = 1,
    options: dict[str, Any] | None = None,
    on_progress: Callable[[int, int, Point | None], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    backend: str = DEFAULT_STUDY_BACKEND,
    scheduler: str | None = None,
    on_streams: Callable[[int, int], None] | None = None,
) -> StudyResult:
    """Run study ``name`` into ``out_dir``: evaluate the missing points, summarise, plot.

    Points already stored under ``out_dir/points/`` (same study, parameters and seed) are
    reused, so an interrupted run resumes.  The missing points go through ``joblib`` on
    ``backend`` (:data:`BACKENDS`): ``"loky"`` in ``jobs`` worker processes (``jobs == 1``, or a
    single point, runs here, in this process); ``"dask"`` on the workers of the dask scheduler
    at ``scheduler`` (``tcp://HOST:8786``; needs the ``cluster`` extra); ``"ray"`` on the Ray
    cluster at ``scheduler`` (a local one if None; needs ``ray``); ``"pool"`` on a
    ``ProcessPoolExecutor`` of ``jobs`` processes (the runner before joblib).  Every worker
    runs one torch thread.  Results do not depend on the backend.  ``on_progress(done, total,
    point)`` is called after each point (``point`` None for the initial call); ``should_stop()``,
    asked before the first point and after each, ends the run early (finished points are kept,
    the running ones are dropped) and raises ``InterruptedError``.  Writes ``<name>.json``,
    ``<name>.csv`` and ``<name>.png``.

    The GP-variance demonstrations (:data:`SHARED_STREAM_SAMPLINGS`) are one stream per seed;
    before the points, the streams they need run as tasks of their own on the same backend,
    are kept in ``DIR/streams/`` and are handed to the points (so no worker computes one
    again, and a rerun reads them).  ``on_streams(done, total)`` reports them.
    """
    if name not in STUDIES:
        raise ValueError(f"unknown study {name!r}; choose one of {', '.join(STUDIES)}")
    if isinstance(jobs, bool) or int(jobs) != jobs or jobs < 1:
        raise ValueError(f"jobs must be a positive integer, got {jobs!r}")
    if backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r}; choose one of {', '.join(BACKENDS)}")
    if scheduler is not None and backend not in ("dask", "ray"):
        raise ValueError(f"scheduler is for the dask and ray backends, not {backend!r}")
    study = STUDIES[name]
    # the options checked (the points laid out) before the folder is made: a refused run leaves
    # none behind
    points = study.points(study.default_seeds if seeds is None else int(seeds), options)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    with _study_lock(out_dir):  # one run writes a folder at a time
        started = time.perf_counter()
        results: dict[str, dict[str, Any]] = {}
        todo: list[Point] = []
        not_reused: list[str] = []
        for point in points:
            stored, why = _load_point(_point_path(out_dir, point), point)
            if stored is None:
                todo.append(point)
                if why:
                    not_reused.append(f"{why}: computed again")
                    log.warning("%s: computed again", why)
            else:
                results[point.key] = stored
        reused = len(results)
        total = len(points)
        if on_progress is not None:
            on_progress(reused, total, None)

        def stop_asked() -> bool:
            return len(results) < total and should_stop is not None and should_stop()

        if todo and stop_asked():
            raise InterruptedError(f"study {name} stopped; {len(results)} points kept")
        here = backend in ("loky", "pool") and (jobs == 1 or len(todo) <= 1)

        def run(task: Callable[..., Any], tasks: list[tuple]) -> Iterator[Any]:
            if here:
                return (task(*args) for args in tasks)  # here, one at a time
            if backend == "pool":
                return _pool_outputs(task, tasks, jobs)
            return _joblib_outputs(task, tasks, backend, jobs, scheduler)

        streams = _shared_streams(todo, out_dir, run, on_streams, stop_asked)
        by_key = {p.key: p for p in todo}
        point_tasks = [(p.to_dict(), _stream_of(p, streams)) for p in todo]
        outputs: Iterator[PointOutput] = run(_run_point, point_tasks)
        with contextlib.closing(outputs):
            for point_dict, result, seconds in outputs:
                point = by_key[
                    Point(point_dict["study"], point_dict["params"], point_dict["seed"]).key
                ]
                _store_point(_point_path(out_dir, point), point, result, seconds)
                results[point.key] = result
                if on_progress is not None:
                    on_progress(len(results), total, point)
                if stop_asked():
                    raise InterruptedError(f"study {name} stopped; {len(results)} points kept")
        pairs = [(p, results[p.key]) for p in points]
        summary = {
            "study": name,
            "title": study.title,
            "description": study.description,
            "seeds": points[-1].seed + 1,
            **study.summarize(pairs, options or {}),
        }
        # the files hold null for NaN (strict JSON); the plot takes the numbers, NaN left out
        files = _write_outputs(study, out_dir, _clean(summary), plotted=summary)
        summary = _clean(summary)
        return StudyResult(
            name,
            summary,
            pairs,
            len(todo),
            reused,
            time.perf_counter() - started,
            files,
            not_reused,
        )


@contextlib.contextmanager
def _study_lock(out_dir: Path) -> Iterator[None]:
    """Hold ``out_dir/.lock`` (``fcntl.flock``) while a run writes the folder; another run on
    it meanwhile is refused (``ValueError``): two would compute the same points and write a
    summary each, one over the other's."""
    lock_path = out_dir / ".lock"
    fd = os.open(lock_path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as exc:
        os.close(fd)
        if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
            raise ValueError(
                f"{out_dir}: another study run is writing this folder ({lock_path} is held); "
                "wait for it to finish, or give another --out"
            ) from None
        raise
    try:
        yield
    finally:
        os.close(fd)  # (closing the descriptor releases the lock)


def _flat(row: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in row.items():
        if isinstance(value, dict):
            out.update(_flat(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def _write_outputs(
    study: Study, out_dir: Path, summary: dict[str, Any], plotted: dict[str, Any]
) -> dict[str, Path]:
    """Write ``NAME.csv``, ``NAME.png`` and then ``NAME.json``, each whole; their paths."""
    paths = {
        "json": out_dir / f"{study.name}.json",
        "csv": out_dir / f"{study.name}.csv",
        "png": out_dir / f"{study.name}.png",
    }
    rows = [_flat(r) for r in summary["rows"]]
    columns: list[str] = []
    for row in rows:
        columns.extend(c for c in row if c not in columns)
    with files.atomic_open(paths["csv"], "w") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns)
        writer.writeheader()
        writer.writerows(rows)
    study.plot(plotted, paths["png"])
    # the summary last: the panel shows a study from it (its plot is drawn again from it), so a
    # run killed before the end leaves the last finished run's summary, not a new one beside
    # an old table and plot
    files.write_json_atomic(paths["json"], summary, indent=1)
    return paths


def table_rows(summary: dict[str, Any]) -> tuple[list[str], list[list[str]]]:
    """The summary's rows as (header, rows of strings) for a console or panel table."""
    rows = summary["rows"]
    skip = {"std", "min", "min_wilson_low", "min_wilson_high", "max", "seeds_at_target"}
    header: list[str] = []  # every row's keys: the ceiling's first row (the oracle) has fewer
    for row in rows:
        header.extend(k for k in _flat(row) if k not in skip and k not in header)

    def fmt(value: Any) -> str:
        if value is None:
            return "-"
        if isinstance(value, float):
            return f"{value:.3f}"
        return str(value)

    return header, [[fmt(_flat(r).get(k)) for k in header] for r in rows]
