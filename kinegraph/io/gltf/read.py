"""glTF 2.0 import: a .glb or .gltf file back into an
:class:`~kinegraph.animation.Animation` (see the package docstring for the conventions).

Every part of the file is read through :class:`~kinegraph.io.gltf.checked.Document`,
so a damaged file raises a :class:`~kinegraph.errors.FormatError` naming the file and
the item at fault.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from kinegraph.animation import Animation
from kinegraph.errors import FormatError, KinegraphError
from kinegraph.io.gltf.checked import Document
from kinegraph.io.gltf.look import linear_to_srgb
from kinegraph.io.gltf.read_animation import MorphedMesh, sampler_channel
from kinegraph.io.gltf.read_buffers import read_gltf
from kinegraph.io.gltf.read_meshes import morphed, primitive_mesh, read_material
from kinegraph.scene.camera import OrthographicCamera, PerspectiveCamera
from kinegraph.scene.lights import AmbientLight, DirectionalLight, PointLight, SpotLight
from kinegraph.scene.node import Node


def _local(d: Document, entry: dict, owner: str) -> dict:
    """A node's local transform as Node keyword arguments (w x y z rotation)."""
    if "matrix" in entry:
        return {"matrix": d.numbers(entry, "matrix", owner, 16).reshape(4, 4).T}
    x, y, z, w = d.numbers(entry, "rotation", owner, 4, [0, 0, 0, 1])
    return {"translation": d.numbers(entry, "translation", owner, 3, [0, 0, 0]),
            "rotation": [w, x, y, z], "scale": d.numbers(entry, "scale", owner, 3, [1, 1, 1])}


def load_gltf(path, animation: str | int | None = None):
    """Read a .glb/.gltf file into a kinegraph :class:`~kinegraph.animation.Animation`.

    Meshes, materials, the node hierarchy, the first camera, punctual lights and one
    glTF animation (``animation``: its name or index; by default ``film`` when present,
    else the first) come back; each sampler becomes a keyframe
    :class:`~kinegraph.motion.Channel` bound to its node (morph weights drive a
    ``mesh`` binding). Camera and light motion is not read. A file written by kinegraph loses its Z-up root node;
    any other file's roots are rotated +90° about X so that its Y-up becomes Z-up.

    A damaged or incomplete file raises :class:`~kinegraph.errors.FormatError` naming
    the file and the item at fault.
    """
    doc, blobs = read_gltf(path)
    d = Document(doc, blobs, repr(str(path)))
    try:
        return _Reader(d, Path(path).stem, Path(path).parent).animation(animation)
    except FormatError:
        raise
    except KinegraphError as exc:  # values the scene refuses (a NaN, a zero-length axis …)
        raise d.error(exc.one_line()) from None


class _Reader:
    """The state of one import: the checked document and what has been built."""

    def __init__(self, d: Document, name: str, folder: Path | None = None):
        self.d, self.name = d, name
        self.nodes = d.items("nodes")
        textures: dict = {}            # glTF texture index → Texture, shared by materials
        self.materials = [read_material(d, i, m, folder, textures) for i, m in enumerate(d.items("materials"))]
        self.made: dict = {}           # glTF node index → Node (scene nodes only)
        self.morphs: dict = {}         # glTF node index → [(holder Node, base mesh, deltas)]
        self.camera_nodes: list = []   # (camera index, world matrix)
        self.light_nodes: list = []    # (light index, world matrix, kinegraph's own light or None)
        self.mesh_cache: dict = {}
        self.visiting: set = set()
        self.ours = False              # written by kinegraph (one Z-up root node)

    def role(self, i: int):
        return self.d.extras(self.nodes[i]).get("role")

    def children(self, i: int) -> list:
        owner = f"node {i}"
        kids = self.d.field(self.nodes[i], "children", owner, list, [])
        return [self.d.ref("nodes", c, owner, "children")[0] for c in kids]

    def build(self, i: int, parent_world):
        d, entry, owner = self.d, self.nodes[i], f"node {i}"
        if i in self.visiting or i in self.made:
            raise d.error(f"{owner} is reached twice (a cycle, or a node with two parents)")
        self.visiting.add(i)
        node = Node(str(entry.get("name") or f"node{i}").replace("/", "_"), **_local(d, entry, owner))
        world = parent_world @ node.local_matrix
        if "camera" in entry:
            self.camera_nodes.append((d.ref("cameras", entry["camera"], owner, "camera")[0], world))
        ext = d.field(entry, "extensions", owner, dict, {})
        if "KHR_lights_punctual" in ext:
            light = d.field(ext, "KHR_lights_punctual", owner, dict)
            index = d.field(light, "light", f"{owner} KHR_lights_punctual", int)
            self.light_nodes.append((index, world, d.extras(entry).get("light")))
        if self.role(i) in ("camera", "light"):
            return node  # read for its placement only; its motion is not imported
        if "mesh" in entry:
            self.attach_mesh(i, node)
        self.made[i] = node
        for c in self.children(i):
            child = self.build(c, world)
            if self.role(c) not in ("camera", "light"):  # those are read, not part of the scene
                node.add(child)
        return node

    def attach_mesh(self, i: int, node):
        d, entry = self.d, self.nodes[i]
        m_index, gm = d.ref("meshes", entry["mesh"], f"node {i}", "mesh")
        prims = d.items("primitives", gm, f"mesh {m_index}")
        for p_index, prim in enumerate(prims):
            key = (m_index, p_index)
            if key not in self.mesh_cache:
                self.mesh_cache[key] = primitive_mesh(d, m_index, p_index, prim,
                                                      str(gm.get("name", f"mesh{m_index}")))
            mesh, deltas = self.mesh_cache[key]
            mat = None
            if "material" in prim:
                mat = self.materials[d.ref("materials", prim["material"], f"mesh {m_index} primitive "
                                           f"{p_index}", "material")[0]]
            holder = node if len(prims) == 1 else Node(f"{node.name}.{p_index}")
            holder.mesh, holder.material = mesh, mat
            if deltas is not None:
                default = gm.get("weights", [0.0] * len(deltas))
                w0 = d.numbers(entry, "weights", f"node {i}", len(deltas), default)
                if np.any(w0):
                    holder.mesh = morphed(mesh, deltas, w0)
                self.morphs.setdefault(i, []).append((holder, mesh, deltas))
            if holder is not node:
                node.add(holder)

    def camera(self):
        if not self.camera_nodes:
            return None
        d = self.d
        ci, world = self.camera_nodes[0]
        spec, owner = d.items("cameras")[ci], f"camera {ci}"
        pos, target, up = world[:3, 3], world[:3, 3] - world[:3, 2], world[:3, 1]
        name = str(spec.get("name", "camera"))
        if spec.get("type") == "orthographic":
            o = d.field(spec, "orthographic", owner, dict)
            return OrthographicCamera(height=2 * d.field(o, "ymag", owner, "number"), position=tuple(pos),
                                      target=tuple(target), up=tuple(up),
                                      near=d.field(o, "znear", owner, "number"),
                                      far=d.field(o, "zfar", owner, "number"), name=name)
        if spec.get("type") != "perspective":
            raise d.error(f"{owner}: type {spec.get('type')!r}; valid: perspective, orthographic")
        p = d.field(spec, "perspective", owner, dict)
        return PerspectiveCamera(fov=d.field(p, "yfov", owner, "number"), position=tuple(pos),
                                 target=tuple(target), up=tuple(up),
                                 near=d.field(p, "znear", owner, "number"),
                                 far=d.field(p, "zfar", owner, "number", 1000.0), name=name)

    def lights(self, extras: dict) -> list:
        d = self.d
        ext = d.field(d.doc, "extensions", "the document", dict, {})
        specs = d.items("lights", d.field(ext, "KHR_lights_punctual", "the document", dict, {}),
                        "KHR_lights_punctual")
        lights = []
        for li, world, ours in self.light_nodes:
            if not 0 <= li < len(specs):
                raise d.error(f"KHR_lights_punctual light {li} does not exist ({len(specs)} lights)")
            spec, owner = specs[li], f"KHR_lights_punctual light {li}"
            kind = spec.get("type")
            if kind not in ("directional", "point", "spot"):
                raise d.error(f"{owner}: type {kind!r}; valid: directional, point, spot")
            if not isinstance(ours, dict) and self.ours:
                # written by an older kinegraph: its own colour and intensity as they are
                ours = {"color": d.numbers(spec, "color", owner, 3, [1, 1, 1]).tolist(),
                        "intensity": d.field(spec, "intensity", owner, "number", 1.0),
                        "name": str(spec.get("name", kind))}
            if isinstance(ours, dict):
                # kinegraph's own light: its colour, intensity, attenuation and cone as
                # they were (the glTF values are fitted for viewers, see look.py)
                common = {k: (tuple(v) if isinstance(v, list) else v) for k, v in ours.items()
                          if k in ("color", "intensity", "name", "attenuation", "blend", "angle")}
            else:
                # glTF's photometric values: the Lambert term divides by π, and its
                # point and spot lights fall off as 1/d²
                common = {"color": tuple(linear_to_srgb(d.numbers(spec, "color", owner, 3, [1, 1, 1]))),
                          "intensity": float(d.field(spec, "intensity", owner, "number", 1.0)) / np.pi,
                          "name": str(spec.get("name", kind))}
                if kind != "directional":
                    common["attenuation"] = (0.0, 0.0, 1.0)
            direction = tuple(-world[:3, 2])
            if kind == "directional":
                common.pop("attenuation", None)
                lights.append(DirectionalLight(direction=direction, **common))
            elif kind == "point":
                lights.append(PointLight(position=tuple(world[:3, 3]), **common))
            else:
                if "angle" not in common:
                    sp = d.field(spec, "spot", owner, dict, {})
                    outer = float(d.field(sp, "outerConeAngle", owner, "number", np.pi / 4))
                    inner = float(d.field(sp, "innerConeAngle", owner, "number", 0.0))
                    common["angle"] = outer
                    common["blend"] = float(np.clip(1 - inner / outer, 0, 1)) if outer > 0 else 0.0
                lights.append(SpotLight(position=tuple(world[:3, 3]), direction=direction, **common))
        for i, amb in enumerate(d.items("ambient", extras, "scene extras")):
            lights.append(AmbientLight(color=tuple(d.numbers(amb, "color", f"ambient light {i}", 3)),
                                       intensity=d.field(amb, "intensity", f"ambient light {i}", "number")))
        return lights

    def chosen_animation(self, animation):
        d = self.d
        anims = d.items("animations")
        if not anims:
            return None
        if animation is None:
            return next((a for a in anims if a.get("name") == "film"), anims[0])
        if isinstance(animation, int):
            if not 0 <= animation < len(anims):
                raise d.error(f"it has {len(anims)} animations; index {animation} "
                              f"is out of range 0..{len(anims) - 1}")
            return anims[animation]
        chosen = next((a for a in anims if a.get("name") == animation), None)
        if chosen is None:
            raise d.error(f"it has no animation {animation!r}; it has "
                          f"{', '.join(str(a.get('name')) for a in anims)}")
        return chosen

    def tracks(self, chosen) -> list:
        """(glTF node, path, times, values, interpolation) of each channel that moves
        a node of the scene."""
        d = self.d
        name = f"animation {chosen.get('name')!r}"
        samplers = d.items("samplers", chosen, name)
        out = []
        for c_index, ch in enumerate(d.items("channels", chosen, name)):
            owner = f"{name} channel {c_index}"
            target = d.field(ch, "target", owner, dict)
            if "node" not in target:
                continue  # a channel for an extension's object: not read
            node = d.ref("nodes", target["node"], owner, "target node")[0]
            if node not in self.made and node not in self.morphs:
                continue  # the camera's or a light's motion: not read
            path = d.field(target, "path", owner, str)
            if path not in ("translation", "rotation", "scale", "weights"):
                raise d.error(f"{owner}: path {path!r}; valid: translation, rotation, scale, weights")
            s_index = d.field(ch, "sampler", owner, int)
            if not 0 <= s_index < len(samplers):
                raise d.error(f"{owner}: sampler {s_index} does not exist ({len(samplers)} samplers)")
            smp, s_owner = samplers[s_index], f"{name} sampler {s_index}"
            times = d.accessor(smp.get("input"), s_owner, "input").reshape(-1)
            values = d.accessor(smp.get("output"), s_owner, "output")
            interp = d.field(smp, "interpolation", s_owner, str, "LINEAR")
            per_key = 3 if interp == "CUBICSPLINE" else 1
            width = {"translation": 3, "rotation": 4, "scale": 3}.get(path)
            if width is None:  # weights: one per morph target of each primitive
                width = len(self.morphs[node][0][2]) if node in self.morphs else values.size // max(len(times), 1)
            if len(times) == 0 or values.size != len(times) * per_key * width:
                raise d.error(f"{s_owner}: {len(times)} key times and {values.size} output values; "
                              f"a {path} channel needs {per_key * width} per key")
            out.append((node, path, times, values, interp))
        return out

    def animation(self, animation):
        d = self.d
        scenes = d.items("scenes")
        scene_index = d.field(d.doc, "scene", "the document", int, 0)
        if scenes:
            scene_index, scene = d.ref("scenes", scene_index, "the document", "scene")
            roots = [d.ref("nodes", r, f"scene {scene_index}", "nodes")[0]
                     for r in d.field(scene, "nodes", f"scene {scene_index}", list, [])]
        else:
            scene, roots = {}, list(range(len(self.nodes)))
        ours = self.ours = len(roots) == 1 and self.role(roots[0]) == "z_up"
        if ours:
            scene_roots = []
            for c in self.children(roots[0]):
                n = self.build(c, np.eye(4))
                if self.role(c) not in ("camera", "light"):
                    scene_roots.append(n)
        else:
            # cameras and lights are met with world matrices in Z-up already
            to_z = Node("y_up_to_z_up", rotation=(np.sqrt(0.5), np.sqrt(0.5), 0.0, 0.0))
            for r in roots:
                to_z.add(self.build(r, to_z.local_matrix))
            scene_roots = [to_z]
        if not scene_roots:
            raise d.error("its scene holds no nodes")
        root = scene_roots[0] if len(scene_roots) == 1 else Node(self.name, children=scene_roots)
        extras = d.extras(scene)
        chosen = self.chosen_animation(animation)
        tracks = self.tracks(chosen) if chosen is not None else []
        duration = max((float(t[2].max()) for t in tracks), default=None)
        fps = float(d.field(extras, "fps", "scene extras", "number", 24.0))
        segments = d.field(extras, "segments", "scene extras", dict, {})
        # a kinegraph file knows its full length (the last key may come before the end)
        if chosen is not None and chosen.get("name") == "film" and "duration" in extras:
            duration = float(d.field(extras, "duration", "scene extras", "number"))
        elif chosen is not None and isinstance(chosen.get("name"), str) and chosen["name"] in segments:
            a, b = d.numbers(segments, chosen["name"], "scene extras segments", 2)
            duration = float(b) - float(a)
        anim = Animation(root, duration=duration if duration and duration > 0 else None, fps=fps,
                         camera=self.camera(), lights=self.lights(extras) or None, name=self.name)
        for gi, prop, times, values, interp in tracks:
            if prop == "weights":
                for holder, mesh, deltas in self.morphs.get(gi, []):
                    w = sampler_channel(times, values.reshape(-1, len(deltas)), interp,
                                        name=f"{holder.name}.weights")
                    anim.bind(holder, "mesh", MorphedMesh(mesh, deltas, w))
                continue
            if gi not in self.made:
                continue
            node = self.made[gi]
            anim.bind(node, prop, sampler_channel(times, values, interp, rotation=prop == "rotation",
                                                  name=f"{node.name}.{prop}"))
        return anim
