"""Damaged session folders, symlinks inside them, and creating a session atomically: real files.

One malformed folder must never stop the app or the command line: it is listed as damaged with
its file and the reason, and `show` / `repair` / `train` / Open refuse it with that message.
No file inside a session folder is ever opened through a symlink.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from helpers import train_tab_on_a_server
from test_sessions import META, SRC, make_record, write_session

from vrcatch_web import cli, learning, sessions, world
from vrcatch_web.sessions import SessionError, SessionWriter, list_sessions, load_session

DEEP = "[" * 200_000 + "]" * 200_000  # beyond any recursion limit


def damage(base: Path) -> dict[str, tuple[str, str]]:
    """Sessions damaged in each way the issue names, beside a good one; name -> (file, reason)."""
    write_session(base, "good")
    good_meta = base / "good" / "meta.json"  # recorded in the app's scenario: it may continue it
    meta = json.loads(good_meta.read_text())
    good_meta.write_text(json.dumps({**meta, "scenario": world.DEFAULT_SCENARIO.to_dict()}))
    cases: dict[str, tuple[str, str]] = {}
    write_session(base, "latin1")
    (base / "latin1" / "meta.json").write_bytes(b'{"name": "caf\xe9"}')
    cases["latin1"] = ("meta.json", "not UTF-8")
    write_session(base, "metadir")
    (base / "metadir" / "meta.json").unlink()
    (base / "metadir" / "meta.json").mkdir()
    cases["metadir"] = ("meta.json", "is a folder")
    write_session(base, "throwsdir")
    (base / "throwsdir" / "throws.jsonl").unlink()
    (base / "throwsdir" / "throws.jsonl").mkdir()
    cases["throwsdir"] = ("throws.jsonl", "is a folder")
    write_session(base, "deep")
    (base / "deep" / "meta.json").write_text(DEEP)
    cases["deep"] = ("meta.json", "nested too deeply")
    return cases


def run(argv: list[str]) -> int:
    return cli.main(argv)


def test_one_damaged_folder_is_listed_as_damaged_and_the_rest_works(tmp_path: Path) -> None:
    cases = damage(tmp_path)
    infos = {info.name: info for info in list_sessions(tmp_path)}
    assert set(infos) == {"good", *cases}
    assert not infos["good"].damaged and infos["good"].throws == 3
    for name, (file, reason) in cases.items():
        info = infos[name]
        assert info.damaged, name
        assert info.file == tmp_path / name / file, name
        assert str(tmp_path / name / file) in info.problem and reason in info.problem, info


def test_the_commands_refuse_a_damaged_session_naming_file_and_reason(
    tmp_path: Path, capsys
) -> None:
    cases = damage(tmp_path)
    assert run(["sessions", "list", "--sessions-dir", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "good" in out and out.count("damaged") == len(cases)
    for name, (file, reason) in cases.items():
        for action in ("show", "repair"):
            assert run(["sessions", action, name, "--sessions-dir", str(tmp_path)]) == 1
            out = capsys.readouterr().out
            assert file in out and reason in out, (name, action, out)
        assert run(["train", "--session", name, "--sessions-dir", str(tmp_path)]) == 2
        err = capsys.readouterr().err
        assert file in err and reason in err, (name, err)
        with pytest.raises(SessionError, match=reason):
            learning.Dataset.from_sessions([name], sessions_dir=tmp_path)
    # the good one is untouched by all this
    assert len(load_session("good", tmp_path).throws) == 3


def test_deeply_nested_record_fields_are_a_session_error(tmp_path: Path) -> None:
    write_session(tmp_path)
    path = tmp_path / "demo" / "throws.jsonl"
    lines = path.read_bytes().splitlines(keepends=True)
    nested = "[" * 1010 + "]" * 1010  # within orjson's depth limit, beyond json's recursion
    lines[1] = lines[1].replace(b'"extra":{"n":1}', f'"extra":{{"n":{nested}}}'.encode())
    path.write_bytes(b"".join(lines))
    with pytest.raises(SessionError, match=r"throws\.jsonl line 2: .*nested too deeply"):
        load_session("demo", tmp_path)


def test_a_deeply_nested_model_file_is_a_model_file_error(tmp_path: Path) -> None:
    path = tmp_path / "deep.json"
    path.write_text(DEEP)
    with pytest.raises(learning.ModelFileError, match=r"deep\.json: not valid JSON .*nested"):
        learning.TrainedModel.load(path)


def test_the_train_tab_shows_a_broken_model_file_and_damaged_sessions(tmp_path: Path) -> None:
    damage(tmp_path / "sessions")
    models = tmp_path / "models"
    models.mkdir()
    (models / "deep.json").write_text(DEEP)
    with train_tab_on_a_server(tmp_path / "sessions", models) as (_server, panel):
        boxes = panel.session_boxes
        assert not boxes["good"].disabled
        for name in ("latin1", "metadir", "throwsdir", "deep"):
            assert boxes[name].disabled and "damaged" in boxes[name].label, name
        assert "nested too deeply" in boxes["deep"].hint
        panel.model_files.value = "deep.json"
        panel._guard(lambda: panel.load_model("deep.json"))  # what the Load button runs
        assert panel.error is not None and "deep.json" in panel.error
        assert "nested too deeply" in panel.status.content


# --------------------------------------------------------------------------- symlinks


def symlinked(tmp_path: Path, file: str) -> tuple[Path, Path, bytes]:
    """Session ``demo`` whose ``file`` is a symlink to a file outside the sessions folder."""
    base = tmp_path / "sessions"
    write_session(base)
    outside = tmp_path / "outside.txt"
    original = (base / "demo" / file).read_bytes() if (base / "demo" / file).exists() else b""
    outside.write_bytes(original + b'{"id": 99')  # looks like a torn tail to repair
    (base / "demo" / file).unlink(missing_ok=True)
    (base / "demo" / file).symlink_to(outside)
    return base, outside, outside.read_bytes()


@pytest.mark.parametrize("file", ["throws.jsonl", "meta.json", ".lock"])
def test_no_file_inside_a_session_folder_is_followed_through_a_symlink(
    tmp_path: Path, file: str, capsys
) -> None:
    from vrcatch_web.app.recording import SessionRecorder

    base, outside, content = symlinked(tmp_path, file)
    stamp = outside.stat().st_mtime_ns
    reason = f"{base / 'demo' / file}: is a symlink"
    with pytest.raises(SessionError, match=reason):
        SessionWriter.open("demo", base)
    assert run(["sessions", "repair", "demo", "--sessions-dir", str(base)]) == 1
    assert "is a symlink" in capsys.readouterr().out
    # the app's recorder: what `serve --session` and the panel's Open call
    with pytest.raises(SessionError, match=reason):
        SessionRecorder(base, lambda: META).open("demo")
    if file != ".lock":  # readers do not take the lock
        with pytest.raises(SessionError, match=reason):
            load_session("demo", base)
    (info,) = list_sessions(base)  # the list shows what open and repair will refuse
    assert info.damaged and info.problem.startswith(reason) and info.file == base / "demo" / file
    assert outside.read_bytes() == content and outside.stat().st_mtime_ns == stamp


def test_serve_refuses_a_symlinked_session_file(tmp_path: Path, capsys) -> None:
    from vrcatch_web.app.browser import free_port

    base, outside, content = symlinked(tmp_path, "throws.jsonl")
    argv = ["serve", "--session", "demo", "--sessions-dir", str(base), "--port", str(free_port())]
    assert run([*argv, "--models-dir", str(tmp_path / "models")]) == 2
    assert "throws.jsonl: is a symlink" in capsys.readouterr().err
    assert outside.read_bytes() == content


def test_the_app_starts_beside_damaged_sessions_and_open_refuses_them(tmp_path: Path) -> None:
    from vrcatch_web.app.browser import free_port
    from vrcatch_web.app.server import CatchApp

    base = tmp_path / "sessions"
    cases = damage(base)
    _, outside, content = symlinked(tmp_path, "throws.jsonl")  # sessions/demo
    app = CatchApp(
        port=free_port(),
        sessions_dir=base,
        models_dir=tmp_path / "models",
        results_dir=tmp_path / "results",
    )
    try:
        panel = app.panel
        for name, (file, reason) in {**cases, "demo": ("throws.jsonl", "is a symlink")}.items():
            panel.session_name.value = name
            panel._session_action(app.open_session, "opened")  # what the Open button runs
            note = panel._shown["session_note"]
            assert note.startswith("**Refused:**") and file in note and reason in note, note
        panel.session_name.value = "good"
        panel._session_action(app.open_session, "opened")
        assert app.recorder.name == "good"
    finally:
        app.stop()
    assert outside.read_bytes() == content


# --------------------------------------------------------------------------- atomic creation

CREATE = """
    import sys
    from pathlib import Path
    sys.path.insert(0, sys.argv[2])
    from test_sessions import META
    from vrcatch_web import sessions

    real = sessions.write_json_atomic

    def stall(path, data):  # the creation window: stop inside it until killed
        real(path, data)
        print("inside", flush=True)
        sys.stdin.read()

    sessions.write_json_atomic = stall
    sessions.SessionWriter.create("crash", meta=META, sessions_dir=Path(sys.argv[1]))
    """


def test_a_kill_while_creating_leaves_the_name_usable(tmp_path: Path) -> None:
    proc = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(CREATE), str(tmp_path), str(Path(__file__).parent)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONPATH": SRC},
    )
    try:
        assert proc.stdout.readline() == "inside\n"
        assert list_sessions(tmp_path) == []  # nothing under the name yet, nothing listed
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    finally:
        proc.kill()
    assert not (tmp_path / "crash").exists()
    leftovers = [p.name for p in tmp_path.iterdir()]
    assert len(leftovers) == 1 and leftovers[0].startswith(".new-crash.")
    assert list_sessions(tmp_path) == []
    with SessionWriter.create("crash", meta=META, sessions_dir=tmp_path) as writer:
        writer.append(make_record(0))
    assert [p.name for p in tmp_path.iterdir()] == ["crash"]  # the leftover was cleared
    assert len(load_session("crash", tmp_path).throws) == 1


def test_repair_removes_an_unfinished_creation_of_an_older_version(tmp_path: Path, capsys) -> None:
    folder = tmp_path / "old"
    folder.mkdir()
    (folder / ".lock").write_text("123\n")
    (folder / "throws.jsonl").write_bytes(b"")
    (info,) = list_sessions(tmp_path)
    assert info.damaged and "unfinished creation" in info.problem and "repair" in info.problem
    assert run(["sessions", "repair", "old", "--sessions-dir", str(tmp_path)]) == 0
    assert "removed an unfinished creation" in capsys.readouterr().out
    assert not folder.exists()
    SessionWriter.create("old", meta=META, sessions_dir=tmp_path).close()
    # a folder with throws in it is never removed
    write_session(tmp_path, "kept")
    (tmp_path / "kept" / "meta.json").unlink()
    assert run(["sessions", "repair", "kept", "--sessions-dir", str(tmp_path)]) == 1
    assert (tmp_path / "kept" / "throws.jsonl").stat().st_size > 0


def test_an_existing_empty_folder_is_not_replaced(tmp_path: Path) -> None:
    (tmp_path / "taken").mkdir()
    with pytest.raises(FileExistsError, match="'taken' already exists"):
        SessionWriter.create("taken", meta=META, sessions_dir=tmp_path)
    assert list(tmp_path.iterdir()) == [tmp_path / "taken"]  # no staging folder left either


def test_unknown_input_lists_every_input_kind() -> None:
    from vrcatch_web.inputs.base import open_input

    with pytest.raises(ValueError, match="unknown input 'bogus'") as info:
        open_input("bogus")
    for scheme in ("mouse", "patriot", "replay", "simulated"):
        assert scheme in str(info.value)


def test_meta_decode_error_names_the_file(tmp_path: Path) -> None:
    write_session(tmp_path)
    (tmp_path / "demo" / "meta.json").write_bytes(b"\xff\xfe{}")
    with pytest.raises(SessionError, match=r"demo/meta\.json: not UTF-8"):
        sessions.load_meta(tmp_path / "demo")


def test_a_fifo_in_place_of_a_file_is_refused_without_blocking(tmp_path: Path) -> None:
    write_session(tmp_path)
    (tmp_path / "demo" / "meta.json").unlink()
    os.mkfifo(tmp_path / "demo" / "meta.json")  # opening it for reading would wait for a writer
    (info,) = list_sessions(tmp_path)
    assert info.damaged and info.problem.endswith("meta.json: is not a regular file")
    with pytest.raises(SessionError, match="is not a regular file"):
        load_session("demo", tmp_path)
