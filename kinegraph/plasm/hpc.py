"""Polyhedral complexes: PLaSM's geometric values.

An :class:`Hpc` is a set of convex cells of one intrinsic dimension ``dim`` (1 for
``QUOTE``, 2 for ``QUOTE * QUOTE``, 3 for a solid) whose vertices live in a space of
``rn`` ≥ ``dim`` coordinates. Each cell is the convex hull of some of the shared
vertices. Cells are stored in groups, one integer array (C, k) per group, with a
*kind* that says how the k vertices are laid out, because the layout lets the
operations run on whole arrays instead of calling a convex-hull routine per cell:

``"box"``      a product of segments (a parallelepiped after affine maps): 2^dim
               vertices in binary order — vertex ``b`` has, for factor ``j`` (the
               first factor is the highest bit), the upper end of the segment when
               bit ``dim-1-j`` of ``b`` is set. ``QUOTE`` makes them, ``PROD`` of boxes
               keeps them.
``"simplex"``  dim + 1 vertices (``SIMPLEX``, ``MAP`` results).
``"convex"``   any other convex cell (``JOIN``, ``MKPOL``, mixed products): the
               convex hull of its vertices, computed with qhull when needed.

Lengths, areas and volumes are in scene units (metres by convention).
"""

from __future__ import annotations

from functools import cached_property
from math import factorial

import numpy as np

from kinegraph.errors import PlasmError
from kinegraph.plasm.boundary import complex_mesh
from kinegraph.plasm.cells import BOX, BOX_TRIANGLES_2D, CONVEX, KUHN, SIMPLEX, CellGroup, affine_frame


class Hpc:
    """A polyhedral complex: shared vertices (V, rn) and convex cells of dimension ``dim``.

    Immutable; every operation returns a new complex. ``*`` is the product
    (``QUOTE([1]) * QUOTE([2])`` is a 1 × 2 rectangle).
    """

    def __init__(self, vertices, groups, dim: int, name: str = "pol"):
        v = np.asarray(vertices, dtype=np.float64)
        if v.flags.writeable:  # a caller's array: copy before freezing it
            v = v.copy()
        if v.ndim != 2 or v.shape[1] < 1:
            raise PlasmError(f"polyhedral complex {name!r}: vertices have shape {v.shape}; "
                             "expected (V, n) with n ≥ 1 coordinates")
        if not np.all(np.isfinite(v)):
            raise PlasmError(f"polyhedral complex {name!r}: a vertex has a non-finite coordinate")
        v.setflags(write=False)
        self.vertices = v
        self.groups = tuple(g for g in groups if len(g.cells))
        self.dim = int(dim)
        self.name = name
        for g in self.groups:
            if g.cells.size and (g.cells.min() < 0 or g.cells.max() >= len(v)):
                raise PlasmError(f"polyhedral complex {name!r}: a cell refers to a vertex "
                                 f"outside 0..{len(v) - 1}")

    # ------------------------------------------------------------ description
    def __repr__(self) -> str:
        return (f"Hpc({self.name!r}, dim={self.dim}, rn={self.rn}, {self.vertex_count} vertices, "
                f"{self.cell_count} cells)")

    @property
    def rn(self) -> int:
        """Number of coordinates of the embedding space."""
        return self.vertices.shape[1]

    @property
    def vertex_count(self) -> int:
        return len(self.vertices)

    @property
    def cell_count(self) -> int:
        return sum(len(g.cells) for g in self.groups)

    @property
    def cells(self) -> list[list[int]]:
        """Every cell as a list of 0-based vertex indices."""
        return [list(map(int, c)) for g in self.groups for c in g.cells]

    def renamed(self, name: str) -> Hpc:
        return Hpc(self.vertices, self.groups, self.dim, name)

    @cached_property
    def bounds(self) -> np.ndarray:
        """(2, rn) lower and upper corner of the bounding box of the used vertices."""
        used = self.used_vertices()
        if not len(used):
            return np.zeros((2, self.rn))
        return np.stack([used.min(axis=0), used.max(axis=0)])

    def used_vertices(self) -> np.ndarray:
        if not self.groups:
            return self.vertices[:0]
        ids = np.unique(np.concatenate([g.cells.ravel() for g in self.groups]))
        return self.vertices[ids]

    # ------------------------------------------------------------ algebra
    def __mul__(self, other):
        if not isinstance(other, Hpc):
            return NotImplemented
        return self.product(other)

    def product(self, other: Hpc) -> Hpc:
        """The Cartesian product: cells are all pairs of cells, coordinates concatenated
        (dimension and embedding dimension add up)."""
        na, nb = len(self.vertices), len(other.vertices)
        vertices = np.hstack([np.repeat(self.vertices, nb, axis=0),
                              np.tile(other.vertices, (na, 1))])
        groups = []
        for ga in self.groups:
            for gb in other.groups:
                ca, cb = ga.cells, gb.cells
                cells = (ca[:, None, :, None] * nb + cb[None, :, None, :]).reshape(
                    len(ca) * len(cb), ca.shape[1] * cb.shape[1])
                kind = BOX if ga.kind == BOX and gb.kind == BOX else CONVEX
                groups.append(CellGroup(kind, cells))
        name = f"{self.name}*{other.name}"
        return Hpc(vertices, groups, self.dim + other.dim, name).compacted()

    def transformed(self, matrix, max_axis: int) -> Hpc:
        """Apply a 4×4 affine matrix that moves the first ``max_axis`` coordinates;
        the complex is embedded in ``max_axis`` coordinates first when it has fewer."""
        rn = max(self.rn, int(max_axis))
        if rn > 3:
            raise PlasmError(f"transform of {self.name!r}: kinegraph transforms act on at most "
                             f"3 coordinates, this complex has {self.rn}")
        padded = np.zeros((len(self.vertices), 3))
        padded[:, :self.rn] = self.vertices
        m = np.asarray(matrix, dtype=np.float64)
        moved = padded @ m[:3, :3].T + m[:3, 3]
        out = Hpc(moved[:, :rn], self.groups, self.dim, self.name)
        # a reflection turns surfaces inside out: swap two vertices to keep their facing
        if self.dim == 2 and rn == 3 and np.linalg.det(m[:3, :3]) < 0:
            out = out._reoriented()
        return out

    def _reoriented(self) -> Hpc:
        groups = []
        for g in self.groups:
            c = g.cells
            if g.kind == BOX:
                c = c[:, [0, 2, 1, 3]]
            elif g.kind == SIMPLEX:
                c = c[:, [0, 2, 1]]
            groups.append(CellGroup(g.kind, c))
        return Hpc(self.vertices, groups, self.dim, self.name)

    def embedded(self, extra: int) -> Hpc:
        """The same cells with ``extra`` zero coordinates appended (PLaSM's EMBED)."""
        v = np.hstack([self.vertices, np.zeros((len(self.vertices), int(extra)))])
        return Hpc(v, self.groups, self.dim, self.name)

    @classmethod
    def concatenate(cls, parts, name: str = "pol") -> Hpc:
        """One complex holding the cells of all ``parts`` (same ``dim``), in the
        largest embedding of them."""
        parts = list(parts)
        if not parts:
            raise PlasmError("cannot join an empty list of polyhedral complexes")
        dims = {p.dim for p in parts}
        if len(dims) != 1:
            raise PlasmError(f"cannot put complexes of dimensions {sorted(dims)} into one complex "
                             f"({', '.join(repr(p.name) for p in parts)}); keep them in a STRUCT")
        rn = max(p.rn for p in parts)
        vertices, groups, offset = [], [], 0
        for p in parts:
            v = np.zeros((len(p.vertices), rn))
            v[:, :p.rn] = p.vertices
            vertices.append(v)
            groups.extend(CellGroup(g.kind, g.cells + offset) for g in p.groups)
            offset += len(p.vertices)
        merged: dict = {}
        for g in groups:  # one array per (kind, width) keeps the whole-array paths
            merged.setdefault((g.kind, g.cells.shape[1]), []).append(g.cells)
        groups = [CellGroup(k, np.concatenate(c)) for (k, _), c in merged.items()]
        return cls(np.concatenate(vertices), groups, dims.pop(), name).welded()

    # ------------------------------------------------------------ cleaning
    def compacted(self) -> Hpc:
        """Drop vertices no cell uses (products and MKPOL may leave some)."""
        if not self.groups:
            return Hpc(self.vertices[:0], (), self.dim, self.name)
        used = np.unique(np.concatenate([g.cells.ravel() for g in self.groups]))
        if len(used) == len(self.vertices):
            return self
        remap = np.full(len(self.vertices), -1, dtype=np.int64)
        remap[used] = np.arange(len(used))
        groups = [CellGroup(g.kind, remap[g.cells]) for g in self.groups]
        return Hpc(self.vertices[used], groups, self.dim, self.name)

    def welded(self, tolerance: float | None = None) -> Hpc:
        """Merge vertices closer than ``tolerance`` (default: 1e-9 of the size), so that
        cells meeting at a face share its vertices (needed to find the boundary)."""
        if not len(self.vertices):
            return self
        scale = max(1.0, float(np.abs(self.vertices).max()))
        tol = tolerance if tolerance is not None else 1e-9 * scale
        keys = np.round(self.vertices / tol).astype(np.int64)
        _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
        inverse = inverse.reshape(-1)
        groups = [CellGroup(g.kind, inverse[g.cells]) for g in self.groups]
        return Hpc(self.vertices[first], groups, self.dim, self.name).compacted()

    def without_degenerate(self) -> Hpc:
        """Drop simplices and boxes of zero measure (MAP collapses some, e.g. at the
        centre of a disc or the poles of a sphere)."""
        groups = []
        size = float(np.ptp(self.vertices, axis=0).max()) if len(self.vertices) else 1.0
        eps = 1e-12 * max(size, 1e-300) ** self.dim
        for g in self.groups:
            if g.kind in (BOX, SIMPLEX) and self.dim > 0:
                ordered = np.sort(g.cells, axis=1)
                distinct = np.all(ordered[:, 1:] != ordered[:, :-1], axis=1)
                keep = distinct & (_uniform_measures(self.vertices, g, self.dim) > eps)
                groups.append(CellGroup(g.kind, g.cells[keep]))
            else:
                groups.append(g)
        return Hpc(self.vertices, groups, self.dim, self.name).compacted()

    # ------------------------------------------------------------ measures
    def cell_measures(self) -> np.ndarray:
        """Length, area or volume (``dim``-dimensional measure) of every cell."""
        parts = []
        for g in self.groups:
            if g.kind in (BOX, SIMPLEX):
                parts.append(_uniform_measures(self.vertices, g, self.dim))
            else:
                parts.append(np.array([_convex_measure(self.vertices[c], self.dim) for c in g.cells]))
        return np.concatenate(parts) if parts else np.zeros(0)

    @property
    def measure(self) -> float:
        """Total ``dim``-dimensional measure (length, area, volume) in scene units."""
        return float(self.cell_measures().sum())

    # ------------------------------------------------------------ simplices
    def simplicial(self) -> Hpc:
        """The same complex split into simplices (what MAP deforms)."""
        groups = []
        for g in self.groups:
            c = g.cells
            if g.kind == SIMPLEX or (g.kind == BOX and self.dim <= 1):
                groups.append(CellGroup(SIMPLEX, c))
            elif g.kind == BOX and self.dim == 2:
                groups.append(CellGroup(SIMPLEX, c[:, BOX_TRIANGLES_2D].reshape(-1, 3)))
            elif g.kind == BOX and self.dim == 3:
                groups.append(CellGroup(SIMPLEX, c[:, KUHN].reshape(-1, 4)))
            else:
                for cell in c:
                    groups.append(CellGroup(SIMPLEX, _split_convex(self.vertices, cell, self.dim)))
        if groups:
            merged = np.concatenate([g.cells for g in groups])
            groups = [CellGroup(SIMPLEX, merged)]
        return Hpc(self.vertices, groups, self.dim, self.name)

    # ------------------------------------------------------------ meshes
    @cached_property
    def mesh(self):
        """The kinegraph :class:`~kinegraph.geometry.mesh.Mesh` of this complex
        (cached): boundary triangles of a solid, the triangles of a surface (a 2D
        complex in the plane lies at z = 0); curves and points keep their vertices
        and have no triangles."""
        return complex_mesh(self)

    def to_mesh(self):
        """See :attr:`mesh`."""
        return self.mesh


def _uniform_measures(vertices: np.ndarray, group: CellGroup, dim: int) -> np.ndarray:
    """Measures of box or simplex cells from their edge vectors (Gram determinant),
    so a triangle in 3D or a segment in the plane is measured correctly too."""
    c = group.cells
    if dim == 0:
        return np.zeros(len(c))
    base = vertices[c[:, 0]]
    if group.kind == BOX:
        corners = [1 << k for k in range(dim)]
        edges = np.stack([vertices[c[:, k]] - base for k in corners], axis=2)  # (C, rn, dim)
        scale = 1.0
    else:
        edges = np.stack([vertices[c[:, k]] - base for k in range(1, dim + 1)], axis=2)
        scale = 1.0 / factorial(dim)
    rn = edges.shape[1]
    if dim == rn:
        measure = np.abs(np.linalg.det(edges))
    elif dim == 1:
        measure = np.linalg.norm(edges[:, :, 0], axis=1)
    elif dim == 2 and rn == 3:
        measure = np.linalg.norm(np.cross(edges[:, :, 0], edges[:, :, 1]), axis=1)
    else:  # Gram determinant: loses precision for tiny cells, fine for the rest
        gram = np.einsum("cri,crj->cij", edges, edges)
        measure = np.sqrt(np.clip(np.linalg.det(gram), 0.0, None))
    return measure * scale


def _convex_measure(points: np.ndarray, dim: int) -> float:
    if dim == 0 or len(points) <= dim:
        return 0.0
    origin, basis = affine_frame(points, dim)
    local = (points - origin) @ basis.T
    if dim == 1:
        return float(np.ptp(local[:, 0]))
    from scipy.spatial import ConvexHull  # imported on first use: start-up speed

    try:
        return float(ConvexHull(local).volume)
    except Exception:  # noqa: BLE001 - qhull rejects flat input: its measure is zero
        return 0.0


def _split_convex(vertices: np.ndarray, cell: np.ndarray, dim: int) -> np.ndarray:
    """Simplices (S, dim+1) covering one convex cell (Delaunay in its own subspace)."""
    points = vertices[cell]
    if dim == 0:
        return cell[:1, None]
    origin, basis = affine_frame(points, dim)
    local = (points - origin) @ basis.T
    if dim == 1:
        order = np.argsort(local[:, 0])
        return cell[[order[0], order[-1]]][None, :]
    if len(cell) == dim + 1:
        return cell[None, :]
    from scipy.spatial import Delaunay  # imported on first use: start-up speed

    simplices = Delaunay(local).simplices
    if dim == 2:  # counter-clockwise in the cell's own frame
        a, b, c = (local[simplices[:, k]] for k in range(3))
        cross = (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]
        simplices = np.where((cross < 0)[:, None], simplices[:, [0, 2, 1]], simplices)
    return cell[simplices]
