"""What the tests share: waiting on an outcome.

A test that drives live threads or processes (the control loop, the PATRIOT reader, the viser
server, a browser) waits on what the system *did* (a counter, a record on disk, a frame that
follows a given sample), never on a transient state or a stretch of wall time: on a loaded
machine a state can come and go between two polls, and a ``time.sleep`` can end early or late.
The timeouts are only there to end a test that will never pass, so they are generous.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from vrcatch_web import control

#: seconds an outcome may take on a busy machine before a test gives up on it
WAIT = 60.0
#: seconds a software-rendering Chromium on a loaded machine may take for one action (it once
#: took 49 s to answer a bounding-box query and more than 30 s for a screenshot)
BROWSER_WAIT = 240.0


def wait_for(condition: Callable[[], bool], timeout: float = WAIT, what: str = "it") -> None:
    """Poll ``condition`` until it holds; ``AssertionError`` naming ``what`` after ``timeout`` s."""
    if not control.wait_until(condition, timeout):
        raise AssertionError(f"timed out after {timeout:g} s waiting for {what}")


def make_app(tmp_path: Path, **kwargs: Any) -> Any:
    """A :class:`~vrcatch_web.app.server.CatchApp` on a free port with its folders under
    ``tmp_path`` (not started); ``kwargs`` go to it."""
    from vrcatch_web.app.browser import free_port
    from vrcatch_web.app.server import CatchApp

    return CatchApp(
        port=free_port(),
        sessions_dir=tmp_path / "sessions",
        models_dir=tmp_path / "models",
        results_dir=tmp_path / "results",
        **kwargs,
    )
