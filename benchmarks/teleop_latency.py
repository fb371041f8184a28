"""Teleoperation latency to the browser (issue 16): a WebXR pose event to the frame that shows it.

The app runs with ``--input webxr``; headless Chromium opens its ``/xr`` page on IWER's
emulated Quest 3 and enters an immersive session.  Each probe moves the emulated controller by
``--step`` metres; the page notes the time it sends the first pose that carries the move (the
pose event, ``performance.now()`` in its XR frame callback, which is its requestAnimationFrame)
and, in the frame callbacks that follow, the first one whose loop frame has the gripper's tcp
moved by more than half the step (the frame that shows the arm at the new pose).  The baseline,
measured in the same run on the same socket, is the loopback WebSocket round trip (a ping the
server answers at once), timed in the page's socket worker (``ws_round_trip_ms``: the path a
frame takes up to the shared buffer the page's frame callback reads it from; before 3af07d5
the page's main thread read the socket, and this ping waited for it) and, for the wire and the
server alone, by a Python client on loopback to the same server while the page runs
(``ws_round_trip_client_ms``).

Reported by name: ``webxr_pose_to_frame_ms`` (p50, p99), ``ws_round_trip_ms`` (p50, p99),
``frame_period_ms`` (the page's XR frame interval: a result is seen at the next frame, so this
bounds what the page can show), and ``p99_beyond_wire_ms`` = p99 of pose-to-frame minus p99 of
the client's round trip (the wire), against the issue's goal of one 60 Hz frame (16.7 ms).
Headless Chromium draws with SwiftShader on the CPU, on the same 2 cores as the app; a headset
draws on its own GPU.  So the rows not drawn say what the pipeline adds without that drawing.

In the same run, in a second page on the window's 60 Hz clock (a desktop display's; the page
draws the loop's frames whatever the input; before the emulated headset had a clock of its own,
the same page as the WebXR probes'): the mouse (``mouse_event_to_frame_ms``: from
``MouseHand.set_position``, the call a drag makes, so viser's own drag message is not in it)
and the PATRIOT emulator on a pty (``patriot_event_to_frame_ms``:
from the emulator composing the first record with the moved hand; the emulator is a thread of
this process).  Their events are stamped on this process's wall clock and compared with the
page's ``performance.timeOrigin + now()``, the same machine's clock.

Each probe's frame also carries the app's trace (``app/xr_server.py``), so the time is split
into its hops (``hops_ms``, p50 / p99 per input): ``event_to_app`` (the pose's arrival in the
app for WebXR, the sample's stamp for the others), ``app_to_loop_frame`` (the device pump, the
loop's tick, which runs as soon as the sample reaches the loop process and frames a new input
at once, and with flow control the page still to take the next frame),
``loop_to_app`` (the frame's pipe back), ``app_to_send`` (the XR server's thread),
``send_to_page`` (the wire and the page's socket worker reading it),
``page_to_frame_callback`` (the wait for the page's next frame callback, which takes the
newest frame from the worker's shared buffer) and ``render`` (drawing it, SwiftShader here).
The WebXR probes run twice in the same page, with the server's flow control (a frame sent
once the page has acknowledged the one before, the default) and without it (``webxr_no_flow_control_pose_to_frame_ms``), then a
third time with the app's threads on the path (device pump, loop receiver, the page's server)
under SCHED_FIFO instead of the normal policy (``webxr_app_threads_realtime_pose_to_frame_ms``,
``CatchApp.set_app_threads_realtime``), and
a fourth with the page's frame callbacks not drawing (``webxr_not_drawn_pose_to_frame_ms``:
the same page, WebSocket, probes and frame clock, without the WebGL work SwiftShader does on
the CPU here).
The page's frames come from the emulated headset's display clock (``app/webxr/xr.js``: IWER's
Quest 3 at its nominal 90 Hz; docs/webxr.md, "At the headset's frame rate"), not the window's
60 Hz.  Then (``webxr_by_clock``; ``--no-clocks`` leaves it out) the WebXR probes run again, drawn
and not drawn, at each display rate the session offers (72, 80, 90, 120 Hz, set through
``XRSession.updateTargetFrameRate``), and in a page of their own on the window's
requestAnimationFrame (``clock=window``, headless Chromium's 60 Hz): each row with its frame
period, its p99 beyond the wire and whether it meets the goal.
Measured apart: the frame period of a blank page in the same browser (``blank_page_raf_ms``:
headless Chromium's own requestAnimationFrame, no WebGL).  ``--soak SECONDS`` then keeps
probing the WebXR input for that long and reports p50 / p99 per minute (``soak``): a backlog
would show as a latency that grows from minute to minute.

Chromium draws on SwiftShader, as in every browser test, unless ``--renderer`` names another
of ``renderers.RENDERERS`` (Mesa's llvmpipe: docs/webxr.md, "The goal's own benchmark on
llvmpipe"); ``--cache-clear-reads`` answers IWER's three reads of the clear values in every
emulated page (``renderers.CACHE_CLEAR_READS``).  The JSON says which (``renderer``,
``webgl_renderer``, ``clear_reads_cached``); a page that draws on another renderer than the
one named is refused.

``--app-threads-realtime`` keeps the app's threads on the path under SCHED_FIFO for the whole
run, every row (docs/webxr.md, "The app's threads above the browser's at every rate"); the
JSON says so (``app_threads_realtime_throughout``).

``--split-cores`` gives the app and the browser cores of their own (docs/webxr.md, "A core
each for the app and the browser"): the app, its loop process and every thread of this process
on the first half of the cores this process may use, Playwright's driver, Chromium and every
process it starts on the rest (one core each on a two-core machine), as a headset and the PC
it talks to are machines of their own.  Each side is started on its cores, and its threads are
put there again once a page has entered (SwiftShader's workers pin themselves, Mesa's shader
cache thread asks for every core).  At the end every thread is read back from ``/proc``; a run
where one of them may run on the other side's cores is refused (exit 2, naming it).  The JSON
says which cores each side had and which threads were moved (``cores``; null without the
option).

    .venv/bin/python benchmarks/teleop_latency.py [--probes 40] [--pings 100] [--soak 300]
        [--viewport 480x360] [--webxr-only] [--no-clocks] [--renderer swiftshader]
        [--cache-clear-reads] [--split-cores] [--app-threads-realtime]
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import tempfile
import time
from collections.abc import Iterable, Iterator
from pathlib import Path

import numpy as np
from renderers import CACHE_CLEAR_READS, RENDERERS, WrongRenderer, page_renderer
from rich.console import Console
from rich.table import Table

GOAL_BEYOND_WIRE_MS = 1000.0 / 60.0
WAIT_MS = 240_000
#: the page's size in CSS pixels (``--viewport``): IWER draws both eyes into it
VIEWPORT = (480, 360)
#: the hops of a probe, each the time between two stamps of its frame's trace (see above)
HOPS = (
    ("event_to_app", "event", "sample"),
    ("app_to_loop_frame", "sample", "built"),
    ("loop_to_app", "built", "app"),
    ("app_to_send", "app", "sent"),
    ("send_to_page", "sent", "received"),
    ("page_to_frame_callback", "received", "applied"),
    ("render", "applied", "drawn"),
)


def percentiles(values: list[float]) -> dict[str, float]:
    """p50 / p99 / max / n of ``values`` (ms)."""
    a = np.asarray(values, dtype=float)
    return {
        "p50": float(np.percentile(a, 50)),
        "p99": float(np.percentile(a, 99)),
        "max": float(a.max()),
        "n": int(a.size),
    }


class SteppedHand:
    """A PATRIOT emulator trajectory that rests at ``base`` and moves by ``step`` on
    :meth:`jump`; :attr:`moved_at` is the wall time (ms since the epoch) the emulator first
    asked for the moved position, i.e. when it wrote the first record carrying it."""

    def __init__(self, base: np.ndarray, step: np.ndarray) -> None:
        import threading

        self._lock = threading.Lock()
        self._base, self._step = np.asarray(base, float), np.asarray(step, float)
        self._jumps = 0
        self._reported = 0
        self.moved_at: float | None = None

    def jump(self) -> None:
        with self._lock:
            self._jumps += 1
            self.moved_at = None

    def __call__(self, t: float) -> np.ndarray:
        with self._lock:
            if self._reported != self._jumps:
                self._reported = self._jumps
                self.moved_at = 1000.0 * time.time()
            return self._base + (self._jumps % 2) * self._step


def hop_times(hops: list[dict[str, float | None]]) -> dict[str, dict[str, float]]:
    """p50 / p99 of each hop of :data:`HOPS` over the probes' traces (ms)."""
    result = {}
    for name, first, second in HOPS:
        values = [
            h[second] - h[first]  # type: ignore[operator]
            for h in hops
            if h.get(first) is not None and h.get(second) is not None
        ]
        if values:
            result[name] = percentiles(values)
    return result


def webxr_probes(page: object, app: object, probes: int, step: float) -> tuple[list, list]:
    """Latencies (ms) and hop traces of ``probes`` jumps of the emulated controller by ``step``;
    each trace's ``sample`` is the moved pose's own arrival in the app."""

    device = app.device  # type: ignore[attr-defined]
    start = page.evaluate("vrcatch.latency.length")  # type: ignore[attr-defined]
    hops = []
    for i in range(probes):
        sign = 1.0 if i % 2 == 0 else -1.0
        page.evaluate(f"vrcatch.startProbe({step / 4}, {step / 2})")  # type: ignore[attr-defined]
        page.evaluate(  # type: ignore[attr-defined]
            "(d) => { const c = vrcatch.device.controllers.right; "
            "c.position.set(c.position.x + d, c.position.y, c.position.z); }",
            sign * step,
        )
        page.wait_for_function(f"vrcatch.latency.length >= {start + i + 1}")  # type: ignore[attr-defined]
        hop = page.evaluate("vrcatch.hops[vrcatch.hops.length - 1]")  # type: ignore[attr-defined]
        arrived = device.arrival(hop["seq"]) if hop.get("seq") is not None else None
        if arrived is not None:  # the monotonic clock as the page's epoch milliseconds
            hop["sample"] = 1000.0 * (arrived + time.time() - time.monotonic())
        hops.append(hop)
    latency = page.evaluate(f"vrcatch.latency.slice({start})")  # type: ignore[attr-defined]
    return latency, hops


#: the page's frame times (ms), kept by a requestAnimationFrame callback of its own: the page's
#: frame clock, the emulated headset's (docs/webxr.md, "At the headset's frame rate") or the
#: window's
RECORD_FRAME_TIMES = (
    "() => { vrcatch.frameTimes = []; "
    "const tick = (t) => { vrcatch.frameTimes.push(t); "
    "if (vrcatch.frameTimes.length < 100000) requestAnimationFrame(tick); }; "
    "requestAnimationFrame(tick); }"
)


def frame_periods(page: object, since: int = 0) -> list[float]:
    """The page's frame intervals (ms) from its ``since``-th recorded frame time on."""
    times = np.asarray(page.evaluate(f"vrcatch.frameTimes.slice({since})"), dtype=float)  # type: ignore[attr-defined]
    return np.diff(times).tolist()


def clock_row(page: object, app: object, probes: int, step: float) -> dict[str, object]:
    """WebXR probes on the page's current frame clock, drawn and not drawn, with the clock's
    frame periods, frames and missed slots over each; latencies and hop traces as
    :func:`webxr_probes`'s."""
    since = int(page.evaluate("vrcatch.frameTimes.length"))  # type: ignore[attr-defined]
    counts = "[vrcatch.clock.frames, vrcatch.clock.missedSlots]"
    before = page.evaluate(counts)  # type: ignore[attr-defined]
    drawn, drawn_hops = webxr_probes(page, app, probes, step)
    periods = frame_periods(page, since)
    between = page.evaluate(counts)  # type: ignore[attr-defined]
    page.evaluate("vrcatch.render = false")  # type: ignore[attr-defined]
    bare, _ = webxr_probes(page, app, probes, step)
    page.evaluate("vrcatch.render = true")  # type: ignore[attr-defined]
    after = page.evaluate(counts)  # type: ignore[attr-defined]
    return {
        "pose_to_frame": drawn,
        "not_drawn": bare,
        "frame_period": periods,
        "hops": drawn_hops,
        "clock": page.evaluate("vrcatch.clock"),  # type: ignore[attr-defined]
        # the device clock's frames and the slots it missed (a frame that ran past the next)
        "frames_missed_slots": {
            "drawn": [between[0] - before[0], between[1] - before[1]],
            "not_drawn": [after[0] - between[0], after[1] - between[1]],
        },
    }


def headset_rates(page: object, app: object, probes: int, step: float) -> dict[str, object]:
    """:func:`clock_row` at each display rate the emulated headset's session in ``page``
    offers (its own clock, at the rate set through ``updateTargetFrameRate``)."""
    rows = {}
    for rate in page.evaluate("vrcatch.frameRates()"):  # type: ignore[attr-defined]
        page.evaluate(f"vrcatch.setFrameRate({rate})")  # type: ignore[attr-defined]
        rows[f"headset {rate:g} Hz"] = clock_row(page, app, probes, step)
    return rows


def webxr_app(folder: Path) -> object:
    """The app with ``--input webxr`` on a free port and its XR page's on another, its
    sessions, models and results under ``folder``; not started."""
    from vrcatch_web.app.browser import free_port
    from vrcatch_web.app.server import CatchApp

    return CatchApp(
        port=free_port(),
        xr_port=0,
        input_spec="webxr",
        sessions_dir=folder / "sessions",
        models_dir=folder / "models",
        results_dir=folder / "results",
    )


def emulated_page(
    browser: object, url: str, viewport: tuple[int, int], init_script: str | None = None
) -> object:
    """A new page of ``viewport`` (CSS pixels) with the benchmark's timeout, entered on the
    emulated headset at the XR page ``url`` (closed again if entering fails);
    ``init_script`` runs in it before the page's own scripts."""
    from vrcatch_web.app.browser import enter_emulated_xr

    width, height = viewport
    page = browser.new_page(viewport={"width": width, "height": height})  # type: ignore[attr-defined]
    page.set_default_timeout(WAIT_MS)
    try:
        if init_script is not None:
            page.add_init_script(init_script)  # type: ignore[attr-defined]
        enter_emulated_xr(page, url)
    except BaseException:
        page.close()
        raise
    return page


def window_page(
    browser: object, app: object, viewport: tuple[int, int], init_script: str | None = None
) -> object:
    """The emulated page on the window's requestAnimationFrame (``clock=window``: headless
    Chromium's 60 Hz, a desktop display's), entered and recording its frame times;
    ``init_script`` as for :func:`emulated_page`."""
    url = app.xr.url  # type: ignore[attr-defined]
    window_url = f"{url}{'&' if '?' in url else '?'}clock=window"
    page = emulated_page(browser, window_url, viewport, init_script)
    page.evaluate(RECORD_FRAME_TIMES)
    return page


#: Chromium's flags against background throttling (Playwright passes them by default)
THROTTLING_FLAGS = (
    "--disable-renderer-backgrounding",
    "--disable-background-timer-throttling",
    "--disable-backgrounding-occluded-windows",
)


def processes() -> dict[int, tuple[int, list[str]]]:
    """Every process this one can read in /proc: its parent's pid and its command line."""
    found: dict[int, tuple[int, list[str]]] = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            args = (entry / "cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        parent = int(stat.rpartition(")")[2].split()[1])
        found[int(entry.name)] = (parent, [a.decode(errors="replace") for a in args if a])
    return found


def descendants(
    root: int, table: dict[int, tuple[int, list[str]]] | None = None
) -> dict[int, list[str]]:
    """The processes under ``root`` (not ``root`` itself), each with its command line."""
    table = processes() if table is None else table

    def under(pid: int) -> bool:
        while pid > 1:
            pid = table[pid][0] if pid in table else 1
            if pid == root:
                return True
        return False

    return {pid: args for pid, (_, args) in table.items() if under(pid)}


def our_chromium_flags() -> dict[str, bool]:
    """Which of :data:`THROTTLING_FLAGS` the browser this process started runs with (its
    command line in /proc, found among this process's descendants)."""
    ours = descendants(os.getpid()).values()
    browsers = [a for a in ours if a and "chromium" in a[0]]
    return {flag: any(flag in a for a in browsers) for flag in THROTTLING_FLAGS}


class CoresMixed(RuntimeError):
    """A process of the app's side or the browser's may run on the other side's cores."""


def split_cores(allowed: Iterable[int]) -> tuple[frozenset[int], frozenset[int]]:
    """``--split-cores``: the app's cores and the browser's, the first half of ``allowed``
    (the cores this process may use; at least one) and the rest.  ``ValueError`` with fewer
    than two."""
    cores = sorted(set(allowed))
    if len(cores) < 2:
        raise ValueError(f"--split-cores needs two cores or more; this process may use {cores}")
    half = len(cores) // 2
    return frozenset(cores[:half]), frozenset(cores[half:])


@contextlib.contextmanager
def on_cores(cores: frozenset[int] | None) -> Iterator[None]:
    """This thread on ``cores`` inside the block (the threads and processes it starts there
    inherit them), back on its own after; ``None``: unchanged."""
    if cores is None:
        yield
        return
    before = os.sched_getaffinity(0)
    os.sched_setaffinity(0, cores)
    try:
        yield
    finally:
        os.sched_setaffinity(0, before)


def thread_cores(pid: int) -> dict[int, tuple[str, frozenset[int]]]:
    """Each thread of ``pid``: its name and the cores it may run on (``Cpus_allowed_list``);
    empty if the process has ended."""
    found: dict[int, tuple[str, frozenset[int]]] = {}
    with contextlib.suppress(FileNotFoundError, ProcessLookupError):
        for task in Path(f"/proc/{pid}/task").iterdir():
            try:
                status = (task / "status").read_text()
            except (FileNotFoundError, ProcessLookupError):
                continue  # a thread that has just ended
            fields = dict(line.split(":", 1) for line in status.splitlines() if ":" in line)
            cores: set[int] = set()
            for part in fields["Cpus_allowed_list"].strip().split(","):
                first, _, last = part.partition("-")
                cores.update(range(int(first), int(last or first) + 1))
            found[int(task.name)] = (fields["Name"].strip(), frozenset(cores))
    return found


def core_sides(
    app_cores: frozenset[int], browser_cores: frozenset[int], root: int | None = None
) -> dict[str, tuple[frozenset[int], list[int]]]:
    """The processes of each side and its cores: the browser's, Playwright's driver (a child
    of ``root``, this process unless told) and everything under it (Chromium); the app's,
    ``root`` and its other processes (the loop process)."""
    root = os.getpid() if root is None else root
    table = processes()
    under = descendants(root, table)
    drivers = {pid for pid, args in under.items() if "run-driver" in args}
    if not drivers:
        raise CoresMixed("no Playwright driver among this process's children: no browser side")
    browser = set(drivers)
    for driver in drivers:
        browser |= set(descendants(driver, table))
    return {
        "app": (app_cores, [root, *sorted(pid for pid in under if pid not in browser)]),
        "browser": (browser_cores, sorted(browser)),
    }


def pin_sides(
    app_cores: frozenset[int], browser_cores: frozenset[int], root: int | None = None
) -> list[str]:
    """Put every thread of each side (:func:`core_sides`) on its side's cores, whatever it
    inherited or set itself (SwiftShader's workers pin themselves to cores, Mesa's shader
    cache thread asks for them all); the threads moved, ``"side: name (tid)"``."""
    moved = []
    for side, (cores, pids) in core_sides(app_cores, browser_cores, root).items():
        for pid in pids:
            for tid, (name, allowed) in thread_cores(pid).items():
                if allowed != cores:
                    with contextlib.suppress(ProcessLookupError):  # ended meanwhile
                        os.sched_setaffinity(tid, cores)
                        moved.append(f"{side}: {name} ({tid})")
    return moved


def check_split(
    app_cores: frozenset[int], browser_cores: frozenset[int], root: int | None = None
) -> dict[str, object]:
    """Read back where every thread of each side (:func:`core_sides`) may run.  Raises
    :class:`CoresMixed` naming the first one that may run on a core not its side's; else each
    side's cores and its count of processes and threads."""
    figures: dict[str, object] = {}
    for side, (cores, pids) in core_sides(app_cores, browser_cores, root).items():
        threads = 0
        for pid in pids:
            for tid, (name, allowed) in thread_cores(pid).items():
                if not allowed <= cores:
                    raise CoresMixed(
                        f"thread {name!r} ({tid}) of process {pid}, on the {side}'s side, may "
                        f"run on cores {sorted(allowed)}, not only {sorted(cores)}"
                    )
                threads += 1
        figures[side] = {"cores": sorted(cores), "processes": len(pids), "threads": threads}
    return figures


def wait_pages_closed(app: object) -> None:
    """Until the XR server has seen every page's socket close, so the next page's poses drive
    the hand from its first (one page drives it at a time: ``inputs/webxr.py``)."""
    deadline = time.monotonic() + WAIT_MS / 1000
    while app.device.status().extra["clients"]:  # type: ignore[attr-defined]
        if time.monotonic() > deadline:
            raise TimeoutError("a closed page's socket is still open on the XR server")
        time.sleep(0.01)


def blank_page_raf(
    browser: object, seconds: float = 3.0, viewport: tuple[int, int] = VIEWPORT
) -> list[float]:
    """requestAnimationFrame intervals (ms) of an empty page in the same browser: headless
    Chromium's own frame clock, without WebGL or our page."""
    width, height = viewport
    page = browser.new_page(viewport={"width": width, "height": height})  # type: ignore[attr-defined]
    try:
        page.set_content("<html><body>blank</body></html>")
        return page.evaluate(
            "(ms) => new Promise((done) => { const t = []; const tick = (now) => { t.push(now); "
            "if (now - t[0] < ms) requestAnimationFrame(tick); else "
            "done(t.slice(1).map((x, i) => x - t[i])); }; requestAnimationFrame(tick); })",
            1000.0 * seconds,
        )
    finally:
        page.close()


def soak(page: object, app: object, seconds: float, step: float) -> dict[str, object]:
    """WebXR probes one after the other for ``seconds``: p50 / p99 per minute, and the server's
    counters of frames held back (flow control) and skipped (a socket that had not drained)."""

    xr = app.xr  # type: ignore[attr-defined]
    held, skipped, sent = xr.frames_held, xr.frames_skipped, xr.frames_sent
    began = time.monotonic()
    minutes: list[list[float]] = []
    while (elapsed := time.monotonic() - began) < seconds:
        latency, _ = webxr_probes(page, app, 2, step)
        minute = int(elapsed // 60)
        while len(minutes) <= minute:
            minutes.append([])
        minutes[minute].extend(latency)
    per_minute = [percentiles(m) for m in minutes if m]
    return {
        "seconds": seconds,
        "per_minute_ms": per_minute,
        "all_ms": percentiles([v for m in minutes for v in m]),
        "last_to_first_minute_p50": per_minute[-1]["p50"] / per_minute[0]["p50"],
        "frames_sent": xr.frames_sent - sent,
        "frames_held": xr.frames_held - held,
        "frames_skipped_for_backlog": xr.frames_skipped - skipped,
    }


def external_probes(page: object, probes: int, step: float, move: object) -> list[float]:
    """Latencies (ms) of ``probes`` moves made by ``move(i)`` (which returns the wall time of the
    pose event, ms since the epoch) to the page's frame showing the tcp moved."""
    start = page.evaluate("vrcatch.latency.length")  # type: ignore[attr-defined]
    for i in range(probes):
        page.evaluate(f"vrcatch.startExternalProbe({step / 2})")  # type: ignore[attr-defined]
        sent = move(i)  # type: ignore[operator]
        page.evaluate(f"vrcatch.probe.sentAtEpoch = {sent}")  # type: ignore[attr-defined]
        page.wait_for_function(f"vrcatch.latency.length >= {start + i + 1}")  # type: ignore[attr-defined]
    return page.evaluate(f"vrcatch.latency.slice({start})")  # type: ignore[attr-defined]


def client_round_trips(app: object, pings: int) -> list[float]:
    """Round trips (ms) of a Python WebSocket client on loopback to the same server: the wire
    and the server's event loop without the page's main thread."""

    from websockets.sync.client import connect

    xr = app.xr  # type: ignore[attr-defined]
    times = []
    with connect(f"ws://127.0.0.1:{xr.port}/xr/ws", origin=f"http://127.0.0.1:{xr.port}") as ws:
        for i in range(pings):
            sent = time.perf_counter()
            ws.send(json.dumps({"type": "ping", "id": i}))
            while json.loads(ws.recv(timeout=60)).get("type") != "pong":
                pass  # frames arrive on the same socket
            times.append(1000.0 * (time.perf_counter() - sent))
    return times


def other_inputs(
    app: object, page: object, probes: int, step: float
) -> tuple[dict[str, list[float]], dict[str, list]]:
    """The mouse (``MouseHand.set_position``, what a drag calls) and the PATRIOT emulator on a
    pty, seen in the same page (which shows the loop's frames whatever the input)."""

    from vrcatch_web import calibration
    from vrcatch_web.inputs.emulator import PatriotEmulator

    x = np.array([step, 0.0, 0.0])
    app.switch_input("mouse")  # type: ignore[attr-defined]
    mouse = app.device  # type: ignore[attr-defined]
    base = mouse.read().position

    def move_mouse(i: int) -> float:
        sent = 1000.0 * time.time()
        mouse.set_position(base + ((i + 1) % 2) * x)
        return sent

    result = {"mouse": external_probes(page, probes, step, move_mouse)}
    hops = {"mouse": page.evaluate(f"vrcatch.hops.slice(-{probes})")}  # type: ignore[attr-defined]
    app.set_calibration(calibration.default_workspace_map())  # type: ignore[attr-defined]
    hand = SteppedHand(calibration.DEFAULT_REACH_CENTRE, x / calibration.DEFAULT_SCALE)
    emulator = PatriotEmulator(rate=60.0, trajectory=hand, reset_delay=0.1)
    path = emulator.start()
    try:
        app.switch_input(f"patriot:{path}")  # type: ignore[attr-defined]
        from vrcatch_web import control

        control.wait_until(
            lambda: getattr(app.loop.last_sample, "frame", "") == "tracker",  # type: ignore[attr-defined]
            60.0,
        )
        time.sleep(1.0)  # the arm settles at the tracker's first pose before the first probe

        def move_patriot(i: int) -> float:
            hand.jump()
            while hand.moved_at is None:
                time.sleep(0.001)
            return hand.moved_at

        result["patriot"] = external_probes(page, probes, step, move_patriot)
        hops["patriot"] = page.evaluate(f"vrcatch.hops.slice(-{probes})")  # type: ignore[attr-defined]
    finally:
        app.switch_input("mouse")  # type: ignore[attr-defined]
        emulator.stop()
    return result, hops


def measure(
    probes: int,
    pings: int,
    step: float,
    with_others: bool = True,
    with_clocks: bool = True,
    soak_seconds: float = 0.0,
    viewport: tuple[int, int] = VIEWPORT,
    renderer: str = "swiftshader",
    cache_clear_reads: bool = False,
    cores: tuple[frozenset[int], frozenset[int]] | None = None,
    app_threads_realtime: bool = False,
) -> dict[str, object]:
    """Run the app and the emulated page (``viewport``: its size in CSS pixels, which IWER
    draws both eyes into); the figures as a dict.  ``with_clocks``: then the WebXR probes at
    each of the headset's display rates (:func:`headset_rates`) and on the window's clock
    (:func:`window_page`), where the mouse and the PATRIOT are measured too.  ``renderer``: a
    key of ``renderers.RENDERERS``, which Chromium draws on (:class:`renderers.WrongRenderer`
    if the page does not); ``cache_clear_reads``: every emulated page runs
    ``renderers.CACHE_CLEAR_READS``.  ``cores``: the app's cores and the browser's
    (:func:`split_cores`; :class:`CoresMixed` if a thread is found on the other side's);
    None: wherever the OS puts them.  ``app_threads_realtime``: the app's path threads under
    SCHED_FIFO for the whole run (``CatchApp.set_app_threads_realtime``), not only in their
    comparison row."""
    from playwright.sync_api import sync_playwright

    from vrcatch_web.app.browser import launch_chromium

    init = CACHE_CLEAR_READS if cache_clear_reads else None
    app_cores, browser_cores = (None, None) if cores is None else cores
    placed: dict[str, object] | None = None
    with tempfile.TemporaryDirectory() as tmp, on_cores(app_cores):
        app = webxr_app(Path(tmp))
        app.start()  # its threads and its loop process inherit the app's cores
        if app_threads_realtime:
            app.set_app_threads_realtime(True)
        try:
            with contextlib.ExitStack() as stack:
                with on_cores(browser_cores):  # the driver and Chromium inherit the browser's
                    p = stack.enter_context(sync_playwright())
                    browser = launch_chromium(p, args=RENDERERS[renderer].chromium_args())
                try:
                    page = emulated_page(browser, app.xr.url, viewport, init)
                    webgl_renderer = page_renderer(page, renderer)
                    if cores is not None:  # every process up: each thread on its side's cores
                        moved = pin_sides(*cores)
                        check_split(*cores)
                    for i in range(pings):  # the baseline: one ping in flight at a time
                        page.evaluate(f"vrcatch.ping({i})")
                        page.wait_for_function(f"vrcatch.rtt.length >= {i + 1}")
                    page.evaluate(RECORD_FRAME_TIMES)
                    latency, hops = webxr_probes(page, app, probes, step)
                    app.xr.flow_control = False  # the same page, every frame sent
                    unflowed, unflowed_hops = webxr_probes(page, app, probes, step)
                    app.xr.flow_control = True
                    app_threads = app.set_app_threads_realtime(True)  # the app's threads FIFO
                    realtime, realtime_hops = webxr_probes(page, app, probes, step)
                    app.set_app_threads_realtime(app_threads_realtime)
                    page.evaluate("vrcatch.render = false")  # the same page, nothing drawn
                    bare, bare_hops = webxr_probes(page, app, probes, step)
                    page.evaluate("vrcatch.render = true")
                    if soak_seconds > 0:  # still WebXR, with flow control
                        soaked = soak(page, app, soak_seconds, step)
                    client_rtt = client_round_trips(app, pings)  # the page still running
                    rtt = page.evaluate("vrcatch.rtt")
                    times = np.asarray(frame_periods(page))
                    clocks = headset_rates(page, app, probes, step) if with_clocks else {}
                    page.close()  # one page drives the hand at a time
                    wait_pages_closed(app)
                    # the window's 60 Hz: WebXR, then the mouse and the PATRIOT, whose operator
                    # looks at a desktop display
                    window = window_page(browser, app, viewport, init)
                    if cores is not None:  # its renderer's threads, and Mesa's new cache thread
                        moved += pin_sides(*cores)
                    if with_clocks:
                        clocks["window (Chromium)"] = clock_row(window, app, probes, step)
                    others, other_hops = (
                        other_inputs(app, window, probes, step) if with_others else ({}, {})
                    )
                    window.close()
                    blank = blank_page_raf(browser, viewport=viewport)
                    flags = our_chromium_flags()
                    if cores is not None:  # again: no thread started since has left its side
                        placed = {**check_split(*cores), "threads_moved": moved}
                finally:
                    browser.close()
            skipped = app.xr.frames_skipped
        finally:
            app.stop()
    pose = percentiles(latency)
    wire = percentiles(client_rtt)
    period = percentiles(times.tolist())
    beyond = pose["p99"] - wire["p99"]
    result = {
        "webxr_pose_to_frame_ms": pose,
        "webxr_no_flow_control_pose_to_frame_ms": percentiles(unflowed),
        "webxr_app_threads_realtime_pose_to_frame_ms": percentiles(realtime),
        "webxr_not_drawn_pose_to_frame_ms": percentiles(bare),
        "app_threads_scheduling": app_threads,
        "app_threads_realtime_throughout": app_threads_realtime,
        **{f"{name}_event_to_frame_ms": percentiles(v) for name, v in others.items()},
        "ws_round_trip_ms": percentiles(rtt),
        "ws_round_trip_client_ms": wire,
        "frame_period_ms": period,
        "p99_beyond_wire_ms": beyond,
        "ratio_p50_to_wire": pose["p50"] / wire["p50"] if wire["p50"] > 0 else float("inf"),
        "pose_to_frame_in_frame_periods_p50": pose["p50"] / period["p50"],
        "goal_beyond_wire_ms": GOAL_BEYOND_WIRE_MS,
        "goal_met": bool(beyond <= GOAL_BEYOND_WIRE_MS),
        "frames_skipped_for_backlog": int(skipped),
        "blank_page_raf_ms": percentiles(blank),
        "chromium_throttling_flags": flags,
        "hops_ms": {
            "webxr": hop_times(hops),
            "webxr_no_flow_control": hop_times(unflowed_hops),
            "webxr_app_threads_realtime": hop_times(realtime_hops),
            "webxr_not_drawn": hop_times(bare_hops),
            **{name: hop_times(h) for name, h in other_hops.items()},
        },
        "p99_beyond_wire_ms_per_input": {
            name: percentiles(v)["p99"] - wire["p99"]
            for name, v in {"webxr": latency, **others}.items()
        },
        "step_m": step,
        "viewport": list(viewport),
        "renderer": renderer,
        "webgl_renderer": webgl_renderer,
        "clear_reads_cached": cache_clear_reads,
        "cores": placed,
        "load_1min": os.getloadavg()[0],
    }
    if soak_seconds > 0:
        result["soak"] = soaked
    result["webxr_by_clock"] = {name: clock_figures(row, wire) for name, row in clocks.items()}
    return result


def clock_figures(row: dict[str, object], wire: dict[str, float]) -> dict[str, object]:
    """A :func:`clock_row`'s figures: its percentiles, and its p99 beyond the wire's and the
    goal's verdict, drawn and not drawn."""
    pose = percentiles(row["pose_to_frame"])  # type: ignore[arg-type]
    bare = percentiles(row["not_drawn"])  # type: ignore[arg-type]
    period = percentiles(row["frame_period"])  # type: ignore[arg-type]
    beyond = pose["p99"] - wire["p99"]
    return {
        "clock": row["clock"],
        "pose_to_frame_ms": pose,
        "not_drawn_pose_to_frame_ms": bare,
        "frame_period_ms": period,
        "p99_beyond_wire_ms": beyond,
        "not_drawn_p99_beyond_wire_ms": bare["p99"] - wire["p99"],
        "pose_to_frame_in_frame_periods_p50": pose["p50"] / period["p50"],
        "goal_met": bool(beyond <= GOAL_BEYOND_WIRE_MS),
        "not_drawn_goal_met": bool(bare["p99"] - wire["p99"] <= GOAL_BEYOND_WIRE_MS),
        "hops_ms": hop_times(row["hops"]),  # type: ignore[arg-type]
        "frames_missed_slots": row["frames_missed_slots"],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--probes", type=int, default=40, help="pose jumps timed")
    parser.add_argument("--pings", type=int, default=100, help="WebSocket round trips timed")
    parser.add_argument("--step", type=float, default=0.02, help="controller jump, metres")
    parser.add_argument(
        "--webxr-only", action="store_true", help="leave out the mouse and the PATRIOT emulator"
    )
    parser.add_argument(
        "--no-clocks",
        action="store_true",
        help="leave out the WebXR probes at each headset display rate and on the window's clock",
    )
    parser.add_argument(
        "--soak", type=float, default=0.0, metavar="SECONDS", help="then probe WebXR this long"
    )
    parser.add_argument(
        "--viewport",
        default=f"{VIEWPORT[0]}x{VIEWPORT[1]}",
        metavar="WxH",
        help="the page's size in CSS pixels (IWER draws both eyes into it; SwiftShader's cost "
        "grows with it)",
    )
    parser.add_argument(
        "--renderer",
        choices=list(RENDERERS),
        default="swiftshader",
        help="what Chromium draws on (benchmarks/renderers.py; swiftshader, every browser "
        "test's, is the goal's)",
    )
    parser.add_argument(
        "--cache-clear-reads",
        action="store_true",
        help="answer IWER's three reads of the clear values in the page (renderers.py)",
    )
    parser.add_argument(
        "--split-cores",
        action="store_true",
        help="the app on half the cores, Chromium on the other half (one each on two cores)",
    )
    parser.add_argument(
        "--app-threads-realtime",
        action="store_true",
        help="the app's threads on the path under SCHED_FIFO for every row, not only their own",
    )
    args = parser.parse_args()
    cores = None
    if args.split_cores:
        try:
            cores = split_cores(os.sched_getaffinity(0))
        except ValueError as few:
            parser.error(str(few))
    try:
        width, height = (int(v) for v in args.viewport.lower().split("x"))
    except ValueError:
        parser.error(f"--viewport must be WIDTHxHEIGHT, e.g. 480x360, got {args.viewport!r}")
    if not (64 <= width <= 3840 and 64 <= height <= 2160):
        parser.error(f"--viewport must be between 64x64 and 3840x2160, got {args.viewport}")
    if args.probes < 2 or args.pings < 2:
        parser.error("--probes and --pings must be >= 2")
    if not 0.002 <= args.step <= 0.2:
        parser.error(f"--step must be in [0.002, 0.2] m, got {args.step}")
    if args.soak < 0:
        parser.error(f"--soak must be >= 0 seconds, got {args.soak}")
    load_before = os.getloadavg()[0]
    try:
        result = measure(
            args.probes,
            args.pings,
            args.step,
            with_others=not args.webxr_only,
            with_clocks=not args.no_clocks,
            soak_seconds=args.soak,
            viewport=(width, height),
            renderer=args.renderer,
            cache_clear_reads=args.cache_clear_reads,
            cores=cores,
            app_threads_realtime=args.app_threads_realtime,
        )
    except WrongRenderer as wrong:
        parser.exit(2, f"teleop_latency.py: --renderer {args.renderer}: {wrong}\n")
    except CoresMixed as mixed:
        parser.exit(2, f"teleop_latency.py: --split-cores: {mixed}\n")
    result["load_1min_before"] = load_before
    cached = ", IWER's reads cached" if args.cache_clear_reads else ""
    if cores is not None:
        cached += f"; app on cores {sorted(cores[0])}, browser on {sorted(cores[1])}"
    if args.app_threads_realtime:
        cached += f"; app threads {result['app_threads_scheduling']} throughout"
    table = Table(
        title="teleop latency in the page (headless Chromium, IWER Quest 3; "
        f"{result['webgl_renderer']}{cached})"
    )
    for column in ("measure", "p50 ms", "p99 ms", "max ms", "n"):
        table.add_column(column)
    for name in (
        "webxr_pose_to_frame_ms",
        "webxr_no_flow_control_pose_to_frame_ms",
        "webxr_app_threads_realtime_pose_to_frame_ms",
        "webxr_not_drawn_pose_to_frame_ms",
        "mouse_event_to_frame_ms",
        "patriot_event_to_frame_ms",
        "ws_round_trip_ms",
        "ws_round_trip_client_ms",
        "frame_period_ms",
        "blank_page_raf_ms",
    ):
        if name not in result:
            continue
        r = result[name]
        table.add_row(name, f"{r['p50']:.1f}", f"{r['p99']:.1f}", f"{r['max']:.1f}", str(r["n"]))
    console = Console(file=sys.stderr)
    console.print(table)
    hops = Table(title="hops, p50 / p99 ms")
    hops.add_column("hop")
    inputs = list(result["hops_ms"])
    for name in inputs:
        hops.add_column(name)
    for hop, _, _ in HOPS:
        cells = []
        for name in inputs:
            h = result["hops_ms"][name].get(hop)
            cells.append("-" if h is None else f"{h['p50']:.1f} / {h['p99']:.1f}")
        hops.add_row(hop, *cells)
    console.print(hops)
    if result["webxr_by_clock"]:
        clocks = Table(title="WebXR by frame clock")
        columns = ("clock", "period", "drawn", "not drawn", "p99 beyond wire", "goal")
        for column in columns:
            clocks.add_column(column)
        verdict = {True: "met", False: "not"}
        for name, c in result["webxr_by_clock"].items():
            f, d, b = c["frame_period_ms"], c["pose_to_frame_ms"], c["not_drawn_pose_to_frame_ms"]
            clocks.add_row(
                name,
                f"{f['p50']:.1f} / {f['p99']:.1f}",
                f"{d['p50']:.1f} / {d['p99']:.1f}",
                f"{b['p50']:.1f} / {b['p99']:.1f}",
                f"{c['p99_beyond_wire_ms']:.1f} / {c['not_drawn_p99_beyond_wire_ms']:.1f}",
                f"{verdict[c['goal_met']]} / {verdict[c['not_drawn_goal_met']]}",
            )
        clocks.caption = (
            "period, drawn, not drawn: p50 / p99 ms (pose to frame); p99 beyond wire and goal "
            f"(<= {GOAL_BEYOND_WIRE_MS:.1f} ms): drawn / not drawn"
        )
        console.print(clocks)
    if "soak" in result:
        soaked = result["soak"]
        for minute, m in enumerate(soaked["per_minute_ms"]):
            print(
                f"soak minute {minute}: p50 {m['p50']:.1f} ms, p99 {m['p99']:.1f} ms, n {m['n']}",
                file=sys.stderr,
            )
    print(
        f"p99 beyond the wire: {result['p99_beyond_wire_ms']:.1f} ms "
        f"(goal <= {GOAL_BEYOND_WIRE_MS:.1f} ms: {'met' if result['goal_met'] else 'not met'})",
        file=sys.stderr,
    )
    print(json.dumps(result))


if __name__ == "__main__":
    main()
