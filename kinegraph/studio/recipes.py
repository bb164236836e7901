"""Mesh recipes of studio nodes: what to build, as plain JSON, and the builders.

A recipe is an object with a ``type`` and that type's parameters (see
``docs/studio.md``): the primitives ``cuboid``, ``sphere``, ``cylinder``, ``cone``,
``torus``, ``disc``, ``grid``; ``revolve`` (a (radius, height) profile turned about
z); ``polyhedron`` (vertices and 3- or 4-vertex faces with a colour each);
``extrude`` (a 2-D outline lifted along z); ``mesh_asset`` (an uploaded mesh, by the
SHA-256 of its file, see :mod:`kinegraph.studio.assets`); ``conjugate`` (the
envelope of a conjugate-surface problem, the tables of a TOML problem file); ``plasm``
(a PLaSM program, run in the language's sandbox with a time budget; its value is the
mesh).

:func:`recipe_key` is a stable hash of a recipe's JSON, so a mesh is rebuilt only
when its recipe changes. Every count is bounded (see :mod:`kinegraph.studio.schema`).
"""

from __future__ import annotations

import hashlib
import json

import numpy as np

import kinegraph.geometry as geo
from kinegraph.errors import KinegraphError
from kinegraph.studio.assets import AssetStore
from kinegraph.studio.schema import (
    MAX_COORD,
    MAX_GRID,
    MAX_PROFILE_POINTS,
    MAX_SEGMENTS,
    MAX_VERTICES,
    DocumentError,
    boolean,
    colour,
    get,
    integer,
    number,
    points,
    vector,
)

PRIMITIVES = ("cuboid", "sphere", "cylinder", "cone", "torus", "disc", "grid")
RECIPE_TYPES = PRIMITIVES + ("revolve", "polyhedron", "extrude", "mesh_asset", "plasm",
                             "conjugate")
# recipes whose builders make natural texture coordinates (with uvs=True)
UV_RECIPES = PRIMITIVES + ("revolve", "extrude")
MAX_PLASM_SOURCE = 65536     # characters of a plasm recipe's program
PLASM_BUDGET = (5.0, 0.1, 30.0)   # a plasm node's build time (s): default, least, most
_POSITIVE = (1e-9, MAX_COORD)


def recipe_key(recipe) -> str:
    """A stable hash of a recipe (sorted-key JSON), the mesh cache's key."""
    data = json.dumps(recipe, sort_keys=True, separators=(",", ":"), default=repr)
    return hashlib.sha256(data.encode()).hexdigest()


def _length(r: dict, key: str, default: float, where: str) -> float:
    return number(get(r, key, default), f"{where}.{key}", *_POSITIVE)


def _segments(r: dict, key: str, default: int, where: str, minimum: int = 3,
              maximum: int = MAX_SEGMENTS) -> int:
    return integer(get(r, key, default), f"{where}.{key}", minimum, maximum)


def build_recipe(recipe, where: str = "recipe", assets=None, uvs: bool = False):
    """The :class:`kinegraph.geometry.Mesh` of a recipe; raises DocumentError (or a
    kinegraph GeometryError from the geometry builders) naming the field. ``assets``:
    the :class:`kinegraph.studio.assets.AssetStore` (or its folder) of ``mesh_asset``
    recipes. ``uvs``: give the mesh natural texture coordinates where the recipe's
    builder makes them (:data:`UV_RECIPES`; an uploaded mesh keeps the ones its file
    has; the other recipes build without)."""
    if not isinstance(recipe, dict):
        raise DocumentError(f"{where} = {recipe!r:.60}: expected an object with a 'type'")
    kind = recipe.get("type")
    if kind not in RECIPE_TYPES or not isinstance(kind, str):
        raise DocumentError(f"{where}.type = {kind!r:.60}: expected one of "
                            + ", ".join(RECIPE_TYPES))
    w = f"{where}"
    r = recipe
    if kind == "mesh_asset":
        return _asset(r, w, assets)
    if kind == "conjugate":
        return _conjugate(r, w)
    if kind == "plasm":
        return _plasm(r, w)
    if kind == "cuboid":
        size = get(r, "size", [1.0, 1.0, 1.0])
        size = vector(size, 3, f"{w}.size", *_POSITIVE)
        return geo.cuboid(size, center=boolean(get(r, "center", False), f"{w}.center"), uvs=uvs)
    if kind == "sphere":
        return geo.sphere(_length(r, "radius", 1.0, w), _segments(r, "segments", 32, w),
                          _segments(r, "rings", 16, w, 2), uvs=uvs)
    if kind == "cylinder":
        return geo.cylinder(_length(r, "radius", 1.0, w), _length(r, "height", 1.0, w),
                            _segments(r, "segments", 32, w),
                            caps=boolean(get(r, "caps", True), f"{w}.caps"), uvs=uvs)
    if kind == "cone":
        radius = _length(r, "radius", 1.0, w)
        top = number(get(r, "top_radius", 0.0), f"{w}.top_radius", 0.0, MAX_COORD)
        return geo.cone(radius, _length(r, "height", 1.0, w), top,
                        _segments(r, "segments", 32, w), uvs=uvs)
    if kind == "torus":
        return geo.torus(_length(r, "major", 1.0, w), _length(r, "minor", 0.25, w),
                         _segments(r, "segments", 32, w), _segments(r, "tube_segments", 16, w), uvs=uvs)
    if kind == "disc":
        inner = number(get(r, "inner_radius", 0.0), f"{w}.inner_radius", 0.0, MAX_COORD)
        return geo.disc(_length(r, "radius", 1.0, w), _segments(r, "segments", 32, w), inner,
                        uvs=uvs)
    if kind == "grid":
        return geo.grid(_length(r, "size_x", 1.0, w), _length(r, "size_y", 1.0, w),
                        _segments(r, "nx", 1, w, 1, MAX_GRID), _segments(r, "ny", 1, w, 1, MAX_GRID), uvs=uvs)
    if kind == "revolve":
        profile = points(r.get("profile"), 2, f"{w}.profile", 2)
        angle = number(get(r, "angle", 360.0), f"{w}.angle", 1e-6, 360.0)
        return geo.revolve(profile, segments=_segments(r, "segments", 24, w),
                           angle=float(np.radians(angle)),
                           caps=boolean(get(r, "caps", False), f"{w}.caps"), uvs=uvs)
    if kind == "polyhedron":
        return _polyhedron(r, w)
    # extrude
    outline = points(r.get("outline"), 2, f"{w}.outline", 3)
    return geo.extrude(outline, height=_length(r, "height", 1.0, w), uvs=uvs)


def _asset(r: dict, w: str, assets):
    if assets is None:
        raise DocumentError(f"{w}.asset {str(r.get('asset'))[:70]!r}: uploaded meshes are "
                            "only found by the studio server (no asset folder here)")
    if not isinstance(assets, AssetStore):
        assets = AssetStore(assets)
    return assets.mesh(r.get("asset"), f"{w}.asset")


def _whole(value):
    """Whole floats as ints, in a table (Yjs numbers are doubles; the problem reader
    wants whole numbers for counts)."""
    if isinstance(value, dict):
        return {k: _whole(v) for k, v in value.items()}
    if isinstance(value, float) and value.is_integer():
        return int(value)
    return value


def _conjugate(r: dict, w: str):
    """The envelope mesh of a conjugate-surface problem: the recipe holds the tables of
    a TOML problem file (cutter, motion, time, grid, solver, name)."""
    # SymPy and the envelope solver load only for documents with such recipes
    from kinegraph.conjugate.envelope.options import EnvelopeOptions  # SymPy: start-up speed
    from kinegraph.conjugate.problem import Problem  # SymPy on first use: start-up speed

    data = {k: _whole(v) if k in ("grid", "solver") else v for k, v in r.items() if k != "type"}
    problem = Problem.from_dict(data, w)
    try:
        EnvelopeOptions(grid=problem.grid, scan=problem.scan)   # the grid budget, before solving
    except KinegraphError as exc:
        raise DocumentError(f"{w} [grid]: {exc.one_line()}") from None
    mesh = problem.solve().mesh
    if mesh.triangle_count == 0:
        raise DocumentError(f"{w}: the cutter generates no surface (every contact is sliding "
                            "or missing)")
    return mesh


def _plasm(r: dict, w: str):
    """The mesh of a PLaSM program (``source``), run in the language's sandbox within
    ``budget`` seconds; its errors name the line and column in the program."""
    from kinegraph.plasm.lang import PlasmError, build_mesh  # lark and the vocabulary: start-up speed

    source = r.get("source")
    if not isinstance(source, str) or not source.strip() or len(source) > MAX_PLASM_SOURCE:
        raise DocumentError(f"{w}.source: expected a PLaSM program of 1–{MAX_PLASM_SOURCE} "
                            "characters, e.g. \"CUBOID:<1, 1, 1>\"")
    default, low, high = PLASM_BUDGET
    budget = number(get(r, "budget", default), f"{w}.budget", low, high)
    try:
        return build_mesh(source, budget_s=budget, file=f"{w}.source")
    except PlasmError as exc:
        raise DocumentError(exc.one_line()) from None


def _polyhedron(r: dict, w: str):
    vertices = points(r.get("vertices"), 3, f"{w}.vertices", 3, MAX_VERTICES)
    faces = r.get("faces")
    if not isinstance(faces, list) or not 1 <= len(faces) <= 2 * MAX_VERTICES:
        raise DocumentError(f"{w}.faces: expected a list of faces, each 3 or 4 vertex indices")
    indices, colours = [], []
    for k, face in enumerate(faces):
        where = f"{w}.faces[{k}]"
        # a face is [i, j, k(, l)] or {"vertices": [...], "color": [r, g, b]}
        verts, rgb = (face.get("vertices"), face.get("color")) if isinstance(face, dict) else (face, None)
        if not isinstance(verts, list) or len(verts) not in (3, 4):
            raise DocumentError(f"{where}: expected 3 or 4 vertex indices")
        indices.append([integer(v, f"{where}[{i}]", 0, len(vertices) - 1)
                        for i, v in enumerate(verts)])
        colours.append(None if rgb is None else colour(rgb, f"{where}.color"))
    if any(c is not None for c in colours):
        default = (0.8, 0.8, 0.8)
        face_colours = [default if c is None else c for c in colours]
    else:
        face_colours = None
    return geo.polyhedron(vertices, indices, colors=face_colours)


__all__ = ["MAX_PROFILE_POINTS", "PRIMITIVES", "RECIPE_TYPES", "UV_RECIPES", "build_recipe",
           "recipe_key"]
