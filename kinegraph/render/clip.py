"""Clip-space triangles → screen-space triangles ready to rasterize (numba).

Triangles wholly behind the near plane or outside one side of the view are dropped;
those crossing the near plane (z = −w) are cut there into one or two triangles
(Sutherland–Hodgman against a single plane). Every screen triangle remembers the
triangle it came from and, when cut, the barycentric coordinates of its corners in
that triangle, so that colours and normals are interpolated on the original.
Screen triangles come out in the order of their sources, as OpenGL draws them, each
with its rasterization set-up (edge functions, depth plane, pixel box).

Screen coordinates: x right and y down in pixels, on a grid of 1/256 pixel; pixel
(i, j) has its centre at (i + ½, j + ½); depth z in [0, 1] (OpenGL's window depth);
1/w for perspective correction (1 for an orthographic camera).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange


@dataclass
class ScreenTriangles:
    x: np.ndarray          # (R, 3) pixels
    y: np.ndarray          # (R, 3) pixels, down
    z: np.ndarray          # (R, 3) window depth 0..1
    inv_w: np.ndarray      # (R, 3)
    source: np.ndarray     # (R,) int64 triangle each came from
    cut: np.ndarray        # (R,) int64 row in ``bary`` or −1 when uncut
    bary: np.ndarray       # (C, 3, 3) corner j's barycentrics in the source triangle
    coef: np.ndarray       # (R, 12) edge functions and depth plane (see _setup)
    box: np.ndarray        # (R, 5) pixel box and top-left flags

    def __len__(self):
        return len(self.source)


@njit(parallel=True, cache=True, error_model="numpy")
def _pieces(clip, pos, tris, first, end, eye, view_dir, ortho, cull, front):
    """Pieces each source triangle leaves after clipping: 0, 1 or 2 (negative −1,
    −2 for cut triangles); also whether the camera sees each one's outside
    (counter-clockwise) side, into ``front``, and with ``cull`` drops the others."""
    n = end - first
    pieces = np.zeros(n, dtype=np.int64)
    for q in prange(n):
        t = first + q
        a, b, c = tris[t, 0], tris[t, 1], tris[t, 2]
        ux, uy, uz = pos[b, 0] - pos[a, 0], pos[b, 1] - pos[a, 1], pos[b, 2] - pos[a, 2]
        vx, vy, vz = pos[c, 0] - pos[a, 0], pos[c, 1] - pos[a, 1], pos[c, 2] - pos[a, 2]
        nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
        if ortho:
            tx, ty, tz = -view_dir[0], -view_dir[1], -view_dir[2]
        else:
            tx, ty, tz = eye[0] - pos[a, 0], eye[1] - pos[a, 1], eye[2] - pos[a, 2]
        front[t] = nx * tx + ny * ty + nz * tz >= 0.0
        if cull and not front[t]:
            continue
        n_in = 0
        out_px = out_nx = out_py = out_ny = out_far = True
        for c in range(3):
            v = tris[t, c]
            x, y, z, w = clip[v, 0], clip[v, 1], clip[v, 2], clip[v, 3]
            if z + w > 0.0:
                n_in += 1
            out_px = out_px and x > w
            out_nx = out_nx and x < -w
            out_py = out_py and y > w
            out_ny = out_ny and y < -w
            out_far = out_far and z > w
        if n_in == 0 or out_px or out_nx or out_py or out_ny or out_far:
            continue
        if n_in == 3:
            pieces[q] = 1
        else:
            pieces[q] = -1 if n_in == 1 else -2
    return pieces


@njit(cache=True, error_model="numpy")
def _offsets(pieces):
    """First output row of each source triangle (and of its cut pieces), totals."""
    n = len(pieces)
    row = np.empty(n, dtype=np.int64)
    cut_row = np.empty(n, dtype=np.int64)
    total = 0
    cuts = 0
    for q in range(n):
        row[q] = total
        cut_row[q] = cuts
        k = abs(pieces[q])
        total += k
        if pieces[q] < 0:
            cuts += k
    return row, cut_row, total, cuts


# Where a triangle's back and another's front coincide (a face modelled with both
# windings, drawn without culling), the front is drawn: the back sides are pushed
# away by a polygon offset of this slope factor and these units of window depth (the
# 24-bit depth buffer's step is 2⁻²⁴). The slope term covers the two copies being
# split along different diagonals (their corners snap to the same 1/256-pixel grid);
# the GL backend applies the same offset in its fragment shader.
BACK_OFFSET_FACTOR = 1.0
BACK_OFFSET_UNITS = 4.0 * 2.0 ** -24

SUBPIXEL = 256.0   # corners snap to 1/256 pixel, as GPUs do: edge sums become exact


@njit(cache=True, inline="always", error_model="numpy")
def _snap(v):
    return math.floor(v * SUBPIXEL + 0.5) / SUBPIXEL


@njit(cache=True, inline="always", error_model="numpy")
def _store(c, width, height, r, j, x, y, z, inv_w, clamp):
    iw = 1.0 / c[3]
    x[r, j] = _snap((c[0] * iw * 0.5 + 0.5) * width)
    y[r, j] = _snap((0.5 - c[1] * iw * 0.5) * height)
    zz = c[2] * iw * 0.5 + 0.5
    if clamp:  # a corner on the near plane: keep rounding from losing the sliver
        zz = min(1.0, max(0.0, zz))
    z[r, j] = zz
    inv_w[r, j] = iw


@njit(cache=True, inline="always", error_model="numpy")
def _edge(ax, ay, bx, by, px, py):
    """Twice the signed area of (a, b, p): ≥ 0 on the inner side of a→b."""
    return (bx - ax) * (py - ay) - (by - ay) * (px - ax)


@njit(cache=True, inline="always", error_model="numpy")
def _top_left(ax, ay, bx, by, sign):
    """Whether a pixel centre exactly on edge a→b belongs to the triangle."""
    ex = (bx - ax) * sign
    ey = (by - ay) * sign
    return ey < 0.0 or (ey == 0.0 and ex > 0.0)


@njit(cache=True, error_model="numpy")
def _setup(r, x, y, z, width, height, bias_factor, bias_units, coef, box):
    """For screen triangle r, once: edge functions E = A·px + B·py + C oriented to be
    ≥ 0 inside (coef[:, 0:9]), the depth plane z = a·px + b·py + c plus the depth
    offset (coef[:, 9:12]), and the pixel box i0, i1, j0, j1 with the top-left tie
    flags (box[:, 4], one bit per edge; j1 < j0 marks a triangle to skip). Corners
    sit on a 1/256-pixel grid (see :mod:`clip`), so these sums are exact and
    neighbours agree on every pixel of a shared edge."""
    x0, x1, x2 = x[r, 0], x[r, 1], x[r, 2]
    y0, y1, y2 = y[r, 0], y[r, 1], y[r, 2]
    area = _edge(x0, y0, x1, y1, x2, y2)
    box[r, 2] = 0
    box[r, 3] = -1
    if area == 0.0:
        return
    sign = 1.0 if area > 0.0 else -1.0
    flags = 0
    for e in range(3):
        if e == 0:
            ax, ay, bx, by = x1, y1, x2, y2
        elif e == 1:
            ax, ay, bx, by = x2, y2, x0, y0
        else:
            ax, ay, bx, by = x0, y0, x1, y1
        # (bx − ax)(py − ay) − (by − ay)(px − ax), expanded
        coef[r, 3 * e] = -(by - ay) * sign
        coef[r, 3 * e + 1] = (bx - ax) * sign
        coef[r, 3 * e + 2] = ((by - ay) * ax - (bx - ax) * ay) * sign
        if _top_left(ax, ay, bx, by, sign):
            flags |= 1 << e
    z0, z1, z2 = z[r, 0], z[r, 1], z[r, 2]
    dzdx = -(z0 * (y2 - y1) + z1 * (y0 - y2) + z2 * (y1 - y0)) / area
    dzdy = (z0 * (x2 - x1) + z1 * (x0 - x2) + z2 * (x1 - x0)) / area
    bias = 0.0
    if bias_factor != 0.0 or bias_units != 0.0:
        bias = bias_factor * max(abs(dzdx), abs(dzdy)) + bias_units
    coef[r, 9] = dzdx
    coef[r, 10] = dzdy
    coef[r, 11] = z0 - dzdx * x0 - dzdy * y0 + bias
    # clamped before the conversion: a triangle far off screen has huge coordinates
    box[r, 0] = int(min(float(width), max(0.0, math.ceil(min(x0, x1, x2) - 0.5))))
    box[r, 1] = int(max(-1.0, min(width - 1.0, math.floor(max(x0, x1, x2) - 0.5))))
    box[r, 2] = int(min(float(height), max(0.0, math.ceil(min(y0, y1, y2) - 0.5))))
    box[r, 3] = int(max(-1.0, min(height - 1.0, math.floor(max(y0, y1, y2) - 0.5))))
    box[r, 4] = flags


@njit(parallel=True, cache=True, error_model="numpy")
def _fill(clip, tris, first, pieces, rows, cut_rows, width, height, bias_factor, bias_units,
          front, x, y, z, inv_w, source, cut, bary, coef, box):
    """Write the screen triangles into the given arrays (long enough, reused from
    frame to frame: fresh ones would cost page faults every frame)."""
    for q in prange(len(pieces)):
        p = pieces[q]
        if p == 0:
            continue
        r = rows[q]
        k = cut_rows[q]
        t = first + q
        if not front[t]:  # a back side loses a depth tie with a front side
            bf, bu = bias_factor + BACK_OFFSET_FACTOR, bias_units + BACK_OFFSET_UNITS
        else:
            bf, bu = bias_factor, bias_units
        if p == 1:
            for c in range(3):
                _store(clip[tris[t, c]], width, height, r, c, x, y, z, inv_w, False)
            source[r] = t
            cut[r] = -1
            _setup(r, x, y, z, width, height, bf, bu, coef, box)
            continue
        corners = np.empty((3, 4))     # rare: only triangles crossing the near plane
        d = np.empty(3)
        for c in range(3):
            v = tris[t, c]
            for e in range(4):
                corners[c, e] = clip[v, e]
            d[c] = corners[c, 2] + corners[c, 3]
        # rotate so the odd corner (alone inside, or alone outside) comes first
        n_in = 1 if p == -1 else 2
        odd = 0
        for c in range(3):
            if (d[c] > 0.0) == (n_in == 1):
                odd = c
        ia, ib, ic = odd, (odd + 1) % 3, (odd + 2) % 3
        a, b, cc = corners[ia], corners[ib], corners[ic]
        t_ab = d[ia] / (d[ia] - d[ib])
        t_ac = d[ia] / (d[ia] - d[ic])
        p_ab = a + t_ab * (b - a)
        p_ac = a + t_ac * (cc - a)
        if n_in == 1:       # the tip a, p_ab, p_ac
            pts = ((a, ia, -1, 0.0), (p_ab, ia, ib, t_ab), (p_ac, ia, ic, t_ac))
            _emit(pts, width, height, r, k, t, x, y, z, inv_w, source, cut, bary)
            _setup(r, x, y, z, width, height, bf, bu, coef, box)
        else:               # the quad p_ab, b, c, p_ac as two triangles
            pts = ((p_ab, ia, ib, t_ab), (b, ib, -1, 0.0), (cc, ic, -1, 0.0))
            _emit(pts, width, height, r, k, t, x, y, z, inv_w, source, cut, bary)
            pts = ((p_ab, ia, ib, t_ab), (cc, ic, -1, 0.0), (p_ac, ia, ic, t_ac))
            _emit(pts, width, height, r + 1, k + 1, t, x, y, z, inv_w, source, cut, bary)
            _setup(r, x, y, z, width, height, bf, bu, coef, box)
            _setup(r + 1, x, y, z, width, height, bf, bu, coef, box)



@njit(cache=True, inline="always", error_model="numpy")
def _emit(pts, width, height, r, k, t, x, y, z, inv_w, source, cut, bary):
    bary[k] = 0.0
    j = 0
    for point, from_, to, s in pts:
        _store(point, width, height, r, j, x, y, z, inv_w, True)
        # barycentrics: (1 − s) on the corner it leaves, s on the one it heads to
        if to < 0:
            bary[k, j, from_] = 1.0
        else:
            bary[k, j, from_] = 1.0 - s
            bary[k, j, to] = s
        j += 1  # noqa: SIM113 — numba kernel: the loop over a tuple of tuples is unrolled; a plain counter keeps it simple to compile
    source[r] = t
    cut[r] = k


class ScreenBuffers:
    """The arrays of :class:`ScreenTriangles`, kept and grown as needed."""

    def __init__(self):
        self._rows = self._cuts = -1

    def get(self, rows: int, cuts: int):
        if rows > self._rows:
            n = max(rows, int(self._rows * 1.5))
            self._x, self._y, self._z, self._w = (np.empty((n, 3)) for _ in range(4))
            self._source = np.empty(n, dtype=np.int64)
            self._cut = np.empty(n, dtype=np.int64)
            self._coef = np.empty((n, 12))
            self._box = np.empty((n, 5), dtype=np.int64)
            self._rows = n
        if cuts > self._cuts:
            self._bary = np.empty((max(cuts, int(self._cuts * 1.5), 16), 3, 3))
            self._cuts = len(self._bary)
        return (self._x[:rows], self._y[:rows], self._z[:rows], self._w[:rows],
                self._source[:rows], self._cut[:rows], self._bary[:cuts], self._coef[:rows],
                self._box[:rows])


def screen_triangles(prep, first: int, end: int, cull: bool = False, bias_factor: float = 0.0,
                     bias_units: float = 0.0, buffers: ScreenBuffers | None = None
                     ) -> ScreenTriangles:
    """Screen triangles for the prepared frame's source triangles ``first ≤ t < end``,
    ready for :func:`raster_cpu.rasterize`; fills ``prep.front`` for them. With
    ``cull`` back faces are dropped; the depth offset is for the hidden-line mode.
    The result lives in ``buffers`` (valid until their next use)."""
    pieces = _pieces(prep.clip, prep.positions, prep.triangles, first, end, prep.eye,
                     prep.view_dir, prep.orthographic, cull, prep.front)
    rows, cut_rows, total, cuts = _offsets(pieces)
    arrays = (buffers or ScreenBuffers()).get(total, cuts)
    _fill(prep.clip, prep.triangles, first, pieces, rows, cut_rows, prep.width, prep.height,
          bias_factor, bias_units, prep.front, *arrays)
    return ScreenTriangles(*arrays)
