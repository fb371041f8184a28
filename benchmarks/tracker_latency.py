"""Tracker latency: from a record's last byte written on the pty to the arm's new joint state.

The PATRIOT emulator writes records at 60 Hz and at a 1 kHz stress rate; the driver reads them
through pyserial on the pty's slave; a consumer thread (standing in for the control loop, woken
by the driver) maps the newest hand position into the robot frame and solves
``kinematics.ik_position``.  Per processed record: latency = joint state ready - last byte
written (both ``time.monotonic()``; the emulator runs in its own process).  Also measured in the same run: the driver alone (last byte
written -> record parsed and published) and ``ik_position`` alone, so the table shows where the
time goes.  Lag growth is the slope of latency over the run (ms per second): ~0 means no backlog.

A pty has no baud rate: the wire time of a real link (46-byte record at 115200 baud = 4.0 ms)
comes on top of these figures.

    .venv/bin/python benchmarks/tracker_latency.py [--seconds 3] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import threading
import time
from multiprocessing.connection import Connection

import numpy as np

from vrcatch_web import kinematics
from vrcatch_web.calibration import default_workspace_map
from vrcatch_web.inputs.emulator import PatriotEmulator
from vrcatch_web.inputs.patriot import DEFAULT_ITEMS, PatriotRecord, PatriotTracker, record_size


def _emulator_process(rate: float, conn: Connection) -> None:
    """Run the emulator in its own process (as a real unit is): no GIL shared with the driver."""
    emulator = PatriotEmulator(rate=rate, reset_delay=0.05, log_writes=True)
    conn.send(emulator.start())
    while (command := conn.recv()) != "stop":
        if command == "clear":
            emulator.write_log.clear()
    conn.send(list(emulator.write_log))
    emulator.stop()


def measure(rate: float, seconds: float) -> dict:
    parent, child = multiprocessing.Pipe()
    process = multiprocessing.get_context("fork").Process(
        target=_emulator_process, args=(rate, child), daemon=True
    )
    process.start()
    path = parent.recv()
    workspace_map = default_workspace_map()
    driver_done: dict[int, float] = {}

    def on_record(record: PatriotRecord) -> None:
        driver_done[record.frame_count] = time.monotonic()

    tracker = PatriotTracker(path, on_record=on_record)
    tracker.start()
    arm_done: list[tuple[int, float]] = []
    stop = threading.Event()

    def consumer() -> None:
        seen, q = 0, kinematics.HOME_Q.copy()
        while not stop.is_set():
            seen = tracker.wait_for_record(seen, 0.2)
            record = tracker.latest().get(1)
            if record is None:
                continue
            target = workspace_map.apply(record.position)
            q_new = kinematics.ik_position(target, q)
            if not np.isnan(q_new[0]):
                q = q_new
            arm_done.append((record.frame_count, time.monotonic()))

    thread = threading.Thread(target=consumer, daemon=True)
    time.sleep(0.3)  # settle after configuration
    parent.send("clear")
    time.sleep(0.05)
    driver_done.clear()
    thread.start()
    time.sleep(seconds)
    stop.set()
    thread.join()
    stats = tracker.stats()
    parent.send("stop")
    written = dict(parent.recv())
    tracker.stop()
    process.join(timeout=5)
    start = min(written.values())
    pairs = [(written[f], t) for f, t in arm_done if f in written]
    arm = np.array([t - w for w, t in pairs]) * 1000.0
    when = np.array([w - start for w, _ in pairs])
    driver = np.array([driver_done[f] - w for f, w in written.items() if f in driver_done]) * 1000
    slope = float(np.polyfit(when, arm, 1)[0]) if len(arm) > 10 else float("nan")
    quarter = max(1, len(arm) // 4)
    return {
        "rate_hz": rate,
        "records_written": len(written),
        "records_parsed": len(driver),
        "states_computed": len(arm),
        "resyncs": stats.resyncs,
        "driver_p50_ms": float(np.percentile(driver, 50)),
        "driver_p99_ms": float(np.percentile(driver, 99)),
        "arm_p50_ms": float(np.percentile(arm, 50)),
        "arm_p99_ms": float(np.percentile(arm, 99)),
        "arm_max_ms": float(arm.max()),
        "lag_growth_ms_per_s": slope,
        "arm_p50_first_quarter_ms": float(np.percentile(arm[:quarter], 50)),
        "arm_p50_last_quarter_ms": float(np.percentile(arm[-quarter:], 50)),
    }


def ik_alone(n: int = 300) -> float:
    workspace_map = default_workspace_map()
    p = workspace_map.apply(np.array([0.5, 0.1, -0.05]))
    q = kinematics.HOME_Q
    t0 = time.perf_counter()
    for _ in range(n):
        kinematics.ik_position(p, q)
    return (time.perf_counter() - t0) / n * 1000.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--json", type=str, default=None, help="also write the results here")
    args = parser.parse_args()
    wire_ms = record_size(DEFAULT_ITEMS, "binary") * 10 / 115200 * 1000
    results = {
        "ik_position_alone_ms": ik_alone(),
        "wire_time_115200_ms": wire_ms,
        "runs": [measure(rate, args.seconds) for rate in (60.0, 1000.0)],
    }
    text = json.dumps(results, indent=2)
    print(text)
    if args.json:
        with open(args.json, "w") as f:
            f.write(text + "\n")
    try:
        from rich.console import Console
        from rich.table import Table
    except ImportError:  # pragma: no cover
        return
    table = Table(title="PATRIOT emulator -> pty -> driver -> map -> ik_position (ms)")
    for col in (
        "rate Hz",
        "written",
        "states",
        "driver p50",
        "driver p99",
        "arm p50",
        "arm p99",
        "lag growth ms/s",
    ):
        table.add_column(col, justify="right")
    for r in results["runs"]:
        table.add_row(
            f"{r['rate_hz']:g}",
            str(r["records_written"]),
            str(r["states_computed"]),
            f"{r['driver_p50_ms']:.3f}",
            f"{r['driver_p99_ms']:.3f}",
            f"{r['arm_p50_ms']:.3f}",
            f"{r['arm_p99_ms']:.3f}",
            f"{r['lag_growth_ms_per_s']:+.4f}",
        )
    console = Console()
    console.print(table)
    console.print(
        f"ik_position alone: {results['ik_position_alone_ms']:.3f} ms; "
        f"wire time of one record at 115200 baud (not on a pty): {wire_ms:.1f} ms"
    )


if __name__ == "__main__":
    main()
