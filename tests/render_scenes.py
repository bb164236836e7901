"""Small scenes shared by the renderer's tests and tests/make_golden.py.

Meshes are built here with numpy (no dependence on other builders' tessellation),
so the golden images change only when the renderer does.
"""

from __future__ import annotations

import numpy as np

from kinegraph.animation import Frame
from kinegraph.geometry.mesh import Mesh
from kinegraph.scene import (
    AmbientLight,
    DirectionalLight,
    Material,
    OrthographicCamera,
    PerspectiveCamera,
    PointLight,
    SpotLight,
    Texture,
)

GOLDEN_SIZE = (96, 72)


def uv_sphere(radius=1.0, segments=24, rings=12, name="sphere") -> Mesh:
    """A UV sphere with poles on ±z and exact outward normals."""
    theta = np.linspace(0, np.pi, rings + 1)[1:-1]
    phi = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    ring = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], -1).reshape(-1, 3)
    v = np.concatenate([[[0, 0, 1]], ring, [[0, 0, -1]]])
    tris = []
    for j in range(segments):
        k = (j + 1) % segments
        tris.append((0, 1 + j, 1 + k))
        for r in range(rings - 2):
            a, b = 1 + r * segments + j, 1 + r * segments + k
            c, d = a + segments, b + segments
            tris += [(a, c, d), (a, d, b)]
        last = 1 + (rings - 2) * segments
        tris.append((len(v) - 1, last + k, last + j))
    return Mesh(v * radius, tris, normals=v, name=name)


def box(size=(1, 1, 1), name="box", face_colors=None) -> Mesh:
    """A centred box with 24 vertices (flat normals per side), 12 triangles."""
    sx, sy, sz = np.asarray(size, float) / 2
    verts, tris, normals = [], [], []
    for axis in range(3):
        for sign in (-1, 1):
            n = np.zeros(3)
            n[axis] = sign
            u = np.zeros(3)
            u[(axis + 1) % 3] = 1
            w = np.cross(n, u)
            base = len(verts)
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                verts.append(n + a * u + b * w)
                normals.append(n)
            tris += [(base, base + 1, base + 2), (base, base + 2, base + 3)]
    v = np.asarray(verts) * (sx, sy, sz)
    return Mesh(v, tris, normals=normals, face_colors=face_colors, name=name)


def quad(size=1.0, z=0.0, vertex_colors=None, name="quad") -> Mesh:
    s = size / 2
    v = [(-s, -s, z), (s, -s, z), (s, s, z), (-s, s, z)]
    return Mesh(v, [(0, 1, 2), (0, 2, 3)], vertex_colors=vertex_colors, name=name)


def translate(x, y, z, scale=(1, 1, 1)) -> np.ndarray:
    m = np.diag([*scale, 1.0])
    m[:3, 3] = (x, y, z)
    return m


def make_frame(items, camera, lights, background=(1.0, 1.0, 1.0)) -> Frame:
    """items: (mesh, 4×4 matrix, Material) triples."""
    meshes = [m for m, _, _ in items]
    return Frame(0.0, 0, [f"/{m.name}{i}" for i, m in enumerate(meshes)],
                 np.array([np.asarray(x, float) for _, x, _ in items]).reshape(-1, 4, 4),
                 meshes, [mat for _, _, mat in items], [None] * len(items), camera, lights,
                 background)


def golden_frame(orthographic: bool = False) -> Frame:
    """Every feature at once: smooth sphere, a translucent sphere, face-coloured and
    vertex-coloured objects, a mirrored box, four kinds of light, a gradient."""
    rng = np.random.default_rng(7)
    cube = box((1, 1, 1), face_colors=rng.uniform(0.2, 1.0, (12, 3)), name="cube")
    ground = quad(8.0, vertex_colors=[(0.9, 0.9, 0.9), (0.6, 0.8, 0.6), (0.9, 0.9, 0.6),
                                      (0.7, 0.7, 0.9)], name="ground")
    items = [
        (uv_sphere(1.0), translate(0, 0, 1.0), Material(color=(0.85, 0.3, 0.2), shininess=40)),
        (cube, translate(1.7, 0.9, 0.5), Material(specular=0.1)),
        (box((0.6, 0.6, 1.4), name="post"), translate(-1.6, 0.8, 0.7, (-1, 1, 1)),
         Material(color=(0.3, 0.5, 0.9), emissive=(0.05, 0.05, 0.1))),
        (ground, np.eye(4), Material(specular=0.0)),
        (uv_sphere(0.6, 16, 8, name="glass"), translate(0.6, -1.5, 0.6),
         Material(color=(0.2, 0.8, 0.9), opacity=0.5)),
    ]
    lights = (AmbientLight(intensity=0.3),
              DirectionalLight(direction=(-0.5, 0.6, -1.0), intensity=0.7),
              PointLight(position=(2.5, -2.0, 2.5), intensity=0.6, attenuation=(1.0, 0.05, 0.02)),
              SpotLight(position=(-2.0, -2.5, 3.0), direction=(0.5, 0.8, -1.0), angle=0.45,
                        blend=0.3, color=(1.0, 0.9, 0.6), intensity=0.8))
    if orthographic:
        camera = OrthographicCamera(height=5.5, position=(4.0, -6.0, 4.5), target=(0, 0, 0.6))
    else:
        camera = PerspectiveCamera(fov=np.radians(45), position=(4.0, -6.0, 4.0),
                                   target=(0, 0, 0.6), near=0.5, far=40.0)
    return make_frame(items, camera, lights, background=((0.55, 0.65, 0.85), (0.95, 0.95, 0.9)))


def shadow_frame(orthographic: bool = False) -> Frame:
    """The golden scene with its directional and spot lights casting shadows."""
    frame = golden_frame(orthographic)
    frame.lights = tuple(light.with_(cast_shadows=True)
                         if isinstance(light, (DirectionalLight, SpotLight)) else light
                         for light in frame.lights)
    return frame


def uv_sphere_textured(radius=1.0, segments=24, rings=12, name="checkered") -> Mesh:
    """A UV sphere with texture coordinates: u around z from +x, v from the south
    pole (0) to the north (1); the seam and the poles have a vertex per column."""
    theta = np.linspace(np.pi, 0, rings + 1)            # south → north
    phi = np.linspace(0, 2 * np.pi, segments + 1)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    n = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], -1).reshape(-1, 3)
    uv = np.stack(np.meshgrid(np.linspace(0, 1, rings + 1), np.linspace(0, 1, segments + 1),
                              indexing="ij")[::-1], -1).reshape(-1, 2)
    tris = []
    for r in range(rings):
        for j in range(segments):
            a, b = r * (segments + 1) + j, r * (segments + 1) + j + 1
            c, d = a + segments + 1, b + segments + 1
            if r > 0:
                tris.append((a, b, d))
            if r < rings - 1:
                tris.append((a, d, c))
    return Mesh(n * radius, tris, normals=n, uvs=uv, name=name)


def textured_frame() -> Frame:
    """A checkered sphere on a tiled, receding ground (mipmapped, repeated 6 times)."""
    ground = Mesh([(-6, -6, 0), (6, -6, 0), (6, 6, 0), (-6, 6, 0)], [(0, 1, 2), (0, 2, 3)],
                  uvs=[(0, 0), (6, 0), (6, 6), (0, 6)], name="tiles")
    tiles = Texture.checkerboard(squares=4, size=64, colors=((0.9, 0.85, 0.7), (0.3, 0.35, 0.5)),
                                 name="tiles")
    checks = Texture.checkerboard(squares=8, size=128, colors=("white", (0.8, 0.1, 0.1)),
                                  filter="linear", name="checks")
    items = [
        (uv_sphere_textured(1.0), translate(0, 0, 1.0),
         Material(color=(1.0, 1.0, 0.9), shininess=40, texture=checks)),
        (ground, np.eye(4), Material(color=(1, 1, 1), specular=0.0, texture=tiles)),
    ]
    lights = (AmbientLight(intensity=0.35),
              DirectionalLight(direction=(-0.5, 0.6, -1.0), intensity=0.75))
    camera = PerspectiveCamera(fov=np.radians(45), position=(3.0, -5.0, 2.2),
                               target=(0, 0, 0.8), near=0.5, far=40.0)
    return make_frame(items, camera, lights, background=((0.55, 0.65, 0.85), (0.95, 0.95, 0.9)))


# name → (frame builder, render keyword arguments)
GOLDEN = {
    "flat": (golden_frame, dict(shading="flat")),
    "gouraud": (golden_frame, dict(shading="gouraud")),
    "phong": (golden_frame, dict(shading="phong")),
    "wireframe": (golden_frame, dict(shading="wireframe")),
    "hidden-line": (golden_frame, dict(shading="hidden-line")),
    "phong-aa4": (golden_frame, dict(shading="phong", aa=4)),
    "flat-ortho": (lambda: golden_frame(orthographic=True), dict(shading="flat")),
    "shadows-phong": (shadow_frame, dict(shading="phong")),
    "shadows-phong-ortho": (lambda: shadow_frame(orthographic=True), dict(shading="phong")),
    "textured-phong": (textured_frame, dict(shading="phong")),
}
