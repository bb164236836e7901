"""The CPU backend: prepared arrays → clipped screen triangles → numba kernels.

It keeps, across the frames of a film, the compiled kernels (numba's on-disk cache
and this process), its depth/visibility/colour buffers for the last size, and the
per-mesh data (normals, edges) of recently drawn meshes.
"""

from __future__ import annotations

from types import SimpleNamespace

# (OMP_WAIT_POLICY=PASSIVE, which keeps numba's idle workers from spinning, is set
# in kinegraph/__init__.py, before any kernel can start the thread pool.)
import numba
import numpy as np

from kinegraph.render import lines as line_kernels
from kinegraph.render import raster_cpu as k
from kinegraph.render.clip import ScreenBuffers, screen_triangles
from kinegraph.render.image import background_rows
from kinegraph.render.prepare import MeshCache, parse_background, prepare, to_clip
from kinegraph.render.shadow import MAP_SIZE, caster_triangles, plan_shadows
from kinegraph.render.texture_maps import TexturePack

SURFACE_MODES = {"flat": k.FLAT, "gouraud": k.GOURAUD, "phong": k.PHONG}
_NO_FACES = np.zeros((1, 9))
_NO_VERTICES = np.zeros((1, 12))
_NO_MAPS = np.ones((1, 1, 1), dtype=np.float32)
_NO_FRUSTA = np.zeros((1, 18))


class CpuBackend:
    """Draws frames with the numba rasterizer (see :mod:`raster_cpu`)."""

    name = "cpu"

    def __init__(self):
        self.meshes = MeshCache()
        self._screen = ScreenBuffers()
        self._size = None
        self._packs = {}        # texture keys → TexturePack, the last few frames' sets

    def _buffers(self, width: int, height: int):
        if self._size != (width, height):
            self._depth = np.empty((height, width), dtype=np.float32)
            self._ids = np.empty((height, width), dtype=np.int32)
            self._color = np.empty((height, width, 4), dtype=np.float32)
            self._size = (width, height)
        return self._depth, self._ids, self._color

    def draw(self, frame, width: int, height: int, factor: int, shading: str, alpha: bool,
             cull: bool, line_color, edges: str = "feature", shadows: bool = False
             ) -> np.ndarray:
        w, h = width * factor, height * factor
        top, bottom = parse_background(frame.background)
        prep = prepare(frame, w, h, self.meshes, facing=False)   # clipping fills prep.front
        self.meshes.evicted.clear()
        depth, ids, color = self._buffers(w, h)
        chunks = numba.get_num_threads()
        k.clear(color, background_rows(top, bottom, h).astype(np.float64), alpha, depth, ids,
                chunks)
        if shading in SURFACE_MODES:
            maps, frusta = self._shadow_maps(prep, frame.lights, shadows, chunks)
            self._surfaces(prep, SURFACE_MODES[shading], cull, depth, ids, color, chunks, maps,
                           frusta)
        else:
            self._lines(prep, shading == "hidden-line", cull, factor, line_color, top, bottom,
                        depth, ids, color, chunks, edges)
        out = np.empty((height, width, 4 if alpha else 3), dtype=np.uint8)
        k.finish(color, factor, alpha, out, chunks)
        return out

    # ------------------------------------------------------------- shadows
    def _shadow_maps(self, prep, lights, force, chunks):
        """The frame's shadow maps (see :mod:`kinegraph.render.shadow`), rasterized
        by the picture's own kernels from each light, and their frusta."""
        frusta = plan_shadows(prep, lights, force)
        if len(frusta) == 0:
            return _NO_MAPS, _NO_FRUSTA
        # a still scene (the world-space arrays reused by prepare) under the same
        # lights keeps its maps: they do not depend on the camera
        key = (frusta.tobytes(), tuple(prep.casts))
        last = getattr(self, "_last_maps", None)
        if last is not None and last[0] is prep.positions and last[1] == key:
            return last[2], frusta
        tris = caster_triangles(prep.triangles, prep.triangle_offsets, prep.casts, prep.n_opaque)
        maps = np.empty((len(frusta), MAP_SIZE, MAP_SIZE), dtype=np.float32)
        if getattr(self, "_map_ids", None) is None:
            self._map_ids = np.empty((MAP_SIZE, MAP_SIZE), dtype=np.int32)
            self._map_screen = ScreenBuffers()
        front = np.empty(len(tris), dtype=np.bool_)
        for s in range(len(frusta)):
            view = SimpleNamespace(
                clip=to_clip(prep.positions, frusta[s, :16].reshape(4, 4)),
                positions=prep.positions, triangles=tris, eye=np.zeros(3),
                view_dir=np.array([0.0, 0.0, -1.0]), orthographic=True, front=front,
                width=MAP_SIZE, height=MAP_SIZE)
            maps[s].fill(1.0)
            st = screen_triangles(view, 0, len(tris), False, 0.0, 0.0, self._map_screen)
            if len(st) == 0:
                continue
            offsets, items = k.bin_bands(st.x, st.y, MAP_SIZE, MAP_SIZE, k.BAND_ROWS)
            k.rasterize(st.coef, st.box, offsets, items, MAP_SIZE, k.BAND_ROWS, chunks, maps[s],
                        self._map_ids)
        self._last_maps = (prep.positions, key, maps)
        return maps, frusta

    # ------------------------------------------------------------ surfaces
    def _surfaces(self, prep, mode, cull, depth, ids, color, chunks, maps=_NO_MAPS,
                  frusta=_NO_FRUSTA):
        flat_rgb, vert_light = _NO_FACES, _NO_VERTICES
        if mode == k.FLAT and len(prep.triangles):
            flat_rgb = np.empty((len(prep.triangles), 9))
        elif mode == k.GOURAUD and len(prep.positions):
            vert_light = np.empty((len(prep.positions), 12))
            k.shade_vertices(prep.positions, prep.normals, prep.vertex_object,
                             prep.object_materials, prep.lights, prep.eye, prep.view_dir,
                             prep.orthographic, vert_light, maps, frusta)
        pack = self._textures(prep.textures)
        for first, end, opacity, _ in prep.passes:
            st = self._raster(prep, first, end, cull, depth, ids, chunks, 0.0, 0.0)
            if st is None:
                continue
            if mode == k.FLAT:      # after clipping: it decided which side we see
                k.shade_faces(prep.triangles, prep.positions, prep.vertex_colors,
                              prep.face_colors, prep.triangle_object,
                              prep.object_uses_vertex_colors, prep.object_materials, prep.front,
                              prep.lights, prep.eye, prep.view_dir, prep.orthographic, first, end,
                              flat_rgb, maps, frusta)
            k.resolve(mode, ids, st.x, st.y, st.inv_w, st.source, st.cut, st.bary,
                      prep.triangles, prep.positions, prep.normals, prep.vertex_colors,
                      prep.face_colors, prep.triangle_object, prep.object_uses_vertex_colors,
                      prep.object_materials, prep.front, flat_rgb, vert_light, prep.lights,
                      prep.eye, prep.view_dir, prep.orthographic, color, opacity, chunks, maps,
                      frusta, prep.uvs, prep.object_textures, pack.texels, pack.levels, pack.info)

    def _textures(self, textures) -> TexturePack:
        """The frame's textures packed for the kernels (the last few packs are kept)."""
        key = tuple(t.key for t in textures)
        packs = self._packs
        pack = packs.pop(key, None)
        if pack is None:
            pack = TexturePack(textures)
            while len(packs) >= 4:
                packs.pop(next(iter(packs)))
        packs[key] = pack           # now the most recently used
        return pack

    def _raster(self, prep, first, end, cull, depth, ids, chunks, bias_factor, bias_units):
        if first > 0:       # a later pass: forget the triangles of the one before
            ids.fill(-1)
        st = screen_triangles(prep, first, end, cull, bias_factor, bias_units, self._screen)
        if len(st) == 0:
            return None
        offsets, items = k.bin_bands(st.x, st.y, prep.width, prep.height, k.BAND_ROWS)
        k.rasterize(st.coef, st.box, offsets, items, prep.height, k.BAND_ROWS, chunks, depth, ids)
        return st

    # --------------------------------------------------------------- lines
    def _lines(self, prep, hidden, cull, factor, line_color, top, bottom, depth, ids, color,
               chunks, edges="feature"):
        if hidden and prep.passes and prep.passes[0][3] == -1:   # opaque objects hide edges
            first, end, _, _ = prep.passes[0]
            self._raster(prep, first, end, cull, depth, ids, chunks,
                         line_kernels.OFFSET_FACTOR, line_kernels.OFFSET_UNITS)
        edges, owners = line_kernels.edge_arrays(prep, edges)
        if len(edges) == 0:
            return
        x0, y0, z0, x1, y1, z1, index = line_kernels.screen_segments(prep.clip, edges, prep.width,
                                                                    prep.height)
        rgb = np.asarray(line_color if line_color is not None
                         else line_kernels.contrast_color(top, bottom), dtype=np.float64)
        rgb = np.ascontiguousarray(np.broadcast_to(rgb, (len(index), 3)))
        alpha = np.ascontiguousarray(prep.object_materials[owners[index], 7])
        line_kernels.draw_segments(x0, y0, z0, x1, y1, z1, rgb, alpha, factor, depth, hidden, color)
