"""Shadow maps, the model both backends share.

A light that casts (a :class:`~kinegraph.scene.DirectionalLight` or
:class:`~kinegraph.scene.SpotLight` with ``cast_shadows``) gets a square depth map of
:data:`MAP_SIZE` texels, rendered from the light with the same rasterization rules
as the picture (pixel centres, top-left rule), holding OpenGL's window depth in
[0, 1]. Its frustum is fitted to the bounding sphere (centre c, radius r) of every
drawn object:

* directional: an orthographic box of half-width r about the axis through c along
  the light's direction, depths from 0.5 r to 3.5 r from an eye at c − 2 r·d;
* spot: a perspective frustum from the light's position along its direction with a
  half-angle of the cone's (at most :data:`MAX_SPOT_HALF_ANGLE`), near and far
  planes around the sphere.

Casters are the opaque objects whose node casts (``Node.cast_shadows``, default
True); translucent objects cast none. A surface point P receiving from such a light
(``Node.receive_shadows``, default True) is first moved towards the light by a bias
of ``texel · (BIAS_CONSTANT + BIAS_SLOPE · min(tan θ, BIAS_MAX_SLOPE))`` scene units,
θ the angle between the normal and the light, texel the size of one texel at P
(slope-scaled plus constant: no acne on lit faces, and small enough that shadows
stay attached to their casters). The moved point is projected into the map and
compared with the four texels whose centres surround it (percentage-closer
filtering, the four results weighted bilinearly by where the point lies among
their centres, indices clamped at the map's edges): the light's contribution is
scaled by that fraction, which falls smoothly from 1 to 0 over one texel across a
shadow's edge. Points outside the map are lit. Point lights cast no
shadows.

:func:`light_visibility` is plain Python written for numba (the CPU kernels compile
it); the GLSL in :mod:`kinegraph.render.gl_shaders` restates it line by line.
"""

from __future__ import annotations

import math

import numpy as np

from kinegraph.scene.lights import DirectionalLight, SpotLight

MAP_SIZE = 1024
PCF_TAPS = 4                      # 2×2 texels, bilinearly weighted
BIAS_CONSTANT = 1.0               # texels
BIAS_SLOPE = 2.0                  # texels per unit of tan θ
BIAS_MAX_SLOPE = 8.0
MAX_SPOT_HALF_ANGLE = math.radians(80.0)
#: Column of a packed light row (see :mod:`kinegraph.render.shading`) holding
#: 1 + the index of its shadow map, 0 for none.
SHADOW_COLUMN = 15


def can_cast(light) -> bool:
    """Whether the renderer draws shadows for this kind of light."""
    return isinstance(light, (DirectionalLight, SpotLight))


def casting_lights(lights, force: bool = False) -> list[int]:
    """Indices of the lights that cast: those with ``cast_shadows`` (every light that
    can cast with ``force``, the ``--shadows`` switch)."""
    return [i for i, light in enumerate(lights)
            if can_cast(light) and (force or getattr(light, "cast_shadows", False))]


def scene_sphere(objects) -> tuple[np.ndarray, float]:
    """(centre, radius) of a sphere around the world bounds of ``objects``
    ((MeshData, matrix, material) triples, as :func:`prepare.plan` lists them)."""
    corners = []
    for data, m, _ in objects:
        lo, hi = data.mesh.bounds
        box = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])], dtype=np.float64)
        corners.append(box @ m[:3, :3].T + m[:3, 3])
    pts = np.concatenate(corners)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre = (lo + hi) / 2
    return centre, max(float(np.linalg.norm(hi - lo)) / 2, 1e-6)


def _look(eye, direction) -> np.ndarray:
    """View matrix of an eye looking along ``direction`` (unit)."""
    f = np.asarray(direction, np.float64)
    up = np.array([0.0, 0.0, 1.0]) if abs(f[2]) < 0.9 else np.array([0.0, 1.0, 0.0])
    s = np.cross(f, up)
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    view = np.eye(4)
    view[0, :3], view[1, :3], view[2, :3] = s, u, -f
    view[:3, 3] = -view[:3, :3] @ np.asarray(eye, np.float64)
    return view


def light_frustum(light, centre, radius) -> tuple[np.ndarray, float, bool]:
    """(view-projection 4×4, texel scale, perspective) of a casting light's map:
    the texel size in scene units is the scale (directional) or the scale times
    the distance along the light's axis (spot)."""
    if isinstance(light, DirectionalLight):
        d = np.asarray(light.direction, np.float64)
        view = _look(centre - 2.0 * radius * d, d)
        near, far = 0.5 * radius, 3.5 * radius
        proj = np.eye(4)
        proj[0, 0] = proj[1, 1] = 1.0 / radius
        proj[2, 2] = -2.0 / (far - near)
        proj[2, 3] = -(far + near) / (far - near)
        return proj @ view, 2.0 * radius / MAP_SIZE, False
    pos = np.asarray(light.position, np.float64)
    d = np.asarray(light.direction, np.float64)
    half = min(float(light.angle), MAX_SPOT_HALF_ANGLE)
    along = float(np.dot(centre - pos, d))
    far = max(along + radius, 1e-3)
    near = max(along - radius, far * 1e-3)
    t = math.tan(half)
    proj = np.zeros((4, 4))
    proj[0, 0] = proj[1, 1] = 1.0 / t
    proj[2, 2] = -(far + near) / (far - near)
    proj[2, 3] = -2.0 * far * near / (far - near)
    proj[3, 2] = -1.0
    return proj @ _look(pos, d), 2.0 * t / MAP_SIZE, True


def light_visibility(i, px, py, pz, nx, ny, nz, lx, ly, lz, ndl, lights, maps, frusta):
    """Fraction (0–1) of the light ``i`` reaching P: 1 when it casts no shadow.

    P world position, N unit normal, L unit vector towards the light, ndl = N·L > 0;
    ``maps`` (n, S, S) float32 depth maps, ``frusta`` (n, 18): a map's view-projection
    row-major, its texel scale and 1 for perspective.
    """
    s = int(lights[i, 15]) - 1
    if s < 0:
        return 1.0
    size = maps.shape[1]
    texel = frusta[s, 16]
    if frusta[s, 17] != 0.0:     # spot: texels grow with the distance along the axis
        texel *= max(0.0, (px - lights[i, 4]) * lights[i, 7] + (py - lights[i, 5]) * lights[i, 8]
                     + (pz - lights[i, 6]) * lights[i, 9])
    tan_t = math.sqrt(max(0.0, 1.0 - ndl * ndl)) / ndl
    bias = texel * (BIAS_CONSTANT + BIAS_SLOPE * min(tan_t, BIAS_MAX_SLOPE))
    qx, qy, qz = px + lx * bias, py + ly * bias, pz + lz * bias
    cx = frusta[s, 0] * qx + frusta[s, 1] * qy + frusta[s, 2] * qz + frusta[s, 3]
    cy = frusta[s, 4] * qx + frusta[s, 5] * qy + frusta[s, 6] * qz + frusta[s, 7]
    cz = frusta[s, 8] * qx + frusta[s, 9] * qy + frusta[s, 10] * qz + frusta[s, 11]
    cw = frusta[s, 12] * qx + frusta[s, 13] * qy + frusta[s, 14] * qz + frusta[s, 15]
    if cw <= 0.0:
        return 1.0
    u = (0.5 + 0.5 * cx / cw) * size
    v = (0.5 - 0.5 * cy / cw) * size      # rows go down, as the picture's
    z = 0.5 + 0.5 * cz / cw
    if u < 0.0 or v < 0.0 or u >= size or v >= size or z > 1.0:
        return 1.0
    # bilinear PCF: the four texels about P compared, weighted by P's place among them
    fu, fv = u - 0.5, v - 0.5
    i0, j0 = math.floor(fu), math.floor(fv)
    fx, fy = fu - i0, fv - j0
    a0, a1 = min(max(int(i0), 0), size - 1), min(max(int(i0) + 1, 0), size - 1)
    b0, b1 = min(max(int(j0), 0), size - 1), min(max(int(j0) + 1, 0), size - 1)
    l00 = 1.0 if z <= maps[s, b0, a0] else 0.0
    l10 = 1.0 if z <= maps[s, b0, a1] else 0.0
    l01 = 1.0 if z <= maps[s, b1, a0] else 0.0
    l11 = 1.0 if z <= maps[s, b1, a1] else 0.0
    near = l00 * (1.0 - fx) + l10 * fx
    far = l01 * (1.0 - fx) + l11 * fx
    return near * (1.0 - fy) + far * fy


def plan_shadows(plan, lights, force: bool = False) -> np.ndarray:
    """The shadow maps a frame needs, the same for both backends: an (n, 18) array of
    frusta (view-projection row-major, texel scale, 1 for perspective), one per
    casting light in order, each light's row of ``plan.lights`` marked with 1 + its
    map's index. No maps when nothing opaque casts. ``plan`` is a
    :class:`~kinegraph.render.prepare.Plan` or :class:`~kinegraph.render.prepare.Prepared`
    (objects, casts, n_opaque, lights)."""
    order = casting_lights(lights, force)
    frusta = np.zeros((len(order), 18), dtype=np.float64)
    if not order or not any(plan.casts[:plan.n_opaque]):
        return frusta[:0]
    centre, radius = scene_sphere(plan.objects)
    for s, i in enumerate(order):
        vp, texel, perspective = light_frustum(lights[i], centre, radius)
        frusta[s, :16] = vp.reshape(-1)
        frusta[s, 16] = texel
        frusta[s, 17] = 1.0 if perspective else 0.0
        plan.lights[i, SHADOW_COLUMN] = s + 1
    return frusta


def caster_triangles(triangles, triangle_offsets, casts, n_opaque) -> np.ndarray:
    """The rows of ``triangles`` (in drawing order) of the opaque objects that cast."""
    if all(casts[:n_opaque]):
        return triangles[:triangle_offsets[n_opaque]]
    parts = [triangles[triangle_offsets[k]:triangle_offsets[k + 1]]
             for k in range(n_opaque) if casts[k]]
    return np.ascontiguousarray(np.concatenate(parts)) if parts else triangles[:0]


def closed_outward(vertices, triangles) -> bool:
    """Whether a mesh bounds a solid with its faces' outsides (counter-clockwise
    sides) out: with corners welded by position, every edge is used once in each
    direction and the enclosed volume is positive.

    From a light, the first surface a ray meets on such a mesh faces the light, so
    its faces turned away from the light can be left out of a shadow map without
    changing it (a cheaper depth pass, for renderers that pay per triangle).
    Degenerate triangles (two corners welded together) are ignored.
    """
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    if len(t) < 4:
        return False
    p, weld = np.unique(v, axis=0, return_inverse=True)    # one position per weld
    t = weld.reshape(-1)[t]
    t = t[(t[:, 0] != t[:, 1]) & (t[:, 1] != t[:, 2]) & (t[:, 2] != t[:, 0])]
    if len(t) < 4:
        return False
    n = int(t.max()) + 1
    a = t.reshape(-1)
    b = t[:, [1, 2, 0]].reshape(-1)
    edges = np.sort(a * n + b)
    if np.any(edges[1:] == edges[:-1]):          # a directed edge used twice
        return False
    if not np.array_equal(edges, np.sort(b * n + a)):   # one without its reverse
        return False
    volume = np.einsum("ij,ij->i", p[t[:, 0]], np.cross(p[t[:, 1]], p[t[:, 2]])).sum()
    return bool(volume > 0.0)
