"""The paper's tables over several seeds: every cell as a mean with its spread, and a Wilson
95 % interval of the pooled proportion; a verdict per reading.

Pure functions on the per-seed ``results.json`` dicts that :func:`vrcatch_web.reproduce.reproduce`
writes: :func:`aggregate` builds the ``seeds`` block, :func:`seed_tables` gives its rows for the
terminal and the report, :func:`seeds_figure` its plot.  At the edge, :func:`run_seeds` (``vrcatch-web
reproduce --seeds``) runs :func:`~vrcatch_web.reproduce.reproduce` once per seed, each into
``OUT/seed-S/`` (a seed whose ``results.json`` is there already is read back, not run again), and
writes the combined ``OUT/results.json`` (the first seed's schema plus the ``seeds`` block),
``OUT/report.md`` and ``OUT/coverage-seeds.png``.  A *reading* is one way of counting the same
throws: which workspace decides "reachable" and what the robot does with a prediction outside it
(``"joint-limits/project"``, ``"torus/miss"``, ...); :func:`readings_of` lists a study's.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

#: the paper's bar: coverage of at least this on every set, for every number of trials
PAPER_BAR = 0.9

_RANGE = re.compile(r"^\s*(\d+)\s*(?:-\s*(\d+))?\s*$")


def parse_seeds(text: str) -> list[int]:
    """Seeds from ``"0-4"``, ``"0,2,5"`` or ``"0-2,7"``: sorted, unique, non-negative.  Anything
    else raises ``ValueError`` naming the part that is wrong."""
    seeds: set[int] = set()
    for part in str(text).split(","):
        match = _RANGE.match(part)
        if not match:
            raise ValueError(f"--seeds: {part.strip()!r} is not a seed or a range like 0-4")
        lo = int(match.group(1))
        hi = int(match.group(2)) if match.group(2) is not None else lo
        if hi < lo:
            raise ValueError(f"--seeds: range {part.strip()!r} runs backwards")
        if hi - lo >= 1000:
            raise ValueError(f"--seeds: range {part.strip()!r} has more than 1,000 seeds")
        seeds.update(range(lo, hi + 1))
    return sorted(seeds)


def wilson(successes: int, trials: int) -> tuple[float, float]:
    """Wilson 95 % interval of ``successes / trials`` (the studies' one)."""
    from vrcatch_web.studies import wilson_interval

    return wilson_interval(int(successes), int(trials))


def readings_of(study: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """Every reading of one study of a ``results.json`` (:func:`reproduce.study_readings`):
    ``{"workspace/outside": {"experiment1": rows, "experiment2": dict}}``, the default first."""
    from vrcatch_web.reproduce import study_readings

    return dict(study_readings(dict(study)))


def _spread(values: Sequence[float]) -> tuple[float, float, float, float]:
    """(mean, sample standard deviation, min, max) of the finite values (NaN when none)."""
    finite = [float(v) for v in values if v is not None and math.isfinite(float(v))]
    if not finite:
        return math.nan, math.nan, math.nan, math.nan
    mean = sum(finite) / len(finite)
    sd = (
        math.sqrt(sum((v - mean) ** 2 for v in finite) / (len(finite) - 1))
        if len(finite) > 1
        else 0.0
    )
    return mean, sd, min(finite), max(finite)


def _cell(
    grasps: Iterable[int], denominators: Iterable[int], successes: Iterable[int] | None = None
) -> dict[str, Any]:
    """One table cell over seeds: the per-seed coverages' mean and spread, and the pooled
    proportion with its Wilson 95 % interval.  ``successes`` (default the grasps): the
    interval's, the catches among the ``denominators``' throws; Experiment 2's coverage also
    counts catches of throws that never enter the workspace, and can pass 100 %."""
    grasps, denominators = list(map(int, grasps)), list(map(int, denominators))
    per_seed = [g / d if d > 0 else math.nan for g, d in zip(grasps, denominators, strict=True)]
    mean, sd, lo, hi = _spread(per_seed)
    k, n = sum(grasps), sum(denominators)
    inside = k if successes is None else sum(map(int, successes))
    w_lo, w_hi = wilson(inside, n)
    return {
        "coverage_per_seed": per_seed,
        "coverage_mean": mean,
        "coverage_sd": sd,
        "coverage_min": lo,
        "coverage_max": hi,
        "grasps": k,
        "reachable_throws": n,
        "pooled": k / n if n > 0 else math.nan,
        # the proportion the interval is of (Experiment 2: without the catches of throws that
        # never enter the workspace); the pooled coverage itself where there are none
        "interval_proportion": inside / n if n > 0 else math.nan,
        "wilson_low": w_lo,
        "wilson_high": w_hi,
    }


def _experiment1_denominator(row: Mapping[str, Any]) -> int:
    return int(row["throws"])


def _experiment2_denominator(e2: Mapping[str, Any], key: str = "unreachable") -> int:
    return int(e2["throws"]) - int(e2[key])


def aggregate(per_seed: Sequence[Mapping[str, Any]], seeds: Sequence[int]) -> dict[str, Any]:
    """The ``seeds`` block of a multi-seed ``results.json`` from the per-seed results (same
    configuration, one per seed, in the order of ``seeds``)."""
    if len(per_seed) != len(seeds) or not per_seed:
        raise ValueError(f"aggregate: {len(per_seed)} results for {len(seeds)} seeds")
    studies = []
    verdict: dict[str, dict[str, Any]] = {}
    n_studies = len(per_seed[0]["studies"])
    for i in range(n_studies):
        runs = [r["studies"][i] for r in per_seed]
        trials = runs[0]["trials"]
        if any(s["trials"] != trials for s in runs):
            raise ValueError("aggregate: the seeds' studies are not in the same order")
        training = {
            key: dict(
                zip(
                    ("mean", "sd", "min", "max"),
                    _spread([s["training"][key] for s in runs]),
                    strict=True,
                )
            )
            for key in ("E", "NI", "EQMA", "EQMA_m")
        }
        readings: dict[str, Any] = {}
        for name in readings_of(runs[0]):
            parts = [readings_of(s)[name] for s in runs]
            rows = []
            for j, row in enumerate(parts[0]["experiment1"]):
                cells = [p["experiment1"][j] for p in parts]
                eqmt = _spread([c.get("EQMT") for c in cells])
                rows.append(
                    {
                        "set": row["set"],
                        "EQMT_mean": eqmt[0],
                        "EQMT_sd": eqmt[1],
                        **_cell([c["grasps"] for c in cells], map(_experiment1_denominator, cells)),
                    }
                )
            e2s = [p["experiment2"] for p in parts]
            exp2 = {
                "throws": sum(int(e["throws"]) for e in e2s),
                "unreachable": sum(int(e["unreachable"]) for e in e2s),
                "unreachable_mean": _spread([e["unreachable"] for e in e2s])[0],
                **_cell(
                    [e["grasps"] for e in e2s],
                    map(_experiment2_denominator, e2s),
                    # (results before the count: no such catch assumed, as then)
                    [int(e["grasps"]) - int(e.get("grasps_of_unreachable", 0)) for e in e2s],
                ),
            }
            if all("unreachable_prediction" in e for e in e2s):
                exp2["unreachable_prediction"] = sum(int(e["unreachable_prediction"]) for e in e2s)
                exp2["prediction_reading"] = _cell(
                    [e.get("grasps_prediction_reading", e["grasps"]) for e in e2s],
                    (_experiment2_denominator(e, "unreachable_prediction") for e in e2s),
                )
            readings[name] = {"experiment1": rows, "experiment2": exp2}
            cells = [*rows, exp2]
            v = verdict.setdefault(
                name,
                {"pooled": True, "wilson_low": True, "every_seed": True, "seeds_meeting": 0,
                 "by_trials": {}, "worst": {}},
            )  # fmt: skip
            worst = min(cells, key=lambda c: c["pooled"])
            v["by_trials"][str(trials)] = bool(worst["pooled"] >= PAPER_BAR)
            v["worst"][str(trials)] = {
                "set": worst.get("set", "experiment2"),
                "pooled": worst["pooled"],
                "short_by": max(0.0, PAPER_BAR - worst["pooled"]),
            }
            v["pooled"] &= all(c["pooled"] >= PAPER_BAR for c in cells)
            v["wilson_low"] &= all(c["wilson_low"] >= PAPER_BAR for c in cells)
            per_seed_ok = [
                all(c["coverage_per_seed"][s] >= PAPER_BAR for c in cells) for s in range(len(runs))
            ]
            v.setdefault("_per_seed", [True] * len(runs))
            v["_per_seed"] = [a and b for a, b in zip(v["_per_seed"], per_seed_ok, strict=True)]
        studies.append({"trials": trials, "training": training, "readings": readings})
    for v in verdict.values():
        per = v.pop("_per_seed")
        v["seeds_meeting"] = sum(per)
        v["every_seed"] = all(per)
    return {
        "seeds": list(seeds),
        "bar": PAPER_BAR,
        "studies": studies,
        "verdict": verdict,
        "verdict_rule": (
            "coverage >= 90 % on every set (learning set, test sets, Experiment 2) for every "
            "number of trials; 'pooled': the pooled proportion over seeds, 'wilson_low': its "
            "Wilson 95 % lower bound, 'every_seed': each seed on its own"
        ),
    }


def _pm(cell: Mapping[str, Any]) -> str:
    """``"91.3 ± 1.2; pooled 91.0 [90.1, 92.4]"``: mean ± spread over seeds, the pooled
    coverage and its Wilson interval.  Where the interval is of another proportion (Experiment
    2's catches of the throws that enter the workspace) that proportion is shown with it."""
    mean, sd = cell["coverage_mean"], cell["coverage_sd"]
    if not math.isfinite(mean):
        return "-"
    interval = f"[{100 * cell['wilson_low']:.1f}, {100 * cell['wilson_high']:.1f}]"
    of = cell.get("interval_proportion", cell["pooled"])  # (blocks written before it)
    if of != cell["pooled"]:
        interval = f"({100 * of:.1f} entering {interval})"
    return f"{100 * mean:.1f} ± {100 * sd:.1f}; pooled {100 * cell['pooled']:.1f} {interval}"


def seed_tables(block: Mapping[str, Any]) -> list[tuple[str, list[str], list[list[str]]]]:
    """``(title, header, rows)`` per study: one row per set (and Experiment 2), one column per
    reading, each cell ``mean ± sd % [pooled Wilson 95 %]``."""
    out = []
    n = len(block["seeds"])
    for study in block["studies"]:
        names = list(study["readings"])
        header = ["set", *names]
        first = study["readings"][names[0]]
        rows = []
        for j, row in enumerate(first["experiment1"]):
            rows.append([row["set"], *(_pm(study["readings"][r]["experiment1"][j]) for r in names)])
        rows.append(["Exp. 2", *(_pm(study["readings"][r]["experiment2"]) for r in names)])
        tr = study["training"]
        title = (
            f"{study['trials']} trials, {n} seeds: E = {tr['E']['mean']:.3f} ± {tr['E']['sd']:.3f}, "
            f"EQMA = {100 * tr['EQMA_m']['mean']:.1f} ± {100 * tr['EQMA_m']['sd']:.1f} cm"
        )
        out.append((title, header, rows))
    return out


def verdict_lines(block: Mapping[str, Any]) -> list[str]:
    """One line per reading: does it meet the paper's bar over the seeds?"""
    lines = []
    n = len(block["seeds"])
    for name, v in block["verdict"].items():
        pooled = "yes" if v["pooled"] else "no"
        low = "yes" if v["wilson_low"] else "no"
        worst = "; ".join(
            f"{trials} trials {'met' if v['by_trials'][trials] else 'not met'} (lowest: "
            f"{w['set']} {100 * w['pooled']:.1f} %"
            + (f", {100 * w['short_by']:.1f} points short)" if w["short_by"] > 0 else ")")
            for trials, w in v["worst"].items()
        )
        lines.append(
            f"{name}: coverage >= 90 % on every set, pooled over {n} seeds: {pooled} ({worst}); "
            f"Wilson lower bound >= 90 %: {low}; seeds meeting it alone: {v['seeds_meeting']}/{n}"
        )
    return lines


def _short(cell: Mapping[str, Any]) -> str:
    mean, sd = cell["coverage_mean"], cell["coverage_sd"]
    return "-" if not math.isfinite(mean) else f"{100 * mean:.1f} ± {100 * sd:.1f}"


def print_seeds(block: Mapping[str, Any], console: Any) -> None:
    """The tables over seeds on a rich console (mean ± sd % per reading; the pooled Wilson
    intervals are in report.md and results.json), then the verdict per reading."""
    from rich.table import Table

    for study in block["studies"]:
        names = list(study["readings"])
        tr = study["training"]
        table = Table(
            title=f"{study['trials']} trials over {len(block['seeds'])} seeds: coverage, mean ± sd %",
            caption=(
                f"E {tr['E']['mean']:.3f} ± {tr['E']['sd']:.3f}, EQMA "
                f"{100 * tr['EQMA_m']['mean']:.1f} ± {100 * tr['EQMA_m']['sd']:.1f} cm; "
                "JL joint limits, T torus"
            ),
        )
        table.add_column("set")
        for name in names:
            table.add_column(
                name.replace("joint-limits", "JL").replace("torus", "T"), justify="right"
            )
        first = study["readings"][names[0]]
        for j, row in enumerate(first["experiment1"]):
            table.add_row(
                row["set"], *(_short(study["readings"][n]["experiment1"][j]) for n in names)
            )
        table.add_row("Exp. 2", *(_short(study["readings"][n]["experiment2"]) for n in names))
        console.print(table)
    for line in verdict_lines(block):
        console.print(line)


def seeds_markdown(block: Mapping[str, Any]) -> str:
    """The report's section over seeds: a table per study (every reading), the verdicts."""
    parts = [
        f"## Over {len(block['seeds'])} seeds ({', '.join(map(str, block['seeds']))})",
        "",
        "Each cell: coverage mean ± standard deviation over the seeds, the pooled coverage "
        "(all seeds' grasps over all their reachable throws) and in brackets its Wilson 95 % "
        "interval.  Where Experiment 2 caught throws that never enter the workspace, the "
        "interval is of the catches of those that do, shown before it as 'entering'.",
        "",
    ]
    for title, header, rows in seed_tables(block):
        parts += [f"### {title}", "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        parts += ["| " + " | ".join(r) + " |" for r in rows]
        parts.append("")
    parts += ["### Verdict per reading", "", *(f"- {line}" for line in verdict_lines(block)), ""]
    return "\n".join(parts)


def seeds_figure(block: Mapping[str, Any], *, width: float = 8.0, height: float = 3.4):
    """Pooled coverage per set and reading with its Wilson 95 % interval, one panel per study,
    the 90 % bar dashed; the y axis starts at 50 % or below the lowest interval, so every value
    draws a bar."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    studies = block["studies"]
    fig, axes = plt.subplots(
        1, len(studies), figsize=(width, height), dpi=100, sharey=True, squeeze=False
    )
    for ax, study in zip(axes[0], studies, strict=True):
        names = list(study["readings"])
        sets = [r["set"] for r in study["readings"][names[0]]["experiment1"]] + ["Exp. 2"]
        x = np.arange(len(sets))
        w = 0.8 / len(names)
        for j, name in enumerate(names):
            reading = study["readings"][name]
            cells = [*reading["experiment1"], reading["experiment2"]]
            pooled = np.array([c["pooled"] for c in cells]) * 100
            of = np.array([c.get("interval_proportion", c["pooled"]) for c in cells]) * 100
            low = np.array([c["wilson_low"] for c in cells]) * 100
            high = np.array([c["wilson_high"] for c in cells]) * 100
            at = x - 0.4 + w * (j + 0.5)
            ax.bar(at, pooled, w * 0.9, label=name)
            # the interval around the proportion it is of: Experiment 2's pooled coverage
            # counts catches of throws that never enter the workspace and may lie above it,
            # where error bars around the bar (negative, then) made matplotlib refuse the figure
            ax.errorbar(at, of, yerr=(of - low, high - of), fmt="none",
                        ecolor="black", capsize=2, lw=1)  # fmt: skip
        ax.axhline(100 * block["bar"], color="red", lw=1, ls="--")
        ax.set_xticks(x, sets, fontsize=8)
        lowest = min(100 * c["wilson_low"] for r in study["readings"].values()
                     for c in [*r["experiment1"], r["experiment2"]])  # fmt: skip
        ax.set_ylim(max(0.0, min(50.0, 5 * math.floor(lowest / 5) - 5)), 100)
        ax.set_title(f"{study['trials']} trials, {len(block['seeds'])} seeds", fontsize=9)
    axes[0][0].set_ylabel("pooled coverage (%), Wilson 95 %")
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    return fig


def run_seeds(
    out_dir: Path | str,
    config: Any,
    seeds: Sequence[int],
    scenario: Any = None,
    *,
    console: Any | None = None,
) -> dict[str, Any]:
    """:func:`~vrcatch_web.reproduce.reproduce` for every seed (``config.seed`` replaced),
    each into ``out_dir/seed-S``; returns and writes the combined results (module docstring).
    A seed already done there with the same configuration is read back, not run again."""
    from vrcatch_web import files, reproduce, world

    scenario = world.DEFAULT_SCENARIO if scenario is None else scenario
    seeds = list(seeds)
    if not seeds:
        raise ValueError("--seeds: no seed given")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    per_seed = []
    for i, seed in enumerate(seeds):
        cfg = dataclasses.replace(config, seed=seed)
        seed_dir = out / f"seed-{seed}"
        done = seed_dir / "results.json"
        if console is not None:
            console.rule(f"seed {seed} ({i + 1} of {len(seeds)})")
        if done.exists():
            previous = _read_seed_results(done)
            if previous.get("config", {}).get("seed") == seed and _same_run(
                previous, cfg, scenario
            ):
                if console is not None:
                    console.print(f"{done}: done already, read back")
                per_seed.append(previous)
                continue
            raise ValueError(
                f"{done} is from another configuration: choose another --out or remove it"
            )
        per_seed.append(reproduce.reproduce(seed_dir, cfg, scenario, console=console))
    block = aggregate(per_seed, seeds)
    results = {**per_seed[0], "seeds": block}
    files.write_json_atomic(
        out / "results.json", results, default=reproduce._json_default, allow_nan=True
    )
    fig = seeds_figure(block)
    files.save_figure(fig, out / "coverage-seeds.png")
    import matplotlib.pyplot as plt

    plt.close(fig)
    files.write_atomic(
        out / "report.md",
        "# Reproduction of the paper's experiments over several seeds\n\n"
        f"Each seed's own report, tables and plots are in `seed-S/`.\n\n{seeds_markdown(block)}\n"
        "![coverage over seeds](coverage-seeds.png)\n",
    )
    return results


def _read_seed_results(path: Path) -> dict[str, Any]:
    """A seed's earlier ``results.json``, read back; ``ValueError`` naming it when it is not the
    JSON object reproduce writes (a config, and a list of studies each with its trials)."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:
        raise ValueError(f"{path}: not a readable results file ({exc}); remove it") from None
    studies = data.get("studies") if isinstance(data, dict) else None
    if (
        not isinstance(data, dict)
        or not isinstance(data.get("config"), dict)
        or not isinstance(studies, list)
        or not studies
        or not all(isinstance(s, dict) and "trials" in s for s in studies)
    ):
        raise ValueError(
            f"{path}: not a seed's results (a config and its studies); remove it to run the "
            "seed again"
        )
    return data


def _same_run(previous: Mapping[str, Any], config: Any, scenario: Any) -> bool:
    """Whether a seed's earlier ``results.json`` was run with this configuration and scenario
    (and the simulated operator's parameters: :meth:`ReproduceConfig.to_dict` records them)."""
    fields = ("grasps", "test_sets", "test_size", "experiment2_throws", "train_mode", "ni_unit",
              "output_domain", "workspace", "outside", "fast_demos")  # fmt: skip
    c = previous.get("config", {})
    return (
        all(c.get(f) == getattr(config, f) for f in fields)
        # files written before demo_physics existed recorded their demonstrations on the paper model
        and c.get("demo_physics", "paper") == config.demo_physics
        and list(c.get("trials", [])) == list(config.trials)
        and c.get("max_iterations")
        == (
            None
            if config.max_iterations is None
            else {str(k): int(v) for k, v in config.max_iterations.items()}
        )
        and previous.get("scenario") == json.loads(json.dumps(scenario.to_dict()))
        and c.get("operator_params") == json.loads(json.dumps(config.to_dict()["operator_params"]))
    )
