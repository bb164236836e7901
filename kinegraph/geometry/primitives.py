"""Primitive solids and flat shapes with resolution parameters.

Z is up. Closed solids are watertight and wound counter-clockwise seen from outside
(positive volume). Cylinders and cones stand on z = 0 and rise along +z; spheres and
tori are centred at the origin; discs and grids lie in z = 0 facing +z. Lengths are
in scene units, angles in radians.

Each builder takes ``uvs=True`` to give the mesh texture coordinates (off by default:
a closed surface's texture seam needs its own vertices, which would make the mesh
no longer watertight by vertex indices): a cuboid's faces each hold the whole
0..1 square; a sphere, cylinder, cone or torus has u around the z axis (0 → 1 from
+x counter-clockwise) and v along the profile (the latitude from the south pole,
the height, the tube angle) as :func:`~kinegraph.geometry.revolve.revolve`; a disc is
mapped flat (its bounding square → 0..1); a grid spans 0..1 over its rectangle.
"""

from __future__ import annotations

import math

import numpy as np

from kinegraph import validate
from kinegraph.errors import GeometryError
from kinegraph.geometry.mesh import MAX_LENGTH, Mesh
from kinegraph.geometry.revolve import check_flag, revolve
from kinegraph.geometry.surface_grid import check_triangles, grid_mesh
from kinegraph.geometry.uv_grid import uv_grid_mesh


def _length(value, what: str, func: str, allow_zero: bool = False) -> float:
    return validate.number(value, f"{func}: {what}", GeometryError, low=0.0, low_open=not allow_zero,
                           high=MAX_LENGTH, kind="length in scene units")


def _count(value, what: str, func: str, minimum: int) -> int:
    return validate.count(value, f"{func}: {what}", GeometryError, low=minimum)


# Cuboid corners: index bit 0 → x, bit 1 → y, bit 2 → z. Each face is a quad listed
# counter-clockwise seen from outside, then split along its first diagonal.
_CUBE_QUADS = np.array([
    [0, 2, 3, 1],   # z = 0, normal −z
    [4, 5, 7, 6],   # z = 1, normal +z
    [0, 1, 5, 4],   # y = 0, normal −y
    [2, 6, 7, 3],   # y = 1, normal +y
    [0, 4, 6, 2],   # x = 0, normal −x
    [1, 3, 7, 5],   # x = 1, normal +x
])


def cuboid(size=(1.0, 1.0, 1.0), center: bool = False, name: str = "cuboid",
           uvs: bool = False) -> Mesh:
    """A box of ``size`` (sx, sy, sz), or a cube of side ``size`` if one number.

    With ``center=False`` it spans [0, sx] × [0, sy] × [0, sz]; with ``center=True``
    it is centred at the origin. 8 vertices, 12 triangles; with ``uvs`` 24 vertices
    (4 per face), each face's corners at (0, 0), (1, 0), (1, 1), (0, 1) counter-clockwise
    seen from outside.
    """
    if isinstance(size, (int, float, np.number)) or (
            isinstance(size, np.ndarray) and size.ndim == 0):  # one number: a cube
        size = (_length(size, "size", "cuboid"),) * 3
    try:
        s = np.asarray(size, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        s = np.zeros(0)
    if s.shape != (3,):
        raise GeometryError(f"cuboid: size={size!r} has {s.size} values; give one number "
                            "or three (sx, sy, sz)")
    for axis, value in zip("xyz", s):
        _length(value, f"size {axis}", "cuboid")
    bits = np.arange(8)
    unit = np.stack([bits & 1, (bits >> 1) & 1, (bits >> 2) & 1], axis=1).astype(np.float64)
    vertices = unit * s - (s / 2 if check_flag(center, "center", "cuboid") else 0.0)
    q = _CUBE_QUADS
    if check_flag(uvs, "uvs", "cuboid"):
        corners = np.arange(24).reshape(6, 4)
        triangles = np.concatenate([corners[:, [0, 1, 2]], corners[:, [0, 2, 3]]])
        square = np.tile([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)], (6, 1))
        return Mesh(vertices[q.reshape(-1)], triangles, name=name, uvs=square)
    triangles = np.concatenate([q[:, [0, 1, 2]], q[:, [0, 2, 3]]])
    return Mesh(vertices, triangles, name=name)


def cylinder(radius: float = 1.0, height: float = 1.0, segments: int = 32,
             caps: bool = True, name: str = "cylinder", uvs: bool = False) -> Mesh:
    """A cylinder standing on z = 0 with its axis along +z.

    With ``caps`` it is a closed solid (volume → π r² h as segments grow); without,
    an open tube whose normals point away from the axis.
    """
    r = _length(radius, "radius", "cylinder")
    h = _length(height, "height", "cylinder")
    n = _count(segments, "segments", "cylinder", 3)
    caps = check_flag(caps, "caps", "cylinder")
    check_triangles(2 * n + (2 * n if caps else 0), f"cylinder: {n} segments")
    return revolve([(r, 0.0), (r, h)], segments=n, caps=caps, name=name, uvs=uvs)


def cone(radius: float = 1.0, height: float = 1.0, top_radius: float = 0.0,
         segments: int = 32, name: str = "cone", uvs: bool = False) -> Mesh:
    """A closed cone (``top_radius=0``) or truncated cone standing on z = 0.

    ``radius`` is at z = 0 and ``top_radius`` at z = height; either may be 0 (the
    apex is a single vertex closed by a fan), not both.
    """
    r0 = _length(radius, "radius", "cone", allow_zero=True)
    r1 = _length(top_radius, "top_radius", "cone", allow_zero=True)
    h = _length(height, "height", "cone")
    n = _count(segments, "segments", "cone", 3)
    check_triangles(4 * n, f"cone: {n} segments")
    if r0 == 0 and r1 == 0:
        raise GeometryError("cone: radius and top_radius are both 0; at least one must "
                            "be > 0")
    profile = [(0.0, 0.0), (r0, 0.0), (r1, h), (0.0, h)]
    return revolve(profile, segments=n, name=name, uvs=uvs)


def truncated_cone(radius: float = 1.0, height: float = 1.0, top_radius: float = 0.5,
                   segments: int = 32, name: str = "truncated_cone", uvs: bool = False) -> Mesh:
    """A frustum: :func:`cone` with a flat top of ``top_radius``."""
    return cone(radius, height, top_radius=top_radius, segments=segments, name=name, uvs=uvs)


def sphere(radius: float = 1.0, segments: int = 32, rings: int = 16,
           name: str = "sphere", uvs: bool = False) -> Mesh:
    """A UV sphere centred at the origin.

    ``segments`` meridians around z, ``rings`` bands from pole to pole. Each pole is
    one vertex closed by a fan. Inscribed: the volume approaches 4/3 π r³ from below.
    """
    r = _length(radius, "radius", "sphere")
    n = _count(segments, "segments", "sphere", 3)
    k = _count(rings, "rings", "sphere", 2)
    check_triangles(2 * n * (k - 1), f"sphere: {n} segments × {k} rings")
    phi = np.linspace(-math.pi / 2, math.pi / 2, k + 1)
    profile = np.stack([r * np.cos(phi), r * np.sin(phi)], axis=1)
    profile[[0, -1], 0] = 0.0   # the poles lie exactly on the axis
    return revolve(profile, segments=n, name=name, uvs=uvs)


def torus(major: float = 1.0, minor: float = 0.25, segments: int = 32,
          tube_segments: int = 16, name: str = "torus", uvs: bool = False) -> Mesh:
    """A ring torus about the z axis, centred at the origin.

    ``major`` is the distance from the centre to the tube's axis, ``minor`` the
    tube radius (< major). Volume → 2 π² R r².
    """
    big = _length(major, "major", "torus")
    small = _length(minor, "minor", "torus")
    if small >= big:
        raise GeometryError(f"torus: minor={minor!r} must be smaller than major={major!r} "
                            "(a ring torus; otherwise the tube crosses the axis)")
    n = _count(segments, "segments", "torus", 3)
    m = _count(tube_segments, "tube_segments", "torus", 3)
    check_triangles(2 * n * m, f"torus: {n} segments × {m} tube_segments")
    uvs = check_flag(uvs, "uvs", "torus")
    # with uvs the seams get a second row of vertices, at u = 1 and v = 1
    u = 2 * math.pi * np.arange(n + uvs) / n
    v = 2 * math.pi * np.arange(m + uvs) / m
    uu, vv = np.meshgrid(u, v, indexing="ij")
    ring = big + small * np.cos(vv)
    points = np.stack([ring * np.cos(uu), ring * np.sin(uu), small * np.sin(vv)], axis=-1)
    # ∂P/∂u × ∂P/∂v points away from the tube's axis: outward already.
    if uvs:
        return uv_grid_mesh(points, np.arange(n + 1) / n, np.arange(m + 1) / m, name=name)
    return grid_mesh(points, closed_u=True, closed_v=True, name=name)


def disc(radius: float = 1.0, segments: int = 32, inner_radius: float = 0.0,
         name: str = "disc", uvs: bool = False) -> Mesh:
    """A flat disc (or an annulus when ``inner_radius`` > 0) in z = 0, facing +z.

    ``uvs``: mapped flat, (x, y) / (2 radius) + 0.5, so the disc fills the image's
    inscribed circle."""
    r = _length(radius, "radius", "disc")
    ri = _length(inner_radius, "inner_radius", "disc", allow_zero=True)
    n = _count(segments, "segments", "disc", 3)
    if ri >= r:
        raise GeometryError(f"disc: inner_radius={inner_radius!r} must be smaller than "
                            f"radius={radius!r}")
    check_triangles(n if ri == 0 else 2 * n, f"disc: {n} segments")
    t = 2 * math.pi * np.arange(n) / n
    ring = np.stack([np.cos(t), np.sin(t), np.zeros(n)], axis=1)
    k = np.arange(n)
    k1 = (k + 1) % n
    if ri == 0:
        vertices = np.vstack([[0.0, 0.0, 0.0], r * ring])
        triangles = np.stack([np.zeros(n, int), k + 1, k1 + 1], axis=1)
    else:
        vertices = np.vstack([ri * ring, r * ring])       # inner 0..n−1, outer n..2n−1
        triangles = np.concatenate([np.stack([k, k + n, k1 + n], 1),
                                    np.stack([k, k1 + n, k1], 1)])
    uv = vertices[:, :2] / (2 * r) + 0.5 if check_flag(uvs, "uvs", "disc") else None
    return Mesh(vertices, triangles, name=name, uvs=uv)


def grid(size_x: float = 1.0, size_y: float = 1.0, nx: int = 1, ny: int = 1,
         name: str = "grid", uvs: bool = False) -> Mesh:
    """A flat rectangle in z = 0, centred at the origin, facing +z, split into
    ``nx`` × ``ny`` cells of two triangles each (a ground plane). ``uvs``: (0, 0) at
    the (−x, −y) corner to (1, 1) at the (+x, +y) one."""
    sx = _length(size_x, "size_x", "grid")
    sy = _length(size_y, "size_y", "grid")
    cx = _count(nx, "nx", "grid", 1)
    cy = _count(ny, "ny", "grid", 1)
    check_triangles(2 * cx * cy, f"grid: {cx} × {cy} cells")
    x = np.linspace(-sx / 2, sx / 2, cx + 1)
    y = np.linspace(-sy / 2, sy / 2, cy + 1)
    xx, yy = np.meshgrid(x, y, indexing="ij")
    points = np.stack([xx, yy, np.zeros_like(xx)], axis=-1)
    if check_flag(uvs, "uvs", "grid"):
        return uv_grid_mesh(points, np.linspace(0, 1, cx + 1), np.linspace(0, 1, cy + 1),
                            name=name)
    return grid_mesh(points, name=name)     # ∂/∂x × ∂/∂y = +z
