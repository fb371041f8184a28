"""benchmarks/xr_draw_cost.py's reading of a Chromium trace: which waits of the page's main
thread are the compositor's readback and which are the frame callbacks' synchronous reads."""

from __future__ import annotations

import importlib
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.fixture
def draw_cost(monkeypatch: pytest.MonkeyPatch):
    monkeypatch.syspath_prepend(str(BENCHMARKS))
    return importlib.import_module("xr_draw_cost")


def _thread(pid: int, tid: int, name: str) -> dict:
    return {"ph": "M", "name": "thread_name", "pid": pid, "tid": tid, "args": {"name": name}}


def _x(pid: int, tid: int, name: str, ts: float, dur: float) -> dict:
    return {"ph": "X", "name": name, "pid": pid, "tid": tid, "ts": ts, "dur": dur}


def test_waits_inside_a_readback_are_the_readbacks_and_the_others_the_frame_callbacks(draw_cost):
    page, gpu, other = (1, 1), (2, 2), (1, 3)
    events = [
        _thread(*page, "CrRendererMain"),
        _thread(*gpu, "CrGpuMain"),
        _thread(*other, "DedicatedWorker thread"),
        _x(*page, "RunTask", 0, 4000),  # 0-10 ms of trace, the page busy 8 of them
        _x(*page, "GLES2::ReadPixels", 1000, 2000),
        _x(*page, "ImplementationBase::WaitForCmd", 1100, 1800),  # the readback's wait
        _x(*page, "RunTask", 6000, 4000),
        _x(*page, "ImplementationBase::WaitForCmd", 6500, 600),  # a frame callback's read
        _x(*page, "ImplementationBase::WaitForCmd", 8000, 400),
        _x(*gpu, "RunTask", 0, 2000),
        _x(*gpu, "RunTask", 1500, 1500),  # overlaps the one before: busy 0-3 ms
        _x(*other, "ImplementationBase::WaitForCmd", 2000, 5000),  # not the page's thread
    ]
    figures = draw_cost.trace_figures(events, frames=4)
    assert figures["span_ms"] == pytest.approx(10.0)
    assert figures["page_busy_share"] == pytest.approx(0.8)
    assert figures["readbacks"] == 1
    assert figures["readback_ms_each"] == pytest.approx(2.0)
    assert figures["readback_share"] == pytest.approx(0.2)
    assert figures["sync_reads_ms_per_frame"] == pytest.approx(1.0 / 4)
    assert figures["gpu_main_busy_share"] == pytest.approx(0.3)


def test_a_trace_without_the_page_is_refused_by_name(draw_cost):
    events = [_thread(2, 2, "CrGpuMain"), _x(2, 2, "RunTask", 0, 100)]
    with pytest.raises(ValueError, match="CrRendererMain"):
        draw_cost.trace_figures(events, frames=1)
    with pytest.raises(ValueError, match="no complete"):
        draw_cost.trace_figures([_thread(1, 1, "CrRendererMain")], frames=1)
