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
* ``TEXTURE(path)`` — kinegraph's materials carry no images, so a texture keeps its
  *file name* (as the material's name, ``"texture:<file>"``, for exporters) and its
  *mean colour* (as the material colour, so renders show the texture's tone).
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


@operator
def TEXTURE(path) -> Attribute:
    """A texture image for what follows: kept as its file name and mean colour."""
    file = Path(str(path))
    if not file.is_file():
        raise PlasmError(f"TEXTURE: no image file {str(path)!r}; give the path of an existing "
                         "PNG or JPEG image")
    try:
        from PIL import Image  # imported on first use: start-up speed

        with Image.open(file) as image:
            rgb = np.asarray(image.convert("RGB"), dtype=np.float64).reshape(-1, 3).mean(axis=0) / 255
    except Exception as exc:  # noqa: BLE001 - any unreadable file gets one clear message
        raise PlasmError(f"TEXTURE: {str(path)!r} is not a readable image ({type(exc).__name__}); "
                         "give a PNG or JPEG file") from None
    material = Material(color=tuple(np.clip(rgb, 0, 1)), name=f"texture:{file.name}")
    return Attribute("material", "texture", material=material)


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
