"""Benchmark of the control loop: per-tick cost, sustained rate, drift, with a browser connected.

Runs the real app (:class:`vrcatch_web.app.server.CatchApp`: viser server, scene thread, panel
refresher, session recorder on disk, the control loop in its own process) with headless Chromium
showing the page, auto-throwing balls for the whole run, and a hand that moves on every read (so
the IK runs on every tick: the worst case; the mouse only moves ~20 times a second).  The hand is
read inside the loop process (``CatchApp(loop_device=...)``), so every tick gets a new position.
Reported:

* tick cost (input -> workspace map -> IK -> physics + grasp -> frame hand-off), p50/p99/max;
* sustained rate (ticks per wall second), dropped ticks, worst lateness, drift of the loop's
  timeline against the wall clock;
* scene-frame cost in the scene thread (ViserUrdf update, hand, ball, trail), p50/p99, frames/s;
* baseline measured in the same run: the same loop and hand headless (``SimClock``, no server,
  no browser) -- the ratio shows what the browser and the server threads cost the loop;
* the same headless loop paced by the wall clock (``RealClock``, a tick every 1/240 s, sleeping
  in between as the loop process does): on this shared VM a tick that follows a sleep costs
  about three times a tick run back to back (caches and predictors gone cold), so this row,
  not the flat-out one, is what the browser row should be compared with (docs/performance.md);
* "reproduce demos through the loop" (issue 18): ``experiments.record_demonstrations(--demos,
  seed=0)`` (what ``reproduce`` records through the ControlLoop with the simulated operator)
  in a fresh interpreter with this tree and with the package of git revision ``--baseline``
  (default be5fdaa), alternating, CPU seconds of the call and the ratio; the two runs' catch
  counts and catch positions are compared (equal to 1e-12).  ``--demos 0`` skips it.
* ``--physics mujoco`` (issue 15): the headless loop and the app with Chromium run again with
  the scenario's world in MuJoCo (:class:`vrcatch_web.physics_mujoco.LoopWorld`: the driven
  arm, the fingers, the ball), in the same run as the paper's model; reported beside it, with
  the ratio of the tick p99s and the goal (240 Hz kept, tick p99 under 2 ms).

Prints JSON (``--json``) then a table.  Usage: ``python benchmarks/control_loop.py [--seconds 30]
[--demos 100] [--baseline be5fdaa] [--physics mujoco]`` (``--seconds 0``: only the
demonstrations figure).
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import gc
import json
import os
import subprocess
import sys
import tempfile
import time
from collections import deque
from pathlib import Path

import numpy as np

from vrcatch_web import control, world
from vrcatch_web.app.browser import free_port, launch_chromium
from vrcatch_web.app.server import CatchApp
from vrcatch_web.inputs.base import HandSample, InputStatus


class SweepingHand:
    """A hand moving on a circle through the catching region, a new position on every read."""

    spec = "sweep"

    def __init__(self) -> None:
        self.n = 0

    def connect(self) -> None:
        pass

    def disconnect(self) -> None:
        pass

    def read(self) -> HandSample:
        self.n += 1
        a = self.n * 0.01
        p = np.array([0.6 + 0.15 * np.cos(a), 0.25 * np.sin(a), 0.7 + 0.1 * np.sin(2 * a)])
        return HandSample(p, bool((self.n // 100) % 2), time.monotonic())

    def status(self) -> InputStatus:
        return InputStatus(connected=True, rate_hz=240.0, last_sample_age=0.0)


def percentiles(values_s: list[float] | np.ndarray) -> dict[str, float]:
    ms = np.asarray(values_s, dtype=float) * 1e3
    if ms.size == 0:
        return {"p50_ms": float("nan"), "p99_ms": float("nan"), "max_ms": float("nan"), "n": 0}
    return {
        "p50_ms": float(np.percentile(ms, 50)),
        "p99_ms": float(np.percentile(ms, 99)),
        "max_ms": float(ms.max()),
        "n": int(ms.size),
    }


def scenario_of(physics: str) -> world.Scenario:
    """The default scenario with its world model ``physics`` ("paper" or "mujoco")."""
    return dataclasses.replace(world.DEFAULT_SCENARIO, physics=physics)


def baseline(seconds: float, physics: str = "paper", paced: bool = False) -> dict[str, float]:
    """The same loop and hand, headless: no server, no browser.  ``SimClock`` (flat out, one
    tick after the other), or with ``paced`` the wall clock (``RealClock``: a tick every
    1/240 s, the loop sleeping in between as the app's loop process does).  Garbage is
    collected in the gaps between ticks, as in the loop process."""
    clock = control.RealClock() if paced else control.SimClock()
    loop = control.ControlLoop(
        scenario_of(physics), SweepingHand(), clock=clock, rng=np.random.default_rng(1)
    )
    loop.stats.tick_cost = deque(maxlen=10**7)
    loop.stats.tick_cpu = deque(maxlen=10**7)
    loop.submit(control.AutoThrow(100_000, pause=0.5))
    # garbage collected in the gaps between ticks, as in the loop process (control docstring)
    gc.collect()
    gc.disable()
    started = time.perf_counter()
    try:
        loop.run_for(seconds)
    finally:
        gc.enable()
    wall = time.perf_counter() - started
    return {
        "ik_solves_per_tick": loop.stats.ik_solves / max(loop.stats.ticks, 1),
        **percentiles(loop.stats.tick_cost),
        "cpu": percentiles(loop.stats.tick_cpu),
        # a record built, a collection due or a throw drawn after a tick (control docstring)
        "between_ticks_cpu": percentiles(loop.stats.between_cpu),
        "ticks": loop.stats.ticks,
        "throws": loop.counters["throws"],
        "ticks_per_cpu_second": loop.stats.ticks / wall,
    }


ROOT = Path(__file__).resolve().parents[1]

_DEMOS = """
import json, sys, time
import numpy as np
from vrcatch_web import experiments, kinematics
kinematics.ik_position(kinematics.fk_tcp(kinematics.HOME_Q)[:3, 3], kinematics.HOME_Q)
start = time.process_time()
summary = experiments.record_demonstrations(int(sys.argv[1]), seed=0)
cpu = time.process_time() - start
print(json.dumps({"cpu_s": cpu, "throws": summary.throws, "grasps": summary.grasps,
                  "catch_tcp": np.nan_to_num(summary.catch_tcp, nan=9.0).tolist()}))
"""


def demos_ratio(grasps: int, rev: str, rounds: int = 2) -> dict:
    """record_demonstrations(grasps, seed=0) CPU seconds with this tree and with revision
    ``rev`` (its package from ``git archive``), alternating ``rounds`` times, fresh
    interpreters (the first single-pose call made before the clock starts)."""
    runs: dict[str, list] = {"new": [], "baseline": []}
    with tempfile.TemporaryDirectory() as old_tree:
        archive = subprocess.run(
            ["git", "archive", rev, "vrcatch_web"], cwd=ROOT, capture_output=True, check=True
        ).stdout
        subprocess.run(["tar", "-x", "-C", old_tree], input=archive, check=True)
        for _ in range(rounds):
            for key, tree in (("new", str(ROOT)), ("baseline", old_tree)):
                out = subprocess.run(
                    [sys.executable, "-c", _DEMOS, str(grasps)],
                    cwd=tempfile.gettempdir(),
                    env={**os.environ, "PYTHONPATH": tree},
                    capture_output=True,
                    text=True,
                    check=True,
                )
                runs[key].append(json.loads(out.stdout.splitlines()[-1]))
    new, old = runs["new"][0], runs["baseline"][0]
    gap = float(np.max(np.abs(np.array(new["catch_tcp"]) - np.array(old["catch_tcp"]))))
    new_cpu = min(r["cpu_s"] for r in runs["new"])
    old_cpu = min(r["cpu_s"] for r in runs["baseline"])
    return {
        "grasps": grasps,
        "baseline_rev": rev,
        "throws": new["throws"],
        "same_catches": new["throws"] == old["throws"] and new["grasps"] == old["grasps"],
        "catch_tcp_max_abs_diff": gap,
        "new_cpu_s": new_cpu,
        "baseline_cpu_s": old_cpu,
        "ratio": old_cpu / new_cpu,
        "goal_ratio": 3.0,
    }


def with_browser(
    seconds: float, realtime: bool = True, hand_in: str = "loop", physics: str = "paper"
) -> dict[str, float]:
    """The real app with Chromium connected, auto-throwing for ``seconds``.  ``hand_in``:
    ``"loop"`` reads the hand inside the loop process (a new position every tick), ``"app"``
    reads it in the app process as real devices are (the pump; the hand moves when it runs).
    ``physics``: the world model of the loop."""
    from playwright.sync_api import sync_playwright

    # viser prints its banner on stdout, which carries the JSON
    with tempfile.TemporaryDirectory() as tmp, contextlib.redirect_stdout(sys.stderr):
        app = CatchApp(
            port=free_port(),
            sessions_dir=Path(tmp) / "sessions",
            scenario=scenario_of(physics),
            seed=1,
            realtime=realtime,
            loop_device=SweepingHand if hand_in == "loop" else None,
        )
        if hand_in == "app":
            app.loop.submit(control.SetDevice(SweepingHand()))
        app.loop.stats.tick_cost = deque(maxlen=10**7)
        app.loop.stats.tick_cpu = deque(maxlen=10**7)
        app.start()
        try:
            with sync_playwright() as p:
                browser = launch_chromium(p)
                page = browser.new_page(viewport={"width": 1280, "height": 800})
                page.goto(app.url)
                page.get_by_role("button", name="Throw", exact=True).wait_for(timeout=60_000)
                time.sleep(3.0)  # the initial scene transfer is not part of the steady state
                stats = app.loop.stats
                app.loop.reset_stats()
                time.sleep(0.1)  # the reset reaches the loop process
                app.scene.frame_cost.clear()
                state0, frames0, wall0 = app.loop.state, app.scene.frames_drawn, time.monotonic()
                app.loop.submit(control.AutoThrow(100_000, pause=0.5))
                time.sleep(seconds)
                wall = time.monotonic() - wall0
                state1 = app.loop.state  # frames carry the loop's time and the clock's reading
                loop_elapsed = state1.t - state0.t
                clock_elapsed = state1.published_at - state0.published_at
                ticks = state1.ticks - state0.ticks
                dropped = state1.dropped_ticks - state0.dropped_ticks
                solves = state1.ik_solves - state0.ik_solves
                frames = app.scene.frames_drawn - frames0
                tick_costs = list(stats.tick_cost)
                tick_cpu = list(stats.tick_cpu)
                frame_costs = list(app.scene.frame_cost)
                throws = app.loop.counters["throws"]
                recorded = app.recorder.count
                browser.close()
        finally:
            app.stop()
    dt = world.DEFAULT_SCENARIO.physics_dt
    return {
        **percentiles(tick_costs),
        "cpu": percentiles(tick_cpu),
        "ticks": ticks,
        "rate_hz": ticks / clock_elapsed,
        "target_hz": 1.0 / dt,
        "dropped_ticks": dropped,
        "ik_solves_per_tick": solves / max(ticks, 1),
        "max_lateness_ms": stats.max_lateness * 1e3,
        "drift_ms": (loop_elapsed - clock_elapsed) * 1e3,
        "scene_frames_per_s": frames / wall,
        "scene_frame": percentiles(frame_costs),
        "throws": throws,
        "recorded": recorded,
        "seconds": wall,
        "loop_scheduling": stats.scheduling,
        "hand_read_in": hand_in,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=30.0, help="measured run (wall s)")
    parser.add_argument("--json", type=Path, default=None, help="also write the JSON here")
    parser.add_argument(
        "--no-realtime",
        action="store_true",
        help="run the loop process at normal priority (the app asks for SCHED_FIFO)",
    )
    parser.add_argument(
        "--hand-in",
        choices=("loop", "app"),
        default="loop",
        help="read the moving hand in the loop process (default: IK every tick) or in the app "
        "process through the device pump, as the mouse and the PATRIOT are",
    )
    parser.add_argument("--demos", type=int, default=100, help="grasps of the demos figure")
    parser.add_argument("--baseline", default="be5fdaa", help="git rev of the demos baseline")
    parser.add_argument(
        "--physics",
        choices=("paper", "mujoco"),
        default="paper",
        help="mujoco: also run the loop with its world in MuJoCo, beside the paper's model",
    )
    args = parser.parse_args(argv)

    demos = demos_ratio(args.demos, args.baseline) if args.demos > 0 else None
    if args.seconds <= 0:
        text = json.dumps({"reproduce_demos_through_the_loop": demos}, indent=2)
        print(text)
        if args.json is not None:
            args.json.write_text(text + "\n")
        return 0
    base = baseline(args.seconds)
    paced = baseline(args.seconds, paced=True)
    live = with_browser(args.seconds, realtime=not args.no_realtime, hand_in=args.hand_in)
    mujoco = None
    if args.physics == "mujoco":
        mj_base = baseline(args.seconds, "mujoco")
        mj_live = with_browser(
            args.seconds, realtime=not args.no_realtime, hand_in=args.hand_in, physics="mujoco"
        )
        mujoco = {
            "baseline_headless": mj_base,
            "with_browser": mj_live,
            "p99_ratio_mujoco_over_paper_browser": mj_live["p99_ms"] / live["p99_ms"],
            "p99_ratio_mujoco_over_paper_headless": mj_base["p99_ms"] / base["p99_ms"],
            "goal": {"rate_hz": mj_live["target_hz"], "p99_ms_below": 2.0},
            "goal_met": bool(
                mj_live["p99_ms"] < 2.0
                and mj_live["dropped_ticks"] == 0
                and abs(mj_live["rate_hz"] - mj_live["target_hz"]) < 1.0
            ),
        }
    load = os.getloadavg()
    result = {
        "benchmark": "control_loop",
        "machine": {"cpus": os.cpu_count(), "loadavg_1_5_15": load},
        "scenario_physics_hz": world.DEFAULT_SCENARIO.physics_hz,
        "baseline_headless": base,
        "baseline_headless_paced": paced,
        "with_browser": live,
        "p99_ratio_browser_over_headless": live["p99_ms"] / base["p99_ms"],
        "cpu_p99_ratio_browser_over_headless": live["cpu"]["p99_ms"] / base["cpu"]["p99_ms"],
        "cpu_p99_ratio_browser_over_paced": live["cpu"]["p99_ms"] / paced["cpu"]["p99_ms"],
        "goal": {
            "p99_ms_below": 2.0,
            "cpu_p99_ms_at_most": 0.3,
            "no_backlog": True,
            "no_drift": True,
        },
        "cpu_p99_goal_met": bool(live["cpu"]["p99_ms"] <= 0.3),
        "reproduce_demos_through_the_loop": demos,
        "mujoco": mujoco,
        "goal_met": bool(
            live["p99_ms"] < 2.0 and live["dropped_ticks"] == 0 and abs(live["drift_ms"]) < 5.0
        ),
    }
    text = json.dumps(result, indent=2)
    print(text)
    if args.json is not None:
        args.json.write_text(text + "\n")

    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"control loop, {args.seconds:.0f} s of auto-throws, IK every tick")
    columns = (
        "run",
        "p50 ms",
        "p99 ms",
        "max ms",
        "CPU p50",
        "CPU p99",
        "rate Hz",
        "dropped",
        "drift ms",
    )
    for col in columns:
        table.add_column(col, justify="right")
    table.add_row(
        "headless (SimClock)",
        f"{base['p50_ms']:.3f}",
        f"{base['p99_ms']:.3f}",
        f"{base['max_ms']:.2f}",
        f"{base['cpu']['p50_ms']:.3f}",
        f"{base['cpu']['p99_ms']:.3f}",
        f"{base['ticks_per_cpu_second']:.0f} (flat out)",
        "-",
        "-",
    )
    table.add_row(
        "headless, paced (RealClock)",
        f"{paced['p50_ms']:.3f}",
        f"{paced['p99_ms']:.3f}",
        f"{paced['max_ms']:.2f}",
        f"{paced['cpu']['p50_ms']:.3f}",
        f"{paced['cpu']['p99_ms']:.3f}",
        f"{paced['ticks_per_cpu_second']:.1f} (paced)",
        "-",
        "-",
    )
    table.add_row(
        "app + Chromium",
        f"{live['p50_ms']:.3f}",
        f"{live['p99_ms']:.3f}",
        f"{live['max_ms']:.2f}",
        f"{live['cpu']['p50_ms']:.3f}",
        f"{live['cpu']['p99_ms']:.3f}",
        f"{live['rate_hz']:.1f} / {live['target_hz']:.0f}",
        str(live["dropped_ticks"]),
        f"{live['drift_ms']:+.2f}",
    )
    if mujoco is not None:
        mb, ml = mujoco["baseline_headless"], mujoco["with_browser"]
        table.add_row(
            "MuJoCo headless",
            f"{mb['p50_ms']:.3f}",
            f"{mb['p99_ms']:.3f}",
            f"{mb['max_ms']:.2f}",
            f"{mb['cpu']['p50_ms']:.3f}",
            f"{mb['cpu']['p99_ms']:.3f}",
            f"{mb['ticks_per_cpu_second']:.0f} (flat out)",
            "-",
            "-",
        )
        table.add_row(
            "MuJoCo app + Chromium",
            f"{ml['p50_ms']:.3f}",
            f"{ml['p99_ms']:.3f}",
            f"{ml['max_ms']:.2f}",
            f"{ml['cpu']['p50_ms']:.3f}",
            f"{ml['cpu']['p99_ms']:.3f}",
            f"{ml['rate_hz']:.1f} / {ml['target_hz']:.0f}",
            str(ml["dropped_ticks"]),
            f"{ml['drift_ms']:+.2f}",
        )
    Console(file=sys.stderr, width=120).print(table)
    print(
        f"load average {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} on {os.cpu_count()} CPUs",
        file=sys.stderr,
    )
    sf = live["scene_frame"]
    print(
        f"scene thread: {live['scene_frames_per_s']:.1f} frames/s, frame p50 {sf['p50_ms']:.2f} ms,"
        f" p99 {sf['p99_ms']:.2f} ms; {live['throws']} throws, {live['recorded']} recorded;"
        f" loop process {live['loop_scheduling']}; IK solves per tick: headless"
        f" {base['ik_solves_per_tick']:.2f}, app {live['ik_solves_per_tick']:.2f}",
        file=sys.stderr,
    )
    gap = paced["between_ticks_cpu"]
    print(
        f"work between ticks (paced headless: a record, a collection due or the next throw):"
        f" {gap['n']} times, CPU p50 {gap['p50_ms']:.3f} ms, max {gap['max_ms']:.3f} ms"
        f" (period {1e3 * world.DEFAULT_SCENARIO.physics_dt:.2f} ms; the app's max lateness"
        f" {live['max_lateness_ms']:.2f} ms)",
        file=sys.stderr,
    )
    print(
        f"goal: tick CPU p99 with the browser {live['cpu']['p99_ms']:.3f} ms (<= 0.3 ms): "
        f"{'met' if result['cpu_p99_goal_met'] else 'NOT met'}",
        file=sys.stderr,
    )
    if mujoco is not None:
        ml = mujoco["with_browser"]
        print(
            f"goal: MuJoCo in the app at {ml['rate_hz']:.1f} Hz (240), tick p99 "
            f"{ml['p99_ms']:.3f} ms (< 2 ms), {ml['dropped_ticks']} dropped: "
            f"{'met' if mujoco['goal_met'] else 'NOT met'}; p99 MuJoCo / paper "
            f"{mujoco['p99_ratio_mujoco_over_paper_browser']:.2f}x with the browser, "
            f"{mujoco['p99_ratio_mujoco_over_paper_headless']:.2f}x headless",
            file=sys.stderr,
        )
    if demos is not None:
        print(
            f"goal: reproduce demos through the loop ({demos['grasps']} grasps) "
            f"{demos['new_cpu_s']:.2f} s CPU against {demos['baseline_cpu_s']:.2f} s at "
            f"{demos['baseline_rev']}: {demos['ratio']:.2f}x (>= 3x: "
            f"{'met' if demos['ratio'] >= 3 else 'NOT met'}); same catches "
            f"{demos['same_catches']}, catch tcp max diff {demos['catch_tcp_max_abs_diff']:.1e}",
            file=sys.stderr,
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
