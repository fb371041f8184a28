"""What the tests share: waiting on an outcome, a headless Chromium page on the app, and a
small simulated session with a model trained on it.

A test that drives live threads or processes (the control loop, the PATRIOT reader, the viser
server, a browser) waits on what the system *did* (a counter, a record on disk, a frame that
follows a given sample), never on a transient state or a stretch of wall time: on a loaded
machine a state can come and go between two polls, and a ``time.sleep`` can end early or late.
The timeouts are only there to end a test that will never pass, so they are generous.
"""

from __future__ import annotations

import contextlib
import signal
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from vrcatch_web import control

#: seconds an outcome may take on a busy machine before a test gives up on it: a backstop for
#: an outcome that never comes, not a margin a test is timed against (load reached 18 here)
WAIT = 180.0
#: seconds a software-rendering Chromium on a loaded machine may take for one action (it once
#: took 49 s to answer a bounding-box query and more than 30 s for a screenshot)
BROWSER_WAIT = 240.0


def wait_for(condition: Callable[[], bool], timeout: float = WAIT, what: str = "it") -> None:
    """Poll ``condition`` until it holds; ``AssertionError`` naming ``what`` after ``timeout`` s."""
    if not control.wait_until(condition, timeout):
        raise AssertionError(f"timed out after {timeout:g} s waiting for {what}")


def wait_for_image(page: Any, width: int, timeout: float, what: str) -> None:
    """Wait until the page shows an image ``width`` pixels wide (within 2): a panel plot drawn
    at its size, not the 8 x 8 placeholder the tab starts with."""
    wait_for(
        lambda: any(
            abs(w - width) <= 2
            for w in page.evaluate("() => Array.from(document.images, i => i.naturalWidth)")
        ),
        timeout,
        f"{what} ({width} px wide) drawn in the page",
    )


def terminal_sigint() -> None:
    """``preexec_fn`` of a child that a test stops with Ctrl-C: SIGINT's default action, as a
    terminal's foreground job has it.  A run started in the background of a script without job
    control (``nohup make test &``) inherits SIGINT ignored, and Python then installs no
    KeyboardInterrupt: the child would not notice a Ctrl-C at all."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


#: where browser tests keep their screenshots (git-ignored; CI lists it in its log)
ARTIFACTS = Path(__file__).resolve().parent.parent / "test-artifacts"
VIEWPORT = {"width": 1280, "height": 800}
#: a page action's time limit: software WebGL on a busy machine
PAGE_TIMEOUT_MS = 180_000
#: seed of the ``app`` fixture's throws (conftest.py)
APP_SEED = 7


@contextlib.contextmanager
def open_page(catch_app: Any, timeout_ms: int = PAGE_TIMEOUT_MS) -> Iterator[Any]:
    """A headless Chromium page on ``catch_app``, loaded (its Throw button is there).  A missing
    Chromium is a failure, not a skip."""
    from playwright.sync_api import sync_playwright

    from vrcatch_web.app.browser import CHROMIUM_PATH, launch_chromium

    assert CHROMIUM_PATH.is_file(), (
        f"{CHROMIUM_PATH} is missing: run `make browser` (apt install chromium)"
    )
    ARTIFACTS.mkdir(exist_ok=True)
    with sync_playwright() as p:
        browser = launch_chromium(p)
        try:
            page = browser.new_page(viewport=VIEWPORT)
            page.set_default_timeout(timeout_ms)
            page.goto(catch_app.url)
            page.get_by_role("button", name="Throw", exact=True).wait_for(
                timeout=BROWSER_WAIT * 1000
            )
            yield page
        finally:
            browser.close()


@contextlib.contextmanager
def train_tab_on_a_server(
    sessions_dir: Path,
    models_dir: Path,
    on_model_loaded: Callable[[Any], None] = lambda _model: None,
) -> Iterator[tuple[Any, Any]]:
    """The Train tab built on a real viser server (loopback, a free port), stopped afterwards:
    ``(server, panel)``."""
    import viser

    from vrcatch_web.app.train_tab import build_train_tab

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        tab = server.gui.add_tab_group().add_tab("Train")
        yield (
            server,
            build_train_tab(
                server,
                tab,
                sessions_dir=sessions_dir,
                models_dir=models_dir,
                on_model_loaded=on_model_loaded,
            ),
        )
    finally:
        server.stop()


def demonstrate_and_train(
    sessions_dir: Path, session: str, *, grasps: int, seed: int, tests: int, iters: int
) -> tuple[Any, Any]:
    """A small simulated session ``session`` in ``sessions_dir`` (``grasps`` catches, batched
    demonstrations) and a fast-mode model on it (learn 20, ``tests`` test sets of 15, ``iters``
    iterations): ``(dataset, model)``."""
    from vrcatch_web import experiments, learning, world

    experiments.fast_demonstrations(grasps, seed=seed, session=session, sessions_dir=sessions_dir)
    dataset = learning.Dataset.from_sessions([session], sessions_dir=sessions_dir)
    split = dataset.split(20, n_test_sets=tests, test_size=15, seed=0)
    model = learning.train(
        dataset,
        split,
        learning.domains_for(dataset, world.DEFAULT_SCENARIO),
        learning.TrainSettings(mode="fast", max_iterations=iters),
    )
    return dataset, model
