"""kinegraph's look (display-space Blinn–Phong) in glTF's terms (linear-space,
physically based), so that a glTF viewer shows a file as kinegraph draws it.

kinegraph's renderer (:mod:`kinegraph.render.shading`) works on display values: a
pixel is ``emissive + colour·(ambient·A + diffuse·Σ Lᵢ·max(N·Lᵢ, 0)) + specular``
with every number taken as the 0–1 value that is shown. A glTF viewer works in linear
light and encodes the result to sRGB at the end; its diffuse term is the Lambert
BRDF ``baseColor/π`` times the irradiance (lux for a directional light, candela/d²
for a point light). So:

* colours (``baseColorFactor``, ``emissiveFactor``, light colours) are decoded from
  sRGB to linear;
* a material's diffuse weight is folded into its base colour relative to kinegraph's
  default weights (``colour·diffuse/0.75``), so that the lights can be shared;
* the light intensities are *fitted*: kinegraph shades in display space, a viewer in
  linear space, and the sRGB curve between them is not a scale, so no factor per
  light turns one into the other at every angle. The levels chosen (ambient and one
  per light) are those whose Lambert shading, encoded to sRGB, is nearest on average
  to kinegraph's shading over the surfaces the camera sees (:func:`seen_surfaces`:
  triangles drawn by projected area, with their own colours and weights).

glTF has no ambient light. Its fitted irradiance is written in the scene's extras
(``ambient_light``: linear colour and an intensity for a three.js ``AmbientLight`` or
any viewer's uniform light, whose diffuse term is intensity·baseColor/π), and a
player that wants kinegraph's look adds it; the format documentation says so.
"""

from __future__ import annotations

import numpy as np

from kinegraph.scene.material import DEFAULT_MATERIAL

# kinegraph's default material weights: the reference the lights are fitted for
_REF_AMBIENT, _REF_DIFFUSE = 0.25, 0.75


def srgb_to_linear(c) -> np.ndarray:
    """sRGB-encoded values in [0, 1] → linear light (the IEC 61966-2-1 curve)."""
    c = np.clip(np.asarray(c, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(x) -> np.ndarray:
    """Linear light in [0, 1] → sRGB-encoded values (the inverse of :func:`srgb_to_linear`)."""
    x = np.clip(np.asarray(x, dtype=np.float64), 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * x ** (1 / 2.4) - 0.055)


def _luminance(rgb) -> float:
    r, g, b = (float(v) for v in np.asarray(rgb, dtype=np.float64).reshape(3))
    return 0.2126 * r + 0.7152 * g + 0.0722 * b


def seen_surfaces(frame, limit: int = 4000, seed: int = 0):
    """What the camera of ``frame`` sees, as the light fit's sample: up to ``limit``
    triangles drawn with probability ∝ projected area, each as (unit normal turned
    towards the eye, display base colour, ambient weight, diffuse weight).
    Returns four arrays, or None when nothing faces the camera."""
    cam = frame.camera
    eye = None if cam is None else np.asarray(cam.position, dtype=np.float64)
    normals, weights, colors, ka, kd = [], [], [], [], []
    for matrix, mesh, mat in zip(frame.matrices, frame.meshes, frame.materials):
        if mesh is None or mesh.triangle_count == 0:
            continue
        mat = DEFAULT_MATERIAL if mat is None else mat
        m = np.asarray(matrix, dtype=np.float64)
        v = np.asarray(mesh.vertices, dtype=np.float64) @ m[:3, :3].T + m[:3, 3]
        t = np.asarray(mesh.triangles)
        a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
        cross = np.cross(b - a, c - a)
        area = np.linalg.norm(cross, axis=1)
        n = cross / np.where(area > 0, area, 1.0)[:, None]
        view = (eye - (a + b + c) / 3) if eye is not None else np.tile([0.0, 0.0, 1.0], (len(t), 1))
        view /= np.maximum(np.linalg.norm(view, axis=1), 1e-12)[:, None]
        facing = np.einsum("ij,ij->i", n, view)
        n = n * np.where(facing < 0, -1.0, 1.0)[:, None]     # kinegraph lights both sides
        normals.append(n)
        weights.append(0.5 * area * np.abs(facing))
        if mesh.face_colors is not None:
            colors.append(np.asarray(mesh.face_colors, dtype=np.float64)[:, :3])
        elif mesh.vertex_colors is not None:
            colors.append(np.asarray(mesh.vertex_colors, dtype=np.float64)[t].mean(axis=1)[:, :3])
        elif getattr(mat, "texture", None) is not None and mesh.has_uvs:
            colors.append(_texel_colors(mat.texture, np.asarray(mesh.uvs)[t].mean(axis=1))
                          * np.asarray(mat.color, dtype=np.float64))
        else:
            colors.append(np.tile(np.asarray(mat.color, dtype=np.float64), (len(t), 1)))
        ka.append(np.full(len(t), float(mat.ambient)))
        kd.append(np.full(len(t), float(mat.diffuse)))
    if not normals:
        return None
    w = np.concatenate(weights)
    if not w.sum() > 0:
        return None
    pick = np.random.default_rng(seed).choice(len(w), size=min(limit, len(w)), p=w / w.sum())
    return (np.concatenate(normals)[pick], np.concatenate(colors)[pick],
            np.concatenate(ka)[pick], np.concatenate(kd)[pick])


def _texel_colors(texture, uv) -> np.ndarray:
    """The texture's display RGB (0–1) at each (u, v) (nearest texel, wrapped): the
    colour a textured triangle shows at its centre."""
    pixels = texture.pixels
    h, w = pixels.shape[:2]
    uv = np.asarray(uv, dtype=np.float64)
    if texture.wrap == "repeat":
        uv = uv - np.floor(uv)
    col = np.clip((uv[:, 0] * w).astype(np.int64), 0, w - 1)
    row = np.clip(((1.0 - uv[:, 1]) * h).astype(np.int64), 0, h - 1)   # v up, rows down
    return pixels[row, col, :3].astype(np.float64) / 255.0


def _sphere(n: int = 1500) -> np.ndarray:
    """``n`` unit vectors spread evenly over the sphere (a Fibonacci lattice)."""
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    r = np.sqrt(1.0 - z * z)
    phi = np.pi * (1.0 + 5 ** 0.5) * i
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def fit_light_levels(ambient: float, directions, levels, surfaces=None) -> tuple[float, list[float]]:
    """Linear light levels (ambient g₀, one gᵢ per punctual light) that make a
    viewer's ``sRGB(base_lin·(g₀ + Σ gᵢ·max(N·Lᵢ, 0)))`` nearest, in the mean over
    ``surfaces``, to kinegraph's ``base·(ka·ambient + kd·Σ levelᵢ·max(N·Lᵢ, 0))``.

    ``ambient`` and ``levels`` are kinegraph light levels (luminance of colour ×
    intensity, a point light's attenuated to the middle of the picture),
    ``directions`` unit vectors towards each light, ``surfaces`` what
    :func:`seen_surfaces` returns (None: every orientation of grey default
    materials). ``base_lin`` is the material's glTF base colour (diffuse weight
    folded in, see :func:`material_factors`). Returns the levels g: a viewer's
    irradiance is π·g lux (its Lambert term divides by π, so g is the share of the
    linear base colour shown).
    """
    from scipy.optimize import minimize  # scipy on first use: start-up speed

    levels = np.asarray(levels, dtype=np.float64).reshape(-1)
    if not len(levels) and ambient <= 0:
        return 0.0, []
    if surfaces is None:
        normals = _sphere()
        colors = np.tile([0.25, 0.5, 0.75, 1.0], len(normals) // 4 + 1)[:len(normals), None] * np.ones(3)
        ka = np.full(len(normals), _REF_AMBIENT)
        kd = np.full(len(normals), _REF_DIFFUSE)
    else:
        normals, colors, ka, kd = surfaces
    cosines = np.clip(normals @ np.asarray(directions, dtype=np.float64).reshape(-1, 3).T, 0.0, None)
    want = np.clip(colors * (ka * ambient + kd * (cosines @ levels))[:, None], 0.0, 1.0)
    base_lin = srgb_to_linear(np.clip(colors * (kd / _REF_DIFFUSE)[:, None], 0.0, 1.0))

    def error(p):
        g = np.exp(p)
        shown = linear_to_srgb(base_lin * (g[0] + cosines @ g[1:])[:, None])
        return float(np.mean(np.abs(shown - want)))

    # start from the per-term conversion (exact for the ambient light alone)
    start = np.log(np.maximum(np.concatenate([[srgb_to_linear(min(_REF_AMBIENT * ambient, 1.0))],
                                              srgb_to_linear(np.minimum(_REF_DIFFUSE * levels, 1.0))]),
                              1e-6))
    best = minimize(error, start, method="Nelder-Mead",
                    options={"xatol": 1e-4, "fatol": 1e-7, "maxiter": 4000})
    g = np.exp(best.x)
    g[np.concatenate([[ambient], levels]) <= 0] = 0.0
    return float(g[0]), [float(x) for x in g[1:]]


def material_factors(mat) -> dict:
    """glTF PBR factors of a kinegraph Material: linear base colour with the diffuse
    weight folded in, roughness from the Blinn–Phong exponent, linear emissive."""
    fold = float(mat.diffuse) / _REF_DIFFUSE
    base = srgb_to_linear(np.clip(np.asarray(mat.color, dtype=np.float64) * fold, 0.0, 1.0))
    # the Blinn–Phong exponent n matches a microfacet width α² = 2/(n + 2); roughness is √α
    roughness = float((2.0 / (float(mat.shininess) + 2.0)) ** 0.25)
    return {"baseColorFactor": [*(float(x) for x in base), float(mat.opacity)],
            "roughnessFactor": roughness,
            "emissiveFactor": [float(x) for x in srgb_to_linear(mat.emissive)]}


def light_color(light) -> list[float]:
    """A kinegraph light's colour as glTF's linear RGB, its largest component 1."""
    c = srgb_to_linear(np.clip(np.asarray(light.color, dtype=np.float64), 0.0, None))
    top = float(c.max())
    return [float(x) for x in (c / top if top > 0 else np.ones(3))]


def light_level(light) -> float:
    """A kinegraph light's level: the luminance of its colour times its intensity."""
    return _luminance(np.asarray(light.color, dtype=np.float64)) * float(light.intensity)
