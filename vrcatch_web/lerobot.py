"""Sessions as LeRobotDataset v3.0 folders: export, and the training pairs read back.

One episode is one throw.  Its frames are the throw's samples at the control rate (``fps`` is
the scenario's physics rate): ``observation.state`` (ball position, ball velocity, tcp position;
9 float32), ``action`` (the commanded tcp, i.e. the operator's hand in the robot frame, and the
grip; 4 float32), ``observation.flight_time`` (flight seconds after launch: the session's ``t``),
``timestamp`` (LeRobot's: ``frame_index / fps``, seconds of the loop's clock) and LeRobot's
index columns.  Per
episode (``meta/episodes``) the throw's launch point and velocity, outcome, catch time and point
(float64, exactly as recorded) and the session's provenance (name, ``throws.jsonl`` sha256,
controller) are stored beside LeRobot's own episode columns; ``meta/vrcatch_sessions.json`` holds
each session's ``meta.json`` (scenario, input, ...).  Layout and schema follow
``huggingface/lerobot`` ``src/lerobot/datasets`` (``CODEBASE_VERSION = "v3.0"``); see
docs/formats.md, "LeRobot export".

The frame arrays are built by :func:`episode_frames` and :func:`feature_stats` (numpy, no I/O);
the folder is written by :func:`export_sessions` and read by :func:`read_pairs`.  pyarrow (the
``lerobot`` extra) is imported only by those two.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vrcatch_web import kinematics, world
from vrcatch_web.defaults import DEFAULT_SESSIONS_DIR
from vrcatch_web.validation import finite_array, whole_number

CODEBASE_VERSION = "v3.0"
#: the one task of every episode (meta/tasks.parquet)
TASK = "catch the thrown ball"
CHUNKS_SIZE = 1000  # LeRobot's DEFAULT_CHUNK_SIZE
DATA_FILES_SIZE_IN_MB = 100
VIDEO_FILES_SIZE_IN_MB = 200
DATA_PATH = "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
EPISODES_PATH = "meta/episodes/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
INFO_PATH = "meta/info.json"
STATS_PATH = "meta/stats.json"
TASKS_PATH = "meta/tasks.parquet"
SESSIONS_PATH = "meta/vrcatch_sessions.json"
#: LeRobot's DEFAULT_QUANTILES, stored as q01, q10, q50, q90, q99
QUANTILES = (0.01, 0.10, 0.50, 0.90, 0.99)

STATE_NAMES = (
    *(f"ball.{a}" for a in "xyz"),
    *(f"ball.v{a}" for a in "xyz"),
    *(f"tcp.{a}" for a in "xyz"),
)
ACTION_NAMES = (*(f"hand.{a}" for a in "xyz"), "grip")
#: the LeRobot features of every frame: dtype, shape, names (info.json)
FEATURES: dict[str, dict[str, Any]] = {
    "observation.state": {"dtype": "float32", "shape": [9], "names": list(STATE_NAMES)},
    "action": {"dtype": "float32", "shape": [4], "names": list(ACTION_NAMES)},
    "observation.flight_time": {"dtype": "float32", "shape": [1], "names": None},
    "timestamp": {"dtype": "float32", "shape": [1], "names": None},
    "frame_index": {"dtype": "int64", "shape": [1], "names": None},
    "episode_index": {"dtype": "int64", "shape": [1], "names": None},
    "index": {"dtype": "int64", "shape": [1], "names": None},
    "task_index": {"dtype": "int64", "shape": [1], "names": None},
}
#: the vrcatch_web columns of meta/episodes (beside LeRobot's)
EPISODE_COLUMNS = (
    "session",
    "session_throws_sha256",
    "throw_id",
    "seed",
    "controller",
    "outcome",
    "start",
    "launch_velocity",
    "catch_t",
    "catch_point",
    "catch_with",
    "time_scale",
    "input",
    "simulated",
)


class LeRobotFormatError(ValueError):
    """A folder that is not a dataset this module wrote (names the file and what is wrong)."""


def episode_frames(
    start: np.ndarray, velocity: np.ndarray, series: dict[str, np.ndarray], scenario: world.Scenario
) -> dict[str, np.ndarray]:
    """One throw's frames: ``state`` (T, 9), ``action`` (T, 4), ``flight_time`` (T,) and
    ``timestamp`` (T,) float32.

    ``timestamp`` is LeRobot's, ``frame_index / fps`` (one frame per physics tick of the loop's
    clock, which ``delta_timestamps`` and LeRobot's tools assume).  ``flight_time`` is the
    session's ``t``: it advances ``time_scale`` ticks' worth per frame in a slowed throw, and
    the catch instant lies within its tick.

    The ball's velocity is not recorded: it is the scenario's flight model at the recorded
    times, checked to reproduce the recorded ball positions (``ValueError`` when it does not)
    within a tick's chord sag (the sample of a catch lies on the straight line within its tick,
    where the loop's grasp test found it).  With physics ``mujoco`` the ball may touch the arm
    and leave that flight: from its first sample off it, the velocity is the backward
    difference of the recorded positions.
    The tcp is ``fk_tcp`` of the recorded joint angles (NaN where they are); the action's hand
    is NaN where the input had no sample.
    """
    t = np.asarray(series["t"], float)
    ball = np.asarray(series["ball"], float)
    pos, vel = world.simulate_flight(start, velocity, t, scenario)
    gaps = np.max(np.abs(pos - ball), axis=-1) if t.size else np.zeros(0)
    tolerance = flight_tolerance(velocity, scenario)
    off = np.flatnonzero(~(gaps <= tolerance))
    if off.size and scenario.physics == "mujoco":
        # MuJoCo's ball touched the arm: from there on its velocity is its recorded path's
        vel = _after_contact(vel, ball, t, int(off[0]))
    elif off.size:
        raise ValueError(
            f"the recorded ball departs from the scenario's flight by {float(gaps.max()):.3g} m "
            f"(> {tolerance:.3g} m): its velocity cannot be derived"
        )
    tcp = kinematics.tcp_positions(series["q"], scenario.kinematic_model)
    state = np.concatenate([series["ball"], vel, tcp], axis=-1).astype(np.float32)
    grip = np.asarray(series["grip"], float)[:, None]
    action = np.concatenate([series["hand"], grip], axis=-1).astype(np.float32)
    clock = np.arange(t.size) / float(scenario.physics_hz)
    return {
        "state": state,
        "action": action,
        "flight_time": t.astype(np.float32),
        "timestamp": clock.astype(np.float32),
    }


def _after_contact(vel: np.ndarray, ball: np.ndarray, t: np.ndarray, first: int) -> np.ndarray:
    """``vel`` with the rows from ``first`` on (where the recorded ball left the free flight)
    the backward differences of the recorded positions; a row whose time equals the one
    before (a catch instant) keeps the velocity before it."""
    vel = vel.copy()
    for i in range(max(first, 1), t.size):
        dt = t[i] - t[i - 1]
        vel[i] = (ball[i] - ball[i - 1]) / dt if dt > 0 else vel[i - 1]
    return vel


def flight_tolerance(velocity: np.ndarray, scenario: world.Scenario) -> float:
    """How far (m) a recorded ball may lie from the flight model: twice the sag of a chord over
    one physics tick, ``a dt^2 / 8`` with ``a`` gravity plus the drag at twice the launch
    speed, and 1 nm for rounding."""
    speed = 2.0 * float(np.linalg.norm(velocity))
    accel = float(np.linalg.norm(scenario.gravity)) + scenario.drag * speed**2
    return accel * scenario.physics_dt**2 / 4.0 + 1e-9


def feature_stats(values: np.ndarray) -> dict[str, list[float]]:
    """LeRobot's statistics of one feature over frames (axis 0), NaN entries left out:
    ``min``, ``max``, ``mean``, ``std``, ``count`` (frames) and ``q01`` .. ``q99``."""
    array = np.asarray(values, float)
    array = array.reshape(array.shape[0], -1)
    if array.shape[0] == 0:
        raise ValueError("feature_stats: values must have at least one frame")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # an all-NaN column gives NaN
        stats = {
            "min": np.nanmin(array, axis=0),
            "max": np.nanmax(array, axis=0),
            "mean": np.nanmean(array, axis=0),
            "std": np.nanstd(array, axis=0),
        }
        quantiles = np.nanquantile(array, QUANTILES, axis=0)
    out = {k: v.tolist() for k, v in stats.items()}
    out["count"] = [int(array.shape[0])]
    for q, row in zip(QUANTILES, quantiles, strict=True):
        out[f"q{round(q * 100):02d}"] = row.tolist()
    return out


@dataclass(frozen=True)
class ExportSummary:
    """What :func:`export_sessions` wrote: the folder, episodes (throws), frames, sessions."""

    root: Path
    episodes: int
    frames: int
    sessions: tuple[str, ...]


def _pyarrow() -> tuple[Any, Any]:
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise ImportError(
            "the LeRobot format needs pyarrow: pip install 'vrcatch_web[lerobot]'"
        ) from None
    return pa, pq


def _fps(scenarios: Sequence[tuple[str, world.Scenario]]) -> int:
    rates = {float(s.physics_hz) for _, s in scenarios}
    if len(rates) > 1:
        listed = ", ".join(f"{name!r} {s.physics_hz:g} Hz" for name, s in scenarios)
        raise ValueError(f"sessions: one dataset has one fps; the physics rates differ ({listed})")
    rate = rates.pop()
    if rate != int(rate):
        raise ValueError(f"sessions: LeRobot's fps is an integer; the physics rate is {rate:g} Hz")
    return int(rate)


def _check_out(out: Path) -> None:
    """``out`` is a new or an empty folder (an export's hidden build folder aside)."""
    if out.is_symlink() or (out.exists() and not out.is_dir()):
        raise ValueError(f"--out {out}: exists and is not a folder")
    if out.is_dir() and any(not _is_staging(entry, out) for entry in out.iterdir()):
        raise ValueError(f"--out {out}: the folder is not empty; give a new folder")


def _is_staging(path: Path, out: Path) -> bool:
    """``path`` is an export's hidden build folder for ``out`` (``.NAME.PID.*.tmp``)."""
    name = path.name
    return (
        name.startswith(f".{Path(os.path.abspath(out)).name}.")
        and name.endswith(".tmp")
        and path.is_dir()
        and not path.is_symlink()
    )


def export_sessions(
    names: Iterable[str | os.PathLike[str]],
    out: Path | str,
    *,
    sessions_dir: Path | str = DEFAULT_SESSIONS_DIR,
) -> ExportSummary:
    """Write the sessions ``names`` (every throw, sessions in order, throws in file order) as
    one LeRobotDataset v3.0 folder ``out`` (new or empty).  The folder appears whole: it is
    built beside ``out`` and renamed into place.  ``ValueError`` names what is wrong."""
    from vrcatch_web import __version__, learning, sessions

    names = list(names)
    if not names:
        raise ValueError("sessions: give at least one session name")
    out = Path(out)
    _check_out(out)
    pa, _ = _pyarrow()
    loaded = [sessions.load_session(n, sessions_dir) for n in names]
    seen = [s.path.resolve() for s in loaded]
    if len(set(seen)) != len(seen):
        raise ValueError("sessions: a session is named twice")
    by_name: dict[str, Path] = {}
    for session in loaded:  # the dataset names its sessions (provenance, meta) by name
        if session.name in by_name:
            raise ValueError(
                f"sessions: two sessions are named {session.name!r} ({by_name[session.name]} and "
                f"{session.path}): a dataset tells its sessions apart by name; rename one"
            )
        by_name[session.name] = session.path
    learning.scenario_of_sessions(loaded)  # one arm, start and velocity box: one robot_type
    scenarios = [
        (s.name, world.Scenario.from_dict(s.meta["scenario"], source=f"session {s.name} scenario"))
        for s in loaded
    ]
    fps = _fps(scenarios)
    frames: dict[str, list[np.ndarray]] = {k: [] for k in FEATURES}
    episodes: dict[str, list[Any]] = {}
    provenance = []
    total = 0
    for session, (_, scenario) in zip(loaded, scenarios, strict=True):
        sha = session.throws_sha256  # of the lines its throws were read from
        provenance.append({"name": session.name, "throws_sha256": sha, "meta": session.meta})
        for record in session.throws:
            where = f"session {session.name!r} throw {record.id}"
            try:
                ep = episode_frames(record.start, record.velocity, record.series, scenario)
            except ValueError as exc:
                raise ValueError(f"{where}: {exc}") from None
            n = ep["timestamp"].shape[0]
            if n == 0:
                raise ValueError(f"{where}: no samples")
            e = len(episodes.get("episode_index", []))
            columns = {
                "observation.state": ep["state"],
                "action": ep["action"],
                "observation.flight_time": ep["flight_time"],
                "timestamp": ep["timestamp"],
                "frame_index": np.arange(n, dtype=np.int64),
                "episode_index": np.full(n, e, dtype=np.int64),
                "index": np.arange(total, total + n, dtype=np.int64),
                "task_index": np.zeros(n, dtype=np.int64),
            }
            for key, value in columns.items():
                frames[key].append(value)
            row = _episode_row(e, total, n, session.name, sha, record)
            for key, value in columns.items():
                for stat, v in feature_stats(value).items():
                    row[f"stats/{key}/{stat}"] = v
            for key, value in row.items():
                episodes.setdefault(key, []).append(value)
            total += n
    if total == 0:
        raise ValueError(f"sessions {', '.join(map(str, names))}: no throws to export")
    data = {k: np.concatenate(v) for k, v in frames.items()}
    n_episodes = len(episodes["episode_index"])
    info = {
        "codebase_version": CODEBASE_VERSION,
        "robot_type": scenarios[0][1].model,
        "total_episodes": n_episodes,
        "total_frames": total,
        "total_tasks": 1,
        "chunks_size": CHUNKS_SIZE,
        "data_files_size_in_mb": DATA_FILES_SIZE_IN_MB,
        "video_files_size_in_mb": VIDEO_FILES_SIZE_IN_MB,
        "fps": fps,
        "splits": {"train": f"0:{n_episodes}"},
        "data_path": DATA_PATH,
        "video_path": None,
        "features": FEATURES,
    }
    _write_folder(
        out,
        tables={
            DATA_PATH.format(chunk_index=0, file_index=0): _data_table(pa, data),
            EPISODES_PATH.format(chunk_index=0, file_index=0): _episodes_table(pa, episodes),
            TASKS_PATH: _tasks_table(pa),
        },
        documents={
            INFO_PATH: info,
            STATS_PATH: {k: feature_stats(v) for k, v in data.items()},
            SESSIONS_PATH: {"software_version": __version__, "sessions": provenance},
        },
    )
    return ExportSummary(out, n_episodes, total, tuple(s.name for s in loaded))


def _episode_row(
    episode: int, first: int, length: int, session: str, sha256: str, record: Any
) -> dict[str, Any]:
    """One row of meta/episodes without its stats: LeRobot's columns, then the throw's."""
    return {
        "episode_index": episode,
        "tasks": [TASK],
        "length": length,
        "data/chunk_index": 0,
        "data/file_index": 0,
        "dataset_from_index": first,
        "dataset_to_index": first + length,
        "meta/episodes/chunk_index": 0,
        "meta/episodes/file_index": 0,
        "session": session,
        "session_throws_sha256": sha256,
        "throw_id": record.id,
        "seed": record.seed,
        "controller": record.controller,
        "outcome": record.outcome,
        "start": record.start.tolist(),
        "launch_velocity": record.velocity.tolist(),
        "catch_t": record.catch_time,
        "catch_point": None if record.catch_tcp is None else record.catch_tcp.tolist(),
        "catch_with": record.catch_with,
        "time_scale": record.time_scale,
        "input": record.input,
        "simulated": record.simulated,
    }


def _data_table(pa: Any, data: dict[str, np.ndarray]) -> Any:
    """The frames as arrow columns: vectors as fixed-size lists (Hugging Face's Sequence)."""
    columns = {}
    for key, values in data.items():
        shape = FEATURES[key]["shape"]
        if shape == [1]:
            columns[key] = pa.array(values)
        else:
            kind = pa.list_(pa.from_numpy_dtype(values.dtype), shape[0])
            columns[key] = pa.FixedSizeListArray.from_arrays(values.reshape(-1), type=kind)
    return pa.table(columns)


def _episodes_table(pa: Any, episodes: dict[str, list[Any]]) -> Any:
    """meta/episodes as arrow columns (points float64 [3], null where there is none)."""
    point = pa.list_(pa.float64(), 3)
    kinds = {
        "tasks": pa.list_(pa.string()),
        "start": point,
        "launch_velocity": point,
        "catch_point": point,
        "catch_t": pa.float64(),
        "seed": pa.int64(),
    }
    return pa.table({k: pa.array(v, type=kinds.get(k)) for k, v in episodes.items()})


def _write_folder(out: Path, *, tables: dict[str, Any], documents: dict[str, Any]) -> None:
    """Write parquet ``tables`` and JSON ``documents`` (relative paths) into a hidden folder,
    then rename it into place: a new ``out`` is built beside it and renamed to it; an empty
    ``out`` that exists is built inside, as it may be a mount point a rename cannot cross, and
    gets its ``data`` then its ``meta`` (a folder without ``meta/info.json`` is no dataset).
    Nothing is left behind on failure, and what a killed export left is removed by the next."""
    from vrcatch_web import files

    _, pq = _pyarrow()
    out = Path(os.path.abspath(out))  # `--out .`: beside the folder, not inside it
    out.parent.mkdir(parents=True, exist_ok=True)
    _remove_stale_staging(out)
    inside = out.is_dir()  # (and empty: checked by the caller, and again before the renames)
    staging = Path(
        tempfile.mkdtemp(
            prefix=f".{out.name}.{os.getpid()}.", suffix=".tmp", dir=out if inside else out.parent
        )
    )
    try:
        staging.chmod(0o755)  # mkdtemp's 0700 would hide the dataset from other users
        for rel, table in tables.items():
            (staging / rel).parent.mkdir(parents=True, exist_ok=True)
            pq.write_table(table, staging / rel)
            with open(staging / rel, "rb") as fh:  # on disk before the folder is renamed in
                os.fsync(fh.fileno())
        for rel, document in documents.items():
            # stats of a feature that is NaN throughout are NaN (as Python's json writes it)
            files.write_json_atomic(staging / rel, document, indent=4, allow_nan=rel == STATS_PATH)
        _check_out(out)
        if inside:  # (it may be the working folder, or a mount point: it stays, and is filled)
            for top in sorted({Path(rel).parts[0] for rel in (*tables, *documents)}):
                os.rename(staging / top, out / top)  # "data" before "meta"
            files.fsync_dir(out)
            staging.rmdir()
        else:
            os.rename(staging, out)
        files.fsync_dir(out.parent)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise


def _remove_stale_staging(out: Path) -> None:
    """Remove the hidden folders that exports to ``out`` killed before their rename left
    (``.NAME.PID.*.tmp``, PID no longer running), beside ``out`` and inside it."""
    folders = [out.parent, *([out] if out.is_dir() and not out.is_symlink() else [])]
    for stale in [p for folder in folders for p in folder.iterdir() if _is_staging(p, out)]:
        pid = stale.name[len(out.name) + 2 :].partition(".")[0]
        if not pid.isdigit():
            continue
        try:
            os.kill(int(pid), 0)
        except ProcessLookupError:
            shutil.rmtree(stale, ignore_errors=True)
        except OSError:  # (another user's process: running)
            pass


def _tasks_table(pa: Any) -> Any:
    """meta/tasks.parquet as pandas writes LeRobot's: ``task_index`` with the task as index."""
    pandas_meta = {
        "index_columns": ["task"],
        "column_indexes": [
            {
                "name": None,
                "field_name": None,
                "pandas_type": "unicode",
                "numpy_type": "object",
                "metadata": {"encoding": "UTF-8"},
            }
        ],
        "columns": [
            {
                "name": "task_index",
                "field_name": "task_index",
                "pandas_type": "int64",
                "numpy_type": "int64",
                "metadata": None,
            },
            {
                "name": "task",
                "field_name": "task",
                "pandas_type": "unicode",
                "numpy_type": "object",
                "metadata": None,
            },
        ],
        "creator": {"library": "pyarrow", "version": pa.__version__},
    }
    table = pa.table({"task_index": pa.array([0], pa.int64()), "task": pa.array([TASK])})
    return table.replace_schema_metadata({"pandas": json.dumps(pandas_meta)})


@dataclass(frozen=True)
class LeRobotPairs:
    """Training pairs read back from a dataset: ``starts``, ``velocities``, ``tcps`` (N, 3),
    and per session (in order) its name, ``throws.jsonl`` sha256, pair count and meta."""

    starts: np.ndarray
    velocities: np.ndarray
    tcps: np.ndarray
    sources: tuple[tuple[str, str, int], ...]
    session_meta: dict[str, dict]


def _read_json(path: Path, missing: str | None = None) -> Any:
    """The JSON document at ``path``; ``missing`` is what its absence means (the default: the
    folder is no LeRobot dataset)."""
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise LeRobotFormatError(
            missing or f"{path}: missing; is this a LeRobot dataset folder?"
        ) from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise LeRobotFormatError(f"{path}: cannot read it ({exc})") from None


def read_pairs(root: Path | str, *, controllers: Iterable[str] = ("operator",)) -> LeRobotPairs:
    """The caught throws of a dataset written by :func:`export_sessions` whose controller is
    one of ``controllers`` (the operator's by default, as ``sessions.caught_pairs``), in
    episode order, with the sessions' provenance: every session of ``meta/vrcatch_sessions.json``
    in its order (one without a throw too), its pairs counted in the episodes.
    :class:`LeRobotFormatError` names the file and what is wrong."""
    from vrcatch_web.sessions import CONTROLLERS

    chosen = set(controllers) if not isinstance(controllers, str) else set()
    if not chosen or not chosen <= set(CONTROLLERS):
        raise ValueError(f"controllers must be a non-empty collection of {CONTROLLERS}")
    root = Path(root)
    if not root.is_dir():
        what = "is not a folder (a LeRobot dataset is one)" if root.exists() else "no such folder"
        raise LeRobotFormatError(f"{root}: {what}")
    info = _read_json(root / INFO_PATH)
    if not isinstance(info, dict) or info.get("codebase_version") != CODEBASE_VERSION:
        version = info.get("codebase_version") if isinstance(info, dict) else None
        raise LeRobotFormatError(
            f"{root / INFO_PATH}: codebase_version {version!r}, this reader takes {CODEBASE_VERSION!r}"
        )
    # (a dataset of LeRobot's own tools has info.json but not the sessions' provenance)
    provenance = _read_json(
        root / SESSIONS_PATH,
        missing=f"{root}: not exported by `vrcatch-web sessions export` (no {SESSIONS_PATH}): "
        "only such datasets can be trained on",
    )
    hashes, session_meta = _sessions_listed(provenance, root / SESSIONS_PATH)
    _, pq = _pyarrow()
    paths = sorted((root / "meta" / "episodes").glob("chunk-*/file-*.parquet"))
    if not paths:
        raise LeRobotFormatError(f"{root / 'meta' / 'episodes'}: no episode parquet files")
    needed = [
        "episode_index",
        "session",
        "session_throws_sha256",
        "controller",
        "outcome",
        "start",
        "launch_velocity",
        "catch_point",
    ]
    rows: list[dict] = []
    seen: dict[int, tuple[Path, int]] = {}  # episode -> the file and row it was read from
    for path in paths:
        try:
            table = pq.read_table(path, columns=needed)
        except Exception as exc:  # pyarrow's errors name the missing column
            raise LeRobotFormatError(f"{path}: {exc}") from None
        for number, row in enumerate(table.to_pylist()):
            row = _checked_episode(row, path, number)
            index = row["episode_index"]
            if index in seen:  # one throw twice, or two throws and the order lost
                first, first_row = seen[index]
                also = f"row {first_row}" + ("" if first == path else f" of {first}")
                raise LeRobotFormatError(
                    f"{path}: episode {index} (row {number}): episode_index {index} is also {also}'s"
                )
            seen[index] = (path, number)
            rows.append(row)
    rows.sort(key=lambda r: r["episode_index"])
    if info.get("total_episodes") != len(rows):
        raise LeRobotFormatError(
            f"{root / INFO_PATH}: total_episodes {info.get('total_episodes')!r}, "
            f"the episode files hold {len(rows)}"
        )
    # LeRobot numbers its episodes 0..N-1: a gap is an episode missing, renumbered or not
    beyond = [r["episode_index"] for r in rows if r["episode_index"] >= len(rows)]
    if beyond:
        path, number = seen[beyond[0]]
        gap = min(set(range(len(rows))) - set(seen))
        raise LeRobotFormatError(
            f"{path}: episode {beyond[0]} (row {number}): the {len(rows)} episodes are numbered "
            f"0..{len(rows) - 1}, and episode {gap} is missing"
        )
    for r in rows:
        r["kept"] = r["outcome"] == "caught" and r["controller"] in chosen
    kept = [r for r in rows if r["kept"]]
    unknown = sorted({r["session"] for r in rows} - set(hashes))
    if unknown:
        raise LeRobotFormatError(f"{root / SESSIONS_PATH}: no meta for session(s) {unknown}")
    # every session exported, in its order, even one without a throw (as from_sessions lists
    # it): the sources are the sessions file's, the counts the episodes'
    counts = dict.fromkeys(hashes, 0)
    for r in rows:
        if r["session_throws_sha256"] != hashes[r["session"]]:
            path, number = seen[r["episode_index"]]
            raise LeRobotFormatError(
                f"{path}: episode {r['episode_index']} (row {number}): session_throws_sha256 "
                f"{r['session_throws_sha256']!r} is not that of session {r['session']!r} in "
                f"{root / SESSIONS_PATH} ({hashes[r['session']]!r})"
            )
        counts[r["session"]] += r["kept"]

    def column(key: str) -> np.ndarray:
        return np.array([r[key] for r in kept], float).reshape(-1, 3)  # (each row checked (3,))

    return LeRobotPairs(
        column("start"),
        column("launch_velocity"),
        column("catch_point"),
        tuple((name, sha, counts[name]) for name, sha in hashes.items()),
        session_meta,
    )


def _sessions_listed(document: Any, path: Path) -> tuple[dict[str, str], dict[str, dict]]:
    """The sessions of ``meta/vrcatch_sessions.json`` (its content ``document``, read from
    ``path``), in order: each name's ``throws.jsonl`` sha256, and its ``meta.json``.  Each
    entry must have a name (text, listed once), a hash (text) and a meta (an object)."""
    listed = document.get("sessions") if isinstance(document, dict) else None
    if not isinstance(listed, list):
        raise LeRobotFormatError(f"{path}: no sessions list")
    hashes: dict[str, str] = {}
    metas: dict[str, dict] = {}
    for i, entry in enumerate(listed):
        if not isinstance(entry, dict):
            raise LeRobotFormatError(f"{path}: sessions[{i}] must be an object, got {entry!r}")
        name, sha, meta = entry.get("name"), entry.get("throws_sha256"), entry.get("meta")
        if not isinstance(name, str) or not name:
            raise LeRobotFormatError(f"{path}: sessions[{i}]: name must be text, got {name!r}")
        if name in hashes:
            raise LeRobotFormatError(f"{path}: sessions[{i}]: session {name!r} is listed twice")
        if not isinstance(sha, str) or not sha:
            raise LeRobotFormatError(
                f"{path}: sessions[{i}] ({name!r}): throws_sha256 must be text, got {sha!r}"
            )
        if not isinstance(meta, dict):
            raise LeRobotFormatError(
                f"{path}: sessions[{i}] ({name!r}): meta must be an object, got {meta!r}"
            )
        hashes[name], metas[name] = sha, meta
    return hashes, metas


def _checked_episode(row: dict[str, Any], path: Path, number: int) -> dict[str, Any]:
    """Row ``number`` of the ``meta/episodes`` file ``path`` with the fields :func:`read_pairs`
    uses checked as the session format checks a throw: ``episode_index`` a whole number, the
    names text, ``controller`` and ``outcome`` known, ``start`` and ``launch_velocity`` three
    finite numbers, and ``catch_point`` too in a caught throw (null otherwise).
    :class:`LeRobotFormatError` names the file, the episode (or the row) and the field."""
    from vrcatch_web.sessions import CONTROLLERS, OUTCOMES

    checked = dict(row)
    where = f"{path}: row {number}"
    try:
        checked["episode_index"] = whole_number(row["episode_index"], "episode_index", minimum=0)
        where = f"{path}: episode {checked['episode_index']} (row {number})"
        for key in ("session", "session_throws_sha256"):
            if not isinstance(row[key], str) or not row[key]:
                raise ValueError(f"{key} must be non-empty text, got {row[key]!r}")
        for key, allowed in (("controller", CONTROLLERS), ("outcome", OUTCOMES)):
            if not isinstance(row[key], str) or row[key] not in allowed:
                raise ValueError(f"{key} must be one of {allowed}, got {row[key]!r}")
        for key in ("start", "launch_velocity"):
            checked[key] = finite_array(row[key], key, (3,), ndim=1)
        if row["outcome"] == "caught":
            if row["catch_point"] is None:
                raise ValueError("catch_point is null in a caught throw")
            checked["catch_point"] = finite_array(row["catch_point"], "catch_point", (3,), ndim=1)
        elif row["catch_point"] is not None:
            raise ValueError(f"catch_point must be null in a {row['outcome']} throw")
    except ValueError as exc:
        raise LeRobotFormatError(f"{where}: {exc}") from None
    return checked
