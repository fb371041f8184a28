"""Interfaces compared (issue 16): how the operator did with each input source.

The paper (section 5) plans to study how "the different kinds of workspace depending on the 3D
interface chosen" change the operator's performance.  From recorded sessions, per input source
(the scheme of each throw's ``input``: ``mouse``, ``patriot``, ``webxr``, ``simulated``,
``replay``), :func:`compare` gives the catch ratio of the operator's throws with its Wilson 95 %
interval, and per throw the reaction time, the hand's path length and peak speed, and the
spread of the catch points of similar throws.

The per-throw measures are batched numpy on the recorded series (:func:`hand_measures`,
:func:`similar_spread`), free of I/O; :func:`compare` reads the sessions.  Not here: the
coverage of a network trained on each source's catches (docs/webxr.md, "What is not done").
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vrcatch_web import sessions

#: the hand counts as moving (reacting to the throw) above this speed, m/s
REACTION_SPEED = 0.25
#: two throws are "similar" when their initial velocities differ by less than this, m/s
SIMILAR_VELOCITY = 0.5


def hand_measures(t: np.ndarray, hand: np.ndarray) -> tuple[float, float, float]:
    """``(reaction time s, path length m, peak speed m/s)`` of one throw's hand series.

    ``t`` (T,) seconds after launch, ``hand`` (T, 3) robot frame with NaN rows where there was
    no sample (skipped).  The reaction time is the first time the speed exceeds
    :data:`REACTION_SPEED` (NaN if it never does or there are fewer than two samples).
    """
    t = np.asarray(t, dtype=float)
    hand = np.asarray(hand, dtype=float)
    if t.ndim != 1 or hand.shape != (t.size, 3):
        raise ValueError(f"t must be (T,) and hand (T, 3), got {t.shape} and {hand.shape}")
    ok = np.all(np.isfinite(hand), axis=1) & np.isfinite(t)
    t, hand = t[ok], hand[ok]
    if t.size < 2:
        return float("nan"), 0.0, float("nan")
    step = np.linalg.norm(np.diff(hand, axis=0), axis=1)
    dt = np.diff(t)
    speed = np.where(dt > 0, step / np.where(dt > 0, dt, 1.0), 0.0)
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
    i, j = np.triu_indices(len(velocity), k=1)
    close = np.linalg.norm(velocity[i] - velocity[j], axis=1) < SIMILAR_VELOCITY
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
    ratio: float
    wilson: tuple[float, float]
    reaction_s: float
    path_m: float
    peak_speed: float
    spread_m: float
    similar_pairs: int


def source_of(record: sessions.ThrowRecord) -> str:
    """The input source a throw was made with: the scheme of its ``input`` (``patriot`` for
    ``patriot:/dev/ttyUSB0``), ``unknown`` when it was not recorded."""
    return record.input.partition(":")[0] or "unknown"


def summarise(
    source: str, names: Sequence[str], records: Sequence[sessions.ThrowRecord]
) -> SourceSummary:
    """The row of ``source`` from its operator throws ``records``."""
    from vrcatch_web.studies import wilson_interval

    caught = [r for r in records if r.outcome == "caught"]
    measures = np.array([hand_measures(r.series["t"], r.series["hand"]) for r in records])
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
    return SourceSummary(
        source=source,
        sessions=tuple(names),
        throws=n,
        caught=len(caught),
        ratio=len(caught) / n if n else float("nan"),
        wilson=wilson_interval(len(caught), n),
        reaction_s=median(0),
        path_m=median(1),
        peak_speed=median(2),
        spread_m=spread,
        similar_pairs=pairs,
    )


def compare(names: Iterable[str], sessions_dir: Path) -> list[SourceSummary]:
    """One row per input source over the sessions ``names`` (the operator's throws only: the
    robot alone is no interface), sorted by source."""
    by_source: dict[str, list[sessions.ThrowRecord]] = {}
    seen: dict[str, list[str]] = {}
    for name in names:
        session = sessions.load_session(name, sessions_dir)
        for record in session.throws:
            if record.controller != "operator":
                continue
            source = source_of(record)
            by_source.setdefault(source, []).append(record)
            if session.name not in seen.setdefault(source, []):
                seen[source].append(session.name)
    return [summarise(s, seen[s], by_source[s]) for s in sorted(by_source)]
