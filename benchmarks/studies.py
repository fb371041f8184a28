"""How long each study takes at its default size (the goal: under 10 minutes each on 2 cores).

Runs every study (or those named) from scratch into ``--out`` (a fresh directory per study, so
nothing is reused), in ``--jobs`` worker processes, and reports per study: wall time, its ratio
to the 10-minute budget, the summed compute time of its points and the parallel speed-up
(summed point time / wall time), measured in the same run.  Prints JSON and a table; with
``--json PATH`` also writes the JSON; with ``--img DIR`` copies each study's plot there.

``--budget`` measures instead what justifies :data:`vrcatch_web.studies.TRAIN_EVALUATIONS`:
Experiment 2 coverage (1,000 throws) of one learned point against the number of training
evaluations, for several N, seeds and both output domains (the table in docs/studies.md); its
grid runs through joblib (loky) too.

``--backends`` times the runners on the ``min-demos`` grid at its default size, in the same run:
the runner before joblib (``backend="pool"``, a ``ProcessPoolExecutor``: the baseline), joblib
on loky (the goal: no slower) and joblib on a dask ``LocalCluster`` of ``--jobs`` single-thread
worker processes (its start-up reported apart).  Each backend writes a fresh directory; the
report gives each wall time, its ratio to the baseline's, the summed point time (CPU seconds)
and whether every point's JSON equals the baseline's (timings aside).  ``--repeat R`` runs the
three R times, each round starting with the next backend, and reports the median;
``--seeds K`` runs a smaller grid (K seeds).

    .venv/bin/python benchmarks/studies.py --out /tmp/studies-bench --jobs 2 --img docs/img
    .venv/bin/python benchmarks/studies.py --budget --jobs 2
    .venv/bin/python benchmarks/studies.py --learners --seeds 1

``--learners`` times one ``min-demos --learner`` point per learner and N (random sampling, seed
0..K-1, one process, one thread), beside the point of the study without ``--learner`` (the
paper's network in fast mode: the baseline) measured in the same run, and the demonstrations of
each chosen-throws sampling up to the largest N; from these it projects the full grid (every
learner and sampling, N in 5..200, 10 seeds) on ``--jobs`` workers against the 30-minute goal.
    .venv/bin/python benchmarks/studies.py --backends --out /tmp/studies-backends --jobs 2
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import sys
import time
from pathlib import Path

import joblib
import numpy as np

from vrcatch_web import studies

BUDGET_SECONDS = 600.0
#: the --budget grid
BUDGET_NS = (10, 20, 50, 100, 200)
BUDGET_EVALUATIONS = (300, 1000)
BUDGET_DOMAINS = ("trajectories", "torus")


def _emit_json(report: dict, json_path: Path | None) -> None:
    """Print the report as JSON, and write it to ``json_path`` if given."""
    text = json.dumps(report, indent=1)
    print(text)
    if json_path is not None:
        json_path.write_text(text + "\n")


def _budget_point(job: tuple[int, int, int, str]) -> dict:
    studies._worker_init()
    n, evaluations, seed, domain = job
    params = {"throws": 1000, "train_evaluations": evaluations, "output_domain": domain}
    result = studies._learned_point(n, seed, params, with_oracle=False)
    return {
        "n": n,
        "evaluations": evaluations,
        "seed": seed,
        "output_domain": result["output_domain"],
        "coverage": result["coverage"],
        "eqma_m": result["eqma_m"],
        "train_s": result["seconds"]["train"],
    }


def budget(seeds: int, jobs: int, json_path: Path | None) -> int:
    """Coverage against the training budget (``--budget``): JSON and a table."""
    grid = [
        (n, e, s, d)
        for d in BUDGET_DOMAINS
        for s in range(seeds)
        for n in BUDGET_NS
        for e in BUDGET_EVALUATIONS
    ]
    started = time.perf_counter()
    with joblib.parallel_config(backend="loky", inner_max_num_threads=1):
        points = joblib.Parallel(n_jobs=jobs, batch_size=4)(
            joblib.delayed(_budget_point)(job) for job in grid
        )
    rows = []
    for d in BUDGET_DOMAINS:
        for n in BUDGET_NS:
            for e in BUDGET_EVALUATIONS:
                part = [
                    p for p in points if (p["output_domain"], p["n"], p["evaluations"]) == (d, n, e)
                ]
                cov = [p["coverage"] for p in part]
                rows.append(
                    {
                        "output_domain": d,
                        "n": n,
                        "evaluations": e,
                        "seeds": len(part),
                        "mean": statistics.mean(cov),
                        "std": statistics.stdev(cov) if len(cov) > 1 else 0.0,
                        "min": min(cov),
                        "train_s": round(statistics.mean(p["train_s"] for p in part), 3),
                    }
                )
    report = {"seeds": seeds, "jobs": jobs, "wall_s": round(time.perf_counter() - started, 1)}
    report.update(rows=rows, points=points)
    _emit_json(report, json_path)
    print(f"\n{'domain':13} {'N':>4} {'evals':>6} {'mean':>6} {'std':>6} {'min':>6} {'train s':>8}")
    for r in rows:
        print(
            f"{r['output_domain']:13} {r['n']:4d} {r['evaluations']:6d} {r['mean']:6.3f} "
            f"{r['std']:6.3f} {r['min']:6.3f} {r['train_s']:8.2f}"
        )
    return 0


#: the --backends comparison: the baseline first
COMPARED_BACKENDS = ("pool", "loky", "dask")


def _points_without_timings(out: Path) -> dict[str, dict]:
    """Every stored point of ``out``, its timings removed (they differ from run to run)."""
    stored = {}
    for path in sorted((out / "points").glob("*.json")):
        data = json.loads(path.read_text())
        data.pop("seconds", None)
        data["result"].pop("seconds", None)
        stored[path.name] = data
    return stored


def _point_seconds(out: Path) -> float:
    """The summed compute time of the points stored under ``out`` (each measured in its worker)."""
    return sum(float(json.loads(p.read_text())["seconds"]) for p in (out / "points").glob("*.json"))


def _time_backend(backend: str, out: Path, jobs: int, seeds: int | None) -> dict:
    """One from-scratch ``min-demos`` run on ``backend``: wall time, point time, start-up."""
    shutil.rmtree(out, ignore_errors=True)
    entry: dict = {"backend": backend}
    cluster = None
    try:
        scheduler = None
        if backend == "dask":
            import distributed

            started = time.perf_counter()
            cluster = distributed.LocalCluster(
                n_workers=jobs, threads_per_worker=1, processes=True, dashboard_address=None
            )
            entry["cluster_start_s"] = round(time.perf_counter() - started, 2)
            scheduler = cluster.scheduler_address
        started = time.perf_counter()
        result = studies.run_study(
            "min-demos", out, seeds=seeds, jobs=jobs, backend=backend, scheduler=scheduler
        )
        entry["wall_s"] = round(time.perf_counter() - started, 2)
    finally:
        if cluster is not None:
            cluster.close()
    entry["points"] = len(result.points)
    entry["point_compute_s"] = round(_point_seconds(out), 2)
    return entry


def backends(
    out_dir: Path, jobs: int, repeat: int, seeds: int | None, json_path: Path | None
) -> int:
    """``--backends``: the min-demos grid on pool, loky and dask, in turn; JSON and a table."""
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    runs: dict[str, list[dict]] = {b: [] for b in COMPARED_BACKENDS}
    same: dict[str, bool] = {}
    for r in range(repeat):
        # each round starts with another backend, so a drift in the machine's load (or a cache
        # warmed by the first) does not favour one backend in every round
        shift = r % len(COMPARED_BACKENDS)
        for backend in COMPARED_BACKENDS[shift:] + COMPARED_BACKENDS[:shift]:
            entry = _time_backend(backend, out_dir / f"{backend}-{r}", jobs, seeds)
            runs[backend].append(entry)
            print(json.dumps(entry), file=sys.stderr, flush=True)
    baseline = _points_without_timings(out_dir / "pool-0")
    rows = []
    for backend, entries in runs.items():
        if backend != "pool":
            same[backend] = all(
                _points_without_timings(out_dir / f"{backend}-{r}") == baseline
                for r in range(repeat)
            )
        wall = statistics.median(e["wall_s"] for e in entries)
        row = {
            "backend": backend,
            "points": entries[0]["points"],
            "wall_s": round(wall, 2),
            "walls_s": [e["wall_s"] for e in entries],
            "point_compute_s": round(statistics.median(e["point_compute_s"] for e in entries), 2),
            "same_points_as_pool": same.get(backend, True),
        }
        if "cluster_start_s" in entries[0]:
            row["cluster_start_s"] = round(
                statistics.median(e["cluster_start_s"] for e in entries), 2
            )
        rows.append(row)
    base = rows[0]["wall_s"]
    for row in rows:
        row["ratio_to_pool"] = round(row["wall_s"] / base, 3) if base else None
    report = {
        "study": "min-demos",
        "jobs": jobs,
        "repeat": repeat,
        "seeds": seeds or studies.STUDIES["min-demos"].default_seeds,
        "cpu_count": os.cpu_count(),
        "load_average_at_start": load,
        "rows": rows,
    }
    _emit_json(report, json_path)
    print(f"\n{'backend':8} {'points':>6} {'wall s':>8} {'x pool':>7} {'cpu s':>8} {'same':>5}")
    for r in rows:
        print(
            f"{r['backend']:8} {r['points']:6d} {r['wall_s']:8.1f} {r['ratio_to_pool']:7.3f} "
            f"{r['point_compute_s']:8.1f} {r['same_points_as_pool']!s:>5}"
        )
    return 0 if all(same.values()) else 1


LEARNER_NS = (5, 10, 20, 30, 50, 100, 200)
GRID_SEEDS = 10
GOAL_SECONDS = 1800.0


def _grid_seconds(ns: tuple[int, ...], timed: list[float]) -> np.ndarray:
    """Point seconds at every N of :data:`LEARNER_NS` from those timed at ``ns``: measured where
    timed, linear in N between them and beyond them (the training grows with N), never below
    the fastest timed point."""
    grid = np.asarray(LEARNER_NS, float)
    if len(ns) == 1:
        return np.full(len(grid), timed[0])
    line = np.polyval(np.polyfit(ns, timed, 1), grid)
    inside = (grid >= min(ns)) & (grid <= max(ns))
    return np.maximum(np.where(inside, np.interp(grid, ns, timed), line), min(timed))


def learners_report(
    seeds: int, jobs: int, json_path: Path | None, ns: tuple[int, ...] = LEARNER_NS
) -> int:
    """``--learners``: seconds per study point per learner and N (``ns``; the Ns not timed are
    estimated by :func:`_grid_seconds` for the projection), the baseline beside; the projected
    wall time of the full grid.  JSON and a table."""
    from vrcatch_web import learners

    studies._worker_init()
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    throws = studies.STUDIES["min-demos"].defaults["throws"]
    # untimed warm-up: torch's import (the baseline's fast mode), the compiled kernels, scipy
    # and scikit-learn load once per process and would otherwise land on the first points
    warm = {"n": 5, "throws": 50, "train_evaluations": 10}
    studies._learned_point(5, 0, warm)
    for learner in learners.LEARNERS:
        studies._learner_point(5, 0, {**warm, "learner": learner})
    studies._STREAMS.clear()
    rows = []
    for learner in ("baseline", *learners.LEARNERS):
        for n in ns:
            times = []
            for seed in range(seeds):
                params = {"n": n, "throws": throws, "train_evaluations": studies.TRAIN_EVALUATIONS}
                started = time.perf_counter()
                if learner == "baseline":
                    studies._learned_point(n, seed, params)
                else:
                    studies._learner_point(n, seed, {**params, "learner": learner})
                times.append(time.perf_counter() - started)
            rows.append({"learner": learner, "n": n, "point_s": round(statistics.mean(times), 3)})
            print(json.dumps(rows[-1]), file=sys.stderr, flush=True)
    per_learner = {}  # seconds of one seed's points at every N of the grid
    for learner in ("baseline", *learners.LEARNERS):
        timed = [r["point_s"] for r in rows if r["learner"] == learner]
        per_learner[learner] = round(float(sum(_grid_seconds(ns, timed))), 2)
    base = per_learner["baseline"]
    demo = {}
    for sampling in studies.SAMPLINGS[1:]:
        studies._STREAMS.clear()
        started = time.perf_counter()
        studies.chosen_demonstrations(sampling, max(LEARNER_NS), 0)
        demo[sampling] = round(time.perf_counter() - started, 2)
    samplings = len(studies.SAMPLINGS)
    # every point of a seed trains its learner; a chosen stream is computed once per seed and
    # worker (at most jobs times), here counted once per seed per worker
    grid_cpu = GRID_SEEDS * samplings * sum(
        v for k, v in per_learner.items() if k != "baseline"
    ) + GRID_SEEDS * min(jobs, len(LEARNER_NS)) * sum(demo.values())
    report = {
        "seeds_timed": seeds,
        "jobs": jobs,
        "throws": throws,
        "cpu_count": os.cpu_count(),
        "load_average_at_start": load,
        "ns_timed": list(ns),
        "rows": rows,
        "seconds_per_seed_all_ns": per_learner,
        "ratio_to_baseline": {k: round(v / base, 2) for k, v in per_learner.items()},
        "chosen_stream_to_200_s": demo,
        "full_grid": {
            "learners": len(learners.LEARNERS),
            "samplings": samplings,
            "ns": list(LEARNER_NS),
            "seeds": GRID_SEEDS,
            "points": len(learners.LEARNERS) * samplings * len(LEARNER_NS) * GRID_SEEDS,
            "cpu_s": round(grid_cpu, 1),
            "projected_wall_s": round(grid_cpu / jobs, 1),
            "goal_s": GOAL_SECONDS,
            "fits": grid_cpu / jobs < GOAL_SECONDS,
        },
    }
    _emit_json(report, json_path)
    print(f"\n{'learner':10} " + " ".join(f"{n:>7}" for n in ns) + " grid s  x base")
    for learner, total in per_learner.items():
        cells = [r["point_s"] for r in rows if r["learner"] == learner]
        print(
            f"{learner:10} " + " ".join(f"{c:7.2f}" for c in cells) + f" {total:7.1f} "
            f"{report['ratio_to_baseline'][learner]:6.2f}"
        )
    grid = report["full_grid"]
    print(
        f"full grid: {grid['points']} points, {grid['cpu_s']:.0f} CPU s, "
        f"{grid['projected_wall_s']:.0f} s on {jobs} jobs (goal {GOAL_SECONDS:.0f} s)"
    )
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", default=list(studies.STUDIES), help="studies to time")
    parser.add_argument("--out", type=Path, default=None, help="scratch directory (timing)")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--json", type=Path, default=None, help="also write the JSON here")
    parser.add_argument("--img", type=Path, default=None, help="copy the plots here")
    parser.add_argument(
        "--budget", action="store_true", help="coverage against the training budget instead"
    )
    parser.add_argument(
        "--seeds",
        type=int,
        default=None,
        help="seeds for --budget (default 10) or --backends (default the study's, 10)",
    )
    parser.add_argument(
        "--backends", action="store_true", help="min-demos on pool, loky and dask instead"
    )
    parser.add_argument("--repeat", type=int, default=1, help="rounds of --backends (median)")
    parser.add_argument(
        "--learners",
        action="store_true",
        help="seconds per min-demos --learner point per learner (--seeds K, default 1)",
    )
    parser.add_argument(
        "--ns",
        default=",".join(map(str, LEARNER_NS)),
        help="the Ns --learners times (comma-separated; the others are interpolated)",
    )
    args = parser.parse_args(argv)
    if args.jobs < 1 or (args.seeds is not None and args.seeds < 1) or args.repeat < 1:
        parser.error("--jobs, --seeds and --repeat must be >= 1")
    if args.budget:
        return budget(args.seeds or 10, args.jobs, args.json)
    if args.learners:
        ns = tuple(sorted(int(n) for n in args.ns.split(",") if n.strip()))
        return learners_report(args.seeds or 1, args.jobs, args.json, ns)
    if args.out is None:
        parser.error("--out is required (except with --budget)")
    if args.backends:
        return backends(args.out, args.jobs, args.repeat, args.seeds, args.json)
    unknown = [n for n in args.names if n not in studies.STUDIES]
    if unknown:
        parser.error(f"unknown studies {unknown}; known: {list(studies.STUDIES)}")
    report = {
        "jobs": args.jobs,
        "cpu_count": os.cpu_count(),
        "budget_s": BUDGET_SECONDS,
        "studies": [],
    }
    for name in args.names:
        out = args.out / name
        shutil.rmtree(out, ignore_errors=True)
        started = time.perf_counter()
        result = studies.run_study(name, out, jobs=args.jobs)
        wall = time.perf_counter() - started
        point_seconds = 0.0
        for path in (out / "points").glob("*.json"):
            point_seconds += float(json.loads(path.read_text())["seconds"])
        entry = {
            "study": name,
            "points": len(result.points),
            "seeds": result.summary["seeds"],
            "wall_s": round(wall, 2),
            "fraction_of_budget": round(wall / BUDGET_SECONDS, 3),
            "point_compute_s": round(point_seconds, 2),
            "parallel_speedup": round(point_seconds / wall, 2) if wall else None,
            "within_budget": wall <= BUDGET_SECONDS,
        }
        report["studies"].append(entry)
        if args.img is not None:
            args.img.mkdir(parents=True, exist_ok=True)
            shutil.copy(result.files["png"], args.img / f"study-{name}.png")
        print(json.dumps(entry), file=sys.stderr, flush=True)
    _emit_json(report, args.json)
    print(f"\n{'study':16} {'points':>6} {'wall s':>8} {'budget':>7} {'cpu s':>8} {'speedup':>7}")
    for e in report["studies"]:
        print(
            f"{e['study']:16} {e['points']:6d} {e['wall_s']:8.1f} {e['fraction_of_budget']:7.1%} "
            f"{e['point_compute_s']:8.1f} {e['parallel_speedup']:7.2f}"
        )
    return 0 if all(e["within_budget"] for e in report["studies"]) else 1


if __name__ == "__main__":
    raise SystemExit(main())
