"""Recorded sessions on real files: round trip, pandas, kill -9, torn tails, locks, validation."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import vrcatch_web
from vrcatch_web.sessions import (
    SCHEMA_VERSION,
    SessionError,
    SessionLockedError,
    SessionWriter,
    ThrowRecord,
    caught_pairs,
    caught_records,
    describe_changes,
    list_sessions,
    load_session,
    validate_session_name,
)

META = {
    "scenario": {"gravity": [0.0, 0.0, -9.81], "launch": [3.0, 0.0, 1.0]},
    "input": "simulated:seed=1",
    "calibration": None,
    "time_scale": 0.5,
    "simulated": True,
    "extra": {"operator": "test"},
}


def make_record(
    throw_id: int,
    *,
    outcome: str = "caught",
    samples: int = 240,
    seed: int | None = None,
    **fields: object,
) -> ThrowRecord:
    """A throw with random (but seeded) series: ~1 s at 240 Hz by default."""
    rng = np.random.default_rng(throw_id)
    hand = rng.normal(size=(samples, 3))
    hand[:3] = np.nan  # no hand sample yet at the start of the throw
    caught = outcome == "caught"
    return ThrowRecord(
        id=throw_id,
        seed=throw_id * 7 + 1 if seed is None else seed,
        start=[3.0, 0.0, 1.0],
        velocity=rng.normal(size=3),
        outcome=outcome,
        catch_time=0.75 if caught else None,
        catch_tcp=rng.normal(size=3) if caught else None,
        series={
            "t": np.arange(samples) / 240.0,
            "ball": rng.normal(size=(samples, 3)),
            "hand": hand,
            "grip": (np.arange(samples) > samples // 2).astype(float),
            "q": rng.normal(size=(samples, 6)),
        },
        extra={"n": np.int64(throw_id)},
        **{"input": "simulated:seed=1", "simulated": True, "time_scale": 0.5, **fields},
    )


def assert_same(a: ThrowRecord, b: ThrowRecord) -> None:
    assert (a.id, a.seed, a.outcome, a.catch_time, a.time_scale) == (
        b.id,
        b.seed,
        b.outcome,
        b.catch_time,
        b.time_scale,
    )
    np.testing.assert_array_equal(a.start, b.start)
    np.testing.assert_array_equal(a.velocity, b.velocity)
    if a.catch_tcp is None:
        assert b.catch_tcp is None
    else:
        np.testing.assert_array_equal(a.catch_tcp, b.catch_tcp)
    assert a.series.keys() == b.series.keys()
    for key in a.series:
        np.testing.assert_array_equal(a.series[key], b.series[key])  # NaN == NaN here
    assert a.extra == b.extra


def write_session(tmp_path: Path, name: str = "demo", outcomes=("caught", "missed", "caught")):
    records = [make_record(i, outcome=o) for i, o in enumerate(outcomes)]
    with SessionWriter.create(name, meta=META, sessions_dir=tmp_path) as writer:
        for record in records:
            writer.append(record)
    return records


# --------------------------------------------------------------------------- names


@pytest.mark.parametrize("name", ["demo", "run-2024_01", "a", "v1.2", "A9", "x" * 64])
def test_valid_names_pass(name: str) -> None:
    assert validate_session_name(name) == name


@pytest.mark.parametrize(
    ("name", "why"),
    [
        ("", "empty"),
        (".", "start with '.'"),
        ("..", "'..'"),
        ("../etc", "separator"),
        ("a/b", "separator"),
        ("a\\b", "separator"),
        ("/abs", "separator"),
        (".hidden", "start with '.'"),
        ("a..b", "'..'"),
        ("x" * 65, "at most 64"),
        ("with space", "letters, digits"),
        ("caf\u00e9", "letters, digits"),
        ("nul\0", "separator"),
        ("semi;colon", "letters, digits"),
    ],
)
def test_bad_names_refused(name: str, why: str) -> None:
    with pytest.raises(ValueError, match=why):
        validate_session_name(name)


def test_bad_name_never_touches_the_disk(tmp_path: Path) -> None:
    sessions = tmp_path / "sessions"
    with pytest.raises(ValueError):
        SessionWriter.create("../escape", meta=META, sessions_dir=sessions)
    assert not (tmp_path / "escape").exists()
    with pytest.raises(ValueError, match="separator"):
        load_session("../escape", sessions)  # a string is always a name, never a path


def test_symlinked_session_outside_is_refused(tmp_path: Path) -> None:
    outside = tmp_path / "outside"
    write_session(outside, "real")
    sessions = tmp_path / "sessions"
    sessions.mkdir()
    (sessions / "link").symlink_to(outside / "real")
    with pytest.raises(ValueError, match="outside"):
        load_session("link", sessions)
    with pytest.raises(ValueError, match="outside"):
        SessionWriter.open("link", sessions)
    assert [s.name for s in list_sessions(sessions)] == []


# --------------------------------------------------------------------------- round trip


def test_round_trip_keeps_every_field(tmp_path: Path) -> None:
    records = write_session(tmp_path, outcomes=("caught", "missed", "unreachable", "caught"))
    session = load_session("demo", tmp_path)
    assert session.dropped == []
    assert session.name == "demo"
    assert len(session.throws) == 4
    for written, loaded in zip(records, session.throws, strict=True):
        assert_same(written, loaded)
    assert np.isnan(session.throws[0].series["hand"][:3]).all()
    meta = session.meta
    assert meta["schema_version"] == SCHEMA_VERSION
    assert meta["software_version"] == vrcatch_web.__version__
    assert meta["scenario"] == META["scenario"]
    assert (meta["input"], meta["time_scale"], meta["simulated"]) == ("simulated:seed=1", 0.5, True)
    assert meta["calibration"] is None and meta["extra"] == {"operator": "test"}
    # the meta file is plain JSON, and no temporary file was left behind
    assert json.loads((tmp_path / "demo" / "meta.json").read_text())["name"] == "demo"
    assert sorted(p.name for p in (tmp_path / "demo").iterdir()) == [
        ".lock",
        "meta.json",
        "throws.jsonl",
    ]
    # loading by path works too
    assert len(load_session(tmp_path / "demo").throws) == 4


def test_meta_accepts_objects_and_refuses_unknown_fields(tmp_path: Path) -> None:
    class Calibration:
        def to_dict(self) -> dict:
            return {"scale": np.float64(1.5), "rotation": np.eye(3)}

    meta = {**META, "calibration": Calibration()}
    SessionWriter.create("cal", meta=meta, sessions_dir=tmp_path).close()
    loaded = load_session("cal", tmp_path).meta["calibration"]
    assert loaded == {"scale": 1.5, "rotation": np.eye(3).tolist()}
    with pytest.raises(ValueError, match="unknown fields \\['operator'\\]"):
        SessionWriter.create("bad", meta={**META, "operator": "x"}, sessions_dir=tmp_path)
    with pytest.raises(ValueError, match="'input' is required"):
        SessionWriter.create("bad", meta={"scenario": {}}, sessions_dir=tmp_path)
    with pytest.raises(ValueError, match="time_scale"):
        SessionWriter.create("bad", meta={**META, "time_scale": 0}, sessions_dir=tmp_path)
    assert not (tmp_path / "bad").exists()


def test_pandas_one_liner_loads_the_throws(tmp_path: Path) -> None:
    pd = pytest.importorskip("pandas")
    records = write_session(tmp_path, outcomes=("caught", "missed", "unreachable"))
    df = pd.read_json(tmp_path / "demo" / "throws.jsonl", lines=True)  # the documented one-liner
    assert list(df["id"]) == [0, 1, 2]
    assert list(df["outcome"]) == ["caught", "missed", "unreachable"]
    assert df["catch_t"].dtype == float and df["catch_t"].isna().tolist() == [False, True, True]
    np.testing.assert_allclose(np.stack(df["velocity"]), np.stack([r.velocity for r in records]))
    assert np.asarray(df["q"][0]).shape == (240, 6)
    # pandas' fast float parser is good to ~1e-15 (``precise_float=True`` makes it exact)
    np.testing.assert_allclose(np.asarray(df["t"][2]), records[2].series["t"], rtol=1e-12)
    exact = pd.read_json(tmp_path / "demo" / "throws.jsonl", lines=True, precise_float=True)
    np.testing.assert_array_equal(np.asarray(exact["t"][2]), records[2].series["t"])


def test_pandas_one_liner_with_no_catch_keeps_catch_t_numeric(tmp_path: Path) -> None:
    """A column named ``*_time`` holding only nulls would become datetimes in pandas."""
    pd = pytest.importorskip("pandas")
    write_session(tmp_path, outcomes=("missed", "missed"))
    df = pd.read_json(tmp_path / "demo" / "throws.jsonl", lines=True)
    assert not pd.api.types.is_datetime64_any_dtype(df["catch_t"])


def test_open_appends_and_continues_ids(tmp_path: Path) -> None:
    write_session(tmp_path)
    with SessionWriter.open("demo", tmp_path) as writer:
        assert writer.repaired == []
        assert (writer.count, writer.next_id) == (3, 3)
        writer.append(make_record(writer.next_id))
        with pytest.raises(ValueError, match="already has a throw with id 1"):
            writer.append(make_record(1))
    assert [r.id for r in load_session("demo", tmp_path).throws] == [0, 1, 2, 3]
    with pytest.raises(ValueError, match="writer is closed"):
        writer.append(make_record(9))


def test_create_existing_and_open_missing_are_refused(tmp_path: Path) -> None:
    write_session(tmp_path)
    with pytest.raises(FileExistsError, match=r"SessionWriter\.open"):
        SessionWriter.create("demo", meta=META, sessions_dir=tmp_path)
    with pytest.raises(FileNotFoundError, match=r"SessionWriter\.create"):
        SessionWriter.open("nope", tmp_path)
    with pytest.raises(SessionError, match="no folder"):
        load_session("nope", tmp_path)


def test_caught_pairs_and_list_sessions(tmp_path: Path) -> None:
    first = write_session(tmp_path, "a", outcomes=("caught", "missed", "caught"))
    second = write_session(tmp_path, "b", outcomes=("unreachable", "caught"))
    write_session(tmp_path, "c", outcomes=("missed",))
    a, b, c = (load_session(n, tmp_path) for n in "abc")
    velocities, tcps = caught_pairs(a)
    assert velocities.shape == tcps.shape == (2, 3)
    np.testing.assert_array_equal(velocities[1], first[2].velocity)
    np.testing.assert_array_equal(tcps[1], first[2].catch_tcp)
    velocities, tcps = caught_pairs([a, b])
    assert velocities.shape == (3, 3)
    np.testing.assert_array_equal(tcps[2], second[1].catch_tcp)
    assert caught_pairs(c)[0].shape == (0, 3)
    with pytest.raises(ValueError, match="Session"):
        caught_pairs([a, "b"])

    (tmp_path / ".hidden").mkdir()
    (tmp_path / "broken").mkdir()
    (tmp_path / "broken" / "meta.json").write_text("{")
    (tmp_path / "broken" / "throws.jsonl").write_text("")
    infos = {info.name: info for info in list_sessions(tmp_path)}
    assert sorted(infos) == ["a", "b", "broken", "c"]
    assert (infos["a"].throws, infos["b"].throws, infos["c"].throws) == (3, 2, 1)
    assert infos["a"].problem is None and infos["a"].created == a.meta["created"]
    assert "not valid JSON" in infos["broken"].problem
    assert list_sessions(tmp_path / "absent") == []


# --------------------------------------------------------------------------- who caught


def test_the_robots_own_catches_never_enter_the_data_set(tmp_path: Path) -> None:
    records = [
        make_record(0),
        make_record(1, controller="policy"),
        make_record(2, outcome="missed", controller="policy"),
        make_record(3),
    ]
    with SessionWriter.create("mixed", meta=META, sessions_dir=tmp_path) as writer:
        for record in records:
            writer.append(record)
    session = load_session("mixed", tmp_path)
    assert [r.controller for r in session.throws] == ["operator", "policy", "policy", "operator"]
    velocities, tcps = caught_pairs(session)
    np.testing.assert_array_equal(velocities, np.stack([records[0].velocity, records[3].velocity]))
    np.testing.assert_array_equal(tcps[1], records[3].catch_tcp)
    both = caught_records(session, controllers=("operator", "policy"))
    assert [r.id for r in both] == [0, 1, 3]
    assert [r.id for r in caught_records(session, controllers=["policy"])] == [1]
    for bad in ((), "operator", ("robot",)):
        with pytest.raises(ValueError, match="controllers must be"):
            caught_pairs(session, controllers=bad)
    assert session.meta["recorded"]["controller"] == ["operator", "policy"]


def _as_schema_1(folder: Path) -> None:
    """Rewrite a session as vrcatch_web wrote it before schema 2 (the old autonomous mark in
    ``extra``, no per-throw controller / input / catch mode, no catch mode in the meta)."""
    meta = json.loads((folder / "meta.json").read_text())
    for key in ("catch_with", "recorded", "physics"):
        del meta[key]
    meta["schema_version"] = 1
    (folder / "meta.json").write_text(json.dumps(meta))
    lines = []
    for line in (folder / "throws.jsonl").read_text().splitlines():
        record = json.loads(line)
        mode = "autonomous" if record["controller"] == "policy" else "demonstration"
        for key in ("controller", "input", "simulated", "catch_with"):
            del record[key]
        record["extra"] = {"mode": mode, "input": "mouse"}
        lines.append(json.dumps(record) + "\n")
    (folder / "throws.jsonl").write_text("".join(lines))


def test_schema_2_sessions_are_the_paper_model_and_become_schema_3(tmp_path: Path) -> None:
    """A session written before the meta named its world model reads as the paper's; its next
    throw rewrites the meta in this schema, ``physics`` included."""
    with SessionWriter.create("old", meta=META, sessions_dir=tmp_path) as writer:
        writer.append(make_record(0))
    meta = json.loads((tmp_path / "old" / "meta.json").read_text())
    assert meta["physics"] == "paper"
    del meta["physics"]
    meta["schema_version"] = 2
    (tmp_path / "old" / "meta.json").write_text(json.dumps(meta))
    session = load_session("old", tmp_path)
    assert session.meta["schema_version"] == 2 and session.meta["physics"] == "paper"
    with SessionWriter.open("old", tmp_path) as writer:
        writer.append(make_record(1))
    again = json.loads((tmp_path / "old" / "meta.json").read_text())
    assert again["schema_version"] == SCHEMA_VERSION == 3 and again["physics"] == "paper"
    assert [r.id for r in load_session("old", tmp_path).throws] == [0, 1]


def test_schema_1_sessions_read_as_before_and_take_new_throws(tmp_path: Path) -> None:
    with SessionWriter.create("old", meta=META, sessions_dir=tmp_path) as writer:
        writer.append(make_record(0))
        writer.append(make_record(1, controller="policy"))
        writer.append(make_record(2, outcome="missed"))
    _as_schema_1(tmp_path / "old")
    session = load_session("old", tmp_path)
    assert session.meta["schema_version"] == 1 and session.meta["catch_with"] == "gripper"
    # without the field a throw is the operator's, unless the old mark says autonomous
    assert [r.controller for r in session.throws] == ["operator", "policy", "operator"]
    assert {(r.input, r.simulated, r.catch_with) for r in session.throws} == {
        ("mouse", True, "gripper")  # simulated: the session's meta says so
    }
    assert session.meta["recorded"] == {
        "input": ["mouse"],
        "time_scale": [0.5],
        "simulated": [True],
        "catch_with": ["gripper"],
        "controller": ["operator", "policy"],
    }
    assert [r.id for r in caught_records(session)] == [0]

    with SessionWriter.open("old", tmp_path) as writer:
        writer.append(make_record(3, catch_with="hand", time_scale=1.0))
    again = load_session("old", tmp_path)
    assert again.meta["schema_version"] == SCHEMA_VERSION
    assert [r.controller for r in again.throws] == ["operator", "policy", "operator", "operator"]
    assert again.meta["recorded"]["catch_with"] == ["gripper", "hand"]
    assert again.meta["recorded"]["input"] == ["mouse", "simulated:seed=1"]

    record = json.loads(throws_file(tmp_path, "old").read_text().splitlines()[0])
    record["controller"] = "operator"  # one new field without the others: not a schema
    lines = throws_file(tmp_path, "old").read_text().splitlines()
    lines[0] = json.dumps(record)
    throws_file(tmp_path, "old").write_text("\n".join(lines) + "\n")
    with pytest.raises(SessionError, match=r"line 1: record keys .*missing \['input'"):
        load_session("old", tmp_path)


# --------------------------------------------------------------------------- what the meta says


def test_the_meta_describes_what_was_recorded(tmp_path: Path) -> None:
    """The app's settings when the session was created are replaced by the first throw's;
    a later change of input, time scale or catch mode is listed in ``recorded``."""
    created = {**META, "input": "mouse", "time_scale": 0.25, "simulated": False}
    with SessionWriter.create("live", meta=created, sessions_dir=tmp_path) as writer:
        on_disk = load_session("live", tmp_path).meta
        assert (on_disk["input"], on_disk["time_scale"], on_disk["simulated"]) == (
            "mouse",
            0.25,
            False,
        )
        assert on_disk["recorded"]["time_scale"] == []
        writer.append(make_record(0, input="simulated", simulated=True, time_scale=1.0))
        meta = load_session("live", tmp_path).meta
        assert (meta["input"], meta["time_scale"], meta["simulated"], meta["catch_with"]) == (
            "simulated",
            1.0,
            True,
            "gripper",
        )
        writer.append(make_record(1, input="simulated", simulated=True, time_scale=1.0))
        assert load_session("live", tmp_path).meta == meta  # nothing new: not rewritten
        writer.append(
            make_record(2, input="mouse", simulated=False, time_scale=0.5, catch_with="hand")
        )
    meta = load_session("live", tmp_path).meta
    assert (meta["input"], meta["time_scale"], meta["simulated"]) == ("simulated", 1.0, True)
    assert meta["recorded"] == {
        "input": ["simulated", "mouse"],
        "time_scale": [1.0, 0.5],
        "simulated": [True, False],
        "catch_with": ["gripper", "hand"],
        "controller": ["operator"],
    }


def test_simulated_defaults_to_the_input() -> None:
    from vrcatch_web.sessions import input_is_simulated, make_meta

    assert make_meta("a", {**META, "input": "mouse"})["simulated"] is True  # given: kept
    base = {k: v for k, v in META.items() if k != "simulated"}
    assert make_meta("a", {**base, "input": "simulated:seed=2"})["simulated"] is True
    assert make_meta("a", {**base, "input": "replay:demo"})["simulated"] is True
    assert make_meta("a", {**base, "input": "patriot:/dev/ttyUSB0"})["simulated"] is False
    assert not input_is_simulated("mouse")


# --------------------------------------------------------------------------- what changed


def test_describe_changes_names_the_added_throws(tmp_path: Path) -> None:
    import hashlib

    write_session(tmp_path, "demo", outcomes=("caught", "caught"))
    digest = hashlib.sha256(throws_file(tmp_path).read_bytes()).hexdigest()
    trained = [{"name": "demo", "throws_sha256": digest, "catches": 2}]
    assert describe_changes(trained, tmp_path) == []
    with SessionWriter.open("demo", tmp_path) as writer:
        writer.append(make_record(2, controller="policy"))
        writer.append(make_record(3, controller="policy", outcome="missed"))
        writer.append(make_record(4))
    (message,) = describe_changes(trained, tmp_path)
    assert "'demo': 3 throw(s) added since the model was trained" in message
    assert "2 of them the robot's own" in message and "1 new caught demonstration" in message

    path = throws_file(tmp_path)
    path.write_bytes(path.read_bytes().replace(b'"id":0', b'"id":9', 1))
    (message,) = describe_changes(trained, tmp_path)
    assert "edited since the model was trained" in message
    (message,) = describe_changes([{"name": "gone", "throws_sha256": digest}], tmp_path)
    assert "'gone' cannot be read" in message


def test_experiment1_refusal_says_what_changed_and_what_to_do(tmp_path: Path) -> None:
    """The content-hash check of Experiment 1 with the real data set of a real session."""
    import dataclasses
    from types import SimpleNamespace

    from vrcatch_web import experiments, world
    from vrcatch_web.learning import Dataset

    meta = {**META, "scenario": world.DEFAULT_SCENARIO.to_dict()}
    with SessionWriter.create("demo", meta=meta, sessions_dir=tmp_path) as writer:
        writer.append(make_record(0))
        writer.append(make_record(1))
    before = Dataset.from_sessions(["demo"], sessions_dir=tmp_path)
    model = SimpleNamespace(
        provenance={
            "dataset_sha256": before.sha256,
            "dataset_size": len(before),
            "sessions": [dataclasses.asdict(src) for src in before.sources],
        }
    )
    with SessionWriter.open("demo", tmp_path) as writer:
        writer.append(make_record(2, controller="policy"))  # the robot's: left out
    after = Dataset.from_sessions(["demo"], sessions_dir=tmp_path)
    assert after.sha256 == before.sha256
    with SessionWriter.open("demo", tmp_path) as writer:
        writer.append(make_record(3))  # a new demonstration: the data set changed
    changed = Dataset.from_sessions(["demo"], sessions_dir=tmp_path)
    with pytest.raises(ValueError) as refused:
        experiments.experiment1(model, changed, sessions_dir=tmp_path)
    message = str(refused.value)
    assert "2 throw(s) added since the model was trained, 1 of them the robot's own" in message
    assert "it has 3 pairs, the model's had 2" in message
    assert "Train a new model" in message and "new session" in message


# --------------------------------------------------------------------------- record validation


def test_record_copies_inputs_and_is_read_only() -> None:
    hand = np.zeros((4, 3))
    record = ThrowRecord(
        id=0,
        seed=0,
        start=np.zeros(3),
        velocity=np.ones(3),
        outcome="missed",
        catch_time=None,
        catch_tcp=None,
        time_scale=1.0,
        series={
            "t": np.arange(4.0),
            "ball": np.zeros((4, 3)),
            "hand": hand,
            "grip": np.array([False, False, True, True]),
            "q": np.zeros((4, 6)).T.copy().T,  # Fortran order is accepted
        },
    )
    hand[0, 0] = 5.0
    assert record.series["hand"][0, 0] == 0.0
    with pytest.raises(ValueError):
        record.series["hand"][0, 0] = 1.0
    assert record.series["grip"].tolist() == [0.0, 0.0, 1.0, 1.0]
    assert record.n_samples == 4 and record.extra == {}


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"id": -1}, "'id' must be >= 0"),
        ({"id": 1.0}, "'id' must be an integer"),
        ({"seed": 2**64}, "'seed' must be in"),
        ({"outcome": "dropped"}, "'outcome' must be one of"),
        ({"catch_time": None}, "caught throw needs"),
        ({"outcome": "missed"}, "must have null 'catch_t'"),
        ({"velocity": [1.0, 2.0]}, "'velocity' must have shape \\(3\\)"),
        ({"start": [0.0, np.nan, 0.0]}, "'start' holds NaN"),
        ({"time_scale": 0.0}, "'time_scale' must be a positive"),
        ({"catch_time": -0.1}, "'catch_t' is a flight time, >= 0 s"),
        ({"controller": "policy", "catch_with": "hand"}, "'gripper' for the policy's throws"),
        ({"extra": {"x": object()}}, "'extra' is not plain JSON"),
        ({"extra": {"x": float("nan")}}, "'extra' is not plain JSON"),
        # json writes it, the line's orjson does not: the throw was lost at its append
        ({"extra": {"ticks": 2**64}}, "'extra' is not plain JSON: Integer exceeds 64-bit"),
    ],
)
def test_record_fields_are_validated(change: dict, message: str) -> None:
    base = make_record(0, samples=5)
    fields = {
        "id": base.id,
        "seed": base.seed,
        "start": base.start,
        "velocity": base.velocity,
        "outcome": base.outcome,
        "catch_time": base.catch_time,
        "catch_tcp": base.catch_tcp,
        "time_scale": base.time_scale,
        "series": dict(base.series),
        "extra": base.extra,
    }
    with pytest.raises(ValueError, match=message):
        ThrowRecord(**{**fields, **change})


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("ball", np.zeros((5, 2)), "'ball' must have shape \\(5, 3\\), got \\(5, 2\\)"),
        ("q", np.zeros((4, 6)), "'q' has 4 samples but 't' has 5"),
        ("t", np.array([0.0, 2.0, 1.0, 3.0, 4.0]), "non-decreasing"),
        ("t", np.array([0.0, np.nan, 1.0, 3.0, 4.0]), "'t' holds NaN"),
        ("hand", np.full((5, 3), np.inf), "'hand' holds an infinite"),
        ("grip", ["open"] * 5, "'grip' must hold numbers"),
    ],
)
def test_series_are_validated(key: str, value, message: str) -> None:
    base = make_record(0, samples=5)
    series = {**base.series, key: value}
    with pytest.raises(ValueError, match=message):
        ThrowRecord(
            id=0,
            seed=0,
            start=base.start,
            velocity=base.velocity,
            outcome="missed",
            catch_time=None,
            catch_tcp=None,
            time_scale=1.0,
            series=series,
        )
    with pytest.raises(ValueError, match="unknown \\['tcp'\\]"):
        ThrowRecord(
            id=0,
            seed=0,
            start=base.start,
            velocity=base.velocity,
            outcome="missed",
            catch_time=None,
            catch_tcp=None,
            time_scale=1.0,
            series={**base.series, "tcp": np.zeros((5, 3))},
        )


# --------------------------------------------------------------------------- damaged files


def throws_file(tmp_path: Path, name: str = "demo") -> Path:
    return tmp_path / name / "throws.jsonl"


def test_torn_last_record_is_dropped_reported_and_repaired(tmp_path: Path) -> None:
    write_session(tmp_path)
    path = throws_file(tmp_path)
    whole = path.read_bytes()
    torn = make_record(3).to_json_line()[:1000]  # a write cut short by a crash
    path.write_bytes(whole + torn)

    session = load_session("demo", tmp_path)
    assert [r.id for r in session.throws] == [0, 1, 2]
    assert len(session.dropped) == 1
    assert "line 4" in session.dropped[0] and "torn" in session.dropped[0]
    assert "1000 bytes" in session.dropped[0] and "no trailing newline" in session.dropped[0]
    assert path.read_bytes() == whole + torn  # loading never changes the file

    with SessionWriter.open("demo", tmp_path) as writer:
        assert any("moved to" in m for m in writer.repaired)
        assert any("line 4" in m for m in writer.repaired)
        assert path.read_bytes() == whole
        side = path.with_name("throws.jsonl.torn")
        assert side.read_bytes() == torn + b"\n"  # kept, never silently thrown away
        writer.append(make_record(3))
    session = load_session("demo", tmp_path)
    assert [r.id for r in session.throws] == [0, 1, 2, 3] and session.dropped == []


@pytest.mark.parametrize(
    "tail",
    [b"\0" * 64, b'{"id": 3, "seed"', b'{"id": 3}garbage\n', b"\xff\xfe\n", b"[NaN]\n"],
    ids=["zero-fill", "cut", "garbage-newline", "bad-utf8", "nan-constant"],
)
def test_other_torn_tails_are_dropped(tmp_path: Path, tail: bytes) -> None:
    write_session(tmp_path)
    path = throws_file(tmp_path)
    path.write_bytes(path.read_bytes() + tail)
    session = load_session("demo", tmp_path)
    assert len(session.throws) == 3 and "line 4" in session.dropped[0]
    SessionWriter.open("demo", tmp_path).close()
    assert load_session("demo", tmp_path).dropped == []


def test_malformed_record_in_the_middle_is_refused(tmp_path: Path) -> None:
    write_session(tmp_path, outcomes=("caught", "missed", "caught", "missed"))
    path = throws_file(tmp_path)
    lines = path.read_bytes().split(b"\n")
    lines[1] = lines[1][:-40]  # line 2 damaged, lines 3 and 4 whole
    damaged = b"\n".join(lines)
    path.write_bytes(damaged)
    with pytest.raises(SessionError, match=r"throws\.jsonl line 2: malformed record"):
        load_session("demo", tmp_path)
    with pytest.raises(SessionError, match="line 2"):
        SessionWriter.open("demo", tmp_path)
    assert path.read_bytes() == damaged  # refused: nothing changed, nothing half-read
    assert not path.with_name("throws.jsonl.torn").exists()


@pytest.mark.parametrize("tail", [b"\n", b"\n \n\n", b"\t"], ids=["one", "several", "no-newline"])
def test_blank_lines_at_the_end_are_ignored_and_cut_by_a_repair(tmp_path: Path, tail) -> None:
    """An editor's or ``echo >>``'s blank lines after the last record: loaded without them,
    and cut when the session is opened, so the next throw is not appended after a blank line
    (which then made the whole session unreadable)."""
    write_session(tmp_path)
    path = throws_file(tmp_path)
    whole = path.read_bytes()
    path.write_bytes(whole + tail)
    session = load_session("demo", tmp_path)
    assert len(session.throws) == 3 and session.dropped == [
        f"{path} line 4: blank line(s) at the end ignored"
    ]
    assert [info.throws for info in list_sessions(tmp_path)] == [3]  # not counted as throws
    with SessionWriter.open("demo", tmp_path) as writer:
        assert any("blank lines at the end cut" in m for m in writer.repaired)
        assert path.read_bytes() == whole
        writer.append(make_record(3))
    session = load_session("demo", tmp_path)
    assert [r.id for r in session.throws] == [0, 1, 2, 3] and session.dropped == []
    assert not path.with_name("throws.jsonl.torn").exists()  # nothing there to keep


def test_a_meta_that_cannot_be_written_loses_no_throw(tmp_path: Path) -> None:
    """The meta is rewritten after a throw is on disk; when that fails (here: a folder where
    meta.json goes, so its atomic rename fails), the throw is kept and reported as written,
    the failure is said, the next throw writes the meta again, and a session opened with a
    meta older than its throws (the process killed between the two) has it brought in line."""
    write_session(tmp_path)
    meta_path = tmp_path / "demo" / "meta.json"
    old_meta = meta_path.read_bytes()
    with SessionWriter.open("demo", tmp_path) as writer:
        meta_path.unlink()
        meta_path.mkdir()
        writer.append(make_record(3, input="mouse"))  # no exception: the throw is on disk
        assert "meta.json: not updated" in writer.meta_error
        meta_path.rmdir()
        meta_path.write_bytes(old_meta)
        writer.append(make_record(4, input="mouse"))  # the meta written again
        assert writer.meta_error == ""
    assert json.loads(meta_path.read_text())["recorded"]["input"] == ["simulated:seed=1", "mouse"]
    assert [r.id for r in load_session("demo", tmp_path).throws] == [0, 1, 2, 3, 4]

    meta_path.write_bytes(old_meta)  # as a kill between the last throw and its meta leaves it
    assert load_session("demo", tmp_path).meta["recorded"]["input"] == ["simulated:seed=1"]
    with SessionWriter.open("demo", tmp_path) as writer:
        assert writer.repaired == [f"{meta_path}: brought in line with the 5 throws on disk "
                                   "(it was written before the last of them)"]  # fmt: skip
    assert json.loads(meta_path.read_text())["recorded"]["input"] == ["simulated:seed=1", "mouse"]
    with SessionWriter.open("demo", tmp_path) as writer:
        assert writer.repaired == []  # in line now: nothing rewritten


def test_blank_line_in_the_middle_is_refused(tmp_path: Path) -> None:
    write_session(tmp_path)
    path = throws_file(tmp_path)
    lines = path.read_bytes().split(b"\n")
    path.write_bytes(b"\n".join([lines[0], b"", *lines[1:]]))
    with pytest.raises(SessionError, match="line 2"):
        load_session("demo", tmp_path)


def test_complete_last_record_with_wrong_schema_is_refused_not_dropped(tmp_path: Path) -> None:
    write_session(tmp_path)
    path = throws_file(tmp_path)
    record = make_record(3).to_json_dict()
    record["ball"] = [row[:2] for row in record["ball"]]
    path.write_bytes(path.read_bytes() + json.dumps(record).encode() + b"\n")
    with pytest.raises(
        SessionError, match=r"line 4: field 'ball' must have shape \(240, 3\), got \(240, 2\)"
    ):
        load_session("demo", tmp_path)


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda r: r.pop("velocity"), "missing \\['velocity'\\]"),
        (lambda r: r.update(colour="red"), "unknown \\['colour'\\]"),
        (lambda r: r.update(id="0"), "'id' must be an integer"),
        (lambda r: r.update(grip=["x"] * len(r["t"])), "'grip' must hold numbers"),
        (lambda r: r.update(hand=[[0, 0], *r["hand"][1:]]), "'hand' is not a regular array"),
        (lambda r: r.update(extra=[]), "'extra' must be a dict"),
        # numpy would read these as 1.0 / 0.0 without a word
        (lambda r: r["velocity"].__setitem__(0, True), "'velocity' must hold numbers, found a"),
        (lambda r: r["q"][5].__setitem__(0, False), "'q' must hold numbers, found a true/false"),
        (lambda r: r["grip"].__setitem__(2, 7.5), "'grip' sample 2 is 7.5: it holds 1"),
        (lambda r: r["grip"].__setitem__(2, None), "'grip' holds NaN/null"),
        (lambda r: r["ball"].__setitem__(4, [None] * 3), "'ball' holds NaN/null"),
        (lambda r: r["hand"][5].__setitem__(1, None), "'hand' sample 5 is partly null"),
    ],
)
def test_loading_validates_types_and_shapes(tmp_path: Path, mutate, message: str) -> None:
    write_session(tmp_path)
    path = throws_file(tmp_path)
    lines = path.read_bytes().split(b"\n")
    record = json.loads(lines[0])
    mutate(record)
    lines[0] = json.dumps(record).encode()
    path.write_bytes(b"\n".join(lines))
    with pytest.raises(SessionError, match=f"line 1: .*{message}"):
        load_session("demo", tmp_path)


def test_duplicate_ids_in_the_file_are_refused(tmp_path: Path) -> None:
    write_session(tmp_path)
    path = throws_file(tmp_path)
    first = path.read_bytes().split(b"\n")[0]
    path.write_bytes(path.read_bytes() + first + b"\n")
    with pytest.raises(SessionError, match="line 4: throw id 0 already used on line 1"):
        load_session("demo", tmp_path)


def test_meta_is_validated(tmp_path: Path) -> None:
    write_session(tmp_path)
    meta_path = tmp_path / "demo" / "meta.json"
    meta = json.loads(meta_path.read_text())
    for change, message in [
        ({"schema_version": 99}, "unknown schema version 99; .* reads versions \\[1, 2, 3\\]"),
        ({"schema_version": "1"}, "'schema_version' must be an integer"),
        ({"time_scale": "fast"}, "'time_scale' must be a number"),
        ({"simulated": "yes"}, "'simulated' must be true or false"),
        ({"created": "yesterday"}, "'created' is not an ISO 8601"),
        ({"colour": "red"}, "unknown fields \\['colour'\\]"),
        ({"physics": "bullet"}, "'physics' must be one of \\['paper', 'mujoco'\\]"),
        ({"physics": "mujoco"}, "'physics' is 'mujoco' but the scenario's physics is 'paper'"),
    ]:
        meta_path.write_text(json.dumps({**meta, **change}))
        with pytest.raises(SessionError, match=message):
            load_session("demo", tmp_path)
    meta_path.unlink()
    with pytest.raises(SessionError, match=r"meta\.json: missing"):
        load_session("demo", tmp_path)


# --------------------------------------------------------------------------- processes

SRC = str(Path(vrcatch_web.__file__).resolve().parents[1])


def run_python(code: str, *args: str, **kwargs) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": SRC}
    return subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(code), *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        **kwargs,
    )


HELPERS = """
    import dataclasses
    import sys
    from pathlib import Path
    sys.path.insert(0, sys.argv[2])
    from test_sessions import META, make_record
    from vrcatch_web.sessions import SessionWriter
    sessions_dir = Path(sys.argv[1])
    """


def test_kill_9_loses_at_most_the_throw_in_flight(tmp_path: Path) -> None:
    code = (
        HELPERS
        + """
    writer = SessionWriter.create("crash", meta=META, sessions_dir=sessions_dir)
    records = [make_record(i % 8, samples=2400) for i in range(8)]  # 10 s throws: long writes
    i = 0
    while True:
        r = records[i % 8]
        writer.append(dataclasses.replace(r, id=i))
        print(i, flush=True)  # only after append returned
        i += 1
    """
    )
    proc = run_python(code, str(tmp_path), str(Path(__file__).parent))
    acknowledged: list[int] = []
    while len(acknowledged) < 25:  # 25 appends acknowledged (or the writer died: see below)
        line = proc.stdout.readline()
        if not line:
            break
        acknowledged.append(int(line))
    time.sleep(0.003)  # land somewhere inside a later append
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert len(acknowledged) == 25, proc.stderr.read()

    session = load_session("crash", tmp_path)
    ids = [r.id for r in session.throws]
    assert ids == list(range(len(ids)))  # every complete record, in order
    assert set(acknowledged) <= set(ids)  # nothing acknowledged was lost
    assert len(session.dropped) <= 1  # at most the throw in flight
    # the lock died with the process: the session can be continued, repaired if needed
    with SessionWriter.open("crash", tmp_path) as writer:
        writer.append(make_record(writer.next_id, samples=10))
    session = load_session("crash", tmp_path)
    assert session.dropped == [] and len(session.throws) == len(ids) + 1


def test_second_process_is_refused(tmp_path: Path) -> None:
    code = (
        HELPERS
        + """
    from vrcatch_web.sessions import SessionLockedError
    try:
        writer = SessionWriter.open("demo", sessions_dir)
    except SessionLockedError as exc:
        print(exc)
        raise SystemExit(3)
    writer.append(make_record(writer.next_id))
    writer.close()
    print("appended")
    """
    )
    write_session(tmp_path)
    with SessionWriter.open("demo", tmp_path) as writer:
        proc = run_python(code, str(tmp_path), str(Path(__file__).parent))
        out, err = proc.communicate()
        assert proc.returncode == 3, err
        assert "'demo' is already being written" in out
        assert f"pid {os.getpid()}" in out
        # a second writer in this process is refused as well
        with pytest.raises(SessionLockedError, match="already being written"):
            SessionWriter.open("demo", tmp_path)
        writer.append(make_record(3))
    proc = run_python(code, str(tmp_path), str(Path(__file__).parent))
    out, err = proc.communicate()
    assert proc.returncode == 0 and "appended" in out, err
    assert [r.id for r in load_session("demo", tmp_path).throws] == [0, 1, 2, 3, 4]


def test_failed_write_is_rolled_back(tmp_path: Path) -> None:
    """A disk that fills mid-record (here: RLIMIT_FSIZE) leaves no torn line behind."""
    code = (
        HELPERS
        + """
    import resource, signal
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    writer = SessionWriter.open("demo", sessions_dir)
    size = (sessions_dir / "demo" / "throws.jsonl").stat().st_size
    resource.setrlimit(resource.RLIMIT_FSIZE, (size + 5000, resource.RLIM_INFINITY))
    try:
        writer.append(make_record(3))
    except OSError as exc:
        print("refused", exc.errno)
    resource.setrlimit(resource.RLIMIT_FSIZE, (resource.RLIM_INFINITY, resource.RLIM_INFINITY))
    writer.append(make_record(4, samples=3))
    writer.close()
    """
    )
    write_session(tmp_path)
    proc = run_python(code, str(tmp_path), str(Path(__file__).parent))
    out, err = proc.communicate()
    assert proc.returncode == 0, err
    assert out.startswith("refused 27")  # EFBIG
    session = load_session("demo", tmp_path)
    assert [r.id for r in session.throws] == [0, 1, 2, 4] and session.dropped == []


def test_command_line_lists_shows_and_repairs(tmp_path: Path, capsys) -> None:
    from vrcatch_web import cli

    parser = cli.build_parser()  # light: the commands import the library when they run

    def main(argv: list[str]) -> int:
        args = parser.parse_args(argv)
        return args.func(args)

    write_session(tmp_path)
    path = throws_file(tmp_path)
    path.write_bytes(path.read_bytes() + b'{"id": 3')
    assert main(["sessions", "list", "--sessions-dir", str(tmp_path)]) == 0
    assert "demo" in capsys.readouterr().out
    assert main(["sessions", "show", "demo", "--sessions-dir", str(tmp_path)]) == 0
    assert "dropped" in capsys.readouterr().out
    # the real command, whose library warnings would reach stderr through logging's last resort
    code = "import sys; from vrcatch_web import cli; sys.exit(cli.main(sys.argv[1:]))"
    said = subprocess.run(
        [sys.executable, "-c", code, "sessions", "repair", "demo", "--sessions-dir", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert said.returncode == 0, said.stderr
    assert "moved to" in said.stdout and "moved to" not in said.stderr  # once, not logged too
    assert main(["sessions", "repair", "nope", "--sessions-dir", str(tmp_path)]) == 1
    assert f"session 'nope' does not exist in {tmp_path}" in capsys.readouterr().out
    assert load_session("demo", tmp_path).dropped == []
    assert main(["sessions", "show", "../demo", "--sessions-dir", str(tmp_path)]) == 1
    capsys.readouterr()
    missing = tmp_path / "nowhere"
    assert main(["sessions", "list", "--sessions-dir", str(missing)]) == 0
    assert f"no sessions: {missing} does not exist" in " ".join(capsys.readouterr().out.split())
    assert main(["sessions", "list", "--sessions-dir", str(path)]) == 1  # a file
    assert "is not a folder" in capsys.readouterr().out


def test_appends_from_other_threads_stay_whole(tmp_path: Path) -> None:
    """The app may hand records to a writer thread; concurrent appends must not interleave."""
    import threading

    records = [make_record(i, samples=240) for i in range(24)]
    with SessionWriter.create("threads", meta=META, sessions_dir=tmp_path) as writer:
        threads = [
            threading.Thread(target=lambda k=k: [writer.append(r) for r in records[k::4]])
            for k in range(4)
        ]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join()
    session = load_session("threads", tmp_path)
    assert session.dropped == [] and sorted(r.id for r in session.throws) == list(range(24))
    for record in session.throws:
        assert_same(records[record.id], record)
