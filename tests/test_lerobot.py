"""LeRobotDataset v3.0 export and import (vrcatch_web/lerobot.py, issue 17).

A session recorded by the simulated operator through the control loop is exported; read back it
gives the pairs of ``sessions.caught_pairs`` exactly, and its files follow LeRobot's v3.0 layout
and schema (``huggingface/lerobot`` ``src/lerobot/datasets``: ``DatasetInfo``,
``DEFAULT_FEATURES``, the episode columns ``_save_episode_metadata`` writes), checked with pyarrow:
``lerobot`` itself is not installed here (it pulls torch 2.10 with CUDA wheels).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import sys
from pathlib import Path

import numpy as np
import pytest

from vrcatch_web import cli, experiments, kinematics, learning, lerobot, sessions, world

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")

DATA = "data/chunk-000/file-000.parquet"
EPISODES = "meta/episodes/chunk-000/file-000.parquet"


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    """A session of 8 operator catches (and its misses), plus one throw of the robot alone."""
    folder = tmp_path_factory.mktemp("sessions")
    experiments.record_demonstrations(8, session="demo", sessions_dir=folder)
    session = sessions.load_session("demo", folder)
    caught = sessions.caught_records(session)[0]
    robot = dataclasses.replace(
        caught, id=max(r.id for r in session.throws) + 1, controller="policy"
    )
    with sessions.SessionWriter.open("demo", folder) as writer:
        writer.append(robot)
    return folder, "demo"


@pytest.fixture(scope="module")
def exported(recorded: tuple[Path, str], tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder, name = recorded
    out = tmp_path_factory.mktemp("export") / "ds"
    code = cli.main(["sessions", "export", name, "--sessions-dir", str(folder), "--out", str(out)])
    assert code == 0
    return out


def test_pairs_read_back_are_the_sessions(recorded: tuple[Path, str], exported: Path) -> None:
    folder, name = recorded
    session = sessions.load_session(name, folder)
    assert any(r.controller == "policy" and r.outcome == "caught" for r in session.throws)
    velocity, tcp = sessions.caught_pairs(session)
    pairs = lerobot.read_pairs(exported)
    assert np.array_equal(pairs.velocities, velocity)
    assert np.array_equal(pairs.tcps, tcp)
    both = sessions.caught_pairs(session, controllers=("operator", "policy"))
    assert np.array_equal(
        lerobot.read_pairs(exported, controllers=("operator", "policy")).tcps, both[1]
    )

    for include_start in (False, True):
        ours = learning.Dataset.from_lerobot(exported, include_start=include_start)
        theirs = learning.Dataset.from_sessions(
            [name], sessions_dir=folder, include_start=include_start
        )
        assert np.array_equal(ours.inputs, theirs.inputs)
        assert np.array_equal(ours.outputs, theirs.outputs)
        assert ours.input_names == theirs.input_names
        assert ours.sources == theirs.sources  # name, throws.jsonl hash, catches
        assert ours.sha256 == theirs.sha256
        assert ours.scenario == theirs.scenario


def test_info_json_follows_v3(recorded: tuple[Path, str], exported: Path) -> None:
    folder, name = recorded
    session = sessions.load_session(name, folder)
    info = json.loads((exported / "meta/info.json").read_text())
    assert info["codebase_version"] == "v3.0"
    assert info["fps"] == 240 == int(world.DEFAULT_SCENARIO.physics_hz)
    assert isinstance(info["fps"], int)
    assert info["total_episodes"] == len(session.throws)
    assert info["total_frames"] == sum(r.n_samples for r in session.throws)
    assert info["total_tasks"] == 1
    assert info["splits"] == {"train": f"0:{len(session.throws)}"}
    assert info["chunks_size"] == 1000
    assert info["data_path"] == "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
    assert info["video_path"] is None
    assert info["robot_type"] == world.DEFAULT_SCENARIO.model
    features = info["features"]
    for key in (
        "observation.flight_time",
        "timestamp",
        "frame_index",
        "episode_index",
        "index",
        "task_index",
    ):
        dtype = "float32" if key in ("timestamp", "observation.flight_time") else "int64"
        assert features[key] == {"dtype": dtype, "shape": [1], "names": None}
    assert features["observation.state"]["shape"] == [9]
    assert len(features["observation.state"]["names"]) == 9
    assert features["action"] == {
        "dtype": "float32",
        "shape": [4],
        "names": ["hand.x", "hand.y", "hand.z", "grip"],
    }


def test_data_parquet_schema_and_indices(recorded: tuple[Path, str], exported: Path) -> None:
    folder, name = recorded
    session = sessions.load_session(name, folder)
    info = json.loads((exported / "meta/info.json").read_text())
    data = pq.read_table(exported / DATA)
    assert data.column_names == list(info["features"])
    for key, feature in info["features"].items():
        kind = data.schema.field(key).type
        if feature["shape"] == [1]:
            assert kind == pa.from_numpy_dtype(np.dtype(feature["dtype"]))
        else:  # a Sequence of fixed length in Hugging Face datasets
            assert kind == pa.list_(
                pa.from_numpy_dtype(np.dtype(feature["dtype"])), feature["shape"][0]
            )
    assert data.num_rows == info["total_frames"]
    assert np.array_equal(data["index"].to_numpy(), np.arange(data.num_rows))
    assert set(data["task_index"].to_numpy()) == {0}

    episodes = pq.read_table(exported / EPISODES).to_pylist()
    assert [e["episode_index"] for e in episodes] == list(range(info["total_episodes"]))
    frame_episode = data["episode_index"].to_numpy()
    frame_index = data["frame_index"].to_numpy()
    state = np.stack(data["observation.state"].to_numpy(zero_copy_only=False))
    action = np.stack(data["action"].to_numpy(zero_copy_only=False))
    timestamp = data["timestamp"].to_numpy()
    flight_time = data["observation.flight_time"].to_numpy()
    sha = hashlib.sha256((folder / name / "throws.jsonl").read_bytes()).hexdigest()
    end = 0
    for episode, record in zip(episodes, session.throws, strict=True):
        lo, hi = episode["dataset_from_index"], episode["dataset_to_index"]
        assert lo == end and hi - lo == episode["length"] == record.n_samples
        end = hi
        assert np.all(frame_episode[lo:hi] == episode["episode_index"])
        assert np.array_equal(frame_index[lo:hi], np.arange(hi - lo))
        assert episode["tasks"] == [lerobot.TASK]
        assert (episode["data/chunk_index"], episode["data/file_index"]) == (0, 0)
        assert (episode["meta/episodes/chunk_index"], episode["meta/episodes/file_index"]) == (0, 0)
        assert episode["session"] == name and episode["session_throws_sha256"] == sha
        assert episode["throw_id"] == record.id and episode["seed"] == record.seed
        assert episode["controller"] == record.controller
        assert episode["outcome"] == record.outcome
        assert episode["launch_velocity"] == record.velocity.tolist()
        assert episode["start"] == record.start.tolist()
        if record.outcome == "caught":
            assert episode["catch_point"] == record.catch_tcp.tolist()
            assert episode["catch_t"] == record.catch_time
        else:
            assert episode["catch_point"] is None and episode["catch_t"] is None
        assert episode["stats/observation.state/count"] == [record.n_samples]
        # the frames are the record's series: ball, its velocity (the parabola's, drag 0), tcp
        s = record.series
        assert np.array_equal(flight_time[lo:hi], s["t"].astype(np.float32))
        # LeRobot's convention (its add_frame's default): one frame per tick of the loop's clock
        fps = info["fps"]
        assert np.array_equal(timestamp[lo:hi], (np.arange(hi - lo) / fps).astype(np.float32))
        assert np.array_equal(state[lo:hi, :3], s["ball"].astype(np.float32))
        g = world.DEFAULT_SCENARIO.gravity
        velocity = world.ballistic_velocity(record.velocity, s["t"], g)
        assert np.allclose(state[lo:hi, 3:6], velocity, rtol=0, atol=1e-6)  # float32
        tcp = kinematics.fk_tcp(s["q"], world.DEFAULT_SCENARIO.kinematic_model)[:, :3, 3]
        assert np.array_equal(state[lo:hi, 6:], tcp.astype(np.float32))
        assert np.array_equal(action[lo:hi, :3], s["hand"].astype(np.float32), equal_nan=True)
        assert np.array_equal(action[lo:hi, 3], s["grip"].astype(np.float32))
    assert end == data.num_rows


def test_stats_and_tasks(exported: Path) -> None:
    import pandas as pd

    stats = json.loads((exported / "meta/stats.json").read_text())
    df = pd.read_parquet(exported / DATA)  # the one-liner of docs/formats.md
    assert set(stats) == set(json.loads((exported / "meta/info.json").read_text())["features"])
    state = np.stack(df["observation.state"].to_numpy()).astype(float)
    assert stats["observation.state"]["count"] == [len(df)]
    assert np.allclose(stats["observation.state"]["mean"], state.mean(axis=0))
    assert np.allclose(stats["observation.state"]["q50"], np.median(state, axis=0))
    assert stats["frame_index"]["min"] == [0.0]
    assert set(stats["action"]) == {
        "min",
        "max",
        "mean",
        "std",
        "count",
        "q01",
        "q10",
        "q50",
        "q90",
        "q99",
    }
    tasks = pd.read_parquet(exported / "meta/tasks.parquet")
    assert tasks.index.name == "task"  # what lerobot's load_tasks looks a task up by
    assert tasks.loc[lerobot.TASK, "task_index"] == 0


def test_train_reads_the_dataset(exported: Path, tmp_path: Path) -> None:
    model_file = tmp_path / "m.json"
    argv = ["train", "--format", "lerobot", "--dataset", str(exported), "--trials", "4"]
    argv += ["--test-sets", "1", "--test-size", "2", "--mode", "fast", "--max-iterations", "20"]
    assert cli.main([*argv, "--out", str(model_file)]) == 0
    provenance = json.loads(model_file.read_text())["provenance"]
    dataset = learning.Dataset.from_lerobot(exported)
    assert provenance["dataset_sha256"] == dataset.sha256
    assert [s["name"] for s in provenance["sessions"]] == ["demo"]
    assert cli.main(["train", "--format", "lerobot", "--trials", "4"]) == 2  # no --dataset


def test_refusals(recorded: tuple[Path, str], exported: Path, tmp_path: Path) -> None:
    folder, name = recorded
    with pytest.raises(ValueError, match="not empty"):
        lerobot.export_sessions([name], exported, sessions_dir=folder)
    with pytest.raises(lerobot.LeRobotFormatError, match=r"info\.json: missing"):
        lerobot.read_pairs(tmp_path)
    with pytest.raises(lerobot.LeRobotFormatError, match="no such folder"):
        lerobot.read_pairs(tmp_path / "nowhere")
    (tmp_path / "a-file").write_text("")
    with pytest.raises(lerobot.LeRobotFormatError, match="a-file: is not a folder"):
        lerobot.read_pairs(tmp_path / "a-file")
    copy = tmp_path / "old"
    (copy / "meta").mkdir(parents=True)
    info = json.loads((exported / "meta/info.json").read_text())
    (copy / "meta/info.json").write_text(json.dumps({**info, "codebase_version": "v2.1"}))
    with pytest.raises(learning.LearningDataError, match=r"codebase_version 'v2\.1'"):
        learning.Dataset.from_lerobot(copy)
    # a ball that does not follow the flight model has no velocity to derive
    record = sessions.load_session(name, folder).throws[0]
    series = {k: v.copy() for k, v in record.series.items()}
    series["ball"][5, 2] += 1e-3
    with pytest.raises(ValueError, match="departs from the scenario's flight"):
        lerobot.episode_frames(record.start, record.velocity, series, world.DEFAULT_SCENARIO)


def test_sessions_a_dataset_cannot_tell_apart_are_refused(
    recorded: tuple[Path, str], tmp_path: Path
) -> None:
    """Two sessions of one name (in two folders) merged their provenance under that name;
    sessions of two arms were written under the first one's robot_type, a dataset that
    ``train --format lerobot`` then refused."""
    folder, name = recorded
    other = tmp_path / "other"
    experiments.record_demonstrations(1, session=name, sessions_dir=other, max_throws=3)
    with pytest.raises(ValueError, match=f"two sessions are named {name!r}"):
        lerobot.export_sessions([folder / name, other / name], tmp_path / "ds")
    kr6_2 = world.load_scenario("kr6_2")
    experiments.record_demonstrations(1, session="arm2", sessions_dir=other, scenario=kr6_2)
    with pytest.raises(learning.LearningDataError, match="different scenarios"):
        lerobot.export_sessions([folder / name, other / "arm2"], tmp_path / "ds")
    assert not (tmp_path / "ds").exists()
    # another grasp sphere: the box, start and arm alike, the catch points not (it was merged)
    sphere = dataclasses.replace(world.DEFAULT_SCENARIO, detection_radius=0.07)
    experiments.record_demonstrations(1, session="sphere", sessions_dir=other, scenario=sphere)
    with pytest.raises(learning.LearningDataError, match=r"differ in detection_radius\)"):
        learning.Dataset.from_sessions([folder / name, other / "sphere"])
    with pytest.raises(learning.LearningDataError, match=r"differ in detection_radius\)"):
        lerobot.export_sessions([folder / name, other / "sphere"], tmp_path / "ds")
    # the viewer's redraw rate and the workspace grid change no catch: one data set
    view = dataclasses.replace(world.DEFAULT_SCENARIO, scene_hz=30.0, workspace_step=0.05)
    experiments.record_demonstrations(1, seed=5, session="view", sessions_dir=other, scenario=view)
    both = learning.Dataset.from_sessions([folder / name, other / "view"])
    assert [s.name for s in both.sources] == [name, "view"]


def test_an_export_into_the_working_folder_and_after_a_killed_one(
    recorded: tuple[Path, str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``--out .`` in an empty folder was refused as "not empty" (the staging folder was made
    inside it); the folder a killed export left beside ``--out`` stayed, a whole dataset.  An
    empty ``--out`` that exists is built inside: it may be a mount point (a Docker volume, a
    drive), which a rename from beside it cannot cross ("Invalid cross-device link")."""
    folder, name = recorded
    here = tmp_path / "here"
    here.mkdir()
    left = tmp_path / ".here.999999999.abc.tmp"  # no such process: a killed export's
    (left / "meta").mkdir(parents=True)
    left_inside = here / ".here.999999998.abc.tmp"  # ... one killed while building inside
    (left_inside / "data").mkdir(parents=True)
    running = tmp_path / f".here.{os.getpid()}.abc.tmp"  # a running export's: kept
    running.mkdir()
    built_in: list[str] = []
    mkdtemp = lerobot.tempfile.mkdtemp

    def where(**kwargs):  # (the real mkdtemp, its folder noted)
        built_in.append(str(kwargs["dir"]))
        return mkdtemp(**kwargs)

    monkeypatch.setattr(lerobot.tempfile, "mkdtemp", where)
    monkeypatch.chdir(here)
    summary = lerobot.export_sessions([name], ".", sessions_dir=folder)
    assert summary.episodes == len(sessions.load_session(name, folder).throws)
    assert built_in == [str(here)]  # on the filesystem of --out itself
    assert sorted(p.name for p in here.iterdir()) == ["data", "meta"]
    assert lerobot.read_pairs(here).velocities.shape[0] == 8
    assert not left.exists() and not left_inside.exists() and running.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == [running.name, "here"]
    # a new --out is still built beside it, and renamed whole
    lerobot.export_sessions([name], tmp_path / "new", sessions_dir=folder)
    assert built_in[1] == str(tmp_path) and lerobot.read_pairs(tmp_path / "new")


def test_a_fast_demonstration_session_is_exported_with_nan_tcp(tmp_path: Path) -> None:
    """``demo --fast-demos`` records no joint angles (NaN): the export refused the session
    ("q contains NaN or inf") though training on it works; its tcp is NaN, as documented."""
    experiments.fast_demonstrations(2, session="fast", sessions_dir=tmp_path, max_throws=4)
    summary = lerobot.export_sessions(["fast"], tmp_path / "ds", sessions_dir=tmp_path)
    assert summary.episodes == len(sessions.load_session("fast", tmp_path).throws)
    pairs = lerobot.read_pairs(tmp_path / "ds")
    direct = learning.Dataset.from_sessions(["fast"], sessions_dir=tmp_path)
    np.testing.assert_allclose(pairs.velocities, direct.inputs, atol=1e-6)
    frames = pq.read_table(tmp_path / "ds" / DATA)
    state = np.stack(frames["observation.state"].to_numpy(zero_copy_only=False))
    assert np.isnan(state[:, 6:9]).all() and np.isfinite(state[:, :6]).all()


def test_a_torn_last_record_is_not_in_the_sessions_hash(tmp_path: Path) -> None:
    """The hash took the torn bytes that loading leaves out, so after ``repair`` (which
    changes no throw) a model's or a dataset's sources read as edited."""
    experiments.record_demonstrations(1, session="torn", sessions_dir=tmp_path, max_throws=2)
    path = tmp_path / "torn"
    whole = sessions.load_session(path).throws_sha256
    assert whole == hashlib.sha256((path / "throws.jsonl").read_bytes()).hexdigest()
    with open(path / "throws.jsonl", "ab") as fh:
        fh.write(b'{"id": 99, "sta')
    assert sessions.load_session(path).throws_sha256 == whole
    sessions.repair_session("torn", tmp_path)
    assert sessions.load_session(path).throws_sha256 == whole
    trained = [{"name": "torn", "throws_sha256": whole, "catches": 1}]
    assert sessions.describe_changes(trained, tmp_path) == []


def test_the_hash_is_of_the_throws_read_not_of_the_file_read_again(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The data set parsed the file, then read it again to hash it: a throw the app appended
    in between was in the hash of a data set that did not hold it (a model then claimed
    throws it never saw).  Here the append comes right after the parse, as a writer's does."""
    experiments.record_demonstrations(1, session="live", sessions_dir=tmp_path, max_throws=2)
    folder = tmp_path / "live"
    before = (folder / "throws.jsonl").read_bytes()
    held = before.count(b"\n")
    last = json.loads(before.splitlines()[-1])
    extra = json.dumps({**last, "id": held}).encode() + b"\n"
    scan = sessions._scan_throws

    def scan_then_append(path: Path, meta=None):
        result = scan(path, meta)
        with open(path, "ab") as fh:  # the recording app's next throw
            fh.write(extra)
        return result

    monkeypatch.setattr(sessions, "_scan_throws", scan_then_append)
    dataset = learning.Dataset.from_sessions([folder])
    assert dataset.sources[0].throws_sha256 == hashlib.sha256(before).hexdigest()
    monkeypatch.undo()
    session = sessions.load_session(folder)
    assert len(session.throws) == held + 1
    assert session.throws_sha256 != hashlib.sha256(before).hexdigest()
    # the model's data set is the file as it was parsed: one throw added since, and named
    added = sessions.throws_since(session, dataset.sources[0].throws_sha256)
    assert [r.id for r in added] == [held]


def test_a_last_record_without_its_newline_hashes_as_after_its_repair(tmp_path: Path) -> None:
    """Loaded but not hashed: after the repair added the newline, a model trained on it
    read as trained before that throw."""
    experiments.record_demonstrations(1, session="edited", sessions_dir=tmp_path, max_throws=2)
    path = tmp_path / "edited" / "throws.jsonl"
    whole = path.read_bytes()
    path.write_bytes(whole[:-1])  # a hand edit dropped the last newline
    session = sessions.load_session(path.parent)
    assert len(session.throws) == whole.count(b"\n")
    assert session.throws_sha256 == hashlib.sha256(whole).hexdigest()
    assert sessions.throws_since(session, session.throws_sha256) == []
    sessions.repair_session("edited", tmp_path)
    assert path.read_bytes() == whole
    assert sessions.load_session(path.parent).throws_sha256 == session.throws_sha256


def test_loads_in_lerobot(exported: Path) -> None:
    """With lerobot installed (not here: its torch is a CUDA build), its own loader reads it."""
    datasets_module = pytest.importorskip("lerobot.datasets.lerobot_dataset")
    info = json.loads((exported / "meta/info.json").read_text())
    dataset = datasets_module.LeRobotDataset("vrcatch/demo", root=exported)
    assert dataset.num_episodes == info["total_episodes"]
    assert dataset.num_frames == info["total_frames"]
    assert tuple(dataset[0]["observation.state"].shape) == (9,)


def test_an_install_hint_in_an_error_keeps_its_brackets(
    recorded: tuple[Path, str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys
) -> None:
    """rich took ``[lerobot]`` in ``pip install 'vrcatch_web[lerobot]'`` for a tag and dropped
    it: the printed hint installed neither pyarrow nor anything else."""
    folder, name = recorded
    monkeypatch.setitem(sys.modules, "pyarrow", None)  # not installed
    argv = ["sessions", "export", name, "--sessions-dir", str(folder), "--out", str(tmp_path / "d")]
    assert cli.main(argv) != 0
    assert "pip install 'vrcatch_web[lerobot]'" in capsys.readouterr().out


def test_a_mujoco_session_whose_ball_touched_the_arm_is_exported(tmp_path: Path) -> None:
    """The export derived every velocity from the free flight and refused a throw whose ball
    left it: with physics mujoco the ball bounces off the arm, and the whole export failed."""
    pytest.importorskip("mujoco")
    scenario = dataclasses.replace(world.DEFAULT_SCENARIO, physics="mujoco")
    experiments.record_demonstrations(
        2, session="mj", sessions_dir=tmp_path, scenario=scenario, max_throws=4
    )
    throws = sessions.load_session("mj", tmp_path).throws
    touched = []
    for record in throws:
        t, ball = record.series["t"], record.series["ball"]
        free, _ = world.simulate_flight(record.start, record.velocity, t, scenario)
        off = np.max(np.abs(free - ball), axis=1) > lerobot.flight_tolerance(
            record.velocity, scenario
        )
        if off.any():
            touched.append((record, int(np.argmax(off))))
    assert touched, "no throw of this seed touched the arm: the test shows nothing"
    out = tmp_path / "ds"
    lerobot.export_sessions(["mj"], out, sessions_dir=tmp_path)
    data = pq.read_table(out / DATA)
    state = np.stack(data["observation.state"].to_numpy(zero_copy_only=False))
    episodes = pq.read_table(out / EPISODES).to_pylist()
    for record, first in touched:
        (episode,) = [e for e in episodes if e["throw_id"] == record.id]
        lo = episode["dataset_from_index"]
        t, ball = record.series["t"], record.series["ball"]
        i = first + 1  # a sample after the contact: the recorded path's velocity
        expected = (ball[i] - ball[i - 1]) / (t[i] - t[i - 1])
        np.testing.assert_allclose(state[lo + i, 3:6], expected, rtol=1e-5, atol=1e-4)
        _, free_velocity = world.simulate_flight(record.start, record.velocity, t, scenario)
        np.testing.assert_allclose(state[lo, 3:6], free_velocity[0], rtol=1e-6)  # before it
    assert len(episodes) == len(throws)


def _edited_episodes(exported: Path, out: Path, column: str, edit) -> Path:
    """A copy of the dataset whose meta/episodes ``column`` is ``edit(values)`` (a hand edit, or
    another tool's writer: the column's arrow type is what the values give)."""
    import shutil

    shutil.copytree(exported, out)
    table = pq.read_table(out / EPISODES)
    values = edit(table.column(column).to_pylist())
    index = table.schema.get_field_index(column)
    pq.write_table(table.set_column(index, column, pa.array(values)), out / EPISODES)
    return out


@pytest.mark.parametrize(
    ("column", "edit", "message"),
    [
        ("episode_index", lambda v: [None, *v[1:]], r"row 0: episode_index must be an integer"),
        ("episode_index", lambda v: [0] * len(v), r"episode 0 \(row 1\): .* also row 0's"),
        (
            "episode_index",
            lambda v: [len(v) + 5, *v[1:]],
            r"episode \d+ \(row 0\): the \d+ episodes are numbered 0\.\.\d+, and episode 0 is",
        ),
        ("start", lambda v: [None, *v[1:]], r"episode 0 \(row 0\): start must be numeric"),
        ("start", lambda v: [x[:2] for x in v], r"episode 0 \(row 0\): start must have shape"),
        (
            "launch_velocity",
            lambda v: [[str(a) for a in x] for x in v],
            r"episode 0 \(row 0\): launch_velocity\[0\] must be a number, got str",
        ),
        ("launch_velocity", lambda v: [[None, 1.0, 2.0], *v[1:]], r"launch_velocity\[0\] must"),
        (
            "catch_point",
            lambda v: [x[:2] if x else x for x in v],
            r"episode \d+ \(row \d+\): catch_point must have shape \(3,\), got \(2,\)",
        ),
        (
            "catch_point",
            lambda v: [x * 2 if x else x for x in v],
            r"episode \d+ \(row \d+\): catch_point must have shape \(3,\), got \(6,\)",
        ),
        ("catch_point", lambda v: [None] * len(v), r"catch_point is null in a caught throw"),
        (
            "catch_point",
            lambda v: [[float("nan")] * 3 if x else x for x in v],
            r"catch_point contains NaN",
        ),
        ("outcome", lambda v: ["Caught"] * len(v), r"episode 0 \(row 0\): outcome must be one of"),
        ("session", lambda v: [None] * len(v), r"episode 0 \(row 0\): session must be"),
        (
            "session_throws_sha256",
            lambda v: ["0" * 64] * len(v),
            r"episode 0 \(row 0\): session_throws_sha256 '0+' is not that of session 'demo' in",
        ),
    ],
    ids=[
        "index-null",
        "index-twice",
        "index-gap",
        "start-null",
        "start-2",
        "velocity-text",
        "velocity-null-element",
        "catch-2",
        "catch-6",
        "catch-null",
        "catch-nan",
        "outcome-unknown",
        "session-null",
        "session-hash-other",
    ],
)
def test_a_malformed_episode_row_is_refused_naming_it(
    exported: Path, tmp_path: Path, column: str, edit, message: str
) -> None:
    """A null episode_index crashed ``train`` with a TypeError (the sort), a null start with
    numpy's "inhomogeneous shape", and a catch_point of 2 or 6 numbers was reshaped into
    other rows (the pairs then "differ in length"): each row's fields are checked."""
    dataset = _edited_episodes(exported, tmp_path / "ds", column, edit)
    with pytest.raises(lerobot.LeRobotFormatError, match=message) as refused:
        lerobot.read_pairs(dataset)
    assert str(refused.value).startswith(f"{dataset / EPISODES}: ")


def test_train_on_a_malformed_episode_row_says_what_is_wrong(
    exported: Path, tmp_path: Path, capsys
) -> None:
    """The TypeError of a null episode_index was not a LearningDataError: a raw traceback."""
    dataset = _edited_episodes(exported, tmp_path / "ds", "episode_index", lambda v: [None, *v[1:]])
    argv = ["train", "--format", "lerobot", "--dataset", str(dataset), "--trials", "4"]
    assert cli.main([*argv, "--out", str(tmp_path / "m.json")]) == 2
    assert "row 0: episode_index must be an integer" in capsys.readouterr().err
    assert not (tmp_path / "m.json").exists()


def test_a_lerobot_dataset_not_exported_here_is_refused_as_such(
    exported: Path, tmp_path: Path
) -> None:
    """A dataset of LeRobot's own tools (its files, no meta/vrcatch_sessions.json) was asked
    "is this a LeRobot dataset folder?": it is one, only not an export of vrcatch-web."""
    import shutil

    dataset = tmp_path / "theirs"
    shutil.copytree(exported, dataset)
    (dataset / lerobot.SESSIONS_PATH).unlink()
    with pytest.raises(learning.LearningDataError) as refused:
        learning.Dataset.from_lerobot(dataset)
    message = str(refused.value)
    assert message.startswith(f"{dataset}: not exported by `vrcatch-web sessions export`")
    assert "(no meta/vrcatch_sessions.json)" in message and "is this a LeRobot" not in message


def test_a_session_without_throws_is_in_the_sources_as_from_the_sessions(
    recorded: tuple[Path, str], tmp_path: Path
) -> None:
    """The sources were built from the episode rows: an exported session with no throws was
    left out, which ``from_sessions`` lists (name, hash, 0), so a model's provenance depended
    on the path it was trained from.  They are meta/vrcatch_sessions.json's, in its order."""
    folder, name = recorded
    meta = sessions.load_session(name, folder).meta
    sessions.SessionWriter.create(
        "empty", meta={"scenario": meta["scenario"], "input": meta["input"]}, sessions_dir=tmp_path
    ).close()
    both = [tmp_path / "empty", folder / name]
    lerobot.export_sessions(both, tmp_path / "ds", sessions_dir=tmp_path)
    ours = learning.Dataset.from_lerobot(tmp_path / "ds")
    theirs = learning.Dataset.from_sessions(both)
    assert [s.name for s in theirs.sources] == ["empty", name]
    assert theirs.sources[0].catches == 0
    assert ours.sources == theirs.sources
    assert ours.sha256 == theirs.sha256


def test_a_malformed_sessions_file_is_refused_naming_the_entry(
    exported: Path, tmp_path: Path
) -> None:
    """The sources come from meta/vrcatch_sessions.json: an entry's name, hash and meta are
    checked (a meta that is no object was taken, a name listed twice merged)."""
    import shutil

    dataset = tmp_path / "ds"
    shutil.copytree(exported, dataset)
    path = dataset / lerobot.SESSIONS_PATH
    document = json.loads(path.read_text())
    for edit, message in (
        (lambda e: {**e, "meta": "x"}, r"sessions\[0\] \('demo'\): meta must be an object"),
        (lambda e: {**e, "throws_sha256": None}, r"sessions\[0\] \('demo'\): throws_sha256"),
        (lambda e: {**e, "name": ["demo"]}, r"sessions\[0\]: name must be text"),
    ):
        entry = edit(document["sessions"][0])
        path.write_text(json.dumps({**document, "sessions": [entry]}))
        with pytest.raises(lerobot.LeRobotFormatError, match=message) as refused:
            lerobot.read_pairs(dataset)
        assert str(refused.value).startswith(f"{path}: ")
    twice = [document["sessions"][0]] * 2
    path.write_text(json.dumps({**document, "sessions": twice}))
    with pytest.raises(lerobot.LeRobotFormatError, match=r"sessions\[1\]: .* listed twice"):
        lerobot.read_pairs(dataset)
