"""Fixtures the test files share: the app on a free port with its folders under ``tmp_path``,
and a PATRIOT emulator on a pty.

Waiting on an outcome and the headless Chromium page are in :mod:`helpers` (plain functions a
test calls, not fixtures).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from helpers import APP_SEED


@pytest.fixture
def make_app(tmp_path: Path) -> Iterator[Callable[..., Any]]:
    """``make_app(start=True, **options)``: a :class:`~vrcatch_web.app.server.CatchApp` on a free
    loopback port, its sessions, models and results under ``tmp_path`` unless ``options`` say
    otherwise; started unless ``start=False``.  Every app made is stopped at the end."""
    from vrcatch_web.app.browser import free_port
    from vrcatch_web.app.server import CatchApp

    made: list[CatchApp] = []

    def make(*, start: bool = True, **options: Any) -> CatchApp:
        settings: dict[str, Any] = {
            "port": free_port(),
            "sessions_dir": tmp_path / "sessions",
            "models_dir": tmp_path / "models",
            "results_dir": tmp_path / "results",
        }
        settings.update(options)
        catch_app = CatchApp(**settings)
        made.append(catch_app)
        if start:
            catch_app.start()
        return catch_app

    yield make
    for catch_app in reversed(made):
        catch_app.stop()  # a no-op for an app the test stopped itself


@pytest.fixture
def app(make_app: Callable[..., Any]) -> Any:
    """The app started with the mouse, recording into session ``browser-test``, its throws
    seeded with :data:`helpers.APP_SEED` (a test knows the first throw in advance)."""
    return make_app(session="browser-test", seed=APP_SEED)


@pytest.fixture
def emulator() -> Iterator[Any]:
    """A running PATRIOT emulator on a pty (fast warm reset, 120 Hz)."""
    from vrcatch_web.inputs.emulator import PatriotEmulator

    emu = PatriotEmulator(reset_delay=0.1, rate=120.0)
    emu.start()
    yield emu
    emu.stop()
