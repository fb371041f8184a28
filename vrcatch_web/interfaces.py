"""Interfaces compared (issue 16): how the operator did with each input source.

The paper (section 5) plans to study how "the different kinds of workspace depending on the 3D
interface chosen" change the operator's performance.  From recorded sessions, per input source
(the scheme of each throw's ``input``: ``mouse``, ``patriot``, ``webxr``, ``simulated``,
``replay``; a WebXR throw also by the input that made it, :func:`source_of`), :func:`compare`
gives the catch ratio of the operator's throws with its Wilson 95 % interval (catches over the
throws whose flight enters the workspace, as the network's coverage counts them), and per throw the
reaction time, the hand's path length and peak speed, and the spread of the catch points of
similar throws.

The per-throw measures are batched numpy on the recorded series (:func:`hand_measures`,
:func:`similar_spread`), free of I/O; :func:`compare` reads the sessions.  With ``coverage``
each row also gives the task coverage of the paper's 3-8-3 network trained on that source's
catches (:func:`network_coverage`: ``learning.train`` with its default settings, faithful, on
a learning set of at most 100 of them, the paper's NI for its size; Experiment 2's new random throws read the default way,
grasps / (throws - unreachable)), with its Wilson 95 % interval.  :func:`table_rows` and
:func:`comparison_figure` are the table and the plot that ``sessions compare`` prints and the
panel's Compare tab shows.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vrcatch_web import sessions, world

#: the hand counts as moving (reacting to the throw) above this speed, m/s
REACTION_SPEED = 0.25
#: two throws are "similar" when their initial velocities differ by less than this, m/s
SIMILAR_VELOCITY = 0.5
#: Experiment 2's throws for each source's network (the paper's 1000, its seed)
COVERAGE_THROWS = 1000
COVERAGE_SEED = 2
#: the most catches a source's network learns from: the paper's largest learning set (100
#: trials, Tables 2-3), drawn by the split's seeded permutation; the default NI unit's summed
#: step leaves the data on much larger sets (docs/learning.md, docs/webxr.md)
COVERAGE_LEARNING_SET = 100
#: the table's columns, in the order :func:`table_rows` fills them
COLUMNS = (
    "source",
    "sessions",
    "throws",
    "caught",
    "ratio",
    "Wilson 95 %",
    "reaction s",
    "path m",
    "peak m/s",
    "spread m (pairs)",
)
#: the second table's columns (:func:`network_rows`): each source's network
NETWORK_COLUMNS = (
    "source",
    "catches",
    "learned",
    "coverage",
    "Wilson 95 %",
    "grasps / reachable",
)


def hand_measures(
    t: np.ndarray, hand: np.ndarray, time_scale: float = 1.0
) -> tuple[float, float, float]:
    """``(reaction time s, path length m, peak speed m/s)`` of one throw's hand series.

    ``t`` (T,) flight seconds after launch, ``hand`` (T, 3) robot frame with NaN rows where
    there was no sample (skipped); ``time_scale`` the throw's (flight seconds per second of
    the operator's clock: the mouse's default is 0.5), so that the reaction time and the
    speed are in the operator's seconds, and sources recorded at other scales compare.  The
    reaction time is the first time the speed exceeds :data:`REACTION_SPEED` (NaN if it never
    does); with fewer than two samples all three are NaN.  The speed leaves out a last step
    shorter than the others: a catch's sample, part of a tick (recorded before 18 Dec 2026
    with the hand where it was at the tick's end, which made a speed of up to 1/fraction
    times the hand's).
    """
    t = np.asarray(t, dtype=float)
    hand = np.asarray(hand, dtype=float)
    if t.ndim != 1 or hand.shape != (t.size, 3):
        raise ValueError(f"t must be (T,) and hand (T, 3), got {t.shape} and {hand.shape}")
    scale = float(time_scale)
    if not (math.isfinite(scale) and scale > 0):
        raise ValueError(f"time_scale must be a number > 0, got {time_scale!r}")
    ok = np.all(np.isfinite(hand), axis=1) & np.isfinite(t)
    t, hand = t[ok] / scale, hand[ok]
    if t.size < 2:
        return float("nan"), float("nan"), float("nan")
    step = np.linalg.norm(np.diff(hand, axis=0), axis=1)
    dt = np.diff(t)
    speed = np.where(dt > 0, step / np.where(dt > 0, dt, 1.0), 0.0)
    if dt.size >= 2 and dt[-1] < 0.999 * np.median(dt[:-1]):
        speed = speed[:-1]  # part of a tick: the catch's sample
    moving = np.flatnonzero(speed > REACTION_SPEED)
    reaction = float(t[moving[0] + 1]) if moving.size else float("nan")
    return reaction, float(step.sum()), float(speed.max())


def similar_spread(velocity: np.ndarray, catch: np.ndarray) -> tuple[float, int]:
    """Median distance (m) between the catch points of pairs of caught throws whose initial
    velocities differ by less than :data:`SIMILAR_VELOCITY`, and the number of such pairs
    (NaN, 0 when there is none).  ``velocity``, ``catch``: (N, 3)."""
    velocity = np.asarray(velocity, dtype=float).reshape(-1, 3)
    catch = np.asarray(catch, dtype=float).reshape(-1, 3)
    if velocity.shape != catch.shape:
        raise ValueError(f"velocity and catch must match, got {velocity.shape} and {catch.shape}")
    from scipy.spatial import cKDTree

    # only the close pairs are built (every pair was: N^2 / 2 of them, 5e7 for 10,000 catches)
    pairs = cKDTree(velocity).query_pairs(SIMILAR_VELOCITY, output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    close = np.linalg.norm(velocity[i] - velocity[j], axis=1) < SIMILAR_VELOCITY  # (r is <=)
    if not close.any():
        return float("nan"), 0
    distance = np.linalg.norm(catch[i[close]] - catch[j[close]], axis=1)
    return float(np.median(distance)), int(close.sum())


@dataclass(frozen=True)
class SourceSummary:
    """One input source's row of the comparison."""

    source: str
    sessions: tuple[str, ...]
    throws: int
    caught: int
    #: catches over the throws that enter the workspace (``throws - unreachable``), as the
    #: paper's throws all do and the network's coverage counts them; its Wilson interval
    ratio: float
    wilson: tuple[float, float]
    reaction_s: float
    path_m: float
    peak_speed: float
    spread_m: float
    similar_pairs: int
    #: the network's coverage on Experiment 2 (NaN when not computed), its counts (grasps,
    #: throws - unreachable), its Wilson interval, and why it is missing when it is
    coverage: float = math.nan
    coverage_counts: tuple[int, int] = (0, 0)
    coverage_wilson: tuple[float, float] = (math.nan, math.nan)
    coverage_note: str = ""
    #: how many of the catches the network learned from (:data:`COVERAGE_LEARNING_SET` at most)
    coverage_learned: int = 0
    #: the throws whose flight never enters the workspace (outcome ``unreachable``): no
    #: operator could have caught them with the arm, and the ratio leaves them out
    unreachable: int = 0


def source_of(record: sessions.ThrowRecord) -> str:
    """The input source a throw was made with: the scheme of its ``input`` (``patriot`` for
    ``patriot:/dev/ttyUSB0``), ``unknown`` when it was not recorded.  A device with more than
    one kind of input records which made the throw's samples (``extra["input_sources"]``:
    ticks per source); one source is added to the scheme (``webxr controller/right``,
    ``webxr hand/left``: a controller and a bare hand are two interfaces), more than one
    makes the throw ``webxr mixed``.  ``ValueError`` names a throw whose record of them is
    not a map of names to tick counts."""
    scheme = record.input.partition(":")[0] or "unknown"
    recorded = record.extra.get("input_sources")
    if recorded is None:
        return scheme
    if (
        not isinstance(recorded, dict)
        or not recorded
        or not all(isinstance(k, str) and k.strip() == k and k for k in recorded)
        or not all(
            isinstance(n, int) and not isinstance(n, bool) and n > 0 for n in recorded.values()
        )
    ):
        raise ValueError(
            f"throw {record.id}: extra.input_sources must map source names to tick counts "
            f"(positive integers), got {recorded!r}"
        )
    if len(recorded) > 1:
        return f"{scheme} mixed"
    (only,) = recorded
    return f"{scheme} {only}"


@dataclass(frozen=True)
class NetworkCoverage:
    """Experiment 2 of a network trained on one source's catches."""

    grasps: int
    reachable: int
    coverage: float
    wilson: tuple[float, float]
    catches: int
    #: the learning set's size: all the catches, or :data:`COVERAGE_LEARNING_SET` of them
    learned: int


def network_coverage(
    velocity: np.ndarray,
    tcp: np.ndarray,
    scenario: world.Scenario = world.DEFAULT_SCENARIO,
    *,
    seed: int = 0,
    throws: int = COVERAGE_THROWS,
) -> NetworkCoverage:
    """The paper's 3-8-3 trained on the catches (``velocity`` (N, 3) -> ``tcp`` (N, 3)), at
    most :data:`COVERAGE_LEARNING_SET` of them (the paper's protocol: a learning set drawn by
    the seeded split), then Experiment 2 (``throws`` new random throws, none of the N
    demonstrated) read the default way: grasps / (throws - unreachable), with its Wilson 95 %
    interval.  Training is ``learning.train`` with its default settings (faithful, the default
    NI unit) and the paper's NI for the learning set's size; ``learning.LearningDataError``
    names bad pairs (none, duplicates)."""
    from vrcatch_web import experiments, learning
    from vrcatch_web.studies import wilson_interval

    dataset = learning.Dataset.from_arrays(velocity, tcp, scenario=scenario)
    learned = min(len(dataset), COVERAGE_LEARNING_SET)
    split = dataset.split(learned, n_test_sets=0, seed=seed)
    settings = learning.TrainSettings(seed=seed, max_iterations=learning.paper_iterations(learned))
    model = learning.train(dataset, split, learning.domains_for(dataset, scenario), settings)
    result = experiments.experiment2(
        model, scenario, n=throws, seed=COVERAGE_SEED, exclude=dataset.inputs
    )
    reachable = result.throws - result.unreachable
    return NetworkCoverage(
        grasps=result.grasps,
        reachable=reachable,
        coverage=result.coverage,
        wilson=wilson_interval(result.grasps, reachable),
        catches=len(dataset),
        learned=learned,
    )


def summarise(
    source: str,
    names: Sequence[str],
    records: Sequence[sessions.ThrowRecord],
    scenario: world.Scenario | None = None,
) -> SourceSummary:
    """The row of ``source`` from its operator throws ``records``; with ``scenario`` (the
    sessions') also the coverage of a network trained on its catches."""
    from vrcatch_web import learning
    from vrcatch_web.studies import wilson_interval

    caught = [r for r in records if r.outcome == "caught"]
    measures = np.array(
        [hand_measures(r.series["t"], r.series["hand"], r.time_scale) for r in records]
    )
    measures = measures.reshape(-1, 3)

    def median(column: int) -> float:
        values = measures[:, column]
        values = values[np.isfinite(values)]
        return float(np.median(values)) if values.size else float("nan")

    spread, pairs = similar_spread(
        np.array([r.velocity for r in caught]).reshape(-1, 3),
        np.array([r.catch_tcp for r in caught]).reshape(-1, 3),
    )
    n = len(records)
    unreachable = sum(r.outcome == "unreachable" for r in records)
    trained: dict[str, Any] = {}
    if scenario is not None:
        if not caught:
            trained["coverage_note"] = "no catches to train on"
        else:
            try:
                net = network_coverage(
                    np.array([r.velocity for r in caught]).reshape(-1, 3),
                    np.array([r.catch_tcp for r in caught]).reshape(-1, 3),
                    scenario,
                )
            except learning.LearningDataError as exc:
                trained["coverage_note"] = str(exc)
            else:
                trained = {
                    "coverage": net.coverage,
                    "coverage_counts": (net.grasps, net.reachable),
                    "coverage_wilson": net.wilson,
                    "coverage_learned": net.learned,
                }
    return SourceSummary(
        source=source,
        sessions=tuple(names),
        throws=n,
        caught=len(caught),
        ratio=len(caught) / (n - unreachable) if n > unreachable else float("nan"),
        wilson=wilson_interval(len(caught), n - unreachable),
        reaction_s=median(0),
        path_m=median(1),
        peak_speed=median(2),
        spread_m=spread,
        similar_pairs=pairs,
        unreachable=unreachable,
        **trained,
    )


def compare(
    names: Iterable[str],
    sessions_dir: Path,
    *,
    coverage: bool = True,
    progress: Callable[[str], None] | None = None,
) -> list[SourceSummary]:
    """One row per input source over the sessions ``names`` (the operator's throws only: the
    robot alone is no interface), sorted by source; ``coverage=False`` leaves out the networks
    (one training per source).  ``progress(source)`` is called before each row.  When the
    sessions' scenarios cannot train one network (they differ in any field of the scenario,
    or one cannot be read), the rows have no coverage and their ``coverage_note`` says why."""
    from vrcatch_web import learning

    by_source: dict[str, list[sessions.ThrowRecord]] = {}
    seen: dict[str, list[str]] = {}
    loaded = [sessions.load_session(name, sessions_dir) for name in names]
    folders = [session.path.resolve() for session in loaded]
    twice = sorted(
        {s.name for s, folder in zip(loaded, folders, strict=True) if folders.count(folder) > 1}
    )
    if twice:
        raise ValueError(f"sessions: {', '.join(twice)} named twice (its throws would count twice)")
    for session in loaded:
        for record in session.throws:
            if record.controller != "operator":
                continue
            source = source_of(record)
            by_source.setdefault(source, []).append(record)
            if session.name not in seen.setdefault(source, []):
                seen[source].append(session.name)
    scenario, why = None, ""
    if coverage:
        try:
            scenario = learning.scenario_of_sessions(loaded) or world.DEFAULT_SCENARIO
        except learning.LearningDataError as exc:  # the other columns still stand
            why = str(exc)
    rows = []
    for source in sorted(by_source):
        if progress is not None:
            progress(source)
        row = summarise(source, seen[source], by_source[source], scenario)
        rows.append(dataclasses.replace(row, coverage_note=why) if why else row)
    return rows


def _interval(low: float, high: float) -> str:
    return "-" if math.isnan(low) else f"{low:.2f}-{high:.2f}"


def table_rows(rows: Sequence[SourceSummary]) -> list[list[str]]:
    """The comparison as text cells under :data:`COLUMNS` (the command's and the panel's)."""
    cells = []
    for r in rows:
        cells.append(
            [
                r.source,
                ", ".join(r.sessions),
                f"{r.throws} ({r.unreachable} unreachable)" if r.unreachable else str(r.throws),
                str(r.caught),
                "-" if math.isnan(r.ratio) else f"{r.ratio:.2f}",
                _interval(*r.wilson),
                f"{r.reaction_s:.2f}",
                f"{r.path_m:.2f}",
                f"{r.peak_speed:.2f}",
                f"{r.spread_m:.3f} ({r.similar_pairs})",
            ]
        )
    return cells


def network_rows(rows: Sequence[SourceSummary]) -> list[list[str]]:
    """Each source's network as text cells under :data:`NETWORK_COLUMNS`; a source without
    one says why in its coverage cell."""
    cells = []
    for r in rows:
        if math.isnan(r.coverage):
            why = r.coverage_note or "not computed"
            cells.append([r.source, str(r.caught), "-", f"- ({why})", "-", "-"])
            continue
        grasps, reachable = r.coverage_counts
        cells.append(
            [
                r.source,
                str(r.caught),
                str(r.coverage_learned),
                f"{r.coverage:.2f}",
                _interval(*r.coverage_wilson),
                f"{grasps} / {reachable}",
            ]
        )
    return cells


#: what the table's medians and spread mean (printed under it)
TABLE_NOTE = (
    "ratio: catches / throws that enter the workspace (the unreachable left out, as in the "
    f"coverage); medians per throw; reaction: first hand speed above {REACTION_SPEED} m/s; spread: catch "
    f"points of caught throws whose velocities differ by < {SIMILAR_VELOCITY} m/s"
)
#: what the network table means
NETWORK_NOTE = (
    "the paper's 3-8-3 trained on each source's catches (at most "
    f"{COVERAGE_LEARNING_SET}, the paper's largest learning set; faithful, the paper's NI), then "
    f"Experiment 2: {COVERAGE_THROWS} new random throws, coverage = grasps / reachable throws"
)


def tables(
    rows: Sequence[SourceSummary], with_network: bool = True
) -> list[tuple[str, tuple[str, ...], list[list[str]], str]]:
    """The comparison's tables as ``(title, columns, cells, note)``: the interfaces and, with
    ``with_network``, each source's network (what the command prints and the panel shows)."""
    result = [
        ("interfaces compared (the operator's throws)", COLUMNS, table_rows(rows), TABLE_NOTE)
    ]
    if with_network:
        title = "networks trained on each source's catches"
        result.append((title, NETWORK_COLUMNS, network_rows(rows), NETWORK_NOTE))
    return result


def comparison_figure(
    rows: Sequence[SourceSummary], size: tuple[float, float] = (5.6, 3.4), dpi: int = 100
) -> Any:
    """A matplotlib figure (``size`` inches at ``dpi``, no pyplot state): per source the
    operator's catch ratio and, where computed, the network's coverage, each with its Wilson
    95 % interval, beside the paper's operator's 2/3."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=dpi)
    ax = fig.subplots()
    x = np.arange(len(rows), dtype=float)
    with_network = any(not math.isnan(r.coverage) for r in rows)
    width = 0.38 if with_network else 0.6
    bars = [
        ("operator's catch ratio", [r.ratio for r in rows], [r.wilson for r in rows], "#4c78a8")
    ]
    if with_network:
        bars.append(
            (
                "network's coverage",
                [r.coverage for r in rows],
                [r.coverage_wilson for r in rows],
                "#f58518",
            )
        )
    for k, (label, values, intervals, color) in enumerate(bars):
        v = np.array(values, dtype=float)
        lo = np.array([i[0] for i in intervals], dtype=float)
        hi = np.array([i[1] for i in intervals], dtype=float)
        offset = (k - (len(bars) - 1) / 2) * width
        ax.bar(
            x + offset,
            np.nan_to_num(v),
            width,
            yerr=[np.nan_to_num(v - lo), np.nan_to_num(hi - v)],
            capsize=4,
            color=color,
            label=label,
        )
    # the scheme over its input (``webxr`` over ``controller/right``), then the count
    ax.set_xticks(
        x,
        ["\n".join([*r.source.split(" ", 1), f"(n={r.throws - r.unreachable})"]) for r in rows],
    )
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("ratio (Wilson 95 %)")
    ax.axhline(2 / 3, color="gray", lw=0.8, ls="--", label="paper's operator, 2/3")
    ax.legend(loc="upper right", fontsize=7)
    fig.tight_layout()
    return fig
