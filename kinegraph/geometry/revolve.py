"""Volume sweeping: a drawn profile revolved about the z axis (Puppet Theater).

The profile is a polyline of (radius, height) points in the half-plane right of the
axis. Revolving it gives a surface of revolution; where the profile touches the
axis the surface closes with a fan around one vertex (no degenerate triangles).
"""

from __future__ import annotations

import math

import numpy as np

from kinegraph import validate
from kinegraph.errors import GeometryError
from kinegraph.geometry.mesh import MAX_LENGTH, Mesh
from kinegraph.geometry.surface_grid import check_triangles, compact, grid_index
from kinegraph.geometry.triangulate import check_simple, triangulate_polygon
from kinegraph.geometry.uv_grid import arc_fractions, uv_grid_parts

TAU = 2.0 * math.pi


def _fmt(point) -> str:
    return "(" + ", ".join(f"{float(c):g}" for c in point) + ")"


def check_flag(value, what: str, func: str) -> bool:
    """A yes/no argument (``caps``, ``center``): a bool, or 0 or 1; else a GeometryError
    naming it."""
    if isinstance(value, (bool, np.bool_)) or (isinstance(value, (int, np.integer))
                                               and value in (0, 1)):
        return bool(value)
    raise GeometryError(f"{func}: {what} = {value!r}: expected True or False")


def check_profile(profile, what: str = "profile") -> np.ndarray:
    """The profile as an (n, 2) float array, or a GeometryError naming the bad point."""
    try:
        p = np.asarray(profile, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise GeometryError(f"{what}: cannot read it as (radius, height) points ({exc}); "
                            "give a list like [(0, 0), (1, 0), (1, 2), (0, 2)]") from None
    if p.ndim != 2 or p.shape[1] != 2:
        raise GeometryError(f"{what}: has shape {p.shape}; expected a list of "
                            "(radius, height) points, shape (n, 2)")
    if len(p) < 2:
        raise GeometryError(f"{what}: has {len(p)} point(s); a profile needs at least 2")
    bad = np.flatnonzero(~np.isfinite(p).all(axis=1))
    if len(bad):
        i = int(bad[0])
        raise GeometryError(f"{what}: point {i} {_fmt(p[i])} is not finite; "
                            "radius and height must be real numbers")
    far = np.flatnonzero(np.abs(p).max(axis=1) > MAX_LENGTH)
    if len(far):
        i = int(far[0])
        raise GeometryError(f"{what}: point {i} {_fmt(p[i])} is too far out; radius and "
                            f"height must lie within ±{MAX_LENGTH:g} scene units")
    return p


def pappus_moment(points: np.ndarray) -> float:
    """∬ r dr dz over the closed polygon (r, z) points: signed, positive if
    counter-clockwise. 2π times it is the volume of the revolved region."""
    r, z = points[:, 0], points[:, 1]
    r1, z1 = np.roll(r, -1), np.roll(z, -1)
    return float(np.sum((r * z1 - r1 * z) * (r + r1)) / 6.0)


def _cap_triangles(p: np.ndarray) -> np.ndarray:
    """Triangles (indices into ``p``) of the planar face bounded by the closed outline.

    Where the outline touches itself on the axis (a profile pinched onto the axis in
    the middle: that point lies on the outline's own edge along the axis), the face
    is several regions meeting at that point; each is triangulated on its own, so no
    zero-area sliver runs along the axis (it would leave the solid open there).
    """
    pieces, todo = [], [list(range(len(p)))]
    while todo:
        cycle = todo.pop()
        split = _axis_touch(p, cycle)
        if split is None:
            if len(cycle) >= 3:
                local = triangulate_polygon(p[cycle], "profile (as a cap outline)")
                pieces.append(np.asarray(cycle)[local])
            continue
        i, j = split        # cycle[j] lies inside the axis edge cycle[i] → cycle[i + 1]
        n = len(cycle)
        # The two loops: j … i (closed along i → j) and i + 1 … j (closed along j → i + 1).
        todo.append([cycle[(j + k) % n] for k in range((i - j) % n + 1)])
        todo.append([cycle[(i + 1 + k) % n] for k in range((j - i - 1) % n + 1)])
    return np.concatenate(pieces)


def _axis_touch(p: np.ndarray, cycle: list[int]):
    """(i, j): positions in ``cycle`` where vertex j lies strictly inside the axis edge
    from i to i + 1, or None."""
    n = len(cycle)
    on_axis = [k for k in range(n) if p[cycle[k], 0] == 0.0]
    for i in on_axis:
        a, b = p[cycle[i], 1], p[cycle[(i + 1) % n], 1]
        if p[cycle[(i + 1) % n], 0] != 0.0:
            continue
        lo, hi = min(a, b), max(a, b)
        for j in on_axis:
            if j != i and j != (i + 1) % n and lo < p[cycle[j], 1] < hi:
                return i, j
    return None


def revolve(profile, segments: int = 24, angle: float = TAU, caps: bool = False,
            name: str = "revolution", uvs: bool = False) -> Mesh:
    """Revolve a (radius, height) polyline about the z axis.

    Parameters
    ----------
    profile:
        (n, 2) points (radius ≥ 0, height), scene units, n ≥ 2. Consecutive repeated
        points are ignored. If the last point equals the first, the profile is a
        closed loop (a torus-like ring).
    segments:
        Number of angular steps (≥ 3 for a full turn, ≥ 1 for a partial one).
    angle:
        Angle swept, radians, in (0, 2π]. A full turn shares the seam vertices, so a
        profile that starts and ends on the axis gives a watertight solid.
    caps:
        Close the solid: the profile's open ends are joined to the axis (giving
        flat discs at those heights), and a partial turn gets its two planar
        profile faces (ear-clipped, so non-convex profiles work).
    uvs:
        Give the mesh texture coordinates: u runs 0 → 1 with the angle over the
        swept angle, v 0 → 1 with the arc length along the profile (as drawn, after
        the axis points ``caps`` adds); the two profile faces of a partial turn are
        mapped flat from the profile's bounding box (u along the radius, v up). The
        seam of a full turn (and of a closed profile) then has two rows of vertices,
        at u = 0 and u = 1, so the mesh is no longer watertight by vertex indices
        (its volume and area are unchanged).

    Orientation is outward whichever way the profile is drawn: the profile is
    reversed when needed so that, closed along the axis, it runs counter-clockwise
    in the (radius, height) plane; normals then point to the right of its
    direction. (A profile enclosing no area, such as a flat disc, keeps its drawn
    direction.)
    """
    p = check_profile(profile)
    scale = max(float(np.abs(p).max()), 1e-300)
    tol = 1e-12 * scale
    # Rounding (r·cos(π/2) and the like) may leave radii of −1e−17: that is the axis.
    neg = np.flatnonzero(p[:, 0] < -tol)
    if len(neg):
        i = int(neg[0])
        raise GeometryError(f"profile: point {i} {_fmt(p[i])} has negative radius "
                            f"{p[i, 0]:g}; radii must be ≥ 0 (the profile lies right of the "
                            "z axis)")
    try:
        angle = float(angle)
    except (TypeError, ValueError, OverflowError):
        raise GeometryError(f"revolve: angle={angle!r} is not a number; give radians "
                            "in (0, 2π]") from None
    if not (math.isfinite(angle) and 0 < angle <= TAU * (1 + 1e-12)):
        raise GeometryError(f"revolve: angle={angle:g} rad is outside (0, 2π]; give the "
                            "swept angle in radians, e.g. math.pi for half a turn")
    full = angle >= TAU * (1 - 1e-12)
    caps = check_flag(caps, "caps", "revolve")
    uvs = check_flag(uvs, "uvs", "revolve")
    segments = validate.count(segments, f"revolve: segments for {'a full' if full else 'a partial'} turn",
                              GeometryError, low=3 if full else 1)

    p = p.copy()
    p[p[:, 0] <= tol, 0] = 0.0      # snap near-axis points onto the axis exactly
    keep = np.ones(len(p), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(p, axis=0), axis=1) > tol
    p = p[keep]
    loop = len(p) >= 4 and np.linalg.norm(p[0] - p[-1]) <= tol
    if loop:
        p = p[:-1]
    if len(p) < 2:
        raise GeometryError("profile: all its points coincide; give at least 2 distinct "
                            "(radius, height) points")
    if np.all(p[:, 0] == 0.0):
        raise GeometryError("profile: every point lies on the axis (radius 0); nothing "
                            "to revolve — give points with radius > 0")

    if caps and not loop:
        # Join open ends to the axis so that the revolved region is closed.
        if p[-1, 0] > 0:
            p = np.vstack([p, [0.0, p[-1, 1]]])
        if p[0, 0] > 0:
            p = np.vstack([[0.0, p[0, 1]], p])
    closed_region = loop or (p[0, 0] == 0 and p[-1, 0] == 0)
    if closed_region:
        moment = pappus_moment(p)
    else:
        # Close through the axis only to measure which side is "inside".
        moment = pappus_moment(np.vstack([p, [[0.0, p[-1, 1]], [0.0, p[0, 1]]]]))

    # before the (profile × segments) grid is made: two triangles a quad, and the
    # two profile faces of a partial turn with caps
    check_triangles(2 * (len(p) - 1 + loop) * segments + (2 * len(p) if caps and not full else 0),
                    f"revolve: {len(p)} profile points × {segments} segments")
    if uvs:
        return _revolve_uv(p, segments, angle, loop, moment >= 0, caps and not full, tol, name)
    count = segments if full else segments + 1
    theta = angle * np.arange(count) / segments
    cos, sin = np.cos(theta), np.sin(theta)
    grid = np.empty((len(p), count, 3))
    grid[..., 0] = p[:, :1] * cos
    grid[..., 1] = p[:, :1] * sin
    grid[..., 2] = p[:, 1:2]
    index, tris = grid_index(grid, closed_u=loop, closed_v=full, tol=tol * 10)
    # The grid winds as ∂P/∂profile × ∂P/∂angle, which is the left of the profile's
    # direction; outward is its right for a counter-clockwise profile.
    if moment >= 0:
        tris = tris[:, ::-1]

    parts = [tris]
    if caps and not full:
        check_simple(p, "profile (as a cap outline)")
        cap = _cap_triangles(p)
        # At θ = 0 the (r, z) plane is the (x, z) plane, whose counter-clockwise
        # normal is −y: outward for the start face. The end face faces the other way.
        parts.append(index[:, 0][cap])
        parts.append(index[:, -1][cap][:, ::-1])
    vertices, triangles, _ = compact(grid.reshape(-1, 3), np.concatenate(parts))
    if len(triangles) == 0:
        raise GeometryError("profile: revolving it gives no surface; give points with "
                            "radius > 0 that are not all on one horizontal line through "
                            "the axis")
    return Mesh(vertices, triangles, name=name)


def _revolve_uv(p: np.ndarray, segments: int, angle: float, loop: bool, reverse: bool,
                end_faces: bool, tol: float, name: str) -> Mesh:
    """:func:`revolve` with texture coordinates: the grid is cut open along its seams
    (an extra angle column at u = 1, and for a loop an extra profile row at v = 1)."""
    rows = np.vstack([p, p[:1]]) if loop else p
    theta = angle * np.arange(segments + 1) / segments
    grid = np.empty((len(rows), segments + 1, 3))
    grid[..., 0] = rows[:, :1] * np.cos(theta)
    grid[..., 1] = rows[:, :1] * np.sin(theta)
    grid[..., 2] = rows[:, 1:2]
    vertices, tris, uv, index = uv_grid_parts(grid, arc_fractions(rows), theta / angle,
                                              swap=True, tol=tol * 10)
    if reverse:
        tris = tris[:, ::-1]
    parts_v, parts_t, parts_uv = [vertices], [tris], [uv]
    if end_faces:
        check_simple(p, "profile (as a cap outline)")
        cap = _cap_triangles(p)
        lo, size = p.min(axis=0), np.ptp(p, axis=0)
        flat_uv = (p - lo) / np.where(size > 0, size, 1.0)
        n = len(vertices)
        for k, (column, tri) in enumerate(((0, cap), (segments, cap[:, ::-1]))):
            parts_v.append(grid[: len(p), column])
            parts_t.append(tri + n + k * len(p))
            parts_uv.append(flat_uv)
    all_v, all_uv = np.concatenate(parts_v), np.concatenate(parts_uv)
    all_t = np.concatenate(parts_t)
    if len(all_t) == 0:
        raise GeometryError("profile: revolving it gives no surface; give points with "
                            "radius > 0 that are not all on one horizontal line through "
                            "the axis")
    used, inverse = np.unique(all_t, return_inverse=True)
    return Mesh(all_v[used], inverse.reshape(-1, 3), name=name, uvs=all_uv[used])
