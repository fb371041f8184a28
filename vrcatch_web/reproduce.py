"""The paper end to end: :func:`reproduce` runs the protocol headless and writes the tables.

:class:`ReproduceConfig` says what runs (by default the paper's protocol: 600 simulated catches,
training with 100 and 50 trials, Experiments 1 and 2 for each).  :func:`reproduce` records the
demonstrations (:func:`vrcatch_web.experiments.record_demonstrations`), trains
(:mod:`vrcatch_web.learning`), runs both experiments under every reading
(:mod:`vrcatch_web.experiments`) and writes ``results.json``, ``report.md`` and PNG plots; the
tables beside the paper's numbers (:data:`PAPER`) are built here for the terminal
(:func:`print_results`), the report and the panel's Experiments tab.  ``vrcatch-web reproduce``
is :mod:`vrcatch_web.commands.reproduce`; several seeds: :mod:`vrcatch_web.multiseed`.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from vrcatch_web import files, world
from vrcatch_web.defaults import DEFAULT_OUTSIDE, OUTSIDE_MODES, PHYSICS_MODES
from vrcatch_web.experiments import (
    DEFAULT_WORKSPACE,
    EXPERIMENT2_SEED_OFFSET,
    WORKSPACES,
    AutonomousResult,
    DemoSummary,
    Experiment1Row,
    Experiment2Result,
    _check_outside,
    _check_workspace,
    experiment1,
    experiment2,
    fast_demonstrations,
    record_demonstrations,
)
from vrcatch_web.inputs import simulated
from vrcatch_web.world import Scenario

__all__ = [
    "PAPER",
    "PAPER_DEMONSTRATIONS",
    "ReproduceConfig",
    "coverage_figure",
    "physics_tables",
    "print_results",
    "reproduce",
    "study_readings",
    "study_tables",
    "workspace_tables",
]

#: the paper's numbers (Tables 2-5), for the tables printed beside ours
PAPER: dict[int, dict[str, Any]] = {
    100: {
        "training": {"E": 0.049, "NI": 86000, "EQMA": 0.049},
        "experiment1": [
            {"set": "learn", "EQMT": None, "throws": 100, "grasps": 93, "coverage": 0.93},
            {"set": "test1", "EQMT": 0.050, "throws": 100, "grasps": 97, "coverage": 0.97},
            {"set": "test2", "EQMT": 0.067, "throws": 100, "grasps": 95, "coverage": 0.95},
            {"set": "test3", "EQMT": 0.066, "throws": 100, "grasps": 96, "coverage": 0.96},
            {"set": "test4", "EQMT": 0.057, "throws": 100, "grasps": 92, "coverage": 0.92},
            {"set": "test5", "EQMT": 0.069, "throws": 100, "grasps": 95, "coverage": 0.95},
        ],
        "experiment2": {"throws": 1000, "grasps": 838, "unreachable": 82, "coverage": 0.913},
    },
    50: {
        "training": {"E": 0.063, "NI": 137000, "EQMA": 0.054},
        "experiment1": [
            {"set": "learn", "EQMT": None, "throws": 100, "grasps": 93, "coverage": 0.93},
            {"set": "test1", "EQMT": 0.056, "throws": 100, "grasps": 93, "coverage": 0.93},
            {"set": "test2", "EQMT": 0.076, "throws": 100, "grasps": 95, "coverage": 0.95},
            {"set": "test3", "EQMT": 0.071, "throws": 100, "grasps": 97, "coverage": 0.97},
            {"set": "test4", "EQMT": 0.061, "throws": 100, "grasps": 94, "coverage": 0.94},
            {"set": "test5", "EQMT": 0.074, "throws": 100, "grasps": 94, "coverage": 0.94},
        ],
        "experiment2": {"throws": 1000, "grasps": 810, "unreachable": 114, "coverage": 0.914},
    },
}
PAPER_DEMONSTRATIONS = {"throws": 900, "grasps": 600, "ratio": 2 / 3}


def paper_numbers(trials: int) -> dict[str, Any]:
    """The paper's Tables 2-5 numbers for a study of ``trials`` trials; a study the paper did
    not run (not 100 or 50) gets the same structure with every number None (shown as "-"),
    where it showed the 100-trial study's numbers as "paper"."""
    if trials in PAPER:
        return PAPER[trials]
    blank = dict.fromkeys(("EQMT", "throws", "grasps", "coverage"))
    return {
        "training": dict.fromkeys(("E", "NI", "EQMA")),
        "experiment1": [{**blank, "set": r["set"]} for r in PAPER[100]["experiment1"]],
        "experiment2": dict.fromkeys(("throws", "grasps", "unreachable", "coverage")),
    }


def _count(value: int | None) -> str:
    """A count of the paper's, "-" where it has none."""
    return "-" if value is None else str(value)


@dataclass(frozen=True)
class ReproduceConfig:
    """What :func:`reproduce` runs (defaults: the paper's protocol)."""

    seed: int = 0
    grasps: int = 600
    trials: tuple[int, ...] = (100, 50)
    test_sets: int = 5
    test_size: int = 100
    experiment2_throws: int = 1000
    fast_demos: bool = False  # True: the batched demonstrations (the same catches, tested)
    #: the world the demonstrations are recorded in: "paper" (the default, whatever the
    #: experiments' physics: the paper's operator caught by the detection sphere) or "mujoco"
    #: (through MuJoCo, the session marked physics: mujoco; control loop only)
    demo_physics: str = "paper"
    train_mode: str = "faithful"
    max_iterations: dict[int, int] | None = None  # trials -> NI (default: the paper's)
    ni_unit: str | None = None  # learning.NI_UNITS; None: learning.DEFAULT_NI_UNIT
    output_domain: str = "trajectories"  # learning.domains_for: "trajectories" | "torus"
    workspace: str = DEFAULT_WORKSPACE  # the one reported under the keys
    outside: str = DEFAULT_OUTSIDE  # ditto; the other outside mode is reported beside it

    def to_dict(self) -> dict[str, Any]:
        """``results.json``'s ``config`` block (with the simulated operator's parameters)."""
        data = asdict(self)
        data["trials"] = list(self.trials)
        if self.max_iterations is not None:
            data["max_iterations"] = {str(k): int(v) for k, v in self.max_iterations.items()}
        data["operator_params"] = simulated.DEFAULT_PARAMS.to_dict()
        return data

    def __post_init__(self) -> None:
        from vrcatch_web import learning

        _check_workspace(self.workspace)
        _check_outside(self.outside)
        if self.ni_unit is None:
            object.__setattr__(self, "ni_unit", learning.DEFAULT_NI_UNIT)
        if self.ni_unit not in learning.NI_UNITS:
            raise ValueError(f"ni_unit: one of {learning.NI_UNITS}, got {self.ni_unit!r}")
        if self.output_domain not in learning.OUTPUT_DOMAINS:
            raise ValueError(
                f"output_domain: one of {learning.OUTPUT_DOMAINS}, got {self.output_domain!r}"
            )
        if self.demo_physics not in PHYSICS_MODES:
            raise ValueError(
                f"demo_physics: one of {', '.join(PHYSICS_MODES)}, got {self.demo_physics!r}"
            )
        if self.fast_demos and self.demo_physics != "paper":
            raise ValueError(
                "fast demonstrations compute the paper model's catches; demonstrations with "
                f"physics {self.demo_physics!r} step the control loop (drop --fast-demos)"
            )
        if len(set(self.trials)) != len(self.trials):  # (one study twice: one table, two rows)
            raise ValueError(f"--trials: a number is given twice ({list(self.trials)})")
        tests = self.test_sets * self.test_size
        short = [n for n in self.trials if n + tests > self.grasps]
        if short:  # found now, not after the demonstrations
            raise ValueError(
                f"--trials {short[0]} with {self.test_sets} test set(s) of {self.test_size} "
                f"needs {short[0] + tests} caught demonstrations, more than --grasps "
                f"{self.grasps}: record more or ask for fewer"
            )


def _iterations_for(trials: int, config: ReproduceConfig) -> int | None:
    from vrcatch_web import learning

    if config.max_iterations and trials in config.max_iterations:
        return int(config.max_iterations[trials])
    if config.train_mode != "faithful":
        return None
    return learning.paper_iterations(trials)


def reproduce(
    out_dir: Path | str,
    config: ReproduceConfig = ReproduceConfig(),
    scenario: Scenario = world.DEFAULT_SCENARIO,
    *,
    console: Any | None = None,
) -> dict[str, Any]:
    """The paper end to end, headless: simulated demonstrations until ``config.grasps``
    catches (session ``out_dir/sessions/demo-s<seed>``), training for each number of trials
    (models in ``out_dir/models``), Experiments 1 and 2 for each; writes
    ``out_dir/results.json``, ``out_dir/report.md`` and PNG plots; returns the results dict."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from vrcatch_web import learning

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    sessions_dir = out / "sessions"
    session_name = f"demo-s{config.seed}"
    if (sessions_dir / session_name).exists():
        if (out / "results.json").exists():  # a finished run: its results are not overwritten
            raise ValueError(
                f"{sessions_dir / session_name} exists already: choose another --out or remove it"
            )
        # a run that stopped (killed) before its results: its demonstrations are resumed, as
        # `demo` resumes a session of the same run (a session of another run is refused there)
        if console is not None:
            console.print(f"{sessions_dir / session_name}: resuming a run that stopped")
    timings: dict[str, float] = {}
    started = time.perf_counter()
    progress_bar = Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=console,
        transient=False,
        disable=console is None,
    )
    with progress_bar as bar:
        task = bar.add_task("demonstrations (catches)", total=config.grasps)
        demo_fn = fast_demonstrations if config.fast_demos else record_demonstrations
        demos = demo_fn(
            config.grasps,
            seed=config.seed,
            session=session_name,
            sessions_dir=sessions_dir,
            # the paper model's unless asked (config.demo_physics, docs/physics.md)
            scenario=replace(scenario, physics=config.demo_physics),
            progress=lambda c, _t: bar.update(task, completed=min(c, config.grasps)),
        )
        timings["demonstrations"] = demos.seconds
        dataset = learning.Dataset.from_sessions([session_name], sessions_dir=sessions_dir)
        oracle_cache: dict[str, Any] = {}  # the MuJoCo oracle's table, once for all studies
        studies = [
            _study(trials, dataset, config, scenario, out / "models", bar, timings, oracle_cache)
            for trials in config.trials
        ]
    timings["total"] = time.perf_counter() - started
    results = _results(demos, studies, config, scenario, timings)
    # results.json last: it marks the run finished (a rerun, and reproduce --seeds, take a
    # folder with it as done), so a kill before it leaves a run that is resumed, not one
    # without its report or plots
    plots = _write_plots(out, studies, demos)
    files.write_atomic(out / "report.md", _report_markdown(results, plots))
    files.write_json_atomic(out / "results.json", results, default=_json_default, allow_nan=True)
    return results


def _study(
    trials: int,
    dataset: Any,
    config: ReproduceConfig,
    scenario: Scenario,
    models_dir: Path,
    bar: Any,
    timings: dict[str, float],
    oracle_cache: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Train with ``trials`` catches and run both experiments under every reading: one entry
    of ``results["studies"]`` (plus ``_rows`` / ``_exp2``, the default reading's objects, for
    the plots; keys starting with ``_`` are not written)."""
    from vrcatch_web import learning

    t0 = time.perf_counter()
    split = dataset.split(
        trials, n_test_sets=config.test_sets, test_size=config.test_size, seed=config.seed
    )
    settings = learning.TrainSettings(
        mode=config.train_mode,  # type: ignore[arg-type]
        max_iterations=_iterations_for(trials, config),
        seed=config.seed,
        ni_unit=config.ni_unit,  # type: ignore[arg-type]
    )
    task = bar.add_task(f"training, {trials} trials (NI)", total=settings.max_iterations)
    model = learning.train(
        dataset,
        split,
        learning.domains_for(dataset, scenario, output_domain=config.output_domain),
        settings,
        progress=lambda p: bar.update(task, completed=p.iterations),
        provenance={"reproduce": {"seed": config.seed, "trials": trials}},
    )
    bar.update(task, completed=settings.max_iterations)
    model.save(models_dir / f"trials{trials}-s{config.seed}.json")
    timings[f"training_{trials}"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    # every reading: (outside, workspace) -> (Experiment 1 rows, Experiment 2)
    readings: dict[tuple[str, str], tuple[list[Experiment1Row], Experiment2Result]] = {}
    for outside in _default_first(config.outside, OUTSIDE_MODES):
        for workspace in _default_first(config.workspace, WORKSPACES):
            readings[outside, workspace] = (
                experiment1(model, dataset, scenario, workspace=workspace, outside=outside),
                experiment2(
                    model,
                    scenario,
                    n=config.experiment2_throws,
                    seed=config.seed + EXPERIMENT2_SEED_OFFSET,
                    exclude=dataset.inputs[:, -3:],
                    workspace=workspace,
                    outside=outside,
                ),
            )
    rows, exp2 = readings[config.outside, config.workspace]
    timings[f"experiments_{trials}"] = time.perf_counter() - t0
    physics: dict[str, Any] = {}
    if scenario.physics == "mujoco":
        from vrcatch_web import physics_mujoco

        t0 = time.perf_counter()
        physics["physics"] = physics_mujoco.physics_report(
            rows, exp2, scenario, oracle_cache=oracle_cache
        )
        timings[f"physics_{trials}"] = time.perf_counter() - t0
    return {
        "trials": trials,
        "training": _training_entry(model.metrics, config),
        "experiment1": [r.to_dict() for r in rows],
        "experiment2": exp2.to_dict(),
        "workspace": config.workspace,
        "outside": config.outside,
        **_other_readings(readings, config.outside, config.workspace),
        "scaling": _scaling_entry(model.scaling),
        **physics,
        "_rows": rows,
        "_exp2": exp2,
    }


def _training_entry(m: Any, config: ReproduceConfig) -> dict[str, Any]:
    """A study's ``training`` block: :class:`~vrcatch_web.learning.Metrics` in the paper's
    names (E, NI, EQMA, EQMT) and how it was trained."""
    return {
        "E": m.error,
        "NI": m.iterations,
        "EQMA": m.eqma,
        "EQMA_m": m.eqma_m,
        "EQMT_m": list(m.eqmt_m),
        "mode": config.train_mode,
        "ni_unit": config.ni_unit,
        "seconds": m.seconds,
        "stop_reason": m.stop_reason,
    }


def _scaling_entry(scaling: Any) -> dict[str, Any]:
    """A study's ``scaling`` block: the output domain the network was scaled to."""
    return {
        "output_domain": scaling.output_domain,
        "output_low": scaling.output_low.tolist(),
        "output_high": scaling.output_high.tolist(),
        "metres_per_unit": scaling.metres_per_unit.tolist(),
    }


def _results(
    demos: DemoSummary,
    studies: list[dict[str, Any]],
    config: ReproduceConfig,
    scenario: Scenario,
    timings: dict[str, float],
) -> dict[str, Any]:
    """What ``results.json`` holds for one seed."""
    return {
        "demonstrations": {
            **demos.to_dict(),
            "path": demos.path,
            "session": str(demos.session) if demos.session else None,
        },
        "studies": [{k: v for k, v in s.items() if not k.startswith("_")} for s in studies],
        "config": config.to_dict(),
        "scenario": scenario.to_dict(),
        "paper": {"demonstrations": PAPER_DEMONSTRATIONS, "studies": PAPER},
        "seconds": timings,
        "meets_paper_bar": _meets_bar(studies),
        "meets_paper_bar_by_workspace": {
            w: _meets_bar(_studies_in(studies, w)) for w in WORKSPACES
        },
        "meets_paper_bar_by_reading": {
            f"{w}/{o}": _meets_bar(_studies_in(studies, w, o))
            for o in OUTSIDE_MODES
            for w in WORKSPACES
        },
    }


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def _default_first(default: str, names: tuple[str, ...]) -> list[str]:
    return [default, *(n for n in names if n != default)]


def _reading_dict(rows: list[Experiment1Row], exp2: Experiment2Result) -> dict[str, Any]:
    return {"experiment1": [r.to_dict() for r in rows], "experiment2": exp2.to_dict()}


def _other_readings(
    readings: dict[tuple[str, str], tuple[list[Experiment1Row], Experiment2Result]],
    outside: str,
    workspace: str,
) -> dict[str, Any]:
    """The non-default readings of one study, beside the default one at its top level:
    ``other_workspaces[w]`` (the default outside mode) and ``other_outside[o]`` (each other
    outside mode: its default-workspace results and its own ``other_workspaces``)."""

    def others(o: str) -> dict[str, Any]:
        return {
            w: _reading_dict(*readings[o, w]) for (oo, w) in readings if oo == o and w != workspace
        }

    return {
        "other_workspaces": others(outside),
        "other_outside": {
            o: {**_reading_dict(*readings[o, workspace]), "other_workspaces": others(o)}
            for o in dict.fromkeys(oo for oo, _ in readings)
            if o != outside
        },
    }


def _reading_of(study: dict[str, Any], workspace: str, outside: str) -> dict[str, Any] | None:
    """``{"experiment1", "experiment2"}`` of one reading of a study dict, None if absent."""
    part = study
    if outside != study.get("outside", "miss"):  # results before the option were all "miss"
        part = study.get("other_outside", {}).get(outside)
        if part is None:
            return None
    if workspace == study.get("workspace", DEFAULT_WORKSPACE):
        return part
    return part.get("other_workspaces", {}).get(workspace)


def _studies_in(
    studies: list[dict[str, Any]], workspace: str, outside: str | None = None
) -> list[dict[str, Any]]:
    """The studies with their Experiment 1 and 2 results for ``workspace`` (and ``outside``,
    default: each study's own) at the top level."""
    out = []
    for s in studies:
        part = _reading_of(s, workspace, s.get("outside", "miss") if outside is None else outside)
        if part is not None:
            out.append({**s, **part, "workspace": workspace})
    return out


def _meets_bar(studies: list[dict[str, Any]], bar: float = 0.9) -> bool:
    for s in studies:
        values = [r["coverage"] for r in s["experiment1"]] + [s["experiment2"]["coverage"]]
        if not all(v >= bar for v in values if not math.isnan(v)):
            return False
    return True


def _pct(value: float | None) -> str:
    return (
        "-"
        if value is None or (isinstance(value, float) and math.isnan(value))
        else f"{100 * value:.1f} %"
    )


def _num(value: float | None, fmt: str = ".3f") -> str:
    return "/" if value is None else format(value, fmt)


def study_tables(study: dict[str, Any]) -> tuple[list[list[str]], list[list[str]]]:
    """Rows of the Table 2/4 and Table 3/5 comparisons (ours beside the paper's)."""
    paper = paper_numbers(study["trials"])
    rows1 = []
    for ours, theirs in zip(study["experiment1"], paper["experiment1"], strict=False):
        rows1.append(
            [
                ours["set"],
                _num(ours["EQMT"]),
                _num(theirs["EQMT"]),
                str(ours["throws"]),
                str(ours["grasps"]),
                _count(theirs["grasps"]),
                _pct(ours["coverage"]),
                _pct(theirs["coverage"]),
            ]
        )
    e2, p2 = study["experiment2"], paper["experiment2"]
    rows2 = [
        [
            str(e2["throws"]),
            str(e2["grasps"]),
            _count(p2["grasps"]),
            str(e2["unreachable"]),
            _count(p2["unreachable"]),
            _pct(e2["coverage"]),
            _pct(p2["coverage"]),
        ]
    ]
    return rows1, rows2


def study_readings(study: dict[str, Any]) -> list[tuple[str, dict[str, Any]]]:
    """Every reading of a study dict as ``(label, {"experiment1", "experiment2"})``, the default
    one first; labels ``"workspace/outside"`` (e.g. ``"joint-limits/project"``)."""
    default_w = study.get("workspace", DEFAULT_WORKSPACE)
    default_o = study.get("outside", "miss")
    outsides = _default_first(default_o, (default_o, *study.get("other_outside", {})))
    out = []
    for o in outsides:
        for w in _default_first(default_w, WORKSPACES):
            part = _reading_of(study, w, o)
            if part is not None:
                out.append((f"{w}/{o}", part))
    return out


def workspace_tables(
    study: dict[str, Any],
) -> tuple[list[str], list[list[str]], list[str], list[list[str]]]:
    """Tables 2/4 and 3/5 with every reading (workspace and outside mode) side by side and the
    paper's numbers: ``(header1, rows1, header2, rows2)``.  Table 1 has one grasps and one
    coverage column per reading; Table 2 one row per reading, with both readings of
    "unreachable", and one for the paper (whose test is the torus)."""
    paper = paper_numbers(study["trials"])
    readings = study_readings(study)
    header1 = (
        ["set of", "EQMT", "paper", "throws"]
        + [f"grasps ({label})" for label, _ in readings]
        + ["paper"]
        + [f"coverage ({label})" for label, _ in readings]
        + ["paper"]
    )
    rows1 = []
    for i, theirs in enumerate(paper["experiment1"][: len(study["experiment1"])]):
        ours = [part["experiment1"][i] for _, part in readings]
        rows1.append(
            [ours[0]["set"], _num(ours[0]["EQMT"]), _num(theirs["EQMT"]), str(ours[0]["throws"])]
            + [str(o["grasps"]) for o in ours]
            + [_count(theirs["grasps"])]
            + [_pct(o["coverage"]) for o in ours]
            + [_pct(theirs["coverage"])]
        )
    header2 = [
        "reading", "throws", "grasps", "unreachable", "coverage",
        "unreachable (prediction)", "coverage (prediction)", "projected caught",
    ]  # fmt: skip
    rows2 = []
    for label, part in readings:
        e2 = part["experiment2"]
        rows2.append(
            [
                label,
                str(e2["throws"]),
                str(e2["grasps"]),
                str(e2["unreachable"]),
                _pct(e2["coverage"]),
                str(e2.get("unreachable_prediction", "-")),
                _pct(e2.get("coverage_prediction_reading")),
                str(e2.get("grasps_of_projected", "-")),
            ]
        )
    p2 = paper["experiment2"]
    rows2.append(
        ["paper (torus)", _count(p2["throws"]), _count(p2["grasps"]), _count(p2["unreachable"]),
         _pct(p2["coverage"]), "-", "-", "-"]
    )  # fmt: skip
    return header1, rows1, header2, rows2


TABLE1_HEADER = [
    "set of", "EQMT", "paper", "throws", "grasps", "paper", "coverage", "paper"
]  # fmt: skip
TABLE2_HEADER = [
    "throws", "grasps", "paper", "unreachable", "paper", "coverage", "paper"
]  # fmt: skip


_TERMINAL_HEADERS = {
    "unreachable": "unreach.",
    "coverage": "cov.",
    "unreachable (prediction)": "unreach. (pred.)",
    "coverage (prediction)": "cov. (pred.)",
    "projected caught": "proj. caught",
}


def _short_label(header: str) -> str:
    """A table header with the reading's names shortened (JL, proj) for a terminal."""
    return header.replace("joint-limits", "JL").replace("torus/", "T/").replace("project", "proj")


def _terminal_table(**kwargs: Any) -> Any:
    """A rich table light on frame (a rule under the header, no edges), so that reproduce's
    nine columns fit an 80-column terminal without cutting a header word (issue 12, item 16)."""
    from rich import box
    from rich.table import Table

    return Table(box=box.SIMPLE_HEAD, show_edge=False, pad_edge=False, **kwargs)


def print_results(results: dict[str, Any], console: Any) -> None:
    """The tables beside the paper's numbers, on a rich console (they fit 80 columns)."""
    d = results["demonstrations"]
    console.print(
        f"demonstrations ({d['path']} path): {d['throws']} throws, {d['grasps']} grasps, "
        f"ratio {d['ratio']:.3f} (paper: about 900 throws for 600 grasps, 2/3)"
    )
    for study in results["studies"]:
        tr = study["training"]
        paper = paper_numbers(study["trials"])["training"]
        header1, rows1, header2, rows2 = workspace_tables(study)
        # a terminal: coverage only (grasps are in report.md), short names; the caption says
        # what they mean
        n = len(study_readings(study))
        keep = [0, 1, 2, 3, *range(5 + n, len(header1))]
        header1 = [_short_label(header1[i].removeprefix("coverage (").rstrip(")")) for i in keep]
        table = _terminal_table(
            title=f"Experiment 1, {study['trials']} trials: E = {tr['E']:.3f} (paper "
            f"{_count(paper['E'])}), NI = {tr['NI']:,} "
            f"({'-' if paper['NI'] is None else format(paper['NI'], ',')}), EQMA = "
            f"{tr['EQMA']:.3f} ({_count(paper['EQMA'])}), "
            f"{100 * tr.get('EQMA_m', math.nan):.1f} cm; coverage",
            caption="JL: joint-limited workspace (default), T: the paper's torus; "
            "proj: a prediction outside goes to the nearest reachable point, miss: a miss",
        )
        for h in header1:
            table.add_column(h, justify="left" if h == "set of" else "right")
        for row in rows1:
            table.add_row(*(row[i] for i in keep))
        console.print(table)
        table = _terminal_table(
            title=f"Experiment 2, {study['trials']} trials",
            caption="unreachable: the trajectory never enters the workspace; (pred.): the "
            "prediction is outside it; proj. caught: catches by a projected gripper",
        )
        for h in header2:
            table.add_column(
                _TERMINAL_HEADERS.get(h, h), justify="left" if h == "reading" else "right"
            )
        for row in rows2:
            table.add_row(_short_label(row[0]), *row[1:])
        console.print(table)
        header3, rows3 = physics_tables(study)
        if rows3:
            table = _terminal_table(
                title=f"MuJoCo, {study['trials']} trials: sphere catch against physical catch",
                caption="physical: the ball held between both fingers for "
                f"{study['physics']['hold_time']:g} s (docs/physics.md)",
            )
            for h in header3:
                table.add_column(h, justify="left" if h in ("run", "sphere verdict") else "right")
            for row in rows3:
                table.add_row(*row)
            console.print(table)
    by_ws = results.get("meets_paper_bar_by_reading") or results.get(
        "meets_paper_bar_by_workspace", {}
    )
    for reading, met in by_ws.items():
        verdict = "yes" if met else "NO (see docs/results.md)"
        console.print(f"coverage >= 90 % on every set for every study, {reading}: {verdict}")
    if not by_ws:
        verdict = "yes" if results["meets_paper_bar"] else "NO (see docs/results.md)"
        console.print(f"coverage >= 90 % on every set for every study: {verdict}")


_VERDICT_COLUMNS = ("both", "sphere_only", "physical_only", "neither")


def physics_tables(study: dict[str, Any]) -> tuple[list[str], list[list[str]]]:
    """A study's 2x2 tables (``study["physics"]``, :func:`vrcatch_web.physics_mujoco.physics_report`)
    as one table: a row per experiment and verdict pair; none when it ran on the paper model."""
    header = ["run", "sphere verdict", "throws", "both", "sphere only", "physical only", "neither"]
    rows = []
    for name, part in study.get("physics", {}).items():
        if not isinstance(part, dict) or "sphere_vs_physical" not in part:
            continue
        for key, label in (
            ("sphere_vs_physical", "sphere (MuJoCo)"),
            ("paper_model_vs_physical", "paper model"),
        ):
            t = part[key]
            rows.append([name, label, str(t["throws"]), *(str(t[c]) for c in _VERDICT_COLUMNS)])
    return header, rows


def _markdown_table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def _report_markdown(results: dict[str, Any], plots: list[str]) -> str:
    d = results["demonstrations"]
    c = results["config"]
    parts = [
        "# Reproduction of the paper's experiments",
        "",
        f"Seed {c['seed']}; demonstrations by the simulated operator ({d['path']} path, "
        f"{c.get('demo_physics', 'paper')} world model): "
        f"{d['throws']} throws for {d['grasps']} grasps (ratio {d['ratio']:.3f}; paper: about "
        "900 for 600).  Training mode "
        f"{c['train_mode']} (NI unit {c.get('ni_unit', 'presentation')}), output domain "
        f"{c.get('output_domain', 'torus')}; Experiment 2 with "
        f"{c['experiment2_throws']} new throws.  Reachability: the default columns use the "
        f"{c.get('workspace', DEFAULT_WORKSPACE)} workspace (the paper's test is the torus) "
        f"and outside = {c.get('outside', 'miss')}; every reading is shown side by side.",
        "",
    ]
    for study in results["studies"]:
        tr = study["training"]
        header1, rows1, header2, rows2 = workspace_tables(study)
        outside = ", ".join(
            f"{label}: Experiment 1 {sum(r['unreachable_targets'] for r in part['experiment1'])}, "
            f"Experiment 2 {part['experiment2'].get('unreachable_prediction', '-')}"
            for label, part in study_readings(study)
        )
        parts += [
            f"## {study['trials']} trials",
            "",
            f"E = {tr['E']:.4f}, NI = {tr['NI']:,}, EQMA = {tr['EQMA']:.4f} "
            f"({tr['EQMA_m'] * 100:.1f} cm), {tr['seconds']:.1f} s ({tr['stop_reason']}).",
            "",
            _markdown_table(header1, rows1),
            "",
            _markdown_table(header2, rows2),
            "",
            "Predictions outside the workspace (a miss under `miss`, the gripper at the "
            f"nearest reachable point under `project`): {outside}.",
            "",
        ]
        header3, rows3 = physics_tables(study)
        if rows3:
            parts += [
                "MuJoCo world (docs/physics.md): sphere catch against physical catch (the ball "
                f"held between both fingers for {study['physics']['hold_time']:g} s).",
                "",
                _markdown_table(header3, rows3),
                "",
            ]
    verdicts = (
        results.get("meets_paper_bar_by_reading")
        or results.get("meets_paper_bar_by_workspace")
        or {"": results["meets_paper_bar"]}
    )
    for reading, met in verdicts.items():
        parts += [
            f"Coverage >= 90 % on every set for every study"
            f"{f' ({reading})' if reading else ''}: **{'yes' if met else 'no'}**.",
            "",
        ]
    parts += [
        "Wall time (s): " + ", ".join(f"{k} {v:.2f}" for k, v in results["seconds"].items()),
        "",
    ]
    parts += [f"![{p}]({p})" for p in plots]
    return "\n".join(parts) + "\n"


def coverage_axis_floor(values: np.ndarray) -> float:
    """The coverage chart's y-axis floor (%): a multiple of 10 at least 5 points below the
    lowest value drawn (coverages, the paper's values and the 90 % bar), never below 0."""
    v = np.asarray(values, dtype=float) * 100.0
    lowest = min(float(np.nanmin(v)) if np.isfinite(v).any() else 90.0, 90.0)
    return float(max(0.0, np.floor((lowest - 5.0) / 10.0) * 10.0))


def coverage_figure(studies: list[dict[str, Any]], *, width: float = 7.0, height: float = 3.2):
    """A matplotlib figure: coverage per set (Experiment 1) and Experiment 2, per study, with the
    paper's values as markers and the 90 % bar.  The y axis starts below the lowest value (a low
    coverage still draws a bar); the legend sits below the axes, where it covers no bar."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(width, height), dpi=100, layout="constrained")
    names = [r["set"] for r in studies[0]["experiment1"]] + ["exp. 2"] if studies else []
    x = np.arange(len(names))
    w = 0.8 / max(len(studies), 1)
    drawn = []
    for j, s in enumerate(studies):
        values = [r["coverage"] for r in s["experiment1"]] + [s["experiment2"]["coverage"]]
        paper = paper_numbers(s["trials"])
        paper_values = [r["coverage"] for r in paper["experiment1"]] + [
            paper["experiment2"]["coverage"]
        ]
        pos = x - 0.4 + w * (j + 0.5)
        ax.bar(pos, np.array(values, dtype=float) * 100, w * 0.9, label=f"{s['trials']} trials")
        shown = np.array(paper_values[: len(values)], dtype=float)
        ax.plot(pos, shown * 100, "k_", ms=12, mew=2, label="the paper" if j == 0 else None)
        drawn.extend([*values, *shown])
    ax.axhline(90, color="red", lw=1, ls="--", label="90 %")
    ax.set_xticks(x, names)
    ax.set_ylabel("coverage (%)")
    ax.set_ylim(coverage_axis_floor(np.array(drawn, dtype=float)), 101)
    ax.set_title("Coverage per set", fontsize=10)
    ax.tick_params(labelsize=8)
    fig.legend(loc="outside lower center", ncols=min(len(studies) + 2, 4), fontsize=7)
    return fig


def _write_plots(out: Path, studies: list[dict[str, Any]], demos: DemoSummary) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = []
    fig = coverage_figure(studies)
    files.save_figure(fig, out / "coverage.png")
    plt.close(fig)
    names.append("coverage.png")

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), dpi=100)
    tcp = demos.catch_tcp[demos.caught]
    axes[0].scatter(tcp[:, 0], tcp[:, 1], s=4, c=tcp[:, 2], cmap="viridis")
    axes[0].set_title(f"demonstrated catch points ({len(tcp)})")
    axes[0].set_xlabel("x (m)")
    axes[0].set_ylabel("y (m)")
    axes[0].set_aspect("equal")
    if studies:
        res: AutonomousResult = studies[0]["_exp2"].result
        colours = {"caught": "tab:green", "missed": "tab:red", "unreachable": "0.7"}
        outcomes = res.outcomes
        for outcome, colour in colours.items():
            mask = outcomes == outcome
            axes[1].scatter(
                res.velocity[mask, 0], res.velocity[mask, 2], s=4, c=colour, label=outcome
            )
        axes[1].set_title(f"Experiment 2, {studies[0]['trials']} trials: launch velocity")
        axes[1].set_xlabel("vx (m/s)")
        axes[1].set_ylabel("vz (m/s)")
        axes[1].legend(fontsize=7, markerscale=3)
    fig.tight_layout()
    files.save_figure(fig, out / "catches.png")
    plt.close(fig)
    names.append("catches.png")

    return names
