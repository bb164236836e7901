"""The GL backend's resources, kept across frames: surface programs, the colour
framebuffer, meshes' buffers, textures and shadow maps.

:class:`GlResources` is the base class of :class:`~kinegraph.render.gl_backend.GlBackend`
that makes and keeps them on its moderngl context (``ctx``, made by the backend):

* surface programs, compiled once per shading mode, light set, camera type, colour
  source and texturing (:mod:`kinegraph.render.gl_shaders`);
* meshes' vertex and index buffers (:class:`GpuMesh`), uploaded once and kept by mesh
  identity, released when the :class:`~kinegraph.render.prepare.MeshCache` lets the
  mesh go;
* textures, the mip chain of :mod:`kinegraph.render.texture_maps` (at most
  ``TEXTURE_CAPACITY``, least recently used dropped first);
* the casting lights' depth maps, MAP_SIZE² texels each (see
  :mod:`kinegraph.render.shadow`), and their uniforms.

Matrices go to GLSL column-major (:func:`mat4`); the picture and the maps are drawn
upside down (:data:`FLIP_Y`, see :meth:`GlBackend._draw`).
"""

from __future__ import annotations

import numpy as np

from kinegraph.render.gl_shaders import FLAT_GEOMETRY, FRAGMENT, MAX_SHADOWS, VERTEX, shader_source
from kinegraph.render.shadow import MAP_SIZE, closed_outward
from kinegraph.render.texture_maps import mip_chain

#: GL textures kept across frames (by Texture.key); the least recently used go first.
TEXTURE_CAPACITY = 64

#: y flipped: the picture and the shadow maps are drawn upside down (see GlBackend._draw).
FLIP_Y = np.diag([1.0, -1.0, 1.0, 1.0])


def mat4(m: np.ndarray) -> bytes:
    return np.ascontiguousarray(m.T, dtype="f4").tobytes()   # GLSL wants column-major


class GpuMesh:
    """A mesh's buffers on the GL side, and its vertex arrays per program."""

    def __init__(self, ctx, data):
        self.data = data
        n = len(data.vertices)
        self.pos = ctx.buffer(data.vertices.astype("f4").tobytes())
        self.nrm = ctx.buffer(data.normals.astype("f4").tobytes())
        vc = data.vertex_colors if data.vertex_colors is not None else np.zeros((n, 3))
        self.col = ctx.buffer(vc.astype("f4").tobytes())
        uv = data.uvs if data.uvs is not None else np.zeros((n, 2))
        self.uv = ctx.buffer(uv.astype("f4").tobytes())
        self.tris = ctx.buffer(data.triangles.astype("i4").tobytes())
        self.tris_mirrored = ctx.buffer(data.triangles_mirrored.astype("i4").tobytes())
        self.faces = None
        if data.face_colors is not None:
            fc = np.zeros((len(data.triangles), 4), dtype="f4")
            fc[:, :3] = data.face_colors
            self.faces = ctx.buffer(fc.tobytes())
        self.edges = None       # index buffers of the feature and of all edges, made on use
        self.all_edges = None
        self.vaos = {}

    def vao(self, ctx, key, program, kind: str):
        vao = self.vaos.get(key)
        if vao is None:
            if kind == "lines":
                if self.edges is None:
                    self.edges = ctx.buffer(self.data.edges.astype("i4").tobytes())
                vao = ctx.vertex_array(program, [(self.pos, "3f", "in_pos")],
                                       index_buffer=self.edges)
            elif kind == "all-lines":
                if self.all_edges is None:
                    self.all_edges = ctx.buffer(self.data.all_edges.astype("i4").tobytes())
                vao = ctx.vertex_array(program, [(self.pos, "3f", "in_pos")],
                                       index_buffer=self.all_edges)
            else:
                content = [(buf, "3f", name) for buf, name in
                           ((self.pos, "in_pos"), (self.nrm, "in_normal"), (self.col, "in_color"))
                           if name in program]
                if "in_uv" in program:
                    content.append((self.uv, "2f", "in_uv"))
                vao = ctx.vertex_array(program, content,
                                       index_buffer=self.tris_mirrored if kind == "mirrored"
                                       else self.tris)
            self.vaos[key] = vao
        return vao

    def release(self):
        for vao in self.vaos.values():
            vao.release()
        for buf in (self.pos, self.nrm, self.col, self.uv, self.tris, self.tris_mirrored, self.faces,
                    self.edges, self.all_edges):
            if buf is not None:
                buf.release()



class GlResources:
    """Programs, buffers, textures and shadow maps of a GL backend (see the module
    docstring); it reads the context and the caches the backend's ``__init__`` makes."""

    def _program(self, shading: str, kinds: tuple, ortho: bool = False, color_source: int = 0,
                 shadowed: tuple = (), textured: bool = False):
        """The surface program for a shading mode, a light set (and which lights have
        shadow maps), the camera type, a colour source and whether a texture
        multiplies it (compiled once, then kept)."""
        key = (shading, kinds, ortho, color_source, shadowed, textured)
        prog = self._surface_programs.get(key)
        if prog is None:
            args = (kinds, ortho, color_source, shadowed, textured)
            stages = dict(vertex_shader=shader_source(shading, VERTEX, *args),
                          fragment_shader=shader_source(shading, FRAGMENT, *args))
            if shading == "flat":
                stages["geometry_shader"] = shader_source(shading, FLAT_GEOMETRY, *args)
            prog = self._surface_programs[key] = self.ctx.program(**stages)
        return prog

    # ------------------------------------------------------------- buffers
    def _framebuffer(self, w: int, h: int, dtype: str):
        key = (w, h, dtype)
        if self._fbo_key != key:
            if self._fbo is not None:
                for att in (*self._fbo.color_attachments, self._fbo.depth_attachment):
                    att.release()
                self._fbo.release()
            color = self.ctx.texture((w, h), 4, dtype=dtype)
            depth = self.ctx.depth_renderbuffer((w, h))
            self._fbo = self.ctx.framebuffer(color_attachments=[color], depth_attachment=depth)
            self._fbo_key = key
        return self._fbo

    def _gpu_mesh(self, data) -> GpuMesh:
        """The mesh's GL buffers, uploaded on first use; those of meshes the mesh
        cache has let go are released."""
        for old in self.meshes.evicted:
            gm = self._gpu.pop(id(old.mesh), None)
            if gm is not None and gm.data is old:
                gm.release()
            elif gm is not None:
                self._gpu[id(old.mesh)] = gm
        self.meshes.evicted.clear()
        key = id(data.mesh)
        gm = self._gpu.get(key)
        if gm is not None and gm.data is data:
            return gm
        if gm is not None:
            gm.release()
        gm = self._gpu[key] = GpuMesh(self.ctx, data)
        return gm

    def _texture(self, texture):
        """The GL texture of a kinegraph Texture: the mip chain of
        :mod:`kinegraph.render.texture_maps` uploaded level by level (not the
        driver's own mipmaps), so both backends filter the same texels."""
        gl = self._gl
        key = texture.key
        tex = self._textures.pop(key, None)
        if tex is None:
            chain = mip_chain(texture)
            base = chain[0]
            tex = self.ctx.texture((base.shape[1], base.shape[0]), 4, base.tobytes())
            if len(chain) > 1:
                tex.build_mipmaps(0, len(chain) - 1)     # allocates the levels
                for level, pixels in enumerate(chain[1:], start=1):
                    tex.write(pixels.tobytes(), level=level)
                tex.filter = (gl.LINEAR_MIPMAP_LINEAR, gl.LINEAR)
            elif texture.filter == "nearest":
                tex.filter = (gl.NEAREST, gl.NEAREST)
            else:
                tex.filter = (gl.LINEAR, gl.LINEAR)
            tex.repeat_x = tex.repeat_y = texture.wrap == "repeat"   # else clamp to edge
            while len(self._textures) >= TEXTURE_CAPACITY:
                self._textures.pop(next(iter(self._textures))).release()
        self._textures[key] = tex      # now the most recently used
        return tex

    # ---------------------------------------------------------- shadow maps
    def _shadow_maps(self, p, frusta):
        """Render each casting light's depth map (see :mod:`kinegraph.render.shadow`)
        from the opaque objects that cast, into depth textures of MAP_SIZE²."""
        gl = self._gl
        ctx = self.ctx
        while len(self._shadow_targets) < len(frusta):
            tex = ctx.depth_texture((MAP_SIZE, MAP_SIZE))
            tex.compare_func = ""           # read depths with texelFetch, compare in GLSL
            tex.filter = (gl.NEAREST, gl.NEAREST)
            tex.repeat_x = tex.repeat_y = False   # clamped at the edges, as the CPU's taps
            self._shadow_targets.append((tex, ctx.framebuffer(depth_attachment=tex)))
        prog = self._shadow_program
        ctx.disable(gl.BLEND | gl.CULL_FACE)
        ctx.enable(gl.DEPTH_TEST)
        ctx.depth_func = "<"
        ctx.polygon_offset = (0.0, 0.0)
        # a closed mesh's faces turned from the light never show in its map: culled,
        # they cost nothing (a software GL pays per triangle). The map is flipped as
        # the picture, so faces towards the light wind clockwise there.
        ctx.front_face = "cw"
        ctx.cull_face = "back"
        for s, row in enumerate(frusta):
            tex, fbo = self._shadow_targets[s]
            fbo.depth_mask = True
            fbo.use()
            ctx.viewport = (0, 0, MAP_SIZE, MAP_SIZE)
            fbo.clear(depth=1.0)
            # flipped as the picture is, so that texel row 0 is the map's top row
            prog["light_vp"].write(mat4(FLIP_Y @ row[:16].reshape(4, 4)))
            for k in range(p.n_opaque):
                if not p.casts[k]:
                    continue
                data, m, _ = p.objects[k]
                gm = self._gpu_mesh(data)
                kind = "mirrored" if np.linalg.det(m[:3, :3]) < 0 else "plain"
                prog["model"].write(mat4(m))
                if self._closed_mesh(data):   # (mirrored indices keep the outside out)
                    ctx.enable(gl.CULL_FACE)
                else:
                    ctx.disable(gl.CULL_FACE)
                gm.vao(ctx, (id(prog), kind), prog, kind).render(gl.TRIANGLES)
        ctx.disable(gl.CULL_FACE)

    def _closed_mesh(self, data) -> bool:
        """Whether a mesh is closed with its outside out (:func:`shadow.closed_outward`),
        found once per mesh; the MeshData is kept, so that an id cannot be stale."""
        known = getattr(self, "_closed", None)
        if known is None:
            known = self._closed = {}
        hit = known.get(id(data))
        if hit is None or hit[0] is not data:
            if len(known) > 256:
                known.clear()
            hit = known[id(data)] = (data, closed_outward(data.vertices, data.triangles))
        return hit[1]

    def _shadow_uniforms(self, prog, frusta):
        if frusta is None or len(frusta) == 0 or "shadow_vp" not in prog:
            return
        n = prog["shadow_vp"].array_length
        vps = np.zeros((MAX_SHADOWS, 4, 4), dtype="f4")
        texels = np.zeros((MAX_SHADOWS, 2), dtype="f4")
        for s, row in enumerate(frusta):
            vps[s] = row[:16].reshape(4, 4).T     # column-major
            texels[s] = row[16], row[17]
            self._shadow_targets[s][0].use(location=1 + s)
        prog["shadow_vp"].write(vps[:n].tobytes())
        if "shadow_texel" in prog:
            prog["shadow_texel"].write(texels[:prog["shadow_texel"].array_length].tobytes())
        if "shadow_maps" in prog:
            units = prog["shadow_maps"].array_length
            prog["shadow_maps"].value = tuple(range(1, 1 + units)) if units > 1 else 1
