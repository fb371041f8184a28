"""benchmarks/xr_draw_cost.py's reading of a Chromium trace (which waits of the page's main
thread are the compositor's readback and which are the frame callbacks' synchronous reads),
its draw counter, and benchmarks/renderers.py: the renderers both latency benchmarks launch
Chromium on, and the clear reads answered in the page."""

from __future__ import annotations

import importlib
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.fixture
def draw_cost(monkeypatch: pytest.MonkeyPatch):
    monkeypatch.syspath_prepend(str(BENCHMARKS))
    return importlib.import_module("xr_draw_cost")


@pytest.fixture
def renderers(monkeypatch: pytest.MonkeyPatch):
    monkeypatch.syspath_prepend(str(BENCHMARKS))
    return importlib.import_module("renderers")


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


@pytest.mark.browser
def test_the_draw_counter_counts_every_draw_call_and_only_the_triangles(draw_cost) -> None:
    """:data:`COUNT_DRAWS` counts each draw call of WebGL 1 and 2, plain and instanced, and
    the triangles of those in ``TRIANGLES`` mode (instances times count / 3), not lines."""
    from playwright.sync_api import sync_playwright

    from vrcatch_web.app.browser import launch_chromium

    draws = """() => {
      const gl = document.createElement('canvas').getContext('webgl2');
      const shader = (type, text) => {
        const s = gl.createShader(type); gl.shaderSource(s, text); gl.compileShader(s);
        return s;
      };
      const program = gl.createProgram();
      gl.attachShader(program, shader(gl.VERTEX_SHADER,
        '#version 300 es\\nvoid main() { gl_Position = vec4(0.0); }'));
      gl.attachShader(program, shader(gl.FRAGMENT_SHADER,
        '#version 300 es\\nprecision mediump float; out vec4 c; void main() { c = vec4(1.0); }'));
      gl.linkProgram(program);
      gl.useProgram(program);
      const indices = gl.createBuffer();
      gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, indices);
      gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, new Uint16Array(12), gl.STATIC_DRAW);
      gl.drawArrays(gl.TRIANGLES, 0, 9);                                // 3 triangles
      gl.drawElements(gl.TRIANGLES, 12, gl.UNSIGNED_SHORT, 0);          // 4
      gl.drawArraysInstanced(gl.TRIANGLES, 0, 3, 5);                    // 5
      gl.drawElementsInstanced(gl.TRIANGLES, 6, gl.UNSIGNED_SHORT, 0, 2); // 4
      gl.drawArrays(gl.LINES, 0, 8);                                    // none
      const gl1 = document.createElement('canvas').getContext('webgl');
      gl1.drawArrays(gl1.TRIANGLES, 0, 6);                              // 2
      return [drawCount.calls, drawCount.triangles, gl.getError()];
    }"""
    with sync_playwright() as p:
        browser = launch_chromium(p)
        try:
            page = browser.new_page()
            page.add_init_script(draw_cost.COUNT_DRAWS)
            page.goto("about:blank")
            calls, triangles, error = page.evaluate(draws)
        finally:
            browser.close()
    assert error == 0
    assert (calls, triangles) == (6, 3 + 4 + 5 + 4 + 2)


#: set clear values on a WebGL 1 and a WebGL 2 context, reading them back after each step,
#: and clear and read a pixel with the last ones
CLEAR_VALUES_READ = """() => {
  const out = [];
  for (const kind of ['webgl', 'webgl2']) {
    const canvas = document.createElement('canvas');
    canvas.width = canvas.height = 4;
    const gl = canvas.getContext(kind, { stencil: true });
    const read = () => out.push([Array.from(gl.getParameter(gl.COLOR_CLEAR_VALUE)),
      gl.getParameter(gl.DEPTH_CLEAR_VALUE), gl.getParameter(gl.STENCIL_CLEAR_VALUE)]);
    read();
    gl.clearColor(0.2, 0.4, 0.6, 0.8); read();
    gl.clearColor(-1, 2, 0.5, 1.5); read();
    gl.clearDepth(0.25); read();
    gl.clearDepth(3); read();
    gl.clearStencil(5); read();
    gl.clearStencil(-1); read();
    gl.clearStencil(2.7); read();
    gl.clearColor(0.25, 0.5, 0.75, 1);
    gl.clear(gl.COLOR_BUFFER_BIT);
    const pixel = new Uint8Array(4);
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
    out.push(Array.from(pixel), gl.getParameter(gl.VIEWPORT).length, gl.getError());
  }
  return out;
}"""
#: run before :data:`CACHE_CLEAR_READS`: counts the clear-value reads that reach the context
COUNT_CLEAR_READS = """
window.clearReads = 0;
for (const Context of [WebGLRenderingContext, WebGL2RenderingContext]) {
  const { getParameter } = Context.prototype;
  Context.prototype.getParameter = function (name) {
    if ([this.COLOR_CLEAR_VALUE, this.DEPTH_CLEAR_VALUE, this.STENCIL_CLEAR_VALUE]
        .includes(name)) clearReads += 1;
    return getParameter.call(this, name);
  };
}
"""


@pytest.mark.browser
def test_the_cached_clear_reads_answer_what_chromium_does_without_reading_back(renderers) -> None:
    """:data:`CACHE_CLEAR_READS` answers the clear colour, depth and stencil exactly as
    Chromium's own ``getParameter`` does (defaults, in-range and clamped values, WebGL 1 and
    2), none of those reads reaches the context, and the clears still draw those values."""
    from playwright.sync_api import sync_playwright

    from vrcatch_web.app.browser import launch_chromium

    with sync_playwright() as p:
        browser = launch_chromium(p)
        try:
            results = []
            for scripts in ([COUNT_CLEAR_READS], [COUNT_CLEAR_READS, renderers.CACHE_CLEAR_READS]):
                page = browser.new_page()
                for script in scripts:
                    page.add_init_script(script)
                page.goto("about:blank")
                results.append((page.evaluate(CLEAR_VALUES_READ), page.evaluate("clearReads")))
                page.close()
        finally:
            browser.close()
    (chromium, chromium_reads), (cached, cached_reads) = results
    assert chromium_reads == 2 * 8 * 3  # every read reached the context without the cache
    assert cached == chromium
    assert cached_reads == 0
    assert chromium[8][:3] == [64, 128, 191] and chromium[10] == 0  # the clear drew its colour


def test_a_renderer_replaces_only_disable_gpu_in_the_browser_tests_flags(renderers) -> None:
    from vrcatch_web.app.browser import CHROMIUM_ARGS

    assert renderers.RENDERERS["swiftshader"].chromium_args() == CHROMIUM_ARGS
    llvmpipe = renderers.RENDERERS["llvmpipe"].chromium_args()
    assert "--disable-gpu" not in llvmpipe
    assert set(llvmpipe) == set(CHROMIUM_ARGS) - {"--disable-gpu"} | set(renderers.LLVMPIPE_ARGS)


@pytest.mark.browser
def test_each_renderer_draws_on_what_it_names_and_a_page_on_another_is_refused(
    renderers,
) -> None:
    """Chromium launched for ``swiftshader`` and for ``llvmpipe`` (Mesa's, which Debian's
    chromium depends on) draws WebGL on that renderer, and :func:`page_renderer` refuses a
    page on the other one, naming both, as the benchmarks do."""
    from playwright.sync_api import sync_playwright

    from vrcatch_web.app.browser import launch_chromium

    names = ("swiftshader", "llvmpipe")
    with sync_playwright() as p:
        for name, other in (names, names[::-1]):
            browser = launch_chromium(p, args=renderers.RENDERERS[name].chromium_args())
            try:
                page = browser.new_page()
                page.goto("about:blank")
                drawn_on = renderers.page_renderer(page, name)
                with pytest.raises(renderers.WrongRenderer) as wrong:
                    renderers.page_renderer(page, other)
            finally:
                browser.close()
            assert renderers.RENDERERS[name].expect in drawn_on
            assert drawn_on in str(wrong.value)
            assert renderers.RENDERERS[other].expect in str(wrong.value)
