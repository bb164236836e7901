"""Wireframe and hidden-line drawing (Puppet Theater's line tests).

*Wireframe* draws every polygon edge over the background, seen or not.
*Hidden-line* first fills the meshes into the depth buffer only — pushed slightly
back by a depth offset so an edge is not hidden by its own faces — then draws the
edges whose depth passes that buffer, again over the plain background.

Edges come from :attr:`MeshData.edges` (quad diagonals and the edges between
coplanar triangles left out: the "feature" edges, the default) or, with
``edges="all"``, :attr:`MeshData.all_edges` (every triangle edge). This module
turns them into clipped screen segments (numpy) and holds the numba kernel that
draws them; it is imported only by the CPU backend.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# depth offset of filled polygons in the hidden-line mode (factor × slope + units);
# the GL backend sets glPolygonOffset to the same numbers
OFFSET_FACTOR = 1.0
OFFSET_UNITS = 4.0e-6


def contrast_color(top, bottom) -> np.ndarray:
    """Black lines on a light background, white on a dark one."""
    lum = 0.2126 * (top[0] + bottom[0]) / 2 + 0.7152 * (top[1] + bottom[1]) / 2 + \
        0.0722 * (top[2] + bottom[2]) / 2
    return np.zeros(3) if lum > 0.5 else np.ones(3)


def mesh_edges(data, edges: str = "feature") -> np.ndarray:
    """The (E, 2) vertex pairs of a :class:`MeshData` drawn in the line modes:
    ``"feature"`` its polygon edges, ``"all"`` every triangle edge."""
    return data.all_edges if edges == "all" else data.edges


def edge_arrays(prepared, edges: str = "feature"):
    """All drawable edges of a prepared frame (``edges`` as in :func:`mesh_edges`):
    (E, 2) global vertex indices and the object (drawing-order index) of each."""
    pairs, owners = [], []
    for k, (data, _, _) in enumerate(prepared.objects):
        e = mesh_edges(data, edges)
        pairs.append(e + prepared.vertex_offsets[k])
        owners.append(np.full(len(e), k, dtype=np.int64))
    if not pairs:
        return np.zeros((0, 2), dtype=np.int64), np.zeros(0, dtype=np.int64)
    return np.concatenate(pairs), np.concatenate(owners)


def screen_segments(clip: np.ndarray, edges: np.ndarray, width: int, height: int):
    """Clip-space edges cut at the near plane and projected: (x0, y0, z0, x1, y1,
    z1) arrays in window coordinates and the index of the edge each came from."""
    a, b = clip[edges[:, 0]], clip[edges[:, 1]]
    da, db = a[:, 2] + a[:, 3], b[:, 2] + b[:, 3]
    keep = (da > 0) | (db > 0)
    for axis in (0, 1):
        keep &= ~((a[:, axis] > a[:, 3]) & (b[:, axis] > b[:, 3]))
        keep &= ~((a[:, axis] < -a[:, 3]) & (b[:, axis] < -b[:, 3]))
    index = np.flatnonzero(keep)
    a, b, da, db = a[index], b[index], da[index], db[index]
    t = np.where(da <= 0, da / np.where(da - db == 0, 1, da - db), 0.0)[:, None]
    a = a + t * (b - a)
    t = np.where(db <= 0, db / np.where(db - da == 0, 1, db - da), 0.0)[:, None]
    b = b + t * (a - b)

    def project(c):
        iw = 1.0 / c[:, 3]
        return ((c[:, 0] * iw * 0.5 + 0.5) * width, (0.5 - c[:, 1] * iw * 0.5) * height,
                np.clip(c[:, 2] * iw * 0.5 + 0.5, 0.0, 1.0))

    return (*project(a), *project(b), index)


@njit(cache=True, error_model="numpy")
def draw_segments(x0, y0, z0, x1, y1, z1, rgb, alpha, thickness, depth, test_depth, color):
    """Draw segments into ``color`` (H×W×4 premultiplied float32) with one sample
    per pixel column (or row) along the major axis, ``thickness`` pixels wide;
    with ``test_depth`` a pixel is drawn only where the segment's depth is not
    behind ``depth``. Serial, so the image never depends on threads."""
    height, width = depth.shape
    half = (thickness - 1) / 2.0
    for e in range(len(x0)):
        xa, ya, za, xb, yb, zb = x0[e], y0[e], z0[e], x1[e], y1[e], z1[e]
        dx, dy = xb - xa, yb - ya
        a = alpha[e]
        if abs(dx) >= abs(dy):
            if dx == 0.0:
                continue
            if dx < 0.0:
                xa, ya, za, xb, yb, zb = xb, yb, zb, xa, ya, za
            i0 = int(max(0.0, math.ceil(xa - 0.5)))
            i1 = int(min(width - 1.0, math.ceil(xb - 0.5) - 1.0))
            for i in range(i0, i1 + 1):
                t = (i + 0.5 - xa) / (xb - xa)
                yy = ya + t * (yb - ya)
                zz = za + t * (zb - za)
                jb = int(math.floor(yy - half))
                for q in range(thickness):
                    j = jb + q
                    if 0 <= j < height:
                        _plot(color, depth, j, i, zz, test_depth, rgb[e], a)
        else:
            if dy < 0.0:
                xa, ya, za, xb, yb, zb = xb, yb, zb, xa, ya, za
            j0 = int(max(0.0, math.ceil(ya - 0.5)))
            j1 = int(min(height - 1.0, math.ceil(yb - 0.5) - 1.0))
            for j in range(j0, j1 + 1):
                t = (j + 0.5 - ya) / (yb - ya)
                xx = xa + t * (xb - xa)
                zz = za + t * (zb - za)
                ib = int(math.floor(xx - half))
                for q in range(thickness):
                    i = ib + q
                    if 0 <= i < width:
                        _plot(color, depth, j, i, zz, test_depth, rgb[e], a)


@njit(cache=True, inline="always", error_model="numpy")
def _plot(color, depth, j, i, zz, test_depth, rgb, a):
    if test_depth and np.float32(zz) > depth[j, i]:
        return
    keep = 1.0 - a
    color[j, i, 0] = a * rgb[0] + keep * color[j, i, 0]
    color[j, i, 1] = a * rgb[1] + keep * color[j, i, 1]
    color[j, i, 2] = a * rgb[2] + keep * color[j, i, 2]
    color[j, i, 3] = a + keep * color[j, i, 3]
