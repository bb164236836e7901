"""The triangle mesh every part of kinegraph exchanges.

A :class:`Mesh` holds numpy arrays and nothing else: vertex positions (N×3 float64,
scene units — metres by convention), triangles (M×3 int64 indices, counter-clockwise
seen from outside), optional per-vertex normals, optional colours per face (M×3) or
per vertex (N×3), RGB floats in [0, 1], and optional texture coordinates per vertex
(N×2: u to the right, v up, v = 0 the image's bottom row). It is immutable: the arrays are read-only and
every operation returns a new mesh; derived properties are computed once and cached.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from kinegraph.errors import GeometryError

#: The largest length or coordinate the builders accept, in scene units: far beyond
#: any scene, yet small enough that squared distances and cross products (about
#: 1e200) stay within float64 (largest about 1.8e308); a bigger number is a typo.
MAX_LENGTH = 1e100


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.ascontiguousarray(array)
    array.setflags(write=False)
    return array


class _cached:
    """A property computed on first use and kept in the mesh's ``_cache`` dict.

    ``functools.cached_property`` stores into the instance ``__dict__``; a Mesh has
    none (only its slots), so no attribute can be added or rebound by mistake, and
    the cache lives in one slot instead.
    """

    def __init__(self, compute):
        self.compute = compute
        self.name = compute.__name__
        self.__doc__ = compute.__doc__

    def __set_name__(self, owner, name: str) -> None:
        self.name = name

    def __get__(self, mesh, owner=None):
        if mesh is None:
            return self
        cache = mesh._cache
        if self.name not in cache:
            cache[self.name] = self.compute(mesh)
        return cache[self.name]


class Mesh:
    """An immutable triangle mesh.

    Parameters
    ----------
    vertices : (N, 3) array of float, positions.
    triangles : (M, 3) array of int, vertex indices of each triangle.
    normals : optional (N, 3) per-vertex normals; when absent, area-weighted vertex
        normals are derived on demand.
    face_colors : optional (M, 3) RGB in [0, 1], one colour per triangle.
    vertex_colors : optional (N, 3) RGB in [0, 1], one colour per vertex.
    name : optional label, used in error messages and exported files.
    uvs : optional (N, 2) texture coordinates, one (u, v) per vertex: u runs to the
        right of the image and v up (v = 0 is the image's bottom row, as in OBJ and
        OpenGL); values outside [0, 1] repeat or clamp as the texture says.
    """

    # No __dict__: the fields below are all a mesh has (derived values go in _cache,
    # see _cached), and __setattr__ refuses to rebind them.
    __slots__ = ("vertices", "triangles", "_normals", "face_colors", "vertex_colors",
                 "name", "uvs", "_cache")

    def __init__(self, vertices, triangles, normals=None, face_colors=None,
                 vertex_colors=None, name: str = "mesh", uvs=None):
        v = np.asarray(vertices, dtype=np.float64)
        if v.size == 0:
            v = v.reshape(0, 3)
        t = np.asarray(triangles, dtype=np.int64)
        if t.size == 0:
            t = t.reshape(0, 3)
        if v.ndim != 2 or v.shape[1] != 3:
            raise GeometryError(f"mesh {name!r}: vertices have shape {v.shape}; "
                                "expected (N, 3)")
        if t.ndim != 2 or t.shape[1] != 3:
            raise GeometryError(f"mesh {name!r}: triangles have shape {t.shape}; "
                                "expected (M, 3)")
        if not np.all(np.isfinite(v)):
            bad = int(np.flatnonzero(~np.isfinite(v).all(axis=1))[0])
            raise GeometryError(f"mesh {name!r}: vertex {bad} has a non-finite "
                                f"coordinate {v[bad].tolist()}; coordinates must be finite")
        if len(t) and (t.min() < 0 or t.max() >= len(v)):
            bad = int(np.flatnonzero((t < 0).any(axis=1) | (t >= len(v)).any(axis=1))[0])
            raise GeometryError(f"mesh {name!r}: triangle {bad} {t[bad].tolist()} "
                                f"indexes outside the {len(v)} vertices (valid: 0..{len(v) - 1})")
        self._set_fields(
            vertices=_frozen(v), triangles=_frozen(t), name=name,
            _normals=None if normals is None else self._check(normals, len(v), "normals", name),
            face_colors=(None if face_colors is None
                         else self._check(face_colors, len(t), "face_colors", name)),
            vertex_colors=(None if vertex_colors is None
                           else self._check(vertex_colors, len(v), "vertex_colors", name)),
            uvs=None if uvs is None else self._check(uvs, len(v), "uvs", name, width=2))

    def _set_fields(self, **fields) -> None:
        for key, value in fields.items():
            object.__setattr__(self, key, value)
        object.__setattr__(self, "_cache", {})

    def __setattr__(self, key, value):
        raise GeometryError(f"mesh {self.name!r} is immutable: cannot set {key!r}; use "
                            f"mesh.replace({key.lstrip('_')}=...) for a changed copy")

    def __reduce__(self):
        # copies and pickles are built anew: arrays read-only again, an empty cache
        return (Mesh, (self.vertices, self.triangles, self._normals, self.face_colors,
                       self.vertex_colors, self.name, self.uvs))

    @staticmethod
    def _check(array, rows: int, what: str, name: str, width: int = 3) -> np.ndarray:
        try:
            a = np.asarray(array, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise GeometryError(f"mesh {name!r}: {what} are not numbers ({exc}); expected "
                                f"a ({rows}, {width}) array") from None
        if a.ndim == 1 and a.shape == (width,):
            a = np.broadcast_to(a, (rows, width))
        if a.shape != (rows, width):
            raise GeometryError(f"mesh {name!r}: {what} have shape {a.shape}; "
                                f"expected ({rows}, {width})")
        if not np.all(np.isfinite(a)):
            raise GeometryError(f"mesh {name!r}: {what} contain non-finite values")
        return _frozen(a)

    # ------------------------------------------------------------------ basics
    def __repr__(self) -> str:
        return (f"Mesh({self.name!r}, {len(self.vertices)} vertices, "
                f"{len(self.triangles)} triangles)")

    @property
    def vertex_count(self) -> int:
        return len(self.vertices)

    @property
    def triangle_count(self) -> int:
        return len(self.triangles)

    @property
    def has_uvs(self) -> bool:
        """True when the mesh carries texture coordinates (``uvs``)."""
        return self.uvs is not None

    def replace(self, **changes) -> Mesh:
        """A copy with some fields replaced (vertices, triangles, normals, colours,
        name, uvs)."""
        fields = dict(vertices=self.vertices, triangles=self.triangles,
                      normals=self._normals, face_colors=self.face_colors,
                      vertex_colors=self.vertex_colors, name=self.name, uvs=self.uvs)
        fields.update(changes)
        return Mesh(**fields)

    # --------------------------------------------------------- derived, cached
    @_cached
    def _corners(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        v, t = self.vertices, self.triangles
        return _frozen(v[t[:, 0]]), _frozen(v[t[:, 1]]), _frozen(v[t[:, 2]])

    @_cached
    def face_cross(self) -> np.ndarray:
        """(M, 3) cross products (b − a) × (c − a): twice the area, along the normal."""
        a, b, c = self._corners
        return _frozen(np.cross(b - a, c - a))

    @_cached
    def face_areas(self) -> np.ndarray:
        """(M,) triangle areas (square units)."""
        return _frozen(0.5 * np.linalg.norm(self.face_cross, axis=1))

    @_cached
    def face_normals(self) -> np.ndarray:
        """(M, 3) unit face normals (zero for degenerate triangles)."""
        cross = self.face_cross
        length = np.linalg.norm(cross, axis=1, keepdims=True)
        return _frozen(np.divide(cross, length, out=np.zeros_like(cross), where=length > 0))

    @property
    def normals(self) -> np.ndarray:
        """(N, 3) unit vertex normals: the given ones, or area-weighted face normals."""
        if self._normals is not None:
            return self._normals
        return self.vertex_normals

    @property
    def has_explicit_normals(self) -> bool:
        return self._normals is not None

    @_cached
    def vertex_normals(self) -> np.ndarray:
        """(N, 3) area-weighted average of the adjacent face normals, unit length."""
        acc = np.zeros_like(self.vertices)
        cross = self.face_cross  # length = 2·area, so summing it weights by area
        for k in range(3):
            np.add.at(acc, self.triangles[:, k], cross)
        length = np.linalg.norm(acc, axis=1, keepdims=True)
        return _frozen(np.divide(acc, length, out=np.zeros_like(acc), where=length > 0))

    @_cached
    def bounds(self) -> np.ndarray:
        """(2, 3) array: minimum and maximum corner of the bounding box."""
        if len(self.vertices) == 0:
            return _frozen(np.zeros((2, 3)))
        return _frozen(np.stack([self.vertices.min(axis=0), self.vertices.max(axis=0)]))

    @property
    def extents(self) -> np.ndarray:
        """(3,) size of the bounding box along x, y, z."""
        return _frozen(self.bounds[1] - self.bounds[0])

    @property
    def centroid(self) -> np.ndarray:
        """(3,) centre of the bounding box."""
        return _frozen(self.bounds.mean(axis=0))

    @_cached
    def area(self) -> float:
        """Total surface area (square units)."""
        return float(self.face_areas.sum())

    @_cached
    def volume(self) -> float:
        """Signed enclosed volume (cubic units) by the divergence theorem.

        Positive for a closed mesh whose triangles wind counter-clockwise seen from
        outside; meaningful only when :attr:`is_watertight`.
        """
        a, b, c = self._corners
        return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)

    @_cached
    def edges_unique_counts(self) -> tuple[np.ndarray, np.ndarray]:
        """Undirected edges (K, 2) and how many triangles use each."""
        t = self.triangles
        e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
        e.sort(axis=1)
        # One int64 key per edge (lo·N + hi) sorts like the (lo, hi) rows and is far
        # faster to unique than rows (np.unique(axis=0) sorts opaque byte views).
        n = max(len(self.vertices), 1)
        keys, counts = np.unique(e[:, 0] * n + e[:, 1], return_counts=True)
        edges = np.stack([keys // n, keys % n], axis=1)
        return _frozen(edges), _frozen(counts)

    @_cached
    def is_watertight(self) -> bool:
        """True when every edge is shared by exactly two triangles, used once in
        each direction (closed and consistently oriented)."""
        if len(self.triangles) == 0:
            return False
        _, counts = self.edges_unique_counts
        if not np.all(counts == 2):
            return False
        t = self.triangles
        directed = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
        keys = np.sort(directed[:, 0] * max(len(self.vertices), 1) + directed[:, 1])
        return not bool(np.any(keys[1:] == keys[:-1]))

    # ------------------------------------------------------------- operations
    def transformed(self, matrix) -> Mesh:
        """The mesh under a 4×4 affine matrix (column vectors, p' = M @ p).

        Normals are transformed by the inverse transpose; a mirroring matrix
        (negative determinant) also flips the winding so outside stays outside.
        """
        m = np.asarray(matrix, dtype=np.float64)
        if m.shape != (4, 4):
            raise GeometryError(f"mesh {self.name!r}: transform has shape {m.shape}; "
                                "expected a 4×4 matrix")
        linear, shift = m[:3, :3], m[:3, 3]
        vertices = self.vertices @ linear.T + shift
        triangles = self.triangles
        det = np.linalg.det(linear)
        if det < 0:
            triangles = triangles[:, ::-1]
        normals = None
        if self._normals is not None:
            # The cofactor matrix is det · (M⁻¹)ᵀ: the inverse transpose up to a factor
            # that normalizing removes, and defined for a singular M too (a scale keyed
            # to 0 flattens the mesh; its normals then face across the flat plane).
            a, b, c = linear.T
            cofactor = np.column_stack([np.cross(b, c), np.cross(c, a), np.cross(a, b)])
            n = self._normals @ (cofactor.T if det >= 0 else -cofactor.T)
            length = np.linalg.norm(n, axis=1, keepdims=True)
            normals = np.divide(n, length, out=np.zeros_like(n), where=length > 0)
        face_colors = self.face_colors
        return Mesh(vertices, triangles, normals, face_colors, self.vertex_colors, self.name,
                    self.uvs)

    def translated(self, offset) -> Mesh:
        """The mesh moved by an (x, y, z) offset."""
        m = np.eye(4)
        m[:3, 3] = offset
        return self.transformed(m)

    def scaled(self, factor) -> Mesh:
        """The mesh scaled about the origin by a number or an (sx, sy, sz) triple."""
        m = np.eye(4)
        m[[0, 1, 2], [0, 1, 2]] = np.broadcast_to(np.asarray(factor, float), (3,))
        return self.transformed(m)

    def with_color(self, color) -> Mesh:
        """The mesh with one RGB colour (0–1) on every face."""
        rgb = np.asarray(color, dtype=np.float64)
        return self.replace(face_colors=np.broadcast_to(rgb, (len(self.triangles), 3)),
                            vertex_colors=None)

    def flipped(self) -> Mesh:
        """The mesh with every triangle's winding (and so its normal) reversed."""
        normals = None if self._normals is None else -self._normals
        return self.replace(triangles=self.triangles[:, ::-1], normals=normals)

    def merged(self, *others: Mesh) -> Mesh:
        """One mesh holding this and the others (no vertices are welded).

        Colours survive when every part has them of the same kind; explicit normals
        survive when every part has them; texture coordinates survive when any part
        has them (parts without contribute (0, 0)).
        """
        return merge([self, *others], name=self.name)

    def welded(self, tolerance: float = 1e-9) -> Mesh:
        """Vertices closer than ``tolerance`` merged; triangles left degenerate by
        the merge are dropped. Face colours are kept, vertex normals re-derived.

        Vertices with texture coordinates merge only when their (u, v) agree within
        ``tolerance`` too, so a texture seam stays a seam."""
        if len(self.vertices) == 0:
            return self
        keys = np.round(self.vertices / tolerance).astype(np.int64)
        if self.uvs is not None:
            keys = np.hstack([keys, np.round(self.uvs / tolerance).astype(np.int64)])
        _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
        inverse = inverse.reshape(-1)
        tris = inverse[self.triangles]
        keep = ((tris[:, 0] != tris[:, 1]) & (tris[:, 1] != tris[:, 2])
                & (tris[:, 2] != tris[:, 0]))
        vcol = None if self.vertex_colors is None else self.vertex_colors[first]
        fcol = None if self.face_colors is None else self.face_colors[keep]
        uvs = None if self.uvs is None else self.uvs[first]
        return Mesh(self.vertices[first], tris[keep], None, fcol, vcol, self.name, uvs)

    def to_trimesh(self):
        """This mesh as a ``trimesh.Trimesh`` (no processing, same vertex order).

        Colours go to ``visual`` as colours; otherwise texture coordinates go to
        ``visual.uv`` (trimesh holds one kind of visual)."""
        import trimesh  # imported on first use: start-up speed

        kwargs = {}
        if self.uvs is not None and self.face_colors is None and self.vertex_colors is None:
            kwargs["visual"] = trimesh.visual.TextureVisuals(uv=np.array(self.uvs))
        elif self.face_colors is not None:
            kwargs["face_colors"] = np.clip(np.round(self.face_colors * 255), 0, 255).astype(np.uint8)
        elif self.vertex_colors is not None:
            kwargs["vertex_colors"] = np.clip(np.round(self.vertex_colors * 255), 0, 255).astype(np.uint8)
        return trimesh.Trimesh(vertices=np.array(self.vertices), faces=np.array(self.triangles),
                               process=False, **kwargs)

    @classmethod
    def from_trimesh(cls, tm, name: str = "mesh") -> Mesh:
        """A Mesh from a ``trimesh.Trimesh``, keeping face or vertex colours and
        texture coordinates (``visual.uv``)."""
        face_colors = vertex_colors = uvs = None
        visual = getattr(tm, "visual", None)
        kind = getattr(visual, "kind", None)
        uv = getattr(visual, "uv", None) if kind == "texture" else None
        if uv is not None and len(uv) == len(tm.vertices):
            uvs = np.asarray(uv, dtype=np.float64)[:, :2]
        if kind == "face":
            face_colors = np.asarray(visual.face_colors)[:, :3] / 255.0
        elif kind == "vertex":
            vertex_colors = np.asarray(visual.vertex_colors)[:, :3] / 255.0
        return cls(np.asarray(tm.vertices), np.asarray(tm.faces), None, face_colors,
                   vertex_colors, name, uvs)


def merge(meshes: Iterable[Mesh], name: str = "merged") -> Mesh:
    """One mesh made of several, vertex arrays stacked and indices offset."""
    meshes = list(meshes)
    if not meshes:
        return Mesh(np.zeros((0, 3)), np.zeros((0, 3), int), name=name)
    offsets = np.cumsum([0] + [m.vertex_count for m in meshes[:-1]])
    vertices = np.concatenate([m.vertices for m in meshes])
    triangles = np.concatenate([m.triangles + o for m, o in zip(meshes, offsets)])
    normals = (np.concatenate([m._normals for m in meshes])
               if all(m._normals is not None for m in meshes) else None)
    face_colors = vertex_colors = None
    if all(m.face_colors is not None for m in meshes):
        face_colors = np.concatenate([m.face_colors for m in meshes])
    elif all(m.vertex_colors is not None for m in meshes):
        vertex_colors = np.concatenate([m.vertex_colors for m in meshes])
    elif any(m.face_colors is not None or m.vertex_colors is not None for m in meshes):
        # Mixed colouring: bake everything to per-face colours (white where absent).
        parts = []
        for m in meshes:
            if m.face_colors is not None:
                parts.append(m.face_colors)
            elif m.vertex_colors is not None:
                parts.append(m.vertex_colors[m.triangles].mean(axis=1))
            else:
                parts.append(np.ones((m.triangle_count, 3)))
        face_colors = np.concatenate(parts)
    uvs = None
    if any(m.uvs is not None for m in meshes):
        uvs = np.concatenate([m.uvs if m.uvs is not None else np.zeros((m.vertex_count, 2))
                              for m in meshes])
    return Mesh(vertices, triangles, normals, face_colors, vertex_colors, name, uvs)
