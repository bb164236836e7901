"""glTF 2.0 import: a .glb or .gltf file back into an
:class:`~kinegraph.animation.Animation` (see the package docstring for the conventions)."""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np

from kinegraph.errors import FormatError, KinegraphError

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
    from kinegraph.scene.lights import (
        AmbientLight,
        DirectionalLight,
        PointLight,
        SpotLight,
    )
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
