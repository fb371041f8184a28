"""How long each study takes at its default size (the goal: under 10 minutes each on 2 cores).

Runs every study (or those named) from scratch into ``--out`` (a fresh directory per study, so
nothing is reused), in ``--jobs`` worker processes, and reports per study: wall time, its ratio
to the 10-minute budget, the summed compute time of its points and the parallel speed-up
(summed point time / wall time), measured in the same run.  Prints JSON and a table; with
``--json PATH`` also writes the JSON; with ``--img DIR`` copies each study's plot there.

    .venv/bin/python benchmarks/studies.py --out /tmp/studies-bench --jobs 2 --img docs/img
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import time
from pathlib import Path

from vrcatch_web import studies

BUDGET_SECONDS = 600.0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", default=list(studies.STUDIES), help="studies to time")
    parser.add_argument("--out", type=Path, required=True, help="scratch directory")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--json", type=Path, default=None, help="also write the JSON here")
    parser.add_argument("--img", type=Path, default=None, help="copy the plots here")
    args = parser.parse_args(argv)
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
