"""Public entry points: :func:`render` and :class:`Renderer`.

Both take a :class:`~kinegraph.animation.Frame` and return an image as a numpy
array: H×W×3 ``uint8`` RGB, or H×W×4 RGBA with ``alpha=True`` (straight alpha,
transparent background). Row 0 is the top of the picture.

Backends: ``"cpu"`` (numba rasterizer, always available, bit-for-bit deterministic),
``"gl"`` (moderngl on EGL: Mesa's llvmpipe without a GPU) and ``"auto"`` (GL when
it starts, else CPU with a one-line note on stderr; a frame with more lights than the
GL shaders take, 16, or more than 4 lights casting shadows, is drawn by the CPU backend).
"""

from __future__ import annotations

import sys
import threading

import numpy as np

from kinegraph import budgets, validate
from kinegraph.errors import RenderError
from kinegraph.render.image import AA_FACTORS
from kinegraph.render.overlay import draw_paths
from kinegraph.render.shadow import casting_lights

SHADING_MODES = ("flat", "gouraud", "phong", "wireframe", "hidden-line")
BACKENDS = ("auto", "cpu", "gl")


# The default of the pixels budget (pixels × aa): see kinegraph.budgets.PIXELS.
MAX_PIXELS = budgets.PIXELS.limit


def check_pixels(size, aa: int = 1, what: str = "size") -> tuple[int, int]:
    """``size`` as (width, height), checked, and within the pixels budget counting
    the supersampling: width × height × ``aa`` samples (see :mod:`kinegraph.budgets`)."""
    w, h = validate.size(size, what, RenderError)
    budgets.check(budgets.PIXELS, w * h * aa, f"{what} {w}×{h} with aa {aa}", RenderError)
    return w, h


def _check_size(size, aa: int = 1) -> tuple[int, int]:
    return check_pixels(size, aa)


#: Edge choices of the line modes (see :attr:`Renderer` ``edges``).
EDGE_MODES = ("feature", "all")


def _check_edges(edges) -> str:
    if not isinstance(edges, str) or edges not in EDGE_MODES:
        raise RenderError(f"edges {edges!r}: expected one of {', '.join(EDGE_MODES)} (feature: "
                          "polygon edges, not those between coplanar triangles; all: every "
                          "triangle edge)")
    return edges


def _check_shadows(shadows) -> bool:
    if not isinstance(shadows, (bool, np.bool_)):
        raise RenderError(f"shadows = {shadows!r}: expected True (every directional and spot "
                          "light casts) or False (each light's cast_shadows decides)")
    return bool(shadows)


def _check_options(shading, aa, backend, line_color):
    if shading not in SHADING_MODES:
        raise RenderError(f"shading {shading!r} is not a shading mode; valid: "
                          f"{', '.join(SHADING_MODES)}")
    if aa not in AA_FACTORS or isinstance(aa, bool):
        raise RenderError(f"aa = {aa!r}: valid anti-aliasing levels are 1, 4 and 16 "
                          "samples per pixel")
    if backend not in BACKENDS:
        raise RenderError(f"backend {backend!r} is not a renderer; valid: {', '.join(BACKENDS)}")
    if line_color is not None:
        return validate.color(line_color, "line_color", RenderError)
    return None


_FRAME_FIELDS = ("matrices", "meshes", "materials", "camera", "lights", "background")


def _check_frame(frame):
    """A Frame (what Animation.evaluate returns), not something else by mistake."""
    if not all(hasattr(frame, f) for f in _FRAME_FIELDS):
        raise RenderError(f"render was given a {type(frame).__name__}; expected a Frame, "
                          "e.g. animation.evaluate(t)")
    return frame


def _open_backend(backend: str):
    if backend == "cpu":
        from kinegraph.render.cpu import CpuBackend  # numba kernels, compiled on first use: start-up speed

        return CpuBackend()
    from kinegraph.render.gl_backend import (  # numba kernels, compiled on first use: start-up speed
        GlBackend,
        gl_unavailable_reason,
    )

    if backend == "gl":
        return GlBackend()        # raises RenderError saying why GL cannot start
    reason = gl_unavailable_reason()
    if reason is None:
        try:
            return GlBackend()
        except RenderError as exc:
            reason = exc.one_line()
    print(f"kinegraph: GL renderer unavailable ({reason}); using the CPU renderer",
          file=sys.stderr)
    from kinegraph.render.cpu import CpuBackend  # numba kernels, compiled on first use: start-up speed

    return CpuBackend()


def _fits(impl, frame, shadows: bool = False) -> bool:
    """Whether a backend can draw the frame (GL takes a bounded number of lights, and
    of lights that cast shadows)."""
    limit = getattr(impl, "max_lights", None)
    if limit is not None and len(frame.lights) > limit:
        return False
    casting = getattr(impl, "max_shadows", None)
    return casting is None or len(casting_lights(frame.lights, shadows)) <= casting


class Renderer:
    """Renders frame after frame with the same settings, keeping the backend's
    compiled kernels or GL context, its buffers and its uploaded meshes.

    size : (width, height) in pixels; width × height × aa must be within the pixels
        budget (:mod:`kinegraph.budgets`, 64 million by default).
    shading : one of :data:`SHADING_MODES`.
    aa : samples per pixel, 1, 4 or 16 (rendered at 1×, 2× or 4× and box-filtered).
    backend : "auto", "cpu" or "gl" (with "auto", a frame with more lights than GL
        takes is drawn by the CPU backend; :attr:`backend` names the main one).
    alpha : return RGBA (straight alpha) with a transparent background instead of
        the frame's background colour or gradient.
    cull : skip triangles whose back faces the camera (otherwise both sides are
        drawn, the back lit as if it faced us); the wireframe mode draws all edges.
    line_color : RGB of wireframe / hidden-line edges (default: black or white,
        whichever stands out from the background). In the hidden-line mode only
        opaque objects hide edges; translucent ones show all of theirs.
    edges : which edges the line modes draw: "feature" (the default) every polygon
        edge but not those between coplanar triangles (a quad's diagonal, the grid of
        a flat subdivided face), "all" every triangle edge.
    overlays : motion paths drawn over every picture (a list from
        :func:`kinegraph.render.overlay.path_overlays`), or None.
    shadows : every light that can cast (directional and spot) casts shadows, as if
        its ``cast_shadows`` were True (see :mod:`kinegraph.render.shadow`); False
        leaves it to each light's ``cast_shadows``. Surface modes only.

    Translucent objects (material opacity < 1) are drawn after the opaque ones,
    farthest first by the centre of their bounds; each blends its nearest surface.
    """

    def __init__(self, size=(640, 480), shading: str = "phong", aa: int = 1,
                 backend: str = "auto", alpha: bool = False, cull: bool = False,
                 line_color=None, edges: str = "feature", overlays=None, shadows: bool = False):
        self.line_color = _check_options(shading, aa, backend, line_color)
        self.edges = _check_edges(edges)
        self.size = _check_size(size, aa)
        self.shading = shading
        self.aa = aa
        self.alpha = bool(alpha)
        self.cull = bool(cull)
        self._auto = backend == "auto"
        self._backend = _open_backend(backend)
        self._cpu = None   # auto's CPU backend for frames GL cannot draw, opened when needed
        self.overlays = overlays  # motion paths drawn on top (kinegraph.render.overlay)
        self.shadows = _check_shadows(shadows)

    @property
    def backend(self) -> str:
        """The backend in use: "cpu" or "gl"."""
        return self._backend.name

    def render(self, frame) -> np.ndarray:
        """One frame → H×W×3 (or ×4) uint8 image."""
        w, h = self.size
        frame = _check_frame(frame)
        impl = self._backend
        if self._auto and not _fits(impl, frame, self.shadows):
            if self._cpu is None:
                self._cpu = _open_backend("cpu")
            impl = self._cpu
        image = impl.draw(frame, w, h, AA_FACTORS[self.aa], self.shading, self.alpha,
                          self.cull, self.line_color, self.edges, self.shadows)
        if self.overlays:
            image = draw_paths(np.array(image), frame, self.overlays, scale=max(1, w // 640))
        return image

    def close(self):
        """Release the GL context (if any) now rather than at garbage collection."""
        close = getattr(self._backend, "close", None)
        if close is not None:
            close()

    def __repr__(self) -> str:
        return (f"Renderer({self.size[0]}×{self.size[1]}, {self.shading}, aa={self.aa}, "
                f"backend={self.backend})")


# render() reuses backends (a GL context takes a while to open; numba kernels
# compile once) — one per backend choice. Their buffers are shared, so calls from
# several threads take turns.
_BACKENDS: dict = {}
_LOCK = threading.Lock()


def render(frame, size=(640, 480), shading: str = "phong", aa: int = 1, backend: str = "auto",
           alpha: bool = False, cull: bool = False, line_color=None,
           edges: str = "feature", shadows: bool = False) -> np.ndarray:
    """Render one frame; see :class:`Renderer` for the parameters."""
    line_color = _check_options(shading, aa, backend, line_color)
    shadows = _check_shadows(shadows)
    _check_edges(edges)
    w, h = _check_size(size, aa)
    _check_frame(frame)
    with _LOCK:
        impl = _BACKENDS.get(backend)
        if impl is None:
            impl = _BACKENDS[backend] = _open_backend(backend)
        if backend == "auto" and not _fits(impl, frame, shadows):
            impl = _BACKENDS.get("cpu")
            if impl is None:
                impl = _BACKENDS["cpu"] = _open_backend("cpu")
        return impl.draw(frame, w, h, AA_FACTORS[aa], shading, bool(alpha), bool(cull),
                         line_color, edges, shadows)
