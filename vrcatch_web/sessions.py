"""Recorded demonstration sessions: one folder per session, one JSON line per finished throw.

A session lives in ``sessions/<name>/``:

* ``meta.json`` -- schema version, software version, scenario, input source, calibration, time
  scale, simulated or not, catch mode, creation time, and ``recorded``: every input, time scale,
  catch mode and controller the session's throws were recorded with.  Written atomically
  (temporary file, fsync, rename) at creation and again when a throw brings a new value.
* ``throws.jsonl`` -- one JSON object per throw, appended, flushed and fsynced when the throw
  ends, so a killed process loses at most the throw in flight.  Each record says who controlled
  the robot (``controller``: the operator or the learned policy), the input, the time scale and
  the catch mode it was recorded with.
* ``.lock`` -- held with ``fcntl.flock`` by the one process writing the session.

:class:`SessionWriter` records; :func:`load_session` reads (strictly: a torn last line is dropped
and reported in :attr:`Session.dropped`, anything else malformed is refused with the file and
line).  :func:`caught_pairs` turns the operator's caught throws into the learning data set
(initial velocity -> tcp position at the catch); the robot's own catches never enter it.  The format is documented in ``docs/formats.md``.
"""

from __future__ import annotations

import contextlib
import dataclasses
import errno
import fcntl
import hashlib
import itertools
import json
import logging
import math
import os
import re
import secrets
import shutil
import stat
import threading
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, Literal, NamedTuple, get_args

import numpy as np
import orjson

import vrcatch_web
from vrcatch_web import files
from vrcatch_web.defaults import DEFAULT_PHYSICS, DEFAULT_SESSIONS_DIR, PHYSICS_MODES

log = logging.getLogger(__name__)

#: version of the on-disk format written by this module
SCHEMA_VERSION = 3
#: versions loading accepts (version 1 lacks the per-throw controller / input / catch mode,
#: versions 1 and 2 the meta's ``physics``)
READ_SCHEMA_VERSIONS: tuple[int, ...] = (1, 2, 3)
#: where sessions live unless told otherwise (relative to the working directory)
META_FILE = "meta.json"
THROWS_FILE = "throws.jsonl"
LOCK_FILE = ".lock"
#: suffix of the side file a repaired torn tail is moved to (``throws.jsonl.torn``)
TORN_SUFFIX = ".torn"
#: longest accepted session name
MAX_NAME_LENGTH = 64

Outcome = Literal["caught", "missed", "unreachable"]
OUTCOMES: tuple[str, ...] = get_args(Outcome)
#: who drove the robot during a throw: the operator (a demonstration) or the learned policy
Controller = Literal["operator", "policy"]
CONTROLLERS: tuple[str, ...] = get_args(Controller)
#: what the detection sphere follows: the gripper's tcp or the operator's hand
CatchWith = Literal["gripper", "hand"]
CATCH_WITH: tuple[str, ...] = get_args(CatchWith)
#: input schemes whose demonstrator is not a live person (the simulated operator, a replay)
SIMULATED_SCHEMES = frozenset({"simulated", "replay"})

#: the per-throw time series and the trailing shape of each (after the leading T)
SERIES_SHAPES: dict[str, tuple[int, ...]] = {
    "t": (),
    "ball": (3,),
    "hand": (3,),
    "grip": (),
    "q": (6,),
}
#: series that may hold NaN (written as JSON ``null``), each row whole (all null or all
#: numbers): the hand where the input had no sample, the joints where they were not computed
#: (the fast demonstrations' path)
_SERIES_ALLOW_NAN = frozenset({"hand", "q"})
#: the values ``grip`` may hold: 0 open, 1 closed
GRIP_VALUES = (0.0, 1.0)

#: record keys in the order they are written (``catch_t`` rather than ``catch_time``: pandas
#: would turn a column named ``*_time`` holding only nulls into datetimes)
RECORD_KEYS: tuple[str, ...] = (
    "id",
    "seed",
    "start",
    "velocity",
    "outcome",
    "catch_t",
    "catch_tcp",
    "time_scale",
    "controller",
    "input",
    "simulated",
    "catch_with",
    *SERIES_SHAPES,
    "extra",
)
#: record keys schema 1 files do not have (:meth:`ThrowRecord.from_json_dict` fills them in)
RECORD_KEYS_SINCE_2: tuple[str, ...] = ("controller", "input", "simulated", "catch_with")
META_KEYS: tuple[str, ...] = (
    "schema_version",
    "software_version",
    "name",
    "created",
    "scenario",
    "input",
    "calibration",
    "time_scale",
    "simulated",
    "catch_with",
    "physics",
    "recorded",
    "extra",
)
#: meta keys schema 1 files do not have (:func:`load_meta` fills them in)
META_KEYS_SINCE_2: tuple[str, ...] = ("catch_with", "recorded")
#: meta keys schema 1 and 2 files do not have (:func:`load_meta` fills them in)
META_KEYS_SINCE_3: tuple[str, ...] = ("physics",)
#: what ``meta["recorded"]`` lists, each the distinct values over the session's throws
RECORDED_KEYS: tuple[str, ...] = ("input", "time_scale", "simulated", "catch_with", "controller")
#: keys the caller of :meth:`SessionWriter.create` may give (the rest are filled in)
META_USER_KEYS: tuple[str, ...] = (
    "scenario",
    "input",
    "calibration",
    "time_scale",
    "simulated",
    "catch_with",
    "extra",
)
#: seeds are below this (pandas reads JSON integers as int64)
MAX_SEED = 2**63

_NAME_RE = re.compile(r"[A-Za-z0-9_-][A-Za-z0-9_.-]*", re.ASCII)


class SessionError(ValueError):
    """A session file is malformed, missing or of an unknown schema (names file and line)."""


class SessionLockedError(RuntimeError):
    """Another process (or another writer in this one) is already writing the session."""


# --------------------------------------------------------------------------- names and paths


def validate_session_name(name: str) -> str:
    """Return ``name`` if it is a plain, safe session name; raise ``ValueError`` otherwise.

    Accepted: ASCII letters, digits, ``-``, ``_`` and ``.`` (not leading, never ``..``), at most
    :data:`MAX_NAME_LENGTH` characters.  Nothing that could name a path outside ``sessions/``.
    """
    if not isinstance(name, str):
        raise ValueError(f"session name must be a string, got {type(name).__name__}")
    if not name:
        raise ValueError("session name is empty")
    if len(name) > MAX_NAME_LENGTH:
        raise ValueError(
            f"session name {name[:20]!r}... is {len(name)} characters long "
            f"(at most {MAX_NAME_LENGTH})"
        )
    if "/" in name or "\\" in name or "\0" in name:
        raise ValueError(f"session name {name!r} must not contain a path separator")
    if ".." in name:
        raise ValueError(f"session name {name!r} must not contain '..'")
    if name.startswith("."):
        raise ValueError(f"session name {name!r} must not start with '.'")
    if not _NAME_RE.fullmatch(name):
        raise ValueError(
            f"session name {name!r} may only hold letters, digits, '-', '_' and '.' (ASCII)"
        )
    return name


def session_path(name: str, sessions_dir: Path | str = DEFAULT_SESSIONS_DIR) -> Path:
    """The folder of session ``name`` in ``sessions_dir``, after validating the name.

    Refuses a session folder that is a symlink leading outside ``sessions_dir``.
    """
    validate_session_name(name)
    base = Path(sessions_dir)
    path = base / name
    if path.exists() and path.resolve().parent != base.resolve():
        raise ValueError(f"session {name!r}: {path} points outside {base}")
    return path


def _resolve_session_dir(name_or_path: str | os.PathLike[str], sessions_dir: Path | str) -> Path:
    """A ``Path`` is used as given; a string is always a session name (validated).

    Strings are what the panel and specs carry, so a string can never name a folder outside
    ``sessions_dir``.
    """
    if isinstance(name_or_path, os.PathLike):
        return Path(name_or_path)
    return session_path(name_or_path, sessions_dir)


def input_is_simulated(spec: str) -> bool:
    """True when the input ``spec`` names no live person (:data:`SIMULATED_SCHEMES`)."""
    return str(spec).partition(":")[0] in SIMULATED_SCHEMES


# --------------------------------------------------------------------------- the throw record


def _float_array(
    value: Any, name: str, trailing: tuple[int, ...], *, allow_nan: bool, length: int | None
) -> np.ndarray:
    """``value`` as a read-only float64 array of shape (T, *trailing) (or ``trailing``)."""
    if isinstance(value, np.ndarray):
        if value.dtype.kind not in "biuf":
            raise ValueError(f"field {name!r} must be numeric, got dtype {value.dtype}")
        arr = np.array(value, dtype=np.float64, order="C")
    else:
        try:
            raw = np.asarray(value)
        except ValueError as exc:  # ragged nested lists
            raise ValueError(f"field {name!r} is not a regular array: {exc}") from None
        if raw.dtype.kind in "iuf" and name != "grip" and _holds_bool(value):
            # numpy reads [true, 0.5] as [1.0, 0.5]: a boolean is no number here
            raise ValueError(f"field {name!r} must hold numbers, found a true/false")
        if raw.dtype == object:
            # JSON nulls (NaN) or something else: check element by element
            flat = raw.ravel()
            for item in flat:
                if item is not None and (
                    isinstance(item, bool) or not isinstance(item, int | float)
                ):
                    raise ValueError(
                        f"field {name!r} must hold numbers (or null), found {item!r}"
                    ) from None
            arr = raw.astype(np.float64, order="C")
        elif raw.dtype.kind in "iuf" or (raw.dtype.kind == "b" and name == "grip"):
            arr = raw.astype(np.float64, order="C")
        else:
            raise ValueError(f"field {name!r} must hold numbers, got {raw.dtype} values")
    expected = trailing if length is None else (length, *trailing)
    if length is None:
        shape_ok = arr.shape == trailing
    else:
        shape_ok = arr.ndim == 1 + len(trailing) and arr.shape[1:] == trailing
    if not shape_ok:
        shown = "(" + ", ".join("T" if length == -1 else str(d) for d in expected) + ")"
        raise ValueError(f"field {name!r} must have shape {shown}, got {arr.shape}")
    if length is not None and length >= 0 and arr.shape[0] != length:
        raise ValueError(
            f"field {name!r} has {arr.shape[0]} samples but 't' has {length}; every series "
            "must have one row per sample"
        )
    if np.isinf(arr).any():
        raise ValueError(f"field {name!r} holds an infinite value")
    if not allow_nan and np.isnan(arr).any():
        raise ValueError(f"field {name!r} holds NaN/null, which is not allowed there")
    arr.flags.writeable = False
    return arr


def _holds_bool(value: Any) -> bool:
    """Whether a list (or a list of lists, the records' deepest) holds a ``bool``."""
    if not isinstance(value, list | tuple):
        return isinstance(value, bool)
    if value and isinstance(value[0], list | tuple):
        return bool in set(map(type, itertools.chain.from_iterable(value)))
    return bool in set(map(type, value))


def _plain_int(value: Any, name: str, low: int, high: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise ValueError(f"field {name!r} must be an integer, got {value!r}")
    value = int(value)
    if value < low or (high is not None and value >= high):
        bound = f"in [{low}, {high})" if high is not None else f">= {low}"
        raise ValueError(f"field {name!r} must be {bound}, got {value}")
    return value


def _plain_float(value: Any, name: str, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise ValueError(f"field {name!r} must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value) or (positive and value <= 0):
        raise ValueError(
            f"field {name!r} must be a {'positive ' if positive else ''}finite number, got {value}"
        )
    return value


def _json_default(obj: Any) -> Any:
    """numpy scalars and arrays, dataclasses and paths inside ``extra``/``meta``."""
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return dataclasses.asdict(obj)
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    raise TypeError(f"{type(obj).__name__} is not JSON serializable")


def _plain_json(value: Any, name: str) -> Any:
    """``value`` round-tripped through strict JSON (numpy -> lists); ValueError if impossible."""
    try:
        plain = json.loads(json.dumps(value, default=_json_default, allow_nan=False))
        orjson.dumps(plain)  # what a line is written with: no integer beyond 64 bits, ...
    except (TypeError, ValueError) as exc:  # (orjson.JSONEncodeError is a TypeError)
        raise ValueError(f"field {name!r} is not plain JSON: {exc}") from None
    except RecursionError:
        raise ValueError(f"field {name!r} is nested too deeply") from None
    return plain


@dataclass(frozen=True, eq=False)
class ThrowRecord:
    """One finished throw: launch, outcome, catch point and the time series at control rate.

    Arrays are copied to read-only float64 on construction and checked: ``start``,
    ``velocity`` (3,); ``catch_tcp`` (3,) or ``None``; ``series`` holds exactly ``"t"`` (T,)
    seconds after launch, ``"ball"`` (T, 3), ``"hand"`` (T, 3) (robot frame, NaN rows when there
    was no sample), ``"grip"`` (T,) (1 closed, 0 open) and ``"q"`` (T, 6) joint angles.  A
    caught throw has a catch time and tcp (the detection sphere's centre at the catch: the
    gripper's tcp, or the hand with ``catch_with="hand"``), the others have neither.
    ``controller`` says who drove the robot (``"operator"``: a demonstration; ``"policy"``: the
    robot alone), ``input`` and ``simulated`` the input device, ``catch_with`` what the
    detection sphere followed.  ``ValueError`` names the field that is wrong.
    """

    id: int
    seed: int
    start: np.ndarray
    velocity: np.ndarray
    outcome: Outcome
    catch_time: float | None
    catch_tcp: np.ndarray | None
    time_scale: float
    series: dict[str, np.ndarray]
    extra: dict = field(default_factory=dict)
    controller: Controller = "operator"
    input: str = ""
    simulated: bool = False
    catch_with: CatchWith = "gripper"

    def __post_init__(self) -> None:
        put = object.__setattr__
        put(self, "id", _plain_int(self.id, "id", 0))
        put(self, "seed", _plain_int(self.seed, "seed", 0, MAX_SEED))
        for name in ("start", "velocity"):
            put(
                self,
                name,
                _float_array(getattr(self, name), name, (3,), allow_nan=False, length=None),
            )
        if self.outcome not in OUTCOMES:
            raise ValueError(f"field 'outcome' must be one of {OUTCOMES}, got {self.outcome!r}")
        if self.outcome == "caught":
            if self.catch_time is None or self.catch_tcp is None:
                raise ValueError("a caught throw needs 'catch_t' and 'catch_tcp'")
            put(self, "catch_time", _plain_float(self.catch_time, "catch_t"))
            if self.catch_time < 0:
                raise ValueError(
                    f"field 'catch_t' is a flight time, >= 0 s after launch, got {self.catch_time}"
                )
            put(
                self,
                "catch_tcp",
                _float_array(self.catch_tcp, "catch_tcp", (3,), allow_nan=False, length=None),
            )
        elif self.catch_time is not None or self.catch_tcp is not None:
            raise ValueError(
                f"a {self.outcome} throw must have null 'catch_t' and 'catch_tcp' "
                f"(got {self.catch_time!r}, {self.catch_tcp!r})"
            )
        put(self, "time_scale", _plain_float(self.time_scale, "time_scale", positive=True))
        if self.controller not in CONTROLLERS:
            raise ValueError(
                f"field 'controller' must be one of {CONTROLLERS}, got {self.controller!r}"
            )
        if self.catch_with not in CATCH_WITH:
            raise ValueError(
                f"field 'catch_with' must be one of {CATCH_WITH}, got {self.catch_with!r}"
            )
        if self.controller == "policy" and self.catch_with != "gripper":
            raise ValueError(
                "field 'catch_with' is 'gripper' for the policy's throws (the robot catches with "
                f"its gripper), got {self.catch_with!r}"
            )
        if not isinstance(self.input, str):
            raise ValueError(f"field 'input' must be a string, got {self.input!r}")
        if not isinstance(self.simulated, bool | np.bool_):
            raise ValueError(f"field 'simulated' must be true or false, got {self.simulated!r}")
        put(self, "simulated", bool(self.simulated))
        if not isinstance(self.series, Mapping):
            raise ValueError(f"field 'series' must be a dict, got {type(self.series).__name__}")
        missing = [k for k in SERIES_SHAPES if k not in self.series]
        unknown = [k for k in self.series if k not in SERIES_SHAPES]
        if missing or unknown:
            raise ValueError(
                f"series must have exactly the keys {list(SERIES_SHAPES)}"
                + (f"; missing {missing}" if missing else "")
                + (f"; unknown {unknown}" if unknown else "")
            )
        t = _float_array(self.series["t"], "t", (), allow_nan=False, length=-1)
        if t.size > 1 and np.any(np.diff(t) < 0):
            raise ValueError("field 't' must be non-decreasing")
        series = {"t": t}
        for key, trailing in SERIES_SHAPES.items():
            if key != "t":
                series[key] = _float_array(
                    self.series[key],
                    key,
                    trailing,
                    allow_nan=key in _SERIES_ALLOW_NAN,
                    length=t.shape[0],
                )
        for key in _SERIES_ALLOW_NAN:
            null = np.isnan(series[key])
            partial = np.flatnonzero(null.any(axis=1) & ~null.all(axis=1))
            if partial.size:
                raise ValueError(
                    f"field {key!r} sample {int(partial[0])} is partly null: a sample is all "
                    "numbers, or all null where there was none"
                )
        grip = series["grip"]
        odd = np.flatnonzero((grip != GRIP_VALUES[0]) & (grip != GRIP_VALUES[1]))
        if odd.size:
            raise ValueError(
                f"field 'grip' sample {int(odd[0])} is {float(grip[odd[0]])!r}: it holds 1 "
                "(closed) or 0 (open)"
            )
        put(self, "series", series)
        if not isinstance(self.extra, Mapping):
            raise ValueError(f"field 'extra' must be a dict, got {type(self.extra).__name__}")
        put(self, "extra", _plain_json(dict(self.extra), "extra"))

    @property
    def n_samples(self) -> int:
        """Number of samples in the time series."""
        return int(self.series["t"].shape[0])

    def to_json_dict(self) -> dict[str, Any]:
        """The record as plain Python (lists, NaN as ``None``), keys :data:`RECORD_KEYS`."""
        return orjson.loads(self.to_json_line())

    def to_json_line(self) -> bytes:
        """One line of ``throws.jsonl``: UTF-8 strict JSON (NaN as ``null``), trailing newline."""
        out: dict[str, Any] = {
            "id": self.id,
            "seed": self.seed,
            "start": self.start,
            "velocity": self.velocity,
            "outcome": self.outcome,
            "catch_t": self.catch_time,
            "catch_tcp": self.catch_tcp,
            "time_scale": self.time_scale,
            "controller": self.controller,
            "input": self.input,
            "simulated": self.simulated,
            "catch_with": self.catch_with,
            **self.series,
            "extra": self.extra,
        }
        # orjson writes float64 arrays directly (shortest round-trip repr, NaN as null): about
        # 20x faster than json.dumps on nested lists, which matters in the control loop
        return orjson.dumps(out, option=orjson.OPT_SERIALIZE_NUMPY | orjson.OPT_APPEND_NEWLINE)

    @classmethod
    def from_json_dict(cls, data: Any, meta: Mapping[str, Any] | None = None) -> ThrowRecord:
        """Build (and validate) a record from a parsed ``throws.jsonl`` line.

        A line written before schema 2 has none of :data:`RECORD_KEYS_SINCE_2`; they are filled
        in: ``controller`` ``"policy"`` where the old ``extra["mode"]`` says ``"autonomous"``,
        else ``"operator"``; ``input`` from ``extra["input"]`` or the session's ``meta``;
        ``simulated`` from the meta or the input; ``catch_with`` ``"gripper"``.
        """
        if not isinstance(data, dict):
            raise ValueError(f"a record must be a JSON object, got {type(data).__name__}")
        if not any(k in data for k in RECORD_KEYS_SINCE_2):
            data = {**data, **_legacy_record_fields(data, meta)}
        missing = [k for k in RECORD_KEYS if k not in data]
        unknown = [k for k in data if k not in RECORD_KEYS]
        if missing or unknown:
            raise ValueError(
                "record keys do not match the schema"
                + (f"; missing {missing}" if missing else "")
                + (f"; unknown {unknown}" if unknown else "")
            )
        return cls(
            id=data["id"],
            seed=data["seed"],
            start=data["start"],
            velocity=data["velocity"],
            outcome=data["outcome"],
            catch_time=data["catch_t"],
            catch_tcp=data["catch_tcp"],
            time_scale=data["time_scale"],
            series={k: data[k] for k in SERIES_SHAPES},
            extra=data["extra"],
            controller=data["controller"],
            input=data["input"],
            simulated=data["simulated"],
            catch_with=data["catch_with"],
        )


def _legacy_record_fields(data: Mapping[str, Any], meta: Mapping[str, Any] | None) -> dict:
    """The schema-2 record fields of a schema-1 line (see :meth:`ThrowRecord.from_json_dict`)."""
    extra = data.get("extra") if isinstance(data.get("extra"), Mapping) else {}
    meta = meta or {}
    spec = extra.get("input")
    if not isinstance(spec, str) or not spec:
        spec = meta.get("input") if isinstance(meta.get("input"), str) else ""
    simulated = meta.get("simulated")
    return {
        "controller": "policy" if extra.get("mode") == "autonomous" else "operator",
        "input": spec,
        "simulated": bool(simulated) or input_is_simulated(spec),
        "catch_with": "gripper",
    }


def record_summary(records: Iterable[ThrowRecord]) -> dict[str, list]:
    """``meta["recorded"]``: for each of :data:`RECORDED_KEYS` the distinct values the
    ``records`` hold, in order of first appearance."""
    out: dict[str, list] = {key: [] for key in RECORDED_KEYS}
    for record in records:
        for key in RECORDED_KEYS:
            value = getattr(record, key)
            if value not in out[key]:
                out[key].append(value)
    return out


# --------------------------------------------------------------------------- metadata


def _check_meta(meta: Any, where: str) -> dict[str, Any]:
    """Validate a loaded ``meta.json``; ``SessionError`` naming ``where`` and the field."""
    if not isinstance(meta, dict):
        raise SessionError(f"{where}: must hold a JSON object, got {type(meta).__name__}")
    version = meta.get("schema_version")
    if isinstance(version, bool) or not isinstance(version, int):
        raise SessionError(f"{where}: field 'schema_version' must be an integer, got {version!r}")
    if version not in READ_SCHEMA_VERSIONS:
        raise SessionError(
            f"{where}: unknown schema version {version}; this vrcatch_web "
            f"({vrcatch_web.__version__}) reads versions {list(READ_SCHEMA_VERSIONS)}"
        )
    if version == 1 and not any(k in meta for k in META_KEYS_SINCE_2):
        # before schema 2: gripper catches; what was recorded is read from the throws
        meta = {**meta, "catch_with": "gripper", "recorded": None}
    if version < 3 and "physics" not in meta:
        # before schema 3: the world model is the scenario's (the paper's, then)
        meta = {**meta, "physics": scenario_physics(meta.get("scenario"))}
    missing = [k for k in META_KEYS if k not in meta]
    if missing:
        raise SessionError(f"{where}: missing fields {missing}")
    unknown = [k for k in meta if k not in META_KEYS]
    if unknown:
        raise SessionError(f"{where}: unknown fields {unknown} (free-form data goes in 'extra')")
    checks: dict[str, tuple[type | tuple[type, ...], str]] = {
        "software_version": (str, "a string"),
        "name": (str, "a string"),
        "created": (str, "an ISO 8601 string"),
        "scenario": (dict, "an object"),
        "input": (str, "a string"),
        "calibration": ((dict, type(None)), "an object or null"),
        "simulated": (bool, "true or false"),
        "extra": (dict, "an object"),
    }
    for key, (kind, what) in checks.items():
        if not isinstance(meta[key], kind):
            raise SessionError(f"{where}: field {key!r} must be {what}, got {meta[key]!r}")
    try:
        datetime.fromisoformat(meta["created"])
    except ValueError:
        raise SessionError(
            f"{where}: field 'created' is not an ISO 8601 time: {meta['created']!r}"
        ) from None
    try:
        _plain_float(meta["time_scale"], "time_scale", positive=True)
    except ValueError as exc:
        raise SessionError(f"{where}: {exc}") from None
    if meta["catch_with"] not in CATCH_WITH:
        raise SessionError(
            f"{where}: field 'catch_with' must be one of {CATCH_WITH}, got {meta['catch_with']!r}"
        )
    if meta["physics"] not in PHYSICS_MODES:
        raise SessionError(
            f"{where}: field 'physics' must be one of {list(PHYSICS_MODES)}, "
            f"got {meta['physics']!r}"
        )
    if meta["physics"] != scenario_physics(meta["scenario"]):
        raise SessionError(
            f"{where}: field 'physics' is {meta['physics']!r} but the scenario's physics is "
            f"{scenario_physics(meta['scenario'])!r}"
        )
    recorded = meta["recorded"]
    if recorded is not None and (
        not isinstance(recorded, dict)
        or sorted(recorded) != sorted(RECORDED_KEYS)
        or not all(isinstance(v, list) for v in recorded.values())
    ):
        raise SessionError(
            f"{where}: field 'recorded' must be an object of lists with the keys "
            f"{list(RECORDED_KEYS)}, got {recorded!r}"
        )
    return meta


def scenario_physics(scenario: Any) -> Any:
    """The world model a scenario dict names (its ``physics`` key; the paper's when absent)."""
    return scenario.get("physics", DEFAULT_PHYSICS) if isinstance(scenario, Mapping) else None


def make_meta(name: str, meta: Mapping[str, Any]) -> dict[str, Any]:
    """The full ``meta.json`` content for a new session from the caller's fields.

    ``meta`` must give ``scenario`` (a dict or a dataclass such as ``Scenario``) and ``input``
    (the input spec string); optional ``calibration`` (dict, an object with ``to_dict()``, or
    ``None``), ``time_scale`` (default 1.0), ``simulated`` (default: whether the input is one of
    :data:`SIMULATED_SCHEMES`), ``catch_with`` (default ``"gripper"``), ``extra`` (dict).  These
    describe the session until its first throw, whose own values then replace them; ``recorded``
    starts empty (:class:`SessionWriter` keeps it up to date).  ``physics`` is the scenario's
    world model (``"paper"`` or ``"mujoco"``, the scenario's ``physics`` key).
    """
    if not isinstance(meta, Mapping):
        raise ValueError(f"meta must be a dict, got {type(meta).__name__}")
    unknown = [k for k in meta if k not in META_USER_KEYS]
    if unknown:
        raise ValueError(
            f"meta: unknown fields {unknown}; expected some of {list(META_USER_KEYS)} "
            "(free-form data goes in 'extra')"
        )
    for key in ("scenario", "input"):
        if key not in meta:
            raise ValueError(f"meta: field {key!r} is required")
    calibration = meta.get("calibration")
    if calibration is not None and not isinstance(calibration, Mapping):
        to_dict = getattr(calibration, "to_dict", None)
        calibration = to_dict() if callable(to_dict) else calibration
    scenario = _plain_json(meta["scenario"], "scenario")
    full = {
        "schema_version": SCHEMA_VERSION,
        "software_version": vrcatch_web.__version__,
        "name": name,
        "created": datetime.now(UTC).isoformat(timespec="milliseconds"),
        "scenario": scenario,
        "input": meta["input"],
        "calibration": _plain_json(calibration, "calibration"),
        "time_scale": meta.get("time_scale", 1.0),
        "simulated": meta.get("simulated", input_is_simulated(meta["input"])),
        "catch_with": meta.get("catch_with", "gripper"),
        "physics": scenario_physics(scenario),
        "recorded": record_summary([]),
        "extra": _plain_json(dict(meta.get("extra") or {}), "extra"),
    }
    try:
        return _check_meta(full, "meta")
    except SessionError as exc:
        raise ValueError(str(exc)) from None


def write_json_atomic(path: Path, data: Any) -> None:
    """Write ``data`` as JSON to ``path`` atomically (:func:`vrcatch_web.files.atomic_open`:
    temporary file, fsync, rename, fsync dir), numpy values and dataclasses included."""
    files.write_json_atomic(path, data, default=_json_default)


def _open_session_file(path: Path, flags: int, mode: int = 0o644) -> int:
    """``os.open`` of a file inside a session folder that never follows a symlink and accepts
    only a regular file; :class:`SessionError` naming the file and the reason otherwise
    (``FileNotFoundError`` when it is missing and ``flags`` do not create it)."""
    try:
        fd = os.open(path, flags | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC, mode)
    except FileNotFoundError:
        raise
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise SessionError(
                f"{path}: is a symlink; files inside a session folder must be regular files "
                "(vrcatch_web never follows a symlink there)"
            ) from None
        if exc.errno == errno.EISDIR:
            raise SessionError(f"{path}: is a folder, not a file") from None
        raise SessionError(f"{path}: cannot open ({exc.strerror or exc})") from None
    kind = os.fstat(fd).st_mode
    if not stat.S_ISREG(kind):
        os.close(fd)
        what = "is a folder, not a file" if stat.S_ISDIR(kind) else "is not a regular file"
        raise SessionError(f"{path}: {what}") from None
    os.set_blocking(fd, True)
    return fd


def _truncate(path: Path, size: int) -> None:
    """Cut a file inside a session folder to ``size`` bytes, fsynced."""
    fd = _open_session_file(path, os.O_WRONLY)
    try:
        os.ftruncate(fd, size)
        os.fsync(fd)
    finally:
        os.close(fd)


def _read_session_file(path: Path) -> bytes:
    """The bytes of a file inside a session folder (:func:`_open_session_file`'s checks)."""
    fd = _open_session_file(path, os.O_RDONLY)
    try:
        with os.fdopen(fd, "rb", closefd=False) as fh:
            return fh.read()
    except OSError as exc:
        raise SessionError(f"{path}: cannot read ({exc.strerror or exc})") from None
    finally:
        os.close(fd)


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        written = os.write(fd, view)
        view = view[written:]


def _strict_json(text: str | bytes) -> Any:
    """``json.loads`` that refuses the non-standard NaN / Infinity constants."""

    def refuse(token: str) -> Any:
        raise ValueError(f"non-standard JSON constant {token}")

    return json.loads(text, parse_constant=refuse)


def load_meta(session_dir: Path) -> dict[str, Any]:
    """Read and validate ``session_dir/meta.json``; ``SessionError`` names the file and field."""
    path = Path(session_dir) / META_FILE
    try:
        raw = _read_session_file(path)
    except FileNotFoundError:
        raise SessionError(f"{path}: missing (is {session_dir} a session folder?)") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SessionError(
            f"{path}: not UTF-8 text (byte {exc.start}: {exc.reason}); meta.json is JSON"
        ) from None
    try:
        data = _strict_json(text)
    except ValueError as exc:
        raise SessionError(f"{path}: not valid JSON: {exc}") from None
    except RecursionError:
        raise SessionError(f"{path}: not valid JSON: nested too deeply") from None
    return _check_meta(data, str(path))


# --------------------------------------------------------------------------- reading throws


class _ScanResult(NamedTuple):
    records: list[ThrowRecord]
    dropped: list[str]
    #: byte offset just after the last complete record (where a repair truncates to)
    good_end: int
    #: the torn tail's bytes, None when the file is whole (``b""`` or whitespace: a blank last
    #: line)
    torn: bytes | None
    #: the last record was complete but lacked its newline (hand-edited file)
    missing_newline: bool
    #: sha256 (hex) of the records' lines as parsed (the newline a repair adds counted)
    sha256: str


def _scan_throws(path: Path, meta: Mapping[str, Any] | None = None) -> _ScanResult:
    """Parse ``throws.jsonl`` strictly, tolerating only a torn (unparsable) last line
    (``meta``: the session's, for the fields of schema-1 lines)."""
    try:
        data = _read_session_file(path)
    except FileNotFoundError:
        raise SessionError(f"{path}: missing") from None
    records: list[ThrowRecord] = []
    dropped: list[str] = []
    seen: dict[int, int] = {}
    lines = data.split(b"\n")
    # a file that ends in "\n" splits into [..., b""]: the last real line is complete
    ends_whole = lines[-1] == b""
    if ends_whole:
        lines.pop()
    # blank lines at the end (an editor's, a shell's ``echo >>``) are one blank tail, cut by
    # a repair like a torn record; a blank line between records is refused below
    blank_from = len(lines)
    while blank_from > 0 and not lines[blank_from - 1].strip():
        blank_from -= 1
    if blank_from < len(lines) - 1:
        lines[blank_from:] = [b"\n".join(lines[blank_from:])]
    offset = 0
    good_end = 0
    torn: bytes | None = None
    missing_newline = False
    for index, raw in enumerate(lines):
        line_no = index + 1
        is_last = index == len(lines) - 1
        has_newline = not is_last or ends_whole
        try:
            parsed = orjson.loads(raw)  # strict: refuses NaN / Infinity and bad UTF-8
        except orjson.JSONDecodeError as exc:
            if is_last:
                torn = raw
                dropped.append(
                    f"{path} line {line_no}: blank line(s) at the end ignored"
                    if not raw.strip()
                    else f"{path} line {line_no}: torn last record dropped ({len(raw)} bytes"
                    f"{'' if has_newline else ', no trailing newline'}; {exc})"
                )
                break
            raise SessionError(
                f"{path} line {line_no}: malformed record before the last line "
                f"({exc}); refusing to read a partial session"
            ) from None
        try:
            record = ThrowRecord.from_json_dict(parsed, meta)
        except ValueError as exc:
            raise SessionError(f"{path} line {line_no}: {exc}") from None
        except RecursionError:
            raise SessionError(f"{path} line {line_no}: a field is nested too deeply") from None
        if record.id in seen:
            raise SessionError(
                f"{path} line {line_no}: throw id {record.id} already used on line "
                f"{seen[record.id]}"
            )
        seen[record.id] = line_no
        records.append(record)
        offset += len(raw) + (1 if has_newline else 0)
        good_end = offset
        missing_newline = not has_newline
    # the bytes read, not the file again: a throw appended since is in neither
    whole = data[:good_end] + (b"\n" if missing_newline else b"")
    sha256 = hashlib.sha256(whole).hexdigest()
    return _ScanResult(records, dropped, good_end, torn, missing_newline, sha256)


@dataclass(frozen=True)
class Session:
    """A loaded session: its folder, metadata, complete throws, and what was dropped (if any).

    ``dropped`` lists one message per line that was not loaded (only ever a torn last record,
    with its line number and why).
    """

    path: Path
    meta: dict
    throws: list[ThrowRecord]
    dropped: list[str]
    #: content hash (sha256, hex) of the lines these throws were read from, each with its
    #: newline (a torn last record, which loading leaves out and ``repair`` removes, is not in
    #: it): what a model's or an export's provenance records
    throws_sha256: str

    @property
    def name(self) -> str:
        """The session's folder name."""
        return self.path.name

    def throw(self, throw_id: int) -> ThrowRecord:
        """The throw with id ``throw_id``; ``KeyError`` naming the session when absent."""
        for record in self.throws:
            if record.id == throw_id:
                return record
        ids = [r.id for r in self.throws]
        shown = f"{ids[0]}..{ids[-1]}" if ids else "none"
        raise KeyError(f"session {self.name!r} has no throw {throw_id} (ids: {shown})")


def load_session(
    name_or_path: str | os.PathLike[str], sessions_dir: Path | str = DEFAULT_SESSIONS_DIR
) -> Session:
    """Load a session by name (in ``sessions_dir``) or by folder path.

    A string is a session name (validated); a ``Path`` is the session folder itself.  A torn last record is dropped and reported in ``Session.dropped``; any
    other malformed content raises :class:`SessionError` naming the file and line.
    """
    folder = _resolve_session_dir(name_or_path, sessions_dir)
    if not folder.is_dir():
        raise SessionError(f"session {os.fspath(name_or_path)!r}: no folder {folder}")
    meta = load_meta(folder)
    scan = _scan_throws(folder / THROWS_FILE, meta)
    for message in scan.dropped:
        log.warning("%s", message)
    if meta["recorded"] is None:  # schema 1: summarise the throws
        meta = {**meta, "recorded": record_summary(scan.records)}
    return Session(
        path=folder,
        meta=meta,
        throws=scan.records,
        dropped=scan.dropped,
        throws_sha256=scan.sha256,
    )


def _iter_sessions(session_or_sessions: Any) -> Iterable[Session]:
    if isinstance(session_or_sessions, Session):
        return [session_or_sessions]
    sessions = list(session_or_sessions)
    for item in sessions:
        if not isinstance(item, Session):
            raise ValueError(
                f"session_or_sessions must be a Session or Sessions, got {type(item).__name__}"
            )
    return sessions


def _check_controllers(controllers: Iterable[str]) -> frozenset[str]:
    chosen = frozenset(controllers) if not isinstance(controllers, str) else frozenset()
    if not chosen or not chosen <= set(CONTROLLERS):
        raise ValueError(
            f"controllers must be a non-empty collection of {CONTROLLERS}, got {controllers!r}"
        )
    return chosen


def caught_records(
    session_or_sessions: Session | Iterable[Session],
    *,
    controllers: Iterable[str] = ("operator",),
) -> list[ThrowRecord]:
    """The caught throws whose ``controller`` is one of ``controllers`` -- by default the
    operator's demonstrations only: the robot's own catches never enter a data set unless
    asked for (``controllers=("operator", "policy")``).  Sessions in the given order, throws
    in file order."""
    chosen = _check_controllers(controllers)
    return [
        record
        for session in _iter_sessions(session_or_sessions)
        for record in session.throws
        if record.outcome == "caught" and record.controller in chosen
    ]


def caught_pairs(
    session_or_sessions: Session | Iterable[Session],
    *,
    controllers: Iterable[str] = ("operator",),
) -> tuple[np.ndarray, np.ndarray]:
    """The caught throws as ``(velocities (N, 3), tcp positions at the catch (N, 3))``.

    Accepts one session or several (concatenated in the given order, throws in file order).
    Only the operator's demonstrations unless ``controllers`` says otherwise
    (:func:`caught_records`).
    """
    records = caught_records(session_or_sessions, controllers=controllers)
    if not records:
        return np.zeros((0, 3)), np.zeros((0, 3))
    return np.stack([r.velocity for r in records]), np.stack([r.catch_tcp for r in records])


def throws_since(session: Session, sha256: str) -> list[ThrowRecord] | None:
    """The throws appended to ``session`` since its ``throws.jsonl`` had the content hash
    ``sha256``: the records after the longest whole-line prefix of the file with that hash
    (:attr:`Session.throws_sha256`), or ``None`` when no prefix has it (lines were changed or
    removed, not only appended)."""
    data = _read_session_file(session.path / THROWS_FILE)
    digest = hashlib.sha256()
    if digest.hexdigest() == sha256:
        return list(session.throws)
    for lines, line in enumerate(data.splitlines(keepends=True), start=1):
        digest.update(line if line.endswith(b"\n") else line + b"\n")  # hashed with one
        if digest.hexdigest() == sha256:
            return list(session.throws[lines:])
    return None


def describe_changes(
    trained: Iterable[Mapping[str, Any]], sessions_dir: Path | str = DEFAULT_SESSIONS_DIR
) -> list[str]:
    """What changed in the sessions a model was trained on, one sentence per changed session.

    ``trained`` is the model's ``provenance["sessions"]`` (``name``, ``throws_sha256``,
    ``catches``).  Names the throws added since (and how many are the robot's own), the robot's
    catches that data sets now leave out, edited files and missing sessions.
    """
    out: list[str] = []
    for source in trained:
        name = str(source.get("name"))
        try:
            session = load_session(name, sessions_dir)
        except (SessionError, ValueError, OSError) as exc:
            out.append(f"session {name!r} cannot be read ({exc})")
            continue
        added = throws_since(session, str(source.get("throws_sha256", "")))
        if added is None:
            out.append(
                f"session {name!r}: its throws file was edited since the model was trained "
                "(lines changed or removed, not only appended)"
            )
            continue
        old = session.throws[: len(session.throws) - len(added)]
        parts = []
        if added:
            robot = sum(r.controller == "policy" for r in added)
            demos = sum(r.controller == "operator" and r.outcome == "caught" for r in added)
            parts.append(
                f"{len(added)} throw(s) added since the model was trained, {robot} of them "
                f"the robot's own (left out of the data set) and {demos} new caught "
                "demonstration(s)"
            )
        left_out = sum(r.controller == "policy" and r.outcome == "caught" for r in old)
        if left_out:
            parts.append(
                f"{left_out} of the catches it was trained on were the robot's own, which data "
                "sets now leave out"
            )
        if parts:
            out.append(f"session {name!r}: " + "; ".join(parts))
    return out


class SessionInfo(NamedTuple):
    """One row of :func:`list_sessions`."""

    name: str
    #: complete (newline-terminated) records in ``throws.jsonl``
    throws: int
    created: str | None
    #: why the session cannot be loaded as is (the file and the reason), or ``None``
    problem: str | None
    #: the file the problem is in (``None`` when there is none)
    file: Path | None = None

    @property
    def damaged(self) -> bool:
        """True when the session cannot be loaded as it is (see :attr:`problem`)."""
        return self.problem is not None


#: why a folder is an unfinished creation (the files an interrupted create leaves)
_UNFINISHED = (
    "unfinished creation: no meta.json and no throws (a process was killed while creating "
    "it); `vrcatch-web sessions repair NAME` removes it"
)


def _session_info(entry: Path) -> SessionInfo:
    """One folder's row of :func:`list_sessions`; never raises for what is inside it."""
    created: str | None = None
    problem: str | None = None
    where: Path | None = None
    if _is_unfinished(entry):
        return SessionInfo(entry.name, 0, None, f"{entry}: {_UNFINISHED}", entry)
    try:
        created = load_meta(entry)["created"]
    except SessionError as exc:
        problem, where = str(exc), entry / META_FILE
    count = 0
    try:
        fd = _open_session_file(entry / THROWS_FILE, os.O_RDONLY)
        with os.fdopen(fd, "rb") as fh:  # complete lines, not the blank ones a repair cuts
            count = sum(1 for line in fh if line.endswith(b"\n") and not line.isspace())
    except FileNotFoundError:
        if problem is None:
            problem, where = f"{entry / THROWS_FILE}: missing", entry / THROWS_FILE
    except (SessionError, OSError) as exc:
        if problem is None:
            problem, where = str(exc), entry / THROWS_FILE
    if problem is None:  # the lock every writer takes (open, repair, the app's recorder)
        try:
            os.close(_open_session_file(entry / LOCK_FILE, os.O_RDONLY))
        except FileNotFoundError:
            pass
        except (SessionError, OSError) as exc:
            problem, where = str(exc), entry / LOCK_FILE
    return SessionInfo(entry.name, count, created, problem, where)


def list_sessions(sessions_dir: Path | str = DEFAULT_SESSIONS_DIR) -> list[SessionInfo]:
    """The sessions in ``sessions_dir`` (sorted by name) with their throw counts, for the panel.

    Cheap: counts lines rather than parsing records.  Folders whose name is not a valid session
    name (the hidden folders of sessions being created among them) are skipped; a damaged
    folder -- ``meta.json`` missing, not UTF-8, not valid JSON (nested too deeply, ...), a
    folder or a symlink; ``throws.jsonl`` missing, a folder or a symlink; ``.lock`` a folder
    or a symlink -- is listed with its ``problem`` and ``file``: one bad folder never hides
    the others.
    """
    base = Path(sessions_dir)
    if not base.is_dir():
        return []
    out: list[SessionInfo] = []
    for entry in sorted(base.iterdir()):
        try:
            validate_session_name(entry.name)
        except ValueError:
            continue
        try:
            if entry.is_symlink() or not entry.is_dir():
                continue
            out.append(_session_info(entry))
        except OSError as exc:  # the folder itself cannot be read
            out.append(SessionInfo(entry.name, 0, None, f"{entry}: {exc.strerror or exc}", entry))
    return out


# --------------------------------------------------------------------------- writing


class SessionWriter:
    """Appends finished throws to a session; holds the session's exclusive lock while open.

    Use :meth:`create` for a new session or :meth:`open` to continue one; both refuse with
    :class:`SessionLockedError` when another writer holds the session.  :meth:`append` returns
    only after the record is written, flushed and fsynced.  Thread-safe (one internal lock).
    """

    def __init__(self, path: Path, meta: dict[str, Any], lock_fd: int, ids: set[int]) -> None:
        """Internal: use :meth:`create` or :meth:`open`."""
        self.path = path
        self.meta = meta
        self._ids = ids
        self._next_id = max(ids) + 1 if ids else 0
        self._mutex = threading.Lock()
        self._fd: int | None = None
        self._lock_fd: int | None = None
        # the caller closes ``lock_fd`` if this raises; only once it succeeds is it ours
        self._fd = _open_session_file(path / THROWS_FILE, os.O_WRONLY | os.O_APPEND)
        self._lock_fd = lock_fd
        #: messages about what :meth:`open` repaired (empty when the file was whole)
        self.repaired: list[str] = []
        #: why the last meta write failed (the throws are on disk), "" when it did not
        self.meta_error = ""

    # -- opening
    @staticmethod
    def _lock(folder: Path, name: str | None = None) -> int:
        lock_path = folder / LOCK_FILE
        fd = _open_session_file(lock_path, os.O_RDWR | os.O_CREAT)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            holder = ""
            with contextlib.suppress(OSError, ValueError):
                holder = os.pread(fd, 64, 0).decode().strip()
            os.close(fd)
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                who = f" (pid {holder})" if holder else ""
                raise SessionLockedError(
                    f"session {name or folder.name!r} is already being written by another "
                    f"writer{who}; lock {lock_path} is held. Close it first or use a new name."
                ) from None
            raise
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        return fd

    @classmethod
    def create(
        cls, name: str, *, meta: Mapping[str, Any], sessions_dir: Path | str = DEFAULT_SESSIONS_DIR
    ) -> SessionWriter:
        """Create ``sessions_dir/name`` with its ``meta.json`` and an empty ``throws.jsonl``.

        Atomic: the session is written in a hidden folder of ``sessions_dir``
        (``.new-NAME.PID.RANDOM``, which :func:`list_sessions` skips) and renamed into place
        once whole, so a process killed while creating it leaves no half-made session under
        ``name`` (the hidden folder it may leave is removed by the next create of ``name``).
        ``meta`` is described in :func:`make_meta`.  ``FileExistsError`` when the session exists.
        """
        full_meta = make_meta(validate_session_name(name), meta)
        base = Path(sessions_dir)
        base.mkdir(parents=True, exist_ok=True)
        folder = session_path(name, base)
        exists = FileExistsError(
            f"session {name!r} already exists in {base}; open it with SessionWriter.open "
            "to append, or choose another name"
        )
        if os.path.lexists(folder):
            raise exists
        _remove_stale_creations(base, name)
        staging = base / f"{_STAGING_PREFIX}{name}.{os.getpid()}.{secrets.token_hex(4)}"
        staging.mkdir()
        try:
            lock_fd = cls._lock(staging, name)
            try:
                fd = _open_session_file(staging / THROWS_FILE, os.O_WRONLY | os.O_CREAT | os.O_EXCL)
                os.fsync(fd)
                os.close(fd)
                write_json_atomic(staging / META_FILE, full_meta)  # fsyncs the staging folder
                try:
                    _rename_noreplace(staging, folder)
                except FileExistsError:
                    raise exists from None
                files.fsync_dir(base)
                return cls(folder, full_meta, lock_fd, set())
            except BaseException:
                os.close(lock_fd)
                raise
        except BaseException:
            shutil.rmtree(staging, ignore_errors=True)  # ours alone (random name); gone if renamed
            raise

    @classmethod
    def open(
        cls,
        name: str,
        sessions_dir: Path | str = DEFAULT_SESSIONS_DIR,
        *,
        check: Callable[[dict[str, Any]], None] | None = None,
    ) -> SessionWriter:
        """Open an existing session to append to it, repairing a torn last record.

        A torn tail is moved to ``throws.jsonl.torn`` (appended, fsynced) and cut from
        ``throws.jsonl``; :attr:`repaired` says what was done (also logged as a warning).  A
        malformed record elsewhere raises :class:`SessionError`: nothing is changed then.
        ``check(meta)``, if given, is called with the session's meta once it is held and its
        files are read, before any repair: what it raises refuses the session unchanged (the
        app's "recorded in another scenario").
        """
        folder = session_path(name, sessions_dir)
        if not folder.is_dir():
            raise FileNotFoundError(
                f"session {name!r} does not exist in {Path(sessions_dir)}; use SessionWriter.create"
            )
        lock_fd = cls._lock(folder)
        try:
            meta = load_meta(folder)
            throws_path = folder / THROWS_FILE
            scan = _scan_throws(throws_path, meta)
            if check is not None:
                check(meta)
            repaired: list[str] = []
            if meta["recorded"] is None:  # schema 1: summarised now, written at the next append
                meta = {**meta, "recorded": record_summary(scan.records)}
            else:
                implied = _meta_of_throws(meta, scan.records)
                if _without_version(implied) != _without_version(meta):
                    # the process died (or the disk was full) between a throw and its meta
                    write_json_atomic(folder / META_FILE, implied)
                    meta = implied
                    repaired.append(
                        f"{folder / META_FILE}: brought in line with the "
                        f"{len(scan.records)} throws on disk (it was written before the last "
                        "of them)"
                    )
            if scan.torn is not None and not scan.torn.strip():  # a blank last line: cut it
                _truncate(throws_path, scan.good_end)
                repaired += [
                    *scan.dropped,
                    f"{throws_path}: truncated to {scan.good_end} bytes (blank lines at the end cut)",
                ]
            elif scan.torn is not None:
                side = throws_path.with_name(throws_path.name + TORN_SUFFIX)
                fd = _open_session_file(side, os.O_WRONLY | os.O_APPEND | os.O_CREAT)
                try:
                    _write_all(fd, scan.torn + b"\n")
                    os.fsync(fd)
                finally:
                    os.close(fd)
                _truncate(throws_path, scan.good_end)
                repaired += [
                    *scan.dropped,
                    f"{throws_path}: truncated to {scan.good_end} bytes; the torn "
                    f"{len(scan.torn)} bytes were moved to {side}",
                ]
            elif scan.missing_newline:
                fd = _open_session_file(throws_path, os.O_WRONLY | os.O_APPEND)
                try:
                    _write_all(fd, b"\n")
                    os.fsync(fd)
                finally:
                    os.close(fd)
                repaired.append(f"{throws_path}: added the missing newline after the last record")
            for message in repaired:
                log.warning("%s", message)
            writer = cls(folder, meta, lock_fd, {r.id for r in scan.records})
            writer.repaired = repaired
            return writer
        except BaseException:
            os.close(lock_fd)
            raise

    # -- writing
    @property
    def name(self) -> str:
        """The session's name."""
        return self.path.name

    @property
    def next_id(self) -> int:
        """One more than the largest throw id written so far (0 for an empty session)."""
        return self._next_id

    @property
    def count(self) -> int:
        """Number of throws in the session (including those there before :meth:`open`)."""
        return len(self._ids)

    @property
    def closed(self) -> bool:
        """True after :meth:`close`."""
        return self._fd is None

    def append(self, record: ThrowRecord) -> None:
        """Append one finished throw; on return it is written, flushed and fsynced.

        ``ValueError`` when the id is already in the session or ``record`` is not a
        :class:`ThrowRecord`.  A failed write is rolled back so the file stays whole.
        """
        if not isinstance(record, ThrowRecord):
            raise ValueError(f"record must be a ThrowRecord, got {type(record).__name__}")
        line = record.to_json_line()
        with self._mutex:
            if self._fd is None:
                raise ValueError(f"session {self.name!r}: writer is closed")
            if record.id in self._ids:
                raise ValueError(f"session {self.name!r} already has a throw with id {record.id}")
            fd = self._fd
            size = os.fstat(fd).st_size
            try:
                _write_all(fd, line)
                os.fsync(fd)
            except BaseException:
                # keep the file whole: cut what part of the line made it, then re-raise
                with contextlib.suppress(OSError):
                    os.ftruncate(fd, size)
                raise
            first = not self._ids
            self._ids.add(record.id)
            self._next_id = max(self._next_id, record.id + 1)
            meta = _meta_after(self.meta, record, first=first)
            if meta != self.meta or self.meta_error:  # the record on disk is the truth
                self.meta = meta
                self._write_meta()

    def _write_meta(self) -> None:
        """Write :attr:`meta`; a failure (a full disk) is logged and kept in
        :attr:`meta_error`, not raised: the throw is on disk, and the meta is written again at
        the next append, or brought in line with the throws when the session is opened."""
        try:
            write_json_atomic(self.path / META_FILE, self.meta)
        except OSError as exc:
            self.meta_error = (
                f"{self.path / META_FILE}: not updated ({exc.strerror or exc}); the throws are "
                "on disk, and the meta is written again at the next throw or when the session "
                "is opened"
            )
            log.warning("%s", self.meta_error)
        else:
            self.meta_error = ""

    def close(self) -> None:
        """Close the file and release the lock.  Safe to call twice."""
        with self._mutex:
            if self._fd is not None:
                os.close(self._fd)
                self._fd = None
            if self._lock_fd is not None:
                os.close(self._lock_fd)  # closing the descriptor releases the flock
                self._lock_fd = None

    def __enter__(self) -> SessionWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:
        with contextlib.suppress(Exception):
            self.close()


#: name prefix of the hidden folder a session is created in (:meth:`SessionWriter.create`)
_STAGING_PREFIX = ".new-"
_RENAME_NOREPLACE = 1  # linux/fs.h


def _rename_noreplace(src: Path, dst: Path) -> None:
    """Rename ``src`` to ``dst``; ``FileExistsError`` if ``dst`` exists (even an empty folder,
    which a plain rename would replace).  ``renameat2(RENAME_NOREPLACE)`` where the C library
    and the file system have it, else a check and a rename."""
    import ctypes

    libc = ctypes.CDLL(None, use_errno=True)
    renameat2 = getattr(libc, "renameat2", None)
    if renameat2 is not None:
        at_fdcwd = -100
        if (
            renameat2(at_fdcwd, os.fsencode(src), at_fdcwd, os.fsencode(dst), _RENAME_NOREPLACE)
            == 0
        ):
            return
        err = ctypes.get_errno()
        if err == errno.EEXIST:
            raise FileExistsError(err, os.strerror(err), os.fspath(dst))
        if err not in (errno.ENOSYS, errno.EINVAL):
            raise OSError(err, os.strerror(err), os.fspath(src))
    if os.path.lexists(dst):
        raise FileExistsError(errno.EEXIST, os.strerror(errno.EEXIST), os.fspath(dst))
    os.rename(src, dst)


def _lock_is_free(folder: Path) -> bool:
    """True when ``folder/.lock`` exists and no process holds it (checked without keeping it)."""
    try:
        fd = os.open(folder / LOCK_FILE, os.O_RDWR | os.O_NOFOLLOW | os.O_CLOEXEC)
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        return False
    finally:
        os.close(fd)
    return True


def _remove_stale_creations(base: Path, name: str) -> None:
    """Remove the hidden folders killed creations of session ``name`` left (lock not held)."""
    for entry in base.glob(f"{_STAGING_PREFIX}{name}.*"):
        if not entry.is_symlink() and entry.is_dir() and _lock_is_free(entry):
            shutil.rmtree(entry, ignore_errors=True)


def _is_unfinished(folder: Path) -> bool:
    """True for a folder an interrupted create of an older vrcatch_web left: no ``meta.json``,
    nothing but ``.lock``, an empty ``throws.jsonl`` and a temporary meta file."""
    try:
        names = os.listdir(folder)
    except OSError:
        return False
    if META_FILE in names:
        return False
    for entry in names:
        path = folder / entry
        if entry == LOCK_FILE or (entry.startswith(f".{META_FILE}.") and entry.endswith(".tmp")):
            continue
        info = path.lstat()
        if entry == THROWS_FILE and stat.S_ISREG(info.st_mode) and info.st_size == 0:
            continue
        return False
    return True


def repair_session(name: str, sessions_dir: Path | str = DEFAULT_SESSIONS_DIR) -> list[str]:
    """``vrcatch-web sessions repair NAME``: what :meth:`SessionWriter.open` repairs (a torn last
    record), and an unfinished creation (no ``meta.json``, no throws: see
    :func:`list_sessions`) removed, so that its name can be used again.  Returns the messages
    (empty when there was nothing to repair); :class:`SessionError` for damage it cannot mend.
    """
    folder = session_path(name, sessions_dir)
    if folder.is_dir() and not folder.is_symlink() and _is_unfinished(folder):
        lock_fd = SessionWriter._lock(folder, name)
        try:
            if not _is_unfinished(folder):  # changed while we took the lock
                raise SessionError(f"{folder}: changed while being repaired; try again")
            shutil.rmtree(folder)
        finally:
            os.close(lock_fd)
        files.fsync_dir(folder.parent)
        return [f"{folder}: removed an unfinished creation (no meta.json, no throws)"]
    with SessionWriter.open(name, sessions_dir) as writer:
        return list(writer.repaired)


def _meta_of_throws(meta: dict[str, Any], records: Sequence[ThrowRecord]) -> dict[str, Any]:
    """The meta ``records`` make of a session's ``meta``: the first throw's fields and the
    values ``recorded`` (what :meth:`SessionWriter.append` writes after each of them)."""
    if not records:
        return meta
    out = {**meta, "recorded": {}}
    for index, record in enumerate(records):
        out = _meta_after(out, record, first=index == 0)
    return out


def _without_version(meta: Mapping[str, Any]) -> dict[str, Any]:
    return {key: value for key, value in meta.items() if key != "schema_version"}


def _meta_after(meta: dict[str, Any], record: ThrowRecord, *, first: bool) -> dict[str, Any]:
    """The session's meta once ``record`` is in it: the first throw's input, time scale,
    simulated and catch mode become the session's; ``recorded`` gains the values it brings."""
    out = dict(meta)
    if first:
        for key in ("input", "time_scale", "simulated", "catch_with"):
            out[key] = getattr(record, key)
    recorded = {key: list(values) for key, values in (meta["recorded"] or {}).items()}
    for key in RECORDED_KEYS:
        values = recorded.setdefault(key, [])
        if getattr(record, key) not in values:
            values.append(getattr(record, key))
    out["recorded"] = recorded
    out["schema_version"] = SCHEMA_VERSION  # an older session holds this schema's lines from now
    return out
