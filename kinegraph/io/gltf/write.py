"""glTF 2.0 export: an :class:`~kinegraph.animation.Animation` as a .glb, or a .gltf with
a .bin beside it (see the package docstring for what is written and how)."""

from __future__ import annotations

import json
import struct
from pathlib import Path
from urllib.parse import quote

import numpy as np

from kinegraph.errors import FormatError
from kinegraph.io._text import output_path
from kinegraph.io.atomic import atomic_path
from kinegraph.io.gltf.common import UP_NODE, Z_TO_Y, xyzw
from kinegraph.io.gltf.images import flip_v, sampler_entry
from kinegraph.io.gltf.look import fit_light_levels, light_color, light_level, material_factors, seen_surfaces
from kinegraph.io.sampling import (
    Sampled,
    continuous_quaternions,
    decompose_many,
    direct_tracks,
    mesh_key,
    sample,
    segment_paths,
)
from kinegraph.io.texture_files import TextureFiles, image_bytes
from kinegraph.scene.camera import OrthographicCamera
from kinegraph.scene.lights import AmbientLight, DirectionalLight, SpotLight
from kinegraph.scene.material import DEFAULT_MATERIAL
from kinegraph.scene.transform import look_at_matrix
from kinegraph.vectors import unit_rows

_FLOAT, _UINT = 5126, 5125
_ARRAY, _ELEMENTS = 34962, 34963
_TYPES = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4", 16: "MAT4"}
_PATHS = {"translation": 3, "rotation": 4, "scale": 3}


# ------------------------------------------------------------------ export
class _Buffer:
    """The binary buffer, its views and accessors, built as arrays are added."""

    def __init__(self, doc: dict):
        self.doc = doc
        self.chunks: list[bytes] = []
        self.length = 0

    def add(self, array, *, target=None, minmax=False, integer=False) -> int:
        a = np.ascontiguousarray(array, dtype=np.uint32 if integer else np.float32)
        count = a.shape[0]
        width = int(np.prod(a.shape[1:])) if a.ndim > 1 else 1
        data = a.tobytes()
        pad = (-self.length) % 4
        if pad:
            self.chunks.append(b"\0" * pad)
            self.length += pad
        view = {"buffer": 0, "byteOffset": self.length, "byteLength": len(data)}
        if target is not None:
            view["target"] = target
        self.chunks.append(data)
        self.length += len(data)
        self.doc.setdefault("bufferViews", []).append(view)
        acc = {"bufferView": len(self.doc["bufferViews"]) - 1, "componentType": _UINT if integer else _FLOAT,
               "count": int(count), "type": _TYPES[width]}
        if minmax and count:
            flat = a.reshape(count, width)
            acc["min"] = [float(x) for x in flat.min(axis=0)]
            acc["max"] = [float(x) for x in flat.max(axis=0)]
        self.doc.setdefault("accessors", []).append(acc)
        return len(self.doc["accessors"]) - 1

    def add_bytes(self, data: bytes) -> int:
        """A buffer view of raw bytes (an image); returns its index."""
        pad = (-self.length) % 4
        if pad:
            self.chunks.append(b"\0" * pad)
            self.length += pad
        self.doc.setdefault("bufferViews", []).append({"buffer": 0, "byteOffset": self.length,
                                                        "byteLength": len(data)})
        self.chunks.append(data)
        self.length += len(data)
        return len(self.doc["bufferViews"]) - 1

    def bytes(self) -> bytes:
        blob = b"".join(self.chunks)
        return blob + b"\0" * ((-len(blob)) % 4)


UP = (0.0, 0.0, 1.0)   # the normal given to a degenerate face, which has none


def _mesh_arrays(mesh, flat: bool):
    """(positions, normals, colours or None, indices or None, corner map) of a mesh as
    glTF wants them. Flat shading or per-face colours need one vertex per corner."""
    v, tri = mesh.vertices, mesh.triangles
    if flat or mesh.face_colors is not None:
        corners = tri.reshape(-1)
        pos = v[corners]
        if flat:
            nrm = np.repeat(unit_rows(mesh.face_normals, fallback=UP), 3, axis=0)
        else:
            nrm = unit_rows(mesh.vertex_normals, fallback=UP)[corners]
        col = None
        if mesh.face_colors is not None:
            col = np.repeat(np.asarray(mesh.face_colors), 3, axis=0)
        elif mesh.vertex_colors is not None:
            col = np.asarray(mesh.vertex_colors)[corners]
        return pos, nrm, col, None, corners
    nrm = unit_rows(mesh.vertex_normals, fallback=UP)
    col = None if mesh.vertex_colors is None else np.asarray(mesh.vertex_colors)
    return v, nrm, col, tri.reshape(-1), None


class _Writer:
    def __init__(self, sampled: Sampled, name: str, animate: bool = True,
                 image_files: TextureFiles | None = None):
        self.s = sampled
        # textures: one image, sampler and texture per distinct Texture.key; images in
        # the buffer, or (image_files) files beside a .gltf
        self.image_files = image_files
        self.textures: dict[str, int] = {}
        self.samplers: dict[tuple, int] = {}
        self.animate = animate
        self.doc: dict = {"asset": {"version": "2.0", "generator": "kinegraph"},
                          "scene": 0, "scenes": [{"name": name, "nodes": [0]}],
                          "nodes": [{"name": UP_NODE, "rotation": [float(x) for x in Z_TO_Y],
                                     "children": [],
                                     "extras": {"kinegraph": {"role": "z_up", "units": "m"}}}]}
        self.buf = _Buffer(self.doc)
        self.members = segment_paths(sampled.animation, sampled) if animate else {}
        self.materials: dict = {}
        self.ambient_light: dict | None = None    # for the scene extras (glTF has none)
        self.meshes: dict = {}
        # per animation label: list of (gltf node, path, times, values, interpolation)
        self.channels: dict[str, list] = {"film": []}
        for label in sampled.segments:
            self.channels.setdefault(label, [])

    # ---------------------------------------------------------------- parts
    def material(self, mat, double_sided: bool) -> int:
        """The glTF material for a kinegraph Material (the renderer's default when
        None) seen from one side or, for open surfaces, from both (kinegraph draws
        both sides of every triangle; a viewer culls back faces unless told)."""
        mat = DEFAULT_MATERIAL if mat is None else mat
        texture = getattr(mat, "texture", None)
        fields = {k: v for k, v in mat.to_dict().items() if k != "texture"}  # the image: baseColorTexture
        key = (tuple(sorted((k, str(v)) for k, v in fields.items())), double_sided,
               None if texture is None else texture.key)
        if key in self.materials:
            return self.materials[key]
        f = material_factors(mat)
        entry = {"name": mat.name,
                 "pbrMetallicRoughness": {"baseColorFactor": f["baseColorFactor"],
                                          "metallicFactor": 0.0, "roughnessFactor": f["roughnessFactor"]},
                 "extras": {"kinegraph": {k: (list(v) if isinstance(v, tuple) else v)
                                          for k, v in fields.items()}}}
        if texture is not None:
            entry["pbrMetallicRoughness"]["baseColorTexture"] = {"index": self.texture(texture)}
        if any(f["emissiveFactor"]):
            entry["emissiveFactor"] = f["emissiveFactor"]
        # a texture's own alpha multiplies the opacity, as in kinegraph's renderer
        if mat.opacity < 1.0 or (texture is not None and bool((texture.pixels[..., 3] < 255).any())):
            entry["alphaMode"] = "BLEND"
        if double_sided:
            entry["doubleSided"] = True
        self.doc.setdefault("materials", []).append(entry)
        self.materials[key] = len(self.doc["materials"]) - 1
        return self.materials[key]

    def texture(self, texture) -> int:
        """The glTF texture (image + sampler) of a kinegraph Texture."""
        if texture.key in self.textures:
            return self.textures[texture.key]
        if self.image_files is not None:
            image = {"uri": quote(self.image_files.name(texture))}
        else:
            data, mime = image_bytes(texture)
            image = {"bufferView": self.buf.add_bytes(data), "mimeType": mime}
        image["name"] = texture.name
        self.doc.setdefault("images", []).append(image)
        spec = sampler_entry(texture)
        skey = tuple(sorted(spec.items()))
        if skey not in self.samplers:
            self.doc.setdefault("samplers", []).append(spec)
            self.samplers[skey] = len(self.doc["samplers"]) - 1
        self.doc.setdefault("textures", []).append({"sampler": self.samplers[skey],
                                                     "source": len(self.doc["images"]) - 1,
                                                     "name": texture.name})
        self.textures[texture.key] = len(self.doc["textures"]) - 1
        return self.textures[texture.key]

    def mesh(self, mesh, mat, morphs=None) -> int:
        """A glTF mesh (one primitive); ``morphs`` are later shapes of the same
        topology, written as morph targets."""
        flat = bool(mat is not None and mat.flat)
        # mesh_key leaves texture coordinates out: equal shapes mapped differently differ
        uv_key = None if not mesh.has_uvs else hash(np.ascontiguousarray(mesh.uvs).tobytes())
        key = (mesh_key(mesh), uv_key, id(mat), flat) if morphs is None else None
        if key is not None and key in self.meshes:
            return self.meshes[key]
        pos, nrm, col, idx, corners = _mesh_arrays(mesh, flat)
        attrs = {"POSITION": self.buf.add(pos, target=_ARRAY, minmax=True),
                 "NORMAL": self.buf.add(nrm, target=_ARRAY)}
        if col is not None:
            attrs["COLOR_0"] = self.buf.add(np.clip(col, 0, 1), target=_ARRAY)
        if mat is not None:
            mat.check_uvs(mesh)   # a texture needs coordinates
        if mesh.has_uvs:
            uv = mesh.uvs if corners is None else np.asarray(mesh.uvs)[corners]
            attrs["TEXCOORD_0"] = self.buf.add(flip_v(uv), target=_ARRAY)
        prim = {"attributes": attrs, "mode": 4}
        if idx is not None:
            prim["indices"] = self.buf.add(idx, target=_ELEMENTS, integer=True)
        # a closed surface's inside is never seen; an open one's back is
        prim["material"] = self.material(mat, double_sided=not mesh.is_watertight)
        entry = {"name": mesh.name, "primitives": [prim]}
        if morphs:
            base = np.asarray(pos, dtype=np.float32)
            targets = []
            for other in morphs:
                p = other.vertices if corners is None else other.vertices[corners]
                delta = np.asarray(p, dtype=np.float32) - base
                targets.append({"POSITION": self.buf.add(delta, target=_ARRAY, minmax=True)})
            prim["targets"] = targets
            entry["weights"] = [0.0] * len(targets)
        self.doc.setdefault("meshes", []).append(entry)
        index = len(self.doc["meshes"]) - 1
        if key is not None:
            self.meshes[key] = index
        return index

    def node(self, entry: dict, parent: int | None) -> int:
        self.doc["nodes"].append(entry)
        i = len(self.doc["nodes"]) - 1
        parent_entry = self.doc["nodes"][0 if parent is None else parent]
        parent_entry.setdefault("children", []).append(i)
        return i

    # ------------------------------------------------------------ channels
    def sampled_channel(self, gnode: int, path: str, values: np.ndarray, interp="LINEAR", owner=None):
        """The film channel for per-sample values (S, dim), and a channel in each
        segment clip whose bindings move ``owner`` (an instance path, or "camera"),
        holding the samples inside the segment with times counted from its start."""
        if not self.animate:
            return
        times = self.s.times
        self.channels["film"].append((gnode, path, times, values, interp))
        for label, (a, b) in self.s.segments.items():
            if owner not in self.members.get(label, ()):
                continue
            m = (times >= a - 1e-9) & (times <= b + 1e-9)
            if m.any():
                self.channels[label].append((gnode, path, times[m] - a, values[m], interp))

    def direct_channel(self, gnode: int, path: str, track):
        self.channels["film"].append((gnode, path, track.times, track.values, track.interpolation))
        if track.segment in self.s.segments:
            a = self.s.segments[track.segment][0]
            self.channels[track.segment].append((gnode, path, track.times - a, track.values,
                                                 track.interpolation))

    def write_animations(self):
        anims = []
        for label, chans in self.channels.items():
            if not chans:
                continue
            samplers, channels = [], []
            inputs: dict = {}
            for gnode, path, times, values, interp in chans:
                tkey = (np.asarray(times, dtype=np.float32).tobytes())
                if tkey not in inputs:
                    inputs[tkey] = self.buf.add(np.asarray(times).reshape(-1), minmax=True)
                vals = np.asarray(values, dtype=np.float64)
                if path == "rotation":
                    vals = vals[..., [1, 2, 3, 0]]
                    vals = vals / np.linalg.norm(vals, axis=-1, keepdims=True) if interp != "CUBICSPLINE" \
                        else vals
                if path == "weights":
                    out = vals.reshape(-1)
                else:
                    out = vals.reshape(-1, vals.shape[-1])
                samplers.append({"input": inputs[tkey], "output": self.buf.add(out),
                                 "interpolation": interp})
                channels.append({"sampler": len(samplers) - 1, "target": {"node": gnode, "path": path}})
            anims.append({"name": label, "samplers": samplers, "channels": channels})
        if anims:
            self.doc["animations"] = anims

    # ------------------------------------------------------------ assembly
    def build(self):
        s = self.s
        direct = direct_tracks(s.animation) if self.animate else {}
        gnode_of: dict[int, int] = {}
        for i, n in enumerate(s.nodes):
            entry = {"name": n.name}
            t0, q0, s0 = n.translation[0], n.rotation[0], n.scale[0]
            if np.any(np.abs(t0) > 0):
                entry["translation"] = [float(x) for x in t0]
            if not np.allclose(q0, [1, 0, 0, 0], atol=0):
                entry["rotation"] = xyzw(q0 / np.linalg.norm(q0))
            if not np.allclose(s0, 1.0, atol=0):
                entry["scale"] = [float(x) for x in s0]
            kind = n.geometry
            mat = n.material
            if kind != "none" and all(m is None or m.triangle_count == 0 for m in n.meshes):
                kind = "none"  # glTF accessors may not be empty: nothing to draw, no mesh
            if kind == "static":
                entry["mesh"] = self.mesh(next(m for m in n.meshes if m is not None), mat)
            elif kind == "morph":
                # one target per distinct shape after the first; each sample shows its own
                keys = [mesh_key(m) for m in n.meshes]
                shapes = list(dict.fromkeys(keys))
                target_of = {k: j - 1 for j, k in enumerate(shapes)}       # base shape → −1
                first = {k: n.meshes[keys.index(k)] for k in shapes[1:]}
                entry["mesh"] = self.mesh(n.meshes[0], mat, morphs=list(first.values()))
            entry["extras"] = {"kinegraph": {"path": n.path}}
            for flag in ("cast_shadows", "receive_shadows"):   # written when not the default
                if not getattr(n.node, flag, True):
                    entry["extras"]["kinegraph"][flag] = False
            g = self.node(entry, gnode_of.get(n.parent) if n.parent >= 0 else None)
            gnode_of[i] = g
            present = n.scale.any(axis=1)
            for prop in ("translation", "rotation", "scale"):
                track = direct.get((id(n.node), prop)) if not n.in_model else None
                if track is not None and present.all():
                    self.direct_channel(g, prop, track)
                elif n.animated(prop):
                    values = getattr(n, prop)
                    interp = "STEP" if (prop == "scale" and not present.all()) else "LINEAR"
                    self.sampled_channel(g, prop, values, interp, owner=n.path)
            if kind == "morph":
                weights = np.zeros((len(s.times), len(shapes) - 1))
                for row, k in enumerate(keys):
                    if target_of[k] >= 0:
                        weights[row, target_of[k]] = 1.0
                self.sampled_channel(g, "weights", weights, owner=n.path)
            elif kind == "flipbook":
                self.flipbook(n, g)
        self.camera()
        self.lights()
        self.write_animations()
        ambient = [light for light in s.lights[0] if isinstance(light, AmbientLight)] if s.lights else []
        extras = {"duration": float(s.duration), "fps": float(s.animation.fps),
                  "segments": {k: list(v) for k, v in s.segments.items()}}
        if ambient:
            extras["ambient"] = [{"color": list(a.color), "intensity": a.intensity} for a in ambient]
        if self.ambient_light is not None:
            extras["ambient_light"] = [self.ambient_light]
        self.doc["scenes"][0]["extras"] = {"kinegraph": extras}

    def flipbook(self, n, g: int):
        """One child per distinct mesh, shown (scale 1) only at its samples."""
        keys = [None if m is None else mesh_key(m) for m in n.meshes]
        distinct: dict = {}
        for k, m in zip(keys, n.meshes):
            if k is not None and k not in distinct:
                distinct[k] = m
        for j, (k, m) in enumerate(distinct.items()):
            shown = np.array([kk == k for kk in keys], dtype=np.float64)
            entry = {"name": f"{n.name}#{j}", "mesh": self.mesh(m, n.material),
                     "extras": {"kinegraph": {"role": "flipbook", "path": n.path}}}
            if not shown[0]:
                entry["scale"] = [0.0, 0.0, 0.0]
            child = self.node(entry, g)
            self.sampled_channel(child, "scale", np.repeat(shown[:, None], 3, axis=1), "STEP", owner=n.path)

    def camera(self):
        s = self.s
        cams = s.cameras
        if not cams or cams[0] is None:
            return
        cam = cams[0]
        if isinstance(cam, OrthographicCamera):
            spec = {"type": "orthographic",
                    "orthographic": {"xmag": cam.height / 2, "ymag": cam.height / 2,
                                     "znear": cam.near, "zfar": cam.far}}
        else:
            spec = {"type": "perspective",
                    "perspective": {"yfov": float(cam.fov), "znear": float(cam.near), "zfar": float(cam.far)}}
        spec["name"] = cam.name
        self.doc["cameras"] = [spec]
        mats = np.array([c.world_matrix for c in cams])
        t, q, _ = decompose_many(mats)
        q = continuous_quaternions(q)
        entry = {"name": cam.name, "camera": 0, "translation": [float(x) for x in t[0]],
                 "rotation": xyzw(q[0]), "extras": {"kinegraph": {"role": "camera"}}}
        g = self.node(entry, None)
        if np.ptp(t, axis=0).max() > 1e-9:
            self.sampled_channel(g, "translation", t, owner="camera")
        if np.ptp(q, axis=0).max() > 1e-9:
            self.sampled_channel(g, "rotation", q, owner="camera")

    def lights(self):
        """KHR_lights_punctual lights at their first-sample placement, and the ambient
        light for the scene extras, their levels fitted to kinegraph's shading (see
        :mod:`~kinegraph.io.gltf.look`). Each light node keeps kinegraph's own light
        in its extras for the importer."""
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
        g_ambient, g = fit_light_levels(ambient, np.reshape(towards, (-1, 3)), levels, surfaces)
        if ambient > 0:
            glow = sum(np.asarray(light.color, dtype=np.float64) * light.intensity
                       for light in s.lights[0] if isinstance(light, AmbientLight))
            color = light_color(AmbientLight(color=tuple(glow / max(float(glow.max()), 1e-12))))
            lum = 0.2126 * color[0] + 0.7152 * color[1] + 0.0722 * color[2]
            self.ambient_light = {"color": color, "intensity": float(np.pi * g_ambient / max(lum, 1e-9))}
        specs = []
        for light, level, d in zip(punctual, g, reach):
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
            self.node(entry, None)
        if specs:
            self.doc.setdefault("extensions", {})["KHR_lights_punctual"] = {"lights": specs}
            self.doc["extensionsUsed"] = ["KHR_lights_punctual"]


def to_gltf(animation, samples: float | None = None, time: float | None = None) -> tuple[dict, bytes]:
    """The glTF JSON document and its binary buffer for an Animation (see the module
    docstring for what is written). ``samples``: samples per second for sampled
    motion (default the animation's fps); ``time``: only the scene at that time
    (seconds), without animations. Texture images are buffer views of the buffer."""
    return _document(animation, samples, time)


def _document(animation, samples, time, image_files: TextureFiles | None = None) -> tuple[dict, bytes]:
    if time is None:
        w = _Writer(sample(animation, samples), animation.name, image_files=image_files)
    else:
        w = _Writer(sample(animation, times=[float(time)]), animation.name, animate=False,
                    image_files=image_files)
    w.build()
    blob = w.buf.bytes()
    if blob:
        w.doc["buffers"] = [{"byteLength": len(blob)}]
    return w.doc, blob


def save_gltf(animation, path, samples: float | None = None, time: float | None = None) -> Path:
    """Write ``animation`` to ``path`` (.glb binary, or .gltf JSON with a .bin beside
    it). With ``time``, only the scene at that time is written, without animations."""
    path = output_path(path, (".glb", ".gltf"), "a glTF file")
    # a .gltf's texture images are files beside it, as its buffer is
    images = None if path.suffix.lower() == ".glb" else TextureFiles(path.stem)
    doc, blob = _document(animation, samples, time, images)
    try:
        # atomic: a .gltf and its .bin replace the old ones together, when whole
        with atomic_path(path, sidecars=True, make_folder=False) as staged:
            if path.suffix.lower() == ".glb":
                _write_glb(staged, doc, blob)
            else:
                if blob:
                    bin_path = staged.with_suffix(".bin")
                    doc["buffers"][0]["uri"] = quote(bin_path.name)  # a URI: spaces etc. escaped
                    bin_path.write_bytes(blob)
                images.write(staged.parent)
                staged.write_text(json.dumps(doc, indent=1))
    except OSError as exc:
        raise FormatError(f"cannot write {str(path)!r}: {exc.strerror or exc}") from None
    return path


def _write_glb(path: Path, doc: dict, blob: bytes):
    text = json.dumps(doc, separators=(",", ":")).encode("utf-8")
    text += b" " * ((-len(text)) % 4)
    parts = [struct.pack("<II", len(text), 0x4E4F534A), text]
    if blob:
        parts += [struct.pack("<II", len(blob), 0x004E4942), blob]
    body = b"".join(parts)
    with open(path, "wb") as f:
        f.write(struct.pack("<III", 0x46546C67, 2, 12 + len(body)))
        f.write(body)

