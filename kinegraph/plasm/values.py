"""The three kinds of geometric value PLaSM operators accept, and conversions.

* :class:`~kinegraph.plasm.hpc.Hpc` — a polyhedral complex (QUOTE, CUBOID, MAP, …);
* :class:`~kinegraph.geometry.mesh.Mesh` — a boundary mesh (boolean results, meshes
  built by :mod:`kinegraph.geometry`);
* :class:`~kinegraph.scene.node.Node` — a structure (STRUCT, XSTRUCT, alignments).

A Node made by STRUCT remembers the complex each of its leaves came from
(``node.hpc``), so operators that need cells (PROD, JOIN, MAP) can take structures
too: the leaves are placed by their world matrices and put into one complex.
"""

from __future__ import annotations

import numpy as np

from kinegraph.errors import PlasmError
from kinegraph.geometry.mesh import Mesh, merge
from kinegraph.plasm.hpc import Hpc
from kinegraph.scene.node import Node


def describe(value) -> str:
    name = getattr(value, "name", None)
    kind = type(value).__name__
    return f"{kind} {name!r}" if isinstance(name, str) else f"{kind} {value!r}"[:80]


def _placed_leaves(node):
    """(world matrix, leaf Node) for every instance under ``node``."""
    for _, leaf, world in node.walk():
        yield world, leaf


def as_hpc(value, op: str, what: str = "argument") -> Hpc:
    """``value`` as one polyhedral complex, or a PlasmError naming ``op``."""
    if isinstance(value, Hpc):
        return value
    if isinstance(value, Node):
        parts = []
        for world, leaf in _placed_leaves(value):
            hpc = leaf.hpc
            if hpc is not None:
                parts.append(hpc.transformed(world, 3) if not np.allclose(world, np.eye(4)) else hpc)
            elif leaf.mesh is not None:
                raise PlasmError(f"{op}: the {what} {describe(value)} holds the mesh {leaf.mesh.name!r}, "
                                 "which has no cells; give polyhedral complexes (QUOTE, CUBOID, MAP …)")
        if not parts:
            raise PlasmError(f"{op}: the {what} {describe(value)} holds no geometry")
        return Hpc.concatenate(parts, name=value.name)
    if isinstance(value, Mesh):
        raise PlasmError(f"{op}: the {what} is the mesh {value.name!r} (a boundary, e.g. from a "
                         "boolean); it has no cells — give a polyhedral complex")
    raise PlasmError(f"{op}: the {what} is {value!r:.60}, a {type(value).__name__}; expected a "
                     "polyhedral complex (QUOTE, CUBOID, MAP …) or a STRUCT of them")


def points_of(value, op: str, what: str = "argument") -> np.ndarray:
    """(V, n) vertex positions of any geometric value (structures in world coordinates)."""
    if isinstance(value, Hpc):
        return value.used_vertices()
    if isinstance(value, Mesh):
        return np.asarray(value.vertices)
    if isinstance(value, Node):
        chunks = []
        for world, leaf in _placed_leaves(value):
            if leaf.mesh is not None and leaf.mesh.vertex_count:
                chunks.append(np.asarray(leaf.mesh.vertices) @ world[:3, :3].T + world[:3, 3])
        if not chunks:
            raise PlasmError(f"{op}: the {what} {describe(value)} holds no geometry")
        return np.concatenate(chunks)
    raise PlasmError(f"{op}: the {what} is {value!r:.60}, a {type(value).__name__}; expected a "
                     "geometric value (a polyhedral complex, a Mesh or a STRUCT)")


def bounds3(value, op: str) -> np.ndarray:
    """(2, 3) bounding box (missing coordinates are 0)."""
    if isinstance(value, Hpc):
        b = np.zeros((2, 3))
        b[:, :min(3, value.rn)] = value.bounds[:, :3]
        return b
    pts = points_of(value, op)
    if not len(pts):
        return np.zeros((2, 3))
    b = np.zeros((2, 3))
    b[0, :pts.shape[1]], b[1, :pts.shape[1]] = pts.min(axis=0), pts.max(axis=0)
    return b


def world_mesh(value, op: str, what: str = "argument"):
    """One Mesh of a geometric value in world coordinates (structures merged)."""
    if isinstance(value, Hpc):
        return value.mesh
    if isinstance(value, Mesh):
        return value
    if isinstance(value, Node):
        parts = [leaf.mesh.transformed(world) for world, leaf in _placed_leaves(value)
                 if leaf.mesh is not None and leaf.mesh.triangle_count]
        if not parts:
            raise PlasmError(f"{op}: the {what} {describe(value)} has no surface to work on")
        return parts[0] if len(parts) == 1 else merge(parts, name=value.name)
    raise PlasmError(f"{op}: the {what} is {value!r:.60}, a {type(value).__name__}; expected a "
                     "solid (a 3D polyhedral complex, a Mesh or a STRUCT)")
