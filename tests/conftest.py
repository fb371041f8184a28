"""Fixtures the test files share."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from vrcatch_web.inputs.emulator import PatriotEmulator


@pytest.fixture
def emulator() -> Iterator[PatriotEmulator]:
    """A running PATRIOT emulator on a pty (fast warm reset, 120 Hz)."""
    emu = PatriotEmulator(reset_delay=0.1, rate=120.0)
    emu.start()
    yield emu
    emu.stop()
