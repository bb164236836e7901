"""What the envelope mesher builds with: a growing vertex/triangle store and the
view of a connected cutter's consecutive patches as one grid.

Lengths in scene units; vertex ids are indices into the store, −1 where missing.
"""

from __future__ import annotations

import numpy as np

from kinegraph.conjugate.envelope.patch import PatchSolution


class MeshBuilder:
    """Vertices (points with known outward normals) and blocks of triangles,
    added piece by piece; ``kinds`` tags each triangle 0 (envelope) or 1 (trim),
    ``candidates`` collects the ids that may be welded to a neighbour piece."""

    def __init__(self):
        self.points, self.normals, self.tris, self.kinds, self.candidates = [], [], [], [], []
        self.blocks = []
        self.count = 0

    def add_points(self, pts, nrm) -> np.ndarray:
        """Add (K, 3) points and normals; returns their K new ids."""
        ids = np.arange(self.count, self.count + len(pts))
        self.points.append(pts)
        self.normals.append(nrm)
        self.count += len(pts)
        return ids

    def add_tris(self, tris, kind: int, loose: bool = False):
        """A block of consistently wound triangles (oriented together by a vote),
        or ``loose`` ones (each oriented by itself)."""
        if len(tris):
            self.tris.append(tris)
            self.kinds.append(np.full(len(tris), kind, np.int8))
            self.blocks.append(loose)


def grid_ids(builder: MeshBuilder, pts: np.ndarray, nrm: np.ndarray, valid: np.ndarray):
    """Ids (g, t) of a sheet's ``valid`` points, added to ``builder``; −1 elsewhere."""
    ids = np.full(valid.shape, -1, np.int64)
    ids[valid] = builder.add_points(pts[valid], nrm[valid])
    return ids


class PatchGroup:
    """Consecutive patches of one connected cutter seen as one grid along g (their
    shared junction circles appear twice and weld), so that fold curves and
    trimming surfaces cross from patch to patch."""

    def __init__(self, patches: list[PatchSolution], last: int):
        self.patches = patches
        self.offsets = np.cumsum([0] + [len(p.grid) for p in patches])
        self.grid = np.concatenate([p.grid for p in patches])
        cut = slice(0, last + 1)
        self.roots = np.concatenate([p.roots[:, cut] for p in patches])
        self.count = np.concatenate([p.count[:, cut] for p in patches])
        self.sliding = np.concatenate([p.sliding[:, cut] for p in patches])
        self.period = patches[0].surface.v_range[1] - patches[0].surface.v_range[0]
        self.folds = None
        parts = []
        for k, p in enumerate(patches):
            f = folds_until(p, last)
            if f is not None:
                f = dict(f)
                f["row"] = f["row"] + self.offsets[k]
                parts.append(f)
        if parts:
            self.folds = {key: np.concatenate([f[key] for f in parts]) for key in parts[0]}
        # Is the first / last row a pole, where the two sheets meet in one point?
        self.pole_low = self.pole_high = None
        if len(patches[0].labels) == 2 and len(patches[-1].labels) == 2:
            lo, hi = patches[0].points[0, cut], patches[-1].points[-1, cut]
            size = max(float(np.nanmax(np.abs(lo))) if np.isfinite(lo).any() else 0.0,
                       float(np.nanmax(np.abs(hi))) if np.isfinite(hi).any() else 0.0, 1e-300)
            with np.errstate(invalid="ignore"):
                self.pole_low = np.linalg.norm(lo[:, 0] - lo[:, 1], axis=1) <= 1e-9 * size
                self.pole_high = np.linalg.norm(hi[:, 0] - hi[:, 1], axis=1) <= 1e-9 * size

    def patch_of(self, rows: np.ndarray) -> np.ndarray:
        return np.searchsorted(self.offsets, rows, side="right") - 1

    def cutter_points(self, rows: np.ndarray, g: np.ndarray, v: np.ndarray, col: int):
        """Points and normals of the cutter at (g, v) at time sample ``col``."""
        r2 = np.empty((len(rows), 3))
        n2 = np.empty((len(rows), 3))
        which = self.patch_of(rows)
        for k, p in enumerate(self.patches):
            m = which == k
            if not m.any():
                continue
            d = p.derivation
            sf = d.surface(*p.uv(g[m], v[m]), ("r1", "n1"))
            mat = d.transform(p.times[col])
            r2[m] = (mat[:3, :3] @ sf["r1"]).T + mat[:3, 3]
            n2[m] = (mat[:3, :3] @ sf["n1"]).T
        return r2, n2


def folds_until(p: PatchSolution, last: int) -> dict | None:
    """The fold points of ``p`` at time samples 0..``last``, or None."""
    if p.folds is None:
        return None
    keep = p.folds["col"] <= last
    if not keep.any():
        return None
    return {k: v[keep] for k, v in p.folds.items()}


def half_steps(samples: int) -> int:
    """Steps of each half of a seam row: half a trim arc's, so that seam rows and
    trim rows sample the same angles and weld."""
    return max(int(samples) // 2, 1)
