"""Operators on the cells of polyhedral complexes: skeletons, bounding boxes,
projections, splitting, boundaries and the dimensions of a complex.

* ``SKELETON(k)(pol)`` — the k-faces of every cell (``SKEL_1`` the edges). As in
  pyplasm, a face two cells share is listed once for each of them;
* ``BOX(axes)(pol)`` — the bounding box along the given axes, as a box complex;
* ``PROJECT(m)(pol)`` — drop the last m coordinates;
* ``UKPOLF(pol)`` — cells as the planes of their facets ``[h0, h1, …, hn]``, where
  ``h0 + h·x ≤ 0`` inside and h is the unit outward normal (pyplasm's layout).

A complex's ``DIM`` is its intrinsic dimension, ``RN`` the number of its coordinates.
Boolean results (boundary meshes) count as solids: DIM and RN 3.
"""

from __future__ import annotations

import itertools

import numpy as np

from kinegraph.errors import PlasmError
from kinegraph.geometry.mesh import Mesh
from kinegraph.plasm.cells import BOX as BOX_KIND
from kinegraph.plasm.cells import CONVEX, SIMPLEX, CellGroup, affine_frame
from kinegraph.plasm.fl import Fun, operator
from kinegraph.plasm.hpc import Hpc
from kinegraph.plasm.primitives import MKPOL, UKPOL
from kinegraph.plasm.structure import Transform
from kinegraph.plasm.values import as_hpc, bounds3, describe
from kinegraph.scene.node import Node

__all__ = [
    "BOUNDARY", "BOX", "DIM", "EXTRACT_WIRES", "FLAT", "OPTIMIZE", "PROJECT", "RN", "SKELETON",
    "SKEL_0", "SKEL_1", "SKEL_2", "SKEL_3", "SKEL_4", "SKEL_5", "SKEL_6", "SKEL_7", "SKEL_8",
    "SKEL_9", "SPLITCELLS", "SPLITPOLS", "UK", "UKPOLF",
]


@operator
def RN(pol) -> int:
    """The number of coordinates of a geometric value."""
    if isinstance(pol, Mesh):
        return 3
    if isinstance(pol, Node):
        return max((RN(leaf.hpc if leaf.hpc is not None else leaf.mesh) for _, leaf, _ in pol.walk()
                    if leaf.hpc is not None or leaf.mesh is not None), default=3)
    return as_hpc(pol, "RN").rn


@operator
def DIM(pol) -> int:
    """The intrinsic dimension of a geometric value (3 for a solid)."""
    if isinstance(pol, Mesh):
        return 3
    if isinstance(pol, Node):
        return max((DIM(leaf.hpc if leaf.hpc is not None else leaf.mesh) for _, leaf, _ in pol.walk()
                    if leaf.hpc is not None or leaf.mesh is not None), default=0)
    return as_hpc(pol, "DIM").dim


OPTIMIZE = Fun(lambda pol: pol, "OPTIMIZE")
"""Identity, as in pyplasm (kinegraph complexes need no optimisation pass)."""


# ------------------------------------------------------------------ faces
def _box_faces(cell: np.ndarray, d: int, k: int) -> list[np.ndarray]:
    """k-faces of a d-box whose 2^d vertices are in binary order."""
    faces = []
    for free in itertools.combinations(range(d), k):
        fixed = [b for b in range(d) if b not in free]
        for values in itertools.product((0, 1), repeat=len(fixed)):
            base = sum(v << b for b, v in zip(fixed, values))
            ids = [base + sum(((m >> j) & 1) << b for j, b in enumerate(free)) for m in range(1 << k)]
            faces.append(cell[ids])
    return faces


def _convex_faces(vertices: np.ndarray, cell: np.ndarray, d: int, k: int) -> list[np.ndarray]:
    """k-faces of a convex d-cell, by descending through facets found with qhull."""
    if k == d:
        return [cell]
    points = vertices[cell]
    origin, basis = affine_frame(points, d)
    local = (points - origin) @ basis.T
    if d == 1:
        ends = cell[[int(np.argmin(local[:, 0])), int(np.argmax(local[:, 0]))]]
        return [ends] if k == 1 else [ends[:1], ends[1:]]
    from scipy.spatial import ConvexHull  # imported on first use: start-up speed

    hull = ConvexHull(local)
    scale = max(float(np.ptp(local, axis=0).max()), 1e-300)
    facets, seen = [], set()
    for eq in hull.equations:
        on = np.flatnonzero(np.abs(local @ eq[:-1] + eq[-1]) <= 1e-9 * scale)
        key = tuple(on)
        if key not in seen:
            seen.add(key)
            facets.append(cell[on])
    out, keys = [], set()
    for f in facets:
        for face in _convex_faces(vertices, f, d - 1, k):
            key = tuple(sorted(face.tolist()))
            if key not in keys:
                keys.add(key)
                out.append(face)
    return out


def _cell_faces(hpc: Hpc, group: CellGroup, cell: np.ndarray, k: int) -> list[np.ndarray]:
    d = hpc.dim
    if k == 0:
        if group.kind == CONVEX and d > 1:
            return [np.array([i]) for i in sorted({int(f[0]) for f in _convex_faces(hpc.vertices, cell, d, 0)})]
        return [np.array([i]) for i in cell]
    if group.kind == BOX_KIND:
        return _box_faces(cell, d, k)
    if group.kind == SIMPLEX:
        return [cell[list(c)] for c in itertools.combinations(range(d + 1), k + 1)]
    return _convex_faces(hpc.vertices, cell, d, k)


@operator
def SKELETON(k):
    """``SKELETON(k)(pol)``: the k-dimensional faces of every cell of pol."""
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 0:
        raise PlasmError(f"SKELETON: the order {k!r} must be a whole number ≥ 0")
    k = int(k)

    def skeleton(pol):
        hpc = as_hpc(pol, f"SKEL_{k}")
        if k >= hpc.dim:
            return hpc
        faces: dict[int, list] = {}
        for g in hpc.groups:
            for cell in g.cells:
                for face in _cell_faces(hpc, g, cell, k):
                    faces.setdefault(len(face), []).append(face)
        groups = []
        for size, rows in faces.items():
            kind = BOX_KIND if (size == 1 << k and k <= 1) or (size == 1 << k and all(
                g.kind == BOX_KIND for g in hpc.groups)) else SIMPLEX if size == k + 1 else CONVEX
            groups.append(CellGroup(kind, np.stack(rows)))
        return Hpc(hpc.vertices, groups, k, f"skel{k}({hpc.name})").compacted()

    return Fun(skeleton, f"SKEL_{k}")


SKEL_0, SKEL_1, SKEL_2, SKEL_3, SKEL_4, SKEL_5, SKEL_6, SKEL_7, SKEL_8, SKEL_9 = (
    SKELETON(k) for k in range(10))


@operator
def BOX(axes):
    """``BOX(axes)(pol)``: the bounding box of pol along the axes (1-based), as a box."""
    single = isinstance(axes, (int, np.integer))
    ax = [int(axes)] if single else [int(a) for a in axes]

    def box(pol):
        b = bounds3(pol, "BOX")
        lo, size = b[0, [a - 1 for a in ax]], (b[1] - b[0])[[a - 1 for a in ax]]
        corners = [[lo[j] + bit * size[j] for j, bit in enumerate(bits)]
                   for bits in itertools.product((0, 1), repeat=len(ax))]
        if np.all(size > 0):
            return Hpc(np.array(corners), [CellGroup(BOX_KIND, np.arange(len(corners))[None, :])],
                       len(ax), "box")
        return MKPOL([corners, [list(range(1, len(corners) + 1))], [[1]]])

    return Fun(box, f"BOX({ax})")


@operator
def PROJECT(m):
    """``PROJECT(m)(pol)``: pol with its last m coordinates dropped."""
    def project(pol):
        hpc = as_hpc(pol, "PROJECT")
        if not 0 < m < hpc.rn:
            raise PlasmError(f"PROJECT({m}): {describe(pol)} has {hpc.rn} coordinates; drop 1 … {hpc.rn - 1}")
        verts, cells, _ = UKPOL(hpc)
        return MKPOL([[v[:-m] for v in verts], cells, [[1]]])
    return Fun(project, f"PROJECT({m})")


@operator
def SPLITCELLS(pol) -> list:
    """Each cell of pol as a complex of its own."""
    hpc = as_hpc(pol, "SPLITCELLS")
    return [Hpc(hpc.vertices, [CellGroup(g.kind, c[None, :])], hpc.dim, hpc.name).compacted()
            for g in hpc.groups for c in g.cells]


SPLITPOLS = Fun(SPLITCELLS.fn, "SPLITPOLS")


@operator
def EXTRACT_WIRES(pol) -> list:
    """The edges of pol, each as a complex."""
    return SPLITCELLS(SKEL_1(pol))


@operator
def UK(pol) -> list:
    """The first vertex of pol's UKPOL."""
    return UKPOL(pol)[0][0]


@operator
def UKPOLF(pol) -> list:
    """``[planes, cells, pols]``: the facet planes of every full-dimensional cell."""
    hpc = as_hpc(pol, "UKPOLF")
    if hpc.dim != hpc.rn or hpc.dim < 2:
        raise PlasmError(f"UKPOLF: {describe(pol)} is {hpc.dim}-dimensional in {hpc.rn} coordinates; "
                         "facet planes need a full-dimensional complex of dimension ≥ 2")
    from scipy.spatial import ConvexHull  # imported on first use: start-up speed

    planes, cells, index = [], [], {}
    for g in hpc.groups:
        for c in g.cells:
            hull = ConvexHull(hpc.vertices[c])
            ids = []
            for eq in np.unique(np.round(hull.equations, 12), axis=0):
                key = tuple(eq)
                if key not in index:
                    index[key] = len(planes)
                    planes.append([float(eq[-1])] + [float(x) for x in eq[:-1]])
                ids.append(index[key] + 1)
            cells.append(ids)
    return [planes, cells, [[1]]]


@operator
def BOUNDARY(pol, dim=None) -> list:
    """``BOUNDARY(pol, d)``: ``[vertices, faces]`` of the d-faces (d = DIM − 1 by
    default) that bound the full-dimensional cells of pol, faces as sorted 0-based
    vertex lists."""
    hpc = as_hpc(pol, "BOUNDARY").welded()
    d = hpc.dim - 1 if dim is None else int(dim)
    if hpc.dim != hpc.rn or d + 1 != hpc.dim:
        return [[], []]
    counts: dict = {}
    for g in hpc.groups:
        for c in g.cells:
            for face in _cell_faces(hpc, g, c, d):
                key = tuple(sorted(int(i) for i in face))
                counts[key] = counts.get(key, 0) + 1
    faces = [list(k) for k, n in counts.items() if n != 2]
    used = sorted({i for f in faces for i in f})
    remap = {v: k for k, v in enumerate(used)}
    return [hpc.vertices[used].tolist(), [[remap[i] for i in f] for f in faces]]


@operator
def FLAT(pol) -> list:
    """The leaves of a structure, each a geometric value placed in world coordinates."""
    if isinstance(pol, Node):
        out = []
        for _, leaf, world in pol.walk():
            value = leaf.hpc if leaf.hpc is not None else leaf.mesh
            if value is not None:
                out.append(Transform(world, 3, "world")(value) if not np.allclose(world, np.eye(4)) else value)
        return out
    return [pol]
