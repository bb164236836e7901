"""PLaSM's elementary polyhedra and the operators that build complexes from cells:
CUBOID, SIMPLEX, QUOTE (Q), INTERVALS, PROD (``*``), MKPOL, UKPOL, JOIN, EMBED.

Lengths are in scene units. Vertex indices in MKPOL/UKPOL count from 1, as in PLaSM.
"""

from __future__ import annotations

from functools import reduce

import numpy as np

from kinegraph.errors import PlasmError
from kinegraph.plasm.cells import BOX, CONVEX, CellGroup, affine_frame
from kinegraph.plasm.cells import SIMPLEX as SIMPLEX_KIND
from kinegraph.plasm.fl import Fun, operator
from kinegraph.plasm.hpc import Hpc
from kinegraph.plasm.values import as_hpc, describe, points_of


def _numbers(value, op: str, what: str) -> np.ndarray:
    if isinstance(value, (int, float, np.number)) and not isinstance(value, bool):
        value = [value]
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise PlasmError(f"{op}: the {what} {value!r} is not a list of numbers") from None
    if a.ndim != 1 or not len(a):
        raise PlasmError(f"{op}: the {what} {value!r} must be a non-empty list of numbers")
    if not np.all(np.isfinite(a)):
        raise PlasmError(f"{op}: the {what} {value!r} has a value that is not a finite number")
    return a


@operator
def CUBOID(sides) -> Hpc:
    """The box [0, a] × [0, b] × … of dimension len(sides) (one cell)."""
    a = _numbers(sides, "CUBOID", "sides")
    bad = np.flatnonzero(a <= 0)
    if bad.size:
        k = int(bad[0])
        raise PlasmError(f"CUBOID: side {k + 1} is {a[k]:g}; every side must be a positive length "
                         f"(got {a.tolist()})")
    if len(a) > 3:
        raise PlasmError(f"CUBOID: {len(a)} sides given; kinegraph works in at most 3 dimensions")
    return reduce(lambda x, y: x * y, [QUOTE([s]) for s in a]).renamed("cuboid")


@operator
def SIMPLEX(d: int) -> Hpc:
    """The standard d-simplex: the origin and the d unit points (one cell).
    ``SIMPLEX(0)`` is the origin as a point with one coordinate (transforms embed it
    further, as in ``T(3)(h)(SIMPLEX(0))``)."""
    if isinstance(d, bool) or not isinstance(d, (int, np.integer)) or not 0 <= d <= 3:
        raise PlasmError(f"SIMPLEX: dimension {d!r} is not valid; give 0, 1, 2 or 3")
    if d == 0:
        return Hpc(np.zeros((1, 1)), [CellGroup(SIMPLEX_KIND, np.zeros((1, 1), dtype=np.int64))], 0,
                   "simplex")
    vertices = np.vstack([np.zeros(d), np.eye(d)])
    return Hpc(vertices, [CellGroup(SIMPLEX_KIND, np.arange(d + 1)[None, :])], int(d), "simplex")


@operator
def QUOTE(lengths) -> Hpc:
    """A 1D complex of consecutive segments; negative numbers are gaps.

    ``QUOTE([1, -1, 1])`` is [0, 1] ∪ [2, 3]: two cells, three units long in all.
    """
    a = _numbers(lengths, "QUOTE", "lengths")
    zero = np.flatnonzero(a == 0)
    if zero.size:
        raise PlasmError(f"QUOTE: length {int(zero[0]) + 1} is 0 in {a.tolist()}; use positive "
                         "numbers for segments and negative numbers for gaps")
    if not np.any(a > 0):
        raise PlasmError(f"QUOTE: {a.tolist()} has only gaps (negative numbers); give at least one "
                         "positive length")
    ends = np.concatenate([[0.0], np.cumsum(np.abs(a))])
    cells = np.stack([np.arange(len(a)), np.arange(1, len(a) + 1)], axis=1)[a > 0]
    return Hpc(ends[:, None], [CellGroup(BOX, cells)], 1, "quote").compacted()


@operator
def Q(x) -> Hpc:
    """The paper's ``Q = QUOTE ~ IF:<IsSeq, ID, LIST>``: a number or a list of lengths."""
    return QUOTE(x)


@operator
def INTERVALS(length) -> Fun:
    """``INTERVALS(a)(n)``: the segment [0, a] cut into n equal cells."""
    a = float(_numbers(length, "INTERVALS", "length")[0])
    if a <= 0:
        raise PlasmError(f"INTERVALS: length {a:g} must be positive")

    def cut(n):
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise PlasmError(f"INTERVALS({a:g}): the number of cells {n!r} must be a whole number ≥ 1")
        return QUOTE([a / int(n)] * int(n)).renamed("intervals")

    return Fun(cut, f"INTERVALS({a:g})")


@operator
def PROD(args) -> Hpc:
    """The Cartesian product of complexes: ``PROD([a, b, c]) = a * b * c``."""
    if isinstance(args, Hpc):
        raise PlasmError("PROD: give a list of complexes, e.g. PROD([QUOTE([1]), QUOTE([2])])")
    items = list(args) if isinstance(args, (list, tuple)) else None
    if not items or len(items) < 2:
        raise PlasmError(f"PROD: expected a list of at least two complexes, got {args!r:.60}")
    parts = [as_hpc(x, "PROD", f"factor {k + 1}") for k, x in enumerate(items)]
    return reduce(lambda x, y: x * y, parts)


def _rank(points: np.ndarray) -> int:
    if len(points) < 2:
        return 0
    centred = points - points[0]
    scale = max(float(np.abs(centred).max()), 1e-300)
    return int(np.linalg.matrix_rank(centred / scale, tol=1e-9))


@operator
def MKPOL(triple) -> Hpc:
    """Make a complex from ``[vertices, cells, pols]``.

    ``vertices`` are points (lists of numbers), ``cells`` lists of 1-based vertex
    indices (each cell is the convex hull of its vertices), ``pols`` groups cells
    into polyhedra and is accepted but not needed here (all cells form one complex).
    """
    if not isinstance(triple, (list, tuple)) or len(triple) not in (2, 3):
        raise PlasmError(f"MKPOL: expected [vertices, cells, pols], got {triple!r:.80}")
    verts, cells = triple[0], triple[1]
    try:
        v = np.asarray(verts, dtype=np.float64)
    except (TypeError, ValueError):
        raise PlasmError("MKPOL: the vertices must be points of the same dimension "
                         "(lists of numbers of equal length)") from None
    if v.ndim != 2 or not len(v):
        raise PlasmError(f"MKPOL: the vertices have shape {v.shape}; expected a non-empty list of points")
    if not isinstance(cells, (list, tuple)) or not cells:
        raise PlasmError("MKPOL: the cell list is empty; give cells as lists of 1-based vertex indices")
    groups: dict[int, list] = {}
    dims = set()
    for k, cell in enumerate(cells):
        try:
            ids = np.asarray(cell, dtype=np.int64).reshape(-1)
        except (TypeError, ValueError):
            raise PlasmError(f"MKPOL: cell {k + 1} {cell!r} is not a list of vertex numbers") from None
        if not len(ids) or ids.min() < 1 or ids.max() > len(v):
            raise PlasmError(f"MKPOL: cell {k + 1} {list(cell)!r} refers to a vertex outside 1..{len(v)}")
        ids = np.unique(ids - 1)
        d = _rank(v[ids])
        dims.add(d)
        groups.setdefault(len(ids), []).append(ids)
    if len(dims) != 1:
        raise PlasmError(f"MKPOL: the cells have different dimensions {sorted(dims)}; all cells of "
                         "one complex must have the same dimension")
    dim = dims.pop()
    out = []
    for size, rows in groups.items():
        kind = BOX if (dim == 1 and size == 2) else SIMPLEX_KIND if size == dim + 1 else CONVEX
        out.append(CellGroup(kind, np.stack(rows)))
    return Hpc(v, out, dim, "mkpol").compacted()


@operator
def UKPOL(value) -> list:
    """Unmake a complex: ``[vertices, cells, pols]`` with 1-based indices (MKPOL's input).

    Box cells are listed with their vertices in binary order; ``pols`` puts every
    cell in a polyhedron of its own.
    """
    hpc = as_hpc(value, "UKPOL")
    cells = [[i + 1 for i in c] for c in hpc.cells]
    return [hpc.vertices.tolist(), cells, [[k + 1] for k in range(len(cells))]]


@operator
def JOIN(args) -> Hpc:
    """Convex hull of all the vertices of the given values: one convex cell."""
    items = list(args) if isinstance(args, (list, tuple)) else [args]
    if not items:
        raise PlasmError("JOIN: the list is empty; give the complexes to join")
    chunks = [points_of(x, "JOIN", f"argument {k + 1}") for k, x in enumerate(items)]
    rn = max(c.shape[1] for c in chunks)
    points = np.concatenate([np.hstack([c, np.zeros((len(c), rn - c.shape[1]))]) for c in chunks])
    points = np.unique(points, axis=0)
    dim = _rank(points)
    if dim == 0:
        return Hpc(points[:1], [CellGroup(CONVEX, np.zeros((1, 1), dtype=np.int64))], 0, "join")

    origin, basis = affine_frame(points, dim)
    local = (points - origin) @ basis.T
    if dim == 1:
        keep = np.array([np.argmin(local[:, 0]), np.argmax(local[:, 0])])
    else:
        from scipy.spatial import ConvexHull  # imported on first use: start-up speed

        keep = np.sort(ConvexHull(local).vertices)
    kind = SIMPLEX_KIND if len(keep) == dim + 1 else CONVEX
    if dim == 1:
        kind = BOX
    return Hpc(points[keep], [CellGroup(kind, np.arange(len(keep))[None, :])], dim, "join")


@operator
def EMBED(n: int) -> Fun:
    """``EMBED(n)(pol)``: the same complex with ``n`` more coordinates, all zero."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise PlasmError(f"EMBED: {n!r} is not a whole number ≥ 0 of added coordinates")

    def embed(value):
        hpc = as_hpc(value, "EMBED")
        if hpc.rn + n > 3:
            raise PlasmError(f"EMBED({n}): {describe(value)} has {hpc.rn} coordinates; "
                             f"{hpc.rn + n} would exceed kinegraph's 3")
        return hpc.embedded(int(n))

    return Fun(embed, f"EMBED({n})")
