"""The panel's Compare tab (issue 16): sessions chosen in the panel give the same tables and
plot as ``sessions compare``; first through the panel's own objects, then in headless Chromium
as a user drives it."""

from __future__ import annotations

from typing import Any

import pytest
from helpers import ARTIFACTS, BROWSER_WAIT, open_page, wait_for, wait_for_image
from test_interfaces import two_sources

from vrcatch_web import interfaces
from vrcatch_web.app import compare_tab

#: generous: only bounds a hung run (each wait ends at its outcome)
RUN_TIMEOUT = 600.0


def test_the_tab_compares_the_chosen_sessions_as_the_command_does(make_app) -> None:
    app = make_app()
    names = two_sources(app.sessions_dir, catches=8)
    panel = app.panel.compare_panel
    assert panel.start() is None and "choose at least one session" in panel.status.content
    panel.refresh()
    assert set(panel.session_boxes) >= set(names)
    for name in names:
        panel.session_boxes[name].value = True
    panel.coverage.value = False  # the command's --no-coverage: no training
    panel.start()
    wait_for(lambda: panel.runs == 1, RUN_TIMEOUT, "the comparison")
    assert panel.error is None, panel.error
    expected = interfaces.compare(names, app.sessions_dir, coverage=False)
    assert interfaces.table_rows(panel.last_rows) == interfaces.table_rows(expected)
    for cells in interfaces.table_rows(expected):
        assert "| " + " | ".join(cells) + " |" in panel.table.content
    assert "networks trained" not in panel.table.content.lower()
    height, width, _ = panel.image.image.shape
    assert (width, height) == tuple(
        round(v * compare_tab.PANEL_DPI) for v in compare_tab.PANEL_FIGURE_SIZE
    )


@pytest.mark.browser
@pytest.mark.slow
@pytest.mark.timeout(1800)
def test_a_user_compares_two_sessions_in_the_browser_panel(make_app) -> None:
    app = make_app()
    names = two_sources(app.sessions_dir, catches=8)
    panel = app.panel.compare_panel
    with open_page(app) as page:
        page.get_by_role("tab", name="Compare").click()
        page.get_by_role("button", name="Refresh sessions").click()
        for name in names:
            wait_for(lambda name=name: name in panel.session_boxes, RUN_TIMEOUT, f"{name}'s box")
            # the visible checkbox by its whole label (a text match could find another tab's)
            box = page.get_by_role("checkbox", name=panel.session_boxes[name].label, exact=True)
            # a click, not check(): check() reads the box once right after its click, and on a
            # busy machine the page may not have drawn the new state yet ("did not change its
            # state"); what the click did is waited on, on the server, below
            box.click(timeout=BROWSER_WAIT * 1000)
            # on the server before the next click: viser's client sends all the panel's
            # changes through one 50 ms throttle that keeps only the newest (docs/user-guide.md)
            wait_for(lambda name=name: name in panel.chosen_sessions(), RUN_TIMEOUT, name)
        assert sorted(panel.chosen_sessions()) == sorted(names)
        assert panel.coverage.value  # the networks too, the tab's default
        page.get_by_role("button", name="Compare", exact=True).click()
        wait_for(lambda: panel.runs == 1, RUN_TIMEOUT, "the comparison with its networks")
        assert panel.error is None, panel.error
        page.get_by_text("Done: 2 input source(s) over 2 session(s).").wait_for(
            timeout=BROWSER_WAIT * 1000
        )
        rows: list[Any] = panel.last_rows
        for cells in interfaces.network_rows(rows):  # coverage, interval, counts as shown
            for cell in cells[3:]:  # waited on: the table can come after the status line
                page.get_by_text(cell, exact=True).first.wait_for(timeout=BROWSER_WAIT * 1000)
        for cells in interfaces.table_rows(rows):
            wilson = page.get_by_text(cells[5], exact=True).first
            wilson.wait_for(timeout=BROWSER_WAIT * 1000)
        plot_width = round(compare_tab.PANEL_FIGURE_SIZE[0] * compare_tab.PANEL_DPI)
        wait_for_image(page, plot_width, RUN_TIMEOUT, "the comparison's plot")
        page.screenshot(path=str(ARTIFACTS / "compare-tab.png"))
