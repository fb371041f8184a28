"""benchmarks/teleop_latency.py's ``--split-cores``: the app and the browser on cores of their
own (docs/webxr.md, "A core each for the app and the browser"), read back from /proc for real
processes and threads, and one short run of the benchmark itself with the split."""

from __future__ import annotations

import importlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
TWO_CORES = pytest.mark.skipif(
    len(os.sched_getaffinity(0)) < 2, reason="splitting the cores needs two of them"
)


@pytest.fixture
def latency(monkeypatch: pytest.MonkeyPatch):
    monkeypatch.syspath_prepend(str(BENCHMARKS))
    return importlib.import_module("teleop_latency")


def test_the_app_gets_the_first_half_of_the_cores_and_the_browser_the_rest(latency) -> None:
    assert latency.split_cores({0, 1}) == ({0}, {1})
    assert latency.split_cores([5, 2, 3, 7, 2]) == ({2, 3}, {5, 7})
    assert latency.split_cores(range(5)) == ({0, 1}, {2, 3, 4})
    with pytest.raises(ValueError, match=r"two cores or more; this process may use \[3\]"):
        latency.split_cores({3})


#: run as a process of its own (the root): its main thread and a thread of it on the app's
#: cores; a "driver" (a child whose command line says run-driver, as Playwright's does) started
#: on the browser's cores, and a child of that driver; then what the checks say, as JSON
SIDES = """
import json, os, subprocess, sys, threading, time
import teleop_latency as tl

app, browser = tl.split_cores(os.sched_getaffinity(0))
for task in os.listdir("/proc/self/task"):  # this one and those its imports started
    os.sched_setaffinity(int(task), app)
stop = threading.Event()
threading.Thread(target=stop.wait, daemon=True).start()
out = {"no driver": None}
try:
    tl.check_split(app, browser)
except tl.CoresMixed as e:
    out["no driver"] = str(e)
with tl.on_cores(browser):
    child = "import time; time.sleep(120)"
    driver = subprocess.Popen([sys.executable, "-c",
        f"import subprocess, sys, time; subprocess.Popen([sys.executable, '-c', {child!r}]); "
        "time.sleep(120)", "run-driver"])
try:
    out["main thread back on"] = sorted(os.sched_getaffinity(0))
    while not tl.descendants(driver.pid):
        time.sleep(0.01)
    grandchild = next(iter(tl.descendants(driver.pid)))
    out["pids"] = {"root": os.getpid(), "driver": driver.pid, "grandchild": grandchild}
    out["root's threads"] = len(os.listdir("/proc/self/task"))
    out["placed"] = tl.check_split(app, browser)
    os.sched_setaffinity(grandchild, app | browser)  # as Mesa's cache thread does for itself
    try:
        tl.check_split(app, browser)
    except tl.CoresMixed as e:
        out["grandchild astray"] = str(e)
    out["moved"] = tl.pin_sides(app, browser)
    out["placed again"] = tl.check_split(app, browser)
    late = threading.Thread(target=stop.wait, daemon=True)  # a thread of the root, then moved
    late.start()
    os.sched_setaffinity(late.native_id, browser)
    try:
        tl.check_split(app, browser)
    except tl.CoresMixed as e:
        out["root's thread astray"] = str(e)
finally:  # they hold this process's stdout open
    for pid in tl.descendants(os.getpid()):
        os.kill(pid, 9)
print(json.dumps(out))
"""


@TWO_CORES
def test_each_sides_processes_and_threads_are_read_back_and_a_stray_is_named_and_moved() -> None:
    """The checks read real processes in /proc: the root and its threads are the app's side;
    the driver and what it starts, the browser's.  A thread that may run on the other side's
    cores is refused by name, whichever side it is on; :func:`pin_sides` moves it back."""
    run = subprocess.run(
        [sys.executable, "-c", SIDES],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "PYTHONPATH": str(BENCHMARKS)},
        check=True,
    )
    out = json.loads(run.stdout)
    cores = sorted(os.sched_getaffinity(0))
    half = len(cores) // 2
    app, browser = cores[:half], cores[half:]
    pids = out["pids"]
    assert "no Playwright driver" in out["no driver"]
    assert out["main thread back on"] == app
    assert out["placed"] == {
        "app": {"cores": app, "processes": 1, "threads": out["root's threads"]},
        "browser": {"cores": browser, "processes": 2, "threads": 2},
    }
    astray = out["grandchild astray"]
    assert f"of process {pids['grandchild']}, on the browser's side" in astray
    assert f"may run on cores {cores}, not only {browser}" in astray
    grandchild = pids["grandchild"]
    assert out["moved"] in [[f"browser: {name} ({grandchild})"] for name in ("python", "python3")]
    assert out["placed again"] == out["placed"]
    assert (
        f"of process {pids['root']}, on the app's side, may run on cores {browser}"
        in (out["root's thread astray"])
    )


@TWO_CORES
@pytest.mark.browser
def test_a_short_run_with_split_cores_keeps_the_app_and_chromium_apart() -> None:
    """The benchmark itself, as a user runs it, two probes (in a process of its own: it pins
    every thread of its process): every thread of the app (its process and the loop process)
    and of Chromium was on its side's cores when the run ended (the run is refused
    otherwise), SwiftShader's self-pinned workers among those moved, and the probes timed."""
    args = ["--probes", "2", "--pings", "2", "--webxr-only", "--no-clocks", "--split-cores"]
    run = subprocess.run(
        [sys.executable, str(BENCHMARKS / "teleop_latency.py"), *args],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert run.returncode == 0, run.stderr[-2000:]
    result = json.loads(run.stdout.splitlines()[-1])
    cores = sorted(os.sched_getaffinity(0))
    half = len(cores) // 2
    placed = result["cores"]
    assert placed["app"]["cores"] == cores[:half]
    assert placed["browser"]["cores"] == cores[half:]
    assert placed["app"]["processes"] >= 2  # the benchmark's process and the loop process
    assert placed["browser"]["processes"] >= 4  # the driver, Chromium's browser, GPU, renderer
    assert any(m.startswith("browser: Thread<") for m in placed["threads_moved"])
    assert result["webxr_pose_to_frame_ms"]["n"] == 2
    assert result["webxr_not_drawn_pose_to_frame_ms"]["n"] == 2
    assert f"app on cores {cores[:half]}, browser on {cores[half:]}" in run.stderr
