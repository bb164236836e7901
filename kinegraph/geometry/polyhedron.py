"""Typed polyhedra: objects digitized as vertices and polygons (Puppet Theater).

The user types vertex coordinates and, for each polygon, the indices of its corners
(counter-clockwise seen from outside) and optionally a colour. Triangles keep the
polygons' order: polygon k becomes ``len(face_k) − 2`` consecutive triangles, so
:func:`polygon_of_triangle` recovers which polygon each triangle came from.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from kinegraph import validate
from kinegraph.errors import GeometryError
from kinegraph.geometry.mesh import Mesh
from kinegraph.geometry.triangulate import triangulate_polygon


def _face_list(faces) -> list[list[int]]:
    if isinstance(faces, np.ndarray) and faces.ndim == 2:
        faces = faces.tolist()
    try:
        if isinstance(faces, (str, bytes, dict)):
            raise TypeError
        faces = list(faces)
    except TypeError:
        raise GeometryError(f"polyhedron: faces = {faces!r} is not a list of faces; give "
                            "lists of vertex indices, e.g. [[0, 1, 2], [0, 2, 3]]") from None
    out = []
    for k, face in enumerate(faces):
        try:
            items = list(face)
        except TypeError:
            raise GeometryError(f"face {k} {face!r}: is not a list of vertex indices; a face "
                                "needs 3 or more vertex indices, e.g. [0, 1, 2, 3]") from None
        idx = []
        for item in items:
            if isinstance(item, (bool, np.bool_)) or not isinstance(item, (int, np.integer)):
                if isinstance(item, (float, np.floating)) and float(item).is_integer():
                    idx.append(int(item))
                    continue
                raise GeometryError(f"face {k} {items!r}: {item!r} is not a vertex index; "
                                    "indices are whole numbers counted from 0")
            idx.append(int(item))
        out.append(idx)
    return out


def _check_face(k: int, face: list[int], n_vertices: int) -> None:
    if len(face) < 3:
        raise GeometryError(f"face {k} {face}: has {len(face)} vertices; a face needs at "
                            "least 3 (a triangle) — 3 or 4 is usual")
    for i in face:
        if i < 0 or i >= n_vertices:
            raise GeometryError(f"face {k} {face}: vertex index {i} is out of range; valid "
                                f"indices are 0..{n_vertices - 1}")
    seen = set()
    for i in face:
        if i in seen:
            raise GeometryError(f"face {k} {face}: vertex {i} repeats; a face needs 3 or 4 "
                                "(or more) distinct vertices")
        seen.add(i)


def _newell_normal(points: np.ndarray) -> np.ndarray:
    """Area-weighted normal of a (possibly non-planar) polygon, Newell's method."""
    nxt = np.roll(points, -1, axis=0)
    return np.cross(points, nxt).sum(axis=0) * 0.5


def _split_quad(pts: np.ndarray) -> np.ndarray:
    """Triangles of a quad: along the 0–2 diagonal, unless the quad is non-convex
    with its reflex corner at 1 or 3 — then 0–2 runs outside it and 1–3 is used."""
    normal = _newell_normal(pts)
    turn = [np.dot(np.cross(pts[i] - pts[i - 1], pts[(i + 1) % 4] - pts[i]), normal)
            for i in range(4)]
    if turn[1] < 0 or turn[3] < 0:
        return np.array([[0, 1, 3], [1, 2, 3]])
    return np.array([[0, 1, 2], [0, 2, 3]])


def _split_ngon(k: int, face: list[int], pts: np.ndarray) -> np.ndarray:
    normal = _newell_normal(pts)
    length = np.linalg.norm(normal)
    if length == 0:
        raise GeometryError(f"face {k} {face}: its vertices are collinear or coincide "
                            "(zero area); a face must enclose a region")
    n = normal / length
    # Any basis (e1, e2) with e1 × e2 = n keeps the face counter-clockwise in 2D.
    helper = np.eye(3)[np.argmin(np.abs(n))]
    e1 = np.cross(helper, n)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    flat = np.stack([pts @ e1, pts @ e2], axis=1)
    return triangulate_polygon(flat, f"face {k} {face}")


def _colors(colors, n_faces: int) -> np.ndarray | None:
    if colors is None:
        return None
    return validate.colors(colors, "polyhedron colors", n_faces, GeometryError, item="face")


def polyhedron(vertices, faces: Sequence[Sequence[int]], colors=None,
               name: str = "polyhedron") -> Mesh:
    """A mesh from typed vertices and polygons.

    Parameters
    ----------
    vertices:
        (N, 3) coordinates, scene units.
    faces:
        Polygons as lists of vertex indices, counter-clockwise seen from outside.
        Triangles are kept; quads are split along their 0–2 diagonal (along 1–3 only
        when the quad is non-convex at corner 1 or 3, so both halves lie inside it);
        larger polygons are fanned from their first vertex when convex and
        ear-clipped in their best-fit plane otherwise.
    colors:
        None, one RGB triple (0–1) for all, or one per polygon; each polygon's colour
        is repeated on every triangle it becomes (``face_colors``).

    Triangles come out in polygon order (polygon k → ``len(faces[k]) − 2``
    triangles); see :func:`polygon_of_triangle`.

    Both sides of every polygon are drawn: its back (seen from inside) is lit as if
    turned towards the camera, unless the renderer culls back faces
    (``render(..., cull=True)``). A surface may also be modelled with both windings —
    each polygon given twice, once each way, perhaps in two colours — and then every
    pixel shows the copy whose front faces the camera, culled or not: where a back
    side and a front side lie at the same depth the front is drawn (the back sides get
    a small depth offset, :data:`kinegraph.render.clip.BACK_OFFSET_FACTOR`), the same
    on the CPU and GL backends whatever order the copies come in.
    """
    try:
        v = np.asarray(vertices, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise GeometryError(f"polyhedron: cannot read the vertices as numbers ({exc}); "
                            "give (x, y, z) triples") from None
    if v.ndim != 2 or v.shape[1] != 3:
        raise GeometryError(f"polyhedron: vertices have shape {v.shape}; expected (N, 3) "
                            "(x, y, z) triples")
    face_list = _face_list(faces)
    if not face_list:
        raise GeometryError("polyhedron: no faces given; give at least one polygon")
    for k, face in enumerate(face_list):
        _check_face(k, face, len(v))
    bad_vertex = ~np.isfinite(v).all(axis=1)
    if bad_vertex.any():
        for k, face in enumerate(face_list):
            hit = [i for i in face if bad_vertex[i]]
            if hit:
                raise GeometryError(f"face {k} {face}: vertex {hit[0]} {v[hit[0]].tolist()} "
                                    "has a non-finite coordinate; coordinates must be real "
                                    "numbers")
    color = _colors(colors, len(face_list))

    tris, owner = [], []
    for k, face in enumerate(face_list):
        idx = np.asarray(face)
        if len(face) == 3:
            local = np.array([[0, 1, 2]])
        elif len(face) == 4:
            local = _split_quad(v[idx])
        else:
            local = _split_ngon(k, face, v[idx])
        tris.append(idx[local])
        owner.append(np.full(len(local), k))
    triangles = np.concatenate(tris)
    owner = np.concatenate(owner)
    face_colors = None if color is None else color[owner]
    return Mesh(v, triangles, face_colors=face_colors, name=name)


def polygon_of_triangle(faces: Sequence[Sequence[int]]) -> np.ndarray:
    """(M,) index of the polygon each triangle of ``polyhedron(..., faces)`` came from."""
    sizes = np.array([len(f) - 2 for f in faces], dtype=np.int64)
    return np.repeat(np.arange(len(sizes)), np.maximum(sizes, 0))
