"""A WebXR headset as the demonstrator's input (issue 16).

The message check and the placement are tested as functions; the XR server with real WebSocket
clients against a running app (wrong origin, wrong token, malformed, oversized and out-of-order
messages, a reconnect, a second page that may not take the hand); the TLS certificate made once and served; and the page itself in
headless Chromium with IWER (vendored) emulating a Quest 3: it enters an immersive session, a
scripted controller (then a tracked hand) moves the gripper, and the trigger (then a pinch) held
while a ball passes records a catch with the input ``webxr`` in the session on disk.  The page
draws the desktop view's hand where the loop's frame says (on the gripper, then, out of the
workspace, where the hand is) and the operator's own controller or tracked hand with its input
profile's model (a sphere for an input without one), loading nothing from elsewhere.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import re
import socket
import ssl
import threading
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from helpers import ARTIFACTS, BROWSER_WAIT, PAGE_TIMEOUT_MS, wait_for
from test_loop_process import a_throw_and_its_catch_point
from websockets.exceptions import ConnectionClosed, InvalidStatus
from websockets.sync.client import connect

from vrcatch_web import calibration, control, interfaces, sessions
from vrcatch_web.app import tls, xr_server
from vrcatch_web.app.host_check import host_refusal
from vrcatch_web.inputs.base import open_input
from vrcatch_web.inputs.webxr import (
    DRIVER_IDLE_SECONDS,
    MAX_MESSAGE_BYTES,
    WebXRHand,
    default_workspace_map,
    parse_client_message,
    placement_from_pose,
)

GOOD_POSE = {
    "type": "pose",
    "seq": 3,
    "t": 1234.5,
    "source": "controller",
    "p": [0.1, 1.2, -0.4],
    "q": [0.0, 0.0, 0.0, 1.0],
    "grip": True,
    "head": {"p": [0.0, 1.6, 0.0], "q": [0.0, 0.0, 0.0, 1.0]},
}


def pose_text(**changes: Any) -> str:
    return json.dumps({**GOOD_POSE, **changes})


# ---------------------------------------------------------------------- the message check
def test_a_pose_message_is_read_with_its_rotation_and_head() -> None:
    quarter = [0.0, np.sin(np.pi / 4), 0.0, np.cos(np.pi / 4)]  # a quarter turn about y
    message = parse_client_message(pose_text(q=quarter))
    pose = message.pose
    assert message.kind == "pose" and pose is not None
    assert pose.seq == 3 and pose.grip_closed and pose.source == "controller"
    np.testing.assert_allclose(pose.position, [0.1, 1.2, -0.4])
    np.testing.assert_allclose(pose.rotation @ [1.0, 0.0, 0.0], [0.0, 0.0, -1.0], atol=1e-12)
    np.testing.assert_allclose(pose.head_position, [0.0, 1.6, 0.0])


@pytest.mark.parametrize(
    ("text", "reason"),
    [
        ("not json", "not JSON"),
        ('{"type": "pose", "seq": 1, "p": [NaN, 0, 0]}', "not JSON"),
        ("[1, 2]", "JSON object"),
        (json.dumps({"type": "shutdown"}), "unknown message type"),
        (json.dumps({"type": []}), "unknown message type []"),  # (it closed the socket)
        (json.dumps({"type": {"a": 1}}), "unknown message type {'a': 1}"),
        (pose_text(extra=1), "unknown key(s): extra"),
        (json.dumps({k: v for k, v in GOOD_POSE.items() if k != "grip"}), "missing key(s): grip"),
        (pose_text(p=[0.0, 1e9, 0.0]), "pose p is out of range"),
        (pose_text(p=[0.0, 1.0]), "pose p must be a list of 3"),
        (pose_text(p=[0.0, "1", 0.0]), "pose p[1] must be a number"),
        (pose_text(q=[0.0, 0.0, 0.0, 0.5]), "unit quaternion"),
        (pose_text(grip=1), "grip must be true or false"),
        (pose_text(seq=-1), "seq must be an integer"),
        (pose_text(seq=1.5), "seq must be an integer"),
        (pose_text(source="foot"), "source must be"),
        (pose_text(handedness="both"), "handedness must be one of ('left', 'right', 'none')"),
        (pose_text(t=-1), "t must be >= 0"),
        (pose_text(head={"p": [0, 1, 0]}), "head must be an object with exactly p and q"),
        (json.dumps({"type": "ping", "id": "x"}), "ping id"),
        (json.dumps({"type": "throw", "velocity": [9, 9, 9]}), "throw message has unknown key"),
        (json.dumps({"type": "session", "state": "paused"}), "session state"),
        (json.dumps({"type": "session", "state": "started", "mode": "x" * 300}), "printable"),
        ("x" * (MAX_MESSAGE_BYTES + 1), "over the 2048 limit"),
    ],
)
def test_every_malformed_message_is_refused_saying_why(text: str, reason: str) -> None:
    with pytest.raises(ValueError, match=re.escape(reason)):
        parse_client_message(text)


def test_an_out_of_order_pose_is_refused_and_a_new_connection_numbers_afresh() -> None:
    hand = WebXRHand()
    hand.client_connected()
    hand.accept(parse_client_message(pose_text(seq=5)).pose)
    with pytest.raises(ValueError, match="out of order"):
        hand.accept(parse_client_message(pose_text(seq=5, p=[9.0, 9.0, 9.0])).pose)
    np.testing.assert_allclose(hand.read().position, GOOD_POSE["p"])  # the refused one is not used
    assert hand.read().frame == "tracker" and hand.read().grip_closed
    hand.client_disconnected()
    assert not hand.status().connected and "disconnected" in hand.status().message
    hand.client_connected()
    hand.accept(parse_client_message(pose_text(seq=0)).pose)  # a reconnected page starts at 0
    assert hand.poses == 2


def test_webxr_hand_left_follows_that_hand_only_and_refuses_a_pose_of_the_other() -> None:
    hand = open_input("webxr:hand=left")
    assert isinstance(hand, WebXRHand) and hand.hand == "left" and hand.spec == "webxr:hand=left"
    hand.client_connected()
    hand.accept(parse_client_message(pose_text(seq=1, handedness="left")).pose)
    for other in ("right", None):  # another hand, or a page that does not say
        text = pose_text(seq=2, p=[9.0, 9.0, 9.0], **({"handedness": other} if other else {}))
        with pytest.raises(ValueError, match="follows the left hand \\(webxr:hand=left\\)"):
            hand.accept(parse_client_message(text).pose)
    np.testing.assert_allclose(hand.read().position, GOOD_POSE["p"])  # the refused are not used
    hand.accept(parse_client_message(pose_text(seq=2, handedness="left")).pose)  # seq not taken
    status = hand.status()
    assert status.extra["hand"] == "left" and status.extra["handedness"] == "left"
    assert WebXRHand().status().extra["hand"] == ""  # plain webxr: either hand
    plain = WebXRHand()
    with pytest.raises(ValueError, match="not connected"):
        plain.accept(parse_client_message(pose_text(seq=1)).pose)
    plain.client_connected()
    plain.accept(parse_client_message(pose_text(seq=1, handedness="right")).pose)
    assert plain.read().source == "controller/right"  # which input made it, for the record
    plain.accept(parse_client_message(pose_text(seq=2, source="hand")).pose)
    assert plain.poses == 2 and plain.read().source == "hand"  # a page that gave no hand


class FakeClock:
    """A clock the test moves (seconds)."""

    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def test_one_page_drives_the_hand_until_it_closes_leaves_vr_or_goes_quiet() -> None:
    """Two pages' poses are never mixed: the first to send drives the hand; the other's poses
    (and its placement) are refused, saying why, until the first closes, leaves VR or sends
    nothing for DRIVER_IDLE_SECONDS.  The panel's placement names no page and is not refused."""
    clock = FakeClock()
    hand = WebXRHand(clock=clock)
    first, second = object(), object()
    hand.client_connected(first)
    hand.client_connected(second)
    for page in (first, second):
        hand.set_session("started", "immersive-vr", page)
    hand.accept(parse_client_message(pose_text(seq=7, p=[0.1, 1.0, -0.4])).pose, first)
    refused = parse_client_message(pose_text(seq=0, p=[0.5, 1.5, -0.2])).pose
    with pytest.raises(ValueError, match="another page drives the hand"):
        hand.accept(refused, second)  # numbered from 0, its own: not "out of order"
    with pytest.raises(ValueError, match="another page drives the hand"):
        hand.place(second)
    np.testing.assert_allclose(hand.read().position, [0.1, 1.0, -0.4])
    assert hand.poses == 1 and hand.arrival(7) == clock.now
    assert "2 pages connected: one drives the hand" in hand.status().message
    hand.place()  # the panel's button
    with pytest.raises(ValueError, match="takes no throw from the headset"):
        hand.throw(first)  # no app behind it
    throws: list[str] = []
    hand.on_throw(lambda: throws.append("thrown"))
    assert parse_client_message('{"type": "throw"}').kind == "throw"
    hand.throw(first)
    with pytest.raises(ValueError, match="another page drives the hand: throw from that page"):
        hand.throw(second)
    assert throws == ["thrown"]

    clock.now += DRIVER_IDLE_SECONDS - 0.01  # still the first page's
    with pytest.raises(ValueError, match="another page drives the hand"):
        hand.accept(refused, second)
    clock.now += 0.02  # the first page has gone quiet: the second takes the hand
    hand.accept(refused, second)
    np.testing.assert_allclose(hand.read().position, [0.5, 1.5, -0.2])
    assert hand.arrival(7) is None and hand.arrival(0) == clock.now  # the driver's poses only
    with pytest.raises(ValueError, match="another page drives the hand"):
        hand.accept(parse_client_message(pose_text(seq=8)).pose, first)

    hand.set_session("ended", "", second)  # leaving VR lets go at once
    hand.place(second)  # from its own newest pose, out of VR too
    with pytest.raises(ValueError, match="the newest pose is another page's"):
        hand.place(first)  # not from the other page's pose (it placed from it before)
    hand.accept(parse_client_message(pose_text(seq=8, p=[0.2, 1.1, -0.4])).pose, first)
    np.testing.assert_allclose(hand.read().position, [0.2, 1.1, -0.4])
    assert hand.status().extra["session"] == "immersive-vr"
    hand.client_disconnected(first)  # closing lets go at once
    hand.accept(parse_client_message(pose_text(seq=1)).pose, second)
    np.testing.assert_allclose(hand.read().position, GOOD_POSE["p"])
    assert hand.status().extra["clients"] == 1 and hand.poses == 4
    with pytest.raises(ValueError, match="not connected"):
        hand.accept(parse_client_message(pose_text(seq=9)).pose, first)


@pytest.mark.parametrize(
    ("spec", "reason"),
    [
        ("webxr:hand=up", "hand must be left or right, got 'up'"),
        ("webxr:port=8081", "webxr takes only hand=left or hand=right, not port"),
        ("webxr:left", "webxr option 'left' must look like name=value"),
    ],
)
def test_a_webxr_option_it_does_not_take_is_refused_naming_it(spec: str, reason: str) -> None:
    with pytest.raises(ValueError, match=re.escape(reason)):
        open_input(spec)


# ---------------------------------------------------------------------- placement
def test_placement_puts_the_hand_at_the_grippers_home_and_the_gaze_along_the_robots_x() -> None:
    hand = np.array([0.3, 1.1, -0.2])
    # looking along +x of the headset's frame (a quarter turn about y from WebXR's -z)
    look_x = [0.0, -np.sin(np.pi / 4), 0.0, np.cos(np.pi / 4)]
    pose = parse_client_message(pose_text(p=hand.tolist(), head={"p": [0, 1.6, 0], "q": look_x}))
    placed = placement_from_pose(pose.pose)
    np.testing.assert_allclose(placed.apply(hand), calibration.DEFAULT_ROBOT_CENTRE, atol=1e-12)
    ahead = placed.apply(hand + np.array([1.0, 0.0, 0.0]))
    up = placed.apply(hand + np.array([0.0, 1.0, 0.0]))
    np.testing.assert_allclose(ahead - calibration.DEFAULT_ROBOT_CENTRE, [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(up - calibration.DEFAULT_ROBOT_CENTRE, [0, 0, 1], atol=1e-12)
    assert placed.scale == 1.0  # true scale: the hand is where the gripper is
    # before any placement: an operator at the origin facing -z, the hand in front of them
    np.testing.assert_allclose(
        default_workspace_map().apply([0.0, 1.15, -0.45]), calibration.DEFAULT_ROBOT_CENTRE
    )


def test_placement_refuses_a_vertical_gaze() -> None:
    with pytest.raises(ValueError, match="forward must not be vertical"):
        calibration.placement_map([0, 1, 0], [0, 1, 0])


# ---------------------------------------------------------------------- what is served
def test_the_page_loads_only_vendored_files_and_nothing_else_is_served() -> None:
    page = xr_server.static_file("/xr")
    assert page is not None and page.name == "index.html"
    imports = json.loads(re.search(r'importmap">(.*?)</script>', page.read_text(), re.S)[1])
    for target in imports["imports"].values():
        if not target.endswith("/"):
            assert xr_server.static_file(target) is not None, target
    # every module a vendored file imports resolves to a vendored file (nothing from a CDN)
    vendor = xr_server.PAGE_DIR / "vendor"
    for js in vendor.rglob("*.js"):
        for spec in re.findall(
            r"^\s*(?:import|export)[^'\"]*?from\s+'([^']+)'", js.read_text(), re.M
        ):
            if spec.startswith("."):
                assert (js.parent / spec).resolve().is_file(), (js, spec)
            else:
                assert spec == "three" or spec.startswith("three/examples/jsm/"), (js, spec)
                if spec != "three":
                    assert (vendor / "three" / spec.removeprefix("three/")).is_file(), spec
    for license_file in (
        "three/LICENSE",
        "urdf-loader/LICENSE",
        "iwer/LICENSE",
        "input-profiles/LICENSE.md",
    ):
        assert (vendor / license_file).is_file()
    assert xr_server.static_file("/xr/urdf/kr6.urdf") is not None
    # the input profiles' list names only the vendored models (no other is looked for)
    profiles = vendor / "input-profiles" / "profiles"
    listed = json.loads((profiles / "profilesList.json").read_text())
    for entry in listed.values():
        profile = json.loads((profiles / entry["path"]).read_text())
        for layout in profile["layouts"].values():
            asset = f"/xr/vendor/input-profiles/profiles/{profile['profileId']}/"
            assert xr_server.static_file(asset + layout["assetPath"]) is not None, layout
    for hand in ("left", "right"):  # the hand meshes are looked for by name
        assert xr_server.static_file(f"/xr/vendor/input-profiles/profiles/generic-hand/{hand}.glb")
    for refused in (
        "/xr/../server.py",
        "/xr/urdf/%2e%2e/make_kr6.py",
        "/xr/urdf/make_kr6.py",
        "/xr/vendor/README.md",
        "/xr/vendor/vendor.sh",
        "/index.html",
        "/xr/nothing.js",
        "/xr/%00.js",  # a NUL byte: it raised, a 500 with a traceback
        "/xr/vendor/a%00.js",
    ):
        assert xr_server.static_file(refused) is None, refused


# ---------------------------------------------------------------------- the WebSocket
def ws_url(app: Any, token: str | None = None) -> str:
    query = "" if token is None else f"?token={token}"
    return f"ws://127.0.0.1:{app.xr.port}/xr/ws{query}"


def origin(app: Any) -> str:
    return f"http://127.0.0.1:{app.xr.port}"


def test_the_websocket_refuses_other_origins_and_bad_messages_and_resumes(make_app) -> None:
    app = make_app(input_spec="webxr", xr_port=0)
    assert app.xr is not None and app.device.spec == "webxr"
    with pytest.raises(InvalidStatus) as refused:
        connect(ws_url(app), origin="http://evil.example")
    assert refused.value.response.status_code == 403
    wait_for(lambda: "another origin" in app.panel.input_status.content, what="the refusal shown")
    with pytest.raises(InvalidStatus):
        connect(ws_url(app))  # no Origin at all: not a page
    assert app.xr.refused_connections == 2

    ticks = app.loop.stats.ticks
    with connect(ws_url(app), origin=origin(app)) as ws:
        config = json.loads(ws.recv(timeout=BROWSER_WAIT))
        assert config["type"] == "config" and config["urdf"] == "urdf/kr6.urdf"
        ws.send(pose_text(seq=1))
        wait_for(lambda: app.loop.last_sample is not None, what="the pose to reach the loop")
        np.testing.assert_allclose(app.loop.last_sample.position, GOOD_POSE["p"])
        for bad, reason in (
            ('{"type": "pose"', "not JSON"),
            (pose_text(seq=1), "out of order"),
            (pose_text(seq=2, p=[0, 1e6, 0]), "out of range"),
        ):
            ws.send(bad)
            reply = json.loads(ws.recv(timeout=BROWSER_WAIT))
            while reply["type"] != "error":
                reply = json.loads(ws.recv(timeout=BROWSER_WAIT))
            assert reason in reply["reason"]
            wait_for(lambda r=reason: r in app.panel.input_status.content, what=f"'{reason}' shown")
        ws.send(json.dumps({"type": "ping", "id": 7}))
        reply = json.loads(ws.recv(timeout=BROWSER_WAIT))
        while reply["type"] != "pong":
            reply = json.loads(ws.recv(timeout=BROWSER_WAIT))
        assert reply["id"] == 7
        wait_for(
            lambda: json.loads(ws.recv(timeout=BROWSER_WAIT))["type"] == "frame", what="frames"
        )
    wait_for(lambda: "disconnected" in app.panel.input_status.content, what="'disconnected' shown")
    assert "**not connected**" in app.panel.input_status.content

    with connect(ws_url(app), origin=origin(app)) as ws:  # resumes: numbered from 0 again
        ws.send(pose_text(seq=0, p=[0.2, 1.0, -0.3]))
        wait_for(
            lambda: np.allclose(app.loop.last_sample.position, [0.2, 1.0, -0.3]),
            what="the reconnected page's pose in the loop",
        )
        ws.send("x" * (MAX_MESSAGE_BYTES + 10))
        with pytest.raises(ConnectionClosed) as closed:
            while True:
                ws.recv(timeout=BROWSER_WAIT)
        assert closed.value.rcvd.code == 1009
    wait_for(lambda: "byte limit" in app.panel.input_status.content, what="the oversize shown")
    assert app.loop.stats.ticks > ticks and app.loop.alive  # the loop ran throughout


def test_a_client_that_drops_before_its_request_is_one_warning_line_and_a_bug_keeps_its_trace(
    make_app, caplog: pytest.LogCaptureFixture, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A connection closed halfway through its HTTP request, or one that sends no HTTP at all,
    to the XR server or to the panel's (viser's), is logged as one warning naming the server,
    the client and why (websockets logs a 30-line traceback as an error); the servers go on
    serving.  A failure of the XR server's own code in the handshake keeps its error and
    traceback."""
    import socket

    app = make_app(input_spec="webxr", xr_port=0)
    servers = {
        "XR server": (app.xr.port, xr_server.HANDSHAKE_LOG.name),
        "panel server": (app.server.get_port(), "websockets.server"),
    }
    for _, logger in servers.values():
        caplog.set_level(logging.WARNING, logger=logger)

    def logged(logger: str) -> list[logging.LogRecord]:
        return [r for r in caplog.records if r.name == logger]

    for label, (port, logger) in servers.items():
        partial = f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n".encode()
        for sent in (partial, b"HELLO\r\n\r\n"):
            with socket.create_connection(("127.0.0.1", port)) as raw:
                raw.sendall(sent)
        wait_for(lambda n=logger: len(logged(n)) >= 2, what=f"the {label}'s two failures logged")
        for record in logged(logger):
            assert record.levelno == logging.WARNING and record.exc_info is None
            message = record.getMessage()
            assert message.startswith(f"{label}: a connection from 127.0.0.1:")
            assert "did not receive a valid HTTP request" in message
        assert "connection closed while reading HTTP headers" in logged(logger)[0].getMessage()
    with connect(ws_url(app), origin=origin(app)) as ws:  # still serving
        assert json.loads(ws.recv(timeout=BROWSER_WAIT))["type"] == "config"
    with urllib.request.urlopen(app.url, timeout=BROWSER_WAIT) as panel:
        assert panel.status == 200

    caplog.clear()

    def broken(path: str) -> None:
        raise RuntimeError("a bug in serving a file")

    monkeypatch.setattr(xr_server, "static_file", broken)
    with pytest.raises(urllib.error.HTTPError) as failed:
        urllib.request.urlopen(f"{origin(app)}/xr/", timeout=BROWSER_WAIT)
    assert failed.value.code == 500
    failed.value.close()  # the server logs the failure once the client has closed
    ours = xr_server.HANDSHAKE_LOG.name
    wait_for(lambda: len(logged(ours)) >= 1, what="the server's own failure logged")
    (record,) = logged(ours)
    assert record.levelno == logging.ERROR and record.getMessage() == "opening handshake failed"
    assert isinstance(record.exc_info[1], RuntimeError)


def next_frame(ws: Any) -> dict[str, Any]:
    """The next frame message on ``ws`` (other messages skipped)."""
    while True:
        message = json.loads(ws.recv(timeout=BROWSER_WAIT))
        if message["type"] == "frame":
            return message


def test_frames_wait_for_the_pages_ack_and_carry_the_hops_they_went_through(make_app) -> None:
    app = make_app(input_spec="webxr", xr_port=0)
    app.xr.ack_timeout = 1e9  # never send past a missing ack (the default is a second)
    with connect(ws_url(app), origin=origin(app)) as ws:
        first = next_frame(ws)
        held = app.xr.frames_held
        wait_for(lambda: app.xr.frames_held >= held + 5, what="frames held back for the ack")
        # nothing but the one frame was sent while it was not acknowledged
        with pytest.raises(TimeoutError):
            while json.loads(ws.recv(timeout=0))["type"] != "frame":
                pass
        ws.send(pose_text(seq=0))
        wait_for(lambda: app.loop.latest.sample_time > 0, what="the pose in a loop frame")
        held = app.xr.frames_held
        wait_for(lambda: app.xr.frames_held > held, what="a frame with the pose held back")
        ws.send(json.dumps({"type": "ack", "id": first["n"]}))
        second = next_frame(ws)  # the newest frame, at once
        assert second["n"] > first["n"] + 4
        trace = second["trace"]
        arrived = app.device.arrival(0)
        assert arrived is not None and app.device.arrival(1) is None
        # the pose's arrival, the loop's frame, the app's receipt, the send: in that order
        assert trace["sample"] <= trace["built"] <= trace["app"] <= trace["sent"]
        # the sample stamp is the pose's arrival (monotonic, sent as epoch ms)
        epoch = 1000.0 * (arrived + time.time() - time.monotonic())
        assert trace["sample"] == pytest.approx(epoch, abs=1.0)
        with pytest.raises(ValueError, match="ack id"):
            parse_client_message(json.dumps({"type": "ack", "id": -1}))
    app.xr.flow_control = False  # every frame goes out, acknowledged or not
    with connect(ws_url(app), origin=origin(app)) as ws:
        numbers = [next_frame(ws)["n"] for _ in range(3)]
        assert numbers == sorted(set(numbers))


def test_the_threads_from_the_hand_to_the_page_can_be_made_real_time(make_app) -> None:
    app = make_app(input_spec="webxr", xr_port=0)
    # "normal" alone until the loop process reports what it got ("normal (...refused...)")
    wait_for(lambda: app.loop.stats.scheduling != "normal", what="the loop's scheduling")
    names = ("vrcatch-pump", "vrcatch-loop-receiver", "vrcatch-xr")
    threads = [t for t in threading.enumerate() if t.name in names]
    assert sorted(t.name for t in threads) == sorted(names)

    def policies() -> set[int]:
        return {os.sched_getscheduler(t.native_id) for t in threads}

    assert policies() == {os.SCHED_OTHER}  # the default: only the loop process is real-time
    got = app.set_app_threads_realtime(True)
    if app.loop.stats.scheduling.startswith("SCHED_FIFO"):  # the OS allows it here
        assert got == app.app_threads_scheduling == f"SCHED_FIFO {control.APP_THREAD_PRIORITY}"
        assert policies() == {os.SCHED_FIFO}
        assert {os.sched_getparam(t.native_id).sched_priority for t in threads} == {
            control.APP_THREAD_PRIORITY
        }
    else:
        assert got.startswith("normal")
    assert app.set_app_threads_realtime(False) == "normal"
    assert policies() == {os.SCHED_OTHER}


def test_the_websocket_wants_the_apps_token(make_app) -> None:
    app = make_app(input_spec="webxr", xr_port=0, token="s3cret")
    assert app.xr.url.endswith("/xr?token=s3cret")
    for token in (None, "wrong"):
        with pytest.raises(InvalidStatus) as refused:
            connect(ws_url(app, token), origin=origin(app))
        assert refused.value.response.status_code == 403
    with connect(ws_url(app, "s3cret"), origin=origin(app)) as ws:
        assert json.loads(ws.recv(timeout=BROWSER_WAIT))["type"] == "config"


def _handshake(port: int, headers: list[tuple[str, str]]) -> bytes:
    """The status line of a raw WebSocket handshake to ``/xr/ws`` with these headers."""
    lines = [
        "GET /xr/ws HTTP/1.1",
        "Upgrade: websocket",
        "Connection: Upgrade",
        "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==",
        "Sec-WebSocket-Version: 13",
        *(f"{name}: {value}" for name, value in headers),
    ]
    with socket.create_connection(("127.0.0.1", port), timeout=BROWSER_WAIT) as sock:
        sock.sendall(("\r\n".join(lines) + "\r\n\r\n").encode())
        return sock.recv(200).split(b"\r\n")[0]


def test_a_page_that_names_another_host_or_a_header_twice_is_refused(make_app) -> None:
    """DNS rebinding: a site whose name is made to resolve to 127.0.0.1 sends that name as both
    Host and Origin, and the origin check passed; a header given twice raised (HTTP 500)."""
    app = make_app(input_spec="webxr", xr_port=0)
    port = app.xr.port
    rebound = socket.create_connection(("127.0.0.1", port), timeout=BROWSER_WAIT)
    with pytest.raises(InvalidStatus) as refused:
        connect(
            f"ws://evil.example:{port}/xr/ws", origin=f"http://evil.example:{port}", sock=rebound
        )
    assert refused.value.response.status_code == 403
    wait_for(lambda: "DNS rebinding" in app.panel.input_status.content, what="the refusal shown")
    here = [("Host", f"127.0.0.1:{port}"), ("Origin", origin(app))]
    assert _handshake(port, [*here, ("Origin", "http://evil.example")]) == b"HTTP/1.1 403 Forbidden"
    assert _handshake(port, [*here, ("Host", "evil.example")]) == b"HTTP/1.1 403 Forbidden"
    assert app.xr.refused_connections == 3
    assert _handshake(port, here) == b"HTTP/1.1 101 Switching Protocols"  # as the page does
    for name in ("localhost", "[::1]"):  # loopback's own names
        assert host_refusal(f"{name}:{port}", "127.0.0.1") is None
    assert host_refusal("evil.example", "0.0.0.0") is None  # on the LAN: any name


def test_a_placement_with_the_loop_down_changes_nothing_and_says_why(make_app) -> None:
    """It set the map, then raised out of the page's handler: the socket closed (1011)."""
    app = make_app(input_spec="webxr", xr_port=0)
    with connect(ws_url(app), origin=origin(app)) as ws:
        ws.send(pose_text(seq=0))
        wait_for(lambda: app.loop.last_sample is not None, what="the pose")
        app.loop.stop()
        before = app.workspace_map
        ws.send(json.dumps({"type": "place"}))
        reply = json.loads(ws.recv(timeout=BROWSER_WAIT))
        while reply["type"] != "error":
            reply = json.loads(ws.recv(timeout=BROWSER_WAIT))
        assert reply["reason"].startswith(
            "map not applied: the control loop process is not running"
        )
        assert app.workspace_map is before
        ws.send(json.dumps({"type": "ping", "id": 1}))  # the socket is still open
        while reply["type"] != "pong":
            reply = json.loads(ws.recv(timeout=BROWSER_WAIT))


def test_a_new_map_reaches_a_page_whose_socket_had_not_drained(make_app) -> None:
    """A config sent while a page's socket held a backlog was dropped as a frame is: the page
    placed the robot with the old map until the next change (a headset on a Wi-Fi that
    stalled as the operator calibrated)."""
    app = make_app(input_spec="webxr", xr_port=0)
    app.xr.flow_control = False  # every frame goes out: the unread ones pile up on the server
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)  # before connecting: it holds
    sock.connect(("127.0.0.1", app.xr.port))
    # the client reads only what recv() asks for once its small queue is full (and sends no
    # keepalive ping, whose pong it would not read)
    with connect(ws_url(app), origin=origin(app), sock=sock, max_queue=1, ping_interval=None) as ws:
        assert json.loads(ws.recv(timeout=BROWSER_WAIT))["type"] == "config"
        (page,) = app.xr._clients  # its server side: a small send buffer fills in seconds
        page.transport.get_extra_info("socket").setsockopt(
            socket.SOL_SOCKET, socket.SO_SNDBUF, 4096
        )
        wait_for(lambda: app.xr.frames_skipped > 0, what="frames skipped for the backlog")
        moved = calibration.WorkspaceMap(np.eye(3), np.array([0.0, 0.0, 0.25]))
        app.set_calibration(moved)
        wait_for(lambda: app.xr.configs_deferred == 1, what="the config held for the backlog")
        # the page reads again: the new map comes, unasked
        config = json.loads(ws.recv(timeout=BROWSER_WAIT))
        while config["type"] != "config":
            config = json.loads(ws.recv(timeout=BROWSER_WAIT))
        assert config["map"] == moved.to_dict()


def test_webxr_needs_the_xr_page_and_only_a_headset_places_the_robot(make_app) -> None:
    app = make_app(start=False)
    with pytest.raises(ValueError, match="serve --input webxr"):
        app.switch_input("webxr")
    before = app.workspace_map
    assert app.panel.calibration_panel.place() is None
    assert "cannot place the robot" in app.panel.calibration_panel.status.content
    assert app.workspace_map is before


def test_a_second_page_does_not_take_the_gripper_until_the_first_closes(make_app) -> None:
    """Two real pages on the XR server: the second's poses are refused with the reason in its
    reply and the panel, the loop follows the first; when the first closes, the second's next
    pose moves the hand.  A webxr device chosen again in the panel knows the page is there."""
    app = make_app(input_spec="webxr", xr_port=0)
    with connect(ws_url(app), origin=origin(app)) as second:
        with connect(ws_url(app), origin=origin(app)) as first:
            first.send(pose_text(seq=0, p=[0.1, 1.0, -0.4]))
            wait_for(lambda: app.device.poses == 1, what="the first page's pose taken")
            wait_for(lambda: app.device.status().extra["clients"] == 2, what="both pages")
            second.send(pose_text(seq=0, p=[0.5, 1.5, -0.2]))
            reply = json.loads(second.recv(timeout=BROWSER_WAIT))
            while reply["type"] != "error":
                reply = json.loads(second.recv(timeout=BROWSER_WAIT))
            assert "another page drives the hand" in reply["reason"]
            wait_for(
                lambda: "another page drives the hand" in app.panel.input_status.content,
                what="the refusal shown in the panel",
            )
            assert app.device.poses == 1
            np.testing.assert_allclose(app.loop.last_sample.position, [0.1, 1.0, -0.4])
        wait_for(lambda: app.device.status().extra["clients"] == 1, what="the first page closed")
        second.send(pose_text(seq=1, p=[0.5, 1.5, -0.2]))
        wait_for(
            lambda: np.allclose(app.loop.last_sample.position, [0.5, 1.5, -0.2]),
            what="the second page's pose in the loop",
        )
        assert app.device.refusals == 1
        app.switch_input("mouse")  # and back: the new device knows the page still connected
        device = app.switch_input("webxr")
        assert device.status().extra["clients"] == 1
        second.send(pose_text(seq=2, p=[0.3, 1.2, -0.3]))
        wait_for(lambda: device.poses == 1, what="the page's pose taken by the new device")
        assert device.refusals == 0


def test_a_pages_throw_request_throws_one_ball_as_the_panels_throw_does(make_app) -> None:
    """``{"type": "throw"}`` (the controller's B/Y button) launches a ball through the loop;
    the throw ends and is counted, and the page's frames carry the counters its board shows."""
    app = make_app(input_spec="webxr", xr_port=0)
    with connect(ws_url(app), origin=origin(app)) as ws:
        ws.send(pose_text(seq=0))
        wait_for(lambda: app.device.poses == 1, what="the page's pose taken")
        ws.send(json.dumps({"type": "throw"}))
        wait_for(
            lambda: app.loop.counters["throws"] == 1 and not app.loop.busy,
            timeout=BROWSER_WAIT,
            what="the headset's throw to end",
        )
        wait_for(
            lambda: (
                json.loads(ws.recv(timeout=BROWSER_WAIT)).get("counters", {}).get("throws") == 1
            ),
            what="a frame with the throw counted",
        )
    assert app.device.refusals == 0


def test_the_panels_place_button_maps_the_headsets_hand_to_the_grippers_home(make_app) -> None:
    app = make_app(input_spec="webxr", xr_port=0)
    tab = app.panel.calibration_panel
    assert tab.place() is None and "no pose from the headset yet" in tab.status.content
    with connect(ws_url(app), origin=origin(app)) as ws:
        ws.send(pose_text(seq=0))
        wait_for(lambda: app.loop.last_sample is not None, what="the pose in the loop")
        placed = tab.place()
        assert placed is not None and app.workspace_map is placed
        np.testing.assert_allclose(placed.apply(GOOD_POSE["p"]), calibration.DEFAULT_ROBOT_CENTRE)
        # the page is told the new map (it draws the robot where the map puts it)
        wait_for(
            lambda: json.loads(ws.recv(timeout=BROWSER_WAIT)).get("map") == placed.to_dict(),
            what="the new map sent to the page",
        )
        # the gripper goes to its home point under the hand
        wait_for(
            lambda: np.linalg.norm(app.loop.latest.tcp - calibration.DEFAULT_ROBOT_CENTRE) < 0.01,
            what="the gripper at the placed hand",
        )
        ws.send(json.dumps({"type": "place"}))  # the page's button (or A/X) does the same
        wait_for(lambda: app.workspace_map is not placed, what="the page's placement")
        np.testing.assert_allclose(app.workspace_map.to_dict()["translation"], placed.translation)
    tab.apply(app.default_workspace_map(), "default")  # "Use default map": the headset's own
    assert app.workspace_map.scale == 1.0


# ---------------------------------------------------------------------- TLS
def test_the_certificate_is_made_once_reused_and_served(tmp_path: Path) -> None:
    names = ("127.0.0.1", "localhost")
    first = tls.ensure_certificate(tmp_path / "tls", names)
    again = tls.ensure_certificate(tmp_path / "tls", names)
    assert first.created and not again.created
    assert again.fingerprint == first.fingerprint and re.fullmatch(
        r"([0-9A-F]{2}:){31}[0-9A-F]{2}", first.fingerprint
    )
    assert first.key_path.stat().st_mode & 0o077 == 0  # the key is its owner's alone
    other = tls.ensure_certificate(tmp_path / "tls", ("192.0.2.7",))  # a name it lacks: a new one
    assert other.created and other.fingerprint != first.fingerprint
    served = tls.ensure_certificate(tmp_path / "tls", names)
    server = xr_server.XRServer(host="127.0.0.1", port=0, ssl_context=served.ssl_context())
    server.start()
    try:
        assert server.url.startswith("https://127.0.0.1:")
        client = ssl.create_default_context(cafile=str(served.cert_path))
        with urllib.request.urlopen(server.url, context=client, timeout=BROWSER_WAIT) as reply:
            assert reply.status == 200 and b"importmap" in reply.read()
        pem = ssl.get_server_certificate(("127.0.0.1", server.port))
        assert tls.fingerprint_of(pem.encode()) == served.fingerprint
        steps = tls.trust_steps(served, server.url)
        assert served.fingerprint in steps and "Quest" in steps
    finally:
        server.stop()


def test_a_reused_certificate_file_with_a_chain_prints_the_served_fingerprint(
    tmp_path: Path,
) -> None:
    """A certificate file holding a chain (a leaf, then another certificate, as a CA's
    fullchain.pem) is reused; its fingerprint was taken over the whole file's base64, so where
    the leaf's had no padding the printed one was not the served certificate's."""
    names = ("127.0.0.1",)
    leaf = tls.ensure_certificate(tmp_path / "tls", names)
    other = tls.ensure_certificate(tmp_path / "other", ("192.0.2.7",))
    served = leaf.fingerprint
    chained = b"Bag Attributes\n" + leaf.cert_path.read_bytes() + other.cert_path.read_bytes()
    for pem in (chained, leaf.cert_path.read_bytes() + other.cert_path.read_bytes()):
        leaf.cert_path.write_bytes(pem)
        again = tls.ensure_certificate(tmp_path / "tls", names)
        assert not again.created and again.fingerprint == served
    server = xr_server.XRServer(host="127.0.0.1", port=0, ssl_context=again.ssl_context())
    server.start()
    try:
        pem = ssl.get_server_certificate(("127.0.0.1", server.port))
        assert tls.fingerprint_of(pem.encode()) == again.fingerprint
    finally:
        server.stop()


def test_an_address_typed_in_another_form_reuses_its_certificate(tmp_path: Path) -> None:
    """``--host 0:0:0:0:0:0:0:1`` made a new key at every start: the certificate's addresses
    are read in their canonical form (``::1``) and the host was compared as typed."""
    first = tls.ensure_certificate(tmp_path / "tls", ("0:0:0:0:0:0:0:1",))
    again = tls.ensure_certificate(tmp_path / "tls", ("0:0:0:0:0:0:0:1",))
    assert first.created and not again.created and again.fingerprint == first.fingerprint
    assert not tls.ensure_certificate(tmp_path / "tls", ("::1",)).created


@pytest.mark.parametrize(
    ("damage", "reason"),
    [
        ("cert cut", "is not a PEM certificate"),
        ("key garbage", "is not an unencrypted PEM private key"),
        ("key of another pair", "is not the key of"),
        ("key readable by others", "could be read by others than its owner"),
        ("cert missing", "was there without its pair"),
    ],
)
def test_a_damaged_or_exposed_certificate_pair_is_made_again_saying_why(
    tmp_path: Path, damage: str, reason: str
) -> None:
    """A cut certificate raised cryptography's error without the file's name; a damaged key,
    one from a crash between the two writes, or one others could read was served again."""
    names = ("127.0.0.1",)
    first = tls.ensure_certificate(tmp_path / "tls", names)
    if damage == "cert cut":
        first.cert_path.write_bytes(first.cert_path.read_bytes()[:100])
    elif damage == "key garbage":
        first.key_path.write_bytes(b"-----BEGIN PRIVATE KEY-----\nnot a key\n")
    elif damage == "key of another pair":
        other = tls.ensure_certificate(tmp_path / "other", names)
        first.key_path.write_bytes(other.key_path.read_bytes())
    elif damage == "key readable by others":
        first.key_path.chmod(0o644)
    else:
        first.cert_path.unlink()
    again = tls.ensure_certificate(tmp_path / "tls", names)
    assert again.created and reason in again.remade_because
    assert again.fingerprint != first.fingerprint
    assert again.key_path.stat().st_mode & 0o077 == 0
    again.ssl_context()  # the pair loads
    assert reason in tls.trust_steps(again, "https://127.0.0.1:1/xr")
    reused = tls.ensure_certificate(tmp_path / "tls", names)
    assert not reused.created and reused.remade_because == ""


def test_every_response_isolates_the_page_and_its_socket_worker_is_served(make_app) -> None:
    """The page's shared frame buffer needs cross-origin isolation: the headers are on the page,
    its scripts (the socket's worker among them), the vendored modules and the URDF."""
    app = make_app(input_spec="webxr", xr_port=0)
    base = f"http://127.0.0.1:{app.xr.port}"
    for path in ("/xr", "/xr/xr.js", "/xr/xr-socket.js", "/xr/vendor/three/three.module.js",
                 "/xr/urdf/kr6.urdf"):  # fmt: skip
        with urllib.request.urlopen(base + path, timeout=BROWSER_WAIT) as reply:
            assert reply.status == 200, path
            for name, value in xr_server.ISOLATION_HEADERS.items():
                assert reply.headers[name] == value, (path, name)
    with pytest.raises(urllib.error.HTTPError) as missing:
        urllib.request.urlopen(base + "/xr/nothing.js", timeout=BROWSER_WAIT)
    assert missing.value.code == 404


@pytest.mark.browser
def test_the_page_takes_frames_from_its_socket_worker_and_resumes_when_the_server_returns(
    make_app,
) -> None:
    """The page is cross-origin isolated and takes the loop's frames from its socket worker's
    shared buffer (with ``transport=message``, as the worker's messages); its pings are
    answered.  When the server goes, the page says so; when it is back on the same port the
    page reconnects, numbers its poses afresh and they reach the loop again."""
    from playwright.sync_api import sync_playwright

    from vrcatch_web.app.browser import enter_emulated_xr, free_port, launch_chromium

    app = make_app(input_spec="webxr", xr_port=free_port())
    with sync_playwright() as p:
        browser = launch_chromium(p)
        try:
            for transport in ("message", "shared"):
                page = browser.new_page(viewport={"width": 320, "height": 240})
                page.set_default_timeout(PAGE_TIMEOUT_MS)
                query = "" if transport == "shared" else "transport=message"
                enter_emulated_xr(page, app.xr.url + ("&" if "?" in app.xr.url else "?") + query)
                state = page.evaluate("[self.crossOriginIsolated, vrcatch.transport]")
                assert state == [True, transport]
                taken = page.evaluate("vrcatch.framesReceived")
                page.wait_for_function(f"vrcatch.framesReceived >= {taken + 10}")
                assert page.evaluate("vrcatch.ping(1)")
                page.wait_for_function("vrcatch.rtt.length >= 1")
                assert page.evaluate("vrcatch.errors") == []
                if transport == "message":
                    page.close()
            poses = app.device.poses
            app.xr.stop()
            page.wait_for_function("!vrcatch.connected")
            assert "disconnected" in page.locator("#status").inner_text()
            app.xr.start()
            page.wait_for_function("vrcatch.connected")
            wait_for(
                lambda: (
                    app.device.poses > poses + 10
                    and app.device.status().extra["session"] == "immersive-vr"
                ),
                timeout=BROWSER_WAIT,
                what="the reconnected page's poses and session",
            )
            assert app.device.refusals == 0  # numbered afresh: none out of order
            taken = page.evaluate("vrcatch.framesReceived")
            page.wait_for_function(f"vrcatch.framesReceived >= {taken + 10}")
        finally:
            browser.close()


@contextlib.contextmanager
def small_page() -> Iterator[Any]:
    """A 320x240 page of a fresh headless Chromium, with the tests' timeout (closed after)."""
    from playwright.sync_api import sync_playwright

    from vrcatch_web.app.browser import launch_chromium

    with sync_playwright() as p:
        browser = launch_chromium(p)
        try:
            page = browser.new_page(viewport={"width": 320, "height": 240})
            page.set_default_timeout(PAGE_TIMEOUT_MS)
            yield page
        finally:
            browser.close()


@pytest.mark.browser
def test_a_new_map_while_the_models_load_does_not_load_them_again(make_app) -> None:
    """A config that arrives while the robot and the hand meshes are still loading (a new map:
    a placement, a calibration) moves the world but loads nothing again: one robot in the
    scene, one open and one closed hand.  The page's model requests are held until the
    second config has been applied."""
    app = make_app(input_spec="webxr", xr_port=0)
    models = re.compile(r"/xr/(urdf/[^/?]+\.urdf|hand/[^/?]+\.stl)(\?|$)")
    with small_page() as page:
        held: list[Any] | None = []
        asked: list[str] = []

        def hold(route: Any) -> None:  # until released (held is None), then let it go
            asked.append(route.request.url)
            if held is None:
                route.continue_()
            else:
                held.append(route)

        page.route(models, hold)
        page.goto(app.xr.url)
        page.wait_for_function("window.vrcatch && vrcatch.config !== null")
        page.evaluate("window.firstConfig = vrcatch.config")
        app.xr.set_workspace_map(app.workspace_map)  # sent to the page again, as is
        page.wait_for_function("vrcatch.config !== window.firstConfig")
        released, held = held, None
        for route in released:
            route.continue_()
        page.wait_for_function("vrcatch.robotLoaded && vrcatch.handLoaded")
        drawn = page.evaluate(
            "(() => { let robots = 0; vrcatch.scene.traverse((o) => { if (o.isURDFRobot) "
            "robots += 1; }); return [robots, vrcatch.scene.getObjectByName('hand-model')"
            ".children.map((c) => c.name).sort()]; })()"
        )
        assert drawn == [1, ["hand-closed", "hand-open"]]
        assert len(asked) == 3, asked  # the URDF and the two hand meshes, once each
        assert page.evaluate("vrcatch.errors") == []


#: the recorded frames' clock state, one row per frame callback: the frame's slot, when the
#: callback ran, the grid's origin and period (ms, the page's clock) and the rate (Hz)
RECORD_SLOTS = (
    "(n) => new Promise((done) => { const rows = []; const tick = () => { const c = vrcatch.clock; "
    "rows.push([c.slot, performance.now(), c.origin, c.period, c.rate]); "
    "if (rows.length < n) requestAnimationFrame(tick); else done(rows); }; "
    "requestAnimationFrame(tick); })"
)


@pytest.mark.browser
def test_an_emulated_headset_runs_its_frames_at_the_display_rate_the_page_asks_for(
    make_app,
) -> None:
    """With IWER the page's frames come from the emulated headset's clock, not the window's
    60 Hz: ``rate=120`` asks the session for 120 Hz, and every frame then runs in its own slot
    of a 1000/120 ms grid, no earlier than the slot.  A rate the headset does not offer is
    refused naming the ones it does; another offered rate moves the grid while poses go on
    reaching the loop.  ``clock=window`` keeps Chromium's own requestAnimationFrame, and a
    refused ``rate=`` in the URL is said in the status line, the headset's own rate kept."""
    from playwright.sync_api import Error as PlaywrightError
    from playwright.sync_api import sync_playwright

    from vrcatch_web.app.browser import enter_emulated_xr, launch_chromium

    app = make_app(input_spec="webxr", xr_port=0)
    url = app.xr.url + ("&" if "?" in app.xr.url else "?")
    with sync_playwright() as p:
        browser = launch_chromium(p)
        try:
            page = browser.new_page(viewport={"width": 320, "height": 240})
            page.set_default_timeout(PAGE_TIMEOUT_MS)
            enter_emulated_xr(page, url + "rate=120")
            page.wait_for_function("vrcatch.clock.rate === 120")
            assert page.evaluate("vrcatch.clock.source") == "device"
            assert "120 Hz" in page.locator("#status").inner_text()

            def frames_on_the_grid(rate: int) -> None:
                rows = np.asarray(page.evaluate(RECORD_SLOTS, 30))
                slot, ran, origin, period, rates = rows.T
                assert set(rates) == {rate} and np.allclose(period, 1000.0 / rate)
                steps = (slot - origin) / period
                assert np.allclose(steps, np.round(steps), atol=1e-6), "a frame off the grid"
                assert np.all(np.diff(slot) > 0), "two frames in one slot"
                assert np.all(ran >= slot - 0.01), "a frame before its slot"

            frames_on_the_grid(120)
            with pytest.raises(PlaywrightError, match=r"rate=61 .* \(72, 80, 90, 120\)"):
                page.evaluate("vrcatch.setFrameRate(61)")
            poses = app.device.poses
            assert page.evaluate("vrcatch.setFrameRate(72)") == 72
            page.wait_for_function("vrcatch.clock.rate === 72")
            frames_on_the_grid(72)
            wait_for(
                lambda: app.device.poses > poses + 10,
                timeout=BROWSER_WAIT,
                what="poses at the new rate",
            )
            assert page.evaluate("vrcatch.errors") == []
            page.close()
            window = browser.new_page(viewport={"width": 320, "height": 240})
            window.set_default_timeout(PAGE_TIMEOUT_MS)
            enter_emulated_xr(window, url + "clock=window")
            assert window.evaluate("vrcatch.clock.source") == "window"
            assert window.evaluate("String(requestAnimationFrame).includes('[native code]')")
            window.close()
            refused = browser.new_page(viewport={"width": 320, "height": 240})
            refused.set_default_timeout(PAGE_TIMEOUT_MS)
            enter_emulated_xr(refused, url + "rate=61")  # the status says so; the rate stays
            refused.wait_for_function("vrcatch.notice !== '' && vrcatch.clock.rate !== null")
            status = refused.locator("#status").inner_text()
            assert "rate=61 is not a display rate this headset offers (72, 80, 90, 120)" in status
            nominal = refused.evaluate("vrcatch.device.internalNominalFrameRate")
            assert refused.evaluate("vrcatch.clock.rate") == nominal and f"{nominal} Hz" in status
        finally:
            browser.close()


def two_more_frame_callbacks(page: Any) -> None:
    """Wait until the page has run two more frame callbacks (each sends a pose).  A model
    loads between frames, and the sphere marker is shown or hidden in each frame callback:
    read after two more, the page shows what a frame makes of the model, not the instant it
    arrived."""
    sent = page.evaluate("vrcatch.posesSent")
    page.wait_for_function(f"vrcatch.posesSent >= {sent + 2}")


#: the right input's model entry in the page
RIGHT_INPUT = "vrcatch.inputModels.find((e) => e.source && e.source.handedness === 'right')"


def right_controller_drawn(app: Any, **enter: Any) -> tuple[dict[str, Any], list[str], list]:
    """Enter the emulated session (``enter``: :func:`enter_emulated_xr`'s options) in a small
    page, wait for the right controller's model and say how it is drawn: its profiles, where
    it is, the pose the page sent and whether the sphere shows; with the URLs the page asked
    for and the page's errors."""
    from vrcatch_web.app.browser import enter_emulated_xr

    with small_page() as page:
        requested: list[str] = []
        page.on("request", lambda request: requested.append(request.url))
        enter_emulated_xr(page, app.xr.url, **enter)
        page.wait_for_function(f"(({RIGHT_INPUT}) || {{}}).controller?.children.length > 0")
        two_more_frame_callbacks(page)
        drawn = page.evaluate(
            f"(() => {{ const e = {RIGHT_INPUT}; vrcatch.scene.updateMatrixWorld(true); return {{"
            " profiles: e.source.profiles, at: e.controller.matrixWorld.elements.slice(12, 15),"
            " sent: vrcatch.lastSent,"
            " marker: vrcatch.scene.getObjectByName('input-marker').visible }; })()"
        )
        return drawn, requested, page.evaluate("vrcatch.errors")


@pytest.mark.browser
@pytest.mark.parametrize(
    "headset, profile", [("quest2", "oculus-touch-v3"), ("quest-pro", "meta-quest-touch-pro")]
)
def test_a_quest_2_or_pro_controller_is_drawn_by_its_own_model(
    make_app, headset: str, profile: str
) -> None:
    """The Quest 2's and the Quest Pro's controllers are drawn by their own input profiles'
    models (vendored beside the Quest 3's), at the grip pose the page sends, with no sphere."""
    app = make_app(input_spec="webxr", xr_port=0)
    own, requested, errors = right_controller_drawn(app, headset=headset)
    assert own["profiles"][0] == profile
    assert not own["marker"]
    np.testing.assert_allclose(own["at"], own["sent"], atol=1e-5)
    models = f"http://127.0.0.1:{app.xr.port}/xr/vendor/input-profiles/profiles/"
    assert models + f"{profile}/right.glb" in requested
    assert models + "meta-quest-touch-plus/right.glb" not in requested
    assert errors == []


#: counts, from now on, the XR frames drawn (``scene.onAfterRender``) and each mesh's draws
#: (its ``onBeforeRender``, which three.js calls once per view it draws the mesh in)
COUNT_MESH_DRAWS = """() => {
  window.meshDraws = { frames: 0, meshes: new Map() };
  vrcatch.scene.onAfterRender = () => { meshDraws.frames += 1; };
  vrcatch.scene.traverse((o) => {
    if (!o.isMesh) return;
    meshDraws.meshes.set(o, 0);
    o.onBeforeRender = () => meshDraws.meshes.set(o, meshDraws.meshes.get(o) + 1);
  });
}"""
#: each drawn mesh's draws per XR frame since :data:`COUNT_MESH_DRAWS`, and the frames, and
#: the names (or their parents') of the meshes drawn in only some of the frames
MESH_DRAWS_PER_FRAME = """() => [meshDraws.frames,
  [...meshDraws.meshes.values()].filter((n) => n > 0).map((n) => n / meshDraws.frames),
  [...meshDraws.meshes].filter(([o, n]) => n > 0 && n % meshDraws.frames !== 0)
    .map(([o]) => o.name || (o.parent && o.parent.name) || o.type)]"""


@pytest.mark.browser
def test_a_view_with_no_pixels_is_not_drawn_and_two_eyes_are_both_drawn(make_app) -> None:
    """IWER's one-eye Quest 3 has a second view 0 pixels wide: the page draws each mesh once
    per XR frame, in the view with pixels.  With IWER's stereo on, both eyes have pixels and
    each mesh is drawn twice."""
    from vrcatch_web.app.browser import enter_emulated_xr

    app = make_app(input_spec="webxr", xr_port=0)
    with small_page() as page:
        enter_emulated_xr(page, app.xr.url)
        # every connected controller's model loaded: until the driving one's has, a sphere is
        # drawn in its place (a mesh drawn in only some of the counted frames: a busy machine)
        page.wait_for_function(
            "vrcatch.inputModels.some((e) => e.source)"
            " && vrcatch.inputModels.every((e) => !e.source || e.controller.children.length > 0)"
        )
        for stereo, views in ((False, 1.0), (True, 2.0)):
            page.evaluate(f"vrcatch.device.stereoEnabled = {'true' if stereo else 'false'}")
            frames = page.evaluate("vrcatch.clock.frames")
            page.wait_for_function(f"vrcatch.clock.frames > {frames + 2}")  # the new viewports
            page.evaluate(COUNT_MESH_DRAWS)
            page.wait_for_function("meshDraws.frames >= 20")
            drawn, per_frame, partly = page.evaluate(MESH_DRAWS_PER_FRAME)
            assert len(per_frame) >= 20  # the robot's meshes, the controllers', the launch point
            assert per_frame == [views] * len(per_frame), (stereo, drawn, partly, per_frame)
        assert page.evaluate("vrcatch.errors") == []


#: the counters board's normal and the direction from it to the robot's base at its height,
#: both in the headset's frame
BOARD_FACING = """(() => {
  const board = vrcatch.scene.getObjectByName('counters-board');
  const vector = () => board.position.clone();
  const normal = board.getWorldDirection(vector());
  const base = board.parent.localToWorld(vector().set(0, 0, board.position.z));
  const toBase = base.sub(board.getWorldPosition(vector())).normalize();
  return [normal.toArray(), toBase.toArray()];
})()"""


@pytest.mark.browser
def test_the_b_button_throws_and_the_board_above_the_launch_shows_the_counters(make_app) -> None:
    """An operator alone in the headset: the driving controller's B button (xr-standard index
    5) throws one ball per press, through the loop as the panel's Throw; the board above the
    launch point, turned to the robot, shows the counters the panel shows once the throw ends."""
    from vrcatch_web.app.browser import enter_emulated_xr

    app = make_app(input_spec="webxr", xr_port=0)
    with small_page() as page:
        enter_emulated_xr(page, app.xr.url)
        page.wait_for_function("vrcatch.applied !== null")
        assert page.evaluate("vrcatch.board.lines[0]") == "caught 0 · missed 0 · unreachable 0"
        normal, to_base = page.evaluate(BOARD_FACING)
        np.testing.assert_allclose(normal, to_base, atol=1e-6)
        for presses in (1, 2):
            page.evaluate("vrcatch.device.controllers.right.updateButtonValue('b-button', 1)")
            page.wait_for_function(f"vrcatch.asked.throw === {presses}")
            page.evaluate("vrcatch.device.controllers.right.updateButtonValue('b-button', 0)")
            wait_for(
                lambda n=presses: app.loop.counters["throws"] == n and not app.loop.busy,
                timeout=BROWSER_WAIT,
                what=f"throw {presses} to end",
            )
            page.wait_for_function(f"vrcatch.applied.counters.throws === {presses}")
            c = app.loop.counters
            lines = page.evaluate("vrcatch.board.lines")
            assert lines[0] == (
                f"caught {c['caught']} · missed {c['missed']} · unreachable {c['unreachable']}"
            )
            reachable = presses - c["unreachable"]
            assert lines[1].startswith(
                f"catch ratio {round(100 * c['caught'] / reachable)} % of {reachable} "
            )
        assert page.evaluate("vrcatch.asked") == {"place": 0, "throw": 2}
        assert page.evaluate("vrcatch.errors") == []


#: the emulated controllers name a Pico 4's profile, then the generic one its profile falls
#: back to, as a Pico's browser does
AS_A_PICO_4 = """async () => {
  const iwer = await import('iwer');
  Object.defineProperty(iwer.XRInputSource.prototype, 'profiles', { configurable: true,
    get() { return ['pico-4', 'generic-trigger-squeeze-thumbstick']; } });
}"""


@pytest.mark.browser
def test_another_makers_controller_is_drawn_by_the_generic_model(make_app) -> None:
    """A controller whose own profile is not vendored (a Pico 4's) but which names the generic
    trigger-squeeze-thumbstick profile is drawn by the generic model, at the grip pose the page
    sends, with no sphere."""
    app = make_app(input_spec="webxr", xr_port=0)
    drawn, requested, errors = right_controller_drawn(app, before_entering=AS_A_PICO_4)
    assert drawn["profiles"][0] == "pico-4"
    assert not drawn["marker"]
    np.testing.assert_allclose(drawn["at"], drawn["sent"], atol=1e-5)
    models = f"http://127.0.0.1:{app.xr.port}/xr/vendor/input-profiles/profiles/"
    assert models + "generic-trigger-squeeze-thumbstick/right.glb" in requested
    assert not any("meta-quest-touch-plus" in url for url in requested)
    assert errors == []


@pytest.mark.browser
def test_webxr_hand_left_moves_the_gripper_with_the_left_controller_and_is_recorded(
    make_app, tmp_path: Path
) -> None:
    """With ``--input webxr:hand=left`` the page is told to follow the left hand: the left
    controller moves the gripper and the right one does not, and the session records the
    input as its spec."""
    from vrcatch_web.app.browser import enter_emulated_xr

    app = make_app(input_spec="webxr:hand=left", xr_port=0, session="xr-left")
    with small_page() as page:
        enter_emulated_xr(page, app.xr.url)
        assert page.evaluate("vrcatch.config.follow") == "left"
        wait_for(
            lambda: app.device.status().extra["handedness"] == "left",
            timeout=BROWSER_WAIT,
            what="poses of the left controller",
        )

        def move(which: str, dx: float) -> None:
            page.evaluate(
                f"(dx) => {{ const c = vrcatch.device.controllers.{which}.position; "
                "c.set(c.x + dx, c.y, c.z); }",
                dx,
            )

        goal = app.loop.last_sample.position + np.array([0.05, 0.0, 0.0])
        move("left", 0.05)
        wait_for(
            lambda: np.allclose(app.loop.last_sample.position, goal, atol=1e-4),
            timeout=BROWSER_WAIT,
            what="the loop to follow the left controller",
        )
        seen = app.loop.last_sample.position.copy()
        poses = app.device.poses
        move("right", 0.05)
        wait_for(
            lambda: app.device.poses > poses + 20,
            timeout=BROWSER_WAIT,
            what="poses after the right controller moved",
        )
        np.testing.assert_allclose(app.loop.last_sample.position, seen, atol=1e-9)
        assert app.device.refusals == 0 and page.evaluate("vrcatch.errors") == []
    app.stop()
    session = sessions.load_session("xr-left", sessions_dir=tmp_path / "sessions")
    assert session.meta["input"] == "webxr:hand=left"


#: from then on the emulated session also lists a Vision Pro's look-and-pinch input for the right
#: hand: a 'transient-pointer' with a grip (at the right hand's pointer) and no gamepad, after
#: the tracked hands, as visionOS adds it while a pinch lasts
ADD_TRANSIENT_POINTER = """async () => {
  const iwer = await import('iwer');
  const own = Object.getOwnPropertyDescriptor(iwer.XRSession.prototype, 'inputSources');
  let pointer = null;
  Object.defineProperty(iwer.XRSession.prototype, 'inputSources', { configurable: true, get() {
    const sources = [...own.get.call(this)];
    const hand = sources.find((s) => s.hand && s.handedness === 'right');
    if (hand === undefined) return sources;
    pointer = pointer || new iwer.XRInputSource('right', 'transient-pointer', ['generic-button'],
      hand.targetRaySpace, undefined, hand.targetRaySpace);
    return [...sources, pointer];
  } });
}"""


@pytest.mark.browser
def test_a_look_and_pinch_input_does_not_take_the_gripper_from_the_tracked_hand(make_app) -> None:
    """On a Vision Pro a pinch adds a 'transient-pointer' input beside the tracked hand, with a
    grip at the pinch and no trigger.  The page keeps sending the hand: its wrist, closed by
    the pinch."""
    from vrcatch_web.app.browser import enter_emulated_xr

    app = make_app(input_spec="webxr", xr_port=0)
    with small_page() as page:
        enter_emulated_xr(page, app.xr.url, hands=True)
        page.evaluate(ADD_TRANSIENT_POINTER)
        page.evaluate("vrcatch.device.hands.right.updatePinchValue(1)")
        wait_for(
            lambda: app.loop.latest.grip_closed,
            timeout=BROWSER_WAIT,
            what="the pinch to close the grip",
        )
        poses = app.device.poses
        wait_for(
            lambda: app.device.poses > poses + 10,
            timeout=BROWSER_WAIT,
            what="more poses with the pointer listed",
        )
        assert app.device.status().extra["source"] == "hand"
        assert app.loop.latest.grip_closed
        sent = page.evaluate(
            "(() => { const e = vrcatch.inputModels.find((m) => m.source && m.source.hand"
            " && m.source.handedness === 'right'); const wrist = e.hand.motionController"
            ".bones[0]; return [vrcatch.lastSent, "
            "wrist.getWorldPosition(wrist.position.clone()).toArray(),"
            " vrcatch.scene.getObjectByName('input-marker').visible]; })()"
        )
        np.testing.assert_allclose(sent[0], sent[1], atol=1e-5)  # the wrist, not the pointer
        assert not sent[2]
        assert page.evaluate("vrcatch.errors") == []


@pytest.mark.browser
def test_an_emulated_headset_the_page_does_not_know_is_refused_saying_which_it_knows(
    make_app,
) -> None:
    app = make_app(input_spec="webxr", xr_port=0)
    with small_page() as page:
        page.goto(app.xr.url + ("&" if "?" in app.xr.url else "?") + "emulate=quest9")
        page.wait_for_function("window.vrcatch && vrcatch.connected && vrcatch.frame")
        status = page.locator("#status").inner_text()
        assert "emulate=quest9 is not a headset this page emulates (quest3, quest2, " in status
        assert page.evaluate("vrcatch.device") is None


def test_serve_refuses_tls_without_the_xr_page(capsys) -> None:
    from vrcatch_web import cli

    assert cli.main(["serve", "--tls"]) == 2
    assert "--tls and --xr-port go with --input webxr" in capsys.readouterr().err


def a_frame(**changes: Any) -> control.FrameState:
    """A loop frame with the hand in the workspace, the tcp on it turned a quarter about z."""
    fields: dict[str, Any] = {
        "t": 1.0,
        "q": np.zeros(6),
        "tcp": np.array([0.9, 0.1, 0.7]),
        "grip_closed": False,
        "hand": np.array([0.91, 0.1, 0.7]),
        "hand_reachable": True,
        "ball": None,
        "ball_caught": False,
        "throw_id": None,
        "counters": {},
        "tcp_rotation": np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]),
    }
    return control.FrameState(**{**fields, **changes})


def test_the_page_is_told_where_to_draw_the_desktop_views_hand_and_gets_its_meshes(
    make_app,
) -> None:
    """The frame says where the hand is drawn as the desktop view draws it (on the tcp, with
    its orientation, while in the workspace; where it is outside it, or with MuJoCo's arm
    trailing it; nothing without a hand), and the page gets the desktop view's own meshes."""
    import trimesh

    from vrcatch_web.app.scene import hand_meshes

    def drawn(frame: control.FrameState) -> dict[str, Any] | None:
        return json.loads(xr_server.frame_message(frame))["hand_model"]

    merged = drawn(a_frame())
    assert merged == {"p": [0.9, 0.1, 0.7], "R": a_frame().tcp_rotation.tolist(), "merged": True}
    outside = drawn(a_frame(hand_reachable=False, hand=np.array([2.5, 0.0, 0.7])))
    assert outside is not None and outside["p"] == [2.5, 0.0, 0.7] and not outside["merged"]
    trailing = drawn(a_frame(finger_gap=0.05))
    assert trailing is not None and trailing["p"] == [0.91, 0.1, 0.7] and trailing["merged"]
    assert drawn(a_frame(hand=None)) is None

    app = make_app(input_spec="webxr", xr_port=0)
    with connect(ws_url(app), origin=origin(app)) as ws:
        config = json.loads(ws.recv(timeout=BROWSER_WAIT))
    assert config["type"] == "config"
    base = f"http://127.0.0.1:{app.xr.port}/xr/"
    for name, mesh in zip(("open", "closed"), hand_meshes(), strict=True):
        with urllib.request.urlopen(base + config["hand"][name], timeout=BROWSER_WAIT) as reply:
            assert reply.status == 200 and reply.headers["Content-Type"] == "model/stl"
            served = trimesh.load(trimesh.util.wrap_as_stream(reply.read()), file_type="stl")
        np.testing.assert_allclose(served.bounds, mesh.bounds, atol=1e-6)
        assert served.area == pytest.approx(mesh.area, rel=1e-5)
    with pytest.raises(urllib.error.HTTPError) as missing:
        urllib.request.urlopen(base + "hand/other.stl", timeout=BROWSER_WAIT)
    assert missing.value.code == 404
    missing.value.close()


# ---------------------------------------------------------------------- the page, emulated
#: what the page draws for the hand: the desktop view's hand (robot frame, in the world group)
#: with the frame it was drawn from, and the operator's own right controller or hand (headset
#: frame): its model (three.js's; for a hand, its wrist bone) and the sphere marker
DRAWN_HAND = """() => {
  vrcatch.scene.updateMatrixWorld(true);
  const get = (name) => vrcatch.scene.getObjectByName(name);
  const model = get('hand-model');
  const own = vrcatch.inputModels.find((e) => e.source && e.source.handedness === 'right');
  const tracked = own.source.hand ? own.hand : own.controller;
  const wrist = own.source.hand && own.hand.motionController
    ? own.hand.motionController.bones[0] : null;
  return {
    visible: model.visible,
    matrix: model.matrixWorld.elements.slice(),
    open: get('hand-open').visible, closed: get('hand-closed').visible,
    color: get('hand-open').material.color.getHexString(),
    frame: vrcatch.applied && vrcatch.applied.hand_model,
    marker: get('input-marker').visible,
    own: { hand: Boolean(own.source.hand), parts: tracked.children.length,
      visible: tracked.parent.visible, at: tracked.matrixWorld.elements.slice(12, 15),
      wrist: wrist && wrist.getWorldPosition(wrist.position.clone()).toArray() },
    sent: vrcatch.lastSent,
  };
}"""


def check_the_drawn_hand(page: Any, app: Any, *, hands: bool, closed: bool) -> dict[str, Any]:
    """The page draws the desktop view's hand where its newest frame says, through the
    inverse workspace map (the operator sees it on the gripper), open or closed with the grip;
    and the operator's own controller or hand where it is: the input profile's model (the
    Quest 3's controller at the grip pose, the hand mesh's wrist at the wrist pose the page
    sends), with no sphere marker once the model is there."""
    page.wait_for_function(
        f"vrcatch.handLoaded && vrcatch.applied && vrcatch.applied.grip === {str(closed).lower()}"
        " && vrcatch.inputModels.some((e) => e.source && e.source.handedness === 'right'"
        " && (e.source.hand ? e.hand : e.controller).children.length > 0)"
    )
    two_more_frame_callbacks(page)
    drawn = page.evaluate(DRAWN_HAND)
    assert drawn["visible"] and drawn["frame"] is not None
    assert (drawn["open"], drawn["closed"]) == (not closed, closed)
    wmap = app.workspace_map
    matrix = np.asarray(drawn["matrix"]).reshape(4, 4).T  # three.js is column-major
    np.testing.assert_allclose(
        matrix[:3, 3], wmap.inverse_apply(np.asarray(drawn["frame"]["p"])), atol=1e-5
    )
    np.testing.assert_allclose(
        matrix[:3, :3], wmap.rotation.T @ np.asarray(drawn["frame"]["R"]) / wmap.scale, atol=1e-5
    )
    own = drawn["own"]
    assert own["hand"] == hands and own["parts"] > 0 and own["visible"]
    assert not drawn["marker"]
    # the controller model sits on the grip pose the page sent; the hand mesh's wrist bone on
    # the wrist pose (both this frame's: three.js places them from the same XR frame)
    np.testing.assert_allclose(own["wrist"] if hands else own["at"], drawn["sent"], atol=1e-5)
    return drawn


def look_at(page: Any, eye: np.ndarray, point: np.ndarray) -> None:
    """Put the emulated headset at ``eye`` facing ``point`` (headset frame, level: yaw, then
    pitch) and wait for two frames drawn so, for the screenshot."""
    page.evaluate("([x, y, z]) => vrcatch.device.position.set(x, y, z)", eye.tolist())
    dx, dy, dz = point - eye
    yaw, pitch = np.arctan2(-dx, -dz) / 2.0, np.arctan2(dy, np.hypot(dx, dz)) / 2.0
    # q_yaw(about y) * q_pitch(about x), as x, y, z, w
    q = [np.cos(yaw) * np.sin(pitch), np.sin(yaw) * np.cos(pitch),
         -np.sin(yaw) * np.sin(pitch), np.cos(yaw) * np.cos(pitch)]  # fmt: skip
    page.evaluate("([x, y, z, w]) => vrcatch.device.quaternion.set(x, y, z, w)", q)
    page.evaluate("() => new Promise((done) => requestAnimationFrame(() => "
                  "requestAnimationFrame(done)))")  # fmt: skip


def run_emulated_catch(make_app, tmp_path: Path, *, hands: bool) -> None:
    """The page on IWER's Quest 3: enter VR, move the gripper onto a throw's path with the
    controller (or the tracked hand), hold the trigger (or pinch) and throw."""
    from playwright.sync_api import sync_playwright

    from vrcatch_web.app.browser import CHROMIUM_PATH, enter_emulated_xr, launch_chromium

    assert CHROMIUM_PATH.is_file(), f"{CHROMIUM_PATH} is missing: run `make browser`"
    name = "xr-hands" if hands else "xr-controller"
    app = make_app(input_spec="webxr", xr_port=0, session=name, seed=3)
    v0, point = a_throw_and_its_catch_point(1)
    target = app.workspace_map.inverse_apply(point)  # where the grip must be in the headset
    tracked = "hands" if hands else "controllers"
    with sync_playwright() as p:
        browser = launch_chromium(p)
        try:
            page = browser.new_page(viewport={"width": 800, "height": 600})
            page.set_default_timeout(PAGE_TIMEOUT_MS)
            requested: list[str] = []
            page.on("request", lambda request: requested.append(request.url))
            enter_emulated_xr(page, app.xr.url, hands=hands)
            wait_for(
                lambda: app.device.status().extra["session"] == "immersive-vr",
                timeout=BROWSER_WAIT,
                what="the immersive session",
            )
            wait_for(
                lambda: app.device.status().extra["source"] == ("hand" if hands else "controller"),
                timeout=BROWSER_WAIT,
                what="poses from the emulated input",
            )

            def move_to(goal: np.ndarray) -> None:
                # the grip (or wrist) is offset from IWER's input position: measure it, correct
                now = np.asarray(
                    page.evaluate(
                        f"(v => [v.x, v.y, v.z])(vrcatch.device.{tracked}.right.position)"
                    )
                )
                seen = app.loop.last_sample.position
                aim = goal - (seen - now)
                page.evaluate(
                    f"([x, y, z]) => vrcatch.device.{tracked}.right.position.set(x, y, z)",
                    aim.tolist(),
                )
                wait_for(
                    lambda: np.allclose(app.loop.last_sample.position, goal, atol=2e-3),
                    timeout=BROWSER_WAIT,
                    what="the moved pose in the loop",
                )

            move_to(target)
            move_to(target)  # a second pass takes out what the first measured while moving
            mapped = app.workspace_map.apply(app.loop.last_sample.position)
            wait_for(
                lambda: np.linalg.norm(app.loop.latest.tcp - mapped) < 0.01,
                timeout=BROWSER_WAIT,
                what="the gripper at the hand",
            )
            drawn = check_the_drawn_hand(page, app, hands=hands, closed=False)
            assert drawn["frame"]["merged"]
            np.testing.assert_allclose(drawn["frame"]["p"], mapped, atol=0.01)  # on the hand
            if hands:
                page.evaluate("vrcatch.device.hands.right.updatePinchValue(1)")
            else:
                page.evaluate("vrcatch.device.controllers.right.updateButtonValue('trigger', 1)")
            wait_for(
                lambda: app.loop.latest.grip_closed,
                timeout=BROWSER_WAIT,
                what="the trigger/pinch to close the grip",
            )
            check_the_drawn_hand(page, app, hands=hands, closed=True)
            app.loop.submit(control.ThrowCommand(velocity=v0))
            wait_for(
                lambda: app.loop.counters["throws"] == 1 and not app.loop.busy,
                timeout=BROWSER_WAIT,
                what="the throw to end",
            )
            ARTIFACTS.mkdir(exist_ok=True)
            # seen from beside the hand and a little ahead: the hand on the gripper, the ball
            look_at(page, target + np.array([0.35, 0.12, -0.3]), target)
            page.screenshot(path=str(ARTIFACTS / f"webxr-{name}.png"))
            # out of the workspace the hand is drawn where it is, tinted, the arm holding
            page.evaluate(
                f"vrcatch.device.{tracked}.right.position.set(0, 1.2, 3.5)"  # behind the operator
            )
            wait_for(
                lambda: not app.loop.latest.hand_reachable,
                timeout=BROWSER_WAIT,
                what="the hand out of the workspace",
            )
            page.wait_for_function("vrcatch.applied.hand_model.merged === false")
            far = check_the_drawn_hand(page, app, hands=hands, closed=True)
            assert far["color"] != drawn["color"]
            np.testing.assert_allclose(
                far["frame"]["p"], app.workspace_map.apply(app.loop.last_sample.position), atol=0.01
            )
            # everything the page loaded, its models included, came from this server (blob:
            # URLs are the textures the glTF loader unpacks from a model, in the page)
            own = f"http://127.0.0.1:{app.xr.port}/"
            elsewhere = [u for u in requested if not u.removeprefix("blob:").startswith(own)]
            assert requested and not elsewhere, elsewhere
            model = "generic-hand/right.glb" if hands else "meta-quest-touch-plus/right.glb"
            assert own + "xr/vendor/input-profiles/profiles/" + model in requested
            # an input without a model (here: its model taken away) gets the sphere at its
            # grip or wrist, green while closed
            page.evaluate(
                "vrcatch.inputModels.forEach((e) => { e.controller.clear(); e.hand.clear(); })"
            )
            page.wait_for_function("vrcatch.scene.getObjectByName('input-marker').visible")
            marker = page.evaluate(
                "(() => { const m = vrcatch.scene.getObjectByName('input-marker'); "
                "return [m.position.toArray(), m.material.color.getHex(), vrcatch.lastSent]; })()"
            )
            np.testing.assert_allclose(marker[0], marker[2], atol=1e-5)
            assert marker[1] == 0x40D060
        finally:
            browser.close()
    app.stop()
    session = sessions.load_session(name, sessions_dir=tmp_path / "sessions")
    (record,) = session.throws
    assert record.outcome == "caught", record.outcome
    assert record.input == "webxr" and session.meta["input"] == "webxr"
    # every tick of the throw was the right controller's, or the right hand's: the comparison
    # of interfaces tells the two apart
    kind = "hand" if hands else "controller"
    assert record.extra["input_sources"] == {f"{kind}/right": record.series["t"].size}
    assert interfaces.source_of(record) == f"webxr {kind}/right"
    assert session.meta["calibration"] == app.workspace_map.to_dict()


@pytest.mark.browser
@pytest.mark.slow
def test_an_emulated_controller_moves_the_gripper_and_its_trigger_catches(make_app, tmp_path):
    run_emulated_catch(make_app, tmp_path, hands=False)


@pytest.mark.browser
@pytest.mark.slow
def test_an_emulated_tracked_hand_moves_the_gripper_and_a_pinch_catches(make_app, tmp_path):
    run_emulated_catch(make_app, tmp_path, hands=True)


def test_only_a_throw_or_a_placement_is_handled_off_the_servers_loop() -> None:
    """A duplicate key put the word in an ack, whose handling (frames, the owed config) must
    stay on the server's loop: the parser takes the last ``type``, and so does this test."""
    assert xr_server._may_ask_the_loop('{"type": "throw"}')
    assert xr_server._may_ask_the_loop(b'{"type": "place"}')
    for other in ('{"type": "throw", "type": "ack", "id": 3}', '{"type": "ack", "id": 3}',
                  '{"type": "pose", "note": "throw"}', '"throw"', '{"type": "throw"'):  # fmt: skip
        assert not xr_server._may_ask_the_loop(other), other
    assert parse_client_message('{"type": "throw", "type": "ack", "id": 3}').kind == "ack"
