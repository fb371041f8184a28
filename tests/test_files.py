"""Files written whole (vrcatch_web.files): on real files, a failed write leaves the old file."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from vrcatch_web import files


def test_atomic_write_replaces_the_file_whole(tmp_path: Path) -> None:
    path = tmp_path / "out.json"
    files.write_json_atomic(path, {"a": 1})
    assert json.loads(path.read_text()) == {"a": 1}
    files.write_atomic(path, b"\x00\x01")
    assert path.read_bytes() == b"\x00\x01"
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]


def test_a_failed_write_leaves_the_old_file_and_no_temporary_file(tmp_path: Path) -> None:
    path = tmp_path / "model.json"
    files.write_json_atomic(path, {"old": True})
    with pytest.raises(ValueError, match="Out of range float"):
        files.write_json_atomic(path, {"new": math.nan})  # strict JSON: refused before writing
    with pytest.raises(RuntimeError, match="midway"), files.atomic_open(path, "w") as fh:
        fh.write('{"new": ')
        raise RuntimeError("midway")
    assert json.loads(path.read_text()) == {"old": True}
    assert [p.name for p in tmp_path.iterdir()] == ["model.json"]


def test_a_symlink_at_the_target_is_replaced_not_written_through(tmp_path: Path) -> None:
    outside = tmp_path / "outside.txt"
    outside.write_text("keep\n")
    path = tmp_path / "results.json"
    path.symlink_to(outside)
    files.write_json_atomic(path, [1, 2])
    assert outside.read_text() == "keep\n"
    assert not path.is_symlink() and json.loads(path.read_text()) == [1, 2]


def test_an_exclusive_write_never_replaces_a_file_that_appeared_meanwhile(tmp_path: Path) -> None:
    """The rerun export checked its --out once, at the start, then renamed over whatever had
    appeared there while it wrote (a recording of the same name, another user's file)."""
    path = tmp_path / "out.rrd"
    appeared = pytest.raises(FileExistsError, match="appeared while it was being written")
    with appeared, files.atomic_open(path, "wb", exclusive=True) as fh:
        fh.write(b"new")
        path.write_bytes(b"theirs")  # appears before the new file is put in place
    assert path.read_bytes() == b"theirs"
    assert [p.name for p in tmp_path.iterdir()] == ["out.rrd"]
    fresh = tmp_path / "fresh.rrd"
    files.write_atomic(fresh, b"mine", exclusive=True)
    assert fresh.read_bytes() == b"mine"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fresh.rrd", "out.rrd"]


def test_figures_are_saved_atomically_in_the_suffix_format(tmp_path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(2, 1), dpi=50)
    ax.plot([0, 1], [1, 0])
    files.save_figure(fig, tmp_path / "a.png")
    files.save_figure(fig, tmp_path / "a.svg")
    plt.close(fig)
    assert (tmp_path / "a.png").read_bytes().startswith(b"\x89PNG")
    assert b"<svg" in (tmp_path / "a.svg").read_bytes()[:400]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png", "a.svg"]


def test_check_writable_names_the_path_and_the_reason(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(OSError, match=f"--out {blocker}/m.json: cannot write there"):
        files.check_writable(blocker / "m.json", "--out")
    with pytest.raises(IsADirectoryError, match="is a folder; give a file name"):
        files.check_writable(tmp_path, "--out")
    made = files.check_writable(tmp_path / "new" / "m.json")
    assert made.parent.is_dir() and list(made.parent.iterdir()) == []
    with pytest.raises(ValueError, match="mode must be"), files.atomic_open(tmp_path / "x", "a"):
        pass
