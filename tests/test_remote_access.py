"""What a remote browser can do (issue 13): the panel's Source opens only what the operator
offered, and a token keeps clients without it from the scene and the panel.  A real viser
server, a real PATRIOT emulator on a pty, real websocket clients."""

from __future__ import annotations

import socket
from pathlib import Path

import pytest
import viser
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
