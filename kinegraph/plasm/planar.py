"""Booleans of plane regions: 2D complexes in 2 coordinates, through manifold3d's
CrossSection (exact polygon clipping), and SOLIDIFY, the region a closed outline
bounds.

A complex becomes the union of its cells (each a convex polygon); the result is
triangulated back into a 2D complex of simplices, so it has cells (UKPOL,
SKELETON, PROD and MAP take it, unlike a solid Boolean's boundary mesh).
"""

from __future__ import annotations

import numpy as np

from kinegraph.errors import PlasmError
from kinegraph.plasm.cells import BOX, SIMPLEX, CellGroup
from kinegraph.plasm.fl import operator
from kinegraph.plasm.hpc import Hpc
from kinegraph.plasm.values import as_hpc, describe
from kinegraph.scene.node import Node

__all__ = ["SOLIDIFY"]


def is_planar(value) -> bool:
    """A 2D complex in 2 coordinates (or a STRUCT of such): a plane region."""
    if isinstance(value, Hpc):
        return value.dim == 2 and value.rn == 2
    if isinstance(value, Node):
        leaves = [leaf for _, leaf, _ in value.walk() if leaf.hpc is not None or leaf.mesh is not None]
        return bool(leaves) and all(leaf.hpc is not None and leaf.hpc.dim == 2 and leaf.hpc.rn == 2
                                    for leaf in leaves)
    return False


def _ccw(points: np.ndarray) -> np.ndarray:
    x, y = points[:, 0], points[:, 1]
    area = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    return points[::-1] if area < 0 else points


def _polygons(hpc: Hpc) -> list[np.ndarray]:
    """Every cell of a plane complex as a counter-clockwise polygon."""
    polys = []
    for g in hpc.groups:
        for c in g.cells:
            pts = hpc.vertices[c]
            if g.kind == BOX:
                pts = pts[[0, 1, 3, 2]]  # binary order → around the rectangle
            elif g.kind != SIMPLEX:
                centre = pts.mean(axis=0)
                pts = pts[np.argsort(np.arctan2(pts[:, 1] - centre[1], pts[:, 0] - centre[0]))]
            polys.append(_ccw(np.ascontiguousarray(pts, dtype=np.float64)))
    return polys


def _section(value, op: str, k: int):
    import manifold3d  # imported on first use: start-up speed

    hpc = as_hpc(value, op, f"argument {k + 1}")
    return manifold3d.CrossSection(_polygons(hpc), manifold3d.FillRule.Positive)


def _complex(section, name: str) -> Hpc:
    import manifold3d  # imported on first use: start-up speed

    polys = [np.asarray(p, dtype=np.float64) for p in section.to_polygons()]
    polys = [p for p in polys if len(p) >= 3]
    if not polys:
        return Hpc(np.zeros((0, 2)), (), 2, name)
    triangles = np.asarray(manifold3d.triangulate(polys), dtype=np.int64).reshape(-1, 3)
    return Hpc(np.concatenate(polys), [CellGroup(SIMPLEX, triangles)], 2, name).without_degenerate()


def planar_boolean(op: str, items) -> Hpc:
    """UNION, INTERSECTION, DIFFERENCE or XOR of plane regions."""
    sections = [_section(x, op, k) for k, x in enumerate(items)]
    out = sections[0]
    for s in sections[1:]:
        if op == "UNION":
            out = out + s
        elif op == "INTERSECTION":
            out = out ^ s
        elif op == "DIFFERENCE":
            out = out - s
        else:  # XOR
            out = (out - s) + (s - out)
    return _complex(out, op.lower())


@operator
def SOLIDIFY(pol) -> Hpc:
    """The plane region a closed outline (a 1D complex in the plane) bounds: the
    points with an odd number of edges to their right, as in pyplasm."""
    import manifold3d  # imported on first use: start-up speed

    hpc = as_hpc(pol, "SOLIDIFY")
    if hpc.rn != 2 or hpc.dim != 1:
        raise PlasmError(f"SOLIDIFY: {describe(pol)} is {hpc.dim}-dimensional in {hpc.rn} "
                         "coordinates; give a closed outline in the plane (a 1D complex in 2 "
                         "coordinates, e.g. POLYLINE of a closed loop)")
    lo, hi = hpc.bounds[:, 0]
    far = hi + 100 * max(hi - lo, 1.0)
    shadows = []
    for g in hpc.groups:  # each edge with its projection far to the right
        for a, b in hpc.vertices[g.cells[:, [0, -1]]]:
            quad = np.array([a, b, [far, b[1]], [far, a[1]]], dtype=np.float64)
            if abs(a[1] - b[1]) > 0:
                shadows.append(_ccw(quad))
    if not shadows:
        raise PlasmError(f"SOLIDIFY: {describe(pol)} encloses no region")
    return _complex(manifold3d.CrossSection(shadows, manifold3d.FillRule.EvenOdd), "solidify")
