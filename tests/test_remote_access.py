"""What a remote browser can do (issue 13): the panel's Source opens only what the operator
offered, and a token keeps clients without it from the scene and the panel.  A real viser
server, a real PATRIOT emulator on a pty, real websocket clients."""

from __future__ import annotations

import base64
import os
import socket
import struct
from pathlib import Path

import msgspec.msgpack as msgpack
import pytest
import viser
from test_gui_guard import send
from viser import _messages
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

from vrcatch_web.app.server import HOST_REFUSED, PANEL_SAFE_INPUTS, TOKEN_REFUSED, token_of
from vrcatch_web.inputs.emulator import PatriotEmulator


def test_the_panel_offers_only_the_command_lines_input_safe_ones_and_local_ports(
    make_app, tmp_path: Path, emulator: PatriotEmulator
) -> None:
    from serial.tools import list_ports

    started = f"patriot:{emulator.path},reset=0"
    app = make_app(input_spec=started, start=False)
    try:
        offered = app.panel_inputs()
        ports = [f"patriot:{p.device}" for p in list_ports.comports()]
        assert offered == (started, *PANEL_SAFE_INPUTS, *ports)
        assert tuple(app.panel.input_choice.options) == offered
        assert app.panel.switch_input("mouse") and app.device.spec == "mouse"
        assert app.panel.switch_input(started) and app.device.spec == started  # back to it
    finally:
        app.stop()


def test_the_panel_refuses_a_url_or_a_device_it_did_not_offer_and_opens_nothing(
    make_app,
    tmp_path: Path,
) -> None:
    with socket.socket() as listener:
        listener.bind(("127.0.0.1", 0))
        listener.listen()
        listener.setblocking(False)
        port = listener.getsockname()[1]
        app = make_app(start=False)
        try:
            for spec in (
                f"patriot:socket://127.0.0.1:{port}",
                f"patriot:rfc2217://127.0.0.1:{port}",
                "patriot:/dev/ptmx",
                "replay:anything",
            ):
                assert not app.panel.switch_input(spec)  # what a client may send as the value
                assert app.device.spec == "mouse"
                assert "not an input the panel offers" in app.panel.input_status.content
                assert "serve --input" in app.panel.input_status.content
            # no connection was opened: the listener's queue is empty
            with pytest.raises(BlockingIOError):
                listener.accept()
        finally:
            app.stop()


def test_the_token_is_read_from_the_websocket_request() -> None:
    assert token_of("/?token=abc") == "abc"
    assert token_of("/?a=1&token=x%2By") == "x+y"
    assert token_of("/") is None


def viser_messages(uri: str, refused: int = TOKEN_REFUSED, **kwargs) -> int:
    """Connect as viser's client does; the number of messages the server sends in the first
    one (0 when it closes the connection with ``refused``)."""
    subprotocols = [f"viser-v{viser.__version__}"]
    with connect(uri, subprotocols=subprotocols, open_timeout=60, **kwargs) as ws:
        try:
            ws.recv(timeout=60)
        except ConnectionClosed as exc:
            assert exc.rcvd is not None and exc.rcvd.code == refused
            return 0
        return 1


def test_a_page_that_reaches_the_panel_by_another_name_gets_nothing(make_app) -> None:
    """DNS rebinding: a site whose name resolves to 127.0.0.1 reached the panel through its
    visitor's browser (throws, training, sessions), with its own name as the Host."""
    app = make_app(start=False)
    try:
        port = app.server.get_port()
        rebound = socket.create_connection(("127.0.0.1", port), timeout=60)
        assert viser_messages(f"ws://evil.example:{port}/", HOST_REFUSED, sock=rebound) == 0
        assert app.host_refusals == 1
        for name in ("127.0.0.1", "localhost"):
            assert viser_messages(f"ws://{name}:{port}/") == 1, name
        assert app.host_refusals == 1
    finally:
        app.stop()


def test_a_client_without_the_token_gets_nothing_and_one_with_it_gets_the_app(
    make_app,
    tmp_path: Path,
) -> None:
    app = make_app(token="s3cret-token", start=False)
    try:
        port = app.server.get_port()
        assert app.url == (
            f"http://127.0.0.1:{port}/?websocket=ws://127.0.0.1:{port}/?token=s3cret-token"
        )
        for path in ("/", "/?token=wrong", "/?token="):
            assert viser_messages(f"ws://127.0.0.1:{port}{path}") == 0, path
        assert app.token_refusals == 3
        assert viser_messages(f"ws://127.0.0.1:{port}/?token=s3cret-token") == 1
        assert app.token_refusals == 3
    finally:
        app.stop()


@pytest.mark.parametrize("token", ["has space", "a+b", "a%41", "x&y=1", "", "t" * 201])
def test_a_bad_token_is_refused(make_app, token: str) -> None:
    """A token the printed URL could not carry back unchanged (a +, % or & is decoded once more
    than it is encoded: the user was locked out with the URL they were given) is refused."""
    with pytest.raises(ValueError, match="token must be 1-200 letters, digits and"):
        make_app(token=token, start=False)


def _frame(payload: bytes) -> bytes:
    """A masked binary websocket frame, as a client sends it."""
    mask = os.urandom(4)
    n = len(payload)
    head = bytes([0x82, 0x80 | n]) if n < 126 else bytes([0x82, 0x80 | 126]) + struct.pack("!H", n)
    return head + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(payload))


def _sent_with_the_upgrade(port: int, host: str, path: str, payloads: list[bytes]) -> bytes:
    """A client that writes its upgrade request and its first messages at once, as a page
    may send in its socket's onopen; everything the server answers, up to its close."""
    key = base64.b64encode(os.urandom(16)).decode()
    request = (
        f"GET {path} HTTP/1.1\r\nHost: {host}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
        f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n"
        f"Sec-WebSocket-Protocol: viser-v{viser.__version__}\r\nOrigin: http://{host}\r\n\r\n"
    ).encode()
    with socket.create_connection(("127.0.0.1", port), timeout=60) as sock:
        sock.sendall(request + b"".join(_frame(p) for p in payloads))
        answer = b""
        while chunk := sock.recv(65536):  # to the server's close: its reader has run
            answer += chunk
    return answer


@pytest.mark.parametrize("refused", ["token", "host"])
def test_a_refused_connections_first_messages_reach_nothing(make_app, refused: str) -> None:
    """A connection refused for its token or its Host was closed in viser's connect callback,
    but viser still handed on the frames that came with it: a forged panel update changed the
    panel, and a share-tunnel request (hidden button or not) would open a public tunnel."""
    app = make_app(token="s3cret-token" if refused == "token" else None, start=False)
    try:
        port = app.server.get_port()
        field, barrier = app.panel.auto_n, app.panel.experiments_panel.n_throws
        before = field.value
        forged = {"type": "GuiUpdateMessage", "uuid": field._impl.uuid, "updates": {"value": 7}}
        share = {"type": "ShareUrlRequest"}
        name = "127.0.0.1" if refused == "token" else "evil.example"
        payloads = [msgpack.encode(forged), msgpack.encode(share)]
        answer = _sent_with_the_upgrade(port, f"{name}:{port}", "/", payloads)
        code = TOKEN_REFUSED if refused == "token" else HOST_REFUSED
        assert b" 101 " in answer.split(b"\r\n", 1)[0] and struct.pack("!H", code) in answer
        assert (app.token_refusals, app.host_refusals) == ((1, 0) if refused == "token" else (0, 1))
        # a change of another field after it (the event loop runs them in order) goes through;
        # the forged one did not
        send(app, barrier, {"value": 123})
        assert barrier.value == 123 and field.value == before != 7
        assert app.server._share_tunnel is None
    finally:
        app.stop()


def test_no_client_can_ask_for_a_share_tunnel(make_app) -> None:
    """Hiding viser's share button left its handler: any panel client could open a public
    tunnel to the app through viser's relay.  The handlers are gone; the request is dropped."""
    app = make_app(start=False)
    try:
        handlers = app.server._websock_server._incoming_handlers
        assert _messages.ShareUrlRequest not in handlers
        assert _messages.ShareUrlDisconnect not in handlers
        port = app.server.get_port()
        share = msgpack.encode({"type": "ShareUrlRequest"})
        subprotocols = [f"viser-v{viser.__version__}"]
        with connect(f"ws://127.0.0.1:{port}/", subprotocols=subprotocols, open_timeout=60) as ws:
            ws.send(share)
            ws.recv(timeout=60)  # the app's first message: the connection is served
        barrier = app.panel.experiments_panel.n_throws
        send(app, barrier, {"value": 123})  # after the request, in the event loop's order
        assert barrier.value == 123 and app.server._share_tunnel is None
    finally:
        app.stop()
