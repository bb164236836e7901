"""Rendering: kinegraph's CPU and GL backends against raw moderngl, matplotlib's
mplot3d and Blender's Workbench, side by side in one run.

Scene: a UV sphere of about 100,000 triangles on a ground plane,
Blinn–Phong, one directional and one point light, 1280×720, no anti-aliasing.
Each contender turns the scene into an image in memory (a numpy array, or a PNG
buffer for matplotlib); times are the median and the best of ``--frames``
frames after two warm-up frames (numba compiles or loads its cache, GL uploads the meshes).

* kinegraph CPU: ``Renderer(backend="cpu").render(frame)``;
* kinegraph GL: ``Renderer(backend="gl").render(frame)`` (moderngl on EGL);
* raw moderngl: one program, the same triangles in one vertex/index buffer, the
  same lights in the fragment shader, draw + read back into numpy — the floor a GL
  renderer can reach;
* matplotlib mplot3d: ``plot_trisurf``-style Poly3DCollection with per-face
  shading, saved to PNG (one frame: it is slow);
* Blender Workbench in background mode, if ``blender`` is on PATH.

Then how the time grows with triangle count (10k, 100k, 1M at 720p) and with
resolution (480p, 720p, 1080p at 100k), and what shadows cost: the same frame with
its directional light casting (one 1024² shadow map, 3×3 PCF) against it without,
on both backends (target: at most 1.6× the unshadowed time), and what a texture
costs: the same frame with the ball and the ground textured (UVs from the builders,
one 1024² mipmapped checkerboard) against it untextured.

Run:  .venv/bin/python benchmarks/render_bench.py [--frames 10] [--quick]
      [--shadows-only] [--textures-only] [--markdown render.md]   (the figures are kept in docs/performance.md)
"""

from __future__ import annotations

import argparse
import io
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

from kinegraph.animation import Frame
from kinegraph.geometry.primitives import grid, sphere
from kinegraph.render import Renderer
from kinegraph.scene import DirectionalLight, Material, PerspectiveCamera, PointLight, Texture

SPHERE_RINGS = {10_000: (100, 51), 100_000: (316, 160), 1_000_000: (1000, 501)}
RESOLUTIONS = {"480p": (854, 480), "720p": (1280, 720), "1080p": (1920, 1080)}


def bench_frame(triangles: int = 100_000, textured: bool = False) -> Frame:
    """The benchmark scene; ``textured``: the ball and the ground carry UVs and one
    1024² mipmapped checkerboard (on the ground repeated 4 × 4 times)."""
    segments, rings = SPHERE_RINGS[triangles]
    ball = sphere(1.0, segments=segments, rings=rings, name="ball", uvs=textured)
    ground = grid(8.0, 8.0, 1, 1, name="ground", uvs=textured)
    materials = [Material(color=(0.85, 0.3, 0.2), shininess=40), Material(specular=0.1)]
    if textured:
        ground = ground.replace(uvs=ground.uvs * 4)
        checks = Texture.checkerboard(squares=32, size=1024, name="checks")
        materials = [m.with_(texture=checks) for m in materials]
    m_ball = np.eye(4)
    m_ball[2, 3] = 1.0
    camera = PerspectiveCamera(fov=np.radians(40), position=(3.2, -4.2, 2.6), target=(0, 0, 0.7),
                               near=0.5, far=50.0)
    lights = [DirectionalLight(direction=(-0.4, 0.5, -1.0), intensity=0.8),
              PointLight(position=(2.0, -2.0, 3.0), intensity=0.7, attenuation=(1.0, 0.05, 0.02))]
    return Frame(0.0, 0, ["/ball", "/ground"], np.stack([m_ball, np.eye(4)]), [ball, ground],
                 materials, [None, None], camera, lights, (0.6, 0.7, 0.9))


def frame_times(fn, frames: int, warmup: int = 2) -> tuple[float, float]:
    """(median, best) seconds per frame. The machine is shared: the best of N is
    the figure least disturbed by other processes, the median says what to expect."""
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(frames):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return float(np.median(times)), float(np.min(times))


def best_time(fn, frames: int) -> float:
    return frame_times(fn, frames)[1]


# ------------------------------------------------------------- raw moderngl
_RAW_VERTEX = """
#version 330
in vec3 in_pos;
in vec3 in_normal;
in vec3 in_color;
uniform mat4 mvp;
out vec3 v_pos; out vec3 v_normal; out vec3 v_color;
void main() { v_pos = in_pos; v_normal = in_normal; v_color = in_color;
              gl_Position = mvp * vec4(in_pos, 1.0); }
"""
_RAW_FRAGMENT = """
#version 330
uniform vec3 eye; uniform vec3 sun; uniform vec3 lamp; uniform vec3 att;
uniform float sun_i; uniform float lamp_i;
in vec3 v_pos; in vec3 v_normal; in vec3 v_color;
out vec4 f_color;
void main() {
    vec3 N = normalize(v_normal); if (!gl_FrontFacing) N = -N;
    vec3 V = normalize(eye - v_pos);
    vec3 L1 = -sun; vec3 L2 = lamp - v_pos; float d = length(L2); L2 /= d;
    float k2 = lamp_i / (att.x + att.y * d + att.z * d * d);
    float d1 = max(dot(N, L1), 0.0), d2 = max(dot(N, L2), 0.0);
    float s1 = d1 > 0.0 ? pow(max(dot(N, normalize(L1 + V)), 0.0), 40.0) : 0.0;
    float s2 = d2 > 0.0 ? pow(max(dot(N, normalize(L2 + V)), 0.0), 40.0) : 0.0;
    vec3 c = v_color * 0.75 * (sun_i * d1 + k2 * d2) + 0.25 * (sun_i * s1 + k2 * s2);
    f_color = vec4(clamp(c, 0.0, 1.0), 1.0);
}
"""


class RawModernGL:
    """The same triangles drawn by the smallest moderngl program that does it."""

    def __init__(self, frame: Frame, size):
        import moderngl

        self.ctx = moderngl.create_standalone_context(backend="egl")
        w, h = size
        pos, nrm, col, tris = [], [], [], []
        base = 0
        for m, mesh, mat in zip(frame.matrices, frame.meshes, frame.materials):
            p = mesh.vertices @ m[:3, :3].T + m[:3, 3]
            pos.append(p)
            nrm.append(mesh.normals)
            col.append(np.broadcast_to(mat.color, p.shape))
            tris.append(mesh.triangles + base)
            base += len(p)
        data = np.hstack([np.concatenate(pos), np.concatenate(nrm), np.concatenate(col)])
        self.vbo = self.ctx.buffer(data.astype("f4").tobytes())
        self.ibo = self.ctx.buffer(np.concatenate(tris).astype("i4").tobytes())
        self.prog = self.ctx.program(vertex_shader=_RAW_VERTEX, fragment_shader=_RAW_FRAGMENT)
        self.vao = self.ctx.vertex_array(self.prog, [(self.vbo, "3f 3f 3f", "in_pos", "in_normal",
                                                      "in_color")], index_buffer=self.ibo)
        self.fbo = self.ctx.simple_framebuffer((w, h))
        cam = frame.camera
        mvp = cam.projection_matrix(w / h) @ cam.view_matrix
        self.prog["mvp"].write(mvp.T.astype("f4").tobytes())
        self.prog["eye"].value = tuple(cam.position)
        sun, lamp = frame.lights
        self.prog["sun"].value = tuple(sun.direction)
        self.prog["sun_i"].value = sun.intensity
        self.prog["lamp"].value = tuple(lamp.position)
        self.prog["lamp_i"].value = lamp.intensity
        self.prog["att"].value = tuple(lamp.attenuation)
        self.size = (w, h)

    def render(self) -> np.ndarray:
        with self.ctx:      # other contexts (kinegraph's) may be current
            return self._render()

    def _render(self) -> np.ndarray:
        import moderngl

        self.fbo.use()
        self.ctx.enable(moderngl.DEPTH_TEST)
        self.fbo.clear(0.6, 0.7, 0.9, 1.0)
        self.vao.render(moderngl.TRIANGLES)
        w, h = self.size
        return np.frombuffer(self.fbo.read(components=3), np.uint8).reshape(h, w, 3)[::-1]

    def close(self):
        self.ctx.release()


# --------------------------------------------------------------- matplotlib
def matplotlib_frame(frame: Frame, size) -> float:
    """One frame with mplot3d: shaded Poly3DCollection, saved to a PNG buffer."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    t = time.perf_counter()
    w, h = size
    fig = plt.figure(figsize=(w / 100, h / 100), dpi=100)
    ax = fig.add_subplot(projection="3d")
    sun = -np.asarray(frame.lights[0].direction)
    for m, mesh, mat in zip(frame.matrices, frame.meshes, frame.materials):
        v = mesh.vertices @ m[:3, :3].T + m[:3, 3]
        tri = v[mesh.triangles]
        shade = np.clip(mesh.face_normals @ sun, 0, 1)[:, None] * 0.75 + 0.25
        ax.add_collection3d(Poly3DCollection(tri, facecolors=np.asarray(mat.color) * shade,
                                             edgecolor="none"))
    ax.set_xlim(-4, 4)
    ax.set_ylim(-4, 4)
    ax.set_zlim(-1, 3)
    ax.view_init(elev=25, azim=-53)
    ax.set_axis_off()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    return time.perf_counter() - t


# ------------------------------------------------------------------ Blender
_BLENDER_SCRIPT = r"""
import bpy, time, sys
argv = sys.argv[sys.argv.index("--") + 1:]
path, out, w, h = argv[0], argv[1], int(argv[2]), int(argv[3])
bpy.ops.wm.read_factory_settings(use_empty=True)
try:
    bpy.ops.wm.ply_import(filepath=path)
except AttributeError:
    bpy.ops.import_mesh.ply(filepath=path)
scene = bpy.context.scene
scene.render.engine = "BLENDER_WORKBENCH"
scene.render.resolution_x, scene.render.resolution_y = w, h
scene.render.resolution_percentage = 100
cam = bpy.data.objects.new("cam", bpy.data.cameras.new("cam"))
scene.collection.objects.link(cam)
scene.camera = cam
cam.location = (3.2, -4.2, 2.6)
cam.rotation_euler = (1.15, 0.0, 0.65)
scene.render.filepath = out
bpy.ops.render.render(write_still=False)
t = time.perf_counter()
for _ in range(3):
    bpy.ops.render.render(write_still=False)
print("KINEGRAPH_BLENDER_SECONDS", (time.perf_counter() - t) / 3)
"""


def blender_frame(frame: Frame, size):
    """Seconds per Workbench frame (render only, Blender's start-up excluded), or
    None when Blender is not installed."""
    exe = shutil.which("blender")
    if exe is None:
        return None
    from kinegraph.geometry.mesh import merge

    meshes = [mesh.transformed(m) for m, mesh in zip(frame.matrices, frame.meshes)]
    with tempfile.TemporaryDirectory() as tmp:
        ply = os.path.join(tmp, "scene.ply")
        merge(meshes).to_trimesh().export(ply)
        script = os.path.join(tmp, "bench.py")
        with open(script, "w") as fh:
            fh.write(_BLENDER_SCRIPT)
        res = subprocess.run([exe, "-b", "--factory-startup", "--python", script, "--", ply,
                              os.path.join(tmp, "out.png"), str(size[0]), str(size[1])],
                             capture_output=True, text=True, timeout=900)
        for line in res.stdout.splitlines():
            if line.startswith("KINEGRAPH_BLENDER_SECONDS"):
                return float(line.split()[1])
    return float("nan")


# --------------------------------------------------------------------- main
def fps(seconds: float) -> str:
    return f"{1.0 / seconds:8.1f}" if seconds and seconds == seconds else "     n/a"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=10, help="timed frames per contender")
    parser.add_argument("--quick", action="store_true", help="skip 1M triangles and matplotlib")
    parser.add_argument("--markdown", default=None, help="also write the tables to this file")
    parser.add_argument("--shadows-only", action="store_true",
                        help="only the cost of shadows (720p, 100k triangles)")
    parser.add_argument("--textures-only", action="store_true",
                        help="only the cost of a texture (720p, 100k triangles)")
    args = parser.parse_args(argv)

    lines = []

    def out(text=""):
        print(text)
        lines.append(text)

    import numba

    out(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
        f"numba threads {numba.get_num_threads()}, Python {platform.python_version()}, "
        f"load average {os.getloadavg()[0]:.2f}")
    size = RESOLUTIONS["720p"]
    frame = bench_frame(100_000)
    if args.shadows_only:
        shadow_cost(frame, size, args.frames, out)
        return _write(args, lines)
    if args.textures_only:
        texture_cost(frame, size, args.frames, out)
        return _write(args, lines)
    out(f"scene: {frame.triangle_count} triangles, {size[0]}×{size[1]}, Phong, 1 directional "
        "+ 1 point light, aa=1")
    out()
    results = {}
    cpu = Renderer(size, shading="phong", backend="cpu")
    results["kinegraph CPU"] = frame_times(lambda: cpu.render(frame), args.frames)
    gl = None
    try:
        gl = Renderer(size, shading="phong", backend="gl")
        gl_name = gl._backend.ctx.info["GL_RENDERER"]
        results["kinegraph GL"] = frame_times(lambda: gl.render(frame), args.frames)
        raw = RawModernGL(frame, size)
        results["raw moderngl"] = frame_times(raw.render, args.frames)
        raw.close()
    except Exception as exc:  # noqa: BLE001 - report and carry on with the others
        gl_name = f"unavailable ({exc})"
    if not args.quick:
        one = matplotlib_frame(frame, size)
        results["matplotlib mplot3d"] = (one, one)
    blender = blender_frame(frame, size)
    out(f"GL: {gl_name}")
    out()
    out("| contender | ms/frame median | best | frames/s (best) | time vs raw moderngl (best) |")
    out("|---|---:|---:|---:|---:|")
    raw_t = results.get("raw moderngl", (None, None))[1]
    for name, (med, best) in results.items():
        ratio = f"{best / raw_t:.2f}×" if raw_t else "n/a"
        out(f"| {name} | {med * 1000:.1f} | {best * 1000:.1f} | {fps(best).strip()} | {ratio} |")
    if blender is None:
        out("| Blender Workbench | not installed | | | |")
    else:
        ratio = f"{blender / raw_t:.2f}×" if raw_t else "n/a"
        out(f"| Blender Workbench | {blender * 1000:.1f} | | {fps(blender).strip()} | {ratio} |")
    out()
    cpu_best = results["kinegraph CPU"][1]
    met = "met" if cpu_best <= 1 / 30 else "not met"
    verdict = [f"CPU {1 / cpu_best:.1f} frames/s (target ≥ 30: {met})"]
    if raw_t:
        verdict.append(f"CPU {cpu_best / raw_t:.2f}× raw moderngl (target ≤ 2×: "
                       f"{'met' if cpu_best <= 2 * raw_t else 'not met'})")
        gl_best = results["kinegraph GL"][1]
        verdict.append(f"GL {gl_best / raw_t:.2f}× raw moderngl (target ≤ 1.2×: "
                       f"{'met' if gl_best <= 1.2 * raw_t else 'not met'})")
    out("targets (best frames): " + "; ".join(verdict))
    out()

    out("Triangle count (720p): ms/frame, best of the frames")
    out()
    out("| triangles | kinegraph CPU | kinegraph GL | raw moderngl |")
    out("|---:|---:|---:|---:|")
    counts = [10_000, 100_000] + ([] if args.quick else [1_000_000])
    for n in counts:
        f = bench_frame(n)
        cpu_ms = best_time(lambda: cpu.render(f), args.frames) * 1000
        row = [f"{f.triangle_count:,}", f"{cpu_ms:.1f}"]
        if gl is not None:
            row.append(f"{best_time(lambda: gl.render(f), args.frames) * 1000:.1f}")
            raw = RawModernGL(f, size)
            row.append(f"{best_time(raw.render, args.frames) * 1000:.1f}")
            raw.close()
        out("| " + " | ".join(row) + " |")
    out()
    out("Resolution (100k triangles): ms/frame, best of the frames")
    out()
    out("| resolution | kinegraph CPU | kinegraph GL | raw moderngl |")
    out("|---|---:|---:|---:|")
    for label, res in RESOLUTIONS.items():
        c = Renderer(res, backend="cpu")
        cpu_ms = best_time(lambda: c.render(frame), args.frames) * 1000
        row = [f"{label} ({res[0]}×{res[1]})", f"{cpu_ms:.1f}"]
        if gl is not None:
            g = Renderer(res, backend="gl")
            row.append(f"{best_time(lambda: g.render(frame), args.frames) * 1000:.1f}")
            g.close()
            raw = RawModernGL(frame, res)
            row.append(f"{best_time(raw.render, args.frames) * 1000:.1f}")
            raw.close()
        out("| " + " | ".join(row) + " |")
    out()
    shadow_cost(frame, size, args.frames, out)
    out()
    texture_cost(frame, size, args.frames, out)
    return _write(args, lines)


def texture_cost(frame: Frame, size, frames: int, out) -> None:
    """Frame times of the scene textured (one 1024² mipmapped checkerboard on both
    objects) against untextured, per backend and shading mode."""
    textured = bench_frame(100_000, textured=True)
    out(f"Textures ({size[0]}×{size[1]}, {textured.triangle_count:,} triangles, one 1024² "
        "mipmapped texture): ms/frame, best of the frames")
    out()
    out("| backend | shading | untextured | textured | ratio |")
    out("|---|---|---:|---:|---:|")
    for backend in ("cpu", "gl"):
        for shading in ("phong", "gouraud", "flat"):
            try:
                r = Renderer(size, backend=backend, shading=shading)
            except Exception as exc:  # noqa: BLE001 - report and carry on with the others
                out(f"| {backend} | {shading} | unavailable ({exc}) | | |")
                break
            a, b = interleaved_best(lambda: r.render(frame),  # noqa: B023 - called here
                                    lambda: r.render(textured), frames)  # noqa: B023
            out(f"| {backend} | {shading} | {a * 1000:.1f} | {b * 1000:.1f} | {b / a:.2f}× |")
            r.close()


def interleaved_best(fa, fb, frames: int, warmup: int = 2) -> tuple[float, float]:
    """Best seconds per frame of two renders timed alternately (a, b, a, b, …), so a
    change in the machine's load while measuring touches both alike."""
    for _ in range(warmup):
        fa()
        fb()
    best = [float("inf"), float("inf")]
    for _ in range(frames):
        for k, fn in enumerate((fa, fb)):
            t = time.perf_counter()
            fn()
            best[k] = min(best[k], time.perf_counter() - t)
    return best[0], best[1]


def shadow_cost(frame: Frame, size, frames: int, out) -> None:
    """Frame times with the directional light casting shadows (``shadows=True``; the
    point light casts none) against without, per backend."""
    out(f"Shadows ({size[0]}×{size[1]}, {frame.triangle_count:,} triangles, one shadowed "
        "directional light): ms/frame, best of the frames")
    out()
    out("A still scene keeps its shadow maps from frame to frame (they do not depend on the "
        "camera); in the moving one the ball moves every frame, so the map is redrawn.")
    out()
    out("| backend | scene | no shadows | shadows | ratio (target ≤ 1.6×) |")
    out("|---|---|---:|---:|---:|")
    for backend in ("cpu", "gl"):
        try:
            plain = Renderer(size, backend=backend)
            shadowed = Renderer(size, backend=backend, shadows=True)
        except Exception as exc:  # noqa: BLE001 - report and carry on with the others
            out(f"| {backend} | | unavailable ({exc}) | | |")
            continue
        for scene in ("still", "moving"):
            step = [0]

            def frame_now(step=step, scene=scene):
                if scene == "still":
                    return frame
                step[0] += 1        # the ball moves a little every frame
                m = frame.matrices.copy()
                m[0, 0, 3] = 1e-3 * step[0]
                return Frame(0.0, 0, frame.paths, m, frame.meshes, frame.materials,
                             frame.nodes, frame.camera, frame.lights, frame.background)

            a = best_time(lambda: plain.render(frame_now()), frames)  # noqa: B023 - called here
            b = best_time(lambda: shadowed.render(frame_now()), frames)  # noqa: B023
            verdict = "met" if b <= 1.6 * a else "not met"
            out(f"| {backend} | {scene} | {a * 1000:.1f} | {b * 1000:.1f} | {b / a:.2f}× "
                f"({verdict}) |")
        plain.close()
        shadowed.close()


def _write(args, lines) -> int:
    if args.markdown:
        with open(args.markdown, "w") as fh:
            fh.write("# Rendering performance\n\nMeasured by `benchmarks/render_bench.py`.\n\n")
            fh.write("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
