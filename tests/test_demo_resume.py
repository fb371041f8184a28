"""`vrcatch-web demo` killed and resumed: the session ends exactly as an uninterrupted run's.

Real processes and files: the demo is killed with SIGKILL once a number of throws are on disk
(waiting on the record count in throws.jsonl, not on time), run again with the same command,
and its throws.jsonl compared byte for byte with a run that was never interrupted.
"""

from __future__ import annotations

import dataclasses
import os
import signal
import subprocess
import sys
from pathlib import Path

import orjson
import pytest
from helpers import wait_for
from test_sessions import SRC

from vrcatch_web import cli, experiments, world
from vrcatch_web.inputs import simulated
from vrcatch_web.sessions import load_session

GRASPS = 30


def demo_argv(sessions_dir: Path) -> list[str]:
    return [
        "demo",
        "--grasps",
        str(GRASPS),
        "--session",
        "run",
        "--sessions-dir",
        str(sessions_dir),
    ]


def records(sessions_dir: Path) -> int:
    try:
        return (sessions_dir / "run" / "throws.jsonl").read_bytes().count(b"\n")
    except FileNotFoundError:
        return 0


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory) -> bytes:
    base = tmp_path_factory.mktemp("uninterrupted")
    assert cli.main(demo_argv(base)) == 0
    return (base / "run" / "throws.jsonl").read_bytes()


def test_a_killed_demo_resumed_records_what_an_uninterrupted_one_does(
    tmp_path: Path, uninterrupted: bytes
) -> None:
    argv = demo_argv(tmp_path)
    code = "import sys; from vrcatch_web.cli import main; raise SystemExit(main(sys.argv[1:]))"
    proc = subprocess.Popen(
        [sys.executable, "-c", code, *argv],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        env={**os.environ, "PYTHONPATH": SRC},
    )
    try:
        wait_for(lambda: records(tmp_path) >= 12 or proc.poll() is not None, what="12 throws")
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    finally:
        proc.kill()
    assert proc.returncode == -signal.SIGKILL, proc.stderr.read()
    kept = records(tmp_path)
    total = uninterrupted.count(b"\n")
    assert 12 <= kept < total  # killed in the middle of the run
    assert cli.main(argv) == 0  # the same command again: resumed
    resumed = (tmp_path / "run" / "throws.jsonl").read_bytes()
    assert resumed == uninterrupted  # every record, every field, to the bit
    session = load_session("run", tmp_path)
    assert sum(r.outcome == "caught" for r in session.throws) == GRASPS
    assert [r.id for r in session.throws] == list(range(total))
    assert cli.main(argv) == 0  # once complete, running it again adds nothing
    assert (tmp_path / "run" / "throws.jsonl").read_bytes() == uninterrupted


def test_a_loop_demo_cut_after_any_throw_resumes_to_the_uninterrupted_bytes(
    tmp_path: Path,
) -> None:
    """The run cut after each of its throws in turn: every resume ends as the uninterrupted run.
    (Resumed from the home pose, the arm's first new throw differed from the uninterrupted
    run's in the sign of a zero joint after about 4 cuts in 10: the kept throws are now played
    again through the loop.)"""
    full = experiments.record_demonstrations(8, seed=3, session="run", sessions_dir=tmp_path / "f")
    data = (tmp_path / "f" / "run" / "throws.jsonl").read_bytes()
    lines = data.splitlines(keepends=True)
    assert len(lines) == full.throws >= 10
    for cut in range(1, len(lines)):
        base = tmp_path / f"cut{cut}"
        experiments.record_demonstrations(
            8, seed=3, session="run", sessions_dir=base, max_throws=cut
        )
        path = base / "run" / "throws.jsonl"
        assert path.read_bytes() == b"".join(lines[:cut]), cut  # the run stopped there
        again = experiments.record_demonstrations(8, seed=3, session="run", sessions_dir=base)
        assert path.read_bytes() == data, cut
        assert (again.throws, again.grasps) == (full.throws, full.grasps)


def test_a_mujoco_demo_resumed_equals_an_uninterrupted_one(tmp_path: Path) -> None:
    """In MuJoCo too: the replay brings the world (arm, fingers, ball) where it was."""
    scenario = dataclasses.replace(world.DEFAULT_SCENARIO, physics="mujoco")
    full = experiments.record_demonstrations(
        3, seed=0, session="run", sessions_dir=tmp_path / "f", scenario=scenario
    )
    data = (tmp_path / "f" / "run" / "throws.jsonl").read_bytes()
    lines = data.splitlines(keepends=True)
    assert len(lines) == full.throws > 3
    for cut in (1, len(lines) // 2, len(lines) - 1):
        folder = tmp_path / f"cut{cut}"
        experiments.record_demonstrations(
            3, seed=0, session="run", sessions_dir=folder, scenario=scenario, max_throws=cut
        )
        experiments.record_demonstrations(
            3, seed=0, session="run", sessions_dir=folder, scenario=scenario
        )
        assert (folder / "run" / "throws.jsonl").read_bytes() == data, cut


def test_a_kept_throw_the_replay_does_not_give_is_refused_before_anything_is_written(
    tmp_path: Path,
) -> None:
    experiments.record_demonstrations(3, seed=3, session="run", sessions_dir=tmp_path, max_throws=2)
    path = tmp_path / "run" / "throws.jsonl"
    first, second = path.read_bytes().splitlines(keepends=True)
    record = orjson.loads(second)
    record["outcome"] = "missed" if record["outcome"] == "caught" else "caught"
    record["catch_t"] = record["catch_tcp"] = None
    if record["outcome"] == "caught":
        record["catch_t"], record["catch_tcp"] = 0.5, [0.5, 0.0, 0.8]
    tampered = first + orjson.dumps(record) + b"\n"
    path.write_bytes(tampered)
    with pytest.raises(ValueError, match=r"throw 1 of the session .* cannot be resumed exactly"):
        experiments.record_demonstrations(3, seed=3, session="run", sessions_dir=tmp_path)
    assert path.read_bytes() == tampered


def test_a_resumed_batched_demo_equals_an_uninterrupted_one(tmp_path: Path) -> None:
    """--fast-demos across a throw chunk boundary, cut before, at and after it."""
    full = experiments.fast_demonstrations(80, seed=2, session="run", sessions_dir=tmp_path / "f")
    data = (tmp_path / "f" / "run" / "throws.jsonl").read_bytes()
    lines = data.splitlines(keepends=True)
    assert len(lines) > experiments.DEMO_CHUNK + 10
    for cut in (0, 37, experiments.DEMO_CHUNK, experiments.DEMO_CHUNK + 3):
        base = tmp_path / f"cut{cut}"
        experiments.fast_demonstrations(
            80, seed=2, session="run", sessions_dir=base, max_throws=cut or 1
        )
        path = base / "run" / "throws.jsonl"
        path.write_bytes(b"".join(lines[:cut]))
        again = experiments.fast_demonstrations(80, seed=2, session="run", sessions_dir=base)
        assert path.read_bytes() == data, cut
        assert (again.throws, again.grasps) == (full.throws, full.grasps)
        assert (again.velocities == full.velocities).all()


def test_resume_refuses_a_session_of_another_run_saying_what_differs(
    tmp_path: Path, capsys
) -> None:
    argv = demo_argv(tmp_path)
    argv[2] = "1"  # --grasps 1: a short session of the default run
    assert cli.main(argv) == 0
    path = tmp_path / "run" / "throws.jsonl"
    path.write_bytes(path.read_bytes() + b'{"id": 9')  # a torn tail, which a resume repairs
    before = path.read_bytes()
    capsys.readouterr()
    for extra, said in (
        (["--seed", "1"], "the operator's seed (--seed): 1 here, 0 in the session"),
        (["--fast-demos"], "the path (loop, or --fast-demos): 'fast' here, 'loop' in the session"),
        (["--catch-with", "hand"], "catch_with: 'hand' here, 'gripper' in the session"),
    ):
        assert cli.main([*argv, *extra]) == 2
        err = " ".join(capsys.readouterr().err.split())
        assert "cannot be resumed" in err and said in err, err
    scenario = dataclasses.replace(world.DEFAULT_SCENARIO, detection_radius=0.2)
    with pytest.raises(ValueError, match=r"the scenario differs \(scenario\.detection_radius\)"):
        experiments.record_demonstrations(
            1, session="run", sessions_dir=tmp_path, scenario=scenario
        )
    params = dataclasses.replace(simulated.DEFAULT_PARAMS, reaction_time=0.31)
    with pytest.raises(
        ValueError, match=r"operator's parameters differ \(operator_params\.reaction_time\)"
    ):
        experiments.record_demonstrations(1, session="run", sessions_dir=tmp_path, params=params)
    assert path.read_bytes() == before  # refused before anything was changed (not repaired)
    assert not (tmp_path / "run" / "throws.jsonl.torn").exists()
    # a session whose throws are not this run's throws
    record = orjson.loads(before.splitlines()[0])
    path.write_bytes(orjson.dumps({**record, "seed": record["seed"] + 1}) + b"\n")
    with pytest.raises(ValueError, match=r"throw 0 of the session .* is not the throw this run"):
        experiments.record_demonstrations(2, session="run", sessions_dir=tmp_path)


def test_a_session_of_a_run_for_more_demonstrations_is_not_resumed(tmp_path: Path) -> None:
    """A run for fewer demonstrations (``reproduce --grasps 120`` into the folder of one for
    200) took the longer session whole, and trained on all of its catches."""
    experiments.fast_demonstrations(10, seed=2, session="run", sessions_dir=tmp_path)
    experiments.record_demonstrations(2, seed=2, session="loop", sessions_dir=tmp_path)
    before = (tmp_path / "run" / "throws.jsonl").read_bytes()
    with pytest.raises(ValueError, match="holds 10 caught demonstrations, more than the 5"):
        experiments.fast_demonstrations(5, seed=2, session="run", sessions_dir=tmp_path)
    with pytest.raises(ValueError, match="holds 2 caught demonstrations, more than the 1"):
        experiments.record_demonstrations(1, seed=2, session="loop", sessions_dir=tmp_path)
    assert (tmp_path / "run" / "throws.jsonl").read_bytes() == before
    longer = experiments.fast_demonstrations(12, seed=2, session="run", sessions_dir=tmp_path)
    assert longer.grasps == 12  # a run for more continues it
