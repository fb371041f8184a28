"""The panel's Train tab: pick sessions, train the network in a background thread, watch E fall,
read the results in the paper's terms, save and load model files.

:func:`build_train_tab` fills a viser tab created by the app; the loaded (or freshly trained)
model is handed to ``on_model_loaded`` (the app lets it drive the robot in autonomous mode).
The returned :class:`TrainPanel` exposes the handles and actions so tests can drive the tab
server-side.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import viser

from vrcatch_web import learners, learning
from vrcatch_web.app.session_boxes import chosen_sessions, refresh_session_boxes, session_label
from vrcatch_web.learning import Dataset, TrainedModel, TrainProgress, TrainSettings

_NO_MODELS = "(no model files)"
_PLOT_PERIOD = 0.2  # seconds between live updates of the loss curve and the progress bar
_TAB_FIELDS = ("Trials", "Test sets", None)  # the fields the split comes from (test size: 100)


class TrainPanel:
    """The Train tab's widgets and actions (see :func:`build_train_tab`)."""

    def __init__(
        self,
        server: viser.ViserServer,
        *,
        sessions_dir: Path,
        models_dir: Path,
        on_model_loaded: Callable[[TrainedModel], None],
        scenario: Any | None = None,
    ) -> None:
        self.server = server
        self.sessions_dir = Path(sessions_dir)
        self.models_dir = Path(models_dir)
        self.on_model_loaded = on_model_loaded
        self.scenario = scenario
        self.model: TrainedModel | None = None
        self.error: str | None = None
        self.session_boxes: dict[str, viser.GuiCheckboxHandle] = {}
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._start_lock = threading.Lock()
        self._lock = threading.Lock()
        self._build()

    # ----------------------------------------------------------------------- layout
    def _build(self) -> None:
        gui = self.server.gui
        self.sessions_folder = gui.add_folder("Sessions")
        self.refresh_button = gui.add_button("Refresh sessions and models", icon="refresh")
        self.refresh_button.on_click(lambda _: self.refresh())
        with gui.add_folder("Settings"):
            self.learner = gui.add_dropdown(
                "Learner",
                learners.LEARNERS,
                initial_value="paper",
                hint="paper: the 3-8-3 network with the settings below; the others "
                "(vrcatch_web.learners) use their own training and only Trials and Seed",
            )
            self.trials = gui.add_number(
                "Trials", 100, min=1, step=1, hint="learning set size; sets Max NI to the paper's"
            )
            self.test_sets = gui.add_number("Test sets", 5, min=0, step=1, hint="of 100 each")
            self.learning_rate = gui.add_number(
                "Learning rate", learning.PAPER_LEARNING_RATE, min=1e-4, step=0.01
            )
            self.mode = gui.add_dropdown("Mode", ("faithful", "fast"), initial_value="faithful")
            self.ni_unit = gui.add_dropdown(
                "NI unit",
                learning.NI_UNITS,
                initial_value=learning.DEFAULT_NI_UNIT,
                hint="faithful: what one NI counts -- a per-pattern update (presentation), a "
                "pass of them over the learning set (epoch), a full-batch gradient step on E "
                "(batch)",
            )
            self.max_iterations = gui.add_number(
                "Max NI",
                learning.paper_iterations(100),
                min=1,
                step=1000,
                hint="faithful: in NI units (the paper's: 86,000 for 100 trials, 137,000 for 50)",
            )
            self.trials.on_update(lambda _: self._follow_trials())
            self.seed = gui.add_number("Seed", 0, min=0, step=1)
        self.start_button = gui.add_button("Start", icon="player-play", color="green")
        self.stop_button = gui.add_button("Stop", icon="player-stop", color="red", disabled=True)
        self.start_button.on_click(lambda _: self.start_training())
        self.stop_button.on_click(lambda _: self.stop_training())
        self.progress = gui.add_progress_bar(0.0)
        self.status = gui.add_markdown("Choose sessions, then Start.")
        self.loss_plot = gui.add_uplot(
            data=(np.array([0.0, 1.0]), np.array([1.0, 1.0])),
            series=({"label": "NI"}, {"label": "E", "stroke": "#e8590c", "width": 2}),
            title="E on the learning set",
            scales={"x": {"time": False}, "y": {"distr": 3}},
            aspect=1.6,
        )
        self.results = gui.add_markdown("")
        with gui.add_folder("Model files"):
            self.model_name = gui.add_text("Name", "model")
            self.save_button = gui.add_button("Save model", icon="device-floppy", disabled=True)
            self.model_files = gui.add_dropdown("File", (_NO_MODELS,))
            self.load_button = gui.add_button("Load model", icon="upload")
        self.save_button.on_click(lambda _: self._guard(self.save_model))
        self.load_button.on_click(
            lambda _: self._guard(lambda: self.load_model(self.model_files.value))
        )
        self.refresh()

    def _follow_trials(self) -> None:
        """Max NI follows the paper's NI for the number of trials (as ``train`` and
        ``reproduce`` do); the field can be edited afterwards.

        An edit of Max NI that reached the server after the Trials edit wins.  viser stores
        each value as it arrives, with its time, but runs this callback later, in its thread
        pool: without the check, Trials then Max NI typed in quick succession left the server
        at the paper's NI while the field still showed the operator's number."""
        if self.max_iterations.update_timestamp > self.trials.update_timestamp:
            return
        trials = self.trials.value
        if isinstance(trials, (int, float)) and trials >= 1 and int(trials) == trials:
            self.max_iterations.value = learning.paper_iterations(int(trials))

    def refresh(self) -> None:
        """Re-read the sessions folder (one checkbox per session) and the models folder."""
        with self._lock:
            self.session_boxes = refresh_session_boxes(
                self.server.gui, self.sessions_folder, self.sessions_dir, self.session_boxes
            )
            files = (
                sorted(p.name for p in self.models_dir.glob("*.json"))
                if self.models_dir.is_dir()
                else []
            )
            self.model_files.options = tuple(files) or (_NO_MODELS,)

    def show_session_count(self, name: str, throws: int) -> None:
        """Show that session ``name`` (the one being recorded) now holds ``throws`` throws: its
        checkbox's label is updated in place (ticked or not, nothing moves), or, for a session
        not listed yet, the sessions are listed again."""
        with self._lock:
            box = self.session_boxes.get(name)
            if box is not None:
                box.label = session_label(name, f"{throws} throws")
                return
        self.refresh()

    # ----------------------------------------------------------------------- training
    def chosen_sessions(self) -> list[str]:
        return chosen_sessions(self.session_boxes)

    def start_training(self) -> None:
        """Start training on the chosen sessions in a background thread (no-op while running)."""
        with self._start_lock:  # two quick clicks must not start two runs
            return self._start_training_unlocked()

    def _start_training_unlocked(self) -> None:
        """The body of :meth:`start_training`, called with the start lock held."""
        if self._thread is not None and self._thread.is_alive():
            return
        names = self.chosen_sessions()
        self.error = None
        if not names:
            self._say("**choose at least one session**")
            return
        try:
            settings = TrainSettings(
                mode=self.mode.value,
                learning_rate=float(self.learning_rate.value),
                max_iterations=int(self.max_iterations.value)
                if self.mode.value == "faithful"
                else None,
                seed=int(self.seed.value),
                ni_unit=self.ni_unit.value,
            )
        except ValueError as exc:
            self._fail(str(exc))
            return
        self._stop.clear()
        self.start_button.disabled = True
        self.stop_button.disabled = False
        self.progress.value = 0.0
        self.progress.animated = True
        self._say(f"loading {', '.join(names)} ...")
        self._thread = threading.Thread(
            target=self._run, args=(names, settings), name="train-tab", daemon=True
        )
        self._thread.start()

    def stop_training(self) -> None:
        """Ask the running training to stop; it keeps the weights reached so far."""
        self._stop.set()

    def wait(self, timeout: float | None = None) -> bool:
        """Wait for the training thread; True when none is running any more."""
        if self._thread is not None:
            self._thread.join(timeout)
            return not self._thread.is_alive()
        return True

    def _run(self, names: list[str], settings: TrainSettings) -> None:
        try:
            dataset = Dataset.from_sessions(names, sessions_dir=self.sessions_dir)
            trials = int(self.trials.value)
            try:
                split = dataset.split(
                    trials, n_test_sets=int(self.test_sets.value), seed=settings.seed
                )
            except learning.NotEnoughCatchesError as exc:
                raise learning.split_advice(exc, trials, 100, _TAB_FIELDS) from None
            scaling = learning.domains_for(dataset, self.scenario)
            if self.learner.value != "paper":
                self._fit_learner(self.learner.value, names, dataset, split, scaling, settings)
                return
            how = f"faithful, NI unit {settings.ni_unit}" if settings.mode == "faithful" else "fast"
            self._say(f"training ({how}) on {split.learn.size} of {len(dataset)} catches ...")
            model = learning.train(
                dataset,
                split,
                scaling,
                settings,
                progress=self._live_progress(settings.ni_description),
                should_stop=self._stop.is_set,
            )
        except Exception as exc:  # shown in the panel; the thread must not die silently
            self._fail(str(exc))
        else:
            m = model.metrics
            self.progress.value = 100.0
            if m.history_ni:
                self.loss_plot.data = (np.asarray(m.history_ni, float), np.asarray(m.history_e))
            self.results.content = model.summary_markdown()
            self.save_button.disabled = False
            self.model_name.value = (
                f"{names[0]}-{settings.mode}-n{split.learn.size}-s{settings.seed}"
            )
            self._say(
                f"done: {m.stop_reason}, E = {m.error:.4f}, "
                f"NI = {m.iterations:,} {model.ni_description}"
            )
            self._use(model)
        finally:
            self.progress.animated = False
            self.start_button.disabled = False
            self.stop_button.disabled = True

    def _fit_learner(
        self,
        name: str,
        names: list[str],
        dataset: Dataset,
        split: learning.Split,
        scaling: learning.Scaling,
        settings: TrainSettings,
    ) -> None:
        """Train another learner of :mod:`vrcatch_web.learners` and use it (in the thread); the
        networks trained by back-propagation (wide, ensemble) show their progress as the
        paper's network does."""
        self._say(f"training {learners.LEARNER_LABELS[name]} on {split.learn.size} catches ...")
        # the learners train with the default settings (hidden and NI aside): their NI unit
        unit = TrainSettings().ni_description
        if name == "ensemble":
            unit += f", {learners.ENSEMBLE_MEMBERS} members in turn"
        model = learners.fit(
            name,
            dataset,
            split,
            scaling,
            settings.seed,
            progress=self._live_progress(unit),
            should_stop=self._stop.is_set,
        )
        self.progress.value = 100.0
        self.results.content = model.summary_markdown()
        self.save_button.disabled = False
        self.model_name.value = f"{names[0]}-{name}-n{split.learn.size}-s{settings.seed}"
        self._say(f"done: {learners.LEARNER_LABELS[name]}")
        self._use(model)

    def _live_progress(self, unit: str) -> Callable[[TrainProgress], None]:
        """A ``progress`` callback for one run: every report kept for the E plot, the bar, the
        plot and the status line (NI counted in ``unit``) updated at most every
        ``_PLOT_PERIOD`` seconds (a report can come every few microseconds)."""
        history_ni: list[float] = []
        history_e: list[float] = []
        last = [0.0]

        def progress(p: TrainProgress) -> None:
            history_ni.append(p.iterations)
            history_e.append(p.error)
            now = time.perf_counter()
            if now - last[0] >= _PLOT_PERIOD:
                last[0] = now
                self._show_progress(p, history_ni, history_e, unit)

        return progress

    def _show_progress(self, p: TrainProgress, ni: list[float], e: list[float], unit: str) -> None:
        self.progress.value = round(100.0 * p.fraction, 1)
        if len(ni) >= 2:
            keep = np.unique(np.linspace(0, len(ni) - 1, min(len(ni), 500)).round().astype(int))
            self.loss_plot.data = (np.asarray(ni, float)[keep], np.asarray(e)[keep])
        self._say(
            f"NI {p.iterations:,} / {p.max_iterations:,} {unit}: E = {p.error:.4f}, "
            f"EQMA = {p.eqma:.4f}"
        )

    # ----------------------------------------------------------------------- model files
    def save_model(self) -> Path:
        """Save the current model as ``models_dir/<Name>.json``."""
        if self.model is None:
            raise ValueError("no model to save: train or load one first")
        name = self.model_name.value.strip().removesuffix(".json")
        if not name or "/" in name or "\\" in name or name.startswith("."):
            raise ValueError(f"model name {name!r}: use a plain file name")
        path = self.model.save(self.models_dir / f"{name}.json")
        self.refresh()
        self._say(f"saved {path}")
        return path

    def load_model(self, file_name: str) -> TrainedModel:
        """Load ``models_dir/<file_name>`` and hand it to ``on_model_loaded``."""
        if file_name == _NO_MODELS or Path(file_name).name != file_name:
            raise ValueError(f"model file {file_name!r}: choose a file from the list")
        model = learners.load(self.models_dir / file_name)  # any learner's model file
        self.results.content = model.summary_markdown()
        self._say(f"loaded {file_name}")
        self._use(model)
        return model

    def _use(self, model: TrainedModel) -> None:
        self.model = model
        self.save_button.disabled = False
        self.on_model_loaded(model)

    # ----------------------------------------------------------------------- messages
    def _guard(self, action: Callable[[], Any]) -> None:
        try:
            action()
        except (ValueError, OSError, ImportError) as exc:  # (a GP file without scikit-learn)
            self._fail(str(exc))

    def _say(self, text: str) -> None:
        self.status.content = text

    def _fail(self, text: str) -> None:
        self.error = text
        self.status.content = f"**error:** {text}"


def build_train_tab(
    server: viser.ViserServer,
    tab: Any,
    *,
    sessions_dir: Path,
    models_dir: Path,
    on_model_loaded: Callable[[TrainedModel], None],
    scenario: Any | None = None,
) -> TrainPanel:
    """Fill the Train ``tab`` (entered here: the caller passes it, not entered).

    ``scenario`` overrides the domains used for scaling (default: the sessions' own scenario).
    """
    with tab:
        return TrainPanel(
            server,
            sessions_dir=sessions_dir,
            models_dir=models_dir,
            on_model_loaded=on_model_loaded,
            scenario=scenario,
        )
