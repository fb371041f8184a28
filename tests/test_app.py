"""The app's parts without a browser: CLI, host check, session recorder, mouse device, scene."""

from __future__ import annotations

import dataclasses
import json
import socket
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from helpers import WAIT, terminal_sigint

from vrcatch_web import cli, control, sessions, world
from vrcatch_web.app.browser import free_port
from vrcatch_web.app.recording import SessionRecorder
from vrcatch_web.app.server import is_loopback
from vrcatch_web.inputs import mouse
from vrcatch_web.inputs.base import open_input

SC = world.DEFAULT_SCENARIO


def meta() -> dict:
    return {"scenario": SC.to_dict(), "input": "mouse", "time_scale": 0.5}


def finished_throw(throw_id: int = 0) -> sessions.ThrowRecord:
    """A real throw from the control loop (an open hand: missed)."""
    clock = control.SimClock()
    device = mouse.MouseHand(start=np.array([0.0, 0.6, 0.5]), clock=clock.now)
    loop = control.ControlLoop(
        SC, device, clock=clock, rng=np.random.default_rng(throw_id), next_throw_id=throw_id
    )
    loop.submit(control.ThrowCommand())
    loop.run_until_idle(max_time=10)
    return loop.last_record


# --------------------------------------------------------------------------- CLI and host
def test_serve_is_the_default_command_and_lists_its_options(capsys) -> None:
    parser = cli.build_parser()
    args = parser.parse_args(["serve"])
    assert (args.host, args.port, args.input, args.session) == ("127.0.0.1", 8080, "mouse", None)
    with pytest.raises(SystemExit):
        cli.main(["serve", "--help"])
    out = capsys.readouterr().out
    for option in ("--host", "--port", "--input", "--session", "--scenario", "--time-scale"):
        assert option in out


def test_bad_arguments_are_refused_with_the_reason(tmp_path: Path, capsys) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("physics_hz = 10\n")
    port = str(free_port())
    for argv, message in (
        (["serve", "--port", "0"], "--port"),
        (["serve", "--scenario", str(bad), "--port", port], "physics_hz"),
        (["serve", "--input", "nonsense", "--port", port], "nonsense"),
        (["serve", "--time-scale", "7", "--port", port], "time_scale"),
        (["serve", "--session", "../up", "--port", port], "session"),
    ):
        argv = [*argv, "--sessions-dir", str(tmp_path / "sessions")]
        assert cli.main(argv) == 2, argv
        assert message in capsys.readouterr().err
    # a refused start does not keep the port
    with socket.socket() as s:
        s.bind(("127.0.0.1", int(port)))


def test_loopback_detection() -> None:
    assert is_loopback("127.0.0.1") and is_loopback("localhost") and is_loopback("::1")
    assert not is_loopback("0.0.0.0") and not is_loopback("192.168.1.20")


# --------------------------------------------------------------------------- session recorder
def test_recorder_creates_a_session_at_the_first_throw(tmp_path: Path) -> None:
    recorder = SessionRecorder(tmp_path, meta)
    assert recorder.name is None and not any(tmp_path.iterdir())  # nothing on disk yet
    recorder.append(finished_throw())
    assert recorder.name is not None and recorder.name.startswith("session-")
    session = sessions.load_session(recorder.name, sessions_dir=tmp_path)
    assert len(session.throws) == 1
    # the meta says what was recorded (the throw ran at 1.0), not what meta() proposed (0.5)
    assert session.meta["time_scale"] == session.throws[0].time_scale == 1.0
    recorder.close()


def test_recorder_new_open_and_numbering(tmp_path: Path) -> None:
    recorder = SessionRecorder(tmp_path, meta)
    recorder.new("first")
    recorder.append(finished_throw(0))
    recorder.append(finished_throw(0))  # the loop's id is provisional: the session numbers
    assert recorder.index == [(0, "missed"), (1, "missed")]
    recorder.new("second")
    recorder.append(finished_throw(5))
    recorder.open("first")  # continue the first one
    recorder.append(finished_throw(2))
    recorder.close()
    first = sessions.load_session("first", sessions_dir=tmp_path)
    assert [t.id for t in first.throws] == [0, 1, 2]
    assert [t.id for t in sessions.load_session("second", sessions_dir=tmp_path).throws] == [0]
    assert recorder.index[-1] == (2, "missed")


def test_recorder_refuses_bad_names_existing_sessions_and_a_second_writer(tmp_path: Path) -> None:
    recorder = SessionRecorder(tmp_path, meta)
    for name in ("../escape", "a/b", "", ".hidden", "x" * 200):
        with pytest.raises(ValueError):
            recorder.new(name)
    assert not any(tmp_path.iterdir())
    recorder.new("taken")
    with pytest.raises(FileExistsError):
        SessionRecorder(tmp_path, meta).new("taken")
    with pytest.raises(sessions.SessionLockedError):
        SessionRecorder(tmp_path, meta).open("taken")
    with pytest.raises(FileNotFoundError):
        recorder.open("nowhere")
    # the panel's Name starts as the session recorded: Open on it named "another writer"
    with pytest.raises(ValueError, match="'taken' is the one being recorded now"):
        recorder.open("taken")
    assert recorder.name == "taken"
    recorder.close()


def test_recorder_refuses_to_continue_a_session_of_another_world_model(tmp_path: Path) -> None:
    """An app on MuJoCo does not append to a paper session (and the reverse): the session's
    meta names one world model for all its throws."""
    paper = SessionRecorder(tmp_path, meta)
    paper.new("paper-demos")
    paper.close()
    physics = {**SC.to_dict(), "physics": "mujoco"}
    recorder = SessionRecorder(tmp_path, lambda: {**meta(), "scenario": physics})
    with pytest.raises(ValueError, match="recorded with physics 'paper' and this app runs"):
        recorder.open("paper-demos")
    assert recorder.name is None
    sessions.SessionWriter.open("paper-demos", sessions_dir=tmp_path).close()  # lock released


def test_recorder_refuses_a_session_of_another_scenario_before_repairing_it(
    tmp_path: Path,
) -> None:
    """Only the physics was compared: an app with another start or sphere appended its throws
    under a meta naming the old scenario, and a data set then took them as the meta's."""
    recorder = SessionRecorder(tmp_path, meta)
    recorder.append(finished_throw())
    name = recorder.name
    recorder.close()
    throws = tmp_path / name / sessions.THROWS_FILE
    with throws.open("ab") as fh:
        fh.write(b'{"id": 1, "torn')  # a torn tail: Open would repair it
    before = throws.read_bytes()
    other = dataclasses.replace(
        SC, start=SC.start + np.array([0.5, 0.0, 0.0]), detection_radius=0.1
    )
    recorder = SessionRecorder(tmp_path, lambda: {**meta(), "scenario": other})
    with pytest.raises(
        ValueError, match=r"another scenario \(it differs in start, detection_radius\)"
    ):
        recorder.open(name)
    assert recorder.name is None and throws.read_bytes() == before  # nothing repaired
    # a scenario that cannot be read at all: refused as unchanged (it was repaired first)
    meta_file = tmp_path / name / "meta.json"
    stored = json.loads(meta_file.read_text())
    meta_file.write_text(json.dumps({**stored, "scenario": {**stored["scenario"], "drag": -1}}))
    with pytest.raises(ValueError, match=r"cannot be continued: its meta's scenario: .*'drag'"):
        SessionRecorder(tmp_path, meta).open(name)
    assert throws.read_bytes() == before
    assert not throws.with_name(throws.name + sessions.TORN_SUFFIX).exists()
    meta_file.write_text(json.dumps(stored))
    SessionRecorder(tmp_path, meta).open(name).close()  # its own scenario continues it


def test_recorder_reads_a_throw_back_for_replay(tmp_path: Path) -> None:
    recorder = SessionRecorder(tmp_path, meta)
    with pytest.raises(ValueError, match="no session"):
        recorder.load_throw(0)
    record = finished_throw()
    recorder.append(record)
    back = recorder.load_throw(0)
    np.testing.assert_allclose(back.series["q"], record.series["q"])
    recorder.close()


# --------------------------------------------------------------------------- mouse
def test_mouse_scheme_and_state() -> None:
    now = {"t": 0.0}
    device = open_input("mouse", clock=lambda: now["t"])
    assert isinstance(device, mouse.MouseHand)
    with pytest.raises(ValueError, match="mouse"):
        open_input("mouse:extra")
    device.connect()
    sample = device.read()
    np.testing.assert_allclose(sample.position, mouse.DEFAULT_START)
    assert sample.frame == "robot" and not sample.grip_closed
    assert device.set_position([0.4, 0.1, 0.9])
    assert not device.set_position([np.nan, 0.0, 0.0])  # ignored
    assert not device.set_position([1.0, 2.0])
    np.testing.assert_allclose(device.read().position, [0.4, 0.1, 0.9])
    device.set_position([9.0, -9.0, -1.0])  # clamped to the bounds
    np.testing.assert_allclose(device.read().position, mouse.HAND_BOUNDS[[0, 1, 2], [1, 0, 0]])
    device.toggle_grip()
    assert device.read().grip_closed
    device.toggle_grip()
    device.hold_grip()  # the hold button repeats; a lost release times out
    assert device.read().grip_closed
    now["t"] += 1.0
    assert not device.read().grip_closed
    device.hold_grip()
    device.release_hold()
    assert not device.read().grip_closed
    device.disconnect()
    device.disconnect()


def drag_event(phase, grab, pointer, camera=(0.0, -3.0, 1.5), button="left"):
    """The fields of a viser drag event the mouse device reads."""
    client = SimpleNamespace(camera=SimpleNamespace(position=np.array(camera)))
    return SimpleNamespace(
        phase=phase, start_position=grab, end_position=pointer, client=client, button=button
    )


def test_mouse_drag_in_the_view_plane_and_the_horizontal_plane() -> None:
    device = mouse.MouseHand(start=np.array([0.5, 0.0, 0.7]))
    grab = (0.52, 0.0, 0.71)  # grabbed 2 cm off the hand's centre
    device._on_drag(drag_event("start", grab, grab), plane="view")
    device._on_drag(drag_event("update", grab, (0.62, 0.0, 0.81)), plane="view")
    np.testing.assert_allclose(device.read().position, [0.6, 0.0, 0.8])
    assert device.drags_ended == 0  # (what a browser test waits on)
    device._on_drag(drag_event("end", grab, (0.64, 0.0, 0.81)), plane="view")
    np.testing.assert_allclose(device.read().position, [0.62, 0.0, 0.8])  # where it ended
    assert device.drags_ended == 1

    # horizontal: the pointer ray from the camera meets the plane at the grab height
    device = mouse.MouseHand(start=np.array([0.5, 0.0, 0.7]))
    device._on_drag(drag_event("start", grab, grab), plane="horizontal")
    camera = np.array([0.0, -3.0, 1.5])
    target = np.array([0.8, 0.4, 0.71])
    on_view_plane = camera + 0.6 * (target - camera)
    device._on_drag(drag_event("update", grab, tuple(on_view_plane)), plane="horizontal")
    np.testing.assert_allclose(
        device.read().position, target + np.array([-0.02, 0.0, -0.01]), atol=1e-9
    )
    assert device.read().position[2] == pytest.approx(0.7)  # depth changed, height did not
    # a pointer ray parallel to the plane does nothing
    before = device.read().position
    device._on_drag(drag_event("update", grab, (1.0, 0.0, 1.5)), plane="horizontal")
    np.testing.assert_allclose(device.read().position, before)


def test_ray_plane() -> None:
    hit = mouse.ray_plane_z(np.array([0.0, 0.0, 2.0]), np.array([1.0, 0.0, -1.0]), 1.0)
    np.testing.assert_allclose(hit, [1.0, 0.0, 1.0])
    assert mouse.ray_plane_z(np.array([0.0, 0.0, 2.0]), np.array([1.0, 0.0, 1.0]), 1.0) is None


# --------------------------------------------------------------------------- scene geometry
def test_hand_meshes_and_torus() -> None:
    from vrcatch_web import kinematics
    from vrcatch_web.app.scene import hand_meshes, torus_mesh

    open_hand, closed_hand = hand_meshes()
    # the open hand's fingers reach past the grasp centre, the closed one curls around it
    assert open_hand.bounds[1, 2] > 0.04
    assert closed_hand.bounds[1, 2] < open_hand.bounds[1, 2]
    torus = torus_mesh(SC.kinematic_model)
    shoulder = np.array([0.0, 0.0, SC.kinematic_model.base_height])
    radii = np.linalg.norm(torus.vertices - shoulder, axis=1)
    assert radii.max() < 1.2 and radii.max() > 1.0
    on_edge = torus.vertices[np.argmax(radii)]
    assert bool(kinematics.reachable_torus(on_edge * 0.99, tool_length=kinematics.TCP_OFFSET))


# --------------------------------------------------------------------------- the app, in-process
def test_the_panels_catch_ratio_leaves_out_the_unreachable_throws(make_app) -> None:
    """A throw away from the robot never enters the workspace: the counters show it, and the
    ratio (as sessions compare's) is over the throws that do."""
    app = make_app(session="ratio", time_scale=1.0, seed=3)
    app.loop.submit(control.ThrowCommand(velocity=[2.0, 0.0, 3.0]))  # away from the robot
    assert app.loop.wait_idle(WAIT)
    assert app.loop.counters["unreachable"] == 1
    app.panel.refresh()
    assert "catch ratio **-** of 0 (1 unreachable left out)" in app.panel.counters.content
    app.stop()


def test_app_runs_a_throw_switches_input_and_releases_the_session(make_app, tmp_path: Path) -> None:
    app = make_app(
        session="inproc",
        time_scale=1.0,
        seed=3,
    )
    assert app.panel.device_folder is not None  # the mouse's own controls
    app.loop.submit(control.ThrowCommand())
    assert app.loop.wait_idle(WAIT)
    assert app.recorder.count == 1
    # the mouse works in the robot frame: no calibration belongs in the session
    meta = sessions.load_session("inproc", sessions_dir=tmp_path / "sessions").meta
    assert meta["calibration"] is None
    app.panel.refresh()
    assert "of 1" in app.panel.counters.content
    assert "inproc" in app.panel.session_status.content
    assert app.panel.replay_choice.options[0].startswith("0 ")

    app.switch_input("simulated")
    app.panel.device_controls(app.device)
    assert app.panel.device_folder is None
    assert app.loop.device is app.device  # (submit returns once the loop reads it)
    app.loop.submit(control.ThrowCommand())
    assert app.loop.wait_idle(WAIT)
    assert app.recorder.count == 2
    record = app.loop.last_record
    assert (record.input, record.simulated, record.controller) == (
        "simulated",
        True,
        "operator",
    )

    with pytest.raises(ValueError, match="unknown input"):
        app.switch_input("telepathy")
    assert app.loop.device is app.device  # the failed switch changed nothing
    app.stop()
    assert not app.panel.calibration_panel._poller.is_alive()  # no thread outlives the app
    # stopped: the session's lock is free again
    writer = sessions.SessionWriter.open("inproc", sessions_dir=tmp_path / "sessions")
    assert writer.count == 2
    writer.close()
    # reopened by a new app: its throws are marked in the scene and listed for replay
    again = make_app(
        session="inproc",
        start=False,
    )
    marked = sum(len(points) for points in again.scene._markers.values())
    assert marked == 2
    again.panel.refresh()
    assert len(again.panel.replay_choice.options) == 2
    # the replay input reads the app's sessions folder, not ./sessions
    device = again.switch_input("replay:inproc/0")
    assert device.status().connected


def test_app_runs_its_loop_in_mujoco_and_records_both_verdicts(make_app, tmp_path: Path) -> None:
    """``serve --physics mujoco``: the loop process steps MuJoCo; the frame is MuJoCo's (its
    finger gap drawn by the scene), the throw's record on disk has both verdicts and the
    session's meta says physics mujoco."""
    pytest.importorskip("mujoco")
    import dataclasses

    physics = dataclasses.replace(SC, physics="mujoco")
    with pytest.raises(ValueError, match="with physics 'mujoco' the fingers catch"):
        make_app(scenario=physics, catch_with="hand", start=False)
    app = make_app(session="phys", scenario=physics, input_spec="simulated", time_scale=1.0, seed=3)
    app.loop.submit(control.ThrowCommand())
    assert app.loop.wait_idle(WAIT)
    session = sessions.load_session("phys", sessions_dir=tmp_path / "sessions")
    assert session.meta["physics"] == "mujoco"
    [record] = session.throws
    assert record.extra["physics"] == "mujoco"
    assert {"sphere_caught", "physical_caught"} <= set(record.extra)
    assert record.extra["physical_caught"] == (record.outcome == "caught")
    frame = app.loop.latest
    # MuJoCo's joint limits are soft: fingers closing on nothing overshoot their stop by up to
    # about 1 mm before they settle at 0 (seen in CI: -0.5 mm, when the newest frame was one
    # of those; a LoopWorld closing from open reaches -1.08 mm)
    assert frame.physics == "mujoco" and -2e-3 <= frame.finger_gap <= 0.1
    app.panel.refresh()
    assert "mujoco physics" in app.panel.input_status.content


def test_robot_poser_matches_viser_urdf() -> None:
    """The scene's fast robot update puts every joint frame where ViserUrdf.update_cfg does."""
    import viser
    import viser.transforms as vtf
    from viser.extras import ViserUrdf

    from vrcatch_web import kinematics, robot_model
    from vrcatch_web.app.scene import RobotPoser

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        reference = ViserUrdf(server, robot_model.load_urdf(), root_node_name="/reference")
        fast = ViserUrdf(server, robot_model.load_urdf(), root_node_name="/fast")
        poser = RobotPoser(fast)
        assert poser._fast
        rng = np.random.default_rng(0)
        limits = kinematics.JOINT_LIMITS
        for _ in range(20):
            q = rng.uniform(limits[:, 0], limits[:, 1])
            cfg = robot_model.configuration(q, gap=float(rng.uniform(0.0, 0.1)))
            reference.update_cfg(cfg)
            poser.update(cfg)
            for a, b in zip(reference._joint_frames, fast._joint_frames, strict=True):
                np.testing.assert_allclose(a.position, b.position, atol=1e-9)
                ra = vtf.SO3(np.asarray(a.wxyz)).as_matrix()
                rb = vtf.SO3(np.asarray(b.wxyz)).as_matrix()
                np.testing.assert_allclose(ra, rb, atol=1e-9)
    finally:
        server.stop()


def test_serve_on_a_non_loopback_host_warns_and_stops_on_ctrl_c(tmp_path: Path) -> None:
    import signal
    import subprocess
    import sys

    port = free_port()
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "vrcatch_web.cli",
            "--host",
            "0.0.0.0",
            "--port",
            str(port),
            "--sessions-dir",
            str(tmp_path / "sessions"),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=tmp_path,
        preexec_fn=terminal_sigint,
    )
    try:
        line = ""
        while "open http://" not in line:  # the app says where it is once it serves
            line = proc.stdout.readline()
            assert line, f"serve exited before serving: {proc.stderr.read()}"
        assert f"open http://127.0.0.1:{port}" in line
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate()  # until it has stopped (pytest-timeout is the backstop)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0
    assert "WARNING: serving on 0.0.0.0" in err and "controls the session" in err


def test_new_session_with_the_loop_down_still_switches_the_session(
    make_app, tmp_path: Path
) -> None:
    """The session was switched, then the counters' reset raised at the panel ("the control
    loop process is not running"), which showed no note and left the panel's state behind."""
    app = make_app(session="first", start=False)
    app.loop.stop()
    writer = app.new_session("second")
    assert writer.name == "second" and app.recorder.name == "second"
    assert (tmp_path / "sessions" / "second" / "meta.json").is_file()
