"""Fold curves: where the two contact points of a parallel circle merge.

On a surface of revolution the condition of contact along one parallel circle is
exactly con(v) = A cos v + B sin v + C (the normal and the point are both linear in
cos v, sin v). It has two roots while A² + B² > C², none when the circle faces the
motion (C > 0: all front) or turns away from it (C < 0: all back) — a tilted flat
bottom plunging into the blank, for instance. Between the two regions lies the
*fold*, where the roots merge at v* = atan2(B, A) + (π if C > 0). The two envelope
sheets join along it, and the circles beyond it belong wholly to the trimming
surface at the end (C > 0) or at the start (C < 0).

:func:`find_folds` locates the fold between each pair of grid rows that straddle it
(vectorized regula falsi on Φ(g) = A² + B² − C², see :mod:`kinegraph.conjugate.roots`);
:func:`zip_folds` triangulates the ragged strip between the sheets' last rows and
the fold points.
"""

from __future__ import annotations

import numpy as np

from kinegraph.conjugate.roots import double_root, regula_falsi, trig_coefficients, trig_model_holds


def find_folds(p, con_at) -> dict | None:
    """Fold points of a periodic two-sheet patch, or None when it has none or its
    contact condition is not a first-order trigonometric polynomial in v.

    Returns arrays: ``row`` (fold between rows row and row+1), ``col`` (time
    index), ``top`` (roots on the lower row), ``g``, ``v``, ``sign`` (sign of con on
    the rootless circle: +1 all front, −1 all back)."""
    if not p.periodic or len(p.labels) != 2:
        return None
    both = np.isfinite(p.roots).all(axis=2) & ~p.extended.any(axis=2)
    none = (p.count == 0) & ~p.sliding & ~np.isfinite(p.roots).any(axis=2)
    top = both[:-1] & none[1:]
    bottom = none[:-1] & both[1:]
    rows, cols = np.nonzero(top | bottom)
    if len(rows) == 0:
        return None
    is_top = top[rows, cols]
    ga, gb = p.grid[rows], p.grid[rows + 1]
    # Check the trigonometric model on the rows with roots before trusting it.
    if not trig_model_holds(con_at, np.where(is_top, ga, gb), cols):
        return None

    def phi(g, ti):
        a, b, c = trig_coefficients(con_at, g, ti)
        return a * a + b * b - c * c

    fa, fb = phi(ga, cols), phi(gb, cols)
    ok = (fa * fb) < 0
    rows, cols, is_top, ga, gb, fa, fb = (x[ok] for x in (rows, cols, is_top, ga, gb, fa, fb))
    if len(rows) == 0:
        return None
    span = float(p.grid[-1] - p.grid[0])
    g_star, _ = regula_falsi(lambda idx, x: phi(x, cols[idx]), ga, gb, fa, fb,
                             xtol=1e-13 * max(span, 1e-300))
    A, B, C = trig_coefficients(con_at, g_star, cols)
    v_star = double_root(A, B, C)
    g_none = np.where(is_top, gb, ga)
    sign = np.sign(con_at(g_none, np.zeros_like(g_none), cols))
    return {"row": rows, "col": cols, "top": is_top, "g": g_star, "v": v_star, "sign": sign}


def _zip(left: list[int], right: list[int]) -> list[tuple[int, int, int]]:
    """Triangles between two chains running the same way (left = column j,
    right = column j+1), wound like the grid's quads."""
    tris = []
    a = b = 0
    nl, nr = len(left) - 1, len(right) - 1
    while a < nl or b < nr:
        if a < nl and (b >= nr or (a + 1) / max(nl, 1) <= (b + 1) / max(nr, 1)):
            tris.append((left[a], left[a + 1], right[b]))
            a += 1
        else:
            tris.append((left[a], right[b + 1], right[b]))
            b += 1
    return tris


def zip_folds(ids: np.ndarray, folds: dict, fold_ids: np.ndarray, last: int,
              pole_low=None, pole_high=None) -> np.ndarray:
    """Triangles closing one sheet (vertex ids (g, t), −1 where missing) onto its
    fold points between consecutive time columns 0..last.

    ``pole_low``/``pole_high`` (per column) say that the first/last grid row is a
    pole where the two sheets meet (a tool's tip, a sphere's pole): when a fold
    shrinks into the pole, the pole vertex stands in for the missing fold point."""
    ng = ids.shape[0]
    tris = []
    for top in (True, False):
        sel = folds["top"] == top
        by_col: dict[int, list[tuple[int, int]]] = {}
        for k in np.flatnonzero(sel):
            by_col.setdefault(int(folds["col"][k]), []).append(
                (int(folds["row"][k]), int(fold_ids[k])))
        pole = pole_high if top else pole_low

        def fold_in(j):
            got = by_col.get(j)
            if got:
                return got[0] if len(got) == 1 else None
            edge = ng - 1 if top else 0
            if pole is not None and pole[j] and ids[edge, j] >= 0:
                # the fold has shrunk into the pole: the pole closes the sheet
                return (ng - 1 if top else -1, int(ids[edge, j]))
            return None

        for j in range(last):
            fj, fk = fold_in(j), fold_in(j + 1)
            if fj is None or fk is None or (j not in by_col and j + 1 not in by_col):
                continue
            (rj, idj), (rk, idk) = fj, fk
            if top:
                m = min(rj, rk)
                left = list(ids[m:rj + 1, j]) + [idj]
                right = list(ids[m:rk + 1, j + 1]) + [idk]
            else:
                m = max(rj, rk) + 1
                left = list(ids[rj + 1:m + 1, j][::-1]) + [idj]
                right = list(ids[rk + 1:m + 1, j + 1][::-1]) + [idk]
            if min(left + right) < 0:
                continue
            new = _zip(left, right)
            tris += [t[::-1] for t in new] if not top else new
    return np.array(tris, np.int64).reshape(-1, 3)
