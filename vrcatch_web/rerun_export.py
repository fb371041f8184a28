"""A session as a rerun recording (``.rrd``): every throw's ball, tcp, hand, grip and outcome.

For users who debug in rerun (https://rerun.io): ``vrcatch-web sessions rerun NAME --out
FILE.rrd``, then ``rerun FILE.rrd``.  The ``rerun`` extra (``pip install
'vrcatch_web[rerun]'``, the ``rerun-sdk`` package) is imported only by :func:`export_rrd`.

What the recording holds (robot frame, metres, z up), on three timelines: ``session_time``
(the throws one after another, :data:`GAP` seconds apart: play it to watch the session),
``throw`` (the throw's id, a sequence: step through the throws) and ``flight_time`` (seconds
after the throw's launch):

* ``world/ball``, ``world/tcp`` and ``world/hand``: one point per control tick (the tcp is
  ``fk_tcp`` of the recorded joint angles; the hand has no point where the input had no sample);
* ``world/ball_path``: the ball's whole recorded path, at launch;
* ``world/launch``: the launch point, at launch; ``world/catch``: the catch point (the detection
  sphere's centre) at the catch time, for a caught throw (cleared at every throw's launch);
* ``grip``: 1 closed, 0 open; ``throws``: one text line per throw at launch (outcome, controller,
  launch velocity), its level ``INFO`` for a catch and ``WARN`` otherwise.

The session's name and ``throws.jsonl`` sha256 are the recording's properties, and its id is
derived from them, so two exports of the same session are the same recording.
"""

from __future__ import annotations

import os
import uuid
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vrcatch_web import files, kinematics, world
from vrcatch_web.defaults import DEFAULT_SESSIONS_DIR

APPLICATION_ID = "vrcatch_web"
#: the timelines of every per-throw entity
SESSION_TIMELINE = "session_time"
THROW_TIMELINE = "throw"
FLIGHT_TIMELINE = "flight_time"
#: seconds of ``session_time`` between one throw's last sample and the next throw's launch
GAP = 0.5
#: RGB colours of the entities (the viser scene's, roughly)
COLORS = {
    "ball": (230, 120, 30),
    "tcp": (40, 110, 220),
    "hand": (60, 170, 90),
    "catch": (220, 40, 40),
}
HAND_RADIUS = 0.015
TCP_RADIUS = 0.01


@dataclass(frozen=True)
class RrdSummary:
    """What :func:`export_rrd` wrote."""

    path: Path
    session: str
    throws: int
    samples: int


def _rerun() -> Any:
    try:
        import rerun
    except ImportError:
        raise ImportError(
            "sessions rerun needs the rerun extra: pip install 'vrcatch_web[rerun]' "
            "(the rerun-sdk package)"
        ) from None
    return rerun


def export_rrd(
    name: str | os.PathLike[str],
    out: Path | str,
    *,
    sessions_dir: Path | str = DEFAULT_SESSIONS_DIR,
) -> RrdSummary:
    """Write session ``name`` (every throw, in file order) as the rerun recording ``out``.

    ``out`` must end in ``.rrd`` and not exist; its folder must.  The file appears whole (written
    to a temporary file beside it and renamed).  ``ValueError`` names what is wrong, and a
    missing rerun-sdk gives an ``ImportError`` saying how to install it.
    """
    from vrcatch_web import sessions

    out = Path(out)
    if out.suffix != ".rrd":
        raise ValueError(f"--out {out}: a rerun recording's name ends in .rrd")
    if out.exists() or out.is_symlink():
        raise ValueError(f"--out {out}: exists (give a new file name)")
    if not out.parent.is_dir():
        raise ValueError(f"--out {out}: no folder {out.parent}")
    rr = _rerun()
    session = sessions.load_session(name, sessions_dir)
    scenario = world.Scenario.from_dict(
        session.meta["scenario"], source=f"session {session.name} scenario"
    )
    sha = session.throws_sha256
    recording_id = uuid.uuid5(uuid.NAMESPACE_URL, f"vrcatch_web:{session.name}:{sha}")
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=recording_id, send_properties=False)
    stream = rec.binary_stream()
    rec.send_recording_name(f"session {session.name}")
    rec.send_property("session", rr.AnyValues(name=session.name, throws_sha256=sha))
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    samples = 0
    offset = 0.0
    for record in session.throws:
        samples += _log_throw(rr, rec, record, scenario, offset)
        if len(record.series["t"]):
            offset += float(record.series["t"][-1]) + GAP
    rec.flush()
    try:
        files.write_atomic(out, stream.read(), exclusive=True)
    except FileExistsError:
        raise ValueError(
            f"--out {out}: exists (it appeared meanwhile; give a new file name)"
        ) from None
    finally:
        rec.disconnect()
    return RrdSummary(out, session.name, len(session.throws), samples)


def _log_throw(rr: Any, rec: Any, record: Any, scenario: world.Scenario, offset: float) -> int:
    """Log one throw, launched at ``offset`` on the session timeline; its number of ticks."""
    t = np.asarray(record.series["t"], float)
    n = t.size
    if n == 0:
        return 0
    ball = np.asarray(record.series["ball"], float)
    tcp = kinematics.tcp_positions(record.series["q"], scenario.kinematic_model)
    hand = np.asarray(record.series["hand"], float)
    grip = np.asarray(record.series["grip"], float)

    def columns(path: str, where: np.ndarray, archetype_columns: Any) -> None:
        rec.send_columns(
            path,
            indexes=[
                rr.TimeColumn(SESSION_TIMELINE, duration=offset + t[where]),
                rr.TimeColumn(THROW_TIMELINE, sequence=np.full(int(where.sum()), record.id)),
                rr.TimeColumn(FLIGHT_TIMELINE, duration=t[where]),
            ],
            columns=archetype_columns,
        )

    every = np.ones(n, bool)
    columns("world/ball", every, rr.Points3D.columns(positions=ball))
    valid = np.all(np.isfinite(tcp), axis=1)
    if valid.any():
        columns("world/tcp", valid, rr.Points3D.columns(positions=tcp[valid]))
    sampled = np.all(np.isfinite(hand), axis=1)
    if sampled.any():
        columns("world/hand", sampled, rr.Points3D.columns(positions=hand[sampled]))
    columns("grip", every, rr.Scalars.columns(scalars=grip))

    def at(seconds: float) -> None:
        rec.set_time(SESSION_TIMELINE, duration=offset + seconds)
        rec.set_time(THROW_TIMELINE, sequence=record.id)
        rec.set_time(FLIGHT_TIMELINE, duration=seconds)

    at(float(t[0]))
    # the appearance of the per-tick points, and the throw's static facts, at launch
    rec.log(
        "world/ball", rr.Points3D.from_fields(radii=scenario.ball_radius, colors=COLORS["ball"])
    )
    rec.log("world/tcp", rr.Points3D.from_fields(radii=TCP_RADIUS, colors=COLORS["tcp"]))
    rec.log("world/hand", rr.Points3D.from_fields(radii=HAND_RADIUS, colors=COLORS["hand"]))
    rec.log("world/ball_path", rr.LineStrips3D([ball], colors=COLORS["ball"]))
    rec.log("world/launch", rr.Points3D([record.start], radii=scenario.ball_radius))
    velocity = ", ".join(f"{v:.3f}" for v in record.velocity)
    text = f"throw {record.id}: {record.outcome} ({record.controller}), v0 = ({velocity}) m/s"
    rec.log("throws", rr.TextLog(text, level="INFO" if record.outcome == "caught" else "WARN"))
    # every launch clears the last catch: a caught throw showed the one before's until its own
    rec.log("world/catch", rr.Clear(recursive=False))
    if record.catch_time is not None and record.catch_tcp is not None:
        at(float(record.catch_time))
        rec.log(
            "world/catch",
            rr.Points3D(
                [record.catch_tcp],
                radii=scenario.detection_radius,
                colors=COLORS["catch"],
                labels=f"caught at {record.catch_time:.3f} s",
            ),
        )
    return n
