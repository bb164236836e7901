"""Boolean operations on closed meshes (union, difference, intersection).

Computed by manifold3d, which is exact about topology and always returns a
watertight result. Face colours survive: every input triangle gets a global face
id, manifold3d reports for each output triangle the id of the input face it lies
on, and the colour is looked up from that (parts without colours count as white).
"""

from __future__ import annotations

import numpy as np

from kinegraph.errors import GeometryError
from kinegraph.geometry.mesh import Mesh


def _check_inputs(meshes, op: str, minimum: int) -> list[Mesh]:
    meshes = list(meshes)
    if len(meshes) < minimum:
        raise GeometryError(f"{op}: got {len(meshes)} mesh(es); it needs at least {minimum}")
    for k, m in enumerate(meshes):
        if not isinstance(m, Mesh):
            raise GeometryError(f"{op}: argument {k} is a {type(m).__name__}, not a Mesh; "
                                "pass kinegraph.geometry meshes")
        if not m.is_watertight:
            _, counts = m.edges_unique_counts if len(m.triangles) else (None, np.array([]))
            open_edges = int(np.sum(counts == 1)) if len(counts) else 0
            detail = (f"{open_edges} edge(s) border only one triangle" if open_edges
                      else "some edges are not shared by exactly two consistently "
                           "oriented triangles")
            raise GeometryError(f"{op}: mesh {m.name!r} (argument {k}) is not watertight "
                                f"({detail}); booleans need closed, consistently oriented "
                                "meshes — e.g. cylinder(caps=True), revolve(..., caps=True); "
                                "if it looks closed, mesh.welded() merges duplicate vertices")
    return meshes


def _to_manifold(mesh: Mesh, first_face: int, op: str, k: int):
    import manifold3d  # imported on first use: start-up speed

    m = mesh if mesh.volume >= 0 else mesh.flipped()  # inside-out input: turn it out
    data = manifold3d.Mesh64(
        vert_properties=np.array(m.vertices, dtype=np.float64, order="C"),
        tri_verts=np.array(m.triangles, dtype=np.uint64, order="C"),
        face_id=np.arange(first_face, first_face + len(m.triangles), dtype=np.uint64))
    solid = manifold3d.Manifold(data)
    status = solid.status()
    if status != manifold3d.Error.NoError:
        raise GeometryError(f"{op}: mesh {mesh.name!r} (argument {k}) is not a valid closed "
                            f"solid for manifold3d ({status.name}); booleans need watertight "
                            "meshes without self-intersections")
    return solid


def _boolean(meshes: list[Mesh], op: str, kind: str, name: str) -> Mesh:
    import manifold3d  # imported on first use: start-up speed

    offsets = np.cumsum([0] + [m.triangle_count for m in meshes])
    solids = [_to_manifold(m, int(o), op, k) for k, (m, o) in enumerate(zip(meshes, offsets))]
    op_type = {"union": manifold3d.OpType.Add, "difference": manifold3d.OpType.Subtract,
               "intersection": manifold3d.OpType.Intersect}[kind]
    result = manifold3d.Manifold.batch_boolean(solids, op_type)
    out = result.to_mesh64()
    vertices = np.asarray(out.vert_properties, dtype=np.float64)[:, :3]
    triangles = np.asarray(out.tri_verts, dtype=np.int64).reshape(-1, 3)
    face_colors = None
    if any(m.face_colors is not None or m.vertex_colors is not None for m in meshes):
        palette = np.concatenate([
            m.face_colors if m.face_colors is not None
            else (m.vertex_colors[m.triangles].mean(axis=1) if m.vertex_colors is not None
                  else np.ones((m.triangle_count, 3)))
            for m in meshes])
        ids = np.asarray(out.face_id, dtype=np.int64)
        if len(ids) == len(triangles) and (len(ids) == 0 or ids.max() < len(palette)):
            face_colors = palette[ids]
    return Mesh(vertices, triangles, face_colors=face_colors, name=name)


def union(*meshes: Mesh, name: str = "union") -> Mesh:
    """The solid covered by any of the meshes (all watertight)."""
    return _boolean(_check_inputs(meshes, "union", 1), "union", "union", name)


def difference(a: Mesh, *others: Mesh, name: str = "difference") -> Mesh:
    """``a`` with every one of ``others`` cut away (all watertight)."""
    meshes = _check_inputs([a, *others], "difference", 2)
    return _boolean(meshes, "difference", "difference", name)


def intersection(a: Mesh, *others: Mesh, name: str = "intersection") -> Mesh:
    """The solid inside ``a`` and inside every one of ``others`` (all watertight)."""
    meshes = _check_inputs([a, *others], "intersection", 2)
    return _boolean(meshes, "intersection", "intersection", name)
