"""Surface materials: a Phong-style description every renderer and exporter reads."""

from __future__ import annotations

from dataclasses import dataclass

from kinegraph import validate
from kinegraph.errors import SceneError
from kinegraph.scene.fields import Record
from kinegraph.scene.texture import Texture
from kinegraph.validate import COLORS  # re-exported: kinegraph.scene.COLORS


@dataclass(frozen=True)
class Material(Record):
    """How a surface reflects light (Blinn–Phong terms, all dimensionless).

    color : base RGB in [0, 1] (or a name from ``COLORS``); used when the mesh has no
        per-face or per-vertex colours.
    ambient, diffuse, specular : weights of the three Phong terms (0–1).
    shininess : Blinn–Phong exponent (1–1000; larger is a tighter highlight).
    opacity : 1 opaque, 0 invisible; translucent objects are sorted and blended.
    emissive : RGB light the surface gives off by itself.
    flat : shading hint — True asks for one colour per polygon (Puppet Theater's look).
    texture : optional :class:`~kinegraph.scene.texture.Texture`; the base colour is
        then the texture's colour at the mesh's (u, v) × ``color`` (and its alpha ×
        ``opacity``), so ``color`` white shows the image as it is. The mesh must carry
        texture coordinates (``Mesh.uvs``).
    """

    color: tuple = (0.8, 0.8, 0.8)
    ambient: float = 0.25
    diffuse: float = 0.75
    specular: float = 0.25
    shininess: float = 32.0
    opacity: float = 1.0
    emissive: tuple = (0.0, 0.0, 0.0)
    flat: bool = False
    name: str = "material"
    texture: Texture | None = None

    def __post_init__(self):
        what = f"material {self.name!r}"
        object.__setattr__(self, "color", validate.color(self.color, f"{what} color", SceneError))
        object.__setattr__(self, "emissive", validate.color(self.emissive, f"{what} emissive", SceneError))
        for key in ("ambient", "diffuse", "specular"):
            object.__setattr__(self, key, validate.number(getattr(self, key), f"{what} {key}", SceneError,
                                                          low=0, high=10, kind="weight"))
        object.__setattr__(self, "shininess", validate.number(self.shininess, f"{what} shininess", SceneError,
                                                              low=0, low_open=True, high=10000,
                                                              kind="exponent"))
        object.__setattr__(self, "opacity", validate.fraction(self.opacity, f"{what} opacity", SceneError))
        if self.texture is not None and not isinstance(self.texture, Texture):
            raise SceneError(f"{what} texture = {type(self.texture).__name__}; expected a "
                             "kinegraph Texture (kinegraph.Texture('image.png')) or None")

    def check_uvs(self, mesh) -> None:
        """A SceneError when this material has a texture and ``mesh`` has no texture
        coordinates (renderers and exporters call it before drawing ``mesh``)."""
        if self.texture is not None and getattr(mesh, "uvs", None) is None:
            raise SceneError(f"mesh {mesh.name!r} with textured material {self.name!r} "
                             "has no texture coordinates; build it with a builder that "
                             "makes UVs or give uvs=")


DEFAULT_MATERIAL = Material(name="default")

__all__ = ["COLORS", "DEFAULT_MATERIAL", "Material"]
