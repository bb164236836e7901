"""The GL backend: moderngl on a standalone EGL context (Mesa's llvmpipe on a
machine without a GPU, the GPU's driver where there is one).

It draws what the CPU backend draws, in the same order and with the same formulas:
the lighting GLSL (:mod:`kinegraph.render.gl_shaders`) restates :func:`kinegraph.render.shading.surface_light`
line by line; flat shading lights each triangle once at its centroid (in a
geometry shader); translucent objects get a depth pre-pass and then one blended
colour pass, so only each object's nearest surface is blended, as on the CPU.
Meshes are uploaded once and kept (by mesh identity) across frames; the programs,
buffers, textures and shadow maps kept are :mod:`kinegraph.render.gl_resources`.
"""

from __future__ import annotations

import ctypes.util

import numpy as np

from kinegraph.errors import RenderError
from kinegraph.render import lines as line_rules
from kinegraph.render.gl_resources import FLIP_Y, GlResources, GpuMesh, mat4
from kinegraph.render.gl_shaders import (
    BACKGROUND_FRAGMENT,
    BACKGROUND_VERTEX,
    DOWNSAMPLE_FRAGMENT,
    LINE_FRAGMENT,
    LINE_VERTEX,
    MAX_LIGHTS,
    MAX_SHADOWS,
    SHADOW_FRAGMENT,
    SHADOW_VERTEX,
    TEXTURE_UNIT,
)
from kinegraph.render.image import to_uint8
from kinegraph.render.prepare import MeshCache, parse_background, plan
from kinegraph.render.shading import specular_cutoff
from kinegraph.render.shadow import SHADOW_COLUMN, plan_shadows


def gl_unavailable_reason() -> str | None:
    """Why GL surely cannot start here (None when it may: try it)."""
    try:
        import moderngl  # noqa: F401 — only to learn whether it is installed, on first use: start-up speed
    except ImportError:
        return "moderngl is not installed (pip install moderngl)"
    if ctypes.util.find_library("EGL") is None:
        return ("libEGL is not installed (Debian: apt-get install libegl1 libegl-mesa0 "
                "libgl1-mesa-dri)")
    return None


def _color_source(data) -> int:
    return 1 if data.vertex_colors is not None else 2 if data.face_colors is not None else 0


def _kinds(p) -> tuple:
    return tuple(int(k) for k in p.lights[:, 0])


def _shadowed(p) -> tuple:
    return tuple(int(k) - 1 for k in p.lights[:, SHADOW_COLUMN])


class GlBackend(GlResources):
    """Draws frames with OpenGL 4.3+ through moderngl."""

    name = "gl"
    max_lights = MAX_LIGHTS   # lights a frame may have (the shaders' uniform array)
    max_shadows = MAX_SHADOWS  # casting lights a frame may have

    def __init__(self, capacity: int = 256):
        reason = gl_unavailable_reason()
        if reason is not None:
            raise RenderError(f"the GL renderer cannot start: {reason}; use backend='cpu'")
        import moderngl  # imported on first use: start-up speed, and it may be missing

        self._gl = moderngl
        try:
            self.ctx = moderngl.create_standalone_context(backend="egl", require=430)
        except Exception as exc:  # noqa: BLE001 - every failure means the same to the user
            raise RenderError(f"the GL renderer cannot start: no OpenGL 4.3 context on EGL "
                              f"({' '.join(str(exc).split())}); install libegl1 libegl-mesa0 "
                              "libgl1-mesa-dri or use backend='cpu'") from None
        ctx = self.ctx
        self._surface_programs = {}
        self._line_program = ctx.program(vertex_shader=LINE_VERTEX, fragment_shader=LINE_FRAGMENT)
        self._background = ctx.program(vertex_shader=BACKGROUND_VERTEX,
                                       fragment_shader=BACKGROUND_FRAGMENT)
        quad = np.array([-1, -1, 1, -1, -1, 1, 1, 1], dtype="f4")
        self._quad_buffer = ctx.buffer(quad.tobytes())
        self._quad = ctx.vertex_array(self._background, [(self._quad_buffer, "2f", "in_vert")])
        self._downsample = ctx.program(vertex_shader=BACKGROUND_VERTEX,
                                       fragment_shader=DOWNSAMPLE_FRAGMENT)
        self._downsample_quad = ctx.vertex_array(self._downsample,
                                                 [(self._quad_buffer, "2f", "in_vert")])
        self._small = None
        self._small_key = None
        self._no_faces = ctx.buffer(np.zeros(4, dtype="f4").tobytes())
        self.meshes = MeshCache(capacity)
        self._gpu: dict[int, GpuMesh] = {}
        self._fbo = None
        self._fbo_key = None
        self._shadow_program = ctx.program(vertex_shader=SHADOW_VERTEX,
                                           fragment_shader=SHADOW_FRAGMENT)
        self._shadow_targets = []     # (depth texture, framebuffer) per shadow map
        self._maps_key = None         # what the maps in them show
        self._textures = {}           # Texture.key → GL texture, oldest first

    # --------------------------------------------------------------- frame
    def draw(self, frame, width: int, height: int, factor: int, shading: str, alpha: bool,
             cull: bool, line_color, edges: str = "feature", shadows: bool = False
             ) -> np.ndarray:
        # several contexts may live in one process (one per Renderer): make ours current
        with self.ctx:
            return self._draw(frame, width, height, factor, shading, alpha, cull, line_color,
                              edges, shadows)

    def _draw(self, frame, width, height, factor, shading, alpha, cull, line_color,
              edges="feature", shadows=False):
        gl = self._gl
        ctx = self.ctx
        w, h = width * factor, height * factor
        top, bottom = parse_background(frame.background)
        p = plan(frame, w, h, self.meshes)
        if len(frame.lights) > MAX_LIGHTS:
            raise RenderError(f"the frame has {len(frame.lights)} lights; the GL renderer takes "
                              f"at most {MAX_LIGHTS} (the CPU renderer takes any number)")
        frusta = plan_shadows(p, frame.lights, shadows) if shading in ("flat", "gouraud",
                                                                       "phong") else None
        if frusta is not None and len(frusta) > MAX_SHADOWS:
            raise RenderError(f"the frame has {len(frusta)} lights that cast shadows; the GL "
                              f"renderer takes at most {MAX_SHADOWS} (the CPU renderer any number)")
        if frusta is not None and len(frusta):
            # the maps of a still scene under the same lights do not depend on the camera
            casters = [(data, m.tobytes()) for (data, m, _), c in
                       zip(p.objects[:p.n_opaque], p.casts) if c]
            key = (frusta.tobytes(), [id(d) for d, _ in casters], [b for _, b in casters])
            if self._maps_key is None or self._maps_key[0] != key:
                self._shadow_maps(p, frusta)
                # the MeshData themselves are kept, so that a compared id cannot be stale
                self._maps_key = (key, [d for d, _ in casters])
        precise = factor > 1 or alpha
        fbo = self._framebuffer(w, h, "f4" if precise else "f1")
        fbo.use()
        ctx.viewport = (0, 0, w, h)
        ctx.disable(gl.BLEND | gl.CULL_FACE)
        ctx.disable(gl.DEPTH_TEST)
        fbo.color_mask = (True, True, True, True)
        fbo.depth_mask = True
        ctx.polygon_offset = (0.0, 0.0)
        if alpha:
            fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
        elif np.array_equal(top, bottom):
            fbo.clear(*(float(c) for c in top), 1.0, depth=1.0)
        else:
            fbo.clear(0.0, 0.0, 0.0, 1.0, depth=1.0)
            self._background["top"].value = tuple(top)
            self._background["bottom"].value = tuple(bottom)
            self._quad.render(gl.TRIANGLE_STRIP)
        ctx.enable(gl.DEPTH_TEST)
        ctx.depth_func = "<"
        ctx.blend_func = (gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA, gl.ONE, gl.ONE_MINUS_SRC_ALPHA)
        if cull:
            ctx.enable(gl.CULL_FACE)
            ctx.cull_face = "back"
        # the picture is drawn upside down (y flipped in FLIP_Y) so that GL's first
        # row is the image's top and the pixels come back without a copy; the flip
        # turns counter-clockwise triangles clockwise on screen
        ctx.front_face = "cw"
        if shading in ("flat", "gouraud", "phong"):
            self._surfaces(p, shading, fbo, frusta)
        else:
            self._lines(p, shading == "hidden-line", factor, line_color, top, bottom, fbo, edges)
        ctx.finish()
        if precise:
            if factor > 1:      # filter on the GL side: reading back 16× the pixels is slow
                fbo = self._filtered(fbo, width, height, factor)
            data = np.frombuffer(fbo.read(components=4, dtype="f4"), dtype=np.float32)
            return to_uint8(data.reshape(height, width, 4), 1, alpha)
        pixels = bytearray(w * h * 3)          # writable, unlike bytes
        fbo.read_into(pixels, components=3, dtype="f1")
        return np.frombuffer(pixels, dtype=np.uint8).reshape(h, w, 3)

    def _filtered(self, fbo, width: int, height: int, factor: int):
        """The supersampled picture box-filtered into a float framebuffer of the
        final size."""
        gl = self._gl
        if self._small_key != (width, height):
            if self._small is not None:
                self._small.color_attachments[0].release()
                self._small.release()
            self._small = self.ctx.framebuffer(
                color_attachments=[self.ctx.texture((width, height), 4, dtype="f4")])
            self._small_key = (width, height)
        self._small.use()
        self.ctx.viewport = (0, 0, width, height)
        self.ctx.disable(gl.DEPTH_TEST | gl.BLEND | gl.CULL_FACE)
        fbo.color_attachments[0].use(location=0)
        self._downsample["samples"].value = 0
        self._downsample["factor"].value = factor
        self._downsample_quad.render(gl.TRIANGLE_STRIP)
        self.ctx.finish()
        return self._small

    @staticmethod
    def _color_writes(fbo, on: bool):
        # moderngl applies a framebuffer's masks when it is bound
        fbo.color_mask = (on, on, on, on)
        fbo.use()

    def _common_uniforms(self, prog, p):
        if "lights" in prog:
            # the compiler trims the array to the elements the light blocks read
            rows = np.zeros((4 * MAX_LIGHTS, 4), dtype="f4")
            rows[:4 * len(p.lights)] = p.lights.reshape(-1, 4)
            prog["lights"].write(rows[:prog["lights"].array_length].tobytes())
        for name, value in (("view_projection", mat4(FLIP_Y @ p.view_projection)),
                            ("eye", p.eye.astype("f4").tobytes()),
                            ("view_dir", p.view_dir.astype("f4").tobytes())):
            if name in prog:
                prog[name].write(value)

    def _object_uniforms(self, prog, gm, m, material):
        prog["model"].write(mat4(m))
        if "normal_matrix" in prog:
            prog["normal_matrix"].write(
                np.ascontiguousarray(np.linalg.inv(m[:3, :3]), dtype="f4").tobytes())
            # inv(M)ᵀ written column-major is inv(M) row-major: the bytes above
        for name, value in (("material", (material.ambient, material.diffuse, material.specular,
                                          material.shininess)),
                            ("emissive", tuple(material.emissive)),
                            ("base_color", tuple(material.color)),
                            ("opacity", float(material.opacity)),
                            ("spec_cutoff", specular_cutoff(material.shininess))):
            if name in prog:
                prog[name].value = value
        (gm.faces or self._no_faces).bind_to_storage_buffer(0)

    def _surfaces(self, p, shading, fbo, frusta=None):
        gl = self._gl
        kinds = _kinds(p)
        shadowed = _shadowed(p) if frusta is not None and len(frusta) else ()
        ready = set()
        for k, (data, m, material) in enumerate(p.objects):
            texture = getattr(material, "texture", None)
            prog = self._program(shading, kinds, p.orthographic, _color_source(data), shadowed,
                                 texture is not None)
            if id(prog) not in ready:
                self._common_uniforms(prog, p)
                self._shadow_uniforms(prog, frusta)
                ready.add(id(prog))
            gm = self._gpu_mesh(data)
            kind = "mirrored" if np.linalg.det(m[:3, :3]) < 0 else "plain"
            vao = gm.vao(self.ctx, (id(prog), kind), prog, kind)
            self._object_uniforms(prog, gm, m, material)
            if "receive_shadows" in prog:
                prog["receive_shadows"].value = bool(p.receives[k])
            if texture is not None and "base_texture" in prog:
                self._texture(texture).use(location=TEXTURE_UNIT)
                prog["base_texture"].value = TEXTURE_UNIT
            if k < p.n_opaque:
                vao.render(gl.TRIANGLES)
                continue
            # translucent: the object's nearest surface first into depth, then its
            # colour blended where it is that surface
            self._color_writes(fbo, False)
            self.ctx.depth_func = "<"
            vao.render(gl.TRIANGLES)
            self._color_writes(fbo, True)
            self.ctx.depth_func = "<="
            self.ctx.enable(gl.BLEND)
            vao.render(gl.TRIANGLES)
            self.ctx.disable(gl.BLEND)
            self.ctx.depth_func = "<"

    def _lines(self, p, hidden, factor, line_color, top, bottom, fbo, edges="feature"):
        gl = self._gl
        ctx = self.ctx
        if hidden and p.n_opaque:
            prog = self._program("phong", (), p.orthographic, 0)
            self._common_uniforms(prog, p)
            self._color_writes(fbo, False)
            # units: the depth buffer's resolution is 2⁻²⁴
            ctx.polygon_offset = (line_rules.OFFSET_FACTOR, line_rules.OFFSET_UNITS * 2 ** 24)
            for data, m, material in p.objects[:p.n_opaque]:
                gm = self._gpu_mesh(data)
                kind = "mirrored" if np.linalg.det(m[:3, :3]) < 0 else "plain"
                self._object_uniforms(prog, gm, m, material)
                gm.vao(ctx, (id(prog), kind), prog, kind).render(gl.TRIANGLES)
            ctx.polygon_offset = (0.0, 0.0)
            self._color_writes(fbo, True)
        if hidden:
            ctx.depth_func = "<="
        else:
            ctx.disable(gl.DEPTH_TEST)
        ctx.enable(gl.BLEND)
        ctx.line_width = float(factor)
        prog = self._line_program
        prog["view_projection"].write(mat4(FLIP_Y @ p.view_projection))
        rgb = line_color if line_color is not None else line_rules.contrast_color(top, bottom)
        prog["line_color"].value = tuple(float(c) for c in rgb)
        for data, m, material in p.objects:
            if len(line_rules.mesh_edges(data, edges)) == 0:
                continue
            gm = self._gpu_mesh(data)
            prog["model"].write(mat4(m))
            prog["opacity"].value = float(material.opacity)
            kind = "all-lines" if edges == "all" else "lines"
            gm.vao(ctx, (id(prog), kind), prog, kind).render(gl.LINES)
        ctx.disable(gl.BLEND)
        ctx.line_width = 1.0
        ctx.enable(gl.DEPTH_TEST)
        ctx.depth_func = "<"

    def close(self):
        self.ctx.__enter__()
        for gm in self._gpu.values():
            gm.release()
        self._gpu.clear()
        for tex in self._textures.values():
            tex.release()
        self._textures.clear()
        self.ctx.release()
