"""The panel's Compare tab: the interfaces compared (issue 16), as ``sessions compare`` gives them.

Choose sessions (one checkbox each), press *Compare*: a background thread runs
:func:`vrcatch_web.interfaces.compare` on them (with *Network coverage*, one training of the
paper's network per input source: seconds each) and the tab shows the same tables and plot as
the command (:func:`~vrcatch_web.interfaces.table_rows`,
:func:`~vrcatch_web.interfaces.network_rows`,
:func:`~vrcatch_web.interfaces.comparison_figure`), the plot drawn at the panel's width.  The
returned :class:`ComparePanel` exposes the handles and actions for tests.
"""

from __future__ import annotations

import threading
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import viser

from vrcatch_web import interfaces
from vrcatch_web.app.markup import boxed
from vrcatch_web.app.session_boxes import chosen_sessions, refresh_session_boxes

#: the plot's size in the panel (inches at PANEL_DPI): about the panel's width, 1:1 pixels
PANEL_FIGURE_SIZE, PANEL_DPI = (3.7, 2.9), 100


def comparison_markdown(rows: Sequence[interfaces.SourceSummary], with_network: bool) -> str:
    """The command's tables and notes as the panel's Markdown (tables scroll sideways)."""
    from vrcatch_web.reproduce import _markdown_table

    parts = []
    for title, columns, cells, note in interfaces.tables(rows, with_network):
        table = _markdown_table(list(columns), cells)
        parts += [f"**{title.capitalize()}**", "", boxed(table, scroll=True, small=True), ""]
        parts += [f"<small>{note}</small>", ""]
    return "\n".join(parts)


def figure_pixels(rows: Sequence[interfaces.SourceSummary]) -> np.ndarray:
    """:func:`~vrcatch_web.interfaces.comparison_figure` at the panel's size, (H, W, 3) uint8."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = interfaces.comparison_figure(rows, size=PANEL_FIGURE_SIZE, dpi=PANEL_DPI)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()


class ComparePanel:
    """The Compare tab's widgets and actions (see :func:`build_compare_tab`)."""

    def __init__(self, server: viser.ViserServer, *, sessions_dir: Path) -> None:
        self.server = server
        self.sessions_dir = Path(sessions_dir)
        self.session_boxes: dict[str, viser.GuiCheckboxHandle] = {}
        #: the rows of the newest comparison, and the error of the newest run, if any
        self.last_rows: list[interfaces.SourceSummary] | None = None
        self.error: str | None = None
        #: comparisons finished (with or without an error): what tests wait on
        self.runs = 0
        self._thread: threading.Thread | None = None
        self._start_lock = threading.Lock()
        self._build()

    def _build(self) -> None:
        gui = self.server.gui
        self.sessions_folder = gui.add_folder("Sessions")
        self.refresh_button = gui.add_button("Refresh sessions", icon="refresh")
        self.coverage = gui.add_checkbox(
            "Network coverage",
            True,
            hint="train the paper's 3-8-3 on each source's catches and run Experiment 2 on it "
            "(seconds per source)",
        )
        self.compare_button = gui.add_button("Compare", icon="scale", color="green")
        self.status = gui.add_markdown(boxed("Choose sessions, then Compare.", lines=2))
        self.image = gui.add_image(np.full((8, 8, 3), 255, np.uint8), label=None, format="png")
        self.image.visible = False
        self.table = gui.add_markdown("")
        self.refresh_button.on_click(lambda _: self.refresh())
        self.compare_button.on_click(lambda _: self.start())
        self.refresh()

    def refresh(self) -> None:
        """Re-read the sessions folder (one checkbox per session)."""
        self.session_boxes = refresh_session_boxes(
            self.server.gui, self.sessions_folder, self.sessions_dir, self.session_boxes
        )

    def chosen_sessions(self) -> list[str]:
        return chosen_sessions(self.session_boxes)

    def _say(self, text: str) -> None:
        self.status.content = boxed(text, lines=2)

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def start(self) -> threading.Thread | None:
        """Compare the chosen sessions in a background thread (None while one runs, or when no
        session is chosen: the status says so)."""
        with self._start_lock:  # two quick clicks must not start two runs
            if self.running:
                return None
            names = self.chosen_sessions()
            if not names:
                self._say("**choose at least one session**")
                return None
            self.compare_button.disabled = True
            self.error = None
            self._say(f"reading {', '.join(names)} ...")
            self._thread = threading.Thread(
                target=self._run,
                args=(names, bool(self.coverage.value)),
                name="compare-tab",
                daemon=True,
            )
            self._thread.start()
            return self._thread

    def _run(self, names: list[str], with_network: bool) -> None:
        try:
            rows = interfaces.compare(
                names,
                self.sessions_dir,
                coverage=with_network,
                progress=lambda source: self._say(f"training the network of **{source}** ..."),
            )
            if rows:
                self.image.image = figure_pixels(rows)
            self.image.visible = bool(rows)
            self.table.content = comparison_markdown(rows, with_network)
        except Exception as exc:  # shown in the panel, not lost in a thread
            self.error = f"{type(exc).__name__}: {exc}"
            self._say(f"**Error**: {self.error}")
        else:
            self.last_rows = rows
            sources = len(rows)
            self._say(
                f"Done: {sources} input source(s) over {len(names)} session(s)."
                if rows
                else "Done: no operator throws in these sessions."
            )
        finally:
            self.runs += 1
            self.compare_button.disabled = False


def build_compare_tab(server: viser.ViserServer, tab: Any, *, sessions_dir: Path) -> ComparePanel:
    """Fill the Compare ``tab`` (entered here) and return its panel."""
    with tab:
        return ComparePanel(server, sessions_dir=sessions_dir)
