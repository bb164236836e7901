"""From a polyhedral complex to a kinegraph triangle mesh.

A solid (dim 3) is drawn by its boundary: every cell contributes its faces, faces
shared by two cells are inside the solid and are dropped (after welding, a shared
face has the same vertex ids in both cells), and the rest are oriented outwards and
split into triangles. A surface (dim 2) is drawn by its cells split into triangles;
a planar one is turned to face +z. Curves and points have no triangles.
"""

from __future__ import annotations

import numpy as np

from kinegraph.errors import PlasmError
from kinegraph.geometry.mesh import Mesh
from kinegraph.plasm.cells import BOX, BOX_FACES_3D, BOX_TRIANGLES_2D, SIMPLEX, TET_FACES, affine_frame


def complex_mesh(hpc) -> Mesh:
    """The :class:`~kinegraph.geometry.mesh.Mesh` of a complex, an
    :class:`~kinegraph.plasm.hpc.Hpc` (see module docstring). The complex is only read
    here (its cells, :meth:`~kinegraph.plasm.hpc.Hpc.welded`): hpc.py imports this
    module for ``Hpc.mesh``, so this one does not import it back."""
    if hpc.rn > 3:
        raise PlasmError(f"{hpc.name!r} lies in {hpc.rn} dimensions; only complexes in 1–3 "
                         "dimensions can become meshes (MAP or project it first)")
    welded = hpc.welded()
    v3 = np.zeros((len(welded.vertices), 3))
    v3[:, :welded.rn] = welded.vertices
    if welded.dim == 3:
        triangles = _solid_boundary(v3, welded)
    elif welded.dim == 2:
        triangles = _surface_triangles(v3, welded)
    else:
        triangles = np.zeros((0, 3), dtype=np.int64)
    return Mesh(v3, triangles, name=hpc.name)


# ---------------------------------------------------------------- surfaces
def _surface_triangles(v3: np.ndarray, hpc) -> np.ndarray:
    parts = []
    for g in hpc.groups:
        if g.kind == BOX:
            parts.append(g.cells[:, BOX_TRIANGLES_2D].reshape(-1, 3))
        elif g.kind == SIMPLEX:
            parts.append(g.cells)
        else:
            for cell in g.cells:
                parts.append(_fan(_ordered_polygon(v3, cell, None)))
    tris = np.concatenate(parts) if parts else np.zeros((0, 3), dtype=np.int64)
    if hpc.rn <= 2 and len(tris):  # a planar figure faces the viewer on +z
        a, b, c = v3[tris[:, 0]], v3[tris[:, 1]], v3[tris[:, 2]]
        cross_z = (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]
        tris = np.where((cross_z < 0)[:, None], tris[:, [0, 2, 1]], tris)
    return tris


def _fan(polygon: np.ndarray) -> np.ndarray:
    n = len(polygon)
    if n < 3:
        return np.zeros((0, 3), dtype=np.int64)
    k = np.arange(1, n - 1)
    return np.stack([np.full(n - 2, polygon[0]), polygon[k], polygon[k + 1]], axis=1)


def _ordered_polygon(v3: np.ndarray, cell: np.ndarray, normal) -> np.ndarray:
    """The vertices of a flat convex cell in counter-clockwise order about ``normal``
    (about the cell's own best-fit normal when None); interior points are dropped."""
    points = v3[cell]
    origin, basis = affine_frame(points, 2)
    if normal is not None and np.dot(np.cross(basis[0], basis[1]), normal) < 0:
        basis = basis[::-1]
    local = (points - origin) @ basis.T
    from scipy.spatial import ConvexHull  # imported on first use: start-up speed

    try:
        hull = ConvexHull(local)
    except Exception:  # noqa: BLE001 - a flat (collinear) cell has no area
        return cell[:0]
    return cell[hull.vertices]  # qhull lists 2D hull vertices counter-clockwise


# ---------------------------------------------------------------- solids
def _solid_boundary(v3: np.ndarray, hpc) -> np.ndarray:
    by_size: dict[int, list[np.ndarray]] = {}
    for g in hpc.groups:
        if g.kind == BOX:
            faces = g.cells[:, BOX_FACES_3D]                      # (C, 6, 4)
            by_size.setdefault(4, []).append(_outward(v3, faces, g.cells))
        elif g.kind == SIMPLEX:
            faces = g.cells[:, TET_FACES]                         # (C, 4, 3)
            by_size.setdefault(3, []).append(_outward(v3, faces, g.cells))
        else:
            for cell in g.cells:
                for face in _convex_faces(v3, cell):
                    by_size.setdefault(len(face), []).append(face[None, :])
    triangles = []
    for size, chunks in by_size.items():
        faces = np.concatenate(chunks)
        faces = _unshared(faces)
        k = np.arange(1, size - 1)
        fan = np.stack([np.repeat(faces[:, :1], size - 2, axis=1), faces[:, k], faces[:, k + 1]],
                       axis=2).reshape(-1, 3)
        triangles.append(fan)
    tris = np.concatenate(triangles) if triangles else np.zeros((0, 3), dtype=np.int64)
    # drop slivers left by faces with repeated vertices (degenerate boxes)
    a, b, c = v3[tris[:, 0]], v3[tris[:, 1]], v3[tris[:, 2]]
    area2 = np.linalg.norm(np.cross(b - a, c - a), axis=1)
    scale = max(float(np.ptp(v3, axis=0).max()) if len(v3) else 1.0, 1e-300)
    return tris[area2 > 1e-14 * scale * scale]


def _outward(v3: np.ndarray, faces: np.ndarray, cells: np.ndarray) -> np.ndarray:
    """Faces (C, F, n) of cells (C, k) flipped where they face into their cell."""
    centre = v3[cells].mean(axis=1)                                   # (C, 3)
    pts = v3[faces]                                                   # (C, F, n, 3)
    nxt = np.roll(pts, -1, axis=2)
    normal = np.cross(pts, nxt).sum(axis=2)                           # Newell normal
    outward = np.einsum("cfk,cfk->cf", normal, pts.mean(axis=2) - centre[:, None, :]) >= 0
    flipped = faces[..., ::-1]
    faces = np.where(outward[..., None], faces, flipped)
    return faces.reshape(-1, faces.shape[-1])


def _unshared(faces: np.ndarray) -> np.ndarray:
    """Faces whose vertex set occurs exactly once (shared faces are interior)."""
    if not len(faces):
        return faces
    keys = np.sort(faces, axis=1)
    _, inverse, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    return faces[counts[inverse.reshape(-1)] == 1]


def _convex_faces(v3: np.ndarray, cell: np.ndarray) -> list[np.ndarray]:
    """Outward polygons of one convex 3D cell: qhull's triangles merged by plane."""
    from scipy.spatial import ConvexHull  # imported on first use: start-up speed

    points = v3[cell]
    try:
        hull = ConvexHull(points)
    except Exception as exc:  # noqa: BLE001 - qhull raises its own errors for flat input: one message
        raise PlasmError(f"a 3D cell with vertices {points.tolist()} is flat or degenerate "
                         f"({type(exc).__name__}); a solid cell needs 4 points not in one plane") from None
    scale = max(float(np.ptp(points, axis=0).max()), 1e-300)
    planes: dict = {}
    for simplex, eq in zip(hull.simplices, hull.equations):
        key = tuple(np.round(np.append(eq[:3], eq[3] / scale), 7))
        planes.setdefault(key, (eq[:3], set()))[1].update(int(i) for i in simplex)
    faces = []
    for normal, ids in planes.values():
        # every vertex of the cell on this plane belongs to the face (qhull may skip
        # coplanar ones), so a shared face gets the same vertex set from both sides
        ids = sorted(ids)
        face = _ordered_polygon(v3, cell[ids], normal)
        if len(face) >= 3:
            faces.append(face)
    return faces
