"""Where the WebXR page's drawn frame spends its time (issue 16), traced in headless Chromium.

docs/webxr.md, "Where the drawn frame's time goes", has the reading this measures.  The app
runs with ``--input webxr``; headless Chromium opens its ``/xr`` page on IWER's emulated
Quest 3 at the page's default 90 Hz.  Each condition (:data:`CONDITIONS`) gets a fresh page on
the same app, then:

- a Chromium trace of ``--seconds`` of frames with the controller at rest, read for the page's
  main thread (``CrRendererMain``: its busy share; ``readback``: the compositor's copy of the
  WebGL canvas back to CPU memory, ``GLES2::ReadPixels`` in each commit, which waits for
  SwiftShader to finish drawing; ``sync_reads``: the other waits for the GPU process, the
  synchronous GL reads made in the page's frame callbacks, IWER's ``getParameter`` calls) and
  for the GPU process's main thread (``CrGpuMain``: its busy share);
- the emulated clock's frames and missed slots over the trace (``vrcatch.clock``), and the
  WebGL draw calls and triangles the page issued per frame (counted by a wrapper on the
  context's draw calls, :data:`COUNT_DRAWS`, a counter per call);
- ``--probes`` WebXR probes, the latency benchmark's (``teleop_latency.webxr_probes``): pose
  event to the frame that shows the arm moved, p50 / p99, and p99 beyond the wire (the Python
  client's loopback round trip p99, measured once in the same run) against the issue's goal
  of one 60 Hz frame, 16.7 ms.

Only ``as served`` is the goal's figure.  The other rows draw a different picture (the robot
at a tenth of its size, or hidden; the operator's controllers without their models; no
desktop hand on the gripper), none (not drawn), a smaller page, or run Chromium on another
renderer (``renderers.RENDERERS``): without ``--disable-gpu`` so that it composites on SwiftShader
instead of in software, or drawing and compositing on Mesa's llvmpipe, with or without IWER's
three reads of the clear values answered in the page (``renderers.CACHE_CLEAR_READS``); they say
where the time goes, and what of it is the harness's.  Each row reads the WebGL renderer its
page got, and a row whose renderer is not the one it names is refused, saying so.

    .venv/bin/python benchmarks/xr_draw_cost.py [--seconds 4] [--probes 100] [--pings 100]
        [--only NAME ...]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from renderers import CACHE_CLEAR_READS, RENDERERS, WrongRenderer, page_renderer
from rich.console import Console
from rich.table import Table
from teleop_latency import (
    GOAL_BEYOND_WIRE_MS,
    VIEWPORT,
    client_round_trips,
    emulated_page,
    percentiles,
    webxr_app,
    webxr_probes,
)

#: the page's robot (urdf-loader's ``URDFRobot``), found in ``vrcatch.scene``
ROBOT_JS = (
    "(() => { let robot = null; "
    "vrcatch.scene.traverse((o) => { if (o.isURDFRobot) robot = o; }); return robot; })()"
)
#: run before the page's scripts: counts the page's WebGL draw calls and the triangles they
#: draw (``TRIANGLES`` mode) in ``window.drawCount``; nothing else changes
COUNT_DRAWS = """
window.drawCount = { calls: 0, triangles: 0 };
for (const Context of [WebGLRenderingContext, WebGL2RenderingContext]) {
  const count = (mode, n, instances) => {
    drawCount.calls += 1;
    if (mode === 4) drawCount.triangles += (n / 3) * instances;
  };
  const { drawArrays, drawElements } = Context.prototype;
  Context.prototype.drawArrays = function (mode, first, n) {
    count(mode, n, 1);
    return drawArrays.call(this, mode, first, n);
  };
  Context.prototype.drawElements = function (mode, n, type, offset) {
    count(mode, n, 1);
    return drawElements.call(this, mode, n, type, offset);
  };
  if (Context === WebGL2RenderingContext) {
    const { drawArraysInstanced, drawElementsInstanced } = Context.prototype;
    Context.prototype.drawArraysInstanced = function (mode, first, n, instances) {
      count(mode, n, instances);
      return drawArraysInstanced.call(this, mode, first, n, instances);
    };
    Context.prototype.drawElementsInstanced = function (mode, n, type, offset, instances) {
      count(mode, n, instances);
      return drawElementsInstanced.call(this, mode, n, type, offset, instances);
    };
  }
}
"""
#: the trace categories the figures are read from
TRACE_CATEGORIES = ["toplevel", "gpu", "cc", "disabled-by-default-devtools.timeline"]


@dataclass(frozen=True)
class Condition:
    """One row: JavaScript run in the entered page (or none), its size, the renderer Chromium
    draws on (a key of ``renderers.RENDERERS``) and a script run before the page's own (or none)."""

    setup: str | None = None
    viewport: tuple[int, int] = VIEWPORT
    renderer: str = "swiftshader"
    init_script: str | None = None


CONDITIONS: dict[str, Condition] = {
    "as served": Condition(),
    "not drawn": Condition("vrcatch.render = false"),
    "robot at 1/10 size": Condition(f"{ROBOT_JS}.scale.setScalar(0.1)"),
    "robot hidden": Condition(f"{ROBOT_JS}.visible = false"),
    # the operator's own controllers (or hands) drawn by no model; the page draws no sphere
    # either, as it does only for an input whose model never loaded
    "no controller models": Condition(
        "vrcatch.inputModels.forEach((e) => { e.controller.removeFromParent(); "
        "e.hand.removeFromParent(); })"
    ),
    "desktop hand not drawn": Condition(
        "vrcatch.scene.getObjectByName('hand-model').removeFromParent()"
    ),
    "160x120 page": Condition(viewport=(160, 120)),
    "compositing on SwiftShader": Condition(renderer="swiftshader, GPU compositing"),
    "drawn on llvmpipe": Condition(renderer="llvmpipe"),
    "llvmpipe, IWER's reads cached": Condition(renderer="llvmpipe", init_script=CACHE_CLEAR_READS),
}


def _union_ms(intervals: list[tuple[float, float]]) -> float:
    """The length (ms) of the union of ``intervals`` (start, end in trace microseconds)."""
    total, end = 0.0, float("-inf")
    for start, stop in sorted(intervals):
        if stop > end:
            total += stop - max(start, end)
            end = stop
    return total / 1000.0


def trace_figures(events: list[dict[str, object]], frames: int) -> dict[str, float]:
    """The page's and the GPU process's figures from a Chromium trace's ``events`` (its
    ``traceEvents``) over which the page ran ``frames`` XR frames; see the module docstring.

    Raises ``ValueError`` when the trace has no page main thread or no complete events."""
    names = {
        (e["pid"], e["tid"]): e["args"]["name"]  # type: ignore[index]
        for e in events
        if e.get("ph") == "M" and e.get("name") == "thread_name"
    }
    complete = [e for e in events if e.get("ph") == "X" and "dur" in e]
    if not complete:
        raise ValueError("the trace has no complete ('X') events")
    span_ms = (
        max(float(e["ts"]) + float(e["dur"]) for e in complete)  # type: ignore[arg-type]
        - min(float(e["ts"]) for e in complete)  # type: ignore[arg-type]
    ) / 1000.0

    def on(thread: str) -> list[dict[str, object]]:
        return [e for e in complete if names.get((e["pid"], e["tid"])) == thread]

    page, gpu = on("CrRendererMain"), on("CrGpuMain")
    if not page:
        raise ValueError("the trace has no CrRendererMain thread (no page was traced)")
    readbacks = [e for e in page if e["name"] == "GLES2::ReadPixels"]
    spans = [(float(e["ts"]), float(e["ts"]) + float(e["dur"])) for e in readbacks]  # type: ignore[arg-type]
    waits = [e for e in page if e["name"] == "ImplementationBase::WaitForCmd"]
    # a wait inside a readback is the readback's; the others are the frame callbacks' reads
    sync_reads = [
        e
        for e in waits
        if not any(start <= float(e["ts"]) < stop for start, stop in spans)  # type: ignore[arg-type]
    ]
    readback_ms = sum(float(e["dur"]) for e in readbacks) / 1000.0  # type: ignore[arg-type]
    sync_ms = sum(float(e["dur"]) for e in sync_reads) / 1000.0  # type: ignore[arg-type]

    def busy(thread: list[dict[str, object]]) -> float:
        return (
            _union_ms(
                [(float(e["ts"]), float(e["ts"]) + float(e["dur"])) for e in thread]  # type: ignore[arg-type]
            )
            / span_ms
        )

    return {
        "span_ms": span_ms,
        "page_busy_share": busy(page),
        "readbacks": len(readbacks),
        "readback_ms_each": readback_ms / len(readbacks) if readbacks else 0.0,
        "readback_share": readback_ms / span_ms,
        "sync_reads_ms_per_frame": sync_ms / frames if frames else float("nan"),
        "gpu_main_busy_share": busy(gpu) if gpu else float("nan"),
    }


def measure_condition(
    browser: object, app: object, condition: Condition, seconds: float, probes: int, step: float
) -> dict[str, object]:
    """One row: a fresh page on ``app`` under ``condition``, traced for ``seconds``, then
    ``probes`` WebXR probes; the page is closed after."""
    init = COUNT_DRAWS + (condition.init_script or "")
    page = emulated_page(browser, app.xr.url, condition.viewport, init)  # type: ignore[attr-defined]
    try:
        try:
            renderer = page_renderer(page, condition.renderer)
        except WrongRenderer as wrong:
            return {"refused": str(wrong)}
        if condition.setup is not None:
            page.evaluate(f"() => {{ {condition.setup}; }}")
        counts = (
            "[vrcatch.clock.frames, vrcatch.clock.missedSlots, vrcatch.clock.rate,"
            " drawCount.calls, drawCount.triangles]"
        )
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "trace.json"
            browser.start_tracing(page=page, path=str(path), categories=TRACE_CATEGORIES)  # type: ignore[attr-defined]
            # counted inside the trace: starting and stopping it (writing the file) take
            # their own time, which the trace's frames are not counted over
            before = page.evaluate(counts)
            time.sleep(seconds)
            after = page.evaluate(counts)
            browser.stop_tracing()  # type: ignore[attr-defined]
            trace = json.loads(path.read_text())
        frames, missed = after[0] - before[0], after[1] - before[1]
        events = trace["traceEvents"] if isinstance(trace, dict) else trace
        figures: dict[str, object] = {
            "webgl_renderer": renderer,
            "rate_hz": after[2],
            "frames": frames,
            "missed_slots": missed,
            "draw_calls_per_frame": (after[3] - before[3]) / frames if frames else float("nan"),
            "triangles_per_frame": (after[4] - before[4]) / frames if frames else float("nan"),
            **trace_figures(events, frames),
        }
        latency, _ = webxr_probes(page, app, probes, step)
        figures["pose_to_frame_ms"] = percentiles(latency)
        return figures
    finally:
        page.close()


def wire_round_trips(browser: object, app: object, pings: int) -> dict[str, float]:
    """The wire: ``pings`` round trips of a Python client on loopback to the app's XR server,
    with the page as served running (:func:`teleop_latency.client_round_trips`)."""
    page = emulated_page(browser, app.xr.url, VIEWPORT)  # type: ignore[attr-defined]
    try:
        return percentiles(client_round_trips(app, pings))
    finally:
        page.close()


def measure(
    names: list[str], seconds: float, probes: int, pings: int, step: float
) -> dict[str, object]:
    """Run the app, measure the wire, then each condition of ``names`` in turn, one browser
    per renderer (the wire in the first, ``swiftshader``'s); the figures as a dict."""
    from playwright.sync_api import sync_playwright

    from vrcatch_web.app.browser import launch_chromium

    rows: dict[str, dict[str, object]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        app = webxr_app(Path(tmp))
        app.start()
        try:
            with sync_playwright() as p:
                for key, renderer in RENDERERS.items():
                    mine = [n for n in names if CONDITIONS[n].renderer == key]
                    if key != "swiftshader" and not mine:
                        continue
                    browser = launch_chromium(p, args=renderer.chromium_args())
                    try:
                        if key == "swiftshader":
                            wire = wire_round_trips(browser, app, pings)
                        for name in mine:
                            print(f"{name} ...", file=sys.stderr, flush=True)
                            rows[name] = measure_condition(
                                browser, app, CONDITIONS[name], seconds, probes, step
                            )
                    finally:
                        browser.close()
        finally:
            app.stop()
    for row in rows.values():
        if "refused" in row:
            continue
        beyond = row["pose_to_frame_ms"]["p99"] - wire["p99"]  # type: ignore[index]
        row["p99_beyond_wire_ms"] = beyond
        row["goal_met"] = bool(beyond <= GOAL_BEYOND_WIRE_MS)
    return {
        "conditions": {name: rows[name] for name in names},
        "ws_round_trip_client_ms": wire,
        "goal_ms": GOAL_BEYOND_WIRE_MS,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=4.0, help="traced per condition")
    parser.add_argument("--probes", type=int, default=100, help="pose jumps timed per condition")
    parser.add_argument("--pings", type=int, default=100, help="WebSocket round trips timed")
    parser.add_argument("--step", type=float, default=0.02, help="controller jump, metres")
    parser.add_argument(
        "--only", nargs="+", metavar="NAME", choices=list(CONDITIONS), help="these conditions"
    )
    args = parser.parse_args()
    if not 1.0 <= args.seconds <= 60.0:
        parser.error(f"--seconds must be in [1, 60], got {args.seconds}")
    if args.probes < 2 or args.pings < 2:
        parser.error("--probes and --pings must be >= 2")
    if not 0.002 <= args.step <= 0.2:
        parser.error(f"--step must be in [0.002, 0.2] m, got {args.step}")
    load_before = os.getloadavg()[0]
    result = measure(
        args.only or list(CONDITIONS), args.seconds, args.probes, args.pings, args.step
    )
    result["load_1min_before"] = load_before
    result["load_1min_after"] = os.getloadavg()[0]
    table = Table(title="the WebXR page's drawn frame, traced (IWER Quest 3, headless Chromium)")
    columns = (
        "condition",
        "Hz",
        "slots missed",
        "draws / triangles per frame",
        "page busy",
        "readback ms each",
        "readback share",
        "sync reads ms/frame",
        "GPU main busy",
        "pose to frame p50 / p99",
        "p99 beyond wire",
        "goal",
    )
    for column in columns:
        table.add_column(column)
    for name, row in result["conditions"].items():
        if "refused" in row:
            table.add_row(name, f"refused: {row['refused']}")
            continue
        latency = row["pose_to_frame_ms"]
        table.add_row(
            name,
            f"{row['rate_hz']:g}",
            f"{row['missed_slots']} of {row['frames'] + row['missed_slots']}",
            f"{row['draw_calls_per_frame']:.0f} / {row['triangles_per_frame']:,.0f}",
            f"{row['page_busy_share']:.0%}",
            f"{row['readback_ms_each']:.1f}",
            f"{row['readback_share']:.0%}",
            f"{row['sync_reads_ms_per_frame']:.2f}",
            f"{row['gpu_main_busy_share']:.0%}",
            f"{latency['p50']:.1f} / {latency['p99']:.1f}",
            f"{row['p99_beyond_wire_ms']:.1f}",
            "met" if row["goal_met"] else "not",
        )
    wire = result["ws_round_trip_client_ms"]
    table.caption = (
        f"wire (client round trip) p50 / p99 {wire['p50']:.1f} / {wire['p99']:.1f} ms; goal: "
        f"p99 beyond the wire <= {GOAL_BEYOND_WIRE_MS:.1f} ms, and only 'as served' is the "
        "goal's figure"
    )
    Console(file=sys.stderr, width=160).print(table)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
