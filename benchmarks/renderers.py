"""The renderers headless Chromium can draw the WebXR page on, for the benchmarks (issue 16).

Every browser test runs Chromium with ``--disable-gpu``: WebGL on SwiftShader, composited in
software.  docs/webxr.md ("A faster software renderer, and IWER's reads") argues for two more
ways, which take out costs of the harness a headset does not have: compositing on SwiftShader
as a GPU, and drawing and compositing on Mesa's llvmpipe through EGL.  It also argues for
answering IWER's three reads of the clear values in the page (:data:`CACHE_CLEAR_READS`).
``xr_draw_cost.py`` and ``teleop_latency.py`` both take them from here; a page that does not
draw on the renderer it was launched for is refused (:func:`page_renderer`).
"""

from __future__ import annotations

from dataclasses import dataclass

#: Chromium drawing and compositing on SwiftShader as its GPU, instead of ``--disable-gpu``
GPU_COMPOSITING_ARGS = ("--use-angle=swiftshader", "--enable-unsafe-swiftshader")
#: Chromium drawing and compositing on the system's GL through EGL, which is Mesa's llvmpipe
#: on a machine without a GPU (Debian's ``libgl1-mesa-dri``), instead of ``--disable-gpu``
LLVMPIPE_ARGS = ("--use-gl=angle", "--use-angle=gl-egl", "--ignore-gpu-blocklist")
#: the WebGL renderer a page got (``WEBGL_debug_renderer_info``)
RENDERER_JS = (
    "(() => { const gl = document.createElement('canvas').getContext('webgl2'); "
    "const info = gl && gl.getExtension('WEBGL_debug_renderer_info'); "
    "return info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : String(gl); })()"
)
#: run before the page's scripts: ``getParameter`` answers the clear colour, depth and
#: stencil values from the values last given to ``clearColor``, ``clearDepth`` and
#: ``clearStencil`` (wrapped) instead of reading them back from the GPU process, as IWER does
#: three times before each XR frame; every GL call still reaches the context unchanged
CACHE_CLEAR_READS = """
for (const Context of [WebGLRenderingContext, WebGL2RenderingContext]) {
  const proto = Context.prototype;
  const { getParameter, clearColor, clearDepth, clearStencil } = proto;
  const values = new WeakMap();
  // as Chromium keeps them: the colour as given, the depth clamped to [0, 1], the stencil
  // as a 32-bit integer (tests/test_xr_draw_cost.py compares with its own reads)
  const clamped = (x) => Math.fround(Math.min(1, Math.max(0, x)));
  const of = (gl) => {
    let v = values.get(gl);
    if (v === undefined) {
      v = { color: [0, 0, 0, 0], depth: 1, stencil: 0 };
      values.set(gl, v);
    }
    return v;
  };
  proto.clearColor = function (r, g, b, a) {
    of(this).color = [r, g, b, a].map(Math.fround);
    return clearColor.call(this, r, g, b, a);
  };
  proto.clearDepth = function (depth) {
    of(this).depth = clamped(depth);
    return clearDepth.call(this, depth);
  };
  proto.clearStencil = function (s) {
    of(this).stencil = s | 0;
    return clearStencil.call(this, s);
  };
  proto.getParameter = function (name) {
    if (name === this.COLOR_CLEAR_VALUE) return new Float32Array(of(this).color);
    if (name === this.DEPTH_CLEAR_VALUE) return of(this).depth;
    if (name === this.STENCIL_CLEAR_VALUE) return of(this).stencil;
    return getParameter.call(this, name);
  };
}
"""


@dataclass(frozen=True)
class Renderer:
    """How Chromium draws: its flags in place of ``--disable-gpu`` (none: with it, as every
    browser test runs) and what its WebGL renderer string must contain."""

    args: tuple[str, ...]
    expect: str

    def chromium_args(self) -> tuple[str, ...]:
        """The browser tests' Chromium flags, with ``--disable-gpu`` replaced by this
        renderer's flags (unchanged if it has none)."""
        from vrcatch_web.app.browser import CHROMIUM_ARGS

        if not self.args:
            return CHROMIUM_ARGS
        return tuple(a for a in CHROMIUM_ARGS if a != "--disable-gpu") + self.args


#: the renderers a row can run on; ``swiftshader`` is the browser tests' and the goal's
RENDERERS: dict[str, Renderer] = {
    "swiftshader": Renderer((), "SwiftShader"),
    "swiftshader, GPU compositing": Renderer(GPU_COMPOSITING_ARGS, "SwiftShader"),
    "llvmpipe": Renderer(LLVMPIPE_ARGS, "llvmpipe"),
}


class WrongRenderer(RuntimeError):
    """A page drew on another renderer than the one its browser was launched for."""


def page_renderer(page: object, name: str) -> str:
    """The WebGL renderer string of ``page``; raises :class:`WrongRenderer` naming both if it
    is not renderer ``name``'s (a key of :data:`RENDERERS`)."""
    renderer = page.evaluate(RENDERER_JS)  # type: ignore[attr-defined]
    expect = RENDERERS[name].expect
    if expect not in renderer:
        raise WrongRenderer(f"its page draws on {renderer!r}, not on {expect} ({name!r})")
    return renderer
