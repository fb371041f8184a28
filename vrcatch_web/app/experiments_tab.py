"""The panel's Experiments tab: run the paper's Experiment 1 or 2 on the loaded model.

:func:`build_experiments_tab` fills a viser tab created by the app.  A run happens in a
background thread (batched, :mod:`vrcatch_web.experiments`) with a progress bar; the results
appear as a table (Markdown, beside the paper's numbers), a coverage-per-set plot (matplotlib
PNG) and, in the 3D view under ``/experiments``, the throws' trajectories coloured by outcome
(green caught, red missed, grey unreachable) with the network's targets as points.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from vrcatch_web import experiments, reproduce, world
from vrcatch_web.app.markup import boxed
from vrcatch_web.experiments import AutonomousResult

#: outcome -> RGB colour in the scene
COLOURS = {"caught": (40, 180, 60), "missed": (220, 50, 40), "unreachable": (150, 150, 150)}
#: trajectories drawn at most, evenly chosen among the throws (software WebGL stays responsive)
MAX_DRAWN = 200
#: points per drawn trajectory
SAMPLES = 12
#: the coverage chart's size in the panel (inches at 100 dpi: about the panel's width)
CHART_SIZE = (3.7, 2.9)


def drawn_indices(n: int) -> np.ndarray:
    """Which of ``n`` throws are drawn: all up to :data:`MAX_DRAWN`, else evenly spaced."""
    if n <= MAX_DRAWN:
        return np.arange(n)
    return np.unique(np.linspace(0, n - 1, MAX_DRAWN).round().astype(int))


def trajectory_segments(result: AutonomousResult, scenario: world.Scenario, samples: int = SAMPLES):
    """Line segments (M, 2, 3) and colours (M, 2, 3) of the drawn throws' flights
    (:func:`drawn_indices`), up to the catch or the landing, coloured by outcome."""
    index = drawn_indices(len(result))
    n = index.size
    start, velocity = result.start[index], result.velocity[index]
    t_end = world.landing_time(start, velocity, scenario)
    t_end = np.where(result.caught[index], result.catch_time[index], t_end)
    frac = np.linspace(0.0, 1.0, samples)
    times = t_end[:, None] * frac[None, :]  # (n, S)
    g = scenario.gravity
    pts = start[:, None] + velocity[:, None] * times[..., None] + 0.5 * g * times[..., None] ** 2
    segs = np.stack([pts[:, :-1], pts[:, 1:]], axis=2).reshape(-1, 2, 3)
    outcomes = result.outcomes[index]
    rgb = np.array([COLOURS[o] for o in outcomes], dtype=np.uint8)
    colours = np.repeat(rgb[:, None, None, :], samples - 1, axis=1)
    colours = np.broadcast_to(colours, (n, samples - 1, 2, 3)).reshape(-1, 2, 3)
    return segs, colours


class ExperimentsPanel:
    """The Experiments tab's widgets and actions (tests drive it server-side)."""

    def __init__(
        self,
        server: Any,
        *,
        get_model: Callable[[], Any | None],
        scenario: world.Scenario,
        draw_throws: Callable[..., Any] | None = None,
        sessions_dir: Path = Path("sessions"),
    ) -> None:
        self.server = server
        self.get_model = get_model
        self.scenario = scenario
        self.draw_throws = draw_throws
        self.sessions_dir = Path(sessions_dir)
        self.results: dict[str, Any] = {}
        self.error: str | None = None
        self._thread: threading.Thread | None = None
        self._start_lock = threading.Lock()
        self._stop = threading.Event()
        self._build()

    def _build(self) -> None:
        gui = self.server.gui
        gui.add_markdown(
            "Replay the paper's experiments with the loaded model (the robot alone, no kinematic "
            "constraints).  **Experiment 1**: the learning and test sets.  **Experiment 2**: new "
            "random throws."
        )
        self.workspace = gui.add_dropdown(
            "Workspace", experiments.WORKSPACES, initial_value=experiments.DEFAULT_WORKSPACE
        )
        self.outside = gui.add_dropdown(
            "Outside", experiments.OUTSIDE_MODES, initial_value=experiments.DEFAULT_OUTSIDE
        )
        gui.add_markdown(
            "<small>**Workspace**: what decides *reachable* (the arm's joint limits, or the "
            "paper's torus).  **Outside**: a prediction outside it sends the gripper to the "
            "nearest reachable point (*project*) or counts as a miss (*miss*).  Every reading "
            "is computed and shown side by side; the chosen one is drawn.</small>"
        )
        self.n_throws = gui.add_number("Exp. 2 throws", 1000, min=10, max=20000, step=10)
        self.seed = gui.add_number("Exp. 2 seed", 2, min=0, max=2**31 - 1, step=1)
        self.run1 = gui.add_button("Run Experiment 1", icon="player-play")
        self.run2 = gui.add_button("Run Experiment 2", icon="player-play")
        self.stop_button = gui.add_button(
            "Stop", icon="player-stop", color="red", disabled=True,
            hint="stop after the reading being computed (each reading is one batch)",
        )  # fmt: skip
        self.show_paths = gui.add_checkbox("Show throws in 3D", True)
        self.progress = gui.add_progress_bar(0.0)
        self.status = gui.add_markdown("No experiment run yet.")
        self.plot = gui.add_image(np.full((10, 10, 3), 255, np.uint8), label=None, format="png")
        self.table = gui.add_markdown("")
        self.plot.visible = False
        self.run1.on_click(lambda _: self.start(1))
        self.run2.on_click(lambda _: self.start(2))
        self.stop_button.on_click(lambda _: self._stop.set())
        self.show_paths.on_update(lambda _: self._set_paths_visible(self.show_paths.value))

    # ------------------------------------------------------------------ actions
    def start(self, which: int) -> bool:
        """Run Experiment ``which`` (1 or 2) in a background thread; False if one is running."""
        with self._start_lock:  # two quick clicks must not start two runs
            return self._start_unlocked(which)

    def _start_unlocked(self, which: int) -> bool:
        """The body of :meth:`start`, called with the start lock held."""
        if self._thread is not None and self._thread.is_alive():
            return False
        self._thread = threading.Thread(target=self.run, args=(which,), daemon=True)
        self._thread.start()
        return True

    def wait(self, timeout: float = 60.0) -> None:
        """Block until the running experiment is done (tests)."""
        if self._thread is not None:
            self._thread.join(timeout)

    def run(self, which: int) -> None:
        """Run Experiment ``which`` now (in the calling thread) and show the results."""
        self.error = None
        self._stop.clear()
        self.run1.disabled = self.run2.disabled = True
        self.stop_button.disabled = False
        self.progress.value = 0.0
        self.progress.animated = True
        try:
            model = self.get_model()
            if model is None:
                raise ValueError("no model loaded: train or load one in the Train tab")
            if which == 1:
                self._experiment1(model)
            else:
                self._experiment2(model)
            self.progress.value = 100.0
        except InterruptedError as exc:  # Stop: nothing of the run is shown as its result
            self.status.content = f"Stopped: {exc}."
        except Exception as exc:  # shown in the panel, the server keeps running
            self.error = str(exc)
            self.status.content = f"**Error:** {exc}"
        finally:
            self.progress.animated = False
            self.run1.disabled = self.run2.disabled = False
            self.stop_button.disabled = True

    def _stopped_before(self, name: str, done: int, total: int) -> None:
        """``InterruptedError`` when Stop was pressed (asked between readings)."""
        if self._stop.is_set():
            raise InterruptedError(f"{name} after {done} of its {total} readings")

    def _set_progress(self, fraction: float) -> None:
        self.progress.value = float(np.clip(100.0 * fraction, 0.0, 100.0))

    def _trials(self, model: Any) -> int:
        return len(model.split.learn)

    def _experiment1(self, model: Any) -> None:
        from vrcatch_web.learning import Dataset

        names = [s["name"] for s in model.provenance.get("sessions", [])]
        if not names:
            raise ValueError("the model does not say which sessions it was trained on")
        self.status.content = f"Experiment 1: replaying the sets of {', '.join(names)} ..."
        dataset = Dataset.from_sessions(
            names, sessions_dir=self.sessions_dir, include_start=model.n_inputs == 6
        )
        self._set_progress(0.2)
        by_reading = {}
        readings = self._readings()
        for i, (workspace, outside) in enumerate(readings):
            self._stopped_before("Experiment 1", i, len(readings))
            by_reading[(workspace, outside)] = experiments.experiment1(
                model,
                dataset,
                self.scenario,
                workspace=workspace,
                outside=outside,
                sessions_dir=self.sessions_dir,
            )
            self._set_progress(0.2 + 0.7 * (i + 1) / len(self._readings()))
        rows = by_reading[self._reading()]
        study = self._study(model, rows=rows)
        self.results["experiment1"] = rows
        self.results["experiment1_by_reading"] = by_reading
        r1, _ = reproduce.study_tables(study)
        header = ["reading", *(r.set for r in rows)]
        side = [
            [self._label(key), *(reproduce._pct(r.coverage) for r in part)]
            for key, part in by_reading.items()
        ]
        self.table.content = self._tables(
            reproduce._markdown_table(reproduce.TABLE1_HEADER, r1),
            "**Coverage, every reading**",
            reproduce._markdown_table(header, side),
        )
        self.status.content = (
            f"Experiment 1 done ({self._trials(model)} trials, reading "
            f"{' / '.join(self._reading())})."
        )
        self._show_plot(study)
        merged = _concat([r.result for r in rows if r.result is not None])
        self._draw(merged)

    def _experiment2(self, model: Any) -> None:
        n = int(self.n_throws.value)
        self.status.content = f"Experiment 2: {n} new random throws ..."
        exclude = self._demonstrated_velocities(model)
        by_reading = {}
        readings = self._readings()
        for i, (workspace, outside) in enumerate(readings):
            self._stopped_before("Experiment 2", i, len(readings))
            self.status.content = (
                f"Experiment 2: {n} new random throws, reading {i + 1} of {len(readings)} "
                f"({' / '.join((workspace, outside))}) ..."
            )
            by_reading[(workspace, outside)] = experiments.experiment2(
                model,
                self.scenario,
                n=n,
                seed=int(self.seed.value) + experiments.EXPERIMENT2_SEED_OFFSET,
                exclude=exclude,
                workspace=workspace,
                outside=outside,
            )
            self._set_progress((i + 1) / len(self._readings()))
        exp2 = by_reading[self._reading()]
        self.results["experiment2"] = exp2
        self.results["experiment2_by_reading"] = by_reading
        study = self._study(model, exp2=exp2)
        _, r2 = reproduce.study_tables(study)
        header = ["reading", "grasps", "cov.", "unr. traj.", "unr. pred.", "cov. pred."]
        side = [
            [self._label(key), str(e.grasps), reproduce._pct(e.coverage), str(e.unreachable),
             str(e.unreachable_prediction), reproduce._pct(e.coverage_prediction_reading)]
            for key, e in by_reading.items()
        ]  # fmt: skip
        self.table.content = self._tables(
            reproduce._markdown_table(reproduce.TABLE2_HEADER, r2),
            "**Every reading** (unr. traj.: the trajectory never enters the workspace; "
            "unr. pred.: the prediction is outside it)",
            reproduce._markdown_table(header, side),
        )
        self.status.content = (
            f"Experiment 2 done ({self._trials(model)} trials, reading "
            f"{' / '.join(self._reading())})."
        )
        self._show_plot(study)
        if exp2.result is not None:
            self._draw(exp2.result)

    def _reading(self) -> tuple[str, str]:
        """The (workspace, outside) reading chosen in the panel."""
        return str(self.workspace.value), str(self.outside.value)

    def _readings(self) -> list[tuple[str, str]]:
        """Every reading, the chosen one first."""
        chosen = self._reading()
        every = [(w, o) for w in experiments.WORKSPACES for o in experiments.OUTSIDE_MODES]
        return [chosen, *(r for r in every if r != chosen)]

    @staticmethod
    def _label(reading: tuple[str, str]) -> str:
        """A reading's short name ("JL / proj"): the side-by-side table fits the panel."""
        return reproduce._short_label(f"{reading[0]} / {reading[1]}")

    def _tables(self, shown: str, caption: str, side: str) -> str:
        """The chosen reading's table and the every-reading one, each at a small font in a box
        that scrolls sideways rather than being clipped by the panel."""
        return (
            f"**Reading shown: {' / '.join(self._reading())}**\n\n"
            + boxed(shown, scroll=True, small=True)
            + f"\n\n{caption}\n\n"
            + boxed(side, scroll=True, small=True)
        )

    def _demonstrated_velocities(self, model: Any) -> np.ndarray | None:
        """Every launch velocity of the sessions the model learned from (caught or not), so
        Experiment 2's "new random throws" are new; None when the sessions are not here."""
        from vrcatch_web import sessions

        velocities = []
        for entry in model.provenance.get("sessions", []):
            try:
                session = sessions.load_session(str(entry["name"]), sessions_dir=self.sessions_dir)
            except (ValueError, KeyError, OSError):  # SessionError is a ValueError
                continue
            velocities.extend(record.velocity for record in session.throws)
        return np.array(velocities, dtype=float).reshape(-1, 3) if velocities else None

    def _study(self, model: Any, rows: list | None = None, exp2: Any | None = None) -> dict:
        rows = rows if rows is not None else self.results.get("experiment1")
        exp2 = exp2 if exp2 is not None else self.results.get("experiment2")
        empty = {"throws": 0, "grasps": 0, "unreachable": 0, "coverage": float("nan")}
        return {
            "trials": self._trials(model),
            "experiment1": [r.to_dict() for r in rows] if rows else [],
            "experiment2": exp2.to_dict() if exp2 is not None else empty,
        }

    def _show_plot(self, study: dict) -> None:
        if not study["experiment1"]:
            study = {**study, "experiment1": []}
        import matplotlib.pyplot as plt

        fig = reproduce.coverage_figure([study], width=CHART_SIZE[0], height=CHART_SIZE[1])
        fig.canvas.draw()
        image = np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
        plt.close(fig)
        self.plot.image = image
        self.plot.visible = True

    def _draw(self, result: AutonomousResult) -> None:
        segs, colours = trajectory_segments(result, self.scenario)
        scene = self.server.scene
        self._paths = scene.add_line_segments(
            "/experiments/trajectories", segs, colours, thickness=0.004
        )
        index = drawn_indices(len(result))
        rgb = np.array([COLOURS[o] for o in result.outcomes[index]], dtype=np.uint8)
        target = np.nan_to_num(result.target[index])
        self._targets = scene.add_point_cloud(
            "/experiments/targets", target.astype(np.float32), rgb, point_size=0.02
        )
        self._set_paths_visible(self.show_paths.value)
        if self.draw_throws is not None:
            self.draw_throws(result)

    def _set_paths_visible(self, visible: bool) -> None:
        for name in ("_paths", "_targets"):
            handle = getattr(self, name, None)
            if handle is not None:
                handle.visible = bool(visible)


def _concat(results: list[AutonomousResult]) -> AutonomousResult:
    fields = AutonomousResult.__dataclass_fields__
    return AutonomousResult(*(np.concatenate([getattr(r, f) for r in results]) for f in fields))


def build_experiments_tab(
    server: Any,
    tab: Any,
    *,
    get_model: Callable[[], Any | None],
    scenario: world.Scenario,
    draw_throws: Callable[..., Any] | None = None,
    sessions_dir: Path = Path("sessions"),
) -> ExperimentsPanel:
    """Fill the Experiments ``tab`` (entered here: the caller passes it, not entered).

    ``get_model`` returns the loaded :class:`~vrcatch_web.learning.TrainedModel` (or None);
    ``draw_throws(result)``, if given, is called with each run's
    :class:`~vrcatch_web.experiments.AutonomousResult` after the tab has drawn it under
    ``/experiments``; ``sessions_dir`` is where Experiment 1 finds the model's sessions.
    """
    with tab:
        return ExperimentsPanel(
            server,
            get_model=get_model,
            scenario=scenario,
            draw_throws=draw_throws,
            sessions_dir=sessions_dir,
        )
