"""Soak test of the app (issue 13): throws for a long time while the loop process is killed,
the page is reloaded and (with ``--input patriot``) the tracker misbehaves.

Runs the real app (:class:`vrcatch_web.app.server.CatchApp`: viser server with a token, scene,
panel, session recorder on disk, the control loop in its own process, restarted when it dies)
with headless Chromium showing the page through the token URL, auto-throwing balls for the whole
run.  Meanwhile, at random moments (``--seed``):

* the loop process is killed with SIGKILL (the app restarts it; the throw in flight is lost);
* the page is reloaded in Chromium (each time the run waits for the new client to connect);
* with ``--input patriot``, PATRIOT faults are injected through the emulator the app reads
  (garbage, a cut record, a NaN record, a 2.5 s stall, a 3 s stalled stream, an unplug).  With
  the default ``--input simulated`` (the simulated operator catches) no PATRIOT is in play and
  no tracker faults are injected: the report says so.

Reported: throws started (launched by the loop), recorded (on disk, read back from the
session), lost (counted by the app when a loop died with a throw in the air); the only loss
allowed is one throw per kill.  How long each restart kept the loop still (kill to the
first tick of the new loop process), p50 and max.  Tick cost p50/p99 over the whole run and dropped ticks, with a
headless baseline measured in the same run (the same loop and simulated operator on a simulated
clock: no server, no browser, no kills) and their ratio.  The app process's memory (RSS) at the
start (after the first throw is on disk) and at the end, against :data:`RSS_GROWTH_BOUND_MB`,
and the loop process's at the end.

Prints JSON then a table.  Usage:
``python benchmarks/soak.py [--seconds 600] [--input simulated|patriot] [--seed 0] [--json F]``.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import signal
import sys
import tempfile
import time
from collections import deque
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from control_loop import percentiles  # one percentile helper for the benchmarks

from vrcatch_web import control, sessions, world
from vrcatch_web.app.browser import free_port, launch_chromium
from vrcatch_web.app.server import CatchApp
from vrcatch_web.inputs.base import open_input

#: the app process may grow at most this much (MiB) from the start of the run to its end: the
#: scene keeps one marker per throw and the recorder an index entry, a few kB per throw; what
#: is more is a leak (a dead loop's pipes, threads or buffers kept, a reloaded client's state)
RSS_GROWTH_BOUND_MB = 64.0
#: seconds an outcome may take on a busy machine (a restart imports numpy and the loop)
WAIT = 120.0
#: the session the soak records into
SESSION = "soak"


def rss_mb(pid: int | None = None) -> float:
    """Resident memory of a process (this one by default), MiB, from ``/proc``."""
    text = Path(f"/proc/{pid or 'self'}/status").read_text()
    line = next(line for line in text.splitlines() if line.startswith("VmRSS:"))
    return int(line.split()[1]) / 1024.0


def baseline(seconds: float) -> dict:
    """Tick cost of the same loop and simulated operator headless (``SimClock``)."""
    clock = control.SimClock()
    scenario = world.DEFAULT_SCENARIO
    device = open_input("simulated", scenario=scenario, clock=clock)
    loop = control.ControlLoop(scenario, device, clock=clock, rng=np.random.default_rng(1))
    loop.stats.tick_cost = deque(maxlen=10**7)
    loop.submit(control.AutoThrow(100_000, pause=0.2))
    loop.run_for(seconds)
    return {**percentiles(loop.stats.tick_cost), "throws": loop.counters["throws"]}


def schedule(rng: np.random.Generator, seconds: float, n: int) -> list[float]:
    """``n`` random moments in the middle 80 % of the run, in order."""
    return sorted(rng.uniform(0.1 * seconds, 0.9 * seconds, size=n).tolist())


def soak(seconds: float, input_kind: str, seed: int, tmp: Path) -> dict:
    """Run the soak for ``seconds`` and return its figures."""
    from playwright.sync_api import sync_playwright

    rng = np.random.default_rng(seed)
    kills_at = schedule(rng, seconds, max(2, round(seconds / 60.0)))
    reloads_at = schedule(rng, seconds, max(2, round(seconds / 60.0)))
    faults_at = schedule(rng, seconds, max(3, round(seconds / 20.0)))
    emulator = None
    spec = "simulated"
    if input_kind == "patriot":
        from vrcatch_web.inputs.emulator import PatriotEmulator

        link = tmp / "patriot"
        emulator = PatriotEmulator(reset_delay=0.2, rate=120.0, link=link, seed=seed)
        emulator.start()
        spec = f"patriot:{link}"
    faults = (
        ("garbage", lambda e: e.inject_garbage()),
        ("truncated", lambda e: e.inject_truncated()),
        ("nan", lambda e: e.inject_nan()),
        ("stall 2.5 s", lambda e: e.stall(2.5)),
        ("stalled stream 3 s", lambda e: e.stall_stream(3.0)),
        ("unplug 0.5 s", lambda e: e.disconnect(reconnect_after=0.5)),
    )
    injected: list[str] = []
    app = CatchApp(
        port=free_port(),
        input_spec=spec,
        session=SESSION,
        sessions_dir=tmp / "sessions",
        models_dir=tmp / "models",
        results_dir=tmp / "results",
        seed=seed,
        token="soak-token",
    )
    loop = app.loop
    loop.stats.tick_cost = deque(maxlen=10**7)  # the whole run, across restarts
    app.start()
    try:
        with sync_playwright() as p:
            browser = launch_chromium(p)
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            page.set_default_timeout(WAIT * 1000)
            page.goto(app.url)
            control.wait_until(lambda: len(app.server.get_clients()) >= 1, WAIT)
            clients_seen = set(app.server.get_clients())

            def keep_throwing() -> None:
                if loop.alive and not loop.busy:  # a series ends with a killed loop: again
                    loop.submit(control.AutoThrow(100_000, pause=0.2))

            keep_throwing()
            control.wait_until(lambda: app.recorder.count >= 1, WAIT)
            rss_start = rss_mb()
            kills = reloads = reconnected = 0
            downtimes: list[float] = []
            t0 = time.monotonic()
            # (until every scheduled event has happened: a slow restart may push them late)
            while (
                (now := time.monotonic() - t0) < seconds
                or kills_at
                or reloads_at
                or (faults_at and emulator is not None)
            ):
                if kills_at and now >= kills_at[0]:
                    kills_at.pop(0)
                    restarts, ticks = loop.restarts, loop.stats.ticks
                    killed_at = time.monotonic()
                    os.kill(loop.process.pid, signal.SIGKILL)
                    kills += 1
                    if control.wait_until(
                        lambda r=restarts, k=ticks: loop.restarts > r and loop.stats.ticks > k,
                        WAIT,
                    ):  # the new loop ticks: how long the arm stood still
                        downtimes.append(time.monotonic() - killed_at)
                if reloads_at and now >= reloads_at[0]:
                    reloads_at.pop(0)
                    page.reload()
                    reloads += 1
                    if control.wait_until(
                        lambda seen=clients_seen: bool(set(app.server.get_clients()) - seen),
                        WAIT,
                    ):
                        reconnected += 1
                    clients_seen |= set(app.server.get_clients())
                if faults_at and now >= faults_at[0]:
                    faults_at.pop(0)
                    if emulator is not None:
                        name, inject = faults[int(rng.integers(len(faults)))]
                        inject(emulator)
                        injected.append(name)
                keep_throwing()
                time.sleep(0.25)
            wall = time.monotonic() - t0
            loop.submit(control.StopAuto())
            idle = loop.wait_idle(WAIT)
            rss_end = rss_mb()
            child_rss = rss_mb(loop.process.pid) if loop.alive else float("nan")
            clients_at_end = len(app.server.get_clients())
            browser.close()
        started, lost = loop.throws_started, loop.throws_lost
        stats = loop.stats
        ticks_summary = percentiles(stats.tick_cost)
        dropped, ticks = stats.dropped_ticks, stats.ticks
        restarts = loop.restarts
    finally:
        app.stop()
        if emulator is not None:
            emulator.stop()
    recorded = len(sessions.load_session(SESSION, sessions_dir=tmp / "sessions").throws)
    return {
        "seconds": wall,
        "input": spec if emulator is None else "patriot (emulator)",
        "patriot_faults": injected if emulator is not None else "none: no PATRIOT in play",
        "kills": kills,
        "restarts": restarts,
        "restart_downtime_s": {
            "p50": float(np.median(downtimes)) if downtimes else float("nan"),
            "max": max(downtimes, default=float("nan")),
            "n": len(downtimes),
        },
        "reloads": reloads,
        "reloads_reconnected": reconnected,
        "clients_at_end": clients_at_end,
        "idle_at_end": idle,
        "throws_started": started,
        "throws_recorded": recorded,
        "throws_lost": lost,
        "loss_allowed": kills,
        "loss_ok": started - recorded == lost <= kills,
        "ticks": ticks,
        "dropped_ticks": dropped,
        "tick": ticks_summary,
        "rss_start_mb": rss_start,
        "rss_end_mb": rss_end,
        "rss_growth_mb": rss_end - rss_start,
        "rss_growth_bound_mb": RSS_GROWTH_BOUND_MB,
        "rss_ok": rss_end - rss_start <= RSS_GROWTH_BOUND_MB,
        "loop_process_rss_end_mb": child_rss,
    }


def table(result: dict) -> str:
    """The figures as a plain-text table."""
    tick, base = result["tick"], result["baseline_tick"]
    rows = [
        ("input", result["input"]),
        ("PATRIOT faults", ", ".join(result["patriot_faults"]) or "-")
        if isinstance(result["patriot_faults"], list)
        else ("PATRIOT faults", result["patriot_faults"]),
        ("loop kills / restarts", f"{result['kills']} / {result['restarts']}"),
        (
            "kill -> ticking again (s), p50 / max",
            f"{result['restart_downtime_s']['p50']:.1f} / {result['restart_downtime_s']['max']:.1f}",
        ),
        ("page reloads / reconnected", f"{result['reloads']} / {result['reloads_reconnected']}"),
        (
            "throws started / recorded / lost",
            f"{result['throws_started']} / {result['throws_recorded']} / {result['throws_lost']}"
            f" (at most {result['loss_allowed']} allowed: {'ok' if result['loss_ok'] else 'NO'})",
        ),
        (
            "tick p50 / p99 (ms)",
            f"{tick['p50_ms']:.3f} / {tick['p99_ms']:.3f}  (headless baseline "
            f"{base['p50_ms']:.3f} / {base['p99_ms']:.3f}; p99 x{result['p99_ratio']:.1f})",
        ),
        ("ticks / dropped", f"{result['ticks']} / {result['dropped_ticks']}"),
        (
            "app RSS start -> end (MiB)",
            f"{result['rss_start_mb']:.0f} -> {result['rss_end_mb']:.0f} "
            f"(+{result['rss_growth_mb']:.1f}, bound +{result['rss_growth_bound_mb']:.0f}: "
            f"{'ok' if result['rss_ok'] else 'NO'})",
        ),
        ("loop process RSS at end (MiB)", f"{result['loop_process_rss_end_mb']:.0f}"),
    ]
    width = max(len(name) for name, _ in rows)
    return "\n".join(f"{name:<{width}}  {value}" for name, value in rows)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=600.0, help="run time (default 600)")
    parser.add_argument("--input", choices=("simulated", "patriot"), default="simulated")
    parser.add_argument("--seed", type=int, default=0, help="seed of the kills, reloads, faults")
    parser.add_argument("--json", type=Path, default=None, help="also write the JSON here")
    args = parser.parse_args(argv)
    if args.seconds < 10:
        parser.error(f"--seconds must be at least 10, got {args.seconds:g}")
    # viser prints its banner on stdout, which carries the JSON
    with tempfile.TemporaryDirectory() as tmp, contextlib.redirect_stdout(sys.stderr):
        result = soak(args.seconds, args.input, args.seed, Path(tmp))
        result["baseline_tick"] = baseline(min(args.seconds, 30.0))
    result["p99_ratio"] = result["tick"]["p99_ms"] / result["baseline_tick"]["p99_ms"]
    text = json.dumps(result, indent=1)
    if args.json is not None:
        args.json.write_text(text)
    print(text)
    print(table(result))
    return 0 if result["loss_ok"] and result["rss_ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
