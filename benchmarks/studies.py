"""How long each study takes at its default size (the goal: under 10 minutes each on 2 cores).

Runs every study (or those named) from scratch into ``--out`` (a fresh directory per study, so
nothing is reused), in ``--jobs`` worker processes, and reports per study: wall time, its ratio
to the 10-minute budget, the summed compute time of its points and the parallel speed-up
(summed point time / wall time), measured in the same run.  Prints JSON and a table; with
``--json PATH`` also writes the JSON; with ``--img DIR`` copies each study's plot there.

``--budget`` measures instead what justifies :data:`vrcatch_web.studies.TRAIN_EVALUATIONS`:
Experiment 2 coverage (1,000 throws) of one learned point against the number of training
evaluations, for several N, seeds and both output domains (the table in docs/studies.md).

    .venv/bin/python benchmarks/studies.py --out /tmp/studies-bench --jobs 2 --img docs/img
    .venv/bin/python benchmarks/studies.py --budget --jobs 2
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import shutil
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from vrcatch_web import studies

BUDGET_SECONDS = 600.0
#: the --budget grid
BUDGET_NS = (10, 20, 50, 100, 200)
BUDGET_EVALUATIONS = (300, 1000)
BUDGET_DOMAINS = ("trajectories", "torus")


def _budget_point(job: tuple[int, int, int, str]) -> dict:
    import torch

    torch.set_num_threads(1)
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
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(jobs, mp_context=context) as pool:
        points = list(pool.map(_budget_point, grid, chunksize=4))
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
    text = json.dumps(report, indent=1)
    print(text)
    if json_path is not None:
        json_path.write_text(text + "\n")
    print(f"\n{'domain':13} {'N':>4} {'evals':>6} {'mean':>6} {'std':>6} {'min':>6} {'train s':>8}")
    for r in rows:
        print(
            f"{r['output_domain']:13} {r['n']:4d} {r['evaluations']:6d} {r['mean']:6.3f} "
            f"{r['std']:6.3f} {r['min']:6.3f} {r['train_s']:8.2f}"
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
    parser.add_argument("--seeds", type=int, default=10, help="seeds for --budget (default 10)")
    args = parser.parse_args(argv)
    if args.jobs < 1 or args.seeds < 1:
        parser.error("--jobs and --seeds must be >= 1")
    if args.budget:
        return budget(args.seeds, args.jobs, args.json)
    if args.out is None:
        parser.error("--out is required (except with --budget)")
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
    text = json.dumps(report, indent=1)
    print(text)
    if args.json is not None:
        args.json.write_text(text + "\n")
    print(f"\n{'study':16} {'points':>6} {'wall s':>8} {'budget':>7} {'cpu s':>8} {'speedup':>7}")
    for e in report["studies"]:
        print(
            f"{e['study']:16} {e['points']:6d} {e['wall_s']:8.1f} {e['fraction_of_budget']:7.1%} "
            f"{e['point_compute_s']:8.1f} {e['parallel_speedup']:7.2f}"
        )
    return 0 if all(e["within_budget"] for e in report["studies"]) else 1


if __name__ == "__main__":
    raise SystemExit(main())
