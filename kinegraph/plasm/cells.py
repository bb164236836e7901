"""The cells of a polyhedral complex: their kinds and vertex layouts.

A cell group's *kind* says how its k vertices are laid out (see
:mod:`kinegraph.plasm.hpc`): ``"box"`` (2^dim vertices in binary order),
``"simplex"`` (dim + 1 vertices) or ``"convex"`` (any convex cell). The tables here
give the faces and triangles of those layouts; both the complex
(:mod:`kinegraph.plasm.hpc`) and its meshing (:mod:`kinegraph.plasm.boundary`) read them.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import permutations

import numpy as np

BOX, SIMPLEX, CONVEX = "box", "simplex", "convex"


@dataclass(frozen=True)
class CellGroup:
    """Cells with the same layout: ``cells`` is (C, k) vertex indices."""

    kind: str
    cells: np.ndarray

    def __post_init__(self):
        cells = np.asarray(self.cells, dtype=np.int64)
        if cells.ndim != 2:
            cells = cells.reshape(len(cells), -1)
        cells.setflags(write=False)
        object.__setattr__(self, "cells", cells)


def _kuhn_tetrahedra() -> np.ndarray:
    """The six tetrahedra of the Kuhn (Freudenthal) split of a binary-ordered cube.

    Each walks from vertex 0 to vertex 7 flipping one coordinate bit at a time; the
    split is the same on both sides of every face, so neighbouring cubes match.
    """
    tets = []
    for order in permutations((4, 2, 1)):
        path, v = [0], 0
        for bit in order:
            v |= bit
            path.append(v)
        tets.append(path)
    return np.array(tets, dtype=np.int64)


KUHN = _kuhn_tetrahedra()
# Box faces as cycles of binary-ordered vertices (orientation fixed later).
BOX_FACES_3D = np.array([[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4],
                         [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]], dtype=np.int64)
TET_FACES = np.array([[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]], dtype=np.int64)
# A binary-ordered square (u is the high bit) split counter-clockwise in (u, v).
BOX_TRIANGLES_2D = np.array([[0, 2, 3], [0, 3, 1]], dtype=np.int64)


def affine_frame(points: np.ndarray, dim: int) -> tuple[np.ndarray, np.ndarray]:
    """(origin, basis (dim, rn)) of the affine subspace the points span."""
    origin = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - origin, full_matrices=False)
    return origin, vt[:dim]
