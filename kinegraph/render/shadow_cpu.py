"""The CPU backend's shadow maps (see :mod:`kinegraph.render.shadow` for the model),
drawn cheaply in moving scenes.

A map holds, at each texel, the least depth of the casters' triangles over it: a
minimum, so it can be built in parts. :class:`ShadowMaps` keeps, for each light
whose frustum has not changed, the depth of the casters that did not move since
the last frame (the *still layer*); a frame copies that layer and draws only the
moving casters over it. The result is the same map, texel for texel, as drawing
everything: each triangle's depth depends on its own corners only.

The depth pass has its own set-up kernel (:func:`_depth_setup`): one pass over the
triangles that clips, projects, snaps and sets up edge functions exactly as
:func:`kinegraph.render.clip.screen_triangles` does for a triangle that needs no
cutting (the same functions, the same arithmetic), but keeps only what depth needs
— no barycentrics, no source rows — and bins by the pixel box, so triangles that
cover no texel centre (most of a finely tessellated caster, seen from the light)
are dropped before rasterization. The rare triangles crossing the near plane (a
spot light inside the scene) go through the general clipper.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
from numba import njit, prange

from kinegraph.render import raster_cpu as k
from kinegraph.render.clip import (
    BACK_OFFSET_FACTOR,
    BACK_OFFSET_UNITS,
    ScreenBuffers,
    _setup,
    _store,
    screen_triangles,
)
from kinegraph.render.prepare import to_clip
from kinegraph.render.shadow import MAP_SIZE, plan_shadows

_NO_MAPS = np.ones((1, 1, 1), dtype=np.float32)
_NO_FRUSTA = np.zeros((1, 18))
# the map is drawn as the picture's own clipper sees a world-space view: facing is
# judged against this direction (back sides take the back-face depth offset)
_VIEW_DIR = np.array([0.0, 0.0, -1.0])

SKIP, DRAW, CUT = 0, 1, 2


@njit(parallel=True, cache=True, error_model="numpy")
def _depth_setup(clip, pos, tris, view_dir, width, height, n_chunks, coef, box, state):
    """Screen set-up of every triangle for a depth pass into a width × height map:
    ``state`` DRAW (coef, box ready, some texel centre inside its box), SKIP (outside
    the frustum, or over no texel centre) or CUT (crosses the near plane: left to the
    general clipper). Row q of the outputs is triangle q. The corners go through a
    small scratch row per chunk of triangles: only what rasterization reads is kept."""
    tx, ty, tz = -view_dir[0], -view_dir[1], -view_dir[2]
    n = len(tris)
    for chunk in prange(n_chunks):
        x, y, z, inv_w = np.empty((1, 3)), np.empty((1, 3)), np.empty((1, 3)), np.empty((1, 3))
        for q in range(chunk * n // n_chunks, (chunk + 1) * n // n_chunks):
            state[q] = SKIP
            a, b, c = tris[q, 0], tris[q, 1], tris[q, 2]
            n_in = 0
            out_px = out_nx = out_py = out_ny = out_far = True
            for j in range(3):
                v = tris[q, j]
                cx, cy, cz, cw = clip[v, 0], clip[v, 1], clip[v, 2], clip[v, 3]
                if cz + cw > 0.0:
                    n_in += 1
                out_px = out_px and cx > cw
                out_nx = out_nx and cx < -cw
                out_py = out_py and cy > cw
                out_ny = out_ny and cy < -cw
                out_far = out_far and cz > cw
            if n_in == 0 or out_px or out_nx or out_py or out_ny or out_far:
                continue
            if n_in < 3:
                state[q] = CUT
                continue
            for j in range(3):
                _store(clip[tris[q, j]], width, height, 0, j, x, y, z, inv_w, False)
            # the pixel box as _setup finds it: none (most tiny triangles) ends here
            if (max(0.0, math.ceil(min(x[0, 0], x[0, 1], x[0, 2]) - 0.5))
                    > min(width - 1.0, math.floor(max(x[0, 0], x[0, 1], x[0, 2]) - 0.5))
                    or max(0.0, math.ceil(min(y[0, 0], y[0, 1], y[0, 2]) - 0.5))
                    > min(height - 1.0, math.floor(max(y[0, 0], y[0, 1], y[0, 2]) - 0.5))):
                continue
            # facing as the picture's clipper judges it in a world-space view
            ux, uy, uz = pos[b, 0] - pos[a, 0], pos[b, 1] - pos[a, 1], pos[b, 2] - pos[a, 2]
            vx, vy, vz = pos[c, 0] - pos[a, 0], pos[c, 1] - pos[a, 1], pos[c, 2] - pos[a, 2]
            nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
            if nx * tx + ny * ty + nz * tz >= 0.0:
                _setup(0, x, y, z, width, height, 0.0, 0.0, coef[q:q + 1], box[q:q + 1])
            else:
                _setup(0, x, y, z, width, height, 0.0 + BACK_OFFSET_FACTOR,
                       0.0 + BACK_OFFSET_UNITS, coef[q:q + 1], box[q:q + 1])
            if box[q, 1] >= box[q, 0] and box[q, 3] >= box[q, 2]:
                state[q] = DRAW


@njit(cache=True, error_model="numpy")
def _bins(state, box, band_rows, n_bands):
    """The DRAW triangles by band of ``band_rows`` rows, from their pixel boxes: CSR
    (offsets, items), each band's triangles in order."""
    count = np.zeros(n_bands + 1, dtype=np.int64)
    for q in range(len(state)):
        if state[q] == DRAW:
            for b in range(box[q, 2] // band_rows, box[q, 3] // band_rows + 1):
                count[b + 1] += 1
    for b in range(n_bands):
        count[b + 1] += count[b]
    fill = count[:-1].copy()
    items = np.empty(count[n_bands], dtype=np.int64)
    for q in range(len(state)):
        if state[q] == DRAW:
            for b in range(box[q, 2] // band_rows, box[q, 3] // band_rows + 1):
                items[fill[b]] = q
                fill[b] += 1
    return count, items


class _Rows:
    """Set-up arrays for a depth pass, kept and grown from frame to frame."""

    def __init__(self):
        self.n = -1

    def get(self, n: int):
        if n > self.n:
            m = max(n, int(self.n * 1.5))
            self.coef = np.empty((m, 12))
            self.box = np.empty((m, 5), dtype=np.int64)
            self.state = np.empty(m, dtype=np.uint8)
            self.n = m
        return self.coef[:n], self.box[:n], self.state[:n]


class ShadowMaps:
    """The CPU shadow maps of successive frames (one per renderer)."""

    def __init__(self):
        self._rows = _Rows()
        self._screen = ScreenBuffers()
        self._ids = np.empty((MAP_SIZE, MAP_SIZE), dtype=np.int32)
        self._last = None         # (positions, key, maps) of the last frame drawn
        self._previous = None     # the last frame's casters: {(mesh data id, matrix)}
        self._kept = []           # its mesh data, so that a compared id cannot be stale
        self._still = {}          # light slot → (frustum, still casters, depth, mesh data)
        self._frusta = {}         # light slot → the last frame's frustum (bytes)

    def draw(self, prep, lights, force: bool, chunks: int):
        """(maps (n, S, S) float32, frusta (n, 18)) of the frame ``prep`` under
        ``lights``, as :func:`kinegraph.render.shadow.plan_shadows` places them."""
        frusta = plan_shadows(prep, lights, force)
        if len(frusta) == 0:
            return _NO_MAPS, _NO_FRUSTA
        casters = [c for c in range(prep.n_opaque) if prep.casts[c]]
        keys = [(id(prep.objects[c][0]), prep.objects[c][1].tobytes()) for c in casters]
        # a still scene (the world-space arrays reused by prepare) under the same
        # lights keeps its maps: they do not depend on the camera
        key = (frusta.tobytes(), tuple(prep.casts))
        if self._last is not None and self._last[0] is prep.positions and self._last[1] == key:
            self._remember(prep, casters, keys)
            return self._last[2], frusta
        previous = self._previous or set()
        still = [c for c, kk in zip(casters, keys) if kk in previous]
        moving = [c for c, kk in zip(casters, keys) if kk not in previous]
        still_key = frozenset(kk for kk in keys if kk in previous)
        maps = self._next_maps(len(frusta))
        for s in range(len(frusta)):
            clip = to_clip(prep.positions, frusta[s, :16].reshape(4, 4))
            kept = self._still.get(s)
            if still and kept is not None and kept[0] == frusta[s].tobytes() and kept[1] == still_key:
                maps[s] = kept[2]
            elif still and self._frusta.get(s) == frusta[s].tobytes():
                # the light held still since the last frame: keep the still layer
                maps[s].fill(1.0)
                self._depth(prep, clip, _rows_of(prep, still), maps[s], chunks)
                # (its mesh data kept too: an id in still_key cannot be reused)
                self._still[s] = (frusta[s].tobytes(), still_key, maps[s].copy(),
                                  [prep.objects[c][0] for c in still])
            else:       # a light on the move (or nothing still): no layer worth keeping
                self._still.pop(s, None)
                maps[s].fill(1.0)
                self._depth(prep, clip, _rows_of(prep, still), maps[s], chunks)
            self._depth(prep, clip, _rows_of(prep, moving), maps[s], chunks)
        for s in [s for s in self._still if s >= len(frusta)]:
            del self._still[s]
        self._frusta = {s: frusta[s].tobytes() for s in range(len(frusta))}
        self._last = (prep.positions, key, maps)
        self._remember(prep, casters, keys)
        return maps, frusta

    def _next_maps(self, n: int) -> np.ndarray:
        """Room for n maps, taking turns between two buffers: the one the last frame
        returned stays as it is (a still frame may return it again), and the other
        is reused rather than allocated afresh (new pages cost a fault each)."""
        self._turn = 1 - getattr(self, "_turn", 0)
        buffers = self.__dict__.setdefault("_buffers", [None, None])
        if buffers[self._turn] is None or len(buffers[self._turn]) != n:
            buffers[self._turn] = np.empty((n, MAP_SIZE, MAP_SIZE), dtype=np.float32)
        return buffers[self._turn]

    def _remember(self, prep, casters, keys) -> None:
        self._previous = set(keys)
        self._kept = [prep.objects[c][0] for c in casters]

    def _depth(self, prep, clip, tris, depth, chunks) -> None:
        """Draw triangles ``tris`` (rows of vertex indices) into ``depth`` (min)."""
        if len(tris) == 0:
            return
        coef, box, state = self._rows.get(len(tris))
        _depth_setup(clip, prep.positions, tris, _VIEW_DIR, MAP_SIZE, MAP_SIZE, 4 * chunks, coef,
                     box, state)
        offsets, items = _bins(state, box, k.BAND_ROWS, (MAP_SIZE + k.BAND_ROWS - 1) // k.BAND_ROWS)
        if len(items):
            k.rasterize(coef, box, offsets, items, MAP_SIZE, k.BAND_ROWS, chunks, depth, self._ids)
        cut = np.flatnonzero(state == CUT)
        if len(cut):   # near-plane crossings: the general clipper cuts them
            part = np.ascontiguousarray(tris[cut])
            view = SimpleNamespace(clip=clip, positions=prep.positions, triangles=part,
                                   eye=np.zeros(3), view_dir=_VIEW_DIR, orthographic=True,
                                   front=np.empty(len(part), dtype=np.bool_), width=MAP_SIZE,
                                   height=MAP_SIZE)
            st = screen_triangles(view, 0, len(part), False, 0.0, 0.0, self._screen)
            if len(st):
                offsets, items = k.bin_bands(st.x, st.y, MAP_SIZE, MAP_SIZE, k.BAND_ROWS)
                k.rasterize(st.coef, st.box, offsets, items, MAP_SIZE, k.BAND_ROWS, chunks,
                            depth, self._ids)


def _rows_of(prep, objects) -> np.ndarray:
    """The triangle rows of ``objects`` (indices into ``prep.objects``), in order."""
    if not objects:
        return prep.triangles[:0]
    off = prep.triangle_offsets
    if len(objects) == 1:
        return prep.triangles[off[objects[0]]:off[objects[0] + 1]]
    return np.ascontiguousarray(np.concatenate([prep.triangles[off[c]:off[c + 1]] for c in objects]))
