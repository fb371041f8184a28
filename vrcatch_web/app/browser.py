"""Headless Chromium and free ports: what screenshots, the benchmarks and the browser tests share
(and entering the WebXR page on an emulated headset).

Chromium comes from Debian (``apt-get install chromium``, ``make browser``); Playwright's own
browser download does not work on this project's machines, so Playwright is pointed at the
system binary.  The flags keep Chromium off the network (the machines have none) and out of
first-run work.
"""

from __future__ import annotations

import socket
from collections.abc import Sequence
from pathlib import Path
from typing import Any

CHROMIUM_PATH = Path("/usr/bin/chromium")
CHROMIUM_ARGS: tuple[str, ...] = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
)


def free_port(host: str = "127.0.0.1") -> int:
    """A TCP port on ``host`` that nothing listens on right now."""
    with socket.socket() as sock:
        sock.bind((host, 0))
        return int(sock.getsockname()[1])


def launch_chromium(
    playwright: Any, executable: Path = CHROMIUM_PATH, args: Sequence[str] = CHROMIUM_ARGS
) -> Any:
    """Start the system's headless Chromium through a Playwright instance, with ``args``
    (:data:`CHROMIUM_ARGS` unless told otherwise).

    Raises ``FileNotFoundError`` saying how to install it when the binary is missing.
    """
    if not executable.is_file():
        raise FileNotFoundError(
            f"{executable} is missing: install Debian's chromium (`make browser`, or "
            "`apt-get install chromium`)"
        )
    return playwright.chromium.launch(executable_path=str(executable), args=list(args))


def enter_emulated_xr(
    page: Any,
    xr_url: str,
    *,
    hands: bool = False,
    headset: str = "quest3",
    before_entering: str | None = None,
) -> None:
    """Open the WebXR page ``xr_url`` in ``page`` on an IWER-emulated ``headset`` (``quest3``,
    ``quest2`` or ``quest-pro``; its controllers, or its tracked hands), wait for the robot and
    a first frame, evaluate ``before_entering`` (JavaScript, if given) in the page, press
    *Enter VR* and wait for the first poses sent: what the WebXR tests and the latency
    benchmark share."""
    emulate = f"{headset}-hands" if hands else headset
    page.goto(f"{xr_url}{'&' if '?' in xr_url else '?'}emulate={emulate}")
    page.wait_for_function("window.vrcatch && vrcatch.robotLoaded && vrcatch.frame")
    if before_entering is not None:
        page.evaluate(before_entering)
    page.get_by_role("button", name="Enter VR").click()
    page.wait_for_function("vrcatch.session !== '' && vrcatch.posesSent > 2")
