"""Seams: strips that bridge a sharp corner between consecutive profile segments
of a connected cutter, instant by instant. Angles in radians, lengths in scene
units.
"""

from __future__ import annotations

import numpy as np

from kinegraph.conjugate.envelope.builder import MeshBuilder
from kinegraph.conjugate.envelope.contact import apply, circle_con, layout
from kinegraph.conjugate.envelope.patch import PatchSolution
from kinegraph.geometry.surface_grid import grid_triangles


def add_seams(bld: MeshBuilder, p: PatchSolution, q: PatchSolution, ip, iq, last, samples: int = 8):
    """Bridge a sharp corner between consecutive profile segments.

    The corner's circle touches wherever some normal between the two segments'
    normals is perpendicular to the velocity. Where both segments have contact
    angles, that is the two arcs joining them (A to A, B to B); where one segment
    has none (its circle faces wholly along or against the motion), it is the arc
    between the other segment's two contact angles on the side where its own
    con has the opposite sign. Each instant gives one row of two half-strips."""
    if not (p.periodic and q.periodic and p.labels == ["+0", "-0"] == q.labels):
        return
    period = p.surface.v_range[1] - p.surface.v_range[0]
    cols = np.arange(last + 1)
    pa, pb = p.roots[-1, cols, 0], p.roots[-1, cols, 1]
    qa, qb = q.roots[0, cols, 0], q.roots[0, cols, 1]
    ipa, ipb = ip[0][-1, cols], ip[1][-1, cols]
    iqa, iqb = iq[0][0, cols], iq[1][0, cols]
    p_ok, q_ok = (ipa >= 0) & (ipb >= 0), (iqa >= 0) & (iqb >= 0)

    def side(r: PatchSolution, row: int) -> np.ndarray:
        """Sign of con on a contact-free edge circle (0 where it has contact)."""
        none = (r.count[row, cols] == 0) & ~r.sliding[row, cols] & \
            ~np.isfinite(r.roots[row, cols]).any(axis=1)
        sign = np.zeros(len(cols))
        if none.any():
            j = cols[none]
            sign[none] = np.sign(circle_con(r)(np.full(len(j), r.grid[row]), np.zeros(len(j)), j))
        return sign

    sp_, sq = side(p, -1), side(q, 0)
    both = p_ok & q_ok
    q_none = p_ok & (sq != 0)
    p_none = q_ok & (sp_ != 0)
    wrap = lambda x: np.mod(x + period / 2, period) - period / 2  # noqa: E731
    if not (q_none.any() or p_none.any()) and (
            not both.any() or max(np.abs(wrap(qa - pa)[both]).max(),
                                  np.abs(wrap(qb - pb)[both]).max()) <= 1e-9):
        return                                      # tangent corner: welding joins them

    def arc(va, vb, positive):
        """Start and signed length of the arc from va to vb on con's positive
        (va → vb increasing) or negative side."""
        gap = np.mod(vb - va, period)
        return va, np.where(positive, gap, gap - period)

    # half-strip 1 runs from x0 to x1, half-strip 2 from y0 to y1 (angles)
    x0 = np.full(len(cols), np.nan)
    x1, y0, y1 = x0.copy(), x0.copy(), x0.copy()
    x0[both], x1[both], y0[both], y1[both] = pa[both], pa[both] + wrap(qa - pa)[both], \
        qb[both], qb[both] + wrap(pb - qb)[both]
    m_q = q_none & ~both
    st, ln = arc(pa, pb, sq < 0)
    mid = st + ln / 2
    x0[m_q], x1[m_q], y0[m_q], y1[m_q] = pa[m_q], mid[m_q], mid[m_q], (st + ln)[m_q]
    m_p = p_none & ~both & ~m_q
    st, ln = arc(qa, qb, sp_ < 0)
    mid = st + ln / 2
    x0[m_p], x1[m_p], y0[m_p], y1[m_p] = mid[m_p], qa[m_p], (st + ln)[m_p], mid[m_p]
    row_ok = np.isfinite(x0)
    if not row_ok.any():
        return
    n = int(samples)
    frac = np.arange(n + 1) / n
    strips = []
    for a0, a1, first, last_id in ((x0, x1, np.where(m_p, -2, ipa), np.where(m_q, -2, iqa)),
                                   (y0, y1, np.where(m_q, -2, iqb), np.where(m_p, -2, ipb))):
        vv = a0[:, None] + (a1 - a0)[:, None] * frac[None, :]          # (t, n+1)
        ids = np.full(vv.shape, -1, np.int64)
        need = row_ok[:, None] & np.ones_like(vv, bool)
        # ends that are sheet vertices reuse them; the rest are new points
        ends = np.stack([first, last_id], 1)
        use_end = ends >= 0
        need[:, 0] &= ~use_end[:, 0]
        need[:, -1] &= ~use_end[:, 1]
        tt = np.broadcast_to(cols[:, None], vv.shape)[need]
        sel_v = vv[need]
        d = p.derivation
        sf = d.surface(*p.uv(np.full(len(sel_v), p.grid[-1]), sel_v), ("r1", "n1"))
        nq = q.derivation.surface(*q.uv(np.full(len(sel_v), q.grid[0]), sel_v), ("n1",))["n1"]
        nsum = sf["n1"] / np.maximum(np.linalg.norm(sf["n1"], axis=0), 1e-300) + \
            nq / np.maximum(np.linalg.norm(nq, axis=0), 1e-300)
        mats = layout(d.transform(p.times)[:, :3, :])
        r2 = apply(mats, tt, sf["r1"], affine=True).T
        n2 = apply(mats, tt, nsum).T
        ids[need] = bld.add_points(r2, n2)
        ids[:, 0] = np.where(row_ok & use_end[:, 0], first, ids[:, 0])
        ids[:, -1] = np.where(row_ok & use_end[:, 1], last_id, ids[:, -1])
        bld.add_tris(grid_triangles(ids, paired=False), 0)
        bld.candidates.append(ids)
        strips.append(ids)
    # Where the kind of row changes, the gap between the half-strips (which the
    # other segment's sheets fill while it has contact) closes with one triangle.
    s1, s2 = strips
    extra = []
    for j in range(last):
        if both[j] and (m_q[j + 1] or m_p[j + 1]):
            extra.append((s1[j, -1] if m_q[j + 1] else s1[j, 0], s2[j, 0] if m_q[j + 1] else
                          s2[j, -1], s1[j + 1, -1] if m_q[j + 1] else s1[j + 1, 0]))
        elif both[j + 1] and (m_q[j] or m_p[j]):
            extra.append((s1[j + 1, -1] if m_q[j] else s1[j + 1, 0], s2[j + 1, 0] if m_q[j]
                          else s2[j + 1, -1], s1[j, -1] if m_q[j] else s1[j, 0]))
    extra = [t for t in extra if min(t) >= 0]
    if extra:
        bld.add_tris(np.array(extra, np.int64), 0, loose=True)
