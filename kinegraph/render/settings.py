"""The render settings a script declares: :class:`RenderSettings`.

A script says how its film should look — ``kg.Animation(scene, size=(1280, 720),
fade_in=12)`` or ``kg.Animation(scene, render_settings=RenderSettings(...))`` — and the
Animation keeps them as ``animation.render_settings``. ``kinegraph render``,
``preview`` and ``still`` and :func:`~kinegraph.render.film.render_film` use them, in
this order: a value given on the command line or as an argument, then the script's
setting, then the built-in default (:data:`DEFAULTS`; ``still`` renders with aa 4).

Every field is None when not set. The values are checked when the settings are made,
so a mistake in a script is one line naming the setting, before anything renders.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from kinegraph import validate
from kinegraph.errors import RenderError
from kinegraph.render.api import BACKENDS, EDGE_MODES, SHADING_MODES
from kinegraph.render.image import AA_FACTORS

#: The built-in values of the settings neither the caller nor the script gives.
DEFAULTS = {"size": (640, 480), "shading": "phong", "aa": 1, "backend": "auto",
            "edges": "feature", "line_color": None, "fade_in": 0, "fade_out": 0,
            "fade_color": (0.0, 0.0, 0.0), "matte": None, "cull": False,
            "shadows": False}


@dataclass(frozen=True)
class RenderSettings:
    """How a film or a still is rendered; each field None when not set.

    size : (width, height) in pixels.
    shading : one of :data:`kinegraph.render.SHADING_MODES`.
    aa : supersampling, 1, 4 or 16 samples per pixel.
    backend : "auto", "cpu" or "gl".
    edges : which edges the line modes draw, one of :data:`EDGE_MODES`.
    line_color : RGB (0–1) or colour name of wireframe / hidden-line edges.
    fade_in, fade_out : in **frames** (as ``--fade-in``/``--fade-out``): lengths of the
        fades from / to ``fade_color`` at the start / end of a rendered film.
    fade_color : RGB (0–1) or colour name of the fades (default black).
    matte : a picture or video file (path) the film is composited over: frames are
        rendered with a transparent background and laid over it (a video shorter than
        the film loops). Relative paths are taken from the current folder.
    cull : True skips triangles whose back faces the camera (for models that give both
        windings of a face and want each seen from its own side only).
    shadows : True makes every light that can cast (directional and spot) cast
        shadows, as if its ``cast_shadows`` were True (``--shadows``).

    ``what`` (not a field) names the owner in messages, e.g. "animation 'arm'".
    """

    size: tuple | None = None
    shading: str | None = None
    aa: int | None = None
    backend: str | None = None
    edges: str | None = None
    line_color: tuple | None = None
    fade_in: int | None = None
    fade_out: int | None = None
    fade_color: tuple | None = None
    matte: str | None = None
    cull: bool | None = None
    shadows: bool | None = None
    what: str = dataclasses.field(default="render settings", compare=False, repr=False)

    def __post_init__(self):
        for name, value in checked(self.what, **self.given()).items():
            object.__setattr__(self, name, value)

    def given(self) -> dict:
        """The settings that are set (not None), by name."""
        return {f: getattr(self, f) for f in FIELDS if getattr(self, f) is not None}

    def replace(self, **changes) -> RenderSettings:
        """A copy with ``changes`` (checked like the constructor's arguments)."""
        _check_names(changes, self.what)
        return dataclasses.replace(self, **changes)

    def resolved(self, defaults: dict | None = None, **given) -> dict:
        """Every setting's value: the one in ``given`` when not None, else this
        object's, else ``defaults``' (a command's own defaults), else :data:`DEFAULTS`."""
        _check_names(given, "render option")
        out = dict(DEFAULTS, **(defaults or {}))
        out.update(self.given())
        out.update({k: v for k, v in given.items() if v is not None})
        return out


FIELDS = tuple(f.name for f in dataclasses.fields(RenderSettings) if f.name != "what")


def _check_names(options: dict, what: str) -> None:
    unknown = [k for k in options if k not in FIELDS]
    if unknown:
        raise RenderError(f"{what}: {unknown[0]!r} is not a render setting; valid: "
                          f"{', '.join(FIELDS)}")


def checked(what: str, **values) -> dict:
    """``values`` (render settings by name; None = not set) checked and in canonical
    form; a mistake is a RenderError naming ``what`` and the setting."""
    _check_names(values, what)
    out = {}
    for name, value in values.items():
        label = f"{what}: {name}"
        if value is None:
            out[name] = None
        elif name == "size":
            out[name] = validate.size(value, label, RenderError)
        elif name in ("shading", "backend", "edges"):
            valid = {"shading": SHADING_MODES, "backend": BACKENDS, "edges": EDGE_MODES}[name]
            if not isinstance(value, str) or value not in valid:
                raise RenderError(f"{label} = {value!r}: expected one of {', '.join(valid)}")
            out[name] = value
        elif name == "aa":
            if isinstance(value, bool) or value not in AA_FACTORS:
                raise RenderError(f"{label} = {value!r}: valid anti-aliasing levels are 1, 4 "
                                  "and 16 samples per pixel")
            out[name] = int(value)
        elif name in ("line_color", "fade_color"):
            out[name] = validate.color(value, label, RenderError)
        elif name in ("fade_in", "fade_out"):
            out[name] = validate.count(value, f"{label} (in frames)", RenderError,
                                       kind="whole number of frames")
        elif name in ("cull", "shadows"):
            if not isinstance(value, (bool, np.bool_)):
                raise RenderError(f"{label} = {value!r}: expected True or False")
            out[name] = bool(value)
        elif name == "matte":
            if not isinstance(value, (str, Path)) or not str(value):
                raise RenderError(f"{label} = {value!r}: expected the path of a picture or "
                                  "video file")
            out[name] = str(value)
    return out


def make(settings=None, options: dict | None = None, what: str = "render settings") -> RenderSettings:
    """The RenderSettings of ``settings`` (a RenderSettings, a dict of settings or None)
    with ``options`` (settings by name) laid over it — what ``Animation(...,
    render_settings=…, size=…, …)`` keeps."""
    if settings is None:
        base = {}
    elif isinstance(settings, RenderSettings):
        base = settings.given()
    elif isinstance(settings, dict):
        base = dict(settings)
    else:
        raise RenderError(f"{what}: render_settings is a {type(settings).__name__}; expected "
                          "a kinegraph.render.RenderSettings or a dict of settings")
    base.update({k: v for k, v in (options or {}).items()})
    _check_names(base, what)
    return RenderSettings(**base, what=what)


def settings_of(animation) -> RenderSettings:
    """The render settings ``animation`` declares (empty ones when it has none)."""
    value = getattr(animation, "render_settings", None)
    if value is None:
        return RenderSettings()
    if not isinstance(value, RenderSettings):
        return make(value, what=f"animation {getattr(animation, 'name', '?')!r}")
    return value
