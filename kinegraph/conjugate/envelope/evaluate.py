"""Evaluation: points, normals, residuals and singular points at the roots.

Every root becomes a point of the generated surface in the blank frame, with the
cutter's unit outward normal there and the residual |n2·v2| / (|n2||v2|). A point
where the generated surface's tangents ∂r2/∂g, ∂r2/∂t become parallel (their
cross product below ``singular_tol`` times the median product of their lengths),
or where its orientation flips between grid neighbours, is singular. Fold points
(where the two roots of a circle merge) get their position and normal too.
"""

from __future__ import annotations

import numpy as np

from kinegraph.conjugate.envelope.contact import apply, circle_con, dot, layout
from kinegraph.conjugate.envelope.patch import PatchSolution
from kinegraph.conjugate.folds import find_folds


def evaluate_patch(p: PatchSolution, singular_tol: float) -> None:
    """Fill ``points``, ``normals``, ``residual`` and ``singular`` of ``p`` from its
    roots (``singular_tol`` is relative, see the module docstring)."""
    ng, nt, nl = p.roots.shape
    p.points = np.full((ng, nt, nl, 3), np.nan)
    p.normals = np.full((ng, nt, nl, 3), np.nan)
    p.residual = np.full((ng, nt, nl), np.nan)
    p.singular = np.zeros((ng, nt, nl), bool)
    gi, ti, li = np.nonzero(np.isfinite(p.roots))
    if len(gi) == 0:
        return
    d = p.derivation
    uu, vv = p.uv(p.grid[gi], p.roots[gi, ti, li])
    sf = d.surface(uu, vv)
    tw = layout(d.twist(p.times))
    twd = layout(d.twist_rate(p.times))
    m21 = layout(d.transform(p.times)[:, :3, :])
    r1, n1 = sf["r1"], sf["n1"]

    vel = apply(tw, ti, r1, affine=True)                        # v2 in the cutter frame
    con = dot(n1, vel)
    n_len = np.sqrt(dot(n1, n1))
    v_len = np.sqrt(dot(vel, vel))
    denom = n_len * v_len
    residual = np.where(denom > 0, np.abs(con) / np.where(denom > 0, denom, 1.0), 0.0)
    r2 = apply(m21, ti, r1, affine=True)
    n2 = apply(m21, ti, n1) / np.where(n_len > 0, n_len, 1.0)

    # Tangents of the generated surface by the implicit function theorem:
    # s*(g, t) solves con = 0, so ds/dg = −con_g/con_s and ds/dt = −con_t/con_s.
    if p.solve == "v":
        r_s, r_g, n_s, n_g = sf["r1_v"], sf["r1_u"], sf["n1_v"], sf["n1_u"]
    else:
        r_s, r_g, n_s, n_g = sf["r1_u"], sf["r1_v"], sf["n1_u"], sf["n1_v"]
    con_s = dot(n_s, vel) + dot(n1, apply(tw, ti, r_s))
    con_g = dot(n_g, vel) + dot(n1, apply(tw, ti, r_g))
    con_t = dot(n1, apply(twd, ti, r1, affine=True))
    with np.errstate(divide="ignore", invalid="ignore"):
        ds_dg = -con_g / con_s
        ds_dt = -con_t / con_s
    t_g = r_g + r_s * ds_dg
    t_t = vel + r_s * ds_dt
    cross = np.stack([t_g[1] * t_t[2] - t_g[2] * t_t[1], t_g[2] * t_t[0] - t_g[0] * t_t[2],
                      t_g[0] * t_t[1] - t_g[1] * t_t[0]])
    jac = np.sqrt(dot(cross, cross))
    orient = dot(cross, n1)
    ext = p.extended[gi, ti, li]
    live = ~ext & np.isfinite(jac)
    ref = 0.0
    if live.any():
        ref = float(np.median(np.sqrt(dot(t_g[:, live], t_g[:, live])))
                    * np.median(np.sqrt(dot(t_t[:, live], t_t[:, live]))))
    sing = ~ext & (~np.isfinite(jac) | (jac <= singular_tol * ref))

    p.points[gi, ti, li] = r2.T
    p.normals[gi, ti, li] = n2.T
    p.residual[gi, ti, li] = residual
    p.singular[gi, ti, li] = sing
    # A flip of the surface's orientation between grid neighbours means a singular
    # curve (a cusp, an edge of regression) runs between them: flag both sides.
    osign = np.zeros((ng, nt, nl), np.int8)
    osign[gi, ti, li] = np.where(live & ~sing, np.sign(orient), 0).astype(np.int8)
    for axis in (0, 1):
        a = np.take(osign, range(0, osign.shape[axis] - 1), axis=axis)
        b = np.take(osign, range(1, osign.shape[axis]), axis=axis)
        flip = (a * b) < 0
        if flip.any():
            lo = [slice(None)] * 3
            hi = [slice(None)] * 3
            lo[axis] = slice(0, osign.shape[axis] - 1)
            hi[axis] = slice(1, osign.shape[axis])
            p.singular[tuple(lo)] |= flip
            p.singular[tuple(hi)] |= flip


def locate_folds(p: PatchSolution) -> None:
    """Fold points (where the two roots merge) with their position and normal."""
    p.folds = None
    if p.solve != "v":
        return
    d = p.derivation
    folds = find_folds(p, circle_con(p))
    if folds is None:
        return
    sf = d.surface(folds["g"], folds["v"], ("r1", "n1"))
    m21 = layout(d.transform(p.times)[:, :3, :])
    ti = folds["col"]
    folds["point"] = apply(m21, ti, sf["r1"], affine=True).T
    n2 = apply(m21, ti, sf["n1"])
    folds["normal"] = (n2 / np.maximum(np.sqrt(dot(n2, n2)), 1e-300)).T
    p.folds = folds
