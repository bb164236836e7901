"""Sliding extension: roots for parallel circles in sliding contact.

A circle that touches the blank all along (|con| ≈ 0 for every angle: a flat
bottom translated in its plane, a spin about the cutter's own axis) has no
isolated root; it takes the contact angle of its nearest non-sliding neighbour
(the limit of the contact curve), so that the sheet stays continuous. Filled
roots are marked ``extended`` and never count as generated points.
"""

from __future__ import annotations

import numpy as np

from kinegraph.conjugate.envelope.patch import PatchSolution


def _fill_nearest(values: np.ndarray, donor: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Copy into ``target`` (g, t) points the value of the nearest ``donor`` point
    along g at the same t."""
    ng = values.shape[0]
    idx = np.arange(ng)[:, None]
    fwd = np.maximum.accumulate(np.where(donor, idx, -1), axis=0)
    bwd = np.minimum.accumulate(np.where(donor, idx, ng)[::-1], axis=0)[::-1]
    dist_f = np.where(fwd >= 0, idx - fwd, ng + 1)
    dist_b = np.where(bwd < ng, bwd - idx, ng + 1)
    src = np.where(dist_f <= dist_b, fwd, bwd)
    ok = target & (np.minimum(dist_f, dist_b) <= ng)
    out = values.copy()
    cols = np.broadcast_to(np.arange(values.shape[1]), values.shape)
    out[ok] = values[src[ok], cols[ok]]
    return out


def extend_within(p: PatchSolution) -> None:
    """Sliding circles take the contact angle of the nearest circle that is not
    sliding: the limit of the contact curve, which keeps the sheet continuous."""
    p.extended = np.zeros(p.roots.shape, bool)
    if not p.sliding.any():
        return
    for k in range(len(p.labels)):
        r = p.roots[:, :, k]
        donor = np.isfinite(r) & ~p.sliding
        filled = _fill_nearest(r, donor, p.sliding)
        p.extended[:, :, k] = p.sliding & np.isfinite(filled)
        p.roots[:, :, k] = np.where(p.sliding, filled, r)


def extend_across(patches: list[PatchSolution]) -> None:
    """A patch sliding over a whole time column (a flat bottom or top translated
    in its plane) takes the contact angles at its shared edge with the neighbour."""
    for _ in range(len(patches)):
        changed = False
        for i, p in enumerate(patches):
            need = p.sliding.all(axis=0)                          # (t,)
            if not need.any():
                continue
            for j, row in ((i - 1, -1), (i + 1, 0)):
                if not 0 <= j < len(patches):
                    continue
                q = patches[j]
                for k, lab in enumerate(p.labels):
                    kq = q.label_index(lab)
                    if kq is None:
                        continue
                    src = q.roots[row, :, kq]
                    cols = need & np.isfinite(src) & ~np.isfinite(p.roots[:, :, k]).any(axis=0)
                    if cols.any():
                        p.roots[:, cols, k] = src[cols]
                        p.extended[:, cols, k] = True
                        changed = True
        if not changed:
            break
