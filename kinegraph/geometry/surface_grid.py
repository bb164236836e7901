"""Triangulating a rectangular grid of surface points.

Revolutions, sweeps, tori and parametric surfaces are all a grid of points
``P[i, j]`` (i along the first parameter u, j along the second v). This module
turns such a grid into a :class:`Mesh`: neighbouring points form quads, each split
into two triangles; a closed direction wraps around so the seam shares vertices; a
grid line that collapses to one point (a pole, a revolution's axis, a cone's apex)
becomes a single vertex, and the triangles that collapse with it are dropped, so
the pole is closed by a fan without degenerate triangles.

Triangles wind so that their normal is ∂P/∂u × ∂P/∂v.
"""

from __future__ import annotations

import numpy as np

from kinegraph import budgets
from kinegraph.errors import GeometryError
from kinegraph.geometry.mesh import Mesh


def check_triangles(count, what: str) -> int:
    """``count`` triangles that ``what`` (e.g. "sphere: 64 segments × 32 rings") would
    make, checked against the triangles budget (:mod:`kinegraph.budgets`) before any
    array is made; a GeometryError naming the resolution when over."""
    return budgets.check(budgets.TRIANGLES, count, what, GeometryError)


def collapse_tolerance(points: np.ndarray) -> float:
    """Distance below which two grid points count as the same (scene units)."""
    finite = points.reshape(-1, 3)
    size = float(np.ptp(finite, axis=0).max()) if len(finite) else 0.0
    return 1e-9 * max(size, 1e-12)


def rows_coincide(a: np.ndarray, b: np.ndarray, tol: float) -> bool:
    """True when two grid rows (K, 3) are the same points, in the same order."""
    return bool(np.all(np.linalg.norm(a - b, axis=-1) <= tol))


def grid_triangles(index, closed_u: bool = False, closed_v: bool = False,
                   paired: bool = True) -> np.ndarray:
    """Triangles (M, 3) of a grid of vertex ids ``index`` (nu, nv); an id below 0
    marks a missing point, and a quad with a missing corner is left out.

    Quad (i, j) becomes (a, b, c) and (a, c, d) with a = [i, j], b = [i+1, j],
    c = [i+1, j+1], d = [i, j+1], so both triangles have the normal
    ∂P/∂u × ∂P/∂v. ``closed_u``/``closed_v`` add the quads that wrap from the last
    row/column to the first. Quads are taken row by row; ``paired`` keeps each
    quad's two triangles together, otherwise all first triangles come before all
    second ones (the order the envelope mesher's orientation vote was tuned on).
    Triangles a repeated id made degenerate are kept: callers drop them."""
    idx = np.asarray(index)
    # a closed direction repeats its first row/column at the end (slices stay views
    # of contiguous blocks: faster than gathering each quad's corners)
    if closed_v:
        idx = np.concatenate([idx, idx[:, :1]], axis=1)
    if closed_u:
        idx = np.concatenate([idx, idx[:1]], axis=0)
    a, b = idx[:-1, :-1], idx[1:, :-1]
    c, d = idx[1:, 1:], idx[:-1, 1:]
    ok = (a >= 0) & (b >= 0) & (c >= 0) & (d >= 0)
    # (a, b, c) has normal (P_u) × (P_u + P_v) ∝ P_u × P_v; so does (a, c, d).
    first = np.stack([a[ok], b[ok], c[ok]], 1)
    second = np.stack([a[ok], c[ok], d[ok]], 1)
    tris = np.stack([first, second], 1).reshape(-1, 3) if paired else \
        np.concatenate([first, second])
    return tris.astype(np.int64, copy=False)


def grid_index(points: np.ndarray, closed_u: bool, closed_v: bool,
               tol: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Vertex index of every grid point, and the triangles of the grid.

    Returns ``(index (nu, nv), triangles (M, 3))`` where ``index`` maps each grid
    point to a vertex id (collapsed lines share one id) and the triangles use
    those ids. Triangles that a collapse made degenerate are already removed.
    """
    nu, nv = points.shape[:2]
    if tol is None:
        tol = collapse_tolerance(points)
    index = np.arange(nu * nv).reshape(nu, nv)
    # A u-row (fixed i, all j) squeezed to one point: the pole of a sphere.
    for i in range(nu):
        if nv > 1 and np.all(np.linalg.norm(points[i] - points[i, :1], axis=-1) <= tol):
            index[i, :] = index[i, 0]
    for j in range(nv):
        if nu > 1 and np.all(np.linalg.norm(points[:, j] - points[:1, j], axis=-1) <= tol):
            index[:, j] = index[0, j]

    tris = grid_triangles(index, closed_u, closed_v)
    good = (tris[:, 0] != tris[:, 1]) & (tris[:, 1] != tris[:, 2]) & (tris[:, 2] != tris[:, 0])
    return index, tris[good]


def grid_mesh(points, closed_u: bool = False, closed_v: bool = False,
              name: str = "surface", tol: float | None = None) -> Mesh:
    """A Mesh from an (nu, nv, 3) grid of points (see the module docstring).

    ``closed_u``/``closed_v`` say that the grid wraps around in that direction;
    the points must then *not* repeat the first row at the end.
    """
    p = np.asarray(points, dtype=np.float64)
    nu, nv = p.shape[:2]
    check_triangles(2 * (nu - (not closed_u)) * (nv - (not closed_v)), f"{name}: a {nu}×{nv} grid")
    index, tris = grid_index(p, closed_u, closed_v, tol)
    used, inverse = np.unique(tris, return_inverse=True)
    vertices = p.reshape(-1, 3)[used]
    return Mesh(vertices, inverse.reshape(-1, 3), name=name)


def compact(points_flat: np.ndarray, triangles: np.ndarray):
    """Drop unused vertices; returns (vertices, triangles renumbered, kept ids)."""
    used, inverse = np.unique(triangles, return_inverse=True)
    return points_flat[used], inverse.reshape(-1, 3), used
