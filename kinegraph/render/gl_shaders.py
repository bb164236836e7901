"""The GL backend's shaders: GLSL sources for the surfaces (smooth, flat, Phong), the
lines, the background and the anti-aliasing resolve.

The lighting GLSL restates :func:`kinegraph.render.shading.surface_light` line by
line, so the GL and CPU backends agree; each shader is specialised by constants
(shading mode, light kinds, camera type, colour source) that the compiler folds away.
"""

from __future__ import annotations

from kinegraph.render import shadow
from kinegraph.render.clip import BACK_OFFSET_FACTOR, BACK_OFFSET_UNITS

MAX_LIGHTS = 16
MAX_SHADOWS = 4     # lights with shadow maps a frame may have on GL
TEXTURE_UNIT = 1 + MAX_SHADOWS   # the base-colour texture's unit (after the shadow maps)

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

uniform sampler2D shadow_maps[MAX_SHADOWS_VALUE];
uniform mat4 shadow_vp[MAX_SHADOWS_VALUE];
uniform vec2 shadow_texel[MAX_SHADOWS_VALUE];   // texel scale, 1 for perspective
uniform bool receive_shadows;
#ifdef TEXTURED
uniform sampler2D base_texture;   // the material's texture: base colour × texture
#endif

// kinegraph.render.shadow.light_visibility, line by line
float light_visibility(int s, vec3 P, vec3 L, float ndl, vec3 lpos, vec3 ldir) {
    float texel = shadow_texel[s].x;
    if (shadow_texel[s].y != 0.0) texel *= max(0.0, dot(P - lpos, ldir));
    float tan_t = sqrt(max(0.0, 1.0 - ndl * ndl)) / ndl;
    float bias = texel * (BIAS_CONSTANT_VALUE + BIAS_SLOPE_VALUE * min(tan_t, BIAS_MAX_VALUE));
    vec4 c = shadow_vp[s] * vec4(P + L * bias, 1.0);
    if (c.w <= 0.0) return 1.0;
    float size = float(MAP_SIZE_VALUE);
    float u = (0.5 + 0.5 * c.x / c.w) * size;
    float v = (0.5 - 0.5 * c.y / c.w) * size;
    float z = 0.5 + 0.5 * c.z / c.w;
    if (u < 0.0 || v < 0.0 || u >= size || v >= size || z > 1.0) return 1.0;
    // bilinear PCF: one gather at the corner the four texels share (exactly on it,
    // so the texels chosen do not depend on the sampler's precision)
    vec2 f = vec2(u, v) - 0.5;
    vec2 i0 = floor(f);
    f -= i0;
    vec4 g = step(vec4(z), textureGather(shadow_maps[s], (i0 + 1.0) / size));
    // a gather's components are (i0, j1), (i1, j1), (i1, j0), (i0, j0)
    float near = g.w * (1.0 - f.x) + g.z * f.x;
    float far = g.x * (1.0 - f.x) + g.y * f.x;
    return near * (1.0 - f.y) + far * f.y;
}

vec3 towards_eye(vec3 p) {
    if (ortho) return -view_dir;
    vec3 e = eye - p;
    float n = length(e);
    return n > 0.0 ? e / n : -view_dir;
}
""".replace("MAX_LIGHTS_VALUE", str(MAX_LIGHTS)).replace(
    "MAX_SHADOWS_VALUE", str(MAX_SHADOWS)).replace(
    "BIAS_CONSTANT_VALUE", repr(shadow.BIAS_CONSTANT)).replace(
    "BIAS_SLOPE_VALUE", repr(shadow.BIAS_SLOPE)).replace(
    "BIAS_MAX_VALUE", repr(shadow.BIAS_MAX_SLOPE)).replace("MAP_SIZE_VALUE", str(shadow.MAP_SIZE))

# One block per light, written for its kind: llvmpipe runs a fragment shader on 8
# pixels at once and would otherwise execute every kind's branch for every light.
_REFLECT = """
        float ndl = dot(N, L);
        SHADOW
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


_SHADOW = """if (receive_shadows && ndl > 0.0 && scale != 0.0)
            scale *= light_visibility({s}, P, L, ndl, lights[{b}].xyz,
                                      vec3(lights[{b}].w, lights[{c}].x, lights[{c}].y));"""


def lighting_glsl(kinds, shadowed=()) -> str:
    """GLSL ``surface_light`` for lights of the given kinds (0 ambient,
    1 directional, 2 point, 3 spot), their parameters read from ``lights``;
    ``shadowed[i]`` is the index of light i's shadow map, or −1."""
    body = []
    for i, kind in enumerate(kinds):
        idx = dict(a=4 * i, b=4 * i + 1, c=4 * i + 2, d=4 * i + 3)
        s = shadowed[i] if i < len(shadowed) else -1
        if kind == 3:
            block = _LIGHT_BLOCKS[2].format(spot=_SPOT.format(**idx), **idx)
        elif kind == 2:
            block = _LIGHT_BLOCKS[2].format(spot="", **idx)
        else:
            block = _LIGHT_BLOCKS[kind].format(**idx)
        block = block.replace("SHADOW", _SHADOW.format(s=s, **idx) if s >= 0 else "")
        body.append(block)
    return ("void surface_light(vec3 P, vec3 N, vec3 V, out vec3 D, out vec3 S) {\n"
            "    D = vec3(0.0);\n    S = vec3(0.0);" + "".join(body) + "\n}\n")


VERTEX = """
in vec3 in_pos;
in vec3 in_normal;
in vec3 in_color;
uniform mat4 model;
uniform mat3 normal_matrix;
uniform mat4 view_projection;
out vec3 v_world;
out vec3 v_normal;
out vec3 v_color;
#ifdef TEXTURED
in vec2 in_uv;
out vec2 v_uv;
#endif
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
#ifdef TEXTURED
    v_uv = in_uv;
#endif
    gl_Position = view_projection * w;
#ifdef GOURAUD
    vec3 V = towards_eye(v_world);
    surface_light(v_world, v_normal, V, v_fd, v_fs);
    surface_light(v_world, -v_normal, V, v_bd, v_bs);
#endif
}
"""

FLAT_GEOMETRY = """
layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;
in vec3 v_world[];
in vec3 v_color[];
flat out vec3 g_color;
#ifdef TEXTURED
in vec2 v_uv[];
out vec2 g_uv;
flat out vec3 g_d;   // base × D and S: the texture multiplies D per pixel
flat out vec3 g_s;
#endif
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
#ifdef TEXTURED
        g_uv = v_uv[i];
        g_d = base * D;
        g_s = S;
#endif
        EmitVertex();
    }
    EndPrimitive();
}
"""

FRAGMENT = """
in vec3 v_world;
in vec3 v_normal;
in vec3 v_color;
#ifdef GOURAUD
in vec3 v_fd; in vec3 v_fs; in vec3 v_bd; in vec3 v_bs;
#endif
#ifdef FLAT
flat in vec3 g_color;
#endif
#ifdef TEXTURED
#ifdef FLAT
in vec2 g_uv;
flat in vec3 g_d;
flat in vec3 g_s;
#define UV g_uv
#else
in vec2 v_uv;
#define UV v_uv
#endif
#endif
out vec4 f_color;
// a back side loses a depth tie with a front side: the polygon offset of
// clip.BACK_OFFSET_FACTOR and BACK_OFFSET_UNITS, as the CPU backend applies it
layout(depth_greater) out float gl_FragDepth;
void main() {
    float slope = max(abs(dFdx(gl_FragCoord.z)), abs(dFdy(gl_FragCoord.z)));
    gl_FragDepth = gl_FragCoord.z
        + (gl_FrontFacing ? 0.0 : BACK_OFFSET_FACTOR_VALUE * slope + BACK_OFFSET_UNITS_VALUE);
#ifdef TEXTURED
    vec3 tex = texture(base_texture, UV).rgb;
#endif
#ifdef FLAT
#ifdef TEXTURED
    vec3 col = clamp(emissive + tex * g_d + g_s, 0.0, 1.0);
#else
    vec3 col = g_color;
#endif
#else
    vec3 base = color_source == 1 ? v_color
              : color_source == 2 ? face_colors[gl_PrimitiveID].rgb : base_color;
#ifdef TEXTURED
    base *= tex;
#endif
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
""".replace("BACK_OFFSET_FACTOR_VALUE", repr(BACK_OFFSET_FACTOR)).replace(
    "BACK_OFFSET_UNITS_VALUE", repr(BACK_OFFSET_UNITS))

LINE_VERTEX = """
#version 430
in vec3 in_pos;
uniform mat4 model;
uniform mat4 view_projection;
void main() { gl_Position = view_projection * model * vec4(in_pos, 1.0); }
"""

LINE_FRAGMENT = """
#version 430
uniform vec3 line_color;
uniform float opacity;
out vec4 f_color;
void main() { f_color = vec4(line_color, opacity); }
"""

BACKGROUND_VERTEX = """
#version 430
in vec2 in_vert;
out float v_t;
void main() { v_t = 0.5 + 0.5 * in_vert.y; gl_Position = vec4(in_vert, 0.0, 1.0); }
"""

BACKGROUND_FRAGMENT = """
#version 430
uniform vec3 top;
uniform vec3 bottom;
in float v_t;
out vec4 f_color;
void main() { f_color = vec4(top * (1.0 - v_t) + bottom * v_t, 1.0); }
"""


DOWNSAMPLE_FRAGMENT = """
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


SHADOW_VERTEX = """
#version 430
in vec3 in_pos;
uniform mat4 model;
uniform mat4 light_vp;
void main() { gl_Position = light_vp * model * vec4(in_pos, 1.0); }
"""

SHADOW_FRAGMENT = """
#version 430
void main() { }
"""


def shader_source(mode: str, stage: str, kinds, ortho: bool, color_source: int,
                  shadowed=(), textured: bool = False) -> str:
    """One shader stage, specialised (by constants the compiler folds away) for a
    shading mode, a light set (and which lights have shadow maps), the camera type,
    where base colours come from and whether a texture multiplies them."""
    return (f"#version 430\n#define {mode.upper()}\n#define ORTHO {str(ortho).lower()}\n"
            + ("#define TEXTURED\n" if textured else "") +
            f"#define COLOR_SOURCE {color_source}\n{_UNIFORMS}\n"
            f"{lighting_glsl(kinds, shadowed)}\n{stage}")
