"""The app driven by a PATRIOT: the emulator on a real pty, the serial driver, the whole loop."""

from __future__ import annotations

import threading
from pathlib import Path

import numpy as np
from helpers import wait_for

from vrcatch_web import control, sessions
from vrcatch_web.inputs.emulator import PatriotEmulator, default_hand_motion


class HoldableHand:
    """The emulator's default hand motion, which the test can hold still and let go again
    (so that it can wait for the frame that follows one given sample)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._held: np.ndarray | None = None
        self._last = default_hand_motion(0.0)

    def __call__(self, t: float) -> np.ndarray:
        with self._lock:
            if self._held is None:
                self._last = default_hand_motion(t)
            return self._last if self._held is None else self._held

    def hold(self) -> np.ndarray:
        """Stop where the hand is now; returns that position (tracker frame, metres)."""
        with self._lock:
            self._held = self._last.copy()
            return self._held

    def let_go(self) -> None:
        with self._lock:
            self._held = None


def test_the_glove_drives_the_arm_and_its_button_the_grip(make_app, tmp_path: Path) -> None:
    hand = HoldableHand()
    emulator = PatriotEmulator(rate=60.0, trajectory=hand)
    path = emulator.start()
    try:
        app = make_app(
            input_spec=f"patriot:{path}",
            session="glove",
            seed=2,
        )
        wait_for(lambda: app.loop.latest.hand is not None, what="the first tracker sample")
        # (measured over recent samples: the start-up, when the loop process imports
        # torch on the other core, can slow the first ones down)
        wait_for(lambda: 40 < app.loop.device_status().rate_hz < 80, what="about 60 Hz")
        assert app.loop.device_status().connected
        raw = app.loop.last_sample
        assert raw.frame == "tracker"
        # the tracker frame goes through the workspace map into the robot frame: held
        # still, the hand's sample reaches the app, and the loop's frame that follows it
        # has the hand exactly where the map puts that sample
        held = hand.hold()
        wait_for(
            lambda: np.allclose(app.loop.last_sample.position, held, atol=1e-5),
            what="the held hand's sample in the app",
        )
        hand_now = app.workspace_map.apply(app.loop.last_sample.position)
        wait_for(
            lambda: np.allclose(app.loop.latest.hand, hand_now, rtol=0, atol=1e-9),
            what="the loop's frame that follows the held sample",
        )
        frame = app.loop.latest
        assert frame.hand_reachable
        np.testing.assert_allclose(frame.tcp, frame.hand, atol=0.05)
        hand.let_go()

        emulator.press()
        wait_for(lambda: app.loop.latest.grip_closed, what="the glove button to close the grip")
        emulator.release()
        wait_for(lambda: not app.loop.latest.grip_closed, what="the grip to open")

        app.loop.submit(control.ThrowCommand())
        wait_for(lambda: app.loop.counters["throws"] == 1, what="the throw to be counted")
        app.stop()
    finally:
        emulator.stop()
    session = sessions.load_session("glove", sessions_dir=tmp_path / "sessions")
    assert session.meta["input"] == f"patriot:{path}"
    assert session.meta["calibration"] is not None
    (record,) = session.throws
    hands = record.series["hand"]
    assert np.all(np.isfinite(hands)) and np.ptp(hands[:, 0]) > 0  # the hand moved
