"""The lighting model both backends share (Blinn–Phong with attenuated lights).

For a surface point P with unit normal N seen along the unit vector V (towards the
eye), each light gives an RGB radiance ``Lc`` (colour × intensity) and a unit vector
L towards the light:

* ambient:      D += ambient · Lc
* directional:  L = −direction
* point:        L = (pos − P)/d, Lc /= (c + l·d + q·d²)
* spot:         as point, times a smoothstep from cos(angle) to cos(angle·(1 − blend))
                of the angle between −L and the spot's direction

and D += diffuse · Lc · max(N·L, 0); where N·L > 0 also
S += specular · Lc · max(N·H, 0)^shininess with H = normalize(L + V).
The shaded colour is ``clamp(emissive + base · D + S, 0, 1)``: D tints the base colour,
S is white highlight (times the light's colour). The GLSL in ``gl_backend`` restates
the same formula line by line.

:func:`surface_light` is plain Python written for numba: the CPU kernels compile it,
so flat (per face), Gouraud (per vertex) and Phong (per pixel) share one
implementation. This module itself imports only numpy. A light with a shadow map
(:mod:`kinegraph.render.shadow`) is scaled by the fraction of it that reaches P.
"""

from __future__ import annotations

import math

import numpy as np

from kinegraph.errors import RenderError
from kinegraph.render.shadow import light_visibility
from kinegraph.scene.lights import AmbientLight, DirectionalLight, PointLight, SpotLight

# One light per row: type, radiance rgb, position xyz, direction xyz (the way the
# light travels), attenuation c l q, cos(outer), cos(inner), 1 + its shadow map's
# index (0: none; set by the backends, see kinegraph.render.shadow).
LIGHT_AMBIENT, LIGHT_DIRECTIONAL, LIGHT_POINT, LIGHT_SPOT = 0, 1, 2, 3
LIGHT_COLUMNS = 16


def pack_lights(lights) -> np.ndarray:
    """Lights → an (L, 16) float64 array (rows as described above)."""
    rows = np.zeros((len(lights), LIGHT_COLUMNS), dtype=np.float64)
    for i, light in enumerate(lights):
        if not isinstance(light, (AmbientLight, DirectionalLight, PointLight, SpotLight)):
            raise RenderError(f"light {i} is a {type(light).__name__}; the renderer knows "
                              "AmbientLight, DirectionalLight, PointLight and SpotLight")
        rows[i, 1:4] = np.asarray(light.color, dtype=np.float64) * float(light.intensity)
        if isinstance(light, AmbientLight):
            rows[i, 0] = LIGHT_AMBIENT
        elif isinstance(light, DirectionalLight):
            rows[i, 0] = LIGHT_DIRECTIONAL
            rows[i, 7:10] = light.direction
        else:
            rows[i, 0] = LIGHT_SPOT if isinstance(light, SpotLight) else LIGHT_POINT
            rows[i, 4:7] = light.position
            rows[i, 10:13] = light.attenuation
            if isinstance(light, SpotLight):
                rows[i, 7:10] = light.direction
                rows[i, 13] = math.cos(light.angle)
                rows[i, 14] = math.cos(light.angle * (1.0 - light.blend))
    return rows


def specular_cutoff(shininess: float) -> float:
    """The N·H below which a highlight is under 10⁻⁷ (far below one level of 255):
    the CPU kernels skip the power there."""
    return math.exp(math.log(1e-7) / shininess)


def surface_light(px, py, pz, nx, ny, nz, vx, vy, vz, lights, ambient, diffuse, specular,
                  shininess, cutoff, maps, frusta, receive):
    """Diffuse factor D and specular S (each r, g, b) at one surface point.

    P = (px, py, pz) world position, N unit normal, V unit vector towards the eye,
    ``lights`` an array from :func:`pack_lights`, the material weights as in
    :class:`~kinegraph.scene.Material`, ``cutoff`` from :func:`specular_cutoff`.
    Returns (dr, dg, db, sr, sg, sb).
    """
    dr = dg = db = 0.0
    sr = sg = sb = 0.0
    for i in range(lights.shape[0]):
        kind = int(lights[i, 0])
        cr, cg, cb = lights[i, 1], lights[i, 2], lights[i, 3]
        if kind == 0:
            dr += ambient * cr
            dg += ambient * cg
            db += ambient * cb
            continue
        if kind == 1:
            lx, ly, lz = -lights[i, 7], -lights[i, 8], -lights[i, 9]
            scale = 1.0
        else:
            lx = lights[i, 4] - px
            ly = lights[i, 5] - py
            lz = lights[i, 6] - pz
            d = math.sqrt(lx * lx + ly * ly + lz * lz)
            if d == 0.0:
                continue
            inv = 1.0 / d
            lx *= inv
            ly *= inv
            lz *= inv
            scale = 1.0 / (lights[i, 10] + lights[i, 11] * d + lights[i, 12] * d * d)
            if kind == 3:
                # angle between the spot's axis and the way light reaches P
                cos_t = -(lx * lights[i, 7] + ly * lights[i, 8] + lz * lights[i, 9])
                outer, inner = lights[i, 13], lights[i, 14]
                if cos_t >= inner:
                    spot = 1.0
                elif cos_t <= outer:
                    spot = 0.0
                else:
                    t = (cos_t - outer) / (inner - outer)
                    spot = t * t * (3.0 - 2.0 * t)
                scale *= spot
        ndl = nx * lx + ny * ly + nz * lz
        if ndl <= 0.0 or scale == 0.0:
            continue
        if receive and lights[i, 15] != 0.0:
            scale *= light_visibility(i, px, py, pz, nx, ny, nz, lx, ly, lz, ndl, lights, maps,
                                      frusta)
            if scale == 0.0:
                continue
        k = diffuse * ndl * scale
        dr += k * cr
        dg += k * cg
        db += k * cb
        hx, hy, hz = lx + vx, ly + vy, lz + vz
        hn = math.sqrt(hx * hx + hy * hy + hz * hz)
        if hn > 0.0 and specular > 0.0:
            ndh = (nx * hx + ny * hy + nz * hz) / hn
            if ndh > cutoff:
                # ndh ** shininess; whole exponents (the usual 8, 32, 40, 64 …) by
                # repeated squaring, several times faster than the general pow
                n = int(shininess)
                if n == shininess and n <= 4096:
                    highlight = 1.0
                    base = ndh
                    while n > 0:
                        if n & 1:
                            highlight *= base
                        base *= base
                        n >>= 1
                else:
                    highlight = ndh ** shininess
                s = specular * scale * highlight
                sr += s * cr
                sg += s * cg
                sb += s * cb
    return dr, dg, db, sr, sg, sb


def lambert_value(base, ambient_weight, ambient_light, diffuse_weight, light, cos_angle,
                  emissive=0.0):
    """The formula a Lambert-lit (no specular) surface obeys, for tests and docs:
    ``emissive + base·(ambient_weight·ambient_light + diffuse_weight·light·max(cos, 0))``."""
    return emissive + base * (ambient_weight * ambient_light
                              + diffuse_weight * light * max(cos_angle, 0.0))
