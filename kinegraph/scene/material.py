"""Surface materials: a Phong-style description every renderer and exporter reads."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kinegraph.errors import SceneError
from kinegraph.scene.fields import Record


def _number(value, what: str, error=SceneError) -> float:
    """``value`` as a float, or an error naming ``what`` (text where a number belongs)."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise error(f"{what} = {value!r}: expected a number") from None
    if not np.isfinite(v):
        raise error(f"{what} = {value!r}: expected a finite number")
    return v


def _rgb(value, what: str) -> tuple[float, float, float]:
    if isinstance(value, str):
        if value.lower() in COLORS:
            return COLORS[value.lower()]
        raise SceneError(f"{what} = {value!r} is not a colour name; use RGB numbers (0–1) or one "
                         f"of {', '.join(sorted(COLORS))}")
    try:
        a = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        a = np.zeros(0)
    if a.shape != (3,) or not np.all(np.isfinite(a)) or a.min() < 0:
        raise SceneError(f"{what} = {value!r}: expected three finite numbers ≥ 0 (RGB, 0–1)")
    return tuple(float(x) for x in a)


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

    def __post_init__(self):
        object.__setattr__(self, "color", _rgb(self.color, f"material {self.name!r} color"))
        object.__setattr__(self, "emissive", _rgb(self.emissive, f"material {self.name!r} emissive"))
        for key in ("ambient", "diffuse", "specular", "shininess", "opacity"):
            object.__setattr__(self, key, _number(getattr(self, key), f"material {self.name!r} {key}"))
        for key in ("ambient", "diffuse", "specular"):
            v = getattr(self, key)
            if not (0.0 <= v <= 10.0):
                raise SceneError(f"material {self.name!r} {key} = {v}: expected a weight in [0, 10]")
            object.__setattr__(self, key, v)
        if not (0.0 < float(self.shininess) <= 10000.0):
            raise SceneError(f"material {self.name!r} shininess = {self.shininess}: "
                             "expected an exponent in (0, 10000]")
        object.__setattr__(self, "shininess", float(self.shininess))
        if not (0.0 <= float(self.opacity) <= 1.0):
            raise SceneError(f"material {self.name!r} opacity = {self.opacity}: expected 0–1")
        object.__setattr__(self, "opacity", float(self.opacity))


DEFAULT_MATERIAL = Material(name="default")

# Named colours used by the seeds' examples (the PLaSM arm is red/green/blue/white).
COLORS = {
    "red": (1.0, 0.0, 0.0), "green": (0.0, 1.0, 0.0), "blue": (0.0, 0.0, 1.0),
    "white": (1.0, 1.0, 1.0), "black": (0.0, 0.0, 0.0), "yellow": (1.0, 1.0, 0.0),
    "cyan": (0.0, 1.0, 1.0), "magenta": (1.0, 0.0, 1.0), "gray": (0.5, 0.5, 0.5),
    "orange": (1.0, 0.5, 0.0), "brown": (0.6, 0.4, 0.2), "purple": (0.5, 0.0, 0.5),
}
