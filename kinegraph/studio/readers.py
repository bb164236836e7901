"""Items of a studio document read into kinegraph objects: sections, the background,
materials, cameras, lights, storyboard event ids and track keys. Each reader checks its
item with :mod:`kinegraph.studio.schema` and raises a DocumentError naming the field."""

from __future__ import annotations

import json

import numpy as np

import kinegraph as kg
from kinegraph.studio import schema as S


def empty_animation():

    return kg.Animation(kg.Node("scene"))


def section(doc: dict, key: str, errors) -> dict:
    """The object ``doc[key]`` (id → item), at most MAX_ITEMS of it; a wrong type or too
    many items is reported in ``errors`` (the builder's error map)."""
    value = doc.get(key)
    if value is None:
        return {}
    if not isinstance(value, dict):
        errors.add(key, f"{key} = {value!r:.40}: expected an object id → item")
        return {}
    if len(value) > S.MAX_ITEMS:
        errors.add(key, f"{key}: {len(value)} items; at most {S.MAX_ITEMS} are built")
        return dict(list(value.items())[:S.MAX_ITEMS])
    return value


def background(value):
    if isinstance(value, list) and len(value) == 2 and all(isinstance(v, list) for v in value):
        return (S.colour(value[0], "meta.background[0]"), S.colour(value[1], "meta.background[1]"))
    return S.colour(value, "meta.background")


_MATERIALS: dict = {}


def material(value, where: str):

    value = S.mapping(value, where)
    args = {}
    for key in S.MATERIAL_COLOURS:
        if value.get(key) is not None:
            args[key] = S.colour(value[key], f"{where}.{key}")
    for key, (lo, hi) in S.MATERIAL_NUMBERS.items():
        if value.get(key) is not None:
            args[key] = S.number(value[key], f"{where}.{key}", lo, hi)
    if value.get("flat") is not None:
        args["flat"] = S.boolean(value["flat"], f"{where}.flat")
    key = json.dumps(args, sort_keys=True)
    if key not in _MATERIALS:  # Materials are immutable: equal ones are shared
        if len(_MATERIALS) > 4096:
            _MATERIALS.clear()
        _MATERIALS[key] = kg.Material(**args)
    return _MATERIALS[key]


def camera(nid: str, f: dict):

    c = f["camera"]
    where = f"node {nid!r} camera"
    return kg.PerspectiveCamera(
        fov=float(np.radians(S.number(S.get(c, "fov", 40.0), f"{where}.fov", 1.0, 179.0))),
        position=f["translation"],
        target=S.vector(S.get(c, "target", [0.0, 0.0, 0.0]), 3, f"{where}.target"),
        up=S.vector(S.get(c, "up", [0.0, 0.0, 1.0]), 3, f"{where}.up"),
        near=S.number(S.get(c, "near", 0.05), f"{where}.near", 1e-6, 1e6),
        far=S.number(S.get(c, "far", 1000.0), f"{where}.far", 1e-5, 1e9), name=nid)


def light(nid: str, f: dict):

    li = f["light"]
    where = f"node {nid!r} light"
    kind = S.choice(S.get(li, "type", "directional"), S.LIGHT_TYPES, f"{where}.type")
    common = {"color": S.colour(S.get(li, "color", [1.0, 1.0, 1.0]), f"{where}.color"),
              "intensity": S.number(S.get(li, "intensity", 1.0), f"{where}.intensity", 0.0, 1e6),
              "name": nid}
    if kind == "ambient":
        return kg.AmbientLight(**common)
    direction = S.vector(S.get(li, "direction", [0.0, 0.0, -1.0]), 3, f"{where}.direction")
    if kind == "directional":
        return kg.DirectionalLight(direction=direction, **common)
    if kind == "point":
        return kg.PointLight(position=f["translation"], **common)
    angle = S.number(S.get(li, "angle", 30.0), f"{where}.angle", 0.1, 90.0)
    return kg.SpotLight(position=f["translation"], direction=direction,
                        angle=float(np.radians(angle)), **common)


def event_id(value, where: str):
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise S.DocumentError(f"{where} = {value!r:.40}: expected an event id (a whole number "
                              "or a string)")
    if isinstance(value, float):
        return S.integer(value, where, -10**9, 10**9)
    if isinstance(value, str):
        return S.text(value, where, 64)
    return value


def track_key(key, n: int, prop: str, where: str, hi: float) -> dict:
    w = f"{where} keys[{n}]"
    key = S.mapping(key, w)
    time = S.number(key.get("time"), f"{w}.time", 0.0, hi)
    raw = key.get("value")
    if prop in ("translation", "scale"):
        value = S.vector(raw, 3, f"{w}.value")
    elif prop == "rotation":
        value = S.quaternion(raw, f"{w}.value")
    elif prop == "visible":
        value = 1.0 if S.boolean(raw, f"{w}.value") else 0.0
    elif prop in ("material.color", "material.emissive"):
        value = S.colour(raw, f"{w}.value")
    else:
        lo, hi_v = S.MATERIAL_NUMBERS[prop.split(".", 1)[1]]
        value = S.number(raw, f"{w}.value", lo, hi_v)
    interp = "step" if prop == "visible" else S.choice(
        S.get(key, "interpolation", "linear"), S.INTERPOLATIONS, f"{w}.interpolation")
    dim = 1 if np.ndim(value) == 0 else len(value)
    out = {"time": time, "value": value, "interpolation": interp}
    for side in ("in", "out"):
        h = key.get(f"{side}_handle")
        if h is not None:
            hw = f"{w}.{side}_handle"
            if not isinstance(h, list) or len(h) != 2:
                raise S.DocumentError(f"{hw}: expected [dt, dvalue] (dvalue a number or "
                                      f"{dim} numbers)")
            dt = S.number(h[0], f"{hw}[0]")
            if (side == "out" and dt < 0) or (side == "in" and dt > 0):
                raise S.DocumentError(f"{hw}[0] = {dt:g}: an {side}-handle's dt must be "
                                      + ("≥ 0" if side == "out" else "≤ 0"))
            dv = S.number(h[1], f"{hw}[1]") if not isinstance(h[1], list) else S.vector(h[1], dim, f"{hw}[1]")
            h = (dt, dv)
        out[side] = h
    for name in ("tension", "continuity", "bias"):
        out[name] = S.number(S.get(key, name, 0.0), f"{w}.{name}", -1.0, 1.0)
    return out


def scaled_handle(handle, t_scale: float):
    return None if handle is None else (handle[0] * t_scale, handle[1])
