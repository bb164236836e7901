"""Texture sampling in the CPU rasterizer, as OpenGL samples (numba, inlined).

The rules are OpenGL's, so that the GL backend's sampler gives the same colours:

* wrap "repeat" takes texel indices modulo the size, "clamp" clamps them to the
  border (GL_REPEAT, GL_CLAMP_TO_EDGE);
* "nearest" reads the texel holding (u·W, v·H); bilinear reads the four around
  (u·W − ½, v·H − ½) and weights them by the fractions;
* "mipmap" is trilinear (GL_LINEAR_MIPMAP_LINEAR): the level of detail is
  λ = log2 ρ with ρ the longer of the two screen-space derivative vectors
  (∂u/∂x·W, ∂v/∂x·H) and (∂u/∂y·W, ∂v/∂y·H), in level-0 texels per pixel. For
  λ ≤ 0 (magnified) it is bilinear on level 0; otherwise bilinear on levels ⌊λ⌋
  and ⌊λ⌋ + 1 (λ clamped to the last level), blended by λ − ⌊λ⌋.

The derivatives come from the perspective-correct interpolants analytically (see
``resolve`` in :mod:`kinegraph.render.raster_cpu`), where GL takes differences
over 2 × 2 pixel quads; for a planar mapping seen in perspective the two differ by
second-order terms only.
"""

from __future__ import annotations

import math

from numba import njit

_INV255 = 1.0 / 255.0   # texels are 8-bit: value / 255 is the colour in [0, 1]


@njit(cache=True, inline="always", error_model="numpy")
def _pair(x, n, clamp):
    """Texel indices (i0, i1) either side of texel coordinate ``x`` (already in
    [−½, n − ½) for "repeat"), and the weight of i1."""
    if clamp:       # far outside: the border texel (and no overflow in int())
        x = min(max(x, -1.0), n + 0.0)
    f = math.floor(x)
    i0 = int(f)
    i1 = i0 + 1
    if clamp:
        i0 = min(max(i0, 0), n - 1)
        i1 = min(max(i1, 0), n - 1)
    else:
        if i0 < 0:
            i0 = n - 1
        if i1 >= n:
            i1 = 0
    return i0, i1, x - f


@njit(cache=True, inline="always", error_model="numpy")
def _bilinear(texels, levels, lv, u, v, clamp):
    off, w, h = levels[lv, 0], levels[lv, 1], levels[lv, 2]
    if not clamp:       # repeat: the fraction of u and v, as GL_REPEAT takes it
        u -= math.floor(u)
        v -= math.floor(v)
    i0, i1, ax = _pair(u * w - 0.5, w, clamp)
    j0, j1, ay = _pair(v * h - 0.5, h, clamp)
    t00, t10 = texels[off + j0 * w + i0], texels[off + j0 * w + i1]
    t01, t11 = texels[off + j1 * w + i0], texels[off + j1 * w + i1]
    w00, w10 = (1.0 - ax) * (1.0 - ay), ax * (1.0 - ay)
    w01, w11 = (1.0 - ax) * ay, ax * ay
    out0 = (w00 * (t00 & 255) + w10 * (t10 & 255) + w01 * (t01 & 255)
            + w11 * (t11 & 255)) * _INV255
    out1 = (w00 * ((t00 >> 8) & 255) + w10 * ((t10 >> 8) & 255) + w01 * ((t01 >> 8) & 255)
            + w11 * ((t11 >> 8) & 255)) * _INV255
    out2 = (w00 * ((t00 >> 16) & 255) + w10 * ((t10 >> 16) & 255)
            + w01 * ((t01 >> 16) & 255) + w11 * ((t11 >> 16) & 255)) * _INV255
    return out0, out1, out2


@njit(cache=True, inline="always", error_model="numpy")
def sample(texels, levels, info, t, u, v, dudx, dvdx, dudy, dvdy):
    """RGB (0–1) of texture ``t`` (``texels`` packed RGBA words, see
    :class:`~kinegraph.render.texture_maps.TexturePack`) at (u, v), with the
    screen derivatives of (u, v) per pixel along x and y (for the level of detail)."""
    first, count, clamp, filt = info[t, 0], info[t, 1], info[t, 2] == 1, info[t, 3]
    if not (math.isfinite(u) and math.isfinite(v)):
        u = v = 0.0
    if filt == 2:       # nearest
        off, w, h = levels[first, 0], levels[first, 1], levels[first, 2]
        if not clamp:
            u -= math.floor(u)
            v -= math.floor(v)
        i = int(min(max(math.floor(u * w), 0.0), w - 1.0))
        j = int(min(max(math.floor(v * h), 0.0), h - 1.0))
        q = texels[off + j * w + i]
        return (q & 255) * _INV255, ((q >> 8) & 255) * _INV255, ((q >> 16) & 255) * _INV255
    if filt == 1 or count == 1:
        return _bilinear(texels, levels, first, u, v, clamp)
    w0, h0 = levels[first, 1], levels[first, 2]
    ax, ay = dudx * w0, dvdx * h0
    bx, by = dudy * w0, dvdy * h0
    rho = max(math.sqrt(ax * ax + ay * ay), math.sqrt(bx * bx + by * by))
    if not (rho > 1.0):     # magnified (or no derivative): bilinear on level 0
        return _bilinear(texels, levels, first, u, v, clamp)
    lod = min(math.log2(rho), count - 1.0)
    k = int(math.floor(lod))
    if k >= count - 1:
        return _bilinear(texels, levels, first + count - 1, u, v, clamp)
    f = lod - k
    r0, g0, b0 = _bilinear(texels, levels, first + k, u, v, clamp)
    r1, g1, b1 = _bilinear(texels, levels, first + k + 1, u, v, clamp)
    return r0 + (r1 - r0) * f, g0 + (g1 - g0) * f, b0 + (b1 - b0) * f
