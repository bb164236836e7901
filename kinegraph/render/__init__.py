"""Rendering: a Frame → an image (numpy array).

``render(frame, size=(w, h), shading="phong", aa=1, backend="auto")`` draws one frame;
a :class:`Renderer` draws many with the same settings, keeping compiled kernels,
buffers and uploaded meshes. Two backends give the same picture: a numba z-buffer
rasterizer on the CPU (deterministic bit for bit) and moderngl on EGL.

Importing this package is cheap: numba and moderngl load when a backend opens.

A script's wishes for its film (size, shading, fades, …) are a :class:`RenderSettings`
(:mod:`kinegraph.render.settings`), kept by the Animation as ``render_settings``.
"""

from kinegraph.render.api import BACKENDS, EDGE_MODES, SHADING_MODES, Renderer, render
from kinegraph.render.settings import RenderSettings

__all__ = ["render", "Renderer", "RenderSettings", "SHADING_MODES", "BACKENDS", "EDGE_MODES"]
