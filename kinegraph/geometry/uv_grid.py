"""Texture coordinates for grid surfaces (revolutions, parametric surfaces, tori).

A texture needs a seam: where a closed surface wraps round, the last grid line has
the same points as the first but u = 1 instead of u = 0, so it needs vertices of its
own. The builders therefore make texture coordinates only when asked
(``uvs=True``): the mesh is then cut open along its seams (not watertight by vertex
indices, though it closes the same volume), and the default meshes stay shared-seam
and watertight.

At a pole (a grid line collapsed to one point: a sphere's pole, a cone's apex) each
fan triangle gets its own pole vertex, whose coordinate along the collapsed line is
the middle of its triangle's other two corners, so the image is not sheared there.
"""

from __future__ import annotations

import numpy as np

from kinegraph.geometry.mesh import Mesh
from kinegraph.geometry.surface_grid import check_triangles, grid_index, grid_triangles


def parameter_fractions(values: np.ndarray) -> np.ndarray:
    """``values`` mapped linearly onto [0, 1] (first → 0, last → 1)."""
    v = np.asarray(values, dtype=np.float64)
    span = v[-1] - v[0]
    if span == 0:
        return np.zeros_like(v)
    return (v - v[0]) / span


def arc_fractions(points: np.ndarray) -> np.ndarray:
    """Cumulative arc length along a polyline (K, D), scaled to [0, 1]."""
    steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
    total = np.concatenate([[0.0], np.cumsum(steps)])
    return total / total[-1] if total[-1] > 0 else total


def uv_grid_parts(points: np.ndarray, s0: np.ndarray, s1: np.ndarray, swap: bool = False,
                  tol: float | None = None):
    """Vertices, triangles, uvs and the grid's vertex index of an open (nu, nv, 3) grid.

    ``s0`` (nu,) and ``s1`` (nv,) are the texture coordinates along the grid's two
    directions; the uv of point [i, j] is (s0[i], s1[j]), or (s1[j], s0[i]) with
    ``swap``. A closed direction must be given with its seam row repeated at the end.
    Every grid point is a vertex (unused ones are dropped later by the caller through
    the returned triangles); triangles degenerate in space (at poles) are left out.
    Winding: ∂P/∂(grid axis 0) × ∂P/∂(grid axis 1), as :func:`grid_triangles`.
    Returns ``(vertices (N, 3), triangles (M, 3), uvs (N, 2), index (nu, nv))`` with
    ``index`` the vertex id of each grid point.
    """
    p = np.asarray(points, dtype=np.float64)
    nu, nv = p.shape[:2]
    classes, _ = grid_index(p, closed_u=False, closed_v=False, tol=tol)
    raw = np.arange(nu * nv).reshape(nu, nv)
    tris = grid_triangles(raw)
    cls = classes.reshape(-1)[tris]
    good = (cls[:, 0] != cls[:, 1]) & (cls[:, 1] != cls[:, 2]) & (cls[:, 2] != cls[:, 0])
    tris = tris[good]
    st = np.stack(np.meshgrid(s0, s1, indexing="ij"), axis=-1).reshape(-1, 2).copy()
    # a point whose whole row (fixed i) or column (fixed j) collapsed is a pole: its
    # coordinate along that line becomes the mean of its triangle's other corners
    flat = classes.reshape(-1)
    counts = np.bincount(flat, minlength=nu * nv)[flat]
    row_pole = np.zeros((nu, nv), bool)
    col_pole = np.zeros((nu, nv), bool)
    for i in range(nu):
        row_pole[i] = nv > 1 and len(set(classes[i].tolist())) == 1
    for j in range(nv):
        col_pole[:, j] = nu > 1 and len(set(classes[:, j].tolist())) == 1
    for along, pole in ((1, row_pole.reshape(-1)), (0, col_pole.reshape(-1))):
        for k in range(3):
            corner = tris[:, k]
            hit = pole[corner] & (counts[corner] > 1)
            others = tris[hit][:, [m for m in range(3) if m != k]]
            st[corner[hit], along] = st[others, along].mean(axis=1)
    uvs = st[:, ::-1] if swap else st
    return p.reshape(-1, 3), tris, uvs, raw


def uv_grid_mesh(points, s0, s1, swap: bool = False, name: str = "surface",
                 tol: float | None = None, flip: bool = False) -> Mesh:
    """A Mesh with texture coordinates from an open grid (see :func:`uv_grid_parts`);
    ``flip`` reverses the winding."""
    p = np.asarray(points, dtype=np.float64)
    nu, nv = p.shape[:2]
    check_triangles(2 * (nu - 1) * (nv - 1), f"{name}: a {nu}×{nv} grid")
    vertices, tris, uvs, _ = uv_grid_parts(p, s0, s1, swap=swap, tol=tol)
    if flip:
        tris = tris[:, ::-1]
    used, inverse = np.unique(tris, return_inverse=True)
    return Mesh(vertices[used], inverse.reshape(-1, 3), name=name, uvs=uvs[used])


def close_grid(points: np.ndarray, closed_u: bool, closed_v: bool) -> np.ndarray:
    """The grid with its first row/column repeated at the end in each closed
    direction (the seam's second copy, at texture coordinate 1)."""
    p = points
    if closed_u:
        p = np.concatenate([p, p[:1]], axis=0)
    if closed_v:
        p = np.concatenate([p, p[:, :1]], axis=1)
    return p
