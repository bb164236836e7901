"""glTF 2.0 export (.glb, .gltf + .bin) and import back into an Animation.

Conventions
-----------
* **Units**: one scene unit is one metre, as glTF prescribes; seconds for key times.
* **Up axis**: kinegraph is Z-up, glTF Y-up. The export adds one root node,
  ``kinegraph_z_up``, rotated −90° about X, holding the scene, the camera and the
  lights unchanged; the import drops that node again (and rotates any other file's
  roots by +90° about X), so world transforms survive a round trip.
* **Hierarchy**: one glTF node per instance path. A kinegraph node under several
  parents becomes several glTF nodes sharing one glTF mesh (glTF nodes may have only
  one parent, so instancing shares the mesh, never copies it).
* **Materials** (Phong → metallic-roughness): ``baseColorFactor`` = colour and
  opacity; ``metallicFactor`` = 0 (kinegraph materials are dielectric);
  ``roughnessFactor`` = (2 / (shininess + 2))^¼ — the Blinn–Phong exponent n matches a
  microfacet width α² = 2/(n + 2), and glTF's roughness is √α; ``emissiveFactor`` =
  emissive clipped to [0, 1]; ``alphaMode`` BLEND when opacity < 1. Flat shading is kept
  by giving every triangle its own three vertices with the face normal. The Phong
  terms ride along in ``extras.kinegraph`` for the importer.
* **Lights**: ``KHR_lights_punctual`` (directional, point, spot; intensity copied as is,
  spot inner cone = angle·(1 − blend)); ambient light has no glTF form and is kept only
  in ``scene.extras.kinegraph.ambient``.
* **Animation**: a node's translation/rotation/scale keyframe channel is written with
  its own keys (LINEAR or STEP); a cubic Hermite / Catmull–Rom / TCB curve on
  translation or scale as CUBICSPLINE; everything else (curves, increments, paths,
  functions, Model DOFs) is sampled (``samples`` per second) into LINEAR keys.
  Time-varying geometry is a set of morph targets (one per sample after the first)
  when the topology stays the same, otherwise a flipbook: one child node per distinct
  mesh, switched by STEP scale keys (1 shown, 0 hidden). One glTF animation ``film``
  covers the whole animation; one more per storyboard segment/actor label holds the
  keys inside that segment, its times counted from the segment's start.
"""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np

from kinegraph.errors import FormatError, KinegraphError
from kinegraph.io._text import output_path
from kinegraph.io.sampling import (Sampled, continuous_quaternions, decompose_many, direct_tracks,
                                   mesh_key, sample, segment_paths)

UP_NODE = "kinegraph_z_up"
# −90° about X (x, y, z, w): Z-up scene coordinates → Y-up glTF coordinates
_Z_TO_Y = np.array([-np.sqrt(0.5), 0.0, 0.0, np.sqrt(0.5)])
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

    def bytes(self) -> bytes:
        blob = b"".join(self.chunks)
        return blob + b"\0" * ((-len(blob)) % 4)


def _xyzw(q) -> list:
    q = np.asarray(q, dtype=np.float64)
    return [float(q[1]), float(q[2]), float(q[3]), float(q[0])]


def _unit_rows(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=1, keepdims=True)
    out = np.where(n > 1e-12, v / np.where(n > 1e-12, n, 1.0), np.array([0.0, 0.0, 1.0]))
    return out


def _mesh_arrays(mesh, flat: bool):
    """(positions, normals, colours or None, indices or None, corner map) of a mesh as
    glTF wants them. Flat shading or per-face colours need one vertex per corner."""
    v, tri = mesh.vertices, mesh.triangles
    if flat or mesh.face_colors is not None:
        corners = tri.reshape(-1)
        pos = v[corners]
        if flat:
            nrm = np.repeat(_unit_rows(np.asarray(mesh.face_normals, dtype=np.float64)), 3, axis=0)
        else:
            nrm = _unit_rows(np.asarray(mesh.vertex_normals, dtype=np.float64))[corners]
        col = None
        if mesh.face_colors is not None:
            col = np.repeat(np.asarray(mesh.face_colors), 3, axis=0)
        elif mesh.vertex_colors is not None:
            col = np.asarray(mesh.vertex_colors)[corners]
        return pos, nrm, col, None, corners
    nrm = _unit_rows(np.asarray(mesh.vertex_normals, dtype=np.float64))
    col = None if mesh.vertex_colors is None else np.asarray(mesh.vertex_colors)
    return v, nrm, col, tri.reshape(-1), None


class _Writer:
    def __init__(self, sampled: Sampled, name: str, animate: bool = True):
        self.s = sampled
        self.animate = animate
        self.doc: dict = {"asset": {"version": "2.0", "generator": "kinegraph"},
                          "scene": 0, "scenes": [{"name": name, "nodes": [0]}],
                          "nodes": [{"name": UP_NODE, "rotation": [float(x) for x in _Z_TO_Y],
                                     "children": [],
                                     "extras": {"kinegraph": {"role": "z_up", "units": "m"}}}]}
        self.buf = _Buffer(self.doc)
        self.members = segment_paths(sampled.animation, sampled) if animate else {}
        self.materials: dict = {}
        self.meshes: dict = {}
        # per animation label: list of (gltf node, path, times, values, interpolation)
        self.channels: dict[str, list] = {"film": []}
        for label in sampled.segments:
            self.channels.setdefault(label, [])

    # ---------------------------------------------------------------- parts
    def material(self, mat) -> int | None:
        if mat is None:
            return None
        key = tuple(sorted((k, str(v)) for k, v in mat.to_dict().items()))
        if key in self.materials:
            return self.materials[key]
        roughness = float((2.0 / (mat.shininess + 2.0)) ** 0.25)
        entry = {"name": mat.name,
                 "pbrMetallicRoughness": {"baseColorFactor": [*map(float, np.clip(mat.color, 0, 1)),
                                                              float(mat.opacity)],
                                          "metallicFactor": 0.0, "roughnessFactor": roughness},
                 "extras": {"kinegraph": {k: (list(v) if isinstance(v, tuple) else v)
                                          for k, v in mat.to_dict().items()}}}
        emissive = [float(x) for x in np.clip(mat.emissive, 0, 1)]
        if any(emissive):
            entry["emissiveFactor"] = emissive
        if mat.opacity < 1.0:
            entry["alphaMode"] = "BLEND"
        self.doc.setdefault("materials", []).append(entry)
        self.materials[key] = len(self.doc["materials"]) - 1
        return self.materials[key]

    def mesh(self, mesh, mat, morphs=None) -> int:
        """A glTF mesh (one primitive); ``morphs`` are later shapes of the same
        topology, written as morph targets."""
        flat = bool(mat is not None and mat.flat)
        key = (mesh_key(mesh), id(mat), flat) if morphs is None else None
        if key is not None and key in self.meshes:
            return self.meshes[key]
        pos, nrm, col, idx, corners = _mesh_arrays(mesh, flat)
        attrs = {"POSITION": self.buf.add(pos, target=_ARRAY, minmax=True),
                 "NORMAL": self.buf.add(nrm, target=_ARRAY)}
        if col is not None:
            attrs["COLOR_0"] = self.buf.add(np.clip(col, 0, 1), target=_ARRAY)
        prim = {"attributes": attrs, "mode": 4}
        if idx is not None:
            prim["indices"] = self.buf.add(idx, target=_ELEMENTS, integer=True)
        m = self.material(mat)
        if m is not None:
            prim["material"] = m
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
                entry["rotation"] = _xyzw(q0 / np.linalg.norm(q0))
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
        ambient = [l for l in s.lights[0] if type(l).__name__ == "AmbientLight"] if s.lights else []
        extras = {"duration": float(s.duration), "fps": float(s.animation.fps),
                  "segments": {k: list(v) for k, v in s.segments.items()}}
        if ambient:
            extras["ambient"] = [{"color": list(l.color), "intensity": l.intensity} for l in ambient]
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
        if type(cam).__name__ == "OrthographicCamera":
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
                 "rotation": _xyzw(q[0]), "extras": {"kinegraph": {"role": "camera"}}}
        g = self.node(entry, None)
        if np.ptp(t, axis=0).max() > 1e-9:
            self.sampled_channel(g, "translation", t, owner="camera")
        if np.ptp(q, axis=0).max() > 1e-9:
            self.sampled_channel(g, "rotation", q, owner="camera")

    def lights(self):
        from kinegraph.scene.transform import look_at_matrix

        s = self.s
        if not s.lights:
            return
        specs = []
        for light in s.lights[0]:
            kind = type(light).__name__
            if kind == "AmbientLight":
                continue
            spec = {"name": light.name, "color": [float(x) for x in np.clip(light.color, 0, 1)],
                    "intensity": float(light.intensity)}
            entry = {"name": light.name, "extras": {"kinegraph": {"role": "light"}}}
            if kind == "DirectionalLight":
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
                entry["rotation"] = _xyzw(q[0])
            if kind == "SpotLight":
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
    (seconds), without animations."""
    if time is None:
        w = _Writer(sample(animation, samples), animation.name)
    else:
        w = _Writer(sample(animation, times=[float(time)]), animation.name, animate=False)
    w.build()
    blob = w.buf.bytes()
    if blob:
        w.doc["buffers"] = [{"byteLength": len(blob)}]
    return w.doc, blob


def save_gltf(animation, path, samples: float | None = None, time: float | None = None) -> Path:
    """Write ``animation`` to ``path`` (.glb binary, or .gltf JSON with a .bin beside
    it). With ``time``, only the scene at that time is written, without animations."""
    from urllib.parse import quote

    path = output_path(path, (".glb", ".gltf"), "a glTF file")
    doc, blob = to_gltf(animation, samples, time)
    try:
        if path.suffix.lower() == ".glb":
            _write_glb(path, doc, blob)
        else:
            if blob:
                bin_path = path.with_suffix(".bin")
                doc["buffers"][0]["uri"] = quote(bin_path.name)  # a URI: spaces etc. escaped
                bin_path.write_bytes(blob)
            path.write_text(json.dumps(doc, indent=1))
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


# ------------------------------------------------------------------ import
_COMPONENTS = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32,
               5126: np.float32}
_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}


def read_gltf(path) -> tuple[dict, list[bytes]]:
    """The JSON document and the bytes of each buffer of a .glb or .gltf file."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise FormatError(f"cannot read {str(path)!r}: {exc.strerror or exc}") from None
    blobs: list[bytes] = []
    if data[:4] == b"glTF":
        _, version, length = struct.unpack_from("<III", data, 0)
        if version != 2:
            raise FormatError(f"{str(path)!r} is glTF version {version}; only 2.0 is read")
        offset, doc, bin_chunk = 12, None, None
        while offset + 8 <= min(length, len(data)):
            size, kind = struct.unpack_from("<II", data, offset)
            chunk = data[offset + 8: offset + 8 + size]
            if kind == 0x4E4F534A:
                try:
                    doc = json.loads(chunk.decode("utf-8"))
                except (UnicodeDecodeError, json.JSONDecodeError) as exc:
                    raise FormatError(f"{str(path)!r}: the JSON chunk of the .glb is damaged "
                                      f"({exc})") from None
            elif kind == 0x004E4942:
                bin_chunk = chunk
            offset += 8 + size
        if doc is None:
            raise FormatError(f"{str(path)!r}: a .glb without a JSON chunk")
    else:
        try:
            doc = json.loads(data.decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise FormatError(f"{str(path)!r} is neither a .glb nor glTF JSON ({exc})") from None
        bin_chunk = None
    if not isinstance(doc, dict):
        raise FormatError(f"{str(path)!r}: the glTF JSON is a {type(doc).__name__}, not an object "
                          "with asset, nodes, meshes …")
    for i, b in enumerate(doc.get("buffers", [])):
        uri = b.get("uri")
        if uri is None:
            if bin_chunk is None:
                raise FormatError(f"{str(path)!r}: buffer {i} has no uri and there is no BIN chunk")
            blobs.append(bin_chunk)
        elif uri.startswith("data:"):
            import base64

            blobs.append(base64.b64decode(uri.split(",", 1)[1]))
        else:
            from urllib.parse import unquote

            try:
                blobs.append((path.parent / unquote(uri)).read_bytes())
            except OSError as exc:
                raise FormatError(f"{str(path)!r}: buffer file {uri!r} cannot be read "
                                  f"({exc.strerror or exc})") from None
    return doc, blobs


def _accessor(doc, blobs, index: int) -> np.ndarray:
    acc = doc["accessors"][index]
    width = _WIDTH[acc["type"]]
    dtype = np.dtype(_COMPONENTS[acc["componentType"]])
    count = acc["count"]
    if "sparse" in acc:
        raise FormatError(f"accessor {index} is sparse; sparse accessors are not read")
    if "bufferView" not in acc:
        return np.zeros((count, width))
    view = doc["bufferViews"][acc["bufferView"]]
    blob = blobs[view["buffer"]]
    start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
    stride = view.get("byteStride", dtype.itemsize * width)
    rows = np.ndarray((count, width), dtype=dtype, buffer=blob, offset=start,
                      strides=(stride, dtype.itemsize))
    out = rows.astype(np.float64)
    if acc.get("normalized"):
        out /= float(np.iinfo(dtype).max)
    return out


def _local(entry) -> dict:
    if "matrix" in entry:
        return {"matrix": np.asarray(entry["matrix"], dtype=np.float64).reshape(4, 4).T}
    r = entry.get("rotation", [0, 0, 0, 1])
    return {"translation": entry.get("translation", [0, 0, 0]),
            "rotation": [r[3], r[0], r[1], r[2]], "scale": entry.get("scale", [1, 1, 1])}


def sampler_channel(times, values, interpolation: str, rotation: bool = False, name: str = "gltf"):
    """A glTF sampler as a kinegraph :class:`~kinegraph.motion.Channel` (seconds):
    LINEAR and STEP keys as they are (slerp for rotations), CUBICSPLINE as Bézier keys
    with handles a third of each segment long — the same cubic, exactly."""
    from kinegraph.motion import Channel

    times = np.asarray(times, dtype=np.float64).reshape(-1)
    k = len(times)
    if interpolation not in ("LINEAR", "STEP", "CUBICSPLINE"):
        raise FormatError(f"{name}: sampler interpolation {interpolation!r}; valid: LINEAR, STEP, CUBICSPLINE")
    v = np.asarray(values, dtype=np.float64)
    v = v.reshape(k, 3, -1) if interpolation == "CUBICSPLINE" else v.reshape(k, -1)
    if rotation:  # glTF x y z w → kinegraph w x y z
        v = v[..., [3, 0, 1, 2]]
    try:
        if interpolation != "CUBICSPLINE" or k < 2:
            keys = v[:, 1] if interpolation == "CUBICSPLINE" else v
            mode = "step" if interpolation == "STEP" else "linear"
            return Channel(times, keys, mode, rotation=rotation, name=name)
        h = np.diff(times)
        out_handles = [(h[i] / 3, v[i, 2] * h[i] / 3) for i in range(k - 1)] + [None]
        in_handles = [None] + [(-h[i - 1] / 3, -v[i, 0] * h[i - 1] / 3) for i in range(1, k)]
        return Channel(times, v[:, 1], "bezier", rotation=rotation, in_handles=in_handles,
                       out_handles=out_handles, name=name)
    except KinegraphError as exc:  # e.g. key times that do not increase
        raise FormatError(f"animation sampler for {name}: {exc.one_line()}") from None


def _morphed(base, deltas: np.ndarray, weights):
    """The base mesh with its morph-target deltas (T, N, 3) blended by ``weights`` (T,)."""
    from kinegraph.geometry.mesh import Mesh

    w = np.asarray(weights, dtype=np.float64).reshape(-1)
    return Mesh(base.vertices + np.tensordot(w, deltas, axes=1), base.triangles,
                face_colors=base.face_colors, vertex_colors=base.vertex_colors, name=base.name)


class MorphedMesh:
    """A morph-target mesh as a function of seconds: base + Σ weightᵢ(t)·deltaᵢ, the
    weights given by a Channel."""

    def __init__(self, base, deltas: np.ndarray, weights):
        self.base, self.deltas, self.weights = base, deltas, weights

    def __call__(self, t):
        return _morphed(self.base, self.deltas, self.weights(t))


def _material(entry):
    from kinegraph.scene.material import Material

    extra = entry.get("extras", {}).get("kinegraph")
    if isinstance(extra, dict):
        try:
            return Material(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in extra.items()})
        except Exception:  # noqa: BLE001 - not ours or damaged: fall back to the PBR terms
            pass
    pbr = entry.get("pbrMetallicRoughness", {})
    base = pbr.get("baseColorFactor", [1, 1, 1, 1])
    rough = float(pbr.get("roughnessFactor", 1.0))
    shininess = float(np.clip(2.0 / max(rough, 1e-3) ** 4 - 2.0, 1.0, 1000.0))
    return Material(color=tuple(base[:3]), opacity=float(base[3]), shininess=shininess,
                    emissive=tuple(entry.get("emissiveFactor", [0, 0, 0])),
                    name=entry.get("name", "material"))


def _primitive_mesh(doc, blobs, prim, name):
    from kinegraph.geometry.mesh import Mesh

    if prim.get("mode", 4) != 4:
        raise FormatError(f"mesh {name!r}: primitive mode {prim.get('mode')} is not triangles; "
                          "only triangle meshes (mode 4) are read")
    attrs = prim["attributes"]
    pos = _accessor(doc, blobs, attrs["POSITION"])
    idx = (_accessor(doc, blobs, prim["indices"]).reshape(-1).astype(np.int64)
           if "indices" in prim else np.arange(len(pos)))
    normals = _accessor(doc, blobs, attrs["NORMAL"]) if "NORMAL" in attrs else None
    colors = _accessor(doc, blobs, attrs["COLOR_0"])[:, :3] if "COLOR_0" in attrs else None
    mesh = Mesh(pos, idx.reshape(-1, 3), normals=normals, vertex_colors=colors, name=name)
    deltas = None
    if prim.get("targets"):
        deltas = np.stack([_accessor(doc, blobs, t["POSITION"]) if "POSITION" in t else np.zeros_like(pos)
                           for t in prim["targets"]])
    return mesh, deltas


def load_gltf(path, animation: str | int | None = None):
    """Read a .glb/.gltf file into a kinegraph :class:`~kinegraph.animation.Animation`.

    Meshes, materials, the node hierarchy, the first camera, punctual lights and one
    glTF animation (``animation``: its name or index; by default ``film`` when present,
    else the first) come back; each sampler becomes a keyframe
    :class:`~kinegraph.motion.Channel` bound to its node (morph weights drive a
    ``mesh`` binding). Camera and light motion is not read. A file written by kinegraph loses its Z-up root node;
    any other file's roots are rotated +90° about X so that its Y-up becomes Z-up.
    """
    try:
        return _load_gltf(path, animation)
    except KinegraphError:
        raise
    except (KeyError, IndexError, TypeError, ValueError, AttributeError, struct.error) as exc:
        # a damaged or incomplete file: a missing entry, an index or accessor past the end
        raise FormatError(f"cannot read glTF {str(path)!r}: the file is damaged or incomplete "
                          f"({type(exc).__name__}: {exc})") from None


def _load_gltf(path, animation):
    from kinegraph.animation import Animation
    from kinegraph.scene.camera import OrthographicCamera, PerspectiveCamera
    from kinegraph.scene.lights import AmbientLight, DirectionalLight, PointLight, SpotLight
    from kinegraph.scene.node import Node

    doc, blobs = read_gltf(path)
    name = Path(path).stem
    gnodes = doc.get("nodes", [])
    scene_index = doc.get("scene", 0)
    scenes = doc.get("scenes", [{"nodes": list(range(len(gnodes)))}])
    roots = scenes[scene_index].get("nodes", []) if scenes else []
    materials = [_material(m) for m in doc.get("materials", [])]
    made: dict[int, Node] = {}        # glTF node index → Node (scene nodes only)
    morphs: dict[int, tuple] = {}
    camera_nodes, light_nodes = [], []
    mesh_cache: dict = {}

    def role(i):
        return gnodes[i].get("extras", {}).get("kinegraph", {}).get("role") \
            if isinstance(gnodes[i].get("extras", {}).get("kinegraph"), dict) else None

    def build(i, parent_world):
        entry = gnodes[i]
        local = _local(entry)
        node = Node(str(entry.get("name") or f"node{i}").replace("/", "_"), **local)
        world = parent_world @ node.local_matrix
        if "camera" in entry:
            camera_nodes.append((entry["camera"], world))
        if "KHR_lights_punctual" in entry.get("extensions", {}):
            light_nodes.append((entry["extensions"]["KHR_lights_punctual"]["light"], world))
        if role(i) in ("camera", "light"):
            return node  # read for its placement only; its motion is not imported
        if "mesh" in entry:
            gm = doc["meshes"][entry["mesh"]]
            prims = gm["primitives"]
            for p_index, prim in enumerate(prims):
                key = (entry["mesh"], p_index)
                if key not in mesh_cache:
                    mesh_cache[key] = _primitive_mesh(doc, blobs, prim, gm.get("name", f"mesh{entry['mesh']}"))
                mesh, deltas = mesh_cache[key]
                mat = materials[prim["material"]] if "material" in prim else None
                holder = node if len(prims) == 1 else Node(f"{node.name}.{p_index}")
                holder.mesh, holder.material = mesh, mat
                if deltas is not None:
                    w0 = np.asarray(entry.get("weights", gm.get("weights", [0.0] * len(deltas))))
                    if np.any(w0):
                        holder.mesh = _morphed(mesh, deltas, w0)
                    morphs.setdefault(i, []).append((holder, mesh, deltas))
                if holder is not node:
                    node.add(holder)
        made[i] = node
        for c in entry.get("children", []):
            if role(c) in ("camera", "light"):
                build(c, world)  # read for the camera / lights, not part of the scene
                continue
            node.add(build(c, world))
        return node

    ours = len(roots) == 1 and role(roots[0]) == "z_up"
    if ours:
        top = [c for c in gnodes[roots[0]].get("children", [])]
        scene_roots = []
        for c in top:
            n = build(c, np.eye(4))
            if role(c) not in ("camera", "light"):
                scene_roots.append(n)
    else:
        to_z = Node("y_up_to_z_up", rotation=(np.sqrt(0.5), np.sqrt(0.5), 0.0, 0.0))
        for r in roots:
            to_z.add(build(r, to_z.local_matrix))
        scene_roots = [to_z]
        # cameras and lights were met with world matrices in Z-up already
    root = scene_roots[0] if len(scene_roots) == 1 else Node(name, children=scene_roots)

    camera = None
    if camera_nodes:
        ci, world = camera_nodes[0]
        spec = doc["cameras"][ci]
        pos = world[:3, 3]
        target = pos - world[:3, 2]
        up = world[:3, 1]
        if spec.get("type") == "orthographic":
            o = spec["orthographic"]
            camera = OrthographicCamera(height=2 * o["ymag"], position=tuple(pos), target=tuple(target),
                                        up=tuple(up), near=o["znear"], far=o["zfar"],
                                        name=spec.get("name", "camera"))
        else:
            p = spec["perspective"]
            camera = PerspectiveCamera(fov=p["yfov"], position=tuple(pos), target=tuple(target), up=tuple(up),
                                       near=p["znear"], far=p.get("zfar", 1000.0),
                                       name=spec.get("name", "camera"))
    lights = []
    specs = doc.get("extensions", {}).get("KHR_lights_punctual", {}).get("lights", [])
    for li, world in light_nodes:
        spec = specs[li]
        common = {"color": tuple(spec.get("color", [1, 1, 1])), "intensity": spec.get("intensity", 1.0),
                  "name": spec.get("name", spec["type"])}
        direction = tuple(-world[:3, 2])
        if spec["type"] == "directional":
            lights.append(DirectionalLight(direction=direction, **common))
        elif spec["type"] == "point":
            lights.append(PointLight(position=tuple(world[:3, 3]), **common))
        else:
            sp = spec.get("spot", {})
            outer = sp.get("outerConeAngle", np.pi / 4)
            inner = sp.get("innerConeAngle", 0.0)
            lights.append(SpotLight(position=tuple(world[:3, 3]), direction=direction, angle=outer,
                                    blend=float(np.clip(1 - inner / outer, 0, 1)), **common))
    extras = scenes[scene_index].get("extras", {}).get("kinegraph", {}) if scenes else {}
    for amb in extras.get("ambient", []) if isinstance(extras, dict) else []:
        lights.append(AmbientLight(color=tuple(amb["color"]), intensity=amb["intensity"]))

    anims = doc.get("animations", [])
    chosen = None
    if anims:
        if animation is None:
            chosen = next((a for a in anims if a.get("name") == "film"), anims[0])
        elif isinstance(animation, int):
            if not 0 <= animation < len(anims):
                raise FormatError(f"{str(path)!r} has {len(anims)} animations; index {animation} "
                                  f"is out of range 0..{len(anims) - 1}")
            chosen = anims[animation]
        else:
            chosen = next((a for a in anims if a.get("name") == animation), None)
            if chosen is None:
                raise FormatError(f"{str(path)!r} has no animation {animation!r}; it has "
                                  f"{', '.join(str(a.get('name')) for a in anims)}")
    duration = None
    tracks = []
    if chosen is not None:
        for ch in chosen["channels"]:
            target = ch["target"]
            if "node" not in target or target["node"] not in made and target["node"] not in morphs:
                continue
            smp = chosen["samplers"][ch["sampler"]]
            times = _accessor(doc, blobs, smp["input"]).reshape(-1)
            values = _accessor(doc, blobs, smp["output"])
            interp = smp.get("interpolation", "LINEAR")
            tracks.append((target["node"], target["path"], times, values, interp))
            duration = max(duration or 0.0, float(times.max()))
    if not isinstance(extras, dict):
        extras = {}
    fps = float(extras.get("fps", 24.0))
    # a kinegraph file knows its full length (the last key may come before the end)
    if chosen is not None and chosen.get("name") == "film" and "duration" in extras:
        duration = float(extras["duration"])
    elif chosen is not None and chosen.get("name") in extras.get("segments", {}):
        a, b = extras["segments"][chosen["name"]]
        duration = float(b) - float(a)
    anim = Animation(root, duration=duration if duration and duration > 0 else None, fps=fps, camera=camera,
                     lights=lights or None, name=name)
    for gi, prop, times, values, interp in tracks:
        if prop == "weights":
            for holder, mesh, deltas in morphs.get(gi, []):
                w = sampler_channel(times, values.reshape(-1, len(deltas)), interp, name=f"{holder.name}.weights")
                anim.bind(holder, "mesh", MorphedMesh(mesh, deltas, w))
            continue
        if gi not in made:
            continue
        anim.bind(made[gi], prop, sampler_channel(times, values, interp, rotation=prop == "rotation",
                                                  name=f"{made[gi].name}.{prop}"))
    return anim
