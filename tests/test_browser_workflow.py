"""The panel's workflow in a real headless Chromium: demonstrations, training, the robot alone,
Experiment 1, Experiment 2, a quick study, a new session caught with the hand -- and what each
step leaves in the session files.

Driven through the page as a user would (the Source list, the Time scale field, the Train and
Experiments tabs, the checkboxes and buttons).  Every wait is on an outcome (a record on disk, a
trained model, a counter), never on a transient state, so a busy machine only makes it slower.
Screenshots of each step go to ``test-artifacts/workflow-*.png``.
"""

from __future__ import annotations

import re

import pytest
from helpers import ARTIFACTS, BROWSER_WAIT, open_page, wait_for, wait_for_image

from vrcatch_web import sessions, studies
from vrcatch_web.app import studies_tab
from vrcatch_web.app.server import CatchApp
from vrcatch_web.learning import Dataset, paper_iterations

pytestmark = [pytest.mark.browser, pytest.mark.slow, pytest.mark.timeout(1800)]

#: caught demonstrations to train on (trials; no test sets, so Experiment 1 is the learning set)
TRIALS = 6
#: the study run from the Studies tab at its quick size, one seed (the quickest: about 10 s)
QUICK_STUDY = "ceiling"
#: throws the robot makes alone
ROBOT_THROWS = 3
#: generous limits: they only bound a hung run, every wait ends at its outcome
RECORD_TIMEOUT = 600.0
STEP_TIMEOUT = 300.0


def field(page, label: str):
    """The text input that follows ``label`` in the visible panel (viser's text, number and
    slider fields do not tie their label to the input)."""
    return page.locator(
        f"xpath=//label[normalize-space()='{label}']/following::input[not(@type='hidden')][1]"
    ).first


def type_into(page, label: str, text: str, handle) -> None:
    """Type ``text`` into the field ``label`` and wait until the server's ``handle`` holds it.

    viser's client sends the changes of all its inputs (and button clicks) through one 50 ms
    throttle that keeps only the newest message (``makeThrottledMessageSender`` in its
    ``WebsocketUtils.ts``): a second field typed or a button clicked within 50 ms of the first
    field replaces that field's change, which then never reaches the server although the page
    shows it.  A person types slower; a test waits for the outcome."""
    field(page, label).fill(text)
    want = type(handle.value)(text)
    try:
        wait_for(lambda: handle.value == want, STEP_TIMEOUT, f"{label} {text!r} on the server")
    except AssertionError as exc:  # say what each side holds
        raise AssertionError(
            f"{exc}: the server holds {handle.value!r}, the page shows "
            f"{field(page, label).input_value()!r}"
        ) from None


def wait_for_shown(page, label: str, handle, value) -> None:
    """Wait until the server's ``handle`` holds ``value`` and the page's field ``label`` shows
    it: a value the server set has reached the page, so that nothing of the server's for that
    field is still on its way when the field is typed into next."""
    wait_for(lambda: handle.value == value, STEP_TIMEOUT, f"{label} {value!r} on the server")
    wait_for(
        lambda: field(page, label).input_value().replace(",", "") == str(value),
        STEP_TIMEOUT,
        f"{label} {value!r} in the page",
    )


def experiments_readings() -> list[tuple[str, str]]:
    """Every (workspace, outside) reading the Experiments tab shows side by side."""
    from vrcatch_web import experiments

    return [(w, o) for w in experiments.WORKSPACES for o in experiments.OUTSIDE_MODES]


def load(catch_app: CatchApp, name: str) -> sessions.Session:
    return sessions.load_session(name, sessions_dir=catch_app.sessions_dir)


def shot(page, step: str) -> None:
    page.screenshot(path=str(ARTIFACTS / f"workflow-{step}.png"))


def test_demonstrate_train_robot_alone_experiment1_new_session(app: CatchApp) -> None:
    with open_page(app) as page:  # software WebGL on a busy machine: generous page timeouts
        try:
            # 1. the simulated operator at time scale 1, into a new session
            field(page, "Source").click()  # a list of what the panel offers (issue 13)
            page.get_by_role("option", name="simulated", exact=True).click()
            # the choice on the server before the click (the client's throttle: type_into)
            choice = app.panel.input_choice
            wait_for(lambda: choice.value == "simulated", STEP_TIMEOUT, "Source on the server")
            page.get_by_role("button", name="Switch input").click()
            wait_for(lambda: app.device.spec == "simulated", STEP_TIMEOUT, "the input switch")
            type_into(page, "Time scale", "1", app.panel.time_scale)
            wait_for(lambda: app.time_scale == 1.0, STEP_TIMEOUT, "time scale 1")
            type_into(page, "Name", "demos", app.panel.session_name)
            page.get_by_role("button", name="New session").click()
            wait_for(lambda: app.recorder.name == "demos", STEP_TIMEOUT, "the new session")
            type_into(page, "Auto-throw N", "200", app.panel.auto_n)
            page.get_by_role("button", name="Auto-throw", exact=True).click()
            wait_for(
                lambda: len(sessions.caught_records(load(app, "demos"))) >= TRIALS,
                RECORD_TIMEOUT,
                f"{TRIALS} caught demonstrations on disk",
            )
            page.get_by_role("button", name="Stop auto-throw").click()
            assert app.loop.wait_idle(STEP_TIMEOUT)  # the throw in flight ends and is written
            shot(page, "1-demonstrations")
            demos = load(app, "demos")
            meta = demos.meta
            # what was recorded: the simulated operator at time scale 1 (issue 12, item 2)
            assert (meta["input"], meta["time_scale"], meta["simulated"]) == (
                "simulated",
                1.0,
                True,
            )
            assert meta["recorded"]["time_scale"] == [1.0]
            assert meta["recorded"]["controller"] == ["operator"]
            assert all(r.time_scale == 1.0 and r.simulated for r in demos.throws)
            operator_throws = len(demos.throws)
            counters = app.loop.counters
            assert counters["throws"] == operator_throws  # the new session's throws only

            # 2. train on the session in the Train tab (a short faithful run)
            page.get_by_role("tab", name="Train").click()
            page.get_by_role("button", name="Refresh sessions and models").click()
            box = page.get_by_text(f"demos ({operator_throws} throws)", exact=True)
            box.wait_for(timeout=BROWSER_WAIT * 1000)
            box.click()
            train = app.panel.train_panel
            wait_for(lambda: train.chosen_sessions() == ["demos"], STEP_TIMEOUT, "the session")
            type_into(page, "Trials", str(TRIALS), train.trials)
            # the Trials edit puts the paper's NI in Max NI (TrainPanel._follow_trials, run
            # later, in viser's thread pool): Max NI is typed once that has reached the page,
            # so that it does not meet the server's write on the way (seen once with two busy
            # loops beside the suite: the server did not hold the typed Max NI in 300 s)
            wait_for_shown(page, "Max NI", train.max_iterations, paper_iterations(TRIALS))
            type_into(page, "Test sets", "0", train.test_sets)
            type_into(page, "Max NI", "2000", train.max_iterations)
            # Max NI typed after Trials stays: the Trials callback does not put the paper's NI
            # back over it (TrainPanel._follow_trials)
            assert int(train.trials.value) == TRIALS and int(train.max_iterations.value) == 2000
            page.get_by_role("button", name="Start").click()
            wait_for(lambda: app.model is not None or train.error, STEP_TIMEOUT, "training")
            assert train.error is None, train.error
            page.get_by_text("done:").wait_for(timeout=BROWSER_WAIT * 1000)
            shot(page, "2-trained")

            # 3. the robot catches alone: its throws are recorded as its own
            page.get_by_role("tab", name="Demonstrate").click()
            wait_for(lambda: not app.panel.autonomous.disabled, STEP_TIMEOUT, "the model")
            page.get_by_text("Robot catches alone").click()
            wait_for(lambda: app.loop.latest.autonomous, STEP_TIMEOUT, "the policy in the loop")
            type_into(page, "Auto-throw N", str(ROBOT_THROWS), app.panel.auto_n)
            page.get_by_role("button", name="Auto-throw", exact=True).click()
            wait_for(
                lambda: len(load(app, "demos").throws) == operator_throws + ROBOT_THROWS,
                RECORD_TIMEOUT,
                "the robot's throws on disk",
            )
            shot(page, "3-robot-alone")
            after = load(app, "demos")
            added = after.throws[operator_throws:]
            assert [r.controller for r in added] == ["policy"] * ROBOT_THROWS
            # the demonstrations did not change: same count, same data set
            assert sum(r.controller == "operator" for r in after.throws) == operator_throws
            assert after.meta["recorded"]["controller"] == ["operator", "policy"]
            dataset = Dataset.from_sessions(["demos"], sessions_dir=app.sessions_dir)
            assert dataset.sha256 == app.model.provenance["dataset_sha256"]

            # 4. Experiment 1 with the model, the session now holding the robot's throws too
            page.get_by_role("tab", name="Experiments").click()
            page.get_by_role("button", name="Run Experiment 1").click()
            exp = app.panel.experiments_panel
            wait_for(
                lambda: "experiment1" in exp.results or exp.error, STEP_TIMEOUT, "Experiment 1"
            )
            assert exp.error is None, exp.error
            (row,) = exp.results["experiment1"]  # the learning set (no test sets)
            assert row.throws == TRIALS
            page.get_by_text("Experiment 1 done").wait_for(timeout=BROWSER_WAIT * 1000)
            assert page.get_by_text("Error:").count() == 0
            shot(page, "4-experiment1")

            # 4b. Experiment 2 on new throws, every reading side by side (issue 11)
            type_into(page, "Exp. 2 throws", "100", exp.n_throws)
            page.get_by_role("button", name="Run Experiment 2").click()
            wait_for(
                lambda: "experiment2" in exp.results or exp.error, STEP_TIMEOUT, "Experiment 2"
            )
            assert exp.error is None, exp.error
            exp2 = exp.results["experiment2"]
            assert exp2.throws == 100 and exp2.outside == "project"
            page.get_by_text("Experiment 2 done").wait_for(timeout=BROWSER_WAIT * 1000)
            # what the user reads: the chosen reading's table and every reading's numbers
            page.get_by_text("Reading shown: joint-limits / project").wait_for()
            for reading in experiments_readings():
                label = exp._label(reading)  # the table's short name, e.g. "JL / miss"
                assert page.get_by_text(label, exact=True).count() >= 1, label
            assert page.get_by_text(f"{100 * exp2.coverage:.1f} %").count() >= 1
            assert page.get_by_text("Error:").count() == 0
            shot(page, "4b-experiment2")

            # 4c. a quick study in the Studies tab: its plot drawn and its table's numbers
            page.get_by_role("tab", name="Studies").click()
            studies_panel = app.panel.studies_panel
            field(page, "Study").click()
            page.get_by_role("option", name=QUICK_STUDY, exact=True).click()
            wait_for(lambda: studies_panel.study.value == QUICK_STUDY, STEP_TIMEOUT, "the study")
            type_into(page, "Seeds", "1", studies_panel.seeds)
            assert studies_panel.quick.value  # the quick size, the tab's default
            page.get_by_role("button", name="Run study").click()
            wait_for(
                lambda: studies_panel.last_summary is not None or studies_panel.error,
                RECORD_TIMEOUT,
                f"the quick {QUICK_STUDY} study",
            )
            assert studies_panel.error is None, studies_panel.error
            page.get_by_text(re.compile(r"^Done: \d+ points computed")).wait_for(
                timeout=BROWSER_WAIT * 1000
            )
            header, rows = studies.table_rows(studies_panel.last_summary)
            assert rows, "the study's table has rows"
            # the first row's mean, pooled and Wilson numbers (by name: the ceiling's table
            # ends in the learned rows' columns, "-" in its first row, the oracle's)
            columns = [header.index(k) for k in ("mean", "pooled", "wilson_high")]
            for cell in (rows[0][i] for i in columns):
                # waited on: the table is a markdown of its own, which can come after "Done"
                page.get_by_text(cell, exact=True).first.wait_for(timeout=BROWSER_WAIT * 1000)
            # the plot is the study's figure at the panel's size, not the 8x8 placeholder
            plot_width = round(studies_tab.PANEL_FIGURE_SIZE[0] * studies_tab.PANEL_DPI)
            wait_for_image(page, plot_width, STEP_TIMEOUT, "the study's plot")
            assert page.get_by_text("Error:").count() == 0
            shot(page, "4c-study")

            # 5. a new session starts its counters at zero (issue 12, item 3)
            page.get_by_role("tab", name="Demonstrate").click()
            page.get_by_text("Robot catches alone").click()
            wait_for(lambda: not app.loop.latest.autonomous, STEP_TIMEOUT, "the operator back")
            assert app.loop.counters["throws"] == operator_throws + ROBOT_THROWS
            type_into(page, "Name", "second", app.panel.session_name)
            page.get_by_role("button", name="New session").click()
            wait_for(lambda: app.recorder.name == "second", STEP_TIMEOUT, "the second session")
            wait_for(lambda: app.loop.counters["throws"] == 0, STEP_TIMEOUT, "counters reset")
            page.get_by_text("catch ratio - of 0").wait_for(timeout=BROWSER_WAIT * 1000)
            field(page, "Catch with").click()  # this session catches with the hand (issue 11)
            page.get_by_role("option", name="hand").click()
            wait_for(lambda: app.catch_with == "hand", STEP_TIMEOUT, "Catch with: hand")
            page.get_by_role("button", name="Throw", exact=True).click()
            wait_for(lambda: len(load(app, "second").throws) == 1, RECORD_TIMEOUT, "a throw")
            wait_for(lambda: app.loop.counters["throws"] == 1, STEP_TIMEOUT, "the counter")
            shot(page, "5-new-session")
        except BaseException:
            shot(page, "failed")
            raise

    second = load(app, "second")
    assert (second.throws[0].controller, second.throws[0].catch_with) == ("operator", "hand")
    assert (second.meta["input"], second.meta["time_scale"]) == ("simulated", 1.0)
    assert second.meta["catch_with"] == "hand"
    assert len(load(app, "demos").throws) == operator_throws + ROBOT_THROWS  # nothing more
