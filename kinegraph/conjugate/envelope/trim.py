"""The trimming surfaces: the part of the cutter between the two contact curves
at the first and the last instant, which closes the cut. Angles in radians,
lengths in scene units.
"""

from __future__ import annotations

import numpy as np

from kinegraph.conjugate.envelope.builder import MeshBuilder, PatchGroup, half_steps
from kinegraph.conjugate.envelope.contact import con_at, layout
from kinegraph.geometry.surface_grid import grid_triangles


def add_trim(bld: MeshBuilder, group: PatchGroup, comb, col, at_end, samples, fold_ids=None):
    """Part of the cutter between the two contact curves at one instant: the half
    facing along the motion at the end (con > 0), away from it at the start.

    Circles without contact that face wholly along the motion (end) or away from
    it (start) belong to the trim entirely; fold points close it between the two
    kinds of rows. Every row has 2m+1 samples: an arc row fills the first m+1
    (the rest repeat its end, and vanish), a whole circle spends m+1 on the arc
    its neighbour covers and m on the rest, which a sharp corner's seam covers."""
    period = group.period
    ng = len(group.grid)
    m = 2 * half_steps(samples)
    va, vb = group.roots[:, col, 0], group.roots[:, col, 1]
    ia, ib = comb[0][:, col], comb[1][:, col]
    ok = (ia >= 0) & (ib >= 0)
    gap = np.mod(vb - va, period)                   # con > 0 from va up to vb
    if at_end:
        start, sweep, first, last_ids = va, gap, ia, ib
    else:
        start, sweep, first, last_ids = vb, period - gap, ib, ia
    want = 1.0 if at_end else -1.0
    folds = group.folds
    fold_at: dict[int, int] = {}
    if folds is not None:
        for k in np.flatnonzero(folds["col"] == col):
            fold_at[int(folds["row"][k])] = int(k)
    # Rootless circles wholly on this trim's side (sign of con there).
    cand = np.flatnonzero(~ok & (group.count[:, col] == 0) & ~group.sliding[:, col])
    full = np.zeros(ng, bool)
    if len(cand):
        sign = np.zeros(ng)
        for k, pch in enumerate(group.patches):
            sel = cand[(cand >= group.offsets[k]) & (cand < group.offsets[k + 1])]
            if len(sel):
                twt = layout(pch.derivation.twist(pch.times[col:col + 1]))
                sign[sel] = np.sign(con_at(pch.derivation, "v", group.grid[sel],
                                            np.zeros(len(sel)), twt, np.zeros(len(sel), int)))
        full[cand] = sign[cand] == want
    # The split of a whole circle follows its nearest anchor in g: beyond a fold it
    # is the whole turn from the fold angle (the arcs there grow to a full turn);
    # across a sharp corner it is the arc of the circle's twin row.
    anchor_pos = [float(i) for i in np.flatnonzero(ok)]
    anchor_split = [(start[i], sweep[i]) for i in np.flatnonzero(ok)]
    for row, k in fold_at.items():
        anchor_pos.append(row + 0.5)
        anchor_split.append((folds["v"][k], period))
    split0 = np.zeros(ng)
    split1 = np.zeros(ng)
    if anchor_pos:
        pos = np.array(anchor_pos)
        nearest = np.abs(np.arange(ng)[:, None] - pos[None, :]).argmin(axis=1)
        split0 = np.array([anchor_split[j][0] for j in nearest])
        split1 = np.array([anchor_split[j][1] for j in nearest])
    junction = set(int(o) for o in group.offsets[1:-1])   # first rows of later patches

    frac = np.arange(m + 1) / m
    rows: list = []   # (owner row, g, angles (2m+1,) or None, fixed ids (2m+1,) or None)
    for i in range(ng):
        if i in junction and rows and rows[-1] is not None:
            prev_kind = rows[-1][4]
            kind = "arc" if ok[i] else "full" if full[i] else None
            if kind != prev_kind:
                rows.append(None)        # the same circle twice: never bridge two kinds
        if ok[i]:
            ang = np.concatenate([start[i] + sweep[i] * frac, np.full(m, start[i] + sweep[i])])
            fixed = np.full(2 * m + 1, -1, np.int64)
            fixed[0], fixed[m:] = first[i], last_ids[i]
            rows.append((i, group.grid[i], ang, fixed, "arc"))
        elif full[i]:
            a0, sw = split0[i], split1[i]
            ang = np.concatenate([a0 + sw * frac, a0 + sw + (period - sw) * frac[1:]])
            rows.append((i, group.grid[i], ang, np.full(2 * m + 1, -1, np.int64), "full"))
        else:
            rows.append(None)
        k = fold_at.get(i)
        if k is not None and fold_ids is not None:
            fid = int(fold_ids[k])
            owner = i if folds["top"][k] else i + 1
            if folds["sign"][k] == want:
                # a whole turn from the fold point back to it, then nothing
                v0 = folds["v"][k]
                ang = np.concatenate([v0 + period * frac, np.full(m, v0 + period)])
                fixed = np.full(2 * m + 1, -1, np.int64)
                fixed[0], fixed[m:] = fid, fid
            else:
                ang = np.full(2 * m + 1, folds["v"][k])
                fixed = np.full(2 * m + 1, fid, np.int64)
            rows.append((owner, folds["g"][k], ang, fixed, "fold"))
    if not any(r is not None for r in rows):
        return
    ids = np.full((len(rows), 2 * m + 1), -1, np.int64)
    new_rows, new_g, new_v, where_r, where_c = [], [], [], [], []
    for r, row in enumerate(rows):
        if row is None:
            continue
        owner, g, ang, fixed, _ = row
        ids[r] = fixed
        cols = np.flatnonzero(fixed < 0)
        if len(cols):
            new_rows.append(np.full(len(cols), owner))
            new_g.append(np.full(len(cols), g))
            new_v.append(ang[cols])
            where_r.append(np.full(len(cols), r))
            where_c.append(cols)
    if new_g:
        r2, n2 = group.cutter_points(np.concatenate(new_rows), np.concatenate(new_g),
                                     np.concatenate(new_v), col)
        ids[np.concatenate(where_r), np.concatenate(where_c)] = bld.add_points(r2, n2)
    bld.add_tris(grid_triangles(ids, paired=False), 1)
    bld.candidates.append(ids)
