"""Small mesh builders the conjugate package needs: welding coincident boundary
vertices, dropping degenerate triangles, orienting triangles by known normals; the
boxes and cylinders of the cam parts are delegated to :mod:`kinegraph.geometry`,
and grids of vertex ids are triangulated by
:func:`kinegraph.geometry.surface_grid.grid_triangles`. Lengths in scene units."""

from __future__ import annotations

import numpy as np

from kinegraph.geometry.mesh import Mesh
from kinegraph.geometry.primitives import cuboid
from kinegraph.geometry.primitives import cylinder as closed_cylinder


def weld_subset(points: np.ndarray, candidates: np.ndarray, tol: float) -> np.ndarray:
    """A map old vertex id → new id that merges the ``candidates`` lying within
    ``tol`` of each other (transitively); other vertices keep their own id.

    Only boundary rows are candidates, so this stays fast on big grids."""
    n = len(points)
    mapping = np.arange(n)
    cand = np.unique(np.asarray(candidates, np.int64))
    if len(cand) < 2:
        return mapping
    from scipy.sparse import coo_matrix  # scipy on first use: start-up speed
    from scipy.sparse.csgraph import connected_components  # scipy on first use: start-up speed
    from scipy.spatial import cKDTree  # scipy on first use: start-up speed

    pairs = cKDTree(points[cand]).query_pairs(tol, output_type="ndarray")
    if len(pairs) == 0:
        return mapping
    m = len(cand)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(m, m))
    _, label = connected_components(graph, directed=False)
    # representative = the smallest original id in each component
    rep = np.full(label.max() + 1, n, np.int64)
    np.minimum.at(rep, label, cand)
    mapping[cand] = rep[label]
    return mapping


def compact(points: np.ndarray, triangles: np.ndarray, *extra: np.ndarray):
    """Drop triangles with a repeated vertex and vertices no triangle uses.
    Returns (points, triangles, *extra rows kept alongside the points)."""
    t = triangles
    keep = (t[:, 0] != t[:, 1]) & (t[:, 1] != t[:, 2]) & (t[:, 2] != t[:, 0])
    t = t[keep]
    used = np.zeros(len(points), bool)
    used[t.ravel()] = True
    new_id = np.cumsum(used) - 1
    return (points[used], new_id[t], *(x[used] for x in extra)), keep


def orient_by_normals(points: np.ndarray, triangles: np.ndarray,
                      normals: np.ndarray) -> np.ndarray:
    """Triangles re-wound so that each face normal agrees with the sum of its
    vertices' known outward normals."""
    if len(triangles) == 0:
        return triangles
    a, b, c = (points[triangles[:, k]] for k in range(3))
    face = np.cross(b - a, c - a)
    ref = normals[triangles[:, 0]] + normals[triangles[:, 1]] + normals[triangles[:, 2]]
    flip = np.einsum("ij,ij->i", face, ref) < 0
    out = triangles.copy()
    out[flip] = out[flip][:, ::-1]
    return out


def orient_block(points: np.ndarray, triangles: np.ndarray, normals: np.ndarray,
                 sample: int = 512) -> np.ndarray:
    """A consistently wound block of triangles, reversed when most of a sample of
    its faces points against the known outward normals."""
    if len(triangles) == 0:
        return triangles
    pick = triangles[np.linspace(0, len(triangles) - 1, min(sample, len(triangles))).astype(int)]
    a, b, c = (points[pick[:, k]] for k in range(3))
    face = np.cross(b - a, c - a)
    ref = normals[pick[:, 0]] + normals[pick[:, 1]] + normals[pick[:, 2]]
    votes = np.einsum("ij,ij->i", face, ref)
    return triangles[:, ::-1] if np.sum(np.sign(votes)) < 0 else triangles


def box(size, center=(0.0, 0.0, 0.0), name: str = "box") -> Mesh:
    """An axis-aligned box of the given (sx, sy, sz) size about ``center``, outward-facing."""
    return cuboid(tuple(float(x) for x in size), center=True, name=name).translated(
        tuple(float(x) for x in center))


def cylinder(radius: float, length: float, segments: int = 48, name: str = "cylinder") -> Mesh:
    """A closed cylinder along z from z = 0 to z = length."""
    return closed_cylinder(radius, length, segments, name=name)
