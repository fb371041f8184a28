"""A session as a rerun recording (vrcatch_web/rerun_export.py, ``sessions rerun``; issue 17).

A session recorded by the simulated operator through the control loop is written as an .rrd
and read back with rerun's own reader: every throw's ball, tcp, hand and grip samples, its
outcome line and its catch point are there, on the throw's timelines.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from rerun.chunk import RrdReader

from vrcatch_web import cli, experiments, kinematics, rerun_export, sessions, world


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    folder = tmp_path_factory.mktemp("sessions")
    experiments.record_demonstrations(4, session="demo", sessions_dir=folder)
    return folder, "demo"


@pytest.fixture(scope="module")
def rows(recorded: tuple[Path, str], tmp_path_factory: pytest.TempPathFactory) -> dict:
    """The recording written by the CLI, read back: entity path -> list of row dicts."""
    folder, name = recorded
    out = tmp_path_factory.mktemp("rrd") / "demo.rrd"
    code = cli.main(["sessions", "rerun", name, "--sessions-dir", str(folder), "--out", str(out)])
    assert code == 0
    by_path: dict[str, list[dict]] = {}
    for chunk in RrdReader(out).store().stream().to_chunks():
        columns = chunk.to_record_batch().to_pydict()
        n = chunk.num_rows
        for i in range(n):
            row = {k: v[i] for k, v in columns.items()}
            by_path.setdefault(str(chunk.entity_path), []).append(row)
    return by_path


def _seconds(value) -> float:
    return value.total_seconds() if hasattr(value, "total_seconds") else value / 1e9


def test_every_throws_samples_are_in_the_recording(recorded, rows) -> None:
    folder, name = recorded
    session = sessions.load_session(name, folder)
    scenario = world.Scenario.from_dict(session.meta["scenario"])
    assert len(session.throws) >= 4
    ball_rows = [r for r in rows["/world/ball"] if r.get("Points3D:positions")]
    for record in session.throws:
        mine = sorted(
            (r for r in ball_rows if r["throw"] == record.id),
            key=lambda r: _seconds(r["flight_time"]),
        )
        t = np.array([_seconds(r["flight_time"]) for r in mine])
        np.testing.assert_allclose(t, record.series["t"], atol=1e-9)
        ball = np.array([r["Points3D:positions"][0] for r in mine])
        np.testing.assert_allclose(ball, record.series["ball"], rtol=0, atol=1e-6)  # float32
        tcp = [
            r for r in rows["/world/tcp"] if r["throw"] == record.id and r.get("Points3D:positions")
        ]
        expected = kinematics.fk_tcp(record.series["q"], scenario.kinematic_model)[..., :3, 3]
        got = np.array(
            [
                r["Points3D:positions"][0]
                for r in sorted(tcp, key=lambda r: _seconds(r["flight_time"]))
            ]
        )
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-6)
        grip = [r["Scalars:scalars"][0] for r in rows["/grip"] if r["throw"] == record.id]
        assert sorted(grip) == sorted(record.series["grip"].tolist())


def test_outcomes_and_catch_points(recorded, rows) -> None:
    folder, name = recorded
    session = sessions.load_session(name, folder)
    lines = {r["throw"]: r["TextLog:text"][0] for r in rows["/throws"]}
    assert set(lines) == {r.id for r in session.throws}
    catches = {r["throw"]: r for r in rows["/world/catch"] if r.get("Points3D:positions")}
    for record in session.throws:
        assert lines[record.id].startswith(f"throw {record.id}: {record.outcome} (operator)")
        if record.outcome == "caught":
            np.testing.assert_allclose(
                catches[record.id]["Points3D:positions"][0], record.catch_tcp, atol=1e-6
            )
            assert _seconds(catches[record.id]["flight_time"]) == pytest.approx(record.catch_time)
        else:
            assert record.id not in catches
    assert any(r.outcome == "caught" for r in session.throws)
    # every launch clears the catch before: a caught throw showed the previous one's until its
    # own catch (only the throws not caught were cleared)
    cleared = {r["throw"]: r for r in rows["/world/catch"] if not r.get("Points3D:positions")}
    assert set(cleared) == {r.id for r in session.throws}
    for record in session.throws:
        assert _seconds(cleared[record.id]["flight_time"]) == pytest.approx(record.series["t"][0])


def test_bad_output_names_are_refused_and_nothing_is_written(recorded, tmp_path: Path) -> None:
    folder, name = recorded
    with pytest.raises(ValueError, match=r"ends in \.rrd"):
        rerun_export.export_rrd(name, tmp_path / "demo.txt", sessions_dir=folder)
    (tmp_path / "there.rrd").write_text("keep me")
    with pytest.raises(ValueError, match="exists"):
        rerun_export.export_rrd(name, tmp_path / "there.rrd", sessions_dir=folder)
    assert (tmp_path / "there.rrd").read_text() == "keep me"
    with pytest.raises(ValueError, match="no folder"):
        rerun_export.export_rrd(name, tmp_path / "missing" / "a.rrd", sessions_dir=folder)
    with pytest.raises(sessions.SessionError, match="absent"):
        rerun_export.export_rrd("absent", tmp_path / "a.rrd", sessions_dir=folder)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["there.rrd"]
    assert cli.main(["sessions", "rerun", name, "--sessions-dir", str(folder)]) == 2


def test_a_fast_demonstration_session_is_written_without_tcp_points(tmp_path: Path) -> None:
    """``demo --fast-demos`` records no joint angles (NaN): the export refused the whole session
    ("q contains NaN or inf"); now its throws are there, with no tcp point where no joints."""
    experiments.fast_demonstrations(2, session="fast", sessions_dir=tmp_path, max_throws=4)
    out = tmp_path / "fast.rrd"
    code = cli.main(
        ["sessions", "rerun", "fast", "--sessions-dir", str(tmp_path), "--out", str(out)]
    )
    assert code == 0
    paths = {str(c.entity_path) for c in RrdReader(out).store().stream().to_chunks()}
    assert {"/world/ball", "/world/hand", "/world/catch"} <= paths
    tcp_points = [
        c for c in RrdReader(out).store().stream().to_chunks()
        if str(c.entity_path) == "/world/tcp" and "Points3D:positions" in c.to_record_batch().schema.names
        and any(c.to_record_batch().to_pydict()["Points3D:positions"])
    ]  # fmt: skip
    assert not tcp_points
