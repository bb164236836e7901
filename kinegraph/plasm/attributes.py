"""PLaSM++'s non-geometric nodes for XSTRUCT: COLOR, MATERIAL, LIGHT, TEXTURE.

Like a transform, an attribute in an XSTRUCT sequence applies to everything after
it (a later attribute of the same sort overrides it). What each one keeps:

* ``COLOR(c)`` — a colour name (``"red"``, see :data:`kinegraph.scene.COLORS`) or
  RGB in [0, 1]: a :class:`~kinegraph.scene.Material` of that colour.
* ``MATERIAL(m)`` — a Material, a dict of Material fields (``color``, ``ambient``,
  ``diffuse``, ``specular``, ``shininess``, ``opacity``, ``emissive``), or PLaSM's
  list ``[r, g, b]`` / ``[r, g, b, opacity]``.
* ``LIGHT(kind, **fields)`` — a kinegraph light (``"ambient"``, ``"directional"``,
  ``"point"``, ``"spot"``, or a light object). Its position and direction are in the
  coordinates of the place it has in the structure; ``ANIMATION`` collects the
  lights of the scene (:func:`lights_of`) and uses them instead of the default ones.
* ``TEXTURE(url)`` or ``TEXTURE([url, repeatS, repeatT, cx, cy, rot, sx, sy, tx, ty])``
  — pyplasm's texture: a white :class:`~kinegraph.scene.Material` whose ``texture``
  is the PNG/JPEG image at ``url`` (named ``"texture:<file>"``), mapped by
  :func:`texture_uvs`. ``repeatS``/``repeatT`` (default True): the image tiles
  (``wrap="repeat"``) or its border extends (``"clamp"``); kinegraph wraps both axes
  alike, so the two must agree. The other values (defaults 0, 0, 0, 1, 1, 0, 0) move
  the coordinates: translated by (tx, ty), then rotated by −rot radians and scaled by
  (sx, sy) about the centre (cx, cy).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from kinegraph import validate
from kinegraph.errors import KinegraphError, PlasmError
from kinegraph.plasm.fl import operator
from kinegraph.scene import lights
from kinegraph.scene.material import Material
from kinegraph.scene.model import Model
from kinegraph.scene.node import Node


@dataclass(frozen=True)
class Attribute:
    """A non-geometric XSTRUCT item: ``kind`` is "material" or "light"."""

    kind: str
    label: str
    material: object = None
    light: object = None
    uv_map: tuple | None = None     # TEXTURE's (cx, cy, rot, sx, sy, tx, ty)

    def __call__(self, value):
        """pyplasm's ``COLOR(c)(pol)``: the value in a structure carrying this attribute
        (``XSTRUCT([attribute, value])``)."""
        return WRAP(self, value)


WRAP = None
"""``WRAP(attribute, value)`` builds the structure; set by
:mod:`kinegraph.plasm.structure`, which defines XSTRUCT and imports this module."""


@operator
def COLOR(color) -> Attribute:
    """A colour for what follows in an XSTRUCT: a name or RGB in [0, 1]."""
    opacity = 1.0
    if isinstance(color, str):
        rgb, label = validate.color(color, "COLOR", PlasmError), color.strip().lower()
    else:
        if isinstance(color, (list, tuple)) and len(color) == 4:  # pyplasm's RGBA colours
            opacity = validate.fraction(color[3], "COLOR: alpha", PlasmError)
            color = list(color)[:3]
        rgb, label = validate.color(color, "COLOR", PlasmError), "rgb"
    return Attribute("material", f"color_{label}", material=Material(color=rgb, opacity=opacity, name=label))


@operator
def MATERIAL(spec) -> Attribute:
    """A material for what follows in an XSTRUCT (see the module docstring)."""
    if isinstance(spec, Material):
        material = spec
    elif isinstance(spec, dict):
        try:
            material = Material(**spec)
        except TypeError as exc:
            raise PlasmError(f"MATERIAL: {exc}; valid fields are color, ambient, diffuse, specular, "
                             "shininess, opacity, emissive, flat, name") from None
        except KinegraphError as exc:
            raise PlasmError(f"MATERIAL: {exc}") from None
    elif isinstance(spec, (list, tuple)) and len(spec) == 17:
        # pyplasm's VRML material: ambient, diffuse, specular, emission (RGBA each), shininess
        try:
            v = [float(x) for x in spec]
            diffuse = v[4:7]
            peak = max(max(diffuse), 1e-12)
            material = Material(color=tuple(min(1.0, x) for x in diffuse),
                                ambient=min(1.0, max(v[0:3]) / peak), diffuse=min(1.0, peak),
                                specular=min(1.0, max(v[8:11])), emissive=tuple(v[12:15]),
                                opacity=v[7], shininess=min(1000.0, max(1.0, v[16] * 128)))
        except (TypeError, ValueError, KinegraphError) as exc:
            raise PlasmError(f"MATERIAL: {spec!r:.80} must be 17 numbers (ambient, diffuse, "
                             f"specular, emission as RGBA in 0–1, then shininess in 0–1) ({exc})") from None
    elif isinstance(spec, (list, tuple)) and len(spec) in (3, 4):
        try:
            values = [float(x) for x in spec]
            material = Material(color=values[:3], opacity=values[3] if len(values) == 4 else 1.0)
        except (TypeError, ValueError, KinegraphError) as exc:
            raise PlasmError(f"MATERIAL: {spec!r} must be [r, g, b] or [r, g, b, opacity] in 0–1 "
                             f"({exc})") from None
    else:
        raise PlasmError(f"MATERIAL: {spec!r:.60} is not a Material, a dict of Material fields or "
                         "[r, g, b(, opacity)]")
    return Attribute("material", f"material_{material.name}", material=material)


@operator
def LIGHT(kind="point", **fields) -> Attribute:
    """A light source placed where it stands in the XSTRUCT (see the module docstring)."""
    types = {"ambient": lights.AmbientLight, "directional": lights.DirectionalLight,
             "point": lights.PointLight, "spot": lights.SpotLight}
    if isinstance(kind, tuple(types.values())):
        light = kind
    elif isinstance(kind, str) and kind.lower() in types:
        try:
            light = types[kind.lower()](**fields)
        except TypeError as exc:
            raise PlasmError(f"LIGHT({kind!r}): {exc}") from None
        except KinegraphError as exc:
            raise PlasmError(f"LIGHT({kind!r}): {exc}") from None
    else:
        raise PlasmError(f"LIGHT: unknown light {kind!r}; give one of {', '.join(types)} "
                         "(with its fields, e.g. LIGHT('point', position=(0, 0, 5))) or a light object")
    return Attribute("light", f"light_{light.name}", light=light)


_TEXTURE_DEFAULTS = (True, True, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0)
_TEXTURE_FIELDS = "[url, repeatS, repeatT, cx, cy, rot, sx, sy, tx, ty]"


@operator
def TEXTURE(params) -> Attribute:
    """pyplasm's texture for what follows: an image file mapped by the bounding-box
    projection of :func:`texture_uvs` (see the module docstring for ``params``)."""
    if isinstance(params, (str, Path)):
        url, rest = params, []
    elif isinstance(params, (list, tuple)) and params and isinstance(params[0], (str, Path)):
        url, rest = params[0], list(params[1:])
    else:
        raise PlasmError(f"TEXTURE: {params!r:.60} is neither an image path nor a list "
                         f"{_TEXTURE_FIELDS}")
    if len(rest) > len(_TEXTURE_DEFAULTS):
        raise PlasmError(f"TEXTURE: {len(rest) + 1} values; at most 10: {_TEXTURE_FIELDS}")
    values = rest + list(_TEXTURE_DEFAULTS[len(rest):])
    repeat_s, repeat_t = values[0], values[1]
    if bool(repeat_s) != bool(repeat_t):
        raise PlasmError(f"TEXTURE: repeatS {repeat_s!r} and repeatT {repeat_t!r} differ; kinegraph "
                         "wraps both axes alike: give both True (repeat) or both False (clamp)")
    try:
        numbers = tuple(validate.number(v, f"TEXTURE: {name}", PlasmError)
                        for v, name in zip(values[2:], ("cx", "cy", "rot", "sx", "sy", "tx", "ty")))
    except KinegraphError as exc:
        raise PlasmError(exc.one_line()) from None
    file = Path(str(url))
    if not file.is_file():
        raise PlasmError(f"TEXTURE: no image file {str(url)!r}; give the path of an existing "
                         "PNG or JPEG image")
    from kinegraph.scene.texture import Texture  # Pillow behind it: start-up speed

    try:
        texture = Texture(file, wrap="repeat" if repeat_s else "clamp")
    except KinegraphError as exc:
        raise PlasmError(f"TEXTURE: {exc.one_line()}") from None
    material = Material(color=(1.0, 1.0, 1.0), texture=texture, name=f"texture:{file.name}")
    return Attribute("material", "texture", material=material, uv_map=numbers)


def texture_uvs(vertices, box_min, box_size, uv_map=(0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0)) -> np.ndarray:
    """pyplasm's texture coordinates of ``vertices`` (N, 3) in a bounding box
    (``box_min``, ``box_size``): u runs 0 → 1 along the box's longest side, v along
    its second longest (the first axis wins ties), both as fractions of the side;
    then ``uv_map`` = (cx, cy, rot, sx, sy, tx, ty) moves them by (tx, ty) and
    rotates them by −rot radians and scales them by (sx, sy) about (cx, cy)."""
    size = np.asarray(box_size, dtype=np.float64)
    order = sorted(range(3), key=lambda axis: (-size[axis], axis))
    ref0, ref1 = order[0], order[1]
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    scale = np.where(size > 0, size, 1.0)
    unit = (v - np.asarray(box_min, dtype=np.float64)) / scale
    return move_uvs(unit[:, [ref0, ref1]], uv_map)


def move_uvs(uvs, uv_map) -> np.ndarray:
    """TEXTURE's (cx, cy, rot, sx, sy, tx, ty) applied to (N, 2) coordinates."""
    cx, cy, rot, sx, sy, tx, ty = uv_map
    uv = np.asarray(uvs, dtype=np.float64).reshape(-1, 2) + (tx - cx, ty - cy)
    c, s = np.cos(rot), np.sin(rot)
    turned = np.column_stack([c * uv[:, 0] + s * uv[:, 1], -s * uv[:, 0] + c * uv[:, 1]])
    return turned * (sx, sy) + (cx, cy)


def map_texture(root, uv_map) -> None:
    """Give the meshes under ``root`` (the node a TEXTURE applies to) texture
    coordinates: those without any get :func:`texture_uvs` in the bounding box of
    everything under ``root`` (in its coordinates); those with their own (a builder's)
    keep them, moved by ``uv_map``. Each node's mesh is replaced once (a node under
    several parents takes its first placement), and never again by an enclosing
    TEXTURE (the nearer texture is the one drawn there); a Model's meshes are built
    later and keep theirs."""
    placed = [(node, world) for _, node, world in root.walk()
              if getattr(node, "mesh", None) is not None and not callable(node.mesh)
              and node.mesh.vertex_count]
    if not placed:
        return
    points = np.concatenate([node.mesh.vertices @ w[:3, :3].T + w[:3, 3] for node, w in placed])
    low, high = points.min(axis=0), points.max(axis=0)
    for node, world in placed:
        if getattr(node, "plasm_texture_mapped", False):
            continue
        node.plasm_texture_mapped = True
        mesh = node.mesh
        if mesh.has_uvs:
            node.mesh = mesh.replace(uvs=move_uvs(mesh.uvs, uv_map))
        else:
            local = mesh.vertices @ world[:3, :3].T + world[:3, 3]
            node.mesh = mesh.replace(uvs=texture_uvs(local, low, high - low, uv_map))


def lights_of(root) -> tuple:
    """The lights an XSTRUCT placed in a scene, moved to world coordinates."""
    if isinstance(root, Model):
        root = Node("root", children=[root])
    found = []
    for _, node, world in root.walk():
        for light in node.plasm_lights:
            changes = {}
            if hasattr(light, "position"):
                changes["position"] = tuple(world[:3, :3] @ np.asarray(light.position) + world[:3, 3])
            if hasattr(light, "direction"):
                changes["direction"] = tuple(world[:3, :3] @ np.asarray(light.direction))
            found.append(light.with_(**changes) if changes else light)
    return tuple(found)
