"""Every script in examples/ runs as a user would run it, and says what it promises."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from vrcatch_web import sessions
from vrcatch_web.app.browser import free_port

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"

pytestmark = pytest.mark.timeout(900)


def run(name: str, *args: str) -> str:
    proc = subprocess.run(
        [sys.executable, str(EXAMPLES / name), *args],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_every_example_opens_with_a_docstring_and_is_tested() -> None:
    scripts = sorted(p.name for p in EXAMPLES.glob("[0-9][0-9]_*.py"))
    assert len(scripts) == 6
    tested = set(re.findall(r'run\(\s*"(\d\d_\w+\.py)"', Path(__file__).read_text()))
    assert tested == set(scripts)
    for name in scripts:
        assert (EXAMPLES / name).read_text().startswith('"""'), name


def test_01_kinematics_solves_one_pose_and_draws_the_workspace() -> None:
    out = run("01_kinematics.py", "--seconds", "0", "--port", str(free_port()))
    error = float(re.search(r"error ([0-9.e+-]+) m", out).group(1))
    assert error < 1e-9
    reachable, total = map(int, re.search(r"(\d+) of (\d+) box points", out).groups())
    assert 0 < reachable < total


def test_02_a_throw_is_caught_on_its_path_and_missed_beside_it() -> None:
    out = run("02_throw_and_catch.py")
    assert "caught: True" in out
    assert "20 cm to the side: caught False" in out


def test_03_records_a_session_with_the_asked_catches(tmp_path: Path) -> None:
    out = run("03_record_session.py", "--grasps", "4", "--sessions-dir", str(tmp_path))
    session = sessions.load_session("example-demos", sessions_dir=tmp_path)
    assert len(sessions.caught_records(session)) == 4
    assert f"{len(session.throws)} throws, 4 catches to learn from" in out


def test_04_trains_and_the_robot_catches_alone(tmp_path: Path) -> None:
    out = run(
        "04_train_and_catch_alone.py",
        *("--catches", "110", "--iterations", "300", "--sessions-dir", str(tmp_path)),
    )
    assert re.search(r"trained on 100 catches: E = [0-9.]+, NI = 300 ", out)
    caught, throws = map(int, re.search(r"(\d+) caught of (\d+) throws", out).groups())
    assert throws == 200 and caught > 0


def test_05_evaluates_a_study_point_and_runs_the_study(tmp_path: Path) -> None:
    out = run("05_study_point.py", "--n", "10", "--throws", "100", "--out", str(tmp_path))
    assert "2 points computed" in out
    for suffix in ("json", "csv", "png"):
        assert (tmp_path / f"min-demos.{suffix}").is_file()


def test_06_the_driver_reads_the_emulator_over_a_pty() -> None:
    out = run("06_patriot_emulator.py", "--records", "30")
    count = int(re.search(r": (\d+) records, state connected", out).group(1))
    assert count >= 30
