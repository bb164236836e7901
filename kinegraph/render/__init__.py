"""Rendering: a Frame → an image (numpy array).

``render(frame, size=(w, h), shading="phong", aa=1, backend="auto")`` draws one frame;
a :class:`Renderer` draws many with the same settings, keeping compiled kernels,
buffers and uploaded meshes. Two backends give the same picture: a numba z-buffer
rasterizer on the CPU (deterministic bit for bit) and moderngl on EGL.

Importing this package is cheap: numba and moderngl load when a backend opens.
"""

from kinegraph.render.api import BACKENDS, SHADING_MODES, Renderer, render

__all__ = ["render", "Renderer", "SHADING_MODES", "BACKENDS"]
