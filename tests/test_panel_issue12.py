"""The panel items of issue 12 (4-13): what a user of the panel hit, each with the check that
would have caught it.

Server-side tests use a real viser server (or the real app); where the item is about what a
user sees, a headless Chromium looks at the page (the fixtures and helpers of
``helpers.py``).  Every wait is on an outcome (a counter, a value the server received).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from helpers import ARTIFACTS, VIEWPORT, demonstrate_and_train, open_page, wait_for
from test_browser import project
from test_browser_workflow import field
from test_sessions import make_record

from vrcatch_web import control, experiments, reproduce, world
from vrcatch_web.app import experiments_tab, markup, panel, studies_tab
from vrcatch_web.app.calibration_tab import CURRENT_RADIUS, CalibrationTab
from vrcatch_web.app.server import CatchApp
from vrcatch_web.inputs import mouse, simulated
from vrcatch_web.inputs.base import HandSample

SC = world.DEFAULT_SCENARIO
#: generous bounds for a busy machine: every wait ends at its outcome
STEP_TIMEOUT = 120.0


def _study(coverages: list[float], exp2: float, trials: int = 100) -> dict:
    sets = ["learn", "test1", "test2"][: len(coverages)]
    return {
        "trials": trials,
        "experiment1": [{"set": s, "coverage": c} for s, c in zip(sets, coverages, strict=True)],
        "experiment2": {"coverage": exp2},
    }


# --------------------------------------------------------------------------- 4. the chart
@pytest.mark.parametrize("size", [experiments_tab.CHART_SIZE, (7.0, 3.2)])
def test_coverage_chart_draws_a_low_bar_and_keeps_title_and_legend_clear(size) -> None:
    """A 34.9 % coverage draws a bar (the axis starts below it); the title is inside the figure;
    the legend covers no bar.  The panel's size and reproduce's coverage.png."""
    import matplotlib.pyplot as plt

    fig = reproduce.coverage_figure(
        [_study([0.97, 0.349, 0.8], 0.6)], width=size[0], height=size[1]
    )
    try:
        fig.canvas.draw()
        ax = fig.axes[0]
        low, high = ax.get_ylim()
        assert low < 34.9 - 1.0 and high >= 100.0
        bars = list(ax.patches)
        assert len(bars) == 4 and all(b.get_height() > low for b in bars)
        renderer = fig.canvas.get_renderer()
        title = ax.title.get_window_extent(renderer)
        assert title.x0 >= 0 and title.x1 <= fig.bbox.width and title.y1 <= fig.bbox.height
        legend = fig.legends[0].get_window_extent(renderer)
        assert not legend.overlaps(ax.get_window_extent(renderer))  # below the axes: no bar
    finally:
        plt.close(fig)


def test_coverage_axis_floor() -> None:
    assert reproduce.coverage_axis_floor(np.array([0.95, 0.97])) == 80.0  # the 90 % bar shows
    assert reproduce.coverage_axis_floor(np.array([0.349, 0.9])) == 20.0
    assert reproduce.coverage_axis_floor(np.array([0.02])) == 0.0
    assert reproduce.coverage_axis_floor(np.array([np.nan])) == 80.0


# --------------------------------------------------------------------------- 5. studies tab
def test_studies_summary_says_not_reached_instead_of_none() -> None:
    rows = [{"n": n, "mean": 0.5, "wilson_low": 0.4, "wilson_high": 0.6} for n in (5, 20, 100)]
    text = studies_tab.summary_markdown(
        {
            "study": "min-demos",
            "title": "Minimum number of demonstrations",
            "seeds": 2,
            "rows": rows,
            "smallest_n_wilson_low_90": None,
            "smallest_n_mean_90": 20,
        }
    )
    assert "None" not in text
    assert "not reached within N = 5, 20, 100" in text
    assert "mean coverage reaches 90 %: **20**" in text
    assert "overflow-x:auto" in text  # the wide table scrolls instead of being clipped
    sampling = studies_tab.summary_markdown(
        {
            "study": "sampling",
            "seeds": 1,
            "rows": [{"strategy": "random", "n": 10}, {"strategy": "random", "n": 30}],
            "smallest_n_wilson_low_90": {"random": None},
        }
    )
    assert "random: not reached within N = 10, 30" in sampling and "None" not in sampling


def test_studies_plot_is_drawn_at_the_panels_width(tmp_path: Path) -> None:
    """The tab draws the plot at about its own width (1:1 pixels, readable labels), not a
    700 px figure shrunk to 305 px; the study's own PNG keeps its size."""
    from vrcatch_web import studies

    rows = [
        {"n": n, "mean": m, "wilson_low": m - 0.05, "wilson_high": m + 0.03, "min": m - 0.1}
        for n, m in ((5, 0.3), (20, 0.6), (100, 0.85))
    ]
    summary = {"rows": rows}
    pixels = studies_tab.panel_plot("min-demos", summary)
    width_px = studies_tab.PANEL_FIGURE_SIZE[0] * studies_tab.PANEL_DPI
    assert pixels.shape[1] == pytest.approx(width_px, abs=2)
    assert pixels.shape[1] <= 24 * 16  # the "large" panel: 24 em
    studies.STUDIES["min-demos"].plot(summary, tmp_path / "full.png")
    full = studies_tab._read_png(tmp_path / "full.png")
    assert full.shape[1] == pytest.approx(studies.FIGURE_SIZE[0] * studies.FIGURE_DPI, abs=2)
    with pytest.raises(ValueError, match="figure size"), studies.figure_size((0.0, 3.0), 100):
        pass


# --------------------------------------------------------------------------- 6. time scale
def test_time_scale_note_by_the_field() -> None:
    lo, hi = control.TIME_SCALE_RANGE
    note, ok = panel.time_scale_note(0.0, 0.5)
    assert not ok and "0 is outside" in note and f"{lo:g}-{hi:g}" in note and "x0.5 kept" in note
    note, ok = panel.time_scale_note(0.25, 0.5)
    assert ok and "outside" not in note


def test_time_scale_typed_through_zero_is_applied_without_an_error(make_app) -> None:
    """The field sends 0 then 0.25 while "0.25" is typed: 0 is not applied and says so by the
    field; 0.25 is applied and clears it; the Session status never shows an error; the slider's
    range is the loop's."""
    catch_app = make_app(
        start=False,
    )
    field = catch_app.panel.time_scale
    assert (field.min, field.max) == control.TIME_SCALE_RANGE
    field.value = 0.0
    wait_for(lambda: "outside" in catch_app.panel.time_scale_note.content, 10, "the note")
    assert catch_app.time_scale == 0.5
    field.value = 0.25
    wait_for(lambda: catch_app.time_scale == 0.25, 10, "0.25 to be applied")
    assert "outside" not in catch_app.panel.time_scale_note.content
    catch_app.panel.refresh()
    assert "must be between" not in catch_app.panel.session_status.content


# --------------------------------------------------------------------------- 7 and 9
def test_status_lines_are_fixed_height_boxes_and_an_idle_mouse_waits(make_app) -> None:
    catch_app = make_app(
        start=False,
    )
    p = catch_app.panel
    p.refresh()
    for handle, lines in (
        (p.input_status, panel.INPUT_STATUS_LINES),
        (p.counters, panel.COUNTERS_LINES),
        (p.session_status, panel.SESSION_STATUS_LINES),
    ):
        assert handle.content.startswith(f'<div style="height:{lines * markup.LINE_EM:.2f}em')
    assert "waiting for a drag" in p.input_status.content
    first = p.input_status.content.split("\n\n")[1].splitlines()[0]
    assert first.startswith("`mouse` connected · waiting for a drag"), first
    assert "0 Hz" not in first and "s ago" not in first
    catch_app.device.set_position(mouse.DEFAULT_START + 0.01)
    catch_app.device.set_position(mouse.DEFAULT_START + 0.02)
    catch_app.device.set_position(mouse.DEFAULT_START + 0.03)
    p.refresh()
    assert "waiting for a drag" not in p.input_status.content and "Hz" in p.input_status.content


def test_mouse_status_says_when_it_waits_for_a_drag() -> None:
    now = [0.0]
    hand = mouse.MouseHand(clock=lambda: now[0])
    hand.connect()
    assert hand.status().extra["waiting_for_drag"]
    hand.set_position(np.array([0.5, 0.0, 0.8]))
    assert not hand.status().extra["waiting_for_drag"]
    now[0] = 5.0
    assert hand.status().extra["waiting_for_drag"]


def test_markup_box_refuses_a_bad_height() -> None:
    with pytest.raises(ValueError, match="lines"):
        markup.boxed("x", lines=0)


# --------------------------------------------------------------------------- 8. many throws
def test_experiment2_draws_a_thinned_single_node() -> None:
    n = 1000
    rng = np.random.default_rng(0)
    throws = world.sample_throws(rng, n, SC)
    kind = rng.integers(0, 3, n)  # 0 caught, 1 missed, 2 unreachable
    result = experiments.AutonomousResult(
        start=throws.start,
        velocity=throws.velocity,
        target=throws.start + 1.0,
        target_reachable=np.ones(n, bool),
        gripper=throws.start + 1.0,
        enters_workspace=kind < 2,
        caught=kind == 0,
        catch_time=np.where(kind == 0, 0.5, np.nan),
    )
    index = experiments_tab.drawn_indices(n)
    assert index.size == experiments_tab.MAX_DRAWN and index[0] == 0 and index[-1] == n - 1
    segs, colours = experiments_tab.trajectory_segments(result, SC)
    assert segs.shape == (experiments_tab.MAX_DRAWN * (experiments_tab.SAMPLES - 1), 2, 3)
    assert colours.shape == segs.shape
    np.testing.assert_allclose(segs[0, 0], throws.start[0])
    assert experiments_tab.drawn_indices(7).tolist() == list(range(7))


# --------------------------------------------------------------------------- 10. the trail
def test_ball_trail_keeps_the_whole_throw(make_app) -> None:
    """At time scale 0.5 a high throw lasts longer than the 90 frames the trail used to keep:
    the trail still starts at the launch point."""
    catch_app = make_app(
        time_scale=0.5,
        seed=3,
    )
    catch_app.loop.submit(control.ThrowCommand())
    wait_for(lambda: catch_app.loop.counters["throws"] == 1, STEP_TIMEOUT, "the throw")
    record = catch_app.loop.last_record
    flight = float(record.series["t"][-1] - record.series["t"][0])
    assert flight * catch_app.scene.frames_drawn > 0
    wait_for(lambda: catch_app.scene.trail.visible, 10, "the trail")
    points = np.asarray(catch_app.scene.trail.points).reshape(-1, 2, 3)
    assert np.linalg.norm(points[0, 0] - SC.start) < 0.15  # the start of the throw is there
    steps = np.linalg.norm(points[:, 1] - points[:, 0], axis=1)
    assert np.all(steps >= 0.5 * 0.02)  # one point per 2 cm: bounded by the path's length


# --------------------------------------------------------------------------- 12. calibrate
def test_calibrate_refuses_a_robot_frame_input_and_can_be_cancelled() -> None:
    import viser

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    sample = [HandSample(np.array([0.5, 0.0, 0.8]), False, 0.0, frame="robot")]
    solved: list = []
    try:
        tab = CalibrationTab(
            server,
            get_tracker_sample=lambda: sample[0],
            on_calibrated=solved.append,
            get_input_spec=lambda: "simulated",
        )
        assert not tab.start() and not tab.active
        assert "`simulated` moves in the robot's frame" in tab.status.content
        assert tab.capture_button.disabled and tab.cancel_button.disabled
        sample[0] = HandSample(np.array([10.0, 2.0, 30.0]), False, 0.0, frame="tracker")
        assert tab.start() and tab.active
        assert not tab.cancel_button.disabled
        # the current target: visible, at the first target, larger than the others and labelled
        assert tab._current.visible and tab._current_label.visible
        np.testing.assert_allclose(tab._current.position, tab.procedure.targets[0])
        assert CURRENT_RADIUS >= 2 * 0.03 and "target 1 /" in tab._current_label.text
        tab.capture()
        np.testing.assert_allclose(tab._current.position, tab.procedure.targets[1])
        tab.cancel()
        assert not tab.active and tab.procedure.index == 0 and not solved
        assert not tab._current.visible and "cancelled" in tab.status.content
        assert not any(m.visible for m in tab._markers)
    finally:
        server.stop()


# --------------------------------------------------------------------------- 13. auto-throw
def _simulated_series(auto_pause: float | None, n: int, seed: int = 5) -> list[str]:
    """Outcomes of ``n`` throws at the simulated operator on the real ControlLoop (simulated
    clock): an auto-throw series with ``auto_pause``, or (None) the headless demonstrations'
    way, each throw after the hand is back at rest (``ready_at``)."""
    clock = control.SimClock()
    device = simulated.SimulatedOperator("simulated", seed=0, scenario=SC, clock=clock)
    device.connect()
    records: list = []
    loop = control.ControlLoop(
        SC, device, clock=clock, rng=np.random.default_rng(seed), on_throw_end=records.append
    )
    if auto_pause is not None:
        loop.submit(control.AutoThrow(n, auto_pause))
        loop.run_until_idle()
    else:
        for _ in range(n):
            loop.submit(control.ThrowCommand())
            while loop.busy:
                loop.step()
            ready = device.ready_at()
            while clock.now() < ready:
                loop.step()
    return [r.outcome for r in records]


def test_auto_throw_waits_for_the_simulated_operator_like_the_headless_demonstrations() -> None:
    """The cause of 22/40 in the app against 0.65 headless: a short pause threw the next ball
    while the operator still held the last one or was on its way back.  Now the series waits
    for the operator to be ready, so a short pause gives the same throws the same outcomes."""
    n = 30
    headless = _simulated_series(None, n)
    assert _simulated_series(0.2, n) == headless
    assert _simulated_series(0.0, n) == headless


#: the stated margin between the app's live path and the headless path (catch ratio over
#: LIVE_THROWS throws): the same throws, the hand's samples crossing a process pipe in real time
LIVE_THROWS = 20
LIVE_MARGIN = 0.2


@pytest.mark.slow
def test_auto_throw_in_the_app_catches_like_headless(make_app) -> None:
    catch_app = make_app(
        input_spec="simulated",
        time_scale=1.0,
        seed=5,
    )
    catch_app.loop.submit(control.AutoThrow(LIVE_THROWS, 0.2))
    wait_for(
        lambda: catch_app.loop.counters["throws"] >= LIVE_THROWS,
        60.0 * LIVE_THROWS,
        "the auto-throw series",
    )
    live = catch_app.loop.counters["caught"] / LIVE_THROWS
    headless = _simulated_series(None, LIVE_THROWS)
    expected = headless.count("caught") / LIVE_THROWS
    assert abs(live - expected) <= LIVE_MARGIN, (live, expected)


# --------------------------------------------------------------------------- in the browser


@pytest.mark.browser
@pytest.mark.timeout(1200)  # software WebGL on a busy machine: a screenshot can take minutes
def test_the_panel_as_a_user_sees_it(app: CatchApp) -> None:
    """In Chromium: typing "0.25" in Time scale applies it with no error on the page; the
    controls do not move when a status grows; an idle mouse waits for a drag; the knob is big
    enough to grab off-centre."""
    with open_page(app) as page:
        auto = page.get_by_role("button", name="Auto-throw", exact=True)
        wait_for(lambda: len(app.server.get_clients()) == 1, STEP_TIMEOUT, "the client")
        client = next(iter(app.server.get_clients().values()))
        wait_for(lambda: client.camera.fov > 0, STEP_TIMEOUT, "the client's camera")

        # 9. idle mouse
        page.get_by_text("waiting for a drag").first.wait_for()

        # 6. type 0.25 key by key, as a user does
        box = field(page, "Time scale")
        box.click()
        box.press("Control+a")
        box.press_sequentially("0.25", delay=150)
        box.press("Enter")
        wait_for(lambda: app.time_scale == 0.25, STEP_TIMEOUT, "0.25 applied")
        page.wait_for_timeout(500)
        assert page.get_by_text("time_scale must be").count() == 0
        assert page.get_by_text("is outside").count() == 0

        # 7. a session note that wraps over several lines moves no control
        before = auto.bounding_box()
        app.panel._say_session("**Refused:** " + "a long reason that wraps " * 8)
        app.panel.refresh()
        page.get_by_text("a long reason that wraps").first.wait_for()
        # through the panel's own note (a bare .content write is overwritten by the next refresh)
        app.panel._shown["input_note"] = "a status that grows " * 30
        app.panel.refresh()
        page.get_by_text("a status that grows").first.wait_for()
        after = auto.bounding_box()
        assert abs(after["y"] - before["y"]) < 1.0, (before, after)
        page.screenshot(path=str(ARTIFACTS / "panel-issue12-demonstrate.png"))

        # 11. grab the knob 80 % of its radius off its centre: the hand follows the drag
        hand = app.device.read().position
        centre = np.array(project(client, hand, VIEWPORT["width"], VIEWPORT["height"]))
        cam = np.asarray(client.camera.position)
        side = np.cross(hand - cam, [0.0, 0.0, 1.0])
        side /= np.linalg.norm(side)
        edge = np.array(
            project(
                client,
                hand + side * mouse.KNOB_RADIUS,
                VIEWPORT["width"],
                VIEWPORT["height"],
            )
        )
        radius_px = float(np.linalg.norm(edge - centre))
        assert radius_px >= 15.0, radius_px
        grab = centre + 0.8 * (edge - centre)
        page.mouse.move(*grab)
        page.mouse.down()
        for i in range(1, 9):
            page.mouse.move(grab[0], grab[1] - 8 * i)
            page.wait_for_timeout(30)
        page.mouse.up()
        wait_for(
            lambda: app.device.read().position[2] > hand[2] + 0.03,
            STEP_TIMEOUT,
            "the hand to follow the drag",
        )


@pytest.mark.browser
@pytest.mark.slow
@pytest.mark.timeout(1200)
def test_after_experiment2_the_page_still_answers_a_click(app: CatchApp) -> None:
    """1,000 Experiment-2 throws are drawn as one thinned line-segments node; afterwards a tab
    click and a Throw click still reach the server (waited on: the throw is counted)."""
    _, model = demonstrate_and_train(
        app.sessions_dir, "exp2", grasps=50, seed=2, tests=1, iters=200
    )
    app.set_model(model)
    with open_page(app) as page:
        page.get_by_role("tab", name="Experiments").click()
        page.get_by_role("button", name="Run Experiment 2").click()
        exp = app.panel.experiments_panel
        wait_for(lambda: "experiment2" in exp.results, 600, "Experiment 2")
        exp.wait(600)  # and drawn
        assert exp.results["experiment2"].throws == 1000 and exp.error is None
        segments = np.asarray(exp._paths.points)
        assert segments.shape[0] == experiments_tab.MAX_DRAWN * (experiments_tab.SAMPLES - 1)
        page.get_by_text("Reading shown").first.wait_for()
        page.wait_for_timeout(1000)
        page.screenshot(path=str(ARTIFACTS / "panel-issue12-experiment2.png"))
        page.get_by_role("tab", name="Demonstrate").click()
        page.get_by_role("button", name="Throw", exact=True).click()
        wait_for(lambda: app.loop.counters["throws"] == 1, STEP_TIMEOUT, "the click's throw")


# --------------------------------------------------------------------------- the Train tab's list
def test_the_train_tab_lists_the_session_being_recorded_without_refresh(make_app) -> None:
    """A new session and each throw recorded into it show in the Train tab's list at the
    panel's next redraw, a ticked box staying ticked: the user who has just recorded finds the
    session there with its count, Refresh pressed or not (a press lost to a busy page once left
    the list stale for minutes)."""
    catch_app = make_app(start=False, session="first")
    train = catch_app.panel.train_panel
    catch_app.panel.refresh()
    assert train.session_boxes["first"].label == "first (0 throws)"
    catch_app.new_session("demos")
    catch_app.panel.refresh()
    assert train.session_boxes["demos"].label == "demos (0 throws)"
    train.session_boxes["demos"].value = True
    for i in range(3):
        catch_app.recorder.append(make_record(i))
    box = train.session_boxes["demos"]
    catch_app.panel.refresh()
    assert train.session_boxes["demos"] is box  # updated in place: nothing moves under a click
    assert box.label == "demos (3 throws)" and box.value
    assert train.chosen_sessions() == ["demos"]
    assert train.session_boxes["first"].label == "first (0 throws)"
