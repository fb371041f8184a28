"""The app in a real headless Chromium: load the scene, grip, drag the hand, catch with the mouse.

Needs ``/usr/bin/chromium`` (``make browser`` installs it); without it the test fails.  The
screenshots are kept in ``test-artifacts/`` (git-ignored).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest
import viser.transforms as vtf
from helpers import APP_SEED, ARTIFACTS, BROWSER_WAIT, VIEWPORT, open_page, wait_for

from vrcatch_web import kinematics, sessions, world
from vrcatch_web.app.server import CatchApp

pytestmark = [pytest.mark.browser, pytest.mark.timeout(1200)]

#: a press that moves no farther than this (pixels, per axis) is a click for viser, not a drag
DRAG_THRESHOLD_PX = 4
#: seed of the app's throws (the ``app`` fixture's): the test knows the first throw in advance
SEED = APP_SEED


def project(client, point: np.ndarray, width: int, height: int) -> tuple[float, float]:
    """Pixel of a world point in the client's view (viser cameras follow OpenCV: z forward,
    y down; ``fov`` is vertical)."""
    cam = client.camera
    rot = vtf.SO3(np.asarray(cam.wxyz)).as_matrix()
    local = rot.T @ (np.asarray(point) - np.asarray(cam.position))
    f = (height / 2.0) / np.tan(cam.fov / 2.0)
    return width / 2.0 + f * local[0] / local[2], height / 2.0 + f * local[1] / local[2]


def first_catch_point(seed: int, scenario) -> np.ndarray:
    """A reachable point on the path of the first throw an app seeded with ``seed`` makes."""
    throws = world.sample_throws(np.random.default_rng(seed), 1, scenario)
    p0, v0 = throws.start[0], throws.velocity[0]
    t_in = float(world.first_reachable_time(p0, v0, scenario))
    ts = t_in + np.arange(0.0, 0.5, 0.01)
    n = ts.size
    pts = world.ballistic_position(np.tile(p0, (n, 1)), np.tile(v0, (n, 1)), ts, scenario.gravity)
    ok = kinematics.reachable(pts) & (pts[:, 2] > 0.3)
    return pts[np.flatnonzero(ok)[min(4, int(ok.sum()) - 1)]]


def drag(page, app: CatchApp, client, delta: np.ndarray, *, shift: bool) -> None:
    """Drag the hand's knob by ``delta`` (world metres, as seen on screen), Shift held or not;
    returns once the server has handled the drag's end (the hand is where the drag left it)."""
    hand = app.device.read().position
    ended = app.device.drags_ended
    a = np.array(project(client, hand, VIEWPORT["width"], VIEWPORT["height"]))
    b = np.array(project(client, hand + delta, VIEWPORT["width"], VIEWPORT["height"]))
    if np.max(np.abs(b - a)) <= DRAG_THRESHOLD_PX:
        return  # the browser would take it for a click: no drag, nothing to wait for
    if shift:
        page.keyboard.down("Shift")
    page.mouse.move(*a)
    page.mouse.down()
    for i in range(1, 9):
        page.mouse.move(*(a + (b - a) * i / 8))
        time.sleep(0.03)  # a hand's pace, so that the drag has intermediate updates
    page.mouse.up()
    if shift:
        page.keyboard.up("Shift")
    wait_for(
        lambda: app.device.drags_ended > ended,
        BROWSER_WAIT,
        what="the server to handle the drag's end",
    )


def rendered(page) -> None:
    """Return once the page has drawn two animation frames (the scene it had received is
    on screen, so a pointer on the knob hits it)."""
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")


def test_throw_from_the_panel_runs_and_is_recorded(app: CatchApp, tmp_path: Path) -> None:
    # playwright's actions wait for the page to be ready; a loaded machine renders slowly (a
    # click once took 12.5 s), so they get as long as the outcomes do
    with open_page(app, BROWSER_WAIT * 1000) as page:
        page.wait_for_selector("canvas")
        throw = page.get_by_role("button", name="Throw", exact=True)
        wait_for(
            lambda: len(app.server.get_clients()) == 1,
            BROWSER_WAIT,
            what="the client to connect",
        )
        client = next(iter(app.server.get_clients().values()))
        wait_for(lambda: client.camera.fov > 0, BROWSER_WAIT, what="the client's camera")
        rendered(page)

        # grip: the panel's hold button closes the hand while pressed
        assert not app.loop.latest.grip_closed
        hold = page.get_by_role("button", name="Hold to grip")
        box = hold.bounding_box()
        page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
        page.mouse.down()
        wait_for(lambda: app.loop.latest.grip_closed, BROWSER_WAIT, what="the grip to close")
        page.mouse.up()
        wait_for(lambda: not app.loop.latest.grip_closed, BROWSER_WAIT, what="the grip to open")

        # the G key toggles the grip
        page.mouse.click(VIEWPORT["width"] * 0.3, VIEWPORT["height"] * 0.8)  # focus the view
        page.keyboard.press("g")
        wait_for(lambda: app.loop.latest.grip_closed, BROWSER_WAIT, what="G to close the grip")
        page.keyboard.press("g")
        wait_for(lambda: not app.loop.latest.grip_closed, BROWSER_WAIT, what="G to open the grip")

        # put the hand on the path of the first throw (known: the app's throws are seeded)
        # by dragging its knob: Shift+drag in the horizontal plane, then a plain drag in the
        # view plane for the height, correcting from what the server saw, like a user would
        target = first_catch_point(SEED, app.scenario)
        start_tcp = app.loop.latest.tcp.copy()
        for _ in range(5):
            error = target - app.device.read().position
            if np.linalg.norm(error) < 0.015:
                break
            drag(page, app, client, np.array([error[0], error[1], 0.0]), shift=True)
            error = target - app.device.read().position
            drag(page, app, client, np.array([0.0, 0.0, error[2]]), shift=False)
        hand = app.device.read().position
        assert np.linalg.norm(target - hand) < 0.03
        # the frame that follows the hand's last sample: the arm on it, inside the workspace
        wait_for(
            lambda: np.allclose(app.loop.latest.hand, hand, atol=1e-9),
            BROWSER_WAIT,
            what="the loop to read the hand where the drags left it",
        )
        frame = app.loop.latest
        assert frame.hand_reachable
        assert np.linalg.norm(frame.tcp - start_tcp) > 0.05  # the arm followed
        np.testing.assert_allclose(frame.tcp, hand, atol=1e-6)

        page.keyboard.press("g")  # close the hand and wait for the ball
        wait_for(lambda: app.loop.latest.grip_closed, BROWSER_WAIT, what="G to close the grip")
        throw.click()
        # (the flight, whatever of it a loaded machine lets the page draw before it ends)
        page.screenshot(path=str(ARTIFACTS / "browser-throw.png"))
        # the outcome, not the flight: the throw counted and its record on disk
        wait_for(
            lambda: app.loop.counters["throws"] == 1,
            BROWSER_WAIT,
            what="the throw to be counted",
        )
        page.screenshot(path=str(ARTIFACTS / "browser-after-throw.png"))

    record = app.loop.last_record
    assert record is not None and record.outcome == "caught"  # a mouse catch
    assert record.time_scale == app.loop.time_scale == 0.5
    assert np.linalg.norm(record.catch_tcp - target) < 0.03
    session = sessions.load_session("browser-test", sessions_dir=tmp_path / "sessions")
    assert [(r.id, r.outcome) for r in session.throws] == [(0, "caught")]
    stored = session.throws[0]
    np.testing.assert_allclose(stored.velocity, record.velocity)
    np.testing.assert_allclose(stored.series["ball"][0], app.scenario.start, atol=0.05)
    assert stored.series["t"].size > 50
    assert session.meta["input"] == "mouse"
    assert (ARTIFACTS / "browser-throw.png").stat().st_size > 10_000


def test_throw_from_the_panel_runs_and_is_recorded_with_mujoco_physics(
    make_app, tmp_path: Path
) -> None:
    """The same throw from the panel with ``--physics mujoco``: the loop steps MuJoCo, and the
    outcome is waited on where it lands, the throw's record on disk, with both verdicts."""
    import dataclasses

    pytest.importorskip("mujoco")
    physics = dataclasses.replace(world.DEFAULT_SCENARIO, physics="mujoco")
    app = make_app(session="browser-physics", seed=SEED, scenario=physics)
    throws_file = tmp_path / "sessions" / "browser-physics" / sessions.THROWS_FILE
    with open_page(app, BROWSER_WAIT * 1000) as page:
        page.wait_for_selector("canvas")
        wait_for(
            lambda: len(app.server.get_clients()) == 1,
            BROWSER_WAIT,
            what="the client to connect",
        )
        rendered(page)
        page.get_by_role("button", name="Throw", exact=True).click()
        wait_for(
            lambda: throws_file.exists() and throws_file.read_bytes().count(b"\n") == 1,
            BROWSER_WAIT,
            what="the throw's record on disk",
        )
        page.screenshot(path=str(ARTIFACTS / "browser-throw-mujoco.png"))
    session = sessions.load_session("browser-physics", sessions_dir=tmp_path / "sessions")
    assert session.meta["physics"] == "mujoco" and session.meta["input"] == "mouse"
    [record] = session.throws
    assert record.extra["physics"] == "mujoco"
    assert record.extra["physical_caught"] == (record.outcome == "caught")
    assert isinstance(record.extra["sphere_caught"], bool)
    np.testing.assert_allclose(record.series["ball"][0], app.scenario.start, atol=0.05)
    assert record.series["t"].size > 50
    # the arm is MuJoCo's: its recorded joints are finite and move no faster than the KR6's
    # (in flight seconds: at a time scale the whole world runs slower)
    q = record.series["q"]
    assert np.isfinite(q).all()
    dt = np.diff(record.series["t"])[:, None]
    assert (np.abs(np.diff(q, axis=0)) <= 1.02 * kinematics.VELOCITY_LIMITS * dt + 1e-9).all()
