"""Cost of recording one throw (~1 s at 240 Hz) and of loading a paper-sized session.

The recorder runs when a throw ends, from the control loop's thread, so an append must take only
a few milliseconds.  Baselines measured in the same run: the bare disk floor (``os.write`` +
``os.fsync`` of the same bytes) and the standard library's ``json.dumps`` of the same record
(what orjson replaced).  Prints a table and, last, one JSON line.

    .venv/bin/python benchmarks/session_append.py [--throws 200] [--samples 240]
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.table import Table

from vrcatch_web.sessions import SessionWriter, ThrowRecord, load_session


def make_record(throw_id: int, samples: int, rng: np.random.Generator) -> ThrowRecord:
    hand = rng.normal(size=(samples, 3))
    hand[:5] = np.nan
    return ThrowRecord(
        id=throw_id,
        seed=throw_id,
        start=[3.0, 0.0, 1.0],
        velocity=rng.normal(size=3),
        outcome="caught",
        catch_time=0.8,
        catch_tcp=rng.normal(size=3),
        time_scale=1.0,
        series={
            "t": np.arange(samples) / 240.0,
            "ball": rng.normal(size=(samples, 3)),
            "hand": hand,
            "grip": (np.arange(samples) > samples // 2).astype(float),
            "q": rng.normal(size=(samples, 6)),
        },
        controller="operator",
    )


def stats_ms(samples: list[float]) -> dict[str, float]:
    arr = np.asarray(samples) * 1e3
    return {
        "p50_ms": float(np.percentile(arr, 50)),
        "p99_ms": float(np.percentile(arr, 99)),
        "max_ms": float(arr.max()),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--throws", type=int, default=200)
    parser.add_argument("--samples", type=int, default=240, help="samples per throw")
    parser.add_argument("--load-throws", type=int, default=600, help="session size for loading")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    series_of = [make_record(0, args.samples, rng).series for _ in range(8)]

    build, append, disk, stdlib = [], [], [], []
    with tempfile.TemporaryDirectory(dir=".") as tmp:
        base = Path(tmp)
        meta = {"scenario": {}, "input": "simulated"}
        with SessionWriter.create("bench", meta=meta, sessions_dir=base) as writer:
            raw_fd = os.open(base / "raw.jsonl", os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
            for i in range(args.throws):
                series = {k: np.array(v) for k, v in series_of[i % 8].items()}
                t0 = time.perf_counter()
                record = ThrowRecord(
                    id=i,
                    seed=i,
                    start=[3.0, 0.0, 1.0],
                    velocity=rng.normal(size=3),
                    outcome="caught",
                    catch_time=0.8,
                    catch_tcp=rng.normal(size=3),
                    time_scale=1.0,
                    series=series,
                    controller="operator",
                )
                t1 = time.perf_counter()
                writer.append(record)
                t2 = time.perf_counter()
                line = record.to_json_line()
                t3 = time.perf_counter()
                os.write(raw_fd, line)
                os.fsync(raw_fd)
                t4 = time.perf_counter()
                json.dumps(record.to_json_dict(), allow_nan=False)
                t5 = time.perf_counter()
                build.append(t1 - t0)
                append.append(t2 - t1)
                disk.append(t4 - t3)
                stdlib.append(t5 - t4)
            os.close(raw_fd)
            line_bytes = len(line)

        with SessionWriter.create("load", meta=meta, sessions_dir=base) as writer:
            for i in range(args.load_throws):
                writer.append(make_record(i, args.samples, rng))
        t0 = time.perf_counter()
        session = load_session(base / "load")
        load_s = time.perf_counter() - t0
        assert len(session.throws) == args.load_throws

    result = {
        "benchmark": "session_append",
        "samples_per_throw": args.samples,
        "throws": args.throws,
        "record_bytes": line_bytes,
        "build_record": stats_ms(build),
        "append": stats_ms(append),
        "baseline_write_fsync": stats_ms(disk),
        "baseline_stdlib_json_encode": stats_ms(stdlib),
        "append_over_write_fsync_p50": float(np.median(append) / np.median(disk)),
        "load_session_s": load_s,
        "load_throws": args.load_throws,
    }
    table = Table(title=f"recording one throw of {args.samples} samples ({line_bytes} bytes)")
    for column in ("step", "p50 ms", "p99 ms", "max ms"):
        table.add_column(column, justify="right" if column != "step" else "left")
    for label, key in [
        ("build ThrowRecord (validate, copy)", "build_record"),
        ("SessionWriter.append (encode, write, fsync)", "append"),
        ("baseline: os.write + fsync only", "baseline_write_fsync"),
        ("baseline: stdlib json.dumps only", "baseline_stdlib_json_encode"),
    ]:
        row = result[key]
        table.add_row(label, *(f"{row[k]:.2f}" for k in ("p50_ms", "p99_ms", "max_ms")))
    console = Console()
    console.print(table)
    console.print(
        f"append / bare write+fsync (p50): {result['append_over_write_fsync_p50']:.2f}x; "
        f"load_session of {args.load_throws} throws: {load_s:.2f} s"
    )
    print(json.dumps(result))


if __name__ == "__main__":
    main()
