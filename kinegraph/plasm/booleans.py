"""PLaSM's boolean operators on solids, computed by :mod:`kinegraph.geometry.booleans`
(manifold3d).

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
from kinegraph.plasm.values import world_mesh


def _solids(args, op: str, minimum: int):
    items = list(args) if isinstance(args, (list, tuple)) else None
    if not items or len(items) < minimum:
        raise PlasmError(f"{op}: expected a list of at least {minimum} solids, got {args!r:.60}")
    meshes = []
    for k, x in enumerate(items):
        if isinstance(x, Hpc) and x.dim != 3:
            raise PlasmError(f"{op}: argument {k + 1} {x.name!r} is {x.dim}-dimensional; booleans "
                             "work on solids (3D complexes), e.g. CUBOID([1, 1, 1])")
        meshes.append(world_mesh(x, op, f"argument {k + 1}"))
    return meshes


def _run(op: str, fn, meshes):
    try:
        return fn(*meshes, name=op.lower())
    except GeometryError as exc:
        raise PlasmError(f"{op}: {exc}") from None


@operator
def UNION(args):
    """``UNION([a, b, …])``: the solid inside any of them."""
    return _run("UNION", union, _solids(args, "UNION", 1))


@operator
def DIFFERENCE(args):
    """``DIFFERENCE([a, b, …])``: ``a`` with ``b``, … cut away."""
    return _run("DIFFERENCE", difference, _solids(args, "DIFFERENCE", 2))


@operator
def INTERSECTION(args):
    """``INTERSECTION([a, b, …])``: the solid inside all of them."""
    return _run("INTERSECTION", intersection, _solids(args, "INTERSECTION", 2))


@operator
def XOR(args):
    """``XOR([a, b, …])``: the solid inside an odd number of them, folded pairwise
    as (a − b) ∪ (b − a)."""
    meshes = _solids(args, "XOR", 2)
    out = meshes[0]
    for m in meshes[1:]:
        out = _run("XOR", union, [_run("XOR", difference, [out, m]), _run("XOR", difference, [m, out])])
    return out
