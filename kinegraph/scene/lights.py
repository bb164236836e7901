"""Light sources. Positions and directions are in world coordinates (scene units);
intensities are dimensionless multipliers of the RGB colour."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kinegraph import validate
from kinegraph.errors import SceneError
from kinegraph.scene.fields import Record


class _Light(Record):
    def _check_common(self):
        kind = type(self).__name__
        object.__setattr__(self, "color", validate.color(self.color, f"{kind} color", SceneError))
        object.__setattr__(self, "intensity", validate.number(self.intensity, f"{kind} intensity",
                                                              SceneError, low=0,
                                                              kind="intensity multiplier"))

    def _check_cast(self):
        value = self.cast_shadows
        if not isinstance(value, (bool, np.bool_)):
            raise SceneError(f"{type(self).__name__} {self.name!r} cast_shadows = {value!r}: "
                             "expected True or False")
        object.__setattr__(self, "cast_shadows", bool(value))


@dataclass(frozen=True)
class AmbientLight(_Light):
    """Light from everywhere: lights every surface equally (times material.ambient)."""

    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    name: str = "ambient"

    def __post_init__(self):
        self._check_common()


@dataclass(frozen=True)
class DirectionalLight(_Light):
    """A light at infinity (the sun); ``direction`` is the way the light travels.
    ``cast_shadows``: objects hide it from those behind them (a shadow map)."""

    direction: tuple = (-0.3, -0.5, -1.0)
    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    name: str = "sun"
    cast_shadows: bool = False

    def __post_init__(self):
        self._check_common()
        self._check_cast()
        object.__setattr__(self, "direction", validate.vector(
            self.direction, "DirectionalLight direction", SceneError, unit=True))


def _check_attenuation(light):
    what = f"{type(light).__name__} attenuation"
    a = validate.vector(light.attenuation, what, SceneError)  # 3 finite numbers, or raises
    if min(a) < 0 or sum(a) == 0:
        raise SceneError(f"{what} = {light.attenuation!r}: expected "
                         "(constant, linear, quadratic) ≥ 0, not all zero")
    object.__setattr__(light, "attenuation", a)


@dataclass(frozen=True)
class PointLight(_Light):
    """A light bulb at ``position``; intensity falls off as 1/(c + l·d + q·d²).
    Point lights cast no shadows (use a SpotLight with ``cast_shadows``)."""

    position: tuple = (0.0, 0.0, 5.0)
    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    attenuation: tuple = (1.0, 0.0, 0.0)
    name: str = "lamp"

    def __post_init__(self):
        self._check_common()
        object.__setattr__(self, "position", validate.vector(self.position, "PointLight position", SceneError))
        _check_attenuation(self)


@dataclass(frozen=True)
class SpotLight(_Light):
    """A point light restricted to a cone about ``direction``.

    angle : half-angle of the cone (radians, 0 < angle ≤ π/2).
    blend : fraction of the cone over which the edge softens (0 hard, 1 soft).
    cast_shadows : objects hide it from those behind them (a shadow map over the cone,
        up to a half-angle of 80°).
    """

    position: tuple = (0.0, 0.0, 5.0)
    direction: tuple = (0.0, 0.0, -1.0)
    angle: float = np.pi / 6
    blend: float = 0.15
    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    attenuation: tuple = (1.0, 0.0, 0.0)
    name: str = "spot"
    cast_shadows: bool = False

    def __post_init__(self):
        self._check_common()
        self._check_cast()
        object.__setattr__(self, "position", validate.vector(self.position, "SpotLight position", SceneError))
        object.__setattr__(self, "direction", validate.vector(
            self.direction, "SpotLight direction", SceneError, unit=True))
        object.__setattr__(self, "angle", validate.number(self.angle, "SpotLight angle", SceneError,
                                                          low=0, low_open=True, high=np.pi / 2,
                                                          kind="half-angle in radians"))
        object.__setattr__(self, "blend", validate.fraction(self.blend, "SpotLight blend", SceneError,
                                                            kind="edge fraction"))
        _check_attenuation(self)


LIGHT_TYPES = {cls.__name__: cls for cls in (AmbientLight, DirectionalLight, PointLight, SpotLight)}


def default_lights() -> tuple:
    """A soft key light, a fill from the other side and some ambient light."""
    return (AmbientLight(intensity=0.35),
            DirectionalLight(direction=(-0.4, -0.6, -1.0), intensity=0.85, name="key"),
            DirectionalLight(direction=(0.7, 0.4, -0.3), intensity=0.3, name="fill"))
