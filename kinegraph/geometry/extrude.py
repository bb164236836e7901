"""Extrusion of a 2D outline along +z, and sweeps of a profile along a 3D path.

Sweeps orient the profile with rotation-minimizing frames computed by the double
reflection method (Wang, Jüttler, Zheng, Liu 2008, "Computation of rotation
minimizing frames"), so the tube does not twist around its path the way Frenet
frames do at inflections.
"""

from __future__ import annotations

import math

import numpy as np

from kinegraph import validate
from kinegraph.errors import GeometryError
from kinegraph.geometry.mesh import Mesh
from kinegraph.geometry.revolve import check_flag
from kinegraph.geometry.surface_grid import check_triangles, compact, grid_index
from kinegraph.geometry.triangulate import check_simple, signed_area, triangulate_polygon
from kinegraph.geometry.uv_grid import arc_fractions, close_grid, uv_grid_parts
from kinegraph.vectors import unit_rows


def _points(values, dim: int, what: str, minimum: int) -> np.ndarray:
    p = validate.points(values, what, GeometryError, dim=dim)
    # Repeated consecutive points (a double click) would only make degenerate faces.
    keep = np.ones(len(p), dtype=bool)
    if len(p) > 1:
        scale = max(float(np.abs(p).max()), 1e-300)
        keep[1:] = np.linalg.norm(np.diff(p, axis=0), axis=1) > 1e-12 * scale
    p = p[keep]
    if len(p) < minimum:
        raise GeometryError(f"{what}: has {len(p)} distinct point(s); it needs at least "
                            f"{minimum}")
    return p


def _outline(polygon, what: str) -> np.ndarray:
    """A closed 2D outline without the repeated closing point, counter-clockwise."""
    p = _points(polygon, 2, what, 3)
    scale = max(float(np.abs(p).max()), 1e-300)
    if len(p) > 3 and np.linalg.norm(p[0] - p[-1]) <= 1e-12 * scale:
        p = p[:-1]
    check_simple(p, what)
    area = signed_area(p)
    if abs(area) <= 1e-14 * float(np.ptp(p, axis=0).max()) ** 2:
        raise GeometryError(f"{what}: encloses no area (its points are collinear); give an "
                            "outline around a region")
    return p if area > 0 else p[::-1]


def extrude(polygon, height: float = 1.0, name: str = "extrusion", uvs: bool = False) -> Mesh:
    """A closed prism: the (x, y) outline ``polygon`` raised from z = 0 to z = height.

    The outline may be non-convex and given in either winding (it is turned
    counter-clockwise); the caps are ear-clipped. ``height`` > 0, scene units.

    With ``uvs`` the mesh carries texture coordinates: the caps mapped flat from the
    outline's bounding box (x → u, y → v), the sides u = arc length around the
    (counter-clockwise) outline from its first point, 0 → 1, and v = z / height. The
    caps and sides then have vertices of their own (not watertight by vertex indices).
    """
    h = validate.positive(height, "extrude: height", GeometryError, kind="length in scene units")
    p = _points(polygon, 2, "extrude polygon", 3)
    # 2n side triangles and 2(n − 2) in the caps, whose ear clipping takes time n²:
    # checked before the outline is
    check_triangles(4 * len(p), f"extrude: a polygon of {len(p)} points")
    p = _outline(p, "extrude polygon")
    n = len(p)
    bottom = np.column_stack([p, np.zeros(n)])
    top = np.column_stack([p, np.full(n, h)])
    k = np.arange(n)
    k1 = (k + 1) % n
    # Side quad (b_k, b_k+1, t_k+1, t_k): for a counter-clockwise outline its normal
    # (edge × z) points out of the region.
    sides = np.concatenate([np.stack([k, k1, k1 + n], 1), np.stack([k, k1 + n, k + n], 1)])
    cap = triangulate_polygon(p, "extrude polygon")
    if check_flag(uvs, "uvs", "extrude"):
        return _extrude_uv(p, bottom, top, cap, h, name)
    triangles = np.concatenate([sides, cap[:, ::-1], cap + n])
    return Mesh(np.vstack([bottom, top]), triangles, name=name)


def _extrude_uv(p, bottom, top, cap, h: float, name: str) -> Mesh:
    """:func:`extrude` with texture coordinates: sides (n + 1 columns, the first point
    repeated at u = 1) then the bottom and top caps, each with vertices of its own."""
    n = len(p)
    ring = np.vstack([p, p[:1]])
    u = arc_fractions(ring)
    k = np.arange(n)
    side_v = np.vstack([np.column_stack([ring, np.zeros(n + 1)]),
                        np.column_stack([ring, np.full(n + 1, h)])])
    side_uv = np.vstack([np.column_stack([u, np.zeros(n + 1)]),
                         np.column_stack([u, np.ones(n + 1)])])
    m = n + 1
    sides = np.concatenate([np.stack([k, k + 1, k + 1 + m], 1), np.stack([k, k + 1 + m, k + m], 1)])
    lo, size = p.min(axis=0), np.ptp(p, axis=0)
    flat = (p - lo) / np.where(size > 0, size, 1.0)
    base = 2 * m
    triangles = np.concatenate([sides, cap[:, ::-1] + base, cap + base + n])
    return Mesh(np.vstack([side_v, bottom, top]), triangles, name=name,
                uvs=np.vstack([side_uv, flat, flat]))


def _tangents(x: np.ndarray, closed: bool) -> np.ndarray:
    """Unit tangents at polyline points: the mean of the adjacent edge directions."""
    edges = unit_rows(np.diff(x, axis=0) if not closed else np.roll(x, -1, axis=0) - x)
    if closed:
        t = edges + np.roll(edges, 1, axis=0)
    else:
        t = np.empty_like(x)
        t[0], t[-1] = edges[0], edges[-1]
        t[1:-1] = edges[1:] + edges[:-1]
    # A cusp (the path turns back on itself) cancels the mean; use the edge then.
    length = np.linalg.norm(t, axis=1)
    fallback = edges if closed else np.vstack([edges, edges[-1:]])
    t[length < 1e-12] = fallback[length < 1e-12]
    return unit_rows(t)


def rotation_minimizing_frames(points, up=None, closed: bool = False):
    """Tangents, normals and binormals (each (K, 3)) along a polyline.

    The double reflection method: the normal at point i+1 is the normal at i
    reflected in the bisector plane of the chord, then in the plane that carries the
    reflected tangent onto the true one. ``up`` picks the first normal (projected
    perpendicular to the first tangent); by default the axis least aligned with it.
    For a ``closed`` path the leftover twist after one loop is spread evenly, so the
    frames meet at the seam.
    """
    x = np.asarray(points, dtype=np.float64)
    t = _tangents(x, closed)
    if up is None:
        up = np.eye(3)[np.argmin(np.abs(t[0]))]
    up = np.asarray(up, dtype=np.float64)
    r0 = up - np.dot(up, t[0]) * t[0]
    if np.linalg.norm(r0) < 1e-9 * max(np.linalg.norm(up), 1e-300):
        raise GeometryError(f"sweep: up={up.tolist()} is parallel to the path's start "
                            "direction; give an up vector across the path")
    k = len(x)
    steps = k if closed else k - 1
    r = np.empty((k + 1, 3))
    r[0] = r0 / np.linalg.norm(r0)
    xs = np.vstack([x, x[:1]]) if closed else x
    ts = np.vstack([t, t[:1]]) if closed else t
    # Sequential by nature (each frame comes from the previous); a few float ops/step.
    for i in range(steps):
        v1 = xs[i + 1] - xs[i]
        c1 = v1 @ v1
        r_l = r[i] - (2.0 / c1) * (v1 @ r[i]) * v1
        t_l = ts[i] - (2.0 / c1) * (v1 @ ts[i]) * v1
        v2 = ts[i + 1] - t_l
        c2 = v2 @ v2
        r[i + 1] = r_l if c2 < 1e-30 else r_l - (2.0 / c2) * (v2 @ r_l) * v2
    if closed:
        # Holonomy: after the loop r[k] differs from r[0] by a rotation about t[0].
        s0 = np.cross(t[0], r[0])
        twist = math.atan2(r[k] @ s0, r[k] @ r[0])
        angles = -twist * np.arange(k) / k
        ri = r[:k]
        si = np.cross(t, ri)
        r = np.cos(angles)[:, None] * ri + np.sin(angles)[:, None] * si
    else:
        r = r[:k]
    r = unit_rows(r - np.einsum("ij,ij->i", r, t)[:, None] * t)
    return t, r, np.cross(t, r)


def _sample_path(path, samples: int, domain) -> np.ndarray:
    if callable(path):
        if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 2:
            raise GeometryError(f"sweep: samples={samples!r} is not valid; give an integer ≥ 2 "
                                "(points taken along the curve)")
        # each sample is at least a row of 2 triangles: checked before any is made
        check_triangles(2 * int(samples), f"sweep: {int(samples)} samples")
        u = np.linspace(float(domain[0]), float(domain[1]), int(samples))
        try:
            pts = np.asarray(path(u), dtype=np.float64)
        except Exception as exc:  # the user's curve failed; say so at the boundary
            raise GeometryError(f"sweep: the path curve failed when called on {samples} "
                                f"parameters in {tuple(domain)}: {exc}") from None
        if pts.shape != (len(u), 3):
            raise GeometryError(f"sweep: the path curve returned shape {pts.shape} for "
                                f"{len(u)} parameters; expected ({len(u)}, 3) points")
        return pts
    return path


def sweep(profile, path, closed_profile: bool = True, caps: bool = True,
          samples: int = 64, domain=(0.0, 1.0), up=None, name: str = "sweep",
          uvs: bool = False) -> Mesh:
    """A 2D ``profile`` carried along a 3D ``path`` without twisting.

    Parameters
    ----------
    profile:
        (P, 2) points of the cross-section; its x axis follows the frame normal
        and its y axis the binormal (see :func:`rotation_minimizing_frames`).
    path:
        (K, 3) points, or a callable curve ``c(u_array) -> (K, 3)`` sampled at
        ``samples`` parameters evenly spread over ``domain``. A path whose last point
        equals its first is closed: the tube wraps round and needs no caps.
    closed_profile:
        Join the profile's last point to its first (a tube); otherwise the profile
        is an open polyline (a ribbon or a trough) and no caps are made.
    caps:
        Close the ends of an open path with the ear-clipped profile (closed profiles
        only), giving a watertight solid.
    up:
        Optional vector fixing the first frame's normal.

    uvs:
        Give the mesh texture coordinates: u = arc length around the profile from
        its first point, 0 → 1, v = arc length along the path, 0 → 1; the caps are
        mapped flat from the profile's bounding box. Seams (a closed profile's, a
        closed path's) then have two rows of vertices, at 0 and at 1.

    A closed profile is turned counter-clockwise so normals point out of the tube;
    an open profile's normals point to the right of its drawing direction.
    """
    x = _points(_sample_path(path, samples, domain), 3, "sweep path", 2)
    scale = max(float(np.abs(x).max()), 1e-300)
    closed_path = len(x) > 3 and np.linalg.norm(x[0] - x[-1]) <= 1e-9 * scale
    if closed_path:
        x = x[:-1]
    if closed_profile:
        prof = _outline(profile, "sweep profile")
    else:
        prof = _points(profile, 2, "sweep profile", 2)
    check_triangles(2 * len(x) * len(prof) + 2 * len(prof),
                    f"sweep: {len(x)} path points × {len(prof)} profile points")
    t, r, s = rotation_minimizing_frames(x, up=up, closed=closed_path)
    grid = (x[:, None, :] + prof[None, :, 0:1] * r[:, None, :]
            + prof[None, :, 1:2] * s[:, None, :])
    if check_flag(uvs, "uvs", "sweep"):
        return _sweep_uv(grid, x, prof, closed_path, closed_profile, caps, name)
    index, tris = grid_index(grid, closed_u=closed_path, closed_v=closed_profile)
    # ∂P/∂path × ∂P/∂profile points to the left of the profile direction (into a
    # counter-clockwise tube); outward is the reverse winding.
    parts = [tris[:, ::-1]]
    if closed_profile and caps and not closed_path:
        cap = triangulate_polygon(prof, "sweep profile")
        # Counter-clockwise in (normal, binormal) faces +tangent: right for the end.
        parts += [index[0][cap][:, ::-1], index[-1][cap]]
    vertices, triangles, _ = compact(grid.reshape(-1, 3), np.concatenate(parts))
    return Mesh(vertices, triangles, name=name)


def _sweep_uv(grid, x, prof, closed_path: bool, closed_profile: bool, caps: bool,
              name: str) -> Mesh:
    """:func:`sweep` with texture coordinates: the grid cut open along its seams."""
    full = close_grid(grid, closed_path, closed_profile)
    along = arc_fractions(np.vstack([x, x[:1]]) if closed_path else x)
    around = arc_fractions(np.vstack([prof, prof[:1]]) if closed_profile else prof)
    vertices, tris, uv, index = uv_grid_parts(full, along, around, swap=True)
    parts_v, parts_t, parts_uv = [vertices], [tris[:, ::-1]], [uv]
    if closed_profile and caps and not closed_path:
        cap = triangulate_polygon(prof, "sweep profile")
        lo, size = prof.min(axis=0), np.ptp(prof, axis=0)
        flat = (prof - lo) / np.where(size > 0, size, 1.0)
        n = len(vertices)
        for k, (row, tri) in enumerate(((0, cap[:, ::-1]), (-1, cap))):
            parts_v.append(grid[row])
            parts_t.append(tri + n + k * len(prof))
            parts_uv.append(flat)
    all_v, all_t, all_uv = (np.concatenate(parts_v), np.concatenate(parts_t),
                            np.concatenate(parts_uv))
    used, inverse = np.unique(all_t, return_inverse=True)
    return Mesh(all_v[used], inverse.reshape(-1, 3), name=name, uvs=all_uv[used])
