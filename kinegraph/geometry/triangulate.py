"""Triangulation of simple planar polygons by ear clipping.

Used wherever a flat face has to become triangles: the caps of extrusions, sweeps
and partial revolutions, and the n-gons of typed polyhedra. Works for non-convex
polygons given in either winding; the triangles come back counter-clockwise in the
polygon's plane (positive area), indexed into the input points.
"""

from __future__ import annotations

import numpy as np

from kinegraph.errors import GeometryError


def signed_area(points) -> float:
    """Signed area of a closed 2D polygon (square units); positive when counter-clockwise."""
    p = np.asarray(points, dtype=np.float64)
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _cross(o, a, b) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def check_simple(points, what: str = "polygon") -> None:
    """Raise GeometryError if two non-adjacent edges of the closed polygon cross.

    A self-crossing outline has no inside, so neither ear clipping nor the
    orientation test can give it a meaning; better to say which edges cross.
    """
    p = np.asarray(points, dtype=np.float64)
    n = len(p)
    if n < 4:
        return
    a, b = p, np.roll(p, -1, axis=0)
    d = b - a
    scale = max(float(np.abs(p).max()), 1e-300)
    eps = 1e-12 * scale * scale
    # Compare edges in row blocks so that memory stays O(block · n).
    block = max(1, 500_000 // n)
    j = np.arange(n)
    for start in range(0, n, block):
        i = np.arange(start, min(n, start + block))[:, None]
        ai, di = a[i[:, 0]][:, None, :], d[i[:, 0]][:, None, :]
        aj, dj = a[None, :, :], d[None, :, :]
        # orientation of the ends of edge j relative to edge i, and vice versa
        o1 = di[..., 0] * (aj[..., 1] - ai[..., 1]) - di[..., 1] * (aj[..., 0] - ai[..., 0])
        o2 = di[..., 0] * (aj[..., 1] + dj[..., 1] - ai[..., 1]) \
            - di[..., 1] * (aj[..., 0] + dj[..., 0] - ai[..., 0])
        o3 = dj[..., 0] * (ai[..., 1] - aj[..., 1]) - dj[..., 1] * (ai[..., 0] - aj[..., 0])
        o4 = dj[..., 0] * (ai[..., 1] + di[..., 1] - aj[..., 1]) \
            - dj[..., 1] * (ai[..., 0] + di[..., 0] - aj[..., 0])
        crossing = (o1 * o2 < -eps) & (o3 * o4 < -eps)
        # adjacent edges share an end and may touch there; only count j > i once
        adjacent = (j[None, :] == i) | (j[None, :] == (i + 1) % n) | (j[None, :] == (i - 1) % n)
        crossing &= ~adjacent & (j[None, :] > i)
        if crossing.any():
            ii, jj = np.argwhere(crossing)[0]
            ii += start
            raise GeometryError(
                f"{what}: edge {ii}–{(ii + 1) % n} crosses edge {jj}–{(jj + 1) % n}; "
                "the outline must be a simple polygon (no self-intersections)")


def triangulate_polygon(points, what: str = "polygon") -> np.ndarray:
    """Triangles (n−2, 3) covering a simple 2D polygon, by ear clipping.

    ``points`` is an (n, 2) array of the outline, not repeated at the end, in
    either winding. Returned indices refer to ``points``; each triangle is
    counter-clockwise (positive area). A convex polygon is fanned from its first
    vertex. A zero-area outline raises :class:`GeometryError`.
    """
    p = np.asarray(points, dtype=np.float64)
    n = len(p)
    if p.ndim != 2 or p.shape[1] != 2:
        raise GeometryError(f"{what}: points have shape {p.shape}; expected (n, 2)")
    if n < 3:
        raise GeometryError(f"{what}: has {n} points; a polygon needs at least 3")
    area = signed_area(p)
    scale = float(np.ptp(p, axis=0).max())
    if not np.isfinite(area) or abs(area) <= 1e-14 * scale * scale:
        raise GeometryError(f"{what}: its {n} points enclose no area (collinear or "
                            "coincident); give an outline that encloses a region")
    order = np.arange(n) if area > 0 else np.arange(n)[::-1]
    q = p[order]
    eps = 1e-14 * scale * scale

    corner = np.array([_cross(q[k - 1], q[k], q[(k + 1) % n]) for k in range(n)])
    if np.all(corner > eps):
        # Convex: a fan from vertex 0 is valid and keeps triangles in outline order.
        k = np.arange(1, n - 1)
        tris = np.stack([np.zeros_like(k), k, k + 1], axis=1)
        return order[tris]

    prev = np.roll(np.arange(n), 1)
    nxt = np.roll(np.arange(n), -1)
    reflex = corner <= eps        # only reflex (or flat) corners can lie inside an ear
    alive = np.ones(n, dtype=bool)
    tris = []
    remaining = n
    k = 0
    misses = 0
    while remaining > 3:
        a, c = prev[k], nxt[k]
        ear = False
        if corner[k] > eps:
            cand = np.flatnonzero(reflex & alive)
            cand = cand[(cand != a) & (cand != k) & (cand != c)]
            if len(cand) == 0:
                ear = True
            else:
                pa, pb, pc, r = q[a], q[k], q[c], q[cand]
                # r inside or on the triangle (a, k, c) blocks this ear
                s1 = (pb[0] - pa[0]) * (r[:, 1] - pa[1]) - (pb[1] - pa[1]) * (r[:, 0] - pa[0])
                s2 = (pc[0] - pb[0]) * (r[:, 1] - pb[1]) - (pc[1] - pb[1]) * (r[:, 0] - pb[0])
                s3 = (pa[0] - pc[0]) * (r[:, 1] - pc[1]) - (pa[1] - pc[1]) * (r[:, 0] - pc[0])
                ear = not np.any((s1 >= -eps) & (s2 >= -eps) & (s3 >= -eps))
        if not ear:
            misses += 1
            if misses <= remaining:
                k = c
                continue
            # No clean ear (the outline touches itself or is numerically flat):
            # clip the most convex corner so we always return n − 2 triangles.
            live = np.flatnonzero(alive)
            k = int(live[np.argmax(corner[live])])
            a, c = prev[k], nxt[k]
        tris.append((a, k, c))
        alive[k] = False
        nxt[a], prev[c] = c, a
        remaining -= 1
        misses = 0
        for m in (a, c):
            corner[m] = _cross(q[prev[m]], q[m], q[nxt[m]])
            reflex[m] = corner[m] <= eps
        k = a
    live = np.flatnonzero(alive)
    a = live[0]
    tris.append((a, nxt[a], nxt[nxt[a]]))
    return order[np.asarray(tris, dtype=np.int64)]
