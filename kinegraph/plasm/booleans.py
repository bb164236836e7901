"""PLaSM's boolean operators on solids, computed by :mod:`kinegraph.geometry.booleans`
(manifold3d), and on plane regions (2D complexes in 2 coordinates, computed by
:mod:`kinegraph.plasm.planar`: the result is a 2D complex of triangles).

The arguments are 3D complexes, meshes or structures (merged in world coordinates);
the result is a watertight :class:`~kinegraph.geometry.mesh.Mesh` — a boundary, which
STRUCT, the transforms, SIZE and the alignments take like any other value (PROD and
MAP need cells and refuse it).
"""

from __future__ import annotations

from kinegraph.errors import GeometryError, PlasmError
from kinegraph.geometry.booleans import difference, intersection, union
from kinegraph.plasm.fl import operator
from kinegraph.plasm.hpc import Hpc
from kinegraph.plasm.planar import is_planar, planar_boolean
from kinegraph.plasm.values import world_mesh


def _items(args, op: str, minimum: int) -> list:
    items = list(args) if isinstance(args, (list, tuple)) else None
    if not items or len(items) < minimum:
        raise PlasmError(f"{op}: expected a list of at least {minimum} solids, got {args!r:.60}")
    return items


def _solids(args, op: str, minimum: int):
    items = _items(args, op, minimum)
    meshes = []
    for k, x in enumerate(items):
        if isinstance(x, Hpc) and x.dim != 3:
            raise PlasmError(f"{op}: argument {k + 1} {x.name!r} is {x.dim}-dimensional in {x.rn} "
                             "coordinates; booleans work on solids (3D complexes, e.g. CUBOID([1, 1, "
                             "1])) or on plane regions (2D complexes in 2 coordinates), not a mix")
        meshes.append(world_mesh(x, op, f"argument {k + 1}"))
    return meshes


def _planar(args) -> bool:
    return isinstance(args, (list, tuple)) and bool(args) and all(is_planar(x) for x in args)


def _run(op: str, fn, meshes):
    try:
        return fn(*meshes, name=op.lower())
    except GeometryError as exc:
        raise PlasmError(f"{op}: {exc}") from None


@operator
def UNION(args):
    """``UNION([a, b, …])``: the solid inside any of them."""
    if _planar(args):
        return planar_boolean("UNION", _items(args, "UNION", 1))
    return _run("UNION", union, _solids(args, "UNION", 1))


@operator
def DIFFERENCE(args):
    """``DIFFERENCE([a, b, …])``: ``a`` with ``b``, … cut away."""
    if _planar(args):
        return planar_boolean("DIFFERENCE", _items(args, "DIFFERENCE", 2))
    return _run("DIFFERENCE", difference, _solids(args, "DIFFERENCE", 2))


@operator
def INTERSECTION(args):
    """``INTERSECTION([a, b, …])``: the solid inside all of them."""
    if _planar(args):
        return planar_boolean("INTERSECTION", _items(args, "INTERSECTION", 2))
    return _run("INTERSECTION", intersection, _solids(args, "INTERSECTION", 2))


@operator
def XOR(args):
    """``XOR([a, b, …])``: the solid inside an odd number of them, folded pairwise
    as (a − b) ∪ (b − a)."""
    if _planar(args):
        return planar_boolean("XOR", _items(args, "XOR", 2))
    meshes = _solids(args, "XOR", 2)
    out = meshes[0]
    for m in meshes[1:]:
        out = _run("XOR", union, [_run("XOR", difference, [out, m]), _run("XOR", difference, [m, out])])
    return out
