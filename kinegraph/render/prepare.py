"""Frame → flat arrays for the rasterizers, in one vectorized pass per object.

A :class:`Prepared` holds the whole frame's geometry in world space — positions,
unit normals, colours, triangles indexing one global vertex array — plus clip-space
positions for the camera, per-object materials, the packed lights and the order of
the drawing passes (opaque objects first, then each translucent object, farthest
first). Arithmetic on coordinates is written out element by element rather than
through matrix products: BLAS kernels differ from CPU to CPU in their last bits,
and the CPU renderer promises the same image bit for bit everywhere.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np

from kinegraph import validate
from kinegraph.errors import RenderError
from kinegraph.render.shading import pack_lights, specular_cutoff
from kinegraph.scene.camera import OrthographicCamera
from kinegraph.scene.material import DEFAULT_MATERIAL
from kinegraph.vectors import unit_rows


def apply_affine(points: np.ndarray, m: np.ndarray) -> np.ndarray:
    """(n, 3) points through the affine part of a 4×4 matrix, term by term."""
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    out = np.empty((len(points), 3), dtype=np.float64)
    for i in range(3):
        out[:, i] = x * m[i, 0] + y * m[i, 1] + z * m[i, 2] + m[i, 3]
    return out


def apply_linear(vectors: np.ndarray, m: np.ndarray) -> np.ndarray:
    """(n, 3) vectors through a 3×3 matrix, term by term."""
    x, y, z = vectors[:, 0], vectors[:, 1], vectors[:, 2]
    out = np.empty((len(vectors), 3), dtype=np.float64)
    for i in range(3):
        out[:, i] = x * m[i, 0] + y * m[i, 1] + z * m[i, 2]
    return out


def to_clip(points: np.ndarray, m: np.ndarray) -> np.ndarray:
    """(n, 3) world points → (n, 4) homogeneous clip coordinates."""
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    out = np.empty((len(points), 4), dtype=np.float64)
    for i in range(4):
        out[:, i] = x * m[i, 0] + y * m[i, 1] + z * m[i, 2] + m[i, 3]
    return out


def cross_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.stack([a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
                     a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                     a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]], axis=1)


# ------------------------------------------------------------------ per mesh
class MeshData:
    """What the renderer derives once from a Mesh (it is immutable, so this can
    be kept across frames): float64 arrays and, on demand, its drawable edges."""

    __slots__ = ("mesh", "vertices", "triangles", "triangles_mirrored", "normals", "face_colors",
                 "vertex_colors", "uvs", "_edges", "_all_edges", "_world_key", "_world")

    def __init__(self, mesh):
        self.mesh = mesh
        self.vertices = np.asarray(mesh.vertices, dtype=np.float64)
        self.triangles = np.asarray(mesh.triangles, dtype=np.int64)
        # a mirroring matrix turns counter-clockwise triangles clockwise; the
        # swapped order keeps "front" meaning "outside"
        self.triangles_mirrored = np.ascontiguousarray(self.triangles[:, [0, 2, 1]])
        self.normals = (np.asarray(mesh.normals, dtype=np.float64) if mesh.vertex_count
                        else np.zeros((0, 3)))
        self.face_colors = None if mesh.face_colors is None else np.asarray(mesh.face_colors, np.float64)
        self.vertex_colors = (None if mesh.vertex_colors is None
                              else np.asarray(mesh.vertex_colors, np.float64))
        self.uvs = None if getattr(mesh, "uvs", None) is None else np.asarray(mesh.uvs, np.float64)
        self._edges = None
        self._all_edges = None
        self._world_key = None
        self._world = None

    def world(self, m: np.ndarray):
        """Positions and unit normals through world matrix ``m`` (the last result is
        kept: objects that stand still cost nothing on the next frame)."""
        key = m.tobytes()
        if key != self._world_key:
            normal_matrix = np.linalg.inv(m[:3, :3]).T
            self._world = (apply_affine(self.vertices, m),
                           unit_rows(apply_linear(self.normals, normal_matrix)))
            self._world_key = key
        return self._world

    @property
    def edges(self) -> np.ndarray:
        """(E, 2) vertex pairs drawn in the line modes: every triangle edge once,
        except the diagonal shared by two coplanar triangles (a quad's split is
        not an edge of the polygon the user drew)."""
        if self._edges is None:
            t = self.triangles
            if len(t) == 0:
                self._edges = np.zeros((0, 2), dtype=np.int64)
                return self._edges
            pairs = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
            faces = np.tile(np.arange(len(t)), 3)
            pairs = np.sort(pairs, axis=1)
            uniq, inverse, counts = np.unique(pairs, axis=0, return_inverse=True, return_counts=True)
            inverse = inverse.reshape(-1)
            keep = np.ones(len(uniq), dtype=bool)
            shared = np.flatnonzero(counts == 2)
            if len(shared):
                order = np.argsort(inverse, kind="stable")
                starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
                f0 = faces[order[starts[shared]]]
                f1 = faces[order[starts[shared] + 1]]
                fn = np.asarray(self.mesh.face_normals, dtype=np.float64)
                dots = np.einsum("ij,ij->i", fn[f0], fn[f1])
                keep[shared[dots > 1.0 - 1e-9]] = False
            self._edges = uniq[keep]
        return self._edges

    @property
    def all_edges(self) -> np.ndarray:
        """(E, 2) vertex pairs: every triangle edge once, coplanar diagonals and the
        grid of flat subdivided faces included (the line modes' ``edges="all"``)."""
        if self._all_edges is None:
            t = self.triangles
            pairs = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
            self._all_edges = (np.unique(pairs, axis=0) if len(pairs)
                               else np.zeros((0, 2), dtype=np.int64))
        return self._all_edges


class MeshCache:
    """Recently drawn meshes → :class:`MeshData`, keyed by ``id`` (the entry keeps
    the mesh alive, so an id cannot be reused while cached). Least recently used
    entries go first once there are more than ``capacity`` meshes or more than
    ``max_vertices`` vertices in all (time-varying geometry makes a new mesh
    every frame; the cache must not keep a whole film of them)."""

    def __init__(self, capacity: int = 256, max_vertices: int = 4_000_000):
        self.capacity = capacity
        self.max_vertices = max_vertices
        self._entries: OrderedDict[int, MeshData] = OrderedDict()
        self._vertices = 0
        self.evicted: list = []   # MeshData dropped since the owner last looked
        self.last_geometry = None  # see prepare()

    def get(self, mesh) -> MeshData:
        key = id(mesh)
        data = self._entries.get(key)
        if data is not None and data.mesh is mesh:
            self._entries.move_to_end(key)
            return data
        if data is not None:       # a dead mesh's id reused by a new one
            self._drop(key)
        data = MeshData(mesh)
        self._entries[key] = data
        self._vertices += len(data.vertices)
        while len(self._entries) > 1 and (len(self._entries) > self.capacity
                                          or self._vertices > self.max_vertices):
            self._drop(next(iter(self._entries)))
        return data

    def _drop(self, key):
        old = self._entries.pop(key)
        self._vertices -= len(old.vertices)
        self.evicted.append(old)

    def __len__(self):
        return len(self._entries)


# ------------------------------------------------------------------ per frame
@dataclass
class Prepared:
    """A frame's geometry as flat arrays (world space unless said otherwise)."""

    width: int
    height: int
    eye: np.ndarray            # (3,) camera position
    view_dir: np.ndarray       # (3,) unit direction the camera looks along
    orthographic: bool
    view_projection: np.ndarray
    positions: np.ndarray      # (N, 3)
    normals: np.ndarray        # (N, 3) unit
    vertex_colors: np.ndarray  # (N, 3), zero for objects without
    vertex_object: np.ndarray  # (N,) int32
    triangles: np.ndarray      # (M, 3) int64 into positions
    triangle_object: np.ndarray  # (M,) int32
    face_colors: np.ndarray    # (M, 3) base colour of triangles (face or material colour)
    front: np.ndarray          # (M,) bool: the side facing the camera is the outside
    clip: np.ndarray           # (N, 4)
    object_uses_vertex_colors: np.ndarray  # (K,) bool
    object_materials: np.ndarray  # (K, 10) ambient diffuse specular shininess emissive rgb
    #                               opacity, specular cutoff, receives shadows (1/0)
    lights: np.ndarray         # (L, 16)
    passes: list = field(default_factory=list)  # [(first triangle, end, opacity, object)]
    objects: list = field(default_factory=list)  # (MeshData, matrix, material) in drawing order
    casts: list = field(default_factory=list)    # per object: its node casts shadows
    n_opaque: int = 0          # objects[:n_opaque] are opaque
    vertex_offsets: np.ndarray = None  # (K + 1,) first vertex of each object
    triangle_offsets: np.ndarray = None
    uvs: np.ndarray = None     # (N, 2) texture coordinates, zero for objects without
    #                            (a (1, 2) placeholder when no object is textured)
    object_textures: np.ndarray = None  # (K,) int32 index into textures, −1 for none
    textures: list = field(default_factory=list)  # distinct Textures, by first use


def parse_background(background):
    """A colour (RGB in [0, 1] or a name) → (rgb, rgb); a (top, bottom) pair of colours
    → itself, for a vertical gradient; as float64 arrays."""
    if background is None:
        background = (1.0, 1.0, 1.0)
    if not isinstance(background, str) and hasattr(background, "__len__") and len(background) == 2:
        top, bottom = (validate.color(c, f"frame background {which}", RenderError)
                       for c, which in zip(background, ("top", "bottom")))
        return np.array(top), np.array(bottom)
    try:
        rgb = validate.color(background, "frame background", RenderError)
    except RenderError:
        raise RenderError(f"frame background = {background!r}: expected an RGB colour (three numbers "
                          "0–1, or a colour name) or a (top, bottom) pair of them for a vertical "
                          "gradient") from None
    return np.array(rgb), np.array(rgb)


def camera_of(frame):
    camera = getattr(frame, "camera", None)
    if camera is None or not hasattr(camera, "projection_matrix"):
        raise RenderError("the frame has no camera; evaluate the animation with a camera "
                          "(PerspectiveCamera or OrthographicCamera) to render it")
    return camera


@dataclass
class Plan:
    """What both backends need before any per-vertex work: the camera matrices,
    the objects in drawing order (opaque ones as given, then translucent ones
    farthest first) and the packed lights."""

    width: int
    height: int
    view_projection: np.ndarray
    eye: np.ndarray
    view_dir: np.ndarray
    orthographic: bool
    objects: list              # (MeshData, world matrix, Material)
    n_opaque: int
    lights: np.ndarray
    casts: list = field(default_factory=list)     # per object: its node casts shadows
    receives: list = field(default_factory=list)  # per object: its node receives them


def plan(frame, width: int, height: int, cache: MeshCache) -> Plan:
    """Draw order and camera of ``frame`` for a ``width`` × ``height`` image (the
    pixels actually rasterized, i.e. after supersampling)."""
    camera = camera_of(frame)
    aspect = width / height
    view = np.asarray(camera.view_matrix, dtype=np.float64)
    proj = np.asarray(camera.projection_matrix(aspect), dtype=np.float64)
    vp = proj @ view  # 4×4 only; its tiny product is computed the same way everywhere
    eye = np.asarray(camera.position, dtype=np.float64)
    view_dir = unit_rows((np.asarray(camera.target, np.float64) - eye)[None])[0]
    orthographic = isinstance(camera, OrthographicCamera)

    items = []
    for k, (matrix, mesh, material) in enumerate(zip(frame.matrices, frame.meshes, frame.materials)):
        if mesh is None or mesh.triangle_count == 0:
            continue
        m = np.asarray(matrix, dtype=np.float64)
        if m.shape != (4, 4) or not np.all(np.isfinite(m)):
            raise RenderError(f"draw item {k} ({frame.paths[k] if k < len(frame.paths) else '?'}) "
                              "has a world matrix that is not a finite 4×4 matrix")
        if np.linalg.det(m[:3, :3]) == 0:
            raise RenderError(f"draw item {k} ({mesh.name!r}) has a singular world matrix "
                              "(a zero scale); it cannot be drawn")
        if material is None:
            material = DEFAULT_MATERIAL
        if material.opacity <= 0.0:
            continue  # invisible: nothing to draw, nothing hidden behind it
        material.check_uvs(mesh)
        node = frame.nodes[k] if k < len(getattr(frame, "nodes", ()) or ()) else None
        items.append((cache.get(mesh), m, material, bool(getattr(node, "cast_shadows", True)),
                      bool(getattr(node, "receive_shadows", True))))

    opaque = [it for it in items if it[2].opacity >= 1.0]
    translucent = [it for it in items if it[2].opacity < 1.0]
    if translucent:
        depths = []
        for data, m, *_ in translucent:
            centre = apply_affine(((data.mesh.bounds[0] + data.mesh.bounds[1]) / 2)[None], m)[0]
            depths.append(float(np.dot(centre - eye, view_dir)))
        order = sorted(range(len(translucent)), key=lambda i: -depths[i])
        translucent = [translucent[i] for i in order]
    ordered = opaque + translucent
    return Plan(width, height, vp, eye, view_dir, orthographic, [it[:3] for it in ordered],
                len(opaque), pack_lights(frame.lights), [it[3] for it in ordered],
                [it[4] for it in ordered])


def _geometry(objects, receives):
    """World-space arrays of all objects, concatenated in drawing order."""
    pos, nrm, vcol, tris, fcol = [], [], [], [], []
    uses_vc = np.zeros(len(objects), dtype=bool)
    textures, texture_index = [], {}
    obj_tex = np.full(len(objects), -1, dtype=np.int32)
    mats = np.zeros((len(objects), 10), dtype=np.float64)
    v_off = np.zeros(len(objects) + 1, dtype=np.int64)
    t_off = np.zeros(len(objects) + 1, dtype=np.int64)
    for k, (data, m, material) in enumerate(objects):
        world_pos, world_nrm = data.world(m)
        pos.append(world_pos)
        nrm.append(world_nrm)
        nv, nt = len(data.vertices), len(data.triangles)
        tri = data.triangles_mirrored if np.linalg.det(m[:3, :3]) < 0 else data.triangles
        tris.append(tri + v_off[k])
        if data.vertex_colors is not None:
            uses_vc[k] = True
            vcol.append(data.vertex_colors)
            fcol.append(np.zeros((nt, 3)))
        else:
            vcol.append(np.zeros((nv, 3)))
            fc = data.face_colors if data.face_colors is not None else \
                np.broadcast_to(np.asarray(material.color, np.float64), (nt, 3))
            fcol.append(fc)
        texture = getattr(material, "texture", None)
        if texture is not None:
            if texture.key not in texture_index:
                texture_index[texture.key] = len(textures)
                textures.append(texture)
            obj_tex[k] = texture_index[texture.key]
        mats[k] = (material.ambient, material.diffuse, material.specular, material.shininess,
                   *material.emissive, material.opacity, specular_cutoff(material.shininess),
                   1.0 if receives[k] else 0.0)
        v_off[k + 1] = v_off[k] + nv
        t_off[k + 1] = t_off[k] + nt

    def cat(parts, shape, dtype=np.float64):
        if len(parts) == 1:
            return np.ascontiguousarray(parts[0], dtype=dtype)
        return np.ascontiguousarray(np.concatenate(parts).astype(dtype, copy=False)) if parts \
            else np.zeros(shape, dtype=dtype)

    return dict(
        positions=cat(pos, (0, 3)), normals=cat(nrm, (0, 3)), vertex_colors=cat(vcol, (0, 3)),
        triangles=cat(tris, (0, 3), np.int64), face_colors=cat(fcol, (0, 3)),
        vertex_object=np.repeat(np.arange(len(objects), dtype=np.int32), np.diff(v_off)),
        triangle_object=np.repeat(np.arange(len(objects), dtype=np.int32), np.diff(t_off)),
        object_uses_vertex_colors=uses_vc, object_materials=mats, vertex_offsets=v_off,
        triangle_offsets=t_off, object_textures=obj_tex, textures=textures,
        # only textured objects read uvs: an untextured frame copies none
        uvs=cat([d.uvs if d.uvs is not None else np.zeros((len(d.vertices), 2))
                 for d, _, _ in objects], (0, 2)) if textures else np.zeros((1, 2)))


def prepare(frame, width: int, height: int, cache: MeshCache, facing: bool = True) -> Prepared:
    """Flatten ``frame`` into world-space arrays (see :class:`Prepared`); with
    ``facing=False`` :attr:`Prepared.front` is left for the caller to fill.

    When the objects, their matrices and materials are those of the previous call
    with the same ``cache`` (a still scene, perhaps seen by a moving camera), the
    world-space arrays are reused (treat them as read-only)."""
    p = plan(frame, width, height, cache)
    objects, eye, view_dir, orthographic, vp = p.objects, p.eye, p.view_dir, p.orthographic, \
        p.view_projection
    # the key holds the MeshData themselves, so a compared identity cannot be stale
    key = [(data, m.tobytes(), material, r) for (data, m, material), r in zip(objects, p.receives)]
    last = getattr(cache, "last_geometry", None)
    if last is not None and len(last[0]) == len(key) and all(
            a[0] is b[0] and a[1:] == b[1:] for a, b in zip(last[0], key)):
        geo = last[1]
    else:
        geo = _geometry(objects, p.receives)
        cache.last_geometry = (key, geo, None, None)
        last = cache.last_geometry
    positions, triangles = geo["positions"], geo["triangles"]
    vp_key = vp.tobytes()
    if last[2] == vp_key:
        clip = last[3]
    else:
        clip = to_clip(positions, vp)
        cache.last_geometry = (key, geo, vp_key, clip)

    if facing:
        a = positions[triangles[:, 0]]
        cr = cross_rows(positions[triangles[:, 1]] - a, positions[triangles[:, 2]] - a)
        towards = (-view_dir)[None] if orthographic else eye[None] - a
        front = (cr[:, 0] * towards[:, 0] + cr[:, 1] * towards[:, 1]
                 + cr[:, 2] * towards[:, 2]) >= 0
    else:
        front = np.empty(len(triangles), dtype=np.bool_)

    prepared = Prepared(width=width, height=height, eye=eye, view_dir=view_dir,
                        orthographic=orthographic, view_projection=vp, front=front, clip=clip,
                        lights=p.lights, objects=objects, casts=p.casts, n_opaque=p.n_opaque, **geo)
    t_off, mats, n_opaque = geo["triangle_offsets"], geo["object_materials"], p.n_opaque
    if n_opaque:
        prepared.passes.append((0, int(t_off[n_opaque]), 1.0, -1))
    for k in range(n_opaque, len(objects)):
        prepared.passes.append((int(t_off[k]), int(t_off[k + 1]), float(mats[k, 7]), k))
    return prepared
