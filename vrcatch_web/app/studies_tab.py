"""The panel's Studies tab: choose a study, run it in a background thread, see its plot and table.

:func:`build_studies_tab` fills a viser tab created by the app.  The study runs through
:func:`vrcatch_web.studies.run_study` (resumable: points already under ``out_dir/points`` are
reused), with a progress bar; when it finishes the tab shows the PNG plot it wrote and its
results as a Markdown table.  A study that has been run before is shown as soon as it is
selected.  The returned :class:`StudiesPanel` exposes the handles and actions for tests.
"""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Any

import numpy as np
import viser

from vrcatch_web import studies
from vrcatch_web.app.markup import boxed

#: the "quick" size: a few values per sweep, 2 seeds, 300 throws (a minute or less)
QUICK_OPTIONS: dict[str, dict[str, Any]] = {
    "min-demos": {"ns": [5, 20, 50, 100], "throws": 300},
    "sampling": {"sizes": [10, 30], "pool": 150, "throws": 300, "candidates": 100},
    "variable-start": {"ns": [50, 200], "throws": 300},
    "sphere": {"detection_radii": [0.03, 0.05, 0.1], "throws": 300},
    "ceiling": {"n": 50, "throws": 300, "delays": [0.0, 0.2, 0.4]},
}
QUICK_SEEDS = 2


def _read_png(path: Path) -> np.ndarray:
    """(H, W, 3) uint8 pixels of a PNG file."""
    import matplotlib.image

    pixels = matplotlib.image.imread(str(path))
    if pixels.dtype != np.uint8:
        pixels = np.clip(pixels * 255.0 + 0.5, 0, 255).astype(np.uint8)
    return np.ascontiguousarray(pixels[..., :3])


#: the plot's size in the panel (inches at PANEL_DPI): about the panel's width, 1:1 pixels
PANEL_FIGURE_SIZE, PANEL_DPI = (3.7, 3.1), 100
#: what the smallest-N findings are called in the panel
_SMALLEST_LABELS = {
    "smallest_n_wilson_low_90": "smallest N whose Wilson 95 % lower bound reaches 90 %",
    "smallest_n_mean_90": "smallest N whose mean coverage reaches 90 %",
}


def _smallest_text(value: Any, tried: list[Any]) -> str:
    """A smallest-N finding in words: the N, or "not reached within N = ..." (never ``None``)."""
    if value is not None:
        return f"**{value}**"
    within = ", ".join(f"{n:,}" for n in tried) if tried else "the values run"
    return f"not reached within N = {within}"


def summary_markdown(summary: dict[str, Any]) -> str:
    """A study summary as a Markdown table (plus its headline findings), in words."""
    header, rows = studies.table_rows(summary)
    lines = [f"**{summary.get('title', summary.get('study', ''))}** ({summary.get('seeds')} seeds)"]
    from vrcatch_web.reproduce import _markdown_table

    lines.append("")
    lines.append(boxed(_markdown_table(header, rows), scroll=True, small=True))  # never clipped
    data = summary.get("rows", [])
    for key, value in summary.items():
        if not key.startswith("smallest"):
            continue
        label = _SMALLEST_LABELS.get(key, key.replace("_", " "))
        lines.append("")
        if isinstance(value, dict):  # per strategy (the sampling study)
            parts = []
            for strategy, v in value.items():
                tried = sorted({r["n"] for r in data if r.get("strategy") == strategy})
                parts.append(f"{strategy}: {_smallest_text(v, tried)}")
            lines.append(f"{label}: " + "; ".join(parts))
        else:
            tried = sorted({r["n"] for r in data if "n" in r})
            lines.append(f"{label}: {_smallest_text(value, tried)}")
    return "\n".join(lines)


def panel_plot(name: str, summary: dict[str, Any]) -> np.ndarray:
    """Study ``name``'s plot drawn at the panel's width (:data:`PANEL_FIGURE_SIZE`), as pixels."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"{name}.png"
        with studies.figure_size(PANEL_FIGURE_SIZE, PANEL_DPI):
            studies.STUDIES[name].plot(summary, path)
        return _read_png(path)


class StudiesPanel:
    """The Studies tab's widgets and actions (see :func:`build_studies_tab`)."""

    def __init__(self, server: viser.ViserServer, *, out_dir: Path) -> None:
        self.server = server
        self.out_dir = Path(out_dir)
        self.error: str | None = None
        self.last_summary: dict[str, Any] | None = None
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._start_lock = threading.Lock()
        self._build()

    def _build(self) -> None:
        gui = self.server.gui
        names = tuple(studies.STUDIES)
        self.study = gui.add_dropdown("Study", names, initial_value=names[0])
        self.quick = gui.add_checkbox(
            "Quick size", True, hint="a small grid (about a minute); off: the full study"
        )
        self.seeds = gui.add_number("Seeds", QUICK_SEEDS, min=1, max=100, step=1)
        self.jobs = gui.add_number("Processes", 1, min=1, max=64, step=1)
        self.run_button = gui.add_button("Run study", icon="player-play", color="green")
        self.stop_button = gui.add_button("Stop", icon="player-stop", color="red", disabled=True)
        self.progress = gui.add_progress_bar(0.0)
        self.status = gui.add_markdown("Choose a study and press Run.")
        self.image = gui.add_image(np.full((8, 8, 3), 255, np.uint8), label=None, format="png")
        self.table = gui.add_markdown("")
        self.run_button.on_click(lambda _: self.start())
        self.stop_button.on_click(lambda _: self._stop.set())
        self.study.on_update(lambda _: self._on_choice())
        self.quick.on_update(lambda _: self._on_choice())
        self._on_choice()

    # ----------------------------------------------------------------------- actions
    def _on_choice(self) -> None:
        study = studies.STUDIES[self.study.value]
        if not self.running:
            self.seeds.value = QUICK_SEEDS if self.quick.value else study.default_seeds
        self.show(self.study.value)

    def _out(self, name: str) -> Path:
        return self.out_dir / ("quick" if self.quick.value else "full") / name

    def show(self, name: str, folder: Path | None = None) -> bool:
        """Show the stored result of study ``name`` (if it has been run) from ``folder`` (the
        one the Quick size box names, unless given); True if shown."""
        folder = self._out(name) if folder is None else folder
        json_path, png_path = folder / f"{name}.json", folder / f"{name}.png"
        if not json_path.exists() or not png_path.exists():
            self.table.content = f"*{studies.STUDIES[name].description}* -- not run yet."
            return False
        import json

        try:
            summary = json.loads(json_path.read_text())
            if not isinstance(summary, dict) or not isinstance(summary.get("rows"), list):
                raise ValueError("not a study summary (no list of rows)")
            self.image.image = panel_plot(name, studies.plottable(summary))
            table = summary_markdown(summary)
        except Exception as exc:  # a file from elsewhere must not stop the app or the tab
            self.table.content = (
                f"Cannot read the stored result in {folder}: {type(exc).__name__}: {exc}"
            )
            return False
        self.last_summary = summary
        self.table.content = table
        return True

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def start(self) -> threading.Thread | None:
        """Run the selected study in a background thread (None if one is already running)."""
        with self._start_lock:  # two quick clicks must not start two runs
            return self._start_unlocked()

    def _start_unlocked(self) -> threading.Thread | None:
        """The body of :meth:`start`, called with the start lock held."""
        if self.running:
            return None
        name = self.study.value
        options = dict(QUICK_OPTIONS[name]) if self.quick.value else {}
        seeds, jobs = int(self.seeds.value), int(self.jobs.value)
        out = self._out(name)
        self._stop.clear()
        self.error = None
        self.run_button.disabled = True
        self.stop_button.disabled = False
        # the study and the size are the run's until it ends (the folder it shows then)
        self.study.disabled = self.quick.disabled = True
        self.progress.value = 0.0
        self.status.content = f"Running **{name}** ({seeds} seeds, {jobs} process(es))..."
        self._thread = threading.Thread(
            target=self._run, args=(name, out, seeds, jobs, options), daemon=True,
            name=f"study-{name}",
        )  # fmt: skip
        self._thread.start()
        return self._thread

    def _run(self, name: str, out: Path, seeds: int, jobs: int, options: dict) -> None:
        def on_progress(done: int, total: int, _point: Any) -> None:
            self.progress.value = 100.0 * done / total if total else 100.0
            self.status.content = f"Running **{name}**: {done} of {total} points"

        def on_streams(done: int, total: int) -> None:
            self.progress.value = 100.0 * done / total if total else 100.0
            self.status.content = (
                f"Running **{name}**: GP-variance streams, {done} of {total} seeds first"
            )

        try:
            result = studies.run_study(
                name, out, seeds=seeds, jobs=jobs, options=options,
                on_progress=on_progress, should_stop=self._stop.is_set, on_streams=on_streams,
            )  # fmt: skip
        except InterruptedError as exc:
            self.status.content = f"Stopped: {exc} (press Run to resume)."
        except Exception as exc:  # shown in the panel, not lost in a thread
            self.error = f"{type(exc).__name__}: {exc}"
            self.status.content = f"**Error**: {self.error}"
        else:
            self.progress.value = 100.0
            self.status.content = (
                f"Done: {result.computed} points computed, {result.reused} reused, "
                f"{result.seconds:.1f} s.  Files in `{out}`."
                + "".join(f"  \n{why}" for why in result.not_reused[:5])
            )
            self.show(name, out)
        finally:
            self.run_button.disabled = False
            self.stop_button.disabled = True
            self.study.disabled = self.quick.disabled = False


def build_studies_tab(server: viser.ViserServer, tab: Any, *, out_dir: Path) -> StudiesPanel:
    """Fill the Studies ``tab`` (entered here: the caller passes it, not entered) and return its
    panel."""
    with tab:
        return StudiesPanel(server, out_dir=out_dir)
