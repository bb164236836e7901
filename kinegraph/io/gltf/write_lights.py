"""glTF export of lights: the parts of :class:`LightsMixin`, which the document writer
(:mod:`~kinegraph.io.gltf.write`) inherits. ``KHR_lights_punctual`` lights with
photometric intensities (lux for directional lights, candela for point and spot
lights) fitted to kinegraph's shading, positions in metres, cone angles in radians."""

from __future__ import annotations

import hashlib

import numpy as np

from kinegraph.io.gltf.common import xyzw
from kinegraph.io.gltf.look import fit_light_levels, light_color, light_level, seen_surfaces
from kinegraph.io.sampling import continuous_quaternions, decompose_many
from kinegraph.scene.lights import AmbientLight, DirectionalLight, SpotLight
from kinegraph.scene.transform import look_at_matrix


class LightsMixin:
    """The lights of the document writer, and their motion: uses its ``s`` (the
    samples), ``animate``, ``doc``, ``ambient_light``, ``node`` and ``sampled_channel``."""

    def light_motion(self, gnode: int, slot: int):
        """Translation and rotation tracks for the light node ``gnode`` when the light
        at ``slot`` of the animation's lights moves over the samples."""
        s = self.s
        if not self.animate or len(s.lights) < 2:
            return
        track = [lights[slot] for lights in s.lights]
        if all(light is track[0] for light in track):
            return
        t, q, _ = decompose_many(_light_placements(track))
        q = continuous_quaternions(q)
        owner = f"light {slot}"   # in no segment: the film clip only
        if np.ptp(t, axis=0).max() > 1e-9:
            self.sampled_channel(gnode, "translation", t, owner=owner)
        if getattr(track[0], "direction", None) is not None and np.ptp(q, axis=0).max() > 1e-9:
            self.sampled_channel(gnode, "rotation", q, owner=owner)

    def lights(self):
        """KHR_lights_punctual lights, and the ambient light for the scene extras,
        their levels fitted to kinegraph's shading at the first sample (see
        :mod:`~kinegraph.io.gltf.look`). A light whose position or direction moves
        (bound to follow a node, say) sits on a node with sampled translation and
        rotation tracks, like other nodes. Each light node keeps kinegraph's own
        light (at the first sample) in its extras for the importer."""
        s = self.s
        if not s.lights:
            return
        # point and spot lights are fitted as seen from the middle of the picture:
        # glTF's fall off as 1/d², kinegraph's as 1/(c + l·d + q·d²)
        cam = s.cameras[0] if s.cameras else None
        middle = np.asarray(getattr(cam, "target", (0.0, 0.0, 0.0)), dtype=np.float64)
        punctual = [light for light in s.lights[0] if not isinstance(light, AmbientLight)]
        ambient = sum(light_level(light) for light in s.lights[0] if isinstance(light, AmbientLight))
        towards, levels, reach = [], [], []
        for light in punctual:
            if isinstance(light, DirectionalLight):
                towards.append(-np.asarray(light.direction, dtype=np.float64))
                levels.append(light_level(light))
                reach.append(None)
            else:
                gap = np.asarray(light.position, dtype=np.float64) - middle
                d = max(float(np.linalg.norm(gap)), 1e-9)
                c, lin, q = light.attenuation
                towards.append(gap / d if d > 1e-9 else np.array([0.0, 0.0, 1.0]))
                levels.append(light_level(light) / (c + lin * d + q * d * d))
                reach.append(d)
        surfaces = seen_surfaces(s.animation.evaluate(float(s.times[0])))
        g_ambient, g = _fitted_levels(ambient, np.reshape(towards, (-1, 3)), levels, surfaces)
        if ambient > 0:
            glow = sum(np.asarray(light.color, dtype=np.float64) * light.intensity
                       for light in s.lights[0] if isinstance(light, AmbientLight))
            color = light_color(AmbientLight(color=tuple(glow / max(float(glow.max()), 1e-12))))
            lum = 0.2126 * color[0] + 0.7152 * color[1] + 0.0722 * color[2]
            self.ambient_light = {"color": color, "intensity": float(np.pi * g_ambient / max(lum, 1e-9))}
        specs = []
        slots = [i for i, light in enumerate(s.lights[0]) if not isinstance(light, AmbientLight)]
        for slot, light, level, d in zip(slots, punctual, g, reach):
            color = light_color(light)
            lum = 0.2126 * color[0] + 0.7152 * color[1] + 0.0722 * color[2]
            lux = np.pi * level / max(lum, 1e-9)       # the Lambert term divides by π
            spec = {"name": light.name, "color": color,
                    "intensity": float(lux if d is None else lux * d * d)}  # lux, or candela
            entry = {"name": light.name,
                     "extras": {"kinegraph": {"role": "light",
                                              "light": {k: (list(v) if isinstance(v, tuple) else v)
                                                        for k, v in light.to_dict().items()}}}}
            if isinstance(light, DirectionalLight):
                spec["type"] = "directional"
                eye = np.zeros(3)
            else:
                eye = np.asarray(light.position, dtype=np.float64)
                entry["translation"] = [float(x) for x in eye]
                spec["type"] = "point"
            direction = getattr(light, "direction", None)
            if direction is not None:
                up = (0.0, 0.0, 1.0) if abs(direction[2]) < 0.99 else (0.0, 1.0, 0.0)
                m = look_at_matrix(eye, eye + np.asarray(direction), up)
                _, q, _ = decompose_many(m[None])
                entry["rotation"] = xyzw(q[0])
            if isinstance(light, SpotLight):
                spec["type"] = "spot"
                outer = float(light.angle)
                inner = min(outer * (1.0 - float(light.blend)), outer * 0.999)
                spec["spot"] = {"innerConeAngle": inner, "outerConeAngle": outer}
            specs.append(spec)
            entry["extensions"] = {"KHR_lights_punctual": {"light": len(specs) - 1}}
            node = self.node(entry, None)
            self.light_motion(node, slot)
        if specs:
            self.doc.setdefault("extensions", {})["KHR_lights_punctual"] = {"lights": specs}
            self.doc["extensionsUsed"] = ["KHR_lights_punctual"]


_FITS: dict = {}   # fingerprint of a light fit's inputs → its levels (a studio re-exports often)


def _light_placements(lights: list) -> np.ndarray:
    """(S, 4, 4) placements of one light over the samples: at its position (the
    origin for a directional light), its −Z axis along its direction."""
    out = np.tile(np.eye(4), (len(lights), 1, 1))
    placed: dict = {}
    for k, light in enumerate(lights):
        position = getattr(light, "position", None) if not isinstance(light, DirectionalLight) else None
        eye = np.zeros(3) if position is None else np.asarray(position, dtype=np.float64)
        direction = getattr(light, "direction", None)
        key = (tuple(eye), None if direction is None else tuple(direction))
        if key not in placed:
            if direction is None:
                m = np.eye(4)
                m[:3, 3] = eye
            else:
                up = (0.0, 0.0, 1.0) if abs(direction[2]) < 0.99 else (0.0, 1.0, 0.0)
                m = look_at_matrix(eye, eye + np.asarray(direction, dtype=np.float64), up)
            placed[key] = m
        out[k] = placed[key]
    return out


def _fitted_levels(ambient, towards, levels, surfaces):
    """:func:`fit_light_levels`, remembered for the last few distinct inputs: an edit
    that moves nothing at the first sample (most key edits) reuses the fit."""
    h = hashlib.sha1(repr(float(ambient)).encode())
    for a in (towards, levels, *(surfaces if surfaces is not None else ())):
        a = np.ascontiguousarray(a, dtype=np.float64)
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    key = h.hexdigest()
    if key not in _FITS:
        if len(_FITS) >= 16:
            _FITS.pop(next(iter(_FITS)))
        _FITS[key] = fit_light_levels(ambient, towards, levels, surfaces)
    g_ambient, g = _FITS[key]
    return g_ambient, list(g)
