"""The app driven by a PATRIOT: the emulator on a real pty, the serial driver, the whole loop."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from vrcatch_web import control, sessions
from vrcatch_web.app.browser import free_port
from vrcatch_web.app.server import CatchApp
from vrcatch_web.inputs.emulator import PatriotEmulator


def _wait(condition, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return
        time.sleep(0.02)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


def test_the_glove_drives_the_arm_and_its_button_the_grip(tmp_path: Path) -> None:
    emulator = PatriotEmulator(rate=60.0)
    path = emulator.start()
    try:
        app = CatchApp(
            port=free_port(),
            input_spec=f"patriot:{path}",
            session="glove",
            sessions_dir=tmp_path / "sessions",
            models_dir=tmp_path / "models",
            results_dir=tmp_path / "results",
            seed=2,
        )
        app.start()
        try:
            _wait(lambda: app.loop.latest.hand is not None, 10, "the first tracker sample")
            # (measured over recent samples: the start-up, when the loop process imports
            # torch on the other core, can slow the first ones down)
            _wait(lambda: 40 < app.loop.device_status().rate_hz < 80, 10, "about 60 Hz")
            assert app.loop.device_status().connected
            raw = app.loop.last_sample
            assert raw.frame == "tracker"
            # the tracker frame goes through the workspace map into the robot frame
            frame = app.loop.latest
            hand_now = app.workspace_map.apply(app.loop.last_sample.position)
            assert np.linalg.norm(frame.hand - hand_now) < 0.05  # within a sample's motion
            assert frame.hand_reachable
            np.testing.assert_allclose(frame.tcp, frame.hand, atol=0.05)

            emulator.press()
            _wait(lambda: app.loop.latest.grip_closed, 5, "the glove button to close the grip")
            emulator.release()
            _wait(lambda: not app.loop.latest.grip_closed, 5, "the grip to open")

            app.loop.submit(control.ThrowCommand())
            assert app.loop.wait_idle(20)
        finally:
            app.stop()
    finally:
        emulator.stop()
    session = sessions.load_session("glove", sessions_dir=tmp_path / "sessions")
    assert session.meta["input"] == f"patriot:{path}"
    assert session.meta["calibration"] is not None
    (record,) = session.throws
    hands = record.series["hand"]
    assert np.all(np.isfinite(hands)) and np.ptp(hands[:, 0]) > 0  # the hand moved
