"""The GL backend: moderngl on a standalone EGL context (Mesa's llvmpipe on a
machine without a GPU, the GPU's driver where there is one).

It draws what the CPU backend draws, in the same order and with the same formulas:
the lighting GLSL below restates :func:`kinegraph.render.shading.surface_light`
line by line; flat shading lights each triangle once at its centroid (in a
geometry shader); translucent objects get a depth pre-pass and then one blended
colour pass, so only each object's nearest surface is blended, as on the CPU.
Meshes are uploaded once and kept (by mesh identity) across frames.
"""

from __future__ import annotations

import ctypes.util

import numpy as np

from kinegraph.errors import RenderError
from kinegraph.render import lines as line_rules
from kinegraph.render.image import to_uint8
from kinegraph.render.prepare import MeshCache, parse_background, plan
from kinegraph.render.shading import specular_cutoff

MAX_LIGHTS = 16

_UNIFORMS = """
uniform vec4 lights[4 * MAX_LIGHTS_VALUE];
uniform vec3 eye;
uniform vec3 view_dir;
const bool ortho = ORTHO;
uniform vec4 material;      // ambient, diffuse, specular, shininess
uniform vec3 emissive;
uniform vec3 base_color;
const int color_source = COLOR_SOURCE;   // 0 material, 1 vertex, 2 face colours
uniform float opacity;
uniform float spec_cutoff;  // N·H below which the highlight is < 1e-7: skipped
layout(std430, binding = 0) readonly buffer FaceColors { vec4 face_colors[]; };

vec3 towards_eye(vec3 p) {
    if (ortho) return -view_dir;
    vec3 e = eye - p;
    float n = length(e);
    return n > 0.0 ? e / n : -view_dir;
}
""".replace("MAX_LIGHTS_VALUE", str(MAX_LIGHTS))

# One block per light, written for its kind: llvmpipe runs a fragment shader on 8
# pixels at once and would otherwise execute every kind's branch for every light.
_REFLECT = """
        float ndl = dot(N, L);
        if (ndl > 0.0 && scale != 0.0) {
            D += material.y * ndl * scale * radiance;
            vec3 H = L + V;
            float hn = length(H);
            if (hn > 0.0 && material.z > 0.0) {
                float ndh = dot(N, H) / hn;
                if (ndh > spec_cutoff) S += material.z * scale * pow(ndh, material.w) * radiance;
            }
        }""".replace("{", "{{").replace("}", "}}")   # literal braces in the templates below

_LIGHT_BLOCKS = {
    0: """
    D += material.x * lights[{a}].yzw;""",
    1: """
    {{
        vec3 radiance = lights[{a}].yzw;
        vec3 L = -vec3(lights[{b}].w, lights[{c}].x, lights[{c}].y);
        float scale = 1.0;""" + _REFLECT + """
    }}""",
    2: """
    {{
        vec3 radiance = lights[{a}].yzw;
        vec3 L = lights[{b}].xyz - P;
        float dist = length(L);
        if (dist > 0.0) {{
        L /= dist;
        float scale = 1.0 / (lights[{c}].z + lights[{c}].w * dist + lights[{d}].x * dist * dist);
        {spot}""" + _REFLECT + """
        }}
    }}""",
}

_SPOT = """float cos_t = -dot(L, vec3(lights[{b}].w, lights[{c}].x, lights[{c}].y));
        float outer = lights[{d}].y, inner = lights[{d}].z, spot;
        if (cos_t >= inner) spot = 1.0;
        else if (cos_t <= outer) spot = 0.0;
        else {{ float t = (cos_t - outer) / (inner - outer); spot = t * t * (3.0 - 2.0 * t); }}
        scale *= spot;"""


def lighting_glsl(kinds) -> str:
    """GLSL ``surface_light`` for lights of the given kinds (0 ambient,
    1 directional, 2 point, 3 spot), their parameters read from ``lights``."""
    body = []
    for i, kind in enumerate(kinds):
        idx = dict(a=4 * i, b=4 * i + 1, c=4 * i + 2, d=4 * i + 3)
        if kind == 3:
            body.append(_LIGHT_BLOCKS[2].format(spot=_SPOT.format(**idx), **idx))
        elif kind == 2:
            body.append(_LIGHT_BLOCKS[2].format(spot="", **idx))
        else:
            body.append(_LIGHT_BLOCKS[kind].format(**idx))
    return ("void surface_light(vec3 P, vec3 N, vec3 V, out vec3 D, out vec3 S) {\n"
            "    D = vec3(0.0);\n    S = vec3(0.0);" + "".join(body) + "\n}\n")


_VERTEX = """
in vec3 in_pos;
in vec3 in_normal;
in vec3 in_color;
uniform mat4 model;
uniform mat3 normal_matrix;
uniform mat4 view_projection;
out vec3 v_world;
out vec3 v_normal;
out vec3 v_color;
#ifdef GOURAUD
out vec3 v_fd; out vec3 v_fs; out vec3 v_bd; out vec3 v_bs;
#endif
void main() {
    vec4 w = model * vec4(in_pos, 1.0);
    v_world = w.xyz;
    vec3 n = normal_matrix * in_normal;
    float len = length(n);
    v_normal = len > 0.0 ? n / len : n;
    v_color = in_color;
    gl_Position = view_projection * w;
#ifdef GOURAUD
    vec3 V = towards_eye(v_world);
    surface_light(v_world, v_normal, V, v_fd, v_fs);
    surface_light(v_world, -v_normal, V, v_bd, v_bs);
#endif
}
"""

_FLAT_GEOMETRY = """
layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;
in vec3 v_world[];
in vec3 v_color[];
flat out vec3 g_color;
void main() {
    vec3 a = v_world[0], b = v_world[1], c = v_world[2];
    vec3 n = cross(b - a, c - a);
    float len = length(n);
    if (len > 0.0) n /= len;
    vec3 towards = ortho ? -view_dir : eye - a;
    if (dot(n, towards) < 0.0) n = -n;     // light the side we see
    vec3 p = (a + b + c) / 3.0;
    vec3 base = color_source == 1 ? (v_color[0] + v_color[1] + v_color[2]) / 3.0
              : color_source == 2 ? face_colors[gl_PrimitiveIDIn].rgb : base_color;
    vec3 D, S;
    surface_light(p, n, towards_eye(p), D, S);
    vec3 col = clamp(emissive + base * D + S, 0.0, 1.0);
    for (int i = 0; i < 3; ++i) {
        gl_Position = gl_in[i].gl_Position;
        g_color = col;
        EmitVertex();
    }
    EndPrimitive();
}
"""

_FRAGMENT = """
in vec3 v_world;
in vec3 v_normal;
in vec3 v_color;
#ifdef GOURAUD
in vec3 v_fd; in vec3 v_fs; in vec3 v_bd; in vec3 v_bs;
#endif
#ifdef FLAT
flat in vec3 g_color;
#endif
out vec4 f_color;
void main() {
#ifdef FLAT
    vec3 col = g_color;
#else
    vec3 base = color_source == 1 ? v_color
              : color_source == 2 ? face_colors[gl_PrimitiveID].rgb : base_color;
#ifdef GOURAUD
    vec3 D = gl_FrontFacing ? v_fd : v_bd;
    vec3 S = gl_FrontFacing ? v_fs : v_bs;
#else
    vec3 N = normalize(v_normal);
    if (!gl_FrontFacing) N = -N;
    vec3 D, S;
    surface_light(v_world, N, towards_eye(v_world), D, S);
#endif
    vec3 col = clamp(emissive + base * D + S, 0.0, 1.0);
#endif
    f_color = vec4(col, opacity);
}
"""

_LINE_VERTEX = """
#version 430
in vec3 in_pos;
uniform mat4 model;
uniform mat4 view_projection;
void main() { gl_Position = view_projection * model * vec4(in_pos, 1.0); }
"""

_LINE_FRAGMENT = """
#version 430
uniform vec3 line_color;
uniform float opacity;
out vec4 f_color;
void main() { f_color = vec4(line_color, opacity); }
"""

_BACKGROUND_VERTEX = """
#version 430
in vec2 in_vert;
out float v_t;
void main() { v_t = 0.5 + 0.5 * in_vert.y; gl_Position = vec4(in_vert, 0.0, 1.0); }
"""

_BACKGROUND_FRAGMENT = """
#version 430
uniform vec3 top;
uniform vec3 bottom;
in float v_t;
out vec4 f_color;
void main() { f_color = vec4(top * (1.0 - v_t) + bottom * v_t, 1.0); }
"""


_DOWNSAMPLE_FRAGMENT = """
#version 430
uniform sampler2D samples;
uniform int factor;
out vec4 f_color;
void main() {
    // the box filter of supersampling: the mean of factor × factor samples
    ivec2 base = ivec2(gl_FragCoord.xy) * factor;
    vec4 sum = vec4(0.0);
    for (int j = 0; j < factor; ++j)
        for (int i = 0; i < factor; ++i)
            sum += texelFetch(samples, base + ivec2(i, j), 0);
    f_color = sum / float(factor * factor);
}
"""


def _source(mode: str, stage: str, kinds, ortho: bool, color_source: int) -> str:
    """One shader stage, specialised (by constants the compiler folds away) for a
    shading mode, a light set, the camera type and where base colours come from."""
    return (f"#version 430\n#define {mode.upper()}\n#define ORTHO {str(ortho).lower()}\n"
            f"#define COLOR_SOURCE {color_source}\n{_UNIFORMS}\n{lighting_glsl(kinds)}\n{stage}")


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


_FLIP_Y = np.diag([1.0, -1.0, 1.0, 1.0])


def _color_source(data) -> int:
    return 1 if data.vertex_colors is not None else 2 if data.face_colors is not None else 0


def _kinds(p) -> tuple:
    return tuple(int(k) for k in p.lights[:, 0])


def _mat4(m: np.ndarray) -> bytes:
    return np.ascontiguousarray(m.T, dtype="f4").tobytes()   # GLSL wants column-major


class _GpuMesh:
    """A mesh's buffers on the GL side, and its vertex arrays per program."""

    def __init__(self, ctx, data):
        self.data = data
        n = len(data.vertices)
        self.pos = ctx.buffer(data.vertices.astype("f4").tobytes())
        self.nrm = ctx.buffer(data.normals.astype("f4").tobytes())
        vc = data.vertex_colors if data.vertex_colors is not None else np.zeros((n, 3))
        self.col = ctx.buffer(vc.astype("f4").tobytes())
        self.tris = ctx.buffer(data.triangles.astype("i4").tobytes())
        self.tris_mirrored = ctx.buffer(data.triangles_mirrored.astype("i4").tobytes())
        self.faces = None
        if data.face_colors is not None:
            fc = np.zeros((len(data.triangles), 4), dtype="f4")
            fc[:, :3] = data.face_colors
            self.faces = ctx.buffer(fc.tobytes())
        self.edges = None
        self.vaos = {}

    def vao(self, ctx, key, program, kind: str):
        vao = self.vaos.get(key)
        if vao is None:
            if kind == "lines":
                if self.edges is None:
                    self.edges = ctx.buffer(self.data.edges.astype("i4").tobytes())
                vao = ctx.vertex_array(program, [(self.pos, "3f", "in_pos")],
                                       index_buffer=self.edges)
            else:
                content = [(buf, "3f", name) for buf, name in
                           ((self.pos, "in_pos"), (self.nrm, "in_normal"), (self.col, "in_color"))
                           if name in program]
                vao = ctx.vertex_array(program, content,
                                       index_buffer=self.tris_mirrored if kind == "mirrored"
                                       else self.tris)
            self.vaos[key] = vao
        return vao

    def release(self):
        for vao in self.vaos.values():
            vao.release()
        for buf in (self.pos, self.nrm, self.col, self.tris, self.tris_mirrored, self.faces,
                    self.edges):
            if buf is not None:
                buf.release()


class GlBackend:
    """Draws frames with OpenGL 4.3+ through moderngl."""

    name = "gl"
    max_lights = MAX_LIGHTS   # lights a frame may have (the shaders' uniform array)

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
        self._line_program = ctx.program(vertex_shader=_LINE_VERTEX, fragment_shader=_LINE_FRAGMENT)
        self._background = ctx.program(vertex_shader=_BACKGROUND_VERTEX,
                                       fragment_shader=_BACKGROUND_FRAGMENT)
        quad = np.array([-1, -1, 1, -1, -1, 1, 1, 1], dtype="f4")
        self._quad_buffer = ctx.buffer(quad.tobytes())
        self._quad = ctx.vertex_array(self._background, [(self._quad_buffer, "2f", "in_vert")])
        self._downsample = ctx.program(vertex_shader=_BACKGROUND_VERTEX,
                                       fragment_shader=_DOWNSAMPLE_FRAGMENT)
        self._downsample_quad = ctx.vertex_array(self._downsample,
                                                 [(self._quad_buffer, "2f", "in_vert")])
        self._small = None
        self._small_key = None
        self._no_faces = ctx.buffer(np.zeros(4, dtype="f4").tobytes())
        self.meshes = MeshCache(capacity)
        self._gpu: dict[int, _GpuMesh] = {}
        self._fbo = None
        self._fbo_key = None

    def _program(self, shading: str, kinds: tuple, ortho: bool = False, color_source: int = 0):
        """The surface program for a shading mode, a light set, the camera type and
        a colour source (compiled once, then kept)."""
        key = (shading, kinds, ortho, color_source)
        prog = self._surface_programs.get(key)
        if prog is None:
            args = (kinds, ortho, color_source)
            stages = dict(vertex_shader=_source(shading, _VERTEX, *args),
                          fragment_shader=_source(shading, _FRAGMENT, *args))
            if shading == "flat":
                stages["geometry_shader"] = _source(shading, _FLAT_GEOMETRY, *args)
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

    def _gpu_mesh(self, data) -> _GpuMesh:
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
        gm = self._gpu[key] = _GpuMesh(self.ctx, data)
        return gm

    # --------------------------------------------------------------- frame
    def draw(self, frame, width: int, height: int, factor: int, shading: str, alpha: bool,
             cull: bool, line_color) -> np.ndarray:
        # several contexts may live in one process (one per Renderer): make ours current
        with self.ctx:
            return self._draw(frame, width, height, factor, shading, alpha, cull, line_color)

    def _draw(self, frame, width, height, factor, shading, alpha, cull, line_color):
        gl = self._gl
        ctx = self.ctx
        w, h = width * factor, height * factor
        top, bottom = parse_background(frame.background)
        p = plan(frame, w, h, self.meshes)
        if len(frame.lights) > MAX_LIGHTS:
            raise RenderError(f"the frame has {len(frame.lights)} lights; the GL renderer takes "
                              f"at most {MAX_LIGHTS} (the CPU renderer takes any number)")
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
        # the picture is drawn upside down (y flipped in _FLIP_Y) so that GL's first
        # row is the image's top and the pixels come back without a copy; the flip
        # turns counter-clockwise triangles clockwise on screen
        ctx.front_face = "cw"
        if shading in ("flat", "gouraud", "phong"):
            self._surfaces(p, shading, fbo)
        else:
            self._lines(p, shading == "hidden-line", factor, line_color, top, bottom, fbo)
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
        for name, value in (("view_projection", _mat4(_FLIP_Y @ p.view_projection)),
                            ("eye", p.eye.astype("f4").tobytes()),
                            ("view_dir", p.view_dir.astype("f4").tobytes())):
            if name in prog:
                prog[name].write(value)

    def _object_uniforms(self, prog, gm, m, material):
        prog["model"].write(_mat4(m))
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

    def _surfaces(self, p, shading, fbo):
        gl = self._gl
        kinds = _kinds(p)
        ready = set()
        for k, (data, m, material) in enumerate(p.objects):
            prog = self._program(shading, kinds, p.orthographic, _color_source(data))
            if id(prog) not in ready:
                self._common_uniforms(prog, p)
                ready.add(id(prog))
            gm = self._gpu_mesh(data)
            kind = "mirrored" if np.linalg.det(m[:3, :3]) < 0 else "plain"
            vao = gm.vao(self.ctx, (id(prog), kind), prog, kind)
            self._object_uniforms(prog, gm, m, material)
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

    def _lines(self, p, hidden, factor, line_color, top, bottom, fbo):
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
        prog["view_projection"].write(_mat4(_FLIP_Y @ p.view_projection))
        rgb = line_color if line_color is not None else line_rules.contrast_color(top, bottom)
        prog["line_color"].value = tuple(float(c) for c in rgb)
        for data, m, material in p.objects:
            if len(data.edges) == 0:
                continue
            gm = self._gpu_mesh(data)
            prog["model"].write(_mat4(m))
            prog["opacity"].value = float(material.opacity)
            gm.vao(ctx, (id(prog), "lines"), prog, "lines").render(gl.LINES)
        ctx.disable(gl.BLEND)
        ctx.line_width = 1.0
        ctx.enable(gl.DEPTH_TEST)
        ctx.depth_func = "<"

    def close(self):
        self.ctx.__enter__()
        for gm in self._gpu.values():
            gm.release()
        self._gpu.clear()
        self.ctx.release()
