"""The CPU rasterizer: numba kernels for a z-buffer with deferred shading.

Pipeline per drawing pass (see :mod:`kinegraph.render.cpu`), after
:mod:`kinegraph.render.clip` has made screen triangles with their edge functions:

1. :func:`bin_bands` sorts screen triangles into horizontal bands of rows;
2. :func:`rasterize` fills, band by band in parallel, a depth buffer and a buffer
   of the triangle seen at each pixel (visibility buffer). A band belongs to one
   thread and takes its triangles in order, so equal depths are always settled the
   same way (first triangle wins) whatever the number of threads: the image is the
   same bit for bit;
3. :func:`resolve` shades each covered pixel once (flat colour per polygon,
   Gouraud colours, or Blinn–Phong per pixel), interpolating attributes with
   perspective-correct barycentrics recomputed from the triangle's corners;
4. :func:`finish` box-filters supersamples and rounds to 8 bits.

Coverage follows the top-left rule at pixel centres, as OpenGL does, so two
triangles sharing an edge cover each pixel along it exactly once.
No fastmath: reassociation would make results depend on the compiler's choices.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange
from numba.extending import register_jitable

from kinegraph.render import shading, shadow
from kinegraph.render.clip import _edge
from kinegraph.render.raster_texture import sample

# surface_light calls light_visibility: registered so that numba compiles it there
register_jitable(inline="always")(shadow.light_visibility)
surface_light = njit(cache=True, inline="always", error_model="numpy")(shading.surface_light)

FLAT, GOURAUD, PHONG = 0, 1, 2
BAND_ROWS = 8


@njit(parallel=True, cache=True, error_model="numpy")
def _band_spans(x, y, width, height, band_rows, first, last):
    for r in prange(len(x)):
        xmin = min(x[r, 0], x[r, 1], x[r, 2])
        xmax = max(x[r, 0], x[r, 1], x[r, 2])
        ymin = min(y[r, 0], y[r, 1], y[r, 2])
        ymax = max(y[r, 0], y[r, 1], y[r, 2])
        first[r] = -1
        if xmax < 0.5 or xmin > width - 0.5 or ymax < 0.5 or ymin > height - 0.5:
            continue
        j0 = max(0.0, math.ceil(ymin - 0.5))
        j1 = min(height - 1.0, math.floor(ymax - 0.5))
        if j0 > j1:
            continue
        first[r] = int(j0) // band_rows
        last[r] = int(j1) // band_rows


@njit(cache=True, error_model="numpy")
def _band_lists(first, last, n_bands):
    count = np.zeros(n_bands + 1, dtype=np.int64)
    for r in range(len(first)):
        if first[r] >= 0:
            for b in range(first[r], last[r] + 1):
                count[b + 1] += 1
    for b in range(n_bands):
        count[b + 1] += count[b]
    fill = count[:-1].copy()
    items = np.empty(count[n_bands], dtype=np.int64)
    for r in range(len(first)):
        if first[r] >= 0:
            for b in range(first[r], last[r] + 1):
                items[fill[b]] = r
                fill[b] += 1
    return count, items


def bin_bands(x, y, width, height, band_rows):
    """Triangles → bands of ``band_rows`` rows: (offsets, triangle list) in CSR
    form; within a band, triangles keep their order."""
    first = np.empty(len(x), dtype=np.int64)
    last = np.empty(len(x), dtype=np.int64)
    _band_spans(x, y, width, height, band_rows, first, last)
    return _band_lists(first, last, (height + band_rows - 1) // band_rows)


@njit(parallel=True, cache=True, error_model="numpy")
def rasterize(coef, box, offsets, items, height, band_rows, n_chunks, depth, ids):
    """Depth-test every triangle of every band into ``depth`` (float32, 1 = far)
    and ``ids`` (int32 screen-triangle index, −1 empty); equal depths keep the
    earlier triangle."""
    n_bands = len(offsets) - 1
    for chunk in prange(n_chunks):
        for b in range(chunk, n_bands, n_chunks):
            row0 = b * band_rows
            row1 = min(height, row0 + band_rows) - 1
            for k in range(offsets[b], offsets[b + 1]):
                r = items[k]
                j0 = max(row0, box[r, 2])
                j1 = min(row1, box[r, 3])
                if j1 < j0:
                    continue
                i0, i1, flags = box[r, 0], box[r, 1], box[r, 4]
                a0, b0, c0 = coef[r, 0], coef[r, 1], coef[r, 2]
                a1, b1, c1 = coef[r, 3], coef[r, 4], coef[r, 5]
                a2, b2, c2 = coef[r, 6], coef[r, 7], coef[r, 8]
                za, zb, zc = coef[r, 9], coef[r, 10], coef[r, 11]
                t0, t1, t2 = (flags & 1) != 0, (flags & 2) != 0, (flags & 4) != 0
                for j in range(j0, j1 + 1):
                    py = j + 0.5
                    r0 = b0 * py + c0
                    r1 = b1 * py + c1
                    r2 = b2 * py + c2
                    rz = zb * py + zc
                    for i in range(i0, i1 + 1):
                        px = i + 0.5
                        e0 = a0 * px + r0
                        e1 = a1 * px + r1
                        e2 = a2 * px + r2
                        if e0 < 0.0 or e1 < 0.0 or e2 < 0.0:
                            continue
                        if (e0 == 0.0 and not t0) or (e1 == 0.0 and not t1) or \
                                (e2 == 0.0 and not t2):
                            continue
                        zz = za * px + rz
                        if zz < 0.0 or zz > 1.0:
                            continue
                        zf = np.float32(zz)
                        if zf < depth[j, i]:
                            depth[j, i] = zf
                            ids[j, i] = r


@njit(parallel=True, cache=True, error_model="numpy")
def shade_faces(tris, pos, vcol, fcol, tri_obj, obj_vc, obj_mat, front, lights, eye, view_dir,
                ortho, first, end, out, maps, frusta):
    """Flat shading: one colour per triangle ``first ≤ t < end``, lit at its
    centroid with its own normal turned towards the camera (``out[t, :3]``), and
    the light it gets, D and S (``out[t, 3:9]``: a textured polygon multiplies its
    texture into D per pixel)."""
    for t in prange(first, end):
        a, b, c = tris[t, 0], tris[t, 1], tris[t, 2]
        ux, uy, uz = pos[b, 0] - pos[a, 0], pos[b, 1] - pos[a, 1], pos[b, 2] - pos[a, 2]
        vx, vy, vz = pos[c, 0] - pos[a, 0], pos[c, 1] - pos[a, 1], pos[c, 2] - pos[a, 2]
        nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
        n = math.sqrt(nx * nx + ny * ny + nz * nz)
        if n > 0.0:
            nx, ny, nz = nx / n, ny / n, nz / n
        if not front[t]:
            nx, ny, nz = -nx, -ny, -nz
        px = (pos[a, 0] + pos[b, 0] + pos[c, 0]) / 3.0
        py = (pos[a, 1] + pos[b, 1] + pos[c, 1]) / 3.0
        pz = (pos[a, 2] + pos[b, 2] + pos[c, 2]) / 3.0
        ex, ey, ez = _towards_eye(px, py, pz, eye, view_dir, ortho)
        o = tri_obj[t]
        if obj_vc[o]:
            br = (vcol[a, 0] + vcol[b, 0] + vcol[c, 0]) / 3.0
            bg = (vcol[a, 1] + vcol[b, 1] + vcol[c, 1]) / 3.0
            bb = (vcol[a, 2] + vcol[b, 2] + vcol[c, 2]) / 3.0
        else:
            br, bg, bb = fcol[t, 0], fcol[t, 1], fcol[t, 2]
        dr, dg, db, sr, sg, sb = surface_light(px, py, pz, nx, ny, nz, ex, ey, ez, lights,
                                               obj_mat[o, 0], obj_mat[o, 1], obj_mat[o, 2],
                                               obj_mat[o, 3], obj_mat[o, 8], maps, frusta,
                                               obj_mat[o, 9] != 0.0)
        out[t, 0] = _clamp01(obj_mat[o, 4] + br * dr + sr)
        out[t, 1] = _clamp01(obj_mat[o, 5] + bg * dg + sg)
        out[t, 2] = _clamp01(obj_mat[o, 6] + bb * db + sb)
        out[t, 3], out[t, 4], out[t, 5] = br * dr, bg * dg, bb * db
        out[t, 6], out[t, 7], out[t, 8] = sr, sg, sb


@njit(parallel=True, cache=True, error_model="numpy")
def shade_vertices(pos, nrm, vert_obj, obj_mat, lights, eye, view_dir, ortho, out, maps, frusta):
    """Gouraud shading: D and S at every vertex, for its normal (out[:, :6]) and the
    reversed normal (out[:, 6:], seen when the back of a triangle faces us)."""
    for v in prange(len(pos)):
        px, py, pz = pos[v, 0], pos[v, 1], pos[v, 2]
        ex, ey, ez = _towards_eye(px, py, pz, eye, view_dir, ortho)
        o = vert_obj[v]
        nx, ny, nz = nrm[v, 0], nrm[v, 1], nrm[v, 2]
        for side in range(2):
            s = 1.0 if side == 0 else -1.0
            d = surface_light(px, py, pz, s * nx, s * ny, s * nz, ex, ey, ez, lights,
                              obj_mat[o, 0], obj_mat[o, 1], obj_mat[o, 2], obj_mat[o, 3],
                              obj_mat[o, 8], maps, frusta, obj_mat[o, 9] != 0.0)
            for q in range(6):
                out[v, 6 * side + q] = d[q]


@njit(cache=True, inline="always", error_model="numpy")
def _towards_eye(px, py, pz, eye, view_dir, ortho):
    if ortho:
        return -view_dir[0], -view_dir[1], -view_dir[2]
    ex, ey, ez = eye[0] - px, eye[1] - py, eye[2] - pz
    n = math.sqrt(ex * ex + ey * ey + ez * ez)
    if n == 0.0:
        return -view_dir[0], -view_dir[1], -view_dir[2]
    n = 1.0 / n
    return ex * n, ey * n, ez * n


@njit(cache=True, inline="always", error_model="numpy")
def _blend3(values, va, vb, vc, column, b0, b1, b2):
    """Column ``column`` of three vertices' rows, weighted by barycentrics."""
    return b0 * values[va, column] + b1 * values[vb, column] + b2 * values[vc, column]


@njit(cache=True, inline="always", error_model="numpy")
def _clamp01(v):
    return min(1.0, max(0.0, v))


@njit(parallel=True, cache=True, error_model="numpy")
def resolve(mode, ids, x, y, inv_w, source, cut, bary, tris, pos, nrm, vcol, fcol, tri_obj,
            obj_vc, obj_mat, front, flat_rgb, vert_light, lights, eye, view_dir, ortho,
            color, opacity, n_chunks, maps, frusta, uvs, obj_tex, texels, tex_levels, tex_info):
    """Shade every pixel ``ids`` marks and write it to ``color`` (H×W×4 float32,
    premultiplied RGBA), blending with ``opacity`` when it is below 1.

    An object with a texture (``obj_tex[o]`` ≥ 0, an index into the pack
    ``texels``/``tex_levels``/``tex_info`` of :mod:`kinegraph.render.texture_maps`)
    multiplies its base colour by the texture at the pixel's perspective-correct
    (u, v), filtered with the level of detail of the analytic derivatives of (u, v)."""
    height, width = ids.shape
    for chunk in prange(n_chunks):
        for j in range(chunk, height, n_chunks):
            py = j + 0.5
            for i in range(width):
                r = ids[j, i]
                if r < 0:
                    continue
                t = source[r]
                o = tri_obj[t]
                tex = obj_tex[o]
                if tex >= 0:
                    tr, tg, tb = _texel(i + 0.5, py, r, t, x, y, inv_w, cut, bary, tris, uvs,
                                        tex, texels, tex_levels, tex_info)
                else:
                    tr = tg = tb = 1.0
                if mode == FLAT:
                    if tex >= 0:
                        cr = _clamp01(obj_mat[o, 4] + tr * flat_rgb[t, 3] + flat_rgb[t, 6])
                        cg = _clamp01(obj_mat[o, 5] + tg * flat_rgb[t, 4] + flat_rgb[t, 7])
                        cb = _clamp01(obj_mat[o, 6] + tb * flat_rgb[t, 5] + flat_rgb[t, 8])
                    else:
                        cr, cg, cb = flat_rgb[t, 0], flat_rgb[t, 1], flat_rgb[t, 2]
                else:
                    px = i + 0.5
                    x0, x1, x2 = x[r, 0], x[r, 1], x[r, 2]
                    y0, y1, y2 = y[r, 0], y[r, 1], y[r, 2]
                    # perspective-correct weights: screen-linear ones over w
                    w0 = _edge(x1, y1, x2, y2, px, py) * inv_w[r, 0]
                    w1 = _edge(x2, y2, x0, y0, px, py) * inv_w[r, 1]
                    w2 = _edge(x0, y0, x1, y1, px, py) * inv_w[r, 2]
                    s = 1.0 / (w0 + w1 + w2)
                    b0, b1, b2 = w0 * s, w1 * s, w2 * s
                    k = cut[r]
                    if k >= 0:  # a piece of a cut triangle: back to the source's corners
                        c0 = b0 * bary[k, 0, 0] + b1 * bary[k, 1, 0] + b2 * bary[k, 2, 0]
                        c1 = b0 * bary[k, 0, 1] + b1 * bary[k, 1, 1] + b2 * bary[k, 2, 1]
                        c2 = b0 * bary[k, 0, 2] + b1 * bary[k, 1, 2] + b2 * bary[k, 2, 2]
                        b0, b1, b2 = c0, c1, c2
                    va, vb, vc = tris[t, 0], tris[t, 1], tris[t, 2]
                    if obj_vc[o]:
                        br = b0 * vcol[va, 0] + b1 * vcol[vb, 0] + b2 * vcol[vc, 0]
                        bg = b0 * vcol[va, 1] + b1 * vcol[vb, 1] + b2 * vcol[vc, 1]
                        bb = b0 * vcol[va, 2] + b1 * vcol[vb, 2] + b2 * vcol[vc, 2]
                    else:
                        br, bg, bb = fcol[t, 0], fcol[t, 1], fcol[t, 2]
                    br, bg, bb = br * tr, bg * tg, bb * tb
                    if mode == GOURAUD:
                        off = 0 if front[t] else 6
                        dr = _blend3(vert_light, va, vb, vc, off, b0, b1, b2)
                        dg = _blend3(vert_light, va, vb, vc, off + 1, b0, b1, b2)
                        db = _blend3(vert_light, va, vb, vc, off + 2, b0, b1, b2)
                        sr = _blend3(vert_light, va, vb, vc, off + 3, b0, b1, b2)
                        sg = _blend3(vert_light, va, vb, vc, off + 4, b0, b1, b2)
                        sb = _blend3(vert_light, va, vb, vc, off + 5, b0, b1, b2)
                    else:
                        qx = b0 * pos[va, 0] + b1 * pos[vb, 0] + b2 * pos[vc, 0]
                        qy = b0 * pos[va, 1] + b1 * pos[vb, 1] + b2 * pos[vc, 1]
                        qz = b0 * pos[va, 2] + b1 * pos[vb, 2] + b2 * pos[vc, 2]
                        nx = b0 * nrm[va, 0] + b1 * nrm[vb, 0] + b2 * nrm[vc, 0]
                        ny = b0 * nrm[va, 1] + b1 * nrm[vb, 1] + b2 * nrm[vc, 1]
                        nz = b0 * nrm[va, 2] + b1 * nrm[vb, 2] + b2 * nrm[vc, 2]
                        n = math.sqrt(nx * nx + ny * ny + nz * nz)
                        if n > 0.0:
                            n = 1.0 / n if front[t] else -1.0 / n
                            nx, ny, nz = nx * n, ny * n, nz * n
                        ex, ey, ez = _towards_eye(qx, qy, qz, eye, view_dir, ortho)
                        dr, dg, db, sr, sg, sb = surface_light(
                            qx, qy, qz, nx, ny, nz, ex, ey, ez, lights, obj_mat[o, 0],
                            obj_mat[o, 1], obj_mat[o, 2], obj_mat[o, 3], obj_mat[o, 8], maps,
                            frusta, obj_mat[o, 9] != 0.0)
                    cr = _clamp01(obj_mat[o, 4] + br * dr + sr)
                    cg = _clamp01(obj_mat[o, 5] + bg * dg + sg)
                    cb = _clamp01(obj_mat[o, 6] + bb * db + sb)
                if opacity >= 1.0:
                    color[j, i, 0] = cr
                    color[j, i, 1] = cg
                    color[j, i, 2] = cb
                    color[j, i, 3] = 1.0
                else:
                    keep = 1.0 - opacity
                    color[j, i, 0] = opacity * cr + keep * color[j, i, 0]
                    color[j, i, 1] = opacity * cg + keep * color[j, i, 1]
                    color[j, i, 2] = opacity * cb + keep * color[j, i, 2]
                    color[j, i, 3] = opacity + keep * color[j, i, 3]


@njit(cache=True, inline="always", error_model="numpy")
def _texel(px, py, r, t, x, y, inv_w, cut, bary, tris, uvs, tex, texels, tex_levels, tex_info):
    """The texture colour at pixel centre (px, py) of screen triangle ``r`` (a piece
    of source triangle ``t`` when cut): (u, v) = N / S with N = Σ w_k u_k and
    S = Σ w_k, w_k = e_k · (1/w_k) the perspective weights, so its derivatives are
    exact: ∂u/∂x = (∂N/∂x − u ∂S/∂x) / S, each e_k being linear in (x, y)."""
    x0, x1, x2 = x[r, 0], x[r, 1], x[r, 2]
    y0, y1, y2 = y[r, 0], y[r, 1], y[r, 2]
    q0, q1, q2 = inv_w[r, 0], inv_w[r, 1], inv_w[r, 2]
    va, vb, vc = tris[t, 0], tris[t, 1], tris[t, 2]
    k = cut[r]
    if k >= 0:   # the piece's corners as blends of the source's: their (u, v)
        u0 = bary[k, 0, 0] * uvs[va, 0] + bary[k, 0, 1] * uvs[vb, 0] + bary[k, 0, 2] * uvs[vc, 0]
        v0 = bary[k, 0, 0] * uvs[va, 1] + bary[k, 0, 1] * uvs[vb, 1] + bary[k, 0, 2] * uvs[vc, 1]
        u1 = bary[k, 1, 0] * uvs[va, 0] + bary[k, 1, 1] * uvs[vb, 0] + bary[k, 1, 2] * uvs[vc, 0]
        v1 = bary[k, 1, 0] * uvs[va, 1] + bary[k, 1, 1] * uvs[vb, 1] + bary[k, 1, 2] * uvs[vc, 1]
        u2 = bary[k, 2, 0] * uvs[va, 0] + bary[k, 2, 1] * uvs[vb, 0] + bary[k, 2, 2] * uvs[vc, 0]
        v2 = bary[k, 2, 0] * uvs[va, 1] + bary[k, 2, 1] * uvs[vb, 1] + bary[k, 2, 2] * uvs[vc, 1]
    else:
        u0, v0 = uvs[va, 0], uvs[va, 1]
        u1, v1 = uvs[vb, 0], uvs[vb, 1]
        u2, v2 = uvs[vc, 0], uvs[vc, 1]
    w0 = _edge(x1, y1, x2, y2, px, py) * q0
    w1 = _edge(x2, y2, x0, y0, px, py) * q1
    w2 = _edge(x0, y0, x1, y1, px, py) * q2
    sw = w0 + w1 + w2
    if sw == 0.0:
        return 1.0, 1.0, 1.0
    inv = 1.0 / sw
    u = (w0 * u0 + w1 * u1 + w2 * u2) * inv
    v = (w0 * v0 + w1 * v1 + w2 * v2) * inv
    # ∂e_k/∂x and ∂e_k/∂y of the edge functions, times 1/w_k
    ax0, ax1, ax2 = (y1 - y2) * q0, (y2 - y0) * q1, (y0 - y1) * q2
    ay0, ay1, ay2 = (x2 - x1) * q0, (x0 - x2) * q1, (x1 - x0) * q2
    sx, sy = ax0 + ax1 + ax2, ay0 + ay1 + ay2
    dudx = (ax0 * u0 + ax1 * u1 + ax2 * u2 - u * sx) * inv
    dvdx = (ax0 * v0 + ax1 * v1 + ax2 * v2 - v * sx) * inv
    dudy = (ay0 * u0 + ay1 * u1 + ay2 * u2 - u * sy) * inv
    dvdy = (ay0 * v0 + ay1 * v1 + ay2 * v2 - v * sy) * inv
    return sample(texels, tex_levels, tex_info, tex, u, v, dudx, dvdx, dudy, dvdy)


@njit(parallel=True, cache=True, error_model="numpy")
def clear(color, rows, alpha, depth, ids, n_chunks):
    """Start a frame: background rows (H×3) into ``color`` (transparent black with
    ``alpha``), far depth, no triangle — in one sweep over the buffers."""
    height, width = color.shape[0], color.shape[1]
    for chunk in prange(n_chunks):
        for j in range(chunk, height, n_chunks):
            for i in range(width):
                depth[j, i] = 1.0
                ids[j, i] = -1
                if alpha:
                    color[j, i, 0] = color[j, i, 1] = color[j, i, 2] = color[j, i, 3] = 0.0
                else:
                    color[j, i, 0] = rows[j, 0]
                    color[j, i, 1] = rows[j, 1]
                    color[j, i, 2] = rows[j, 2]
                    color[j, i, 3] = 1.0


@njit(parallel=True, cache=True, error_model="numpy")
def finish(color, factor, alpha, out, n_chunks):
    """Box-filter ``factor``² samples per pixel and round to uint8 (round half up,
    as OpenGL writes unorm8); with ``alpha`` un-premultiply to straight RGBA."""
    height, width = out.shape[0], out.shape[1]
    if factor == 1 and not alpha:   # the common case, without the block loops
        for chunk in prange(n_chunks):
            for j in range(chunk, height, n_chunks):
                for i in range(width):
                    out[j, i, 0] = _unorm8(color[j, i, 0])
                    out[j, i, 1] = _unorm8(color[j, i, 1])
                    out[j, i, 2] = _unorm8(color[j, i, 2])
        return
    scale = 1.0 / (factor * factor)
    for chunk in prange(n_chunks):
        for j in range(chunk, height, n_chunks):
            for i in range(width):
                r = g = b = a = 0.0
                for dj in range(factor):
                    for di in range(factor):
                        r += color[j * factor + dj, i * factor + di, 0]
                        g += color[j * factor + dj, i * factor + di, 1]
                        b += color[j * factor + dj, i * factor + di, 2]
                        a += color[j * factor + dj, i * factor + di, 3]
                r, g, b, a = r * scale, g * scale, b * scale, a * scale
                if alpha:
                    if a > 0.0:
                        r, g, b = r / a, g / a, b / a
                    else:
                        r = g = b = 0.0
                    out[j, i, 3] = _unorm8(a)
                out[j, i, 0] = _unorm8(r)
                out[j, i, 1] = _unorm8(g)
                out[j, i, 2] = _unorm8(b)


@njit(cache=True, inline="always", error_model="numpy")
def _unorm8(v):
    # v is in [0, 1] after the clamp, so truncation is the floor
    return np.uint8(int(min(1.0, max(0.0, v)) * 255.0 + 0.5))
